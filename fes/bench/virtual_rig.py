"""A virtual rig: synthetic logs from a nonlinear simulation of the bench.

The thesis's measurements are not published, so the book identifies from data made here. The
decoupled force stage (section 3.3.1, spring removed) is simulated at ten sub-steps per 1 kHz
sample with these imperfections, each of a size a real bench of this kind has:

* **Coulomb friction** of the screw, nut and bearings, a constant torque against the motion, with
  sticking at standstill;
* the **current driver**, a first-order current loop of finite bandwidth with a current limit
  (its PWM ripple, at tens of kHz, averages out over a sample and is left out);
* the **encoder**, which quantizes the angle to whole counts and adds a little noise, read from an
  arbitrary zero;
* optionally (off by default) a **wandering load torque**, a slow random torque on the stage
  such as cable drag or preload that varies along the stroke (:func:`load_torque`); chapter 3
  uses it to ask what would make the virtual rig as hard to model as the thesis's bench;
* the **travel limits** of the stage, hard end stops. A record starts where its excursion is
  centred in the travel, as an experimenter would place the carriage after a trial run, so the
  reference records do not touch the stops. A record too long for the travel does.

This module depends on :mod:`fes.params`, :mod:`fes.signals`, :mod:`fes.choices` (the design
choices it writes into `rig.toml`) and the linear rig of
:mod:`fes.plant` only. It makes the records, the log texts and the ``rig.toml`` of a synthetic
data folder, marked synthetic, with the command and seed that made them in every file; the
procedure that identifies them, designs a controller and runs the experiments of section 5.2 with
it is :mod:`fes.lab` (``python -m fes rig --out DIR --seed N``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from fes.folder import choices
from fes.folder.contract import IDENTIFICATION_COLUMNS, header_line
from fes.folder.params import TWO_PI
from fes.lti.signals import random_binary_sequence

SAMPLE_RATE_HZ = 1000.0
REFERENCE_SPRING_N_PER_MM = 322.45
"""The reference rig's spring: k l^2 = 8.0612 N m, the product that the printed controller's
lightly damped zero pair and the thesis's inertia give (eq. 3.15, appendix A.1), at the lead of
5 mm, so that the rig file's point lies on the reconstruction's own curve (appendix A.2). The book
recomputes the product and checks that this constant sits on it within its printed digits."""
REFERENCE_SPRING_SOURCE = ("inferred, not printed in the thesis: k l^2 = 8.0612 N m from the zero "
                           "pair of the printed controller (eq. 4.29) and the thesis's inertia, "
                           "with l = 5 mm (book, appendix A.1-A.2)")
"""The thesis's sample rate (section 5.1), the virtual rig's default."""
SUBSTEPS = 10


def time_digits(sample_rate_Hz: float) -> int:
    """Decimals that write every sample time of a log at this rate exactly (3 at 1 kHz, 4 at
    2 kHz), or to a nanosecond where no short decimal is exact (1.5 kHz).

    Parameters
    ----------
    sample_rate_Hz : float
        The log's sample rate.

    Returns
    -------
    int
        The number of decimals, 3 to 6, or 9.
    """
    for digits in range(3, 7):
        if abs(10**digits / sample_rate_Hz - round(10**digits / sample_rate_Hz)) < 1e-9:
            return digits
    return 9


@dataclass(frozen=True)
class StageTruth:
    """The virtual rig's truth for the decoupled force stage.

    The defaults are the thesis's identified values (eq. 3.24, kt of eq. 3.26) and imperfections
    of the size a bench like this one has; none is tuned to reproduce a thesis figure.
    """

    torque_constant_Nm_per_A: float = 1.1
    process_gain_rad_per_A_s: float = 750.0
    process_time_constant_s: float = 0.054
    coulomb_friction_Nm: float = 0.01
    driver_bandwidth_Hz: float = 1000.0
    current_limit_A: float = 3.0
    encoder_counts_per_rev: int = 4096
    angle_noise_rad: float = 5e-4
    lead_m: float = 5e-3
    travel_m: float = 0.3
    load_torque_rms_Nm: float = 0.0
    load_torque_correlation_s: float = 0.5

    @property
    def damping_N_m_s(self) -> float:
        """B = kt / Kp (eq. 3.22)."""
        return self.torque_constant_Nm_per_A / self.process_gain_rad_per_A_s

    @property
    def inertia_kg_m2(self) -> float:
        """J = Tp1 B (eq. 3.22)."""
        return self.process_time_constant_s * self.damping_N_m_s

    @property
    def travel_rad(self) -> float:
        """The stage's travel as motor angle."""
        return self.travel_m * TWO_PI / self.lead_m

    def describe(self) -> str:
        """The truth in one line, for the header of every log."""
        return (f"Kp = {self.process_gain_rad_per_A_s:g} rad/(A s), "
                f"Tp1 = {self.process_time_constant_s:g} s, "
                f"kt = {self.torque_constant_Nm_per_A:g} N m/A, "
                f"Coulomb friction {self.coulomb_friction_Nm:g} N m, "
                f"driver bandwidth {self.driver_bandwidth_Hz:g} Hz, "
                f"current limit {self.current_limit_A:g} A, "
                f"encoder {self.encoder_counts_per_rev} counts/rev, "
                f"angle noise {self.angle_noise_rad:g} rad rms, "
                f"travel {self.travel_m * 1e3:g} mm at lead {self.lead_m * 1e3:g} mm"
                + (f", wandering load torque {self.load_torque_rms_Nm:g} N m rms over "
                   f"{self.load_torque_correlation_s:g} s" if self.load_torque_rms_Nm else ""))


