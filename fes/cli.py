"""The command line: ``python -m fes <command> [--data DIR]``.

Commands
--------
``check``
    Validate a data folder and say what is in it.
``report [--json]``
    The claims ledger and the computed values for a data folder.
``fingerprint``
    The folder's fingerprint, which decides whether it is the thesis reference data.
``identify [--json]``
    Section 3.3: Kp and Tp1 with standard errors, VAF and fit per record, B and J.
``init DIR [--name NAME]``
    Write a blank data folder for a lab's own rig (every key, no thesis value, no logs).
``rig --out DIR --seed N [--kp --tp ...]``
    Make a synthetic data folder with the virtual rig (it refuses to overwrite a rig.toml).
``export --out OUT [--overwrite] [--force]``
    The design for a real-time target (:mod:`fes.export`); it refuses an unsafe design, an
    identification with warnings unless ``--force``, and a folder it does not own.
``grade --truth FILE --answer FILE``
    A student's identification against a course rig's truth (:mod:`fes.course`).
``class --students ROSTER.csv --out DIR``
    A class: one sealed course rig per student of the roster, a zip of each to hand out, the
    teacher's truth file (``DIR/teacher/truth.json``) and a README for the students.
``grade --truth DIR/teacher/truth.json --answers FOLDER [--out GRADES]``
    Every answer of a class (``FOLDER/<student's folder>.json``) against its rig's truth: a
    gradebook CSV, one row per student, and a summary.
``cache info|clear``
    Show or empty the stage cache (``_build/.fes-cache``, or ``$FES_CACHE_DIR``).

A fault in the data prints one line on standard error and exits with status 2; the command line
never shows a traceback for bad input and never writes into the data folder.
"""

from __future__ import annotations

import argparse
import codecs
import json
import math
import os
import sys
import warnings
from typing import TYPE_CHECKING, Sequence

from fes import cache, pipeline, settings
from fes.bench import virtual_rig as rig
from fes.folder import data
from fes.ledger import claims

if TYPE_CHECKING:
    from fes.modelling import ident

