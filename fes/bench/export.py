"""From book to bench: the designs of a data folder in the forms a real-time target takes.

``python -m fes export --data DIR --out OUT`` writes what the simulator of chapter 5 runs, at the
rig's own sample rate, so that a lab runs on its bench the controller the book analysed:

* the **force controller**: our central H-infinity controller, its fast pole removed by balanced
  residualisation and discretized by Tustin (:func:`fes.scenarios.make_setup`). The realization is
  the Tustin image of the balanced continuous controller: its states are of comparable size, which
  keeps single precision accurate (the book shows the effect of rounding, and of the four digits
  of eq. 4.29);
* the **prefilter** F of eq. 4.30 (Tustin) and the **force-rate limiter** before it;
* the **feedforward** of the folder's ``[design]`` choice: a constant of eq. 4.45, or the filter
  Fs = P2 / P1 of eq. 4.44 (Tustin);
* our **position controller** (PD, Tustin) and the **current limits**;
* as JSON (every matrix in full precision), as a MATLAB ``.mat`` file (``scipy.io.savemat``),
  and as a dependency-free C99 module in double and in single precision, with the saturation the
  simulator uses: the current is clipped after the controller's output is computed, and the
  controller's state is updated with the error as usual (no anti-windup, as in
  :func:`fes.simulate.simulate`);
* a README saying what each file is and how to wire it, with the **sampled loop's margins** of
  the exported controller at the rig's rate, with and without one sample of computation delay.

Guards. A controller whose sampled loop is unstable, or whose margins are not finite, is not
exported (:class:`ExportRefused`). The warnings of the identification the design rests on are
carried into the files; the command line refuses to write them without ``--force``.

What it writes. Only into a new or empty folder, or one that holds nothing but a previous
export's files, as its manifest (:data:`MANIFEST`) lists them with their digests; never through
a symbolic link, never into the data folder. The files are written first to a staging folder
and then moved into place, each replacement atomic (a new folder is renamed into place whole): a
failure while writing leaves the previous export as it was, and one while moving leaves a folder
whose manifest lists both digests of every file, which the next export replaces.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from fes import __version__

MARGIN_FLOOR_DB = 6.0
"""A gain margin below this, of the loop as the bench runs it, is warned about in one line."""
MARGIN_FLOOR_DEG = 30.0
"""A phase margin below this is warned about in one line."""
MANIFEST = "fes-export.json"
"""The file of an export that lists the files it wrote, with their SHA-256: what a later export
may replace."""
MANIFEST_FORMAT = "fes bench export manifest 1"


class ExportRefused(ValueError):
    """The export is not written: an unsafe design, or an output folder it does not own. One
    line, like every fault of the command line."""


@dataclass(frozen=True)
class Block:
    """One discrete single-input single-output block: x[k+1] = A x[k] + B u[k],
    y[k] = C x[k] + D u[k], with its input and output named, with units."""

    name: str
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: float
    input: str
    output: str
    description: str

    @property
    def order(self) -> int:
        return int(self.A.shape[0])

    @property
    def dc_gain(self) -> float:
        """The block's gain at z = 1: C (I - A)^-1 B + D."""
        return float(self.C @ np.linalg.solve(np.eye(self.order) - self.A, self.B) + self.D)

    def record(self) -> dict[str, Any]:
        return {"description": self.description, "input": self.input, "output": self.output,
                "order": self.order, "A": self.A.tolist(), "B": self.B.tolist(),
                "C": self.C.tolist(), "D": float(self.D)}


