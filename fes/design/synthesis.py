"""Mixed-sensitivity H-infinity synthesis and the analysis of the loop it closes (sections 4.1-4.6).

The generalized plant of thesis Figure 4.8 (eq. 4.25) has the reference as its only exogenous
input and the weighted error, control current and output as performance outputs:
``z = [W1 e, W2 u, W3 y]`` with the measurement ``e = r - y``. python-control's ``augw`` builds
exactly this; a test checks it against eq. (4.24).

Two controllers come out of it. The *optimal* one minimises ``||F_l(P, K)||_inf``
(python-control's ``hinfsyn``, which always searches for the optimum). The *central* controller at
a given bound ``gamma`` is the one Glover and Doyle's formulas give for that bound (SLICOT SB10FD,
reached through slycot, with the closed loop checked). The thesis's printed controller of eq. (4.29) is not
the optimal one: its poles match those of the central controller at gamma = 0.9807 to a fraction
of a per cent. That is our inference from the pole match, shown in the book's appendix A.3; the
thesis itself calls 0.9807 the H-infinity norm of F_l(P, K).
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import control
import numpy as np
import slycot
from numpy.typing import ArrayLike

from fes.lti import freq, lft, loop
from fes.lti.weights import Weights

PRINTED_CONTROLLER_FILE = Path(__file__).parents[1] / "printed_controller.json"

#: The multiple of the optimal gamma at which practice computes a central controller: the lower
#: end of the 1.05 to 1.1 that section 4.6 recommends, where the Riccati solutions are well
#: conditioned and the controller's poles and margins have settled.
PRACTICAL_BOUND_FACTOR = 1.05


def generalized_plant(plant: control.LTI, weights: Weights) -> control.StateSpace:
    """The generalized plant of Figure 4.8: inputs [r, u], outputs [W1 e, W2 u, W3 y, e].

    Parameters
    ----------
    plant : control.LTI
        The force plant P.
    weights : Weights
        W1, W2, W3 and the prefilter.

    Returns
    -------
    control.StateSpace
        The augmented plant (``control.augw``).
    """
    with warnings.catch_warnings():
        # augw still calls python-control's deprecated connect(); the result is unaffected.
        warnings.simplefilter("ignore", FutureWarning)
        return control.augw(control.ss(plant), weights.W1, weights.W2, weights.W3)


def central_controller(generalized: control.StateSpace, gamma: float,
                       measurements: int = 1, controls: int = 1) -> control.StateSpace:
    """The central H-infinity controller for the bound ``gamma`` (Glover and Doyle's 1988
    formulas, SLICOT SB10FD), checked to stabilize the closed loop it closes.

    SB10FD returns the central controller whenever its two Riccati equations have solutions; it
    does not look at the loop, so below the optimum it can return a controller that does not
    stabilize. The closed loop F_l(G, K) is therefore checked here, as SB10AD does. SB10AD itself
    (``job = 4``) is not used: on the plants seen here with a second exogenous input it reports
    "not admissible (too small value of gamma)" (INFO = 6) for bounds far above the optimum (the
    four-block plant of :mod:`fes.design.cancellation`, even with the disturbance column set to
    zero, where the problem is the three-block one; ``tests/test_synthesis.py`` shows it). On the three-block
    plant the two routines give the same controller to rounding, which a test checks.

    Parameters
    ----------
    generalized : control.StateSpace
        The generalized plant (:func:`generalized_plant`).
    gamma : float
        The bound on the closed loop's H-infinity norm.
    measurements, controls : int, optional
        The numbers of measured outputs and control inputs (its last outputs and inputs).

    Returns
    -------
    control.StateSpace
        The central controller.

    Raises
    ------
    ValueError
        If no admissible controller exists for this ``gamma`` (it is below the optimum): the
        Riccati equations have no stabilizing solution, or the controller they give does not
        stabilize the closed loop.
    """
    a, b, c, d = (np.asarray(m, dtype=float) for m in (generalized.A, generalized.B,
                                                        generalized.C, generalized.D))
    try:
        ak, bk, ck, dk, _ = slycot.sb10fd(a.shape[0], b.shape[1], c.shape[0], controls,
                                          measurements, gamma, a, b, c, d)
    except slycot.exceptions.SlycotArithmeticError as error:
        raise ValueError(f"no central controller for gamma = {gamma:g}: {error}") from None
    controller = control.ss(ak, bk, ck, dk)
    closed_loop = lft.lower_lft(generalized, controller)
    if np.max(np.linalg.eigvals(np.asarray(closed_loop.A, dtype=float)).real, initial=-np.inf) >= 0:
        raise ValueError(f"no central controller for gamma = {gamma:g}: the central controller "
                         "does not stabilize the closed loop (the bound is below the optimum)")
    return controller


def optimal_controller(generalized: control.StateSpace, measurements: int = 1,
                       controls: int = 1) -> tuple[control.StateSpace, float]:
    """The optimal H-infinity controller and its gamma (python-control's ``hinfsyn``).

    Parameters
    ----------
    generalized : control.StateSpace
        The generalized plant (:func:`generalized_plant`).
    measurements, controls : int, optional
        The numbers of measured outputs and control inputs.

    Returns
    -------
    controller : control.StateSpace
        The optimal controller.
    gamma : float
        The optimal gamma.
    """
    controller, _, gamma, _ = control.hinfsyn(generalized, measurements, controls)
    return controller, float(gamma)


def printed_controller() -> control.StateSpace:
    """The controller of thesis eq. (4.29), as printed, from ``fes/printed_controller.json``."""
    matrices = json.loads(PRINTED_CONTROLLER_FILE.read_text(encoding="utf-8"))
    return control.ss(*(np.array(matrices[key], dtype=float) for key in "ABCD"))


def closed_loop_poles(plant: control.LTI, controller: control.LTI) -> np.ndarray:
    """Poles of the unity-feedback loop of P and K, from the joint state-space realization.

    Every closed-loop map of eq. (4.7) has its poles among these; all in the open left half-plane
    with a stable prefilter is internal stability (section 4.1). Using the realization, not a
    product of transfer functions, keeps a hidden unstable cancellation visible.

    Parameters
    ----------
    plant, controller : control.LTI
        P and K, one of them strictly proper.

    Returns
    -------
    numpy.ndarray
        The closed loop's poles, complex.

    Raises
    ------
    ValueError
        If both P and K have a direct feedthrough.
    """
    p, k = control.ss(plant), control.ss(controller)
    ap, bp, cp, dp = (np.asarray(m, dtype=float) for m in (p.A, p.B, p.C, p.D))
    ak, bk, ck, dk = (np.asarray(m, dtype=float) for m in (k.A, k.B, k.C, k.D))
    if np.any(dp) and np.any(dk):
        raise ValueError("closed_loop_poles expects a strictly proper plant or controller")
    # u = Ck xk + Dk e, e = -y = -(Cp xp + Dp u): with Dp Dk = 0 the loop is well posed.
    a = np.block([[ap - bp @ dk @ cp, bp @ ck - bp @ dk @ dp @ ck],
                  [-bk @ cp, ak - bk @ dp @ ck]])
    return np.linalg.eigvals(a)


def closed_loop_maps(plant_response: ArrayLike, controller_response: ArrayLike,
                     prefilter_response: ArrayLike) -> dict[tuple[str, str], np.ndarray]:
    """The nine maps from (r, d, n) to (y, e, u) of eq. (4.7) on a frequency grid.

    With L = P K, S = 1 / (1 + L) and T = L / (1 + L):
    ``y = T F r + S P d - T n``, ``e = S F r - S P d - S n``, ``u = S K F r - T d - S K n``.
    Keys are ``(output, input)``, e.g. ``("u", "r")``.

    Parameters
    ----------
    plant_response, controller_response, prefilter_response : array_like
        P, K and F on a frequency grid.

    Returns
    -------
    dict
        The nine complex responses, keyed ``(output, input)``.
    """
    p = np.asarray(plant_response)
    k = np.asarray(controller_response)
    f = np.asarray(prefilter_response)
    s = 1.0 / (1.0 + p * k)
    t = p * k * s
    return {
        ("y", "r"): t * f, ("y", "d"): s * p, ("y", "n"): -t,
        ("e", "r"): s * f, ("e", "d"): -s * p, ("e", "n"): -s,
        ("u", "r"): s * k * f, ("u", "d"): -t, ("u", "n"): -s * k,
    }


LOW_FREQUENCY_BAND_RAD_S = (1e-2, 1.0)
"""The band we read the thesis's "for all low frequencies" on (ours: two decades up to
1 rad/s, far below the bandwidth)."""


HIGH_FREQUENCY_BAND_RAD_S = (1e3, 3e3)
"""The band we read as the thesis's "high frequencies" (section 4.6, Figures 4.16-4.24): from
about fourteen times the closed-loop bandwidth (some 70 rad/s) to the Nyquist frequency of the
1 kHz target (3142 rad/s). Ours: the thesis names no band."""
ALL_FREQUENCIES_RAD_S = (1e-2, 1e4)
"""The band we read as "all frequencies" of a map (section 4.6): the grid of the thesis's Bode
plots."""


def band_gain_range_dB(design: "Design", output: str, source: str,
                       band_rad_s: tuple[float, float], points: int = 60) -> tuple[float, float]:
    """Smallest and largest gain (dB) of one of the nine maps of eq. (4.7) over a band.

    Parameters
    ----------
    design
        A controller on its plant, with its prefilter.
    output, source
        The map: output ``e``, ``u`` or ``y`` and input ``r``, ``d`` or ``n``.
    band_rad_s
        The band's ends, rad/s.
    points
        Log-spaced frequencies over the band.

    Returns
    -------
    tuple of float
        (smallest, largest) gain in dB of the map's unit (e.g. dB re 1 A/N for u/r).
    """
    omega = freq.frequency_grid(*band_rad_s, points)
    maps = closed_loop_maps(freq.siso_response(design.plant, omega),
                            freq.siso_response(design.controller, omega),
                            freq.siso_response(design.weights.prefilter, omega))
    gain = freq.magnitude_dB(maps[(output, source)])
    return float(np.min(gain)), float(np.max(gain))


def low_frequency_gain_range_dB(design: "Design", output: str, source: str,
                                points: int = 60) -> tuple[float, float]:
    """Smallest and largest gain (dB) of one of the nine maps of eq. (4.7) over
    :data:`LOW_FREQUENCY_BAND_RAD_S`, for a design's controller on its plant.

    Parameters
    ----------
    design : Design
        A design (its plant, controller and prefilter).
    output, source : str
        The map's output (``y``, ``e``, ``u``) and input (``r``, ``d``, ``n``).
    points : int, optional
        Frequencies of the band's grid.

    Returns
    -------
    low_dB, high_dB : float
        The smallest and the largest gain (:func:`band_gain_range_dB`).
    """
    return band_gain_range_dB(design, output, source, LOW_FREQUENCY_BAND_RAD_S, points)


def bandwidth_Hz(omega_rad_s: ArrayLike, response: ArrayLike) -> float:
    """The -3 dB bandwidth: the first frequency where |G| falls below 1/sqrt(2) of its value at
    the lowest frequency of the grid, located by interpolation in log frequency.

    Parameters
    ----------
    omega_rad_s : array_like
        The frequency grid in rad/s, increasing.
    response : array_like
        G on that grid.

    Returns
    -------
    float
        The bandwidth in Hz (``inf`` when |G| never falls that far).
    """
    omega = np.asarray(omega_rad_s, dtype=float)
    relative = np.abs(np.asarray(response)) / abs(np.asarray(response)[0])
    below = np.flatnonzero(relative < 1.0 / np.sqrt(2.0))
    if below.size == 0:
        return float("inf")
    i = int(below[0])
    x0, x1 = np.log(omega[i - 1]), np.log(omega[i])
    y0, y1 = np.log(relative[i - 1]), np.log(relative[i])
    crossing = x0 + (np.log(1.0 / np.sqrt(2.0)) - y0) * (x1 - x0) / (y1 - y0)
    return float(np.exp(crossing) / (2.0 * np.pi))


@dataclass(frozen=True)
class LoopAnalysis:
    """What section 4.6 reports about a controller on a plant.

    Attributes
    ----------
    closed_loop_hinf_norm, norm_frequency_rad_s
        ``||F_l(P, K)||_inf`` of the weighted closed loop, and where its peak is.
    margins
        Gain and phase margins of L = P K with their crossover frequencies.
    bandwidth_Hz
        -3 dB bandwidth of the closed loop with the prefilter, F T.
    closed_loop_poles
        Poles of the loop of P and K; ``internally_stable`` if all have negative real parts.
    peak_sensitivity, peak_complementary, peak_control_A_per_N
        Peaks of |S|, |T| and |K S| over the grid.
    """

    closed_loop_hinf_norm: float
    norm_frequency_rad_s: float
    margins: loop.Margins
    bandwidth_Hz: float
    closed_loop_poles: np.ndarray
    internally_stable: bool
    peak_sensitivity: float
    peak_complementary: float
    peak_control_A_per_N: float


def analysis_grid() -> np.ndarray:
    """The coarse grid of the design analysis: 1e-2 to 1e7 rad/s, 5000 points.

    :func:`analyse` refines it wherever a margin, a peak or the bandwidth is read off, so the
    answers are as accurate as a uniform grid of about 300000 points would give.
    """
    return freq.frequency_grid(1e-2, 1e7, 5000)


def _features(omega: np.ndarray, loop_response: np.ndarray, maps: dict,
              sigma: np.ndarray) -> np.ndarray:
    """Indices of the grid where :func:`analyse` reads something off: gain and phase crossovers
    of L, the -3 dB crossing of F T, and the peaks of the weighted norm, |S|, |T| and |KS|."""
    crossings = [np.flatnonzero(np.diff(np.sign(np.log(np.abs(loop_response)))) != 0),
                 np.flatnonzero(np.diff(np.sign(loop_response.imag)) != 0)]
    relative = np.abs(maps[("y", "r")]) / abs(maps[("y", "r")][0])
    below = np.flatnonzero(relative < 1.0 / np.sqrt(2.0))
    peaks = [int(np.argmax(sigma))] + [int(np.argmax(np.abs(maps[key])))
                                      for key in (("e", "n"), ("y", "n"), ("u", "n"))]
    return np.concatenate(crossings + [below[:1], peaks, np.array([0])]).astype(int)


def analyse(plant: control.LTI, controller: control.LTI, weights: Weights,
            omega_rad_s: ArrayLike | None = None) -> LoopAnalysis:
    """Margins, norms, bandwidth and internal stability of a controller on a plant.

    Without ``omega_rad_s`` the coarse :func:`analysis_grid` is refined around every crossing and
    peak (:func:`fes.freq.refined_grid`) and everything is read off the refined grid; a grid
    given by the caller is used as it is.

    Parameters
    ----------
    plant, controller : control.LTI
        P and K.
    weights : Weights
        The weights the weighted norm is taken with.
    omega_rad_s : array_like or None, optional
        The frequency grid, or ``None`` for the refined analysis grid.

    Returns
    -------
    LoopAnalysis
        Margins, bandwidths, the closed-loop norms and the poles.
    """
    weighted = lft.lower_lft(generalized_plant(plant, weights), control.ss(controller))

    def evaluate(omega: np.ndarray):
        plant_response = freq.siso_response(plant, omega)
        controller_response = freq.siso_response(controller, omega)
        prefilter_response = freq.siso_response(weights.prefilter, omega)
        maps = closed_loop_maps(plant_response, controller_response, prefilter_response)
        sigma = freq.largest_singular_value(freq.frequency_response(weighted, omega))
        return plant_response * controller_response, maps, sigma

    if omega_rad_s is None:
        coarse = analysis_grid()
        omega = freq.refined_grid(coarse, _features(coarse, *evaluate(coarse)))
    else:
        omega = np.asarray(omega_rad_s, dtype=float)
    loop_response, maps, sigma = evaluate(omega)
    peak = int(np.argmax(sigma))
    poles = closed_loop_poles(plant, controller)
    return LoopAnalysis(
        closed_loop_hinf_norm=float(sigma[peak]), norm_frequency_rad_s=float(omega[peak]),
        margins=loop.stability_margins(omega, loop_response),
        bandwidth_Hz=bandwidth_Hz(omega, maps[("y", "r")]),
        closed_loop_poles=poles, internally_stable=bool(np.all(poles.real < 0)),
        peak_sensitivity=float(np.max(np.abs(maps[("e", "n")]))),
        peak_complementary=float(np.max(np.abs(maps[("y", "n")]))),
        peak_control_A_per_N=float(np.max(np.abs(maps[("u", "n")]))),
    )


@dataclass(frozen=True)
class Design:
    """A controller for a plant with the thesis's architecture, and its analysis."""

    plant: control.LTI
    weights: Weights
    gamma: float
    controller: control.StateSpace
    analysis: LoopAnalysis


