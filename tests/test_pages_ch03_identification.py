"""The page module of book/ch03_identification.ipynb on the reference data: what each function
returns, and that each check reports a failure when fed a wrong input."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from test_pages_ch03_model import figure_texts, ledger  # noqa: E402, F401 (fixtures)

from fes import pipeline  # noqa: E402
from fes.book.notebook import Checks  # noqa: E402
from fes.book.pages import ch03_identification as page  # noqa: E402
from fes.modelling import ident  # noqa: E402


@pytest.fixture(scope="module")
def result(rig):
    return pipeline.identification(rig)


@pytest.fixture(scope="module")
def first_record(rig):
    return rig.records("estimation")[0]


@pytest.fixture(scope="module")
def cost(rig, result, first_record):
    return page.output_error_cost_grid(first_record, result.linear, rig.constants.sample_time_s)


def test_logs_origin_and_table(rig):
    assert "**synthetic**" in page.logs_origin(rig).data
    table = page.logs_table(rig)
    assert len(table) == len(rig.identification)
    assert set(table["role"]) == {"estimation", "validation"}
    assert table["made by"].str.len().min() > 0  # the virtual rig names its command


def test_logs_origin_says_measured_or_none():
    measured = SimpleNamespace(synthetic=False, is_reference=False,
                               identification=(SimpleNamespace(synthetic=False),))
    assert "measured logs of this folder" in page.logs_origin(measured).data
    empty = SimpleNamespace(synthetic=False, is_reference=False, identification=())
    assert page.logs_origin(empty).data.startswith("**No identification logs")


def test_input_candidates(rig):
    time_s, candidates = page.input_candidates(rig.constants.sample_rate_Hz)
    assert list(candidates) == ["impulse", "step", "sine, 10 Hz", "white noise", "RBS, 0-50 Hz"]
    assert all(signal.shape == time_s.shape for signal in candidates.values())
    assert set(np.unique(candidates["RBS, 0-50 Hz"])) == {-1.0, 1.0}
    assert candidates["impulse"].sum() == 1.0


def test_command_spectrum(rig, first_record):
    spectrum = page.command_spectrum(first_record, rig.constants.sample_rate_Hz)
    assert 0 < spectrum.half_power_Hz <= spectrum.ninety_power_Hz
    glued = spectrum.glued
    assert glued["rbs_levels"] == np.max(np.abs(first_record["current_cmd_A"]))
    assert glued["rbs_switches"] > 0


def test_cost_grid_is_least_next_to_the_fit(result, cost):
    shape = (page.COST_GRID_POINTS, page.COST_GRID_POINTS)
    assert cost.cost_rad2.shape == shape
    assert np.all(cost.cost_rad2 > 0)
    assert cost.fit_gain_rad_per_A_s == result.linear.process_gain_rad_per_A_s
    check = Checks("test")
    page.check_cost_minimum(check, cost)
    assert check.failures == []
    page.check_cost_minimum(check, dataclasses.replace(
        cost, fit_gain_rad_per_A_s=1.5 * cost.fit_gain_rad_per_A_s))
    assert len(check.failures) == 1 and "least value" in check.failures[0]


def test_cost_grid_is_the_sum_of_squared_output_errors(rig, result, first_record, cost):
    from fes.modelling import ident

    fitted = result.linear.records[0]
    row, column = 7, 30
    simulated = (cost.gains_rad_per_A_s[column]
                 * ident.unit_response(cost.time_constants_s[row],
                                       first_record["current_cmd_A"] + fitted.input_offset_A,
                                       rig.constants.sample_time_s)
                 + fitted.initial_angle_rad)
    expected = np.sum((first_record["motor_angle_rad"] - simulated) ** 2)
    assert cost.cost_rad2[row, column] == pytest.approx(expected, rel=1e-9)


def test_precision_sentence_names_the_less_precise_parameter(result):
    fit = result.linear
    sentence = page.precision_sentence(fit)
    errors = fit.standard_errors
    less_precise = ("time constant" if errors["Tp1"] / fit.process_time_constant_s
                    > errors["Kp"] / fit.process_gain_rad_per_A_s else "gain")
    assert sentence.startswith(f"On these records the {less_precise} is the less precisely")


def test_estimate_and_score_tables(result):
    estimates = page.estimates_table(result).data
    assert list(estimates.index[:2]) == ["joint, with friction", "joint, linear (the thesis's)"]
    assert len(estimates) == 2 + len(result.per_record)
    assert estimates.loc["joint, linear (the thesis's)", "friction (N m)"] == 0.0
    assert estimates.loc["joint, with friction", "friction (N m)"] == pytest.approx(
        result.friction_torque_Nm)
    scores = page.scores_table(result).data
    assert len(scores) == len(result.model.records) + len(result.validation)
    assert list(scores["role"]).count("validation") == len(result.validation)


def test_glues_are_the_results_numbers(result):
    glued = page.estimate_glues(result, "source")
    assert glued["kp"] == result.process_gain_rad_per_A_s
    assert glued["linear_bias_pct"] < 0  # friction read as damping lowers the linear gain
    assert glued["source"] == "source"
    assert page.inertia_damping_glues(result) == {
        "B": result.damping_N_m_s, "B_se": result.damping_se_N_m_s,
        "J": result.inertia_kg_m2, "J_se": result.inertia_se_kg_m2}
    validation = page.validation_glues(result)
    assert validation["val_name"] == result.validation[0].name
    empty = page.validation_glues(dataclasses.replace(result, validation=()))
    assert empty["val_name"] == "(none)" and np.isnan(empty["val_vaf"])
    residual = page.residual_glues(result)
    assert 0 < residual["band"] < abs(residual["auto_lag1"]) <= 1


def test_thesis_vaf():
    """vaf_as_fit_pct itself is tested in tests/test_ident.py."""
    assert page.vaf_as_fit_pct is ident.vaf_as_fit_pct
    assert 0 < page.thesis_vaf_pct() < 100


def test_frequency_response_check(rig, result, first_record):
    comparison = page.frequency_response_check(first_record, result.model,
                                               rig.constants.sample_rate_Hz)
    frequency = comparison.estimate.frequency_Hz
    assert comparison.discrete_rad_per_A.shape == comparison.continuous_rad_per_A.shape == \
        frequency.shape
    glued = comparison.glued
    assert glued["frf_max_gap_pct"] >= 0
    assert page.COHERENCE_TRUSTED <= glued["coherence_min"] <= 1


def test_figures_have_titles_labels_and_legends(rig, result, cost, first_record):
    rate = rig.constants.sample_rate_Hz
    comparison = page.frequency_response_check(first_record, result.model, rate)
    figures = {
        "Amplitude spectrum": page.input_candidates_figure(rate),
        "Its amplitude spectrum": page.command_spectrum_figure(
            page.command_spectrum(first_record, rate)),
        "Output-error cost, linear model, record 1 (log10)": page.cost_figure(cost),
        "Two ways to score the same residual": page.vaf_fit_figure(result, 97.3),
        "Residual autocorrelation": page.residual_tests_figure(result),
        "Current to angle: data against model": page.frequency_response_figure(comparison),
        f"Validation: {result.validation[0].name}": page.validation_figure(result),
    }
    for title, figure in figures.items():
        assert title in figure_texts(figure)
    measured = page.measured_simulated_figure(result)
    assert len(measured.axes) == 3
    assert f"{result.model.records[0].name}: measured and simulated" in figure_texts(measured)
    empty = page.validation_figure(dataclasses.replace(result, validation=()))
    assert "No validation record in this data folder" in figure_texts(empty)
    matplotlib.pyplot.close("all")


def test_claims_table_and_readings(ledger):
    table = page.identification_claims_table(ledger)
    assert set(table.index) == set(page.IDENTIFICATION_CLAIMS)
    assert page.truth_reading(True).data.startswith("On the reference data")
    assert page.truth_reading(False).data.startswith("These are your rig's parameters")


def test_check_identification_holds_and_fails(ledger, result):
    check = Checks("test")
    page.check_identification(check, ledger, result, True)
    assert check.failures == []
    model = result.model
    wrong_model = dataclasses.replace(model, parameters={**model.parameters,
                                                         "Kp": 1.1 * model.parameters["Kp"]})
    wrong = dataclasses.replace(result, model=wrong_model, warnings=("a warning",))
    page.check_identification(check, ledger, wrong, True)
    assert len(check.failures) == 2
    page.check_identification(check, ledger, wrong, False)  # no truth to recover elsewhere
    assert len(check.failures) == 2


def fake_study(rms: float, vaf_1: float, vaf_2: float, gain: float, friction_gain: float):
    """A stand-in for one WanderingLoadFit."""
    records = (SimpleNamespace(vaf_pct=vaf_1), SimpleNamespace(vaf_pct=vaf_2))
    linear = SimpleNamespace(records=records, process_gain_rad_per_A_s=gain,
                             process_time_constant_s=0.06)
    return SimpleNamespace(load_torque_rms_Nm=rms, linear=linear,
                           with_friction=SimpleNamespace(process_gain_rad_per_A_s=friction_gain))


def test_check_wandering_fails_on_a_wrong_study():
    from fes.bench import virtual_rig

    truth = virtual_rig.RigRecipe(seed=page.WANDERING_SEED).truth.process_gain_rad_per_A_s
    right = (fake_study(0.0, 99.99, 99.99, truth, truth),
             fake_study(0.02, 97.0, 80.0, 0.8 * truth, 0.8 * truth))
    check = Checks("test")
    page.check_wandering(check, right)
    assert check.failures == []
    assert page.wandering_glues(right)["wander_rms"] == 0.02
    assert list(page.wandering_table(right)["VAF % record 2, linear"]) == [99.99, 80.0]
    spoiled_nothing = (right[0], fake_study(0.02, 97.0, 97.0, truth, 1.1 * truth))
    page.check_wandering(check, spoiled_nothing)
    assert len(check.failures) == 3
    never_reached = (right[0],)
    page.check_wandering(check, never_reached)
    assert len(check.failures) == 4
    assert np.isnan(page.wandering_glues(never_reached)["wander_vaf"])


@pytest.mark.slow
def test_wandering_study_keeps_its_lesson():
    studies = page.wandering_load_study()
    assert [study.load_torque_rms_Nm for study in studies] == list(page.WANDERING_RMS_NM)
    table = page.wandering_table(studies)
    assert list(table.index) == list(page.WANDERING_RMS_NM)
    check = Checks("test")
    page.check_wandering(check, studies)
    assert check.failures == []
    assert not np.isnan(page.wandering_glues(studies)["wander_kp"])


def test_band_exercise_glues():
    glued = page.band_exercise_glues()
    rate = glued["band_exercise_rate"]
    assert glued["band_exercise_narrow"] == f"{0.01 * rate:.3g} and {0.0025 * rate:.3g} Hz"
    assert glued["band_exercise_top"]


def test_glue_all_glues_each(monkeypatch):
    from fes.book import notebook

    glued = {}
    monkeypatch.setattr(notebook, "glue", lambda name, value: glued.__setitem__(name, value))
    page.glue_all({"a": 1.0, "b": "text"})
    assert glued == {"a": 1.0, "b": "text"}


def test_the_vaf_reading_follows_the_ledger(ledger):
    """The 'cleaner than a real bench' paragraph only where our VAF is above the thesis's, the
    'differs' only where the ledger records one."""
    text = page.vaf_reading(ledger, synthetic=True)
    found = next(r for r in ledger.results if r.claim.id == "ident.vaf")
    assert ("cleaner than a real bench" in text) == (found.ours > page.thesis_vaf_pct())
    assert ("`differs`" in text) == (found.outcome == "differs" and found.ours > page.thesis_vaf_pct())
    lower = dataclasses.replace(found, ours=page.thesis_vaf_pct() - 1.0)
    other = dataclasses.replace(ledger, results=(lower,))
    assert "no more than" in page.vaf_reading(other, synthetic=True)
    assert page.vaf_reading(ledger, synthetic=False).startswith("These are measured logs")
    missing = dataclasses.replace(ledger, results=())
    assert page.vaf_reading(missing, synthetic=True) == ""
