"""fes.prose: sentences chosen from the numbers, on their own and on the reference rig (the rig
matrix of tests/test_rigs.py and the lab of tests/test_book.py run the same checks)."""

from __future__ import annotations

import dataclasses

import pytest

from fes import data, pipeline, prose, requirements
from fes.requirements import RequirementResult
from sentences import check_sentences


@pytest.mark.parametrize("frequency, words", [(8.03, "inside the 10 Hz band"),
                                              (15.78, "above the 10 Hz band"),
                                              (10.05, "at the edge of the 10 Hz band")])
def test_band_position(frequency, words):
    assert prose.band_position(frequency, 10.0).startswith(words)


@pytest.mark.parametrize("ratio, words", [(0.66, "cuts the largest deviation to 0.66 of its value"),
                                          (2.52, "multiplies the largest deviation by 2.52"),
                                          (1.004, "leaves the largest deviation about unchanged")])
def test_scaling(ratio, words):
    assert prose.scaling(ratio).startswith(words)


def test_trend_between_and_compared():
    assert prose.trend(9.31, 6.69) == "shrink" and prose.trend(6.69, 9.31, plural=False) == "grows"
    assert prose.trend(1.0, 1.005) == "stay about the same"
    assert prose.between(0.682, 0.679, 0.686) == "lies between the two"
    assert prose.between(0.742, 0.679, 0.686) == "lies above both"
    assert prose.between(0.6, 0.686, 0.679) == "lies below both"
    assert prose.compared(10.0, 20.0) == "does better than"
    assert prose.compared(20.0, 10.0) == "does worse than"


def test_requirement_verdicts_follow_the_slack():
    bandwidth = requirements.thesis_requirements().bandwidth
    error = requirements.thesis_requirements().max_force_error
    assert prose.requirement_verdict(RequirementResult(bandwidth, 10.16, True)) == "met narrowly"
    assert prose.requirement_verdict(RequirementResult(bandwidth, 11.4, True)) == (
        "met with room to spare")
    assert prose.requirement_verdict(RequirementResult(bandwidth, 9.0, False)) == "not met"
    assert prose.requirement_verdict(RequirementResult(error, 34.3, True)) == (
        "met with room to spare")
    text = prose.requirements_sentence([RequirementResult(bandwidth, 10.16, True),
                                        RequirementResult(error, 34.3, True)])
    assert text.startswith("met with room to spare: largest force error")
    assert "met narrowly: force bandwidth" in text and "10.2 Hz against at least 10 Hz" in text


def test_the_summary_reads_the_bandwidth_by_both_readings():
    """A first crossing 14 % above the bound is "room to spare" alone; beside a ratio within 5 %
    of 1/sqrt(2) at the required frequency, the summary says so instead."""
    bandwidth = requirements.thesis_requirements().bandwidth
    error = requirements.thesis_requirements().max_force_error
    results = [RequirementResult(bandwidth, 11.4, True), RequirementResult(error, 34.3, True)]
    text = prose.requirements_summary(results, 0.724)
    assert text.startswith("met with room to spare: largest force error")
    assert "force bandwidth" not in text.split(";")[0]
    assert "met by the first crossing (11.4 Hz against at least 10 Hz)" in text
    assert "ratio 0.724 meets the 1/√2 line with little to spare" in text
    assert "misses the 1/√2 line clearly" in prose.requirements_summary(results, 0.5)
    assert prose.requirements_summary(results[1:], 0.724) == prose.requirements_sentence(
        results[1:])


def test_robust_performance_from_both_bounds():
    assert "meets robust performance" in prose.robust_performance(101.2, 0.97)
    assert "misses robust performance" in prose.robust_performance(95.0, 1.06)
    assert "on the edge" in prose.robust_performance(99.77, 0.998)


def test_the_sample_rate_sentence_names_the_thesis_and_the_rigs_rate():
    at_1k = prose.sample_rate_sentence(1000.0, 1000.0, 11.0, 4.0)
    assert at_1k.startswith('"1000 Hz is high enough" (the thesis, of its bench) holds')
    assert "for the margins:" in at_1k
    at_1500 = prose.sample_rate_sentence(1500.0, 1000.0, 20.0, 4.8 * 1.5)
    assert "this rig's 1500 Hz" in at_1500 and "does not hold for the margins" in at_1500


def test_nyquist_fraction_follows_the_rate():
    assert prose.nyquist_fraction(1000.0, 0.1) == "a tenth of the Nyquist frequency (50 Hz)"
    assert prose.nyquist_fraction(1500.0, 0.1) == "a tenth of the Nyquist frequency (75 Hz)"


def test_the_spring_sentence_follows_rig_toml():
    reference = data.load().constants
    assert "never measured" in prose.spring_caveat(reference)
    field = "spring_constant_N_per_m"
    measured = dataclasses.replace(reference, synthetic=False, sources={
        **reference.sources, field: "measured: static load test"})
    assert "was measured" in prose.spring_caveat(measured)
    assumed = dataclasses.replace(measured, assumed=frozenset({field}))
    assert "assumed" in prose.spring_caveat(assumed)
    virtual = dataclasses.replace(measured, synthetic=True)
    assert "virtual rig's truth" in prose.spring_caveat(virtual)


def test_the_reference_rigs_sentences_agree_with_its_numbers():
    rig = data.load()
    said = check_sentences(rig, pipeline.compute_values(rig), pipeline.requirement_results(rig))
    assert said["resonance_band"].startswith("inside the 10 Hz band")
    assert said["sample_rate"].startswith('"1000 Hz is high enough" (the thesis')
    assert said["feedforward_5mm"].startswith("cuts")
