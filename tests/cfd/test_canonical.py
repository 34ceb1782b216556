"""The canonical cases' references and case files (no OpenFOAM needed)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pneulaunch.cfd import canonical


def test_the_simple_wave_is_the_riemann_invariant_carried_from_rest():
    """p/p0 = (c/c0)^(2 gamma/(gamma-1)) with c = c0 - (gamma-1) v / 2: at rest p0; at the
    escape speed 2 c0 / (gamma - 1) nothing; an isentrope between."""
    gamma, c0, p0 = 1.4, 343.0, 1e6
    assert canonical.simple_wave_pressure(np.array([0.0]), p0, c0, gamma)[0] == p0
    escape = 2 * c0 / (gamma - 1)
    assert canonical.simple_wave_pressure(np.array([escape]), p0, c0, gamma)[0] == 0.0
    v = np.array([20.0])
    c = c0 - 0.5 * (gamma - 1) * v[0]
    rho_ratio = (c / c0) ** (2 / (gamma - 1))  # on the isentrope p ~ rho^gamma, c^2 ~ rho^(gamma-1)
    assert canonical.simple_wave_pressure(v, p0, c0, gamma)[0] == pytest.approx(
        p0 * rho_ratio**gamma, rel=1e-12
    )


def test_lagranges_velocity_solves_its_equation_of_motion():
    """(M + m/3) dv/dt = (p - p_a) A with p = p0 (V0/V)^gamma, integrated by scipy, against the
    closed form from the energy; the exit time against the quadrature of dx / v."""
    config = canonical.lagrange_config()
    s = canonical._lagrange_state(config)
    m_eff = s["mass"] + s["gas_mass"] / 3

    def rates(_t, y):
        x, v = y
        p = s["p0"] * (s["v0"] / (s["v0"] + s["area"] * x)) ** s["gamma"]
        return [v, (p - s["p_ahead"]) * s["area"] / m_eff]

    hit = lambda _t, y: y[0] - s["travel"]  # noqa: E731
    hit.terminal = True
    ode = solve_ivp(rates, (0, 1), [0.0, 0.0], events=hit, rtol=1e-11, atol=1e-12)
    v_exit = canonical.lagrange_velocity(
        np.array([s["travel"]]),
        s["p0"],
        s["v0"],
        s["area"],
        s["mass"],
        s["gas_mass"],
        s["gamma"],
        s["p_ahead"],
    )[0]
    assert ode.y_events[0][0][1] == pytest.approx(v_exit, rel=1e-8)
    assert canonical.lagrange_exit_time(config) == pytest.approx(ode.t_events[0][0], rel=1e-8)
    # t = integral of dx / v, with x = u^2 to take out the 1 / sqrt(x) of the start
    u = np.linspace(0.0, math.sqrt(s["travel"]), 20001)[1:]
    v = canonical.lagrange_velocity(
        u**2, s["p0"], s["v0"], s["area"], s["mass"], s["gas_mass"], s["gamma"], s["p_ahead"]
    )
    a0 = (s["p0"] - s["p_ahead"]) * s["area"] / m_eff
    integrand = np.concatenate([[2.0 / math.sqrt(2.0 * a0)], 2.0 * u / v])
    quadrature = np.trapezoid(integrand, np.concatenate([[0.0], u]))
    assert canonical.lagrange_exit_time(config) == pytest.approx(quadrature, rel=1e-6)
    assert s["c0"] == pytest.approx(math.sqrt(1.4 * 287.055 * 293.15), rel=1e-4)


def test_the_lagrange_case_charges_the_chamber_behind_a_closed_breech(tmp_path):
    from pneulaunch.cfd.metadata import CaseMetadata, foamlib

    info = canonical.write_lagrange_case(tmp_path / "lagrange")
    FoamFile = foamlib().FoamFile
    fields = (info.path / "system" / "setFieldsDict").read_text()
    assert "volScalarFieldValue p 1000000" in fields and "volScalarFieldValue p_rgh 1000000" in fields
    u = (info.path / "0" / "U").read_text()
    breech = u[u.index("breech") : u.index("}", u.index("breech"))]
    assert "noSlip" in breech and "flowRateInletVelocity" not in breech
    metadata = CaseMetadata.read(info.path)
    assert metadata.motion_start == 0.0 and metadata.hold_until == 0.0 and metadata.start == "rest"
    assert metadata.end_time == pytest.approx(1.3 * canonical.lagrange_exit_time(canonical.lagrange_config()))
    assert metadata.max_delta_t_moving <= canonical.LAGRANGE_MAX_STEP
    medium = FoamFile(info.path / "constant" / "thermophysicalProperties.water")
    assert medium["thermoType"]["equationOfState"] == "perfectGas"
    assert not (info.path / "system" / "bodyMotion").exists()  # free from t = 0


def test_the_slug_reference_is_a_rigid_column_with_rayleighs_end_correction(tmp_path):
    """At the start the whole column, the piston and the added mass outside move together:
    dv/dt = (p0 - p_h) A / (M + m_gap + rho A (l + 8 r / (3 pi))); the end correction makes the
    exit slower; the case is a charged chamber behind a closed breech, water ahead."""
    from pneulaunch.parameters import ambient_pressure, medium_density

    config = canonical.slug_config()
    with_end, without = canonical.slug_motion(config), canonical.slug_motion(config, end_correction=False)
    area = math.pi * config.tube.diameter**2 / 4
    rho = medium_density(config)
    gap = math.pi * (config.tube.diameter**2 - config.robot.diameter**2) / 4 * config.robot.length
    column = config.tube.length - config.robot.length + 8 * config.tube.diameter / 2 / (3 * math.pi)
    a0 = (
        (config.cylinder.pressure - ambient_pressure(config))
        * area
        / (config.robot.mass + rho * (gap + area * column))
    )
    t, v = with_end["time"], with_end["velocity"]
    assert (v[1] - v[0]) / (t[1] - t[0]) == pytest.approx(a0, rel=2e-3)
    assert with_end["velocity"][-1] < without["velocity"][-1] and with_end["time"][-1] > without["time"][-1]
    info = canonical.write_slug_case(tmp_path / "slug")
    assert "volScalarFieldValue p 2000000" in (info.path / "system" / "setFieldsDict").read_text()
    assert info.end_time == pytest.approx(1.5 * with_end["time"][-1])
