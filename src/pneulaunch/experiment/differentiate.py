"""Velocity and acceleration from measured displacement, with the uncertainty they carry.

The differentiator is a Savitzky-Golay filter (cubic, ``scipy.signal.savgol_filter``), whose
polynomial fit over the last window also serves the ends of the record, where the exit
velocity is. The window is chosen for the data by the discrepancy principle: the noise level
sigma is estimated from second differences (robustly, by their median absolute deviation), and
the window is the widest whose smoothed displacement leaves residuals no larger than sigma.
(scipy's ``make_smoothing_spline`` with its default GCV smoothing flattens a launch's quadratic
displacement into a straight line: a 40 t^2 record came back with a constant velocity.)

The uncertainty is what the differentiation leaves: the filter is re-applied to the smoothed
record plus fresh noise of the estimated level, many times, and the spread of the results at
each sample is its standard deviation. It grows towards the ends of the record, as it should.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

REPLICATES = 200  # noise replicates for the uncertainty
ORDER = 3  # polynomial order of the filter: a launch's displacement is smooth to that order


@dataclass(frozen=True)
class Derivatives:
    """Smoothed displacement and its derivatives on the measurement's time base, SI, with the
    standard deviation of each; ``noise`` is the estimated displacement noise [m], ``window`` the
    filter's window [samples], ``method`` in words."""

    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    displacement_std: np.ndarray
    velocity_std: np.ndarray
    acceleration_std: np.ndarray
    noise: float
    window: int
    method: str


def noise_level(values: np.ndarray) -> float:
    """Standard deviation of white noise on a smooth record, from its second differences
    (each has 6 sigma^2 of variance), by their median absolute deviation [unit of values]."""
    second = np.diff(values, 2)
    if second.size == 0:
        return 0.0
    mad = float(np.median(np.abs(second - np.median(second))))
    return mad / 0.6744897501960817 / math.sqrt(6.0)


def _filter(values: np.ndarray, window: int, deriv: int, delta: float) -> np.ndarray:
    from scipy.signal import savgol_filter

    return savgol_filter(values, window, ORDER, deriv=deriv, delta=delta, mode="interp")


def choose_window(values: np.ndarray, noise: float) -> int:
    """The widest odd window (at least 7 samples, at most a third of the record) whose smoothed
    record leaves residuals of RMS at most ``noise``."""
    n = values.size
    largest = max(7, (n // 3) | 1)
    best = 7 if n >= 7 else (n | 1) - 2
    if noise <= 0.0:
        return max(best, ORDER + 2 | 1)
    window = 7
    while window <= largest and window <= n:
        smoothed = _filter(values, window, 0, 1.0)
        if math.sqrt(float(np.mean((values - smoothed) ** 2))) > noise:
            break
        best = window
        window = int(window * 1.25) | 1
    return best


def differentiate(time: np.ndarray, displacement: np.ndarray, seed: int = 0) -> Derivatives:
    """Velocity and acceleration of a displacement record sampled at a constant rate.

    Parameters
    ----------
    time : numpy.ndarray
        Sample times [s], increasing, evenly spaced (a tracked video, a data logger).
    displacement : numpy.ndarray
        [m].
    seed : int
        Of the noise replicates (the uncertainty is reproducible).

    Returns
    -------
    Derivatives
    """
    time = np.asarray(time, dtype=float)
    x = np.asarray(displacement, dtype=float)
    if time.size < 9:
        raise ValueError(f"displacement: {time.size} samples are too few to differentiate (at least 9)")
    steps = np.diff(time)
    delta = float(np.median(steps))
    if np.max(np.abs(steps - delta)) > 0.05 * delta:  # a logger's rounded time stamps pass
        raise ValueError("time: samples must be evenly spaced to differentiate (resample the record first)")
    sigma = noise_level(x)
    window = choose_window(x, sigma)
    smooth = [_filter(x, window, k, delta) for k in range(3)]
    rng = np.random.default_rng(seed)
    replicates = [[], [], []]
    for _ in range(REPLICATES):
        noisy = smooth[0] + rng.normal(0.0, sigma, x.size)
        for k in range(3):
            replicates[k].append(_filter(noisy, window, k, delta))
    spread = [np.std(np.asarray(r), axis=0) for r in replicates]
    method = (
        f"Savitzky-Golay, cubic, {window} samples ({window * delta * 1e3:.3g} ms) chosen by the "
        f"discrepancy principle for a noise of {sigma * 1e3:.3g} mm; uncertainty from {REPLICATES} "
        "noise replicates"
    )
    return Derivatives(*smooth, *spread, noise=sigma, window=window, method=method)


def crossing(time: np.ndarray, displacement: np.ndarray, level: float) -> float | None:
    """The first time [s] the displacement reaches ``level`` [m], linearly interpolated; None
    if it never does."""
    above = np.flatnonzero(displacement >= level)
    if above.size == 0:
        return None
    k = int(above[0])
    if k == 0:
        return float(time[0])
    x0, x1 = displacement[k - 1], displacement[k]
    return float(time[k - 1] + (level - x0) / (x1 - x0) * (time[k] - time[k - 1]))


def exit_with_uncertainty(
    time: np.ndarray, derivatives: Derivatives, tube_length: float, seed: int = 1
) -> tuple[float, float, float, float] | None:
    """(exit time [s], its std, exit velocity [m/s], its std) where the smoothed displacement
    reaches ``tube_length`` [m] (the tail at the muzzle); None if the record ends before. The
    spreads come from noise replicates of the record, differentiated like the record."""
    t_exit = crossing(time, derivatives.displacement, tube_length)
    if t_exit is None:
        return None
    v_exit = float(np.interp(t_exit, time, derivatives.velocity))
    rng = np.random.default_rng(seed)
    delta = float(np.median(np.diff(time)))
    times, speeds = [], []
    for _ in range(REPLICATES // 2):
        noisy = derivatives.displacement + rng.normal(0.0, derivatives.noise, time.size)
        x = _filter(noisy, derivatives.window, 0, delta)
        t = crossing(time, x, tube_length)
        if t is not None:
            times.append(t)
            speeds.append(float(np.interp(t, time, _filter(noisy, derivatives.window, 1, delta))))
    t_std = float(np.std(times)) if len(times) > 1 else math.nan
    v_std = float(np.std(speeds)) if len(speeds) > 1 else math.nan
    return t_exit, t_std, v_exit, v_std


def motion_start(time: np.ndarray, displacement: np.ndarray, noise: float) -> float | None:
    """When the body starts to move [s]: the last sample before the displacement leaves, for
    good, a band of five noise levels (at least 0.1 mm) around its first value."""
    band = max(5.0 * noise, 1e-4)
    outside = np.abs(displacement - displacement[0]) > band
    if not outside.any():
        return None
    stays = np.flatnonzero(~outside)
    first_out = int(np.argmax(outside))
    # the start is where it last stood inside the band before leaving for good
    before = stays[stays < first_out]
    return float(time[before[-1]]) if before.size else float(time[0])