def design_central(plant: control.LTI, weights: Weights, gamma: float) -> Design:
    """The central controller at the bound ``gamma`` for ``plant``, analysed.

    Parameters
    ----------
    plant : control.LTI
        The force plant P.
    weights : Weights
        W1, W2, W3 and the prefilter.
    gamma : float
        The bound.

    Returns
    -------
    Design
        The controller at that bound, with its analysis.
    """
    controller = central_controller(generalized_plant(plant, weights), gamma)
    return Design(plant, weights, gamma, controller, analyse(plant, controller, weights))


def design_optimal(plant: control.LTI, weights: Weights) -> Design:
    """The optimal controller for ``plant``, analysed; ``gamma`` is the optimum.

    Parameters
    ----------
    plant : control.LTI
        The force plant P.
    weights : Weights
        W1, W2, W3 and the prefilter.

    Returns
    -------
    Design
        The optimal controller, with its analysis.
    """
    controller, gamma = optimal_controller(generalized_plant(plant, weights))
    return Design(plant, weights, gamma, controller, analyse(plant, controller, weights))


def weights_statement(optimal_gamma: float, gamma: float, achieved_norm: float,
                      rule: str) -> str:
    """What a design can and cannot meet, in one sentence.

    The weights are met when ``||F_l(P, K)||_inf <= 1``: then every weighted map lies below its
    bound, ``|S| < 1 / |W1|`` and so on. Above 1 the bounds are exceeded, at some frequency, by
    up to that factor; ``optimal_gamma`` above 1 means that no controller meets them.

    Parameters
    ----------
    optimal_gamma : float
        The optimum for the rig's plant and weights.
    gamma : float
        The bound the controller was designed for.
    achieved_norm : float
        Its closed loop's weighted H-infinity norm.
    rule : str
        How gamma was chosen: ``bound``, ``factor``, ``fallback`` or ``thesis_ratio``.

    Returns
    -------
    str
        The sentence.

    >>> weights_statement(0.552, 0.9807, 0.78, "bound")
    'The performance weights are met: ||F_l(P, K)||_inf = 0.78 at gamma = 0.9807 (the optimum is 0.552).'
    """
    if achieved_norm <= 1.0:
        return (f"The performance weights are met: ||F_l(P, K)||_inf = {achieved_norm:.3g} at "
                f"gamma = {gamma:.4g} (the optimum is {optimal_gamma:.3g}).")
    how = {"fallback": "the fixed bound cannot be met, so gamma is the fallback factor times the "
                       "optimum",
           "factor": "gamma is the chosen factor times the optimum",
           "bound": "gamma is the fixed bound",
           "thesis_ratio": "gamma is the thesis's bound in the same ratio to this rig's optimum "
                           "as to its own plant's"}[rule]
    excess_dB = 20.0 * math.log10(achieved_norm)
    best = (f"no controller can meet them: the optimal gamma is {optimal_gamma:.3g}"
            if optimal_gamma > 1.0 else
            f"a controller nearer the optimum ({optimal_gamma:.3g}) would meet them")
    return (f"The performance weights are NOT met: ||F_l(P, K)||_inf = {achieved_norm:.3g}, so a "
            f"weighted map exceeds its bound by up to {100 * (achieved_norm - 1):.0f} % "
            f"({excess_dB:.1f} dB); {best}; {how} (gamma = {gamma:.4g}).")


