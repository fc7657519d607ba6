"""The stages of the companion chained for one data folder, and the values they yield.

:func:`compute_values` runs every stage written so far and returns the key numbers under stable
dotted names (``model.natural_frequency_rad_s``); the claims registry, the ledger page and
``python -m fes report --json`` all read these. A value that a later chapter will compute is
simply absent, so its claims read ``pending``.
"""

from __future__ import annotations

from typing import Any

import functools
from dataclasses import dataclass

import numpy as np

from fes import (claims, feedforward, ident, model, observer, reconstruction, robust, scenarios,
                 simulate, synthesis, weights)
from fes.data import RigData
from fes.params import (ForcePlantParameters, force_plant_parameters as from_process_model,
                        nominal_force_plant_parameters)


@functools.lru_cache(maxsize=8)
def identification(rig: RigData) -> ident.Identification | None:
    """Section 3.3 for the folder, or ``None`` if it lists no identification logs.

    Cached per folder content (``RigData`` compares by its fingerprint and directory), so the
    chapters that all need the plant identify once per kernel.
    """
    if not rig.identification:
        return None
    return ident.identify(rig)


def force_plant_parameters(rig: RigData) -> ForcePlantParameters:
    """The force plant's parameters for a data folder.

    Kp and Tp1 come from the identification of the folder's logs (section 3.3, the model with
    friction), or from the nominal process model of ``rig.toml`` if it lists no logs; kt, k and l
    come from ``rig.toml``. J and B follow from eq. (3.22).
    """
    result = identification(rig)
    if result is None:
        return nominal_force_plant_parameters(rig.constants)
    return from_process_model(rig.constants, result.process_gain_rad_per_A_s,
                              result.process_time_constant_s)


def force_model_source(rig: RigData) -> str:
    """Where the force plant's Kp and Tp1 come from, in words."""
    result = identification(rig)
    if result is None:
        return "nominal process model of rig.toml"
    records = len(result.model.records)
    return f"identification from {records} estimation record{'s' if records != 1 else ''}"


def thesis_plant_parameters(rig: RigData) -> ForcePlantParameters:
    """The plant on which the thesis's own results are checked.

    The nominal process model of ``rig.toml`` (for the reference rig, the thesis's eq. 3.24) if it
    states one, else the identified plant. The printed controller's margins and the feedforward
    filter of eq. (4.44) are evaluated on it; everything labelled *ours* uses the identified plant.
    """
    if rig.constants.nominal_process_gain_rad_per_A_s is None:
        return force_plant_parameters(rig)
    return nominal_force_plant_parameters(rig.constants)


@functools.lru_cache(maxsize=8)
def designs(rig: RigData) -> dict[str, synthesis.Design]:
    """The three controllers of chapter 4 for a data folder.

    ``printed``: eq. (4.29) on the thesis's plant; ``ours``: the central controller at the
    thesis's gamma bound on the identified plant; ``optimal``: the optimal controller on the
    identified plant.
    """
    chosen = weights.thesis_weights()
    ours_plant = model.force_plant_tf(force_plant_parameters(rig))
    thesis_plant = model.force_plant_tf(thesis_plant_parameters(rig))
    return {
        "printed": synthesis.evaluate_printed(thesis_plant, chosen),
        "ours": synthesis.design_central(ours_plant, chosen, weights.THESIS_GAMMA_BOUND),
        "optimal": synthesis.design_optimal(ours_plant, chosen),
    }


def feedforward_filters(rig: RigData) -> dict[str, feedforward.FeedforwardFilter]:
    """Fs = P2 / P1 (eq. 4.44) with the thesis's P1 (``thesis``) and with ours (``ours``)."""
    c = rig.constants
    filters = {}
    for name, parameters in (("thesis", thesis_plant_parameters(rig)),
                             ("ours", force_plant_parameters(rig))):
        filters[name] = feedforward.FeedforwardFilter(
            parameters.process_gain_rad_per_A_s, parameters.process_time_constant_s,
            c.position_process_gain_rad_per_A_s, c.position_process_time_constant_s)
    return filters


