"""What ``book/appA_reconstruction.ipynb`` computes: the constants the thesis does not print.

Appendix A reads the thesis's printed controller (thesis eq. 4.29) on the thesis reference folder,
whichever folder the book is built on: A.1 recovers k l^2 from its lightly damped zero pair
(thesis eq. 3.15), A.2 the lead from the margins of thesis Figure 4.13 and the interval of leads
that every rounding of the printed numbers leaves open, A.3 shows that the printed controller is
the central H-infinity controller at the thesis's bound on gamma. Each step is a frozen result
here; the hidden checks are :func:`check_interval`, :func:`check_reconstruction` and
:func:`check_exercise_a2`.

The exercises' answers (k l^2 for another J, the margins of a controller rounded to three digits,
the pole match at other bounds) stay in the notebook.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import control
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from fes import pipeline
from fes.book import plots
from fes.book.notebook import Checks
from fes.book.notebook import glue_all  # noqa: F401 (the notebook calls page.glue_all)
from fes.design import reconstruction, synthesis
from fes.folder import choices
from fes.folder.data import DataFolder
from fes.folder.params import ForcePlantParameters
from fes.ledger import claims
from fes.lti import freq, loop
from fes.modelling import model

GM_CLAIM = "design.printed.gain_margin_dB"
"""The claim of the printed controller's gain margin (thesis Figure 4.13)."""

PM_CLAIM = "design.printed.phase_margin_deg"
"""The claim of its phase margin."""

LEADS_M = np.linspace(3.0e-3, 7.0e-3, 41)
"""The leads scanned in A.2: 3 to 7 mm in steps of 0.1 mm."""
LEADS_M.flags.writeable = False

LEAD_SCAN_GRID = (1e-2, 1e7, 60000)
"""The frequency grid of the lead scan (rad/s from, to, points): dense enough for the margins of
a loop with a nearly cancelled resonance."""

MARGIN_HALF_UNIT = 0.05
"""Half a unit of the last digit of the thesis's 10.3 dB and 38.6 deg: the lead scan's mismatch
counts both margins in these units."""

TABLE_STEP = 5
"""The lead scan's table shows every fifth lead (every 0.5 mm)."""

SPRING_FACTORS = np.array([0.94, 0.97, 1.0, 1.03, 1.06])
"""The springs tried at the rig file's lead, as factors of the one k l^2 implies."""
SPRING_FACTORS.flags.writeable = False

RESPONSE_BAND_RAD_S = (1.0, 1e4)
"""Where the central and printed controllers' frequency responses are compared (rad/s)."""

EFFECTS_SHOWN = 8
"""How many printed numbers the table of effects lists, largest first."""

ON_CURVE_TOLERANCE = 2e-5
"""The rig file's spring lies on the zero pair's curve at its lead to 20 ppm: the rounding of its
last stated digit, no more."""

WHOLE_MM_LEAD_M = 5e-3
"""The whole-millimetre lead the rig file uses: ball screws are sold in whole millimetres."""

BEST_LEAD_TOLERANCE_M = 0.25e-3
"""The best-matching lead of the scan lies within a quarter millimetre of that whole millimetre:
closer to 5 mm than to 4.5 or 5.5."""

GAMMA_OPTIMAL_RANGE = (0.5, 0.6)
"""The optimal gamma for the thesis's weights lies in this range, far below the bound of 0.9807
(a wanted lesson pin would state the number itself)."""

POLE_MATCH_TOLERANCE = 5e-3
"""The central controller at the bound has the printed poles to 0.5 %: what four printed digits
of the entries leave."""

RESPONSE_MEDIAN_TOLERANCE = 0.02
"""Its frequency response is within 2 % of the printed one in the median over the band."""

GAMMA_MATCH_TOLERANCE = 0.01
"""The bound whose central controller matches the printed poles best lies within 1 % of the
thesis's."""

CROSSOVER_SEPARATION = 3.0
"""The crossovers at which exercise A.2 reads the margins lie at least this factor above the
resonance: "well above" it."""

RESONANCE_DOMINANCE = 5.0
"""Rounding to three digits changes the controller at least this factor more at the resonance
than at either crossover: "much more"."""


