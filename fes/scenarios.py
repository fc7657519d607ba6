"""The scenarios of chapter 5 and the requirement tests of section 3.1.2, run with fes.simulate.

The references of thesis Figure 5.2: a 1000 N force step at t = 1 s, smoothed to at most
20000 N/s and passed through the prefilter F; the position part held still until t = 2 s, then
moved by 5 mm (or 10 mm) under the 1000 rpm speed limit. Our position controller and the
acceleration limit of its command are our choices (the thesis's MPC is not specified).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

import control
import numpy as np

from fes import plant, robust, simulate, synthesis
from fes.feedforward import FeedforwardFilter
from fes.params import TWO_PI, ForcePlantParameters, RigConstants
from fes.weights import Weights

SAMPLE_TIME_S = 1e-3
DURATION_S = 3.0
STEP_TIME_S = 1.0
DISTURBANCE_TIME_S = 2.0
STEP_N = 1000.0
RATE_LIMIT_N_PER_S = 20000.0
"""Thesis section 5.1: the step command is smoothed to at most 20000 N/s."""
FEEDFORWARD_CONSTANT = 0.05
"""Thesis eq. (4.45): the constant that replaces Fs."""
POSITION_BANDWIDTH_RAD_S = 40.0
POSITION_DAMPING = 1.0
POSITION_DERIVATIVE_FILTER_S = 0.002
POSITION_ACCELERATION_M_PER_S2 = 1.0
"""Ours: the position command's acceleration limit (about 3 A of the position motor)."""
SETTLING_BAND = 0.02
"""The thesis's 2 % settling criterion."""
RECOVERY_THRESHOLD_N = 20.0
"""A disturbance has died out when the force stays within 20 N of its reference, the largest
steady-state error section 3.1.2 allows."""
MONTE_CARLO_SAMPLES = 200
"""Uncertain plants drawn for Figures 5.8-5.9 (uniform in the box of section 4.7.3)."""
MONTE_CARLO_SEED = 2026
"""Seed of the Monte Carlo draw and of the load-cell noise."""
UNSTABLE_FORCE_N = 10 * STEP_N
"""A run whose force reaches ten times the step is counted as diverging."""
SINE_AMPLITUDE_N = 100.0
"""Amplitude of the 12 Hz force sine of section 5.2.2 (Figure 5.16), before the prefilter."""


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
    force_current_limit_A: float = math.inf
    sample_time_s: float = SAMPLE_TIME_S

    def rig(self, delta: np.ndarray | None = None) -> plant.CoupledRig:
        """The coupled rig, nominal or for perturbations ``delta`` (S, 3)."""
        p = self.plant
        if delta is None:
            kt, b, k = p.torque_constant_Nm_per_A, p.damping_N_m_s, p.spring_constant_N_per_m
        else:
            values = robust.perturbed_parameters(p, self.uncertainty, delta)
            kt, b, k = values["kt"], values["B"], values["k"]
        return plant.coupled_rig(kt, p.inertia_kg_m2, b, k, p.lead_m, self.position_gain,
                                 self.position_time_constant_s, self.position_lead_m)


def make_setup(constants: RigConstants, force_plant: ForcePlantParameters,
               controller: control.LTI, weights: Weights,
               uncertainty: robust.Uncertainty) -> Setup:
    """Discretize the force controller (fast pole removed, Tustin) and build ours for P2."""
    c = constants
    reduced = synthesis.reduce_controller(controller, control.ss(controller).nstates - 1)
    force = simulate.DiscreteController.from_statespace(
        synthesis.discretize(reduced, SAMPLE_TIME_S))
    position = simulate.position_pd(c.position_process_gain_rad_per_A_s,
                                    c.position_process_time_constant_s, POSITION_BANDWIDTH_RAD_S,
                                    POSITION_DAMPING, POSITION_DERIVATIVE_FILTER_S, SAMPLE_TIME_S)
    prefilter = simulate.DiscreteController.from_statespace(
        control.c2d(control.ss(weights.prefilter), SAMPLE_TIME_S, method="tustin"))
    fs = FeedforwardFilter(force_plant.process_gain_rad_per_A_s,
                           force_plant.process_time_constant_s,
                           c.position_process_gain_rad_per_A_s,
                           c.position_process_time_constant_s)
    feedforward_filter = simulate.DiscreteController.from_statespace(
        control.c2d(control.ss(fs.transfer_function()), SAMPLE_TIME_S, method="tustin"))
    return Setup(force_plant, c.position_process_gain_rad_per_A_s,
                 c.position_process_time_constant_s,
                 c.position_lead_m, c.position_speed_limit_rad_per_s * c.position_lead_m / TWO_PI,
                 math.sqrt(c.load_cell_noise_variance_N2), force, position, prefilter,
                 feedforward_filter, uncertainty,
                 force_current_limit_A=c.force_current_limit_A or math.inf)


