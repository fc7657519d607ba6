"""The lessons the book teaches, as computed values: a design change that breaks one fails here.

Each test states the number a section of chapter 4 or 4.7 builds its explanation on, on the
thesis reference data (fes.cancellation, fes.sampled, fes.loop.bandwidths, the stacked weighted
maps, fes.weights.performance_weight, fes.robust.delay_robustness).
"""

from __future__ import annotations

import dataclasses

import control
import numpy as np
import pytest

from fes import cancellation, data, freq, loop, model, pipeline, robust, sampled, synthesis, weights
from fes.book import lessons


@pytest.fixture(scope="module")
def reference():
    rig = data.load(data.DEFAULT_DATA_DIR)
    return rig, pipeline.designs(rig), pipeline.plants(rig)


def test_the_resonance_is_cancelled_at_every_bound(reference):
    rig, designs, _ = reference
    ours = designs.ours
    pair = cancellation.cancelled_pair(ours.plant, ours.controller)
    assert pair.zero_gap < 1e-5 and pair.closed_loop_gap < 1e-5
    gaps = cancellation.zeros_across_gamma(ours.plant, ours.weights, [0.6, 1.5, 3.0, 10.0])
    assert np.all(gaps < 1e-5)


def test_the_input_disturbance_keeps_the_resonance_and_the_remedy_damps_it(reference):
    _, designs, _ = reference
    ours = designs.ours
    omega = freq.frequency_grid(1e-1, 1e5, 6000)
    time = np.linspace(0.0, 0.6, 6001)
    nominal = cancellation.input_disturbance(ours.plant, ours.controller, omega, time)
    assert 400 < nominal.peak_N_per_A < 520 and 45 < nominal.peak_frequency_rad_s < 60
    assert 120 < nominal.step_peak_N < 160
    study = cancellation.design_with_input_disturbance(ours.plant, ours.weights, 0.01,
                                                       designs.optimal.gamma)
    remedy = study.remedy
    assert remedy.analysis.internally_stable and study.three_block.analysis.internally_stable
    # The four-block problem contains the three-block one: its optimum cannot be lower.
    assert study.optimal_gamma > designs.optimal.gamma
    assert remedy.analysis.closed_loop_hinf_norm < remedy.gamma
    damped = cancellation.input_disturbance(ours.plant, remedy.controller, omega, time)
    alike = cancellation.input_disturbance(ours.plant, study.three_block.controller, omega, time)
    assert damped.step_peak_N < 0.5 * nominal.step_peak_N
    assert damped.step_peak_N < 0.5 * alike.step_peak_N
    assert cancellation.cancelled_pair(ours.plant, remedy.controller).closed_loop_gap > 0.5


def test_the_sampled_loop_loses_margin_to_the_hold_and_the_delay(reference):
    rig, designs, _ = reference
    ours = designs.ours
    reduced = synthesis.without_fast_state(ours.controller)
    discrete = synthesis.discretize(reduced, rig.constants.sample_time_s)
    continuous = sampled.continuous_margins(synthesis.analyse(ours.plant, reduced, ours.weights))
    held = sampled.sampled_margins(ours.plant, discrete, 0)
    delayed = sampled.sampled_margins(ours.plant, discrete, 1)
    # The same computation as the cached stage the page reads, and both on their pins.
    assert pipeline.sampled_loops(rig) == sampled.SampledLoops(continuous, held, delayed)
    for key, value in (("sampled.continuous.gain_margin_dB", continuous.gain_margin_dB),
                       ("sampled.held.gain_margin_dB", held.gain_margin_dB),
                       ("sampled.held.phase_margin_deg", held.phase_margin_deg),
                       ("sampled.delayed.gain_margin_dB", delayed.gain_margin_dB),
                       ("sampled.delayed.phase_margin_deg", delayed.phase_margin_deg),
                       ("sampled.delayed.peak_sensitivity", delayed.peak_sensitivity)):
        assert lessons.problem(key, value) is None, lessons.problem(key, value)
    assert held.gain_margin_dB < continuous.gain_margin_dB and delayed.gain_margin_dB < held.gain_margin_dB


