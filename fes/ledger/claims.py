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
    over the leads and springs that every rounding of the thesis's printed numbers allows
    (appendix A.2; computed at the two outermost corners, keys ``<value>@lead_min`` and
    ``<value>@lead_max``, and at the rig file's own point, which lies on the reconstruction's
    curve). Our data cannot tell such a claim from a reproduction, nor confirm it. The margins the
    reconstruction reads are never consistent: they agree by calibration;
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
BASES = ("independent", "calibrated", "construction", "requirement", "synthetic bench")
"""What a comparison rests on, by the rule of :data:`BASIS_RULE`. ``independent``: ours comes
from our data and methods without the thesis number; ``calibrated``: the thesis number (or one it
depends on) fixed an unknown of ours, so agreement is expected; ``construction``: ours is
arithmetic on the thesis's own inputs, or recovers a synthetic truth that was set to the thesis's
value; ``requirement``: a target of section 3.1.2, tested on our rig; ``synthetic bench``: ours is
read off the virtual rig's logs (its experiments, or a property of its records that no truth
sets), which stand in for the thesis's bench and cannot reproduce a bench result. Only an
independent agreement counts as reproduced in the headline; the synthetic bench is counted
apart."""
BASIS_RULE = (
    "A claim's basis follows from what its value reads (the stage graph of fes.pipeline, "
    "walked to its inputs), in this order: "
    "(1) synthetic bench, where the value is read off the virtual rig's logs themselves: its "
    "experiment logs, or a property of its identification records that no truth sets; "
    "(2) requirement, for a target of thesis section 3.1.2; "
    "(3) calibrated, where the thesis number is one the reconstruction reads (the margins of "
    "Figure 4.13), or where the value reads the lead and spring recovered from the printed "
    "controller and its outcome changes over the leads the reconstruction searched (4 to 6 mm "
    "at the zero pair's k l^2): its agreement then holds only near the recovered constants; "
    "(4) construction, where the value estimates a truth of the virtual rig that was set to the "
    "thesis's value, or reads the thesis's inputs alone (with the recovered constants), none of "
    "our data or methods; "
    "(5) independent otherwise.")
"""The rule that :func:`derived_basis` applies and the registry's bases must follow (the
ledger page states it; ``tests/test_claims.py`` walks the graph and checks every claim)."""
STATUSES = ("reproduced", "consistent", "differs", "pending")
INTERVAL_ENDS = ("lead_min", "lead_max")
"""The two outermost corners of the reconstruction over every rounding
(:func:`fes.reconstruction.rounding_study`) at which a claim that depends on the reconstructed
lead and spring is also computed."""
OUTCOMES = STATUSES + ("n/a", "no data", "invalid")
"""What a comparison can give: an expected status, ``n/a`` on a folder that is not the thesis
reference, ``no data`` where the folder lacks the logs the value needs, or ``invalid`` for a value
that is not finite."""


def printed_half_unit(printed: str) -> float:
    """Half a unit of the last printed digit: the tolerance a printed number implies.

    Parameters
    ----------
    printed : str
        A number as printed, e.g. ``"0.9807"`` or ``"7.92e-5"``.

    Returns
    -------
    float
        Half of ten to the power of the last printed digit's exponent.

    Examples
    --------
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
    reading: str = ""
    """Where the thesis states a quality in words ("very low", "similar", "close to"), the
    threshold ``printed`` is our reading of those words, stated here; empty where the number is
    the thesis's own."""
    counted_in: str = ""
    """The id of another claim that rests on the same computation (the thesis states one result
    twice): this claim is shown, but the headline counts the computation once, under that id."""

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
        """Whether ``ours`` reproduces the claim.

        Parameters
        ----------
        ours : float
            Our value of the claim's quantity, in the claim's unit.

        Returns
        -------
        bool
            For ``"="``, whether ``ours`` lies within :attr:`allowed_deviation` of the thesis's
            value; for a bound, whether ``ours`` satisfies it.
        """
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
                          printed: str, value_name: str = "", **kwargs) -> tuple[Claim, ...]:
    """The same claim once for the printed controller and once for ours; a keyword given as a
    dict (``{"printed": ..., "ours": ...}``) differs between the two; ``value_name`` is the value's
    name where it is not the claim's."""
    return tuple(Claim(f"{group}.{which}.{name}", where, f"{quantity} ({label})", unit, printed,
                       f"{group}.{which}.{value_name or name}",
                       **{key: value[which] if isinstance(value, dict) else value
                          for key, value in kwargs.items()})
                 for which, label in CONTROLLERS)


