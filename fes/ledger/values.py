"""The key numbers of each stage under stable dotted names (``model.natural_frequency_rad_s``).

The claims registry (:mod:`fes.claims`) names its values by these keys; the ledger page, the
notebooks' hidden assertion cells and ``python -m fes report --json`` all read them. Each function
here is a pure function of one stage's frozen result and returns plain floats, so that a value is
computed from a result in exactly one place.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Mapping

import numpy as np

from fes.design import feedforward
from fes.modelling import model
from fes.sim import scenarios, simulate

if TYPE_CHECKING:
    import control

    from fes.modelling.ident import Identification
    from fes.folder.params import ForcePlantParameters
    from fes.design import reconstruction, synthesis
    from fes.pipeline import ControllerRobustness, Designs, LeadIntervalDesigns

ValueMap = dict[str, float]


def identification_values(result: "Identification") -> ValueMap:
    """The key numbers of section 3.3.

    Parameters
    ----------
    result : Identification
        The identification of section 3.3: the model with friction, the linear fit, the per-record
        fits and the validation.

    Returns
    -------
    dict
        ``ident.*`` key to value: Kp (rad/(A s)) and Tp1 (s) with their standard errors, the
        friction torque (N m), VAF and fit (%), the linear fit's numbers, and the validation's and
        the per-record damping ratio where there are any.
    """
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
    if len(result.per_record) > 1:
        # B = kt / Kp of each estimation record alone, against the joint fit's (eq. 3.26): the
        # largest of B_i / B and B / B_i, in per cent (a ratio, which the fits' last digits
        # leave well defined, unlike the small difference from 1).
        joint = model_fit.process_gain_rad_per_A_s
        values["ident.damping_record_ratio_pct"] = 100.0 * max(
            max(joint / record.process_gain_rad_per_A_s, record.process_gain_rad_per_A_s / joint)
            for record in result.per_record)
    return values


def model_values(parameters: "ForcePlantParameters") -> ValueMap:
    """The key numbers of chapter 3 for the plant in use (eq. 3.15, 3.22, 3.26).

    Parameters
    ----------
    parameters : ForcePlantParameters
        The force plant in use.

    Returns
    -------
    dict
        ``params.*``: the plant's parameters in SI units; ``model.*``: its natural and damped
        frequencies, damping ratio, DC gain (N/A) and the upper pole's real and imaginary parts
        (rad/s).
    """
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
    """The key numbers of one design of section 4.6 (``printed``, ``ours`` or ``optimal``).

    Parameters
    ----------
    name : str
        The design's name in the keys: ``printed``, ``ours`` or ``optimal``.
    design : synthesis.Design
        The design and its analysis.

    Returns
    -------
    dict
        ``design.<name>.*``: gamma, the closed loop's H-infinity norm, the margins (dB, deg) and
        crossovers (rad/s), the bandwidth (Hz), the peak sensitivity, the peak control gain (A/N)
        and internal stability (1 or 0).
    """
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
    """What section 4.6 says of the loop maps of the printed controller (Figures 4.16-4.24).

    Parameters
    ----------
    printed
        The printed controller on the thesis's plant.

    Returns
    -------
    dict
        ``design.printed.map_<source>_to_<output>_low_min_dB`` and ``_low_max_dB`` over the low
        band (Figures 4.19, 4.21, 4.23); the directions the text states, as differences of the
        band's extreme gains (``_low_vs_high_dB``: the low band's largest less the high band's
        smallest, or the reverse, signed so that the thesis's direction is the sign the claim
        asks for); the peak of r -> u over all frequencies (Figure 4.17); the high-band gain of
        n -> e farthest from 0 dB (Figure 4.22) and the largest of n -> y there (Figure 4.24).
    """
    from fes.design import synthesis

    low_band, high_band = synthesis.LOW_FREQUENCY_BAND_RAD_S, synthesis.HIGH_FREQUENCY_BAND_RAD_S

    def gains(output: str, source: str, band: tuple[float, float]) -> tuple[float, float]:
        return synthesis.band_gain_range_dB(printed, output, source, band)

    values: ValueMap = {}
    for output, source in (("e", "d"), ("u", "n")):
        low, high = gains(output, source, low_band)
        values[f"design.printed.map_{source}_to_{output}_low_min_dB"] = low
        values[f"design.printed.map_{source}_to_{output}_low_max_dB"] = high
    # Figure 4.16: the error is suppressed more at low frequencies than at high ones.
    values["design.printed.map_r_to_e_low_vs_high_dB"] = (
        gains("e", "r", low_band)[1] - gains("e", "r", high_band)[0])
    # Figure 4.17: r -> u is small (below 1 A/N) at all frequencies.
    values["design.printed.map_r_to_u_peak_dB"] = synthesis.band_gain_range_dB(
        printed, "u", "r", synthesis.ALL_FREQUENCIES_RAD_S, 600)[1]
    # Figure 4.18: the reference is tracked at low frequencies and not at high ones.
    values["design.printed.map_r_to_y_high_vs_low_dB"] = (
        gains("y", "r", high_band)[1] - gains("y", "r", low_band)[0])
    # Figure 4.20: the controller's gain from d is higher at low frequencies.
    values["design.printed.map_d_to_u_low_vs_high_dB"] = (
        gains("u", "d", low_band)[0] - gains("u", "d", high_band)[1])
    # Figure 4.22: at high frequencies the noise is seen directly on the error (gain near 1).
    low, high = gains("e", "n", high_band)
    values["design.printed.map_n_to_e_high_extreme_dB"] = low if abs(low) > abs(high) else high
    # Figure 4.24: at high frequencies the noise does not reach the output.
    values["design.printed.map_n_to_y_high_max_dB"] = gains("y", "n", high_band)[1]
    return values


INTERVAL_SEPARATOR = "@"
"""A value at one end of the lead interval is keyed ``<value key>@lead_min`` (or ``@lead_max``);
:func:`fes.claims.evaluate` reads the pair as the claim's interval."""


