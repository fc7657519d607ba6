"""The PDF edition: what the LaTeX builder prints differently from the site.

``jupyter-book build . --builder pdflatex`` gives one book whose chapters are the site's pages.
Left to itself, Sphinx's LaTeX writer numbers it as a LaTeX book (the page "3.3 Identifying the
force stage" becomes chapter 6, its figures Fig. 1 to Fig. 57 across the book), prints every code
cell the site folds away, and prints a pandas ``Styler`` as its object repr. This extension,
loaded by :mod:`fes.sphinxext`, makes the PDF read as the site does:

* **Thesis numbering.** The pages carry the thesis's numbers in their titles ("4.7 Robust
  stability ..."), so LaTeX numbers no heading (``secnumdepth`` -2: parts, chapters and sections
  print only their titles, in the contents and in the footers alike), the table of contents is
  headed "Contents", and each part of ``_toc.yml`` opens with its caption. Figures, tables,
  equations and code blocks carry the numbers the site gives them (``Fig. 4.3``: per chapter, as
  :func:`fes.sphinxext._number_per_chapter` assigns them): each is preceded by ``\\fesnumber``,
  which sets LaTeX's counter to that number, so captions and ``\\ref`` print it. Exercises
  already print the site's numbers (sphinx-exercise reads them from the same assignment).
* **Code as on the site.** Code that a page folds away (``hide-input``, ``hide-cell``) does not
  print; a short note under the chapter's title says where it is. Code the page shows prints.
* **Every table.** An output that has no printable form but an HTML table (a pandas
  ``DataFrame`` or ``Styler``, whose text form is a fixed-width dump or an object repr) prints
  as a table, cell for cell the one the site shows (:func:`html_table`).

Nothing here changes the site: every transform runs for the LaTeX builder only.
"""

from __future__ import annotations

import math
import re
from html.parser import HTMLParser
from itertools import takewhile
from typing import Any

LATEX_PREAMBLE = r"""
% fes.pdf: the headings carry the thesis's numbers in their titles; LaTeX numbers none of them.
\setcounter{secnumdepth}{-2}
% \fesnumber{<counter>}{<prefix>}{<n>}: the next figure, table, equation or code block is
% numbered <prefix><n>, as on the site (for example \fesnumber{figure}{4.}{3}: Fig. 4.3).
\newcommand*{\fesnumber}[3]{%
  \setcounter{#1}{\numexpr#3-1\relax}%
  \expandafter\gdef\csname the#1\endcsname{#2\arabic{#1}}%
  \expandafter\gdef\csname theH#1\endcsname{#2\arabic{#1}}}
% \begin{fesoutputtable}{<size>}: an output table, in a smaller type than the text's. A long one
% that runs on to the next page says "continued from previous page", without the "Table <n>"
% that Sphinx's template puts first (output tables have no number, on the site or here).
\newenvironment{fesoutputtable}[1]{\par#1\def\tablename##1\textendash{}}{\par}
"""

COUNTERS = {"figure": "figure", "table": "table", "code-block": "literalblock",
            "displaymath": "equation"}
"""Sphinx's numbered node types and the LaTeX counters that number them in the PDF. (Exercises
are numbered by sphinx-exercise in the text itself.)"""

FOLDED_INPUT = ("input", "input+output", "all")
"""myst-nb's ``hide_mode`` values (from the tags ``hide-input`` and ``hide-cell``) under which
the site folds a cell's code away."""

LATEX_PRIORITY = ("application/pdf", "image/png", "image/jpeg", "text/latex", "text/markdown",
                  "text/plain")
"""The output forms the LaTeX builder prints, best first (myst-nb's order for it); it drops the
others, ``text/html`` among them."""

OBJECT_REPR = re.compile(r"<[\w.]+(?: object(?: at 0x[0-9a-fA-F]+)?| at 0x[0-9a-fA-F]+)>")
"""How Python prints an object that has no text form of its own
(``<pandas.io.formats.style.Styler at 0x7f...>``, ``<IPython.core.display.Markdown object>``):
text that must not reach a page."""


