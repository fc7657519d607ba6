"""The page module of book/ch04_design.ipynb on the reference data: what each function returns,
and that each hidden check reports a failure when fed a wrong input."""

from __future__ import annotations

import dataclasses
import types

import matplotlib
import numpy as np
import pandas as pd
import pytest

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from fes import pipeline, synthesis  # noqa: E402
from fes.book.notebook import Checks  # noqa: E402
from fes.book import lessons  # noqa: E402
from fes.book.pages import ch04_design as page  # noqa: E402


@pytest.fixture(scope="module")
def designs(rig):
    return pipeline.designs(rig)


@pytest.fixture(scope="module")
def chosen(rig):
    return rig.design.weights()


@pytest.fixture(scope="module")
def omega():
    return synthesis.analysis_grid()


@pytest.fixture(scope="module")
def cancelled(designs, chosen):
    return page.cancellation_study(designs, chosen)


@pytest.fixture(scope="module")
def disturbance(rig, designs, chosen):
    return page.disturbance_study(rig, designs, chosen)


@pytest.fixture(scope="module")
def implemented(rig, designs, chosen):
    return page.implementation(rig, designs, chosen)


@pytest.fixture(scope="module")
def bandwidth_rows(designs, omega):
    return page.bandwidths(designs, omega)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _failures(run) -> list[str]:
    check = Checks("test")
    run(check)
    return check.failures


def test_intro_and_printed_plant(rig, designs):
    found = page.intro_values(rig)
    assert found["printed_on"] == "the thesis's plant" == page.printed_on(rig)
    assert found["thesis_norm"] == pytest.approx(0.9807)
    assert 1.0 < found["plant_fn_intro"] < 100.0
    assert page.printed_warning(rig, designs.printed) is None
    other = types.SimpleNamespace(is_reference=False, constants=types.SimpleNamespace(
        nominal_process_gain_rad_per_A_s=None))
    assert "designed for another plant" in page.printed_warning(other, designs.printed)


def test_stability(designs):
    assert page.slowest_is_the_plants(designs.ours)
    assert page.stability_sentence(designs) == "All three loops are internally stable."
    assert page.slowest_sentence(designs).startswith("The slowest closed-loop poles")
    table = page.stability_table(designs)
    assert list(table.columns) == list(page.DESIGN_NAMES)
    assert all(table.loc["internally stable"])


def test_generalized_plant_and_weights(designs, chosen, omega):
    augw = page.augw_check(designs.ours.plant, chosen, designs.ours.controller)
    assert augw.generalized.nstates == 6 and augw.relative_gap < page.AUGW_RELATIVE_GAP
    template = page.w1_template_values(chosen, omega)
    assert template["w1_template_dc_N"] == pytest.approx(1000.0 * 10 ** (template["w1_template_dc_dB"] / 20))
    assert template["w1_crossing_Hz"] > 0


def test_synthesis_table_and_reading(rig, designs):
    table = page.synthesis_table(rig, designs)
    assert table.shape == (9, 3) and np.isnan(table.iloc[0, 0])
    assert page.synthesis_values(designs)["gamma_opt"] == designs.optimal.gamma
    assert "Neither equals the thesis's 0.9807" in page.bound_reading(rig, designs)
    assert page.pole_list(designs.ours.controller).count(",") == designs.ours.controller.nstates - 1
    assert 0 < page.median_relative_difference_pct(designs, synthesis.analysis_grid()) < 100


def test_check_synthesis_in_view_fails_on_a_wrong_optimum(designs):
    right = _failures(lambda c: page.check_synthesis_in_view(
        c, designs.optimal.gamma, designs.ours.controller, designs))
    wrong = _failures(lambda c: page.check_synthesis_in_view(
        c, 2 * designs.optimal.gamma, designs.printed.controller, designs))
    assert right == [] and len(wrong) == 2


def test_margins(rig, designs):
    found = page.margin_values(rig, designs)
    assert found["gm_ours"] == designs.ours.analysis.margins.gain_margin_dB
    assert set(found) >= {"plant_fn_Hz", "wpc_printed", "wgc_ours"}


def test_cancellation(cancelled, designs):
    assert cancelled.pairs["ours"].zero_gap < page.CANCELLED_GAP
    table = page.cancellation_table(cancelled)
    assert list(table.index) == ["ours", "optimal"]
    found = page.cancellation_values(cancelled)
    assert found["cancel_gap_gamma_max"] < page.CANCELLED_GAP
    assert len(found["cancel_gammas"].split(", ")) >= page.GAMMAS_THAT_MUST_SOLVE


