"""The sampled loop: what the 1 kHz implementation does to the margins (section 4.8).

The margins of chapter 4 are those of the continuous loop L(s) = P(s) K(s). On the rig the
controller runs as a difference equation: the plant is driven by a zero-order hold and sampled,
so the loop is L(z) = P_zoh(z) K(z), and when the computed current is written out only at the next
sample (a computation delay), L(z) = z^-d P_zoh(z) K(z). The hold alone costs about half a sample
of phase at every frequency, the delay a whole one more; at a crossover of tens of Hz and a
1 ms sample these are tens of degrees. Parametric robustness analysis (section 4.7) cannot see
them, since no parameter of the plant changes.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import ArrayLike

from fes.design import synthesis
from fes.lti import loop


@dataclass(frozen=True)
class SampledLoop:
    """Margins of one loop: gain margin (dB), phase margin (deg), the crossovers (rad/s) and the
    peak sensitivity Ms = max |1 / (1 + L)| on the grid, with the delay in samples."""

    delay_samples: int
    gain_margin_dB: float
    phase_margin_deg: float
    gain_crossover_rad_s: float
    phase_crossover_rad_s: float
    peak_sensitivity: float


def zoh_plant(plant: control.LTI, sample_time_s: float) -> control.StateSpace:
    """The plant as the controller sees it: driven by a zero-order hold, sampled.

    Parameters
    ----------
    plant : control.LTI
        The continuous plant.
    sample_time_s : float
        The sample time.

    Returns
    -------
    control.StateSpace
        The ZOH-sampled plant.
    """
    return control.c2d(control.ss(plant), sample_time_s, method="zoh")


def loop_response(plant: control.LTI, controller: control.StateSpace, omega_rad_s: ArrayLike,
                  delay_samples: int = 0) -> np.ndarray:
    """L(e^{j w T}) = z^-d P_zoh K(z) on a grid below the Nyquist frequency (``controller`` is
    discrete, with the sample time ``controller.dt``).

    Parameters
    ----------
    plant : control.LTI
        The continuous plant.
    controller : control.StateSpace
        The discrete controller.
    omega_rad_s : array_like
        Angular frequencies below the Nyquist frequency.
    delay_samples : int, optional
        d, the computational delay in samples.

    Returns
    -------
    numpy.ndarray
        L at each frequency, complex.
    """
    omega = np.asarray(omega_rad_s, dtype=float)
    sample_time = float(controller.dt)
    plant_z = zoh_plant(plant, sample_time)
    delay = np.exp(-1j * omega * sample_time * delay_samples)
    return (synthesis.discrete_response(plant_z, omega)
            * synthesis.discrete_response(control.ss(controller), omega) * delay)


def nyquist_grid(sample_time_s: float, points: int = 20000) -> np.ndarray:
    """A logarithmic grid from 0.01 rad/s to just below the Nyquist frequency pi / T.

    Parameters
    ----------
    sample_time_s : float
        The sample time T.
    points : int, optional
        How many frequencies.

    Returns
    -------
    numpy.ndarray
        The grid in rad/s.
    """
    return np.logspace(-2, np.log10(0.9999 * np.pi / sample_time_s), points)


def sampled_margins(plant: control.LTI, controller: control.StateSpace,
                    delay_samples: int = 0, omega_rad_s: ArrayLike | None = None) -> SampledLoop:
    """Margins and Ms of the sampled loop z^-d P_zoh(z) K(z) (module docstring).

    Parameters
    ----------
    plant : control.LTI
        The continuous plant.
    controller : control.StateSpace
        The discrete controller.
    delay_samples : int, optional
        d, the computational delay in samples.
    omega_rad_s : array_like or None, optional
        The grid (default: :func:`nyquist_grid`).

    Returns
    -------
    SampledLoop
        Gain and phase margins with their crossovers, and the peak sensitivity Ms.
    """
    omega = (nyquist_grid(float(controller.dt)) if omega_rad_s is None
             else np.asarray(omega_rad_s, dtype=float))
    response = loop_response(plant, controller, omega, delay_samples)
    margins = loop.stability_margins(omega, response)
    return SampledLoop(int(delay_samples), margins.gain_margin_dB, margins.phase_margin_deg,
                       margins.gain_crossover_rad_s, margins.phase_crossover_rad_s,
                       float(np.max(1.0 / np.abs(1.0 + response))))


def continuous_margins(analysis: "synthesis.LoopAnalysis") -> SampledLoop:
    """The same numbers for the continuous loop P(s) K(s), read off an existing
    :func:`fes.synthesis.analyse` (delay 0), for the tables that set both side by side.

    Parameters
    ----------
    analysis : LoopAnalysis
        The continuous loop's analysis.

    Returns
    -------
    SampledLoop
        Its margins and Ms, with delay 0.
    """
    margins = analysis.margins
    return SampledLoop(0, margins.gain_margin_dB, margins.phase_margin_deg,
                       margins.gain_crossover_rad_s, margins.phase_crossover_rad_s,
                       float(analysis.peak_sensitivity))


def closed_loop_poles(plant: control.LTI, controller: control.StateSpace,
                      delay_samples: int = 0) -> np.ndarray:
    """The poles of the sampled loop closed by negative feedback, ``z^-d P_zoh(z) K(z)``.

    Parameters
    ----------
    plant
        The continuous plant, driven by a zero-order hold and sampled at ``controller.dt``.
    controller
        The discrete controller.
    delay_samples
        Samples of computation delay between the controller and the plant.

    Returns
    -------
    numpy.ndarray
        The closed loop's poles in the z-plane: it is stable when every one lies inside the unit
        circle.
    """
    sample_time = float(controller.dt)
    forward = control.series(control.ss(controller), zoh_plant(plant, sample_time))
    if delay_samples:
        delay = control.ss(control.tf([1.0], [1.0] + [0.0] * int(delay_samples), sample_time))
        forward = control.series(delay, forward)
    return np.asarray(control.feedback(forward, 1).poles())


@dataclass(frozen=True)
class SampledLoops:
    """The three loops of chapter 4's sampled-margins table for one controller: the continuous
    loop with the fast state removed, the sampled loop (ZOH plant, Tustin controller) and the
    sampled loop with one sample of computation delay."""

    continuous: SampledLoop
    held: SampledLoop
    delayed: SampledLoop


def sampled_loops(plant: control.LTI, controller: control.LTI, weights,
                  sample_time_s: float) -> SampledLoops:
    """Reduce the controller by its fast state, discretize it (Tustin) and read the margins of
    the continuous, the sampled and the delayed sampled loop (:class:`SampledLoops`).

    Parameters
    ----------
    plant : control.LTI
        The force plant P.
    controller : control.LTI
        The continuous controller K.
    weights : Weights
        The weights the continuous loop is analysed with.
    sample_time_s : float
        The sample time.

    Returns
    -------
    SampledLoops
        The three loops' margins.
    """
    reduced = synthesis.without_fast_state(controller)
    discrete = synthesis.discretize(reduced, sample_time_s)
    continuous = continuous_margins(synthesis.analyse(plant, reduced, weights))
    return SampledLoops(continuous, sampled_margins(plant, discrete, 0),
                        sampled_margins(plant, discrete, 1))


SWEPT_SAMPLES = 6
"""Samples of computation delay the sampled loop is checked with: 0 to 5."""


@dataclass(frozen=True)
class SampledDelays:
    """The sampled loop with 0 to 5 samples of computation delay: one row per delay, and the most
    samples up to which every smaller delay is stable too (-1: none)."""

    rows: dict[int, dict[str, float | bool]]
    survived: int
    sample_time_s: float
    delay_margin_s: float

    @property
    def failed(self) -> int:
        """The first delay, in samples, at which the loop fails (the last swept if none)."""
        return min(self.survived + 1, max(self.rows))

    @property
    def shown(self) -> int:
        """The delay whose margins the prose quotes: the survived one, or 0."""
        return self.survived if self.survived >= 0 else 0


def sampled_delays(plant: control.LTI, controller: control.LTI, sample_time_s: float,
                   delay_margin_s: float) -> SampledDelays:
    """The discrete controller (reduced by one state, discretized) through the hold with
    d = 0 ... 5 samples of computation delay (:data:`SWEPT_SAMPLES`): margins and the largest
    closed-loop |z| (:func:`sampled_margins`, :func:`closed_loop_poles`), section 4.8.

    Parameters
    ----------
    plant : control.LTI
        The continuous plant P.
    controller : control.LTI
        The continuous controller K; :func:`fes.design.synthesis.sampled_controller` reduces and
        discretizes it.
    sample_time_s : float
        The sample time, s.
    delay_margin_s : float
        The continuous loop's delay margin, s, kept beside the rows for comparison.

    Returns
    -------
    SampledDelays
        The rows and the delay survived.
    """
    discrete = synthesis.sampled_controller(controller, sample_time_s)
    rows = {}
    for samples in range(SWEPT_SAMPLES):
        margins = sampled_margins(plant, discrete, samples)
        largest = float(np.max(np.abs(closed_loop_poles(plant, discrete, samples))))
        rows[samples] = {"gain margin (dB)": margins.gain_margin_dB,
                         "phase margin (deg)": margins.phase_margin_deg,
                         "largest closed-loop |z|": largest, "stable": largest < 1.0}
    survived = max((d for d in rows if all(rows[e]["stable"] for e in range(d + 1))),
                   default=-1)
    return SampledDelays(rows, survived, sample_time_s, delay_margin_s)
