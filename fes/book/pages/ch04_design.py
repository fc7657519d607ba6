"""What ``book/ch04_design.ipynb`` computes for its figures, tables, sentences and hidden checks.

Chapter 4 of the thesis: the mixed-sensitivity design (sections 4.1-4.6), the cancellation of
the resonance and its four-block remedy, the stacked cost, the bandwidths, the choice of gamma,
the controller's way to the rig's sample rate, and the feedforward of section 4.8. The
notebook narrates and calls; each function here reads the designs of :func:`fes.pipeline.designs`
(``designs.printed``, ``designs.ours``, ``designs.optimal``) and returns numbers, tables or
figures. The exercise solutions stay in the notebook.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Mapping

import control
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.patches import FancyBboxPatch

from fes import pipeline
from fes.bench import export as bench
from fes.book import notebook, plots, prose
from fes.book.notebook import Checks, glue_all  # noqa: F401 (the notebook calls page.glue_all)
from fes.design import cancellation, feedforward, sampled, synthesis
from fes.design.synthesis import GAMMA_SWEEP_FACTORS, Implementation
from fes.folder import choices, data
from fes.folder.data import DataFolder
from fes.ledger import claims
from fes.lti import freq, lft, loop, weights
from fes.modelling import model

# --- thresholds of the hidden checks -----------------------------------------------------------

SAME_POLE_RELATIVE = 1e-4
"""Two poles closer than this, relative to the plant pole, are the same pole: the central
controller's cancellation is exact to the precision of its Riccati solutions, far below this."""

SAME_GAMMA_RELATIVE = 1e-6
"""``hinfsyn`` run in view and the pipeline's optimum bisect the same problem: they agree to the
bisection's tolerance."""

SAME_POLES_RELATIVE = 1e-6
"""SB10FD run in view and the pipeline's central controller solve the same Riccati equations."""

CANCELLED_GAP = 1e-5
"""A central controller's zero within this relative gap of the plant pole cancels it (its
Riccati solutions give it to many more digits)."""

OPTIMAL_CANCELLED_GAP = 0.05
"""The optimal controller, computed where the formulas are ill-conditioned, cancels less tightly
but still within this relative gap."""

GAMMAS_THAT_MUST_SOLVE = 4
"""Of the five bounds tried, at least this many give a central controller (the one nearest the
optimum may fail)."""

INEXACT_CANCELLATION_GAP = 0.05
"""With B halved the controller zero is more than this relative gap from the true plant pole."""

PINNED_SHARE = 0.2
"""The closed-loop pair is held at the controller zero when its distance to the zero is below
this share of its distance to the true plant pole."""

MODEL_DAMPING_TOLERANCE = 0.15
"""The closed loop keeps the model's damping ratio to within this relative difference."""

LIGHTER_DAMPING_FACTOR = 1.5
"""The closed loop's damping ratio is at least this factor above the lighter true plant's."""

BARELY_CHANGES = 0.1
"""A relative change of the disturbance step's peak below this 'barely changes' it."""

REMEDY_STEP_SHARE = 0.5
"""The remedy at least halves the disturbance step's peak of the three-block design."""

REMEDY_MOVES_POLE_GAP = 0.5
"""The remedy's closed-loop pair sits more than this relative gap from the plant pole."""

RUNAWAY_POLE_RAD_S = -1e7
"""Within a millionth of the optimum the central controller has a pole beyond this: no sampled
implementation could realise it."""

H2_LIMIT_TOLERANCE = 0.05
"""Far above the optimum the margins equal the H2 controller's to this many dB and degrees."""

MONOTONE_FROM_ROW = 3
"""The phase margin falls monotonically from this row of the gamma sweep on; the rows nearer the
optimum are ill-conditioned."""

SINGLE_PRECISION_TOLERANCE_N = 0.01
"""Single precision changes the answer to a 1000 N step by less than this, N."""

SAME_SIZE_RATIO = 2.0
"""Two currents are 'about the same size' when neither is more than this multiple of the
other."""

AUGW_RELATIVE_GAP = 1e-6
"""The generalized plant closed with our controller matches eq. 4.24's column to this."""

NORM_AGREEMENT_RELATIVE = 1e-3
"""The analysed norm and python-control's ``norm(., "inf")`` agree to this share of gamma."""

DISCRETE_ERROR_20HZ = 0.02
"""The Tustin controller follows the continuous one to this relative error up to 20 Hz."""

DC_SHARE_OF_PEAK = 0.5
"""The stacked cost at the lowest frequency stays above this share of its peak."""

STACKED_PEAK_TOLERANCE = 1e-3
"""The stacked cost's peak on the grid equals the achieved norm to this."""

HEADROOM_dB = 0.3
"""No single weighted map comes closer than this to the stacked peak, dB."""

STACKED_PEAK_BAND_OF_CROSSOVER = (0.4, 0.6)
"""On the reference data the stacked cost peaks at about half the gain crossover: between these
fractions of it. The cost is flat near its peak, so the peak's grid frequency is not pinned, but
at the band's edges it lies 2e-3 below the peak, far more than another processor's last bits
move it."""

HALF_POWER_DB = -10.0 * math.log10(2.0)
"""The -3 dB line, dB."""

PLATEAU_BAND_Hz = (10.0, 30.0)
"""The band of that plateau, Hz."""

# --- the specifications of "Weights from specifications" --------------------------------------

SPEC_PEAK_SENSITIVITY = 2.0
"""M of the standard performance weight: a modulus margin of 0.5."""

SPEC_BANDWIDTH_Hz = 10.0
"""omega_B / 2 pi of the performance weight: the 10 Hz requirement of section 3.1.2."""

SPEC_STATIC_ERROR = 1e-4
"""A of the performance weight: 0.1 N of error per 1000 N."""

SPEC_BOUND_FACTOR = 1.1
"""The specification design's bound, in multiples of its optimum."""

DISTURBANCE_WEIGHT_A = 0.01
"""W_d of the four-block remedy, A per unit of d: about the friction current of chapter 3."""

CANCELLATION_GAMMAS = (0.6, None, 1.5, 3.0, 10.0)
"""The bounds at which the cancellation is checked; ``None`` is our design's bound."""

ROUNDING_DIGITS = (4, 6, 8)
"""Significant digits to which the exported controller is rounded."""

DESIGN_NAMES = ("printed", "ours", "optimal")
"""The three controllers of the chapter, as :class:`fes.pipeline.Designs` names them."""




def _named(designs) -> dict[str, synthesis.Design]:
    return {name: getattr(designs, name) for name in DESIGN_NAMES}


def _loop_response(plant: control.LTI, controller: control.LTI, omega: np.ndarray) -> np.ndarray:
    return freq.siso_response(plant, omega) * freq.siso_response(controller, omega)


def _at_zero(system: control.LTI) -> float:
    return float(abs(freq.siso_response(system, np.array([0.0]))[0]))


def printed_on(rig: DataFolder) -> str:
    """Which plant the printed controller of eq. 4.29 is checked on, for the prose.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    str
        "the thesis's plant" on the reference data, else "this rig's plant".
    """
    return "the thesis's plant" if rig.is_reference else "this rig's plant"


def intro_values(rig: DataFolder) -> dict[str, object]:
    """The thesis's numbers and the rig's that the chapter's prose quotes from its start.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    dict[str, object]
        Glue name to value.
    """
    by_id = claims.claims_by_id()
    found = {key: by_id[claim_id].thesis for key, claim_id in (
        ("thesis_norm", "design.printed.closed_loop_hinf_norm"),
        ("thesis_gm", "design.printed.gain_margin_dB"),
        ("thesis_pm", "design.printed.phase_margin_deg"),
        ("thesis_bw", "design.printed.bandwidth_Hz"),
        ("thesis_rate", "design.prefilter_rate"),
        ("thesis_ff_constant", "ff.constant"),
        ("thesis_bw_requirement", "req.bandwidth"),
    )}
    found["plant_fn_intro"] = model.force_plant_modes(pipeline.plants(rig).ours).natural_frequency_Hz
    found["sample_rate_Hz"] = rig.constants.sample_rate_Hz
    found["printed_on"] = printed_on(rig)
    found["gamma_bound_text"] = choices.thesis_choices().gamma.value
    return found


def printed_warning(rig: DataFolder, printed: synthesis.Design) -> str | None:
    """The warning that the printed controller was designed for another plant (a rig's folder).

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    printed : synthesis.Design
        The printed controller of eq. 4.29 on this folder's plant.

    Returns
    -------
    str or None
        The Markdown paragraph, or None on the reference data.
    """
    if rig.is_reference:
        return None
    return (
        "**The printed controller was designed for another plant.** Thesis eq. 4.29 is the thesis's "
        "controller for the thesis's bench. On this data folder it is evaluated on "
        + ("the nominal process model of `rig.toml`" if rig.constants.nominal_process_gain_rad_per_A_s
           is not None else "this rig's identified plant")
        + f", for comparison only: there it gives a gain margin of "
        f"{printed.analysis.margins.gain_margin_dB:.2f} dB and a weighted norm of "
        f"{printed.analysis.closed_loop_hinf_norm:.3g}"
        + ("" if printed.analysis.internally_stable else ", and it does not even stabilize it")
        + ". It is not a controller for this rig; ours is.")


def loop_diagram():
    """The force loop of thesis Figure 4.1: prefilter F, controller K, plant P, with the
    reference r, disturbance d, noise n, error e, current u and output y.

    Returns
    -------
    matplotlib.figure.Figure
        The block diagram.
    """
    figure, axis = plt.subplots(figsize=(8.0, 3.0))
    for x, label in ((1.2, "F"), (3.6, "K"), (6.4, "P")):
        axis.add_patch(FancyBboxPatch((x, 0.6), 1.0, 0.8, boxstyle="round,pad=0.05",
                                      facecolor="#dbe5f1", edgecolor="0.2"))
        axis.text(x + 0.5, 1.0, label, ha="center", va="center", fontsize=13)
    for x, y in ((2.9, 1.0), (5.7, 1.0), (6.0, -0.3)):
        axis.add_patch(plt.Circle((x, y), 0.15, fill=False, color="0.2"))
    arrows = (((0.2, 1.0), (1.15, 1.0)), ((2.25, 1.0), (2.75, 1.0)), ((3.05, 1.0), (3.55, 1.0)),
              ((4.65, 1.0), (5.55, 1.0)), ((5.85, 1.0), (6.35, 1.0)), ((7.45, 1.0), (9.4, 1.0)),
              ((5.7, 1.9), (5.7, 1.15)), ((6.0, -1.0), (6.0, -0.45)))
    for start, end in arrows:
        axis.annotate("", xy=end, xytext=start, arrowprops={"arrowstyle": "->", "color": "0.2"})
    # The output y is tapped after the plant; the sensor noise n joins it on the way back, so the
    # loop feeds back the measurement y + n while y itself is the true force (thesis eq. 4.7).
    axis.plot([8.6, 8.6, 6.15], [1.0, -0.3, -0.3], color="0.2")
    axis.plot([5.85, 2.9, 2.9], [-0.3, -0.3, 0.85], color="0.2")
    axis.text(4.0, -0.2, "y + n", fontsize=9)
    for x, y, text in ((0.2, 1.15, "r"), (5.8, 1.8, "d"), (6.1, -0.95, "n"), (9.2, 1.15, "y"),
                       (3.1, 1.15, "e"), (4.9, 1.15, "u"), (2.6, 0.65, "-")):
        axis.text(x, y, text)
    axis.set_xlim(0, 10)
    axis.set_ylim(-1.1, 2.1)
    axis.set_axis_off()
    axis.set_title("Force loop: prefilter, controller, plant")
    return figure