def evaluate_printed(plant: control.LTI, weights: Weights,
                     controller: control.StateSpace | None = None) -> Design:
    """The printed controller of eq. (4.29) on ``plant``, analysed; ``gamma`` is its norm.

    Parameters
    ----------
    plant
        The force plant.
    weights
        The mixed-sensitivity weights (eqs. 4.26-4.28).
    controller
        Another rounding of the printed controller's entries (appendix A.2); default: as
        printed.

    Returns
    -------
    Design
        The controller on the plant, analysed.
    """
    controller = printed_controller() if controller is None else controller
    analysis = analyse(plant, controller, weights)
    return Design(plant, weights, analysis.closed_loop_hinf_norm, controller, analysis)


# --- implementation at the sample rate -------------------------------------------------------

def reduce_controller(controller: control.StateSpace, order: int) -> control.StateSpace:
    """Balanced residualisation to ``order`` states (``balred`` with ``matchdc``).

    In balanced coordinates the removed states' derivatives are set to zero (singular
    perturbation) instead of the states being dropped (truncation): the DC gain is kept exactly.

    The weight W3 leaves a pole at -1.5e6 rad/s in the controller, far above what a 1 kHz
    controller can realise; it carries almost no Hankel energy and is the one removed.

    Parameters
    ----------
    controller : control.StateSpace
        A stable controller.
    order : int
        The states to keep.

    Returns
    -------
    control.StateSpace
        The reduced controller.
    """
    return control.balred(control.ss(controller), order, method="matchdc")


