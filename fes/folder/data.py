"""Load and validate a data folder: ``rig.toml`` and the CSV logs it lists.

The data contract is documented in ``data/README.md``. This module reads a folder, checks every
constant and every cell, and returns a frozen :class:`DataFolder`; it is the folder's one entry
point and re-exports the parts it is built from: the contract (:mod:`fes.folder.contract`: the
columns, units and :class:`RigDataError`), the import settings of a lab's export
(:mod:`fes.folder.import_settings`), the reading of one log (:mod:`fes.folder.reading`) and the
fingerprints (:mod:`fes.folder.fingerprints`). Any fault raises
:class:`RigDataError`, whose message is one line naming the file, the key or column, the line where
it applies, what is wrong and what was expected. Nothing here, nor anywhere in ``fes``, writes into
a data folder.

Which folder: ``--data DIR`` on the command line (relative to the working directory), else the
``FES_DATA`` environment variable (relative to the repository root, so that it means the same in
the book's notebooks, which run in ``book/``), else the repository's ``data/``.
"""

from __future__ import annotations

import errno
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Iterable, Iterator, Mapping

from fes import settings
from fes.folder import choices, requirements
from fes.folder.requirements import Requirements
from fes.folder.choices import DesignChoices, finite_float, shown
from fes.folder.params import MOVED_KEYS, RIG_KEYS, KeySpec, RigConstants
from fes.folder.contract import (  # re-exported: fes.data.<name> reads as before
    EXPERIMENT_COLUMNS,
    EXPERIMENT_SCENARIOS,
    IDENTIFICATION_COLUMNS,
    IDENTIFICATION_ROLES,
    MIN_SAMPLES,
    PLACEHOLDER,
    RIG_FILE,
    RigDataError,
    SAMPLE_TIME_TOLERANCE,
    UNITS,
    contract_unit,
    display_path,
)
from fes.folder.import_settings import (  # re-exported: fes.data.<name> reads as before
    ColumnSource,
    ImportSettings,
    read_import_settings,
)
from fes.folder.reading import (  # re-exported: fes.data.<name> reads as before
    Log,
    MAX_MAGNITUDE,
    UNIT_ALIASES,
    read_log,
    read_text,
)
from fes.folder.fingerprints import (  # re-exported: fes.data.<name> reads as before
    REFERENCE_FILE,
    combine_digests,
    content_digest,
    file_digest,
    folder_file_digests,
    reference_fingerprint,
)

__all__ = [  # the folder as one module: these names are fes.data's, wherever they live
    "ColumnSource",
    "DEFAULT_DATA_DIR",
    "DataFolder",
    "ENVIRONMENT_VARIABLE",
    "EXPERIMENT_COLUMNS",
    "EXPERIMENT_SCENARIOS",
    "IDENTIFICATION_COLUMNS",
    "IDENTIFICATION_ROLES",
    "ImportSettings",
    "Log",
    "MAX_MAGNITUDE",
    "MIN_SAMPLES",
    "PLACEHOLDER",
    "REFERENCE_FILE",
    "REPOSITORY_ROOT",
    "RIG_FILE",
    "RigData",
    "RigDataError",
    "SAMPLE_TIME_TOLERANCE",
    "UNITS",
    "UNIT_ALIASES",
    "combine_digests",
    "content_digest",
    "contract_unit",
    "display_path",
    "file_digest",
    "fingerprint",
    "folder_file_digests",
    "load",
    "parse_toml",
    "read_constants",
    "read_design_choices",
    "read_import_settings",
    "read_log",
    "read_text",
    "reference_fingerprint",
    "resolve_data_dir",
]

ENVIRONMENT_VARIABLE = settings.DATA.name
REPOSITORY_ROOT = settings.REPOSITORY_ROOT
DEFAULT_DATA_DIR = (REPOSITORY_ROOT / "data" if settings.IN_CHECKOUT
                    else settings.PACKAGE_DIR / "reference_data")
"""The thesis's reference data: the repository's ``data/``, which a regular install ships as
the package data ``fes/reference_data``."""

_TEXT_KEYS = {"rig": {"name", "description", "generated_by", "synthetic", "rig_id"}}
_LOG_SECTIONS = ("identification", "experiments")
_DESIGN_SECTION = "design"
_IMPORT_SECTIONS = ("columns", "csv")
_REQUIREMENTS_SECTION = "requirements"


