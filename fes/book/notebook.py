"""Helpers for the book's notebooks.

:func:`glue` wraps ``myst_nb.glue`` so that a number pasted into the prose is always a plain
Python number: numpy 2 prints its scalars as ``np.float64(x)``, which myst-nb cannot format and
which fails a ``-W`` build.
"""

from __future__ import annotations

import numbers
import re
from collections.abc import Collection, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from fes import settings

if TYPE_CHECKING:
    import pandas as pd

    from fes.folder.import_settings import ImportSettings


def plain(value):
    """``value`` with numpy scalars turned into Python ``int``, ``float`` or ``bool``.

    Parameters
    ----------
    value : Any
        A value to paste into the prose.

    Returns
    -------
    Any
        The Python number, or ``value`` itself when it is not a number.
    """
    if isinstance(value, (np.generic,)):
        return value.item()
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return int(value)
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return float(value)
    return value


def glue(name: str, value, display: bool = False):
    """Store ``value`` under ``name`` for ``{glue:text}`` in the notebook's prose.

    Parameters
    ----------
    name : str
        The name the prose refers to.
    value : Any
        The value (:func:`plain` is applied).
    display : bool, optional
        Also show the value in the cell's output.

    Returns
    -------
    Any
        What ``myst_nb.glue`` returns.
    """
    from myst_nb import glue as myst_glue

    return myst_glue(name, plain(value), display=display)


def glue_all(values: Mapping[str, object]) -> None:
    """Glue every value under its name, in order (:func:`glue`): how a page module hands a
    section's numbers to its prose.

    Parameters
    ----------
    values : Mapping of str to object
        Glue name to value.
    """
    for name, value in values.items():
        glue(name, value)


def claim_ids(prefixes: str | tuple[str, ...]) -> list[str]:
    """The registry's claims whose ids start so, in the registry's order: a section's claims.

    Parameters
    ----------
    prefixes : str or tuple of str
        The ids' starts (``"robust."``, ``("design.", "ff.")``).

    Returns
    -------
    list of str
        The claim ids of :data:`fes.ledger.claims.CLAIMS` that start with one of them.
    """
    from fes.ledger import claims

    return [c.id for c in claims.CLAIMS if c.id.startswith(prefixes)]


def claims_table(ledger, ids: Collection[str]) -> "pd.DataFrame":
    """The ledger's rows of some claims, as the ledger page shows them: a section's claims table.

    Parameters
    ----------
    ledger : fes.ledger.claims.Ledger
        A ledger holding the claims.
    ids : collection of str
        The claims to show (:func:`claim_ids`).

    Returns
    -------
    pandas.DataFrame
        Their display rows (:meth:`fes.ledger.claims.Ledger.display_rows`), in the ledger's
        order, indexed by claim.
    """
    import pandas as pd

    return pd.DataFrame([row for row in ledger.display_rows()
                         if row["claim"] in ids]).set_index("claim")


def _polynomial_latex(coefficients, variable: str, digits: int) -> str:
    """A polynomial, highest power first, as LaTeX with ``digits`` significant digits."""
    terms = []
    order = len(coefficients) - 1
    for power, coefficient in zip(range(order, -1, -1), coefficients):
        if coefficient == 0:
            continue
        mantissa, _, exponent = f"{abs(coefficient):.{digits}g}".partition("e")
        number = mantissa if not exponent else rf"{mantissa} \times 10^{{{int(exponent)}}}"
        if power and number == "1":
            number = ""
        power_text = "" if power == 0 else (variable if power == 1 else f"{variable}^{power}")
        sign = "-" if coefficient < 0 else "+"
        terms.append((sign, rf"{number}\,{power_text}" if number and power_text
                      else (number or power_text)))
    if not terms:
        return "0"
    text = ("-" if terms[0][0] == "-" else "") + terms[0][1]
    return text + "".join(f" {sign} {term}" for sign, term in terms[1:])