def design_values(rig: RigData) -> dict[str, float]:
    """The key numbers of chapter 4 (sections 4.1-4.6 and 4.8)."""
    values: dict[str, float] = {}
    for name, result in designs(rig).items():
        a = result.analysis
        values.update({
            f"design.{name}.gamma": result.gamma,
            f"design.{name}.closed_loop_hinf_norm": a.closed_loop_hinf_norm,
            f"design.{name}.gain_margin_dB": a.margins.gain_margin_dB,
            f"design.{name}.phase_margin_deg": a.margins.phase_margin_deg,
            f"design.{name}.gain_crossover_rad_s": a.margins.gain_crossover_rad_s,
            f"design.{name}.phase_crossover_rad_s": a.margins.phase_crossover_rad_s,
            f"design.{name}.bandwidth_Hz": a.bandwidth_Hz,
            f"design.{name}.peak_sensitivity": a.peak_sensitivity,
            f"design.{name}.peak_control_A_per_N": a.peak_control_A_per_N,
            f"design.{name}.internally_stable": float(a.internally_stable),
        })
    printed = designs(rig)["printed"]
    gamma, mismatch = reconstruction.matching_gamma(
        printed.controller, synthesis.generalized_plant(printed.plant, printed.weights))
    values["design.printed.gamma_bound"] = gamma
    values["design.printed.gamma_bound_pole_mismatch"] = mismatch
    step = weights.prefilter_step(weights.thesis_weights().prefilter, 1000.0)
    values["design.prefilter_rate_N_per_s"] = step.largest_rate_N_per_s
    values["design.prefilter_jump_N"] = step.initial_jump_N
    filters = feedforward_filters(rig)
    thesis_filter = filters["thesis"]
    values.update({
        "ff.numerator_s2": thesis_filter.numerator[0], "ff.numerator_s1": thesis_filter.numerator[1],
        "ff.denominator_s2": thesis_filter.denominator[0],
        "ff.denominator_s1": thesis_filter.denominator[1],
        "ff.dc_gain": thesis_filter.dc_gain, "ff.high_frequency_gain": thesis_filter.high_frequency_gain,
        "ff.ours.dc_gain": filters["ours"].dc_gain,
        "ff.ours.high_frequency_gain": filters["ours"].high_frequency_gain,
        "ff.constant_gain": feedforward.mean_gain_over_band(
            thesis_filter, values["design.ours.bandwidth_Hz"], rig.constants.sample_rate_Hz / 2),
    })
    return values


def identification_values(result: ident.Identification) -> dict[str, float]:
    """The key numbers of section 3.3."""
    model_fit, linear = result.model, result.linear
    values = {
        "ident.process_gain_rad_per_A_s": model_fit.process_gain_rad_per_A_s,
        "ident.process_gain_se": model_fit.standard_errors["Kp"],
        "ident.process_time_constant_s": model_fit.process_time_constant_s,
        "ident.process_time_constant_se": model_fit.standard_errors["Tp1"],
        "ident.friction_torque_Nm": result.friction_torque_Nm,
        "ident.vaf_pct": model_fit.records[0].vaf_pct,
        "ident.fit_pct": model_fit.records[0].fit_pct,
        "ident.linear.process_gain_rad_per_A_s": linear.process_gain_rad_per_A_s,
        "ident.linear.process_time_constant_s": linear.process_time_constant_s,
        "ident.linear.vaf_pct": linear.records[0].vaf_pct,
        "ident.damping_se": result.damping_se_N_m_s,
        "ident.inertia_se": result.inertia_se_kg_m2,
    }
    if result.validation:
        values["ident.validation_vaf_pct"] = result.validation[0].vaf_pct
        values["ident.validation_fit_pct"] = result.validation[0].fit_pct
    return values


def model_values(rig: RigData) -> dict[str, float]:
    """The key numbers of chapter 3 (the plant in use) and, with logs, of section 3.3."""
    parameters = force_plant_parameters(rig)
    result = identification(rig)
    modes = model.force_plant_modes(parameters)
    upper_pole = modes.poles_rad_s[0]
    values = {
        "params.torque_constant_Nm_per_A": parameters.torque_constant_Nm_per_A,
        "params.inertia_kg_m2": parameters.inertia_kg_m2,
        "params.damping_N_m_s": parameters.damping_N_m_s,
        "params.spring_constant_N_per_m": parameters.spring_constant_N_per_m,
        "params.lead_m": parameters.lead_m,
        "params.torsional_stiffness_N_m_per_rad": parameters.torsional_stiffness_N_m_per_rad,
        "params.process_gain_rad_per_A_s": parameters.process_gain_rad_per_A_s,
        "params.process_time_constant_s": parameters.process_time_constant_s,
        "model.natural_frequency_rad_s": modes.natural_frequency_rad_s,
        "model.natural_frequency_Hz": modes.natural_frequency_Hz,
        "model.damping_ratio": modes.damping_ratio,
        "model.damped_frequency_rad_s": modes.damped_frequency_rad_s,
        "model.dc_gain_N_per_A": modes.dc_gain_N_per_A,
        "model.pole_real_rad_s": upper_pole.real,
        "model.pole_imag_rad_s": upper_pole.imag,
    }
    if result is not None:
        values.update(identification_values(result))
    return values


