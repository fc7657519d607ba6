"""numpydoc sections on every public function, checked as python-control's docstrings_test does.

A public function or method (no leading underscore) that takes arguments documents each of them
under ``Parameters``; one that returns a value has ``Returns`` (or ``Yields``); one whose own body
raises has ``Raises``. Properties are attributes and are left out, as are the arguments ``self``
and ``cls``.

``tests/docstrings_pending.txt`` lists the functions written before this rule that still lack a
section: a function not in it must comply, and one in it that complies must leave it (the list
only shrinks). Write the sections from what the code does, with the thesis equation it implements.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import fes

PACKAGE = Path(fes.__file__).resolve().parent
PENDING_FILE = Path(__file__).with_name("docstrings_pending.txt")
SECTION = re.compile(r"^[ \t]*(Parameters|Returns|Yields|Raises|Attributes|Examples|Notes|"
                     r"See Also|References|Other Parameters|Warnings)[ \t]*\n[ \t]*-{3,}[ \t]*$",
                     re.M)
ENTRY = re.compile(r"^(\*{0,2}[A-Za-z_][\w]*(?:\s*,\s*\*{0,2}[A-Za-z_][\w]*)*)\s*(?::|$)")


def sections(doc: str) -> dict[str, str]:
    """numpydoc section name to its text."""
    found = {}
    matches = list(SECTION.finditer(doc))
    for k, match in enumerate(matches):
        end = matches[k + 1].start() if k + 1 < len(matches) else len(doc)
        found[match[1]] = doc[match.end():end]
    return found


def documented_parameters(text: str) -> set[str]:
    """The names a Parameters section documents (``a, b : type`` documents both)."""
    lines = [line for line in text.splitlines() if line.strip()]
    if not lines:
        return set()
    indent = min(len(line) - len(line.lstrip()) for line in lines)
    names = set()
    for line in lines:
        if len(line) - len(line.lstrip()) == indent:
            match = ENTRY.match(line.strip())
            if match:
                names |= {name.strip().lstrip("*") for name in match[1].split(",")}
    return names


def own_nodes(function: ast.AST):
    """The nodes of a function's own body, not of the functions or classes defined in it."""
    stack = list(ast.iter_child_nodes(function))
    while stack:
        node = stack.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            continue
        yield node
        stack.extend(ast.iter_child_nodes(node))


def public_functions():
    """(qualified name, function node) of every public function and method of fes."""
    for path in sorted(PACKAGE.rglob("*.py")):
        if "__pycache__" in path.parts:
            continue
        module = ".".join(path.relative_to(PACKAGE).with_suffix("").parts)
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in tree.body:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                yield f"{module}:{node.name}", node, False
            elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
                for inner in node.body:
                    if isinstance(inner, (ast.FunctionDef, ast.AsyncFunctionDef)):
                        yield f"{module}:{node.name}.{inner.name}", inner, True


def problems(function: ast.FunctionDef, method: bool) -> list[str]:
    """What the function's docstring lacks, or [] for one without arguments or that complies."""
    if function.name.startswith("_") or any(
            (isinstance(d, ast.Name) and d.id in ("property", "cached_property"))
            or (isinstance(d, ast.Attribute) and d.attr in ("setter", "cached_property"))
            for d in function.decorator_list):
        return []
    arguments = function.args
    names = [a.arg for a in arguments.posonlyargs + arguments.args + arguments.kwonlyargs]
    if method and names and names[0] in ("self", "cls"):
        names = names[1:]
    names += [a.arg for a in (arguments.vararg, arguments.kwarg) if a is not None]
    if not names:
        return []
    found = sections(ast.get_docstring(function) or "")
    missing = []
    if "Parameters" not in found:
        missing.append("Parameters")
    else:
        undocumented = [n for n in names if n not in documented_parameters(found["Parameters"])]
        if undocumented:
            missing.append("Parameters: " + ", ".join(undocumented))
    nodes = list(own_nodes(function))
    if any(isinstance(n, ast.Return) and n.value is not None
           and not (isinstance(n.value, ast.Constant) and n.value.value is None) for n in nodes):
        if "Returns" not in found:
            missing.append("Returns")
    if any(isinstance(n, (ast.Yield, ast.YieldFrom)) for n in nodes):
        if "Yields" not in found and "Returns" not in found:
            missing.append("Yields")
    if any(isinstance(n, ast.Raise) and n.exc is not None for n in nodes):
        if "Raises" not in found:
            missing.append("Raises")
    return missing


def pending() -> set[str]:
    return {line.strip() for line in PENDING_FILE.read_text(encoding="utf-8").splitlines()
            if line.strip() and not line.startswith("#")}


def test_every_public_function_documents_its_parameters_returns_and_raises():
    listed = pending()
    failing = {name: missing for name, node, method in public_functions()
               if (missing := problems(node, method))}
    new = sorted(f"{name}: {', '.join(missing)}" for name, missing in failing.items()
                 if name not in listed)
    assert not new, "numpydoc sections missing:\n" + "\n".join(new)


def test_the_pending_list_only_shrinks():
    everything = {name for name, _, _ in public_functions()}
    listed = pending()
    done = sorted(name for name, node, method in public_functions()
                  if name in listed and not problems(node, method))
    gone = sorted(listed - everything)
    assert not done, ("documented now, remove from tests/docstrings_pending.txt:\n"
                      + "\n".join(done))
    assert not gone, "no such function, remove from tests/docstrings_pending.txt:\n" + \
        "\n".join(gone)


def test_the_checker_reads_numpydoc():
    source = '''
def f(a, b, *rest, c=1, **options):
    """Sum.

    Parameters
    ----------
    a, b : float
        Terms.
    *rest : float
        More.
    c : int, optional
        Scale.
    **options
        Ignored.

    Returns
    -------
    float
        The sum.

    Raises
    ------
    ValueError
        Never.
    """
    if a is None:
        raise ValueError("a")
    return a + b

def g(a):
    """No sections."""
    return a
'''
    tree = ast.parse(source)
    assert problems(tree.body[0], False) == []
    assert problems(tree.body[1], False) == ["Parameters", "Returns"]
