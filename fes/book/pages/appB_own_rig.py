"""What ``book/appB_own_rig.ipynb`` computes: a lab's guide to its own data folder.

The page runs ``python -m fes`` in its own kernel (its ``fes_command``: this layer may not import
:mod:`fes.cli`, so the functions here take that command as an argument), shows the folder's
constants and design choices, and breaks scratch copies of the folder to show the one-line error
each fault gets (:func:`broken_copy_report`); nothing here writes into the folder itself. Its
hidden checks are :func:`check_misspelt_header` and :func:`check_one_error_line_each`.

The exercises' answers (the standard errors of a virtual rig's fit, the softer spring's natural
frequency, the faults a student chooses and their messages) stay in the notebook; the text edits
:func:`replace_cell` and :func:`drop_line` only do what a student would do in an editor.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path
from typing import Callable, Mapping

import pandas as pd

from fes.book.notebook import Checks, export_format, export_header
from fes.book.notebook import glue_all  # noqa: F401 (the notebook calls page.glue_all)
from fes.book.pages.ch01_introduction import constants_table  # noqa: F401 (the notebook calls page.constants_table)
from fes.folder.choices import DesignChoices
from fes.folder.data import DataFolder

ERROR_MARK = "fes: error:"
"""How ``python -m fes check`` begins the one line it prints for a fault in a folder."""

MISSPELLING_WORD = "misspelling"
"""The word the error for a misspelt header uses to name the likely cause."""

REPORT_EXCERPT_CHARS = 120
"""How much of a wrong report a failed check quotes: enough to see what it said instead."""

NO_IDENTIFICATION_LOGS = "this folder has no identification logs to misspell a header in"
"""What the page prints instead of the misspelt header's error on a folder without logs."""


def folder_glue(rig: DataFolder) -> dict[str, str]:
    """The folder's name and kind for the page's opening sentence.

    Parameters
    ----------
    rig : DataFolder
        The data folder the page was built on.

    Returns
    -------
    dict
        ``folder_name`` and ``folder_kind`` (the thesis reference, or not).
    """
    return {"folder_name": rig.directory.name,
            "folder_kind": "the thesis reference" if rig.is_reference
            else "not the thesis reference"}


def design_choices_table(design_choices: DesignChoices) -> pd.DataFrame:
    """The folder's design choices (``[design]``) with their values and sources.

    Parameters
    ----------
    design_choices : DesignChoices
        The folder's design choices.

    Returns
    -------
    pandas.DataFrame
        :meth:`fes.folder.choices.DesignChoices.rows`, indexed by key.
    """
    return pd.DataFrame(design_choices.rows()).set_index("key")


def broken_copy_report(directory: Path, file: str, change: Callable[[str], str],
                       command: Callable[..., str], *, name: str = "broken") -> str:
    """What ``python -m fes check`` says of a scratch copy of a data folder with one file
    edited; the folder itself is left as it is.

    Parameters
    ----------
    directory : pathlib.Path
        The data folder to copy.
    file : str
        The file to edit, relative to the folder (``rig.toml``, a log).
    change : Callable[[str], str]
        The edit: the file's text to the new text.
    command : Callable[..., str]
        What ``python -m fes ARGUMENTS`` prints, given the arguments (the page's
        ``fes_command``).
    name : str, optional
        The scratch copy's folder name (it shows in the report's path).

    Returns
    -------
    str
        The report of ``fes check`` on the copy.
    """
    with tempfile.TemporaryDirectory() as scratch:
        copy = Path(scratch) / name
        shutil.copytree(directory, copy)
        target = copy / file
        target.write_text(change(target.read_text()))
        return command("check", "--data", str(copy))


def misspelt_header_report(rig: DataFolder, command: Callable[..., str]) -> str | None:
    """The error for a misspelt header: the folder's own header of ``current_cmd_A`` in its
    first identification log, with its fourth character dropped (``current_cmd_A`` ->
    ``curent_cmd_A``), checked on a scratch copy named ``my-rig``.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    command : Callable[..., str]
        What ``python -m fes ARGUMENTS`` prints (the page's ``fes_command``).

    Returns
    -------
    str or None
        The report, or ``None`` for a folder without identification logs.
    """
    if not rig.identification:
        return None
    header = export_header(export_format(rig.directory), "identification", "current_cmd_A")
    misspelt = header[:3] + header[4:]
    return broken_copy_report(rig.directory, rig.identification[0].name,
                              lambda text: text.replace(header, misspelt, 1), command,
                              name="my-rig")


def replace_cell(text: str, delimiter: str, line: int, column: int, new: str) -> str:
    """A delimited text with one cell replaced.

    Parameters
    ----------
    text : str
        The file's text, lines separated by ``\\n``.
    delimiter : str
        The cells' delimiter.
    line, column : int
        Where the cell is, counted from 0 (the header is line 0).
    new : str
        The cell's new text.

    Returns
    -------
    str
        The edited text.
    """
    lines = text.split("\n")
    cells = lines[line].split(delimiter)
    cells[column] = new
    lines[line] = delimiter.join(cells)
    return "\n".join(lines)


def drop_line(text: str, line: int) -> str:
    """A text without one of its lines.

    Parameters
    ----------
    text : str
        The text, lines separated by ``\\n``.
    line : int
        The line to drop, counted from 0.

    Returns
    -------
    str
        The text without it.
    """
    return "\n".join(row for i, row in enumerate(text.split("\n")) if i != line)


def first_log_name(rig: DataFolder) -> str | None:
    """The folder's first log, whatever its name: its first identification record, else its
    first experiment.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    str or None
        Its path relative to the folder, or ``None`` for a folder without logs.
    """
    log = (rig.identification or tuple(rig.experiments.values()) or (None,))[0]
    return None if log is None else log.name


def _one_error_line(report: str) -> bool:
    """Whether a report is a single line that begins with :data:`ERROR_MARK`."""
    return report.startswith(ERROR_MARK) and "\n" not in report


def check_misspelt_header(check: Checks, report: str | None) -> None:
    """The misspelt header gets the error the page promises: one line naming a likely
    misspelling (nothing to check on a folder without identification logs).

    Parameters
    ----------
    check : Checks
        The cell's checks, to add to.
    report : str or None
        :func:`misspelt_header_report`.
    """
    if report is not None:
        check.that(report.startswith(ERROR_MARK) and MISSPELLING_WORD in report,
                   "a misspelt header gives one error line naming it as a likely misspelling, "
                   f"not: {report[:REPORT_EXCERPT_CHARS]!r}")


def check_one_error_line_each(check: Checks, reports: Mapping[str, str]) -> None:
    """Every broken file gets one error line, not OK.

    Parameters
    ----------
    check : Checks
        The cell's checks, to add to.
    reports : Mapping[str, str]
        The fault's name to what ``fes check`` said of it.
    """
    for name, report in reports.items():
        check.that(_one_error_line(report),
                   f"{name}: one error line, not: {report[:REPORT_EXCERPT_CHARS]!r}")
