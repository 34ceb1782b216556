"""Figures from data: histories (name -> array, SI), events, convergence histories, fronts.

The functions take plain data, not the result classes of the layers above, so that any of them
(a simulated launch, a CFD run, a measurement, an optimization) can be drawn; the result
classes call them. matplotlib is imported only when a figure is asked for.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from pneulaunch.events import Event

Histories = Mapping[str, np.ndarray]


def _figure(rows: int, cols: int, size: tuple[float, float]) -> tuple[Figure, object]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(rows, cols, figsize=size, sharex=True, constrained_layout=True)


def save_figure(figure: Figure, path: str | Path, dpi: int = 120) -> Path:
    """Write a figure to ``path`` (PNG by its suffix, atomically) and free its memory; returns
    the path."""
    import matplotlib.pyplot as plt

    from pneulaunch.output import write_with

    try:
        write_with(path, lambda temporary: figure.savefig(temporary, dpi=dpi))
    finally:
        plt.close(figure)
    return Path(path)


def _scaled(unit: str, system: str) -> tuple[str, float, float]:
    """(shown unit, factor, offset) of an SI unit in a display system; pressures in MPa in SI."""
    from pneulaunch.units import shown_unit

    return shown_unit(unit, system)


# The panels of a launch: (history, SI unit, what it is).
LAUNCH_PANELS = (
    ("cylinder_pressure", "Pa", "cylinder pressure"),
    ("tube_pressure", "Pa", "tube pressure"),
    ("tube_temperature", "K", "tube gas temperature"),
    ("velocity", "m/s", "robot velocity"),
    ("displacement", "m", "robot displacement"),
    ("acceleration", "m/s^2", "robot acceleration"),
)


def plot_launch(
    histories: Histories,
    events: Sequence[Event] = (),
    *,
    title: str = "",
    ambient_pressure: float | None = None,
    tube_length: float | None = None,
    units: str = "si",
) -> Figure:
    """Pressures, tube gas temperature, velocity, displacement and acceleration against time
    (the paper's Figure 8 and more).

    ``histories`` by name in SI units (``time`` [s], ``cylinder_pressure`` and ``tube_pressure``
    [Pa], ``tube_temperature`` [K], ``velocity`` [m/s], ``displacement`` [m], ``acceleration``
    [m/s^2]); drawn in ``units`` (``si``: pressures absolute in MPa; ``imperial``: psi, degF,
    ft/s, ft, ft/s^2). The exit and the start of motion among ``events`` are marked, and the
    ``ambient_pressure`` [Pa] and ``tube_length`` [m] where given. Time is in ms for a launch
    shorter than 50 ms, so that the ticks stay readable.
    """
    fig, axes = _figure(2, 3, (14, 7))
    h = histories
    t = np.asarray(h["time"])
    milliseconds = len(t) > 0 and t[-1] < 0.05
    time_scale, time_label = (1e3, "time [ms]") if milliseconds else (1.0, "time [s]")
    for ax, (name, unit, what) in zip(axes.flat, LAUNCH_PANELS, strict=True):
        shown, factor, offset = _scaled(unit, units)
        if name in h:
            ax.plot(t * time_scale, np.asarray(h[name]) * factor + offset, color="C0")
        ax.set_ylabel(f"{what} [{shown}]")
        ax.grid(alpha=0.3)
        for event in events:
            if event.name in ("exit", "start"):
                ax.axvline(event.time * time_scale, color="0.5", ls="--", lw=0.8)
        if name == "tube_pressure" and ambient_pressure is not None:
            ax.axhline(ambient_pressure * factor + offset, color="C3", lw=0.8, ls=":", label="ambient")
            ax.legend(fontsize="small")
        if name == "displacement" and tube_length is not None:
            ax.axhline(tube_length * factor + offset, color="0.5", lw=0.8, ls=":", label="tube length")
            ax.legend(fontsize="small")
        ax.xaxis.set_major_locator(matplotlib_ticker().MaxNLocator(6))
    for ax in axes[1]:
        ax.set_xlabel(time_label)
    fig.suptitle(title)
    return fig


def plot_measurement(
    histories: Histories, events: Sequence[Event] = (), *, title: str = "", units: str = "si"
) -> Figure:
    """A measured launch: displacement and velocity against time, the velocity with its 95 %
    band (``velocity_std``), in ``units``."""
    fig, axes = _figure(1, 2, (11, 4))
    t = np.asarray(histories["time"])
    milliseconds = len(t) > 0 and t[-1] < 0.05
    time_scale, time_label = (1e3, "time [ms]") if milliseconds else (1.0, "time [s]")
    for ax, (name, unit, what) in zip(
        axes, (("displacement", "m", "displacement"), ("velocity", "m/s", "velocity")), strict=True
    ):
        shown, factor, offset = _scaled(unit, units)
        values = np.asarray(histories[name]) * factor + offset
        ax.plot(t * time_scale, values, color="C0", label="measured (smoothed)")
        band = histories.get(f"{name}_std")
        if band is not None:
            width = 1.96 * np.asarray(band) * factor
            ax.fill_between(
                t * time_scale, values - width, values + width, color="C0", alpha=0.25, label="95 %"
            )
        for event in events:
            if event.name in ("exit", "start"):
                ax.axvline(event.time * time_scale, color="0.5", ls="--", lw=0.8)
        ax.set_ylabel(f"{what} [{shown}]")
        ax.set_xlabel(time_label)
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize="small")
    fig.suptitle(title)
    return fig


def plot_calibration(series: Sequence[Mapping[str, object]], units: str = "si") -> Figure:
    """Measured exit velocity of each series (mean, and the shot scatter as error bars) against
    the calibrated model's prediction, with its 95 % prediction bands (one new shot, and the
    mean of the series' shots); series trained on and left out marked apart."""
    fig, axes = _figure(1, 1, (max(6.0, 1.1 * len(series) + 3), 4.5))
    ax = axes
    shown, factor, _ = _scaled("m/s", units)
    for k, s in enumerate(series):
        colour = "C0" if s["train"] else "C3"
        _prediction_bands(ax, k, s, colour, factor)
        if s["measured_mean_m_s"] is not None:
            scatter = float(s["measured_std_m_s"] or 0.0) * factor
            mean = float(s["measured_mean_m_s"]) * factor
            ax.errorbar(
                k, mean, yerr=scatter, fmt="o", color="0.2", capsize=4, label="measured (shot scatter)"
            )
        if s["predicted_m_s"] is not None:
            label = "model, trained on" if s["train"] else "model, predicted"
            ax.plot(
                k, float(s["predicted_m_s"]) * factor, marker="D", ls="none", color=colour, ms=8, label=label
            )
    ax.set_xticks(range(len(series)), [str(s["name"]) for s in series], rotation=20)
    ax.set_xlim(-0.6, len(series) - 0.4)
    ax.set_ylabel(f"exit velocity [{shown}]")
    ax.grid(alpha=0.3)
    from matplotlib.patches import Patch

    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles, strict=True))
    for label in unique:  # a band's entry in grey: it is drawn in each series' colour
        if label.startswith("95 %"):
            unique[label] = Patch(color="0.45", alpha=unique[label].get_alpha(), lw=0)
    ax.legend(unique.values(), unique.keys(), fontsize="small")
    fig.suptitle("calibration: measured against the calibrated model\nshaded: its 95 % prediction intervals")
    return fig


