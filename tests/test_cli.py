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
    assert "750" not in text and "0.054" not in text and "320" not in text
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
