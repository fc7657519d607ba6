"""The course kit: virtual rigs handed out without their answers, and graded against them.

A teacher makes one rig per student with ``python -m fes rig --out DIR --seed N --kp ... --truth
FILE``. The student's folder ``DIR`` then carries a **rig id** in every log and in ``rig.toml``,
and says that it is synthetic, but neither the command nor the truth (Kp, Tp1, friction, ...):
those go to ``FILE``, which the teacher keeps and which must lie outside the folder. The student
identifies and designs as the book shows and hands in ``python -m fes identify --data DIR
--json`` (or ``report --json``); ``python -m fes grade --truth FILE --answer ANSWER`` compares it
with the truth, quantity by quantity, with the tolerance it prints.

A course rig is **sealed** (:func:`sealed`): its rig id is random (:mod:`secrets`, 48 bits), and
its random streams come from a random seed of 128 bits that only the truth file keeps (the
``--seed`` of the command then only labels the rig in the truth file). Nothing in the folder can
be inverted to the truth faster than by identifying it: matching the logged command against the
streams of small seeds, or hashing candidate commands to the rig id, finds nothing. The truth file
also keeps the SHA-256 of each identification log, and :func:`grade` refuses an answer that does
not name the rig's id and its logs: one computed on a friend's rig, with the same truth, does not
pass by an edited rig id.
"""

from __future__ import annotations

import dataclasses
import json
import math
import secrets
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from fes.bench import virtual_rig
from fes.folder.choices import finite_float, shown

TRUTH_FORMAT = "fes course truth 2"
"""The format :func:`write_truth` writes; :func:`grade` also reads version 1 (rig ids from the
command, no log digests)."""
TRUTH_FORMATS = ("fes course truth 1", TRUTH_FORMAT)
SEED_BITS = 128
"""Bits of a sealed course rig's random seed."""
RIG_ID_BYTES = 6
"""Bytes of a sealed course rig's random id (12 hex digits)."""


def sealed(recipe: virtual_rig.RigRecipe) -> virtual_rig.RigRecipe:
    """The recipe as a course rig: a random seed of :data:`SEED_BITS` bits for its streams and a
    random id, both from :mod:`secrets`; its truth and excitation unchanged.

    Parameters
    ----------
    recipe
        The teacher's recipe (its seed only labels the rig in the truth file).

    Returns
    -------
    RigRecipe
        The sealed recipe; its :meth:`~fes.rig.RigRecipe.command` (with the random seed) makes
        the same logs again.
    """
    return dataclasses.replace(recipe, seed=secrets.randbits(SEED_BITS),
                               course_id=secrets.token_hex(RIG_ID_BYTES))
DEFAULT_TOLERANCE_PCT = 3.0
"""The default tolerance of :func:`grade`: a student's estimate within 3 % of the truth passes.
The virtual rig's own imperfections (friction, the driver, the encoder) leave the book's method
within about 1 % of Kp and Tp1 on a rig of the default recipe, so 3 % leaves room for a sound
method and fails a wrong one (a linear fit that ignores friction is typically 5 % or more off)."""


def truth_document(recipe: virtual_rig.RigRecipe, logs: Mapping[str, str] | None = None,
                   label: int | None = None) -> dict[str, Any]:
    """What the teacher keeps: the rig id, the command (with the seed that makes the logs
    again), the SHA-256 of each identification log (``logs``), the teacher's own seed
    (``label``), and every quantity a student estimates or designs from, in SI units (B and J
    from Kp and Tp1 by eq. 3.22).

    Parameters
    ----------
    recipe : virtual_rig.RigRecipe
        The rig's recipe: its truth, rig id, seed, spring and sample rate.
    logs : Mapping[str, str] or None, optional
        Identification log file to its SHA-256; None for none.
    label : int or None, optional
        The teacher's own seed, kept as a label.

    Returns
    -------
    dict
        The truth document (format :data:`TRUTH_FORMAT`), JSON-serialisable.
    """
    truth = recipe.truth
    return {
        "format": TRUTH_FORMAT,
        "rig_id": recipe.rig_id,
        "command": recipe.command(),
        "seed": recipe.seed,
        "label": label,
        "logs": dict(logs or {}),
        "truth": {
            "process_gain_rad_per_A_s": truth.process_gain_rad_per_A_s,
            "process_time_constant_s": truth.process_time_constant_s,
            "damping_N_m_s": truth.damping_N_m_s,
            "inertia_kg_m2": truth.inertia_kg_m2,
            "torque_constant_Nm_per_A": truth.torque_constant_Nm_per_A,
            "coulomb_friction_Nm": truth.coulomb_friction_Nm,
            "spring_constant_N_per_m": 1e3 * recipe.spring_constant_N_per_mm,
            "lead_m": truth.lead_m,
            "sample_rate_Hz": recipe.sample_rate_Hz,
        },
    }