def transfer_function_math(system, name: str, variable: str = "s", digits: int = 4):
    """A SISO transfer function shown as display math on the page, not as its object repr.

    Parameters
    ----------
    system : control.LTI
        The SISO system.
    name : str
        Its name in LaTeX, e.g. ``"F_s(s)"``.
    variable : str, optional
        The Laplace variable's symbol.
    digits : int, optional
        Significant digits of each coefficient.

    Returns
    -------
    IPython.display.Markdown
        ``$$ name = numerator / denominator $$``, which the book renders with MathJax.
    """
    import control
    from IPython.display import Markdown

    tf = control.tf(system)
    numerator = np.atleast_1d(np.squeeze(tf.num[0][0])).astype(float)
    denominator = np.atleast_1d(np.squeeze(tf.den[0][0])).astype(float)
    return Markdown(rf"$${name} = \dfrac{{{_polynomial_latex(numerator, variable, digits)}}}"
                    rf"{{{_polynomial_latex(denominator, variable, digits)}}}$$")


def design_note(designs, design_choices, *, choices_table: bool = False, constants=None):
    """What a page that shows the design must say first: whether the performance weights are
    met (and by how much they are not), which design choices are the thesis's, and (given the
    rig's ``constants``) which constants ``rig.toml`` marks as assumed.

    Returns Markdown for the page (``IPython.display.Markdown``); with ``choices_table`` it
    lists every choice with its value, source and origin, as a Markdown table (the cell that
    shows it renders its output as GitHub-flavoured Markdown, which has tables: cell metadata
    ``mystnb: {markdown_format: gfm}``).

    Parameters
    ----------
    designs : Designs
        The pipeline's designs (:func:`fes.pipeline.designs`).
    design_choices : DesignChoices
        The data folder's design choices.
    choices_table : bool, optional
        Add the table of every choice.
    constants : RigConstants or None, optional
        The rig constants, to name the assumed ones.

    Returns
    -------
    IPython.display.Markdown
        The note.
    """
    from IPython.display import Markdown

    statement = designs.statement()
    rows = design_choices.rows()
    own = [row for row in rows if row["choice"] == "this rig's choice"]
    method = [row for row in rows if row["choice"] == "thesis's method, this rig's number"]
    origin = ""
    if own:
        origin += ("Design choices of **this rig**: " + ", ".join(f"`{row['key']}`" for row in own)
                   + ". ")
    if method:
        origin += ("By the **thesis's method on this rig's plant**, not the thesis's number: "
                   + "; ".join(f"`{row['key']}` ({row['value']}: {_method_number(designs, row)})"
                               for row in method) + ". ")
    origin += ("Every other design choice on this page is a **thesis design choice** (or, where "
               "the thesis specifies none, the book's default)." if own or method else
               "Every design choice on this page is a **thesis design choice** (or, where the "
               "thesis specifies none, the book's default).")
    lines = [f"**Design for this data folder.** {statement} {origin}"]
    if constants is not None and constants.assumed:
        lines += ["", assumed_text(constants)]
    if choices_table:
        lines += ["", "| `[design]` key | value | source | origin |", "|---|---|---|---|"]
        lines += [f"| `{row['key'].split('] ')[1]}` | {row['value']} | {row['source']} | "
                  f"{row['choice']} |" for row in design_choices.rows()]
    return Markdown("\n".join(lines))


def _method_number(designs, row: dict) -> str:
    """The number a choice made by the thesis's method came to on this rig."""
    if row["key"] == "[design] gamma":
        return f"gamma = {designs.ours.gamma:.4g}"
    gain = designs.feedforward_gain
    return "the filter itself" if gain is None else f"{gain:.4g}"


def assumed_text(constants) -> str:
    """The line that names the rig constants ``rig.toml`` marks as assumed (empty if none).

    Parameters
    ----------
    constants : RigConstants
        The rig constants.

    Returns
    -------
    str
        Markdown, or the empty string.
    """
    from fes.folder.params import assumed_keys

    if not constants.assumed:
        return ""
    return ("**Assumed, not measured:** " + ", ".join(f"`{key}`" for key in assumed_keys(constants))
            + " (marked `assumed = true` in `rig.toml`); every result on this page that uses "
              "them rests on these guesses.")


