"""What ``book/ch05_experiments.ipynb`` computes: the experiment logs of thesis section 5.2 beside
their simulated twins (:func:`fes.pipeline.experiments`, :func:`fes.pipeline.experiment_twins`),
as figures, tables, sentences and the page's hidden checks.

Every function keeps the page working on a folder with no logs, or with only some of them. The
exercises' answers stay in the notebook; nothing here computes one.
"""

from __future__ import annotations

from typing import Mapping

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from fes import pipeline
from fes.book import plots
from fes.book.notebook import Checks, claims_table  # noqa: F401 (the notebook calls page.claims_table)
from fes.book.pages.ch05_simulation import claim_ids
from fes.folder.data import DataFolder
from fes.ledger import claims
from fes.sim import scenarios, simulate

STEPPED_SCENARIOS = ("step_disturbance_5mm", "step_disturbance_10mm", "feedforward_5mm",
                     "feedforward_10mm", "sine_12Hz")
"""The logs with a force step, in the order the step figure picks the first present."""

MOVES = ("5mm", "10mm")
"""The position moves of the disturbance experiments."""

DISTURBANCE_SCENARIOS = ("step_disturbance_5mm", "step_disturbance_10mm", "feedforward_5mm",
                         "feedforward_10mm")
"""The logs with a position move, in the table's order."""

SAME_FIT = 1e-12
"""How far the stage's sine ratio may lie from the page's own fit of the same log: the same
arithmetic on the same samples, so only rounding."""

SINE_RATIO_CLAIM = "exp.amplitude_ratio_12Hz"
"""The claim of the thesis's "just above 0.707" at 12 Hz (section 5.2), the line the sine's ratio
is read against."""


def moves(logs: Mapping) -> list[str]:
    """The moves with a disturbance log in this folder.

    Parameters
    ----------
    logs : Mapping
        The folder's experiment logs, by scenario.

    Returns
    -------
    list of str
        Those of :data:`MOVES` with a ``step_disturbance_`` log.
    """
    return [move for move in MOVES if f"step_disturbance_{move}" in logs]


def logs_note(rig: DataFolder) -> str:
    """What the logs of this folder are: none, synthetic (the virtual rig) or measured.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    str
        The page's opening note, Markdown.
    """
    logs = rig.experiments
    if not logs:
        return ("**No experiment logs in this folder.** The data folder lists no logs under "
                "`[experiments]`, so there is nothing to read on this page: the simulations of "
                "section 5.1 still run on the rig's identified model, and the claims of this "
                "section read `no data`. `data/README.md` gives the experiments a folder may "
                "list and their protocol.")
    if all(log.synthetic for log in logs.values()):
        return ("**These experiments are synthetic.** "
                + ("The thesis's measurements were not published. " if rig.is_reference else "")
                + "The logs read here come from the **virtual rig** "
                "(`fes.rig.coupled_experiment`): the coupled bench with the identified truth, "
                "plus Coulomb friction on both motors, current drivers of finite bandwidth with "
                "limits, one sample of delay between controller and drivers, load-cell noise and "
                "the position encoder's counts. The controller is ours, designed from the "
                "folder's identification logs. Each log's header gives the command and the "
                "random stream.")
    return ("**These are the measured logs of this folder's rig** (they are not marked "
            "synthetic). Everything below is read from them and from the rig's own design.")


def logs_table(logs: Mapping, timing: Mapping) -> pd.DataFrame | None:
    """Each log with what it commanded, as read off the log itself.

    Parameters
    ----------
    logs : Mapping
        The experiment logs, by scenario.
    timing : Mapping of str to ExperimentTiming
        Their timing (``Experiments.timing``).

    Returns
    -------
    pandas.DataFrame or None
        One row per log; None without logs.
    """
    if not logs:
        return None
    return pd.DataFrame([
        {"experiment": name, "file": log.name, "samples": log.samples,
         "synthetic": log.synthetic, "step at (s)": timing[name].step_time_s,
         "step (N)": timing[name].step_N, "move at (s)": timing[name].move_time_s,
         "move (mm)": timing[name].move_mm, "sine (Hz)": timing[name].sine_frequency_Hz}
        for name, log in logs.items()]).set_index("experiment")


