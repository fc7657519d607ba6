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