def assumptions_note(constants):
    """:func:`assumed_text` as Markdown for a page; ``None``, so no output at all, when no
    constant is assumed (an empty ``Markdown`` prints as its object repr, ``<IPython.core.
    display.Markdown object>``, on the site and in the PDF).

    Parameters
    ----------
    constants : RigConstants
        The rig constants.

    Returns
    -------
    IPython.display.Markdown or None
        The note, or ``None`` when nothing is assumed.
    """
    from IPython.display import Markdown

    text = assumed_text(constants)
    return Markdown(text) if text else None


# --- the hidden checks of a page ---------------------------------------------------------------

CHECKS_VARIABLE = settings.CHECKS.name
"""How a page's hidden checks fail. ``raise`` (the default: Jupyter, nbmake, a script) raises an
``AssertionError`` that names every failed check. ``warn`` (what ``fes.sphinxext`` sets for a book
build) shows a warning box on the page instead, one line per failed check, and the build prints
each line as a Sphinx warning: a reader's ``jupyter-book build .`` renders every page, while
``-W`` (CI) and the tests fail."""
FAILURE_MARK = "fes check failed: "
"""The start of each line of a failed check, on the page and in the build's warnings."""


class Checks:
    """The hidden checks of one cell: claims against the registry, and the lesson's own facts.

    Each check is recorded instead of raised at once, so that a failure names every check that
    failed, and :meth:`done` ends the cell: it raises or shows the warning box
    (:data:`CHECKS_VARIABLE`)::

        check = Checks("design claims")
        check.claims(ledger, design_claims)
        check.that(ours.analysis.internally_stable, "our central controller is internally stable")
        check.done()

    Parameters
    ----------
    topic
        What the cell checks, for the warning's title.
    """

    def __init__(self, topic: str = "the hidden checks") -> None:
        self.topic = topic
        self.failures: list[str] = []

    def claims(self, ledger, ids=None) -> None:
        """Check claims against the registry and their pins (:func:`fes.claims.problems`).

        Parameters
        ----------
        ledger : fes.claims.Ledger
            The compared claims.
        ids : iterable of str, optional
            The claims to check (default: all).
        """
        from fes.ledger import claims

        self.failures += claims.problems(ledger, ids)

    def that(self, condition, message: str) -> bool:
        """Record a failure, with ``message`` saying what should hold, unless ``condition``.

        Parameters
        ----------
        condition
            The fact to check (anything with a truth value; a numpy bool too).
        message
            What the check states, as it would hold ("our controller is internally stable").

        Returns
        -------
        bool
            Whether it held.
        """
        held = bool(condition)
        if not held:
            self.failures.append(message)
        return held

    def pinned(self, key: str, value: float) -> bool:
        """Record a failure unless ``value`` is the pinned lesson value ``key`` within its
        tolerance (:mod:`fes.book.lessons`).

        Parameters
        ----------
        key : str
            One of :data:`fes.book.lessons.LESSONS`.
        value : float
            This build's value.

        Returns
        -------
        bool
            Whether it held.
        """
        from fes.book import lessons

        found = lessons.problem(key, float(value))
        if found is not None:
            self.failures.append(found)
        return found is None

    def done(self):
        """End the cell's checks: nothing if all held; else raise, or (in a book build) return
        the warning box that the page shows.

        Returns
        -------
        CheckFailures or None
            The warning box, displayed as the cell's output.

        Raises
        ------
        AssertionError
            Naming every failed check, unless :data:`CHECKS_VARIABLE` is ``warn``.
        """
        if not self.failures:
            return None
        mode = (settings.read(settings.CHECKS) or "raise").lower()
        if mode != "warn":
            raise AssertionError(f"{self.topic}: " + "; ".join(self.failures))
        return CheckFailures(self.topic, tuple(self.failures))


class CheckFailures:
    """The warning box of failed checks: HTML on the site, plain text elsewhere."""

    def __init__(self, topic: str, failures: tuple[str, ...]) -> None:
        self.topic = topic
        self.failures = failures

    def _repr_html_(self) -> str:
        import html

        items = "".join(f"<li>{html.escape(FAILURE_MARK + line)}</li>" for line in self.failures)
        return ('<div class="admonition warning fes-check-failure"><p class="admonition-title">'
                f"A check of this page failed ({html.escape(self.topic)})</p><p>The page was "
                "built, but a value on it is out of line with the claims registry or a lesson's "
                "check: read the numbers below with care.</p>"
                f"<ul>{items}</ul></div>")

    def __repr__(self) -> str:
        return (f"A check of this page failed ({self.topic}):\n"
                + "\n".join(FAILURE_MARK + line for line in self.failures))


