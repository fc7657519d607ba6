"""The command line: reports, the cache commands, and one line plus exit code 2 for bad data.

The commands run in this process (``fes.cli.main``), sharing the stage cache with the rest of the
suite; one smoke test runs ``python -m fes`` as a separate process, as a reader types it.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from conftest import list_logs, write_identification_log
from fes import cache, cli


def run(capsys, *arguments: str) -> tuple[int, str, str]:
    """``python -m fes ARGUMENTS`` in this process: exit status, standard output and error."""
    capsys.readouterr()
    status = cli.main(list(arguments))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


@pytest.mark.slow
def test_python_dash_m_fes_runs_as_a_program():
    done = subprocess.run([sys.executable, "-m", "fes", "report", "--json"], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    document = json.loads(done.stdout)
    assert document["data"]["reference"] is True


def test_report_json_prints_the_registry(capsys):
    status, out, err = run(capsys, "report", "--json")
    assert status == 0, err
    document = json.loads(out)
    assert set(document) == {"data", "design", "requirements", "identification", "claims",
                             "values", "invalid_values"}
    # The bench's loop (the sampled loop, with and without one sample of delay), named.
    values = document["values"]
    for loop in ("sampled", "sampled_delayed"):
        assert {f"loop.{loop}.{key}" for key in ("gain_margin_dB", "phase_margin_deg",
                                                 "peak_sensitivity")} <= set(values)
    assert values["loop.sampled_delayed.phase_margin_deg"] < values["loop.sampled.phase_margin_deg"]
    assert values["loop.sampled_delayed.peak_sensitivity"] > values["loop.sampled.peak_sensitivity"]
    # One Kp: the design's model and the thesis-structure fit, each named.
    models = document["identification"]
    assert models[0]["process_gain_rad_per_A_s"] == values["ident.process_gain_rad_per_A_s"]
    assert models[1]["process_gain_rad_per_A_s"] == values[
        "ident.linear.process_gain_rad_per_A_s"]
    assert "Coulomb friction" in models[0]["model"] and "eq. 3.23" in models[1]["model"]
    met = {r["key"]: r["met"] for r in document["requirements"]}
    assert met == {"force_at_max_speed_N": False, "max_force_error_N": True,
                   "bandwidth_Hz": True, "steady_state_error_N": True}
    assert document["design"]["weights_met"] and document["invalid_values"] == []
    assert document["design"]["warnings"] == []  # the reference's identification has none
    assert document["data"]["reference"] is True
    ids = {claim["id"] for claim in document["claims"]}
    assert "design.printed.gain_margin_dB" in ids
    assert document["values"]["model.natural_frequency_rad_s"] > 0
    damping = next(c for c in document["claims"] if c["id"] == "ident.damping")
    assert damping["thesis"] == 0.0015 and damping["basis"] == "construction"
    overshoot = next(c for c in document["claims"] if c["id"] == "sim.step_overshoot")
    assert overshoot["status"] == "reproduced" and overshoot["basis"] == "independent"
    assert document["values"]["ident.process_gain_rad_per_A_s"] > 0


def test_table_and_check_commands(capsys):
    status, table, _ = run(capsys, "report")
    assert status == 0 and "ident.damping" in table and "reproduced" in table
    status, out, _ = run(capsys, "check")
    assert status == 0 and "OK" in out
    status, out, _ = run(capsys, "fingerprint")
    assert status == 0 and len(out.strip()) == 64


def test_misspelled_column_gives_one_line_and_exit_2(rig_folder, capsys):
    path = write_identification_log(rig_folder / "identification" / "rbs.csv")
    path.write_text(path.read_text().replace("current_cmd_A", "current_cmd_a"))
    list_logs(rig_folder, ["identification/rbs.csv"])
    for command in (["report", "--json"], ["check"]):
        status, out, err = run(capsys, *command, "--data", str(rig_folder))
        assert status == 2
        assert out == ""
        lines = err.strip().splitlines()
        assert len(lines) == 1, err
        assert "Traceback" not in err
        assert "rbs.csv" in lines[0] and "column 'current_cmd_A'" in lines[0]
        assert "'current_cmd_a'" in lines[0]


def test_missing_data_folder_exit_2(tmp_path, capsys):
    status, _, err = run(capsys, "check", "--data", str(tmp_path / "absent"))
    assert status == 2 and len(err.strip().splitlines()) == 1


def test_relative_data_path_is_taken_from_the_working_directory(rig_folder, capsys,
                                                                 monkeypatch):
    monkeypatch.chdir(rig_folder.parent)
    status, out, err = run(capsys, "check", "--data", rig_folder.name)
    assert status == 0, err
    assert str(rig_folder) in out


def test_cache_info_and_clear(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv(cache.DIR_VARIABLE, str(tmp_path / "stages"))
    cache.clear_memory()
    status, out, _ = run(capsys, "cache", "info")
    assert status == 0 and str(tmp_path / "stages") in out and "0 stage entries" in out
    run(capsys, "identify", "--data", str(cache.REPOSITORY_ROOT / "data"))
    status, out, _ = run(capsys, "cache", "info")
    assert "identification" in out and "Thesis reference rig" in out
    status, out, _ = run(capsys, "cache", "clear")
    assert status == 0 and "removed" in out
    assert not (tmp_path / "stages").exists()


def test_no_stabilizing_design_is_one_line_and_exit_2(rig_folder, capsys, monkeypatch):
    """When no H-infinity controller exists for a folder's weights, the command names the cause
    and what to change in [design], in one line, with exit status 2."""
    from fes import synthesis

    def fails(*arguments, **keywords):
        raise ValueError("the synthesis found no stabilizing solution")

    monkeypatch.setenv("FES_CACHE", "off")
    monkeypatch.setattr(synthesis, "design_optimal", fails)
    status, out, err = run(capsys, "report", "--data", str(rig_folder))
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "no stabilizing H-infinity controller" in err and "[design] W1, W2, W3" in err


def test_init_writes_a_blank_folder_that_names_what_to_fill_in(tmp_path, capsys):
    folder = tmp_path / "bench"
    status, out, err = run(capsys, "init", str(folder), "--name", "Our bench")
    assert status == 0, err
    text = (folder / "rig.toml").read_text()
    assert "750" not in text and "0.054" not in text and "322.45" not in text
    # The numbers the thesis derived for its own plant are not written: the rules are.
    assert "0.9807" not in text and 'rule = "constant"' not in text
    assert "thesis's method on its own plant" in text and "# skip_lines = 1" in text
    assert (folder / "identification").is_dir() and "thesis reference" not in (
        folder / "README.md").read_text()
    status, out, err = run(capsys, "check", "--data", str(folder))
    assert status == 2 and len(err.strip().splitlines()) == 1
    assert "12 values not filled in yet" in err and "[position_part] process_gain_rad_per_A_s" in err
    status, _, err = run(capsys, "init", str(folder))
    assert status == 2 and "already holds a rig.toml" in err


@pytest.mark.slow
def test_the_lab_path_from_raw_exports_to_a_report(tmp_path, capsys):
    """init, the lab's own exports through the column map, check, report: its own rig."""
    from conftest import LAB_RIG, make_lab_folder

    folder = make_lab_folder(tmp_path / "bench", tmp_path / "scratch")
    status, out, err = run(capsys, "check", "--data", str(folder))
    assert status == 0, err
    assert "measured logs" in out and "experiment (sine_12Hz): versuche/sine-12Hz.txt" in out
    assert "by the thesis's method on this rig's plant, not the thesis's number" in out
    assert "assumed, not measured: [position_part] process_gain_rad_per_A_s" in out
    status, out, err = run(capsys, "identify", "--data", str(folder), "--json")
    model = json.loads(out)["model"]
    assert model["process_gain_rad_per_A_s"] == pytest.approx(LAB_RIG["kp"], rel=0.01)
    assert model["process_time_constant_s"] == pytest.approx(LAB_RIG["tp"], rel=0.01)
    assert not json.loads(out)["warnings"]