def plot_step(logs: Mapping, timing: Mapping, twins: Mapping[str, simulate.Run]):
    """The step of the first log that has one, beside its twin (thesis Figure 5.11).

    Parameters
    ----------
    logs : Mapping
        The experiment logs, by scenario.
    timing : Mapping of str to ExperimentTiming
        Their timing.
    twins : Mapping of str to Run
        Their twins (:func:`fes.pipeline.experiment_twins`).

    Returns
    -------
    matplotlib.figure.Figure or None
        Reference, logged force and twin (N) around the step; None without a stepped log.
    """
    stepped = next((name for name in STEPPED_SCENARIOS if name in logs), None)
    if stepped is None:
        return None
    log = logs[stepped]
    t = log["time_s"]
    step_time = timing[stepped].step_time_s
    window = (t > step_time - 0.02) & (t < step_time + 0.25)
    figure, _ = plots.time_plot(
        t[window], {"reference": log["force_ref_N"][window],
                    "experiment (logged force)": log["force_N"][window],
                    "twin (simulation of the same references)":
                        twins[stepped].force_N[0][window]},
        title=f"Step response: experiment and simulation ({stepped})", ylabel="Force (N)")
    return figure


def _since_move(log, move_time_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Time since the move (s) and the samples from 0.05 s before it to 0.7 s after."""
    since = log["time_s"] - move_time_s
    return since, (since > -0.05) & (since < 0.7)


def plot_disturbance(logs: Mapping, timing: Mapping, twins: Mapping[str, simulate.Run]):
    """The force error after each move, logged without and with the feedforward, beside the
    twin (thesis Figures 5.12-5.15).

    Parameters
    ----------
    logs : Mapping
        The experiment logs, by scenario.
    timing : Mapping of str to ExperimentTiming
        Their timing.
    twins : Mapping of str to Run
        Their twins.

    Returns
    -------
    matplotlib.figure.Figure or None
        Force error (N) against the time since the move, one axis per move; None without a
        disturbance log.
    """
    shown = moves(logs)
    if not shown:
        return None
    figure, axes = plt.subplots(len(shown), 1, figsize=(7.0, 3.1 * len(shown) + 0.6),
                                sharex=True, squeeze=False)
    for axis, move in zip(axes[:, 0], shown):
        for name, label in ((f"step_disturbance_{move}", "experiment"),
                            (f"feedforward_{move}", "experiment, feedforward")):
            if name not in logs:
                continue
            log = logs[name]
            since, window = _since_move(log, timing[name].move_time_s)
            axis.plot(since[window], (log["force_N"] - log["force_ref_N"])[window], label=label)
        plain_name = f"step_disturbance_{move}"
        plain = logs[plain_name]
        since, window = _since_move(plain, timing[plain_name].move_time_s)
        axis.plot(since[window], (twins[plain_name].force_N[0] - plain["force_ref_N"])[window],
                  "--", label="twin (simulation)")
        plots.force_error_axis(axis, scenarios.RECOVERY_THRESHOLD_N, title=f"{move} position move")
    axes[-1, 0].set_xlabel("Time since the move (s)")
    return figure


def disturbance_table(rig: DataFolder) -> pd.DataFrame:
    """Largest deviation and recovery of each logged move, and of its twin.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    pandas.DataFrame
        One row per log with a move (empty without one): when and how far it moved, the
        logged deviation (N) and recovery (s), and the twin's.
    """
    measured, twins = pipeline.experiments(rig), pipeline.experiment_twins(rig)
    logs = rig.experiments
    rows = {}
    for name in DISTURBANCE_SCENARIOS:
        if name not in measured.metrics:
            continue
        m, log, timing = measured.metrics[name], logs[name], measured.timing[name]
        twin = scenarios.experiment_metrics(log["time_s"], log["force_ref_N"],
                                            twins[name].force_N[0], timing.move_time_s)
        rows[name] = {"move at (s)": timing.move_time_s, "move (mm)": timing.move_mm,
                      "largest deviation (N)": m.disturbance_deviation_N,
                      "dies out after (s)": m.disturbance_recovery_s,
                      "twin: deviation (N)": twin.disturbance_deviation_N,
                      "twin: dies out after (s)": twin.disturbance_recovery_s}
    return pd.DataFrame(rows).T


def disturbance_note(rig: DataFolder, table: pd.DataFrame) -> str:
    """What the disturbance table says: how it is read, the 5 mm recovery against its twin
    (and, on the reference data, against the thesis's ordering), and what the feedforward does.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    table : pandas.DataFrame
        :func:`disturbance_table`.

    Returns
    -------
    str
        The paragraph, Markdown.
    """
    if table.empty:
        return "This folder has no experiment with a position move."
    logs = rig.experiments
    sentences = [f"Deviations and recovery times are read off the force error smoothed over "
                 f"{scenarios.LOG_SMOOTHING_S * 1e3:.0f} ms (a centred moving average), so that "
                 "neither the load cell's noise nor a single sample sets them."]
    if "step_disturbance_5mm" in table.index:
        row = table.loc["step_disturbance_5mm"]
        bench = "the (virtual) bench" if logs["step_disturbance_5mm"].synthetic else "your bench"
        sentences.append(
            f"On {bench} the 5 mm disturbance dies out after {row['dies out after (s)']:.2f} s, "
            f"against {row['twin: dies out after (s)']:.2f} s in its simulated twin.")
        slower = row["dies out after (s)"] > row["twin: dies out after (s)"]
        if rig.is_reference:
            by_id = claims.claims_by_id()
            thesis_times = (f"{by_id['exp.disturbance_recovery'].thesis:.2f} s against "
                            f"{by_id['sim.disturbance_recovery'].thesis:.2f} s")
            sentences.append(
                f"The thesis saw the same ordering on its rig, {thesis_times}, and put it down "
                "to the nonlinear dynamics that the linear model leaves out. Here they are "
                "known: Coulomb friction, the delay of one sample and the driver's lag."
                if slower else
                f"The thesis saw its bench recover more slowly than its simulation, "
                f"{thesis_times}, and put it down to the nonlinear dynamics that the linear "
                "model leaves out. The virtual bench's known nonlinearities (Coulomb friction, "
                "the delay of one sample, the driver's lag) do not slow the recovery here: they "
                "do not account for the thesis's difference.")
    for move in MOVES:
        if f"feedforward_{move}" in table.index and f"step_disturbance_{move}" in table.index:
            ratio = (table.loc[f"feedforward_{move}", "largest deviation (N)"]
                     / table.loc[f"step_disturbance_{move}", "largest deviation (N)"])
            verb = "lowers" if ratio < 1 else "does not lower"
            sentences.append(f"The feedforward {verb} the largest deviation of the {move} move "
                             f"(to {ratio:.2f} of its value without it).")
    return " ".join(sentences)


def fitted_sine(logs: Mapping, sine: scenarios.SineResult) -> tuple[float, float, float]:
    """The least-squares sine of the sine log's force, at the frequency read off its reference,
    over the part after the fit's start (:func:`fes.scenarios.fit_sine`).

    Parameters
    ----------
    logs : Mapping
        The experiment logs, by scenario.
    sine : scenarios.SineResult
        The sine experiment read off its log (``Experiments.sine``).

    Returns
    -------
    tuple of float
        Amplitude (N), phase (rad) and the mean force over the fit (N).
    """
    log = logs[sine.scenario]
    fit = log["time_s"] >= sine.fit_start_s
    amplitude, phase = scenarios.fit_sine(log["time_s"][fit], log["force_N"][fit],
                                          sine.frequency_Hz)
    return amplitude, phase, float(np.mean(log["force_N"][fit]))


def plot_sine(rig: DataFolder):
    """The sine experiment with its fitted sine (thesis Figure 5.16).

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    matplotlib.figure.Figure or None
        Reference, logged force and fitted sine (N) over the start of the fit; None without a
        sine log.
    """
    sine = pipeline.experiments(rig).sine
    if sine is None:
        return None
    amplitude, phase, offset = fitted_sine(rig.experiments, sine)
    log = rig.experiments[sine.scenario]
    ts = log["time_s"]
    window = (ts > sine.fit_start_s - 0.1) & (ts < sine.fit_start_s + 0.4)
    fitted = offset + amplitude * np.sin(2 * np.pi * sine.frequency_Hz * ts + phase)
    figure, _ = plots.time_plot(
        ts[window], {"reference (after the prefilter)": log["force_ref_N"][window],
                     "logged force": log["force_N"][window],
                     f"fitted {sine.frequency_Hz:.2f} Hz sine": fitted[window]},
        title=f"{sine.frequency_Hz:.0f} Hz sine on the bench (log {sine.scenario})",
        ylabel="Force (N)")
    return figure


def sine_note(rig: DataFolder) -> str:
    """What the sine log commanded and how its force follows, read off the log.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    str
        The paragraph, Markdown; empty without a sine log.
    """
    sine = pipeline.experiments(rig).sine
    if sine is None:
        return ""
    text = (f"The log says what was commanded only through its reference column, so everything "
            f"is read off it: a sine of {sine.frequency_Hz:.3f} Hz and "
            f"{sine.reference_amplitude_N:.1f} N in the reference after the prefilter. Divided "
            f"by the prefilter's gain at that frequency, this is a command of "
            f"{sine.command_amplitude_N:.1f} N before it. A least-squares sine fit of the logged "
            f"force gives an amplitude ratio of {sine.ratio:.3f} "
            f"({20 * np.log10(sine.ratio):.2f} dB) to that command, the reading of the thesis's "
            f"requirement (100 N at the bandwidth), and {sine.ratio_to_reference:.3f} to the "
            f"reference the loop was actually given.")
    if rig.is_reference:
        line = float(next(c for c in claims.CLAIMS if c.id == SINE_RATIO_CLAIM).printed)
        text += (f" The thesis found the ratio \"just above {line:g}\" at 12 Hz on its rig. "
                 + ("The virtual rig's delay and driver lag take a little more amplitude, and "
                    "here it falls just below." if sine.ratio < line else
                    "Here it lies above that line too."))
    return text


CLAIM_PREFIXES = ("exp.",)
"""The start of the ids of this section's claims (:func:`claim_ids`)."""


def check_claims(check: Checks, rig: DataFolder, ledger: claims.Ledger,
                 sine: scenarios.SineResult | None) -> None:
    """This section's claims against the registry; a synthetic folder's logs are synthetic; a
    folder without logs reads ``no data`` on every claim; and the stage's sine ratio is the
    page's own fit over the command.

    Parameters
    ----------
    check : Checks
        The cell's checks, added to.
    rig : DataFolder
        The data folder.
    ledger : claims.Ledger
        The ledger of the ``exp`` values.
    sine : scenarios.SineResult or None
        The sine experiment (``Experiments.sine``), None without one.
    """
    ids, logs = claim_ids(CLAIM_PREFIXES), rig.experiments
    check.claims(ledger, ids)
    check.that(all(log.synthetic for log in logs.values()) or not rig.synthetic,
               "every log of a synthetic data folder is marked synthetic")
    if not logs:
        check.that({ledger[i].outcome for i in ids} == {"no data"},
                   "without experiment logs every claim of section 5.2 reads no data")
    if sine is not None:
        amplitude = fitted_sine(logs, sine)[0]
        check.that(abs(sine.ratio - amplitude / sine.command_amplitude_N) < SAME_FIT,
                   "the stage's 12 Hz amplitude ratio is the page's fitted amplitude over the "
                   "commanded amplitude")
        check.that(sine.ratio == pipeline.values(rig, "exp")["exp.amplitude_ratio_12Hz"],
                   "the ledger's 12 Hz amplitude ratio is the stage's")


