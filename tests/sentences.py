"""The computed sentences of a rig (fes.prose.sentences), each checked against its numbers.

Shared by the rig matrix (tests/test_rigs.py), the reference (tests/test_prose.py) and the lab's
book (tests/test_book.py): every sentence that compares, ranks, gives a direction or a verdict
must say what the values say.
"""

from __future__ import annotations

import math
from typing import Mapping

from fes import data, prose
from fes.data import RigData


def thesis_sample_rate_Hz() -> float:
    """The thesis's sample rate, from the reference folder's rig.toml."""
    return data.read_constants(data.DEFAULT_DATA_DIR / data.RIG_FILE)[0].sample_rate_Hz


def check_sentences(rig: RigData, values: Mapping[str, float], results) -> dict[str, str]:
    """Assert every computed sentence of ``rig`` against ``values``; return them."""
    v = values
    bound = rig.requirements.bandwidth.bound
    said = prose.sentences(v, rig.constants, results, bound, thesis_sample_rate_Hz())

    # "inside / above the 10 Hz band the bench must cover"
    f_n = v["model.natural_frequency_Hz"]
    assert said["resonance_band"].startswith(
        "at the edge of" if math.isclose(f_n, bound, rel_tol=prose.SAME)
        else "inside" if f_n < bound else "above"), (f_n, bound, said["resonance_band"])
    assert f"{bound:g} Hz" in said["resonance_band"]

    # "1000 Hz is high enough": the thesis's claim, named as the thesis's; which half holds
    rate = rig.constants.sample_rate_Hz
    delay_deg = math.degrees(v["design.ours.gain_crossover_rad_s"] / rate)
    sentence = said["sample_rate"]
    assert "the thesis" in sentence.lower()
    assert (f"this rig's {rate:g} Hz" in sentence) is (rate != thesis_sample_rate_Hz())
    assert ("does not hold for the margins" in sentence) is (delay_deg > prose.DELAY_MATTERS_DEG)

    # "cuts / multiplies the largest deviation"
    ratio = v["sim.feedforward_5mm_deviation_ratio"]
    expected = ("leaves" if math.isclose(ratio, 1.0, rel_tol=prose.SAME)
                else "cuts" if ratio < 1.0 else "multiplies")
    assert said["feedforward_5mm"].startswith(expected), (ratio, said["feedforward_5mm"])
    assert f"{ratio:.2f}" in said["feedforward_5mm"]

    # robust performance: met / missed / on the edge, from the two bounds
    margin, gain = v["robust.ours.rp_margin_pct"], v["robust.ours.rp_worst_gain"]
    verdict = said["robust_performance"]
    assert ("meets robust performance" in verdict) is (margin >= 100.0)
    assert ("misses robust performance" in verdict) is (margin < 100.0 and gain > 1.0)
    assert ("on the edge" in verdict) is (margin < 100.0 and gain <= 1.0)
    assert ("one on each side" in said["bounds_sides"]) is (margin < 100.0 and gain <= 1.0)

    # the requirements: each in the group its value puts it in
    groups = said["requirements"]
    for result in results:
        r = result.requirement
        slack = (result.ours - r.bound) if r.relation == ">=" else (r.bound - result.ours)
        group = ("not met" if slack < 0 else "met with room to spare"
                 if slack > prose.ROOM * abs(r.bound) else "met narrowly")
        start = groups.index(group + ":")
        end = min([groups.index(other + ":", start + 1) for other in
                   ("met with room to spare", "met narrowly", "not met")
                   if groups.find(other + ":", start + 1) > 0] or [len(groups)])
        assert r.description in groups[start:end], (r.key, group, groups)

    # the spring: never measured only where rig.toml says inferred; measured where it is
    origin = prose.constant_origin(rig.constants, "spring_constant_N_per_m")
    caveat = said["spring_caveat"]
    assert ("never measured" in caveat) is (origin == "inferred")
    assert ("was measured" in caveat) is (origin == "measured")
    assert ("assumed" in caveat) is (origin == "assumed")
    if rig.is_reference:
        assert origin == "inferred"

    # one sample of delay: the gain margin grows or shrinks as the values say
    before, after = v["loop.sampled.gain_margin_dB"], v["loop.sampled_delayed.gain_margin_dB"]
    assert said["delay_trend"] == ("stays about the same" if math.isclose(
        before, after, rel_tol=prose.SAME) else "grows" if after > before else "shrinks")
    assert f"{after:.2f} dB" in said["sampled_loop"]

    # one Kp: the design's model and the thesis-structure fit, each named
    if rig.identification:
        models = said["identified_models"]
        assert f"Kp = {v['ident.process_gain_rad_per_A_s']:.2f}" in models
        assert f"Kp = {v['ident.linear.process_gain_rad_per_A_s']:.2f}" in models
        assert models.index("the model the design uses") < models.index("eq. 3.23")
    return said
