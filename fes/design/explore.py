"""Retune the mixed-sensitivity design and see the loop at once (the interactive page of ch. 4).

One call of :func:`explore` does what chapter 4 does for one choice of weights and gamma, cut to
what a slider can follow: the central controller at ``gamma`` (SLICOT SB10FD), the closed-loop
maps against their weight bounds (eq. 4.7), the loop's margins and bandwidth (section 4.6), and a
bracket on the robust-stability mu of section 4.7 over a coarse grid: the complex D-scaling upper
bound (which also bounds the real mu from above) and the exact real lower bound. The full
AB13MD sweep of chapter 4.7 takes seconds; this bracket takes milliseconds.

The weights are the data folder's (the thesis's eq. 4.26-4.28 unless its ``[design]`` table
chooses others) times a gain each; ``W1``'s gain scales its low-frequency gain (and its whole
shape with it).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import control
import numpy as np

from fes.design import robust, synthesis
from fes.lti import freq, loop
from fes.folder.choices import thesis_choices
from fes.folder.params import ForcePlantParameters
from fes.lti.weights import Weights


@dataclass(frozen=True)
class Tuning:
    """A choice of the design knobs: a gain on each weight, and the bound gamma (by default the
    thesis's, a thesis design choice)."""

    w1_gain: float = 1.0
    w2_gain: float = 1.0
    w3_gain: float = 1.0
    gamma: float = field(default_factory=lambda: thesis_choices().gamma.value)

    def weights(self, base: Weights) -> Weights:
        """The thesis's weights scaled by this tuning (the prefilter is left alone).

        Parameters
        ----------
        base : Weights
            The weights to scale.

        Returns
        -------
        Weights
            W1, W2 and W3 times their gains.
        """
        return dataclasses.replace(base, W1=self.w1_gain * base.W1, W2=self.w2_gain * base.W2,
                                   W3=self.w3_gain * base.W3)


@dataclass(frozen=True)
class Exploration:
    """What one tuning gives. ``feasible`` is false when gamma is below the optimum for these
    weights (no central controller exists); the responses are then ``None``."""

    tuning: Tuning
    feasible: bool
    omega_rad_s: np.ndarray = field(repr=False)
    loop_gain: np.ndarray | None = field(repr=False, default=None)
    sensitivity: np.ndarray | None = field(repr=False, default=None)
    complementary: np.ndarray | None = field(repr=False, default=None)
    control_sensitivity: np.ndarray | None = field(repr=False, default=None)
    bounds: dict | None = field(repr=False, default=None)
    margins: loop.Margins | None = None
    bandwidth_Hz: float = float("nan")
    stable: bool = False
    mu_omega_rad_s: np.ndarray | None = field(repr=False, default=None)
    mu_upper_complex: np.ndarray | None = field(repr=False, default=None)
    mu_lower_real: np.ndarray | None = field(repr=False, default=None)
    compute_ms: float = float("nan")

    @property
    def sensitivity_bandwidth_Hz(self) -> float:
        """omega_B, where |S| first rises to 1/sqrt(2): the book's bandwidth (chapter 4, the
        bandwidths; Skogestad and Postlethwaite, section 2.4.5), ``nan`` without a controller.
        ``bandwidth_Hz`` is the thesis's reading, the first -3 dB point of |F T|."""
        if not self.feasible:
            return float("nan")
        return loop.bandwidths(self.omega_rad_s, self.loop_gain,
                               np.ones_like(self.omega_rad_s)).sensitivity_Hz

    @property
    def rs_margin_bracket_pct(self) -> tuple[float, float]:
        """Robust stability holds up to at least the first and fails by the second (% of the
        uncertainty of section 4.7.3)."""
        if not self.feasible:
            return (float("nan"), float("nan"))
        return (100.0 / float(np.max(self.mu_upper_complex)),
                100.0 / max(float(np.max(self.mu_lower_real)), 1e-12))


def default_grids() -> tuple[np.ndarray, np.ndarray]:
    """The loop-shape grid (1000 points, 0.1 to 1e5 rad/s) and the mu grid (150 points)."""
    return freq.frequency_grid(1e-1, 1e5, 1000), robust.robustness_grid(150)


def explore(plant: ForcePlantParameters, plant_tf: control.TransferFunction,
            uncertainty: robust.Uncertainty, base: Weights, tuning: Tuning,
            omega_rad_s: np.ndarray | None = None,
            mu_omega_rad_s: np.ndarray | None = None) -> Exploration:
    """Design the central controller for ``tuning`` and evaluate it (see the module docstring).

    Parameters
    ----------
    plant : ForcePlantParameters
        The force plant's parameters.
    plant_tf : control.TransferFunction
        Its transfer function.
    uncertainty : Uncertainty
        The parametric uncertainty of section 4.7.
    base : Weights
        The data folder's weights, which the tuning scales.
    tuning : Tuning
        The weight gains and gamma.
    omega_rad_s : numpy.ndarray or None, optional
        The grid of the closed-loop maps (default: :func:`default_grids`).
    mu_omega_rad_s : numpy.ndarray or None, optional
        The coarser grid of the mu bracket (default: :func:`default_grids`).

    Returns
    -------
    Exploration
        The design's maps, margins, mu bracket and the time it took; ``feasible`` False when no
        controller exists at that gamma.

    >>> from fes import choices, data, model, pipeline
    >>> plants = pipeline.plants(data.load())
    >>> p = plants.ours
    >>> result = explore(p, model.force_plant_tf(p), plants.uncertainty,
    ...                  choices.thesis_weights(), Tuning())
    >>> result.feasible, round(result.margins.gain_margin_dB, 1)
    (True, 10.3)
    >>> explore(p, model.force_plant_tf(p), plants.uncertainty,
    ...         choices.thesis_weights(), Tuning(gamma=0.3)).feasible
    False
    """
    start = time.perf_counter()
    if omega_rad_s is None or mu_omega_rad_s is None:
        omega_rad_s, mu_omega_rad_s = default_grids()
    omega = np.asarray(omega_rad_s, dtype=float)
    mu_omega = np.asarray(mu_omega_rad_s, dtype=float)
    chosen = tuning.weights(base)
    try:
        controller = synthesis.central_controller(
            synthesis.generalized_plant(plant_tf, chosen), tuning.gamma)
    except ValueError:
        return Exploration(tuning, False, omega, compute_ms=1e3 * (time.perf_counter() - start))
    p_response = freq.siso_response(plant_tf, omega)
    k_response = freq.siso_response(controller, omega)
    maps = synthesis.closed_loop_maps(p_response, k_response,
                                      freq.siso_response(chosen.prefilter, omega))
    loop_gain = p_response * k_response
    # S, T and KS are the maps from the sensor noise to e, y and u, up to sign (eq. 4.7).
    sensitivity, complementary, control_sensitivity = (
        -maps[("e", "n")], -maps[("y", "n")], -maps[("u", "n")])
    bounds = {name: tuning.gamma / np.abs(freq.siso_response(weight, omega))
              for name, weight in (("W1", chosen.W1), ("W2", chosen.W2), ("W3", chosen.W3))}
    poles = synthesis.closed_loop_poles(plant_tf, controller)
    m = robust.interconnection(plant, uncertainty, controller, chosen, mu_omega)[:, :3, :3]
    upper = robust.complex_d_scaling_bound(m, (1, 1, 1))
    lower = robust.real_mu_lower_bound(m, mu_omega, radius=3.0 / np.maximum(upper, 1e-6),
                                       points=101).mu
    return Exploration(
        tuning, True, omega, loop_gain, sensitivity, complementary, control_sensitivity, bounds,
        loop.stability_margins(omega, loop_gain), synthesis.bandwidth_Hz(omega, maps[("y", "r")]),
        bool(np.all(poles.real < 0)), mu_omega, upper, lower,
        compute_ms=1e3 * (time.perf_counter() - start))


def presets(design_gamma: float) -> dict[str, Tuning]:
    """The tunings the static page shows, for readers without a kernel, around the design of
    the data folder (its weights at its gamma): one weight raised at a time, with gamma raised
    where the larger weight needs it (for the thesis's weights at 0.9807: 1.5 and 1.3).

    Parameters
    ----------
    design_gamma : float
        The data folder's gamma.

    Returns
    -------
    dict of str to Tuning
        Four tunings by caption.
    """
    return {
        f"the design, gamma {design_gamma:.4g}": Tuning(gamma=design_gamma),
        f"W1 x 3, gamma {1.53 * design_gamma:.3g}": Tuning(w1_gain=3.0,
                                                           gamma=1.53 * design_gamma),
        f"W2 x 4, gamma {design_gamma:.4g}": Tuning(w2_gain=4.0, gamma=design_gamma),
        f"W3 x 3, gamma {1.33 * design_gamma:.3g}": Tuning(w3_gain=3.0,
                                                           gamma=1.33 * design_gamma),
    }