@dataclass(frozen=True)
class Excitation:
    """The random binary current command of an identification record (section 3.3.2)."""

    level_A: float = 0.5
    band: tuple[float, float] = (0.0, 0.1)
    duration_s: float = 8.0

    def describe(self, sample_rate_Hz: float) -> str:
        """The "excitation:" line of a log's header.

        Parameters
        ----------
        sample_rate_Hz : float
            The rig's sample rate, for the band in Hz.

        Returns
        -------
        str
            The levels, the band (as fractions of Nyquist and in Hz) and the duration.
        """
        nyquist = sample_rate_Hz / 2.0
        return (f"random binary current, levels -{self.level_A:g}/{self.level_A:g} A, band "
                f"{self.band[0]:g}-{self.band[1]:g} of Nyquist ({self.band[0] * nyquist:g}-"
                f"{self.band[1] * nyquist:g} Hz), {self.duration_s:g} s")


def load_torque(samples: int, truth: StageTruth, rng: np.random.Generator,
                sample_time_s: float) -> np.ndarray:
    """The wandering load torque on the stage, one value held per sample: a stationary
    first-order Gauss-Markov process of rms ``truth.load_torque_rms_Nm`` and correlation time
    ``truth.load_torque_correlation_s`` (zeros, and no draw from ``rng``, when the rms is 0).

    Parameters
    ----------
    samples : int
        How many samples.
    truth : StageTruth
        The stage's truth (the load torque's rms and correlation time).
    rng : numpy.random.Generator
        The random stream.
    sample_time_s : float
        The sample time.

    Returns
    -------
    numpy.ndarray
        The torque in N m at each sample.
    """
    if truth.load_torque_rms_Nm == 0.0:
        return np.zeros(samples)
    pole = math.exp(-sample_time_s / truth.load_torque_correlation_s)
    shocks = rng.standard_normal(samples)
    torque = np.empty(samples)
    torque[0] = shocks[0]
    for k in range(1, samples):
        torque[k] = pole * torque[k - 1] + math.sqrt(1.0 - pole**2) * shocks[k]
    return truth.load_torque_rms_Nm * torque


