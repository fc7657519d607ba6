"""What ``book/ch04_robustness.ipynb`` computes: the mu analysis of thesis section 4.7.

The page brackets the structured singular value of the loop of chapter 4: mu by hand for rank-one
matrices against SLICOT's AB13MD, the D-G scalings that close AB13MD's gap, the robust-stability
and robust-performance reports of :func:`fes.pipeline.robustness` with their tables and figures,
the brute-force cross-check, the friction's equivalent damping, and the delay as a dynamic
uncertainty. Each hidden check of the page is a ``check_...`` function here.

The exercises' answers (the uncertainty factor where robust performance is lost, the
single-parameter sweeps, the complex-mu margin) stay in the notebook.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import control
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import slycot

from fes import pipeline
from fes.book import notebook, plots, prose
from fes.book.notebook import Checks, glue_all  # noqa: F401 (the notebook calls page.glue_all)
from fes.design import robust, sampled
from fes.design.sampled import SWEPT_SAMPLES, SampledDelays  # noqa: F401 (page.SWEPT_SAMPLES)
from fes.folder.data import DataFolder
from fes.folder.params import ForcePlantParameters
from fes.ledger import claims
from fes.lti import freq
from fes.lti.weights import Weights
from fes.modelling import ident, model

# --- thresholds of the hidden checks -------------------------------------------------------------

EXACT_TOLERANCE = 1e-9
"""Relative (or absolute, for a determinant of size one) error of a closed-form computation."""

AB13MD_TOLERANCE = 1e-3
"""Relative agreement of AB13MD with an exact mu: its iteration stops at this order."""

AB13MD_FLOOR = 1e-6
"""AB13MD's bound may sit this much (relative) below the exact mu: the solver's own accuracy."""

MIXED_GAP_MIN = 1.01
"""AB13MD stops more than 1 % above the exact mixed mu of the rank-one example: the gap the page
explains is real, not rounding."""

SINGULAR_D_GAP = 1e-3
"""At the most singular D of the scaling table the D-G bound is within 0.1 % of the exact mu."""

LMI_BETA_FACTOR = 1.01
"""The LMI is tested at beta = 1.01 mu: the certified bound is no more than 1 % above mu."""

LMI_EPSILON = 1e-4
"""D = diag(1e-4, 1): a D singular enough that its best G certifies beta = 1.01 mu."""

SCALING_EPSILONS = (1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6)
"""The epsilons of D = diag(epsilon, 1) in the scaling table, falling towards a singular D."""

COVER_TOLERANCE = 1e-12
"""The first-order cover may dip below the exact delay error by rounding only."""


GRID_RESOLUTION = 1e-5
"""The mu bounds are read on a refined grid, so the guaranteed level can exceed the true one by
the grid's resolution (a few parts in a million)."""

BISECTION_RESOLUTION = 2e-3
"""The brute-force stability level is bisected to this relative resolution."""

PERFORMANCE_LEVEL_TOLERANCE = 1e-6
"""Relative slack between the RP margin and the brute-force performance level (rounding)."""

AXIS_POLE_TOLERANCE = 1e-6
"""A destabilized pole lies on the imaginary axis when its real part is below this fraction of
its modulus."""

DELAY_MARGIN_SLACK_SAMPLES = 0.5
"""The hold's half sample: the continuous delay margin lies more than half a sample above the
survived computation delay and less than one and a half above it."""

FAR_ABOVE_CROSSOVER_OMEGA_THETA = 1.5
"""omega theta above which the first-order cover's tight point counts as far above the crossover."""

# --- the data of the page ------------------------------------------------------------------------

NYQUIST_OMEGA_RAD_S = freq.frequency_grid(1.0, 1e4, 3000)
"""The grid of the Nyquist figures, rad/s."""

LFT_CHECK_OMEGA_RAD_S = np.array([1.0, 50.0, 500.0])
"""Frequencies at which the LFT is closed with a chosen Delta, rad/s."""

LFT_CHECK_DELTA = np.array([1.0, -1.0, 0.5])
"""The chosen normalized perturbation (kt, B, k) of that check."""

DISC_FREQUENCIES_RAD_S = (70.0, 100.0, 150.0, 250.0)
"""Frequencies of the performance discs besides the worst case's, rad/s."""

FORCE_AMPLITUDE_N = 10.0
"""The force oscillation at the resonance for the friction's equivalent damping, N."""


def printed_label(is_reference: bool) -> str:
    """The column label of the printed controller of thesis eq. 4.29.

    Parameters
    ----------
    is_reference : bool
        Whether the data folder is the thesis's reference data.

    Returns
    -------
    str
        On the reference data it runs on the thesis's plant, elsewhere on the rig's.
    """
    return ("printed controller, thesis's plant" if is_reference
            else "printed controller (thesis eq. 4.29), this rig's plant")


def uncertainty_table(plant: ForcePlantParameters, uncertainty: robust.Uncertainty
                      ) -> pd.DataFrame:
    """The three uncertain parameters of thesis section 4.7.3, nominal value and spread.

    Parameters
    ----------
    plant : ForcePlantParameters
        Our plant.
    uncertainty : robust.Uncertainty
        The relative uncertainties of ``rig.toml``.

    Returns
    -------
    pandas.DataFrame
        One row per parameter.
    """
    return pd.DataFrame(
        {
            "parameter": ["torque constant kt", "viscous damping B", "spring constant k"],
            "nominal (ours)": [plant.torque_constant_Nm_per_A, plant.damping_N_m_s,
                               plant.spring_constant_N_per_m],
            "unit": ["N m/A", "N m s", "N/m"],
            "relative uncertainty (%)": 100 * uncertainty.weights,
            "why (thesis section 4.7.3)": [
                "temperature and current density; datasheet and tests",
                "temperature and speed; spread of identifications",
                "nonlinearity of the spring; tests",
            ],
        }
    ).set_index("parameter")