def filter_signal(filter_: simulate.DiscreteController, signal: np.ndarray) -> np.ndarray:
    """A discrete SISO filter applied to a sampled signal, from rest."""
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


def references(setup: Setup, move_m: float = 5e-3, rate_limit: bool = True,
               prefilter: bool = True, duration_s: float = DURATION_S) -> References:
    """The force step and the position move, shaped as section 5.1 describes."""
    time = np.arange(int(round(duration_s / setup.sample_time_s)) + 1) * setup.sample_time_s
    command = np.where(time >= STEP_TIME_S, STEP_N, 0.0)
    force = simulate.rate_limit(command, RATE_LIMIT_N_PER_S, setup.sample_time_s) if rate_limit \
        else command
    if prefilter:
        force = filter_signal(setup.prefilter, force)
    target = np.where(time >= DISTURBANCE_TIME_S, move_m, 0.0)
    position = simulate.shape_position_command(target, setup.speed_limit_m_per_s,
                                               POSITION_ACCELERATION_M_PER_S2,
                                               setup.sample_time_s)
    return References(time, command, force, target, position)


def run(setup: Setup, refs: References, *, delta: np.ndarray | None = None, noise: bool = False,
        feedforward: float = 0.0, feedforward_filter: bool = False,
        seed: int = 0, observer: simulate.ForceEstimator | None = None,
        record: tuple[str, ...] = simulate.SIGNALS) -> simulate.Run:
    """One scenario, nominal or batched over perturbations.

    ``feedforward`` is the constant of eq. (4.45); ``feedforward_filter`` uses Fs of eq. (4.44)
    instead; ``observer`` feeds the controller a force estimate (:mod:`fes.observer`); ``record``
    picks the signals to keep (a Monte Carlo batch needs only the force).
    """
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
    steady_state_error_N: float
    disturbance_deviation_N: float
    disturbance_recovery_s: float


def step_metrics(refs: References, force_N: np.ndarray) -> StepMetrics:
    """The metrics of one force trace.

    Overshoot: largest excess over 1000 N after t = 1 s, before the disturbance, in % of the step.
    Settling: time after the rate-limited command reaches 1000 N until the force stays within
    2 % of the step of its reference. Steady-state error: mean |F - reference| over the 0.2 s
    before the disturbance. Disturbance: largest |F - reference| after t = 2 s, and the time until
    it stays below :data:`RECOVERY_THRESHOLD_N`.
    """
    time = refs.time_s
    before = time < DISTURBANCE_TIME_S
    ramp_done = STEP_TIME_S + STEP_N / RATE_LIMIT_N_PER_S
    error = force_N - refs.force_ref_N
    settling = simulate.settling_time_s(time, force_N, ramp_done, refs.force_ref_N,
                                        SETTLING_BAND * STEP_N, until_s=DISTURBANCE_TIME_S)
    window = (time >= DISTURBANCE_TIME_S - 0.2) & before
    return StepMetrics(
        overshoot_pct=simulate.overshoot_pct(time[before], force_N[before], STEP_TIME_S, STEP_N),
        settling_time_s=settling,
        steady_state_error_N=float(np.mean(np.abs(error[window]))),
        disturbance_deviation_N=simulate.largest_deviation(time, force_N, refs.force_ref_N,
                                                           DISTURBANCE_TIME_S),
        disturbance_recovery_s=simulate.recovery_time_s(time, force_N, refs.force_ref_N,
                                                        DISTURBANCE_TIME_S,
                                                        RECOVERY_THRESHOLD_N))