# --- 4.1 internal stability --------------------------------------------------------------------

def slowest_is_the_plants(design: synthesis.Design) -> bool:
    """Whether the slowest closed-loop pole pair is the plant's own resonant pair, kept.

    Parameters
    ----------
    design : synthesis.Design
        A controller on its plant.

    Returns
    -------
    bool
        True when the closed-loop pole nearest the imaginary axis is the plant's upper resonant
        pole (or its conjugate) within :data:`SAME_POLE_RELATIVE`.
    """
    poles = design.analysis.closed_loop_poles
    slowest = poles[np.argmin(np.abs(poles.real))]
    plant_pole = cancellation.cancelled_pair(design.plant, design.controller).plant_pole
    return bool(min(abs(slowest - plant_pole), abs(np.conj(slowest) - plant_pole))
                < SAME_POLE_RELATIVE * abs(plant_pole))


def stability_sentence(designs) -> str:
    """Which of the three loops are internally stable (section 4.1), as a sentence.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.

    Returns
    -------
    str
        The sentence.
    """
    stable_names = [name for name, d in _named(designs).items() if d.analysis.internally_stable]
    if len(stable_names) == 3:
        return "All three loops are internally stable."
    return ("Only " + " and ".join(stable_names) + " are internally stable: the printed controller "
            "does not stabilize the plant of this data folder.")


def slowest_sentence(designs) -> str:
    """Whether our loop keeps the plant's resonant pair as its slowest poles, as a sentence.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.

    Returns
    -------
    str
        The sentence.
    """
    if slowest_is_the_plants(designs.ours):
        return ("The slowest closed-loop poles of our controller are not new: they are the plant's "
                "own resonant pair, left exactly where it was. The controller cancels the resonance "
                "rather than damps it, the lesson of the section *The resonance is cancelled, not "
                "damped* below.")
    return ("On this rig the slowest closed-loop poles are not the plant's resonant pair; the "
            "section *The resonance is cancelled, not damped* below shows where the controllers "
            "put it.")


def stability_table(designs) -> pd.DataFrame:
    """The closed-loop poles of the three loops: how many, the largest real part, stability.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.

    Returns
    -------
    pandas.DataFrame
        One column per controller.
    """
    return pd.DataFrame({
        name: {"closed-loop poles": len(d.analysis.closed_loop_poles),
               "largest real part (rad/s)": float(np.max(d.analysis.closed_loop_poles.real)),
               "internally stable": d.analysis.internally_stable}
        for name, d in _named(designs).items()})


# --- 4.2 loop shape ---------------------------------------------------------------------------

def gain_erodes_figure(ours: synthesis.Design):
    """Our loop gain scaled by 0.5, 1 and 2, each with its margins (thesis Figure 4.3).

    Parameters
    ----------
    ours : synthesis.Design
        Our central controller on our plant.

    Returns
    -------
    matplotlib.figure.Figure
        The Bode plot.
    """
    gain_grid = freq.frequency_grid(1e-1, 1e5, 4000)
    base_loop = _loop_response(ours.plant, ours.controller, gain_grid)
    responses = {}
    for scale in (0.5, 1.0, 2.0):
        margins = loop.stability_margins(gain_grid, scale * base_loop)
        responses[f"{scale:g} x L: GM {margins.gain_margin_dB:.1f} dB, "
                  f"PM {margins.phase_margin_deg:.1f} deg"] = scale * base_loop
    figure, (magnitude_axis, phase_axis) = plots.bode(gain_grid, responses,
                                                      title="More loop gain, smaller margins")
    magnitude_axis.axhline(0, color="k", linewidth=0.8)
    phase_axis.axhline(-180, color="k", linewidth=0.8)
    magnitude_axis.legend(fontsize=8)
    return figure


# --- 4.5-4.6 generalized plant and weights ----------------------------------------------------

@dataclass(frozen=True)
class AugwCheck:
    """The generalized plant of eq. 4.24 (``augw``), closed with a controller, beside the column
    (W1 S, W2 K S, W3 T) computed from P and K directly: ``relative_gap`` is their largest
    relative difference on the grid."""

    generalized: control.StateSpace
    closed: control.StateSpace
    relative_gap: float


def augw_check(plant: control.LTI, chosen: weights.Weights,
               controller: control.LTI) -> AugwCheck:
    """Close the generalized plant with ``controller`` and compare with eq. 4.24's column.

    Parameters
    ----------
    plant : control.LTI
        P.
    chosen : weights.Weights
        W1, W2, W3.
    controller : control.LTI
        K.

    Returns
    -------
    AugwCheck
        The generalized and closed plants and the relative gap.
    """
    generalized = synthesis.generalized_plant(plant, chosen)
    closed = lft.lower_lft(generalized, controller)
    check_omega = freq.frequency_grid(1e-1, 1e5, 2000)
    p_w, k_w = freq.siso_response(plant, check_omega), freq.siso_response(controller, check_omega)
    s_w = 1 / (1 + p_w * k_w)
    column = np.stack([freq.siso_response(chosen.W1, check_omega) * s_w,
                       freq.siso_response(chosen.W2, check_omega) * k_w * s_w,
                       freq.siso_response(chosen.W3, check_omega) * p_w * k_w * s_w], axis=1)
    gap = float(np.max(np.abs(freq.frequency_response(closed, check_omega)[:, :, 0] - column)
                       / np.abs(column)))
    return AugwCheck(generalized, closed, gap)


def weights_figure(chosen: weights.Weights):
    """The three weights of eq. 4.26-4.28, magnitude with template 1/|W| above, phase below.

    Parameters
    ----------
    chosen : weights.Weights
        W1, W2, W3.

    Returns
    -------
    matplotlib.figure.Figure
        Two rows of three panels.
    """
    weight_omega = freq.frequency_grid(1e-2, 1e7, 2000)
    figure, axes = plt.subplots(2, 3, figsize=(11.0, 5.8), sharex=True, layout="constrained")
    for column, (name, weight, unit) in enumerate(
            (("W1", chosen.W1, "1/N"), ("W2", chosen.W2, "1/A"), ("W3", chosen.W3, "1/N"))):
        response = freq.siso_response(weight, weight_omega)
        axes[0, column].semilogx(weight_omega, freq.magnitude_dB(response), label=f"|{name}|")
        axes[0, column].semilogx(weight_omega, -freq.magnitude_dB(response), "--",
                                 label=f"template 1/|{name}|")
        axes[1, column].semilogx(weight_omega, np.degrees(np.unwrap(np.angle(response))),
                                 color="C1", label=f"phase of {name}")
        axes[0, column].set_title(f"Weight {name} (in {unit}; template in {unit[2:]})")
        axes[0, column].set_ylabel("Magnitude (dB)" if column == 0 else "")
        axes[1, column].set_ylabel("Phase (deg)" if column == 0 else "")
        axes[1, column].set_xlabel("Frequency (rad/s)")
        for axis in axes[:, column]:
            axis.legend(fontsize=8)
    return figure


def w1_template_values(chosen: weights.Weights, omega: np.ndarray) -> dict[str, float]:
    """W1's template read as specifications: its levels at DC and at high frequency, and where
    it crosses 0 dB.

    Parameters
    ----------
    chosen : weights.Weights
        The weights.
    omega : numpy.ndarray
        The analysis grid, rad/s.

    Returns
    -------
    dict[str, float]
        Glue name to value.
    """
    w1_dc = _at_zero(chosen.W1)
    w1_hf = float(abs(freq.siso_response(chosen.W1, np.array([1e9]))[0]))
    w1_abs = np.abs(freq.siso_response(chosen.W1, omega))
    return {"w1_template_dc_dB": float(-20 * np.log10(w1_dc)),
            "w1_template_dc_N": 1000.0 / w1_dc,
            "w1_template_hf_dB": float(-20 * np.log10(w1_hf)),
            "w1_crossing_Hz": float(omega[np.argmin(np.abs(w1_abs - 1.0))] / (2 * np.pi))}


def check_synthesis_in_view(check: Checks, gamma_optimal: float, central: control.LTI,
                            designs) -> None:
    """The synthesis run in view (``hinfsyn``, SB10FD) gives the pipeline's optimum and central
    controller.

    Parameters
    ----------
    check : Checks
        The cell's checks.
    gamma_optimal : float
        The optimum ``hinfsyn`` found.
    central : control.LTI
        The central controller SB10FD built at our bound.
    designs : fes.pipeline.Designs
        The chapter's controllers.
    """
    check.that(abs(gamma_optimal - designs.optimal.gamma) < SAME_GAMMA_RELATIVE * designs.optimal.gamma,
               "hinfsyn run in view finds the optimum the pipeline found")
    check.that(np.allclose(np.sort_complex(central.poles()),
                           np.sort_complex(designs.ours.controller.poles()), rtol=SAME_POLES_RELATIVE),
               "the central controller built in view has the poles of our central controller")


# --- synthesis: printed, ours, optimal --------------------------------------------------------

def pole_list(system: control.LTI) -> str:
    """A system's poles, sorted by real then imaginary part, as text of 4 significant digits.

    Parameters
    ----------
    system : control.LTI
        The system.

    Returns
    -------
    str
        Comma-separated poles, rad/s.
    """
    poles = np.asarray(control.ss(system).poles())
    return ", ".join(f"{p.real:.4g}{p.imag:+.4g}j" if abs(p.imag) > 0 else f"{p.real:.4g}"
                     for p in sorted(poles, key=lambda z: (z.real, z.imag)))


def synthesis_table(rig: DataFolder, designs) -> pd.DataFrame:
    """The three controllers side by side: gamma, achieved norm, margins, bandwidth, peaks and
    poles (section 4.6).

    Parameters
    ----------
    rig : DataFolder
        The data folder (for which plant the printed controller is on).
    designs : fes.pipeline.Designs
        The chapter's controllers.

    Returns
    -------
    pandas.DataFrame
        One column per controller.
    """
    labelled = {f"printed, {printed_on(rig)}": designs.printed,
                "ours, central at the bound": designs.ours,
                "optimal, our plant": designs.optimal}
    return pd.DataFrame({
        name: {"gamma (bound or optimum)": d.gamma if not name.startswith("printed") else np.nan,
               "achieved ||F_l(P, K)||": d.analysis.closed_loop_hinf_norm,
               "gain margin (dB)": d.analysis.margins.gain_margin_dB,
               "phase margin (deg)": d.analysis.margins.phase_margin_deg,
               "gain crossover (rad/s)": d.analysis.margins.gain_crossover_rad_s,
               "bandwidth with F (Hz)": d.analysis.bandwidth_Hz,
               "peak |S|": d.analysis.peak_sensitivity,
               "peak |KS| (A/N)": d.analysis.peak_control_A_per_N,
               "controller poles (rad/s)": pole_list(d.controller)}
        for name, d in labelled.items()})


def synthesis_values(designs) -> dict[str, float]:
    """The optimum, our bound and the achieved norms the prose quotes.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.

    Returns
    -------
    dict[str, float]
        Glue name to value.
    """
    return {"gamma_opt": designs.optimal.gamma, "gamma_bound": designs.ours.gamma,
            "norm_printed": designs.printed.analysis.closed_loop_hinf_norm,
            "norm_ours": designs.ours.analysis.closed_loop_hinf_norm}


