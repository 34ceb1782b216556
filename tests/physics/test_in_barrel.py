"""Issue 13: the gas ahead, heat transfer, blow-by, inclined tubes and the refined resistance,
each against a closed form or a conservation law, in both solvers."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pneulaunch
from pneulaunch.errors import ConfigError
from pneulaunch.physics import ahead, heat, robot
from pneulaunch.solvers.batch import simulate_batch

G = 9.80665


def piston(p0: float, v0: float, mass: float, **extra: dict) -> dict:
    """A frictionless piston driven by a charge through a huge instant valve, in air with ambient
    pressure on the face: the set-up of the textbook closed forms."""
    config = {
        "cylinder": {"pressure": p0, "volume": v0},
        "valve": {"area": 0.05, "opening_law": "instant", "discharge_coefficient": 1.0},
        "tube": {"diameter": 0.1001, "length": 0.8, "dead_volume": 1e-6},
        "robot": {"diameter": 0.1, "length": 0.2, "mass": mass},
        "environment": {"medium": "air", "ahead_model": "ambient"},
    }
    for table, values in extra.items():
        config.setdefault(table, {}).update(values)
    return config


AREA = math.pi / 4 * 0.1**2


def adiabatic_work(p0: float, v0: float, v1: float, kappa: float = 1.4) -> float:
    return p0 * v0 / (kappa - 1) * (1 - (v0 / v1) ** (kappa - 1))


def test_isothermal_expansion_matches_its_closed_form():
    """Isothermal: W = P0 V0 ln(V1/V0), the gas held at T0 by the heat the budget books."""
    p0, v0, mass = 1e6, 1e-3, 10.0
    result = pneulaunch.simulate(piston(p0, v0, mass, heat_transfer={"model": "isothermal"}))
    assert result.exited
    volume0 = v0 + 1e-6
    pressure0 = (p0 * v0 + 101325.0 * 1e-6) / volume0  # cylinder and dead volume mix at T0
    work = pressure0 * volume0 * math.log((volume0 + AREA * 0.8) / volume0) - 101325.0 * AREA * 0.8
    assert result.summary["exit_velocity_m_s"] == pytest.approx(math.sqrt(2 * work / mass), rel=2e-3)
    assert np.allclose(result["cylinder_temperature"], 293.15, rtol=1e-9)
    assert np.allclose(result["tube_temperature"][1:], 293.15, rtol=1e-6)
    assert result.balances["heat_into_tube_j"] > 0  # the expanding gas is kept warm
    assert result.balances["energy_balance_error"] < 1e-6
    adiabatic = pneulaunch.simulate(piston(p0, v0, mass)).summary["exit_velocity_m_s"]
    assert result.summary["exit_velocity_m_s"] > adiabatic


def test_vertical_shot_pays_m_g_l():
    """A vertical shot: 1/2 m v^2 = adiabatic work - P_a A L - m g L, and the budget books m g L."""
    p0, v0, mass = 1e6, 1e-3, 10.0
    result = pneulaunch.simulate(piston(p0, v0, mass, tube={"elevation": "90 deg"}))
    work = adiabatic_work(p0, v0 + 1e-6, v0 + 1e-6 + AREA * 0.8) - 101325.0 * AREA * 0.8
    back_air = result.balances["back_pressure_work_j"] - 101325.0 * AREA * 0.8  # the air's own head
    expected = math.sqrt(2 / mass * (work - mass * G * 0.8 - back_air))
    assert result.summary["exit_velocity_m_s"] == pytest.approx(expected, rel=5e-3)
    assert result.balances["work_against_weight_j"] == pytest.approx(mass * G * 0.8, rel=1e-9)
    assert result.balances["energy_balance_error"] < 1e-6


def test_downward_and_upward_shots_bracket_the_horizontal():
    """In air the weight's component along the tube helps a downward shot and slows an upward
    one, and the budget books m g L sin(theta)."""
    speeds = {}
    for angle in (-30.0, 0.0, 30.0):
        result = pneulaunch.simulate(piston(1e6, 1e-3, 10.0, tube={"elevation": f"{angle} deg"}))
        speeds[angle] = result.summary["exit_velocity_m_s"]
        weight_work = 10.0 * G * 0.8 * math.sin(math.radians(angle))
        assert result.balances["work_against_weight_j"] == pytest.approx(weight_work, abs=1e-9)
    assert speeds[-30.0] > speeds[0.0] > speeds[30.0]


def test_vertical_water_tube_adds_the_hydrostatic_head_and_drops_coulomb_friction(minirobot_data):
    """At 90 deg the breakaway also lifts the robot and the water column ahead; the Coulomb part of
    the friction (on the normal force) vanishes, the seal's stays."""
    minirobot_data["tube"]["elevation"] = "90 deg"
    config = pneulaunch.load_config(minirobot_data)
    params = pneulaunch.parameters.parameters_from_config(config)
    assert params.friction == pytest.approx(1060.0, abs=1e-9)
    result = pneulaunch.simulate(config)
    start = result.summary["start_time_s"]
    p_start = np.interp(start, result["time"], result["tube_pressure"])
    column = 1025.0 * G * (0.8 - 0.4)  # the water above the head
    needed = params.ambient_pressure + column + (1060.0 + 3.3 * G) / params.robot_area
    assert p_start == pytest.approx(needed, rel=1e-6)
    assert result.balances["energy_balance_error"] < 1e-6