def _integrate(current_cmd_A: np.ndarray, truth: StageTruth, start_rad: float,
               limits_rad: tuple[float, float] | None, sample_time_s: float,
               load_Nm: np.ndarray | None = None) -> np.ndarray:
    """Angle at each sample instant of the stage driven by a held current command.

    ``SUBSTEPS`` sub-steps per sample. In each, the driver's first-order current loop advances
    exactly, then the mechanics J w' = kt i - B w - Tc sign(w) advance exactly with that current
    and the friction held; a speed that would change sign stops at zero, where the friction
    decides whether the stage sticks.
    """
    kt = truth.torque_constant_Nm_per_A
    damping = truth.damping_N_m_s
    friction = truth.coulomb_friction_Nm
    limit = truth.current_limit_A
    time_constant = truth.process_time_constant_s
    h = sample_time_s / SUBSTEPS
    decay = math.exp(-h * TWO_PI * truth.driver_bandwidth_Hz)
    speed_decay = math.exp(-h / time_constant)
    low, high = limits_rad if limits_rad is not None else (-math.inf, math.inf)
    angle, speed, current = start_rad, 0.0, 0.0
    angles = np.empty(current_cmd_A.size)
    for k in range(current_cmd_A.size):
        angles[k] = angle
        target = min(max(float(current_cmd_A[k]), -limit), limit)
        load = 0.0 if load_Nm is None else float(load_Nm[k])
        for _ in range(SUBSTEPS):
            current = decay * current + (1.0 - decay) * target
            drive = kt * current + load
            if speed == 0.0 and abs(drive) <= friction:
                continue
            direction = speed if speed != 0.0 else drive
            final_speed = (drive - math.copysign(friction, direction)) / damping
            new_speed = final_speed + (speed - final_speed) * speed_decay
            if speed != 0.0 and new_speed * speed < 0.0:
                new_speed = 0.0
            angle += h * final_speed + time_constant * (speed - final_speed) * (1 - speed_decay)
            speed = new_speed
            if angle <= low or angle >= high:
                angle = min(max(angle, low), high)
                speed = 0.0
    return angles


def simulate_stage(current_cmd_A: np.ndarray, truth: StageTruth, rng: np.random.Generator,
                   sample_time_s: float = 1.0 / SAMPLE_RATE_HZ) -> np.ndarray:
    """The encoder reading of the decoupled stage for a current command held over each sample.

    The stage starts at rest where the excursion of the record is centred in the travel; the
    encoder's zero is arbitrary. Returns the measured angle in rad, whole encoder counts.

    Parameters
    ----------
    current_cmd_A : numpy.ndarray
        The current command at each sample.
    truth : StageTruth
        The stage's truth.
    rng : numpy.random.Generator
        The random stream (encoder zero, noise, load torque).
    sample_time_s : float, optional
        The sample time.

    Returns
    -------
    numpy.ndarray
        The encoder reading in rad at each sample.
    """
    command = np.asarray(current_cmd_A, dtype=float)
    encoder_zero = rng.uniform(-math.pi, math.pi)
    angle_noise = truth.angle_noise_rad * rng.standard_normal(command.size)
    load = load_torque(command.size, truth, rng, sample_time_s)
    free = _integrate(command, truth, 0.0, None, sample_time_s, load)
    travel = truth.travel_rad
    # End stops placed so that the excursion is centred; the start must lie between them.
    low = min(max(0.5 * (free.max() + free.min()) - 0.5 * travel, -travel), 0.0)
    angle = _integrate(command, truth, 0.0, (low, low + travel), sample_time_s, load)
    quantum = TWO_PI / truth.encoder_counts_per_rev
    noisy = angle - encoder_zero + angle_noise
    return np.round(noisy / quantum) * quantum


@dataclass(frozen=True)
class Record:
    """One synthetic identification log before it is written."""

    role: str
    number: int
    stream: tuple[int, int]
    time_s: np.ndarray
    current_cmd_A: np.ndarray
    motor_angle_rad: np.ndarray

    @property
    def file_name(self) -> str:
        return f"identification/rbs_{self.role}_{self.number}.csv"