def bound_reading(rig: DataFolder, designs) -> str:
    """How the bound, the optimum and the achieved norms compare, as a paragraph.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    designs : fes.pipeline.Designs
        The chapter's controllers.

    Returns
    -------
    str
        The Markdown paragraph.
    """
    printed, ours, optimal = designs.printed, designs.ours, designs.optimal
    sentence = (
        f"The bound is gamma = {ours.gamma:.4f} ({designs.gamma_rule_applied} rule), while the "
        f"optimum these weights allow is {optimal.gamma:.3f}. The central controller at the bound "
        f"achieves a norm of {ours.analysis.closed_loop_hinf_norm:.3f}, below the bound as the "
        f"central controller guarantees, and the printed controller on {printed_on(rig)} "
        f"{printed.analysis.closed_loop_hinf_norm:.3f}"
        + (", below it too." if printed.analysis.closed_loop_hinf_norm < ours.gamma else
           ", above it: it was not designed for this plant."))
    if rig.is_reference:
        thesis = claims.claims_by_id()["design.printed.closed_loop_hinf_norm"].thesis
        sentence += (f" Neither equals the thesis's {thesis:.4f}. A bound is not an achieved value, "
                     "and the ledger records the claim as `differs` for that reason.")
    return sentence


def controllers_compared_figure(designs, omega: np.ndarray):
    """Poles and zeros of the printed and our controller, and their relative difference over
    frequency.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.
    omega : numpy.ndarray
        The analysis grid, rad/s.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels.
    """
    figure, (pz_axis, diff_axis) = plt.subplots(1, 2, figsize=(10.0, 4.0))
    for label, system, marker in (("printed", designs.printed.controller, "x"),
                                  ("ours", designs.ours.controller, "+")):
        poles, zeros = np.asarray(system.poles()), np.asarray(system.zeros())
        poles, zeros = poles[np.abs(poles) < 1e5], zeros[np.abs(zeros) < 1e5]
        pz_axis.plot(poles.real, poles.imag, marker, markersize=10, markeredgewidth=2,
                     linestyle="none", label=f"poles, {label}")
        pz_axis.plot(zeros.real, zeros.imag, "o" if label == "printed" else "s", fillstyle="none",
                     markersize=9, linestyle="none", label=f"zeros, {label}")
    pz_axis.set_xlabel("Real part (rad/s)")
    pz_axis.set_ylabel("Imaginary part (rad/s)")
    pz_axis.set_title("Controller poles and zeros")
    pz_axis.legend(fontsize=7)
    diff_axis.loglog(omega, _relative_difference(designs, omega), label="|K_ours / K_printed - 1|")
    diff_axis.set_xlabel("Frequency (rad/s)")
    diff_axis.set_ylabel("Relative difference (-)")
    diff_axis.set_title("Frequency responses compared")
    diff_axis.legend()
    return figure


def _relative_difference(designs, omega: np.ndarray) -> np.ndarray:
    return np.abs(freq.siso_response(designs.ours.controller, omega)
                  / freq.siso_response(designs.printed.controller, omega) - 1)


def median_relative_difference_pct(designs, omega: np.ndarray) -> float:
    """Median of |K_ours / K_printed - 1| between 1 and 10^4 rad/s, in %.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.
    omega : numpy.ndarray
        The analysis grid, rad/s.

    Returns
    -------
    float
        The median relative difference, %.
    """
    band = (omega > 1) & (omega < 1e4)
    return 100 * float(np.median(_relative_difference(designs, omega)[band]))


# --- loop gain and margins --------------------------------------------------------------------

def _loop_gains(designs, omega: np.ndarray) -> dict[str, np.ndarray]:
    return {name: _loop_response(d.plant, d.controller, omega)
            for name, d in (("printed", designs.printed), ("ours", designs.ours))}


def loop_gain_figure(designs, omega: np.ndarray):
    """Bode plot of L = P K of the printed and our loop, with the printed loop's margins.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.
    omega : numpy.ndarray
        The analysis grid, rad/s.

    Returns
    -------
    matplotlib.figure.Figure
        The Bode plot.
    """
    figure, (magnitude_axis, phase_axis) = plots.bode(omega, _loop_gains(designs, omega),
                                                      title="Loop gain L = P K")
    magnitude_axis.axhline(0, color="k", linewidth=0.8)
    phase_axis.axhline(-180, color="k", linewidth=0.8)
    m = designs.printed.analysis.margins
    magnitude_axis.vlines(m.phase_crossover_rad_s, -m.gain_margin_dB, 0, color="C2",
                          linewidth=2.5, label="gain margin (printed)")
    phase_axis.vlines(m.gain_crossover_rad_s, -180, -180 + m.phase_margin_deg, color="C3",
                      linewidth=2.5, label="phase margin (printed)")
    magnitude_axis.set_xlim(1e-1, 1e5)
    magnitude_axis.legend()
    phase_axis.legend()
    return figure


def margin_values(rig: DataFolder, designs) -> dict[str, float]:
    """The plant's natural frequency and the printed and our margins with their crossovers.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    designs : fes.pipeline.Designs
        The chapter's controllers.

    Returns
    -------
    dict[str, float]
        Glue name to value.
    """
    found = {"plant_fn_Hz": model.force_plant_modes(pipeline.plants(rig).ours).natural_frequency_Hz}
    for name, d in (("printed", designs.printed), ("ours", designs.ours)):
        found[f"gm_{name}"] = d.analysis.margins.gain_margin_dB
        found[f"pm_{name}"] = d.analysis.margins.phase_margin_deg
        found[f"wgc_{name}"] = d.analysis.margins.gain_crossover_rad_s
        found[f"wpc_{name}"] = d.analysis.margins.phase_crossover_rad_s
    return found


def nyquist_figure(designs, omega: np.ndarray):
    """Nyquist plot of the printed and our L, with -1/GM of the printed loop.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.
    omega : numpy.ndarray
        The analysis grid, rad/s.

    Returns
    -------
    matplotlib.figure.Figure
        The Nyquist plot.
    """
    figure, axis = plots.nyquist(_loop_gains(designs, omega), title="Nyquist plot of L = P K",
                                 limits=2.5)
    axis.plot(-1 / designs.printed.analysis.margins.gain_margin, 0, "s", color="C2",
              label="-1/GM (printed)")
    axis.legend(loc="lower left")
    return figure


# --- the resonance is cancelled, not damped ---------------------------------------------------

@dataclass(frozen=True)
class CancellationStudy:
    """The cancelled pairs of our and the optimal controller, and the relative gap of the
    central controller's zero at each bound of ``gammas_tried`` (NaN where none exists)."""

    pairs: dict
    gammas_tried: np.ndarray
    gaps: np.ndarray


def cancellation_study(designs, chosen: weights.Weights) -> CancellationStudy:
    """How exactly our and the optimal controller cancel the plant's resonance, and the central
    controller at every bound of :data:`CANCELLATION_GAMMAS` (Sefton and Glover, 1990).

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.
    chosen : weights.Weights
        The weights.

    Returns
    -------
    CancellationStudy
        The pairs and the gaps.
    """
    pairs = {name: cancellation.cancelled_pair(d.plant, d.controller)
             for name, d in (("ours", designs.ours), ("optimal", designs.optimal))}
    gammas_tried = np.array([designs.ours.gamma if g is None else g for g in CANCELLATION_GAMMAS])
    gaps = cancellation.zeros_across_gamma(designs.ours.plant, chosen, gammas_tried)
    return CancellationStudy(pairs, gammas_tried, gaps)


def cancellation_table(study: CancellationStudy) -> pd.DataFrame:
    """Plant pole, nearest controller zero and closed-loop pole of each controller.

    Parameters
    ----------
    study : CancellationStudy
        The cancellation study.

    Returns
    -------
    pandas.DataFrame
        One row per controller.
    """
    pairs = study.pairs
    return pd.DataFrame({
        "plant pole (rad/s)": [f"{pair.plant_pole:.5g}" for pair in pairs.values()],
        "nearest controller zero (rad/s)": [f"{pair.controller_zero:.5g}" for pair in pairs.values()],
        "nearest closed-loop pole (rad/s)": [f"{pair.closed_loop_pole:.5g}" for pair in pairs.values()],
        "relative gap, zero": [pair.zero_gap for pair in pairs.values()],
    }, index=list(pairs))


def cancellation_values(study: CancellationStudy) -> dict[str, object]:
    """The gaps the prose quotes.

    Parameters
    ----------
    study : CancellationStudy
        The cancellation study.

    Returns
    -------
    dict[str, object]
        Glue name to value.
    """
    ours, optimal = study.pairs["ours"], study.pairs["optimal"]
    return {"cancel_gap_max": ours.zero_gap, "cancel_gap_optimal": optimal.zero_gap,
            "optimal_cancels_less": "less tightly" if optimal.zero_gap > ours.zero_gap else "as tightly",
            "cancel_gap_gamma_max": float(np.nanmax(study.gaps)),
            "cancel_gammas": ", ".join(f"{g:.3g}" for g, gap in zip(study.gammas_tried, study.gaps)
                                       if np.isfinite(gap))}


@dataclass(frozen=True)
class DisturbanceStudy:
    """The answer to a current disturbance at the plant's input (d -> y = S P) of four loops:
    ours, ours on a plant with half the damping B, the four-block remedy and the three-block
    design at the same multiple of its optimum. ``loops`` holds each (plant, controller)."""

    wrong_plant: control.LTI
    remedy_study: cancellation.DisturbanceRemedy
    answers: dict
    loops: dict
    omega_rad_s: np.ndarray

    @property
    def nominal(self) -> cancellation.DisturbanceResponse:
        """Our loop's answer."""
        return self.answers["ours"]

    @property
    def wrong(self) -> cancellation.DisturbanceResponse:
        """Our controller's answer on the plant with B / 2."""
        return self.answers["ours, on a plant with B / 2"]

    @property
    def remedy(self) -> cancellation.DisturbanceResponse:
        """The four-block remedy's answer."""
        return self.answers["remedy: d in the cost"]

    @property
    def alike(self) -> cancellation.DisturbanceResponse:
        """The three-block design's answer at the remedy's multiple of its optimum."""
        return list(self.answers.values())[3]


def disturbance_study(rig: DataFolder, designs, chosen: weights.Weights) -> DisturbanceStudy:
    """Design the four-block remedy and read the disturbance answers of the four loops.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    designs : fes.pipeline.Designs
        The chapter's controllers.
    chosen : weights.Weights
        The weights.

    Returns
    -------
    DisturbanceStudy
        The four loops and their answers.
    """
    plant, ours = designs.ours.plant, designs.ours
    disturbance_omega = freq.frequency_grid(1e-1, 1e5, 6000)
    disturbance_time = np.linspace(0.0, 0.6, 6001)
    parameters = pipeline.plants(rig).ours
    wrong_plant = model.force_plant_tf(
        dataclasses.replace(parameters, damping_N_m_s=0.5 * parameters.damping_N_m_s))
    remedy_study = cancellation.design_with_input_disturbance(plant, chosen, DISTURBANCE_WEIGHT_A,
                                                             designs.optimal.gamma)
    loops = {"ours": (plant, ours.controller),
             "ours, on a plant with B / 2": (wrong_plant, ours.controller),
             "remedy: d in the cost": (plant, remedy_study.remedy.controller),
             f"three-block, central at {remedy_study.factor:.2f} γ_opt":
                 (plant, remedy_study.three_block.controller)}
    answers = {label: cancellation.input_disturbance(p, k, disturbance_omega, disturbance_time)
               for label, (p, k) in loops.items()}
    return DisturbanceStudy(wrong_plant, remedy_study, answers, loops, disturbance_omega)


