"""The resonance is cancelled, not damped: what the S/KS/T design does to the plant's poles.

The mixed-sensitivity problem of section 4.5 has one exogenous input, the reference r. For a
stable plant its optimal and central controllers put zeros on the plant's resonant poles,
so those poles vanish from the maps that start at r (S, T, KS) but stay, undamped by the
feedback, in every map that starts between controller and plant: the input disturbance's S P
keeps the resonance at its open-loop damping (Sefton and Glover, 1990). This module measures
that, shows what a wrong plant parameter makes of the exact cancellation (a pole-zero dipole), and
designs the remedy: a second exogenous input d at the plant's input, weighted, so that the cost
sees the resonance (the "four-block" problem).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import ArrayLike

from fes.design import synthesis
from fes.lti import freq
from fes.lti.weights import Weights


@dataclass(frozen=True)
class CancelledPair:
    """The plant's upper resonant pole, the controller zero nearest to it, and the closed-loop
    pole nearest to it (rad/s); ``zero_gap`` and ``closed_loop_gap`` are their distances from the
    plant pole relative to its magnitude."""

    plant_pole: complex
    controller_zero: complex
    closed_loop_pole: complex

    @property
    def zero_gap(self) -> float:
        return abs(self.controller_zero - self.plant_pole) / abs(self.plant_pole)

    @property
    def closed_loop_gap(self) -> float:
        return abs(self.closed_loop_pole - self.plant_pole) / abs(self.plant_pole)

    @property
    def pinned_gap(self) -> float:
        """Distance of the closed-loop pole from the controller zero, relative to the plant pole:
        small when high loop gain holds the closed-loop mode at the controller's zeros (a root
        locus ends at the open-loop zeros), whatever the plant's own pole does."""
        return abs(self.closed_loop_pole - self.controller_zero) / abs(self.plant_pole)


def _upper_resonant_pole(plant: control.LTI) -> complex:
    """The plant's least damped pole in the upper half-plane; for a plant without a complex
    pair (an overdamped rig), its slowest pole."""
    poles = np.asarray(control.ss(plant).poles(), dtype=complex)
    upper = poles[poles.imag > 0]
    if upper.size == 0:
        return complex(poles[np.argmin(np.abs(poles.real))])
    return complex(upper[np.argmin(-upper.real / np.abs(upper))])


def cancelled_pair(plant: control.LTI, controller: control.LTI) -> CancelledPair:
    """Where the controller's zeros and the closed loop's poles sit beside the plant's
    resonance (:class:`CancelledPair`).

    Parameters
    ----------
    plant, controller : control.LTI
        P and K.

    Returns
    -------
    CancelledPair
        The plant's upper resonant pole, the controller zero and the closed-loop pole nearest it.
    """
    pole = _upper_resonant_pole(plant)
    zeros = np.asarray(control.ss(controller).zeros(), dtype=complex)
    closed = synthesis.closed_loop_poles(plant, controller)
    return CancelledPair(pole, complex(zeros[np.argmin(np.abs(zeros - pole))]),
                         complex(closed[np.argmin(np.abs(closed - pole))]))


@dataclass(frozen=True)
class DisturbanceResponse:
    """The answer of the force to a current disturbance at the plant's input (map d -> y = S P).

    ``peak_N_per_A`` at ``peak_frequency_rad_s``: the largest gain of S P; ``static_N_per_A``:
    its gain at zero frequency; ``step_peak_N``: the largest force of the answer to a step of
    ``step_A``; the step answer itself on ``time_s``."""

    peak_N_per_A: float
    peak_frequency_rad_s: float
    static_N_per_A: float
    step_A: float
    step_peak_N: float
    time_s: np.ndarray
    force_N: np.ndarray


def input_disturbance(plant: control.LTI, controller: control.LTI, omega_rad_s: ArrayLike,
                      time_s: ArrayLike, step_A: float = 1.0) -> DisturbanceResponse:
    """S P on a frequency grid and its answer to a current step of ``step_A``.

    Parameters
    ----------
    plant, controller : control.LTI
        P and K.
    omega_rad_s : array_like
        Angular frequencies in rad/s.
    time_s : array_like
        The times of the step response.
    step_A : float, optional
        The current step.

    Returns
    -------
    DisturbanceResponse
        The peak of |S P| and its frequency, its static gain, and the force's answer to the step.
    """
    omega = np.asarray(omega_rad_s, dtype=float)
    time = np.asarray(time_s, dtype=float)
    p, k = freq.siso_response(plant, omega), freq.siso_response(controller, omega)
    gain = np.abs(p / (1.0 + p * k))
    peak = int(np.argmax(gain))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sp = control.feedback(control.ss(plant), control.ss(controller))
        _, force = control.step_response(sp, time)
    force = step_A * np.ravel(force)
    return DisturbanceResponse(float(gain[peak]), float(omega[peak]),
                               float(abs(freq.siso_response(sp, np.array([0.0]))[0])),
                               float(step_A), float(np.max(np.abs(force))), time, force)


