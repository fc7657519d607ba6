"""fes.book.pages.ch01_introduction: the requirements, the rig's specification, the survey."""

from __future__ import annotations

import dataclasses

import pytest

from fes.book.notebook import Checks
from fes.book.pages import ch01_introduction as page


def test_the_requirements_are_the_registrys_four_bounds():
    requirements = page.requirement_claims()
    assert len(requirements) == page.REQUIREMENT_COUNT
    assert all(claim.id.startswith("req.") for claim in requirements)
    table = page.requirements_table(requirements)
    assert list(table.columns) == ["requirement", "bound", "where", "claim id"]
    assert list(table["claim id"]) == [claim.id for claim in requirements]
    assert all(bound.startswith(("at least ", "at most ")) for bound in table["bound"])


def test_table_3_1_reads_the_rig_file_in_mm(rig):
    table = page.table_3_1(rig.constants)
    assert list(table["unit"]) == ["mm/s", "mm", "mm"]
    assert table["value"][0] == pytest.approx(1e3 * rig.constants.position_max_speed_m_per_s)
    assert table["value"][1] == pytest.approx(1e3 * rig.constants.position_lead_m)


def test_the_top_speed_is_above_the_commands_limit_on_the_reference(rig):
    speed = page.position_speed(rig)
    c = rig.constants
    assert speed.max_speed_rpm == pytest.approx(c.position_max_speed_m_per_s / c.position_lead_m
                                                * 60.0)
    assert speed.speed_limit_rpm == pytest.approx(1000.0)  # the thesis's limit, section 5.1
    assert speed.above_limit
    glued = speed.glued()
    assert set(glued) == {"max_speed_rpm", "speed_limit_rpm", "speed_sentence"}
    assert glued["speed_sentence"].startswith("That is above the 1000 rpm")
    within = dataclasses.replace(speed, speed_limit_rpm=2 * speed.max_speed_rpm)
    assert within.sentence().startswith("That is within the")


def test_the_constants_table_has_every_rig_key(rig):
    table = page.constants_table(rig.constants)
    assert table.index.name == "key"
    assert {"value", "description", "source", "assumed"} <= set(table.columns)


def test_the_survey_lists_references_1_to_23():
    table = page.literature_table()
    assert len(table) == len(page.LITERATURE) == 21
    assert table.index[0] == "[1], [2]" and table.index[-1] == "[23]"
    assert list(table.columns) == ["system", "control approach", "what it shows"]


def test_the_requirements_check_holds_and_fails_on_a_wrong_list():
    requirements = page.requirement_claims()
    check = Checks("test")
    page.check_requirements(check, requirements)
    assert check.failures == []
    check = Checks("test")
    page.check_requirements(check, requirements[:1])
    assert len(check.failures) == 2  # too few, and only one kind of bound


def test_glue_all_glues_each_value(monkeypatch):
    glued = []
    from fes.book import notebook

    monkeypatch.setattr(notebook, "glue", lambda name, value: glued.append((name, value)))
    page.glue_all({"a": 1, "b": "two"})
    assert glued == [("a", 1), ("b", "two")]
