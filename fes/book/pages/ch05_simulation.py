"""What ``book/ch05_simulation.ipynb`` computes: the scenarios of thesis section 5.1 read off the
simulation stage (:func:`fes.pipeline.simulations`), their figures, tables, glued numbers and the
page's hidden checks.

The exercises' answers stay in the notebook; nothing here computes one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from fes import pipeline
from fes.book import notebook, plots, prose
from fes.book.notebook import Checks, claims_table  # noqa: F401 (the notebook calls page.claims_table)
from fes.book.pages.ch04_design import HALF_POWER_DB, PLATEAU_BAND_Hz
from fes.design import feedforward
from fes.folder import choices
from fes.folder.data import DataFolder
from fes.ledger import claims
from fes.lti import freq, loop
from fes.sim import scenarios, simulate

STEP_PREDICTION_TOLERANCE = 0.05
"""Relative agreement between the simulated steady-state error and 1000 |S(0)|: the simulated
loop is sampled and reduced, the prediction continuous, so a few per cent apart is the same
number."""

LIMIT_SLACK = 1e-9
"""Rounding allowed above a command limit (N per sample, m/s): the limits are applied exactly, so
only the floating-point error of the differences may exceed them."""

SINE_MOVE_ERROR_BOUND_N = 150.0
"""The bound of our own requirement row: the largest force error under the 1 Hz sinusoidal move
(N), not a claim of the thesis."""

BANDWIDTH_ROOM = 0.05
"""An amplitude ratio within this fraction of 1/sqrt(2) meets or misses it "with little to
spare"."""


RECORD_DRAWS = 200
"""Records drawn per length for the mean band of the thesis's Gaussian."""

THESIS_MOVES_MM = (5.0, 10.0)
"""The two position moves of thesis section 5.1 (mm), which :func:`fes.scenarios.simulations` runs
and the sweep :data:`fes.scenarios.SWEPT_MOVES_MM` contains."""

PLOT_LEAD_IN_S = 0.05
"""How long before the position move the plots of the move begin (s): the force has settled."""

STEP_LEAD_IN_S = 0.02
"""How long before the force step its plot begins (s)."""

STEP_PLOT_S = 0.2
"""How long after the force step its plot runs (s): the rate-limited ramp and the settling."""

POSITION_PLOT_S = 0.4
"""How long after the move starts the position part's plot runs (s): the move and its stop."""

DEVIATION_PLOT_S = 0.6
"""How long after the move starts the force-error plots run (s): both pulses and the recovery."""

LEAD_ROWS = {"none": "none",
             "thesis": "thesis's constant (thesis eq. 4.45)",
             "ours": "mean |Fs| above the bandwidth (ours)",
             "corrected": "the same, times l_p / l"}
"""The rows of :func:`lead_table`, by short name."""

LEAD_DEVIATION = f"largest deviation, {THESIS_MOVES_MM[0]:g} mm (N)"
"""The deviation column of :func:`lead_table`."""

REQUIREMENT_SCENARIOS = (
    ("req.force_at_speed",
     "1000 N held while the screw runs at the largest speed over its stroke"),
    ("req.tracking_error", "the step disturbances: the 5 mm and 10 mm moves, largest deviation"),
    ("req.bandwidth", "sine sweep of 100 N on 1000 N, amplitude fitted"),
    ("req.steady_state_error", "mean error before the position move"),
)
"""Each requirement claim of section 3.1.2 with the scenario that tests it."""


def _window(time_s: np.ndarray, start_s: float, end_s: float) -> np.ndarray:
    """The samples strictly between ``start_s`` and ``end_s``."""
    return (time_s > start_s) & (time_s < end_s)


def setup_values(rig: DataFolder, result: scenarios.Simulations) -> dict[str, float]:
    """The numbers the page's opening glues: how long the scenarios took and the sample rate.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    result : scenarios.Simulations
        Its simulations (:func:`fes.pipeline.simulations`), computed or read first.

    Returns
    -------
    dict
        ``simulation_seconds`` (s, when the stage was computed) and ``sample_rate_Hz``.
    """
    return {"simulation_seconds": pipeline.compute_seconds(
                rig, "simulations", samples=scenarios.MONTE_CARLO_SAMPLES,
                seed=scenarios.MONTE_CARLO_SEED),
            "sample_rate_Hz": rig.constants.sample_rate_Hz}


