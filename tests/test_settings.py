"""One place for the environment: fes.settings declares every variable, README.md shows them."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import fes
from fes import settings

PACKAGE = Path(fes.__file__).resolve().parent
README = PACKAGE.parent / "README.md"
NAME = re.compile(r"FES_[A-Z_]+")


def sources() -> dict[str, ast.Module]:
    return {path.relative_to(PACKAGE).as_posix(): ast.parse(path.read_text(encoding="utf-8"))
            for path in PACKAGE.rglob("*.py") if "__pycache__" not in path.parts}


def test_the_readme_table_is_the_settings_module():
    block = settings.README_BLOCK.search(README.read_text(encoding="utf-8"))
    assert block, "README.md has no <!-- settings:start --> block"
    assert block[2] == settings.readme_table(), "rewrite it: python -m fes.settings --readme"


def test_every_variable_named_in_the_code_is_declared():
    declared = {s.name for s in settings.SETTINGS}
    named = {node.value for tree in sources().values() for node in ast.walk(tree)
             if isinstance(node, ast.Constant) and isinstance(node.value, str)
             and NAME.fullmatch(node.value)}
    assert named <= declared, f"not in fes.settings: {sorted(named - declared)}"
    assert len(declared) == len(settings.SETTINGS)


def test_only_the_settings_module_touches_the_environment():
    """``fes/__init__`` sets the BLAS thread variables (not fes's own); everything else reads and
    writes through :mod:`fes.settings`."""
    touching = sorted(name for name, tree in sources().items()
                      if name not in ("settings.py", "__init__.py")
                      for node in ast.walk(tree)
                      if (isinstance(node, ast.Attribute) and node.attr in ("environ", "getenv",
                                                                          "putenv")))
    assert not touching, f"read the environment through fes.settings: {touching}"


@pytest.mark.parametrize("setting", settings.SETTINGS, ids=lambda s: s.name)
def test_read_strips_and_unset_is_empty(setting, monkeypatch):
    monkeypatch.delenv(setting.name, raising=False)
    assert settings.read(setting) == ""
    monkeypatch.setenv(setting.name, "  value \n")
    assert settings.read(setting) == "value"


def test_export_keeps_a_users_choice_unless_told_to_replace(monkeypatch):
    monkeypatch.setenv(settings.CHECKS.name, "raise")
    settings.export(settings.CHECKS, "warn", replace=False)
    assert settings.read(settings.CHECKS) == "raise"
    settings.export(settings.CHECKS, "warn")
    assert settings.read(settings.CHECKS) == "warn"