EXIT_BAD_DATA = 2


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m fes", description=__doc__.split("\n")[0])
    commands = parser.add_subparsers(dest="command", required=True, metavar="command")
    data_help = ("data folder (default: $FES_DATA, else the repository's data/); "
                 "relative to the working directory")

    check = commands.add_parser("check", help="validate a data folder and summarise it")
    check.add_argument("--data", metavar="DIR", help=data_help)

    report = commands.add_parser("report", help="the claims ledger and the computed values")
    report.add_argument("--data", metavar="DIR", help=data_help)
    report.add_argument("--json", action="store_true", help="print JSON instead of a table")

    fingerprint = commands.add_parser("fingerprint", help="fingerprint of a data folder")
    fingerprint.add_argument("--data", metavar="DIR", help=data_help)

    identify = commands.add_parser("identify", help="identify Kp, Tp1, J and B (section 3.3)")
    identify.add_argument("--data", metavar="DIR", help=data_help)
    identify.add_argument("--json", action="store_true", help="print JSON instead of text")

    blank = commands.add_parser("init", help="write a blank data folder for your own rig")
    blank.add_argument("folder", metavar="DIR", help="folder to write")
    blank.add_argument("--name", help="the rig's name (default: the folder's)")
    blank.add_argument("--overwrite", action="store_true",
                       help="replace the rig.toml and README.md of an existing folder")

    make = commands.add_parser("rig", help="make a synthetic data folder with the virtual rig")
    make.add_argument("--out", metavar="DIR", required=True, help="folder to write")
    make.add_argument("--seed", type=int, required=True, help="seed of the random streams")
    truth = rig.StageTruth()
    for option, default, text in (
            ("--kp", truth.process_gain_rad_per_A_s, "true process gain Kp, rad/(A s)"),
            ("--tp", truth.process_time_constant_s, "true time constant Tp1, s"),
            ("--kt", truth.torque_constant_Nm_per_A, "torque constant kt, N m/A"),
            ("--friction", truth.coulomb_friction_Nm, "Coulomb friction, N m"),
            ("--spring", rig.REFERENCE_SPRING_N_PER_MM, "spring constant, N/mm"),
            ("--lead", truth.lead_m * 1e3, "lead of the force part's screw, mm"),
            ("--rate", rig.SAMPLE_RATE_HZ, "sample rate of the target and the logs, Hz"),
            ("--level", rig.Excitation().level_A, "RBS current level, A"),
            ("--duration", rig.Excitation().duration_s, "length of each record, s")):
        make.add_argument(option, type=float, default=None, help=f"{text} (default {default:g})")
    make.add_argument("--no-experiments", action="store_true",
                      help="write only rig.toml and the identification logs (chapter 3), faster")
    make.add_argument("--overwrite", action="store_true",
                      help="replace the rig.toml and logs of an existing rig folder")
    make.add_argument("--truth", metavar="FILE",
                      help="a course rig: write the command and the truth to FILE (outside DIR, "
                           "for the teacher) and only a rig id into the folder")

    bench = commands.add_parser("export", help="write the designs for a real-time target "
                                               "(JSON, .mat, C99)")
    bench.add_argument("--data", metavar="DIR", help=data_help)
    bench.add_argument("--out", metavar="OUT", required=True, help="folder to write")
    bench.add_argument("--overwrite", action="store_true", help="replace an existing export")
    bench.add_argument("--force", action="store_true",
                       help="export although the identification the design rests on has "
                            "warnings (they are written into the export)")

    grading = commands.add_parser("grade", help="grade a student's identification against the "
                                                "truth of a course rig")
    grading.add_argument("--truth", metavar="FILE", required=True,
                         help="the truth file written by python -m fes rig --truth")
    handed_in = grading.add_mutually_exclusive_group(required=True)
    handed_in.add_argument("--answer", metavar="FILE",
                           help="the student's python -m fes identify --json (or report --json)")
    handed_in.add_argument("--answers", metavar="FOLDER",
                           help="a class's answers, FOLDER/<student's folder>.json each, graded "
                                "against the class's truth file (python -m fes class)")
    grading.add_argument("--out", metavar="GRADES",
                         help="with --answers: the folder for gradebook.csv and summary.txt "
                              "(default: grades/ beside FOLDER); only a new folder or one an "
                              "earlier grading wrote")
    grading.add_argument("--tolerance", type=float, default=None, metavar="PCT",
                         help="relative tolerance in per cent (default 3, or the class's)")

    course_class = commands.add_parser(
        "class", help="make a class: one sealed course rig per student of a roster",
        description="One sealed course rig per student of the roster (DIR/rigs/<folder>/), a zip "
                    "of each to hand out (DIR/handout/<folder>.zip), the teacher's truth file "
                    "(DIR/teacher/truth.json, keep it) and a README for the students "
                    "(DIR/README.md). Each rig's Kp and Tp1 are drawn at random within --spread "
                    "of the recipe's. Grade with python -m fes grade --truth "
                    "DIR/teacher/truth.json --answers FOLDER.")
    course_class.add_argument("--students", metavar="ROSTER", required=True,
                              help="a CSV file with a header row: a 'name' column, optionally "
                                   "an 'id' column (the folder names come from the id, else "
                                   "the name)")
    course_class.add_argument("--out", metavar="DIR", required=True,
                              help="the class folder: new, empty, or an earlier class "
                                   "(with --overwrite)")
    for option, default, text in (
            ("--kp", truth.process_gain_rad_per_A_s, "centre of the rigs' Kp, rad/(A s)"),
            ("--tp", truth.process_time_constant_s, "centre of the rigs' Tp1, s"),
            ("--duration", rig.Excitation().duration_s, "length of each record, s"),
            ("--spread", 20.0, "Kp and Tp1 drawn uniformly within this many per cent of the "
                               "centre"),
            ("--tolerance", 3.0, "the tolerance in per cent that grade uses for this class")):
        course_class.add_argument(option, type=float, default=None,
                                  help=f"{text} (default {default:g})")
    course_class.add_argument("--experiments", action="store_true",
                              help="also write chapter 5's experiment logs (much slower)")
    course_class.add_argument("--overwrite", action="store_true",
                              help="replace an earlier class in DIR (new rigs: hand them out "
                                   "again)")

    stages = commands.add_parser("cache", help="show or empty the stage cache")
    stages.add_argument("action", choices=("info", "clear"),
                        help="info: where it is and what it holds; clear: delete it")
    return parser


