"""Loop analysis on a frequency grid: gain and phase margins with their crossover frequencies.

Margins are read off L(j omega) evaluated on a dense grid (thesis section 2.11-2.12, eq. 2.40 and
2.41): the gain crossover where |L| = 1 and the phase crossover where L crosses the negative real
axis, each located by linear interpolation between grid points. The tests check the result
against ``control.stability_margins``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import ArrayLike

from fes import freq


@dataclass(frozen=True)
class Margins:
    """Stability margins of a loop gain.

    ``gain_margin`` is the factor by which the gain may grow before L passes through -1
    (``inf`` if L never crosses the negative real axis); ``phase_margin_deg`` the phase that may
    be lost at the gain crossover (``inf`` if |L| never crosses 1).
    """

    gain_margin: float
    phase_crossover_rad_s: float
    phase_margin_deg: float
    gain_crossover_rad_s: float

    @property
    def gain_margin_dB(self) -> float:
        """20 log10 of the gain margin."""
        return 20.0 * math.log10(self.gain_margin) if math.isfinite(self.gain_margin) else math.inf

    @property
    def delay_margin_s(self) -> float:
        """The delay the loop tolerates, PM / omega_c (phase margin in rad over the gain
        crossover): a pure delay has unit gain, so it only removes phase omega theta at the
        crossover (Skogestad and Postlethwaite, section 2.4.3). Exact for a loop with one gain
        crossover; with several, the smallest PM_i / omega_ci decides, which this does not
        search."""
        if not (math.isfinite(self.phase_margin_deg) and self.gain_crossover_rad_s > 0):
            return math.inf
        return math.radians(self.phase_margin_deg) / self.gain_crossover_rad_s


def _crossings(values: np.ndarray) -> np.ndarray:
    """Indices i where ``values`` changes sign between i and i + 1."""
    sign = np.sign(values)
    return np.flatnonzero(sign[:-1] * sign[1:] < 0)


def stability_margins(omega_rad_s: ArrayLike, loop_response: ArrayLike) -> Margins:
    """Gain and phase margins of L(j omega) sampled on an increasing grid.

    Among several crossings the smallest margin is returned, as ``control.stability_margins``
    does. The accuracy is set by the grid: a few thousand log-spaced points give margins to
    better than 0.01 dB and 0.01 deg for smooth loops.

    Parameters
    ----------
    omega_rad_s : array_like
        The frequency grid in rad/s, increasing.
    loop_response : array_like
        L(j omega) on that grid, complex.

    Returns
    -------
    Margins
        The gain margin (a factor) and the phase margin with their crossover frequencies.
    """
    omega = np.asarray(omega_rad_s, dtype=float)
    loop = np.asarray(loop_response, dtype=complex)
    log_omega = np.log(omega)

    log_magnitude = np.log(np.abs(loop))
    phase_margin, gain_crossover = math.inf, math.nan
    for i in _crossings(log_magnitude):
        t = log_magnitude[i] / (log_magnitude[i] - log_magnitude[i + 1])
        value = loop[i] + t * (loop[i + 1] - loop[i])
        margin = (math.degrees(np.angle(value)) + 180.0) % 360.0
        margin = margin - 360.0 if margin > 180.0 else margin
        if abs(margin) < abs(phase_margin):
            phase_margin = margin
            gain_crossover = math.exp(log_omega[i] + t * (log_omega[i + 1] - log_omega[i]))

    gain_margin, phase_crossover = math.inf, math.nan
    imaginary = loop.imag
    for i in _crossings(imaginary):
        t = imaginary[i] / (imaginary[i] - imaginary[i + 1])
        real = loop.real[i] + t * (loop.real[i + 1] - loop.real[i])
        if real < 0 and 1.0 / -real < gain_margin:
            gain_margin = 1.0 / -real
            phase_crossover = math.exp(log_omega[i] + t * (log_omega[i + 1] - log_omega[i]))
    return Margins(float(gain_margin), float(phase_crossover), float(phase_margin),
                   float(gain_crossover))


def _crossing_frequency(omega: np.ndarray, magnitude: np.ndarray, index: int,
                        level: float) -> float:
    """The frequency between ``index`` and ``index + 1`` where ``magnitude`` meets ``level``,
    by interpolation in log-log coordinates."""
    x0, x1 = np.log(omega[index]), np.log(omega[index + 1])
    y0, y1 = np.log(magnitude[index]), np.log(magnitude[index + 1])
    return float(np.exp(x0 + (np.log(level) - y0) * (x1 - x0) / (y1 - y0)))


@dataclass(frozen=True)
class Bandwidths:
    """Three readings of "bandwidth" of one loop, in Hz (Skogestad and Postlethwaite, 2.4.5).

    ``sensitivity_Hz``: omega_B, where |S| first rises to 1/sqrt(2) from below, the frequency up
    to which feedback reduces the error; ``complementary_Hz``: omega_BT, the highest frequency
    where |T| falls through 1/sqrt(2), up to which the output follows at all (a peaking T
    puts it beyond omega_B); ``tracking_Hz``: the first -3 dB point of the tracking response
    |F T| with the prefilter, the thesis's figure; ``prefilter_Hz``: that of F alone."""

    sensitivity_Hz: float
    complementary_Hz: float
    tracking_Hz: float
    prefilter_Hz: float