@dataclass(frozen=True)
class BenchExport:
    """Everything :func:`bench_export` hands to a bench.

    ``warnings`` are every reason to look twice (the margins below the floor, then the
    identification's warnings, prefixed ``identification:``); ``identification_warnings``
    are the latter alone, which the command line refuses to export without ``--force``.
    """

    blocks: Mapping[str, Block]
    sample_time_s: float
    force_current_limit_A: float | None
    force_rate_limit_N_per_s: float
    feedforward_gain: float | None
    data_name: str
    fingerprint: str
    margins: Mapping[str, Mapping[str, float]]
    warnings: tuple[str, ...]
    identification_warnings: tuple[str, ...] = ()

    def document(self) -> dict[str, Any]:
        """The JSON document of ``controller.json``."""
        return {
            "format": "fes bench export 1",
            "fes_version": __version__,
            "data": {"name": self.data_name, "fingerprint": self.fingerprint},
            "sample_time_s": self.sample_time_s,
            "sample_rate_Hz": 1.0 / self.sample_time_s,
            "limits": {"force_current_A": self.force_current_limit_A,
                       "force_rate_N_per_s": self.force_rate_limit_N_per_s,
                       "position_current_A": None},
            "feedforward": ({"kind": "filter", "block": "feedforward"}
                            if self.feedforward_gain is None else
                            {"kind": "constant", "gain_A_per_A": self.feedforward_gain}),
            "blocks": {name: block.record() for name, block in self.blocks.items()},
            "sampled_loop_margins": {k: dict(v) for k, v in self.margins.items()},
            "warnings": list(self.warnings),
            "identification_warnings": list(self.identification_warnings),
        }


def _block(name: str, controller, input_: str, output: str, description: str) -> Block:
    return Block(name, np.array(controller.A, float), np.array(controller.B, float),
                 np.array(controller.C, float), float(controller.D), input_, output, description)


def bench_export(rig) -> BenchExport:
    """The export of a data folder's designs (:class:`BenchExport`).

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    BenchExport
        Its controller blocks, limits, feedforward and sampled-loop margins.
    """
    from fes import pipeline

    setup = pipeline.setup(rig)
    design = pipeline.designs(rig).ours
    blocks = {
        "force_controller": _block(
            "force_controller", setup.force_controller, "force error e = r_F - F_measured (N)",
            "force current command before the limit (A)",
            "our central H-infinity controller, fast pole removed, Tustin at the rig's rate"),
        "prefilter": _block("prefilter", setup.prefilter,
                            "rate-limited force command (N)", "force reference r_F (N)",
                            "the prefilter F of eq. 4.30, Tustin"),
        "position_controller": _block(
            "position_controller", setup.position_controller,
            "position error, motor angle (rad)", "position current command (A)",
            "our position PD with filtered derivative (the thesis's MPC is not given), Tustin"),
    }
    if setup.feedforward_gain is None:
        blocks["feedforward"] = _block(
            "feedforward", setup.feedforward_filter, "position current command (A)",
            "feedforward current added to the force current (A)",
            "the feedforward filter Fs = P2 / P1 of eq. 4.44, Tustin")
    import control

    discrete = control.ss(setup.force_controller.A, setup.force_controller.B[:, None],
                          setup.force_controller.C[None, :], [[setup.force_controller.D]],
                          setup.sample_time_s)
    loops = pipeline.sampled_loops(rig)  # the same reduced, Tustin controller as setup's
    margins = {label: {"gain_margin_dB": loop.gain_margin_dB,
                       "phase_margin_deg": loop.phase_margin_deg,
                       "peak_sensitivity": loop.peak_sensitivity}
               for label, loop in (("without_delay", loops.held),
                                   ("with_one_sample_delay", loops.delayed))}
    continuous = design.analysis.margins
    margins["continuous_design"] = {"gain_margin_dB": continuous.gain_margin_dB,
                                    "phase_margin_deg": continuous.phase_margin_deg}
    check_sampled_loop(design.plant, discrete, margins, str(rig.directory / "rig.toml"))
    warnings = tuple(
        f"the sampled loop {label.replace('_', ' ')} has {values['gain_margin_dB']:.1f} dB and "
        f"{values['phase_margin_deg']:.1f} deg of margin, below the floor of "
        f"{MARGIN_FLOOR_DB:g} dB and {MARGIN_FLOOR_DEG:g} deg"
        for label, values in margins.items() if label != "continuous_design"
        and (values["gain_margin_dB"] < MARGIN_FLOOR_DB
             or values["phase_margin_deg"] < MARGIN_FLOOR_DEG))
    identification_warnings = tuple(pipeline.designs(rig).identification_warnings)
    limit = setup.force_current_limit_A
    return BenchExport(blocks, setup.sample_time_s, None if math.isinf(limit) else float(limit),
                       float(setup.rate_limit_N_per_s), setup.feedforward_gain,
                       rig.constants.name or rig.directory.name, rig.fingerprint, margins,
                       warnings + tuple(f"identification: {w}" for w in identification_warnings),
                       identification_warnings)


