"""The stages of the companion wired together for one data folder.

Each stage is a pure function of the data folder (:class:`fes.data.RigData`), its own parameters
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

from fes import cache, claims
from fes.data import RigData, RigDataError

if TYPE_CHECKING:
    from fes import feedforward, ident, robust, scenarios, synthesis, weights
    from fes.params import ForcePlantParameters

T = TypeVar("T")


def _stage(name: str, rig: RigData, compute: Callable[[], T], **parameters: Any) -> T:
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


def compute_seconds(rig: RigData, stage: str, **parameters: Any) -> float:
    """How long a stage of this folder took when it was computed (its own time, without the
    stages before it); call the stage first. The pages quote it: a result read from the cache
    took almost no time to read."""
    return cache.compute_seconds(stage, rig.content_digest, parameters)


# --- chapter 3 ---------------------------------------------------------------------------------

def identification(rig: RigData) -> "ident.Identification | None":
    """Section 3.3 for the folder, or ``None`` if it lists no identification logs."""
    def compute():
        from fes import ident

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


def plants(rig: RigData) -> Plants:
    """The plants of :class:`Plants` for a data folder."""
    def compute() -> Plants:
        from fes import params, robust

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

    ``printed``: eq. (4.29) on the thesis's plant; ``ours``: the central controller at the
    thesis's gamma bound on our plant; ``optimal``: the optimal controller on our plant. The gamma
    bound whose central controller has the printed controller's poles (appendix A) and how well it
    matches; the feedforward filter Fs = P2 / P1 of eq. (4.44) with the thesis's P1 and with ours,
    and the constant of eq. (4.45) that stands for the thesis's filter over the band where the
    feedforward acts; the prefilter's answer to the 1000 N step (section 4.6).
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

    def by_name(self, name: str) -> "synthesis.Design":
        """``printed``, ``ours`` or ``optimal``."""
        if name not in DESIGNS:
            raise KeyError(f"no design {name!r}; choose from {DESIGNS}")
        return getattr(self, name)


DESIGNS = ("printed", "ours", "optimal")


def designs(rig: RigData) -> Designs:
    """The designs of :class:`Designs` for a data folder."""
    def compute() -> Designs:
        from fes import feedforward, model, reconstruction, scenarios, synthesis, weights

        p = plants(rig)
        c = rig.constants
        chosen = weights.thesis_weights()
        ours_tf, thesis_tf = model.force_plant_tf(p.ours), model.force_plant_tf(p.thesis)
        printed = synthesis.evaluate_printed(thesis_tf, chosen)
        ours = synthesis.design_central(ours_tf, chosen, weights.THESIS_GAMMA_BOUND)
        optimal = synthesis.design_optimal(ours_tf, chosen)
        gamma, mismatch = reconstruction.matching_gamma(
            printed.controller, synthesis.generalized_plant(printed.plant, printed.weights))
        filters = [feedforward.FeedforwardFilter(
            q.process_gain_rad_per_A_s, q.process_time_constant_s,
            c.position_process_gain_rad_per_A_s, c.position_process_time_constant_s)
            for q in (p.thesis, p.ours)]
        constant = feedforward.mean_gain_over_band(filters[0], ours.analysis.bandwidth_Hz,
                                                   c.sample_rate_Hz / 2)
        return Designs(printed, ours, optimal, gamma, mismatch, filters[0], filters[1], constant,
                       weights.prefilter_step(chosen.prefilter, scenarios.STEP_N))

    return _stage("designs", rig, compute)


@dataclass(frozen=True)
class ControllerRobustness:
    """Section 4.7 for one controller: the robust-stability and robust-performance reports."""

    controller: str
    stability: "robust.StabilityReport"
    performance: "robust.PerformanceReport"


def robustness(rig: RigData, controller: str = "ours") -> ControllerRobustness:
    """Robust stability and performance (section 4.7) of a controller of :func:`designs`.

    ``printed`` is analysed on the thesis's plant, ``ours`` and ``optimal`` on ours, each with the
    uncertainty of ``rig.toml``.
    """
    def compute() -> ControllerRobustness:
        from fes import robust

        p = plants(rig)
        parameters = p.thesis if controller == "printed" else p.ours
        design = designs(rig).by_name(controller)
        stability = robust.robust_stability(parameters, p.uncertainty, design.controller,
                                            design.weights)
        performance = robust.robust_performance(parameters, p.uncertainty, design.controller,
                                                design.weights)
        return ControllerRobustness(controller, stability, performance)

    if controller not in DESIGNS:
        raise KeyError(f"no design {controller!r}; choose from {DESIGNS}")
    return _stage("robustness", rig, compute, controller=controller)


# --- chapter 5 and 6.2 -------------------------------------------------------------------------

def setup(rig: RigData) -> "scenarios.Setup":
    """Our controller on our plant, discretized for the sampled loops of chapter 5."""
    def compute():
        from fes import scenarios

        design = designs(rig).ours
        p = plants(rig)
        return scenarios.make_setup(rig.constants, p.ours, design.controller, design.weights,
                                    p.uncertainty)

    return _stage("setup", rig, compute)


def simulations(rig: RigData, samples: int | None = None,
                seed: int | None = None) -> "scenarios.Simulations":
    """Every scenario of section 5.1 (:func:`fes.scenarios.simulations`) for our controller.

    ``samples`` and ``seed`` of the Monte Carlo batch default to
    :data:`fes.scenarios.MONTE_CARLO_SAMPLES` and :data:`fes.scenarios.MONTE_CARLO_SEED`.
    """
    from fes import scenarios

    samples = scenarios.MONTE_CARLO_SAMPLES if samples is None else int(samples)
    seed = scenarios.MONTE_CARLO_SEED if seed is None else int(seed)

    def compute():
        c = rig.constants
        return scenarios.simulations(setup(rig), c.position_max_speed_m_per_s,
                                     c.position_stroke_m, samples=samples, seed=seed)

    return _stage("simulations", rig, compute, samples=samples, seed=seed)


def experiments(rig: RigData) -> "scenarios.Experiments":
    """Section 5.2 read off the folder's experiment logs (empty without logs)."""
    def compute():
        from fes import scenarios

        return scenarios.experiments(rig.experiments)

    return _stage("experiments", rig, compute)


