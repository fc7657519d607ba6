"""A Sphinx extension that makes the book a function of its inputs, and builds it in parallel.

A notebook's output depends on more than its code cells: on the data folder (``FES_DATA``, every
file in it), on the ``fes`` sources and on the numerical libraries. Sphinx re-reads only the
sources that changed, and jupyter-cache keys on code cells only, so on their own they would serve
pages of other inputs. This extension, loaded from ``_config.yml``:

* computes the **inputs stamp** when the configuration is read: SHA-256 over the data folder's
  path and content digest, the ``fes`` source digest and the library versions
  (:func:`build_inputs`). It becomes the config value ``fes_inputs_stamp`` (which Sphinx compares
  with the last build's: another stamp re-reads every document) and picks the executed-notebook
  cache, ``<fes cache>/notebooks/<stamp>``, that myst-nb's ``cache`` mode reads. With nothing
  changed, nothing is re-read and nothing executes; with other inputs, every notebook executes
  afresh; with inputs seen before (switching back), their executed notebooks are reused;
* executes the notebooks that need it **in parallel**, one kernel per core, longest first, before
  Sphinx reads them (``env-before-read-docs``); Jupyter Book 1 reads and executes one notebook at
  a time. A notebook that fails is left to myst-nb, which executes it again and reports the error
  as usual (and fails the build with ``nb_execution_raise_on_error``);
* shows on **every page** a banner with the data folder's name, its short fingerprint, whether it
  is synthetic or the thesis reference, and the ``fes`` version and commit;
* writes ``ledger.json`` beside the HTML output (``_build/ledger.json``): the ledger of the data
  folder the pages show, for ``tools/readme_ledger.py``; and the site's downloads
  (:data:`DOWNLOADS_FOLDER`), among them every notebook of the table of contents as executed,
  outputs included, from the executed-notebook cache;
* builds the **student edition** (:data:`EDITION_VARIABLE`): no solution on its pages, in its
  notebook downloads or in the theme's source downloads (:func:`fes.notebook.without_solutions`),
  and its launch and source buttons open the student branch (:data:`STUDENT_BRANCH_VARIABLE`);
* loads :mod:`fes.pdf`, which makes the PDF edition (``--builder pdflatex``) number, fold and
  print tables as the site does.

With ``FES_CACHE=off`` nothing is cached: the notebooks that are read execute one by one, as
myst-nb's ``force`` mode does.

Config values: ``fes_execution_jobs`` (kernels at once; 0, the default, means one more than the
cores, so that a kernel starting up or waiting for a stage another one computes leaves no core
idle; ``FES_JOBS`` overrides it), ``fes_notebook_caches_kept`` (executed-notebook caches kept,
newest first; default 6), ``fes_execution_first`` (docnames the kernels start with, before the
longest-first order of :func:`execution_order`). The kernels inherit the one BLAS thread per process that importing
``fes`` sets (see :mod:`fes`): the kernels are the parallelism, and BLAS threads spinning on small
matrices would only take cores from the other kernels (measured here: a build on 2 cores took
35 s instead of 55 s).
"""

from __future__ import annotations

import hashlib
import html
import json
import os
import re
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping

from fes import __version__, cache, settings
from fes.book import notebook
from fes.folder import data

NOTEBOOKS_FOLDER = "notebooks"
DURATIONS_FILE = "durations.json"


@dataclass(frozen=True)
class BuildInputs:
    """What a build's pages are a function of, besides the book's own sources."""

    data_directory: Path
    data_name: str
    fingerprint: str
    content_digest: str
    synthetic: bool
    reference: bool
    fes_version: str
    fes_commit: str
    fes_sources: str
    libraries: dict

    @property
    def stamp(self) -> str:
        """SHA-256 over everything that decides what the notebooks compute and show."""
        document = {"data": str(self.data_directory), "content": self.content_digest,
                    "fes": self.fes_sources, "libraries": self.libraries}
        return hashlib.sha256(json.dumps(document, sort_keys=True).encode()).hexdigest()

    def banner_html(self) -> str:
        """The line every page shows."""
        kind = ("synthetic, the thesis reference data" if self.reference and self.synthetic
                else "the thesis reference data" if self.reference
                else "synthetic, not the thesis reference" if self.synthetic
                else "measured, not the thesis reference")
        code = '<code style="color: inherit; background: none; border: none">{}</code>'
        return (f'<span class="fes-inputs">Built from the data folder '
                f'{code.format(html.escape(self.data_directory.name))} '
                f'(&ldquo;{html.escape(self.data_name)}&rdquo;, fingerprint '
                f'{code.format(self.fingerprint[:12])}; {kind}) with fes '
                f'{html.escape(self.fes_version)} ({html.escape(self.fes_commit)}).</span>')