def check_sampled_loop(plant, controller, margins: Mapping[str, Mapping[str, float]],
                       where: str) -> None:
    """Refuse to export a controller that the bench would run unstable, or whose sampled
    margins are not finite (a loop that never crosses 0 dB, or a response that blew up).

    Parameters
    ----------
    plant
        The continuous plant the design is for.
    controller
        The exported force controller, discrete.
    margins
        The sampled loop's margins by label, as :func:`bench_export` computes them.
    where
        The data folder's ``rig.toml``, for the message.

    Raises
    ------
    ExportRefused
        In one line naming the loop and what is wrong with it.
    """
    from fes.design import sampled

    for label, delay in (("without_delay", 0), ("with_one_sample_delay", 1)):
        poles = sampled.closed_loop_poles(plant, controller, delay)
        radius = float(np.max(np.abs(poles))) if poles.size else 0.0
        loop_name = f"the sampled loop {label.replace('_', ' ')}"
        if not radius < 1.0:
            raise ExportRefused(f"{where}: not exported: {loop_name} is unstable (a closed-loop "
                                f"pole at |z| = {radius:.4g}); the bench would run away (expected "
                                "a design whose sampled loop is stable: see section 4.8)")
        values = margins[label]
        if not (math.isfinite(values["gain_margin_dB"])
                and math.isfinite(values["phase_margin_deg"])):
            raise ExportRefused(f"{where}: not exported: {loop_name} has margins of "
                                f"{values['gain_margin_dB']:.3g} dB and "
                                f"{values['phase_margin_deg']:.3g} deg, not finite (expected a "
                                "loop that crosses 0 dB and -180 deg once: is the plant "
                                "identified?)")


# --- writers -----------------------------------------------------------------------------------

def write_json(export: BenchExport, path: Path) -> None:
    """Write ``controller.json`` (:meth:`BenchExport.document`).

    Parameters
    ----------
    export : BenchExport
        The export.
    path : pathlib.Path
        The file to write.
    """
    path.write_text(json.dumps(export.document(), indent=1) + "\n", encoding="utf-8")


def _mat_content(export: BenchExport) -> dict[str, Any]:
    """The blocks as MATLAB structs (A, B as a column, C as a row, D, Ts), for Simulink's
    Discrete State-Space block, with the limits."""
    content: dict[str, Any] = {}
    for name, block in export.blocks.items():
        content[name] = {"A": block.A, "B": block.B[:, None], "C": block.C[None, :],
                         "D": np.array([[block.D]]), "Ts": export.sample_time_s}
    content["limits"] = {
        "force_current_A": np.nan if export.force_current_limit_A is None
        else export.force_current_limit_A,
        "force_rate_N_per_s": export.force_rate_limit_N_per_s}
    content["feedforward_gain"] = (np.nan if export.feedforward_gain is None
                                   else export.feedforward_gain)
    content["sample_time_s"] = export.sample_time_s
    return content


def write_mat(export: BenchExport, path: Path) -> None:
    """The blocks as MATLAB structs (:func:`_mat_content`) in a ``.mat`` file.

    Parameters
    ----------
    export : BenchExport
        The export.
    path : pathlib.Path
        The file to write.
    """
    import scipy.io

    scipy.io.savemat(path, _mat_content(export), oned_as="column")


def _c_number(value: float, single: bool) -> str:
    text = repr(float(value))
    if "e" not in text and "." not in text and "inf" not in text and "nan" not in text:
        text += ".0"
    return text + ("f" if single else "")


def _c_array(values: np.ndarray, single: bool) -> str:
    flat = np.asarray(values, dtype=float).ravel()
    if flat.size == 0:
        return "{0}"
    return "{" + ", ".join(_c_number(v, single) for v in flat) + "}"


