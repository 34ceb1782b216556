"""Multi-objective fronts with pymoo's NSGA-II: exit velocity against peak acceleration and gas.

The three objectives are: maximize the exit velocity, minimize the peak acceleration and
minimize the gas drawn from the cylinder, over the design variables of ``[optimize]`` and
subject to its constraints (and to exiting the tube). pymoo handles constraints by
constrained domination, the multi-objective form of the feasibility rules.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pneulaunch.optimize.problem import DesignProblem
from pneulaunch.optimize.result import RunResult

OBJECTIVES = (
    ("exit_velocity_m_s", "exit velocity [m/s]", -1.0),  # maximised: pymoo minimises -v
    ("peak_acceleration_m_s2", "peak acceleration [m/s^2]", 1.0),
    ("gas_used_kg", "gas used [kg]", 1.0),
)
INFEASIBLE_OBJECTIVE = 1e9  # objectives of designs that do not exit (dominated anyway)
FIGURES = tuple(key for key, _, _ in OBJECTIVES)  # what the front reads of each batch


@dataclass
class ParetoResult(RunResult):
    """The non-dominated feasible designs, sorted by exit velocity (and the fields of
    :class:`~pneulaunch.optimize.result.RunResult`)."""

    designs: np.ndarray = field(default_factory=lambda: np.empty((0, 0)))  # (n, variables), SI
    objectives: dict[str, np.ndarray] = field(default_factory=dict)  # by OBJECTIVES key, natural signs
    reference: dict[str, float] | None = None  # the objectives of the reference design (the paper's)
    reference_design: dict[str, float] | None = None

    def to_dataframe(self) -> Any:
        """One row per front member: the design variables then the objectives (SI units)."""
        import pandas as pd

        columns = {name: self.designs[:, j] for j, name in enumerate(self.problem.names)}
        columns.update(self.objectives)
        return pd.DataFrame(columns)

    def bound_shares(self) -> dict[str, dict[str, float]]:
        """Each design variable's share of the front within 1 % of the range of its lower and of
        its upper bound (:func:`pneulaunch.keys.at_bound`)."""
        from pneulaunch.keys import at_bound

        shares = {}
        for j, name in enumerate(self.problem.names):
            lo, hi = self.problem.lower[j], self.problem.upper[j]
            sides = [at_bound(v, lo, hi) for v in self.designs[:, j]]
            n = max(1, len(sides))
            shares[name] = {side: sides.count(side) / n for side in ("lower", "upper")}
        return shares

    def at_bound(self) -> dict[str, str | None]:
        """Each design variable's bound where at least half of the front sits, else None."""
        return {
            name: next((side for side, share in shares.items() if share >= 0.5), None)
            for name, shares in self.bound_shares().items()
        }

    def warnings(self) -> list[str]:
        """The variables that half the front or more has at a bound, and which way to widen."""
        from pneulaunch.keys import bound_advice

        shares = self.bound_shares()
        return [
            f"{bound_advice(name, side)} ({shares[name][side]:.0%} of the front)"
            for name, side in self.at_bound().items()
            if side
        ]

    def to_dict(self) -> dict[str, Any]:
        return {
            "at_bound": self.at_bound(),
            "at_bound_share": self.bound_shares(),
            "warnings": self.warnings(),
            "front": self.to_dataframe().to_dict(orient="records"),
            "reference": self.reference,
            "reference_design": self.reference_design,
            **self.run_info(),
        }

    def save(self, directory: str | Path, units: str = "si") -> dict[str, Path]:
        """Write the front (CSV with units), a summary (JSON) and the plot (PNG, SI)."""
        return super().save(directory, units)

    def _save_into(self, out: Path, units: str) -> dict[str, Path]:
        from pneulaunch.keys import unit_of
        from pneulaunch.plotting import plot_pareto, save_figure

        paths = {"front": out / "pareto.csv", "summary": out / "pareto.json", "plot": out / "pareto.png"}
        frame = self.to_dataframe()
        units = {
            **{name: unit_of(name) for name in self.problem.names},
            **{k: label.split(" [")[1][:-1] for k, label, _ in OBJECTIVES},
        }
        frame.columns = [f"{c} [{units.get(c, '-')}]" for c in frame.columns]
        self._write_csv(frame, paths["front"])
        self._write_summary(paths["summary"])
        title = f"NSGA-II front: {len(frame)} designs, {self.evaluations} evaluations"
        save_figure(plot_pareto(self.objectives, self.reference, title), paths["plot"])
        return paths


