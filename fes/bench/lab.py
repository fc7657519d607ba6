"""The virtual lab: a virtual rig's data folder, made the way a lab would make it.

:mod:`fes.rig` simulates the bench; this module runs the whole procedure around it, as a lab with
that bench would. The identification records are made first; their folder is identified and our
controller designed for the result by :mod:`fes.pipeline` (chapters 3 and 4, from the shared stage
cache); the experiments of section 5.2 are then run with that controller on the nonlinear coupled
bench. :func:`write_data_folder` writes the complete folder, and ``python -m fes rig`` calls it.

It sits above both the bench and the pipeline, so that neither depends on the other.
"""

from __future__ import annotations

import dataclasses
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from fes import pipeline
from fes.bench import virtual_rig as rig
from fes.folder import data
from fes.sim import scenarios
from fes.folder.contract import EXPERIMENT_COLUMNS, header_line
from fes.folder.params import TWO_PI

if TYPE_CHECKING:
    from fes.modelling import ident


EXPERIMENTS = {
    "step_disturbance_5mm": {"move_m": 5e-3, "feedforward": False, "sine_Hz": None},
    "step_disturbance_10mm": {"move_m": 10e-3, "feedforward": False, "sine_Hz": None},
    "feedforward_5mm": {"move_m": 5e-3, "feedforward": True, "sine_Hz": None},
    "feedforward_10mm": {"move_m": 10e-3, "feedforward": True, "sine_Hz": None},
    "sine_12Hz": {"move_m": 0.0, "feedforward": False, "sine_Hz": 12.0},
}
"""The experiments of section 5.2 (Figures 5.11-5.16) that the virtual rig logs."""


def experiment_texts(folder: Path, recipe: rig.RigRecipe,
                     hide_truth: bool = False) -> dict[str, str]:
    """Run the section 5.2 experiments on the rig whose identification logs are in ``folder``.

    As a lab would: the folder's logs are identified, our controller is designed for the result
    (chapter 4), and the scenarios of chapter 5 run on the nonlinear coupled rig with the
    imperfections of :class:`fes.rig.CoupledTruth`. Returns the CSV texts by relative path.

    Parameters
    ----------
    folder : pathlib.Path
        A data folder with the recipe's identification logs.
    recipe : RigRecipe
        The virtual rig's recipe.
    hide_truth : bool, optional
        Write course logs (the rig id in place of the command and the truth).

    Returns
    -------
    dict of str to str
        The experiment logs' texts by relative path.
    """
    rig_data = data.load(folder)
    chosen = pipeline.designs(rig_data)
    plants = pipeline.plants(rig_data)
    truth_plant = dataclasses.replace(
        plants.ours, torque_constant_Nm_per_A=recipe.truth.torque_constant_Nm_per_A,
        inertia_kg_m2=recipe.truth.inertia_kg_m2, damping_N_m_s=recipe.truth.damping_N_m_s)
    setup = scenarios.make_setup(rig_data.constants, rig_data.design, truth_plant,
                                 chosen.ours.controller, plants.uncertainty,
                                 chosen.feedforward_gain)
    texts = {}
    for index, (scenario, spec) in enumerate(EXPERIMENTS.items()):
        refs = scenarios.references(setup, spec["move_m"])
        force_ref = refs.force_ref_N
        if spec["sine_Hz"]:
            wave = scenarios.SINE_AMPLITUDE_N * np.sin(TWO_PI * spec["sine_Hz"] * refs.time_s)
            force_ref = scenarios.filter_signal(setup.prefilter, scenarios.simulate.rate_limit(
                refs.force_command_N, setup.rate_limit_N_per_s, setup.sample_time_s)
                + wave * (refs.time_s >= scenarios.DISTURBANCE_TIME_S))
        rng = np.random.default_rng([recipe.seed, 100 + index])
        feedforward = spec["feedforward"]
        log = rig.coupled_experiment(
            setup.rig(), setup.force_controller, setup.position_controller, force_ref,
            refs.position_ref_m, setup.sample_time_s, rig.CoupledTruth(), setup.noise_std_N, rng,
            (setup.feedforward_gain or 0.0) if feedforward else 0.0,
            setup.feedforward_filter if feedforward and setup.feedforward_gain is None else None)
        commanded = (f"force step {scenarios.STEP_N:g} N at {scenarios.STEP_TIME_S:g} s "
                     f"(rate limit {setup.rate_limit_N_per_s:g} N/s, then the prefilter)")
        if spec["sine_Hz"]:
            commanded += (f", sine {scenarios.SINE_AMPLITUDE_N:g} N at {spec['sine_Hz']:g} Hz "
                          f"from {scenarios.DISTURBANCE_TIME_S:g} s (before the prefilter)")
        if spec["move_m"]:
            commanded += (f", position move {spec['move_m'] * 1e3:g} mm at "
                          f"{scenarios.DISTURBANCE_TIME_S:g} s")
        feedforward_text = ("none" if not feedforward else
                            "the filter Fs (eq. 4.44)" if setup.feedforward_gain is None
                            else f"constant {setup.feedforward_gain:.6g} (eq. 4.45)")
        header = [
            "synthetic: made by the fes virtual rig (fes.rig), not measured on a real bench",
            f"command: {recipe.provenance(hide_truth)}",
            f"experiment: {scenario}" + ("" if hide_truth else
                                         f", random stream numpy.random.default_rng("
                                         f"[{recipe.seed}, {100 + index}])"),
            f"controller: our central H-infinity controller for the identified plant, reduced and "
            f"discretized at {1.0 / setup.sample_time_s:g} Hz; position part: our PD "
            f"(fes.scenarios); feedforward: {feedforward_text}",
            f"commanded: {commanded}",
            f"imperfections: {rig.CoupledTruth()}",
        ]
        lines = [f"# {line}" for line in header]
        digits = rig.time_digits(1.0 / setup.sample_time_s)
        lines.append(header_line(EXPERIMENT_COLUMNS))
        lines += [f"{t:.{digits}f},{fr:.3f},{f:.3f},{i:.5f},{pr:.5f},{pm:.5f},{ip:.5f}" for
                  t, fr, f, i, pr, pm, ip in zip(refs.time_s, force_ref, log["force_N"],
                                                 log["current_cmd_A"],
                                                 1e3 * refs.position_ref_m, log["position_mm"],
                                                 log["position_current_cmd_A"])]
        texts[f"experiments/{scenario}.csv"] = "\n".join(lines) + "\n"
    return texts


