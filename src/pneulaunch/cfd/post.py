"""Reading a launch case back: the robot's motion, the pressure behind it, exit time and speed.

Sources, all plain OpenFOAM output: the solver log (:mod:`pneulaunch.cfd.log`: ``Time =``
lines; with coupled 6-DOF motion the ``Centre of mass`` and ``Linear velocity`` reports of every
step; the ``bodyForces`` report, the axial force of the flow on the robot), the
``chamberPressure`` probe (gas pressure in the breech chamber behind the robot) and, for a
prescribed motion, the displacement table the body follows. :meth:`CFDLaunch.to_result` turns a
run into the lumped model's :class:`~pneulaunch.result.Result`, with the summary of
:func:`pneulaunch.summary.run_summary`, so that ``compare``, ``save`` and the plots work on it
and its figures mean what the lumped model's mean.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pneulaunch.cfd.dictionaries import SOLVER
from pneulaunch.cfd.log import SolverHealth, Step, read_log_with_health
from pneulaunch.cfd.metadata import CONFIG_FILE, CaseMetadata
from pneulaunch.summary import (
    EXITED,
    INCOMPLETE,
    OUTCOME_NAMES,
    STALLED,
    RunRecord,
    coast_inputs,
    peak_of_steps,
    peak_where_of_steps,
    run_summary,
)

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
    info: CaseMetadata
    steps: list[Step] = field(default_factory=list, repr=False)  # the log's, with the clocks
    # the `sealForce` record (time [s], radial bin centres [m], axial force per bin [N, wedge];
    # pneulaunch.cfd.records.force_bins), read once for the seal force and the decomposition
    force_bins: tuple[np.ndarray, np.ndarray, np.ndarray] = field(
        default_factory=lambda: (np.zeros(0), np.zeros(0), np.zeros((0, 0))), repr=False
    )
    released_at: float | None = None  # a coupled robot's release [s] (``cfd run``)

    @property
    def seal_time(self) -> np.ndarray:
        """The times of the seal force record [s]."""
        return self.force_bins[0]

    @property
    def seal_force(self) -> np.ndarray:
        """The tail seal ring's axial force [N] (whole robot; part of ``force``): the outermost
        radial bin of ``sealForce`` holds the seal's faces alone
        (:func:`pneulaunch.cfd.functions.seal_forces`)."""
        t, _, bins = self.force_bins
        return bins[:, -1] / self.info.wedge_share if len(t) else np.zeros(0)

    health: SolverHealth = field(default_factory=SolverHealth, repr=False)

    @property
    def acceleration(self) -> np.ndarray:
        """dv/dt [m/s^2] of each step from the step before (the 6-DOF's own explicit update;
        0 at the first step)."""
        if len(self.time) < 2:
            return np.zeros_like(self.time)
        rate = np.diff(self.velocity) / np.diff(self.time)
        return np.concatenate(([0.0], rate))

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
        """When the robot starts to move [s]: a coupled robot's release (when the flow's force
        passed the friction, ``cfd run`` records it), else the step before the first forward
        displacement."""
        if self.released_at is not None and len(self.time) and self.time[-1] >= self.released_at:
            return self.released_at
        moving = np.nonzero(self.displacement > 1e-9)[0]
        return float(self.time[max(moving[0] - 1, 0)]) if len(moving) else None

    def ended(self) -> int:
        """How the run ended: ``EXITED``; ``STALLED`` where the robot stopped in the tube (it
        moved and turned back, or it was still there at the case's end time); ``INCOMPLETE``
        where the run was stopped before (``cfd run --until``, an interrupted run)."""
        if self.exited:
            return EXITED
        if len(self.time) == 0:
            return INCOMPLETE
        moved = bool(np.any(self.displacement > 1e-9))
        if moved and self.velocity[-1] <= 0.0:
            return STALLED
        if self.time[-1] >= self.info.end_time * (1.0 - 1e-6):
            return STALLED
        return INCOMPLETE

    def record(self) -> RunRecord:
        """The run's raw figures for :func:`pneulaunch.summary.summarize`, up to the exit: the
        peaks by the same rule as the lumped solvers' (:func:`pneulaunch.summary.peak_of_steps`)
        over the solver's time steps. The CFD has no cylinder: its figures are NaN."""
        exit_ = self.exit()
        keep = self.time <= exit_[0] if exit_ is not None else np.ones_like(self.time, dtype=bool)
        t, a = self.time[keep], self.acceleration[keep]
        in_run = self.chamber_time <= (exit_[0] if exit_ is not None else math.inf)
        peak_a, peak_a_time = peak_of_steps(t, a)
        peak_p, peak_p_time = peak_of_steps(self.chamber_time[in_run], self.chamber_pressure[in_run])
        peak_v, peak_x = peak_where_of_steps(t, self.velocity[keep], self.displacement[keep])
        has = len(self.time) > 0
        start = self.start_time()
        return RunRecord(
            outcome=self.ended(),
            final_time=exit_[0] if exit_ is not None else (float(self.time[-1]) if has else 0.0),
            start_time=math.nan if start is None else start,
            peak_acceleration=peak_a,
            peak_acceleration_time=peak_a_time,
            peak_tube_pressure=peak_p,
            peak_tube_pressure_time=peak_p_time,
            peak_tube_temperature=math.nan,
            final_displacement=min(float(self.displacement[-1]), self.tube_length)
            if exit_
            else (float(self.displacement[-1]) if has else 0.0),
            final_velocity=exit_[1] if exit_ is not None else (float(self.velocity[-1]) if has else 0.0),
            final_cylinder_pressure=math.nan,
            gas_used=math.nan,
            enthalpy_through_valve=math.nan,
            initial_gas_mass=math.nan,
            initial_cylinder_pressure=math.nan,
            final_cylinder_temperature=math.nan,
            final_cylinder_phase=math.nan,
            final_liquid_mass=math.nan,
            gas_limit=0,
            stored_energy=math.nan,
            peak_velocity=peak_v,
            peak_velocity_displacement=peak_x,
        )

    def summary(self) -> dict[str, Any]:
        """The JSON of ``cfd post --json``: the state at the last step, and the figures of
        :meth:`record` (exit, breakaway, peaks) as the lumped summary defines them."""
        has = len(self.time) > 0
        figures = run_summary(
            "", "", self.record(), self.info.robot_mass or math.nan, self.info.ambient_pressure
        )
        return {
            "outcome": OUTCOME_NAMES[self.ended()],
            "motion": self.motion,
            "simulated_time_s": float(self.time[-1]) if has else 0.0,
            "displacement_m": float(self.displacement[-1]) if has else 0.0,
            "velocity_m_s": float(self.velocity[-1]) if has else 0.0,
            "exited": self.exited,
            "exit_time_s": figures["exit_time_s"],
            "exit_velocity_m_s": figures["exit_velocity_m_s"],
            "start_time_s": figures["start_time_s"],
            "peak_chamber_pressure_pa": figures["peak_tube_pressure_pa"],
            "peak_acceleration_m_s2": figures["peak_acceleration_m_s2"],
        }

    def to_result(self, config: LaunchConfig, lumped: Result | None = None) -> Result:
        """This run as a :class:`~pneulaunch.result.Result` (outcome, histories, summary,
        events), cut at the exit like the lumped model's.

        Histories: time, displacement, velocity, acceleration, ``tube_pressure`` (the CFD's
        breech-chamber gas), ``flow_force`` and ``cylinder_pressure``, which is the lumped
        model's (``lumped``, or simulated here): the CFD takes its inflow from it.
        """
        from pneulaunch.events import Event
        from pneulaunch.result import Outcome, Result
        from pneulaunch.simulation import simulate

        lumped = lumped if lumped is not None else simulate(config)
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
            "seal_force": on(self.seal_force, self.seal_time) if len(self.seal_time) else np.zeros_like(t),
            "cylinder_pressure": on(lumped["cylinder_pressure"], lumped["time"]),
        }
        events = []
        if (start := self.start_time()) is not None:
            events.append(Event("start", start, "the robot starts to move"))
        if exit_ is not None:
            events.append(Event("exit", exit_[0], "the robot's tail passes the muzzle"))
            reason = "the robot's tail passed the muzzle"
        elif self.ended() == STALLED:
            reason = (
                f"the robot stopped in the tube at x = {self.displacement[-1]:.4g} m (CFD, {t[-1]:.4g} s)"
            )
        else:
            reason = (
                f"the CFD run was stopped at {t[-1]:.4g} s, the robot at x = {self.displacement[-1]:.4g} m, "
                f"before the launch ended (the case runs to {self.info.end_time:.4g} s)"
                if len(t)
                else "the CFD run has no steps yet"
            )
        record = self.record()
        outcome = Outcome(OUTCOME_NAMES[record.outcome])
        from pneulaunch.parameters import parameters_from_config

        coast_of = coast_inputs(parameters_from_config(config)._asdict())
        summary = run_summary(
            outcome.value, reason, record, config.robot.mass, self.info.ambient_pressure, coast_of=coast_of
        )
        solver = {
            "solver": f"OpenFOAM {SOLVER}",
            "motion": self.motion,
            "resolution": self.info.resolution,
            "turbulence": self.info.turbulence,
            "steps": len(self.time),
        }
        return Result(config, outcome, reason, histories, summary, events, {}, solver)