@dataclass(frozen=True, eq=False)
class DataFolder:
    """A validated data folder.

    Attributes
    ----------
    directory
        The folder, resolved.
    constants
        The rig constants of ``rig.toml`` in SI units.
    design
        The design choices of its ``[design]`` table, the thesis's where it gives none.
    requirements
        The requirements of its ``[requirements]`` table (section 3.1.2 where it gives none).
    identification
        The identification logs, estimation records first, in the order ``rig.toml`` lists them.
    experiments
        Scenario name to experiment log.
    fingerprint
        SHA-256 over ``rig.toml`` and the logs it lists, with their names (see
        :func:`fingerprint`).
    file_digests
        The files the fingerprint covers, by name relative to the folder, each with the SHA-256
        of its content (line endings normalised): ``rig.toml`` first, then the listed logs.
    content_digest
        SHA-256 over every file of the folder (see :func:`content_digest`): the data part of the
        stage cache's keys.
    is_reference
        True when the folder is, byte for byte, the thesis reference data shipped with ``fes``;
        only then are our numbers compared with the thesis's.
    """

    directory: Path
    constants: RigConstants
    design: DesignChoices = field(default_factory=choices.thesis_choices)
    requirements: Requirements = field(default_factory=requirements.thesis_requirements)
    identification: tuple[Log, ...] = ()
    experiments: Mapping[str, Log] = field(default_factory=lambda: MappingProxyType({}))
    fingerprint: str = ""
    is_reference: bool = False
    content_digest: str = ""
    file_digests: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))

    def __eq__(self, other: object) -> bool:
        """Two loads are equal when they read the same folder with the same content."""
        return isinstance(other, DataFolder) and (self.directory, self.fingerprint) == (
            other.directory, other.fingerprint)

    def __hash__(self) -> int:
        return hash((self.directory, self.fingerprint))

    def published_files(self) -> tuple[str, ...]:
        """The files a copy of the folder for others holds (the book's ``data-folder.zip``):
        exactly those the fingerprint covers, and the folder's ``README.md`` if it has one of
        its own (a regular file inside the folder, not a link out of it). Never a hidden file,
        never a file the folder does not list."""
        names = list(self.file_digests)
        readme = self.directory / "README.md"
        if readme.is_file() and not readme.is_symlink():
            names.append("README.md")
        return tuple(names)

    def records(self, role: str) -> tuple[Log, ...]:
        """The identification logs with the given role (``estimation`` or ``validation``).

        Parameters
        ----------
        role : str
            ``estimation`` or ``validation``.

        Returns
        -------
        tuple of Log
            The logs of that role, in the order ``rig.toml`` lists them.
        """
        return tuple(log for log in self.identification if log.role == role)

    @property
    def synthetic(self) -> bool:
        """Whether ``rig.toml`` declares the folder's logs synthetic."""
        return self.constants.synthetic

    def summary(self) -> dict[str, Any]:
        """A JSON-ready description of the folder (the ``data`` part of ``fes report --json``)."""
        return {
            "directory": str(self.directory),
            "name": self.constants.name,
            "rig_id": self.constants.rig_id,
            "synthetic": self.synthetic,
            "reference": self.is_reference,
            "fingerprint": self.fingerprint,
            "content_digest": self.content_digest,
            "sample_rate_Hz": self.constants.sample_rate_Hz,
            "identification": [{"file": log.name, "role": log.role, "samples": log.samples,
                                "sha256": self.file_digests.get(log.name, "")}
                               for log in self.identification],
            "experiments": [{"file": log.name, "scenario": log.role, "samples": log.samples}
                            for log in self.experiments.values()],
        }


RigData = DataFolder
"""The name of :class:`DataFolder` before "rig" came to mean the test rig only; kept for code
written before."""


