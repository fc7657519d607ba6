"""The key numbers of each stage under stable dotted names (``model.natural_frequency_rad_s``).

The claims registry (:mod:`fes.claims`) names its values by these keys; the ledger page, the
notebooks' hidden assertion cells and ``python -m fes report --json`` all read them. Each function
here is a pure function of one stage's frozen result and returns plain floats, so that a value is
computed from a result in exactly one place.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Mapping

import numpy as np

from fes.modelling import model
from fes.sim import scenarios, simulate

if TYPE_CHECKING:
    import control

    from fes.modelling.ident import Identification
    from fes.folder.params import ForcePlantParameters
    from fes.design import synthesis
    from fes.pipeline import ControllerRobustness, Designs, LeadIntervalDesigns

ValueMap = dict[str, float]


def identification_values(result: "Identification") -> ValueMap:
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
        "ident.linear.damping_N_m_s": (result.torque_constant_Nm_per_A
                                       / linear.process_gain_rad_per_A_s),
        "ident.linear.inertia_kg_m2": (result.torque_constant_Nm_per_A
                                       * linear.process_time_constant_s
                                       / linear.process_gain_rad_per_A_s),
        "ident.damping_se": result.damping_se_N_m_s,
        "ident.inertia_se": result.inertia_se_kg_m2,
    }
    if result.validation:
        values["ident.validation_vaf_pct"] = result.validation[0].vaf_pct
        values["ident.validation_fit_pct"] = result.validation[0].fit_pct
    return values


def model_values(parameters: "ForcePlantParameters") -> ValueMap:
    """The key numbers of chapter 3 for the plant in use (eq. 3.15, 3.22, 3.26)."""
    modes = model.force_plant_modes(parameters)
    upper_pole = modes.poles_rad_s[0]
    return {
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


def single_design_values(name: str, design: "synthesis.Design") -> ValueMap:
    """The key numbers of one design of section 4.6 (``printed``, ``ours`` or ``optimal``)."""
    a = design.analysis
    return {
        f"design.{name}.gamma": design.gamma,
        f"design.{name}.closed_loop_hinf_norm": a.closed_loop_hinf_norm,
        f"design.{name}.gain_margin_dB": a.margins.gain_margin_dB,
        f"design.{name}.phase_margin_deg": a.margins.phase_margin_deg,
        f"design.{name}.gain_crossover_rad_s": a.margins.gain_crossover_rad_s,
        f"design.{name}.phase_crossover_rad_s": a.margins.phase_crossover_rad_s,
        f"design.{name}.bandwidth_Hz": a.bandwidth_Hz,
        f"design.{name}.peak_sensitivity": a.peak_sensitivity,
        f"design.{name}.peak_control_A_per_N": a.peak_control_A_per_N,
        f"design.{name}.internally_stable": float(a.internally_stable),
    }


def map_values(printed: "synthesis.Design") -> ValueMap:
    """The low-frequency gain range of three loop maps of the printed controller (section 4.6,
    Figures 4.19, 4.21, 4.23)."""
    from fes.design import synthesis

    values: ValueMap = {}
    for output, source in (("e", "d"), ("y", "d"), ("u", "n")):
        low, high = synthesis.low_frequency_gain_range_dB(printed, output, source)
        values[f"design.printed.map_{source}_to_{output}_low_min_dB"] = low
        values[f"design.printed.map_{source}_to_{output}_low_max_dB"] = high
    return values


INTERVAL_SEPARATOR = "@"
"""A value at one end of the lead interval is keyed ``<value key>@lead_min`` (or ``@lead_max``);
:func:`fes.claims.evaluate` reads the pair as the claim's interval."""


def interval_design_values(study: "LeadIntervalDesigns | None") -> ValueMap:
    """The design values at each end of the lead interval (appendix A.2), keyed
    ``<key>@<end>``, and the interval itself (``recon.*``); empty without a study."""
    if study is None:
        return {}
    interval = study.interval
    values: ValueMap = {
        "recon.stiffness_product_N_m": interval.stiffness_product_N_m,
        "recon.lead_min_mm": 1e3 * interval.lead_min_m,
        "recon.lead_max_mm": 1e3 * interval.lead_max_m,
        "recon.spring_min_N_per_mm": 1e-3 * interval.spring_min_N_per_m,
        "recon.spring_max_N_per_mm": 1e-3 * interval.spring_max_N_per_m,
    }
    for end, (printed, ours) in study.ends.items():
        at_end = {**single_design_values("printed", printed), **map_values(printed),
                  **single_design_values("ours", ours)}
        values.update({f"{key}{INTERVAL_SEPARATOR}{end}": value for key, value in at_end.items()})
    return values