def _check(rig: data.DataFolder) -> str:
    summary = rig.summary()
    lines = [f"{summary['directory']}: {summary['name']}",
             f"  sample rate {summary['sample_rate_Hz']:g} Hz; "
             f"{'synthetic' if summary['synthetic'] else 'measured'} logs; "
             f"{'the thesis reference data' if summary['reference'] else 'not the thesis reference data'}"]
    for item in summary["identification"]:
        lines.append(f"  identification ({item['role']}): {item['file']}, {item['samples']} samples")
    for item in summary["experiments"]:
        lines.append(f"  experiment ({item['scenario']}): {item['file']}, {item['samples']} samples")
    if not summary["identification"]:
        lines.append("  no identification logs: the nominal process model of rig.toml is used")
    if not summary["experiments"]:
        lines.append("  no experiment logs: chapter 5.2 and its claims read 'no data'")
    from fes.folder.params import assumed_keys

    if rig.constants.assumed:
        lines.append("  assumed, not measured: " + ", ".join(assumed_keys(rig.constants)))
    rows = rig.design.rows()
    own = [row["key"] for row in rows if row["choice"] == "this rig's choice"]
    method = [row["key"] for row in rows if row["choice"] == "thesis's method, this rig's number"]
    lines.append("  design choices: " + ("the thesis's and the book's defaults" if not own else
                                         "this rig's " + ", ".join(own)
                                         + "; the defaults for the rest")
                 + ("; by the thesis's method on this rig's plant, not the thesis's number: "
                    + ", ".join(method) if method else ""))
    lines.append("  OK")
    return "\n".join(lines)


def _table(ledger: claims.Ledger) -> str:
    columns = ("claim", "thesis", "ours", "interval", "status", "basis")
    rows = [dict(zip(columns, columns))] + ledger.display_rows()
    widths = [max(len(row[column]) for row in rows) for column in columns]
    lines = ["  ".join(row[column].ljust(width) for column, width in zip(columns, widths))
             .rstrip() for row in rows]
    lines.append("")
    lines.append(claims.basis_headline(ledger.records()))
    return "\n".join(lines)


def _identification_document(rig_data: data.DataFolder, result: "ident.Identification") -> dict:
    def fit_summary(fit: "ident.ProcessModelFit") -> dict:
        errors = fit.standard_errors
        summary = {
            "process_gain_rad_per_A_s": fit.process_gain_rad_per_A_s,
            "process_gain_se": errors["Kp"],
            "process_time_constant_s": fit.process_time_constant_s,
            "process_time_constant_se": errors["Tp1"],
            "correlation_Kp_Tp1": fit.correlation_of("Kp", "Tp1"),
            "records": [{"file": r.name, "role": r.role, "vaf_pct": r.vaf_pct,
                         "fit_pct": r.fit_pct, "initial_angle_rad": r.initial_angle_rad,
                         "input_offset_A": r.input_offset_A} for r in fit.records],
        }
        if fit.variant == "friction":
            summary["friction_current_A"] = fit.friction_current_A
            summary["friction_current_se"] = errors["u_c"]
        return summary

    return {
        "data": str(rig_data.directory),
        "rig_id": rig_data.constants.rig_id,
        "logs": rig_data.summary()["identification"],
        "model": fit_summary(result.model),
        "linear_model": fit_summary(result.linear),
        "per_record": [fit_summary(fit) for fit in result.per_record],
        "validation": [{"file": r.name, "vaf_pct": r.vaf_pct, "fit_pct": r.fit_pct}
                       for r in result.validation],
        "torque_constant_Nm_per_A": result.torque_constant_Nm_per_A,
        "damping_N_m_s": result.damping_N_m_s, "damping_se": result.damping_se_N_m_s,
        "inertia_kg_m2": result.inertia_kg_m2, "inertia_se": result.inertia_se_kg_m2,
        "friction_torque_Nm": result.friction_torque_Nm,
        "record_spread": _record_spread(result),
        "warnings": list(result.warnings),
    }