def identification_record(truth: StageTruth, excitation: Excitation, seed: int, index: int,
                          role: str, number: int,
                          sample_rate_Hz: float = SAMPLE_RATE_HZ) -> Record:
    """Record ``index`` of a rig made with ``seed``: an RBS experiment on the decoupled stage.

    The random stream is ``numpy.random.default_rng([seed, index])``, so records of one rig are
    independent and each can be made again on its own.

    Parameters
    ----------
    truth : StageTruth
        The stage's truth.
    excitation : Excitation
        The RBS command's levels, band and duration.
    seed : int
        The rig's seed.
    index : int
        The record's place in the recipe (its random stream).
    role : str
        ``estimation`` or ``validation``.
    number : int
        Its number within the role.
    sample_rate_Hz : float, optional
        The sample rate.

    Returns
    -------
    Record
        The time, command and angle of the record, with its role and stream.
    """
    rng = np.random.default_rng([seed, index])
    samples = int(round(excitation.duration_s * sample_rate_Hz)) + 1
    command = random_binary_sequence(samples, excitation.band,
                                     (-excitation.level_A, excitation.level_A), rng)
    angle = simulate_stage(command, truth, rng, 1.0 / sample_rate_Hz)
    time = np.arange(samples) / sample_rate_Hz
    return Record(role, number, (seed, index), time, command, angle)


@dataclass(frozen=True)
class RigRecipe:
    """Everything that makes a virtual rig's data folder: truth, excitation, seed, records."""

    seed: int
    truth: StageTruth = field(default_factory=StageTruth)
    excitation: Excitation = field(default_factory=Excitation)
    spring_constant_N_per_mm: float = REFERENCE_SPRING_N_PER_MM
    roles: tuple[str, ...] = ("estimation", "estimation", "validation")
    sample_rate_Hz: float = SAMPLE_RATE_HZ
    course_id: str = ""
    """A sealed course rig's random id (:func:`fes.course.sealed`); empty for any other rig."""

    def command(self) -> str:
        """The command line that makes this folder (without the output folder)."""
        parts = ["python -m fes rig --out DIR", f"--seed {self.seed}"]
        default = RigRecipe(seed=self.seed)
        for option, value, reference in (
                ("--kp", self.truth.process_gain_rad_per_A_s,
                 default.truth.process_gain_rad_per_A_s),
                ("--tp", self.truth.process_time_constant_s,
                 default.truth.process_time_constant_s),
                ("--kt", self.truth.torque_constant_Nm_per_A,
                 default.truth.torque_constant_Nm_per_A),
                ("--friction", self.truth.coulomb_friction_Nm, default.truth.coulomb_friction_Nm),
                ("--spring", self.spring_constant_N_per_mm, default.spring_constant_N_per_mm),
                ("--lead", self.truth.lead_m * 1e3, default.truth.lead_m * 1e3),
                ("--rate", self.sample_rate_Hz, default.sample_rate_Hz),
                ("--level", self.excitation.level_A, default.excitation.level_A),
                ("--duration", self.excitation.duration_s, default.excitation.duration_s)):
            if value != reference:
                parts.append(f"{option} {value:g}")
        return " ".join(parts)

    @property
    def rig_id(self) -> str:
        """The rig's identifier. A sealed course rig's (``python -m fes rig --truth FILE``,
        :func:`fes.course.sealed`) is random, drawn from :mod:`secrets`: its folder carries it
        instead of the command and the truth, and nothing in the folder leads from the id back
        to them. Any other rig's is the first 12 hex digits of SHA-256 over its command, so the
        same command names the same rig."""
        import hashlib

        return self.course_id or hashlib.sha256(self.command().encode("utf-8")).hexdigest()[:12]

    def provenance(self, hide_truth: bool) -> str:
        """The "command:" line of a log: the command, or for a course rig its id.

        Parameters
        ----------
        hide_truth : bool
            A course rig.

        Returns
        -------
        str
            The line's text.
        """
        if hide_truth:
            return (f"rig id {self.rig_id} (a course rig: the command that made it and its truth "
                    "are kept by the teacher)")
        return self.command()

    @property
    def is_thesis_truth(self) -> bool:
        """Whether the truth is the thesis's (the defaults)."""
        default = RigRecipe(seed=self.seed)
        return (self.truth == default.truth
                and self.spring_constant_N_per_mm == default.spring_constant_N_per_mm
                and self.sample_rate_Hz == default.sample_rate_Hz)


