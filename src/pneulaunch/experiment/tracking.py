"""Following a launched body through a high-speed video or an image sequence (OpenCV).

The body is the region of interest given on the first frame. In every later frame it is found
by normalised cross-correlation with that first template (``cv2.matchTemplate``,
``TM_CCOEFF_NORMED``), searched in a window around where a constant-velocity prediction puts
it. The correlation peak is refined to a fraction of a pixel by fitting a parabola through it
and its two neighbours along each axis. The template is never updated, so the position does not
drift.

A frame whose best correlation is poor (below :data:`MIN_CORRELATION`: the body hidden behind a
bubble cloud, or out of the picture) is not trusted. Its position is interpolated from the
trusted frames around it, and it is marked in the output's ``trusted`` column.

Why not OpenCV's trackers: opencv-python 5 no longer ships CSRT and KCF, and a launch's body is
a rigid, high-contrast shape whose appearance hardly changes, which template matching follows
best.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pneulaunch.errors import ConfigError, require

MIN_CORRELATION = 0.5  # below this a frame's match is not trusted
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp")


@dataclass(frozen=True)
class Track:
    """The body's position along the axis in each frame: ``frames`` (numbers), ``position``
    [px] (subpixel), ``correlation`` [-] of the match, ``trusted`` (bool)."""

    frames: np.ndarray
    position: np.ndarray
    correlation: np.ndarray
    trusted: np.ndarray


def _cv2():
    return require("cv2", "video tracking")


def read_frames(source: str | Path) -> list[np.ndarray]:
    """The frames of a video file or of a folder of images (sorted by name), as grey images."""
    cv2 = _cv2()
    source = Path(source)
    if source.is_dir():
        paths = sorted(p for p in source.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
        if not paths:
            raise ConfigError(f"{source}: no images ({', '.join(IMAGE_SUFFIXES)}) in the folder")
        frames = [cv2.imread(str(p), cv2.IMREAD_GRAYSCALE) for p in paths]
        if any(f is None for f in frames):
            raise ConfigError(f"{source}: an image could not be read")
        return frames
    if not source.exists():
        raise ConfigError(f"{source}: no such video or folder")
    capture = cv2.VideoCapture(str(source))
    frames = []
    while True:
        ok, frame = capture.read()
        if not ok:
            break
        frames.append(cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY) if frame.ndim == 3 else frame)
    capture.release()
    if not frames:
        raise ConfigError(f"{source}: not a video OpenCV can read")
    return frames


def _subpixel(scores: np.ndarray, row: int, col: int) -> tuple[float, float]:
    """The peak of a correlation map refined by a parabola through it and its neighbours."""

    def vertex(minus: float, centre: float, plus: float) -> float:
        curvature = minus - 2.0 * centre + plus
        return 0.0 if curvature >= 0.0 else 0.5 * (minus - plus) / curvature

    dy = (
        vertex(scores[row - 1, col], scores[row, col], scores[row + 1, col])
        if 0 < row < scores.shape[0] - 1
        else 0.0
    )
    dx = (
        vertex(scores[row, col - 1], scores[row, col], scores[row, col + 1])
        if 0 < col < scores.shape[1] - 1
        else 0.0
    )
    return row + dy, col + dx


def track(
    frames: list[np.ndarray], roi: tuple[int, int, int, int], axis: str = "x", margin: int = 40
) -> Track:
    """Follow the body in ``roi`` = (x, y, width, height) of the first frame [px] along
    ``axis`` (``x`` or ``y``) through ``frames``; ``margin`` [px] is how far around the
    predicted place a frame is searched."""
    cv2 = _cv2()
    if axis not in ("x", "y"):
        raise ConfigError(f"--axis: must be 'x' or 'y', got {axis!r}")
    x0, y0, w, h = roi
    first = frames[0].astype(np.float32)
    if w < 4 or h < 4 or x0 < 0 or y0 < 0 or x0 + w > first.shape[1] or y0 + h > first.shape[0]:
        raise ConfigError(
            f"--roi: {roi} is not a region of at least 4 x 4 px inside the "
            f"{first.shape[1]} x {first.shape[0]} frame"
        )
    template = first[y0 : y0 + h, x0 : x0 + w]
    if float(template.std()) < 1.0:
        raise ConfigError(f"--roi: {roi} is uniform on the first frame; include the body's edges in it")
    positions = np.empty((len(frames), 2))  # (y, x) of the region's corner
    scores = np.ones(len(frames))
    positions[0] = (y0, x0)
    velocity = np.zeros(2)
    for k in range(1, len(frames)):
        image = frames[k].astype(np.float32)
        guess = positions[k - 1] + velocity
        top = int(max(0, np.floor(guess[0]) - margin))
        left = int(max(0, np.floor(guess[1]) - margin))
        bottom = int(min(image.shape[0], np.ceil(guess[0]) + h + margin))
        right = int(min(image.shape[1], np.ceil(guess[1]) + w + margin))
        window = image[top:bottom, left:right]
        if window.shape[0] < h or window.shape[1] < w:
            positions[k], scores[k] = guess, 0.0
            continue
        correlation = cv2.matchTemplate(window, template, cv2.TM_CCOEFF_NORMED)
        _, best, _, (col, row) = cv2.minMaxLoc(correlation)
        r, c = _subpixel(correlation, row, col)
        positions[k] = (top + r, left + c)
        scores[k] = best
        if best >= MIN_CORRELATION:
            velocity = positions[k] - positions[k - 1]
        else:
            positions[k] = guess  # hidden: keep the prediction until it is seen again
    trusted = scores >= MIN_CORRELATION
    along = positions[:, 1] if axis == "x" else positions[:, 0]
    frames_index = np.arange(len(frames), dtype=float)
    if trusted.sum() >= 2 and not trusted.all():
        along = along.copy()
        along[~trusted] = np.interp(frames_index[~trusted], frames_index[trusted], along[trusted])
    return Track(frames_index, along, scores, trusted)


def write_track(
    source: str | Path,
    fps: float,
    scale: float,
    roi: tuple[int, int, int, int],
    out: str | Path,
    axis: str = "x",
) -> Path:
    """Track the body of ``source`` and write ``out``: a CSV of ``time [s]``, ``displacement [m]``
    along the axis, ``velocity [m/s]`` (the smoothing differentiator's), ``correlation [-]`` and
    ``trusted [-]``. ``fps`` [1/s], ``scale`` [px/m]."""
    import pandas as pd

    from pneulaunch.experiment.measurement import from_pixels
    from pneulaunch.output import write_with

    if not fps > 0:
        raise ConfigError(f"--fps: must be > 0 frames per second, got {fps!r}")
    if not scale > 0:
        raise ConfigError(f"--scale: must be > 0 px/m, got {scale!r}")
    found = track(read_frames(source), roi, axis)
    displacement = (found.position - found.position[0]) / scale
    columns = {"time [s]": found.frames / fps, "displacement [m]": displacement}
    if len(found.frames) >= 9:
        measured = from_pixels(Path(source).name, found.frames, found.position, fps, scale=scale)
        columns["velocity [m/s]"] = measured["velocity"]
    columns["correlation [-]"] = found.correlation
    columns["trusted [-]"] = found.trusted.astype(int)
    frame = pd.DataFrame(columns)
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_with(path, lambda t: frame.to_csv(t, index=False, float_format="%.9g"))


__all__ = ["Track", "read_frames", "track", "write_track"]