def interval_design_values(study: "LeadIntervalDesigns | None") -> ValueMap:
    """The design values at each end of the lead interval (appendix A.2), keyed
    ``<key>@<end>``, and the interval itself (``recon.*``); empty without a study.

    Parameters
    ----------
    study : LeadIntervalDesigns or None
        The designs at each end of the lead interval; None for none.

    Returns
    -------
    dict
        ``recon.*``: k l^2 (N m), the ends of the nominal interval and of the interval over
        every rounding (mm), the springs (N/mm), each end's k l^2 and the count of printed
        numbers; and the printed and our designs' values (:func:`single_design_values`,
        :func:`map_values`) keyed ``<key>@<end>``.
    """
    if study is None:
        return {}
    interval = study.interval
    ends = interval.ends()
    values: ValueMap = {
        "recon.stiffness_product_N_m": interval.stiffness_product_N_m,
        "recon.nominal_lead_min_mm": 1e3 * interval.nominal.lead_min_m,
        "recon.nominal_lead_max_mm": 1e3 * interval.nominal.lead_max_m,
        "recon.lead_min_mm": 1e3 * ends["lead_min"][0],
        "recon.lead_max_mm": 1e3 * ends["lead_max"][0],
        "recon.spring_min_N_per_mm": 1e-3 * interval.spring_min_N_per_m,
        "recon.spring_max_N_per_mm": 1e-3 * interval.spring_max_N_per_m,
        "recon.stiffness_product_at_lead_min_N_m":
            ends["lead_min"][2].interval.stiffness_product_N_m,
        "recon.stiffness_product_at_lead_max_N_m":
            ends["lead_max"][2].interval.stiffness_product_N_m,
        "recon.rounded_numbers": float(len(interval.numbers)),
    }
    for end, (printed, ours) in study.ends.items():
        at_end = {**single_design_values("printed", printed), **map_values(printed),
                  **single_design_values("ours", ours)}
        values.update({f"{key}{INTERVAL_SEPARATOR}{end}": value for key, value in at_end.items()})
    return values