def interval_robustness_values(
        study: "Mapping[str, tuple[ControllerRobustness, ...]] | None") -> ValueMap:
    """The values of section 4.7 at each end of the lead interval, keyed ``<key>@<end>``."""
    values: ValueMap = {}
    for end, results in (study or {}).items():
        for result in results:
            values.update({f"{key}{INTERVAL_SEPARATOR}{end}": value for key, value in
                           robustness_values(result.controller, result).items()})
    return values


def design_values(designs: "Designs") -> ValueMap:
    """The key numbers of chapter 4 (sections 4.1-4.6 and 4.8)."""
    values: ValueMap = {}
    for name in ("printed", "ours", "optimal"):
        values.update(single_design_values(name, getattr(designs, name)))
    values.update(map_values(designs.printed))
    thesis_filter, ours_filter = designs.feedforward_thesis, designs.feedforward_ours
    values.update({
        "design.printed.gamma_bound": designs.printed_gamma_bound,
        "design.printed.gamma_bound_pole_mismatch": designs.printed_gamma_bound_mismatch,
        "design.prefilter_rate_N_per_s": designs.prefilter_step.largest_rate_N_per_s,
        "design.prefilter_jump_N": designs.prefilter_step.initial_jump_N,
        "ff.numerator_s2": thesis_filter.numerator[0],
        "ff.numerator_s1": thesis_filter.numerator[1],
        "ff.denominator_s2": thesis_filter.denominator[0],
        "ff.denominator_s1": thesis_filter.denominator[1],
        "ff.dc_gain": thesis_filter.dc_gain,
        "ff.high_frequency_gain": thesis_filter.high_frequency_gain,
        "ff.ours.dc_gain": ours_filter.dc_gain,
        "ff.ours.high_frequency_gain": ours_filter.high_frequency_gain,
        "ff.constant_gain": designs.feedforward_constant,
        "ff.ours.constant_gain": designs.feedforward_ours_constant,
        "design.weights_met": float(designs.weights_met),
        "design.gamma_fallback": float(designs.gamma_rule_applied == "fallback"),
    })
    if designs.feedforward_gain is not None:
        values["design.feedforward_gain_used"] = designs.feedforward_gain
    return values


def robustness_values(name: str, result: "ControllerRobustness") -> ValueMap:
    """The key numbers of section 4.7 for one controller (``printed`` or ``ours``)."""
    stability, performance = result.stability, result.performance
    return {
        f"robust.{name}.rs_margin_lower_pct": stability.margin_lower_pct,
        f"robust.{name}.rs_margin_upper_pct": stability.margin_upper_pct,
        f"robust.{name}.rs_critical_frequency_rad_s": stability.critical_frequency_rad_s,
        f"robust.{name}.rp_margin_pct": performance.margin_lower_pct,
        f"robust.{name}.rp_margin_upper_pct": performance.margin_upper_pct,
        f"robust.{name}.rp_worst_gain": performance.worst_gain,
        f"robust.{name}.rp_critical_frequency_rad_s": performance.worst_gain_frequency_rad_s,
        f"robust.{name}.nominal_performance": float(np.max(performance.nominal_performance)),
    }




SAMPLED_LOOPS = (("sampled", 0), ("sampled_delayed", 1))
"""The bench's loops in the values: ``sampled`` (zero-order-hold plant, Tustin controller) and
``sampled_delayed`` (the same with one sample of delay, as the virtual experiments run it)."""


def sampled_loop_values(plant: "control.LTI", controller: "control.StateSpace") -> ValueMap:
    """The margins and peak sensitivity of the loop the bench runs (section 4.6, *The margins of
    the loop the rig actually runs*), without and with one sample of delay.

    Parameters
    ----------
    plant
        The continuous force plant the design is for.
    controller
        The discrete force controller the bench runs (its ``dt`` the sample time).

    Returns
    -------
    dict
        ``loop.sampled.gain_margin_dB``, ``.phase_margin_deg``, ``.peak_sensitivity`` and
        ``.gain_crossover_Hz``, and the same under ``loop.sampled_delayed``.
    """
    import math

    from fes.design import sampled

    found: ValueMap = {}
    for name, delay in SAMPLED_LOOPS:
        loop = sampled.sampled_margins(plant, controller, delay)
        found.update({f"loop.{name}.gain_margin_dB": loop.gain_margin_dB,
                      f"loop.{name}.phase_margin_deg": loop.phase_margin_deg,
                      f"loop.{name}.peak_sensitivity": loop.peak_sensitivity,
                      f"loop.{name}.gain_crossover_Hz": loop.gain_crossover_rad_s
                      / (2.0 * math.pi)})
    return found