@pytest.mark.parametrize("model", ["adiabatic", "isothermal", "convective"])
def test_heat_models_close_their_budgets(minirobot_data, model):
    minirobot_data["heat_transfer"] = {"model": model}
    result = pneulaunch.simulate(minirobot_data)
    assert result.exited
    assert result.balances["energy_balance_error"] < 1e-6
    assert result.balances["mass_balance_error"] < 1e-12
    if model == "convective":  # the cold cylinder gas is warmed, the hot tube gas cooled
        assert result.balances["heat_into_cylinder_j"] > 0 > result.balances["heat_into_tube_j"]


def test_convective_spans_adiabatic_to_isothermal(minirobot_data):
    speeds = {}
    for label, table in [
        ("adiabatic", {"model": "adiabatic"}),
        ("h0", {"model": "convective", "coefficient": 0}),
        ("h50", {"model": "convective", "coefficient": "50 W/(m^2 K)"}),
        ("hbig", {"model": "convective", "coefficient": "1e6 W/(m^2 K)"}),
        ("isothermal", {"model": "isothermal"}),
    ]:
        minirobot_data["heat_transfer"] = table
        speeds[label] = pneulaunch.simulate(minirobot_data).summary["exit_velocity_m_s"]
    assert speeds["h0"] == speeds["adiabatic"]
    # not monotone between the limits: a moderate wall first cools the tube gas (heated by the
    # throttling valve) and only a strong one keeps the whole cylinder charge warm
    assert speeds["h50"] < speeds["adiabatic"] < speeds["isothermal"]
    assert speeds["hbig"] == pytest.approx(speeds["isothermal"], rel=2e-3)


def test_correlations_give_textbook_magnitudes():
    # natural convection of compressed air in a bottle: tens of W/(m^2 K); forced in the bore
    h_nat = heat.natural_convection_coefficient(0.0263, 1.846e-5, 23.8, 1005.0, 233.15, 293.15, G)
    h_forced = heat.forced_convection_coefficient(0.0263, 1.846e-5, 4.76, 1005.0, 10.0, 0.102)
    assert 20 < h_nat < 200 and 50 < h_forced < 300
    assert heat.cylinder_wall_area(0.03) == pytest.approx(math.pi * 0.2335**2 * 3.5, rel=1e-3)


