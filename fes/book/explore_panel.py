"""The live panel of the explore page (chapter 4): sliders around :func:`fes.design.explore.explore`.

The computation lives in :mod:`fes.design.explore`; this module adds the widgets and the redrawn
figure (:func:`fes.book.plots.exploration`). The old name ``fes.explore`` is this module, which
re-exports the computation, so ``explore.explore``, ``explore.presets`` and ``explore.panel``
read as before.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import control

from fes.design import robust
from fes.design.explore import Exploration, Tuning, default_grids, explore, presets
from fes.folder.params import ForcePlantParameters
from fes.lti.weights import Weights

__all__ = ["Exploration", "Panel", "Tuning", "default_grids", "explore", "panel", "presets"]


@dataclass
class Panel:
    """The live panel: sliders for the three weight gains and gamma, and the redrawn figure.

    ``timings_ms`` keeps (compute, draw) of every update, so the page can say how fast it is.
    Build it with :func:`panel`; show ``panel.widget`` in a notebook.
    """

    widget: object
    sliders: dict
    timings_ms: list

    def set(self, **values: float) -> None:
        """Move sliders programmatically (as a reader would), e.g. ``set(gamma=1.2)``.

        Parameters
        ----------
        **values : float
            Slider names (``w1_gain``, ``w2_gain``, ``w3_gain``, ``gamma``) to their new values.
        """
        for name, value in values.items():
            self.sliders[name].value = value


def panel(plant: ForcePlantParameters, plant_tf: control.TransferFunction,
          uncertainty: robust.Uncertainty, base: Weights, start: Tuning = Tuning()) -> Panel:
    """An ipywidgets panel around :func:`fes.design.explore.explore` (needs a live kernel to be interactive).

    Each slider move designs the controller again and redraws the three views of
    :func:`fes.plots.exploration` in place; the status line shows the time it took.

    Parameters
    ----------
    plant : ForcePlantParameters
        The force plant's parameters.
    plant_tf : control.TransferFunction
        Its transfer function.
    uncertainty : Uncertainty
        The parametric uncertainty of section 4.7.
    base : Weights
        The data folder's weights, which the tuning scales.
    start : Tuning, optional
        Where the sliders start.

    Returns
    -------
    Panel
        The widget, its sliders and the timings of every update.
    """
    import ipywidgets as widgets

    from fes.book import plots

    def log_slider(description: str, value: float) -> widgets.FloatLogSlider:
        return widgets.FloatLogSlider(value=value, base=10, min=-1, max=1, step=0.02,
                                      description=description, continuous_update=True,
                                      readout_format=".2f")

    sliders = {
        "w1_gain": log_slider("W1 gain", start.w1_gain),
        "w2_gain": log_slider("W2 gain", start.w2_gain),
        "w3_gain": log_slider("W3 gain", start.w3_gain),
        "gamma": widgets.FloatSlider(value=start.gamma, min=0.3, max=3.0, step=0.01,
                                     description="gamma", continuous_update=True,
                                     readout_format=".3f"),
    }
    image = widgets.Image(format="png")
    status = widgets.HTML()
    state = {"view": None}
    timings: list = []
    omega, mu_omega = default_grids()

    def update(_change=None) -> None:
        tuning = Tuning(**{name: float(slider.value) for name, slider in sliders.items()})
        result = explore(plant, plant_tf, uncertainty, base, tuning, omega, mu_omega)
        begin = time.perf_counter()
        state["view"] = plots.exploration(result, state["view"], live=True)
        image.value = plots.exploration_png(state["view"])
        draw_ms = 1e3 * (time.perf_counter() - begin)
        timings.append((result.compute_ms, draw_ms))
        status.value = (f"design and analysis {result.compute_ms:.0f} ms, "
                        f"drawing {draw_ms:.0f} ms")

    for slider in sliders.values():
        slider.observe(update, names="value")
    update()
    box = widgets.VBox([widgets.HBox([sliders["w1_gain"], sliders["w2_gain"]]),
                        widgets.HBox([sliders["w3_gain"], sliders["gamma"]]), status, image])
    return Panel(box, sliders, timings)
