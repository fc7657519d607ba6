"""The design explorer (section 4.9): the same design as chapter 4, fast enough for a slider."""

import statistics

import numpy as np
import pytest

from fes import choices, data, explore, model, pipeline, plots


@pytest.fixture(scope="module")
def arguments():
    rig = data.load()
    plants = pipeline.plants(rig)
    return (plants.ours, model.force_plant_tf(plants.ours), plants.uncertainty,
            choices.thesis_weights())


def test_thesis_tuning_gives_the_chapter_4_design(arguments):
    result = explore.explore(*arguments, explore.Tuning())
    ours = pipeline.designs(data.load()).ours.analysis
    assert result.feasible and result.stable
    assert result.margins.gain_margin_dB == pytest.approx(ours.margins.gain_margin_dB, abs=0.02)
    assert result.margins.phase_margin_deg == pytest.approx(ours.margins.phase_margin_deg,
                                                            abs=0.02)
    assert result.bandwidth_Hz == pytest.approx(ours.bandwidth_Hz, abs=0.02)
    design = pipeline.designs(data.load()).ours
    from fes import freq, loop

    omega = freq.frequency_grid(1e-1, 1e4, 8000)
    omega_b = loop.bandwidths(omega, freq.siso_response(design.plant, omega)
                              * freq.siso_response(design.controller, omega),
                              np.ones_like(omega)).sensitivity_Hz
    assert result.sensitivity_bandwidth_Hz == pytest.approx(omega_b, rel=1e-3)
    assert np.isnan(explore.explore(*arguments, explore.Tuning(gamma=0.3)).sensitivity_bandwidth_Hz)


def test_mu_bracket_contains_the_full_analysis(arguments):
    low, high = explore.explore(*arguments, explore.Tuning()).rs_margin_bracket_pct
    stability = pipeline.robustness(data.load(), "ours").stability
    assert low <= stability.margin_lower_pct
    assert stability.margin_upper_pct <= high * 1.01


def test_weights_bound_their_maps(arguments):
    """Every closed-loop map lies under gamma / |W| (eq. 4.7) for a feasible tuning."""
    for tuning in explore.presets(0.9807).values():
        result = explore.explore(*arguments, tuning)
        assert result.feasible
        for values, key in ((result.sensitivity, "W1"), (result.control_sensitivity, "W2"),
                            (result.complementary, "W3")):
            assert np.all(np.abs(values) <= result.bounds[key] * (1 + 1e-6)), (tuning, key)


def test_gamma_below_the_optimum_has_no_controller(arguments):
    optimal = pipeline.designs(data.load()).optimal.gamma
    assert not explore.explore(*arguments, explore.Tuning(gamma=0.95 * optimal)).feasible
    assert explore.explore(*arguments, explore.Tuning(gamma=1.05 * optimal)).feasible


def test_scaled_weights():
    base = choices.thesis_weights()
    scaled = explore.Tuning(w1_gain=2.0, w3_gain=0.5).weights(base)
    assert float(scaled.W1.dcgain()) == pytest.approx(2 * float(base.W1.dcgain()))
    assert float(scaled.W3.dcgain()) == pytest.approx(0.5 * float(base.W3.dcgain()))
    assert scaled.prefilter is base.prefilter


@pytest.mark.slow
def test_panel_redraws_on_every_slider_move(arguments, timings):
    live = explore.panel(*arguments)
    first = live.widget.children[-1].value
    for gamma in (1.2, 1.5, 2.0, 0.3, 0.9807):
        live.set(gamma=gamma)
    live.set(w1_gain=2.0)
    assert len(live.timings_ms) == 1 + 6
    assert live.widget.children[-1].value != first
    assert live.widget.children[-1].value[:8] == b"\x89PNG\r\n\x1a\n"
    compute = statistics.median(t[0] for t in live.timings_ms[1:])
    draw = statistics.median(t[1] for t in live.timings_ms[1:])
    timings["design panel update"] = (f"{compute:.0f} ms design and analysis + {draw:.0f} ms "
                                      "drawing (median of 6 slider moves)")
    live.widget.close_all()


def test_live_figure_gives_a_png_of_its_full_size_with_every_point(arguments):
    """The blitted panel image is a PNG of the whole figure, drawn from the full grid."""
    result = explore.explore(*arguments, explore.Tuning(gamma=1.2))
    live = plots.exploration(result, live=True)
    image = plots.exploration_png(live)
    assert image[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = live.figure.canvas.get_width_height()
    assert (width, height) == (int(12.0 * live.figure.dpi), int(3.9 * live.figure.dpi))
    assert live.lines["S"].get_xdata().size == result.omega_rad_s.size
