"""Units at the edges: strings such as ``"2 MPa"`` or ``"30 L"`` become SI floats.

Everything inside pneulaunch is SI. Parsing is done by pint, whose registry is built lazily
(importing it costs about 0.15 s, which a ``--help`` or an all-SI config should not pay).
"""

from __future__ import annotations

import math
import re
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
    "m/s": "velocity",
    "rad": "angle",
    "W/(m^2 K)": "heat transfer coefficient",
    "": "dimensionless",
}


class UnitError(ValueError):
    """A value that cannot be read as a quantity of the wanted dimension."""


@lru_cache(maxsize=1)
def registry() -> Any:
    """The shared pint UnitRegistry (offset units such as degC convert to kelvin)."""
    import pint

    try:
        # pint caches its parsed unit definitions on disk: 17 ms instead of 130 ms per start
        return pint.UnitRegistry(cache_folder=":auto:", autoconvert_offset_to_baseunit=True)
    except OSError:  # no writable cache folder: build from the definitions each time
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


# A fast path for the plain "<number> <unit>" strings that configs are made of. Importing pint
# and building its registry costs about 0.15 s, a quarter of a CLI run; these units convert
# by a factor (and, for degC, an offset), and tests/test_units.py checks every one against pint.
# Anything else (compound units, other spellings, "psi", ...) goes to pint.
_FAST_UNITS: dict[str, tuple[str, float, float]] = {
    # unit: (SI unit, factor, offset)
    "Pa": ("Pa", 1.0, 0.0),
    "kPa": ("Pa", 1e3, 0.0),
    "MPa": ("Pa", 1e6, 0.0),
    "bar": ("Pa", 1e5, 0.0),
    "mbar": ("Pa", 1e2, 0.0),
    "atm": ("Pa", 101_325.0, 0.0),
    "m": ("m", 1.0, 0.0),
    "cm": ("m", 1e-2, 0.0),
    "mm": ("m", 1e-3, 0.0),
    "km": ("m", 1e3, 0.0),
    "m^2": ("m^2", 1.0, 0.0),
    "m**2": ("m^2", 1.0, 0.0),
    "cm^2": ("m^2", 1e-4, 0.0),
    "mm^2": ("m^2", 1e-6, 0.0),
    "m^3": ("m^3", 1.0, 0.0),
    "m**3": ("m^3", 1.0, 0.0),
    "L": ("m^3", 1e-3, 0.0),
    "l": ("m^3", 1e-3, 0.0),
    "mL": ("m^3", 1e-6, 0.0),
    "s": ("s", 1.0, 0.0),
    "ms": ("s", 1e-3, 0.0),
    "kg": ("kg", 1.0, 0.0),
    "g": ("kg", 1e-3, 0.0),
    "N": ("N", 1.0, 0.0),
    "kN": ("N", 1e3, 0.0),
    "K": ("K", 1.0, 0.0),
    "degC": ("K", 1.0, 273.15),
    "kg/m^3": ("kg/m^3", 1.0, 0.0),
    "m/s^2": ("m/s^2", 1.0, 0.0),
    "m/s": ("m/s", 1.0, 0.0),
}


def _fast_parse(text: str, unit: str) -> float | None:
    number, _, symbol = text.strip().partition(" ")
    entry = _FAST_UNITS.get(symbol.strip())
    if entry is None or entry[0] != unit:
        return None
    try:
        value = float(number)
    except ValueError:
        return None
    return value * entry[1] + entry[2]


def _parse(text: str, unit: str) -> float:
    try:
        return float(text)  # "0.6", "1e-4": bare numbers in quotes, no pint needed
    except ValueError:
        pass
    fast = _fast_parse(text, unit)
    if fast is not None:
        return fast
    ureg = registry()
    try:
        quantity = ureg.Quantity(text.strip())
    except Exception:  # pint raises several unrelated types for garbage input
        raise UnitError(f"cannot read {text!r} as a quantity (write e.g. '2 MPa', '30 L')") from None
    target = ureg.Quantity(1.0, unit.replace("^", "**")) if unit else ureg.Quantity(1.0)
    if quantity.dimensionality != target.dimensionality:
        raise UnitError(_mismatch(text, unit, _dimension_name(quantity.dimensionality)))
    return float(quantity.to(target.units).magnitude)


