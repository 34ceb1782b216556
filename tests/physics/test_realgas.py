"""The real-gas model against CoolProp called directly (independent of the model's tables)."""

from __future__ import annotations

import math

import CoolProp
import numpy as np
import pytest

import pneulaunch
from pneulaunch import events, gastables, model, thermo
from pneulaunch.errors import ConfigError
from pneulaunch.parameters import parameters_from_config
from pneulaunch.physics import cylinder, gas, realgas, valve

NAMES = gastables.COOLPROP_NAMES


def state(name: str) -> CoolProp.AbstractState:
    return CoolProp.AbstractState("HEOS", NAMES[name])


def offset(name: str) -> float:
    """The table's shift of u (ideal c_v T of the dilute gas at 293.15 K)."""
    s = state(name)
    s.update(CoolProp.DmassT_INPUTS, gastables.LOWEST_DENSITY, gastables.REFERENCE_TEMPERATURE)
    return gas.get_gas(name).cv * gastables.REFERENCE_TEMPERATURE - s.umass()


def minirobot(*overrides: str) -> pneulaunch.LaunchConfig:
    return pneulaunch.load_config(preset="minirobot", overrides=list(overrides))


CO2_BOTTLE = ("cylinder.gas=carbon_dioxide", "cylinder.gas_model=real", "cylinder.volume=2 L")


@pytest.mark.parametrize(
    ("name", "pressure", "temperature"),
    [
        ("air", 30e6, 293.15),
        ("nitrogen", 20e6, 250.0),
        ("helium", 10e6, 320.0),
        ("carbon_dioxide", 5e6, 293.15),  # a dense gas, Z = 0.68
        ("carbon_dioxide", 6e6, 293.15),  # a compressed liquid
        ("carbon_dioxide", 9e6, 320.0),  # supercritical
    ],
)
def test_initial_mass_is_coolprops_density_times_volume(name, pressure, temperature):
    config = minirobot(
        f"cylinder.gas={name}", "cylinder.gas_model=real", f"cylinder.pressure={pressure}",
        f"cylinder.temperature={temperature}", "cylinder.volume=50 mL",
    )  # fmt: skip
    p = parameters_from_config(config)
    s = state(name)
    s.update(CoolProp.PT_INPUTS, pressure, temperature)
    assert model.initial_state(p)[model.M_B] == pytest.approx(s.rhomass() * 50e-6, rel=2e-3)


def test_the_issues_co2_charge_holds_39_g_not_5_g():
    """50 mL at 6 MPa and 20 degC: CO2 is liquid there (saturation at 5.73 MPa)."""
    real = parameters_from_config(
        minirobot(
            "cylinder.gas=carbon_dioxide",
            "cylinder.gas_model=real",
            "cylinder.pressure=6 MPa",
            "cylinder.volume=50 mL",
        )
    )
    assert model.initial_state(real)[model.M_B] * 1e3 == pytest.approx(39.13, abs=0.06)
    with pytest.raises(ConfigError, match=r'saturation pressure \(5\.729 MPa\).*gas_model = "real"'):
        minirobot("cylinder.gas=carbon_dioxide", "cylinder.pressure=6 MPa", "cylinder.volume=50 mL")
    assert thermo.cylinder_phase(model.initial_state(real)[model.M_B], 293.15, real)[0] == realgas.LIQUID


def test_a_cartridge_by_fill_mass_is_at_the_saturation_pressure_and_mostly_liquid():
    config = minirobot(*CO2_BOTTLE, "cylinder.volume=17 mL", "cylinder.fill_mass=12 g")
    p = parameters_from_config(config)
    s = state("carbon_dioxide")
    s.update(CoolProp.QT_INPUTS, 1.0, 293.15)
    assert p.cylinder_pressure == pytest.approx(s.p(), rel=2e-4)
    s.update(CoolProp.DmassT_INPUTS, 0.012 / 17e-6, 293.15)
    code, liquid = thermo.cylinder_phase(0.012, 293.15, p)
    assert code == realgas.TWO_PHASE
    assert liquid == pytest.approx(0.012 * (1.0 - s.Q()), rel=1e-3)  # 11.6 g of the 12 g


