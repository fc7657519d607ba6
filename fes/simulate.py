"""Fixed-step simulation of the coupled rig at the controller's sample rate (thesis section 5.1).

Work in progress toward issue 6: the physics, the exact sampled plant, the discrete controllers,
command shaping and the step and disturbance metrics are here and tested; the scenarios of
chapter 5 and the virtual-rig experiments build on them.

The two halves of the bench are coupled by the spring, F = k (x_f - x_p) (eq. 3.8), with
x_f = theta_f l / 2 pi and x_p = theta_p l_p / 2 pi. With the states
``[theta_f, omega_f, theta_p, omega_p]`` and the currents ``[i_f, i_p]``:

    J   omega_f' = kt i_f - B omega_f - (l / 2 pi) F
    J_p omega_p' = kt i_p - B_p omega_p + (l_p / 2 pi) F

The position part's J_p and B_p follow from its plant P2 = K2 / (s (T2 s + 1)) (eq. 4.43) with the
same motor constant kt ("the same electric motor at each end", section 4.8). A move of the
position part therefore reaches the force loop through the spring, not as an invented signal.
Between samples the currents are held (zero-order hold) and the plant is integrated exactly;
parameter samples are a leading array dimension, so a Monte Carlo batch is one call.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from fes.params import TWO_PI

if TYPE_CHECKING:
    from fes.observer import ForceObserver


@dataclass(frozen=True)
class CoupledRig:
    """Parameters of the coupled linear rig, each an array over parameter samples (or scalars).

    Attributes are SI: torque constant kt (both motors), the force part's J, B, spring constant k
    and lead l, and the position part's J_p, B_p and lead l_p.
    """

    torque_constant_Nm_per_A: np.ndarray
    inertia_kg_m2: np.ndarray
    damping_N_m_s: np.ndarray
    spring_constant_N_per_m: np.ndarray
    lead_m: float
    position_inertia_kg_m2: float
    position_damping_N_m_s: float
    position_lead_m: float

    @property
    def samples(self) -> int:
        return int(np.size(np.asarray(self.torque_constant_Nm_per_A)))


def coupled_rig(torque_constant_Nm_per_A: ArrayLike, inertia_kg_m2: ArrayLike,
                damping_N_m_s: ArrayLike, spring_constant_N_per_m: ArrayLike, lead_m: float,
                position_gain_rad_per_A_s: float, position_time_constant_s: float,
                position_lead_m: float) -> CoupledRig:
    """A coupled rig from the force part's parameters and the position part's P2 (eq. 4.43).

    ``B_p = kt / K2`` and ``J_p = T2 B_p`` invert eq. (3.22) for the position part, with the
    nominal kt (the first sample's).
    """
    kt = np.atleast_1d(np.asarray(torque_constant_Nm_per_A, dtype=float))
    damping_p = float(kt.flat[0]) / position_gain_rad_per_A_s
    return CoupledRig(
        torque_constant_Nm_per_A=kt,
        inertia_kg_m2=np.broadcast_to(np.asarray(inertia_kg_m2, float), kt.shape).copy(),
        damping_N_m_s=np.broadcast_to(np.asarray(damping_N_m_s, float), kt.shape).copy(),
        spring_constant_N_per_m=np.broadcast_to(np.asarray(spring_constant_N_per_m, float),
                                                kt.shape).copy(),
        lead_m=float(lead_m), position_inertia_kg_m2=position_time_constant_s * damping_p,
        position_damping_N_m_s=damping_p, position_lead_m=float(position_lead_m))


def rig_matrices(rig: CoupledRig) -> tuple[np.ndarray, np.ndarray]:
    """Continuous A (S, 4, 4) and B (S, 4, 2) of the coupled rig, states
    ``[theta_f, omega_f, theta_p, omega_p]``, inputs ``[i_f, i_p]``."""
    kt = rig.torque_constant_Nm_per_A
    j, b, k = rig.inertia_kg_m2, rig.damping_N_m_s, rig.spring_constant_N_per_m
    c_f, c_p = rig.lead_m / TWO_PI, rig.position_lead_m / TWO_PI
    j_p, b_p = rig.position_inertia_kg_m2, rig.position_damping_N_m_s
    count = kt.size
    a = np.zeros((count, 4, 4))
    a[:, 0, 1] = 1.0
    a[:, 1, 0] = -k * c_f * c_f / j
    a[:, 1, 1] = -b / j
    a[:, 1, 2] = k * c_f * c_p / j
    a[:, 2, 3] = 1.0
    a[:, 3, 0] = k * c_p * c_f / j_p
    a[:, 3, 2] = -k * c_p * c_p / j_p
    a[:, 3, 3] = -b_p / j_p
    bm = np.zeros((count, 4, 2))
    bm[:, 1, 0] = kt / j
    bm[:, 3, 1] = kt / j_p
    return a, bm


def spring_force_N(rig: CoupledRig, states: np.ndarray) -> np.ndarray:
    """F = k (x_f - x_p) for states (..., S, 4)."""
    c_f, c_p = rig.lead_m / TWO_PI, rig.position_lead_m / TWO_PI
    return rig.spring_constant_N_per_m * (c_f * states[..., 0] - c_p * states[..., 2])


def zero_order_hold(a: np.ndarray, b: np.ndarray,
                    sample_time_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact ZOH discretization of stacked systems: expm of [[A, B], [0, 0]] Ts, batched."""
    n, m = a.shape[-1], b.shape[-1]
    block = np.zeros(a.shape[:-2] + (n + m, n + m))
    block[..., :n, :n] = a * sample_time_s
    block[..., :n, n:] = b * sample_time_s
    exponential = scipy.linalg.expm(block)
    return exponential[..., :n, :n], exponential[..., :n, n:]


@dataclass(frozen=True)
class DiscreteController:
    """x[k+1] = A x[k] + B e[k], u[k] = C x[k] + D e[k] (single input, single output)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: float

    @classmethod
    def from_statespace(cls, system) -> "DiscreteController":
        return cls(np.asarray(system.A, float), np.asarray(system.B, float)[:, 0],
                   np.asarray(system.C, float)[0], float(np.asarray(system.D)[0, 0]))

    @property
    def order(self) -> int:
        return self.A.shape[0]


def position_pd(gain_rad_per_A_s: float, time_constant_s: float, bandwidth_rad_s: float,
                damping_ratio: float, derivative_filter_s: float, sample_time_s: float,
                ) -> DiscreteController:
    """Our position controller (the thesis's MPC is not specified): PD with a filtered derivative.

    The gains place the closed-loop poles of K2 (Kp + Kd s) / (s (T2 s + 1)) at
    ``s^2 + 2 zeta w s + w^2``: ``Kp = w^2 T2 / K2`` and ``Kd = (2 zeta w T2 - 1) / K2``. The
    derivative is filtered by 1 / (tau s + 1) and the whole discretized by Tustin.
    """
    import control

    kp = bandwidth_rad_s**2 * time_constant_s / gain_rad_per_A_s
    kd = (2.0 * damping_ratio * bandwidth_rad_s * time_constant_s - 1.0) / gain_rad_per_A_s
    continuous = control.tf([kp * derivative_filter_s + kd, kp], [derivative_filter_s, 1.0])
    return DiscreteController.from_statespace(
        control.c2d(control.ss(continuous), sample_time_s, method="tustin"))


def rate_limit(signal: np.ndarray, largest_rate: float, sample_time_s: float) -> np.ndarray:
    """The signal followed with a slope of at most ``largest_rate`` per second (causal)."""
    values = np.asarray(signal, dtype=float)
    out = np.empty_like(values)
    step = largest_rate * sample_time_s
    current = values[0]
    for i, target in enumerate(values):
        current += min(max(target - current, -step), step)
        out[i] = current
    return out


def shape_position_command(target_m: np.ndarray, speed_limit_m_per_s: float,
                           acceleration_limit_m_per_s2: float, sample_time_s: float) -> np.ndarray:
    """A position command that follows ``target_m`` with bounded speed and acceleration.

    The speed limit is the 1000 rpm of section 5.1 (expressed at the nut); the acceleration
    limit keeps the position driver's current within its range. Each sample the command moves
    toward the target at the largest speed from which it can still stop in time; on arrival the
    last fraction of a step is absorbed in one sample, the only place where the acceleration may
    exceed its limit (by the rounding of the final step).
    """
    target = np.asarray(target_m, dtype=float)
    out = np.empty_like(target)
    position, speed = target[0], 0.0
    step_accel = acceleration_limit_m_per_s2 * sample_time_s
    for i, goal in enumerate(target):
        distance = goal - position
        # The speed from which a sampled, acceleration-limited move stops exactly at the goal.
        braking = step_accel * (math.sqrt(0.25 + 2.0 * abs(distance)
                                          / (acceleration_limit_m_per_s2 * sample_time_s**2))
                                - 0.5)
        wanted = math.copysign(min(speed_limit_m_per_s, braking), distance)
        speed += min(max(wanted - speed, -step_accel), step_accel)
        move = speed * sample_time_s
        if abs(move) >= abs(distance):
            position, speed = goal, distance / sample_time_s
        else:
            position += move
        out[i] = position
    return out


# --- metrics -------------------------------------------------------------------------------------

def overshoot_pct(time_s: np.ndarray, response: np.ndarray, start_s: float, final: float,
                  initial: float = 0.0) -> float:
    """Largest excursion beyond the final value after ``start_s``, in % of the step."""
    after = np.asarray(time_s) >= start_s
    step = final - initial
    return float(100.0 * max(0.0, np.max((np.asarray(response)[after] - final) * np.sign(step)))
                 / abs(step))


def settling_time_s(time_s: np.ndarray, response: np.ndarray, reference_done_s: float,
                    target: float | np.ndarray, band: float, until_s: float = math.inf) -> float:
    """Time after ``reference_done_s`` until the response stays within ``band`` of ``target``.

    ``target`` is the final value or the reference signal itself. For the thesis's 2 % criterion
    ``band`` is 2 % of the step. ``reference_done_s`` is when the (rate-limited) reference has
    reached its final value; the response's own lag is measured from there, up to the first
    sample back inside the band. Samples from ``until_s`` on (a later disturbance) are ignored.
    """
    time = np.asarray(time_s)
    window = (time >= reference_done_s) & (time < until_s)
    error = np.abs(np.asarray(response) - np.asarray(target))
    outside = np.flatnonzero((error > band) & window)
    if not outside.size:
        return 0.0
    last = min(int(outside[-1]) + 1, time.size - 1)
    return float(time[last] - reference_done_s)


def largest_deviation(time_s: np.ndarray, response: np.ndarray, reference: np.ndarray,
                      start_s: float) -> float:
    """Largest |response - reference| after ``start_s``; over every run of a batch (S, T) too."""
    after = np.asarray(time_s) >= start_s
    return float(np.max(np.abs(np.asarray(response)[..., after]
                               - np.asarray(reference)[..., after])))


def recovery_time_s(time_s: np.ndarray, response: np.ndarray, reference: np.ndarray,
                    start_s: float, threshold: float) -> float:
    """Time after ``start_s`` until |response - reference| stays below ``threshold``."""
    time = np.asarray(time_s)
    error = np.abs(np.asarray(response) - np.asarray(reference))
    outside = np.flatnonzero((error > threshold) & (time >= start_s))
    return float(time[outside[-1]] - start_s) if outside.size else 0.0


@dataclass(frozen=True)
class Run:
    """Sampled signals of a batch of runs, each (S, T): S parameter samples, T samples."""

    time_s: np.ndarray
    force_ref_N: np.ndarray
    force_N: np.ndarray
    measured_force_N: np.ndarray
    current_cmd_A: np.ndarray
    position_ref_m: np.ndarray
    position_m: np.ndarray
    position_current_cmd_A: np.ndarray
    feedback_force_N: np.ndarray
    """The force the controller acted on: the load cell's reading, or the observer's estimate."""


def simulate(rig: CoupledRig, force_controller: DiscreteController,
             position_controller: DiscreteController, force_ref_N: ArrayLike,
             position_ref_m: ArrayLike, sample_time_s: float, *,
             noise_std_N: float = 0.0, rng: np.random.Generator | int | None = None,
             force_current_limit_A: float = math.inf,
             position_current_limit_A: float = math.inf,
             feedforward_gain: float = 0.0,
             feedforward_filter: DiscreteController | None = None,
             force_observer: "ForceObserver | None" = None) -> Run:
    """Run the sampled closed loops of both parts on the coupled rig, for every parameter sample.

    Each sample: the load cell reads F plus Gaussian noise; the force controller acts on the
    force error, the position controller on the position part's angle error; the position
    part's current, times ``feedforward_gain`` (eq. 4.45) or through ``feedforward_filter``
    (eq. 4.44, discretized), is added to the force part's; both
    currents are clipped to their limits and held over the sample (zero-order hold) while the
    plant advances exactly.

    With ``force_observer`` (:mod:`fes.observer`) the controller acts on the observer's estimate
    instead of the reading: the estimate is corrected with the reading of the same sample, then
    predicted to the next sample with both applied currents. The observer runs on its own
    (nominal) model for every parameter sample.
    """
    force_ref = np.asarray(force_ref_N, dtype=float)
    position_ref = np.asarray(position_ref_m, dtype=float)
    steps = force_ref.size
    count = rig.samples
    a, b = rig_matrices(rig)
    ad, bd = zero_order_hold(a, b, sample_time_s)
    generator = np.random.default_rng(rng)
    noise = noise_std_N * generator.standard_normal((steps, count)) if noise_std_N else None
    c_p = rig.position_lead_m / TWO_PI
    angle_ref = position_ref / c_p
    x = np.zeros((count, 4))
    xf = np.zeros((count, force_controller.order))
    xp = np.zeros((count, position_controller.order))
    xff = np.zeros((count, feedforward_filter.order)) if feedforward_filter else None
    xo = np.zeros((count, force_observer.order)) if force_observer else None
    out = {name: np.empty((count, steps)) for name in
           ("force", "measured", "current", "position", "position_current", "feedback")}
    for t in range(steps):
        force = spring_force_N(rig, x)
        measured = force if noise is None else force + noise[t]
        feedback = measured
        if force_observer is not None:
            xo = xo + (measured - xo @ force_observer.C)[:, None] * force_observer.gain[None, :]
            feedback = xo @ force_observer.C
        error_f = force_ref[t] - feedback
        error_p = angle_ref[t] - x[:, 2]
        current_p = np.clip(xp @ position_controller.C + position_controller.D * error_p,
                            -position_current_limit_A, position_current_limit_A)
        feedforward = feedforward_gain * current_p
        if feedforward_filter is not None:
            feedforward = feedforward + xff @ feedforward_filter.C + feedforward_filter.D * current_p
            xff = xff @ feedforward_filter.A.T + current_p[:, None] * feedforward_filter.B[None, :]
        current_f = np.clip(xf @ force_controller.C + force_controller.D * error_f + feedforward,
                            -force_current_limit_A, force_current_limit_A)
        out["force"][:, t] = force
        out["measured"][:, t] = measured
        out["feedback"][:, t] = feedback
        out["current"][:, t] = current_f
        out["position"][:, t] = c_p * x[:, 2]
        out["position_current"][:, t] = current_p
        inputs = np.stack([current_f, current_p], axis=1)
        if force_observer is not None:
            xo = xo @ force_observer.A.T + inputs @ force_observer.B.T
        x = np.einsum("sij,sj->si", ad, x) + np.einsum("sij,sj->si", bd, inputs)
        xf = xf @ force_controller.A.T + error_f[:, None] * force_controller.B[None, :]
        xp = xp @ position_controller.A.T + error_p[:, None] * position_controller.B[None, :]
    time = np.arange(steps) * sample_time_s
    tile = lambda v: np.broadcast_to(v, (count, steps))  # noqa: E731
    return Run(time, tile(force_ref), out["force"], out["measured"], out["current"],
               tile(position_ref), out["position"], out["position_current"], out["feedback"])