def c_sources(export: BenchExport, single: bool) -> dict[str, str]:
    """The C99 module (``.h`` and ``.c``) of the export, in double or single precision.

    Each block has a state struct and ``<prefix>_<block>_init``, ``_reset`` and ``_step``; the
    force step adds the feedforward current and clips to the current limit, as the simulator does;
    the rate limiter keeps its last output.

    Parameters
    ----------
    export : BenchExport
        The export.
    single : bool
        Single precision (``float``) instead of double.

    Returns
    -------
    dict of str to str
        The header's and the source's text by file name.
    """
    prefix = "fes_f32" if single else "fes_f64"
    real = "float" if single else "double"
    header_guard = f"{prefix.upper()}_BENCH_H"
    lines_h = [
        f"/* {prefix}_bench.h: the designs of '{export.data_name}' (fingerprint "
        f"{export.fingerprint[:12]}), exported by fes {__version__}.",
        f" * Sample time {export.sample_time_s!r} s; {real} precision. Generated: do not edit. */",
        f"#ifndef {header_guard}", f"#define {header_guard}", "",
        f"#define {prefix.upper()}_SAMPLE_TIME_S {_c_number(export.sample_time_s, single)}", "",
    ]
    lines_c = [f'#include "{prefix}_bench.h"', ""]
    for name, block in export.blocks.items():
        n = max(block.order, 1)
        struct = f"{prefix}_{name}_state"
        lines_h += [f"/* {block.description}. Input: {block.input}; output: {block.output}. */",
                    f"typedef struct {{ {real} x[{n}]; }} {struct};",
                    f"void {prefix}_{name}_init({struct} *state);",
                    f"void {prefix}_{name}_reset({struct} *state);"]
        if name == "force_controller":
            lines_h.append(f"{real} {prefix}_{name}_step({struct} *state, {real} error_N, "
                           f"{real} feedforward_A);")
        else:
            lines_h.append(f"{real} {prefix}_{name}_step({struct} *state, {real} input);")
        lines_h.append("")
        order = block.order
        lines_c += [
            f"static const {real} {name}_A[{max(order * order, 1)}] = {_c_array(block.A, single)};",
            f"static const {real} {name}_B[{n}] = {_c_array(block.B, single)};",
            f"static const {real} {name}_C[{n}] = {_c_array(block.C, single)};",
            f"static const {real} {name}_D = {_c_number(block.D, single)};",
            f"void {prefix}_{name}_reset({struct} *state) {{",
            f"    for (int i = 0; i < {n}; ++i) state->x[i] = 0;", "}",
            f"void {prefix}_{name}_init({struct} *state) {{ {prefix}_{name}_reset(state); }}",
        ]
        argument = "error_N" if name == "force_controller" else "input"
        signature = (f"{real} {prefix}_{name}_step({struct} *state, {real} error_N, "
                     f"{real} feedforward_A)" if name == "force_controller" else
                     f"{real} {prefix}_{name}_step({struct} *state, {real} input)")
        body = [signature + " {",
                f"    {real} output = {name}_D * {argument};",
                f"    for (int i = 0; i < {order}; ++i) output += {name}_C[i] * state->x[i];"]
        if name == "force_controller":
            body.append("    output += feedforward_A;")
            if export.force_current_limit_A is not None:
                limit = _c_number(export.force_current_limit_A, single)
                body += [f"    if (output > {limit}) output = {limit};",
                         f"    if (output < -{limit}) output = -{limit};"]
        body += [f"    {real} next[{n}];",
                 f"    for (int i = 0; i < {order}; ++i) {{",
                 f"        next[i] = {name}_B[i] * {argument};",
                 f"        for (int j = 0; j < {order}; ++j) next[i] += {name}_A[i * {order} + j]"
                 " * state->x[j];", "    }",
                 f"    for (int i = 0; i < {order}; ++i) state->x[i] = next[i];",
                 "    return output;", "}", ""]
        lines_c += body
    rate = _c_number(export.force_rate_limit_N_per_s * export.sample_time_s, single)
    lines_h += [f"/* The force-rate limiter: {export.force_rate_limit_N_per_s!r} N/s. */",
                f"typedef struct {{ {real} last; int started; }} {prefix}_rate_limiter_state;",
                f"void {prefix}_rate_limiter_reset({prefix}_rate_limiter_state *state);",
                f"{real} {prefix}_rate_limiter_step({prefix}_rate_limiter_state *state, "
                f"{real} command_N);", "", f"#endif /* {header_guard} */", ""]
    lines_c += [f"void {prefix}_rate_limiter_reset({prefix}_rate_limiter_state *state) "
                "{ state->last = 0; state->started = 0; }",
                f"{real} {prefix}_rate_limiter_step({prefix}_rate_limiter_state *state, "
                f"{real} command_N) {{",
                "    if (!state->started) { state->last = command_N; state->started = 1; "
                "return command_N; }",
                f"    {real} change = command_N - state->last;",
                f"    if (change > {rate}) change = {rate};",
                f"    if (change < -{rate}) change = -{rate};",
                "    state->last += change;", "    return state->last;", "}", ""]
    return {f"{prefix}_bench.h": "\n".join(lines_h), f"{prefix}_bench.c": "\n".join(lines_c)}


