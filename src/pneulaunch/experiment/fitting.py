"""The least-squares problem of a calibration: what each series' residuals compare with, the
residuals, the model that gives every series' exit figures for a vector of fitted keys, and
the bounded fit (scipy ``least_squares``) of those keys, scaled to [0, 1] between their bounds.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pneulaunch.config import LaunchConfig
from pneulaunch.experiment.series import Series, config_of

RELATIVE_FLOOR = 0.01  # the smallest scatter assumed for a shot: 1 % of its velocity
NO_EXIT_SCALE = 0.1  # [m/s]: a series that did not exit penalises a model exit by v / this


class Model:
    """Exit figures of every series for a vector of the fitted keys, by the batch solver."""

    FIGURES = ("exit_velocity_m_s", "exit_time_s")

    def __init__(self, config: LaunchConfig, series: list[Series], names: list[str]) -> None:
        from pneulaunch.designs import DesignSpace

        self.names = names
        self.configs = [config_of(config, s.overrides, f"series {s.name!r}") for s in series]
        self.spaces = [DesignSpace(c, names) for c in self.configs]  # each series' parameters, once

    def exits(self, x: np.ndarray, which: list[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(exited, exit velocity [m/s], exit time [s]) of the series ``which`` at ``x``."""
        exited, velocity, time = [], [], []
        designs = {name: [float(value)] for name, value in zip(self.names, x, strict=True)}
        for i in which:
            batch = self.spaces[i].simulate(designs, check_ranges=False, figures=self.FIGURES)
            exited.append(bool(batch.exited[0]))
            velocity.append(float(batch.exit_velocity_m_s[0]))
            time.append(float(batch.exit_time_s[0]))
        return np.array(exited), np.array(velocity), np.array(time)


def targets_of(
    series: Series,
    velocities: np.ndarray | None,
    history: tuple[float, float] | None,
    times: np.ndarray | None = None,
) -> dict[str, Any]:
    """What a series' residuals compare with: mean exit velocity and its scale, exit time."""
    if not series.exited:
        return {"kind": "no_exit"}
    if velocities is not None:
        target: dict[str, Any] = {"kind": "velocity", **mean_and_scale("v", velocities)}
        times = times if times is not None else series.times
        if times is not None:
            target |= mean_and_scale("t", times)
        return target
    s = series.history.summary if series.history is not None else {}
    if not s.get("exited"):
        return {"kind": "no_exit"}
    v, t = history if history is not None else (s["exit_velocity_m_s"], s["exit_time_s"])
    v_scale = max(s.get("exit_velocity_std_m_s") or 0.0, RELATIVE_FLOOR * v)
    t_scale = max(s.get("exit_time_std_s") or 0.0, RELATIVE_FLOOR * t)
    return {"kind": "history", "v": v, "v_scale": v_scale, "t": t, "t_scale": t_scale}


def mean_and_scale(what: str, shots: np.ndarray) -> dict[str, float]:
    """The mean of a series' shots and the scale of its residual: the standard error of the
    mean, from the shot scatter, at least :data:`RELATIVE_FLOOR` of the mean per shot."""
    mean = float(shots.mean())
    scatter = float(shots.std(ddof=1)) if shots.size > 1 else 0.0
    return {what: mean, f"{what}_scale": max(scatter, RELATIVE_FLOOR * mean) / math.sqrt(shots.size)}


def residuals(targets: list[dict[str, Any]], exited: np.ndarray, v: np.ndarray, t: np.ndarray) -> np.ndarray:
    out = []
    for target, out_, vel, time in zip(targets, exited, v, t, strict=True):
        if target["kind"] == "no_exit":
            out.append(vel / NO_EXIT_SCALE if out_ else 0.0)
            continue
        model_v = vel if out_ else 0.0
        out.append((model_v - target["v"]) / target["v_scale"])
        if "t" in target:
            model_t = time if out_ else 2.0 * target["t"]
            out.append((model_t - target["t"]) / target["t_scale"])
    return np.asarray(out, dtype=float)


class Fit:
    """The least-squares problem of a calibration: the fitted keys scaled to [0, 1] between
    their bounds, the weighted residuals of the training series ``which``."""

    def __init__(self, model: Model, which: list[int], lower: np.ndarray, upper: np.ndarray) -> None:
        self.model, self.which, self.lower = model, which, lower
        self.scale = upper - lower

    def values(self, z: np.ndarray) -> np.ndarray:
        """The keys' values at the scaled point ``z``."""
        return self.lower + z * self.scale

    def solve(self, targets: list[dict[str, Any]], x0: np.ndarray) -> Any:
        """scipy's ``least_squares`` result for ``targets`` (one per training series) from the
        keys' values ``x0``; its ``x`` is scaled (:meth:`values`)."""
        from scipy.optimize import least_squares

        def weighted(z: np.ndarray) -> np.ndarray:
            exited, v, t = self.model.exits(self.values(z), self.which)
            return residuals(targets, exited, v, t)

        return least_squares(
            weighted,
            (x0 - self.lower) / self.scale,
            bounds=(0.0, 1.0),
            diff_step=1e-4,
            xtol=1e-10,
            ftol=1e-10,
            max_nfev=200,
        )


__all__ = ["NO_EXIT_SCALE", "RELATIVE_FLOOR", "Fit", "Model", "mean_and_scale", "residuals", "targets_of"]