def test_disturbance_and_remedy(rig, disturbance, cancelled, designs):
    found = page.disturbance_values(rig, disturbance, cancelled)
    assert lessons.problem("design.disturbance.peak_N_per_A", found["sp_peak"]) is None
    assert found["wrong_answer_words"] == "barely changes" and found["remedy_weight_mA"] == 10.0
    assert "±" in found["wrong_cl_pole"]
    text = page.remedy_text(rig, disturbance, designs.optimal.gamma)
    assert text.startswith("With $W_d$ = 10 mA") and "damped by the feedback" in text
    assert page.damping_of(-1 + 1j) == pytest.approx(2 ** -0.5)


def test_check_cancellation(rig, designs, cancelled, disturbance):
    assert _failures(lambda c: page.check_cancellation(c, rig, designs, cancelled, disturbance)) == []
    wrong = dataclasses.replace(cancelled, gaps=np.full(5, 1.0))
    failed = _failures(lambda c: page.check_cancellation(c, rig, designs, wrong, disturbance))
    assert failed == ["the central controller cancels the resonance at every bound tried"]


def test_stacked(designs, chosen, omega):
    stacked = synthesis.weighted_maps(designs.ours.plant, designs.ours.controller, chosen, omega)
    found = page.stacked_values(stacked)
    assert found["stack_peak"] == pytest.approx(designs.ours.analysis.closed_loop_hinf_norm, abs=1e-3)
    assert isinstance(page.stacked_figure(designs, chosen, omega), plt.Figure)


def test_check_stacked_and_bandwidths(rig, designs, chosen, omega, bandwidth_rows):
    stacked = synthesis.weighted_maps(designs.ours.plant, designs.ours.controller, chosen, omega)
    run = lambda bound: (lambda c: page.check_stacked_and_bandwidths(  # noqa: E731
        c, rig, designs, stacked, bound, chosen, omega, bandwidth_rows))
    assert _failures(run(0.1)) == []
    assert _failures(run(10.0)) == ["the optimum lies above the lower bound the weights set at "
                                    "zero frequency"]


def test_prefilter_and_bandwidths(designs, chosen, omega, bandwidth_rows):
    study = page.prefilter_study(designs.ours.plant, designs.ours.controller, chosen)
    found = page.prefilter_values(study)
    assert found["prefilter_jump"] == pytest.approx(400.0, rel=1e-6)
    assert found["closed_rate_with_f"] < found["closed_rate_without_f"]
    assert list(page.bandwidth_table(bandwidth_rows).index) == list(page.DESIGN_NAMES)
    low, high = page.tracking_plateau_dB(designs, chosen, omega)
    assert lessons.problem("design.tracking.plateau_low_dB", low) is None
    assert lessons.problem("design.tracking.plateau_high_dB", high) is None
    assert low < page.HALF_POWER_DB < high
    values = page.bandwidth_values(designs, chosen, omega, bandwidth_rows)
    assert lessons.problem("design.prefilter.bandwidth_Hz", values["prefilter_bw"]) is None


def test_nine_maps_and_optimal(rig, designs, chosen, omega, bandwidth_rows):
    table = page.nine_maps_table(designs, chosen, omega)
    assert table.shape == (9, 5) and table.loc["d to y", "what it shows"].startswith("S P")
    found = page.optimal_values(rig, designs, bandwidth_rows)
    assert found["wb_optimal"] == bandwidth_rows["optimal"].sensitivity_Hz
    assert isinstance(page.nine_maps_figure(rig, designs, chosen, omega), plt.Figure)


def test_figures_are_returned(rig, designs, chosen, omega, disturbance, implemented):
    values = pipeline.compute_values(rig, ("model", "design"))
    figures = [page.loop_diagram(), page.gain_erodes_figure(designs.ours),
               page.weights_figure(chosen), page.controllers_compared_figure(designs, omega),
               page.loop_gain_figure(designs, omega), page.nyquist_figure(designs, omega),
               page.disturbance_figure(disturbance, designs.ours.plant),
               page.prefilter_figure(page.prefilter_study(designs.ours.plant,
                                                          designs.ours.controller, chosen)),
               page.tracking_figure(designs, chosen, omega),
               page.central_vs_optimal_figure(designs, omega),
               page.implementation_figure(rig, implemented),
               page.feedforward_figure(rig, designs, values)]
    for figure in figures:
        assert isinstance(figure, plt.Figure) and figure.axes[0].get_title()