@pytest.mark.parametrize("name", ["air", "carbon_dioxide"])
def test_table_pressure_and_energy_follow_coolprop_in_the_gas(name):
    g = gastables.table(name)
    s = state(name)
    shift = offset(name)
    rng = np.random.default_rng(7)
    worst_p, worst_u = 0.0, 0.0
    for _ in range(400):
        t = rng.uniform(230.0, 500.0)
        pressure = math.exp(rng.uniform(math.log(1e5), math.log(30e6)))
        s.update(CoolProp.PT_INPUTS, pressure, t)
        if s.phase() not in (CoolProp.iphase_gas, CoolProp.iphase_supercritical_gas):
            continue
        rho = s.rhomass()
        found = realgas.fluid_state(t, rho, *g)
        worst_p = max(worst_p, abs(found[0] / pressure - 1.0))
        worst_u = max(worst_u, abs(found[4] - (s.umass() + shift)) / (s.cvmass() * t))
    assert worst_p < 3e-3
    assert worst_u < 5e-4


def test_two_phase_pressure_and_energy_follow_coolprop():
    g = gastables.table("carbon_dioxide")
    s = state("carbon_dioxide")
    shift = offset("carbon_dioxide")
    for t in np.linspace(220.0, 300.0, 17):
        for quality in (0.05, 0.5, 0.95):
            s.update(CoolProp.QT_INPUTS, quality, t)
            found = realgas.fluid_state(t, s.rhomass(), *g)
            assert found[0] == pytest.approx(s.p(), rel=1e-3)
            assert found[4] == pytest.approx(s.umass() + shift, abs=300.0)  # of a 150-300 kJ/kg latent heat
            assert realgas.phase(t, s.rhomass(), *g) == (realgas.TWO_PHASE, pytest.approx(quality, abs=2e-3))


def coolprop_nozzle(name: str, h0: float, s0: float, p0: float, ratio: float | None = None) -> float:
    """Isentropic mass flux [kg/(m^2 s)]: at the pressure ratio given, or the largest (choked)."""
    s = state(name)

    def flux(r: float) -> float:
        s.update(CoolProp.PSmass_INPUTS, r * p0, s0)
        return s.rhomass() * math.sqrt(2.0 * (h0 - s.hmass()))

    if ratio is not None:
        return flux(ratio)
    rs = np.linspace(0.3, 0.95, 131)
    values = [flux(r) for r in rs]
    k = int(np.argmax(values))
    fine = np.linspace(rs[max(k - 1, 0)], rs[min(k + 1, len(rs) - 1)], 101)
    return max(flux(r) for r in fine)


@pytest.mark.parametrize(
    ("name", "pressure", "temperature"), [("air", 30e6, 293.15), ("nitrogen", 2e6, 293.15)]
)
def test_valve_flow_of_a_dense_gas_is_coolprops_isentropic_nozzle(name, pressure, temperature):
    g = gastables.table(name)
    species = gas.get_gas(name)
    beta, c_star = species.critical_pressure_ratio, valve.choked_flow_function(species.kappa, species.R)
    s = state(name)
    s.update(CoolProp.PT_INPUTS, pressure, temperature)
    h0, s0, rho = s.hmass(), s.smass(), s.rhomass()
    found = realgas.fluid_state(temperature, rho, *g)

    def model_flux(r: float) -> float:
        return valve.real_gas_mass_flow(
            1.0,
            1.0,
            found[0],
            found[2],
            found[3],
            *found[7:],
            r * found[0],
            species.kappa,
            species.R,
            beta,
            c_star,
        )

    assert model_flux(0.2) == pytest.approx(coolprop_nozzle(name, h0, s0, pressure), rel=3e-3)
    for r in (0.7, 0.85, 0.95):
        assert model_flux(r) == pytest.approx(coolprop_nozzle(name, h0, s0, pressure, r), rel=0.02)


def test_a_two_phase_cylinder_feeds_the_valve_saturated_vapour():
    g = gastables.table("carbon_dioxide")
    species = gas.get_gas("carbon_dioxide")
    beta, c_star = species.critical_pressure_ratio, valve.choked_flow_function(species.kappa, species.R)
    s = state("carbon_dioxide")
    s.update(CoolProp.QT_INPUTS, 1.0, 293.15)
    expected = coolprop_nozzle("carbon_dioxide", s.hmass(), s.smass(), s.p())
    found = realgas.fluid_state(293.15, 700.0, *g)  # a cartridge, mostly liquid
    assert found[1] == pytest.approx(s.hmass() + offset("carbon_dioxide"), abs=200.0)  # h of the vapour
    flow = valve.real_gas_mass_flow(
        1.0, 1.0, found[0], found[2], found[3], *found[7:], 1e5, species.kappa, species.R, beta, c_star
    )
    assert flow == pytest.approx(expected, rel=3e-3)


