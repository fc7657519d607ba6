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


BUTTONS = ('<a href="https://colab.research.google.com/github/o/r/blob/main/book/ch01_x.ipynb">c</a>'
           '<a href="https://mybinder.org/v2/gh/o/r/main?urlpath=lab/tree/book/ch01_x.ipynb">b'
           '</a><a href="../_sources/book/ch01_x.ipynb">source</a>'
           '<a class="fes-download" href="../downloads/ch01_x.ipynb">executed</a>')
EXECUTED = json.dumps({"cells": [{"cell_type": "code", "source": "1 + 1", "outputs": [
    {"output_type": "execute_result", "data": {"text/plain": "2"}}]}]})


def _site(tmp_path, chapter_body: str, ledger_body: str = "") -> Path:
    html = tmp_path / "html"
    (html / "book").mkdir(parents=True)
    (html / "downloads").mkdir()
    (html / "_sources" / "book").mkdir(parents=True)
    for name in ("ch01_x.ipynb", "ledger.ipynb"):
        (html / "downloads" / name).write_text(EXECUTED)
    for name in ("ledger.csv", "ledger.json"):
        (html / "downloads" / name).write_text("x")
    (html / "_sources" / "book" / "ch01_x.ipynb").write_text("x")
    (html / "book" / "ch01_x.html").write_text(
        f'<article>{chapter_body}<div class="cell_output docutils container">2</div></article>'
        f"{BUTTONS}")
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
                                env=types.SimpleNamespace(found_docs=set(), toctree_includes={},
                                                          config=types.SimpleNamespace(
                                                              root_doc="book/index")))
    sphinxext._write_downloads(app, rig, types.SimpleNamespace(records=lambda: []), {})
    with zipfile.ZipFile(tmp_path / "site" / "html" / "downloads" / "data-folder.zip") as bundle:
        names = bundle.namelist()
        content = b"".join(bundle.read(name) for name in names)
    assert names == [f"rig/{name}" for name in rig.published_files()]
    assert sorted(rig.published_files()) == sorted(["rig.toml", "README.md"] + [
        p.relative_to(rig_folder).as_posix() for p in rig_folder.glob("*/*.csv")])
    assert b"secret-token" not in content and b"not the lab's" not in content
    assert b"grade,name" not in content


def _notebook(*cells) -> dict:
    return {"nbformat": 4, "nbformat_minor": 5, "metadata": {},
            "cells": [{"id": f"cell-{number}", "cell_type": kind, "metadata": {}, "source": text,
                       **({"outputs": [], "execution_count": None} if kind == "code" else {})}
                      for number, (kind, text) in enumerate(cells)]}


def test_the_site_check_counts_the_downloads_outputs_and_refuses_a_stray_notebook(tmp_path):
    """The defects of issue 26 as a site had them: an executed notebook without outputs (0 of
    55 code cells in ch04_design), Jupyter Book's template notebooks in downloads/."""
    check = _site_check()
    good = '<img src="../downloads/ch01_x.ipynb" alt="A Bode plot"><div class="solution">s</div>'
    site = _site(tmp_path / "bare", good)
    assert check.static_failures(site) == []
    (site / "downloads" / "ch01_x.ipynb").write_text(json.dumps(_notebook(("code", "1 + 1"))))
    (site / "downloads" / "notebooks.ipynb").write_text(EXECUTED)
    problems = check.static_failures(site)
    assert any("downloads/ch01_x.ipynb: 0 of 1 code cells carry outputs, its page shows 1" in p
               for p in problems), problems
    assert any("downloads/notebooks.ipynb is not a notebook of the book" in p for p in problems)


def test_the_site_check_finds_a_solution_or_the_full_branch_in_the_student_edition(tmp_path):
    check = _site_check()
    body = '<img src="../downloads/ch01_x.ipynb" alt="A Bode plot">'
    site = _site(tmp_path / "student", body)
    problems = check.static_failures(site, student=True, student_branch="student")
    assert sum("opens the branch main, not the student branch student" in p
               for p in problems) == 4, problems  # Colab and Binder, on both pages
    for page in ("ch01_x.html", "ledger.html"):
        path = site / "book" / page
        path.write_text(path.read_text().replace("/blob/main/", "/blob/student/")
                        .replace("/r/main?", "/r/student?"))
    assert check.static_failures(site, student=True, student_branch="student") == []
    leaked = _notebook(("markdown", "```{solution-start} ex-1\n```\nThe answer."))
    (site / "_sources" / "book" / "ch01_x.ipynb").write_text(json.dumps(leaked))
    problems = check.static_failures(site, student=True, student_branch="student")
    assert problems == ["_sources/book/ch01_x.ipynb: the student edition offers 1 solution "
                        "marks in it"]


