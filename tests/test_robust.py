"""fes.robust: mu bounds on cases with known answers, the uncertain plant, and brute force."""

from __future__ import annotations


import numpy as np
import pytest

from fes import data, freq, lft, model, pipeline, robust, weights

RNG = np.random.default_rng(7)


def random_complex(*shape):
    return RNG.standard_normal(shape) + 1j * RNG.standard_normal(shape)


def test_full_complex_block_is_the_largest_singular_value():
    m = random_complex(20, 4, 4)
    upper = robust.mu_upper_bound(m, (4,), (2,), np.arange(20))
    np.testing.assert_allclose(upper.mu, np.linalg.svd(m, compute_uv=False)[:, 0], rtol=1e-6)
    np.testing.assert_allclose(robust.complex_d_scaling_bound(m, (4,)), upper.mu, rtol=1e-6)


def test_rank_one_complex_diagonal_structure_has_an_exact_d_scaled_bound():
    """For M = u v* and complex scalar blocks, mu = sum |u_i v_i|, and D scaling attains it."""
    u, v = random_complex(10, 3, 1), random_complex(10, 3, 1)
    m = u @ np.conj(np.swapaxes(v, 1, 2))
    exact = np.sum(np.abs(u[:, :, 0] * np.conj(v[:, :, 0])), axis=1)
    upper = robust.mu_upper_bound(m, (1, 1, 1), (2, 2, 2), np.arange(10))
    np.testing.assert_allclose(upper.mu, exact, rtol=1e-4)
    np.testing.assert_allclose(robust.complex_d_scaling_bound(m, (1, 1, 1)), exact, rtol=1e-3)


def test_real_rank_one_structure_closed_form():
    """For a real M = u v^T and real scalars, mu = sum |u_i v_i| with delta_i = sign / mu."""
    u, v = RNG.standard_normal((8, 3, 1)), RNG.standard_normal((8, 3, 1))
    m = (u @ np.swapaxes(v, 1, 2)).astype(complex)
    exact = np.sum(np.abs(u[:, :, 0] * v[:, :, 0]), axis=1)
    lower = robust.real_mu_lower_bound(m, np.arange(8), radius=3.0 / exact)
    upper = robust.mu_upper_bound(m, (1, 1, 1), (1, 1, 1), np.arange(8))
    np.testing.assert_allclose(lower.mu, exact, rtol=1e-3)
    assert np.all(lower.mu <= upper.mu * (1 + 1e-6))
    singular = np.linalg.det(np.eye(3) - m * lower.delta[:, None, :])
    assert np.max(np.abs(singular)) < 1e-9


def test_real_lower_bound_perturbations_are_exact():
    m = random_complex(30, 3, 3)
    lower = robust.real_mu_lower_bound(m, np.arange(30))
    found = lower.mu > 0
    residual = np.linalg.det(np.eye(3) - m[found] * lower.delta[found][:, None, :])
    assert np.max(np.abs(residual)) < 1e-8
    upper = robust.mu_upper_bound(m, (1, 1, 1), (1, 1, 1), np.arange(30))
    assert np.all(lower.mu <= upper.mu * (1 + 1e-6))
    # Treating the real scalars as complex can only raise the bound.
    assert np.all(upper.mu <= robust.complex_d_scaling_bound(m, (1, 1, 1)) * (1 + 1e-6))


@pytest.fixture(scope="module")
def setting():
    rig = data.load()
    design = pipeline.designs(rig).ours
    plants = pipeline.plants(rig)
    return plants.ours, plants.uncertainty, design.controller, design.weights


def test_uncertain_plant_closes_to_the_perturbed_plant(setting):
    p, uncertainty, _, _ = setting
    omega = np.array([1.0, 49.0, 300.0, 5000.0])
    response = freq.frequency_response(robust.uncertain_plant(p, uncertainty), omega)
    for delta in ([0.0, 0.0, 0.0], [1.0, -1.0, 0.5], [-0.3, 0.8, -1.0]):
        closed = lft.upper_lft_response(response, np.broadcast_to(np.diag(delta), (4, 3, 3)))
        perturbed = robust.perturbed_plant(p, uncertainty, delta)
        np.testing.assert_allclose(closed[:, 0, 0],
                                   freq.siso_response(model.force_plant_tf(perturbed), omega),
                                   rtol=1e-10)


def test_nominal_performance_block_is_the_mixed_sensitivity_map(setting):
    p, uncertainty, controller, chosen = setting
    omega = robust.robustness_grid(50)
    n = robust.interconnection(p, uncertainty, controller, chosen, omega)
    plant, k = freq.siso_response(model.force_plant_tf(p), omega), freq.siso_response(controller,
                                                                                       omega)
    s = 1 / (1 + plant * k)
    np.testing.assert_allclose(n[:, 3, 3], freq.siso_response(chosen.W1, omega) * s, rtol=1e-9)
    np.testing.assert_allclose(n[:, 5, 3], freq.siso_response(chosen.W3, omega) * plant * k * s,
                               rtol=1e-9)


def test_mu_bounds_bracket_brute_force_for_robust_stability(setting, timings):
    p, uncertainty, controller, chosen = setting
    rig = data.load()
    report = pipeline.robustness(rig, "ours").stability
    seconds = pipeline.compute_seconds(rig, "robustness", controller="ours")
    level, delta = robust.brute_force_stability_level(p, uncertainty, controller, iterations=25)
    assert report.margin_lower_pct / 100 <= level * (1 + 1e-9)
    assert level <= report.margin_upper_pct / 100 * (1 + 2e-3)
    # The destabilizing perturbation of the lower bound puts poles on the imaginary axis.
    on_axis = report.destabilized_poles[np.argmin(np.abs(report.destabilized_poles.real))]
    assert abs(on_axis.real) < 1e-6 * abs(on_axis)
    assert abs(abs(on_axis.imag) - report.critical_frequency_rad_s) < 1e-6 * abs(on_axis)
    timings["robust stability and performance sweeps (ours)"] = (
        f"{seconds:.2f} s for {report.omega_rad_s.size} frequencies, when computed")


def test_mu_bounds_bracket_brute_force_for_robust_performance(setting, timings):
    p, uncertainty, controller, chosen = setting
    report = pipeline.robustness(data.load(), "ours").performance
    n = robust.interconnection(p, uncertainty, controller, chosen, report.omega_rad_s)
    level = robust.brute_force_performance_level(n, levels=5, iterations=25)
    assert report.margin_lower_pct / 100 <= level * (1 + 1e-6)
    assert np.all(report.mu_lower <= report.mu_upper * (1 + 1e-6))
    assert np.max(report.nominal_performance) < 1.0


def test_pipeline_robustness_values():
    values = pipeline.compute_values(data.load(), ("robust",))
    for name in ("printed", "ours"):
        assert values[f"robust.{name}.rs_margin_lower_pct"] <= values[
            f"robust.{name}.rs_margin_upper_pct"]
        assert values[f"robust.{name}.rp_margin_pct"] <= values[f"robust.{name}.rp_margin_upper_pct"]