def git_commit(root: Path = cache.REPOSITORY_ROOT) -> str:
    """The repository's commit, with a note when the ``fes`` sources differ from it.

    Parameters
    ----------
    root : pathlib.Path, optional
        The checkout git is asked about; by default :data:`fes.cache.REPOSITORY_ROOT`.

    Returns
    -------
    str
        ``"commit <12 hex digits>"``, followed by the ``fes`` source digest when ``git status``
        shows local changes under ``fes``; ``"sources <digest>, not a git checkout"`` when git
        cannot be run or fails there.
    """
    try:
        commit = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=root,
                                capture_output=True, text=True, check=True,
                                timeout=10).stdout.strip()
        changed = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--",
                                  "fes"], cwd=root, capture_output=True, text=True, check=True,
                                 timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return f"sources {cache.source_digest()[:12]}, not a git checkout"
    return f"commit {commit}" + (f", with local changes to fes (sources "
                                 f"{cache.source_digest()[:12]})" if changed else "")


def build_inputs() -> BuildInputs:
    """The inputs of a build: the data folder of ``FES_DATA`` (validated), ``fes``, libraries.

    A relative ``FES_DATA`` is made absolute here, as the build's working directory reads it
    (:func:`fes.data.resolve_data_dir`), so that the kernels, which run in ``book/``, read the
    same folder.
    """
    if settings.read(settings.DATA):
        settings.export(settings.DATA, str(data.resolve_data_dir()))
    rig = data.load()
    return BuildInputs(rig.directory, rig.constants.name, rig.fingerprint, rig.content_digest,
                       rig.synthetic, rig.is_reference, __version__, git_commit(),
                       cache.source_digest(), cache.library_versions())


# --- the events --------------------------------------------------------------------------------

EDITION_VARIABLE = settings.EDITION.name
"""``FES_EDITION=student`` builds the student edition: the same book without the exercises'
solutions (``FES_EDITION=student jupyter-book build . --path-output _build/student``)."""


STUDENT_BRANCH_VARIABLE = settings.STUDENT_BRANCH.name
"""The branch (or tag) the student edition's launch and source buttons open: the book's sources
without solutions, made from the full branch by ``python tools/student_branch.py`` (README,
"Editions and downloads"). Default: :data:`STUDENT_BRANCH`."""
STUDENT_BRANCH = "student"


def student_branch() -> str:
    """The branch the student edition's buttons open (:data:`STUDENT_BRANCH_VARIABLE`)."""
    return settings.read(settings.STUDENT_BRANCH) or STUDENT_BRANCH


def student_edition() -> bool:
    """Whether this build is the student edition (:data:`EDITION_VARIABLE`)."""
    value = settings.read(settings.EDITION).lower()
    if value not in ("", "full", "student"):
        from sphinx.errors import ConfigError

        raise ConfigError(f"fes: {EDITION_VARIABLE}={value!r}: expected 'student' or 'full'")
    return value == "student"


def _remove_solutions(app, doctree) -> None:
    """In the student edition, drop every solution from a page, with everything between its
    ``solution-start`` and ``solution-end`` (the code cells and their outputs included).

    sphinx-exercise's own ``hide_solutions`` handles only the plain ``solution`` directive, not
    the gated pair the book uses; this runs after its transform has merged each pair into one
    solution node (``doctree-read``)."""
    if not student_edition():
        return
    from sphinx_exercise.nodes import solution_node

    for node in list(doctree.findall(solution_node)):
        node.parent.remove(node)


