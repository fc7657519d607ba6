"""A content-addressed cache on disk for the stages of :mod:`fes.pipeline`.

Every stage of the pipeline is a pure function of the data folder, its own parameters, the ``fes``
code and the numerical libraries. :func:`cached` runs a stage once for each combination of those
and keeps the result on disk, so that the notebooks of one build, the tests and the command line
share one computation.

Key
    SHA-256 over the stage's name and parameters, the data folder's content digest
    (:attr:`fes.data.DataFolder.content_digest`, every file of the folder), the digest of the ``fes``
    sources a stage can import (:func:`source_digest`, the front ends left out) and the versions of Python, numpy, scipy, python-control and
    slycot (:func:`library_versions`). A change to any of them is a miss; the folder's path is not
    part of the key, so a copy of a folder shares its entries.
Place
    ``_build/.fes-cache`` of the repository; ``FES_CACHE_DIR`` moves it, ``FES_CACHE=off``
    disables it (results are then only kept in memory for the process). It is never inside a data
    folder. ``python -m fes cache info`` shows it, ``python -m fes cache clear`` empties it.
Entries
    One ``.npz`` archive per entry: the result's arrays as ``.npy`` members and one JSON member,
    ``entry.json``, holding the result's structure (frozen dataclasses by name, tuples, mappings,
    numbers, strings, python-control systems as matrices), the key's inputs, the time the stage
    took and a SHA-256 checksum over the structure and every array. No pickle anywhere: arrays are
    read with ``allow_pickle=False`` and only dataclasses of the ``fes`` package are rebuilt, so
    an entry cannot run code.
Writes
    To a temporary file in the same folder, then ``os.replace``: an entry is complete or absent.
    A lock file per key (``fcntl.flock``) makes a second process that wants the same entry wait for
    the first one's result instead of computing it again; two writers still leave one valid entry.
Faults
    An entry that cannot be read, whose checksum does not match, or that was written for another
    key (the key's document is stored in the entry and compared with the key asked for: an entry
    copied over another's file) is a miss: recomputed and rewritten, with one
    :class:`CacheWarning` line; never a crash and never a wrong number. A cache folder that
    cannot be written (read-only, a file, a full disk) gives one warning, and the process then
    computes in memory; what the folder already holds is still read.

Whether a result was computed or read, the caller gets the same thing: the decoded result, with
read-only arrays and read-only mappings, shared by every caller in the process.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import hashlib
import importlib
import json
import math
import os
import sys
import tempfile
import threading
import time
import types
import warnings
import zipfile
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping

from fes import settings

import numpy as np

REPOSITORY_ROOT = settings.REPOSITORY_ROOT
PACKAGE_DIR = settings.PACKAGE_DIR
DEFAULT_DIR = (REPOSITORY_ROOT / "_build" / ".fes-cache" if settings.IN_CHECKOUT
               else settings.user_cache_dir())
DIR_VARIABLE = settings.CACHE_DIR.name
SWITCH_VARIABLE = settings.CACHE.name
RUN_VARIABLE = settings.RUN_ID.name
"""Tags the journal's lines: the test suite sets it to check that no stage ran twice."""
FORMAT = 1
"""Version of the entry layout; part of every key."""
ENTRY_MEMBER = "entry.json"
STAGES_FOLDER = "stages"
JOURNAL = "journal.jsonl"
MEMORY_ENTRIES = 64
"""Decoded results kept in memory per process (least recently used dropped first)."""


class CacheWarning(UserWarning):
    """A cache entry could not be used (corrupted or unreadable) and was recomputed."""


class CacheFormatError(ValueError):
    """A result holds a value the cache cannot store without pickle."""


# --- where, and whether ----------------------------------------------------------------------

def enabled() -> bool:
    """False when ``FES_CACHE`` is ``off`` (or ``0``, ``false``, ``no``)."""
    return settings.read(settings.CACHE).lower() not in {"off", "0", "false", "no"}