def readme_text(export: BenchExport) -> str:
    """The export's README: where it came from, each block, and how to use it on a bench.

    Parameters
    ----------
    export : BenchExport
        The export.

    Returns
    -------
    str
        The README's Markdown.
    """
    document = export.document()
    margins = document["sampled_loop_margins"]
    feedforward = ("the filter Fs = P2 / P1 (block `feedforward`, input the position current)"
                   if export.feedforward_gain is None else
                   f"a constant: force current += {export.feedforward_gain!r} x position current")
    lines = [
        f"# Bench export of '{export.data_name}'", "",
        f"Made by `python -m fes export` (fes {__version__}) from the data folder with fingerprint "
        f"`{export.fingerprint[:12]}`. Sample time {export.sample_time_s!r} s "
        f"({1.0 / export.sample_time_s:g} Hz). These are the controllers the book analysed and "
        "the simulator of chapter 5 runs, bit for bit.", "",
        "## Files", "",
        "* `controller.json`: every block's A, B, C, D in full precision, the sample time, the "
        "limits, the units, the data folder and the fes version.",
        "* `controller.mat`: the same for MATLAB and Simulink (one struct per block with A, B, C, "
        "D, Ts: a Discrete State-Space block each).",
        "* `c/fes_f64_bench.h`, `c/fes_f64_bench.c`: C99, double precision, no dependencies.",
        "* `c/fes_f32_bench.h`, `c/fes_f32_bench.c`: the same in single precision.",
        f"* `{MANIFEST}`: the files of this export with their SHA-256; a later "
        "`python -m fes export --overwrite` replaces these files and nothing else (and refuses "
        "a folder that holds others, or one of these changed).", "",
        "## Wiring, once per sample", "",
        "1. `r = rate_limiter_step(force command in N)`, then `r_F = prefilter_step(r)`.",
        "2. Read the load cell, `F` in N (tension positive, as in the book). Error `e = r_F - F`.",
        "3. Position part: `i_p = position_controller_step(angle command - measured motor angle, "
        "rad)`.",
        f"4. Feedforward: {feedforward}.",
        "5. `i_F = force_controller_step(e, feedforward current)`: the output is already clipped to "
        f"the current limit ({export.force_current_limit_A} A); write it to the force motor's "
        "driver. The controller's state is updated as usual after the clip (no anti-windup), "
        "exactly as the book's simulator does.", "",
        "Signs: a positive current stretches the spring (raises F); the error is reference minus "
        "measurement. Units: N, A, rad, s.", "",
        "## The margins of the loop as the bench runs it", "",
        "With the exported controller on the zero-order-hold plant at this sample rate "
        "(fes.sampled):", "",
        "| loop | gain margin (dB) | phase margin (deg) |", "|---|---|---|",
        f"| continuous design | {margins['continuous_design']['gain_margin_dB']:.2f} | "
        f"{margins['continuous_design']['phase_margin_deg']:.2f} |",
        f"| sampled | {margins['without_delay']['gain_margin_dB']:.2f} | "
        f"{margins['without_delay']['phase_margin_deg']:.2f} |",
        f"| sampled, one sample of computation delay | "
        f"{margins['with_one_sample_delay']['gain_margin_dB']:.2f} | "
        f"{margins['with_one_sample_delay']['phase_margin_deg']:.2f} |", "",
        "If your target writes the current in the same sample it reads the load cell, the middle "
        "row applies; if it writes it at the next sample, the last.", "",
    ]
    if export.warnings:
        lines += ["## Warnings", ""] + [f"* {warning}" for warning in export.warnings] + [""]
    return "\n".join(lines)