def printed_form(data) -> str:
    """What the PDF prints of a notebook output with these forms (mime type to content):
    ``"table"`` for an output whose best printable form would be its text but whose HTML holds a
    table (a pandas ``DataFrame`` or ``Styler``; the PDF prints that table, :func:`html_table`),
    otherwise the first form of :data:`LATEX_PRIORITY` it has ("" for none).

    Parameters
    ----------
    data : Mapping of str to Any
        An output's forms, by mime type.

    Returns
    -------
    str
        ``"table"``, a mime type, or ``""``.

    >>> printed_form({"text/plain": "<Styler at 0x1>",
    ...               "text/html": "<table><tr><td>1</td></tr></table>"})
    'table'
    >>> printed_form({"text/plain": "1.5", "text/latex": "$1.5$"})
    'text/latex'
    """
    best = next((kind for kind in LATEX_PRIORITY if kind in data), "")
    if best in ("text/plain", "") and "text/html" in data \
            and html_table(_text(data["text/html"])) is not None:
        return "table"
    return best


def _text(value) -> str:
    return "".join(value) if isinstance(value, list) else str(value)


# --- tables from the site's HTML ---------------------------------------------------------------

class _TableParser(HTMLParser):
    """The cells of the first ``<table>`` of an HTML fragment: header and body rows of
    ``(text, rowspan, colspan, is_th)``."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.head: list[list[tuple[str, int, int, bool]]] = []
        self.body: list[list[tuple[str, int, int, bool]]] = []
        self.found = False
        self._in_table = self._done = False
        self._section = "tbody"
        self._row: list | None = None
        self._cell: dict | None = None

    def handle_starttag(self, tag: str, attrs: list) -> None:
        if self._done:
            return
        if tag == "table":
            self._in_table = self.found = True
        elif not self._in_table:
            return
        elif tag in ("thead", "tbody", "tfoot"):
            self._section = "thead" if tag == "thead" else "tbody"
        elif tag == "tr":
            self._row = []
        elif tag in ("th", "td") and self._row is not None:
            spans = dict(attrs)
            self._cell = {"text": [], "th": tag == "th",
                          "rowspan": _span(spans.get("rowspan")),
                          "colspan": _span(spans.get("colspan"))}
        elif tag == "br" and self._cell is not None:
            self._cell["text"].append(" ")

    def handle_endtag(self, tag: str) -> None:
        if self._done or not self._in_table:
            return
        if tag in ("th", "td") and self._cell is not None and self._row is not None:
            text = " ".join("".join(self._cell["text"]).split())
            self._row.append((text, self._cell["rowspan"], self._cell["colspan"], self._cell["th"]))
            self._cell = None
        elif tag == "tr" and self._row is not None:
            (self.head if self._section == "thead" else self.body).append(self._row)
            self._row = None
        elif tag == "table":
            self._done = True

    def handle_data(self, data: str) -> None:
        if self._cell is not None and not self._done:
            self._cell["text"].append(data)


def _span(value: str | None) -> int:
    try:
        return max(int(value or 1), 1)
    except ValueError:
        return 1


def _grid(rows: list[list[tuple[str, int, int, bool]]]) -> list[list[str]]:
    """Rows of cells with row and column spans laid out: a spanned cell's text in its first
    position, empty strings in the others."""
    grid: list[list[str | None]] = []
    for index, row in enumerate(rows):
        while len(grid) <= index:
            grid.append([])
        column = 0
        for text, rowspan, colspan, _ in row:
            while column < len(grid[index]) and grid[index][column] is not None:
                column += 1
            for down in range(rowspan):
                while len(grid) <= index + down:
                    grid.append([])
                line = grid[index + down]
                while len(line) < column + colspan:
                    line.append(None)
                for across in range(colspan):
                    line[column + across] = text if down == 0 and across == 0 else ""
            column += colspan
    width = max((len(line) for line in grid), default=0)
    return [[cell or "" for cell in line] + [""] * (width - len(line)) for line in grid]


def html_table(html: str) -> tuple[list[list[str]], list[list[str]]] | None:
    """The header rows and body rows of the first table in ``html`` (pandas' ``DataFrame`` and
    ``Styler`` HTML), as the text of their cells; ``None`` if there is no table.

    pandas puts the index's name on a header row of its own, under the columns' names; that row
    is folded into the first, so the index column is headed by its name.

    Parameters
    ----------
    html : str
        An output's HTML.

    Returns
    -------
    (head, body) or None
        The rows of cell texts.

    >>> html_table('<table><thead><tr><th></th><th>a</th></tr><tr><th>k</th><th></th></tr>'
    ...            '</thead><tbody><tr><th>x</th><td>1.5</td></tr></tbody></table>')
    ([['k', 'a']], [['x', '1.5']])
    """
    parser = _TableParser()
    parser.feed(html)
    parser.close()
    if not parser.found or not (parser.head or parser.body):
        return None
    grid = _grid(parser.head + parser.body)
    head, body = grid[:len(parser.head)], grid[len(parser.head):]
    index_columns = next((len(list(takewhile(lambda cell: cell[3], row))) for row in parser.body),
                         0)
    if len(head) >= 2 and index_columns and not any(head[-1][index_columns:]) \
            and any(head[-1][:index_columns]):
        names = head.pop()
        head[0] = [name or cell for name, cell in zip(names, head[0])]
    return head, body


def table_node(head: list[list[str]], body: list[list[str]]):
    """A docutils table of these text cells, laid out for the LaTeX writer (:func:`laid_out`).

    Parameters
    ----------
    head, body : list of list of str
        The header rows and the body rows, as cell text.

    Returns
    -------
    docutils.nodes.Element
        The table in its container (:func:`laid_out`).
    """
    from docutils import nodes

    columns = max((len(row) for row in head + body), default=0)
    wraps = column_spec(head, body)[2]
    table = nodes.table()
    group = nodes.tgroup(cols=columns)
    table += group
    for _ in range(columns):
        group += nodes.colspec(colwidth=1)
    for part, rows in ((nodes.thead(), head), (nodes.tbody(), body)):
        if not rows:
            continue
        for cells in rows:
            row = nodes.row()
            for text in cells + [""] * (columns - len(cells)):
                entry = nodes.entry()
                entry += nodes.paragraph("", "", *(_breakable(text) if wraps else
                                                   [nodes.Text(text)]))
                row += entry
            part += row
        group += part
    return laid_out(table, head, body)


def laid_out(table, head: list[list[str]], body: list[list[str]], breakable: bool = True):
    """``table``, a docutils table of these cells, in a container that gives the LaTeX writer
    its column specification (:func:`column_spec`) and sets it in a type a size smaller than the
    text's (two sizes, for a table of more than :data:`MANY_COLUMNS` columns that wraps).

    Parameters
    ----------
    table : docutils.nodes.table
        The table.
    head, body : list of list of str
        Its header rows and body rows, as cell text.
    breakable : bool, optional
        Whether long words may break (:func:`column_spec`).

    Returns
    -------
    docutils.nodes.container
        The table between the LaTeX environment's begin and end.
    """
    from docutils import nodes
    from sphinx import addnodes

    spec, size, _ = column_spec(head, body, breakable)
    wrapper = nodes.container(classes=["fes-output-table"])
    wrapper += nodes.raw("", r"\begin{fesoutputtable}{%s}" % size, format="latex")
    wrapper += addnodes.tabular_col_spec(spec=spec)
    wrapper += table
    wrapper += nodes.raw("", r"\end{fesoutputtable}", format="latex")
    return wrapper


LINE_CHARACTERS = {r"\small": 130, r"\footnotesize": 145}
"""About how many characters of an output table's type fit on a line of the PDF."""
COLUMN_PADDING = 3
"""The space between two columns, in characters."""
MANY_COLUMNS = 6
"""A wrapping table of more columns than this is set two sizes smaller than the text."""
NUMBER = re.compile(r"[-+]?(\d[\d,]*\.?\d*|\.\d+)([eE][-+]?\d+)?( ?%)?|[-+]?(inf|nan)")
BREAK_AFTER = re.compile(r"(?<=[_/])(?=\w)|(?<=[a-z]\.)(?=[a-z])")
"""Where a long word of a cell may break: after the underscores, slashes and dots of claim ids
and file names (``design.printed.closed_loop_hinf_norm``); never inside a number."""