HOLD_S = 0.5
"""The part of the 1000 N hold before the move over which noise is measured."""


def hold_window(time_s: np.ndarray, length_s: float = HOLD_S) -> np.ndarray:
    """Samples of the last ``length_s`` of the hold, before the position part moves."""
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
    """How much load-cell noise reaches the controller, the motor and the load in one run."""
    hold = hold_window(run.time_s)
    force = run.force_N[sample][hold]
    return NoiseMetrics(float(np.std(run.feedback_force_N[sample][hold] - force)),
                        float(np.std(run.current_cmd_A[sample][hold])), float(np.std(force)))


def fit_sine(time_s: np.ndarray, signal: np.ndarray, frequency_Hz: float) -> tuple[float, float]:
    """Amplitude and phase (rad) of the sine of a given frequency that best fits a signal.

    Least squares on [sin, cos, 1]; used for the bandwidth sweep and the 12 Hz test (Fig. 5.16).
    """
    phase = TWO_PI * frequency_Hz * np.asarray(time_s)
    basis = np.column_stack([np.sin(phase), np.cos(phase), np.ones_like(phase)])
    (a, b, _), *_ = np.linalg.lstsq(basis, np.asarray(signal, dtype=float), rcond=None)
    return float(math.hypot(a, b)), float(math.atan2(b, a))


@dataclass(frozen=True)
class Requirements:
    """Section 3.1.2 tested in simulation (nominal plant, feedforward on)."""

    force_at_max_speed_N: float
    max_force_error_N: float
    bandwidth_100N_Hz: float
    steady_state_error_N: float
    sweep_frequency_Hz: np.ndarray = field(repr=False)
    sweep_amplitude_ratio: np.ndarray = field(repr=False)