def bandwidths(omega_rad_s: ArrayLike, loop_response: ArrayLike,
               prefilter_response: ArrayLike) -> Bandwidths:
    """The :class:`Bandwidths` of L on an increasing grid (``inf`` or ``nan`` where a level is
    never crossed).

    Parameters
    ----------
    omega_rad_s : array_like
        The frequency grid in rad/s, increasing.
    loop_response : array_like
        L(j omega) on that grid, complex.
    prefilter_response : array_like
        F(j omega) of the reference prefilter on that grid.

    Returns
    -------
    Bandwidths
        omega_B, omega_BT, the tracking bandwidth of F T and that of F alone, in Hz.
    """
    omega = np.asarray(omega_rad_s, dtype=float)
    loop = np.asarray(loop_response, dtype=complex)
    prefilter = np.asarray(prefilter_response, dtype=complex)
    level = 1.0 / math.sqrt(2.0)
    s = np.abs(1.0 / (1.0 + loop))
    t = np.abs(loop / (1.0 + loop))

    def first_below(magnitude: np.ndarray) -> float:
        relative = magnitude / magnitude[0]
        below = np.flatnonzero(relative < level)
        if below.size == 0:
            return math.inf
        return _crossing_frequency(omega, relative, int(below[0]) - 1, level) / (2 * math.pi)

    above = np.flatnonzero(s >= level)
    omega_b = (math.nan if above.size == 0 or above[0] == 0
               else _crossing_frequency(omega, s, int(above[0]) - 1, level) / (2 * math.pi))
    t_above = np.flatnonzero(t >= level)
    omega_bt = (math.nan if t_above.size == 0 or t_above[-1] == omega.size - 1
                else _crossing_frequency(omega, t, int(t_above[-1]), level) / (2 * math.pi))
    return Bandwidths(omega_b, omega_bt, first_below(np.abs(prefilter * t)),
                      first_below(np.abs(prefilter)))


def gain_margin_text(margins: Margins, nyquist_rad_s: float) -> str:
    """The gain margin in words, with only the digits the model holds.

    A phase crossover far above the Nyquist frequency of the sampled loop lies where the
    continuous model says nothing about the bench, and where the loop's phase hovers near -180
    deg: there the crossover and the margin move by tens of per cent with the last bits of the
    identified plant (seen across BLAS kernels). They are then stated as bounds, not numbers.

    Parameters
    ----------
    margins
        The continuous loop's margins.
    nyquist_rad_s
        The Nyquist frequency of the sampled loop, pi times the sample rate.

    Returns
    -------
    str
        E.g. ``"above 100 dB, read at a phase crossover more than 100 times the Nyquist
        frequency"`` or ``"10.3 dB, read at a phase crossover of 544 rad/s, below the Nyquist
        frequency"``.

    >>> gain_margin_text(Margins(10 ** (124 / 20), 5.4e5, 47.8, 301.0), 3141.6)
    'above 100 dB, read at a phase crossover more than 100 times the Nyquist frequency'
    >>> gain_margin_text(Margins(10 ** (10.34 / 20), 543.9, 38.6, 226.6), 3141.6)
    '10.3 dB, read at a phase crossover of 544 rad/s, below the Nyquist frequency'
    """
    ratio = margins.phase_crossover_rad_s / nyquist_rad_s
    if not np.isfinite(margins.gain_margin_dB):
        return "infinite: the phase never crosses -180 deg"
    if ratio > 10:
        decade = 10 ** int(np.floor(np.log10(ratio)))
        floor_dB = 10 * int(margins.gain_margin_dB // 10) if margins.gain_margin_dB < 100 else 100
        return (f"above {floor_dB} dB, read at a phase crossover more than {decade} times the "
                "Nyquist frequency")
    return (f"{margins.gain_margin_dB:.1f} dB, read at a phase crossover of "
            f"{margins.phase_crossover_rad_s:.0f} rad/s, "
            + ("below" if ratio < 1 else "above") + " the Nyquist frequency")


def static_sensitivity_dB(plant: control.LTI, controller: control.LTI) -> float:
    """|S(0)| in dB, read at zero frequency itself: ``1 / (1 + P(0) K(0))``.

    A grid that starts at 0.01 rad/s reads a slightly different number for a loop without
    integral action whose |S| is still rising there (thesis eq. 4.5).

    Parameters
    ----------
    plant, controller
        The two halves of the loop, continuous.

    Returns
    -------
    float
        20 log10 |S(0)|.
    """
    zero = np.array([0.0])
    loop_at_zero = freq.siso_response(plant, zero)[0] * freq.siso_response(controller, zero)[0]
    return float(20.0 * np.log10(abs(1.0 / (1.0 + loop_at_zero))))
