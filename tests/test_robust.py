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


@pytest.mark.slow
def test_mu_bounds_bracket_brute_force_for_robust_stability(timings):
    rig = data.load()
    report = pipeline.robustness(rig, "ours").stability
    seconds = pipeline.compute_seconds(rig, "robustness", controller="ours")
    brute = pipeline.brute_force(rig)
    level = brute.stability
    assert report.margin_lower_pct / 100 <= level * (1 + 1e-9)
    assert level <= report.margin_upper_pct / 100 * (1 + 2e-3)
    # The destabilizing perturbation of the lower bound puts poles on the imaginary axis.
    on_axis = report.destabilized_poles[np.argmin(np.abs(report.destabilized_poles.real))]
    assert abs(on_axis.real) < 1e-6 * abs(on_axis)
    assert abs(abs(on_axis.imag) - report.critical_frequency_rad_s) < 1e-6 * abs(on_axis)
    timings["robust stability and performance sweeps (ours)"] = (
        f"{seconds:.2f} s for {report.omega_rad_s.size} frequencies, when computed")


@pytest.mark.slow
def test_mu_bounds_bracket_brute_force_for_robust_performance():
    rig = data.load()
    report = pipeline.robustness(rig, "ours").performance
    level = pipeline.brute_force(rig).performance
    assert report.margin_lower_pct / 100 <= level * (1 + 1e-6)
    assert np.all(report.mu_lower <= report.mu_upper * (1 + 1e-6))
    assert np.max(report.nominal_performance) < 1.0


def test_pipeline_robustness_values():
    values = pipeline.compute_values(data.load(), ("robust",))
    for name in ("printed", "ours"):
        assert values[f"robust.{name}.rs_margin_lower_pct"] <= values[
            f"robust.{name}.rs_margin_upper_pct"]
        assert values[f"robust.{name}.rp_margin_pct"] <= values[f"robust.{name}.rp_margin_upper_pct"]


def _brute_force_rank_one(c: np.ndarray, real: np.ndarray, radius: float,
                          points: int = 801) -> float:
    """mu of a rank-one M by search: the last block (complex) is solved for, the real ones run
    over a grid of [-radius, radius]; the smallest max |delta| with sum c_i delta_i = 1 is
    1 / mu. Every grid point is an actual perturbation, so the search can only fall short."""
    grids = np.meshgrid(*[np.linspace(-radius, radius, points)] * int(real[:-1].sum()),
                        indexing="ij")
    deltas = np.stack([g.ravel() for g in grids], axis=1) if grids else np.zeros((1, 0))
    rest = (1.0 - deltas @ c[:-1]) / c[-1]
    return 1.0 / float(np.min(np.maximum(np.max(np.abs(deltas), axis=1, initial=0.0), np.abs(rest))))


def test_rank_one_mu_matches_known_cases_and_brute_force():
    """Young's closed form: all complex gives sum |c_i|, all real with real c gives sum |c_i|,
    real deltas on complex c the 2 x 2 solve, and a mixed structure agrees with a search."""
    for _ in range(5):
        a, b = random_complex(3), random_complex(3)
        m = np.outer(a, b)
        c = np.diag(m)
        assert robust.rank_one_mu(m, [False] * 3) == pytest.approx(np.sum(np.abs(c)), rel=1e-12)
        real_m = np.outer(a.real, b.real)
        assert robust.rank_one_mu(real_m, [True] * 3) == pytest.approx(
            np.sum(np.abs(np.diag(real_m))), rel=1e-12)
        two = np.outer(a[:2], b[:2])
        c2 = np.diag(two)
        delta = np.linalg.solve(np.array([c2.real, c2.imag]), np.array([1.0, 0.0]))
        assert robust.rank_one_mu(two, [True, True]) == pytest.approx(
            1.0 / np.max(np.abs(delta)), rel=1e-12)
        mixed = robust.rank_one_mu(m, [True, True, False])
        searched = _brute_force_rank_one(c, np.array([True, True, False]), 1.2 / mixed)
        assert searched <= mixed * (1 + 1e-12) and searched == pytest.approx(mixed, rel=1e-2)
        # The exact value lies between the real-only and the complex-only answers, and below
        # the AB13MD bound.
        assert robust.rank_one_mu(m, [True] * 3) <= mixed * (1 + 1e-12) <= np.sum(np.abs(c))
        upper = robust.mu_upper_bound(m[None], (1, 1, 1), (1, 1, 2), np.array([1.0])).mu[0]
        assert mixed <= upper * (1 + 1e-6)
    with pytest.raises(ValueError):
        robust.rank_one_mu(random_complex(3, 3), [True] * 3)


