"""Calibration: the model's unknown coefficients fitted to measured series, then tested on others.

An experiment file (TOML) lists series of shots. Each has a ``name``, ``set`` (config
overrides for that series, e.g. ``{ "cylinder.pressure" = "50 psig" }``) and its data:
``exit_velocity = [...]`` (m/s, one per shot), and/or ``history = "shot.csv"`` (a time series
file, :func:`pneulaunch.experiment.measurement.read_time_series`), or ``exited = false`` for a
series where the projectile did not leave the tube.

:func:`calibrate` fits the chosen config keys by bounded least squares (scipy
``least_squares``) on the training series, each residual weighted by the scatter of its shots;
the batch solver evaluates the series. The 95 % intervals and the correlation come from a
bootstrap over shots: the shots of each series are resampled (a series' shots are repeated
trials, so they are what may be resampled; the samples of one time series are not), a record's
exit figures are redrawn within their uncertainty, and the fit is repeated. A key the residuals
do not depend on, or two keys the data cannot tell apart, is reported as not identifiable.
Every series is then predicted, trained on or not: the error on the series left out is the
honest test.
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pneulaunch.config import LaunchConfig, apply_overrides, parse_config
from pneulaunch.errors import ConfigError
from pneulaunch.experiment.measurement import Measurement, read_time_series
from pneulaunch.keys import resolve_bounds

SERIES_KEYS = {"name", "set", "exit_velocity", "exit_time", "history", "exited"}
RELATIVE_FLOOR = 0.01  # the smallest scatter assumed for a shot: 1 % of its velocity
NO_EXIT_SCALE = 0.1  # [m/s]: a series that did not exit penalises a model exit by v / this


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


@dataclass
class Calibration:
    """The outcome of :func:`calibrate` (SI)."""

    names: list[str]
    fitted: dict[str, float]
    interval_95: dict[str, list[float]]
    correlation: list[list[float]]
    series: list[dict[str, Any]]
    cost: float
    warnings: list[str] = field(default_factory=list)
    residuals: list[float] = field(default_factory=list)  # weighted, at the fit, training series
    bootstrap: int = 0
    config: LaunchConfig | None = None  # the calibrated config

    def to_dict(self) -> dict[str, Any]:
        """The contract of ``calibrate --json``."""
        from pneulaunch.summary import json_safe

        return json_safe(
            {
                "fitted": self.fitted,
                "interval_95": self.interval_95,
                "correlation": self.correlation,
                "series": self.series,
                "cost": self.cost,
                "residuals": self.residuals,
                "bootstrap": self.bootstrap,
                "warnings": self.warnings,
            }
        )

    def save(self, directory: str | Path, units: str = "si") -> dict[str, Path]:
        """``calibration.json``, ``calibrated_config.toml`` and ``calibration.png``."""
        from pneulaunch.output import write_text, writing
        from pneulaunch.plotting import plot_calibration, save_figure

        with writing(directory) as out:
            paths = {
                "summary": write_text(out / "calibration.json", json.dumps(self.to_dict(), indent=2) + "\n")
            }
            if self.config is not None:
                paths["config"] = write_text(out / "calibrated_config.toml", self.config.to_toml())
            paths["plot"] = save_figure(plot_calibration(self.series, units=units), out / "calibration.png")
        return paths


class _Model:
    """Exit figures of every series for a vector of the fitted keys, by the batch solver."""

    FIGURES = ("exit_velocity_m_s", "exit_time_s")

    def __init__(self, config: LaunchConfig, series: list[Series], names: list[str]) -> None:
        from pneulaunch.designs import DesignSpace

        self.names = names
        self.configs = [config_of(config, s.overrides, f"series {s.name!r}") for s in series]
        self.spaces = [DesignSpace(c, names) for c in self.configs]  # each series' parameters, once

    def exits(self, x: np.ndarray, which: list[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(exited, exit velocity [m/s], exit time [s]) of the series ``which`` at ``x``."""
        exited, velocity, time = [], [], []
        designs = {name: [float(value)] for name, value in zip(self.names, x, strict=True)}
        for i in which:
            batch = self.spaces[i].simulate(designs, check_ranges=False, figures=self.FIGURES)
            exited.append(bool(batch.exited[0]))
            velocity.append(float(batch.exit_velocity_m_s[0]))
            time.append(float(batch.exit_time_s[0]))
        return np.array(exited), np.array(velocity), np.array(time)