def observer(rig: RigData) -> "scenarios.ObserverStudy":
    """The Kalman force observer of chapter 6.2 in the loop of section 5.1.

    Its process noise is the friction current identified in section 3.3 (the largest torque the
    linear model leaves out), or :data:`fes.observer.DEFAULT_PROCESS_NOISE_A` without logs.
    """
    def compute():
        from fes import observer as kalman, scenarios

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


def _group_values(rig: RigData, group: str) -> dict[str, float]:
    from fes import values

    if group == "model":
        found = identification(rig)
        return {**values.model_values(plants(rig).ours),
                **({} if found is None else values.identification_values(found))}
    if group == "design":
        return values.design_values(designs(rig))
    if group == "robust":
        return {**values.robustness_values("printed", robustness(rig, "printed")),
                **values.robustness_values("ours", robustness(rig, "ours"))}
    if group == "sim":
        return values.simulation_values(simulations(rig))
    if group == "exp":
        return values.experiment_values(experiments(rig))
    if group == "observer":
        return values.observer_values(observer(rig), simulations(rig).references_5mm)
    raise KeyError(f"no value group {group!r}; choose from {VALUE_GROUPS}")


def values(rig: RigData, group: str) -> Mapping[str, float]:
    """The key numbers of one group of :data:`VALUE_GROUPS`, as plain floats by dotted name."""
    if group not in VALUE_GROUPS:
        raise KeyError(f"no value group {group!r}; choose from {VALUE_GROUPS}")
    return _stage("values", rig, lambda: {key: float(value) for key, value in
                                          _group_values(rig, group).items()}, group=group)


def compute_values(rig: RigData, groups: tuple[str, ...] | None = None) -> Mapping[str, float]:
    """The key numbers of the chosen groups (all by default), merged, by dotted name.

    Claims whose values belong to a group not computed read ``pending``.
    """
    merged: dict[str, float] = {}
    for group in VALUE_GROUPS if groups is None else groups:
        merged.update(values(rig, group))
    return MappingProxyType(merged)


def ledger(rig: RigData, groups: tuple[str, ...] | None = None) -> claims.Ledger:
    """The claims registry compared with our values for this data folder (all groups, or the
    chosen ones: the claims of the others then read ``pending``)."""
    if groups is not None:
        return claims.evaluate(compute_values(rig, groups), rig.is_reference)
    return _stage("ledger", rig, lambda: claims.evaluate(compute_values(rig), rig.is_reference))


def report(rig: RigData) -> dict[str, Any]:
    """The document ``python -m fes report --json`` prints: data, claims and values."""
    summary = rig.summary()
    summary["force_model"] = plants(rig).source
    return {"data": summary, "claims": ledger(rig).records(),
            "values": dict(compute_values(rig))}