def uncertainty(rig: RigData) -> robust.Uncertainty:
    """The relative parameter uncertainty of ``rig.toml`` (section 4.7.3)."""
    c = rig.constants
    return robust.Uncertainty(c.uncertainty_torque_constant, c.uncertainty_damping,
                              c.uncertainty_spring_constant)


@functools.lru_cache(maxsize=8)
def robustness(rig: RigData) -> dict[str, tuple[robust.StabilityReport,
                                                robust.PerformanceReport]]:
    """Robust stability and performance (section 4.7) of the printed controller on the thesis's
    plant and of our central controller on the identified plant."""
    plants = {"printed": thesis_plant_parameters(rig), "ours": force_plant_parameters(rig)}
    reports = {}
    for name, parameters in plants.items():
        design = designs(rig)[name]
        reports[name] = (
            robust.robust_stability(parameters, uncertainty(rig), design.controller,
                                    design.weights),
            robust.robust_performance(parameters, uncertainty(rig), design.controller,
                                      design.weights))
    return reports


def robustness_values(rig: RigData) -> dict[str, float]:
    """The key numbers of section 4.7."""
    values: dict[str, float] = {}
    for name, (stability, performance) in robustness(rig).items():
        values.update({
            f"robust.{name}.rs_margin_lower_pct": stability.margin_lower_pct,
            f"robust.{name}.rs_margin_upper_pct": stability.margin_upper_pct,
            f"robust.{name}.rs_critical_frequency_rad_s": stability.critical_frequency_rad_s,
            f"robust.{name}.rp_margin_pct": performance.margin_lower_pct,
            f"robust.{name}.rp_margin_upper_pct": performance.margin_upper_pct,
            f"robust.{name}.rp_worst_gain": performance.worst_gain,
            f"robust.{name}.rp_critical_frequency_rad_s": performance.worst_gain_frequency_rad_s,
            f"robust.{name}.nominal_performance": float(np.max(performance.nominal_performance)),
        })
    return values


MONTE_CARLO_SAMPLES = 200
MONTE_CARLO_SEED = 2026


@dataclass(frozen=True)
class Simulations:
    """The simulation scenarios of section 5.1 for our controller on the identified plant."""

    setup: scenarios.Setup
    references_5mm: scenarios.References
    references_10mm: scenarios.References
    runs: dict
    metrics: dict
    monte_carlo_delta: np.ndarray
    requirements: scenarios.Requirements


@functools.lru_cache(maxsize=8)
def simulations(rig: RigData) -> Simulations:
    """Every scenario of section 5.1: step and 5 mm disturbance, with and without noise and
    feedforward, the 10 mm move, and the Monte Carlo batches (seeded, uniform in the box)."""
    design = designs(rig)["ours"]
    setup = scenarios.make_setup(rig, force_plant_parameters(rig), design.controller,
                                 design.weights, uncertainty(rig))
    refs5 = scenarios.references(setup, 5e-3)
    refs10 = scenarios.references(setup, 10e-3)
    delta = np.random.default_rng(MONTE_CARLO_SEED).uniform(-1.0, 1.0, (MONTE_CARLO_SAMPLES, 3))
    ff = scenarios.FEEDFORWARD_CONSTANT
    runs = {
        "nominal": scenarios.run(setup, refs5),
        "noise": scenarios.run(setup, refs5, noise=True, seed=MONTE_CARLO_SEED),
        "feedforward_5mm": scenarios.run(setup, refs5, feedforward=ff),
        "feedforward_filter_5mm": scenarios.run(setup, refs5, feedforward_filter=True),
        "nominal_10mm": scenarios.run(setup, refs10),
        "feedforward_10mm": scenarios.run(setup, refs10, feedforward=ff),
        "feedforward_filter_10mm": scenarios.run(setup, refs10, feedforward_filter=True),
        "monte_carlo": scenarios.run(setup, refs5, delta=delta),
        "monte_carlo_noise": scenarios.run(setup, refs5, delta=delta, noise=True,
                                           seed=MONTE_CARLO_SEED),
    }
    metrics = {name: scenarios.step_metrics(refs10 if "10mm" in name else refs5, run.force_N[0])
               for name, run in runs.items() if not name.startswith("monte_carlo")}
    c = rig.constants
    return Simulations(setup, refs5, refs10, runs, metrics, delta,
                       scenarios.requirements(setup, c.position_max_speed_m_per_s,
                                              c.position_stroke_m))


