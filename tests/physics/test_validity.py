"""The ideal-gas validity table against CoolProp (where installed) and its interpolation."""

import math

import pytest

from pneulaunch.physics import validity


@pytest.mark.parametrize(
    ("gas", "fluid", "pressure", "temperature"),
    [("air", "Air", 2e6, 293.15), ("air", "Air", 15e6, 300.0), ("nitrogen", "Nitrogen", 30e6, 293.15),
     ("helium", "Helium", 5e6, 330.0), ("carbon_dioxide", "CarbonDioxide", 2e6, 293.15)],
)  # fmt: skip
def test_table_matches_coolprop(gas, fluid, pressure, temperature):
    coolprop = pytest.importorskip("CoolProp.CoolProp")
    z = coolprop.PropsSI("Z", "P", pressure, "T", temperature, fluid)
    # bilinear interpolation on a 1.47x pressure grid: within 0.4 % of Z (0.02 of a 12 % error)
    assert validity.ideal_gas_error(gas, pressure, temperature) == pytest.approx(abs(z - 1), abs=4e-3)


def test_outside_the_table_is_nan():
    assert math.isnan(validity.ideal_gas_error("air", 1e11, 293.15))
    assert math.isnan(validity.ideal_gas_error("carbon_dioxide", 2e5, 200.0))  # solid CO2


def test_warnings_name_the_figure():
    warnings = validity.warnings_for("carbon_dioxide", [("cylinder", 2e6, 293.15)], 0.05, 12.0)
    assert len(warnings) == 1 and "off by 11.6%" in warnings[0]
    assert validity.warnings_for("air", [("cylinder", 2e6, 293.15)], 0.05, 12.0) == []
    fast = validity.warnings_for("air", [("cylinder", 2e6, 293.15)], 0.5, 180.0)
    assert "Mach 0.50" in fast[0]