def simulation_values(result: scenarios.Simulations) -> ValueMap:
    """The key numbers of section 5.1 and of the requirement tests (section 3.1.2)."""
    m = result.metrics
    req = result.requirements
    return {
        "sim.step_overshoot_pct": m["nominal"].overshoot_pct,
        "sim.step_settling_time_s": m["nominal"].settling_time_final_s,
        "sim.step_settling_after_ramp_s": m["nominal"].settling_time_s,
        "sim.steady_state_error_N": m["nominal"].steady_state_error_N,
        "sim.disturbance_5mm_max_deviation_N": m["nominal"].disturbance_deviation_N,
        "sim.disturbance_5mm_recovery_time_s": m["nominal"].disturbance_recovery_s,
        "sim.disturbance_10mm_max_deviation_N": m["nominal_10mm"].disturbance_deviation_N,
        "sim.noise.disturbance_5mm_max_deviation_N": m["noise"].disturbance_deviation_N,
        "sim.noise_band_N": scenarios.noise_band_N(result.runs["noise"]),
        "sim.feedforward_5mm_deviation_ratio": (m["feedforward_5mm"].disturbance_deviation_N
                                                / m["nominal"].disturbance_deviation_N),
        "sim.feedforward_10mm_deviation_ratio": (m["feedforward_10mm"].disturbance_deviation_N
                                                 / m["nominal_10mm"].disturbance_deviation_N),
        "sim.uncertain_unstable_runs": float(simulate.unstable_runs(
            result.monte_carlo_spectral_radius)),
        "sim.uncertain_largest_spectral_radius": float(np.max(
            result.monte_carlo_spectral_radius)),
        "req.force_at_max_speed_N": req.force_at_max_speed_N,
        "req.max_force_error_N": max(m["nominal"].disturbance_deviation_N,
                                     m["nominal_10mm"].disturbance_deviation_N),
        "req.sine_disturbance_error_N": req.max_force_error_N,
        "req.bandwidth_100N_Hz": req.bandwidth_100N_Hz,
        "req.steady_state_error_N": req.steady_state_error_N,
    }


def experiment_values(result: scenarios.Experiments) -> ValueMap:
    """The key numbers of section 5.2, for the experiment logs the folder has."""
    measured = result.metrics
    values: ValueMap = {}
    if "step_disturbance_5mm" in measured:
        values["exp.disturbance_5mm_max_deviation_N"] = measured[
            "step_disturbance_5mm"].disturbance_deviation_N
        values["exp.disturbance_5mm_recovery_time_s"] = measured[
            "step_disturbance_5mm"].disturbance_recovery_s
    if "step_disturbance_10mm" in measured:
        values["exp.disturbance_10mm_max_deviation_N"] = measured[
            "step_disturbance_10mm"].disturbance_deviation_N
        values["exp.disturbance_10mm_recovery_time_s"] = measured[
            "step_disturbance_10mm"].disturbance_recovery_s
    for move in ("5mm", "10mm"):
        if f"feedforward_{move}" in measured and f"step_disturbance_{move}" in measured:
            values[f"exp.feedforward_{move}_deviation_ratio"] = (
                measured[f"feedforward_{move}"].disturbance_deviation_N
                / measured[f"step_disturbance_{move}"].disturbance_deviation_N)
            values[f"exp.feedforward_{move}_recovery_ratio"] = (
                measured[f"feedforward_{move}"].disturbance_recovery_s
                / measured[f"step_disturbance_{move}"].disturbance_recovery_s)
    if result.sine is not None:
        values["exp.amplitude_ratio_12Hz"] = result.sine.ratio
        values["exp.sine_ratio_to_reference"] = result.sine.ratio_to_reference
        values["exp.sine_frequency_Hz"] = result.sine.frequency_Hz
        values["exp.sine_command_amplitude_N"] = result.sine.command_amplitude_N
    return values


def observer_values(study: scenarios.ObserverStudy,
                    references: scenarios.References) -> ValueMap:
    """The key numbers of the observer demonstration (chapter 6.2): noise in the force the
    controller acts on, in the current command and in the force itself over the hold before the
    move; the 5 mm disturbance; the worst Monte Carlo deviation and unstable runs."""
    values = {"observer.process_noise_std_A": study.observer.process_noise_std_A,
              "observer.predicted_noise_ratio": study.observer.estimate_noise_ratio}
    for name, run, batch, radius in (
            ("without", study.without, study.monte_carlo_without, study.spectral_radius_without),
            ("with", study.with_observer, study.monte_carlo_with, study.spectral_radius_with)):
        noise = scenarios.noise_metrics(run)
        values.update({
            f"observer.{name}.feedback_error_std_N": noise.feedback_error_std_N,
            f"observer.{name}.current_std_A": noise.current_std_A,
            f"observer.{name}.force_std_N": noise.force_std_N,
            f"observer.{name}.disturbance_5mm_max_deviation_N": scenarios.step_metrics(
                references, run.force_N[0]).disturbance_deviation_N,
            f"observer.{name}.monte_carlo_max_deviation_N": simulate.largest_deviation(
                batch.time_s, batch.force_N, batch.force_ref_N, scenarios.DISTURBANCE_TIME_S),
            f"observer.{name}.monte_carlo_unstable_runs": float(simulate.unstable_runs(radius)),
        })
    return values