def make_records(recipe: RigRecipe) -> tuple[Record, ...]:
    """The identification records of a recipe, numbered per role.

    Parameters
    ----------
    recipe : RigRecipe
        The virtual rig's recipe.

    Returns
    -------
    tuple of Record
        One per role of ``recipe.roles``, in its order.
    """
    counters: dict[str, int] = {}
    records = []
    for index, role in enumerate(recipe.roles):
        counters[role] = counters.get(role, 0) + 1
        records.append(identification_record(recipe.truth, recipe.excitation, recipe.seed, index,
                                             role, counters[role], recipe.sample_rate_Hz))
    return tuple(records)


def log_text(record: Record, recipe: RigRecipe, total: dict[str, int],
             hide_truth: bool = False) -> str:
    """The CSV text of a record, with the synthetic header; ``hide_truth`` (a course rig) puts
    the rig id in place of the command and leaves the truth and the random stream out.

    Parameters
    ----------
    record : Record
        The record.
    recipe : RigRecipe
        The recipe that made it.
    total : dict of str to int
        The number of records per role.
    hide_truth : bool, optional
        A course rig.

    Returns
    -------
    str
        The CSV text, ending with a newline.
    """
    header = [
        "synthetic: made by the fes virtual rig (fes.rig), not measured on a real bench",
        f"command: {recipe.provenance(hide_truth)}",
        f"record: {record.role} {record.number} of {total[record.role]}"
        + ("" if hide_truth else f", random stream numpy.random.default_rng([{record.stream[0]}, "
                                 f"{record.stream[1]}])"),
        f"excitation: {recipe.excitation.describe(recipe.sample_rate_Hz)}",
    ]
    if not hide_truth:
        header.append(f"truth: {recipe.truth.describe()}")
    lines = [f"# {line}" for line in header] + [header_line(IDENTIFICATION_COLUMNS)]
    digits = time_digits(recipe.sample_rate_Hz)
    lines += [f"{t:.{digits}f},{i:.4f},{a:.6f}" for t, i, a in
              zip(record.time_s, record.current_cmd_A, record.motor_angle_rad)]
    return "\n".join(lines) + "\n"


def _entry(value: float, source: str) -> str:
    return f'{{ value = {value!r}, source = "{source}" }}'


