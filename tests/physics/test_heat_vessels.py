"""Heat per vessel and its sanity bound (issue 23, item 5)."""

from __future__ import annotations

import numpy as np
import pytest

import pneulaunch
from pneulaunch.designs import simulate_batch
from pneulaunch.errors import ConfigError


def run(*overrides: str):
    return pneulaunch.simulate(pneulaunch.load_config(preset="minirobot", overrides=list(overrides)))


def test_each_vessel_takes_its_own_model_and_the_old_key_both():
    both = run("heat_transfer.model=isothermal")
    split = run("heat_transfer.cylinder_model=isothermal", "heat_transfer.tube_model=isothermal")
    assert split.summary["exit_velocity_m_s"] == both.summary["exit_velocity_m_s"]
    cylinder_only = run("heat_transfer.cylinder_model=isothermal")
    assert np.ptp(cylinder_only["cylinder_temperature"]) == 0.0  # held at 20 degC
    assert np.all(cylinder_only["heat_into_tube"] == 0.0)  # the tube stays adiabatic
    assert cylinder_only["heat_into_cylinder"][-1] > 0.0
    tube_only = run("heat_transfer.model=adiabatic", "heat_transfer.tube_model=convective")
    assert np.all(tube_only["heat_into_cylinder"] == 0.0) and tube_only["heat_into_tube"][-1] < 0.0
    # a warmed bottle pushes harder; a cooled tube gas (compressed above 20 degC) less
    assert run().summary["exit_velocity_m_s"] < both.summary["exit_velocity_m_s"]
    assert both.summary["exit_velocity_m_s"] < cylinder_only.summary["exit_velocity_m_s"]
    for result in (cylinder_only, tube_only):
        assert result.balances["energy_balance_error"] < 1e-6
        assert result.balances["mass_balance_error"] < 1e-12
        row = simulate_batch(result.config).to_dataframe().iloc[0]  # the kernel's twin agrees
        assert row["exit_velocity_m_s"] == pytest.approx(result.summary["exit_velocity_m_s"], rel=1e-5)


def test_the_coefficient_needs_a_convective_vessel():
    with pytest.raises(ConfigError, match=r"heat_transfer\.coefficient: only used with a 'convective' model"):
        pneulaunch.load_config(preset="minirobot", overrides=["heat_transfer.coefficient=50 W/(m^2 K)"])
    pneulaunch.load_config(
        preset="minirobot",
        overrides=["heat_transfer.tube_model=convective", "heat_transfer.coefficient=50 W/(m^2 K)"],
    )


def test_heat_beyond_what_the_walls_could_pass_warns_naming_the_power():
    """Isothermal holds the minirobot's 30 L bottle at 20 degC over 0.2 s: 5 kJ at up to 24 kW,
    where the bottle's wall at 10 x its natural convection passes under 1 kW."""
    isothermal = run("heat_transfer.model=isothermal")
    warned = [w for w in isothermal.warnings if "heat model books" in w]
    assert len(warned) == 1 and warned[0].startswith("the isothermal heat model books")
    assert "into the cylinder gas" in warned[0] and " kW" in warned[0]
    assert not any("heat model books" in w for w in run("heat_transfer.model=convective").warnings)
    forced = run("heat_transfer.model=convective", "heat_transfer.coefficient=1e5 W/(m^2 K)")
    assert any(w.startswith("the convective heat model books") for w in forced.warnings)
