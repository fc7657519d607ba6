"""fes.ident: the output-error fit, its checks, and its diagnostics."""

from __future__ import annotations

import dataclasses
import math
from types import MappingProxyType

import control
import numpy as np
import pytest

from conftest import list_logs
from fes import cli, data, ident, lab, pipeline, rig, signals
from fes.data import Log

SAMPLE_TIME = 1e-3


def make_log(record: rig.Record, role: str = "estimation") -> Log:
    columns = {"time_s": record.time_s, "current_cmd_A": record.current_cmd_A,
               "motor_angle_rad": record.motor_angle_rad}
    return Log(record.file_name, "identification", role, MappingProxyType(columns))


def test_zoh_discretization_matches_scipy():
    numerator, denominator = ident.zoh_process_model(750.0, 0.054, SAMPLE_TIME)
    discrete = control.c2d(control.tf([750.0], [0.054, 1.0, 0.0]), SAMPLE_TIME, method="zoh")
    num, den = (np.ravel(v[0][0]) for v in control.tfdata(discrete))
    np.testing.assert_allclose(numerator[1:], num / den[0], rtol=1e-9)
    np.testing.assert_allclose(denominator, den / den[0], rtol=1e-12)


def test_vaf_and_fit_relation():
    rng = np.random.default_rng(0)
    measured = np.cumsum(rng.standard_normal(5000))
    simulated = measured + rng.standard_normal(5000)
    simulated += np.mean(measured - simulated)
    fit = ident.nrmse_fit_pct(measured, simulated) / 100
    assert ident.vaf_pct(measured, simulated) / 100 == pytest.approx(1 - (1 - fit) ** 2,
                                                                     rel=1e-9)
    # The thesis's 97.3 % VAF is an NRMSE fit near 84 %.
    assert 100 * (1 - math.sqrt(1 - 0.973)) == pytest.approx(83.6, abs=0.1)


def test_exact_model_data_are_recovered_exactly():
    """With the model's own output, noise-free, every variant returns the truth."""
    current = signals.random_binary_sequence(4001, (0.0, 0.1), (-0.5, 0.5), rng=0)
    numerator, denominator = ident.zoh_process_model(600.0, 0.07, SAMPLE_TIME)
    import scipy.signal
    angle = scipy.signal.lfilter(numerator, denominator, current + 0.01) + 1.5
    log = Log("x.csv", "identification", "estimation",
              MappingProxyType({"time_s": np.arange(4001) * SAMPLE_TIME,
                                "current_cmd_A": current, "motor_angle_rad": angle}))
    fit = ident.fit_process_model([log], SAMPLE_TIME, friction=False)
    assert fit.process_gain_rad_per_A_s == pytest.approx(600.0, rel=1e-6)
    assert fit.process_time_constant_s == pytest.approx(0.07, rel=1e-6)
    assert fit.parameters["u0[0]"] == pytest.approx(0.01, rel=1e-5)
    assert fit.parameters["y0[0]"] == pytest.approx(1.5, abs=1e-6)
    assert fit.records[0].vaf_pct == pytest.approx(100.0)


def test_reference_data_recover_the_virtual_rig_truth():
    truth = rig.StageTruth()
    result = pipeline.identification(data.load())
    assert result.process_gain_rad_per_A_s == pytest.approx(truth.process_gain_rad_per_A_s,
                                                            rel=0.01)
    assert result.process_time_constant_s == pytest.approx(truth.process_time_constant_s,
                                                           rel=0.02)
    assert result.friction_torque_Nm == pytest.approx(truth.coulomb_friction_Nm, rel=0.2)
    assert result.damping_N_m_s == pytest.approx(truth.damping_N_m_s, rel=0.01)
    assert result.inertia_kg_m2 == pytest.approx(truth.inertia_kg_m2, rel=0.03)
    assert result.warnings == ()
    assert len(result.validation) == 1 and result.validation[0].fit_pct > 95


