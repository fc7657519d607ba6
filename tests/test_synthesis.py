"""fes.weights, fes.synthesis, fes.feedforward and fes.reconstruction."""

from __future__ import annotations

import control
import numpy as np
import pytest

from fes import choices, data, feedforward, freq, lft, model, pipeline, reconstruction, synthesis, weights
from fes.params import ForcePlantParameters

THESIS_PLANT = model.force_plant_tf(ForcePlantParameters(1.1, 0.054 * 1.1 / 750, 1.1 / 750,
                                                         3.2e5, 5e-3))
W = choices.thesis_weights()
THESIS_GAMMA_BOUND = choices.thesis_choices().gamma.value
OMEGA = freq.frequency_grid(1e-2, 1e6, 20000)


@pytest.fixture(scope="module")
def central():
    return synthesis.central_controller(synthesis.generalized_plant(THESIS_PLANT, W),
                                        THESIS_GAMMA_BOUND)


def test_generalized_plant_closes_to_eq_4_24(central):
    """F_l(P, K) of augw equals [W1 S; W2 K S; W3 T] (the r column of eq. 4.24)."""
    closed = lft.lower_lft(synthesis.generalized_plant(THESIS_PLANT, W), central)
    response = freq.frequency_response(closed, OMEGA)[:, :, 0]
    p, k = freq.siso_response(THESIS_PLANT, OMEGA), freq.siso_response(central, OMEGA)
    s = 1 / (1 + p * k)
    expected = np.stack([freq.siso_response(W.W1, OMEGA) * s,
                         freq.siso_response(W.W2, OMEGA) * k * s,
                         freq.siso_response(W.W3, OMEGA) * p * k * s], axis=1)
    np.testing.assert_allclose(response, expected, rtol=1e-6, atol=1e-9)


def test_central_controller_meets_its_bound_and_stabilises(central):
    analysis = synthesis.analyse(THESIS_PLANT, central, W)
    assert analysis.internally_stable
    assert analysis.closed_loop_hinf_norm < THESIS_GAMMA_BOUND
    # The dense sweep agrees with python-control's norm (an independent computation).
    closed = lft.lower_lft(synthesis.generalized_plant(THESIS_PLANT, W), central)
    assert analysis.closed_loop_hinf_norm == pytest.approx(float(control.norm(closed, "inf")),
                                                           rel=1e-3)


def test_central_controller_matches_the_printed_one(central):
    """Appendix A.3: same poles within 0.5 %, close frequency response."""
    printed = synthesis.printed_controller()
    assert np.all(reconstruction.pole_match(printed.poles(), central.poles()) < 5e-3)
    band = (OMEGA > 1) & (OMEGA < 1e4)
    ratio = np.abs(freq.siso_response(central, OMEGA[band])
                   / freq.siso_response(printed, OMEGA[band]) - 1)
    assert np.median(ratio) < 0.02


def test_no_central_controller_below_the_optimum():
    generalized = synthesis.generalized_plant(THESIS_PLANT, W)
    _, optimum = synthesis.optimal_controller(generalized)
    assert 0.5 < optimum < THESIS_GAMMA_BOUND
    with pytest.raises(ValueError):
        synthesis.central_controller(generalized, 0.9 * optimum)


def test_the_central_controller_is_sb10ads_on_three_blocks_and_admits_an_extra_input():
    """SB10FD with the closed loop checked gives SB10AD's (job 4) central controller on the
    three-block plant, and, unlike SB10AD, keeps doing so when the plant gains an exogenous input
    that acts on nothing: the problem is unchanged, and so must be the controller."""
    import slycot

    generalized = synthesis.generalized_plant(THESIS_PLANT, W)
    a, b, c, d = (np.asarray(m, dtype=float) for m in (generalized.A, generalized.B,
                                                        generalized.C, generalized.D))
    ak, bk, ck, dk = slycot.sb10ad(a.shape[0], b.shape[1], c.shape[0], 1, 1, THESIS_GAMMA_BOUND,
                                   a, b, c, d, job=4)[1:5]
    by_ad = control.ss(ak, bk, ck, dk)
    omega = freq.frequency_grid(1e-1, 1e5, 400)
    ours = synthesis.central_controller(generalized, THESIS_GAMMA_BOUND)
    np.testing.assert_allclose(freq.siso_response(ours, omega), freq.siso_response(by_ad, omega),
                               rtol=1e-8)
    padded = control.ss(a, np.c_[b[:, :1], np.zeros((a.shape[0], 1)), b[:, 1:]], c,
                        np.c_[d[:, :1], np.zeros((c.shape[0], 1)), d[:, 1:]])
    with pytest.raises(slycot.exceptions.SlycotArithmeticError):
        slycot.sb10ad(a.shape[0], 3, c.shape[0], 1, 1, THESIS_GAMMA_BOUND, *(
            np.asarray(m, dtype=float) for m in (padded.A, padded.B, padded.C, padded.D)), job=4)
    np.testing.assert_allclose(
        freq.siso_response(synthesis.central_controller(padded, THESIS_GAMMA_BOUND), omega),
        freq.siso_response(ours, omega), rtol=1e-8)