def test_gamma_sweep_and_its_check(rig, designs, chosen):
    sweep = page.gamma_sweep(rig)
    assert len(sweep.table) == len(page.GAMMA_SWEEP_FACTORS)
    layer = pipeline.gamma_sweep(rig)  # the stage the page reads, computed once per run
    assert layer.factors[0] > 1.0 and layer.gamma[0] > designs.optimal.gamma
    np.testing.assert_array_equal(sweep.table.index, layer.factors)
    np.testing.assert_array_equal(sweep.table["PM (deg)"], layer.phase_margin_deg)
    np.testing.assert_array_equal(sweep.table["fastest pole, W3's aside (rad/s)"],
                                  layer.fastest_pole_rad_s)
    found = page.sweep_values(sweep)
    assert found["far_gm"] == pytest.approx(found["h2_gm"], abs=page.H2_LIMIT_TOLERANCE)
    assert _failures(lambda c: page.check_gamma_sweep(c, rig, sweep)) == []
    flipped = dataclasses.replace(sweep, table=sweep.table.iloc[::-1])
    assert len(_failures(lambda c: page.check_gamma_sweep(c, rig, flipped))) >= 2


def test_implementation_and_check_design(rig, designs, implemented, chosen):
    found = page.implementation_values(designs, implemented)
    assert found["discrete_error_20Hz_pct"] < 100 * page.DISCRETE_ERROR_20HZ
    assert implemented.reduced.nstates == designs.ours.controller.nstates - 1
    augw = page.augw_check(designs.ours.plant, chosen, designs.ours.controller)
    assert _failures(lambda c: page.check_design(c, rig, designs, augw, implemented)) == []
    wrong = dataclasses.replace(augw, relative_gap=1.0)
    assert len(_failures(lambda c: page.check_design(c, rig, designs, wrong, implemented))) == 1


def test_sampled_loops(rig):
    loops = pipeline.sampled_loops(rig)
    table = page.sampled_table(loops)
    assert list(table.index) == list(page.SAMPLED_LOOP_NAMES)
    found = page.sampled_values(rig, loops)
    assert found["sampled_gm"] == loops.held.gain_margin_dB and "sample_rate_sentence" in found
    assert _failures(lambda c: page.check_sampled_loop(c, rig, loops)) == []
    swapped = dataclasses.replace(loops, held=loops.delayed, delayed=loops.held)
    assert _failures(lambda c: page.check_sampled_loop(c, rig, swapped))


def test_rounding_and_its_check(rig, designs):
    study = page.rounding_study(rig, designs.ours.plant)
    assert list(study.rows.index) == list(page.ROUNDING_DIGITS)
    found = page.rounding_values(study)
    assert found["poly4_pole"] > 1.0 and found["poly4_where"].startswith("outside")
    assert _failures(lambda c: page.check_rounding(c, rig, study)) == []
    wrong = dataclasses.replace(study, single_precision_error_N=1.0)
    assert len(_failures(lambda c: page.check_rounding(c, rig, wrong))) == 1


def test_spec_design_and_its_check(rig, designs, chosen, omega):
    spec = page.spec_design(rig, designs, chosen, omega)
    found = page.spec_values(spec)
    assert found["spec_ms"] <= page.SPEC_PEAK_SENSITIVITY and found["spec_wb"] >= page.SPEC_BANDWIDTH_Hz
    assert _failures(lambda c: page.check_spec_design(c, rig, spec)) == []
    table = spec.table.copy()
    table.loc["Ms", "W1 from the specifications"] = 3.0
    assert len(_failures(lambda c: page.check_spec_design(
        c, rig, dataclasses.replace(spec, table=table)))) == 1


def test_feedforward_and_claims(rig, designs):
    values = pipeline.compute_values(rig, ("model", "design"))
    found = page.feedforward_values(rig, designs, values)
    assert found["fs_dc"] == designs.feedforward_thesis.dc_gain
    ids = page.design_claim_ids()
    assert ids and all(i.startswith(("design.", "ff.")) for i in ids)
    table = page.claims_table(pipeline.ledger(rig, ("model", "design")))
    assert isinstance(table, pd.DataFrame) and set(table.index) <= set(ids)


def test_glue_all_is_the_notebook_helpers():
    from fes.book import notebook

    assert page.glue_all is notebook.glue_all


def test_friction_and_tracking(rig, designs, chosen, omega):
    assert 0 < page.friction_current_A(rig) < 1
    responses = page.tracking_responses(designs, chosen, omega)
    assert set(responses) == {"printed", "ours"}
    assert abs(responses["ours"][0]) == pytest.approx(1.0, abs=0.01)
