"""Reading a launch case back: the robot's motion, the pressure behind it, exit time and speed.

Sources, all plain OpenFOAM output: the solver log (``Time =`` lines; with coupled 6-DOF motion
the ``Centre of mass`` and ``Linear velocity`` reports of every step; the ``bodyForces``
report, the axial force of the flow on the robot), the ``chamberPressure`` probe (gas pressure
in the breech chamber behind the robot) and, for a prescribed motion, the displacement table
the body follows. :meth:`CFDLaunch.to_result` turns a run into the lumped model's
:class:`~pneulaunch.result.Result`, so that ``compare``, ``save`` and the plots work on it.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pneulaunch.cfd.run import CENTRE_LINE, SOLVER, TIME_LINE, TOTAL_LINE, VELOCITY_LINE

if TYPE_CHECKING:
    from pneulaunch.config import LaunchConfig
    from pneulaunch.result import Result


@dataclass
class CFDLaunch:
    """The robot's motion in a CFD run (SI, whole robot, not the wedge), per solver time step.

    ``force`` is the axial force of the flow on the robot [N] (pressure and viscous, the
    wedge's value over its share); ``chamber_pressure`` the gas pressure in the breech chamber
    [Pa] at ``chamber_time`` [s].
    """

    time: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    force: np.ndarray
    chamber_time: np.ndarray
    chamber_pressure: np.ndarray
    tube_length: float
    motion: str
    info: dict[str, Any]

    @property
    def acceleration(self) -> np.ndarray:
        """dv/dt [m/s^2] by finite differences of the velocity."""
        if len(self.time) < 3:
            return np.zeros_like(self.time)
        return np.gradient(self.velocity, self.time)

    @property
    def exited(self) -> bool:
        """Whether the tail has passed the muzzle."""
        return bool(len(self.displacement) and self.displacement[-1] >= self.tube_length)

    def exit(self) -> tuple[float, float] | None:
        """(time [s], velocity [m/s]) where the tail passes the muzzle, interpolated."""
        if not self.exited:
            return None
        k = int(np.argmax(self.displacement >= self.tube_length))
        if k == 0:
            return float(self.time[0]), float(self.velocity[0])
        t0, t1 = self.time[k - 1], self.time[k]
        x0, x1 = self.displacement[k - 1], self.displacement[k]
        t_exit = t0 + (self.tube_length - x0) / (x1 - x0) * (t1 - t0) if x1 > x0 else t1
        return float(t_exit), float(np.interp(t_exit, self.time, self.velocity))

    def start_time(self) -> float | None:
        """When the robot starts to move [s] (first step with a forward displacement)."""
        moving = np.nonzero(self.displacement > 1e-9)[0]
        return float(self.time[max(moving[0] - 1, 0)]) if len(moving) else None

    def summary(self) -> dict[str, Any]:
        """The JSON of ``cfd post --json``."""
        has = len(self.time) > 0
        out: dict[str, Any] = {
            "motion": self.motion,
            "simulated_time_s": float(self.time[-1]) if has else 0.0,
            "displacement_m": float(self.displacement[-1]) if has else 0.0,
            "velocity_m_s": float(self.velocity[-1]) if has else 0.0,
            "exited": self.exited,
            "exit_time_s": None,
            "exit_velocity_m_s": None,
            "start_time_s": self.start_time(),
            "peak_chamber_pressure_pa": float(np.max(self.chamber_pressure))
            if len(self.chamber_pressure)
            else None,
            "peak_acceleration_m_s2": float(np.max(self.acceleration)) if has else None,
        }
        if (exit_ := self.exit()) is not None:
            out["exit_time_s"], out["exit_velocity_m_s"] = exit_
        return out

    def to_result(self, config: LaunchConfig, lumped: Result | None = None) -> Result:
        """This run as a :class:`~pneulaunch.result.Result` (outcome, histories, summary,
        events), cut at the exit like the lumped model's.

        Histories: time, displacement, velocity, acceleration, ``tube_pressure`` (the CFD's
        breech-chamber gas), ``flow_force`` and ``cylinder_pressure``, which is the lumped
        model's (``lumped``, or simulated here): the CFD takes its inflow from it.
        """
        from pneulaunch.cfd.case import sealed
        from pneulaunch.result import Event, Outcome, Result
        from pneulaunch.solvers.reference import simulate

        lumped = lumped if lumped is not None else simulate(sealed(config))
        exit_ = self.exit()
        keep = self.time <= exit_[0] if exit_ is not None else np.ones_like(self.time, dtype=bool)
        t = self.time[keep]
        if exit_ is not None and (len(t) == 0 or t[-1] < exit_[0]):
            t = np.append(t, exit_[0])

        def on(values: np.ndarray, times: np.ndarray | None = None) -> np.ndarray:
            return np.interp(t, self.time if times is None else times, values)

        histories = {
            "time": t,
            "displacement": on(self.displacement),
            "velocity": on(self.velocity),
            "acceleration": on(self.acceleration),
            "tube_pressure": on(self.chamber_pressure, self.chamber_time)
            if len(self.chamber_time)
            else np.full_like(t, np.nan),
            "flow_force": on(self.force),
            "cylinder_pressure": on(lumped["cylinder_pressure"], lumped["time"]),
        }
        events = []
        if (start := self.start_time()) is not None:
            events.append(Event("start", start, "the robot starts to move"))
        if exit_ is not None:
            events.append(Event("exit", exit_[0], "the robot's tail passes the muzzle"))
            outcome, reason = Outcome.EXITED, "the robot's tail passed the muzzle"
        else:
            outcome = Outcome.STALLED
            reason = f"CFD run ended at {t[-1]:.4g} s with the robot in the tube" if len(t) else "no steps"
        pressure = histories["tube_pressure"]
        peak = int(np.nanargmax(pressure)) if len(t) and np.isfinite(pressure).any() else None
        summary: dict[str, Any] = {
            "outcome": outcome.value,
            "exited": exit_ is not None,
            "reason": reason,
            "exit_time_s": exit_[0] if exit_ else None,
            "exit_velocity_m_s": exit_[1] if exit_ else None,
            "peak_acceleration_m_s2": float(np.max(histories["acceleration"])) if len(t) else None,
            "peak_tube_pressure_pa": float(pressure[peak]) if peak is not None else None,
            "peak_tube_pressure_time_s": float(t[peak]) if peak is not None else None,
            "start_time_s": start,
            "final_time_s": float(t[-1]) if len(t) else 0.0,
            "final_displacement_m": float(histories["displacement"][-1]) if len(t) else 0.0,
            "ambient_pressure_pa": float(self.info.get("ambient_pressure", np.nan)),
        }
        solver = {
            "solver": f"OpenFOAM {SOLVER}",
            "motion": self.motion,
            "resolution": self.info.get("resolution"),
            "turbulence": self.info.get("turbulence"),
            "steps": len(self.time),
        }
        return Result(config, outcome, reason, histories, summary, events, {}, solver)


def read_launch(case: str | Path) -> CFDLaunch:
    """The robot's motion, the flow force and the chamber pressure of a (possibly running) case.

    A resumed run repeats the steps after its last written time in the log: the steps the
    earlier run logged from there on are dropped.
    """
    case = Path(case)
    info = json.loads((case / "pneulaunch.json").read_text())  # written by write_case
    share = float(info.get("wedge_share", 5.0 / 360.0))
    steps = _log_steps(case / f"log.{SOLVER}", float(info["centre_of_mass"]))
    t = np.array(sorted(steps))
    force = np.array([steps[k]["force"] for k in t]) / share
    if info["motion"] == "coupled":
        x = np.array([steps[k]["x"] for k in t])
        v = np.array([steps[k]["v"] for k in t])
    else:
        from pneulaunch.cfd.case import read_table

        rows = read_table(case / "0" / "pointDisplacement", "body")
        tt, xx = rows[:, 0], rows[:, 1]
        x = np.interp(t, tt, xx)
        v = np.interp(t, tt[1:], np.diff(xx) / np.diff(tt)) if len(tt) > 1 else np.zeros_like(t)
    chamber_t, chamber_p = _probe(case)
    return CFDLaunch(t, x, v, force, chamber_t, chamber_p, info["tube_length"], info["motion"], info)


def _log_steps(log: Path, centre: float) -> dict[float, dict[str, float]]:
    """Per time step: displacement, velocity (6-DOF reports; 0 while held) and flow force."""
    steps: dict[float, dict[str, float]] = {}
    if not log.exists():
        return steps
    current: dict[str, float] | None = None
    in_forces = False
    last = {"x": 0.0, "v": 0.0, "force": 0.0}
    latest = -np.inf
    with log.open(encoding="utf-8", errors="replace") as lines:
        for line in lines:
            if m := TIME_LINE.match(line):
                time = float(m.group(1))
                if steps and time <= latest:  # a resumed run: it redoes the steps from here
                    for old in [k for k in steps if k >= time]:
                        del steps[old]
                    last = dict(steps[max(steps)]) if steps else {"x": 0.0, "v": 0.0, "force": 0.0}
                latest = time
                current = dict(last)
                steps[time] = current
            elif current is None:
                continue
            elif m := CENTRE_LINE.match(line):
                current["x"] = last["x"] = float(m.group(1)) - centre
            elif m := VELOCITY_LINE.match(line):
                current["v"] = last["v"] = float(m.group(1))
            elif line.strip() == "Sum of forces":
                in_forces = True
            elif in_forces and (m := TOTAL_LINE.match(line)):
                in_forces = False
                current["force"] = last["force"] = float(m.group(1))
    return steps


EXECUTION_LINE = re.compile(r"^ExecutionTime = ([0-9.eE+-]+) s\s+ClockTime = ([0-9.eE+-]+) s")


def read_timing(case: str | Path, start: float | None = None) -> dict[str, float | None]:
    """Cost of a case's solver runs from its log: CPU and wall-clock time in all [s], and CPU
    seconds per simulated millisecond before and after the robot starts to move at ``start``
    [s] (default: read from the case; restarts are added up). CPU time is the fairer figure
    when other work shares the machine."""
    log = Path(case) / f"log.{SOLVER}"
    samples: list[tuple[float, float, float]] = []  # simulated time, cumulative CPU, wall
    offset, last = np.zeros(2), np.zeros(2)
    time = None
    if log.exists():
        with log.open(encoding="utf-8", errors="replace") as lines:
            for line in lines:
                if m := TIME_LINE.match(line):
                    time = float(m.group(1))
                elif (m := EXECUTION_LINE.match(line)) and time is not None:
                    clocks = np.array([float(m.group(1)), float(m.group(2))])
                    if clocks[0] < last[0]:  # a new solver process: its clocks start again
                        offset = offset + last
                    last = clocks
                    samples.append((time, *(offset + clocks)))
    timing: dict[str, float | None] = {
        "cpu_time_s": float(samples[-1][1]) if samples else None,
        "wall_time_s": float(samples[-1][2]) if samples else None,
        "held_cpu_s_per_ms": None,
        "moving_cpu_s_per_ms": None,
    }
    if len(samples) < 2:
        return timing
    t, cpu = np.array([a for a, _, _ in samples]), np.array([b for _, b, _ in samples])
    if start is None:
        start = read_launch(case).start_time()
    split = start if start is not None and t[0] < start < t[-1] else t[-1]
    cpu_split = float(np.interp(split, t, cpu))
    if split - t[0] > 1e-6:
        timing["held_cpu_s_per_ms"] = float((cpu_split - cpu[0]) / ((split - t[0]) * 1e3))
    if t[-1] - split > 1e-6:
        timing["moving_cpu_s_per_ms"] = float((cpu[-1] - cpu_split) / ((t[-1] - split) * 1e3))
    return timing


def _probe(case: Path) -> tuple[np.ndarray, np.ndarray]:
    rows: dict[float, float] = {}
    for path in sorted(
        (case / "postProcessing" / "chamberPressure").glob("*/p"), key=lambda p: float(p.parent.name)
    ):
        for line in path.read_text().splitlines():
            if line.startswith("#") or not line.strip():
                continue
            parts = line.split()
            rows[float(parts[0])] = float(parts[1])  # a restart's later record wins
    times = np.array(sorted(rows))
    return times, np.array([rows[k] for k in times])
