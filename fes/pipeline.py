"""The stages of the companion wired together for one data folder.

Each stage is a pure function of the data folder (:class:`fes.data.DataFolder`), its own parameters
and the stages before it, and returns a frozen result: frozen dataclasses, read-only arrays,
read-only mappings. Every stage goes through the content-addressed cache of :mod:`fes.cache`, so
the notebooks of a build, the tests and the command line compute each stage once per input::

    identification ──> plants ──> designs ──┬──> robustness (printed, ours, optimal)
                                            └──> setup ──> simulations ──> observer
    experiments (the folder's logs)
    all of them ──> values (by group) ──> ledger

This module only wires: the algorithms live in the modules they belong to, and the key numbers of
each result are named in :mod:`fes.values`. The stage modules are imported inside the stages, so
that a caller that only needs a cached ledger (the ledger page, ``python -m fes report``) does not
import python-control.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Callable, Mapping, TypeVar

from fes import cache
from fes.ledger import claims
from fes.folder.data import DataFolder, RigDataError

import numpy as np

if TYPE_CHECKING:
    from fes.folder.choices import DesignChoices
    from fes.design import feedforward, reconstruction, robust, synthesis
    from fes.modelling import ident
    from fes.sim import scenarios, simulate
    from fes.lti import weights
    from fes.folder.params import ForcePlantParameters

T = TypeVar("T")


def _stage(name: str, rig: DataFolder, compute: Callable[[], T], **parameters: Any) -> T:
    """Run ``compute`` through the stage cache for this folder, stage and parameters."""
    root = cache.cache_dir()
    if cache.enabled() and root.resolve().is_relative_to(rig.directory.resolve()):
        raise RigDataError(str(root), "the stage cache would be written inside the data folder",
                           key=cache.DIR_VARIABLE,
                           expected="a cache folder outside the data folder, which fes never "
                                    "writes into")
    if not rig.content_digest:
        return cache.freeze(compute())
    return cache.cached(name, compute, data_digest=rig.content_digest, parameters=parameters,
                        data_name=rig.constants.name or rig.directory.name)


def compute_seconds(rig: DataFolder, stage: str, **parameters: Any) -> float:
    """How long a stage of this folder took when it was computed (its own time, without the
    stages before it); call the stage first. The pages quote it: a result read from the cache
    took almost no time to read.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    stage : str
        The stage's name.
    **parameters : Any
        The stage's parameters, as it was called with them.

    Returns
    -------
    float
        Seconds, or nan before the stage ran in this process.
    """
    return cache.compute_seconds(stage, rig.content_digest, parameters)


# --- chapter 3 ---------------------------------------------------------------------------------

def identification(rig: DataFolder) -> "ident.Identification | None":
    """Section 3.3 for the folder, or ``None`` if it lists no identification logs.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    Identification or None
        The identification (cached).
    """
    def compute():
        from fes.modelling import ident

        return ident.identify(rig) if rig.identification else None

    return _stage("identification", rig, compute)


@dataclass(frozen=True)
class Plants:
    """The force plants of chapter 3 for a data folder.

    ``ours``: Kp and Tp1 identified from the folder's logs (section 3.3, the model with friction),
    or the nominal process model of ``rig.toml`` without logs; kt, k and l from ``rig.toml``; J and
    B from eq. (3.22). ``thesis``: the plant on which the thesis's own results are checked, the
    nominal process model of ``rig.toml`` if it states one (for the reference rig, eq. 3.24), else
    ``ours``. ``source`` says where ours comes from; ``uncertainty`` is section 4.7.3's.
    """

    ours: "ForcePlantParameters"
    thesis: "ForcePlantParameters"
    source: str
    uncertainty: "robust.Uncertainty"


def plants(rig: DataFolder) -> Plants:
    """The plants of :class:`Plants` for a data folder.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    Plants
        The force plants and the uncertainty (cached).
    """
    def compute() -> Plants:
        from fes.design import robust
        from fes.folder import params

        c = rig.constants
        found = identification(rig)
        if found is None:
            ours = params.nominal_force_plant_parameters(c)
            source = "nominal process model of rig.toml"
        else:
            ours = params.force_plant_parameters(c, found.process_gain_rad_per_A_s,
                                                 found.process_time_constant_s)
            records = len(found.model.records)
            source = (f"identification from {records} estimation "
                      f"record{'s' if records != 1 else ''}")
        thesis = (ours if c.nominal_process_gain_rad_per_A_s is None
                  else params.nominal_force_plant_parameters(c))
        return Plants(ours, thesis, source, robust.Uncertainty(
            c.uncertainty_torque_constant, c.uncertainty_damping, c.uncertainty_spring_constant))

    return _stage("plants", rig, compute)


# --- chapter 4 ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class Designs:
    """The controllers of chapter 4 for a data folder, and what section 4.6-4.8 derive from them.

    ``printed``: eq. (4.29) on the thesis's plant, with the thesis's weights; ``optimal``: the
    optimal controller on our plant for the folder's weights (``choices``, :mod:`fes.choices`);
    ``ours``: the central controller on our plant at the bound the folder's gamma rule gives,
    ``gamma_rule_applied`` saying which (``bound``, ``fallback`` where the bound is below the
    optimum, or ``factor``). The gamma bound whose central controller has the printed
    controller's poles (appendix A) and how well it matches; the feedforward filter Fs = P2 / P1
    of eq. (4.44) with the thesis's P1 and with ours; the constant of eq. (4.45) by our rule
    (mean gain of Fs over the band where the feedforward acts) for each; the gain the runs of
    chapter 5 use (``None`` where the folder chooses the filter); the prefilter's answer to the
    1000 N step (section 4.6). ``identification_warnings``: the warnings of the identification
    the design rests on (:attr:`fes.ident.Identification.warnings`), which the statement, the
    report and the export carry.
    """

    printed: "synthesis.Design"
    ours: "synthesis.Design"
    optimal: "synthesis.Design"
    printed_gamma_bound: float
    printed_gamma_bound_mismatch: float
    feedforward_thesis: "feedforward.FeedforwardFilter"
    feedforward_ours: "feedforward.FeedforwardFilter"
    feedforward_constant: float
    prefilter_step: "weights.PrefilterStep"
    choices: "DesignChoices"
    gamma_rule_applied: str
    feedforward_ours_constant: float
    feedforward_gain: float | None
    feedforward_band_Hz: tuple[float, float]
    identification_warnings: tuple[str, ...] = ()

    def by_name(self, name: str) -> "synthesis.Design":
        """``printed``, ``ours`` or ``optimal``.

        Parameters
        ----------
        name : str
            One of :data:`DESIGNS`.

        Returns
        -------
        Design
            That design.

        Raises
        ------
        KeyError
            For another name.
        """
        if name not in DESIGNS:
            raise KeyError(f"no design {name!r}; choose from {DESIGNS}")
        return getattr(self, name)

    @property
    def weights_met(self) -> bool:
        """Whether our controller meets the performance weights: ||F_l(P, K)||_inf <= 1."""
        return self.ours.analysis.closed_loop_hinf_norm <= 1.0

    def statement(self) -> str:
        """One line on what this rig's design can and cannot meet, for the pages and
        ``python -m fes report`` (:func:`fes.synthesis.weights_statement`)."""
        from fes.design import synthesis

        text = synthesis.weights_statement(self.optimal.gamma, self.ours.gamma,
                                           self.ours.analysis.closed_loop_hinf_norm,
                                           self.gamma_rule_applied)
        count = len(self.identification_warnings)
        if count:
            text += (f" Caution: the identification this design rests on has {count} "
                     f"warning{'s' if count != 1 else ''}: "
                     + "; ".join(self.identification_warnings) + ".")
        return text


DESIGNS = ("printed", "ours", "optimal")


def _no_design(rig: DataFolder, cause: str) -> RigDataError:
    return RigDataError(str(rig.directory / "rig.toml"), f"no stabilizing H-infinity controller "
                        f"exists for this rig and these weights ({cause})",
                        key="[design] W1, W2, W3",
                        expected="weights the rig can meet: lower W1's low-frequency gain or "
                                 "raise W2 and W3's crossover (data/README.md, [design])")


def thesis_optimal_gamma() -> float:
    """The optimal gamma of the thesis's plant (eq. 3.24, the reference folder's nominal process
    model) for the thesis's weights: the denominator of the ``thesis_ratio`` gamma rule."""
    from fes.design import synthesis
    from fes.folder import choices, data, params
    from fes.modelling import model

    constants, _ = data.read_constants(data.DEFAULT_DATA_DIR / data.RIG_FILE)
    plant = model.force_plant_tf(params.nominal_force_plant_parameters(constants))
    return synthesis.design_optimal(plant, choices.thesis_weights()).gamma