def _resample(rng: np.random.Generator, shots: np.ndarray | None) -> np.ndarray | None:
    """A bootstrap replicate of a series' shots: drawn with replacement; a single shot, whose
    scatter is unknown, is redrawn within the assumed :data:`RELATIVE_FLOOR` instead."""
    if shots is None:
        return None
    if shots.size == 1:
        return shots * (1.0 + rng.normal(0.0, RELATIVE_FLOOR, 1))
    return rng.choice(shots, shots.size)


def _targets(
    series: Series,
    velocities: np.ndarray | None,
    history: tuple[float, float] | None,
    times: np.ndarray | None = None,
) -> dict[str, Any]:
    """What a series' residuals compare with: mean exit velocity and its scale, exit time."""
    if not series.exited:
        return {"kind": "no_exit"}
    if velocities is not None:
        target: dict[str, Any] = {"kind": "velocity", **_mean_and_scale("v", velocities)}
        times = times if times is not None else series.times
        if times is not None:
            target |= _mean_and_scale("t", times)
        return target
    s = series.history.summary if series.history is not None else {}
    if not s.get("exited"):
        return {"kind": "no_exit"}
    v, t = history if history is not None else (s["exit_velocity_m_s"], s["exit_time_s"])
    v_scale = max(s.get("exit_velocity_std_m_s") or 0.0, RELATIVE_FLOOR * v)
    t_scale = max(s.get("exit_time_std_s") or 0.0, RELATIVE_FLOOR * t)
    return {"kind": "history", "v": v, "v_scale": v_scale, "t": t, "t_scale": t_scale}


def _mean_and_scale(what: str, shots: np.ndarray) -> dict[str, float]:
    """The mean of a series' shots and the scale of its residual: the standard error of the
    mean, from the shot scatter, at least :data:`RELATIVE_FLOOR` of the mean per shot."""
    mean = float(shots.mean())
    scatter = float(shots.std(ddof=1)) if shots.size > 1 else 0.0
    return {what: mean, f"{what}_scale": max(scatter, RELATIVE_FLOOR * mean) / math.sqrt(shots.size)}


def _residuals(targets: list[dict[str, Any]], exited: np.ndarray, v: np.ndarray, t: np.ndarray) -> np.ndarray:
    out = []
    for target, out_, vel, time in zip(targets, exited, v, t, strict=True):
        if target["kind"] == "no_exit":
            out.append(vel / NO_EXIT_SCALE if out_ else 0.0)
            continue
        model_v = vel if out_ else 0.0
        out.append((model_v - target["v"]) / target["v_scale"])
        if "t" in target:
            model_t = time if out_ else 2.0 * target["t"]
            out.append((model_t - target["t"]) / target["t_scale"])
    return np.asarray(out, dtype=float)


