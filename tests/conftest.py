"""Shared fixtures: copies of the reference data folder that a test may change freely."""

from __future__ import annotations

import json
import os
import re
import shutil
import uuid
from pathlib import Path

import numpy as np
import pytest

from fes import cache, data
from fes.folder.contract import IDENTIFICATION_COLUMNS, header_line

REFERENCE_DATA = data.DEFAULT_DATA_DIR


@pytest.fixture
def rig_folder(tmp_path: Path) -> Path:
    """A copy of the reference data folder in a temporary directory."""
    target = tmp_path / "rig"
    shutil.copytree(REFERENCE_DATA, target)
    return target


def write_identification_log(path: Path, samples: int = 500, sample_time_s: float = 1e-3,
                             comments: tuple[str, ...] = ("synthetic: made by the tests",)) -> Path:
    """A well-formed identification log: a binary current and an integrated angle."""
    path.parent.mkdir(parents=True, exist_ok=True)
    time = np.arange(samples) * sample_time_s
    current = np.where(np.sin(2 * np.pi * 7 * time) >= 0, 0.5, -0.5)
    angle = np.cumsum(current) * sample_time_s * 750.0
    lines = [f"# {line}" for line in comments] + [header_line(IDENTIFICATION_COLUMNS)]
    lines += [f"{t:.6f},{i:.6f},{a:.9f}" for t, i, a in zip(time, current, angle)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def list_logs(folder: Path, estimation: list[str], validation: list[str] | None = None) -> None:
    """Point rig.toml's [identification] lists at the given files."""
    rig_toml = folder / "rig.toml"
    text = rig_toml.read_text(encoding="utf-8")
    validation = validation or []
    text = re.sub(r"(?m)^estimation = .*$", "estimation = " + json.dumps(estimation), text)
    text = re.sub(r"(?m)^validation = .*$", "validation = " + json.dumps(validation), text)
    rig_toml.write_text(text, encoding="utf-8")


@pytest.fixture
def nominal_rig_folder(rig_folder: Path) -> Path:
    """A copy of the reference folder with no logs: only its nominal process model (eq. 3.24)."""
    list_logs(rig_folder, [], [])
    return rig_folder


TIMINGS_KEY = pytest.StashKey[dict]()
"""Where the run keeps the durations that tests record (measured, never asserted)."""


def pytest_configure(config):
    config.stash[TIMINGS_KEY] = {}
    # One id for the whole run: the workers of pytest-xdist, and the builds and kernels they
    # start, inherit it, and the stage cache tags every computation's journal line with it.
    os.environ.setdefault(cache.RUN_VARIABLE, uuid.uuid4().hex)


@pytest.fixture(scope="session")
def timings(pytestconfig) -> dict[str, str]:
    """A test writes ``timings[name] = text``; the terminal summary prints them ("fes timings").

    Kept on the pytest config rather than in a module, so that every worker and the controller
    of pytest-xdist see one dict however the test modules were imported.
    """
    return pytestconfig.stash[TIMINGS_KEY]


def pytest_sessionfinish(session):
    """Under pytest-xdist, a worker hands its timings to the controller, which prints them.

    The controller then checks the stage cache's journal: no stage of one data folder may have
    been computed twice in this run (the cache and its locks exist so that it never is).
    """
    workeroutput = getattr(session.config, "workeroutput", None)
    if workeroutput is not None:
        workeroutput["fes_timings"] = json.dumps(session.config.stash[TIMINGS_KEY])
        return
    computed = cache.journal(os.environ[cache.RUN_VARIABLE])
    keys = [(line["stage"], line["key"]) for line in computed]
    twice = sorted({key for key in keys if keys.count(key) > 1})
    session.config.stash[TIMINGS_KEY]["stage computations"] = (
        f"{len(keys)} in this run, {len(twice)} computed more than once"
        + (": " + ", ".join(stage for stage, _ in twice) if twice else ""))
    if twice and session.exitstatus == 0:
        session.exitstatus = 1


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    found = json.loads(getattr(node, "workeroutput", {}).get("fes_timings", "{}"))
    node.config.stash[TIMINGS_KEY].update(found)


def pytest_terminal_summary(terminalreporter):
    recorded = terminalreporter.config.stash.get(TIMINGS_KEY, {})
    if recorded:
        terminalreporter.section("fes timings")
        for name, text in sorted(recorded.items()):
            terminalreporter.write_line(f"{name}: {text}")


LAB_RIG = {"seed": 13, "kp": 1000.0, "tp": 0.08, "kt": 0.9, "spring": 380.0, "lead": 6.0,
           "rate": 1500.0}
"""The truth of the lab of ``make_lab_folder`` (issue 23): a 1500 Hz bench with Coulomb friction
(the virtual rig's), kt 0.9 N m/A, a 6 mm lead and a measured 380 N/mm spring."""

COUNTS_PER_REV = 4096
"""The lab's encoder."""

LAB_PREAMBLE = "Messdaten-Export Pruefstand 2\tLogger v3.1\t2026-11-03 14:05"
"""The line the lab's logger writes before its header."""

LAB_IDENTIFICATION = (("Zeit [ms]", "time_s", "ms", 1e3), ("Strom Soll [mA]", "current_cmd_A",
                                                           "mA", 1e3),
                      ("Winkel [Inkr]", "motor_angle_rad", "counts",
                       COUNTS_PER_REV / (2.0 * np.pi)))
LAB_EXPERIMENT = (("Zeit [ms]", "time_s", "ms", 1e3), ("Kraft Soll [kN]", "force_ref_N", "kN", 1e-3),
                  ("Kraft [kN]", "force_N", "kN", 1e-3),
                  ("Strom Soll [mA]", "current_cmd_A", "mA", 1e3),
                  ("Position Soll [um]", "position_ref_mm", "um", 1e3),
                  ("Position [um]", "position_mm", "um", 1e3),
                  ("Strom Pos. [mA]", "position_current_cmd_A", "mA", 1e3))
"""The lab's headers: its own header, the contract's column, its unit, the factor from the
contract's unit to its own."""


def _lab_export(source: Path, target: Path, columns) -> None:
    """A virtual rig's log rewritten as the lab's logger writes it: one preamble line, tabs,
    its own headers and units, an angle in whole encoder counts, no synthetic comments."""
    lines = source.read_text().splitlines()
    header = next(line for line in lines if line and not line.startswith("#")).split(",")
    rows = [[float(cell) for cell in line.split(",")] for line in lines
            if line and not line.startswith("#") and not line.startswith("time_s")]
    out = [LAB_PREAMBLE, "\t".join(name for name, *_ in columns)]
    for row in rows:
        cells = []
        for name, column, unit, factor in columns:
            value = row[header.index(column)] * factor
            cells.append(f"{round(value):d}" if unit == "counts" else
                         f"{value:.4f}" if unit == "ms" else f"{value:.6g}")
        out.append("\t".join(cells))
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text("\r\n".join(out) + "\r\n", encoding="utf-8")


def _column_map(columns, table: str) -> list[str]:
    lines = [f"[columns.{table}]"]
    for name, column, unit, _ in columns:
        extra = f", counts_per_rev = {COUNTS_PER_REV}" if unit == "counts" else ""
        lines.append(f'{column} = {{ column = "{name}", unit = "{unit}"{extra} }}')
    return lines


def make_lab_folder(target: Path, scratch: Path) -> Path:
    """A lab's first hour, as the docs tell it (issue 23): ``python -m fes init``, the lab's own
    exports as its logger writes them (a preamble line, tabs, German headers, ms, mA, encoder
    counts, kN, micrometres, its own file names), all five closed-loop experiments, and a
    filled-in ``rig.toml`` with a column map, ``skip_lines = 1``, a measured spring and two
    assumed constants. ``[design]`` is left out, as ``fes init`` writes it.

    The exports are the virtual rig's records of :data:`LAB_RIG` (made in ``scratch``),
    rewritten without the synthetic header: to the book they are the lab's measured logs.
    """
    from fes import cli

    truth = scratch / "virtual"
    arguments = ["rig", "--out", str(truth)]
    for option, value in LAB_RIG.items():
        arguments += [f"--{option}", f"{value:g}"]
    assert cli.main(arguments) == 0
    assert cli.main(["init", str(target), "--name", "Our bench"]) == 0
    exports = {}
    for index, source in enumerate(sorted((truth / "identification").glob("*.csv")), start=1):
        name = f"messungen/rbs_lauf{index:02d}.txt"
        _lab_export(source, target / name, LAB_IDENTIFICATION)
        exports[source.stem] = name
    experiments = {}
    for source in sorted((truth / "experiments").glob("*.csv")):
        name = f"versuche/{source.stem.replace('_', '-')}.txt"
        _lab_export(source, target / name, LAB_EXPERIMENT)
        experiments[source.stem] = name
    values = {
        "sample_rate_Hz": LAB_RIG["rate"], "torque_constant_Nm_per_A": LAB_RIG["kt"],
        "lead_mm": LAB_RIG["lead"], "spring_constant_N_per_mm": LAB_RIG["spring"],
        "process_gain_rad_per_A_s": 375.0, "process_time_constant_s": 0.76,
        "max_speed_mm_per_s": 70.0, "stroke_mm": 40.0, "torque_constant_pct": 5.0,
        "damping_pct": 15.0, "spring_constant_pct": 5.0,
    }
    sources = {"spring_constant_N_per_mm": "measured: static load test, 0-2 kN, our bench"}
    text = (target / "rig.toml").read_text(encoding="utf-8")
    section = None
    lines = []
    for line in text.splitlines():
        if line.startswith("["):
            section = line.strip("[]")
        key = line.split(" = ", 1)[0]
        if '"FILL IN"' in line:
            value = 4.0 if (section, key) == ("position_part", "lead_mm") else values[key]
            assumed = ", assumed = true" if section == "position_part" and key.startswith(
                "process_") else ""
            source = sources.get(key, "our bench")
            line = f'{key} = {{ value = {value!r}, source = "{source}"{assumed} }}'
        lines.append(line)
    lines += ["", "[csv]", 'delimiter = "\\t"', "skip_lines = 1",
              *_column_map(LAB_IDENTIFICATION, "identification"),
              *_column_map(LAB_EXPERIMENT, "experiments")]
    text = "\n".join(lines) + "\n"
    estimation = [exports["rbs_estimation_1"], exports["rbs_estimation_2"]]
    text = text.replace("estimation = []", "estimation = " + json.dumps(estimation))
    text = text.replace("validation = []", "validation = " + json.dumps(
        [exports["rbs_validation_1"]]))
    text = text.replace("[experiments]\n", "[experiments]\n" + "".join(
        f'{scenario} = "{name}"\n' for scenario, name in experiments.items()))
    (target / "rig.toml").write_text(text, encoding="utf-8")
    return target


# --- the page modules' tests (tests/test_pages_*.py) ------------------------------------------

@pytest.fixture(scope="module")
def rig():
    """The reference data folder, loaded once per test module."""
    return data.load()


@pytest.fixture(scope="module")
def ledger(rig):
    """The reference folder's full ledger (every stage's claims compared)."""
    from fes import pipeline

    return pipeline.ledger(rig)


def axes_of(figure) -> int:
    """How many axes a figure has; the figure is closed."""
    import matplotlib.pyplot as plt

    count = len(figure.axes)
    plt.close(figure)
    return count


def failed(function, *arguments) -> list[str]:
    """The failures a page's check reports: ``function(check, *arguments)`` on fresh checks."""
    from fes.book.notebook import Checks

    check = Checks("test")
    function(check, *arguments)
    return check.failures