def _record_spread(result: "ident.Identification") -> dict[str, float] | None:
    """The sample standard deviation of Kp and Tp1 over the estimation records fitted one by
    one: an uncertainty that, unlike the Jacobian's standard errors, does not assume white
    residuals (``None`` with a single record)."""
    import statistics

    if len(result.per_record) < 2:
        return None
    return {"process_gain_rad_per_A_s": statistics.stdev(
                fit.process_gain_rad_per_A_s for fit in result.per_record),
            "process_time_constant_s": statistics.stdev(
                fit.process_time_constant_s for fit in result.per_record)}


def _identification_text(document: dict) -> str:
    model, linear = document["model"], document["linear_model"]
    lines = [
        f"{document['data']}: Kp / (s (Tp1 s + 1)) with Coulomb friction, fitted by output "
        "error jointly to the estimation records",
        f"  Kp  = {model['process_gain_rad_per_A_s']:.2f} +- {model['process_gain_se']:.2g} "
        "rad/(A s)",
        f"  Tp1 = {model['process_time_constant_s']:.5f} +- {model['process_time_constant_se']:.2g}"
        " s",
        f"  friction = {document['friction_torque_Nm']:.4f} N m "
        f"(u_c = {model['friction_current_A']:.4f} +- {model['friction_current_se']:.2g} A)",
        f"  correlation(Kp, Tp1) = {model['correlation_Kp_Tp1']:.2f}",
        f"  B = {document['damping_N_m_s']:.4e} +- {document['damping_se']:.2g} N m s, "
        f"J = {document['inertia_kg_m2']:.4e} +- {document['inertia_se']:.2g} kg m^2 "
        f"(kt = {document['torque_constant_Nm_per_A']:g} N m/A, eq. 3.26)",
        f"  the thesis's linear model, no friction term: Kp = "
        f"{linear['process_gain_rad_per_A_s']:.2f}, Tp1 = {linear['process_time_constant_s']:.5f}"
        " s",
        "  (standard errors from the Jacobian; the residuals are coloured, so they are optimistic)",
        *([f"  spread between the estimation records: Kp +- "
           f"{document['record_spread']['process_gain_rad_per_A_s']:.2g}, Tp1 +- "
           f"{document['record_spread']['process_time_constant_s']:.2g} s (a more honest "
           "uncertainty)"] if document["record_spread"] else []),
        "",
        f"  {'record':40s} {'role':10s} {'Kp':>8s} {'Tp1 (s)':>9s} {'VAF %':>8s} {'fit %':>7s}",
    ]
    for single, joint in zip(document["per_record"], model["records"]):
        lines.append(f"  {joint['file']:40s} {'estimation':10s} "
                     f"{single['process_gain_rad_per_A_s']:8.2f} "
                     f"{single['process_time_constant_s']:9.5f} {joint['vaf_pct']:8.3f} "
                     f"{joint['fit_pct']:7.2f}")
    for record in document["validation"]:
        lines.append(f"  {record['file']:40s} {'validation':10s} {'':>8s} {'':>9s} "
                     f"{record['vaf_pct']:8.3f} {record['fit_pct']:7.2f}")
    lines.append("  (Kp and Tp1 per record from that record alone; VAF and fit of the joint model)")
    for warning in document["warnings"]:
        lines.append(f"warning: {warning}")
    return "\n".join(lines)


RIG_OPTIONS = ("kp", "tp", "kt", "friction", "spring", "lead", "rate", "level", "duration")
"""The options of ``python -m fes rig`` that change the recipe: each a finite positive number
(friction may be 0)."""


def _positive_options(arguments: argparse.Namespace, names: Sequence[str], command: str) -> bool:
    """Whether every option of ``names`` that is given is a finite positive number (friction
    may be 0); else print the first fault in one line."""
    for name in names:
        value = getattr(arguments, name)
        if value is not None and not (math.isfinite(value) and (
                value > 0 or (name == "friction" and value == 0))):
            print(f"fes: error: {command} --{name} {value:g}: not a finite positive number",
                  file=sys.stderr)
            return False
    return True


