"""Design optimization: the paper's PSO, scipy's differential evolution, NSGA-II fronts.

>>> config = pneulaunch.load_config(preset="minirobot")            # doctest: +SKIP
>>> result = pneulaunch.optimize.optimize(config, generations=100)  # doctest: +SKIP
>>> result.best, result.objective, result.summary["exit_velocity_m_s"]  # doctest: +SKIP
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pneulaunch.config import LaunchConfig
from pneulaunch.optimize.problem import DesignProblem, best_index, better, ranking_value
from pneulaunch.optimize.pso import SwarmState, run_pso
from pneulaunch.optimize.result import RunResult
from pneulaunch.result import Result

__all__ = ["DesignProblem", "OptimizationResult", "RunResult", "optimize"]


@dataclass
class OptimizationResult(RunResult):
    """The outcome of an optimization run (and the fields of :class:`RunResult`).

    ``best`` maps each design variable (config key) to its optimal value in SI units;
    ``summary`` is the reference integrator's summary of the best design (the keys of
    ``simulate --json``); ``history`` has one entry per generation.
    """

    algorithm: str = "pso"
    best: dict[str, float] = field(default_factory=dict)
    objective: float | None = None
    violation: float = 0.0
    history: dict[str, list[float]] = field(default_factory=dict)
    best_result: Result | None = None
    start_result: Result | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def feasible(self) -> bool:
        return self.violation <= 0.0

    @property
    def summary(self) -> dict[str, Any]:
        assert self.best_result is not None
        return self.best_result.summary

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the contract of ``optimize --json``."""
        return {
            "algorithm": self.algorithm,
            "best": self.best,
            "objective": self.objective,
            "objective_name": self.problem.objective_name,
            "feasible": self.feasible,
            "violation": self.violation,
            "bounds": {
                name: [float(lo), float(hi)]
                for name, lo, hi in zip(
                    self.problem.names, self.problem.lower, self.problem.upper, strict=True
                )
            },
            "at_bound": self.at_bound(),
            "warnings": self.warnings(),
            "summary": self.summary,
            "start_summary": self.start_result.summary if self.start_result else None,
            **self.run_info(),
            **self.extra,
        }

    def at_bound(self) -> dict[str, str | None]:
        """Each design variable's place at the optimum: ``"lower"`` or ``"upper"`` within 1 % of
        the range of that bound, else None (:func:`pneulaunch.keys.at_bound`)."""
        from pneulaunch.keys import at_bound

        names, lower, upper = self.problem.names, self.problem.lower, self.problem.upper
        return {n: at_bound(self.best[n], lo, hi) for n, lo, hi in zip(names, lower, upper, strict=True)}

    def warnings(self) -> list[str]:
        """What a reader of the optimum should know: variables at their bounds, and a velocity
        that peaks inside the tube (the tube is longer than the launch can use)."""
        from pneulaunch.keys import bound_advice

        found = [bound_advice(name, side) for name, side in self.at_bound().items() if side]
        summary = self.best_result.summary if self.best_result is not None else {}
        if summary.get("velocity_peaks_in_tube"):
            s = summary
            shorter = s["final_displacement_m"] - s["peak_velocity_displacement_m"]
            found.append(
                f"the optimum's velocity peaks inside the tube: {s['peak_velocity_m_s']:.4g} m/s at "
                f"{s['peak_velocity_displacement_m']:.4g} m of travel, {s['exit_velocity_m_s']:.4g} m/s at "
                f"the muzzle (a tube about {shorter:.3g} m "
                "shorter would let the robot out near its peak)"
            )
        return found

    def history_frame(self) -> Any:
        """The convergence history as a pandas DataFrame (one row per generation)."""
        import pandas as pd

        return pd.DataFrame(self.history)

    def save(self, directory: str | Path, units: str = "si") -> dict[str, Path]:
        """Write summary (JSON), convergence (CSV, PNG), best vs start (PNG) and the best config."""
        return super().save(directory, units)

    def _save_into(self, out: Path, units: str) -> dict[str, Path]:
        from pneulaunch.output import write_text
        from pneulaunch.plotting import plot_comparison, plot_convergence, save_figure

        assert self.best_result is not None and self.start_result is not None
        paths = {
            "summary": out / "summary.json",
            "convergence_csv": out / "convergence.csv",
            "convergence_plot": out / "convergence.png",
            "comparison_plot": out / "comparison.png",
            "best_config": out / "best_config.toml",
        }
        self._write_summary(paths["summary"])
        frame = self.history_frame()
        unit = "[" + self.problem.objective_label.rsplit("[", 1)[-1]
        frame = frame.rename(
            columns={
                "best_objective": f"best_objective {unit}",
                "mean_objective": f"mean_objective {unit}",
                "best_violation": "best_violation [-]",
                "feasible_fraction": "feasible_fraction [-]",
                "generation": "generation [-]",
                "evaluations": "evaluations [-]",
            }
        )
        self._write_csv(frame, paths["convergence_csv"])
        title = f"{self.algorithm.upper()} convergence, {self.evaluations} evaluations"
        save_figure(
            plot_convergence(self.history, self.problem.objective_label, title), paths["convergence_plot"]
        )
        labels = ["starting design", f"{self.algorithm.upper()} optimum"]
        runs = [self.start_result.histories, self.best_result.histories]
        save_figure(plot_comparison(runs, labels, units=units), paths["comparison_plot"])
        write_text(paths["best_config"], self.best_result.config.to_toml())
        return paths