def export_format(directory) -> "ImportSettings":
    """How a data folder's logs are written (its ``[csv]`` and ``[columns.*]``), for the pages
    that edit a scratch copy of a log (appendix B's broken-file demonstrations).

    Parameters
    ----------
    directory
        The data folder.

    Returns
    -------
    fes.data.ImportSettings
        The delimiter, decimal mark, skipped lines and column map of its ``rig.toml``.
    """
    import tomllib
    from pathlib import Path

    from fes.folder import data

    rig_toml = Path(directory) / data.RIG_FILE
    return data.read_import_settings(tomllib.loads(rig_toml.read_text(encoding="utf-8")),
                                     str(rig_toml))


def export_header(settings, kind: str, column: str) -> str:
    """The header a folder's logs give a contract column (its own, where the column map names
    one).

    Parameters
    ----------
    settings
        The folder's :class:`fes.data.ImportSettings` (:func:`export_format`).
    kind
        ``"identification"`` or ``"experiment"``.
    column
        The contract's column, e.g. ``current_cmd_A``.

    Returns
    -------
    str
        The header as the logs write it.
    """
    return settings.source(kind, column).header


# --- the student edition's notebooks ------------------------------------------------------------

SOLUTION_OPENING = re.compile(r"^\s*(?P<fence>`{3,}|~{3,}|:{3,})\{solution(?P<kind>-start|-end)?\}")
"""The first line of a solution directive of sphinx-exercise: the gated pair
``{solution-start}`` ... ``{solution-end}`` the book uses, or a plain ``{solution}`` block."""


def _closes(line: str, fence: str) -> bool:
    """Whether ``line`` closes a directive opened with ``fence`` (the same character, at least
    as many times, nothing else)."""
    stripped = line.strip()
    return (len(stripped) >= len(fence) and set(stripped) == {fence[0]})


def without_solutions(notebook: dict) -> tuple[dict, int]:
    """The notebook as the student edition hands it out: every solution removed, with all that
    stands between a ``{solution-start}`` and its ``{solution-end}`` (Markdown, code cells and
    their outputs) and every plain ``{solution}`` block; the exercises stay.

    Parameters
    ----------
    notebook
        The notebook as JSON (``nbformat`` 4, as read with :func:`json.load`); not changed.

    Returns
    -------
    dict
        A new notebook, without the solutions; a Markdown cell left empty is dropped.
    int
        How many solutions were removed.

    >>> cell = lambda kind, text: {"cell_type": kind, "metadata": {}, "source": text}
    >>> book = {"cells": [cell("markdown", "```{exercise}\\nQ\\n```\\n```{solution-start}\\n```\\nA"),
    ...                   cell("code", "answer = 42"),
    ...                   cell("markdown", "more A\\n```{solution-end}\\n```\\nNext.")]}
    >>> stripped, count = without_solutions(book)
    >>> count, [c["source"] for c in stripped["cells"]]
    (1, ['```{exercise}\\nQ\\n```\\n', 'Next.'])
    """
    import copy

    cells, removed, solution_code = [], 0, []
    state, fence = "out", ""  # out | gated (between the pair) | end (the end's own block) | plain
    for cell in notebook.get("cells", []):
        text = _source(cell)
        if cell.get("cell_type") != "markdown":
            if state == "out":
                cells.append(copy.deepcopy(cell))
            elif cell.get("cell_type") == "code":
                solution_code.append(text)
            continue
        kept = []
        for line in text.splitlines(keepends=True):
            opening = SOLUTION_OPENING.match(line)
            if state == "out":
                if opening and opening["kind"] == "-start":
                    state, removed = "gated", removed + 1
                elif opening and opening["kind"] is None:
                    state, fence, removed = "plain", opening["fence"], removed + 1
                else:
                    kept.append(line)
            elif state == "gated":
                if opening and opening["kind"] == "-end":
                    state, fence = "end", opening["fence"]
            elif _closes(line, fence):  # the end's own block, or a plain solution's, is over
                state = "out"
        if kept and "".join(kept).strip():
            new = copy.deepcopy(cell)
            new["source"] = "".join(kept)
            cells.append(new)
    stripped = {key: copy.deepcopy(value) for key, value in notebook.items() if key != "cells"}
    stripped["cells"] = _without_checks_of(cells, solution_code)
    return stripped, removed


