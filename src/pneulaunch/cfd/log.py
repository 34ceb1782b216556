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
from dataclasses import dataclass, replace
from pathlib import Path

TIME_LINE = re.compile(r"^Time = ([0-9.eE+-]+)\s*$")
TOTAL_LINE = re.compile(r"^\s*Total\s*: \(([-0-9.eE+]+) ")
VELOCITY_LINE = re.compile(r"^\s*Linear velocity: \(([-0-9.eE+]+) [-0-9.eE+]+ [-0-9.eE+]+\)")
CENTRE_LINE = re.compile(r"^\s*Centre of mass: \(([-0-9.eE+]+) [-0-9.eE+]+ [-0-9.eE+]+\)")
EXECUTION_LINE = re.compile(r"^ExecutionTime = ([0-9.eE+-]+) s\s+ClockTime = ([0-9.eE+-]+) s")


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
        self._offset = (0.0, 0.0)  # the clocks of earlier solver processes [s]
        self._clock = (0.0, 0.0)  # the last clocks reported by this process [s]

    @property
    def current(self) -> Step | None:
        """The step being read (the last one), None before the first report."""
        return self.steps[-1] if self.steps else None

    def feed(self, line: str) -> str | None:
        """Read one line; returns what it was (``time``, ``centre``, ``velocity``, ``force``,
        ``clock``) or None for any other line."""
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


def read_steps(lines: Iterable[str], centre_of_mass: float) -> list[Step]:
    """Every step of a log's lines (see :class:`LogReader`)."""
    reader = LogReader(centre_of_mass)
    for line in lines:
        reader.feed(line)
    return reader.steps


def read_log(path: Path, centre_of_mass: float) -> list[Step]:
    """Every step of the log file at ``path``; none if it does not exist yet."""
    if not path.exists():
        return []
    with path.open(encoding="utf-8", errors="replace") as lines:
        return read_steps(lines, centre_of_mass)


__all__ = ["LogReader", "Step", "read_log", "read_steps"]
