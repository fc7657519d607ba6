"""fes.book.pages.ledger: the ledger's tables, counts and hidden check."""

from __future__ import annotations

import dataclasses

import pandas as pd
import pytest
from IPython.display import Markdown

from fes.book.notebook import Checks
from fes.book.pages import ledger as page
from fes.ledger import claims, pins


def test_the_numerics_table_has_one_row_a_kind():
    table = page.numerics_table()
    assert list(table.index) == list(pins.NUMERICS)
    assert list(table.columns) == ["relative tolerance", "digits printed",
                                   "how the value is computed"]


def test_the_glued_counts_add_up(rig, ledger):
    glued = page.ledger_glue(rig, ledger)
    counts = {key: value for key, value in glued.items() if key.startswith("count_")
              and key != "count_total"}
    assert set(counts) == {f"count_{s.replace('/', '').replace(' ', '_')}"
                           for s in claims.OUTCOMES}
    assert sum(counts.values()) == glued["count_total"] == len(claims.CLAIMS)
    assert glued["count_na"] == 0 and glued["count_reproduced"] > 0
    assert glued["data_kind"] == "the thesis reference data"
    assert glued["data_folder"] == rig.directory.name
    assert glued["basis_rule"] == claims.BASIS_RULE
    assert any(key.startswith("headline_") for key in glued)


def test_the_note_on_two_fits_and_its_fallback(rig):
    assert page.identified_models_note(rig).data.startswith("**One Kp, two fits.**")
    without_logs = dataclasses.replace(rig, identification=())
    assert "nominal process model" in page.identified_models_note(without_logs).data


def test_the_basis_table_drops_outcomes_no_claim_has(ledger):
    table = page.basis_table(ledger)
    assert table.index.name == "basis"
    assert (table != 0).any(axis=0).all()
    assert int(table.to_numpy().sum()) > 0


@pytest.mark.slow
def test_the_calibration_table_on_the_reference_and_elsewhere(rig, ledger):
    table = page.calibration_table(rig, ledger)
    assert isinstance(table, pd.DataFrame)
    assert {"at 4 mm", "at 6 mm", "at the rig file's point", "outcome changes"} <= set(
        table.columns)
    assert set(table["outcome changes"]) <= {"yes", "no"}
    elsewhere = page.calibration_table(dataclasses.replace(rig, is_reference=False), ledger)
    assert isinstance(elsewhere, Markdown) and "no agreement rests" in elsewhere.data


def test_the_ledger_is_styled_by_status(ledger):
    html = page.ledger_styler(ledger).to_html()
    assert page.STATUS_COLOURS["reproduced"] in html
    assert all(status in page.STATUS_COLOURS for status in claims.OUTCOMES)


def test_findings_and_requirements(rig):
    findings = page.findings_table(rig)
    assert len(findings) == len(claims.FINDINGS)
    assert "not computed" not in set(findings["ours"])
    requirements = page.requirements_table(rig)
    assert set(requirements["met"]) <= {"yes", "no"}
    assert set(requirements["from"]) == {"thesis section 3.1.2"}


def test_the_ledger_check_holds_and_fails_on_a_wrong_ledger(ledger):
    check = Checks("test")
    page.check_ledger(check, ledger)
    assert check.failures == []
    check = Checks("test")
    page.check_ledger(check, dataclasses.replace(ledger, results=ledger.results[:-1]))
    assert any("registered claims" in failure for failure in check.failures)