FAILED_CHECK_HTML = re.compile(re.escape(notebook.FAILURE_MARK) + r"([^<\n]+)")
FAILED_CHECK_TEXT = re.compile(re.escape(notebook.FAILURE_MARK) + r"([^\n]+)")


def failed_checks(doctree) -> list[str]:
    """The lines of the failed-check boxes on a page (:class:`fes.notebook.CheckFailures`), from
    its HTML or plain-text outputs.

    Parameters
    ----------
    doctree : docutils.nodes.document
        The page as Sphinx read it.

    Returns
    -------
    list of str
        Each failed check's line, once, in the order of the page.

    >>> from docutils import nodes
    >>> page = nodes.section("", nodes.raw("", "<li>fes check failed: x &lt; 1</li>", format="html"),
    ...                      nodes.literal_block("", "fes check failed: y < 2"))
    >>> failed_checks(page)
    ['x < 1', 'y < 2']
    """
    from docutils import nodes

    found = []
    for node in doctree.findall(lambda n: isinstance(n, (nodes.raw, nodes.literal_block))):
        pattern = FAILED_CHECK_HTML if isinstance(node, nodes.raw) else FAILED_CHECK_TEXT
        found += [html.unescape(line).strip() for line in pattern.findall(node.astext())]
    return list(dict.fromkeys(found))


def _report_failed_checks(app, doctree) -> None:
    """One Sphinx warning per failed check of a page: the reader's build goes on and shows the
    page with its warning box; ``-W`` and the tests turn the warnings into failures. The page is
    remembered (``env.fes_failed_checks``) and read again by every later build
    (:func:`_outdated_with_failed_checks`), so that a strict build after a reader's build, which
    would otherwise read nothing, warns again."""
    from sphinx.util import logging

    logger = logging.getLogger(__name__)
    docname = app.env.docname
    lines = failed_checks(doctree)
    failures = _failures(app.env)
    if lines:
        failures[docname] = lines
    else:
        failures.pop(docname, None)
    for line in lines:
        logger.warning(f"fes: a check failed: {line}", location=docname, type="fes",
                       subtype="check")


def _failures(env) -> dict[str, list[str]]:
    if not hasattr(env, "fes_failed_checks"):
        env.fes_failed_checks = {}
    return env.fes_failed_checks


def _outdated_with_failed_checks(app, env, added, changed, removed) -> list[str]:
    """The pages whose checks failed in an earlier build: read again, so they warn again."""
    return [docname for docname in _failures(env) if docname in env.found_docs]


def _purge_failed_checks(app, env, docname: str) -> None:
    _failures(env).pop(docname, None)


def _merge_failed_checks(app, env, docnames, other) -> None:
    theirs = _failures(other)
    _failures(env).update({name: theirs[name] for name in docnames if name in theirs})


def _alt_text(app, doctree) -> None:
    """Give every image of a page a text alternative: its figure's caption, or for an image
    without one, the title of the section it sits in. myst-nb's default alt text is the image's
    file name, which says nothing to a reader who cannot see it."""
    from docutils import nodes

    for image in doctree.findall(nodes.image):
        alt = str(image.get("alt", "")).strip()
        if alt and not alt.lower().endswith((".png", ".jpg", ".svg")) and "/" not in alt:
            continue
        figure = image.parent if isinstance(image.parent, nodes.figure) else None
        caption = next(iter(figure.findall(nodes.caption)), None) if figure is not None else None
        if caption is not None:
            image["alt"] = caption.astext()
            continue
        section = image.parent
        while section is not None and not isinstance(section, nodes.section):
            section = section.parent
        title = (next(iter(section.findall(nodes.title)), None) if section is not None else None)
        image["alt"] = (f"Figure of the section {title.astext()}" if title is not None
                        else "Figure")


