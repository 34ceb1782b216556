"""The coast after exit against closed forms written here and against numerical integration."""

import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from typer.testing import CliRunner

from pneulaunch.cli import app
from pneulaunch.physics import coast, robot

runner = CliRunner()


def integrate(v0: float, k: float, a: float, t_end: float) -> tuple[float, float]:
    """(v, x) at t_end of dv/dt = -k v|v| - a, x' = v, by DOP853, stopped where v reaches 0."""

    def stop(t, y):
        return y[0]

    stop.terminal = True
    solution = solve_ivp(
        lambda t, y: [-k * y[0] * abs(y[0]) - a, y[0]],
        (0.0, t_end),
        [v0, 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        events=stop,
    )
    return max(solution.y[0, -1], 0.0), solution.y[1, -1]


def test_drag_only_matches_the_closed_form():
    """v = v0 / (1 + k v0 t), x = ln(1 + k v0 t) / k, x(v) = ln(v0 / v) / k."""
    v0, k = 11.99, 0.4229
    t = np.array([0.0, 0.1, 1.0, 5.0])
    assert coast.coast_velocity(v0, k, 0.0, t) == pytest.approx(v0 / (1 + k * v0 * t), rel=1e-14)
    assert coast.coast_distance(v0, k, 0.0, t) == pytest.approx(np.log1p(k * v0 * t) / k, rel=1e-14)
    assert coast.distance_to_speed(v0, k, 0.0, 0.5) == pytest.approx(np.log(v0 / 0.5) / k, rel=1e-12)
    assert coast.time_to_speed(v0, k, 0.0, 0.5) == pytest.approx((1 / 0.5 - 1 / v0) / k, rel=1e-12)
    assert coast.stop_time(v0, k, 0.0) == np.inf  # drag alone never stops it


@pytest.mark.parametrize(
    ("k", "a"),
    [(0.42, 3.0), (0.42, -3.0), (0.05, -40.0), (0.42, 1e-9), (0.0, 9.80665), (0.0, -2.0)],
    ids=[
        "net-weight-against",
        "buoyant-below-terminal",
        "buoyant-above-terminal",
        "tiny-weight",
        "vacuum-up",
        "vacuum-pushed",
    ],
)
def test_every_case_matches_numerical_integration(k, a):
    v0 = 12.0
    for t in (0.05, 0.5, 1.0, 3.0):
        v, x = integrate(v0, k, a, t)
        assert float(coast.coast_velocity(v0, k, a, t)) == pytest.approx(v, rel=1e-8, abs=1e-9)
        assert float(coast.coast_distance(v0, k, a, t)) == pytest.approx(x, rel=1e-8, abs=1e-9)


def test_distance_and_time_to_a_speed_agree_with_the_motion():
    v0, k, a, speed = 12.0, 0.42, 3.0, 0.5
    t = float(coast.time_to_speed(v0, k, a, speed))
    assert float(coast.coast_velocity(v0, k, a, t)) == pytest.approx(speed, rel=1e-10)
    assert float(coast.coast_distance(v0, k, a, t)) == pytest.approx(
        float(coast.distance_to_speed(v0, k, a, speed)), rel=1e-10
    )


def test_a_vertical_shot_in_vacuum_rises_v0_squared_over_2g():
    g, v0 = 9.80665, 10.0
    assert float(coast.coast_distance(v0, 0.0, g, 10.0)) == pytest.approx(v0**2 / (2 * g), rel=1e-12)
    assert float(coast.coast_velocity(v0, 0.0, g, 10.0)) == 0.0  # it stopped; the coast ends there


def test_a_speed_it_never_falls_to_is_infinitely_far():
    # buoyant robot shot upward: terminal speed sqrt(40 / 0.05) = 28 m/s, above any stop speed below it
    assert coast.distance_to_speed(12.0, 0.05, -40.0, 0.5) == np.inf
    assert coast.distance_to_speed(12.0, 0.0, 0.0, 0.5) == np.inf  # nothing slows it
    assert coast.distance_to_speed(0.4, 0.42, 0.0, 0.5) == 0.0  # already slower


def test_the_summary_coasts_the_minirobot_with_its_added_mass():
    result = runner.invoke(app, ["simulate", "--json"])
    s = json.loads(result.output)
    m, d, length = 3.3, 0.1, 0.4
    area, volume = np.pi / 4 * d**2, np.pi / 4 * d**2 * length
    added = robot.spheroid_added_mass_coefficient(length / d) * 1025.0 * volume
    k = 0.5 * 1025.0 * 0.374 * area / (m + added)
    v0 = s["exit_velocity_m_s"]
    assert s["coast_distance_1s_m"] == pytest.approx(np.log1p(k * v0) / k, rel=1e-6)
    assert s["coast_velocity_1s_m_s"] == pytest.approx(v0 / (1 + k * v0), rel=1e-6)
    assert s["coast_distance_to_stop_m"] == pytest.approx(np.log(v0 / 0.5) / k, rel=1e-6)
    faster = json.loads(runner.invoke(app, ["simulate", "--json", "--set", "coast.stop_speed=1 m/s"]).output)
    assert faster["coast_distance_to_stop_m"] == pytest.approx(np.log(v0 / 1.0) / k, rel=1e-6)


def test_a_stop_speed_must_be_positive():
    result = runner.invoke(app, ["simulate", "--set", "coast.stop_speed=0"])
    assert result.exit_code == 2 and "coast.stop_speed" in result.output