def _central_by_rule(plant, chosen_weights, policy, optimal_gamma: float,
                     thesis_optimal_gamma: float | None = None):
    """The central controller at the bound the folder's gamma rule gives, and the rule applied
    (``bound``, ``fallback`` where the bound lies below the optimum, ``factor``, or
    ``thesis_ratio``: the thesis's bound over ``thesis_optimal_gamma``, the optimum of the
    thesis's plant and weights, times this rig's optimum)."""
    from fes.design import synthesis
    from fes.folder import choices

    if policy.rule == choices.THESIS_RATIO:
        bound = policy.value / thesis_optimal_gamma * optimal_gamma
        return synthesis.design_central(plant, chosen_weights, bound), choices.THESIS_RATIO
    if policy.rule == "bound":
        try:
            return synthesis.design_central(plant, chosen_weights, policy.value), "bound"
        except ValueError:
            return (synthesis.design_central(plant, chosen_weights,
                                             policy.fallback_factor * optimal_gamma), "fallback")
    return synthesis.design_central(plant, chosen_weights, policy.bound(optimal_gamma)), "factor"


def designs(rig: DataFolder) -> Designs:
    """The designs of :class:`Designs` for a data folder.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    Designs
        The printed, our and the optimal design, with the gamma rule applied (cached).

    Raises
    ------
    RigDataError
        If no stabilizing controller exists for the folder's weights (one line naming the cause
        and what to change in ``[design]``).
    """
    def compute() -> Designs:
        import slycot

        from fes.design import feedforward, reconstruction, synthesis
        from fes.folder import choices
        from fes.lti import weights
        from fes.modelling import model
        from fes.sim import scenarios

        p = plants(rig)
        c = rig.constants
        chosen = rig.design
        ours_tf, thesis_tf = model.force_plant_tf(p.ours), model.force_plant_tf(p.thesis)
        thesis_weights = choices.thesis_weights()
        printed = synthesis.evaluate_printed(thesis_tf, thesis_weights)
        own_weights = chosen.weights()
        failures = (ValueError, ArithmeticError, np.linalg.LinAlgError,
                    slycot.exceptions.SlycotError)
        try:
            optimal = synthesis.design_optimal(ours_tf, own_weights)
        except failures as error:
            raise _no_design(rig, f"optimal synthesis: {str(error).strip().splitlines()[-1]}")
        try:
            thesis_optimum = (thesis_optimal_gamma()
                              if chosen.gamma.rule == choices.THESIS_RATIO else None)
            ours, rule = _central_by_rule(ours_tf, own_weights, chosen.gamma, optimal.gamma,
                                          thesis_optimum)
        except failures as error:
            raise _no_design(rig, f"central controller: {str(error).strip().splitlines()[-1]}")
        if not ours.analysis.internally_stable:
            raise _no_design(rig, "the central controller does not stabilize the plant")
        gamma, mismatch = reconstruction.matching_gamma(
            printed.controller, synthesis.generalized_plant(printed.plant, printed.weights))
        filters = [feedforward.FeedforwardFilter(
            q.process_gain_rad_per_A_s, q.process_time_constant_s,
            c.position_process_gain_rad_per_A_s, c.position_process_time_constant_s)
            for q in (p.thesis, p.ours)]
        band = chosen.feedforward.band_Hz or (min(ours.analysis.bandwidth_Hz,
                                                  0.5 * c.sample_rate_Hz / 2),
                                              c.sample_rate_Hz / 2)
        thesis_constant = feedforward.mean_gain_over_band(filters[0], *band)
        ours_constant = feedforward.mean_gain_over_band(filters[1], *band)
        used = {"constant": chosen.feedforward.value, "mean_gain": ours_constant,
                "filter": None}[chosen.feedforward.rule]
        step = weights.prefilter_step(chosen.prefilter.transfer_function(), scenarios.STEP_N)
        found = identification(rig)
        return Designs(printed, ours, optimal, gamma, mismatch, filters[0], filters[1],
                       thesis_constant, step, chosen, rule, ours_constant, used,
                       (float(band[0]), float(band[1])),
                       () if found is None else tuple(found.warnings))

    return _stage("designs", rig, compute)


