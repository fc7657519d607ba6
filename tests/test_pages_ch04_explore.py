"""The page module of ch04_explore on the reference data: presets, table, panel timing, checks."""

from __future__ import annotations

import matplotlib
import pytest

matplotlib.use("Agg")

from fes import pipeline  # noqa: E402
from fes.book import explore_panel  # noqa: E402
from fes.book.pages import ch04_explore as page  # noqa: E402
from fes.modelling import model  # noqa: E402
from conftest import failed  # noqa: E402


@pytest.fixture(scope="module")
def arguments(rig):
    plants = pipeline.plants(rig)
    return (plants.ours, model.force_plant_tf(plants.ours), plants.uncertainty,
            rig.design.weights())


@pytest.fixture(scope="module")
def results(rig, arguments):
    return page.preset_results(*arguments, pipeline.designs(rig).ours.gamma)


def test_preset_results_and_table(rig, results):
    assert list(results) == list(explore_panel.presets(pipeline.designs(rig).ours.gamma))
    first = next(iter(results.values()))
    assert first.feasible
    table = page.preset_table(results)
    assert list(table.index) == list(results)
    assert table.iloc[0]["controller"] == "central"
    assert table.iloc[0]["PM (deg)"] == round(first.margins.phase_margin_deg, 1)


@pytest.mark.slow
def test_time_panel_and_check_panel(rig, results, arguments):
    live = explore_panel.panel(*arguments, explore_panel.Tuning(
        gamma=pipeline.designs(rig).ours.gamma))
    timings = page.time_panel(live)
    assert timings.updates == len(page.PANEL_MOVES)
    assert timings.compute_ms > 0 and timings.draw_ms > 0
    assert list(page.panel_values(timings)) == ["panel_compute_ms", "panel_draw_ms",
                                                "panel_updates"]
    assert failed(page.check_panel, rig, results, live, arguments) == []
    live.timings_ms.append((0.0, 0.0))
    reordered = dict(reversed(list(results.items())))
    assert len(failed(page.check_panel, rig, reordered, live, arguments)) >= 2
    live.widget.close_all()