def test_printed_controller_margins_on_the_thesis_plant():
    analysis = synthesis.analyse(THESIS_PLANT, synthesis.printed_controller(), W)
    assert analysis.margins.gain_margin_dB == pytest.approx(10.3, abs=0.1)
    assert analysis.margins.phase_margin_deg == pytest.approx(38.6, abs=0.2)
    gm, pm, *_ = control.stability_margins(THESIS_PLANT * synthesis.printed_controller())
    assert analysis.margins.gain_margin_dB == pytest.approx(20 * np.log10(gm), abs=0.01)
    assert analysis.margins.phase_margin_deg == pytest.approx(pm, abs=0.01)


def test_closed_loop_maps_identities():
    p, k, f = (np.array([2.0 + 1j]), np.array([0.5 - 0.2j]), np.array([0.9]))
    maps = synthesis.closed_loop_maps(p, k, f)
    s = 1 / (1 + p * k)
    assert maps[("e", "n")] == pytest.approx(-s)
    assert maps[("y", "n")] + maps[("e", "n")] == pytest.approx(-1.0)  # S + T = 1
    assert maps[("u", "d")] == pytest.approx(maps[("y", "n")])
    assert maps[("y", "r")] == pytest.approx(p * k * s * f)


def test_internal_stability_sees_a_hidden_unstable_cancellation():
    plant = control.ss(control.tf([1.0], [1.0, -1.0]))  # unstable pole at +1
    controller = control.ss(control.tf([1.0, -1.0], [1.0, 5.0]))  # cancels it with a zero
    poles = synthesis.closed_loop_poles(plant, controller)
    assert np.any(poles.real > 0)


def test_bandwidth_of_a_first_order_lag():
    system = control.tf([1.0], [1.0 / (2 * np.pi * 10.0), 1.0])
    omega = freq.frequency_grid(0.1, 1e4, 5000)
    assert synthesis.bandwidth_Hz(omega, freq.siso_response(system, omega)) == pytest.approx(
        10.0, rel=1e-3)


def test_discrete_controller_follows_the_continuous_one_below_100_Hz(central):
    reduced = synthesis.without_fast_state(central)
    assert reduced.nstates == central.nstates - 1 and np.all(reduced.poles().real > -1e5)
    discrete = synthesis.sampled_controller(central, 1e-3)
    assert np.allclose(discrete.A, synthesis.discretize(reduced, 1e-3).A)
    omega = 2 * np.pi * np.logspace(-1, 2, 300)
    error = np.abs(synthesis.discrete_response(discrete, omega)
                   / freq.siso_response(central, omega) - 1)
    assert np.max(error) < 0.2
    assert np.max(error[omega < 2 * np.pi * 20]) < 0.02


def test_prefilter_step():
    step = weights.prefilter_step(W.prefilter, 1000.0)
    assert step.initial_jump_N == pytest.approx(400.0)
    assert step.largest_rate_N_per_s == pytest.approx(600.0 / 0.025)


def test_feedforward_filter_of_eq_4_44():
    f = feedforward.FeedforwardFilter(750.0, 0.054, 375.0, 0.76)
    np.testing.assert_allclose(f.numerator, [20.25, 375.0, 0.0])
    np.testing.assert_allclose(f.denominator, [570.0, 750.0, 0.0])
    assert f.dc_gain == pytest.approx(0.5)
    assert f.high_frequency_gain == pytest.approx(20.25 / 570.0)
    frequency = np.array([0.01, 1.0, 1e4])
    tf = f.transfer_function()
    np.testing.assert_allclose(feedforward.gain(f, frequency),
                               np.abs(freq.siso_response(tf, 2 * np.pi * frequency)), rtol=1e-9)
    assert f.high_frequency_gain < feedforward.mean_gain_over_band(f, 1.0, 100.0) < f.dc_gain


def test_reconstruction_of_the_spring_from_the_printed_zeros():
    zero = reconstruction.lightly_damped_zero(synthesis.printed_controller())
    assert zero.real == pytest.approx(-8.65, abs=0.01) and zero.imag == pytest.approx(50.03,
                                                                                       abs=0.01)
    product = reconstruction.stiffness_product_N_m(zero, 7.92e-5)
    assert product == pytest.approx(8.06, abs=0.01)


def test_matching_gamma_recovers_the_thesis_bound():
    generalized = synthesis.generalized_plant(THESIS_PLANT, W)
    gamma, mismatch = reconstruction.matching_gamma(synthesis.printed_controller(), generalized)
    assert gamma == pytest.approx(THESIS_GAMMA_BOUND, abs=1e-3)
    assert mismatch < 1e-3


