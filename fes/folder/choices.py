"""The design choices of a rig: the ``[design]`` section of ``rig.toml``.

A rig's constants (:mod:`fes.params`) say what the bench *is*; its design choices say what the
engineer *wants* of it: the mixed-sensitivity weights W1, W2, W3 and the prefilter F (thesis
eq. 4.26-4.28 and 4.30), the rule that picks the H-infinity bound gamma, the feedforward
(eq. 4.44 or 4.45), the position loop of section 5.1, the force command's rate limit and the
load-cell noise of the simulations. Every choice absent from the file is the thesis's, and is
marked so (``thesis`` is true), so that every page can say "thesis design choice" where it uses
one. ``data/README.md`` documents each key.

This module does no input/output: :func:`read_design` validates the parsed TOML table that
:mod:`fes.data` hands it, and raises :class:`fes.data.RigDataError` (through the ``fault``
callback) with one line naming the key and the fault.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Callable, Iterable

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from fes.lti.weights import Weights

GAMMA_RULES = ("bound", "factor")
"""``bound``: the central controller at a fixed bound, or ``fallback_factor`` times the rig's
optimal gamma where that bound cannot be met; ``factor``: always ``value`` times the optimum."""
THESIS_RATIO = "thesis_ratio"
"""The gamma rule a lab's rig without ``[design] gamma`` gets (:func:`by_thesis_method`): the
thesis's bound (``value``) over the optimal gamma of the thesis's plant and weights, times this
rig's optimum; the pipeline computes the thesis's optimum (:func:`fes.pipeline.designs`)."""
METHOD_SOURCE = "the thesis's method on this rig's plant"
"""How a choice made by the thesis's method, not its number, begins its source."""
FEEDFORWARD_RULES = ("constant", "mean_gain", "filter")
"""``constant``: a given gain on the position current (eq. 4.45); ``mean_gain``: the mean
gain of the filter Fs = P2 / P1 of eq. 4.44 (with our P1) over a band; ``filter``: Fs itself."""


@dataclass(frozen=True)
class Choice:
    """One numeric design choice: its value (SI), where it comes from, and whether it is the
    thesis's (the key is absent from ``rig.toml``, or gives the thesis's value)."""

    value: float
    source: str
    thesis: bool = True


@dataclass(frozen=True)
class TransferChoice:
    """A weight or the prefilter as polynomial coefficients in s, highest power first."""

    numerator: tuple[float, ...]
    denominator: tuple[float, ...]
    source: str
    thesis: bool = True

    def transfer_function(self):
        """The choice as a python-control transfer function."""
        import control

        return control.tf(list(self.numerator), list(self.denominator))


@dataclass(frozen=True)
class GammaPolicy:
    """How the bound gamma of our central controller is chosen (see :data:`GAMMA_RULES`)."""

    rule: str
    value: float
    fallback_factor: float
    source: str
    thesis: bool = True

    def bound(self, optimal_gamma: float) -> float:
        """The bound the rule asks for, given the rig's optimal gamma (the fallback is decided by
        the synthesis, which knows whether the bound can be met).

        Parameters
        ----------
        optimal_gamma : float
            The optimal gamma of the rig's plant and weights.

        Returns
        -------
        float
            ``value`` for the rule ``bound``, else ``value`` times ``optimal_gamma``.
        """
        return self.value if self.rule == "bound" else self.value * optimal_gamma


@dataclass(frozen=True)
class FeedforwardChoice:
    """The feedforward from the position part's current (see :data:`FEEDFORWARD_RULES`).

    ``value`` is the gain of ``constant``; ``band_Hz`` the band of ``mean_gain`` (``None``: from
    our controller's closed-loop bandwidth to the Nyquist frequency, our rule).
    """

    rule: str
    value: float | None
    band_Hz: tuple[float, float] | None
    source: str
    thesis: bool = True