def discretize(controller: control.StateSpace, sample_time_s: float,
               method: str = "tustin") -> control.StateSpace:
    """The controller at the sample rate (bilinear transform by default).

    Parameters
    ----------
    controller : control.StateSpace
        A continuous controller.
    sample_time_s : float
        The sample time.
    method : str, optional
        ``control.c2d``'s method.

    Returns
    -------
    control.StateSpace
        The discrete controller.
    """
    return control.c2d(control.ss(controller), sample_time_s, method=method)


def without_fast_state(controller: control.LTI) -> control.StateSpace:
    """The controller with its fastest state removed (:func:`reduce_controller` by one state):
    the pole W3 leaves at -1.5e6 rad/s, which no sampled controller can realise (section 4.6).

    Parameters
    ----------
    controller : control.LTI
        A continuous controller, such as :attr:`Design.controller`.

    Returns
    -------
    control.StateSpace
        The controller with one state fewer, its DC gain kept.
    """
    controller = control.ss(controller)
    return reduce_controller(controller, controller.nstates - 1)


def sampled_controller(controller: control.LTI, sample_time_s: float) -> control.StateSpace:
    """The controller the rig runs: its fast state removed, then Tustin at ``sample_time_s``.

    Parameters
    ----------
    controller : control.LTI
        A continuous controller, such as :attr:`Design.controller`.
    sample_time_s : float
        The rig's sample time.

    Returns
    -------
    control.StateSpace
        The discrete controller (:func:`without_fast_state`, then :func:`discretize`).
    """
    return discretize(without_fast_state(controller), sample_time_s)


