"""Fixed-step simulation of the coupled rig at the controller's sample rate (thesis section 5.1).

The plant is the coupled rig of :mod:`fes.plant`. Between samples the currents are held
(zero-order hold) and the plant advances exactly; parameter samples are a trailing array
dimension inside the loop, so a Monte Carlo batch is one call whose cost grows far slower than
the number of runs. A force observer plugs in through the small :class:`ForceEstimator` protocol.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike

from fes.modelling.plant import CoupledPlant, force_row, rig_matrices, zero_order_hold


class ForceEstimator(Protocol):
    """What the simulator needs of a force observer (:class:`fes.observer.ForceObserver` is one).

    States are batched over parameter samples, shape (S, order).
    """

    @property
    def order(self) -> int:
        """Number of states."""

    def correct(self, state: np.ndarray,
                measured_N: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The state after the reading of this sample, and the force estimate it gives.

        Parameters
        ----------
        state : numpy.ndarray
            The observer's state, (S, order).
        measured_N : numpy.ndarray
            The load cell's reading of this sample, (S,).
        """

    def predict(self, state: np.ndarray, currents_A: np.ndarray) -> np.ndarray:
        """The state at the next sample, given the currents (S, 2) held over this one.

        Parameters
        ----------
        state : numpy.ndarray
            The observer's state, (S, order).
        currents_A : numpy.ndarray
            The force and position currents held over this sample, (S, 2).
        """


@dataclass(frozen=True)
class DiscreteController:
    """x[k+1] = A x[k] + B e[k], u[k] = C x[k] + D e[k] (single input, single output)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: float

    @classmethod
    def from_statespace(cls, system) -> "DiscreteController":
        """The controller of a discrete single-input single-output state-space system.

        Parameters
        ----------
        system : control.StateSpace
            A discrete SISO system (its sample time is not checked here).

        Returns
        -------
        DiscreteController
            Its A, B (as a vector), C (as a vector) and D, the arrays read-only.
        """
        matrices = [np.array(system.A, float), np.array(system.B, float)[:, 0],
                    np.array(system.C, float)[0]]
        for matrix in matrices:
            matrix.flags.writeable = False
        return cls(*matrices, float(np.asarray(system.D)[0, 0]))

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

    Parameters
    ----------
    gain_rad_per_A_s, time_constant_s : float
        K2 and T2 of the position part's P2 (eq. 4.43).
    bandwidth_rad_s : float
        w, the closed loop's natural frequency.
    damping_ratio : float
        zeta.
    derivative_filter_s : float
        tau, the derivative filter's time constant.
    sample_time_s : float
        The sample time.

    Returns
    -------
    DiscreteController
        The PD controller discretized by Tustin.
    """
    import control

    kp = bandwidth_rad_s**2 * time_constant_s / gain_rad_per_A_s
    kd = (2.0 * damping_ratio * bandwidth_rad_s * time_constant_s - 1.0) / gain_rad_per_A_s
    continuous = control.tf([kp * derivative_filter_s + kd, kp], [derivative_filter_s, 1.0])
    return DiscreteController.from_statespace(
        control.c2d(control.ss(continuous), sample_time_s, method="tustin"))


def rate_limit(signal: np.ndarray, largest_rate: float, sample_time_s: float) -> np.ndarray:
    """The signal followed with a slope of at most ``largest_rate`` per second (causal).

    Parameters
    ----------
    signal : numpy.ndarray
        The samples to follow, (T,).
    largest_rate : float
        The largest slope, in the signal's unit per second.
    sample_time_s : float
        The sample time.

    Returns
    -------
    numpy.ndarray
        The rate-limited signal, starting at ``signal[0]``.
    """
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

    Parameters
    ----------
    target_m : numpy.ndarray
        The target position at each sample.
    speed_limit_m_per_s : float
        The largest speed.
    acceleration_limit_m_per_s2 : float
        The largest acceleration.
    sample_time_s : float
        The sample time.

    Returns
    -------
    numpy.ndarray
        The shaped command, starting at ``target_m[0]``.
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
    """Largest excursion beyond the final value after ``start_s``, in % of the step.

    Parameters
    ----------
    time_s : numpy.ndarray
        The time of each sample.
    response : numpy.ndarray
        The response.
    start_s : float
        When the step starts.
    final : float
        The step's final value.
    initial : float, optional
        Its initial value.

    Returns
    -------
    float
        The overshoot in % of the step (0 without one).
    """
    after = np.asarray(time_s) >= start_s
    step = final - initial
    return float(100.0 * max(0.0, np.max((np.asarray(response)[after] - final) * np.sign(step)))
                 / abs(step))