@dataclass(frozen=True)
class DesignChoices:
    """Every design choice of a rig, each with its source; the defaults are the thesis's."""

    W1: TransferChoice
    W2: TransferChoice
    W3: TransferChoice
    prefilter: TransferChoice
    gamma: GammaPolicy
    feedforward: FeedforwardChoice
    force_rate_limit_N_per_s: Choice
    position_bandwidth_rad_per_s: Choice
    position_damping_ratio: Choice
    position_derivative_filter_s: Choice
    position_speed_limit_rad_per_s: Choice
    position_acceleration_limit_m_per_s2: Choice
    load_cell_noise_variance_N2: Choice
    description: str = ""
    given: tuple[str, ...] = ()
    """The choices ``[design]`` writes, sorted (the others are the thesis's, or its method's)."""

    @property
    def all_thesis(self) -> bool:
        """Whether every choice is the thesis's."""
        return all(getattr(self, name).thesis for name in CHOICE_NAMES)

    def weights(self) -> "Weights":
        """The weights and prefilter as :class:`fes.weights.Weights` (imports python-control,
        which reading a data folder does not need)."""
        from fes.lti.weights import Weights

        return Weights(self.W1.transfer_function(), self.W2.transfer_function(),
                       self.W3.transfer_function(), self.prefilter.transfer_function())

    def rows(self) -> list[dict[str, str]]:
        """One row per choice: the key, its value as written, its source, and whether it is the
        thesis's; for the pages and ``python -m fes check``."""
        rows = []
        for name in CHOICE_NAMES:
            choice = getattr(self, name)
            spec = _NUMERIC.get(name)
            if isinstance(choice, TransferChoice):
                text = (f"({_polynomial(choice.numerator)}) / ({_polynomial(choice.denominator)})")
                key = name
            elif isinstance(choice, GammaPolicy):
                text = (f"bound {choice.value:g}, else {choice.fallback_factor:g} x optimum"
                        if choice.rule == "bound" else
                        f"the thesis's bound {choice.value:g} over its plant's optimum, times "
                        "this rig's optimum" if choice.rule == THESIS_RATIO
                        else f"{choice.value:g} x optimum")
                key = name
            elif isinstance(choice, FeedforwardChoice):
                text = {"constant": f"constant {choice.value}",
                        "filter": "filter Fs = P2 / P1 (eq. 4.44)",
                        "mean_gain": "mean gain of Fs over " + (
                            "closed-loop bandwidth to Nyquist" if choice.band_Hz is None
                            else f"{choice.band_Hz[0]:g}-{choice.band_Hz[1]:g} Hz")}[choice.rule]
                key = name
            else:
                key = spec.key
                text = f"{choice.value / spec.to_si:g}"
            rows.append({"key": f"[design] {key}", "value": text, "source": choice.source,
                         "choice": choice_label(self, name)})
        return rows


def choice_label(choices: "DesignChoices", name: str) -> str:
    """``thesis design choice``, ``book default`` (ours, where the thesis specifies nothing),
    ``thesis's method, this rig's number`` (:func:`by_thesis_method`) or ``this rig's choice``:
    how the pages name where the choice ``name`` comes from.

    Parameters
    ----------
    choices : DesignChoices
        A folder's design choices.
    name : str
        One of :data:`CHOICE_NAMES`.

    Returns
    -------
    str
        One of the four labels above.
    """
    if not getattr(choices, name).thesis:
        return "this rig's choice"
    if getattr(choices, name).source.startswith(METHOD_SOURCE):
        return "thesis's method, this rig's number"
    default = getattr(thesis_choices(), name)
    return "thesis design choice" if default.source.startswith("thesis") else "book default"


CHOICE_NAMES = ("W1", "W2", "W3", "prefilter", "gamma", "feedforward",
                "force_rate_limit_N_per_s", "position_bandwidth_rad_per_s",
                "position_damping_ratio", "position_derivative_filter_s",
                "position_speed_limit_rad_per_s", "position_acceleration_limit_m_per_s2",
                "load_cell_noise_variance_N2")


def _polynomial(coefficients: tuple[float, ...]) -> str:
    order = len(coefficients) - 1
    terms = []
    for power, c in enumerate(coefficients):
        degree = order - power
        terms.append(f"{c:g}" + ("" if degree == 0 else " s" if degree == 1 else f" s^{degree}"))
    return " + ".join(terms)


@dataclass(frozen=True)
class _NumericSpec:
    key: str
    to_si: float
    low: float
    high: float
    description: str
    zero_allowed: bool = False


