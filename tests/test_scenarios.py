"""fes.scenarios: the references of Figure 5.2, the metrics, and the requirement tests."""

from __future__ import annotations

import numpy as np
import pytest

from fes import data, pipeline, scenarios, simulate, values


@pytest.fixture(scope="module")
def result():
    return pipeline.simulations(data.load())


def test_references_respect_the_rate_and_speed_limits(result):
    refs, setup = result.references_5mm, result.setup
    dt = setup.sample_time_s
    assert np.max(np.abs(np.diff(refs.force_command_N))) == scenarios.STEP_N
    rate_limited = np.diff(refs.force_ref_N)
    assert np.max(np.abs(rate_limited)) <= setup.rate_limit_N_per_s * dt + 1e-9
    assert np.max(np.abs(np.diff(refs.position_ref_m))) / dt <= setup.speed_limit_m_per_s + 1e-9
    assert refs.position_ref_m[-1] == pytest.approx(5e-3)
    assert np.all(refs.position_ref_m[refs.time_s < scenarios.DISTURBANCE_TIME_S] == 0.0)


def test_step_and_disturbance_metrics_are_consistent(result):
    nominal = result.metrics["nominal"]
    assert 0 <= nominal.overshoot_pct < 10
    assert nominal.steady_state_error_N < 20
    assert nominal.disturbance_deviation_N > nominal.steady_state_error_N
    assert 0 < nominal.disturbance_recovery_s < 1.0


def test_feedforward_reduces_the_disturbance(result):
    m = result.metrics
    assert m["feedforward_5mm"].disturbance_deviation_N < m["nominal"].disturbance_deviation_N
    assert m["feedforward_10mm"].disturbance_deviation_N < m["nominal_10mm"].disturbance_deviation_N


def test_monte_carlo_batch_is_seeded_and_stable(result):
    assert result.runs["monte_carlo"].force_N.shape[0] == scenarios.MONTE_CARLO_SAMPLES
    assert simulate.unstable_runs(result.monte_carlo_spectral_radius) == 0
    again = np.random.default_rng(scenarios.MONTE_CARLO_SEED).uniform(
        -1, 1, (scenarios.MONTE_CARLO_SAMPLES, 3))
    np.testing.assert_array_equal(result.monte_carlo_delta, again)


def test_sine_fit_recovers_amplitude_and_phase():
    time = np.arange(0, 2, 1e-3)
    amplitude, phase = scenarios.fit_sine(time, 3.0 + 70.0 * np.sin(2 * np.pi * 12 * time + 0.4),
                                          12.0)
    assert amplitude == pytest.approx(70.0, rel=1e-9) and phase == pytest.approx(0.4, abs=1e-9)


def test_requirements_results(result):
    req = result.requirements
    assert req.bandwidth_100N_Hz > 1.0
    assert np.all(np.diff(req.sweep_frequency_Hz) > 0)
    assert req.sweep_amplitude_ratio[0] == pytest.approx(1.0, abs=0.05)
    assert req.max_force_error_N > 0 and req.steady_state_error_N > 0


def test_the_feedforward_filter_of_eq_4_44_beats_no_feedforward(result):
    m = result.metrics
    assert m["feedforward_filter_5mm"].disturbance_deviation_N < m["nominal"].disturbance_deviation_N
    assert m["feedforward_filter_10mm"].disturbance_deviation_N < m["nominal_10mm"].disturbance_deviation_N
