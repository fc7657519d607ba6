"""From book to bench: the export is the design, bit for bit, and the C module runs it."""

from __future__ import annotations

import ctypes
import dataclasses
import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from fes import cli, data, export, pipeline, scenarios
from fes.book import lessons


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    rig = data.load(data.DEFAULT_DATA_DIR)
    out = tmp_path_factory.mktemp("bench") / "export"
    assert cli.main(["export", "--data", str(rig.directory), "--out", str(out)]) == 0
    return rig, out


def test_json_and_mat_hold_the_simulators_matrices_to_the_last_bit(exported):
    rig, out = exported
    setup = pipeline.setup(rig)
    document = json.loads((out / "controller.json").read_text(encoding="utf-8"))
    assert document["data"]["fingerprint"] == rig.fingerprint
    assert document["sample_time_s"] == setup.sample_time_s
    mat = scipy.io.loadmat(out / "controller.mat", squeeze_me=False)
    for name, controller in (("force_controller", setup.force_controller),
                             ("prefilter", setup.prefilter),
                             ("position_controller", setup.position_controller)):
        block = document["blocks"][name]
        assert np.array_equal(np.array(block["A"]), controller.A)
        assert np.array_equal(np.array(block["B"]), controller.B)
        assert np.array_equal(np.array(block["C"]), controller.C)
        assert block["D"] == controller.D
        struct = mat[name][0, 0]
        assert np.array_equal(struct["A"], controller.A)
        assert np.array_equal(struct["B"][:, 0], controller.B)
        assert np.array_equal(struct["C"][0], controller.C)
        assert struct["D"][0, 0] == controller.D
    assert document["limits"]["force_current_A"] == setup.force_current_limit_A
    margins = document["sampled_loop_margins"]
    assert lessons.problem("sampled.held.gain_margin_dB",
                           margins["without_delay"]["gain_margin_dB"]) is None
    assert lessons.problem("sampled.delayed.phase_margin_deg",
                           margins["with_one_sample_delay"]["phase_margin_deg"]) is None
    assert document["warnings"]  # the delayed loop is below the stated floor
    delayed_gm = margins["with_one_sample_delay"]["gain_margin_dB"]
    assert lessons.problem("sampled.delayed.gain_margin_dB", delayed_gm) is None
    assert f"{delayed_gm:.2f}" in (out / "README.md").read_text(encoding="utf-8")


def test_the_export_refuses_the_data_folder_and_an_existing_export(exported, capsys):
    rig, out = exported
    assert cli.main(["export", "--out", str(out)]) == cli.EXIT_BAD_DATA
    assert "already holds an export" in capsys.readouterr().err
    assert cli.main(["export", "--data", str(rig.directory),
                     "--out", str(rig.directory / "bench")]) == cli.EXIT_BAD_DATA
    assert "data folder" in capsys.readouterr().err


def _library(source: Path, target: Path) -> ctypes.CDLL:
    compiler = shutil.which("cc")
    subprocess.run([compiler, "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O2",
                    "-shared", "-fPIC", "-o", str(target), str(source)], check=True)
    return ctypes.CDLL(str(target))


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (cc) on this machine")
def test_the_c_module_runs_the_simulators_controller(exported, tmp_path):
    rig, out = exported
    setup = pipeline.setup(rig)
    library = _library(out / "c" / "fes_f64_bench.c", tmp_path / "libf64.so")
    order = setup.force_controller.order

    class State(ctypes.Structure):
        _fields_ = [("x", ctypes.c_double * order)]

    step = library.fes_f64_force_controller_step
    step.restype = ctypes.c_double
    step.argtypes = [ctypes.POINTER(State), ctypes.c_double, ctypes.c_double]
    refs = pipeline.simulations(rig).references_5mm
    run = scenarios.run(setup, refs, designed_feedforward=True)
    error = refs.force_ref_N - run.force_N[0]
    feedforward = (setup.feedforward_gain or 0.0) * run.position_current_cmd_A[0]
    state = State()
    library.fes_f64_force_controller_init(ctypes.byref(state))
    current = np.array([step(ctypes.byref(state), float(e), float(f))
                        for e, f in zip(error, feedforward)])
    assert np.max(np.abs(current - run.current_cmd_A[0])) <= 1e-12 * np.max(
        np.abs(run.current_cmd_A[0]))


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (cc) on this machine")
def test_single_precision_keeps_the_closed_loop_within_the_books_bound(exported, tmp_path):
    rig, out = exported
    bench = export.bench_export(rig)
    plant = pipeline.designs(rig).ours.plant
    double = export.step_response_N(bench, plant)
    single = export.step_response_N(bench, plant, dtype=np.float32)
    assert np.max(np.abs(single - double)) < 0.01  # the book's bound: 0.01 N on a 1000 N step
    library = _library(out / "c" / "fes_f32_bench.c", tmp_path / "libf32.so")
    assert library.fes_f32_rate_limiter_step  # the module compiles with every block