def test_real_and_ideal_agree_where_the_gas_is_ideal():
    """At 5 bar air is within 0.1 % of ideal: the launch, the charge, the valve and the energy
    agree (what is left is c_v's rise with temperature, 0.3 % at 350 K)."""
    bench = "examples/air_bench_launcher.toml"
    ideal = pneulaunch.simulate(pneulaunch.load_config(bench, overrides=["cylinder.pressure=5 bar"]))
    real = pneulaunch.simulate(
        pneulaunch.load_config(bench, overrides=["cylinder.pressure=5 bar", "cylinder.gas_model=real"])
    )
    assert real.exited and ideal.exited
    assert real.summary["exit_velocity_m_s"] == pytest.approx(ideal.summary["exit_velocity_m_s"], rel=3e-3)
    assert real.summary["initial_gas_mass_kg"] == pytest.approx(
        ideal.summary["initial_gas_mass_kg"], rel=3e-3
    )
    assert real.summary["stored_energy_j"] == pytest.approx(ideal.summary["stored_energy_j"], rel=1e-2)
    g = gastables.table("air")
    air = gas.get_gas("air")
    found = realgas.fluid_state(293.15, 1.0, *g)  # 0.084 MPa
    ideal_flux = air.R**-0.5 * valve.choked_flow_function(air.kappa, 1.0) / math.sqrt(293.15)
    assert found[2] == pytest.approx(ideal_flux, rel=1e-3)
    assert found[3] == pytest.approx(air.critical_pressure_ratio, rel=1e-3)


def test_what_is_left_in_a_single_phase_cylinder_has_expanded_isentropically():
    result = pneulaunch.simulate(
        minirobot("cylinder.gas_model=real", "cylinder.pressure=20 MPa", "valve.area=2 cm^2")
    )
    assert result.exited
    s = state("air")
    s.update(CoolProp.PT_INPUTS, 20e6, 293.15)
    s0 = s.smass()
    left = result.summary["initial_gas_mass_kg"] - result.summary["gas_used_kg"]
    s.update(CoolProp.DmassSmass_INPUTS, left / 0.03, s0)
    assert result.summary["cylinder_pressure_at_exit_pa"] == pytest.approx(s.p(), rel=2e-3)
    assert result.summary["cylinder_temperature_at_exit_k"] == pytest.approx(s.T(), rel=1e-3)


def test_a_two_phase_reservoir_follows_the_equilibrium_vapour_draw():
    """d(m u) = h_v dm integrated with CoolProp alone, to the mass the launch drew."""
    result = pneulaunch.simulate(minirobot(*CO2_BOTTLE, "cylinder.fill_mass=1.3 kg"))
    assert result.exited and result.summary["cylinder_phase_at_exit"] == "two_phase"
    s = state("carbon_dioxide")
    volume, mass = 2e-3, 1.3
    s.update(CoolProp.DmassT_INPUTS, mass / volume, 293.15)
    energy = mass * s.umass()
    drawn = result.summary["gas_used_kg"]
    steps = 200
    dm = drawn / steps
    for _ in range(steps):  # midpoint rule on the vapour's enthalpy
        s.update(CoolProp.DmassUmass_INPUTS, mass / volume, energy / mass)
        s.update(CoolProp.QT_INPUTS, 1.0, s.T())
        half_mass, half_energy = mass - 0.5 * dm, energy - 0.5 * dm * s.hmass()
        s.update(CoolProp.DmassUmass_INPUTS, half_mass / volume, half_energy / half_mass)
        s.update(CoolProp.QT_INPUTS, 1.0, s.T())
        mass, energy = mass - dm, energy - dm * s.hmass()
    s.update(CoolProp.DmassUmass_INPUTS, mass / volume, energy / mass)
    assert result.summary["cylinder_pressure_at_exit_pa"] == pytest.approx(s.p(), rel=2e-3)
    assert result.summary["cylinder_temperature_at_exit_k"] == pytest.approx(s.T(), abs=0.1)
    assert result.summary["cylinder_liquid_at_exit_kg"] == pytest.approx(mass * (1.0 - s.Q()), rel=2e-3)