GRADED = (
    ("process_gain_rad_per_A_s", "Kp", "rad/(A s)"),
    ("process_time_constant_s", "Tp1", "s"),
    ("damping_N_m_s", "B", "N m s"),
    ("inertia_kg_m2", "J", "kg m^2"),
)
"""The quantities :func:`grade` compares: the identification of section 3.3."""


class AnswerError(ValueError):
    """An answer (or a truth file) that cannot be graded, in one line naming the key."""


def _number_at(document: Mapping[str, Any], path: tuple[str, ...]) -> float | None:
    """The number at ``path`` of a JSON document, ``None`` where it is absent or ``null``.

    Raises
    ------
    AnswerError
        If something other than a finite number (a list, a string, a table) stands there.
    """
    node: Any = document
    for part in path[:-1]:
        node = node.get(part) if isinstance(node, Mapping) else None
        if node is None:
            return None
    raw = node.get(path[-1]) if isinstance(node, Mapping) else None
    if raw is None:
        return None
    value = finite_float(raw)
    if value is None:
        raise AnswerError(f"key {'.'.join(path)}: {shown(raw)} is not a number (expected the "
                          "number python -m fes identify --json writes there)")
    return value


ANSWER_KEYS = {
    "identify": {"process_gain_rad_per_A_s": ("model", "process_gain_rad_per_A_s"),
                 "process_time_constant_s": ("model", "process_time_constant_s"),
                 "damping_N_m_s": ("damping_N_m_s",), "inertia_kg_m2": ("inertia_kg_m2",)},
    "report": {"process_gain_rad_per_A_s": ("values", "ident.process_gain_rad_per_A_s"),
               "process_time_constant_s": ("values", "ident.process_time_constant_s"),
               "damping_N_m_s": ("values", "params.damping_N_m_s"),
               "inertia_kg_m2": ("values", "params.inertia_kg_m2")},
}
"""Where each graded quantity stands in the two documented answers: ``python -m fes identify
--json`` and ``python -m fes report --json``."""


def answer_kind(answer: Any) -> str:
    """``identify`` or ``report``: which documented JSON the answer is.

    Parameters
    ----------
    answer : Any
        The student's answer, as read from its JSON.

    Returns
    -------
    str
        ``"identify"`` or ``"report"``.

    Raises
    ------
    AnswerError
        If the answer is not a JSON object with a ``model`` table (identify) or a ``values``
        table (report).
    """
    expected = ("the JSON object of python -m fes identify --json (or report --json), "
                "computed on the rig's folder")
    if not isinstance(answer, Mapping):
        raise AnswerError(f"a JSON {type(answer).__name__}, not an object (expected {expected})")
    if isinstance(answer.get("model"), Mapping):
        return "identify"
    if isinstance(answer.get("values"), Mapping):
        return "report"
    raise AnswerError(f"a JSON object with neither a 'model' nor a 'values' table (expected "
                      f"{expected})")


def answer_values(answer: Mapping[str, Any]) -> dict[str, float | None]:
    """The graded quantities from a student's JSON: ``python -m fes identify --json`` (the model
    with friction) or ``python -m fes report --json`` (its ``values``); ``None`` for one it
    lacks.

    Parameters
    ----------
    answer : Mapping[str, Any]
        The student's answer, as read from its JSON.

    Returns
    -------
    dict
        Each key of :data:`GRADED` to the answer's number, or None where it lacks one.

    Raises
    ------
    AnswerError
        If the answer is not of either shape, or a quantity is not a number.
    """
    return {name: _number_at(answer, path)
            for name, path in ANSWER_KEYS[answer_kind(answer)].items()}


def answer_rig_id(answer: Mapping[str, Any]) -> str:
    """The rig id the answer was computed on (``rig_id`` of identify's JSON, ``data.rig_id`` of
    report's), or ``""``.

    Parameters
    ----------
    answer : Mapping[str, Any]
        The student's answer, as read from its JSON.

    Returns
    -------
    str
        The rig id, or ``""`` where the answer names none (or not as a string).
    """
    data_part = answer.get("data")
    raw = data_part.get("rig_id", "") if isinstance(data_part, Mapping) else answer.get(
        "rig_id", "")
    return raw if isinstance(raw, str) else ""


