"""Unit parsing: the fast path agrees with pint, and errors name the expected dimension."""

import pytest

from pneulaunch import units


@pytest.mark.parametrize("symbol", sorted(units._FAST_UNITS))
def test_fast_path_agrees_with_pint(symbol):
    si_unit = units._FAST_UNITS[symbol][0]
    ureg = units.registry()
    text = f"2.5 {symbol}"
    expected = ureg.Quantity(text).to(si_unit.replace("^", "**")).magnitude
    assert units._fast_parse(text, si_unit) == pytest.approx(expected, rel=1e-12)
    assert units.to_si(text, si_unit) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("text", "unit", "expected"),
    [("30 psi", "Pa", 206842.7), ("1 ft", "m", 0.3048), ("68 degF", "K", 293.15), ("2 MPa", "Pa", 2e6)],
)
def test_pint_handles_the_rest(text, unit, expected):
    assert units.to_si(text, unit) == pytest.approx(expected, rel=1e-6)


def test_numbers_and_errors():
    assert units.to_si(3, "m") == 3.0
    assert units.to_si("0.6", "") == 0.6
    with pytest.raises(units.UnitError, match="is not a pressure"):
        units.to_si("2 L", "Pa")
    with pytest.raises(units.UnitError, match="cannot read"):
        units.to_si("lots", "Pa")
    with pytest.raises(units.UnitError, match="finite"):
        units.to_si(float("inf"), "Pa")
    with pytest.raises(units.UnitError, match="expected a number"):
        units.to_si([1], "Pa")
