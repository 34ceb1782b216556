"""Gap flow (eq. 16), volume growth (eq. 17), robot forces (eqs. 18-19), hydrostatics."""

import pytest

from pneulaunch.physics import environment, robot, tube


def test_annulus_of_the_paper():
    # 1 mm radial clearance in a 102 mm bore: pi/4 (102^2 - 100^2) mm^2 = 317.30 mm^2
    assert tube.annulus_area(0.102, 0.100) == pytest.approx(317.30e-6, rel=1e-5)


def test_gap_flow_is_bernoulli_far_from_zero():
    q = tube.gap_volume_flow(0.6, 3.17e-4, 3e5, 2e5, 1025.0)
    # 1 bar over the gap drives seawater at sqrt(2 x 1e5 / 1025) = 13.968 m/s (Torricelli)
    assert q / (0.6 * 3.17e-4) == pytest.approx(13.968, rel=1e-4)


def test_gap_flow_sign_zero_and_seal():
    assert tube.gap_volume_flow(0.6, 3e-4, 2e5, 2e5, 1025.0) == 0.0
    assert tube.gap_volume_flow(0.6, 3e-4, 1.5e5, 2e5, 1025.0) < 0.0
    assert tube.gap_volume_flow(0.0, 3e-4, 5e5, 2e5, 1025.0) == 0.0


def test_volume_rate_and_energy_rate():
    assert tube.gas_volume_rate(0.01, 2.0, 0.001) == pytest.approx(0.021)
    # 30 kW of enthalpy in, 8 kW of P dV work out
    assert tube.internal_energy_rate(0.1, 3e5, 4e5, 0.02) == pytest.approx(22_000.0)


def test_hydrostatic_pressure_10_m_seawater():
    p = environment.hydrostatic_pressure(101325.0, 1025.0, 10.0)
    assert p == pytest.approx(201_843.2, abs=0.1)  # about 2 atm: 10 m of seawater is one more


def test_friction_on_net_weight_plus_seal():
    b = robot.buoyancy_force(1025.0, 3.1416e-3, 9.80665)
    f = robot.friction_force(0.1, 3.3, 9.80665, b, 50.0)
    assert b == pytest.approx(31.5788, rel=1e-5)  # 3.22 kg of seawater displaced
    assert f == pytest.approx(50.0783, rel=1e-6)  # 0.1 x 0.78 N net weight + the 50 N seal
    neutral = robot.friction_force(0.2, 1.0, 9.81, 9.81, 0.0)
    assert neutral == 0.0


def test_breakaway_and_motion():
    assert robot.breakaway_margin(100.0, 150.0) < 0  # held
    assert robot.breakaway_margin(200.0, 150.0) == pytest.approx(50.0)  # breaks away
    assert robot.acceleration(100.0, 20.0, 150.0, 5.0, 1.0) == pytest.approx(-14.0)  # decelerates
    assert robot.acceleration(200.0, 0.0, 150.0, 5.0, 0.0) == pytest.approx(10.0)
    assert robot.acceleration(100.0, 0.0, 150.0, 5.0, 0.0) == 0.0  # stiction: never backwards


def test_moving_mass_includes_water_column_ahead():
    s = robot.circle_area(0.102)
    assert robot.moving_mass(3.3, 1025.0, s, 0.4) == pytest.approx(6.65023, rel=1e-6)  # + 3.35 kg of water
    assert robot.moving_mass(3.3, 1025.0, s, -0.1) == 3.3


def test_drag_and_pressure_force():
    s = robot.circle_area(0.1)
    assert robot.drag_force(0.8, 1025.0, s, 10.0) == pytest.approx(322.013, rel=1e-6)  # q S C_D at 10 m/s
    assert robot.drag_force(0.8, 1025.0, s, -10.0) < 0
    assert robot.pressure_force(3e5, 3e5, s, 1.0) == 0.0
    assert robot.pressure_force(3e5, 3e5, s, 0.7) == 0.0  # no net force at equal pressures, whatever the tail


def test_a_tail_seal_drives_the_bore_area_and_carries_the_gap_water():
    s, bore = robot.circle_area(0.1), robot.circle_area(0.102)
    assert robot.drive_area(s, bore, True) == bore
    assert robot.drive_area(s, bore, False) == s
    gap = bore - s
    assert robot.gap_water_mass(1025.0, gap, 0.4, 1.0) == pytest.approx(1025.0 * gap * 0.4)
    # the head is out: only the part still in the tube carries gap water; none once out
    assert robot.gap_water_mass(1025.0, gap, 0.4, 0.1) == pytest.approx(1025.0 * gap * 0.1)
    assert robot.gap_water_mass(1025.0, gap, 0.4, -0.1) == 0.0