def answer_logs(answer: Mapping[str, Any]) -> dict[str, str]:
    """The identification logs the answer was computed on, file to SHA-256 (``logs`` of
    identify's JSON, ``data.identification`` of report's); empty where it names none.

    Parameters
    ----------
    answer : Mapping[str, Any]
        The student's answer, as read from its JSON.

    Returns
    -------
    dict
        Log file name to its SHA-256, for each listed log that has a string ``sha256``.
    """
    data_part = answer.get("data")
    listed = (data_part.get("identification") if isinstance(data_part, Mapping)
              else answer.get("logs"))
    if not isinstance(listed, list):
        return {}
    return {str(item.get("file")): item["sha256"] for item in listed
            if isinstance(item, Mapping) and isinstance(item.get("sha256"), str)}


def check_truth(truth: Any) -> None:
    """Refuse a truth document that :func:`write_truth` did not write.

    Parameters
    ----------
    truth : Any
        The truth document, as read from its JSON.

    Raises
    ------
    AnswerError
        If it is not such a document, or a graded truth is not a positive number.
    """
    if not isinstance(truth, Mapping) or truth.get("format") not in TRUTH_FORMATS:
        raise AnswerError("not a truth file of python -m fes rig --truth")
    if not isinstance(truth.get("rig_id"), str) or not truth["rig_id"]:
        raise AnswerError("key rig_id: missing (expected the rig id python -m fes rig wrote)")
    for key, _, _ in GRADED:
        value = _number_at(truth, ("truth", key))
        if value is None or not value > 0:
            raise AnswerError(f"key truth.{key}: missing or not a positive number")


@dataclass(frozen=True)
class Grade:
    """One graded quantity: the student's value, the truth, the relative error, the tolerance."""

    symbol: str
    unit: str
    answer: float | None
    truth: float
    tolerance_pct: float

    @property
    def error_pct(self) -> float:
        if self.answer is None or not math.isfinite(self.answer):
            return math.inf
        return 100.0 * abs(self.answer / self.truth - 1.0)

    @property
    def passed(self) -> bool:
        return self.error_pct <= self.tolerance_pct

    def line(self) -> str:
        if self.answer is None:
            return f"{self.symbol:4s} missing from the answer: fail"
        return (f"{self.symbol:4s} {self.answer:.5g} {self.unit} against the truth "
                f"{self.truth:.5g}: {self.error_pct:.2f} % off, tolerance "
                f"{self.tolerance_pct:g} %: {'pass' if self.passed else 'fail'}")


Verdict = Grade
"""The old name of :class:`Grade`, which :class:`fes.ledger.verdicts.Verdict` (a verdict on a
thesis conclusion) also had; kept for code written before."""


def grade(truth: Mapping[str, Any], answer: Mapping[str, Any],
          tolerance_pct: float = DEFAULT_TOLERANCE_PCT) -> tuple[Grade, ...]:
    """Each quantity of :data:`GRADED` of the answer against the truth document.

    Parameters
    ----------
    truth : Mapping[str, Any]
        The truth document of the rig.
    answer : Mapping[str, Any]
        The student's answer, as read from its JSON.
    tolerance_pct : float, optional
        The relative error (%) within which a quantity passes.

    Returns
    -------
    tuple of Grade
        One per quantity of :data:`GRADED`, in its order.

    Raises
    ------
    AnswerError
        If the truth document is not one :func:`truth_document` wrote (:func:`check_truth`);
        if the answer is not a JSON object of a documented shape (:func:`answer_values`); if it
        names no rig id, or another rig's; or if the truth keeps its logs' digests and the answer
        names none of them, or a log that is not the rig's.
    """
    check_truth(truth)
    values = answer_values(answer)
    answered_on = answer_rig_id(answer)
    if not answered_on:
        raise AnswerError("names no rig id (expected the rig_id that python -m fes identify "
                          "--json writes when run on the rig's folder)")
    if answered_on != truth["rig_id"]:
        raise AnswerError(f"the answer was computed on rig {answered_on}, the truth is of rig "
                          f"{truth['rig_id']}")
    expected_logs = truth.get("logs") or {}
    if expected_logs:
        logs = answer_logs(answer)
        if not logs:
            raise AnswerError("names no identification logs with their sha256 (expected the "
                              "JSON of python -m fes identify --json, which lists them)")
        foreign = sorted(name for name, digest in logs.items()
                         if digest not in set(expected_logs.values()))
        if foreign:
            raise AnswerError(f"the answer was computed on {foreign[0]}, which is not a log of "
                              f"rig {truth['rig_id']} (its content differs)")
    return tuple(Grade(symbol, unit, values[key], float(truth["truth"][key]),
                         float(tolerance_pct))
                 for key, symbol, unit in GRADED)