def plot_references(result: scenarios.Simulations):
    """The force and position references of the scenarios (the set-up of thesis Figure 5.1).

    Parameters
    ----------
    result : scenarios.Simulations
        The simulations.

    Returns
    -------
    matplotlib.figure.Figure
        Force command before and after shaping; position target and shaped commands, 5 and 10 mm.
    """
    refs = result.references_5mm
    t = refs.time_s
    figure, (force_axis, position_axis) = plt.subplots(2, 1, figsize=(7.0, 5.4), sharex=True)
    force_axis.plot(t, refs.force_command_N, label="force command")
    force_axis.plot(t, refs.force_ref_N, label="after rate limit and prefilter")
    force_axis.set_ylabel("Force (N)")
    force_axis.set_title("References")
    force_axis.legend()
    position_axis.plot(t, 1e3 * refs.position_target_m,
                       label=f"position target, {THESIS_MOVES_MM[0]:g} mm")
    position_axis.plot(t, 1e3 * refs.position_ref_m, label="shaped position command")
    position_axis.plot(t, 1e3 * result.references_10mm.position_ref_m,
                       label=f"shaped command, {THESIS_MOVES_MM[1]:g} mm")
    position_axis.set_xlabel("Time (s)")
    position_axis.set_ylabel("Position (mm)")
    position_axis.legend()
    return figure


def plot_position_part(result: scenarios.Simulations):
    """Our PD position loop around the 5 mm move: command, position and its current.

    Parameters
    ----------
    result : scenarios.Simulations
        The simulations.

    Returns
    -------
    matplotlib.figure.Figure
        Position command and position (mm), and the position motor's current (A).
    """
    refs, nominal = result.references_5mm, result.runs["nominal"]
    t = refs.time_s
    window = _window(t, scenarios.DISTURBANCE_TIME_S - PLOT_LEAD_IN_S,
                     scenarios.DISTURBANCE_TIME_S + POSITION_PLOT_S)
    figure, (pos_axis, cur_axis) = plt.subplots(2, 1, figsize=(7.0, 5.0), sharex=True)
    pos_axis.plot(t[window], 1e3 * refs.position_ref_m[window], label="position command")
    pos_axis.plot(t[window], 1e3 * nominal.position_m[0][window], "--", label="position")
    pos_axis.set_ylabel("Position (mm)")
    pos_axis.set_title("Position part: our PD")
    pos_axis.legend()
    cur_axis.plot(t[window], nominal.position_current_cmd_A[0][window], label="position current")
    cur_axis.set_xlabel("Time (s)")
    cur_axis.set_ylabel("Current (A)")
    cur_axis.legend()
    return figure


def plot_step(result: scenarios.Simulations):
    """The step response of the force loop, without and with load-cell noise (thesis Figure 5.3).

    Parameters
    ----------
    result : scenarios.Simulations
        The simulations.

    Returns
    -------
    matplotlib.figure.Figure
        Reference and force (N) around the step at :data:`fes.scenarios.STEP_TIME_S`.
    """
    refs, runs = result.references_5mm, result.runs
    t = refs.time_s
    window = _window(t, scenarios.STEP_TIME_S - STEP_LEAD_IN_S, scenarios.STEP_TIME_S + STEP_PLOT_S)
    figure, _ = plots.time_plot(
        t[window], {"reference": refs.force_ref_N[window],
                    "force": runs["nominal"].force_N[0][window],
                    "force, with noise": runs["noise"].force_N[0][window]},
        title="Step response of the force loop", ylabel="Force (N)")
    return figure


@dataclass(frozen=True)
class StepReading:
    """The step of section 5.1 read off the nominal run, with the error the design predicts."""

    metrics: scenarios.StepMetrics
    """The nominal run's step metrics."""
    steady_state_predicted_N: float
    """1000 N |S(0)| of the continuous design (chapter 4): the error without integral action."""
    noise_std_N: float
    """The load cell's noise, standard deviation (N)."""
    ramp_s: float
    """How long the rate-limited command takes to reach 1000 N (s)."""


def step_reading(rig: DataFolder, result: scenarios.Simulations) -> StepReading:
    """The nominal step's metrics and the steady-state error the design predicts,
    ``STEP_N |1 / (1 + L(0))|`` with L = P K of our continuous design.

    Parameters
    ----------
    rig : DataFolder
        The data folder (for its design).
    result : scenarios.Simulations
        Its simulations.

    Returns
    -------
    StepReading
        The metrics, the predicted steady-state error (N), the noise (N) and the ramp's length (s).
    """
    ours = pipeline.designs(rig).ours
    zero = np.array([0.0])
    loop_at_zero = (freq.siso_response(ours.plant, zero)
                    * freq.siso_response(ours.controller, zero))[0]
    setup = result.setup
    return StepReading(result.metrics["nominal"],
                       float(scenarios.STEP_N * abs(1 / (1 + loop_at_zero))),
                       setup.noise_std_N, scenarios.STEP_N / setup.rate_limit_N_per_s)