_NUMERIC: dict[str, _NumericSpec] = {
    "force_rate_limit_N_per_s": _NumericSpec(
        "force_rate_limit_N_per_s", 1.0, 0.0, 1e9, "largest rate of the force command"),
    "position_bandwidth_rad_per_s": _NumericSpec(
        "position_bandwidth_rad_per_s", 1.0, 0.0, 1e5,
        "natural frequency of our position loop's closed-loop poles"),
    "position_damping_ratio": _NumericSpec(
        "position_damping_ratio", 1.0, 0.0, 10.0, "damping ratio of those poles"),
    "position_derivative_filter_s": _NumericSpec(
        "position_derivative_filter_s", 1.0, 0.0, 10.0,
        "time constant of the position PD's derivative filter"),
    "position_speed_limit_rad_per_s": _NumericSpec(
        "position_speed_limit_rpm", 2.0 * math.pi / 60.0, 0.0, 1e5,
        "speed limit on the position command, at the motor"),
    "position_acceleration_limit_m_per_s2": _NumericSpec(
        "position_acceleration_limit_m_per_s2", 1.0, 0.0, 1e4,
        "acceleration limit on the position command, at the nut"),
    "load_cell_noise_variance_N2": _NumericSpec(
        "load_cell_noise_variance_N2", 1.0, 0.0, 1e6,
        "variance of the load-cell noise in the simulations (0 for none)", True),
}


def thesis_choices() -> DesignChoices:
    """The thesis's design choices, each with its source."""
    ours = "ours (the thesis's position controller is not specified)"
    return DesignChoices(
        W1=TransferChoice((0.05, 53.67, 14400.0), (1.0, 15.18, 57.6), "thesis eq. 4.26"),
        W2=TransferChoice((1.6, 3.0), (0.16, 30.0), "thesis eq. 4.27"),
        W3=TransferChoice((1.0, 5000.0), (0.01, 15000.0), "thesis eq. 4.28"),
        prefilter=TransferChoice((0.01, 1.0), (0.025, 1.0), "thesis eq. 4.30"),
        gamma=GammaPolicy(
            "bound", 0.9807, 1.1,
            "thesis section 4.6: 0.9807; we read it as the bound of a central controller "
            "(appendix A.3). Where a rig cannot meet it, 1.1 x its optimum (ours)"),
        feedforward=FeedforwardChoice("constant", 0.05, None, "thesis eq. 4.45"),
        force_rate_limit_N_per_s=Choice(20000.0, "thesis section 5.1"),
        position_bandwidth_rad_per_s=Choice(40.0, ours),
        position_damping_ratio=Choice(1.0, ours),
        position_derivative_filter_s=Choice(0.002, ours),
        position_speed_limit_rad_per_s=Choice(1000.0 * 2.0 * math.pi / 60.0,
                                              "thesis section 5.1: 1000 rpm"),
        position_acceleration_limit_m_per_s2=Choice(
            1.0, "ours: about 3 A of the position motor (the thesis's MPC is not specified)"),
        load_cell_noise_variance_N2=Choice(10.0, "thesis section 5.1: Gaussian noise of "
                                                 "variance 10 N^2"),
    )


def by_thesis_method(design: DesignChoices) -> DesignChoices:
    """A lab's rig's choices: where ``[design]`` gives no ``feedforward`` or ``gamma``, the
    number the thesis derived for its own plant is replaced by the thesis's method applied to
    this rig's plant (the reference rig keeps the thesis's numbers; :func:`fes.data.load`).

    The feedforward constant of eq. 4.45 becomes the mean gain of this rig's filter Fs = P2 / P1
    over the band where the feedforward acts (rule ``mean_gain``, the rule by which the book
    reads eq. 4.45); the gamma bound becomes the thesis's bound in the same ratio to this rig's
    optimal gamma as to its own plant's (rule :data:`THESIS_RATIO`, our reading: the thesis
    gives 0.9807 and no rule).

    Parameters
    ----------
    design
        The choices as ``rig.toml`` gives them (:func:`read_design`).

    Returns
    -------
    DesignChoices
        The same choices, with the absent two made by the thesis's method.
    """
    thesis = thesis_choices()
    changes: dict[str, Any] = {}
    if "feedforward" not in design.given:
        changes["feedforward"] = FeedforwardChoice(
            "mean_gain", None, None,
            f"{METHOD_SOURCE}: the mean gain of this rig's Fs = P2 / P1 over the band where the "
            f"feedforward acts, as the book reads eq. 4.45 (the thesis's number, "
            f"{thesis.feedforward.value:g}, is for its plant)")
    if "gamma" not in design.given:
        changes["gamma"] = GammaPolicy(
            THESIS_RATIO, thesis.gamma.value, thesis.gamma.fallback_factor,
            f"{METHOD_SOURCE}: the thesis's bound {thesis.gamma.value:g} in the same ratio to "
            "this rig's optimal gamma as to the optimum of the thesis's plant (our reading; "
            "the thesis gives the number, not a rule)")
    return replace(design, **changes)


