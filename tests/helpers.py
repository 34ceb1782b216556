"""Helpers of the tests (and of benchmarks/, which loads this file): random designs within the
envelope over which the batch solver is checked, and its comparison with the reference."""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from pneulaunch.config import LaunchConfig, parse_config
from pneulaunch.designs import simulate_batch
from pneulaunch.errors import ConfigError
from pneulaunch.overrides import with_values

# The envelope over which the batch solver is checked against the reference (SI): wide
# around the minirobot launcher, through every regime (stalls, stick-slip, deep launches).
VALIDATION_BOUNDS: dict[str, tuple[float, float]] = {
    "cylinder.pressure": (0.8e6, 5e6),
    "cylinder.volume": (5e-3, 60e-3),
    "valve.area": (1e-5, 4e-4),
    "valve.opening_time": (1e-3, 0.1),
    "valve.discharge_coefficient": (0.4, 0.9),
    "tube.dead_volume": (5e-4, 2e-2),
    "robot.mass": (1.0, 20.0),
    "robot.seal_friction": (0.0, 2000.0),
    "environment.depth": (0.0, 30.0),
    "leakage.gap_flow_coefficient": (0.0, 1.0),
}


def random_designs(
    n: int, seed: int, bounds: Mapping[str, tuple[float, float]] | None = None
) -> dict[str, np.ndarray]:
    """``n`` designs drawn uniformly within ``bounds`` (default :data:`VALIDATION_BOUNDS`)."""
    rng = np.random.default_rng(seed)
    return {key: rng.uniform(low, high, n) for key, (low, high) in (bounds or VALIDATION_BOUNDS).items()}


def design_config(data: dict[str, Any], designs: Mapping[str, np.ndarray], i: int) -> LaunchConfig:
    """The validated config of design ``i`` on top of the config mapping ``data``."""
    values = {tuple(key.split(".", 1)): float(column[i]) for key, column in designs.items()}
    return parse_config(with_values(data, values))


def compare_with_reference(config: LaunchConfig, designs: Mapping[str, np.ndarray]) -> dict[str, Any]:
    """Evaluate ``designs`` with both paths and report their agreement and speed.

    Returns the number of designs and of exits, outcome mismatches (and their indices), the
    largest and median relative errors of exit velocity and exit time, and the wall time per
    design of each path [us]. The reference runs without dense histories.
    """
    from pneulaunch.simulation import simulate

    n = len(next(iter(designs.values())))
    start = time.perf_counter()
    batch = simulate_batch(config, designs)
    batch_time = time.perf_counter() - start

    data = config.to_dict()
    data["solver"]["output_interval"] = config.solver.max_time  # summaries only
    outcomes = np.empty(n, dtype=object)
    v_ref, t_ref = np.full(n, np.nan), np.full(n, np.nan)
    start = time.perf_counter()
    for i in range(n):
        try:
            result = simulate(design_config(data, designs, i))
        except ConfigError:
            outcomes[i] = "invalid"
            continue
        outcomes[i] = str(result.outcome)
        if result.exited:
            v_ref[i] = result.summary["exit_velocity_m_s"]
            t_ref[i] = result.summary["exit_time_s"]
    reference_time = time.perf_counter() - start
    same = outcomes == batch.outcome
    both = (outcomes == "exited") & batch.exited
    dv = np.abs(batch.exit_velocity_m_s[both] / v_ref[both] - 1)
    dt = np.abs(batch.exit_time_s[both] / t_ref[both] - 1)
    return {
        "designs": n,
        "exited": int(both.sum()),
        "outcome_mismatches": int((~same).sum()),
        "max_rel_error_exit_velocity": float(dv.max()) if dv.size else 0.0,
        "max_rel_error_exit_time": float(dt.max()) if dt.size else 0.0,
        "median_rel_error_exit_velocity": float(np.median(dv)) if dv.size else 0.0,
        "batch_us_per_design": batch_time / n * 1e6,
        "reference_us_per_design": reference_time / n * 1e6,
        "mismatch_indices": np.flatnonzero(~same).tolist(),
    }


def cfd_case(case: Any, setup: list[str], until: float) -> Any:
    """A CFD case folder set up with ``pneulaunch cfd setup --case CASE SETUP...`` and run to
    ``until`` [s] (the CLI as a user runs it; asserts both succeed)."""
    from typer.testing import CliRunner

    from pneulaunch.cli import app

    runner = CliRunner()
    result = runner.invoke(app, ["cfd", "setup", "--case", str(case), *setup])
    assert result.exit_code == 0, result.output
    result = runner.invoke(app, ["cfd", "run", str(case), "--until", str(until)])
    assert result.exit_code == 0, result.output
    return case
