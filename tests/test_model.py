"""The assembled model against closed forms, conservation laws and physical expectations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pneulaunch


def closed_form_exit_velocity(p0, v0, mass, area, length, p_atm, kappa=1.4):
    """Adiabatic expansion of gas (p0, v0) pushing a frictionless piston of the given area."""
    expansion = v0 / (v0 + area * length)
    work = p0 * v0 / (kappa - 1) * (1 - expansion ** (kappa - 1)) - p_atm * area * length
    return math.sqrt(2 / mass * work)


@pytest.mark.parametrize(("p0", "v0", "mass"), [(1e6, 1e-3, 10.0), (2e6, 2e-3, 25.0), (5e5, 4e-3, 5.0)])
def test_instant_large_valve_matches_adiabatic_expansion(p0, v0, mass):
    """The issue's closed form: instant valve, large area, no friction, air, tiny dead volume."""
    diameter, length = 0.1, 0.8
    config = {
        "cylinder": {"pressure": p0, "volume": v0},
        "valve": {"area": 0.05, "opening_law": "instant", "discharge_coefficient": 1.0},
        "tube": {"diameter": 0.1001, "length": length, "dead_volume": 1e-6},
        "robot": {"diameter": diameter, "length": 0.2, "mass": mass},
        "environment": {"medium": "air", "ahead_model": "ambient"},
    }
    result = pneulaunch.simulate(config)
    assert result.exited
    area = math.pi / 4 * diameter**2
    expected = closed_form_exit_velocity(p0, v0, mass, area, length, 101325.0)
    assert result.summary["exit_velocity_m_s"] == pytest.approx(expected, rel=5e-3)


def test_exit_velocity_converges_to_1e6(minirobot_data):
    default = pneulaunch.simulate(minirobot_data)
    minirobot_data["solver"] = {"rtol": 1e-12, "atol": 1e-12}
    tight = pneulaunch.simulate(minirobot_data)
    v, v_ref = default.summary["exit_velocity_m_s"], tight.summary["exit_velocity_m_s"]
    assert abs(v / v_ref - 1) < 1e-6
    assert abs(default.summary["exit_time_s"] / tight.summary["exit_time_s"] - 1) < 1e-6


@pytest.mark.parametrize("method", ["DOP853", "Radau"])
def test_other_methods_agree(minirobot_data, method):
    reference = pneulaunch.simulate(minirobot_data).summary["exit_velocity_m_s"]
    minirobot_data["solver"] = {"method": method}
    assert pneulaunch.simulate(minirobot_data).summary["exit_velocity_m_s"] == pytest.approx(
        reference, rel=1e-6
    )


def test_events_of_the_minirobot_launch(minirobot_data):
    result = pneulaunch.simulate(minirobot_data)
    names = [e.name for e in result.events]
    assert names == ["valve_fully_open", "start", "head_out", "exit"]
    times = {e.name: e.time for e in result.events}
    assert times["valve_fully_open"] == pytest.approx(0.02)
    assert times["exit"] == pytest.approx(result.summary["exit_time_s"])
    # robot at rest before it starts, never moves backwards, exits at the tube length
    t, x, v = result["time"], result["displacement"], result["velocity"]
    assert np.all(np.abs(x[t <= times["start"]]) < 1e-15)
    assert np.all(v >= -1e-9)
    assert np.all(np.diff(x) >= -1e-12)
    assert x[-1] == pytest.approx(0.8)
    # at breakaway the pressure force equals the static friction
    p_start = np.interp(times["start"], t, result["tube_pressure"])
    force = (p_start - result.summary["ambient_pressure_pa"]) * math.pi / 4 * 0.1**2
    assert force == pytest.approx(1060.078, rel=1e-3)  # the 1060 N seal + 0.1 x the 0.78 N net weight


def test_valve_is_choked_while_tube_pressure_is_low(minirobot_data):
    result = pneulaunch.simulate(minirobot_data)
    ratio = result["tube_pressure"] / result["cylinder_pressure"]
    choked = result["valve_choked"].astype(bool)
    open_ = result["valve_area"] > 0
    assert np.all(choked[open_] == (ratio[open_] <= 0.52828 + 1e-6))
    assert choked[open_].all()  # 0.48 MPa against 1.8 MPa: choked throughout
    assert not choked[~open_].any()


def test_initial_tube_state_is_ambient(minirobot_data):
    result = pneulaunch.simulate(minirobot_data)
    assert result["tube_pressure"][0] == pytest.approx(result.summary["ambient_pressure_pa"])
    assert result["tube_temperature"][0] == pytest.approx(293.15)