def read_launch(case: str | Path) -> CFDLaunch:
    """The robot's motion, the flow force and the chamber pressure of a (possibly running) case.

    A resumed run repeats the steps after its last written time in the log: the steps the
    earlier run logged from there on are dropped (:class:`pneulaunch.cfd.log.LogReader`).
    """
    case = Path(case)
    info = CaseMetadata.read(case)
    steps, health = read_log_with_health(case / f"log.{SOLVER}", info.centre_of_mass)
    t = np.array([s.time for s in steps])
    force = np.array([s.force for s in steps]) / info.wedge_share
    if info.motion == "coupled":
        x = np.array([s.displacement for s in steps])
        v = np.array([s.velocity for s in steps])
    else:
        from pneulaunch.cfd.fields import read_table

        rows = read_table(case / "0" / "pointDisplacement", "body")
        tt, xx = rows[:, 0], rows[:, 1]
        x = np.interp(t, tt, xx)
        v = np.interp(t, tt[1:], np.diff(xx) / np.diff(tt)) if len(tt) > 1 else np.zeros_like(t)
    chamber_t, chamber_p = _probe(case)
    from pneulaunch.cfd.records import force_bins

    return CFDLaunch(
        t,
        x,
        v,
        force,
        chamber_t,
        chamber_p,
        info.tube_length,
        info.motion,
        info,
        steps,
        health=health,
        force_bins=force_bins(case),
        released_at=_released(case),
    )


