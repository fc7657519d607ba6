"""fes.simulate: the coupled rig, the sampled loop against python-control, limits and metrics."""

from __future__ import annotations

import control
import numpy as np
import pytest

from fes import data, pipeline, plant, simulate

SAMPLE_TIME = 1e-3


@pytest.fixture(scope="module")
def setup():
    rig = data.load()
    scenario = pipeline.setup(rig)
    return (pipeline.plants(rig).ours, scenario.force_controller, scenario.rig(),
            scenario.position_controller)


def test_decoupled_force_part_is_the_plant_of_eq_3_15(setup):
    """With the position part held fixed, the force part's response is P(s) of chapter 3."""
    p, _, coupled, _ = setup
    a, b = plant.rig_matrices(coupled)
    reduced = control.ss(a[0][:2, :2], b[0][:2, :1], [[coupled.spring_constant_N_per_m[0]
                                                       * coupled.lead_m / (2 * np.pi), 0.0]], 0)
    from fes import freq, model
    omega = np.logspace(0, 3, 50)
    np.testing.assert_allclose(freq.siso_response(reduced, omega),
                               freq.siso_response(model.force_plant_tf(p), omega), rtol=1e-9)


def test_linear_loop_matches_python_control(setup):
    """No limits, no noise: the simulator equals python-control's discrete closed loop."""
    _, discrete, coupled, position = setup
    a, b = plant.rig_matrices(coupled)
    c_out = np.array([[coupled.spring_constant_N_per_m[0] * coupled.lead_m / (2 * np.pi), 0.0,
                       -coupled.spring_constant_N_per_m[0] * coupled.position_lead_m / (2 * np.pi),
                       0.0], [0.0, 0.0, 1.0, 0.0]])
    sampled = control.c2d(control.ss(a[0], b[0], c_out, np.zeros((2, 2)),
                                   inputs=["i_f", "i_p"], outputs=["F", "theta_p"]),
                        SAMPLE_TIME, method="zoh")
    kf = control.ss(discrete.A, discrete.B[:, None], discrete.C[None, :], discrete.D, SAMPLE_TIME,
                    inputs="e_f", outputs="i_f")
    kp = control.ss(position.A, position.B[:, None], position.C[None, :], position.D, SAMPLE_TIME,
                    inputs="e_p", outputs="i_p")
    sum_f = control.summing_junction(["r_f", "-F"], "e_f", dt=SAMPLE_TIME)
    sum_p = control.summing_junction(["r_p", "-theta_p"], "e_p", dt=SAMPLE_TIME)
    closed = control.interconnect([sampled, kf, kp, sum_f, sum_p], inputs=["r_f", "r_p"],
                                  outputs=["F"])
    steps = 1500
    time = np.arange(steps) * SAMPLE_TIME
    force_ref = np.where(time >= 0.1, 500.0, 0.0)
    position_ref = np.where(time >= 0.8, 0.002, 0.0)
    run = simulate.simulate(coupled, discrete, position, force_ref, position_ref, SAMPLE_TIME)
    angle_ref = position_ref / (coupled.position_lead_m / (2 * np.pi))
    reference = control.forced_response(closed, T=time, U=np.vstack([force_ref, angle_ref]))
    np.testing.assert_allclose(run.force_N[0], np.ravel(reference.outputs), rtol=1e-6, atol=1e-6)


def test_a_positive_position_move_with_the_force_part_held_lowers_the_force(setup):
    _, _, coupled, _ = setup
    force = plant.force_row(coupled) @ np.array([0.0, 0.0, 1.0, 0.0])
    assert force[0] < 0
    a, b = plant.rig_matrices(coupled)
    # A compressed spring (F > 0) pushes the position part forward and the force part back.
    state = np.array([1.0, 0.0, 0.0, 0.0])
    derivative = a[0] @ state
    assert derivative[1] < 0 and derivative[3] > 0


