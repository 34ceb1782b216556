"""Adiabatic discharge of the cylinder (eqs. 3 and 5) against the isentropic closed form."""

import pytest
from scipy.integrate import solve_ivp

from pneulaunch.physics import cylinder, gas

AIR = gas.GASES["air"]
V = 0.03


def test_eq3_integrates_to_isentropic_pressure():
    m0 = gas.mass_from_state(2e6, 293.15, V, AIR.R)
    outflow = 0.25  # [kg/s], constant

    def rhs(t, y):
        m, temperature = y
        return [-outflow, cylinder.temperature_rate(m, temperature, outflow, 0.0, AIR.kappa)]

    sol = solve_ivp(rhs, (0, 1.0), [m0, 293.15], rtol=1e-11, atol=1e-12)
    m, temperature = sol.y[:, -1]
    p = gas.pressure(m, temperature, V, AIR.R)
    assert p == pytest.approx(cylinder.isentropic_pressure(2e6, m / m0, AIR.kappa), rel=1e-8)
    # T / T0 = (P / P0)^((k-1)/k)
    assert temperature / 293.15 == pytest.approx((p / 2e6) ** (0.4 / 1.4), rel=1e-8)


def test_eq5_is_the_derivative_of_the_state_equation():
    m, temperature, outflow = 0.5, 280.0, 0.3
    p = gas.pressure(m, temperature, V, AIR.R)
    dT = cylinder.temperature_rate(m, temperature, outflow, 0.0, AIR.kappa)
    dp_state = AIR.R / V * (-outflow * temperature + m * dT)
    assert cylinder.pressure_rate(m, p, outflow, AIR.kappa) == pytest.approx(dp_state)


def test_backflow_of_gas_at_cylinder_temperature_heats_by_compression():
    # gas entering at the cylinder's own temperature raises T by (k-1) T dm/m
    rate = cylinder.temperature_rate(1.0, 300.0, -0.1, 300.0, 1.4)
    assert rate == pytest.approx(0.1 * (1.4 * 300 - 300))
