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
    """The controller zero with positive imaginary part and the smallest damping ratio.

    Parameters
    ----------
    controller : control.LTI
        The controller whose zeros are searched (converted to state space).

    Returns
    -------
    complex
        The zero in the upper half plane with the smallest damping ratio -Re(z) / |z|.

    Raises
    ------
    ValueError
        If the controller has no zero with positive imaginary part.
    """
    zeros = np.asarray(control.ss(controller).zeros(), dtype=complex)
    upper = zeros[zeros.imag > 0]
    if upper.size == 0:
        raise ValueError("the controller has no complex zero pair")
    damping = -upper.real / np.abs(upper)
    return complex(upper[np.argmin(damping)])


def stiffness_product_N_m(zero: complex, inertia_kg_m2: float) -> float:
    """k l^2 from a cancelled resonance: omega_n^2 = |zero|^2 = k l^2 / (4 pi^2 J).

    Parameters
    ----------
    zero : complex
        The controller zero that cancels the plant's resonant pole (rad/s), as from
        :func:`lightly_damped_zero`.
    inertia_kg_m2 : float
        The plant's inertia J (kg m^2).

    Returns
    -------
    float
        The stiffness product k l^2 (N m), |zero|^2 4 pi^2 J.
    """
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
    """P(j omega) of eq. (3.15) for several leads at fixed k l^2, shape (leads, frequencies).

    Parameters
    ----------
    omega_rad_s : ArrayLike
        Frequencies (rad/s).
    torque_constant_Nm_per_A : float
        The motor's torque constant kt (N m/A).
    inertia_kg_m2 : float
        The inertia J (kg m^2).
    damping_N_m_s : float
        The damping B (N m s).
    stiffness_product : float
        The product k l^2 (N m), held fixed across the leads.
    leads_m : ArrayLike
        The leads l (m); each gives the spring k = (k l^2) / l^2.

    Returns
    -------
    numpy.ndarray
        Complex responses P(j omega), one row per lead and one column per frequency.
    """
    omega = np.asarray(omega_rad_s, dtype=float)[None, :]
    leads = np.asarray(leads_m, dtype=float)[:, None]
    spring = stiffness_product / leads**2
    numerator = torque_constant_Nm_per_A * spring * leads / TWO_PI
    denominator = (-inertia_kg_m2 * omega**2 + 1j * damping_N_m_s * omega
                   + stiffness_product / TWO_PI**2)
    return numerator / denominator


def lead_scan(controller: control.LTI, torque_constant_Nm_per_A: float, inertia_kg_m2: float,
              damping_N_m_s: float, stiffness_product: float, leads_m: ArrayLike,
              omega_rad_s: ArrayLike, controller_response: np.ndarray | None = None
              ) -> LeadScan:
    """Gain and phase margins of L = P K for each lead (appendix A.2); ``controller_response``,
    K(j omega) on ``omega_rad_s``, is computed when not given.

    Parameters
    ----------
    controller : control.LTI
        The controller K (SISO).
    torque_constant_Nm_per_A : float
        The motor's torque constant kt (N m/A).
    inertia_kg_m2 : float
        The inertia J (kg m^2).
    damping_N_m_s : float
        The damping B (N m s).
    stiffness_product : float
        The product k l^2 (N m), fixed across the leads.
    leads_m : ArrayLike
        The leads l (m) to scan.
    omega_rad_s : ArrayLike
        The frequency grid (rad/s) on which the margins are read.
    controller_response : numpy.ndarray or None, optional
        K(j omega) on ``omega_rad_s``; computed from ``controller`` when None.

    Returns
    -------
    LeadScan
        The leads, their springs (N/m) and the gain (dB) and phase (deg) margins of P K at each.
    """
    leads = np.asarray(leads_m, dtype=float)
    omega = np.asarray(omega_rad_s, dtype=float)
    if controller_response is None:
        controller_response = freq.siso_response(controller, omega)
    responses = plant_responses(omega, torque_constant_Nm_per_A, inertia_kg_m2, damping_N_m_s,
                                stiffness_product, leads) * controller_response[None, :]
    margins = [loop.stability_margins(omega, response) for response in responses]
    return LeadScan(leads, stiffness_product / leads**2,
                    np.array([m.gain_margin_dB for m in margins]),
                    np.array([m.phase_margin_deg for m in margins]))