def test_stored_energy_is_coolprops_isentropic_work_to_ambient():
    g = gastables.table("air")
    s = state("air")
    s.update(CoolProp.PT_INPUTS, 2e6, 293.15)
    mass, u0, s0 = s.rhomass() * 0.03, s.umass(), s.smass()
    s.update(CoolProp.PSmass_INPUTS, 0.244e6, s0)
    expected = mass * (u0 - s.umass()) - 0.244e6 * (mass / s.rhomass() - 0.03)
    assert realgas.stored_energy(mass, 293.15, 0.03, 0.244e6, *g) == pytest.approx(expected, rel=2e-4)
    # 2 % below the ideal gas's closed form: the real expansion to 160 K
    assert expected / cylinder.stored_energy(2e6, 0.03, 0.244e6, 1.4) == pytest.approx(0.981, abs=2e-3)


def test_a_cartridges_stored_energy_stops_at_the_triple_point():
    g = gastables.table("carbon_dioxide")
    s = state("carbon_dioxide")
    s.update(CoolProp.DmassT_INPUTS, 0.012 / 17e-6, 293.15)
    u0, s0 = s.umass(), s.smass()
    s.update(CoolProp.QT_INPUTS, 0.0, 216.592)
    s_l, u_l, v_l = s.smass(), s.umass(), 1.0 / s.rhomass()
    s.update(CoolProp.QT_INPUTS, 1.0, 216.592)
    s_v, u_v, v_v = s.smass(), s.umass(), 1.0 / s.rhomass()
    x = (s0 - s_l) / (s_v - s_l)
    expected = 0.012 * (u0 - u_l - x * (u_v - u_l)) - 101325.0 * (0.012 * (v_l + x * (v_v - v_l)) - 17e-6)
    assert realgas.stored_energy(0.012, 293.15, 17e-6, 101325.0, *g) == pytest.approx(expected, rel=1e-3)


def test_the_sublimation_line_is_span_and_wagners():
    g = gastables.table("carbon_dioxide")
    assert realgas.saturation(194.686, g.grid, g.sat)[0] == pytest.approx(
        101325.0, rel=2e-3
    )  # dry ice at 1 atm


def test_a_tube_that_deposits_dry_ice_goes_on():
    """A 12 g cartridge in the air bench launcher: the CO2 expanding in the tube gets cold enough
    to deposit dry ice (its partial pressure meets the sublimation line). The run ended there
    ("tube_condensation") before issue 23; the tube's charge is now vapour and dry ice
    (tests/physics/test_tube_phases.py), and the launch completes, the same in both solvers."""
    config = pneulaunch.load_config(
        "examples/air_bench_launcher.toml",
        overrides=[*CO2_BOTTLE, "cylinder.volume=17 mL", "cylinder.fill_mass=12 g", "valve.area=0.2 cm^2",
                   "valve.opening_time=1 ms", "robot.mass=50 g", "environment.ahead_model=column"],
    )  # fmt: skip
    result = pneulaunch.simulate(config)
    assert result.outcome == "exited" and result.summary["gas_limit"] is None
    assert min(result.histories["tube_temperature"]) < 216.592
    assert result.balances["energy_balance_error"] < 1e-6
    from pneulaunch.solvers.batch import simulate_batch

    batch = simulate_batch(config)
    assert batch.outcome[0] == "exited"
    assert batch.exit_velocity_m_s[0] == pytest.approx(result.summary["exit_velocity_m_s"], rel=1e-4)


def test_each_limit_is_named_at_its_state():
    p = parameters_from_config(minirobot(*CO2_BOTTLE, "cylinder.fill_mass=1.3 kg"))
    y = model.initial_state(p)
    assert events.gas_limit_margin(0.0, y, p) < 0.0
    at_triple = y.copy()
    at_triple[model.T_B] = 216.592
    assert events.gas_limit(at_triple, p) == thermo.TRIPLE_POINT
    hot = y.copy()
    hot[model.T_B] = realgas.highest_temperature(p.gas_grid)
    assert events.gas_limit(hot, p) == thermo.TABLE_RANGE
    ideal = parameters_from_config(minirobot())
    assert events.gas_limit_margin(0.0, model.initial_state(ideal), ideal) == -1.0  # never fires


def test_the_budgets_close_and_the_solvers_agree_for_real_gases():
    from pneulaunch.solvers.batch import simulate_batch

    for overrides in (
        ("cylinder.gas_model=real", "cylinder.pressure=20 MPa"),
        (*CO2_BOTTLE, "cylinder.fill_mass=1.3 kg"),
    ):
        config = minirobot(*overrides)
        result = pneulaunch.simulate(config)
        assert result.balances["energy_balance_error"] < 1e-5
        assert result.balances["mass_balance_error"] < 1e-12
        batch = simulate_batch(config)
        assert batch.exit_velocity_m_s[0] == pytest.approx(result.summary["exit_velocity_m_s"], rel=1e-5)
        assert batch.figures["initial_gas_mass_kg"][0] == pytest.approx(result.summary["initial_gas_mass_kg"])
        assert batch.cylinder_phase_at_exit[0] == result.summary["cylinder_phase_at_exit"]


