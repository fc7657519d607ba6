"""The Kalman force observer (chapter 6.2) and its place in the simulated loop."""

import numpy as np
import pytest

from fes import observer, pipeline, plant, scenarios


@pytest.fixture(scope="module")
def rig_data_reference():
    from fes import data

    return data.load()


def small_rig():
    return plant.coupled_rig(0.1, 8e-5, 1.5e-3, 3.2e5, 0.005, 700.0, 0.05, 0.005)


def test_stretch_model_is_observable_from_the_load_cell():
    a, _, c = observer.stretch_model(small_rig())
    observability = np.vstack([c @ np.linalg.matrix_power(a, i) for i in range(3)])
    assert np.linalg.matrix_rank(observability) == 3


def test_stretch_model_has_the_coupled_rigs_nonzero_modes():
    rig = small_rig()
    a4, _ = plant.rig_matrices(rig)
    full = np.sort_complex(np.linalg.eigvals(a4[0]))
    reduced = np.sort_complex(np.linalg.eigvals(observer.stretch_model(rig)[0]))
    nonzero = full[np.abs(full) > 1e-6]
    np.testing.assert_allclose(np.sort_complex(nonzero), reduced, rtol=1e-9)


def test_gain_solves_the_riccati_equation():
    obs = observer.kalman_force_observer(small_rig(), 1e-3, 3.0, 0.05)
    import scipy.linalg

    q = 0.05 ** 2 * obs.B @ obs.B.T
    p = scipy.linalg.solve_discrete_are(obs.A.T, obs.C[:, None], q, np.array([[9.0]]))
    np.testing.assert_allclose(obs.gain, p @ obs.C / (obs.C @ p @ obs.C + 9.0))
    posterior = p - np.outer(obs.gain, obs.C @ p)
    np.testing.assert_allclose(obs.posterior_covariance, posterior, rtol=1e-8, atol=1e-14)
    # The prior is the posterior predicted one sample on (the Riccati recursion's fixed point).
    np.testing.assert_allclose(obs.A @ posterior @ obs.A.T + q, p, rtol=1e-8, atol=1e-14)


def test_more_process_noise_trusts_the_load_cell_more():
    ratios = [observer.kalman_force_observer(small_rig(), 1e-3, 3.0, q).estimate_noise_ratio
              for q in (0.001, 0.01, 0.1, 1.0)]
    assert np.all(np.diff(ratios) > 0)
    assert ratios[0] < 0.2 and ratios[-1] > 0.8


def test_observer_changes_nothing_without_noise_on_the_nominal_plant(rig_data_reference):
    """With an exact model and no noise the estimate is the force itself, so the loop is the
    same (the observer's error is not excited by the references)."""
    result = pipeline.simulations(rig_data_reference)
    setup, refs = result.setup, result.references_5mm
    obs = observer.kalman_force_observer(setup.rig(), setup.sample_time_s, setup.noise_std_N, 0.01)
    plain = scenarios.run(setup, refs)
    observed = scenarios.run(setup, refs, observer=obs)
    np.testing.assert_allclose(observed.force_N, plain.force_N, atol=1e-6)
    np.testing.assert_allclose(observed.feedback_force_N, plain.force_N, atol=1e-6)


def test_observer_lowers_the_noise_reaching_the_controller(rig_data_reference):
    values = pipeline.values(rig_data_reference, "observer")
    noise = pipeline.simulations(rig_data_reference).setup.noise_std_N
    # Without the observer the controller sees the load cell's noise itself.
    assert values["observer.without.feedback_error_std_N"] == pytest.approx(noise, rel=0.05)
    # The estimate is at most as noisy as the filter predicts (the simulation has no process
    # noise), and the current command and the force itself are quieter.
    assert (values["observer.with.feedback_error_std_N"]
            <= values["observer.predicted_noise_ratio"] * noise)
    assert values["observer.with.current_std_A"] < 0.5 * values["observer.without.current_std_A"]
    assert values["observer.with.force_std_N"] < values["observer.without.force_std_N"]
    assert values["observer.with.monte_carlo_unstable_runs"] == 0.0


def test_plant_input_margins_without_and_with_the_observer(rig_data_reference):
    """The loop at the plant input: with the load cell it is chapter 4's sampled loop (same
    margins and crossover on another grid), and the observer slows it and widens the margins."""
    setup = pipeline.simulations(rig_data_reference).setup
    kalman = pipeline.observer(rig_data_reference).observer
    omega = np.logspace(-1, np.log10(0.9999 * np.pi / setup.sample_time_s), 4000)
    loops = scenarios.plant_input_loops(setup, kalman, omega)
    assert loops.load_cell == scenarios.plant_input_margins(setup, omega)
    assert loops.observer == scenarios.plant_input_margins(setup, omega, kalman)
    held = pipeline.sampled_loops(rig_data_reference).held
    cell = loops.load_cell
    assert cell.phase_margin_deg == pytest.approx(held.phase_margin_deg, abs=0.01)
    assert cell.gain_margin_dB == pytest.approx(held.gain_margin_dB, abs=0.01)
    assert cell.crossover_Hz == pytest.approx(held.gain_crossover_rad_s / (2 * np.pi), rel=5e-3)
    assert cell.peak_sensitivity == pytest.approx(held.peak_sensitivity, rel=1e-3)
    seen = loops.observer
    assert seen.crossover_Hz < 0.7 * cell.crossover_Hz
    assert seen.phase_margin_deg > cell.phase_margin_deg + 10
    assert seen.gain_margin_dB > cell.gain_margin_dB
    assert seen.peak_sensitivity < cell.peak_sensitivity
    for margins in (cell, seen):
        # Ms bounds both margins from below: PM >= 2 asin(1 / (2 Ms)), GM >= Ms / (Ms - 1)
        ms = margins.peak_sensitivity
        assert margins.phase_margin_deg >= np.degrees(2 * np.arcsin(1 / (2 * ms)))
        assert 10 ** (margins.gain_margin_dB / 20) >= ms / (ms - 1)