def last_exit_s(time_s: np.ndarray, excess: np.ndarray, window: np.ndarray) -> float | None:
    """When ``excess`` last falls from above zero to zero or below within ``window``: the time
    between the last sample above and the next one, interpolated linearly; the last sample's
    time if it is still above; ``None`` if no sample of the window is above.

    Interpolating makes a crossing time continuous in the trace: a last-bit change of a sample
    near the threshold moves it by a fraction of a sample, not by a whole one.

    Parameters
    ----------
    time_s
        Sample times, increasing.
    excess
        The quantity minus its threshold (above zero: outside).
    window
        Boolean mask of the samples considered.

    Returns
    -------
    float or None
        The exit time in seconds.

    >>> last_exit_s(np.array([0.0, 1.0, 2.0, 3.0]), np.array([1.0, 2.0, -2.0, -1.0]),
    ...             np.ones(4, bool))
    1.5
    """
    time = np.asarray(time_s, dtype=float)
    excess = np.asarray(excess, dtype=float)
    outside = np.flatnonzero((excess > 0) & window)
    if not outside.size:
        return None
    last = int(outside[-1])
    if last + 1 >= time.size or not window[last + 1]:
        return float(time[last])
    fraction = excess[last] / (excess[last] - excess[last + 1])
    return float(time[last] + fraction * (time[last + 1] - time[last]))


def settling_time_s(time_s: np.ndarray, response: np.ndarray, reference_done_s: float,
                    target: float | np.ndarray, band: float, until_s: float = math.inf) -> float:
    """Time after ``reference_done_s`` until the response stays within ``band`` of ``target``.

    ``target`` is the final value or the reference signal itself. For the thesis's 2 % criterion
    ``band`` is 2 % of the step. ``reference_done_s`` is when the (rate-limited) reference has
    reached its final value; the response's own lag is measured from there, up to its last entry
    into the band, interpolated between the samples either side (:func:`last_exit_s`). Samples
    from ``until_s`` on (a later disturbance) are ignored.

    Parameters
    ----------
    time_s : numpy.ndarray
        The time of each sample.
    response : numpy.ndarray
        The response.
    reference_done_s : float
        When the reference reached its final value.
    target : float or numpy.ndarray
        The final value, or the reference at each sample.
    band : float
        The half-width of the band, in the response's unit.
    until_s : float, optional
        Samples from this time on are ignored.

    Returns
    -------
    float
        The settling time in s (0 when the response never leaves the band).
    """
    time = np.asarray(time_s)
    window = (time >= reference_done_s) & (time < until_s)
    error = np.abs(np.asarray(response) - np.asarray(target))
    exit_s = last_exit_s(time, error - band, window)
    return 0.0 if exit_s is None else exit_s - reference_done_s


def largest_deviation(time_s: np.ndarray, response: np.ndarray, reference: np.ndarray,
                      start_s: float) -> float:
    """Largest |response - reference| after ``start_s``; over every run of a batch (S, T) too.

    Parameters
    ----------
    time_s : numpy.ndarray
        The time of each sample, (T,).
    response, reference : numpy.ndarray
        The response and the reference, (T,) or (S, T).
    start_s : float
        The first time counted.

    Returns
    -------
    float
        The largest absolute difference.
    """
    after = np.asarray(time_s) >= start_s
    return float(np.max(np.abs(np.asarray(response)[..., after]
                               - np.asarray(reference)[..., after])))