def discrete_response(system: control.StateSpace, omega_rad_s: ArrayLike) -> np.ndarray:
    """G(e^{j omega Ts}) of a discrete SISO system on a grid of rad/s.

    Parameters
    ----------
    system : control.StateSpace
        A discrete SISO system.
    omega_rad_s : array_like
        Angular frequencies in rad/s.

    Returns
    -------
    numpy.ndarray
        The complex response at each frequency.
    """
    omega = np.asarray(omega_rad_s, dtype=float)
    a, b, c, d = (np.asarray(m, dtype=float) for m in (system.A, system.B, system.C, system.D))
    z = np.exp(1j * omega * system.dt)
    resolvent = np.linalg.solve(z[:, None, None] * np.eye(a.shape[0]) - a,
                                np.broadcast_to(b, (omega.size, *b.shape)))
    return (c @ resolvent + d)[:, 0, 0]


@dataclass(frozen=True)
class WeightedMaps:
    """The three weighted maps of the stacked cost on a grid: |W1 S|, |W2 K S|, |W3 T| and
    their root sum of squares, whose peak over frequency is ||F_l(P, K)||_inf for this SISO
    problem with the single input r (eq. 4.24)."""

    omega_rad_s: np.ndarray
    performance: np.ndarray
    control: np.ndarray
    complementary: np.ndarray

    @property
    def stacked(self) -> np.ndarray:
        """sqrt(|W1 S|^2 + |W2 K S|^2 + |W3 T|^2) at each frequency."""
        return np.sqrt(self.performance**2 + self.control**2 + self.complementary**2)

    @property
    def peak_index(self) -> int:
        return int(np.argmax(self.stacked))

    def headroom_dB(self) -> dict[str, float]:
        """How close each weighted map comes to the stacked peak, in dB below it: the separate
        bound |W_i M_i| <= gamma is implied by the stacked one, never the other way round."""
        peak = float(self.stacked[self.peak_index])
        return {name: float(20 * np.log10(peak / np.max(values)))
                for name, values in (("W1 S", self.performance), ("W2 KS", self.control),
                                     ("W3 T", self.complementary))}


