"""What ``book/ch06_conclusions.ipynb`` computes: the ledger's counts and the thesis's
conclusions (thesis section 6.1), and the force observer of its future work (section 6.2) in the
sampled loop of section 5.1 (:func:`fes.pipeline.observer`), with the page's hidden checks.

The exercises' answers stay in the notebook; nothing here computes one.
"""

from __future__ import annotations

from typing import Any, Mapping

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from fes import pipeline
from fes.book import plots, prose
from fes.book.notebook import Checks
from fes.book.pages import ledger as ledger_page
from fes.folder.data import DataFolder
from fes.ledger import claims, verdicts
from fes.sim import scenarios

CAUSES = """
Most of the disagreements have one of six causes, and none of them is a tolerance we chose to
hide:

1. **The data are synthetic.** The thesis's logs are not public, so the identification runs on
   records from the virtual rig (`fes.rig`), whose truth is the thesis's model. The fitted
   numbers then land close to the thesis but not always inside its printed digits, and the fit
   quality (VAF) is far better than a real bench allows, because the virtual rig leaves out most
   of what a real one does. The experiments of section 5.2 run on the same virtual rig: they are
   a synthetic bench, counted apart, and cannot reproduce a result of the thesis's bench.
2. **Constants the thesis does not print.** The lead and the spring constant of the force part
   were recovered from the printed controller (appendix A). The printed controller cancels the
   rig's resonance with rounded zeros, so the margins that depend on that cancellation (robust
   stability and performance of the printed controller) move with the recovered spring constant.
3. **What 0.9807 is.** The thesis calls 0.9807 the norm of F_l(P, K). Our inference, a
   finding of the ledger with its evidence (appendix A.3), is that it is the bound at which the
   central controller was computed; the closed-loop norm of that controller is lower.
4. **Definitions the thesis leaves open.** The bandwidth (which transfer function, which level)
   and the frequency band over which the feedforward filter is replaced by a constant.
5. **A different position controller.** The thesis's model predictive controller is not
   specified; ours is a PD with a shaped command, which moves the screw more gently and so
   produces a smaller surplus force.
6. **Words read as numbers.** Where the thesis states a quality ("very low", "similar", "highly
   eliminated", "quite close"), the ledger compares with a threshold that is our reading of the
   words, and says so; another reading can move such a claim.
"""
"""The six causes of the disagreements on the reference data (section 6.1 of this book)."""

NO_VERDICTS = ("The conclusions of section 6.1 concern the thesis's bench; this build is on "
               "another data folder, so no verdict on them is drawn here.")
"""What the verdicts' place says on a folder other than the thesis reference."""

INPUT_GRID_POINTS = 20000
"""Points of the log grid on which the loop broken at the plant input is sampled."""

NYQUIST_SHARE = 0.9999
"""The grid's top as a share of the Nyquist frequency, where the sampled loop's response ends."""

CROSSOVER_DROP_AT_LEAST = 0.7
"""The observer's loop crosses over below this share of the load cell's (on the reference data):
the filter takes gain out of the loop seen at the plant input, which the section's lesson
rests on."""

SAMPLED_PM_AGREEMENT_DEG = 0.1
"""The simulator's loop broken at the plant input and chapter 4's sampled loop are the same loop
computed two ways; their phase margins agree to the grids' resolution, 0.1 deg."""

OBSERVER_REDUCTION_AT_LEAST = 0.5
"""The observer at least halves the noise in the fed-back force and in the current: the gain
that the section says makes a sharper controller usable."""


def count_values(rig: DataFolder, ledger: claims.Ledger) -> dict[str, Any]:
    """The counts and words of section 6.1's opening: claims by outcome, the headline counts
    (:func:`fes.claims.headline_counts`) and which data folder this build read.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    ledger : claims.Ledger
        Its full ledger.

    Returns
    -------
    dict
        Glue name to number or phrase (``count_<status>``, ``count_total``,
        ``headline_<name>``, ``basis_headline``, ``data_folder``, ``data_kind``).
    """
    def name(status: str) -> str:
        return status.replace("/", "").replace(" ", "_")

    values: dict[str, Any] = {f"count_{name(status)}": count
                              for status, count in ledger.counts().items()}
    values["count_total"] = len(ledger.results)
    values.update({f"headline_{name(key)}": count
                   for key, count in claims.headline_counts(ledger.records()).items()})
    values["basis_headline"] = claims.basis_headline(ledger.records())
    values["data_folder"] = rig.directory.name
    values["data_kind"] = ("the thesis reference" if rig.is_reference
                           else "a rig of your own, not the thesis reference")
    return values