def test_bandwidth_by_s_rewards_the_optimal_controller_and_ft_does_not(reference):
    _, designs, _ = reference
    omega = synthesis.analysis_grid()
    widths = {}
    for name in ("ours", "optimal"):
        design = designs.by_name(name)
        response = freq.siso_response(design.plant, omega) * freq.siso_response(design.controller,
                                                                                 omega)
        widths[name] = loop.bandwidths(omega, response,
                                       freq.siso_response(design.weights.prefilter, omega))
    assert abs(widths["ours"].prefilter_Hz - 7.72) < 0.01
    assert abs(widths["ours"].sensitivity_Hz - 20.9) < 0.1
    assert widths["optimal"].sensitivity_Hz > widths["ours"].sensitivity_Hz
    assert widths["optimal"].tracking_Hz < widths["ours"].tracking_Hz


def test_the_stacked_cost_peaks_where_two_maps_count(reference):
    _, designs, _ = reference
    ours = designs.ours
    omega = synthesis.analysis_grid()
    stacked = synthesis.weighted_maps(ours.plant, ours.controller, ours.weights, omega)
    peak = stacked.peak_index
    assert abs(stacked.stacked[peak] - ours.analysis.closed_loop_hinf_norm) < 1e-3
    assert 100 < omega[peak] < 130
    assert min(stacked.headroom_dB().values()) > 0.5


def test_a_weight_from_specifications_meets_them(reference):
    rig, designs, _ = reference
    chosen = designs.ours.weights
    weight = weights.performance_weight(2.0, 2 * np.pi * 10.0, 1e-4)
    template = 1 / np.abs(freq.siso_response(weight, np.array([0.0, 1e9])))
    assert np.allclose(template, [1e-4, 2.0])
    plant = designs.ours.plant
    spec = dataclasses.replace(chosen, W1=weight)
    optimal = synthesis.design_optimal(plant, spec)
    design = synthesis.design_central(plant, spec, 1.1 * optimal.gamma)
    omega = synthesis.analysis_grid()
    response = freq.siso_response(plant, omega) * freq.siso_response(design.controller, omega)
    assert np.max(np.abs(1 / (1 + response))) <= 2.0
    assert loop.bandwidths(omega, response, np.ones_like(omega)).sensitivity_Hz >= 10.0
    with pytest.raises(ValueError):
        weights.performance_weight(0.9, 10.0, 1e-3)


def test_delay_takes_most_of_the_parametric_margin(reference):
    rig, designs, plants = reference
    sample_time = rig.constants.sample_time_s
    omega = np.logspace(0, np.log10(np.pi / sample_time), 300)
    cover = robust.delay_weight(1.5 * sample_time, omega)
    assert np.all(np.abs(np.exp(-1j * omega * 1.5 * sample_time) - 1)
                  <= np.abs(freq.siso_response(cover, omega)) * (1 + 1e-12))
    result = robust.delay_robustness(plants.ours, plants.uncertainty, designs.ours.controller,
                                     cover, omega)
    assert result.margin_pct("parametric") > 500
    assert result.margin_pct("both") < result.margin_pct("delay") < 200


def test_the_lead_ratio_correction_of_the_feedforward():
    from fes import feedforward

    assert feedforward.lead_corrected(0.05, 5e-3, 4e-3) == pytest.approx(0.04)


def test_central_controllers_tend_to_the_h2_controller(reference):
    _, designs, _ = reference
    ours = designs.ours
    generalized = synthesis.generalized_plant(ours.plant, ours.weights)
    far = synthesis.analyse(ours.plant, synthesis.central_controller(generalized,
                                                                      100 * designs.optimal.gamma),
                            ours.weights)
    h2 = synthesis.analyse(ours.plant, control.h2syn(generalized, 1, 1), ours.weights)
    assert abs(far.margins.phase_margin_deg - h2.margins.phase_margin_deg) < 0.05
    assert abs(far.margins.gain_margin_dB - h2.margins.gain_margin_dB) < 0.05


def test_the_plant_poles_by_hand(reference):
    _, _, plants = reference
    p = plants.ours
    by_hand = np.roots([p.inertia_kg_m2, p.damping_N_m_s,
                        p.spring_constant_N_per_m * p.lead_m**2 / (4 * np.pi**2)])
    assert np.allclose(np.sort_complex(by_hand),
                       np.sort_complex(np.asarray(model.force_plant_tf(p).poles())))


