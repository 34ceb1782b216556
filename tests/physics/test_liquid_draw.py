"""A liquid draw (dip tube, inverted bottle): ``cylinder.draw = "liquid"`` (issue 23, item 4).

The saturated liquid flashes through the valve: its choked flux is the homogeneous equilibrium
(HEM) one, the largest rho sqrt(2 (h0 - h)) along the isentrope from the saturated liquid,
tabulated with the saturation table (``realgas.SAT_L_NOZZLE``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from CoolProp.CoolProp import PropsSI
from scipy.optimize import brentq

import pneulaunch
from pneulaunch.designs import simulate_batch
from pneulaunch.gastables import table
from pneulaunch.physics import realgas

CO2 = table("carbon_dioxide")
BOTTLE = [
    "cylinder.gas=carbon_dioxide",
    "cylinder.gas_model=real",
    "cylinder.volume=2 L",
    "cylinder.fill_mass=1.3 kg",
]


def coolprop_hem_flux(temperature: float) -> tuple[float, float]:
    """(G* [kg/(m^2 s)], r*) of saturated liquid CO2 at T, straight from CoolProp: the largest
    flux over 4,000 throat pressures down to the triple point's or 0.2 of the inlet's."""
    p0 = PropsSI("P", "T", temperature, "Q", 0, "CO2")
    h0, s0 = PropsSI("H", "T", temperature, "Q", 0, "CO2"), PropsSI("S", "T", temperature, "Q", 0, "CO2")
    throats = np.linspace(max(0.2 * p0, 5.2e5), 0.9999 * p0, 4000)
    fluxes = [
        PropsSI("D", "P", p, "S", s0, "CO2")
        * math.sqrt(2.0 * max(h0 - PropsSI("H", "P", p, "S", s0, "CO2"), 0.0))
        for p in throats
    ]
    k = int(np.argmax(fluxes))
    return fluxes[k], throats[k] / p0


@pytest.mark.parametrize("temperature", [220.0, 240.0, 260.0, 280.0, 293.15, 300.0])
def test_the_liquids_critical_flux_is_coolprops_hem(temperature):
    flux, ratio = coolprop_hem_flux(temperature)
    rho = PropsSI("D", "T", temperature, "Q", 0.5, "CO2")  # any two-phase state at T
    state = realgas.fluid_state(temperature, rho, *CO2, True)
    assert state[0] * state[2] == pytest.approx(flux, rel=2e-2)  # P * G*/P
    assert state[3] == pytest.approx(ratio, abs=5e-3)
    assert state[1] == pytest.approx(
        realgas._linear(CO2.sat, realgas.SAT_H_L, *realgas._sat_cell(temperature, CO2.grid))
    )
    vapour = realgas.fluid_state(temperature, rho, *CO2)
    assert state[0] * state[2] > 1.3 * vapour[0] * vapour[2]  # the liquid carries more mass


def test_leungs_omega_method_agrees_where_it_holds():
    """An independent check at low reduced pressure (240 K, 1.28 MPa): Leung's omega method for a
    saturated liquid (J. Loss Prev. 3 (1990) 27), which approximates the HEM there."""
    t = 240.0
    p0 = PropsSI("P", "T", t, "Q", 0, "CO2")
    v_l, v_v = 1.0 / PropsSI("D", "T", t, "Q", 0, "CO2"), 1.0 / PropsSI("D", "T", t, "Q", 1, "CO2")
    h_lv = PropsSI("H", "T", t, "Q", 1, "CO2") - PropsSI("H", "T", t, "Q", 0, "CO2")
    omega = PropsSI("C", "T", t, "Q", 0, "CO2") * t * p0 / v_l * ((v_v - v_l) / h_lv) ** 2
    eta = brentq(
        lambda e: (
            e**2 + (omega**2 - 2 * omega) * (1 - e) ** 2 + 2 * omega**2 * math.log(e) + 2 * omega**2 * (1 - e)
        ),
        0.05,
        0.9999,
    )
    leung = eta * math.sqrt(p0 / (v_l * omega))
    state = realgas.fluid_state(t, 50.0, *CO2, True)
    assert state[0] * state[2] == pytest.approx(leung, rel=2e-2)


def test_a_single_phase_charge_draws_itself_whatever_the_draw():
    for t, rho in ((293.15, 100.0), (293.15, 900.0), (320.0, 400.0)):  # gas, liquid, supercritical
        assert realgas.fluid_state(t, rho, *CO2, True) == realgas.fluid_state(t, rho, *CO2)


def test_an_ideal_gas_has_no_liquid_to_draw():
    with pytest.raises(pneulaunch.ConfigError, match=r'cylinder.draw: "liquid" needs gas_model = "real"'):
        pneulaunch.load_config(preset="minirobot", overrides=["cylinder.draw=liquid"])


def test_a_bottle_drawn_through_a_dip_tube():
    """The minirobot from a 2 L bottle of 1.3 kg: the liquid draw carries nearly twice the
    mass (the tube's charge is wet: the flashed liquid) and cools the bottle less (the liquid
    takes no heat of evaporation with it); the budgets close, and both solvers agree."""
    runs = {}
    for draw in ("vapour", "liquid"):
        config = pneulaunch.load_config(preset="minirobot", overrides=[*BOTTLE, f"cylinder.draw={draw}"])
        runs[draw] = result = pneulaunch.simulate(config)
        assert result.outcome == "exited"
        assert result.balances["energy_balance_error"] < 1e-6
        assert result.balances["mass_balance_error"] < 1e-12
        batch = simulate_batch(config).to_dataframe().iloc[0]
        assert batch["exit_velocity_m_s"] == pytest.approx(result.summary["exit_velocity_m_s"], rel=1e-5)
    vapour, liquid = runs["vapour"].summary, runs["liquid"].summary
    assert liquid["gas_used_kg"] > 1.6 * vapour["gas_used_kg"]
    assert liquid["exit_velocity_m_s"] > 1.1 * vapour["exit_velocity_m_s"]
    assert liquid["cylinder_temperature_at_exit_k"] > vapour["cylinder_temperature_at_exit_k"] + 3.0
    h = runs["liquid"].histories
    charge = (h["tube_gas_mass"] - h["tube_air_mass"]) / h["tube_gas_volume"]
    assert any(
        realgas.in_dome(t, rho, CO2.grid, CO2.sat)
        for t, rho in zip(h["tube_temperature"], charge, strict=True)
    )
