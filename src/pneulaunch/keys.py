"""Numeric config keys: their SI units and bounds given on them (``[optimize.variables]``,
``--fit``, ``--vary``), validated as the key's own values."""

from __future__ import annotations

from typing import Any

from pneulaunch.config import LaunchConfig, parse_config
from pneulaunch.errors import ConfigError
from pneulaunch.overrides import apply_overrides


def unit_of(key: str) -> str:
    """The SI unit of a numeric config key such as ``"cylinder.pressure"`` ("Pa"); "-" if none."""
    table, _, name = key.partition(".")
    section = LaunchConfig.model_fields.get(table)
    model = getattr(section, "annotation", None)
    field = getattr(model, "model_fields", {}).get(name)
    if field is None:
        raise ConfigError(f"{key}: not a config key")
    for item in field.metadata:
        unit = getattr(getattr(item, "func", None), "si_unit", None)
        if unit is not None:
            return unit or "-"
    return "-"


def resolve_bounds(config: LaunchConfig, key: str, pair: Any, where: str) -> tuple[float, float]:
    """The (lower, upper) SI bounds of a numeric config ``key`` from ``pair`` (units allowed),
    each validated as the key's value on top of ``config``; errors name ``where`` (e.g.
    ``optimize.variables.valve.area`` or ``--fit valve.area``)."""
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