def rig_point_values(study: "reconstruction.RoundingStudy", lead_m: float,
                     spring_N_per_m: float) -> ValueMap:
    """Where the rig file's lead and spring lie against the reconstruction (appendix A.2).

    Parameters
    ----------
    study
        The lead interval over every rounding.
    lead_m, spring_N_per_m
        The rig file's lead and spring.

    Returns
    -------
    dict
        ``recon.rig_point_curve_offset``: the rig file's k l^2 over the zero pair's, minus 1;
        ``recon.rig_point_in_interval``: 1 where its lead lies in the nominal interval, else 0.
    """
    nominal = study.nominal
    return {
        "recon.rig_point_curve_offset":
            spring_N_per_m * lead_m**2 / nominal.stiffness_product_N_m - 1.0,
        "recon.rig_point_in_interval":
            float(nominal.lead_min_m <= lead_m <= nominal.lead_max_m),
    }


def interval_robustness_values(
        study: "Mapping[str, tuple[ControllerRobustness, ...]] | None") -> ValueMap:
    """The values of section 4.7 at each end of the lead interval, keyed ``<key>@<end>``.

    Parameters
    ----------
    study : Mapping[str, tuple of ControllerRobustness] or None
        Each end's name to the robustness results of its controllers; None for none.

    Returns
    -------
    dict
        :func:`robustness_values` of each result, keyed ``<key>@<end>``; empty without a study.
    """
    values: ValueMap = {}
    for end, results in (study or {}).items():
        for result in results:
            values.update({f"{key}{INTERVAL_SEPARATOR}{end}": value for key, value in
                           robustness_values(result.controller, result).items()})
    return values


def design_values(designs: "Designs") -> ValueMap:
    """The key numbers of chapter 4 (sections 4.1-4.6 and 4.8).

    Parameters
    ----------
    designs : Designs
        The designs of chapter 4 (``printed``, ``ours``, ``optimal``), the feedforward filters and
        constants, and the prefilter's step.

    Returns
    -------
    dict
        :func:`single_design_values` of the three designs, :func:`map_values` of the printed one,
        and ``design.*`` and ``ff.*`` values of the gamma bound, the prefilter and the feedforward.
    """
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
        # Two other readings of "mainly used on high frequency range" (section 4.8): the band of
        # the identification (1-50 Hz, section 3.3) and that of the thesis's Bode plot.
        "ff.constant_gain_1_to_50_Hz": feedforward.mean_gain_over_band(thesis_filter, 1.0, 50.0),
        "ff.constant_gain_0p5_to_500_Hz": feedforward.mean_gain_over_band(thesis_filter, 0.5,
                                                                           500.0),
        "ff.ours.constant_gain": designs.feedforward_ours_constant,
        "design.weights_met": float(designs.weights_met),
        "design.gamma_fallback": float(designs.gamma_rule_applied == "fallback"),
    })
    if designs.feedforward_gain is not None:
        values["design.feedforward_gain_used"] = designs.feedforward_gain
    return values


