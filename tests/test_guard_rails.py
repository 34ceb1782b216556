"""Guard rails around the ideal gas, the coast and the studies (issue 23, item 6)."""

from __future__ import annotations

import math

import pytest
from typer.testing import CliRunner

import pneulaunch
from pneulaunch.cli import app
from pneulaunch.designs import simulate_batch
from pneulaunch.errors import ConfigError
from pneulaunch.physics import gas
from pneulaunch.summary import COAST_KEYS

runner = CliRunner()
CO2 = ["cylinder.gas=carbon_dioxide"]


@pytest.mark.parametrize("temperature", [216.6, 250.0, 273.15, 293.15, 303.0])
def test_co2_vapour_pressure_is_coolprops(temperature):
    from CoolProp.CoolProp import PropsSI

    expected = PropsSI("P", "T", temperature, "Q", 0, "CO2")
    assert gas.saturation_pressure("carbon_dioxide", temperature) == pytest.approx(expected, rel=5e-5)
    assert math.isnan(gas.saturation_pressure("carbon_dioxide", 310.0))  # supercritical
    assert math.isnan(gas.saturation_pressure("nitrogen", temperature))


def test_an_ideal_charge_above_saturation_is_refused_naming_the_real_gas():
    bottle = ["cylinder.pressure=null", "cylinder.fill_mass=300 g", "cylinder.volume=0.5 L"]
    message = r'cylinder\.fill_mass: 300 g of carbon_dioxide .* set cylinder\.gas_model = "real"'
    with pytest.raises(ConfigError, match=message):
        pneulaunch.load_config(preset="minirobot", overrides=[*CO2, *bottle])
    message = r"cylinder\.pressure: carbon_dioxide at 6 MPa .* saturation pressure \(5\.729 MPa\)"
    with pytest.raises(ConfigError, match=message):
        pneulaunch.load_config(preset="minirobot", overrides=[*CO2, "cylinder.pressure=6 MPa"])
    # below saturation the ideal gas is only off (a warning), and the real gas takes the liquid
    pneulaunch.load_config(preset="minirobot", overrides=[*CO2, "cylinder.pressure=5 MPa"])
    real = [
        "cylinder.gas_model=real",
        "cylinder.pressure=null",
        "cylinder.fill_mass=300 g",
        "cylinder.volume=0.5 L",
    ]
    pneulaunch.load_config(preset="minirobot", overrides=[*CO2, *real])
    shown = runner.invoke(
        app, ["simulate", "--set", "cylinder.gas=carbon_dioxide", "--set", "cylinder.pressure=6 MPa"]
    )
    assert shown.exit_code == 2 and shown.output.count("\n") == 1 and "gas_model" in shown.output


def test_an_ideal_co2_cylinder_below_its_triple_point_warns():
    fast = ["cylinder.pressure=5 MPa", "cylinder.volume=0.5 L", "valve.area=3e-4 m^2"]
    result = pneulaunch.simulate(pneulaunch.load_config(preset="minirobot", overrides=[*CO2, *fast]))
    # the check reads the coldest gas over the integrator's steps: no histories sampled for it
    assert not result.histories.computed
    coldest = float(result["cylinder_temperature"].min())
    assert coldest < gas.CO2_TRIPLE_TEMPERATURE
    assert any(
        w.startswith(f"the ideal carbon_dioxide of the cylinder cools to {coldest:.4g} K")
        for w in result.warnings
    )
    warm = pneulaunch.simulate(pneulaunch.load_config(preset="minirobot"))
    assert not any("triple point" in w for w in warm.warnings)


def test_coast_figures_are_null_without_an_exit_in_both_solvers():
    upright = ["tube.elevation=90 deg", "cylinder.pressure=0.3 MPa", "robot.seal_friction=0 N"]
    config = pneulaunch.load_config(preset="minirobot", overrides=upright)
    result = pneulaunch.simulate(config)
    assert result.outcome == "stalled"
    assert all(result.summary[key] is None for key in COAST_KEYS)
    row = simulate_batch(config).to_dataframe().iloc[0]
    assert all(math.isnan(row[key]) for key in COAST_KEYS)


def test_a_shot_in_air_coasts_against_drag():
    """Air's in-tube C_D is 0 (the air ahead is its own model): the coast takes the head's 0.8."""
    result = pneulaunch.simulate(pneulaunch.load_config("examples/air_bench_launcher.toml"))
    v0, v1 = result.summary["exit_velocity_m_s"], result.summary["coast_velocity_1s_m_s"]
    k = 0.5 * 1.204 * 0.8 * math.pi * 0.05**2 / 4 / 0.5  # drag over mass [1/m], no added mass in air
    assert v1 == pytest.approx(v0 / (1 + k * v0), rel=1e-3)  # dv/dt = -k v^2, level flight
