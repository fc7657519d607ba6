"""Sentences chosen from the numbers they describe.

A page that compares, ranks, gives a direction or a verdict ("inside the band", "cuts",
"grow", "met with room to spare", "lies between") must say what the numbers say on every rig,
not what they said on the thesis's. Each function here takes the values a sentence is about and
returns the words for them; the notebooks glue the result into their prose
(``glue("name", prose.scaling(...), display=False)`` and ``{glue:text}`name```), so that the
choice is made once, here, and tested over a matrix of rigs (``tests/test_prose.py``).

Every function is pure: numbers (and, for the data's origin, the constants of ``rig.toml``) in,
a string out. A sentence true only of the thesis's rig names the thesis.
"""

from __future__ import annotations

import math
from typing import Iterable, Mapping

from fes.folder.params import RigConstants
from fes.folder.requirements import RequirementResult

ROOM = 0.05
"""A requirement met by more than this fraction of its bound is met "with room to spare"."""

SAME = 0.01
"""Relative changes smaller than this are "about the same" (a ratio within 1 % of 1)."""

LIGHT_DAMPING, HEAVY_DAMPING = 0.05, 0.7
"""Damping ratios below the first are light, above the second heavy, moderate between."""

DELAY_MATTERS_DEG = 5.0
"""Phase that one sample of delay takes at crossover, above which it matters to the margins."""


def band_position(frequency_Hz: float, band_Hz: float,
                  band: str = "the band the bench must cover") -> str:
    """Where a frequency lies against a band from 0 to ``band_Hz``.

    Parameters
    ----------
    frequency_Hz
        The frequency (a resonance, a crossover).
    band_Hz
        The band's upper edge (the bandwidth requirement).
    band
        What the band is, after its width.

    Returns
    -------
    str
        ``"inside the 10 Hz band ..."``, ``"above the 10 Hz band ..."`` or ``"at the edge of
        ..."`` (within :data:`SAME`).
    """
    where = ("at the edge of" if math.isclose(frequency_Hz, band_Hz, rel_tol=SAME)
             else "inside" if frequency_Hz < band_Hz else "above")
    return f"{where} the {band_Hz:g} Hz {band.removeprefix('the ')}"


def damping_words(zeta: float) -> str:
    """A damping ratio in words: ``"light"``, ``"moderate"`` or ``"heavy"``.

    Parameters
    ----------
    zeta
        The damping ratio.

    Returns
    -------
    str
        The word, from :data:`LIGHT_DAMPING` and :data:`HEAVY_DAMPING`.
    """
    return ("light" if zeta < LIGHT_DAMPING else "heavy" if zeta > HEAVY_DAMPING
            else "moderate")


def damping_sentence(zeta: float) -> str:
    """``"That is moderate damping, not light (a structural mode of 0.01 would be light)"``,
    for the damping ratio given.

    Parameters
    ----------
    zeta
        The damping ratio.

    Returns
    -------
    str
        The sentence, without its full stop.
    """
    words = damping_words(zeta)
    if words == "light":
        return "That is light damping, as light as a structural mode's (0.01 or so)"
    if words == "heavy":
        return "That is heavy damping: the pair barely rings"
    return "That is moderate damping, not light (a structural mode of 0.01 would be light)"


def scaling(ratio: float, what: str = "the largest deviation") -> str:
    """What a factor does to a quantity: ``"cuts the largest deviation to 0.37 of its value"``,
    ``"multiplies the largest deviation by 2.52"`` or ``"leaves ... about unchanged"``.

    Parameters
    ----------
    ratio
        The quantity with the change over the quantity without it.
    what
        The quantity, as the sentence names it.

    Returns
    -------
    str
        The verb phrase.
    """
    if math.isclose(ratio, 1.0, rel_tol=SAME):
        return f"leaves {what} about unchanged ({ratio:.2f} of its value)"
    if ratio < 1.0:
        return f"cuts {what} to {ratio:.2f} of its value"
    return f"multiplies {what} by {ratio:.2f}"


def trend(before: float, after: float, plural: bool = True) -> str:
    """The direction of a change: ``"grow"``, ``"shrink"`` or ``"stay about the same"`` (the
    singular forms with ``plural=False``).

    Parameters
    ----------
    before, after
        The value before and after the change.
    plural
        Whether the subject is plural (``"the margins grow"``) or not (``"the margin grows"``).

    Returns
    -------
    str
        The verb.
    """
    if math.isclose(before, after, rel_tol=SAME):
        return "stay about the same" if plural else "stays about the same"
    if after > before:
        return "grow" if plural else "grows"
    return "shrink" if plural else "shrinks"


