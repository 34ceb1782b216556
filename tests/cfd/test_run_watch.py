"""The run's log watcher (no OpenFOAM needed): it stops the solver at the right moments."""

import pytest

pytest.importorskip("foamlib")
from foamlib import FoamFile

from pneulaunch.cfd.watch import LaunchWatcher

FORCES = """forces bodyForces write:
    Sum of forces
        Total    : ({fx} -503.6 0)
        Pressure : ({fx} -503.6 0)
        Viscous  : (0.01 0 0)
    Sum of moments
        Total    : (99 0 -96.2)
"""


@pytest.fixture
def case(tmp_path):
    (tmp_path / "system").mkdir()
    FoamFile(tmp_path / "system" / "controlDict")["stopAt"] = "endTime"
    return tmp_path


def stop_at(case):
    return FoamFile(case / "system" / "controlDict")["stopAt"]


def test_stops_once_the_tail_is_past_the_muzzle(case):
    watcher = LaunchWatcher(case, stop_displacement=0.9, centre_of_mass=0.2)
    for time, centre in ((0.1, 0.5), (0.2, 1.0999)):
        watcher.feed(f"Time = {time}\n")
        watcher.feed(f"    Centre of mass: ({centre} 0 0)\n")
    assert watcher.displacement == pytest.approx(0.8999) and stop_at(case) == "endTime"
    watcher.feed("Time = 0.21\n")
    watcher.feed("    Centre of mass: (1.1001 0 0)\n")
    assert watcher.stopping and stop_at(case) == "writeNow" and watcher.time == 0.21


def test_releases_once_the_axial_force_beats_the_friction(case):
    watcher = LaunchWatcher(case, None, 0.2, release_force=14.7)
    for fx in (3.0, 14.6):
        for line in FORCES.format(fx=fx).splitlines():
            watcher.feed(line + "\n")
    assert not watcher.released and stop_at(case) == "endTime"
    assert watcher.force == pytest.approx(14.6)  # the force's x, not the moment's
    for line in FORCES.format(fx=14.8).splitlines():
        watcher.feed(line + "\n")
    assert watcher.released and stop_at(case) == "writeNow"


def test_stops_when_a_free_robot_turns_back(case):
    watcher = LaunchWatcher(case, 0.9, 0.2, stop_on_reversal=True)
    watcher.feed("    Centre of mass: (0.35 0 0)\n")  # 15 cm on
    watcher.feed("    Linear velocity: (0.15 0 0)\n")
    assert not watcher.reversed and stop_at(case) == "endTime"
    watcher.feed("    Linear velocity: (-0.002 0 0)\n")  # friction cannot push it back: stopped
    assert watcher.reversed and stop_at(case) == "writeNow"


def test_a_robot_freed_at_the_lumped_breakaway_may_creep_first(case):
    """Freed where the CFD's force sits a hair below the friction (a case begun at the lumped
    breakaway), the robot creeps forward and back by micrometres: no stop until it has gone
    0.1 mm forward and turns back."""
    watcher = LaunchWatcher(case, 0.9, 0.2, stop_on_reversal=True)
    watcher.feed("    Centre of mass: (0.200001 0 0)\n")
    watcher.feed("    Linear velocity: (1.7e-8 0 0)\n")
    watcher.feed("    Linear velocity: (-1e-6 0 0)\n")
    assert not watcher.reversed and stop_at(case) == "endTime"
    watcher.feed("    Centre of mass: (0.2003 0 0)\n")
    watcher.feed("    Linear velocity: (-1e-4 0 0)\n")
    assert watcher.reversed and stop_at(case) == "writeNow"


def test_a_robot_freed_at_the_friction_may_step_back_once(case):
    """Freed at the interpolated crossing, the force may sit a hair below the friction for the
    first step: a small step back before it ever moved forward is no stop; going on back is."""
    watcher = LaunchWatcher(case, 0.9, 0.2, stop_on_reversal=True)
    watcher.feed("    Centre of mass: (0.2 0 0)\n")
    watcher.feed("    Linear velocity: (-1e-6 0 0)\n")
    assert not watcher.reversed and stop_at(case) == "endTime"
    watcher.feed("    Centre of mass: (0.1998 0 0)\n")  # 0.2 mm back: it is not starting
    watcher.feed("    Linear velocity: (-1e-3 0 0)\n")
    assert watcher.reversed and stop_at(case) == "writeNow"