def test_the_linear_model_is_biased_by_friction():
    """The thesis's linear model reads Coulomb friction as extra damping: a lower Kp."""
    result = pipeline.identification(data.load())
    assert result.linear.process_gain_rad_per_A_s < 0.97 * result.process_gain_rad_per_A_s


def test_another_rig_is_identified_within_the_same_tolerances(tmp_path):
    """The issue's check: python -m fes rig --out my-rig --seed 7 --kp 600 --tp 0.07."""
    out = tmp_path / "my-rig"
    lab.write_data_folder(out, rig.recipe_with(7, kp=600, tp=0.07), experiments=False)
    result = ident.identify(data.load(out))
    assert result.process_gain_rad_per_A_s == pytest.approx(600.0, rel=0.01)
    assert result.process_time_constant_s == pytest.approx(0.07, rel=0.02)


def test_standard_errors_and_correlation_are_sane():
    fit = pipeline.identification(data.load()).model
    errors = fit.standard_errors
    assert 0 < errors["Kp"] < 0.01 * fit.process_gain_rad_per_A_s
    assert 0 < errors["Tp1"] < 0.01 * fit.process_time_constant_s
    correlation = fit.correlation
    np.testing.assert_allclose(np.diag(correlation), 1.0)
    np.testing.assert_allclose(correlation, correlation.T, atol=1e-12)
    assert -1 <= fit.correlation_of("Kp", "Tp1") <= 1


def test_residual_correlations_of_white_noise_stay_in_the_band():
    rng = np.random.default_rng(1)
    noise, signal = rng.standard_normal(20000), rng.standard_normal(20000)
    band = ident.confidence_band(20000, 0.99)
    lags, r = ident.autocorrelation(noise, 50)
    assert r[0] == pytest.approx(1.0) and np.mean(np.abs(r[1:]) < band) > 0.95
    lags, c = ident.cross_correlation(signal, noise, 50)
    assert lags[0] == -50 and np.mean(np.abs(c) < band) > 0.95
    lags, c = ident.cross_correlation(signal, np.roll(signal, 3), 10)
    assert lags[np.argmax(c)] == 3


def test_welch_estimate_agrees_with_the_model_where_coherent():
    rig_data = data.load()
    result = pipeline.identification(rig_data)
    estimate = ident.welch_frequency_response(rig_data.records("estimation")[0], 1000.0)
    model = ident.discrete_model_response(result.process_gain_rad_per_A_s,
                                          result.process_time_constant_s, SAMPLE_TIME,
                                          estimate.frequency_Hz)
    band = (estimate.frequency_Hz > 2) & (estimate.frequency_Hz < 40)
    assert np.all(estimate.coherence[band] > 0.9)
    ratio = np.abs(estimate.response_rad_per_A[band] / model[band])
    assert np.all(np.abs(ratio - 1) < 0.1)


# --- records that cannot identify --------------------------------------------------------------

def reference_record(index: int = 0) -> rig.Record:
    return rig.identification_record(rig.StageTruth(), rig.Excitation(), 1, index,
                                     "estimation", 1)


def test_too_short():
    record = rig.identification_record(rig.StageTruth(), rig.Excitation(duration_s=1.0), 1, 0,
                                       "estimation", 1)
    with pytest.raises(ident.IdentificationError, match="too short"):
        ident.check_record(make_log(record))


def test_no_excitation():
    record = dataclasses.replace(reference_record(), current_cmd_A=np.full(8001, 0.2))
    with pytest.raises(ident.IdentificationError, match="no excitation"):
        ident.check_record(make_log(record))


def test_clipped_angle():
    record = reference_record()
    clipped = np.minimum(record.motor_angle_rad, np.quantile(record.motor_angle_rad, 0.9))
    with pytest.raises(ident.IdentificationError, match="clipped"):
        ident.check_record(make_log(dataclasses.replace(record, motor_angle_rad=clipped)))


