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
