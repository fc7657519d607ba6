"""The scenarios of chapter 5 and the requirement tests of section 3.1.2, run with fes.simulate.

The references of thesis Figure 5.2: a 1000 N force step at t = 1 s, smoothed to the rate limit
(20000 N/s in the thesis) and passed through the prefilter F; the position part held still until
t = 2 s, then moved by 5 mm (or 10 mm) under the speed limit (1000 rpm). The rate and speed
limits, the prefilter, the feedforward, our position controller and the acceleration limit of its
command are the rig's design choices (:mod:`fes.choices`, the thesis's by default; the thesis's
MPC is not specified). Everything runs at the rig's own sample rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

import control
import numpy as np
from numpy.typing import ArrayLike

from fes.design import robust, synthesis
from fes.modelling import plant
from fes.sim import simulate
from fes.lti import loop
from fes.design.feedforward import FeedforwardFilter
from fes.folder.choices import DesignChoices
from fes.folder.params import TWO_PI, ForcePlantParameters, RigConstants

DURATION_S = 3.0
STEP_TIME_S = 1.0
DISTURBANCE_TIME_S = 2.0
STEP_N = 1000.0
SETTLING_BAND = 0.02
"""The thesis's 2 % settling criterion."""
RECOVERY_THRESHOLD_N = 20.0
"""A disturbance has died out when the force stays within 20 N of its reference, the largest
steady-state error section 3.1.2 allows."""
MONTE_CARLO_SAMPLES = 200
"""Uncertain plants drawn for Figures 5.8-5.9 (uniform in the box of section 4.7.3)."""
MONTE_CARLO_SEED = 2026
"""Seed of the Monte Carlo draw and of the load-cell noise."""
SINE_AMPLITUDE_N = 100.0
"""Amplitude of the force sine that the virtual rig commands for the bandwidth experiment of
section 5.2.2 (Figure 5.16), before the prefilter; the analysis reads the amplitude off the
log instead (:func:`experiment_timing`)."""


@dataclass(frozen=True)
class Setup:
    """Everything a scenario needs: plant, controllers, limits, sample time."""

    plant: ForcePlantParameters
    position_gain: float
    position_time_constant_s: float
    position_lead_m: float
    speed_limit_m_per_s: float
    noise_std_N: float
    force_controller: simulate.DiscreteController
    position_controller: simulate.DiscreteController
    prefilter: simulate.DiscreteController
    feedforward_filter: simulate.DiscreteController
    uncertainty: robust.Uncertainty
    sample_time_s: float
    rate_limit_N_per_s: float
    acceleration_limit_m_per_s2: float
    feedforward_gain: float | None
    """The constant of eq. (4.45) the folder's feedforward choice gives, ``None`` for the
    filter Fs of eq. (4.44)."""
    force_current_limit_A: float = math.inf

    def rig(self, delta: np.ndarray | None = None) -> plant.CoupledPlant:
        """The coupled rig, nominal or for perturbations ``delta`` (S, 3).

        Parameters
        ----------
        delta : numpy.ndarray or None, optional
            Normalised perturbations of kt, B and k, one row per plant (S, 3), applied through
            :func:`fes.design.robust.perturbed_parameters` with the setup's ``uncertainty``;
            None for the nominal rig.

        Returns
        -------
        plant.CoupledPlant
            The force plant coupled to the position part, batched over the rows of ``delta``.
        """
        p = self.plant
        if delta is None:
            kt, b, k = p.torque_constant_Nm_per_A, p.damping_N_m_s, p.spring_constant_N_per_m
        else:
            values = robust.perturbed_parameters(p, self.uncertainty, delta)
            kt, b, k = values["kt"], values["B"], values["k"]
        return plant.coupled_rig(kt, p.inertia_kg_m2, b, k, p.lead_m, self.position_gain,
                                 self.position_time_constant_s, self.position_lead_m,
                                 p.torque_constant_Nm_per_A)


def make_setup(constants: RigConstants, design: DesignChoices,
               force_plant: ForcePlantParameters, controller: control.LTI,
               uncertainty: robust.Uncertainty, feedforward_gain: float | None) -> Setup:
    """The sampled loops at the rig's sample rate: the force controller (fast pole removed,
    Tustin), our position PD for P2 and the prefilter of the folder's design choices, and the
    feedforward (``feedforward_gain``, or the filter Fs of eq. 4.44 when it is ``None``).

    Parameters
    ----------
    constants : RigConstants
        The rig's constants: sample time, the position part's process gain, time constant and
        lead, and the force motor's current limit.
    design : DesignChoices
        The folder's design choices: position PD, prefilter, speed, rate and acceleration limits
        and the load-cell noise variance.
    force_plant : ForcePlantParameters
        The force plant's parameters.
    controller : control.LTI
        The continuous force controller, sampled by
        :func:`fes.design.synthesis.sampled_controller`.
    uncertainty : robust.Uncertainty
        The parameter uncertainty, kept for :meth:`Setup.rig`.
    feedforward_gain : float or None
        The constant of eq. (4.45), or None for the filter Fs of eq. (4.44).

    Returns
    -------
    Setup
        The sampled loops, the limits and the noise's standard deviation (N).
    """
    c = constants
    dt = c.sample_time_s
    force = simulate.DiscreteController.from_statespace(
        synthesis.sampled_controller(controller, dt))
    position = simulate.position_pd(c.position_process_gain_rad_per_A_s,
                                    c.position_process_time_constant_s,
                                    design.position_bandwidth_rad_per_s.value,
                                    design.position_damping_ratio.value,
                                    design.position_derivative_filter_s.value, dt)
    prefilter = simulate.DiscreteController.from_statespace(
        control.c2d(control.ss(design.prefilter.transfer_function()), dt, method="tustin"))
    fs = FeedforwardFilter(force_plant.process_gain_rad_per_A_s,
                           force_plant.process_time_constant_s,
                           c.position_process_gain_rad_per_A_s,
                           c.position_process_time_constant_s)
    feedforward_filter = simulate.DiscreteController.from_statespace(
        control.c2d(control.ss(fs.transfer_function()), dt, method="tustin"))
    speed_limit = design.position_speed_limit_rad_per_s.value * c.position_lead_m / TWO_PI
    return Setup(force_plant, c.position_process_gain_rad_per_A_s,
                 c.position_process_time_constant_s, c.position_lead_m, speed_limit,
                 math.sqrt(design.load_cell_noise_variance_N2.value), force, position, prefilter,
                 feedforward_filter, uncertainty, dt, design.force_rate_limit_N_per_s.value,
                 design.position_acceleration_limit_m_per_s2.value, feedforward_gain,
                 force_current_limit_A=c.force_current_limit_A or math.inf)


