"""The pins hold to the tolerance their numerics justify, on any machine (fes.pins).

Two sides. A tolerance must not be tighter than the numerics: the reference data with every
input moved at the level of rounding (a relative 1e-12, :func:`fes.pins.perturbed_rig`) must move
each pinned value by at most a tenth of its tolerance, as another processor's BLAS kernels would.
And it must not be looser than a real regression: a value moved by a relative 1e-3, or a claim
whose status moves by one step, must fail :func:`fes.claims.check`.
"""

from __future__ import annotations

import json
import math

import pytest

from fes import claims, data, pins, pipeline


@pytest.fixture(scope="module")
def reference():
    return data.load(data.DEFAULT_DATA_DIR)


def pin_entries(ledger: claims.Ledger) -> dict[str, float]:
    return {key: value for result in ledger.results
            for key, value in claims.pin_entries(result).items()}


def test_every_claim_has_numerics_and_the_pins_file_states_them():
    for claim in claims.CLAIMS:
        pins.numerics_of(claim.id)
    document = json.loads(pins.PINNED_FILE.read_text(encoding="utf-8"))
    assert document["numerics"] == pins.numerics_document()
    for key, entry in document["values"].items():
        numerics = pins.numerics_of(key)
        assert entry["numerics"] == numerics.name, key
        assert entry["relative_tolerance"] == numerics.relative, key


def test_every_tolerance_catches_a_change_of_a_thousandth():
    pinned = pins.pinned_values()
    assert pinned, "no pins"
    for numerics in pins.NUMERICS.values():
        assert numerics.relative * pins.MARGIN <= pins.REGRESSION, numerics.name
    for key, value in pinned.items():
        for sign in (1, -1):
            moved = value * (1 + sign * pins.REGRESSION) if value else pins.REGRESSION
            assert pins.drift_problem(key, moved, pinned) is not None, key
        assert pins.drift_problem(key, value, pinned) is None, key


def test_a_status_that_moves_by_one_step_fails_the_check(reference):
    ledger = pipeline.ledger(reference)
    claims.check(ledger)
    order = ("reproduced", "consistent", "differs")
    for result in ledger.results:
        if result.claim.status not in order:
            continue
        step = order[(order.index(result.claim.status) + 1) % len(order)]
        moved = claims.ClaimResult(result.claim, result.ours, step, result.interval)
        results = tuple(moved if r is result else r for r in ledger.results)
        with pytest.raises(AssertionError, match=f"expected {result.claim.status}, got {step}"):
            claims.check(claims.Ledger(results, True), [result.claim.id])


@pytest.mark.slow
def test_inputs_moved_at_the_level_of_rounding_stay_well_inside_every_tolerance(reference):
    """The test that does not need another processor: every rig constant times 1 + 1e-12, every
    log sample times 1 + 1e-12 u (u uniform in [-1, 1]). A value that moves by more than a tenth
    of its tolerance has a tolerance tighter than its numerics, or a definition that one sample or
    one rounding can set: both are bugs."""
    before = pin_entries(pipeline.ledger(reference))
    perturbed = pins.perturbed_rig(reference)
    after = pin_entries(claims.evaluate(pipeline.compute_values(perturbed), True))
    found = pins.drifts(before, after)
    outside = [drift.line() for drift in found if not drift.inside]
    assert not outside, "values that rounding moves too far:\n  " + "\n  ".join(outside)
    assert len(found) == len(before)


def test_the_perturbed_rig_changes_every_input_but_the_settings(reference):
    perturbed = pins.perturbed_rig(reference)
    assert perturbed.content_digest != reference.content_digest and perturbed.is_reference
    assert perturbed.constants.sample_rate_Hz == reference.constants.sample_rate_Hz
    lead = reference.constants.force_lead_m
    assert perturbed.constants.force_lead_m == pytest.approx(lead, rel=2e-12)
    assert perturbed.constants.force_lead_m != lead
    log, moved = reference.identification[0], perturbed.identification[0]
    assert (moved["time_s"] == log["time_s"]).all()
    change = abs(moved["motor_angle_rad"] - log["motor_angle_rad"])
    assert 0 < change.max() <= 1e-12 * abs(log["motor_angle_rad"]).max() * (1 + 1e-9)


def test_values_print_with_the_digits_they_hold():
    assert pins.format_pinned("robust.ours.rs_margin_upper_pct", 954.8025) == "955"
    assert pins.format_pinned("ident.process_gain", 708.958466) == "709.0"
    assert pins.format_pinned("ident.time_constant", 0.05220685) == "0.05221"
    assert pins.format_pinned("ff.numerator_s2", 20.25) == "20.2500"
    assert pins.format_pinned("robust.printed.rs_critical_frequency_rad_s", 48.98) == "49.0"
    assert pins.format_pinned("exp.amplitude_ratio_12Hz", math.nan) == "nan"


def test_every_lesson_value_is_pinned_and_the_reference_sits_on_its_pin():
    """The numbers the pages' lessons rest on (fes.book.lessons) are pinned like the claims:
    every one has a pin, the reference data give it, and a move of REGRESSION fails it."""
    from fes.book import lessons
    from fes.book.pages import pinned as page_lessons

    pinned = lessons.pinned()
    assert set(pinned) == {lesson.key for lesson in lessons.LESSONS}
    values = page_lessons.lesson_values(data.load(data.DEFAULT_DATA_DIR))
    assert set(values) == set(pinned)
    for key, value in values.items():
        assert lessons.problem(key, value, pinned) is None, lessons.problem(key, value, pinned)
        moved = value * (1 + pins.REGRESSION) if value else pins.REGRESSION
        assert lessons.problem(key, moved, pinned) is not None, key
