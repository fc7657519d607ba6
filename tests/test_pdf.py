"""The PDF edition: fes.pdf's tables, forms and LaTeX transforms, and tools/pdf_check.py.

The transforms are checked on the LaTeX sources of a small book built here (no TeX needed); the
check of the real PDF runs in CI after the book is built: ``python tools/pdf_check.py``.
"""

from __future__ import annotations

import importlib.util
import json
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from fes import pdf

ROOT = Path(__file__).resolve().parent.parent
PNG = (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x01\x00\x00\x00\x01\x08\x06\x00\x00"
       b"\x00\x1f\x15\xc4\x89\x00\x00\x00\rIDATx\x9cc\xf8\xcf\xc0\xf0\x1f\x00\x05\x00\x01\xff"
       b"\x89\x99=\x1d\x00\x00\x00\x00IEND\xaeB`\x82")


# --- tables from the site's HTML ---------------------------------------------------------------

def test_a_dataframes_table_is_read_cell_for_cell_with_the_index_named():
    frame = pd.DataFrame({"Kp (rad/(A s))": [748.55, 708.96], "note": ["a < b & c", ""]},
                         index=pd.Index(["joint", "linear"], name="model"))
    head, body = pdf.html_table(frame._repr_html_())
    assert head == [["model", "Kp (rad/(A s))", "note"]]
    assert body == [["joint", "748.55", "a < b & c"], ["linear", "708.96", ""]]


def test_a_stylers_table_keeps_its_formatting_and_its_hidden_index():
    frame = pd.DataFrame({"status": ["reproduced", "differs"], "ours": [0.817983, 10.3526]})
    styler = (frame.style.hide(axis="index").format({"ours": "{:.2f}"})
              .map(lambda status: "background-color: #dff0d8", subset=["status"]))
    assert pdf.html_table(styler.to_html()) == ([["status", "ours"]],
                                                [["reproduced", "0.82"], ["differs", "10.35"]])
    formatted = pd.DataFrame({"gamma": [1.5]}, index=pd.Index([1.000001], name="factor"))
    assert pdf.html_table(formatted.style.format("{:.4g}").to_html()) == (
        [["factor", "gamma"]], [["1.000001", "1.5"]])


def test_spanned_index_cells_are_laid_out_on_their_rows():
    index = pd.MultiIndex.from_tuples([("a", 1), ("a", 2), ("b", 1)], names=["x", "y"])
    head, body = pdf.html_table(pd.DataFrame({"v": [1, 2, 3]}, index=index)._repr_html_())
    assert head == [["x", "y", "v"]]
    assert body == [["a", "1", "1"], ["", "2", "2"], ["b", "1", "3"]]


def test_the_pdf_prints_a_table_where_it_would_print_an_object_repr():
    styler = pd.DataFrame({"a": [1]}).style
    output = {"text/html": styler.to_html(), "text/plain": repr(styler)}
    assert pdf.OBJECT_REPR.fullmatch(output["text/plain"])
    assert pdf.printed_form(output) == "table"
    assert pdf.printed_form({"image/png": "x", "text/html": "<table></table>"}) == "image/png"
    assert pdf.printed_form({"text/plain": "3.5"}) == "text/plain"
    assert pdf.printed_form({"text/html": "<p>no table</p>", "text/plain": "x"}) == "text/plain"


def test_the_pdfs_output_forms_are_myst_nbs_for_the_latex_builder():
    from myst_nb.core.render import base_render_priority

    latex = base_render_priority()["latex"]
    assert tuple(sorted(latex, key=latex.get)) == pdf.LATEX_PRIORITY


def test_a_table_that_fits_keeps_its_lines_and_a_wide_one_shares_the_line_out():
    spec, size, wraps = pdf.column_spec([["model", "Kp"]], [["joint", "748.55"]])
    assert (spec, size, wraps) == ("lr", r"\small", False)
    head = [["claim", "where", "quantity", "thesis", "ours", "status", "basis", "note"]]
    body = [["design.printed.closed_loop_hinf_norm", "section 4.6, after eq. 4.29",
             "H-infinity norm of the closed loop", "0.9807 ± 5e-05", "0.817983", "differs",
             "independent", "the thesis: 'the gamma value, which is H-infinity...' " * 3]]
    spec, size, wraps = pdf.column_spec(head, body)
    shares = [int(share) for share in re.findall(r"\\X\{(\d+)\}", spec)]
    assert wraps and size == r"\footnotesize" and len(shares) == 8
    assert shares[-1] == max(shares)  # the notes get the most room
    assert shares[0] >= len("closed_loop_hinf_norm") - 5  # a claim id breaks at its _ and .
    assert shares[5] >= len("differs") and shares[4] >= len("0.817983")  # no word is broken
    assert r"\raggedleft" in spec.split(r"\X")[4]  # numbers align right


