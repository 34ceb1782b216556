"""The studies' figures: sweep lines and contour maps, index bars, histograms and percentile
bands, a salvo's launches. Every axis says its unit, in the display system asked for."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

# The figures a study plots by default: (summary key, what it is).
PANELS = (
    ("exit_velocity_m_s", "exit velocity"),
    ("peak_acceleration_m_s2", "peak acceleration"),
    ("peak_tube_pressure_pa", "peak tube pressure"),
    ("gas_used_kg", "gas used"),
)


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def scale(key: str, units: str) -> tuple[str, float, float]:
    """(label with its unit, factor, offset) of a config key or a summary key in ``units``."""
    from pneulaunch.keys import unit_of
    from pneulaunch.summary import SUMMARY_FIELDS
    from pneulaunch.units import shown_unit

    if key in SUMMARY_FIELDS:
        what, unit = SUMMARY_FIELDS[key]
    else:
        what, unit = key, unit_of(key)
    shown, factor, offset = shown_unit(unit, units)
    return f"{what} [{shown}]", factor, offset


def _shown(key: str, values: Any, units: str) -> np.ndarray:
    _, factor, offset = scale(key, units)
    return np.asarray(values, dtype=float) * factor + offset


def _marks(
    ax: Any, x: np.ndarray, y: np.ndarray, masks: Mapping[str, np.ndarray], best: int | None, size: float
) -> None:
    """The sweep's marks: infeasible designs hollow, a velocity that peaks in the tube as
    triangles, designs that do not exit as x, the optimum starred."""
    styles = (
        ("violates a constraint", dict(marker="o", mfc="none", color="C1")),
        ("velocity peaks in the tube", dict(marker="v", mfc="none", color="C3")),
        ("does not exit", dict(marker="x", color="k")),
    )
    for label, style in styles:
        mask = masks[label]
        known = mask & np.isfinite(y)
        if known.any():
            ax.plot(x[known], y[known], ls="none", ms=size, label=label, **style)
        unknown = mask & ~np.isfinite(y)
        if unknown.any():  # no value to show (an exit velocity without an exit): on the x axis,
            # in axes coordinates, rather than at an invented value
            on_axis = ax.get_xaxis_transform()
            shown = None if known.any() else label
            ax.plot(x[unknown], np.full(unknown.sum(), 0.03), ls="none", ms=size, clip_on=False,
                    transform=on_axis, label=shown, **style)  # fmt: skip
    if best is not None and np.isfinite(y[best]):
        ax.plot(
            x[best],
            y[best],
            "*",
            color="gold",
            mec="k",
            ms=3 * size,
            label="optimum",
            clip_on=False,
            zorder=5,
        )


def plot_sweep(result: Any, units: str = "si") -> Figure:
    """A :class:`~pneulaunch.studies.sweep.SweepResult`'s figure. One key: the default figures
    against it; two keys: maps of exit velocity and peak acceleration; each with the designs
    that do not exit (x; at the bottom of a line plot), the infeasible ones (hollow) and those
    whose velocity peaks in the tube (triangles) marked, the optimum starred. More keys: each
    key's profile (the best goal over the other keys)."""
    plt = _plt()
    table, ranges = result.table, result.ranges
    best = result.optimum_index()
    exited = table["exited"].to_numpy()
    feasible = table["feasible"].to_numpy()
    masks = {
        "violates a constraint": exited & ~feasible,
        "velocity peaks in the tube": table["velocity_peaks_in_tube"].to_numpy(),
        "does not exit": ~exited,
    }
    if len(ranges) == 1:
        key = ranges[0].key
        x = _shown(key, table[key], units)
        fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True, constrained_layout=True)
        for ax, (figure, _) in zip(axes.flat, PANELS, strict=True):
            y = _shown(figure, table[figure], units)
            ax.plot(x[exited], y[exited], "-", color="C0", lw=1.2, label="exits")
            ax.plot(x[feasible], y[feasible], "o", color="C0", ms=3.5, label="feasible")
            _marks(ax, x, y, masks, best, 5)  # a design without the figure: marked on the x axis
            if not np.isfinite(y).any():
                ax.text(0.5, 0.5, "no design has this figure", transform=ax.transAxes, ha="center",
                        va="center", color="0.4")  # fmt: skip
                ax.set_yticks([])
            ax.set_ylabel(scale(figure, units)[0])
            ax.grid(alpha=0.3)
        for ax in axes[-1]:
            ax.set_xlabel(scale(key, units)[0])
        axes.flat[0].legend(fontsize=7, loc="best")
    elif len(ranges) == 2:
        (ra, rb) = ranges
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), constrained_layout=True)
        xs = _shown(ra.key, table[ra.key], units).reshape(ra.count, rb.count)
        ys = _shown(rb.key, table[rb.key], units).reshape(ra.count, rb.count)
        for ax, (figure, what) in zip(axes, PANELS[:2], strict=True):
            z = _shown(figure, table[figure], units).reshape(ra.count, rb.count)
            z = np.where(exited.reshape(z.shape), z, np.nan)
            if np.isfinite(z).sum() >= 4:
                filled = ax.contourf(xs, ys, z, levels=14, cmap="viridis")
                fig.colorbar(filled, ax=ax, label=scale(figure, units)[0])
            _marks(ax, xs.ravel(), ys.ravel(), masks, best, 4)
            ax.set_xlabel(scale(ra.key, units)[0])
            ax.set_ylabel(scale(rb.key, units)[0])
            ax.set_title(what)
        axes[0].legend(fontsize=7, loc="best", framealpha=0.8)
    else:
        along = result.along()
        fig, axes = plt.subplots(1, len(ranges), figsize=(3.6 * len(ranges), 3.6), constrained_layout=True)
        for ax, r in zip(axes, ranges, strict=True):
            entry = along[r.key]
            profile = np.array([np.nan if v is None else v for v in entry["profile"]])
            ax.plot(_shown(r.key, entry["values"], units), _shown(result.goal, profile, units), "o-", ms=3)
            if entry["best"] is not None:
                ax.axvline(_shown(r.key, entry["best"], units), color="gold", lw=2)
            ax.set_xlabel(scale(r.key, units)[0])
            ax.set_ylabel(f"best {scale(result.goal, units)[0]}")
            ax.grid(alpha=0.3)
    sense = "largest" if result.maximize else "smallest"
    fig.suptitle(
        f"sweep of {result.config.name}: {len(table)} designs, {int((~exited).sum())} do not exit; "
        f"optimum = {sense} {result.goal}"
    )
    return fig