def synthetic_rig_toml(recipe: RigRecipe, records: tuple[Record, ...],
                  experiments: dict[str, str] | None = None, hide_truth: bool = False) -> str:
    """The ``rig.toml`` of a virtual rig's data folder, every value with its source; with
    ``hide_truth`` (a course rig) the rig id stands in for the command, and ``[rig] rig_id``
    names it.

    Parameters
    ----------
    recipe : RigRecipe
        The virtual rig's recipe.
    records : tuple of Record
        Its identification records (listed in ``[identification]``).
    experiments : dict of str to str or None, optional
        The experiment logs by scenario, listed in ``[experiments]``.
    hide_truth : bool, optional
        A course rig.

    Returns
    -------
    str
        The file's text.
    """
    truth = recipe.truth
    thesis = recipe.is_thesis_truth and not hide_truth
    made = (f"given with course rig {recipe.rig_id}" if hide_truth
            else f"virtual rig truth ({recipe.command()})")
    kt_source = ("motor datasheet, quoted in thesis section 3.3 (eq. 3.26)"
                 if truth.torque_constant_Nm_per_A == StageTruth().torque_constant_Nm_per_A
                 else made)
    spring_source = (REFERENCE_SPRING_SOURCE
                     if recipe.spring_constant_N_per_mm == REFERENCE_SPRING_N_PER_MM else made)
    estimation = [r.file_name for r in records if r.role == "estimation"]
    validation = [r.file_name for r in records if r.role == "validation"]
    name = ("Thesis reference rig" if thesis else f"Course rig {recipe.rig_id}" if hide_truth
            else f"Virtual rig, seed {recipe.seed}")
    lines = [
        "# Rig constants of the force excitation system (FES). Written by the fes virtual rig:",
        f"#   {recipe.provenance(hide_truth)}",
        "# Every value is { value = ..., source = \"...\" }: the number in the unit its key ends",
        "# with, and where it comes from. data/README.md documents each key; fes.data validates",
        "# this file. Nothing in fes writes into a data folder.",
        "",
        "[rig]",
        f'name = "{name}"',
        'description = "Constants of the thesis\'s test bench; the logs listed below are '
        'synthetic (virtual rig)."' if thesis else
        'description = "A virtual rig with its own truth; the logs listed below are synthetic."',
        "synthetic = true",
        *([f'rig_id = "{recipe.rig_id}"'] if hide_truth else []),
        "sample_rate_Hz = " + _entry(recipe.sample_rate_Hz, "thesis section 5.1: simulations and "
                                     "the real-time target run at 1000 Hz"
                                     if recipe.sample_rate_Hz == SAMPLE_RATE_HZ else made),
        "",
        "[force_part]",
        "torque_constant_Nm_per_A = " + _entry(truth.torque_constant_Nm_per_A, kt_source),
        "lead_mm = " + _entry(truth.lead_m * 1e3, "inferred, not printed in the thesis: the lead "
                              "at which the printed controller (eq. 4.29) gives the thesis's "
                              "margins, Figure 4.13 (book, appendix A.2)"
                              if truth.lead_m == StageTruth().lead_m else made),
        "spring_constant_N_per_mm = " + _entry(recipe.spring_constant_N_per_mm, spring_source),
        "current_limit_A = " + _entry(truth.current_limit_A, "virtual rig: peak current of the "
                                      "driver (not printed in the thesis)"),
        "travel_mm = " + _entry(truth.travel_m * 1e3, "virtual rig: stroke of the ball-screw "
                                "module (not printed in the thesis)"),
        *([
            "nominal_process_gain_rad_per_A_s = " + _entry(
                750.0, "thesis eq. 3.24: the thesis's identified model, on which its printed "
                       "controller is checked"),
            "nominal_process_time_constant_s = " + _entry(0.054, "thesis eq. 3.24"),
        ] if thesis else []),
        "",
        "[position_part]",
        "process_gain_rad_per_A_s = " + _entry(375.0, "thesis eq. 4.43 (its identification is "
                                               "not part of the thesis)"),
        "process_time_constant_s = " + _entry(0.76, "thesis eq. 4.43"),
        "lead_mm = " + _entry(4.0, "thesis Table 3.1"),
        "max_speed_mm_per_s = " + _entry(70.0, "thesis Table 3.1 and section 3.1.2"),
        "stroke_mm = " + _entry(40.0, "thesis Table 3.1"),
        "",
        "[uncertainty]",
        "torque_constant_pct = " + _entry(5.0, "thesis section 4.7.3: datasheet and tests"),
        "damping_pct = " + _entry(15.0, "thesis section 4.7.3: spread of identification results"),
        "spring_constant_pct = " + _entry(5.0, "thesis section 4.7.3: tests of the spring"),
        "",
        "# The design choices: the thesis's, each with its source. Change one to make it this",
        "# rig's; a key left out means the thesis's choice (data/README.md, [design]).",
        *choices.toml_lines(choices.thesis_choices()),
        "",
        "# Logs by role; file names are relative to this folder.",
        "[identification]",
        "estimation = [" + ", ".join(f'"{name}"' for name in estimation) + "]",
        "validation = [" + ", ".join(f'"{name}"' for name in validation) + "]",
        "",
        "[experiments]",
        *[f'{scenario} = "{name}"' for scenario, name in (experiments or {}).items()],
    ]
    return "\n".join(lines) + "\n"