def folder_files(recipe: rig.RigRecipe, experiments: bool = True,
                 hide_truth: bool = False) -> dict[str, str]:
    """Relative path to text of every file of the recipe's data folder.

    The identification logs are made first; the experiments are then run with a controller
    designed from their identification, as a lab would do it (:func:`experiment_texts`).
    ``experiments=False`` stops after the identification logs (a folder for chapter 3 only, in a
    fraction of the time). ``hide_truth`` makes a course folder (:mod:`fes.course`): its files
    carry the rig id instead of the command, the truth and the random streams.

    Parameters
    ----------
    recipe : RigRecipe
        The virtual rig's recipe (truth, excitation, seed).
    experiments : bool, optional
        Run the experiments too.
    hide_truth : bool, optional
        Write a course folder.

    Returns
    -------
    dict of str to str
        Every file's text by relative path, ``rig.toml`` first.
    """
    records = rig.make_records(recipe)
    total = {role: recipe.roles.count(role) for role in set(recipe.roles)}
    files = {record.file_name: rig.log_text(record, recipe, total, hide_truth)
             for record in records}
    if not experiments:
        return {"rig.toml": rig.synthetic_rig_toml(recipe, records, hide_truth=hide_truth), **files}
    with tempfile.TemporaryDirectory() as scratch:
        root = Path(scratch)
        (root / "rig.toml").write_text(rig.synthetic_rig_toml(recipe, records, hide_truth=hide_truth),
                                       encoding="utf-8")
        for name, text in files.items():
            (root / name).parent.mkdir(parents=True, exist_ok=True)
            (root / name).write_text(text, encoding="utf-8")
        experiments = experiment_texts(root, recipe, hide_truth)
    listing = {name.split("/")[-1][:-4]: name for name in experiments}
    return {"rig.toml": rig.synthetic_rig_toml(recipe, records, listing, hide_truth), **files,
            **experiments}


class OutputExists(FileExistsError):
    """The output folder already holds a rig; the virtual rig never overwrites one unasked."""