def between(value: float, first: float, second: float, name: str = "the two") -> str:
    """Where a value lies against two others: ``"lies between the two"``, ``"lies above both"``
    or ``"lies below both"``.

    Parameters
    ----------
    value
        The value placed.
    first, second
        The two others, in either order.
    name
        What the two are, for the first phrase.

    Returns
    -------
    str
        The verb phrase.
    """
    low, high = sorted((first, second))
    if low <= value <= high:
        return f"lies between {name}"
    return "lies above both" if value > high else "lies below both"


def closer(value: float, first: float, first_name: str, second: float,
           second_name: str) -> str:
    """Which of two values another lies nearer (on a log scale, for gains): ``"closer to the
    high-frequency limit than to 0.05"``.

    Parameters
    ----------
    value
        The value placed (positive).
    first, second
        The two others (positive).
    first_name, second_name
        How the sentence names them.

    Returns
    -------
    str
        The phrase.
    """
    near_first = abs(math.log(value / first)) <= abs(math.log(value / second))
    return (f"closer to {first_name} than to {second_name}" if near_first
            else f"closer to {second_name} than to {first_name}")


def feedforward_used(gain: float | None, label: str, thesis_constant: float) -> str:
    """Which feedforward the rig's runs use and whose choice it is.

    Parameters
    ----------
    gain
        The constant gain used, or ``None`` where the filter Fs itself is used.
    label
        Whose choice (:func:`fes.choices.choice_label`).
    thesis_constant
        The thesis's constant of eq. 4.45.

    Returns
    -------
    str
        The sentence, with its full stop.
    """
    if gain is None:
        return f"This rig's runs use the filter Fs itself ({label})."
    if math.isclose(gain, thesis_constant, rel_tol=1e-12):
        return f"This rig's runs use the thesis's constant {gain:g} ({label})."
    return (f"This rig's runs use the constant {gain:.4g} ({label}), not the thesis's "
            f"{thesis_constant:g}.")


def compared(value: float, other: float, smaller_is_better: bool = True) -> str:
    """``"does better than"``, ``"does worse than"`` or ``"does about as well as"`` (within
    :data:`SAME`), for a value against another.

    Parameters
    ----------
    value, other
        The value judged and the one it is judged against.
    smaller_is_better
        Whether the smaller value is the better (a deviation, an error).

    Returns
    -------
    str
        The verb phrase.
    """
    if math.isclose(value, other, rel_tol=SAME):
        return "does about as well as"
    return "does better than" if (value < other) == smaller_is_better else "does worse than"


def requirement_verdict(result: RequirementResult, room: float = ROOM) -> str:
    """One requirement's verdict: ``"met with room to spare"``, ``"met narrowly"``, ``"not
    met"`` or ``"not computed"``.

    Parameters
    ----------
    result
        The requirement and our value of it.
    room
        The fraction of the bound by which a requirement is met with room to spare.

    Returns
    -------
    str
        The verdict.
    """
    r = result.requirement
    if result.ours is None:
        return "not computed"
    if not result.met:
        return "not met"
    slack = (result.ours - r.bound) if r.relation == ">=" else (r.bound - result.ours)
    return "met with room to spare" if slack > room * abs(r.bound) else "met narrowly"


def requirements_sentence(results: Iterable[RequirementResult], room: float = ROOM) -> str:
    """The requirements grouped by verdict, each with our value and its bound: ``"met with room
    to spare: the largest force error (41 N against at most 150 N); met narrowly: the force
    bandwidth (10.2 Hz against at least 10 Hz)"``.

    Parameters
    ----------
    results
        The requirements beside our values (:func:`fes.requirements.check`).
    room
        As for :func:`requirement_verdict`.

    Returns
    -------
    str
        The groups, separated by semicolons, in the order met with room, narrowly, not met.
    """
    groups: dict[str, list[str]] = {}
    for result in results:
        r = result.requirement
        words = {">=": "at least", "<=": "at most"}[r.relation]
        shown = "not computed" if result.ours is None else f"{result.ours:.3g} {r.unit}"
        groups.setdefault(requirement_verdict(result, room), []).append(
            f"{r.description} ({shown} against {words} {r.bound:g} {r.unit})")
    order = ("met with room to spare", "met narrowly", "not met", "not computed")
    return "; ".join(f"{verdict}: " + ", ".join(groups[verdict])
                     for verdict in order if verdict in groups)


#: The key of the force-bandwidth requirement (section 3.1.2), which two readings judge.
BANDWIDTH_KEY = "bandwidth_Hz"


