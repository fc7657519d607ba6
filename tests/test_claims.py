"""fes.claims: the registry, the comparison and the check."""

from __future__ import annotations

import pytest

from fes import claims, data, pipeline


def Claim(*arguments, **keywords) -> claims.Claim:
    """A registry entry for these tests: independent unless the test says otherwise."""
    keywords.setdefault("basis", "independent")
    return claims.Claim(*arguments, **keywords)


def test_ids_are_unique_and_values_named():
    ids = [claim.id for claim in claims.CLAIMS]
    assert len(ids) == len(set(ids))
    for claim in claims.CLAIMS:
        assert claim.where and claim.quantity and claim.value


def test_registry_lists_the_issue_2_claims():
    ids = set(claims.claims_by_id())
    for needed in ["ident.process_gain", "ident.time_constant", "ident.vaf", "ident.damping",
                   "ident.inertia", "req.force_at_speed", "req.tracking_error", "req.bandwidth",
                   "req.steady_state_error", "design.printed.closed_loop_hinf_norm",
                   "design.ours.gain_margin_dB", "design.printed.phase_margin_deg",
                   "design.ours.bandwidth_Hz", "design.prefilter_rate",
                   "robust.printed.rs_margin_lower_pct", "robust.ours.rs_margin_upper_pct",
                   "robust.printed.rs_critical_frequency_rad_s", "robust.ours.rp_margin_pct",
                   "robust.printed.rp_worst_gain", "robust.ours.rp_critical_frequency_rad_s",
                   "ff.numerator_s2", "ff.constant", "sim.step_overshoot",
                   "sim.step_settling_time", "sim.disturbance_deviation",
                   "sim.disturbance_recovery", "exp.disturbance_recovery",
                   "sim.feedforward_5mm", "exp.amplitude_ratio_12Hz"]:
        assert needed in ids, needed


@pytest.mark.parametrize("printed, half_unit", [("0.9807", 5e-5), ("10.3", 0.05), ("951", 0.5),
                                                ("7.92e-5", 5e-8), ("0.0015", 5e-5)])
def test_tolerance_follows_printed_precision(printed, half_unit):
    assert claims.printed_half_unit(printed) == pytest.approx(half_unit)


def test_comparisons():
    equal = Claim("x", "eq. 1", "q", "dB", "10.3", "v")
    assert equal.agrees(10.34) and not equal.agrees(10.36)
    at_most = Claim("y", "eq. 1", "q", "%", "10", "v", relation="<=")
    assert at_most.agrees(9.9) and not at_most.agrees(10.1)
    at_least = Claim("z", "eq. 1", "q", "Hz", "10", "v", relation=">=")
    assert at_least.agrees(11.1) and not at_least.agrees(9.0)


def test_a_differs_claim_needs_its_reason():
    with pytest.raises(ValueError):
        Claim("x", "eq. 1", "q", "", "1", "v", status="differs")
    with pytest.raises(ValueError):
        Claim("x", "eq. 1", "q", "", "1", "v", relation="~")


def test_evaluate_outcomes():
    registry = (Claim("a", "w", "q", "", "1.0", "a", status="reproduced"),
                Claim("b", "w", "q", "", "1.0", "b", status="differs", note="why"),
                Claim("c", "w", "q", "", "1.0", "c"))
    ledger = claims.evaluate({"a": 1.02, "b": 2.0}, reference=True, claims=registry)
    assert [r.outcome for r in ledger.results] == ["reproduced", "differs", "pending"]
    claims.check(ledger)
    other_rig = claims.evaluate({"a": 5.0, "b": 2.0}, reference=False, claims=registry)
    assert [r.outcome for r in other_rig.results] == ["n/a", "n/a", "pending"]
    claims.check(other_rig)
    assert other_rig.counts() == {"reproduced": 0, "consistent": 0, "differs": 0, "pending": 1,
                                  "n/a": 2, "no data": 0, "invalid": 0}
    without_logs = claims.evaluate({"a": 5.0}, reference=False, claims=registry, no_data=("b",))
    assert [r.outcome for r in without_logs.results] == ["n/a", "no data", "pending"]
    claims.check(without_logs)


