"""fes.book.pages.appB_own_rig: a lab's folder, its commands and its broken copies."""

from __future__ import annotations

import contextlib
import dataclasses
import io


from fes import cli
from fes.book.notebook import Checks
from fes.book.pages import appB_own_rig as page


def fes_command(*arguments: str) -> str:
    """What ``python -m fes ARGUMENTS`` prints (the page's own helper)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        cli.main(list(arguments))
    return (out.getvalue() + err.getvalue()).strip()


def test_the_folder_is_named_and_kind_stated(rig):
    assert page.folder_glue(rig) == {"folder_name": rig.directory.name,
                                     "folder_kind": "the thesis reference"}
    other = dataclasses.replace(rig, is_reference=False)
    assert page.folder_glue(other)["folder_kind"] == "not the thesis reference"


def test_the_design_choices_table(rig):
    table = page.design_choices_table(rig.design)
    assert table.index.name == "key"
    assert "[design] gamma" in table.index


def test_text_edits():
    text = "a,b,c\n1,2,3\n4,5,6"
    assert page.replace_cell(text, ",", 1, 1, "x") == "a,b,c\n1,x,3\n4,5,6"
    assert page.replace_cell(text.replace(",", ";"), ";", 2, 0, "y") == "a;b;c\n1;2;3\ny;5;6"
    assert page.drop_line(text, 1) == "a,b,c\n4,5,6"


def test_the_first_log(rig):
    assert page.first_log_name(rig) == rig.identification[0].name
    assert page.first_log_name(dataclasses.replace(rig, identification=())) == next(
        iter(rig.experiments.values())).name
    assert page.first_log_name(dataclasses.replace(rig, identification=(),
                                                   experiments={})) is None


def test_a_misspelt_header_gets_one_error_line_and_the_folder_is_untouched(rig):
    before = (rig.directory / rig.identification[0].name).read_bytes()
    report = page.misspelt_header_report(rig, fes_command)
    assert (rig.directory / rig.identification[0].name).read_bytes() == before
    assert report.startswith(page.ERROR_MARK) and "/my-rig/" in report
    assert "curent_cmd_A" in report
    check = Checks("test")
    page.check_misspelt_header(check, report)
    assert check.failures == []
    assert page.misspelt_header_report(dataclasses.replace(rig, identification=()),
                                       fes_command) is None
    check = Checks("test")
    page.check_misspelt_header(check, None)
    assert check.failures == []
    check = Checks("test")
    page.check_misspelt_header(check, "OK")
    assert len(check.failures) == 1 and "'OK'" in check.failures[0]


def test_a_broken_copy_gets_one_error_line(rig):
    report = page.broken_copy_report(
        rig.directory, "rig.toml",
        lambda text: text.replace("spring_constant_N_per_mm = { value = ",
                                  "spring_constant_N_per_mm = { value = -", 1), fes_command)
    assert report.startswith(page.ERROR_MARK) and "/broken/rig.toml" in report
    check = Checks("test")
    page.check_one_error_line_each(check, {"negative spring": report})
    assert check.failures == []
    check = Checks("test")
    page.check_one_error_line_each(check, {"fine": "OK", "two lines": "fes: error: a\nb"})
    assert len(check.failures) == 2
    assert check.failures[0].startswith("fine: one error line")