@dataclass(frozen=True)
class ControllerRobustness:
    """Section 4.7 for one controller: the robust-stability and robust-performance reports."""

    controller: str
    stability: "robust.StabilityReport"
    performance: "robust.PerformanceReport"


def _robustness_of(label: str, parameters: "ForcePlantParameters",
                   uncertainty: "robust.Uncertainty", design: "synthesis.Design"
                   ) -> ControllerRobustness:
    """Section 4.7 for one design on one plant."""
    from fes.design import robust

    return ControllerRobustness(
        label,
        robust.robust_stability(parameters, uncertainty, design.controller, design.weights),
        robust.robust_performance(parameters, uncertainty, design.controller, design.weights))


def robustness(rig: DataFolder, controller: str = "ours") -> ControllerRobustness:
    """Robust stability and performance (section 4.7) of a controller of :func:`designs`.

    ``printed`` is analysed on the thesis's plant, ``ours`` and ``optimal`` on ours, each with the
    uncertainty of ``rig.toml``.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    controller : str, optional
        One of :data:`DESIGNS`.

    Returns
    -------
    ControllerRobustness
        The mu analysis of section 4.7 (cached).

    Raises
    ------
    KeyError
        For a controller not in :data:`DESIGNS`.
    """
    def compute() -> ControllerRobustness:
        p = plants(rig)
        parameters = p.thesis if controller == "printed" else p.ours
        return _robustness_of(controller, parameters, p.uncertainty,
                              designs(rig).by_name(controller))

    if controller not in DESIGNS:
        raise KeyError(f"no design {controller!r}; choose from {DESIGNS}")
    return _stage("robustness", rig, compute, controller=controller)


def sampled_loops(rig: DataFolder) -> "sampled.SampledLoops":
    """The continuous, sampled and delayed sampled loops of our controller
    (:func:`fes.sampled.sampled_loops`, chapter 4's sampled-margins table).

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    SampledLoops
        The three loops' margins (cached).
    """
    def compute() -> "sampled.SampledLoops":
        from fes.design import sampled

        ours = designs(rig).ours
        return sampled.sampled_loops(ours.plant, ours.controller, ours.weights,
                                     rig.constants.sample_time_s)

    return _stage("sampled_loops", rig, compute)


def gamma_sweep(rig: DataFolder) -> "synthesis.GammaSweep":
    """The central controller's bound swept from just above the optimum to far above it, on our
    plant with the folder's weights (:func:`fes.synthesis.gamma_sweep`, chapter 4's choice of
    gamma).

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    GammaSweep
        The central controller at each multiple of the optimum, and the H2 limit (cached).
    """
    def compute() -> "synthesis.GammaSweep":
        from fes.design import synthesis

        chosen = designs(rig)
        return synthesis.gamma_sweep(chosen.ours.plant, chosen.ours.weights,
                                     chosen.optimal.gamma)

    return _stage("gamma_sweep", rig, compute)


