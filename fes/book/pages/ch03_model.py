"""What the page ``book/ch03_model.ipynb`` computes: the force excitation model of sections
3.1-3.2, from the ball screw's kinematics to the state-space form of thesis eq. 3.15, its poles,
resonance and damping, the stiffness trade-off and the motor-side plants P1 and P2.

The rig's J and B come from the identification of section 3.3 (``pipeline.plants(rig).ours``);
every function here takes those :class:`~fes.folder.params.ForcePlantParameters` and computes
from them, so the page runs on any data folder.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import pandas as pd

from fes.book import plots, prose
from fes.book.notebook import Checks
from fes.book.notebook import glue_all  # noqa: F401 (the notebook calls page.glue_all)
from fes.folder.params import ForcePlantParameters, RigConstants
from fes.lti import freq
from fes.modelling import model

HOLD_FORCE_N = 1000.0
"""The force the kinematics table holds at standstill: the order of the bench's largest load."""

ONE_KG = 1.0
"""The carriage mass whose reflected inertia the kinematics table shows (thesis eq. 3.7)."""

LOAD_MASSES_KG = (0.5, 1.0, 2.0, 5.0)
"""The translating masses of the reflected-inertia figure."""

LEADS_M = np.linspace(1e-3, 20e-3, 200)
"""The leads of the reflected-inertia figure: 1 mm to 20 mm, the range of common ball screws."""

PLANT_GRID_RAD_S = freq.frequency_grid(1.0, 1e4, 2000)
"""The grid of the force plant's Bode plot and of the two forms' comparison, 1 to 1e4 rad/s."""

MOTOR_GRID_RAD_S = freq.frequency_grid(0.1, 1e3, 1000)
"""The grid of the motor-side plants' Bode plot, 0.1 to 1e3 rad/s."""

STEP_TIME_S = np.linspace(0.0, 0.6, 3001)
"""The time base of the open-loop step: long enough for the ringing to die out."""

SPRING_CONSTANTS_N_PER_M = np.logspace(4, 7, 200)
"""The spring constants of the stiffness trade-off, 10 N/mm to 10 kN/mm."""

FORMS_AGREE = 1e-9
"""Largest relative gap between the transfer-function and state-space forms: both are exact, so
only rounding may separate them."""

DC_GAIN_AGREES = 1e-6
"""Relative tolerance between the modal static gain and the state-space DC gain (rounding)."""

POLES_AGREE_RAD_S = 1e-8
"""Absolute tolerance (rad/s, beside numpy's default relative one of 1e-5) between poles computed
two ways: numpy's own default, as both are roots of the same polynomial."""

@dataclass(frozen=True)
class ScrewKinematics:
    """The ball-screw conversions of thesis eq. 3.4-3.7 for the rig's lead, as a table."""

    table: pd.DataFrame
    current_for_hold_force_A: float
    reflected_share_pct: float

    @property
    def glued(self) -> dict[str, float]:
        """The numbers the prose pastes, by glue name."""
        return {"current_1000N": self.current_for_hold_force_A,
                "reflected_share_pct": self.reflected_share_pct}


def screw_kinematics(p: ForcePlantParameters) -> ScrewKinematics:
    """The conversions of a lossless ball screw (thesis eq. 3.4-3.7) on the force part.

    Parameters
    ----------
    p : ForcePlantParameters
        The force part's parameters (lead, kt, J).

    Returns
    -------
    ScrewKinematics
        The table (lead, travel per radian, torque and current to hold :data:`HOLD_FORCE_N`, the
        reflected inertia of :data:`ONE_KG`, J), the current, and that inertia's share of J in %.
    """
    torque_Nm = float(model.screw_torque_Nm(HOLD_FORCE_N, p.lead_m))
    reflected_kg_m2 = float(model.reflected_inertia_kg_m2(ONE_KG, p.lead_m))
    current_A = torque_Nm / p.torque_constant_Nm_per_A
    table = pd.DataFrame(
        {
            "quantity": ["lead l", "nut travel per radian, l / 2 pi",
                         f"torque to hold {HOLD_FORCE_N:g} N",
                         f"current to hold {HOLD_FORCE_N:g} N, T / kt",
                         f"reflected inertia of {ONE_KG:g} kg", "total inertia J (model in use)"],
            "value": [p.lead_m * 1e3, p.transmission_m_per_rad * 1e6, torque_Nm, current_A,
                      reflected_kg_m2, p.inertia_kg_m2],
            "unit": ["mm", "um/rad", "N m", "A", "kg m^2", "kg m^2"],
        }
    ).set_index("quantity")
    return ScrewKinematics(table, current_A, 100 * reflected_kg_m2 / p.inertia_kg_m2)