def thesis_weights() -> "Weights":
    """The thesis's weights and prefilter, eq. (4.26)-(4.28) and (4.30).

    >>> w = thesis_weights()
    >>> round(float(w.W1.dcgain()), 1), round(float(w.W3.dcgain()), 4)
    (250.0, 0.3333)
    """
    return thesis_choices().weights()


def finite_float(raw: object) -> float | None:
    """``raw`` as a finite float, or ``None`` when it is not a number (a bool is not) or has no
    finite float value: an integer too large for a float (TOML integers have any number of
    digits), ``inf`` or ``nan``.

    Parameters
    ----------
    raw : object
        A value as TOML (or any input) gave it.

    Returns
    -------
    float or None
        The finite float, or ``None``.

    >>> finite_float(3), finite_float(True), finite_float(10**400), finite_float(float("nan"))
    (3.0, None, None, None)
    """
    if isinstance(raw, bool) or not isinstance(raw, (int, float)):
        return None
    try:
        value = float(raw)
    except OverflowError:
        return None
    return value if math.isfinite(value) else None


def shown(raw: object, limit: int = 40) -> str:
    """A value of ``rig.toml`` (or of any input) as a message shows it: its ``repr``, or, when that is longer than
    ``limit`` characters (an integer of 400 digits, a long list), what it is and how long.

    Parameters
    ----------
    raw : object
        The value.
    limit : int, optional
        The longest ``repr`` shown whole, in characters (and the digits of an integer shown).

    Returns
    -------
    str
        The text a message shows.

    >>> shown(1.5), shown(10**400), shown("x" * 50)
    ('1.5', 'an integer of 401 digits', 'a str of 52 characters')
    """
    if isinstance(raw, int) and not isinstance(raw, bool) and abs(raw) >= 10**limit:
        try:
            return f"an integer of {len(str(abs(raw)))} digits"
        except ValueError:  # beyond the digits str() converts
            return f"an integer of about {int(abs(raw).bit_length() * math.log10(2)) + 1} digits"
    text = repr(raw)
    return text if len(text) <= limit else f"a {type(raw).__name__} of {len(text)} characters"


Fault = Callable[..., Exception]


def value_and_source(raw: Any, key: str, fault: Fault,
                     extra: tuple[str, ...] = ()) -> tuple[Any, str, dict[str, Any]]:
    """Unpack one entry of ``rig.toml`` that is ``x`` or ``{ value = x, source = "..." }``.

    The one reader of that form, for the rig's constants, the design choices and the
    requirements; each checks the value itself.

    Parameters
    ----------
    raw : Any
        The entry as TOML gave it.
    key : str
        The key, as a message names it.
    fault : callable
        Makes the exception to raise: ``fault(problem, key=..., expected=...)``.
    extra : tuple of str, optional
        Fields the table may have besides ``value`` and ``source`` (the constants' ``assumed``).

    Returns
    -------
    value : Any
        The bare value, unchecked.
    source : str
        The ``source`` field, or the empty string.
    fields : dict
        The ``extra`` fields that were given.

    Raises
    ------
    Exception
        ``fault``'s, for a table with a field not allowed or without ``value``.

    >>> value_and_source({"value": 2.5, "source": "datasheet"}, "lead_mm", ValueError)
    (2.5, 'datasheet', {})
    """
    if not isinstance(raw, dict):
        return raw, "", {}
    allowed = ("value", "source") + tuple(extra)
    unknown = sorted(set(raw) - set(allowed))
    if unknown:
        quoted = [f"'{name}'" for name in allowed]
        raise fault(f"unknown field '{unknown[0]}'", key=key,
                    expected="only " + (", ".join(quoted[:-1]) + " and " + quoted[-1]))
    if "value" not in raw:
        raise fault("the table has no 'value'", key=key,
                    expected='{ value = <number>, source = "..." }')
    return raw["value"], str(raw.get("source", "")), {name: raw[name] for name in extra
                                                       if name in raw}
"""Makes the one-line error: ``fault(problem, key=..., expected=...)``."""