def filter_signal(filter_: simulate.DiscreteController, signal: np.ndarray) -> np.ndarray:
    """A discrete SISO filter applied to a sampled signal, from rest.

    Parameters
    ----------
    filter_ : simulate.DiscreteController
        The discrete SISO filter (A, B, C, D).
    signal : numpy.ndarray
        The sampled input, one value per sample.

    Returns
    -------
    numpy.ndarray
        The filter's output, the same length as ``signal``, starting from zero state.
    """
    state = np.zeros(filter_.order)
    out = np.empty_like(np.asarray(signal, dtype=float))
    for i, value in enumerate(signal):
        out[i] = filter_.C @ state + filter_.D * value
        state = filter_.A @ state + filter_.B * value
    return out


@dataclass(frozen=True)
class References:
    """The sampled references of thesis Figure 5.2."""

    time_s: np.ndarray
    force_command_N: np.ndarray
    force_ref_N: np.ndarray
    position_target_m: np.ndarray
    position_ref_m: np.ndarray
    rate_limit_N_per_s: float = math.inf
    """The rate limit the force command was shaped with (``inf``: none)."""


def references(setup: Setup, move_m: float = 5e-3, rate_limit: bool = True,
               prefilter: bool = True, duration_s: float = DURATION_S) -> References:
    """The force step and the position move, shaped as section 5.1 describes.

    Parameters
    ----------
    setup : Setup
        The sample time, the rate, speed and acceleration limits and the prefilter.
    move_m : float, optional
        The position move (m) commanded at t = 2 s.
    rate_limit : bool, optional
        Whether the force step is shaped by the setup's rate limit.
    prefilter : bool, optional
        Whether the force reference passes through the prefilter F.
    duration_s : float, optional
        The length of the references (s).

    Returns
    -------
    References
        The time base, the force command and reference (N), and the position target and shaped
        reference (m).
    """
    time = np.arange(int(round(duration_s / setup.sample_time_s)) + 1) * setup.sample_time_s
    command = np.where(time >= STEP_TIME_S, STEP_N, 0.0)
    force = simulate.rate_limit(command, setup.rate_limit_N_per_s, setup.sample_time_s) \
        if rate_limit else command
    if prefilter:
        force = filter_signal(setup.prefilter, force)
    target = np.where(time >= DISTURBANCE_TIME_S, move_m, 0.0)
    position = simulate.shape_position_command(target, setup.speed_limit_m_per_s,
                                               setup.acceleration_limit_m_per_s2,
                                               setup.sample_time_s)
    return References(time, command, force, target, position,
                      setup.rate_limit_N_per_s if rate_limit else math.inf)


def run(setup: Setup, refs: References, *, delta: np.ndarray | None = None, noise: bool = False,
        feedforward: float = 0.0, feedforward_filter: bool = False, designed_feedforward=False,
        seed: int = 0, observer: simulate.ForceEstimator | None = None,
        record: tuple[str, ...] = simulate.SIGNALS) -> simulate.Run:
    """One scenario, nominal or batched over perturbations.

    ``feedforward`` is the constant of eq. (4.45); ``feedforward_filter`` uses Fs of eq. (4.44)
    instead; ``designed_feedforward`` uses the folder's feedforward choice (either); ``observer`` feeds the controller a force estimate (:mod:`fes.observer`); ``record``
    picks the signals to keep (a Monte Carlo batch keeps the force and the current).

    Parameters
    ----------
    setup : Setup
        The rig, controllers, limits and sample time.
    refs : References
        The force and position references.
    delta : numpy.ndarray or None, optional
        Perturbations (S, 3) of the plant (:meth:`Setup.rig`); None for the nominal plant.
    noise : bool, optional
        Whether the load cell adds its noise (the setup's standard deviation).
    feedforward : float, optional
        The constant feedforward gain of eq. (4.45); 0 for none.
    feedforward_filter : bool, optional
        Whether the filter Fs of eq. (4.44) is used instead.
    designed_feedforward : bool, optional
        Whether the folder's feedforward choice is used; it overrides the two above.
    seed : int, optional
        Seed of the load-cell noise.
    observer : simulate.ForceEstimator or None, optional
        A force observer whose estimate the controller is fed; None for the measured force.
    record : tuple of str, optional
        The signals to keep.

    Returns
    -------
    simulate.Run
        The simulated signals, one row per plant.
    """
    if designed_feedforward:
        feedforward_filter = setup.feedforward_gain is None
        feedforward = 0.0 if feedforward_filter else setup.feedforward_gain
    return simulate.simulate(setup.rig(delta), setup.force_controller, setup.position_controller,
                             refs.force_ref_N, refs.position_ref_m, setup.sample_time_s,
                             noise_std_N=setup.noise_std_N if noise else 0.0, rng=seed,
                             force_current_limit_A=setup.force_current_limit_A,
                             feedforward_gain=feedforward,
                             feedforward_filter=setup.feedforward_filter if feedforward_filter
                             else None, force_observer=observer, record=record)


@dataclass(frozen=True)
class StepMetrics:
    """Step response (Figure 5.3) and disturbance rejection (Figure 5.4) of one run."""

    overshoot_pct: float
    settling_time_s: float
    """Our reading: from the end of the rate-limited ramp until the force stays within 2 % of
    the step of its (prefiltered) reference."""
    steady_state_error_N: float
    disturbance_deviation_N: float
    disturbance_recovery_s: float
    settling_time_final_s: float = math.nan
    """The thesis's 2 % criterion: from the step command until the force stays within 2 % of
    the final value (section 5.1)."""


