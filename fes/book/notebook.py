"""Helpers for the book's notebooks.

:func:`glue` wraps ``myst_nb.glue`` so that a number pasted into the prose is always a plain
Python number: numpy 2 prints its scalars as ``np.float64(x)``, which myst-nb cannot format and
which fails a ``-W`` build.
"""

from __future__ import annotations

import numbers
from typing import TYPE_CHECKING

import numpy as np

from fes import settings

if TYPE_CHECKING:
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
