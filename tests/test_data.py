"""fes.data: the data contract. Each fault gives its own one-line message."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from conftest import list_logs, write_identification_log
from fes import choices, data
from fes.data import RigDataError


def folder_state(folder: Path) -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(folder)): (p.stat().st_mtime_ns, p.stat().st_size)
            for p in sorted(folder.rglob("*"))}


def test_reference_folder_loads_and_is_the_reference():
    rig = data.load()
    assert rig.is_reference
    assert rig.fingerprint == data.reference_fingerprint()
    assert rig.synthetic
    assert rig.constants.sample_rate_Hz == 1000.0


def test_reference_fingerprint_is_current():
    """Fails when data/ changed without updating fes/reference.json (see its note)."""
    assert data.fingerprint(data.DEFAULT_DATA_DIR) == data.reference_fingerprint()


def test_a_changed_copy_is_not_the_reference(rig_folder):
    assert data.load(rig_folder).is_reference
    rig_toml = rig_folder / "rig.toml"
    rig_toml.write_text(rig_toml.read_text().replace("value = 322.45", "value = 250.0"))
    rig = data.load(rig_folder)
    assert not rig.is_reference
    assert rig.constants.spring_constant_N_per_m == pytest.approx(2.5e5)


def test_fingerprint_ignores_line_endings(rig_folder):
    before = data.fingerprint(rig_folder)
    rig_toml = rig_folder / "rig.toml"
    rig_toml.write_bytes(rig_toml.read_bytes().replace(b"\n", b"\r\n"))
    assert data.fingerprint(rig_folder) == before


def test_environment_variable_and_explicit_folder(rig_folder, monkeypatch):
    monkeypatch.setenv("FES_DATA", str(rig_folder))
    assert data.resolve_data_dir() == rig_folder.resolve()
    monkeypatch.setenv("FES_DATA", "data")
    assert data.resolve_data_dir() == data.DEFAULT_DATA_DIR
    monkeypatch.delenv("FES_DATA")
    assert data.resolve_data_dir() == data.DEFAULT_DATA_DIR
    assert data.resolve_data_dir(rig_folder) == rig_folder.resolve()


def test_valid_logs_load_read_only(rig_folder):
    write_identification_log(rig_folder / "identification" / "a.csv")
    write_identification_log(rig_folder / "identification" / "b.csv")
    list_logs(rig_folder, ["identification/a.csv"], ["identification/b.csv"])
    rig = data.load(rig_folder)
    assert [log.role for log in rig.identification] == ["estimation", "validation"]
    log = rig.records("estimation")[0]
    assert log.samples == 500 and log.synthetic
    assert log.duration_s == pytest.approx(0.499)
    with pytest.raises(ValueError):
        log["current_cmd_A"][0] = 1.0


def test_loading_never_writes_into_the_folder(rig_folder):
    write_identification_log(rig_folder / "identification" / "a.csv")
    list_logs(rig_folder, ["identification/a.csv"])
    before = folder_state(rig_folder)
    data.load(rig_folder)
    assert folder_state(rig_folder) == before


# --- faults of rig.toml ----------------------------------------------------------------------

def edit_rig(folder: Path, old: str, new: str) -> None:
    path = folder / "rig.toml"
    text = path.read_text()
    assert old in text, old
    path.write_text(text.replace(old, new))


def fault_message(folder: Path) -> str:
    with pytest.raises(RigDataError) as info:
        data.load(folder)
    message = str(info.value)
    assert "\n" not in message
    return message


def test_missing_folder(tmp_path):
    message = fault_message(tmp_path / "nowhere")
    assert "nowhere" in message and "data folder not found" in message


def test_missing_rig_file(rig_folder):
    (rig_folder / "rig.toml").unlink()
    message = fault_message(rig_folder)
    assert "rig.toml" in message and "file not found" in message


RIG_FILE_FAULTS = {
    "invalid TOML": ("[position_part]", "[position_part", ["not valid TOML"]),
    "missing constant": ("torque_constant_Nm_per_A = {", "# torque_constant_Nm_per_A = {",
                         ["key [force_part] torque_constant_Nm_per_A", "missing"]),
    "misspelled constant": ("torque_constant_Nm_per_A =", "torque_constant_Nm_perA =",
                            ["torque_constant_Nm_perA",
                             "did you mean 'torque_constant_Nm_per_A'"]),
    "out of range": ("lead_mm = { value = 5.0", "lead_mm = { value = -5.0",
                     ["key [force_part] lead_mm", "-5 is out of range", "(0, 100]"]),
    "not a number": ("value = 1.1,", 'value = "1.1",',
                     ["torque_constant_Nm_per_A", "'1.1' is not a number"]),
    "unknown table": ("[position_part]", "[positionpart]", ["did you mean [position_part]"]),
    "misspelled design table": ("[design]", "[desing]", ["did you mean [design]"]),
    "misspelled design key": ("position_damping_ratio =", "position_damping =",
                              ["[design] position_damping", "did you mean"]),
    "moved key": ("[position_part]\n", "[position_part]\nspeed_limit_rpm = 1000.0\n",
                  ["[position_part] speed_limit_rpm", "moved to [design] position_speed_limit_rpm"]),
    "strictly proper W2": ("W2 = { numerator = [1.6, 3.0]", "W2 = { numerator = [3.0]",
                           ["[design] W2", "must be biproper"]),
    "unstable weight": ("denominator = [1.0, 15.18, 57.6]", "denominator = [1.0, -15.18, 57.6]",
                        ["[design] W1", "unstable"]),
    "improper prefilter": ("prefilter = { numerator = [0.01, 1.0]",
                           "prefilter = { numerator = [1.0, 0.01, 1.0]",
                           ["[design] prefilter", "improper"]),
    "weight not numbers": ("W3 = { numerator = [1.0, 5000.0]", 'W3 = { numerator = ["1", 5000.0]',
                           ["[design] W3", "not a list of numbers"]),
    "unknown gamma rule": ('gamma = { rule = "bound"', 'gamma = { rule = "fixed"',
                           ["[design] gamma", "'fixed' is not one of bound, factor"]),
    "gamma factor below 1": ('gamma = { rule = "bound", value = 0.9807, fallback_factor = 1.1',
                             'gamma = { rule = "factor", value = 0.9',
                             ["[design] gamma", "out of range", "above 1"]),
    "feedforward band above Nyquist": ('feedforward = { rule = "constant", value = 0.05',
                                       'feedforward = { rule = "mean_gain", band_Hz = [10, 900]',
                                       ["[design] feedforward", "above the Nyquist frequency"]),
    "feedforward value with the filter": ('feedforward = { rule = "constant"',
                                          'feedforward = { rule = "filter"',
                                          ["[design] feedforward", "'value' belongs to rule"]),
    "negative noise": ("load_cell_noise_variance_N2 = { value = 10.0",
                       "load_cell_noise_variance_N2 = { value = -10.0",
                       ["load_cell_noise_variance_N2", "out of range", "[0, 1e+06]"]),
    "unknown role": ("validation = [", "validaton = [", ["did you mean 'validation'"]),
}


@pytest.mark.parametrize("fault", sorted(RIG_FILE_FAULTS))
def test_rig_file_fault(rig_folder, fault):
    old, new, fragments = RIG_FILE_FAULTS[fault]
    edit_rig(rig_folder, old, new)
    message = fault_message(rig_folder)
    assert "rig.toml" in message
    for fragment in fragments:
        assert fragment in message, (fragment, message)


def test_design_choices_are_the_thesis_s_when_absent(rig_folder):
    rig = data.load(rig_folder)
    assert rig.design.all_thesis
    text = (rig_folder / "rig.toml").read_text()
    start = text.index("\n[design]\n") + 1
    end = text.index("# Logs by role")
    (rig_folder / "rig.toml").write_text(text[:start] + text[end:])
    bare = data.load(rig_folder)
    # Not the reference any more: the two numbers the thesis derived for its own plant become
    # the thesis's method on this rig's plant; every other choice is the thesis's.
    method = choices.by_thesis_method(choices.thesis_choices())
    assert bare.design == method and bare.design.all_thesis
    assert bare.design.feedforward.rule == "mean_gain" and bare.design.feedforward.value is None
    assert bare.design.gamma.rule == choices.THESIS_RATIO
    assert bare.design.gamma.value == choices.thesis_choices().gamma.value
    labels = {row["key"]: row["choice"] for row in bare.design.rows()}
    assert labels["[design] gamma"] == labels["[design] feedforward"] == (
        "thesis's method, this rig's number")
    assert labels["[design] W1"] == "thesis design choice"
    edit_rig(rig_folder, "# Logs by role",
             '[design]\nposition_bandwidth_rad_per_s = { value = 60.0, source = "ours" }\n'
             "# Logs by role")
    changed = data.load(rig_folder).design
    assert changed.given == ("position_bandwidth_rad_per_s",)
    assert changed.position_bandwidth_rad_per_s.value == 60.0
    assert not changed.position_bandwidth_rad_per_s.thesis and not changed.all_thesis
    labels = {row["key"]: row["choice"] for row in changed.rows()}
    assert labels["[design] position_bandwidth_rad_per_s"] == "this rig's choice"
    assert labels["[design] W1"] == "thesis design choice"
    assert labels["[design] position_damping_ratio"] == "book default"


def test_nominal_model_without_logs(nominal_rig_folder):
    rig = data.load(nominal_rig_folder)
    assert rig.identification == ()
    assert rig.constants.nominal_process_gain_rad_per_A_s == 750.0


def test_half_a_nominal_model(nominal_rig_folder):
    edit_rig(nominal_rig_folder, "nominal_process_time_constant_s =",
             "# nominal_process_time_constant_s =")
    assert "nominal_process_time_constant_s" in fault_message(nominal_rig_folder)


def test_no_model_at_all(nominal_rig_folder):
    rig_folder = nominal_rig_folder
    edit_rig(rig_folder, "nominal_process_time_constant_s =", "# nominal_process_time_constant_s =")
    edit_rig(rig_folder, "nominal_process_gain_rad_per_A_s =", "# nominal_process_gain_rad_per_A_s =")
    message = fault_message(rig_folder)
    assert "nominal_process_gain_rad_per_A_s" in message and "identification logs" in message


# --- faults of a CSV log ---------------------------------------------------------------------

def log_fault(folder: Path, edit) -> str:
    path = write_identification_log(folder / "identification" / "a.csv")
    lines = path.read_text().splitlines()
    path.write_text("\n".join(edit(lines)) + "\n")
    list_logs(folder, ["identification/a.csv"])
    message = fault_message(folder)
    assert "identification/a.csv" in message
    return message


def test_listed_log_missing(rig_folder):
    list_logs(rig_folder, ["identification/absent.csv"])
    message = fault_message(rig_folder)
    assert "identification/absent.csv" in message and "file not found" in message


def test_misspelled_column(rig_folder):
    message = log_fault(rig_folder, lambda lines: [lines[0], lines[1].replace("current_cmd_A",
                                                                              "curent_cmd_A")]
                        + lines[2:])
    assert "column 'current_cmd_A'" in message and "'curent_cmd_A'" in message
    assert "line 2" in message


def test_missing_column(rig_folder):
    def drop_angle(lines):
        return [lines[0]] + [",".join(line.split(",")[:2]) for line in lines[1:]]
    message = log_fault(rig_folder, drop_angle)
    assert "column 'motor_angle_rad'" in message and "missing" in message


def replace_cell(row: int, column: int, text: str):
    """An edit of the log's lines that puts ``text`` into one cell (row 0 is the comment)."""
    def edit(lines):
        fields = lines[row].split(",")
        fields[column] = text
        return lines[:row] + [",".join(fields)] + lines[row + 1:]
    return edit


