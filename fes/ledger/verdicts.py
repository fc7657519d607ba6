"""A verdict on each conclusion of thesis section 6.1, by a written rule on the ledger.

Section 6.1 of the thesis draws its conclusions in a few sentences. :data:`CONCLUSIONS` names
each conclusion and the registered claims it rests on; :func:`thesis_conclusions` gives each a
verdict by :data:`VERDICT_RULE` from the claims' outcomes and bases on this build's ledger, and
says what the verdict rests on (our position loop, the synthetic bench, the calibration). The
verdicts concern the thesis's bench, and are drawn only on its reference data.
"""

from __future__ import annotations

from dataclasses import dataclass

from fes import claims

SUPPORTED, NOT_SUPPORTED, CANNOT_TELL = "supported", "not supported", "cannot tell"

VERDICT_RULE = (
    "A conclusion's verdict follows from the registered claims it rests on. It is 'not "
    "supported' where a claim whose basis is independent or a requirement differs; 'supported' "
    "where at least one such claim agrees and none differs; and 'cannot tell' where every claim "
    "behind it is calibrated, a construction, on the synthetic bench, or only consistent with the "
    "reconstruction's interval: those cannot confirm or refute a result of the bench. A verdict "
    "names what its deciding claims rest on: our position loop, where the thesis's is not given.")
"""The rule :func:`verdict_of` applies (chapter 6 states it)."""

DECIDING_BASES = ("independent", "requirement")
"""The bases whose claims can decide a verdict."""


@dataclass(frozen=True)
class Conclusion:
    """A conclusion of the thesis, where it is drawn, and the claims it rests on."""

    conclusion: str
    where: str
    claims: tuple[str, ...]


CONCLUSIONS: tuple[Conclusion, ...] = (
    Conclusion("The coefficients of the model are estimated by system identification from "
               "experimental data.", "section 6.1",
               ("ident.process_gain", "ident.time_constant", "ident.vaf", "ident.validation")),
    Conclusion("The closed loop under the effect of uncertainties is analysed in simulation "
               "(its responses similar to the nominal ones, its input admissible).",
               "section 6.1 (from 5.1)",
               ("sim.uncertain_unstable_runs", "sim.uncertain_similar",
                "sim.uncertain_input_admissible")),
    Conclusion("The closed loop is robustly stable and tolerates the defined uncertainty "
               "levels.", "section 6.1 (from 4.7.3)",
               ("robust.printed.robustly_stable", "robust.ours.robustly_stable")),
    Conclusion("The controller achieves robust performance.", "section 4.7.3",
               ("robust.printed.rp_achieved", "robust.ours.rp_achieved")),
    Conclusion("The H-infinity controller rejects the disturbance of the position part's motion "
               "with the desired performance.", "section 6.1",
               ("req.tracking_error", "req.steady_state_error", "req.force_at_speed",
                "req.bandwidth")),
    Conclusion("The surplus force from the axial motion is highly eliminated by the proposed "
               "feedforward.", "section 6.1",
               ("sim.feedforward_highly_eliminated", "sim.feedforward_5mm",
                "sim.feedforward_10mm")),
    Conclusion("The feedforward contributes to the disturbance rejection in simulation.",
               "section 6.1", ("sim.feedforward_5mm", "sim.feedforward_10mm")),
    Conclusion("The feedforward contributes to the disturbance rejection in real-time "
               "operation.", "section 6.1",
               ("exp.feedforward_5mm", "exp.feedforward_10mm", "exp.feedforward_5mm_recovery",
                "exp.feedforward_10mm_recovery")),
    Conclusion("The simulation and experimental results show the efficacy of the robust force "
               "feedback and the feedforward together, with model uncertainties and on the "
               "identified system.", "section 6.1",
               ("sim.uncertain_unstable_runs", "sim.uncertain_similar", "req.tracking_error",
                "sim.feedforward_5mm", "exp.disturbance_5mm_deviation",
                "exp.disturbance_recovery", "exp.feedforward_5mm")),
)
"""Every conclusion sentence of thesis section 6.1 (and the robust-performance result of 4.7.3,
which chapter 6 also weighs), with the claims it rests on."""


@dataclass(frozen=True)
class Verdict:
    """One conclusion, our verdict on it, the claims behind it and what the verdict rests on."""

    conclusion: str
    where: str
    verdict: str
    claims: tuple[str, ...]
    rests_on: tuple[str, ...]
    reason: str


def verdict_of(results: tuple[claims.ClaimResult, ...]) -> tuple[str, tuple[str, ...], str]:
    """The verdict :data:`VERDICT_RULE` gives a conclusion from the results of its claims.

    Parameters
    ----------
    results
        The ledger's results for the claims the conclusion rests on.

    Returns
    -------
    tuple
        (verdict, what the deciding claims rest on, a one-sentence reason).
    """
    deciding = [r for r in results if r.claim.basis in DECIDING_BASES
                and r.outcome in ("reproduced", "differs")]
    differing = [r for r in deciding if r.outcome == "differs"]
    agreeing = [r for r in deciding if r.outcome == "reproduced"]
    others = sorted({r.claim.basis for r in results if r.claim.basis not in DECIDING_BASES}
                    | ({"consistent"} if any(r.outcome == "consistent" for r in results)
                       else set()))
    if differing:
        verdict = NOT_SUPPORTED
        behind = differing
        reason = "differs: " + "; ".join(_describe(r) for r in differing)
    elif agreeing:
        verdict = SUPPORTED
        behind = agreeing
        reason = "agrees: " + "; ".join(_describe(r) for r in agreeing)
    else:
        verdict = CANNOT_TELL
        behind = []
        reason = ("every claim behind it is " + ", ".join(others or ["without a value"])
                  + ": " + "; ".join(_describe(r) for r in results))
    rests_on = sorted({"our position loop" for r in behind if r.claim.assumes}
                      | ({f"{basis} claims" for basis in others} if verdict == CANNOT_TELL
                         else set()))
    return verdict, tuple(rests_on), reason


def _describe(result: claims.ClaimResult) -> str:
    """A claim's comparison in a few words: quantity, ours, the thesis's, outcome and basis."""
    claim = result.claim
    unit = f" {claim.unit}" if claim.unit else ""
    ours = "no value" if result.ours is None else f"ours {result.ours_text}{unit}"
    return (f"{claim.id} ({ours} against {claims.thesis_text(claim.relation, claim.printed, claim.unit)};"
            f" {result.outcome}, {claim.basis})")


def thesis_conclusions(ledger: claims.Ledger) -> tuple[Verdict, ...]:
    """The verdicts on :data:`CONCLUSIONS` for this build's ledger.

    Parameters
    ----------
    ledger
        The claims compared on the thesis reference data.

    Returns
    -------
    tuple of Verdict
        One per conclusion, in the thesis's order.

    Raises
    ------
    KeyError
        If a conclusion names a claim the registry does not hold.
    """
    found = []
    for conclusion in CONCLUSIONS:
        results = tuple(ledger[claim_id] for claim_id in conclusion.claims)
        verdict, rests_on, reason = verdict_of(results)
        found.append(Verdict(conclusion.conclusion, conclusion.where, verdict,
                             conclusion.claims, rests_on, reason))
    return tuple(found)
