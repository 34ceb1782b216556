"""Salvos from one cylinder against single launches."""

import json

import pytest
from typer.testing import CliRunner

from pneulaunch.cli import app
from pneulaunch.config import apply_overrides, load_config, parse_config
from pneulaunch.simulation import simulate
from pneulaunch.studies.salvo import position_time, salvo

runner = CliRunner()


@pytest.fixture(scope="module")
def config():
    return load_config(None)


def test_the_first_launch_equals_a_single_launch_and_the_second_starts_where_it_ended(config):
    result = salvo(config, 2)
    single = simulate(config).summary
    first, second = result.launches
    for key in ("exit_velocity_m_s", "exit_time_s", "gas_used_kg", "final_cylinder_pressure_pa"):
        assert first[key] == single[key], key
    assert second["initial_cylinder_pressure_pa"] == pytest.approx(
        first["final_cylinder_pressure_pa"], rel=1e-9
    )
    assert second["initial_gas_mass_kg"] == pytest.approx(first["initial_gas_mass_kg"] - first["gas_used_kg"])
    assert second["exit_velocity_m_s"] < first["exit_velocity_m_s"]


def test_the_salvo_stops_at_the_first_launch_that_does_not_exit(config):
    result = salvo(config, 30)
    data = result.to_dict()
    assert data["completed"] < 30 and "did not leave the tube" in data["stopped"]
    velocities = [s["exit_velocity_m_s"] for s in result.launches]
    assert velocities[-1] is None and all(v is not None for v in velocities[:-1])
    assert data["reaching_design_velocity"] == sum(v is not None and v >= 10.0 for v in velocities)
    assert data["gas_left_kg"] > 0


def test_closing_at_a_position_saves_gas_and_starts_when_the_robot_gets_there(config):
    open_ = salvo(config, 1).launches[0]
    closed = salvo(config, 1, close_position=0.3).launches[0]
    assert closed["gas_used_kg"] < 0.9 * open_["gas_used_kg"]
    assert closed["exit_velocity_m_s"] < open_["exit_velocity_m_s"]
    at = position_time(simulate(config), 0.3)
    by_hand = parse_config(apply_overrides(config.to_dict(), [f"valve.closing_time={at!r}"]))
    assert closed["exit_velocity_m_s"] == simulate(by_hand).summary["exit_velocity_m_s"]
    late = simulate(by_hand)  # the closing starts at `at`: the robot is at 0.3 m then
    assert position_time(late, 0.3) == pytest.approx(at, abs=1e-6)


def test_warm_up_restores_the_temperature_between_launches(config):
    cold = salvo(config, 3).launches
    warm = salvo(config, 3, warm_up=True).launches
    assert warm[2]["initial_cylinder_pressure_pa"] > cold[2]["initial_cylinder_pressure_pa"]
    assert warm[2]["exit_velocity_m_s"] > cold[2]["exit_velocity_m_s"]


def test_the_command_reports_the_launches(tmp_path):
    data = json.loads(
        runner.invoke(app, ["salvo", "--launches", "3", "--close-time", "0.15 s", "--json"]).output
    )
    assert [s["launch"] for s in data["launches"]] == [1, 2, 3]
    assert data["closing_rule"]["close_time_s"] == 0.15 and data["design_velocity_m_s"] == 10.0
    result = runner.invoke(app, ["salvo", "--launches", "2", "--out", str(tmp_path / "s")])
    assert result.exit_code == 0 and "launches reach the design velocity" in result.output
    assert (tmp_path / "s" / "salvo.png").exists()
    both = runner.invoke(app, ["salvo", "--close-time", "0.1", "--close-position", "0.2"])
    assert both.exit_code == 2 and "give one closing rule" in both.output