def thesis_gamma_bound() -> float:
    """The thesis's bound on gamma (0.9807), at which it computed its controller.

    Returns
    -------
    float
        :func:`fes.folder.choices.thesis_choices`'s gamma.
    """
    return choices.thesis_choices().gamma.value


def thesis_margins() -> tuple[float, float]:
    """The printed controller's margins as the thesis reports them (thesis Figure 4.13).

    Returns
    -------
    tuple of float
        The gain margin (dB) and the phase margin (deg).
    """
    by_id = claims.claims_by_id()
    return by_id[GM_CLAIM].thesis, by_id[PM_CLAIM].thesis


def opening_glue() -> dict[str, float]:
    """The thesis's numbers the appendix's prose quotes.

    Returns
    -------
    dict
        ``thesis_gm``, ``thesis_pm`` and ``gamma_bound_text``.
    """
    gain_margin_dB, phase_margin_deg = thesis_margins()
    return {"thesis_gm": gain_margin_dB, "thesis_pm": phase_margin_deg,
            "gamma_bound_text": thesis_gamma_bound()}


# --- A.1 the resonance the controller cancels ---------------------------------------------------

@dataclass(frozen=True)
class ZeroPair:
    """The printed controller's zeros and the lightly damped pair that cancels the plant's
    resonance: its |zero|^2 is omega_n^2 = k l^2 / (4 pi^2 J) of thesis eq. 3.15."""

    zeros: np.ndarray
    """Every zero of the printed controller, rad/s."""
    zero: complex
    """The lightly damped zero (upper half-plane), rad/s."""
    inertia_kg_m2: float
    """The thesis's J (thesis eq. 3.26)."""
    stiffness_product_N_m: float
    """k l^2 = 4 pi^2 J omega_n^2."""

    @property
    def omega_n_squared(self) -> float:
        """|zero|^2, (rad/s)^2."""
        return abs(self.zero) ** 2

    def table(self) -> pd.DataFrame:
        """The zeros, sorted by real part.

        Returns
        -------
        pandas.DataFrame
            Real and imaginary parts (rad/s).
        """
        return pd.DataFrame({"real (rad/s)": self.zeros.real,
                             "imaginary (rad/s)": self.zeros.imag}).sort_values("real (rad/s)")

    def glued(self) -> dict[str, float]:
        """The values the prose glues.

        Returns
        -------
        dict
            The zero, omega_n^2, J and k l^2.
        """
        return {"zero_re": self.zero.real, "zero_im": self.zero.imag,
                "omega_n_sq": self.omega_n_squared, "J_thesis": self.inertia_kg_m2,
                "k_l2": self.stiffness_product_N_m}


def zero_pair(printed: control.LTI, thesis: ForcePlantParameters) -> ZeroPair:
    """The printed controller's lightly damped zero pair and the k l^2 it gives with the thesis's
    inertia (:func:`fes.design.reconstruction.stiffness_product_N_m`).

    Parameters
    ----------
    printed : control.LTI
        The printed controller (thesis eq. 4.29).
    thesis : ForcePlantParameters
        The thesis's plant (its J).

    Returns
    -------
    ZeroPair
        The zeros, the pair and k l^2.
    """
    zero = reconstruction.lightly_damped_zero(printed)
    return ZeroPair(np.asarray(printed.zeros()), zero, thesis.inertia_kg_m2,
                    reconstruction.stiffness_product_N_m(zero, thesis.inertia_kg_m2))


# --- A.2 the lead, from the margins -------------------------------------------------------------

