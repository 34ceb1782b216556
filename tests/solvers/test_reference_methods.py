"""Issue 22: the reference solver picks its integrator by the parts in use.

With the gas-dynamic air ahead it integrates with RK45 and the compiled model (derivative,
quantities, histories), and holds the column at rest while the robot is held once it has rung
down; every other launch keeps the configured method (LSODA) and the Python model.

The darts are the minirobot preset with overrides: a 0.98 g, 13.39 mm dart, 72 mm long, in a
0.3048 m barrel of its bore with 1 mL behind it, from 18 mL through an instant 8.5e-6 m^2 valve,
no seal friction (the preset's 1060 N would hold it): at 25 psig it stalls in the barrel, at
100 psig it leaves it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pneulaunch
from pneulaunch.model import N_BASE, V, X, initial_state
from pneulaunch.parameters import parameters_from_config
from pneulaunch.physics import ahead
from pneulaunch.presets import preset_data
from pneulaunch.result import Result
from pneulaunch.solvers import integrand

DART = [
    "environment.medium=air",
    "environment.ahead_model=gas_dynamic",
    "leakage.gap_flow_coefficient=0",
    "robot.mass=0.98 g",
    "robot.diameter=13.39 mm",
    "robot.length=72 mm",
    "robot.seal_friction=0 N",
    "tube.diameter=13.39 mm",
    "tube.length=0.3048 m",
    "tube.dead_volume=1 mL",
    "cylinder.volume=18 mL",
    "cylinder.pressure=25 psig",
    "valve.opening_law=instant",
    "valve.opening_time=0",
    "valve.area=8.5e-6 m^2",
]
BENCH = Path(__file__).resolve().parents[2] / "examples" / "air_bench_launcher.toml"

# The reference solver before issue 22 (commit 68a695b: LSODA with its dense finite-difference
# Jacobian, rtol = atol = 1e-9, the compiled derivative, the Python model for the steps and the
# histories), each computed once. An rtol = atol = 1e-12 run gives 49.983487172 m/s and
# 0.0067671750333 s for the exiting dart: both solvers are within 1e-8 of it.
OLD_EXIT_DART = {"exit_velocity_m_s": 49.98348686154121, "exit_time_s": 0.006767175042188252}
OLD_EXIT_DART_EVALUATIONS = 6536
OLD_BENCH = {"exit_velocity_m_s": 36.960842319072015, "exit_time_s": 0.04349278523035588}
OLD_BENCH_EVALUATIONS = 13020


def dart(*overrides: str) -> pneulaunch.LaunchConfig:
    """The dart from the minirobot preset (its depth is for water: left out)."""
    data = preset_data("minirobot")
    data["environment"] = {k: v for k, v in data["environment"].items() if k != "depth"}
    return pneulaunch.load_config(data, overrides=[*DART, *overrides])


@pytest.fixture(scope="module")
def exiting() -> Result:
    return pneulaunch.simulate(dart("cylinder.pressure=100 psig"))


def test_gas_dynamic_exit_agrees_with_the_old_lsoda_result_in_fewer_evaluations(exiting):
    assert exiting.outcome == "exited"
    assert exiting.solver["method"] == integrand.GAS_DYNAMIC_METHOD == "RK45"
    for key, old in OLD_EXIT_DART.items():
        assert exiting.summary[key] == pytest.approx(old, rel=1e-6), key
    assert exiting.solver["rhs_evaluations"] < OLD_EXIT_DART_EVALUATIONS
    assert exiting.balances["energy_balance_error"] < 1e-6
    assert exiting.balances["ahead_mass_balance_error"] < 1e-9


def test_air_bench_launcher_agrees_with_the_old_lsoda_result_in_fewer_evaluations():
    config = pneulaunch.load_config(BENCH, overrides=["environment.ahead_model=gas_dynamic"])
    result = pneulaunch.simulate(config)
    assert result.solver["method"] == "RK45"
    for key, old in OLD_BENCH.items():
        assert result.summary[key] == pytest.approx(old, rel=1e-6), key
    assert result.solver["rhs_evaluations"] < 0.8 * OLD_BENCH_EVALUATIONS


def test_stalled_dart_ends_where_the_column_stalls():
    """The stalled dart: LSODA was still at it after 10 minutes (the column ahead rings at rest,
    and its muzzle switches between outflow and inflow at every swing). Now the column rings down
    (RK45), is held once at rest to the tolerance, and the run ends once the robot is held for
    good (the settled event), not at the horizon."""
    gas = pneulaunch.simulate(dart())
    column = pneulaunch.simulate(dart("environment.ahead_model=column"))
    assert gas.outcome == column.outcome == "stalled"
    assert "stopped in the tube" in gas.reason and "held for good" in gas.reason
    assert [e.name for e in gas.events][-2:] == ["stop", "settled"]
    assert gas.summary["final_time_s"] < 0.05  # settled at 28 ms, not integrated to max_time = 2 s
    assert gas.summary["final_displacement_m"] == pytest.approx(
        column.summary["final_displacement_m"], rel=5e-3
    )
    assert gas.summary["final_displacement_m"] == pytest.approx(0.1583, abs=1e-4)
    assert gas.solver["rhs_evaluations"] < 40_000  # about 21 000 (95 000 to the horizon)
    assert gas["velocity"][-1] == 0.0
    assert gas.balances["mass_balance_error"] < 1e-9
    assert gas.balances["energy_balance_error"] < 1e-6


def test_every_other_launch_keeps_its_method():
    assert pneulaunch.simulate(pneulaunch.load_config(preset="minirobot")).solver["method"] == "LSODA"
    column = pneulaunch.simulate(dart("cylinder.pressure=100 psig", "environment.ahead_model=column"))
    assert column.solver["method"] == "LSODA"
    params = parameters_from_config(dart("environment.ahead_model=ambient"))
    parts = integrand.integrand(params, "LSODA")
    assert parts.method == "LSODA" and parts.held is None and parts.options == {}


def test_a_configured_stiff_method_gets_the_jacobian_sparsity(exiting):
    result = pneulaunch.simulate(dart("cylinder.pressure=100 psig", "solver.method=BDF"))
    assert result.solver["method"] == "BDF"
    for key in OLD_EXIT_DART:
        assert result.summary[key] == pytest.approx(exiting.summary[key], rel=1e-6), key


def moving_state(params):
    """A state of the moving dart with the column ahead disturbed."""
    y = initial_state(params)
    y[X], y[V] = 0.05, 30.0
    cells = np.arange(ahead.N_CELLS)
    y[N_BASE + 1 :: 3] = 0.02 * y[N_BASE::3] * np.cos(cells)
    y[N_BASE + 2 :: 3] *= 1.0 + 1e-3 * np.sin(cells)
    return y


def test_row_twins_are_the_compiled_model():
    from pneulaunch.solvers.compiled import compiled_modules

    params = parameters_from_config(dart())
    twin = compiled_modules()["pneulaunch.model"]
    parts = integrand.integrand(params, "LSODA")
    y = moving_state(params)
    for moving in (False, True):
        assert np.array_equal(
            parts.derivative(1e-3, y, params, moving), twin.derivative(1e-3, y, params, moving)
        )
        ours, theirs = parts.evaluate(1e-3, y, params, moving), twin.evaluate(1e-3, y, params, moving)
        assert type(ours) is type(theirs)
        assert all(np.array_equal(a, b) for a, b in zip(ours, theirs, strict=True))
        table = parts.derived(np.array([1e-3]), y[:, None], moving)
        python = integrand._derived_table(twin.evaluate, np.array([1e-3]), y[:, None], params, moving)
        assert np.array_equal(table, python)
    held = parts.held.derivative(1e-3, y, params, False)
    assert not held[N_BASE:].any()


def test_column_departure_from_rest():
    params = parameters_from_config(dart())
    parts = integrand.integrand(params, "LSODA")
    y = initial_state(params)
    assert parts.departure(y) < 1e-15 and integrand._column_departure(y, params) < 1e-15  # at rest
    y = moving_state(params)
    assert parts.departure(y) == pytest.approx(integrand._column_departure(y, params), rel=1e-12)
    assert parts.departure(y) > 1e-3


def test_jacobian_sparsity_covers_the_jacobian():
    params = parameters_from_config(dart())
    parts = integrand.integrand(params, "LSODA")
    y = moving_state(params)
    pattern = integrand._jacobian_sparsity(params).toarray()
    base = parts.derivative(1e-3, y, params, True)
    for j in range(len(y)):
        step = 1e-7 * max(abs(y[j]), 1e-9)
        shifted = y.copy()
        shifted[j] += step
        changed = parts.derivative(1e-3, shifted, params, True) != base
        assert not (changed & ~pattern[:, j]).any(), j


@pytest.mark.parametrize("overrides", [[], ["robot.tail_seal=true", "tube.elevation=30 deg"]])
def test_the_compiled_model_code_gives_the_same_launch_bit_for_bit(overrides):
    """``solver.model_code = "compiled"``: the numba twins of the same source in place of the
    Python functions; the same summary, events and histories, to the last bit."""
    config = pneulaunch.load_config(preset="minirobot", overrides=overrides)
    python = pneulaunch.simulate(config)
    compiled = pneulaunch.simulate(
        pneulaunch.load_config(preset="minirobot", overrides=[*overrides, "solver.model_code=compiled"])
    )
    assert (python.solver["model_code"], compiled.solver["model_code"]) == ("python", "compiled")
    assert python.summary == compiled.summary
    assert [(e.name, e.time) for e in python.events] == [(e.name, e.time) for e in compiled.events]
    assert python.solver["rhs_evaluations"] == compiled.solver["rhs_evaluations"]
    for name in python.histories:
        np.testing.assert_array_equal(python.histories[name], compiled.histories[name], err_msg=name)
    assert python.warnings == compiled.warnings