def paper_reference(problem: DesignProblem) -> dict[str, float] | None:
    """The paper's optimum (Table 2, the ``minirobot`` preset) as a design of ``problem``, when
    the problem's variables are those of Table 1; else None."""
    from pneulaunch.config import TABLE_1_VARIABLES, load_config

    if set(problem.names) != set(TABLE_1_VARIABLES):
        return None
    paper = DesignProblem(load_config(preset="minirobot"), dict(TABLE_1_VARIABLES))
    return dict(zip(paper.names, paper.variables_of(paper.config).tolist(), strict=True))


def _feasible_front(problem: DesignProblem, designs: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The front's feasible designs, re-evaluated for their natural-sign objectives and sorted by
    exit velocity, with those objectives by key."""
    if not len(designs):
        return designs, {key: np.empty(0) for key, _, _ in OBJECTIVES}
    evaluation = problem.evaluate(designs, FIGURES)
    keep = evaluation.feasible
    batch_values = {key: getattr(evaluation.batch, key)[keep] for key, _, _ in OBJECTIVES}
    order = np.argsort(batch_values["exit_velocity_m_s"])
    return designs[keep][order], {key: values[order] for key, values in batch_values.items()}


def pareto_front(
    problem: DesignProblem,
    *,
    population: int = 100,
    generations: int = 100,
    seed: int = 0,
    reference_design: dict[str, float] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> ParetoResult:
    """Run NSGA-II and return the feasible non-dominated front.

    ``reference_design`` (variables by key, SI) is evaluated and reported next to the front,
    e.g. the paper's optimum. ``progress(generation, front size)`` is called per generation.
    """
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.callback import Callback
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    started = time.perf_counter()
    counter = {"evaluations": 0}

    class LaunchProblem(Problem):
        def __init__(self) -> None:
            n_constraints = 1 + sum(v is not None for v in problem.constraints.model_dump().values())
            super().__init__(
                n_var=problem.dimension,
                n_obj=len(OBJECTIVES),
                n_ieq_constr=n_constraints,
                xl=problem.lower,
                xu=problem.upper,
            )

        def _evaluate(self, x: np.ndarray, out: dict, *args: Any, **kwargs: Any) -> None:
            evaluation = problem.evaluate(x, FIGURES)
            counter["evaluations"] += len(x)
            batch = evaluation.batch
            columns = []
            for key, _, sign in OBJECTIVES:
                values = sign * getattr(batch, key)
                columns.append(np.where(batch.exited, values, INFEASIBLE_OBJECTIVE))
            out["F"] = np.column_stack(columns)
            out["G"] = np.column_stack(list(evaluation.violations.values()))
            # designs the config rejects violate everything
            out["G"][batch.outcome == "invalid"] = 10.0

    class Report(Callback):
        def notify(self, algorithm: Any) -> None:
            if progress is not None:
                progress(algorithm.n_gen, len(algorithm.opt))

    result = minimize(
        LaunchProblem(),
        NSGA2(pop_size=population),
        ("n_gen", generations),
        seed=seed,
        callback=Report(),
        verbose=False,
    )
    designs = np.empty((0, problem.dimension)) if result.X is None else np.atleast_2d(result.X)
    designs, objectives = _feasible_front(problem, designs)
    reference = None
    if reference_design is not None:
        x = np.array([[reference_design[name] for name in problem.names]])
        ref = problem.evaluate(x, FIGURES).batch
        reference = {key: float(getattr(ref, key)[0]) for key, _, _ in OBJECTIVES}
    return ParetoResult(
        problem=problem,
        designs=designs,
        objectives=objectives,
        reference=reference,
        reference_design=reference_design,
        evaluations=counter["evaluations"],
        generations=generations,
        wall_time_s=time.perf_counter() - started,
        seed=seed,
    )
