"""CO2 launches that complete: the tube's charge may condense or deposit (issue 23, item 3).

Throttled saturated CO2 vapour is wet at the tube's pressure, and below the triple point's
5.18 bar it deposits dry ice: the tube's charge is a homogeneous equilibrium mixture on the
real-gas table (``realgas_energy.fluid_from_energy``), vapour and liquid by the lever rule on the
saturation table, vapour and dry ice below the triple point (the table's sublimation line).
"""

from __future__ import annotations

import CoolProp
import numpy as np
import pytest
from CoolProp.CoolProp import PropsSI

import pneulaunch
from pneulaunch.designs import simulate_batch
from pneulaunch.gastables import table
from pneulaunch.physics import realgas, realgas_energy, sublimation

CO2 = table("carbon_dioxide")
TRIPLE = CO2.grid[realgas.G_TTRIPLE]  # [K]
CARTRIDGE = {  # issue 23: a 12 g cartridge (17 mL) behind a 1 g dart in a 13 mm x 0.3 m barrel
    "cylinder": {"gas": "carbon_dioxide", "gas_model": "real", "volume": "17 mL", "fill_mass": "12 g"},
    "valve": {"area": "8 mm^2", "opening_time": "1 ms", "opening_law": "linear"},
    "tube": {"diameter": "13 mm", "length": "0.3 m", "dead_volume": "1 mL"},
    "robot": {"diameter": "13 mm", "length": "30 mm", "mass": "1 g", "seal_friction": "2 N"},
    "environment": {"medium": "air"},
}
BUOY = {  # issue 23: a 0.5 L bottle of 300 g CO2 launching a 3 kg buoy 50 m deep
    "cylinder": {"gas": "carbon_dioxide", "gas_model": "real", "volume": "0.5 L", "fill_mass": "300 g"},
    "valve": {"area": "1 cm^2", "opening_time": "10 ms"},
    "tube": {"diameter": "110 mm", "length": "1.2 m", "dead_volume": "0.5 L"},
    "robot": {"diameter": "105 mm", "length": "0.5 m", "mass": "3 kg", "seal_friction": "20 N"},
    "environment": {"medium": "water", "depth": "50 m"},
}


@pytest.mark.parametrize("temperature", [220.0, 250.0, 280.0, 300.0])
@pytest.mark.parametrize("quality", [0.05, 0.5, 0.91, 0.99])
def test_a_wet_state_from_its_energy_is_coolprops(temperature, quality):
    """The tube's solve: from (rho, U) of a CoolProp two-phase state back to T, P and the
    quality, with a mass of air beside it (the dead volume's)."""
    rho = PropsSI("Dmass", "T", temperature, "Q", quality, "CO2")
    mass, air_capacity = 0.01, 1e-3 * 717.6
    u = realgas.internal_energy(temperature, rho, CO2.grid, CO2.props, CO2.sat)[0]
    target = mass * u + air_capacity * temperature
    found, pressure = realgas_energy.fluid_from_energy(
        target, rho, air_capacity, mass, temperature + 40.0, CO2.grid, CO2.props, CO2.sat
    )
    assert found == pytest.approx(temperature, abs=1e-6)
    assert pressure == pytest.approx(PropsSI("P", "T", temperature, "Q", quality, "CO2"), rel=1e-2)
    assert realgas.phase(found, rho, CO2.grid, CO2.props, CO2.sat)[1] == pytest.approx(quality, abs=5e-3)


def _sublimation_line(temperature):
    """(P [Pa], u_s, u_v [J/kg], v_s, v_v [m^3/kg]) of dry ice and its vapour at T [K]."""
    i, frac = realgas._sat_cell(temperature, CO2.grid)
    row = {k: realgas._linear(CO2.sat, k, i, frac) for k in range(realgas.N_SAT)}
    return (
        row[realgas.SAT_P],
        row[realgas.SAT_U_S],
        row[realgas.SAT_U_V],
        1.0 / row[realgas.SAT_RHO_S],
        1.0 / row[realgas.SAT_RHO_V],
    )


def test_dry_ice_takes_its_sublimation_heat_from_clapeyron():
    """Giauque & Egan (1937): 25.23 kJ/mol at 194.67 K, 573.3 kJ/kg; and below the triple point
    the tube's solve lands on the sublimation line, at its pressure."""
    p, u_s, u_v, v_s, v_v = _sublimation_line(194.67)
    assert p == pytest.approx(101325.0, rel=2e-3)
    assert (u_v + p * v_v) - (u_s + p * v_s) == pytest.approx(25.23e3 / 44.0095e-3, rel=1e-2)
    # the vapour on it is CoolProp's (energies against the saturated vapour at 250 K: the table's
    # u carries an offset)
    _, _, u_250, _, _ = _sublimation_line(250.0)
    vapour = CoolProp.AbstractState("HEOS", "CO2")
    vapour.specify_phase(CoolProp.iphase_gas)  # below the triple point PropsSI refuses the vapour
    vapour.update(CoolProp.PT_INPUTS, p, 194.67)
    expected = vapour.umass() - PropsSI("U", "T", 250.0, "Q", 1, "CO2")
    assert u_v - u_250 == pytest.approx(expected, rel=1e-3)
    rho = 1.0 / (0.5 * v_s + 0.5 * v_v)  # half dry ice by mass
    assert realgas.phase(194.67, rho, CO2.grid, CO2.props, CO2.sat) == (realgas.TWO_PHASE, pytest.approx(0.5))
    u = realgas.internal_energy(194.67, rho, CO2.grid, CO2.props, CO2.sat)[0]
    assert u == pytest.approx(0.5 * (u_s + u_v), rel=1e-9)
    found, pressure = realgas_energy.fluid_from_energy(u, rho, 0.0, 1.0, 230.0, CO2.grid, CO2.props, CO2.sat)
    assert found == pytest.approx(194.67, abs=1e-6)
    assert pressure == pytest.approx(p, rel=1e-9)