def _finish(
    algorithm: str,
    problem: DesignProblem,
    x_best: np.ndarray,
    objective: float,
    violation: float,
    evaluations: int,
    generations: int,
    started: float,
    seed: int,
    history: dict[str, list[float]],
    extra: dict[str, Any] | None = None,
) -> OptimizationResult:
    from pneulaunch.simulation import simulate

    best_config = problem.config_for(x_best)
    best_config = best_config.model_copy(update={"name": f"{problem.config.name}-optimum"})
    return OptimizationResult(
        algorithm=algorithm,
        problem=problem,
        best={name: float(value) for name, value in zip(problem.names, x_best, strict=True)},
        objective=float(objective) if violation <= 0 and np.isfinite(objective) else None,
        violation=float(violation),
        evaluations=evaluations,
        generations=generations,
        wall_time_s=time.perf_counter() - started,
        seed=seed,
        history=history,
        best_result=simulate(best_config),
        start_result=simulate(problem.config),
        extra=extra or {},
    )


def optimize(
    config: LaunchConfig,
    *,
    algorithm: str | None = None,
    particles: int | None = None,
    generations: int | None = None,
    seed: int | None = None,
    objective: str | None = None,
    checkpoint: Path | None = None,
    resume: bool = False,
    progress: Callable[[int, float | None, float], None] | None = None,
) -> OptimizationResult:
    """Optimize the design variables of ``config.optimize`` on its launcher.

    Keyword arguments override the ``[optimize]`` table. ``progress(generation, best
    objective or None, best violation)`` is called once per generation. ``checkpoint`` and
    ``resume`` apply to the PSO.
    """
    settings = config.optimize
    updates = {
        k: v
        for k, v in {
            "algorithm": algorithm,
            "particles": particles,
            "generations": generations,
            "seed": seed,
            "objective": objective,
        }.items()
        if v is not None
    }
    if updates:
        from pneulaunch.config import parse_config

        data = config.to_dict()
        data["optimize"] = {**data.get("optimize", {}), **updates}
        config = parse_config(data)
        settings = config.optimize
    problem = DesignProblem(config)
    started = time.perf_counter()
    if settings.algorithm == "de":
        return _run_de(problem, started, progress)

    resumed_from = 0

    def report(state: SwarmState) -> None:
        nonlocal resumed_from
        if resume and not resumed_from:
            resumed_from = state.generation  # the first report is the checkpoint's state
        if progress is not None:
            k = best_index(state.best_f, state.best_g)
            best = float(state.best_f[k]) if state.best_g[k] <= 0 else None
            progress(state.generation, best, float(state.best_g[k]))

    import contextlib

    from pneulaunch.output import writing

    holding = writing(checkpoint.parent) if checkpoint is not None else contextlib.nullcontext()
    with holding:  # one run at a time into a checkpoint's folder
        state = run_pso(problem, settings, checkpoint=checkpoint, resume=resume, progress=report)
    k = best_index(state.best_f, state.best_g)
    return _finish(
        "pso",
        problem,
        state.best_x[k],
        state.best_f[k],
        state.best_g[k],
        state.evaluations,
        state.generation,
        started,
        settings.seed,
        state.history,
        extra={"resumed_from_generation": resumed_from} if resume else None,
    )


def _run_de(
    problem: DesignProblem, started: float, progress: Callable[[int, float | None, float], None] | None
) -> OptimizationResult:
    """scipy's differential evolution on the same problem, for cross-checking the swarm.

    Constraints enter through Deb's parameterless ranking (:func:`.problem.ranking_value`),
    which makes DE's one-to-one selection follow the same feasibility rules. The population
    is ``particles`` designs (popsize = particles / dimension), evaluated in one batch.
    """
    from scipy.optimize import differential_evolution

    settings = problem.config.optimize
    history: dict[str, list[float]] = {k: [] for k in ("generation", "best_objective", "best_violation")}
    evaluations = 0
    best: dict[str, Any] = {"f": np.inf, "g": np.inf, "x": None}

    def fitness(x_columns: np.ndarray) -> np.ndarray:
        nonlocal evaluations
        x = np.atleast_2d(x_columns.T)
        result = problem.evaluate(x)
        evaluations += len(x)
        k = best_index(np.nan_to_num(result.objective, nan=np.inf), result.violation)
        challenger = (np.array([result.objective[k]]), np.array([result.violation[k]]))
        if best["x"] is None or better(*challenger, np.array([best["f"]]), np.array([best["g"]]))[0]:
            best.update(f=result.objective[k], g=result.violation[k], x=x[k].copy())
        return ranking_value(result.objective, result.violation)

    generation = 0

    def callback(intermediate_result: Any) -> None:  # scipy passes the result by this name
        nonlocal generation
        generation += 1
        history["generation"].append(generation)
        history["best_objective"].append(float(best["f"]) if best["g"] <= 0 else float("nan"))
        history["best_violation"].append(float(best["g"]))
        if progress is not None:
            progress(generation, float(best["f"]) if best["g"] <= 0 else None, float(best["g"]))

    popsize = max(1, settings.particles // problem.dimension)
    solution = differential_evolution(
        fitness,
        list(zip(problem.lower, problem.upper, strict=True)),
        maxiter=settings.generations,
        popsize=popsize,
        tol=0.0,
        atol=0.0,
        rng=np.random.default_rng(settings.seed),
        polish=False,
        updating="deferred",
        vectorized=True,
        callback=callback,
    )
    x_best = best["x"] if best["x"] is not None else solution.x
    return _finish(
        "de",
        problem,
        x_best,
        best["f"],
        best["g"],
        evaluations,
        generation,
        started,
        settings.seed,
        history,
        extra={"message": str(solution.message)},
    )