def recovery_time_s(time_s: np.ndarray, response: np.ndarray, reference: np.ndarray,
                    start_s: float, threshold: float) -> float:
    """Time after ``start_s`` until |response - reference| stays below ``threshold``, its last
    crossing interpolated between samples (:func:`last_exit_s`).

    Parameters
    ----------
    time_s : numpy.ndarray
        The time of each sample.
    response, reference : numpy.ndarray
        The response and the reference.
    start_s : float
        When the disturbance starts.
    threshold : float
        The error that counts as recovered, in the response's unit.

    Returns
    -------
    float
        The recovery time in s (0 when the error never exceeds the threshold).
    """
    time = np.asarray(time_s)
    error = np.abs(np.asarray(response) - np.asarray(reference))
    exit_s = last_exit_s(time, error - threshold, time >= start_s)
    return 0.0 if exit_s is None else exit_s - start_s


def _observer_matrices(observer: ForceEstimator) -> dict[str, np.ndarray]:
    """The matrices of an observer's linear correct and predict steps, by unit probes.

    ``state`` (o, o) and ``reading`` (o,) of the corrected state, ``estimate_state`` (o,) and
    ``estimate_reading`` of the estimate, ``predict_state`` (o, o) and ``predict_currents``
    (o, 2) of the prediction.
    """
    order = observer.order
    zero_state = np.zeros((1, order))
    base_state, base_estimate = observer.correct(zero_state, np.zeros(1))
    probes = np.eye(order)
    corrected, estimates = observer.correct(probes, np.zeros(order))
    from_reading, estimate_reading = observer.correct(zero_state, np.ones(1))
    predicted = observer.predict(probes, np.zeros((order, 2)))
    from_currents = observer.predict(np.zeros((2, order)), np.eye(2))
    return {
        "state": (corrected - base_state).T, "reading": (from_reading - base_state)[0],
        "estimate_state": np.asarray(estimates - base_estimate).reshape(order),
        "estimate_reading": float(np.asarray(estimate_reading - base_estimate).reshape(())),
        "predict_state": predicted.T, "predict_currents": from_currents.T,
    }


def closed_loop_matrix(rig: CoupledPlant, force_controller: DiscreteController,
                       position_controller: DiscreteController, sample_time_s: float, *,
                       feedforward_gain: float = 0.0,
                       feedforward_filter: DiscreteController | None = None,
                       force_observer: ForceEstimator | None = None) -> np.ndarray:
    """The sampled closed loop of :func:`simulate` as one matrix per parameter sample, (S, N, N).

    The state is ``[plant (4), force controller, position controller, feedforward filter,
    observer]``; the loop is the one :func:`simulate` runs without its current limits, noise and
    references. Its eigenvalues decide stability: a run is stable when all lie inside the unit
    circle, whatever its length, so a slow divergence or a growing oscillation cannot pass.

    Parameters
    ----------
    rig : CoupledPlant
        The coupled plant, S parameter samples.
    force_controller, position_controller : DiscreteController
        The two loops' discrete controllers.
    sample_time_s : float
        The sample time.
    feedforward_gain : float, optional
        The constant feedforward of eq. (4.45).
    feedforward_filter : DiscreteController or None, optional
        The feedforward filter of eq. (4.44).
    force_observer : ForceEstimator or None, optional
        A force observer feeding the force controller.

    Returns
    -------
    numpy.ndarray
        One closed-loop matrix per sample, (S, N, N).
    """
    return _closed_loop(rig, force_controller, position_controller, sample_time_s,
                        feedforward_gain, feedforward_filter, force_observer)[0]


