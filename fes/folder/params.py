"""Rig constants and the physical parameters of the two plants.

The constants of a rig live in ``rig.toml`` of its data folder (``data/README.md`` documents every
key). This module fixes the schema of that file, :data:`RIG_KEYS`, and the frozen dataclasses the
rest of ``fes`` works with. It does no input/output: :mod:`fes.data` reads and validates the file.

Everything here is in SI units; the rig file may speak in mm, N/mm or rpm, and each
:class:`KeySpec` says how to convert.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class KeySpec:
    """One key of ``rig.toml``: where it is, its unit, its allowed range, and its SI field.

    Parameters
    ----------
    section, key
        The TOML table and key, e.g. ``force_part`` and ``lead_mm``. The key ends with its unit.
    field
        Name of the :class:`RigConstants` field that receives the value in SI units.
    to_si
        Factor from the file's unit to SI (``1e-3`` for mm to m).
    low, high
        Allowed range in the file's unit; ``high`` is included, ``low`` only if ``zero_allowed``.
    required
        A required key missing from the file is an error.
    description
        What the constant is, for the documentation and error messages.
    """

    section: str
    key: str
    field: str
    to_si: float
    low: float
    high: float
    required: bool
    description: str
    zero_allowed: bool = False

    @property
    def where(self) -> str:
        """The key as written in the file: ``[section] key``."""
        return f"[{self.section}] {self.key}"

    def admits(self, value: float) -> bool:
        """Whether ``value`` (in the file's unit) lies in the allowed range.

        Parameters
        ----------
        value : float
            A value in the unit of ``rig.toml``.

        Returns
        -------
        bool
            True inside ``(low, high]`` (``[low, high]`` where zero is allowed).
        """
        above = value >= self.low if self.zero_allowed else value > self.low
        return above and value <= self.high

    @property
    def range_text(self) -> str:
        """The allowed range as text, for error messages."""
        bracket = "[" if self.zero_allowed else "("
        return f"{bracket}{self.low:g}, {self.high:g}]"


RIG_KEYS: tuple[KeySpec, ...] = (
    KeySpec("rig", "sample_rate_Hz", "sample_rate_Hz", 1.0, 1.0, 1e6, True,
            "sample rate of the real-time target and of every log"),
    KeySpec("force_part", "torque_constant_Nm_per_A", "torque_constant_Nm_per_A", 1.0, 0.0, 100.0,
            True, "torque constant kt of BLDC motor 2 (eq. 3.2)"),
    KeySpec("force_part", "lead_mm", "force_lead_m", 1e-3, 0.0, 100.0, True,
            "lead l of the force-excitation ball screw (eq. 3.4)"),
    KeySpec("force_part", "spring_constant_N_per_mm", "spring_constant_N_per_m", 1e3, 0.0, 1e6,
            True, "spring constant k of the series elastic element (eq. 3.8)"),
    KeySpec("force_part", "nominal_process_gain_rad_per_A_s", "nominal_process_gain_rad_per_A_s",
            1.0, 0.0, 1e6, False,
            "process gain Kp of the decoupled stage (eq. 3.23): the model used while no "
            "identification logs are present, and the plant on which the thesis's printed "
            "controller is checked"),
    KeySpec("force_part", "nominal_process_time_constant_s", "nominal_process_time_constant_s",
            1.0, 0.0, 100.0, False,
            "time constant Tp1 of the decoupled stage (eq. 3.23), with the nominal gain"),
    KeySpec("force_part", "current_limit_A", "force_current_limit_A", 1.0, 0.0, 1e3, False,
            "peak current of the force part's driver; identification flags commands beyond it"),
    KeySpec("force_part", "travel_mm", "force_travel_m", 1e-3, 0.0, 1e5, False,
            "travel of the force part's ball-screw stage"),
    KeySpec("position_part", "process_gain_rad_per_A_s", "position_process_gain_rad_per_A_s",
            1.0, 0.0, 1e6, True, "gain of the position part's plant P2 (eq. 4.43)"),
    KeySpec("position_part", "process_time_constant_s", "position_process_time_constant_s",
            1.0, 0.0, 100.0, True, "time constant of the position part's plant P2 (eq. 4.43)"),
    KeySpec("position_part", "lead_mm", "position_lead_m", 1e-3, 0.0, 100.0, True,
            "lead of the tested ball screw (Table 3.1)"),
    KeySpec("position_part", "max_speed_mm_per_s", "position_max_speed_m_per_s", 1e-3, 0.0, 1e4,
            True, "largest linear speed of the tested ball screw (Table 3.1)"),
    KeySpec("position_part", "stroke_mm", "position_stroke_m", 1e-3, 0.0, 1e4, True,
            "stroke of the tested ball screw (Table 3.1)"),
    KeySpec("uncertainty", "torque_constant_pct", "uncertainty_torque_constant", 1e-2, 0.0,
            100.0, True, "relative uncertainty of kt (section 4.7.3)", True),
    KeySpec("uncertainty", "damping_pct", "uncertainty_damping", 1e-2, 0.0, 100.0, True,
            "relative uncertainty of B (section 4.7.3)", True),
    KeySpec("uncertainty", "spring_constant_pct", "uncertainty_spring_constant", 1e-2, 0.0,
            100.0, True, "relative uncertainty of k (section 4.7.3)", True),
)
"""The schema of the rig constants in ``rig.toml``; ``data/README.md`` documents the same keys.
The design choices of its ``[design]`` table are :mod:`fes.choices`'s."""

MOVED_KEYS: dict[str, str] = {
    "[position_part] speed_limit_rpm": "[design] position_speed_limit_rpm",
    "[load_cell] noise_variance_N2": "[design] load_cell_noise_variance_N2",
}
"""Keys of earlier versions of the file that are design choices now, and where they went."""


@dataclass(frozen=True)
class RigConstants:
    """The constants of one rig, in SI units, as read from ``rig.toml``.

    ``sources`` maps each field name to the provenance string given in the file (thesis equation,
    datasheet, or reconstruction); :func:`fes.data.load` fills it.
    """

    name: str
    synthetic: bool
    sample_rate_Hz: float
    torque_constant_Nm_per_A: float
    force_lead_m: float
    spring_constant_N_per_m: float
    nominal_process_gain_rad_per_A_s: float | None
    nominal_process_time_constant_s: float | None
    force_current_limit_A: float | None
    force_travel_m: float | None
    position_process_gain_rad_per_A_s: float
    position_process_time_constant_s: float
    position_lead_m: float
    position_max_speed_m_per_s: float
    position_stroke_m: float
    uncertainty_torque_constant: float
    uncertainty_damping: float
    uncertainty_spring_constant: float
    sources: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    rig_id: str = ""
    """A course rig's identifier (``[rig] rig_id``, :mod:`fes.course`): names the rig whose truth
    a teacher keeps, without giving it away; empty for other folders."""
    assumed: frozenset[str] = frozenset()
    """The fields whose value ``rig.toml`` marks ``assumed = true``: a guess, not a measurement;
    the pages that use one say so."""

    @property
    def sample_time_s(self) -> float:
        """Sample period of the target computer and the logs."""
        return 1.0 / self.sample_rate_Hz


@dataclass(frozen=True)
class ForcePlantParameters:
    """Physical parameters of the force-excitation part (section 3.2).

    Attributes
    ----------
    torque_constant_Nm_per_A
        kt of eq. (3.2).
    inertia_kg_m2
        J, total inertia on the motor shaft (eq. 3.6).
    damping_N_m_s
        B, viscous damping on the motor shaft (eq. 3.3).
    spring_constant_N_per_m
        k of eq. (3.8).
    lead_m
        l, the lead of the force-excitation ball screw (eq. 3.4).
    """

    torque_constant_Nm_per_A: float
    inertia_kg_m2: float
    damping_N_m_s: float
    spring_constant_N_per_m: float
    lead_m: float

    @property
    def transmission_m_per_rad(self) -> float:
        """l / (2 pi): nut travel per radian of screw rotation (eq. 3.4)."""
        return self.lead_m / TWO_PI

    @property
    def torsional_stiffness_N_m_per_rad(self) -> float:
        """k l^2 / (4 pi^2): the spring seen as a torsional spring on the motor shaft (eq. 3.13)."""
        return self.spring_constant_N_per_m * self.transmission_m_per_rad**2

    @property
    def natural_frequency_rad_s(self) -> float:
        """Undamped natural frequency sqrt(k l^2 / (4 pi^2 J)) of the force plant (eq. 3.15)."""
        return math.sqrt(self.torsional_stiffness_N_m_per_rad / self.inertia_kg_m2)

    @property
    def damping_ratio(self) -> float:
        """zeta = B / (2 J omega_n), from the characteristic polynomial of eq. (3.15)."""
        return self.damping_N_m_s / (2.0 * self.inertia_kg_m2 * self.natural_frequency_rad_s)

    @property
    def dc_gain_N_per_A(self) -> float:
        """Static force per ampere, kt 2 pi / l: eq. (3.13) with the derivatives set to zero."""
        return self.torque_constant_Nm_per_A / self.transmission_m_per_rad

    @property
    def process_gain_rad_per_A_s(self) -> float:
        """Kp = kt / B of the decoupled stage (eq. 3.22)."""
        return self.torque_constant_Nm_per_A / self.damping_N_m_s

    @property
    def process_time_constant_s(self) -> float:
        """Tp1 = J / B of the decoupled stage (eq. 3.22)."""
        return self.inertia_kg_m2 / self.damping_N_m_s


def inertia_and_damping(torque_constant_Nm_per_A: float, process_gain_rad_per_A_s: float,
                        process_time_constant_s: float) -> tuple[float, float]:
    """J and B from the identified process model, inverting eq. (3.22) as in eq. (3.26).

    Parameters
    ----------
    torque_constant_Nm_per_A
        kt, from the motor datasheet.
    process_gain_rad_per_A_s
        Kp of eq. (3.23).
    process_time_constant_s
        Tp1 of eq. (3.23).

    Returns
    -------
    inertia_kg_m2, damping_N_m_s
        J = Tp1 kt / Kp and B = kt / Kp.

    Raises
    ------
    ValueError
        If the process gain or time constant is not positive.

    Examples
    --------
    >>> J, B = inertia_and_damping(1.1, 750.0, 0.054)
    >>> round(B, 7), round(J, 9)
    (0.0014667, 7.92e-05)
    """
    if process_gain_rad_per_A_s <= 0 or process_time_constant_s <= 0:
        raise ValueError("the process gain and time constant must be positive")
    damping = torque_constant_Nm_per_A / process_gain_rad_per_A_s
    return process_time_constant_s * damping, damping


def force_plant_parameters(constants: RigConstants, process_gain_rad_per_A_s: float,
                           process_time_constant_s: float) -> ForcePlantParameters:
    """The force plant's parameters from the rig constants and a process model (eq. 3.26).

    Parameters
    ----------
    constants : RigConstants
        The rig constants (kt, spring constant, lead).
    process_gain_rad_per_A_s : float
        Kp of eq. (3.23).
    process_time_constant_s : float
        Tp1 of eq. (3.23).

    Returns
    -------
    ForcePlantParameters
        kt, J, B, k and the lead, in SI units.

    Raises
    ------
    ValueError
        If the process gain or time constant is not positive (:func:`inertia_and_damping`).
    """
    inertia, damping = inertia_and_damping(constants.torque_constant_Nm_per_A,
                                           process_gain_rad_per_A_s, process_time_constant_s)
    return ForcePlantParameters(
        torque_constant_Nm_per_A=constants.torque_constant_Nm_per_A,
        inertia_kg_m2=inertia,
        damping_N_m_s=damping,
        spring_constant_N_per_m=constants.spring_constant_N_per_m,
        lead_m=constants.force_lead_m,
    )


def nominal_force_plant_parameters(constants: RigConstants) -> ForcePlantParameters:
    """The force plant from the nominal process model stated in ``rig.toml``.

    This is the model used while a data folder holds no identification logs; once it does, the
    identified Kp and Tp1 take its place.

    Parameters
    ----------
    constants : RigConstants
        The rig constants, with the nominal Kp and Tp1 of ``rig.toml``.

    Returns
    -------
    ForcePlantParameters
        The force plant of that process model (:func:`force_plant_parameters`).

    Raises
    ------
    ValueError
        If ``rig.toml`` gives no nominal process model.
    """
    if constants.nominal_process_gain_rad_per_A_s is None or (
            constants.nominal_process_time_constant_s is None):
        raise ValueError("rig.toml states no nominal process model of the force part")
    return force_plant_parameters(constants, constants.nominal_process_gain_rad_per_A_s,
                                  constants.nominal_process_time_constant_s)


def assumed_keys(constants: RigConstants) -> list[str]:
    """The ``rig.toml`` keys whose values are marked assumed, as ``[section] key``.

    Parameters
    ----------
    constants : RigConstants
        The rig constants.

    Returns
    -------
    list of str
        The keys in the order of :data:`RIG_KEYS`.
    """
    return [spec.where for spec in RIG_KEYS if spec.field in constants.assumed]


def describe_constants(constants: RigConstants) -> list[dict[str, object]]:
    """One row per ``rig.toml`` key: the value in the file's unit, what it is, and its source.

    Parameters
    ----------
    constants : RigConstants
        The rig constants.

    Returns
    -------
    list of dict
        ``key``, ``value`` (``None`` when not given), ``description``, ``source`` and ``assumed``
        for each key of :data:`RIG_KEYS`.
    """
    rows = []
    for spec in RIG_KEYS:
        value = getattr(constants, spec.field)
        rows.append({
            "key": spec.where,
            "value": None if value is None else value / spec.to_si,
            "description": spec.description,
            "source": constants.sources.get(spec.field, "") if value is not None else "not given",
            "assumed": spec.field in constants.assumed,
        })
    return rows
