"""Figures from results. matplotlib is imported only when a figure is asked for."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from pneulaunch.result import Result


def _figure(rows: int, cols: int, size: tuple[float, float]) -> tuple[Figure, object]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(rows, cols, figsize=size, sharex=True, constrained_layout=True)


def plot_launch(result: Result) -> Figure:
    """Cylinder pressure, tube pressure, velocity and displacement against time (paper Fig. 8).

    Pressures are absolute, in MPa; the exit and the start of motion are marked.
    """
    fig, axes = _figure(2, 2, (10, 7))
    h = result.histories
    t = h["time"]
    panels = [
        ("cylinder_pressure", 1e-6, "cylinder pressure [MPa]"),
        ("tube_pressure", 1e-6, "tube pressure [MPa]"),
        ("velocity", 1.0, "robot velocity [m/s]"),
        ("displacement", 1.0, "robot displacement [m]"),
    ]
    for ax, (name, scale, label) in zip(axes.flat, panels, strict=True):
        ax.plot(t, h[name] * scale, color="C0")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        for event in result.events:
            if event.name in ("exit", "start"):
                ax.axvline(event.time, color="0.5", ls="--", lw=0.8)
    axes[0, 1].axhline(result.summary["ambient_pressure_pa"] * 1e-6, color="C3", lw=0.8, ls=":")
    axes[1, 1].axhline(result.config.tube.length, color="0.5", lw=0.8, ls=":")
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    title = f"{result.config.name}: {result.outcome}"
    if result.exited:
        s = result.summary
        title += f" at {s['exit_time_s']:.3f} s, {s['exit_velocity_m_s']:.2f} m/s"
    fig.suptitle(title)
    return fig