def move_sweep(rig: DataFolder) -> "scenarios.MoveSweep":
    """The largest force deviation after position moves of :data:`fes.scenarios.SWEPT_MOVES_MM`
    (:func:`fes.scenarios.move_sweep`, the scenario of thesis Figure 5.4 with other moves).

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    MoveSweep
        The moves and their largest deviations (cached).
    """
    def compute() -> "scenarios.MoveSweep":
        from fes.sim import scenarios

        return scenarios.move_sweep(setup(rig))

    return _stage("move_sweep", rig, compute)


def brute_force(rig: DataFolder) -> "robust.BruteForceLevels":
    """The brute-force cross-check of our controller's mu margins
    (:func:`fes.robust.brute_force_levels`).

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    BruteForceLevels
        The box scales at which sampled plants first fail (cached).
    """
    def compute() -> "robust.BruteForceLevels":
        from fes.design import robust

        p = plants(rig)
        ours = designs(rig).ours
        return robust.brute_force_levels(p.ours, p.uncertainty, ours.controller, ours.weights,
                                         robustness(rig, "ours").performance.omega_rad_s)

    return _stage("brute_force", rig, compute)


def delay_study(rig: DataFolder) -> "robust.DelayStudy":
    """Section 4.7's delay for our controller: :func:`fes.robust.delay_study` at the folder's
    sample time.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    DelayStudy
        The delay under the first-order and the exact cover (cached).
    """
    def compute() -> "robust.DelayStudy":
        from fes.design import robust

        p = plants(rig)
        return robust.delay_study(p.ours, p.uncertainty, designs(rig).ours.controller,
                                  rig.constants.sample_time_s)

    return _stage("delay_study", rig, compute)


# --- appendix A.2: what the reconstructed lead leaves open ----------------------------------------

@dataclass(frozen=True)
class LeadIntervalDesigns:
    """The designs of section 4.6 at each end of the lead interval that the printed digits leave
    open over every rounding (:func:`fes.reconstruction.rounding_study`): the printed controller,
    with that end's rounding of its entries, on the thesis's plant with that end's kt, Kp and
    Tp1, and our controller, redesigned by the folder's gamma rule, on ours with that end's kt;
    each with the end's lead and spring (``ends``: name to (printed, ours); ``plants``: name to
    (the thesis's plant, ours) at that end)."""

    interval: "reconstruction.RoundingStudy"
    ends: Mapping[str, tuple["synthesis.Design", "synthesis.Design"]]
    plants: Mapping[str, tuple["ForcePlantParameters", "ForcePlantParameters"]]


THESIS_PLANT_DIGITS = {"kt": ("torque_constant_Nm_per_A", "1.1"),
                       "Kp": ("nominal_process_gain_rad_per_A_s", "750"),
                       "Tp1": ("nominal_process_time_constant_s", "0.054")}
"""The printed numbers of the thesis's plant that the reconstruction reads: the rig file's field
and the digits the thesis prints (eq. 3.24, section 3.3)."""
THESIS_DERIVED_DIGITS = {"B": "0.0015", "J": "7.92e-5"}
"""B = kt / Kp and J = Tp1 B as the thesis prints them (eq. 3.26)."""


def _end_parameters(parameters: "ForcePlantParameters", lead_m: float, spring_N_per_m: float,
                    torque_constant_Nm_per_A: float | None = None):
    """``parameters`` at another lead and spring and, if given, another kt (B and J scale with
    kt, eq. 3.26)."""
    import dataclasses

    scale = (1.0 if torque_constant_Nm_per_A is None
             else torque_constant_Nm_per_A / parameters.torque_constant_Nm_per_A)
    return dataclasses.replace(parameters, lead_m=lead_m, spring_constant_N_per_m=spring_N_per_m,
                               torque_constant_Nm_per_A=parameters.torque_constant_Nm_per_A * scale,
                               damping_N_m_s=parameters.damping_N_m_s * scale,
                               inertia_kg_m2=parameters.inertia_kg_m2 * scale)


def lead_interval_designs(rig: DataFolder) -> LeadIntervalDesigns | None:
    """:class:`LeadIntervalDesigns` on the thesis reference folder, ``None`` on any other (its
    claims are not compared with the thesis, so no interval is needed).

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    LeadIntervalDesigns or None
        The designs at both ends of the lead interval (cached).
    """
    if not rig.is_reference:
        return None

    def compute() -> LeadIntervalDesigns:
        import dataclasses

        from fes.design import reconstruction, synthesis
        from fes.folder import choices
        from fes.lti import freq
        from fes.modelling import model

        p = plants(rig)
        chosen = designs(rig)
        by_id = claims.claims_by_id()
        gain, phase = (by_id[f"design.printed.{name}"] for name in ("gain_margin_dB",
                                                                    "phase_margin_deg"))
        c = rig.constants
        plant_numbers = {}
        for name, (field, printed) in THESIS_PLANT_DIGITS.items():
            value = getattr(c, field)
            # The rig file's number is the one the thesis prints; its digits are the thesis's.
            plant_numbers[name] = reconstruction.PrintedNumber(name, value,
                                                               claims.printed_half_unit(printed))
        derived = {name: reconstruction.PrintedNumber(name, float(printed),
                                                      claims.printed_half_unit(printed))
                   for name, printed in THESIS_DERIVED_DIGITS.items()}
        study = reconstruction.rounding_study(
            chosen.printed.controller,
            reconstruction.printed_controller_numbers(
                synthesis.PRINTED_CONTROLLER_FILE.read_text(encoding="utf-8")),
            plant_numbers, derived, (gain.thesis, phase.thesis),
            (gain.allowed_deviation, phase.allowed_deviation),
            np.linspace(4.0e-3, 6.0e-3, 201), freq.frequency_grid(1e-2, 1e7, 60000))
        ends, end_plants = {}, {}
        for name, (lead, spring, corner) in study.ends().items():
            kt, inertia, damping = corner.plant
            thesis = dataclasses.replace(p.thesis, torque_constant_Nm_per_A=kt,
                                         inertia_kg_m2=inertia, damping_N_m_s=damping,
                                         lead_m=lead, spring_constant_N_per_m=spring)
            ours = _end_parameters(p.ours, lead, spring, kt)
            printed = synthesis.evaluate_printed(model.force_plant_tf(thesis),
                                                 choices.thesis_weights(), corner.controller)
            designed, _ = _central_by_rule(model.force_plant_tf(ours), rig.design.weights(),
                                           rig.design.gamma, chosen.optimal.gamma)
            ends[name] = (printed, designed)
            end_plants[name] = (thesis, ours)
        return LeadIntervalDesigns(study, MappingProxyType(ends), MappingProxyType(end_plants))

    return _stage("lead_interval_designs", rig, compute)


