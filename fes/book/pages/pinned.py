"""The lesson values the pages compute, for the pins of :mod:`fes.book.lessons`.

``python tools/pin_values.py`` writes them to ``fes/book/lesson_values.json`` on the reference
data, and ``tests/test_pins.py`` compares; the pages' hidden checks compare each with its pin
(:meth:`fes.book.notebook.Checks.pinned`). Kept apart from the registry so that the checks,
which the page modules call, do not import the page modules.
"""

from __future__ import annotations

from fes import pipeline
from fes.folder.data import DataFolder


def lesson_values(rig: DataFolder) -> dict[str, float]:
    """The values of :data:`fes.book.lessons.LESSONS` for a data folder, from the pipeline's stages
    and the page modules.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    dict
        Lesson key to value.
    """
    from fes.design import reconstruction, synthesis

    loops = pipeline.sampled_loops(rig)
    zero = reconstruction.lightly_damped_zero(synthesis.printed_controller())
    return {
        "sampled.held.gain_margin_dB": loops.held.gain_margin_dB,
        "sampled.held.phase_margin_deg": loops.held.phase_margin_deg,
        "sampled.delayed.gain_margin_dB": loops.delayed.gain_margin_dB,
        "sampled.delayed.phase_margin_deg": loops.delayed.phase_margin_deg,
        "sampled.delayed.peak_sensitivity": loops.delayed.peak_sensitivity,
        "sampled.continuous.gain_margin_dB": loops.continuous.gain_margin_dB,
        "reconstruction.zero_real_rad_s": float(zero.real),
        "reconstruction.zero_imag_rad_s": float(zero.imag),
        "reconstruction.stiffness_product_N_m": reconstruction.stiffness_product_N_m(
            zero, pipeline.plants(rig).thesis.inertia_kg_m2),
    } | _page_values(rig)


def _page_values(rig: DataFolder) -> dict[str, float]:
    """The lesson values that chapter 4's and section 4.7's pages compute (fes.book.pages)."""
    from fes.book.pages import ch04_design, ch04_robustness
    from fes.design import synthesis

    designs, chosen = pipeline.designs(rig), rig.design.weights()
    omega = synthesis.analysis_grid()
    nominal = ch04_design.disturbance_study(rig, designs, chosen).nominal
    low_dB, high_dB = ch04_design.tracking_plateau_dB(designs, chosen, omega)
    delay = pipeline.delay_study(rig)
    delays = ch04_robustness.sampled_delays(designs, rig.constants.sample_time_s)
    return {
        "design.disturbance.peak_N_per_A": nominal.peak_N_per_A,
        "design.disturbance.peak_rad_s": nominal.peak_frequency_rad_s,
        "design.disturbance.step_peak_N": nominal.step_peak_N,
        "design.tracking.plateau_low_dB": low_dB,
        "design.tracking.plateau_high_dB": high_dB,
        "design.prefilter.bandwidth_Hz": ch04_design.bandwidths(designs, omega)["ours"].prefilter_Hz,
        "robust.delay.samples_survived": float(delays.survived),
        "robust.delay.parametric_margin_pct": delay.first_order.margin_pct("parametric"),
        "robust.delay.exact_delay_margin_pct": delay.exact.margin_pct("delay"),
        "robust.delay.exact_joint_margin_pct": delay.exact.margin_pct("both"),
    }