@pytest.fixture(scope="module")
def buoy():
    return pneulaunch.simulate(pneulaunch.load_config(BUOY))


def test_the_buoy_bottle_completes_wet_on_the_saturation_line(buoy):
    """It ended at 24 ms, 6.5 cm into the tube, "began to condense at 231 K"; now the run goes
    on with a wet tube, and its budgets close."""
    assert buoy.outcome in ("exited", "stalled") and buoy.outcome != "gas_limit"
    assert buoy.summary["final_displacement_m"] > 0.5
    assert buoy.balances["energy_balance_error"] < 1e-6
    assert buoy.balances["mass_balance_error"] < 1e-12
    h = buoy.histories
    charge = (h["tube_gas_mass"] - h["tube_air_mass"]) / h["tube_gas_volume"]
    air = h["tube_air_mass"] * 287.055 * h["tube_temperature"] / h["tube_gas_volume"]  # Dalton
    wet = [
        k
        for k, (t, rho) in enumerate(zip(h["tube_temperature"], charge, strict=True))
        if t > 216.6 and realgas.in_dome(t, rho, CO2.grid, CO2.sat)
    ]
    assert len(wet) > 10  # the tube is wet for much of the run
    for k in wet:
        saturated = PropsSI("P", "T", h["tube_temperature"][k], "Q", 1, "CO2")
        assert h["tube_pressure"][k] - air[k] == pytest.approx(saturated, rel=1e-2)


@pytest.fixture(scope="module")
def cartridge():
    return pneulaunch.simulate(pneulaunch.load_config(CARTRIDGE))


def test_the_cartridge_completes_through_dry_ice_and_both_solvers_agree(cartridge):
    """It ended at 0.7 ms with "the real gas reaches a limit of its model"; now the tube's charge
    condenses at 0.8 ms, passes the triple point and holds dry ice when the dart leaves."""
    assert cartridge.outcome == "exited"
    assert cartridge.balances["energy_balance_error"] < 1e-6
    assert cartridge.balances["mass_balance_error"] < 1e-12
    h = cartridge.histories
    charge = (h["tube_gas_mass"] - h["tube_air_mass"]) / h["tube_gas_volume"]
    air = h["tube_air_mass"] * 287.055 * h["tube_temperature"] / h["tube_gas_volume"]
    phases = [realgas.phase(t, rho, *CO2)[0] for t, rho in zip(h["tube_temperature"], charge, strict=True)]
    cold = h["tube_temperature"] < TRIPLE - 1e-3
    assert phases[-1] == realgas.TWO_PHASE and cold[-1]  # vapour and dry ice at the exit
    for k in np.flatnonzero(cold):  # on the sublimation line (Span & Wagner 1996, eq. 3.12)
        t = h["tube_temperature"][k]
        line = sublimation.sublimation_pressure("carbon_dioxide", t, TRIPLE, 517964.34)
        assert h["tube_pressure"][k] - air[k] == pytest.approx(line, rel=1e-2)
    row = simulate_batch(pneulaunch.load_config(CARTRIDGE)).to_dataframe().iloc[0]
    assert row["outcome"] == "exited"
    for key in (
        "exit_velocity_m_s",
        "exit_time_s",
        "gas_used_kg",
        "peak_tube_pressure_pa",
        "peak_acceleration_m_s2",
    ):
        assert row[key] == pytest.approx(cartridge.summary[key], rel=5e-4), key
    assert cartridge.summary["exit_velocity_m_s"] == pytest.approx(142.85, rel=1e-3)


@pytest.mark.parametrize("density", [1.0, 5.0, 12.8, 17.0, 60.0, 300.0])
def test_the_tube_solve_is_one_continuous_root(density):
    """T(U) at fixed density rises with U and solves the energy equation everywhere, across the
    dew line and the triple point: once a converged Newton step of 1e-15 K failed the bracket's
    test and a bisection set T 1.7 K off (a cartridge took millions of steps), once a Newton
    step thrown across the metastable nodes came to rest at 358 K and was taken for a gas."""
    mass, air_capacity = 4.5e-5, 1.2e-6 * 717.6
    energies = [
        air_capacity * t + mass * realgas.internal_energy(t, density, CO2.grid, CO2.props, CO2.sat)[0]
        for t in np.linspace(170.0, 300.0, 400)
    ]
    targets = np.linspace(min(energies), max(energies), 3001)
    found = []
    for target in targets:
        guess = target / (air_capacity + mass * 658.0)  # thermo.tube_state's ideal guess
        t = realgas_energy.fluid_from_energy(
            target, density, air_capacity, mass, guess, CO2.grid, CO2.props, CO2.sat
        )[0]
        found.append(t)
        if abs(t - TRIPLE) < 1e-6:  # U(T) jumps by the heat of fusion at the triple point: where
            continue  # the target lies in the jump, solid, liquid and vapour coexist at T_t
        u = realgas.internal_energy(t, density, CO2.grid, CO2.props, CO2.sat)[0]
        assert air_capacity * t + mass * u == pytest.approx(target, rel=1e-8, abs=1e-9)
    assert np.all(np.diff(found) >= -1e-6)  # the plateau's T to its bisection's 1e-9 K