def _prediction_bands(ax: Axes, k: int, s: Mapping[str, object], colour: str, factor: float) -> None:
    """The 95 % bands of series ``k``'s prediction: one new shot (light, wide) and the mean of
    its shots (darker, narrow), in the display unit (``factor`` from m/s)."""
    for key, width, alpha, label in (
        ("predicted_interval_95_m_s", 0.32, 0.15, "95 % prediction, one new shot"),
        ("predicted_mean_interval_95_m_s", 0.16, 0.3, "95 % prediction, mean of the series' shots"),
    ):
        band = s.get(key)
        if band is not None:
            low, high = (float(v) * factor for v in band)  # type: ignore[union-attr]
            ax.fill_between([k - width, k + width], low, high, color=colour, alpha=alpha, lw=0, label=label)


def matplotlib_ticker():
    """matplotlib's ticker module (imported when a figure is drawn)."""
    import matplotlib.ticker

    return matplotlib.ticker


def plot_convergence(history: Mapping[str, Sequence[float]], objective_label: str, title: str = "") -> Figure:
    """Best and mean objective per generation of an optimization run (and the feasible share).

    ``history``: ``generation``, ``best_objective``, optionally ``mean_objective``, and
    ``feasible_fraction`` or ``best_violation``, one entry per generation;
    ``objective_label`` like ``"gas used [kg]"``.
    """
    import numpy as np

    fig, axes = _figure(2, 1, (8, 6))
    h = history
    gen = np.asarray(h["generation"])
    label = objective_label
    axes[0].plot(gen, h["best_objective"], label="best", color="C0")
    if "mean_objective" in h:
        axes[0].plot(gen, h["mean_objective"], label="swarm mean (feasible)", color="C1", alpha=0.7)
    axes[0].set_ylabel(f"objective [{label.rsplit('[', 1)[-1]}")
    axes[0].set_title(f"objective: {label.split(' [')[0]}", fontsize="medium")
    axes[0].legend()
    axes[0].grid(alpha=0.3)
    if "feasible_fraction" in h:
        axes[1].plot(gen, h["feasible_fraction"], color="C2")
        axes[1].set_ylabel("feasible fraction [-]")
    else:
        axes[1].plot(gen, h["best_violation"], color="C3")
        axes[1].set_ylabel("best violation [-]")
    axes[1].grid(alpha=0.3)
    axes[1].set_xlabel("generation [-]")
    fig.suptitle(title)
    return fig


