"""What the page ``book/ch03_identification.ipynb`` computes: the identification of section 3.3,
from the logs' origin and the choice of input to the output-error fit of Kp and Tp1 (thesis
eq. 3.23), its scores (VAF, thesis eq. 3.25), residual tests, the non-parametric check and J and B
(thesis eq. 3.26), and the synthetic-truth study of a wandering load torque.

Every function reads the data folder's identification (:func:`fes.pipeline.identification`) or
its logs through :mod:`fes.folder.data`, which has already put a lab's columns and units into the
book's (``current_cmd_A``, ``motor_angle_rad``); a folder without validation records or without
any identification logs gets the page's own words for that.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from fes.book.notebook import Checks, claims_table, glue_all  # noqa: F401 (the notebook calls page.glue_all)
from fes.folder.data import DataFolder
from fes.folder.reading import Log
from fes.lti import freq, signals
from fes.modelling import ident, model
from fes.modelling.ident import (  # noqa: F401 (the notebook calls page.output_error_cost_grid)
    COST_GRID_POINTS, CostGrid, output_error_cost_grid, vaf_as_fit_pct)

CANDIDATE_SAMPLES = 1000
"""Length of the candidate inputs of thesis section 3.3.2 (one second at the thesis's 1 kHz)."""

RBS_BAND_OF_NYQUIST = 0.1
"""The candidate RBS's band, as a fraction of the Nyquist frequency (50 Hz at 1 kHz)."""

CANDIDATE_SEED = 11
"""Seed of the candidate inputs' white noise and random binary sequence."""

SPECTRUM_FLOOR = 1e-6
"""Added to the candidates' amplitude spectra so that a zero (the step's, the sine's) has a log."""

COST_MINIMUM_NEAR_FIT = 0.03
"""The single record's cost minimum lies within 3 % of the joint fit's gain: the joint fit also
uses the second record, and the grid's step in Kp is 0.5 %."""

ZOOM_WINDOW_S = (3.0, 3.4)
"""The stretch of the first record that the middle panel of the measured-simulated figure shows."""

VAF_GRID_PCT = np.linspace(50, 99.99, 400)
"""The VAF values of the VAF-fit curve."""

MAX_LAG = 60
"""The largest lag of the residual tests, in samples."""

RESIDUAL_BAND_LEVEL = 0.99
"""The confidence level of the residual tests' band, +-2.58 / sqrt(N)."""

COHERENCE_TRUSTED = 0.9
"""Coherence above which the Welch estimate is drawn: below it the estimate is noise, and its
unwrapped phase would swing over hundreds of degrees."""

FRF_BAND_HZ = (1.0, 50.0)
"""The band (exclusive) in which the prose compares the Welch estimate with the model."""

WANDERING_SEED = 1
"""The reference recipe's seed: the wandering-load study remakes its estimation records."""

WANDERING_RMS_NM = (0.0, 0.01, 0.02, 0.03)
"""The load torques' rms values of the wandering-load study, N m."""

BENCH_LIKE_VAF_PCT = 98.0
"""A first-record VAF below this is near the bench's (the thesis's 97.3 %)."""

BENCH_VAF_FLOOR_PCT = 95.0
"""The load torque that brings the first record near the bench's VAF leaves it above this: near,
not far below."""

SPOILED_GAIN = 0.1
"""At that load torque the linear gain is off the truth by more than 10 %: spoiled."""

SPOILED_SECOND_VAF_PCT = 90.0
"""... and the second record's VAF falls below this, far below the first's."""

FRICTION_NO_HELP = 0.01
"""... and the friction fit's gain stays within 1 % of the truth's value of the linear one's."""

CLEAN_VAF_PCT = 99.9
"""Without a load torque the linear model explains more than this of the first record."""

TRUTH_GAIN_RECOVERED = 0.01
"""On the reference data the joint fit's Kp lies within 1 % of the virtual rig's truth."""

TRUTH_TIME_CONSTANT_RECOVERED = 0.02
"""... and its Tp1 within 2 %: the time constant is the less precisely determined."""

IDENTIFICATION_CLAIMS = ("ident.process_gain", "ident.time_constant", "ident.vaf",
                         "ident.damping", "ident.inertia")
"""The claims of section 3.3."""

BAND_EXERCISE_SEED = 5
"""The virtual rig of the excitation-band exercise."""

BAND_EXERCISE_FRACTIONS = (0.1, 0.02, 0.005)
"""The bands of the excitation-band exercise, as fractions of Nyquist: the thesis's, and two
narrower ones."""


def logs_origin(rig: DataFolder):
    """Where the page's identification logs come from: the virtual rig, a measured rig, or none.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    IPython.display.Markdown
        The paragraph.
    """
    from IPython.display import Markdown

    if rig.synthetic and all(log.synthetic for log in rig.identification):
        reference = rig.is_reference
        origin = (
            "**Where these logs come from.** "
            + ("The thesis's measurements were never published. " if reference else "")
            + "The logs read here are **synthetic**: the virtual rig `fes.rig` made them. It "
            "simulates the decoupled stage with "
            + ("the thesis's identified constants" if reference else "the truth it was given")
            + " as its truth, plus Coulomb friction, a current driver of finite bandwidth, an "
            "encoder that counts whole steps, measurement noise and end stops. Each file's header "
            "gives the command and the seed.")
    elif rig.identification:
        origin = ("**Where these logs come from.** They are the measured logs of this folder's rig "
                  "(not marked synthetic), read through `fes.data` as every folder is.")
    else:
        origin = ("**No identification logs in this folder.** The book uses the nominal process "
                  "model of `rig.toml` instead of an identified one.")
    return Markdown(origin)


def logs_table(rig: DataFolder) -> pd.DataFrame:
    """The identification logs: file, role, samples, duration, whether synthetic, the command.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    pandas.DataFrame
        One row per identification log.
    """
    return pd.DataFrame([
        {"file": log.name, "role": log.role, "samples": log.samples,
         "duration (s)": log.duration_s, "synthetic": log.synthetic,
         "made by": next((c.split(": ", 1)[1] for c in log.comments if c.startswith("command")),
                         "")}
        for log in rig.identification
    ])


def input_candidates(sample_rate_Hz: float,
                     samples: int = CANDIDATE_SAMPLES) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The candidate identification inputs of thesis section 3.3.2, each of unit size.

    Parameters
    ----------
    sample_rate_Hz : float
        The rig's sample rate.
    samples : int, optional
        Their length.

    Returns
    -------
    time_s : numpy.ndarray
        The time base.
    candidates : dict
        Name to signal: an impulse, a step, a 10 Hz sine, white noise and an RBS up to a tenth
        of Nyquist.
    """
    index = np.arange(samples)
    time_s = index / sample_rate_Hz
    return time_s, {
        "impulse": np.where(index == 100, 1.0, 0.0),
        "step": np.where(index >= 100, 1.0, 0.0),
        "sine, 10 Hz": np.sin(2 * np.pi * 10 * time_s),
        "white noise": signals.white_noise(samples, 0.5, rng=CANDIDATE_SEED),
        f"RBS, 0-{RBS_BAND_OF_NYQUIST * sample_rate_Hz / 2:g} Hz": signals.random_binary_sequence(
            samples, (0.0, RBS_BAND_OF_NYQUIST), (-1.0, 1.0),
            rng=CANDIDATE_SEED),
    }


def input_candidates_figure(sample_rate_Hz: float):
    """Each candidate input (:func:`input_candidates`) beside its amplitude spectrum.

    Parameters
    ----------
    sample_rate_Hz : float
        The rig's sample rate.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, one row per candidate.
    """
    import matplotlib.pyplot as plt

    time_s, candidates = input_candidates(sample_rate_Hz)
    figure, axes = plt.subplots(len(candidates), 2, figsize=(9.0, 9.0), sharex="col")
    for row, (label, signal) in enumerate(candidates.items()):
        frequency, amplitude = signals.amplitude_spectrum(signal, sample_rate_Hz)
        axes[row, 0].plot(time_s, signal, color=f"C{row}")
        axes[row, 0].set_ylabel(f"{label}\n(-)")
        axes[row, 1].semilogy(frequency[1:], amplitude[1:] + SPECTRUM_FLOOR, color=f"C{row}")
        axes[row, 1].set_ylabel("amplitude (-)")
        axes[row, 1].set_ylim(1e-5, 2.0)
    axes[0, 0].set_title("Signal")
    axes[0, 1].set_title("Amplitude spectrum")
    axes[-1, 0].set_xlabel("Time (s)")
    axes[-1, 1].set_xlabel("Frequency (Hz)")
    return figure


@dataclass(frozen=True)
class CommandSpectrum:
    """The current command of one record and its amplitude spectrum, with the frequencies below
    which half and nine tenths of its power lie."""

    time_s: np.ndarray
    current_cmd_A: np.ndarray
    frequency_Hz: np.ndarray
    amplitude_A: np.ndarray
    half_power_Hz: float
    ninety_power_Hz: float

    @property
    def glued(self) -> dict[str, float]:
        """The numbers the prose pastes, by glue name."""
        return {"half_power_Hz": self.half_power_Hz, "ninety_power_Hz": self.ninety_power_Hz,
                "rbs_levels": float(np.max(np.abs(self.current_cmd_A))),
                "rbs_switches": signals.switching_count(self.current_cmd_A)}


def command_spectrum(record: Log, sample_rate_Hz: float) -> CommandSpectrum:
    """The amplitude spectrum of a record's current command and its power quantiles.

    Parameters
    ----------
    record : Log
        An identification record.
    sample_rate_Hz : float
        The rig's sample rate.

    Returns
    -------
    CommandSpectrum
        The command, its spectrum, and the 50 % and 90 % power frequencies.
    """
    frequency, amplitude = signals.amplitude_spectrum(record["current_cmd_A"], sample_rate_Hz)
    cumulative_power = np.cumsum(amplitude**2) / np.sum(amplitude**2)
    return CommandSpectrum(record["time_s"], record["current_cmd_A"], frequency, amplitude,
                           float(frequency[np.searchsorted(cumulative_power, 0.5)]),
                           float(frequency[np.searchsorted(cumulative_power, 0.9)]))


def command_spectrum_figure(spectrum: CommandSpectrum):
    """The first 0.5 s of the RBS command (top) and its amplitude spectrum (bottom).

    Parameters
    ----------
    spectrum : CommandSpectrum
        The command and its spectrum.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    import matplotlib.pyplot as plt

    figure, (top, bottom) = plt.subplots(2, 1, figsize=(7.0, 5.4))
    top.step(spectrum.time_s, spectrum.current_cmd_A, where="post", linewidth=0.8)
    top.set_xlim(0, 0.5)
    top.set_xlabel("Time (s)")
    top.set_ylabel("Current command (A)")
    top.set_title("RBS input, first 0.5 s")
    bottom.semilogx(spectrum.frequency_Hz[1:], spectrum.amplitude_A[1:], linewidth=0.6,
                    label="amplitude spectrum")
    bottom.axvline(spectrum.half_power_Hz, color="k", linestyle="--",
                   label="half of the power below")
    bottom.axvline(spectrum.ninety_power_Hz, color="C1", linestyle="--",
                   label="90 % of the power below")
    bottom.set_xlabel("Frequency (Hz)")
    bottom.set_ylabel("Amplitude (A)")
    bottom.set_title("Its amplitude spectrum")
    bottom.legend()
    return figure


def cost_figure(grid: CostGrid):
    """Contours of log10 of the output-error cost, with the joint fit marked.

    Parameters
    ----------
    grid : CostGrid
        The cost on its grid.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    import matplotlib.pyplot as plt

    figure, axis = plt.subplots(figsize=(6.0, 4.4))
    contours = axis.contour(grid.gains_rad_per_A_s, 1e3 * grid.time_constants_s,
                            np.log10(grid.cost_rad2), levels=20)
    axis.plot(grid.fit_gain_rad_per_A_s, 1e3 * grid.fit_time_constant_s, "k+", markersize=12,
              label="the fit (joint over both records)")
    axis.set_xlabel("Kp (rad/(A s))")
    axis.set_ylabel("Tp1 (ms)")
    axis.set_title("Output-error cost, linear model, record 1 (log10)")
    figure.colorbar(contours, ax=axis, label="log10 cost (rad^2)")
    axis.legend(fontsize=8)
    return figure


def precision_sentence(fit: ident.ProcessModelFit) -> str:
    """Which of Kp and Tp1 the records determine less precisely, by relative standard error.

    Parameters
    ----------
    fit : ProcessModelFit
        A fit.

    Returns
    -------
    str
        The sentence, with the ratio of the two relative standard errors.
    """
    errors = fit.standard_errors
    relative_tp = errors["Tp1"] / fit.process_time_constant_s
    relative_kp = errors["Kp"] / fit.process_gain_rad_per_A_s
    if relative_tp > relative_kp:
        return ("On these records the time constant is the less precisely determined of the two: "
                f"its relative standard error is {relative_tp / relative_kp:.1f} times the gain's "
                "(the table below).")
    return ("On these records the gain is the less precisely determined of the two: its relative "
            f"standard error is {relative_kp / relative_tp:.1f} times the time constant's (the "
            "table below).")


def check_cost_minimum(check: Checks, grid: CostGrid) -> None:
    """Check that the single record's cost has its minimum next to the joint fit.

    Parameters
    ----------
    check : Checks
        The cell's checks, added to.
    grid : CostGrid
        The cost on its grid.
    """
    check.that(abs(grid.best_gain_rad_per_A_s / grid.fit_gain_rad_per_A_s - 1)
               < COST_MINIMUM_NEAR_FIT,
               "the first record's output-error cost has its least value next to the joint fit's "
               "gain")


def estimates_row(fit: ident.ProcessModelFit, label: str,
                  torque_constant_Nm_per_A: float) -> dict[str, object]:
    """One row of the estimates table: Kp and Tp1 with their standard errors and correlation,
    and the friction torque u_c kt.

    Parameters
    ----------
    fit : ProcessModelFit
        A fit.
    label : str
        The row's name.
    torque_constant_Nm_per_A : float
        kt, to turn the friction current into a torque.

    Returns
    -------
    dict
        Column to value.
    """
    errors = fit.standard_errors
    return {"model": label, "Kp (rad/(A s))": fit.process_gain_rad_per_A_s, "se(Kp)": errors["Kp"],
            "Tp1 (s)": fit.process_time_constant_s, "se(Tp1)": errors["Tp1"],
            "corr(Kp, Tp1)": fit.correlation_of("Kp", "Tp1"),
            "friction (N m)": fit.friction_current_A * torque_constant_Nm_per_A}


def estimates_table(result: ident.Identification):
    """The estimates of the joint fits (with friction, linear) and of each record alone.

    Parameters
    ----------
    result : Identification
        The data folder's identification.

    Returns
    -------
    pandas.io.formats.style.Styler
        The table, formatted.
    """
    kt = result.torque_constant_Nm_per_A
    rows = [estimates_row(result.model, "joint, with friction", kt),
            estimates_row(result.linear, "joint, linear (the thesis's)", kt)]
    rows += [estimates_row(single, f"{single.records[0].name.split('/')[-1]} alone, with friction",
                           kt)
             for single in result.per_record]
    return pd.DataFrame(rows).set_index("model").style.format(
        {"se(Tp1)": "{:.1e}", "Tp1 (s)": "{:.5f}", "friction (N m)": "{:.4f}",
         "se(Kp)": "{:.3f}", "Kp (rad/(A s))": "{:.2f}", "corr(Kp, Tp1)": "{:.2f}"})


def scores_table(result: ident.Identification):
    """VAF (thesis eq. 3.25) and NRMSE fit of both joint models on each record, and of the
    model with friction on each validation record.

    Parameters
    ----------
    result : Identification
        The data folder's identification.

    Returns
    -------
    pandas.io.formats.style.Styler
        The table, formatted.
    """
    rows = [{"record": with_friction.name, "role": with_friction.role,
             "VAF %, with friction": with_friction.vaf_pct,
             "fit %, with friction": with_friction.fit_pct,
             "VAF %, linear": linear_only.vaf_pct, "fit %, linear": linear_only.fit_pct}
            for with_friction, linear_only in zip(result.model.records, result.linear.records)]
    rows += [{"record": record.name, "role": record.role,
              "VAF %, with friction": record.vaf_pct, "fit %, with friction": record.fit_pct}
             for record in result.validation]
    scores = pd.DataFrame(rows).set_index("record")
    return scores.style.format("{:.4f}", subset=[c for c in scores.columns if "%" in c],
                               na_rep="")


def estimate_glues(result: ident.Identification, source: str) -> dict[str, object]:
    """The estimates the prose pastes, by glue name: Kp and Tp1 of both joint fits, the linear
    gain's bias, the friction torque, the correlation, the first record's scores, the model's
    source.

    Parameters
    ----------
    result : Identification
        The data folder's identification.
    source : str
        Where the force model comes from (``pipeline.plants(rig).source``).

    Returns
    -------
    dict
        Glue name to value.
    """
    fit, linear = result.model, result.linear
    return {
        "kp": fit.process_gain_rad_per_A_s, "kp_se": fit.standard_errors["Kp"],
        "tp": fit.process_time_constant_s, "tp_se": fit.standard_errors["Tp1"],
        "kp_linear": linear.process_gain_rad_per_A_s,
        "tp_linear": linear.process_time_constant_s,
        "linear_bias_pct": 100 * (linear.process_gain_rad_per_A_s
                                  / fit.process_gain_rad_per_A_s - 1),
        "friction_Nm": result.friction_torque_Nm, "corr_kp_tp": fit.correlation_of("Kp", "Tp1"),
        "vaf_first": fit.records[0].vaf_pct, "fit_first": fit.records[0].fit_pct,
        "source": source,
    }


def measured_simulated_figure(result: ident.Identification):
    """The first estimation record: measured angle and both models' simulations, a zoom on
    :data:`ZOOM_WINDOW_S`, and the residuals.

    Parameters
    ----------
    result : Identification
        The data folder's identification.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, three panels.
    """
    import matplotlib.pyplot as plt

    first, first_linear = result.model.records[0], result.linear.records[0]
    figure, (whole, zoom, residual_axis) = plt.subplots(3, 1, figsize=(7.5, 8.0))
    window = (first.time_s > ZOOM_WINDOW_S[0]) & (first.time_s < ZOOM_WINDOW_S[1])
    for axis, keep in ((whole, slice(None)), (zoom, window)):
        axis.plot(first.time_s[keep], first.measured_angle_rad[keep], label="measured",
                  linewidth=2.0)
        axis.plot(first.time_s[keep], first.simulated_angle_rad[keep], "--",
                  label="model with friction")
        axis.plot(first_linear.time_s[keep], first_linear.simulated_angle_rad[keep], ":",
                  label="linear model")
        axis.set_ylabel("Motor angle (rad)")
        axis.legend()
    whole.set_title(f"{first.name}: measured and simulated")
    residual_axis.plot(first.time_s, first.residual_rad, label="model with friction",
                       linewidth=0.8)
    residual_axis.plot(first.time_s, first_linear.residual_rad, label="linear model",
                       linewidth=0.8)
    residual_axis.set_xlabel("Time (s)")
    residual_axis.set_ylabel("Residual (rad)")
    residual_axis.legend()
    return figure


def thesis_vaf_pct() -> float:
    """The thesis's VAF of its identified model, from the claims registry (``ident.vaf``).

    Returns
    -------
    float
        VAF, %.
    """
    from fes.ledger import claims

    return claims.claims_by_id()["ident.vaf"].thesis


def vaf_fit_figure(result: ident.Identification, thesis_vaf: float):
    """Unexplained variance 100 - VAF against the NRMSE fit, with the thesis's VAF and every
    record's scores.

    Parameters
    ----------
    result : Identification
        The data folder's identification.
    thesis_vaf : float
        The thesis's VAF, %.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    import matplotlib.pyplot as plt

    figure, axis = plt.subplots(figsize=(6.0, 4.2))
    # Unexplained variance, 100 - VAF, on a log axis: the records near 100 % stay apart.
    axis.semilogy(vaf_as_fit_pct(VAF_GRID_PCT), 100 - VAF_GRID_PCT, label="VAF = 1 - (1 - fit)^2")
    axis.semilogy(vaf_as_fit_pct(thesis_vaf), 100 - thesis_vaf, "s", markersize=8,
                  label="the thesis's VAF")
    for record_fit in result.model.records + result.validation:
        axis.semilogy(record_fit.fit_pct, 100 - record_fit.vaf_pct, "o",
                      label=f"{record_fit.name.split('/')[-1]}")
    axis.set_xlabel("NRMSE fit (%)")
    axis.set_ylabel("Unexplained variance, 100 - VAF (%)")
    axis.set_title("Two ways to score the same residual")
    axis.legend(loc="lower right")
    return figure


def wandering_load_study():
    """The reference recipe's estimation records made again with a wandering load torque of each
    of :data:`WANDERING_RMS_NM` (0.5 s correlation), fitted with both models
    (:func:`fes.bench.lab.wandering_load_study`).

    Returns
    -------
    tuple of fes.bench.lab.WanderingLoadFit
        Both fits for each rms.
    """
    from fes.bench import lab, virtual_rig

    return lab.wandering_load_study(virtual_rig.RigRecipe(seed=WANDERING_SEED), WANDERING_RMS_NM)


def wandering_table(studies) -> pd.DataFrame:
    """The wandering-load study: the linear fit's Kp, Tp1 and VAF on each record, and the
    friction fit's Kp, by load torque.

    Parameters
    ----------
    studies : tuple of fes.bench.lab.WanderingLoadFit
        The study (:func:`wandering_load_study`).

    Returns
    -------
    pandas.DataFrame
        One row per load torque rms.
    """
    return pd.DataFrame([
        {"load torque rms (N m)": study.load_torque_rms_Nm,
         "Kp, linear (rad/(A s))": study.linear.process_gain_rad_per_A_s,
         "Tp1, linear (s)": study.linear.process_time_constant_s,
         "VAF % record 1, linear": study.linear.records[0].vaf_pct,
         "VAF % record 2, linear": study.linear.records[1].vaf_pct,
         "Kp, with friction": study.with_friction.process_gain_rad_per_A_s}
        for study in studies
    ]).set_index("load torque rms (N m)")


def bench_like(studies):
    """The first study whose linear model leaves the first record's VAF near the bench's
    (below :data:`BENCH_LIKE_VAF_PCT`), or None.

    Parameters
    ----------
    studies : tuple of fes.bench.lab.WanderingLoadFit
        The study.

    Returns
    -------
    fes.bench.lab.WanderingLoadFit or None
        That study.
    """
    return next((study for study in studies
                 if study.linear.records[0].vaf_pct < BENCH_LIKE_VAF_PCT), None)


def wandering_glues(studies) -> dict[str, float]:
    """The bench-like study's numbers the prose pastes (NaN where no load torque reaches it).

    Parameters
    ----------
    studies : tuple of fes.bench.lab.WanderingLoadFit
        The study.

    Returns
    -------
    dict
        Glue name to value.
    """
    reaching = bench_like(studies)
    if reaching is None:
        return dict.fromkeys(("wander_rms", "wander_vaf", "wander_vaf_2", "wander_kp",
                              "wander_tp"), float("nan"))
    linear = reaching.linear
    return {"wander_rms": reaching.load_torque_rms_Nm, "wander_vaf": linear.records[0].vaf_pct,
            "wander_vaf_2": linear.records[1].vaf_pct,
            "wander_kp": linear.process_gain_rad_per_A_s,
            "wander_tp": linear.process_time_constant_s}


def check_wandering(check: Checks, studies) -> None:
    """Check the lesson of the wandering-load study: the load torque that brings the first record
    near the bench's VAF spoils the estimates (Kp off by more than 10 %, the second record far
    worse), the friction fit cannot help, and without the load the linear model is near perfect.

    Parameters
    ----------
    check : Checks
        The cell's checks, added to.
    studies : tuple of fes.bench.lab.WanderingLoadFit
        The study (:func:`wandering_load_study`).
    """
    from fes.bench import virtual_rig

    truth_gain_rad_per_A_s = virtual_rig.RigRecipe(
        seed=WANDERING_SEED).truth.process_gain_rad_per_A_s
    reaching = bench_like(studies)
    if check.that(reaching is not None,
                  "some wandering load torque of the study brings the first record's VAF near "
                  "the bench's"):
        linear = reaching.linear
        check.that(linear.records[0].vaf_pct > BENCH_VAF_FLOOR_PCT,
                   "the load torque that brings the first record near the bench's VAF leaves it "
                   "near, not far below")
        check.that(abs(linear.process_gain_rad_per_A_s / truth_gain_rad_per_A_s - 1)
                   > SPOILED_GAIN,
                   "that load torque puts the linear model's gain far off the truth")
        check.that(linear.records[1].vaf_pct < SPOILED_SECOND_VAF_PCT,
                   "that load torque leaves the second record's VAF far below the first's")
        check.that(abs(reaching.with_friction.process_gain_rad_per_A_s
                       - linear.process_gain_rad_per_A_s)
                   < FRICTION_NO_HELP * truth_gain_rad_per_A_s,
                   "under that load torque the friction term no longer changes the gain")
    check.that(studies[0].linear.records[0].vaf_pct > CLEAN_VAF_PCT,
               "without a load torque the linear model explains nearly all of the first record")


def validation_glues(result: ident.Identification) -> dict[str, object]:
    """The first validation record's VAF, fit and name (NaN and "(none)" without one).

    Parameters
    ----------
    result : Identification
        The data folder's identification.

    Returns
    -------
    dict
        Glue name to value.
    """
    if not result.validation:
        return {"val_vaf": float("nan"), "val_fit": float("nan"), "val_name": "(none)"}
    first = result.validation[0]
    return {"val_vaf": first.vaf_pct, "val_fit": first.fit_pct, "val_name": first.name}


def validation_figure(result: ident.Identification):
    """The model with friction on the first validation record, or an empty figure saying there
    is none.

    Parameters
    ----------
    result : Identification
        The data folder's identification.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    from fes.book import plots

    if not result.validation:
        import matplotlib.pyplot as plt

        figure, axis = plt.subplots()
        axis.set_title("No validation record in this data folder")
        return figure
    first = result.validation[0]
    figure, _ = plots.time_plot(first.time_s, {"measured": first.measured_angle_rad,
                                               "simulated": first.simulated_angle_rad},
                                title=f"Validation: {first.name}", ylabel="Motor angle (rad)")
    return figure


def residual_tests_figure(result: ident.Identification):
    """The residual autocorrelation and the input-residual cross-correlation of the first
    estimation record, both models, with the :data:`RESIDUAL_BAND_LEVEL` band.

    Parameters
    ----------
    result : Identification
        The data folder's identification.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, two panels.
    """
    import matplotlib.pyplot as plt

    first = result.model.records[0]
    band = ident.confidence_band(first.residual_rad.size, RESIDUAL_BAND_LEVEL)
    figure, (auto_axis, cross_axis) = plt.subplots(2, 1, figsize=(7.0, 5.6))
    for label, record_fit in (("model with friction", first),
                              ("linear model", result.linear.records[0])):
        lags, r = ident.autocorrelation(record_fit.residual_rad, MAX_LAG)
        auto_axis.plot(lags, r, marker=".", label=label)
        lags, c = ident.cross_correlation(record_fit.current_cmd_A, record_fit.residual_rad,
                                          MAX_LAG)
        cross_axis.plot(lags, c, marker=".", label=label)
    for axis in (auto_axis, cross_axis):
        axis.axhspan(-band, band, color="C2", alpha=0.2, label="99 % band")
        axis.legend(loc="upper right")
    auto_axis.set_title("Residual autocorrelation")
    auto_axis.set_xlabel("Lag (samples)")
    auto_axis.set_ylabel("r(tau) / r(0) (-)")
    cross_axis.set_title("Cross-correlation of input and residual")
    cross_axis.set_xlabel("Lag (samples)")
    cross_axis.set_ylabel("normalised (-)")
    return figure


def residual_glues(result: ident.Identification) -> dict[str, float]:
    """The model with friction's residual autocorrelation at one sample on the first record,
    and the band it is read against.

    Parameters
    ----------
    result : Identification
        The data folder's identification.

    Returns
    -------
    dict
        Glue name (``auto_lag1``, ``band``) to value.
    """
    residual = result.model.records[0].residual_rad
    _, r = ident.autocorrelation(residual, MAX_LAG)
    return {"auto_lag1": float(r[1]),
            "band": ident.confidence_band(residual.size, RESIDUAL_BAND_LEVEL)}


@dataclass(frozen=True)
class FrequencyResponseCheck:
    """The Welch H1 estimate of the current-to-angle response on a record beside the fitted model,
    continuous and with a zero-order hold, on the estimate's frequencies."""

    estimate: ident.FrequencyResponseEstimate
    discrete_rad_per_A: np.ndarray
    continuous_rad_per_A: np.ndarray

    @property
    def glued(self) -> dict[str, float]:
        """Within :data:`FRF_BAND_HZ`: the largest gap of the estimate's magnitude to the sampled
        model's, %, and the smallest coherence."""
        frequency = self.estimate.frequency_Hz
        band = (frequency > FRF_BAND_HZ[0]) & (frequency < FRF_BAND_HZ[1])
        gap = np.abs(np.abs(self.estimate.response_rad_per_A[band]
                            / self.discrete_rad_per_A[band]) - 1)
        return {"frf_max_gap_pct": 100 * float(np.max(gap)),
                "coherence_min": float(np.min(self.estimate.coherence[band]))}


def frequency_response_check(record: Log, fit: ident.ProcessModelFit,
                             sample_rate_Hz: float) -> FrequencyResponseCheck:
    """The non-parametric check of section 3.3: a Welch H1 estimate on the velocity
    (:func:`fes.modelling.ident.welch_frequency_response`) against the process model of thesis
    eq. 3.23, continuous and sampled.

    Parameters
    ----------
    record : Log
        The first estimation record.
    fit : ProcessModelFit
        The fit with friction.
    sample_rate_Hz : float
        The rig's sample rate.

    Returns
    -------
    FrequencyResponseCheck
        The estimate and both model responses.
    """
    estimate = ident.welch_frequency_response(record, sample_rate_Hz)
    gain, time_constant_s = fit.process_gain_rad_per_A_s, fit.process_time_constant_s
    discrete = ident.discrete_model_response(gain, time_constant_s, 1.0 / sample_rate_Hz,
                                             estimate.frequency_Hz)
    continuous = freq.siso_response(model.process_model(gain, time_constant_s),
                                    2 * np.pi * estimate.frequency_Hz)
    return FrequencyResponseCheck(estimate, discrete, continuous)


def frequency_response_figure(comparison: FrequencyResponseCheck):
    """Bode plot of the Welch estimate (where its coherence is trusted) and both models, with the
    coherence inset.

    Parameters
    ----------
    comparison : FrequencyResponseCheck
        The estimate and the model responses.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    from fes.book import plots

    estimate = comparison.estimate
    label = f"Welch H1 estimate (coherence >= {COHERENCE_TRUSTED:g})"
    trusted = np.where(estimate.coherence >= COHERENCE_TRUSTED, estimate.response_rad_per_A,
                       np.nan)
    figure, axes = plots.bode(
        2 * np.pi * estimate.frequency_Hz,
        {label: trusted, "model, zero-order hold": comparison.discrete_rad_per_A,
         "model, continuous": comparison.continuous_rad_per_A},
        title="Current to angle: data against model", magnitude_unit="rad/A",
        frequency_unit="Hz",
        styles={label: {"linestyle": "none", "marker": ".", "markersize": 4}})
    coherence_axis = axes[0].inset_axes([0.08, 0.08, 0.35, 0.3])
    coherence_axis.semilogx(estimate.frequency_Hz, estimate.coherence, color="C3")
    coherence_axis.set_ylim(0, 1.05)
    coherence_axis.set_title("coherence (-)", fontsize=8)
    coherence_axis.tick_params(labelsize=7)
    return figure


def identification_claims_table(ledger) -> pd.DataFrame:
    """The ledger's rows of the claims of section 3.3.

    Parameters
    ----------
    ledger : fes.ledger.claims.Ledger
        The compared claims of the model stage.

    Returns
    -------
    pandas.DataFrame
        One row per claim, indexed by claim.
    """
    return claims_table(ledger, IDENTIFICATION_CLAIMS)


def inertia_damping_glues(result: ident.Identification) -> dict[str, float]:
    """J and B of thesis eq. 3.26 with their standard errors, by glue name.

    Parameters
    ----------
    result : Identification
        The data folder's identification.

    Returns
    -------
    dict
        Glue name (``B``, ``B_se``, ``J``, ``J_se``) to value.
    """
    return {"B": result.damping_N_m_s, "B_se": result.damping_se_N_m_s,
            "J": result.inertia_kg_m2, "J_se": result.inertia_se_kg_m2}


def truth_reading(is_reference: bool):
    """How to read J and B: estimates of a planted truth on the reference data, a rig's own
    parameters elsewhere.

    Parameters
    ----------
    is_reference : bool
        Whether the data folder is the reference data.

    Returns
    -------
    IPython.display.Markdown
        The paragraph.
    """
    from IPython.display import Markdown

    return Markdown(
        "On the reference data these are estimates of a truth we planted ourselves, the thesis's "
        "values. Agreement therefore shows that the method recovers what it should, not that the "
        "thesis measured correctly. Where the printed precision is finer than what the synthetic "
        "data allow, the ledger says `differs` and gives the reason." if is_reference else
        "These are your rig's parameters, from your logs and your torque constant (thesis eq. "
        "3.26); the ledger shows the thesis's beside them without comparing.")


def check_identification(check: Checks, ledger, result: ident.Identification,
                         is_reference: bool) -> None:
    """Check that the identification claims have the status the registry expects and that, on
    the reference data, the estimate recovers the virtual rig's truth without warnings.

    Parameters
    ----------
    check : Checks
        The cell's checks, added to.
    ledger : fes.ledger.claims.Ledger
        The compared claims of the model stage.
    result : Identification
        The data folder's identification.
    is_reference : bool
        Whether the data folder is the reference data, made from the virtual rig's truth.
    """
    from fes.bench.virtual_rig import StageTruth

    check.claims(ledger, list(IDENTIFICATION_CLAIMS))
    if not is_reference:
        return
    truth = StageTruth()
    check.that(abs(result.process_gain_rad_per_A_s / truth.process_gain_rad_per_A_s - 1)
               < TRUTH_GAIN_RECOVERED,
               "the joint fit recovers the virtual rig's true gain Kp")
    check.that(abs(result.process_time_constant_s / truth.process_time_constant_s - 1)
               < TRUTH_TIME_CONSTANT_RECOVERED,
               "the joint fit recovers the virtual rig's true time constant Tp1")
    check.that(result.warnings == (), "the identification of the reference data gives no warning")


def band_exercise_glues() -> dict[str, object]:
    """The numbers of the excitation-band exercise's statement: its virtual rig's sample rate,
    the thesis's band and the two narrower ones in Hz.

    Returns
    -------
    dict
        Glue name to value.
    """
    from fes.bench import virtual_rig
    from fes.book import prose

    rate_Hz = virtual_rig.RigRecipe(seed=BAND_EXERCISE_SEED).sample_rate_Hz
    thesis, *narrower = BAND_EXERCISE_FRACTIONS
    return {"band_exercise_rate": rate_Hz,
            "band_exercise_top": prose.nyquist_fraction(rate_Hz, thesis),
            "band_exercise_narrow": " and ".join(f"{fraction * rate_Hz / 2:.3g}"
                                                 for fraction in narrower) + " Hz"}




def vaf_reading(ledger, synthetic: bool) -> str:
    """The paragraph after the VAF figure, chosen from the ledger's ``ident.vaf`` comparison.

    A synthetic rig's linear model explaining more of the variance than the thesis's did of its
    bench is what makes "the virtual rig is cleaner than a real bench" true; the ``differs`` is
    named only when the ledger records one.

    Parameters
    ----------
    ledger : fes.ledger.claims.Ledger
        The data folder's ledger (``pipeline.ledger(rig)``).
    synthetic : bool
        Whether the logs are the virtual rig's (``rig.synthetic``).

    Returns
    -------
    str
        One paragraph of Markdown; empty when the ledger has no value of ``ident.vaf``.
    """
    if not synthetic:
        return ("These are measured logs: what the model leaves unexplained is what your rig has "
                "beyond a linear stage with constant friction (friction that varies with "
                "position, compliance in the couplings, the driver's own dynamics).")
    found = [result for result in ledger.results if result.claim.id == "ident.vaf"]
    if not found or found[0].ours is None or not np.isfinite(found[0].ours):
        return ""
    ours, thesis = float(found[0].ours), thesis_vaf_pct()
    if ours <= thesis:
        return (f"On this synthetic rig the linear model accounts for {ours:.1f} % of the "
                f"variance, no more than the {thesis:.1f} % of the thesis's bench: the virtual "
                "rig's imperfections are as hard for the model as the bench's were.")
    return ("The virtual rig is cleaner than a real bench: its only departures from the model are "
            "a constant friction, a fast driver, the encoder's counts and a little noise. The "
            "thesis's rig evidently had more that the model does not capture, such as friction "
            "that varies with position and temperature or compliance in the couplings"
            + (". That gap is recorded in the ledger as a `differs`."
               if found[0].outcome == "differs" else "."))