def step_metrics(refs: References, force_N: np.ndarray) -> StepMetrics:
    """The metrics of one force trace.

    Overshoot: largest excess over 1000 N after t = 1 s, before the disturbance, in % of the step.
    Settling, the thesis's criterion: time after the step command until the force stays within
    2 % of the 1000 N final value; and ours: time after the rate-limited command reaches 1000 N
    until the force stays within 2 % of the step of its reference. Steady-state error: mean |F - reference| over the 0.2 s
    before the disturbance. Disturbance: largest |F - reference| after t = 2 s, and the time until
    it stays below :data:`RECOVERY_THRESHOLD_N`.

    Parameters
    ----------
    refs : References
        The references of the run, with the rate limit its command was shaped with.
    force_N : numpy.ndarray
        The simulated force (N) of one plant, on ``refs.time_s``.

    Returns
    -------
    StepMetrics
        Overshoot (%), both settling times (s), steady-state error (N), and the disturbance's
        largest deviation (N) and recovery time (s).
    """
    time = refs.time_s
    before = time < DISTURBANCE_TIME_S
    ramp_done = STEP_TIME_S + STEP_N / refs.rate_limit_N_per_s
    error = force_N - refs.force_ref_N
    settling = simulate.settling_time_s(time, force_N, ramp_done, refs.force_ref_N,
                                        SETTLING_BAND * STEP_N, until_s=DISTURBANCE_TIME_S)
    window = (time >= DISTURBANCE_TIME_S - 0.2) & before
    final = simulate.settling_time_s(time, force_N, STEP_TIME_S, STEP_N, SETTLING_BAND * STEP_N,
                                     until_s=DISTURBANCE_TIME_S)
    return StepMetrics(
        overshoot_pct=simulate.overshoot_pct(time[before], force_N[before], STEP_TIME_S, STEP_N),
        settling_time_s=settling,
        steady_state_error_N=float(np.mean(np.abs(error[window]))),
        disturbance_deviation_N=simulate.largest_deviation(time, force_N, refs.force_ref_N,
                                                           DISTURBANCE_TIME_S),
        disturbance_recovery_s=simulate.recovery_time_s(time, force_N, refs.force_ref_N,
                                                        DISTURBANCE_TIME_S,
                                                        RECOVERY_THRESHOLD_N),
        settling_time_final_s=final)


HOLD_S = 0.5
"""The part of the 1000 N hold before the move over which noise is measured."""


def hold_window(time_s: np.ndarray, length_s: float = HOLD_S) -> np.ndarray:
    """Samples of the last ``length_s`` of the hold, before the position part moves.

    Parameters
    ----------
    time_s : numpy.ndarray
        The samples' times (s).
    length_s : float, optional
        The length of the window (s), ending at the move at t = 2 s.

    Returns
    -------
    numpy.ndarray
        Boolean mask of the samples in the window.
    """
    time = np.asarray(time_s)
    return (time >= DISTURBANCE_TIME_S - length_s) & (time < DISTURBANCE_TIME_S)


@dataclass(frozen=True)
class NoiseMetrics:
    """Standard deviations over the hold (:func:`hold_window`) of one run with load-cell noise."""

    feedback_error_std_N: float
    """Of the force the controller acted on minus the true force (the noise that reaches it)."""
    current_std_A: float
    """Of the force motor's current command."""
    force_std_N: float
    """Of the true spring force."""


def noise_metrics(run: simulate.Run, sample: int = 0) -> NoiseMetrics:
    """How much load-cell noise reaches the controller, the motor and the load in one run.

    Parameters
    ----------
    run : simulate.Run
        A run with load-cell noise.
    sample : int, optional
        The plant of the batch to read.

    Returns
    -------
    NoiseMetrics
        The standard deviations over the hold of the feedback error (N), the current command (A)
        and the true force (N).
    """
    hold = hold_window(run.time_s)
    force = run.force_N[sample][hold]
    return NoiseMetrics(float(np.std(run.feedback_force_N[sample][hold] - force)),
                        float(np.std(run.current_cmd_A[sample][hold])), float(np.std(force)))


def noise_band_N(run: simulate.Run, sample: int = 0) -> float:
    """Peak-to-peak of the simulated load-cell noise (reading less true force) over the hold of
    :func:`hold_window`: the band the thesis reads off its load cell's record (Figure 5.5).

    Parameters
    ----------
    run : simulate.Run
        A run with load-cell noise.
    sample : int, optional
        The plant of the batch to read.

    Returns
    -------
    float
        Peak-to-peak of the measured less the true force over the hold (N).
    """
    hold = hold_window(run.time_s)
    noise = run.measured_force_N[sample][hold] - run.force_N[sample][hold]
    return float(np.max(noise) - np.min(noise))


def gaussian_band_N(std_N: float, samples: np.ndarray, draws: int = 400,
                    seed: int = 0) -> np.ndarray:
    """The mean peak-to-peak of ``samples`` white Gaussian readings of standard deviation
    ``std_N``, for each length in ``samples`` (Monte Carlo, ``draws`` records per length, random
    stream ``numpy.random.default_rng(seed)``). A band read off a record grows with the record's
    length, roughly as 2 std sqrt(2 ln n).

    Parameters
    ----------
    std_N : float
        Standard deviation of the readings (N).
    samples : numpy.ndarray
        Record lengths, in samples.
    draws : int, optional
        Records drawn per length.
    seed : int, optional
        Seed of the random stream.

    Returns
    -------
    numpy.ndarray
        The mean peak-to-peak (N) for each length in ``samples``.
    """
    rng = np.random.default_rng(seed)
    lengths = np.asarray(samples, dtype=int)
    readings = rng.standard_normal((draws, int(lengths.max())))
    running_max = np.maximum.accumulate(readings, axis=1)
    running_min = np.minimum.accumulate(readings, axis=1)
    spans = running_max[:, lengths - 1] - running_min[:, lengths - 1]
    return std_N * spans.mean(axis=0)


def fit_sine(time_s: np.ndarray, signal: np.ndarray, frequency_Hz: float) -> tuple[float, float]:
    """Amplitude and phase (rad) of the sine of a given frequency that best fits a signal.

    Least squares on [sin, cos, 1]; used for the bandwidth sweep and the 12 Hz test (Fig. 5.16).

    Parameters
    ----------
    time_s : numpy.ndarray
        The samples' times (s).
    signal : numpy.ndarray
        The sampled signal.
    frequency_Hz : float
        The frequency of the fitted sine (Hz).

    Returns
    -------
    amplitude : float
        The sine's amplitude, in the signal's units.
    phase : float
        Its phase (rad), of a sin(phase) + b cos(phase) read as atan2(b, a).
    """
    phase = TWO_PI * frequency_Hz * np.asarray(time_s)
    basis = np.column_stack([np.sin(phase), np.cos(phase), np.ones_like(phase)])
    (a, b, _), *_ = np.linalg.lstsq(basis, np.asarray(signal, dtype=float), rcond=None)
    return float(math.hypot(a, b)), float(math.atan2(b, a))