@pytest.mark.parametrize("text, column, problem", [
    ("abc", "motor_angle_rad", "'abc' is not a number"),
    ("nan", "current_cmd_A", "'nan' is not finite"),
    ("inf", "current_cmd_A", "'inf' is not finite"),
    ("-inf", "motor_angle_rad", "'-inf' is not finite"),
    ("", "current_cmd_A", "empty cell"),
])
def test_bad_cell(rig_folder, text, column, problem):
    index = ["time_s", "current_cmd_A", "motor_angle_rad"].index(column)
    message = log_fault(rig_folder, replace_cell(10, index, text))
    assert f"column '{column}'" in message and "line 11" in message and problem in message


def test_short_row(rig_folder):
    message = log_fault(rig_folder, lambda lines: lines[:40] + ["0.5,1.0"] + lines[41:])
    assert "line 41" in message and "2 fields" in message


def test_time_not_increasing(rig_folder):
    def repeat(lines):
        return lines[:50] + [lines[49]] + lines[51:]
    message = log_fault(rig_folder, repeat)
    assert "column 'time_s'" in message and "line 51" in message and "does not increase" in message


def test_non_uniform_time(rig_folder):
    def jitter(lines):
        fields = lines[60].split(",")
        fields[0] = f"{float(fields[0]) + 0.0004:.6f}"
        return lines[:60] + [",".join(fields)] + lines[61:]
    message = log_fault(rig_folder, jitter)
    assert "column 'time_s'" in message and "not uniform" in message and "line 61" in message


