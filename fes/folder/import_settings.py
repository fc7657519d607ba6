"""How a lab's export maps onto the contract: the ``[csv]`` and ``[columns.*]`` tables of
``rig.toml`` (delimiter, decimal mark, skipped preamble, unit row, which export column is which
contract column, with its unit and sign), read and checked into :class:`ImportSettings`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping


from fes.folder.choices import finite_float, shown
from fes.folder.contract import (EXPERIMENT_COLUMNS, IDENTIFICATION_COLUMNS, UNITS, RigDataError,
                                  contract_unit)
from fes.folder.choices import closest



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

        Parameters
        ----------
        sign : int or None, optional
            The sign to write (default: the mapping's own).

        Returns
        -------
        str
            An inline TOML table.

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
        """The ``[columns.<kind>]`` mappings, by contract column.

        Parameters
        ----------
        kind : str
            ``identification`` or ``experiments``.

        Returns
        -------
        Mapping of str to ColumnSource
            The mapped columns only (empty when the table is absent).
        """
        return self.columns.get(kind, MappingProxyType({}))

    def source(self, kind: str, column: str) -> ColumnSource:
        """Where ``column`` of a ``kind`` log comes from: its mapping, or the contract's own
        header in the contract's unit.

        Parameters
        ----------
        kind : str
            ``identification`` or ``experiments``.
        column : str
            A contract column of that kind.

        Returns
        -------
        ColumnSource
            The export's column for it, with its unit factor and sign.
        """
        return self.column_map(kind).get(column) or ColumnSource(column, 1.0,
                                                                 contract_unit(column))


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
    """Validate ``[csv]`` and ``[columns.identification]`` / ``[columns.experiments]``.

    Parameters
    ----------
    document : dict
        The parsed ``rig.toml``.
    where : str
        The file as messages name it.

    Returns
    -------
    ImportSettings
        The delimiter, decimal mark, lines to skip and column mappings (the contract's own where
        the tables are absent).

    Raises
    ------
    RigDataError
        For an unknown key or table, a delimiter or decimal mark fes does not read, or a column
        mapping of the wrong form.
    """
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
                hint = closest(column, kinds[kind])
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

