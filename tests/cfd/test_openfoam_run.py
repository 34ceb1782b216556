"""A short run of the coarse case with OpenFOAM (skipped where OpenFOAM is not installed)."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

import pneulaunch
from pneulaunch.cfd.run import openfoam_available
from pneulaunch.cli import app

pytestmark = pytest.mark.skipif(not openfoam_available(), reason="OpenFOAM is not installed")
runner = CliRunner()


@pytest.fixture(scope="module")
def coupled_case(tmp_path_factory):
    """Coarse minirobot case, 6-DOF motion, an instant valve and a 1 L chamber so that the
    pressure and the robot respond within the 2 ms a CI run can afford."""
    case = tmp_path_factory.mktemp("cfd") / "coupled"
    overrides = ["--set", "valve.opening_law=instant", "--set", "tube.dead_volume=1 L"]
    result = runner.invoke(app, ["cfd", "setup", "--case", str(case), "--motion", "coupled", *overrides])
    assert result.exit_code == 0, result.output
    result = runner.invoke(app, ["cfd", "run", str(case), "--until", "0.002"])
    assert result.exit_code == 0, result.output
    return case


def test_robot_moves_forward_as_the_pressure_behind_it_says(coupled_case):
    from pneulaunch.cfd.post import read_launch

    launch = read_launch(coupled_case)
    assert launch.time[-1] == pytest.approx(0.002, rel=0.05)
    assert launch.displacement[-1] > 0 and launch.velocity[-1] > 0
    # Newton: the robot and the water column ahead, pushed by the chamber over ambient
    config = pneulaunch.load_config(coupled_case / "pneulaunch-config.toml")
    ambient = config.environment.muzzle_pressure
    area = np.pi / 4 * config.robot.diameter**2
    bore = np.pi / 4 * config.tube.diameter**2
    mass = config.robot.mass + config.environment.medium_density * bore * (
        config.tube.length - config.robot.length
    )
    impulse = np.trapezoid((launch.chamber_pressure - ambient) * area, launch.chamber_time)
    assert launch.velocity[-1] == pytest.approx(impulse / mass, rel=0.5)


def test_post_json_and_phase_image(coupled_case):
    result = runner.invoke(app, ["cfd", "post", str(coupled_case), "--json", "--images", "0"])
    assert result.exit_code == 0
    data = json.loads(result.stdout)
    assert set(data) >= {"simulated_time_s", "displacement_m", "velocity_m_s", "exited", "exit_time_s"}
    assert data["exited"] is False and data["exit_time_s"] is None
    assert (coupled_case / "phase.png").read_bytes()[:4] == b"\x89PNG"
    missing = runner.invoke(app, ["cfd", "post", str(coupled_case), "--images", "9"])
    assert missing.exit_code == 2 and "no written time 9" in missing.output


def test_failure_reports_the_log_tail(tmp_path):
    case = tmp_path / "broken"
    assert runner.invoke(app, ["cfd", "setup", "--case", str(case)]).exit_code == 0
    (case / "system" / "fvSolution").write_text(
        "FoamFile { version 2.0; format ascii; class dictionary; object fvSolution; }\n"
    )
    result = runner.invoke(app, ["cfd", "run", str(case), "--until", "0.0001"])
    assert result.exit_code == 1
    assert "failed" in result.output and "end of" in result.output
