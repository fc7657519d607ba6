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
    from Kp and Tp1 by eq. 3.22)."""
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

    Raises
    ------
    AnswerError
        If the answer is not of either shape, or a quantity is not a number.
    """
    return {name: _number_at(answer, path)
            for name, path in ANSWER_KEYS[answer_kind(answer)].items()}


def answer_rig_id(answer: Mapping[str, Any]) -> str:
    """The rig id the answer was computed on (``rig_id`` of identify's JSON, ``data.rig_id`` of
    report's), or ``""``."""
    data_part = answer.get("data")
    raw = data_part.get("rig_id", "") if isinstance(data_part, Mapping) else answer.get(
        "rig_id", "")
    return raw if isinstance(raw, str) else ""


def answer_logs(answer: Mapping[str, Any]) -> dict[str, str]:
    """The identification logs the answer was computed on, file to SHA-256 (``logs`` of
    identify's JSON, ``data.identification`` of report's); empty where it names none."""
    data_part = answer.get("data")
    listed = (data_part.get("identification") if isinstance(data_part, Mapping)
              else answer.get("logs"))
    if not isinstance(listed, list):
        return {}
    return {str(item.get("file")): item["sha256"] for item in listed
            if isinstance(item, Mapping) and isinstance(item.get("sha256"), str)}


def check_truth(truth: Any) -> None:
    """Refuse a truth document that :func:`write_truth` did not write.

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
    """The verdict as the command line prints it, and whether every quantity passed."""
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
    (written before it) and the teacher's seed ``label``."""
    from fes.folder import data

    check_truth_path(path, folder)
    written = data.load(folder)
    logs = {log.name: written.file_digests[log.name] for log in written.identification}
    target = Path(path).resolve()
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(json.dumps(truth_document(recipe, logs, label), indent=1) + "\n",
                      encoding="utf-8")
    return target


def read_json(path: str | Path) -> Any:
    """A JSON file as the grader reads it: UTF-8 (with or without a byte-order mark).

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
