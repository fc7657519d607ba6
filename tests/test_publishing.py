"""Publishing: the setup cells of hosted kernels, the launch buttons, the workflow, the licences."""

from __future__ import annotations

import json
from pathlib import Path

import yaml

import fes
from fes import hosted

ROOT = Path(__file__).resolve().parent.parent
CHAPTERS = sorted(p for p in (ROOT / "book").glob("*.ipynb") if p.stem != "ledger")


def test_every_chapter_starts_with_the_hosted_setup_cell_of_this_release():
    assert hosted.RELEASE == f"v{fes.__version__}"
    for path in CHAPTERS:
        cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
        code = [c for c in cells if c["cell_type"] == "code"]
        first = code[0]
        assert "fes_setup" in first["metadata"].get("tags", []), path.name
        assert "remove-cell" in first["metadata"]["tags"], path.name
        assert "".join(first["source"]) == hosted.SETUP_CELL, path.name


def test_the_setup_cell_does_nothing_where_fes_is_installed(monkeypatch):
    calls = []
    monkeypatch.setattr("subprocess.run", lambda *a, **k: calls.append(a))
    exec(compile(hosted.SETUP_CELL, "setup-cell", "exec"), {})
    assert calls == []


def test_launch_buttons_and_repository_agree_with_the_hosted_setup():
    config = yaml.safe_load((ROOT / "_config.yml").read_text(encoding="utf-8"))
    assert config["repository"]["url"] == hosted.REPOSITORY
    assert config["sphinx"]["config"]["html_theme_options"]["repository_url"] == hosted.REPOSITORY
    launch = config["launch_buttons"]
    assert launch["binderhub_url"].startswith("https://") and launch["colab_url"].startswith("https://")
    assert (ROOT / "runtime.txt").read_text().strip().startswith("python-3.11")


def test_the_setup_cell_installs_this_release_on_colab(monkeypatch):
    import importlib.util
    import os
    import sys
    import types

    calls = []
    monkeypatch.setattr("subprocess.run", lambda command, **k: calls.append(command))
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None)
    monkeypatch.setitem(sys.modules, "google.colab", types.ModuleType("google.colab"))
    monkeypatch.setattr(os, "chdir", lambda path: calls.append(["chdir", path]))
    monkeypatch.setattr(sys, "path", list(sys.path))
    exec(compile(hosted.SETUP_CELL, "setup-cell", "exec"), {})
    clone, install, chdir = calls
    assert clone[:2] == ["git", "clone"] and hosted.RELEASE in clone and hosted.REPOSITORY in clone
    assert install[-2:] == ["-e", "/content/fes-book"]
    assert chdir == ["chdir", "/content/fes-book/book"]


def test_text_and_code_carry_their_licences():
    assert "MIT License" in (ROOT / "LICENSE").read_text(encoding="utf-8")
    text = (ROOT / "LICENSE-TEXT").read_text(encoding="utf-8")
    assert "Attribution 4.0 International Public License" in text and "Section 8" in text
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))
    assert set(citation["license"]) == {"MIT", "CC-BY-4.0"}
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "LICENSE-TEXT" in readme and "CC BY 4.0" in readme
