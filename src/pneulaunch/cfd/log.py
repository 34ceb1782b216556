"""The solver log of a launch case, parsed in one place for the run watcher and post-processing.

``compressibleInterDyMFoam`` writes, per time step, ``Time = t``; with 6-DOF motion the body's
``Centre of mass`` and ``Linear velocity``; the ``bodyForces`` function object's ``Sum of
forces`` block with its ``Total`` line (the axial force of the flow on the robot, wedge share);
and ``ExecutionTime = ... s  ClockTime = ... s``. :class:`LogReader` turns lines into
:class:`Step` records as they come, so the same code follows a running solver
(:class:`pneulaunch.cfd.run.LaunchWatcher`) and reads a finished log (:func:`read_steps`).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path

TIME_LINE = re.compile(r"^Time = ([0-9.eE+-]+)\s*$")
TOTAL_LINE = re.compile(r"^\s*Total\s*: \(([-0-9.eE+]+) ")
VELOCITY_LINE = re.compile(r"^\s*Linear velocity: \(([-0-9.eE+]+) [-0-9.eE+]+ [-0-9.eE+]+\)")
CENTRE_LINE = re.compile(r"^\s*Centre of mass: \(([-0-9.eE+]+) [-0-9.eE+]+ [-0-9.eE+]+\)")
EXECUTION_LINE = re.compile(r"^ExecutionTime = ([0-9.eE+-]+) s\s+ClockTime = ([0-9.eE+-]+) s")
COURANT_LINE = re.compile(r"^(Interface )?Courant Number mean: [-0-9.eE+]+ max: ([-0-9.eE+]+)")
DELTA_T_LINE = re.compile(r"^deltaT = ([0-9.eE+-]+)")
SOLVE_LINE = re.compile(
    r"^\w+:\s+Solving for (\S+), Initial residual = [^,]+, Final residual = [^,]+, No Iterations (\d+)"
)
ITERATION_LIMIT = 1000  # OpenFOAM's default maxIter: a solve that reaches it stopped short


@dataclass
class Step:
    """One solver time step: ``time`` [s]; the tail's ``displacement`` [m] and ``velocity``
    [m/s] (0 while held or prescribed: no 6-DOF report); the axial ``force`` of the flow on the
    wedge's robot [N]; ``cpu`` and ``wall`` clock [s] of the solver process at its end (None
    until reported)."""

    time: float
    displacement: float = 0.0
    velocity: float = 0.0
    force: float = 0.0
    cpu: float | None = None
    wall: float | None = None


class LogReader:
    """Reads log lines one at a time; :attr:`steps` holds every step so far.

    ``centre_of_mass`` [m] is the 6-DOF body's position at t = 0, so that the reported centre
    becomes the displacement. Displacement, velocity and force carry over from the last step
    that reported them. A resumed run repeats the steps after its last written time: the steps
    an earlier run logged from there on are dropped when a time comes again.
    """

    def __init__(self, centre_of_mass: float) -> None:
        self.centre = centre_of_mass
        self.steps: list[Step] = []
        self._in_forces = False
        self.health = SolverHealth()
        self._offset = (0.0, 0.0)  # the clocks of earlier solver processes [s]
        self._clock = (0.0, 0.0)  # the last clocks reported by this process [s]

    @property
    def current(self) -> Step | None:
        """The step being read (the last one), None before the first report."""
        return self.steps[-1] if self.steps else None

    def feed(self, line: str) -> str | None:
        """Read one line; returns what it was (``time``, ``centre``, ``velocity``, ``force``,
        ``clock``, ``solve``, ``courant``, ``delta_t``) or None for any other line."""
        if match := SOLVE_LINE.match(line):
            self.health.solve(match.group(1), int(match.group(2)))
            return "solve"
        if match := COURANT_LINE.match(line):
            self.health.courant(float(match.group(2)), interface=bool(match.group(1)))
            return "courant"
        if match := DELTA_T_LINE.match(line):
            self.health.steps.append(float(match.group(1)))
            return "delta_t"
        if match := TIME_LINE.match(line):
            time = float(match.group(1))
            while self.steps and self.steps[-1].time >= time:  # a resumed run redoes these
                self.steps.pop()
            last = self.steps[-1] if self.steps else Step(0.0)
            self.steps.append(replace(last, time=time, cpu=None, wall=None))
            return "time"
        step = self.current
        if step is None:  # a report before any time line (a watcher joining late): at t = 0
            if not (CENTRE_LINE.match(line) or VELOCITY_LINE.match(line) or line.strip() == "Sum of forces"):
                return None
            step = Step(0.0)
            self.steps.append(step)
        if match := CENTRE_LINE.match(line):
            step.displacement = float(match.group(1)) - self.centre
            return "centre"
        if match := VELOCITY_LINE.match(line):
            step.velocity = float(match.group(1))
            return "velocity"
        if line.strip() == "Sum of forces":
            self._in_forces = True
            return None
        if self._in_forces and (match := TOTAL_LINE.match(line)):
            self._in_forces = False
            step.force = float(match.group(1))
            return "force"
        if match := EXECUTION_LINE.match(line):
            clock = (float(match.group(1)), float(match.group(2)))
            if clock[0] < self._clock[0]:  # a new solver process: its clocks start again
                self._offset = (self._offset[0] + self._clock[0], self._offset[1] + self._clock[1])
            self._clock = clock
            step.cpu, step.wall = self._offset[0] + clock[0], self._offset[1] + clock[1]
            return "clock"
        return None


@dataclass
class SolverHealth:
    """What the solver's log says about its own health, over every step it ran (redone steps
    of a resumed run included): the Courant numbers, the time steps, and each field's linear
    solves with how many reached the iteration limit (and so stopped short of the tolerance)."""

    steps: list[float] = field(default_factory=list)  # deltaT of each step [s]
    courant_max: float = 0.0
    interface_courant_max: float = 0.0
    solves: dict[str, list[int]] = field(default_factory=dict)  # field -> iterations of each solve

    def solve(self, name: str, iterations: int) -> None:
        self.solves.setdefault(name, []).append(iterations)

    def courant(self, value: float, interface: bool) -> None:
        if interface:
            self.interface_courant_max = max(self.interface_courant_max, value)
        else:
            self.courant_max = max(self.courant_max, value)

    def summary(self) -> dict[str, object]:
        """JSON-ready: steps, time step range, Courant maxima, and per field the solves, their
        mean and largest iterations and how many hit the limit."""
        import numpy as np

        steps = np.asarray(self.steps)
        return {
            "steps": int(steps.size),
            "delta_t_min_s": float(steps.min()) if steps.size else None,
            "delta_t_median_s": float(np.median(steps)) if steps.size else None,
            "delta_t_max_s": float(steps.max()) if steps.size else None,
            "courant_max": self.courant_max,
            "interface_courant_max": self.interface_courant_max,
            "iterations": {
                name: {
                    "solves": len(counts),
                    "mean": float(np.mean(counts)),
                    "max": int(max(counts)),
                    "at_limit": int(sum(c >= ITERATION_LIMIT for c in counts)),
                }
                for name, counts in sorted(self.solves.items())
            },
        }


def read_steps(lines: Iterable[str], centre_of_mass: float) -> list[Step]:
    """Every step of a log's lines (see :class:`LogReader`)."""
    reader = LogReader(centre_of_mass)
    for line in lines:
        reader.feed(line)
    return reader.steps


def read_log(path: Path, centre_of_mass: float) -> list[Step]:
    """Every step of the log file at ``path``; none if it does not exist yet."""
    return read_log_with_health(path, centre_of_mass)[0]


def read_log_with_health(path: Path, centre_of_mass: float) -> tuple[list[Step], SolverHealth]:
    """Every step of the log file at ``path`` and the solver's health, in one reading."""
    reader = LogReader(centre_of_mass)
    if path.exists():
        with path.open(encoding="utf-8", errors="replace") as lines:
            for line in lines:
                reader.feed(line)
    return reader.steps, reader.health


__all__ = ["LogReader", "SolverHealth", "Step", "read_log", "read_log_with_health", "read_steps"]
