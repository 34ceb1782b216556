"""Series of shots: what an experiment file lists, read into :class:`Series` (SI).

An experiment file (TOML) lists series of shots. Each has a ``name``, ``set`` (config
overrides for that series, e.g. ``{ "cylinder.pressure" = "50 psig" }``) and its data:
``exit_velocity = [...]`` (m/s, one per shot), and/or ``history = "shot.csv"`` (a time series
file, :func:`pneulaunch.experiment.measurement.read_time_series`), or ``exited = false`` for a
series where the projectile did not leave the tube.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pneulaunch.config import LaunchConfig, apply_overrides, parse_config
from pneulaunch.errors import ConfigError
from pneulaunch.experiment.measurement import Measurement, read_time_series

SERIES_KEYS = {"name", "set", "exit_velocity", "exit_time", "history", "exited"}


@dataclass
class Series:
    """One series of shots with its config overrides and its data (SI)."""

    name: str
    overrides: dict[str, Any]
    velocities: np.ndarray | None = None  # exit velocities of its shots [m/s]
    history: Measurement | None = None
    exited: bool = True
    times: np.ndarray | None = None  # exit times of its shots after the valve trigger [s]

    @property
    def shots(self) -> int:
        return len(self.velocities) if self.velocities is not None else int(self.history is not None)

    def measured(self) -> tuple[float | None, float | None]:
        """(mean exit velocity [m/s], its shot-to-shot standard deviation) of the series."""
        if not self.exited:
            return None, None
        if self.velocities is not None:
            v = self.velocities
            return float(v.mean()), (float(v.std(ddof=1)) if v.size > 1 else None)
        if self.history is not None and self.history.exited:
            s = self.history.summary
            return s["exit_velocity_m_s"], s.get("exit_velocity_std_m_s")
        return None, None


def read_experiment(path: str | Path, config: LaunchConfig) -> list[Series]:
    """The series of an experiment file; a history file is read relative to it, its exit found
    at the tube length of the series' config. One-line :class:`ConfigError` for anything wrong."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"--data {path}: no such file") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
        raise ConfigError(f"--data {path}: not valid TOML ({error})") from None
    unknown = set(data) - {"series", "description", "source"}
    if unknown:
        raise ConfigError(
            f"{path}: unknown key {sorted(unknown)[0]!r} (allowed: series, description, source)"
        )
    entries = data.get("series")
    if not isinstance(entries, list) or not entries:
        raise ConfigError(f"{path}: give at least one [[series]]")
    found: list[Series] = []
    for k, entry in enumerate(entries):
        name = str(entry.get("name", f"series {k + 1}"))
        extra = set(entry) - SERIES_KEYS
        if extra:
            raise ConfigError(
                f"{path}: series {name!r}: unknown key {sorted(extra)[0]!r} "
                f"(allowed: {', '.join(sorted(SERIES_KEYS))})"
            )
        overrides = entry.get("set", {})
        if not isinstance(overrides, dict):
            raise ConfigError(f"{path}: series {name!r}: set must be a table of config keys")
        series_config = config_of(config, overrides, f"{path}: series {name!r}")
        exited = bool(entry.get("exited", True))
        where = f"{path}: series {name!r}"
        velocities = _shots(entry, "exit_velocity", "m/s", where)
        times = _shots(entry, "exit_time", "s", where)
        history = None
        if "history" in entry:
            shots = read_time_series(
                path.parent / str(entry["history"]), tube_length=series_config.tube.length
            )
            history = shots[0]
        if exited and velocities is None and history is None:
            raise ConfigError(f"{path}: series {name!r}: give exit_velocity, history, or exited = false")
        found.append(Series(name, overrides, velocities, history, exited, times))
    names = [s.name for s in found]
    if len(set(names)) != len(names):
        raise ConfigError(f"{path}: series names must differ, got {names}")
    return found


def _shots(entry: dict[str, Any], key: str, unit: str, where: str) -> np.ndarray | None:
    """The per-shot values of ``key`` in a series (one number [``unit``] or quantity such as
    ``"229 ft/s"``, or a list of them, each > 0), or None."""
    from pneulaunch.units import UnitError, to_si

    if key not in entry:
        return None
    values = entry[key] if isinstance(entry[key], list) else [entry[key]]
    try:
        shots = np.array([to_si(v, unit) for v in values])
    except UnitError as error:
        raise ConfigError(f"{where}: {key}: {error}") from None
    if shots.size == 0 or not (np.isfinite(shots).all() and (shots > 0).all()):
        raise ConfigError(f"{where}: {key}: give values > 0 {unit}, one per shot")
    return shots


def config_of(config: LaunchConfig, overrides: dict[str, Any], where: str) -> LaunchConfig:
    """``config`` with a series' overrides (config keys to values, units allowed)."""
    assignments = [f"{key}={value!r}" for key, value in overrides.items()]
    try:
        return parse_config(apply_overrides(config.to_dict(), assignments))
    except ConfigError as error:
        raise ConfigError(f"{where}: set: {error}") from None


def measured_time(series: Series) -> float | None:
    """The mean measured exit time of a series [s], if it has one."""
    if series.times is not None:
        return float(series.times.mean())
    if series.history is not None and series.history.exited:
        return series.history.summary["exit_time_s"]
    return None


__all__ = ["Series", "config_of", "measured_time", "read_experiment"]
