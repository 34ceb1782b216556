"""A short run of the coarse case with OpenFOAM (skipped where OpenFOAM is not installed)."""

import json

import numpy as np
import pytest
from helpers import cfd_case
from typer.testing import CliRunner

import pneulaunch
from pneulaunch.cfd.dictionaries import MAX_CO
from pneulaunch.cfd.run import openfoam_available
from pneulaunch.cli import app
from pneulaunch.parameters import ambient_pressure, medium_density

pytestmark = pytest.mark.skipif(not openfoam_available(), reason="OpenFOAM is not installed")
runner = CliRunner()
UNTIL = 0.008
# the CI case fills a 1 L chamber in a few ms: the default density cap would take ten times the
# steps; these tests check the mechanics, tests/cfd/test_balances.py the accuracy
COARSE_STEPS = ["--max-density-change", "0.02"]


@pytest.fixture(scope="module")
def coupled_case(tmp_path_factory, short_cfd):
    """Coarse minirobot case with a tail seal, 6-DOF motion, an instant valve and a 1 L chamber
    so that the pressure builds up, the robot breaks away and moves within the 8 ms a CI run
    can afford."""
    case = tmp_path_factory.mktemp("cfd") / "coupled"
    return cfd_case(case, ["--motion", "coupled", *short_cfd, *COARSE_STEPS], UNTIL)


@pytest.fixture(scope="module")
def launch(coupled_case):
    from pneulaunch.cfd.post import read_launch

    return read_launch(coupled_case)


def test_robot_is_held_until_the_flow_beats_the_friction(launch):
    friction = launch.info.friction_force
    release = launch.start_time()  # recorded by cfd run
    start = int(np.searchsorted(launch.time, release - 1e-12))  # the step of the release
    assert launch.time[start] == pytest.approx(release, abs=1e-12)
    assert 0 < start < len(launch.time) - 5  # it broke away, and moved for some steps
    assert np.all(launch.displacement[: start + 1] == 0) and np.all(launch.velocity[: start + 1] == 0)
    # held while the force was below the friction, freed where it crossed it (cfd run goes
    # back to the written time before and runs to the crossing, interpolated between steps)
    assert np.all(launch.force[:start] < friction)
    assert launch.force[start] == pytest.approx(friction, rel=5e-3)
    assert launch.displacement[-1] > 0 and np.all(np.diff(launch.displacement[start + 2 :]) > 0)


def test_robot_moves_as_the_flow_force_minus_friction_says(launch):
    """The 6-DOF body obeys Newton with the flow's force less the friction spring's pull."""
    friction = launch.info.friction_force
    mass = pneulaunch.load_config(preset="minirobot").robot.mass
    start = int(np.searchsorted(launch.time, launch.start_time() - 1e-12)) + 1
    t, v, f = launch.time[start:], launch.velocity[start:], launch.force[start:]
    # explicit coupling: the step to t[i+1] uses the force of t[i]
    accelerations = np.diff(v) / np.diff(t)
    expected = (f[:-1] - friction) / mass
    assert np.median(accelerations[1:] / expected[1:]) == pytest.approx(1.0, rel=0.05)


def test_acceleration_is_consistent_with_the_pressure_behind_it(launch, coupled_case):
    # Newton for the robot, the water column ahead and the gap water, pushed by the chamber
    # over ambient on the bore area (the seal ring is part of the robot)
    config = pneulaunch.load_config(coupled_case / "pneulaunch-config.toml")
    ambient = ambient_pressure(config)
    area = np.pi / 4 * config.tube.diameter**2
    bore = np.pi / 4 * config.tube.diameter**2
    column = medium_density(config) * bore * (config.tube.length - config.robot.length)
    start = launch.start_time()
    moving = launch.time >= start
    pressure = np.interp(launch.time[moving], launch.chamber_time, launch.chamber_pressure)
    drive = (pressure - ambient) * area - launch.info.friction_force
    predicted = np.trapezoid(drive, launch.time[moving]) / (config.robot.mass + column)
    assert launch.velocity[-1] > 0
    assert launch.velocity[-1] == pytest.approx(predicted, rel=0.5)


