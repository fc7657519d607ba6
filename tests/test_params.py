"""fes.params: the rig schema and the plant parameters."""

from __future__ import annotations

import math

import pytest

from fes import data, params


def test_every_schema_key_is_in_the_reference_rig_file():
    """The reference rig states every constant with its source."""
    constants = data.load().constants
    for spec in params.RIG_KEYS:
        assert getattr(constants, spec.field) is not None, spec.where
        assert constants.sources.get(spec.field), f"{spec.where} has no source"


def test_keys_carry_their_unit_and_map_to_distinct_fields():
    fields = [spec.field for spec in params.RIG_KEYS]
    assert len(fields) == len(set(fields))
    units = ("_Hz", "_A", "_mm", "_s", "_rpm", "_N2", "_pct", "_mm_per_s", "_A_s")
    for spec in params.RIG_KEYS:
        assert spec.key.endswith(units), spec.key


def test_constants_are_converted_to_si():
    c = data.load().constants
    assert c.force_lead_m == pytest.approx(5e-3)
    assert c.spring_constant_N_per_m == pytest.approx(3.2245e5)
    assert data.load().design.position_speed_limit_rad_per_s.value == pytest.approx(
        1000 * 2 * math.pi / 60)
    assert c.uncertainty_damping == pytest.approx(0.15)
    assert c.sample_time_s == pytest.approx(1e-3)


def test_inertia_and_damping_invert_eq_3_22():
    inertia, damping = params.inertia_and_damping(1.1, 750.0, 0.054)
    assert damping == pytest.approx(1.1 / 750.0, rel=1e-15)
    assert inertia == pytest.approx(0.054 * 1.1 / 750.0, rel=1e-15)
    p = params.ForcePlantParameters(1.1, inertia, damping, 3.2e5, 5e-3)
    assert p.process_gain_rad_per_A_s == pytest.approx(750.0)
    assert p.process_time_constant_s == pytest.approx(0.054)


@pytest.mark.parametrize("gain, time_constant", [(0.0, 0.054), (750.0, 0.0), (-1.0, 0.1)])
def test_inertia_and_damping_reject_non_physical_models(gain, time_constant):
    with pytest.raises(ValueError):
        params.inertia_and_damping(1.1, gain, time_constant)


def test_derived_plant_quantities():
    p = params.ForcePlantParameters(1.1, 7.92e-5, 1.4667e-3, 3.2e5, 5e-3)
    stiffness = 3.2e5 * (5e-3 / (2 * math.pi)) ** 2
    assert p.torsional_stiffness_N_m_per_rad == pytest.approx(stiffness)
    assert p.natural_frequency_rad_s == pytest.approx(math.sqrt(stiffness / 7.92e-5))
    assert p.damping_ratio == pytest.approx(1.4667e-3 / (2 * 7.92e-5 * p.natural_frequency_rad_s))
    assert p.dc_gain_N_per_A == pytest.approx(1.1 * 2 * math.pi / 5e-3)


def test_key_spec_range():
    spec = params.RIG_KEYS[0]
    assert spec.admits(1000.0) and not spec.admits(0.0) and not spec.admits(2e6)
    zero_ok = next(s for s in params.RIG_KEYS if s.zero_allowed)
    assert zero_ok.admits(0.0) and not zero_ok.admits(-1.0)


def test_describe_constants_lists_every_key_in_file_units():
    rows = params.describe_constants(data.load().constants)
    assert [row["key"] for row in rows] == [spec.where for spec in params.RIG_KEYS]
    lead = next(row for row in rows if row["key"] == "[force_part] lead_mm")
    assert lead["value"] == pytest.approx(5.0)