def test_wrong_sample_rate(rig_folder):
    write_identification_log(rig_folder / "identification" / "a.csv", sample_time_s=2e-3)
    list_logs(rig_folder, ["identification/a.csv"])
    message = fault_message(rig_folder)
    assert "sampled at 500 Hz" in message and "sample_rate_Hz = 1000" in message


def test_too_few_samples(rig_folder):
    write_identification_log(rig_folder / "identification" / "a.csv", samples=20)
    list_logs(rig_folder, ["identification/a.csv"])
    message = fault_message(rig_folder)
    assert "only 20 samples" in message and f"at least {data.MIN_SAMPLES}" in message


def test_header_only(rig_folder):
    message = log_fault(rig_folder, lambda lines: lines[:2])
    assert "only 0 samples" in message


def test_error_fields_are_kept():
    error = RigDataError("x.csv", "bad", column="time_s", line=3, expected="good")
    assert (error.path, error.column, error.line, error.expected) == ("x.csv", "time_s", 3, "good")
    assert str(error) == "x.csv, column 'time_s', line 3: bad (expected good)"


# --- a folder is self-contained, and a file that is not text gets one line too ----------------

@pytest.mark.parametrize("listed, problem", [
    ("/etc/hostname", "is an absolute path"),
    ("../outside.csv", "leaves the data folder"),
    ("identification/../../outside.csv", "leaves the data folder"),
])
def test_listed_files_stay_inside_the_folder(rig_folder, listed, problem):
    write_identification_log(rig_folder.parent / "outside.csv")
    list_logs(rig_folder, [listed])
    message = fault_message(rig_folder)
    assert "rig.toml" in message and "[identification] estimation" in message
    assert problem in message