def causes_text() -> str:
    """The six causes, followed by the lead-in of the list of differing claims.

    Returns
    -------
    str
        Markdown.
    """
    return (CAUSES + "\n\nEach claim that differs on this build, with the reason "
            "recorded in the registry:")


def describe(result: claims.ClaimResult) -> str:
    """One differing claim as a sentence: the quantity, both values, and the registry's reason.

    Parameters
    ----------
    result : claims.ClaimResult
        A claim beside our value.

    Returns
    -------
    str
        A Markdown list item.
    """
    claim = result.claim
    thesis = claims.thesis_text(claim.relation, claim.printed, claim.unit)
    ours = claims.thesis_text("=", f"{result.ours:.6g}", claim.unit)
    reason = claim.note[:1].upper() + claim.note[1:]
    return f"- **{claim.quantity}** ({claim.where}): thesis {thesis}, ours {ours}. {reason}"


def differing_text(ledger: claims.Ledger) -> str:
    """Every claim that differs on this build (:func:`describe`), or a sentence saying none does.

    Parameters
    ----------
    ledger : claims.Ledger
        The full ledger.

    Returns
    -------
    str
        Markdown.
    """
    differing = [result for result in ledger.results if result.outcome == "differs"]
    if differing:
        return "\n".join(describe(result) for result in differing)
    return ("*No claim differs on this build*: on a rig other than the thesis reference "
            "every comparison reads n/a, and the values stand on their own.")


def check_counts(check: Checks, rig: DataFolder, ledger: claims.Ledger) -> None:
    """Every claim against the registry; every claim counted once; on the reference data none
    pending and none n/a.

    Parameters
    ----------
    check : Checks
        The cell's checks, added to.
    rig : DataFolder
        The data folder.
    ledger : claims.Ledger
        Its full ledger.
    """
    ledger_page.check_ledger(check, ledger)
    if rig.is_reference:
        counts = ledger.counts()
        check.that(counts["pending"] == 0 and counts["n/a"] == 0,
                   "on the thesis reference no claim is pending and none reads n/a")


def verdicts_table(ledger: claims.Ledger) -> pd.DataFrame:
    """The thesis's conclusions with their verdicts (:func:`fes.verdicts.thesis_conclusions`).

    Parameters
    ----------
    ledger : claims.Ledger
        The full ledger.

    Returns
    -------
    pandas.DataFrame
        By conclusion: where, verdict, the claims it rests on and why.
    """
    return pd.DataFrame(
        [{"conclusion": verdict.conclusion, "where": verdict.where, "verdict": verdict.verdict,
          "rests on": ", ".join(verdict.rests_on) or "our data and methods",
          "why": verdict.reason}
         for verdict in verdicts.thesis_conclusions(ledger)]).set_index("conclusion")


def plant_input_grid(sample_time_s: float) -> np.ndarray:
    """The log grid from 0.1 rad/s to just below the Nyquist frequency on which the sampled
    loop broken at the plant input is read.

    Parameters
    ----------
    sample_time_s : float
        The sample time (s).

    Returns
    -------
    numpy.ndarray
        :data:`INPUT_GRID_POINTS` frequencies (rad/s).
    """
    return np.logspace(-1, np.log10(NYQUIST_SHARE * np.pi / sample_time_s), INPUT_GRID_POINTS)


def plant_input_table(rig: DataFolder, omega_rad_s: np.ndarray) -> pd.DataFrame:
    """The sampled coupled loop broken at the force motor's current input, with the load cell
    and with the observer's estimate fed back (:func:`fes.sim.scenarios.plant_input_loops`):
    crossover, margins and peak sensitivity.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    omega_rad_s : numpy.ndarray
        The frequency grid (rad/s), :func:`plant_input_grid`.

    Returns
    -------
    pandas.DataFrame
        Columns ``load cell fed back`` and ``observer's estimate fed back``; rows crossover (Hz),
        GM (dB), PM (deg) and Ms.
    """
    loops = scenarios.plant_input_loops(pipeline.simulations(rig).setup,
                                        pipeline.observer(rig).observer, omega_rad_s)
    return pd.DataFrame({label: {"crossover (Hz)": margins.crossover_Hz,
                                 "GM (dB)": margins.gain_margin_dB,
                                 "PM (deg)": margins.phase_margin_deg,
                                 "Ms": margins.peak_sensitivity}
                         for label, margins in (("load cell fed back", loops.load_cell),
                                                ("observer's estimate fed back", loops.observer))})