def plot_indices(indices: Mapping[str, Mapping[str, Mapping[str, float]]], method: str) -> Figure:
    """Bars of each output's indices by input: S1 and ST with their confidence intervals
    (Sobol), or mu* and sigma (Morris)."""
    plt = _plt()
    outputs = list(indices)
    fig, axes = plt.subplots(
        1, len(outputs), figsize=(3.8 * len(outputs), 3.8), constrained_layout=True, squeeze=False
    )
    for ax, output in zip(axes[0], outputs, strict=True):
        keys = list(indices[output])
        at = np.arange(len(keys))
        first, second = ("S1", "ST") if method == "sobol" else ("mu_star", "sigma")
        a = [indices[output][k][first] for k in keys]
        b = [indices[output][k][second] for k in keys]
        errors = (
            ([indices[output][k]["S1_conf"] for k in keys], [indices[output][k]["ST_conf"] for k in keys])
            if method == "sobol"
            else ([indices[output][k].get("mu_star_conf", 0.0) for k in keys], None)
        )
        ax.barh(at - 0.2, a, 0.4, xerr=errors[0], label=first, color="C0", capsize=2)
        ax.barh(at + 0.2, b, 0.4, xerr=errors[1], label=second, color="C1", capsize=2)
        ax.set_yticks(at, [k.replace(".", ".\n") for k in keys], fontsize=7)
        ax.invert_yaxis()
        from pneulaunch.summary import SUMMARY_FIELDS

        what, unit = SUMMARY_FIELDS.get(output, (output, "-"))
        ax.set_title(what if method == "sobol" else f"{what} [{unit}]", fontsize=9)
        ax.set_xlabel("index [-]" if method == "sobol" else f"elementary effect [{unit}]")
        ax.grid(alpha=0.3, axis="x")
    axes[0][0].legend(fontsize=7)
    fig.suptitle(
        "Sobol' indices (first order S1, total ST; 95 % intervals)"
        if method == "sobol"
        else "Morris screening"
    )
    return fig