def cache_dir() -> Path:
    """The cache folder: ``$FES_CACHE_DIR`` (relative to the repository root), else the default."""
    chosen = settings.read(settings.CACHE_DIR)
    if not chosen:
        return DEFAULT_DIR
    path = Path(chosen).expanduser()
    return (path if path.is_absolute() else settings.base_dir() / path).resolve()


# --- what goes into a key ----------------------------------------------------------------------

_SOURCE_SUFFIXES = (".py", ".json", ".mplstyle")

FRONT_ENDS = ("bench", "book", "cli", "__main__")
"""The layers above the pipeline (``tests/test_architecture.py`` holds the order). No stage can
import them, so their sources are not part of a stage's key: a new figure or a sentence of the
book does not recompute the pipeline. The executed notebooks' cache keys on every source."""


def source_files(*, stages_only: bool = False) -> list[Path]:
    """The files of the ``fes`` package that results can depend on, sorted.

    Parameters
    ----------
    stages_only : bool, optional
        Leave out the front ends (:data:`FRONT_ENDS`), which no stage imports.

    Returns
    -------
    list of pathlib.Path
        The ``.py``, ``.json`` and ``.mplstyle`` files below :data:`PACKAGE_DIR`.
    """
    def front_end(path: Path) -> bool:
        return Path(path.relative_to(PACKAGE_DIR).parts[0]).stem in FRONT_ENDS

    return sorted(p for p in PACKAGE_DIR.rglob("*") if p.is_file() and p.suffix in _SOURCE_SUFFIXES
                  and "__pycache__" not in p.parts and not (stages_only and front_end(p)))


_source_digests: dict[bool, tuple[tuple, str]] = {}


def source_digest(*, stages_only: bool = False) -> str:
    """SHA-256 over the ``fes`` sources (paths and contents), recomputed when a file changes.

    The files' sizes and modification times are checked on every call (cheap), so an edited module
    changes the digest even within a running kernel.

    Parameters
    ----------
    stages_only : bool, optional
        Over the sources a stage can import only (:func:`source_files`); a stage's key uses it.

    Returns
    -------
    str
        64 hexadecimal digits.
    """
    files = source_files(stages_only=stages_only)
    stamp = tuple((p.name, p.stat().st_size, p.stat().st_mtime_ns) for p in files)
    known = _source_digests.get(stages_only)
    if known is not None and known[0] == stamp:
        return known[1]
    digest = hashlib.sha256()
    for path in files:
        digest.update(path.relative_to(PACKAGE_DIR).as_posix().encode() + b"\0")
        digest.update(hashlib.sha256(path.read_bytes()).hexdigest().encode() + b"\n")
    _source_digests[stages_only] = (stamp, digest.hexdigest())
    return digest.hexdigest()


LIBRARIES = ("numpy", "scipy", "control", "slycot")


@functools.cache
def library_versions() -> dict[str, str]:
    """The versions that numerical results depend on: Python and :data:`LIBRARIES`.

    Read once per process from the installed distributions' metadata, so that asking does not
    import them.
    """
    from importlib import metadata

    versions = {"python": ".".join(map(str, sys.version_info[:3]))}
    for name in LIBRARIES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:  # pragma: no cover - all are dependencies
            versions[name] = "absent"
    return versions


def key_document(stage: str, parameters: Mapping[str, Any], data_digest: str) -> dict[str, Any]:
    """Everything a key is made of, as a JSON-ready document.

    Parameters
    ----------
    stage : str
        The stage's name.
    parameters : Mapping of str to Any
        The stage's parameters (JSON-ready once canonical).
    data_digest : str
        The data folder's content digest.

    Returns
    -------
    dict
        The format, stage, parameters, data digest, the digest of the ``fes`` sources a stage can
        import and the library versions.
    """
    return {"format": FORMAT, "stage": stage, "parameters": _canonical(parameters),
            "data": data_digest, "fes": source_digest(stages_only=True),
            "libraries": library_versions()}


def entry_key(stage: str, parameters: Mapping[str, Any], data_digest: str) -> str:
    """The key of a stage's result: SHA-256 of :func:`key_document`.

    Parameters
    ----------
    stage : str
        The stage's name.
    parameters : Mapping of str to Any
        The stage's parameters (JSON-ready once canonical).
    data_digest : str
        The data folder's content digest.

    Returns
    -------
    str
        64 hexadecimal digits.
    """
    return key_of(key_document(stage, parameters, data_digest))