@dataclass(frozen=True)
class LeadFit:
    """The printed controller's margins on plants of one k l^2 and the leads of
    :data:`LEADS_M`, and the lead that comes closest to the thesis's margins."""

    scan: reconstruction.LeadScan
    """The margins at each lead (:func:`fes.design.reconstruction.lead_scan`)."""
    thesis_gm_dB: float
    """The thesis's gain margin."""
    thesis_pm_deg: float
    """The thesis's phase margin."""

    @property
    def mismatch(self) -> np.ndarray:
        """The distance of each lead's margins from the thesis's, in half units of their last
        printed digits (:data:`MARGIN_HALF_UNIT`)."""
        return np.hypot((self.scan.gain_margins_dB - self.thesis_gm_dB) / MARGIN_HALF_UNIT,
                        (self.scan.phase_margins_deg - self.thesis_pm_deg) / MARGIN_HALF_UNIT)

    @property
    def best_lead_m(self) -> float:
        """The scanned lead of the smallest mismatch."""
        return float(self.scan.leads_m[np.argmin(self.mismatch)])

    def table(self) -> pd.DataFrame:
        """Every :data:`TABLE_STEP`-th lead with its spring and margins.

        Returns
        -------
        pandas.DataFrame
            Indexed by the lead (mm).
        """
        scan = self.scan
        return pd.DataFrame({"lead (mm)": scan.leads_m * 1e3,
                             "k (N/mm)": scan.spring_constants_N_per_m / 1e3,
                             "GM (dB)": scan.gain_margins_dB,
                             "PM (deg)": scan.phase_margins_deg}
                            ).iloc[::TABLE_STEP].set_index("lead (mm)")

    def glued(self) -> dict[str, float]:
        """The value the prose glues.

        Returns
        -------
        dict
            ``best_lead_mm``.
        """
        return {"best_lead_mm": self.best_lead_m * 1e3}


def lead_fit(printed: control.LTI, thesis: ForcePlantParameters,
             stiffness_product_N_m: float) -> LeadFit:
    """Fit a plant of the given k l^2 to each lead of :data:`LEADS_M` (k = k l^2 / l^2), close it
    with the printed controller and read the margins.

    Parameters
    ----------
    printed : control.LTI
        The printed controller.
    thesis : ForcePlantParameters
        The thesis's plant (its kt, J and B).
    stiffness_product_N_m : float
        k l^2 of the zero pair (:func:`zero_pair`).

    Returns
    -------
    LeadFit
        The scan against the thesis's margins.
    """
    scan = reconstruction.lead_scan(printed, thesis.torque_constant_Nm_per_A,
                                    thesis.inertia_kg_m2, thesis.damping_N_m_s,
                                    stiffness_product_N_m, LEADS_M,
                                    freq.frequency_grid(*LEAD_SCAN_GRID))
    return LeadFit(scan, *thesis_margins())


def lead_fit_figure(fit: LeadFit):
    """Both margins against the lead, with the thesis's values and the best match.

    Parameters
    ----------
    fit : LeadFit
        :func:`lead_fit`.

    Returns
    -------
    matplotlib.figure.Figure
        The gain margin on the left axis, the phase margin on the right.
    """
    leads_mm = fit.scan.leads_m * 1e3
    figure, gm_axis = plt.subplots()
    pm_axis = gm_axis.twinx()
    gm_axis.plot(leads_mm, fit.scan.gain_margins_dB, color="C0", label="gain margin")
    pm_axis.plot(leads_mm, fit.scan.phase_margins_deg, color="C1", label="phase margin")
    gm_axis.axhline(fit.thesis_gm_dB, color="C0", linestyle="--", label="thesis's GM")
    pm_axis.axhline(fit.thesis_pm_deg, color="C1", linestyle="--", label="thesis's PM")
    gm_axis.axvline(fit.best_lead_m * 1e3, color="0.4", linestyle=":", label="best match")
    gm_axis.set_xlabel("Lead l (mm)")
    gm_axis.set_ylabel("Gain margin (dB)")
    pm_axis.set_ylabel("Phase margin (deg)")
    gm_axis.set_title("Which lead gives the thesis's margins?")
    lines = gm_axis.get_legend_handles_labels()
    more = pm_axis.get_legend_handles_labels()
    gm_axis.legend(lines[0] + more[0], lines[1] + more[1], loc="lower right")
    return figure