def unstable_runs(run: "simulate.Run", bound_N: float = 10 * scenarios.STEP_N) -> int:
    """Runs whose force leaves any sensible range (diverges) or is not finite."""
    force = run.force_N
    return int(np.count_nonzero(~np.all(np.isfinite(force) & (np.abs(force) < bound_N), axis=1)))


def simulation_values(rig: RigData) -> dict[str, float]:
    """The key numbers of section 5.1 and of the requirement tests (section 3.1.2)."""
    result = simulations(rig)
    m = result.metrics
    req = result.requirements
    return {
        "sim.step_overshoot_pct": m["nominal"].overshoot_pct,
        "sim.step_settling_time_s": m["nominal"].settling_time_s,
        "sim.steady_state_error_N": m["nominal"].steady_state_error_N,
        "sim.disturbance_5mm_max_deviation_N": m["nominal"].disturbance_deviation_N,
        "sim.disturbance_5mm_recovery_time_s": m["nominal"].disturbance_recovery_s,
        "sim.disturbance_10mm_max_deviation_N": m["nominal_10mm"].disturbance_deviation_N,
        "sim.noise.disturbance_5mm_max_deviation_N": m["noise"].disturbance_deviation_N,
        "sim.feedforward_5mm_deviation_ratio": (m["feedforward_5mm"].disturbance_deviation_N
                                                / m["nominal"].disturbance_deviation_N),
        "sim.feedforward_10mm_deviation_ratio": (m["feedforward_10mm"].disturbance_deviation_N
                                                 / m["nominal_10mm"].disturbance_deviation_N),
        "sim.uncertain_unstable_runs": float(unstable_runs(result.runs["monte_carlo"])
                                             + unstable_runs(result.runs["monte_carlo_noise"])),
        "req.force_at_max_speed_N": req.force_at_max_speed_N,
        "req.max_force_error_N": req.max_force_error_N,
        "req.bandwidth_100N_Hz": req.bandwidth_100N_Hz,
        "req.steady_state_error_N": req.steady_state_error_N,
    }


def experiment_values(rig: RigData) -> dict[str, float]:
    """The key numbers of section 5.2, read from the folder's experiment logs (when present)."""
    from fes import rig as virtual_rig

    logs = rig.experiments
    values: dict[str, float] = {}
    measured = {}
    for scenario, log in logs.items():
        measured[scenario] = scenarios.experiment_metrics(log["time_s"], log["force_ref_N"],
                                                          log["force_N"])
    if "step_disturbance_5mm" in measured:
        values["exp.disturbance_5mm_max_deviation_N"] = measured[
            "step_disturbance_5mm"].disturbance_deviation_N
        values["exp.disturbance_5mm_recovery_time_s"] = measured[
            "step_disturbance_5mm"].disturbance_recovery_s
    if "step_disturbance_10mm" in measured:
        values["exp.disturbance_10mm_max_deviation_N"] = measured[
            "step_disturbance_10mm"].disturbance_deviation_N
    for move in ("5mm", "10mm"):
        if f"feedforward_{move}" in measured and f"step_disturbance_{move}" in measured:
            values[f"exp.feedforward_{move}_deviation_ratio"] = (
                measured[f"feedforward_{move}"].disturbance_deviation_N
                / measured[f"step_disturbance_{move}"].disturbance_deviation_N)
    if "sine_12Hz" in logs:
        log = logs["sine_12Hz"]
        values["exp.amplitude_ratio_12Hz"] = scenarios.sine_amplitude_ratio(
            log["time_s"], log["force_N"], 12.0, virtual_rig.SINE_AMPLITUDE_N,
            scenarios.DISTURBANCE_TIME_S + 0.2)
    return values