def weighted_maps(plant: control.LTI, controller: control.LTI, chosen_weights: Weights,
                  omega_rad_s: ArrayLike) -> WeightedMaps:
    """:class:`WeightedMaps` of a controller on a plant with the weights of eq. (4.24).

    Parameters
    ----------
    plant, controller : control.LTI
        P and K.
    chosen_weights : Weights
        The weights.
    omega_rad_s : array_like
        The frequency grid in rad/s.

    Returns
    -------
    WeightedMaps
        |W1 S|, |W2 K S| and |W3 T| on the grid.
    """
    omega = np.asarray(omega_rad_s, dtype=float)
    p, k = freq.siso_response(plant, omega), freq.siso_response(controller, omega)
    s = 1.0 / (1.0 + p * k)
    return WeightedMaps(omega,
                        np.abs(freq.siso_response(chosen_weights.W1, omega) * s),
                        np.abs(freq.siso_response(chosen_weights.W2, omega) * k * s),
                        np.abs(freq.siso_response(chosen_weights.W3, omega) * p * k * s))


GAMMA_SWEEP_FACTORS = (1 + 1e-6, 1 + 1e-5, 1 + 1e-4, 1 + 1e-3, 1.01, 1.05, 1.1, 1.3, 1.5, 2.0,
                       3.0, 10.0, 100.0)
