"""Figures from data: histories (name -> array, SI), events, convergence histories, fronts.

The functions take plain data, not the result classes of the layers above, so that any of them
(a simulated launch, a CFD run, a measurement, an optimization) can be drawn; the result
classes call them. matplotlib is imported only when a figure is asked for.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np
    from matplotlib.figure import Figure

    from pneulaunch.events import Event

Histories = Mapping[str, "np.ndarray"]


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


def plot_launch(
    histories: Histories,
    events: Sequence[Event] = (),
    *,
    title: str = "",
    ambient_pressure: float | None = None,
    tube_length: float | None = None,
) -> Figure:
    """Cylinder pressure, tube pressure, velocity and displacement against time (paper Fig. 8).

    ``histories`` by name in SI units (``time`` [s], ``cylinder_pressure`` and ``tube_pressure``
    [Pa], ``velocity`` [m/s], ``displacement`` [m]); pressures are drawn absolute in MPa. The
    exit and the start of motion among ``events`` are marked, and the ``ambient_pressure`` [Pa]
    and ``tube_length`` [m] where given.
    """
    fig, axes = _figure(2, 2, (10, 7))
    h = histories
    t = h["time"]
    panels = [
        ("cylinder_pressure", 1e-6, "cylinder pressure [MPa]"),
        ("tube_pressure", 1e-6, "tube pressure [MPa]"),
        ("velocity", 1.0, "robot velocity [m/s]"),
        ("displacement", 1.0, "robot displacement [m]"),
    ]
    for ax, (name, scale, label) in zip(axes.flat, panels, strict=True):
        if name in h:
            ax.plot(t, h[name] * scale, color="C0")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        for event in events:
            if event.name in ("exit", "start"):
                ax.axvline(event.time, color="0.5", ls="--", lw=0.8)
    if ambient_pressure is not None:
        axes[0, 1].axhline(ambient_pressure * 1e-6, color="C3", lw=0.8, ls=":")
    if tube_length is not None:
        axes[1, 1].axhline(tube_length, color="0.5", lw=0.8, ls=":")
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(title)
    return fig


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
    ("cylinder_pressure", 1e-6, "cylinder pressure [MPa]"),
    ("tube_pressure", 1e-6, "tube pressure [MPa]"),
    ("velocity", 1.0, "robot velocity [m/s]"),
)


def plot_comparison(
    runs: Sequence[Histories],
    labels: Sequence[str],
    panels: tuple[tuple[str, float, str], ...] = COMPARISON_PANELS,
) -> Figure:
    """Histories of several launches overlaid, one panel per (name, scale, axis label);
    by default cylinder pressure, tube pressure and velocity (paper Fig. 8). A run without a
    history is left out of that panel."""
    import numpy as np

    rows = 1 if len(panels) <= 3 else 2
    columns = len(panels) if rows == 1 else int(np.ceil(len(panels) / 2))
    fig, grid = _figure(rows, columns, (4.7 * columns, 4.2 * rows))
    axes = list(np.atleast_1d(grid).flat)
    for index, (h, label) in enumerate(zip(runs, labels, strict=True)):
        for ax, (name, scale, _) in zip(axes, panels, strict=False):
            if name in h:
                ax.plot(h["time"], h[name] * scale, color=f"C{index}", label=label)
    for ax, (_, _, ylabel) in zip(axes, panels, strict=False):
        ax.set_ylabel(ylabel)
        ax.set_xlabel("time [s]")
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
