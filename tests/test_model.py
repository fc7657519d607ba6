"""fes.model: eq. 3.4-3.16 and the plants P1, P2."""

from __future__ import annotations

import dataclasses
import math

import control
import numpy as np
import pytest

from fes import freq, model
from fes.params import ForcePlantParameters

P = ForcePlantParameters(torque_constant_Nm_per_A=1.1, inertia_kg_m2=7.92e-5,
                         damping_N_m_s=1.1 / 750.0, spring_constant_N_per_m=3.2e5, lead_m=5e-3)
OMEGA = np.logspace(-1, 4, 500)


def test_state_space_equals_the_closed_form_transfer_function():
    """eq. 3.15's transfer function is kt k (l/2pi) / (J s^2 + B s + k l^2 / 4 pi^2)."""
    l, k, kt, J, B = P.lead_m, P.spring_constant_N_per_m, P.torque_constant_Nm_per_A, \
        P.inertia_kg_m2, P.damping_N_m_s
    s = 1j * OMEGA
    expected = kt * k * (l / (2 * math.pi)) / (J * s**2 + B * s + k * l**2 / (4 * math.pi**2))
    np.testing.assert_allclose(freq.siso_response(model.force_plant(P), OMEGA), expected,
                               rtol=1e-12)
    np.testing.assert_allclose(freq.siso_response(model.force_plant_tf(P), OMEGA), expected,
                               rtol=1e-12)


def test_state_space_matrices_follow_eq_3_16():
    a, b, c, d = model.force_plant_matrices(P)
    l, k, kt, J, B = P.lead_m, P.spring_constant_N_per_m, P.torque_constant_Nm_per_A, \
        P.inertia_kg_m2, P.damping_N_m_s
    np.testing.assert_allclose(a, [[0, 1], [-l**2 * k / (4 * math.pi**2 * J), -B / J]])
    np.testing.assert_allclose(b, [[0], [kt * k * l / (2 * math.pi * J)]])
    np.testing.assert_array_equal(c, [[1, 0]])
    np.testing.assert_array_equal(d, [[0]])


def test_modes_match_the_eigenvalues_and_the_static_gain():
    modes = model.force_plant_modes(P)
    poles = np.roots([P.inertia_kg_m2, P.damping_N_m_s, P.torsional_stiffness_N_m_per_rad])
    np.testing.assert_allclose(sorted(modes.poles_rad_s, key=lambda z: z.imag),
                               sorted(poles, key=lambda z: z.imag), rtol=1e-12)
    assert abs(modes.poles_rad_s[0]) == pytest.approx(modes.natural_frequency_rad_s)
    assert -modes.poles_rad_s[0].real == pytest.approx(
        modes.damping_ratio * modes.natural_frequency_rad_s)
    assert modes.dc_gain_N_per_A == pytest.approx(float(model.force_plant(P).dcgain()))
    assert modes.is_stable
    assert modes.natural_frequency_Hz == pytest.approx(modes.natural_frequency_rad_s / (2 * math.pi))


def test_screw_conversions():
    assert model.nut_position_m(2 * math.pi, 5e-3) == pytest.approx(5e-3)
    assert model.screw_torque_Nm(1000.0, 5e-3) == pytest.approx(1000 * 5e-3 / (2 * math.pi))
    assert model.reflected_inertia_kg_m2(2.0, 4e-3) == pytest.approx(2.0 * (4e-3 / (2 * math.pi)) ** 2)
    np.testing.assert_allclose(model.nut_position_m(np.array([0, math.pi]), 4e-3), [0, 2e-3])


def test_spring_force_from_angle_is_consistent_with_the_plant_statics():
    """At rest eq. 3.13 gives kt I = (l / 2 pi) F: the static gain is the angle relation."""
    current = 0.3
    force = model.force_plant_modes(P).dc_gain_N_per_A * current
    torque = model.screw_torque_Nm(force, P.lead_m)
    assert torque == pytest.approx(P.torque_constant_Nm_per_A * current)


def test_p1_is_kt_over_js2_bs():
    s = 1j * OMEGA
    expected = P.torque_constant_Nm_per_A / (P.inertia_kg_m2 * s**2 + P.damping_N_m_s * s)
    np.testing.assert_allclose(freq.siso_response(model.motor_plant_P1(P), OMEGA), expected,
                               rtol=1e-10)


def test_p2_and_process_model_form():
    p2 = model.position_plant_P2(375.0, 0.76)
    num, den = control.tfdata(p2)
    np.testing.assert_allclose(np.ravel(num[0][0]), [375.0])
    np.testing.assert_allclose(np.ravel(den[0][0]), [0.76, 1.0, 0.0])
    with pytest.raises(ValueError):
        model.process_model(375.0, -0.1)


def test_stiffness_tradeoff_matches_the_modes_at_each_spring():
    springs = np.array([P.spring_constant_N_per_m, 4 * P.spring_constant_N_per_m, 1e4])
    tradeoff = model.stiffness_tradeoff(P, springs)
    np.testing.assert_array_equal(tradeoff.spring_constants_N_per_m, springs)
    for k, natural_Hz, damping in zip(springs, tradeoff.natural_frequency_Hz,
                                      tradeoff.damping_ratio):
        modes = model.force_plant_modes(dataclasses.replace(P, spring_constant_N_per_m=float(k)))
        assert natural_Hz == pytest.approx(modes.natural_frequency_Hz, rel=1e-12)
        assert damping == pytest.approx(modes.damping_ratio, rel=1e-12)
    # omega_n grows with sqrt(k), and the damping ratio falls as 1 / sqrt(k)
    assert tradeoff.natural_frequency_Hz[1] == pytest.approx(2 * tradeoff.natural_frequency_Hz[0])
    assert tradeoff.damping_ratio[1] == pytest.approx(tradeoff.damping_ratio[0] / 2)
    # the rig's spring (320 N/mm, 5 mm lead, 7.92e-5 kg m^2) rings near 160 Hz
    assert tradeoff.natural_frequency_Hz[0] == pytest.approx(
        math.sqrt(3.2e5 * (5e-3 / (2 * math.pi)) ** 2 / 7.92e-5) / (2 * math.pi), rel=1e-12)