def grade_text(truth: Mapping[str, Any], answer: Mapping[str, Any],
               tolerance_pct: float = DEFAULT_TOLERANCE_PCT) -> tuple[str, bool]:
    """The verdict as the command line prints it, and whether every quantity passed.

    Parameters
    ----------
    truth : Mapping[str, Any]
        The truth document of the rig.
    answer : Mapping[str, Any]
        The student's answer, as read from its JSON.
    tolerance_pct : float, optional
        The relative error (%) within which a quantity passes.

    Returns
    -------
    text : str
        The verdict, one line per quantity and a closing count.
    passed : bool
        Whether every quantity is within tolerance.

    Raises
    ------
    AnswerError
        As :func:`grade` does.
    """
    verdicts = grade(truth, answer, tolerance_pct)
    lines = [f"rig {truth['rig_id']}: identification of section 3.3"]
    lines += ["  " + verdict.line() for verdict in verdicts]
    passed = all(verdict.passed for verdict in verdicts)
    lines.append(f"  {sum(v.passed for v in verdicts)} of {len(verdicts)} within tolerance: "
                 + ("pass" if passed else "fail"))
    return "\n".join(lines), passed


def check_truth_path(path: str | Path, folder: str | Path) -> None:
    """Refuse a truth file inside the student's ``folder``: the student would get the answer
    with the data (call it before writing either).

    Parameters
    ----------
    path : str or Path
        Where the truth file is to be written.
    folder : str or Path
        The student's folder.

    Raises
    ------
    ValueError
        If ``path`` lies inside ``folder``.
    """
    if Path(path).resolve().is_relative_to(Path(folder).resolve()):
        raise ValueError(f"{path}: the truth file must not lie inside the student's folder {folder}")


def write_truth(path: str | Path, recipe: virtual_rig.RigRecipe, folder: str | Path,
                label: int | None = None) -> Path:
    """Write the truth document to ``path``, which must lie outside the student's ``folder``
    (:func:`check_truth_path`), with the SHA-256 of each identification log the folder holds
    (written before it) and the teacher's seed ``label``.

    Parameters
    ----------
    path : str or Path
        Where to write the truth file; its parent folders are made.
    recipe : virtual_rig.RigRecipe
        The rig's recipe.
    folder : str or Path
        The student's folder, already written.
    label : int or None, optional
        The teacher's own seed, kept as a label.

    Returns
    -------
    Path
        The resolved path written.

    Raises
    ------
    ValueError
        If ``path`` lies inside ``folder`` (:func:`check_truth_path`).
    """
    check_truth_path(path, folder)
    document = folder_truth(recipe, folder, label)
    target = Path(path).resolve()
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(json.dumps(document, indent=1) + "\n", encoding="utf-8")
    return target


def read_json(path: str | Path) -> Any:
    """A JSON file as the grader reads it: UTF-8 (with or without a byte-order mark).

    Parameters
    ----------
    path : str or Path
        The JSON file.

    Returns
    -------
    Any
        The parsed JSON value.

    Raises
    ------
    AnswerError
        In one line: the file cannot be read, is UTF-16 or not UTF-8, is not JSON, or is nested
        too deeply to read.
    """
    try:
        content = Path(path).read_bytes()
    except OSError as error:
        raise AnswerError(f"cannot be read: {error.strerror}") from None
    if content[:2] in (b"\xff\xfe", b"\xfe\xff"):
        raise AnswerError("UTF-16 text (expected UTF-8 JSON, as python -m fes identify --json "
                          "writes it; save it as UTF-8)")
    try:
        text = content.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise AnswerError(f"not UTF-8 text: byte {error.start} (expected UTF-8 JSON)") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as error:
        raise AnswerError(f"not JSON: {error.msg} at line {error.lineno}, column "
                          f"{error.colno}") from None
    except RecursionError:
        raise AnswerError("not JSON that can be read: nested too deeply (expected the JSON of "
                          "python -m fes identify --json)") from None


# --- a class: one sealed rig per student of a roster, graded together ------------------------------