def test_four_digits_are_harmless_for_the_balanced_realization():
    rig = data.load(data.DEFAULT_DATA_DIR)
    bench = export.bench_export(rig)
    block = export.rounded(bench.blocks["force_controller"], 4)
    assert np.max(np.abs(np.linalg.eigvals(block.A))) < 1.0


# --- export writes only what it owns, and nothing unsafe -----------------------------------------

def _one_line_refusal(capsys, *arguments: str) -> str:
    capsys.readouterr()
    status = cli.main(list(arguments))
    captured = capsys.readouterr()
    assert status == cli.EXIT_BAD_DATA and captured.out == ""
    errors = [line for line in captured.err.splitlines() if line.startswith("fes: error")]
    assert len(errors) == 1 and "Traceback" not in captured.err
    return errors[0]


def _state(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and not p.is_symlink()}


def test_the_export_refuses_a_folder_holding_a_labs_own_files(tmp_path, capsys):
    """The issue's case: the lab's README.md, controller.mat and c/main.c were replaced."""
    out = tmp_path / "lab"
    (out / "c").mkdir(parents=True)
    for name, text in (("README.md", "our notes"), ("controller.mat", "our design"),
                       ("c/main.c", "int main(void) { return 0; }")):
        (out / name).write_text(text)
    before = _state(out)
    for extra in ([], ["--overwrite"], ["--overwrite", "--force"]):
        line = _one_line_refusal(capsys, "export", "--out", str(out), *extra)
        assert "holds files fes export did not write" in line and "README.md" in line
    assert _state(out) == before


def test_the_export_never_writes_through_a_link(tmp_path, rig_folder, capsys):
    """A README.md in the output folder linking into the data folder made the export overwrite
    the data folder's README."""
    out = tmp_path / "bench"
    out.mkdir()
    (out / "README.md").symlink_to(rig_folder / "README.md")
    before = _state(rig_folder)
    line = _one_line_refusal(capsys, "export", "--data", str(rig_folder), "--out", str(out),
                             "--overwrite")
    assert "README.md is a symbolic link" in line
    assert _state(rig_folder) == before


@pytest.mark.slow
def test_an_export_replaces_only_its_own_unchanged_files(exported, tmp_path, capsys):
    rig, out = exported
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    manifest = json.loads((copy / export.MANIFEST).read_text())
    assert set(manifest["files"]) == {p.relative_to(copy).as_posix() for p in copy.rglob("*")
                                      if p.is_file()} - {export.MANIFEST}
    assert cli.main(["export", "--out", str(copy), "--overwrite"]) == 0
    assert not [p for p in copy.rglob(".*")]  # the staging folder is gone
    (copy / "README.md").write_text("edited by the lab")
    line = _one_line_refusal(capsys, "export", "--out", str(copy), "--overwrite")
    assert "README.md was changed since fes export wrote it" in line
    assert (copy / "README.md").read_text() == "edited by the lab"
    (copy / "README.md").unlink()
    (copy / "c" / "main.c").write_text("int main(void) { return 0; }")
    line = _one_line_refusal(capsys, "export", "--out", str(copy), "--overwrite")
    assert "c/main.c is not a file of the previous export" in line