def test_the_observer_changes_the_loop_at_the_plant_input(reference):
    from fes import simulate

    rig, _, _ = reference
    setup = pipeline.simulations(rig).setup
    kalman = pipeline.observer(rig).observer
    grid = np.logspace(-1, np.log10(0.9999 * np.pi / setup.sample_time_s), 20000)
    margins = {}
    for label, chosen in (("without", None), ("with", kalman)):
        response = simulate.plant_input_loop(setup.rig(), setup.force_controller,
                                             setup.position_controller, setup.sample_time_s, grid,
                                             force_observer=chosen)
        margins[label] = loop.stability_margins(grid, response)
    without, with_observer = margins["without"], margins["with"]
    # The loop at the plant input without the observer is chapter 4's sampled loop.
    held = pipeline.sampled_loops(rig).held
    assert abs(without.phase_margin_deg - held.phase_margin_deg) < 0.1
    assert abs(without.gain_margin_dB - held.gain_margin_dB) < 0.05
    assert with_observer.gain_crossover_rad_s < 0.7 * without.gain_crossover_rad_s
    assert abs(with_observer.phase_margin_deg - 44.6) < 0.2


def test_a_detuned_cancellation_keeps_the_models_damping(reference):
    """With B halved the closed-loop pair sits at the controller's zeros (high loop gain), not at
    the lighter true plant pole, and keeps about the model's damping (chapter 4, B / 2)."""
    rig, designs, plants = reference
    lighter = model.force_plant_tf(dataclasses.replace(
        plants.ours, damping_N_m_s=0.5 * plants.ours.damping_N_m_s))
    pair = cancellation.cancelled_pair(lighter, designs.ours.controller)

    def zeta(pole: complex) -> float:
        return -pole.real / abs(pole)

    assert pair.pinned_gap < 0.2 * pair.closed_loop_gap
    assert zeta(pair.closed_loop_pole) == pytest.approx(zeta(pair.controller_zero), rel=0.15)
    assert zeta(pair.closed_loop_pole) > 1.5 * zeta(pair.plant_pole)


def test_the_delay_margin_and_the_sampled_loop_agree(reference):
    """PM / omega_c of the continuous loop lies between the total delays (hold included) at which
    the sampled loop is still stable and first unstable: two and three samples of computation."""
    rig, designs, _ = reference
    ours = designs.ours
    sample_time = rig.constants.sample_time_s
    discrete = synthesis.discretize(
        synthesis.reduce_controller(ours.controller, ours.controller.nstates - 1), sample_time)
    largest = [float(np.max(np.abs(sampled.closed_loop_poles(ours.plant, discrete, d))))
               for d in range(4)]
    assert largest[2] < 1.0 < largest[3]
    margin_samples = ours.analysis.margins.delay_margin_s / sample_time
    assert 2.5 < margin_samples < 3.5


def test_the_teachers_times_are_those_of_the_pages():
    """The teacher's page quotes, for each chapter, a range that holds the study time
    fes.notebook.study_time computes from the page as it is (10 % of slack either way)."""
    import re
    from pathlib import Path

    from fes.notebook import study_time

    book = Path(__file__).resolve().parents[1] / "book"
    pages = {"1": "ch01_introduction", "2": "ch02_background", "3.1-3.2 (model)": "ch03_model",
             "3.3 (identification)": "ch03_identification", "4.1-4.6, 4.8 (design)": "ch04_design",
             "4.7 (robustness)": "ch04_robustness", "4.9 (explore)": "ch04_explore",
             "5.1 (simulation)": "ch05_simulation", "5.2 (experiments)": "ch05_experiments",
             "6": "ch06_conclusions", "Appendix A": "appA_reconstruction",
             "Appendix B": "appB_own_rig"}
    rows = {}
    for line in (book / "teaching.md").read_text(encoding="utf-8").splitlines():
        cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
        if len(cells) == 6 and cells[0] in pages:
            low, high = re.fullmatch(r"([\d.]+)-([\d.]+) h", cells[-1]).groups()
            rows[cells[0]] = (float(low), float(high))
    assert set(rows) == set(pages)
    for label, (low, high) in rows.items():
        total = study_time(book / f"{pages[label]}.ipynb").total_h
        assert 0.9 * low <= total <= 1.1 * high, (label, total, low, high)
