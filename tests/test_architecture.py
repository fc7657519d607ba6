"""The package's shape: which modules import which, read from the sources.

The pipeline's data flow is one way, so the import graph of ``fes`` has no cycle, counting the
imports inside functions too (imports for type checkers only, under ``if TYPE_CHECKING:``, are
not dependencies at run time and are left out). The subpackages are the layers (``fes/__init__``
lists them); a module imports only modules of its own layer or of a layer below, so the tree
shows the flow. The virtual rig sits below the pipeline, and the lab above both.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

import fes

PACKAGE = Path(fes.__file__).resolve().parent

#: The layers from the bottom up; a top-level module is named by itself, a subpackage by its name.
LAYERS = (
    ("settings",),
    ("lti",),
    ("folder",),
    ("modelling",),
    ("design",),
    ("sim",),
    ("ledger",),
    ("cache", "pipeline"),
    ("bench",),
    ("book",),
    ("cli", "__main__"),
)
RANK = {name: rank for rank, names in enumerate(LAYERS) for name in names}


def modules() -> dict[str, Path]:
    """Dotted module name (without ``fes.``) to its source file; packages by their name."""
    found = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        if "__pycache__" in parts:
            continue
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if parts:
            found[".".join(parts)] = path
    return found


def resolve(name: str, known: dict[str, Path]) -> str | None:
    """A dotted name under ``fes`` to the module it is now (old flat names through fes.MOVED)."""
    if name in fes.MOVED:
        return fes.MOVED[name].removeprefix("fes.")
    return name if name in known else None


def imports() -> dict[str, set[str]]:
    """Module name (without ``fes.``) to the fes modules it imports anywhere in its source."""
    known = modules()
    graph = {}
    for name, path in known.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        type_only = {id(inner) for node in ast.walk(tree) if isinstance(node, ast.If)
                     and ast.unparse(node.test) in ("TYPE_CHECKING", "typing.TYPE_CHECKING")
                     for inner in ast.walk(node)}
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        found = set()
        for node in ast.walk(tree):
            if id(node) in type_only:
                continue
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".") if package else []
                    base = base[:len(base) - node.level + 1]
                    module = ".".join(base + ([node.module] if node.module else []))
                elif node.module == "fes" or (node.module or "").startswith("fes."):
                    module = node.module.removeprefix("fes").removeprefix(".")
                else:
                    continue
                for alias in node.names:
                    inner = resolve(f"{module}.{alias.name}".strip("."), known)
                    target = inner or resolve(module, known)
                    if target:
                        found.add(target)
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.startswith("fes."):
                        target = resolve(alias.name.removeprefix("fes."), known)
                        if target:
                            found.add(target)
        graph[name] = found - {name}
    return graph


def layer(module: str) -> str:
    """The layer a module belongs to: its subpackage, or itself at the top level."""
    return module.partition(".")[0]


def test_every_module_has_a_layer():
    unplaced = sorted(m for m in modules() if layer(m) not in RANK)
    assert not unplaced, (f"modules in no layer: {unplaced}; move each into the subpackage of its "
                          "layer (fes/__init__.py lists them) or add it to LAYERS")


def test_a_layer_imports_only_its_own_and_the_layers_below():
    upward = sorted(f"{module} ({layer(module)}) imports {target} ({layer(target)})"
                    for module, targets in imports().items() for target in targets
                    if layer(module) in RANK and layer(target) in RANK
                    and RANK[layer(target)] > RANK[layer(module)])
    assert not upward, "imports that run up the layers:\n" + "\n".join(upward)


def test_the_import_graph_has_no_cycle():
    graph = imports()
    state: dict[str, str] = {}

    def visit(node: str, path: list[str]) -> None:
        state[node] = "open"
        for neighbour in sorted(graph.get(node, ())):
            if state.get(neighbour) == "open":
                raise AssertionError("import cycle: " + " -> ".join(path + [neighbour]))
            if neighbour not in state:
                visit(neighbour, path + [neighbour])
        state[node] = "done"

    for module in sorted(graph):
        if module not in state:
            visit(module, [module])


def test_the_stage_keys_leave_out_exactly_the_layers_above_the_pipeline():
    """fes.cache keys a stage on the sources below the front ends only; that is sound because
    no stage's layer imports them (the rule above), and complete only if it names them all."""
    from fes import cache

    above = {name for names in LAYERS[RANK["pipeline"] + 1:] for name in names}
    assert set(cache.FRONT_ENDS) == above


def test_the_lti_kernel_imports_nothing_else_of_fes():
    graph = imports()
    assert all(graph[m] <= {t for t in graph if layer(t) == "lti"} for m in graph
               if layer(m) == "lti")


def test_the_virtual_rig_and_the_observer_sit_below_the_simulator_and_the_pipeline():
    graph = imports()
    assert graph["bench.virtual_rig"] <= {"folder.params", "folder.contract", "lti.signals",
                                          "modelling.plant",
                                          "sim.simulate", "folder.choices"}
    assert graph["folder.choices"] <= {"lti.weights"}
    assert "sim.simulate" not in graph["sim.observer"]
    assert "sim.observer" not in graph["sim.simulate"]
    assert graph["modelling.plant"] <= {"folder.params"}
    assert {"bench.virtual_rig", "pipeline"} <= graph["bench.lab"]


def test_reading_a_data_folder_does_not_import_python_control():
    """Loading and validating a folder, and reading a cached ledger, stay light (no control)."""
    import subprocess
    import sys

    code = ("import sys; from fes import data, claims, choices, requirements; "
            "data.load(); assert 'control' not in sys.modules, 'control imported'")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr


# --- the old flat names -------------------------------------------------------------------------

@pytest.mark.parametrize("old", sorted(fes.MOVED))
def test_an_old_flat_name_is_the_moved_module_itself(old):
    """``from fes import claims``, ``import fes.claims`` and ``from fes.claims import x`` keep
    working for notebooks and users, and give one module object (a patch of one is a patch of
    the other), which keeps its own name and spec."""
    new = importlib.import_module(fes.MOVED[old])
    assert importlib.import_module(f"fes.{old}") is new
    assert getattr(fes, old) is new
    namespace: dict = {}
    exec(f"from fes import {old} as by_attribute", namespace)
    assert namespace["by_attribute"] is new
    assert new.__name__ == new.__spec__.name == fes.MOVED[old]


def test_no_file_shadows_an_old_flat_name():
    """A module left (or merged) at ``fes/<old name>.py`` would be imported instead of the moved
    one, and two copies of a module would drift apart."""
    assert not [old for old in fes.MOVED if (PACKAGE / f"{old}.py").exists()]


def test_from_an_old_name_import_a_name():
    from fes.claims import check
    from fes.rig import StageTruth

    from fes.bench.virtual_rig import StageTruth as moved
    from fes.ledger.claims import check as moved_check
    assert StageTruth is moved and check is moved_check


def test_an_unknown_name_is_still_an_attribute_error():
    with pytest.raises(AttributeError):
        fes.no_such_module  # noqa: B018
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("fes.no_such_module")


def test_a_class_name_means_one_thing():
    """No two classes of fes share a name (``Requirements`` and ``Verdict`` once meant two things
    each); the old names that remain are aliases of one class, kept for code written before."""
    seen: dict[str, list[str]] = {}
    for name, path in modules().items():
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            if isinstance(node, ast.ClassDef):
                seen.setdefault(node.name, []).append(name)
    assert not {n: m for n, m in seen.items() if len(m) > 1}
