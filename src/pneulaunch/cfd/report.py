"""What ``cfd post`` reports of a case: its figures, its cost, the solver's health and the
verification checks, in one mapping (the JSON of ``cfd post --json``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pneulaunch.cfd.metadata import CONFIG_FILE
from pneulaunch.cfd.post import CFDLaunch, read_launch, read_timing


def post_summary(case: str | Path, launch: CFDLaunch | None = None) -> dict[str, Any]:
    """What ``cfd post --json`` prints: :meth:`CFDLaunch.summary`, :func:`read_timing`, the
    solver's health (:class:`pneulaunch.cfd.log.SolverHealth`) and the checks of
    :func:`pneulaunch.cfd.verify.verification` (``verification``)."""
    from pneulaunch.cfd.verify import verification
    from pneulaunch.config import load_config
    from pneulaunch.simulation import simulate

    case = Path(case)
    launch = launch if launch is not None else read_launch(case)
    config = load_config(case / CONFIG_FILE)
    checks = verification(case, launch, config, simulate(config))
    return (
        launch.summary()
        | read_timing(case, launch)
        | {"solver_health": launch.health.summary(), "verification": checks}
    )
