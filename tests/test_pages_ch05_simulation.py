"""fes.book.pages.ch05_simulation on the reference data: what each function returns, and that
each check reports a wrong input."""

from __future__ import annotations

import dataclasses

import matplotlib
import numpy as np
import pandas as pd
import pytest

matplotlib.use("Agg")

from fes import pipeline  # noqa: E402
from fes.book.notebook import Checks  # noqa: E402
from fes.book.pages import ch05_simulation as page  # noqa: E402
from fes.sim import scenarios  # noqa: E402
from conftest import axes_of  # noqa: E402


@pytest.fixture(scope="module")
def result(rig):
    return pipeline.simulations(rig)


def test_setup_values_give_the_sample_rate(rig, result):
    values = page.setup_values(rig, result)
    assert values["sample_rate_Hz"] == rig.constants.sample_rate_Hz
    assert set(values) == {"simulation_seconds", "sample_rate_Hz"}


def test_the_figures_have_their_axes(rig, result):
    assert axes_of(page.plot_references(result)) == 2
    assert axes_of(page.plot_position_part(result)) == 2
    assert axes_of(page.plot_step(result)) == 1
    assert axes_of(page.plot_noise_record(result)) == 1
    assert axes_of(page.plot_disturbance(result)) == 2
    assert axes_of(page.plot_monte_carlo(result)) == 4
    assert axes_of(page.plot_bandwidth(rig, result)) == 1


def test_the_step_reading_predicts_the_steady_state_error(rig, result):
    step = page.step_reading(rig, result)
    assert step.steady_state_predicted_N == pytest.approx(
        step.metrics.steady_state_error_N, rel=page.STEP_PREDICTION_TOLERANCE)
    values = page.step_values(step)
    assert values["step_N"] == scenarios.STEP_N
    assert values["ramp_ms"] == pytest.approx(1e3 * scenarios.STEP_N
                                              / result.setup.rate_limit_N_per_s)
    assert values["overshoot"] == pytest.approx(
        pipeline.values(rig, "sim")["sim.step_overshoot_pct"])


def test_check_step_reports_a_wrong_prediction(rig, result):
    step = page.step_reading(rig, result)
    check = Checks()
    page.check_step(check, step, True)
    assert check.failures == []
    wrong = dataclasses.replace(step, steady_state_predicted_N=2 * step.steady_state_predicted_N)
    page.check_step(check, wrong, True)
    assert len(check.failures) == 1 and "1000 |S(0)|" in check.failures[0]
    page.check_step(check, wrong, False)
    assert len(check.failures) == 1


def test_the_noise_band_and_the_record_length(result):
    assert page.noise_band_N(result) == scenarios.noise_band_N(result.runs["noise"])
    bands = page.band_by_record(result)
    assert bands.band_N.shape == bands.record_s.shape
    assert bands.hold_s == pytest.approx(scenarios.HOLD_S, rel=0.01)
    assert bands.reaching_s > bands.hold_s
    assert bands.band_N[bands.record_s >= bands.reaching_s][0] >= bands.thesis_band_N
    assert axes_of(page.plot_band_by_record(bands)) == 1


def test_disturbance_table_and_values(rig, result):
    table = page.disturbance_table(result.metrics)
    assert list(table.columns) == ["largest deviation (N)", "dies out after (s)"]
    assert set(table.index) == set(result.metrics)
    values = page.disturbance_values(rig, result)
    assert values["dev5"] == table.loc["nominal", "largest deviation (N)"]
    assert values["ff5_ratio"] == pytest.approx(
        table.loc["feedforward_5mm", "largest deviation (N)"] / values["dev5"])
    assert isinstance(values["ff5_effect"], str) and isinstance(values["ff_used"], str)


def test_move_sweep_values_read_the_sweep():
    sweep = scenarios.MoveSweep(np.array([1.0, 5.0, 7.0, 10.0, 12.0]),
                                np.array([10.0, 40.0, 50.0, 20.0, 30.0]))
    assert page.move_sweep_values(sweep) == {"move_worst_mm": 7.0, "move_dev_5": 40.0,
                                             "move_dev_10": 20.0, "move_best_mm": 10.0}