def disturbance_figure(study: DisturbanceStudy, plant: control.LTI):
    """|S P| of the four loops beside the open plant, and their answers to a 1 A step.

    Parameters
    ----------
    study : DisturbanceStudy
        The disturbance study.
    plant : control.LTI
        Our plant P.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels.
    """
    omega = study.omega_rad_s
    figure, (gain_axis, step_axis) = plt.subplots(1, 2, figsize=(11.0, 4.0))
    gain_axis.loglog(omega, np.abs(freq.siso_response(plant, omega)), color="0.6", linestyle=":",
                     label="open loop |P|")
    for label, answer in study.answers.items():
        p_w, k_w = (freq.siso_response(system, omega) for system in study.loops[label])
        gain_axis.loglog(omega, np.abs(p_w / (1 + p_w * k_w)), label=label)
        step_axis.plot(answer.time_s, answer.force_N, label=label)
    gain_axis.set_xlabel("Frequency (rad/s)")
    gain_axis.set_ylabel("|S P| (N/A)")
    gain_axis.set_title("Current disturbance to force")
    gain_axis.set_xlim(1e0, 1e4)
    gain_axis.legend(fontsize=8)
    step_axis.set_xlabel("Time (s)")
    step_axis.set_ylabel("Force (N)")
    step_axis.set_title("Answer to a 1 A current step at the plant input")
    step_axis.legend(fontsize=8)
    return figure


def damping_of(pole: complex) -> float:
    """The damping ratio of a pole, -Re(p) / |p|.

    Parameters
    ----------
    pole : complex
        The pole, rad/s.

    Returns
    -------
    float
        Its damping ratio.
    """
    return float(-pole.real / abs(pole))


def friction_current_A(rig: DataFolder) -> float:
    """The friction current chapter 3 identified, NaN where the identification failed.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    float
        The friction current, A.
    """
    identification = pipeline.identification(rig)
    return identification.model.friction_current_A if identification is not None else float("nan")


def _pair_text(pole: complex) -> str:
    return f"{pole.real:.2f} ± {abs(pole.imag):.2f}j"


def disturbance_values(rig: DataFolder, study: DisturbanceStudy,
                       cancelled: CancellationStudy) -> dict[str, object]:
    """What the prose says of the disturbance answers and of the loop with B halved.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    study : DisturbanceStudy
        The disturbance study.
    cancelled : CancellationStudy
        The cancellation study (for the plant pole's decay).

    Returns
    -------
    dict[str, object]
        Glue name to value.
    """
    nominal, wrong = study.nominal, study.wrong
    plant, ours_controller = study.loops["ours"]
    friction_A = friction_current_A(rig)
    wrong_pair = cancellation.cancelled_pair(study.wrong_plant, ours_controller)
    resonance_w = np.array([abs(wrong_pair.closed_loop_pole.imag)])
    change = abs(wrong.step_peak_N / nominal.step_peak_N - 1)
    return {
        "sp_peak": nominal.peak_N_per_A, "sp_peak_rad_s": nominal.peak_frequency_rad_s,
        "sp_static": nominal.static_N_per_A, "open_loop_static": _at_zero(plant),
        "dist_step_peak": nominal.step_peak_N, "friction_mA": 1e3 * friction_A,
        "friction_force_N": friction_A * nominal.step_peak_N,
        "plant_decay_ms": 1e3 / abs(cancelled.pairs["ours"].plant_pole.real),
        "dipole_gap_pct": 100 * wrong_pair.zero_gap, "wrong_step_peak": wrong.step_peak_N,
        "wrong_cl_pole": _pair_text(wrong_pair.closed_loop_pole),
        "wrong_zero": _pair_text(wrong_pair.controller_zero),
        "wrong_plant_pole": _pair_text(wrong_pair.plant_pole),
        "wrong_pinned_pct": 100 * wrong_pair.pinned_gap,
        "wrong_to_plant_pct": 100 * wrong_pair.closed_loop_gap,
        "wrong_zeta_cl": damping_of(wrong_pair.closed_loop_pole),
        "wrong_zeta_zero": damping_of(wrong_pair.controller_zero),
        "wrong_zeta_plant": damping_of(wrong_pair.plant_pole),
        "wrong_loop_gain": float(abs(freq.siso_response(study.wrong_plant, resonance_w)[0]
                                     * freq.siso_response(ours_controller, resonance_w)[0])),
        "wrong_step_change": prose.trend(nominal.step_peak_N, wrong.step_peak_N, plural=False),
        "wrong_step_change_pct": 100 * change,
        "wrong_answer_words": "barely changes" if change < BARELY_CHANGES else "changes",
        "remedy_weight_mA": 1e3 * DISTURBANCE_WEIGHT_A,
    }


def remedy_text(rig: DataFolder, study: DisturbanceStudy, optimal_gamma: float) -> str:
    """What the four-block remedy does and what it costs, as a paragraph.

    Parameters
    ----------
    rig : DataFolder
        The data folder (for the friction current).
    study : DisturbanceStudy
        The disturbance study.
    optimal_gamma : float
        The three-block optimum.

    Returns
    -------
    str
        The Markdown paragraph.
    """
    remedy_study = study.remedy_study
    remedy, alike = remedy_study.remedy, remedy_study.three_block
    factor, weight_A = remedy_study.factor, DISTURBANCE_WEIGHT_A
    if not remedy.analysis.internally_stable:
        return (f"With $W_d$ = {1e3 * weight_A:.0f} mA per unit of $d$, the four-block central "
                f"controller at {factor:.2f} times the optimum does **not** stabilize this plant, so "
                "the remedy cannot be shown on this rig.")
    friction_A = friction_current_A(rig)
    remedy_pair = cancellation.cancelled_pair(study.loops["ours"][0], remedy.controller)
    margins_r, margins_a = remedy.analysis.margins, alike.analysis.margins
    paid = (margins_r.phase_margin_deg < margins_a.phase_margin_deg
            and remedy.analysis.peak_sensitivity > alike.analysis.peak_sensitivity)
    return (
        f"With $W_d$ = {1e3 * weight_A:.0f} mA per unit of $d$"
        + (", about the size of the friction current chapter 3 identified,"
           if friction_A > 0 and 1 / SAME_SIZE_RATIO < weight_A / friction_A < SAME_SIZE_RATIO
           else
           f" (chapter 3 identified a friction current of {1e3 * friction_A:.1f} mA),"
           if np.isfinite(friction_A) else ",")
        + f" the four-block optimum is $\\gamma$ = {remedy_study.optimal_gamma:.3f}, "
        f"above the three-block {optimal_gamma:.3f}, as it must be: the four-block cost contains "
        f"the three-block one. Compare like with like, each problem's central controller at "
        f"{factor:.2f} times its own optimum (the practice of *What the choice of $\\gamma$ "
        f"changes* below). The remedy's slowest closed-loop pair moves to "
        f"{remedy_pair.closed_loop_pole.real:.0f} ± {abs(remedy_pair.closed_loop_pole.imag):.0f}j "
        f"rad/s, away from the plant's pole: the resonance is now damped by the feedback. The "
        f"disturbance gain peaks at {study.remedy.peak_N_per_A:.0f} N/A against "
        f"{study.alike.peak_N_per_A:.0f} N/A, and the 1 A step at {study.remedy.step_peak_N:.0f} N "
        f"against {study.alike.step_peak_N:.0f} N. The phase margin "
        f"{prose.trend(margins_a.phase_margin_deg, margins_r.phase_margin_deg, plural=False)} "
        f"from {margins_a.phase_margin_deg:.1f}° to {margins_r.phase_margin_deg:.1f}° and $M_s$ "
        f"{prose.trend(alike.analysis.peak_sensitivity, remedy.analysis.peak_sensitivity, plural=False)} "
        f"from {alike.analysis.peak_sensitivity:.2f} to {remedy.analysis.peak_sensitivity:.2f}"
        + (": the damping is paid for in robustness." if paid else ".")
        + ("" if margins_r.gain_margin >= 1 else
           f" The remedy's loop is also *conditionally* stable: its phase passes -180° at "
           f"{margins_r.phase_crossover_rad_s:.0f} rad/s, where $|L|$ is still "
           f"{1 / margins_r.gain_margin:.0f}, so a gain *reduction* by "
           f"{-margins_r.gain_margin_dB:.0f} dB, not an increase, would put closed-loop poles on the "
           "imaginary axis."))


def check_cancellation(check: Checks, rig: DataFolder, designs, cancelled: CancellationStudy,
                       study: DisturbanceStudy) -> None:
    """The lesson of *The resonance is cancelled, not damped*, on the reference data: the
    central controllers cancel, high loop gain holds the mode at the model's damping when B is
    wrong, and the four-block remedy damps it.

    Parameters
    ----------
    check : Checks
        The cell's checks.
    rig : DataFolder
        The data folder (checked on the reference data only).
    designs : fes.pipeline.Designs
        The chapter's controllers.
    cancelled : CancellationStudy
        The cancellation study.
    study : DisturbanceStudy
        The disturbance study.
    """
    if not rig.is_reference:
        return
    nominal, wrong = study.nominal, study.wrong
    pairs, gaps = cancelled.pairs, cancelled.gaps
    wrong_pair = cancellation.cancelled_pair(study.wrong_plant, designs.ours.controller)
    remedy = study.remedy_study.remedy
    check.that(slowest_is_the_plants(designs.ours),
               "the slowest closed-loop poles of our loop are the plant's resonant pair")
    check.that(pairs["ours"].zero_gap < CANCELLED_GAP and pairs["optimal"].zero_gap < OPTIMAL_CANCELLED_GAP,
               "our controller's zeros cancel the plant's resonant poles, and the optimal "
               "controller's nearly")
    check.that(np.nanmax(gaps) < CANCELLED_GAP and np.isfinite(gaps).sum() >= GAMMAS_THAT_MUST_SOLVE,
               "the central controller cancels the resonance at every bound tried")
    check.pinned("design.disturbance.peak_N_per_A", nominal.peak_N_per_A)
    check.pinned("design.disturbance.peak_rad_s", nominal.peak_frequency_rad_s)
    check.pinned("design.disturbance.step_peak_N", nominal.step_peak_N)
    check.that(wrong_pair.zero_gap > INEXACT_CANCELLATION_GAP,
               "with B halved the controller zero is more than 5 % from the true plant pole")
    check.that(wrong_pair.pinned_gap < PINNED_SHARE * wrong_pair.closed_loop_gap,
               "with B halved the closed-loop pair sits at the controller zero, not at the true "
               "plant pole")
    check.that(abs(damping_of(wrong_pair.closed_loop_pole) / damping_of(wrong_pair.controller_zero) - 1)
               < MODEL_DAMPING_TOLERANCE
               and damping_of(wrong_pair.closed_loop_pole)
               > LIGHTER_DAMPING_FACTOR * damping_of(wrong_pair.plant_pole),
               "with B halved the closed loop keeps the model's damping, not the lighter plant's")
    check.that(abs(wrong.step_peak_N / nominal.step_peak_N - 1) < BARELY_CHANGES,
               "with B halved the disturbance step peak changes by less than 10 %")
    check.that(remedy.analysis.internally_stable,
               "the four-block central controller stabilizes the reference plant")
    check.that(study.remedy_study.optimal_gamma > designs.optimal.gamma,
               "the four-block optimum lies above the three-block one")
    check.that(study.remedy.step_peak_N < REMEDY_STEP_SHARE * study.alike.step_peak_N,
               "the four-block remedy at least halves the disturbance step's peak of the "
               "three-block design at the same multiple of its optimum")
    remedy_pair = cancellation.cancelled_pair(designs.ours.plant, remedy.controller)
    check.that(remedy_pair.closed_loop_gap > REMEDY_MOVES_POLE_GAP,
               "the four-block remedy moves the closed-loop pair away from the plant pole")


# --- the stacked cost -------------------------------------------------------------------------

