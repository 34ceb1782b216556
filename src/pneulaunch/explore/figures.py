"""The explorer's plots, as Plotly figures: the six panels of a launch (the panels of
:data:`pneulaunch.plotting.LAUNCH_PANELS`, the current design and the pinned ones overlaid), a
sweep of one key around the design and a map of two."""

from __future__ import annotations

import copy
from collections.abc import Sequence
from functools import lru_cache
from typing import Any

import numpy as np

from pneulaunch.plotting import LAUNCH_PANELS
from pneulaunch.units import shown_unit

COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f")
G0 = 9.80665  # standard gravity [m/s^2], for accelerations in g


def launch_figure(launches: Sequence[tuple[str, Any]], units: str = "si") -> dict[str, Any]:
    """The six panels of each launch (label, :class:`~pneulaunch.result.Result`); the first is
    the current design (solid), the others pinned ones (dashed); exits marked.

    Built as a plain figure dictionary on a layout made once: plotly's validating objects
    (``make_subplots``, ``add_scatter``) cost about 40 ms a launch, a third of a redraw."""
    durations = [float(r.histories["time"][-1]) for _, r in launches if len(r.histories["time"])]
    milliseconds = bool(durations) and max(durations) < 0.05
    scale, label = (1e3, "time [ms]") if milliseconds else (1.0, "time [s]")
    layout = copy.deepcopy(_launch_layout(units))
    for axis in ("xaxis4", "xaxis5", "xaxis6"):
        layout[axis]["title"] = {"text": label}
    data, shapes = [], []
    for k, (name, result) in enumerate(launches):
        h = result.histories
        colour = COLOURS[k % len(COLOURS)]
        line = {"color": colour, "dash": "solid" if k == 0 else "dash", "width": 2 if k == 0 else 1.5}
        time = np.asarray(h["time"]) * scale
        exit_time = result.summary.get("exit_time_s")
        for i, (key, unit, _) in enumerate(LAUNCH_PANELS):
            _, factor, offset = shown_unit(unit, units)
            axes = "" if i == 0 else str(i + 1)
            data.append(
                {
                    "type": "scatter",
                    "x": time,
                    "y": np.asarray(h[key]) * factor + offset,
                    "name": name,
                    "legendgroup": name,
                    "showlegend": i == 0,
                    "line": line,
                    "xaxis": f"x{axes}",
                    "yaxis": f"y{axes}",
                }
            )
            if exit_time is not None and np.isfinite(exit_time):
                shapes.append(
                    {
                        "type": "line",
                        "xref": f"x{axes}",
                        "yref": f"y{axes} domain",
                        "x0": exit_time * scale,
                        "x1": exit_time * scale,
                        "y0": 0,
                        "y1": 1,
                        "line": {"color": colour, "dash": "dot", "width": 1},
                    }
                )
    layout["shapes"] = shapes
    return {"data": data, "layout": layout}


@lru_cache(maxsize=4)
def _launch_layout(units: str) -> dict[str, Any]:
    """The six panels' layout (titles with units, shared time axes), made once per unit system."""
    from plotly.subplots import make_subplots

    titles = [f"{what} [{shown_unit(unit, units)[0]}]" for _, unit, what in LAUNCH_PANELS]
    fig = make_subplots(rows=2, cols=3, shared_xaxes=True, subplot_titles=titles, vertical_spacing=0.12)
    fig.update_layout(
        height=560, margin={"l": 50, "r": 20, "t": 40, "b": 40}, legend={"orientation": "h", "y": -0.12}
    )
    return fig.to_plotly_json()["layout"]


def peaks_inside(batch: Any) -> np.ndarray:
    """Which designs of a batch leave the tube slower than their peak velocity inside it (by
    more than 1e-6 relative: the batch solver's tolerance), the gas spent before the muzzle."""
    figures = batch.figures
    exit_velocity = np.asarray(figures["exit_velocity_m_s"], dtype=float)
    peak = np.asarray(figures["peak_velocity_m_s"], dtype=float)
    return np.asarray(batch.outcome == "exited") & (peak > exit_velocity * (1.0 + 1e-6))


