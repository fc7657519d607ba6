"""Check the PDF edition on its text, as a reader who prints it reads it.

Reads ``_build/latex/fes-book.pdf`` with Debian's ``pdftotext`` (poppler-utils) and checks that

* the contents number the book as the thesis does, one number per heading: every chapter and
  section is listed under its own title ("3.3 Identifying the force stage", "Exercises"), with
  no LaTeX number before it ("6 3.3 Identifying ...", "3.6 Exercises"), and no running footer
  says "Chapter 6.";
* every figure caption carries its chapter's number, counted from 1 in each chapter ("Fig. 4.1",
  "Fig. 4.2", ...; never "Fig. 32");
* no page prints an object repr (``<pandas.io.formats.style.Styler at 0x...>``);
* no code the site folds away (cells tagged ``hide-input`` or ``hide-cell``) is printed: for
  each such cell, a line of its code that no other cell and no prose has must be absent;

and prints the page count. Usage::

    python tools/pdf_check.py [--pdf _build/latex/fes-book.pdf]

Exits 1 and lists every failure if any check fails.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import yaml

from fes.pdf import OBJECT_REPR

ROOT = Path(__file__).resolve().parent.parent
FOLDED_TAGS = ("hide-input", "hide-cell")
"""The tags under which the site folds a cell's code away (as :data:`fes.pdf.FOLDED_INPUT`)."""
ROMAN_FOOTER = re.compile(r"^\s*[ivxl]+\s*$")
"""The last line of a front-matter page (the contents): its page number in roman numerals."""
CAPTION = re.compile(r"^\s*Fig\. (\S+?):", re.MULTILINE)
CHAPTER_NUMBER = re.compile(r"^(\d+|[A-Z])\.(\d+)$")
LATEX_CHAPTER_MARK = re.compile(r"\bChapter \d+\.\s")
"""LaTeX's chapter number in a page's running title ("Chapter 6. 3.3 Identifying ...")."""
DOUBLE_NUMBER = re.compile(r"^\d+(?:\.\d+)*\s+(?:\d+(?:[.-]\d+)*\.?|Appendix|[A-Z])\s")
"""A contents line whose heading has two numbers: LaTeX's, then the title's own."""
MARKUP = re.compile(r"[`$*\\{]")


def normalized(text: str) -> str:
    """``text`` with its runs of white space made single spaces and its typographic apostrophes
    plain, as in the sources."""
    return " ".join(text.replace("\u2019", "'").split())


# --- what the book holds -----------------------------------------------------------------------

def _documents(root: Path) -> list[Path]:
    """The book's sources in the order of ``_toc.yml`` (the landing page first)."""
    toc = yaml.safe_load((root / "_toc.yml").read_text(encoding="utf-8"))
    names = [toc["root"]] + [chapter["file"] for part in toc.get("parts", [])
                             for chapter in part["chapters"]]
    paths = []
    for name in names:
        for suffix in (".ipynb", ".md"):
            if (root / f"{name}{suffix}").is_file():
                paths.append(root / f"{name}{suffix}")
                break
    return paths


def _cells(path: Path) -> list[dict]:
    if path.suffix == ".md":
        return [{"cell_type": "markdown", "source": path.read_text(encoding="utf-8"),
                 "metadata": {}}]
    return json.loads(path.read_text(encoding="utf-8"))["cells"]


def _source(cell: dict) -> str:
    source = cell.get("source", "")
    return "".join(source) if isinstance(source, list) else source


def headings(root: Path = ROOT) -> list[str]:
    """The chapter and section headings (``#`` and ``##``) of every page after the landing page,
    in the book's order: the entries the contents list."""
    found = []
    for path in _documents(root)[1:]:
        for cell in _cells(path):
            if cell["cell_type"] != "markdown":
                continue
            in_fence = False
            for line in _source(cell).splitlines():
                if line.lstrip().startswith(("```", "~~~")):
                    in_fence = not in_fence
                elif not in_fence and re.match(r"#{1,2} \S", line):
                    found.append(line.lstrip("#").strip())
    return found