def _finite_list(raw: Any, key: str, part: str, fault: Fault) -> tuple[float, ...]:
    if (not isinstance(raw, list) or not raw
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in raw)):
        raise fault(f"'{part}' is not a list of numbers", key=key,
                    expected=f"{part} = [c_n, ..., c_0], coefficients of s, highest power first")
    values = tuple(finite_float(x) for x in raw)
    if any(x is None for x in values):
        raise fault(f"'{part}' has a coefficient that is not finite (or too large for a float)",
                    key=key, expected="finite coefficients")
    return values


def _transfer(raw: Any, key: str, fault: Fault, biproper: bool) -> TransferChoice:
    if not isinstance(raw, dict):
        raise fault("not a table", key=key,
                    expected='{ numerator = [...], denominator = [...], source = "..." }')
    unknown = sorted(set(raw) - {"numerator", "denominator", "source"})
    if unknown:
        raise fault(f"unknown field '{unknown[0]}'", key=key,
                    expected="numerator, denominator and source")
    for part in ("numerator", "denominator"):
        if part not in raw:
            raise fault(f"the table has no '{part}'", key=key,
                        expected='{ numerator = [...], denominator = [...], source = "..." }')
    numerator = _finite_list(raw["numerator"], key, "numerator", fault)
    denominator = _finite_list(raw["denominator"], key, "denominator", fault)
    numerator = tuple(np.trim_zeros(np.array(numerator), "f")) or (0.0,)
    if denominator[0] == 0.0:
        raise fault("the denominator's leading coefficient is zero", key=key)
    if len(numerator) > len(denominator):
        raise fault("improper: the numerator's degree exceeds the denominator's", key=key,
                    expected="a proper transfer function")
    if all(c == 0.0 for c in numerator):
        raise fault("the numerator is zero", key=key)
    poles = np.roots(denominator)
    if np.any(poles.real >= 0.0):
        raise fault(f"unstable or marginal: a pole at {poles[np.argmax(poles.real)]:.4g}",
                    key=key, expected="a stable weight, every pole in the open left half-plane")
    if biproper and len(numerator) != len(denominator):
        raise fault("strictly proper: the control weight must be biproper", key=key,
                    expected="numerator and denominator of the same degree, so that the "
                             "H-infinity problem is regular (full-rank D12)")
    return TransferChoice(numerator, denominator, str(raw.get("source", "")), thesis=False)


def _number(raw: Any, key: str, fault: Fault, low: float, high: float,
            description: str, zero_allowed: bool = False) -> tuple[float, str]:
    raw, source, _ = value_and_source(raw, key, fault)
    if isinstance(raw, bool) or not isinstance(raw, (int, float)):
        raise fault(f"{shown(raw)} is not a number", key=key,
                    expected=f"a number: {description}")
    value = finite_float(raw)
    above = value is not None and (value >= low if zero_allowed else value > low)
    if value is None or not (above and value <= high):
        raise fault(f"{shown(raw)} is out of range", key=key,
                    expected=f"a value in {'[' if zero_allowed else '('}{low:g}, {high:g}]: "
                             f"{description}")
    return value, source


def _rule(raw: Any, key: str, fault: Fault, fields: set[str], rules: tuple[str, ...],
          expected: str) -> str:
    """The ``rule`` of a table of rule and parameters, after checking its fields."""
    if not isinstance(raw, dict):
        raise fault("not a table", key=key, expected=expected)
    unknown = sorted(set(raw) - fields - {"rule", "source"})
    if unknown:
        raise fault(f"unknown field '{unknown[0]}'", key=key, expected=expected)
    rule = raw.get("rule")
    if rule not in rules:
        raise fault(f"rule {rule!r} is not one of {', '.join(rules)}", key=key,
                    expected=expected)
    return rule


def _gamma(raw: Any, key: str, fault: Fault) -> GammaPolicy:
    expected = ('{ rule = "bound", value = 0.9807, fallback_factor = 1.1, source = "..." } or '
                '{ rule = "factor", value = 1.1, source = "..." }')
    rule = _rule(raw, key, fault, {"value", "fallback_factor"}, GAMMA_RULES, expected)
    if "value" not in raw:
        raise fault("the table has no 'value'", key=key, expected=expected)
    if rule == "bound":
        value, _ = _number(raw["value"], key, fault, 0.0, 1e6, "the bound gamma")
        fallback, _ = _number(raw.get("fallback_factor", 1.1), key + " fallback_factor", fault,
                              1.0, 100.0, "the factor on the optimum where the bound cannot "
                                          "be met")
    else:
        if "fallback_factor" in raw:
            raise fault("'fallback_factor' belongs to rule = \"bound\"", key=key,
                        expected=expected)
        value, _ = _number(raw["value"], key, fault, 1.0, 100.0,
                           "the factor on the optimal gamma, above 1")
        fallback = value
    return GammaPolicy(rule, value, fallback, str(raw.get("source", "")), thesis=False)


