"""Frequency responses evaluated in bulk with numpy.

python-control builds and checks the systems; these functions evaluate them on whole frequency
grids at once (one batched linear solve instead of a python loop), which every Bode plot, norm and
sweep of the book uses.
"""

from __future__ import annotations

import control
import numpy as np
from numpy.typing import ArrayLike


def frequency_grid(low_rad_s: float, high_rad_s: float, points: int = 1000) -> np.ndarray:
    """A logarithmic grid of angular frequencies in rad/s.

    Parameters
    ----------
    low_rad_s, high_rad_s : float
        The first and the last frequency, in rad/s (positive).
    points : int, optional
        How many frequencies.

    Returns
    -------
    numpy.ndarray
        ``points`` frequencies in rad/s, equally spaced in log frequency.
    """
    return np.logspace(np.log10(low_rad_s), np.log10(high_rad_s), points)


def refined_grid(omega_rad_s: ArrayLike, indices: ArrayLike, points: int = 64) -> np.ndarray:
    """``omega_rad_s`` with a dense log-spaced grid of ``points`` added over the step on either
    side of each index: where a crossing or a peak was found, the sampled answer can then be
    read off ``points`` times finer without evaluating the whole range that finely.

    Parameters
    ----------
    omega_rad_s : array_like
        The grid, increasing, in rad/s.
    indices : array_like of int
        The grid indices to refine around (clipped to the grid).
    points : int, optional
        Added frequencies per grid step on each side of an index (``2 points + 1`` per index).

    Returns
    -------
    numpy.ndarray
        The sorted union of the grid and the added frequencies, without repeats.
    """
    omega = np.asarray(omega_rad_s, dtype=float)
    pieces = [omega]
    for i in np.unique(np.clip(np.asarray(indices, dtype=int), 0, omega.size - 1)):
        low, high = omega[max(i - 1, 0)], omega[min(i + 1, omega.size - 1)]
        if high > low:
            pieces.append(np.geomspace(low, high, 2 * points + 1))
    return np.unique(np.concatenate(pieces))


def frequency_response(system: control.LTI, omega_rad_s: ArrayLike) -> np.ndarray:
    """The complex response G(j omega) of a continuous-time system on a grid.

    Parameters
    ----------
    system
        A continuous-time ``control.StateSpace`` or ``control.TransferFunction``.
    omega_rad_s
        Angular frequencies in rad/s, any shape ``(n,)``.

    Returns
    -------
    numpy.ndarray
        Shape ``(n, outputs, inputs)``: C (j omega I - A)^-1 B + D for each frequency.

    Raises
    ------
    ValueError
        If the system is discrete-time.
    """
    omega = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
    ss = control.ss(system)
    if not ss.isctime():
        raise ValueError("frequency_response evaluates continuous-time systems only")
    a, b, c, d = (np.asarray(m, dtype=float) for m in (ss.A, ss.B, ss.C, ss.D))
    if a.shape[0] == 0:
        return np.broadcast_to(d.astype(complex), (omega.size, *d.shape)).copy()
    resolvent_b = np.linalg.solve(
        1j * omega[:, None, None] * np.eye(a.shape[0]) - a, np.broadcast_to(b, (omega.size,
                                                                               *b.shape)))
    return c @ resolvent_b + d


def siso_response(system: control.LTI, omega_rad_s: ArrayLike) -> np.ndarray:
    """G(j omega) of a single-input single-output system as a 1-D complex array.

    Parameters
    ----------
    system : control.LTI
        A continuous-time system with one input and one output.
    omega_rad_s : array_like
        Angular frequencies in rad/s, shape ``(n,)``.

    Returns
    -------
    numpy.ndarray
        G(j omega), complex, shape ``(n,)``.

    Raises
    ------
    ValueError
        If the system is not SISO (or, from :func:`frequency_response`, is discrete-time).
    """
    response = frequency_response(system, omega_rad_s)
    if response.shape[1:] != (1, 1):
        raise ValueError(f"expected a SISO system, got {response.shape[1]}x{response.shape[2]}")
    return response[:, 0, 0]


def magnitude_dB(response: ArrayLike) -> np.ndarray:
    """20 log10 |G|.

    Parameters
    ----------
    response : array_like
        Complex response values.

    Returns
    -------
    numpy.ndarray
        The magnitude in dB, of the same shape.
    """
    return 20.0 * np.log10(np.abs(np.asarray(response)))


def phase_deg(response: ArrayLike) -> np.ndarray:
    """Unwrapped phase of G in degrees (continuous along the grid).

    Parameters
    ----------
    response : array_like
        Complex response values along a frequency grid (unwrapped along the last axis).

    Returns
    -------
    numpy.ndarray
        The phase in degrees, of the same shape.
    """
    return np.degrees(np.unwrap(np.angle(np.asarray(response))))


def largest_singular_value(response: ArrayLike) -> np.ndarray:
    """sigma_bar(G(j omega)) for each frequency of a ``(n, outputs, inputs)`` response (eq. 2.26).

    Parameters
    ----------
    response : array_like
        A response of shape ``(n, outputs, inputs)`` (:func:`frequency_response`).

    Returns
    -------
    numpy.ndarray
        The largest singular value at each frequency, shape ``(n,)``.
    """
    return np.linalg.svd(np.asarray(response), compute_uv=False)[..., 0]


def hinf_norm_by_sweep(system: control.LTI, omega_rad_s: ArrayLike) -> tuple[float, float]:
    """The H-infinity norm estimated on a grid: sup over omega of sigma_bar (eq. 2.27).

    A grid gives a lower bound of the true norm; the peak frequency is returned so the grid can
    be refined around it.

    Parameters
    ----------
    system : control.LTI
        A continuous-time system.
    omega_rad_s : array_like
        The frequency grid in rad/s.

    Returns
    -------
    norm, peak_frequency_rad_s
    """
    omega = np.asarray(omega_rad_s, dtype=float)
    sigma = largest_singular_value(frequency_response(system, omega))
    peak = int(np.argmax(sigma))
    return float(sigma[peak]), float(omega[peak])


def interpolated_peak_frequency(omega_rad_s: np.ndarray, values: np.ndarray) -> float:
    """The frequency of the peak of ``values`` on a grid, placed by the parabola through the
    largest sample and its two neighbours (in log frequency).

    Read as the grid point of the largest sample, a peak's frequency jumps by a whole grid step
    when two samples near the top swap places, which a last-bit change can make them do; the
    parabola's vertex moves continuously instead.

    Parameters
    ----------
    omega_rad_s
        The grid, increasing.
    values
        The samples on it.

    Returns
    -------
    float
        The vertex's frequency, within the neighbours' interval; the grid point itself at either
        end of the grid.

    >>> w = np.array([1.0, 2.0, 4.0]); round(interpolated_peak_frequency(w, -np.log2(w / 2.5) ** 2), 6)
    2.5
    """
    omega = np.asarray(omega_rad_s, dtype=float)
    samples = np.asarray(values, dtype=float)
    top = int(np.argmax(samples))
    if top == 0 or top == samples.size - 1:
        return float(omega[top])
    x = np.log(omega[top - 1:top + 2])
    y = samples[top - 1:top + 2]
    left, right = x[1] - x[0], x[1] - x[2]
    denominator = left * (y[1] - y[2]) - right * (y[1] - y[0])
    if denominator == 0:
        return float(omega[top])
    vertex = x[1] - 0.5 * (left ** 2 * (y[1] - y[2]) - right ** 2 * (y[1] - y[0])) / denominator
    return float(np.exp(np.clip(vertex, x[0], x[2])))
