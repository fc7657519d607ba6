"""A verdict on each conclusion of thesis section 6.1, from our computed values.

Section 6.1 of the thesis draws six conclusions. For each, :func:`thesis_conclusions` says
whether our results on the reference data support it, do not support it, or cannot tell, names
the values and claims behind the verdict, and gives the reason in one sentence. The verdicts are
rules on the values, written here once, so that chapter 6 states them for whatever the values
are; they concern the thesis's bench, and are drawn only on its reference data.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

SUPPORTED, NOT_SUPPORTED, CANNOT_TELL = "supported", "not supported", "cannot tell"


@dataclass(frozen=True)
class Verdict:
    """One conclusion of section 6.1, our verdict on it, and what the verdict rests on."""

    conclusion: str
    verdict: str
    claims: tuple[str, ...]
    reason: str


def thesis_conclusions(values: Mapping[str, float]) -> tuple[Verdict, ...]:
    """The verdicts on section 6.1 for our values by dotted key (all groups computed)."""
    v = values
    rs_printed, rs_ours = v["robust.printed.rs_margin_lower_pct"], v["robust.ours.rs_margin_lower_pct"]
    rp_printed = v["robust.printed.rp_margin_pct"]
    rp_ours_low, rp_ours_high = v["robust.ours.rp_margin_pct"], v["robust.ours.rp_margin_upper_pct"]
    ff = [v[f"sim.feedforward_{m}_deviation_ratio"] for m in ("5mm", "10mm")]
    ff_exp = [v.get(f"exp.feedforward_{m}_deviation_ratio") for m in ("5mm", "10mm")]
    ff_all = ff + [x for x in ff_exp if x is not None]
    largest_cut = 100.0 * (1.0 - min(ff_all))
    smallest_cut = 100.0 * (1.0 - max(ff_all))
    robust_performance = (
        NOT_SUPPORTED if rp_printed < 100.0 and rp_ours_high < 100.0 else
        CANNOT_TELL if rp_printed < 100.0 or rp_ours_low < 100.0 else SUPPORTED)
    requirements_met = (v["req.max_force_error_N"] <= 150.0
                        and v["req.steady_state_error_N"] <= 20.0)
    return (
        Verdict("The coefficients of the model are estimated by system identification from "
                "experimental data.", CANNOT_TELL,
                ("ident.process_gain", "ident.time_constant", "ident.vaf"),
                "the thesis's measurements are not published; on our synthetic records the "
                "method recovers a truth we set to the thesis's values, which tests the method, "
                "not the bench"),
        Verdict("The closed loop is robustly stable and tolerates the defined uncertainty "
                "levels.", SUPPORTED if min(rs_printed, rs_ours) > 100.0 else NOT_SUPPORTED,
                ("robust.printed.rs_margin_lower_pct", "robust.ours.rs_margin_lower_pct"),
                f"the mu upper bound guarantees stability up to {rs_printed:.0f} % (the printed "
                f"controller) and {rs_ours:.0f} % (ours) of the uncertainty box"),
        Verdict("The controller achieves robust performance (section 4.7.3).", robust_performance,
                ("robust.printed.rp_margin_pct", "robust.ours.rp_margin_pct"),
                f"the printed controller's performance margin is {rp_printed:.1f} %"
                + (", below 100 %" if rp_printed < 100.0 else "")
                + f"; ours lies between {rp_ours_low:.2f} % and {rp_ours_high:.2f} %"
                + (", a bracket that straddles 100 % and so can neither confirm nor refute it"
                   if rp_ours_low < 100.0 <= rp_ours_high else "")),
        Verdict("The H-infinity controller rejects the disturbance of the position part's motion "
                "with the desired performance.",
                SUPPORTED if requirements_met else NOT_SUPPORTED,
                ("req.tracking_error", "req.steady_state_error", "req.force_at_speed"),
                f"in simulation the force error after the step disturbances stays within "
                f"{v['req.max_force_error_N']:.1f} N "
                f"(at most 150 N) and the steady-state error is "
                f"{v['req.steady_state_error_N']:.1f} N (at most 20 N); the force held at full "
                f"speed, {v['req.force_at_max_speed_N']:.1f} N, is a little below 1000 N"),
        Verdict("The surplus force from the axial motion is highly eliminated by the proposed "
                "feedforward.", NOT_SUPPORTED if largest_cut < 50.0 else SUPPORTED,
                ("sim.feedforward_5mm", "sim.feedforward_10mm", "exp.feedforward_5mm",
                 "exp.feedforward_10mm"),
                f"the feedforward lowers the largest deviation by {smallest_cut:.0f} % to "
                f"{largest_cut:.0f} % in our simulations and experiments; we read \"highly "
                "eliminated\" as at least halved (our reading)"),
        Verdict("The feedforward contributes to the disturbance rejection, in simulation and in "
                "real-time operation.",
                SUPPORTED if all(x < 1.0 for x in ff_all) else NOT_SUPPORTED,
                ("sim.feedforward_5mm", "sim.feedforward_10mm", "exp.feedforward_5mm",
                 "exp.feedforward_10mm"),
                "every ratio of the largest deviation with and without it is below 1; the "
                "experiments are the virtual rig's, not the bench's"),
    )
