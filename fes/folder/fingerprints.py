"""Fingerprints of a data folder: a SHA-256 over every file of the folder (names and contents),
which the cache keys on and every page names, and the reference fingerprint of the thesis's data.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path


from fes.folder.contract import RigDataError, display_path

REFERENCE_FILE = Path(__file__).parents[1] / "reference.json"


def folder_file_digests(root: Path) -> list[tuple[str, str]]:
    """(relative path, SHA-256 of the content) of every file below ``root``, sorted.

    Hidden files and folders (a name starting with ``.``) are left out. Line endings are
    normalised, so that a checkout with CRLF endings gives the same digests.

    Parameters
    ----------
    root : pathlib.Path
        The folder.

    Returns
    -------
    list of (str, str)
        The relative POSIX path and the hexadecimal digest of each file.

    Raises
    ------
    RigDataError
        If a file cannot be read.
    """
    digests = []
    for path in sorted(root.rglob("*")):
        relative = path.relative_to(root)
        if not path.is_file() or any(part.startswith(".") for part in relative.parts):
            continue
        try:
            digests.append((relative.as_posix(), file_digest(path)))
        except OSError as exc:
            raise RigDataError(display_path(path), f"cannot be read: {exc.strerror}",
                               expected="a data folder whose every file can be read (its "
                                        "content is part of the cache's key)") from None
    return digests


def combine_digests(digests: list[tuple[str, str]]) -> str:
    """SHA-256 over (name, digest) pairs, in their order: one digest for a set of files.

    Parameters
    ----------
    digests : list of (str, str)
        The names and digests (:func:`folder_file_digests`, or the listed logs').

    Returns
    -------
    str
        The combined digest, 64 hexadecimal digits.
    """
    combined = hashlib.sha256()
    for name, digest in digests:
        combined.update(name.encode() + b"\0")
        combined.update(digest.encode() + b"\n")
    return combined.hexdigest()


def file_digest(path: Path) -> str:
    """SHA-256 of a file's content with line endings normalised (a checkout with CRLF endings
    gives the same digest).

    Parameters
    ----------
    path : pathlib.Path
        The file.

    Returns
    -------
    str
        The digest, 64 hexadecimal digits.
    """
    return hashlib.sha256(path.read_bytes().replace(b"\r\n", b"\n")).hexdigest()


def content_digest(directory: str | os.PathLike) -> str:
    """SHA-256 over every (non-hidden) file below ``directory``, with its path.

    Part of every key of the stage cache (:mod:`fes.cache`): a change to any file of the folder,
    a log, ``rig.toml`` or a note beside them, makes every stage compute afresh.

    Parameters
    ----------
    directory : str or os.PathLike
        The folder.

    Returns
    -------
    str
        The digest, 64 hexadecimal digits.
    """
    return combine_digests(folder_file_digests(Path(directory)))


def reference_fingerprint() -> str:
    """The fingerprint of the thesis reference data shipped in the repository's ``data/``."""
    return json.loads(REFERENCE_FILE.read_text(encoding="utf-8"))["fingerprint"]

