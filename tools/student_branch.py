"""Make the student branch: the repository's sources with every chapter's solutions removed.

The student edition's Colab, Binder and source buttons open this branch (``FES_STUDENT_BRANCH``,
default ``student``; ``fes.sphinxext``), so that a student who launches a chapter gets the
exercises without their answers. The branch is a commit whose tree is the source commit's, with
each notebook of ``book/`` replaced by :func:`fes.notebook.without_solutions` of it; its parent
is the branch's previous commit (if any) and the message names the source commit. Nothing in the
working tree or the index is touched. Usage::

    python tools/student_branch.py [--source HEAD] [--branch student]
    git push origin student        # publish it where the buttons look for it

Exits 1 if the stripped tree would still hold a solution mark.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SOLUTION_MARK = re.compile(r"\{solution(?:-start|-end)?\}")


def git(*arguments: str, cwd: Path = ROOT, input_text: str | None = None,
        env: dict | None = None) -> str:
    """The output of a git command (stripped); raises on failure."""
    return subprocess.run(["git", *arguments], cwd=cwd, input=input_text, text=True,
                          capture_output=True, check=True,
                          env={**os.environ, **(env or {})}).stdout.strip()


def student_commit(source: str = "HEAD", branch: str = "student", cwd: Path = ROOT) -> str:
    """Commit the student tree of ``source`` on ``branch`` and return the commit's id.

    Parameters
    ----------
    source
        The commit (or branch, tag) whose tree is stripped.
    branch
        The branch to move to the new commit.
    cwd
        A folder of the repository.

    Returns
    -------
    str
        The new commit's id.
    """
    sys.path.insert(0, str(ROOT))
    import nbformat

    from fes.notebook import without_solutions

    source_id = git("rev-parse", "--verify", f"{source}^{{commit}}", cwd=cwd)
    with tempfile.TemporaryDirectory() as scratch:
        index = {"GIT_INDEX_FILE": str(Path(scratch) / "index")}
        git("read-tree", source_id, cwd=cwd, env=index)
        listing = git("ls-tree", "-r", "--name-only", source_id, "--", "book", cwd=cwd)
        for name in listing.splitlines():
            if not name.endswith(".ipynb"):
                continue
            notebook = json.loads(git("show", f"{source_id}:{name}", cwd=cwd))
            text = nbformat.writes(nbformat.from_dict(without_solutions(notebook)[0])) + "\n"
            if SOLUTION_MARK.search(text):
                raise SystemExit(f"{name}: a solution mark is left after stripping")
            blob = git("hash-object", "-w", "--stdin", cwd=cwd, input_text=text)
            git("update-index", "--cacheinfo", f"100644,{blob},{name}", cwd=cwd, env=index)
        tree = git("write-tree", cwd=cwd, env=index)
    parent = subprocess.run(["git", "rev-parse", "--verify", "--quiet", f"refs/heads/{branch}"],
                            cwd=cwd, capture_output=True, text=True).stdout.strip()
    message = (f"The student edition of {source_id[:12]}: the chapters without their "
               "solutions (tools/student_branch.py)")
    commit = git("commit-tree", tree, *(["-p", parent] if parent else []), "-m", message,
                 cwd=cwd)
    git("update-ref", f"refs/heads/{branch}", commit, cwd=cwd)
    return commit


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--source", default="HEAD", help="the commit to strip (default HEAD)")
    parser.add_argument("--branch", default=os.environ.get("FES_STUDENT_BRANCH", "").strip()
                        or "student", help="the branch to write (default $FES_STUDENT_BRANCH, "
                                           "else student)")
    arguments = parser.parse_args(argv)
    commit = student_commit(arguments.source, arguments.branch)
    print(f"{arguments.branch}: {commit[:12]}, the sources of {arguments.source} without "
          f"solutions; publish it with: git push origin {arguments.branch}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