@dataclass(frozen=True)
class SpringOnCurve:
    """The rig file's lead and spring against the spring the zero pair's k l^2 implies at that
    lead, and the printed controller's margins for springs either side."""

    lead_m: float
    """The rig file's lead."""
    rig_spring_N_per_m: float
    """The rig file's spring."""
    implied_spring_N_per_m: float
    """k l^2 / l^2 at the rig file's lead."""
    springs_N_per_m: np.ndarray
    """The springs tried (:data:`SPRING_FACTORS`)."""
    gain_margins_dB: tuple[float, ...]
    """The printed controller's gain margin at each."""
    phase_margins_deg: tuple[float, ...]
    """Its phase margin at each."""

    @property
    def rig_offset(self) -> float:
        """The rig file's spring relative to the implied one, minus one."""
        return self.rig_spring_N_per_m / self.implied_spring_N_per_m - 1.0

    def table(self) -> pd.DataFrame:
        """The margins of the springs tried.

        Returns
        -------
        pandas.DataFrame
            Indexed by the spring (N/mm).
        """
        return pd.DataFrame({"k (N/mm)": self.springs_N_per_m / 1e3,
                             "GM (dB)": list(self.gain_margins_dB),
                             "PM (deg)": list(self.phase_margins_deg)}).set_index("k (N/mm)")

    def glued(self) -> dict[str, float]:
        """The values the prose glues.

        Returns
        -------
        dict
            The lead (mm), both springs (N/mm) and the offset (ppm).
        """
        return {"lead_mm": self.lead_m * 1e3,
                "implied_k_N_per_mm": self.implied_spring_N_per_m / 1e3,
                "rig_k_N_per_mm": self.rig_spring_N_per_m / 1e3,
                "rig_offset_ppm": 1e6 * abs(self.rig_offset)}


def spring_on_curve(rig: DataFolder, printed: control.LTI, thesis: ForcePlantParameters,
                    stiffness_product_N_m: float) -> SpringOnCurve:
    """The spring k l^2 implies at the rig file's lead, and the printed controller's margins
    (:func:`fes.design.synthesis.analyse`, thesis weights) on the thesis's plant with springs of
    :data:`SPRING_FACTORS` times it.

    Parameters
    ----------
    rig : DataFolder
        The thesis reference folder (its rig file's lead and spring).
    printed : control.LTI
        The printed controller.
    thesis : ForcePlantParameters
        The thesis's plant (its kt, J and B).
    stiffness_product_N_m : float
        k l^2 of the zero pair.

    Returns
    -------
    SpringOnCurve
        The springs and their margins.
    """
    lead_m = rig.constants.force_lead_m
    implied_k = stiffness_product_N_m / lead_m**2
    springs = implied_k * SPRING_FACTORS
    margins = [synthesis.analyse(model.force_plant_tf(ForcePlantParameters(
        torque_constant_Nm_per_A=thesis.torque_constant_Nm_per_A,
        inertia_kg_m2=thesis.inertia_kg_m2, damping_N_m_s=thesis.damping_N_m_s,
        spring_constant_N_per_m=k, lead_m=lead_m)), printed, choices.thesis_weights()).margins
        for k in springs]
    return SpringOnCurve(lead_m, rig.constants.spring_constant_N_per_m, implied_k, springs,
                         tuple(m.gain_margin_dB for m in margins),
                         tuple(m.phase_margin_deg for m in margins))


def rounding_study(rig: DataFolder) -> reconstruction.RoundingStudy:
    """The lead interval over every rounding of the printed numbers
    (:func:`fes.pipeline.lead_interval_designs`, cached).

    Parameters
    ----------
    rig : DataFolder
        The thesis reference folder.

    Returns
    -------
    RoundingStudy
        The nominal interval, the outermost corners and the sensitivities.
    """
    return pipeline.lead_interval_designs(rig).interval


def rounding_effects(rounding: reconstruction.RoundingStudy) -> pd.DataFrame:
    """How much half a unit of each printed number's last digit moves the margins at the
    interval's lower end, largest effect on the phase margin first.

    Parameters
    ----------
    rounding : RoundingStudy
        :func:`rounding_study`.

    Returns
    -------
    pandas.DataFrame
        The printed value and both effects, indexed by the number's name.
    """
    half_units = [number.relative_half_unit for number in rounding.numbers]
    effects = pd.DataFrame({
        "printed": [f"{number.value:.4g}" for number in rounding.numbers],
        "GM per half unit (dB)": rounding.sensitivities["lead_min"][0] * half_units,
        "PM per half unit (deg)": rounding.sensitivities["lead_min"][1] * half_units,
    }, index=pd.Index([number.name for number in rounding.numbers], name="number"))
    return effects.reindex(effects["PM per half unit (deg)"].abs()
                           .sort_values(ascending=False).index)


