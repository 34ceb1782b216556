"""Calibration: the model's unknown coefficients fitted to measured series, then tested on others.

The series come from an experiment file (:mod:`.series`). :func:`calibrate` fits the chosen
config keys by bounded least squares (:mod:`.fitting`) on the training series, each residual
weighted by the scatter of its shots; the batch solver evaluates the series. The 95 % intervals
and the correlation come from a bootstrap over shots (:mod:`.bootstrap`). A key the residuals
do not depend on, or two keys the data cannot tell apart, is reported as not identifiable.
Every series is then predicted, trained on or not: the error on the series left out is the
honest test.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pneulaunch.config import LaunchConfig, apply_overrides, parse_config
from pneulaunch.keys import resolve_bounds
from pneulaunch.errors import ConfigError
from pneulaunch.experiment.bootstrap import bootstrap as run_bootstrap
from pneulaunch.experiment.bootstrap import spread
from pneulaunch.experiment.fitting import NO_EXIT_SCALE, RELATIVE_FLOOR, Fit, Model, targets_of
from pneulaunch.experiment.series import Series, config_of, measured_time, read_experiment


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
    problem = Fit(Model(config, series, names), which, lower, upper)
    start = np.array(
        [_value_of(config, key, lo, hi) for key, lo, hi in zip(names, lower, upper, strict=True)]
    )
    best = problem.solve([targets_of(series[i], series[i].velocities, None) for i in which], start)
    x_best = problem.values(best.x)
    warnings = _identifiability(names, best.jac / problem.scale, best.x)
    samples = run_bootstrap(problem, series, x_best, bootstrap, seed, progress)
    intervals, correlation, alike = spread(names, samples)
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


def _predictions(model: Model, series: list[Series], x: np.ndarray, train: set[str]) -> list[dict[str, Any]]:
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
                "measured_exit_time_s": measured_time(s),
                "predicted_exit_time_s": float(time) if out else None,
            }
        )
    return report


__all__ = [
    "NO_EXIT_SCALE",
    "RELATIVE_FLOOR",
    "Calibration",
    "Series",
    "calibrate",
    "config_of",
    "read_experiment",
]