def test_the_export_refuses_an_identification_with_warnings_unless_forced(tmp_path, capsys,
                                                                         monkeypatch):
    import dataclasses

    original = pipeline.designs  # the design carries the warnings of its identification
    warning = "identification/rbs_estimation_1.csv: VAF 52.0 % is below 90 %"
    monkeypatch.setattr(pipeline, "designs", lambda rig: dataclasses.replace(
        original(rig), identification_warnings=(warning,)))
    out = tmp_path / "bench"
    line = _one_line_refusal(capsys, "export", "--out", str(out))
    assert "has 1 warning (first: " + warning in line and "--force" in line
    assert not out.exists()
    assert cli.main(["export", "--out", str(out), "--force"]) == 0
    document = json.loads((out / "controller.json").read_text(encoding="utf-8"))
    assert document["identification_warnings"] == [warning]
    assert f"identification: {warning}" in document["warnings"]
    assert warning in (out / "README.md").read_text(encoding="utf-8")


def test_the_export_refuses_an_unstable_sampled_loop_or_infinite_margins(tmp_path, capsys,
                                                                        monkeypatch):
    import math

    from fes import sampled

    real = sampled.closed_loop_poles
    monkeypatch.setattr(sampled, "closed_loop_poles",
                        lambda plant, controller, delay=0: np.append(real(plant, controller,
                                                                          delay), 1.25))
    line = _one_line_refusal(capsys, "export", "--out", str(tmp_path / "a"), "--force")
    assert "is unstable (a closed-loop pole at |z| = 1.25)" in line
    assert not (tmp_path / "a").exists()
    monkeypatch.setattr(sampled, "closed_loop_poles", real)
    setup = pipeline.setup(data.load())
    import control

    discrete = control.ss(setup.force_controller.A, setup.force_controller.B[:, None],
                          setup.force_controller.C[None, :], [[setup.force_controller.D]],
                          setup.sample_time_s)
    margins = {"without_delay": {"gain_margin_dB": 7.0, "phase_margin_deg": math.inf},
               "with_one_sample_delay": {"gain_margin_dB": 4.0, "phase_margin_deg": 19.0}}
    with pytest.raises(export.ExportRefused, match="not finite"):
        export.check_sampled_loop(pipeline.designs(data.load()).ours.plant, discrete, margins,
                                  "rig.toml")


def test_an_export_interrupted_half_way_is_still_its_own_to_replace(exported, tmp_path,
                                                                    monkeypatch):
    """A failure while the files are moved into place leaves old and new files side by side;
    the manifest lists both digests, so the next --overwrite replaces them."""
    import os

    rig, out = exported
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    real, moved = os.replace, []

    def fails_after_three(source, target):
        if len(moved) == 3:
            raise OSError(28, "No space left on device")
        moved.append(target)
        real(source, target)

    old = {name: (copy / name).read_bytes() for name in ("controller.json", "README.md")}
    bench = export.bench_export(rig)
    bench = dataclasses.replace(bench, data_name="renamed")  # new content for every file
    monkeypatch.setattr(export.os, "replace", fails_after_three)
    with pytest.raises(OSError):
        export.write_export(bench, copy, rig.directory, overwrite=True)
    monkeypatch.setattr(export.os, "replace", real)
    # The manifest in transition, then controller.json and controller.mat moved; not the rest.
    assert (copy / "controller.json").read_bytes() != old["controller.json"]
    assert (copy / "README.md").read_bytes() == old["README.md"]
    assert not [p for p in copy.glob(".*")]
    export.write_export(bench, copy, rig.directory, overwrite=True)
    assert "renamed" in (copy / "controller.json").read_text(encoding="utf-8")
    assert "replacing" not in json.loads((copy / export.MANIFEST).read_text())
