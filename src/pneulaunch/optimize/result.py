"""What every optimization run returns: the problem, the cost, the seed, and how it is saved."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pneulaunch.optimize.problem import DesignProblem
from pneulaunch.summary import json_safe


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

    def save(self, directory: str | Path, units: str = "si") -> dict[str, Path]:
        """Write the run's files into ``directory``, holding it against other runs
        (:func:`pneulaunch.output.writing`), each file atomically; returns the paths by kind.
        Files are SI; ``units`` is that of the launch plots."""
        from pneulaunch.output import writing

        with writing(directory) as out:
            return self._save_into(out, units)

    def _save_into(self, out: Path, units: str) -> dict[str, Path]:
        raise NotImplementedError

    def _write_summary(self, path: Path) -> Path:
        """Write :meth:`to_dict` as indented JSON (no NaN: a design that did not exit is null)."""
        from pneulaunch.output import write_json

        return write_json(path, json_safe(self.to_dict()))

    @staticmethod
    def _write_csv(frame: Any, path: Path) -> Path:
        """A table as CSV (10 significant digits), atomically."""
        from pneulaunch.output import write_csv

        return write_csv(path, frame)