def recipe_with(seed: int, **changes: float) -> RigRecipe:
    """A recipe with the command line's changes to the truth and the excitation applied.

    Keys: ``kp``, ``tp``, ``kt``, ``friction``, ``spring``, ``lead`` (mm), ``rate`` (Hz),
    ``level``, ``duration``; ``None`` values are ignored.

    Parameters
    ----------
    seed : int
        The rig's seed.
    **changes : float
        The changes, by the keys above.

    Returns
    -------
    RigRecipe
        The thesis's truth and excitation with the changes.

    Raises
    ------
    KeyError
        For a key not listed above.
    """
    truth_fields = {"kp": "process_gain_rad_per_A_s", "tp": "process_time_constant_s",
                    "kt": "torque_constant_Nm_per_A", "friction": "coulomb_friction_Nm"}
    excitation_fields = {"level": "level_A", "duration": "duration_s"}
    truth = StageTruth()
    excitation = Excitation()
    spring = REFERENCE_SPRING_N_PER_MM
    rate = SAMPLE_RATE_HZ
    for key, value in changes.items():
        if value is None:
            continue
        if key == "lead":
            truth = dataclasses.replace(truth, lead_m=float(value) * 1e-3)
        elif key == "rate":
            rate = float(value)
        elif key in truth_fields:
            truth = dataclasses.replace(truth, **{truth_fields[key]: float(value)})
        elif key in excitation_fields:
            excitation = dataclasses.replace(excitation, **{excitation_fields[key]: float(value)})
        elif key == "spring":
            spring = float(value)
        else:
            raise KeyError(key)
    return RigRecipe(seed=seed, truth=truth, excitation=excitation,
                     spring_constant_N_per_mm=spring, sample_rate_Hz=rate)


# --- experiments on the coupled rig (section 5.2) ------------------------------------------------

@dataclass(frozen=True)
class CoupledTruth:
    """Imperfections of the coupled bench for the experiments of section 5.2.

    On top of the linear rig of :mod:`fes.simulate`: Coulomb friction on both motors, current
    drivers of finite bandwidth with current limits, one sample of delay between the controller
    and the drivers (the computed command is written out at the next sample), load-cell noise, and
    the position encoder's counts.
    """

    force_friction_Nm: float = 0.01
    position_friction_Nm: float = 0.02
    driver_bandwidth_Hz: float = 1000.0
    force_current_limit_A: float = 3.0
    position_current_limit_A: float = 5.0
    delay_samples: int = 1
    encoder_counts_per_rev: int = 4096