def test_a_link_out_of_the_folder_is_refused(rig_folder):
    outside = write_identification_log(rig_folder.parent / "outside.csv")
    (rig_folder / "identification" / "link.csv").symlink_to(outside)
    list_logs(rig_folder, ["identification/link.csv"])
    assert "link to a file outside the data folder" in fault_message(rig_folder)


def test_a_log_listed_twice(rig_folder):
    list_logs(rig_folder, ["identification/rbs_estimation_1.csv"],
              ["identification/rbs_estimation_1.csv"])
    message = fault_message(rig_folder)
    assert "listed twice" in message and "[identification] estimation" in message


def test_a_folder_listed_as_a_log(rig_folder):
    list_logs(rig_folder, ["identification"])
    assert "not a file" in fault_message(rig_folder)


def raw_fault(folder: Path, content: bytes) -> str:
    path = folder / "identification" / "a.csv"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(content)
    list_logs(folder, ["identification/a.csv"])
    message = fault_message(folder)
    assert "identification/a.csv" in message
    return message


def good_log_text() -> str:
    return ("time_s,current_cmd_A,motor_angle_rad\n"
            + "".join(f"{i / 1000:.3f},0.5,{i * 0.01:.4f}\n" for i in range(200)))


@pytest.mark.parametrize("content, problem", [
    (b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR", "binary: a NUL byte"),
    (b"PK\x03\x04\x14\0\x06\0", "spreadsheet (.xlsx), not text"),
    (good_log_text().encode("utf-16"), "UTF-16 text"),
    (("# Messung 20 \u00b0C\n" + good_log_text()).encode("latin-1"), "not UTF-8 text: byte"),
    (good_log_text().replace(",", ";").encode(), "separated by semicolons"),
    (good_log_text().replace(",", "\t").encode(), "separated by tabs"),
    (good_log_text().replace(",", ";").replace(".", ",").encode(), "separated by semicolons"),
    (b"", "no header line"),
    (b"# only a comment\n", "no header line"),
])
def test_a_file_that_is_not_a_comma_separated_text_log(rig_folder, content, problem):
    assert problem in raw_fault(rig_folder, content)


def test_a_rig_file_that_is_not_text(rig_folder):
    (rig_folder / "rig.toml").write_bytes("name = '\u00e9'\n".encode("latin-1"))
    message = fault_message(rig_folder)
    assert "rig.toml" in message and "not UTF-8 text" in message


def test_a_log_with_windows_line_endings_and_a_bom_loads(rig_folder):
    path = rig_folder / "identification" / "a.csv"
    path.write_bytes(b"\xef\xbb\xbf" + good_log_text().replace("\n", "\r\n").encode())
    list_logs(rig_folder, ["identification/a.csv"])
    assert data.load(rig_folder).records("estimation")[0].samples == 200


def test_the_data_readme_documents_every_design_key():
    text = (data.DEFAULT_DATA_DIR / "README.md").read_text(encoding="utf-8")
    for key in choices.DESIGN_KEYS:
        if key != "description":
            assert f"| `{key}` |" in text, key
    for spec in data.RIG_KEYS:
        assert f"`{spec.where}`" in text, spec.where


def test_an_unknown_experiment_name_lists_the_known_ones(rig_folder):
    edit_rig(rig_folder, "step_disturbance_5mm =", "step_and_disturbance_5mm =")
    message = fault_message(rig_folder)
    assert "[experiments] step_and_disturbance_5mm" in message and "did you mean" in message
    assert all(name in message for name in data.EXPERIMENT_SCENARIOS)


def test_the_virtual_lab_makes_exactly_the_known_experiments():
    from fes import lab

    assert tuple(lab.EXPERIMENTS) == tuple(data.EXPERIMENT_SCENARIOS)


# --- a lab's own export: its headers, units, delimiter and decimal mark -----------------------

LAB_COLUMNS = '''
[csv]
delimiter = ";"
decimal = ","

[columns.identification]
time_s = { column = "Time [ms]", unit = "ms" }
current_cmd_A = { column = "Current command [mA]", unit = "mA" }
motor_angle_rad = { column = "Motor angle [deg]", unit = "deg" }
'''


def lab_export(source: Path, target: Path) -> None:
    """A reference identification log as a lab's target might export it: times in ms, current
    in mA, angle in degrees, semicolons and decimal commas, its own header, no comments."""
    rows = np.loadtxt(source, delimiter=",", ndmin=2, usecols=(0, 1, 2))
    lines = ["Time [ms];Current command [mA];Motor angle [deg]"]
    lines += [f"{1e3 * t:.3f};{1e3 * i:.4f};{np.degrees(a):.8f}".replace(".", ",")
              for t, i, a in rows]
    target.write_text("\n".join(lines) + "\n", encoding="utf-8")


def drop_experiments(folder: Path) -> None:
    """List no experiment logs (a lab that has run none yet)."""
    path = folder / "rig.toml"
    text = path.read_text()
    path.write_text(text[:text.index("[experiments]")] + "[experiments]\n")


def test_a_lab_export_is_read_through_the_column_map(rig_folder):
    reference = data.load(rig_folder).records("estimation")[0]
    source = rig_folder / reference.name
    text = source.read_text().splitlines()
    clean = rig_folder / "clean.csv"
    clean.write_text("\n".join(line for line in text if not line.startswith(("#", "time_s")))
                     + "\n")
    lab_export(clean, rig_folder / "identification" / "lab_1.csv")
    clean.unlink()
    list_logs(rig_folder, ["identification/lab_1.csv"])
    edit_rig(rig_folder, "# Logs by role", LAB_COLUMNS + "\n# Logs by role")
    drop_experiments(rig_folder)
    log = data.load(rig_folder).records("estimation")[0]
    for column in data.IDENTIFICATION_COLUMNS:
        np.testing.assert_allclose(log[column], reference[column], rtol=0, atol=2e-7)


@pytest.mark.parametrize("old, new, fragments", [
    ('unit = "deg"', 'unit = "grad"', ["unit 'grad'", "one of rad, deg, rev, counts"]),
    ('unit = "deg"', 'unit = "counts"', ["needs counts_per_rev"]),
    ("motor_angle_rad = {", "motor_angle = {", ["not a column of the contract",
                                                "did you mean 'motor_angle_rad'"]),
    ('delimiter = ";"', 'delimiter = ","', ["decimal mark is also the delimiter"]),
])
def test_column_map_faults(rig_folder, old, new, fragments):
    edit_rig(rig_folder, "# Logs by role", LAB_COLUMNS + "\n# Logs by role")
    edit_rig(rig_folder, old, new)
    message = fault_message(rig_folder)
    for fragment in fragments:
        assert fragment in message, message


def test_a_header_in_another_unit_says_how_to_map_it(rig_folder):
    message = log_fault(rig_folder, lambda lines: [lines[0], lines[1].replace(
        "motor_angle_rad", "motor_angle_deg")] + lines[2:])
    assert "'motor_angle_deg', the same quantity in deg" in message
    assert '[columns.identification] motor_angle_rad = { column = "motor_angle_deg", unit = "deg" }' in message


def test_requirements_of_the_rig_replace_the_thesis_s(rig_folder):
    from fes import pipeline

    edit_rig(rig_folder, "# Logs by role", "[requirements]\nbandwidth_Hz = 30.0\n"
                                           "steady_state_error_N = { value = 25.0, source = "
                                           "\"our spec\" }\n\n# Logs by role")
    rig = data.load(rig_folder)
    assert rig.requirements.bandwidth.bound == 30.0 and not rig.requirements.bandwidth.thesis
    assert rig.requirements.max_force_error.thesis
    results = {r.requirement.key: r for r in pipeline.requirement_results(rig)}
    assert results["bandwidth_Hz"].met is False and results["max_force_error_N"].met is True
    assert "(this rig's): ours" in results["bandwidth_Hz"].line()
    assert "NOT met" in results["bandwidth_Hz"].line()


@pytest.mark.parametrize("old, new, fragment", [
    ("# Logs by role", "[requirements]\nbandwidth = 30.0\n# Logs by role",
     "did you mean 'bandwidth_Hz'"),
    ("# Logs by role", "[requirements]\nbandwidth_Hz = -3.0\n# Logs by role",
     "not a positive number"),
])
def test_requirement_faults(rig_folder, old, new, fragment):
    edit_rig(rig_folder, old, new)
    assert fragment in fault_message(rig_folder)


def test_a_relative_fes_data_is_read_from_the_working_directory_first(rig_folder, monkeypatch):
    monkeypatch.chdir(rig_folder.parent)
    monkeypatch.setenv("FES_DATA", rig_folder.name)
    assert data.resolve_data_dir() == rig_folder.resolve()
    monkeypatch.setenv("FES_DATA", "data")  # not here: the repository's
    assert data.resolve_data_dir() == data.DEFAULT_DATA_DIR


@pytest.mark.parametrize("gamma, feedforward", [
    ('{ rule = "factor", value = 1.5, source = "test" }', '{ rule = "filter" }'),
    ('{ rule = "bound", value = 0.3, fallback_factor = 1.2 }',
     '{ rule = "mean_gain", band_Hz = [5.0, 200.0] }'),
])
def test_the_design_follows_the_folder_s_gamma_and_feedforward_rules(rig_folder, gamma,
                                                                     feedforward):
    from fes import pipeline

    text = (rig_folder / "rig.toml").read_text()
    lines = [f"gamma = {gamma}" if line.startswith("gamma = ") else
             f"feedforward = {feedforward}" if line.startswith("feedforward = ") else line
             for line in text.splitlines()]
    (rig_folder / "rig.toml").write_text("\n".join(lines) + "\n")
    rig = data.load(rig_folder)
    designs = pipeline.designs(rig)
    optimum = designs.optimal.gamma
    if 'rule = "factor"' in gamma:
        assert designs.gamma_rule_applied == "factor"
        assert designs.ours.gamma == pytest.approx(1.5 * optimum)
        assert designs.feedforward_gain is None  # the filter Fs of eq. 4.44
    else:  # 0.3 is below the optimum: the fallback applies
        assert designs.gamma_rule_applied == "fallback"
        assert designs.ours.gamma == pytest.approx(1.2 * optimum)
        assert designs.feedforward_band_Hz == (5.0, 200.0)
        assert designs.feedforward_gain == pytest.approx(designs.feedforward_ours_constant)
    assert {row["choice"] for row in rig.design.rows()
            if row["key"] in ("[design] gamma", "[design] feedforward")} == {"this rig's choice"}


# --- input that used to crash: one line each ---------------------------------------------------

HUGE = "9" * 400
"""An integer of 400 digits: TOML reads it, a float cannot hold it."""


@pytest.mark.parametrize("old, new, fragments", [
    ("spring_constant_N_per_mm = { value = 322.45", f"spring_constant_N_per_mm = {{ value = {HUGE}",
     ["key [force_part] spring_constant_N_per_mm", "an integer of 400 digits",
      "out of range"]),
    ("W2 = { numerator = [1.6, 3.0]", f"W2 = {{ numerator = [{HUGE}, 3.0]",
     ["key [design] W2", "not finite (or too large for a float)"]),
    ("position_damping_ratio = { value = 1.0", f"position_damping_ratio = {{ value = {HUGE}",
     ["key [design] position_damping_ratio", "an integer of 400 digits", "out of range"]),
    ("# Logs by role", f"[requirements]\nbandwidth_Hz = {HUGE}\n# Logs by role",
     ["bandwidth_Hz", "an integer of 400 digits is not a positive number"]),
    ("# Logs by role", "x = " + "[" * 5000 + "]" * 5000 + "\n# Logs by role",
     ["not valid TOML", "nested too deeply"]),
    ("# Logs by role", '[columns.identification]\nmotor_angle_rad = { column = "a", sign = 2 }\n'
                       "# Logs by role", ["[columns.identification] motor_angle_rad",
                                          "sign = 2 is not 1 or -1"]),
    ("# Logs by role", '[columns.identification]\nmotor_angle_rad = { column = "a", unit = '
                       f'"counts", counts_per_rev = {HUGE} }}\n# Logs by role',
     ["needs counts_per_rev"]),
    ("# Logs by role", "[columns]\nidentification = 5\n# Logs by role",
     ["[columns.identification] is not a table"]),
])
def test_rig_file_input_that_used_to_crash(rig_folder, old, new, fragments):
    edit_rig(rig_folder, old, new)
    message = fault_message(rig_folder)
    assert "rig.toml" in message and len(message) < 400
    for fragment in fragments:
        assert fragment in message, (fragment, message)


def test_a_stray_quote_in_a_long_log_names_its_line(rig_folder):
    """A field that opens with a quote swallows the rest of the file: past the CSV reader's
    field limit, that was a traceback (_csv.Error)."""
    name = "identification/rbs_estimation_1.csv"
    path = rig_folder / name
    lines = path.read_text().splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("time_s"))
    time, current, angle = lines[header + 5].split(",")
    lines[header + 5] = ",".join([time, '"' + current, angle])
    path.write_text("\n".join(lines) + "\n")
    message = fault_message(rig_folder)
    assert name in message and f"line {header + 6}" in message
    assert "opens with a quote" in message