def reflected_inertia_figure(p: ForcePlantParameters):
    """The reflected inertia M_L (l / 2 pi)^2 (thesis eq. 3.7) against the lead, for
    :data:`LOAD_MASSES_KG`, beside the total inertia J and the force part's lead.

    Parameters
    ----------
    p : ForcePlantParameters
        The force part's parameters (lead, J).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    series = {f"M_L = {mass:g} kg": model.reflected_inertia_kg_m2(mass, LEADS_M)
              for mass in LOAD_MASSES_KG}
    figure, axis = plots.time_plot(LEADS_M * 1e3, series,
                                   title="Reflected inertia grows with the square of the lead",
                                   ylabel="Reflected inertia (kg m^2)")
    axis.set_xlabel("Lead l (mm)")
    axis.set_yscale("log")
    axis.axhline(p.inertia_kg_m2, color="k", linestyle="--", label="total inertia J")
    axis.axvline(p.lead_m * 1e3, color="0.4", linestyle=":", label="force-part lead")
    axis.legend()
    return figure


def parameters_table(p: ForcePlantParameters) -> pd.DataFrame:
    """The parameters of thesis eq. 3.15: kt, J, B, k and l, with their units.

    Parameters
    ----------
    p : ForcePlantParameters
        The force part's parameters.

    Returns
    -------
    pandas.DataFrame
        One row per parameter, columns value and unit.
    """
    return pd.DataFrame(
        {"value": [p.torque_constant_Nm_per_A, p.inertia_kg_m2, p.damping_N_m_s,
                   p.spring_constant_N_per_m, p.lead_m],
         "unit": ["N m/A", "kg m^2", "N m s", "N/m", "m"]},
        index=["kt", "J", "B", "k", "l"],
    )


def state_space_table(p: ForcePlantParameters) -> pd.DataFrame:
    """The matrices [A B] of thesis eq. 3.15-3.16, states x1 = F, x2 = dF/dt, input u = I.

    Parameters
    ----------
    p : ForcePlantParameters
        The force part's parameters.

    Returns
    -------
    pandas.DataFrame
        Rows dx1/dt and dx2/dt, columns x1, x2 and u.
    """
    a, b, _, _ = model.force_plant_matrices(p)
    return pd.DataFrame(np.hstack([a, b]), index=["dx1/dt", "dx2/dt"],
                        columns=["x1 = F", "x2 = dF/dt", "u = I"])


@dataclass(frozen=True)
class PlantForms:
    """The force plant of thesis eq. 3.15 as state space and as transfer function (eq. 3.17),
    and the largest relative gap between their responses on :data:`PLANT_GRID_RAD_S`."""

    state_space: control.StateSpace
    transfer_function: control.TransferFunction
    tf_vs_ss_gap: float


def plant_forms(p: ForcePlantParameters) -> PlantForms:
    """Both forms of the force plant, each built from the parameters, and how far apart they are.

    Parameters
    ----------
    p : ForcePlantParameters
        The force part's parameters.

    Returns
    -------
    PlantForms
        The two forms and max |P_tf - P_ss| / |P_ss| over the grid.
    """
    plant = model.force_plant(p)
    plant_tf = model.force_plant_tf(p)
    ss_response = freq.siso_response(plant, PLANT_GRID_RAD_S)
    gap = float(np.max(np.abs(freq.siso_response(plant_tf, PLANT_GRID_RAD_S) - ss_response)
                       / np.abs(ss_response)))
    return PlantForms(plant, plant_tf, gap)


@dataclass(frozen=True)
class PlantModes:
    """The force plant's modes (:class:`fes.modelling.model.ForcePlantModes`), its resonance
    peak over the static gain in dB, and the modal table."""

    modes: model.ForcePlantModes
    resonance_peak_dB: float
    table: pd.DataFrame

    @property
    def glued(self) -> dict[str, float]:
        """The numbers the prose pastes, by glue name."""
        modes = self.modes
        return {"omega_n": modes.natural_frequency_rad_s, "f_n": modes.natural_frequency_Hz,
                "zeta": modes.damping_ratio, "dc_gain": modes.dc_gain_N_per_A,
                "pole_re": modes.poles_rad_s[0].real, "pole_im": modes.poles_rad_s[0].imag,
                "resonance_peak_dB": self.resonance_peak_dB}


def plant_modes(p: ForcePlantParameters, plant: control.StateSpace) -> PlantModes:
    """Poles, natural frequency omega_n = sqrt(k l^2 / 4 pi^2 J), damping ratio
    zeta = B / (2 J omega_n) and static gain 2 pi kt / l of thesis eq. 3.15, and the peak of |P|.

    Parameters
    ----------
    p : ForcePlantParameters
        The force part's parameters.
    plant : control.StateSpace
        The same plant (:func:`fes.modelling.model.force_plant`), for its H-infinity norm.

    Returns
    -------
    PlantModes
        The modes, 20 log10(||P||_inf / P(0)) and the table of the modes.
    """
    modes = model.force_plant_modes(p)
    peak_dB = 20 * np.log10(float(control.norm(plant, p="inf")) / modes.dc_gain_N_per_A)
    table = pd.DataFrame(
        {"value": [modes.natural_frequency_rad_s, modes.natural_frequency_Hz,
                   modes.damping_ratio, modes.damped_frequency_rad_s, modes.dc_gain_N_per_A],
         "unit": ["rad/s", "Hz", "-", "rad/s", "N/A"]},
        index=["natural frequency", "natural frequency", "damping ratio", "damped frequency",
               "static gain kt 2 pi / l"],
    )
    return PlantModes(modes, float(peak_dB), table)


def resonance_words(modes: model.ForcePlantModes, bandwidth_bound_Hz: float) -> dict[str, str]:
    """The phrases the prose pastes about the resonance: where it lies against the bandwidth
    requirement, and how damped it is.

    Parameters
    ----------
    modes : ForcePlantModes
        The force plant's modes.
    bandwidth_bound_Hz : float
        The bandwidth requirement's bound.

    Returns
    -------
    dict
        Glue name (``resonance_band``, ``peak_band``, ``damping_words``) to phrase.
    """
    return {
        "resonance_band": prose.band_position(modes.natural_frequency_Hz, bandwidth_bound_Hz),
        "peak_band": prose.band_position(modes.natural_frequency_Hz, bandwidth_bound_Hz,
                                         "the band the force must follow"),
        "damping_words": prose.damping_sentence(modes.damping_ratio),
    }


def poles_figure(modes: model.ForcePlantModes):
    """The force plant's poles with the circle |s| = omega_n on the left half plane.

    Parameters
    ----------
    modes : ForcePlantModes
        The force plant's modes.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    figure, axis = plots.pole_zero({"force plant P": modes.poles_rad_s},
                                   title="Poles of the force plant")
    angle = np.linspace(np.pi / 2, 3 * np.pi / 2, 100)
    axis.plot(modes.natural_frequency_rad_s * np.cos(angle),
              modes.natural_frequency_rad_s * np.sin(angle),
              color="0.6", linewidth=0.8, label="|s| = omega_n")
    axis.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return figure