@dataclass(frozen=True)
class RequirementTests:
    """Section 3.1.2 tested in simulation (nominal plant, feedforward on)."""

    force_at_max_speed_N: float
    max_force_error_N: float
    bandwidth_100N_Hz: float
    steady_state_error_N: float
    sweep_frequency_Hz: np.ndarray = field(repr=False)
    sweep_amplitude_ratio: np.ndarray = field(repr=False)

    def amplitude_ratio_at(self, frequency_Hz: float) -> float:
        """The swept amplitude ratio at one frequency, interpolated in log frequency: the
        tracking response at the frequency a requirement names, a reading that stays
        well-conditioned where the first 1/sqrt(2) crossing does not (a plateau near -3 dB,
        chapter 4's bandwidth section).

        Parameters
        ----------
        frequency_Hz
            Inside the swept band.

        Returns
        -------
        float
            The force amplitude over the commanded amplitude.
        """
        return float(np.interp(math.log(frequency_Hz), np.log(self.sweep_frequency_Hz),
                               self.sweep_amplitude_ratio))


Requirements = RequirementTests
"""The old name of :class:`RequirementTests`, which :class:`fes.folder.requirements.Requirements`
(the rig's requirements, not their tests) also had; kept for code written before."""


def requirements(setup: Setup, max_speed_m_per_s: float, stroke_m: float,
                 nominal: StepMetrics, amplitude_N: float = 100.0) -> RequirementTests:
    """Each requirement of section 3.1.2 with the scenario that tests it.

    * Force at speed: 1000 N held while the position part moves at the largest speed of
      Table 3.1 (its 1000 rpm limit raised for this test) over its stroke; the smallest force
      during the constant-speed part.
    * Tracking error: a 1 Hz sinusoidal position move whose peak speed is the largest speed; the
      largest force error after the first period.
    * Bandwidth at ``amplitude_N`` (the thesis's 100 N, or the rig's ``[requirements]``): a sine
      of that amplitude on top of 1000 N at each frequency of a sweep, with its amplitude ratio
      fitted; the first frequency below 1/sqrt(2).
    * Steady-state error: as in :func:`step_metrics`, of the ``nominal`` scenario's metrics.

    Parameters
    ----------
    setup : Setup
        The rig, controllers, limits and sample time.
    max_speed_m_per_s : float
        The largest speed of the position part (m/s), Table 3.1.
    stroke_m : float
        The position part's stroke (m).
    nominal : StepMetrics
        The nominal scenario's metrics, whose steady-state error is reported.
    amplitude_N : float, optional
        The sine amplitude of the bandwidth test (N).

    Returns
    -------
    RequirementTests
        The smallest force at speed (N), the largest tracking error (N), the bandwidth (Hz), the
        steady-state error (N) and the swept frequencies (Hz) with their amplitude ratios.
    """
    dt = setup.sample_time_s
    rig = setup.rig()
    hold = lambda t: simulate.rate_limit(np.where(t >= 0.2, STEP_N, 0.0),  # noqa: E731
                                         setup.rate_limit_N_per_s, dt)
    feedforward = {"feedforward_gain": setup.feedforward_gain or 0.0,
                   "feedforward_filter": (setup.feedforward_filter
                                          if setup.feedforward_gain is None else None)}
    # Force at speed: a ramp over the stroke at the largest speed, with feedforward.
    time = np.arange(int(2.0 / dt) + 1) * dt
    travel = np.clip((time - 0.8) * max_speed_m_per_s, 0.0, stroke_m)
    moving = simulate.simulate(rig, setup.force_controller, setup.position_controller,
                               hold(time), travel, dt, **feedforward,
                               force_current_limit_A=setup.force_current_limit_A)
    speed_phase = (time > 0.9) & (time < 0.8 + stroke_m / max_speed_m_per_s)
    force_at_speed = float(np.min(moving.force_N[0][speed_phase]))
    # Tracking error under a 1 Hz position disturbance.
    time = np.arange(int(3.0 / dt) + 1) * dt
    amplitude = max_speed_m_per_s / TWO_PI
    wave = np.where(time >= 0.8, amplitude * np.sin(TWO_PI * (time - 0.8)), 0.0)
    shaken = simulate.simulate(rig, setup.force_controller, setup.position_controller,
                               hold(time), wave, dt, **feedforward,
                               force_current_limit_A=setup.force_current_limit_A)
    settled = time >= 1.8
    max_error = float(np.max(np.abs(shaken.force_N[0][settled] - hold(time)[settled])))
    # Bandwidth at 100 N: a sine of 100 N on the 1000 N hold, through the prefilter as any
    # command is, at each frequency of the sweep.
    frequencies = np.array([1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 11.0, 12.0, 13.0, 14.0, 16.0, 20.0,
                            25.0, 32.0, 40.0, 50.0, 64.0, 80.0, 100.0])
    frequencies = frequencies[frequencies < 0.25 / dt]
    time = np.arange(int(3.0 / dt) + 1) * dt
    window = time >= 1.5
    sines = amplitude_N * np.sin(TWO_PI * frequencies[:, None] * time[None, :]) * (time >= 0.5)
    references_N = np.array([filter_signal(setup.prefilter, hold(time) + sine) for sine in sines])
    sweep = simulate.simulate(setup.rig(np.zeros((frequencies.size, 3))), setup.force_controller,
                              setup.position_controller, references_N, np.zeros_like(time), dt,
                              force_current_limit_A=setup.force_current_limit_A,
                              record=("force",))
    ratios = np.array([fit_sine(time[window], force[window], f)[0] / amplitude_N
                       for f, force in zip(frequencies, sweep.force_N)])
    below = np.flatnonzero(ratios < 1.0 / math.sqrt(2.0))
    if below.size and below[0] > 0:
        i = int(below[0])
        x0, x1 = math.log(frequencies[i - 1]), math.log(frequencies[i])
        y0, y1 = ratios[i - 1], ratios[i]
        bandwidth = math.exp(x0 + (1.0 / math.sqrt(2.0) - y0) * (x1 - x0) / (y1 - y0))
    else:
        bandwidth = math.inf if not below.size else float(frequencies[0])
    return RequirementTests(force_at_speed, max_error, bandwidth, nominal.steady_state_error_N,
                        frequencies, ratios)


@dataclass(frozen=True)
class ExperimentTiming:
    """What an experiment log commanded, read off its own reference columns.

    ``step_time_s``: where the force reference first leaves its initial value; ``step_N``: the level it holds before the disturbance, less the initial value;
    ``move_time_s``: the first sample where the position reference leaves its initial value
    (``None``: no move); ``move_mm``: its final change; ``sine_*``: a sine on the force
    reference after the step (``None``: none), its start, frequency and amplitude in the
    reference (after the prefilter), found where the reference first swings by 1 % of the
    sine's amplitude away from its hold; ``disturbance_time_s``: the move, else the sine, else the
    end of the log.
    """

    step_time_s: float
    step_N: float
    move_time_s: float | None
    move_mm: float
    sine_start_s: float | None
    sine_frequency_Hz: float | None
    sine_reference_amplitude_N: float | None
    disturbance_time_s: float


