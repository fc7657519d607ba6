"""Identification of the decoupled force stage from current to motor angle (thesis section 3.3).

The model is the process model of eq. (3.23), ``Kp / (s (Tp1 s + 1))``, fitted by output error:
the model is simulated from the current command alone, with the exact zero-order-hold
discretization of the continuous model (the command is held by the driver over each sample),
and its angle is compared with the measured one. As MATLAB's ``procest`` does for a model with an
integrator, each record gets its own initial angle and input offset. A zero-mean binary input
still makes the angle random-walk, so the angle is never detrended.

Two variants are fitted:

``linear``
    the thesis's model exactly: Kp, Tp1, and per record an initial angle and an input offset;
``friction``
    the same plus a Coulomb friction term, a current ``u_c`` opposing the direction of motion
    (``u - u_c sign(omega)``), with the sign taken from the measured angle. Friction biases the
    linear fit (it looks like extra damping); this variant removes that bias. It is the one used
    for the plant.

The fit is a bounded nonlinear least-squares problem (``scipy.optimize.least_squares``), started
from a variable-projection search over Tp1 (for a fixed Tp1 the output is linear in the other
parameters). Standard errors and correlations come from the Jacobian at the optimum; the residuals
of an output-error fit are coloured, so they are optimistic, and the residual tests say so.

References
----------
Thesis eq. (3.19)-(3.26); {cite}`ljung1999` chapters 7, 9 and 16.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.optimize
import scipy.signal
import scipy.stats

from fes.folder.data import Log, DataFolder, RigDataError
from fes.folder.params import inertia_and_damping
from fes.lti.signals import switching_count

MIN_DURATION_S = 2.0
"""Shortest record that can identify a model with Tp1 of tens of milliseconds."""
MIN_SWITCHES = 20
"""Fewest level changes of the current command that count as excitation."""
CLIPPED_SAMPLES = 20
"""Samples at the extreme angle that mark a record clipped by a travel limit."""
LOW_VAF_PCT = 90.0
"""A fit below this VAF on any record is reported as suspect."""
TIME_CONSTANT_BOUNDS_S = (1e-4, 10.0)
"""The range the fit searches Tp1 in; an estimate at either end is not identified."""
GAIN_FLOOR = 1e-6
"""A fitted Kp at or below this (rad/(A s); the fit's own lower bound is 1e-9) is no gain: the
angle does not follow the current."""
BOUND_MARGIN = 0.01
"""A Tp1 within this relative distance of an end of :data:`TIME_CONSTANT_BOUNDS_S` is on it."""
GAIN_SIGNIFICANCE = 3.0
"""The angle's gain must be this many standard errors from zero (:func:`angle_gain`), or the
angle does not follow the current."""
HELD_FRACTION = 0.25
"""The largest share of a record over which the current command may hold one value: a random
binary sequence switches throughout; a command held longer was clipped or saturated, or the
record was cut and padded."""
RECORD_DISAGREEMENT = 0.2
"""Estimation records whose own Kp or Tp1 lies further than this (relative) from the joint
estimate disagree beyond the spread of sound records (they agree within about 1 % on the
virtual rig): a warning."""


class IdentificationError(RigDataError):
    """A record that cannot identify the model; its message is one line, like every data fault."""


def zoh_process_model(gain: float, time_constant_s: float,
                      sample_time_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretization of K / (s (T s + 1)) as ``lfilter`` coefficients.

    With a = exp(-Ts / T) the states angle and speed obey
    ``theta[k+1] = theta[k] + T (1 - a) omega[k] + K (Ts - T (1 - a)) u[k]`` and
    ``omega[k+1] = a omega[k] + K (1 - a) u[k]``; eliminating omega gives the transfer function
    returned here, numerator and denominator in powers of z^-1.

    Parameters
    ----------
    gain : float
        K, in rad/(A s).
    time_constant_s : float
        T.
    sample_time_s : float
        Ts.

    Returns
    -------
    numerator, denominator : numpy.ndarray
        Three coefficients each, in powers of z^-1.
    """
    a = math.exp(-sample_time_s / time_constant_s)
    b1 = gain * (sample_time_s - time_constant_s * (1.0 - a))
    b2 = gain * time_constant_s * (1.0 - a) ** 2 - a * b1
    return np.array([0.0, b1, b2]), np.array([1.0, -(1.0 + a), a])


def unit_response(time_constant_s: float, signal: np.ndarray, sample_time_s: float) -> np.ndarray:
    """Response of 1 / (s (T s + 1)) under a zero-order hold to ``signal``, from rest.

    Parameters
    ----------
    time_constant_s : float
        T.
    signal : numpy.ndarray
        The input at each sample.
    sample_time_s : float
        Ts.

    Returns
    -------
    numpy.ndarray
        The output at each sample.
    """
    numerator, denominator = zoh_process_model(1.0, time_constant_s, sample_time_s)
    return scipy.signal.lfilter(numerator, denominator, signal)


STANDSTILL_FRACTION = 1e-9
"""A change of the angle below this fraction of the record's range counts as none
(:func:`velocity_sign`)."""


def velocity_sign(angle_rad: np.ndarray) -> np.ndarray:
    """Direction of motion at each sample from the measured angle, -1, 0 or +1.

    A centred difference over four samples, so that one encoder count of noise does not flip it;
    zero where the angle did not change. "Did not change" allows a billionth of the record's
    range: an encoder count is far larger, and the last bits of a unit conversion (counts to
    radians, degrees to radians) must not turn a standstill into motion, which would move the
    friction estimate with the arithmetic of whoever exported the log.

    Parameters
    ----------
    angle_rad : numpy.ndarray
        The measured angle at each sample.

    Returns
    -------
    numpy.ndarray
        -1, 0 or +1 at each sample.
    """
    angle = np.asarray(angle_rad, dtype=float)
    padded = np.concatenate([np.full(2, angle[0]), angle, np.full(2, angle[-1])])
    change = padded[4:] - padded[:-4]
    standstill = np.abs(change) <= STANDSTILL_FRACTION * float(np.ptp(angle))
    return np.where(standstill, 0.0, np.sign(change))


def coulomb_equivalent_damping_N_m_s(friction_torque_Nm: float, amplitude_rad: float,
                                     frequency_rad_s: float) -> float:
    """The viscous damping that dissipates per cycle what Coulomb friction does, for a sinusoidal
    motion of ``amplitude_rad`` at ``frequency_rad_s`` (describing function): 4 Tc / (pi A w).
    It grows as the amplitude shrinks, so an identified viscous B need not hold at small motions.

    Parameters
    ----------
    friction_torque_Nm : float
        Tc, the Coulomb friction torque.
    amplitude_rad : float
        A, the motion's amplitude.
    frequency_rad_s : float
        w, its frequency.

    Returns
    -------
    float
        The equivalent viscous damping in N m s.
    """
    return 4.0 * friction_torque_Nm / (math.pi * amplitude_rad * frequency_rad_s)


def vaf_pct(measured: np.ndarray, simulated: np.ndarray) -> float:
    """Variance accounted for, (1 - var(y - y_hat) / var(y)) x 100 (eq. 3.25).

    Parameters
    ----------
    measured, simulated : numpy.ndarray
        y and y_hat.

    Returns
    -------
    float
        The VAF in %.
    """
    measured = np.asarray(measured, dtype=float)
    return float(100.0 * (1.0 - np.var(measured - simulated) / np.var(measured)))


def nrmse_fit_pct(measured: np.ndarray, simulated: np.ndarray) -> float:
    """The fit of MATLAB's ``compare``: (1 - ||y - y_hat|| / ||y - mean(y)||) x 100.

    With a zero-mean residual, VAF = 1 - (1 - fit)^2: a VAF of 97.3 % is a fit of about 84 %.

    Parameters
    ----------
    measured, simulated : numpy.ndarray
        y and y_hat.

    Returns
    -------
    float
        The fit in %.
    """
    measured = np.asarray(measured, dtype=float)
    return float(100.0 * (1.0 - np.linalg.norm(measured - simulated)
                          / np.linalg.norm(measured - measured.mean())))


def vaf_as_fit_pct(vaf_pct: np.ndarray | float) -> np.ndarray | float:
    """The NRMSE fit that a VAF means for a zero-mean residual: VAF = 1 - (1 - fit)^2 (thesis
    eq. 3.25 beside MATLAB's ``compare``).

    Parameters
    ----------
    vaf_pct : numpy.ndarray or float
        VAF, %.

    Returns
    -------
    numpy.ndarray or float
        The fit, %.
    """
    fit_pct = 100 * (1 - np.sqrt(1 - np.asarray(vaf_pct) / 100))
    return float(fit_pct) if np.ndim(fit_pct) == 0 else fit_pct


@dataclass(frozen=True)
class RecordFit:
    """The fitted model on one record: its own initial conditions and how well it fits."""

    name: str
    role: str
    initial_angle_rad: float
    input_offset_A: float
    vaf_pct: float
    fit_pct: float
    time_s: np.ndarray
    current_cmd_A: np.ndarray
    measured_angle_rad: np.ndarray
    simulated_angle_rad: np.ndarray

    @property
    def residual_rad(self) -> np.ndarray:
        """Measured minus simulated angle."""
        return self.measured_angle_rad - self.simulated_angle_rad


@dataclass(frozen=True)
class ProcessModelFit:
    """A process model fitted to one or more records.

    ``parameters`` are keyed by name: ``Kp``, ``Tp1``, ``u_c`` (friction current, only with
    friction), and ``u0[i]``, ``y0[i]`` per record. ``covariance`` is in the order of
    ``parameter_names``.
    """

    variant: str
    parameter_names: tuple[str, ...]
    parameters: dict[str, float]
    covariance: np.ndarray
    records: tuple[RecordFit, ...]
    residual_std_rad: float
    samples: int

    @property
    def standard_errors(self) -> dict[str, float]:
        """Standard error of each parameter, from the Jacobian at the optimum."""
        errors = np.sqrt(np.clip(np.diag(self.covariance), 0.0, None))
        return {name: float(e) for name, e in zip(self.parameter_names, errors)}

    @property
    def correlation(self) -> np.ndarray:
        """Correlation matrix of the estimates."""
        errors = np.sqrt(np.clip(np.diag(self.covariance), 0.0, None))
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.covariance / np.outer(errors, errors)

    @property
    def process_gain_rad_per_A_s(self) -> float:
        return self.parameters["Kp"]

    @property
    def process_time_constant_s(self) -> float:
        return self.parameters["Tp1"]

    @property
    def friction_current_A(self) -> float:
        """Coulomb friction as an equivalent current (0 for the linear variant)."""
        return self.parameters.get("u_c", 0.0)

    def correlation_of(self, first: str, second: str) -> float:
        """Correlation of two estimates.

        Parameters
        ----------
        first, second : str
            Two names of :attr:`parameter_names`.

        Returns
        -------
        float
            Their correlation coefficient.
        """
        names = list(self.parameter_names)
        return float(self.correlation[names.index(first), names.index(second)])


@dataclass(frozen=True)
class Identification:
    """Everything section 3.3 reports for a data folder.

    Attributes
    ----------
    model
        The joint fit with friction over all estimation records: the plant the book uses.
    linear
        The joint fit of the thesis's linear model, for comparison.
    per_record
        The friction model fitted to each estimation record alone.
    validation
        The joint model on each validation record (only the initial angle re-estimated; the
        input offset is the mean of the estimation records').
    inertia_kg_m2, damping_N_m_s
        J and B from Kp, Tp1 and kt (eq. 3.22, 3.26), with standard errors.
    warnings
        Reasons to distrust the result although a fit was possible.
    """

    model: ProcessModelFit
    linear: ProcessModelFit
    per_record: tuple[ProcessModelFit, ...]
    validation: tuple[RecordFit, ...]
    torque_constant_Nm_per_A: float
    inertia_kg_m2: float
    inertia_se_kg_m2: float
    damping_N_m_s: float
    damping_se_N_m_s: float
    sample_time_s: float
    warnings: tuple[str, ...]

    @property
    def process_gain_rad_per_A_s(self) -> float:
        return self.model.process_gain_rad_per_A_s

    @property
    def process_time_constant_s(self) -> float:
        return self.model.process_time_constant_s

    @property
    def friction_torque_Nm(self) -> float:
        """The identified Coulomb friction as a torque, u_c kt."""
        return self.model.friction_current_A * self.torque_constant_Nm_per_A


# --- checks ------------------------------------------------------------------------------------

PLAUSIBLE_SPEED_RAD_S = 2.0 * np.pi * 20000.0 / 60.0
"""20000 rpm: faster than the servo motors of such a bench turn; an angle log whose sample-to-sample
change says more is most likely not in radians."""


def longest_hold(signal: np.ndarray) -> tuple[int, int]:
    """The longest run of one value in a signal: (index of its first sample, its length).

    Parameters
    ----------
    signal : numpy.ndarray
        The samples.

    Returns
    -------
    start, length : int
        ``(0, 0)`` for an empty signal.

    >>> longest_hold(np.array([1.0, 1.0, -1.0, -1.0, -1.0, 1.0]))
    (2, 3)
    """
    values = np.asarray(signal, dtype=float)
    if values.size == 0:
        return 0, 0
    starts = np.concatenate([[0], np.flatnonzero(np.diff(values) != 0.0) + 1])
    lengths = np.diff(np.concatenate([starts, [values.size]]))
    longest = int(np.argmax(lengths))
    return int(starts[longest]), int(lengths[longest])


def angle_gain(log: Log, sample_time_s: float) -> tuple[float, float]:
    """The gain of the angle's response to the current, of either sign, and its standard error.

    The thesis's linear model (eq. 3.23) with its own initial angle and input offset, solved by
    least squares without the fit's bound Kp > 0, at the best Tp1 of a logarithmic grid over
    :data:`TIME_CONSTANT_BOUNDS_S`. A negative gain means the angle moves against the current
    (a reversed encoder, or reversed motor wiring); a gain within a few standard errors of zero,
    an angle that does not follow the current. The standard error assumes white residuals, so
    it is optimistic: the test it serves errs towards accepting a record.

    Parameters
    ----------
    log
        An identification record.
    sample_time_s
        Its sample time.

    Returns
    -------
    gain, standard_error
        In rad/(A s).
    """
    grid = np.exp(np.linspace(*(math.log(b) for b in TIME_CONSTANT_BOUNDS_S), 41))
    costs = [_linear_solve(float(tau), [log], sample_time_s, False)[1] for tau in grid]
    columns = _regressors(float(grid[int(np.argmin(costs))]), log, sample_time_s, False)
    matrix = np.column_stack([columns["input"], columns["offset"], columns["initial"]])
    target = log["motor_angle_rad"]
    solution, *_ = np.linalg.lstsq(matrix, target, rcond=None)
    residual = target - matrix @ solution
    variance = float(residual @ residual) / max(target.size - matrix.shape[1], 1)
    covariance = variance * np.linalg.pinv(matrix.T @ matrix)
    return float(solution[0]), float(math.sqrt(max(covariance[0, 0], 0.0)))


def check_record(log: Log, current_limit_A: float | None = None) -> list[str]:
    """Raise :class:`IdentificationError` for a record that cannot identify; return warnings.

    Errors: shorter than :data:`MIN_DURATION_S`; fewer than :data:`MIN_SWITCHES` changes of the
    current command (no excitation); the angle held at its extreme for :data:`CLIPPED_SAMPLES`
    samples or more (the stage hit a travel limit); the command held at one value over more than
    :data:`HELD_FRACTION` of the record (clipped or saturated); an angle that moves against the
    current (a reversed encoder: the message says which ``sign = -1`` to set) or does not follow
    it at all (:func:`angle_gain`). Warnings: a command beyond the driver's current limit, which
    the driver clipped; an angle too fast for radians.

    Parameters
    ----------
    log
        An identification record.
    current_limit_A
        The driver's current limit of ``rig.toml``, if it gives one.

    Returns
    -------
    list of str
        One line per reason to distrust the record.

    Raises
    ------
    IdentificationError
        For a record that cannot identify the model, in one line naming it.
    """
    current = log["current_cmd_A"]
    angle = log["motor_angle_rad"]
    if log.duration_s < MIN_DURATION_S:
        raise IdentificationError(log.name, f"too short to identify ({log.duration_s:g} s)",
                                  column="time_s", expected=f"at least {MIN_DURATION_S:g} s")
    switches = switching_count(current)
    if switches < MIN_SWITCHES or np.ptp(current) == 0.0:
        raise IdentificationError(log.name, f"no excitation: the command changes {switches} "
                                            "times", column="current_cmd_A",
                                  expected=f"a varying input such as an RBS, at least "
                                           f"{MIN_SWITCHES} changes")
    for extreme, word in ((angle.max(), "upper"), (angle.min(), "lower")):
        held = int(np.count_nonzero(angle == extreme))
        if held >= CLIPPED_SAMPLES:
            first = int(np.flatnonzero(angle == extreme)[0])
            raise IdentificationError(
                log.name, f"clipped: the angle stays at its {word} extreme {extreme:g} rad for "
                          f"{held} samples (a travel limit?)", column="motor_angle_rad",
                line=None, expected=f"a record that stays clear of the stage's end stops, from "
                                    f"t = {log['time_s'][first]:g} s")
    sample_time = float(np.median(np.diff(log["time_s"])))
    start, held = longest_hold(current)
    if held > HELD_FRACTION * log.samples:
        raise IdentificationError(
            log.name, f"the command holds {current[start]:g} A for {held * sample_time:g} s from "
                      f"t = {log['time_s'][start]:g} s, {100 * held / log.samples:.0f} % of the record: a "
                      "clipped or saturated command?", column="current_cmd_A",
            expected=f"a command that switches throughout the record (a random binary sequence), "
                     f"holding no value over more than {100 * HELD_FRACTION:.0f} % of it")
    gain, error = angle_gain(log, sample_time)
    if not abs(gain) > GAIN_SIGNIFICANCE * error:
        raise IdentificationError(
            log.name, f"the angle does not follow the current (gain {gain:.3g} +- {error:.2g} "
                      "rad/(A s), no different from zero): is the encoder connected, and is this "
                      "the motor's angle?", column="motor_angle_rad",
            expected="an angle that moves with the current command")
    if gain < 0:
        source = log.source("motor_angle_rad")
        raise IdentificationError(
            log.name, f"the angle decreases for a positive current (gain {gain:.4g} rad/(A s)): "
                      "is the encoder reversed?", column="motor_angle_rad",
            expected=f"an angle that increases with the current: set [columns.identification] "
                     f"motor_angle_rad = {source.toml(sign=-source.sign)} in rig.toml "
                     "(data/README.md)")
    warnings = []
    speed = np.max(np.abs(np.diff(angle))) / sample_time
    if speed > PLAUSIBLE_SPEED_RAD_S:
        warnings.append(f"{log.name}: the motor angle moves at up to {speed * 60 / (2 * np.pi):.0f}"
                        " rpm, more than a motor of this kind turns: is the angle in degrees or "
                        "encoder counts? Declare its unit under [columns.identification] of "
                        "rig.toml (data/README.md)")
    if current_limit_A is not None:
        beyond = int(np.count_nonzero(np.abs(current) > current_limit_A))
        if beyond:
            warnings.append(f"{log.name}: the current command exceeds the driver's limit of "
                            f"{current_limit_A:g} A in {beyond} samples; the driver clipped it, "
                            "so the fit is suspect")
    return warnings


# --- the fit -----------------------------------------------------------------------------------

def _regressors(time_constant_s: float, log: Log, sample_time_s: float,
                friction: bool) -> dict[str, np.ndarray]:
    current = log["current_cmd_A"]
    columns = {
        "input": unit_response(time_constant_s, current, sample_time_s),
        "offset": unit_response(time_constant_s, np.ones_like(current), sample_time_s),
        "initial": np.ones_like(current),
    }
    if friction:
        columns["friction"] = -unit_response(time_constant_s, velocity_sign(log["motor_angle_rad"]),
                                             sample_time_s)
    return columns


def _linear_solve(time_constant_s: float, logs: Sequence[Log], sample_time_s: float,
                  friction: bool) -> tuple[np.ndarray, float]:
    """For a fixed Tp1 the angle is linear in (Kp, Kp u_c, Kp u0[i], y0[i]): solve, return RSS."""
    shared = 2 if friction else 1
    blocks, targets = [], []
    for i, log in enumerate(logs):
        columns = _regressors(time_constant_s, log, sample_time_s, friction)
        block = np.zeros((log.samples, shared + 2 * len(logs)))
        block[:, 0] = columns["input"]
        if friction:
            block[:, 1] = columns["friction"]
        block[:, shared + 2 * i] = columns["offset"]
        block[:, shared + 2 * i + 1] = columns["initial"]
        blocks.append(block)
        targets.append(log["motor_angle_rad"])
    matrix, target = np.vstack(blocks), np.concatenate(targets)
    solution, *_ = np.linalg.lstsq(matrix, target, rcond=None)
    residual = target - matrix @ solution
    return solution, float(residual @ residual)


def _initial_guess(logs: Sequence[Log], sample_time_s: float, friction: bool) -> np.ndarray:
    """Natural parameters from a variable-projection search over Tp1."""
    low, high = (math.log(b) for b in TIME_CONSTANT_BOUNDS_S)
    grid = np.linspace(low, high, 41)
    costs = [_linear_solve(math.exp(g), logs, sample_time_s, friction)[1] for g in grid]
    best = int(np.argmin(costs))
    bracket = (grid[max(best - 1, 0)], grid[min(best + 1, grid.size - 1)])
    result = scipy.optimize.minimize_scalar(
        lambda g: _linear_solve(math.exp(g), logs, sample_time_s, friction)[1],
        bounds=bracket, method="bounded", options={"xatol": 1e-6})
    time_constant = math.exp(result.x)
    solution, _ = _linear_solve(time_constant, logs, sample_time_s, friction)
    gain = solution[0]
    shared = 2 if friction else 1
    natural = [gain, time_constant]
    if friction:
        natural.append(solution[1] / gain)
    for i in range(len(logs)):
        natural += [solution[shared + 2 * i] / gain, solution[shared + 2 * i + 1]]
    return np.array(natural)


def _simulate(natural: np.ndarray, log: Log, index: int, count: int, sample_time_s: float,
              friction: bool) -> np.ndarray:
    gain, time_constant = natural[0], natural[1]
    shared = 3 if friction else 2
    offset, initial = natural[shared + 2 * index], natural[shared + 2 * index + 1]
    drive = log["current_cmd_A"] + offset
    if friction:
        drive = drive - natural[2] * velocity_sign(log["motor_angle_rad"])
    return gain * unit_response(time_constant, drive, sample_time_s) + initial


def fit_process_model(logs: Sequence[Log], sample_time_s: float, friction: bool = True
                      ) -> ProcessModelFit:
    """Fit Kp, Tp1 (and the friction current) jointly to records, each with its own u0 and y0.

    Bounded least squares: Kp > 0, Tp1 within :data:`TIME_CONSTANT_BOUNDS_S`, u_c >= 0.

    Parameters
    ----------
    logs : sequence of Log
        The identification records.
    sample_time_s : float
        The sample time.
    friction : bool, optional
        Whether to fit a Coulomb friction current u_c too (else the thesis's linear model).

    Returns
    -------
    ProcessModelFit
        The estimates with their covariance and the fit on each record.
    """
    logs = list(logs)
    start = _initial_guess(logs, sample_time_s, friction)
    names = ["Kp", "Tp1"] + (["u_c"] if friction else [])
    for i in range(len(logs)):
        names += [f"u0[{i}]", f"y0[{i}]"]
    lower = np.full(start.size, -np.inf)
    upper = np.full(start.size, np.inf)
    lower[0], lower[1], upper[1] = 1e-9, TIME_CONSTANT_BOUNDS_S[0], TIME_CONSTANT_BOUNDS_S[1]
    if friction:
        lower[2] = 0.0
    start[0] = max(start[0], 1e-6)
    start[1] = min(max(start[1], 1.001 * lower[1]), 0.999 * upper[1])
    if friction:
        start[2] = max(start[2], 1e-9)

    def residuals(natural: np.ndarray) -> np.ndarray:
        return np.concatenate([
            log["motor_angle_rad"] - _simulate(natural, log, i, len(logs), sample_time_s,
                                               friction)
            for i, log in enumerate(logs)])

    result = scipy.optimize.least_squares(residuals, start, bounds=(lower, upper),
                                          x_scale="jac", method="trf", xtol=1e-12, ftol=1e-12,
                                          jac="3-point")
    jacobian = result.jac
    samples = sum(log.samples for log in logs)
    dof = max(samples - start.size, 1)
    variance = float(result.fun @ result.fun) / dof
    covariance = variance * np.linalg.pinv(jacobian.T @ jacobian)

    records = []
    shared = 3 if friction else 2
    for i, log in enumerate(logs):
        simulated = _simulate(result.x, log, i, len(logs), sample_time_s, friction)
        measured = log["motor_angle_rad"]
        records.append(RecordFit(
            name=log.name, role=log.role, initial_angle_rad=float(result.x[shared + 2 * i + 1]),
            input_offset_A=float(result.x[shared + 2 * i]), vaf_pct=vaf_pct(measured, simulated),
            fit_pct=nrmse_fit_pct(measured, simulated), time_s=log["time_s"],
            current_cmd_A=log["current_cmd_A"], measured_angle_rad=measured,
            simulated_angle_rad=simulated))
    return ProcessModelFit(
        variant="friction" if friction else "linear", parameter_names=tuple(names),
        parameters={n: float(v) for n, v in zip(names, result.x)},
        covariance=covariance, records=tuple(records),
        residual_std_rad=math.sqrt(variance), samples=samples)


def validate(fit: ProcessModelFit, log: Log, sample_time_s: float) -> RecordFit:
    """The fitted model on a record it was not fitted to.

    Kp, Tp1, the friction current and the input offset (the mean over the estimation records)
    are held; only the initial angle, which depends on where the encoder's zero lies, is
    re-estimated.

    Parameters
    ----------
    fit : ProcessModelFit
        The joint model of the estimation records.
    log : Log
        A validation record.
    sample_time_s : float
        The sample time.

    Returns
    -------
    RecordFit
        The model's simulation on the record, its VAF and fit.
    """
    offsets = [value for name, value in fit.parameters.items() if name.startswith("u0[")]
    drive = log["current_cmd_A"] + float(np.mean(offsets))
    if fit.variant == "friction":
        drive = drive - fit.friction_current_A * velocity_sign(log["motor_angle_rad"])
    shape = fit.process_gain_rad_per_A_s * unit_response(fit.process_time_constant_s, drive,
                                                         sample_time_s)
    measured = log["motor_angle_rad"]
    initial = float(np.mean(measured - shape))
    simulated = shape + initial
    return RecordFit(name=log.name, role=log.role, initial_angle_rad=initial,
                     input_offset_A=float(np.mean(offsets)), vaf_pct=vaf_pct(measured, simulated),
                     fit_pct=nrmse_fit_pct(measured, simulated), time_s=log["time_s"],
                     current_cmd_A=log["current_cmd_A"], measured_angle_rad=measured,
                     simulated_angle_rad=simulated)


def check_estimate(fit: ProcessModelFit, where: str) -> None:
    """Refuse a fit that identified nothing: a parameter that is not finite, Kp at or below
    :data:`GAIN_FLOOR`, or Tp1 at an end of :data:`TIME_CONSTANT_BOUNDS_S` (within
    :data:`BOUND_MARGIN`).

    Parameters
    ----------
    fit
        A fit of :func:`fit_process_model`.
    where
        The record (or records) it was fitted to, for the message.

    Raises
    ------
    IdentificationError
        In one line naming the records and the parameter.
    """
    gain, time_constant = fit.process_gain_rad_per_A_s, fit.process_time_constant_s
    low, high = TIME_CONSTANT_BOUNDS_S
    if not all(math.isfinite(value) for value in fit.parameters.values()):
        raise IdentificationError(where, "the fit gives a parameter that is not finite",
                                  expected="records that the checks of data/README.md accept")
    if gain <= GAIN_FLOOR:
        raise IdentificationError(where, f"Kp = {gain:.3g} rad/(A s): the fit found no gain, the "
                                         "angle does not follow the current",
                                  column="motor_angle_rad",
                                  expected="an angle that moves with the current command")
    if time_constant <= low * (1 + BOUND_MARGIN) or time_constant >= high * (1 - BOUND_MARGIN):
        end = "lower" if time_constant <= low * (1 + BOUND_MARGIN) else "upper"
        raise IdentificationError(
            where, f"Tp1 = {time_constant:.4g} s is on the {end} end of the range the fit "
                   f"searches ({low:g} to {high:g} s): the record does not determine it (a "
                   "clipped or edited command, or an angle that does not follow the current?)",
            column="motor_angle_rad", expected="a record of the stage's response to the command")


def disagreement_warnings(model: ProcessModelFit,
                          per_record: Sequence[ProcessModelFit]) -> list[str]:
    """One warning per estimation record whose own Kp or Tp1 lies further than
    :data:`RECORD_DISAGREEMENT` from the joint estimate (none with a single record).

    Parameters
    ----------
    model
        The joint fit.
    per_record
        The fit of each estimation record alone, in the joint fit's order.

    Returns
    -------
    list of str
        The warnings, one line each.
    """
    if len(per_record) < 2:
        return []
    warnings = []
    for single in per_record:
        offs = {symbol: getattr(single, name) / getattr(model, name) - 1.0
                for symbol, name in (("Kp", "process_gain_rad_per_A_s"),
                                     ("Tp1", "process_time_constant_s"))}
        if max(abs(off) for off in offs.values()) > RECORD_DISAGREEMENT:
            warnings.append(
                f"{single.records[0].name}: on its own it gives Kp = "
                f"{single.process_gain_rad_per_A_s:.4g} rad/(A s) ({100 * offs['Kp']:+.0f} %) and Tp1 = "
                f"{single.process_time_constant_s:.4g} s ({100 * offs['Tp1']:+.0f} %) against the joint "
                f"fit's {model.process_gain_rad_per_A_s:.4g} and "
                f"{model.process_time_constant_s:.4g} s: the records disagree beyond "
                f"{100 * RECORD_DISAGREEMENT:.0f} % (another setup, a load, or a fault in one record?)")
    return warnings


def identify(rig: DataFolder) -> Identification:
    """Section 3.3 for a data folder: check the records, fit, validate, and derive J and B.

    Parameters
    ----------
    rig : DataFolder
        The data folder, with its estimation and validation records.

    Returns
    -------
    Identification
        The fits, the validation, J and B with standard errors, and warnings.

    Raises
    ------
    IdentificationError
        If the folder has no estimation record, a record cannot identify (:func:`check_record`),
        or a fit identified nothing (:func:`check_estimate`).
    """
    estimation = rig.records("estimation")
    if not estimation:
        raise IdentificationError(str(rig.directory / "rig.toml"), "no estimation records",
                                  key="[identification] estimation",
                                  expected="at least one identification log")
    constants = rig.constants
    sample_time = constants.sample_time_s
    warnings: list[str] = []
    for log in rig.identification:
        warnings += check_record(log, constants.force_current_limit_A)

    try:
        model = fit_process_model(estimation, sample_time, friction=True)
        linear = fit_process_model(estimation, sample_time, friction=False)
        per_record = tuple(fit_process_model([log], sample_time, friction=True)
                           for log in estimation)
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as failure:
        raise IdentificationError(", ".join(log.name for log in estimation),
                                  f"the fit failed ({str(failure).strip().splitlines()[0]})",
                                  expected="records that the checks of data/README.md "
                                           "accept") from None
    for log, single in zip(estimation, per_record):
        check_estimate(single, log.name)
    check_estimate(model, ", ".join(log.name for log in estimation))
    warnings += disagreement_warnings(model, per_record)
    validation = tuple(validate(model, log, sample_time) for log in rig.records("validation"))
    for record in model.records + validation:
        if record.vaf_pct < LOW_VAF_PCT:
            warnings.append(f"{record.name}: VAF {record.vaf_pct:.1f} % is below "
                            f"{LOW_VAF_PCT:g} %; the model explains this record poorly")

    kt = constants.torque_constant_Nm_per_A
    gain, time_constant = model.process_gain_rad_per_A_s, model.process_time_constant_s
    inertia, damping = inertia_and_damping(kt, gain, time_constant)
    covariance_kp_tp = model.covariance[:2, :2]
    damping_gradient = np.array([-kt / gain**2, 0.0])
    inertia_gradient = np.array([-time_constant * kt / gain**2, kt / gain])
    return Identification(
        model=model, linear=linear, per_record=per_record, validation=validation,
        torque_constant_Nm_per_A=kt, inertia_kg_m2=inertia,
        inertia_se_kg_m2=float(math.sqrt(inertia_gradient @ covariance_kp_tp @ inertia_gradient)),
        damping_N_m_s=damping,
        damping_se_N_m_s=float(math.sqrt(damping_gradient @ covariance_kp_tp @ damping_gradient)),
        sample_time_s=sample_time, warnings=tuple(warnings))


# --- residual tests and the non-parametric estimate ------------------------------------------

def confidence_band(samples: int, level: float = 0.99) -> float:
    """Half-width of the band in which the normalized correlations of white noise lie.

    Parameters
    ----------
    samples : int
        The residual's length.
    level : float, optional
        The confidence level.

    Returns
    -------
    float
        The band's half-width, z / sqrt(samples).
    """
    return float(scipy.stats.norm.ppf(0.5 + level / 2.0) / math.sqrt(samples))


def autocorrelation(residual: np.ndarray, max_lag: int) -> tuple[np.ndarray, np.ndarray]:
    """Normalized autocorrelation r(tau) / r(0) of a residual for lags 0..max_lag.

    Parameters
    ----------
    residual : numpy.ndarray
        The residual.
    max_lag : int
        The largest lag.

    Returns
    -------
    lags, correlation : numpy.ndarray
        The lags and the normalized autocorrelation at each.
    """
    e = np.asarray(residual, dtype=float) - np.mean(residual)
    full = np.correlate(e, e, mode="full")[e.size - 1:e.size + max_lag]
    return np.arange(max_lag + 1), full / full[0]


def cross_correlation(signal: np.ndarray, residual: np.ndarray,
                      max_lag: int) -> tuple[np.ndarray, np.ndarray]:
    """Normalized cross-correlation of the input with the residual for lags -max_lag..max_lag.

    A positive lag tau pairs the input at time t with the residual at t + tau.

    Parameters
    ----------
    signal : numpy.ndarray
        The input.
    residual : numpy.ndarray
        The residual, of the same length.
    max_lag : int
        The largest lag.

    Returns
    -------
    lags, correlation : numpy.ndarray
        The lags and the normalized cross-correlation at each.
    """
    u = np.asarray(signal, dtype=float) - np.mean(signal)
    e = np.asarray(residual, dtype=float) - np.mean(residual)
    full = np.correlate(e, u, mode="full")
    centre = u.size - 1
    lags = np.arange(-max_lag, max_lag + 1)
    return lags, full[centre + lags] / (np.linalg.norm(u) * np.linalg.norm(e))


@dataclass(frozen=True)
class FrequencyResponseEstimate:
    """A non-parametric estimate from current to angle, with its coherence."""

    frequency_Hz: np.ndarray
    response_rad_per_A: np.ndarray
    coherence: np.ndarray


def welch_frequency_response(log: Log, sample_rate_Hz: float,
                             segment: int = 1024) -> FrequencyResponseEstimate:
    """Welch H1 estimate of the angle response, computed on velocity (section 3.3 check).

    The integrator would leak the angle's random walk into every bin, so the estimate is made
    from the current to the velocity ``(theta[k+1] - theta[k]) / Ts``, which is the angle filtered
    by ``(z - 1) / Ts``; dividing by that filter's response gives the angle response again.

    Parameters
    ----------
    log : Log
        An identification record.
    sample_rate_Hz : float
        The sample rate.
    segment : int, optional
        Welch's segment length in samples.

    Returns
    -------
    FrequencyResponseEstimate
        The estimate and its coherence at each frequency.
    """
    angle = log["motor_angle_rad"]
    current = log["current_cmd_A"][:-1]
    velocity = np.diff(angle) * sample_rate_Hz
    frequency, p_uu = scipy.signal.welch(current, fs=sample_rate_Hz, nperseg=segment)
    _, p_uv = scipy.signal.csd(current, velocity, fs=sample_rate_Hz, nperseg=segment)
    _, coherence = scipy.signal.coherence(current, velocity, fs=sample_rate_Hz, nperseg=segment)
    keep = frequency > 0
    z = np.exp(2j * np.pi * frequency[keep] / sample_rate_Hz)
    difference = (z - 1.0) * sample_rate_Hz
    return FrequencyResponseEstimate(frequency[keep], (p_uv[keep] / p_uu[keep]) / difference,
                                     coherence[keep])


def discrete_model_response(gain: float, time_constant_s: float, sample_time_s: float,
                            frequency_Hz: np.ndarray) -> np.ndarray:
    """The zero-order-hold model's response at ``frequency_Hz`` (what the estimate sees).

    Parameters
    ----------
    gain : float
        K, in rad/(A s).
    time_constant_s : float
        T.
    sample_time_s : float
        Ts.
    frequency_Hz : numpy.ndarray
        The frequencies.

    Returns
    -------
    numpy.ndarray
        The complex response at each frequency.
    """
    numerator, denominator = zoh_process_model(gain, time_constant_s, sample_time_s)
    _, response = scipy.signal.freqz(numerator, denominator, worN=frequency_Hz,
                                     fs=1.0 / sample_time_s)
    return response


COST_GAIN_SPAN = (0.9, 1.1)
"""The output-error cost's grid in Kp, as factors of the fitted gain (+-10 %)."""

COST_TIME_CONSTANT_SPAN = (0.7, 1.3)
"""The output-error cost's grid in Tp1, as factors of the fitted time constant (+-30 %)."""

COST_GRID_POINTS = 41
"""Points of the output-error cost's grid along each axis."""


@dataclass(frozen=True)
class CostGrid:
    """The output-error cost (rad^2) of one record on a grid of Kp (columns) and Tp1 (rows),
    with the joint fit it is centred on."""

    gains_rad_per_A_s: np.ndarray
    time_constants_s: np.ndarray
    cost_rad2: np.ndarray
    fit_gain_rad_per_A_s: float
    fit_time_constant_s: float

    @property
    def best_gain_rad_per_A_s(self) -> float:
        """The grid's gain of least cost."""
        _, column = np.unravel_index(np.argmin(self.cost_rad2), self.cost_rad2.shape)
        return float(self.gains_rad_per_A_s[column])


def output_error_cost_grid(record: Log, linear: ProcessModelFit,
                           sample_time_s: float) -> CostGrid:
    """The output-error cost of the linear process model (thesis eq. 3.23) on a record: the sum
    of squared differences between the measured angle and the model simulated from the logged
    current alone, over Kp and Tp1 around the fit, with the record's input offset and initial
    angle at their fitted values. The angle is linear in Kp, so one simulation per Tp1 serves
    every gain.

    Parameters
    ----------
    record : Log
        The first estimation record.
    linear : ProcessModelFit
        The joint fit of the linear model (:func:`fit_process_model`); its first record is
        ``record``, whose fitted input offset and initial angle are used.
    sample_time_s : float
        The sample time.

    Returns
    -------
    CostGrid
        The grid and its cost.
    """
    fitted = linear.records[0]
    gains = linear.process_gain_rad_per_A_s * np.linspace(*COST_GAIN_SPAN, COST_GRID_POINTS)
    time_constants = (linear.process_time_constant_s
                      * np.linspace(*COST_TIME_CONSTANT_SPAN, COST_GRID_POINTS))
    current_A = record["current_cmd_A"] + fitted.input_offset_A
    unexplained = record["motor_angle_rad"] - fitted.initial_angle_rad
    cost = np.array([
        np.sum((unexplained[None, :]
                - gains[:, None] * unit_response(t, current_A, sample_time_s)[None, :])**2,
               axis=1)
        for t in time_constants])
    return CostGrid(gains, time_constants, cost, linear.process_gain_rad_per_A_s,
                    linear.process_time_constant_s)
