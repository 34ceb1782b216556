"""Watching a running solver: the log read as it grows, and the run stopped (``stopAt
writeNow``) when the robot breaks away, reaches its stop or turns back."""

from __future__ import annotations

from pathlib import Path

from pneulaunch.cfd.log import LogReader
from pneulaunch.cfd.metadata import foamlib

REVERSAL_TOLERANCE = 1e-4  # [m] back from the start: a freed robot going back has stopped


class LaunchWatcher:
    """Follows the solver log (:class:`pneulaunch.cfd.log.LogReader`): simulated time, the
    tail's displacement (6-DOF reports) and the axial force on the robot (``bodyForces``).
    Asks the solver to write and stop (``stopAt writeNow``) once the tail is
    ``stop_displacement`` [m] out; while the robot is held, once the force exceeds
    ``release_force`` [N] (breakaway); with ``stop_on_reversal``, once a 6-DOF robot moves
    backwards (the friction spring can pull, stiction cannot be modelled: the robot has in fact
    stopped in the tube)."""

    def __init__(
        self,
        case: Path,
        stop_displacement: float | None,
        centre_of_mass: float,
        release_force: float | None = None,
        stop_on_reversal: bool = False,
    ) -> None:
        self.case = case
        self.reader = LogReader(centre_of_mass)
        self.stop_on_reversal = stop_on_reversal
        self.reversed = False
        self.stop_displacement = stop_displacement
        self.release_force = release_force
        self.stopping = False
        self.released = False
        self.moved_forward = False
        self.crossing: float | None = None  # when the force passed release_force [s], interpolated
        self._last_force: tuple[float, float] | None = None  # (time, force) of the step before

    @property
    def time(self) -> float:
        """The simulated time of the latest step [s]."""
        step = self.reader.current
        return step.time if step else 0.0

    @property
    def displacement(self) -> float:
        """The tail's displacement at the latest step [m]."""
        step = self.reader.current
        return step.displacement if step else 0.0

    @property
    def force(self) -> float:
        """The axial flow force on the (wedge's) robot at the latest step [N]."""
        step = self.reader.current
        return step.force if step else 0.0

    def feed(self, line: str) -> None:
        kind = self.reader.feed(line)
        step = self.reader.current
        if kind is None or step is None:
            return
        if (
            kind == "centre"
            and self.stop_displacement is not None
            and step.displacement >= self.stop_displacement
        ):
            self._stop()
        elif kind == "velocity" and self.stop_on_reversal:
            self.moved_forward = self.moved_forward or step.displacement > REVERSAL_TOLERANCE
            # friction cannot push the robot back: a robot that moved and turns back has
            # stopped. Just after release the force sits at the friction (the crossing is
            # interpolated between steps; a case begun at the lumped breakaway is released
            # where the CFD's force may fall a hair short of it), so the robot may creep a
            # little either way: only a robot that went 0.1 mm forward and turns back, or
            # that goes 0.1 mm back, has stopped.
            if step.velocity < 0.0 and (self.moved_forward or step.displacement < -REVERSAL_TOLERANCE):
                self.reversed = True
                self._stop()
        elif kind == "force" and self.release_force is not None and not self.released:
            if step.force > self.release_force:
                self.released = True
                self.crossing = step.time
                if self._last_force is not None and self._last_force[0] < step.time:
                    t0, f0 = self._last_force  # linear between the steps on either side
                    share = (self.release_force - f0) / (step.force - f0)
                    self.crossing = t0 + min(max(share, 0.0), 1.0) * (step.time - t0)
                self._stop()
            self._last_force = (step.time, step.force)

    def _stop(self) -> None:
        if not self.stopping:
            self.stopping = True
            set_control(self.case, stopAt="writeNow")


def set_control(case: Path, **entries: object) -> None:
    FoamFile = foamlib().FoamFile  # noqa: N806

    control = FoamFile(case / "system" / "controlDict")
    for key, value in entries.items():
        control[key] = value
