"""Calibration: the model's unknown coefficients fitted to measured series, then tested on others.

The series come from an experiment file (:mod:`.series`). :func:`calibrate` fits the chosen
config keys by bounded least squares (:mod:`.fitting`) on the training series, the shots'
scatter pooled over the series; the batch solver evaluates the series. The 95 % intervals of
the keys come from their profile likelihood with a Student-t threshold, those of every
series' exit from the linear approximation with the same threshold, the shots' scatter and
the keys' uncertainty both (:mod:`.intervals`); the bootstrap over shots of earlier versions
is there on request (:mod:`.bootstrap`). A key the residuals do not depend on, two keys the
data cannot tell apart, and a fitted value at a bound of its range are reported. Every series
is then predicted, trained on or not: the error on the series left out is the honest test.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pneulaunch.config import LaunchConfig, apply_overrides, parse_config
from pneulaunch.errors import ConfigError
from pneulaunch.experiment import intervals as stats
from pneulaunch.experiment.bootstrap import bootstrap as run_bootstrap
from pneulaunch.experiment.bootstrap import percentiles, too_few_shots
from pneulaunch.experiment.fitting import NO_EXIT_SCALE, RELATIVE_FLOOR, Fit, Model, targets_of
from pneulaunch.experiment.series import Series, config_of, measured_time, read_experiment
from pneulaunch.keys import resolve_bounds

CORRELATED = 0.95  # keys correlated more than this in size are not separately identifiable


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
    parameters: dict[str, dict[str, Any]] = field(default_factory=dict)  # per key: value, bounds, at_bound
    intervals: dict[str, Any] = field(default_factory=dict)  # how the intervals were made
    bootstrap_interval_95: dict[str, list[float]] = field(default_factory=dict)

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
                "parameters": self.parameters,
                "intervals": self.intervals,
                "bootstrap_interval_95": self.bootstrap_interval_95,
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
    bootstrap: int = 0,
    seed: int = 0,
    progress: Any = None,
) -> Calibration:
    """Fit the config keys of ``fit`` (key -> [lower, upper], units allowed) to the ``train``
    series (default: all), predict every series, and give 95 % intervals: of the keys by their
    profile likelihood, of each series' exit velocity and time by the linear approximation
    (:mod:`.intervals`). ``bootstrap`` > 0 adds the percentile intervals of that many refits
    over shots (``bootstrap_interval_95``, ``seed`` their random seed). ``progress(done,
    total)`` is called per key profiled and per refit."""
    names, lower, upper = _bounds(config, fit)
    train = _training_names(series, train)
    which = [i for i, s in enumerate(series) if s.name in train]
    problem = Fit(Model(config, series, names), which, lower, upper)
    start = np.array(
        [_value_of(config, key, lo, hi) for key, lo, hi in zip(names, lower, upper, strict=True)]
    )
    aims = [targets_of(series[i], series[i].velocities, None) for i in which]
    best = problem.solve(aims, start)
    x_best, lack_of_fit = problem.values(best.x), float(2.0 * best.cost)
    scatter = stats.scatter_of(aims, len(names), lack_of_fit)
    line = stats.linearise(problem, aims, best.x, len(series))
    total, done = len(names) + bootstrap, [0]

    def step(count: int = 1) -> None:
        done[0] += count
        if progress is not None:
            progress(done[0], total)

    z_ends = stats.profile_intervals(
        problem, aims, best.x, lack_of_fit, scatter.threshold(), line.covariance, step
    )
    ends = problem.values(z_ends.T).T
    intervals = {name: [float(lo), float(hi)] for name, (lo, hi) in zip(names, ends, strict=True)}
    correlation = stats.correlation_of(line.covariance)
    parameters = _parameters(names, x_best, lower, upper, intervals)
    warnings = _identifiability(names, best.jac / problem.scale, best.x) + _alike(names, correlation)
    warnings += _bound_warnings(parameters) + _scatter_warnings(scatter, [series[i] for i in which])
    samples = run_bootstrap(problem, series, x_best, bootstrap, seed, lambda b, _: step())
    if bootstrap and (few := too_few_shots([series[i] for i in which])):
        warnings.append(few)
    fitted = {name: float(v) for name, v in zip(names, x_best, strict=True)}
    calibrated = parse_config(apply_overrides(config.to_dict(), [f"{k}={v!r}" for k, v in fitted.items()]))
    return Calibration(
        names=names,
        fitted=fitted,
        interval_95=intervals,
        correlation=correlation,
        series=_predictions(series, line, scatter.threshold(), set(train)),
        cost=lack_of_fit,
        warnings=warnings,
        residuals=[float(r) for r in best.fun],
        bootstrap=bootstrap,
        config=calibrated,
        parameters=parameters,
        intervals=scatter.to_dict(),
        bootstrap_interval_95=percentiles(names, samples),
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


def _parameters(
    names: list[str], x: np.ndarray, lower: np.ndarray, upper: np.ndarray, intervals: dict[str, list[float]]
) -> dict[str, dict[str, Any]]:
    """Per fitted key: its ``value``, ``interval_95``, ``bounds`` (the --fit range), ``unit``
    (SI) and ``at_bound`` (``"lower"``, ``"upper"`` or None: within 1 % of the range of it)."""
    from pneulaunch.keys import unit_of

    return {
        name: {
            "value": float(value),
            "interval_95": intervals[name],
            "bounds": [float(lo), float(hi)],
            "unit": unit_of(name),
            "at_bound": stats.at_bound(float(value), float(lo), float(hi)),
        }
        for name, value, lo, hi in zip(names, x, lower, upper, strict=True)
    }


def _bound_warnings(parameters: dict[str, dict[str, Any]]) -> list[str]:
    """One line per key fitted at a bound of its range, saying which way to widen it; one per
    interval cut by a bound (the data do not bound the key on that side)."""
    found = []
    for name, p in parameters.items():
        lo, hi = p["bounds"]
        unit = f" {p['unit']}" if p["unit"] not in ("", "-", "1") else ""
        side, bound = (p["at_bound"], lo if p["at_bound"] == "lower" else hi)
        if side is not None:
            way = "below" if side == "lower" else "above"
            found.append(
                f"{name} = {p['value']:.4g}{unit} is at the {side} bound of its range [{lo:.4g}, {hi:.4g}]"
                f"{unit}: the data may want a value {way} it; widen the range {way} {bound:.4g}{unit} "
                "if the key can go there (its interval is one-sided)"
            )
        for end, edge, which in ((p["interval_95"][0], lo, "lower"), (p["interval_95"][1], hi, "upper")):
            if end == edge and side != which:
                found.append(
                    f"{name}: its 95 % interval reaches the {which} bound {edge:.4g}{unit}: these series "
                    f"do not bound it on that side"
                )
    return found


def _alike(names: list[str], correlation: list[list[float]]) -> list[str]:
    """A warning for each pair of keys correlated above :data:`CORRELATED` in size."""
    found = []
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            r = correlation[i][j]
            if np.isfinite(r) and abs(r) > CORRELATED:
                found.append(
                    f"{names[i]} and {names[j]} are not separately identifiable from these series "
                    f"(correlation {r:+.2f}): fit one of them, or add series that tell them apart"
                )
    return found


def _scatter_warnings(scatter: stats.Scatter, training: list[Series]) -> list[str]:
    """Where the shots' scatter could not be estimated, and where the series' scatters differ
    more than one pooled share of their means allows (Bartlett's test)."""
    found = []
    if scatter.dof == 0:
        found.append(
            f"the shots' scatter cannot be estimated ({scatter.observations} figures measured, "
            f"{scatter.keys} keys fitted): the intervals assume {100 * RELATIVE_FLOOR:g} % a shot; add shots"
        )
    groups = [s.velocities / s.velocities.mean() for s in training if s.velocities is not None]
    groups += [s.times / s.times.mean() for s in training if s.times is not None]
    p = stats.heterogeneity(groups)
    if p is not None and p < stats.HETEROGENEITY_P:
        found.append(
            f"the series' shot scatters differ (Bartlett's p = {p:.2g}): the intervals pool them as one "
            "share of each mean; compare measured_std_m_s of the series"
        )
    return found


def _identifiability(names: list[str], jacobian: np.ndarray, z: np.ndarray) -> list[str]:
    """Keys the residuals do not change with (a Jacobian column of about nothing)."""
    found = []
    norms = np.linalg.norm(jacobian, axis=0) if jacobian.size else np.zeros(len(names))
    for name, norm in zip(names, norms * 1.0, strict=True):
        if not norm > 1e-6:
            found.append(f"{name} is not identifiable from these series: the residuals do not change with it")
    return found


def _predictions(
    series: list[Series], line: stats.Linearisation, threshold: float, train: set[str]
) -> list[dict[str, Any]]:
    """Each series measured against the model at the fit (``line``), with the 95 % intervals
    of its exit velocity and time (:func:`_predicted_intervals`)."""
    report = []
    for k, s in enumerate(series):
        mean, std = s.measured()
        out = bool(line.exited[k])
        predicted = float(line.velocity[k]) if out else None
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
                "predicted_exited": out,
                "measured_exit_time_s": measured_time(s),
                "predicted_exit_time_s": float(line.time[k]) if out else None,
                **_predicted_intervals(s, k, line, threshold),
            }
        )
    return report


