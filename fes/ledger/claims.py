"""The claims registry: every number the thesis states, beside the one this companion computes.

Each :class:`Claim` says where the thesis states a number, what it is, its printed value, the
tolerance that the printed precision implies, which computed value (a dotted key of
:func:`fes.pipeline.compute_values`) is ours, and the status we expect:

``reproduced``
    ours agrees within the tolerance (for a bound: satisfies it);
``differs``
    ours does not, and ``note`` says why;
``consistent``
    ours does not, but the thesis value, read to its printed precision (the range a printed
    number stands for), meets the interval that the reconstruction leaves open: the claim's value
    over the lead interval that the printed digits of the margins allow (appendix A.2; computed
    at both ends, keys ``<value>@lead_min`` and ``<value>@lead_max``). Our data cannot tell such
    a claim from a reproduction, nor confirm it;
``pending``
    the computation belongs to a chapter not written yet; no value is made up meanwhile.

A value that is not finite (``nan``, ``inf``) is never compared: its outcome is ``invalid``, on
any data folder, and :func:`check` always reports it. A claim whose value needs logs the data
folder does not have (experiment claims on a folder without experiment logs) reads ``no data``.

:func:`evaluate` compares, :func:`check` fails when a comparison no longer gives the expected
status (the notebooks' hidden assertion cells and the tests call it). With a data folder that is
not the thesis reference every comparison reads ``n/a``, while the values are still computed.

Thesis values appear in this module only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from decimal import Decimal
from typing import Iterable, Mapping

from fes.ledger import pins

RELATIONS = ("=", "<=", ">=", "<", ">")
BASES = ("independent", "calibrated", "construction", "requirement")
"""What a comparison rests on. ``independent``: ours comes from our data and methods without
the thesis number; ``calibrated``: the thesis number (or one it depends on) fixed an unknown of
ours, so agreement is expected; ``construction``: ours is arithmetic on the thesis's own inputs,
or recovers a synthetic truth that was set to the thesis's value; ``requirement``: a target of
section 3.1.2, tested on our rig. Only an independent agreement counts as reproduced in the
headline."""
STATUSES = ("reproduced", "consistent", "differs", "pending")
INTERVAL_ENDS = ("lead_min", "lead_max")
"""The ends of the lead interval (:func:`fes.reconstruction.consistent_lead_interval`) at which
a claim that depends on the reconstructed lead and spring is also computed."""
OUTCOMES = STATUSES + ("n/a", "no data", "invalid")
"""What a comparison can give: an expected status, ``n/a`` on a folder that is not the thesis
reference, ``no data`` where the folder lacks the logs the value needs, or ``invalid`` for a value
that is not finite."""


def printed_half_unit(printed: str) -> float:
    """Half a unit of the last printed digit: the tolerance a printed number implies.

    >>> printed_half_unit("0.9807"), printed_half_unit("951"), printed_half_unit("7.92e-5")
    (5e-05, 0.5, 5e-08)
    """
    exponent = Decimal(printed).as_tuple().exponent
    return 0.5 * 10.0 ** int(exponent)


@dataclass(frozen=True)
class Claim:
    """One numeric statement of the thesis.

    Attributes
    ----------
    id
        Stable identifier, e.g. ``design.printed.gain_margin_dB``.
    where
        Where the thesis states it: equation, figure, table or section.
    quantity
        What the number is, in words.
    unit
        Its unit (``""`` for a ratio).
    printed
        The thesis's number as printed, e.g. ``"0.9807"``.
    value
        The dotted key of our computed value in :func:`fes.pipeline.compute_values`.
    status
        The expected outcome: ``reproduced``, ``differs`` or ``pending``.
    relation
        ``"="``: ours must lie within ``tolerance`` of the thesis; ``"<="`` or ``">="``: the
        thesis states a bound (``below 10 %``) that ours must satisfy.
    tolerance
        For ``"="``; ``None`` means half a unit of the last printed digit.
    note
        The definition used, and for ``differs`` the reason.
    basis
        One of :data:`BASES`: what the comparison rests on.
    basis_note
        For ``calibrated`` and ``construction``: which thesis number fixed what, or what was
        set to the thesis's value.
    """

    id: str
    where: str
    quantity: str
    unit: str
    printed: str
    value: str
    status: str = "pending"
    relation: str = "="
    tolerance: float | None = None
    note: str = ""
    basis: str = ""
    basis_note: str = ""
    assumes: str = ""
    """An assumption of ours the value rests on (our position controller, for the claims the
    position part's motion sets); such a claim is not counted as independently reproduced."""

    def __post_init__(self) -> None:
        if self.basis not in BASES:
            raise ValueError(f"{self.id}: basis must be one of {BASES}")
        if self.basis in ("calibrated", "construction") and not self.basis_note:
            raise ValueError(f"{self.id}: a {self.basis} claim says what in its basis_note")
        if self.relation not in RELATIONS:
            raise ValueError(f"{self.id}: relation must be one of {RELATIONS}")
        if self.status not in STATUSES:
            raise ValueError(f"{self.id}: status must be one of {STATUSES}")
        if self.status in ("differs", "consistent") and not self.note:
            raise ValueError(f"{self.id}: a claim that is {self.status} needs the reason in its "
                             "note")

    @property
    def thesis(self) -> float:
        """The printed value as a number."""
        return float(self.printed)

    @property
    def allowed_deviation(self) -> float:
        """The tolerance in force for ``"="``: given, or from the printed precision."""
        return printed_half_unit(self.printed) if self.tolerance is None else self.tolerance

    def agrees(self, ours: float) -> bool:
        """Whether ``ours`` reproduces the claim."""
        if self.relation == "<=":
            return ours <= self.thesis
        if self.relation == ">=":
            return ours >= self.thesis
        if self.relation == "<":
            return ours < self.thesis
        if self.relation == ">":
            return ours > self.thesis
        return abs(ours - self.thesis) <= self.allowed_deviation


CONTROLLERS = (("printed", "the thesis's printed controller, eq. 4.29"),
               ("ours", "our central controller at the same gamma bound"))
"""The two controllers every design and robustness claim is computed for."""


def _for_both_controllers(group: str, name: str, where: str, quantity: str, unit: str,
                          printed: str, **kwargs) -> tuple[Claim, ...]:
    """The same claim once for the printed controller and once for ours; a keyword given as a
    dict (``{"printed": ..., "ours": ...}``) differs between the two."""
    return tuple(Claim(f"{group}.{which}.{name}", where, f"{quantity} ({label})", unit, printed,
                       f"{group}.{which}.{name}",
                       **{key: value[which] if isinstance(value, dict) else value
                          for key, value in kwargs.items()})
                 for which, label in CONTROLLERS)


def _low_frequency_map(source: str, output: str, name: str, figure: str,
                       relation: str) -> Claim:
    """A thesis statement that a loop map's gain is above (or below) 0 dB at low frequencies."""
    sources = {"d": "input disturbance", "n": "sensor noise"}
    word, extreme = ("higher", "smallest") if relation == ">" else ("lower", "largest")
    key = f"design.printed.map_{source}_to_{output}_low"
    return Claim(key, f"section 4.6, Figure {figure}",
                 f"gain from the {sources[source]} to the {name} at low frequencies ({extreme}, "
                 "0.01-1 rad/s)", "dB", "0", f"{key}_{'min' if relation == '>' else 'max'}_dB",
                 relation=relation, status="reproduced",
                 note=f"the thesis: '{word} than 0 dB for all low frequencies', from the units of "
                      "the map; 'low frequencies' is our band", basis="independent")


POSITION_LOOP = ("our position controller: the thesis's model predictive controller is not "
                 "given, and the surplus force depends on how the position part moves")
"""The assumption behind every claim that the position part's motion sets."""


CLAIMS: tuple[Claim, ...] = (
    # Chapter 3.3: identification
    Claim("ident.process_gain", "eq. 3.24", "process gain Kp of the decoupled stage",
          "rad/(A s)", "750", "ident.linear.process_gain_rad_per_A_s", status="differs",
          note="the thesis's model structure (eq. 3.23, no friction term) fitted by output error to "
               "our synthetic records: friction, which the virtual rig has and this model does "
               "not, pulls Kp down. Our model with Coulomb friction comes much closer (a finding "
               "on the ledger page, value ident.process_gain_rad_per_A_s)", basis="construction",
          basis_note="the virtual rig's truth is the thesis's Kp = 750"),
    Claim("ident.time_constant", "eq. 3.24", "time constant Tp1 of the decoupled stage", "s",
          "0.054", "ident.linear.process_time_constant_s", status="differs",
          note="the thesis's model structure (eq. 3.23) fitted to our synthetic records: the "
               "friction it leaves out shortens the fitted time constant too; our model with "
               "friction comes much closer (value ident.process_time_constant_s)",
          basis="construction",
          basis_note="the virtual rig's truth is the thesis's Tp1 = 0.054 s"),
    Claim("ident.vaf", "section 3.3.2, eq. 3.25", "variance accounted for by the model", "%",
          "97.3", "ident.linear.vaf_pct", status="differs",
          note="the virtual rig's imperfections leave far less unexplained than the real bench "
               "did; ours is the thesis's model structure (eq. 3.23) on the first estimation "
               "record. The one imperfection we found that lowers it to the bench's level, a "
               "wandering load torque, also spoils the estimates, so the rig was left as it is "
               "(section 3.3, 'Could the virtual rig be as hard to model as the bench?')",
          basis="construction",
          basis_note="the virtual rig's imperfections are ours, not measured on the bench"),
    Claim("ident.damping", "eq. 3.26", "viscous damping B = kt / Kp", "N m s", "0.0015",
          "ident.linear.damping_N_m_s", status="differs",
          note="B = kt / Kp (eq. 3.26) with the thesis's model structure: friction pulls its Kp "
               "down, so B lands just above 0.0015, outside the printed precision",
          basis="construction",
          basis_note="from the synthetic Kp, whose truth is the thesis's, and the datasheet kt"),
    Claim("ident.inertia", "eq. 3.26", "inertia J = Tp1 B", "kg m^2", "7.92e-5",
          "ident.linear.inertia_kg_m2", status="differs",
          note="J = Tp1 kt / Kp (eq. 3.26) with the thesis's model structure carries the biases of "
               "both estimates", basis="construction",
          basis_note="from the synthetic Kp and Tp1, whose truth is the thesis's"),
    # Section 3.1.2: requirements of the test bench
    Claim("req.force_at_speed", "section 3.1.2", "force held while the screw moves at 70 mm/s",
          "N", "1000", "req.force_at_max_speed_N", relation=">=", status="differs",
          note="not met to the letter in our simulation: while the screw runs at 70 mm/s the "
               "surplus force pulls the force a little below 1000 N (feedforward on; less than the "
               "20 N steady-state allowance)", basis="requirement",
          assumes=POSITION_LOOP),
    Claim("req.tracking_error", "section 3.1.2",
          "largest force error in response to a step disturbance (a position disturbance of "
          "at most 1 Hz)", "N", "150", "req.max_force_error_N", relation="<=",
          status="reproduced",
          note="met, as the thesis words it: the largest deviation after the 5 mm and 10 mm "
               "position moves (step disturbances) in simulation, without feedforward. A 1 Hz "
               "sinusoidal move at the full 70 mm/s, with feedforward, is also within it "
               "(value req.sine_disturbance_error_N)",
          basis="requirement",
          assumes=POSITION_LOOP),
    Claim("req.bandwidth", "section 3.1.2", "force bandwidth at 100 N amplitude", "Hz", "10",
          "req.bandwidth_100N_Hz", relation=">=", status="reproduced",
          note="met: sine sweep of 100 N on 1000 N through the prefilter, amplitude fitted",
          basis="requirement"),
    Claim("req.steady_state_error", "section 3.1.2", "steady-state force error", "N", "20",
          "req.steady_state_error_N", relation="<=", status="reproduced",
          note="met: mean error over the 0.2 s before the position move", basis="requirement"),
    # Chapter 4: design. "printed": eq. 4.29 on the thesis's plant (eq. 3.24); "ours": the
    # central controller at the same gamma bound on the identified plant.
    Claim("design.printed.closed_loop_hinf_norm", "section 4.6, after eq. 4.29",
          "H-infinity norm of F_l(P, K) (the thesis's printed controller, eq. 4.29)", "",
          "0.9807", "design.printed.closed_loop_hinf_norm", status="differs",
          note="the thesis: 'the gamma value, which is H-infinity norm of F_l(P,K) is turned out "
               "to be 0.9807'. The printed controller on the thesis's plant gives a smaller norm. "
               "Our inference (a finding, not a thesis claim): 0.9807 is the bound at which the "
               "central controller was computed (appendix A.3)", basis="independent"),
    Claim("design.printed.gain_margin_dB", "Figure 4.13",
          "gain margin of L = P K (the thesis's printed controller, eq. 4.29)", "dB", "10.3",
          "design.printed.gain_margin_dB", status="consistent",
          note="at the rig file's round lead and spring (5 mm, 320 N/mm: k l^2 a little below the "
               "zero pair's) just outside the printed precision; the lead interval is where both "
               "margins round to the printed ones, so the thesis value lies in it by "
               "construction (appendix A.2)",
          basis="calibrated",
          basis_note="the lead (and with it the spring constant) was chosen so that the printed "
                     "controller gives these margins (appendix A.2)"),
    Claim("design.ours.gain_margin_dB", "Figure 4.13",
          "gain margin of L = P K (our central controller at the same gamma bound)", "dB", "10.3",
          "design.ours.gain_margin_dB", status="reproduced", basis="calibrated",
          basis_note="the lead (and with it the spring constant) was chosen so that the printed "
                     "controller gives these margins (appendix A.2); our plant has that lead and "
                     "spring"),
    Claim("design.printed.phase_margin_deg", "Figure 4.13",
          "phase margin of L = P K (the thesis's printed controller, eq. 4.29)", "deg", "38.6",
          "design.printed.phase_margin_deg", status="consistent",
          note="at the rig file's round lead and spring (5 mm, 320 N/mm) 0.1 deg off; the lead "
               "interval is where both margins round to the printed ones, so the thesis value "
               "lies in it by construction (appendix A.2)", basis="calibrated",
          basis_note="the lead (and with it the spring constant) was chosen so that the printed "
                     "controller gives these margins (appendix A.2)"),
    Claim("design.ours.phase_margin_deg", "Figure 4.13",
          "phase margin of L = P K (our central controller at the same gamma bound)", "deg",
          "38.6", "design.ours.phase_margin_deg", status="reproduced", basis="calibrated",
          basis_note="the lead (and with it the spring constant) was chosen so that the printed "
                     "controller gives these margins (appendix A.2); our plant has that lead and "
                     "spring"),
    _low_frequency_map("d", "e", "error", "4.19", ">"),
    _low_frequency_map("d", "y", "output", "4.21", ">"),
    _low_frequency_map("n", "u", "control current", "4.23", "<"),
    Claim("design.printed.bandwidth_Hz", "Figure 4.15",
          "closed-loop bandwidth with the prefilter (the thesis's printed controller)", "Hz",
          "11.1", "design.printed.bandwidth_Hz", status="consistent",
          note="ours is the -3 dB frequency of |F T|, our definition: the thesis does not state "
               "its own and reads the value off a plot. At the rig file's round lead and spring "
               "it differs; over the lead interval the printed digits allow (appendix A.2) it "
               "meets the thesis's 11.05-11.15 Hz, so our data can neither confirm nor refute it",
          basis="independent"),
    Claim("design.ours.bandwidth_Hz", "Figure 4.15",
          "closed-loop bandwidth with the prefilter (our central controller)", "Hz", "11.1",
          "design.ours.bandwidth_Hz", status="differs",
          note="ours is the -3 dB frequency of |F T|; the thesis does not state its definition",
          basis="independent"),
    Claim("design.prefilter_rate", "section 4.6, eq. 4.30",
          "largest rate of the prefiltered 1000 N step after its initial jump", "N/s", "20000",
          "design.prefilter_rate_N_per_s", tolerance=5000.0, status="reproduced",
          note="'approximately 20000': one significant figure. F passes 40 % of the step at once "
               "(its jump, value design.prefilter_jump_N) and then rises at the rate shown",
          basis="construction",
          basis_note="arithmetic on the thesis's prefilter F of eq. 4.30"),
    # Section 4.7: robustness ("printed": eq. 4.29 on the thesis's plant; "ours": our central
    # controller on the identified plant)
    *_for_both_controllers("robust", "rs_margin_lower_pct", "section 4.7.3",
                           "robust stability margin, lower bound (1 / peak of the mu upper bound)",
                           "%", "951", status={"printed": "differs", "ours": "consistent"},
                           note={"printed": "the printed controller cancels the resonance with "
                                            "rounded zeros, so its margin moves with the "
                                            "reconstructed spring constant, and stays below the "
                                            "thesis's over the whole lead interval; brute force "
                                            "over the box lies inside our bracket",
                                 "ours": "at the rig file's round lead and spring ours lands a "
                                         "little above; over the lead interval the printed "
                                         "digits allow (appendix A.2) it meets the thesis's "
                                         "value; brute force over the box lies inside our "
                                         "bracket"},
                           basis="independent"),
    *_for_both_controllers("robust", "rs_margin_upper_pct", "section 4.7.3",
                           "destabilizing perturbation (1 / peak of the mu lower bound)", "%",
                           "964", status="differs",
                           note="our lower bound is an exact real perturbation (det(I - M Delta) "
                                "= 0 solved for real Delta) and closes the gap to the upper bound "
                                "far more tightly than the thesis's pair", basis="independent"),
    *_for_both_controllers("robust", "rs_critical_frequency_rad_s",
                           "section 4.7.3, Figure 4.32",
                           "frequency of the destabilizing perturbation", "rad/s", "49.4",
                           status="differs",
                           note="where the closed-loop poles of the destabilizing perturbation "
                                "cross the imaginary axis; it moves with the plant and the bound",
          basis="independent"),
    Claim("robust.printed.rp_margin_pct", "section 4.7.3",
          "robust performance margin (the thesis's printed controller)", "%", "100",
          "robust.printed.rp_margin_pct", status="differs",
          note="sensitive to the reconstructed spring constant, like the stability margin: a few "
               "per cent of k moves it by several per cent", basis="independent"),
    Claim("robust.ours.rp_margin_pct", "section 4.7.3",
          "robust performance margin (our central controller)", "%", "100",
          "robust.ours.rp_margin_pct", status="reproduced",
          note="1 / peak of the mixed mu upper bound of N with the performance block",
          basis="independent"),
    Claim("robust.printed.rp_worst_gain", "section 4.7.3, Figure 4.33",
          "worst-case gain at 100 % of the modelled uncertainty (the thesis's printed "
          "controller)", "", "0.998", "robust.printed.rp_worst_gain", status="differs",
          note="the same few per cent as the performance margin", basis="independent"),
    Claim("robust.ours.rp_worst_gain", "section 4.7.3, Figure 4.33",
          "worst-case gain at 100 % of the modelled uncertainty (our central controller)", "",
          "0.998", "robust.ours.rp_worst_gain", status="reproduced",
          note="largest weighted closed-loop gain over the box's grid and the frequencies",
          basis="independent"),
    *_for_both_controllers("robust", "rp_critical_frequency_rad_s", "section 4.7.3, Figure 4.33",
                           "frequency of the worst-case gain", "rad/s", "54.5", status="differs",
                           note="the worst-case gain is flat near its peak, so its frequency "
                                "moves with small changes of the plant; ours is placed by a "
                                "parabola through the three largest samples of the refined grid",
                           basis="independent"),
    # Section 4.8: feedforward, with the thesis's P1 (eq. 3.24) and P2 (eq. 4.43)
    Claim("ff.numerator_s2", "eq. 4.44", "Fs = P2 / P1: numerator coefficient of s^2", "",
          "20.25", "ff.numerator_s2", status="reproduced", basis="construction",
          basis_note="arithmetic on the thesis's P1 (eq. 3.24) and P2 (eq. 4.43)"),
    Claim("ff.numerator_s1", "eq. 4.44", "Fs = P2 / P1: numerator coefficient of s", "", "375",
          "ff.numerator_s1", status="reproduced", basis="construction",
          basis_note="arithmetic on the thesis's P1 (eq. 3.24) and P2 (eq. 4.43)"),
    Claim("ff.denominator_s2", "eq. 4.44", "Fs = P2 / P1: denominator coefficient of s^2", "",
          "570", "ff.denominator_s2", status="reproduced", basis="construction",
          basis_note="arithmetic on the thesis's P1 (eq. 3.24) and P2 (eq. 4.43)"),
    Claim("ff.denominator_s1", "eq. 4.44", "Fs = P2 / P1: denominator coefficient of s", "",
          "750", "ff.denominator_s1", status="reproduced", basis="construction",
          basis_note="arithmetic on the thesis's P1 (eq. 3.24) and P2 (eq. 4.43)"),
    Claim("ff.constant", "eq. 4.45", "constant feedforward gain replacing Fs", "", "0.05",
          "ff.constant_gain", status="differs",
          note="ours is the mean of |Fs| from the closed-loop bandwidth to the Nyquist frequency, "
               "where the thesis says the feedforward acts; the thesis does not state its band, "
               "and |Fs| is 0.05 only at a few hertz, below the closed-loop bandwidth",
          basis="independent"),
    # Section 5.1: simulation
    Claim("sim.step_overshoot", "section 5.1, Figure 5.3", "overshoot of the 1000 N step", "%",
          "10", "sim.step_overshoot_pct", relation="<=", status="reproduced", basis="independent"),
    Claim("sim.step_settling_time", "section 5.1, Figure 5.3",
          "2 % settling time of the 1000 N step", "s", "0.015", "sim.step_settling_time_s",
          relation="<=", status="differs",
          note="the thesis's criterion: from the step command until the force stays within 2 % of "
               "the 1000 N final value. The 20000 N/s rate limit alone takes 50 ms to reach it, so "
               "no rate-limited run can settle in 15 ms by this criterion. Our reading, from the "
               "ramp's end against the prefiltered reference, is within 15 ms "
               "(value sim.step_settling_after_ramp_s)", basis="independent"),
    Claim("sim.disturbance_deviation", "section 5.1, Figure 5.4",
          "largest force deviation after the 5 mm position move", "N", "100",
          "sim.disturbance_5mm_max_deviation_N", tolerance=50.0, status="differs",
          note="'around 100 N': one significant figure. The surplus force depends on how the "
               "position part moves; its MPC is not specified, and ours (a PD with a shaped "
               "command) moves the screw more gently", basis="independent",
          assumes=POSITION_LOOP),
    Claim("sim.disturbance_recovery", "section 5.1, Figure 5.4",
          "time for the 5 mm disturbance to die out", "s", "0.35",
          "sim.disturbance_5mm_recovery_time_s", status="differs",
          note="ours: until the error stays within 20 N; the thesis states no threshold, and the "
               "position controller is ours", basis="independent",
          assumes=POSITION_LOOP),
    Claim("sim.feedforward_5mm", "section 5.1, Figure 5.6",
          "largest deviation with feedforward over that without, 5 mm move", "", "1",
          "sim.feedforward_5mm_deviation_ratio", relation="<", status="reproduced",
          note="the thesis states a decrease (ratio below 1); it calls the disturbance highly "
               "eliminated, which a reduction by this ratio does not bear out",
          basis="independent",
          assumes=POSITION_LOOP),
    Claim("sim.feedforward_10mm", "section 5.1, Figure 5.7",
          "largest deviation with feedforward over that without, 10 mm move", "", "1",
          "sim.feedforward_10mm_deviation_ratio", relation="<", status="reproduced",
          note="the thesis states a decrease (ratio below 1); it calls the disturbance highly "
               "eliminated, which a reduction by this ratio does not bear out",
          basis="independent",
          assumes=POSITION_LOOP),
    Claim("sim.uncertain_unstable_runs", "section 5.1, Figures 5.8-5.9",
          "unstable runs among the sampled uncertain plants", "", "0",
          "sim.uncertain_unstable_runs", relation="<=", status="reproduced",
          note="200 seeded samples uniform in the box; a plant counts as unstable when its "
               "sampled closed loop has an eigenvalue on or outside the unit circle",
          basis="independent"),
    Claim("sim.noise_band", "section 5.1, Figure 5.5",
          "band of the load cell's noise at no load", "N", "25", "sim.noise_band_N",
          status="differs",
          note="ours is the peak-to-peak of the Gaussian noise of variance 10 N^2 that the thesis "
               "injects to stand for its load cell, over the 0.5 s before the move; the thesis "
               "reads its 25 N off a record of the real load cell, which its Gaussian does not "
               "reproduce", basis="construction",
          basis_note="the noise's variance of 10 N^2 is the thesis's own simulation choice"),
    # Section 5.2: experiments
    Claim("exp.disturbance_5mm_deviation", "section 5.2.2, Figure 5.12",
          "largest force deviation after the 5 mm move, experiment", "N", "100",
          "exp.disturbance_5mm_max_deviation_N", tolerance=50.0, status="differs",
          note="'around 100 N': one significant figure. Synthetic experiment on the virtual rig "
               "with our position controller, which moves the screw more gently than the "
               "thesis's MPC; read off the force error smoothed over 15 ms (a centred moving "
               "average), so that no single sample of the load cell's noise sets it",
          basis="independent",
          assumes=POSITION_LOOP),
    Claim("exp.disturbance_10mm_deviation", "section 5.2.2, Figure 5.13",
          "largest force deviation after the 10 mm move, experiment", "N", "100",
          "exp.disturbance_10mm_max_deviation_N", tolerance=50.0, status="differs",
          note="'around 100 N': one significant figure; synthetic experiment, our position "
               "controller; read off the force error smoothed over 15 ms", basis="independent",
          assumes=POSITION_LOOP),
    Claim("exp.disturbance_recovery", "section 5.2.2, Figures 5.12-5.13",
          "time for the disturbance to die out, experiment", "s", "0.45",
          "exp.disturbance_5mm_recovery_time_s", status="differs",
          note="ours: until the logged force error, smoothed over 15 ms, stays within 20 N. On "
               "the virtual rig the recovery is as fast as in our simulation: its friction, delay "
               "and driver do not slow it the way the thesis's bench was slowed (0.45 s against "
               "0.35 s in the thesis's simulation)", basis="independent",
          assumes=POSITION_LOOP),
    Claim("exp.disturbance_10mm_recovery", "section 5.2.2, Figures 5.12-5.13",
          "time for the 10 mm disturbance to die out, experiment", "s", "0.45",
          "exp.disturbance_10mm_recovery_time_s", status="differs",
          note="the thesis gives one time for both moves; ours: until the logged force error, "
               "smoothed over 15 ms, stays within 20 N", basis="independent",
          assumes=POSITION_LOOP),
    Claim("exp.feedforward_5mm_recovery", "section 5.2.2, Figure 5.14",
          "time to die out with feedforward over that without, 5 mm move, experiment", "", "1",
          "exp.feedforward_5mm_recovery_ratio", relation="<", status="differs",
          note="the thesis: the settling time of the transition decreases with the feedforward. "
               "On the virtual rig the smoothed error of the 5 mm move takes longer to stay "
               "within 20 N with the constant feedforward than without it (the error is smaller, "
               "but its tail crosses the band later)",
          basis="independent",
          assumes=POSITION_LOOP),
    Claim("exp.feedforward_10mm_recovery", "section 5.2.2, Figure 5.15",
          "time to die out with feedforward over that without, 10 mm move, experiment", "", "1",
          "exp.feedforward_10mm_recovery_ratio", relation="<", status="reproduced",
          note="the thesis: the settling time of the transition decreases with the feedforward. "
               "On the virtual rig the smoothed error of the 10 mm move with feedforward never "
               "leaves the 20 N band (a recovery time of 0), so the ratio is 0",
          basis="independent",
          assumes=POSITION_LOOP),
    Claim("exp.feedforward_5mm", "section 5.2.2, Figure 5.14",
          "largest deviation with feedforward over that without, 5 mm move, experiment", "",
          "1", "exp.feedforward_5mm_deviation_ratio", relation="<", status="reproduced",
          note="the thesis states a decrease (ratio below 1); it calls the disturbance highly "
               "eliminated, which a reduction by this ratio does not bear out",
          basis="independent",
          assumes=POSITION_LOOP),
    Claim("exp.feedforward_10mm", "section 5.2.2, Figure 5.15",
          "largest deviation with feedforward over that without, 10 mm move, experiment", "",
          "1", "exp.feedforward_10mm_deviation_ratio", relation="<", status="reproduced",
          note="the thesis states a decrease (ratio below 1); it calls the disturbance highly "
               "eliminated, which a reduction by this ratio does not bear out",
          basis="independent",
          assumes=POSITION_LOOP),
    Claim("exp.amplitude_ratio_12Hz", "section 5.2.2, Figure 5.16",
          "force amplitude ratio of a 12 Hz sine, experiment", "", "0.707",
          "exp.amplitude_ratio_12Hz", relation=">=", status="differs",
          note="'just above 0.707'; ours is just below: the virtual rig's delay and driver lag "
               "cost a little amplitude at 12 Hz. Ours is the logged force's amplitude over the "
               "commanded one, which the log gives only after the prefilter: its reference's "
               "amplitude divided by the prefilter's gain at the fitted frequency",
          basis="independent"),
)


@dataclass(frozen=True)
class Finding:
    """A result of ours that is not a thesis claim: an inference, with its evidence. The ledger
    shows findings apart from the claims, so that no inference is counted as reproduced."""

    id: str
    statement: str
    value: str
    unit: str
    evidence: str


FINDINGS: tuple[Finding, ...] = (
    Finding("finding.central_controller",
            "The printed controller (eq. 4.29) is the central H-infinity controller at the bound "
            "gamma whose value is given here, not the optimal controller.",
            "design.printed.gamma_bound", "",
            "an inference: of all bounds, this one gives a central controller (SLICOT SB10AD) "
            "whose poles lie closest to the printed controller's, within "
            "design.printed.gamma_bound_pole_mismatch relative (appendix A.3); the thesis calls "
            "0.9807 the norm of F_l(P, K)"),
    Finding("finding.central_norm",
            "Our central controller at the thesis's 0.9807 achieves this norm of F_l(P, K), "
            "below its bound.", "design.ours.closed_loop_hinf_norm", "",
            "a central controller's closed-loop norm lies below the bound it was computed for"),
    Finding("finding.friction_model",
            "With a Coulomb friction term, the same records give this process gain.",
            "ident.process_gain_rad_per_A_s", "rad/(A s)",
            "our model (section 3.3 of the book), beside the thesis's structure eq. 3.23"),
)
"""Our inferences and findings, shown beside the ledger; never counted as reproduced."""

def pinned_values() -> dict[str, float]:
    """The pinned values of :data:`fes.pins.PINNED_FILE` by key (empty if there is none)."""
    return pins.pinned_values()


def pin_entries(result: "ClaimResult") -> dict[str, float]:
    """What a claim's result pins: our value under the claim's id and, for a claim with a lead
    interval, its two ends under ``<id>@low`` and ``<id>@high``."""
    entries = {} if result.ours is None else {result.claim.id: result.ours}
    if result.interval is not None:
        entries[f"{result.claim.id}@low"], entries[f"{result.claim.id}@high"] = result.interval
    return entries


def claims_by_id() -> dict[str, Claim]:
    """The registry as a mapping from id to claim."""
    return {claim.id: claim for claim in CLAIMS}


@dataclass(frozen=True)
class ClaimResult:
    """A claim compared: ``ours`` is ``None`` while pending; ``outcome`` is what the comparison
    gives now, one of :data:`OUTCOMES`."""

    claim: Claim
    ours: float | None
    outcome: str
    interval: tuple[float, float] | None = None
    """Our value's range over the lead interval (appendix A.2), for a claim that depends on the
    reconstructed lead and spring; ``None`` for the others."""

    @property
    def ours_text(self) -> str:
        """Our value with the digits its numerics hold on any machine (:mod:`fes.pins`)."""
        return pins.format_pinned(self.claim.id, self.ours)

    def record(self) -> dict:
        """The JSON record of ``fes report --json``: ``ours`` at full precision, ``ours_text``
        with the digits it holds on any machine."""
        claim = self.claim
        return {
            "id": claim.id, "where": claim.where, "quantity": claim.quantity,
            "unit": claim.unit, "thesis": claim.thesis, "relation": claim.relation,
            "ours": self.ours if self.ours is None or math.isfinite(self.ours) else None,
            "ours_text": self.ours_text,
            "tolerance": claim.allowed_deviation if claim.relation == "=" else 0.0,
            "status": self.outcome, "note": claim.note, "basis": claim.basis,
            "basis_note": claim.basis_note, "assumes": claim.assumes,
            "interval": None if self.interval is None else list(self.interval),
        }


@dataclass(frozen=True)
class Ledger:
    """Every claim compared with our values, for one data folder."""

    results: tuple[ClaimResult, ...]
    reference: bool

    def counts(self) -> dict[str, int]:
        """How many claims have each outcome."""
        counts = dict.fromkeys(OUTCOMES, 0)
        for result in self.results:
            counts[result.outcome] += 1
        return counts

    def records(self) -> list[dict]:
        """One JSON-ready dict per claim."""
        return [result.record() for result in self.results]

    def display_rows(self) -> list[dict[str, str]]:
        """One row of text per claim, as the ledger page and ``fes report`` show it; the note,
        which explains a comparison with the thesis, only where the comparison is made."""
        symbols = {"=": "", "<=": "<= ", ">=": ">= ", "<": "< ", ">": "> "}
        rows = []
        for result in self.results:
            claim = result.claim
            unit = f" {claim.unit}" if claim.unit else ""
            tolerance = (f" ± {claim.allowed_deviation:g}" if claim.relation == "=" else "")
            rows.append({
                "claim": claim.id,
                "where in the thesis": claim.where,
                "quantity": claim.quantity,
                "thesis": f"{symbols[claim.relation]}{claim.printed}{tolerance}{unit}",
                "ours": "" if result.ours is None else f"{result.ours_text}{unit}",
                "interval": ("" if result.interval is None else
                             f"{pins.format_pinned(claim.id, result.interval[0])} to "
                             f"{pins.format_pinned(claim.id, result.interval[1])}{unit}"),
                "status": result.outcome,
                "basis": claim.basis + (" (assumes our position loop)" if claim.assumes else ""),
                # A note explains a comparison with the thesis: shown only where one is made.
                "note": claim.note if result.outcome in ("reproduced", "consistent",
                                                         "differs") else "",
            })
        return rows

    def __getitem__(self, claim_id: str) -> ClaimResult:
        for result in self.results:
            if result.claim.id == claim_id:
                return result
        raise KeyError(claim_id)


def lead_interval(values: Mapping[str, float], key: str) -> tuple[float, float] | None:
    """The range of a value over the lead interval, from its values at both ends
    (``<key>@lead_min``, ``<key>@lead_max``), or ``None`` where they were not computed or are not
    finite."""
    ends = [values.get(f"{key}@{end}") for end in INTERVAL_ENDS]
    if any(end is None or not math.isfinite(float(end)) for end in ends):
        return None
    return (float(min(ends)), float(max(ends)))


def evaluate(values: Mapping[str, float], reference: bool,
             claims: Iterable[Claim] = CLAIMS, no_data: Iterable[str] = ()) -> Ledger:
    """Compare each claim with our value of the same quantity.

    Parameters
    ----------
    values
        Our computed values by dotted key (:func:`fes.pipeline.compute_values`).
    reference
        Whether the data folder is the thesis reference; if not, outcomes read ``n/a`` for every
        computed value, since a different rig is not expected to give the thesis's numbers.
    no_data
        Prefixes of value keys (``exp.``) whose logs the folder does not have: their claims read
        ``no data`` instead of ``pending``.
    """
    results = []
    lacking = tuple(no_data)
    for claim in claims:
        ours = values.get(claim.value)
        outcome = None
        if ours is None and lacking and claim.value.startswith(lacking):
            outcome = "no data"
        elif ours is None:
            outcome = "pending"
        elif not math.isfinite(float(ours)):
            outcome = "invalid"
        elif not reference:
            outcome = "n/a"
        interval = lead_interval(values, claim.value)
        if outcome is None:
            outcome = "reproduced" if claim.agrees(float(ours)) else "differs"
            tolerance = claim.allowed_deviation
            if (outcome == "differs" and interval is not None and claim.relation == "="
                    and interval[0] <= claim.thesis + tolerance
                    and claim.thesis - tolerance <= interval[1]):
                outcome = "consistent"
        results.append(ClaimResult(claim, None if ours is None else float(ours), outcome,
                                   interval))
    return Ledger(tuple(results), reference)


def problems(ledger: Ledger, ids: Iterable[str] | None = None) -> list[str]:
    """Every way the ledger is out of line with the registry, one line each (empty: none).

    A claim expected ``reproduced`` that now differs is a regression; a claim expected
    ``differs`` that now reproduces has a stale reason; a ``pending`` claim that now has a value,
    or a non-pending one that has none, means the registry needs updating. Outcomes ``n/a`` (a
    data folder that is not the thesis reference) and ``no data`` (the folder lacks the logs)
    are not checked; ``invalid`` (a value that is not finite) always fails, on every folder. On
    the thesis reference every value must also match its pinned value within the tolerance its
    numerics justify (:mod:`fes.pins`), ``differs`` included, so that no value drifts unseen.

    Parameters
    ----------
    ledger
        The compared claims.
    ids
        The claims to check (default: all).

    Returns
    -------
    list of str
        One line per mismatch, naming the claim, the thesis value, ours and the pinned one.

    Raises
    ------
    KeyError
        For an id that is not in the registry.
    """
    wanted = None if ids is None else set(ids)
    pinned = pinned_values() if ledger.reference else {}
    if wanted is not None:
        unknown = wanted - {result.claim.id for result in ledger.results}
        if unknown:
            raise KeyError(f"no such claims: {sorted(unknown)}")
    found = []
    for result in ledger.results:
        claim = result.claim
        if wanted is not None and claim.id not in wanted:
            continue
        if result.outcome == "invalid":
            found.append(f"{claim.id} ({claim.where}): our value {result.ours} is not finite")
            continue
        if ledger.reference and claim in CLAIMS:
            for key, value in pin_entries(result).items():
                line = pins.drift_problem(key, value, pinned, claim.where)
                if line is not None:
                    found.append(line)
        if result.outcome in ("n/a", "no data") or result.outcome == claim.status:
            continue
        found.append(f"{claim.id} ({claim.where}): expected {claim.status}, got "
                     f"{result.outcome}; thesis {claim.relation} {claim.printed} {claim.unit},"
                     f" ours {result.ours}")
    return found


def check(ledger: Ledger, ids: Iterable[str] | None = None) -> None:
    """Fail if a comparison no longer gives the status the registry expects, or a value on the
    thesis reference left its pin's tolerance (:func:`problems` says what is checked).

    Parameters
    ----------
    ledger
        The compared claims.
    ids
        The claims to check (default: all).

    Raises
    ------
    AssertionError
        Listing every mismatch, with the thesis value and ours.
    KeyError
        For an id that is not in the registry.
    """
    found = problems(ledger, ids)
    if found:
        raise AssertionError("claims out of line with the registry:\n  " + "\n  ".join(found))


def thesis_text(relation: str, value: str, unit: str) -> str:
    """A thesis value in words, as chapter 6 and the README state it.

    >>> thesis_text(">=", "0.707", ""), thesis_text("<=", "10", "%"), thesis_text("=", "750", "N")
    ('at least 0.707', 'at most 10 %', '750 N')
    """
    words = {"=": "", "<=": "at most ", ">=": "at least ", "<": "below ", ">": "above "}[relation]
    return f"{words}{value}{f' {unit}' if unit else ''}"


def basis_counts(records: Iterable[Mapping]) -> dict[str, dict[str, int]]:
    """How many claims of each basis have each outcome, from ``Ledger.records()`` (or the
    ``claims`` of ``_build/ledger.json``)."""
    table = {basis: dict.fromkeys(OUTCOMES, 0) for basis in BASES}
    for record in records:
        table[record["basis"]][record["status"]] += 1
    return table


def basis_headline(records: Iterable[Mapping]) -> str:
    """The ledger in one line, counting as reproduced only the independent claims.

    >>> basis_headline([{"basis": "independent", "status": "reproduced"},
    ...                 {"basis": "independent", "status": "differs"},
    ...                 {"basis": "construction", "status": "reproduced"}])
    '3 claims; independent: 1 of 2 reproduced; calibrated, construction or requirement: 1 of 1 agree; 1 differ'
    """
    records = list(records)
    table = basis_counts(records)
    independent = table["independent"]
    others = [table[basis] for basis in BASES if basis != "independent"]
    agree = sum(row["reproduced"] for row in others)
    assuming = sum(1 for record in records if record["basis"] == "independent"
                   and record.get("assumes") and record["status"] == "reproduced")
    text = (f"{len(records)} claims; independent: {independent['reproduced'] - assuming} of "
            f"{sum(independent.values())} reproduced"
            + (f" (and {assuming} more that rest on our position loop)" if assuming else "")
            + f"; calibrated, construction or requirement: "
            f"{agree} of {sum(sum(row.values()) for row in others)} agree; "
            + (f"{consistent} consistent with the reconstruction's interval; "
               if (consistent := sum(row["consistent"] for row in table.values())) else "")
            + f"{sum(row['differs'] for row in table.values())} differ")
    for outcome in ("pending", "n/a", "no data", "invalid"):
        count = sum(row[outcome] for row in table.values())
        if count:
            text += f"; {count} {outcome}"
    return text


def headline(counts: Mapping[str, int]) -> str:
    """The ledger's counts in one line, as the README and the ledger page state them.

    >>> headline({"reproduced": 2, "differs": 1, "pending": 0, "n/a": 0})
    '3 claims: 2 reproduced, 1 differs, 0 pending, 0 n/a'
    >>> headline({"reproduced": 2, "differs": 0, "pending": 0, "n/a": 0, "invalid": 1})
    '3 claims: 2 reproduced, 0 differs, 0 pending, 0 n/a, 1 invalid'
    """
    total = sum(counts.values())
    shown = [status for status in OUTCOMES
             if status not in ("invalid", "no data", "consistent") or counts.get(status)]
    parts = ", ".join(f"{counts.get(status, 0)} {status}" for status in shown)
    return f"{total} claims: {parts}"
