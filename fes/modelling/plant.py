"""The coupled rig as a linear plant: both screws, the spring between them, and their sampling.

The two halves of the bench are coupled by the spring, F = k (x_f - x_p) (eq. 3.8), with
x_f = theta_f l / 2 pi and x_p = theta_p l_p / 2 pi. With the states
``[theta_f, omega_f, theta_p, omega_p]`` and the currents ``[i_f, i_p]``:

    J   omega_f' = kt i_f - B omega_f - (l / 2 pi) F
    J_p omega_p' = kt i_p - B_p omega_p + (l_p / 2 pi) F

The position part's J_p and B_p follow from its plant P2 = K2 / (s (T2 s + 1)) (eq. 4.43) with the
nominal motor constant kt ("the same electric motor at each end", section 4.8). The position part
is nominal in every parameter sample: the uncertainty of section 4.7.3 is the force part's, so a
Monte Carlo batch perturbs kt, B and k of the force part only, and its result does not depend on
the order of the samples. A move of the
position part therefore reaches the force loop through the spring, not as an invented signal.

Parameter samples are a leading array dimension, so one rig holds a whole Monte Carlo batch. The
simulator (:mod:`fes.simulate`), the force observer (:mod:`fes.observer`) and the virtual bench
(:mod:`fes.rig`) all build on this module, and it on none of them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from fes.folder.params import TWO_PI


@dataclass(frozen=True)
class CoupledPlant:
    """Parameters of the coupled linear rig, each an array over parameter samples (or scalars).

    Attributes are SI: the force motor's torque constant kt, the force part's J, B, spring
    constant k and lead l (each per sample), and the position part's nominal motor constant,
    J_p, B_p and lead l_p (one value for all samples).
    """

    torque_constant_Nm_per_A: np.ndarray
    inertia_kg_m2: np.ndarray
    damping_N_m_s: np.ndarray
    spring_constant_N_per_m: np.ndarray
    lead_m: float
    position_inertia_kg_m2: float
    position_damping_N_m_s: float
    position_lead_m: float
    position_torque_constant_Nm_per_A: float

    @property
    def samples(self) -> int:
        return int(np.size(np.asarray(self.torque_constant_Nm_per_A)))


CoupledRig = CoupledPlant
"""The name of :class:`CoupledPlant` before "rig" came to mean the test rig only; kept for code
written before."""


def coupled_rig(torque_constant_Nm_per_A: ArrayLike, inertia_kg_m2: ArrayLike,
                damping_N_m_s: ArrayLike, spring_constant_N_per_m: ArrayLike, lead_m: float,
                position_gain_rad_per_A_s: float, position_time_constant_s: float,
                position_lead_m: float,
                position_torque_constant_Nm_per_A: float | None = None) -> CoupledPlant:
    """A coupled rig from the force part's parameters and the position part's P2 (eq. 4.43).

    ``B_p = kt_p / K2`` and ``J_p = T2 B_p`` invert eq. (3.22) for the position part, with its
    motor's nominal constant ``kt_p``; without it, ``torque_constant_Nm_per_A`` must be one value,
    the same motor at each end. A batch of force parts needs the nominal ``kt_p`` given, so that
    the position part never depends on which sample comes first.

    Parameters
    ----------
    torque_constant_Nm_per_A, inertia_kg_m2, damping_N_m_s, spring_constant_N_per_m : array_like
        The force part's kt, J, B and the spring's k, each a value or one per sample.
    lead_m : float
        The force screw's lead.
    position_gain_rad_per_A_s, position_time_constant_s : float
        K2 and T2 of the position part's P2.
    position_lead_m : float
        The position screw's lead.
    position_torque_constant_Nm_per_A : float or None, optional
        The position motor's nominal kt (default: the force part's single value).

    Returns
    -------
    CoupledPlant
        Every per-sample parameter as a read-only array of S values.

    Raises
    ------
    ValueError
        For a batch of torque constants without ``position_torque_constant_Nm_per_A``.
    """
    kt = np.atleast_1d(np.asarray(torque_constant_Nm_per_A, dtype=float))
    if position_torque_constant_Nm_per_A is None:
        if np.unique(kt).size != 1:
            raise ValueError("a batch of torque constants needs the position motor's nominal "
                             "constant, position_torque_constant_Nm_per_A")
        position_torque_constant_Nm_per_A = float(kt.flat[0])
    kt_p = float(position_torque_constant_Nm_per_A)
    damping_p = kt_p / position_gain_rad_per_A_s

    def per_sample(value: ArrayLike) -> np.ndarray:
        array = np.broadcast_to(np.asarray(value, float), kt.shape).copy()
        array.flags.writeable = False
        return array

    kt = kt.copy()
    kt.flags.writeable = False
    return CoupledPlant(
        torque_constant_Nm_per_A=kt, inertia_kg_m2=per_sample(inertia_kg_m2),
        damping_N_m_s=per_sample(damping_N_m_s),
        spring_constant_N_per_m=per_sample(spring_constant_N_per_m),
        lead_m=float(lead_m), position_inertia_kg_m2=position_time_constant_s * damping_p,
        position_damping_N_m_s=damping_p, position_lead_m=float(position_lead_m),
        position_torque_constant_Nm_per_A=kt_p)


def rig_matrices(rig: CoupledPlant) -> tuple[np.ndarray, np.ndarray]:
    """Continuous A (S, 4, 4) and B (S, 4, 2) of the coupled rig, states
    ``[theta_f, omega_f, theta_p, omega_p]``, inputs ``[i_f, i_p]``.

    Parameters
    ----------
    rig : CoupledPlant
        The coupled plant, S parameter samples.

    Returns
    -------
    a, b : numpy.ndarray
        A of shape (S, 4, 4) and B of shape (S, 4, 2).
    """
    kt = rig.torque_constant_Nm_per_A
    j, b, k = rig.inertia_kg_m2, rig.damping_N_m_s, rig.spring_constant_N_per_m
    c_f, c_p = rig.lead_m / TWO_PI, rig.position_lead_m / TWO_PI
    j_p, b_p = rig.position_inertia_kg_m2, rig.position_damping_N_m_s
    count = kt.size
    a = np.zeros((count, 4, 4))
    a[:, 0, 1] = 1.0
    a[:, 1, 0] = -k * c_f * c_f / j
    a[:, 1, 1] = -b / j
    a[:, 1, 2] = k * c_f * c_p / j
    a[:, 2, 3] = 1.0
    a[:, 3, 0] = k * c_p * c_f / j_p
    a[:, 3, 2] = -k * c_p * c_p / j_p
    a[:, 3, 3] = -b_p / j_p
    bm = np.zeros((count, 4, 2))
    bm[:, 1, 0] = kt / j
    bm[:, 3, 1] = rig.position_torque_constant_Nm_per_A / j_p
    return a, bm


def force_row(rig: CoupledPlant) -> np.ndarray:
    """The spring force as a row of the state, F = k (c_f theta_f - c_p theta_p): (S, 4).

    Parameters
    ----------
    rig : CoupledPlant
        The coupled plant, S parameter samples.

    Returns
    -------
    numpy.ndarray
        C of the force output, shape (S, 4).
    """
    c_f, c_p = rig.lead_m / TWO_PI, rig.position_lead_m / TWO_PI
    k = np.asarray(rig.spring_constant_N_per_m, dtype=float).reshape(-1)
    row = np.zeros((k.size, 4))
    row[:, 0] = k * c_f
    row[:, 2] = -k * c_p
    return row


def zero_order_hold(a: np.ndarray, b: np.ndarray,
                    sample_time_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact ZOH discretization of stacked systems: expm of [[A, B], [0, 0]] Ts, batched.

    Parameters
    ----------
    a : numpy.ndarray
        Continuous A, shape (..., n, n).
    b : numpy.ndarray
        Continuous B, shape (..., n, m).
    sample_time_s : float
        The sample time.

    Returns
    -------
    ad, bd : numpy.ndarray
        The discrete matrices, of the same shapes.
    """
    n, m = a.shape[-1], b.shape[-1]
    block = np.zeros(a.shape[:-2] + (n + m, n + m))
    block[..., :n, :n] = a * sample_time_s
    block[..., :n, n:] = b * sample_time_s
    exponential = scipy.linalg.expm(block)
    return exponential[..., :n, :n], exponential[..., :n, n:]