def _predicted_intervals(s: Series, k: int, line: stats.Linearisation, threshold: float) -> dict[str, Any]:
    """The 95 % prediction intervals of series ``k``: of one new shot's exit velocity [m/s] and
    time [s], and of the mean of as many shots as the series has (what its measured mean is
    compared with, ``measured_within_95``); None where the model does not exit."""
    keys = (
        "predicted_interval_95_m_s",
        "predicted_mean_interval_95_m_s",
        "predicted_exit_time_interval_95_s",
    )
    if not line.exited[k]:
        return dict.fromkeys(keys) | {"measured_within_95": None}
    v, t, c = float(line.velocity[k]), float(line.time[k]), line.covariance
    g_v, g_t = line.velocity_gradient[k], line.time_gradient[k]
    unit = RELATIVE_FLOOR * v
    if s.history is not None and s.history.exited:  # a record: its own uncertainty, if larger
        unit = max(unit, s.history.summary.get("exit_velocity_std_m_s") or 0.0)
    one = stats.prediction_interval(v, g_v, c, RELATIVE_FLOOR * v, threshold)
    mean = stats.prediction_interval(v, g_v, c, unit, threshold, max(s.shots, 1))
    measured = s.measured()[0]
    return {
        keys[0]: one,
        keys[1]: mean,
        keys[2]: stats.prediction_interval(t, g_t, c, RELATIVE_FLOOR * t, threshold),
        "measured_within_95": None if measured is None else bool(mean[0] <= measured <= mean[1]),
    }


__all__ = [
    "NO_EXIT_SCALE",
    "RELATIVE_FLOOR",
    "Calibration",
    "Series",
    "calibrate",
    "config_of",
    "read_experiment",
]