def lft_closure_gap(plant: ForcePlantParameters, uncertainty: robust.Uncertainty) -> float:
    """Largest relative gap between the LFT closed with :data:`LFT_CHECK_DELTA` and the plant
    rebuilt with the perturbed parameters (thesis eq. 4.41's partition).

    Parameters
    ----------
    plant : ForcePlantParameters
        The nominal plant.
    uncertainty : robust.Uncertainty
        The relative uncertainties.

    Returns
    -------
    float
        max |F_u(P, Delta) / P_p - 1| over :data:`LFT_CHECK_OMEGA_RAD_S`.
    """
    closed = robust.perturbed_plant_responses(plant, uncertainty, LFT_CHECK_DELTA,
                                       LFT_CHECK_OMEGA_RAD_S)[0]
    perturbed = robust.perturbed_plant(plant, uncertainty, LFT_CHECK_DELTA)
    direct = freq.siso_response(model.force_plant_tf(perturbed), LFT_CHECK_OMEGA_RAD_S)
    return float(np.max(np.abs(closed / direct - 1)))


def perturbed_loops_figure(plant: ForcePlantParameters, uncertainty: robust.Uncertainty,
                           controller: control.LTI):
    """Nyquist curves of L_p = P_p K at the corners of the box and of ten times the box
    (thesis Figures 4.25-4.26), with the nominal loop and -1.

    Parameters
    ----------
    plant : ForcePlantParameters
        The nominal plant.
    uncertainty : robust.Uncertainty
        The relative uncertainties.
    controller : control.LTI
        K.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    omega = NYQUIST_OMEGA_RAD_S
    k_w = freq.siso_response(controller, omega)
    corners = robust.box_samples(2)
    figure, axis = plt.subplots(figsize=(6.0, 5.6))
    for scale, colour, label in ((10.0, "C1", "corners, 10 x the uncertainty"),
                                 (1.0, "C2", "corners, the modelled uncertainty")):
        loops = robust.perturbed_plant_responses(plant, uncertainty, scale * corners, omega) * k_w
        for i, response in enumerate(loops):
            axis.plot(response.real, response.imag, color=colour, linewidth=0.8,
                      label=label if i == 0 else None)
    nominal = freq.siso_response(model.force_plant_tf(plant), omega) * k_w
    axis.plot(nominal.real, nominal.imag, color="C0", linewidth=2.0, label="nominal")
    axis.plot([-1], [0], "k+", markersize=12, markeredgewidth=2, label="critical point -1")
    axis.set_xlim(-3, 1)
    axis.set_ylim(-3, 1)
    axis.set_aspect("equal")
    axis.set_xlabel("Real part")
    axis.set_ylabel("Imaginary part")
    axis.set_title("Perturbed loops L_p = P_p K")
    axis.legend(loc="lower right", fontsize=8)
    return figure


# --- mu by hand ----------------------------------------------------------------------------------

REAL_CASE = "rank one, real M, real deltas"
MIXED_CASE = "rank one, complex M, real deltas"
COMPLEX_CASE = "rank one, complex M, complex deltas"


@dataclass(frozen=True)
class RankOneExamples:
    """The rank-one examples of the page: M = u v^T real and complex, and the table of mu by
    hand, by the rank-one formula and by AB13MD in the three cases."""

    m_real: np.ndarray
    m_complex: np.ndarray
    table: pd.DataFrame


def rank_one_examples(seed: int = 4) -> RankOneExamples:
    """mu of a rank-one 2 x 2 M = u v^T by hand (the smallest destabilizing Delta), by the
    rank-one formula (Young 1994; :func:`fes.design.robust.rank_one_mu`) and by AB13MD: real M
    with real deltas, complex M with real deltas (mixed), complex M with complex deltas.

    Parameters
    ----------
    seed : int, optional
        The seed of the random u and v.

    Returns
    -------
    RankOneExamples
        The matrices and the table, one row per case.
    """
    rng = np.random.default_rng(seed)
    u, v = rng.normal(size=2), rng.normal(size=2)
    a_real = u * v
    m_real = np.outer(u, v)
    hand_real = float(np.sum(np.abs(a_real)))
    uc, vc = u + 1j * rng.normal(size=2), v + 1j * rng.normal(size=2)
    a_complex = uc * vc
    m_complex = np.outer(uc, vc)
    # Real delta with complex a: solve Re and Im of a1 d1 + a2 d2 = 1 exactly.
    deltas = np.linalg.solve(np.array([a_complex.real, a_complex.imag]), np.array([1.0, 0.0]))
    hand_mixed = 1.0 / float(np.max(np.abs(deltas)))
    hand_complex = float(np.sum(np.abs(a_complex)))
    cases = {  # matrix, mu by hand, block types, the smallest destabilizing Delta found by hand
        REAL_CASE: (m_real, hand_real, (1, 1), np.sign(a_real) / hand_real),
        MIXED_CASE: (m_complex, hand_mixed, (1, 1), deltas),
        COMPLEX_CASE: (m_complex, hand_complex, (2, 2),
                       np.conj(a_complex) / np.abs(a_complex) / hand_complex),
    }
    rows = []
    for label, (matrix, by_hand, types, hand_delta) in cases.items():
        upper = robust.mu_upper_bound(matrix[None], (1, 1), types, np.array([1.0])).mu[0]
        singular = abs(np.linalg.det(np.eye(2) - matrix @ np.diag(hand_delta)))
        exact = robust.rank_one_mu(matrix, [t == 1 for t in types])
        rows.append({"case": label, "by hand": by_hand, "exact (rank-one formula)": exact,
                     "upper bound (AB13MD)": upper,
                     "|det(I - M Delta)| at the hand Delta": singular,
                     "size of the hand Delta": float(np.max(np.abs(hand_delta)))})
    return RankOneExamples(m_real, m_complex, pd.DataFrame(rows).set_index("case"))


def mixed_gap_pct(examples: RankOneExamples) -> float:
    """How far AB13MD stops above the exact mixed mu of the rank-one example.

    Parameters
    ----------
    examples : RankOneExamples
        The examples of :func:`rank_one_examples`.

    Returns
    -------
    float
        100 (bound / mu - 1), percent.
    """
    row = examples.table.loc[MIXED_CASE]
    return 100 * float(row["upper bound (AB13MD)"] / row["by hand"] - 1)


def check_hand_values(check: Checks, examples: RankOneExamples) -> None:
    """The hand values are mu: each hand Delta is singular and of size 1/mu, the rank-one formula
    agrees, AB13MD lies above and meets them except in the mixed case, where it stops more than
    :data:`MIXED_GAP_MIN` above.

    Parameters
    ----------
    check : Checks
        The cell's checks, to add to.
    examples : RankOneExamples
        The examples of :func:`rank_one_examples`.
    """
    for label, row in examples.table.iterrows():
        check.that(row["upper bound (AB13MD)"] >= row["by hand"] * (1 - AB13MD_FLOOR),
                   f"{label}: the AB13MD bound lies above the hand value")
        check.that(abs(row["exact (rank-one formula)"] / row["by hand"] - 1) < EXACT_TOLERANCE,
                   f"{label}: the rank-one formula gives the hand value")
        if label != MIXED_CASE:
            check.that(abs(row["upper bound (AB13MD)"] / row["by hand"] - 1) < AB13MD_TOLERANCE,
                       f"{label}: AB13MD reaches the hand value")
        check.that(row["|det(I - M Delta)| at the hand Delta"] < EXACT_TOLERANCE,
                   f"{label}: the hand perturbation makes I - M Delta singular")
        check.that(abs(row["size of the hand Delta"] * row["by hand"] - 1) < EXACT_TOLERANCE,
                   f"{label}: the hand perturbation has size 1 / mu")
    mixed = examples.table.loc[MIXED_CASE]
    check.that(mixed["upper bound (AB13MD)"] > MIXED_GAP_MIN * mixed["by hand"],
               "AB13MD stops more than 1 % above the exact mixed mu of the rank-one example")


@dataclass(frozen=True)
class ScalingStudy:
    """D-G scalings for the mixed rank-one example: where AB13MD stops (its mu and D ratio),
    the bound each D = diag(epsilon, 1) certifies with its best G, and the LMI at beta = 1.01 mu
    for D = diag(1e-4, 1)."""

    exact_mu: float
    ab13md_mu: float
    ab13md_d_ratio: float
    table: pd.DataFrame
    certificate: robust.DGScaling
    lmi_eigenvalue: float

    @property
    def ratios(self) -> list[float]:
        """The certified bound over the exact mu, for each epsilon of the table."""
        return list(self.table["certified bound / exact mu"])


def scaling_study(examples: RankOneExamples) -> ScalingStudy:
    """The D-G upper bound of Fan, Tits and Doyle (1991) on the mixed rank-one example as D
    becomes singular (:func:`fes.design.robust.best_g_scaling`), beside AB13MD's own stop.

    Parameters
    ----------
    examples : RankOneExamples
        The examples of :func:`rank_one_examples`.

    Returns
    -------
    ScalingStudy
        AB13MD's result, the table of certified bounds and the LMI certificate.
    """
    matrix = examples.m_complex
    exact = examples.table.loc[MIXED_CASE, "exact (rank-one formula)"]
    ab13md_mu, ab13md_d, _, _ = slycot.ab13md(matrix, np.array([1, 1]), np.array([1, 1]))
    rows = {}
    for epsilon in SCALING_EPSILONS:
        scaling = robust.best_g_scaling(matrix, [True, True], [epsilon, 1.0])
        rows[epsilon] = {"best G": np.array2string(scaling.g, precision=4),
                         "certified bound / exact mu": scaling.beta / exact}
    certificate = robust.best_g_scaling(matrix, [True, True], [LMI_EPSILON, 1.0])
    eigenvalue = robust.dg_lmi_largest_eigenvalue(matrix, certificate.d, certificate.g,
                                                  LMI_BETA_FACTOR * exact)
    table = pd.DataFrame(rows).T.rename_axis("epsilon in D = diag(epsilon, 1)")
    return ScalingStudy(exact, ab13md_mu, ab13md_d[0] / ab13md_d[1], table, certificate,
                        eigenvalue)


def scaling_summary(study: ScalingStudy) -> str:
    """Where AB13MD stops, and what D = diag(1e-4, 1) with its G certifies.

    Parameters
    ----------
    study : ScalingStudy
        The study of :func:`scaling_study`.

    Returns
    -------
    str
        Two lines.
    """
    g = study.certificate.g
    return (f"AB13MD stops at D = diag({study.ab13md_d_ratio:.3g}, 1) (normalised), "
            f"bound / exact mu = {study.ab13md_mu / study.exact_mu:.4f}\n"
            f"beta = 1.01 mu, D = diag(1e-4, 1), G = diag({g[0]:.4f}, {g[1]:.4f}): "
            f"largest eigenvalue of the LMI {study.lmi_eigenvalue:.2e}")


def check_scalings(check: Checks, study: ScalingStudy, examples: RankOneExamples) -> None:
    """No scaling beats the exact mu, the bound falls to it as D becomes singular, and the LMI
    certifies beta = 1.01 mu.

    Parameters
    ----------
    check : Checks
        The cell's checks, to add to.
    study : ScalingStudy
        The study of :func:`scaling_study`.
    examples : RankOneExamples
        The examples whose table holds AB13MD's bound.
    """
    ratios = study.ratios
    check.that(all(ratio >= 1 - EXACT_TOLERANCE for ratio in ratios),
               "no D-G scaling certifies a bound below the exact rank-one mu")
    check.that(all(later < earlier for earlier, later in zip(ratios, ratios[1:])),
               "the certified bound falls as D = diag(epsilon, 1) becomes singular")
    check.that(ratios[-1] < 1 + SINGULAR_D_GAP,
               "at epsilon = 1e-6 the D-G bound is within 0.1 % of the exact mu")
    check.that(study.lmi_eigenvalue < 0,
               "D = diag(1e-4, 1) and its G make the LMI negative at beta = 1.01 mu")
    check.that(study.ab13md_mu == examples.table.loc[MIXED_CASE, "upper bound (AB13MD)"],
               "the AB13MD call in view is the one of the table")


# --- the robustness reports ----------------------------------------------------------------------

def reports(rig: DataFolder) -> dict[str, pipeline.ControllerRobustness]:
    """Section 4.7 for every controller of :data:`fes.pipeline.DESIGNS` (cached stages).

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    dict
        Controller name to its robustness reports.
    """
    return {name: pipeline.robustness(rig, name) for name in pipeline.DESIGNS}


def sweep_values(rig: DataFolder, stability: robust.StabilityReport,
                 performance: robust.PerformanceReport) -> dict[str, float]:
    """What the sweeps of our controller cost: seconds and evaluations.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    stability : robust.StabilityReport
        Our controller's robust-stability report.
    performance : robust.PerformanceReport
        Its robust-performance report.

    Returns
    -------
    dict
        ``sweep_seconds``, ``sweep_points`` and ``coarse_points``.
    """
    return {"sweep_seconds": pipeline.compute_seconds(rig, "robustness", controller="ours"),
            "sweep_points": int(stability.omega_rad_s.size + performance.omega_rad_s.size),
            "coarse_points": robust.robustness_grid().size}


def stability_mu_figure(stability: robust.StabilityReport):
    """The robust-stability mu of M = N11: both upper bounds and the exact real lower bound.

    Parameters
    ----------
    stability : robust.StabilityReport
        The report.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    upper_complex = "upper bound, complex D scaling"
    lower = "lower bound, exact real perturbation"
    figure, axis = plots.magnitude(
        stability.omega_rad_s,
        {upper_complex: stability.mu_upper_complex,
         "upper bound, real D-G scaling (AB13MD)": stability.mu_upper,
         lower: stability.mu_lower},
        title="Robust stability: mu of M = N11", ylabel="mu (-)", db=False,
        styles={upper_complex: {"linestyle": ":"}, lower: {"linestyle": "--"}})
    axis.axvline(stability.critical_frequency_rad_s, color="0.4", linestyle=":",
                 label="critical frequency")
    axis.legend(fontsize=8)
    return figure