def test_a_stray_quote_in_a_short_log_names_its_line(rig_folder):
    message = log_fault(rig_folder, replace_cell(30, 1, '"0.5'))
    assert "line 31" in message and "opens with a quote" in message


@pytest.mark.parametrize("text", ["1e308", "-1e300", "123456789012345678"])
def test_a_sample_too_large_to_be_measured(rig_folder, text):
    """1e308 is finite: check accepted it and identify crashed on its square."""
    message = log_fault(rig_folder, replace_cell(12, 2, text))
    assert "column 'motor_angle_rad'" in message and "line 13" in message
    assert f"'{text}' is too large to be a measurement" in message


def test_a_symlink_loop_listed_as_a_log(rig_folder):
    folder = rig_folder / "identification"
    (folder / "loop_a.csv").symlink_to(folder / "loop_b.csv")
    (folder / "loop_b.csv").symlink_to(folder / "loop_a.csv")
    list_logs(rig_folder, ["identification/loop_a.csv"])
    message = fault_message(rig_folder)
    assert "[identification] estimation" in message and "loop of symbolic links" in message


def test_a_dangling_link_and_a_rig_file_linked_from_outside(rig_folder):
    (rig_folder / "identification" / "gone.csv").symlink_to(rig_folder / "nowhere.csv")
    list_logs(rig_folder, ["identification/gone.csv"])
    assert "symbolic link to nothing" in fault_message(rig_folder)
    outside = rig_folder.parent / "rig-outside.toml"
    (rig_folder / "rig.toml").rename(outside)
    (rig_folder / "rig.toml").symlink_to(outside)
    assert "link to a file outside the data folder" in fault_message(rig_folder)