# Units to suggest in an error, per SI unit of the wanted quantity.
EXAMPLES: dict[str, str] = {
    "Pa": "'2 MPa', '20 bar', '300 psi', '19 barg'",
    "m^3": "'30 L', '0.03 m^3', '500 mL'",
    "m^2": "'96.8 mm^2', '1 cm^2', '0.15 in^2'",
    "m": "'1.5 m', '20 mm', '1.5 in'",
    "s": "'0.02 s', '20 ms'",
    "K": "'293.15 K', '20 degC', '68 degF'",
    "kg": "'3.3 kg', '150 g', '2 lb'",
    "N": "'40 N', '10 lbf'",
    "kg/m^3": "'1025 kg/m^3'",
    "m/s^2": "'9.81 m/s^2'",
    "m/s": "'10 m/s', '30 ft/s'",
    "rad": "'30 deg', '0.5 rad'",
    "W/(m^2 K)": "'25 W/(m^2 K)'",
}
# Dimensions a wrong unit may have, named for the error (pint's dimensionality as text).
_DIMENSIONS = {
    "[current] * [time]": "an electric charge (C is coulomb)",
    "[length]": "a length",
    "[length] ** 2": "an area",
    "[length] ** 3": "a volume",
    "[mass]": "a mass",
    "[time]": "a time",
    "[temperature]": "a temperature",
    "[mass] / [length] / [time] ** 2": "a pressure",
    "[length] * [mass] / [time] ** 2": "a force",
    "[length] / [time]": "a velocity",
    "dimensionless": "a plain number",
}


def _dimension_name(dimensionality: Any) -> str | None:
    return _DIMENSIONS.get(str(dimensionality))


def article(noun: str) -> str:
    """``noun`` with its indefinite article ("an area", "a pressure")."""
    return f"{'an' if noun[:1] in 'aeiou' else 'a'} {noun}"


def _mismatch(text: str, unit: str, found: str | None) -> str:
    """The one-line error of a quantity of the wrong dimension: what was expected (with
    examples), what it is, and the common slips (C for degC)."""
    what = SI_UNITS.get(unit, unit)
    message = f"{text!r} is not {article(what)}"
    if found is not None:
        message += f" but {found}"
    if unit == "K" and re.fullmatch(r"\s*[-+0-9.eE]+\s*C\s*", text):
        return message + f"; write {text.strip()[:-1].strip() + ' degC'!r} for degrees Celsius"
    expected = EXAMPLES.get(unit, f"units convertible to {unit or '1'}")
    return message + f" (write {article(what)} such as {expected})"


# Gauge pressure units: read relative to the atmosphere where the gauge is read
# (environment.surface_pressure). psi is the international avoirdupois pound-force per square
# inch, 6894.757293168 Pa (NIST SP 811, B.8).
GAUGE_UNITS: dict[str, float] = {
    "Pag": 1.0,
    "kPag": 1e3,
    "MPag": 1e6,
    "barg": 1e5,
    "psig": 6894.757293168361,
}
_GAUGE = re.compile(r"^\s*([-+]?[0-9.]+(?:[eE][-+]?[0-9]+)?)\s*(" + "|".join(GAUGE_UNITS) + r")\s*$")


def gauge_pressure(value: Any) -> float | None:
    """The gauge pressure [Pa] of a string such as ``"7 barg"`` or ``"70 psig"``; None if the
    value is not written in a gauge unit.

    Examples
    --------
    >>> gauge_pressure("7 barg"), round(gauge_pressure("70 psig")), gauge_pressure("7 bar")
    (700000.0, 482633, None)
    """
    if not isinstance(value, str):
        return None
    match = _GAUGE.match(value)
    return float(match.group(1)) * GAUGE_UNITS[match.group(2)] if match else None