def critical_summary(stability: robust.StabilityReport, m_critical: np.ndarray,
                     mu_bound: float) -> str:
    """AB13MD at the critical frequency beside the sweep, the spectral radius and sigma-bar.

    Parameters
    ----------
    stability : robust.StabilityReport
        The report whose sweep is compared.
    m_critical : numpy.ndarray
        M = N11 at the critical frequency, 3 x 3.
    mu_bound : float
        AB13MD's bound for it.

    Returns
    -------
    str
        One line.
    """
    critical = stability.critical_frequency_rad_s
    return (f"at {critical:.2f} rad/s: AB13MD gives mu <= {mu_bound:.5f} (the sweep: "
            f"{np.interp(critical, stability.omega_rad_s, stability.mu_upper):.5f}); "
            f"spectral radius {np.max(np.abs(np.linalg.eigvals(m_critical))):.5f}, "
            f"largest singular value {np.linalg.norm(m_critical, 2):.5f}")


def check_critical(check: Checks, stability: robust.StabilityReport, m_critical: np.ndarray,
                   mu_bound: float) -> None:
    """AB13MD at the critical frequency gives the sweep's bound, and no more than sigma-bar.

    Parameters
    ----------
    check : Checks
        The cell's checks, to add to.
    stability : robust.StabilityReport
        The report whose sweep is compared.
    m_critical : numpy.ndarray
        M = N11 at the critical frequency.
    mu_bound : float
        AB13MD's bound for it.
    """
    swept = np.interp(stability.critical_frequency_rad_s, stability.omega_rad_s,
                      stability.mu_upper)
    check.that(abs(mu_bound - swept) < AB13MD_TOLERANCE * mu_bound,
               "AB13MD at the critical frequency gives the bound of the sweep")
    check.that(mu_bound <= np.linalg.norm(m_critical, 2) * (1 + EXACT_TOLERANCE),
               "the D-G bound lies no higher than the largest singular value of M")