def _fake_app(tmp_path, docnames, execution_mode="cache"):
    """What _write_notebooks reads of Sphinx's application: the environment's documents and
    table of contents, the output folder, the executed-notebook cache."""
    import types

    source = tmp_path / "src"
    env = types.SimpleNamespace(
        found_docs=set(docnames), config=types.SimpleNamespace(root_doc="book/index"),
        toctree_includes={"book/index": [d for d in docnames if d.startswith("book/ch")]},
        doc2path=lambda docname: str(source / (f"{docname}.md" if docname.endswith("index")
                                               else f"{docname}.ipynb")))
    config = types.SimpleNamespace(nb_execution_mode=execution_mode,
                                   nb_execution_cache_path=str(tmp_path / "cache"))
    return types.SimpleNamespace(env=env, config=config,
                                 outdir=str(tmp_path / "site" / "_build" / "html"))


def test_the_downloads_are_the_executed_notebooks_of_the_table_of_contents(tmp_path, monkeypatch):
    """The executed notebook comes from the jupyter-cache the build read (myst-nb leaves the
    source, without outputs, in jupyter_execute); a notebook Sphinx found outside the table of
    contents, or one an earlier build left, is not offered."""
    import nbformat
    from jupyter_cache import get_cache
    from jupyter_cache.base import CacheBundleIn

    from fes import sphinxext

    chapter = _notebook(("markdown", "# A chapter"), ("code", "1 + 1"),
                        ("markdown", "```{exercise}\nQ\n```\n```{solution-start}\n```"),
                        ("code", "answer = 42\nanswer"),
                        ("markdown", "```{solution-end}\n```"))
    template = _notebook(("code", "print('a template')"))
    docnames = ["book/index", "book/ch01_x", "venv/lib/jupyter_book/book_template/notebooks"]
    app = _fake_app(tmp_path, docnames)
    for docname, notebook in (("book/ch01_x", chapter), (docnames[2], template)):
        path = Path(app.env.doc2path(docname))
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(notebook))
        executed = nbformat.from_dict(json.loads(json.dumps(notebook)))
        for number, cell in enumerate(c for c in executed.cells if c.cell_type == "code"):
            cell.execution_count = number + 1
            cell.outputs = [nbformat.v4.new_output("execute_result", {"text/plain": "2"},
                                                   execution_count=number + 1)]
        get_cache(app.config.nb_execution_cache_path).cache_notebook_bundle(
            CacheBundleIn(executed, str(path)), check_validity=False)
        # What myst-nb's cache mode writes: the source, without outputs.
        copy = Path(app.outdir).parent / "jupyter_execute" / f"{docname}.ipynb"
        copy.parent.mkdir(parents=True, exist_ok=True)
        copy.write_text(json.dumps(notebook))
    downloads = Path(app.outdir) / "downloads"
    downloads.mkdir(parents=True)
    (downloads / "markdown-notebooks.ipynb").write_text(json.dumps(template))  # a stale one
    sources = Path(app.outdir) / "_sources" / "book"
    sources.mkdir(parents=True)
    (sources / "ch01_x.ipynb").write_text(json.dumps(chapter))
    monkeypatch.delenv(sphinxext.EDITION_VARIABLE, raising=False)
    sphinxext._write_notebooks(app, downloads)
    assert sorted(p.name for p in downloads.iterdir()) == ["ch01_x.ipynb"]
    cells = json.loads((downloads / "ch01_x.ipynb").read_text())["cells"]
    assert [bool(c.get("outputs")) for c in cells if c["cell_type"] == "code"] == [True, True]
    # The student edition: no solution in the download, nor in the theme's source download.
    monkeypatch.setenv(sphinxext.EDITION_VARIABLE, "student")
    sphinxext._write_notebooks(app, downloads)
    for path in (downloads / "ch01_x.ipynb", sources / "ch01_x.ipynb"):
        text = path.read_text()
        assert "solution" not in text and "answer = 42" not in text and "{exercise}" in text
    code = [c for c in json.loads((downloads / "ch01_x.ipynb").read_text())["cells"]
            if c["cell_type"] == "code"]
    assert len(code) == 1 and code[0]["outputs"]