def test_the_tube_starts_with_air_and_keeps_it():
    """A helium charge: the dead volume holds air, which stays in the tube (no back-flow or leak)."""
    result = pneulaunch.simulate(minirobot("cylinder.gas=helium"))
    p = parameters_from_config(minirobot("cylinder.gas=helium"))
    y0 = model.initial_state(p)
    air = gas.mass_from_state(p.ambient_pressure, 293.15, p.dead_volume, gas.get_gas("air").R)
    assert y0[model.M_AIR] == pytest.approx(air) and y0[model.M_E] == pytest.approx(air)
    assert result["tube_air_mass"][-1] == pytest.approx(air, rel=1e-9)
    assert result.balances["energy_balance_error"] < 1e-6


@pytest.mark.parametrize(
    ("overrides", "warned"),
    [
        (("cylinder.gas=carbon_dioxide", "cylinder.pressure=5 MPa"), True),
        (("cylinder.pressure=30 MPa",), True),
        ((), False),
        (("cylinder.gas=carbon_dioxide", "cylinder.pressure=5 MPa", "cylinder.gas_model=real"), False),
    ],
)
def test_the_ideal_gas_warns_where_it_is_off_by_more_than_2_percent(overrides, warned):
    warnings = pneulaunch.simulate(minirobot(*overrides)).warnings
    named = [w for w in warnings if 'gas_model = "real"' in w]
    assert bool(named) == warned
    assert all("\n" not in w for w in warnings)


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (("cylinder.temperature=200 K",), "cylinder.temperature: must be within"),
        (("cylinder.pressure=5.7291 MPa",), "cylinder.pressure: 5.7291e+06 Pa is the saturation pressure"),
        (("cylinder.fill_mass=30 kg",), "cylinder.fill_mass: 30 kg in 0.002 m^3 is denser than"),
        (("cylinder.fill_mass=1 g",), "cylinder.fill_mass: must exceed the ambient pressure"),
    ],
)
def test_a_real_gas_state_outside_its_model_is_a_one_line_error(overrides, message):
    from typer.testing import CliRunner

    from pneulaunch.cli import app

    args = ["simulate", "--json"]
    for assignment in (*CO2_BOTTLE, "cylinder.pressure=5 MPa", *overrides):
        args += ["--set", assignment]
    result = CliRunner().invoke(app, args)
    assert result.exit_code != 0
    assert message in result.output
    assert len(result.output.strip().splitlines()) == 1 and "Traceback" not in result.output


def test_pressure_and_fill_mass_replace_each_other_on_the_command_line_but_not_in_a_file(tmp_path):
    config = minirobot(*CO2_BOTTLE, "cylinder.fill_mass=1.3 kg")  # the preset gives a pressure
    assert config.cylinder.pressure is None and config.cylinder.fill_mass == 1.3
    text = (tmp_path / "both.toml").write_text(
        '[cylinder]\npressure = "2 MPa"\nfill_mass = "1 kg"\nvolume = "2 L"\n', encoding="utf-8"
    )
    assert text
    with pytest.raises(
        pneulaunch.ConfigError, match=r"cylinder\.pressure: give the cylinder's pressure or its fill_mass"
    ):
        pneulaunch.load_config(tmp_path / "both.toml")


def test_the_json_summary_names_the_phase_and_the_limit():
    import json

    from typer.testing import CliRunner

    from pneulaunch.cli import app

    args = ["simulate", "--json"]
    for assignment in (*CO2_BOTTLE, "cylinder.fill_mass=1.3 kg"):
        args += ["--set", assignment]
    summary = json.loads(CliRunner().invoke(app, args).stdout)
    assert summary["cylinder_phase_at_exit"] == "two_phase"
    assert summary["gas_limit"] is None
    assert summary["initial_gas_mass_kg"] == pytest.approx(1.3)
    assert summary["initial_cylinder_pressure_pa"] == pytest.approx(5.729e6, rel=1e-3)
    assert 1.0 < summary["cylinder_liquid_at_exit_kg"] < 1.3
    assert 270.0 < summary["cylinder_temperature_at_exit_k"] < 293.15  # evaporation cooled it