AIR_BENCH = {
    "cylinder": {"pressure": "8 bar", "volume": "2 L"},
    "valve": {"area": "1.2 cm^2", "opening_time": "5 ms", "discharge_coefficient": 0.7},
    "tube": {"diameter": "51 mm", "length": "1 m", "dead_volume": "0.1 L"},
    "robot": {"diameter": "50 mm", "length": "150 mm", "mass": "0.5 kg", "seal_friction": "20 N"},
    "environment": {"medium": "air"},
}


def bench(**changes: dict) -> dict:
    data = {table: dict(values) for table, values in AIR_BENCH.items()}
    for table, values in changes.items():
        data.setdefault(table, {}).update(values)
    return data


@pytest.mark.parametrize("ahead_model", ["ambient", "gas_dynamic"])
def test_blowby_leaks_gas_and_the_budgets_count_it(ahead_model):
    tight = pneulaunch.simulate(bench(environment={"ahead_model": ahead_model}))
    leaky = pneulaunch.simulate(
        bench(environment={"ahead_model": ahead_model}, leakage={"blowby_coefficient": 0.6})
    )
    assert leaky.balances["blowby_mass_kg"] > 0 and tight.balances["blowby_mass_kg"] == 0
    assert leaky.summary["exit_velocity_m_s"] < tight.summary["exit_velocity_m_s"]
    assert leaky.balances["mass_balance_error"] < 1e-9
    assert leaky.balances["energy_balance_error"] < 1e-6
    if ahead_model == "gas_dynamic":
        assert leaky.balances["ahead_mass_balance_error"] < 1e-9


def test_simple_wave_face_pressure_before_the_reflection():
    """A fast light projectile: the face pressure is p_a (1 + (k-1)/2 v/a)^(2k/(k-1)) until the wave
    is back from the muzzle, then the open end's expansion takes it down."""
    data = bench(
        cylinder={"pressure": "20 bar"},
        valve={"area": "3 cm^2", "opening_time": "1 ms"},
        robot={"mass": "20 g", "seal_friction": "5 N"},
        environment={"ahead_model": "gas_dynamic"},
        solver={"output_interval": "10 us"},
    )
    result = pneulaunch.simulate(data)
    a = math.sqrt(1.4 * 101325.0 / 1.204)
    start = result.summary["start_time_s"]
    back = start + 2 * 0.85 / a  # the wave to the muzzle and back, at the speed of sound
    t, v, pf = result["time"], result["velocity"], result["face_pressure"]
    window = (t > start) & (t < start + 0.75 * (back - start)) & (v > 1.0)
    expected = np.array([ahead.simple_wave_pressure(101325.0, a, 1.4, s) for s in v[window]])
    assert np.max(np.abs(pf[window] / expected - 1)) < 3e-3
    assert pf.max() > 1.5 * 101325.0  # tens of percent above ambient: what 'ambient' misses
    assert result.balances["ahead_energy_error"] < 1e-9
    assert result.balances["energy_balance_error"] < 1e-6
    ambient = pneulaunch.simulate({**data, "environment": {"medium": "air", "ahead_model": "ambient"}})
    assert ambient.summary["exit_velocity_m_s"] > 1.03 * result.summary["exit_velocity_m_s"]


def test_gas_dynamic_tends_to_the_column_for_a_slow_heavy_projectile():
    speeds = {
        model: pneulaunch.simulate(bench(robot={"mass": "5 kg"}, environment={"ahead_model": model})).summary[
            "exit_velocity_m_s"
        ]
        for model in ("column", "gas_dynamic")
    }
    assert speeds["gas_dynamic"] == pytest.approx(speeds["column"], rel=2e-4)


@pytest.mark.parametrize(
    "changes",
    [
        {"environment": {"ahead_model": "gas_dynamic"}, "leakage": {"blowby_coefficient": 0.5}},
        {"heat_transfer": {"model": "convective"}, "tube": {"elevation": "45 deg"}},
        {"heat_transfer": {"model": "isothermal"}, "environment": {"ahead_model": "ambient"}},
    ],
)
def test_batch_solver_agrees_with_the_reference(changes):
    config = pneulaunch.load_config(bench(**changes))
    batch = simulate_batch(config)
    reference = pneulaunch.simulate(config).summary
    assert batch.outcome[0] == "exited"
    for key in ("exit_time_s", "exit_velocity_m_s", "gas_used_kg"):
        assert getattr(batch, key)[0] == pytest.approx(reference[key], rel=1e-5), key