def test_lead_scan_margins_grow_with_the_lead():
    scan = reconstruction.lead_scan(synthesis.printed_controller(), 1.1, 7.92e-5, 1.1 / 750,
                                    8.0, np.array([4e-3, 5e-3, 6e-3]), OMEGA)
    assert np.all(np.diff(scan.gain_margins_dB) > 0) and np.all(np.diff(scan.phase_margins_deg) > 0)
    np.testing.assert_allclose(scan.spring_constants_N_per_m, 8.0 / np.array([4e-3, 5e-3, 6e-3]) ** 2)


def test_pipeline_design_values():
    values = pipeline.compute_values(data.load())
    assert values["design.ours.internally_stable"] == 1.0
    assert values["design.optimal.gamma"] < values["design.ours.gamma"]
    assert values["design.ours.closed_loop_hinf_norm"] < values["design.ours.gamma"]


def test_gamma_sweep_runs_a_pole_away_at_the_optimum_and_reaches_the_h2_margins():
    generalized = synthesis.generalized_plant(THESIS_PLANT, W)
    _, optimum = synthesis.optimal_controller(generalized)
    factors = (0.9, 1 + 1e-6, 1.1, 2.0, 100.0)
    sweep = synthesis.gamma_sweep(THESIS_PLANT, W, optimum, factors)
    np.testing.assert_array_equal(sweep.factors, factors)
    np.testing.assert_array_equal(sweep.gamma, np.array(factors) * optimum)
    # below the optimum there is no central controller: a row of NaN
    for column in (sweep.fastest_pole_rad_s, sweep.achieved_norm, sweep.gain_margin_dB,
                   sweep.phase_margin_deg):
        assert np.isnan(column[0]) and not np.any(np.isnan(column[1:]))
    assert sweep.fastest_pole_rad_s[1] < -1e7 < sweep.fastest_pole_rad_s[2]
    assert sweep.achieved_norm[1] == pytest.approx(optimum, rel=1e-5)  # the optimum is met
    assert np.all(sweep.achieved_norm[2:] < sweep.gamma[2:])
    assert np.all(np.diff(sweep.achieved_norm[1:]) > 0)
    assert np.all(np.diff(sweep.phase_margin_deg[1:]) < 0)
    h2 = sweep.h2_analysis.margins
    assert sweep.gain_margin_dB[-1] == pytest.approx(h2.gain_margin_dB, abs=0.05)
    assert sweep.phase_margin_deg[-1] == pytest.approx(h2.phase_margin_deg, abs=0.05)
    assert abs(sweep.phase_margin_deg[1] - h2.phase_margin_deg) > 1.0
    assert sweep.h2_analysis.internally_stable


def test_gamma_sweep_on_the_reference_design_matches_its_controller():
    designs = pipeline.designs(data.load())
    sweep = synthesis.gamma_sweep(designs.ours.plant, designs.ours.weights, designs.optimal.gamma,
                                  (designs.ours.gamma / designs.optimal.gamma,))
    assert sweep.achieved_norm[0] == pytest.approx(designs.ours.analysis.closed_loop_hinf_norm,
                                                   rel=1e-9)
    assert sweep.phase_margin_deg[0] == pytest.approx(
        designs.ours.analysis.margins.phase_margin_deg, rel=1e-9)


def test_implementation_errors_of_reduction_and_discretization(central):
    result = synthesis.implementation(THESIS_PLANT, central, W, 1e-3, points=200)
    hz = result.frequency_Hz
    assert hz.shape == (200,) and hz[0] == pytest.approx(0.1) and hz[-1] == pytest.approx(500.0)
    assert result.reduced.nstates == central.nstates - 1
    assert result.discrete.dt == 1e-3
    np.testing.assert_array_equal(result.discrete.A,
                                  synthesis.sampled_controller(central, 1e-3).A)
    k = freq.siso_response(central, 2 * np.pi * hz)
    np.testing.assert_allclose(result.discrete_error,
                               np.abs(synthesis.discrete_response(result.discrete, 2 * np.pi * hz)
                                      / k - 1), rtol=1e-12)
    # residualising the fast pole costs next to nothing; Tustin costs a little below 20 Hz
    assert np.max(result.reduction_error[hz <= 100]) < 1e-3
    assert np.max(result.discrete_error[hz <= 20]) < 0.02
    assert np.max(result.discrete_error) > 10 * np.max(result.reduction_error)
    analysis = synthesis.analyse(THESIS_PLANT, result.reduced, W)
    assert result.reduced_analysis.margins.phase_margin_deg == analysis.margins.phase_margin_deg
    slower = synthesis.implementation(THESIS_PLANT, central, W, 2e-3, points=200)
    assert np.max(slower.discrete_error[slower.frequency_Hz <= 20]) \
        > np.max(result.discrete_error[hz <= 20])