def requirements(setup: Setup, max_speed_m_per_s: float, stroke_m: float,
                 nominal: StepMetrics) -> Requirements:
    """Each requirement of section 3.1.2 with the scenario that tests it.

    * Force at speed: 1000 N held while the position part moves at the largest speed of
      Table 3.1 (its 1000 rpm limit raised for this test) over its stroke; the smallest force
      during the constant-speed part.
    * Tracking error: a 1 Hz sinusoidal position move whose peak speed is the largest speed; the
      largest force error after the first period.
    * Bandwidth at 100 N: a sine of 100 N on top of 1000 N at each frequency of a sweep, with
      its amplitude ratio fitted; the first frequency below 1/sqrt(2).
    * Steady-state error: as in :func:`step_metrics`, of the ``nominal`` scenario's metrics.
    """
    dt = setup.sample_time_s
    rig = setup.rig()
    hold = lambda t: simulate.rate_limit(np.where(t >= 0.2, STEP_N, 0.0), RATE_LIMIT_N_PER_S,  # noqa: E731
                                         dt)
    # Force at speed: a ramp over the stroke at the largest speed, with feedforward.
    time = np.arange(int(2.0 / dt) + 1) * dt
    travel = np.clip((time - 0.8) * max_speed_m_per_s, 0.0, stroke_m)
    moving = simulate.simulate(rig, setup.force_controller, setup.position_controller,
                               hold(time), travel, dt, feedforward_gain=FEEDFORWARD_CONSTANT,
                               force_current_limit_A=setup.force_current_limit_A)
    speed_phase = (time > 0.9) & (time < 0.8 + stroke_m / max_speed_m_per_s)
    force_at_speed = float(np.min(moving.force_N[0][speed_phase]))
    # Tracking error under a 1 Hz position disturbance.
    time = np.arange(int(3.0 / dt) + 1) * dt
    amplitude = max_speed_m_per_s / TWO_PI
    wave = np.where(time >= 0.8, amplitude * np.sin(TWO_PI * (time - 0.8)), 0.0)
    shaken = simulate.simulate(rig, setup.force_controller, setup.position_controller,
                               hold(time), wave, dt, feedforward_gain=FEEDFORWARD_CONSTANT,
                               force_current_limit_A=setup.force_current_limit_A)
    settled = time >= 1.8
    max_error = float(np.max(np.abs(shaken.force_N[0][settled] - hold(time)[settled])))
    # Bandwidth at 100 N: a sine of 100 N on the 1000 N hold, through the prefilter as any
    # command is, at each frequency of the sweep.
    frequencies = np.array([1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 11.0, 12.0, 13.0, 14.0, 16.0, 20.0])
    time = np.arange(int(3.0 / dt) + 1) * dt
    window = time >= 1.5
    sines = 100.0 * np.sin(TWO_PI * frequencies[:, None] * time[None, :]) * (time >= 0.5)
    references_N = np.array([filter_signal(setup.prefilter, hold(time) + sine) for sine in sines])
    sweep = simulate.simulate(setup.rig(np.zeros((frequencies.size, 3))), setup.force_controller,
                              setup.position_controller, references_N, np.zeros_like(time), dt,
                              force_current_limit_A=setup.force_current_limit_A,
                              record=("force",))
    ratios = np.array([fit_sine(time[window], force[window], f)[0] / 100.0
                       for f, force in zip(frequencies, sweep.force_N)])
    below = np.flatnonzero(ratios < 1.0 / math.sqrt(2.0))
    if below.size and below[0] > 0:
        i = int(below[0])
        x0, x1 = math.log(frequencies[i - 1]), math.log(frequencies[i])
        y0, y1 = ratios[i - 1], ratios[i]
        bandwidth = math.exp(x0 + (1.0 / math.sqrt(2.0) - y0) * (x1 - x0) / (y1 - y0))
    else:
        bandwidth = math.inf if not below.size else float(frequencies[0])
    return Requirements(force_at_speed, max_error, bandwidth, nominal.steady_state_error_N,
                        frequencies, ratios)


@dataclass(frozen=True)
class ExperimentMetrics:
    """What section 5.2 reads off a logged experiment."""

    disturbance_deviation_N: float
    disturbance_recovery_s: float


def experiment_metrics(time_s: np.ndarray, force_ref_N: np.ndarray,
                       force_N: np.ndarray) -> ExperimentMetrics:
    """Largest |F - reference| after the position move and the time until it stays within
    :data:`RECOVERY_THRESHOLD_N`, from a log's columns (measured force, noise included)."""
    return ExperimentMetrics(
        simulate.largest_deviation(time_s, force_N, force_ref_N, DISTURBANCE_TIME_S),
        simulate.recovery_time_s(time_s, force_N, force_ref_N, DISTURBANCE_TIME_S,
                                 RECOVERY_THRESHOLD_N))


def sine_amplitude_ratio(time_s: np.ndarray, force_N: np.ndarray, frequency_Hz: float,
                         command_amplitude_N: float, start_s: float) -> float:
    """Amplitude of the logged force's sine over the commanded amplitude (Figure 5.16)."""
    window = np.asarray(time_s) >= start_s
    amplitude, _ = fit_sine(np.asarray(time_s)[window], np.asarray(force_N)[window],
                            frequency_Hz)
    return amplitude / command_amplitude_N


@dataclass(frozen=True)
class Experiments:
    """Section 5.2 read off a data folder's experiment logs: metrics by scenario name, and the
    12 Hz amplitude ratio when the folder has the sine log."""

    metrics: Mapping[str, ExperimentMetrics]
    amplitude_ratio_12Hz: float | None