COMPARISON_PANELS = (
    ("cylinder_pressure", "Pa", "cylinder pressure"),
    ("tube_pressure", "Pa", "tube pressure"),
    ("velocity", "m/s", "robot velocity"),
)


def plot_comparison(
    runs: Sequence[Histories],
    labels: Sequence[str],
    panels: tuple[tuple[str, str, str], ...] = COMPARISON_PANELS,
    units: str = "si",
) -> Figure:
    """Histories of several launches overlaid, one panel per (history, SI unit, what it is),
    drawn in ``units`` (``si`` or ``imperial``); by default cylinder pressure, tube pressure and
    velocity (paper Fig. 8). A run without a history is left out of that panel."""
    rows = 1 if len(panels) <= 3 else 2
    columns = len(panels) if rows == 1 else int(np.ceil(len(panels) / 2))
    fig, grid = _figure(rows, columns, (4.7 * columns, 4.2 * rows))
    axes = list(np.atleast_1d(grid).flat)
    longest = max((float(np.asarray(h["time"])[-1]) for h in runs if len(h["time"])), default=1.0)
    time_scale, time_label = (1e3, "time [ms]") if longest < 0.05 else (1.0, "time [s]")
    for index, (h, label) in enumerate(zip(runs, labels, strict=True)):
        for ax, (name, unit, _) in zip(axes, panels, strict=False):
            if name in h:
                _, factor, offset = _scaled(unit, units)
                ax.plot(
                    np.asarray(h["time"]) * time_scale,
                    np.asarray(h[name]) * factor + offset,
                    color=f"C{index}",
                    label=label,
                )
    for ax, (_, unit, what) in zip(axes, panels, strict=False):
        ax.set_ylabel(f"{what} [{_scaled(unit, units)[0]}]")
        ax.set_xlabel(time_label)
        ax.grid(alpha=0.3)
    axes[0].legend()
    return fig


def plot_pareto(
    objectives: Mapping[str, np.ndarray], reference: Mapping[str, float] | None = None, title: str = ""
) -> Figure:
    """The front: exit velocity against peak acceleration, coloured by gas used, and exit
    velocity against gas used; ``objectives`` by name (``exit_velocity_m_s``,
    ``peak_acceleration_m_s2``, ``gas_used_kg``), the ``reference`` design (the paper's
    optimum) marked."""
    fig, axes = _figure(1, 2, (13, 5))
    o = objectives
    scatter = axes[0].scatter(
        o["exit_velocity_m_s"], o["peak_acceleration_m_s2"], c=o["gas_used_kg"] * 1e3, s=18
    )
    fig.colorbar(scatter, ax=axes[0], label="gas used [g]")
    axes[0].set_xlabel("exit velocity [m/s]")
    axes[0].set_ylabel("peak acceleration [m/s^2]")
    axes[1].scatter(o["exit_velocity_m_s"], o["gas_used_kg"] * 1e3, c=o["peak_acceleration_m_s2"], s=18)
    axes[1].set_xlabel("exit velocity [m/s]")
    axes[1].set_ylabel("gas used [g]")
    if reference is not None:
        r = reference
        for ax, y in ((axes[0], r["peak_acceleration_m_s2"]), (axes[1], r["gas_used_kg"] * 1e3)):
            ax.plot(
                r["exit_velocity_m_s"], y, marker="*", ms=16, color="C3", ls="none", label="paper's optimum"
            )
            ax.legend()
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    return fig