def _make_rig(arguments: argparse.Namespace) -> int:
    from fes.bench import lab

    if not _positive_options(arguments, RIG_OPTIONS, "rig"):
        return EXIT_BAD_DATA

    recipe = rig.recipe_with(arguments.seed, kp=arguments.kp, tp=arguments.tp, kt=arguments.kt,
                             friction=arguments.friction, spring=arguments.spring,
                             lead=arguments.lead, rate=arguments.rate,
                             level=arguments.level, duration=arguments.duration)
    from fes.bench import course

    if arguments.truth:
        try:
            course.check_truth_path(arguments.truth, arguments.out)
        except ValueError as error:
            print(f"fes: error: {error}", file=sys.stderr)
            return EXIT_BAD_DATA
        recipe = course.sealed(recipe)  # a random seed and id, kept only in the truth file
    try:
        written = lab.write_data_folder(arguments.out, recipe, overwrite=arguments.overwrite,
                                        experiments=not arguments.no_experiments,
                                        hide_truth=bool(arguments.truth))
    except lab.OutputExists as error:
        print(f"fes: error: {error}", file=sys.stderr)
        return EXIT_BAD_DATA
    if arguments.truth:
        course.write_truth(arguments.truth, recipe, arguments.out, label=arguments.seed)
        print(f"{arguments.out}: wrote {len(written)} files of course rig {recipe.rig_id}; its "
              f"command and truth are in {arguments.truth}, for the teacher only")
        return 0
    print(f"{arguments.out}: wrote {len(written)} files of a synthetic rig ({recipe.command()})")
    return 0


def _grade(arguments: argparse.Namespace) -> int:
    from fes.bench import course

    if arguments.answers is not None:
        try:
            truth = course.read_json(arguments.truth)
        except course.AnswerError as error:
            print(f"fes: error: {arguments.truth}: {error}", file=sys.stderr)
            return EXIT_BAD_DATA
        return _grade_class(arguments, truth)
    if arguments.out is not None:
        print("fes: error: --out: only with --answers (a single --answer prints its verdict)",
              file=sys.stderr)
        return EXIT_BAD_DATA
    tolerance = _percentage(arguments.tolerance, "--tolerance", course.DEFAULT_TOLERANCE_PCT)
    if tolerance is None:
        return EXIT_BAD_DATA
    documents = []
    for path in (arguments.truth, arguments.answer):
        try:
            documents.append(course.read_json(path))
        except course.AnswerError as error:
            print(f"fes: error: {path}: {error}", file=sys.stderr)
            return EXIT_BAD_DATA
    truth, answer = documents
    if isinstance(truth, dict) and truth.get("format") == course.CLASS_TRUTH_FORMAT:
        try:  # one answer against a class's truth: the truth of the rig it names
            course.check_class_truth(truth)
        except course.AnswerError as error:
            print(f"fes: error: {arguments.truth}: {error}", file=sys.stderr)
            return EXIT_BAD_DATA
        try:
            truth = course.class_member(truth, answer)
        except course.AnswerError as error:
            print(f"fes: error: {arguments.answer}: {error}", file=sys.stderr)
            return EXIT_BAD_DATA
    try:
        course.check_truth(truth)
    except course.AnswerError as error:
        print(f"fes: error: {arguments.truth}: {error}", file=sys.stderr)
        return EXIT_BAD_DATA
    try:
        text, passed = course.grade_text(truth, answer, tolerance)
    except course.AnswerError as error:
        print(f"fes: error: {arguments.answer}: {error}", file=sys.stderr)
        return EXIT_BAD_DATA
    print(text)
    return 0 if passed else 1


def _percentage(value: float | None, option: str, default: float) -> float | None:
    """``value`` (or ``default``) if it is a finite percentage, 0 or more; else print the
    fault and return ``None``."""
    chosen = default if value is None else float(value)
    if math.isfinite(chosen) and chosen >= 0:
        return chosen
    print(f"fes: error: {option} {value}: not a percentage (expected a number of per cent, 0 "
          "or more)", file=sys.stderr)
    return None