REPOSITORY_VARIABLE = settings.REPOSITORY_URL.name
"""The repository the site links to (its repository, issue and launch buttons); the CI workflow
sets it from the repository it runs in, so a fork publishes its own site without editing a file.
Default: ``_config.yml``'s ``repository.url``."""
BRANCH_VARIABLE = settings.REPOSITORY_BRANCH.name
"""The branch or tag the launch and source buttons open (a release build sets its tag)."""
HUB_VARIABLE = settings.JUPYTERHUB_URL.name
"""A lab's own JupyterHub for the launch buttons (empty: none)."""


def _publishing_options(options: dict) -> None:
    """Point the theme's repository and launch buttons at :data:`REPOSITORY_VARIABLE` and
    :data:`HUB_VARIABLE` where they are set."""
    repository = settings.read(settings.REPOSITORY_URL)
    if repository:
        options["repository_url"] = repository
    branch = settings.read(settings.REPOSITORY_BRANCH)
    if branch:
        options["repository_branch"] = branch
    hub = settings.read(settings.JUPYTERHUB_URL)
    if hub:
        launch = dict(options.get("launch_buttons") or {})
        launch["jupyterhub_url"] = hub
        options["launch_buttons"] = launch


def virtual_environments(source: Path) -> list[str]:
    """The folders of the book's source tree that hold a Python virtual environment (a
    ``pyvenv.cfg``), to the depth of two: Sphinx must not read their files as pages, whatever
    they are called (``.venv``, ``venv`` and ``env`` are excluded in ``_config.yml`` too).

    Parameters
    ----------
    source
        The book's source folder.

    Returns
    -------
    list of str
        Their paths relative to ``source``, with ``/`` separators.
    """
    found = []
    for marker in sorted([*source.glob("*/pyvenv.cfg"), *source.glob("*/*/pyvenv.cfg")]):
        found.append(marker.parent.relative_to(source).as_posix())
    return found


def _config_inited(app, config) -> None:
    from sphinx.errors import ConfigError

    for folder in virtual_environments(Path(app.srcdir)):
        config.exclude_patterns = [*config.exclude_patterns, folder, f"{folder}/**"]

    try:
        inputs = build_inputs()
    except data.RigDataError as error:
        raise ConfigError(f"fes: the data folder cannot be used: {error}") from None
    app.fes_inputs = inputs
    config.fes_inputs_stamp = inputs.stamp
    # A failed hidden check shows on its page and becomes a warning here (_report_failed_checks),
    # instead of stopping the reader's build; -W makes the warnings errors.
    settings.export(settings.CHECKS, "warn", replace=False)
    if not cache.enabled():
        # FES_CACHE=off: nothing is kept, so every notebook that is read executes, one by one.
        config.nb_execution_mode = "force"
    if config.nb_execution_mode == "cache":
        notebooks = cache.cache_dir() / NOTEBOOKS_FOLDER
        folder = notebooks / inputs.stamp[:20]
        folder.mkdir(parents=True, exist_ok=True)
        os.utime(folder)
        _prune(notebooks, keep=max(int(config.fes_notebook_caches_kept), 1))
        config.nb_execution_cache_path = str(folder)
    options = dict(config.html_theme_options or {})
    options["announcement"] = inputs.banner_html()
    _publishing_options(options)
    if student_edition():
        options["announcement"] += (" &middot; <strong>student edition</strong>: exercises "
                                    "without their solutions")
        # Colab, Binder and the source button open the branch without solutions, never the
        # full sources; the notebooks the site itself offers are stripped (_write_downloads).
        options["repository_branch"] = student_branch()
    config.html_theme_options = options


def _prune(notebooks: Path, keep: int) -> None:
    """Delete all but the ``keep`` most recently used executed-notebook caches."""
    folders = sorted((p for p in notebooks.iterdir() if p.is_dir()),
                     key=lambda p: p.stat().st_mtime, reverse=True)
    for old in folders[keep:]:
        shutil.rmtree(old, ignore_errors=True)


def _jobs(config) -> int:
    chosen = settings.read(settings.JOBS) or config.fes_execution_jobs
    jobs = int(chosen or 0)
    return jobs if jobs > 0 else (os.cpu_count() or 1) + 1