def test_a_hidden_file_cannot_be_listed(rig_folder):
    """The fingerprint, the cache key and the published zip leave hidden files out, so a listed
    one would be analysed without being covered."""
    hidden = rig_folder / ".private" / "rbs.csv"
    hidden.parent.mkdir()
    hidden.write_bytes((rig_folder / "identification" / "rbs_estimation_1.csv").read_bytes())
    list_logs(rig_folder, [".private/rbs.csv"])
    message = fault_message(rig_folder)
    assert "'.private/rbs.csv' is a hidden file" in message


def test_a_reversed_encoder_is_read_through_sign(rig_folder):
    reference = data.load(rig_folder).records("estimation")[0]
    path = rig_folder / reference.name
    lines = path.read_text().splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("time_s"))
    flipped = [f"{t},{i},{-float(a):.6f}" for t, i, a in
               (line.split(",") for line in lines[header + 1:])]
    path.write_text("\n".join(lines[:header] + ["time_s,current_cmd_A,encoder"] + flipped)
                    + "\n")
    list_logs(rig_folder, [reference.name])
    edit_rig(rig_folder, "# Logs by role", '[columns.identification]\nmotor_angle_rad = '
                                           '{ column = "encoder", sign = -1 }\n# Logs by role')
    log = data.load(rig_folder).records("estimation")[0]
    np.testing.assert_array_equal(log["motor_angle_rad"], reference["motor_angle_rad"])
    assert log.source("motor_angle_rad").toml() == '{ column = "encoder", unit = "rad", sign = -1 }'