def test_command_beyond_the_driver_limit_is_a_warning():
    record = reference_record()
    command = record.current_cmd_A.copy()
    command[100:110] = 3.5
    warnings = ident.check_record(make_log(dataclasses.replace(record, current_cmd_A=command)),
                                  current_limit_A=3.0)
    assert len(warnings) == 1 and "exceeds the driver's limit of 3 A in 10 samples" in warnings[0]
    assert ident.check_record(make_log(record), current_limit_A=3.0) == []


def test_no_estimation_records(nominal_rig_folder):
    with pytest.raises(ident.IdentificationError, match="no estimation records"):
        ident.identify(data.load(nominal_rig_folder))


def test_cli_prints_estimates_errors_and_both_fit_figures(capsys):
    assert cli.main(["identify"]) == 0
    text = capsys.readouterr().out
    for fragment in ("Kp  =", "Tp1 =", "+-", "VAF %", "fit %", "B =", "J =", "validation"):
        assert fragment in text
    assert cli.main(["identify", "--json"]) == 0
    import json
    parsed = json.loads(capsys.readouterr().out)
    assert parsed["model"]["process_gain_se"] > 0
    assert {"vaf_pct", "fit_pct"} <= set(parsed["validation"][0])


def identify_cli(folder, capsys) -> tuple[int, str, str]:
    """``python -m fes identify --data FOLDER`` in this process: status, stdout, stderr."""
    status = cli.main(["identify", "--data", str(folder)])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_cli_reports_a_record_that_cannot_identify_in_one_line(rig_folder, capsys):
    path = rig_folder / "identification" / "rbs_estimation_1.csv"
    lines = path.read_text().splitlines()
    header_end = next(i for i, line in enumerate(lines) if line.startswith("time_s"))
    body = [line.split(",") for line in lines[header_end + 1:]]
    flat = [",".join([t, "0.2000", a]) for t, _, a in body]
    path.write_text("\n".join(lines[:header_end + 1] + flat) + "\n")
    status, _, error = identify_cli(rig_folder, capsys)
    assert status == 2
    assert len(error.strip().splitlines()) == 1
    assert "rbs_estimation_1.csv" in error and "no excitation" in error


def test_cli_warns_in_the_result(rig_folder, capsys):
    path = rig_folder / "identification" / "rbs_validation_1.csv"
    text = path.read_text().replace("\n0.100,", "\n0.100,3.5000,", 1)
    lines = text.splitlines()
    index = next(i for i, line in enumerate(lines) if line.startswith("0.100,3.5000,"))
    fields = lines[index].split(",")
    lines[index] = ",".join([fields[0], fields[1], fields[-1]])
    path.write_text("\n".join(lines) + "\n")
    status, out, error = identify_cli(rig_folder, capsys)
    assert status == 0, error
    assert "warning:" in out and "driver's limit" in out


def test_a_log_at_another_sample_rate_is_refused(rig_folder, capsys):
    from conftest import write_identification_log
    write_identification_log(rig_folder / "identification" / "slow.csv", samples=3000,
                             sample_time_s=2e-3)
    list_logs(rig_folder, ["identification/slow.csv"])
    status, _, error = identify_cli(rig_folder, capsys)
    assert status == 2 and "sampled at 500 Hz" in error


def test_an_angle_in_degrees_under_the_radian_header_is_flagged(rig_folder):
    """A log in degrees whose header says radians gives a gain 57 times too large; the speed it
    implies is no motor's, and the identification says so."""
    from conftest import list_logs

    name = "identification/rbs_estimation_1.csv"
    path = rig_folder / name
    lines = path.read_text().splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("time_s"))
    converted = [f"{t},{i},{float(a) * 180 / np.pi:.6f}" for t, i, a in
                 (line.split(",") for line in lines[header + 1:])]
    path.write_text("\n".join(lines[:header + 1] + converted) + "\n")
    list_logs(rig_folder, [name])
    rig = data.load(rig_folder)
    found = ident.identify(rig)
    assert any("degrees or encoder counts" in warning for warning in found.warnings)
    assert not any("degrees" in warning for warning in ident.identify(data.load()).warnings)