def column_spec(head: list[list[str]], body: list[list[str]],
                breakable: bool = True) -> tuple[str, str, bool]:
    r"""The LaTeX column specification of an output table, its type size, and whether its cells
    wrap (long words at :data:`BREAK_AFTER` when ``breakable``: the cells of
    :func:`table_node`).

    A table that fits on a line keeps each cell on one line, numbers aligned right. A wider one
    is set smaller and shares the line out among its columns: each gets at least its longest
    word (so that no word breaks), and what is left goes to the columns whose cells are longer
    than that, in proportion to the square root of how much longer (a column of long notes
    gets the most, without starving the columns of short phrases).

    Parameters
    ----------
    head, body : list of list of str
        The header rows and the body rows, as cell text.
    breakable : bool, optional
        Whether long words may break at :data:`BREAK_AFTER`.

    Returns
    -------
    spec : str
        The column specification.
    size : str
        The LaTeX size command.
    wraps : bool
        Whether the cells wrap.

    >>> column_spec([["k", "a"]], [["x", "1.5"]])
    ('lr', '\\small', False)
    >>> spec, size, wraps = column_spec([["claim", "note"]], [["a.b", "a long note " * 12]])
    >>> spec.count(r"\X"), wraps
    (2, True)
    """
    columns = max((len(row) for row in head + body), default=0)

    def cells(rows, column):
        return [row[column] for row in rows if column < len(row)]

    natural = [max((len(cell) for cell in cells(head + body, c)), default=0)
               for c in range(columns)]
    numeric = [all(NUMBER.fullmatch(cell.strip()) for cell in cells(body, c) if cell.strip())
               for c in range(columns)]
    if sum(natural) + COLUMN_PADDING * columns <= LINE_CHARACTERS[r"\small"]:
        return "".join("r" if number else "l" for number in numeric), r"\small", False
    size = r"\footnotesize" if columns > MANY_COLUMNS else r"\small"
    words = [max((len(word) for cell in cells(head + body, c)
                  for word in (BREAK_AFTER.sub(" ", cell) if breakable else cell).split()),
                 default=1)
             for c in range(columns)]
    widest = [max([len(cell) for cell in cells(body, c)] + [words[c]]) for c in range(columns)]
    room = max(LINE_CHARACTERS[size] - COLUMN_PADDING * columns - sum(words), 0)
    wanted = [math.sqrt(w - least) for w, least in zip(widest, words)]
    shares = [least + (room * want / sum(wanted) if sum(wanted) else 0)
              for least, want in zip(words, wanted)]
    shares = [max(1, round(min(share, w))) for share, w in zip(shares, widest)]
    total = sum(shares)
    align = {True: r"\raggedleft", False: r"\raggedright"}
    return "".join(r">{%s\arraybackslash}\X{%d}{%d}" % (align[number], share, total)
                   for share, number in zip(shares, numeric)), size, True