def step_values(step: StepReading) -> dict[str, float]:
    """The numbers the step's paragraph glues.

    Parameters
    ----------
    step : StepReading
        The step read off the nominal run.

    Returns
    -------
    dict
        Overshoot (%), both settling times (ms), steady-state error and its prediction (N),
        noise (N), the step (N) and the ramp (ms), under the prose's names.
    """
    nominal = step.metrics
    return {"overshoot": nominal.overshoot_pct, "settling_ms": 1e3 * nominal.settling_time_s,
            "settling_final_ms": 1e3 * nominal.settling_time_final_s,
            "steady_state": nominal.steady_state_error_N, "noise_std": step.noise_std_N,
            "step_N": scenarios.STEP_N, "ramp_ms": 1e3 * step.ramp_s,
            "steady_state_predicted": step.steady_state_predicted_N}


def check_step(check: Checks, step: StepReading, is_reference: bool) -> None:
    """On the reference data, the simulated steady-state error is the design's 1000 |S(0)|
    (within :data:`STEP_PREDICTION_TOLERANCE`).

    Parameters
    ----------
    check : Checks
        The cell's checks, added to.
    step : StepReading
        The step read off the nominal run.
    is_reference : bool
        Whether the data folder is the thesis reference.
    """
    if is_reference:
        error = step.metrics.steady_state_error_N
        check.that(abs(error - step.steady_state_predicted_N)
                   < STEP_PREDICTION_TOLERANCE * error,
                   "the simulated steady-state error before the move is the design's "
                   f"1000 |S(0)| to within {100 * STEP_PREDICTION_TOLERANCE:g} %")


def noise_band_N(result: scenarios.Simulations) -> float:
    """Peak to peak of the simulated load-cell noise over the hold
    (:func:`fes.scenarios.noise_band_N`).

    Parameters
    ----------
    result : scenarios.Simulations
        The simulations.

    Returns
    -------
    float
        The band (N) of the run with noise.
    """
    return scenarios.noise_band_N(result.runs["noise"])


def plot_noise_record(result: scenarios.Simulations):
    """The simulated load-cell noise over the hold, with its band and the thesis's (Figure 5.5).

    Parameters
    ----------
    result : scenarios.Simulations
        The simulations.

    Returns
    -------
    matplotlib.figure.Figure
        Measured less true force (N) over the hold, both bands as lines.
    """
    noisy = result.runs["noise"]
    hold = scenarios.hold_window(noisy.time_s)
    noise = noisy.measured_force_N[0][hold] - noisy.force_N[0][hold]
    band = noise_band_N(result)
    thesis_band = claims.claims_by_id()["sim.noise_band"].thesis
    figure, axis = plots.time_plot(
        noisy.time_s[hold], {"load-cell noise (simulated)": noise},
        title="Load-cell noise in simulation", ylabel="Force (N)")
    for level, style, label in ((band / 2, "--", f"peak to peak {band:.1f} N"),
                                (thesis_band / 2, ":", f"the thesis's {thesis_band:.0f} N band")):
        axis.axhline(level, color="0.3", linestyle=style, label=label)
        axis.axhline(-level, color="0.3", linestyle=style)
    axis.legend(fontsize=8)
    return figure


@dataclass(frozen=True)
class BandByRecord:
    """The mean band of the thesis's Gaussian against the length of the record it is read off."""

    record_s: np.ndarray
    """Record lengths (s) at the rig's sample rate."""
    band_N: np.ndarray
    """Mean peak to peak (N) over :data:`RECORD_DRAWS` records of each length."""
    thesis_band_N: float
    """The band the thesis reads off its load cell (thesis Figure 5.5)."""
    hold_s: float
    """Our hold window's length (s)."""
    reaching_s: float
    """The shortest record whose mean band reaches the thesis's (s); nan if none does."""