PRINTED_ARITHMETIC = ("arithmetic on the thesis's printed controller (eq. 4.29), its plant "
                      "(eq. 3.24) and weights (eqs. 4.26-4.30), with the recovered lead and "
                      "spring")
"""The basis note of every claim computed from the thesis's own design alone."""
PRINTED_CONSTRUCTION_OURS_INDEPENDENT = {
    "basis": {"printed": "construction", "ours": "independent"},
    "basis_note": {"printed": PRINTED_ARITHMETIC, "ours": ""}}
"""The bases of a claim made for both controllers whose agreement does not rest on the
calibration: arithmetic on the thesis's design for the printed one, our own for ours."""
RECOVERED_ONLY_NEAR = ("the value reads the lead and spring recovered from the printed controller "
                       "(appendix A), and its outcome changes over the leads the reconstruction "
                       "searched (4 to 6 mm)")
"""The basis note of a claim the rule calls calibrated for its dependence on the lead."""


def _low_frequency_map(source: str, output: str, name: str, figure: str,
                       relation: str, value_of: tuple[str, str] | None = None,
                       counted_in: str = "") -> Claim:
    """A thesis statement that a loop map's gain is above (or below) 0 dB at low frequencies;
    ``value_of`` names another map whose computation gives the same number."""
    sources = {"d": "input disturbance", "n": "sensor noise"}
    word, extreme = ("higher", "smallest") if relation == ">" else ("lower", "largest")
    key = f"design.printed.map_{source}_to_{output}_low"
    computed_source, computed_output = value_of or (source, output)
    value = (f"design.printed.map_{computed_source}_to_{computed_output}_low_"
             f"{'min' if relation == '>' else 'max'}_dB")
    note = (f"the thesis: '{word} than 0 dB for all low frequencies', from the units of the map; "
            "'low frequencies' is our band (0.01-1 rad/s)")
    if value_of:
        note += (f"; with r = n = 0 the error is minus the output, so this gain is that of "
                 f"{computed_source} -> {computed_output}: one computation")
    return Claim(key, f"section 4.6, Figure {figure}",
                 f"gain from the {sources[source]} to the {name} at low frequencies ({extreme}, "
                 "0.01-1 rad/s)", "dB", "0", value, relation=relation, status="reproduced",
                 note=note, basis="construction", basis_note=PRINTED_ARITHMETIC,
                 counted_in=counted_in)