def requirements_summary(results: Iterable[RequirementResult], ratio_at_required: float,
                         room: float = ROOM) -> str:
    """:func:`requirements_sentence` for every requirement but the force bandwidth, then the
    bandwidth by both of chapter 5.1's readings: the first crossing of 1/sqrt(2), which the
    table scores as the thesis does, and the amplitude ratio at the required frequency, the
    well-conditioned question, "with little to spare" within 5 % of the line.

    Parameters
    ----------
    results
        The requirements beside our values (:func:`fes.requirements.check`).
    ratio_at_required : float
        The simulated amplitude ratio at the required bandwidth.
    room
        As for :func:`requirement_verdict`.

    Returns
    -------
    str
        The summary; without a bandwidth requirement, :func:`requirements_sentence` itself.
    """
    results = list(results)
    bandwidth = next((r for r in results if r.requirement.key == BANDWIDTH_KEY), None)
    if bandwidth is None or bandwidth.ours is None:
        return requirements_sentence(results, room)
    others = requirements_sentence([r for r in results if r is not bandwidth], room)
    bound = bandwidth.requirement.bound
    line = 1.0 / math.sqrt(2.0)
    reading = ("meets" if ratio_at_required >= line else "misses") + (
        " the 1/√2 line with little to spare" if abs(ratio_at_required / line - 1) < ROOM
        else " the 1/√2 line clearly")
    clause = (f"the force bandwidth is {'met' if bandwidth.met else 'not met'} by the first "
              f"crossing ({bandwidth.ours:.3g} {bandwidth.requirement.unit} against at least "
              f"{bound:g} {bandwidth.requirement.unit}), and at {bound:g} "
              f"{bandwidth.requirement.unit} the ratio {ratio_at_required:.3f} {reading}")
    return f"{others}; {clause}" if others else clause


def robust_performance(margin_pct: float, worst_gain: float) -> str:
    """What the two robust-performance numbers say together: the RP margin (the reciprocal of
    the mu upper bound's peak, a guarantee) and the worst weighted gain over a grid of plants in
    the full box (a lower bound on the worst case).

    Parameters
    ----------
    margin_pct
        The robust-performance margin, per cent of the modelled uncertainty.
    worst_gain
        The largest weighted gain found over the plants of the box at 100 %.

    Returns
    -------
    str
        A sentence (without its full stop): met (the margin is 100 % or more), not met (a plant
        in the box exceeds a gain of 1), or on the edge (neither number decides).
    """
    if margin_pct >= 100.0:
        return ("Both say the same thing about this design: it meets robust performance, with a "
                f"margin of {margin_pct:.1f} % and no plant of the grid above a gain of 1")
    if worst_gain > 1.0:
        return (f"Both say the same thing about this design: it misses robust performance; a "
                f"plant inside the box reaches a weighted gain of {worst_gain:.3f}, above 1")
    return ("Both say the same thing about this design: it sits on the edge of robust "
            "performance, and our data cannot tell on which side")


def bounds_sides(margin_pct: float, worst_gain: float) -> str:
    """How the two numbers of :func:`robust_performance` sit against the line of 1 (100 %):
    ``"Two numbers, one below and one above the line, and no contradiction"`` or the case that
    holds.

    Parameters
    ----------
    margin_pct, worst_gain
        As for :func:`robust_performance`.

    Returns
    -------
    str
        The phrase, without its full stop.
    """
    margin_below, gain_above = margin_pct < 100.0, worst_gain > 1.0
    if margin_below and not gain_above:
        return "Two numbers, one on each side of the line, and no contradiction"
    if margin_below:
        return "Two numbers, both on the wrong side of the line"
    if gain_above:
        return ("Two numbers that cannot both hold (a margin of 100 % or more guarantees a gain "
                "below 1 over the whole box), a numerical fault to report")
    return "Two numbers, both on the safe side of the line"


def sample_rate_sentence(sample_rate_Hz: float, thesis_sample_rate_Hz: float,
                         crossover_Hz: float, delay_phase_deg: float) -> str:
    """The thesis's "1000 Hz is high enough", said of this rig's sample rate and its loop.

    Parameters
    ----------
    sample_rate_Hz
        This rig's sample rate.
    thesis_sample_rate_Hz
        The thesis's (the claims registry's).
    crossover_Hz
        The continuous loop's gain crossover.
    delay_phase_deg
        The phase one sample of delay takes at that crossover.

    Returns
    -------
    str
        The sentence, with its full stop.
    """
    rate = (f'"{thesis_sample_rate_Hz:g} Hz is high enough" (the thesis, of its bench)'
            if math.isclose(sample_rate_Hz, thesis_sample_rate_Hz) else
            f'The thesis\'s "{thesis_sample_rate_Hz:g} Hz is high enough", said here of this '
            f"rig's {sample_rate_Hz:g} Hz,")
    share = 100.0 * crossover_Hz / sample_rate_Hz
    if delay_phase_deg > DELAY_MATTERS_DEG:
        return (f"{rate} holds for the controller's frequency response, which the figure above "
                "shows to be followed closely; it does not hold for the margins, because the "
                f"crossover sits at {share:.1f} % of the sample rate, where a sample of delay is "
                f"{delay_phase_deg:.0f}°.")
    return (f"{rate} holds for the controller's frequency response and for the margins: the "
            f"crossover sits at {share:.2f} % of the sample rate, where a sample of delay is "
            f"only {delay_phase_deg:.1f}°.")