def test_robot_that_cannot_break_away_stalls_with_reason(minirobot_data):
    minirobot_data["robot"]["seal_friction"] = "50 kN"
    minirobot_data["solver"] = {"max_time": "0.3 s"}
    result = pneulaunch.simulate(minirobot_data)
    assert result.outcome == "stalled"
    assert not result.exited
    assert "never exceeded the static resistance" in result.reason
    assert result.summary["exit_time_s"] is None
    assert result.summary["final_displacement_m"] == 0.0


def test_valve_closing_early_stops_the_robot(minirobot_data):
    minirobot_data["valve"]["closing_time"] = "0.07 s"
    minirobot_data["solver"] = {"max_time": "1 s"}
    result = pneulaunch.simulate(minirobot_data)
    assert result.outcome == "stalled"
    assert "stopped in the tube" in result.reason
    assert any(e.name == "stop" for e in result.events)
    assert any(e.name == "valve_closed" for e in result.events)
    assert result["valve_area"][-1] == 0.0


def test_closing_valve_keeps_gas_in_cylinder(minirobot_data):
    open_result = pneulaunch.simulate(minirobot_data)
    minirobot_data["valve"]["closing_time"] = "0.1 s"
    closed = pneulaunch.simulate(minirobot_data)
    assert closed.summary["gas_used_kg"] < open_result.summary["gas_used_kg"]


def test_table_law_equal_to_linear(minirobot_data):
    linear = pneulaunch.simulate(minirobot_data)
    minirobot_data["valve"]["opening_law"] = "table"
    minirobot_data["valve"]["table"] = [[0, 0], ["20 ms", 1]]
    table = pneulaunch.simulate(minirobot_data)
    assert table.summary["exit_velocity_m_s"] == pytest.approx(linear.summary["exit_velocity_m_s"], rel=1e-7)


def test_faster_opening_laws_start_the_robot_earlier(minirobot_data):
    starts = {}
    for law in ("instant", "cosine", "linear"):
        minirobot_data["valve"]["opening_law"] = law
        starts[law] = pneulaunch.simulate(minirobot_data).summary["start_time_s"]
    assert starts["instant"] < starts["linear"]
    assert starts["instant"] < starts["cosine"]


def test_air_launch(minirobot_data):
    data = minirobot_data
    data["environment"] = {"medium": "air"}
    data["leakage"] = {"gap_flow_coefficient": 0}
    data["robot"].pop("drag_coefficient")
    result = pneulaunch.simulate(data)
    assert result.exited
    assert result.summary["ambient_pressure_pa"] == 101325.0
    assert result.balances["drag_loss_j"] == 0.0


@pytest.mark.parametrize("name", ["nitrogen", "helium", "carbon_dioxide"])
def test_other_gases_conserve(minirobot_data, name):
    minirobot_data["cylinder"]["gas"] = name
    result = pneulaunch.simulate(minirobot_data)
    assert result.summary["mass_balance_error"] < 1e-10
    assert result.summary["energy_balance_error"] < 1e-5


def test_helium_launches_faster_than_air(minirobot_data):
    air = pneulaunch.simulate(minirobot_data).summary["exit_velocity_m_s"]
    minirobot_data["cylinder"]["gas"] = "helium"
    helium = pneulaunch.simulate(minirobot_data).summary["exit_velocity_m_s"]
    assert helium > air  # higher sound speed: larger mass flow of enthalpy per unit area


def test_deeper_launch_is_slower(minirobot_data):
    shallow = pneulaunch.simulate(minirobot_data).summary["exit_velocity_m_s"]
    minirobot_data["environment"]["depth"] = "20 m"
    deep = pneulaunch.simulate(minirobot_data).summary["exit_velocity_m_s"]
    assert deep < shallow


def test_sealed_gap_expels_no_water(minirobot_data):
    minirobot_data["leakage"]["gap_flow_coefficient"] = 0
    result = pneulaunch.simulate(minirobot_data)
    assert result.balances["work_on_gap_water_j"] == 0.0
    assert np.all(result["gap_volume_flow"] == 0.0)
    area = math.pi / 4 * 0.1**2
    expected_volume = 12.5e-3 + area * result["displacement"]
    assert np.allclose(result["tube_gas_volume"], expected_volume, rtol=1e-8)


