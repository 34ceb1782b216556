"""A robot held for good ends its run (issue 23, item 2): the settled event.

Once the robot is at rest, the valve's flow is over and the air ahead has rung down, and even the
two gases mixed at rest could not beat the static friction, nothing can move the robot again:
the run ends, stalled, where it settled instead of integrating a launch at rest to the horizon
(the gas-dynamic dart of issue 23 integrated 2 s of a ringing column: 95 000 evaluations).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

import pneulaunch
from pneulaunch import events, model, thermo
from pneulaunch.designs import simulate_batch
from pneulaunch.parameters import parameters_from_config

sys.path.insert(0, str(Path(__file__).parent))
from test_reference_methods import dart


@pytest.mark.parametrize(
    "ahead, time_tolerance", [("column", 1e-4), ("ambient", 1e-4), ("gas_dynamic", 2e-2)]
)
def test_stalled_dart_settles_in_both_solvers(ahead, time_tolerance):
    config = dart(f"environment.ahead_model={ahead}")
    result = pneulaunch.simulate(config)
    assert result.outcome == "stalled"
    assert [e.name for e in result.events][-2:] == ["stop", "settled"]
    assert "held for good" in result.reason
    final = result.summary["final_time_s"]
    assert final < 0.05  # max_time is 2 s
    assert result["velocity"][-1] == 0.0
    row = simulate_batch(config).to_dataframe().iloc[0]
    assert row["outcome"] == "stalled"
    assert row["final_time_s"] == pytest.approx(final, rel=time_tolerance)
    assert row["final_displacement_m"] == pytest.approx(result.summary["final_displacement_m"], rel=1e-5)
    assert row["gas_used_kg"] == pytest.approx(result.summary["gas_used_kg"], rel=1e-4)


def test_a_robot_that_never_moves_settles_once_the_pressures_even_out():
    result = pneulaunch.simulate(dart("robot.seal_friction=50 N", "environment.ahead_model=column"))
    assert result.outcome == "stalled"
    assert [e.name for e in result.events] == ["valve_fully_open", "settled"]
    assert result.reason.startswith("the pressure force never exceeded the static resistance (peak")
    assert "held for good from t =" in result.reason
    assert result.summary["final_time_s"] < 0.1
    # the tube reached the cylinder's pressure: its peak is the mixed gases' (within the spread)
    summary = result.summary
    assert summary["final_cylinder_pressure_pa"] == pytest.approx(summary["peak_tube_pressure_pa"], rel=2e-3)


def test_settled_margin_needs_every_condition():
    params = parameters_from_config(dart("environment.ahead_model=column"))
    y = model.initial_state(params)
    assert events.settled_margin(0.0, y, params) < 0.0  # the full cylinder, the empty tube
    # the gases evened out at rest (the mixed state in both vessels)
    mixed = thermo.mixed_pressure(
        y[model.M_B], y[model.T_B], y[model.M_E], y[model.U_E], y[model.V_E], y[model.M_AIR], params
    )
    force = (mixed - params.ambient_pressure) * params.bore_area  # the dart is sealed in its bore
    held, free = (
        parameters_from_config(dart("environment.ahead_model=column", f"robot.seal_friction={force * k} N"))
        for k in (1.01, 0.99)
    )
    evened = y.copy()
    total = y[model.M_B] + y[model.M_E] - y[model.M_AIR]
    share = params.cylinder_volume / (params.cylinder_volume + y[model.V_E])
    temperature = (
        mixed * (params.cylinder_volume + y[model.V_E]) / (total * params.R + y[model.M_AIR] * params.air_R)
    )
    evened[model.M_B] = total * share
    evened[model.T_B] = temperature
    evened[model.M_E] = total * (1.0 - share) + y[model.M_AIR]
    evened[model.U_E] = (total * (1.0 - share) * params.cv + y[model.M_AIR] * params.air_cv) * temperature
    assert model.cylinder_pressure(evened, params) == pytest.approx(mixed, rel=1e-9)
    assert model.tube_pressure(evened, params) == pytest.approx(mixed, rel=1e-9)
    assert events.settled_margin(0.0, evened, held) > 0.0
    assert events.settled_margin(0.0, evened, free) < 0.0


def test_a_held_robot_whose_gap_still_leaks_is_not_settled():
    """The minirobot held by 20 kN: its gas pushes water out through the open gap for the whole
    2 s, so the pressures never even out, and the run goes to the horizon as before."""
    config = pneulaunch.load_config(preset="minirobot", overrides=["robot.seal_friction=20000 N"])
    result = pneulaunch.simulate(config)
    assert result.outcome == "stalled"
    assert result.summary["final_time_s"] == 2.0
    assert "settled" not in [e.name for e in result.events]
