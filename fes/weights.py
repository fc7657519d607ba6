"""The mixed-sensitivity weights and the reference prefilter (thesis section 4.6).

``W1`` penalises the error (a low-pass: small error at low frequency), ``W2`` the control current
(a high-pass: little current at high frequency) and ``W3`` the output (a high-pass: no response at
high frequency); eq. (4.26)-(4.28). The prefilter ``F`` of eq. (4.30) shapes the force reference
so that the actuator is not asked for an infinite rate. Each weight bounds a closed-loop map once a
controller exists: ``|S| < gamma / |W1|``, ``|KS| < gamma / |W2|``, ``|T| < gamma / |W3|``.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np


THESIS_GAMMA_BOUND = 0.9807
"""The bound at which, we infer, the thesis's controller was computed. The thesis calls 0.9807
the H-infinity norm of F_l(P, K); the poles of eq. (4.29) match those of the central controller
at this bound (appendix A.3 of the book computes the match), while the norm that controller
achieves is smaller. A design choice taken from the thesis, not a result of ours."""


@dataclass(frozen=True)
class Weights:
    """The three weights of the mixed-sensitivity problem and the reference prefilter."""

    W1: control.TransferFunction
    W2: control.TransferFunction
    W3: control.TransferFunction
    prefilter: control.TransferFunction


def thesis_weights() -> Weights:
    """The thesis's design choices, eq. (4.26)-(4.28) and (4.30).

    >>> w = thesis_weights()
    >>> round(float(w.W1.dcgain()), 1), round(float(w.W3.dcgain()), 4)
    (250.0, 0.3333)
    """
    return Weights(
        W1=control.tf([0.05, 53.67, 14400.0], [1.0, 15.18, 57.6]),
        W2=control.tf([1.6, 3.0], [0.16, 30.0]),
        W3=control.tf([1.0, 5000.0], [0.01, 15000.0]),
        prefilter=control.tf([0.01, 1.0], [0.025, 1.0]),
    )


@dataclass(frozen=True)
class PrefilterStep:
    """The prefilter's answer to a force step: the jump it passes at once, then its largest rate."""

    step_N: float
    initial_jump_N: float
    largest_rate_N_per_s: float


def prefilter_step(prefilter: control.TransferFunction, step_N: float) -> PrefilterStep:
    """Jump and largest rate of the prefiltered reference for a step of ``step_N`` (section 4.6).

    For a first-order lead-lag ``F = (a s + 1) / (b s + 1)`` the filtered step jumps by
    ``step a / b`` and then rises with rate ``step (1 - a / b) / b`` at most; the general case is
    evaluated from the state-space form: after the jump, the rate is ``C x'`` with ``x' = A x + B``,
    largest at ``t = 0+`` for a stable first-order filter and found on a fine grid otherwise.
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