def _env_before_read_docs(app, env, docnames: list[str]) -> None:
    """Execute, in parallel, the notebooks to be read that the cache does not hold yet."""
    if app.config.nb_execution_mode != "cache":
        return
    import nbformat
    from jupyter_cache import get_cache

    store = get_cache(app.config.nb_execution_cache_path)
    pending = []
    for docname in docnames:
        path = Path(env.doc2path(docname))
        if path.suffix != ".ipynb":
            continue
        notebook = nbformat.read(path, as_version=4)
        try:
            store.match_cache_notebook(notebook)
        except KeyError:
            pending.append((docname, path, notebook))
    jobs = min(_jobs(app.config), len(pending))
    if jobs < 2:
        return  # myst-nb executes them one by one as it reads them
    durations_path = Path(app.config.nb_execution_cache_path).parent / DURATIONS_FILE
    durations = _read_durations(durations_path)
    pending = execution_order(pending, durations, app.config.fes_execution_first)
    from sphinx.util import logging

    logger = logging.getLogger(__name__)
    logger.info(f"fes: executing {len(pending)} notebooks, {jobs} at a time "
                f"(inputs {app.config.fes_inputs_stamp[:12]})")
    start = time.perf_counter()

    def record(executed) -> None:
        if executed.error is None:
            from jupyter_cache.base import CacheBundleIn

            store.cache_notebook_bundle(
                CacheBundleIn(executed.notebook, str(executed.path),
                              data={"execution_seconds": executed.seconds}),
                check_validity=False, overwrite=True)
            durations[executed.docname] = executed.seconds
            logger.info(f"fes: executed {executed.docname} in {executed.seconds:.1f} s")
        else:
            last = (str(executed.error).strip().splitlines()[-1:]
                    or [type(executed.error).__name__])
            logger.warning(f"fes: {executed.docname} failed ({last[0][:200]}); myst-nb executes "
                           "it again and reports the traceback")

    # A few long-lived kernels, one per job, each running one notebook after another
    # (fes.book.kernels): a kernel's start and imports are paid once per job, not per notebook.
    from fes.book import kernels

    kernels.execute_notebooks(pending, jobs, app.config.nb_execution_timeout,
                              app.config.nb_execution_allow_errors, record)
    _write_durations(durations_path, durations)
    logger.info(f"fes: executed {len(pending)} notebooks in {time.perf_counter() - start:.1f} s")


def execution_order(pending: list, durations: Mapping[str, float], first: Iterable[str]) -> list:
    """The order the kernels take the notebooks in: ``first`` as given, then longest first.

    A notebook's time is the one the last build recorded, or without a record its size (one
    second per 2 kB). ``first`` names notebooks whose time understates their place: the ledger
    reads every stage of the pipeline, and started last it computes the longest of them (the
    lead interval's mu sweeps) alone while the other kernels are done.

    Parameters
    ----------
    pending : list of (docname, path, notebook)
        The notebooks to execute.
    durations : Mapping of str to float
        Seconds per docname, from the last build.
    first : Iterable of str
        Docnames to start before the others, in this order (``fes_execution_first``).

    Returns
    -------
    list
        ``pending`` in execution order.

    >>> from pathlib import Path
    >>> items = [(name, Path("."), None) for name in ("a", "b", "ledger")]
    >>> [name for name, _, _ in execution_order(items, {"a": 5.0, "b": 9.0, "ledger": 1.0}, ["ledger"])]
    ['ledger', 'b', 'a']
    """
    rank = {name: index for index, name in enumerate(first)}

    def estimate(item) -> float:
        docname, path = item[0], item[1]
        return durations[docname] if docname in durations else path.stat().st_size / 2e3

    return sorted(pending, key=lambda item: (rank.get(item[0], len(rank)), -estimate(item)))


def _read_durations(path: Path) -> dict[str, float]:
    try:
        return {str(k): float(v) for k, v in json.loads(path.read_text()).items()}
    except (OSError, ValueError, AttributeError):
        return {}


def _write_durations(path: Path, durations: dict[str, float]) -> None:
    temporary = path.with_suffix(f".{os.getpid()}.tmp")
    temporary.write_text(json.dumps(durations, indent=1, sort_keys=True))
    os.replace(temporary, path)