def export_files(export: BenchExport) -> dict[str, bytes]:
    """Every file of the export, by path relative to the output folder, as bytes.

    Parameters
    ----------
    export : BenchExport
        The export.

    Returns
    -------
    dict of str to bytes
        ``controller.json``, ``controller.mat``, ``README.md`` and the C sources of both precisions.
    """
    import scipy.io

    mat = io.BytesIO()
    scipy.io.savemat(mat, _mat_content(export), oned_as="column")
    files = {"controller.json": (json.dumps(export.document(), indent=1) + "\n").encode(),
             "controller.mat": mat.getvalue(),
             "README.md": readme_text(export).encode()}
    for single in (False, True):
        for name, text in c_sources(export, single).items():
            files[f"c/{name}"] = text.encode()
    return files


def _digest(content: bytes) -> str:
    return hashlib.sha256(content).hexdigest()


def _entries(root: Path) -> list[Path]:
    """Every file, folder and link below ``root`` (links not followed), sorted."""
    found = []
    for folder, folders, files in os.walk(root, followlinks=False):
        for name in sorted(folders) + sorted(files):
            found.append(Path(folder) / name)
    return sorted(found)


@dataclass(frozen=True)
class Ownership:
    """Which command owns a folder of files, through which manifest: what :func:`owned_files`
    and :func:`write_owned` say and read. ``fes export`` owns its export (:data:`EXPORT`);
    ``fes class`` and ``fes grade --answers`` own their folders the same way (:mod:`fes.course`)."""

    command: str
    """The command, as the refusals name it ("fes export")."""
    thing: str
    """What it writes, with its article ("an export")."""
    manifest: str
    """The manifest's file name, at the top of the folder."""
    manifest_format: str
    """The ``format`` the manifest carries."""

    @property
    def noun(self) -> str:
        return self.thing.split(" ", 1)[-1]


EXPORT = Ownership("fes export", "an export", MANIFEST, MANIFEST_FORMAT)


def owned_files(root: Path, out: str | Path, owner: Ownership = EXPORT) -> dict[str, str]:
    """The files of ``root`` that an earlier run of the ``owner`` command wrote, by relative
    path with the SHA-256 its manifest records (empty for an empty folder).

    Parameters
    ----------
    root : pathlib.Path
        The output folder.
    out : str or pathlib.Path
        The folder as the user named it (for messages).
    owner : Ownership, optional
        The command whose manifest is read (default ``fes export``, :data:`EXPORT`).

    Returns
    -------
    dict of str to str
        The manifest's files and digests.

    Raises
    ------
    ExportRefused
        If ``root`` holds a symbolic link, a file the manifest does not list, a listed file that
        was changed since, or a manifest that cannot be read: the command writes only what it
        owns.
    """
    entries = _entries(root)
    for path in entries:
        if path.is_symlink():
            raise ExportRefused(f"{out}: not written: {path.relative_to(root).as_posix()} is a "
                                f"symbolic link, and {owner.command} never writes through one "
                                f"(expected an empty or new folder, or a previous {owner.noun})")
    if not entries:
        return {}
    manifest = root / owner.manifest
    if not manifest.is_file():
        names = ", ".join(p.relative_to(root).as_posix() for p in entries[:3])
        raise ExportRefused(f"{out}: not written: the folder holds files {owner.command} did not "
                            f"write ({names}{', ...' if len(entries) > 3 else ''}); choose an "
                            "empty or new folder")
    try:
        document = json.loads(manifest.read_text(encoding="utf-8"))
        listed = dict(document["files"])
        previous = dict(document.get("replacing") or {})
        if document.get("format") != owner.manifest_format or not all(
                isinstance(k, str) and isinstance(v, str)
                for k, v in list(listed.items()) + list(previous.items())):
            raise ValueError("not a manifest")
    except (OSError, ValueError, KeyError, TypeError, RecursionError):
        raise ExportRefused(f"{out}: not written: {owner.manifest} is not a manifest "
                            f"{owner.command} wrote; choose an empty or new folder") from None
    owned = {**previous, **listed}
    folders = {parent.as_posix() for name in owned for parent in Path(name).parents} - {"."}
    for path in entries:
        name = path.relative_to(root).as_posix()
        if name == owner.manifest or (path.is_dir() and name in folders):
            continue
        if name not in owned or not path.is_file():
            raise ExportRefused(f"{out}: not written: {name} is not a file of the previous "
                                f"{owner.noun} its manifest lists; choose an empty or new folder")
        if _digest(path.read_bytes()) not in (listed.get(name), previous.get(name)):
            raise ExportRefused(f"{out}: not written: {name} was changed since {owner.command} "
                                "wrote it; keep your version elsewhere, or choose a new folder")
    return owned