def coupled_experiment(rig_model, force_controller, position_controller, force_ref_N: np.ndarray,
                       position_ref_m: np.ndarray, sample_time_s: float, truth: CoupledTruth,
                       noise_std_N: float, rng: np.random.Generator,
                       feedforward_gain: float = 0.0,
                       feedforward_filter=None) -> dict[str, np.ndarray]:
    """One experiment on the nonlinear coupled rig, logged as the data contract's columns.

    ``rig_model`` is a one-sample :class:`fes.plant.CoupledPlant`; the controllers are
    :class:`fes.simulate.DiscreteController`, and so is ``feedforward_filter`` (Fs of eq. 4.44,
    in place of the constant ``feedforward_gain``). The plant is integrated at ``SUBSTEPS`` per
    sample (semi-implicit Euler with friction that sticks at standstill).

    Parameters
    ----------
    rig_model : CoupledPlant
        The coupled plant, one sample.
    force_controller, position_controller : DiscreteController
        The two loops' discrete controllers.
    force_ref_N, position_ref_m : numpy.ndarray
        The references at each sample.
    sample_time_s : float
        The sample time.
    truth : CoupledTruth
        The bench's imperfections.
    noise_std_N : float
        The load cell's noise.
    rng : numpy.random.Generator
        The random stream.
    feedforward_gain : float, optional
        The constant feedforward of eq. (4.45).
    feedforward_filter : DiscreteController or None, optional
        The feedforward filter of eq. (4.44).

    Returns
    -------
    dict of str to numpy.ndarray
        The experiment log's columns but ``time_s`` and the references.
    """
    kt = float(rig_model.torque_constant_Nm_per_A[0])
    kt_p = rig_model.position_torque_constant_Nm_per_A
    j, b = float(rig_model.inertia_kg_m2[0]), float(rig_model.damping_N_m_s[0])
    k = float(rig_model.spring_constant_N_per_m[0])
    j_p, b_p = rig_model.position_inertia_kg_m2, rig_model.position_damping_N_m_s
    c_f, c_p = rig_model.lead_m / TWO_PI, rig_model.position_lead_m / TWO_PI
    h = sample_time_s / SUBSTEPS
    decay = math.exp(-h * TWO_PI * truth.driver_bandwidth_Hz)
    quantum = TWO_PI / truth.encoder_counts_per_rev
    steps = force_ref_N.size
    state = np.zeros(4)
    currents = np.zeros(2)
    pending = [np.zeros(2)] * truth.delay_samples
    xf = np.zeros(force_controller.order)
    xp = np.zeros(position_controller.order)
    xff = np.zeros(0 if feedforward_filter is None else feedforward_filter.order)
    log = {name: np.empty(steps) for name in ("force_N", "current_cmd_A", "position_mm",
                                              "position_current_cmd_A")}
    noise = noise_std_N * rng.standard_normal(steps)
    angle_ref = position_ref_m / c_p

    def friction(speed: float, drive: float, limit: float) -> float:
        if speed != 0.0:
            return math.copysign(limit, speed)
        return max(-limit, min(limit, drive))

    for t in range(steps):
        force = k * (c_f * state[0] - c_p * state[2])
        measured = force + noise[t]
        angle_measured = round(state[2] / quantum) * quantum
        error_f = force_ref_N[t] - measured
        error_p = angle_ref[t] - angle_measured
        command_p = float(np.clip(xp @ position_controller.C + position_controller.D * error_p,
                                  -truth.position_current_limit_A, truth.position_current_limit_A))
        command_f = xf @ force_controller.C + force_controller.D * error_f \
            + feedforward_gain * command_p
        if feedforward_filter is not None:
            command_f += xff @ feedforward_filter.C + feedforward_filter.D * command_p
            xff = feedforward_filter.A @ xff + feedforward_filter.B * command_p
        command_f = float(np.clip(command_f, -truth.force_current_limit_A,
                                  truth.force_current_limit_A))
        log["force_N"][t] = measured
        log["current_cmd_A"][t] = command_f
        log["position_mm"][t] = 1e3 * c_p * angle_measured
        log["position_current_cmd_A"][t] = command_p
        xf = force_controller.A @ xf + force_controller.B * error_f
        xp = position_controller.A @ xp + position_controller.B * error_p
        pending.append(np.array([command_f, command_p]))
        applied = pending.pop(0)
        for _ in range(SUBSTEPS):
            currents = decay * currents + (1.0 - decay) * applied
            spring = k * (c_f * state[0] - c_p * state[2])
            drive_f = kt * currents[0] - c_f * spring
            drive_p = kt_p * currents[1] + c_p * spring
            for index, drive, inertia, damping, limit in (
                    (1, drive_f, j, b, truth.force_friction_Nm),
                    (3, drive_p, j_p, b_p, truth.position_friction_Nm)):
                speed = state[index]
                if speed == 0.0 and abs(drive) <= limit:
                    continue
                new = speed + h * (drive - damping * speed - friction(speed, drive, limit)) / inertia
                state[index] = 0.0 if speed != 0.0 and new * speed < 0.0 else new
            state[0] += h * state[1]
            state[2] += h * state[3]
    return log