def test_progress_lines_when_asked(capsys, monkeypatch, rig_folder):
    """With FES_PROGRESS=1 (or on a terminal) each stage computed prints a line; results read
    from the cache print none."""
    import uuid

    rig_toml = rig_folder / "rig.toml"  # contents of its own, so nothing is cached for it
    rig_toml.write_text(rig_toml.read_text().replace(
        'name = "Thesis reference rig"', f'name = "progress {uuid.uuid4().hex}"'))
    monkeypatch.setenv("FES_PROGRESS", "1")
    status, _, err = run(capsys, "identify", "--data", str(rig_folder))
    assert status == 0 and "fes: computing identification ..." in err
    monkeypatch.delenv("FES_PROGRESS")
    status, _, err = run(capsys, "identify", "--data", str(rig_folder))
    assert status == 0 and "computing" not in err


# --- every input that used to crash is one line and exit 2 --------------------------------------

def _edit_log_cell(folder, column: int, text: str) -> None:
    """Put ``text`` into one cell of a reference estimation log (``{}`` stands for the cell's
    own content)."""
    path = folder / "identification" / "rbs_estimation_1.csv"
    lines = path.read_text().splitlines()
    row = next(i for i, line in enumerate(lines) if line.startswith("time_s")) + 5
    fields = lines[row].split(",")
    fields[column] = text.format(fields[column])
    lines[row] = ",".join(fields)
    path.write_text("\n".join(lines) + "\n")


