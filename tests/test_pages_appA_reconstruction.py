"""fes.book.pages.appA_reconstruction: the recovered lead and spring, and which controller the
thesis printed, on the thesis reference folder."""

from __future__ import annotations

import dataclasses

import matplotlib.pyplot as plt
import numpy as np
import pytest

from fes import data, pipeline
from fes.book import lessons
from fes.book.notebook import Checks
from fes.book.pages import appA_reconstruction as page
from fes.design import synthesis


@pytest.fixture(scope="module")
def steps():
    """Each step of the appendix, in its order, as the notebook runs them."""
    rig = data.load(data.DEFAULT_DATA_DIR)
    thesis, printed = pipeline.plants(rig).thesis, synthesis.printed_controller()
    pair = page.zero_pair(printed, thesis)
    match = page.central_match(thesis, printed)
    return {"rig": rig, "thesis": thesis, "printed": printed, "pair": pair,
            "fit": page.lead_fit(printed, thesis, pair.stiffness_product_N_m),
            "spring": page.spring_on_curve(rig, printed, thesis, pair.stiffness_product_N_m),
            "rounding": page.rounding_study(rig), "ledger": pipeline.ledger(rig),
            "match": match, "best": page.gamma_match(match)}


def test_the_thesis_numbers_quoted():
    assert page.thesis_gamma_bound() == 0.9807
    assert page.thesis_margins() == (10.3, 38.6)
    assert page.opening_glue() == {"thesis_gm": 10.3, "thesis_pm": 38.6,
                                   "gamma_bound_text": 0.9807}


def test_the_zero_pair_gives_the_pinned_stiffness_product(steps):
    pair, pinned = steps["pair"], lessons.pinned()
    assert pair.zero.real == pytest.approx(pinned["reconstruction.zero_real_rad_s"], rel=1e-9)
    assert pair.zero.imag == pytest.approx(pinned["reconstruction.zero_imag_rad_s"], rel=1e-9)
    assert pair.stiffness_product_N_m == pytest.approx(
        pinned["reconstruction.stiffness_product_N_m"], rel=1e-9)
    assert pair.omega_n_squared == pytest.approx(abs(pair.zero) ** 2)
    table = pair.table()
    assert len(table) == len(pair.zeros)
    assert list(table["real (rad/s)"]) == sorted(table["real (rad/s)"])
    assert set(pair.glued()) == {"zero_re", "zero_im", "omega_n_sq", "J_thesis", "k_l2"}


def test_the_margins_are_met_best_at_5_mm(steps):
    fit = steps["fit"]
    assert fit.best_lead_m == pytest.approx(5e-3)
    assert fit.mismatch.shape == page.LEADS_M.shape
    table = fit.table()
    assert list(table.index) == pytest.approx([3.0, 3.5, 4.0, 4.5, 5.0, 5.5, 6.0, 6.5, 7.0])
    assert fit.glued() == {"best_lead_mm": pytest.approx(5.0)}
    figure = page.lead_fit_figure(fit)
    assert figure.axes[0].get_title() == "Which lead gives the thesis's margins?"
    plt.close(figure)


def test_the_rig_files_spring_lies_on_the_curve(steps):
    spring = steps["spring"]
    assert spring.lead_m == 5e-3
    assert abs(spring.rig_offset) < page.ON_CURVE_TOLERANCE
    table = spring.table()
    assert len(table) == len(page.SPRING_FACTORS)
    middle = table.iloc[2]
    assert middle["GM (dB)"] == pytest.approx(10.3, abs=0.05)
    assert middle["PM (deg)"] == pytest.approx(38.6, abs=0.05)