def plant_bode_figure(plant: control.LTI, modes: model.ForcePlantModes):
    """The Bode plot of the force plant from current to force, with its natural frequency.

    Parameters
    ----------
    plant : control.LTI
        The force plant.
    modes : ForcePlantModes
        Its modes.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    figure, (magnitude_axis, _) = plots.bode(
        PLANT_GRID_RAD_S, {"P(jw)": freq.siso_response(plant, PLANT_GRID_RAD_S)},
        title="Force plant, current to force", magnitude_unit="N/A", frequency_unit="Hz")
    magnitude_axis.axvline(modes.natural_frequency_Hz, color="C1", linestyle=":",
                           label="natural frequency")
    magnitude_axis.legend()
    return figure


@dataclass(frozen=True)
class OpenLoopStep:
    """The force's answer to a 1 A current step with the spring's far end held (open loop)."""

    time_s: np.ndarray
    force_N: np.ndarray
    dc_gain_N_per_A: float

    @property
    def overshoot_pct(self) -> float:
        """How far the peak force exceeds the static gain times 1 A, in %."""
        return float(100 * (np.max(self.force_N) / self.dc_gain_N_per_A - 1))


def open_loop_step(plant: control.LTI, modes: model.ForcePlantModes) -> OpenLoopStep:
    """The step response of the force plant over :data:`STEP_TIME_S`.

    Parameters
    ----------
    plant : control.LTI
        The force plant.
    modes : ForcePlantModes
        Its modes (for the static gain).

    Returns
    -------
    OpenLoopStep
        Time, force and the static gain.
    """
    _, force_N = control.step_response(plant, T=STEP_TIME_S)
    return OpenLoopStep(STEP_TIME_S, np.ravel(force_N), modes.dc_gain_N_per_A)


def step_figure(step: OpenLoopStep):
    """The open-loop step of 1 A beside its final value.

    Parameters
    ----------
    step : OpenLoopStep
        The step response.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    figure, axis = plots.time_plot(step.time_s, {"force F": step.force_N},
                                   title="Open-loop step of 1 A", ylabel="Force (N)")
    axis.axhline(step.dc_gain_N_per_A, color="k", linestyle="--", linewidth=0.8,
                 label="static gain x 1 A")
    axis.legend()
    return figure