# --- the LaTeX transforms on a small book ------------------------------------------------------

CONF = """
extensions = ["myst_nb", "sphinx_exercise", "fes.pdf"]
nb_execution_mode = "off"
myst_enable_extensions = ["dollarmath"]
numfig = True
math_numfig = True
numfig_secnum_depth = 0
latex_engine = "xelatex"
latex_documents = [("index", "small.tex", "Small", "Someone", "manual")]
html_theme_options = {"repository_url": "https://example.org/book"}


def setup(app):
    from fes import sphinxext

    app.connect("env-get-updated", sphinxext._number_per_chapter, priority=900)
"""
INDEX = """# Small

```{toctree}
:caption: The thesis, chapter by chapter

ch04_x
ch04_y
```
"""
SECOND_PAGE = """# 4.8 Another page

```{figure} dot.png
:name: fig-dot

A dot.
```

```{exercise}
:label: ex-one

Do it.
```

```{solution} ex-one
Done.
```

```{exercise}
:label: ex-Two

Do it again.
```
"""
STYLER_REPR = "<pandas.io.formats.style.Styler at 0x7f3c2a1b9d50>"


def _notebook() -> dict:
    styled = pd.DataFrame({"status": ["reproduced"], "ours": [0.5]}).style.hide(axis="index")

    def code(source, tags=(), outputs=()):
        return {"cell_type": "code", "execution_count": 1, "metadata": {"tags": list(tags)},
                "outputs": list(outputs), "source": source}

    cells = [
        {"cell_type": "markdown", "metadata": {},
         "source": "# 4.7 A page\n\n## Exercises\n\nSee {numref}`ex-one`, {ref}`ex-Two` and "
                   "{numref}`fig-dot`.\n\n$$ x = 1 $$ (eq-one)\n"},
        code("folded_value = compute_the_hidden_thing(42)", ["hide-input"],
             [{"output_type": "execute_result", "execution_count": 1, "metadata": {},
               "data": {"text/plain": STYLER_REPR, "text/html": styled.to_html()}}]),
        code("shown_value = walk_through_this_line(7)"),
        dict(code("design_note(choices_table=True)", ["remove-input"],
                  [{"output_type": "display_data", "metadata": {},
                    "data": {"text/markdown": "| key | value |\n|---|---|\n| `a_long_key` | 1 |",
                             "text/plain": "<IPython.core.display.Markdown object>"}}]),
             metadata={"mystnb": {"markdown_format": "gfm"}}),
    ]

    return {"nbformat": 4, "nbformat_minor": 5,
            "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3",
                                        "language": "python"}},
            "cells": [dict(cell, id=f"cell-{index}") for index, cell in enumerate(cells)]}


