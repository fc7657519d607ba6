"""The package's shape: which modules import which, read from the sources.

The pipeline's data flow is one way, so the import graph of ``fes`` has no cycle, counting the
imports inside functions too (imports for type checkers only, under ``if TYPE_CHECKING:``, are
not dependencies at run time and are left out); the virtual bench sits below the pipeline, and
the lab above both.
"""

from __future__ import annotations

import ast
from pathlib import Path

import fes

PACKAGE = Path(fes.__file__).resolve().parent


def imports() -> dict[str, set[str]]:
    """Module name (without ``fes.``) to the fes modules it imports anywhere in its source."""
    graph = {}
    modules = {path.stem for path in PACKAGE.glob("*.py")} - {"__init__", "__main__"}
    for name in modules:
        tree = ast.parse((PACKAGE / f"{name}.py").read_text(encoding="utf-8"))
        type_only = {id(inner) for node in ast.walk(tree) if isinstance(node, ast.If)
                     and ast.unparse(node.test) in ("TYPE_CHECKING", "typing.TYPE_CHECKING")
                     for inner in ast.walk(node)}
        found = set()
        for node in ast.walk(tree):
            if id(node) in type_only:
                continue
            if isinstance(node, ast.ImportFrom) and node.module:
                if node.module == "fes":
                    found |= {alias.name for alias in node.names if alias.name in modules}
                elif node.module.startswith("fes."):
                    found.add(node.module.split(".")[1])
            elif isinstance(node, ast.Import):
                found |= {alias.name.split(".")[1] for alias in node.names
                          if alias.name.startswith("fes.")}
        graph[name] = found - {name}
    return graph


def test_the_import_graph_has_no_cycle():
    graph = imports()
    state: dict[str, str] = {}

    def visit(node: str, path: list[str]) -> None:
        state[node] = "open"
        for neighbour in sorted(graph[node]):
            if state.get(neighbour) == "open":
                raise AssertionError("import cycle: " + " -> ".join(path + [neighbour]))
            if neighbour not in state:
                visit(neighbour, path + [neighbour])
        state[node] = "done"

    for module in sorted(graph):
        if module not in state:
            visit(module, [module])


def test_the_virtual_bench_and_the_observer_sit_below_the_simulator_and_the_pipeline():
    graph = imports()
    assert graph["rig"] <= {"params", "signals", "plant", "simulate", "choices"}
    assert graph["choices"] <= {"weights"}
    assert "simulate" not in graph["observer"] and "observer" not in graph["simulate"]
    assert graph["plant"] <= {"params"}
    assert {"rig", "pipeline"} <= graph["lab"]


def test_reading_a_data_folder_does_not_import_python_control():
    """Loading and validating a folder, and reading a cached ledger, stay light (no control)."""
    import subprocess
    import sys

    code = ("import sys; from fes import data, claims, choices, requirements; "
            "data.load(); assert 'control' not in sys.modules, 'control imported'")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
