"""Design studies on the batch solver: sweeps, sensitivity, uncertainty, salvos, a report.

Each study builds its designs, evaluates them through an executor (:mod:`.executor`: in this
process, or on a dask cluster, with identical results) and returns a result with its table, its
figures and plots (:mod:`.result`). ``docs/studies.md`` describes each one and how to scale out.
"""

from pneulaunch.studies.executor import evaluate, executing
from pneulaunch.studies.spec import Distribution, Range, parse_distribution, parse_range
from pneulaunch.studies.sweep import SweepResult, sweep

__all__ = [
    "Distribution",
    "Range",
    "SweepResult",
    "evaluate",
    "executing",
    "parse_distribution",
    "parse_range",
    "sweep",
]
