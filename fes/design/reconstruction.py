"""Recovering what the thesis does not print: the spring constant and the lead (appendix A).

The printed controller of eq. (4.29) cancels the force plant's resonant poles with a zero
pair, so its zeros reveal the plant's natural frequency and, with the identified inertia, the
product k l^2 (eq. 3.15). With k l^2 fixed only the plant's static gain kt 2 pi / l is left free,
and the loop's margins with the printed controller pin down l. Both are inferences from printed
numbers, not statements of the thesis; appendix A of the book runs them step by step.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import ArrayLike

from fes.lti import freq, loop
from fes.folder.params import TWO_PI


def lightly_damped_zero(controller: control.LTI) -> complex:
    """The controller zero with positive imaginary part and the smallest damping ratio."""
    zeros = np.asarray(control.ss(controller).zeros(), dtype=complex)
    upper = zeros[zeros.imag > 0]
    if upper.size == 0:
        raise ValueError("the controller has no complex zero pair")
    damping = -upper.real / np.abs(upper)
    return complex(upper[np.argmin(damping)])


def stiffness_product_N_m(zero: complex, inertia_kg_m2: float) -> float:
    """k l^2 from a cancelled resonance: omega_n^2 = |zero|^2 = k l^2 / (4 pi^2 J)."""
    return float(abs(zero) ** 2 * TWO_PI**2 * inertia_kg_m2)


@dataclass(frozen=True)
class LeadScan:
    """Margins of the printed controller on plants of the same k l^2 and different leads."""

    leads_m: np.ndarray
    spring_constants_N_per_m: np.ndarray
    gain_margins_dB: np.ndarray
    phase_margins_deg: np.ndarray


def plant_responses(omega_rad_s: ArrayLike, torque_constant_Nm_per_A: float,
                    inertia_kg_m2: float, damping_N_m_s: float, stiffness_product: float,
                    leads_m: ArrayLike) -> np.ndarray:
    """P(j omega) of eq. (3.15) for several leads at fixed k l^2, shape (leads, frequencies)."""
    omega = np.asarray(omega_rad_s, dtype=float)[None, :]
    leads = np.asarray(leads_m, dtype=float)[:, None]
    spring = stiffness_product / leads**2
    numerator = torque_constant_Nm_per_A * spring * leads / TWO_PI
    denominator = (-inertia_kg_m2 * omega**2 + 1j * damping_N_m_s * omega
                   + stiffness_product / TWO_PI**2)
    return numerator / denominator


def lead_scan(controller: control.LTI, torque_constant_Nm_per_A: float, inertia_kg_m2: float,
              damping_N_m_s: float, stiffness_product: float, leads_m: ArrayLike,
              omega_rad_s: ArrayLike) -> LeadScan:
    """Gain and phase margins of L = P K for each lead (appendix A.2)."""
    leads = np.asarray(leads_m, dtype=float)
    omega = np.asarray(omega_rad_s, dtype=float)
    controller_response = freq.siso_response(controller, omega)
    responses = plant_responses(omega, torque_constant_Nm_per_A, inertia_kg_m2, damping_N_m_s,
                                stiffness_product, leads) * controller_response[None, :]
    margins = [loop.stability_margins(omega, response) for response in responses]
    return LeadScan(leads, stiffness_product / leads**2,
                    np.array([m.gain_margin_dB for m in margins]),
                    np.array([m.phase_margin_deg for m in margins]))


def pole_match(reference: ArrayLike, candidate: ArrayLike) -> np.ndarray:
    """Relative distance of each reference pole to the nearest candidate pole."""
    reference = np.asarray(reference, dtype=complex)
    candidate = np.asarray(candidate, dtype=complex)
    distance = np.abs(reference[:, None] - candidate[None, :]).min(axis=1)
    return distance / np.abs(reference)


def matching_gamma(controller: control.LTI, generalized: control.StateSpace,
                   bounds: tuple[float, float] = (0.7, 1.5)) -> tuple[float, float]:
    """The bound gamma whose central controller has poles closest to ``controller``'s.

    Minimises the largest relative distance between the poles of ``controller`` and those of the
    central controller at gamma (bounded scalar search). Returns gamma and that distance.
    """
    import scipy.optimize

    from fes.design.synthesis import central_controller

    target = np.asarray(control.ss(controller).poles())

    def mismatch(gamma: float) -> float:
        try:
            candidate = central_controller(generalized, gamma)
        except ValueError:
            # Below the optimum: a finite penalty that falls with gamma keeps the search's
            # arithmetic finite and sends it upward.
            return 1e3 + bounds[1] - gamma
        return float(np.max(pole_match(target, candidate.poles())))

    result = scipy.optimize.minimize_scalar(mismatch, bounds=bounds, method="bounded",
                                            options={"xatol": 1e-7})
    return float(result.x), float(result.fun)


@dataclass(frozen=True)
class LeadInterval:
    """The leads (and springs) that the printed digits leave open (appendix A.2).

    At the ``stiffness_product`` k l^2 of the cancelled zero pair, every lead in
    [``lead_min_m``, ``lead_max_m``] gives the printed controller margins that round to the
    thesis's printed ones; the spring is k = (k l^2) / l^2, so the largest lead has the softest
    spring. ``printed_margins`` are the thesis's (gain margin dB, phase margin deg) and
    ``half_units`` the half unit of their last printed digit.
    """

    stiffness_product_N_m: float
    lead_min_m: float
    lead_max_m: float
    printed_margins: tuple[float, float]
    half_units: tuple[float, float]

    @property
    def spring_min_N_per_m(self) -> float:
        return self.stiffness_product_N_m / self.lead_max_m**2

    @property
    def spring_max_N_per_m(self) -> float:
        return self.stiffness_product_N_m / self.lead_min_m**2

    def ends(self) -> dict[str, tuple[float, float]]:
        """(lead m, spring N/m) at each end, by name: ``lead_min`` and ``lead_max``."""
        return {"lead_min": (self.lead_min_m, self.spring_max_N_per_m),
                "lead_max": (self.lead_max_m, self.spring_min_N_per_m)}


def consistent_lead_interval(controller: control.LTI, torque_constant_Nm_per_A: float,
                             inertia_kg_m2: float, damping_N_m_s: float,
                             stiffness_product: float, printed_margins: tuple[float, float],
                             half_units: tuple[float, float], leads_m: ArrayLike,
                             omega_rad_s: ArrayLike, relative_resolution: float = 1e-12
                             ) -> LeadInterval:
    """The interval of leads on ``leads_m`` whose margins round to ``printed_margins``.

    Both margins must lie within their half unit of the printed values. The scan finds the
    consistent grid points, then each end is refined by bisection between the last consistent
    and the first inconsistent lead until the bracket is ``relative_resolution`` of the lead:
    a comparison that another processor's last bits flip then moves an end by no more than that,
    not by a grid step's fraction (``fes.pins``, ``direct``).

    Raises
    ------
    ValueError
        If no lead of the grid is consistent, or the consistent leads are not one interval.
    """
    leads = np.asarray(leads_m, dtype=float)
    omega = np.asarray(omega_rad_s, dtype=float)
    arguments = (torque_constant_Nm_per_A, inertia_kg_m2, damping_N_m_s, stiffness_product)

    def consistent(candidates: np.ndarray) -> np.ndarray:
        scan = lead_scan(controller, *arguments, candidates, omega)
        return ((np.abs(scan.gain_margins_dB - printed_margins[0]) <= half_units[0])
                & (np.abs(scan.phase_margins_deg - printed_margins[1]) <= half_units[1]))

    inside = np.flatnonzero(consistent(leads))
    if inside.size == 0:
        raise ValueError("no lead of the grid gives margins that round to the printed ones")
    if inside[-1] - inside[0] + 1 != inside.size:
        raise ValueError("the consistent leads do not form one interval")
    if inside[0] == 0 or inside[-1] == leads.size - 1:
        raise ValueError("the consistent leads reach the end of the grid: widen it")

    def edge(good: float, bad: float) -> float:
        while abs(bad - good) > relative_resolution * abs(good):
            middle = 0.5 * (good + bad)
            if consistent(np.array([middle]))[0]:
                good = middle
            else:
                bad = middle
        return good

    low = edge(leads[inside[0]], leads[inside[0] - 1])
    high = edge(leads[inside[-1]], leads[inside[-1] + 1])
    return LeadInterval(float(stiffness_product), float(low), float(high),
                        (float(printed_margins[0]), float(printed_margins[1])),
                        (float(half_units[0]), float(half_units[1])))