def _spread_pct(lead_m: float, lead_min_m: float, lead_max_m: float) -> float:
    """How far an interval reaches from a lead on its wider side, in % of the lead."""
    return 100 * max(lead_m - lead_min_m, lead_max_m - lead_m) / lead_m


def interval_glue(rounding: reconstruction.RoundingStudy, rig_lead_m: float) -> dict[str, object]:
    """The numbers of the interval the prose glues: the nominal interval and the one over every
    rounding (mm), their springs (N/mm) and k l^2 (N m) at the corners, how far each reaches from
    the rig file's lead (%), and the printed number with the largest effect.

    Parameters
    ----------
    rounding : RoundingStudy
        :func:`rounding_study`.
    rig_lead_m : float
        The rig file's lead.

    Returns
    -------
    dict
        Glue name to value.
    """
    nominal = rounding.nominal
    corner_products = [end[2].interval.stiffness_product_N_m for end in rounding.ends().values()]
    largest = rounding_effects(rounding)
    return {
        "nominal_lead_min_mm": 1e3 * nominal.lead_min_m,
        "nominal_lead_max_mm": 1e3 * nominal.lead_max_m,
        "lead_min_mm": 1e3 * rounding.lead_min_m, "lead_max_mm": 1e3 * rounding.lead_max_m,
        "spring_min_N_per_mm": 1e-3 * rounding.spring_min_N_per_m,
        "spring_max_N_per_mm": 1e-3 * rounding.spring_max_N_per_m,
        "rounded_numbers": len(rounding.numbers),
        "lead_spread_pct": _spread_pct(rig_lead_m, rounding.lead_min_m, rounding.lead_max_m),
        "nominal_spread_pct": _spread_pct(rig_lead_m, nominal.lead_min_m, nominal.lead_max_m),
        "product_min": min(corner_products), "product_max": max(corner_products),
        "largest_effect_name": largest.index[0],
        "largest_effect_deg": float(abs(largest["PM per half unit (deg)"].iloc[0])),
    }


def interval_results(ledger: claims.Ledger) -> list[claims.ClaimResult]:
    """The ledger's claims that depend on the lead and spring: those with an interval.

    Parameters
    ----------
    ledger : Ledger
        The reference folder's ledger.

    Returns
    -------
    list of ClaimResult
        In the ledger's order.
    """
    return [result for result in ledger.results if result.interval is not None]


def interval_claims_glue(results: Sequence[claims.ClaimResult]) -> dict[str, int]:
    """How many claims depend on the lead and spring, and how many of them are consistent.

    Parameters
    ----------
    results : Sequence[ClaimResult]
        :func:`interval_results`.

    Returns
    -------
    dict
        ``interval_claims`` and ``consistent_claims``.
    """
    return {"interval_claims": len(results),
            "consistent_claims": sum(r.outcome == "consistent" for r in results)}


def interval_claims_table(results: Sequence[claims.ClaimResult]) -> pd.DataFrame:
    """Each such claim: the thesis's number, ours at the rig file's constants, our range over
    every rounding, its status and basis.

    Parameters
    ----------
    results : Sequence[ClaimResult]
        :func:`interval_results`.

    Returns
    -------
    pandas.DataFrame
        Indexed by claim id.
    """
    return pd.DataFrame({
        "claim": [r.claim.id for r in results],
        "thesis": [r.claim.printed for r in results],
        "at the rig file's constants": [r.ours_text for r in results],
        "over every rounding": [f"{r.interval[0]:.4g} to {r.interval[1]:.4g}" for r in results],
        "status": [r.outcome for r in results],
        "basis": [r.claim.basis for r in results],
    }).set_index("claim")