def stacked_figure(designs, chosen: weights.Weights, omega: np.ndarray):
    """|S|, |KS|, |T| of our loop under their templates gamma/|W_i| and achieved/|W_i|, and the
    stacked cost of eq. 4.24 itself.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.
    chosen : weights.Weights
        The weights.
    omega : numpy.ndarray
        The analysis grid, rad/s.

    Returns
    -------
    matplotlib.figure.Figure
        Four panels.
    """
    ours = designs.ours
    maps = synthesis.closed_loop_maps(freq.siso_response(ours.plant, omega),
                                      freq.siso_response(ours.controller, omega), np.ones_like(omega))
    gamma, achieved = ours.gamma, ours.analysis.closed_loop_hinf_norm
    stacked = synthesis.weighted_maps(ours.plant, ours.controller, chosen, omega)
    figure, axes = plt.subplots(1, 4, figsize=(14.0, 3.6), sharex=True)
    for axis, (label, name, closed_map, weight, unit) in zip(axes, (
            ("S", "W1", maps[("e", "n")], chosen.W1, "-"),
            ("KS", "W2", maps[("u", "n")], chosen.W2, "A/N"),
            ("T", "W3", maps[("y", "n")], chosen.W3, "-"))):
        axis.semilogx(omega, freq.magnitude_dB(closed_map), label=f"|{label}|")
        axis.semilogx(omega, freq.magnitude_dB(gamma / freq.siso_response(weight, omega)), "--",
                      label=f"gamma / |{name}|")
        axis.semilogx(omega, freq.magnitude_dB(achieved / freq.siso_response(weight, omega)), ":",
                      label=f"achieved norm / |{name}|")
        axis.set_title(f"|{label}| under its template")
        axis.set_xlabel("Frequency (rad/s)")
        axis.set_ylabel(f"Magnitude (dB re 1 {unit})" if unit != "-" else "Magnitude (dB)")
        axis.set_xlim(1e-2, 1e6)
        axis.legend(fontsize=7)
    stack_axis = axes[3]
    for label, curve in (("|W1 S|", stacked.performance), ("|W2 KS|", stacked.control),
                         ("|W3 T|", stacked.complementary), ("root sum of squares", stacked.stacked)):
        stack_axis.semilogx(omega, curve, label=label, linewidth=2.0 if "root" in label else 1.2)
    stack_axis.axhline(gamma, color="k", linestyle="--", label="gamma")
    stack_axis.axvline(omega[stacked.peak_index], color="0.5", linestyle=":", label="peak")
    stack_axis.set_title("The stacked cost")
    stack_axis.set_xlabel("Frequency (rad/s)")
    stack_axis.set_ylabel("Weighted gain (-)")
    stack_axis.set_ylim(0.0, 1.9 * gamma)
    stack_axis.legend(fontsize=7, loc="upper left", ncol=2)
    return figure


def stacked_values(stacked: synthesis.WeightedMaps) -> dict[str, float]:
    """Where the stacked cost peaks and what it is at the grid's lowest frequency.

    Parameters
    ----------
    stacked : synthesis.WeightedMaps
        Our weighted maps.

    Returns
    -------
    dict[str, float]
        Glue name to value.
    """
    peak, omega = stacked.peak_index, stacked.omega_rad_s
    return {"stack_peak_rad_s": float(omega[peak]), "stack_peak": float(stacked.stacked[peak]),
            "stack_w1s": float(stacked.performance[peak]),
            "stack_w3t": float(stacked.complementary[peak]),
            "stack_dc": float(stacked.stacked[0]), "stack_dc_w1s": float(stacked.performance[0]),
            "stack_dc_w3t": float(stacked.complementary[0]),
            "stack_dc_share_pct": 100 * float(stacked.stacked[0] / stacked.stacked[peak]),
            "stack_low_rad_s": float(omega[0])}


# --- the prefilter and the bandwidths ---------------------------------------------------------

@dataclass(frozen=True)
class PrefilterStudy:
    """A 1000 N step through the prefilter of eq. 4.30 alone and through the closed loop with
    and without it, on ``time_s``; the largest rates of the closed loop's force, N/s."""

    step: weights.PrefilterStep
    time_s: np.ndarray
    filtered_N: np.ndarray
    with_f_N: np.ndarray
    without_f_N: np.ndarray
    rate_with_f_N_per_s: float
    rate_without_f_N_per_s: float


def prefilter_study(plant: control.LTI, controller: control.LTI,
                    chosen: weights.Weights) -> PrefilterStudy:
    """The prefilter's and the closed loop's answers to a 1000 N step (section 4.6).

    Parameters
    ----------
    plant : control.LTI
        P.
    controller : control.LTI
        K.
    chosen : weights.Weights
        The weights, with the prefilter F.

    Returns
    -------
    PrefilterStudy
        The step answers and rates.
    """
    time_s = np.linspace(0.0, 0.15, 3001)
    _, filtered = control.step_response(chosen.prefilter, T=time_s)
    closed = control.feedback(plant * controller, 1)
    _, with_f = control.step_response(closed * chosen.prefilter, T=time_s)
    _, without_f = control.step_response(closed, T=time_s)
    with_f, without_f = 1000 * np.ravel(with_f), 1000 * np.ravel(without_f)
    return PrefilterStudy(weights.prefilter_step(chosen.prefilter, 1000.0), time_s,
                          1000 * np.ravel(filtered), with_f, without_f,
                          float(np.max(np.diff(with_f) / np.diff(time_s))),
                          float(np.max(np.diff(without_f) / np.diff(time_s))))


def prefilter_values(study: PrefilterStudy) -> dict[str, float]:
    """The prefilter's jump and rate, and the closed loop's rates, for the prose.

    Parameters
    ----------
    study : PrefilterStudy
        The prefilter study.

    Returns
    -------
    dict[str, float]
        Glue name to value.
    """
    return {"prefilter_jump": study.step.initial_jump_N,
            "prefilter_rate": study.step.largest_rate_N_per_s,
            "closed_rate_with_f": study.rate_with_f_N_per_s,
            "closed_rate_without_f": study.rate_without_f_N_per_s}


def prefilter_figure(study: PrefilterStudy):
    """The 1000 N step, prefiltered, and the force with and without F.

    Parameters
    ----------
    study : PrefilterStudy
        The prefilter study.

    Returns
    -------
    matplotlib.figure.Figure
        The time plot.
    """
    figure, _ = plots.time_plot(study.time_s, {
        "reference step": np.where(study.time_s >= 0, 1000.0, 0.0),
        "prefiltered reference": study.filtered_N,
        "force, with F": study.with_f_N,
        "force, without F": study.without_f_N,
    }, title="A 1000 N step through the prefilter", ylabel="Force (N)", time_unit="ms")
    return figure


def _maps(design: synthesis.Design, prefilter: control.LTI, omega: np.ndarray) -> dict:
    return synthesis.closed_loop_maps(freq.siso_response(design.plant, omega),
                                      freq.siso_response(design.controller, omega),
                                      freq.siso_response(prefilter, omega))


def tracking_responses(designs, chosen: weights.Weights, omega: np.ndarray) -> dict[str, np.ndarray]:
    """F T of the printed and our loop, with the chosen prefilter.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.
    chosen : weights.Weights
        The weights, with the prefilter F.
    omega : numpy.ndarray
        The analysis grid, rad/s.

    Returns
    -------
    dict[str, numpy.ndarray]
        Controller name to complex F T.
    """
    return {name: _maps(d, chosen.prefilter, omega)[("y", "r")]
            for name, d in (("printed", designs.printed), ("ours", designs.ours))}


def bandwidths(designs, omega: np.ndarray) -> dict[str, loop.Bandwidths]:
    """omega_B, omega_BT and the -3 dB points of F T and F of the three loops (S&P 2.4.5).

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.
    omega : numpy.ndarray
        The analysis grid, rad/s.

    Returns
    -------
    dict[str, loop.Bandwidths]
        Controller name to its bandwidths.
    """
    return {name: loop.bandwidths(omega, _loop_response(d.plant, d.controller, omega),
                                  freq.siso_response(d.weights.prefilter, omega))
            for name, d in _named(designs).items()}


def tracking_figure(designs, chosen: weights.Weights, omega: np.ndarray):
    """Bode plot of F T of the printed and our loop, with our -3 dB point and omega_B.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.
    chosen : weights.Weights
        The weights, with the prefilter F.
    omega : numpy.ndarray
        The analysis grid, rad/s.

    Returns
    -------
    matplotlib.figure.Figure
        The Bode plot.
    """
    ours = designs.ours
    figure, (magnitude_axis, _) = plots.bode(omega, tracking_responses(designs, chosen, omega),
                                             title="Closed loop with prefilter, F T",
                                             frequency_unit="Hz")
    magnitude_axis.axhline(-3.0, color="k", linestyle=":", label="-3 dB")
    magnitude_axis.axvline(ours.analysis.bandwidth_Hz, color="C1", linestyle="--",
                           label="first -3 dB of |FT| (ours)")
    magnitude_axis.axvline(
        loop.bandwidths(omega, _loop_response(ours.plant, ours.controller, omega),
                        freq.siso_response(chosen.prefilter, omega)).sensitivity_Hz,
        color="C2", linestyle=":", label="omega_B of S (ours)")
    magnitude_axis.set_xlim(1e-2, 1e3)
    magnitude_axis.set_ylim(-40, 5)
    magnitude_axis.legend()
    return figure


def bandwidth_table(rows: Mapping[str, loop.Bandwidths]) -> pd.DataFrame:
    """omega_B, omega_BT and the -3 dB point of F T of each loop, Hz.

    Parameters
    ----------
    rows : Mapping[str, loop.Bandwidths]
        Controller name to its bandwidths (:func:`bandwidths`).

    Returns
    -------
    pandas.DataFrame
        One row per controller, rounded to 0.01 Hz.
    """
    return pd.DataFrame({
        "omega_B, |S| (Hz)": {n: b.sensitivity_Hz for n, b in rows.items()},
        "omega_BT, |T| (Hz)": {n: b.complementary_Hz for n, b in rows.items()},
        "-3 dB of |F T| (Hz)": {n: b.tracking_Hz for n, b in rows.items()},
    }).round(2)


def tracking_plateau_dB(designs, chosen: weights.Weights, omega: np.ndarray) -> tuple[float, float]:
    """The lowest and highest |F T| of our loop over :data:`PLATEAU_BAND_Hz`.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.
    chosen : weights.Weights
        The weights, with the prefilter F.
    omega : numpy.ndarray
        The analysis grid, rad/s.

    Returns
    -------
    tuple[float, float]
        Lowest and highest, dB.
    """
    ft_ours = np.abs(tracking_responses(designs, chosen, omega)["ours"])
    plateau = (omega >= 2 * np.pi * PLATEAU_BAND_Hz[0]) & (omega <= 2 * np.pi * PLATEAU_BAND_Hz[1])
    return (float(freq.magnitude_dB(ft_ours[plateau]).min()),
            float(freq.magnitude_dB(ft_ours[plateau]).max()))


def bandwidth_values(designs, chosen: weights.Weights, omega: np.ndarray,
                     rows: Mapping[str, loop.Bandwidths]) -> dict[str, float]:
    """The plateau of |F T|, the bandwidths and F T at 10 Hz, for the prose.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.
    chosen : weights.Weights
        The weights, with the prefilter F.
    omega : numpy.ndarray
        The analysis grid, rad/s.
    rows : Mapping[str, loop.Bandwidths]
        Controller name to its bandwidths (:func:`bandwidths`).

    Returns
    -------
    dict[str, float]
        Glue name to value.
    """
    low_dB, high_dB = tracking_plateau_dB(designs, chosen, omega)
    at_10 = _maps(designs.ours, chosen.prefilter, np.array([2 * np.pi * 10.0]))[("y", "r")][0]
    return {"plateau_low_dB": low_dB, "plateau_high_dB": high_dB,
            "prefilter_bw": rows["ours"].prefilter_Hz, "omega_b_ours": rows["ours"].sensitivity_Hz,
            "omega_b_optimal": rows["optimal"].sensitivity_Hz,
            "ft_bw_optimal": rows["optimal"].tracking_Hz,
            "ft10_dB": float(freq.magnitude_dB(np.array([at_10]))[0]),
            "ft10_deg": float(np.degrees(np.angle(at_10)))}