def nyquist_fraction(sample_rate_Hz: float, fraction: float) -> str:
    """A fraction of the Nyquist frequency in hertz: ``"a tenth of the Nyquist frequency
    (50 Hz)"`` at 1 kHz.

    Parameters
    ----------
    sample_rate_Hz
        The sample rate.
    fraction
        The fraction of the Nyquist frequency.

    Returns
    -------
    str
        The phrase, with the frequency in hertz to three significant digits.
    """
    names = {0.1: "a tenth", 0.5: "half", 0.25: "a quarter"}
    name = names.get(fraction, f"{fraction:g}")
    return f"{name} of the Nyquist frequency ({fraction * sample_rate_Hz / 2:.3g} Hz)"


def is_inferred(source: str) -> bool:
    """Whether a ``rig.toml`` source says the value was inferred rather than measured.

    Parameters
    ----------
    source
        The ``source`` text of a key.

    Returns
    -------
    bool
        True when the text starts with "inferred".
    """
    return source.strip().lower().startswith("inferred")


def constant_origin(constants: RigConstants, field: str) -> str:
    """Where one constant of ``rig.toml`` comes from: ``"assumed"``, ``"inferred"``, ``"set in
    the virtual rig's truth"`` (a synthetic rig) or ``"measured"``.

    Parameters
    ----------
    constants
        The rig's constants, with their sources and assumed flags.
    field
        The constant's field, e.g. ``spring_constant_N_per_m``.

    Returns
    -------
    str
        The origin, in words.
    """
    if field in constants.assumed:
        return "assumed"
    if is_inferred(constants.sources.get(field, "")):
        return "inferred"
    return "set in the virtual rig's truth" if constants.synthetic else "measured"


def spring_caveat(constants: RigConstants) -> str:
    """The robustness chapter's caveat on the spring, for where this rig's spring constant
    comes from (:func:`constant_origin`): plain text, after a bullet's lead-in "The spring.".

    Parameters
    ----------
    constants
        The rig's constants.

    Returns
    -------
    str
        The sentences.
    """
    origin = constant_origin(constants, "spring_constant_N_per_m")
    source = constants.sources.get("spring_constant_N_per_m", "")
    tail = ("A lab should identify the force plant with the spring in (a chirp against a locked "
            "nut) before trusting the cancellation.")
    plant = ("The identification of section 3.3 runs with the spring removed, so the resonance "
             "that the whole design cancels, its frequency and its damping, rests on ")
    if origin == "inferred":
        return (f"It was never measured. {plant}a spring constant inferred (rig.toml: "
                f"\"{source}\"), not on a record of the force plant. " + tail)
    if origin == "assumed":
        return (f"Its constant is assumed (rig.toml marks it assumed = true). {plant}that guess, "
                "not on a record of the force plant. " + tail)
    if origin == "measured":
        return (f"Its constant was measured (rig.toml: \"{source}\"), but the force plant was "
                f"not identified. {plant}that constant and the free stage's fit, not on a "
                "record of the force plant. " + tail)
    return ("Its constant is set in the virtual rig's truth, so the cancellation is exact up "
            "to the identification's error; on a real bench it would rest on a measured "
            "constant. " + tail)


def bench_name(synthetic: bool) -> str:
    """``"the virtual bench"`` for synthetic logs, ``"the bench"`` for measured ones.

    Parameters
    ----------
    synthetic
        Whether the logs are synthetic.

    Returns
    -------
    str
        The name.
    """
    return "the virtual bench" if synthetic else "the bench"


def plants_origin(is_reference: bool, nominal_given: bool) -> str:
    """Whose motor-side plant P1 the "thesis" designs of a rig use: ``"the thesis's"`` on the
    reference rig, ``"this rig's nominal (rig.toml's)"`` where ``rig.toml`` gives a nominal
    process model, ``"this rig's identified"`` where it gives none (the identified one stands in).

    Parameters
    ----------
    is_reference
        Whether the rig is the thesis's reference data.
    nominal_given
        Whether ``rig.toml`` gives a nominal process model.

    Returns
    -------
    str
        The possessive phrase.
    """
    if is_reference:
        return "the thesis's"
    return "this rig's nominal (rig.toml's)" if nominal_given else "this rig's identified"