def test_current_limits_and_rate_limit_are_respected(setup):
    _, discrete, coupled, position = setup
    time = np.arange(2000) * SAMPLE_TIME
    run = simulate.simulate(coupled, discrete, position, np.where(time > 0.1, 1000.0, 0.0),
                            np.where(time > 1.0, 0.005, 0.0), SAMPLE_TIME,
                            force_current_limit_A=1.0, position_current_limit_A=2.0)
    assert np.max(np.abs(run.current_cmd_A)) <= 1.0 + 1e-12
    assert np.max(np.abs(run.position_current_cmd_A)) <= 2.0 + 1e-12
    limited = simulate.rate_limit(np.where(time > 0.1, 1000.0, 0.0), 20000.0, SAMPLE_TIME)
    assert np.max(np.diff(limited)) <= 20.0 + 1e-9
    assert limited[-1] == 1000.0


def test_batches_are_independent_samples(setup):
    p, discrete, _, position = setup
    coupled = plant.coupled_rig(np.array([1.0, 1.1, 1.2]) * p.torque_constant_Nm_per_A,
                                   p.inertia_kg_m2, p.damping_N_m_s, p.spring_constant_N_per_m,
                                   p.lead_m, 375.0, 0.76, 4e-3, p.torque_constant_Nm_per_A)
    time = np.arange(500) * SAMPLE_TIME
    run = simulate.simulate(coupled, discrete, position, np.full(500, 100.0), np.zeros(500),
                            SAMPLE_TIME)
    assert run.force_N.shape == (3, 500)
    assert not np.allclose(run.force_N[0], run.force_N[2])


def test_metrics_on_hand_made_signals():
    time = np.arange(0, 1, 1e-3)
    response = np.where(time < 0.1, 0.0, 1000.0 * (1 - np.exp(-(time - 0.1) / 0.01)))
    response[(time > 0.2) & (time < 0.21)] = 1080.0
    assert simulate.overshoot_pct(time, response, 0.1, 1000.0) == pytest.approx(8.0)
    assert simulate.settling_time_s(time, response, 0.1, 1000.0, 20.0) == pytest.approx(0.110,
                                                                                         abs=1e-3)
    reference = np.full_like(time, 1000.0)
    bump = reference + np.where((time > 0.5) & (time < 0.6), -100.0, 0.0)
    assert simulate.largest_deviation(time, bump, reference, 0.4) == pytest.approx(100.0)
    assert simulate.recovery_time_s(time, bump, reference, 0.5, 20.0) == pytest.approx(0.099,
                                                                                       abs=1e-3)


def test_position_command_respects_speed_and_acceleration():
    time = np.arange(3000) * SAMPLE_TIME
    target = np.where(time >= 1.0, 0.005, 0.0)
    command = simulate.shape_position_command(target, 0.0667, 2.0, SAMPLE_TIME)
    speed = np.diff(command) / SAMPLE_TIME
    assert np.max(np.abs(speed)) <= 0.0667 + 1e-9
    acceleration = np.abs(np.diff(speed)) / SAMPLE_TIME
    arrival = int(np.flatnonzero(command == 0.005)[0]) - 1
    before = np.r_[acceleration[:arrival - 1], acceleration[arrival + 1:]]
    assert np.max(before) <= 2.0 * (1 + 1e-9)
    assert acceleration[arrival - 1] <= 2.0 * 1.2
    assert command[-1] == pytest.approx(0.005, abs=1e-6)
    assert np.all(command[time < 1.0] == 0.0)


def test_a_batch_does_not_depend_on_the_order_of_its_samples(setup):
    """The position part is nominal in every sample: swapping two samples swaps their runs."""
    p, discrete, _, position = setup
    kt = np.array([0.95, 1.05]) * p.torque_constant_Nm_per_A
    damping = np.array([1.1, 0.9]) * p.damping_N_m_s
    runs = []
    for order in ([0, 1], [1, 0]):
        coupled = plant.coupled_rig(kt[order], p.inertia_kg_m2, damping[order],
                                    p.spring_constant_N_per_m, p.lead_m, 375.0, 0.76, 4e-3,
                                    p.torque_constant_Nm_per_A)
        assert coupled.position_damping_N_m_s == pytest.approx(p.torque_constant_Nm_per_A / 375)
        runs.append(simulate.simulate(coupled, discrete, position, np.full(300, 100.0),
                                      np.linspace(0.0, 1e-3, 300), SAMPLE_TIME).force_N)
    np.testing.assert_array_equal(runs[0], runs[1][::-1])
    with pytest.raises(ValueError, match="position motor's nominal constant"):
        plant.coupled_rig(kt, p.inertia_kg_m2, damping, p.spring_constant_N_per_m, p.lead_m,
                          375.0, 0.76, 4e-3)