def stiffness_figure(p: ForcePlantParameters, modes: model.ForcePlantModes):
    """The stiffness trade-off (:func:`fes.modelling.model.stiffness_tradeoff`), with the rig's
    spring marked.

    Parameters
    ----------
    p : ForcePlantParameters
        The force part's parameters.
    modes : ForcePlantModes
        The modes at the rig's spring.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    import matplotlib.pyplot as plt

    tradeoff = model.stiffness_tradeoff(p, SPRING_CONSTANTS_N_PER_M)
    figure, axis = plt.subplots()
    axis.loglog(tradeoff.spring_constants_N_per_m / 1e3, tradeoff.natural_frequency_Hz,
                label="natural frequency (Hz)")
    axis.loglog(tradeoff.spring_constants_N_per_m / 1e3, tradeoff.damping_ratio,
                label="damping ratio (-)")
    axis.plot(p.spring_constant_N_per_m / 1e3, modes.natural_frequency_Hz, "o", color="C0")
    axis.plot(p.spring_constant_N_per_m / 1e3, modes.damping_ratio, "o", color="C1")
    axis.set_xlabel("Spring constant k (N/mm)")
    axis.set_ylabel("Natural frequency (Hz) / damping ratio (-)")
    axis.set_title("A stiffer spring: faster, and less damped")
    axis.legend()
    return figure


EQ_3_26_CLAIMS = ("ident.damping", "ident.inertia")
"""The claims of thesis eq. 3.26: B and J from Kp, Tp1 and kt."""


def eq_3_26_table(ledger) -> pd.DataFrame:
    """The ledger's rows for B and J from the identified process model (thesis eq. 3.26).

    Parameters
    ----------
    ledger : fes.ledger.claims.Ledger
        The compared claims of the model stage.

    Returns
    -------
    pandas.DataFrame
        Columns id, where, quantity, unit, thesis, ours and status.
    """
    rows = pd.DataFrame([ledger[claim_id].record() for claim_id in EQ_3_26_CLAIMS])
    return rows[["id", "where", "quantity", "unit", "thesis", "ours", "status"]]


def motor_plants_figure(p: ForcePlantParameters, constants: RigConstants):
    """Bode plots of P1 = kt / (J s^2 + B s) (the decoupled force stage, thesis eq. 3.19-3.23)
    and of the position part's P2 (thesis eq. 4.43, from ``rig.toml``), current to angle.

    Parameters
    ----------
    p : ForcePlantParameters
        The force part's parameters.
    constants : RigConstants
        The rig's constants (P2's gain and time constant).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    p1 = model.motor_plant_P1(p)
    p2 = model.position_plant_P2(constants.position_process_gain_rad_per_A_s,
                                 constants.position_process_time_constant_s)
    figure, _ = plots.bode(MOTOR_GRID_RAD_S,
                           {"P1, force part (decoupled)": freq.siso_response(p1, MOTOR_GRID_RAD_S),
                            "P2, position part": freq.siso_response(p2, MOTOR_GRID_RAD_S)},
                           title="Motor-side plants, current to angle", magnitude_unit="rad/A")
    return figure


def check_model(check: Checks, forms: PlantForms, modes: model.ForcePlantModes, ledger) -> None:
    """The page's hidden checks: the model's two forms agree, its resonance is a stable, damped
    pair whose modal static gain is the state space's, and thesis eq. 3.26 reproduces as the
    claims registry expects.

    Parameters
    ----------
    check : Checks
        The cell's checks, added to.
    forms : PlantForms
        The plant's two forms.
    modes : ForcePlantModes
        Its modes.
    ledger : fes.ledger.claims.Ledger
        The compared claims of the model stage.
    """
    check.that(forms.tf_vs_ss_gap < FORMS_AGREE,
               "the transfer function and the state-space model give the same response")
    check.that(modes.is_stable and 0 < modes.damping_ratio < 1,
               "the force plant's poles are a stable, underdamped pair")
    dc_gain = float(forms.state_space.dcgain())
    check.that(abs(modes.dc_gain_N_per_A - dc_gain) < DC_GAIN_AGREES * modes.dc_gain_N_per_A,
               "the modal static gain 2 pi kt / l is the state-space model's DC gain")
    check.claims(ledger, list(EQ_3_26_CLAIMS))


def check_poles_by_hand(check: Checks, poles_rad_s: np.ndarray, p: ForcePlantParameters) -> None:
    """Check that poles found another way are those of :func:`fes.modelling.model.force_plant_tf`.

    Parameters
    ----------
    check : Checks
        The cell's checks, added to.
    poles_rad_s : numpy.ndarray
        The poles to compare, rad/s.
    p : ForcePlantParameters
        The force part's parameters.
    """
    expected = np.sort_complex(np.asarray(model.force_plant_tf(p).poles()))
    given = np.sort_complex(np.asarray(poles_rad_s, dtype=complex))
    check.that(given.shape == expected.shape
               and np.allclose(given, expected, atol=POLES_AGREE_RAD_S),
               "the poles of the characteristic polynomial are those of fes.model.force_plant_tf")