# How quantities are shown in tables and plots (JSON and files stay SI): SI unit ->
# (shown unit, factor, offset), shown = SI x factor + offset. Exact conversion factors from
# NIST SP 811, Appendix B (ft = 0.3048 m, lb = 0.45359237 kg, lbf = 4.4482216152605 N).
_FT, _LB, _LBF, _PSI = 0.3048, 0.45359237, 4.4482216152605, 6894.757293168361
DISPLAY_SYSTEMS: dict[str, dict[str, tuple[str, float, float]]] = {
    "si": {
        "Pa": ("MPa abs", 1e-6, 0.0),  # every pressure shown is absolute, and says so
        "m^3": ("L", 1e3, 0.0),
        "m^2": ("mm^2", 1e6, 0.0),
    },
    "imperial": {
        "Pa": ("psia", 1.0 / _PSI, 0.0),
        "m": ("ft", 1.0 / _FT, 0.0),
        "m/s": ("ft/s", 1.0 / _FT, 0.0),
        "m/s^2": ("ft/s^2", 1.0 / _FT, 0.0),
        "kg": ("lb", 1.0 / _LB, 0.0),
        "kg/s": ("lb/s", 1.0 / _LB, 0.0),
        "N": ("lbf", 1.0 / _LBF, 0.0),
        "J": ("ft lbf", 1.0 / (_FT * _LBF), 0.0),
        "K": ("degF", 1.8, -459.67),
        "m^3": ("in^3", 1.0 / _FT**3 * 1728.0, 0.0),
        "m^2": ("in^2", 1.0 / _FT**2 * 144.0, 0.0),
        "kg/m^3": ("lb/ft^3", _FT**3 / _LB, 0.0),
    },
}
UNIT_SYSTEMS = tuple(DISPLAY_SYSTEMS)


def shown_unit(unit: str, system: str = "si") -> tuple[str, float, float]:
    """(shown unit, factor, offset) of an SI ``unit`` in a display ``system`` (``si`` or
    ``imperial``); units without a conversion are shown as they are.

    Examples
    --------
    >>> shown_unit("Pa", "imperial")[0], round(2e6 * shown_unit("Pa", "imperial")[1], 1)
    ('psia', 290.1)
    >>> unit, factor, offset = shown_unit("K", "imperial"); round(293.15 * factor + offset, 2)
    68.0
    """
    return DISPLAY_SYSTEMS[system].get(unit, (unit, 1.0, 0.0))


# SI quantities inside a message ("reaches 254 m/s", "peak 0.51 MPa"): (SI unit, factor to it)
_TEXT_UNITS = {
    "m/s^2": ("m/s^2", 1.0),
    "m/s": ("m/s", 1.0),
    "kg/m^3": ("kg/m^3", 1.0),
    "m^3": ("m^3", 1.0),
    "m^2": ("m^2", 1.0),
    "MPa": ("Pa", 1e6),
    "kPa": ("Pa", 1e3),
    "Pa": ("Pa", 1.0),
    "kg": ("kg", 1.0),
    "m": ("m", 1.0),
    "N": ("N", 1.0),
    "K": ("K", 1.0),
    "J": ("J", 1.0),
}
_QUANTITY_IN_TEXT = re.compile(
    r"(?<![\w.])([-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?) ("
    + "|".join(re.escape(u) for u in _TEXT_UNITS)
    + r")(?![\w/^*])"
)


def shown_text(text: str, system: str = "si") -> str:
    """A message (a warning, a reason) with its SI quantities shown in a display ``system``.

    >>> shown_text("the projectile reaches 254 m/s at 0.51 MPa", "imperial")
    'the projectile reaches 833.3 ft/s at 73.97 psia'
    """
    if system == "si":
        return text

    def convert(match: re.Match[str]) -> str:
        unit, factor = _TEXT_UNITS[match.group(2)]
        shown, to_shown, offset = shown_unit(unit, system)
        return f"{float(match.group(1)) * factor * to_shown + offset:.4g} {shown}"

    return _QUANTITY_IN_TEXT.sub(convert, text)