def _cells(table, part) -> list[list[str]]:
    """The text of the cells of a docutils table's header or body (``part``: ``nodes.thead``,
    ``nodes.tbody``), row by row."""
    found = next(iter(table.findall(part)), None)
    if found is None:
        return []
    from docutils import nodes

    return [[entry.astext() for entry in row.findall(nodes.entry)]
            for row in found.findall(nodes.row)]


def _breakable(text: str) -> list:
    """A cell's text with LaTeX break points after the dots, underscores and slashes of long
    words (claim ids, file names), which would otherwise run into the next column."""
    from docutils import nodes

    parts: list = []
    for piece in BREAK_AFTER.split(text):
        if parts:
            parts.append(nodes.raw("", r"\allowbreak{}", format="latex"))
        parts.append(nodes.Text(piece))
    return parts


# --- the transforms ----------------------------------------------------------------------------

def _documents(tree) -> dict[int, str]:
    """The document each node of the assembled LaTeX tree came from, by the node's ``id()``.

    Sphinx assembles the tree from one ``start_of_file`` node per document, whose children keep
    their old ``parent``, so a node's document is found from the top down, not up its parents
    (a nested document's nodes are visited last and keep its name)."""
    from docutils import nodes
    from sphinx import addnodes

    owners: dict[int, str] = {}
    for start in tree.findall(addnodes.start_of_file):
        for node in start.findall(nodes.Element):
            owners[id(node)] = start["docname"]
    return owners