def check_interval(check: Checks, rig: DataFolder, spring: SpringOnCurve,
                   rounding: reconstruction.RoundingStudy, ledger: claims.Ledger) -> None:
    """The hidden checks of A.2's interval: the rig file's point lies on the curve and inside
    the nominal interval, the interval over every rounding contains the nominal one, and the
    margins the reconstruction reads agree at that point, as calibrated claims.

    Parameters
    ----------
    check : Checks
        The cell's checks, to add to.
    rig : DataFolder
        The thesis reference folder.
    spring : SpringOnCurve
        :func:`spring_on_curve`.
    rounding : RoundingStudy
        :func:`rounding_study`.
    ledger : Ledger
        The reference folder's ledger.
    """
    nominal = rounding.nominal
    results = interval_results(ledger)
    check.that(abs(spring.rig_offset) < ON_CURVE_TOLERANCE,
               "the rig file's spring lies on the zero pair's curve at its lead")
    check.that(nominal.lead_min_m < rig.constants.force_lead_m < nominal.lead_max_m,
               "the rig file's lead lies inside the nominal interval")
    check.that(all(end[2].scale == 1.0 for end in rounding.ends().values()),
               "both outermost corners are the linear programme's own, not pulled in")
    check.that(rounding.lead_min_m < nominal.lead_min_m
               and nominal.lead_max_m < rounding.lead_max_m,
               "every rounding widens the nominal interval at both ends")
    by_id = {r.claim.id: r for r in results}
    for claim_id in (GM_CLAIM, PM_CLAIM):
        result = by_id.get(claim_id)
        check.that(result is not None and result.outcome == "reproduced"
                   and result.claim.basis == "calibrated",
                   f"{claim_id} agrees at the rig file's point, counted as calibrated")
    check.that(all(r.interval[0] <= r.ours <= r.interval[1] for r in results),
               "no value at the rig file's point lies outside its own interval")
    check.claims(ledger, [r.claim.id for r in results])


# --- A.3 which controller the thesis printed -----------------------------------------------------

@dataclass(frozen=True)
class CentralMatch:
    """The synthesis rerun on the thesis's plant and weights: the optimal gamma, and the central
    controller at the thesis's bound (Glover and Doyle's formulas, SLICOT SB10FD) against the
    printed one."""

    thesis_plant: control.LTI
    """The thesis's force plant (thesis eq. 3.15)."""
    generalized: control.StateSpace
    """Its generalised plant with the thesis's weights."""
    gamma_optimal: float
    """The optimal gamma for those weights."""
    gamma_bound: float
    """The thesis's bound (:func:`thesis_gamma_bound`)."""
    central: control.StateSpace
    """The central controller at the bound."""
    printed: control.LTI
    """The printed controller."""
    printed_poles: np.ndarray
    """The printed controller's poles, sorted (rad/s)."""
    central_poles: np.ndarray
    """The central controller's poles, sorted (rad/s)."""
    omega_rad_s: np.ndarray
    """The analysis grid (:func:`fes.design.synthesis.analysis_grid`)."""
    central_margins: loop.Margins
    """The central controller's margins on the thesis's plant."""

    @property
    def pole_distance(self) -> np.ndarray:
        """The relative distance of each pole pair (:func:`fes.design.reconstruction.pole_match`)."""
        return reconstruction.pole_match(self.printed_poles, self.central_poles)

    @property
    def response_gap(self) -> np.ndarray:
        """|K_central / K_printed - 1| on the grid's points within :data:`RESPONSE_BAND_RAD_S`."""
        low, high = RESPONSE_BAND_RAD_S
        omega = self.omega_rad_s[(self.omega_rad_s > low) & (self.omega_rad_s < high)]
        return np.abs(freq.siso_response(self.central, omega)
                      / freq.siso_response(self.printed, omega) - 1)

    def pole_table(self) -> pd.DataFrame:
        """Both controllers' poles side by side.

        Returns
        -------
        pandas.DataFrame
            The poles (five digits) and their relative distance.
        """
        return pd.DataFrame({
            "printed (rad/s)": [f"{p:.5g}" for p in self.printed_poles],
            "central at the bound (rad/s)": [f"{p:.5g}" for p in self.central_poles],
            "relative distance": self.pole_distance,
        })

    def glued(self) -> dict[str, float]:
        """The values the prose glues.

        Returns
        -------
        dict
            Both gammas, the pole and response gaps (%), and the central controller's margins.
        """
        return {"gamma_optimal": self.gamma_optimal, "gamma_bound": self.gamma_bound,
                "median_gap_pct": 100 * float(np.median(self.response_gap)),
                "max_pole_gap_pct": 100 * float(np.max(self.pole_distance)),
                "central_gm": self.central_margins.gain_margin_dB,
                "central_pm": self.central_margins.phase_margin_deg}