CLASS_TRUTH_FORMAT = "fes class truth 1"
"""The format of the teacher's truth file of a class (:func:`class_files`)."""
TRUTH_FILE = "teacher/truth.json"
"""Where :func:`class_files` puts the teacher's truth file, in the class folder."""
RIGS_FOLDER = "rigs"
HANDOUT_FOLDER = "handout"
GRADEBOOK = "gradebook.csv"
SUMMARY = "summary.txt"
DEFAULT_SPREAD_PCT = 20.0
"""How far (per cent, either way, uniformly) a class's rigs' Kp and Tp1 are drawn around the
recipe's: every student identifies another stage, so a friend's numbers do not pass."""


def _ownership(command: str, thing: str, manifest: str):
    from fes import export

    return export.Ownership(command, thing, manifest, f"{command} manifest 1")


CLASS_OWNER = _ownership("fes class", "a class", "fes-class.json")
"""``fes class`` owns its folder through this manifest (:func:`fes.export.write_owned`)."""
GRADES_OWNER = _ownership("fes grade", "a gradebook", "fes-grades.json")


@dataclass(frozen=True)
class Student:
    """One row of a roster: the name, an optional id, and the folder (and zip) name of the
    student's rig, made from the id or else the name."""

    name: str
    student_id: str
    folder: str
    line: int


def _folder_name(text: str) -> str:
    """A file name from a name or id: ASCII letters and digits, lower case, ``-`` between."""
    import re
    import unicodedata

    ascii_text = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode()
    return re.sub(r"[^a-z0-9]+", "-", ascii_text.lower()).strip("-")[:60]


def read_roster(path: str | Path) -> tuple[Student, ...]:
    """The students of a roster CSV: a header row with a ``name`` column (and optionally an
    ``id`` column), then one student per row; blank rows are skipped.

    Parameters
    ----------
    path : str or Path
        The roster CSV file.

    Returns
    -------
    tuple of Student
        One per student, in the file's order.

    Raises
    ------
    fes.data.RigDataError
        In one line naming the file, the line and the fault: a file that cannot be read or is
        not UTF-8, no ``name`` column, a row with more fields than the header, an empty name,
        a name or id (or the folder made from it) that an earlier row has, or no student.
    """
    import csv
    import io

    from fes.data import RigDataError

    expected_header = "a header row with a 'name' column, and optionally an 'id' column"
    try:
        content = Path(path).read_bytes()
    except OSError as error:
        raise RigDataError(path, f"cannot be read: {error.strerror or error}") from None
    try:
        text = content.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise RigDataError(path, f"not UTF-8 text (byte {error.start})",
                           expected="a CSV file saved as UTF-8") from None
    reader = csv.reader(io.StringIO(text, newline=""), strict=True)
    students: list[Student] = []
    seen: dict[str, dict[str, int]] = {"name": {}, "id": {}, "folder": {}}
    header: list[str] | None = None
    try:
        for row in reader:
            line = reader.line_num
            if not any(field.strip() for field in row):
                continue
            if header is None:
                header = [field.strip().lower() for field in row]
                if "name" not in header:
                    raise RigDataError(path, "no 'name' column in the header row", line=line,
                                       expected=expected_header)
                continue
            if len(row) > len(header):
                raise RigDataError(path, f"{len(row)} fields, the header names {len(header)}",
                                   line=line, expected="one field per column of the header")
            values = dict(zip(header, (field.strip() for field in row)))
            name = " ".join(values.get("name", "").split())
            if not name:
                raise RigDataError(path, "the name is empty", column="name", line=line,
                                   expected="every student's name")
            student_id = values.get("id", "")
            folder = _folder_name(student_id or name) or f"student-{line}"
            for kind, value in (("name", name.casefold()), ("id", student_id.casefold()),
                                ("folder", folder)):
                if value and value in seen[kind]:
                    what = {"name": f"the name {name!r}", "id": f"the id {student_id!r}",
                            "folder": f"the folder name {folder!r} (made from "
                                      f"{student_id or name!r})"}[kind]
                    raise RigDataError(path, f"{what} is also that of line {seen[kind][value]}",
                                       column="name" if kind != "id" else "id", line=line,
                                       expected="each student once, with names that differ "
                                                "in more than case, spaces or punctuation")
                if value:
                    seen[kind][value] = line
            students.append(Student(name, student_id, folder, line))
    except csv.Error as error:
        raise RigDataError(path, f"not a CSV file that can be read: {error}",
                           line=reader.line_num, expected=expected_header) from None
    if not students:
        raise RigDataError(path, "no students", expected=f"{expected_header}, then one row per "
                                                         "student")
    return tuple(students)


