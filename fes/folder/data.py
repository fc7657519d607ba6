"""Load and validate a data folder: ``rig.toml`` and the CSV logs it lists.

The data contract is documented in ``data/README.md``. This module reads a folder, checks every
constant and every cell, and returns a frozen :class:`DataFolder`. Any fault raises
:class:`RigDataError`, whose message is one line naming the file, the key or column, the line where
it applies, what is wrong and what was expected. Nothing here, nor anywhere in ``fes``, writes into
a data folder.

Which folder: ``--data DIR`` on the command line (relative to the working directory), else the
``FES_DATA`` environment variable (relative to the repository root, so that it means the same in
the book's notebooks, which run in ``book/``), else the repository's ``data/``.
"""

from __future__ import annotations

import csv
import errno
import difflib
import io
import hashlib
import json
import math
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np

from fes import settings
from fes.folder import choices, requirements
from fes.folder.requirements import Requirements
from fes.folder.choices import DesignChoices, finite_float, shown
from fes.folder.params import MOVED_KEYS, RIG_KEYS, KeySpec, RigConstants

RIG_FILE = "rig.toml"
ENVIRONMENT_VARIABLE = settings.DATA.name
REPOSITORY_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_DATA_DIR = REPOSITORY_ROOT / "data"
REFERENCE_FILE = Path(__file__).parents[1] / "reference.json"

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
MIN_SAMPLES = 100
"""Fewest data rows a log may have."""
SAMPLE_TIME_TOLERANCE = 0.01
"""Largest relative deviation of a time step from 1 / sample_rate_Hz."""

_TEXT_KEYS = {"rig": {"name", "description", "generated_by", "synthetic", "rig_id"}}
_LOG_SECTIONS = ("identification", "experiments")
_DESIGN_SECTION = "design"
_IMPORT_SECTIONS = ("columns", "csv")
_REQUIREMENTS_SECTION = "requirements"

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


@dataclass(frozen=True)
class ColumnSource:
    """Where a contract column comes from in a lab's export: one entry of ``[columns.*]``.

    ``factor`` converts the export's unit to the contract's and carries ``sign`` (-1 for a
    quantity the export counts the other way round, such as a reversed encoder).
    """

    header: str
    factor: float
    unit: str
    sign: int = 1
    counts_per_rev: float | None = None

    def toml(self, sign: int | None = None) -> str:
        """The mapping as ``rig.toml`` writes it, with ``sign`` in place of its own if given.

        >>> ColumnSource("Encoder", 1.0, "counts", counts_per_rev=4096).toml(sign=-1)
        '{ column = "Encoder", unit = "counts", counts_per_rev = 4096, sign = -1 }'
        """
        sign = self.sign if sign is None else sign
        parts = [f'column = "{self.header}"', f'unit = "{self.unit}"']
        if self.counts_per_rev is not None:
            parts.append(f"counts_per_rev = {self.counts_per_rev:g}")
        if sign != 1:
            parts.append(f"sign = {sign}")
        return "{ " + ", ".join(parts) + " }"


@dataclass(frozen=True)
class ImportSettings:
    """How to read a lab's own CSV export: ``rig.toml``'s ``[csv]`` and ``[columns.*]`` tables.

    ``columns`` maps a log kind (``identification`` or ``experiment``) to a mapping from the
    contract's column to its :class:`ColumnSource`: the export's header, and the factor (and
    sign) that convert it.
    """

    delimiter: str = ","
    decimal: str = "."
    columns: Mapping[str, Mapping[str, ColumnSource]] = field(
        default_factory=lambda: MappingProxyType({}))
    skip_lines: int = 0
    """Lines before the header that are skipped whatever they hold (a logger's preamble)."""

    def column_map(self, kind: str) -> Mapping[str, ColumnSource]:
        return self.columns.get(kind, MappingProxyType({}))

    def source(self, kind: str, column: str) -> ColumnSource:
        """Where ``column`` of a ``kind`` log comes from: its mapping, or the contract's own
        header in the contract's unit."""
        return self.column_map(kind).get(column) or ColumnSource(column, 1.0,
                                                                 contract_unit(column))


def contract_unit(column: str) -> str:
    """The unit a contract column's name ends with (``motor_angle_rad`` -> ``rad``)."""
    return column.rsplit("_", 1)[1]


def _header_stem(header: str) -> tuple[str, str | None]:
    """A header as a quantity stem and a unit: ``Motor angle [deg]`` -> (``motor_angle``,
    ``deg``), ``motor_angle_rad`` -> (``motor_angle``, ``rad``)."""
    import re

    words = [w for w in re.split(r"[^0-9a-zA-Z]+", header.strip()) if w]
    units = {unit.lower(): unit for table in UNITS.values() for unit in table}
    if len(words) > 1 and words[-1].lower() in units:
        return "_".join(words[:-1]).lower(), units[words[-1].lower()]
    return "_".join(words).lower(), None