# --- plausibility before design: what the fit found ----------------------------------------------

def test_a_reversed_encoder_is_refused_with_the_sign_to_set():
    record = reference_record()
    reversed_angle = dataclasses.replace(record, motor_angle_rad=-record.motor_angle_rad)
    with pytest.raises(ident.IdentificationError) as info:
        ident.check_record(make_log(reversed_angle))
    message = str(info.value)
    assert "\n" not in message and record.file_name in message
    assert "the angle decreases for a positive current" in message and "encoder reversed" in message
    assert ('[columns.identification] motor_angle_rad = { column = "motor_angle_rad", '
            'unit = "rad", sign = -1 }') in message


def test_the_gain_of_either_sign_and_its_error():
    record = reference_record()
    gain, error = ident.angle_gain(make_log(record), SAMPLE_TIME)
    assert gain == pytest.approx(750.0, rel=0.1) and 0 < error < 1e-3 * gain
    flipped, _ = ident.angle_gain(make_log(dataclasses.replace(
        record, motor_angle_rad=-record.motor_angle_rad)), SAMPLE_TIME)
    assert flipped == pytest.approx(-gain, rel=1e-9)


def test_an_angle_that_does_not_follow_the_current_is_refused():
    record = reference_record()
    noise = np.round(np.random.default_rng(3).standard_normal(record.time_s.size) * 2e-3, 6)
    with pytest.raises(ident.IdentificationError, match="does not follow the current"):
        ident.check_record(make_log(dataclasses.replace(record, motor_angle_rad=noise)))


def test_a_command_held_over_half_a_record_is_refused():
    """The clipped record of the issue: the command held at its level for half the record."""
    record = reference_record()
    command = record.current_cmd_A.copy()
    command[4000:] = -command[3999]  # the other level, so that the hold starts at 4 s exactly
    with pytest.raises(ident.IdentificationError) as info:
        ident.check_record(make_log(dataclasses.replace(record, current_cmd_A=command)))
    assert "column 'current_cmd_A'" in str(info.value)
    assert (f"the command holds {command[-1]:g} A for 4.001 s from t = 4 s, 50 % of the record"
            in str(info.value))
    assert ident.longest_hold(record.current_cmd_A)[1] < 0.02 * record.time_s.size


def test_an_estimate_on_a_bound_is_refused():
    fit = pipeline.identification(data.load()).model
    ident.check_estimate(fit, "x.csv")  # the reference's is well inside
    for name, value, fragment in (("Kp", 1e-9, "the fit found no gain"),
                                  ("Tp1", 1e-4, "on the lower end"),
                                  ("Tp1", 10.0, "on the upper end"),
                                  ("Kp", math.nan, "not finite")):
        bounded = dataclasses.replace(fit, parameters={**fit.parameters, name: value})
        with pytest.raises(ident.IdentificationError, match=fragment):
            ident.check_estimate(bounded, "x.csv")


def test_records_that_disagree_are_a_warning(tmp_path):
    """Two estimation records of different stages: each fits, the joint fit lies between."""
    slow = rig.identification_record(dataclasses.replace(rig.StageTruth(),
                                                         process_gain_rad_per_A_s=450.0),
                                     rig.Excitation(), 1, 1, "estimation", 2)
    logs = [make_log(reference_record()), make_log(slow)]
    joint = ident.fit_process_model(logs, SAMPLE_TIME)
    singles = [ident.fit_process_model([log], SAMPLE_TIME) for log in logs]
    warnings = ident.disagreement_warnings(joint, singles)
    assert len(warnings) >= 1 and "the records disagree beyond 20 %" in warnings[0]
    assert "rbs_estimation_2.csv: on its own it gives Kp = 450" in warnings[0]
    reference = pipeline.identification(data.load())
    assert ident.disagreement_warnings(reference.model, reference.per_record) == []


