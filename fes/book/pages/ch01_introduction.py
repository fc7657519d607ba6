"""What ``book/ch01_introduction.ipynb`` computes: the rig's requirements and specifications.

The page reads the requirements of thesis section 3.1.2 from the claims registry, the position
part's specification of thesis Table 3.1 and every constant from ``rig.toml``, and sorts the
survey of thesis section 1.2 by how each design rejects the surplus force. Its hidden check is
:func:`check_requirements`.

The exercises' answers (the motor speed, the stretch, the holding current) stay in the notebook.

:func:`fes.book.notebook.glue_all` (imported here, as by every page module) glues a dict of
values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import pandas as pd

from fes.book.notebook import Checks, glue_all  # noqa: F401 (the notebook calls page.glue_all)
from fes.folder.data import DataFolder
from fes.folder.params import RigConstants, describe_constants
from fes.ledger import claims

REQUIREMENT_PREFIX = "req."
"""The ids of the registry's requirements of thesis section 3.1.2 start with this."""

REQUIREMENT_COUNT = 4
"""Thesis section 3.1.2 states four numeric requirements (a fifth, an adjustable force command,
has no number)."""

BOUND_RELATIONS = frozenset({"<=", ">="})
"""A requirement is a bound: at least or at most, never an equality."""



def requirement_claims() -> tuple[claims.Claim, ...]:
    """The registry's requirements of thesis section 3.1.2, in the registry's order.

    Returns
    -------
    tuple of Claim
        Every claim whose id starts with :data:`REQUIREMENT_PREFIX`.
    """
    return tuple(claim for claim in claims.CLAIMS if claim.id.startswith(REQUIREMENT_PREFIX))


def requirements_table(requirements: Sequence[claims.Claim]) -> pd.DataFrame:
    """The requirements as the page shows them: what, the bound, where the thesis states it.

    Parameters
    ----------
    requirements : Sequence[Claim]
        The requirement claims (:func:`requirement_claims`).

    Returns
    -------
    pandas.DataFrame
        Columns ``requirement``, ``bound`` ("at least 1000 N"), ``where`` and ``claim id``.
    """
    return pd.DataFrame({
        "requirement": [claim.quantity for claim in requirements],
        "bound": [f"{'at least' if claim.relation == '>=' else 'at most'} {claim.printed} "
                  f"{claim.unit}" for claim in requirements],
        "where": [claim.where for claim in requirements],
        "claim id": [claim.id for claim in requirements],
    })


def table_3_1(constants: RigConstants) -> pd.DataFrame:
    """The position part's specification (thesis Table 3.1) as ``rig.toml`` states it.

    Parameters
    ----------
    constants : RigConstants
        The rig constants.

    Returns
    -------
    pandas.DataFrame
        Columns ``specification``, ``value`` and ``unit`` (mm/s and mm).
    """
    return pd.DataFrame({
        "specification": ["largest speed", "lead of the tested screw", "stroke"],
        "value": [constants.position_max_speed_m_per_s * 1e3, constants.position_lead_m * 1e3,
                  constants.position_stroke_m * 1e3],
        "unit": ["mm/s", "mm", "mm"],
    })


@dataclass(frozen=True)
class PositionSpeed:
    """How fast the tested screw's motor turns at the largest speed of thesis Table 3.1, beside
    the limit that section 5.1 puts on the position command."""

    max_speed_rpm: float
    """The largest speed over the tested screw's lead, in rpm."""
    speed_limit_rpm: float
    """The position command's speed limit of ``[design]``, in rpm."""

    @property
    def above_limit(self) -> bool:
        """Whether the largest speed needs more than the command's limit."""
        return self.max_speed_rpm > self.speed_limit_rpm

    def sentence(self) -> str:
        """The sentence that follows the speed in the prose.

        Returns
        -------
        str
            Above the limit: how section 5.1 handles it; else that it is within the limit.
        """
        if self.above_limit:
            return (f"That is above the {self.speed_limit_rpm:.0f} rpm to which the position "
                    "command is limited in the simulations of section 5.1: under that limit the "
                    "screw cannot reach the largest speed of the table, so the requirement test "
                    "of section 5.1 that needs it, the force held at full speed, lifts the limit "
                    "for its own run, and says so.")
        return (f"That is within the {self.speed_limit_rpm:.0f} rpm to which the position command "
                "is limited in the simulations of section 5.1.")

    def glued(self) -> dict[str, object]:
        """The values the prose glues.

        Returns
        -------
        dict
            ``max_speed_rpm``, ``speed_limit_rpm`` and ``speed_sentence``.
        """
        return {"max_speed_rpm": self.max_speed_rpm, "speed_limit_rpm": self.speed_limit_rpm,
                "speed_sentence": self.sentence()}


