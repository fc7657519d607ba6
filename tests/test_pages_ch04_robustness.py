"""The page module of ch04_robustness on the reference data: values, tables, figures and checks."""

from __future__ import annotations

import dataclasses

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from fes import pipeline  # noqa: E402
from fes.book.pages import ch04_robustness as page  # noqa: E402
from fes.design import sampled  # noqa: E402
from conftest import failed  # noqa: E402


@pytest.fixture(scope="module")
def reports(rig):
    return page.reports(rig)


@pytest.fixture(scope="module")
def ours(rig):
    plants, designs = pipeline.plants(rig), pipeline.designs(rig)
    return plants.ours, plants.uncertainty, designs


@pytest.fixture(scope="module")
def hand():
    return page.rank_one_examples()


@pytest.fixture(scope="module")
def delays(ours, rig):
    return page.sampled_delays(ours[2], rig.constants.sample_time_s)


def title_of(figure) -> str:
    title = figure.axes[0].get_title()
    plt.close(figure)
    return title


def test_printed_label_names_the_plant():
    assert "thesis's plant" in page.printed_label(True)
    assert "this rig's plant" in page.printed_label(False)


def test_glue_all_is_the_notebook_helpers():
    from fes.book import notebook

    assert page.glue_all is notebook.glue_all


def test_uncertainty_table(ours):
    plant, uncertainty, _ = ours
    table = page.uncertainty_table(plant, uncertainty)
    assert list(table.index) == ["torque constant kt", "viscous damping B", "spring constant k"]
    np.testing.assert_allclose(table["relative uncertainty (%)"], 100 * uncertainty.weights)
    assert table.loc["spring constant k", "nominal (ours)"] == plant.spring_constant_N_per_m


def test_lft_closure_gap(ours):
    plant, uncertainty, _ = ours
    assert page.lft_closure_gap(plant, uncertainty) < page.EXACT_TOLERANCE


def test_perturbed_loops_figure(ours):
    plant, uncertainty, designs = ours
    figure = page.perturbed_loops_figure(plant, uncertainty, designs.ours.controller)
    labels = figure.axes[0].get_legend_handles_labels()[1]
    assert "nominal" in labels and "critical point -1" in labels
    assert title_of(figure) == "Perturbed loops L_p = P_p K"


def test_rank_one_examples_agree(hand):
    table = hand.table
    assert list(table.index) == [page.REAL_CASE, page.MIXED_CASE, page.COMPLEX_CASE]
    np.testing.assert_allclose(table["exact (rank-one formula)"], table["by hand"], rtol=1e-9)
    assert (table["|det(I - M Delta)| at the hand Delta"] < 1e-9).all()
    assert page.mixed_gap_pct(hand) > 1.0
    assert failed(page.check_hand_values, hand) == []


def test_check_hand_values_reports_a_wrong_hand_value(hand):
    table = hand.table.copy()
    table.loc[page.REAL_CASE, "by hand"] *= 1.1
    wrong = dataclasses.replace(hand, table=table)
    assert any("rank-one formula" in line for line in failed(page.check_hand_values, wrong))


def test_scaling_study(hand):
    study = page.scaling_study(hand)
    assert len(study.ratios) == len(page.SCALING_EPSILONS)
    assert study.ratios[-1] < 1 + page.SINGULAR_D_GAP and study.lmi_eigenvalue < 0
    assert study.ab13md_mu / study.exact_mu > page.MIXED_GAP_MIN
    assert page.scaling_summary(study).startswith("AB13MD stops at D = diag(")
    assert failed(page.check_scalings, study, hand) == []
    wrong = dataclasses.replace(study, lmi_eigenvalue=1.0, ab13md_mu=0.0)
    assert len(failed(page.check_scalings, wrong, hand)) == 2


def test_reports_and_sweep_values(rig, reports):
    assert set(reports) == set(pipeline.DESIGNS)
    stability, performance = reports["ours"].stability, reports["ours"].performance
    values = page.sweep_values(rig, stability, performance)
    assert list(values) == ["sweep_seconds", "sweep_points", "coarse_points"]
    assert values["sweep_points"] == stability.omega_rad_s.size + performance.omega_rad_s.size
    assert values["coarse_points"] == 500


def test_mu_figures(reports, ours):
    plant, uncertainty, designs = ours
    stability, performance = reports["ours"].stability, reports["ours"].performance
    figure = page.stability_mu_figure(stability)
    assert len(figure.axes[0].get_legend().get_texts()) == 4
    assert title_of(figure) == "Robust stability: mu of M = N11"
    assert title_of(page.performance_mu_figure(performance)).startswith("Robust performance")
    figure = page.performance_discs_figure(plant, uncertainty, designs.ours.controller,
                                           designs.ours.weights, performance)
    labels = figure.axes[0].get_legend_handles_labels()[1]
    assert labels[0].endswith("(worst case)") and len(labels) == 6
    assert title_of(figure) == "Performance discs and perturbed loops"