def robustness_values(name: str, result: "ControllerRobustness") -> ValueMap:
    """The key numbers of section 4.7 for one controller (``printed`` or ``ours``).

    Parameters
    ----------
    name : str
        The controller's name in the keys: ``printed`` or ``ours``.
    result : ControllerRobustness
        Its robust stability and performance results.

    Returns
    -------
    dict
        ``robust.<name>.*``: the RS and RP margins' lower and upper bounds (%), their critical
        frequencies (rad/s), the worst-case gain and the largest nominal performance.
    """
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
    """The key numbers of section 5.1 and of the requirement tests (section 3.1.2).

    Parameters
    ----------
    result : scenarios.Simulations
        The simulations of section 5.1.

    Returns
    -------
    dict
        ``sim.*``: step and disturbance metrics, noise band (N), feedforward ratios and the Monte
        Carlo batch's stability and deviations; ``req.*``: the requirement tests.
    """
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
        "sim.feedforward_largest_deviation_ratio": max(
            m["feedforward_5mm"].disturbance_deviation_N / m["nominal"].disturbance_deviation_N,
            m["feedforward_10mm"].disturbance_deviation_N
            / m["nominal_10mm"].disturbance_deviation_N),
        "sim.uncertain_unstable_runs": float(simulate.unstable_runs(
            result.monte_carlo_spectral_radius)),
        "sim.uncertain_largest_spectral_radius": float(np.max(
            result.monte_carlo_spectral_radius)),
        **uncertain_run_values(result),
        "sim.noise_force_std_pct": 100.0 * scenarios.noise_metrics(
            result.runs["noise"]).force_std_N / scenarios.STEP_N,
        "req.force_at_max_speed_N": req.force_at_max_speed_N,
        "req.max_force_error_N": max(m["nominal"].disturbance_deviation_N,
                                     m["nominal_10mm"].disturbance_deviation_N),
        "req.sine_disturbance_error_N": req.max_force_error_N,
        "req.bandwidth_100N_Hz": req.bandwidth_100N_Hz,
        "req.steady_state_error_N": req.steady_state_error_N,
    }


def uncertain_run_values(result: scenarios.Simulations) -> ValueMap:
    """What section 5.1 says of the runs with sampled uncertain plants and noise (Figures 5.8 and
    5.9): their responses are similar to the nominal one, and the input stays admissible.

    Parameters
    ----------
    result
        The simulations of section 5.1.

    Returns
    -------
    dict
        ``sim.uncertain_deviation_ratio``: the largest deviation after the 5 mm move over all
        sampled plants, over the nominal run's with the same noise (the first sample's seed);
        ``sim.uncertain_peak_current_A``: the largest current command of any sampled run.
    """
    batch = result.runs["monte_carlo_noise"]
    worst = simulate.largest_deviation(batch.time_s, batch.force_N, batch.force_ref_N,
                                       scenarios.DISTURBANCE_TIME_S)
    return {"sim.uncertain_deviation_ratio":
                worst / result.metrics["noise"].disturbance_deviation_N,
            "sim.uncertain_peak_current_A": float(np.max(np.abs(batch.current_cmd_A)))}


def experiment_values(result: scenarios.Experiments) -> ValueMap:
    """The key numbers of section 5.2, for the experiment logs the folder has.

    Parameters
    ----------
    result : scenarios.Experiments
        The metrics and sine read off the folder's experiment logs.

    Returns
    -------
    dict
        ``exp.*``: the deviations (N) and recovery times (s) of the logs present, the feedforward
        ratios where both logs of a move are present, the largest recovery change (%) and the
        sine's ratios, frequency (Hz) and command amplitude (N) where there is a sine.
    """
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
    changes = [m.recovery_change_without_largest_sample for m in measured.values()
               if hasattr(m, "recovery_change_without_largest_sample")]
    if changes:
        values["exp.recovery_largest_sample_change_pct"] = 100.0 * max(changes)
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
    move; the 5 mm disturbance; the worst Monte Carlo deviation and unstable runs.

    Parameters
    ----------
    study : scenarios.ObserverStudy
        The runs without and with the observer.
    references : scenarios.References
        The references of the 5 mm scenario, for :func:`fes.sim.scenarios.step_metrics`.

    Returns
    -------
    dict
        ``observer.*``: the observer's process noise (A) and predicted noise ratio, and for
        ``without`` and ``with`` the standard deviations over the hold, the 5 mm deviation (N), the
        worst Monte Carlo deviation (N) and the number of unstable Monte Carlo loops.
    """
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
