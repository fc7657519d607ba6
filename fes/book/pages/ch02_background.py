"""What ``book/ch02_background.ipynb`` computes: each idea of thesis chapter 2, checked two ways.

The page's demonstrations, in its order: which residues have no multiplicative inverse (the field
axioms, thesis eq. 2.2-2.10), the unit balls of p-norms, a unitary matrix from QR (thesis eq.
2.23), the SVD's largest gain (thesis eq. 2.24-2.25), the H-infinity norm of the force plant by a
sweep and by python-control (thesis eq. 2.26-2.27), the lower LFT of an integral force loop
(thesis eq. 2.32), the small-gain theorem against a scan of real perturbations (thesis eq.
2.35-2.37), and the gain, phase and modulus margins of that loop (thesis eq. 2.40-2.41). Each
demonstration is a frozen result; :func:`check_demonstrations` states what must agree.

The exercises' answers (a second-order system's peak, the gain margin of ``k/(s+1)^3``, a
first-order small-gain loop) stay in the notebook.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from fes import pipeline
from fes.book import plots
from fes.book.notebook import Checks
from fes.book.notebook import glue_all  # noqa: F401 (the notebook calls page.glue_all)
from fes.folder.data import DataFolder
from fes.lti import freq, lft, loop
from fes.modelling import model

DEMO_SEED = 2
"""The seed of the random matrices and vectors of sections 2.4-2.6."""

P_NORMS = (1, 1.5, 2, 4, np.inf)
"""The p of the unit balls drawn in section 2.3."""

DEMO_CROSSOVER_RAD_S = 10.0
"""The integral controller's gain puts the loop's crossover near this (an illustration)."""

RANDOM_DIRECTIONS = 20000
"""How many random unit inputs the SVD demonstration tries against sigma_1."""

DELTA_SCAN = (-60.0, 6.0, 13201)
"""The real perturbations scanned in section 2.10: from, to, how many (a step of 0.005)."""

NORM_AGREEMENT = 1e-3
"""The sweep on 4000 log-spaced points finds the H-infinity norm to 0.1 % of python-control's
Hamiltonian bisection: a grid only misses the peak by its spacing."""

EXACT_TOLERANCE = 1e-9
"""Two exact computations of one closed loop (the LFT by state space, by frequency response and
python-control's feedback) agree to rounding."""

SVD_TOLERANCE = 1e-12
"""The input direction v_1 is amplified by exactly sigma_1, to rounding."""

MARGIN_AGREEMENT_DB = 0.01
"""fes.loop's margins on a 20000-point grid agree with python-control's solved crossings to
0.01 dB (and :data:`MARGIN_AGREEMENT_DEG`)."""

MARGIN_AGREEMENT_DEG = 0.01
"""The phase margins of the grid and of python-control agree to 0.01 deg."""

CROSSOVER_AGREEMENT = 1e-3
"""The gain crossovers of the grid and of python-control agree to 0.1 % (relative)."""

SCAN_GM_TOLERANCE = 0.01
"""The scan's lower end is 1 - GM to within twice the scan's step of 0.005."""

PRIME_MODULUS = 7
"""The integers modulo a prime form a field: every non-zero residue has an inverse."""

COMPOSITE_MODULUS = 6
"""The integers modulo 6 do not: 2 * 3 = 0 mod 6."""

COMPOSITE_WITHOUT_INVERSE = (2, 3, 4)
"""The residues modulo 6 without an inverse: those that share a factor with 6."""


def elements_without_inverse(modulus: int) -> list[int]:
    """Non-zero residues a with no b such that a * b = 1 (mod modulus): the field axiom of the
    multiplicative inverse (thesis eq. 2.2-2.10), searched over every candidate.

    Parameters
    ----------
    modulus : int
        The modulus.

    Returns
    -------
    list of int
        The residues without an inverse (empty for a prime modulus).
    """
    residues = np.arange(modulus)
    products = np.outer(residues, residues) % modulus
    return [int(a) for a in residues[1:] if not np.any(products[a] == 1)]


def unit_balls_figure():
    """The unit balls of the p-norms of :data:`P_NORMS` in the plane (section 2.3).

    Returns
    -------
    matplotlib.figure.Figure
        One square axis.
    """
    angle = np.linspace(0.0, 2.0 * np.pi, 721)
    directions = np.stack([np.cos(angle), np.sin(angle)])
    figure, axis = plt.subplots(figsize=(5.0, 5.0))
    for p in P_NORMS:
        radius = np.linalg.norm(directions, ord=p, axis=0)
        axis.plot(directions[0] / radius, directions[1] / radius, label=f"p = {p}")
    axis.set_aspect("equal")
    axis.set_xlabel("$v_1$ (-)")
    axis.set_ylabel("$v_2$ (-)")
    axis.set_title("Unit balls of p-norms")
    axis.legend(loc="center")
    return figure


def demo_rng() -> np.random.Generator:
    """The random generator of sections 2.4-2.6, seeded with :data:`DEMO_SEED`; the unitary and
    the SVD demonstrations draw from it in the page's order.

    Returns
    -------
    numpy.random.Generator
        A new generator.
    """
    return np.random.default_rng(DEMO_SEED)


def unitary_demo(rng: np.random.Generator) -> dict[str, float]:
    """A unitary matrix from the QR factorisation of a random complex 4 x 4 matrix, and what
    makes it unitary (thesis eq. 2.23): U*U = I, |det U| = 1, and ||Ux|| = ||x||.

    Parameters
    ----------
    rng : numpy.random.Generator
        The page's generator (:func:`demo_rng`); draws the matrix, then x.

    Returns
    -------
    dict
        Each property's deviation (or the determinant's angle, in deg), by name.
    """
    random_matrix = rng.standard_normal((4, 4)) + 1j * rng.standard_normal((4, 4))
    unitary, _ = np.linalg.qr(random_matrix)
    x = rng.standard_normal(4) + 1j * rng.standard_normal(4)
    return {
        "max |U*U - I|": float(np.max(np.abs(unitary.conj().T @ unitary - np.eye(4)))),
        "|det U|": float(abs(np.linalg.det(unitary))),
        "angle of det U (deg)": float(np.degrees(np.angle(np.linalg.det(unitary)))),
        "||Ux|| - ||x||": float(np.linalg.norm(unitary @ x) - np.linalg.norm(x)),
    }


@dataclass(frozen=True)
class SvdDemo:
    """The largest singular value of a random complex 3 x 2 matrix against the gains of many
    random unit inputs (thesis eq. 2.24-2.25)."""

    singular_values: np.ndarray
    """sigma_1 >= sigma_2 of the matrix."""
    best_random_gain: float
    """The largest gain ||A u|| / ||u|| of the random directions."""
    gain_of_v1: float
    """The gain of the first right singular vector v_1."""

    def glued(self) -> dict[str, float]:
        """The values the prose glues.

        Returns
        -------
        dict
            ``svd_sigma1``, ``svd_best_random`` and ``svd_gain_v1``.
        """
        return {"svd_sigma1": float(self.singular_values[0]),
                "svd_best_random": self.best_random_gain, "svd_gain_v1": self.gain_of_v1}


def svd_demo(rng: np.random.Generator) -> SvdDemo:
    """Draw a random complex 3 x 2 matrix and :data:`RANDOM_DIRECTIONS` random unit inputs, and
    compare their gains with the matrix's largest singular value.

    Parameters
    ----------
    rng : numpy.random.Generator
        The page's generator, after :func:`unitary_demo`.

    Returns
    -------
    SvdDemo
        sigma, the best random gain and the gain of v_1.
    """
    matrix = rng.standard_normal((3, 2)) + 1j * rng.standard_normal((3, 2))
    _, singular_values, right_h = np.linalg.svd(matrix)
    inputs = (rng.standard_normal((2, RANDOM_DIRECTIONS))
              + 1j * rng.standard_normal((2, RANDOM_DIRECTIONS)))
    inputs /= np.linalg.norm(inputs, axis=0)
    gains = np.linalg.norm(matrix @ inputs, axis=0)
    return SvdDemo(singular_values, float(gains.max()),
                   float(np.linalg.norm(matrix @ right_h.conj().T[:, 0])))


def demo_plant(rig: DataFolder) -> control.StateSpace:
    """The force plant of chapter 3 (our identified one), from motor current to spring force.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    control.StateSpace
        :func:`fes.modelling.model.force_plant` of :func:`fes.pipeline.plants`'s ``ours``.
    """
    return model.force_plant(pipeline.plants(rig).ours)


@dataclass(frozen=True)
class HinfDemo:
    """The H-infinity norm of the force plant two ways (thesis eq. 2.26-2.27)."""

    omega_rad_s: np.ndarray
    """The sweep's grid, 1 to 1e4 rad/s."""
    response: np.ndarray
    """P(j omega) on the grid, N/A."""
    norm_by_sweep_N_per_A: float
    """The largest |P| on the grid."""
    peak_rad_s: float
    """Where the grid's largest |P| is."""
    norm_by_control_N_per_A: float
    """python-control's norm (Hamiltonian bisection)."""

    @property
    def relative_gap(self) -> float:
        """|sweep - python-control| / python-control."""
        return abs(self.norm_by_sweep_N_per_A - self.norm_by_control_N_per_A) / \
            self.norm_by_control_N_per_A

    def glued(self) -> dict[str, float]:
        """The values the prose glues.

        Returns
        -------
        dict
            ``hinf_sweep``, ``hinf_control``, ``hinf_peak_rad_s`` and ``hinf_relative_gap``.
        """
        return {"hinf_sweep": self.norm_by_sweep_N_per_A,
                "hinf_control": self.norm_by_control_N_per_A,
                "hinf_peak_rad_s": self.peak_rad_s, "hinf_relative_gap": self.relative_gap}


def hinf_demo(plant: control.LTI) -> HinfDemo:
    """The plant's H-infinity norm by a sweep (:func:`fes.lti.freq.hinf_norm_by_sweep`, 4000
    log-spaced points) and by python-control's ``norm``.

    Parameters
    ----------
    plant : control.LTI
        The stable SISO plant (:func:`demo_plant`).

    Returns
    -------
    HinfDemo
        Both norms, the peak's frequency and the response on the grid.
    """
    omega = freq.frequency_grid(1.0, 1e4, 4000)
    norm_by_sweep, peak_frequency = freq.hinf_norm_by_sweep(plant, omega)
    return HinfDemo(omega, freq.siso_response(plant, omega), norm_by_sweep, peak_frequency,
                    float(control.norm(plant, p="inf")))


def hinf_figure(demo: HinfDemo):
    """|P(j omega)| with python-control's norm and the sweep's peak.

    Parameters
    ----------
    demo : HinfDemo
        :func:`hinf_demo`.

    Returns
    -------
    matplotlib.figure.Figure
        The magnitude plot.
    """
    figure, axis = plots.magnitude(demo.omega_rad_s, {"|P(jw)|": np.abs(demo.response)},
                                   title="The H-infinity norm is the peak of the magnitude",
                                   ylabel="Magnitude (dB re 1 N/A)")
    axis.axhline(20 * np.log10(demo.norm_by_control_N_per_A), color="C1", linestyle="--",
                 label="python-control norm")
    axis.plot(demo.peak_rad_s, 20 * np.log10(demo.norm_by_sweep_N_per_A), "o", color="C2",
              label="sweep peak")
    axis.legend()
    return figure


@dataclass(frozen=True)
class LftDemo:
    """An integral force loop closed as a lower LFT (thesis eq. 2.32), against python-control's
    ``feedback``: with w = r, z = e = r - G u and y = e the LFT is the sensitivity."""

    plant: control.StateSpace
    """G, the force plant in state space."""
    controller: control.StateSpace
    """K(s) = k_i / s."""
    lft_gap: float
    """max |F_l(P, K) - S| on the grid, state-space LFT (:func:`fes.lti.lft.lower_lft`)."""
    matrix_gap: float
    """The same for the frequency-by-frequency LFT (:func:`fes.lti.lft.lower_lft_response`)."""

    @property
    def loop_gain(self) -> control.StateSpace:
        """L = G K."""
        return self.plant * self.controller

    def glued(self) -> dict[str, float]:
        """The values the prose glues.

        Returns
        -------
        dict
            ``lft_gap`` and ``lft_matrix_gap``.
        """
        return {"lft_gap": self.lft_gap, "lft_matrix_gap": self.matrix_gap}


def lft_demo(plant: control.LTI, omega_rad_s: np.ndarray) -> LftDemo:
    """Close P = [[1, -G], [1, -G]] with K = k_i / s, the gain putting the crossover near
    :data:`DEMO_CROSSOVER_RAD_S`, and compare with S = 1 / (1 + G K).

    Parameters
    ----------
    plant : control.LTI
        G, the force plant.
    omega_rad_s : numpy.ndarray
        The grid to compare on, rad/s.

    Returns
    -------
    LftDemo
        The loop and both gaps.
    """
    integral_gain_A_per_N_s = DEMO_CROSSOVER_RAD_S / float(plant.dcgain())
    controller = control.ss(control.tf([integral_gain_A_per_N_s], [1.0, 0.0]))
    g = control.ss(plant)
    generalised_plant = control.ss(g.A, np.hstack([np.zeros((g.nstates, 1)), g.B]),
                                   np.vstack([-g.C, -g.C]), np.array([[1.0, 0.0], [1.0, 0.0]]))
    sensitivity = freq.siso_response(control.feedback(1, g * controller), omega_rad_s)
    closed_by_hand = freq.siso_response(lft.lower_lft(generalised_plant, controller),
                                        omega_rad_s)
    matrix_form = lft.lower_lft_response(freq.frequency_response(generalised_plant, omega_rad_s),
                                         freq.frequency_response(controller, omega_rad_s))[:, 0, 0]
    return LftDemo(g, controller, float(np.max(np.abs(closed_by_hand - sensitivity))),
                   float(np.max(np.abs(matrix_form - sensitivity))))


@dataclass(frozen=True)
class SmallGainScan:
    """A constant real delta in feedback with M = T = L / (1 + L): the small-gain bound
    1 / ||M||_inf (thesis eq. 2.35-2.37) against the closed-loop poles over a scan of delta."""

    deltas: np.ndarray
    """The scanned delta (:data:`DELTA_SCAN`)."""
    largest_real_part: np.ndarray
    """The largest real part of the roots of 1 - delta M(s) = 0 at each delta, rad/s."""
    m_norm: float
    """||M||_inf."""

    @property
    def stable(self) -> np.ndarray:
        """Whether the loop is stable at each delta."""
        return self.largest_real_part < 0

    def glued(self) -> dict[str, float]:
        """The values the prose glues.

        Returns
        -------
        dict
            ``small_gain_bound`` and the stable range, ``real_delta_low`` to ``real_delta_high``.
        """
        stable = self.stable
        return {"small_gain_bound": 1.0 / self.m_norm,
                "real_delta_low": float(self.deltas[stable].min()),
                "real_delta_high": float(self.deltas[stable].max())}


def small_gain_scan(loop_gain: control.LTI) -> SmallGainScan:
    """The poles of 1 - delta T(s) = 0 for every delta of :data:`DELTA_SCAN`, T = L / (1 + L):
    the roots of den(T) - delta num(T).

    Parameters
    ----------
    loop_gain : control.LTI
        L, the SISO loop gain.

    Returns
    -------
    SmallGainScan
        The scan and ||T||_inf.
    """
    complementary = control.feedback(loop_gain, 1)
    deltas = np.linspace(*DELTA_SCAN)
    numerator, denominator = (np.asarray(v, dtype=float).ravel()
                              for v in control.tfdata(control.tf(complementary)))
    numerator = np.pad(numerator, (denominator.size - numerator.size, 0))
    largest_real_part = np.array([np.roots(denominator - d * numerator).real.max()
                                  for d in deltas])
    return SmallGainScan(deltas, largest_real_part, float(control.norm(complementary, p="inf")))


def small_gain_figure(scan: SmallGainScan):
    """The largest real part of the poles over delta, with the small-gain guarantee shaded.

    Parameters
    ----------
    scan : SmallGainScan
        :func:`small_gain_scan`.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    deltas, stable = scan.deltas, scan.stable
    figure, axis = plots.time_plot(deltas, {"largest real part of the poles":
                                            scan.largest_real_part},
                                   title="Small gain is sufficient, not necessary",
                                   ylabel="max Re(pole) (rad/s)")
    axis.set_xlabel("Real perturbation delta (-)")
    axis.set_xlim(max(deltas.min(), 2 * deltas[stable].min() - 1), deltas.max())
    axis.axvspan(-1 / scan.m_norm, 1 / scan.m_norm, color="C2", alpha=0.2,
                 label="small-gain guarantee")
    axis.axhline(0.0, color="k", linewidth=0.8)
    axis.legend()
    return figure


@dataclass(frozen=True)
class MarginsDemo:
    """The gain, phase and modulus margins of L = P K (thesis eq. 2.40-2.41), by
    :func:`fes.lti.loop.stability_margins` on a grid and by python-control's solver."""

    omega_rad_s: np.ndarray
    """The grid, 0.1 to 1e4 rad/s."""
    loop_response: np.ndarray
    """L(j omega) on the grid."""
    ours: loop.Margins
    """fes.loop's margins on the grid."""
    control_gain_margin: float
    """python-control's gain margin, a factor."""
    control_phase_margin_deg: float
    """python-control's phase margin."""
    control_phase_crossover_rad_s: float
    """python-control's phase crossover."""
    control_gain_crossover_rad_s: float
    """python-control's gain crossover."""
    peak_sensitivity: float
    """M_s = max |1 / (1 + L)| on the grid."""
    scan_sees_the_margin: bool
    """Whether the delta scan reaches delta = 1 - GM, where the loop fails."""

    @property
    def gm_floor_dB(self) -> float:
        """The gain margin M_s guarantees, M_s / (M_s - 1), in dB."""
        return 20 * np.log10(self.peak_sensitivity / (self.peak_sensitivity - 1))

    @property
    def pm_floor_deg(self) -> float:
        """The phase margin M_s guarantees, 2 arcsin(1 / (2 M_s)), in deg."""
        return np.degrees(2 * np.arcsin(min(1.0, 1 / (2 * self.peak_sensitivity))))

    @property
    def bounds_apply(self) -> bool:
        """Whether the bounds from M_s apply: M_s > 1 and a gain margin above 1."""
        return self.peak_sensitivity > 1 and self.ours.gain_margin > 1

    def table(self) -> pd.DataFrame:
        """Both computations side by side.

        Returns
        -------
        pandas.DataFrame
            Gain margin (dB), phase crossover, phase margin and gain crossover, by method.
        """
        ours = self.ours
        return pd.DataFrame({
            "fes.loop (grid)": [ours.gain_margin_dB, ours.phase_crossover_rad_s,
                                ours.phase_margin_deg, ours.gain_crossover_rad_s],
            "python-control": [20 * np.log10(self.control_gain_margin),
                               self.control_phase_crossover_rad_s, self.control_phase_margin_deg,
                               self.control_gain_crossover_rad_s],
        }, index=["gain margin (dB)", "phase crossover (rad/s)", "phase margin (deg)",
                  "gain crossover (rad/s)"])

    def ms_sentence(self) -> str:
        """What M_s guarantees, or why its bounds do not apply on this rig.

        Returns
        -------
        str
            A sentence for the prose.
        """
        if self.bounds_apply:
            return (f"That alone guarantees at least {self.gm_floor_dB:.1f} dB and "
                    f"{self.pm_floor_deg:.1f} deg of margin; the actual margins are larger, as "
                    "they must be.")
        return ("On this rig the loop crosses the negative real axis left of -1, so the gain "
                "margin is below 0 dB and the bounds from Ms do not apply.")

    def glued(self) -> dict[str, object]:
        """The values the prose glues.

        Returns
        -------
        dict
            M_s and its sentence, the margins, and 1 - GM with where the scan sees it.
        """
        return {"demo_ms": self.peak_sensitivity, "ms_sentence": self.ms_sentence(),
                "demo_gm_dB": self.ours.gain_margin_dB, "gm_as_delta": 1 - self.ours.gain_margin,
                "gm_scan_sentence": "the lower end of the scan" if self.scan_sees_the_margin
                else "beyond the scan's lower end",
                "demo_pm_deg": self.ours.phase_margin_deg}


def margins_demo(loop_gain: control.LTI, scan: SmallGainScan) -> MarginsDemo:
    """The margins of the integral force loop on a 20000-point grid and by python-control, its
    peak sensitivity, and whether the delta scan of section 2.10 reaches 1 - GM.

    Parameters
    ----------
    loop_gain : control.LTI
        L = P K.
    scan : SmallGainScan
        The scan of section 2.10 (:func:`small_gain_scan`).

    Returns
    -------
    MarginsDemo
        Both computations and M_s.
    """
    omega = freq.frequency_grid(0.1, 1e4, 20000)
    response = freq.siso_response(loop_gain, omega)
    ours = loop.stability_margins(omega, response)
    gm, pm, _, w_pc, w_gc, _ = control.stability_margins(loop_gain)
    return MarginsDemo(omega, response, ours, gm, pm, w_pc, w_gc,
                       float(np.max(1.0 / np.abs(1.0 + response))),
                       bool(scan.deltas.min() < 1 - ours.gain_margin))


def loop_bode_figure(demo: MarginsDemo):
    """The Bode plot of L with the gain margin at the phase crossover and the phase margin at
    the gain crossover.

    Parameters
    ----------
    demo : MarginsDemo
        :func:`margins_demo`.

    Returns
    -------
    matplotlib.figure.Figure
        Magnitude and phase.
    """
    ours = demo.ours
    figure, (magnitude_axis, phase_axis) = plots.bode(
        demo.omega_rad_s, {"L = P K": demo.loop_response},
        title="Loop gain of an integral force controller")
    magnitude_axis.axhline(0.0, color="k", linewidth=0.8)
    phase_axis.axhline(-180.0, color="k", linewidth=0.8)
    magnitude_axis.vlines(ours.phase_crossover_rad_s, -ours.gain_margin_dB, 0.0, color="C1",
                          linewidth=2.5,
                          label=f"gain margin at {ours.phase_crossover_rad_s:.1f} rad/s")
    phase_axis.vlines(ours.gain_crossover_rad_s, -180.0, -180.0 + ours.phase_margin_deg,
                      color="C2", linewidth=2.5,
                      label=f"phase margin at {ours.gain_crossover_rad_s:.1f} rad/s")
    magnitude_axis.legend()
    phase_axis.legend()
    return figure


def loop_nyquist_figure(demo: MarginsDemo):
    """The Nyquist plot of L with -1/GM and the point where the phase margin is read.

    Parameters
    ----------
    demo : MarginsDemo
        :func:`margins_demo`.

    Returns
    -------
    matplotlib.figure.Figure
        The Nyquist plot.
    """
    figure, axis = plots.nyquist({"L(jw), w > 0": demo.loop_response},
                                 title="Nyquist plot of the loop gain", limits=2.0)
    axis.plot(-1 / demo.ours.gain_margin, 0, "s", color="C1", label="-1/GM")
    pm_point = np.exp(1j * np.radians(-180 + demo.ours.phase_margin_deg))
    axis.plot(pm_point.real, pm_point.imag, "D", color="C2", label="PM point")
    axis.legend(loc="lower left")
    return figure


def check_demonstrations(check: Checks, svd: SvdDemo, hinf: HinfDemo, lft_result: LftDemo,
                         scan: SmallGainScan, margins: MarginsDemo) -> None:
    """The demonstrations agree with their independent computations, and the small-gain
    theorem and the modulus margin hold as the page states them.

    Parameters
    ----------
    check : Checks
        The cell's checks, to add to.
    svd : SvdDemo
        :func:`svd_demo`.
    hinf : HinfDemo
        :func:`hinf_demo`.
    lft_result : LftDemo
        :func:`lft_demo`.
    scan : SmallGainScan
        :func:`small_gain_scan`.
    margins : MarginsDemo
        :func:`margins_demo`.
    """
    ours = margins.ours
    check.that(hinf.relative_gap < NORM_AGREEMENT,
               "the sweep's H-infinity norm agrees with python-control's to 0.1 %")
    check.that(lft_result.lft_gap < EXACT_TOLERANCE and lft_result.matrix_gap < EXACT_TOLERANCE,
               "both lower LFTs equal the sensitivity of python-control's feedback, to rounding")
    check.that(abs(ours.gain_margin_dB - 20 * np.log10(margins.control_gain_margin))
               < MARGIN_AGREEMENT_DB,
               "fes.loop's gain margin agrees with python-control's to 0.01 dB")
    check.that(abs(ours.phase_margin_deg - margins.control_phase_margin_deg)
               < MARGIN_AGREEMENT_DEG,
               "fes.loop's phase margin agrees with python-control's to 0.01 deg")
    check.that(abs(ours.gain_crossover_rad_s - margins.control_gain_crossover_rad_s)
               / margins.control_gain_crossover_rad_s < CROSSOVER_AGREEMENT,
               "fes.loop's gain crossover agrees with python-control's to 0.1 %")
    check.that(svd.singular_values[0] >= svd.best_random_gain
               and abs(svd.gain_of_v1 - svd.singular_values[0]) < SVD_TOLERANCE,
               "no random direction beats sigma_1, and v_1 reaches it exactly")
    check.that(elements_without_inverse(PRIME_MODULUS) == []
               and tuple(elements_without_inverse(COMPOSITE_MODULUS)) == COMPOSITE_WITHOUT_INVERSE,
               "every non-zero residue modulo 7 has an inverse, and modulo 6 exactly 2, 3 and 4 "
               "have none")
    # At the boundary itself the loop may be marginal, as an integrating plant's T of peak 1 at
    # DC is: only the deltas strictly inside are checked.
    check.that(bool(np.all(scan.stable[np.abs(scan.deltas) < 1.0 / scan.m_norm])),
               "every scanned delta with |delta| < 1 / ||T||_inf keeps the loop stable (small gain)")
    if margins.scan_sees_the_margin:
        check.that(abs((1 - scan.deltas[scan.stable].min()) - ours.gain_margin)
                   < SCAN_GM_TOLERANCE,
                   "the scan's lower end of stability is delta = 1 - GM")
    if margins.bounds_apply:
        check.that(ours.gain_margin_dB >= margins.gm_floor_dB,
                   "the gain margin is at least the one M_s guarantees")