# --- the nine closed-loop maps ----------------------------------------------------------------

MAP_READINGS = {
    ("y", "r"): "tracks the reference below the bandwidth, ignores it above (thesis Figure 4.18)",
    ("e", "r"): "the error is small at low frequency; above the bandwidth it is F(inf) r, the "
                "prefilter's high-frequency gain, since e is the error after the prefilter (4.16)",
    ("u", "r"): "current needed per newton of reference, small in absolute terms because of the "
                "units (4.17)",
    ("y", "d"): "S P: far below the open plant's static gain at low frequency, but the cancelled "
                "resonance survives as the peak (4.21; section *The resonance is cancelled, not "
                "damped*)",
    ("e", "d"): "the same, seen in the error (4.19)",
    ("u", "d"): "the controller cancels a slow disturbance with an equal and opposite current (4.20)",
    ("y", "n"): "noise reaches the output only inside the bandwidth (4.24)",
    ("e", "n"): "above the bandwidth the noise shows up in the error unchanged (4.22)",
    ("u", "n"): "little current is spent on fast noise (4.23)",
}
"""What each map of thesis eq. 4.7 (output, source) shows, with the thesis equation."""

SOURCE_UNITS = {"r": "N", "d": "A", "n": "N"}
"""Units of the loop's inputs: reference, input disturbance, sensor noise."""

OUTPUT_UNITS = {"y": "N", "e": "N", "u": "A"}
"""Units of the loop's outputs: force, error, current."""


def nine_maps_figure(rig: DataFolder, designs, chosen: weights.Weights, omega: np.ndarray):
    """The nine maps of thesis eq. 4.7 of our and the printed loop (thesis Figures 4.16-4.24).

    Parameters
    ----------
    rig : DataFolder
        The data folder (for which plant the printed controller is on).
    designs : fes.pipeline.Designs
        The chapter's controllers.
    chosen : weights.Weights
        The weights, with the prefilter F.
    omega : numpy.ndarray
        The analysis grid, rad/s.

    Returns
    -------
    matplotlib.figure.Figure
        Three rows (outputs y, e, u) of three panels (sources r, d, n).
    """
    printed_maps = _maps(designs.printed, designs.printed.weights.prefilter, omega)
    maps = _maps(designs.ours, chosen.prefilter, omega)
    figure, axes = plt.subplots(3, 3, figsize=(11.0, 8.4), sharex=True, layout="constrained")
    for row, output in enumerate(("y", "e", "u")):
        for col, source in enumerate(("r", "d", "n")):
            axis = axes[row, col]
            axis.semilogx(omega, freq.magnitude_dB(maps[(output, source)]), color="C0", label="ours")
            axis.semilogx(omega, freq.magnitude_dB(printed_maps[(output, source)]), "--",
                          color="C3", label=f"printed, {printed_on(rig)}")
            if (output, source) == ("y", "d"):
                axis.semilogx(omega, freq.magnitude_dB(freq.siso_response(designs.ours.plant, omega)),
                              ":", color="0.5", label="open loop P")
            if (output, source) in (("y", "r"), ("e", "n"), ("u", "d")):
                axis.axhline(0.0, color="0.5", linewidth=0.6)
            axis.set_title(f"{source} to {output}", fontsize=10)
            axis.set_xlim(1e-1, 1e5)
            # A common span of 120 dB below each panel's top, so that no panel is squeezed by a
            # map that falls towards -270 dB far above the bandwidth.
            top = axis.get_ylim()[1]
            axis.set_ylim(max(axis.get_ylim()[0], top - 120.0), top)
            if col == 0:
                axis.set_ylabel("Magnitude (dB)")
            if row == 2:
                axis.set_xlabel("Frequency (rad/s)")
            axis.text(0.02, 0.05, f"{OUTPUT_UNITS[output]}/{SOURCE_UNITS[source]}",
                      transform=axis.transAxes, fontsize=8)
    # One legend for all nine panels, below them, so that none hides a curve or a panel's unit.
    figure.legend(*axes[0, 1].get_legend_handles_labels(), loc="outside lower center", ncol=3,
                  fontsize=8)
    return figure


def nine_maps_table(designs, chosen: weights.Weights, omega: np.ndarray) -> pd.DataFrame:
    """Each map of our loop at 1 and 10^4 rad/s, its peak and where, and what it shows.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.
    chosen : weights.Weights
        The weights, with the prefilter F.
    omega : numpy.ndarray
        The analysis grid, rad/s.

    Returns
    -------
    pandas.DataFrame
        One row per map, in the order of :data:`MAP_READINGS`.
    """
    maps = _maps(designs.ours, chosen.prefilter, omega)
    low, high = np.argmin(np.abs(omega - 1.0)), np.argmin(np.abs(omega - 1e4))
    return pd.DataFrame([
        {"map": f"{src} to {out}",
         "at 1 rad/s (dB)": float(20 * np.log10(np.abs(maps[(out, src)])[low])),
         "at 1e4 rad/s (dB)": float(20 * np.log10(np.abs(maps[(out, src)])[high])),
         "peak (dB)": float(np.max(freq.magnitude_dB(maps[(out, src)]))),
         "at (rad/s)": float(omega[np.argmax(np.abs(maps[(out, src)]))]),
         "what it shows": text}
        for (out, src), text in MAP_READINGS.items()]).set_index("map")


# --- what the choice of gamma changes ---------------------------------------------------------

def central_vs_optimal_figure(designs, omega: np.ndarray):
    """|L| and |KS| of the central controller at the bound and of the optimal one.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.
    omega : numpy.ndarray
        The analysis grid, rad/s.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels.
    """
    figure, (loop_axis, effort_axis) = plt.subplots(1, 2, figsize=(10.0, 3.8))
    for name, d in (("central at the bound", designs.ours), ("optimal", designs.optimal)):
        k_w = freq.siso_response(d.controller, omega)
        l_w = freq.siso_response(designs.ours.plant, omega) * k_w
        loop_axis.semilogx(omega, freq.magnitude_dB(l_w), label=name)
        effort_axis.semilogx(omega, freq.magnitude_dB(k_w / (1 + l_w)), label=name)
    loop_axis.axhline(0, color="k", linewidth=0.8)
    loop_axis.set_title("Loop gain |L|")
    loop_axis.set_xlabel("Frequency (rad/s)")
    loop_axis.set_ylabel("Magnitude (dB)")
    effort_axis.set_title("Control effort |KS|")
    effort_axis.set_xlabel("Frequency (rad/s)")
    effort_axis.set_ylabel("Magnitude (dB re 1 A/N)")
    for axis in (loop_axis, effort_axis):
        axis.set_xlim(1e-1, 1e6)
        axis.legend()
    return figure


def optimal_values(rig: DataFolder, designs, rows: Mapping[str, loop.Bandwidths]) -> dict[str, object]:
    """The optimal controller's margins, bandwidths and effort beside ours, for the prose.

    Parameters
    ----------
    rig : DataFolder
        The data folder (for the Nyquist frequency).
    designs : fes.pipeline.Designs
        The chapter's controllers.
    rows : Mapping[str, loop.Bandwidths]
        Controller name to its bandwidths (:func:`bandwidths`).

    Returns
    -------
    dict[str, object]
        Glue name to value.
    """
    optimal, ours = designs.optimal, designs.ours
    return {"gm_optimal_text": loop.gain_margin_text(optimal.analysis.margins,
                                                     np.pi * rig.constants.sample_rate_Hz),
            "pm_optimal": optimal.analysis.margins.phase_margin_deg,
            "bw_optimal": optimal.analysis.bandwidth_Hz,
            "wb_optimal": rows["optimal"].sensitivity_Hz,
            "effort_ratio": optimal.analysis.peak_control_A_per_N / ours.analysis.peak_control_A_per_N}


@dataclass(frozen=True)
class GammaSweepTable:
    """The sweep of *Central and optimal controllers* (:func:`fes.design.synthesis.gamma_sweep`)
    as the page shows it: ``table`` indexed by gamma / gamma_opt (NaN rows where the Riccati
    solutions fail), and the H2 controller's analysis, the limit of a large bound."""

    table: pd.DataFrame
    h2_analysis: synthesis.LoopAnalysis


def gamma_sweep_table(sweep: synthesis.GammaSweep) -> pd.DataFrame:
    """The sweep as a table, one row per gamma / gamma_opt.

    Parameters
    ----------
    sweep : synthesis.GammaSweep
        The gamma sweep.

    Returns
    -------
    pandas.DataFrame
        Indexed by gamma / gamma_opt: the bound, the fastest pole with W3's aside, the achieved
        norm and the margins.
    """
    return pd.DataFrame({"gamma / gamma_opt": sweep.factors, "gamma": sweep.gamma,
                         "fastest pole, W3's aside (rad/s)": sweep.fastest_pole_rad_s,
                         "achieved norm": sweep.achieved_norm, "GM (dB)": sweep.gain_margin_dB,
                         "PM (deg)": sweep.phase_margin_deg}).set_index("gamma / gamma_opt")


def gamma_sweep(rig: DataFolder) -> GammaSweepTable:
    """The sweep of the central controller's bound from just above the optimum to far above it
    (the stage :func:`fes.pipeline.gamma_sweep`, at :data:`GAMMA_SWEEP_FACTORS`), as a table.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    GammaSweepTable
        The table and the H2 limit.
    """
    sweep = pipeline.gamma_sweep(rig)
    return GammaSweepTable(gamma_sweep_table(sweep), sweep.h2_analysis)


def sweep_values(sweep: GammaSweepTable) -> dict[str, float]:
    """The H2 margins and the sweep's two ends, for the prose.

    Parameters
    ----------
    sweep : GammaSweepTable
        The gamma sweep.

    Returns
    -------
    dict[str, float]
        Glue name to value.
    """
    table = sweep.table
    return {"h2_gm": sweep.h2_analysis.margins.gain_margin_dB,
            "h2_pm": sweep.h2_analysis.margins.phase_margin_deg,
            "near_opt_pole": float(table.iloc[0]["fastest pole, W3's aside (rad/s)"]),
            "far_gm": float(table.iloc[-1]["GM (dB)"]), "far_pm": float(table.iloc[-1]["PM (deg)"])}


def check_gamma_sweep(check: Checks, rig: DataFolder, sweep: GammaSweepTable) -> None:
    """The sweep's lesson on the reference data: a pole runs away at the optimum, the H2
    controller is the limit far above it, and in between the norm rises as the margin falls.

    Parameters
    ----------
    check : Checks
        The cell's checks.
    rig : DataFolder
        The data folder (checked on the reference data only).
    sweep : GammaSweepTable
        The gamma sweep.
    """
    if not rig.is_reference:
        return
    table, h2 = sweep.table, sweep.h2_analysis.margins
    check.that(table.iloc[0]["fastest pole, W3's aside (rad/s)"] < RUNAWAY_POLE_RAD_S,
               "within a millionth of the optimum a controller pole runs off towards minus infinity")
    check.that(abs(float(table.iloc[-1]["GM (dB)"]) - h2.gain_margin_dB) < H2_LIMIT_TOLERANCE
               and abs(float(table.iloc[-1]["PM (deg)"]) - h2.phase_margin_deg) < H2_LIMIT_TOLERANCE,
               "far above the optimum the central controller has the H2 controller's margins")
    check.that(np.all(np.diff(table["PM (deg)"].to_numpy()[MONOTONE_FROM_ROW:]) < 0),
               "the phase margin falls monotonically as the bound rises")
    check.that(np.all(np.diff(table["achieved norm"].to_numpy()) > 0),
               "the achieved norm rises with the bound")


