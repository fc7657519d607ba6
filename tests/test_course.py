"""The course kit: a course rig carries a rig id and no answer; grading compares with the truth."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fes import cli, course


@pytest.fixture(scope="module")
def course_rig(tmp_path_factory) -> tuple[Path, Path]:
    root = tmp_path_factory.mktemp("course")
    folder, truth = root / "student17", root / "teacher" / "rig17.json"
    assert cli.main(["rig", "--out", str(folder), "--seed", "17", "--kp", "640", "--tp", "0.06",
                     "--no-experiments", "--truth", str(truth)]) == 0
    return folder, truth


def test_a_course_folder_carries_its_rig_id_and_not_its_answer(course_rig):
    folder, truth_path = course_rig
    truth = json.loads(truth_path.read_text(encoding="utf-8"))
    assert truth["truth"]["process_gain_rad_per_A_s"] == 640.0 and "--kp 640" in truth["command"]
    for path in sorted(folder.rglob("*")):
        if not path.is_file():
            continue
        text = path.read_text(encoding="utf-8")
        header = "\n".join(line for line in text.splitlines() if line.startswith("#"))
        assert truth["rig_id"] in text, path
        assert "--kp" not in text and "--tp" not in text, path
        assert "truth:" not in header and "Kp =" not in header and "random stream" not in header
        assert "synthetic" in text.lower(), path
    assert f'rig_id = "{truth["rig_id"]}"' in (folder / "rig.toml").read_text(encoding="utf-8")


def test_the_truth_file_may_not_lie_inside_the_students_folder(tmp_path, capsys):
    folder = tmp_path / "student"
    assert cli.main(["rig", "--out", str(folder), "--seed", "3", "--no-experiments",
                     "--truth", str(folder / "truth.json")]) == cli.EXIT_BAD_DATA
    assert "must not lie inside" in capsys.readouterr().err
    assert not (folder / "truth.json").exists()


def test_grading_a_sound_identification_passes_and_a_wrong_one_fails(course_rig, tmp_path,
                                                                      capsys):
    folder, truth_path = course_rig
    assert cli.main(["identify", "--data", str(folder), "--json"]) == 0
    answer = json.loads(capsys.readouterr().out)
    assert answer["rig_id"] == json.loads(truth_path.read_text())["rig_id"]
    answer_path = tmp_path / "answer.json"
    answer_path.write_text(json.dumps(answer), encoding="utf-8")
    assert cli.main(["grade", "--truth", str(truth_path), "--answer", str(answer_path)]) == 0
    out = capsys.readouterr().out
    assert "4 of 4 within tolerance: pass" in out and "tolerance 3 %" in out
    answer["model"]["process_gain_rad_per_A_s"] *= 1.05
    answer_path.write_text(json.dumps(answer), encoding="utf-8")
    assert cli.main(["grade", "--truth", str(truth_path), "--answer", str(answer_path)]) == 1
    assert "Kp" in capsys.readouterr().out
    answer["rig_id"] = "000000000000"
    answer_path.write_text(json.dumps(answer), encoding="utf-8")
    assert cli.main(["grade", "--truth", str(truth_path),
                     "--answer", str(answer_path)]) == cli.EXIT_BAD_DATA
    assert "computed on rig 000000000000" in capsys.readouterr().err


def test_grade_reads_a_report_too():
    truth = {"format": course.TRUTH_FORMAT, "rig_id": "abc",
             "truth": {"process_gain_rad_per_A_s": 600.0, "process_time_constant_s": 0.07,
                       "damping_N_m_s": 1.1 / 600.0, "inertia_kg_m2": 0.07 * 1.1 / 600.0}}
    report = {"data": {"rig_id": "abc"},
              "values": {"ident.process_gain_rad_per_A_s": 603.0,
                         "ident.process_time_constant_s": 0.0701,
                         "params.damping_N_m_s": 1.1 / 603.0,
                         "params.inertia_kg_m2": 0.0701 * 1.1 / 603.0}}
    verdicts = course.grade(truth, report)
    assert all(v.passed for v in verdicts)
    with pytest.raises(ValueError, match="rig"):
        course.grade(truth, {**report, "data": {"rig_id": "xyz"}})


# --- the seal: nothing in the folder leads back to the truth faster than identifying it ----------

def _seed_of(command: "np.ndarray", seeds: range) -> int | None:
    """The attack of the issue: the RBS current depends only on the seed, so match the logged
    command against ``default_rng([seed, 0])`` for small seeds."""
    from fes import rig, signals

    excitation = rig.Excitation()
    for seed in seeds:
        candidate = signals.random_binary_sequence(
            command.size, excitation.band, (-excitation.level_A, excitation.level_A),
            np.random.default_rng([seed, 0]))
        if np.array_equal(candidate, command):
            return seed
    return None


def _command_of(rig_id: str) -> str | None:
    """The other attack: hash candidate commands (seed, Kp, Tp1 on a grid) to the rig id."""
    from fes import rig

    for seed in range(30):
        for kp in range(600, 701, 20):
            for tp in (0.05, 0.06, 0.07):
                recipe = rig.recipe_with(seed, kp=float(kp), tp=tp)
                if recipe.rig_id == rig_id:
                    return recipe.command()
    return None


@pytest.mark.slow
def test_a_course_folder_cannot_be_matched_to_its_seed_or_command(course_rig):
    from fes import data, rig

    folder, truth_path = course_rig
    truth = json.loads(truth_path.read_text(encoding="utf-8"))
    command = data.load(folder).records("estimation")[0]["current_cmd_A"]
    assert _seed_of(np.asarray(command), range(2000)) is None
    assert _command_of(truth["rig_id"]) is None
    # Both attacks find an unsealed rig of the same command at once: the test can fail.
    unsealed = rig.recipe_with(17, kp=640.0, tp=0.06)
    assert _seed_of(rig.make_records(unsealed)[0].current_cmd_A, range(2000)) == 17
    assert _command_of(unsealed.rig_id) == unsealed.command()
    # The streams' seed and the id are random, of 128 and 48 bits, and kept by the teacher only.
    assert truth["seed"].bit_length() > 64 and truth["label"] == 17
    assert f"--seed {truth['seed']}" in truth["command"]
    assert len(truth["rig_id"]) == 12 and truth["rig_id"] != unsealed.rig_id
    for path in sorted(folder.rglob("*")):
        if path.is_file():
            text = path.read_text(encoding="utf-8")
            assert str(truth["seed"]) not in text and "--seed" not in text, path
    assert sorted(truth["logs"]) == sorted(p.relative_to(folder).as_posix()
                                           for p in folder.glob("identification/*.csv"))


def test_a_rig_that_is_not_a_course_rig_stays_reproducible_from_its_seed():
    import hashlib

    from fes import rig

    recipe = rig.recipe_with(7, kp=600.0)
    assert recipe.rig_id == hashlib.sha256(recipe.command().encode()).hexdigest()[:12]
    assert recipe.rig_id == rig.recipe_with(7, kp=600.0).rig_id
    np.testing.assert_array_equal(rig.make_records(recipe)[0].current_cmd_A,
                                  rig.make_records(rig.recipe_with(7, kp=600.0))[0].current_cmd_A)
    assert course.sealed(recipe).rig_id != course.sealed(recipe).rig_id


@pytest.fixture(scope="module")
def friends_answer(tmp_path_factory) -> dict:
    """A friend's identification: the same truth as course_rig's, another course rig."""
    root = tmp_path_factory.mktemp("friend")
    assert cli.main(["rig", "--out", str(root / "student18"), "--seed", "18", "--kp", "640",
                     "--tp", "0.06", "--no-experiments",
                     "--truth", str(root / "teacher" / "rig18.json")]) == 0
    from fes import data, pipeline

    rig_data = data.load(root / "student18")
    return cli._identification_document(rig_data, pipeline.identification(rig_data))


def _honest_answer(folder: Path) -> dict:
    from fes import data, pipeline

    rig_data = data.load(folder)
    return cli._identification_document(rig_data, pipeline.identification(rig_data))


GRADE_FAULTS = {
    "a JSON list": (lambda honest, friend, truth: [honest], "a JSON list, not an object"),
    "a list-valued quantity": (
        lambda honest, friend, truth: {**honest, "model": {
            **honest["model"], "process_gain_rad_per_A_s": [640.0]}},
        "key model.process_gain_rad_per_A_s: [640.0] is not a number"),
    "JSON nested 100,000 deep": (None, "nested too deeply"),
    "a UTF-16 file": (None, "UTF-16 text"),
    "no rig id": (lambda honest, friend, truth: {
        "model": {"process_gain_rad_per_A_s": 640.0, "process_time_constant_s": 0.06},
        "damping_N_m_s": truth["truth"]["damping_N_m_s"],
        "inertia_kg_m2": truth["truth"]["inertia_kg_m2"]}, "names no rig id"),
    "a friend's answer with an edited rig id": (
        lambda honest, friend, truth: {**friend, "rig_id": truth["rig_id"]},
        "which is not a log of rig"),
    "neither identify's nor report's shape": (lambda honest, friend, truth: {"Kp": 640.0},
                                              "neither a 'model' nor a 'values' table"),
}
"""Answers grade used to crash on (a list, a list-valued quantity, deep JSON, UTF-16) or pass
(no rig id, a friend's rig): each is one line and exit 2."""


@pytest.mark.parametrize("case", sorted(GRADE_FAULTS))
def test_grade_refuses_an_answer_in_one_line(case, course_rig, friends_answer, tmp_path, capsys):
    folder, truth_path = course_rig
    truth = json.loads(truth_path.read_text(encoding="utf-8"))
    make, fragment = GRADE_FAULTS[case]
    path = tmp_path / "answer.json"
    if case.startswith("JSON nested"):
        path.write_text("[" * 100_000 + "]" * 100_000, encoding="utf-8")
    elif case.startswith("a UTF-16"):
        path.write_text(json.dumps(_honest_answer(folder)), encoding="utf-16")
    else:
        path.write_text(json.dumps(make(_honest_answer(folder), friends_answer, truth)),
                        encoding="utf-8")
    capsys.readouterr()
    status = cli.main(["grade", "--truth", str(truth_path), "--answer", str(path)])
    captured = capsys.readouterr()
    assert status == cli.EXIT_BAD_DATA and captured.out == ""
    assert len(captured.err.strip().splitlines()) == 1 and "Traceback" not in captured.err
    assert captured.err.startswith(f"fes: error: {path}: ") and fragment in captured.err


def test_grade_refuses_a_truth_file_it_did_not_write(course_rig, tmp_path, capsys):
    folder, truth_path = course_rig
    answer = tmp_path / "answer.json"
    answer.write_text(json.dumps(_honest_answer(folder)), encoding="utf-8")
    fake = tmp_path / "truth.json"
    for content in ("[1, 2]", json.dumps({"format": course.TRUTH_FORMAT, "rig_id": "x",
                                          "truth": {"process_gain_rad_per_A_s": "640"}})):
        fake.write_text(content, encoding="utf-8")
        assert cli.main(["grade", "--truth", str(fake), "--answer", str(answer)]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"fes: error: {fake}: ") and len(err.strip().splitlines()) == 1


# --- a class from two commands: python -m fes class, python -m fes grade --answers ----------------

CLASS_SIZE = 30
CLASS_RECORD_S = 2.0
"""The class's records are 2 s long instead of 8 s (``--duration 2``): the same virtual bench and
sealing, a quarter of the simulation, and the book's method still identifies them well within the
tolerance (below 1 % on Kp and Tp1 here). Measured on 2 shared cores: making 30 rigs took 13 s of
CPU (34 s with 8 s records); the whole module about 45 s of CPU."""


def _roster(path: Path, size: int = CLASS_SIZE) -> Path:
    rows = ["name,id"] + [f"Student {number:02d},s{number:03d}" for number in range(1, size + 1)]
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    return path


def _identify_answer(entry: dict, factor: float = 1.0) -> dict:
    """An answer of the shape of python -m fes identify --json for a rig of the class, from its
    truth (times ``factor`` on Kp, and so on B), naming the rig's id and logs."""
    truth = entry["truth"]
    return {"rig_id": entry["rig_id"],
            "logs": [{"file": name, "sha256": digest} for name, digest in entry["logs"].items()],
            "model": {"process_gain_rad_per_A_s": truth["process_gain_rad_per_A_s"] * factor,
                      "process_time_constant_s": truth["process_time_constant_s"] * 1.004},
            "damping_N_m_s": truth["damping_N_m_s"] / factor,
            "inertia_kg_m2": truth["inertia_kg_m2"] * 1.004 / factor}


@pytest.fixture(scope="module")
def school(tmp_path_factory) -> dict:
    """A class of 30 made by the command line, and how long it took."""
    import time

    root = tmp_path_factory.mktemp("class")
    start = time.perf_counter()
    status = cli.main(["class", "--students", str(_roster(root / "roster.csv")),
                       "--out", str(root / "class"), "--duration", str(CLASS_RECORD_S)])
    seconds = time.perf_counter() - start
    assert status == 0
    truth = json.loads((root / "class" / course.TRUTH_FILE).read_text(encoding="utf-8"))
    return {"root": root, "out": root / "class", "truth": truth, "seconds": seconds}


@pytest.mark.slow
def test_a_class_is_one_sealed_rig_and_zip_per_student_and_one_truth(school):
    import zipfile

    out, truth = school["out"], school["truth"]
    entries = truth["students"]
    assert truth["format"] == course.CLASS_TRUTH_FORMAT and len(entries) == CLASS_SIZE
    assert [entry["folder"] for entry in entries] == [f"s{n:03d}" for n in range(1, 31)]
    assert len({entry["rig_id"] for entry in entries}) == CLASS_SIZE
    assert len({entry["truth"]["process_gain_rad_per_A_s"] for entry in entries}) == CLASS_SIZE
    assert "<your folder>.json" in (out / "README.md").read_text(encoding="utf-8")
    for entry in entries:
        folder = out / course.RIGS_FOLDER / entry["folder"]
        files = {p.relative_to(folder).as_posix(): p.read_bytes()
                 for p in folder.rglob("*") if p.is_file()}
        with zipfile.ZipFile(out / course.HANDOUT_FOLDER / f"{entry['folder']}.zip") as bundle:
            assert {name: bundle.read(name) for name in bundle.namelist()} == {
                f"{entry['folder']}/{name}": content for name, content in files.items()}
        text = b"".join(files.values()).decode("utf-8")
        assert entry["rig_id"] in text and str(entry["seed"]) not in text and "--kp" not in text
        assert f"{entry['folder']}.json" in files["README.md"].decode("utf-8")
        assert sorted(entry["logs"]) == sorted(name for name in files if name.endswith(".csv"))
        from fes import data

        rig_data = data.load(folder)
        assert rig_data.constants.rig_id == entry["rig_id"]
        assert rig_data.identification[0].samples == int(CLASS_RECORD_S * 1000) + 1
    # The truth sits outside every student's folder and zip.
    assert not any(p.name == "truth.json" for p in (out / course.RIGS_FOLDER).rglob("*"))
    print(f"\n30 course rigs of {CLASS_RECORD_S:g} s records made in {school['seconds']:.1f} s")


def test_a_class_is_graded_into_a_gradebook_from_a_folder_of_answers(school, capsys):
    import csv

    from fes import data, pipeline

    out, entries = school["out"], school["truth"]["students"]
    answers = school["root"] / "answers"
    answers.mkdir()
    expected = {}
    for number, entry in enumerate(entries, start=1):
        path = answers / f"{entry['folder']}.json"
        if number <= 3:  # identified on the rig's own folder, as a student does it
            rig_data = data.load(out / course.RIGS_FOLDER / entry["folder"])
            answer = cli._identification_document(rig_data, pipeline.identification(rig_data))
            expected[entry["folder"]] = "pass"
        elif number <= 23:
            answer, expected[entry["folder"]] = _identify_answer(entry, 1.01), "pass"
        elif number <= 28:
            answer, expected[entry["folder"]] = _identify_answer(entry, 1.08), "fail"
        elif number == 29:
            expected[entry["folder"]] = "missing"
            continue
        else:  # a friend's honest answer, handed in under this student's name
            answer = json.loads((answers / f"{entries[0]['folder']}.json").read_text())
            expected[entry["folder"]] = "refused"
        path.write_text(json.dumps(answer), encoding="utf-8")
    (answers / "stray.json").write_text("{}", encoding="utf-8")
    truth_path = out / course.TRUTH_FILE
    capsys.readouterr()
    assert cli.main(["grade", "--truth", str(truth_path), "--answers", str(answers)]) == 0
    printed = capsys.readouterr().out
    grades = school["root"] / "grades"
    with open(grades / course.GRADEBOOK, encoding="utf-8", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert [row["folder"] for row in rows] == [entry["folder"] for entry in entries]
    assert {row["folder"]: row["result"] for row in rows} == expected
    for row in rows:
        assert row["tolerance %"] == "3"
        if row["result"] == "fail":
            # J = kt Tp1 / Kp and B = kt / Kp (eq. 3.22): a wrong Kp takes both with it.
            assert (row["Kp"], row["B"], row["Tp1"], row["J"]) == ("fail", "fail", "pass", "fail")
            assert abs(float(row["Kp error %"]) - 8.0) < 1e-6
        elif row["result"] == "pass":
            assert all(row[symbol] == "pass" for symbol in ("Kp", "Tp1", "B", "J"))
            assert max(float(row[f"{s} error %"]) for s in ("Kp", "Tp1", "B", "J")) < 3
        else:
            assert row["Kp"] == "" and row["note"]
    refused = next(row for row in rows if row["result"] == "refused")
    assert f"computed on rig {entries[0]['rig_id']}" in refused["note"]
    summary = (grades / course.SUMMARY).read_text(encoding="utf-8")
    assert summary.startswith("30 students: 23 pass, 5 fail, 1 handed in nothing, 1 refused")
    assert "Kp 23, Tp1 28, B 23, J 23" in summary and "stray.json" in summary
    assert printed.startswith(summary)
    # One answer against the class's truth file: the rig it names is found in the class.
    single = answers / f"{entries[4]['folder']}.json"
    assert cli.main(["grade", "--truth", str(truth_path), "--answer", str(single)]) == 0
    assert f"rig {entries[4]['rig_id']}" in capsys.readouterr().out
    assert cli.main(["grade", "--truth", str(truth_path), "--answer",
                     str(answers / "stray.json")]) == 2
    assert "no rig of this class has the answer's rig id" in capsys.readouterr().err
    # Grading again replaces its own gradebook; an edited one is the teacher's, and stays.
    assert cli.main(["grade", "--truth", str(truth_path), "--answers", str(answers)]) == 0
    (grades / course.GRADEBOOK).write_text("the teacher's own marks\n", encoding="utf-8")
    capsys.readouterr()
    assert cli.main(["grade", "--truth", str(truth_path), "--answers", str(answers)]) == 2
    err = capsys.readouterr().err
    assert "gradebook.csv was changed since fes grade wrote it" in err
    assert (grades / course.GRADEBOOK).read_text(encoding="utf-8") == "the teacher's own marks\n"


def test_a_class_never_overwrites_what_it_does_not_own(school, tmp_path, capsys):
    roster = _roster(tmp_path / "roster.csv", size=2)
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    assert cli.main(["class", "--students", str(roster), "--out", str(foreign)]) == 2
    assert "holds files fes class did not write (notes.txt)" in capsys.readouterr().err
    assert sorted(p.name for p in foreign.iterdir()) == ["notes.txt"]
    before = (school["out"] / course.TRUTH_FILE).read_bytes()
    assert cli.main(["class", "--students", str(roster), "--out", str(school["out"])]) == 2
    assert "already holds a class; pass --overwrite" in capsys.readouterr().err
    assert (school["out"] / course.TRUTH_FILE).read_bytes() == before
    small = tmp_path / "small"
    arguments = ["class", "--students", str(roster), "--out", str(small), "--duration", "1"]
    assert cli.main(arguments) == 0
    (small / "README.md").write_text("the teacher's own README")
    assert cli.main(arguments + ["--overwrite"]) == 2
    assert "README.md was changed since fes class wrote it" in capsys.readouterr().err
    (small / "README.md").unlink()
    assert cli.main(arguments + ["--overwrite"]) == 0
    assert len(json.loads((small / course.TRUTH_FILE).read_text())["students"]) == 2


ROSTER_FAULTS = {
    "a duplicate name": ("name\nAnn Lee\nBo\nann  lee\n", "column 'name', line 4",
                         "the name 'ann lee' is also that of line 2"),
    "an empty name": ("name,id\nAnn,1\n,2\n", "column 'name', line 3", "the name is empty"),
    "a duplicate id": ("name,id\nAnn,s1\nBo,S1\n", "column 'id', line 3", "also that of line 2"),
    "names that make one folder": ("name\nAnn Lee\nAnn-Lee\n", "line 3",
                                   "the folder name 'ann-lee'"),
    "no name column": ("student,id\nAnn,1\n", "line 1", "no 'name' column"),
    "too many fields": ("name\nAnn\nBo,extra\n", "line 3", "2 fields, the header names 1"),
    "an unterminated quote": ('name\nAnn\n"Bo\n', "line 3", "not a CSV file that can be read"),
    "not UTF-8": (b"name\nAnn\nC\xe9line\n", "", "not UTF-8 text"),
    "no students": ("name,id\n\n", "", "no students"),
}


@pytest.mark.parametrize("case", sorted(ROSTER_FAULTS))
def test_a_bad_roster_is_one_line_naming_file_line_and_fault(case, tmp_path, capsys):
    content, where, fault = ROSTER_FAULTS[case]
    roster = tmp_path / "roster.csv"
    (roster.write_bytes if isinstance(content, bytes) else roster.write_text)(content)
    status = cli.main(["class", "--students", str(roster), "--out", str(tmp_path / "out")])
    captured = capsys.readouterr()
    assert status == cli.EXIT_BAD_DATA and captured.out == "" and "Traceback" not in captured.err
    assert len(captured.err.strip().splitlines()) == 1, captured.err
    assert captured.err.startswith(f"fes: error: {roster}") and fault in captured.err
    assert where in captured.err
    assert not (tmp_path / "out").exists()


def test_grade_answers_refuses_a_single_rigs_truth_and_a_missing_folder(course_rig, tmp_path,
                                                                        capsys):
    folder, truth_path = course_rig
    assert cli.main(["grade", "--truth", str(truth_path), "--answers", str(tmp_path)]) == 2
    assert "not a class truth file of python -m fes class" in capsys.readouterr().err
    with pytest.raises(SystemExit) as stopped:
        cli.main(["grade", "--truth", str(truth_path), "--answer", str(truth_path),
                  "--answers", str(tmp_path)])
    assert stopped.value.code == 2 and "not allowed with argument" in capsys.readouterr().err
    assert cli.main(["grade", "--truth", str(truth_path), "--answers",
                     str(tmp_path / "nowhere")]) == 2
    assert "not a class truth file" in capsys.readouterr().err


def test_the_class_commands_are_documented_in_help_and_readme(capsys):
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")
    assert "python -m fes class --students" in readme and "--answers" in readme
    with pytest.raises(SystemExit):
        cli.main(["class", "--help"])
    text = capsys.readouterr().out
    assert "--students ROSTER" in text and "teacher/truth.json" in text