def _map_direction(key: str, figure: str, quantity: str, relation: str, words: str,
                   printed: str = "0", **kwargs) -> Claim:
    """A direction the thesis reads off one of the loop maps of the printed controller
    (section 4.6): a difference of band gains, or a gain, against a number."""
    return Claim(f"design.printed.{key}", f"section 4.6, Figure {figure}", quantity, "dB",
                 printed, f"design.printed.{key}_dB", relation=relation,
                 status=kwargs.pop("status", "reproduced"),
                 note=f"the thesis: '{words}'. Low band 0.01-1 rad/s, high band 1000-3000 rad/s "
                      "(ours: the thesis names no band)",
                 basis="construction", basis_note=PRINTED_ARITHMETIC, **kwargs)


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
          basis="synthetic bench"),
    Claim("ident.validation", "section 3.3.2",
          "VAF of our model on the validation record, a record it was not fitted to", "%",
          "97.3", "ident.validation_vaf_pct", relation=">=", status="reproduced",
          note="the thesis: 'the obtained model is verified and validated with other sets of "
               "data'; ours is our model (with friction) on our synthetic validation record",
          reading="'validated': the model explains another record at least as well as the "
                  "thesis's model explained its own (97.3 %)",
          basis="synthetic bench"),
    Claim("ident.damping_spread", "section 4.7.3",
          "largest B of one identification record against the joint estimate (or the joint "
          "against it), in per cent of the smaller", "%", "115",
          "ident.damping_record_ratio_pct", status="differs",
          note="the thesis takes 15 % for B 'from different system identification results'; "
               "our synthetic records come from one truth with little noise, so their estimates "
               "of B agree far more closely",
          reading="'15 % from different identification results': one record's B up to 115 % "
                  "of another's",
          basis="synthetic bench"),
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
               "central controller was computed (appendix A.3)", basis="construction",
          basis_note=PRINTED_ARITHMETIC),
    Claim("design.printed.gain_margin_dB", "Figure 4.13",
          "gain margin of L = P K (the thesis's printed controller, eq. 4.29)", "dB", "10.3",
          "design.printed.gain_margin_dB", status="reproduced",
          note="the rig file's lead and spring lie on the reconstruction's curve, inside the "
               "interval where both margins round to the printed ones: agreement by calibration",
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
          "design.printed.phase_margin_deg", status="reproduced",
          note="the rig file's lead and spring lie on the reconstruction's curve, inside the "
               "interval where both margins round to the printed ones: agreement by calibration",
          basis="calibrated",
          basis_note="the lead (and with it the spring constant) was chosen so that the printed "
                     "controller gives these margins (appendix A.2)"),
    Claim("design.ours.phase_margin_deg", "Figure 4.13",
          "phase margin of L = P K (our central controller at the same gamma bound)", "deg",
          "38.6", "design.ours.phase_margin_deg", status="reproduced", basis="calibrated",
          basis_note="the lead (and with it the spring constant) was chosen so that the printed "
                     "controller gives these margins (appendix A.2); our plant has that lead and "
                     "spring"),
    _low_frequency_map("d", "e", "error", "4.19", ">"),
    _low_frequency_map("d", "y", "output", "4.21", ">", value_of=("d", "e"),
                       counted_in="design.printed.map_d_to_e_low"),
    _low_frequency_map("n", "u", "control current", "4.23", "<"),
    _map_direction("map_r_to_e_low_vs_high", "4.16",
                   "gain of r -> e: largest at low frequencies less smallest at high frequencies",
                   "<", "error is suppressed more for the lower frequencies"),
    _map_direction("map_r_to_u_peak", "4.17",
                   "gain of r -> u, largest over all frequencies (0.01-1e4 rad/s), dB re 1 A/N",
                   "<", "the gain of the transfer function between r to u is small for all "
                        "frequencies ... from the respective units of r [N] and u [A]"),
    _map_direction("map_r_to_y_high_vs_low", "4.18",
                   "gain of r -> y: largest at high frequencies less smallest at low frequencies",
                   "<", "the reference is tracked more closely for the lower frequencies and is "
                        "not responded for the higher frequencies"),
    _map_direction("map_d_to_u_low_vs_high", "4.20",
                   "gain of d -> u: smallest at low frequencies less largest at high frequencies",
                   ">", "the required controller gain should be higher in low frequencies"),
    _map_direction("map_n_to_e_high_extreme", "4.22",
                   "gain of n -> e at high frequencies, the one farthest from 0 dB", "=",
                   "the noise is directly seen on the error", tolerance=1.0,
                   reading="'directly seen': a gain within 1 dB of unity over the high band"),
    _map_direction("map_n_to_y_high_max", "4.24",
                   "gain of n -> y at high frequencies, largest", "<",
                   "the noise is not effective on the error in high frequencies",
                   reading="'not effective': a gain below unity over the high band"),
    Claim("design.printed.bandwidth_Hz", "Figure 4.15",
          "closed-loop bandwidth with the prefilter (the thesis's printed controller)", "Hz",
          "11.1", "design.printed.bandwidth_Hz", status="reproduced",
          note="ours is the -3 dB frequency of |F T|, our definition: the thesis does not state "
               "its own and reads the value off a plot",
          basis="calibrated",
          basis_note="the printed controller on the thesis's plant, whose lead and spring were "
                     "recovered from that controller's margins (appendix A.2)"),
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
                           "%", "951", status={"printed": "differs", "ours": "reproduced"},
                           note={"printed": "the printed controller cancels the resonance with "
                                            "rounded zeros, so its margin moves with the "
                                            "reconstructed spring constant, and stays below the "
                                            "thesis's over every rounding the printed digits "
                                            "allow; brute force over the box lies inside our "
                                            "bracket",
                                 "ours": "the thesis's 951 % belongs to its printed controller; "
                                         "ours is our redo of its design (the central controller "
                                         "at the same bound on our plant), and agrees only near "
                                         "the recovered lead: at 4 or 6 mm it does not; brute "
                                         "force over the box lies inside our bracket"},
                           basis={"printed": "construction", "ours": "calibrated"},
                           basis_note={"printed": PRINTED_ARITHMETIC,
                                       "ours": RECOVERED_ONLY_NEAR}),
    *_for_both_controllers("robust", "rs_margin_upper_pct", "section 4.7.3",
                           "size of the smallest destabilizing perturbation found (1 / peak of "
                           "the mu lower bound)", "%", "964", relation="<=", status="reproduced",
                           basis="calibrated", basis_note=RECOVERED_ONLY_NEAR,
                           note="the thesis's 964 % is the destabilizing perturbation robuststab "
                                "found: a perturbation that size destabilizes, so the margin is "
                                "at most 964 %. Ours is an exact real perturbation (det(I - M "
                                "Delta) = 0 solved for real Delta); one smaller than 964 % agrees "
                                "with the thesis's bound and closes the gap to the upper bound "
                                "more tightly"),
    *_for_both_controllers("robust", "rs_critical_frequency_rad_s",
                           "section 4.7.3, Figure 4.32",
                           "frequency of the destabilizing perturbation", "rad/s", "49.4",
                           status="consistent",
                           note="the thesis's 49.4 rad/s is where mu peaks in Figure 4.32. Ours is "
                                "where the closed-loop poles of the destabilizing perturbation "
                                "cross the imaginary axis, the peak of the lower bound: the upper "
                                "bound's own peak is so flat that its place moves by 2e-4 of "
                                "itself with the last bits of the inputs, too little defined to "
                                "compare to three digits",
                           **PRINTED_CONSTRUCTION_OURS_INDEPENDENT),
    *_for_both_controllers("robust", "robustly_stable", "section 4.7.3",
                           "robust stability margin, lower bound (the thesis: 'robustly stable "
                           "for the modeled uncertainty')", "%", "100",
                           value_name="rs_margin_lower_pct", relation=">",
                           status="reproduced",
                           note="robustly stable: the mu upper bound stays below 1, a margin "
                                "above 100 % of the box",
                           **PRINTED_CONSTRUCTION_OURS_INDEPENDENT,
                           counted_in={"printed": "robust.printed.rs_margin_lower_pct",
                                       "ours": "robust.ours.rs_margin_lower_pct"}),
    Claim("robust.printed.rp_margin_pct", "section 4.7.3",
          "robust performance margin (the thesis's printed controller)", "%", "100",
          "robust.printed.rp_margin_pct", status="differs",
          note="sensitive to the reconstructed spring constant, like the stability margin: a few "
               "per cent of k moves it by several per cent", basis="construction",
          basis_note=PRINTED_ARITHMETIC),
    Claim("robust.ours.rp_margin_pct", "section 4.7.3",
          "robust performance margin (our central controller)", "%", "100",
          "robust.ours.rp_margin_pct", status="reproduced",
          note="1 / peak of the mixed mu upper bound of N with the performance block; it agrees "
               "only near the recovered lead (the ledger page's table gives it at 4 and 6 mm)",
          basis="calibrated", basis_note=RECOVERED_ONLY_NEAR),
    Claim("robust.printed.rp_worst_gain", "section 4.7.3, Figure 4.33",
          "worst-case gain at 100 % of the modelled uncertainty (the thesis's printed "
          "controller)", "", "0.998", "robust.printed.rp_worst_gain", status="differs",
          note="the same few per cent as the performance margin", basis="construction",
          basis_note=PRINTED_ARITHMETIC),
    Claim("robust.ours.rp_worst_gain", "section 4.7.3, Figure 4.33",
          "worst-case gain at 100 % of the modelled uncertainty (our central controller)", "",
          "0.998", "robust.ours.rp_worst_gain", status="consistent",
          note="largest weighted closed-loop gain over the box's grid and the frequencies",
          basis="independent"),
    *_for_both_controllers("robust", "rp_critical_frequency_rad_s", "section 4.7.3, Figure 4.33",
                           "frequency of the worst-case gain", "rad/s", "54.5",
                           status="consistent",
                           note="the worst-case gain is flat near its peak, so its frequency "
                                "moves with small changes of the plant; ours is placed by a "
                                "parabola through the three largest samples of the refined grid",
                           **PRINTED_CONSTRUCTION_OURS_INDEPENDENT),
    *_for_both_controllers("robust", "rp_achieved", "section 4.7.3",
                           "robust performance margin (the thesis: 'achieves performance "
                           "robustness to modeled uncertainty')", "%", "100",
                           value_name="rp_margin_pct", relation=">=",
                           status={"printed": "differs", "ours": "differs"},
                           note="robust performance: the mixed mu upper bound of N with the "
                                "performance block stays at or below 1, a margin of at least "
                                "100 %", basis="calibrated", basis_note=RECOVERED_ONLY_NEAR,
                           counted_in={"printed": "robust.printed.rp_margin_pct",
                                       "ours": "robust.ours.rp_margin_pct"}),
    Claim("robust.printed.rp_peak_near_bandwidth", "section 4.7.3, Figure 4.33",
          "frequency of the worst-case gain over the closed-loop bandwidth (the thesis's printed "
          "controller)", "", "1", "robust.printed.rp_peak_over_bandwidth", tolerance=0.5,
          status="reproduced",
          note="the thesis: the peak at 54.5 rad/s 'is quite close to the bandwidth of the "
               "system'; the bandwidth is ours (-3 dB of |F T|, in rad/s)",
          reading="'quite close': within half the bandwidth either side (a ratio of 0.5 to 1.5)",
          basis="calibrated", basis_note=RECOVERED_ONLY_NEAR),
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
          note="the thesis averages |Fs| over the 'high frequency range', where the feedback does "
               "not already compensate the disturbance, and names no band. Our reading: from the "
               "closed-loop bandwidth, where the feedback stops compensating, to the Nyquist "
               "frequency, the highest the bench acts on; there |Fs| has fallen below 0.05. Two "
               "other readings land inside the printed digits (values "
               "ff.constant_gain_1_to_50_Hz, the identification's band, and "
               "ff.constant_gain_0p5_to_500_Hz), so the thesis's band was probably a wide one "
               "starting near 1 Hz: the number rests on the reading",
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
               "eliminated, which a reduction by this ratio does not bear out. At a 6 mm lead "
               "the ratio is above 1",
          basis="calibrated", basis_note=RECOVERED_ONLY_NEAR,
          assumes=POSITION_LOOP),
    Claim("sim.feedforward_highly_eliminated", "section 6.1, Figures 5.6-5.7",
          "largest deviation with feedforward over that without, the larger of the 5 mm and "
          "10 mm moves", "", "0.5", "sim.feedforward_largest_deviation_ratio", relation="<=",
          status="differs",
          note="the thesis: the surplus force 'is highly eliminated through proposed "
               "feedforward controller'; in our simulation the constant feedforward lowers the "
               "largest deviation, but by less than half", basis="independent",
          reading="'highly eliminated': at least halved, for both moves",
          assumes=POSITION_LOOP),
    Claim("sim.uncertain_unstable_runs", "section 5.1, Figures 5.8-5.9",
          "unstable runs among the sampled uncertain plants", "", "0",
          "sim.uncertain_unstable_runs", relation="<=", status="reproduced",
          note="200 seeded samples uniform in the box; a plant counts as unstable when its "
               "sampled closed loop has an eigenvalue on or outside the unit circle",
          basis="independent"),
    Claim("sim.uncertain_similar", "section 5.1, Figures 5.8-5.9",
          "largest deviation after the 5 mm move over the sampled uncertain plants, over the "
          "nominal run's (both with noise)", "", "1.25", "sim.uncertain_deviation_ratio",
          relation="<=", status="reproduced",
          note="the thesis: 'the responses are similar for the corresponding responses with "
               "nominal parameters'; 200 seeded plants from the box", basis="independent",
          reading="'similar': the worst sampled plant's largest deviation within a quarter of "
                  "the nominal one's",
          assumes=POSITION_LOOP),
    Claim("sim.uncertain_input_admissible", "section 5.1, Figures 5.8-5.9",
          "largest current command of any sampled uncertain run", "A", "3",
          "sim.uncertain_peak_current_A", relation="<", status="reproduced",
          note="the thesis: 'the effect on the input is greater, yet, still in the admissible "
               "range'; the simulation clips the current at the driver's limit, so a run that "
               "reaches it saturates", basis="independent",
          reading="'the admissible range': below the driver's 3 A of rig.toml, which the thesis "
                  "does not print",
          assumes=POSITION_LOOP),
    Claim("sim.noise_response", "section 5.1, Figures 5.3-5.4",
          "standard deviation of the true force over the hold with load-cell noise, over the "
          "1000 N final value", "%", "1", "sim.noise_force_std_pct", relation="<=",
          status="reproduced",
          note="the thesis: 'the response to the noise can be regarded as very low relative to "
               "the final value of the step command'", basis="independent",
          reading="'very low': below 1 % of the final value"),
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
          basis="synthetic bench",
          assumes=POSITION_LOOP),
    Claim("exp.disturbance_10mm_deviation", "section 5.2.2, Figure 5.13",
          "largest force deviation after the 10 mm move, experiment", "N", "100",
          "exp.disturbance_10mm_max_deviation_N", tolerance=50.0, status="differs",
          note="'around 100 N': one significant figure; synthetic experiment, our position "
               "controller; read off the force error smoothed over 15 ms", basis="synthetic bench",
          assumes=POSITION_LOOP),
    Claim("exp.disturbance_recovery", "section 5.2.2, Figures 5.12-5.13",
          "time for the disturbance to die out, experiment", "s", "0.45",
          "exp.disturbance_5mm_recovery_time_s", status="differs",
          note="ours: until the logged force error, smoothed over 15 ms, stays within 20 N. On "
               "the virtual rig the recovery is as fast as in our simulation: its friction, delay "
               "and driver do not slow it the way the thesis's bench was slowed (0.45 s against "
               "0.35 s in the thesis's simulation)", basis="synthetic bench",
          assumes=POSITION_LOOP),
    Claim("exp.disturbance_10mm_recovery", "section 5.2.2, Figures 5.12-5.13",
          "time for the 10 mm disturbance to die out, experiment", "s", "0.45",
          "exp.disturbance_10mm_recovery_time_s", status="differs",
          note="the thesis gives one time for both moves; ours: until the logged force error, "
               "smoothed over 15 ms, stays within 20 N", basis="synthetic bench",
          assumes=POSITION_LOOP),
    Claim("exp.feedforward_5mm_recovery", "section 5.2.2, Figure 5.14",
          "time to die out with feedforward over that without, 5 mm move, experiment", "", "1",
          "exp.feedforward_5mm_recovery_ratio", relation="<", status="differs",
          note="the thesis: the settling time of the transition decreases with the feedforward. "
               "On the virtual rig the smoothed error of the 5 mm move takes longer to stay "
               "within 20 N with the constant feedforward than without it (the error is smaller, "
               "but its tail crosses the band later)",
          basis="synthetic bench",
          assumes=POSITION_LOOP),
    Claim("exp.feedforward_10mm_recovery", "section 5.2.2, Figure 5.15",
          "time to die out with feedforward over that without, 10 mm move, experiment", "", "1",
          "exp.feedforward_10mm_recovery_ratio", relation="<", status="reproduced",
          note="the thesis: the settling time of the transition decreases with the feedforward. "
               "On the virtual rig the smoothed error of the 10 mm move with feedforward never "
               "leaves the 20 N band (a recovery time of 0), so the ratio is 0",
          basis="synthetic bench",
          assumes=POSITION_LOOP),
    Claim("exp.feedforward_5mm", "section 5.2.2, Figure 5.14",
          "largest deviation with feedforward over that without, 5 mm move, experiment", "",
          "1", "exp.feedforward_5mm_deviation_ratio", relation="<", status="reproduced",
          note="the thesis states a decrease (ratio below 1); it calls the disturbance highly "
               "eliminated, which a reduction by this ratio does not bear out",
          basis="synthetic bench",
          assumes=POSITION_LOOP),
    Claim("exp.feedforward_10mm", "section 5.2.2, Figure 5.15",
          "largest deviation with feedforward over that without, 10 mm move, experiment", "",
          "1", "exp.feedforward_10mm_deviation_ratio", relation="<", status="reproduced",
          note="the thesis states a decrease (ratio below 1); it calls the disturbance highly "
               "eliminated, which a reduction by this ratio does not bear out",
          basis="synthetic bench",
          assumes=POSITION_LOOP),
    Claim("exp.amplitude_ratio_12Hz", "section 5.2.2, Figure 5.16",
          "force amplitude ratio of a 12 Hz sine, experiment", "", "0.707",
          "exp.amplitude_ratio_12Hz", relation=">=", status="differs",
          note="'just above 0.707'; ours is just below: the virtual rig's delay and driver lag "
               "cost a little amplitude at 12 Hz. Ours is the logged force's amplitude over the "
               "commanded one, which the log gives only after the prefilter: its reference's "
               "amplitude divided by the prefilter's gain at the fitted frequency",
          basis="synthetic bench"),
    Claim("exp.recovery_slower", "section 5.2.2",
          "recovery time after the 5 mm move, experiment over simulation", "", "1",
          "exp.recovery_over_simulation", relation=">", status="differs",
          note="the thesis: the bench recovers in about 0.45 s against 0.35 s in its simulation; "
               "ours on the same criterion (the error, smoothed over 15 ms in the log, staying "
               "within 20 N). The virtual rig is the model the simulation runs, with its "
               "imperfections, and recovers as fast", basis="synthetic bench",
          assumes=POSITION_LOOP),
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
    interval, its two ends under ``<id>@low`` and ``<id>@high``.

    Parameters
    ----------
    result : ClaimResult
        A compared claim.

    Returns
    -------
    dict
        Pin key to value; empty for a claim without a value and without an interval.
    """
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
    """Our value's range over the reconstruction's interval (appendix A.2), for a claim that
    depends on the reconstructed lead and spring; ``None`` for the others."""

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
            "reading": claim.reading, "counted_in": claim.counted_in,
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
    """The range of a value over the reconstruction's interval: the smallest and largest of its
    values at the two outermost corners of every rounding (``<key>@lead_min``, ``<key>@lead_max``,
    appendix A.2) and at the rig file's own point, which lies on the reconstruction's curve
    (``<key>``); ``None`` where the corners were not computed or a value is not finite.

    Parameters
    ----------
    values : Mapping[str, float]
        Our computed values by dotted key, with the interval ends keyed ``<key>@<end>``.
    key : str
        The value's dotted key.

    Returns
    -------
    tuple of float or None
        (smallest, largest) of the three values, or None.
    """
    ends = [values.get(f"{key}@{end}") for end in INTERVAL_ENDS] + [values.get(key)]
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
    claims
        The claims to compare (default: the registry, :data:`CLAIMS`).
    no_data
        Prefixes of value keys (``exp.``) whose logs the folder does not have: their claims read
        ``no data`` instead of ``pending``.

    Returns
    -------
    Ledger
        One :class:`ClaimResult` per claim, in the order of ``claims``, with its outcome and,
        where the values hold one, its lead interval (:func:`lead_interval`).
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

    Parameters
    ----------
    relation : str
        The claim's relation: ``"="``, ``"<="``, ``">="``, ``"<"`` or ``">"``.
    value : str
        The value as printed.
    unit : str
        Its unit (``""`` for none).

    Returns
    -------
    str
        The value in words, with its unit.

    Examples
    --------
    >>> thesis_text(">=", "0.707", ""), thesis_text("<=", "10", "%"), thesis_text("=", "750", "N")
    ('at least 0.707', 'at most 10 %', '750 N')
    """
    words = {"=": "", "<=": "at most ", ">=": "at least ", "<": "below ", ">": "above "}[relation]
    return f"{words}{value}{f' {unit}' if unit else ''}"