def student_readme(folder: str = "", rig_id: str = "") -> str:
    """The README of a class for its students: what the rig is, what to do, what to hand in
    (for one student's ``folder`` and ``rig_id``, or for the class).

    Parameters
    ----------
    folder : str, optional
        The student's folder name; empty for the class's README.
    rig_id : str, optional
        The student's rig id.

    Returns
    -------
    str
        The README, in Markdown.
    """
    own = folder or "<your folder>"
    what = (f"This folder, `{folder}`, is your own virtual rig, rig id `{rig_id}`"
            if folder else "Each of you gets an own virtual rig, a folder in a zip")
    return "\n".join([
        "# Your course rig", "",
        f"{what}: the identification logs (random binary current, motor angle) of one "
        "ball-screw stage of the FES thesis companion, made by its virtual bench. The stage's "
        "true parameters are not in the folder; every student's stage differs.", "",
        "1. Install the companion (its README), unzip your folder and check it:",
        f"   `python -m fes check --data {own}`",
        "2. Identify the stage as section 3.3 of the book does (Kp, Tp1, then B and J), in a "
        "notebook of your own or with the companion's functions.",
        "3. Hand in the identification of your own folder, as a file named after the folder:",
        f"   `python -m fes identify --data {own} --json > {own}.json`", "",
        "The answer names your rig id and the digests of the logs it was computed on: an answer "
        "computed on another folder, or on edited logs, is refused. It is graded quantity by "
        "quantity (Kp, Tp1, B, J) against the truth, within the tolerance your teacher sets.", ""])


def _zip_bytes(files: Mapping[str, bytes]) -> bytes:
    """A zip of ``files`` (archive name to content), the same bytes for the same files."""
    import io
    import zipfile

    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as bundle:
        for name, content in sorted(files.items()):
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            bundle.writestr(info, content)
    return buffer.getvalue()


def folder_truth(recipe: virtual_rig.RigRecipe, folder: str | Path,
                 label: int | None = None) -> dict[str, Any]:
    """The truth document of the sealed rig written to ``folder``, with the SHA-256 of each
    identification log as the folder holds it (:func:`truth_document`).

    Parameters
    ----------
    recipe : virtual_rig.RigRecipe
        The sealed rig's recipe.
    folder : str or Path
        The folder it was written to.
    label : int or None, optional
        The teacher's own seed, kept as a label.

    Returns
    -------
    dict
        The truth document, with the digests of the folder's identification logs.
    """
    from fes import data

    written = data.load(folder)
    logs = {log.name: written.file_digests[log.name] for log in written.identification}
    return truth_document(recipe, logs, label)