def test_consistent_needs_the_interval_to_meet_the_printed_range():
    """``consistent``: ours differs, but the value's range over the lead interval meets the
    thesis value read to its printed precision (1.0 stands for 0.95-1.05)."""
    registry = (Claim("a", "w", "q", "", "1.0", "a", status="consistent", note="why"),
                Claim("b", "w", "q", "", "1.0", "b", status="differs", note="why"),
                Claim("c", "w", "q", "", "1.0", "c", status="differs", note="why"))
    values = {"a": 1.2, "a@lead_min": 1.04, "a@lead_max": 1.3,
              "b": 1.2, "b@lead_min": 1.06, "b@lead_max": 1.3,
              "c": 1.2}
    ledger = claims.evaluate(values, reference=True, claims=registry)
    assert [r.outcome for r in ledger.results] == ["consistent", "differs", "differs"]
    assert ledger.results[0].interval == (1.04, 1.3) and ledger.results[2].interval is None
    assert ledger.records()[0]["interval"] == [1.04, 1.3]
    assert claims.pin_entries(ledger.results[0]) == {"a": 1.2, "a@low": 1.04, "a@high": 1.3}
    with pytest.raises(AssertionError, match="expected consistent, got differs"):
        claims.check(claims.evaluate({**values, "a@lead_min": 1.1}, True, registry))
    with pytest.raises(ValueError, match="needs the reason"):
        Claim("x", "w", "q", "", "1", "x", status="consistent")


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
@pytest.mark.parametrize("reference", [True, False])
def test_a_value_that_is_not_finite_is_invalid_and_always_reported(bad, reference):
    registry = (Claim("a", "w", "q", "", "1.0", "a", status="reproduced"),
                Claim("b", "w", "q", "", "1.0", "b", status="differs", note="why"),
                Claim("g", "w", "q", "", "1.0", "g", relation=">=", status="reproduced"))
    ledger = claims.evaluate({"a": 1.0, "b": bad, "g": bad}, reference=reference,
                             claims=registry)
    assert [r.outcome for r in ledger.results][1:] == ["invalid", "invalid"]
    assert ledger.counts()["invalid"] == 2
    assert ledger.records()[1]["ours"] is None
    with pytest.raises(AssertionError, match="not finite"):
        claims.check(ledger)
    with pytest.raises(AssertionError, match="not finite"):
        claims.check(ledger, ["b"])


def test_check_catches_regressions_and_stale_statuses():
    registry = (Claim("a", "w", "q", "", "1.0", "a", status="reproduced"),
                Claim("c", "w", "q", "", "1.0", "c"))
    with pytest.raises(AssertionError, match="a .*expected reproduced, got differs"):
        claims.check(claims.evaluate({"a": 1.2}, True, registry))
    with pytest.raises(AssertionError, match="expected pending, got reproduced"):
        claims.check(claims.evaluate({"a": 1.0, "c": 1.0}, True, registry))
    with pytest.raises(AssertionError, match="expected reproduced, got pending"):
        claims.check(claims.evaluate({}, True, registry))
    with pytest.raises(KeyError):
        claims.check(claims.evaluate({}, True, registry), ["nope"])


@pytest.mark.slow
def test_reference_ledger_is_as_the_registry_expects():
    rig = data.load()
    ledger = pipeline.ledger(rig)
    claims.check(ledger)
    kp = ledger["ident.process_gain"].ours
    tp = ledger["ident.time_constant"].ours
    assert ledger["ident.damping"].ours == pytest.approx(1.1 / kp)
    assert ledger["ident.inertia"].ours == pytest.approx(tp * 1.1 / kp)
    assert all(result.outcome != "pending" for result in ledger.results)


def test_records_have_the_report_fields():
    record = pipeline.ledger(data.load()).records()[0]
    assert {"id", "where", "quantity", "unit", "thesis", "ours", "tolerance", "status",
            "note"} <= set(record)