def resolve_data_dir(explicit: str | os.PathLike | None = None) -> Path:
    """The data folder to use: ``explicit``, else ``$FES_DATA``, else the repository's ``data/``.

    ``explicit`` (the command line's ``--data``) is taken relative to the working directory;
    a relative ``FES_DATA`` too, where the working directory has such a folder, and else
    relative to the repository root (the notebooks run in ``book/``; a build makes the path
    absolute for them before they start, :mod:`fes.sphinxext`).

    Parameters
    ----------
    explicit : str or os.PathLike or None, optional
        The folder asked for (``--data``), or ``None``.

    Returns
    -------
    pathlib.Path
        The folder, absolute (not checked to exist).
    """
    if explicit is not None:
        return Path(explicit).expanduser().resolve()
    from_environment = settings.read(settings.DATA)
    if from_environment:
        path = Path(from_environment).expanduser()
        if path.is_absolute() or path.is_dir():
            return path.resolve()
        return (settings.base_dir() / path).resolve()
    return DEFAULT_DATA_DIR


def _number(raw: Any, where: str, spec: KeySpec) -> tuple[float, str, bool]:
    """The value, source and assumed flag of one numeric key: ``x`` or
    ``{ value = x, source = "...", assumed = true }``."""
    def fault(problem: str, key: str, expected: str | None = None) -> RigDataError:
        return RigDataError(where, problem, key=key, expected=expected)

    raw, source, fields = choices.value_and_source(raw, spec.where, fault, extra=("assumed",))
    assumed = fields.get("assumed", False)
    if not isinstance(assumed, bool):
        raise RigDataError(where, f"assumed = {shown(assumed)} is not true or false",
                           key=spec.where)
    if isinstance(raw, str) and raw.strip().upper() == PLACEHOLDER:
        raise RigDataError(where, "not filled in yet", key=spec.where,
                           expected=f"a number: {spec.description}; if you must guess it, "
                                    "give your guess with assumed = true, and the book flags "
                                    "it wherever it is used (data/README.md says how to "
                                    "measure it)")
    if isinstance(raw, bool) or not isinstance(raw, (int, float)):
        raise RigDataError(where, f"{shown(raw)} is not a number", key=spec.where,
                           expected=f"a number: {spec.description}")
    value = finite_float(raw)
    if value is None:
        raise RigDataError(where, f"{shown(raw)} is " + ("out of range" if isinstance(raw, int)
                                                          else "not finite"), key=spec.where,
                           expected=f"a finite number in {spec.range_text}")
    if not spec.admits(value):
        raise RigDataError(where, f"{value:g} is out of range", key=spec.where,
                           expected=f"a value in {spec.range_text}: {spec.description}")
    return value, source, assumed


def parse_toml(text: str, where: str) -> dict:
    """Parse ``rig.toml``'s text, every fault one :class:`RigDataError`: invalid TOML, arrays or
    tables nested too deeply for the parser, an integer of more digits than Python converts.

    Parameters
    ----------
    text : str
        The file's text.
    where : str
        The file as messages name it.

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    RigDataError
        If the text is not TOML that can be read.
    """
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise RigDataError(where, f"not valid TOML: {exc}") from None
    except RecursionError:
        raise RigDataError(where, "not valid TOML: arrays or tables nested too deeply to read",
                           expected="a rig.toml as data/README.md describes it") from None
    except ValueError as exc:  # an integer beyond the digits int() converts
        raise RigDataError(where, f"not valid TOML: {str(exc).splitlines()[0]}") from None