def test_a_small_bottle_emptied_fast_stops_at_the_triple_point_in_both_solvers():
    """20 g of two-phase CO2 in 0.1 L behind a 1 cm^2 valve: evaporation cools the bottle to the
    triple point within 30 ms; the run ends there (dry ice), the same in both solvers."""
    from pneulaunch.solvers.batch import simulate_batch

    config = pneulaunch.load_config(
        "examples/air_bench_launcher.toml",
        overrides=[*CO2_BOTTLE, "cylinder.volume=0.1 L", "cylinder.fill_mass=20 g", "valve.area=1 cm^2",
                   "robot.mass=5 kg", "tube.length=3 m", "tube.dead_volume=5 L",
                   "environment.ahead_model=column"],
    )  # fmt: skip
    result = pneulaunch.simulate(config)
    assert (result.outcome, result.summary["gas_limit"]) == ("gas_limit", "triple_point")
    assert result.summary["final_cylinder_temperature_k"] == pytest.approx(216.592, abs=0.05)
    assert "dry ice" in result.reason and "\n" not in result.reason
    batch = simulate_batch(config)
    assert (batch.outcome[0], batch.gas_limit[0]) == ("gas_limit", "triple_point")
    # the limit is where the cylinder's temperature creeps onto the triple point (its margin's
    # slope is small there): the solvers' tolerances place it 1.5e-4 apart (5 us of 35 ms)
    assert batch.final_time_s[0] == pytest.approx(result.summary["final_time_s"], rel=3e-4)


def test_a_batch_pressure_replaces_the_base_fill_mass():
    """Varying cylinder.pressure on a config given by fill_mass: the pressure decides the charge,
    as on the command line (the two keys replace each other)."""
    from pneulaunch.solvers.batch import simulate_batch

    config = minirobot("cylinder.fill_mass=0.5 kg")
    batch = simulate_batch(config, {"cylinder.pressure": [2e6]})
    single = pneulaunch.simulate(minirobot("cylinder.pressure=2 MPa"))
    assert batch.figures["initial_gas_mass_kg"][0] == pytest.approx(single.summary["initial_gas_mass_kg"])
    assert batch.exit_velocity_m_s[0] == pytest.approx(single.summary["exit_velocity_m_s"], rel=1e-5)


def _bisected_density(target: float, temperature: float, g: gastables.GasTable) -> float:
    """The lowest density with P >= target by plain bisection in ln rho (the search before the
    bracketed regula falsi of realgas.density_from_pressure)."""
    lo = g.grid[realgas.G_LR0] - 30.0
    hi = math.log(realgas.highest_density(g.grid))
    if realgas.pressure(temperature, math.exp(hi), *g) < target:
        return math.nan
    while hi - lo > 1e-13:
        mid = 0.5 * (lo + hi)
        if realgas.pressure(temperature, math.exp(mid), *g) < target:
            lo = mid
        else:
            hi = mid
    return math.exp(hi)


@pytest.mark.parametrize("name", ["air", "carbon_dioxide", "nitrogen"])
def test_the_density_search_finds_the_bisections_root(name):
    """The regula falsi search (about 20 table lookups a density, 50 bisecting) lands where the
    bisection does: in the gas, the liquid and, at the saturation pressure, on the vapour side of
    the flat dome."""
    g = gastables.table(name)
    cases = [(1e5, 293.15), (2e6, 250.0), (20e6, 300.0), (0.244e6, 200.0)]
    if name == "carbon_dioxide":
        p_sat = realgas.saturation(280.0, g.grid, g.sat)[0]
        cases += [(p_sat, 280.0), (8e6, 280.0)]
    for target, temperature in cases:
        found = realgas.density_from_pressure(target, temperature, *g)
        expected = _bisected_density(target, temperature, g)
        assert math.isnan(found) == math.isnan(expected), (target, temperature)
        assert math.isnan(found) or found == pytest.approx(expected, rel=1e-12), (target, temperature)
    if name == "carbon_dioxide":
        rho_v = realgas.saturation(280.0, g.grid, g.sat)[2]
        assert realgas.density_from_pressure(p_sat, 280.0, *g) == pytest.approx(rho_v, rel=1e-9)
        # below the triple point the table's densest state (on the sublimation line) is at 155 kPa
        assert math.isnan(realgas.density_from_pressure(0.244e6, 200.0, *g))