"""gamma / gamma_opt of the sweep of the central controller's bound (:func:`gamma_sweep`)."""


@dataclass(frozen=True)
class GammaSweep:
    """The central controller at each multiple of the optimum: one entry per factor of
    ``factors`` (NaN where the Riccati solutions fail so close to the optimum), and the H2
    controller's analysis, the limit of a large bound."""

    factors: np.ndarray
    gamma: np.ndarray
    fastest_pole_rad_s: np.ndarray
    achieved_norm: np.ndarray
    gain_margin_dB: np.ndarray
    phase_margin_deg: np.ndarray
    h2_analysis: LoopAnalysis


def gamma_sweep(plant: control.LTI, weights: Weights, optimal_gamma: float,
                factors: ArrayLike = GAMMA_SWEEP_FACTORS) -> GammaSweep:
    """Sweep the central controller's bound from just above the optimum to far above it.

    The fastest pole is the controller's fastest once W3's pole (which every central controller
    keeps) is set aside: it runs off towards minus infinity as the bound approaches the optimum.

    Parameters
    ----------
    plant : control.LTI
        The force plant P.
    weights : Weights
        The weights of eq. (4.24).
    optimal_gamma : float
        gamma_opt, the optimal bound (:func:`design_optimal`).
    factors : array_like, optional
        The bounds as multiples of ``optimal_gamma``.

    Returns
    -------
    GammaSweep
        Per factor the bound, the fastest pole (rad/s), the achieved closed-loop H-infinity
        norm and the margins; and the H2 limit.
    """
    generalized = generalized_plant(plant, weights)
    w3 = control.ss(weights.W3)
    w3_pole = float(np.min(w3.poles().real)) if w3.nstates else -np.inf
    factors = np.asarray(factors, dtype=float)
    gamma = factors * optimal_gamma
    fastest, norm, gm, pm = (np.full(factors.shape, np.nan) for _ in range(4))
    for index, bound in enumerate(gamma):
        try:
            controller = central_controller(generalized, bound)
        except ValueError:  # so close to the optimum that the Riccati solutions fail here
            continue
        poles = np.asarray(controller.poles())
        others = poles[np.abs(poles.real - w3_pole) > 1e-3 * abs(w3_pole)]
        analysis = analyse(plant, controller, weights)
        fastest[index] = float(np.min(others.real))
        norm[index] = analysis.closed_loop_hinf_norm
        gm[index] = analysis.margins.gain_margin_dB
        pm[index] = analysis.margins.phase_margin_deg
    h2_analysis = analyse(plant, control.h2syn(generalized, 1, 1), weights)
    return GammaSweep(factors, gamma, fastest, norm, gm, pm, h2_analysis)