def read_constants(path: Path, display: str | None = None) -> tuple[RigConstants, dict]:
    """Read and validate ``rig.toml``'s rig constants (its ``[design]`` table:
    :func:`read_design_choices`).

    Parameters
    ----------
    path : pathlib.Path
        The ``rig.toml`` file.
    display : str or None, optional
        The file as messages name it (default: ``path``).

    Returns
    -------
    constants
        The rig constants in SI units, with their sources.
    document
        The parsed TOML, for the log listings of ``[identification]`` and ``[experiments]``.

    Raises
    ------
    RigDataError
        For any fault, in one line naming the file, key, column or line, and what was expected.
    """
    where = display or str(path)
    if not path.is_file():
        raise RigDataError(where, "file not found",
                           expected="a rig.toml with the rig constants (see data/README.md)")
    document = parse_toml(read_text(path, where), where)

    for old, new in MOVED_KEYS.items():
        section, key = old[1:].split("] ")
        if isinstance(document.get(section), dict) and key in document[section]:
            raise RigDataError(where, f"a design choice now, moved to {new}", key=old,
                               expected=f"{new} (see data/README.md)")
    known_sections = ({spec.section for spec in RIG_KEYS} | set(_LOG_SECTIONS)
                      | {_DESIGN_SECTION, _REQUIREMENTS_SECTION} | set(_IMPORT_SECTIONS))
    for section, content in document.items():
        if section not in known_sections:
            hint = choices.closest(section, sorted(known_sections))
            raise RigDataError(where, f"unknown table [{section}]"
                               + (f"; did you mean [{hint}]?" if hint else ""),
                               expected="tables " + ", ".join(f"[{s}]" for s in
                                                              sorted(known_sections)))
        if section in _LOG_SECTIONS or section in _IMPORT_SECTIONS or section in (
                _DESIGN_SECTION, _REQUIREMENTS_SECTION):
            continue
        if not isinstance(content, dict):
            raise RigDataError(where, f"[{section}] is not a table", key=section)
        allowed = {spec.key for spec in RIG_KEYS if spec.section == section}
        allowed |= _TEXT_KEYS.get(section, set()) | {"description"}
        for key in content:
            if key not in allowed:
                hint = choices.closest(key, sorted(allowed))
                raise RigDataError(where, "unknown key" + (f"; did you mean '{hint}'?" if hint
                                                           else ""),
                                   key=f"[{section}] {key}",
                                   expected="one of " + ", ".join(sorted(allowed)))

    def placeholder(raw: Any) -> bool:
        raw = raw.get("value") if isinstance(raw, dict) else raw
        return isinstance(raw, str) and raw.strip().upper() == PLACEHOLDER

    unfilled = [spec.where for spec in RIG_KEYS
                if isinstance(document.get(spec.section), dict)
                and placeholder(document[spec.section].get(spec.key))]
    if len(unfilled) > 1:
        raise RigDataError(where, f"{len(unfilled)} values not filled in yet: "
                                  + ", ".join(unfilled),
                           expected="a number for each (README.md of the folder says how to "
                                    "measure it; a guess gets assumed = true)")
    values: dict[str, Any] = {}
    sources: dict[str, str] = {}
    assumed: set[str] = set()
    for spec in RIG_KEYS:
        section = document.get(spec.section, {})
        if spec.key not in section:
            if spec.required:
                raise RigDataError(where, "missing", key=spec.where,
                                   expected=f"a number: {spec.description}")
            values[spec.field] = None
            continue
        value, source, guessed = _number(section[spec.key], where, spec)
        values[spec.field] = value * spec.to_si
        sources[spec.field] = source
        if guessed:
            assumed.add(spec.field)

    rig = document.get("rig", {})
    synthetic = rig.get("synthetic", False)
    if not isinstance(synthetic, bool):
        raise RigDataError(where, f"{shown(synthetic)} is not true or false", key="[rig] synthetic")
    constants = RigConstants(name=str(rig.get("name", path.parent.name)), synthetic=synthetic,
                             sources=MappingProxyType(sources), assumed=frozenset(assumed),
                             rig_id=str(rig.get("rig_id", "")), **values)
    return constants, document


def read_design_choices(document: dict, where: str, sample_rate_Hz: float) -> DesignChoices:
    """The ``[design]`` table of a parsed ``rig.toml`` (:mod:`fes.choices`); the thesis's choice
    for every key it does not give.

    Parameters
    ----------
    document : dict
        The parsed ``rig.toml``.
    where : str
        The file as messages name it.
    sample_rate_Hz : float
        The rig's sample rate, which bounds the feedforward band.

    Returns
    -------
    DesignChoices
        The folder's design choices.

    Raises
    ------
    RigDataError
        For any fault, in one line naming the file, key, column or line, and what was expected.
    """
    def fault(problem: str, *, key: str | None = None,
              expected: str | None = None) -> RigDataError:
        return RigDataError(where, problem, key=key, expected=expected)

    return choices.read_design(document.get(_DESIGN_SECTION), fault, sample_rate_Hz)