def key_of(document: Any) -> str:
    """The key a key document (:func:`key_document`, as an entry stores it) stands for.

    Parameters
    ----------
    document : Any
        A key document.

    Returns
    -------
    str
        SHA-256 of its canonical JSON, 64 hexadecimal digits.
    """
    text = json.dumps(document, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _canonical(value: Any) -> Any:
    """Parameters as plain JSON values (tuples become lists); anything else is refused."""
    if isinstance(value, Mapping):
        return {str(k): _canonical(v) for k, v in sorted(value.items())}
    if isinstance(value, (tuple, list)):
        return [_canonical(v) for v in value]
    if isinstance(value, (np.generic,)):
        return _canonical(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise CacheFormatError(f"stage parameter {value!r} is not a number, string or tuple")


# --- encoding without pickle -------------------------------------------------------------------

def encode(value: Any) -> tuple[Any, dict[str, np.ndarray]]:
    """A result as a JSON-ready structure plus the arrays it refers to by name.

    Handles None, bools, ints, floats (also inf and nan), complex numbers, strings, tuples and
    lists (both come back as tuples), mappings (back as read-only mappings), numpy arrays and
    scalars, frozen dataclasses of ``fes``, and python-control ``StateSpace`` and
    ``TransferFunction`` systems. The same array object is stored once; a broadcast view (a
    reference tiled over samples) is stored as its base and broadcast again when read.

    Parameters
    ----------
    value : Any
        A stage's result.

    Returns
    -------
    structure : Any
        The JSON-ready structure.
    arrays : dict of str to numpy.ndarray
        The arrays it refers to, by name.

    Raises
    ------
    CacheFormatError
        For a value it cannot store without pickle.
    """
    arrays: dict[str, np.ndarray] = {}
    seen: dict[int, Any] = {}

    def array(a: np.ndarray) -> Any:
        if a.dtype.hasobject or a.dtype.kind not in "biufcSU?":
            raise CacheFormatError(f"cannot store an array of dtype {a.dtype} without pickle")
        known = seen.get(id(a))
        if known is not None:
            return known
        if a.size and a.ndim and 0 in a.strides:
            index = tuple(slice(0, 1) if s == 0 else slice(None) for s in a.strides)
            name = f"a{len(arrays)}"
            arrays[name] = np.ascontiguousarray(a[index])
            node = {"broadcast": name, "shape": list(a.shape)}
        else:
            name = f"a{len(arrays)}"
            arrays[name] = np.ascontiguousarray(a)
            node = {"array": name}
        seen[id(a)] = node
        return node

    def walk(v: Any) -> Any:
        if v is None or isinstance(v, (bool, str)):
            return v
        if isinstance(v, int):
            return v
        if isinstance(v, float):
            return v if math.isfinite(v) else {"float": repr(v)}
        if isinstance(v, complex):
            return {"complex": [walk(v.real), walk(v.imag)]}
        if isinstance(v, np.ndarray):
            return array(v)
        if isinstance(v, np.generic):
            return {"scalar": array(np.asarray(v))}
        if dataclasses.is_dataclass(v) and not isinstance(v, type):
            cls = type(v)
            if not cls.__module__.split(".")[0] == "fes":
                raise CacheFormatError(f"cannot store {cls.__module__}.{cls.__qualname__}: "
                                       "only dataclasses of fes")
            return {"dataclass": f"{cls.__module__}:{cls.__qualname__}",
                    "fields": {f.name: walk(getattr(v, f.name)) for f in dataclasses.fields(v)}}
        if isinstance(v, (tuple, list)):
            return {"tuple": [walk(x) for x in v]}
        if isinstance(v, Mapping):
            return {"mapping": [[walk(k), walk(x)] for k, x in v.items()]}
        control = sys.modules.get("control")
        if control is not None and isinstance(v, control.StateSpace):
            return {"statespace": {name: array(np.asarray(getattr(v, name), dtype=float))
                                   for name in "ABCD"} | {"dt": walk(v.dt)}}
        if control is not None and isinstance(v, control.TransferFunction):
            return {"transfer_function": {
                "num": [[array(np.asarray(c, dtype=float)) for c in row] for row in v.num],
                "den": [[array(np.asarray(c, dtype=float)) for c in row] for row in v.den],
                "dt": walk(v.dt)}}
        raise CacheFormatError(f"cannot store a {type(v).__module__}.{type(v).__qualname__}")

    return walk(value), arrays


def _freeze(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def decode(structure: Any, arrays: Mapping[str, np.ndarray]) -> Any:
    """The inverse of :func:`encode`: read-only arrays, tuples and read-only mappings.

    Parameters
    ----------
    structure : Any
        The structure of :func:`encode`.
    arrays : Mapping of str to numpy.ndarray
        Its arrays.

    Returns
    -------
    Any
        The result.
    """
    def array(node: dict) -> np.ndarray:
        if "broadcast" in node:
            return np.broadcast_to(arrays[node["broadcast"]], tuple(node["shape"]))
        return _freeze(arrays[node["array"]])

    def walk(node: Any) -> Any:
        if not isinstance(node, dict):
            return node
        if "array" in node or "broadcast" in node:
            return array(node)
        if "float" in node:
            return float(node["float"])
        if "complex" in node:
            return complex(walk(node["complex"][0]), walk(node["complex"][1]))
        if "scalar" in node:
            return array(node["scalar"])[()]
        if "tuple" in node:
            return tuple(walk(x) for x in node["tuple"])
        if "mapping" in node:
            return types.MappingProxyType({walk(k): walk(v) for k, v in node["mapping"]})
        if "dataclass" in node:
            return _dataclass(node["dataclass"], {k: walk(v) for k, v in node["fields"].items()})
        if "statespace" in node:
            import control

            m = node["statespace"]
            system = control.ss(*(array(m[name]) for name in "ABCD"), walk(m["dt"]))
            for name in "ABCD":
                _freeze(getattr(system, name))
            return system
        if "transfer_function" in node:
            import control

            m = node["transfer_function"]
            num = [[np.array(array(c)) for c in row] for row in m["num"]]
            den = [[np.array(array(c)) for c in row] for row in m["den"]]
            if len(num) == 1 and len(num[0]) == 1:
                system = control.tf(num[0][0], den[0][0], walk(m["dt"]))
            else:
                system = control.tf(num, den, walk(m["dt"]))
            for row in list(system.num) + list(system.den):
                for coefficients in row:
                    _freeze(coefficients)
            return system
        raise CacheFormatError(f"unknown node {sorted(node)}")

    return walk(structure)


def _dataclass(name: str, fields: dict[str, Any]) -> Any:
    module_name, _, qualname = name.partition(":")
    if module_name.split(".")[0] != "fes":
        raise CacheFormatError(f"refusing to build {name}: only dataclasses of fes")
    cls: Any = importlib.import_module(module_name)
    for part in qualname.split("."):
        cls = getattr(cls, part)
    if not (isinstance(cls, type) and dataclasses.is_dataclass(cls)):
        raise CacheFormatError(f"{name} is not a dataclass")
    known = {f.name: f for f in dataclasses.fields(cls)}
    if set(fields) != set(known):
        raise CacheFormatError(f"{name}: stored fields do not match the class")
    value = cls(**{k: v for k, v in fields.items() if known[k].init})
    for k, v in fields.items():
        if not known[k].init:
            object.__setattr__(value, k, v)
    return value


def checksum(structure: Any, arrays: Mapping[str, np.ndarray]) -> str:
    """SHA-256 over the structure (canonical JSON) and every array's name, type, shape, bytes.

    Parameters
    ----------
    structure : Any
        The structure of :func:`encode`.
    arrays : Mapping of str to numpy.ndarray
        Its arrays.

    Returns
    -------
    str
        64 hexadecimal digits.
    """
    digest = hashlib.sha256(json.dumps(structure, sort_keys=True).encode())
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        digest.update(f"\0{name}\0{a.dtype.str}\0{a.shape}\0".encode())
        digest.update(a.tobytes())
    return digest.hexdigest()


def _decode_copy(structure: Any, arrays: Mapping[str, np.ndarray]) -> Any:
    """:func:`decode` on copies of the arrays: a freshly computed result may share its arrays
    with its inputs, which freezing must not touch."""
    return decode(structure, {name: np.array(a) for name, a in arrays.items()})


def freeze(value: Any) -> Any:
    """A result as the cache returns it: encoded and decoded, arrays copied and read-only.

    Parameters
    ----------
    value : Any
        A stage's result.

    Returns
    -------
    Any
        The same result as a cache hit would give it.
    """
    return _decode_copy(*encode(value))


# --- entries on disk ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Entry:
    """What :func:`entries` reports about one cache entry."""

    path: Path
    stage: str
    parameters: Mapping[str, Any]
    data: str
    data_name: str
    compute_seconds: float
    created: float
    size_bytes: int


def write_entry(path: Path, structure: Any, arrays: Mapping[str, np.ndarray],
                meta: Mapping[str, Any]) -> None:
    """Write an entry atomically: a temporary file in the same folder, then ``os.replace``.

    Parameters
    ----------
    path : pathlib.Path
        The entry's file.
    structure : Any
        The result's structure (:func:`encode`).
    arrays : Mapping of str to numpy.ndarray
        Its arrays.
    meta : Mapping of str to Any
        The rest of the entry's document (its key, timings).
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    document = dict(meta)
    document["result"] = structure
    document["checksum"] = checksum(structure, arrays)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(handle, "wb") as raw:
            with zipfile.ZipFile(raw, "w", compression=zipfile.ZIP_STORED,
                                 allowZip64=True) as archive:
                archive.writestr(ENTRY_MEMBER, json.dumps(document, sort_keys=True))
                for name, a in arrays.items():
                    with archive.open(f"{name}.npy", "w", force_zip64=True) as member:
                        np.lib.format.write_array(member, np.ascontiguousarray(a),
                                                  allow_pickle=False)
            raw.flush()
            os.fsync(raw.fileno())
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise


def read_entry(path: Path) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """An entry's document and arrays, checked against its checksum.

    Parameters
    ----------
    path : pathlib.Path
        The entry's file.

    Returns
    -------
    document : dict
        The entry's document.
    arrays : dict of str to numpy.ndarray
        Its arrays.

    Raises
    ------
    FileNotFoundError
        If there is no entry.
    ValueError
        If the entry is truncated, unreadable or does not match its checksum.
    """
    try:
        with np.load(path, allow_pickle=False) as archive:
            raw = archive[ENTRY_MEMBER]
            document = json.loads(raw.decode() if isinstance(raw, bytes) else raw)
            arrays = {name: archive[name] for name in archive.files if name != ENTRY_MEMBER}
    except FileNotFoundError:
        raise
    except NotADirectoryError:  # a file where a folder of the cache should be: no entry
        raise FileNotFoundError(path) from None
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, UnicodeDecodeError,
            RecursionError, json.JSONDecodeError) as error:
        raise ValueError(f"unreadable ({type(error).__name__}: {error})") from None
    if not isinstance(document, dict):
        raise ValueError("unreadable (not an entry document)")
    if checksum(document.get("result"), arrays) != document.get("checksum"):
        raise ValueError("checksum mismatch")
    return document, arrays


@contextlib.contextmanager
def _locked(path: Path) -> Iterator[None]:
    """An exclusive lock on ``path`` across processes (a no-op where fcntl is missing)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        yield
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a+b") as handle:
        fcntl.flock(handle.fileno(), fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle.fileno(), fcntl.LOCK_UN)


# --- the cache ---------------------------------------------------------------------------------

@dataclass
class Statistics:
    """Counts of this process's cache traffic, by stage (for tests and ``cache info``)."""

    memory: dict[str, int] = dataclasses.field(default_factory=dict)
    disk: dict[str, int] = dataclasses.field(default_factory=dict)
    computed: dict[str, int] = dataclasses.field(default_factory=dict)
    recovered: dict[str, int] = dataclasses.field(default_factory=dict)

    def count(self, kind: str, stage: str) -> None:
        """Count one event of ``kind`` for ``stage``.

        Parameters
        ----------
        kind : str
            The name of one of the tables (``computed``, ``memory``, ``disk``, ...).
        stage : str
            The stage's name.
        """
        table = getattr(self, kind)
        table[stage] = table.get(stage, 0) + 1


statistics = Statistics()
_memory: OrderedDict[str, Any] = OrderedDict()
_seconds: dict[str, float] = {}
"""Key to the time its stage took when it was computed, for every result this process has."""
_memory_lock = threading.RLock()


def clear_memory() -> None:
    """Forget the results kept in this process (the disk is untouched)."""
    with _memory_lock:
        _memory.clear()


def reset_statistics() -> None:
    """Zero the counters of :data:`statistics`."""
    global statistics
    statistics = Statistics()


def _remember(key: str, value: Any) -> Any:
    with _memory_lock:
        _memory[key] = value
        _memory.move_to_end(key)
        while len(_memory) > MEMORY_ENTRIES:
            _memory.popitem(last=False)
    return value


def entry_path(stage: str, key: str, root: Path | None = None) -> Path:
    """Where the entry of a key lives.

    Parameters
    ----------
    stage : str
        The stage's name.
    key : str
        The entry's key.
    root : pathlib.Path or None, optional
        The cache folder (default: :func:`cache_dir`).

    Returns
    -------
    pathlib.Path
        ``<root>/stages/<stage>/<key>.npz``.
    """
    return (root or cache_dir()) / STAGES_FOLDER / stage / f"{key}.npz"


def cached(stage: str, compute: Callable[[], Any], *, data_digest: str,
           parameters: Mapping[str, Any] | None = None, data_name: str = "") -> Any:
    """The result of ``compute()`` for this stage, parameters and data, computed at most once.

    Looked up in memory, then on disk (waiting for another process that is computing the same
    entry), and only then computed, stored and returned. ``compute`` must be a pure function of
    the key's inputs. See the module docstring for the key, the files and the faults.

    Parameters
    ----------
    stage : str
        The stage's name.
    compute : callable
        Computes the result, without arguments.
    data_digest : str
        The data folder's content digest.
    parameters : Mapping of str to Any or None, optional
        The stage's parameters.
    data_name : str, optional
        The data folder's name, for the journal.

    Returns
    -------
    Any
        The result, frozen (read-only arrays, tuples, read-only mappings).
    """
    parameters = dict(parameters or {})
    key = entry_key(stage, parameters, data_digest)
    with _memory_lock:
        if key in _memory:
            _memory.move_to_end(key)
            statistics.count("memory", stage)
            return _memory[key]
    if not enabled():
        return _in_memory(stage, key, compute)
    root = cache_dir()
    if root.exists() and not root.is_dir():
        _unwritable(root, "it is a file, not a folder")
    path = entry_path(stage, key, root)
    found = _load(path, stage, key)
    if found is not None:
        return _remember(key, found)
    if root in _read_only:
        return _in_memory(stage, key, compute)
    with contextlib.ExitStack() as held:
        try:
            held.enter_context(_locked(path.with_suffix(".lock")))
        except OSError as error:
            _unwritable(root, error)
            return _in_memory(stage, key, compute)
        found = _load(path, stage, key, warn=False)
        if found is not None:
            return _remember(key, found)
        result, seconds = _timed(compute, stage)
        structure, arrays = encode(result)
        meta = {"key": key_document(stage, parameters, data_digest), "data_name": data_name,
                "compute_seconds": seconds, "created": time.time()}
        try:
            write_entry(path, structure, arrays, meta)
        except OSError as error:
            _unwritable(root, error)
        else:
            _journal(root, stage, key, data_name, seconds)
        _seconds[key] = seconds
        statistics.count("computed", stage)
        value = _decode_copy(structure, arrays)
    return _remember(key, value)


_read_only: dict[Path, str] = {}
"""Cache folders this process found it cannot write, with the reason: it computes in memory."""


def _unwritable(root: Path, reason: OSError | str) -> None:
    """Note that ``root`` cannot be written, with one :class:`CacheWarning` per folder and
    process; the stages then compute in memory (what the folder holds is still read)."""
    text = reason if isinstance(reason, str) else (
        f"{reason.strerror or type(reason).__name__}"
        + (f": {reason.filename}" if getattr(reason, "filename", None) else ""))
    with _memory_lock:
        if root in _read_only:
            return
        _read_only[root] = text
    warnings.warn(f"fes cache: {root} cannot be written ({text}); computing in memory for this "
                  "process (set FES_CACHE_DIR to a writable folder to keep results)",
                  CacheWarning, stacklevel=4)


def _in_memory(stage: str, key: str, compute: Callable[[], Any]) -> Any:
    """Compute a stage without the disk, keeping the result in this process's memory."""
    statistics.count("computed", stage)
    result, _seconds[key] = _timed(compute, stage)
    return _remember(key, freeze(result))


_nesting = threading.local()

progress: Callable[[str, float | None], None] | None = None
"""Called with a stage's name as it starts computing (``None`` for the seconds) and again when it
is done (with its seconds); the command line sets it to print progress on standard error. A
result read from the cache calls nothing."""


def _timed(compute: Callable[[], Any], stage: str = "") -> tuple[Any, float]:
    """Run ``compute`` and return its result and its own time, without the time of the stages it
    computed inside (they record their own)."""
    if progress is not None and stage:
        progress(stage, None)
    stack = _nesting.__dict__.setdefault("stack", [])
    stack.append(0.0)
    start = time.perf_counter()
    try:
        result = compute()
    finally:
        elapsed = time.perf_counter() - start
        inner = stack.pop()
        if stack:
            stack[-1] += elapsed
    if progress is not None and stage:
        progress(stage, elapsed)
    return result, elapsed - inner


def _load(path: Path, stage: str, key: str, warn: bool = True) -> Any:
    """The decoded entry at ``path``, or None if absent or unusable (with one warning)."""
    try:
        document, arrays = read_entry(path)
        if key_of(document.get("key")) != key:
            raise ValueError("written for another key (an entry copied over this one's file?)")
        value = decode(document["result"], arrays)
        _seconds[key] = float(document.get("compute_seconds", math.nan))
    except FileNotFoundError:
        return None
    except (ValueError, CacheFormatError, KeyError, TypeError, AttributeError,
            ImportError, RecursionError) as error:
        if warn:
            statistics.count("recovered", stage)
            warnings.warn(f"fes cache: {path}: {error}; recomputing the {stage} stage",
                          CacheWarning, stacklevel=3)
        return None
    statistics.count("disk", stage)
    return value


def compute_seconds(stage: str, data_digest: str,
                    parameters: Mapping[str, Any] | None = None) -> float:
    """How long a stage took (its own time, without the stages it called) when its result was
    computed, here or by the process that wrote the entry; nan if this process has not got the
    result yet.

    Parameters
    ----------
    stage : str
        The stage's name.
    parameters : Mapping of str to Any
        The stage's parameters (JSON-ready once canonical).
    data_digest : str
        The data folder's content digest.

    Returns
    -------
    float
        Seconds, or nan.
    """
    return _seconds.get(entry_key(stage, dict(parameters or {}), data_digest), math.nan)


def _journal(root: Path, stage: str, key: str, data_name: str, seconds: float) -> None:
    """Append one line per computation: the test suite checks that nothing ran twice."""
    line = json.dumps({"stage": stage, "key": key, "data": data_name, "seconds": seconds,
                       "pid": os.getpid(), "time": time.time(),
                       "run": settings.read(settings.RUN_ID)})
    with contextlib.suppress(OSError):
        with open(root / JOURNAL, "a", encoding="utf-8") as handle:
            handle.write(line + "\n")


def journal(run: str, root: Path | None = None) -> list[dict[str, Any]]:
    """The computations the journal records for a run id (see :data:`RUN_VARIABLE`).

    Parameters
    ----------
    run : str
        The run id.
    root : pathlib.Path or None, optional
        The cache folder (default: :func:`cache_dir`).

    Returns
    -------
    list of dict
        The journal's records of that run, in order.
    """
    lines = []
    with contextlib.suppress(OSError):
        text = (root or cache_dir()).joinpath(JOURNAL).read_text(encoding="utf-8")
        for line in text.splitlines():
            with contextlib.suppress(ValueError):
                record = json.loads(line)
                if record.get("run") == run:
                    lines.append(record)
    return lines


def entries(root: Path | None = None) -> list[Entry]:
    """Every entry on disk, oldest first (unreadable ones are skipped).

    Parameters
    ----------
    root : pathlib.Path or None, optional
        The cache folder (default: :func:`cache_dir`).

    Returns
    -------
    list of Entry
        The entries.
    """
    found = []
    for path in sorted((root or cache_dir()).glob(f"{STAGES_FOLDER}/*/*.npz")):
        try:
            with np.load(path, allow_pickle=False) as archive:
                document = json.loads(archive[ENTRY_MEMBER])
        except (OSError, ValueError, KeyError, zipfile.BadZipFile):
            continue
        key = document.get("key", {})
        found.append(Entry(path, key.get("stage", path.parent.name),
                           types.MappingProxyType(key.get("parameters", {})), key.get("data", ""),
                           document.get("data_name", ""), float(document.get("compute_seconds",
                                                                             0.0)),
                           float(document.get("created", 0.0)), path.stat().st_size))
    return sorted(found, key=lambda entry: entry.created)


def clear(root: Path | None = None) -> int:
    """Delete the cache folder's contents; returns the number of files removed.

    Parameters
    ----------
    root : pathlib.Path or None, optional
        The cache folder (default: :func:`cache_dir`).

    Returns
    -------
    int
        The number of files removed.
    """
    import shutil

    folder = root or cache_dir()
    if not folder.is_dir():
        return 0
    count = sum(1 for p in folder.rglob("*") if p.is_file())
    shutil.rmtree(folder)
    clear_memory()
    return count


def folder_size_bytes(root: Path | None = None) -> int:
    """Bytes used by the cache folder.

    Parameters
    ----------
    root : pathlib.Path or None, optional
        The cache folder (default: :func:`cache_dir`).

    Returns
    -------
    int
        The bytes of every file below it (0 without the folder).
    """
    folder = root or cache_dir()
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file()) if folder.is_dir() \
        else 0


def describe(root: Path | None = None) -> str:
    """What ``python -m fes cache info`` prints.

    Parameters
    ----------
    root : pathlib.Path or None, optional
        The cache folder (default: :func:`cache_dir`).

    Returns
    -------
    str
        The folder, the key's inputs and the entries by stage.
    """
    folder = root or cache_dir()
    lines = [f"cache folder: {folder} ({'enabled' if enabled() else 'disabled by FES_CACHE'})",
             f"fes sources of the stages: {source_digest(stages_only=True)[:12]}; "
             + ", ".join(f"{k} {v}" for k, v in library_versions().items())]
    found = entries(folder)
    by_stage: dict[str, list[Entry]] = {}
    for entry in found:
        by_stage.setdefault(entry.stage, []).append(entry)
    lines.append(f"{len(found)} stage entries, {folder_size_bytes(folder) / 1e6:.1f} MB on disk "
                 "in all")
    for stage, group in sorted(by_stage.items()):
        names = sorted({e.data_name or e.data[:12] for e in group})
        lines.append(f"  {stage:14s} {len(group):3d} entries, "
                     f"{sum(e.size_bytes for e in group) / 1e6:7.2f} MB, "
                     f"computed in {sum(e.compute_seconds for e in group):6.1f} s; data: "
                     + ", ".join(names))
    notebooks = sorted(p for p in (folder / "notebooks").glob("*") if p.is_dir())
    if notebooks:
        lines.append(f"{len(notebooks)} executed-notebook caches (one per build inputs) under "
                     f"{folder / 'notebooks'}")
    return "\n".join(lines)