def lead_interval_robustness(rig: DataFolder) -> Mapping[str, tuple[ControllerRobustness, ...]] | None:
    """Section 4.7 for the printed controller and ours at each end of the lead interval
    (:func:`lead_interval_designs`), by end name; ``None`` on a folder that is not the
    reference.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    Mapping of str to tuple of ControllerRobustness, or None
        By end name (cached).
    """
    studied = lead_interval_designs(rig)
    if studied is None:
        return None

    def compute():
        p = plants(rig)
        results = {}
        for name in studied.ends:
            thesis, ours = studied.plants[name]
            results[name] = tuple(
                _robustness_of(label, parameters, p.uncertainty, design)
                for label, parameters, design in (("printed", thesis, studied.ends[name][0]),
                                                  ("ours", ours, studied.ends[name][1])))
        return MappingProxyType(results)

    return _stage("lead_interval_robustness", rig, compute)


# --- chapter 5 and 6.2 -------------------------------------------------------------------------

def setup(rig: DataFolder) -> "scenarios.Setup":
    """Our controller on our plant, discretized for the sampled loops of chapter 5.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    Setup
        The sampled loops of chapter 5 (cached).
    """
    def compute():
        from fes.sim import scenarios

        chosen = designs(rig)
        p = plants(rig)
        return scenarios.make_setup(rig.constants, rig.design, p.ours, chosen.ours.controller,
                                    p.uncertainty, chosen.feedforward_gain)

    return _stage("setup", rig, compute)


def simulations(rig: DataFolder, samples: int | None = None,
                seed: int | None = None) -> "scenarios.Simulations":
    """Every scenario of section 5.1 (:func:`fes.scenarios.simulations`) for our controller.

    ``samples`` and ``seed`` of the Monte Carlo batch default to
    :data:`fes.scenarios.MONTE_CARLO_SAMPLES` and :data:`fes.scenarios.MONTE_CARLO_SEED`.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    samples : int or None, optional
        Monte Carlo samples.
    seed : int or None, optional
        The Monte Carlo seed.

    Returns
    -------
    Simulations
        The scenarios' results (cached).
    """
    from fes.sim import scenarios

    samples = scenarios.MONTE_CARLO_SAMPLES if samples is None else int(samples)
    seed = scenarios.MONTE_CARLO_SEED if seed is None else int(seed)

    def compute():
        c = rig.constants
        return scenarios.simulations(setup(rig), c.position_max_speed_m_per_s,
                                     c.position_stroke_m, samples=samples, seed=seed,
                                     bandwidth_amplitude_N=rig.requirements.bandwidth_amplitude_N)

    return _stage("simulations", rig, compute, samples=samples, seed=seed)


def experiments(rig: DataFolder) -> "scenarios.Experiments":
    """Section 5.2 read off the folder's experiment logs, each on its own time base (empty
    without logs); the rig's sampled prefilter recovers the sine's commanded amplitude.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    Experiments
        The metrics of each experiment log (cached).
    """
    def compute():
        from fes.sim import scenarios

        if not rig.experiments:
            return scenarios.experiments({}, None, rig.constants.sample_time_s)
        sampled = setup(rig)
        return scenarios.experiments(rig.experiments, sampled.prefilter, sampled.sample_time_s)

    return _stage("experiments", rig, compute)


def experiment_twins(rig: DataFolder) -> Mapping[str, "simulate.Run"]:
    """Each experiment log's twin: the simulation of section 5.1 on the log's own references
    and time base (:func:`fes.scenarios.simulate_log`), by scenario.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    Mapping of str to Run
        The twin of each experiment log, by scenario (cached).
    """
    def compute():
        from fes.sim import scenarios

        sampled = setup(rig)
        return MappingProxyType({
            scenario: scenarios.simulate_log(sampled, log, scenarios.uses_feedforward(scenario))
            for scenario, log in rig.experiments.items()})

    return _stage("experiment_twins", rig, compute)