def plant_input_loop(rig: CoupledPlant, force_controller: DiscreteController,
                     position_controller: DiscreteController, sample_time_s: float,
                     omega_rad_s: np.ndarray, *,
                     force_observer: ForceEstimator | None = None) -> np.ndarray:
    """The sampled loop of :func:`closed_loop_matrix` broken at the force motor's current input,
    L(e^{j omega T}) for the first parameter sample, as a negative-feedback loop gain.

    The plant receives an external current v in place of the force current command; the command
    itself is the loop's output, and an observer, which predicts with the *commanded* current,
    keeps receiving it. This is where a perturbation of the plant or a delay acts, so its margins
    are the ones that matter for robustness, and an observer changes them (Doyle, 1978).

    Parameters
    ----------
    rig : CoupledPlant
        The coupled plant, S parameter samples.
    force_controller, position_controller : DiscreteController
        The two loops' discrete controllers.
    sample_time_s : float
        The sample time.
    omega_rad_s : numpy.ndarray
        Angular frequencies in rad/s.
    force_observer : ForceEstimator or None, optional
        A force observer feeding the force controller.

    Returns
    -------
    numpy.ndarray
        L(e^{j omega T}) at each frequency, complex.
    """
    m, current_f, force_input = _closed_loop(rig, force_controller, position_controller,
                                             sample_time_s, 0.0, None, force_observer)[:3]
    m, current_f, force_input = m[0], current_f[0], force_input[0]
    open_loop = m - np.outer(force_input, current_f)
    omega = np.asarray(omega_rad_s, dtype=float)
    z = np.exp(1j * omega * sample_time_s)
    identity = np.eye(open_loop.shape[0])
    resolvents = np.linalg.solve(z[:, None, None] * identity - open_loop,
                                 np.broadcast_to(force_input[:, None],
                                                 (omega.size, force_input.size, 1)))
    return -(resolvents[:, :, 0] @ current_f)


def _closed_loop(rig: CoupledPlant, force_controller: DiscreteController,
                 position_controller: DiscreteController, sample_time_s: float,
                 feedforward_gain: float, feedforward_filter: DiscreteController | None,
                 force_observer: ForceEstimator | None):
    """The closed-loop matrices (S, N, N), the force current command's row (S, N) and the column
    through which that current enters the state (S, N)."""
    a, b = rig_matrices(rig)
    ad, bd = zero_order_hold(a, b, sample_time_s)
    count = ad.shape[0]
    fc, pc, ffc = force_controller, position_controller, feedforward_filter
    nf, np_, nff = fc.order, pc.order, 0 if ffc is None else ffc.order
    no = 0 if force_observer is None else force_observer.order
    n = 4 + nf + np_ + nff + no
    sl = {"x": slice(0, 4), "f": slice(4, 4 + nf), "p": slice(4 + nf, 4 + nf + np_),
          "ff": slice(4 + nf + np_, 4 + nf + np_ + nff), "o": slice(4 + nf + np_ + nff, n)}

    def row(block: str, values: np.ndarray) -> np.ndarray:
        out = np.zeros((count, n))
        out[:, sl[block]] = values
        return out

    force = row("x", force_row(rig))                          # F in terms of z, (S, N)
    feedback = force
    if force_observer is not None:
        obs = _observer_matrices(force_observer)
        feedback = row("o", obs["estimate_state"]) + obs["estimate_reading"] * force
    error_f = -feedback
    error_p = row("x", np.array([0.0, 0.0, -1.0, 0.0]))
    current_p = row("p", pc.C) + pc.D * error_p
    current_f = row("f", fc.C) + fc.D * error_f + feedforward_gain * current_p
    if ffc is not None:
        current_f = current_f + row("ff", ffc.C) + ffc.D * current_p
    m = np.zeros((count, n, n))
    m[:, sl["x"], sl["x"]] = ad
    m[:, sl["x"]] += bd[:, :, :1] * current_f[:, None, :] + bd[:, :, 1:] * current_p[:, None, :]
    m[:, sl["f"], sl["f"]] = fc.A
    m[:, sl["f"]] += fc.B[None, :, None] * error_f[:, None, :]
    m[:, sl["p"], sl["p"]] = pc.A
    m[:, sl["p"]] += pc.B[None, :, None] * error_p[:, None, :]
    if ffc is not None:
        m[:, sl["ff"], sl["ff"]] = ffc.A
        m[:, sl["ff"]] += ffc.B[None, :, None] * current_p[:, None, :]
    if force_observer is not None:
        corrected = np.zeros((count, no, n))
        corrected[:, :, sl["o"]] = obs["state"]
        corrected += obs["reading"][None, :, None] * force[:, None, :]
        currents = obs["predict_currents"]
        m[:, sl["o"]] = (np.einsum("ij,sjk->sik", obs["predict_state"], corrected)
                         + currents[None, :, :1] * current_f[:, None, :]
                         + currents[None, :, 1:] * current_p[:, None, :])
    force_input = np.zeros((count, n))
    force_input[:, sl["x"]] = bd[:, :, 0]
    return m, current_f, force_input


