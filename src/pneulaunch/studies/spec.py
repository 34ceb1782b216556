"""What a study varies, as a user writes it: ``KEY=LO:HI[:N]`` ranges and ``KEY=normal(mean, sd)``
distributions, units allowed (``cylinder.pressure=1.5 MPa:3 MPa:16``), read into SI and
validated against the config; every error is one line naming the option and the key."""

from __future__ import annotations

import re
from dataclasses import dataclass

from pneulaunch.config import LaunchConfig
from pneulaunch.errors import ConfigError
from pneulaunch.keys import quantity_of, resolve_bounds, unit_of

DISTRIBUTIONS = {"normal": ("mean", "sd"), "uniform": ("lo", "hi"), "triangular": ("lo", "mode", "hi")}


@dataclass(frozen=True)
class Range:
    """A varied key: from ``low`` to ``high`` [SI] in ``count`` values (a sweep's grid)."""

    key: str
    low: float
    high: float
    count: int = 0  # 0: a range without a grid (sensitivity)


@dataclass(frozen=True)
class Distribution:
    """An uncertain key: ``kind`` (normal, uniform, triangular) with its ``parameters`` [SI]."""

    key: str
    kind: str
    parameters: tuple[float, ...]

    def ppf(self, u: object) -> object:
        """The inverse CDF at probabilities ``u`` (scipy.stats), to map uniform samples."""
        from scipy import stats

        if self.kind == "normal":
            mean, sd = self.parameters
            return stats.norm.ppf(u, loc=mean, scale=sd)
        if self.kind == "uniform":
            lo, hi = self.parameters
            return stats.uniform.ppf(u, loc=lo, scale=hi - lo)
        lo, mode, hi = self.parameters
        return stats.triang.ppf(u, (mode - lo) / (hi - lo), loc=lo, scale=hi - lo)

    def label(self) -> str:
        """``normal(2e+06, 5e+04)``: the distribution in SI."""
        return f"{self.kind}({', '.join(f'{v:.4g}' for v in self.parameters)})"


def _split_key(option: str, text: str) -> tuple[str, str]:
    key, sep, rest = text.partition("=")
    key = key.strip()
    if not sep or not key or not rest.strip():
        raise ConfigError(f"{option}: give KEY=VALUE, got {text!r}")
    try:
        unit_of(key)
    except ConfigError as error:
        raise ConfigError(f"{option} {error}") from None
    return key, rest.strip()


def parse_range(option: str, text: str, config: LaunchConfig, grid: bool) -> Range:
    """``KEY=LO:HI:N`` (``grid``, N >= 2 values) or ``KEY=LO:HI`` in SI, both bounds valid values
    of KEY on ``config`` and LO < HI."""
    key, rest = _split_key(option, text)
    parts = [p.strip() for p in rest.split(":")]
    want = "KEY=LO:HI:N" if grid else "KEY=LO:HI"
    if len(parts) != (3 if grid else 2):
        raise ConfigError(
            f"{option}: give {want} (units allowed, e.g. tube.length=0.5 m:2 m:31), got {text!r}"
        )
    count = 0
    if grid:
        try:
            count = int(parts[2])
        except ValueError:
            raise ConfigError(f"{option} {key}: N must be a whole number >= 2, got {parts[2]!r}") from None
        if count < 2:
            raise ConfigError(f"{option} {key}: N must be a whole number >= 2, got {count}")
    try:
        low, high = resolve_bounds(config, key, parts[:2], f"{option} {key}")
    except ConfigError as error:
        raise ConfigError(str(error)) from None
    return Range(key, low, high, count)


def _quantity(
    option: str, key: str, text: str, config: LaunchConfig | None, difference: bool = False
) -> float:
    """A distribution's number as the config reads it (units, gauge pressures); ``difference``
    for a spread (:func:`pneulaunch.keys.quantity_of`)."""
    return quantity_of(key, text.strip(), f"{option} {key}", config, difference=difference)


def _check_numeric(option: str, key: str, value: float, config: LaunchConfig) -> None:
    """``key`` is a numeric key of ``config`` and takes ``value`` (a distribution's centre)."""
    from pneulaunch.config import apply_overrides, parse_config

    data = config.to_dict()
    data.pop("optimize", None)
    try:
        resolved = parse_config(apply_overrides(data, [f"{key}={value!r}"]))
    except ConfigError as error:
        raise ConfigError(f"{option} {key}: {error}") from None
    table, _, name = key.partition(".")
    held = getattr(getattr(resolved, table), name)
    if isinstance(held, bool) or not isinstance(held, int | float):
        raise ConfigError(f"{option} {key}: not a numeric config key")


def parse_distribution(option: str, text: str, config: LaunchConfig | None = None) -> Distribution:
    """``KEY=normal(mean,sd)``, ``KEY=uniform(lo,hi)`` or ``KEY=triangular(lo,mode,hi)``, units
    allowed in each number (a spread in the key's unit: "0.05 MPa"). Given ``config``, KEY must
    be one of its numeric keys and take the distribution's centre (mean, mode, midpoint)."""
    key, rest = _split_key(option, text)
    match = re.fullmatch(r"([a-z]+)\s*\((.*)\)", rest)
    if match is None or match.group(1) not in DISTRIBUTIONS:
        raise ConfigError(
            f"{option} {key}: give normal(mean,sd), uniform(lo,hi) or triangular(lo,mode,hi), got {rest!r}"
        )
    kind, names = match.group(1), DISTRIBUTIONS[match.group(1)]
    values = [v for v in match.group(2).split(",")]
    if len(values) != len(names):
        raise ConfigError(
            f"{option} {key}: {kind} takes {len(names)} numbers ({', '.join(names)}), got {rest!r}"
        )
    params = tuple(
        _quantity(option, key, v, config, difference=kind == "normal" and i == 1)
        for i, v in enumerate(values)
    )
    if kind == "normal" and not params[1] > 0:
        raise ConfigError(f"{option} {key}: the standard deviation must be > 0, got {values[1].strip()!r}")
    if kind == "uniform" and not params[1] > params[0]:
        raise ConfigError(f"{option} {key}: hi must exceed lo, got {rest!r}")
    if kind == "triangular" and not (params[0] <= params[1] <= params[2] and params[2] > params[0]):
        raise ConfigError(f"{option} {key}: need lo <= mode <= hi and lo < hi, got {rest!r}")
    if config is not None:
        centre = {"normal": params[0], "uniform": 0.5 * (params[0] + params[1])}.get(kind, params[1])
        _check_numeric(option, key, centre, config)
    return Distribution(key, kind, params)


def unique(option: str, keys: list[str]) -> None:
    """A key given twice is an error."""
    seen = set()
    for key in keys:
        if key in seen:
            raise ConfigError(f"{option}: {key} is given twice")
        seen.add(key)


__all__ = ["DISTRIBUTIONS", "Distribution", "Range", "parse_distribution", "parse_range", "unique"]