def _written(write, out: str) -> bool:
    """Run ``write()``, a write of files a command owns (:func:`fes.export.write_owned`); on a
    refusal or an error of the file system print one line and return ``False``."""
    from fes import export as owned

    try:
        write()
    except owned.ExportRefused as error:
        print(f"fes: error: {error}", file=sys.stderr)
        return False
    except OSError as error:
        print(f"fes: error: {out}: not written: {error.strerror or error}", file=sys.stderr)
        return False
    return True


def _make_class(arguments: argparse.Namespace) -> int:
    """``python -m fes class``: the class folder of :func:`fes.course.class_files`."""
    import time
    from pathlib import Path

    from fes import course
    from fes import export as owned

    if not _positive_options(arguments, ("kp", "tp", "duration"), "class"):
        return EXIT_BAD_DATA
    spread = _percentage(arguments.spread, "--spread", course.DEFAULT_SPREAD_PCT)
    tolerance = _percentage(arguments.tolerance, "--tolerance", course.DEFAULT_TOLERANCE_PCT)
    if spread is None or tolerance is None:
        return EXIT_BAD_DATA
    if spread >= 100:
        print(f"fes: error: --spread {spread:g}: must stay below 100 % (Kp and Tp1 stay "
              "positive)", file=sys.stderr)
        return EXIT_BAD_DATA
    students = course.read_roster(arguments.students)  # a fault: RigDataError, one line
    try:  # refuse a folder fes class does not own before minutes of simulation, not after
        root = Path(arguments.out).resolve()
        if root.is_dir():
            previous = owned.owned_files(root, arguments.out, course.CLASS_OWNER)
            if previous and not arguments.overwrite:
                raise owned.ExportRefused(f"{arguments.out}: already holds "
                                          f"{course.CLASS_OWNER.thing}; pass --overwrite to "
                                          "replace it")
    except owned.ExportRefused as error:
        print(f"fes: error: {error}", file=sys.stderr)
        return EXIT_BAD_DATA
    recipe = rig.recipe_with(0, kp=arguments.kp, tp=arguments.tp, duration=arguments.duration)
    start = time.perf_counter()

    def progress(number: int, student: "course.Student") -> None:
        if sys.stderr.isatty():
            print(f"fes: rig {number} of {len(students)} ({student.folder}) made, "
                  f"{time.perf_counter() - start:.0f} s", file=sys.stderr, flush=True)

    files = course.class_files(students, recipe, spread, arguments.experiments, tolerance,
                               progress)
    if not _written(lambda: owned.write_owned(files, arguments.out, course.CLASS_OWNER,
                                              arguments.overwrite), arguments.out):
        return EXIT_BAD_DATA
    out = arguments.out.rstrip("/")
    print(f"{out}: a class of {len(students)} course rigs in {time.perf_counter() - start:.0f} s:"
          f"\n  {out}/{course.HANDOUT_FOLDER}/<folder>.zip   one per student, to hand out"
          f"\n  {out}/{course.RIGS_FOLDER}/<folder>/        the same rigs, unzipped"
          f"\n  {out}/README.md                 for the students: what to do, what to hand in"
          f"\n  {out}/{course.TRUTH_FILE}        the truth of every rig: for the teacher only"
          f"\ngrade with: python -m fes grade --truth {out}/{course.TRUTH_FILE} --answers "
          "FOLDER")
    return 0


def _grade_class(arguments: argparse.Namespace, truth: dict) -> int:
    """``python -m fes grade --answers``: the gradebook and summary of a class."""
    from pathlib import Path

    from fes import course
    from fes import export as owned

    try:
        course.check_class_truth(truth)
    except course.AnswerError as error:
        print(f"fes: error: {arguments.truth}: {error}", file=sys.stderr)
        return EXIT_BAD_DATA
    answers = Path(arguments.answers)
    if not answers.is_dir():
        print(f"fes: error: {arguments.answers}: not a folder (expected the folder of the "
              "students' answers, <folder>.json each)", file=sys.stderr)
        return EXIT_BAD_DATA
    tolerance = _percentage(arguments.tolerance, "--tolerance",
                            float(truth.get("tolerance_pct", course.DEFAULT_TOLERANCE_PCT)))
    if tolerance is None:
        return EXIT_BAD_DATA
    out = arguments.out or str(answers.resolve().parent / "grades")
    rows, unmatched = course.grade_class(truth, answers, tolerance)
    summary = course.class_summary(rows, unmatched, tolerance)
    files = {course.GRADEBOOK: course.gradebook_csv(rows, tolerance).encode(),
             course.SUMMARY: summary.encode()}
    if not _written(lambda: owned.write_owned(files, out, course.GRADES_OWNER, overwrite=True),
                    out):
        return EXIT_BAD_DATA
    print(summary + f"gradebook: {os.path.join(out, course.GRADEBOOK)}", end="\n")
    return 0


