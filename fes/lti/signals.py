"""Test signals for identification (thesis section 3.3.2) and their spectra.

The random binary sequence follows MATLAB's ``idinput(N, 'rbs', band, levels)``: Gaussian white
noise, band-limited by an 8th-order Butterworth filter whose band edges are fractions of the
Nyquist frequency, then its sign, mapped to the two levels. It is seeded through a numpy
``Generator`` so that every record can be made again bit for bit.
"""

from __future__ import annotations

import numpy as np
import scipy.signal

BUTTERWORTH_ORDER = 8
"""Order of the band-limiting filter, as in MATLAB's idinput."""


def random_binary_sequence(samples: int, band: tuple[float, float] = (0.0, 1.0),
                           levels: tuple[float, float] = (-1.0, 1.0),
                           rng: np.random.Generator | int | None = None) -> np.ndarray:
    """A random binary sequence with the semantics of ``idinput(samples, 'rbs', band, levels)``.

    Parameters
    ----------
    samples
        Length of the sequence.
    band
        Pass band ``(low, high)`` as fractions of the Nyquist frequency, ``0 <= low < high <= 1``.
        ``(0, 1)`` leaves the noise white; ``(0, 0.1)`` at 1 kHz keeps 0-50 Hz.
    levels
        The two values the signal takes, ``(low, high)``.
    rng
        A numpy ``Generator`` or a seed.

    Returns
    -------
    numpy.ndarray
        ``samples`` values, each ``levels[0]`` or ``levels[1]``.

    Raises
    ------
    ValueError
        If ``band`` is not ``0 <= low < high <= 1``.

    Examples
    --------
    >>> u = random_binary_sequence(1000, (0.0, 0.1), (-0.5, 0.5), rng=1)
    >>> sorted(set(u.tolist()))
    [-0.5, 0.5]
    """
    low, high = band
    if not 0.0 <= low < high <= 1.0:
        raise ValueError("band must satisfy 0 <= low < high <= 1 (fractions of Nyquist)")
    generator = np.random.default_rng(rng)
    noise = generator.standard_normal(samples)
    if low > 0.0 and high < 1.0:
        sos = scipy.signal.butter(BUTTERWORTH_ORDER, [low, high], btype="bandpass", output="sos")
    elif low > 0.0:
        sos = scipy.signal.butter(BUTTERWORTH_ORDER, low, btype="highpass", output="sos")
    elif high < 1.0:
        sos = scipy.signal.butter(BUTTERWORTH_ORDER, high, btype="lowpass", output="sos")
    else:
        sos = None
    if sos is not None:
        noise = scipy.signal.sosfilt(sos, noise)
    return np.where(noise >= 0.0, levels[1], levels[0]).astype(float)


def white_noise(samples: int, std: float = 1.0,
                rng: np.random.Generator | int | None = None) -> np.ndarray:
    """Zero-mean Gaussian white noise of standard deviation ``std``.

    Parameters
    ----------
    samples : int
        Length of the sequence.
    std : float, optional
        The standard deviation, in the signal's unit.
    rng : numpy.random.Generator or int or None, optional
        A numpy ``Generator`` or a seed.

    Returns
    -------
    numpy.ndarray
        ``samples`` values.
    """
    return std * np.random.default_rng(rng).standard_normal(samples)


def amplitude_spectrum(signal: np.ndarray, sample_rate_Hz: float) -> tuple[np.ndarray, np.ndarray]:
    """The single-sided amplitude spectrum 2 |X(f)| / N of a real signal (thesis Figure 3.9).

    The mean is removed first so that the DC bin shows only what varies.

    Parameters
    ----------
    signal : numpy.ndarray
        The samples, real.
    sample_rate_Hz : float
        The sample rate.

    Returns
    -------
    frequency_Hz, amplitude
        Frequencies from 0 to Nyquist and the amplitude in the signal's unit.
    """
    values = np.asarray(signal, dtype=float)
    spectrum = np.fft.rfft(values - values.mean())
    amplitude = 2.0 * np.abs(spectrum) / values.size
    return np.fft.rfftfreq(values.size, d=1.0 / sample_rate_Hz), amplitude


def switching_count(signal: np.ndarray) -> int:
    """How many times a signal changes value between consecutive samples.

    Parameters
    ----------
    signal : numpy.ndarray
        The samples.

    Returns
    -------
    int
        The number of consecutive pairs that differ.
    """
    values = np.asarray(signal, dtype=float)
    return int(np.count_nonzero(np.diff(values) != 0.0))