def test_dg_scalings_reach_the_rank_one_mu_as_d_becomes_singular():
    """For rank one the D-G bound equals mu as an infimum (Young, 1994): a D with one entry
    going to zero and the best G for it certify bounds that fall to the exact value, and at
    1 % above it the LMI is negative definite; AB13MD stops short of it."""
    rng = np.random.default_rng(4)
    u, v = rng.normal(size=2), rng.normal(size=2)
    m = np.outer(u + 1j * rng.normal(size=2), v + 1j * rng.normal(size=2))
    exact = robust.rank_one_mu(m, [True, True])
    betas = [robust.best_g_scaling(m, [True, True], [eps, 1.0]).beta for eps in (1e-2, 1e-4, 1e-6)]
    assert all(beta >= exact * (1 - 1e-9) for beta in betas)
    assert betas[0] > betas[1] > betas[2] and betas[2] < exact * (1 + 1e-3)
    certificate = robust.best_g_scaling(m, [True, True], [1e-4, 1.0])
    assert robust.dg_lmi_largest_eigenvalue(m, certificate.d, certificate.g, 1.01 * exact) < 0
    assert robust.dg_lmi_largest_eigenvalue(m, certificate.d, certificate.g,
                                            certificate.beta) == pytest.approx(0.0, abs=1e-12)
    ab13md = robust.mu_upper_bound(m[None], (1, 1), (1, 1), np.array([1.0])).mu[0]
    assert ab13md > 1.01 * exact


@pytest.mark.slow
def test_exact_delay_cover_is_the_smallest_and_gives_the_larger_margin():
    """|exp(-j w theta) - 1| lies under the first-order cover everywhere, touching it only
    where the cover's factor was fixed, and the delay's mu with it is smaller (the stage chapter
    4.7 reads, so the book's build and this test compute it once)."""
    rig = data.load()
    study = pipeline.delay_study(rig)
    theta, omega = study.delay_s, study.omega_rad_s
    assert theta == pytest.approx(robust.DELAY_SAMPLES * rig.constants.sample_time_s)
    exact = robust.delay_relative_error(theta, omega)
    cover = np.abs(freq.siso_response(robust.delay_weight(theta, omega), omega))
    np.testing.assert_allclose(exact, 2 * np.abs(np.sin(omega * theta / 2)), atol=1e-14)
    np.testing.assert_allclose(study.cover_ratio, cover / exact)
    assert np.all(exact <= cover * (1 + 1e-12)) and np.min(cover / exact) < 1 + 1e-9
    first_order, exact_cover = study.first_order, study.exact
    np.testing.assert_allclose(exact_cover.mu_delay, exact / np.abs(
        freq.siso_response(robust.delay_weight(theta, omega), omega)) * first_order.mu_delay)
    assert exact_cover.margin_pct("delay") > first_order.margin_pct("delay")
    assert exact_cover.margin_pct("both") > first_order.margin_pct("both")

def test_perturbed_plant_responses_are_the_perturbed_plants(setting):
    """One row per perturbation: the LFT closed with diag(delta) is the plant rebuilt with the
    perturbed kt, B and k (the zero perturbation, the nominal plant)."""
    p, uncertainty, _, _ = setting
    omega = np.array([1.0, 100.0, 300.0, 5000.0])
    deltas = np.array([[0.0, 0.0, 0.0], [1.0, -1.0, 0.5], [-0.3, 0.8, -1.0]])
    responses = robust.perturbed_plant_responses(p, uncertainty, deltas, omega)
    assert responses.shape == (3, 4)
    for delta, response in zip(deltas, responses):
        perturbed = robust.perturbed_plant(p, uncertainty, delta)
        np.testing.assert_allclose(response,
                                   freq.siso_response(model.force_plant_tf(perturbed), omega),
                                   rtol=1e-9)
    nominal = freq.siso_response(model.force_plant_tf(p), omega)
    np.testing.assert_allclose(responses[0], nominal, rtol=1e-9)
    assert np.min(np.abs(responses[1] / nominal - 1)) > 1e-3
    single = robust.perturbed_plant_responses(p, uncertainty, deltas[1], 100.0)
    assert single.shape == (1, 1) and single[0, 0] == responses[1, 1]