def test_the_student_editions_buttons_open_the_student_branch(monkeypatch):
    import types

    from fes import sphinxext

    site_check = _site_check()
    assert site_check.STUDENT_BRANCH == sphinxext.STUDENT_BRANCH == "student"
    config = types.SimpleNamespace(html_theme_options={"repository_branch": "main"})
    monkeypatch.setenv(sphinxext.EDITION_VARIABLE, "student")
    monkeypatch.setenv(sphinxext.STUDENT_BRANCH_VARIABLE, "student-2026")
    monkeypatch.setattr(sphinxext, "build_inputs", lambda: types.SimpleNamespace(
        stamp="0" * 64, banner_html=lambda: "banner"))
    app = types.SimpleNamespace(srcdir=str(ROOT))
    config.exclude_patterns, config.nb_execution_mode = [], "off"
    sphinxext._config_inited(app, config)
    assert config.html_theme_options["repository_branch"] == "student-2026"


def test_the_student_notebook_keeps_the_exercises_and_runs_without_the_solutions():
    """Every chapter stripped as the student edition offers it: no solution mark left, every
    exercise kept, and no code cell left that reads a name only a solution defines (a hidden
    check of a solution would stop the student's notebook with a NameError)."""
    from fes import notebook as nb

    for path in CHAPTERS:
        document = json.loads(path.read_text(encoding="utf-8"))
        stripped, removed = nb.without_solutions(document)
        text = json.dumps(stripped)
        assert removed == json.dumps(document).count("{solution-start}"), path.name
        assert "{solution" not in text, path.name
        assert text.count("{exercise}") == json.dumps(document).count("{exercise}"), path.name
        defined = set()
        for cell in stripped["cells"]:
            if cell["cell_type"] == "code":
                defined |= nb._names(nb._source(cell))[0]
        removed_code = [nb._source(c) for c in document["cells"] if c["cell_type"] == "code"
                        and not any(nb._source(c) == nb._source(k) for k in stripped["cells"])]
        only_in_solutions = set().union(*(nb._names(c)[0] for c in removed_code)) - defined
        for cell in stripped["cells"]:
            if cell["cell_type"] == "code":
                assert not nb._names(nb._source(cell))[1] & only_in_solutions, path.name


def test_the_student_branch_holds_the_sources_without_solutions(tmp_path):
    import importlib.util
    import shutil
    import subprocess
    import sys

    spec = importlib.util.spec_from_file_location("student_branch",
                                                  ROOT / "tools" / "student_branch.py")
    tool = importlib.util.module_from_spec(spec)
    sys.modules["student_branch"] = tool
    spec.loader.exec_module(tool)
    repo = tmp_path / "repo"
    (repo / "book").mkdir(parents=True)
    shutil.copy(ROOT / "book" / "ch03_model.ipynb", repo / "book")
    (repo / "README.md").write_text("readme\n")

    def git(*arguments):
        return subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@example.org",
                               *arguments], cwd=repo, check=True, capture_output=True,
                              text=True).stdout.strip()

    git("init", "-q", "-b", "main")
    git("add", ".")
    git("commit", "-q", "-m", "full")
    head = git("rev-parse", "HEAD")
    env = {"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@example.org",
           "GIT_COMMITTER_NAME": "t", "GIT_COMMITTER_EMAIL": "t@example.org"}
    import os

    old = {key: os.environ.get(key) for key in env}
    os.environ.update(env)
    try:
        commit = tool.student_commit("main", "student", cwd=repo)
    finally:
        for key, value in old.items():
            if value is None:
                os.environ.pop(key)
            else:
                os.environ[key] = value
    assert git("rev-parse", "student") == commit and git("rev-parse", "HEAD") == head
    stripped = git("show", "student:book/ch03_model.ipynb")
    assert "{solution" not in stripped and "{exercise}" in stripped
    assert git("show", "student:README.md") == "readme"
    assert git("status", "--porcelain") == ""
    assert "{solution-start}" in (repo / "book" / "ch03_model.ipynb").read_text()
