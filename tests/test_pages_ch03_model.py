"""The page module of book/ch03_model.ipynb on the reference data: what each function returns,
and that each check reports a failure when fed a wrong input."""

from __future__ import annotations

import dataclasses

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from fes import pipeline  # noqa: E402
from fes.book.notebook import Checks  # noqa: E402
from fes.book.pages import ch03_model as page  # noqa: E402
from fes.modelling import model  # noqa: E402


@pytest.fixture(scope="module")
def p(rig):
    return pipeline.plants(rig).ours


@pytest.fixture(scope="module")
def forms(p):
    return page.plant_forms(p)


@pytest.fixture(scope="module")
def resonance(p, forms):
    return page.plant_modes(p, forms.state_space)


@pytest.fixture(scope="module")
def ledger(rig):
    return pipeline.ledger(rig, ("model",))


def figure_texts(figure) -> set[str]:
    """Every title, axis label and legend entry of a figure."""
    texts = set()
    for axis in figure.axes:
        texts |= {axis.get_title(), axis.get_xlabel(), axis.get_ylabel()}
        legend = axis.get_legend()
        if legend is not None:
            texts |= {text.get_text() for text in legend.get_texts()}
    return texts - {""}


def test_screw_kinematics_holds_the_force_with_the_torque_constant(p):
    kinematics = page.screw_kinematics(p)
    torque_Nm = page.HOLD_FORCE_N * p.transmission_m_per_rad
    assert kinematics.current_for_hold_force_A == pytest.approx(torque_Nm
                                                                / p.torque_constant_Nm_per_A)
    assert list(kinematics.table["unit"]) == ["mm", "um/rad", "N m", "A", "kg m^2", "kg m^2"]
    assert kinematics.table.loc["total inertia J (model in use)", "value"] == p.inertia_kg_m2
    reflected = kinematics.table.loc[f"reflected inertia of {page.ONE_KG:g} kg", "value"]
    assert kinematics.reflected_share_pct == pytest.approx(100 * reflected / p.inertia_kg_m2)
    assert set(kinematics.glued) == {"current_1000N", "reflected_share_pct"}


def test_parameter_and_state_space_tables(p):
    parameters = page.parameters_table(p)
    assert list(parameters.index) == ["kt", "J", "B", "k", "l"]
    assert parameters.loc["B", "value"] == p.damping_N_m_s
    matrices = page.state_space_table(p)
    assert matrices.shape == (2, 3)
    assert matrices.loc["dx1/dt", "x2 = dF/dt"] == 1.0
    assert matrices.loc["dx2/dt", "x2 = dF/dt"] == pytest.approx(-p.damping_N_m_s
                                                                 / p.inertia_kg_m2)


def test_plant_forms_agree(forms):
    assert 0 <= forms.tf_vs_ss_gap < page.FORMS_AGREE


def test_plant_modes_glue_the_modes(p, resonance):
    modes = resonance.modes
    assert resonance.glued["f_n"] == modes.natural_frequency_Hz
    assert resonance.glued["pole_im"] == modes.poles_rad_s[0].imag > 0
    assert resonance.resonance_peak_dB > 0  # an underdamped pair peaks above its static gain
    assert resonance.table.loc["damping ratio", "value"] == p.damping_ratio


def test_resonance_words_are_phrases(rig, resonance):
    words = page.resonance_words(resonance.modes, rig.requirements.bandwidth.bound)
    assert set(words) == {"resonance_band", "peak_band", "damping_words"}
    assert all(isinstance(text, str) and text for text in words.values())


def test_open_loop_step_settles_on_the_static_gain(forms, resonance):
    step = page.open_loop_step(forms.state_space, resonance.modes)
    assert step.time_s.shape == step.force_N.shape
    assert step.force_N[-1] == pytest.approx(resonance.modes.dc_gain_N_per_A, rel=0.05)
    assert step.overshoot_pct > 0


def test_stiffness_tradeoff_matches_the_rigs_spring(p, resonance):
    """The page's trade-off at the rig's spring (the function: tests/test_model.py)."""
    tradeoff = model.stiffness_tradeoff(p, page.SPRING_CONSTANTS_N_PER_M)
    rig_spring = np.argmin(np.abs(page.SPRING_CONSTANTS_N_PER_M - p.spring_constant_N_per_m))
    ratio = page.SPRING_CONSTANTS_N_PER_M[rig_spring] / p.spring_constant_N_per_m
    assert tradeoff.natural_frequency_Hz[rig_spring] == pytest.approx(
        resonance.modes.natural_frequency_Hz * np.sqrt(ratio), rel=1e-9)
    assert tradeoff.damping_ratio[rig_spring] == pytest.approx(
        resonance.modes.damping_ratio / np.sqrt(ratio), rel=1e-9)


def test_figures_have_titles_labels_and_legends(rig, p, forms, resonance):
    modes = resonance.modes
    figures = {
        "Reflected inertia grows with the square of the lead": page.reflected_inertia_figure(p),
        "Poles of the force plant": page.poles_figure(modes),
        "Force plant, current to force": page.plant_bode_figure(forms.state_space, modes),
        "Open-loop step of 1 A": page.step_figure(page.open_loop_step(forms.state_space,
                                                                       modes)),
        "A stiffer spring: faster, and less damped": page.stiffness_figure(p, modes),
        "Motor-side plants, current to angle": page.motor_plants_figure(p, rig.constants),
    }
    for title, figure in figures.items():
        texts = figure_texts(figure)
        assert title in texts
        assert any("(" in text for text in texts)  # a label with its unit
    assert "natural frequency" in figure_texts(figures["Force plant, current to force"])
    matplotlib.pyplot.close("all")


def test_eq_3_26_table(ledger):
    table = page.eq_3_26_table(ledger)
    assert list(table["id"]) == list(page.EQ_3_26_CLAIMS)
    assert list(table.columns) == ["id", "where", "quantity", "unit", "thesis", "ours", "status"]


def test_check_model_holds_and_fails(forms, resonance, ledger):
    check = Checks("test")
    page.check_model(check, forms, resonance.modes, ledger)
    assert check.failures == []
    wrong = Checks("test")
    page.check_model(wrong, dataclasses.replace(forms, tf_vs_ss_gap=1.0),
                     dataclasses.replace(resonance.modes, damping_ratio=1.5), ledger)
    assert len(wrong.failures) == 2
    assert "same response" in wrong.failures[0]


def test_check_poles_by_hand_holds_and_fails(p):
    poles = np.roots([p.inertia_kg_m2, p.damping_N_m_s, p.torsional_stiffness_N_m_per_rad])
    check = Checks("test")
    page.check_poles_by_hand(check, poles, p)
    assert check.failures == []
    page.check_poles_by_hand(check, 2 * poles, p)
    page.check_poles_by_hand(check, poles[:1], p)
    assert len(check.failures) == 2


def test_glue_all_is_the_notebook_helpers():
    from fes.book import notebook

    assert page.glue_all is notebook.glue_all