def calibrate(
    config: LaunchConfig,
    series: list[Series],
    fit: dict[str, Any],
    *,
    train: list[str] | None = None,
    bootstrap: int = 40,
    seed: int = 0,
    progress: Any = None,
) -> Calibration:
    """Fit the config keys of ``fit`` (key -> [lower, upper], units allowed) to the ``train``
    series (default: all), predict every series, and give 95 % intervals by a bootstrap of
    ``bootstrap`` refits over shots. ``progress(done, total)`` is called per refit."""
    names, lower, upper = _bounds(config, fit)
    train = _training_names(series, train)
    which = [i for i, s in enumerate(series) if s.name in train]
    problem = _Fit(_Model(config, series, names), which, lower, upper)
    start = np.array(
        [_value_of(config, key, lo, hi) for key, lo, hi in zip(names, lower, upper, strict=True)]
    )
    best = problem.solve([_targets(series[i], series[i].velocities, None) for i in which], start)
    x_best = problem.values(best.x)
    warnings = _identifiability(names, best.jac / problem.scale, best.x)
    samples = _bootstrap(problem, series, x_best, bootstrap, seed, progress)
    intervals, correlation, alike = _spread(names, samples)
    fitted = {name: float(v) for name, v in zip(names, x_best, strict=True)}
    calibrated = parse_config(apply_overrides(config.to_dict(), [f"{k}={v!r}" for k, v in fitted.items()]))
    report = _predictions(problem.model, series, x_best, set(train))
    return Calibration(
        names=names,
        fitted=fitted,
        interval_95=intervals,
        correlation=correlation,
        series=report,
        cost=float(2.0 * best.cost),
        warnings=warnings + alike,
        residuals=[float(r) for r in best.fun],
        bootstrap=bootstrap,
        config=calibrated,
    )


def _bounds(config: LaunchConfig, fit: dict[str, Any]) -> tuple[list[str], np.ndarray, np.ndarray]:
    """The fitted keys and their lower and upper bounds in SI units."""
    if not fit:
        raise ConfigError("--fit: give at least one KEY=[LO, HI]")
    names = list(fit)
    bounds = [resolve_bounds(config, key, fit[key], f"--fit {key}") for key in names]
    return names, np.array([b[0] for b in bounds]), np.array([b[1] for b in bounds])


def _training_names(series: list[Series], train: list[str] | None) -> list[str]:
    """The names of the training series (default: all); an unknown name is refused."""
    known = [s.name for s in series]
    train = list(train) if train else known
    missing = [n for n in train if n not in known]
    if missing:
        raise ConfigError(f"--train: no series {missing[0]!r} (series: {', '.join(known)})")
    return train


class _Fit:
    """The least-squares problem of a calibration: the fitted keys scaled to [0, 1] between
    their bounds, the weighted residuals of the training series ``which``."""

    def __init__(self, model: _Model, which: list[int], lower: np.ndarray, upper: np.ndarray) -> None:
        self.model, self.which, self.lower = model, which, lower
        self.scale = upper - lower

    def values(self, z: np.ndarray) -> np.ndarray:
        """The keys' values at the scaled point ``z``."""
        return self.lower + z * self.scale

    def solve(self, targets: list[dict[str, Any]], x0: np.ndarray) -> Any:
        """scipy's ``least_squares`` result for ``targets`` (one per training series) from the
        keys' values ``x0``; its ``x`` is scaled (:meth:`values`)."""
        from scipy.optimize import least_squares

        def residuals(z: np.ndarray) -> np.ndarray:
            exited, v, t = self.model.exits(self.values(z), self.which)
            return _residuals(targets, exited, v, t)

        return least_squares(
            residuals,
            (x0 - self.lower) / self.scale,
            bounds=(0.0, 1.0),
            diff_step=1e-4,
            xtol=1e-10,
            ftol=1e-10,
            max_nfev=200,
        )


def _bootstrap(
    problem: _Fit, series: list[Series], x_best: np.ndarray, count: int, seed: int, progress: Any
) -> np.ndarray:
    """The keys' values of ``count`` refits (one a row), each to resampled training series
    (:func:`_resampled_targets`), started from the best fit ``x_best``."""
    rng = np.random.default_rng(seed)
    samples = []
    for b in range(count):
        resampled = [_resampled_targets(rng, series[i]) for i in problem.which]
        samples.append(problem.values(problem.solve(resampled, x_best).x))
        if progress is not None:
            progress(b + 1, count)
    return np.asarray(samples) if samples else np.empty((0, x_best.size))