def test_a_value_that_drifts_from_its_pin_fails_whatever_its_status(monkeypatch):
    registry = (Claim("ident.a", "w", "q", "", "1.0", "a", status="differs", note="why",
                      basis="independent"),)
    monkeypatch.setattr(claims, "pinned_values", lambda: {"ident.a": 2.0})
    monkeypatch.setattr(claims, "CLAIMS", registry)
    claims.check(claims.evaluate({"a": 2.0}, True, registry))
    # Within the tolerance of its numerics (fitted: 3e-5 relative) it holds, beyond it fails.
    claims.check(claims.evaluate({"a": 2.0 * (1 + 2e-5)}, True, registry))
    with pytest.raises(AssertionError, match="against the pinned 2.0 .fitted: tolerance 3e-05"):
        claims.check(claims.evaluate({"a": 2.0 * (1 + 4e-5)}, True, registry))
    # Another rig's values are not pinned.
    claims.check(claims.evaluate({"a": 5.0}, False, registry))


def test_every_claim_has_a_basis_and_the_headline_counts_only_independent_agreement():
    assert all(claim.basis in claims.BASES for claim in claims.CLAIMS)
    assert all(claim.basis_note for claim in claims.CLAIMS
               if claim.basis in ("calibrated", "construction"))
    registry = (Claim("a", "w", "q", "", "1.0", "a", status="reproduced",
                             basis="construction", basis_note="set to the thesis's value"),)
    ledger = claims.evaluate({"a": 1.0}, True, registry)
    assert "independent: 0 of 0 reproduced" in claims.basis_headline(ledger.records())
    assuming = (Claim("b", "w", "q", "", "1.0", "b", status="reproduced",
                      assumes="our position controller"),)
    text = claims.basis_headline(claims.evaluate({"b": 1.0}, True, assuming).records())
    assert "independent: 0 of 1 reproduced (and 1 more that rest on our position loop)" in text
    assert ledger.records()[0]["basis"] == "construction"


def test_the_pins_are_current():
    """The pinned values are the ones the code computes now (tools/pin_values.py)."""
    from fes import data, pipeline

    ledger = pipeline.ledger(data.load())
    pins = claims.pinned_values()
    assert {key for r in ledger.results for key in claims.pin_entries(r)} == set(pins)
    claims.check(ledger)


def test_the_verdicts_follow_the_written_rule():
    from fes import verdicts

    ledger = pipeline.ledger(data.load())
    table = verdicts.thesis_conclusions(ledger)
    ids = claims.claims_by_id()
    assert all(claim in ids for v in table for claim in v.claims)
    assert len(table) == len(verdicts.CONCLUSIONS)
    for verdict in table:
        results = [ledger[claim_id] for claim_id in verdict.claims]
        deciding = [r for r in results if r.claim.basis in verdicts.DECIDING_BASES
                    and r.outcome in ("reproduced", "differs")]
        expected = ("not supported" if any(r.outcome == "differs" for r in deciding) else
                    "supported" if deciding else "cannot tell")
        assert verdict.verdict == expected, verdict
    # The rule on made-up results: one differing independent claim refutes; calibrated ones
    # cannot decide; the position loop is named.
    made = claims.evaluate({"a": 1.0, "b": 2.0}, True, (
        Claim("a", "w", "q", "", "1.0", "a", status="reproduced", assumes="our loop"),
        Claim("b", "w", "q", "", "1.0", "b", status="differs", note="n", basis="calibrated",
              basis_note="fixed by it")))
    assert verdicts.verdict_of((made["a"],))[:2] == ("supported", ("our position loop",))
    assert verdicts.verdict_of((made["b"],))[0] == "cannot tell"
    assert verdicts.verdict_of(tuple(made.results))[0] == "supported"


def test_derived_basis_applies_the_rule_in_its_order():
    claim = Claim("x", "section 4.6", "q", "", "1", "x")
    rule = claims.derived_basis
    assert rule(claim, {"synthetic logs"}, True, False, False, False) == "synthetic bench"
    assert rule(claim, {"synthetic logs", "thesis"}, True, True, False, False) == "construction"
    requirement = Claim("r", "section 3.1.2", "q", "", "1", "r")
    assert rule(requirement, {"ours", "recovered"}, False, False, False, True) == "requirement"
    assert rule(claim, {"thesis", "recovered"}, False, False, True, False) == "calibrated"
    assert rule(claim, {"ours", "recovered"}, False, False, False, True) == "calibrated"
    assert rule(claim, {"thesis", "recovered"}, False, False, False, False) == "construction"
    assert rule(claim, {"ours", "recovered"}, False, False, False, False) == "independent"


