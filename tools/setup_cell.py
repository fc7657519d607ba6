"""Keep every chapter's hidden setup cell equal to ``fes.book.hosted.SETUP_CELL``.

The first code cell of each notebook in ``book/`` (tagged ``fes_setup``) installs the companion
on a hosted kernel at the release tag of this version. On a version bump (``fes.__version__``),
or after an edit of ``SETUP_CELL``, rewrite them all from the one source::

    python tools/setup_cell.py           # rewrite the cells that differ
    python tools/setup_cell.py --check   # exit 1 naming the notebooks that differ

Only that cell's source changes; the rest of each file is written back byte for byte as
Jupyter writes it (JSON with one-space indents, a final newline).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TAG = "fes_setup"


def setup_cell_source() -> str:
    """The cell's text for this version (imported from the checkout's ``fes``)."""
    sys.path.insert(0, str(ROOT))
    from fes.book.hosted import SETUP_CELL

    return SETUP_CELL


def notebooks(folder: Path) -> list[Path]:
    """The notebooks of ``folder`` whose first code cell is a setup cell."""
    found = []
    for path in sorted(folder.glob("*.ipynb")):
        cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
        code = [c for c in cells if c["cell_type"] == "code"]
        if code and TAG in code[0].get("metadata", {}).get("tags", []):
            found.append(path)
    return found


def rewritten(text: str, source: str) -> str:
    """A notebook's JSON text with its setup cell's source replaced by ``source``."""
    notebook = json.loads(text)
    first = next(c for c in notebook["cells"] if c["cell_type"] == "code")
    first["source"] = source.splitlines(keepends=True)
    return json.dumps(notebook, indent=1, ensure_ascii=False) + "\n"


def differing(folder: Path, source: str) -> list[Path]:
    """The setup notebooks of ``folder`` whose cell is not ``source``."""
    return [path for path in notebooks(folder)
            if "".join(next(c for c in json.loads(path.read_text(encoding="utf-8"))["cells"]
                            if c["cell_type"] == "code")["source"]) != source]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only report, exit 1 on a difference")
    parser.add_argument("--book", type=Path, default=ROOT / "book", help="the notebooks' folder")
    arguments = parser.parse_args(argv)
    source = setup_cell_source()
    stale = differing(arguments.book, source)
    if arguments.check:
        for path in stale:
            print(f"{path.name}: setup cell differs from fes.book.hosted.SETUP_CELL "
                  "(python tools/setup_cell.py rewrites it)")
        return 1 if stale else 0
    for path in stale:
        path.write_text(rewritten(path.read_text(encoding="utf-8"), source), encoding="utf-8")
        print(f"{path.name}: setup cell rewritten")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
