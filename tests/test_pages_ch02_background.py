"""fes.book.pages.ch02_background: each demonstration of chapter 2 and its hidden check."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fes import data
from fes.book.notebook import Checks
from fes.book.pages import ch02_background as page


@pytest.fixture(scope="module")
def demos():
    """Every demonstration on the reference data, in the page's order."""
    plant = page.demo_plant(data.load())
    rng = page.demo_rng()
    unitary = page.unitary_demo(rng)
    svd = page.svd_demo(rng)
    hinf = page.hinf_demo(plant)
    closed_loop = page.lft_demo(plant, hinf.omega_rad_s)
    scan = page.small_gain_scan(closed_loop.loop_gain)
    margins = page.margins_demo(closed_loop.loop_gain, scan)
    return {"unitary": unitary, "svd": svd, "hinf": hinf, "lft": closed_loop, "scan": scan,
            "margins": margins}


def test_residues_without_inverse():
    assert page.elements_without_inverse(5) == []
    assert page.elements_without_inverse(6) == [2, 3, 4]
    assert page.elements_without_inverse(8) == [2, 4, 6]


def test_the_qr_factor_is_unitary(demos):
    unitary = demos["unitary"]
    assert unitary["max |U*U - I|"] < 1e-14
    assert unitary["|det U|"] == pytest.approx(1.0)
    assert abs(unitary["||Ux|| - ||x||"]) < 1e-14


def test_no_random_direction_beats_sigma_1(demos):
    svd = demos["svd"]
    assert svd.best_random_gain <= svd.singular_values[0]
    assert svd.gain_of_v1 == pytest.approx(svd.singular_values[0], rel=1e-12)
    assert set(svd.glued()) == {"svd_sigma1", "svd_best_random", "svd_gain_v1"}


def test_the_norm_two_ways_at_the_resonance(demos):
    hinf = demos["hinf"]
    assert hinf.relative_gap < page.NORM_AGREEMENT
    assert 40.0 < hinf.peak_rad_s < 60.0  # the force plant's resonance near 50 rad/s
    assert hinf.glued()["hinf_sweep"] == hinf.norm_by_sweep_N_per_A


def test_the_lft_is_the_sensitivity(demos):
    closed_loop = demos["lft"]
    assert closed_loop.lft_gap < page.EXACT_TOLERANCE
    assert closed_loop.matrix_gap < page.EXACT_TOLERANCE


def test_small_gain_is_conservative_for_real_delta(demos):
    scan = demos["scan"]
    glued = scan.glued()
    assert scan.deltas.size == page.DELTA_SCAN[2]
    assert glued["real_delta_low"] < -glued["small_gain_bound"]
    assert glued["real_delta_high"] == pytest.approx(1.0, abs=0.01)


def test_the_margins_two_ways(demos):
    margins = demos["margins"]
    table = margins.table()
    assert list(table.columns) == ["fes.loop (grid)", "python-control"]
    assert np.allclose(table["fes.loop (grid)"], table["python-control"], rtol=1e-3)
    assert margins.bounds_apply and margins.scan_sees_the_margin
    glued = margins.glued()
    assert glued["ms_sentence"].startswith("That alone guarantees")
    assert glued["gm_scan_sentence"] == "the lower end of the scan"
    assert margins.ours.gain_margin_dB >= margins.gm_floor_dB
    below = dataclasses.replace(margins, ours=dataclasses.replace(margins.ours, gain_margin=0.5))
    assert below.ms_sentence().startswith("On this rig the loop crosses")


def test_the_figures_draw(demos):
    import matplotlib.pyplot as plt

    for figure in (page.unit_balls_figure(), page.hinf_figure(demos["hinf"]),
                   page.small_gain_figure(demos["scan"]),
                   page.loop_bode_figure(demos["margins"]),
                   page.loop_nyquist_figure(demos["margins"])):
        assert all(axis.get_title() for axis in figure.axes[:1])
        plt.close(figure)


def test_the_check_holds_and_fails_on_wrong_demonstrations(demos):
    arguments = (demos["svd"], demos["hinf"], demos["lft"], demos["scan"], demos["margins"])
    check = Checks("test")
    page.check_demonstrations(check, *arguments)
    assert check.failures == []
    wrong_hinf = dataclasses.replace(demos["hinf"], norm_by_sweep_N_per_A=0.9 * demos[
        "hinf"].norm_by_sweep_N_per_A)
    wrong_lft = dataclasses.replace(demos["lft"], lft_gap=1.0)
    wrong_svd = dataclasses.replace(demos["svd"], best_random_gain=2 * demos[
        "svd"].best_random_gain)
    check = Checks("test")
    page.check_demonstrations(check, wrong_svd, wrong_hinf, wrong_lft, demos["scan"],
                              demos["margins"])
    assert len(check.failures) == 3
    assert any("H-infinity" in failure for failure in check.failures)
