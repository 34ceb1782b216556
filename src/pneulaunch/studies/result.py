"""What every study returns: its table, its cost, where it ran, and how it is saved."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pneulaunch.summary import json_safe

if TYPE_CHECKING:
    import pandas as pd

    from pneulaunch.config import LaunchConfig


@dataclass
class StudyResult:
    """The fields every study shares.

    ``table``: one row a design (:func:`pneulaunch.studies.table.table_of`); ``wall_time_s``
    [s] of the evaluation; ``executor`` (``local`` or ``dask``) and its ``workers`` (kernel
    threads or dask worker threads).
    """

    config: LaunchConfig
    table: pd.DataFrame
    wall_time_s: float
    executor: str
    workers: int
    extra: dict[str, Any] = field(default_factory=dict)

    kind = "study"  # the file stem: sweep, sensitivity, uncertainty, salvo

    def counts(self) -> dict[str, int]:
        """How many designs, and of them how many ended each way."""
        outcomes = self.table["outcome"].value_counts()
        return {"designs": len(self.table), **{str(k): int(v) for k, v in outcomes.items()}}

    def run_info(self) -> dict[str, Any]:
        """The cost and where it ran, JSON-ready (the tail of every study's ``--json``)."""
        return {
            "config": self.config.name,
            "counts": self.counts(),
            "wall_time_s": self.wall_time_s,
            "executor": self.executor,
            "workers": self.workers,
        }

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary; each study puts its own keys first."""
        return self.run_info()

    def save(self, directory: str | Path, units: str = "si") -> dict[str, Path]:
        """Write the study's table (CSV, SI), its summary (JSON) and plots (PNG, in ``units``)
        into ``directory``, holding it against other runs; returns the paths by kind."""
        from pneulaunch.output import write_csv, write_json, writing

        with writing(directory) as out:
            paths = {
                "table": write_csv(out / f"{self.kind}.csv", self.table),
                "summary": write_json(out / f"{self.kind}.json", json_safe(self.to_dict())),
            }
            paths.update(self._plots(out, units))
        return paths

    def _plots(self, out: Path, units: str) -> dict[str, Path]:
        return {}


def common(config: LaunchConfig, table: pd.DataFrame, wall_time_s: float, executor: Any) -> dict[str, Any]:
    """The :class:`StudyResult` fields of a study run on ``executor`` (None: local)."""
    from pneulaunch.studies.executor import LocalExecutor

    executor = executor or LocalExecutor()
    return {
        "config": config,
        "table": table,
        "wall_time_s": wall_time_s,
        "executor": executor.name,
        "workers": executor.workers,
    }


__all__ = ["StudyResult", "common"]
