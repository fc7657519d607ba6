"""Helpers for the book's notebooks.

:func:`glue` wraps ``myst_nb.glue`` so that a number pasted into the prose is always a plain
Python number: numpy 2 prints its scalars as ``np.float64(x)``, which myst-nb cannot format and
which fails a ``-W`` build.
"""

from __future__ import annotations

import numbers

import numpy as np


def plain(value):
    """``value`` with numpy scalars turned into Python ``int``, ``float`` or ``bool``."""
    if isinstance(value, (np.generic,)):
        return value.item()
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return int(value)
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return float(value)
    return value


def glue(name: str, value, display: bool = False):
    """Store ``value`` under ``name`` for ``{glue:text}`` in the notebook's prose."""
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
    """
    from IPython.display import Markdown

    statement = designs.statement()
    own = [row for row in design_choices.rows() if row["choice"] == "this rig's choice"]
    if not own:
        origin = ("Every design choice on this page is a **thesis design choice** (or, where "
                  "the thesis specifies none, the book's default).")
    else:
        origin = ("Design choices of **this rig**: " + ", ".join(f"`{row['key']}`" for row in own)
                  + "; every other choice is a thesis design choice (or the book's default).")
    lines = [f"**Design for this data folder.** {statement} {origin}"]
    if constants is not None and constants.assumed:
        lines += ["", assumed_text(constants)]
    if choices_table:
        lines += ["", "| `[design]` key | value | source | origin |", "|---|---|---|---|"]
        lines += [f"| `{row['key'].split('] ')[1]}` | {row['value']} | {row['source']} | "
                  f"{row['choice']} |" for row in design_choices.rows()]
    return Markdown("\n".join(lines))


def assumed_text(constants) -> str:
    """The line that names the rig constants ``rig.toml`` marks as assumed (empty if none)."""
    from fes.params import assumed_keys

    if not constants.assumed:
        return ""
    return ("**Assumed, not measured:** " + ", ".join(f"`{key}`" for key in assumed_keys(constants))
            + " (marked `assumed = true` in `rig.toml`); every result on this page that uses "
              "them rests on these guesses.")


def assumptions_note(constants):
    """:func:`assumed_text` as Markdown for a page; ``None``, so no output at all, when no
    constant is assumed (an empty ``Markdown`` prints as its object repr, ``<IPython.core.
    display.Markdown object>``, on the site and in the PDF)."""
    from IPython.display import Markdown

    text = assumed_text(constants)
    return Markdown(text) if text else None