def _build_finished(app, exception) -> None:
    """Write the ledger of the pages' data folder beside the output (``_build/ledger.json``)."""
    if exception is not None or app.builder.format != "html":
        return
    from fes import pipeline
    from fes.ledger import claims

    rig = data.load()
    ledger = pipeline.ledger(rig)
    counts = ledger.counts()
    document = {"data": str(rig.directory), "reference": rig.is_reference,
                "fingerprint": rig.fingerprint, "inputs": app.config.fes_inputs_stamp,
                "counts": counts, "headline": claims.basis_headline(ledger.records()),
                "basis_counts": claims.basis_counts(ledger.records()),
                "claims": ledger.records()}
    target = Path(app.outdir).parent / "ledger.json"
    temporary = target.with_suffix(f".{os.getpid()}.tmp")
    temporary.write_text(json.dumps(document, indent=1), encoding="utf-8")
    os.replace(temporary, target)
    _write_downloads(app, rig, ledger, document)


DOWNLOADS_FOLDER = "downloads"
"""The folder of the site (``_build/html/downloads``) with the files the pages offer: the ledger
as CSV and JSON, the data folder the book was built on as a zip, and every chapter of the table
of contents as an executed notebook, outputs included (without solutions in the student
edition); a notebook an earlier build left there that is no page of the book is removed."""
LEDGER_COLUMNS = ("id", "where", "quantity", "unit", "relation", "thesis", "ours", "tolerance",
                  "status", "basis", "assumes", "interval", "note")


def _write_downloads(app, rig, ledger, document: dict) -> None:
    """Write :data:`DOWNLOADS_FOLDER` into the site."""
    import csv
    import io
    import zipfile

    folder = Path(app.outdir) / DOWNLOADS_FOLDER
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "ledger.json").write_text(json.dumps(document, indent=1), encoding="utf-8")
    table = io.StringIO()
    writer = csv.DictWriter(table, fieldnames=LEDGER_COLUMNS, extrasaction="ignore")
    writer.writeheader()
    from fes.ledger import pins

    for record in ledger.records():
        # Our values with the digits they hold on any machine (fes.pins); the JSON has both.
        interval = record["interval"]
        writer.writerow({**record, "ours": record["ours_text"], "interval": "" if interval is None
                         else f"{pins.format_pinned(record['id'], interval[0])} to "
                              f"{pins.format_pinned(record['id'], interval[1])}"})
    (folder / "ledger.csv").write_text(table.getvalue(), encoding="utf-8")
    archive = folder / "data-folder.zip"
    # Exactly the files the fingerprint covers (rig.toml and the listed logs) and the folder's
    # README.md: never a hidden file (a token, a .git/), never an unlisted one, and never the
    # target of a link out of the folder (the loader refuses those for the listed files).
    root = rig.directory.resolve()
    with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED) as bundle:
        for name in rig.published_files():
            source = (rig.directory / name).resolve()
            if source.is_relative_to(root) and source.is_file():
                bundle.write(source, Path(rig.directory.name) / name)
    from fes.bench import export as bench

    try:
        exported = bench.bench_export(rig)
    except bench.ExportRefused as refused:  # an unstable sampled loop: nothing for a bench
        from sphinx.util import logging

        logging.getLogger(__name__).warning(f"fes: no bench-export.zip: {refused}")
        exported = None
    if exported is not None:
        with tempfile.TemporaryDirectory() as scratch:
            bench.write_export(exported, Path(scratch) / "bench-export", rig.directory)
            with zipfile.ZipFile(folder / "bench-export.zip", "w",
                                 zipfile.ZIP_DEFLATED) as bundle:
                for path in sorted((Path(scratch) / "bench-export").rglob("*")):
                    if path.is_file():
                        bundle.write(path, path.relative_to(scratch))
    _write_notebooks(app, folder)