def spectral_radius(matrices: np.ndarray) -> np.ndarray:
    """Largest eigenvalue modulus of each matrix of a batch (S, N, N); ``inf`` where a matrix
    is not finite.

    Parameters
    ----------
    matrices : numpy.ndarray
        A batch of square matrices, (S, N, N).

    Returns
    -------
    numpy.ndarray
        The spectral radius of each, (S,).
    """
    matrices = np.asarray(matrices, dtype=float)
    finite = np.all(np.isfinite(matrices), axis=(-2, -1))
    radius = np.full(matrices.shape[0], np.inf)
    if np.any(finite):
        radius[finite] = np.max(np.abs(np.linalg.eigvals(matrices[finite])), axis=-1)
    return radius


def unstable_runs(spectral_radius_: np.ndarray) -> int:
    """Samples of a batch whose sampled closed loop has an eigenvalue on or outside the unit
    circle (:func:`closed_loop_matrix`, :func:`spectral_radius`).

    Parameters
    ----------
    spectral_radius_ : numpy.ndarray
        The spectral radii of a batch (:func:`spectral_radius`).

    Returns
    -------
    int
        How many are 1 or more (or not a number).
    """
    radius = np.atleast_1d(np.asarray(spectral_radius_, dtype=float))
    return int(np.count_nonzero(~(radius < 1.0)))


SIGNALS = ("force", "measured", "current", "position", "position_current", "feedback")
"""The signals :func:`simulate` can record; a Monte Carlo batch may keep only some of them."""


@dataclass(frozen=True)
class Run:
    """Sampled signals of a batch of runs, each (S, T): S parameter samples, T samples.

    A signal the run was not asked to record (``record`` of :func:`simulate`) is ``None``. The
    references are the same for every sample unless the call gave one per sample.
    """

    time_s: np.ndarray
    force_ref_N: np.ndarray
    force_N: np.ndarray | None
    measured_force_N: np.ndarray | None
    current_cmd_A: np.ndarray | None
    position_ref_m: np.ndarray
    position_m: np.ndarray | None
    position_current_cmd_A: np.ndarray | None
    feedback_force_N: np.ndarray | None
    """The force the controller acted on: the load cell's reading, or the observer's estimate."""

    @property
    def samples(self) -> int:
        return int(self.force_ref_N.shape[0])


def _per_sample(signal: ArrayLike, count: int, steps: int | None = None) -> np.ndarray:
    """A reference as (T, S): one column per sample, shared or given per sample."""
    values = np.asarray(signal, dtype=float)
    if values.ndim == 1:
        return np.broadcast_to(values[:, None], (values.size, count))
    if values.shape[0] != count or (steps is not None and values.shape[1] != steps):
        raise ValueError(f"a reference per sample must have shape ({count}, T), got "
                         f"{values.shape}")
    return values.T


def _augmented(controller: DiscreteController) -> tuple[np.ndarray, np.ndarray]:
    """[A B] and [C D] of a controller, for a state with its input appended."""
    return (np.hstack([controller.A, controller.B[:, None]]),
            np.append(controller.C, controller.D))


