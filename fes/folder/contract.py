"""The data contract: what a data folder's logs hold and how a fault in one is reported.

The columns of an identification and an experiment log and the contract's units (documented in
``data/README.md``), the roles and scenarios a folder may list, the smallest log and the time-step
tolerance, and :class:`RigDataError`, the one-line error for anything a data folder gets wrong.
The writers of logs (the virtual rig, the lab, the tests) take the headers from here
(:func:`log_header`).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from types import MappingProxyType
from typing import Mapping



RIG_FILE = "rig.toml"

IDENTIFICATION_COLUMNS: tuple[str, ...] = ("time_s", "current_cmd_A", "motor_angle_rad")
"""Columns of an identification log (section 3.3): RBS current command in, motor angle out."""

EXPERIMENT_COLUMNS: tuple[str, ...] = (
    "time_s", "force_ref_N", "force_N", "current_cmd_A", "position_ref_mm", "position_mm",
    "position_current_cmd_A",
)
"""Columns of an experiment log (section 5.2): both loops of the coupled rig."""

IDENTIFICATION_ROLES: tuple[str, ...] = ("estimation", "validation")
EXPERIMENT_SCENARIOS: Mapping[str, str] = MappingProxyType({
    "step_disturbance_5mm": "force step, then a 5 mm position move (Figures 5.11-5.12)",
    "step_disturbance_10mm": "force step, then a 10 mm position move (Figure 5.13)",
    "feedforward_5mm": "as step_disturbance_5mm, with the feedforward on (Figure 5.14)",
    "feedforward_10mm": "as step_disturbance_10mm, with the feedforward on (Figure 5.15)",
    "sine_12Hz": "force step, then a sine on the force command (Figure 5.16)",
})
"""The experiments of section 5.2 a data folder may list under ``[experiments]``, by name."""


def header_line(columns: tuple[str, ...], delimiter: str = ",") -> str:
    """The header row of a log in the contract's own format, for the code that writes logs.

    Parameters
    ----------
    columns : tuple of str
        :data:`IDENTIFICATION_COLUMNS` or :data:`EXPERIMENT_COLUMNS`.
    delimiter : str, optional
        The field separator (the contract's is a comma).

    Returns
    -------
    str
        The column names joined by ``delimiter``, without a line end.

    >>> header_line(IDENTIFICATION_COLUMNS)
    'time_s,current_cmd_A,motor_angle_rad'
    """
    return delimiter.join(columns)
MIN_SAMPLES = 100
"""Fewest data rows a log may have."""
SAMPLE_TIME_TOLERANCE = 0.01
"""Largest relative deviation of a time step from 1 / sample_rate_Hz."""

UNITS: Mapping[str, Mapping[str, float]] = MappingProxyType({
    "s": MappingProxyType({"s": 1.0, "ms": 1e-3, "us": 1e-6}),
    "A": MappingProxyType({"A": 1.0, "mA": 1e-3}),
    "rad": MappingProxyType({"rad": 1.0, "deg": math.pi / 180.0, "rev": 2.0 * math.pi,
                             "counts": math.nan}),
    "N": MappingProxyType({"N": 1.0, "kN": 1e3}),
    "mm": MappingProxyType({"mm": 1.0, "m": 1e3, "um": 1e-3}),
})
"""For each unit of the contract's columns (the suffix of their names), the units a lab's export
may use instead and the factor to the contract's; ``counts`` needs ``counts_per_rev``."""


def contract_unit(column: str) -> str:
    """The unit a contract column's name ends with (``motor_angle_rad`` -> ``rad``).

    Parameters
    ----------
    column : str
        A contract column's name.

    Returns
    -------
    str
        The unit, the last ``_``-separated part of the name.
    """
    return column.rsplit("_", 1)[1]


class RigDataError(ValueError):
    """A fault in a data folder, described in one line.

    Parameters
    ----------
    path
        The file, as the user would type it (relative to the data folder's parent where possible).
    problem
        What is wrong.
    column, key
        The CSV column or the ``rig.toml`` key concerned, if any.
    line
        The 1-based line of the file where the fault is, if it has one.
    expected
        What was expected instead.
    """

    def __init__(self, path: str | os.PathLike, problem: str, *, column: str | None = None,
                 key: str | None = None, line: int | None = None,
                 expected: str | None = None) -> None:
        self.path = str(path)
        self.problem = problem
        self.column = column
        self.key = key
        self.line = line
        self.expected = expected
        super().__init__(self._one_line())

    def _one_line(self) -> str:
        where = [self.path]
        if self.key is not None:
            where.append(f"key {self.key}")
        if self.column is not None:
            where.append(f"column '{self.column}'")
        if self.line is not None:
            where.append(f"line {self.line}")
        text = ", ".join(where) + f": {self.problem}"
        if self.expected:
            text += f" (expected {self.expected})"
        return text


PLACEHOLDER = "FILL IN"
"""What ``python -m fes init`` writes for a value the lab must give; validation names it."""


def display_path(path: Path) -> str:
    """A path as messages show it: relative to the working directory when it is below it.

    Parameters
    ----------
    path : pathlib.Path
        A file or folder.

    Returns
    -------
    str
        The path relative to the working directory, or as given when it is not below it.
    """
    try:
        return str(path.resolve().relative_to(Path.cwd()))
    except ValueError:
        return str(path)
