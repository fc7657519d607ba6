"""Rigs unlike the thesis's: a spread of virtual rigs, each through ``python -m fes report --json``.

The matrix spans the range a lab's bench may have: process gain 300-1500 rad/(A s), time constant
0.02-0.2 s, spring 100-600 N/mm, force-part lead 4-10 mm and sample rate 1-2 kHz (1.5 kHz, whose
sample time is no short decimal, included); ``tests/test_book.py`` builds the whole book on a
fourth (Kp 1500, Tp1 0.2 s, 100 N/mm, 4 mm, 2 kHz) brought in from a lab's own exports. Each rig
here is made with its experiments, as a lab would make them, and must give a complete report: every value finite, a statement of what its
design can and cannot meet, and its own identification. Some of these rigs cannot meet the
thesis's weights (their optimal gamma is above 1); they must still get a design.
"""

from __future__ import annotations

import json
import math

import pytest

from fes import cli, data, pipeline
from sentences import check_sentences

RIGS = {
    # name: (seed, Kp, Tp1, spring N/mm, lead mm, sample rate Hz)
    "slow, soft, long lead": (11, 300.0, 0.2, 100.0, 10.0, 1000.0),
    "fast, stiff, short lead, 2 kHz": (12, 1500.0, 0.02, 600.0, 4.0, 2000.0),
    "middle, 1.5 kHz": (15, 1000.0, 0.1, 400.0, 8.0, 1500.0),
}


def run(capsys, *arguments: str) -> tuple[int, str, str]:
    capsys.readouterr()
    status = cli.main(list(arguments))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(RIGS))
def test_a_rig_unlike_the_thesis_gets_a_complete_report(name, tmp_path, capsys, timings):
    seed, kp, tp, spring, lead, rate = RIGS[name]
    folder = tmp_path / "rig"
    status, _, err = run(capsys, "rig", "--out", str(folder), "--seed", str(seed),
                         "--kp", str(kp), "--tp", str(tp), "--spring", str(spring),
                         "--lead", str(lead), "--rate", str(rate))
    assert status == 0, err
    status, out, err = run(capsys, "report", "--data", str(folder), "--json")
    assert status == 0, err
    assert "Traceback" not in err
    document = json.loads(out)  # strict JSON: a non-finite number would not parse as one
    values = document["values"]
    assert document["invalid_values"] == []
    assert all(value is not None and math.isfinite(value) for value in values.values())
    # Not the thesis reference: every claim is computed and reads n/a.
    assert document["data"]["reference"] is False
    assert {claim["status"] for claim in document["claims"]} == {"n/a"}

    # Its own rig: the sample rate, the identification and the constants are its own.
    assert document["data"]["sample_rate_Hz"] == rate
    assert values["ident.process_gain_rad_per_A_s"] == pytest.approx(kp, rel=0.03)
    assert values["ident.process_time_constant_s"] == pytest.approx(tp, rel=0.05)
    assert values["params.spring_constant_N_per_m"] == pytest.approx(spring * 1e3)
    assert values["params.lead_m"] == pytest.approx(lead * 1e-3)

    # What its design can and cannot meet, said in one line, and the design it gets either way.
    design = document["design"]
    met = values["design.ours.closed_loop_hinf_norm"] <= 1.0
    assert design["weights_met"] is met
    assert ("NOT met" in design["statement"]) is (not met)
    if values["design.optimal.gamma"] > 0.9807:
        assert design["gamma_rule_applied"] == "fallback"
        assert values["design.ours.gamma"] == pytest.approx(1.1 * values["design.optimal.gamma"])
    assert values["design.ours.internally_stable"] == 1.0
    status, out, _ = run(capsys, "report", "--data", str(folder))
    assert status == 0 and out.splitlines()[0] == design["statement"]

    # The experiments, read on their own time base at the rig's rate.
    assert values["exp.sine_frequency_Hz"] == pytest.approx(12.0, rel=1e-4)
    assert values["exp.sine_command_amplitude_N"] == pytest.approx(100.0, rel=0.01)
    rig = data.load(folder)
    timing = pipeline.experiments(rig).timing["step_disturbance_10mm"]
    # Every computed sentence says what this rig's numbers say (tests/sentences.py).
    check_sentences(rig, values, pipeline.requirement_results(rig))
    # The bench's loop, with and without one sample of delay, under names that say so.
    for loop in ("sampled", "sampled_delayed"):
        for key in ("gain_margin_dB", "phase_margin_deg", "peak_sensitivity"):
            assert math.isfinite(values[f"loop.{loop}.{key}"])
    assert values["loop.sampled_delayed.phase_margin_deg"] < values["loop.sampled.phase_margin_deg"]
    # Both identified models, each named.
    assert [model["values"] for model in document["identification"]] == ["ident.", "ident.linear."]
    assert timing.move_time_s == pytest.approx(2.0) and timing.move_mm == pytest.approx(10.0)
    assert timing.step_time_s == pytest.approx(1.0) and timing.step_N == pytest.approx(1000.0)
    timings[f"rig matrix, {name}"] = (
        f"optimal gamma {values['design.optimal.gamma']:.3f}, ours {values['design.ours.gamma']:.3f}"
        f" ({design['gamma_rule_applied']}), GM {values['design.ours.gain_margin_dB']:.1f} dB, "
        f"PM {values['design.ours.phase_margin_deg']:.1f} deg, bandwidth "
        f"{values['design.ours.bandwidth_Hz']:.1f} Hz, unstable MC runs "
        f"{values['sim.uncertain_unstable_runs']:.0f}")