@dataclass(frozen=True)
class SimulationConfig:
    """How the sampled loops of :func:`simulate` run, apart from the rig, controllers and
    references: the sample time, the load cell's noise, the current limits, the feedforward
    (a constant gain, eq. 4.45, or a filter, eq. 4.44, never both), an optional force observer
    and the signals to keep.

    Raises
    ------
    ValueError
        For both a feedforward gain and a feedforward filter, a signal not in :data:`SIGNALS`,
        or a sample time that is not positive.
    """

    sample_time_s: float
    noise_std_N: float = 0.0
    force_current_limit_A: float = math.inf
    position_current_limit_A: float = math.inf
    feedforward_gain: float = 0.0
    feedforward_filter: DiscreteController | None = None
    force_observer: ForceEstimator | None = None
    record: tuple[str, ...] = SIGNALS

    def __post_init__(self) -> None:
        if not self.sample_time_s > 0:
            raise ValueError(f"sample_time_s = {self.sample_time_s!r}: expected a positive time")
        if self.feedforward_gain and self.feedforward_filter is not None:
            raise ValueError("a feedforward gain and a feedforward filter at once: choose one "
                             "(eq. 4.45 or eq. 4.44)")
        unknown = set(self.record) - set(SIGNALS)
        if unknown:
            raise ValueError(f"unknown signals {sorted(unknown)}; choose from {SIGNALS}")


