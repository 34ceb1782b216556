"""Salvos: K launches from one cylinder without refilling.

Launch k + 1 starts from the cylinder launch k left: its charge (``cylinder.fill_mass``, the
mass that stayed) at its temperature, or, with ``warm_up``, back at ``cylinder.temperature``
(a salvo with pauses long enough for the walls to warm the gas at constant volume). Each launch
has a fresh tube: its dead volume at ambient pressure, a new robot at rest.

The valve is taken as shut when the robot leaves the tube (the gas a real valve lets through
after the exit is not counted), or earlier by a closing rule, to save gas:

- ``close_time`` [s]: the valve starts closing at this time after the launch command
  (``valve.closing_time``; it closes over ``valve.opening_time``);
- ``close_position`` [m]: it starts closing when the robot has travelled this far. The time
  it gets there does not depend on the closing, which starts at that moment: a first run
  finds it (interpolated on the histories), and the launch is run again with that closing
  time; exact, not iterated.

The salvo stops early when a launch does not leave the tube, or when what is left in the
cylinder is no longer a charge the model accepts (a pressure at or below the ambient one).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pneulaunch.config import LaunchConfig, apply_overrides, parse_config
from pneulaunch.errors import ConfigError
from pneulaunch.studies.result import StudyResult, common


def position_time(result: Any, position: float) -> float | None:
    """The time [s] the robot's displacement first reaches ``position`` [m] (linear between
    the histories' samples), or None if it never does."""
    x, t = result.histories["displacement"], result.histories["time"]
    after = np.flatnonzero(x >= position)
    if after.size == 0:
        return None
    j = int(after[0])
    if j == 0:
        return float(t[0])
    return float(np.interp(position, [x[j - 1], x[j]], [t[j - 1], t[j]]))


def _launch(config: LaunchConfig, close_position: float | None) -> Any:
    from pneulaunch.simulation import simulate

    result = simulate(config)
    if close_position is None:
        return result
    at = position_time(result, close_position)
    if at is None or at <= 0.0:
        return result  # never reaches it: the closing never starts
    data = apply_overrides(config.to_dict(), [f"valve.closing_time={at!r}"])
    return simulate(parse_config(data))


def next_charge(config: LaunchConfig, summary: dict[str, Any], warm_up: bool) -> list[str]:
    """The overrides of the next launch's cylinder: the charge that stayed, at the temperature
    the last launch left it (or the configured one with ``warm_up``)."""
    left = summary["initial_gas_mass_kg"] - summary["gas_used_kg"]
    temperature = config.cylinder.temperature if warm_up else summary["final_cylinder_temperature_k"]
    return [f"cylinder.fill_mass={left!r}", f"cylinder.temperature={temperature!r}"]


@dataclass
class SalvoResult(StudyResult):
    """Each launch's summary (``launches``; the table holds them as rows) and the salvo's tally."""

    launches: list[dict[str, Any]] = field(default_factory=list)
    requested: int = 0
    design_velocity: float | None = None
    stopped: str = ""
    rule: dict[str, Any] = field(default_factory=dict)
    kind = "salvo"

    def reaching(self) -> int:
        """How many launches reach the design velocity (all that exit, without one)."""
        v = [s.get("exit_velocity_m_s") for s in self.launches]
        floor = self.design_velocity or 0.0
        return sum(1 for value in v if value is not None and value >= floor)

    def to_dict(self) -> dict[str, Any]:
        last = self.launches[-1] if self.launches else {}
        left = last.get("initial_gas_mass_kg", 0.0) - last.get("gas_used_kg", 0.0) if last else None
        return {
            "launches": self.launches,
            "requested": self.requested,
            "completed": len(self.launches),
            "design_velocity_m_s": self.design_velocity,
            "reaching_design_velocity": self.reaching(),
            "gas_left_kg": left,
            "cylinder_pressure_left_pa": last.get("final_cylinder_pressure_pa"),
            "closing_rule": self.rule,
            "stopped": self.stopped,
            **self.run_info(),
        }

    def _plots(self, out: Path, units: str) -> dict[str, Path]:
        from pneulaunch.plotting import save_figure
        from pneulaunch.studies.plots import plot_salvo

        return {
            "plot": save_figure(plot_salvo(self.launches, self.design_velocity, units), out / "salvo.png")
        }


def salvo_task(
    config_data: dict[str, Any],
    launches: int,
    close_time: float | None,
    close_position: float | None,
    warm_up: bool,
    progress: Any = None,
) -> tuple[list[dict[str, Any]], str]:
    """The launches one after another (one task: each starts from the last); returns their
    summaries and why the salvo stopped early ("" if it did not). ``progress(done, total)``
    after each launch, where the task runs in this process."""
    summaries: list[dict[str, Any]] = []
    data = config_data
    if close_time is not None:
        data = apply_overrides(data, [f"valve.closing_time={close_time!r}"])
    config = parse_config(data)
    for k in range(launches):
        result = _launch(config, close_position)
        summaries.append({"launch": k + 1, **result.summary})
        if progress is not None:
            progress(k + 1, launches)
        if not result.exited:
            return summaries, f"launch {k + 1} did not leave the tube: {result.reason}"
        try:
            config = parse_config(
                apply_overrides(config.to_dict(), next_charge(config, result.summary, warm_up))
            )
        except ConfigError as error:
            return summaries, f"after launch {k + 1} the cylinder holds no charge to launch with ({error})"
    return summaries, ""


def salvo(
    config: LaunchConfig,
    launches: int,
    *,
    close_time: float | None = None,
    close_position: float | None = None,
    warm_up: bool = False,
    design_velocity: float | None = None,
    executor: Any = None,
    progress: Any = None,
) -> SalvoResult:
    """Up to ``launches`` launches from ``config``'s cylinder (module docstring). The design
    velocity [m/s] defaults to ``[optimize.constraints] min_exit_velocity``."""
    import pandas as pd

    from pneulaunch.studies.executor import LocalExecutor

    if launches < 1:
        raise ConfigError(f"--launches: give at least 1, got {launches}")
    if close_time is not None and close_position is not None:
        raise ConfigError("--close-time and --close-position: give one closing rule")
    if close_position is not None and not 0.0 < close_position:
        raise ConfigError(f"--close-position: must be > 0 m, got {close_position:g} m")
    if close_time is not None and not close_time > 0.0:
        raise ConfigError(f"--close-time: must be > 0 s, got {close_time:g} s")
    executor = executor or LocalExecutor()
    start = time.perf_counter()
    task = (config.to_dict(), launches, close_time, close_position, warm_up)
    if executor.name == "local":  # here: a bar that moves launch by launch
        summaries, stopped = salvo_task(*task, progress=progress)
    else:
        ((summaries, stopped),) = executor.map(salvo_task, [task], lambda i: None)
    wall = time.perf_counter() - start
    rows = [{k: v for k, v in s.items() if not isinstance(v, dict | list)} for s in summaries]
    rule = {"close_time_s": close_time, "close_position_m": close_position, "warm_up": warm_up}
    return SalvoResult(
        **common(config, pd.DataFrame(rows), wall, executor),
        launches=summaries,
        requested=launches,
        design_velocity=config.optimize.constraints.min_exit_velocity
        if design_velocity is None
        else design_velocity,
        stopped=stopped,
        rule=rule,
    )


__all__ = ["SalvoResult", "position_time", "salvo"]