def case_result(case: str | Path, launch: CFDLaunch | None = None) -> Result:
    """A case's run as a :class:`~pneulaunch.result.Result`, with the config it was set up from."""
    from pneulaunch.config import load_config

    case = Path(case)
    launch = launch if launch is not None else read_launch(case)
    return launch.to_result(load_config(case / CONFIG_FILE))


def read_timing(case: str | Path, launch: CFDLaunch | None = None) -> dict[str, float | None]:
    """Cost of a case's solver runs from its log: CPU and wall-clock time in all [s], and CPU
    seconds per simulated millisecond before and after the robot starts to move (restarts are
    added up). CPU time is the fairer figure when other work shares the machine."""
    case = Path(case)
    launch = launch if launch is not None else read_launch(case)
    steps = [s for s in launch.steps if s.cpu is not None]
    timing: dict[str, float | None] = {
        "cpu_time_s": steps[-1].cpu if steps else None,
        "wall_time_s": steps[-1].wall if steps else None,
        "held_cpu_s_per_ms": None,
        "moving_cpu_s_per_ms": None,
    }
    if len(steps) < 2:
        return timing
    t = np.array([s.time for s in steps])
    cpu = np.array([s.cpu for s in steps], dtype=float)
    start = launch.start_time()
    # a case begun at breakaway (``--start breakaway``) has no held stage: all of it moves
    split = t[-1] if start is None or start >= t[-1] else max(start, t[0])
    cpu_split = float(np.interp(split, t, cpu))
    if split - t[0] > 1e-6:
        timing["held_cpu_s_per_ms"] = float((cpu_split - cpu[0]) / ((split - t[0]) * 1e3))
    if t[-1] - split > 1e-6:
        timing["moving_cpu_s_per_ms"] = float((cpu[-1] - cpu_split) / ((t[-1] - split) * 1e3))
    return timing


def _released(case: Path) -> float | None:
    from pneulaunch.cfd.run import RELEASED

    path = case / RELEASED
    return float(path.read_text().strip()) if path.exists() else None


def _probe(case: Path) -> tuple[np.ndarray, np.ndarray]:
    from pneulaunch.cfd.records import records

    t, p = records(case, "chamberPressure/*/p")
    return t, p[:, 0]
