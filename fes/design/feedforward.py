"""The feedforward from the position part's current command (thesis section 4.8).

Both halves of the rig are the same kind of motor-driven screw, so the current that accelerates
the position part, scaled by ``Fs = P2 / P1``, is the current the force part needs to keep up
with it (eq. 4.44). Written out, ``Fs = (K2 / K1) (T1 s + 1) / (T2 s + 1)`` once the common
integrator cancels; the thesis then replaces it by a constant (eq. 4.45).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import ArrayLike


@dataclass(frozen=True)
class FeedforwardFilter:
    """Fs = P2 / P1 for P1 = K1 / (s (T1 s + 1)) and P2 = K2 / (s (T2 s + 1)).

    ``numerator`` and ``denominator`` are the unsimplified polynomials of eq. (4.44),
    ``K2 (T1 s^2 + s)`` over ``K1 (T2 s^2 + s)``, highest power first.
    """

    force_gain: float
    force_time_constant_s: float
    position_gain: float
    position_time_constant_s: float

    @property
    def numerator(self) -> np.ndarray:
        return self.position_gain * np.array([self.force_time_constant_s, 1.0, 0.0])

    @property
    def denominator(self) -> np.ndarray:
        return self.force_gain * np.array([self.position_time_constant_s, 1.0, 0.0])

    @property
    def dc_gain(self) -> float:
        """K2 / K1: the ratio of the speeds the two parts reach per ampere."""
        return self.position_gain / self.force_gain

    @property
    def high_frequency_gain(self) -> float:
        """K2 T1 / (K1 T2): the ratio of their accelerations per ampere."""
        return self.dc_gain * self.force_time_constant_s / self.position_time_constant_s

    def transfer_function(self) -> control.TransferFunction:
        """Fs in simplified form, (K2/K1) (T1 s + 1) / (T2 s + 1)."""
        return control.tf(self.dc_gain * np.array([self.force_time_constant_s, 1.0]),
                          [self.position_time_constant_s, 1.0])


def mean_gain_over_band(filter_: FeedforwardFilter, low_Hz: float, high_Hz: float,
                        points: int = 400) -> float:
    """The average of |Fs| over a log-spaced band: what a constant in its place would match.

    Parameters
    ----------
    filter_ : FeedforwardFilter
        Fs of eq. (4.44).
    low_Hz, high_Hz : float
        The band.
    points : int, optional
        Frequencies of the band's grid.

    Returns
    -------
    float
        The mean of |Fs| over the grid.
    """
    frequency = np.logspace(np.log10(low_Hz), np.log10(high_Hz), points)
    s = 2j * np.pi * frequency
    ratio = np.abs(np.polyval(filter_.numerator, s) / np.polyval(filter_.denominator, s))
    return float(np.mean(ratio))


def gain(filter_: FeedforwardFilter, frequency_Hz: ArrayLike) -> np.ndarray:
    """|Fs(j 2 pi f)|.

    Parameters
    ----------
    filter_ : FeedforwardFilter
        Fs of eq. (4.44).
    frequency_Hz : array_like
        The frequencies.

    Returns
    -------
    numpy.ndarray
        The gain at each frequency.
    """
    s = 2j * np.pi * np.asarray(frequency_Hz, dtype=float)
    return np.abs(np.polyval(filter_.numerator, s) / np.polyval(filter_.denominator, s))


def lead_corrected(gain: float, force_lead_m: float, position_lead_m: float) -> float:
    """The feedforward gain (or filter gain) corrected for the two leads.

    Eq. (4.44) matches the motor *angles*: Fs = P2 / P1 makes the force motor turn as the
    position motor does. The spring, though, is stretched by the difference of the nut
    *positions*, c_f theta_f - c_p theta_p with c = l / (2 pi), so keeping the spring's length
    needs theta_f = (l_p / l) theta_p, a current (l_p / l) P2 / P1 times the position part's. With
    the thesis's 4 mm position lead and a 5 mm force lead the factor is 0.8. The thesis, and this
    book's runs that reproduce it, use the uncorrected Fs.

    Parameters
    ----------
    gain : float
        The uncorrected gain.
    force_lead_m, position_lead_m : float
        The two screws' leads.

    Returns
    -------
    float
        ``gain`` times l_p / l.
    """
    return float(gain) * float(position_lead_m) / float(force_lead_m)