def _listing_entries(document: dict, section: str, allowed: Iterable[str], where: str,
                     unknown: str, expected: str) -> Iterator[tuple[str, Any]]:
    """The entries of a listing table of ``rig.toml`` (``[identification]`` or
    ``[experiments]``), its ``description`` left out, each key checked as it is reached.

    Parameters
    ----------
    document : dict
        The parsed ``rig.toml``.
    section : str
        The table's name.
    allowed : iterable of str
        The keys the table may have besides ``description``.
    where : str
        The file as messages name it.
    unknown : str
        The problem an unknown key is (``"unknown key"``), before the "did you mean" hint.
    expected : str
        What an unknown key's message says is expected.

    Yields
    ------
    key : str
        An allowed key, in the table's order.
    value : Any
        Its value, not checked.

    Raises
    ------
    RigDataError
        If the section is not a table, or at the first key it does not allow.
    """
    allowed = tuple(allowed)
    table = document.get(section, {})
    if not isinstance(table, dict):
        raise RigDataError(where, f"[{section}] is not a table", key=section)
    for key, value in table.items():
        if key == "description":
            continue
        if key not in allowed:
            hint = choices.closest(key, allowed)
            raise RigDataError(where, unknown + (f"; did you mean '{hint}'?" if hint else ""),
                               key=f"[{section}] {key}", expected=expected)
        yield key, value


def _log_listing(document: dict, where: str) -> list[tuple[str, str, str]]:
    """(kind, role, relative file) for every log that ``rig.toml`` lists."""
    listing: list[tuple[str, str, str]] = []
    for role, files in _listing_entries(document, "identification", IDENTIFICATION_ROLES, where,
                                        "unknown key",
                                        "estimation = [...] and validation = [...]"):
        if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
            raise RigDataError(where, "not a list of file names", key=f"[identification] {role}",
                               expected='a list such as ["identification/rbs_1.csv"]')
        listing += [("identification", role, name) for name in files]
    for scenario, name in _listing_entries(document, "experiments", EXPERIMENT_SCENARIOS, where,
                                           "unknown experiment",
                                           "one of " + ", ".join(EXPERIMENT_SCENARIOS)):
        if not isinstance(name, str):
            raise RigDataError(where, "not a file name", key=f"[experiments] {scenario}",
                               expected='a file name such as "experiments/step.csv"')
        listing.append(("experiment", scenario, name))
    return listing


def _listed_path(root: Path, name: str, where: str, key: str) -> Path:
    """The file a ``rig.toml`` listing names, which must lie inside the data folder."""
    relative = Path(name)
    if relative.is_absolute() or name.startswith(("/", "\\")) or ":" in relative.parts[0]:
        raise RigDataError(where, f"'{name}' is an absolute path", key=key,
                           expected="a path relative to the data folder, inside it")
    if ".." in relative.parts:
        raise RigDataError(where, f"'{name}' leaves the data folder", key=key,
                           expected="a path inside the data folder (no '..')")
    if any(part.startswith(".") for part in relative.parts):
        raise RigDataError(where, f"'{name}' is a hidden file", key=key,
                           expected="a file whose path has no part starting with '.': the "
                                    "fingerprint, the cache and the published zip leave hidden "
                                    "files out")
    path = root / relative
    try:
        target = path.resolve(strict=False)
        if path.is_symlink():
            os.stat(path)  # Python 3.13's resolve no longer raises on a loop; stat does (ELOOP)
    except (RuntimeError, OSError) as error:
        if isinstance(error, OSError) and error.errno != errno.ELOOP:
            target = path.resolve(strict=False)
        else:
            raise RigDataError(where, f"'{name}' is a loop of symbolic links", key=key,
                               expected="a file inside the data folder") from None
    if path.is_symlink() and not path.exists():
        raise RigDataError(where, f"'{name}' is a symbolic link to nothing ({target})", key=key,
                           expected="a file inside the data folder")
    if path.exists() and not target.is_relative_to(root.resolve()):
        raise RigDataError(where, f"'{name}' is a link to a file outside the data folder",
                           key=key, expected="a file inside the data folder, so that its "
                                             "fingerprint covers what is analysed")
    return path