def plant_input_values(table: pd.DataFrame) -> dict[str, Any]:
    """The crossovers and phase margins without and with the observer, and how both margins move.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`plant_input_table`.

    Returns
    -------
    dict
        ``input_crossover_*`` (Hz), ``input_pm_*`` (deg) for ``without`` and ``with``, and the
        trends ``input_pm_trend`` and ``input_gm_trend`` (:func:`fes.prose.trend`).
    """
    without, with_ = table["load cell fed back"], table["observer's estimate fed back"]
    return {"input_crossover_without": float(without["crossover (Hz)"]),
            "input_crossover_with": float(with_["crossover (Hz)"]),
            "input_pm_without": float(without["PM (deg)"]),
            "input_pm_with": float(with_["PM (deg)"]),
            "input_pm_trend": prose.trend(float(without["PM (deg)"]), float(with_["PM (deg)"]),
                                          plural=False),
            "input_gm_trend": prose.trend(float(without["GM (dB)"]), float(with_["GM (dB)"]),
                                          plural=False)}


def check_plant_input(check: Checks, rig: DataFolder, table: pd.DataFrame) -> None:
    """On the reference data the observer lowers the crossover at the plant input
    (:data:`CROSSOVER_DROP_AT_LEAST`), and without it the loop has chapter 4's sampled phase
    margin (:data:`SAMPLED_PM_AGREEMENT_DEG`).

    Parameters
    ----------
    check : Checks
        The cell's checks, added to.
    rig : DataFolder
        The data folder.
    table : pandas.DataFrame
        :func:`plant_input_table`.
    """
    if not rig.is_reference:
        return
    without, with_ = table["load cell fed back"], table["observer's estimate fed back"]
    check.that(with_["crossover (Hz)"] < CROSSOVER_DROP_AT_LEAST * without["crossover (Hz)"],
               f"with the observer the loop at the plant input crosses over below "
               f"{CROSSOVER_DROP_AT_LEAST:g} of the load cell's crossover")
    check.that(abs(without["PM (deg)"] - pipeline.sampled_loops(rig).held.phase_margin_deg)
               < SAMPLED_PM_AGREEMENT_DEG,
               f"the simulator's loop broken at the plant input has chapter 4's sampled phase "
               f"margin to {SAMPLED_PM_AGREEMENT_DEG:g} deg")


def observer_values(rig: DataFolder, values: Mapping[str, float]) -> dict[str, float]:
    """The observer study's numbers for the prose: every ``observer`` value under its glue name,
    the process noise (mA), the hold, the load cell's variance and both noise reductions.

    Parameters
    ----------
    rig : DataFolder
        The data folder (its design's noise variance).
    values : Mapping of str to float
        ``pipeline.values(rig, "observer")``.

    Returns
    -------
    dict
        Glue name to number.
    """
    glued = {"process_noise_mA": 1e3 * values["observer.process_noise_std_A"],
             "hold_s": scenarios.HOLD_S,
             "noise_variance": rig.design.load_cell_noise_variance_N2.value,
             "predicted_ratio": values["observer.predicted_noise_ratio"]}
    glued.update({key.replace(".", "_"): value for key, value in values.items()})
    glued["feedback_reduction"] = (values["observer.without.feedback_error_std_N"]
                                   / values["observer.with.feedback_error_std_N"])
    glued["current_reduction"] = (values["observer.without.current_std_A"]
                                  / values["observer.with.current_std_A"])
    return glued