def test_the_interval_over_every_rounding(steps):
    rounding = steps["rounding"]
    glued = page.interval_glue(rounding, steps["rig"].constants.force_lead_m)
    assert glued["lead_min_mm"] < glued["nominal_lead_min_mm"] < 5.0 < glued[
        "nominal_lead_max_mm"] < glued["lead_max_mm"]
    assert glued["rounded_numbers"] == len(rounding.numbers)
    assert glued["nominal_spread_pct"] < glued["lead_spread_pct"]
    effects = page.rounding_effects(rounding)
    assert effects.index[0] == glued["largest_effect_name"]
    assert list(effects["PM per half unit (deg)"].abs()) == sorted(
        effects["PM per half unit (deg)"].abs(), reverse=True)


def test_the_claims_that_depend_on_the_lead(steps):
    results = page.interval_results(steps["ledger"])
    glued = page.interval_claims_glue(results)
    assert glued["interval_claims"] == len(results) > 0
    assert 0 < glued["consistent_claims"] < len(results)
    table = page.interval_claims_table(results)
    assert table.index.name == "claim" and page.GM_CLAIM in table.index


def test_the_printed_controller_is_the_central_one(steps):
    match, best = steps["match"], steps["best"]
    low, high = page.GAMMA_OPTIMAL_RANGE
    assert low < match.gamma_optimal < high
    assert np.max(match.pole_distance) < page.POLE_MATCH_TOLERANCE
    assert len(match.pole_table()) == len(match.printed_poles)
    assert best.bound_mismatch == pytest.approx(np.max(match.pole_distance))
    assert best.mismatch < best.bound_mismatch
    assert abs(best.offset) < page.GAMMA_MATCH_TOLERANCE
    figure = page.central_figure(match)
    assert figure.axes[0].get_title() == "The printed controller is the central controller"
    plt.close(figure)


def test_the_checks_hold_and_fail_on_wrong_inputs(steps):
    check = Checks("test")
    page.check_interval(check, steps["rig"], steps["spring"], steps["rounding"], steps["ledger"])
    page.check_reconstruction(check, steps["rig"], steps["pair"], steps["fit"], steps["match"],
                              steps["best"])
    assert check.failures == []

    off_curve = dataclasses.replace(steps["spring"],
                                    rig_spring_N_per_m=1.01 * steps["spring"].rig_spring_N_per_m)
    check = Checks("test")
    page.check_interval(check, steps["rig"], off_curve, steps["rounding"], steps["ledger"])
    assert check.failures == ["the rig file's spring lies on the zero pair's curve at its lead"]

    pair = dataclasses.replace(steps["pair"], stiffness_product_N_m=9.0)
    fit = dataclasses.replace(steps["fit"], thesis_gm_dB=8.0, thesis_pm_deg=30.0)
    best = dataclasses.replace(steps["best"], gamma=1.1)
    check = Checks("test")
    page.check_reconstruction(check, steps["rig"], pair, fit, steps["match"], best)
    assert len(check.failures) == 3
    assert any("reconstruction.stiffness_product_N_m" in failure for failure in check.failures)


def test_exercise_a2s_statements_are_checked():
    rounding = {name: {"GM (dB)": gm, "PM (deg)": pm, "gain crossover (rad/s)": 900.0,
                       "phase crossover (rad/s)": 2000.0, "zero-to-pole gap (relative)": gap}
                for name, gm, pm, gap in (("as printed", 10.35, 38.6, 0.004),
                                          ("3 digits", 10.3, 38.2, 0.05))}
    probe, change = np.array([50.0, 900.0, 2000.0]), np.array([0.4, 0.01, 0.02])
    glued = page.exercise_a2_glue(rounding, probe, change)
    assert glued["a2_gm_shift"] == pytest.approx(0.05)
    assert glued["a2_change_crossover_pct"] == pytest.approx(2.0)
    assert glued["a2_resonance"] == 50.0
    check = Checks("test")
    page.check_exercise_a2(check, probe, change)
    assert check.failures == []
    check = Checks("test")
    page.check_exercise_a2(check, np.array([500.0, 900.0, 2000.0]), np.array([0.05, 0.01, 0.02]))
    assert len(check.failures) == 2
