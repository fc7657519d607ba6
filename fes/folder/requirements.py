"""A rig's own requirements: the ``[requirements]`` table of ``rig.toml`` (thesis section 3.1.2).

The thesis states four requirements of the force excitation system (section 3.1.2): hold the
force while the tested screw runs at its largest speed, keep the force error small under a
position disturbance, reach a bandwidth at a given amplitude, and keep the steady-state error
small. A lab's specification may differ: each key of ``[requirements]`` replaces one of the
thesis's numbers, and :func:`check` tells, for the rig's own simulated results
(:func:`fes.scenarios.requirements`), which are met. Keys left out are the thesis's.

This module does no input/output: :func:`read_requirements` validates the parsed TOML table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Callable, Mapping

from fes.folder.choices import finite_float, shown, value_and_source


@dataclass(frozen=True)
class Requirement:
    """One requirement: the bound, which way it points, the value of ours it is checked
    against (a key of :func:`fes.values.simulation_values`), and where it comes from."""

    key: str
    description: str
    relation: str
    bound: float
    unit: str
    value: str
    source: str
    thesis: bool = True

    def met_by(self, ours: float) -> bool:
        """Whether ``ours`` meets the bound (a value that is not finite meets nothing).

        Parameters
        ----------
        ours : float
            Our value of the quantity.

        Returns
        -------
        bool
            Whether it is finite and on the right side of the bound.
        """
        if not math.isfinite(ours):
            return False
        return ours >= self.bound if self.relation == ">=" else ours <= self.bound


@dataclass(frozen=True)
class Requirements:
    """The rig's requirements, the thesis's where ``rig.toml`` gives none, and the amplitude of
    the bandwidth test."""

    force_at_max_speed: Requirement
    max_force_error: Requirement
    bandwidth: Requirement
    steady_state_error: Requirement
    bandwidth_amplitude_N: float = 100.0
    bandwidth_amplitude_thesis: bool = True

    @property
    def items(self) -> tuple[Requirement, ...]:
        return (self.force_at_max_speed, self.max_force_error, self.bandwidth,
                self.steady_state_error)


def thesis_requirements() -> Requirements:
    """Section 3.1.2 of the thesis."""
    source = "thesis section 3.1.2"
    return Requirements(
        Requirement("force_at_max_speed_N", "force held while the tested screw runs at its "
                    "largest speed", ">=", 1000.0, "N", "req.force_at_max_speed_N", source),
        Requirement("max_force_error_N", "largest force error in response to a step disturbance",
                    "<=", 150.0, "N", "req.max_force_error_N", source),
        Requirement("bandwidth_Hz", "force bandwidth at 100 N amplitude", ">=", 10.0,
                    "Hz", "req.bandwidth_100N_Hz", source),
        Requirement("steady_state_error_N", "steady-state force error", "<=", 20.0, "N",
                    "req.steady_state_error_N", source),
    )


def toml_lines(requirements: Requirements) -> list[str]:
    """The ``[requirements]`` lines of ``rig.toml`` that state ``requirements``.

    Parameters
    ----------
    requirements : Requirements
        The requirements (:func:`thesis_requirements` for the thesis's).

    Returns
    -------
    list of str
        ``key = value`` lines, the bandwidth test's amplitude after the bandwidth.

    >>> toml_lines(thesis_requirements())[2:4]
    ['bandwidth_Hz = 10.0', 'bandwidth_amplitude_N = 100.0']
    """
    lines = []
    for item in requirements.items:
        lines.append(f"{item.key} = {item.bound!r}")
        if item is requirements.bandwidth:
            lines.append(f"bandwidth_amplitude_N = {requirements.bandwidth_amplitude_N!r}")
    return lines


KEYS = ("description", "force_at_max_speed_N", "max_force_error_N", "bandwidth_Hz",
        "steady_state_error_N", "bandwidth_amplitude_N")
"""The keys ``[requirements]`` may have."""


def _number(raw: Any, key: str, fault: Callable[..., Exception]) -> tuple[float, str]:
    raw, source, _ = value_and_source(raw, key, fault)
    value = finite_float(raw)
    if value is None or not value > 0:
        raise fault(f"{shown(raw)} is not a positive number", key=key,
                    expected="a positive number in the unit the key ends with")
    return value, source


def read_requirements(table: Any, fault: Callable[..., Exception]) -> Requirements:
    """The requirements of a ``[requirements]`` table (``None``: the thesis's).

    Parameters
    ----------
    table : Any
        The TOML value of ``[requirements]``, or ``None``.
    fault : callable
        Makes the exception to raise: ``fault(problem, key=..., expected=...)``.

    Returns
    -------
    Requirements
        The thesis's requirements with the table's bounds in their place.

    Raises
    ------
    Exception
        ``fault``'s, for an unknown key or a bound that is not a positive number.
    """
    from fes.folder.choices import check_keys

    chosen = thesis_requirements()
    if table is None:
        return chosen
    check_keys(table, "requirements", KEYS, fault)
    changes: dict[str, Any] = {}
    for name in ("force_at_max_speed", "max_force_error", "bandwidth", "steady_state_error"):
        requirement = getattr(chosen, name)
        if requirement.key in table:
            bound, source = _number(table[requirement.key], f"[requirements] {requirement.key}",
                                    fault)
            changes[name] = replace(requirement, bound=bound, source=source,
                                    thesis=bound == requirement.bound)
    if "bandwidth_amplitude_N" in table:
        amplitude, _ = _number(table["bandwidth_amplitude_N"],
                               "[requirements] bandwidth_amplitude_N", fault)
        changes["bandwidth_amplitude_N"] = amplitude
        changes["bandwidth_amplitude_thesis"] = amplitude == chosen.bandwidth_amplitude_N
        changes["bandwidth"] = replace(changes.get("bandwidth", chosen.bandwidth),
                                       description=f"force bandwidth at {amplitude:g} N "
                                                   "amplitude")
    return replace(chosen, **changes)


@dataclass(frozen=True)
class RequirementResult:
    """A requirement beside our value for it, and whether it is met."""

    requirement: Requirement
    ours: float | None
    met: bool | None

    def line(self) -> str:
        """One line, as ``python -m fes report`` prints it."""
        r = self.requirement
        words = {">=": "at least", "<=": "at most"}[r.relation]
        origin = "thesis" if r.thesis else "this rig's"
        if self.ours is None:
            return f"requirement {r.key}: {r.description}, {words} {r.bound:g} {r.unit} " \
                   f"({origin}): not computed"
        verdict = "met" if self.met else "NOT met"
        return (f"requirement {r.key}: {r.description}, {words} {r.bound:g} {r.unit} "
                f"({origin}): ours {self.ours:.4g} {r.unit}, {verdict}")


def check(requirements: Requirements, values: Mapping[str, float]) -> list[RequirementResult]:
    """Each requirement against our value of it (``values``: the computed values by key).

    Parameters
    ----------
    requirements : Requirements
        The requirements.
    values : Mapping of str to float
        Our computed values by dotted key.

    Returns
    -------
    list of RequirementResult
        Each requirement with our value (``None`` where not computed) and whether it is met.
    """
    results = []
    for requirement in requirements.items:
        ours = values.get(requirement.value)
        results.append(RequirementResult(requirement, ours,
                                         None if ours is None else requirement.met_by(ours)))
    return results