SINE_SETTLE_S = 0.2
"""The part of a sine left out of its fit: the prefilter's transient (section 5.2.2)."""


def _best_frequency(time_s: np.ndarray, signal: np.ndarray) -> float:
    """The frequency of the sine in ``signal``: the FFT's peak, refined by least squares."""
    detrended = signal - np.mean(signal)
    dt = float(np.median(np.diff(time_s)))
    spectrum = np.abs(np.fft.rfft(detrended * np.hanning(detrended.size)))
    frequencies = np.fft.rfftfreq(detrended.size, dt)
    peak = int(np.argmax(spectrum[1:])) + 1
    step = frequencies[1]
    low, high = max(frequencies[peak] - step, step / 4), frequencies[peak] + step

    def residual(frequency: float) -> float:
        phase = TWO_PI * frequency * time_s
        basis = np.column_stack([np.sin(phase), np.cos(phase), np.ones_like(phase)])
        _, sums, *_ = np.linalg.lstsq(basis, signal, rcond=None)
        return float(sums[0]) if sums.size else 0.0

    golden = (math.sqrt(5.0) - 1.0) / 2.0
    for _ in range(60):
        a, b = high - golden * (high - low), low + golden * (high - low)
        if residual(a) < residual(b):
            high = b
        else:
            low = a
    return 0.5 * (low + high)


