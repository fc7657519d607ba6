"""From book to bench: the export is the design, bit for bit, and the C module runs it."""

from __future__ import annotations

import ctypes
import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from fes import cli, data, export, pipeline, scenarios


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
    assert abs(margins["without_delay"]["gain_margin_dB"] - 7.38) < 0.05
    assert abs(margins["with_one_sample_delay"]["phase_margin_deg"] - 18.98) < 0.05
    assert document["warnings"]  # the delayed loop is below the stated floor
    assert "3.84" in (out / "README.md").read_text(encoding="utf-8")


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