def book_notebooks(app) -> list[str]:
    """The documents of the table of contents that are notebooks, in its order: only these are
    offered for download (never another notebook Sphinx found in the tree, such as Jupyter
    Book's own templates in a virtual environment inside the checkout).

    Parameters
    ----------
    app : sphinx.application.Sphinx
        The Sphinx application; its environment holds the table of contents and the documents
        found.

    Returns
    -------
    list of str
        The notebooks' docnames, in the order of the table of contents.
    """
    return [docname for docname in _toc_order(app.env)
            if docname in app.env.found_docs
            and Path(app.env.doc2path(docname)).suffix == ".ipynb"]


def executed_notebook(app, docname: str):
    """The notebook of ``docname`` as the page shows it, outputs included: merged from the
    executed-notebook cache the build read (myst-nb's ``cache`` mode leaves the source, without
    outputs, in ``jupyter_execute``), else the copy myst-nb executed in ``jupyter_execute``.

    Parameters
    ----------
    app : sphinx.application.Sphinx
        The Sphinx application of the build (its configuration, environment and output folder).
    docname : str
        The notebook's document name.

    Returns
    -------
    nbformat.NotebookNode or None
        ``None`` if the build has no executed copy of it.
    """
    import nbformat

    source = nbformat.read(app.env.doc2path(docname), as_version=4)
    if app.config.nb_execution_mode == "cache" and app.config.nb_execution_cache_path:
        from jupyter_cache import get_cache

        try:
            return get_cache(app.config.nb_execution_cache_path).merge_match_into_notebook(
                source)[1]
        except KeyError:
            pass
    executed = Path(app.outdir).parent / "jupyter_execute" / f"{docname}.ipynb"
    return nbformat.read(executed, as_version=4) if executed.is_file() else None


def _write_notebooks(app, folder: Path) -> None:
    """Each notebook of the book into ``folder``, executed, outputs included; in the student
    edition without solutions (:func:`fes.notebook.without_solutions`), and the theme's download
    of the source (``_sources/``) replaced by the source without solutions."""
    import nbformat

    student = student_edition()
    stale = {path.name for path in folder.glob("*.ipynb")}
    for docname in book_notebooks(app):
        executed = executed_notebook(app, docname)
        name = Path(docname).name + ".ipynb"
        if executed is None:
            continue
        if student:
            executed = nbformat.from_dict(notebook.without_solutions(executed)[0])
            offered = Path(app.outdir) / "_sources" / f"{docname}.ipynb"
            if offered.is_file():
                source = nbformat.read(app.env.doc2path(docname), as_version=4)
                offered.write_text(nbformat.writes(nbformat.from_dict(
                    notebook.without_solutions(source)[0])), encoding="utf-8")
        (folder / name).write_text(nbformat.writes(executed), encoding="utf-8")
        stale.discard(name)
    for name in stale:  # a notebook of an earlier build that is no longer the book's
        (folder / name).unlink()


def _page_downloads(app, pagename: str, templatename: str, context: dict, doctree) -> None:
    """Offer on every chapter page the executed notebook (with its outputs) beside the theme's
    download of the source, and on the ledger page the ledger as CSV and JSON."""
    if app.builder.format != "html" or "body" not in context:
        return
    depth = pagename.count("/")
    prefix = "../" * depth + DOWNLOADS_FOLDER + "/"
    name = pagename.split("/")[-1]
    links = []
    if chapter_of(pagename) is not None or name == "ledger":
        links.append(f'<a class="fes-download" href="{prefix}{name}.ipynb" download>'
                     f"this page as an executed notebook, with its outputs ({name}.ipynb)</a>")
    if name == "ledger":
        links += [f'<a class="fes-download" href="{prefix}ledger.csv" download>the ledger as CSV</a>',
                  f'<a class="fes-download" href="{prefix}ledger.json" download>the ledger as JSON</a>']
    if name.startswith("appB_"):
        links.append(f'<a class="fes-download" href="{prefix}data-folder.zip" download>the data '
                     "folder this book was built on, as a zip</a>")
    if name.startswith(("appB_", "ch04_design")):
        links.append(f'<a class="fes-download" href="{prefix}bench-export.zip" download>the '
                     "export of this build's design for a real-time target (python -m fes "
                     "export), as a zip</a>")
    if links:
        context["body"] += ('<div class="fes-downloads"><p><strong>Downloads:</strong> '
                            + " &middot; ".join(links) + "</p></div>")