def derived_basis(claim: Claim, kinds: Iterable[str], reads_logs: bool, estimates_truth: bool,
                  calibration_target: bool, outcome_changes: bool) -> str:
    """The basis :data:`BASIS_RULE` gives a claim, from what its value reads.

    Parameters
    ----------
    claim
        The claim.
    kinds
        The kinds of every input its value reads, walked through the stage graph: ``thesis``
        (a number the thesis states, taken as given), ``recovered`` (the lead and spring
        inferred from the printed controller), ``ours`` (our data's estimates and our methods),
        ``synthetic logs`` (the virtual rig's records).
    reads_logs
        Whether the value is read off the virtual rig's logs themselves (not through a model
        identified from them).
    estimates_truth
        Whether the value estimates a truth of the virtual rig that was set to the thesis's value.
    calibration_target
        Whether the reconstruction reads the claim's thesis number.
    outcome_changes
        Whether the claim's outcome changes over the leads the reconstruction searched.

    Returns
    -------
    str
        One of :data:`BASES`.
    """
    kinds = set(kinds)
    if reads_logs and not estimates_truth:
        return "synthetic bench"
    if claim.where.startswith("section 3.1.2"):
        return "requirement"
    if calibration_target or ("recovered" in kinds and outcome_changes):
        return "calibrated"
    if estimates_truth or kinds <= {"thesis", "recovered"}:
        return "construction"
    return "independent"