def central_match(thesis: ForcePlantParameters, printed: control.LTI) -> CentralMatch:
    """The optimal gamma and the central controller at the thesis's bound, for the thesis's
    plant and weights, beside the printed controller.

    Parameters
    ----------
    thesis : ForcePlantParameters
        The thesis's plant.
    printed : control.LTI
        The printed controller.

    Returns
    -------
    CentralMatch
        Both controllers, their poles and the central one's margins.
    """
    thesis_plant = model.force_plant_tf(thesis)
    generalized = synthesis.generalized_plant(thesis_plant, choices.thesis_weights())
    _, gamma_optimal = synthesis.optimal_controller(generalized)
    bound = thesis_gamma_bound()
    central = synthesis.central_controller(generalized, bound)
    analysis = synthesis.analyse(thesis_plant, central, choices.thesis_weights())
    return CentralMatch(thesis_plant, generalized, gamma_optimal, bound, central, printed,
                        np.sort_complex(np.asarray(printed.poles())),
                        np.sort_complex(np.asarray(central.poles())),
                        synthesis.analysis_grid(), analysis.margins)


@dataclass(frozen=True)
class GammaMatch:
    """The bound gamma whose central controller has poles closest to the printed ones
    (:func:`fes.design.reconstruction.matching_gamma`)."""

    gamma: float
    """The best-matching bound."""
    mismatch: float
    """The largest relative pole distance there."""
    gamma_bound: float
    """The thesis's bound."""
    bound_mismatch: float
    """The largest relative pole distance at the thesis's bound."""

    @property
    def offset(self) -> float:
        """The best match relative to the thesis's bound, minus one."""
        return self.gamma / self.gamma_bound - 1

    def glued(self) -> dict[str, float]:
        """The values the prose glues.

        Returns
        -------
        dict
            The match, its mismatch and offset (%), and the mismatch at the bound (%).
        """
        return {"gamma_match": self.gamma, "gamma_match_mismatch_pct": 100 * self.mismatch,
                "gamma_match_offset_pct": 100 * self.offset,
                "bound_mismatch_pct": 100 * self.bound_mismatch}


def gamma_match(match: CentralMatch) -> GammaMatch:
    """Run A.3's argument backwards: search the bound whose central controller matches the
    printed poles best.

    Parameters
    ----------
    match : CentralMatch
        :func:`central_match` (its generalised plant and the printed controller).

    Returns
    -------
    GammaMatch
        The best bound against the thesis's.
    """
    gamma, mismatch = reconstruction.matching_gamma(match.printed, match.generalized)
    return GammaMatch(gamma, mismatch, match.gamma_bound, float(np.max(match.pole_distance)))


def central_figure(match: CentralMatch):
    """The Bode plots of the printed controller and the central one at the bound.

    Parameters
    ----------
    match : CentralMatch
        :func:`central_match`.

    Returns
    -------
    matplotlib.figure.Figure
        Magnitude (A/N) and phase.
    """
    omega = match.omega_rad_s
    figure, _ = plots.bode(omega, {
        "printed, thesis eq. 4.29": freq.siso_response(match.printed, omega),
        f"central at gamma = {match.gamma_bound}": freq.siso_response(match.central, omega),
    }, title="The printed controller is the central controller", magnitude_unit="A/N")
    return figure