def pole_nearest_axis(stability: robust.StabilityReport) -> complex:
    """The destabilized closed-loop pole nearest the imaginary axis.

    Parameters
    ----------
    stability : robust.StabilityReport
        The report.

    Returns
    -------
    complex
        The pole, rad/s.
    """
    poles = stability.destabilized_poles
    return poles[np.argmin(np.abs(poles.real))]


def _stability_row(report: robust.StabilityReport) -> dict:
    pole = pole_nearest_axis(report)
    return {
        "stability margin, lower bound (%)": report.margin_lower_pct,
        "destabilizing perturbation (%)": report.margin_upper_pct,
        "critical frequency (rad/s)": report.critical_frequency_rad_s,
        "kt at destabilization (N m/A)": report.destabilizing_parameters["kt"],
        "B at destabilization (N m s)": report.destabilizing_parameters["B"],
        "k at destabilization (N/m)": report.destabilizing_parameters["k"],
        "closed-loop pole nearest the axis (rad/s)": f"{pole.real:.2e} {pole.imag:+.3f}j",
    }


def stability_values(stability: robust.StabilityReport) -> dict[str, float]:
    """The numbers of the robust-stability prose.

    Parameters
    ----------
    stability : robust.StabilityReport
        Our controller's report.

    Returns
    -------
    dict
        Margins, critical frequency, the multiple of the box and the pole nearest the axis.
    """
    pole = pole_nearest_axis(stability)
    return {"rs_lower": stability.margin_lower_pct, "rs_upper": stability.margin_upper_pct,
            "rs_freq": stability.critical_frequency_rad_s,
            "rs_times": stability.margin_upper_pct / 100,
            "rs_pole_real": float(pole.real), "rs_pole_imag": float(abs(pole.imag))}


