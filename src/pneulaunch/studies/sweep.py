"""Sweeps: a full grid over one or more config keys, every design on the batch solver.

``sweep(config, [Range("tube.length", 0.4, 3.0, 27)])`` evaluates the grid (the first key
varies slowest) and reads off it what an engineer looks for:

- **the optimum** of a summary figure (by default the largest exit velocity) over the feasible
  designs: those that exit and meet every ``[optimize.constraints]``; and, **along each key**,
  the value at which the best design lies and whether that is an end of the range (the optimum
  lies beyond it: widen the range);
- **a barrel too long**: the designs whose robot was faster inside the tube than at its exit
  (``velocity_peaks_in_tube``; the summary's ``peak_velocity_m_s``). In a sweep of
  ``tube.length`` the optimum along it is the best length, and the longer tubes slow the robot.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pneulaunch.config import LaunchConfig
from pneulaunch.errors import ConfigError
from pneulaunch.keys import unit_of
from pneulaunch.studies.executor import Progress, evaluate
from pneulaunch.studies.result import StudyResult, common
from pneulaunch.studies.spec import Range, unique
from pneulaunch.studies.table import FIGURE_KEYS, mark_feasibility

MAX_DESIGNS = 10_000_000  # a grid larger than this is refused (its table alone would be GBs)


def grid(ranges: Sequence[Range]) -> dict[str, np.ndarray]:
    """The full grid of ``ranges`` as columns (the first key varies slowest).

    >>> grid([Range("a", 0.0, 1.0, 2), Range("b", 10.0, 30.0, 3)])["b"].tolist()
    [10.0, 20.0, 30.0, 10.0, 20.0, 30.0]
    """
    axes = [np.linspace(r.low, r.high, r.count) for r in ranges]
    points = np.array(list(itertools.product(*axes)), dtype=float).reshape(-1, len(ranges))
    return {r.key: points[:, j].copy() for j, r in enumerate(ranges)}


def check_goal(goal: str) -> None:
    """A sweep's goal is a numeric summary key."""
    if goal not in FIGURE_KEYS:
        raise ConfigError(
            f"--maximize/--minimize: must be a summary key such as exit_velocity_m_s, got {goal!r}"
        )


@dataclass
class SweepResult(StudyResult):
    """A grid's table (:class:`StudyResult`), its ranges and goal (``maximize`` ``goal``, or
    minimise it)."""

    ranges: tuple[Range, ...] = ()
    goal: str = "exit_velocity_m_s"
    maximize: bool = True
    kind = "sweep"

    def _score(self) -> np.ndarray:
        """The goal of each design as a value to maximise; -inf where infeasible or NaN."""
        values = self.table[self.goal].to_numpy(dtype=float)
        score = values if self.maximize else -values
        ok = self.table["feasible"].to_numpy() & np.isfinite(score)
        return np.where(ok, score, -np.inf)

    def optimum_index(self) -> int | None:
        """The row of the best feasible design, or None if none is feasible."""
        score = self._score()
        return int(np.argmax(score)) if np.isfinite(score).any() else None

    def along(self) -> dict[str, dict[str, Any]]:
        """For each key: the value of the best design, its place in the range (``at_bound``:
        ``lower``, ``upper`` or None inside), and the profile (the best over the other keys at
        each value of this one) as values and goals."""
        best = self.optimum_index()
        # the table is the grid in order (the first key slowest): one axis per key
        shape = tuple(r.count for r in self.ranges)
        score = self._score().reshape(shape)
        at = np.unravel_index(best, shape) if best is not None else None
        out = {}
        for j, r in enumerate(self.ranges):
            others = tuple(i for i in range(len(shape)) if i != j)
            top = score.max(axis=others) if others else score
            profile = [float(v if self.maximize else -v) if np.isfinite(v) else None for v in top]
            values = np.linspace(r.low, r.high, r.count)
            entry: dict[str, Any] = {
                "values": values.tolist(),
                "profile": profile,
                "best": None,
                "at_bound": None,
            }
            if at is not None:
                place = int(at[j])
                entry["best"] = float(values[place])
                entry["at_bound"] = "lower" if place == 0 else ("upper" if place == r.count - 1 else None)
            out[r.key] = entry
        return out

    def barrel(self) -> dict[str, Any]:
        """How many designs have a velocity that peaks inside the tube, and the first of them."""
        peaks = self.table["velocity_peaks_in_tube"].to_numpy()
        exited = self.table["exited"].to_numpy()
        out: dict[str, Any] = {
            "designs": int(peaks.sum()),
            "share_of_exited": float(peaks.sum() / max(1, exited.sum())),
        }
        if peaks.any():
            i = int(np.flatnonzero(peaks)[0])
            row = self.table.iloc[i]
            out["first"] = {
                **{r.key: float(row[r.key]) for r in self.ranges},
                "peak_velocity_m_s": float(row["peak_velocity_m_s"]),
                "peak_velocity_displacement_m": float(row["peak_velocity_displacement_m"]),
                "exit_velocity_m_s": float(row["exit_velocity_m_s"]),
            }
        return out

    def to_dict(self) -> dict[str, Any]:
        best = self.optimum_index()
        optimum = None
        if best is not None:
            row = self.table.iloc[best]
            optimum = {
                "design": {r.key: float(row[r.key]) for r in self.ranges},
                self.goal: float(row[self.goal]),
                "summary": {k: _plain(row[k]) for k in ("outcome", *FIGURE_KEYS, "velocity_peaks_in_tube")},
            }
        return {
            "varied": {
                r.key: {"low": r.low, "high": r.high, "count": r.count, "unit": unit_of(r.key)}
                for r in self.ranges
            },
            "goal": {"key": self.goal, "sense": "maximize" if self.maximize else "minimize"},
            "optimum": optimum,
            "along": self.along(),
            "velocity_peaks_in_tube": self.barrel(),
            "not_exited": int((~self.table["exited"]).sum()),
            "infeasible": int((self.table["exited"] & ~self.table["feasible"]).sum()),
            **self.run_info(),
        }

    def _plots(self, out: Path, units: str) -> dict[str, Path]:
        from pneulaunch.plotting import save_figure
        from pneulaunch.studies.plots import plot_sweep

        return {"plot": save_figure(plot_sweep(self, units), out / "sweep.png")}


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    return value


def sweep(
    config: LaunchConfig,
    ranges: Sequence[Range],
    *,
    goal: str = "exit_velocity_m_s",
    maximize: bool = True,
    executor: Any = None,
    progress: Progress | None = None,
) -> SweepResult:
    """Evaluate the full grid of ``ranges`` on ``config`` (see the module docstring)."""
    if not ranges:
        raise ConfigError("--vary: give at least one KEY=LO:HI:N")
    unique("--vary", [r.key for r in ranges])
    check_goal(goal)
    size = int(np.prod([r.count for r in ranges]))
    if size > MAX_DESIGNS:
        raise ConfigError(f"--vary: the grid has {size:,} designs; at most {MAX_DESIGNS:,}")
    start = time.perf_counter()
    table = mark_feasibility(config, evaluate(config, grid(ranges), executor, progress))
    return SweepResult(
        **common(config, table, time.perf_counter() - start, executor),
        ranges=tuple(ranges),
        goal=goal,
        maximize=maximize,
    )


__all__ = ["SweepResult", "grid", "sweep"]