def test_the_cli_refuses_a_reversed_encoder_before_any_design(rig_folder, capsys):
    """The issue's case: every identification angle negated. identify, report and export stop
    with one line naming the record and the sign to set; with it set, the thesis's Kp again."""
    for path in sorted((rig_folder / "identification").glob("*.csv")):
        lines = path.read_text().splitlines()
        header = next(i for i, line in enumerate(lines) if line.startswith("time_s"))
        flipped = [f"{t},{i},{-float(a):.6f}" for t, i, a in
                   (line.split(",") for line in lines[header + 1:])]
        path.write_text("\n".join(lines[:header + 1] + flipped) + "\n")
    for command in (["identify"], ["report", "--json"], ["export", "--out",
                                                          str(rig_folder.parent / "bench")]):
        status, out, error = cli.main(command + ["--data", str(rig_folder)]), *capsys.readouterr()
        assert status == 2 and out == "", command
        assert len(error.strip().splitlines()) == 1 and "Traceback" not in error
        assert "rbs_estimation_1.csv" in error and "is the encoder reversed?" in error
        assert "sign = -1" in error
    assert not (rig_folder.parent / "bench").exists()
    rig_toml = rig_folder / "rig.toml"
    rig_toml.write_text(rig_toml.read_text().replace(
        "# Logs by role", "[columns.identification]\nmotor_angle_rad = "
                          '{ column = "motor_angle_rad", sign = -1 }\n\n# Logs by role'))
    found = ident.identify(data.load(rig_folder))
    reference = pipeline.identification(data.load())
    assert found.process_gain_rad_per_A_s == reference.process_gain_rad_per_A_s
    assert found.warnings == ()


def test_vaf_as_fit_inverts_vaf_of_a_fit():
    assert ident.vaf_as_fit_pct(75.0) == pytest.approx(50.0)
    assert isinstance(ident.vaf_as_fit_pct(75.0), float)
    np.testing.assert_allclose(ident.vaf_as_fit_pct(np.array([0.0, 99.0, 100.0])),
                               [0.0, 90.0, 100.0])
    # The thesis's 97.3 % VAF is an NRMSE fit near 84 %.
    assert ident.vaf_as_fit_pct(97.3) == pytest.approx(83.6, abs=0.1)
    fit = np.array([10.0, 50.0, 84.0])
    np.testing.assert_allclose(ident.vaf_as_fit_pct(100 * (1 - (1 - fit / 100) ** 2)), fit)


def test_output_error_cost_grid_is_least_at_the_fit_of_its_record():
    reference = data.load()
    linear = pipeline.identification(reference).linear
    record = reference.records("estimation")[0]
    grid = ident.output_error_cost_grid(record, linear, reference.constants.sample_time_s)
    points = ident.COST_GRID_POINTS
    assert grid.cost_rad2.shape == (points, points)
    assert grid.fit_gain_rad_per_A_s == linear.process_gain_rad_per_A_s
    assert grid.fit_time_constant_s == linear.process_time_constant_s
    np.testing.assert_allclose(grid.gains_rad_per_A_s[[0, -1]],
                               np.array(ident.COST_GAIN_SPAN) * linear.process_gain_rad_per_A_s)
    np.testing.assert_allclose(grid.time_constants_s[[0, -1]],
                               np.array(ident.COST_TIME_CONSTANT_SPAN)
                               * linear.process_time_constant_s)
    centre = points // 2
    assert grid.gains_rad_per_A_s[centre] == linear.process_gain_rad_per_A_s
    # At the fit the cost is the fitted record's squared residual, and the grid's least.
    residual = linear.records[0].residual_rad
    assert grid.cost_rad2[centre, centre] == pytest.approx(np.sum(residual ** 2), rel=1e-9)
    assert np.argmin(grid.cost_rad2) == centre * points + centre
    assert grid.best_gain_rad_per_A_s == linear.process_gain_rad_per_A_s
    assert np.all(grid.cost_rad2 > 0)
    other = reference.records("estimation")[1]
    shifted = ident.output_error_cost_grid(other, linear, reference.constants.sample_time_s)
    assert shifted.cost_rad2[centre, centre] > grid.cost_rad2[centre, centre]