def _resampled_targets(rng: np.random.Generator, s: Series) -> dict[str, Any]:
    """The targets of one bootstrap replicate of a series: its shots resampled, a record's exit
    figures redrawn within their uncertainty."""
    velocities = _resample(rng, s.velocities)
    times = _resample(rng, s.times)
    history = None
    if s.history is not None and s.history.exited:
        h = s.history.summary
        history = (
            h["exit_velocity_m_s"] + rng.normal(0.0, h.get("exit_velocity_std_m_s") or 0.0),
            h["exit_time_s"] + rng.normal(0.0, h.get("exit_time_std_s") or 0.0),
        )
    return _targets(s, velocities, history, times)


def _spread(
    names: list[str], samples: np.ndarray
) -> tuple[dict[str, list[float]], list[list[float]], list[str]]:
    """The 95 % intervals and the correlation matrix of the bootstrap ``samples`` (NaN off the
    diagonal with fewer than two refits), and a warning for each pair of keys whose
    correlation is above 0.95 in size."""
    intervals: dict[str, list[float]] = {}
    correlation = [[1.0 if i == j else math.nan for j in range(len(names))] for i in range(len(names))]
    warnings = []
    if len(samples) > 1:
        for j, name in enumerate(names):
            intervals[name] = [float(v) for v in np.percentile(samples[:, j], [2.5, 97.5])]
        if len(names) > 1:
            with np.errstate(invalid="ignore", divide="ignore"):
                correlation = np.corrcoef(samples.T).tolist()
            for i in range(len(names)):
                for j in range(i + 1, len(names)):
                    r = correlation[i][j]
                    if math.isfinite(r) and abs(r) > 0.95:
                        warnings.append(
                            f"{names[i]} and {names[j]} are not separately identifiable from these series "
                            f"(bootstrap correlation {r:+.2f}): fit one of them, or add series that tell "
                            "them apart"
                        )
    return intervals, correlation, warnings


def _measured_time(series: Series) -> float | None:
    """The mean measured exit time of a series [s], if it has one."""
    if series.times is not None:
        return float(series.times.mean())
    if series.history is not None and series.history.exited:
        return series.history.summary["exit_time_s"]
    return None


def _value_of(config: LaunchConfig, key: str, low: float, high: float) -> float:
    """The config's value of ``key`` as the starting point, inside the bounds."""
    table, _, name = key.partition(".")
    value = getattr(getattr(config, table), name, None)
    if not isinstance(value, float | int) or isinstance(value, bool):
        value = 0.5 * (low + high)
    return float(min(max(value, low), high))


def _identifiability(names: list[str], jacobian: np.ndarray, z: np.ndarray) -> list[str]:
    """Keys the residuals do not change with (a Jacobian column of about nothing)."""
    found = []
    norms = np.linalg.norm(jacobian, axis=0) if jacobian.size else np.zeros(len(names))
    for name, norm in zip(names, norms * 1.0, strict=True):
        if not norm > 1e-6:
            found.append(f"{name} is not identifiable from these series: the residuals do not change with it")
    return found


def _predictions(model: _Model, series: list[Series], x: np.ndarray, train: set[str]) -> list[dict[str, Any]]:
    exited, v, t = model.exits(x, list(range(len(series))))
    report = []
    for s, out, vel, time in zip(series, exited, v, t, strict=True):
        mean, std = s.measured()
        predicted = float(vel) if out else None
        error = predicted - mean if predicted is not None and mean is not None else None
        report.append(
            {
                "name": s.name,
                "train": s.name in train,
                "shots": s.shots,
                "measured_mean_m_s": mean,
                "measured_std_m_s": std,
                "predicted_m_s": predicted,
                "error": error,
                "exited": s.exited if s.history is None else s.history.exited,
                "predicted_exited": bool(out),
                "measured_exit_time_s": _measured_time(s),
                "predicted_exit_time_s": float(time) if out else None,
            }
        )
    return report


__all__ = ["Calibration", "Series", "calibrate", "read_experiment"]