def test_a_tail_seal_puts_the_gas_on_the_bore_and_carries_the_gap_water(minirobot_data):
    """robot.tail_seal: the gas fills the bore behind the robot (its volume grows with the
    bore area), no water leaks whatever the gap coefficient, the robot breaks away when the
    pressure over the bore area beats the friction, and the gap water moves with it."""
    from pneulaunch.parameters import ambient_pressure, friction, medium_density

    minirobot_data["robot"]["tail_seal"] = True
    config = pneulaunch.load_config(minirobot_data)
    result = pneulaunch.simulate(config)
    assert result.outcome == "exited"
    assert result.balances["work_on_gap_water_j"] == 0.0 and np.all(result["gap_volume_flow"] == 0.0)
    bore, robot = math.pi / 4 * 0.102**2, math.pi / 4 * 0.1**2
    assert np.allclose(result["tube_gas_volume"], 12.5e-3 + bore * result["displacement"], rtol=1e-8)
    start = result.summary["start_time_s"]
    pressure = np.interp(start, result["time"], result["tube_pressure"])
    assert (pressure - ambient_pressure(config)) * bore == pytest.approx(friction(config), rel=1e-6)
    # at rest: robot, the column ahead (bore x 0.4 m) and the water in the gap (annulus x 0.4 m)
    water = medium_density(config) * 0.4
    assert result["moving_mass"][0] == pytest.approx(3.3 + water * bore + water * (bore - robot), rel=1e-9)
    assert result.summary["energy_balance_error"] < 1e-6
    # the same robot without the seal (and without a leak) is pushed on its section only
    minirobot_data["robot"]["tail_seal"] = False
    minirobot_data["leakage"]["gap_flow_coefficient"] = 0.0
    open_gap = pneulaunch.simulate(minirobot_data)
    assert open_gap.summary["start_time_s"] > start
    assert open_gap.summary["exit_velocity_m_s"] > result.summary["exit_velocity_m_s"] * 0.9


def test_the_batch_solver_knows_the_tail_seal(minirobot_data):
    from pneulaunch.solvers.batch import simulate_batch

    minirobot_data["robot"]["tail_seal"] = True
    config = pneulaunch.load_config(minirobot_data)
    reference = pneulaunch.simulate(config).summary
    batch = simulate_batch(config, {"cylinder.pressure": np.array([config.cylinder.pressure])})
    assert batch.figures["exit_velocity_m_s"][0] == pytest.approx(reference["exit_velocity_m_s"], rel=1e-5)
    assert batch.figures["start_time_s"][0] == pytest.approx(reference["start_time_s"], rel=1e-5)


designs = st.fixed_dictionaries(
    {
        "pressure": st.floats(0.5e6, 5e6),
        "volume": st.floats(5e-3, 60e-3),
        "area": st.floats(1e-5, 5e-4),
        "opening_time": st.floats(1e-3, 0.1),
        "law": st.sampled_from(["instant", "linear", "cosine"]),
        "dead_volume": st.floats(1e-4, 2e-2),
        "mass": st.floats(1.0, 30.0),
        "depth": st.floats(0.0, 40.0),
        "seal": st.floats(0.0, 2000.0),
        "gap": st.floats(0.0, 1.0),
        "gas": st.sampled_from(["air", "nitrogen", "helium", "carbon_dioxide"]),
        "tail_seal": st.booleans(),
    }
)


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(design=designs)
def test_mass_and_energy_are_conserved_over_random_designs(design):
    config = {
        "cylinder": {"pressure": design["pressure"], "volume": design["volume"], "gas": design["gas"]},
        "valve": {
            "area": design["area"],
            "opening_time": design["opening_time"],
            "opening_law": design["law"],
        },
        "tube": {"diameter": 0.102, "length": 0.8, "dead_volume": design["dead_volume"]},
        "robot": {
            "diameter": 0.1,
            "length": 0.4,
            "mass": design["mass"],
            "seal_friction": design["seal"],
            "friction_coefficient": 0.1,
            "tail_seal": design["tail_seal"],
        },
        "environment": {"depth": design["depth"]},
        "leakage": {"gap_flow_coefficient": design["gap"]},
        "solver": {"max_time": 0.6},
    }
    try:
        result = pneulaunch.simulate(config)
    except pneulaunch.ConfigError:
        return  # e.g. cylinder pressure below ambient at depth: rejected before solving
    assert result.outcome in ("exited", "stalled")
    assert result.summary["mass_balance_error"] < 1e-10
    assert result.summary["energy_balance_error"] < 1e-5
    for values in result.histories.values():
        assert np.all(np.isfinite(values))
    assert np.all(result["velocity"] >= -1e-9)
