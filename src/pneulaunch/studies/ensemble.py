"""CFD ensembles: one OpenFOAM case per design of a grid, run at once here through foamlib's
asynchronous runner, or as a Slurm job array (:mod:`pneulaunch.studies.slurm`).

``write_ensemble`` writes ``ROOT/case_000``, ``ROOT/case_001``, ... (each ``cfd setup`` of one
design) and ``ROOT/ensemble.json`` (which design each case is). ``run_ensemble`` runs every case
here with ``pneulaunch cfd run CASE --np P`` (the staged driver of :func:`pneulaunch.cfd.run.run`)
as a command of a ``foamlib.AsyncFoamCase``: foamlib starts as many cases as its CPU cap allows
(``max_cpus``, default: the machine's cores; each case takes ``processes`` of them) and queues
the rest. Each case's end is recorded in its folder (``log.pneulaunch-sweep``, as a Slurm task
records it), so ``cfd sweep --collect`` reads either back.

``collect`` reads every case back (``cfd post``'s figures) beside the lumped model's launch of
the same design.
"""

from __future__ import annotations

import asyncio
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pneulaunch.config import LaunchConfig, apply_overrides, parse_config
from pneulaunch.errors import ConfigError, require
from pneulaunch.studies.spec import Range, unique
from pneulaunch.studies.sweep import grid

INDEX = "ensemble.json"
NOT_STARTED = ("pending", "not run")  # statuses of cases with nothing to read yet
FIGURES = ("outcome", "simulated_time_s", "exit_time_s", "exit_velocity_m_s", "peak_acceleration_m_s2")


def write_ensemble(
    config: LaunchConfig, ranges: Sequence[Range], root: str | Path, *, force: bool = False, **setup: Any
) -> list[Path]:
    """Write one case per design of the grid of ``ranges`` under ``root`` (``setup``: the
    options of :func:`pneulaunch.cfd.case.write_case`, e.g. ``resolution``), and the index."""
    from pneulaunch.cfd.case import write_case
    from pneulaunch.cfd.support import choked_until, refusal, unchoked_refusal
    from pneulaunch.output import write_json
    from pneulaunch.simulation import simulate

    unique("--vary", [r.key for r in ranges])
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    designs = grid(ranges)
    n = len(next(iter(designs.values())))
    base = config.to_dict()
    cases, index = [], []
    launches = []
    for i in range(n):  # every design checked before any case is written
        design = {key: float(values[i]) for key, values in designs.items()}
        launch = parse_config(apply_overrides(base, [f"{k}={v!r}" for k, v in design.items()]))
        lumped = simulate(launch)
        refused = refusal(launch) or (
            None if setup.get("allow_unchoked") else unchoked_refusal(choked_until(lumped))
        )
        if refused is not None:
            shown = ", ".join(f"{k}={v:.6g}" for k, v in design.items())
            raise ValueError(f"case_{i:03d} ({shown}): {refused}")
        launches.append((design, launch, lumped))
    for i, (design, launch, lumped) in enumerate(launches):
        case = root / f"case_{i:03d}"
        info = write_case(launch, case, force=force, lumped=lumped, **setup)
        cases.append(case)
        index.append({"case": case.name, "design": design, "valve_choked": info.choked_until is None})
    write_json(root / INDEX, {"config": config.name, "varied": [r.key for r in ranges], "cases": index})
    return cases


def read_index(root: str | Path) -> list[dict[str, Any]]:
    """The cases of an ensemble and their designs."""
    path = Path(root) / INDEX
    if not path.exists():
        raise ConfigError(f"{root}: no {INDEX}; write the ensemble with `pneulaunch cfd sweep`")
    return json.loads(path.read_text())["cases"]


def command(case: Path, processes: int, until: float | None) -> list[str]:
    """The command a case runs: this Python's ``pneulaunch cfd run``."""
    from pneulaunch.studies.slurm import run_arguments

    return [
        sys.executable,
        "-m",
        "pneulaunch",
        "cfd",
        "run",
        str(case.resolve()),
        *run_arguments(processes, until),
    ]


def run_ensemble(
    cases: Sequence[Path],
    *,
    processes: int = 1,
    max_cpus: int | None = None,
    until: float | None = None,
    done: Callable[[Path, str], None] | None = None,
) -> dict[str, str]:
    """Run every case concurrently here (module docstring); returns each case's status
    (``done``, or ``failed: ...`` with the end of its log), calling ``done(case, status)`` as
    each ends."""
    from pneulaunch.output import write_text
    from pneulaunch.studies.slurm import STATE

    foamlib = require("foamlib", "running CFD cases")
    runner = foamlib.AsyncFoamCase
    # foamlib keeps its CPU cap and the condition that enforces it on AsyncFoamCase itself; the
    # condition binds to the first event loop that waits on it, so each run gets a fresh one (a
    # second asyncio.run would fail otherwise)
    cap = foamlib.AsyncFoamCase.max_cpus
    if max_cpus is not None:
        foamlib.AsyncFoamCase.max_cpus = max_cpus
    statuses: dict[str, str] = {}

    async def one(case: Path) -> None:
        options: dict[str, Any] = {"cpus": processes, "log": "log.ensemble"}
        write_text(case / STATE, "running\n")
        try:
            await runner(case).run(command(case, processes, until), **options)
            status, state = "done", "done"
        except Exception as error:  # a failed case is reported; the others go on
            log = case / "log.ensemble"
            tail = log.read_text(errors="replace").strip().splitlines()[-3:] if log.exists() else []
            status = f"failed: {type(error).__name__}; " + " | ".join(tail)
            state = f"failed {type(error).__name__}"
        write_text(case / STATE, state + "\n")
        statuses[case.name] = status
        if done is not None:
            done(case, status)

    async def every() -> None:
        foamlib.AsyncFoamCase._cpus_cond = asyncio.Condition()
        await asyncio.gather(*(one(Path(c)) for c in cases))

    try:
        asyncio.run(every())
    finally:
        foamlib.AsyncFoamCase.max_cpus = cap
    return statuses


def collect(root: str | Path, statuses: dict[str, str] | None = None) -> Any:
    """One row a case: its design, run status, the CFD's figures (none for a case not started)
    and the lumped model's exit velocity and time for the same design (a pandas DataFrame)."""
    import pandas as pd

    from pneulaunch.cfd.metadata import CONFIG_FILE
    from pneulaunch.cfd.post import read_launch
    from pneulaunch.config import load_config
    from pneulaunch.designs import simulate_batch

    rows = []
    for entry in read_index(root):
        case = Path(root) / entry["case"]
        row: dict[str, Any] = {"case": entry["case"], **entry["design"]}
        row["status"] = (statuses or {}).get(entry["case"], "")
        row["valve_choked"] = entry.get("valve_choked")  # False: written with --allow-unchoked
        row |= {f"cfd_{key}": None for key in FIGURES}
        try:
            if row["status"] not in NOT_STARTED:
                summary = read_launch(case).summary()
                row |= {f"cfd_{key}": summary.get(key) for key in FIGURES}
        except (OSError, KeyError, ValueError) as error:
            row["status"] = row["status"] or f"unreadable: {error}"
        lumped = simulate_batch(load_config(case / CONFIG_FILE))
        row["lumped_exit_time_s"] = float(lumped.exit_time_s[0])
        row["lumped_exit_velocity_m_s"] = float(lumped.exit_velocity_m_s[0])
        rows.append(row)
    frame = pd.DataFrame(rows)
    return frame.replace({np.nan: None})


__all__ = ["collect", "read_index", "run_ensemble", "write_ensemble"]
