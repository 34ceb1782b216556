"""The least-squares problem of a calibration: what each series' residuals compare with, the
residuals, the model that gives every series' exit figures for a vector of fitted keys, and
the bounded fit (scipy ``least_squares``) of those keys, scaled to [0, 1] between their bounds.

**The residuals** (issue 25). Every shot of a series is taken to scatter about the model's exit
figure by one common share of it, the same for every series (a coefficient of variation, pooled
over the series; :mod:`.intervals` estimates it). Each residual is a series' mean minus the
model, over :data:`RELATIVE_FLOOR` of the mean and over the square root of the shots: the
residuals are in units of "1 % of one shot", so that their sum of squares, with the scatter of
the shots about their means (``*_within``), is the pooled sum of squares of every shot. A
record's exit figures count as one shot each, weighted by their own uncertainty where it is
larger than 1 %.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pneulaunch.config import LaunchConfig
from pneulaunch.experiment.series import Series, config_of

RELATIVE_FLOOR = 0.01  # the unit of the residuals, and the least scatter assumed: 1 % of a shot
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
        exited, velocity, time = self.exits_at(np.atleast_2d(x), which)
        return exited[0], velocity[0], time[0]

    def exits_at(self, points: np.ndarray, which: list[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The exits of the series ``which`` at each row of ``points`` (one batch per series):
        (exited, velocity [m/s], time [s]), each of shape (points, series)."""
        designs = {name: [float(v) for v in points[:, j]] for j, name in enumerate(self.names)}
        exited = np.zeros((points.shape[0], len(which)), dtype=bool)
        velocity, time = np.zeros(exited.shape), np.zeros(exited.shape)
        for column, i in enumerate(which):
            batch = self.spaces[i].simulate(designs, check_ranges=False, figures=self.FIGURES)
            exited[:, column] = batch.exited
            velocity[:, column] = batch.exit_velocity_m_s
            time[:, column] = batch.exit_time_s
        return exited, velocity, time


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
    one = {"v_shots": 1, "v_within": 0.0, "t_shots": 1, "t_within": 0.0}
    return {"kind": "history", "v": v, "v_scale": v_scale, "t": t, "t_scale": t_scale, **one}


def mean_and_scale(what: str, shots: np.ndarray) -> dict[str, float]:
    """The mean of a series' shots, the scale of its residual (:data:`RELATIVE_FLOOR` of the
    mean over the square root of the shots), the number of shots and their sum of squares about
    the mean in that unit (``*_within``, dimensionless: the pooled scatter's share of them)."""
    mean = float(shots.mean())
    unit = RELATIVE_FLOOR * mean
    return {
        what: mean,
        f"{what}_scale": unit / math.sqrt(shots.size),
        f"{what}_shots": int(shots.size),
        f"{what}_within": float(np.sum(((shots - mean) / unit) ** 2)),
    }


def residuals(targets: list[dict[str, Any]], exited: np.ndarray, v: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The weighted residuals (model minus mean, over each target's scale) of the series whose
    ``targets`` these are, from the model's exits (exited, velocity [m/s], time [s])."""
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

    def weighted(self, targets: list[dict[str, Any]], z: np.ndarray) -> np.ndarray:
        """The weighted residuals of the training series at the scaled point ``z``."""
        exited, v, t = self.model.exits(self.values(z), self.which)
        return residuals(targets, exited, v, t)

    def cost(self, targets: list[dict[str, Any]], z: np.ndarray) -> float:
        """The sum of the squared weighted residuals at the scaled point ``z``."""
        return float(np.sum(self.weighted(targets, z) ** 2))

    def solve(self, targets: list[dict[str, Any]], x0: np.ndarray) -> Any:
        """scipy's ``least_squares`` result for ``targets`` (one per training series) from the
        keys' values ``x0``; its ``x`` is scaled (:meth:`values`)."""
        return _least_squares(lambda z: self.weighted(targets, z), (x0 - self.lower) / self.scale)

    def profile(
        self, targets: list[dict[str, Any]], k: int, z_k: float, z0: np.ndarray
    ) -> tuple[float, np.ndarray]:
        """The profile of key ``k`` at the scaled value ``z_k``: the least sum of squares with
        the other keys fitted (from the scaled point ``z0``), and the scaled point it is at."""
        if self.scale.size == 1:
            z = np.array([z_k])
            return self.cost(targets, z), z
        free = np.arange(self.scale.size) != k

        def full(z_free: np.ndarray) -> np.ndarray:
            z = np.array(z0, dtype=float)
            z[k], z[free] = z_k, z_free
            return z

        best = _least_squares(
            lambda z_free: self.weighted(targets, full(z_free)), np.clip(z0[free], 0.0, 1.0)
        )
        return float(2.0 * best.cost), full(best.x)


def _least_squares(fun: Any, z0: np.ndarray) -> Any:
    """scipy's bounded ``least_squares`` of ``fun`` on [0, 1] from ``z0``."""
    from scipy.optimize import least_squares

    return least_squares(fun, z0, bounds=(0.0, 1.0), diff_step=1e-4, xtol=1e-10, ftol=1e-10, max_nfev=200)


__all__ = ["NO_EXIT_SCALE", "RELATIVE_FLOOR", "Fit", "Model", "mean_and_scale", "residuals", "targets_of"]