def sweep_figure(key: str, unit: str, grid: np.ndarray, batch: Any, current: float, units: str = "si") -> Any:
    """Exit velocity over a sweep of ``key`` [``unit`` SI]: the designs that do not leave the
    tube, or whose velocity peaks inside it, marked; the current design's value as a line."""
    import plotly.graph_objects as go

    shown, factor, offset = shown_unit(unit, units)
    velocity_unit, v_factor, _ = shown_unit("m/s", units)
    x = np.asarray(grid) * factor + offset
    figures = batch.figures
    velocity = np.asarray(figures["exit_velocity_m_s"], dtype=float) * v_factor
    exited = np.asarray(batch.outcome == "exited")
    inside = peaks_inside(batch)
    fig = go.Figure()
    fig.add_scatter(x=x, y=velocity, mode="lines+markers", name="exit velocity", line={"color": COLOURS[0]})
    if inside.any():
        fig.add_scatter(
            x=x[inside],
            y=velocity[inside],
            mode="markers",
            name="velocity peaks inside the tube",
            marker={"color": COLOURS[1], "size": 9, "symbol": "diamond"},
        )
    if (~exited).any():
        fig.add_scatter(
            x=x[~exited],
            y=np.zeros(int((~exited).sum())),
            mode="markers",
            name="does not leave the tube",
            marker={"color": COLOURS[3], "size": 9, "symbol": "x"},
        )
    fig.add_vline(x=current * factor + offset, line={"color": "black", "dash": "dash"})
    fig.update_layout(
        height=360,
        margin={"l": 50, "r": 20, "t": 30, "b": 40},
        xaxis_title=f"{key} [{shown}]",
        yaxis_title=f"exit velocity [{velocity_unit}]",
        legend={"orientation": "h", "y": -0.25},
    )
    return fig


def map_figure(
    keys: tuple[str, str],
    units: tuple[str, str],
    grids: tuple[np.ndarray, np.ndarray],
    batch: Any,
    current: tuple[float, float],
    system: str = "si",
) -> Any:
    """Exit velocity over a map of two keys (``grids``' values [SI]; the batch's designs with the
    first key slowest): a heat map, blank where the design does not leave the tube (marked with
    crosses), diamonds where the velocity peaks inside it, the current design as a star."""
    import plotly.graph_objects as go

    (key, other), (first, second) = keys, grids
    (x_unit, x_factor, x_offset), (y_unit, y_factor, y_offset) = (shown_unit(u, system) for u in units)
    velocity_unit, v_factor, _ = shown_unit("m/s", system)
    x, y = np.asarray(first) * x_factor + x_offset, np.asarray(second) * y_factor + y_offset
    shape = (len(x), len(y))
    exited = np.asarray(batch.outcome == "exited").reshape(shape)
    velocity = np.asarray(batch.figures["exit_velocity_m_s"], dtype=float).reshape(shape) * v_factor
    peaks = peaks_inside(batch)
    fig = go.Figure()
    fig.add_heatmap(
        x=x,
        y=y,
        z=np.where(exited, velocity, np.nan).T,  # z[row = second key, column = first key]
        colorscale="Viridis",
        colorbar={"title": {"text": f"exit velocity [{velocity_unit}]", "side": "right"}},
        hovertemplate=f"{key} %{{x:.4g}} {x_unit}<br>{other} %{{y:.4g}} {y_unit}"
        f"<br>exit velocity %{{z:.4g}} {velocity_unit}<extra></extra>",
    )
    cells = np.meshgrid(x, y, indexing="ij")
    marks = (
        (~exited, "does not leave the tube", {"color": COLOURS[3], "symbol": "x", "size": 7}),
        (
            peaks.reshape(shape),
            "velocity peaks inside the tube",
            {"color": "white", "symbol": "diamond", "size": 6, "line": {"color": "#333", "width": 0.5}},
        ),
    )
    for where, name, marker in marks:
        if where.any():
            fig.add_scatter(x=cells[0][where], y=cells[1][where], mode="markers", name=name, marker=marker)
    fig.add_scatter(
        x=[current[0] * x_factor + x_offset],
        y=[current[1] * y_factor + y_offset],
        mode="markers",
        name="current design",
        marker={"color": "black", "symbol": "star", "size": 14, "line": {"color": "white", "width": 1}},
    )
    fig.update_layout(
        height=460,
        margin={"l": 60, "r": 20, "t": 30, "b": 40},
        xaxis_title=f"{key} [{x_unit}]",
        yaxis_title=f"{other} [{y_unit}]",
        legend={"orientation": "h", "y": -0.2},
    )
    return fig