@dataclass(frozen=True)
class Implementation:
    """A controller reduced by its fast state and discretized (Tustin), with the relative
    errors of each step against the continuous controller on ``frequency_Hz`` (section 4.6)."""

    reduced: control.StateSpace
    discrete: control.StateSpace
    frequency_Hz: np.ndarray
    reduction_error: np.ndarray
    discrete_error: np.ndarray
    reduced_analysis: LoopAnalysis


def implementation(plant: control.LTI, controller: control.LTI, weights: Weights,
                   sample_time_s: float, points: int = 400) -> Implementation:
    """Reduce (balanced residualisation, :func:`without_fast_state`) and discretize
    (:func:`discretize`) a controller at the rig's rate, and read what each step costs:
    ``|K_impl / K - 1|`` from 0.1 Hz to the Nyquist frequency, and the reduced loop's analysis.

    Parameters
    ----------
    plant : control.LTI
        The force plant P.
    controller : control.LTI
        The continuous controller K.
    weights : Weights
        The weights the reduced loop is analysed with.
    sample_time_s : float
        The sample time.
    points : int, optional
        Frequencies of the log-spaced grid.

    Returns
    -------
    Implementation
        The reduced and discrete controllers and their relative errors.
    """
    reduced = without_fast_state(controller)
    discrete = discretize(reduced, sample_time_s)
    hz = np.logspace(-1, np.log10(0.5 / sample_time_s), points)
    k_full = freq.siso_response(controller, 2 * np.pi * hz)
    return Implementation(
        reduced, discrete, hz, np.abs(freq.siso_response(reduced, 2 * np.pi * hz) / k_full - 1),
        np.abs(discrete_response(discrete, 2 * np.pi * hz) / k_full - 1),
        analyse(plant, reduced, weights))