@pytest.mark.slow
def test_move_sweep_on_the_reference(rig, result):
    sweep = page.move_sweep(rig)
    moves = np.asarray(scenarios.SWEPT_MOVES_MM)
    np.testing.assert_array_equal(sweep.moves_mm, moves)
    assert sweep.deviation_N.shape == moves.shape
    five = sweep.deviation_N[moves == 5][0]
    assert five == pytest.approx(result.metrics["nominal"].disturbance_deviation_N, rel=1e-6)
    assert axes_of(page.plot_move_sweep(sweep)) == 1


def test_lead_table_and_its_check(rig, result):
    ratio = page.lead_ratio(result.setup)
    assert ratio == pytest.approx(result.setup.position_lead_m / result.setup.plant.lead_m)
    table = page.lead_table(rig, result)
    assert list(table.columns) == ["gain", "largest deviation, 5 mm (N)"]
    assert list(table.index) == list(page.LEAD_ROWS.values())
    assert table.iloc[3, 0] == pytest.approx(ratio * table.iloc[2, 0])
    assert table.iloc[0, 1] == pytest.approx(result.metrics["nominal"].disturbance_deviation_N)
    assert page.lead_values(table) == {"lead_dev_plain": table.iloc[2, 1],
                                       "lead_dev_corrected": table.iloc[3, 1]}
    check = Checks()
    page.check_lead(check, table, True)
    assert check.failures == []
    # The check reads its rows by name: swapping the two constants' deviations must fail it.
    swapped = table.copy()
    ours, corrected = page.LEAD_ROWS["ours"], page.LEAD_ROWS["corrected"]
    swapped.loc[[ours, corrected], page.LEAD_DEVIATION] = \
        table.loc[[corrected, ours], page.LEAD_DEVIATION].to_numpy()
    page.check_lead(check, swapped, True)
    assert len(check.failures) == 1


def test_monte_carlo_values(result):
    values = page.monte_carlo_values(result)
    assert values["mc_samples"] == scenarios.MONTE_CARLO_SAMPLES
    assert values["mc_unstable"] == 0 and values["mc_radius"] < 1.0
    assert values["mc_dev_max"] >= result.metrics["nominal"].disturbance_deviation_N * 0.5


def test_requirements_table_and_notes(rig, result):
    table = page.requirements_table(rig, result)
    assert list(table.columns) == ["bound", "scenario", "ours", "pass"]
    assert len(table) == len(page.REQUIREMENT_SCENARIOS) + 1
    assert table["bound"].iloc[-1] == "<= 150 N"
    results = pipeline.requirement_results(rig)
    note = page.speed_note(results)
    assert note == "" or note.startswith(" At full speed")


def test_bandwidth_values(rig, result):
    values = page.bandwidth_values(rig, result)
    assert values["bw_required_Hz"] == rig.requirements.bandwidth.bound
    assert values["bw_ratio_at_required_dB"] == pytest.approx(
        20 * np.log10(values["bw_ratio_at_required"]))
    assert values["bw_plateau_low_dB"] <= values["bw_plateau_high_dB"]
    assert values["bw_ratio_verdict"] in ("meets", "misses")
    assert values["bw_first_crossing_Hz"] == result.requirements.bandwidth_100N_Hz


def test_claims_table_and_check(rig, result):
    ledger = pipeline.ledger(rig, ("sim",))
    ids = page.claim_ids()
    assert ids and all(i.startswith(("sim.", "req.")) for i in ids)
    table = page.claims_table(ledger, ids)
    assert isinstance(table, pd.DataFrame) and set(table.index) <= set(ids)
    check = Checks()
    page.check_claims(check, ledger, result)
    assert check.failures == []
    fast = dataclasses.replace(result.setup, rate_limit_N_per_s=result.setup.rate_limit_N_per_s / 2,
                               speed_limit_m_per_s=result.setup.speed_limit_m_per_s / 2)
    page.check_claims(check, ledger, dataclasses.replace(result, setup=fast))
    assert len(check.failures) == 2