def _warn_in_one_line(message, category, filename, lineno, file=None, line=None) -> None:
    print(f"fes: warning: {message}", file=sys.stderr)


def _progress(stage: str, seconds: float | None) -> None:
    """One line on standard error per stage computed (a cached result prints nothing)."""
    if seconds is None:
        print(f"fes: computing {stage} ...", file=sys.stderr, flush=True)
    elif seconds >= 0.5:
        print(f"fes: {stage} took {seconds:.1f} s", file=sys.stderr, flush=True)


ASCII_FALLBACKS = {"\u00b1": "+-", "\u00b0": " deg", "\u03b3": "gamma", "\u221e": "inf",
                   "\u2013": "-", "\u2014": "-", "\u2212": "-", "\u00b2": "^2", "\u00b5": "u",
                   "\u00d7": "x", "\u2264": "<=", "\u2265": ">=", "\u2026": "...",
                   "\u2192": "->", "\u2248": "~", "\u2019": "'", "\u201c": '"', "\u201d": '"'}
"""What the command line writes for a character its terminal's encoding lacks (``LC_ALL=C``
with ``PYTHONUTF8=0`` gives ASCII); any other such character becomes ``?``."""


def _ascii_fallback(error: UnicodeError) -> tuple[str, int]:
    """The codec error handler ``fes-ascii``: :data:`ASCII_FALLBACKS` for what cannot be
    encoded."""
    if not isinstance(error, UnicodeEncodeError):
        raise error
    text = error.object[error.start:error.end]
    return "".join(ASCII_FALLBACKS.get(c, "?") for c in text), error.end


codecs.register_error("fes-ascii", _ascii_fallback)