def fingerprint(directory: str | os.PathLike) -> str:
    """SHA-256 over ``rig.toml`` and the logs it lists, with their names: the folder's
    :attr:`DataFolder.fingerprint`.

    It decides whether a folder is the thesis reference data. Files the folder does not list
    (notes, other CSVs) and hidden files are not part of it. Line endings are normalised so that
    a checkout with CRLF endings gives the same value.

    Parameters
    ----------
    directory : str or os.PathLike
        The data folder.

    Returns
    -------
    str
        The fingerprint, 64 hexadecimal digits.

    Raises
    ------
    RigDataError
        If the folder is not a valid data folder.
    """
    return load(directory).fingerprint


def load(directory: str | os.PathLike | None = None) -> DataFolder:
    """Load and validate a data folder (see :func:`resolve_data_dir` for which one).

    Parameters
    ----------
    directory : str or os.PathLike or None, optional
        The data folder; ``None`` for ``FES_DATA``, else the reference data.

    Returns
    -------
    DataFolder
        The folder's constants, design choices, requirements and logs, validated, with its
        fingerprint.

    Raises
    ------
    RigDataError
        For any fault of the folder, with a one-line message.
    """
    root = resolve_data_dir(directory)
    if not root.is_dir():
        raise RigDataError(display_path(root), "data folder not found",
                           expected="a folder with rig.toml (set --data DIR or FES_DATA)")
    rig_path = root / RIG_FILE
    rig_display = display_path(rig_path)
    _listed_path(root, RIG_FILE, rig_display, RIG_FILE)  # no link out of the folder, no loop
    constants, document = read_constants(rig_path, rig_display)
    design = read_design_choices(document, rig_display, constants.sample_rate_Hz)
    settings = read_import_settings(document, rig_display)

    def fault(problem: str, *, key: str | None = None, expected: str | None = None):
        return RigDataError(rig_display, problem, key=key, expected=expected)

    wanted = requirements.read_requirements(document.get(_REQUIREMENTS_SECTION), fault)

    identification: list[Log] = []
    experiments: dict[str, Log] = {}
    seen: dict[str, str] = {}
    for kind, role, name in _log_listing(document, rig_display):
        key = f"[{kind if kind == 'identification' else 'experiments'}] {role}"
        path = _listed_path(root, name, rig_display, key)
        normal = path.resolve().as_posix() if path.exists() else path.as_posix()
        if normal in seen:
            raise RigDataError(rig_display, f"'{name}' is listed twice, also under "
                                            f"{seen[normal]}", key=key,
                               expected="each log in one role only (a validation record must "
                                        "not be an estimation record)")
        seen[normal] = key
        columns = IDENTIFICATION_COLUMNS if kind == "identification" else EXPERIMENT_COLUMNS
        log = read_log(path, columns, constants.sample_rate_Hz, name=name, kind=kind, role=role,
                       display=display_path(path), settings=settings)
        if kind == "identification":
            identification.append(log)
        else:
            experiments[role] = log
    identification.sort(key=lambda log: IDENTIFICATION_ROLES.index(log.role))

    if not identification and constants.nominal_process_gain_rad_per_A_s is None:
        raise RigDataError(rig_display, "missing",
                           key="[force_part] nominal_process_gain_rad_per_A_s",
                           expected="identification logs under [identification], or a nominal "
                                    "process model")
    gain = constants.nominal_process_gain_rad_per_A_s
    time_constant = constants.nominal_process_time_constant_s
    if (gain is None) != (time_constant is None):
        absent = ("nominal_process_time_constant_s" if time_constant is None
                  else "nominal_process_gain_rad_per_A_s")
        raise RigDataError(rig_display, "missing", key=f"[force_part] {absent}",
                           expected="both the nominal process gain and time constant, or neither")

    covered = [RIG_FILE] + [log.name for log in identification] + [
        log.name for log in experiments.values()]
    file_digests = {Path(name).as_posix(): file_digest(root / name) for name in covered}
    folder_fingerprint = combine_digests(sorted(file_digests.items(), key=lambda item: Path(item[0])))
    digests = folder_file_digests(root)
    is_reference = folder_fingerprint == reference_fingerprint()
    if not is_reference:
        design = choices.by_thesis_method(design)
    return DataFolder(directory=root, constants=constants, design=design, requirements=wanted,
                   identification=tuple(identification),
                   experiments=MappingProxyType(experiments), fingerprint=folder_fingerprint,
                   is_reference=is_reference, content_digest=combine_digests(digests),
                   file_digests=MappingProxyType(file_digests))