def read_import_settings(document: dict, where: str) -> ImportSettings:
    """Validate ``[csv]`` and ``[columns.identification]`` / ``[columns.experiments]``."""
    csv_table = document.get("csv", {})
    if not isinstance(csv_table, dict):
        raise RigDataError(where, "[csv] is not a table", key="csv")
    for key in csv_table:
        if key not in ("delimiter", "decimal", "skip_lines", "description"):
            raise RigDataError(where, "unknown key", key=f"[csv] {key}",
                               expected="delimiter, decimal, skip_lines")
    delimiter = csv_table.get("delimiter", ",")
    decimal = csv_table.get("decimal", ".")
    skip_lines = csv_table.get("skip_lines", 0)
    if isinstance(skip_lines, bool) or not isinstance(skip_lines, int) or skip_lines < 0:
        raise RigDataError(where, f"{skip_lines!r} is not a number of lines",
                           key="[csv] skip_lines", expected="a whole number, 0 or more")
    if delimiter not in (",", ";", "\t", "|"):
        raise RigDataError(where, f"{shown(delimiter)} is not a delimiter fes reads",
                           key="[csv] delimiter", expected='",", ";", "\\t" or "|"')
    if decimal not in (".", ","):
        raise RigDataError(where, f"{shown(decimal)} is not a decimal mark", key="[csv] decimal",
                           expected='"." or ","')
    if decimal == delimiter:
        raise RigDataError(where, "the decimal mark is also the delimiter", key="[csv] decimal",
                           expected='delimiter = ";" with decimal = ","')
    columns_table = document.get("columns", {})
    if not isinstance(columns_table, dict):
        raise RigDataError(where, "[columns] is not a table", key="columns")
    kinds = {"identification": IDENTIFICATION_COLUMNS, "experiments": EXPERIMENT_COLUMNS}
    columns: dict[str, Mapping[str, tuple[str, float]]] = {}
    for kind, table in columns_table.items():
        if kind not in kinds:
            raise RigDataError(where, "unknown table", key=f"[columns.{kind}]",
                               expected="[columns.identification] or [columns.experiments]")
        if not isinstance(table, dict):
            raise RigDataError(where, f"[columns.{kind}] is not a table", key=f"[columns.{kind}]",
                               expected='a table of column = { column = "...", unit = "..." }')
        mapping = {}
        for column, spec in table.items():
            key = f"[columns.{kind}] {column}"
            if column not in kinds[kind]:
                hint = _suggest(column, kinds[kind])
                raise RigDataError(where, "not a column of the contract"
                                   + (f"; did you mean '{hint}'?" if hint else ""), key=key,
                                   expected="one of " + ", ".join(kinds[kind]))
            if isinstance(spec, str):
                spec = {"column": spec}
            if not isinstance(spec, dict) or not isinstance(spec.get("column"), str):
                raise RigDataError(where, "not a column mapping", key=key,
                                   expected='{ column = "header in your file", unit = "..." }')
            unknown = sorted(set(spec) - {"column", "unit", "counts_per_rev", "sign"})
            if unknown:
                raise RigDataError(where, f"unknown field '{unknown[0]}'", key=key,
                                   expected="column, unit, sign and (for counts) counts_per_rev")
            target = contract_unit(column)
            unit = spec.get("unit", target)
            allowed = UNITS[target]
            if not isinstance(unit, str) or unit not in allowed:
                raise RigDataError(where, f"unit {shown(unit)} is not one fes converts to {target}",
                                   key=key, expected="one of " + ", ".join(allowed))
            factor = allowed[unit]
            per_rev = None
            if unit == "counts":
                per_rev = finite_float(spec.get("counts_per_rev"))
                if per_rev is None or not per_rev > 0:
                    raise RigDataError(where, "an angle in counts needs counts_per_rev", key=key,
                                       expected="counts_per_rev = <encoder counts per turn>")
                factor = 2.0 * math.pi / per_rev
            elif "counts_per_rev" in spec:
                raise RigDataError(where, "counts_per_rev belongs to unit = \"counts\"", key=key)
            sign = spec.get("sign", 1)
            if isinstance(sign, bool) or sign not in (1, -1):
                raise RigDataError(where, f"sign = {shown(sign)} is not 1 or -1", key=key,
                                   expected="sign = -1 for a quantity your export counts the "
                                            "other way round (a reversed encoder), else none")
            mapping[column] = ColumnSource(spec["column"].strip(), sign * factor, unit,
                                           int(sign), per_rev)
        columns["identification" if kind == "identification" else "experiment"] = (
            MappingProxyType(mapping))
    return ImportSettings(delimiter.replace("\\t", "\t"), decimal, MappingProxyType(columns),
                          skip_lines=skip_lines)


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