def performance_discs_figure(plant: ForcePlantParameters, uncertainty: robust.Uncertainty,
                             controller: control.LTI, weights: Weights,
                             performance: robust.PerformanceReport):
    """The |W1| discs around -1 and the perturbed loops at the box's corners at the worst-case
    frequency and at :data:`DISC_FREQUENCIES_RAD_S` (thesis Figure 4.30).

    Parameters
    ----------
    plant : ForcePlantParameters
        The nominal plant.
    uncertainty : robust.Uncertainty
        The relative uncertainties.
    controller : control.LTI
        K.
    weights : Weights
        The design's weights (W1 sets the radii).
    performance : robust.PerformanceReport
        The report whose worst-case frequency comes first.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    figure, axis = plt.subplots(figsize=(8.6, 5.2), layout="constrained")
    marks = np.array([performance.worst_gain_frequency_rad_s, *DISC_FREQUENCIES_RAD_S])
    radii = np.abs(freq.siso_response(weights.W1, marks))
    points = (robust.perturbed_plant_responses(plant, uncertainty, robust.box_samples(2), marks)
              * freq.siso_response(controller, marks))
    angle = np.linspace(0, 2 * np.pi, 200)
    extent = [points.ravel()]  # every disc and every perturbed point, so that the axes hold them
    for i, (frequency, radius) in enumerate(zip(marks, radii)):
        extent.append(np.array([complex(-1 - radius, -radius), complex(-1 + radius, radius)]))
        axis.plot(-1 + radius * np.cos(angle), radius * np.sin(angle), color=f"C{i + 1}",
                  linewidth=0.8,
                  label=(f"|W1| disc at {frequency:.1f} rad/s (worst case)" if i == 0
                         else f"|W1| disc at {frequency:g} rad/s"))
        axis.plot(points[:, i].real, points[:, i].imag, ".", color=f"C{i + 1}")
    nominal = (freq.siso_response(model.force_plant_tf(plant), NYQUIST_OMEGA_RAD_S)
               * freq.siso_response(controller, NYQUIST_OMEGA_RAD_S))
    axis.plot(nominal.real, nominal.imag, color="C0", linewidth=1.5, label="nominal loop")
    axis.plot([-1], [0], "k+", markersize=12, markeredgewidth=2)
    extent = np.concatenate(extent)
    pad = 0.08 * max(np.ptp(extent.real), np.ptp(extent.imag))
    axis.set_xlim(extent.real.min() - pad, extent.real.max() + pad)
    axis.set_ylim(extent.imag.min() - pad, extent.imag.max() + pad)
    axis.set_aspect("equal")
    axis.set_xlabel("Real part")
    axis.set_ylabel("Imaginary part")
    axis.set_title("Performance discs and perturbed loops")
    axis.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7)
    return figure


def performance_mu_figure(performance: robust.PerformanceReport):
    """The robust-performance mu of N with the performance block (thesis eq. 4.39-4.40), its
    lower bound and the nominal performance.

    Parameters
    ----------
    performance : robust.PerformanceReport
        The report.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    lower, nominal = "mu lower bound (real perturbations)", "nominal performance"
    figure, axis = plots.magnitude(
        performance.omega_rad_s,
        {"mu upper bound (AB13MD)": performance.mu_upper, lower: performance.mu_lower,
         nominal: performance.nominal_performance},
        title="Robust performance: mu of N with the performance block", ylabel="mu (-)",
        db=False, styles={lower: {"linestyle": "--"}, nominal: {"linestyle": ":"}})
    axis.axhline(1.0, color="k", linewidth=0.8)
    axis.legend(fontsize=8)
    return figure


def _performance_row(report: robust.PerformanceReport) -> dict:
    return {
        "performance margin, lower bound (%)": report.margin_lower_pct,
        "performance margin, upper bound (%)": report.margin_upper_pct,
        "worst-case gain at 100 %": report.worst_gain,
        "at frequency (rad/s)": report.worst_gain_frequency_rad_s,
        "nominal performance (peak)": float(np.max(report.nominal_performance)),
    }


THESIS_CLAIMS = {
    "stability": {"stability margin, lower bound (%)": "robust.ours.rs_margin_lower_pct",
                  "destabilizing perturbation (%)": "robust.ours.rs_margin_upper_pct",
                  "critical frequency (rad/s)": "robust.ours.rs_critical_frequency_rad_s"},
    "performance": {"performance margin, lower bound (%)": "robust.ours.rp_margin_pct",
                    "worst-case gain at 100 %": "robust.ours.rp_worst_gain",
                    "at frequency (rad/s)": "robust.ours.rp_critical_frequency_rad_s"},
}
"""The rows of each report's table that the thesis's section 4.7.3 states, by claim id."""


def report_table(reports: Mapping[str, pipeline.ControllerRobustness], label: str,
                 which: str) -> pd.DataFrame:
    """The robust-stability or robust-performance report: the thesis's section 4.7.3, the
    printed controller and ours.

    Parameters
    ----------
    reports : Mapping[str, pipeline.ControllerRobustness]
        The reports of :func:`reports`.
    label : str
        The printed controller's column (:func:`printed_label`).
    which : str
        ``"stability"`` or ``"performance"``.

    Returns
    -------
    pandas.DataFrame
        One column per source.

    Raises
    ------
    KeyError
        For another ``which``.
    """
    row = {"stability": _stability_row, "performance": _performance_row}[which]
    by_id = claims.claims_by_id()
    return pd.DataFrame({
        "thesis (section 4.7.3)": {name: by_id[key].thesis
                                   for name, key in THESIS_CLAIMS[which].items()},
        label: row(getattr(reports["printed"], which)),
        "our central controller, our plant": row(getattr(reports["ours"], which)),
    })


def resonance_rad_s(plant: ForcePlantParameters) -> float:
    """The force plant's resonance: the modulus of its first pole.

    Parameters
    ----------
    plant : ForcePlantParameters
        The plant.

    Returns
    -------
    float
        rad/s.
    """
    return float(abs(np.asarray(model.force_plant_tf(plant).poles())[0]))


