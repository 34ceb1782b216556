"""Config keys as users type them: a key's unit, a number for it written anywhere (``--set``,
``--vary``, ``--dist``, ``--fit``, experiment files), with the same units and gauge suffixes
as a config file, and bounds validated as the key's values; unknown keys get a did-you-mean."""

from __future__ import annotations

import difflib
import re
from typing import Any

from pneulaunch.config import GAUGE_KEYS, LaunchConfig, parse_config
from pneulaunch.errors import ConfigError
from pneulaunch.overrides import apply_overrides
from pneulaunch.physics.environment import STANDARD_ATMOSPHERE
from pneulaunch.units import UnitError, gauge_pressure, to_si


def config_keys() -> list[str]:
    """Every ``table.key`` of a config."""
    return [
        f"{name}.{item}"
        for name, info in LaunchConfig.model_fields.items()
        for item in getattr(info.annotation, "model_fields", {})
    ]


def unit_of(key: str) -> str:
    """The SI unit of a numeric config key such as ``"cylinder.pressure"`` ("Pa"); "-" if none."""
    table, _, name = key.partition(".")
    section = LaunchConfig.model_fields.get(table)
    model = getattr(section, "annotation", None)
    field = getattr(model, "model_fields", {}).get(name)
    if field is None:
        close = difflib.get_close_matches(key, config_keys(), n=1, cutoff=0.6)
        raise ConfigError(f"{key}: not a config key" + (f" (did you mean {close[0]!r}?)" if close else ""))
    for item in field.metadata:
        unit = getattr(getattr(item, "func", None), "si_unit", None)
        if unit is not None:
            return unit or "-"
    return "-"


def quantity_of(
    key: str, text: Any, where: str, config: LaunchConfig | None = None, *, difference: bool = False
) -> float:
    """A number for the numeric config ``key`` as a user types it anywhere (``--dist``, ``--fit``,
    experiment files), in SI: the config's units, and gauge pressures (``"8 barg"``) of a
    gauge key (:data:`GAUGE_KEYS`) against ``config``'s surface pressure (the standard
    atmosphere without a config). ``difference``: a spread, not a level (a gauge or offset unit
    then gives its size: '0.5 barg' and '0.5 bar' are both 5e4 Pa, '2 degC' is 2 K). Errors are
    one line naming ``where``. Not bound-checked (a spread's tail may leave the key's range)."""
    unit = unit_of(key)
    unit = "" if unit == "-" else unit
    gauge = gauge_pressure(text)
    try:
        if gauge is not None:
            if tuple(key.split(".", 1)) not in GAUGE_KEYS and not difference:
                raise UnitError(
                    f"{text!r}: a gauge pressure is allowed for {', '.join('.'.join(k) for k in GAUGE_KEYS)}"
                )
            surface = config.environment.surface_pressure if config is not None else STANDARD_ATMOSPHERE
            return gauge if difference else surface + gauge
        value = to_si(text, unit)
        if (
            difference
            and isinstance(text, str)
            and (match := re.fullmatch(r"\s*[-+0-9.eE]+\s+(.+?)\s*", text))
        ):
            value -= to_si(f"0 {match.group(1)}", unit)  # an offset unit's zero is not zero
        return value
    except UnitError as error:
        raise ConfigError(f"{where}: {error}") from None


def read_pair(text: str) -> list[str] | str:
    """``"[0 N, 100 N]"`` (as the shell leaves an unquoted TOML list) as ``["0 N", "100 N"]``;
    quotes around the items are allowed. Text that is not a bracketed list comes back as it is.

    >>> read_pair("[0 N, '100 N']"), read_pair("0 N")
    (['0 N', '100 N'], '0 N')
    """
    match = re.fullmatch(r"\s*\[(.*)\]\s*", text)
    if match is None:
        return text
    return [item.strip().strip("'\"").strip() for item in match.group(1).split(",")]


def resolve_bounds(config: LaunchConfig, key: str, pair: Any, where: str) -> tuple[float, float]:
    """The (lower, upper) SI bounds of a numeric config ``key`` from ``pair`` (units allowed),
    each validated as the key's value on top of ``config``; errors name ``where`` (e.g.
    ``optimize.variables.valve.area`` or ``--fit valve.area``)."""
    if isinstance(pair, str):
        pair = read_pair(pair)
    if not isinstance(pair, list | tuple) or len(pair) != 2:
        raise ConfigError(f"{where}: give [lower, upper], got {pair!r}")
    data = config.to_dict()
    data.pop("optimize", None)
    values = []
    for bound in pair:
        try:
            resolved = parse_config(apply_overrides(data, [f"{key}={bound!r}"]))
        except ConfigError as error:
            raise ConfigError(f"{where}: bound {bound!r}: {error}") from None
        table, _, name = key.partition(".")
        values.append(getattr(getattr(resolved, table), name))
    low, high = values
    if not isinstance(low, float | int) or isinstance(low, bool):
        raise ConfigError(f"{where}: not a numeric config key")
    if not high > low:
        raise ConfigError(f"{where}: the upper bound must exceed the lower, got {list(pair)}")
    return float(low), float(high)


BOUND_SHARE = 0.01  # a value within 1 % of its range from a bound is "at" it


def at_bound(value: float, low: float, high: float, share: float = BOUND_SHARE) -> str | None:
    """``"lower"`` or ``"upper"`` where ``value`` lies within ``share`` of the range
    (``high - low``) of that bound, else None: a chosen design there may be limited by the
    bound, not by the physics.

    >>> at_bound(1.0, 1.0, 3.0), at_bound(2.99, 1.0, 3.0), at_bound(2.0, 1.0, 3.0)
    ('lower', 'upper', None)
    """
    margin = share * (high - low)
    if value <= low + margin:
        return "lower"
    if value >= high - margin:
        return "upper"
    return None


def bound_advice(key: str, side: str | None) -> str:
    """What to do about a value at a bound, one line ("" inside the range)."""
    if side is None:
        return ""
    way = "lower its lower" if side == "lower" else "raise its upper"
    return f"{key} is at its {side} bound: the optimum may lie beyond; {way} bound to see"


def given(config: LaunchConfig, key: str) -> Any:
    """The value of the config ``key`` (``"cylinder.pressure"``) as the user gave it, units and
    gauge suffix as typed (``"8 barg"``; :attr:`LaunchConfig.given`), None where not given."""
    table, _, name = key.partition(".")
    section = config.given.get(table)
    return section.get(name) if isinstance(section, dict) else None
