"""fes.scenarios: the references of Figure 5.2, the metrics, and the requirement tests."""

from __future__ import annotations

import numpy as np
import pytest

from fes import data, pipeline, scenarios, simulate, values


@pytest.fixture(scope="module")
def result():
    return pipeline.simulations(data.load())


def test_references_respect_the_rate_and_speed_limits(result):
    refs, setup = result.references_5mm, result.setup
    dt = setup.sample_time_s
    assert np.max(np.abs(np.diff(refs.force_command_N))) == scenarios.STEP_N
    rate_limited = np.diff(refs.force_ref_N)
    assert np.max(np.abs(rate_limited)) <= setup.rate_limit_N_per_s * dt + 1e-9
    assert np.max(np.abs(np.diff(refs.position_ref_m))) / dt <= setup.speed_limit_m_per_s + 1e-9
    assert refs.position_ref_m[-1] == pytest.approx(5e-3)
    assert np.all(refs.position_ref_m[refs.time_s < scenarios.DISTURBANCE_TIME_S] == 0.0)


def test_step_and_disturbance_metrics_are_consistent(result):
    nominal = result.metrics["nominal"]
    assert 0 <= nominal.overshoot_pct < 10
    assert nominal.steady_state_error_N < 20
    assert nominal.disturbance_deviation_N > nominal.steady_state_error_N
    assert 0 < nominal.disturbance_recovery_s < 1.0


def test_feedforward_reduces_the_disturbance(result):
    m = result.metrics
    assert m["feedforward_5mm"].disturbance_deviation_N < m["nominal"].disturbance_deviation_N
    assert m["feedforward_10mm"].disturbance_deviation_N < m["nominal_10mm"].disturbance_deviation_N


def test_monte_carlo_batch_is_seeded_and_stable(result):
    assert result.runs["monte_carlo"].force_N.shape[0] == scenarios.MONTE_CARLO_SAMPLES
    assert simulate.unstable_runs(result.monte_carlo_spectral_radius) == 0
    again = np.random.default_rng(scenarios.MONTE_CARLO_SEED).uniform(
        -1, 1, (scenarios.MONTE_CARLO_SAMPLES, 3))
    np.testing.assert_array_equal(result.monte_carlo_delta, again)


def test_sine_fit_recovers_amplitude_and_phase():
    time = np.arange(0, 2, 1e-3)
    amplitude, phase = scenarios.fit_sine(time, 3.0 + 70.0 * np.sin(2 * np.pi * 12 * time + 0.4),
                                          12.0)
    assert amplitude == pytest.approx(70.0, rel=1e-9) and phase == pytest.approx(0.4, abs=1e-9)


def test_requirements_results(result):
    req = result.requirements
    assert req.bandwidth_100N_Hz > 1.0
    assert np.all(np.diff(req.sweep_frequency_Hz) > 0)
    assert req.sweep_amplitude_ratio[0] == pytest.approx(1.0, abs=0.05)
    assert req.max_force_error_N > 0 and req.steady_state_error_N > 0


def test_the_feedforward_filter_of_eq_4_44_beats_no_feedforward(result):
    m = result.metrics
    assert m["feedforward_filter_5mm"].disturbance_deviation_N < m["nominal"].disturbance_deviation_N
    assert m["feedforward_filter_10mm"].disturbance_deviation_N < m["nominal_10mm"].disturbance_deviation_N


def test_experiment_timing_is_read_off_the_logs_own_references():
    """What the virtual rig's header says it commanded is what the analysis reads off the log."""
    rig = data.load()
    timing = pipeline.experiments(rig).timing
    for scenario, log in rig.experiments.items():
        found = timing[scenario]
        commanded = next(c for c in log.comments if c.startswith("commanded:"))
        assert found.step_time_s == pytest.approx(1.0) and found.step_N == pytest.approx(1000.0)
        assert f"force step {found.step_N:g} N at {found.step_time_s:g} s" in commanded
        if "move" in commanded:
            assert f"position move {found.move_mm:g} mm at {found.move_time_s:g} s" in commanded
            assert found.sine_frequency_Hz is None
        else:
            assert found.move_time_s is None
            assert f"sine 100 N at {found.sine_frequency_Hz:.4g} Hz" in commanded
    sine = pipeline.experiments(rig).sine
    assert sine.command_amplitude_N == pytest.approx(100.0, rel=1e-3)
    assert sine.ratio_to_reference == pytest.approx(
        sine.ratio * sine.command_amplitude_N / sine.reference_amplitude_N)


