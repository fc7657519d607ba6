"""The mixed-sensitivity weights and the reference prefilter (thesis section 4.6).

``W1`` penalises the error (a low-pass: small error at low frequency), ``W2`` the control current
(a high-pass: little current at high frequency) and ``W3`` the output (a high-pass: no response at
high frequency); eq. (4.26)-(4.28). The prefilter ``F`` of eq. (4.30) shapes the force reference
so that the actuator is not asked for an infinite rate. Each weight bounds a closed-loop map once a
controller exists: ``|S| < gamma / |W1|``, ``|KS| < gamma / |W2|``, ``|T| < gamma / |W3|``.
The thesis's weights are a design choice like any other: :func:`fes.choices.thesis_weights`, or a
data folder's ``DataFolder.design.weights()``.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np


@dataclass(frozen=True)
class Weights:
    """The three weights of the mixed-sensitivity problem and the reference prefilter."""

    W1: control.TransferFunction
    W2: control.TransferFunction
    W3: control.TransferFunction
    prefilter: control.TransferFunction


@dataclass(frozen=True)
class PrefilterStep:
    """The prefilter's answer to a force step: the jump it passes at once, then its largest rate."""

    step_N: float
    initial_jump_N: float
    largest_rate_N_per_s: float


def prefilter_step(prefilter: control.TransferFunction, step_N: float) -> PrefilterStep:
    """Jump and largest rate of the prefiltered reference for a step of ``step_N`` (section 4.6).

    Both are evaluated from the filter's state-space form, the rate taken at its largest on a fine
    time grid from ``t = 0+``. (Chapter 4's prefilter exercise derives both in closed form for a
    first-order lead-lag, so they are not given here.)

    Parameters
    ----------
    prefilter : control.TransferFunction
        The prefilter F, stable.
    step_N : float
        The size of the force step.

    Returns
    -------
    PrefilterStep
        The step, the jump the filter passes at once and its largest rate afterwards.
    """
    ss = control.ss(prefilter)
    a, b, c, d = (np.asarray(m, dtype=float) for m in (ss.A, ss.B, ss.C, ss.D))
    jump = float(d[0, 0]) * step_N
    # x(t) = (e^{At} - I) A^{-1} B u for a unit step; the output rate is C e^{At} B u.
    times = np.linspace(0.0, 20.0 * float(np.max(1.0 / np.abs(np.linalg.eigvals(a).real))), 4001)
    eigenvalues, vectors = np.linalg.eig(a)
    modal_c = c @ vectors
    modal_b = np.linalg.solve(vectors, b)
    rates = np.real((modal_c * np.exp(np.outer(times, eigenvalues))) @ modal_b)[:, 0] * step_N
    return PrefilterStep(step_N, jump, float(np.max(rates)))


def performance_weight(peak_sensitivity: float, bandwidth_rad_s: float,
                       low_frequency_sensitivity: float, order: int = 1) -> control.TransferFunction:
    """The standard performance weight from three specifications (Skogestad and Postlethwaite,
    eq. 2.105 and its n-th order form):

        w_P(s) = ((s / M^(1/n) + omega_B) / (s + omega_B A^(1/n)))^n,

    so that ||w_P S||_inf < 1 asks for |S| below the template 1 / |w_P|: at most A at low
    frequency (the steady-state error per unit of reference; A -> 0 is integral action), at most
    M at high frequency (the peak sensitivity, and with it the modulus margin 1 / M), and a
    crossing of 1 near omega_B (the feedback bandwidth). ``order`` n > 1 makes the template
    steeper between the two levels.

    Parameters
    ----------
    peak_sensitivity : float
        M, the largest |S| allowed at high frequency (greater than 1).
    bandwidth_rad_s : float
        omega_B, where the template crosses 1.
    low_frequency_sensitivity : float
        A, the largest |S| allowed at low frequency (``0 <= A < 1``).
    order : int, optional
        n, the order of the weight.

    Returns
    -------
    control.TransferFunction
        w_P(s).

    Raises
    ------
    ValueError
        If M <= 1 or A is outside [0, 1).
    """
    if peak_sensitivity <= 1.0 or not 0.0 <= low_frequency_sensitivity < 1.0:
        raise ValueError("need M > 1 and 0 <= A < 1")
    n = int(order)
    root_m, root_a = peak_sensitivity ** (1.0 / n), low_frequency_sensitivity ** (1.0 / n)
    single = control.tf([1.0 / root_m, bandwidth_rad_s], [1.0, bandwidth_rad_s * root_a])
    weight = single
    for _ in range(n - 1):
        weight = weight * single
    return weight
