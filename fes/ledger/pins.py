"""Pinned values, and the tolerance that each one's numerics justify.

On the thesis reference data every value the claims registry compares is pinned
(:data:`PINNED_FILE`), so that no value moves unseen. Another processor, BLAS kernel, operating
system or Python gives other last bits, and iterative solvers, optimisers and simulations through
limits amplify them. A pin therefore says how its value is computed (its :class:`Numerics`) and
carries the tolerance that follows from it; it is not compared to the bit.

Each tolerance is set from the computation, not from the drift seen on one machine, and two tests
hold it there (``tests/test_pins.py``): values of the reference data with its inputs perturbed at
the level of rounding (a relative 1e-12) must stay well inside their tolerance (a tenth of it),
and a value moved by a relative 1e-3 must fail its pin, so that a tolerance never hides a real
regression.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

PINNED_FILE = Path(__file__).parents[1] / "pinned_values.json"
"""Our value of every claim on the reference data, with its numerics and tolerance;
``python tools/pin_values.py`` rewrites it after a deliberate change."""

REGRESSION = 1e-3
"""The smallest relative change of a pinned value that must fail its pin."""
MARGIN = 10.0
"""Inputs perturbed at the level of rounding may move a value by at most its tolerance / MARGIN."""


@dataclass(frozen=True)
class Numerics:
    """How a kind of value is computed, and the tolerance that follows.

    Attributes
    ----------
    name
        The key used in :data:`PINNED_FILE`.
    relative
        Relative tolerance of a pinned value of this kind.
    absolute
        Absolute floor of the tolerance (for values near zero), in the value's unit.
    how
        What computes such a value.
    why
        Why the tolerance is what it is.
    """

    name: str
    relative: float
    absolute: float
    how: str
    why: str

    def tolerance(self, value: float) -> float:
        """The allowed deviation from a pinned ``value``.

        Parameters
        ----------
        value : float
            The pinned value.

        Returns
        -------
        float
            The larger of the relative tolerance times ``|value|`` and the absolute one.
        """
        return max(self.relative * abs(value), self.absolute)

    def holds(self, ours: float, pinned: float) -> bool:
        """Whether ``ours`` matches ``pinned`` within the tolerance.

        Parameters
        ----------
        ours : float
            Our value.
        pinned : float
            The pinned value.

        Returns
        -------
        bool
            Whether ``ours`` is finite and within :meth:`tolerance` of ``pinned``.
        """
        return math.isfinite(ours) and abs(ours - pinned) <= self.tolerance(pinned)


NUMERICS: Mapping[str, Numerics] = {n.name: n for n in (
    Numerics("direct", 1e-9, 1e-12,
             "closed-form arithmetic and direct linear algebra (state-space products, "
             "eigenvalues, frequency responses on a fixed grid, Riccati solutions, the lead "
             "interval's bisection to 1e-12 of the lead) on declared inputs only: the rig file "
             "and the thesis's printed plant, weights and controller",
             "backward-stable kernels agree to a few units in the last place of each operation; "
             "through the conditioning of these problems that is below 1e-11 relative, so 1e-9 "
             "leaves a hundredfold margin and still sees a change in the eighth digit"),
    Numerics("fitted", 3e-5, 1e-12,
             "the output-error identification of section 3.3 (scipy's least_squares, trust "
             "region, xtol = ftol = 1e-12, central-difference Jacobian) and what direct linear "
             "algebra derives from it: the identified plant, J and B, our central controller, "
             "its margins and bandwidth",
             "the fit is solved to its optimum, but the optimum itself moves: the angle records "
             "integrate the current and reach large values, so a change of their last bits is "
             "large beside the dynamics the fit reads, and Kp and Tp1 move by about 1e-7 "
             "relative; the design passes that on with a gain of a few, and 3e-5 keeps a "
             "margin of ten above that"),
    Numerics("mu", 1e-4, 1e-9,
             "iterative solvers of the robustness analysis: the mixed-mu upper bound of SLICOT "
             "AB13MD (D-G scaling optimised to its own stopping rule), the exact real "
             "perturbation that gives the lower bound, and the worst-case gain over the "
             "uncertainty box, on a frequency grid refined near the peak",
             "the D-G scaling stops where its improvement falls below AB13MD's tolerance and the "
             "peak is read off a refined grid (the worst gain's frequency placed by a parabola "
             "through the top three samples, not read at the largest): results move by a few "
             "1e-6 relative when the plant moves by 1e-7, so 1e-4 keeps a margin of about ten"),
    Numerics("simulation", 1e-4, 1e-9,
             "sampled closed-loop simulations of the coupled rig through the force-rate limit, "
             "the current limit and the position command's limits, on the identified plant, and "
             "metrics read off them (largest deviations, threshold crossings interpolated "
             "between samples, a swept sine's fitted amplitude)",
             "a limit that engages turns a tiny change into a slightly different switching time, "
             "and the plant itself carries the identification's few 1e-7; the metrics are "
             "continuous in the trace (crossings are interpolated), so 1e-4 holds with margin"),
    Numerics("log", 1e-8, 1e-12,
             "metrics read off the committed experiment logs (inputs of the book, not computed by "
             "it) with direct arithmetic: largest deviations, interpolated threshold crossings, "
             "ratios, a sine fitted by linear least squares at the frequency a golden-section "
             "search finds",
             "the logs are the same bytes on every machine, and only the order of floating-point "
             "sums can differ between SIMD kernels; but a deviation of 40 N is read off forces of "
             "1000 N, which multiplies a relative change of the samples by about 25"),
)}
"""The kinds of computation behind the pinned values."""

NUMERICS_OF_CLAIM: tuple[tuple[str, str], ...] = (
    ("ident.", "fitted"),
    ("req.", "simulation"),
    ("design.printed.", "direct"),
    ("design.prefilter_", "direct"),
    ("design.ours.", "fitted"),
    ("robust.", "mu"),
    ("ff.constant", "fitted"),
    ("ff.", "direct"),
    ("sim.", "simulation"),
    ("exp.recovery_slower", "simulation"),
    ("exp.", "log"),
)
"""Which numerics compute a claim's value, by the start of the claim's id (first match). The
printed controller's design values rest on the thesis's inputs alone (``direct``); ours rest on
the identification (``fitted``), and so does the constant feedforward, whose band starts at our
closed-loop bandwidth; every robustness value goes through the mu solvers, for either controller
(``mu``)."""


def numerics_of(claim_id: str) -> Numerics:
    """The numerics that compute a claim's value (:data:`NUMERICS_OF_CLAIM`).

    Parameters
    ----------
    claim_id
        A claim's id, or a pin key (``<id>@low``, ``<id>@high``).

    Returns
    -------
    Numerics
        The kind of computation behind the value.

    Raises
    ------
    KeyError
        For an id no rule covers.

    >>> numerics_of("robust.ours.rp_worst_gain@low").name
    'mu'
    """
    base = claim_id.split("@", 1)[0]
    for prefix, name in NUMERICS_OF_CLAIM:
        if base.startswith(prefix):
            if name == "direct" and base != claim_id:
                # A value at a rounding corner rests on a linear programme over finite-difference
                # slopes (fes.reconstruction.rounding_study), like a fit.
                return NUMERICS["fitted"]
            return NUMERICS[name]
    raise KeyError(f"no numerics rule covers the claim {claim_id!r} (fes.pins.NUMERICS_OF_CLAIM)")


def pinned_values(path: Path = PINNED_FILE) -> dict[str, float]:
    """The pinned values by key (claim id, or ``<id>@low`` / ``<id>@high``; empty if none).

    Parameters
    ----------
    path
        The pins file.

    Returns
    -------
    dict
        Key to pinned value.
    """
    if not path.is_file():
        return {}
    document = json.loads(path.read_text(encoding="utf-8"))
    return {key: float(entry["value"]) for key, entry in document["values"].items()}


def drift_problem(key: str, ours: float, pins: Mapping[str, float], where: str = "") -> str | None:
    """The line that says a value does not match its pin, or ``None`` when it does.

    Parameters
    ----------
    key
        The pin's key.
    ours
        Our value now.
    pins
        The pinned values (:func:`pinned_values`).
    where
        Where the thesis states the claim, for the message.

    Returns
    -------
    str or None
        ``"<key> (<where>): ours 0.99656 against the pinned 0.99812 (mu: tolerance 1e-4
        relative)"``, or ``None``.
    """
    place = f" ({where})" if where else ""
    if key not in pins:
        return f"{key}{place}: no pinned value (run python tools/pin_values.py)"
    numerics = numerics_of(key)
    if numerics.holds(ours, pins[key]):
        return None
    return (f"{key}{place}: ours {ours!r} against the pinned {pins[key]!r} "
            f"({numerics.name}: tolerance {numerics.relative:g} relative)")


def significant_digits(numerics: Numerics, cap: int = 6) -> int:
    """How many significant digits a value of this kind holds on any machine: one fewer than the
    tolerance's decade, so that the last printed digit is ten times coarser than the tolerance.

    Parameters
    ----------
    numerics : Numerics
        How the value is computed.
    cap : int, optional
        The most digits given.

    Returns
    -------
    int
        Between 2 and ``cap``.

    >>> [significant_digits(NUMERICS[n]) for n in ("direct", "fitted", "mu", "log")]
    [6, 4, 3, 6]
    """
    return max(2, min(cap, int(round(-math.log10(numerics.relative))) - 1))


def format_pinned(key: str, value: float | None) -> str:
    """A claim's value printed with the digits its numerics hold (:func:`significant_digits`).

    Parameters
    ----------
    key
        The claim id (or pin key) that says which numerics computed the value.
    value
        The value; ``None`` or not finite prints as given.

    Returns
    -------
    str
        E.g. ``"955"`` for a mu margin computed as 954.8025 (three digits: ``mu``).

    >>> format_pinned("robust.ours.rs_margin_upper_pct", 954.8025), format_pinned("ff.numerator_s2", 20.25)
    ('955', '20.2500')
    >>> format_pinned("robust.ours.rs_critical_frequency_rad_s", 48.98)
    '49.0'
    """
    if value is None:
        return ""
    if not math.isfinite(value):
        return str(value)
    try:
        digits = significant_digits(numerics_of(key))
    except KeyError:  # a value no rule covers (a test's own claim): as many digits as direct
        digits = significant_digits(NUMERICS["direct"])
    text = f"{value:#.{digits}g}"  # '#' keeps the zeros that are significant: 49.0, not 49
    return text[:-1] if text.endswith(".") else text


def numerics_document() -> dict:
    """The numerics table as :data:`PINNED_FILE` states it beside the values."""
    return {name: {"relative_tolerance": n.relative, "absolute_tolerance": n.absolute,
                   "how": n.how, "why": n.why} for name, n in NUMERICS.items()}


# --- the perturbation at the level of rounding -------------------------------------------------

PERTURBATION = 1e-12
"""The relative size of the perturbation of :func:`perturbed_rig`: far below any physical
meaning, far above the last bit, as another processor's kernels would change intermediate
results."""


def perturbed_rig(rig, relative: float = PERTURBATION, seed: int = 0):
    """The data folder ``rig`` with its inputs moved at the level of rounding.

    Every rig constant that is a measured or inferred number (not the sample rate, which is a
    setting, nor the design choices) is multiplied by ``1 + relative``, and every sample of every
    log's data columns (not the time column, an exact grid) by ``1 + relative * u`` with ``u``
    uniform in [-1, 1] from ``seed``. The result has its own content digest, so its stages are
    cached apart, and computes everything the reference does (the lead interval included).

    Parameters
    ----------
    rig : fes.data.DataFolder
        The folder to perturb (the thesis reference, in the tests).
    relative
        The relative size of the perturbation.
    seed
        Seed of the per-sample signs and sizes.

    Returns
    -------
    fes.data.DataFolder
        The perturbed folder, in memory only.
    """
    import dataclasses
    import hashlib
    from types import MappingProxyType

    import numpy as np

    settings = {"sample_rate_Hz"}
    changes = {}
    for item in dataclasses.fields(rig.constants):
        value = getattr(rig.constants, item.name)
        if (item.name not in settings and isinstance(value, float)
                and not isinstance(value, bool)):
            changes[item.name] = value * (1.0 + relative)
    constants = dataclasses.replace(rig.constants, **changes)
    generator = np.random.default_rng(seed)

    def moved(log):
        columns = {}
        for name, column in log.columns.items():
            if name == "time_s":
                columns[name] = column
                continue
            scaled = column * (1.0 + relative * generator.uniform(-1.0, 1.0, column.shape))
            scaled.setflags(write=False)
            columns[name] = scaled
        return dataclasses.replace(log, columns=MappingProxyType(columns))

    digest = hashlib.sha256(f"{rig.content_digest} perturbed by {relative!r}, seed "
                            f"{seed}".encode()).hexdigest()
    return dataclasses.replace(
        rig, constants=constants, identification=tuple(moved(log) for log in rig.identification),
        experiments=MappingProxyType({name: moved(log) for name, log in rig.experiments.items()}),
        is_reference=True, content_digest=digest)


@dataclass(frozen=True)
class Drift:
    """How far a pinned value moved when the inputs moved at the level of rounding."""

    key: str
    value: float
    perturbed: float
    numerics: Numerics

    @property
    def relative(self) -> float:
        """The relative change."""
        return abs(self.perturbed - self.value) / max(abs(self.value), 1e-300)

    @property
    def inside(self) -> bool:
        """Whether the change is well inside the tolerance (a :data:`MARGIN`-th of it)."""
        allowed = self.numerics.tolerance(self.value) / MARGIN
        return math.isfinite(self.perturbed) and abs(self.perturbed - self.value) <= allowed

    def line(self) -> str:
        """One line for a report."""
        return (f"{self.key}: {self.value!r} -> {self.perturbed!r} ({self.relative:.1e} relative; "
                f"{self.numerics.name} allows {self.numerics.relative / MARGIN:.0e} for this test)")


def drifts(values: Mapping[str, float], perturbed: Mapping[str, float]) -> list[Drift]:
    """Every pinned value's change between two evaluations of the ledger's values.

    Parameters
    ----------
    values, perturbed
        Pin key to value (:func:`fes.claims.pin_entries` over a ledger), before and after the
        perturbation.

    Returns
    -------
    list of Drift
        One per key of ``values``, largest relative change first.
    """
    found = [Drift(key, value, perturbed.get(key, math.nan), numerics_of(key))
             for key, value in values.items()]
    return sorted(found, key=lambda d: -d.relative if math.isfinite(d.relative) else -math.inf)
