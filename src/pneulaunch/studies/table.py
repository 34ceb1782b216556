"""A study's table: one row a design, its varied keys (SI) then the summary keys of the JSON
contract (``simulate --json``), and what the studies read off it (feasibility, a figure with
its no-exit value)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from pneulaunch.summary import BALANCE_KEYS, COAST_KEYS, FIGURE_KEYS, velocity_peaks_in_tube

if TYPE_CHECKING:
    import pandas as pd

    from pneulaunch.config import LaunchConfig
    from pneulaunch.solvers.batch import BatchResult

# The balances (BALANCE_KEYS) are the reference integrator's check of itself; the batch solver
# does not compute them, so a study's table has every other summary key (FIGURE_KEYS).
TEXT_KEYS = ("outcome", "reason", "gas_limit", "cylinder_phase_at_exit")


def reasons(result: BatchResult) -> list[str]:
    """A one-line reason per design, in the words of the reference solver's where they agree."""
    x = result.final_displacement_m
    out = []
    for i, outcome in enumerate(result.outcome):
        if outcome == "exited":
            out.append("robot left the tube")
        elif outcome == "invalid":
            out.append(result.errors.get(i, "invalid design"))
        elif outcome == "stalled":
            out.append(f"the robot did not leave the tube: stopped at x = {x[i]:.4g} m")
        elif outcome == "gas_limit":
            out.append(f"the real gas reached a limit of its model ({result.gas_limit[i]})")
        else:
            out.append(f"integrator failed at t = {result.final_time_s[i]:.6g} s")
    return out


def table_of(result: BatchResult) -> pd.DataFrame:
    """The study table of a batch: the varied keys, then ``outcome``, ``exited``, ``reason``,
    ``gas_limit``, every summary figure (SI, NaN where it does not apply),
    ``cylinder_phase_at_exit`` and ``velocity_peaks_in_tube``."""
    import pandas as pd

    columns: dict[str, Any] = dict(result.designs)
    columns["outcome"] = result.outcome
    columns["exited"] = result.exited
    columns["reason"] = reasons(result)
    columns["gas_limit"] = result.gas_limit
    for key in FIGURE_KEYS:
        columns[key] = result.figures[key]
    columns["cylinder_phase_at_exit"] = result.cylinder_phase_at_exit
    columns["velocity_peaks_in_tube"] = velocity_peaks_in_tube(
        result.figures["exit_velocity_m_s"], result.figures["peak_velocity_m_s"]
    )
    return pd.DataFrame(columns)


def tube_lengths(config: LaunchConfig, table: pd.DataFrame) -> np.ndarray:
    """Each design's tube length [m] (varied, or the config's)."""
    if "tube.length" in table:
        return table["tube.length"].to_numpy(dtype=float)
    return np.full(len(table), config.tube.length)


def mark_feasibility(config: LaunchConfig, table: pd.DataFrame) -> pd.DataFrame:
    """``table`` with ``feasible`` (exited and meeting every ``[optimize.constraints]``) and
    ``violated`` (the names of the constraints not met, ``;``-separated) added."""
    from pneulaunch.optimize.problem import constraint_violations

    violations = constraint_violations(
        table, table["exited"].to_numpy(), config.optimize.constraints, tube_lengths(config, table)
    )
    names = [name for name in violations if name != "exit"]
    broken = np.column_stack([violations[name] > 0 for name in names]) if names else None
    table = table.copy()
    table["feasible"] = table["exited"].to_numpy() & (~broken.any(axis=1) if broken is not None else True)
    table["violated"] = (
        [";".join(n for n, b in zip(names, row, strict=True) if b) for row in broken]
        if broken is not None
        else ""
    )
    return table


def no_exit_value(key: str, config: LaunchConfig) -> float | None:
    """What a figure that needs an exit means for a robot that stays in the tube: 0 for the
    speeds, energies, efficiencies and coast distances (it leaves at no speed), the horizon
    ``solver.max_time`` for the exit time; None for a figure every run has."""
    if key == "exit_time_s":
        return config.solver.max_time
    if key in COAST_KEYS or key in (
        "exit_velocity_m_s",
        "muzzle_energy_j",
        "efficiency_of_stored_energy",
        "efficiency_of_valve_enthalpy",
    ):
        return 0.0
    return None


def finite_output(table: pd.DataFrame, key: str, config: LaunchConfig) -> tuple[np.ndarray, dict[str, int]]:
    """The column ``key`` with every value finite, and how many values were mapped (by rule):

    - a robot that did not exit takes :func:`no_exit_value` for a figure that needs an exit;
    - any value still missing (an invalid or failed design, a coast that never slows to the stop
      speed) takes the median of the finite values.

    SALib's estimators have no NaN handling, and dropping rows would break their sampling
    designs: every row is kept.
    """
    values = table[key].to_numpy(dtype=float).copy()
    counts = {"no_exit": 0, "median": 0}
    fill = no_exit_value(key, config)
    if fill is not None:
        missing = ~table["exited"].to_numpy() & ~np.isfinite(values)
        values[missing] = fill
        counts["no_exit"] = int(missing.sum())
    missing = ~np.isfinite(values)
    if missing.any():
        finite = values[~missing]
        values[missing] = float(np.median(finite)) if finite.size else 0.0
        counts["median"] = int(missing.sum())
    return values, counts


__all__ = [
    "BALANCE_KEYS",
    "FIGURE_KEYS",
    "finite_output",
    "mark_feasibility",
    "no_exit_value",
    "reasons",
    "table_of",
]
