"""What every optimization run returns: the problem, the cost, the seed, and how it is saved."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pneulaunch.optimize.problem import DesignProblem


@dataclass
class RunResult:
    """The fields an optimization (:class:`~pneulaunch.optimize.OptimizationResult`) and a
    front (:class:`~pneulaunch.optimize.pareto.ParetoResult`) share.

    ``evaluations``: designs evaluated; ``generations`` run; ``wall_time_s`` [s] from the
    start to the end of the search; ``seed`` of the random generator.
    """

    problem: DesignProblem
    evaluations: int
    generations: int
    wall_time_s: float
    seed: int

    def run_info(self) -> dict[str, Any]:
        """The cost and the seed, JSON-ready (the tail of every ``--json`` of an optimizer)."""
        return {
            "evaluations": self.evaluations,
            "generations": self.generations,
            "wall_time_s": self.wall_time_s,
            "seed": self.seed,
        }

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary; subclasses put their own keys first."""
        return self.run_info()

    @staticmethod
    def _folder(directory: str | Path) -> Path:
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        return out

    def _write_summary(self, path: Path) -> Path:
        """Write :meth:`to_dict` as indented JSON (no NaN: a design that did not exit is null)."""
        path.write_text(json.dumps(self.to_dict(), indent=2, allow_nan=False) + "\n", encoding="utf-8")
        return path