def _edit_rig(folder, old: str, new: str) -> None:
    path = folder / "rig.toml"
    path.write_text(path.read_text().replace(old, new, 1))


def _symlink_loop(folder) -> None:
    logs = folder / "identification"
    (logs / "a.csv").symlink_to(logs / "b.csv")
    (logs / "b.csv").symlink_to(logs / "a.csv")
    _edit_rig(folder, '"identification/rbs_validation_1.csv"', '"identification/a.csv"')


CRASH_CASES = {
    "a field opening with a stray quote": (lambda f: _edit_log_cell(f, 1, '"{}'),
                                           "opens with a quote"),
    "a 1e308 angle sample": (lambda f: _edit_log_cell(f, 2, "1e308"),
                             "'1e308' is too large to be a measurement"),
    "a 400-digit integer in rig.toml": (
        lambda f: _edit_rig(f, "value = 322.45", "value = " + "9" * 400),
        "an integer of 400 digits is out of range"),
    "a 400-digit integer in a weight": (
        lambda f: _edit_rig(f, "numerator = [1.6, 3.0]", f"numerator = [{'9' * 400}, 3.0]"),
        "[design] W2"),
    "a TOML array nested 5000 deep": (
        lambda f: _edit_rig(f, "# Logs by role", "x = " + "[" * 5000 + "]" * 5000 + "\n#"),
        "nested too deeply"),
    "a listed log that is a symlink loop": (_symlink_loop, "loop of symbolic links"),
}
"""The data faults of the third round of hidden faults that gave a traceback (exit 1): each is
now one line on standard error and exit 2, for check and for identify."""


@pytest.mark.parametrize("case", sorted(CRASH_CASES))
def test_input_that_used_to_crash_is_one_line_and_exit_2(case, rig_folder, capsys):
    edit, fragment = CRASH_CASES[case]
    edit(rig_folder)
    for command in ("check", "identify"):
        status, out, err = run(capsys, command, "--data", str(rig_folder))
        assert status == 2 and out == "", (command, err)
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
        assert err.startswith("fes: error: ") and fragment in err, err


