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


def test_the_workflow_tests_like_ci_and_deploys_on_a_tag():
    import re

    workflow = yaml.safe_load((ROOT / ".github" / "workflows" / "book.yml").read_text())
    triggers = workflow[True] if True in workflow else workflow["on"]
    assert "pull_request" in triggers and "v*" in triggers["push"]["tags"]
    test_steps = " ".join(step.get("run", "") for step in workflow["jobs"]["test"]["steps"])
    for command in ("pip install -r requirements.txt", "pytest", "jupyter-book build . -W",
                    "--builder latex", "tools/site_check.py", "tools/readme_ledger.py --check"):
        assert command in test_steps, command
    deploy = workflow["jobs"]["deploy"]
    assert deploy["if"] == "startsWith(github.ref, 'refs/tags/v')" and deploy["needs"] == "test"
    deploy_steps = " ".join(step.get("run", "") for step in deploy["steps"])
    assert "FES_EDITION=student" in deploy_steps and "--builder pdflatex" in deploy_steps
    assert "github.repository" in workflow["env"]["FES_REPOSITORY_URL"]
    # Every action is pinned by a full commit SHA, its version in a comment beside it; checkout
    # keeps no credentials; the job that publishes restores no dependency cache.
    text = (ROOT / ".github" / "workflows" / "book.yml").read_text()
    uses = re.findall(r"uses: ([\w./-]+@\S+)(.*)", text)
    assert uses
    for action, comment in uses:
        assert re.fullmatch(r"[\w-]+/[\w-]+@[0-9a-f]{40}", action), action
        assert re.fullmatch(r"\s+# v\d+\.\d+\.\d+", comment), (action, comment)
    for job in workflow["jobs"].values():
        for step in job["steps"]:
            if step.get("uses", "").startswith("actions/checkout@"):
                assert step["with"]["persist-credentials"] is False
    assert all("cache" not in step.get("with", {}) for step in deploy["steps"])
    # Three processors, two Pythons; the book built on two of them.
    matrix = workflow["jobs"]["test"]["strategy"]["matrix"]
    assert set(matrix["os"]) == {"ubuntu-24.04", "ubuntu-24.04-arm", "macos-14"}
    assert set(matrix["python"]) == {"3.11", "3.13"}
    assert sum(1 for row in matrix["include"] if row.get("book")) >= 2


def _site_check():
    import importlib.util
    import sys

    spec = importlib.util.spec_from_file_location("site_check", ROOT / "tools" / "site_check.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["site_check"] = module
    spec.loader.exec_module(module)
    return module


BUTTONS = ('<a href="https://colab.research.google.com/x">c</a><a href="https://mybinder.org/x">b'
           '</a><a href="../_sources/book/ch01_x.ipynb">source</a>'
           '<a class="fes-download" href="../downloads/ch01_x.ipynb">executed</a>')


def _site(tmp_path, chapter_body: str, ledger_body: str = "") -> Path:
    html = tmp_path / "html"
    (html / "book").mkdir(parents=True)
    (html / "downloads").mkdir()
    (html / "_sources" / "book").mkdir(parents=True)
    for name in ("ch01_x.ipynb", "ledger.csv", "ledger.json", "ledger.ipynb"):
        (html / "downloads" / name).write_text("x")
    (html / "_sources" / "book" / "ch01_x.ipynb").write_text("x")
    (html / "book" / "ch01_x.html").write_text(f"<article>{chapter_body}</article>{BUTTONS}")
    (html / "book" / "ledger.html").write_text(
        f'<article id="top">{ledger_body}</article>{BUTTONS}'
        '<a href="../downloads/ledger.csv">c</a><a href="../downloads/ledger.json">j</a>')
    return html


def test_the_static_site_check_passes_a_good_site_and_catches_each_fault(tmp_path):
    check = _site_check()
    good = '<img src="../downloads/ch01_x.ipynb" alt="A Bode plot"><div class="solution">s</div>'
    assert check.static_failures(_site(tmp_path / "good", good)) == []
    faults = {
        "does not resolve": '<a href="missing.html">x</a><div class="solution">s</div>',
        "anchor #nowhere": '<a href="ledger.html#nowhere">x</a><div class="solution">s</div>',
        "without alt text": '<img src="../downloads/ch01_x.ipynb" alt="img.png">'
                            '<div class="solution">s</div>',
        "no solution at all": "<p>no exercises</p>",
    }
    for index, (expected, body) in enumerate(faults.items()):
        problems = check.static_failures(_site(tmp_path / str(index), body))
        assert any(expected in problem for problem in problems), (expected, problems)
    student = _site(tmp_path / "student", good)
    assert any("student edition holds" in p for p in check.static_failures(student, student=True))
    no_buttons = _site(tmp_path / "bare", good)
    (no_buttons / "book" / "ch01_x.html").write_text("<article><p>bare</p></article>")
    assert any("no a Colab button" in p for p in check.static_failures(no_buttons))


def test_jupyterlab_is_pinned_for_the_live_panel():
    requirements = (ROOT / "requirements.txt").read_text(encoding="utf-8")
    assert any(line.startswith("jupyterlab==") for line in requirements.splitlines())
    for path in CHAPTERS:
        kernel = json.loads(path.read_text(encoding="utf-8"))["metadata"]["kernelspec"]["name"]
        assert kernel == "python3", path.name


def test_the_published_data_zip_holds_exactly_what_the_fingerprint_covers(tmp_path, rig_folder,
                                                                         monkeypatch):
    """A hidden token, a .git folder, an unlisted file and a link out of the folder stay out of
    downloads/data-folder.zip; rig.toml, the listed logs and README.md go in."""
    import types
    import zipfile

    from fes import data, export, sphinxext

    (rig_folder / ".lab-token").write_text("secret-token\n")
    (rig_folder / ".git").mkdir()
    (rig_folder / ".git" / "config").write_text("[core]\n")
    (rig_folder / "private-notes.csv").write_text("grade,name\n")
    outside = tmp_path / "outside.txt"
    outside.write_text("not the lab's to publish\n")
    (rig_folder / "link.txt").symlink_to(outside)
    rig = data.load(rig_folder)

    def refused(rig):  # the bench export is another test's; here only the data zip
        raise export.ExportRefused("not needed here")

    monkeypatch.setattr(export, "bench_export", refused)
    app = types.SimpleNamespace(outdir=str(tmp_path / "site" / "html"),
                                env=types.SimpleNamespace(found_docs=set()))
    sphinxext._write_downloads(app, rig, types.SimpleNamespace(records=lambda: []), {})
    with zipfile.ZipFile(tmp_path / "site" / "html" / "downloads" / "data-folder.zip") as bundle:
        names = bundle.namelist()
        content = b"".join(bundle.read(name) for name in names)
    assert names == [f"rig/{name}" for name in rig.published_files()]
    assert sorted(rig.published_files()) == sorted(["rig.toml", "README.md"] + [
        p.relative_to(rig_folder).as_posix() for p in rig_folder.glob("*/*.csv")])
    assert b"secret-token" not in content and b"not the lab's" not in content
    assert b"grade,name" not in content
