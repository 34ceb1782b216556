"""The 95 % intervals of a calibration: of each fitted key by its profile likelihood, of each
series' exit by the linear approximation, both with a Student-t threshold for few shots.

**The scatter** (:class:`Scatter`). Every shot scatters about the model by one share ``s`` of
its figure, pooled over the training series (:mod:`.fitting`). Its estimate is the residual
mean square of the fit, s^2 = S(theta_hat) / (N - p), with N the shots (velocity and time
shots, a record's figures) and p the fitted keys: the within-series scatter and the series'
lack of fit both count, as in any regression (Seber & Wild 1989, *Nonlinear Regression*,
ch. 2 and 5).

**The threshold** (:meth:`Scatter.threshold`). A key's value is inside its interval where its
profile sum of squares exceeds the least by no more than s^2 F(1, N - p; 0.95) = s^2 t^2:
the profile-t interval of Bates & Watts (1988), *Nonlinear Regression Analysis and Its
Applications*, sec. 6.1, exact for a model linear in its keys. For three shots of one series
t(2; 0.975) = 4.30, not the 1.96 of a known scatter: the width that a bootstrap over three
shots misses. The threshold is never below that of the assumed :data:`RELATIVE_FLOOR` scatter
known exactly, chi^2(1; 0.95) = 3.84, so that an interval is at least as wide as 1 % a shot
makes it, nor is a scatter assumed without saying so where N = p leaves none to estimate.

**The profile** (:func:`profile_intervals`). Each key is held at trial values, the others
refitted, until the threshold is crossed (Venzon & Moolgavkar 1988, *Appl. Statist.* 37:87);
the crossing is found by Brent's method. An interval that reaches the key's bound before the
threshold is cut there: the data do not bound it on that side.

**The predictions** (:func:`prediction_interval`). A series' exit figure f(theta_hat) +-
sqrt(threshold (g' C g + u^2 / n)), g its gradient in the keys, C = (J'J)^-1 of the training
residuals, u the scatter unit of one shot (1 % of the figure) and n the shots predicted: the
parameters' uncertainty and the shots' scatter together (Bates & Watts 1988, sec. 2.3;
Seber & Wild 1989, ch. 5). For one new shot n = 1; for the mean of a series' shots n is
their count.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from pneulaunch.experiment.fitting import RELATIVE_FLOOR, Fit, residuals

LEVEL = 0.95  # the level of every interval
AT_BOUND = 0.01  # a fitted value within this share of its range from a bound is at the bound
DIFFERENCE_STEP = 1e-3  # the step of the central differences, as a share of a key's range
HETEROGENEITY_P = 0.01  # Bartlett's p below which the series' scatters are called different
MAX_STEPS = 12  # outward steps of a profile before it gives up on finding its threshold


@dataclass
class Scatter:
    """The pooled shot-to-shot scatter of the training series and the threshold it sets.

    ``observations``: N, the shots (velocity and time) and record figures; ``keys``: p;
    ``sum_of_squares``: S(theta_hat), every shot's residual in units of 1 % of its figure
    (the fit's weighted residuals and the shots' scatter about their series' means) [-].
    """

    observations: int
    keys: int
    sum_of_squares: float

    @property
    def dof(self) -> int:
        """The degrees of freedom N - p of the scatter's estimate (0: none)."""
        return max(self.observations - self.keys, 0)

    @property
    def relative(self) -> float | None:
        """The estimated scatter of one shot as a share of its figure [-], or None (dof 0)."""
        if self.dof == 0:
            return None
        return RELATIVE_FLOOR * math.sqrt(self.sum_of_squares / self.dof)

    @property
    def assumed(self) -> bool:
        """Whether the threshold is the assumed 1 % scatter's rather than the estimate's."""
        return self.threshold() == chi2_threshold()

    def threshold(self, level: float = LEVEL) -> float:
        """The rise of the profile sum of squares at the ends of a ``level`` interval [-]:
        s^2 F(1, N - p; level) (Bates & Watts 1988, sec. 6.1), at least chi^2(1; level)."""
        from scipy.stats import f

        if self.dof == 0:
            return chi2_threshold(level)
        s2 = self.sum_of_squares / self.dof
        return max(s2 * float(f.ppf(level, 1, self.dof)), chi2_threshold(level))

    def to_dict(self) -> dict[str, Any]:
        """The ``intervals`` entry of ``calibrate --json``."""
        return {
            "method": "profile likelihood, Student-t threshold",
            "level": LEVEL,
            "observations": self.observations,
            "degrees_of_freedom": self.dof,
            "shot_scatter_relative": self.relative,
            "scatter": "assumed 1 % per shot" if self.assumed else "estimated from the shots",
            "threshold": self.threshold(),
        }


def chi2_threshold(level: float = LEVEL) -> float:
    """chi^2(1; level): the threshold of a scatter known to be 1 % a shot [-]."""
    from scipy.stats import chi2

    return float(chi2.ppf(level, 1))


def scatter_of(targets: list[dict[str, Any]], keys: int, lack_of_fit: float) -> Scatter:
    """The pooled scatter of the training series with these ``targets``, fitted by ``keys``
    keys to the weighted sum of squares ``lack_of_fit`` of their means [-]."""
    shots = sum(int(t.get(f"{w}_shots", 0)) for t in targets for w in ("v", "t") if w in t)
    within = sum(float(t.get(f"{w}_within", 0.0)) for t in targets for w in ("v", "t") if w in t)
    return Scatter(shots, keys, lack_of_fit + within)


@dataclass
class Linearisation:
    """The model about the best fit (scaled keys ``z``, :class:`~.fitting.Fit`): every series'
    exits there and their gradients in ``z`` (velocity [m/s], time [s]), and C = (J'J)^-1 of
    the training residuals (pseudo-inverse: a key they do not see has zeros)."""

    exited: np.ndarray
    velocity: np.ndarray
    time: np.ndarray
    velocity_gradient: np.ndarray  # (series, keys) [m/s]
    time_gradient: np.ndarray  # (series, keys) [s]
    covariance: np.ndarray  # (keys, keys) [-]


def linearise(problem: Fit, targets: list[dict[str, Any]], z: np.ndarray, count: int) -> Linearisation:
    """:class:`Linearisation` of ``count`` series at the scaled point ``z``, by central
    differences of :data:`DIFFERENCE_STEP` (one-sided at a bound), in one batch per series."""
    p = z.size
    steps = np.eye(p) * DIFFERENCE_STEP
    upper = np.clip(z + steps, 0.0, 1.0)
    lower = np.clip(z - steps, 0.0, 1.0)
    points = np.vstack([z[None, :], upper, lower])
    exited, v, t = problem.model.exits_at(problem.values(points), list(range(count)))
    width = (upper - lower).diagonal()[:, None]
    gradient_v = ((v[1 : p + 1] - v[p + 1 :]) / width).T
    gradient_t = ((t[1 : p + 1] - t[p + 1 :]) / width).T
    rows = [residuals(targets, exited[k, problem.which], v[k, problem.which], t[k, problem.which])
            for k in range(2 * p + 1)]  # fmt: skip
    jacobian = ((np.array(rows[1 : p + 1]) - np.array(rows[p + 1 :])) / width).T
    covariance = np.linalg.pinv(jacobian.T @ jacobian) if jacobian.size else np.zeros((p, p))
    return Linearisation(exited[0], v[0], t[0], gradient_v, gradient_t, covariance)


def correlation_of(covariance: np.ndarray) -> list[list[float]]:
    """The correlation matrix of the keys from their covariance (NaN for a key it has none)."""
    sd = np.sqrt(np.clip(covariance.diagonal(), 0.0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        r = covariance / np.outer(sd, sd)
    r = np.where(np.outer(sd, sd) > 0, r, math.nan)
    np.fill_diagonal(r, 1.0)
    return [[float(v) for v in row] for row in np.clip(r, -1.0, 1.0)]


def profile_intervals(
    problem: Fit,
    targets: list[dict[str, Any]],
    best: np.ndarray,
    least: float,
    threshold: float,
    covariance: np.ndarray,
    progress: Callable[[], None] | None = None,
) -> np.ndarray:
    """The scaled (low, high) of each key's profile interval (one a row): where its profile sum
    of squares rises ``threshold`` above the ``least`` of the fit at the scaled point ``best``,
    searched from the linear approximation's half-width (``covariance``: C of the
    :class:`Linearisation`)."""
    ends = np.empty((best.size, 2))
    for k in range(best.size):
        found: dict[float, tuple[float, np.ndarray]] = {float(best[k]): (least, best)}

        def rise(z_k: float, k: int = k, found: dict[float, tuple[float, np.ndarray]] = found) -> float:
            if z_k not in found:  # refitted from the nearest point profiled
                start = found[min(found, key=lambda a: abs(a - z_k))][1]
                found[z_k] = problem.profile(targets, k, z_k, start)
            return found[z_k][0] - least

        step = math.sqrt(threshold * covariance[k, k]) if covariance[k, k] > 0 else 0.05
        step = min(max(step, 1e-4), 0.5)
        ends[k] = [profile_end(rise, float(best[k]), side, step, threshold) for side in (-1, 1)]
        if progress is not None:
            progress()
    return ends


def profile_end(
    rise: Callable[[float], float], start: float, side: int, step: float, threshold: float
) -> float:
    """Where ``rise`` (the profile's rise above the least sum of squares, at a scaled value of
    its key) first reaches ``threshold`` going from ``start`` to the ``side`` (-1 or +1), by
    steps that grow from ``step`` and Brent's method between the last two; the bound 0 or 1 if
    it reaches that first."""
    from scipy.optimize import brentq

    edge = 0.0 if side < 0 else 1.0
    inside, distance = start, step
    for _ in range(MAX_STEPS):
        trial = min(max(start + side * distance, 0.0), 1.0)
        excess = rise(trial)
        if excess >= threshold:
            return float(brentq(lambda z: rise(z) - threshold, inside, trial, xtol=1e-3 * distance))
        if trial == edge:
            return edge
        inside = trial
        # a quadratic profile reaches the threshold at sqrt(threshold / excess) times the step
        distance *= min(max(1.2 * math.sqrt(threshold / max(excess, 1e-12)), 1.5), 4.0)
    return edge


def prediction_interval(
    value: float, gradient: np.ndarray, covariance: np.ndarray, unit: float, threshold: float, shots: int = 1
) -> list[float]:
    """The interval [low, high] of the mean of ``shots`` new shots of an exit figure ``value``
    with ``gradient`` in the scaled keys (their ``covariance`` C), one shot scattering by
    ``unit`` [the figure's unit] times the pooled scatter: value +- sqrt(threshold (g' C g +
    unit^2 / shots)) (Bates & Watts 1988, sec. 2.3)."""
    half = math.sqrt(threshold * (float(gradient @ covariance @ gradient) + unit**2 / max(shots, 1)))
    return [value - half, value + half]


def at_bound(value: float, lower: float, upper: float, share: float = AT_BOUND) -> str | None:
    """``"lower"`` or ``"upper"`` for a fitted ``value`` within ``share`` of its range from
    that bound, else None (the wording of a sweep's ``along[key]["at_bound"]``)."""
    reach = share * (upper - lower)
    if value - lower <= reach:
        return "lower"
    if upper - value <= reach:
        return "upper"
    return None


def heterogeneity(groups: list[np.ndarray]) -> float | None:
    """Bartlett's p that the groups of relative shots (each a series' shots over their mean)
    share one scatter (scipy ``bartlett``), or None for fewer than two groups of two shots."""
    from scipy.stats import bartlett

    groups = [g for g in groups if g.size > 1 and np.ptp(g) > 0]
    if len(groups) < 2:
        return None
    return float(bartlett(*groups).pvalue)


__all__ = [
    "AT_BOUND",
    "LEVEL",
    "Linearisation",
    "Scatter",
    "at_bound",
    "correlation_of",
    "heterogeneity",
    "linearise",
    "prediction_interval",
    "profile_intervals",
    "scatter_of",
]