def pole_match(reference: ArrayLike, candidate: ArrayLike) -> np.ndarray:
    """Relative distance of each reference pole to the nearest candidate pole.

    Parameters
    ----------
    reference : ArrayLike
        The reference poles (complex).
    candidate : ArrayLike
        The candidate poles (complex).

    Returns
    -------
    numpy.ndarray
        For each reference pole p, min |p - q| over the candidate poles q, divided by |p|.
    """
    reference = np.asarray(reference, dtype=complex)
    candidate = np.asarray(candidate, dtype=complex)
    distance = np.abs(reference[:, None] - candidate[None, :]).min(axis=1)
    return distance / np.abs(reference)


def matching_gamma(controller: control.LTI, generalized: control.StateSpace,
                   bounds: tuple[float, float] = (0.7, 1.5)) -> tuple[float, float]:
    """The bound gamma whose central controller has poles closest to ``controller``'s.

    Minimises the largest relative distance between the poles of ``controller`` and those of the
    central controller at gamma (bounded scalar search). Returns gamma and that distance.

    Parameters
    ----------
    controller : control.LTI
        The controller whose poles are to be matched (the printed one).
    generalized : control.StateSpace
        The generalized plant from which the central controller is synthesised.
    bounds : tuple of float, optional
        The interval of gamma searched; below the optimum the search is sent upward by a
        finite penalty.

    Returns
    -------
    gamma : float
        The bound whose central controller matches best.
    distance : float
        The largest relative pole distance (:func:`pole_match`) at that gamma.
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

    Parameters
    ----------
    controller : control.LTI
        The controller K (SISO).
    torque_constant_Nm_per_A : float
        The motor's torque constant kt (N m/A).
    inertia_kg_m2 : float
        The inertia J (kg m^2).
    damping_N_m_s : float
        The damping B (N m s).
    stiffness_product : float
        The product k l^2 (N m), fixed across the leads.
    printed_margins : tuple of float
        The printed gain margin (dB) and phase margin (deg).
    half_units : tuple of float
        Half a unit of the last printed digit of each margin (dB, deg).
    leads_m : ArrayLike
        The lead grid (m) scanned; its ends must lie outside the interval.
    omega_rad_s : ArrayLike
        The frequency grid (rad/s) on which the margins are read.
    relative_resolution : float, optional
        The bracket, relative to the lead, at which the bisection of each end stops.

    Returns
    -------
    LeadInterval
        The smallest and largest consistent leads (m), with ``stiffness_product``,
        ``printed_margins`` and ``half_units``.

    Raises
    ------
    ValueError
        If no lead of the grid is consistent, the consistent leads are not one interval, or
        they reach an end of the grid.
    """
    leads = np.asarray(leads_m, dtype=float)
    omega = np.asarray(omega_rad_s, dtype=float)
    arguments = (torque_constant_Nm_per_A, inertia_kg_m2, damping_N_m_s, stiffness_product)
    response = freq.siso_response(controller, omega)

    def consistent(candidates: np.ndarray) -> np.ndarray:
        scan = lead_scan(controller, *arguments, candidates, omega, response)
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


# --- appendix A.2: every rounding the printed numbers allow --------------------------------------

@dataclass(frozen=True)
class PrintedNumber:
    """A number the thesis prints and the reconstruction reads, with the range its digits allow.

    ``value`` is the number as printed and ``half_unit`` half a unit of its last printed digit:
    the printed number stands for any value within ``value +/- half_unit``.
    """

    name: str
    value: float
    half_unit: float

    @property
    def relative_half_unit(self) -> float:
        """``half_unit`` over ``|value|``."""
        return self.half_unit / abs(self.value)


LINEARISATION_RESERVE = 0.2
"""The part of each printed margin's half unit that :func:`rounding_study`'s linear programme
leaves unused, for the error of its linearisation: the corner it picks then still leaves a lead
whose exact margins round to the printed ones, and the exact interval there uses the whole half
unit."""

PLANT_NUMBERS = ("kt", "Kp", "Tp1")
"""The printed numbers of the thesis's plant (eq. 3.24 and the datasheet's kt); B = kt / Kp and
J = Tp1 kt / Kp follow from them by eq. (3.26)."""