def _cold_identify(environment: dict, *, drop_write: bool = False) -> subprocess.CompletedProcess:
    """``python -m fes identify`` in a process of its own, optionally without the right to
    write what the file modes forbid (as root, by dropping CAP_DAC_OVERRIDE)."""
    import os
    import shutil

    command = [sys.executable, "-m", "fes", "identify"]
    if drop_write and os.geteuid() == 0:
        setpriv = shutil.which("setpriv")
        if setpriv is None:
            pytest.skip("root without setpriv: cannot make a folder read-only for this process")
        command = [setpriv, "--inh-caps=-dac_override,-dac_read_search",
                   "--bounding-set=-dac_override,-dac_read_search"] + command
    return subprocess.run(command, capture_output=True, text=True, timeout=300,
                          env={**os.environ, **environment})


def test_a_cache_folder_that_is_a_file_degrades_to_memory(tmp_path, capsys, monkeypatch):
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("x")
    monkeypatch.setenv(cache.DIR_VARIABLE, str(blocker))
    cache.clear_memory()
    status, out, err = run(capsys, "identify")
    assert status == 0 and "Kp  =" in out
    assert err.count("cannot be written") == 1 and "it is a file, not a folder" in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    status, out, err = run(capsys, "cache", "info")
    assert status == 0 and "0 stage entries" in out


@pytest.mark.parametrize("where", ["a read-only cache folder", "a read-only checkout"])
def test_a_read_only_cache_or_checkout_computes_in_memory(where, tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    target = locked if where == "a read-only cache folder" else locked / "_build" / ".fes-cache"
    try:
        done = _cold_identify({cache.DIR_VARIABLE: str(target)}, drop_write=True)
    finally:
        locked.chmod(0o755)
    assert done.returncode == 0, done.stderr
    assert "Kp  =" in done.stdout and "Traceback" not in done.stderr
    assert done.stderr.count("cannot be written") == 1 and "computing in memory" in done.stderr
    assert not any(locked.iterdir())


def test_a_closed_pipe_ends_the_output_quietly():
    """python -m fes cache info | head: the reader is gone before the output is written."""
    import os

    reader, writer = os.pipe()
    os.close(reader)
    done = subprocess.run([sys.executable, "-m", "fes", "cache", "info"], stdout=writer,
                          stderr=subprocess.PIPE, text=True, timeout=120)
    os.close(writer)
    assert done.returncode == 0 and done.stderr == "", done.stderr


def test_a_terminal_without_utf_8_gets_ascii():
    """LC_ALL=C with PYTHONUTF8=0: ASCII standard output, and the ledger's plus-minus signs."""
    import os

    done = subprocess.run([sys.executable, "-m", "fes", "report"], capture_output=True,
                          timeout=300, env={**os.environ, "LC_ALL": "C", "PYTHONUTF8": "0",
                                            "PYTHONIOENCODING": ""})
    assert done.returncode == 0, done.stderr
    assert b"Traceback" not in done.stderr
    text = done.stdout.decode("ascii")  # every byte ASCII
    assert "+-" in text and "reproduced" in text
    assert cli.ASCII_FALLBACKS["\u00b1"] == "+-"


def test_the_design_carries_the_warnings_of_its_identification():
    """The design note of every design page and report's first line say them."""
    import dataclasses

    from fes import data, pipeline

    designs = pipeline.designs(data.load())
    assert designs.identification_warnings == ()
    warned = dataclasses.replace(designs, identification_warnings=(
        "a.csv: VAF 52.0 % is below 90 %", "b.csv: VAF 51.0 % is below 90 %"))
    statement = warned.statement()
    assert statement.startswith(designs.statement()) and "\n" not in statement
    assert ("Caution: the identification this design rests on has 2 warnings: a.csv: VAF 52.0 % "
            "is below 90 %; b.csv: VAF 51.0 % is below 90 %.") in statement