def class_files(students: tuple[Student, ...], recipe: virtual_rig.RigRecipe,
                spread_pct: float = DEFAULT_SPREAD_PCT, experiments: bool = False,
                tolerance_pct: float = DEFAULT_TOLERANCE_PCT,
                progress=None) -> dict[str, bytes]:
    """Every file of a class folder, by relative path: for each student a sealed rig
    (:func:`sealed`) under ``rigs/<folder>/`` with its README, the same as a zip under
    ``handout/<folder>.zip``; the teacher's truth file :data:`TRUTH_FILE` (each rig's
    :func:`truth_document`, with the student's name and id); the students' ``README.md``.

    Each rig's Kp and Tp1 are drawn (:mod:`secrets`) uniformly within ``spread_pct`` per cent
    of the recipe's; the rest of the truth and the excitation (its record length too) are the
    recipe's. The logs are made by the virtual bench as ``python -m fes rig --truth`` makes
    them (:func:`fes.lab.write_data_folder`); ``experiments`` adds chapter 5's.

    Parameters
    ----------
    students : tuple of Student
        The roster (:func:`read_roster`).
    recipe : virtual_rig.RigRecipe
        The recipe every rig is drawn from.
    spread_pct : float, optional
        The half-width (%) of the uniform draw of each rig's Kp and Tp1 around the recipe's.
    experiments : bool, optional
        Whether the rigs also get chapter 5's experiment logs.
    tolerance_pct : float, optional
        The grading tolerance (%) kept in the class truth file.
    progress : callable or None, optional
        Called as ``progress(number, student)`` after each rig is made; None for silence.

    Returns
    -------
    dict
        Relative path to file content (bytes), for every file of the class folder.
    """
    import tempfile

    from fes import lab

    draw = secrets.SystemRandom()
    truth = recipe.truth
    entries, files = [], {}
    with tempfile.TemporaryDirectory() as scratch:
        for number, student in enumerate(students, start=1):
            spread = spread_pct / 100.0
            drawn = dataclasses.replace(truth, **{
                "process_gain_rad_per_A_s": truth.process_gain_rad_per_A_s
                * draw.uniform(1 - spread, 1 + spread),
                "process_time_constant_s": truth.process_time_constant_s
                * draw.uniform(1 - spread, 1 + spread)})
            rig_recipe = sealed(dataclasses.replace(recipe, truth=drawn))
            folder = Path(scratch) / student.folder
            lab.write_data_folder(folder, rig_recipe, experiments=experiments, hide_truth=True)
            (folder / "README.md").write_text(student_readme(student.folder, rig_recipe.rig_id),
                                              encoding="utf-8")
            document = folder_truth(rig_recipe, folder, label=number)
            entries.append({"name": student.name, "id": student.student_id,
                            "folder": student.folder, **document})
            content = {path.relative_to(folder).as_posix(): path.read_bytes()
                       for path in sorted(folder.rglob("*")) if path.is_file()}
            for name, data_bytes in content.items():
                files[f"{RIGS_FOLDER}/{student.folder}/{name}"] = data_bytes
            files[f"{HANDOUT_FOLDER}/{student.folder}.zip"] = _zip_bytes(
                {f"{student.folder}/{name}": data_bytes for name, data_bytes in content.items()})
            if progress is not None:
                progress(number, student)
    class_truth = {"format": CLASS_TRUTH_FORMAT, "tolerance_pct": float(tolerance_pct),
                   "spread_pct": float(spread_pct), "students": entries}
    files[TRUTH_FILE] = (json.dumps(class_truth, indent=1) + "\n").encode()
    files["README.md"] = student_readme().encode()
    return files


def check_class_truth(document: Any) -> None:
    """Refuse a class truth file that :func:`class_files` did not write.

    Parameters
    ----------
    document : Any
        The class truth document, as read from its JSON.

    Raises
    ------
    AnswerError
        If it is not such a document, or one of its rigs' truths is not (:func:`check_truth`).
    """
    if not isinstance(document, Mapping) or document.get("format") != CLASS_TRUTH_FORMAT:
        raise AnswerError(f"not a class truth file of python -m fes class (expected "
                          f"{TRUTH_FILE} of the class folder)")
    students = document.get("students")
    if not isinstance(students, list) or not students:
        raise AnswerError("key students: missing or empty (expected one entry per student)")
    for index, entry in enumerate(students):
        try:
            check_truth(entry)
            if not isinstance(entry.get("folder"), str) or not entry["folder"]:
                raise AnswerError("key folder: missing")
        except AnswerError as error:
            raise AnswerError(f"students[{index}]: {error}") from None


def class_member(truth: Mapping[str, Any], answer: Any) -> Mapping[str, Any]:
    """The truth of the class's rig that ``answer`` names (its rig id).

    Parameters
    ----------
    truth : Mapping[str, Any]
        The class truth document.
    answer : Any
        The student's answer, as read from its JSON.

    Returns
    -------
    Mapping[str, Any]
        The student's entry of the class truth, a truth document of that rig.

    Raises
    ------
    AnswerError
        If the class truth is not one :func:`class_files` wrote, or no rig of the class has the
        answer's rig id.
    """
    check_class_truth(truth)
    rig_id = answer_rig_id(answer) if isinstance(answer, Mapping) else ""
    for entry in truth["students"]:
        if entry["rig_id"] == rig_id:
            return entry
    raise AnswerError(f"no rig of this class has the answer's rig id {rig_id or '(none)'} "
                      "(expected python -m fes identify --json of a rig of the class)")


@dataclass(frozen=True)
class GradeRow:
    """One student's line of the gradebook."""

    name: str
    student_id: str
    folder: str
    rig_id: str
    result: str
    """``pass`` (every quantity within tolerance), ``fail``, ``missing`` (no answer file) or
    ``refused`` (an answer that cannot be graded: another rig's, another shape, not JSON)."""
    verdicts: tuple[Verdict, ...] = ()
    note: str = ""