def _feedforward(raw: Any, key: str, fault: Fault) -> FeedforwardChoice:
    expected = ('{ rule = "constant", value = 0.05 }, { rule = "mean_gain", band_Hz = [f1, f2] }'
                ' or { rule = "filter" }, each with a source')
    rule = _rule(raw, key, fault, {"value", "band_Hz"}, FEEDFORWARD_RULES, expected)
    value, band = None, None
    if rule == "constant":
        if "value" not in raw:
            raise fault("the table has no 'value'", key=key, expected=expected)
        value, _ = _number(raw["value"], key, fault, -1e3, 1e3, "the feedforward gain, A/A")
    elif "value" in raw:
        raise fault(f"'value' belongs to rule = \"constant\", not \"{rule}\"", key=key,
                    expected=expected)
    if "band_Hz" in raw:
        if rule != "mean_gain":
            raise fault(f"'band_Hz' belongs to rule = \"mean_gain\", not \"{rule}\"", key=key,
                        expected=expected)
        edges = _finite_list(raw["band_Hz"], key, "band_Hz", fault)
        if len(edges) != 2 or not 0.0 < edges[0] < edges[1]:
            raise fault("band_Hz is not [low, high] with 0 < low < high", key=key,
                        expected=expected)
        band = (edges[0], edges[1])
    return FeedforwardChoice(rule, value, band, str(raw.get("source", "")), thesis=False)


_KEY_NAMES = {spec.key: name for name, spec in _NUMERIC.items()}
"""A numeric choice's ``[design]`` key to its name."""

DESIGN_KEYS = ("description", "W1", "W2", "W3", "prefilter", "gamma", "feedforward",
               *(spec.key for spec in _NUMERIC.values()))
"""The keys ``[design]`` may have."""


def closest(word: str, candidates: Iterable[str]) -> str | None:
    """The candidate a misspelt ``word`` most likely meant, for a "did you mean" hint.

    Parameters
    ----------
    word : str
        What the input said (a key, a column, a role).
    candidates : iterable of str
        The words it may have meant.

    Returns
    -------
    str or None
        The closest candidate (difflib's ratio at least 0.6), or None when none is close.

    >>> closest("sample_rate_hz", ["sample_rate_Hz", "lead_mm"]), closest("xyz", ["lead_mm"])
    ('sample_rate_Hz', None)
    """
    import difflib

    matches = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    return matches[0] if matches else None


def check_keys(table: Any, section: str, allowed: tuple[str, ...], fault: Fault) -> None:
    """Fail, in one line naming the key and the likely intended one, unless ``table`` is a
    table whose every key is ``allowed``.

    Parameters
    ----------
    table : Any
        The TOML value of the section.
    section : str
        The section's name, as messages show it.
    allowed : tuple of str
        The keys it may have.
    fault : callable
        Makes the exception to raise: ``fault(problem, key=..., expected=...)``.

    Raises
    ------
    Exception
        ``fault``'s, for a section that is not a table or has a key not ``allowed``.
    """
    if not isinstance(table, dict):
        raise fault(f"[{section}] is not a table", key=section)
    for key in table:
        if key not in allowed:
            hint = closest(key, allowed)
            raise fault("unknown key" + (f"; did you mean '{hint}'?" if hint else ""),
                        key=f"[{section}] {key}", expected="one of " + ", ".join(allowed))