def observer(rig: DataFolder) -> "scenarios.ObserverStudy":
    """The Kalman force observer of chapter 6.2 in the loop of section 5.1.

    Its process noise is the friction current identified in section 3.3 (the largest torque the
    linear model leaves out), or :data:`fes.observer.DEFAULT_PROCESS_NOISE_A` without logs.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    ObserverStudy
        The observer and its runs (cached).
    """
    def compute():
        from fes.sim import observer as kalman, scenarios

        result = simulations(rig)
        found = identification(rig)
        noise = (kalman.DEFAULT_PROCESS_NOISE_A if found is None
                 else found.model.friction_current_A)
        chosen = kalman.kalman_force_observer(result.setup.rig(), result.setup.sample_time_s,
                                              result.setup.noise_std_N, noise)
        return scenarios.observer_study(result, chosen)

    return _stage("observer", rig, compute)


# --- values and the ledger ---------------------------------------------------------------------

VALUE_GROUPS = ("model", "design", "robust", "sim", "exp", "observer")
"""The groups of values in pipeline order; a notebook computes only the groups it needs."""


def _group_values(rig: DataFolder, group: str) -> dict[str, float]:
    from fes.ledger import values

    if group == "model":
        found = identification(rig)
        return {**values.model_values(plants(rig).ours),
                **({} if found is None else values.identification_values(found))}
    if group == "design":
        studied = lead_interval_designs(rig)
        return {**values.design_values(designs(rig)),
                **values.interval_design_values(studied),
                **({} if studied is None else values.rig_point_values(
                    studied.interval, rig.constants.force_lead_m,
                    rig.constants.spring_constant_N_per_m))}
    if group == "robust":
        import math

        printed = robustness(rig, "printed")
        bandwidth_rad_s = 2.0 * math.pi * designs(rig).printed.analysis.bandwidth_Hz
        return {**values.robustness_values("printed", printed),
                "robust.printed.rp_peak_over_bandwidth":
                    printed.performance.worst_gain_frequency_rad_s / bandwidth_rad_s,
                **values.robustness_values("ours", robustness(rig, "ours")),
                **values.interval_robustness_values(lead_interval_robustness(rig))}
    if group == "sim":
        import control

        controller = setup(rig).force_controller
        discrete = control.ss(controller.A, controller.B[:, None], controller.C[None, :],
                              [[controller.D]], setup(rig).sample_time_s)
        return {**values.simulation_values(simulations(rig)),
                **values.sampled_loop_values(designs(rig).ours.plant, discrete)}
    if group == "exp":
        measured = values.experiment_values(experiments(rig))
        if "exp.disturbance_5mm_recovery_time_s" in measured:
            # Section 5.2.2: the bench recovers more slowly than the simulation (0.45 against
            # 0.35 s in the thesis); ours on the same criterion.
            # A recovery time is known to a sample: a simulated 0 counts as one sample.
            simulated = max(_group_values(rig, "sim")["sim.disturbance_5mm_recovery_time_s"],
                            1.0 / rig.constants.sample_rate_Hz)
            measured["exp.recovery_over_simulation"] = (
                measured["exp.disturbance_5mm_recovery_time_s"] / simulated)
        return measured
    if group == "observer":
        return values.observer_values(observer(rig), simulations(rig).references_5mm)
    raise KeyError(f"no value group {group!r}; choose from {VALUE_GROUPS}")


def values(rig: DataFolder, group: str) -> Mapping[str, float]:
    """The key numbers of one group of :data:`VALUE_GROUPS`, as plain floats by dotted name.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    group : str
        One of :data:`VALUE_GROUPS`.

    Returns
    -------
    Mapping of str to float
        The group's values (cached).

    Raises
    ------
    KeyError
        For a group not in :data:`VALUE_GROUPS`.
    """
    if group not in VALUE_GROUPS:
        raise KeyError(f"no value group {group!r}; choose from {VALUE_GROUPS}")
    return _stage("values", rig, lambda: {key: float(value) for key, value in
                                          _group_values(rig, group).items()}, group=group)


def compute_values(rig: DataFolder, groups: tuple[str, ...] | None = None) -> Mapping[str, float]:
    """The key numbers of the chosen groups (all by default), merged, by dotted name.

    Claims whose values belong to a group not computed read ``pending``.

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    groups : tuple of str or None, optional
        Groups of :data:`VALUE_GROUPS` (default: all).

    Returns
    -------
    Mapping of str to float
        The values by dotted name.
    """
    merged: dict[str, float] = {}
    for group in VALUE_GROUPS if groups is None else groups:
        merged.update(values(rig, group))
    return MappingProxyType(merged)


def no_data(rig: DataFolder) -> tuple[str, ...]:
    """The value prefixes whose logs the folder lacks: ``exp.`` without experiment logs,
    ``ident.`` without identification logs (their claims read ``no data``).

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    tuple of str
        The prefixes, possibly none.
    """
    return (("exp.",) if not rig.experiments else ()) + (
        ("ident.",) if not rig.identification else ())


