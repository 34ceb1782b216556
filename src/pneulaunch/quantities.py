"""The field types of the config: floats given in SI or as unit strings, converted and bounded.

``quantity("Pa", gt=0)`` is a pydantic ``BeforeValidator`` that reads ``"2 MPa"`` (pint at the
edge, :mod:`pneulaunch.units`) or a bare SI number, checks the bounds and says in one line what
is allowed; ``unit_of`` in :mod:`pneulaunch.config` reads the unit back.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BeforeValidator, ConfigDict

from pneulaunch.units import UnitError, to_si


def _bound_text(unit: str, gt: float | None, ge: float | None, le: float | None) -> str:
    suffix = f" {unit}" if unit else ""
    parts = []
    if gt is not None:
        parts.append(f"> {gt:g}{suffix}")
    if ge is not None:
        parts.append(f">= {ge:g}{suffix}")
    if le is not None:
        parts.append(f"<= {le:g}{suffix}")
    return " and ".join(parts)


def quantity(
    unit: str,
    *,
    gt: float | None = None,
    ge: float | None = None,
    le: float | None = None,
) -> Any:
    """A float field given in SI or as a unit string, converted to ``unit`` and bound-checked."""

    def convert(value: Any) -> Any:
        if value is None:
            return None
        try:
            number = to_si(value, unit)
        except UnitError as error:
            raise ValueError(str(error)) from None
        if (
            (gt is not None and not number > gt)
            or (ge is not None and not number >= ge)
            or (le is not None and not number <= le)
        ):
            raise ValueError(f"must be {_bound_text(unit, gt, ge, le)}, got {value!r}")
        return number

    convert.si_unit = unit  # type: ignore[attr-defined]  # read back by unit_of()
    return BeforeValidator(convert)


def field_value(name: str, value: Any, unit: str, **bounds: float) -> float:
    """``value`` read as a field of ``unit`` within ``bounds`` (:func:`quantity`'s), outside a
    field (a model validator that derives one input from another); errors are named ``name``."""
    try:
        return quantity(unit, **bounds).func(value)
    except ValueError as error:
        raise ValueError(f"{name}: {error}") from None


def strict() -> ConfigDict:
    """A table's pydantic settings: unknown keys are errors, assignments are validated."""
    return ConfigDict(extra="forbid", validate_assignment=True)


Pressure = Annotated[float, quantity("Pa", gt=0)]
Volume = Annotated[float, quantity("m^3", gt=0)]
Length = Annotated[float, quantity("m", gt=0)]
Time = Annotated[float, quantity("s", gt=0)]
