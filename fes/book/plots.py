"""One figure style for the whole book: Bode, Nyquist, pole maps and time plots.

Every function takes arrays that were computed elsewhere (:mod:`fes.freq`, :mod:`fes.model`) and
only draws them, so that a figure can be regenerated from saved numbers and no computation hides
in plotting code. Every axis carries a label with its unit, every figure a title, a legend and a
grid.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import ArrayLike

from fes.lti.freq import magnitude_dB, phase_deg

STYLE = {
    "figure.figsize": (7.0, 4.2),
    "figure.dpi": 110,
    "savefig.dpi": 150,
    "figure.constrained_layout.use": True,
    "axes.grid": True,
    "axes.grid.which": "both",
    "grid.alpha": 0.35,
    "grid.linewidth": 0.6,
    "axes.titlesize": 11,
    "axes.titleweight": "bold",
    "axes.labelsize": 10,
    "legend.fontsize": 9,
    "legend.framealpha": 0.9,
    "lines.linewidth": 1.6,
    "axes.prop_cycle": mpl.cycler(color=["#1f4e79", "#c0504d", "#4f8a3c", "#8064a2",
                                         "#f79646", "#4bacc6", "#7f7f7f"]),
}
"""matplotlib settings shared by every figure of the book."""

HZ_PER_RAD_S = 1.0 / (2.0 * np.pi)


def use_book_style() -> None:
    """Apply :data:`STYLE` to matplotlib (the notebooks call this once).

    In a notebook it also stops two renderings of every figure that nobody sees: the inline
    backend's crop to the drawn extent (constrained layout already fits every label inside the
    figure), and pyplot's own redraw of every stale figure after each cell
    (:func:`matplotlib.pyplot.uninstall_repl_displayhook`), which renders into a canvas the inline
    backend then renders again to make its PNG. Measured on chapter 4's page: three draws per
    figure before, two after.
    """
    mpl.rcParams.update(STYLE)
    try:
        from IPython import get_ipython
    except ImportError:  # pragma: no cover - IPython comes with the notebook stack
        return
    shell = get_ipython()
    if shell is not None and "IPKernelApp" in getattr(shell, "config", {}):
        shell.run_line_magic("config", "InlineBackend.print_figure_kwargs = {'bbox_inches': None}")
        backend = mpl.get_backend()
        if "inline" in backend:
            plt.switch_backend(backend)  # load it now: loading it later would install the hook again
            plt.uninstall_repl_displayhook()


def _frequency_axis(omega_rad_s: ArrayLike, unit: str) -> tuple[np.ndarray, str]:
    omega = np.asarray(omega_rad_s, dtype=float)
    if unit == "Hz":
        return omega * HZ_PER_RAD_S, "Frequency (Hz)"
    if unit == "rad/s":
        return omega, "Frequency (rad/s)"
    raise ValueError("unit must be 'rad/s' or 'Hz'")


def bode(omega_rad_s: ArrayLike, responses: Mapping[str, ArrayLike], *, title: str,
         magnitude_unit: str = "", frequency_unit: str = "rad/s",
         styles: Mapping[str, dict] | None = None, phase: bool = True):
    """A Bode plot of one or more complex frequency responses on the same grid.

    Parameters
    ----------
    omega_rad_s
        The grid in rad/s.
    responses
        Legend label to complex response G(j omega).
    title
        The figure title.
    magnitude_unit
        The unit of |G|, shown as ``Magnitude (dB re 1 N/A)``; empty for a ratio.
    frequency_unit
        ``"rad/s"`` or ``"Hz"`` for the horizontal axis.
    styles
        Optional matplotlib keyword arguments per label.
    phase
        Draw the phase panel below the magnitude.

    Returns
    -------
    figure, axes
        ``axes`` is ``(magnitude, phase)`` or ``(magnitude,)``.
    """
    frequency, frequency_label = _frequency_axis(omega_rad_s, frequency_unit)
    rows = 2 if phase else 1
    figure, axes = plt.subplots(rows, 1, sharex=True, squeeze=False,
                                figsize=(7.0, 5.4 if phase else 3.6))
    axes = tuple(axes[:, 0])
    styles = styles or {}
    for label, response in responses.items():
        style = styles.get(label, {})
        axes[0].semilogx(frequency, magnitude_dB(response), label=label, **style)
        if phase:
            axes[1].semilogx(frequency, phase_deg(response), label=label, **style)
    unit = f" re 1 {magnitude_unit}" if magnitude_unit else ""
    axes[0].set_ylabel(f"Magnitude (dB{unit})")
    axes[0].set_title(title)
    axes[0].legend(loc="best")
    if phase:
        axes[1].set_ylabel("Phase (deg)")
    axes[-1].set_xlabel(frequency_label)
    return figure, axes


def magnitude(omega_rad_s: ArrayLike, magnitudes: Mapping[str, ArrayLike], *, title: str,
              ylabel: str, frequency_unit: str = "rad/s", db: bool = True,
              styles: Mapping[str, dict] | None = None):
    """Magnitudes (singular values, |G|, bounds) against frequency on one axis.

    ``magnitudes`` holds real, non-negative arrays; with ``db`` they are drawn in dB.

    Parameters
    ----------
    omega_rad_s : ArrayLike
        The grid in rad/s.
    magnitudes : Mapping[str, ArrayLike]
        Legend label to real, non-negative magnitudes on the grid.
    title : str
        The figure title.
    ylabel : str
        The vertical axis's label, with its unit.
    frequency_unit : str, optional
        ``"rad/s"`` or ``"Hz"`` for the horizontal axis.
    db : bool, optional
        Draw 20 log10 of the magnitudes (dB) instead of the magnitudes.
    styles : Mapping[str, dict] or None, optional
        Optional matplotlib keyword arguments per label.

    Returns
    -------
    figure, axis
        The matplotlib figure and its one axis.
    """
    frequency, frequency_label = _frequency_axis(omega_rad_s, frequency_unit)
    figure, axis = plt.subplots()
    styles = styles or {}
    for label, values in magnitudes.items():
        values = np.asarray(values, dtype=float)
        y = 20.0 * np.log10(values) if db else values
        axis.semilogx(frequency, y, label=label, **styles.get(label, {}))
    axis.set_xlabel(frequency_label)
    axis.set_ylabel(ylabel)
    axis.set_title(title)
    axis.legend(loc="best")
    return figure, axis


def nyquist(responses: Mapping[str, ArrayLike], *, title: str, limits: float | None = 2.5,
            unit_circle: bool = True, styles: Mapping[str, dict] | None = None):
    """A Nyquist plot of loop responses L(j omega), with the critical point -1.

    The mirror image for negative frequencies is drawn dashed in the same colour.

    Parameters
    ----------
    responses : Mapping[str, ArrayLike]
        Legend label to complex loop response L(j omega) over positive frequencies.
    title : str
        The figure title.
    limits : float or None, optional
        Both axes span ``-limits`` to ``limits``; None leaves them to matplotlib.
    unit_circle : bool, optional
        Draw the unit circle.
    styles : Mapping[str, dict] or None, optional
        Optional matplotlib keyword arguments per label.

    Returns
    -------
    figure, axis
        The matplotlib figure and its one axis (equal aspect).
    """
    figure, axis = plt.subplots(figsize=(5.6, 5.2))
    styles = styles or {}
    for label, response in responses.items():
        response = np.asarray(response)
        (line,) = axis.plot(response.real, response.imag, label=label,
                            **styles.get(label, {}))
        axis.plot(response.real, -response.imag, linestyle="--", color=line.get_color(),
                  linewidth=0.8)
    if unit_circle:
        angle = np.linspace(0.0, 2.0 * np.pi, 361)
        axis.plot(np.cos(angle), np.sin(angle), color="0.5", linewidth=0.8,
                  label="unit circle")
    axis.plot([-1.0], [0.0], marker="+", markersize=12, markeredgewidth=2, color="k",
              linestyle="none", label="critical point -1")
    if limits is not None:
        axis.set_xlim(-limits, limits)
        axis.set_ylim(-limits, limits)
    axis.set_aspect("equal", adjustable="box")
    axis.set_xlabel("Real part")
    axis.set_ylabel("Imaginary part")
    axis.set_title(title)
    axis.legend(loc="best")
    return figure, axis


def pole_zero(poles: Mapping[str, Sequence[complex]], *, title: str,
              zeros: Mapping[str, Sequence[complex]] | None = None):
    """Poles (crosses) and zeros (circles) in the complex plane, in rad/s.

    Parameters
    ----------
    poles : Mapping[str, Sequence[complex]]
        Legend label to poles (rad/s).
    title : str
        The figure title.
    zeros : Mapping[str, Sequence[complex]] or None, optional
        Legend label to zeros (rad/s); None for none.

    Returns
    -------
    figure, axis
        The matplotlib figure and its one axis.
    """
    figure, axis = plt.subplots(figsize=(5.6, 4.4))
    for label, values in poles.items():
        values = np.asarray(values, dtype=complex)
        axis.plot(values.real, values.imag, "x", markersize=9, markeredgewidth=2,
                  label=f"poles: {label}")
    for label, values in (zeros or {}).items():
        values = np.asarray(values, dtype=complex)
        axis.plot(values.real, values.imag, "o", markersize=8, fillstyle="none",
                  markeredgewidth=1.5, label=f"zeros: {label}")
    axis.axhline(0.0, color="0.3", linewidth=0.8)
    axis.axvline(0.0, color="0.3", linewidth=0.8)
    axis.set_xlabel("Real part (rad/s)")
    axis.set_ylabel("Imaginary part (rad/s)")
    axis.set_title(title)
    axis.legend(loc="best")
    return figure, axis


def time_plot(time_s: ArrayLike, series: Mapping[str, ArrayLike], *, title: str, ylabel: str,
              styles: Mapping[str, dict] | None = None, time_unit: str = "s"):
    """Signals against time on one axis. ``time_unit`` is ``"s"`` or ``"ms"``.

    Parameters
    ----------
    time_s : ArrayLike
        The time base in s.
    series : Mapping[str, ArrayLike]
        Legend label to signal on the time base.
    title : str
        The figure title.
    ylabel : str
        The vertical axis's label, with its unit.
    styles : Mapping[str, dict] or None, optional
        Optional matplotlib keyword arguments per label.
    time_unit : str, optional
        ``"s"`` or ``"ms"`` for the horizontal axis.

    Returns
    -------
    figure, axis
        The matplotlib figure and its one axis.

    Raises
    ------
    ValueError
        If ``time_unit`` is neither ``"s"`` nor ``"ms"``.
    """
    time = np.asarray(time_s, dtype=float)
    if time_unit == "ms":
        time = 1e3 * time
    elif time_unit != "s":
        raise ValueError("time_unit must be 's' or 'ms'")
    figure, axis = plt.subplots()
    styles = styles or {}
    for label, values in series.items():
        axis.plot(time, np.asarray(values, dtype=float), label=label, **styles.get(label, {}))
    axis.set_xlabel(f"Time ({time_unit})")
    axis.set_ylabel(ylabel)
    axis.set_title(title)
    axis.legend(loc="best")
    return figure, axis


def force_error_axis(axis, threshold_N: float, *, title: str) -> None:
    """Finish an axis of force error after a position move: the recovery band of
    +-``threshold_N`` shaded, its label, title and legend (chapter 5's disturbance figures).

    Parameters
    ----------
    axis : matplotlib.axes.Axes
        The axis, its force-error curves drawn.
    threshold_N : float
        The half-width of the recovery band, N (:data:`fes.sim.scenarios.RECOVERY_THRESHOLD_N`).
    title : str
        The axis's title.
    """
    axis.axhspan(-threshold_N, threshold_N, color="C2", alpha=0.15,
                 label=f"{threshold_N:g} N band")
    axis.set_ylabel("Force error (N)")
    axis.set_title(title)
    axis.legend(fontsize=8)


def rig_schematic(*, title: str = "The test rig (after thesis Figure 3.2)"):
    """A schematic of the rig: the force part on the left, the position part on the right.

    Drawn from the description of section 3.1.3; no dimensions are to scale.

    Parameters
    ----------
    title : str, optional
        The figure title.

    Returns
    -------
    figure, axis
        The matplotlib figure and its one axis (axes hidden).
    """
    from matplotlib.patches import FancyBboxPatch

    figure, axis = plt.subplots(figsize=(9.0, 3.0))
    blocks = [
        (0.0, 1.6, "BLDC\nmotor 2", "#c9d9ea"), (1.9, 1.6, "ball-screw\nmodule", "#e4e4e4"),
        (3.8, 1.0, "carriage 2", "#f2dcdb"), (6.0, 1.0, "carriage 1\n(rails)", "#f2dcdb"),
        (7.45, 0.9, "load\ncells", "#ebf1de"), (8.85, 1.4, "nut of the\ntested screw", "#fde9d9"),
        (10.75, 1.5, "chuck and\ncouplings", "#e4e4e4"), (12.75, 1.6, "BLDC\nmotor 1", "#c9d9ea"),
    ]
    for x, width, label, colour in blocks:
        axis.add_patch(FancyBboxPatch((x, 0.0), width, 1.0, boxstyle="round,pad=0.05",
                                      facecolor=colour, edgecolor="0.2"))
        axis.text(x + width / 2, 0.5, label, ha="center", va="center", fontsize=8)
    links = [(1.6, 1.9), (3.5, 3.8), (7.0, 7.45), (8.35, 8.85), (10.25, 10.75), (12.25, 12.75)]
    for start, end in links:
        axis.plot([start + 0.05, end - 0.05], [0.5, 0.5], color="0.2", linewidth=2)
    zigzag_x = np.linspace(4.85, 5.95, 13)
    zigzag_y = 0.5 + 0.22 * np.array([0, 1, -1] * 4 + [0])[: zigzag_x.size]
    axis.plot(zigzag_x, zigzag_y, color="#c0504d", linewidth=2, label="spring k")
    for x, label in ((4.3, "x_f"), (9.55, "x_p")):
        axis.annotate(label, xy=(x + 0.6, 1.15), xytext=(x, 1.15), fontsize=9, va="center",
                      arrowprops={"arrowstyle": "->", "color": "0.2"})
    axis.text(0.05, 1.55, "force excitation part: current -> torque -> nut travel x_f",
              fontsize=8, color="#1f4e79")
    axis.text(8.85, 1.55, "position control part: moves the tested screw, x_p", fontsize=8,
              color="#4f8a3c")
    axis.text(5.4, -0.35, "F = k (x_f - x_p)", ha="center", fontsize=9, color="#c0504d")
    axis.set_xlim(-0.3, 14.6)
    axis.set_ylim(-0.6, 1.8)
    axis.set_axis_off()
    axis.set_title(title)
    axis.legend(loc="lower right", frameon=False)
    return figure, axis


EXPLORATION_LIMITS = {"omega_rad_s": (1e-1, 1e5), "magnitude": (1e-4, 1e2),
                      "gain_dB": (-80.0, 80.0), "phase_deg": (-360.0, 90.0),
                      "mu_omega_rad_s": (1e-1, 1e4), "mu": (1e-3, 3.0)}
"""Fixed axes of the exploration figure: a slider moves the curves, never the axes."""


@dataclass
class ExplorationView:
    """The exploration figure and the artists an update redraws (:func:`exploration`).

    Not frozen: a live view keeps the bitmap of its axes, taken once they are drawn.
    """

    figure: "mpl.figure.Figure"
    lines: dict
    """Curve name (``S``, ``T``, ``KS``, ``W1``-``W3``, ``L``, ``phase``, ``mu_upper``,
    ``mu_lower``) to its line."""
    texts: dict
    """``maps``, ``gain``, ``mu`` (the panels' titles) and ``figure`` (the suptitle)."""
    axes: tuple
    """The maps, gain, phase and mu axes."""
    background: object = None
    """A live view's bitmap of everything but the curves and titles; None when not live."""


def exploration_view(*, live: bool = False) -> ExplorationView:
    """The empty three-panel figure of :func:`exploration`: axes, limits, legends and labels.

    Parameters
    ----------
    live : bool, optional
        Draw it on its own Agg canvas, outside pyplot, and keep its axes as a bitmap, so that an
        update redraws only the curves and titles (blitting).

    Returns
    -------
    ExplorationView
        The figure and its (still empty) curves and titles.
    """
    limits = EXPLORATION_LIMITS
    # A fixed layout: the book's constrained layout would be recomputed on every redraw.
    if live:
        # Outside pyplot, on its own Agg canvas: the panel shows it as an image, and the
        # notebook's inline backend neither displays nor owns it.
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        figure = Figure(figsize=(12.0, 3.9), layout="none")
        FigureCanvasAgg(figure)
        axes = figure.subplots(1, 3)
    else:
        figure, axes = plt.subplots(1, 3, figsize=(12.0, 3.9), layout="none")
    figure.subplots_adjust(left=0.055, right=0.945, bottom=0.14, top=0.8, wspace=0.62)
    lines = {}
    maps, gain, mu = axes
    for key, label, colour, style in (
            ("S", "|S|", "#1f4e79", "-"), ("T", "|T|", "#c0504d", "-"),
            ("KS", "|KS| (A/N)", "#4f8a3c", "-"), ("W1", "gamma/|W1|", "#1f4e79", ":"),
            ("W3", "gamma/|W3|", "#c0504d", ":"), ("W2", "gamma/|W2|", "#4f8a3c", ":")):
        lines[key], = maps.plot([], [], style, color=colour, label=label, lw=1.3)
    maps.set(xscale="log", yscale="log", xlim=limits["omega_rad_s"],
             ylim=limits["magnitude"], xlabel="Frequency (rad/s)", ylabel="Magnitude")
    maps.legend(loc="lower left", fontsize=7, ncol=2)
    lines["L"], = gain.plot([], [], color="#1f4e79", label="|L| (dB)")
    gain.axhline(0.0, color="k", lw=0.6)
    gain.set(xscale="log", xlim=limits["omega_rad_s"], ylim=limits["gain_dB"],
             xlabel="Frequency (rad/s)", ylabel="|L| (dB)")
    phase = gain.twinx()
    lines["phase"], = phase.plot([], [], color="#c0504d", lw=1.0, label="phase of L (deg)")
    # The phase axis is shifted so that -180 deg sits on the 0 dB line: one horizontal line
    # marks both crossings, and no dashed line floats at an unrelated gain.
    low_dB, high_dB = limits["gain_dB"]
    span_deg = limits["phase_deg"][1] - limits["phase_deg"][0]
    bottom_deg = -180.0 - span_deg * (0.0 - low_dB) / (high_dB - low_dB)
    phase.set(ylim=(bottom_deg, bottom_deg + span_deg),
              ylabel="Phase of L (deg; -180 on the 0 dB line)")
    phase.tick_params(axis="y", colors="#c0504d")
    phase.yaxis.label.set_color("#c0504d")
    phase.grid(False)
    gain.legend(handles=[lines["L"], lines["phase"]], loc="lower left", fontsize=7)
    lines["mu_upper"], = mu.plot([], [], color="#8064a2", label="complex upper bound")
    lines["mu_lower"], = mu.plot([], [], color="#f79646", label="real lower bound")
    mu.axhline(1.0, color="k", lw=0.6, ls="--")
    mu.set(xscale="log", yscale="log", xlim=limits["mu_omega_rad_s"], ylim=limits["mu"],
           xlabel="Frequency (rad/s)", ylabel="mu (robust stability)")
    mu.legend(loc="upper left", fontsize=7)
    texts = {"maps": maps.set_title("Closed-loop maps and weight bounds"),
             "gain": gain.set_title(" "), "mu": mu.set_title(" "),
             "figure": figure.suptitle(" ", fontsize=10)}
    for axis in (maps, gain, phase, mu):
        # Major ticks only: the minor ones of log axes cost most of a redraw.
        axis.minorticks_off()
    view = ExplorationView(figure, lines, texts, (maps, gain, phase, mu))
    if live:
        for artist in (*lines.values(), texts["gain"], texts["mu"], texts["figure"]):
            artist.set_animated(True)
        figure.canvas.draw()
        view.background = figure.canvas.copy_from_bbox(figure.bbox)
    return view


def show_exploration(view: ExplorationView, result) -> None:
    """Put one result's curves and titles into the view; a live view is blitted at once.

    Parameters
    ----------
    view : ExplorationView
        The view (:func:`exploration_view`).
    result : fes.design.explore.Exploration
        The result of :func:`fes.design.explore.explore` to show.
    """
    lines, texts, t = view.lines, view.texts, result.tuning
    if not result.feasible:
        for line in lines.values():
            line.set_data([], [])
        texts["gain"].set_text(" ")
        texts["mu"].set_text(" ")
        texts["figure"].set_text(f"gamma = {t.gamma:.3g} is below the optimum for these "
                                 "weights: no controller")
        texts["figure"].set_color("#c0504d")
    else:
        omega = result.omega_rad_s
        for key, values in (("S", result.sensitivity), ("T", result.complementary),
                            ("KS", result.control_sensitivity)):
            lines[key].set_data(omega, np.abs(values))
        for key in ("W1", "W2", "W3"):
            lines[key].set_data(omega, result.bounds[key])
        lines["L"].set_data(omega, magnitude_dB(result.loop_gain))
        lines["phase"].set_data(omega, phase_deg(result.loop_gain))
        lines["mu_upper"].set_data(result.mu_omega_rad_s, result.mu_upper_complex)
        lines["mu_lower"].set_data(result.mu_omega_rad_s, np.maximum(result.mu_lower_real, 1e-6))
        m = result.margins
        texts["gain"].set_text(f"Loop gain: GM {m.gain_margin_dB:.1f} dB, "
                               f"PM {m.phase_margin_deg:.1f} deg")
        low, high = result.rs_margin_bracket_pct
        texts["mu"].set_text(f"Robust stability: {low:.0f} % to {high:.0f} %")
        texts["figure"].set_text(
            f"W1 x {t.w1_gain:.2g}, W2 x {t.w2_gain:.2g}, W3 x {t.w3_gain:.2g}, "
            f"gamma = {t.gamma:.3g}: omega_B {result.sensitivity_bandwidth_Hz:.1f} Hz, "
            f"{'stable' if result.stable else 'UNSTABLE'} closed loop")
        texts["figure"].set_color("k")
    if view.background is not None:
        canvas = view.figure.canvas
        canvas.restore_region(view.background)
        maps, gain, phase, mu = view.axes
        for axis, keys in ((maps, ("S", "T", "KS", "W1", "W2", "W3")), (gain, ("L",)),
                           (phase, ("phase",)), (mu, ("mu_upper", "mu_lower"))):
            for key in keys:
                axis.draw_artist(lines[key])
        for key in ("gain", "mu", "figure"):
            view.figure.draw_artist(texts[key])


def exploration(result, view: ExplorationView | None = None, *,
                live: bool = False) -> ExplorationView:
    """The three views of :func:`fes.design.explore.explore`: the closed-loop maps against their
    weight bounds, the loop gain (magnitude and phase) with its margins, and the robust-stability
    mu bracket.

    Pass the ``view`` this function returned before to redraw it in place. With ``live`` the
    axes, ticks and labels are drawn once and kept as a bitmap; an update then redraws only the
    curves and titles on top of it (blitting), which is what lets a slider follow. A live view is
    read with :func:`exploration_png`, not ``savefig``.

    Parameters
    ----------
    result : fes.design.explore.Exploration
        The result of :func:`fes.design.explore.explore` to draw.
    view : ExplorationView or None, optional
        A view this function returned before, redrawn in place; None for a new one.
    live : bool, optional
        For a new view: draw it on its own Agg canvas and redraw only the curves and titles
        (blitting).

    Returns
    -------
    ExplorationView
        The view; its ``figure`` has three panels.
    """
    view = exploration_view(live=live) if view is None else view
    show_exploration(view, result)
    return view


def exploration_png(view: ExplorationView) -> bytes:
    """PNG bytes of a live exploration view as last blitted (no full redraw).

    Parameters
    ----------
    view : ExplorationView
        A live view from :func:`exploration`.

    Returns
    -------
    bytes
        The canvas's buffer as a PNG.
    """
    import io

    from PIL import Image

    canvas = view.figure.canvas
    buffer = io.BytesIO()
    Image.frombuffer("RGBA", canvas.get_width_height(),
                     bytes(canvas.buffer_rgba()), "raw", "RGBA", 0, 1).save(
        buffer, format="png", compress_level=1)
    return buffer.getvalue()