def ledger(rig: DataFolder, groups: tuple[str, ...] | None = None) -> claims.Ledger:
    """The claims registry compared with our values for this data folder (all groups, or the
    chosen ones: the claims of the others then read ``pending``).

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    groups : tuple of str or None, optional
        Groups of :data:`VALUE_GROUPS` to compute (default: all, cached).

    Returns
    -------
    Ledger
        Every claim with our value, its status and its basis.
    """
    if groups is not None:
        return claims.evaluate(compute_values(rig, groups), rig.is_reference,
                               no_data=no_data(rig))
    return _stage("ledger", rig, lambda: claims.evaluate(compute_values(rig), rig.is_reference,
                                                         no_data=no_data(rig)))


def requirement_results(rig: DataFolder) -> list:
    """The folder's requirements (``[requirements]``, section 3.1.2 by default) against our
    simulated values: :func:`fes.requirements.check`.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    list of RequirementResult
        Each requirement with our value and whether it is met.
    """
    from fes.folder import requirements

    return requirements.check(rig.requirements, values(rig, "sim"))


def _identified_models(values: Mapping[str, float]) -> list[dict[str, Any]]:
    """The two identified models, each named: the design's (with Coulomb friction) and the
    thesis's structure (eq. 3.23), which the ``ident.`` claims compare; empty without logs."""
    if "ident.process_gain_rad_per_A_s" not in values:
        return []
    return [{"model": "with Coulomb friction (the design uses it)", "values": "ident.",
             "process_gain_rad_per_A_s": values["ident.process_gain_rad_per_A_s"],
             "process_time_constant_s": values["ident.process_time_constant_s"]},
            {"model": "the thesis's structure, eq. 3.23, no friction (the ident. claims)",
             "values": "ident.linear.",
             "process_gain_rad_per_A_s": values["ident.linear.process_gain_rad_per_A_s"],
             "process_time_constant_s": values["ident.linear.process_time_constant_s"]}]


def report(rig: DataFolder) -> dict[str, Any]:
    """The document ``python -m fes report --json`` prints: data, claims and values.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    dict
        ``data``, ``design``, ``requirements``, ``identification``, ``claims``, ``values`` and ``invalid_values``.
    """
    import math

    summary = rig.summary()
    summary["force_model"] = plants(rig).source
    chosen = designs(rig)
    computed = dict(compute_values(rig))
    return {"data": summary,
            "design": {"statement": chosen.statement(), "weights_met": chosen.weights_met,
                       "warnings": list(chosen.identification_warnings),
                       "gamma_rule_applied": chosen.gamma_rule_applied,
                       "choices": rig.design.rows()},
            "requirements": [
                {"key": r.requirement.key, "description": r.requirement.description,
                 "relation": r.requirement.relation, "bound": r.requirement.bound,
                 "unit": r.requirement.unit, "ours": r.ours, "met": r.met,
                 "thesis": r.requirement.thesis, "source": r.requirement.source}
                for r in requirement_results(rig)],
            "identification": _identified_models(computed),
            "claims": ledger(rig).records(),
            "values": {key: value if math.isfinite(value) else None
                       for key, value in computed.items()},
            "invalid_values": sorted(key for key, value in computed.items()
                                     if not math.isfinite(value))}


# --- what each value reads: the stage graph behind the claims' bases --------------------------

INPUTS: Mapping[str, str] = MappingProxyType({
    # name: kind (fes.claims.derived_basis)
    "thesis plant": "thesis",            # kt (datasheet), Kp and Tp1 of eq. 3.24 in rig.toml
    "printed controller": "thesis",      # eq. 4.29
    "design choices": "thesis",          # weights eqs. 4.26-4.28, prefilter eq. 4.30, gamma bound,
                                         # rate limit, noise variance (rig.toml [design])
    "uncertainty levels": "thesis",      # section 4.7.3
    "position plant": "thesis",          # eq. 4.43
    "printed margins": "thesis",         # Figure 4.13, read by the reconstruction
    "recovered lead and spring": "recovered",  # rig.toml's lead and spring (appendix A)
    "virtual rig truth": "thesis",       # the virtual rig's Kp, Tp1 and kt, set to the thesis's
    "identification logs": "synthetic logs",
    "experiment logs": "synthetic logs",
    "our methods": "ours",               # our identification with friction, our synthesis, our
                                         # position loop, our feedforward band and log readings
})
"""The inputs a value can read, and their kinds."""


@dataclass(frozen=True)
class Node:
    """A computation of the pipeline: what it reads (other nodes or :data:`INPUTS`), whether it
    reads logs itself, and whether its values estimate a truth the virtual rig was given."""

    reads: tuple[str, ...]
    reads_logs: bool = False
    estimates_truth: bool = False


STAGE_GRAPH: Mapping[str, Node] = MappingProxyType({
    "identified model": Node(("identification logs", "virtual rig truth", "our methods"),
                             reads_logs=True, estimates_truth=True),
    "record fit": Node(("identification logs", "identified model"), reads_logs=True),
    "our plant": Node(("identified model", "thesis plant", "recovered lead and spring")),
    "thesis's plant": Node(("thesis plant", "recovered lead and spring")),
    "printed design": Node(("printed controller", "thesis's plant", "design choices")),
    "our design": Node(("our plant", "design choices", "our methods")),
    "printed robustness": Node(("printed design", "uncertainty levels")),
    "our robustness": Node(("our design", "uncertainty levels", "our methods")),
    "reconstruction": Node(("printed controller", "thesis plant", "printed margins")),
    "thesis feedforward": Node(("thesis plant", "position plant")),
    "constant feedforward": Node(("thesis feedforward", "our design", "our methods")),
    "simulations": Node(("our design", "design choices", "position plant", "our methods")),
    "experiments": Node(("experiment logs", "our methods"), reads_logs=True),
    "experiment against simulation": Node(("experiments", "simulations"), reads_logs=True),
    "injected noise": Node(("design choices",)),
})
"""The computations behind the claims' values and what each reads (:func:`provenance`)."""