def folded_lines(root: Path = ROOT, length: int = 30) -> list[tuple[str, str]]:
    """For each cell whose code the site folds away, its notebook and a line of its code (its
    first ``length`` characters, white space made single) that no other cell and no prose of
    the book has: printed code would show it."""
    folded, shown = [], []
    for path in _documents(root):
        for cell in _cells(path):
            tags = cell.get("metadata", {}).get("tags", [])
            if cell["cell_type"] == "code" and any(tag in FOLDED_TAGS for tag in tags):
                folded.append((path.name, _source(cell)))
            else:
                shown.append(_source(cell))
    elsewhere = normalized("\n".join(shown + [source for _, source in folded]))
    keys = []
    for name, source in folded:
        for line in sorted(source.splitlines(), key=len, reverse=True):
            key = normalized(line)[:length]
            if len(key) == length and re.fullmatch(r"[\w .,()=\[\]+*/:<>-]+", key) \
                    and elsewhere.count(key) == 1:
                keys.append((name, key))
                break
    return keys


# --- the checks --------------------------------------------------------------------------------

def pages(text: str) -> list[str]:
    """The pages of ``pdftotext`` output (each ends with a form feed)."""
    found = text.split("\f")
    return found[:-1] if found and not found[-1].strip() else found


def contents_lines(text: str) -> list[str]:
    """The lines of the contents: the front-matter pages, those numbered in roman numerals."""
    lines = []
    for page in pages(text):
        rows = [row for row in page.splitlines() if row.strip()]
        if rows and (ROMAN_FOOTER.match(rows[-1]) or ROMAN_FOOTER.match(rows[0])):
            lines += [normalized(row) for row in rows]
    return lines


def text_failures(text: str, book_headings: list[str],
                  folded: list[tuple[str, str]]) -> list[str]:
    """Every failure of the checks of this module on the text of the PDF."""
    failures = []
    contents = contents_lines(text)
    if not contents:
        failures.append("no contents found (no page numbered in roman numerals)")
    for line in contents:
        if DOUBLE_NUMBER.match(line):
            failures.append(f"contents: a heading with two numbers: {line!r}")
    for heading in book_headings:
        prefix = normalized(MARKUP.split(heading)[0])
        if len(prefix) < 5 or not contents:
            continue
        if not any(line.startswith(prefix) for line in contents):
            numbered = [line for line in contents if prefix in line]
            failures.append(f"contents: {heading!r} is not listed under its own title"
                            + (f" (found {numbered[0]!r})" if numbered else ""))
    for number, page in enumerate(pages(text), start=1):
        footer = next((row for row in reversed(page.splitlines()) if row.strip()), "")
        for mark in LATEX_CHAPTER_MARK.findall(footer):
            failures.append(f"page {number}: LaTeX's chapter number in the running title: "
                            f"{normalized(footer)!r}")
        for found in OBJECT_REPR.findall(page):
            failures.append(f"page {number}: an object repr is printed: {found}")
    expected: dict[str, int] = {}
    for label in CAPTION.findall(text):
        match = CHAPTER_NUMBER.match(label)
        if match is None:
            failures.append(f"figure {label}: not numbered per chapter")
            continue
        chapter, index = match[1], int(match[2])
        if index != expected.get(chapter, 0) + 1:
            failures.append(f"figure {label}: expected {chapter}.{expected.get(chapter, 0) + 1}")
        expected[chapter] = index
    flat = normalized(text)
    for name, line in folded:
        if line in flat:
            failures.append(f"{name}: folded code is printed: {line!r}")
    return failures


def pdf_text(pdf: Path) -> str:
    """The text of ``pdf``, laid out as on the page (``pdftotext -layout``)."""
    if shutil.which("pdftotext") is None:
        raise SystemExit("pdftotext not found: apt-get install poppler-utils")
    return subprocess.run(["pdftotext", "-layout", str(pdf), "-"], capture_output=True,
                          text=True, check=True).stdout


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--pdf", type=Path, default=ROOT / "_build" / "latex" / "fes-book.pdf")
    arguments = parser.parse_args(argv)
    text = pdf_text(arguments.pdf)
    book_headings, folded = headings(), folded_lines()
    failures = text_failures(text, book_headings, folded)
    figures = len(CAPTION.findall(text))
    print(f"{arguments.pdf}: {len(pages(text))} pages, {figures} figures, "
          f"{len(book_headings)} headings and {len(folded)} folded cells checked")
    for failure in failures:
        print(f"  FAIL {failure}")
    print("PDF check: " + (f"{len(failures)} failures" if failures else "passed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