# --- implementation at the rig's sample rate --------------------------------------------------

def implementation(rig: DataFolder, designs, chosen: weights.Weights) -> Implementation:
    """Reduce (balanced residualisation) and discretize our controller at the rig's rate
    (:func:`fes.design.synthesis.implementation`).

    Parameters
    ----------
    rig : DataFolder
        The data folder (for the sample time).
    designs : fes.pipeline.Designs
        The chapter's controllers.
    chosen : weights.Weights
        The weights.

    Returns
    -------
    Implementation
        The reduced and discrete controllers and their errors.
    """
    return synthesis.implementation(designs.ours.plant, designs.ours.controller, chosen,
                                    rig.constants.sample_time_s)


def implementation_values(designs, result: Implementation) -> dict[str, float]:
    """The fast pole, the errors of reduction and discretization and the reduced margins.

    Parameters
    ----------
    designs : fes.pipeline.Designs
        The chapter's controllers.
    result : Implementation
        The reduced and discrete controllers.

    Returns
    -------
    dict[str, float]
        Glue name to value.
    """
    hz = result.frequency_Hz
    return {"fast_pole": float(np.min(designs.ours.controller.poles().real)),
            "reduced_fastest": float(np.min(result.reduced.poles().real)),
            "reduction_error_max_pct": 100 * float(np.max(result.reduction_error[hz <= 100])),
            "discrete_error_100Hz_pct": 100 * float(np.max(result.discrete_error[hz <= 100])),
            "discrete_error_20Hz_pct": 100 * float(np.max(result.discrete_error[hz <= 20])),
            "reduced_gm": result.reduced_analysis.margins.gain_margin_dB,
            "reduced_pm": result.reduced_analysis.margins.phase_margin_deg}


def implementation_figure(rig: DataFolder, result: Implementation):
    """Relative error of the reduced and of the discrete controller against frequency.

    Parameters
    ----------
    rig : DataFolder
        The data folder (for the sample rate in the legend).
    result : Implementation
        The reduced and discrete controllers.

    Returns
    -------
    matplotlib.figure.Figure
        The error plot.
    """
    figure, axis = plt.subplots()
    axis.loglog(result.frequency_Hz, result.reduction_error, label="reduced (5 states), continuous")
    axis.loglog(result.frequency_Hz, result.discrete_error,
                label=f"reduced, discrete at {rig.constants.sample_rate_Hz:.0f} Hz")
    axis.axvline(100, color="k", linestyle=":", label="100 Hz")
    axis.set_xlabel("Frequency (Hz)")
    axis.set_ylabel("|K_impl / K - 1| (-)")
    axis.set_title("What implementation costs")
    axis.legend()
    return figure


SAMPLED_LOOP_NAMES = ("continuous P K (reduced K)", "sampled: ZOH plant, Tustin K",
                      "sampled, plus one sample of delay")
"""The rows of the sampled-margins table."""


def sampled_table(loops: sampled.SampledLoops) -> pd.DataFrame:
    """Margins, Ms and crossover of the continuous, sampled and delayed loops.

    Parameters
    ----------
    loops : sampled.SampledLoops
        The three loops (:func:`fes.pipeline.sampled_loops`).

    Returns
    -------
    pandas.DataFrame
        One row per loop, rounded to 0.01.
    """
    rows = (loops.continuous, loops.held, loops.delayed)
    return pd.DataFrame({
        "gain margin (dB)": [m.gain_margin_dB for m in rows],
        "phase margin (deg)": [m.phase_margin_deg for m in rows],
        "Ms": [m.peak_sensitivity for m in rows],
        "crossover (Hz)": [m.gain_crossover_rad_s / (2 * np.pi) for m in rows],
    }, index=list(SAMPLED_LOOP_NAMES)).round(2)


def sampled_values(rig: DataFolder, loops: sampled.SampledLoops) -> dict[str, object]:
    """The sampled loops' margins, the phase a sample costs and the sample-rate sentence.

    Parameters
    ----------
    rig : DataFolder
        The data folder (for the sample time).
    loops : sampled.SampledLoops
        The three loops.

    Returns
    -------
    dict[str, object]
        Glue name to value.
    """
    sample_time = rig.constants.sample_time_s
    crossover = loops.continuous.gain_crossover_rad_s
    thesis_rate_Hz = data.read_constants(data.DEFAULT_DATA_DIR / data.RIG_FILE)[0].sample_rate_Hz
    return {"crossover_Hz": crossover / (2 * np.pi),
            "delay_phase_deg": np.degrees(crossover * sample_time),
            "sampled_gm": loops.held.gain_margin_dB, "sampled_pm": loops.held.phase_margin_deg,
            "sampled_ms": loops.held.peak_sensitivity,
            "delayed_gm": loops.delayed.gain_margin_dB, "delayed_pm": loops.delayed.phase_margin_deg,
            "delayed_ms": loops.delayed.peak_sensitivity,
            "continuous_gm": loops.continuous.gain_margin_dB,
            "continuous_pm": loops.continuous.phase_margin_deg,
            "sample_rate_sentence": prose.sample_rate_sentence(
                1.0 / sample_time, thesis_rate_Hz, crossover / (2 * np.pi),
                float(np.degrees(crossover * sample_time))),
            "sample_ms": 1e3 * sample_time}


def check_sampled_loop(check: Checks, rig: DataFolder, loops: sampled.SampledLoops) -> None:
    """The sampled loop's margins are the pinned lesson values, and each step towards the rig
    raises Ms (reference data only).

    Parameters
    ----------
    check : Checks
        The cell's checks.
    rig : DataFolder
        The data folder (checked on the reference data only).
    loops : sampled.SampledLoops
        The three loops.
    """
    if not rig.is_reference:
        return
    check.pinned("sampled.held.gain_margin_dB", loops.held.gain_margin_dB)
    check.pinned("sampled.held.phase_margin_deg", loops.held.phase_margin_deg)
    check.pinned("sampled.delayed.gain_margin_dB", loops.delayed.gain_margin_dB)
    check.pinned("sampled.delayed.phase_margin_deg", loops.delayed.phase_margin_deg)
    check.that(loops.delayed.peak_sensitivity > loops.held.peak_sensitivity
               > loops.continuous.peak_sensitivity,
               "sampling raises the peak sensitivity, and a sample of delay raises it further")


# --- handing the design to a bench ------------------------------------------------------------

@dataclass(frozen=True)
class ExportRounding:
    """The exported force controller rounded to :data:`ROUNDING_DIGITS` significant digits,
    as balanced state space and as polynomials (``rows``, indexed by digits), and the largest
    change single precision makes to the answer to a 1000 N step, N."""

    rows: pd.DataFrame
    single_precision_error_N: float


def rounding_study(rig: DataFolder, plant: control.LTI) -> ExportRounding:
    """Round the exported controller in its balanced and its polynomial form (eq. 4.29's
    lesson), and run it in single precision.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    plant : control.LTI
        Our plant, for the step answers.

    Returns
    -------
    ExportRounding
        The rounding table and the single-precision error.
    """
    exported = bench.bench_export(rig)
    block = exported.blocks["force_controller"]
    double_step = bench.step_response_N(exported, plant)
    single_step = bench.step_response_N(exported, plant, dtype=np.float32)
    as_tf = control.tf(control.ss(block.A, block.B[:, None], block.C[None, :], [[block.D]],
                                  exported.sample_time_s))
    numerator, denominator = (np.asarray(p, float) for p in (as_tf.num[0][0], as_tf.den[0][0]))
    dc_polynomial = np.polyval(numerator, 1) / np.polyval(denominator, 1)
    rows = {}
    for digits in ROUNDING_DIGITS:
        state_space = bench.rounded(block, digits)
        poly_den = bench.round_significant(denominator, digits)
        poly_num = bench.round_significant(numerator, digits)
        rows[digits] = {
            "balanced state space: largest |pole|": float(np.max(np.abs(np.linalg.eigvals(state_space.A)))),
            "balanced state space: DC gain error (%)": 100 * abs(state_space.dc_gain / block.dc_gain - 1),
            "polynomials: largest |pole|": float(np.max(np.abs(np.roots(poly_den)))),
            "polynomials: DC gain error (%)": 100 * abs(
                (np.polyval(poly_num, 1) / np.polyval(poly_den, 1)) / dc_polynomial - 1),
        }
    return ExportRounding(pd.DataFrame(rows).T.rename_axis("significant digits"),
                         float(np.max(np.abs(single_step - double_step))))


def rounding_values(study: ExportRounding) -> dict[str, object]:
    """What four significant digits do to each form, and the single-precision error.

    Parameters
    ----------
    study : ExportRounding
        The rounding study.

    Returns
    -------
    dict[str, object]
        Glue name to value.
    """
    four = study.rows.loc[4]
    return {"single_precision_error_N": study.single_precision_error_N,
            "poly4_pole": four["polynomials: largest |pole|"],
            "poly4_where": "outside the unit circle: the controller itself is unstable"
            if four["polynomials: largest |pole|"] >= 1.0 else "still inside the unit circle",
            "poly4_dc": four["polynomials: DC gain error (%)"],
            "ss4_dc": four["balanced state space: DC gain error (%)"]}


def check_rounding(check: Checks, rig: DataFolder, study: ExportRounding) -> None:
    """Single precision is harmless; at four digits the balanced form stays stable and the
    polynomial form does not (reference data).

    Parameters
    ----------
    check : Checks
        The cell's checks.
    rig : DataFolder
        The data folder (the second check on the reference data only).
    study : ExportRounding
        The rounding study.
    """
    check.that(study.single_precision_error_N < SINGLE_PRECISION_TOLERANCE_N,
               "single precision changes the answer to a 1000 N step by less than 0.01 N")
    if rig.is_reference:
        four = study.rows.loc[4]
        check.that(four["balanced state space: largest |pole|"] < 1.0 < four["polynomials: largest |pole|"],
                   "rounded to four digits the balanced controller stays stable and the "
                   "polynomial one does not")


# --- weights from specifications --------------------------------------------------------------

@dataclass(frozen=True)
class SpecDesign:
    """The design with W1 from the specifications (:data:`SPEC_PEAK_SENSITIVITY`,
    :data:`SPEC_BANDWIDTH_Hz`, :data:`SPEC_STATIC_ERROR`) and the table comparing it with ours."""

    design: synthesis.Design
    table: pd.DataFrame


def _implemented(design: synthesis.Design, sample_time_s: float) -> control.StateSpace:
    return synthesis.sampled_controller(design.controller, sample_time_s)