@pytest.fixture(scope="module")
def small_book(tmp_path_factory) -> str:
    """The LaTeX sources of a two-page book built with fes.pdf."""
    source = tmp_path_factory.mktemp("small")
    (source / "conf.py").write_text(CONF)
    (source / "index.md").write_text(INDEX)
    (source / "ch04_x.ipynb").write_text(json.dumps(_notebook()))
    (source / "ch04_y.md").write_text(SECOND_PAGE)
    (source / "dot.png").write_bytes(PNG)
    out = source / "_build"
    done = subprocess.run([sys.executable, "-m", "sphinx", "-b", "latex", "-q", str(source),
                           str(out)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return (out / "small.tex").read_text(encoding="utf-8")


@pytest.mark.slow
def test_the_latex_numbers_no_heading_and_opens_each_part_with_its_caption(small_book):
    assert r"\setcounter{secnumdepth}{-2}" in small_book
    assert r"\renewcommand{\contentsname}{Contents}\sphinxtableofcontents" in small_book
    part = small_book.index(r"\part{The thesis, chapter by chapter}")
    assert part < small_book.index(r"\chapter{4.7 A page}") < small_book.index(
        r"\chapter{4.8 Another page}")


@pytest.mark.slow
def test_figures_equations_and_exercises_carry_the_sites_chapter_numbers(small_book):
    assert r"\fesnumber{equation}{4.}{1}" in small_book
    figure = small_book.index(r"\fesnumber{figure}{4.}{1}")
    assert figure < small_book.index(r"\begin{figure}")
    assert r"\hyperref[exercise:ex-one]{Exercise 4.1}" in small_book
    assert r"\hyperref[exercise:ex-Two]{Exercise 4.2}" in small_book  # a {ref}, a capital
    assert "Solution to Exercise 4.1" in small_book
    assert not re.search(r"Exercise \\ref", small_book)


@pytest.mark.slow
def test_folded_code_is_left_out_with_a_note_and_shown_code_prints(small_book):
    assert "compute\\PYGZus{}the\\PYGZus{}hidden\\PYGZus{}thing" not in small_book
    assert "walk\\PYGZus{}through\\PYGZus{}this\\PYGZus{}line" in small_book
    assert "folds away on the site is not printed here" in small_book
    assert r"ch04\_x.ipynb" in small_book and "https://example.org/book" in small_book


@pytest.mark.slow
def test_every_output_table_prints_as_a_table_not_as_a_repr(small_book):
    assert not pdf.OBJECT_REPR.search(small_book)
    tables = re.findall(r"\\begin\{fesoutputtable\}(.*?)\\end\{fesoutputtable\}", small_book,
                        flags=re.S)
    assert len(tables) == 2
    assert "reproduced" in tables[0]  # the Styler's table, from its HTML
    assert r"a\_long\_key" in tables[1] and r"\begin{tabulary}{\linewidth}[t]{lr}" in tables[1]


# --- tools/pdf_check.py ------------------------------------------------------------------------

def load_pdf_check():
    spec = importlib.util.spec_from_file_location("pdf_check", ROOT / "tools" / "pdf_check.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


TITLE = "Ball-screw force excitation\n\n\f"
CONTENTS = ("CONTENTS\n\nThe thesis, chapter by chapter  1\n3.3 Identifying the force stage   3\n"
            "    3.3.1 Which model . . . . . . 3\n    The rig\u2019s model . . . 4\n"
            "    Exercises . . . . . . 4\n\n   i\n\f")
BODY = ("3.3 Identifying the force stage\n\nPrerequisites. Chapter 3.1.\n\n"
        "Fig. 3.1: A first figure.\n\n"
        "Fig. 3.2: A second figure.\n\n"
        "model   Kp\njoint   748.55\n\n3  3.3 Identifying the force stage\n\f")
HEADINGS = ["3.3 Identifying the force stage", "3.3.1 Which model", "Exercises",
            "The rig's model"]
FOLDED = [("ch03_identification.ipynb", "pd.DataFrame(rows).set_index(m")]


def test_the_pdf_check_passes_a_good_text_and_catches_each_fault():
    check = load_pdf_check()
    good = TITLE + CONTENTS + BODY
    assert check.text_failures(good, HEADINGS, FOLDED) == []
    assert len(check.pages(good)) == 3
    faults = {
        "two numbers": good.replace("3.3 Identifying the force stage   3",
                                    "6 3.3 Identifying the force stage   3"),
        "'Exercises' is not listed under its own title": good.replace("    Exercises",
                                                                      "    3.6 Exercises"),
        "chapter number in the running title": good.replace("3  3.3 Identifying",
                                                            "3  Chapter 6. 3.3 Identifying"),
        "object repr": good.replace("joint   748.55",
                                    "<pandas.io.formats.style.Styler at 0x7f9ce7df7190>"),
        "not numbered per chapter": good.replace("Fig. 3.2:", "Fig. 32:"),
        "expected 3.2": good.replace("Fig. 3.2:", "Fig. 3.3:"),
        "folded code is printed": good.replace("model   Kp",
                                               "pd.DataFrame(rows).set_index(model)"),
        "no contents": TITLE + BODY,
    }
    for expected, text in faults.items():
        failures = check.text_failures(text, HEADINGS, FOLDED)
        assert any(expected in failure for failure in failures), (expected, failures)


def test_the_pdf_check_reads_the_books_headings_and_folded_cells():
    check = load_pdf_check()
    headings = check.headings()
    assert "3.3 Identifying the force stage" in headings and "Exercises" in headings
    assert "4.7 Robust stability and robust performance" in headings
    folded = check.folded_lines()
    assert len(folded) >= 40
    assert {name for name, _ in folded} >= {"ch03_identification.ipynb", "ledger.ipynb"}
