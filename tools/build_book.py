"""Build the book as ``jupyter-book build . -W`` does, but reading (and so executing) the
notebooks in parallel, one Sphinx worker per core.

Jupyter Book 1's command line always runs Sphinx with one job, so the notebooks execute one after
another; every extension the book uses declares itself parallel-read safe, so Sphinx can run them
side by side. Usage, from the repository root::

    python tools/build_book.py [--jobs N] [--keep-going]

Warnings are errors, as in CI. The output is the same ``_build/html``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import sphinx_multitoc_numbering
from jupyter_book.sphinx import build_sphinx

ROOT = Path(__file__).resolve().parent.parent


def _declare_multitoc_parallel_safe() -> None:
    """sphinx-external-toc always loads sphinx-multitoc-numbering, whose ``setup`` declares
    nothing, so Sphinx falls back to serial reading. The extension only renumbers sections
    after all documents are read (it replaces ``TocTreeCollector.assign_section_numbers``,
    which runs in the main process), and this book's toc numbers no chapters, so reading in
    parallel is safe; say so on its behalf."""
    original = sphinx_multitoc_numbering.setup

    def setup(app):
        metadata = original(app) or {}
        return {**metadata, "parallel_read_safe": True, "parallel_write_safe": True}

    sphinx_multitoc_numbering.setup = setup


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                        help="Sphinx workers (default: the number of cores)")
    parser.add_argument("--keep-going", action="store_true",
                        help="report every warning instead of stopping at the first")
    arguments = parser.parse_args(argv)
    _declare_multitoc_parallel_safe()
    start = time.perf_counter()
    result = build_sphinx(ROOT, ROOT / "_build" / "html", use_external_toc=True, noconfig=True,
                          path_config=str(ROOT / "_config.yml"), builder="html",
                          confoverrides={"external_toc_path": (ROOT / "_toc.yml").as_posix(),
                                         "latex_individualpages": False},
                          warningiserror=True, keep_going=arguments.keep_going,
                          jobs=arguments.jobs)
    elapsed = time.perf_counter() - start
    status = "succeeded" if result == 0 else "FAILED"
    print(f"book build {status} in {elapsed:.0f} s with {arguments.jobs} job(s)")
    return 0 if result == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
