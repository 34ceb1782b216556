"""The body's motion between the frames where it was found: prediction, gaps, final speed.

A launched body moves smoothly: over a few dozen frames its position is a parabola in the frame
number to a fraction of a pixel (a nearly constant acceleration). So the place to search the
next frame (:func:`predict`), the frames where the body was not found (:func:`fill_gaps`), the
check that a trusted frame fits the motion of its neighbours (:func:`jumps`) and the speed at
the end of the record (:func:`final_speed`) all come from a low-degree polynomial fitted by
least squares to the nearest trusted frames, refitted once without the frames far off it. The
prediction is the one a constant-acceleration Kalman filter converges to, without its tuning.

Frames are frame numbers [-]; positions are [px], one column per image axis or one axis.
"""

from __future__ import annotations

import numpy as np

FIT_FRAMES = 30  # trusted frames a prediction is fitted to
SIDE_FRAMES = 10  # trusted frames on each side of a gap that fill it
SPEED_FRAMES = 12  # trusted frames the final speed is fitted to
OUTLIER = 0.5  # a trusted frame off the fit by more than this [px], and 3 sigma, is left out
JUMP = 1.0  # a trusted frame this far [px], and 4 sigma, off its neighbours' motion is not trusted


def _degree(count: int) -> int:
    """The polynomial degree ``count`` points carry: a parabola from 6 points, a line from 2."""
    return 2 if count >= 6 else 1 if count >= 2 else 0


def _polyfit(frames: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Least-squares polynomial coefficients (highest first) through (``frames``,
    ``positions``), refitted once without the points off it by more than :data:`OUTLIER` [px]
    and three robust standard deviations of the residuals: a frame matched a pixel wrong
    must not bend the motion."""
    degree = _degree(len(frames))
    coefficients = np.polyfit(frames, positions, degree)
    if len(frames) > degree + 2:
        fitted = np.polynomial.polynomial.polyval(frames, coefficients[::-1]).T
        off = np.abs(np.asarray(positions) - fitted).reshape(len(frames), -1).max(axis=1)
        keep = off <= max(OUTLIER, 3.0 * 1.4826 * float(np.median(off)))
        if not keep.all() and keep.sum() > degree + 1:
            coefficients = np.polyfit(frames[keep], positions[keep], _degree(int(keep.sum())))
    return coefficients


def _fit(frames: np.ndarray, positions: np.ndarray, at: np.ndarray) -> np.ndarray:
    """The robust polynomial (:func:`_polyfit`) through (``frames``, ``positions``) at the
    frames ``at`` [px]; frames are centred on the last one for conditioning."""
    origin = float(frames[-1])
    coefficients = _polyfit(frames - origin, positions)
    return np.polynomial.polynomial.polyval(np.asarray(at, float) - origin, coefficients[::-1]).T


def predict(frames: np.ndarray, positions: np.ndarray, at: float) -> np.ndarray:
    """The position [px] at frame ``at`` from the last :data:`FIT_FRAMES` of the trusted
    ``frames`` and their ``positions`` (one row a frame)."""
    return _fit(frames[-FIT_FRAMES:], positions[-FIT_FRAMES:], np.array([at]))[0]


def fill_gaps(
    frames: np.ndarray, positions: np.ndarray, trusted: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``positions`` [px] with the frames not ``trusted`` filled in, and how each was filled:
    ``interpolated`` between trusted frames (a parabola through :data:`SIDE_FRAMES` on each
    side), ``predicted`` after the last one (its :func:`predict`), ``""`` where trusted."""
    filled = positions.astype(float).copy()
    how = np.where(trusted, "", "interpolated").astype(object)
    seen = np.flatnonzero(trusted)
    if seen.size == 0:
        return filled, how
    lost = np.flatnonzero(~trusted)
    for start, stop in _runs(lost):
        before = seen[seen < start][-SIDE_FRAMES:]
        after = seen[seen > stop][:SIDE_FRAMES]
        if after.size == 0:
            how[start : stop + 1] = "predicted"
            before = seen[-FIT_FRAMES:]
        used = np.concatenate([before, after])
        filled[start : stop + 1] = _fit(frames[used], positions[used], frames[start : stop + 1])
    return filled, how


def _residual_scale(frames: np.ndarray, positions: np.ndarray) -> float:
    """A robust standard deviation [px] of ``positions`` about their polynomial fit."""
    coefficients = _polyfit(frames, positions)
    fitted = np.polynomial.polynomial.polyval(frames, coefficients[::-1]).T
    off = np.abs(np.asarray(positions) - fitted).reshape(len(frames), -1).max(axis=1)
    return 1.4826 * float(np.median(off))


def jumps(frames: np.ndarray, positions: np.ndarray, trusted: np.ndarray) -> np.ndarray:
    """The trusted frames whose position [px] is off the motion of their trusted neighbours
    (a parabola through :data:`SIDE_FRAMES` on each side, the frame itself left out) by more
    than :data:`JUMP` and four robust standard deviations of the neighbours about it: a match
    that a bubble pulled aside for a frame or two, which no smooth motion passes through."""
    seen = np.flatnonzero(trusted)
    flagged = np.zeros(len(frames), dtype=bool)
    for i, k in enumerate(seen):
        used = np.concatenate([seen[max(0, i - SIDE_FRAMES) : i], seen[i + 1 : i + 1 + SIDE_FRAMES]])
        if used.size < 6:
            continue
        expected = _fit(frames[used], positions[used], frames[k : k + 1])[0]
        off = float(np.max(np.abs(positions[k] - expected)))
        flagged[k] = off > max(JUMP, 4.0 * _residual_scale(frames[used] - frames[k], positions[used]))
    return flagged


def _runs(indices: np.ndarray) -> list[tuple[int, int]]:
    """The runs of consecutive ``indices`` as (first, last) pairs."""
    if indices.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(indices) > 1)
    starts = np.concatenate([[indices[0]], indices[breaks + 1]])
    stops = np.concatenate([indices[breaks], [indices[-1]]])
    return list(zip(starts.tolist(), stops.tolist(), strict=True))


def final_speed(
    frames: np.ndarray, position: np.ndarray, trusted: np.ndarray
) -> tuple[float, float, int, int]:
    """The speed [px/frame] at the last trusted frame, its standard error [px/frame] (nan when
    the fit leaves no residual to judge it by), and the first and last frame it was fitted over:
    the slope there of the polynomial through the last :data:`SPEED_FRAMES` trusted frames."""
    seen = np.flatnonzero(trusted)[-SPEED_FRAMES:]
    if seen.size < 2:
        return float("nan"), float("nan"), int(frames[0]), int(frames[0])
    t = frames[seen] - frames[seen[-1]]
    degree = _degree(seen.size)
    if seen.size > degree + 2:
        coefficients, covariance = np.polyfit(t, position[seen], degree, cov=True)
        error = float(np.sqrt(covariance[-2, -2]))
    else:
        coefficients, error = np.polyfit(t, position[seen], degree), float("nan")
    return float(coefficients[-2]), error, int(frames[seen[0]]), int(frames[seen[-1]])


__all__ = ["fill_gaps", "final_speed", "jumps", "predict"]