def _source(cell: dict) -> str:
    source = cell.get("source", "")
    return "".join(source) if isinstance(source, list) else str(source)


def _names(code: str) -> tuple[set[str], set[str]]:
    """The names a code cell binds and the names it reads (nothing for a cell that is not
    Python, such as a cell magic)."""
    import ast

    try:
        tree = ast.parse(code)
    except SyntaxError:
        return set(), set()
    bound, read = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            (bound if isinstance(node.ctx, (ast.Store, ast.Del)) else read).add(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            bound.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            bound.update((alias.asname or alias.name).split(".")[0] for alias in node.names)
    return bound, read


def _without_checks_of(cells: list[dict], solution_code: list[str]) -> list[dict]:
    """``cells`` without the code cells that read a name only a removed solution's code binds
    (the hidden checks of a solution's statements): run on their own, they would stop the
    student's notebook with a NameError. Repeated until none is left, since a dropped cell's
    own names go with it."""
    cells = list(cells)
    while True:
        solution_names = set().union(*(_names(code)[0] for code in solution_code))
        kept_names = set().union(*(_names(_source(c))[0] for c in cells
                                   if c.get("cell_type") == "code"))
        orphans = solution_names - kept_names
        dropped = [c for c in cells if c.get("cell_type") == "code"
                   and _names(_source(c))[1] & orphans]
        if not dropped:
            return cells
        solution_code = solution_code + [_source(c) for c in dropped]
        cells = [c for c in cells if not any(c is d for d in dropped)]
READING_WORDS_PER_MIN = 50.0
"""Study pace for the book's prose: technical text with equations and figures read to be
understood, not skimmed (about a third of ordinary reading speed)."""

MINUTES_PER_CODE_CELL = 2.0
"""Running a visible code cell and reading what it prints or draws."""

MINUTES_PER_EXERCISE = {"Basic": 20.0, "Intermediate": 40.0, "Advanced": 90.0}
"""A student's time for an exercise of each level, solution unseen."""


@dataclass(frozen=True)
class StudyTime:
    """The time a page asks of a student (hours), by the rule of the constants above: its
    prose at :data:`READING_WORDS_PER_MIN`, its visible code cells, its exercises by level."""

    reading_h: float
    code_h: float
    exercises_h: float
    exercises: dict

    @property
    def total_h(self) -> float:
        return self.reading_h + self.code_h + self.exercises_h


def study_time(path) -> StudyTime:
    """Estimate the study time of one notebook page (the teacher's page quotes these).

    Parameters
    ----------
    path
        The ``.ipynb`` file.

    Returns
    -------
    StudyTime
        Reading (words of the Markdown cells, glue names and directives aside), code cells that
        a reader sees (not ``remove-cell`` or ``remove-input``), and exercises counted by the level
        each states, "*(Basic", "*(Intermediate" or "*(Advanced".
    """
    import json
    import re

    cells = json.loads(Path(path).read_text(encoding="utf-8"))["cells"]
    words, code = 0, 0
    levels = dict.fromkeys(MINUTES_PER_EXERCISE, 0)
    for cell in cells:
        source = "".join(cell["source"])
        if cell["cell_type"] == "markdown":
            prose = re.sub(r"\{[a-z:]+\}`[^`]*`|```\{[^}]*\}|:[a-z]+:.*", " ", source)
            words += len(re.findall(r"[A-Za-z]+", prose))
            for level in re.findall(r"\*\((Basic|Intermediate|Advanced)", source):
                levels[level] += 1
        elif not {"remove-cell", "remove-input"} & set(cell.get("metadata", {}).get("tags", [])):
            code += 1
    return StudyTime(words / READING_WORDS_PER_MIN / 60.0, code * MINUTES_PER_CODE_CELL / 60.0,
                     sum(MINUTES_PER_EXERCISE[k] * n for k, n in levels.items()) / 60.0,
                     levels)
