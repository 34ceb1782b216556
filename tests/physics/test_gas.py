"""Gas properties against textbook values (NIST, Anderson "Modern Compressible Flow" App. A)."""

import pytest

from pneulaunch.physics import gas


def test_air_gas_constant_is_the_errata_value():
    assert gas.GASES["air"].R == pytest.approx(287.05, abs=0.01)


@pytest.mark.parametrize(
    ("name", "beta"),
    [("air", 0.52828), ("nitrogen", 0.52828), ("helium", 0.48714), ("carbon_dioxide", 0.54772)],
)
def test_critical_pressure_ratio(name, beta):
    assert gas.GASES[name].critical_pressure_ratio == pytest.approx(beta, abs=5e-5)


def test_specific_heats_are_consistent():
    for species in gas.GASES.values():
        assert species.cp - species.cv == pytest.approx(species.R)
        assert species.cp / species.cv == pytest.approx(species.kappa)


def test_air_specific_heats_textbook():
    air = gas.GASES["air"]
    assert air.cp == pytest.approx(1004.7, abs=0.5)
    assert air.cv == pytest.approx(717.6, abs=0.5)


def test_equation_of_state_round_trip():
    R = gas.GASES["air"].R
    m = gas.mass_from_state(2e6, 293.15, 0.03, R)
    assert m == pytest.approx(0.71301, abs=1e-5)  # 2 MPa, 30 L of air at 20 degC
    assert gas.pressure(m, 293.15, 0.03, R) == pytest.approx(2e6)


def test_speed_of_sound_air():
    assert gas.speed_of_sound(1.4, gas.GASES["air"].R, 288.15) == pytest.approx(340.3, abs=0.1)


def test_internal_energy_temperature():
    cv = gas.GASES["air"].cv
    assert gas.temperature_from_internal_energy(2.0 * cv * 300.0, 2.0, cv) == pytest.approx(300.0)
    assert gas.critical_pressure_ratio(1.4) == pytest.approx(0.528282, abs=1e-6)  # Anderson, Table A.1, M = 1