def test_mesh_moves_without_topology_changes(coupled_case, launch):
    """The column's motion regions: the gap strip beside the robot moves with it, the gas
    behind stretches linearly from the fixed breech, the water ahead is squeezed towards the
    fixed far end, and the open water beyond the muzzle stays put."""
    from foamlib import FoamFile

    from pneulaunch.cfd.geometry import WedgeGeometry

    config = pneulaunch.load_config(coupled_case / "pneulaunch-config.toml")
    g = WedgeGeometry.from_config(config)
    start = FoamFile(coupled_case / "constant" / "polyMesh" / "points")[None]
    end = FoamFile(coupled_case / f"{UNTIL:g}" / "polyMesh" / "points")[None]
    assert start.shape == end.shape  # no cells added or removed
    shift = end - start
    x, r = start[:, 0], np.hypot(start[:, 1], start[:, 2])
    moved = launch.displacement[-1]
    assert moved > 0
    assert np.abs(shift[:, 1:]).max() < 1e-9  # along the axis only
    # at the bore radius beyond the muzzle the column's points and the open water's coincide
    column = (r < g.r_bore * (1 - 1e-6)) | ((r < g.r_bore * (1 + 1e-6)) & (x < g.x_muzzle))
    outer = r > g.r_bore * (1 + 1e-6)
    beside = column & (x >= g.x_tail) & (x <= g.x_head)
    assert shift[beside, 0] == pytest.approx(moved, rel=1e-6)
    rear = column & (x < g.x_tail)
    assert shift[rear, 0] == pytest.approx(moved * (x[rear] - g.x_breech) / (g.x_tail - g.x_breech), abs=1e-9)
    front = column & (x > g.x_head)
    assert shift[front, 0] == pytest.approx(moved * (g.x_far - x[front]) / (g.x_far - g.x_head), abs=1e-9)
    assert np.abs(shift[outer]).max() < 1e-9


def test_post_json_result_and_phase_image(coupled_case, tmp_path):
    import shutil

    coupled_case = shutil.copytree(coupled_case, tmp_path / "posted", symlinks=True)  # post writes into it
    result = runner.invoke(app, ["cfd", "post", str(coupled_case), "--json", "--images", "0"])
    assert result.exit_code == 0
    data = json.loads(result.stdout)
    assert set(data) >= {"simulated_time_s", "displacement_m", "velocity_m_s", "exited", "exit_time_s"}
    health = data["solver_health"]
    assert health["steps"] > 10 and 0 < health["courant_max"] <= 1.5 * MAX_CO  # maxCo, overshot at most 50 %
    assert {"p_rgh", "pcorr"} <= set(health["iterations"])
    assert data["simulated_time_s"] == pytest.approx(UNTIL, rel=0.02)
    assert data["exited"] is False and data["exit_time_s"] is None and data["exit_velocity_m_s"] is None
    assert (coupled_case / "phase.png").read_bytes()[:4] == b"\x89PNG"
    missing = runner.invoke(app, ["cfd", "post", str(coupled_case), "--images", "9"])
    assert missing.exit_code == 2 and "no written time 9" in missing.output
    # in the lumped model's result format: saved, loaded back, compared
    out = tmp_path / "cfd-result"
    assert runner.invoke(app, ["cfd", "post", str(coupled_case), "--out", str(out)]).exit_code == 0
    saved = pneulaunch.Result.load(out)
    assert saved.outcome == "incomplete"  # stopped by --until: not a robot stalled in the tube
    assert saved["velocity"][-1] == pytest.approx(data["velocity_m_s"])
    lumped = tmp_path / "lumped"
    config = str(coupled_case / "pneulaunch-config.toml")
    assert runner.invoke(app, ["simulate", config, "--out", str(lumped)]).exit_code == 0
    compared = runner.invoke(app, ["compare", str(lumped), str(coupled_case), "--json"])
    assert compared.exit_code == 0, compared.output
    report = json.loads(compared.stdout)
    assert [r["solver"] for r in report["runs"]][1].startswith("OpenFOAM")


def test_a_run_resumes_from_its_last_written_time(coupled_case, tmp_path):
    """On a copy of the shared case: the other tests see it as the fixture made it."""
    import shutil

    from pneulaunch.cfd.run import latest_time

    coupled_case = shutil.copytree(coupled_case, tmp_path / "resumed", symlinks=True)
    log = coupled_case / "log.compressibleInterDyMFoam"
    before = log.read_text()
    assert latest_time(coupled_case) == pytest.approx(UNTIL)
    result = runner.invoke(app, ["cfd", "run", str(coupled_case), "--until", str(UNTIL + 0.0004)])
    assert result.exit_code == 0, result.output
    added = log.read_text()[len(before) :]
    first = float(next(line for line in added.splitlines() if line.startswith("Time = ")).split()[2])
    assert UNTIL < first < UNTIL + 0.0003  # went on from the written time, not from 0
    assert latest_time(coupled_case) == pytest.approx(UNTIL + 0.0004)