def performance_values(rig: DataFolder, designs: pipeline.Designs,
                       reports: Mapping[str, pipeline.ControllerRobustness]) -> dict:
    """The numbers and sentences of the robust-performance prose.

    Parameters
    ----------
    rig : DataFolder
        The data folder (its constants for the spring's caveat).
    designs : pipeline.Designs
        The designs (our plant and the tracking bandwidth).
    reports : Mapping[str, pipeline.ControllerRobustness]
        The reports of :func:`reports`.

    Returns
    -------
    dict
        Glue name to value, in the order of the prose.
    """
    ours = reports["ours"].performance
    resonance = resonance_rad_s(pipeline.plants(rig).ours)
    tracking_bandwidth_rad_s = 2 * np.pi * designs.ours.analysis.bandwidth_Hz
    worst = ours.worst_gain_frequency_rad_s
    return {
        "rp_margin": ours.margin_lower_pct,
        "rp_gain": ours.worst_gain,
        "rp_freq": worst,
        "printed_rp_margin": reports["printed"].performance.margin_lower_pct,
        "printed_rs_margin": reports["printed"].stability.margin_lower_pct,
        "plant_resonance_rad_s": resonance,
        "rp_tracking_bw_rad_s": tracking_bandwidth_rad_s,
        "rp_over_tracking_bw": worst / tracking_bandwidth_rad_s,
        "rp_nearer": ("nearer the plant's resonance than that bandwidth"
                      if abs(worst - resonance) < abs(worst - tracking_bandwidth_rad_s)
                      else "nearer that bandwidth than the plant's resonance"),
        "rp_sides": prose.bounds_sides(ours.margin_lower_pct, ours.worst_gain),
        "rp_verdict": prose.robust_performance(ours.margin_lower_pct, ours.worst_gain),
        "spring_caveat": prose.spring_caveat(rig.constants),
    }


def printed_controller_sentence(reports: Mapping[str, pipeline.ControllerRobustness],
                                is_reference: bool) -> str:
    """What the printed controller's margins say, on the thesis's plant or on this rig's.

    Parameters
    ----------
    reports : Mapping[str, pipeline.ControllerRobustness]
        The reports of :func:`reports`.
    is_reference : bool
        Whether the data folder is the thesis's reference data.

    Returns
    -------
    str
        The paragraph, Markdown.
    """
    printed = reports["printed"]
    rp, rs = printed.performance.margin_lower_pct, printed.stability.margin_lower_pct
    if is_reference:
        return (f"The printed controller on the thesis's plant is more sensitive: "
                f"{rp:.1f} % for performance and {rs:.0f} % for stability. It cancels the "
                "resonance with rounded zeros, on a spring constant that we had to reconstruct, "
                "and a few per cent in the spring constant moves those numbers by several per "
                "cent. The thesis draws the same conclusion for its controller.")
    return (f"The printed controller of thesis eq. 4.29, designed for the thesis's bench, is "
            f"shown on this rig's plant for comparison only: {rp:.1f} % for performance and "
            f"{rs:.0f} % for stability. It is not a controller for this rig.")


def conditions_table(reports: Mapping[str, pipeline.ControllerRobustness],
                     designs: pipeline.Designs, label: str) -> pd.DataFrame:
    """The four conditions of thesis eq. 4.42 for the printed controller and ours.

    Parameters
    ----------
    reports : Mapping[str, pipeline.ControllerRobustness]
        The reports of :func:`reports`.
    designs : pipeline.Designs
        The designs (nominal stability).
    label : str
        The printed controller's column (:func:`printed_label`).

    Returns
    -------
    pandas.DataFrame
        One column per controller.
    """
    def conditions(name: str) -> dict:
        stability, performance = reports[name].stability, reports[name].performance
        return {
            "nominal stability (closed-loop poles in the left half-plane)":
                designs.by_name(name).analysis.internally_stable,
            "nominal performance: peak of sigma(N22) < 1":
                float(np.max(performance.nominal_performance)),
            "robust stability: peak of mu(N11) < 1 (upper bound)":
                float(np.max(stability.mu_upper)),
            "robust performance: peak of mu(N) < 1 (upper bound)":
                float(np.max(performance.mu_upper)),
        }

    return pd.DataFrame({label: conditions("printed"),
                         "our central controller, our plant": conditions("ours")})


def brute_force_table(stability: robust.StabilityReport, performance: robust.PerformanceReport,
                      brute: robust.BruteForceLevels) -> pd.DataFrame:
    """The mu brackets beside the first failures brute force finds.

    Parameters
    ----------
    stability : robust.StabilityReport
        Our robust-stability report.
    performance : robust.PerformanceReport
        Our robust-performance report.
    brute : robust.BruteForceLevels
        The brute-force levels (:func:`fes.pipeline.brute_force`).

    Returns
    -------
    pandas.DataFrame
        One row for stability, one for performance.
    """
    return pd.DataFrame(
        {
            "mu: guaranteed up to (%)": [stability.margin_lower_pct,
                                         performance.margin_lower_pct],
            "mu: fails at (%)": [stability.margin_upper_pct, performance.margin_upper_pct],
            "brute force: first failure (%)": [100 * brute.stability, 100 * brute.performance],
        },
        index=["robust stability", "robust performance"],
    )


def friction_damping_values(rig: DataFolder, plant: ForcePlantParameters) -> dict[str, float]:
    """The Coulomb friction's equivalent viscous damping at the resonance, B_eq = 4 T_c /
    (pi Theta omega) (describing function), for a force oscillation of
    :data:`FORCE_AMPLITUDE_N`.

    Parameters
    ----------
    rig : DataFolder
        The data folder (its identification gives the friction torque; NaN without one).
    plant : ForcePlantParameters
        Our plant.

    Returns
    -------
    dict
        The force (N), the motor's angle amplitude (mrad) and B_eq over the identified B.
    """
    identified = pipeline.identification(rig)
    friction_torque = identified.friction_torque_Nm if identified is not None else float("nan")
    angle_amplitude = (FORCE_AMPLITUDE_N * 2 * np.pi
                       / (plant.spring_constant_N_per_m * plant.lead_m))
    damping = ident.coulomb_equivalent_damping_N_m_s(friction_torque, angle_amplitude,
                                                     resonance_rad_s(plant))
    return {"bdf_force_N": FORCE_AMPLITUDE_N, "bdf_angle_mrad": 1e3 * angle_amplitude,
            "bdf_ratio": damping / plant.damping_N_m_s}


# --- the delay -----------------------------------------------------------------------------------