def _encodable(stream) -> None:
    """Make ``stream`` write what its encoding cannot hold as :data:`ASCII_FALLBACKS` instead of
    failing with UnicodeEncodeError (a C locale without UTF-8 mode)."""
    encoding = getattr(stream, "encoding", None) or "ascii"
    try:
        "".join(ASCII_FALLBACKS).encode(encoding)
    except (UnicodeEncodeError, LookupError):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None:
            try:
                reconfigure(errors="fes-ascii")
            except (ValueError, OSError):
                pass


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status. On a terminal (or with ``FES_PROGRESS=1``)
    each stage that has to be computed prints a line on standard error, so that a first report
    (some seconds) shows it is working. A terminal without UTF-8 gets ASCII in place of the
    signs it lacks (:data:`ASCII_FALLBACKS`); a reader that closes the pipe early (``| head``)
    ends the output quietly, with status 0.

    Parameters
    ----------
    argv : Sequence[str] or None, optional
        The arguments after the program name; None reads them from ``sys.argv``.

    Returns
    -------
    int
        The exit status: 0 on success, 1 for an answer that ``grade`` fails, and
        :data:`EXIT_BAD_DATA` (2) for data, an answer or an output folder that cannot be used.
    """
    previous = cache.progress
    if sys.stderr.isatty() or settings.read(settings.PROGRESS) not in ("", "0"):
        cache.progress = _progress
    for stream in (sys.stdout, sys.stderr):
        _encodable(stream)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always", cache.CacheWarning)
            warnings.showwarning = _warn_in_one_line
            status = _main(argv)
            sys.stdout.flush()
            return status
    except BrokenPipeError:
        # The reader has gone (python -m fes cache info | head): nothing more to say, and
        # nothing for the interpreter to flush into the closed pipe at exit.
        for stream in (sys.stdout, sys.stderr):
            try:
                devnull = os.open(os.devnull, os.O_WRONLY)
                os.dup2(devnull, stream.fileno())
            except (OSError, ValueError, AttributeError):
                pass
        return 0
    finally:
        cache.progress = previous


def _main(argv: Sequence[str] | None) -> int:
    arguments = _parser().parse_args(argv)
    if arguments.command in ("rig", "class"):
        try:
            return (_make_rig if arguments.command == "rig" else _make_class)(arguments)
        except data.RigDataError as error:
            print(f"fes: error: {error}", file=sys.stderr)
            return EXIT_BAD_DATA
    if arguments.command == "grade":
        return _grade(arguments)
    if arguments.command == "init":
        from fes.bench import lab, template

        try:
            template.write_blank_folder(arguments.folder, arguments.name, arguments.overwrite)
        except lab.OutputExists as error:
            print(f"fes: error: {error}", file=sys.stderr)
            return EXIT_BAD_DATA
        print(f"{arguments.folder}: wrote a blank data folder; fill in every FILL IN of its "
              f"rig.toml (python -m fes check --data {arguments.folder} names them)")
        return 0
    if arguments.command == "cache":
        if arguments.action == "info":
            print(cache.describe())
            return 0
        try:
            removed = cache.clear()
        except OSError as error:
            print(f"fes: error: {cache.cache_dir()}: cannot be cleared: "
                  f"{error.strerror or error}", file=sys.stderr)
            return EXIT_BAD_DATA
        print(f"{cache.cache_dir()}: removed {removed} files")
        return 0
    try:
        rig_data = data.load(arguments.data)
        if arguments.command == "check":
            print(_check(rig_data))
        elif arguments.command == "fingerprint":
            print(rig_data.fingerprint)
        elif arguments.command == "identify":
            found = pipeline.identification(rig_data)
            if found is None:
                raise data.RigDataError(str(rig_data.directory / data.RIG_FILE),
                                        "no estimation records",
                                        key="[identification] estimation",
                                        expected="at least one identification log")
            document = _identification_document(rig_data, found)
            print(json.dumps(document, indent=2) if arguments.json
                  else _identification_text(document))
        elif arguments.command == "export":
            from fes.bench import export as bench_export

            try:
                exported = bench_export.bench_export(rig_data)
                count = len(exported.identification_warnings)
                if count and not arguments.force:
                    raise bench_export.ExportRefused(
                        f"{arguments.out}: not written: the identification this design rests on "
                        f"has {count} warning{'s' if count != 1 else ''} (first: "
                        f"{exported.identification_warnings[0]}); fix the data, or pass --force "
                        "to export anyway (the warnings go into the export)")
                written = bench_export.write_export(exported, arguments.out, rig_data.directory,
                                                    arguments.overwrite)
            except (ValueError, FileExistsError) as error:
                print(f"fes: error: {error}", file=sys.stderr)
                return EXIT_BAD_DATA
            except OSError as error:
                print(f"fes: error: {arguments.out}: not written: {error.strerror or error}",
                      file=sys.stderr)
                return EXIT_BAD_DATA
            for warning in exported.warnings:
                print(f"fes: warning: {warning}", file=sys.stderr)
            print(f"{arguments.out}: wrote {len(written)} files (controller.json, controller.mat, "
                  f"README.md, C99 in double and single precision, {bench_export.MANIFEST})")
        elif arguments.command == "report":
            if arguments.json:
                print(json.dumps(pipeline.report(rig_data), indent=2, allow_nan=False))
            else:
                print(pipeline.designs(rig_data).statement())
                for result in pipeline.requirement_results(rig_data):
                    print(result.line())
                from fes.book import prose

                computed = pipeline.compute_values(rig_data)
                print(prose.sampled_loop_sentence(computed))
                if rig_data.identification:
                    print(prose.identified_models(computed))
                print(_table(pipeline.ledger(rig_data)))
    except data.RigDataError as error:
        print(f"fes: error: {error}", file=sys.stderr)
        return EXIT_BAD_DATA
    return 0