def basis_counts(records: Iterable[Mapping]) -> dict[str, dict[str, int]]:
    """How many claims of each basis have each outcome, from ``Ledger.records()`` (or the
    ``claims`` of ``_build/ledger.json``); a claim counted in another (``counted_in``) is left
    out, so that each computation counts once.

    Parameters
    ----------
    records : Iterable[Mapping]
        Claim records with ``basis``, ``status`` and optionally ``counted_in``.

    Returns
    -------
    dict
        Each basis of :data:`BASES` to the count of each outcome of :data:`OUTCOMES`.
    """
    table = {basis: dict.fromkeys(OUTCOMES, 0) for basis in BASES}
    for record in records:
        if not record.get("counted_in"):
            table[record["basis"]][record["status"]] += 1
    return table


def headline_counts(records: Iterable[Mapping]) -> dict[str, int]:
    """The numbers of the headline (:func:`basis_headline`), by name, for prose that states them.

    Parameters
    ----------
    records
        ``Ledger.records()`` (or the ``claims`` of ``_build/ledger.json``).

    Returns
    -------
    dict
        ``claims`` and ``computations`` (claims counted in another left out);
        ``independent`` and ``independent_reproduced`` (without those that rest on our position
        loop), ``assuming`` (independent reproductions that do); ``others`` and
        ``others_agree`` (calibrated, construction, requirement); ``bench`` and
        ``bench_agree`` (the synthetic bench); ``consistent``, ``differs`` and every other
        outcome's count.
    """
    records = list(records)
    table = basis_counts(records)
    others = [table[basis] for basis in ("calibrated", "construction", "requirement")]
    assuming = sum(1 for record in records if record["basis"] == "independent"
                   and not record.get("counted_in")
                   and record.get("assumes") and record["status"] == "reproduced")
    counts = {
        "claims": len(records),
        "computations": sum(1 for record in records if not record.get("counted_in")),
        "independent": sum(table["independent"].values()),
        "independent_reproduced": table["independent"]["reproduced"] - assuming,
        "assuming": assuming,
        "others": sum(sum(row.values()) for row in others),
        "others_agree": sum(row["reproduced"] for row in others),
        "bench": sum(table["synthetic bench"].values()),
        "bench_agree": table["synthetic bench"]["reproduced"],
    }
    for outcome in OUTCOMES:
        if outcome != "reproduced":
            counts[outcome] = sum(row[outcome] for row in table.values())
    return counts