def printed_controller_numbers(text: str, significant_digits: int = 4
                               ) -> tuple[PrintedNumber, ...]:
    """The non-zero entries of the printed controller (eq. 4.29), each with its printed digits.

    The thesis prints the controller to four significant digits and drops trailing zeros (as
    MATLAB's short format does): "8" and "-1.5e+06" stand for 8.000 and -1.500e6, so every entry
    is read to its fourth significant digit, whatever digits the page shows.

    Parameters
    ----------
    text
        The JSON of ``fes/printed_controller.json`` (matrices ``A``, ``B``, ``C``, ``D``).
    significant_digits
        The significant digits each entry is printed to.

    Returns
    -------
    tuple of PrintedNumber
        One per non-zero entry, named ``A[i,j]`` and so on. A printed zero is structural (a zero
        of the realization, not a rounded number) and is left out.
    """
    import json
    import math

    matrices = json.loads(text)
    numbers = []
    for key in "ABCD":
        for i, row in enumerate(matrices[key]):
            for j, value in enumerate(row):
                if value != 0:
                    exponent = math.floor(math.log10(abs(value))) - (significant_digits - 1)
                    numbers.append(PrintedNumber(f"{key}[{i},{j}]", float(value),
                                                 0.5 * 10.0 ** exponent))
    return tuple(numbers)


def controller_from_numbers(template: control.StateSpace, values: dict[str, float]
                            ) -> control.StateSpace:
    """``template`` with the entries named in ``values`` (``A[i,j]``, ...) replaced.

    Parameters
    ----------
    template
        The printed controller.
    values
        Entry name to value; entries not named keep the template's.

    Returns
    -------
    control.StateSpace
        The controller with those entries.
    """
    matrices = {key: np.array(getattr(template, key), dtype=float) for key in "ABCD"}
    for name, value in values.items():
        key, index = name[0], name[2:-1].split(",")
        matrices[key][int(index[0]), int(index[1])] = value
    return control.ss(*(matrices[key] for key in "ABCD"))


def plant_from_numbers(kt: float, process_gain: float, time_constant: float
                       ) -> tuple[float, float, float]:
    """kt, J and B of the thesis's plant from its printed kt, Kp and Tp1 (eq. 3.26).

    Parameters
    ----------
    kt, process_gain, time_constant
        Torque constant (N m/A), Kp (rad/(A s)) and Tp1 (s).

    Returns
    -------
    tuple of float
        (kt in N m/A, J in kg m^2, B in N m s): B = kt / Kp, J = Tp1 B.
    """
    damping = kt / process_gain
    return kt, time_constant * damping, damping


@dataclass(frozen=True)
class RoundingCorner:
    """One choice of every printed number within its digits, and the lead interval it leaves.

    ``values`` holds the plant's ``kt``, ``Kp``, ``Tp1`` and the controller's entries by name;
    ``controller`` is the printed controller with those entries; ``interval`` the leads at which
    the printed controller, on that plant, gives margins that round to the printed ones.
    """

    values: dict
    controller: control.StateSpace
    interval: LeadInterval
    scale: float = 1.0
    """The fraction of the linear programme's step taken: 1 where the exact margins at its
    corner still leave a lead, less where the linearisation overshot and the corner was pulled
    in."""

    @property
    def plant(self) -> tuple[float, float, float]:
        """(kt, J, B) of this corner's plant (eq. 3.26)."""
        return plant_from_numbers(self.values["kt"], self.values["Kp"], self.values["Tp1"])


@dataclass(frozen=True)
class RoundingStudy:
    """The lead interval over every rounding of the printed numbers (appendix A.2).

    ``nominal`` is the interval at the numbers as printed. For each end, ``lower`` and ``upper``
    are the corners of the box of printed digits that move that end furthest out: found by a
    linear programme on the end's sensitivities to every number (each number within half a unit
    of its last digit, and B = kt / Kp and J = Tp1 B within the digits the thesis prints for
    them), then computed exactly. ``sensitivities`` holds, for ``lead_min`` and ``lead_max``,
    the change of that end (m) per relative change of each number, in the order of ``numbers``.
    """

    nominal: LeadInterval
    numbers: tuple[PrintedNumber, ...]
    sensitivities: dict
    lower: RoundingCorner
    upper: RoundingCorner

    @property
    def lead_min_m(self) -> float:
        """The smallest lead any rounding allows."""
        return min(self.lower.interval.lead_min_m, self.nominal.lead_min_m)

    @property
    def lead_max_m(self) -> float:
        """The largest lead any rounding allows."""
        return max(self.upper.interval.lead_max_m, self.nominal.lead_max_m)

    @property
    def stiffness_product_N_m(self) -> float:
        """k l^2 of the zero pair with every number as printed."""
        return self.nominal.stiffness_product_N_m

    @property
    def spring_min_N_per_m(self) -> float:
        """The spring at the largest lead: that corner's k l^2 over the lead squared."""
        return self.ends()["lead_max"][1]

    @property
    def spring_max_N_per_m(self) -> float:
        """The spring at the smallest lead."""
        return self.ends()["lead_min"][1]

    def ends(self) -> dict[str, tuple[float, float, RoundingCorner]]:
        """(lead m, spring N/m, corner) at each end, by name: ``lead_min`` and ``lead_max``; the
        spring is that corner's k l^2 over the lead squared."""
        low, high = self.lower.interval, self.upper.interval
        return {"lead_min": (low.lead_min_m, low.spring_max_N_per_m, self.lower),
                "lead_max": (high.lead_max_m, high.spring_min_N_per_m, self.upper)}


