"""The course kit: virtual rigs handed out without their answers, and graded against them.

A teacher makes one rig per student with ``python -m fes rig --out DIR --seed N --kp ... --truth
FILE``. The student's folder ``DIR`` then carries a **rig id** in every log and in ``rig.toml``,
and says that it is synthetic, but neither the command nor the truth (Kp, Tp1, friction, ...):
those go to ``FILE``, which the teacher keeps and which must lie outside the folder. The student
identifies and designs as the book shows and hands in ``python -m fes identify --data DIR
--json`` (or ``report --json``); ``python -m fes grade --truth FILE --answer ANSWER`` compares it
with the truth, quantity by quantity, with the tolerance it prints.

The rig id (:attr:`fes.rig.RigRecipe.rig_id`) is a digest of the command that made the rig, so two students with different seeds or
truths get different ids, and a truth file names the one folder it belongs to.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from fes import rig as virtual_rig

TRUTH_FORMAT = "fes course truth 1"
DEFAULT_TOLERANCE_PCT = 3.0
"""The default tolerance of :func:`grade`: a student's estimate within 3 % of the truth passes.
The virtual rig's own imperfections (friction, the driver, the encoder) leave the book's method
within about 1 % of Kp and Tp1 on a rig of the default recipe, so 3 % leaves room for a sound
method and fails a wrong one (a linear fit that ignores friction is typically 5 % or more off)."""


def truth_document(recipe: virtual_rig.RigRecipe) -> dict[str, Any]:
    """What the teacher keeps: the rig id, the command, and every quantity a student estimates
    or designs from, in SI units (B and J from Kp and Tp1 by eq. 3.22)."""
    truth = recipe.truth
    return {
        "format": TRUTH_FORMAT,
        "rig_id": recipe.rig_id,
        "command": recipe.command(),
        "seed": recipe.seed,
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


def answer_values(answer: Mapping[str, Any]) -> dict[str, float]:
    """The graded quantities from a student's JSON: ``python -m fes identify --json`` (the model
    with friction) or ``python -m fes report --json`` (its ``values``)."""
    if "model" in answer and isinstance(answer["model"], Mapping):
        model = answer["model"]
        return {"process_gain_rad_per_A_s": model.get("process_gain_rad_per_A_s"),
                "process_time_constant_s": model.get("process_time_constant_s"),
                "damping_N_m_s": answer.get("damping_N_m_s"),
                "inertia_kg_m2": answer.get("inertia_kg_m2")}
    values = answer.get("values", {})
    return {"process_gain_rad_per_A_s": values.get("ident.process_gain_rad_per_A_s"),
            "process_time_constant_s": values.get("ident.process_time_constant_s"),
            "damping_N_m_s": values.get("params.damping_N_m_s"),
            "inertia_kg_m2": values.get("params.inertia_kg_m2")}


def answer_rig_id(answer: Mapping[str, Any]) -> str:
    """The rig id the answer was computed on (``data.rig_id`` of either JSON), or ``""``."""
    data_part = answer.get("data")
    if isinstance(data_part, Mapping):
        return str(data_part.get("rig_id", ""))
    return str(answer.get("rig_id", ""))


@dataclass(frozen=True)
class Verdict:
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


def grade(truth: Mapping[str, Any], answer: Mapping[str, Any],
          tolerance_pct: float = DEFAULT_TOLERANCE_PCT) -> tuple[Verdict, ...]:
    """Each quantity of :data:`GRADED` of the answer against the truth document.

    Raises
    ------
    ValueError
        If the truth document is not one :func:`truth_document` wrote, or the answer was computed
        on another rig (its rig id differs).
    """
    if truth.get("format") != TRUTH_FORMAT:
        raise ValueError("not a truth file of python -m fes rig --truth")
    answered_on = answer_rig_id(answer)
    if answered_on and answered_on != truth["rig_id"]:
        raise ValueError(f"the answer was computed on rig {answered_on}, the truth is of rig "
                         f"{truth['rig_id']}")
    values = answer_values(answer)
    return tuple(Verdict(symbol, unit, None if values.get(key) is None else float(values[key]),
                         float(truth["truth"][key]), float(tolerance_pct))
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


def write_truth(path: str | Path, recipe: virtual_rig.RigRecipe, folder: str | Path) -> Path:
    """Write the truth document to ``path``, which must lie outside the student's ``folder``
    (:func:`check_truth_path`)."""
    check_truth_path(path, folder)
    target = Path(path).resolve()
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(json.dumps(truth_document(recipe), indent=1) + "\n", encoding="utf-8")
    return target