def test_the_stage_graph_reaches_inputs_only():
    for prefix, node in pipeline.VALUE_NODES:
        assert node in pipeline.STAGE_GRAPH, (prefix, node)
    for name, node in pipeline.STAGE_GRAPH.items():
        assert all(read in pipeline.STAGE_GRAPH or read in pipeline.INPUTS for read in node.reads)
    printed = pipeline.provenance("design.printed.gain_margin_dB")
    assert printed.kinds == {"thesis", "recovered"}
    assert "ours" in pipeline.provenance("design.ours.gain_margin_dB").kinds
    assert pipeline.provenance("exp.amplitude_ratio_12Hz").reads_logs
    with pytest.raises(KeyError):
        pipeline.provenance("nothing.computes.this")


@pytest.mark.slow
def test_every_declared_basis_is_the_one_the_stage_graph_gives():
    """Walk the stage graph from each claim's value to its inputs and apply the written rule
    (claims.BASIS_RULE), with the outcomes over the leads the reconstruction searched."""
    rig = data.load()
    changes = pipeline.outcome_changes_over_prior_range(rig)
    targets = {"design.printed.gain_margin_dB", "design.printed.phase_margin_deg"}
    wrong = []
    for claim in claims.CLAIMS:
        found = pipeline.provenance(claim.value)
        derived = claims.derived_basis(claim, found.kinds, found.reads_logs,
                                       found.estimates_truth, claim.id in targets,
                                       changes[claim.id])
        if derived != claim.basis:
            wrong.append(f"{claim.id}: declared {claim.basis}, the graph gives {derived} "
                         f"(reads {sorted(found.inputs)}; outcome changes over the search range: "
                         f"{changes[claim.id]})")
    assert not wrong, "\n".join(wrong)


def test_each_computation_counts_once():
    by_value: dict[str, list[claims.Claim]] = {}
    for claim in claims.CLAIMS:
        by_value.setdefault(claim.value, []).append(claim)
    ids = claims.claims_by_id()
    for value, sharing in by_value.items():
        counted = [claim for claim in sharing if not claim.counted_in]
        assert len(counted) == 1, (value, [claim.id for claim in sharing])
        assert all(ids[claim.counted_in].value == value for claim in sharing if claim.counted_in)
    # No two counted claims give the same number from different keys (one computation twice),
    # bar counts and exact zeros, which can coincide.
    # Equal by coincidence, not one computation: each of these takes the larger of the 5 mm and
    # 10 mm moves' values, which on the reference is one of them.
    coincidences = {frozenset({"req.tracking_error", "sim.disturbance_deviation"}),
                    frozenset({"sim.feedforward_highly_eliminated", "sim.feedforward_10mm"})}
    ledger = pipeline.ledger(data.load())
    seen: dict[float, str] = {}
    for result in ledger.results:
        if result.claim.counted_in or result.ours is None or float(result.ours).is_integer():
            continue
        key = round(result.ours, 9)
        assert key not in seen or frozenset({seen[key], result.claim.id}) in coincidences, (
            seen.get(key), result.claim.id, result.ours)
        seen[key] = result.claim.id


def test_no_headline_value_lies_outside_its_interval():
    ledger = pipeline.ledger(data.load())
    outside = [(r.claim.id, r.ours, r.interval) for r in ledger.results
               if r.interval is not None and not r.interval[0] <= r.ours <= r.interval[1]]
    assert not outside
    assert sum(r.interval is not None for r in ledger.results) >= 20
    # 'consistent' only where the interval is wider than the calibration that built it: never for
    # the margins the reconstruction reads.
    for claim_id in ("design.printed.gain_margin_dB", "design.printed.phase_margin_deg"):
        assert ledger[claim_id].outcome == "reproduced"
        assert ledger[claim_id].claim.basis == "calibrated"


def test_no_recovery_time_is_set_by_one_sample():
    values = pipeline.compute_values(data.load(), ("exp",))
    assert values["exp.recovery_largest_sample_change_pct"] <= 20.0
