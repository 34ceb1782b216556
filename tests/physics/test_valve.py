"""Orifice flow (corrected eqs. 8-10) and the valve opening laws."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pneulaunch.physics import gas, valve

AIR = gas.GASES["air"]


def orifice(area, phi, p_up, t_up, p_down, kappa, R):
    """orifice_mass_flow with the gas constants computed from kappa and R."""
    beta = gas.critical_pressure_ratio(kappa)
    c_star = valve.choked_flow_function(kappa, R)
    return valve.orifice_mass_flow(area, phi, p_up, t_up, p_down, kappa, R, beta, c_star)


def test_choked_flow_function_air_is_0_040415():
    assert valve.choked_flow_function(AIR.kappa, AIR.R) == pytest.approx(0.040415, abs=2e-6)


def test_choked_mass_flow_textbook():
    phi, area, p, t = 0.62, 9.683e-5, 2e6, 293.15
    expected = 0.040415 * phi * area * p / math.sqrt(t)
    assert orifice(area, phi, p, t, 0.3e6, AIR.kappa, AIR.R) == pytest.approx(expected, rel=1e-4)


def test_choked_flow_independent_of_downstream_pressure():
    flows = [orifice(1e-4, 0.6, 1e6, 300, pd, 1.4, AIR.R) for pd in (1e5, 3e5, 5e5)]
    assert flows[0] == pytest.approx(flows[1]) == pytest.approx(flows[2])


@given(kappa=st.floats(1.05, 1.7), scale=st.floats(1e4, 1e7))
def test_branches_meet_at_critical_ratio(kappa, scale):
    beta = gas.critical_pressure_ratio(kappa)
    below = orifice(1e-4, 0.6, scale, 300.0, scale * beta * (1 - 1e-9), kappa, 287.0)
    above = orifice(1e-4, 0.6, scale, 300.0, scale * beta * (1 + 1e-9), kappa, 287.0)
    assert above == pytest.approx(below, rel=1e-6)


def test_subsonic_flow_falls_to_zero_at_equal_pressure():
    ratios = np.linspace(0.53, 1.0, 50)
    flows = [orifice(1e-4, 0.6, 1e6, 300.0, 1e6 * r, 1.4, AIR.R) for r in ratios]
    assert all(a >= b for a, b in itertools.pairwise(flows))
    assert flows[-1] == 0.0


def test_subsonic_value_from_the_isentropic_tables():
    """p/p0 = 0.8 is M = 0.5737 (Anderson, Table A.1): T = 0.93823 T0, rho = 0.85270 rho0;
    from 1 MPa and 300 K the flux rho u is 1910.5 kg/(m^2 s), times phi A = 0.6 x 1 cm^2."""
    assert orifice(1e-4, 0.6, 1e6, 300.0, 8e5, 1.4, AIR.R) == pytest.approx(0.114633, rel=1e-5)


def test_reverse_flow_uses_tube_as_upstream():
    constants = (gas.critical_pressure_ratio(1.4), valve.choked_flow_function(1.4, AIR.R))
    forward = valve.valve_mass_flow(1e-4, 0.6, 5e5, 300.0, 2e5, 350.0, 1.4, AIR.R, *constants)
    reverse = valve.valve_mass_flow(1e-4, 0.6, 2e5, 350.0, 5e5, 300.0, 1.4, AIR.R, *constants)
    assert forward > 0
    assert reverse == pytest.approx(-forward)


NO_TABLE = np.array([0.0, 1.0])


@pytest.mark.parametrize("law", ["linear", "cosine"])
def test_ramp_laws_open_fully_at_opening_time(law):
    code = valve.OPENING_LAWS[law]
    times = np.linspace(-0.01, 0.05, 121)
    f = [valve.opening_fraction(t, code, 0.02, math.inf, NO_TABLE, NO_TABLE) for t in times]
    assert f[0] == 0.0
    assert valve.opening_fraction(0.02, code, 0.02, math.inf, NO_TABLE, NO_TABLE) == 1.0
    assert valve.opening_fraction(0.01, code, 0.02, math.inf, NO_TABLE, NO_TABLE) == pytest.approx(0.5)
    assert all(b >= a for a, b in itertools.pairwise(f))


def test_linear_is_linear_and_cosine_is_smooth():
    lin = valve.opening_fraction(0.005, valve.LINEAR, 0.02, math.inf, NO_TABLE, NO_TABLE)
    cos = valve.opening_fraction(0.005, valve.COSINE, 0.02, math.inf, NO_TABLE, NO_TABLE)
    assert lin == pytest.approx(0.25)
    assert cos == pytest.approx(0.5 * (1 - math.cos(math.pi / 4)))
    eps = 1e-7  # zero slope at both ends for the S-curve
    assert valve.opening_fraction(eps, valve.COSINE, 0.02, math.inf, NO_TABLE, NO_TABLE) < 1e-9


def test_instant_and_closing():
    assert valve.opening_fraction(0.0, valve.INSTANT, 0.02, math.inf, NO_TABLE, NO_TABLE) == 1.0
    assert valve.opening_fraction(0.2, valve.INSTANT, 0.02, 0.1, NO_TABLE, NO_TABLE) == 0.0
    # linear closing mirrors the opening: half closed half an opening time after closing starts
    assert valve.opening_fraction(0.11, valve.LINEAR, 0.02, 0.1, NO_TABLE, NO_TABLE) == pytest.approx(0.5)
    assert valve.opening_fraction(0.13, valve.LINEAR, 0.02, 0.1, NO_TABLE, NO_TABLE) == 0.0


def test_table_law_interpolates_and_holds_ends():
    t = np.array([0.0, 0.01, 0.03])
    f = np.array([0.0, 0.2, 1.0])
    assert valve.opening_fraction(0.005, valve.TABLE, 0, math.inf, t, f) == pytest.approx(0.1)
    assert valve.opening_fraction(0.02, valve.TABLE, 0, math.inf, t, f) == pytest.approx(0.6)
    assert valve.opening_fraction(1.0, valve.TABLE, 0, math.inf, t, f) == 1.0


def test_breakpoints():
    assert list(valve.law_breakpoints(valve.LINEAR, 0.02, math.inf, NO_TABLE)) == [0.02]
    assert list(valve.law_breakpoints(valve.COSINE, 0.02, 0.1, NO_TABLE)) == [0.02, 0.1, pytest.approx(0.12)]
    assert list(valve.law_breakpoints(valve.INSTANT, 0.02, 0.1, NO_TABLE)) == [0.1]
    assert list(valve.law_breakpoints(valve.INSTANT, 0.02, math.inf, NO_TABLE)) == []


def test_gate_law_is_the_uncovered_segment_of_a_round_port() -> None:
    """The gate law (docs/architecture.md's worked example of a new part): the open share equals
    the area of the circular segment below the gate's edge, integrated numerically."""
    import math

    from scipy.integrate import quad

    from pneulaunch.physics.valve import GATE, gate_fraction, opening_fraction

    for s in (0.0, 0.1, 0.3, 0.5, 0.8, 1.0):
        chord = quad(lambda y: 2.0 * math.sqrt(max(0.25 - (y - 0.5) ** 2, 0.0)), 0.0, s)[0]
        assert gate_fraction(s) == pytest.approx(chord / (math.pi / 4.0), abs=1e-9)
    none = np.zeros(2)
    assert opening_fraction(0.005, GATE, 0.02, math.inf, none, none) == pytest.approx(gate_fraction(0.25))
    assert opening_fraction(0.03, GATE, 0.02, math.inf, none, none) == 1.0


def test_gate_law_runs_in_both_solvers() -> None:
    import pneulaunch
    from pneulaunch.solvers.batch import simulate_batch

    config = pneulaunch.load_config(preset="minirobot", overrides=["valve.opening_law='gate'"])
    result = pneulaunch.simulate(config)
    batch = simulate_batch(config)
    assert result.exited and batch.exited[0]
    assert batch.exit_velocity_m_s[0] == pytest.approx(result.summary["exit_velocity_m_s"], rel=1e-5)
    assert [e.name for e in batch.events(0)] == [e.name for e in result.events]
    # the histories follow the law: a quarter into the opening, the segment of a quarter depth
    from pneulaunch.physics.valve import gate_fraction

    h = result.histories
    k = int(np.argmin(abs(h["time"] - 0.25 * config.valve.opening_time)))
    s = h["time"][k] / config.valve.opening_time
    assert h["valve_open_fraction"][k] == pytest.approx(gate_fraction(s), rel=1e-12)