def sampled_delays(designs: pipeline.Designs, sample_time_s: float) -> SampledDelays:
    """Our design's sampled loop with 0 to 5 samples of computation delay
    (:func:`fes.design.sampled.sampled_delays`).

    Parameters
    ----------
    designs : pipeline.Designs
        The designs (ours is delayed).
    sample_time_s : float
        The sample time, s.

    Returns
    -------
    SampledDelays
        The rows and the delay survived.
    """
    ours = designs.ours
    return sampled.sampled_delays(ours.plant, ours.controller, sample_time_s,
                                  ours.analysis.margins.delay_margin_s)


def sampled_delay_table(delays: SampledDelays):
    """The rows of :class:`SampledDelays` as a formatted table.

    Parameters
    ----------
    delays : SampledDelays
        The sampled loop's delays.

    Returns
    -------
    pandas.io.formats.style.Styler
        One row per delay in samples.
    """
    table = pd.DataFrame(delays.rows).T.rename_axis("samples of computation delay")
    return table.style.format({"gain margin (dB)": "{:.2f}", "phase margin (deg)": "{:.1f}",
                               "largest closed-loop |z|": "{:.4f}"})


def sampled_delay_values(delays: SampledDelays, designs: pipeline.Designs) -> dict:
    """The numbers of the delay-margin prose.

    Parameters
    ----------
    delays : SampledDelays
        The sampled loop's delays.
    designs : pipeline.Designs
        The designs (our continuous margins).

    Returns
    -------
    dict
        Glue name to value.
    """
    margins = designs.ours.analysis.margins
    shown, failed = delays.rows[delays.shown], delays.rows[delays.failed]
    return {"delay_margin_ms": 1e3 * delays.delay_margin_s,
            "delay_margin_samples": delays.delay_margin_s / delays.sample_time_s,
            "delay_pm": margins.phase_margin_deg, "delay_wc": margins.gain_crossover_rad_s,
            "samples_survived": delays.survived, "samples_failed": delays.failed,
            "survived_gm": shown["gain margin (dB)"], "survived_pm": shown["phase margin (deg)"],
            "survived_pole": shown["largest closed-loop |z|"],
            "failed_pole": failed["largest closed-loop |z|"]}