def test_friction_is_dropped_when_the_tail_leaves_the_tube(coupled_case, tmp_path):
    """What `cfd run` does once the tail (and its seal) is past the muzzle: the 6-DOF body's
    friction restraint goes, its state (velocity, position) stays."""
    import shutil

    from pneulaunch.cfd.run import _has_friction, foam_entry, free_of_friction, latest_time

    case = tmp_path / "copy"
    shutil.copytree(coupled_case, case, ignore=shutil.ignore_patterns("0", "0.orig", "postProcessing"))
    time = latest_time(case)
    state = case / f"{time:g}" / "pointDisplacement"

    def body(entry):
        return foam_entry(state, f"boundaryField/body/{entry}")

    before = {entry: body(entry) for entry in ("velocity", "centreOfRotation", "mass")}
    assert _has_friction(case, time) and float(body("restraints/friction/stiffness")) > 0
    free_of_friction(case, time)
    assert not _has_friction(case, time)
    assert {entry: body(entry) for entry in before} == before


def test_a_parallel_run_matches_the_serial_one(launch, tmp_path, short_cfd):
    """--np 2: decomposePar (hierarchical), mpirun, reconstructPar; the same breakaway and
    the same motion as the serial run (the ACMI pair and the layered motion across the
    processor boundary)."""
    from pneulaunch.cfd.post import read_launch
    from pneulaunch.cfd.run import latest_time

    case = tmp_path / "parallel"
    assert runner.invoke(app, ["cfd", "setup", "--case", str(case), *short_cfd, *COARSE_STEPS]).exit_code == 0
    until = UNTIL  # the same written times as the serial run, so both restart at the same one
    result = runner.invoke(app, ["cfd", "run", str(case), "--np", "2", "--until", str(until)])
    assert result.exit_code == 0, result.output
    assert (case / "processor1").is_dir() and latest_time(case) == pytest.approx(until)
    parallel = read_launch(case)
    assert parallel.start_time() == pytest.approx(launch.start_time(), abs=1e-6)  # a step is 2e-4 s
    serial_velocity = np.interp(until, launch.time, launch.velocity)
    assert serial_velocity > 0
    assert parallel.velocity[-1] == pytest.approx(serial_velocity, rel=1e-3)


def test_failure_reports_the_log_tail(tmp_path):
    case = tmp_path / "broken"
    assert runner.invoke(app, ["cfd", "setup", "--case", str(case)]).exit_code == 0
    (case / "system" / "fvSolution").write_text(
        "FoamFile { version 2.0; format ascii; class dictionary; object fvSolution; }\n"
    )
    result = runner.invoke(app, ["cfd", "run", str(case), "--until", "0.0001"])
    assert result.exit_code == 1
    assert "failed" in result.output and "end of" in result.output


def test_run_refuses_a_case_whose_config_changed_since_it_was_meshed(tmp_path):
    case = tmp_path / "edited"
    assert runner.invoke(app, ["cfd", "setup", "--case", str(case)]).exit_code == 0
    (case / "log.setFields").write_text("meshed\n")  # as if meshed from another config
    (case / "log.pneulaunch-mesh").write_text("0" * 64 + "\n")
    result = runner.invoke(app, ["cfd", "run", str(case), "--until", "0.0001"])
    assert result.exit_code == 1
    assert "its config changed since it was meshed" in result.output


def test_the_seal_ring_force_reaches_the_robot(launch):
    """The seal's net force (gas behind, gap water ahead, over the annulus) is recorded and is
    part of the force on the 6-DOF body: the gas over the annulus less the gap water's
    pressure, which carries the ambient and the inertia of the water ahead of the seal,
    rho a (L - x) (the gap water and the column ahead move with the robot)."""
    config = pneulaunch.load_config(preset="minirobot")
    annulus = np.pi / 4 * (config.tube.diameter**2 - config.robot.diameter**2)
    assert len(launch.seal_time) > 10
    t = launch.seal_time[-1]
    chamber = np.interp(t, launch.chamber_time, launch.chamber_pressure)
    a, x = np.interp(t, launch.time, launch.acceleration), np.interp(t, launch.time, launch.displacement)
    gap = ambient_pressure(config) + medium_density(config) * a * (config.tube.length - x)
    expected = (chamber - gap) * annulus
    assert launch.seal_force[-1] == pytest.approx(expected, rel=0.15)
    assert 0 < launch.seal_force[-1] < 0.1 * np.interp(t, launch.time, launch.force)


def test_post_prints_a_table_with_units(coupled_case, tmp_path):
    import shutil

    case = shutil.copytree(coupled_case, tmp_path / "table", symlinks=True)
    result = runner.invoke(app, ["cfd", "post", str(case)])
    assert result.exit_code == 0, result.output
    assert "MPa" in result.output and "m/s" in result.output and "incomplete" in result.output
    imperial = runner.invoke(app, ["cfd", "post", str(case), "--units", "imperial"])
    assert "psi" in imperial.output and "ft/s" in imperial.output