def _write_new(path: Path, content: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "xb") as handle:
        handle.write(content)
        handle.flush()
        os.fsync(handle.fileno())


def write_export(export: BenchExport, out: str | Path, data_dir: Path,
                 overwrite: bool = False) -> list[Path]:
    """Write every file of the export into ``out`` and return their paths
    (:func:`write_owned`, never into the data folder or a folder inside it).

    Parameters
    ----------
    export : BenchExport
        The export.
    out : str or pathlib.Path
        The output folder.
    data_dir : pathlib.Path
        The data folder, which ``out`` must not be nor lie in.
    overwrite : bool, optional
        Replace a previous export.

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    ExportRefused
        For an output folder fes does not own (one line).
    OSError
        If the files cannot be written.
    """
    root = Path(out).resolve()
    if root.is_relative_to(Path(data_dir).resolve()):
        raise ExportRefused(f"{out}: the export must not be written into the data folder")
    return write_owned(export_files(export), out, EXPORT, overwrite)


def write_owned(files: Mapping[str, bytes], out: str | Path, owner: Ownership,
                overwrite: bool = False) -> list[Path]:
    """Write ``files`` (relative path to content) into ``out`` with the manifest of ``owner``
    and return their paths.

    ``out`` must be a new or empty folder, or hold only what an earlier run wrote
    (:func:`owned_files`), which ``overwrite`` allows to replace. A new folder is built beside
    it and renamed into place; an existing one gets each file staged in it and moved over the
    old one with :func:`os.replace` (atomic, and it never follows a link); files of the earlier
    run that this one does not write are removed. The manifest is written last.

    Parameters
    ----------
    files : Mapping[str, bytes]
        Relative path (``/``-separated) to the file's content.
    out : str or pathlib.Path
        The output folder.
    owner : Ownership
        The command that writes, and whose manifest the folder gets.
    overwrite : bool, optional
        Replace what an earlier run of the command wrote.

    Returns
    -------
    list of pathlib.Path
        The files written, the manifest last.

    Raises
    ------
    ExportRefused
        For an output folder the command does not own (one line).
    OSError
        If the files cannot be written.
    """
    root = Path(out).resolve()
    if root.exists() and not root.is_dir():
        raise ExportRefused(f"{out}: not written: it is a file, not a folder")
    files = dict(files)
    manifest = {"format": owner.manifest_format, "fes_version": __version__,
                "files": {name: _digest(content) for name, content in sorted(files.items())}}
    files[owner.manifest] = (json.dumps(manifest, indent=1) + "\n").encode()
    if not root.exists():
        root.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{root.name}.fes-export-", dir=root.parent))
        try:
            for name, content in files.items():
                _write_new(staging / name, content)
            umask = os.umask(0)
            os.umask(umask)
            staging.chmod(0o777 & ~umask)  # mkdtemp's 0700 would hide the export from a lab
            os.rename(staging, root)
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)
            raise
        return [root / name for name in files]
    previous = owned_files(root, out, owner)
    if previous and not overwrite:
        raise ExportRefused(f"{out}: already holds {owner.thing}; pass --overwrite to replace it")
    staging = Path(tempfile.mkdtemp(prefix=".fes-export-", dir=root))
    # While the files are replaced, the manifest lists the new digests and the old ones
    # ("replacing"): a folder left half replaced by a failure is still this command's to replace.
    transition = {**manifest, "replacing": previous}
    try:
        for name, content in files.items():
            _write_new(staging / name, content)
        _write_new(staging / ".transition", (json.dumps(transition, indent=1) + "\n").encode())
        os.replace(staging / ".transition", root / owner.manifest)
        for name in files:  # the final manifest last
            target = root / name
            for folder in reversed(target.relative_to(root).parents[:-1]):
                (root / folder).mkdir(exist_ok=True)
                if (root / folder).is_symlink():
                    raise ExportRefused(f"{out}: not written: {folder.as_posix()} became a "
                                        "symbolic link")
            os.replace(staging / name, target)
        for name in sorted(set(previous) - set(files)):
            (root / name).unlink(missing_ok=True)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return [root / name for name in files]


