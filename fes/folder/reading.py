"""Reading one CSV log into a validated :class:`Log`: the delimiter and the preamble found or
hinted, the header matched against the contract (through the folder's import settings), an
optional unit row checked, every cell parsed and the time column checked against the sample rate.
Every fault is a one-line :class:`~fes.folder.contract.RigDataError` naming file, line and column.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import numpy as np

from fes.folder.contract import (MIN_SAMPLES, SAMPLE_TIME_TOLERANCE, UNITS, RigDataError,
                                  contract_unit)
from fes.folder.choices import closest
from fes.folder.import_settings import ColumnSource, ImportSettings, _header_stem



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
        """Where ``column`` came from (the contract's own header in its unit, if unknown).

        Parameters
        ----------
        column : str
            A contract column of the log.

        Returns
        -------
        ColumnSource
            The export's header, unit factor and sign it was read with.
        """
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

    Parameters
    ----------
    path : pathlib.Path
        The CSV file.
    columns : tuple of str
        The contract's columns for the log's kind (:data:`~fes.folder.contract.IDENTIFICATION_COLUMNS`
        or :data:`~fes.folder.contract.EXPERIMENT_COLUMNS`).
    sample_rate_Hz : float
        The rig's sample rate, which ``time_s`` must follow.
    name : str
        The log's name as ``rig.toml`` lists it.
    kind : str
        ``identification`` or ``experiments``.
    role : str
        ``estimation`` or ``validation``, or the experiment's scenario.
    display : str or None, optional
        The file as messages name it (default: ``path``).
    min_samples : int, optional
        The fewest data rows allowed.
    settings : ImportSettings or None, optional
        The folder's import settings (default: the contract's own format).

    Returns
    -------
    Log
        The columns in the contract's units, read-only, with the header's comment lines and where
        each column came from.

    Raises
    ------
    RigDataError
        For any of the faults above, naming file, line and column.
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
    comments, header, header_line, header_text, rows, line_numbers = _records(
        text, settings.delimiter, where, skipped)
    if header is None:
        raise RigDataError(where, "no header line", expected="a header: " + ",".join(columns))
    wanted_headers = [source[column] for column in columns]
    if not all(wanted in header for wanted in wanted_headers):
        _suggest_skip_lines(rows, line_numbers, wanted_headers, header, header_line, header_text,
                            where)
    if len(header) == 1:
        _check_delimiter(header[0], settings.delimiter, header_line, where)

    _check_header(header, columns, source, mapping, kind, header_line, header_text, where)

    units = _unit_row(rows[0], settings.decimal) if rows else None
    if units is not None:
        _check_unit_row(units, header, source, mapping, line_numbers[0], where)
        rows, line_numbers = rows[1:], line_numbers[1:]
    _check_rows(rows, line_numbers, len(header), min_samples, where)
    data = {column: _converted(rows, line_numbers, header.index(source[column]), sources[column],
                               settings.decimal, where) for column in columns}
    _check_time(data["time_s"], line_numbers, sample_rate_Hz, where)
    return Log(name=name, kind=kind, role=role, columns=MappingProxyType(data),
               comments=tuple(comments), sources=MappingProxyType(sources))


def _check_rows(rows: list[list[str]], line_numbers: list[int], width: int, min_samples: int,
                where: str) -> None:
    """Every data row as wide as the header and free of an unclosed quote; enough rows."""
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


def _converted(rows: list[list[str]], line_numbers: list[int], index: int, source: ColumnSource,
               decimal: str, where: str) -> np.ndarray:
    """One column's cells parsed and converted to the contract's unit, read-only."""
    cells = [fields[index] for fields in rows]
    if decimal == ",":
        cells = [cell.replace(",", ".") for cell in cells]
    values = _parse_column(cells, line_numbers, where, source.header)
    values = values * source.factor if source.factor != 1.0 else values
    values.flags.writeable = False
    return values


def _records(text: str, delimiter: str, where: str, skipped: int
             ) -> tuple[list[str], list[str] | None, int, str, list[list[str]], list[int]]:
    """The comment lines, the header (``None`` without one), its line number and text, and the
    data rows with their line numbers of a log's text (blank lines left out)."""
    comments: list[str] = []
    header: list[str] | None = None
    header_line = 0
    header_text = ""
    rows: list[list[str]] = []
    line_numbers: list[int] = []
    reader = csv.reader(io.StringIO(text, newline=""), delimiter=delimiter)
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
            header_text = delimiter.join(fields)
            continue
        rows.append(fields)
        line_numbers.append(number)
    return comments, header, header_line, header_text, rows, line_numbers


def _check_delimiter(header_field: str, delimiter: str, header_line: int, where: str) -> None:
    """A header read as one field holds another separator than the declared one: name it."""
    for separator, name in ((";", "semicolons"), ("\t", "tabs"), ("|", "bars"),
                            (",", "commas")):
        if separator in header_field and separator != delimiter:
            written = "\\t" if separator == "\t" else separator
            declared = "commas" if delimiter == "," else repr(delimiter)
            raise RigDataError(where, f"fields are separated by {name}, not {declared}",
                               line=header_line,
                               expected=f'delimiter = "{written}" under [csv] in rig.toml '
                                        "(and decimal = \",\" for a decimal comma), or a "
                                        "comma-separated export")


def _check_header(header: list[str], columns: tuple[str, ...], source: Mapping[str, str],
                  mapping: Mapping[str, ColumnSource], kind: str, header_line: int,
                  header_text: str, where: str) -> None:
    """Every contract column in the header once, under its own or its mapped name; a missing
    one named with the likely cause (a misspelling, the same quantity in another unit)."""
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
            near = closest(wanted, unknown)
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
            near = closest(column, unknown)
            problem = (f"missing; the header has '{near}' instead, a misspelling? (or map your "
                       f"own header under [columns.{table}] of rig.toml)" if near
                       else f"missing from the header (map your own header under "
                            f"[columns.{table}] of rig.toml)")
        raise RigDataError(where, problem + f"; the line taken as the header "
                                  f"{_begins(header_text)}", column=column, line=header_line,
                           expected="columns " + ", ".join(columns))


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
    spreadsheet, UTF-16, or another encoding).

    Parameters
    ----------
    path : pathlib.Path
        The file.
    where : str
        The file as messages name it.

    Returns
    -------
    str
        The text, a leading byte-order mark removed.

    Raises
    ------
    RigDataError
        If the file cannot be read or is not UTF-8 text.
    """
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

