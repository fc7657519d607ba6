"""fes.rig: the virtual rig and the reference data it made."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from fes import cli, data, lab, rig
from fes.data import DEFAULT_DATA_DIR


MAX_FLIPPED_ROWS = 3
"""Rows of a regenerated log that may differ by more than one unit of their last digit (an
encoder count that a last-bit change flips), each still within a simulation's tolerance."""


def assert_same_log(name: str, committed: str, made: str, columns: tuple[str, ...] | None = None
                    ) -> None:
    """The committed log and the regenerated one are the same log: the same comments, header and
    row count, and every value of ``columns`` (default: all) equal within one unit of its last
    written digit, but for at most :data:`MAX_FLIPPED_ROWS` rows, which must still agree within
    the tolerance of a simulation (fes.pins, ``simulation``: 1e-4 of the column's largest
    magnitude). The logs come from simulations whose last bits differ between processors; a value
    written with five decimals then flips in its last digit now and then."""
    from decimal import Decimal

    from fes import pins

    old, new = committed.splitlines(), made.splitlines()
    assert len(old) == len(new), f"{name}: {len(new)} lines, committed {len(old)}"
    rows = [i for i, line in enumerate(old) if line and not line.startswith("#")]
    header, body = rows[0], rows[1:]
    for i, (a, b) in enumerate(zip(old, new)):
        if i not in body:
            assert a == b, f"{name}, line {i + 1}: {b!r}, committed {a!r}"
    names = old[header].split(",")
    wanted = [names.index(column) for column in (columns or names)]
    rows_old = np.array([[float(x) for x in old[i].split(",")] for i in body])[:, wanted]
    rows_new = np.array([[float(x) for x in new[i].split(",")] for i in body])[:, wanted]
    units = np.array([10.0 ** min(Decimal(old[body[0]].split(",")[j]).as_tuple().exponent, 0)
                      for j in wanted])
    difference = np.abs(rows_new - rows_old)
    flipped = (difference > units * (1 + 1e-9)).any(axis=1)
    assert flipped.sum() <= MAX_FLIPPED_ROWS, (
        f"{name}: {int(flipped.sum())} rows differ by more than one unit of their last digit "
        f"(first: line {body[int(flipped.argmax())] + 1})")
    allowed = pins.NUMERICS["simulation"].relative * np.abs(rows_old).max(0)
    assert (difference[flipped] <= allowed).all(), (
        f"{name}: a row differs beyond a simulation's tolerance")


@pytest.mark.slow
def test_regenerating_gives_the_committed_reference_files(tmp_path):
    """data/ is `python -m fes rig --out data --seed 1`: rig.toml to the byte; the identification
    logs (open-loop simulations) row by row as numbers (:func:`assert_same_log`); the experiment
    logs by their comments, header, time and references, and by what the book reads off them.

    An experiment runs in closed loop through the encoder's quantisation: a last-bit change of
    the design (another processor's identification) can flip one count, after which the measured
    columns differ by amounts of the order of the noise. The log is then the same experiment when
    the values the book reads from it agree to 1e-3 relative (``fes.pins.REGRESSION``)."""
    from fes import pins, pipeline

    files = lab.folder_files(rig.RigRecipe(seed=1))
    for name, text in files.items():
        committed = (DEFAULT_DATA_DIR / name).read_text(encoding="utf-8")
        if name.startswith("identification/"):
            assert_same_log(name, committed, text)
        elif name.startswith("experiments/"):
            assert_same_log(name, committed, text, ("time_s", "force_ref_N", "position_ref_mm"))
        else:
            assert committed == text, f"{name} differs from what the virtual rig makes"
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text, encoding="utf-8")
    made = pipeline.compute_values(data.load(tmp_path), ("exp",))
    read = pipeline.compute_values(data.load(DEFAULT_DATA_DIR), ("exp",))
    assert set(made) == set(read)
    for key, value in read.items():
        # A relative 1e-3, and for a time at least one sample (a crossing a flipped count moves).
        floor = 1e-3 if key.endswith("_s") else 0.0
        allowed = max(pins.REGRESSION * abs(value), floor)
        assert abs(made[key] - value) <= allowed, (key, made[key], value)


def test_reference_logs_are_marked_synthetic_with_command_and_seed():
    for log in data.load().identification:
        assert log.synthetic
        assert any("python -m fes rig --out DIR --seed 1" in line for line in log.comments)
        assert any("default_rng([1," in line for line in log.comments)