def test_the_pressure_solver_switches_to_gamg_when_the_robot_moves(tmp_path):
    from pneulaunch.cfd.case import write_case
    from pneulaunch.cfd.dictionaries import P_RGH_MOVING
    from pneulaunch.cfd.metadata import CaseMetadata
    from pneulaunch.cfd.run import _set_stage_numerics
    from pneulaunch.config import load_config

    info = write_case(load_config(preset="minirobot"), tmp_path / "case")
    _set_stage_numerics(info.path, P_RGH_MOVING, CaseMetadata.read(info.path))
    solvers = FoamFile(info.path / "system" / "fvSolution")["solvers"]
    assert solvers["p_rgh"]["solver"] == "GAMG" and solvers["p_rgh"]["nPostSweeps"] == 2
    assert solvers["p_rgh"]["cacheAgglomeration"] is True
    assert solvers["p_rghFinal"]["relTol"] == 0  # still derived from p_rgh


def test_a_resumed_log_replaces_the_steps_it_redoes(tmp_path):
    """A run resumed from a written time logs the steps after it again, with other time
    steps: the earlier run's steps from there on are dropped, not mixed in."""
    from pneulaunch.cfd.log import read_log

    def step(time, centre, velocity):
        return f"Time = {time}\n    Centre of mass: ({centre} 0 0)\n    Linear velocity: ({velocity} 0 0)\n"

    first = step(0.1, 0.2, 0.0) + step(0.2, 0.3, 1.0) + step(0.3, 0.5, 2.0) + step(0.4, 0.8, 3.0)
    resumed = step(0.25, 0.4, 1.5) + step(0.35, 0.6, 2.5)
    log = tmp_path / "log"
    log.write_text(first + resumed)
    steps = read_log(log, centre_of_mass=0.2)
    assert [s.time for s in steps] == [0.1, 0.2, 0.25, 0.35]
    assert [s.velocity for s in steps] == [0.0, 1.0, 1.5, 2.5]
    assert steps[-1].displacement == pytest.approx(0.4)


def test_the_log_reader_reports_the_solver_health():
    """Courant numbers, time steps, and the linear solves that hit the iteration limit."""
    from pneulaunch.cfd.log import read_steps

    lines = [
        "Courant Number mean: 0.01 max: 0.42",
        "Interface Courant Number mean: 0 max: 0.08",
        "deltaT = 2e-05",
        "Time = 0.001",
        "DICPCG:  Solving for pcorr, Initial residual = 1, Final residual = 2e-06, No Iterations 15",
        "smoothSolver:  Solving for T, Initial residual = 0.0015, Final residual = 2e-4, No Iterations 1000",
        "GAMG:  Solving for p_rgh, Initial residual = 0.9, Final residual = 0.01, No Iterations 7",
        "Courant Number mean: 0.02 max: 0.51",
        "deltaT = 3e-05",
        "Time = 0.00103",
        "smoothSolver:  Solving for T, Initial residual = 0.001, Final residual = 1e-06, No Iterations 12",
    ]
    from pneulaunch.cfd.log import LogReader

    reader = LogReader(0.0)
    for line in lines:
        reader.feed(line + "\n")
    health = reader.health.summary()
    assert [s.time for s in read_steps([f"{x}\n" for x in lines], 0.0)] == [0.001, 0.00103]
    assert health["steps"] == 2 and health["courant_max"] == 0.51 and health["interface_courant_max"] == 0.08
    assert health["delta_t_min_s"] == 2e-05 and health["delta_t_max_s"] == 3e-05
    assert health["iterations"]["T"] == {"solves": 2, "mean": 506.0, "max": 1000, "at_limit": 1}
    assert health["iterations"]["pcorr"]["at_limit"] == 0
