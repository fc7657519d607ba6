"""A blank data folder for a lab's own rig: what ``python -m fes init DIR`` writes.

The folder holds no thesis value and no log: ``rig.toml`` names every key of the contract, with
the placeholder :data:`fes.data.PLACEHOLDER` for each value the lab must give (validation names
each one until it is filled in), the optional keys commented out, the ``[design]`` choices
commented out (the thesis's apply until the lab makes its own), and commented examples of the
column map for the lab's own CSV export. Its README describes this folder, not the thesis's, and
says how to measure each constant. Nothing here writes into an existing rig's folder unasked.
"""

from __future__ import annotations

from pathlib import Path

from fes.folder import choices, requirements
from fes.folder.data import EXPERIMENT_SCENARIOS, PLACEHOLDER
from fes.folder.params import RIG_KEYS

HOW_TO_MEASURE: dict[str, str] = {
    "sample_rate_Hz": "the rate of the real-time target's loop, the rate of every log",
    "torque_constant_Nm_per_A": "the force motor's data sheet (N m per A of phase current)",
    "force_lead_m": "the force part's ball screw: travel per turn, on its data sheet",
    "spring_constant_N_per_m": "a static test: force on the load cell against compression, "
                               "the slope of the straight line",
    "nominal_process_gain_rad_per_A_s": "only without identification logs: a guess of Kp",
    "nominal_process_time_constant_s": "only without identification logs: a guess of Tp1",
    "force_current_limit_A": "the force motor's driver: its peak current setting",
    "force_travel_m": "the force part's stage: the distance between its end stops",
    "position_process_gain_rad_per_A_s": "identify the position part as the force part is "
                                         "identified (an RBS current on its motor, spring "
                                         "removed): Kp of its K2 / (s (T2 s + 1))",
    "position_process_time_constant_s": "the same identification: its T2",
    "position_lead_m": "the tested ball screw's data sheet",
    "position_max_speed_m_per_s": "the tested ball screw's data sheet: its largest linear speed",
    "position_stroke_m": "the tested ball screw's data sheet: its stroke",
    "uncertainty_torque_constant": "the motor data sheet's tolerance on kt",
    "uncertainty_damping": "the spread of B over repeated identifications",
    "uncertainty_spring_constant": "the spread of repeated spring tests",
}
"""How a lab finds each constant, for the template's comments and its README."""


def template_rig_toml(name: str) -> str:
    """The blank ``rig.toml``: every key, a placeholder for each required value.

    Parameters
    ----------
    name : str
        The rig's name.

    Returns
    -------
    str
        The file's text.
    """
    lines = [
        f"# Rig constants of {name}. Written by python -m fes init; fill in every FILL IN.",
        "# Every value is { value = ..., source = \"...\" }: the number in the unit its key ends",
        "# with, and where it comes from. A value you had to guess: add assumed = true, and every",
        "# page that uses it says so. README.md beside this file says how to measure each.",
        "",
        "[rig]",
        f'name = "{name}"',
        'description = ""',
        "synthetic = false",
    ]
    section = "rig"
    for spec in RIG_KEYS:
        if spec.section != section:
            section = spec.section
            lines += ["", f"[{section}]"]
        comment = f"# {spec.description}; {HOW_TO_MEASURE[spec.field]}"
        lines.append(comment)
        entry = f'{spec.key} = {{ value = "{PLACEHOLDER}", source = "" }}'
        lines.append(entry if spec.required else "# " + entry.replace(
            f'"{PLACEHOLDER}"', "0.0"))
    lines += [
        "",
        "# The design choices. Every key is optional: left out, the thesis's choice applies",
        "# (data/README.md of the companion lists them). Uncomment one to make it this rig's.",
        "# Two are numbers the thesis derived for its own plant; left out, this rig gets the",
        "# thesis's method on its own plant instead: the feedforward constant is the mean gain of",
        "# this rig's filter Fs = P2 / P1 (eq. 4.45), the gamma bound the thesis's in the same",
        "# ratio to this rig's optimal gamma as to its plant's. Or choose a rule yourself:",
        "# [design]",
        *(f"# {line}" for line in choices.toml_lines(choices.thesis_choices())[1:]
          if not line.startswith(("gamma =", "feedforward ="))),
        '# gamma = { rule = "factor", value = 1.1, source = "1.1 x this rig\'s optimum" }',
        '# feedforward = { rule = "filter", source = "the filter Fs = P2 / P1 itself" }',
        "",
        "# Your requirements (thesis section 3.1.2 until you give your own):",
        "# [requirements]",
        *(f"# {line}" for line in requirements.toml_lines(requirements.thesis_requirements())),
        "",
        "# Your target's own CSV export: its delimiter, decimal mark, headers and units. Leave",
        "# these out for logs that already follow the contract (comma-separated, columns named",
        "# as below, SI units with mm for positions).",
        "# [csv]",
        '# delimiter = ";"',
        '# decimal = ","',
        "# skip_lines = 1       # lines before the header (a logger's preamble)",
        "# [columns.identification]",
        '# time_s = { column = "Time [ms]", unit = "ms" }',
        '# current_cmd_A = { column = "Current command [A]", unit = "A" }',
        '# motor_angle_rad = { column = "Motor angle [deg]", unit = "deg" }',
        "",
        "# Logs by role; file names are relative to this folder.",
        "[identification]",
        "estimation = []",
        "validation = []",
        "",
        "# The experiments of section 5.2 you ran, by name: "
        + ", ".join(EXPERIMENT_SCENARIOS) + ".",
        "[experiments]",
    ]
    return "\n".join(lines) + "\n"