def shifted_folder(source, target, start_s: float, end_s: float):
    """A copy of a data folder whose experiment logs keep only ``start_s <= t < end_s``, with
    time counted from the first kept sample: the same experiments with other timings."""
    import shutil

    shutil.copytree(source, target)
    for path in (target / "experiments").glob("*.csv"):
        lines = path.read_text().splitlines()
        header = next(i for i, line in enumerate(lines) if line.startswith("time_s"))
        kept = []
        for line in lines[header + 1:]:
            time_text, rest = line.split(",", 1)
            if start_s - 1e-9 <= float(time_text) < end_s - 1e-9:
                kept.append(f"{float(time_text) - start_s:.3f},{rest}")
        path.write_text("\n".join(lines[:header + 1] + kept) + "\n")
    return target


@pytest.mark.slow
def test_experiments_with_other_timings_give_the_same_metrics(tmp_path):
    """Cut 0.5 s off the start and 0.4 s off the end of every experiment log: the step is now at
    0.5 s and the move at 1.5 s, and every metric is the same."""
    reference = pipeline.experiments(data.load())
    shifted_rig = data.load(shifted_folder(data.DEFAULT_DATA_DIR, tmp_path / "shifted", 0.5, 2.6))
    shifted = pipeline.experiments(shifted_rig)
    for scenario, metrics in reference.metrics.items():
        moved = shifted.timing[scenario]
        assert moved.move_time_s == pytest.approx(1.5) and moved.step_time_s == pytest.approx(0.5)
        # Recovery ends before the cut end; the deviation is the same samples.
        assert shifted.metrics[scenario].disturbance_deviation_N == pytest.approx(
            metrics.disturbance_deviation_N)
        assert shifted.metrics[scenario].disturbance_recovery_s == pytest.approx(
            metrics.disturbance_recovery_s)
    assert shifted.sine.frequency_Hz == pytest.approx(12.0, rel=1e-4)
    assert shifted.sine.ratio == pytest.approx(reference.sine.ratio, abs=0.01)
    twins = pipeline.experiment_twins(shifted_rig)
    assert twins["step_disturbance_5mm"].force_N.shape[1] == shifted_rig.experiments[
        "step_disturbance_5mm"].samples


def test_no_single_sample_sets_a_logged_deviation_or_recovery_time():
    """Section 5.2 reads the logs' force error smoothed over 15 ms: removing the single largest
    sample after the move (replaced by its neighbours' mean) moves neither number by more than
    20 % (issue 25: one -20.4 N sample set a recovery of 0.415 s where the error had died out)."""
    rig = data.load()
    checked = 0
    for name, log in rig.experiments.items():
        time, force, reference = (np.asarray(log[c]) for c in ("time_s", "force_N",
                                                                "force_ref_N"))
        timing = scenarios.experiment_timing(time, reference, log["position_ref_mm"])
        if timing.move_time_s is None:
            continue
        metrics = scenarios.experiment_metrics(time, reference, force, timing.move_time_s)
        error = np.where(time >= timing.move_time_s, np.abs(force - reference), 0.0)
        worst = int(np.argmax(error))
        edited = force.copy()
        edited[worst] = 0.5 * (force[worst - 1] + force[worst + 1])
        again = scenarios.experiment_metrics(time, reference, edited, timing.move_time_s)
        for before, after in ((metrics.disturbance_recovery_s, again.disturbance_recovery_s),
                              (metrics.disturbance_deviation_N, again.disturbance_deviation_N)):
            assert abs(after - before) <= 0.2 * max(before, 1e-3), (name, before, after)
        checked += 1
    assert checked == 4
