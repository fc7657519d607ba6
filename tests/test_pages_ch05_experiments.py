"""fes.book.pages.ch05_experiments on the reference data: what each function returns, and that
each check reports a wrong input."""

from __future__ import annotations

import dataclasses

import matplotlib
import pandas as pd
import pytest

matplotlib.use("Agg")

from fes import pipeline  # noqa: E402
from fes.book.notebook import Checks  # noqa: E402
from fes.book.pages import ch05_experiments as page  # noqa: E402
from conftest import axes_of  # noqa: E402


@pytest.fixture(scope="module")
def measured(rig):
    return pipeline.experiments(rig)


def without_logs(rig):
    """The reference folder as a folder without experiment logs would read."""
    return dataclasses.replace(rig, experiments={})


def test_moves_and_the_logs_note(rig):
    assert page.moves(rig.experiments) == ["5mm", "10mm"]
    assert page.moves({}) == []
    assert page.logs_note(rig).startswith("**These experiments are synthetic.** The thesis's")
    assert page.logs_note(without_logs(rig)).startswith("**No experiment logs")


def test_logs_table(rig, measured):
    table = page.logs_table(rig.experiments, measured.timing)
    assert list(table.index) == list(rig.experiments)
    assert table.loc["step_disturbance_5mm", "move (mm)"] == pytest.approx(5.0, abs=0.1)
    assert page.logs_table({}, {}) is None


def test_the_figures(rig, measured):
    twins = pipeline.experiment_twins(rig)
    assert axes_of(page.plot_step(rig.experiments, measured.timing, twins)) == 1
    assert axes_of(page.plot_disturbance(rig.experiments, measured.timing, twins)) == 2
    assert axes_of(page.plot_sine(rig)) == 1
    assert page.plot_step({}, {}, {}) is None and page.plot_disturbance({}, {}, {}) is None


def test_disturbance_table_and_note(rig, measured):
    table = page.disturbance_table(rig)
    assert list(table.index) == list(page.DISTURBANCE_SCENARIOS)
    assert table.loc["step_disturbance_5mm", "largest deviation (N)"] == (
        measured.metrics["step_disturbance_5mm"].disturbance_deviation_N)
    note = page.disturbance_note(rig, table)
    assert "the (virtual) bench the 5 mm disturbance dies out after" in note
    assert "The thesis saw" in note and "The feedforward" in note
    assert page.disturbance_note(rig, pd.DataFrame({}).T) == (
        "This folder has no experiment with a position move.")


def test_the_sine(rig, measured):
    amplitude, _, offset = page.fitted_sine(rig.experiments, measured.sine)
    assert amplitude / measured.sine.command_amplitude_N == pytest.approx(measured.sine.ratio)
    assert offset == pytest.approx(1000.0, rel=0.05)
    note = page.sine_note(rig)
    assert f"{measured.sine.ratio:.3f}" in note and "just above 0.707" in note


def test_claims_table_and_check(rig, measured):
    ledger = pipeline.ledger(rig, ("exp",))
    ids = page.claim_ids(page.CLAIM_PREFIXES)
    assert ids and all(i.startswith("exp.") for i in ids)
    assert set(page.claims_table(ledger, ids).index) <= set(ids)
    check = Checks()
    page.check_claims(check, rig, ledger, measured.sine)
    assert check.failures == []
    page.check_claims(check, without_logs(rig), ledger, None)
    assert check.failures == ["without experiment logs every claim of section 5.2 reads no data"]