def read_design(table: Any, fault: Fault, sample_rate_Hz: float) -> DesignChoices:
    """The design choices of a ``[design]`` table (``None`` or empty: the thesis's).

    ``fault(problem, key=..., expected=...)`` makes the error to raise; ``sample_rate_Hz``
    bounds the feedforward band by the Nyquist frequency.

    Parameters
    ----------
    table : Any
        The TOML value of ``[design]``, or ``None``.
    fault : callable
        Makes the exception to raise: ``fault(problem, key=..., expected=...)``.
    sample_rate_Hz : float
        The rig's sample rate.

    Returns
    -------
    DesignChoices
        The choices, each with its source; the thesis's for every key the table does not give.

    Raises
    ------
    Exception
        ``fault``'s, for an unknown key, a value of the wrong form or out of range, or a feedforward
        band above the Nyquist frequency.
    """
    choices = thesis_choices()
    if table is None:
        return choices
    check_keys(table, "design", DESIGN_KEYS, fault)
    changes: dict[str, Any] = {"description": str(table.get("description", "")),
                               "given": tuple(sorted(_KEY_NAMES.get(key, key) for key in table
                                                     if key != "description"))}
    for name in ("W1", "W2", "W3", "prefilter"):
        if name in table:
            changes[name] = _transfer(table[name], f"[design] {name}", fault,
                                      biproper=name == "W2")
    if "gamma" in table:
        changes["gamma"] = _gamma(table["gamma"], "[design] gamma", fault)
    if "feedforward" in table:
        changes["feedforward"] = _feedforward(table["feedforward"], "[design] feedforward",
                                              fault)
        band = changes["feedforward"].band_Hz
        if band is not None and band[1] > sample_rate_Hz / 2.0:
            raise fault(f"band_Hz reaches {band[1]:g} Hz, above the Nyquist frequency",
                        key="[design] feedforward",
                        expected=f"a band below {sample_rate_Hz / 2.0:g} Hz")
    for name, spec in _NUMERIC.items():
        if spec.key in table:
            value, source = _number(table[spec.key], f"[design] {spec.key}", fault, spec.low,
                                    spec.high, spec.description, spec.zero_allowed)
            changes[name] = Choice(value * spec.to_si, source, thesis=False)
    for name in CHOICE_NAMES:
        given = changes.get(name)
        default = getattr(choices, name)
        if given is not None and _same_choice(given, default):
            changes[name] = replace(given, thesis=True)
    return replace(choices, **changes)


def _same_choice(given: Any, default: Any) -> bool:
    """Whether a given choice is the thesis's, whatever its source says (a value given in the
    file's unit may differ from the SI default in the last bit)."""
    plain = replace(given, source=default.source, thesis=True)
    if isinstance(given, Choice):
        return math.isclose(given.value, default.value, rel_tol=1e-12)
    return plain == default


def _toml_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def toml_lines(design: DesignChoices) -> list[str]:
    """The ``[design]`` table of ``rig.toml`` stating every choice with its source (what the
    virtual rig writes, and what a lab edits).

    Parameters
    ----------
    design : DesignChoices
        The choices to write.

    Returns
    -------
    list of str
        The table's lines, without line ends, starting with ``[design]``.
    """
    lines = ["[design]"]
    if design.description:
        lines.append(f"description = {_toml_string(design.description)}")
    for name in CHOICE_NAMES:
        choice = getattr(design, name)
        source = _toml_string(choice.source)
        if isinstance(choice, TransferChoice):
            lines.append(f"{name} = {{ numerator = {list(choice.numerator)!r}, denominator = "
                         f"{list(choice.denominator)!r}, source = {source} }}")
        elif isinstance(choice, GammaPolicy):
            extra = (f", fallback_factor = {choice.fallback_factor!r}" if choice.rule == "bound"
                     else "")
            lines.append(f'gamma = {{ rule = "{choice.rule}", value = {choice.value!r}{extra}, '
                         f"source = {source} }}")
        elif isinstance(choice, FeedforwardChoice):
            extra = (f", value = {choice.value!r}" if choice.rule == "constant" else
                     f", band_Hz = {list(choice.band_Hz)!r}" if choice.band_Hz else "")
            lines.append(f'feedforward = {{ rule = "{choice.rule}"{extra}, source = {source} }}')
        else:
            spec = _NUMERIC[name]
            value = round(choice.value / spec.to_si, 9)
            lines.append(f"{spec.key} = {{ value = {value!r}, source = {source} }}")
    return lines


__all__ = ["Choice", "TransferChoice", "GammaPolicy", "FeedforwardChoice", "DesignChoices",
           "thesis_choices", "thesis_weights", "by_thesis_method", "THESIS_RATIO", "read_design", "DESIGN_KEYS", "GAMMA_RULES", "FEEDFORWARD_RULES",
           "CHOICE_NAMES"]