def band_by_record(result: scenarios.Simulations) -> BandByRecord:
    """How long a record of the thesis's Gaussian must be to span the thesis's band
    (:func:`fes.scenarios.gaussian_band_N` on record lengths of 10 to 10^4.5 samples).

    Parameters
    ----------
    result : scenarios.Simulations
        The simulations (their noise and sample time).

    Returns
    -------
    BandByRecord
        The mean band by record length, the thesis's band, our hold and the length that reaches it.
    """
    setup = result.setup
    record_lengths = np.unique(np.logspace(1, 4.5, 36).astype(int))
    bands = scenarios.gaussian_band_N(setup.noise_std_N, record_lengths, draws=RECORD_DRAWS)
    sample_rate_Hz = 1.0 / setup.sample_time_s
    thesis_band = claims.claims_by_id()["sim.noise_band"].thesis
    reaching = record_lengths[bands >= thesis_band]
    hold = scenarios.hold_window(result.runs["noise"].time_s)
    return BandByRecord(record_lengths / sample_rate_Hz, bands, thesis_band,
                        hold.sum() / sample_rate_Hz,
                        float(reaching[0] / sample_rate_Hz) if reaching.size else float("nan"))


def plot_band_by_record(bands: BandByRecord):
    """The band of the thesis's Gaussian against the record's length.

    Parameters
    ----------
    bands : BandByRecord
        The bands by record length.

    Returns
    -------
    matplotlib.figure.Figure
        Mean peak to peak (N) against record length (s), with the thesis's band and our hold.
    """
    figure, axis = plt.subplots()
    axis.semilogx(bands.record_s, bands.band_N,
                  label=f"mean peak to peak ({RECORD_DRAWS} records each)")
    axis.axhline(bands.thesis_band_N, color="0.3", linestyle=":",
                 label=f"the thesis's {bands.thesis_band_N:.0f} N band")
    axis.axvline(bands.hold_s, color="C1", linestyle="--", label="our hold window")
    axis.set_xlabel("Record length (s)")
    axis.set_ylabel("Peak to peak (N)")
    axis.set_title("The band of the thesis's Gaussian grows with the record")
    axis.legend(fontsize=8)
    return figure


def plot_disturbance(result: scenarios.Simulations):
    """The force error after the 5 mm and 10 mm moves, without and with the feedforward
    (thesis Figures 5.4-5.7).

    Parameters
    ----------
    result : scenarios.Simulations
        The simulations.

    Returns
    -------
    matplotlib.figure.Figure
        Force error (N) against time, one axis per move, with the 20 N band.
    """
    refs, runs, setup = result.references_5mm, result.runs, result.setup
    t = refs.time_s
    window = _window(t, scenarios.DISTURBANCE_TIME_S - PLOT_LEAD_IN_S,
                     scenarios.DISTURBANCE_TIME_S + DEVIATION_PLOT_S)
    figure, (five, ten) = plt.subplots(2, 1, figsize=(7.0, 6.0), sharex=True)
    fed_label = ("feedforward, filter Fs" if setup.feedforward_gain is None
                 else f"feedforward {setup.feedforward_gain:.3g}")
    for axis, (plain, fed, reference, label) in zip(
            (five, ten), (("nominal", "feedforward_5mm", refs, f"{THESIS_MOVES_MM[0]:g} mm"),
                          ("nominal_10mm", "feedforward_10mm", result.references_10mm,
                           f"{THESIS_MOVES_MM[1]:g} mm"))):
        axis.plot(t[window], (runs[plain].force_N[0] - reference.force_ref_N)[window],
                  label="no feedforward")
        axis.plot(t[window], (runs[fed].force_N[0] - reference.force_ref_N)[window],
                  label=fed_label)
        if plain == "nominal":
            axis.plot(t[window], (runs["noise"].force_N[0] - reference.force_ref_N)[window],
                      color="0.5", linewidth=0.8, label="no feedforward, with load-cell noise")
        plots.force_error_axis(axis, scenarios.RECOVERY_THRESHOLD_N, title=f"{label} position move")
    ten.set_xlabel("Time (s)")
    return figure


def disturbance_table(metrics: Mapping[str, scenarios.StepMetrics]) -> pd.DataFrame:
    """Largest deviation and recovery of every run (the table of section 5.1).

    Parameters
    ----------
    metrics : Mapping of str to StepMetrics
        The step metrics by run (``Simulations.metrics``).

    Returns
    -------
    pandas.DataFrame
        One row per run: largest deviation (N) and the time until it dies out (s).
    """
    return pd.DataFrame({name: {"largest deviation (N)": m.disturbance_deviation_N,
                                "dies out after (s)": m.disturbance_recovery_s}
                         for name, m in metrics.items()}).T