def spec_design(rig: DataFolder, designs, chosen: weights.Weights, omega: np.ndarray) -> SpecDesign:
    """Design with the standard performance weight w_P in place of W1, central at
    :data:`SPEC_BOUND_FACTOR` times its optimum, and compare it with ours, continuous and with
    the hold and a sample of delay.

    Parameters
    ----------
    rig : DataFolder
        The data folder (for the sample time).
    designs : fes.pipeline.Designs
        The chapter's controllers.
    chosen : weights.Weights
        The weights whose W2, W3 and prefilter are kept.
    omega : numpy.ndarray
        The analysis grid, rad/s.

    Returns
    -------
    SpecDesign
        The design and the table.
    """
    plant, sample_time = designs.ours.plant, rig.constants.sample_time_s
    spec_weights = dataclasses.replace(chosen, W1=weights.performance_weight(
        SPEC_PEAK_SENSITIVITY, 2 * np.pi * SPEC_BANDWIDTH_Hz, SPEC_STATIC_ERROR))
    spec_optimal = synthesis.design_optimal(plant, spec_weights)
    design = synthesis.design_central(plant, spec_weights, SPEC_BOUND_FACTOR * spec_optimal.gamma)
    rows = {}
    for label, candidate in (("thesis's weights (ours)", designs.ours),
                             ("W1 from the specifications", design)):
        l_w = _loop_response(plant, candidate.controller, omega)
        widths = loop.bandwidths(omega, l_w, freq.siso_response(candidate.weights.prefilter, omega))
        delayed = sampled.sampled_margins(plant, _implemented(candidate, sample_time), 1)
        rows[label] = {
            "gamma": candidate.gamma,
            "Ms": float(np.max(np.abs(1.0 / (1.0 + l_w)))),
            "|S(0)| (dB)": loop.static_sensitivity_dB(plant, candidate.controller),
            "omega_B (Hz)": widths.sensitivity_Hz,
            "GM, continuous (dB)": candidate.analysis.margins.gain_margin_dB,
            "PM, continuous (deg)": candidate.analysis.margins.phase_margin_deg,
            "GM, sampled + 1 sample (dB)": delayed.gain_margin_dB,
            "PM, sampled + 1 sample (deg)": delayed.phase_margin_deg,
        }
    return SpecDesign(design, pd.DataFrame(rows))


def spec_values(spec: SpecDesign) -> dict[str, float]:
    """The specifications and what the two designs achieve, for the prose.

    Parameters
    ----------
    spec : SpecDesign
        The specification design.

    Returns
    -------
    dict[str, float]
        Glue name to value.
    """
    row = spec.table["W1 from the specifications"]
    return {"spec_m": SPEC_PEAK_SENSITIVITY, "spec_wb_hz": SPEC_BANDWIDTH_Hz,
            "spec_a": SPEC_STATIC_ERROR, "spec_ms": float(row["Ms"]),
            "spec_s0": float(row["|S(0)| (dB)"]), "spec_wb": float(row["omega_B (Hz)"]),
            "spec_pm_delayed": float(row["PM, sampled + 1 sample (deg)"]),
            "ours_pm_delayed": float(spec.table["thesis's weights (ours)"]["PM, sampled + 1 sample (deg)"])}


def check_spec_design(check: Checks, rig: DataFolder, spec: SpecDesign) -> None:
    """Every specification is met by the design with W1 from the specifications (reference).

    Parameters
    ----------
    check : Checks
        The cell's checks.
    rig : DataFolder
        The data folder (checked on the reference data only).
    spec : SpecDesign
        The specification design.
    """
    if not rig.is_reference:
        return
    row = spec.table["W1 from the specifications"]
    check.that(spec.design.analysis.internally_stable,
               "the design with W1 from the specifications is internally stable")
    check.that(row["Ms"] <= SPEC_PEAK_SENSITIVITY and row["omega_B (Hz)"] >= SPEC_BANDWIDTH_Hz,
               "the design with W1 from the specifications meets its Ms and its bandwidth")
    check.that(row["|S(0)| (dB)"] <= 20 * np.log10(SPEC_STATIC_ERROR),
               "the design with W1 from the specifications meets its static error")


# --- 4.8 feedforward --------------------------------------------------------------------------

def feedforward_values(rig: DataFolder, designs, values: Mapping[str, float]) -> dict[str, object]:
    """The lead ratio, the limits of F_s = P2 / P1 (eq. 4.44) and the constant of eq. 4.45.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    designs : fes.pipeline.Designs
        The chapter's controllers.
    values : Mapping[str, float]
        The computed values of the model and design stages.

    Returns
    -------
    dict[str, object]
        Glue name to value.
    """
    fs, thesis_ff = designs.feedforward_thesis, claims.claims_by_id()["ff.constant"].thesis
    return {
        "lead_ratio_4": feedforward.lead_corrected(1.0, rig.constants.force_lead_m,
                                                   rig.constants.position_lead_m),
        "fs_dc": fs.dc_gain, "fs_hf": fs.high_frequency_gain,
        "fs_ours_dc": designs.feedforward_ours.dc_gain,
        "fs_ours_hf": designs.feedforward_ours.high_frequency_gain,
        "fs_whose": prose.plants_origin(rig.is_reference,
                                        rig.constants.nominal_process_gain_rad_per_A_s is not None),
        "ff_constant": values["ff.constant_gain"],
        "ff_closer": prose.closer(values["ff.constant_gain"], fs.high_frequency_gain,
                                  "the high-frequency limit", thesis_ff, f"{thesis_ff:.2f}"),
        "ff_used": prose.feedforward_used(designs.feedforward_gain,
                                          choices.choice_label(rig.design, "feedforward"), thesis_ff),
    }


def feedforward_figure(rig: DataFolder, designs, values: Mapping[str, float]):
    """Bode plot of F_s with the thesis's constant, ours, and the start of the averaging band.

    Parameters
    ----------
    rig : DataFolder
        The data folder (for the Nyquist frequency).
    designs : fes.pipeline.Designs
        The chapter's controllers.
    values : Mapping[str, float]
        The computed values of the model and design stages.

    Returns
    -------
    matplotlib.figure.Figure
        The Bode plot.
    """
    ff_hz = np.logspace(-2, np.log10(rig.constants.sample_rate_Hz / 2), 800)
    figure, (magnitude_axis, _) = plots.bode(
        2 * np.pi * ff_hz,
        {"Fs = P2 / P1": freq.siso_response(designs.feedforward_thesis.transfer_function(),
                                            2 * np.pi * ff_hz)},
        title="Feedforward filter", frequency_unit="Hz")
    magnitude_axis.axhline(20 * np.log10(claims.claims_by_id()["ff.constant"].thesis), color="C1",
                           linestyle="--", label="constant of thesis eq. 4.45")
    magnitude_axis.axhline(20 * np.log10(values["ff.constant_gain"]), color="C2", linestyle=":",
                           label="mean |Fs| above the bandwidth")
    magnitude_axis.axvline(designs.ours.analysis.bandwidth_Hz, color="0.4", linestyle=":",
                           label="first -3 dB of |FT| (start of the averaging band)")
    magnitude_axis.legend()
    return figure


# --- the claims of this chapter ---------------------------------------------------------------

def design_claim_ids() -> list[str]:
    """The ids of the chapter's claims: the design's and the feedforward's.

    Returns
    -------
    list[str]
        Claim ids.
    """
    return notebook.claim_ids(("design.", "ff."))


def claims_table(ledger: claims.Ledger) -> pd.DataFrame:
    """The ledger's rows of the chapter's claims.

    Parameters
    ----------
    ledger : claims.Ledger
        The compared claims.

    Returns
    -------
    pandas.DataFrame
        One row per claim.
    """
    return notebook.claims_table(ledger, design_claim_ids())


def check_design(check: Checks, rig: DataFolder, designs, augw: AugwCheck,
                 result: Implementation) -> None:
    """The synthesis is consistent with independent computations: stability, the generalized
    plant against eq. 4.24, the norm below the bound and against python-control's, and the
    discrete controller close to the continuous one.

    Parameters
    ----------
    check : Checks
        The cell's checks.
    rig : DataFolder
        The data folder.
    designs : fes.pipeline.Designs
        The chapter's controllers.
    augw : AugwCheck
        The generalized plant closed with our controller.
    result : Implementation
        The reduced and discrete controllers.
    """
    printed, ours, optimal = designs.printed, designs.ours, designs.optimal
    check.that(ours.analysis.internally_stable and optimal.analysis.internally_stable,
               "our central and the optimal controller are internally stable")
    check.that(printed.analysis.internally_stable or not rig.is_reference,
               "the printed controller stabilizes the thesis's plant")
    check.that(augw.relative_gap < AUGW_RELATIVE_GAP,
               "the generalized plant closed with our controller is the column of eq. 4.24")
    check.that(ours.analysis.closed_loop_hinf_norm < ours.gamma,
               "our central controller's norm lies below its bound")
    check.that(abs(ours.analysis.closed_loop_hinf_norm - float(control.norm(augw.closed, "inf")))
               < NORM_AGREEMENT_RELATIVE * ours.gamma,
               "the analysed norm agrees with python-control's H-infinity norm of the closed loop")
    check.that(optimal.gamma < ours.gamma, "the optimum lies below our bound")
    check.that(np.max(result.discrete_error[result.frequency_Hz <= 20]) < DISCRETE_ERROR_20HZ,
               "the discrete controller follows the continuous one to 2 % up to 20 Hz")


def check_stacked_and_bandwidths(check: Checks, rig: DataFolder, designs,
                                 stacked: synthesis.WeightedMaps, gamma_dc_bound: float,
                                 chosen: weights.Weights, omega: np.ndarray,
                                 rows: Mapping[str, loop.Bandwidths]) -> None:
    """The lessons of the stacked condition and of the bandwidths stay true.

    Parameters
    ----------
    check : Checks
        The cell's checks.
    rig : DataFolder
        The data folder (the last checks on the reference data only).
    designs : fes.pipeline.Designs
        The chapter's controllers.
    stacked : synthesis.WeightedMaps
        Our weighted maps.
    gamma_dc_bound : float
        The lower bound on gamma from the weights at zero frequency.
    chosen : weights.Weights
        The weights, with the prefilter F.
    omega : numpy.ndarray
        The analysis grid, rad/s.
    rows : Mapping[str, loop.Bandwidths]
        Controller name to its bandwidths (:func:`bandwidths`).
    """
    ours, optimal = designs.ours, designs.optimal
    peak = float(stacked.stacked[stacked.peak_index])
    check.that(gamma_dc_bound < optimal.gamma,
               "the optimum lies above the lower bound the weights set at zero frequency")
    check.that(stacked.stacked[0] > DC_SHARE_OF_PEAK * peak,
               "the stacked cost at the lowest frequency stays near its peak (the sentence says so)")
    check.that(abs(peak - ours.analysis.closed_loop_hinf_norm) < STACKED_PEAK_TOLERANCE,
               "the stacked cost's peak is the achieved norm")
    if not rig.is_reference:
        return
    low_dB, high_dB = tracking_plateau_dB(designs, chosen, omega)
    check.that(min(stacked.headroom_dB().values()) > HEADROOM_dB,
               "no single weighted map touches the stacked peak")
    crossover = ours.analysis.margins.gain_crossover_rad_s
    low_share, high_share = STACKED_PEAK_BAND_OF_CROSSOVER
    check.that(low_share * crossover < float(omega[stacked.peak_index]) < high_share * crossover,
               "the stacked cost peaks below the crossover, at about half of it")
    check.pinned("design.tracking.plateau_low_dB", low_dB)
    check.pinned("design.tracking.plateau_high_dB", high_dB)
    check.that(low_dB < HALF_POWER_DB < high_dB,
               "from 10 to 30 Hz |F T| of our design stays on a plateau across the -3 dB line")
    check.that(rows["optimal"].sensitivity_Hz > rows["ours"].sensitivity_Hz,
               "the optimal controller reduces the error over a wider band than ours")
    check.that(rows["optimal"].tracking_Hz < rows["ours"].tracking_Hz,
               "the optimal controller's -3 dB point of |F T| is nevertheless lower than ours")
    check.pinned("design.prefilter.bandwidth_Hz", rows["ours"].prefilter_Hz)
