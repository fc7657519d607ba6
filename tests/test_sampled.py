"""fes.design.sampled: the sampled loop with computation delay (section 4.8) on the reference data."""

from __future__ import annotations

import numpy as np
import pytest

from fes import data, pipeline
from fes.book import lessons
from fes.design import sampled, synthesis


@pytest.fixture(scope="module")
def rig():
    return data.load()


@pytest.fixture(scope="module")
def ours(rig):
    return pipeline.designs(rig).ours


@pytest.fixture(scope="module")
def delays(rig, ours):
    return sampled.sampled_delays(ours.plant, ours.controller, rig.constants.sample_time_s,
                                  ours.analysis.margins.delay_margin_s)


def test_sampled_delays_sweeps_every_delay_and_survives_two_samples(delays, rig, ours):
    assert list(delays.rows) == list(range(sampled.SWEPT_SAMPLES))
    assert lessons.problem("robust.delay.samples_survived", delays.survived) is None
    assert delays.survived == 2 and delays.failed == 3 and delays.shown == 2
    assert [row["stable"] for row in delays.rows.values()] == [True] * 3 + [False] * 3
    assert delays.sample_time_s == rig.constants.sample_time_s
    assert delays.delay_margin_s == ours.analysis.margins.delay_margin_s
    # The continuous delay margin lies within the hold's half sample of the samples survived.
    samples = delays.delay_margin_s / delays.sample_time_s
    assert delays.survived + 0.5 < samples < delays.survived + 1.5


def test_sampled_delays_rows_are_the_sampled_margins_and_poles(delays, rig, ours):
    discrete = synthesis.sampled_controller(ours.controller, rig.constants.sample_time_s)
    for samples, row in delays.rows.items():
        margins = sampled.sampled_margins(ours.plant, discrete, samples)
        poles = sampled.closed_loop_poles(ours.plant, discrete, samples)
        assert row["gain margin (dB)"] == margins.gain_margin_dB
        assert row["phase margin (deg)"] == margins.phase_margin_deg
        assert row["largest closed-loop |z|"] == float(np.max(np.abs(poles)))
        assert row["stable"] == (row["largest closed-loop |z|"] < 1.0)
    phase = [row["phase margin (deg)"] for row in delays.rows.values()][:3]
    assert np.all(np.diff(phase) < 0), "each sample of delay costs phase margin"


def test_sampled_delays_with_a_slower_sample_survives_fewer_samples(rig, ours):
    slow = sampled.sampled_delays(ours.plant, ours.controller, 2 * rig.constants.sample_time_s,
                                  ours.analysis.margins.delay_margin_s)
    assert slow.survived < 2 and slow.failed == slow.survived + 1


def test_sampled_delays_failed_and_shown_at_the_ends():
    never = sampled.SampledDelays({d: {"stable": False} for d in range(6)}, -1, 1e-3, 0.0)
    assert never.failed == 0 and never.shown == 0
    always = sampled.SampledDelays({d: {"stable": True} for d in range(6)}, 5, 1e-3, 1.0)
    assert always.failed == 5 and always.shown == 5
