"""Benchmark: how long the book takes to build and test from a fresh clone, and whether a
rebuild follows its inputs.

    python bench/timings.py [--source DIR] [--ref REV ...] [--skip-pytest] [--skip-ci] [--json FILE]

Each measurement starts from a fresh ``git clone`` of ``--source`` (default: this repository) at
each ``--ref`` (default ``HEAD``; give two, before and after, to compare them in one run), with
the interpreter that runs this script and the clone's ``fes`` first on ``PYTHONPATH``, and a
stage cache of its own (``FES_CACHE_DIR`` inside the clone), so nothing is warm from before:

``build_clean_s``
    ``jupyter-book build .`` in the fresh clone (the README's command; nothing cached).
``build_noop_s``
    the same command again, nothing changed.
``build_switch_s``
    after ``python -m fes rig --out rig-17 --seed 17 --kp 640 --tp 0.06`` (timed on its own as
    ``make_rig_s``), ``FES_DATA=rig-17 jupyter-book build .``; ``switch_follows`` says whether the
    built ledger page then shows rig-17 (every thesis comparison ``n/a``) or the stale reference.
``pytest_s``
    ``pytest`` in a second fresh clone (the README's test command).
``ci_s``
    ``.ci/run`` on a third fresh clone (fresh virtual environment, install, tests, strict build,
    site check), unless ``--skip-ci``.
``monte_carlo``
    ``bench/simulate_batch.py`` of the measured revision: seconds per 1000 runs and the ratio to
    a loop of python-control's ``forced_response``.

The figures are printed as a table and, with ``--json``, written to a file. Nothing here is a
timed test: the machine's load changes the numbers, so compare revisions measured in one run.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OWN_RIG = ("--seed", "17", "--kp", "640", "--tp", "0.06")


def _clone(source: Path, ref: str, into: Path) -> Path:
    subprocess.run(["git", "clone", "--quiet", str(source), str(into)], check=True)
    subprocess.run(["git", "-C", str(into), "checkout", "--quiet", ref], check=True)
    return into


def _environment(clone: Path, **extra: str) -> dict[str, str]:
    environment = dict(os.environ)
    for variable in ("FES_DATA", "FES_CACHE", "FES_JOBS", "OPENBLAS_NUM_THREADS",
                     "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        environment.pop(variable, None)
    environment["FES_CACHE_DIR"] = str(clone / "_build" / ".fes-cache")
    environment["PYTHONPATH"] = str(clone) + os.pathsep + environment.get("PYTHONPATH", "")
    environment.update(extra)
    return environment


def _timed(command: list[str], cwd: Path, environment: dict[str, str], label: str,
           log: Path) -> float:
    """Run a command, append its output to ``log``, return the wall time; fail loudly."""
    print(f"  {label}: {' '.join(command)}", flush=True)
    start = time.perf_counter()
    with log.open("a", encoding="utf-8") as handle:
        handle.write(f"\n==== {label}: {' '.join(command)}\n")
        handle.flush()
        done = subprocess.run(command, cwd=cwd, env=environment, stdout=handle,
                              stderr=subprocess.STDOUT)
    elapsed = time.perf_counter() - start
    print(f"    {elapsed:.1f} s (exit {done.returncode})", flush=True)
    if done.returncode != 0:
        raise RuntimeError(f"{label} failed (exit {done.returncode}); see {log}")
    return elapsed


def _ledger_shows(clone: Path, folder_name: str) -> bool:
    """Whether the built ledger page is about ``folder_name`` with every comparison n/a."""
    page = clone / "_build" / "html" / "book" / "ledger.html"
    if not page.is_file():
        return False
    text = page.read_text(encoding="utf-8")
    return folder_name in text and "reproduced</td>" not in text and "differs</td>" not in text


def measure_builds(source: Path, ref: str, scratch: Path, log: Path) -> dict:
    clone = _clone(source, ref, scratch / "build")
    jb = [shutil.which("jupyter-book") or "jupyter-book", "build", "."]
    figures = {"build_clean_s": _timed(jb, clone, _environment(clone), "clean build", log),
               "build_noop_s": _timed(jb, clone, _environment(clone), "rebuild, nothing changed",
                                      log)}
    figures["make_rig_s"] = _timed([sys.executable, "-m", "fes", "rig", "--out", "rig-17",
                                    *OWN_RIG], clone, _environment(clone), "make rig-17", log)
    figures["build_switch_s"] = _timed(jb, clone, _environment(clone, FES_DATA="rig-17"),
                                       "rebuild with FES_DATA=rig-17", log)
    figures["switch_follows"] = _ledger_shows(clone, "rig-17")
    return figures


def measure_pytest(source: Path, ref: str, scratch: Path, log: Path) -> dict:
    clone = _clone(source, ref, scratch / "pytest")
    return {"pytest_s": _timed([sys.executable, "-m", "pytest", "-q"], clone,
                               _environment(clone), "pytest", log)}


def measure_ci(source: Path, ref: str, scratch: Path, log: Path) -> dict:
    clone = _clone(source, ref, scratch / "ci")
    environment = _environment(clone)
    environment.pop("PYTHONPATH")
    environment.pop("VIRTUAL_ENV", None)
    return {"ci_s": _timed(["bash", ".ci/run"], clone, environment, ".ci/run", log)}


def measure_monte_carlo(source: Path, ref: str, scratch: Path, log: Path) -> dict:
    clone = scratch / "build" if (scratch / "build").is_dir() else _clone(source, ref,
                                                                           scratch / "mc")
    environment = _environment(clone)
    done = subprocess.run([sys.executable, "bench/simulate_batch.py"], cwd=clone,
                          env=environment, capture_output=True, text=True, check=True)
    with log.open("a", encoding="utf-8") as handle:
        handle.write("\n==== bench/simulate_batch.py\n" + done.stdout + done.stderr)
    batch = re.search(r"fes.simulate: (\d+) runs of \d+ samples in ([0-9.]+) s", done.stdout)
    ratio = re.search(r"ratio: ([0-9.]+) x", done.stdout)
    runs, seconds = int(batch.group(1)), float(batch.group(2))
    return {"monte_carlo_s_per_1000": seconds * 1000 / runs,
            "monte_carlo_ratio": float(ratio.group(1))}


def measure(source: Path, ref: str, arguments: argparse.Namespace) -> dict:
    """Every figure for one revision."""
    short = subprocess.run(["git", "-C", str(source), "rev-parse", "--short", ref],
                           capture_output=True, text=True, check=True).stdout.strip()
    figures: dict = {"revision": short, "cores": os.cpu_count()}
    with tempfile.TemporaryDirectory(prefix="fes-bench-") as scratch_name:
        scratch = Path(scratch_name)
        log = Path(tempfile.gettempdir()) / f"fes-bench-{short}.log"
        log.write_text("", encoding="utf-8")
        print(f"measuring {short} (log: {log})", flush=True)
        if not arguments.skip_builds:
            figures.update(measure_builds(source, short, scratch, log))
        if not arguments.skip_monte_carlo:
            figures.update(measure_monte_carlo(source, short, scratch, log))
        if not arguments.skip_pytest:
            figures.update(measure_pytest(source, short, scratch, log))
        if not arguments.skip_ci:
            figures.update(measure_ci(source, short, scratch, log))
    return figures


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--source", type=Path, default=ROOT, help="repository to clone")
    parser.add_argument("--ref", action="append", help="revision to measure (repeatable)")
    parser.add_argument("--skip-builds", action="store_true")
    parser.add_argument("--skip-pytest", action="store_true")
    parser.add_argument("--skip-ci", action="store_true")
    parser.add_argument("--skip-monte-carlo", action="store_true")
    parser.add_argument("--json", type=Path, help="write the figures to this file")
    arguments = parser.parse_args(argv)
    runs = [measure(arguments.source, ref, arguments) for ref in arguments.ref or ["HEAD"]]
    keys = list(dict.fromkeys(key for figures in runs for key in figures))
    width = max(len(key) for key in keys)
    for key in keys:
        cells = []
        for figures in runs:
            value = figures.get(key, "")
            cells.append(f"{value:.2f}" if isinstance(value, float) else str(value))
        print(f"{key:{width}s}  " + "  ".join(f"{cell:>12s}" for cell in cells))
    if arguments.json:
        arguments.json.write_text(json.dumps(runs, indent=1) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