def zeros_across_gamma(plant: control.LTI, chosen_weights: Weights,
                       gammas: ArrayLike) -> np.ndarray:
    """For each bound, the distance of the central controller's nearest zero from the plant's
    resonant pole, relative to the pole's magnitude (``nan`` below the optimum).

    Parameters
    ----------
    plant : control.LTI
        The force plant P.
    chosen_weights : Weights
        W1, W2, W3 (and the prefilter).
    gammas : array_like
        The bounds.

    Returns
    -------
    numpy.ndarray
        One relative distance per bound.
    """
    generalized = synthesis.generalized_plant(plant, chosen_weights)
    pole = _upper_resonant_pole(plant)
    gaps = []
    for gamma in np.asarray(gammas, dtype=float):
        try:
            controller = synthesis.central_controller(generalized, float(gamma))
        except ValueError:
            gaps.append(np.nan)
            continue
        zeros = np.asarray(controller.zeros(), dtype=complex)
        gaps.append(float(np.min(np.abs(zeros - pole)) / abs(pole)))
    return np.array(gaps)


def generalized_plant_with_input_disturbance(plant: control.LTI, chosen_weights: Weights,
                                             disturbance_weight_A_per_N: float
                                             ) -> control.StateSpace:
    """The generalized plant of Figure 4.8 with a second exogenous input d, a current added at
    the plant's input through the constant weight Wd: inputs [r, d, u], outputs
    [W1 e, W2 u, W3 y, e], with y = P (u + Wd d) and e = r - y.

    The disturbance weight's unit, A per unit of d, puts d on the scale of the reference: with
    r in N and d scaled alike, gamma stays comparable with the three-block problem's.

    Parameters
    ----------
    plant : control.LTI
        The force plant P.
    chosen_weights : Weights
        W1, W2, W3 (and the prefilter).
    disturbance_weight_A_per_N : float
        Wd.

    Returns
    -------
    control.StateSpace
        The four-block generalized plant.
    """
    named = control.ss(plant)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        parts = [
            control.ss(named.A, named.B, named.C, named.D, inputs=["plant_in"], outputs=["y"]),
            control.ss(chosen_weights.W1, inputs=["e"], outputs=["z1"]),
            control.ss(chosen_weights.W2, inputs=["u"], outputs=["z2"]),
            control.ss(chosen_weights.W3, inputs=["y"], outputs=["z3"]),
            control.ss([], [], [], [[float(disturbance_weight_A_per_N)]], inputs=["d"],
                       outputs=["d_A"]),
            control.summing_junction(inputs=["u", "d_A"], output="plant_in"),
            control.summing_junction(inputs=["r", "-y"], output="e"),
        ]
        return control.interconnect(parts, inplist=["r", "d", "u"],
                                    outlist=["z1", "z2", "z3", "e"])


@dataclass(frozen=True)
class DisturbanceRemedy:
    """The four-block remedy set beside the three-block design it is compared with, both central
    controllers at the same multiple of their own optimum (section 4.6's practice).

    ``optimal_gamma`` is the four-block optimum, ``remedy`` the four-block central controller at
    ``factor`` times it, ``three_block`` the three-block central controller at ``factor`` times
    the three-block optimum; both analysed on the three-block weights.
    """

    optimal_gamma: float
    factor: float
    remedy: synthesis.Design
    three_block: synthesis.Design


def design_with_input_disturbance(plant: control.LTI, chosen_weights: Weights,
                                  disturbance_weight_A_per_N: float,
                                  three_block_optimal_gamma: float,
                                  factor: float = synthesis.PRACTICAL_BOUND_FACTOR
                                  ) -> DisturbanceRemedy:
    """The four-block remedy (:func:`generalized_plant_with_input_disturbance`) as a central
    controller at ``factor`` times the four-block optimum, beside the three-block central
    controller at the same multiple of its optimum: like compared with like.

    The optimal controllers themselves are not compared: at the optimum the Riccati solutions
    are singular, and ``hinfsyn``'s four-block optimal controller need not even stabilize the plant
    (section 4.6 on central and optimal controllers).

    Parameters
    ----------
    plant : control.LTI
        The force plant P.
    chosen_weights : Weights
        W1, W2, W3 (and the prefilter).
    disturbance_weight_A_per_N : float
        Wd.
    three_block_optimal_gamma : float
        The three-block optimum for the same plant and weights.
    factor : float, optional
        The multiple of each optimum the central controllers are computed at.

    Returns
    -------
    DisturbanceRemedy
        The four-block optimum and the two central designs.
    """
    generalized = generalized_plant_with_input_disturbance(plant, chosen_weights,
                                                           disturbance_weight_A_per_N)
    _, optimum = synthesis.optimal_controller(generalized)
    controller = synthesis.central_controller(generalized, factor * optimum)
    remedy = synthesis.Design(plant, chosen_weights, factor * optimum, controller,
                              synthesis.analyse(plant, controller, chosen_weights))
    three_block = synthesis.design_central(plant, chosen_weights,
                                           factor * three_block_optimal_gamma)
    return DisturbanceRemedy(float(optimum), float(factor), remedy, three_block)