def test_the_fingerprint_covers_rig_toml_and_the_listed_logs_only(rig_folder):
    before = data.load(rig_folder)
    assert before.fingerprint == data.reference_fingerprint()
    (rig_folder / "notes.csv").write_text("not,a,log\n")
    (rig_folder / ".lab-token").write_text("secret\n")
    after = data.load(rig_folder)
    assert after.fingerprint == before.fingerprint  # an unlisted file is not part of it
    assert after.content_digest != before.content_digest  # but the cache key sees it
    assert list(after.file_digests) == ["rig.toml"] + [
        log.name for log in after.identification] + [log.name for log in after.experiments.values()]
    assert after.published_files() == tuple(after.file_digests) + ("README.md",)


def logger_export(path: Path, preamble: tuple[str, ...] = ("Logger XY v2 export\tch=3",),
                  units: str | None = "ms\tmA\tdeg", samples: int = 200) -> Path:
    """A tab-separated export as a logger writes it: preamble lines, a header, a unit row."""
    lines = list(preamble) + ["Zeit [ms]\tStrom [mA]\tWinkel [deg]"]
    lines += [units] if units is not None else []
    lines += [f"{i}\t{100 * (-1) ** i}\t{0.1 * i:.3f}" for i in range(samples)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


LOGGER_MAP = {"identification": {
    "time_s": {"column": "Zeit [ms]", "unit": "ms"},
    "current_cmd_A": {"column": "Strom [mA]", "unit": "mA"},
    "motor_angle_rad": {"column": "Winkel [deg]", "unit": "deg"}}}


def read_export(path: Path, skip_lines: int = 0) -> data.Log:
    settings = data.read_import_settings(
        {"csv": {"delimiter": "\t", "skip_lines": skip_lines}, "columns": LOGGER_MAP}, "rig.toml")
    return data.read_log(path, data.IDENTIFICATION_COLUMNS, 1000.0, name="a",
                         kind="identification", role="estimation", settings=settings)


def test_skip_lines_reads_an_export_with_a_preamble_and_a_unit_row(tmp_path):
    log = read_export(logger_export(tmp_path / "a.csv"), skip_lines=1)
    assert log.samples == 200
    np.testing.assert_allclose(log["time_s"][:3], [0.0, 1e-3, 2e-3])
    np.testing.assert_allclose(log["current_cmd_A"][:2], [0.1, -0.1])
    np.testing.assert_allclose(log["motor_angle_rad"][1], np.radians(0.1))
    assert read_export(logger_export(tmp_path / "b.csv", preamble=(), units=None)).samples == 200


def test_a_preamble_gets_an_error_that_names_the_header_line_and_suggests_skip_lines(tmp_path):
    path = logger_export(tmp_path / "a.csv", preamble=("Logger XY v2 export\tch=3", "Run 7"))
    with pytest.raises(RigDataError) as error:
        read_export(path)
    message = str(error.value)
    assert error.value.line == 1
    assert "the line taken as the header begins 'Logger XY v2 export<TAB>ch=3'" in message
    assert "line 3 has every column rig.toml names" in message
    assert "skip_lines = 2 under [csv]" in message
    # Skipping too little names the next line taken as the header.
    with pytest.raises(RigDataError, match="begins 'Run 7'.*skip_lines = 2"):
        read_export(path, skip_lines=1)


def test_a_unit_row_that_contradicts_the_column_map_is_an_error(tmp_path):
    path = logger_export(tmp_path / "a.csv", preamble=(), units="s\tmA\tdeg")
    with pytest.raises(RigDataError, match="the unit row says 's', rig.toml says unit = \"ms\""):
        read_export(path)
    # Units fes does not know (a logger's own words) are not checked.
    assert read_export(logger_export(tmp_path / "b.csv", preamble=(),
                                     units="[Zeit]\t[Strom]\t[Grad]")).samples == 200


@pytest.mark.parametrize("value", [-1, 1.5, "1", True])
def test_skip_lines_must_be_a_whole_number(value):
    with pytest.raises(RigDataError, match="skip_lines"):
        data.read_import_settings({"csv": {"skip_lines": value}}, "rig.toml")