def test_critical_frequency(reports, ours):
    import slycot

    from fes.design import robust
    plant, uncertainty, designs = ours
    stability = reports["ours"].stability
    critical = np.array([stability.critical_frequency_rad_s])
    m = robust.interconnection(plant, uncertainty, designs.ours.controller, designs.ours.weights,
                               critical)[0, :3, :3]
    mu = slycot.ab13md(m, np.array([1, 1, 1]), np.array([1, 1, 1]))[0]
    assert page.critical_summary(stability, m, mu).startswith(f"at {critical[0]:.2f} rad/s")
    assert failed(page.check_critical, stability, m, mu) == []
    assert len(failed(page.check_critical, stability, m, 2 * np.linalg.norm(m, 2))) == 2


def test_stability_report(reports):
    stability = reports["ours"].stability
    pole = page.pole_nearest_axis(stability)
    assert abs(pole.real) < page.AXIS_POLE_TOLERANCE * abs(pole)
    values = page.stability_values(stability)
    assert values["rs_times"] == stability.margin_upper_pct / 100
    assert values["rs_pole_imag"] == abs(pole.imag)
    table = page.report_table(reports, page.printed_label(True), "stability")
    assert list(table.columns) == ["thesis (section 4.7.3)", "printed controller, thesis's plant",
                                   "our central controller, our plant"]
    assert table.loc["stability margin, lower bound (%)", "our central controller, our plant"] \
        == stability.margin_lower_pct


def test_performance_report(rig, reports, ours):
    performance = reports["ours"].performance
    table = page.report_table(reports, "printed", "performance")
    assert table.loc["worst-case gain at 100 %", "our central controller, our plant"] \
        == performance.worst_gain
    values = page.performance_values(rig, ours[2], reports)
    assert list(values)[:3] == ["rp_margin", "rp_gain", "rp_freq"]
    assert values["plant_resonance_rad_s"] == page.resonance_rad_s(ours[0]) > 0
    assert values["rp_nearer"].startswith("nearer")
    with pytest.raises(KeyError):
        page.report_table(reports, "printed", "delay")
    conditions = page.conditions_table(reports, ours[2], "printed")
    assert conditions.shape == (4, 2)


def test_printed_controller_sentence(reports):
    assert "thesis draws the same" in page.printed_controller_sentence(reports, True)
    assert "not a controller for this rig" in page.printed_controller_sentence(reports, False)


def test_brute_force_table(rig, reports):
    brute = pipeline.brute_force(rig)
    table = page.brute_force_table(reports["ours"].stability, reports["ours"].performance, brute)
    assert table.loc["robust stability", "brute force: first failure (%)"] == 100 * brute.stability


def test_friction_damping_values(rig, ours):
    values = page.friction_damping_values(rig, ours[0])
    assert values["bdf_force_N"] == page.FORCE_AMPLITUDE_N
    assert values["bdf_angle_mrad"] > 0 and values["bdf_ratio"] > 1


def test_sampled_delays(delays, ours):
    """The page's wrapper gives fes.design.sampled.sampled_delays our design (tested there)."""
    ours_design = ours[2].ours
    assert delays == sampled.sampled_delays(ours_design.plant, ours_design.controller,
                                            delays.sample_time_s,
                                            ours_design.analysis.margins.delay_margin_s)
    assert delays.failed == delays.survived + 1 and delays.shown == delays.survived
    assert type(page.sampled_delay_table(delays)).__name__ == "Styler"
    values = page.sampled_delay_values(delays, ours[2])
    assert values["samples_failed"] == 3 and values["failed_pole"] >= 1.0


def test_delay_study(rig, delays, ours):
    delay = pipeline.delay_study(rig)
    assert title_of(page.delay_mu_figure(delay)).startswith("Robust stability with a ")
    tight = page.tight_index(delay)
    assert abs(delay.cover_ratio[tight] - 1) < page.EXACT_TOLERANCE
    values = page.delay_values(delay, ours[2])
    assert values["exact_margin_both"] == delay.exact.margin_pct("both")
    assert values["joint_verdict"].startswith("so the loop is")
    assert failed(page.check_delay, delay, delays, True) == []
    wrong = dataclasses.replace(delay, cover_ratio=delay.cover_ratio - 0.5,
                                exact=delay.first_order)
    assert len(failed(page.check_delay, wrong, delays, False)) >= 3
    lost = dataclasses.replace(delays, survived=1)
    assert len(failed(page.check_delay, delay, lost, True)) == 2


def test_optimal_and_claims(rig, reports, ours):
    values = page.optimal_values(ours[2], reports)
    assert values["opt_gamma"] == ours[2].optimal.gamma
    table = page.optimal_table(reports)
    assert table.loc["performance margin (%)", "optimal"] \
        == reports["optimal"].performance.margin_lower_pct
    ids = page.robust_claim_ids()
    assert ids and all(i.startswith("robust.") for i in ids)
    ledger = pipeline.ledger(rig, ("robust",))
    assert set(page.claims_table(ledger).index) <= set(ids)


def test_check_against_brute_force(rig, reports):
    brute = pipeline.brute_force(rig)
    assert failed(page.check_against_brute_force, 0.0, reports, brute) == []
    wrong = dataclasses.replace(brute, stability=10 * brute.stability, performance=0.0)
    assert len(failed(page.check_against_brute_force, 1.0, reports, wrong)) == 3
