"""Every environment variable ``fes`` reads, in one place, each documented once.

The modules that act on a variable read it through :func:`read`, never ``os.environ`` directly,
so this table is the whole of the package's configuration by environment. README.md's table
(between ``<!-- settings:start -->`` and ``<!-- settings:end -->``) is :func:`readme_table`,
checked by ``tests/test_settings.py`` and rewritten by ``python -m fes.settings --readme``.

The BLAS thread variables (``OPENBLAS_NUM_THREADS`` and the others of
:data:`fes.BLAS_THREAD_VARIABLES`) are not ``fes``'s own: ``fes`` only sets them to 1 when they
are unset (:mod:`fes`).
"""

from __future__ import annotations

import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path


PACKAGE_DIR = Path(__file__).resolve().parent
"""The installed ``fes`` package."""
REPOSITORY_ROOT = PACKAGE_DIR.parent
"""The folder above the package: the repository's root when ``fes`` runs from a checkout."""
IN_CHECKOUT = ((REPOSITORY_ROOT / "pyproject.toml").is_file()
               and (REPOSITORY_ROOT / "data" / "rig.toml").is_file())
"""Whether ``fes`` runs from a checkout (the source tree, or an editable install of it). A
regular install has no repository around it: the reference data then come from the package
(``fes/reference_data``, the repository's ``data/`` as package data), relative paths in
``FES_DATA`` and ``FES_CACHE_DIR`` are taken from the working directory, and the stage cache
lives in the user's cache folder (:func:`user_cache_dir`)."""


def base_dir() -> Path:
    """The folder that relative paths of ``FES_DATA`` and ``FES_CACHE_DIR`` start from.

    Returns
    -------
    pathlib.Path
        The repository's root in a checkout, else the working directory.
    """
    return REPOSITORY_ROOT if IN_CHECKOUT else Path.cwd()


def user_cache_dir() -> Path:
    """The stage cache's folder outside a checkout: ``$XDG_CACHE_HOME/fes``, else
    ``~/.cache/fes``.

    Returns
    -------
    pathlib.Path
        The folder (not created here).
    """
    chosen = os.environ.get("XDG_CACHE_HOME", "").strip()
    return (Path(chosen).expanduser() if chosen else Path.home() / ".cache") / "fes"


@dataclass(frozen=True)
class Setting:
    """One environment variable: its name, what unset means, what it does, who reads it."""

    name: str
    default: str
    meaning: str
    read_by: str


DATA = Setting("FES_DATA", "the repository's `data/` (installed: the same, shipped in the package)",
               "the data folder the pipeline, the command line and the book read; a relative "
               "path is taken from the working directory where it exists there, else from the "
               "repository root", "fes.folder.data")
CACHE_DIR = Setting("FES_CACHE_DIR", "`_build/.fes-cache` of the repository (installed: "
                    "`~/.cache/fes`)", "the stage cache's folder (relative to the repository "
                    "root)", "fes.cache")
CACHE = Setting("FES_CACHE", "on",
                "`off` (or `0`, `false`, `no`) computes every stage and keeps nothing",
                "fes.cache")
RUN_ID = Setting("FES_RUN_ID", "empty",
                 "a run id written into the cache's journal with every computation, so that a "
                 "test session can count what it computed", "fes.cache")
PROGRESS = Setting("FES_PROGRESS", "on a terminal only",
                   "any value but `0` prints each stage's progress on standard error also when "
                   "it is not a terminal", "fes.cli")
CHECKS = Setting("FES_CHECKS", "`raise`",
                 "`warn` makes a notebook's failed hidden checks a warning on the page instead "
                 "of an error (a book build sets it)", "fes.book.notebook")
EDITION = Setting("FES_EDITION", "`full`",
                  "`student` builds the book without the exercises' solutions",
                  "fes.book.sphinxext")
JOBS = Setting("FES_JOBS", "cores + 1 (or `fes_execution_jobs` of `_config.yml`)",
               "how many notebooks a build executes at once", "fes.book.sphinxext")
REPOSITORY_URL = Setting("FES_REPOSITORY_URL", "`_config.yml`'s",
                         "the repository the site's buttons and launch links point at (a fork's "
                         "workflow sets its own)", "fes.book.sphinxext")
REPOSITORY_BRANCH = Setting("FES_REPOSITORY_BRANCH", "`_config.yml`'s",
                            "the branch of that repository the buttons point at",
                            "fes.book.sphinxext")
JUPYTERHUB_URL = Setting("FES_JUPYTERHUB_URL", "none",
                         "a lab's own JupyterHub for the launch buttons", "fes.book.sphinxext")

STUDENT_BRANCH = Setting("FES_STUDENT_BRANCH", "`student`",
                         "the branch the student edition's launch and source buttons open (its "
                         "notebooks without solutions, `tools/student_branch.py`)",
                         "fes.book.sphinxext")

SETTINGS: tuple[Setting, ...] = (DATA, CACHE_DIR, CACHE, RUN_ID, PROGRESS, CHECKS, EDITION, JOBS,
                                 REPOSITORY_URL, REPOSITORY_BRANCH, JUPYTERHUB_URL, STUDENT_BRANCH)
"""Every variable, in the order of the README's table."""


def read(setting: Setting) -> str:
    """The variable's value with surrounding blanks removed.

    Parameters
    ----------
    setting : Setting
        One of :data:`SETTINGS`.

    Returns
    -------
    str
        The value, stripped; the empty string when the variable is unset or blank (the
        variable's documented default then applies, chosen by the module that reads it).
    """
    return os.environ.get(setting.name, "").strip()


def export(setting: Setting, value: str, *, replace: bool = True) -> None:
    """Set the variable for this process and the processes it starts (a build's kernels).

    Parameters
    ----------
    setting : Setting
        One of :data:`SETTINGS`.
    value : str
        The value to give it.
    replace : bool, optional
        False keeps a value that is set already (the user's choice wins).
    """
    if replace:
        os.environ[setting.name] = value
    else:
        os.environ.setdefault(setting.name, value)


def readme_table() -> str:
    """The Markdown table of :data:`SETTINGS` that README.md holds.

    Returns
    -------
    str
        A header row, a rule, and one row per variable (name, default, meaning, read by), each
        line ending in a newline.
    """
    rows = ["| variable | unset | what it does | read by |", "|---|---|---|---|"]
    rows += [f"| `{s.name}` | {s.default} | {s.meaning} | `{s.read_by}` |" for s in SETTINGS]
    return "\n".join(rows) + "\n"


README_BLOCK = re.compile(r"(<!-- settings:start -->\n)(.*?)(<!-- settings:end -->)", re.S)
"""The block of README.md that :func:`readme_table` fills."""


def _main(argv: list[str]) -> int:
    readme = Path(__file__).resolve().parents[1] / "README.md"
    text = readme.read_text(encoding="utf-8")
    if not README_BLOCK.search(text):
        print(f"{readme}: no <!-- settings:start --> block", file=sys.stderr)
        return 1
    if argv == ["--readme"]:
        readme.write_text(README_BLOCK.sub(lambda m: m[1] + readme_table() + m[3], text),
                          encoding="utf-8")
        return 0
    print(readme_table(), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(_main(sys.argv[1:]))