def readme_text(name: str) -> str:
    """The README of the blank folder: what it is, what to fill in and how to measure it.

    Parameters
    ----------
    name : str
        The rig's name.

    Returns
    -------
    str
        The README's Markdown.
    """
    rows = "\n".join(f"| `{spec.where}` | {'yes' if spec.required else 'no'} | "
                     f"{HOW_TO_MEASURE[spec.field]} |" for spec in RIG_KEYS)
    return f"""# {name}: the data folder of a rig

This folder describes one force-excitation rig for the thesis companion `fes`: its constants in
`rig.toml` and its logs as CSV files listed there. It was written blank by `python -m fes init`:
it holds no value of the thesis's bench and no log. Nothing in `fes` ever writes into it.

## What to do

1. Fill in every `FILL IN` of `rig.toml` (`python -m fes check --data <this folder>` names each
   one that is left). A value you had to guess gets `assumed = true`; every page that uses it
   says that it is assumed.
2. Put your identification logs (an RBS current on the force motor, spring removed; section 3.3)
   in `identification/` and list them under `[identification]` as `estimation` and
   `validation` records.
3. If your target exports its own format, describe it under `[csv]` and `[columns.*]` of
   `rig.toml` (delimiter, decimal mark, headers, units) instead of converting the files.
4. Experiments (section 5.2) are optional: list the ones you ran under `[experiments]`.
5. Build the book on this folder: `FES_DATA=<this folder> jupyter-book build .` in the
   companion's repository, or `python -m fes report --data <this folder>` for the numbers.

## How to measure each constant

| Key | Required | How |
|---|---|---|
{rows}

The design choices (`[design]`: the weights, the gamma rule, the feedforward, the position loop,
the simulated noise) are the thesis's until you uncomment one; the companion's `data/README.md`
documents every key.
"""


def write_blank_folder(out: str | Path, name: str | None = None,
                       overwrite: bool = False) -> list[Path]:
    """Write the blank folder to ``out`` (refusing one with a ``rig.toml`` unless
    ``overwrite``); returns the files and folders written.

    Parameters
    ----------
    out : str or pathlib.Path
        The folder to write.
    name : str or None, optional
        The rig's name (default: the folder's name).
    overwrite : bool, optional
        Replace a folder that already holds a ``rig.toml``.

    Returns
    -------
    list of pathlib.Path
        What was written.

    Raises
    ------
    OutputExists
        If ``out`` holds a ``rig.toml`` and ``overwrite`` is not set.
    """
    from fes.bench.lab import refuse_existing_rig

    root = Path(out)
    refuse_existing_rig(root, overwrite)
    title = name or root.resolve().name
    written = []
    for folder in ("identification", "experiments"):
        (root / folder).mkdir(parents=True, exist_ok=True)
        written.append(root / folder)
    for file_name, text in (("rig.toml", template_rig_toml(title)),
                            ("README.md", readme_text(title))):
        (root / file_name).write_text(text, encoding="utf-8")
        written.append(root / file_name)
    return written