def test_records_are_independent_and_repeatable():
    truth, excitation = rig.StageTruth(), rig.Excitation(duration_s=2.0)
    first = rig.identification_record(truth, excitation, 1, 0, "estimation", 1)
    again = rig.identification_record(truth, excitation, 1, 0, "estimation", 1)
    other = rig.identification_record(truth, excitation, 1, 1, "estimation", 2)
    np.testing.assert_array_equal(first.motor_angle_rad, again.motor_angle_rad)
    assert not np.array_equal(first.current_cmd_A, other.current_cmd_A)


def test_encoder_quantizes_to_whole_counts():
    record = rig.identification_record(rig.StageTruth(), rig.Excitation(duration_s=2.0), 2, 0,
                                       "estimation", 1)
    counts = record.motor_angle_rad / (2 * math.pi / 4096)
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-9)


def test_stage_without_imperfections_follows_the_process_model():
    """With friction, noise, driver lag and quantization removed, the stage is Kp/(s(Tp s+1))."""
    truth = dataclasses.replace(rig.StageTruth(), coulomb_friction_Nm=0.0, angle_noise_rad=0.0,
                                driver_bandwidth_Hz=1e6, encoder_counts_per_rev=2**40)
    current = np.where(np.arange(2000) < 1000, 0.2, -0.2)
    angle = rig.simulate_stage(current, truth, np.random.default_rng(0))
    angle = angle - angle[0]
    time = np.arange(2000) * 1e-3
    kp, tp = truth.process_gain_rad_per_A_s, truth.process_time_constant_s
    expected = 0.2 * kp * (time - tp * (1 - np.exp(-time / tp)))
    np.testing.assert_allclose(angle[:1000], expected[:1000], atol=1e-3)


def test_coulomb_friction_holds_a_small_current():
    truth = dataclasses.replace(rig.StageTruth(), angle_noise_rad=0.0)
    holding = truth.coulomb_friction_Nm / truth.torque_constant_Nm_per_A
    angle = rig.simulate_stage(np.full(500, 0.9 * holding), truth, np.random.default_rng(0))
    assert np.ptp(angle) == 0.0
    moving = rig.simulate_stage(np.full(500, 3.0 * holding), truth, np.random.default_rng(0))
    assert np.ptp(moving) > 1.0


def test_travel_limit_clips_a_long_one_sided_push():
    truth = dataclasses.replace(rig.StageTruth(), angle_noise_rad=0.0)
    push = np.concatenate([np.full(3000, 0.5), np.full(200, -0.5)])
    angle = rig.simulate_stage(push, truth, np.random.default_rng(0))
    assert np.ptp(angle) <= truth.travel_rad + 2 * (2 * math.pi / 4096)
    assert np.count_nonzero(angle == angle.max()) > 100


def test_command_line_records_the_changes():
    recipe = rig.recipe_with(7, kp=600, tp=0.07)
    assert recipe.command() == "python -m fes rig --out DIR --seed 7 --kp 600 --tp 0.07"
    assert not recipe.is_thesis_truth and rig.RigRecipe(seed=3).is_thesis_truth
    with pytest.raises(KeyError):
        rig.recipe_with(1, colour=3)


@pytest.mark.slow
def test_rig_command_writes_a_loadable_folder_and_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "my-rig"
    command = ["rig", "--out", str(out), "--seed", "7", "--kp", "600", "--tp", "0.07",
               "--duration", "3"]
    assert cli.main(command) == 0, capsys.readouterr().err
    folder = data.load(out)
    assert len(folder.records("estimation")) == 2 and len(folder.records("validation")) == 1
    assert not folder.is_reference and folder.synthetic
    assert "Kp = 600" in " ".join(folder.identification[0].comments)
    before = (out / "rig.toml").read_text()
    capsys.readouterr()
    assert cli.main(command) == 2
    error = capsys.readouterr().err
    assert "already holds a rig.toml" in error and len(error.strip().splitlines()) == 1
    assert (out / "rig.toml").read_text() == before


def test_rig_without_experiments_writes_only_the_identification(tmp_path):
    """``--no-experiments`` (a chapter 3 folder, fast) gives the same logs as the full folder."""
    short = tmp_path / "short"
    recipe = rig.recipe_with(11, duration=2.0)
    lab.write_data_folder(short, recipe, experiments=False)
    assert not (short / "experiments").exists()
    folder = data.load(short)
    assert folder.experiments == {} and len(folder.identification) == 3
    files = lab.folder_files(recipe, experiments=False)
    for log in folder.identification:
        assert (short / log.name).read_text() == files[log.name]