def delay_mu_figure(delay: robust.DelayStudy):
    """Robust stability with the delay: mu for the parameters, the delay and both, under the
    first-order and the exact cover.

    Parameters
    ----------
    delay : robust.DelayStudy
        The study of :func:`fes.pipeline.delay_study`.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    first, exact = delay.first_order, delay.exact
    curves = {
        "parameters only (real)": (first.mu_parametric, {"color": "C0"}),
        "delay only, first-order cover |W_I T|": (first.mu_delay,
                                                  {"color": "C1", "linestyle": "--"}),
        "delay only, exact cover |l_I T|": (exact.mu_delay, {"color": "C1"}),
        "parameters and delay, first-order cover": (first.mu_both,
                                                    {"color": "C2", "linestyle": "--"}),
        "parameters and delay, exact cover": (exact.mu_both, {"color": "C2"}),
    }
    figure, axis = plots.magnitude(
        delay.omega_rad_s, {label: values for label, (values, _) in curves.items()},
        title=f"Robust stability with a {1e3 * delay.delay_s:.1f} ms delay",
        ylabel="mu upper bound (-)", db=False,
        styles={label: style for label, (_, style) in curves.items()})
    axis.axhline(1.0, color="k", linewidth=0.8)
    axis.legend(fontsize=7)
    return figure


def tight_index(delay: robust.DelayStudy) -> int:
    """Where the first-order cover comes closest to the exact error (its factor is set there).

    Parameters
    ----------
    delay : robust.DelayStudy
        The study.

    Returns
    -------
    int
        Index into ``delay.omega_rad_s``.
    """
    return int(np.argmin(delay.cover_ratio))


def delay_values(delay: robust.DelayStudy, designs: pipeline.Designs) -> dict:
    """The numbers and the verdict of the delay-as-uncertainty prose.

    Parameters
    ----------
    delay : robust.DelayStudy
        The study of :func:`fes.pipeline.delay_study`.
    designs : pipeline.Designs
        The designs (our gain crossover).

    Returns
    -------
    dict
        Glue name to value.
    """
    first, exact = delay.first_order, delay.exact
    tight = tight_index(delay)
    cover = robust.delay_weight(delay.delay_s, delay.omega_rad_s)
    crossover = designs.ours.analysis.margins.gain_crossover_rad_s
    return {
        "delay_ms": 1e3 * delay.delay_s,
        # W_I(j omega) tends to c theta / (theta / 2) = 2 c at high frequency.
        "cover_factor": float(np.abs(freq.siso_response(cover, np.array([1e12])))[0]) / 2.0,
        "cover_tight_rad_s": float(delay.omega_rad_s[tight]),
        "cover_tight_wtheta": float(delay.omega_rad_s[tight] * delay.delay_s),
        "cover_excess_at_wc": float(np.interp(crossover, delay.omega_rad_s, delay.cover_ratio)),
        "delay_margin_parametric": first.margin_pct("parametric"),
        "delay_margin_delay": first.margin_pct("delay"),
        "delay_margin_both": first.margin_pct("both"),
        "exact_margin_delay": exact.margin_pct("delay"),
        "exact_margin_both": exact.margin_pct("both"),
        "delay_critical_rad_s": float(delay.omega_rad_s[np.argmax(exact.mu_both)]),
        "joint_verdict": (
            "so the loop is robustly stable to its parameters and its delay together, with "
            f"{exact.margin_pct('both') - 100:.0f} % to spare where the parameters alone had "
            f"{exact.margin_pct('parametric') - 100:.0f} % to spare"
            if exact.margin_pct("both") > 100 else
            "so the loop is not guaranteed to stay stable with its parameters and its delay "
            "together"),
    }


def check_delay(check: Checks, delay: robust.DelayStudy, delays: SampledDelays,
                is_reference: bool) -> None:
    """The covers and margins of the delay section: the first-order cover lies above the exact
    error and touches it, the exact cover gives larger margins, the parameters lower the delay's;
    on the reference data, the sampled loop survives the pinned number of samples,
    in line with the continuous delay margin, and the margins are as the prose reads them.

    Parameters
    ----------
    check : Checks
        The cell's checks, to add to.
    delay : robust.DelayStudy
        The study of :func:`fes.pipeline.delay_study`.
    delays : SampledDelays
        The sampled loop's delays.
    is_reference : bool
        Whether the data folder is the thesis's reference data.
    """
    first, exact, ratio = delay.first_order, delay.exact, delay.cover_ratio
    tight = tight_index(delay)
    check.that(np.all(ratio >= 1 - COVER_TOLERANCE),
               "the first-order cover lies above the delay's exact relative error on the grid")
    check.that(abs(ratio[tight] - 1) < EXACT_TOLERANCE,
               "the first-order cover touches the exact error where its factor is set")
    check.that(np.allclose(exact.mu_parametric, first.mu_parametric),
               "the parametric mu does not depend on the delay cover")
    check.that(exact.margin_pct("delay") > first.margin_pct("delay"),
               "the exact cover gives the delay a larger margin than the first-order cover")
    check.that(exact.margin_pct("both") > first.margin_pct("both"),
               "the exact cover gives parameters and delay together a larger margin")
    check.that(exact.margin_pct("both") < exact.margin_pct("delay"),
               "adding the parameters to the delay lowers the margin")
    if not is_reference:
        return
    margin_samples = delays.delay_margin_s / delays.sample_time_s
    check.that(delays.rows[0]["stable"], "the sampled loop without computation delay is stable")
    check.pinned("robust.delay.parametric_margin_pct", first.margin_pct("parametric"))
    check.pinned("robust.delay.exact_delay_margin_pct", exact.margin_pct("delay"))
    check.pinned("robust.delay.exact_joint_margin_pct", exact.margin_pct("both"))
    check.that(100 < exact.margin_pct("both") < exact.margin_pct("delay"),
               "the joint margin with the exact cover lies between 100 % and the delay's own")
    check.pinned("robust.delay.samples_survived", delays.survived)
    check.that(delays.survived + DELAY_MARGIN_SLACK_SAMPLES < margin_samples
               < delays.survived + 1 + DELAY_MARGIN_SLACK_SAMPLES,
               "the continuous delay margin lies between the delays the sampled loop survives "
               "and fails at")
    check.that(delay.omega_rad_s[tight] * delay.delay_s > FAR_ABOVE_CROSSOVER_OMEGA_THETA,
               "the first-order cover is tight far above the crossover")


# --- the optimal controller and the claims -------------------------------------------------------

def optimal_values(designs: pipeline.Designs,
                   reports: Mapping[str, pipeline.ControllerRobustness]) -> dict[str, float]:
    """The optimal controller's margins and gamma, for the prose.

    Parameters
    ----------
    designs : pipeline.Designs
        The designs.
    reports : Mapping[str, pipeline.ControllerRobustness]
        The reports of :func:`reports`.

    Returns
    -------
    dict
        ``opt_rs``, ``opt_rp`` and ``opt_gamma``.
    """
    optimal = reports["optimal"]
    return {"opt_rs": optimal.stability.margin_lower_pct,
            "opt_rp": optimal.performance.margin_lower_pct, "opt_gamma": designs.optimal.gamma}


def optimal_table(reports: Mapping[str, pipeline.ControllerRobustness]) -> pd.DataFrame:
    """Our central controller's margins and worst-case gain beside the optimal controller's.

    Parameters
    ----------
    reports : Mapping[str, pipeline.ControllerRobustness]
        The reports of :func:`reports`.

    Returns
    -------
    pandas.DataFrame
        One column per controller.
    """
    def column(name: str) -> list[float]:
        report = reports[name]
        return [report.stability.margin_lower_pct, report.performance.margin_lower_pct,
                report.performance.worst_gain]

    return pd.DataFrame(
        {"ours (central at the design's bound)": column("ours"), "optimal": column("optimal")},
        index=["stability margin (%)", "performance margin (%)", "worst-case gain at 100 %"])


def robust_claim_ids() -> list[str]:
    """The claims of section 4.7 in the registry.

    Returns
    -------
    list of str
        The ids starting with ``robust.``.
    """
    return notebook.claim_ids("robust.")


def claims_table(ledger: claims.Ledger) -> pd.DataFrame:
    """The ledger's rows of the claims of section 4.7.

    Parameters
    ----------
    ledger : claims.Ledger
        The compared claims (:func:`fes.pipeline.ledger`).

    Returns
    -------
    pandas.DataFrame
        One row per claim.
    """
    return notebook.claims_table(ledger, robust_claim_ids())


def check_against_brute_force(check: Checks, lft_gap: float,
                              reports: Mapping[str, pipeline.ControllerRobustness],
                              brute: robust.BruteForceLevels) -> None:
    """The LFT reproduces the perturbed plant, the mu brackets contain what brute force finds,
    and the destabilizing perturbation puts poles on the imaginary axis.

    Parameters
    ----------
    check : Checks
        The cell's checks, to add to.
    lft_gap : float
        :func:`lft_closure_gap`.
    reports : Mapping[str, pipeline.ControllerRobustness]
        The reports of :func:`reports` (ours is checked).
    brute : robust.BruteForceLevels
        The brute-force levels.
    """
    stability, performance = reports["ours"].stability, reports["ours"].performance
    pole = pole_nearest_axis(stability)
    check.that(lft_gap < EXACT_TOLERANCE,
               "closing the LFT with a chosen Delta gives the perturbed plant")
    check.that(stability.margin_lower_pct / 100 * (1 - GRID_RESOLUTION) <= brute.stability
               <= stability.margin_upper_pct / 100 * (1 + BISECTION_RESOLUTION),
               "the brute-force stability level lies inside the mu bracket")
    check.that(performance.margin_lower_pct / 100
               <= brute.performance * (1 + PERFORMANCE_LEVEL_TOLERANCE),
               "the brute-force performance level lies no lower than the RP margin")
    check.that(abs(pole.real) < AXIS_POLE_TOLERANCE * abs(pole),
               "the destabilizing perturbation puts a closed-loop pole on the imaginary axis")


