"""Units at the edges: strings such as ``"2 MPa"`` or ``"30 L"`` become SI floats.

Everything inside pneulaunch is SI. Parsing is done by pint, whose registry is built lazily
(importing and building it costs about 0.3 s, which a ``--help`` should not pay).
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

# The SI unit each physical quantity of a config is converted to, by the name used in errors.
SI_UNITS: dict[str, str] = {
    "Pa": "pressure",
    "m^3": "volume",
    "m^2": "area",
    "m": "length",
    "s": "time",
    "K": "temperature",
    "kg": "mass",
    "N": "force",
    "kg/m^3": "density",
    "m/s^2": "acceleration",
    "": "dimensionless",
}


class UnitError(ValueError):
    """A value that cannot be read as a quantity of the wanted dimension."""


@lru_cache(maxsize=1)
def registry() -> Any:
    """The shared pint UnitRegistry (offset units such as degC convert to kelvin)."""
    import pint

    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def to_si(value: Any, unit: str) -> float:
    """Convert a config value to a float in the SI ``unit`` (a key of :data:`SI_UNITS`).

    A bare number (int or float) is taken as already SI. A string is parsed by pint; a
    string without a unit (``"0.6"``) is a bare number. Raises :class:`UnitError` with a
    message that names the expected dimension.
    """
    if isinstance(value, bool):
        raise UnitError(f"expected a number or a quantity in {unit or 'no unit'}, got {value!r}")
    if isinstance(value, int | float):
        number = float(value)
    elif isinstance(value, str):
        number = _parse(value, unit)
    else:
        raise UnitError(f"expected a number or a string like '2 MPa', got {value!r}")
    if not math.isfinite(number):
        raise UnitError(f"must be a finite number, got {value!r}")
    return number


def _parse(text: str, unit: str) -> float:
    try:
        return float(text)  # "0.6", "1e-4": bare numbers in quotes, no pint needed
    except ValueError:
        pass
    ureg = registry()
    try:
        quantity = ureg.Quantity(text.strip())
    except Exception:  # pint raises several unrelated types for garbage input
        raise UnitError(f"cannot read {text!r} as a quantity (write e.g. '2 MPa', '30 L')") from None
    target = ureg.Quantity(1.0, unit.replace("^", "**")) if unit else ureg.Quantity(1.0)
    if quantity.dimensionality != target.dimensionality:
        what = SI_UNITS.get(unit, unit)
        raise UnitError(f"{text!r} is not a {what} (expected units convertible to {unit or '1'})")
    return float(quantity.to(target.units).magnitude)
