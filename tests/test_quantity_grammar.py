"""One quantity grammar everywhere (issue 25): every number a user types, in a config, --set,
--vary, --dist, --fit or an experiment file, reads the same units and gauge suffixes, and the
common slips get a hint that says what to write."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

import pneulaunch
from pneulaunch.cli import app
from pneulaunch.errors import ConfigError
from pneulaunch.keys import quantity_of, read_pair, unit_of
from pneulaunch.physics.environment import STANDARD_ATMOSPHERE
from pneulaunch.studies.spec import parse_distribution
from pneulaunch.units import shown_text

runner = CliRunner()


def one_line_error(args: list[str]) -> str:
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1, result.output
    return lines[0]


@pytest.mark.parametrize(
    ("assignment", "message"),
    [
        (
            "cylinder.temperature=20 C",
            "'20 C' is not a temperature but an electric charge (C is coulomb); "
            "write '20 degC' for degrees Celsius",
        ),
        ("valve.area=1.5 cm", "'1.5 cm' is not an area but a length (write an area such as '96.8 mm^2'"),
        ("tube.length=2 MPa", "'2 MPa' is not a length but a pressure (write a length such as '1.5 m'"),
        ("tube.elevation=90", "got 5156.62 deg: a bare number is in radians; write '90 deg' for degrees"),
    ],
)
def test_unit_slips_name_the_expected_dimension_and_the_fix(assignment, message):
    line = one_line_error(["simulate", "--set", assignment])
    assert message in line


def test_an_angle_in_degrees_past_90_is_not_hinted_as_radians():
    line = one_line_error(["simulate", "--set", "tube.elevation=100 deg"])
    assert line.endswith("got 100 deg") and "radians" not in line


def test_unknown_keys_get_a_did_you_mean_in_every_option():
    assert "(did you mean 'tube.length'?)" in one_line_error(["sweep", "--vary", "tube.lenght=1 m:2 m:3"])
    dist = one_line_error(["uncertainty", "--dist", "cylinder.presure=normal(2 MPa, 0.1 MPa)"])
    assert "(did you mean 'cylinder.pressure'?)" in dist
    with pytest.raises(ConfigError, match=r"did you mean 'robot.seal_friction'"):
        unit_of("robot.seal_fricton")


def test_gauge_pressures_read_the_same_in_dist_as_in_the_config():
    config = pneulaunch.load_config(overrides=["cylinder.pressure=8 barg"])
    dist = parse_distribution("--dist", "cylinder.pressure=normal(8 barg, 0.2 bar)", config)
    assert dist.parameters[0] == pytest.approx(config.cylinder.pressure)  # 8e5 + the atmosphere
    assert dist.parameters[0] == pytest.approx(8e5 + STANDARD_ATMOSPHERE)
    # a spread is a size: gauge or not, 0.2 bar is 2e4 Pa; 2 degC is 2 K, not 275.15 K
    assert dist.parameters[1] == pytest.approx(2e4)
    assert quantity_of("cylinder.pressure", "0.2 barg", "x", difference=True) == pytest.approx(2e4)
    spread = parse_distribution("--dist", "cylinder.temperature=normal(20 degC, 2 degC)", config)
    assert spread.parameters == pytest.approx((293.15, 2.0))


def test_a_gauge_unit_on_a_key_that_is_not_gauged_is_refused():
    with pytest.raises(ConfigError, match=r"--dist robot.mass: '2 barg': a gauge pressure is allowed for"):
        quantity_of("robot.mass", "2 barg", "--dist robot.mass")


def test_fit_bounds_need_no_toml_quotes():
    assert read_pair("[0 N, 100 N]") == ["0 N", "100 N"]
    assert read_pair("['0 N', \"100 N\"]") == ["0 N", "100 N"]
    assert read_pair("[0.2, 1]") == ["0.2", "1"]


def test_experiment_files_take_units(tmp_path):
    from pneulaunch.experiment.calibrate import read_experiment

    path = tmp_path / "shots.toml"
    path.write_text('[[series]]\nname = "dart"\nexit_velocity = ["229 ft/s", "232 ft/s", 70.1]\n')
    (series,) = read_experiment(path, pneulaunch.load_config())
    assert series.velocities == pytest.approx([229 * 0.3048, 232 * 0.3048, 70.1])
    path.write_text('[[series]]\nname = "dart"\nexit_velocity = ["229 ft"]\n')
    with pytest.raises(ConfigError, match=r"exit_velocity: '229 ft' is not a velocity but a length"):
        read_experiment(path, pneulaunch.load_config())


def test_messages_follow_the_unit_system_and_pressures_say_absolute():
    assert shown_text("reaches 254 m/s at 0.51 MPa", "imperial") == "reaches 833.3 ft/s at 73.97 psia"
    assert shown_text("reaches 254 m/s", "si") == "reaches 254 m/s"
    assert shown_text("Mach 1.2 after 0.5 m of travel", "imperial") == "Mach 1.2 after 1.64 ft of travel"
    result = runner.invoke(app, ["simulate", "--units", "imperial"])
    assert result.exit_code == 0 and "psia" in result.output
    si = runner.invoke(app, ["simulate"])
    assert "MPa abs" in si.output and "m/s^2" in si.output


def test_the_acceleration_is_shown_in_g_as_well():
    result = runner.invoke(app, ["simulate", "--json"])
    peak = json.loads(result.stdout)["peak_acceleration_m_s2"]
    table = runner.invoke(app, ["simulate"]).output
    assert f"({peak / 9.80665:.3g} g)" in table
