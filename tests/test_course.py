"""The course kit: a course rig carries a rig id and no answer; grading compares with the truth."""

from __future__ import annotations

import json
from pathlib import Path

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