def disturbance_values(rig: DataFolder, result: scenarios.Simulations) -> dict[str, Any]:
    """The numbers and phrases of the disturbance paragraph: deviations, the feedforward's
    effect (thesis eq. 4.45 and the filter of eq. 4.44) and the thesis's values.

    Parameters
    ----------
    rig : DataFolder
        The data folder (its design choices).
    result : scenarios.Simulations
        Its simulations.

    Returns
    -------
    dict
        Glue name to number or phrase.
    """
    metrics = result.metrics
    by_id = claims.claims_by_id()
    deviation = {name: m.disturbance_deviation_N for name, m in metrics.items()}
    ff5 = deviation["feedforward_5mm"] / deviation["nominal"]
    ff10 = deviation["feedforward_10mm"] / deviation["nominal_10mm"]
    return {
        "dev5": deviation["nominal"], "rec5": metrics["nominal"].disturbance_recovery_s,
        "ff5_ratio": ff5, "ff10_ratio": ff10,
        "ff5_effect": prose.scaling(ff5), "ff10_effect": prose.scaling(ff10, "it"),
        "fff_compared": prose.compared(deviation["feedforward_filter_5mm"],
                                       deviation["feedforward_5mm"]),
        "ff_used": prose.feedforward_used(pipeline.designs(rig).feedforward_gain,
                                          choices.choice_label(rig.design, "feedforward"),
                                          by_id["ff.constant"].thesis),
        "fff5_ratio": deviation["feedforward_filter_5mm"] / deviation["nominal"],
        "thesis_dev": by_id["sim.disturbance_deviation"].thesis,
        "thesis_rec": by_id["sim.disturbance_recovery"].thesis,
    }


def move_sweep(rig: DataFolder) -> scenarios.MoveSweep:
    """The largest force deviation after each position move of
    :data:`fes.scenarios.SWEPT_MOVES_MM` (the stage :func:`fes.pipeline.move_sweep`).

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    scenarios.MoveSweep
        The moves and their largest deviations.
    """
    return pipeline.move_sweep(rig)


def plot_move_sweep(sweep: scenarios.MoveSweep):
    """The largest deviation against the move.

    Parameters
    ----------
    sweep : scenarios.MoveSweep
        The sweep.

    Returns
    -------
    matplotlib.figure.Figure
        Largest force deviation (N) against the move (mm).
    """
    figure, axis = plt.subplots()
    axis.plot(sweep.moves_mm, sweep.deviation_N, "o-", label="largest deviation, no feedforward")
    axis.set_xlabel("Position move (mm)")
    axis.set_ylabel("Largest force deviation (N)")
    axis.set_title("The deviation does not grow with the move")
    axis.legend()
    axis.grid(True)
    return figure


def move_sweep_values(sweep: scenarios.MoveSweep) -> dict[str, float]:
    """Where the deviation peaks, where it next falls to its least, and the 5 and 10 mm values.

    Parameters
    ----------
    sweep : scenarios.MoveSweep
        The sweep, with moves of 5 and 10 mm among them.

    Returns
    -------
    dict
        ``move_worst_mm``, ``move_best_mm`` (the least after the peak), ``move_dev_5`` and
        ``move_dev_10`` (N).
    """
    moves, deviation = sweep.moves_mm, sweep.deviation_N
    worst = int(np.argmax(deviation))
    return {"move_worst_mm": float(moves[worst]),
            "move_dev_5": float(deviation[np.isclose(moves, THESIS_MOVES_MM[0])][0]),
            "move_dev_10": float(deviation[np.isclose(moves, THESIS_MOVES_MM[1])][0]),
            "move_best_mm": float(moves[np.argmin(deviation[moves > moves[worst]]) + worst + 1])}


def lead_ratio(setup: scenarios.Setup) -> float:
    """The factor l_p / l that thesis eq. 4.44 leaves out (:func:`fes.feedforward.lead_corrected`).

    Parameters
    ----------
    setup : scenarios.Setup
        The sampled loops (both leads).

    Returns
    -------
    float
        l_p / l.
    """
    return feedforward.lead_corrected(1.0, setup.plant.lead_m, setup.position_lead_m)


