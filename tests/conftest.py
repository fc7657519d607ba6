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
    lines = [f"# {line}" for line in comments] + ["time_s,current_cmd_A,motor_angle_rad"]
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


LAB_RIG = {"seed": 13, "kp": 1500.0, "tp": 0.2, "spring": 100.0, "lead": 4.0, "rate": 2000.0}
"""The truth of the lab of ``make_lab_folder``: a rig far from the thesis's, sampled at 2 kHz."""


def make_lab_folder(target: Path, scratch: Path) -> Path:
    """A lab's first hour, as the docs tell it: ``python -m fes init``, the lab's own exports
    (degrees, milliseconds, its own headers and file names, semicolons and decimal commas), a
    filled-in ``rig.toml`` with a column map and one assumed value, and no experiments.

    The exports are the virtual rig's identification records of :data:`LAB_RIG` (made in
    ``scratch``), rewritten as a target's export would write them, without the synthetic
    header: to the book they are the lab's measured logs.
    """
    from fes import cli

    truth = scratch / "virtual"
    arguments = ["rig", "--out", str(truth), "--no-experiments"]
    for option, value in LAB_RIG.items():
        arguments += [f"--{option}", f"{value:g}"]
    assert cli.main(arguments) == 0
    assert cli.main(["init", str(target), "--name", "Our bench"]) == 0
    exports = {}
    for index, source in enumerate(sorted((truth / "identification").glob("*.csv")), start=1):
        rows = [[float(cell) for cell in line.split(",")]
                for line in source.read_text().splitlines()
                if line and not line.startswith(("#", "time_s"))]
        lines = ["Time [ms];Current command [A];Motor angle [deg]"]
        lines += [f"{1e3 * t:.2f};{i:.4f};{np.degrees(a):.5f}".replace(".", ",")
                  for t, i, a in rows]
        name = f"logs/run{index:02d}_rbs.csv"
        (target / name).parent.mkdir(parents=True, exist_ok=True)
        (target / name).write_text("\r\n".join(lines) + "\r\n", encoding="utf-8")
        exports[source.stem] = name
    values = {
        "sample_rate_Hz": LAB_RIG["rate"], "torque_constant_Nm_per_A": 1.1,
        "lead_mm": LAB_RIG["lead"], "spring_constant_N_per_mm": LAB_RIG["spring"],
        "process_gain_rad_per_A_s": 375.0, "process_time_constant_s": 0.76,
        "max_speed_mm_per_s": 70.0, "stroke_mm": 40.0, "torque_constant_pct": 5.0,
        "damping_pct": 15.0, "spring_constant_pct": 5.0,
    }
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
            line = f'{key} = {{ value = {value!r}, source = "our bench"{assumed} }}'
        lines.append(line)
    text = "\n".join(lines) + "\n"
    text = text.replace("# [csv]\n# delimiter = \";\"\n# decimal = \",\"\n# [columns.identification]\n"
                        "# time_s = { column = \"Time [ms]\", unit = \"ms\" }\n"
                        "# current_cmd_A = { column = \"Current command [A]\", unit = \"A\" }\n"
                        "# motor_angle_rad = { column = \"Motor angle [deg]\", unit = \"deg\" }\n",
                        "[csv]\ndelimiter = \";\"\ndecimal = \",\"\n[columns.identification]\n"
                        "time_s = { column = \"Time [ms]\", unit = \"ms\" }\n"
                        "current_cmd_A = { column = \"Current command [A]\", unit = \"A\" }\n"
                        "motor_angle_rad = { column = \"Motor angle [deg]\", unit = \"deg\" }\n")
    estimation = [exports["rbs_estimation_1"], exports["rbs_estimation_2"]]
    text = text.replace("estimation = []", "estimation = " + json.dumps(estimation))
    text = text.replace("validation = []", "validation = " + json.dumps(
        [exports["rbs_validation_1"]]))
    (target / "rig.toml").write_text(text, encoding="utf-8")
    return target