CHAPTER_OF_PAGE = re.compile(r"(?:^|/)(?:ch0*(?P<number>\d+)|app(?P<letter>[A-Z]))_")
"""A page's chapter from its file name: ``book/ch04_robustness`` is chapter 4, ``book/appA_...``
appendix A. Pages of no chapter (the landing page, the ledger) keep Sphinx's own numbers."""


def chapter_of(docname: str) -> str | None:
    """The chapter label of a page, or ``None``.

    Parameters
    ----------
    docname : str
        The page's document name, such as ``book/ch04_robustness``.

    Returns
    -------
    str or None
        The chapter's number (``"4"``) or appendix letter (``"B"``), from
        :data:`CHAPTER_OF_PAGE`; ``None`` for a page of no chapter.

    Examples
    --------
    >>> chapter_of("book/ch04_robustness"), chapter_of("book/appB_own_rig"), chapter_of("book/ledger")
    ('4', 'B', None)
    """
    match = CHAPTER_OF_PAGE.search(docname)
    if match is None:
        return None
    return match["number"] or match["letter"]


def _toc_order(env) -> list[str]:
    """Every document in the order the table of contents reads them, depth first."""
    order: list[str] = []

    def walk(docname: str) -> None:
        if docname in order:
            return
        order.append(docname)
        for child in env.toctree_includes.get(docname, []):
            walk(child)

    walk(env.config.root_doc)
    return order


def _number_per_chapter(app, env) -> list[str]:
    """Figures, tables, equations and exercises numbered per chapter ("Figure 4.3", "Exercise
    4.2"), counted across the pages of one chapter in the order of the table of contents.

    Sphinx numbers them across the whole book when the chapters are not numbered (they are not:
    the pages carry the thesis's section numbers in their titles). After Sphinx's own assignment
    (``env-get-updated``), each number becomes (chapter, position in the chapter)."""
    counters: dict[tuple[str, str], int] = {}
    changed = []
    for docname in _toc_order(env):
        chapter = chapter_of(docname)
        numbers = env.toc_fignumbers.get(docname)
        if chapter is None or not numbers:
            continue
        renumbered = {}
        for figtype, assigned in numbers.items():
            renumbered[figtype] = {}
            for node_id, _ in sorted(assigned.items(), key=lambda item: item[1]):
                counters[(chapter, figtype)] = counters.get((chapter, figtype), 0) + 1
                renumbered[figtype][node_id] = (chapter, counters[(chapter, figtype)])
        env.toc_fignumbers[docname] = renumbered
        changed.append(docname)
    return changed


def setup(app) -> dict[str, Any]:
    """Register the extension: its config values, its event handlers and :mod:`fes.pdf`.

    Parameters
    ----------
    app : sphinx.application.Sphinx
        The Sphinx application loading the extension.

    Returns
    -------
    dict of str to Any
        The extension's metadata: its version (``fes.__version__``) and that it is safe for
        parallel reading and writing.
    """
    app.add_config_value("fes_inputs_stamp", "", "env")
    app.add_config_value("fes_execution_jobs", 0, "")
    app.add_config_value("fes_notebook_caches_kept", 6, "")
    app.add_config_value("fes_execution_first", [], "", types=[list, tuple])
    app.connect("config-inited", _config_inited, priority=900)
    app.connect("env-before-read-docs", _env_before_read_docs)
    app.connect("build-finished", _build_finished)
    app.connect("env-get-updated", _number_per_chapter, priority=900)
    app.connect("doctree-read", _remove_solutions, priority=900)
    app.connect("doctree-read", _alt_text, priority=910)
    app.connect("doctree-read", _report_failed_checks, priority=920)
    app.connect("env-get-outdated", _outdated_with_failed_checks)
    app.connect("env-purge-doc", _purge_failed_checks)
    app.connect("env-merge-info", _merge_failed_checks)
    app.connect("html-page-context", _page_downloads)
    app.setup_extension("fes.pdf")
    return {"version": __version__, "parallel_read_safe": True, "parallel_write_safe": True}