def check_reconstruction(check: Checks, rig: DataFolder, pair: ZeroPair, fit: LeadFit,
                         match: CentralMatch, best: GammaMatch) -> None:
    """The hidden checks of what A.1-A.3 claim: the zero pair and k l^2 (pinned lesson values),
    the lead, and the match of the central controller.

    Parameters
    ----------
    check : Checks
        The cell's checks, to add to.
    rig : DataFolder
        The folder the appendix read (always the thesis reference).
    pair : ZeroPair
        :func:`zero_pair`.
    fit : LeadFit
        :func:`lead_fit`.
    match : CentralMatch
        :func:`central_match`.
    best : GammaMatch
        :func:`gamma_match`.
    """
    low, high = GAMMA_OPTIMAL_RANGE
    check.pinned("reconstruction.zero_real_rad_s", pair.zero.real)
    check.pinned("reconstruction.zero_imag_rad_s", pair.zero.imag)
    check.that(rig.is_reference, "the appendix reads the thesis reference folder, so every "
                                 "inference can be checked")
    check.pinned("reconstruction.stiffness_product_N_m", pair.stiffness_product_N_m)
    check.that(abs(fit.best_lead_m - WHOLE_MM_LEAD_M) < BEST_LEAD_TOLERANCE_M,
               "the thesis's margins are met best near a lead of 5 mm")
    check.that(low < match.gamma_optimal < high,
               "the optimal gamma for the thesis's weights lies between 0.5 and 0.6, far below "
               "the thesis's bound")
    check.that(np.max(match.pole_distance) < POLE_MATCH_TOLERANCE,
               "the central controller at the bound has the printed poles to 0.5 %")
    check.that(np.median(match.response_gap) < RESPONSE_MEDIAN_TOLERANCE,
               "the central controller's response is within 2 % of the printed one in the median "
               "between 1 and 1e4 rad/s")
    check.that(abs(best.offset) < GAMMA_MATCH_TOLERANCE,
               "the bound whose central controller matches the printed poles best lies within "
               "1 % of the thesis's 0.9807")


# --- exercise A.2's hidden statements ------------------------------------------------------------

def exercise_a2_glue(rounding: Mapping[str, Mapping[str, float]], probe: np.ndarray,
                     change: np.ndarray) -> dict[str, float]:
    """The numbers the solution of exercise A.2 quotes, from the solution's own results.

    Parameters
    ----------
    rounding : Mapping[str, Mapping[str, float]]
        The solution's table: for ``"as printed"`` and ``"3 digits"``, the margins, crossovers
        and zero-to-pole gap.
    probe : numpy.ndarray
        The frequencies compared: the resonance, the gain and the phase crossover (rad/s).
    change : numpy.ndarray
        The relative change of the controller at each.

    Returns
    -------
    dict
        The margins' shifts, the crossovers, the resonance, the changes (%) and the gaps.
    """
    printed, rounded = rounding["as printed"], rounding["3 digits"]
    return {"a2_gm_shift": abs(rounded["GM (dB)"] - printed["GM (dB)"]),
            "a2_pm_shift": abs(rounded["PM (deg)"] - printed["PM (deg)"]),
            "a2_wgc": printed["gain crossover (rad/s)"],
            "a2_wpc": printed["phase crossover (rad/s)"],
            "a2_resonance": float(probe[0]),
            "a2_change_resonance_pct": 100 * float(change[0]),
            "a2_change_crossover_pct": 100 * float(max(change[1], change[2])),
            "a2_gap_printed": printed["zero-to-pole gap (relative)"],
            "a2_gap_rounded": rounded["zero-to-pole gap (relative)"]}


def check_exercise_a2(check: Checks, probe: np.ndarray, change: np.ndarray) -> None:
    """What the solution of exercise A.2 states: the margins are read well above the
    resonance, and rounding changes the controller much more there than at the crossovers.

    Parameters
    ----------
    check : Checks
        The cell's checks, to add to.
    probe : numpy.ndarray
        The resonance, the gain and the phase crossover (rad/s).
    change : numpy.ndarray
        The relative change of the controller at each.
    """
    check.that(probe[1] > CROSSOVER_SEPARATION * probe[0]
               and probe[2] > CROSSOVER_SEPARATION * probe[0],
               "the margins are read at crossovers well above the resonance")
    check.that(change[0] > RESONANCE_DOMINANCE * max(change[1], change[2]),
               "rounding changes the controller much more at the resonance than at the crossovers")