def refuse_existing_rig(root: Path, overwrite: bool) -> None:
    """Refuse a folder that already holds a ``rig.toml``, unless ``overwrite`` is set: what
    :func:`write_data_folder` and :func:`fes.bench.template.write_blank_folder` check first.

    Parameters
    ----------
    root : pathlib.Path
        The folder about to be written.
    overwrite : bool
        Replace a folder that already holds a ``rig.toml``.

    Raises
    ------
    OutputExists
        If ``root`` holds a ``rig.toml`` and ``overwrite`` is not set.
    """
    if (root / "rig.toml").exists() and not overwrite:
        raise OutputExists(f"{root}: already holds a rig.toml; pass --overwrite to replace it")


def write_data_folder(out: str | Path, recipe: rig.RigRecipe, overwrite: bool = False,
                      experiments: bool = True, hide_truth: bool = False) -> list[Path]:
    """Write the recipe's data folder to ``out`` and return the files written.

    Refuses a folder that already has a ``rig.toml`` unless ``overwrite`` is set; files of the
    folder that the recipe does not make (a README, say) are left alone.

    Parameters
    ----------
    out : str or pathlib.Path
        The folder to write.
    recipe : RigRecipe
        The virtual rig's recipe.
    overwrite : bool, optional
        Replace a folder that already holds a ``rig.toml``.
    experiments : bool, optional
        Run the experiments too.
    hide_truth : bool, optional
        Write a course folder.

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    OutputExists
        If ``out`` holds a ``rig.toml`` and ``overwrite`` is not set.
    """
    root = Path(out)
    refuse_existing_rig(root, overwrite)
    written = []
    for name, text in folder_files(recipe, experiments, hide_truth).items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        written.append(path)
    return written


@dataclass(frozen=True)
class WanderingLoadFit:
    """Both fits of section 3.3 on a virtual rig with a wandering load torque of one size."""

    load_torque_rms_Nm: float
    linear: "ident.ProcessModelFit"
    with_friction: "ident.ProcessModelFit"


def wandering_load_study(recipe: rig.RigRecipe, rms_values_Nm: tuple[float, ...],
                         correlation_s: float = 0.5) -> tuple[WanderingLoadFit, ...]:
    """How a wandering load torque (:func:`fes.rig.load_torque`) on the virtual stage changes
    the fits of section 3.3: the recipe's estimation records made again with each rms, fitted
    jointly with the thesis's model structure (eq. 3.23) and with ours (friction).

    This is the evidence behind the ledger's VAF claim: the only imperfection we found that
    lowers the linear model's VAF to the bench's level also scatters the estimates far beyond
    what the thesis reports.

    Parameters
    ----------
    recipe : RigRecipe
        The virtual rig's recipe (truth, excitation, seed).
    rms_values_Nm : tuple of float
        The load torques' rms values.
    correlation_s : float, optional
        Their correlation time.

    Returns
    -------
    tuple of WanderingLoadFit
        Both fits for each rms.
    """
    fits = []
    for rms in rms_values_Nm:
        truth = dataclasses.replace(recipe.truth, load_torque_rms_Nm=float(rms),
                                    load_torque_correlation_s=float(correlation_s))
        linear, with_friction = fit_recipe(dataclasses.replace(recipe, truth=truth))
        fits.append(WanderingLoadFit(float(rms), linear, with_friction))
    return tuple(fits)


def fit_recipe(recipe: rig.RigRecipe) -> tuple["ident.ProcessModelFit", "ident.ProcessModelFit"]:
    """Both fits of section 3.3 (the thesis's linear model, ours with friction) on a recipe's
    estimation records, made in memory: for experiments with the identification itself (the
    excitation's band or length, an imperfection), without writing a data folder.

    Parameters
    ----------
    recipe : RigRecipe
        The virtual rig's recipe (truth, excitation, seed).

    Returns
    -------
    linear, with_friction : ProcessModelFit
        The thesis's linear model and ours with friction.
    """
    from fes.modelling import ident

    step = 1.0 / recipe.sample_rate_Hz
    logs = [data.Log(record.file_name, "identification", record.role,
                     {"time_s": record.time_s, "current_cmd_A": record.current_cmd_A,
                      "motor_angle_rad": record.motor_angle_rad})
            for record in rig.make_records(recipe) if record.role == "estimation"]
    return ident.fit_process_model(logs, step, False), ident.fit_process_model(logs, step, True)