def lead_table(rig: DataFolder, result: scenarios.Simulations) -> pd.DataFrame:
    """The 5 mm move under four constant feedforward gains: none, the thesis's (eq. 4.45), our
    mean |Fs| above the bandwidth, and the same times l_p / l (section "the two leads").

    Parameters
    ----------
    rig : DataFolder
        The data folder (its designed feedforward).
    result : scenarios.Simulations
        Its simulations (set-up and references).

    Returns
    -------
    pandas.DataFrame
        One row per gain, in that order: the gain and the largest deviation of the 5 mm move (N).
    """
    setup, refs = result.setup, result.references_5mm
    designed_gain = pipeline.designs(rig).feedforward_ours_constant
    candidates = {
        LEAD_ROWS["none"]: 0.0,
        LEAD_ROWS["thesis"]: claims.claims_by_id()["ff.constant"].thesis,
        LEAD_ROWS["ours"]: designed_gain,
        LEAD_ROWS["corrected"]: feedforward.lead_corrected(designed_gain, setup.plant.lead_m,
                                                            setup.position_lead_m),
    }
    rows = {}
    for label, gain in candidates.items():
        fed = scenarios.run(setup, refs, feedforward=gain)
        rows[label] = {"gain": gain, LEAD_DEVIATION: scenarios.step_metrics(
            refs, fed.force_N[0]).disturbance_deviation_N}
    return pd.DataFrame(rows).T


def lead_values(table: pd.DataFrame) -> dict[str, float]:
    """The deviations of our constant without and with the lead factor.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`lead_table`.

    Returns
    -------
    dict
        ``lead_dev_plain`` and ``lead_dev_corrected`` (N).
    """
    return {"lead_dev_plain": table.loc[LEAD_ROWS["ours"], LEAD_DEVIATION],
            "lead_dev_corrected": table.loc[LEAD_ROWS["corrected"], LEAD_DEVIATION]}


def check_lead(check: Checks, table: pd.DataFrame, is_reference: bool) -> None:
    """On the reference data the lead-corrected constant leaves less deviation than our plain
    constant, which leaves less than no feedforward.

    Parameters
    ----------
    check : Checks
        The cell's checks, added to.
    table : pandas.DataFrame
        :func:`lead_table`.
    is_reference : bool
        Whether the data folder is the thesis reference.
    """
    if is_reference:
        deviation = table[LEAD_DEVIATION]
        check.that(deviation[LEAD_ROWS["corrected"]] < deviation[LEAD_ROWS["ours"]]
                   < deviation[LEAD_ROWS["none"]],
                   "the lead-corrected constant leaves a smaller deviation than our plain "
                   "constant, and that one a smaller deviation than no feedforward")


def plot_monte_carlo(result: scenarios.Simulations):
    """The force error and current command over the uncertain plants after the 5 mm move,
    without and with noise (thesis Figures 5.8-5.9).

    Parameters
    ----------
    result : scenarios.Simulations
        The simulations.

    Returns
    -------
    matplotlib.figure.Figure
        Two by two: force error (N) and current command (A), each the batch's envelope and the
        nominal run.
    """
    refs, runs = result.references_5mm, result.runs
    t = refs.time_s
    window = _window(t, scenarios.DISTURBANCE_TIME_S - PLOT_LEAD_IN_S,
                     scenarios.DISTURBANCE_TIME_S + DEVIATION_PLOT_S)
    figure, grid = plt.subplots(2, 2, figsize=(10.5, 6.0), sharex=True)
    for axis, current_axis, name, label in zip(grid[:, 0], grid[:, 1],
                                               ("monte_carlo", "monte_carlo_noise"),
                                               ("without noise", "with noise")):
        current = runs[name].current_cmd_A[:, window]
        current_axis.fill_between(t[window], current.min(axis=0), current.max(axis=0),
                                  color="C1", alpha=0.35,
                                  label=f"{current.shape[0]} uncertain plants")
        current_axis.plot(t[window], runs["nominal"].current_cmd_A[0][window], color="C0",
                          linewidth=1.0, label="nominal")
        current_axis.set_ylabel("Force motor current (A)")
        current_axis.set_title(f"Current command, {label}")
        current_axis.legend(loc="lower right", fontsize=8)
        error = runs[name].force_N[:, window] - refs.force_ref_N[window]
        axis.fill_between(t[window], error.min(axis=0), error.max(axis=0), color="C1",
                          alpha=0.35, label=f"{error.shape[0]} uncertain plants")
        axis.plot(t[window], (runs["nominal"].force_N[0] - refs.force_ref_N)[window], color="C0",
                  linewidth=1.0, label="nominal")
        axis.set_ylabel("Force error (N)")
        axis.set_title(f"Uncertain plants after the 5 mm move, {label}")
        axis.legend(loc="lower right")
    for axis in grid[-1]:
        axis.set_xlabel("Time (s)")
    return figure