def experiment_timing(time_s: np.ndarray, force_ref_N: np.ndarray,
                      position_ref_mm: np.ndarray) -> ExperimentTiming:
    """Read the step, the move and a sine off a log's reference columns (see
    :class:`ExperimentTiming`); nothing is taken from a generator's constants.

    Parameters
    ----------
    time_s : numpy.ndarray
        The log's time column (s).
    force_ref_N : numpy.ndarray
        The log's force reference (N).
    position_ref_mm : numpy.ndarray
        The log's position reference (mm).

    Returns
    -------
    ExperimentTiming
        The step, the move and the sine found in the references.
    """
    time = np.asarray(time_s, dtype=float)
    force = np.asarray(force_ref_N, dtype=float)
    position = np.asarray(position_ref_mm, dtype=float)
    span = float(np.ptp(force))
    rising = np.flatnonzero(np.abs(force - force[0]) > 1e-6 * span) if span > 0 else []
    step_time = float(time[rising[0]]) if len(rising) else float(time[0])
    moved = np.flatnonzero(np.abs(position - position[0]) > 1e-9 * max(1.0, np.ptp(position)))
    move_time = float(time[moved[0]]) if moved.size else None
    move_mm = float(position[-1] - position[0])
    # A sine: what is left of the reference after the step has settled, if it oscillates.
    settled = time >= step_time + SINE_SETTLE_S
    if move_time is not None:
        settled &= time < move_time
    sine_start = sine_frequency = sine_amplitude = None
    if np.count_nonzero(settled) > 20:
        tail = force[settled]
        hold = float(np.median(tail))
        swing = np.abs(tail - hold)
        if span > 0 and np.max(swing) > 0.02 * span:
            start = float(time[settled][np.flatnonzero(swing > 0.01 * np.max(swing))[0]])
            fit = time >= start + SINE_SETTLE_S
            frequency = (_best_frequency(time[fit], force[fit]) if np.count_nonzero(fit) > 20
                         else 0.0)
            if np.count_nonzero(fit) * frequency * float(np.median(np.diff(time))) >= 2.0:
                sine_start, sine_frequency = start, float(frequency)
                sine_amplitude, _ = fit_sine(time[fit], force[fit], frequency)
    before = (time >= step_time) & (time < (move_time or sine_start or math.inf))
    hold_level = (float(np.median(force[before][-max(1, np.count_nonzero(before) // 4):]))
                  if np.any(before) else float(force[-1]))
    disturbance = move_time if move_time is not None else (
        sine_start if sine_start is not None else float(time[-1]))
    return ExperimentTiming(step_time, hold_level - float(force[0]), move_time, move_mm,
                            sine_start, sine_frequency, sine_amplitude, disturbance)


@dataclass(frozen=True)
class ExperimentMetrics:
    """What section 5.2 reads off a logged experiment with a position move."""

    disturbance_deviation_N: float
    disturbance_recovery_s: float
    recovery_without_largest_sample_s: float = math.nan
    """The recovery time read again with the log's single largest error sample after the move
    replaced by the mean of its two neighbours: a metric that one sample sets moves here."""

    @property
    def recovery_change_without_largest_sample(self) -> float:
        """The relative change of the recovery time when the largest sample is removed (0 where
        both times are 0)."""
        if self.disturbance_recovery_s == 0.0:
            return 0.0 if self.recovery_without_largest_sample_s == 0.0 else math.inf
        return abs(self.recovery_without_largest_sample_s - self.disturbance_recovery_s) / (
            self.disturbance_recovery_s)


def without_largest_sample(time_s: np.ndarray, error: np.ndarray, start_s: float) -> np.ndarray:
    """``error`` with its largest-magnitude sample after ``start_s`` replaced by the mean of its
    two neighbours.

    Parameters
    ----------
    time_s
        The samples' times.
    error
        A logged force error, one value per sample.
    start_s
        Only samples from this time on are considered.

    Returns
    -------
    numpy.ndarray
        A copy with that one sample replaced.
    """
    values = np.array(error, dtype=float)
    after = np.flatnonzero(np.asarray(time_s) >= start_s)
    i = int(after[np.argmax(np.abs(values[after]))])
    neighbours = [values[j] for j in (i - 1, i + 1) if 0 <= j < values.size]
    values[i] = float(np.mean(neighbours))
    return values


LOG_SMOOTHING_S = 0.015
"""The window of the centred moving average through which section 5.2 reads a logged force
error. A log carries the load cell's noise (the thesis's Gaussian of 10 N^2, a band of about 20 N)
and now and then a sample far out; read raw, one such sample sets the largest deviation or, if it
comes late, the recovery time (a single -20.4 N sample set a recovery of 0.415 s where the error
had died out at 0.29 s). The thesis reads its numbers off plots of the logged force, where the
eye does this averaging. 15 ms keeps the disturbance's own shape (it lasts a few hundred ms) and
takes the noise's band to a few newtons."""


def smoothed(signal: np.ndarray, samples: int) -> np.ndarray:
    """A centred moving average over ``samples`` samples (odd), shorter at the ends.

    Parameters
    ----------
    signal
        The samples.
    samples
        The window's length in samples; an even length is made odd.

    Returns
    -------
    numpy.ndarray
        The average, the same length as ``signal``; it does not shift the signal in time.

    >>> smoothed(np.array([0.0, 0.0, 3.0, 0.0, 0.0]), 3)
    array([0., 1., 1., 1., 0.])
    """
    values = np.asarray(signal, dtype=float)
    half = max(int(samples) // 2, 0)
    if half == 0 or values.size == 0:
        return values.copy()
    total = np.concatenate([[0.0], np.cumsum(values)])
    index = np.arange(values.size)
    low, high = np.maximum(index - half, 0), np.minimum(index + half + 1, values.size)
    return (total[high] - total[low]) / (high - low)


def experiment_metrics(time_s: np.ndarray, force_ref_N: np.ndarray, force_N: np.ndarray,
                       move_time_s: float) -> ExperimentMetrics:
    """Largest |F - reference| after the position move at ``move_time_s`` and the time until it
    stays within :data:`RECOVERY_THRESHOLD_N`, from a log's columns, both read off the error
    smoothed over :data:`LOG_SMOOTHING_S` (:func:`smoothed`) so that no single sample sets them.

    Parameters
    ----------
    time_s : numpy.ndarray
        The log's time column (s).
    force_ref_N : numpy.ndarray
        The log's force reference (N).
    force_N : numpy.ndarray
        The log's measured force (N).
    move_time_s : float
        The start of the position move (s).

    Returns
    -------
    ExperimentMetrics
        The largest smoothed deviation (N), the recovery time (s), and the recovery time with the
        largest error sample removed (s).
    """
    time = np.asarray(time_s, dtype=float)
    step = float(np.median(np.diff(time)))
    window = int(round(LOG_SMOOTHING_S / step)) | 1
    raw = np.asarray(force_N) - np.asarray(force_ref_N)
    error = smoothed(raw, window)
    zero = np.zeros_like(error)
    again = smoothed(without_largest_sample(time, raw, move_time_s), window)
    return ExperimentMetrics(
        simulate.largest_deviation(time, error, zero, move_time_s),
        simulate.recovery_time_s(time, error, zero, move_time_s, RECOVERY_THRESHOLD_N),
        simulate.recovery_time_s(time, again, zero, move_time_s, RECOVERY_THRESHOLD_N))


def sine_amplitude_ratio(time_s: np.ndarray, force_N: np.ndarray, frequency_Hz: float,
                         command_amplitude_N: float, start_s: float) -> float:
    """Amplitude of the logged force's sine over the commanded amplitude (Figure 5.16).

    Parameters
    ----------
    time_s : numpy.ndarray
        The log's time column (s).
    force_N : numpy.ndarray
        The logged force (N).
    frequency_Hz : float
        The sine's frequency (Hz).
    command_amplitude_N : float
        The commanded amplitude (N).
    start_s : float
        The fit uses the samples from this time on (s).

    Returns
    -------
    float
        The fitted force amplitude over ``command_amplitude_N``.
    """
    window = np.asarray(time_s) >= start_s
    amplitude, _ = fit_sine(np.asarray(time_s)[window], np.asarray(force_N)[window],
                            frequency_Hz)
    return amplitude / command_amplitude_N


def prefilter_gain(prefilter: simulate.DiscreteController, frequency_Hz: float,
                   sample_time_s: float) -> float:
    """|F(e^{j w Ts})| of the sampled prefilter at one frequency.

    Parameters
    ----------
    prefilter : simulate.DiscreteController
        The sampled prefilter.
    frequency_Hz : float
        The frequency (Hz).
    sample_time_s : float
        The prefilter's sample time Ts (s).

    Returns
    -------
    float
        The gain's magnitude at that frequency.
    """
    z = np.exp(2j * math.pi * frequency_Hz * sample_time_s)
    resolvent = np.linalg.solve(z * np.eye(prefilter.order) - prefilter.A, prefilter.B)
    return float(abs(prefilter.C @ resolvent + prefilter.D))


@dataclass(frozen=True)
class SineResult:
    """The bandwidth experiment of Figure 5.16 read off its log.

    ``command_amplitude_N`` is the sine before the prefilter, recovered from the logged
    reference through the prefilter's gain at the fitted frequency; ``ratio`` is the logged
    force's amplitude over it (|F T| at that frequency, the thesis's reading), and
    ``ratio_to_reference`` over the logged reference (|T|).
    """

    scenario: str
    frequency_Hz: float
    reference_amplitude_N: float
    command_amplitude_N: float
    force_amplitude_N: float
    fit_start_s: float

    @property
    def ratio(self) -> float:
        return self.force_amplitude_N / self.command_amplitude_N

    @property
    def ratio_to_reference(self) -> float:
        return self.force_amplitude_N / self.reference_amplitude_N


@dataclass(frozen=True)
class Experiments:
    """Section 5.2 read off a data folder's experiment logs: the timing of every log, the
    disturbance metrics of every log with a move, and the sine of the bandwidth experiment
    when a log has one."""

    timing: Mapping[str, ExperimentTiming]
    metrics: Mapping[str, ExperimentMetrics]
    sine: SineResult | None


def experiments(logs: Mapping[str, Any], prefilter: simulate.DiscreteController,
                sample_time_s: float) -> Experiments:
    """The timing and metrics of every experiment log (by scenario), and the sine of Figure
    5.16 from the first log that has one (the prefilter is the rig's, sampled, to recover the
    commanded amplitude).

    Parameters
    ----------
    logs : Mapping[str, Any]
        The experiment logs by scenario, each with columns ``time_s``, ``force_ref_N``,
        ``force_N`` and ``position_ref_mm``.
    prefilter : simulate.DiscreteController
        The rig's prefilter, sampled.
    sample_time_s : float
        The prefilter's sample time (s).

    Returns
    -------
    Experiments
        The timing of every log, the metrics of every log with a move, and the sine result (None
        if no log has a sine).
    """
    timing = {scenario: experiment_timing(log["time_s"], log["force_ref_N"],
                                          log["position_ref_mm"])
              for scenario, log in logs.items()}
    metrics = {scenario: experiment_metrics(log["time_s"], log["force_ref_N"], log["force_N"],
                                            timing[scenario].move_time_s)
               for scenario, log in logs.items() if timing[scenario].move_time_s is not None}
    sine = None
    for scenario, log in logs.items():
        found = timing[scenario]
        if found.sine_frequency_Hz is None:
            continue
        start = found.sine_start_s + SINE_SETTLE_S
        window = np.asarray(log["time_s"]) >= start
        amplitude, _ = fit_sine(np.asarray(log["time_s"])[window],
                                np.asarray(log["force_N"])[window], found.sine_frequency_Hz)
        gain = prefilter_gain(prefilter, found.sine_frequency_Hz, sample_time_s)
        sine = SineResult(scenario, found.sine_frequency_Hz, found.sine_reference_amplitude_N,
                          found.sine_reference_amplitude_N / gain, amplitude, start)
        break
    return Experiments(MappingProxyType(timing), MappingProxyType(metrics), sine)


def uses_feedforward(scenario: str) -> bool:
    """Whether an experiment ran with the feedforward: its scenario name says so
    (``feedforward_5mm``; data/README.md).

    Parameters
    ----------
    scenario : str
        The experiment's scenario name.

    Returns
    -------
    bool
        True if the name starts with ``feedforward``.
    """
    return scenario.startswith("feedforward")


def simulate_log(setup: Setup, log: Any, feedforward: bool) -> simulate.Run:
    """The simulation of section 5.1 run on a log's own references and time base: the twin of
    that experiment, at the rig's sample rate (``feedforward``: the folder's choice).

    Parameters
    ----------
    setup : Setup
        The rig, controllers, limits and sample time.
    log : Any
        The experiment log, with columns ``force_ref_N`` (N) and ``position_ref_mm`` (mm).
    feedforward : bool
        Whether the folder's feedforward choice is used.

    Returns
    -------
    simulate.Run
        The simulated force and current on the nominal rig.
    """
    return simulate.simulate(setup.rig(), setup.force_controller, setup.position_controller,
                             np.asarray(log["force_ref_N"]),
                             1e-3 * np.asarray(log["position_ref_mm"]), setup.sample_time_s,
                             force_current_limit_A=setup.force_current_limit_A,
                             feedforward_gain=(setup.feedforward_gain or 0.0) if feedforward
                             else 0.0,
                             feedforward_filter=setup.feedforward_filter
                             if feedforward and setup.feedforward_gain is None else None,
                             record=("force", "current"))


@dataclass(frozen=True)
class Simulations:
    """The simulation scenarios of section 5.1 for one controller on one plant.

    ``runs`` by name: ``nominal`` (step and 5 mm move), ``noise`` (with load-cell noise),
    ``feedforward_5mm`` (the folder's feedforward choice, eq. 4.45 by default),
    ``feedforward_filter_5mm`` (the filter of eq. 4.44), the same three for the
    10 mm move, and the Monte Carlo batches ``monte_carlo`` and ``monte_carlo_noise`` (force
    and current).
    ``metrics`` holds the step metrics of every run that is not a batch.
    """

    setup: Setup
    references_5mm: References
    references_10mm: References
    runs: Mapping[str, simulate.Run]
    metrics: Mapping[str, StepMetrics]
    monte_carlo_delta: np.ndarray
    monte_carlo_seed: int
    requirements: RequirementTests
    monte_carlo_spectral_radius: np.ndarray = field(repr=False)
    """Of each Monte Carlo plant's sampled closed loop (:func:`fes.simulate.closed_loop_matrix`):
    below 1 for a stable loop. The batches with and without noise share their plants."""


def simulations(setup: Setup, max_speed_m_per_s: float, stroke_m: float,
                samples: int = MONTE_CARLO_SAMPLES, seed: int = MONTE_CARLO_SEED,
                bandwidth_amplitude_N: float = 100.0) -> Simulations:
    """Every scenario of section 5.1: step and 5 mm disturbance, with and without noise and
    feedforward, the 10 mm move, the Monte Carlo batches (``samples`` plants drawn uniformly from
    the box with ``seed``, which also seeds the noise) and the requirement tests.

    Parameters
    ----------
    setup : Setup
        The rig, controllers, limits and sample time.
    max_speed_m_per_s : float
        The largest speed of the position part (m/s), for :func:`requirements`.
    stroke_m : float
        The position part's stroke (m), for :func:`requirements`.
    samples : int, optional
        Plants drawn for the Monte Carlo batches.
    seed : int, optional
        Seed of the draw and of the noise.
    bandwidth_amplitude_N : float, optional
        The sine amplitude of the bandwidth test (N).

    Returns
    -------
    Simulations
        The references, runs, step metrics, Monte Carlo draw, requirement tests and the Monte
        Carlo loops' spectral radii.
    """
    refs5 = references(setup, 5e-3)
    refs10 = references(setup, 10e-3)
    delta = np.random.default_rng(seed).uniform(-1.0, 1.0, (samples, 3))
    delta.flags.writeable = False
    runs = {
        "nominal": run(setup, refs5),
        "noise": run(setup, refs5, noise=True, seed=seed),
        "feedforward_5mm": run(setup, refs5, designed_feedforward=True),
        "feedforward_filter_5mm": run(setup, refs5, feedforward_filter=True),
        "nominal_10mm": run(setup, refs10),
        "feedforward_10mm": run(setup, refs10, designed_feedforward=True),
        "feedforward_filter_10mm": run(setup, refs10, feedforward_filter=True),
        "monte_carlo": run(setup, refs5, delta=delta, record=("force", "current")),
        "monte_carlo_noise": run(setup, refs5, delta=delta, noise=True, seed=seed,
                                 record=("force", "current")),
    }
    metrics = {name: step_metrics(refs10 if "10mm" in name else refs5, result.force_N[0])
               for name, result in runs.items() if not name.startswith("monte_carlo")}
    return Simulations(setup, refs5, refs10, MappingProxyType(runs), MappingProxyType(metrics),
                       delta, seed, requirements(setup, max_speed_m_per_s, stroke_m,
                                                 metrics["nominal"], bandwidth_amplitude_N),
                       loop_spectral_radius(setup, delta))


def loop_spectral_radius(setup: Setup, delta: np.ndarray,
                         observer: simulate.ForceEstimator | None = None) -> np.ndarray:
    """The spectral radius of the sampled closed loop for each perturbation of ``delta``.

    Parameters
    ----------
    setup : Setup
        The rig, controllers and sample time.
    delta : numpy.ndarray
        Perturbations (S, 3) of the plant (:meth:`Setup.rig`).
    observer : simulate.ForceEstimator or None, optional
        A force observer in the loop; None for none.

    Returns
    -------
    numpy.ndarray
        The spectral radius of each plant's sampled closed loop (read-only); below 1 is stable.
    """
    radius = simulate.spectral_radius(simulate.closed_loop_matrix(
        setup.rig(delta), setup.force_controller, setup.position_controller,
        setup.sample_time_s, force_observer=observer))
    radius.flags.writeable = False
    return radius


@dataclass(frozen=True)
class ObserverStudy:
    """Chapter 6.2: the 5 mm scenario with load-cell noise, without and with a force observer,
    nominal and over the Monte Carlo batch, all with the same noise sequence."""

    observer: simulate.ForceEstimator
    without: simulate.Run
    with_observer: simulate.Run
    monte_carlo_without: simulate.Run
    monte_carlo_with: simulate.Run
    spectral_radius_without: np.ndarray = field(repr=False)
    spectral_radius_with: np.ndarray = field(repr=False)
    """Of each Monte Carlo plant's sampled closed loop, without and with the observer."""


def observer_study(result: Simulations, observer: simulate.ForceEstimator) -> ObserverStudy:
    """The observer in the loop of section 5.1, against the runs of ``result`` without it.

    Parameters
    ----------
    result : Simulations
        The simulations whose noise runs, Monte Carlo draw and seed are reused.
    observer : simulate.ForceEstimator
        The force observer.

    Returns
    -------
    ObserverStudy
        The runs without and with the observer, nominal and over the batch, and the batch's
        spectral radii without and with it.
    """
    setup, refs, seed = result.setup, result.references_5mm, result.monte_carlo_seed
    return ObserverStudy(
        observer, result.runs["noise"],
        run(setup, refs, noise=True, seed=seed, observer=observer),
        result.runs["monte_carlo_noise"],
        run(setup, refs, delta=result.monte_carlo_delta, noise=True, seed=seed,
            observer=observer, record=("force",)),
        result.monte_carlo_spectral_radius,
        loop_spectral_radius(setup, result.monte_carlo_delta, observer))


@dataclass(frozen=True)
class PlantInputMargins:
    """The sampled coupled loop broken at the force motor's current input
    (:func:`fes.sim.simulate.plant_input_loop`): its gain crossover (Hz), gain margin (dB),
    phase margin (deg) and peak sensitivity Ms = max |1 / (1 + L)| on the grid."""

    crossover_Hz: float
    gain_margin_dB: float
    phase_margin_deg: float
    peak_sensitivity: float


@dataclass(frozen=True)
class PlantInputLoops:
    """The loop at the plant input with the load cell fed back and with the force observer's
    estimate fed back instead (chapter 6.2: the observer changes these margins)."""

    load_cell: PlantInputMargins
    observer: PlantInputMargins


def plant_input_margins(setup: Setup, omega_rad_s: np.ndarray,
                        observer: simulate.ForceEstimator | None = None) -> PlantInputMargins:
    """Margins of the nominal sampled loop broken at the force motor's current input.

    Parameters
    ----------
    setup : Setup
        The controllers, the rig and the sample time.
    omega_rad_s : numpy.ndarray
        The frequency grid (rad/s), below the Nyquist frequency.
    observer : simulate.ForceEstimator or None, optional
        A force observer feeding the force controller; None for the load cell.

    Returns
    -------
    PlantInputMargins
        The crossover, the margins and Ms.
    """
    response = simulate.plant_input_loop(setup.rig(), setup.force_controller,
                                         setup.position_controller, setup.sample_time_s,
                                         omega_rad_s, force_observer=observer)
    margins = loop.stability_margins(omega_rad_s, response)
    return PlantInputMargins(margins.gain_crossover_rad_s / (2 * np.pi), margins.gain_margin_dB,
                             margins.phase_margin_deg, float(np.max(1 / np.abs(1 + response))))


def plant_input_loops(setup: Setup, observer: simulate.ForceEstimator,
                      omega_rad_s: np.ndarray) -> PlantInputLoops:
    """The loop at the plant input without and with the force observer
    (:func:`plant_input_margins`).

    Parameters
    ----------
    setup : Setup
        The controllers, the rig and the sample time.
    observer : simulate.ForceEstimator
        The force observer.
    omega_rad_s : numpy.ndarray
        The frequency grid (rad/s), below the Nyquist frequency.

    Returns
    -------
    PlantInputLoops
        The margins with the load cell and with the observer's estimate fed back.
    """
    return PlantInputLoops(plant_input_margins(setup, omega_rad_s),
                           plant_input_margins(setup, omega_rad_s, observer))


SWEPT_MOVES_MM = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 15.0)
"""The position moves (mm) of :func:`move_sweep`, which show that the deviation does not grow
with the move; the thesis's 5 and 10 mm among them."""


@dataclass(frozen=True)
class MoveSweep:
    """The largest force deviation after each position move (:func:`move_sweep`)."""

    moves_mm: np.ndarray
    deviation_N: np.ndarray


def move_sweep(setup: Setup, moves_mm: ArrayLike = SWEPT_MOVES_MM) -> MoveSweep:
    """The scenario of thesis Figure 5.4 for each move (:func:`deviation_by_move`).

    Parameters
    ----------
    setup : Setup
        The rig, controllers, limits and sample time.
    moves_mm : array_like, optional
        The moves (mm).

    Returns
    -------
    MoveSweep
        The moves and their largest deviations (N).
    """
    moves = np.asarray(moves_mm, dtype=float)
    deviation, _ = deviation_by_move(setup, 1e-3 * moves)
    return MoveSweep(moves, deviation)


def deviation_by_move(setup: Setup, moves_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The largest force deviation after a position move of each size (the scenario of Figure
    5.4 with another move, no feedforward), and when it occurs after the move's start (s).

    The surplus force is made by the move's start and its stop; how their answers overlap
    depends on the move's duration against the force loop's own response, so the deviation need
    not grow with the move.

    Parameters
    ----------
    setup : Setup
        The rig, controllers, limits and sample time.
    moves_m : numpy.ndarray
        The move sizes (m).

    Returns
    -------
    deviations : numpy.ndarray
        The largest |F - reference| after the move starts (N), one per move.
    instants : numpy.ndarray
        When it occurs, after the move's start (s).
    """
    moves = np.asarray(moves_m, dtype=float)
    deviations, instants = np.empty(moves.size), np.empty(moves.size)
    for i, move in enumerate(moves):
        refs = references(setup, move_m=float(move))
        force = run(setup, refs).force_N[0]
        error = np.where(refs.time_s >= DISTURBANCE_TIME_S, np.abs(force - refs.force_ref_N), 0.0)
        peak = int(np.argmax(error))
        deviations[i], instants[i] = error[peak], refs.time_s[peak] - DISTURBANCE_TIME_S
    return deviations, instants