def test_batch_solver_knows_the_refined_resistance_and_the_incline():
    config = pneulaunch.load_config(
        preset="minirobot",
        overrides=["robot.tail_seal=true", "robot.resistance_model=refined", "tube.elevation=20 deg"],
    )
    batch = simulate_batch(config)
    reference = pneulaunch.simulate(config).summary
    assert batch.exit_velocity_m_s[0] == pytest.approx(reference["exit_velocity_m_s"], rel=1e-5)


def test_refined_resistance_closes_the_budget_and_leaves_the_paper_default_alone(minirobot_data):
    paper = pneulaunch.simulate(minirobot_data).summary
    assert paper["exit_velocity_m_s"] == pytest.approx(11.990995484614833, rel=1e-9)
    minirobot_data["robot"]["resistance_model"] = "refined"
    minirobot_data["robot"]["tail_seal"] = True
    refined = pneulaunch.simulate(minirobot_data)
    assert refined.balances["energy_balance_error"] < 1e-6
    moving = refined["moving_mass"][refined["velocity"] > 0]
    assert np.all(np.abs(np.diff(moving)) < 0.05)  # no jump in the moving mass at the head's exit


def test_refined_resistance_pieces():
    assert robot.spheroid_added_mass_coefficient(4.0) == pytest.approx(0.0816, abs=1e-4)  # Lamb's table
    start, end = robot.slug_shield(0.8, 0.4, 0.102)  # a short slug: one ring, caught at l_c / 3
    assert start == pytest.approx(0.4 / 3) and end == pytest.approx(start + 1.2 * 0.102)
    assert robot.shield_fraction(0.5 * (start + end), start, end)[0] == pytest.approx(0.5)
    long_start, _ = robot.slug_shield(1.0, 0.32, 0.082)  # a long one: its trailing jet shelters
    assert long_start == pytest.approx(0.68 - 4 * 0.082)
    assert robot.slug_shield(0.4, 0.4, 0.102)[0] == 0.0  # no column, no shelter


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"environment": {"ahead_model": "gas_dynamic"}}, "ahead_model"),
        ({"leakage": {"blowby_coefficient": 0.5}}, "blowby_coefficient"),
        ({"heat_transfer": {"coefficient": 50}}, "heat_transfer.coefficient"),
        ({"heat_transfer": {"model": "polytropic"}}, "heat_transfer.model"),
        ({"tube": {"elevation": "100 deg"}}, "tube.elevation"),
        ({"robot": {"resistance_model": "fitted"}}, "robot.resistance_model"),
    ],
)
def test_bad_new_keys_are_named(minirobot_data, changes, message):
    for table, values in changes.items():
        minirobot_data.setdefault(table, {}).update(values)
    with pytest.raises(ConfigError, match=message):
        pneulaunch.load_config(minirobot_data)


def test_gas_dynamic_refuses_an_air_density_far_from_any_temperature():
    with pytest.raises(ConfigError, match=r"environment\.density"):
        pneulaunch.load_config(bench(environment={"density": 1e-9, "ahead_model": "gas_dynamic"}))


def test_init_shows_the_new_keys(tmp_path):
    from typer.testing import CliRunner

    from pneulaunch.cli import app

    path = tmp_path / "launcher.toml"
    assert CliRunner().invoke(app, ["init", str(path)]).exit_code == 0
    text = path.read_text()
    for key in (
        "elevation",
        "resistance_model",
        "head_drag_coefficient",
        "ahead_model",
        "blowby_coefficient",
    ):
        assert key in text, key
    assert "[heat_transfer]" in text and "cylinder_wall_area" in text
    assert pneulaunch.load_config(path).heat_transfer.model == "adiabatic"
