"""A design problem: variables with bounds, an objective, constraints; evaluated in batches.

In the spirit of pymoo's Problem: ``evaluate(X)`` takes a population matrix (one design per
row, one variable per column, SI units) and returns objective values and constraint
violations, computed by the compiled batch solver in one call.

Constraints are handled by feasibility rules (Deb, 2000, *Comput. Methods Appl. Mech. Engrg.*
186): a feasible design beats an infeasible one, two infeasible designs compare by their total
violation, two feasible ones by their objective. There are no penalty weights to tune. Each
violation is normalised by its limit, so they add up without units. A design whose robot does
not leave the tube violates the implicit constraint "exit" by 1 + (remaining travel / tube
length), more than any exited design violates anything, and it still tells the swarm which
non-exiting designs are closer to exiting.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from pneulaunch.config import ConstraintsConfig, LaunchConfig, parse_config
from pneulaunch.designs import DesignSpace
from pneulaunch.keys import resolve_bounds
from pneulaunch.overrides import with_values
from pneulaunch.solvers.batch import BatchResult

INVALID_VIOLATION = 10.0  # a design the config validation rejects: worse than any other
OBJECTIVE_LABELS = {
    "paper": "-v_exit + alpha * peak acceleration [m/s]",
    "max_exit_velocity": "-v_exit [m/s]",
    "min_gas_used": "gas used [kg]",
    "min_peak_acceleration": "peak acceleration [m/s^2]",
}
# the summary figures each objective reads (objective_values)
OBJECTIVE_FIGURES = {
    "paper": ("exit_velocity_m_s", "peak_acceleration_m_s2"),
    "max_exit_velocity": ("exit_velocity_m_s",),
    "min_gas_used": ("gas_used_kg",),
    "min_peak_acceleration": ("peak_acceleration_m_s2",),
}
# the summary figures each constraint reads (constraint_violations)
CONSTRAINT_FIGURES = {
    "exit": ("final_displacement_m",),
    "min_exit_velocity": ("exit_velocity_m_s",),
    "max_acceleration": ("peak_acceleration_m_s2",),
    "max_tube_pressure": ("peak_tube_pressure_pa",),
    "min_cylinder_pressure": ("final_cylinder_pressure_pa",),
}


def objective_values(name: str, batch: BatchResult, alpha: float) -> np.ndarray:
    """Objective of each design of a batch, to be minimised (NaN where the robot did not exit).

    ``paper``: eq. (22) of the paper read as f = -v_exit + alpha * max(dv/dt), alpha [s]
    (the printed min f = v_d - alpha dv_d/dt contradicts the stated aim of a high exit velocity
    with the least acceleration; see docs/physics.md, errata).
    """
    v = batch.exit_velocity_m_s
    if name == "paper":
        return -v + alpha * batch.peak_acceleration_m_s2
    if name == "max_exit_velocity":
        return -v
    if name == "min_gas_used":
        return np.where(batch.exited, batch.gas_used_kg, np.nan)
    if name == "min_peak_acceleration":
        return np.where(batch.exited, batch.peak_acceleration_m_s2, np.nan)
    raise ValueError(f"unknown objective {name!r}")


def constraint_violations(
    figures: Mapping[str, Any], exited: Any, constraints: ConstraintsConfig, tube_length: Any
) -> dict[str, np.ndarray]:
    """Each constraint's violation (>= 0, normalised by its limit; 0 where met) by name, from
    summary figures (a batch's ``figures`` or a study's table) of designs whose ``exited`` mask
    is given, for tubes of ``tube_length`` [m] (a scalar or one per design).

    ``exit`` is always there: 1 + the share of the tube left to travel where the robot did not
    leave it (module docstring); the others are those of ``[optimize.constraints]`` that are set.
    """

    def column(key: str) -> np.ndarray:
        return np.nan_to_num(np.asarray(figures[key], dtype=float), nan=0.0)

    exited = np.asarray(exited, dtype=bool)
    travel = column("final_displacement_m")
    out = {"exit": np.where(exited, 0.0, 1.0 + np.clip(1.0 - travel / np.asarray(tube_length), 0.0, 1.0))}
    c = constraints
    if c.min_exit_velocity is not None:
        out["min_exit_velocity"] = np.maximum(0.0, c.min_exit_velocity - column("exit_velocity_m_s")) / (
            c.min_exit_velocity
        )
    if c.max_acceleration is not None:
        a = column("peak_acceleration_m_s2")
        out["max_acceleration"] = np.maximum(0.0, a - c.max_acceleration) / c.max_acceleration
    if c.max_tube_pressure is not None:
        p = column("peak_tube_pressure_pa")
        out["max_tube_pressure"] = np.maximum(0.0, p - c.max_tube_pressure) / c.max_tube_pressure
    if c.min_cylinder_pressure is not None:
        left = np.asarray(figures["final_cylinder_pressure_pa"], dtype=float)
        out["min_cylinder_pressure"] = (
            np.maximum(0.0, c.min_cylinder_pressure - left) / c.min_cylinder_pressure
        )
    return out


def problem_figures(objective: str, constraints: ConstraintsConfig) -> tuple[str, ...]:
    """The summary figures that an objective and constraints read, and nothing else: what the
    batch solver computes for an optimizer."""
    names = ["exit", *(name for name, limit in constraints.model_dump().items() if limit is not None)]
    wanted = [*OBJECTIVE_FIGURES[objective], *(key for name in names for key in CONSTRAINT_FIGURES[name])]
    return tuple(dict.fromkeys(wanted))


@dataclass
class Evaluation:
    """Objectives and constraint violations of a population (rows in the order of X)."""

    objective: np.ndarray  # NaN where not exited
    violation: np.ndarray  # total, >= 0; 0 means feasible
    violations: dict[str, np.ndarray]  # by constraint name
    batch: BatchResult

    @property
    def feasible(self) -> np.ndarray:
        return self.violation <= 0.0


def better(f_a: np.ndarray, g_a: np.ndarray, f_b: np.ndarray, g_b: np.ndarray) -> np.ndarray:
    """Elementwise: is (objective f_a, violation g_a) better than (f_b, g_b) by feasibility rules?"""
    both_feasible = (g_a <= 0) & (g_b <= 0)
    return np.where(
        both_feasible,
        f_a < f_b,
        np.where((g_a <= 0) | (g_b <= 0), g_a <= 0, g_a < g_b),
    )


def best_index(f: np.ndarray, g: np.ndarray) -> int:
    """Index of the best of a population by feasibility rules (first of equals)."""
    feasible = g <= 0
    if feasible.any():
        return int(np.flatnonzero(feasible)[np.argmin(f[feasible])])
    return int(np.argmin(g))


def ranking_value(f: np.ndarray, g: np.ndarray) -> np.ndarray:
    """One number that orders designs as the feasibility rules do (Deb's parameterless form).

    Feasible: the objective; infeasible: a constant above any feasible objective plus the
    violation. Used where an algorithm wants a single scalar (scipy's differential evolution).
    """
    return np.where(g <= 0, f, 1e9 + g)


class DesignProblem:
    """The design problem of a config's ``[optimize]`` table on top of its launcher.

    ``variables`` default to the config's (Table 1 when not given); every bound is validated as
    the value of its config key, so units and allowed ranges are those of the key.
    """

    def __init__(self, config: LaunchConfig, variables: dict[str, tuple[Any, Any]] | None = None) -> None:
        self.config = config
        settings = config.optimize
        self.objective_name = settings.objective
        self.alpha = settings.alpha
        self.constraints = settings.constraints
        raw = variables if variables is not None else settings.variables
        self.names = list(raw)
        bounds = [self._resolve_bounds(key, pair) for key, pair in raw.items()]
        self.lower = np.array([b[0] for b in bounds])
        self.upper = np.array([b[1] for b in bounds])
        self.space = DesignSpace(config, self.names)  # the base parameters, resolved once a run
        self.figures = problem_figures(self.objective_name, self.constraints)

    def _resolve_bounds(self, key: str, pair: tuple[Any, Any]) -> tuple[float, float]:
        return resolve_bounds(self.config, key, pair, f"optimize.variables.{key}")

    @property
    def dimension(self) -> int:
        return len(self.names)

    @property
    def objective_label(self) -> str:
        return OBJECTIVE_LABELS[self.objective_name]

    def designs(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """A population matrix as the ``{key: column}`` mapping of the batch solver."""
        x = np.atleast_2d(x)
        return {name: x[:, j] for j, name in enumerate(self.names)}

    def evaluate(self, x: np.ndarray, figures: Iterable[str] = ()) -> Evaluation:
        """Objectives and violations of every row of ``x`` (SI units); the batch holds the
        figures they read (:attr:`figures`) and ``figures``."""
        # rows stay within the bounds validated in __init__, so the batch need not re-check them
        wanted = (*self.figures, *figures)
        batch = self.space.simulate(self.designs(x), check_ranges=False, figures=wanted)
        f = objective_values(self.objective_name, batch, self.alpha)
        violations = self._violations(batch)
        total = np.sum(list(violations.values()), axis=0)
        invalid = batch.outcome == "invalid"
        total = np.where(invalid, INVALID_VIOLATION, total)
        return Evaluation(
            objective=np.where(total > 0, np.nan, f), violation=total, violations=violations, batch=batch
        )

    def _violations(self, batch: BatchResult) -> dict[str, np.ndarray]:
        return constraint_violations(batch.figures, batch.exited, self.constraints, self.config.tube.length)

    def config_for(self, x: np.ndarray) -> LaunchConfig:
        """The full, validated config of one design (a row of the variables)."""
        values = {key.path: float(value) for key, value in zip(self.space.keys, x, strict=True)}
        return parse_config(with_values(self.config.to_dict(), values))

    def variables_of(self, config: LaunchConfig) -> np.ndarray:
        """The design variables of a config (for example the starting design)."""
        return np.array([float(_get(config, name)) for name in self.names])


def _get(config: LaunchConfig, key: str) -> Any:
    table, _, name = key.partition(".")
    return getattr(getattr(config, table), name)