def experiments(logs: Mapping[str, Any]) -> Experiments:
    """The metrics of every experiment log (by scenario) and the 12 Hz ratio of Figure 5.16."""
    metrics = {scenario: experiment_metrics(log["time_s"], log["force_ref_N"], log["force_N"])
               for scenario, log in logs.items()}
    ratio = None
    if "sine_12Hz" in logs:
        log = logs["sine_12Hz"]
        ratio = sine_amplitude_ratio(log["time_s"], log["force_N"], 12.0, SINE_AMPLITUDE_N,
                                     DISTURBANCE_TIME_S + 0.2)
    return Experiments(MappingProxyType(metrics), ratio)


@dataclass(frozen=True)
class Simulations:
    """The simulation scenarios of section 5.1 for one controller on one plant.

    ``runs`` by name: ``nominal`` (step and 5 mm move), ``noise`` (with load-cell noise),
    ``feedforward_5mm`` (eq. 4.45), ``feedforward_filter_5mm`` (eq. 4.44), the same three for the
    10 mm move, and the Monte Carlo batches ``monte_carlo`` and ``monte_carlo_noise`` (force only).
    ``metrics`` holds the step metrics of every run that is not a batch.
    """

    setup: Setup
    references_5mm: References
    references_10mm: References
    runs: Mapping[str, simulate.Run]
    metrics: Mapping[str, StepMetrics]
    monte_carlo_delta: np.ndarray
    monte_carlo_seed: int
    requirements: Requirements


def simulations(setup: Setup, max_speed_m_per_s: float, stroke_m: float,
                samples: int = MONTE_CARLO_SAMPLES, seed: int = MONTE_CARLO_SEED) -> Simulations:
    """Every scenario of section 5.1: step and 5 mm disturbance, with and without noise and
    feedforward, the 10 mm move, the Monte Carlo batches (``samples`` plants drawn uniformly from
    the box with ``seed``, which also seeds the noise) and the requirement tests."""
    refs5 = references(setup, 5e-3)
    refs10 = references(setup, 10e-3)
    delta = np.random.default_rng(seed).uniform(-1.0, 1.0, (samples, 3))
    delta.flags.writeable = False
    ff = FEEDFORWARD_CONSTANT
    runs = {
        "nominal": run(setup, refs5),
        "noise": run(setup, refs5, noise=True, seed=seed),
        "feedforward_5mm": run(setup, refs5, feedforward=ff),
        "feedforward_filter_5mm": run(setup, refs5, feedforward_filter=True),
        "nominal_10mm": run(setup, refs10),
        "feedforward_10mm": run(setup, refs10, feedforward=ff),
        "feedforward_filter_10mm": run(setup, refs10, feedforward_filter=True),
        "monte_carlo": run(setup, refs5, delta=delta, record=("force",)),
        "monte_carlo_noise": run(setup, refs5, delta=delta, noise=True, seed=seed,
                                 record=("force",)),
    }
    metrics = {name: step_metrics(refs10 if "10mm" in name else refs5, result.force_N[0])
               for name, result in runs.items() if not name.startswith("monte_carlo")}
    return Simulations(setup, refs5, refs10, MappingProxyType(runs), MappingProxyType(metrics),
                       delta, seed, requirements(setup, max_speed_m_per_s, stroke_m,
                                                 metrics["nominal"]))


@dataclass(frozen=True)
class ObserverStudy:
    """Chapter 6.2: the 5 mm scenario with load-cell noise, without and with a force observer,
    nominal and over the Monte Carlo batch, all with the same noise sequence."""

    observer: simulate.ForceEstimator
    without: simulate.Run
    with_observer: simulate.Run
    monte_carlo_without: simulate.Run
    monte_carlo_with: simulate.Run


def observer_study(result: Simulations, observer: simulate.ForceEstimator) -> ObserverStudy:
    """The observer in the loop of section 5.1, against the runs of ``result`` without it."""
    setup, refs, seed = result.setup, result.references_5mm, result.monte_carlo_seed
    return ObserverStudy(
        observer, result.runs["noise"],
        run(setup, refs, noise=True, seed=seed, observer=observer),
        result.runs["monte_carlo_noise"],
        run(setup, refs, delta=result.monte_carlo_delta, noise=True, seed=seed,
            observer=observer, record=("force",)))