def test_the_closed_loop_matrix_is_the_simulated_loop(setup):
    """Stepping the matrix from a state reproduces the simulator's free response, and its
    spectral radius tells a slowly diverging loop from a stable one, where a force bound over a
    short run cannot."""
    p, discrete, _, position = setup
    coupled = plant.coupled_rig(p.torque_constant_Nm_per_A, p.inertia_kg_m2, p.damping_N_m_s,
                                p.spring_constant_N_per_m, p.lead_m, 375.0, 0.76, 4e-3)
    m = simulate.closed_loop_matrix(coupled, discrete, position, SAMPLE_TIME)
    # The response to a reference pulse of one sample: z1 = B r after the first step, then the
    # matrix alone. Compare the force row with the simulator's.
    pulse = np.zeros(400)
    pulse[0] = 100.0
    run = simulate.simulate(coupled, discrete, position, pulse, np.zeros(400), SAMPLE_TIME)
    response = np.zeros(m.shape[1])
    response[4:4 + discrete.order] = discrete.B * 100.0
    response[:4] = (np.einsum("ij,j->i", *(plant.zero_order_hold(
        *plant.rig_matrices(coupled), SAMPLE_TIME)[1][0], np.array([discrete.D * 100.0, 0.0]))))
    row = np.zeros(m.shape[1])
    row[:4] = plant.force_row(coupled)[0]
    forces = []
    for _ in range(399):
        forces.append(row @ response)
        response = m[0] @ response
    np.testing.assert_allclose(forces, run.force_N[0][1:], rtol=1e-9, atol=1e-9)
    assert simulate.spectral_radius(m)[0] < 1.0
    # A force controller with its gain raised until the loop just diverges: the run stays far
    # below any force bound for seconds, the eigenvalues say unstable.
    radius = {}
    for gain in (1.0, 3.0, 6.0):
        scaled = simulate.DiscreteController(discrete.A, discrete.B, gain * discrete.C,
                                             gain * discrete.D)
        radius[gain] = simulate.spectral_radius(simulate.closed_loop_matrix(
            coupled, scaled, position, SAMPLE_TIME))[0]
    assert radius[1.0] < 1.0 and max(radius.values()) >= 1.0
    assert simulate.unstable_runs(np.array(list(radius.values()))) == sum(
        r >= 1.0 for r in radius.values())
    assert simulate.unstable_runs(np.array([0.5, np.inf, np.nan])) == 2


def test_a_configuration_runs_as_its_keywords_and_refuses_two_feedforwards(setup):
    """``simulate`` takes a frozen :class:`SimulationConfig`; a bare sample time with keywords
    builds the same one. A feedforward gain and a feedforward filter at once are refused."""
    _, discrete, coupled, position = setup
    force_ref, position_ref = np.full(300, 100.0), np.zeros(300)
    options = dict(noise_std_N=0.5, force_current_limit_A=5.0, feedforward_gain=0.1)
    by_keywords = simulate.simulate(coupled, discrete, position, force_ref, position_ref,
                                    SAMPLE_TIME, rng=3, **options)
    config = simulate.SimulationConfig(SAMPLE_TIME, **options)
    by_config = simulate.simulate(coupled, discrete, position, force_ref, position_ref, config,
                                  rng=3)
    np.testing.assert_array_equal(by_keywords.force_N, by_config.force_N)
    with pytest.raises(ValueError, match="feedforward gain and a feedforward filter"):
        simulate.SimulationConfig(SAMPLE_TIME, feedforward_gain=0.1, feedforward_filter=discrete)
    with pytest.raises(TypeError, match="beside a SimulationConfig"):
        simulate.simulate(coupled, discrete, position, force_ref, position_ref, config,
                          noise_std_N=1.0)
    with pytest.raises(ValueError, match="unknown signals"):
        simulate.SimulationConfig(SAMPLE_TIME, record=("torque",))