def identified_models(values: Mapping[str, float]) -> str:
    """The two identified models of section 3.3, each named: the one the design uses (with
    Coulomb friction) and the thesis's structure (eq. 3.23, no friction term), which the
    ledger's ``ident.`` claims compare with the thesis.

    Parameters
    ----------
    values
        The computed values by dotted key (``ident.process_gain_rad_per_A_s``,
        ``ident.linear.process_gain_rad_per_A_s`` and the time constants).

    Returns
    -------
    str
        One sentence, with its full stop; empty when the rig has no identification.
    """
    if "ident.process_gain_rad_per_A_s" not in values:
        return ""
    v = values
    return (f"Identified: Kp = {v['ident.process_gain_rad_per_A_s']:.2f} rad/(A s), "
            f"Tp1 = {v['ident.process_time_constant_s']:.4g} s with Coulomb friction "
            f"({v['ident.friction_torque_Nm']:.3g} N m), the model the design uses; the "
            "thesis's structure without friction (eq. 3.23, the ledger's ident. claims) fits "
            f"Kp = {v['ident.linear.process_gain_rad_per_A_s']:.2f} rad/(A s), "
            f"Tp1 = {v['ident.linear.process_time_constant_s']:.4g} s.")


def sampled_loop_sentence(values: Mapping[str, float]) -> str:
    """The bench's loop in one sentence: gain and phase margins and peak sensitivity of the
    sampled loop, without and with one sample of delay (``loop.sampled*`` values).

    Parameters
    ----------
    values
        The computed values by dotted key.

    Returns
    -------
    str
        The sentence, with its full stop.
    """
    parts = []
    for name, words in (("sampled", "sampled loop (ZOH plant, Tustin controller)"),
                        ("sampled_delayed", "with one sample of delay")):
        parts.append(f"{words}: gain margin {values[f'loop.{name}.gain_margin_dB']:.2f} dB, "
                     f"phase margin {values[f'loop.{name}.phase_margin_deg']:.2f} deg, "
                     f"peak sensitivity {values[f'loop.{name}.peak_sensitivity']:.3f}")
    return "The bench's " + "; ".join(parts) + "."


def sentences(values: Mapping[str, float], constants: RigConstants,
              results: Iterable[RequirementResult], bandwidth_bound_Hz: float,
              thesis_sample_rate_Hz: float) -> dict[str, str]:
    """The computed sentences of one rig that depend only on its values, by name: what the tests
    check against the numbers over the rig matrix.

    Parameters
    ----------
    values
        The computed values by dotted key (``python -m fes report --json``'s ``values``).
    constants
        The rig's constants (the data's origin).
    results
        The requirement results (:func:`fes.pipeline.requirement_results`).
    bandwidth_bound_Hz
        The rig's bandwidth requirement.
    thesis_sample_rate_Hz
        The thesis's sample rate (the reference ``rig.toml``'s).

    Returns
    -------
    dict
        Sentence name to text; a sentence whose values the rig lacks is left out.
    """
    v = values
    rate = constants.sample_rate_Hz
    crossover_rad_s = v["design.ours.gain_crossover_rad_s"]
    out = {
        "resonance_band": band_position(v["model.natural_frequency_Hz"], bandwidth_bound_Hz),
        "sample_rate": sample_rate_sentence(rate, thesis_sample_rate_Hz,
                                            crossover_rad_s / (2.0 * math.pi),
                                            math.degrees(crossover_rad_s / rate)),
        "feedforward_5mm": scaling(v["sim.feedforward_5mm_deviation_ratio"]),
        "robust_performance": robust_performance(v["robust.ours.rp_margin_pct"],
                                                 v["robust.ours.rp_worst_gain"]),
        "bounds_sides": bounds_sides(v["robust.ours.rp_margin_pct"],
                                     v["robust.ours.rp_worst_gain"]),
        "requirements": requirements_sentence(results),
        "spring_caveat": spring_caveat(constants),
        "delay_trend": trend(v["loop.sampled.gain_margin_dB"],
                             v["loop.sampled_delayed.gain_margin_dB"], plural=False),
        "sampled_loop": sampled_loop_sentence(v),
    }
    if "ident.process_gain_rad_per_A_s" in v:
        out["identified_models"] = identified_models(v)
    return out