def monte_carlo_values(result: scenarios.Simulations) -> dict[str, float]:
    """The Monte Carlo batch in numbers: its size and seed, the unstable sampled loops, the
    largest spectral radius and the worst deviation after the move.

    Parameters
    ----------
    result : scenarios.Simulations
        The simulations.

    Returns
    -------
    dict
        ``mc_samples``, ``mc_seed``, ``mc_unstable``, ``mc_radius`` and ``mc_dev_max`` (N).
    """
    batch = result.runs["monte_carlo"]
    return {"mc_samples": scenarios.MONTE_CARLO_SAMPLES, "mc_seed": scenarios.MONTE_CARLO_SEED,
            "mc_unstable": simulate.unstable_runs(result.monte_carlo_spectral_radius),
            "mc_radius": float(np.max(result.monte_carlo_spectral_radius)),
            "mc_dev_max": simulate.largest_deviation(batch.time_s, batch.force_N,
                                                     batch.force_ref_N,
                                                     scenarios.DISTURBANCE_TIME_S)}


def requirements_table(rig: DataFolder, result: scenarios.Simulations) -> pd.DataFrame:
    """The requirements of section 3.1.2 against the simulations, with our own row for the
    sinusoidal move.

    Parameters
    ----------
    rig : DataFolder
        The data folder (its simulation values).
    result : scenarios.Simulations
        Its simulations.

    Returns
    -------
    pandas.DataFrame
        By requirement: bound, scenario, our value and whether it passes.
    """
    req = result.requirements
    by_id = claims.claims_by_id()
    values = {"req.force_at_speed": req.force_at_max_speed_N,
              "req.tracking_error": pipeline.values(rig, "sim")["req.max_force_error_N"],
              "req.bandwidth": req.bandwidth_100N_Hz,
              "req.steady_state_error": req.steady_state_error_N}
    rows = []
    for claim_id, scenario in REQUIREMENT_SCENARIOS:
        claim, value = by_id[claim_id], values[claim_id]
        rows.append({"requirement": claim.quantity,
                     "bound": f"{claim.relation} {claim.printed} {claim.unit}",
                     "scenario": scenario, "ours": f"{value:.4g} {claim.unit}",
                     "pass": claim.agrees(value)})
    rows.append({"requirement": "force error under a 1 Hz sinusoidal move (ours, not a claim)",
                 "bound": f"<= {SINE_MOVE_ERROR_BOUND_N:g} N",
                 "scenario": "peak speed the largest speed, feedforward on",
                 "ours": f"{req.max_force_error_N:.4g} N",
                 "pass": req.max_force_error_N <= SINE_MOVE_ERROR_BOUND_N})
    return pd.DataFrame(rows).set_index("requirement")


def speed_note(requirement_results: list) -> str:
    """The sentence added to the requirements' summary when the force at full speed is not met
    with room to spare; empty otherwise.

    Parameters
    ----------
    requirement_results : list of RequirementResult
        :func:`fes.pipeline.requirement_results`.

    Returns
    -------
    str
        The sentence, with a leading space, or ``""``.
    """
    speed = next(r for r in requirement_results if r.requirement.key == "force_at_max_speed_N")
    if prose.requirement_verdict(speed) == "met with room to spare":
        return ""
    return (" At full speed the surplus force of the moving screw pulls the held force "
            + ("below" if not speed.met else "toward") + " its bound, even with the feedforward.")


def plot_bandwidth(rig: DataFolder, result: scenarios.Simulations):
    """The swept amplitude ratio at 100 N, with its first 1/sqrt(2) crossing and the ratio at
    the required bandwidth.

    Parameters
    ----------
    rig : DataFolder
        The data folder (its bandwidth requirement).
    result : scenarios.Simulations
        Its simulations.

    Returns
    -------
    matplotlib.figure.Figure
        Amplitude ratio against frequency (Hz).
    """
    req = result.requirements
    required_Hz = rig.requirements.bandwidth.bound
    figure, axis = plt.subplots()
    axis.semilogx(req.sweep_frequency_Hz, req.sweep_amplitude_ratio, "o-",
                  label="simulated, sine fit")
    axis.axhline(1 / np.sqrt(2), color="k", linestyle=":", label="1/sqrt(2)")
    axis.axvline(req.bandwidth_100N_Hz, color="C1", linestyle="--",
                 label="first crossing of 1/sqrt(2) (the table's reading)")
    axis.plot([required_Hz], [req.amplitude_ratio_at(required_Hz)], "s", color="C2",
              label=f"at the required {required_Hz:g} Hz")
    axis.set_xlabel("Frequency (Hz)")
    axis.set_ylabel("Amplitude ratio (-)")
    axis.set_title("Bandwidth at 100 N")
    axis.legend()
    return figure