def position_speed(rig: DataFolder) -> PositionSpeed:
    """The tested screw's motor speed at the largest speed of thesis Table 3.1: speed over
    lead, times 60 s/min.

    Parameters
    ----------
    rig : DataFolder
        The data folder (its constants and design choices).

    Returns
    -------
    PositionSpeed
        That speed and the command's limit, both in rpm.
    """
    c = rig.constants
    return PositionSpeed(
        max_speed_rpm=float(c.position_max_speed_m_per_s / c.position_lead_m * 60.0),
        speed_limit_rpm=float(rig.design.position_speed_limit_rad_per_s.value * 60.0 / (2.0 * math.pi)))


def constants_table(constants: RigConstants) -> pd.DataFrame:
    """Every ``rig.toml`` constant with its value, description and source.

    Parameters
    ----------
    constants : RigConstants
        The rig constants.

    Returns
    -------
    pandas.DataFrame
        :func:`fes.folder.params.describe_constants`, indexed by key.
    """
    return pd.DataFrame(describe_constants(constants)).set_index("key")


LITERATURE = (
    ("[1], [2]", "series elastic actuators", "spring between actuator and load",
     "finer force resolution, force control becomes position control; less bandwidth"),
    ("[3]", "electro-hydraulic, rudder loading", "mu synthesis",
     "robust stability and performance analysed; beats a classical controller"),
    ("[4]", "electric, with and without a spring beam", "feedforward from invariance theory",
     "stability versus spring stiffness; better tracking with the spring"),
    ("[5]", "electric, flight simulator", "closed loop plus feedforward of rudder position",
     "lower steady-state error in simulation"),
    ("[6]", "BLDC motor, direct coupling", "adaptive fuzzy sliding mode",
     "friction estimated by fuzzy logic; Lyapunov stability"),
    ("[7]", "electro-hydraulic, hardware in the loop", "nonlinear adaptive robust",
     "Coulomb friction compensated; beats PID"),
    ("[8]", "electro-hydraulic", "PID plus velocity-synchronised feedforward",
     "uses the tested actuator's velocity and acceleration"),
    ("[9]", "electro-hydraulic", "velocity and force feedback",
     "robustness and noise sensitivity in frequency domain"),
    ("[10]", "hinge-moment simulator", "quantitative feedback theory",
     "linear model and its uncertainty"),
    ("[11]", "electric, rigid torque-sensor link", "adaptive control",
     "tested actuator treated as a disturbance torque"),
    ("[12]", "electric, steering gear", "H-infinity plus feedforward",
     "surplus torque analysed in frequency domain"),
    ("[13]", "electric motor loading", "active disturbance rejection",
     "compared with PID plus feedforward"),
    ("[14]", "electric, rigid link", "adaptive robust",
     "extra torque from speed and acceleration differences estimated"),
    ("[15]", "electric, aircraft actuators", "mixed-sensitivity H-infinity",
     "weights on S, T and the control signal; the approach of this thesis"),
    ("[16]", "electro-hydraulic", "PID with actuator-command compensation",
     "surplus torque suppressed with the actuator's command"),
    ("[17]", "hydraulic workbench", "robust loop shaping",
     "bandwidth chosen by robustness analysis"),
    ("[18], [19]", "hydraulic", "fuzzy PID",
     "no plant model needed; [19] also uses a spring and a load cell"),
    ("[20]", "electro-hydraulic, spring and torque sensor", "analysis",
     "actuator velocity is the main cause of surplus torque"),
    ("[21]", "electric, geared", "inverse dead-band compensation",
     "gear backlash modelled as a dead band"),
    ("[22]", "electro-hydraulic", "single-neuron PID",
     "redundant force compensated by learning gains"),
    ("[23]", "electro-hydraulic, spring and damper", "adaptive robust with a state observer",
     "unmeasured states estimated"),
)
"""The survey of thesis section 1.2 (its references [1]-[23]): reference, system, control
approach, what it shows."""


def literature_table() -> pd.DataFrame:
    """The survey of thesis section 1.2, sorted by how each design rejects the surplus force.

    Returns
    -------
    pandas.DataFrame
        :data:`LITERATURE`, indexed by the thesis's reference numbers.
    """
    return pd.DataFrame(list(LITERATURE), columns=["thesis ref.", "system", "control approach",
                                                   "what it shows"]).set_index("thesis ref.")


def check_requirements(check: Checks, requirements: Sequence[claims.Claim]) -> None:
    """The requirements shown are the registry's bounds of thesis section 3.1.2 (chapter 5
    tests them and checks their status).

    Parameters
    ----------
    check : Checks
        The cell's checks, to add to.
    requirements : Sequence[Claim]
        The requirement claims the page shows.
    """
    check.that(len(requirements) == REQUIREMENT_COUNT,
               f"the registry holds the {REQUIREMENT_COUNT} numeric requirements of thesis "
               "section 3.1.2")
    check.that({claim.relation for claim in requirements} == BOUND_RELATIONS,
               "the requirements are bounds, some at least and some at most")