# --- what the export does in finite precision --------------------------------------------------

def _run_block(block: Block, signal: np.ndarray, dtype) -> np.ndarray:
    a, b, c, d = (np.asarray(m, dtype=dtype) for m in (block.A, block.B, block.C, block.D))
    x = np.zeros(block.order, dtype=dtype)
    out = np.empty(signal.size)
    for k, value in enumerate(signal.astype(dtype)):
        out[k] = c @ x + d * value
        x = a @ x + b * value
    return out


def step_response_N(export: BenchExport, plant, step_N: float = 1000.0, steps: int = 3000,
                    dtype=np.float64, start: int = 100) -> np.ndarray:
    """The force of the closed loop (the export's prefilter and force controller on the
    zero-order-hold ``plant``) after a step of ``step_N`` at sample ``start``, with the blocks
    computed in ``dtype`` (``numpy.float32`` for a single-precision target), the plant in double.
    The current limit applies as on the bench.

    Parameters
    ----------
    export : BenchExport
        The export.
    plant : control.LTI
        The continuous force plant.
    step_N : float, optional
        The step's size.
    steps : int, optional
        Samples to run.
    dtype : numpy dtype, optional
        The blocks' arithmetic.
    start : int, optional
        The step's sample.

    Returns
    -------
    numpy.ndarray
        The force at each sample.
    """
    from fes.design import sampled

    held = sampled.zoh_plant(plant, export.sample_time_s)
    a, b, c = (np.asarray(m, dtype=float) for m in (held.A, held.B, held.C))
    command = np.where(np.arange(steps) >= start, step_N, 0.0)
    reference = _run_block(export.blocks["prefilter"], command, dtype)
    block = export.blocks["force_controller"]
    ka, kb, kc, kd = (np.asarray(m, dtype=dtype) for m in (block.A, block.B, block.C, block.D))
    limit = math.inf if export.force_current_limit_A is None else export.force_current_limit_A
    xk, xp = np.zeros(block.order, dtype=dtype), np.zeros(a.shape[0])
    force = np.empty(steps)
    for k in range(steps):
        force[k] = float((c @ xp)[0])
        error = dtype(reference[k] - force[k])
        current = float(min(max(float(kc @ xk + kd * error), -limit), limit))
        xk = ka @ xk + kb * error
        xp = a @ xp + b[:, 0] * current
    return force


def round_significant(values: np.ndarray, digits: int) -> np.ndarray:
    """Each entry rounded to ``digits`` significant digits (zeros stay zero).

    Parameters
    ----------
    values : numpy.ndarray
        The numbers.
    digits : int
        Significant digits to keep.

    Returns
    -------
    numpy.ndarray
        The rounded numbers.

    >>> round_significant(np.array([123.456, -0.0012345, 0.0]), 3).tolist()
    [123.0, -0.00123, 0.0]
    """
    values = np.asarray(values, dtype=float)
    magnitude = np.floor(np.log10(np.where(values == 0, 1.0, np.abs(values))))
    scale = 10.0 ** (digits - 1 - magnitude)
    return np.round(values * scale) / scale


def rounded(block: Block, digits: int) -> Block:
    """The block with every coefficient rounded to ``digits`` significant digits, as a printed
    table of it would hold them (eq. 4.29 has four).

    Parameters
    ----------
    block : Block
        A controller block.
    digits : int
        Significant digits to keep.

    Returns
    -------
    Block
        The rounded block, its description saying so.
    """
    return Block(block.name, round_significant(block.A, digits),
                 round_significant(block.B, digits), round_significant(block.C, digits),
                 float(round_significant(np.array(block.D), digits)), block.input, block.output,
                 f"{block.description}, rounded to {digits} digits")