def plot_fed_back_force(study: scenarios.ObserverStudy):
    """The force the controller acts on just before the move: the load cell's reading without
    the observer, the Kalman estimate and the true force with it.

    Parameters
    ----------
    study : scenarios.ObserverStudy
        :func:`fes.pipeline.observer`.

    Returns
    -------
    matplotlib.figure.Figure
        Force (N) from 1.85 to 1.95 s.
    """
    t = study.without.time_s
    window = (t >= 1.85) & (t < 1.95)
    figure, _ = plots.time_plot(
        t[window],
        {"load cell reading (no observer)": study.without.feedback_force_N[0][window],
         "Kalman estimate (observer)": study.with_observer.feedback_force_N[0][window],
         "true force (observer)": study.with_observer.force_N[0][window]},
        title="Force fed back to the controller, with and without the observer",
        ylabel="Force (N)",
        styles={"load cell reading (no observer)": {"alpha": 0.6, "lw": 1.0},
                "true force (observer)": {"ls": "--", "color": "k", "lw": 1.0}})
    return figure


def plot_noise_reaching(study: scenarios.ObserverStudy):
    """The noise in the current command and in the applied force over the hold, without and
    with the observer.

    Parameters
    ----------
    study : scenarios.ObserverStudy
        :func:`fes.pipeline.observer`.

    Returns
    -------
    matplotlib.figure.Figure
        Current command less its mean (mA) and force less its mean (N) against time (s).
    """
    t = study.without.time_s
    hold = scenarios.hold_window(t)
    figure, axes = plt.subplots(2, 1, sharex=True, figsize=(7.0, 5.2))
    for run, label in ((study.without, "without observer"),
                       (study.with_observer, "with observer")):
        current = run.current_cmd_A[0][hold]
        axes[0].plot(t[hold], 1e3 * (current - current.mean()), label=label, lw=1.0)
        force = run.force_N[0][hold]
        axes[1].plot(t[hold], force - force.mean(), label=label, lw=1.0)
    axes[0].set_ylabel("Current command (mA)")
    axes[1].set_ylabel("Force - mean (N)")
    axes[1].set_xlabel("Time (s)")
    axes[0].set_title("Noise reaching the motor and the load")
    for axis in axes:
        axis.legend(loc="upper right")
    return figure


def plot_move_error(rig: DataFolder, study: scenarios.ObserverStudy):
    """The force error during the 5 mm move without and with the observer, and the envelope of
    the uncertain plants with it.

    Parameters
    ----------
    rig : DataFolder
        The data folder (its references).
    study : scenarios.ObserverStudy
        :func:`fes.pipeline.observer`.

    Returns
    -------
    matplotlib.figure.Figure
        Force error (N) from 1.9 s on.
    """
    refs = pipeline.simulations(rig).references_5mm
    t = refs.time_s
    after = t >= 1.9
    figure, axis = plots.time_plot(
        t[after], {"without observer": study.without.force_N[0][after] - refs.force_ref_N[after],
                   "with observer": study.with_observer.force_N[0][after]
                   - refs.force_ref_N[after]},
        title="Force error during the 5 mm move", ylabel="Force error (N)")
    batch = study.monte_carlo_with
    error = batch.force_N[:, after] - batch.force_ref_N[:, after]
    axis.fill_between(t[after], error.min(axis=0), error.max(axis=0), color="#4f8a3c", alpha=0.2,
                      label=f"{error.shape[0]} uncertain plants, with observer")
    axis.legend(loc="upper right")
    return figure


def check_observer(check: Checks, values: Mapping[str, float]) -> None:
    """The observer at least halves the noise fed back and the current's noise
    (:data:`OBSERVER_REDUCTION_AT_LEAST`), and leaves every Monte Carlo plant stable.

    Parameters
    ----------
    check : Checks
        The cell's checks, added to.
    values : Mapping of str to float
        ``pipeline.values(rig, "observer")``.
    """
    check.that(values["observer.with.feedback_error_std_N"]
               < OBSERVER_REDUCTION_AT_LEAST * values["observer.without.feedback_error_std_N"],
               "the observer at least halves the noise in the force fed back to the controller")
    check.that(values["observer.with.current_std_A"]
               < OBSERVER_REDUCTION_AT_LEAST * values["observer.without.current_std_A"],
               "the observer at least halves the noise in the current command")
    check.that(values["observer.with.monte_carlo_unstable_runs"] == 0,
               "with the observer every Monte Carlo plant's sampled loop is stable")