def plot_histograms(
    samples: Mapping[str, np.ndarray], percentiles: Mapping[str, Mapping[str, float]], units: str
) -> Figure:
    """A histogram of each output over the exited samples, its p5, p50 and p95 marked."""
    plt = _plt()
    keys = list(samples)
    cols = min(3, len(keys))
    rows = int(np.ceil(len(keys) / cols))
    fig, axes = plt.subplots(
        rows, cols, figsize=(3.8 * cols, 3.1 * rows), constrained_layout=True, squeeze=False
    )
    for ax, key in zip(axes.flat, keys, strict=False):
        values = _shown(key, samples[key], units)
        values = values[np.isfinite(values)]
        if values.size:
            ax.hist(values, bins=40, color="C0", alpha=0.8)
        for name, style in (("p5", ":"), ("p50", "-"), ("p95", ":")):
            value = percentiles.get(key, {}).get(name)
            if value is not None:
                ax.axvline(_shown(key, value, units), color="k", ls=style, lw=1)
        ax.set_xlabel(scale(key, units)[0], fontsize=8)
        ax.set_ylabel("samples")
    for ax in list(axes.flat)[len(keys) :]:
        ax.set_visible(False)
    fig.suptitle("Monte Carlo: distributions of the outputs (lines: p5, p50, p95)")
    return fig


def plot_bands(time: np.ndarray, bands: Mapping[str, Mapping[str, np.ndarray]], units: str) -> Figure:
    """Percentile bands (p5-p95 shaded, p50 drawn) of histories against time."""
    from pneulaunch.plotting import LAUNCH_PANELS
    from pneulaunch.units import shown_unit

    plt = _plt()
    names = list(bands)
    labels = {name: (unit, what) for name, unit, what in LAUNCH_PANELS}
    fig, axes = plt.subplots(
        len(names), 1, figsize=(7.5, 2.6 * len(names)), sharex=True, constrained_layout=True, squeeze=False
    )
    for ax, name in zip(axes[:, 0], names, strict=True):
        unit, what = labels[name]
        shown, factor, offset = shown_unit(unit, units)
        band = bands[name]
        ax.fill_between(
            time * 1e3, band["p5"] * factor + offset, band["p95"] * factor + offset, alpha=0.3, label="p5-p95"
        )
        ax.plot(time * 1e3, band["p50"] * factor + offset, color="C0", label="p50")
        ax.set_ylabel(f"{what} [{shown}]")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [ms]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("percentile bands of the launch histories")
    return fig


def plot_salvo(launches: Sequence[Mapping[str, Any]], design_velocity: float | None, units: str) -> Figure:
    """Each launch's exit velocity and the cylinder pressure before it."""
    plt = _plt()
    n = np.arange(1, len(launches) + 1)
    v = np.array([np.nan if s.get("exit_velocity_m_s") is None else s["exit_velocity_m_s"] for s in launches])
    p = np.array([s["initial_cylinder_pressure_pa"] for s in launches], dtype=float)
    fig, axes = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True, constrained_layout=True)
    label, factor, offset = scale("exit_velocity_m_s", units)
    axes[0].plot(n, v * factor + offset, "o-")
    if design_velocity is not None:
        axes[0].axhline(design_velocity * factor + offset, color="C3", ls="--", label="design velocity")
        axes[0].legend(fontsize=8)
    axes[0].set_ylabel(label)
    label, factor, offset = scale("initial_cylinder_pressure_pa", units)
    axes[1].plot(n, p * factor + offset, "s-", color="C1")
    axes[1].set_ylabel(label)
    axes[1].set_xlabel("launch [-]")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle("salvo from one cylinder without refilling")
    return fig


__all__ = ["plot_bands", "plot_histograms", "plot_indices", "plot_salvo", "plot_sweep", "scale"]