VALUE_NODES: tuple[tuple[str, str], ...] = (
    # (value key prefix, node): the first prefix that matches
    ("ident.linear.vaf", "record fit"), ("ident.validation", "record fit"),
    ("ident.damping_record", "record fit"), ("ident.", "identified model"),
    ("design.printed.", "printed design"), ("design.prefilter", "printed design"),
    ("design.ours.", "our design"),
    ("robust.printed.", "printed robustness"), ("robust.ours.", "our robustness"),
    ("ff.constant", "constant feedforward"), ("ff.", "thesis feedforward"),
    ("sim.noise_band", "injected noise"), ("sim.", "simulations"), ("req.", "simulations"),
    ("exp.recovery_over_simulation", "experiment against simulation"), ("exp.", "experiments"),
)


@dataclass(frozen=True)
class Provenance:
    """What a value reads: its node, every input reached through the stage graph and their
    kinds, and the node's two flags (:class:`Node`)."""

    node: str
    inputs: frozenset[str]
    kinds: frozenset[str]
    reads_logs: bool
    estimates_truth: bool


def provenance(value_key: str) -> Provenance:
    """Walk :data:`STAGE_GRAPH` from the node that computes ``value_key`` to its inputs.

    Parameters
    ----------
    value_key
        A dotted key of :func:`compute_values`.

    Returns
    -------
    Provenance
        The node, the inputs and their kinds.

    Raises
    ------
    KeyError
        If no node computes the key.
    """
    node = next((name for prefix, name in VALUE_NODES if value_key.startswith(prefix)), None)
    if node is None:
        raise KeyError(f"no node of the stage graph computes {value_key!r}")
    seen: set[str] = set()
    inputs: set[str] = set()
    pending = [node]
    while pending:
        name = pending.pop()
        if name in seen:
            continue
        seen.add(name)
        if name in INPUTS:
            inputs.add(name)
        else:
            pending.extend(STAGE_GRAPH[name].reads)
    found = STAGE_GRAPH[node]
    return Provenance(node, frozenset(inputs), frozenset(INPUTS[name] for name in inputs),
                      found.reads_logs, found.estimates_truth)


PRIOR_LEADS_MM = (4.0, 6.0)
"""The ends of the leads the reconstruction searches (appendix A.2), at the zero pair's k l^2: a
claim whose outcome changes between them and the rig file's lead rests on the calibration."""


def prior_range_values(rig: RigData) -> Mapping[str, Mapping[str, float]] | None:
    """The design, robustness and simulation values with the lead at each end of
    :data:`PRIOR_LEADS_MM` and the spring that keeps the zero pair's k l^2.

    Parameters
    ----------
    rig
        The data folder.

    Returns
    -------
    Mapping or None
        The values by lead ("4 mm", "6 mm"), each the whole pipeline of a copy of the folder
        with that lead and spring, cached under its own key; ``None`` on a folder that is not the
        thesis reference.
    """
    import dataclasses
    import hashlib

    studied = lead_interval_designs(rig)
    if studied is None:
        return None
    product = studied.interval.stiffness_product_N_m
    found = {}
    for lead_mm in PRIOR_LEADS_MM:
        lead = lead_mm * 1e-3
        constants = dataclasses.replace(rig.constants, force_lead_m=lead,
                                        spring_constant_N_per_m=product / lead**2)
        digest = hashlib.sha256(f"{rig.content_digest} at lead {lead_mm!r} mm".encode()
                                ).hexdigest()
        copy = dataclasses.replace(rig, constants=constants, is_reference=False,
                                   content_digest=digest, experiments=MappingProxyType({}))
        found[f"{lead_mm:g} mm"] = MappingProxyType(dict(compute_values(copy, ("design", "robust",
                                                                                "sim"))))
    return MappingProxyType(found)


def outcome_changes_over_prior_range(rig: RigData) -> Mapping[str, bool] | None:
    """For each claim, whether its outcome at an end of :data:`PRIOR_LEADS_MM` differs from its
    outcome at the rig file's point (:data:`fes.claims.BASIS_RULE`, step 3).

    Parameters
    ----------
    rig
        The data folder.

    Returns
    -------
    Mapping or None
        Claim id to whether its outcome changes (claims without a value at the ends read
        ``False``); ``None`` on a folder that is not the reference.
    """
    found = prior_range_values(rig)
    if found is None:
        return None
    here = {r.claim.id: r.outcome for r in ledger(rig).results}
    changes = dict.fromkeys(here, False)
    for values_at_end in found.values():
        for result in claims.evaluate(values_at_end, True).results:
            if result.outcome in ("reproduced", "differs") and here[result.claim.id] in (
                    "reproduced", "differs", "consistent"):
                # 'consistent' is a differs at the rig file's point, read against an interval.
                at_point = "differs" if here[result.claim.id] == "consistent" else here[
                    result.claim.id]
                changes[result.claim.id] |= result.outcome != at_point
    return MappingProxyType(changes)