DEFAULT_PROCESS_NOISE_A = 0.01
"""The observer's process noise when the folder has no logs to identify the friction from."""


@dataclass(frozen=True)
class ObserverStudy:
    """Chapter 6.2: the 5 mm scenario with load-cell noise, without and with the force observer."""

    observer: observer.ForceObserver
    without: simulate.Run
    with_observer: simulate.Run
    monte_carlo_without: simulate.Run
    monte_carlo_with: simulate.Run


@functools.lru_cache(maxsize=8)
def observer_study(rig: RigData) -> ObserverStudy:
    """The Kalman force observer of :mod:`fes.observer` in the loop of section 5.1.

    Its process noise is the friction current identified in section 3.3 (the largest torque the
    linear model leaves out), or :data:`DEFAULT_PROCESS_NOISE_A` without logs. Both runs and the
    Monte Carlo batches use the same noise sequence (seed :data:`MONTE_CARLO_SEED`).
    """
    result = simulations(rig)
    setup, refs = result.setup, result.references_5mm
    found = identification(rig)
    process_noise = DEFAULT_PROCESS_NOISE_A if found is None else found.model.friction_current_A
    chosen = observer.kalman_force_observer(setup.rig(), setup.sample_time_s, setup.noise_std_N,
                                            process_noise)
    kwargs = dict(noise=True, seed=MONTE_CARLO_SEED)
    return ObserverStudy(
        chosen, result.runs["noise"], scenarios.run(setup, refs, observer=chosen, **kwargs),
        result.runs["monte_carlo_noise"],
        scenarios.run(setup, refs, delta=result.monte_carlo_delta, observer=chosen, **kwargs))


def observer_values(rig: RigData) -> dict[str, float]:
    """The key numbers of the observer demonstration (chapter 6.2): noise in the force the
    controller acts on, in the current command and in the force itself over the 0.5 s hold before
    the move; the 5 mm disturbance; the worst Monte Carlo deviation and unstable runs."""
    study = observer_study(rig)
    refs = simulations(rig).references_5mm
    values = {"observer.process_noise_std_A": study.observer.process_noise_std_A,
              "observer.predicted_noise_ratio": study.observer.estimate_noise_ratio}
    for name, run, batch in (("without", study.without, study.monte_carlo_without),
                             ("with", study.with_observer, study.monte_carlo_with)):
        noise = scenarios.noise_metrics(run)
        values.update({
            f"observer.{name}.feedback_error_std_N": noise.feedback_error_std_N,
            f"observer.{name}.current_std_A": noise.current_std_A,
            f"observer.{name}.force_std_N": noise.force_std_N,
            f"observer.{name}.disturbance_5mm_max_deviation_N": scenarios.step_metrics(
                refs, run.force_N[0]).disturbance_deviation_N,
            f"observer.{name}.monte_carlo_max_deviation_N": simulate.largest_deviation(
                batch.time_s, batch.force_N, batch.force_ref_N, scenarios.DISTURBANCE_TIME_S),
            f"observer.{name}.monte_carlo_unstable_runs": float(unstable_runs(batch)),
        })
    return values


STAGES = {"model": model_values, "design": design_values, "robust": robustness_values,
          "sim": simulation_values, "exp": experiment_values, "observer": observer_values}
"""The value stages in pipeline order; a notebook computes only the stages it needs."""


def compute_values(rig: RigData, stages: tuple[str, ...] | None = None) -> dict[str, float]:
    """The key numbers of the companion for a data folder, as plain floats by dotted name.

    ``stages`` picks stages of :data:`STAGES` (all by default); claims whose values belong to a
    stage not computed read ``pending``.
    """
    chosen = tuple(STAGES) if stages is None else stages
    values: dict[str, float] = {}
    for stage in chosen:
        values.update(STAGES[stage](rig))
    return {key: float(value) for key, value in values.items()}


def ledger(rig: RigData, values: dict[str, float] | None = None) -> claims.Ledger:
    """The claims registry compared with our values for this data folder."""
    return claims.evaluate(compute_values(rig) if values is None else values, rig.is_reference)


def report(rig: RigData) -> dict[str, Any]:
    """The document ``python -m fes report --json`` prints: data, claims and values."""
    values = compute_values(rig)
    summary = rig.summary()
    summary["force_model"] = force_model_source(rig)
    return {"data": summary, "claims": ledger(rig, values).records(), "values": values}