@dataclass(frozen=True)
class Log:
    """One CSV log of the data folder, validated, as read-only numpy columns.

    Attributes
    ----------
    name
        The file's path relative to the data folder, e.g. ``identification/rbs_1.csv``.
    kind
        ``"identification"`` or ``"experiment"``.
    role
        For identification logs ``"estimation"`` or ``"validation"``; for experiment logs the
        scenario name given in ``rig.toml``.
    columns
        Column name to a read-only float array; only the contract's columns are kept.
    comments
        The ``#`` comment lines at the top of the file, without the ``#``.
    sources
        Column name to where it came from in the file (:class:`ColumnSource`: header, unit,
        sign), for messages that say what to change in ``[columns.*]``; empty for a log made in
        memory.
    """

    name: str
    kind: str
    role: str
    columns: Mapping[str, np.ndarray]
    comments: tuple[str, ...] = ()
    sources: Mapping[str, ColumnSource] = field(default_factory=lambda: MappingProxyType({}))

    def source(self, column: str) -> ColumnSource:
        """Where ``column`` came from (the contract's own header in its unit, if unknown)."""
        return self.sources.get(column) or ColumnSource(column, 1.0, contract_unit(column))

    def __getitem__(self, column: str) -> np.ndarray:
        return self.columns[column]

    @property
    def samples(self) -> int:
        """Number of data rows."""
        return int(self.columns["time_s"].size)

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample."""
        time = self.columns["time_s"]
        return float(time[-1] - time[0])

    @property
    def synthetic(self) -> bool:
        """Whether the file says it was made by a simulation (a comment starting 'synthetic')."""
        return any(line.strip().lower().startswith("synthetic") for line in self.comments)


@dataclass(frozen=True, eq=False)
class DataFolder:
    """A validated data folder.

    Attributes
    ----------
    directory
        The folder, resolved.
    constants
        The rig constants of ``rig.toml`` in SI units.
    design
        The design choices of its ``[design]`` table, the thesis's where it gives none.
    requirements
        The requirements of its ``[requirements]`` table (section 3.1.2 where it gives none).
    identification
        The identification logs, estimation records first, in the order ``rig.toml`` lists them.
    experiments
        Scenario name to experiment log.
    fingerprint
        SHA-256 over ``rig.toml`` and the logs it lists, with their names (see
        :func:`fingerprint`).
    file_digests
        The files the fingerprint covers, by name relative to the folder, each with the SHA-256
        of its content (line endings normalised): ``rig.toml`` first, then the listed logs.
    content_digest
        SHA-256 over every file of the folder (see :func:`content_digest`): the data part of the
        stage cache's keys.
    is_reference
        True when the folder is, byte for byte, the thesis reference data shipped with ``fes``;
        only then are our numbers compared with the thesis's.
    """

    directory: Path
    constants: RigConstants
    design: DesignChoices = field(default_factory=choices.thesis_choices)
    requirements: Requirements = field(default_factory=requirements.thesis_requirements)
    identification: tuple[Log, ...] = ()
    experiments: Mapping[str, Log] = field(default_factory=lambda: MappingProxyType({}))
    fingerprint: str = ""
    is_reference: bool = False
    content_digest: str = ""
    file_digests: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))

    def __eq__(self, other: object) -> bool:
        """Two loads are equal when they read the same folder with the same content."""
        return isinstance(other, DataFolder) and (self.directory, self.fingerprint) == (
            other.directory, other.fingerprint)

    def __hash__(self) -> int:
        return hash((self.directory, self.fingerprint))

    def published_files(self) -> tuple[str, ...]:
        """The files a copy of the folder for others holds (the book's ``data-folder.zip``):
        exactly those the fingerprint covers, and the folder's ``README.md`` if it has one of
        its own (a regular file inside the folder, not a link out of it). Never a hidden file,
        never a file the folder does not list."""
        names = list(self.file_digests)
        readme = self.directory / "README.md"
        if readme.is_file() and not readme.is_symlink():
            names.append("README.md")
        return tuple(names)

    def records(self, role: str) -> tuple[Log, ...]:
        """The identification logs with the given role (``estimation`` or ``validation``)."""
        return tuple(log for log in self.identification if log.role == role)

    @property
    def synthetic(self) -> bool:
        """Whether ``rig.toml`` declares the folder's logs synthetic."""
        return self.constants.synthetic

    def summary(self) -> dict[str, Any]:
        """A JSON-ready description of the folder (the ``data`` part of ``fes report --json``)."""
        return {
            "directory": str(self.directory),
            "name": self.constants.name,
            "rig_id": self.constants.rig_id,
            "synthetic": self.synthetic,
            "reference": self.is_reference,
            "fingerprint": self.fingerprint,
            "content_digest": self.content_digest,
            "sample_rate_Hz": self.constants.sample_rate_Hz,
            "identification": [{"file": log.name, "role": log.role, "samples": log.samples,
                                "sha256": self.file_digests.get(log.name, "")}
                               for log in self.identification],
            "experiments": [{"file": log.name, "scenario": log.role, "samples": log.samples}
                            for log in self.experiments.values()],
        }


RigData = DataFolder
"""The name of :class:`DataFolder` before "rig" came to mean the test rig only; kept for code
written before."""


def resolve_data_dir(explicit: str | os.PathLike | None = None) -> Path:
    """The data folder to use: ``explicit``, else ``$FES_DATA``, else the repository's ``data/``.

    ``explicit`` (the command line's ``--data``) is taken relative to the working directory;
    a relative ``FES_DATA`` too, where the working directory has such a folder, and else
    relative to the repository root (the notebooks run in ``book/``; a build makes the path
    absolute for them before they start, :mod:`fes.sphinxext`).
    """
    if explicit is not None:
        return Path(explicit).expanduser().resolve()
    from_environment = settings.read(settings.DATA)
    if from_environment:
        path = Path(from_environment).expanduser()
        if path.is_absolute() or path.is_dir():
            return path.resolve()
        return (REPOSITORY_ROOT / path).resolve()
    return DEFAULT_DATA_DIR


def _display(path: Path) -> str:
    """A path as messages show it: relative to the working directory when it is below it."""
    try:
        return str(path.resolve().relative_to(Path.cwd()))
    except ValueError:
        return str(path)


def _suggest(word: str, candidates: list[str] | tuple[str, ...]) -> str | None:
    matches = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    return matches[0] if matches else None


PLACEHOLDER = "FILL IN"
"""What ``python -m fes init`` writes for a value the lab must give; validation names it."""


def _number(raw: Any, where: str, spec: KeySpec) -> tuple[float, str, bool]:
    """The value, source and assumed flag of one numeric key: ``x`` or
    ``{ value = x, source = "...", assumed = true }``."""
    source, assumed = "", False
    if isinstance(raw, dict):
        unknown = sorted(set(raw) - {"value", "source", "assumed"})
        if unknown:
            raise RigDataError(where, f"unknown field '{unknown[0]}'", key=spec.where,
                               expected="only 'value', 'source' and 'assumed'")
        if "value" not in raw:
            raise RigDataError(where, "the table has no 'value'", key=spec.where,
                               expected='{ value = <number>, source = "..." }')
        source = str(raw.get("source", ""))
        assumed = raw.get("assumed", False)
        if not isinstance(assumed, bool):
            raise RigDataError(where, f"assumed = {shown(assumed)} is not true or false",
                               key=spec.where)
        raw = raw["value"]
    if isinstance(raw, str) and raw.strip().upper() == PLACEHOLDER:
        raise RigDataError(where, "not filled in yet", key=spec.where,
                           expected=f"a number: {spec.description}; if you must guess it, "
                                    "give your guess with assumed = true, and the book flags "
                                    "it wherever it is used (data/README.md says how to "
                                    "measure it)")
    if isinstance(raw, bool) or not isinstance(raw, (int, float)):
        raise RigDataError(where, f"{shown(raw)} is not a number", key=spec.where,
                           expected=f"a number: {spec.description}")
    value = finite_float(raw)
    if value is None:
        raise RigDataError(where, f"{shown(raw)} is " + ("out of range" if isinstance(raw, int)
                                                          else "not finite"), key=spec.where,
                           expected=f"a finite number in {spec.range_text}")
    if not spec.admits(value):
        raise RigDataError(where, f"{value:g} is out of range", key=spec.where,
                           expected=f"a value in {spec.range_text}: {spec.description}")
    return value, source, assumed


def parse_toml(text: str, where: str) -> dict:
    """Parse ``rig.toml``'s text, every fault one :class:`RigDataError`: invalid TOML, arrays or
    tables nested too deeply for the parser, an integer of more digits than Python converts.

    Raises
    ------
    RigDataError
        If the text is not TOML that can be read.
    """
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise RigDataError(where, f"not valid TOML: {exc}") from None
    except RecursionError:
        raise RigDataError(where, "not valid TOML: arrays or tables nested too deeply to read",
                           expected="a rig.toml as data/README.md describes it") from None
    except ValueError as exc:  # an integer beyond the digits int() converts
        raise RigDataError(where, f"not valid TOML: {str(exc).splitlines()[0]}") from None


def read_constants(path: Path, display: str | None = None) -> tuple[RigConstants, dict]:
    """Read and validate ``rig.toml``'s rig constants (its ``[design]`` table:
    :func:`read_design_choices`).

    Returns
    -------
    constants
        The rig constants in SI units, with their sources.
    document
        The parsed TOML, for the log listings of ``[identification]`` and ``[experiments]``.
    """
    where = display or str(path)
    if not path.is_file():
        raise RigDataError(where, "file not found",
                           expected="a rig.toml with the rig constants (see data/README.md)")
    document = parse_toml(read_text(path, where), where)

    for old, new in MOVED_KEYS.items():
        section, key = old[1:].split("] ")
        if isinstance(document.get(section), dict) and key in document[section]:
            raise RigDataError(where, f"a design choice now, moved to {new}", key=old,
                               expected=f"{new} (see data/README.md)")
    known_sections = ({spec.section for spec in RIG_KEYS} | set(_LOG_SECTIONS)
                      | {_DESIGN_SECTION, _REQUIREMENTS_SECTION} | set(_IMPORT_SECTIONS))
    for section, content in document.items():
        if section not in known_sections:
            hint = _suggest(section, sorted(known_sections))
            raise RigDataError(where, f"unknown table [{section}]"
                               + (f"; did you mean [{hint}]?" if hint else ""),
                               expected="tables " + ", ".join(f"[{s}]" for s in
                                                              sorted(known_sections)))
        if section in _LOG_SECTIONS or section in _IMPORT_SECTIONS or section in (
                _DESIGN_SECTION, _REQUIREMENTS_SECTION):
            continue
        if not isinstance(content, dict):
            raise RigDataError(where, f"[{section}] is not a table", key=section)
        allowed = {spec.key for spec in RIG_KEYS if spec.section == section}
        allowed |= _TEXT_KEYS.get(section, set()) | {"description"}
        for key in content:
            if key not in allowed:
                hint = _suggest(key, sorted(allowed))
                raise RigDataError(where, "unknown key" + (f"; did you mean '{hint}'?" if hint
                                                           else ""),
                                   key=f"[{section}] {key}",
                                   expected="one of " + ", ".join(sorted(allowed)))

    def placeholder(raw: Any) -> bool:
        raw = raw.get("value") if isinstance(raw, dict) else raw
        return isinstance(raw, str) and raw.strip().upper() == PLACEHOLDER

    unfilled = [spec.where for spec in RIG_KEYS
                if isinstance(document.get(spec.section), dict)
                and placeholder(document[spec.section].get(spec.key))]
    if len(unfilled) > 1:
        raise RigDataError(where, f"{len(unfilled)} values not filled in yet: "
                                  + ", ".join(unfilled),
                           expected="a number for each (README.md of the folder says how to "
                                    "measure it; a guess gets assumed = true)")
    values: dict[str, Any] = {}
    sources: dict[str, str] = {}
    assumed: set[str] = set()
    for spec in RIG_KEYS:
        section = document.get(spec.section, {})
        if spec.key not in section:
            if spec.required:
                raise RigDataError(where, "missing", key=spec.where,
                                   expected=f"a number: {spec.description}")
            values[spec.field] = None
            continue
        value, source, guessed = _number(section[spec.key], where, spec)
        values[spec.field] = value * spec.to_si
        sources[spec.field] = source
        if guessed:
            assumed.add(spec.field)

    rig = document.get("rig", {})
    synthetic = rig.get("synthetic", False)
    if not isinstance(synthetic, bool):
        raise RigDataError(where, f"{shown(synthetic)} is not true or false", key="[rig] synthetic")
    constants = RigConstants(name=str(rig.get("name", path.parent.name)), synthetic=synthetic,
                             sources=MappingProxyType(sources), assumed=frozenset(assumed),
                             rig_id=str(rig.get("rig_id", "")), **values)
    return constants, document


def read_design_choices(document: dict, where: str, sample_rate_Hz: float) -> DesignChoices:
    """The ``[design]`` table of a parsed ``rig.toml`` (:mod:`fes.choices`); the thesis's choice
    for every key it does not give."""
    def fault(problem: str, *, key: str | None = None,
              expected: str | None = None) -> RigDataError:
        return RigDataError(where, problem, key=key, expected=expected)

    return choices.read_design(document.get(_DESIGN_SECTION), fault, sample_rate_Hz)


def _log_listing(document: dict, where: str) -> list[tuple[str, str, str]]:
    """(kind, role, relative file) for every log that ``rig.toml`` lists."""
    listing: list[tuple[str, str, str]] = []
    identification = document.get("identification", {})
    if not isinstance(identification, dict):
        raise RigDataError(where, "[identification] is not a table", key="identification")
    for role, files in identification.items():
        if role == "description":
            continue
        if role not in IDENTIFICATION_ROLES:
            hint = _suggest(role, IDENTIFICATION_ROLES)
            raise RigDataError(where, "unknown key" + (f"; did you mean '{hint}'?" if hint
                                                       else ""),
                               key=f"[identification] {role}",
                               expected="estimation = [...] and validation = [...]")
        if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
            raise RigDataError(where, "not a list of file names", key=f"[identification] {role}",
                               expected='a list such as ["identification/rbs_1.csv"]')
        listing += [("identification", role, name) for name in files]
    experiments = document.get("experiments", {})
    if not isinstance(experiments, dict):
        raise RigDataError(where, "[experiments] is not a table", key="experiments")
    for scenario, name in experiments.items():
        if scenario == "description":
            continue
        if scenario not in EXPERIMENT_SCENARIOS:
            hint = _suggest(scenario, tuple(EXPERIMENT_SCENARIOS))
            raise RigDataError(where, "unknown experiment" + (f"; did you mean '{hint}'?" if hint
                                                              else ""),
                               key=f"[experiments] {scenario}",
                               expected="one of " + ", ".join(EXPERIMENT_SCENARIOS))
        if not isinstance(name, str):
            raise RigDataError(where, "not a file name", key=f"[experiments] {scenario}",
                               expected='a file name such as "experiments/step.csv"')
        listing.append(("experiment", scenario, name))
    return listing


def read_log(path: Path, columns: tuple[str, ...], sample_rate_Hz: float, *, name: str,
             kind: str, role: str, display: str | None = None,
             min_samples: int = MIN_SAMPLES, settings: ImportSettings | None = None) -> Log:
    """Read one CSV log and check it against the data contract.

    Checks, each with its own message: the file exists; the header has every column of
    ``columns`` (a near-miss is named as a likely misspelling); every row has as many fields as the
    header; every cell of those columns is a finite number; there are at least ``min_samples``
    rows; ``time_s`` increases, at the sample rate of ``rig.toml``, uniformly within
    :data:`SAMPLE_TIME_TOLERANCE`. ``settings`` (``[csv]`` and ``[columns.*]`` of ``rig.toml``)
    say how a lab's own export names its columns, in which units, with which delimiter and
    decimal mark; the log is converted to the contract's columns and units as it is read.
    """
    settings = settings or ImportSettings()
    mapping = settings.column_map(kind)
    sources = {column: settings.source(kind, column) for column in columns}
    source = {column: sources[column].header for column in columns}
    where = display or str(path)
    if not path.exists():
        raise RigDataError(where, "file not found", expected=f"a {kind} log listed in rig.toml")
    if not path.is_file():
        raise RigDataError(where, "not a file", expected=f"a {kind} log listed in rig.toml")
    text = read_text(path, where)
    skipped = settings.skip_lines
    if skipped:
        kept = text.split("\n")
        if len(kept) <= skipped:
            raise RigDataError(where, f"only {len(kept)} lines, and [csv] skip_lines = {skipped}",
                               key="[csv] skip_lines", expected="the lines before the header")
        text = "\n".join(kept[skipped:])
    comments: list[str] = []
    header: list[str] | None = None
    header_line = 0
    header_text = ""
    rows: list[list[str]] = []
    line_numbers: list[int] = []
    reader = csv.reader(io.StringIO(text, newline=""), delimiter=settings.delimiter)
    for number, fields in _csv_records(reader, text, where, skipped):
        if not fields or all(not f.strip() for f in fields):
            continue
        if fields[0].lstrip().startswith("#"):
            if header is None:
                comments.append(",".join(fields).lstrip()[1:].strip())
            continue
        if header is None:
            header = [f.strip() for f in fields]
            header_line = number
            header_text = settings.delimiter.join(fields)
            continue
        rows.append(fields)
        line_numbers.append(number)
    if header is None:
        raise RigDataError(where, "no header line", expected="a header: " + ",".join(columns))
    wanted_headers = [source[column] for column in columns]
    if not all(wanted in header for wanted in wanted_headers):
        _suggest_skip_lines(rows, line_numbers, wanted_headers, header, header_line, header_text,
                            where)
    if len(header) == 1:
        for separator, name in ((";", "semicolons"), ("\t", "tabs"), ("|", "bars"),
                                (",", "commas")):
            if separator in header[0] and separator != settings.delimiter:
                written = "\\t" if separator == "\t" else separator
                declared = "commas" if settings.delimiter == "," else repr(settings.delimiter)
                raise RigDataError(where, f"fields are separated by {name}, not {declared}",
                                   line=header_line,
                                   expected=f'delimiter = "{written}" under [csv] in rig.toml '
                                            "(and decimal = \",\" for a decimal comma), or a "
                                            "comma-separated export")

    duplicates = sorted({c for c in header if header.count(c) > 1})
    if duplicates:
        raise RigDataError(where, "appears twice in the header", column=duplicates[0],
                           line=header_line)
    unknown = [c for c in header if c not in source.values()]
    table = "identification" if kind == "identification" else "experiments"
    for column in columns:
        wanted = source[column]
        if wanted in header:
            continue
        if column in mapping:
            near = _suggest(wanted, unknown)
            raise RigDataError(where, f"the header has no '{wanted}', which rig.toml maps to "
                                      f"{column}" + (f"; '{near}', a misspelling?" if near else "")
                               + f"; the line taken as the header {_begins(header_text)}",
                               column=wanted, line=header_line,
                               expected=f"the header that [columns.{table}] {column} names")
        stem, unit = _header_stem(column)
        same = [h for h in unknown if _header_stem(h)[0] == stem and _header_stem(h)[1]
                and _header_stem(h)[1] != unit]
        if same:
            other = _header_stem(same[0])[1]
            problem = (f"missing; the header has '{same[0]}', the same quantity in {other}: "
                       f"map it in rig.toml as [columns.{table}] {column} = "
                       f'{{ column = "{same[0]}", unit = "{other}" }}')
        else:
            near = _suggest(column, unknown)
            problem = (f"missing; the header has '{near}' instead, a misspelling? (or map your "
                       f"own header under [columns.{table}] of rig.toml)" if near
                       else f"missing from the header (map your own header under "
                            f"[columns.{table}] of rig.toml)")
        raise RigDataError(where, problem + f"; the line taken as the header "
                                  f"{_begins(header_text)}", column=column, line=header_line,
                           expected="columns " + ", ".join(columns))

    units = _unit_row(rows[0], settings.decimal) if rows else None
    if units is not None:
        _check_unit_row(units, header, source, mapping, line_numbers[0], where)
        rows, line_numbers = rows[1:], line_numbers[1:]
    width = len(header)
    for fields, number in zip(rows, line_numbers):
        if any("\n" in f or "\r" in f for f in fields):
            raise RigDataError(where, "a field opens with a quote (\") that is not closed on "
                                      "its line, so it swallows the lines after it", line=number,
                               expected="numbers without quotes")
        if len(fields) != width:
            raise RigDataError(where, f"{len(fields)} fields, the header has {width}",
                               line=number)
    if len(rows) < min_samples:
        raise RigDataError(where, f"only {len(rows)} samples", column="time_s",
                           expected=f"at least {min_samples} samples")

    data: dict[str, np.ndarray] = {}
    for column in columns:
        index = header.index(source[column])
        cells = [fields[index] for fields in rows]
        if settings.decimal == ",":
            cells = [cell.replace(",", ".") for cell in cells]
        values = _parse_column(cells, line_numbers, where, source[column])
        factor = sources[column].factor
        data[column] = values * factor if factor != 1.0 else values
        data[column].flags.writeable = False

    _check_time(data["time_s"], line_numbers, sample_rate_Hz, where)
    return Log(name=name, kind=kind, role=role, columns=MappingProxyType(data),
               comments=tuple(comments), sources=MappingProxyType(sources))


def _begins(line: str, width: int = 40) -> str:
    """``begins 'Zeit [ms]<TAB>Strom...'``: the first characters of a line, tabs shown."""
    shown = line.strip().replace("\t", "<TAB>")
    return f"begins '{shown[:width]}" + ("...'" if len(shown) > width else "'")


def _suggest_skip_lines(rows: list[list[str]], line_numbers: list[int], wanted: list[str],
                        header: list[str], header_line: int, header_text: str, where: str,
                        search: int = 50) -> None:
    """Raise the header error that suggests ``[csv] skip_lines`` when one of the first
    ``search`` lines after the one taken as the header has every header the column map names.

    Parameters
    ----------
    rows, line_numbers
        The lines after the one taken as the header, split, and their 1-based line numbers.
    wanted
        The headers the column map (or the contract) names.
    header, header_line, header_text
        The line taken as the header: its fields, its number and its text.
    where
        The file, as the error names it.
    """
    for fields, number in zip(rows[:search], line_numbers[:search]):
        if all(name in [f.strip() for f in fields] for name in wanted):
            missing = next(name for name in wanted if name not in header)
            raise RigDataError(
                where, f"the line taken as the header {_begins(header_text)} and has no "
                       f"'{missing}'; line {number} has every column rig.toml names",
                line=header_line,
                expected=f"skip_lines = {number - 1} under [csv] in rig.toml (the lines before "
                         "the header, whatever they hold)")


UNIT_ALIASES: Mapping[str, str] = MappingProxyType({
    "sec": "s", "msec": "ms", "usec": "us", "µs": "us", "μs": "us", "amp": "A", "µm": "um",
    "μm": "um", "degree": "deg", "degrees": "deg", "°": "deg", "cnt": "counts",
    "inc": "counts", "count": "counts"})
"""Spellings of a unit row's cells that mean a unit of :data:`UNITS`."""


def _unit_row(fields: list[str], decimal: str) -> list[str] | None:
    """The cells of a unit row (the first line under the header holds no number, only units
    such as ``s``, ``[ms]`` or ``(A)``), stripped of their brackets; ``None`` for a data row.

    Parameters
    ----------
    fields
        The first line under the header, split.
    decimal
        The export's decimal mark.

    Returns
    -------
    list of str or None
        The units, one per field (empty where a field is blank), or ``None``.
    """
    cells = [f.strip() for f in fields]
    if not any(cells):
        return None
    for cell in cells:
        try:
            float(cell.replace(",", ".") if decimal == "," else cell)
            return None
        except ValueError:
            pass
    return [cell.strip("[]()") .strip() for cell in cells]


def _check_unit_row(units: list[str], header: list[str], source: Mapping[str, str],
                    mapping: Mapping[str, tuple[str, float]], number: int, where: str) -> None:
    """A unit row must agree with the units ``rig.toml`` declares (or the contract's, for an
    unmapped column) wherever it names a unit fes knows; cells it does not know are ignored.

    Parameters
    ----------
    units
        The unit row's cells, without brackets.
    header
        The header's fields.
    source
        Contract column to the export's header.
    mapping
        Contract column to the export's header and the factor to the contract's unit.
    number
        The unit row's line number.
    where
        The file, as the error names it.
    """
    for column, name in source.items():
        index = header.index(name)
        written = units[index] if index < len(units) else ""
        unit = UNIT_ALIASES.get(written, UNIT_ALIASES.get(written.lower(), written))
        allowed = UNITS[contract_unit(column)]
        if unit not in allowed or unit == "counts":
            continue
        entry = mapping.get(column)
        factor = 1.0 if entry is None else abs(entry.factor)  # the sign is not the unit's
        if not math.isclose(allowed[unit], factor, rel_tol=1e-12):
            declared = next((u for u, f in allowed.items() if math.isclose(f, factor)), None)
            raise RigDataError(
                where, f"the unit row says '{written}', rig.toml " + (
                    f"says unit = \"{declared}\"" if column in mapping and declared
                    else "maps no unit (the contract's is " + contract_unit(column) + ")"),
                column=name, line=number,
                expected=f'unit = "{unit}" in [columns.*] {column} of rig.toml')


def read_text(path: Path, where: str) -> str:
    """The text of a data file, or one line on why it is not UTF-8 text (a binary file, a
    spreadsheet, UTF-16, or another encoding)."""
    try:
        content = path.read_bytes()
    except OSError as exc:
        raise RigDataError(where, f"cannot be read: {exc.strerror}") from None
    if content[:2] in (b"\xff\xfe", b"\xfe\xff"):
        raise RigDataError(where, "UTF-16 text", expected="UTF-8 text (save or export as UTF-8)")
    if content[:4] == b"PK\x03\x04":
        raise RigDataError(where, "a zip archive or spreadsheet (.xlsx), not text",
                           expected="a CSV text file (export the sheet as CSV, UTF-8)")
    nul = content.find(b"\0")
    if nul >= 0:
        raise RigDataError(where, f"binary: a NUL byte at byte {nul}", expected="a text file")
    try:
        return content.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise RigDataError(where, f"not UTF-8 text: byte {exc.start} is "
                                  f"{content[exc.start:exc.start + 1]!r}",
                           expected="UTF-8 text (save or export as UTF-8)") from None


def _listed_path(root: Path, name: str, where: str, key: str) -> Path:
    """The file a ``rig.toml`` listing names, which must lie inside the data folder."""
    relative = Path(name)
    if relative.is_absolute() or name.startswith(("/", "\\")) or ":" in relative.parts[0]:
        raise RigDataError(where, f"'{name}' is an absolute path", key=key,
                           expected="a path relative to the data folder, inside it")
    if ".." in relative.parts:
        raise RigDataError(where, f"'{name}' leaves the data folder", key=key,
                           expected="a path inside the data folder (no '..')")
    if any(part.startswith(".") for part in relative.parts):
        raise RigDataError(where, f"'{name}' is a hidden file", key=key,
                           expected="a file whose path has no part starting with '.': the "
                                    "fingerprint, the cache and the published zip leave hidden "
                                    "files out")
    path = root / relative
    try:
        target = path.resolve(strict=False)
        if path.is_symlink():
            os.stat(path)  # Python 3.13's resolve no longer raises on a loop; stat does (ELOOP)
    except (RuntimeError, OSError) as error:
        if isinstance(error, OSError) and error.errno != errno.ELOOP:
            target = path.resolve(strict=False)
        else:
            raise RigDataError(where, f"'{name}' is a loop of symbolic links", key=key,
                               expected="a file inside the data folder") from None
    if path.is_symlink() and not path.exists():
        raise RigDataError(where, f"'{name}' is a symbolic link to nothing ({target})", key=key,
                           expected="a file inside the data folder")
    if path.exists() and not target.is_relative_to(root.resolve()):
        raise RigDataError(where, f"'{name}' is a link to a file outside the data folder",
                           key=key, expected="a file inside the data folder, so that its "
                                             "fingerprint covers what is analysed")
    return path


def _csv_records(reader, text: str, where: str, skipped: int = 0):
    """(line, fields) of each record of a CSV reader, a fault of the CSV itself (a field that
    opens with a quote and runs past the reader's field limit) as one :class:`RigDataError`
    naming the line where the record starts; ``skipped`` lines before ``text`` (``[csv]
    skip_lines``) count in the line numbers."""
    number = skipped
    start = 1
    while True:
        try:
            fields = next(reader)
        except StopIteration:
            return
        except csv.Error as exc:
            lines = text.splitlines()
            quoted = start <= len(lines) and '"' in lines[start - 1]
            raise RigDataError(where, ("a field opens with a quote (\") that is never closed, "
                                       "so it swallows the rest of the file" if quoted
                                       else f"not readable as CSV: {exc}"), line=start + skipped,
                               expected="numbers without quotes") from None
        number += 1
        start = reader.line_num + 1
        yield number, fields


MAX_MAGNITUDE = 1e15
"""Largest magnitude of a logged number: anything larger (a 1e308 from a corrupted sample) is
no measurement, and would overflow the fit's sums of squares."""


def _parse_column(cells: list[str], line_numbers: list[int], where: str,
                  column: str) -> np.ndarray:
    try:
        values = np.array(cells, dtype=float)
    except ValueError:
        values = None
    if values is None or not np.all(np.isfinite(values)):
        for cell, number in zip(cells, line_numbers):
            text = cell.strip()
            if not text:
                raise RigDataError(where, "empty cell", column=column, line=number,
                                   expected="a number")
            try:
                value = float(text)
            except ValueError:
                raise RigDataError(where, f"'{text}' is not a number", column=column,
                                   line=number, expected="a number") from None
            if not math.isfinite(value):
                raise RigDataError(where, f"'{text}' is not finite", column=column, line=number,
                                   expected="a finite number")
    large = np.flatnonzero(np.abs(values) > MAX_MAGNITUDE)
    if large.size:
        i = int(large[0])
        raise RigDataError(where, f"'{cells[i].strip()}' is too large to be a measurement",
                           column=column, line=line_numbers[i],
                           expected=f"a number of magnitude at most {MAX_MAGNITUDE:g}")
    return values


def _check_time(time_s: np.ndarray, line_numbers: list[int], sample_rate_Hz: float,
                where: str) -> None:
    step = np.diff(time_s)
    not_increasing = np.flatnonzero(step <= 0)
    if not_increasing.size:
        i = int(not_increasing[0]) + 1
        raise RigDataError(where, f"time does not increase ({time_s[i]:g} s after "
                                  f"{time_s[i - 1]:g} s)", column="time_s",
                           line=line_numbers[i], expected="strictly increasing time")
    sample_time = 1.0 / sample_rate_Hz
    median_step = float(np.median(step))
    if abs(median_step - sample_time) > SAMPLE_TIME_TOLERANCE * sample_time:
        raise RigDataError(where, f"sampled at {1.0 / median_step:.6g} Hz", column="time_s",
                           expected=f"rig.toml's [rig] sample_rate_Hz = {sample_rate_Hz:g}")
    uneven = np.flatnonzero(np.abs(step - sample_time) > SAMPLE_TIME_TOLERANCE * sample_time)
    if uneven.size:
        i = int(uneven[0]) + 1
        raise RigDataError(where, f"time step of {step[i - 1]:.6g} s is not uniform",
                           column="time_s", line=line_numbers[i],
                           expected=f"steps of {sample_time:g} s within "
                                    f"{SAMPLE_TIME_TOLERANCE:.0%}")


def _file_digests(root: Path) -> list[tuple[str, str]]:
    """(relative path, SHA-256 of the content) of every file below ``root``, sorted.

    Hidden files and folders (a name starting with ``.``) are left out. Line endings are
    normalised, so that a checkout with CRLF endings gives the same digests.
    """
    digests = []
    for path in sorted(root.rglob("*")):
        relative = path.relative_to(root)
        if not path.is_file() or any(part.startswith(".") for part in relative.parts):
            continue
        try:
            digests.append((relative.as_posix(), file_digest(path)))
        except OSError as exc:
            raise RigDataError(_display(path), f"cannot be read: {exc.strerror}",
                               expected="a data folder whose every file can be read (its "
                                        "content is part of the cache's key)") from None
    return digests


def _combine(digests: list[tuple[str, str]]) -> str:
    combined = hashlib.sha256()
    for name, digest in digests:
        combined.update(name.encode() + b"\0")
        combined.update(digest.encode() + b"\n")
    return combined.hexdigest()


def file_digest(path: Path) -> str:
    """SHA-256 of a file's content with line endings normalised (a checkout with CRLF endings
    gives the same digest)."""
    return hashlib.sha256(path.read_bytes().replace(b"\r\n", b"\n")).hexdigest()


def fingerprint(directory: str | os.PathLike) -> str:
    """SHA-256 over ``rig.toml`` and the logs it lists, with their names: the folder's
    :attr:`DataFolder.fingerprint`.

    It decides whether a folder is the thesis reference data. Files the folder does not list
    (notes, other CSVs) and hidden files are not part of it. Line endings are normalised so that
    a checkout with CRLF endings gives the same value.

    Raises
    ------
    RigDataError
        If the folder is not a valid data folder.
    """
    return load(directory).fingerprint


def content_digest(directory: str | os.PathLike) -> str:
    """SHA-256 over every (non-hidden) file below ``directory``, with its path.

    Part of every key of the stage cache (:mod:`fes.cache`): a change to any file of the folder,
    a log, ``rig.toml`` or a note beside them, makes every stage compute afresh.
    """
    return _combine(_file_digests(Path(directory)))


def reference_fingerprint() -> str:
    """The fingerprint of the thesis reference data shipped in the repository's ``data/``."""
    return json.loads(REFERENCE_FILE.read_text(encoding="utf-8"))["fingerprint"]


def load(directory: str | os.PathLike | None = None) -> DataFolder:
    """Load and validate a data folder (see :func:`resolve_data_dir` for which one).

    Raises
    ------
    RigDataError
        For any fault of the folder, with a one-line message.
    """
    root = resolve_data_dir(directory)
    if not root.is_dir():
        raise RigDataError(_display(root), "data folder not found",
                           expected="a folder with rig.toml (set --data DIR or FES_DATA)")
    rig_path = root / RIG_FILE
    rig_display = _display(rig_path)
    _listed_path(root, RIG_FILE, rig_display, RIG_FILE)  # no link out of the folder, no loop
    constants, document = read_constants(rig_path, rig_display)
    design = read_design_choices(document, rig_display, constants.sample_rate_Hz)
    settings = read_import_settings(document, rig_display)

    def fault(problem: str, *, key: str | None = None, expected: str | None = None):
        return RigDataError(rig_display, problem, key=key, expected=expected)

    wanted = requirements.read_requirements(document.get(_REQUIREMENTS_SECTION), fault)

    identification: list[Log] = []
    experiments: dict[str, Log] = {}
    seen: dict[str, str] = {}
    for kind, role, name in _log_listing(document, rig_display):
        key = f"[{kind if kind == 'identification' else 'experiments'}] {role}"
        path = _listed_path(root, name, rig_display, key)
        normal = path.resolve().as_posix() if path.exists() else path.as_posix()
        if normal in seen:
            raise RigDataError(rig_display, f"'{name}' is listed twice, also under "
                                            f"{seen[normal]}", key=key,
                               expected="each log in one role only (a validation record must "
                                        "not be an estimation record)")
        seen[normal] = key
        columns = IDENTIFICATION_COLUMNS if kind == "identification" else EXPERIMENT_COLUMNS
        log = read_log(path, columns, constants.sample_rate_Hz, name=name, kind=kind, role=role,
                       display=_display(path), settings=settings)
        if kind == "identification":
            identification.append(log)
        else:
            experiments[role] = log
    identification.sort(key=lambda log: IDENTIFICATION_ROLES.index(log.role))

    if not identification and constants.nominal_process_gain_rad_per_A_s is None:
        raise RigDataError(rig_display, "missing",
                           key="[force_part] nominal_process_gain_rad_per_A_s",
                           expected="identification logs under [identification], or a nominal "
                                    "process model")
    gain = constants.nominal_process_gain_rad_per_A_s
    time_constant = constants.nominal_process_time_constant_s
    if (gain is None) != (time_constant is None):
        absent = ("nominal_process_time_constant_s" if time_constant is None
                  else "nominal_process_gain_rad_per_A_s")
        raise RigDataError(rig_display, "missing", key=f"[force_part] {absent}",
                           expected="both the nominal process gain and time constant, or neither")

    covered = [RIG_FILE] + [log.name for log in identification] + [
        log.name for log in experiments.values()]
    file_digests = {Path(name).as_posix(): file_digest(root / name) for name in covered}
    folder_fingerprint = _combine(sorted(file_digests.items(), key=lambda item: Path(item[0])))
    digests = _file_digests(root)
    is_reference = folder_fingerprint == reference_fingerprint()
    if not is_reference:
        design = choices.by_thesis_method(design)
    return DataFolder(directory=root, constants=constants, design=design, requirements=wanted,
                   identification=tuple(identification),
                   experiments=MappingProxyType(experiments), fingerprint=folder_fingerprint,
                   is_reference=is_reference, content_digest=_combine(digests),
                   file_digests=MappingProxyType(file_digests))
