"""What ``book/ch04_explore.ipynb`` computes: the presets of the design explorer, their table, the
timing of the live panel and the page's hidden checks.

The explorer itself is :func:`fes.design.explore.explore` and its panel
:mod:`fes.book.explore_panel`; the exercises' answers (the bandwidth readings, the smallest
feasible gamma, the sweep over gamma) stay in the notebook.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass
from typing import Mapping

import control
import pandas as pd

from fes import pipeline
from fes.book.explore_panel import Exploration, Panel, Tuning, explore, presets
from fes.book.notebook import Checks
from fes.design import robust
from fes.folder.data import DataFolder
from fes.folder.params import ForcePlantParameters
from fes.lti.weights import Weights

MARGIN_AGREEMENT = 0.05
"""The panel's 1000-point grid reads the margins (dB, deg) and the bandwidth (Hz) to better than
this against the design stage's analysis."""

BRACKET_SLACK = 1.01
"""The panel's coarse mu grid may place the real lower bound's peak 1 % off the sweep's."""

INFEASIBLE_GAMMA_FRACTION = 0.5
"""A bound at this fraction of the data folder's optimal gamma: no controller exists."""


PANEL_MOVES = (("w1_gain", 0.5), ("w1_gain", 0.8), ("w1_gain", 1.25), ("w1_gain", 2.0),
               ("w1_gain", 1.0), ("w2_gain", 0.6), ("w2_gain", 1.5), ("w2_gain", 3.0),
               ("w2_gain", 1.0), ("gamma", 0.8), ("gamma", 1.2), ("gamma", 2.0))
"""The slider moves of the timing, as a reader would make them: each slider through a few values
and back."""


def preset_results(plant: ForcePlantParameters, plant_tf: control.TransferFunction,
                   uncertainty: robust.Uncertainty, base: Weights, design_gamma: float
                   ) -> dict[str, Exploration]:
    """The explorer's design and analysis for each preset (:func:`fes.design.explore.presets`).

    Parameters
    ----------
    plant : ForcePlantParameters
        The force plant's parameters.
    plant_tf : control.TransferFunction
        Its transfer function.
    uncertainty : robust.Uncertainty
        The parametric uncertainty of section 4.7.
    base : Weights
        The data folder's weights, which the presets scale.
    design_gamma : float
        The design's gamma, the first preset's bound.

    Returns
    -------
    dict
        Preset name to its exploration, in the presets' order.
    """
    return {name: explore(plant, plant_tf, uncertainty, base, tuning)
            for name, tuning in presets(design_gamma).items()}


def _summary(name: str, result: Exploration) -> dict:
    """One row of the table; a gamma below the optimum for the weights has no controller."""
    if not result.feasible:
        return {"preset": name, "controller": "none: gamma below the optimum",
                "compute (ms)": result.compute_ms}
    low, high = result.rs_margin_bracket_pct
    return {"preset": name, "controller": "central", "GM (dB)": result.margins.gain_margin_dB,
            "PM (deg)": result.margins.phase_margin_deg,
            "omega_B of S (Hz)": result.sensitivity_bandwidth_Hz,
            "-3 dB of |FT| (Hz)": result.bandwidth_Hz,
            "RS margin at least (%)": low, "RS margin at most (%)": high,
            "compute (ms)": result.compute_ms}


def preset_table(results: Mapping[str, Exploration]) -> pd.DataFrame:
    """Margins, both bandwidth readings, the robust-stability bracket and the compute time of
    each preset (section 4.6's knobs).

    Parameters
    ----------
    results : Mapping[str, Exploration]
        Preset name to its exploration (:func:`preset_results`).

    Returns
    -------
    pandas.DataFrame
        One row per preset, rounded to one decimal.
    """
    return pd.DataFrame([_summary(name, result) for name, result in results.items()]).set_index(
        "preset").round(1)


@dataclass(frozen=True)
class PanelTimings:
    """Medians of the panel's updates over the slider moves (the first drawing left out)."""

    compute_ms: float
    draw_ms: float
    updates: int


def time_panel(live: Panel) -> PanelTimings:
    """Move the panel's sliders through :data:`PANEL_MOVES` and take the median times.

    Parameters
    ----------
    live : Panel
        The panel (:func:`fes.book.explore_panel.panel`), freshly built.

    Returns
    -------
    PanelTimings
        The median design-and-analysis and drawing times, ms, and the number of updates timed.
    """
    for name, value in PANEL_MOVES:
        live.set(**{name: value})
    moves = live.timings_ms[1:]
    return PanelTimings(statistics.median(t[0] for t in moves),
                        statistics.median(t[1] for t in moves), len(moves))


def panel_values(timings: PanelTimings) -> dict[str, float]:
    """The panel's timings for the prose.

    Parameters
    ----------
    timings : PanelTimings
        The timings of :func:`time_panel`.

    Returns
    -------
    dict
        ``panel_compute_ms``, ``panel_draw_ms`` and ``panel_updates``.
    """
    return {"panel_compute_ms": timings.compute_ms, "panel_draw_ms": timings.draw_ms,
            "panel_updates": timings.updates}


def check_panel(check: Checks, rig: DataFolder, results: Mapping[str, Exploration],
                live: Panel, arguments: tuple) -> None:
    """The panel's design is the chapter's: the first preset gives the margins and bandwidth of
    section 4.6 and brackets the robust-stability margin of section 4.7; a gamma far below the
    optimum has no controller; every slider move redrew the panel once.

    Parameters
    ----------
    check : Checks
        The cell's checks, to add to.
    rig : DataFolder
        The data folder.
    results : Mapping[str, Exploration]
        The presets' explorations (:func:`preset_results`), the design's first.
    live : Panel
        The panel after :func:`time_panel`.
    arguments : tuple
        (plant, plant_tf, uncertainty, base) of the explorer.
    """
    ours = pipeline.designs(rig).ours.analysis
    design = next(iter(results.values()))
    check.that(abs(design.margins.phase_margin_deg - ours.margins.phase_margin_deg)
               < MARGIN_AGREEMENT, "the first preset has the design's phase margin")
    check.that(abs(design.margins.gain_margin_dB - ours.margins.gain_margin_dB)
               < MARGIN_AGREEMENT, "the first preset has the design's gain margin")
    check.that(abs(design.bandwidth_Hz - ours.bandwidth_Hz) < MARGIN_AGREEMENT,
               "the first preset has the design's bandwidth")
    low, high = design.rs_margin_bracket_pct
    stability = pipeline.robustness(rig, "ours").stability
    check.that(low <= stability.margin_lower_pct
               and stability.margin_upper_pct <= high * BRACKET_SLACK,
               "the first preset's robust-stability bracket contains section 4.7's")
    below = INFEASIBLE_GAMMA_FRACTION * pipeline.designs(rig).optimal.gamma
    check.that(not explore(*arguments, Tuning(gamma=below)).feasible,
               "a gamma far below the optimum gives no controller")
    check.that(len(live.timings_ms) == 1 + len(PANEL_MOVES),
               "the panel redrew once when built and once per slider move")