def simulate(rig: CoupledPlant, force_controller: DiscreteController,
             position_controller: DiscreteController, force_ref_N: ArrayLike,
             position_ref_m: ArrayLike, config: SimulationConfig | float, *,
             rng: np.random.Generator | int | None = None, **options) -> Run:
    """Run the sampled closed loops of both parts on the coupled rig, for every parameter sample.

    Each sample: the load cell reads F plus Gaussian noise; the force controller acts on the
    force error, the position controller on the position part's angle error; the position
    part's current, times ``feedforward_gain`` (eq. 4.45) or through ``feedforward_filter``
    (eq. 4.44, discretized), is added to the force part's; both currents are clipped to their
    limits and held over the sample (zero-order hold) while the plant advances exactly.

    ``force_ref_N`` and ``position_ref_m`` are (T,) for all samples or (S, T), one per sample.
    With ``force_observer`` the controller acts on the observer's estimate instead of the reading:
    the estimate is corrected with the reading of the same sample, then predicted to the next
    sample with both applied currents; the observer runs on its own (nominal) model for every
    parameter sample. ``record`` names the signals of :data:`SIGNALS` to keep.

    Parameters
    ----------
    rig : CoupledPlant
        The coupled plant, one or more parameter samples (:func:`fes.modelling.plant.coupled_rig`).
    force_controller, position_controller : DiscreteController
        The two loops' discrete controllers.
    force_ref_N, position_ref_m : array_like
        The references, (T,) or (S, T).
    config : SimulationConfig or float
        How the loops run; a bare sample time (in s) with ``options`` builds one.
    rng : numpy.random.Generator or int or None, optional
        The load cell noise's random stream (or its seed).
    **options
        The fields of :class:`SimulationConfig` besides the sample time, when ``config`` is a
        sample time (the keyword form of before).

    Returns
    -------
    Run
        The recorded signals, read-only, (S, T) each.

    Raises
    ------
    ValueError
        For options that :class:`SimulationConfig` rejects.
    TypeError
        For ``options`` beside a :class:`SimulationConfig`.
    """
    if isinstance(config, SimulationConfig):
        if options:
            raise TypeError(f"options {sorted(options)} beside a SimulationConfig: put them in it")
    else:
        config = SimulationConfig(float(config), **options)
    c = config
    count = rig.samples
    force_ref = _per_sample(force_ref_N, count)
    steps = force_ref.shape[0]
    position_ref = _per_sample(position_ref_m, count, steps)
    a, b = rig_matrices(rig)
    ad, bd = zero_order_hold(a, b, c.sample_time_s)
    # Samples last inside the loop, and every dynamic part's input kept as the last rows of its
    # state: each update is then one product over all samples. The plant advances as
    # x' = [Ad Bd] [x; u], a controller gives u = [C D] [x; e] and advances as x' = [A B] [x; e].
    plant_step = np.ascontiguousarray(np.concatenate([ad, bd], axis=2).transpose(1, 2, 0))
    row = force_row(rig)
    force_f, force_p = np.ascontiguousarray(row[:, 0]), np.ascontiguousarray(row[:, 2])
    generator = np.random.default_rng(rng)
    noise = c.noise_std_N * generator.standard_normal((steps, count)) if c.noise_std_N else None
    c_p = rig.position_lead_m / (2.0 * math.pi)
    angle_ref = position_ref / c_p
    fc, pc, ffc = force_controller, position_controller, c.feedforward_filter
    fc_step, fc_out = _augmented(fc)
    pc_step, pc_out = _augmented(pc)
    plant = np.zeros((6, count))
    zf = np.zeros((fc.order + 1, count))
    zp = np.zeros((pc.order + 1, count))
    if ffc is not None:
        ffc_step, ffc_out = _augmented(ffc)
        zff = np.zeros((ffc.order + 1, count))
    xo = np.zeros((count, c.force_observer.order)) if c.force_observer is not None else None
    limit_f = math.isfinite(c.force_current_limit_A)
    limit_p = math.isfinite(c.position_current_limit_A)
    out = {name: np.empty((steps, count)) for name in c.record}
    kept = [name for name in ("force", "measured", "feedback", "current", "position_current")
            if name in out]
    for t in range(steps):
        force = force_f * plant[0] + force_p * plant[2]
        measured = force if noise is None else force + noise[t]
        feedback = measured
        if xo is not None:
            xo, feedback = c.force_observer.correct(xo, measured)
        zf[-1] = force_ref[t] - feedback
        zp[-1] = angle_ref[t] - plant[2]
        current_p = pc_out @ zp
        if limit_p:
            current_p = np.clip(current_p, -c.position_current_limit_A, c.position_current_limit_A)
        current_f = fc_out @ zf
        if c.feedforward_gain:
            current_f = current_f + c.feedforward_gain * current_p
        if ffc is not None:
            zff[-1] = current_p
            current_f = current_f + ffc_out @ zff
            zff[:-1] = ffc_step @ zff
        if limit_f:
            current_f = np.clip(current_f, -c.force_current_limit_A, c.force_current_limit_A)
        values = {"force": force, "measured": measured, "feedback": feedback,
                  "current": current_f, "position_current": current_p}
        for name in kept:
            out[name][t] = values[name]
        if "position" in out:
            out["position"][t] = c_p * plant[2]
        plant[4] = current_f
        plant[5] = current_p
        if xo is not None:
            xo = c.force_observer.predict(xo, plant[4:].T)
        plant[:4] = np.einsum("ijs,js->is", plant_step, plant)
        zf[:-1] = fc_step @ zf
        zp[:-1] = pc_step @ zp
    return _finished(steps, c.sample_time_s, out, force_ref, position_ref)


def _finished(steps: int, sample_time_s: float, out: dict[str, np.ndarray], force_ref: np.ndarray,
              position_ref: np.ndarray) -> Run:
    """The loop's recorded arrays as a :class:`Run`, every array read-only."""
    time = np.arange(steps) * sample_time_s

    def signal(name: str) -> np.ndarray | None:
        if name not in out:
            return None
        values = out[name].T
        values.flags.writeable = False
        return values

    def reference(values: np.ndarray) -> np.ndarray:
        values = values.T
        if values.flags.writeable:
            values = values.copy()
            values.flags.writeable = False
        return values

    time.flags.writeable = False
    return Run(time, reference(force_ref), signal("force"), signal("measured"),
               signal("current"), reference(position_ref), signal("position"),
               signal("position_current"), signal("feedback"))