def basis_headline(records: Iterable[Mapping]) -> str:
    """The ledger in one line, counting as reproduced only the independent claims, the synthetic
    bench apart, and each computation once (:func:`headline_counts`).

    Parameters
    ----------
    records : Iterable[Mapping]
        ``Ledger.records()`` (or the ``claims`` of ``_build/ledger.json``).

    Returns
    -------
    str
        The headline.

    Examples
    --------
    >>> basis_headline([{"basis": "independent", "status": "reproduced"},
    ...                 {"basis": "independent", "status": "differs"},
    ...                 {"basis": "construction", "status": "reproduced"}])
    '3 claims; independent: 1 of 2 reproduced; calibrated, construction or requirement: 1 of 1 agree; 1 differ'
    >>> basis_headline([{"basis": "synthetic bench", "status": "reproduced"},
    ...                 {"basis": "construction", "status": "reproduced", "counted_in": "x"}])
    '2 claims, 1 computation; independent: 0 of 0 reproduced; on the synthetic bench: 1 of 1 agree; 0 differ'
    """
    n = headline_counts(records)
    text = (f"{n['claims']} claims"
            + (f", {n['computations']} computation{'s' if n['computations'] != 1 else ''}"
               if n["computations"] != n["claims"] else "")
            + f"; independent: {n['independent_reproduced']} of {n['independent']} reproduced"
            + (f" (and {n['assuming']} more that rest on our position loop)"
               if n["assuming"] else ""))
    if n["others"]:
        text += (f"; calibrated, construction or requirement: {n['others_agree']} of "
                 f"{n['others']} agree")
    if n["bench"]:
        text += f"; on the synthetic bench: {n['bench_agree']} of {n['bench']} agree"
    text += ("; " + (f"{n['consistent']} consistent with the reconstruction's interval; "
                     if n["consistent"] else "") + f"{n['differs']} differ")
    for outcome in ("pending", "n/a", "no data", "invalid"):
        if n[outcome]:
            text += f"; {n[outcome]} {outcome}"
    return text


def headline(counts: Mapping[str, int]) -> str:
    """The ledger's counts in one line, as the README and the ledger page state them.

    Parameters
    ----------
    counts : Mapping[str, int]
        The count of each outcome (:meth:`Ledger.counts`).

    Returns
    -------
    str
        The total, then each outcome's count; ``invalid``, ``no data`` and ``consistent`` only
        where their count is not zero.

    Examples
    --------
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
