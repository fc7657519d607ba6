"""A page's hidden checks (fes.notebook.Checks): they raise in Jupyter, nbmake and scripts; in a
book build they show a warning box on the page and one Sphinx warning each, so that a reader's
build renders every page while ``-W`` and the tests fail."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from fes import notebook, sphinxext


def test_checks_name_every_failure_and_raise_by_default(monkeypatch):
    monkeypatch.delenv(notebook.CHECKS_VARIABLE, raising=False)
    check = notebook.Checks("demo")
    assert check.that(True, "true holds")
    assert not check.that(1 > 2, "one exceeds two")
    check.that(0 > 1, "zero exceeds one")
    with pytest.raises(AssertionError, match="demo: one exceeds two; zero exceeds one"):
        check.done()
    assert notebook.Checks("nothing failed").done() is None


def test_in_a_book_build_a_failed_check_is_a_warning_box(monkeypatch):
    monkeypatch.setenv(notebook.CHECKS_VARIABLE, "warn")
    check = notebook.Checks("demo")
    check.that(False, "x < 1")
    box = check.done()
    page = box._repr_html_()
    assert "fes-check-failure" in page and "admonition warning" in page
    assert f"{notebook.FAILURE_MARK}x &lt; 1" in page
    assert f"{notebook.FAILURE_MARK}x < 1" in repr(box)


def test_claims_out_of_line_are_checks_that_fail(monkeypatch):
    from fes import claims

    monkeypatch.setenv(notebook.CHECKS_VARIABLE, "warn")
    registry = (claims.Claim("ident.a", "eq. 1", "q", "", "1.0", "a", status="reproduced",
                             basis="independent"),)
    check = notebook.Checks("claims")
    check.claims(claims.evaluate({"a": 3.0}, False, registry))
    assert check.failures == []
    check.claims(claims.evaluate({"a": 3.0}, True, registry))
    assert check.failures and "expected reproduced, got differs" in check.failures[0]


NOTEBOOK = {
    "cells": [
        {"cell_type": "markdown", "metadata": {}, "source": ["# A page with a failing check"]},
        {"cell_type": "code", "metadata": {"tags": ["remove-input"]}, "execution_count": None,
         "outputs": [],
         "source": ["from fes.notebook import Checks\n", "check = Checks('the demo')\n",
                    "check.that(1 > 2, 'one exceeds two')\n", "check.done()"]},
        {"cell_type": "markdown", "metadata": {}, "source": ["The text after it renders."]},
    ],
    "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3",
                                "language": "python"}},
    "nbformat": 4, "nbformat_minor": 5,
}


@pytest.mark.slow
def test_a_readers_build_renders_the_page_with_the_box_and_warns(tmp_path):
    source = tmp_path / "src"
    source.mkdir()
    (source / "conf.py").write_text(
        "extensions = ['myst_nb', 'fes.sphinxext']\n"
        "html_theme = 'sphinx_book_theme'\n"
        "nb_execution_mode = 'force'\n"
        "nb_execution_raise_on_error = True\n", encoding="utf-8")
    (source / "index.ipynb").write_text(json.dumps(NOTEBOOK), encoding="utf-8")
    output = tmp_path / "out" / "html"
    done = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-q", str(source),
                           str(output)], capture_output=True, text=True, timeout=300,
                          cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "fes: a check failed: one exceeds two" in done.stderr
    page = (output / "index.html").read_text(encoding="utf-8")
    assert "fes-check-failure" in page and "one exceeds two" in page
    assert "Traceback" not in page and "AssertionError" not in page
    assert "The text after it renders." in page
    # A strict build after the reader's, with nothing changed, reads the page again and fails.
    strict = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-q", "-W",
                             str(source), str(output)], capture_output=True, text=True,
                            timeout=300, cwd=tmp_path)
    assert strict.returncode != 0 and "fes: a check failed: one exceeds two" in strict.stderr


def test_the_failed_lines_are_read_from_html_and_text_outputs():
    from docutils import nodes

    page = nodes.section("", nodes.raw("", "<li>fes check failed: a &amp; b</li>", format="html"),
                         nodes.literal_block("", "fes check failed: c < 1\nother"))
    assert sphinxext.failed_checks(page) == ["a & b", "c < 1"]


def test_a_virtual_environment_in_the_tree_is_never_read_as_pages(tmp_path):
    for name in (".venv", "my-env", "tools/venv311"):
        (tmp_path / name).mkdir(parents=True)
        (tmp_path / name / "pyvenv.cfg").write_text("home = /usr/bin\n")
    (tmp_path / "book").mkdir()
    assert sphinxext.virtual_environments(tmp_path) == [".venv", "my-env", "tools/venv311"]