def _inside(node, kind) -> bool:
    """Whether one of ``node``'s ancestors is a ``kind``."""
    while node.parent is not None:
        node = node.parent
        if isinstance(node, kind):
            return True
    return False


def _chapter_note(docname: str, repository: str):
    """The note under a chapter's title that says where its folded code is."""
    from docutils import nodes

    name = docname.split("/")[-1]
    text = (f"The code this page folds away on the site is not printed here. It is on the "
            f"chapter's web page and in its executed notebook, {name}.ipynb, which the page "
            f"offers for download")
    text += f" (source: {docname}.ipynb in {repository.rstrip('/')})." if repository else "."
    return nodes.paragraph("", "", nodes.emphasis(text=text), classes=["fes-code-note"])


def _post_transforms():
    """The LaTeX-only post-transforms (defined here so that importing :mod:`fes.pdf` does not
    import Sphinx)."""
    from docutils import nodes
    from sphinx import addnodes
    from sphinx.transforms.post_transforms import SphinxPostTransform
    from sphinx.util.texescape import escape

    class FoldedCodeLeftOut(SphinxPostTransform):
        """Drop the code of cells whose code the site folds away; note it under the title."""

        default_priority = 3
        formats = ("latex",)

        def run(self, **kwargs: Any) -> None:
            folded: set[str] = set()
            owners = _documents(self.document)
            for cell in list(self.document.findall(nodes.container)):
                if cell.get("nb_element") != "cell_code" \
                        or cell.get("hide_mode") not in FOLDED_INPUT:
                    continue
                for child in list(cell.children):
                    if child.get("nb_element") == "cell_code_source":
                        cell.remove(child)
                        folded.add(owners.get(id(cell), self.env.docname))
                if not cell.children:
                    cell.parent.remove(cell)
            repository = str((self.config.html_theme_options or {}).get("repository_url", ""))
            for start in self.document.findall(addnodes.start_of_file):
                if start["docname"] not in folded:
                    continue
                section = next((c for c in start.children if isinstance(c, nodes.section)), None)
                if section is not None and section.children \
                        and isinstance(section[0], nodes.title):
                    section.insert(1, _chapter_note(start["docname"], repository))

    class OutputTables(SphinxPostTransform):
        """Print an output whose only printable form would be its text (a fixed-width dump, or
        a ``Styler``'s object repr) as the table its HTML form holds, and lay out the tables of
        outputs in Markdown (``fes.notebook.design_note``'s) the same way, words unbroken
        (their code cannot break). Runs before myst-nb chooses each output's form (its
        ``SelectMimeType``, priority 4)."""

        default_priority = 3
        formats = ("latex",)

        def run(self, **kwargs: Any) -> None:
            for bundle in list(self.document.findall(nodes.container)):
                if bundle.get("nb_element") != "mime_bundle":
                    continue
                forms = {child.get("mime_type"): child for child in bundle.children}
                html = ("".join(raw.astext() for raw in forms["text/html"].findall(nodes.raw))
                        if "text/html" in forms else "")
                if printed_form({**forms, "text/html": html}) == "table":
                    bundle.replace_self(table_node(*html_table(html)))
            for output in list(self.document.findall(nodes.container)):
                if output.get("nb_element") != "cell_code_output":
                    continue
                for table in list(output.findall(nodes.table)):
                    if "fes-output-table" in table.parent.get("classes", []):
                        continue
                    head, body = (_cells(table, part) for part in (nodes.thead, nodes.tbody))
                    parent, index = table.parent, table.parent.index(table)
                    parent.remove(table)
                    parent.insert(index, laid_out(table, head, body, breakable=False))

    class ThesisNumbers(SphinxPostTransform):
        """Parts from ``_toc.yml``'s captions, and the site's number on every numbered figure,
        table, equation and code block (see the module's docstring)."""

        default_priority = 900
        formats = ("latex",)

        def run(self, **kwargs: Any) -> None:
            starts = {start["docname"]: start
                      for start in self.document.findall(addnodes.start_of_file)}
            if not starts:
                return
            root = self.env.get_doctree(self.config.root_doc)
            for toctree in root.findall(addnodes.toctree):
                first = next(iter(toctree.get("includefiles", [])), None)
                if toctree.get("caption") and first in starts:
                    start = starts[first]
                    start.parent.insert(start.parent.index(start), nodes.raw(
                        "", "\\part{%s}\n" % escape(toctree["caption"]), format="latex"))
            owners = _documents(self.document)
            for node in list(self.document.findall(nodes.Element)):
                if not node.get("ids"):
                    continue
                docname = owners.get(id(node))
                numbers = self.env.toc_fignumbers.get(docname or "", {})
                for figtype, counter in COUNTERS.items():
                    number = numbers.get(figtype, {}).get(node["ids"][0])
                    if number:
                        prefix = "".join(f"{part}." for part in number[:-1])
                        node.parent.insert(node.parent.index(node), nodes.raw(
                            "", r"\fesnumber{%s}{%s}{%d}" % (counter, escape(prefix), number[-1])
                            + "\n", format="latex"))
                        break

    class ExerciseReferences(SphinxPostTransform):
        """A reference to an exercise on another page links to it and prints its number, as
        one on the same page does. Sphinx's LaTeX writer would print ``\\ref`` of a label that
        no LaTeX counter numbers ("Exercise ??"), and link a ``{ref}`` to a label that is not
        the one sphinx-exercise writes (a dead link, reading just "Exercise" where the label
        has capitals: sphinx-exercise does not number those, ``ex-B-2``)."""

        default_priority = 900
        formats = ("latex",)

        def run(self, **kwargs: Any) -> None:
            registry = getattr(self.env, "sphinx_exercise_registry", {})
            if not registry:
                return
            from sphinx_exercise.nodes import (exercise_enumerable_node,
                                               exercise_latex_number_reference)

            form = self.config.numfig_format.get("exercise", "Exercise %s")
            for reference in list(self.document.findall(nodes.reference)):
                if isinstance(reference, exercise_latex_number_reference) \
                        or _inside(reference, nodes.title):
                    continue  # in a title ("Solution to Exercise 4.2"), Sphinx links nothing
                label = reference.get("refid") or reference.get("refuri", "").rpartition("#")[2]
                entry = registry.get(label, {})
                target = entry.get("node")
                if not isinstance(target, exercise_enumerable_node):
                    continue
                text = reference.astext()
                number = self.env.toc_fignumbers.get(entry.get("docname", ""), {}).get(
                    "exercise", {}).get((target.get("ids") or [""])[0])
                if text.strip() == (form % "").strip() and number:
                    text = form % ".".join(map(str, number))
                replacement = exercise_latex_number_reference(refid=label)
                replacement += nodes.Text(text)
                reference.replace_self(replacement)

    return FoldedCodeLeftOut, OutputTables, ThesisNumbers, ExerciseReferences


TABLE_OF_CONTENTS = r"\renewcommand{\contentsname}{Contents}\sphinxtableofcontents"
"""The contents, headed "Contents" (Sphinx heads them with the first part's caption)."""


def _latex_elements(app, config) -> None:
    elements = dict(config.latex_elements or {})
    elements["preamble"] = elements.get("preamble", "") + LATEX_PREAMBLE
    elements.setdefault("tableofcontents", TABLE_OF_CONTENTS)
    config.latex_elements = elements


def setup(app) -> dict[str, Any]:
    """The Sphinx extension of the PDF edition: the LaTeX preamble and the output transforms.

    Parameters
    ----------
    app : sphinx.application.Sphinx
        The Sphinx application.

    Returns
    -------
    dict
        The extension's metadata (safe for parallel reading and writing).
    """
    app.connect("config-inited", _latex_elements)
    for transform in _post_transforms():
        app.add_post_transform(transform)
    return {"parallel_read_safe": True, "parallel_write_safe": True}