def rounding_study(controller: control.StateSpace, numbers: tuple[PrintedNumber, ...],
                   plant: dict[str, PrintedNumber], derived: dict[str, PrintedNumber],
                   printed_margins: tuple[float, float], half_units: tuple[float, float],
                   leads_m: ArrayLike, omega_rad_s: ArrayLike) -> RoundingStudy:
    """The lead interval over every rounding of the printed numbers (appendix A.2).

    Parameters
    ----------
    controller
        The printed controller (eq. 4.29), its entries as printed.
    numbers
        Its entries with their digits (:func:`printed_controller_numbers`).
    plant
        ``kt``, ``Kp`` and ``Tp1`` as printed, with their digits.
    derived
        ``B`` and ``J`` as the thesis prints them (eq. 3.26): B = kt / Kp and J = Tp1 B must
        round to these.
    printed_margins, half_units
        The printed gain (dB) and phase (deg) margins and half a unit of their last digits.
    leads_m, omega_rad_s
        The lead grid of the scan and the frequency grid of the margins.

    Returns
    -------
    RoundingStudy
        The nominal interval, the sensitivities and the two outermost corners.

    Raises
    ------
    ValueError
        If no rounding meets B's and J's digits, or no lead of the grid is consistent.

    Notes
    -----
    Each number moves relatively, ``x = x0 exp(d)``, so that the digits of B and J are linear
    constraints on ``d`` (log B = log kt - log Kp, log J = log Tp1 + log B). An end's
    sensitivity to a number comes from the active margin at that end: d(end)/d(d_i) =
    -(dm/dd_i) / (dm/dl), both by central differences of half a unit. The linear programme
    (scipy's HiGHS) gives the corner that moves the end furthest out, with
    :data:`LINEARISATION_RESERVE` of each margin's half unit left unused; the interval there is
    then computed exactly, so the linearisation chooses the corner but sets no number.
    """
    import scipy.optimize

    omega = np.asarray(omega_rad_s, dtype=float)
    template = {n.name: n.value for n in numbers}
    every = tuple(plant[name] for name in PLANT_NUMBERS) + tuple(numbers)

    nominal_zero = lightly_damped_zero(controller)
    # The resolvent (j omega I - A)^-1 once: a change of one entry of A, B or C changes the
    # response by a rank-one term (Sherman-Morrison for A), exactly, without a new solve.
    a, b, c, d = (np.asarray(getattr(controller, key), dtype=float) for key in "ABCD")
    resolvent = np.linalg.inv(1j * omega[:, None, None] * np.eye(a.shape[0]) - a)
    right = resolvent @ b[:, 0]          # (frequencies, states): (j omega I - A)^-1 B
    left = c[0] @ resolvent              # (frequencies, states): C (j omega I - A)^-1
    nominal_response = left @ b[:, 0] + d[0, 0]

    def one_entry_response(name: str, change: float) -> np.ndarray:
        key, (i, j) = name[0], (int(x) for x in name[2:-1].split(","))
        if key == "C":
            return nominal_response + change * right[:, j]
        if key == "B":
            return nominal_response + change * left[:, i]
        if key == "A":
            return nominal_response + change * left[:, i] * right[:, j] / (
                1.0 - change * resolvent[:, j, i])
        return nominal_response + change

    def margins_at(values: dict, lead: float, response: np.ndarray | None = None) -> np.ndarray:
        kt, inertia, damping = plant_from_numbers(values["kt"], values["Kp"], values["Tp1"])
        zero = nominal_zero
        if response is None:
            changed = [k for k in values if k not in PLANT_NUMBERS and values[k] != template[k]]
            candidate = controller_from_numbers(controller, {k: values[k] for k in changed})
            zero = lightly_damped_zero(candidate)
            response = (one_entry_response(changed[0], values[changed[0]] - template[changed[0]])
                        if len(changed) == 1 else freq.siso_response(candidate, omega))
        product = stiffness_product_N_m(zero, inertia)
        loop_response = plant_responses(omega, kt, inertia, damping, product,
                                        [lead])[0] * response
        found = loop.stability_margins(omega, loop_response)
        return np.array([found.gain_margin_dB, found.phase_margin_deg])

    def interval_at(values: dict) -> tuple[LeadInterval, control.StateSpace]:
        candidate = controller_from_numbers(controller, {
            k: v for k, v in values.items() if k not in PLANT_NUMBERS})
        kt, inertia, damping = plant_from_numbers(values["kt"], values["Kp"], values["Tp1"])
        product = stiffness_product_N_m(lightly_damped_zero(candidate), inertia)
        return consistent_lead_interval(candidate, kt, inertia, damping, product,
                                        printed_margins, half_units, leads_m, omega), candidate

    nominal_values = {**{name: plant[name].value for name in PLANT_NUMBERS}, **template}
    nominal, _ = interval_at(nominal_values)
    printed = np.asarray(printed_margins, dtype=float)
    half = np.asarray(half_units, dtype=float)
    bounds = [(None, None)] + [(-n.relative_half_unit, n.relative_half_unit) for n in every]
    # Digits of B = kt / Kp and J = Tp1 kt / Kp, as linear constraints on the log changes.
    b_row = np.zeros(len(every) + 1)
    b_row[1], b_row[2] = 1.0, -1.0
    j_row = b_row.copy()
    j_row[3] = 1.0
    kt0, j0, b0 = plant_from_numbers(*(plant[name].value for name in PLANT_NUMBERS))
    fixed_rows, fixed_limits = [], []
    for row, value, number in ((b_row, b0, derived["B"]), (j_row, j0, derived["J"])):
        fixed_rows += [row, -row]
        fixed_limits += [np.log((number.value + number.half_unit) / value),
                         -np.log((number.value - number.half_unit) / value)]

    sensitivities = {}
    corners = {}
    for end_name, lead, direction in (("lead_min", nominal.lead_min_m, 1.0),
                                      ("lead_max", nominal.lead_max_m, -1.0)):
        here = margins_at(nominal_values, lead, nominal_response)
        step = 1e-6 * lead
        slope_lead = (margins_at(nominal_values, lead + step, nominal_response)
                      - margins_at(nominal_values, lead - step, nominal_response)) / (2 * step)
        gradient = []
        for number in every:
            delta = number.relative_half_unit
            moved = []
            for sign in (1.0, -1.0):
                values = dict(nominal_values)
                values[number.name] = number.value * np.exp(sign * delta)
                response = nominal_response if number.name in PLANT_NUMBERS else None
                moved.append(margins_at(values, lead, response))
            gradient.append((moved[0] - moved[1]) / (2 * delta))
        gradient = np.array(gradient).T          # (2 margins, numbers)
        sensitivities[end_name] = gradient
        # Both margins within their digits, linearised at this end: the lead moved by x[0] and
        # each number by x[1:] (relative); the programme moves the lead as far out as it can.
        margin_rows = np.hstack([slope_lead[:, None], gradient])
        rows = fixed_rows + list(margin_rows) + list(-margin_rows)
        # The programme keeps a part of each margin's half unit in reserve for the error of its
        # linearisation, so that the exact margins at its corner still leave a lead.
        usable = (1.0 - LINEARISATION_RESERVE) * half
        limits = fixed_limits + list(printed + usable - here) + list(here - printed + usable)
        objective = np.zeros(len(every) + 1)
        objective[0] = direction / lead
        found = scipy.optimize.linprog(objective, A_ub=np.array(rows), b_ub=np.array(limits),
                                       bounds=bounds, method="highs")
        if not found.success:
            raise ValueError(f"no rounding of the printed numbers meets B's and J's digits: "
                             f"{found.message}")
        # The linearisation chooses the corner; the interval there is computed exactly. Where
        # the exact margins leave no lead (the linearisation overshot), the corner is pulled in.
        for scale in (1.0, 0.9, 0.75, 0.5, 0.25, 0.0):
            values = {n.name: n.value * float(np.exp(scale * d))
                      for n, d in zip(every, found.x[1:])}
            try:
                interval, candidate = interval_at(values)
            except ValueError:
                continue
            corners[end_name] = RoundingCorner(values, candidate, interval, scale)
            break

    return RoundingStudy(nominal, tuple(every), sensitivities, corners["lead_min"],
                         corners["lead_max"])
