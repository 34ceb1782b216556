"""The bootstrap over shots: the intervals of calibrations before issue 25, kept on request
(``bootstrap=N``) beside the profile-likelihood intervals of :mod:`.intervals`.

The shots of each series are resampled (a series' shots are repeated trials, so they are what
may be resampled; the samples of one time series are not), a record's exit figures are redrawn
within their uncertainty, and the fit is repeated.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pneulaunch.experiment.fitting import RELATIVE_FLOOR, Fit, targets_of
from pneulaunch.experiment.series import Series

ENOUGH_SHOTS = 10  # fewer shots in a series, and its bootstrap's 95 % interval runs narrow


def _resample(rng: np.random.Generator, shots: np.ndarray | None) -> np.ndarray | None:
    """A bootstrap replicate of a series' shots: drawn with replacement; a single shot, whose
    scatter is unknown, is redrawn within the assumed :data:`RELATIVE_FLOOR` instead."""
    if shots is None:
        return None
    if shots.size == 1:
        return shots * (1.0 + rng.normal(0.0, RELATIVE_FLOOR, 1))
    return rng.choice(shots, shots.size)


def bootstrap(
    problem: Fit, series: list[Series], x_best: np.ndarray, count: int, seed: int, progress: Any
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
    return targets_of(s, velocities, history, times)


def percentiles(names: list[str], samples: np.ndarray) -> dict[str, list[float]]:
    """The 2.5 and 97.5 percentiles of each key over the bootstrap ``samples`` (none with
    fewer than two refits)."""
    if len(samples) < 2:
        return {}
    return {
        name: [float(v) for v in np.percentile(samples[:, j], [2.5, 97.5])] for j, name in enumerate(names)
    }


def too_few_shots(series: list[Series]) -> str | None:
    """A warning when a training series has fewer than :data:`ENOUGH_SHOTS` shots to
    resample, or None."""
    few = [s for s in series if s.velocities is not None and s.velocities.size < ENOUGH_SHOTS]
    if not few:
        return None
    least = min(few, key=lambda s: s.shots)
    return (
        f"bootstrap_interval_95: a bootstrap over {least.shots} shot(s) of series {least.name!r} cannot "
        f"support a 95 % interval (fewer than {ENOUGH_SHOTS} shots run narrow: docs/experiment.md); "
        "read interval_95, the profile likelihood's"
    )


__all__ = ["ENOUGH_SHOTS", "bootstrap", "percentiles", "too_few_shots"]
