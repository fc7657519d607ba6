"""Pinned lesson values: numbers a chapter's lesson rests on that are not claims of the thesis.

A page's hidden checks state facts of its lesson ("the sampled loop keeps a gain margin of ...").
Where such a fact is a number on the reference data, it is pinned here like a claim's value
(:mod:`fes.ledger.pins`), with the numerics that compute it and the tolerance that follows, so
that neither a notebook nor a test writes the number itself: :data:`LESSONS` names them,
``fes/book/lesson_values.json`` holds their values (``python tools/pin_values.py`` writes both files),
and :func:`problem` compares.

They belong to the book, above the pipeline: :func:`fes.book.pages.pinned.lesson_values` computes
them from the stages and the page modules, and the pins are not part of any stage's key, so a new
lesson value recomputes nothing.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

from fes.ledger import pins

LESSON_FILE = Path(__file__).parent / "lesson_values.json"
"""Our value of every lesson value on the reference data, with its numerics and tolerance."""


@dataclass(frozen=True)
class Lesson:
    """A pinned lesson value: its key, what it is (with its unit) and how it is computed (the
    name of one of :data:`fes.ledger.pins.NUMERICS`)."""

    key: str
    description: str
    numerics: str


LESSONS = (
    Lesson("sampled.held.gain_margin_dB", "gain margin of the sampled loop (ZOH plant, Tustin "
           "controller), dB", "fitted"),
    Lesson("sampled.held.phase_margin_deg", "phase margin of the sampled loop, deg", "fitted"),
    Lesson("sampled.delayed.gain_margin_dB", "gain margin of the sampled loop with one sample of "
           "computation delay, dB", "fitted"),
    Lesson("sampled.delayed.phase_margin_deg", "phase margin of the sampled loop with one sample "
           "of delay, deg", "fitted"),
    Lesson("sampled.delayed.peak_sensitivity", "Ms of the sampled loop with one sample of delay",
           "fitted"),
    Lesson("sampled.continuous.gain_margin_dB", "gain margin of the continuous loop with the "
           "reduced controller, dB", "fitted"),
    Lesson("reconstruction.zero_real_rad_s", "real part of the printed controller's lightly "
           "damped zero pair, rad/s", "direct"),
    Lesson("reconstruction.zero_imag_rad_s", "imaginary part of that zero pair, rad/s", "direct"),
    Lesson("reconstruction.stiffness_product_N_m", "k l^2 read off that zero pair, "
           "omega_n^2 = k l^2 / (4 pi^2 J) with the thesis's J, N m", "direct"),
    Lesson("design.disturbance.peak_N_per_A", "peak of |S P| of our loop, the force per unit "
           "of current disturbance at the plant input, N/A", "fitted"),
    Lesson("design.disturbance.peak_rad_s", "frequency of that peak, rad/s", "fitted"),
    Lesson("design.disturbance.step_peak_N", "largest force answer of our loop to a 1 A current "
           "step at the plant input, N", "fitted"),
    Lesson("design.tracking.plateau_low_dB", "lowest |F T| of our loop from 10 to 30 Hz, dB",
           "fitted"),
    Lesson("design.tracking.plateau_high_dB", "highest |F T| of our loop from 10 to 30 Hz, dB",
           "fitted"),
    Lesson("design.prefilter.bandwidth_Hz", "-3 dB frequency of the prefilter F alone, Hz",
           "direct"),
    Lesson("robust.delay.samples_survived", "samples of computation delay the sampled loop of "
           "our controller survives", "direct"),
    Lesson("robust.delay.parametric_margin_pct", "robust-stability margin to the parameters "
           "alone on the delay study's grid, %", "mu"),
    Lesson("robust.delay.exact_delay_margin_pct", "1 / ||l_I T||, the margin to the exact "
           "delay cover alone, %", "mu"),
    Lesson("robust.delay.exact_joint_margin_pct", "margin to the parameters and the exact delay "
           "cover together, %", "mu"),
)
"""Every pinned lesson value."""

BY_KEY = {lesson.key: lesson for lesson in LESSONS}


def pinned(path: Path = LESSON_FILE) -> dict[str, float]:
    """The pinned lesson values, by key.

    Parameters
    ----------
    path : pathlib.Path, optional
        The file (default :data:`LESSON_FILE`).

    Returns
    -------
    dict
        Key to value; empty when the file is missing.
    """
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return {}
    return {key: float(entry["value"]) for key, entry in document["values"].items()}


def tolerance(key: str, value: float) -> float:
    """The allowed deviation of lesson value ``key`` from ``value``.

    Parameters
    ----------
    key : str
        One of :data:`LESSONS`.
    value : float
        The pinned value.

    Returns
    -------
    float
        The tolerance its numerics give.

    Raises
    ------
    KeyError
        For a key that is not a lesson value.
    """
    return pins.NUMERICS[BY_KEY[key].numerics].tolerance(value)


def problem(key: str, ours: float, pinned_values: dict[str, float] | None = None) -> str | None:
    """One line when ``ours`` is off its pin (or has none), else ``None``.

    Parameters
    ----------
    key : str
        One of :data:`LESSONS`.
    ours : float
        The value this build computed.
    pinned_values : dict, optional
        The pins (default: read :data:`LESSON_FILE`).

    Returns
    -------
    str or None
        What is wrong, naming the value, ours, the pin and the tolerance.

    Raises
    ------
    KeyError
        For a key that is not a lesson value.
    """
    lesson = BY_KEY[key]
    values = pinned() if pinned_values is None else pinned_values
    if key not in values:
        return f"{key} ({lesson.description}) has no pin: run python tools/pin_values.py"
    pin = values[key]
    allowed = tolerance(key, pin)
    if math.isfinite(ours) and abs(ours - pin) <= allowed:
        return None
    return (f"{key} ({lesson.description}): ours {ours:.10g}, pinned {pin:.10g}, "
            f"tolerance {allowed:.2g}")


def document(values: dict[str, float], fingerprint: str) -> dict:
    """The content of :data:`LESSON_FILE` for ``values`` computed on the reference data.

    Parameters
    ----------
    values : dict
        Key to value, for every lesson.
    fingerprint : str
        The reference data folder's fingerprint.

    Returns
    -------
    dict
        The JSON document.
    """
    return {
        "note": "Our value of every pinned lesson value on the thesis reference data (data/, "
                f"fingerprint {fingerprint[:12]}), with its numerics and tolerance "
                "(fes/book/lessons.py, fes/ledger/pins.py). Rewrite with python "
                "tools/pin_values.py after a deliberate change.",
        "values": {key: {"value": float(values[key]), "description": BY_KEY[key].description,
                         "numerics": BY_KEY[key].numerics,
                         "relative_tolerance": pins.NUMERICS[BY_KEY[key].numerics].relative}
                   for key in sorted(values)},
    }