def grade_class(truth: Mapping[str, Any], answers: str | Path,
                tolerance_pct: float | None = None) -> tuple[tuple[GradeRow, ...], tuple[str, ...]]:
    """Grade the folder of answers of a class: ``<folder>.json`` for each student of the class
    truth (:func:`check_class_truth`), with :func:`grade`.

    Parameters
    ----------
    truth
        The class truth document.
    answers
        The folder of answer files.
    tolerance_pct
        The relative tolerance; default the one the class was made with.

    Returns
    -------
    tuple of GradeRow
        One per student, in the roster's order.
    tuple of str
        The answer files that are no student's (not graded).
    """
    check_class_truth(truth)
    tolerance = float(truth.get("tolerance_pct", DEFAULT_TOLERANCE_PCT)
                      if tolerance_pct is None else tolerance_pct)
    folder = Path(answers)
    rows = []
    for entry in truth["students"]:
        path = folder / f"{entry['folder']}.json"
        common = (str(entry.get("name", "")), str(entry.get("id", "")), entry["folder"],
                  entry["rig_id"])
        if not path.is_file():
            rows.append(GradeRow(*common, "missing", note=f"no {path.name}"))
            continue
        try:
            verdicts = grade(entry, read_json(path), tolerance)
        except AnswerError as error:
            rows.append(GradeRow(*common, "refused", note=f"{path.name}: {error}"))
            continue
        rows.append(GradeRow(*common, "pass" if all(v.passed for v in verdicts) else "fail",
                             verdicts))
    known = {f"{entry['folder']}.json" for entry in truth["students"]}
    unmatched = tuple(sorted(p.name for p in folder.iterdir() if p.name not in known))
    return tuple(rows), unmatched


def gradebook_csv(rows: tuple[GradeRow, ...], tolerance_pct: float) -> str:
    """The gradebook: one row per student, for each quantity of :data:`GRADED` its verdict
    (``pass`` or ``fail`` within the tolerance) and the relative error in per cent.

    Parameters
    ----------
    rows : tuple of GradeRow
        The graded students (:func:`grade_class`).
    tolerance_pct : float
        The tolerance (%) the rows were graded with, written on every row.

    Returns
    -------
    str
        The CSV text, with a header row.
    """
    import csv
    import io

    columns = ["name", "id", "folder", "rig_id", "result"]
    for _, symbol, _ in GRADED:
        columns += [symbol, f"{symbol} error %"]
    columns += ["tolerance %", "note"]
    table = io.StringIO()
    writer = csv.writer(table, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        cells = [row.name, row.student_id, row.folder, row.rig_id, row.result]
        by_symbol = {verdict.symbol: verdict for verdict in row.verdicts}
        for _, symbol, _ in GRADED:
            verdict = by_symbol.get(symbol)
            if verdict is None:
                cells += ["", ""]
            else:
                error = verdict.error_pct
                cells += ["pass" if verdict.passed else "fail",
                          f"{error:.3f}" if math.isfinite(error) else "missing"]
        cells += [f"{tolerance_pct:g}", row.note]
        writer.writerow(cells)
    return table.getvalue()


def class_summary(rows: tuple[GradeRow, ...], unmatched: tuple[str, ...],
                  tolerance_pct: float) -> str:
    """A few lines: how many passed, failed, handed in nothing or an answer that was refused;
    each quantity's passes; the refused and the unmatched files.

    Parameters
    ----------
    rows : tuple of GradeRow
        The graded students (:func:`grade_class`).
    unmatched : tuple of str
        The answer files that are no student's.
    tolerance_pct : float
        The tolerance (%) the rows were graded with.

    Returns
    -------
    str
        The summary, newline-terminated.
    """
    counts = {result: sum(row.result == result for row in rows)
              for result in ("pass", "fail", "missing", "refused")}
    graded = [row for row in rows if row.verdicts]
    lines = [f"{len(rows)} students: {counts['pass']} pass, {counts['fail']} fail, "
             f"{counts['missing']} handed in nothing, {counts['refused']} refused "
             f"(tolerance {tolerance_pct:g} %)"]
    if graded:
        lines.append("  within tolerance, of the " + f"{len(graded)} graded: " + ", ".join(
            f"{symbol} {sum(v.passed for row in graded for v in row.verdicts if v.symbol == symbol)}"
            for _, symbol, _ in GRADED))
    for row in rows:
        if row.result in ("refused", "missing"):
            lines.append(f"  {row.result}: {row.name} ({row.folder}): {row.note}")
    if unmatched:
        lines.append("  not graded, no student's file: " + ", ".join(unmatched))
    return "\n".join(lines) + "\n"
