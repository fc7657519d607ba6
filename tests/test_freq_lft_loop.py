"""fes.freq, fes.lft and fes.loop against python-control."""

from __future__ import annotations

import control
import numpy as np
import pytest

from fes import freq, lft, loop

OMEGA = np.logspace(-2, 3, 3000)


def test_frequency_response_matches_python_control_for_mimo():
    system = control.rss(5, 2, 3, strictly_proper=False)
    system = control.ss(system.A - 3 * np.eye(5), system.B, system.C, system.D)
    expected = np.moveaxis(system(1j * OMEGA), -1, 0)
    np.testing.assert_allclose(freq.frequency_response(system, OMEGA), expected, rtol=1e-9,
                               atol=1e-12)


def test_static_gain_and_discrete_rejection():
    gain = control.ss([], [], [], [[2.0]])
    np.testing.assert_allclose(freq.siso_response(gain, OMEGA[:3]), 2.0)
    with pytest.raises(ValueError):
        freq.frequency_response(control.ss(0.5, 1, 1, 0, dt=0.01), OMEGA)


def test_hinf_sweep_is_a_lower_bound_close_to_the_norm():
    system = control.tf([100.0], [1.0, 2.0, 100.0])
    norm, peak = freq.hinf_norm_by_sweep(system, OMEGA)
    exact = float(control.norm(system, p="inf"))
    assert norm <= exact * (1 + 1e-9)
    assert norm == pytest.approx(exact, rel=1e-4)
    assert peak == pytest.approx(np.sqrt(100 - 2 * 1.0**2 / 2), rel=1e-2)


def test_lower_lft_closes_a_feedback_loop():
    g = control.ss(control.tf([2.0], [1.0, 3.0, 2.0]))
    k = control.ss(control.tf([1.0, 1.0], [1.0, 10.0]))
    plant = control.ss(g.A, np.hstack([np.zeros((2, 1)), g.B]), np.vstack([-g.C, -g.C]),
                       [[1.0, 0.0], [1.0, 0.0]])
    sensitivity = control.feedback(1, g * k)
    np.testing.assert_allclose(freq.siso_response(lft.lower_lft(plant, k), OMEGA),
                               freq.siso_response(sensitivity, OMEGA), atol=1e-12)
    np.testing.assert_allclose(
        lft.lower_lft_response(freq.frequency_response(plant, OMEGA),
                               freq.frequency_response(k, OMEGA))[:, 0, 0],
        freq.siso_response(sensitivity, OMEGA), atol=1e-12)


def test_lower_lft_with_feedthrough_in_both():
    rng = np.random.default_rng(0)
    plant = control.ss(-np.eye(2), rng.standard_normal((2, 2)), rng.standard_normal((2, 2)),
                       0.3 * rng.standard_normal((2, 2)))
    controller = control.ss(-2.0, 1.0, 1.0, 0.4)
    closed = lft.lower_lft(plant, controller)
    by_matrix = lft.lower_lft_response(freq.frequency_response(plant, OMEGA),
                                       freq.frequency_response(controller, OMEGA))
    np.testing.assert_allclose(freq.frequency_response(closed, OMEGA), by_matrix, atol=1e-10)


def test_upper_lft_scalar_formula():
    n = np.array([[0.5, 1.0], [2.0, 3.0]], dtype=complex)
    delta = np.array([[0.4]])
    expected = 3.0 + 2.0 * 0.4 * 1.0 / (1 - 0.5 * 0.4)
    assert lft.upper_lft_response(n, delta)[0, 0] == pytest.approx(expected)


@pytest.mark.parametrize("numerator, denominator", [
    ([10.0], [1.0, 3.0, 3.0, 1.0]),
    ([20.0], [1.0, 6.0, 5.0, 0.0]),
    ([4.0], [1.0, 0.6, 1.0, 0.0]),
])
def test_margins_agree_with_python_control(numerator, denominator):
    system = control.tf(numerator, denominator)
    grid = np.logspace(-3, 3, 20000)
    ours = loop.stability_margins(grid, freq.siso_response(system, grid))
    gm, pm, _, w_pc, w_gc, _ = control.stability_margins(system)
    assert ours.gain_margin_dB == pytest.approx(20 * np.log10(gm), abs=1e-3)
    assert ours.phase_margin_deg == pytest.approx(pm, abs=1e-3)
    assert ours.phase_crossover_rad_s == pytest.approx(w_pc, rel=1e-4)
    assert ours.gain_crossover_rad_s == pytest.approx(w_gc, rel=1e-4)


def test_margins_without_crossings_are_infinite():
    system = control.tf([0.5], [1.0, 1.0])
    ours = loop.stability_margins(OMEGA, freq.siso_response(system, OMEGA))
    assert ours.gain_margin == np.inf and ours.phase_margin_deg == np.inf
    assert ours.gain_margin_dB == np.inf


def test_delay_margin_is_the_phase_margin_over_the_crossover():
    """A delay of PM / omega_c brings L e^{-j omega theta} through -1 at the gain crossover."""
    omega = np.logspace(-1, 3, 20001)
    response = 10.0 / (1j * omega * (1j * omega / 50.0 + 1.0))
    margins = loop.stability_margins(omega, response)
    theta = margins.delay_margin_s
    delayed = response * np.exp(-1j * omega * theta)
    at_crossover = delayed[np.argmin(np.abs(omega - margins.gain_crossover_rad_s))]
    assert abs(at_crossover + 1.0) < 1e-3
    assert loop.stability_margins(omega, response * np.exp(-1j * omega * 0.9 * theta)).phase_margin_deg > 0