def bandwidth_values(rig: DataFolder, result: scenarios.Simulations) -> dict[str, Any]:
    """The bandwidth paragraph's numbers and words: the ratio at the required frequency, the
    first crossing, the requirements' summary (:func:`fes.prose.requirements_summary`), our
    omega_B of S, and the designed |FT| over chapter 4's plateau band
    (:data:`fes.book.pages.ch04_design.PLATEAU_BAND_Hz`).

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    result : scenarios.Simulations
        Its simulations.

    Returns
    -------
    dict
        Glue name to number or phrase.
    """
    req = result.requirements
    required_Hz = rig.requirements.bandwidth.bound
    ratio = req.amplitude_ratio_at(required_Hz)
    line = 1 / np.sqrt(2)
    ours = pipeline.designs(rig).ours
    omega = freq.frequency_grid(1e-1, 1e4, 4000)
    loop_w = freq.siso_response(ours.plant, omega) * freq.siso_response(ours.controller, omega)
    tracking_dB = freq.magnitude_dB(freq.siso_response(ours.weights.prefilter, omega)
                                    * loop_w / (1 + loop_w))
    low_Hz, high_Hz = PLATEAU_BAND_Hz
    plateau = (omega >= 2 * np.pi * low_Hz) & (omega <= 2 * np.pi * high_Hz)
    low_dB, high_dB = float(tracking_dB[plateau].min()), float(tracking_dB[plateau].max())
    return {
        "bw_required_Hz": required_Hz, "bw_ratio_at_required": ratio,
        "bw_ratio_at_required_dB": float(20 * np.log10(ratio)),
        "bw_ratio_verdict": "meets" if ratio >= line else "misses",
        "bw_ratio_room": ("with little to spare" if abs(ratio * np.sqrt(2) - 1) < BANDWIDTH_ROOM
                          else "clearly"),
        "bw_first_crossing_Hz": req.bandwidth_100N_Hz,
        "requirement_verdicts": prose.requirements_summary(pipeline.requirement_results(rig),
                                                           ratio),
        "bw_omega_b_Hz": loop.bandwidths(omega, loop_w, np.ones_like(omega)).sensitivity_Hz,
        "bw_plateau_low_dB": low_dB, "bw_plateau_high_dB": high_dB,
        "bw_plateau_words": ("a plateau across the −3 dB line"
                             if low_dB <= HALF_POWER_DB <= high_dB
                             else "clear of the −3 dB line"),
    }


def claim_ids(prefixes: tuple[str, ...] = ("sim.", "req.")) -> list[str]:
    """The claims of a section, by the start of their ids.

    Parameters
    ----------
    prefixes : tuple of str, optional
        The ids' starts (default: this section's, the simulations' and the requirements').

    Returns
    -------
    list of str
        The claim ids, in the registry's order.
    """
    return notebook.claim_ids(prefixes)


def check_claims(check: Checks, ledger: claims.Ledger, result: scenarios.Simulations) -> None:
    """This section's claims against the registry, and the shaped references within their
    limits: the force reference's rate and the position command's speed.

    Parameters
    ----------
    check : Checks
        The cell's checks, added to.
    ledger : claims.Ledger
        The ledger of the ``sim`` values.
    result : scenarios.Simulations
        The simulations.
    """
    check.claims(ledger, claim_ids())
    refs, setup = result.references_5mm, result.setup
    check.that(np.max(np.abs(np.diff(refs.force_ref_N)))
               <= setup.rate_limit_N_per_s * setup.sample_time_s + LIMIT_SLACK,
               "the force reference changes by no more than the rate limit allows per sample")
    check.that(np.max(np.abs(np.diff(refs.position_ref_m))) / setup.sample_time_s
               <= setup.speed_limit_m_per_s + LIMIT_SLACK,
               "the shaped position command stays within the speed limit")
