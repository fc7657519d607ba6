"""The force-excitation model of section 3.2 and the motor-side plants P1 and P2.

Conversions of the ball screw (eq. 3.4-3.10) are plain functions of numbers or numpy arrays; the
plants are python-control systems built from :class:`fes.params.ForcePlantParameters`.

References
----------
Thesis, section 3.2, eq. (3.4)-(3.16); eq. (3.23)-(3.24) for P1 and eq. (4.43) for P2.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import ArrayLike

from fes.folder.params import TWO_PI, ForcePlantParameters


def nut_position_m(screw_angle_rad: ArrayLike, lead_m: float) -> np.ndarray:
    """Linear position of the nut for a screw angle, x = theta l / (2 pi) (eq. 3.4).

    Parameters
    ----------
    screw_angle_rad : array_like
        The screw's angle.
    lead_m : float
        The screw's lead l.

    Returns
    -------
    numpy.ndarray
        The nut's position in m.
    """
    return np.asarray(screw_angle_rad, dtype=float) * lead_m / TWO_PI


def screw_torque_Nm(axial_force_N: ArrayLike, lead_m: float) -> np.ndarray:
    """Torque needed to hold an axial force on a lossless screw, T = F l / (2 pi) (eq. 3.5).

    Parameters
    ----------
    axial_force_N : array_like
        The axial force F.
    lead_m : float
        The screw's lead l.

    Returns
    -------
    numpy.ndarray
        The torque in N m.
    """
    return np.asarray(axial_force_N, dtype=float) * lead_m / TWO_PI


def reflected_inertia_kg_m2(load_mass_kg: ArrayLike, lead_m: float) -> np.ndarray:
    """Inertia of a translating mass seen on the screw shaft, J_L = M_L (l / 2 pi)^2 (eq. 3.7).

    Parameters
    ----------
    load_mass_kg : array_like
        The translating mass M_L.
    lead_m : float
        The screw's lead l.

    Returns
    -------
    numpy.ndarray
        J_L in kg m^2.
    """
    return np.asarray(load_mass_kg, dtype=float) * (lead_m / TWO_PI) ** 2


def force_plant_matrices(p: ForcePlantParameters) -> tuple[np.ndarray, ...]:
    """The matrices A, B, C, D of the force plant, eq. (3.16).

    States x1 = F and x2 = dF/dt, input the motor current u = I in A, output the force in N.

    Parameters
    ----------
    p : ForcePlantParameters
        kt, J, B, k and the lead of the force part, in SI units.

    Returns
    -------
    tuple of numpy.ndarray
        A (2 x 2), B (2 x 1), C (1 x 2) and D (1 x 1).
    """
    a = np.array([[0.0, 1.0],
                  [-p.torsional_stiffness_N_m_per_rad / p.inertia_kg_m2,
                   -p.damping_N_m_s / p.inertia_kg_m2]])
    b = np.array([[0.0],
                  [p.torque_constant_Nm_per_A * p.spring_constant_N_per_m * p.transmission_m_per_rad
                   / p.inertia_kg_m2]])
    c = np.array([[1.0, 0.0]])
    d = np.zeros((1, 1))
    return a, b, c, d


def force_plant(p: ForcePlantParameters) -> control.StateSpace:
    """The force-excitation plant from current (A) to force (N) in state space, eq. (3.15).

    Parameters
    ----------
    p : ForcePlantParameters
        kt, J, B, k and the lead of the force part, in SI units.

    Returns
    -------
    control.StateSpace
        Two states (force, force rate), input ``current_A``, output ``force_N``.

    Examples
    --------
    >>> from fes.params import ForcePlantParameters
    >>> p = ForcePlantParameters(1.1, 7.92e-5, 1.4667e-3, 3.2e5, 5e-3)
    >>> sys = force_plant(p)
    >>> sys.nstates, round(float(sys.dcgain()), 1)
    (2, 1382.3)
    """
    a, b, c, d = force_plant_matrices(p)
    return control.ss(a, b, c, d, inputs="current_A", outputs="force_N",
                      states=["force_N", "force_rate_N_per_s"], name="force_plant")


def force_plant_tf(p: ForcePlantParameters) -> control.TransferFunction:
    """The same plant as a transfer function, P(s) = kt k l/(2 pi) / (J s^2 + B s + k l^2/(4 pi^2)).

    Written directly from the physical parameters (eq. 3.13 with eq. 3.14), not converted from
    the state-space form, so that a test can check one against the other.

    Parameters
    ----------
    p : ForcePlantParameters
        kt, J, B, k and the lead of the force part, in SI units.

    Returns
    -------
    control.TransferFunction
        P(s) from ``current_A`` to ``force_N``.
    """
    numerator = [p.torque_constant_Nm_per_A * p.spring_constant_N_per_m * p.transmission_m_per_rad]
    denominator = [p.inertia_kg_m2, p.damping_N_m_s, p.torsional_stiffness_N_m_per_rad]
    return control.tf(numerator, denominator, inputs="current_A", outputs="force_N")


def process_model(gain: float, time_constant_s: float) -> control.TransferFunction:
    """The process model K / (s (T s + 1)) of eq. (3.23), from current (A) to angle (rad).

    This is the form of both P1 (eq. 3.24) and P2 (eq. 4.43).

    Parameters
    ----------
    gain : float
        K, in rad/(A s).
    time_constant_s : float
        T.

    Returns
    -------
    control.TransferFunction
        K / (s (T s + 1)) from ``current_A`` to ``angle_rad``.

    Raises
    ------
    ValueError
        If the gain or the time constant is not positive.
    """
    if time_constant_s <= 0 or gain <= 0:
        raise ValueError("gain and time constant must be positive")
    return control.tf([gain], [time_constant_s, 1.0, 0.0], inputs="current_A",
                      outputs="angle_rad")


def motor_plant_P1(p: ForcePlantParameters) -> control.TransferFunction:
    """P1: the decoupled force stage from current to motor angle, kt / (J s^2 + B s) (eq. 3.19).

    In process-model form this is Kp / (s (Tp1 s + 1)) with Kp = kt / B, Tp1 = J / B (eq. 3.21,
    3.22); with the thesis's identified values it is eq. (3.24).

    Parameters
    ----------
    p : ForcePlantParameters
        kt, J, B, k and the lead of the force part, in SI units.

    Returns
    -------
    control.TransferFunction
        P1(s) from current to motor angle.
    """
    return process_model(p.process_gain_rad_per_A_s, p.process_time_constant_s)


def position_plant_P2(gain_rad_per_A_s: float, time_constant_s: float) -> control.TransferFunction:
    """P2: the position part from current to motor angle (eq. 4.43).

    Parameters
    ----------
    gain_rad_per_A_s : float
        The position part's process gain.
    time_constant_s : float
        Its time constant.

    Returns
    -------
    control.TransferFunction
        P2(s) from current to motor angle.
    """
    return process_model(gain_rad_per_A_s, time_constant_s)


@dataclass(frozen=True)
class ForcePlantModes:
    """Poles, natural frequency, damping and static gain of the force plant (eq. 3.15)."""

    poles_rad_s: tuple[complex, ...]
    natural_frequency_rad_s: float
    natural_frequency_Hz: float
    damping_ratio: float
    damped_frequency_rad_s: float
    dc_gain_N_per_A: float

    @property
    def is_stable(self) -> bool:
        """All poles in the open left half plane."""
        return all(pole.real < 0 for pole in self.poles_rad_s)


def force_plant_modes(p: ForcePlantParameters) -> ForcePlantModes:
    """The modal summary of the force plant, from the eigenvalues of A in eq. (3.16).

    Parameters
    ----------
    p : ForcePlantParameters
        kt, J, B, k and the lead of the force part, in SI units.

    Returns
    -------
    ForcePlantModes
        The poles (upper one first), natural frequency, damping ratio, damped frequency and static
        gain.
    """
    a, *_ = force_plant_matrices(p)
    poles = np.linalg.eigvals(a)
    poles = poles[np.argsort(-poles.imag)]
    omega_n = p.natural_frequency_rad_s
    zeta = p.damping_ratio
    return ForcePlantModes(
        poles_rad_s=tuple(complex(x) for x in poles),
        natural_frequency_rad_s=omega_n,
        natural_frequency_Hz=omega_n / TWO_PI,
        damping_ratio=zeta,
        damped_frequency_rad_s=omega_n * float(np.sqrt(max(0.0, 1.0 - zeta**2))),
        dc_gain_N_per_A=p.dc_gain_N_per_A,
    )


@dataclass(frozen=True)
class StiffnessTradeoff:
    """Natural frequency and damping ratio of the force plant against the spring constant
    (:func:`stiffness_tradeoff`), one value per spring constant."""

    spring_constants_N_per_m: np.ndarray
    natural_frequency_Hz: np.ndarray
    damping_ratio: np.ndarray


def stiffness_tradeoff(p: ForcePlantParameters,
                       spring_constants_N_per_m: ArrayLike) -> StiffnessTradeoff:
    """Natural frequency and damping ratio of thesis eq. 3.15 against the spring constant, at
    the rig's J, B and l: omega_n = sqrt(k (l / 2 pi)^2 / J), zeta = B / (2 J omega_n).

    Parameters
    ----------
    p : ForcePlantParameters
        The force part's parameters (its k is replaced).
    spring_constants_N_per_m : array_like
        The spring constants.

    Returns
    -------
    StiffnessTradeoff
        The spring constants, with the natural frequency (Hz) and the damping ratio at each.
    """
    k = np.asarray(spring_constants_N_per_m, dtype=float)
    omega_n = np.sqrt(k * p.transmission_m_per_rad**2 / p.inertia_kg_m2)
    return StiffnessTradeoff(k, omega_n / (2 * np.pi),
                             p.damping_N_m_s / (2.0 * p.inertia_kg_m2 * omega_n))
