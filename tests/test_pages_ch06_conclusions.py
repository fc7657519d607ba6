"""fes.book.pages.ch06_conclusions on the reference data: what each function returns, and that
each check reports a wrong input."""

from __future__ import annotations

import dataclasses

import matplotlib
import numpy as np
import pandas as pd
import pytest

matplotlib.use("Agg")

from fes import claims, pipeline  # noqa: E402
from fes.book.notebook import Checks  # noqa: E402
from fes.book.pages import ch06_conclusions as page  # noqa: E402
from conftest import axes_of  # noqa: E402


@pytest.fixture(scope="module")
def observer_values(rig):
    return pipeline.values(rig, "observer")


def test_count_values(rig, ledger):
    values = page.count_values(rig, ledger)
    assert values["count_total"] == len(claims.CLAIMS)
    assert values["count_na"] == 0 and values["count_pending"] == 0
    assert values["data_kind"] == "the thesis reference"
    assert values["data_folder"] == rig.directory.name
    assert isinstance(values["basis_headline"], str)
    assert any(key.startswith("headline_") for key in values)


def test_the_texts(ledger):
    assert page.causes_text().startswith(page.CAUSES)
    differing = page.differing_text(ledger)
    assert differing.count("\n- **") + 1 == ledger.counts()["differs"]


def test_check_counts(rig, ledger):
    check = Checks()
    page.check_counts(check, rig, ledger)
    assert check.failures == []
    page.check_counts(check, rig, dataclasses.replace(ledger, results=ledger.results[:-1]))
    assert any("add up to the number of registered claims" in failure for failure in check.failures)


def test_verdicts_table(ledger):
    table = page.verdicts_table(ledger)
    assert list(table.columns) == ["where", "verdict", "rests on", "why"]
    assert len(table) > 0


def test_plant_input_grid(rig):
    grid = page.plant_input_grid(rig.constants.sample_time_s)
    assert grid.size == page.INPUT_GRID_POINTS and grid[0] == pytest.approx(0.1)
    assert grid[-1] < np.pi / rig.constants.sample_time_s


def test_plant_input_table_and_check(rig):
    table = page.plant_input_table(rig, page.plant_input_grid(rig.constants.sample_time_s))
    assert list(table.columns) == ["load cell fed back", "observer's estimate fed back"]
    assert list(table.index) == ["crossover (Hz)", "GM (dB)", "PM (deg)", "Ms"]
    values = page.plant_input_values(table)
    assert values["input_pm_without"] == pytest.approx(
        pipeline.sampled_loops(rig).held.phase_margin_deg, abs=page.SAMPLED_PM_AGREEMENT_DEG)
    check = Checks()
    page.check_plant_input(check, rig, table)
    assert check.failures == []
    swapped = table[["observer's estimate fed back", "load cell fed back"]]
    swapped.columns = table.columns
    page.check_plant_input(check, rig, swapped)
    assert len(check.failures) == 2


def test_plant_input_values_read_the_table():
    table = pd.DataFrame({"load cell fed back": [100.0, 6.0, 30.0, 2.0],
                          "observer's estimate fed back": [50.0, 8.0, 40.0, 1.5]},
                         index=["crossover (Hz)", "GM (dB)", "PM (deg)", "Ms"])
    values = page.plant_input_values(table)
    assert values["input_crossover_with"] == 50.0 and values["input_pm_without"] == 30.0
    assert isinstance(values["input_pm_trend"], str)


def test_observer_values(rig, observer_values):
    values = page.observer_values(rig, observer_values)
    assert values["process_noise_mA"] == pytest.approx(
        1e3 * observer_values["observer.process_noise_std_A"])
    assert values["feedback_reduction"] > 2 and values["current_reduction"] > 2
    assert all(key.replace(".", "_") in values for key in observer_values)


def test_the_observer_figures(rig):
    study = pipeline.observer(rig)
    assert axes_of(page.plot_fed_back_force(study)) == 1
    assert axes_of(page.plot_noise_reaching(study)) == 2
    assert axes_of(page.plot_move_error(rig, study)) == 1


def test_check_observer(observer_values):
    check = Checks()
    page.check_observer(check, observer_values)
    assert check.failures == []
    worse = dict(observer_values)
    worse["observer.with.current_std_A"] = worse["observer.without.current_std_A"]
    worse["observer.with.monte_carlo_unstable_runs"] = 1.0
    page.check_observer(check, worse)
    assert len(check.failures) == 2
