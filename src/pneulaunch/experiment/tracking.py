"""Following a launched body through a high-speed video or an image sequence (OpenCV).

The body is the region of interest given on the first frame; that first region is the
template, and it is never updated, so the position does not drift. Each later frame is searched
around where the motion of the trusted frames so far puts the body (a parabola through the
last 30, :func:`pneulaunch.experiment.motion.predict`, the prediction of a constant-
acceleration Kalman filter):

1. **The whole template** (:func:`~pneulaunch.experiment.matching.match_template`): normalised
   cross-correlation in a window ``margin`` around the prediction, the peak refined to a
   fraction of a pixel. A match of at least :data:`STRONG_CORRELATION` is taken anywhere in it.
2. **Its parts** (:func:`~pneulaunch.experiment.matching.match_parts`), when the whole matches
   less well: the textured patches of the body vote for its place, and the largest group of
   votes that agree gives it. A body partly hidden by a bubble, or in front of a background
   that changed, is found by what can still be seen of it. Parts are taken only within the
   gate (:data:`GATE` of the prediction), and they win over a weaker whole match when they
   score clearly better (by :data:`PARTS_BETTER`). The first :data:`CHECKS` frames the whole
   template finds strongly check the parts; a part that agreed in fewer than half of them
   (it held a bubble on the first frame) is dropped.
3. **A weaker whole match**, down to :data:`MIN_CORRELATION`, is taken only within
   :data:`GATE` of a prediction from the frame just before: a bubble's edge that correlates
   at 0.6 elsewhere, or a peak a cloud of bubbles pulled aside, is not the body.
4. **Re-acquisition.** A frame where nothing is taken is lost. For every frame lost in a row
   the window widens by :data:`GROWTH` and the parts' gate by :data:`GATE_GROWTH`, around a
   prediction that keeps the acceleration, until the body is found again (``reacquired``);
   after :data:`EVERYWHERE` frames lost, a strong whole match is looked for in the whole
   frame. A re-acquisition that the next frame does not confirm is withdrawn.
5. **A check of the whole record**: a trusted frame that no smooth motion through its
   neighbours passes (:func:`~pneulaunch.experiment.motion.jumps`) is not trusted after all.

A frame not found is not trusted. Its position is filled from the trusted frames
(:func:`~pneulaunch.experiment.motion.fill_gaps`): ``interpolated`` between them, or
``predicted`` after the last one. Each frame's ``found_by`` says which of these it was:
``template``, ``parts``, ``reacquired``, ``interpolated`` or ``predicted``.

Why not OpenCV's trackers: opencv-python 5 no longer ships CSRT and KCF, and a launch's body is
a rigid, high-contrast shape whose appearance hardly changes, which template matching follows
best.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pneulaunch.errors import ConfigError, require
from pneulaunch.experiment.matching import Match, Part, agreeing, match_parts, match_template, parts_of
from pneulaunch.experiment.motion import FIT_FRAMES, fill_gaps, jumps, predict

MIN_CORRELATION = 0.5  # below this a frame's match is not trusted [-]
STRONG_CORRELATION = 0.8  # a match at least this good is taken anywhere in the window [-]
PARTS_BETTER = 0.1  # the parts win when they score this much above the whole template [-]
GATE = 1.5  # a weaker match is taken only this near the prediction [px] ...
GATE_GROWTH = 0.5  # ... widened by this for each frame lost [px/frame]
GROWTH = 2.0  # the search window widens by this for each frame lost [px/frame] ...
EVERYWHERE = 10  # ... and is the whole frame once this many are lost in a row [-]
SLACK = 2.0  # the parts are searched this beyond the gate [px]
CHECKS = 8  # frames the whole template finds strongly that check the parts [-]
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp")
FOUND_BY = ("template", "parts", "reacquired", "interpolated", "predicted")


@dataclass(frozen=True)
class Track:
    """The body's position along the axis in each frame: ``frames`` (numbers), ``position``
    [px] (subpixel, of the region's corner), ``correlation`` [-] of the match, ``trusted``
    (bool), ``found_by`` (one of :data:`FOUND_BY` a frame) and ``across`` [px] (the corner
    across the axis)."""

    frames: np.ndarray
    position: np.ndarray
    correlation: np.ndarray
    trusted: np.ndarray
    found_by: np.ndarray | None = None
    across: np.ndarray | None = None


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


def _check_roi(first: np.ndarray, roi: tuple[int, int, int, int]) -> np.ndarray:
    """The template: ``roi`` = (x, y, width, height) [px] of the first frame, or a one-line
    error naming ``--roi``."""
    x0, y0, w, h = roi
    if w < 4 or h < 4 or x0 < 0 or y0 < 0 or x0 + w > first.shape[1] or y0 + h > first.shape[0]:
        raise ConfigError(
            f"--roi: {roi} is not a region of at least 4 x 4 px inside the "
            f"{first.shape[1]} x {first.shape[0]} frame"
        )
    template = first[y0 : y0 + h, x0 : x0 + w]
    if float(template.std()) < 1.0:
        raise ConfigError(f"--roi: {roi} is uniform on the first frame; include the body's edges in it")
    return template


def _near(match: Match | None, guess: np.ndarray, gate: float) -> bool:
    """Whether a match is within ``gate`` [px] of the prediction ``guess``."""
    return match is not None and float(np.hypot(*(match.position - guess))) <= gate


def locate(
    image: np.ndarray, template: np.ndarray, parts: list[Part], guess: np.ndarray, radius: float, lost: int
) -> tuple[Match | None, str, float]:
    """The body in one frame near the prediction ``guess`` (row, column) [px], searched within
    ``radius`` [px], ``lost`` frames after the last trusted one: the match taken (or None),
    ``template`` or ``parts`` for how, and the whole template's best score [-].

    A strong whole match is taken anywhere in the window; the parts' within the gate
    (:data:`GATE`, widened by :data:`GATE_GROWTH` a frame lost); a weaker whole match, at
    least :data:`MIN_CORRELATION`, only within :data:`GATE` of a prediction from the frame just
    before (not to re-acquire: a cloud of bubbles beside the body pulls such a peak off it)."""
    whole = match_template(image, template, guess, radius)
    score = whole.score if whole is not None else 0.0
    if score >= STRONG_CORRELATION:
        return whole, "template", score
    gate = GATE + GATE_GROWTH * lost
    by_parts = match_parts(image, parts, guess, gate + SLACK)
    by_parts = by_parts if _near(by_parts, guess, gate) else None
    weak = match_template(image, template, guess, GATE) if lost == 0 else None
    weak = weak if weak is not None and weak.score >= MIN_CORRELATION and _near(weak, guess, GATE) else None
    if by_parts is not None and (weak is None or by_parts.score >= weak.score + PARTS_BETTER):
        return by_parts, "parts", score
    if weak is not None:
        return weak, "template", score
    return None, "", score


def _checked(parts: list[Part], checks: list[np.ndarray]) -> list[Part]:
    """The parts that agreed with the whole template in at least half of the :data:`CHECKS`
    frames, once there have been that many (all of them before); ``checks`` is emptied of
    the parts left out."""
    if len(checks) < CHECKS:
        return parts
    keep = np.mean(checks, axis=0) >= 0.5
    checks[:] = [c[keep] for c in checks]
    return [part for part, k in zip(parts, keep, strict=True) if k]


def _search(
    image: np.ndarray,
    template: np.ndarray,
    parts: list[Part],
    corner: np.ndarray,
    history: list[int],
    k: int,
    margin: float,
) -> tuple[Match | None, str, float, bool]:
    """:func:`locate` in frame ``k``, around the prediction from the corners [px] of the trusted
    frames ``history``, the window and the gate widened for the frames lost since the last (the
    window the whole frame after :data:`EVERYWHERE` of them); and whether the match taken lies
    off the gate (the motion before the loss no longer holds)."""
    lost = k - history[-1] - 1
    guess = predict(np.array(history, float), corner[history], k)
    radius = margin + GROWTH * lost if lost < EVERYWHERE else float(max(image.shape))
    match, how, score = locate(image, template, parts, guess, radius, lost)
    off = match is not None and float(np.hypot(*(match.position - guess))) > GATE + GATE_GROWTH * lost
    return match, how, score, off


def _history(seen: list[int], since: int) -> list[int]:
    """The last :data:`~pneulaunch.experiment.motion.FIT_FRAMES` trusted frames ``seen``
    (increasing) from frame ``since`` on: what the prediction is fitted to."""
    return seen[max(bisect.bisect_left(seen, since), len(seen) - FIT_FRAMES) :]


def _follow(
    frames: list[np.ndarray], roi: tuple[int, int, int, int], margin: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The corners (row, column) [px], scores [-] and ``found_by`` of the frames (``""`` where
    not found) before the check of the record. A body found again off the gate after a loss
    starts a new stretch of motion (the prediction no longer reaches back before it); a
    re-acquisition that the next frame does not confirm is withdrawn."""
    template = _check_roi(frames[0].astype(np.float32), roi)
    parts = parts_of(frames[0], roi)
    count = len(frames)
    corner = np.full((count, 2), np.nan)
    corner[0] = (roi[1], roi[0])
    scores = np.ones(count)
    found_by = np.full(count, "", dtype=object)
    found_by[0] = "template"
    seen, since, before = [0], 0, 0  # trusted frames; the first of this stretch; and of the last
    checks: list[np.ndarray] = []
    for k in range(1, count):
        image = frames[k].astype(np.float32)
        match, how, scores[k], off = _search(image, template, parts, corner, _history(seen, since), k, margin)
        if match is None and found_by[k - 1] == "reacquired":  # not confirmed: withdraw it
            found_by[k - 1] = ""
            seen.pop()
            since = before if since == k - 1 else since
            match, how, scores[k], off = _search(
                image, template, parts, corner, _history(seen, since), k, margin
            )
        if match is None:
            continue
        if off and k - seen[-1] > 1:
            since, before = k, since
        corner[k], scores[k] = match.position, match.score
        found_by[k] = "reacquired" if k - seen[-1] > 1 else how
        seen.append(k)
        if how == "template" and match.score >= STRONG_CORRELATION and len(checks) < CHECKS:
            checks.append(agreeing(image, parts, match.position))
            parts = _checked(parts, checks)
    return corner, scores, found_by


def track(
    frames: list[np.ndarray], roi: tuple[int, int, int, int], axis: str = "x", margin: int = 40
) -> Track:
    """Follow the body in ``roi`` = (x, y, width, height) of the first frame [px] along
    ``axis`` (``x`` or ``y``) through ``frames``; ``margin`` [px] is how far around the
    predicted place a frame is searched while the body is in sight (it widens while lost)."""
    _cv2()
    if axis not in ("x", "y"):
        raise ConfigError(f"--axis: must be 'x' or 'y', got {axis!r}")
    corner, scores, found_by = _follow(frames, roi, margin)
    index = np.arange(len(frames), dtype=float)
    found_by[jumps(index, corner, found_by != "")] = ""
    trusted = found_by != ""
    corner, filled = fill_gaps(index, corner, trusted)
    found_by[~trusted] = filled[~trusted]
    along, across = (1, 0) if axis == "x" else (0, 1)
    return Track(index, corner[:, along], scores, trusted, found_by, corner[:, across])


@dataclass(frozen=True)
class TrackReport:
    """What tracking a video gave: the ``csv`` and ``overlay`` written (the overlay None when
    not asked for), the :class:`Track`, and the ``speed`` [m/s] at the last trusted frame with
    its standard error ``speed_error`` [m/s] (nan when not measurable), fitted over the trusted
    frames ``speed_frames`` (first, last); ``fps`` [1/s] and ``scale`` [px/m] as given."""

    csv: Path
    overlay: Path | None
    track: Track
    speed: float
    speed_error: float
    speed_frames: tuple[int, int]
    fps: float
    scale: float

    @property
    def trusted_fraction(self) -> float:
        """The share of the frames where the body was found [-]."""
        return float(np.mean(self.track.trusted))


def _table(found: Track, name: str, fps: float, scale: float):
    """The CSV's columns: ``time [s]``, ``displacement [m]``, ``velocity [m/s]`` (from 9
    frames), ``correlation [-]``, ``trusted [-]`` and ``found_by`` (one of :data:`FOUND_BY`)."""
    import pandas as pd

    from pneulaunch.experiment.measurement import from_pixels

    displacement = (found.position - found.position[0]) / scale
    columns = {"time [s]": found.frames / fps, "displacement [m]": displacement}
    if len(found.frames) >= 9:
        measured = from_pixels(name, found.frames, found.position, fps, scale=scale)
        columns["velocity [m/s]"] = measured["velocity"]
    columns["correlation [-]"] = found.correlation
    columns["trusted [-]"] = found.trusted.astype(int)
    columns["found_by"] = found.found_by
    return pd.DataFrame(columns)


def track_video(
    source: str | Path,
    fps: float,
    scale: float,
    roi: tuple[int, int, int, int],
    out: str | Path,
    axis: str = "x",
    overlay: str | Path | None = None,
) -> TrackReport:
    """Track the body of ``source`` (a video or a folder of frames) from ``roi`` = (x, y,
    width, height) [px] of its first frame along ``axis``; write the CSV ``out``
    (:func:`write_track`'s columns) and, if given, the ``overlay`` PNG of the box on a few
    frames (:func:`pneulaunch.experiment.overlay.write_overlay`). ``fps`` [1/s], ``scale``
    [px/m]."""
    from pneulaunch.experiment.motion import final_speed
    from pneulaunch.experiment.overlay import write_overlay
    from pneulaunch.output import write_with

    if not fps > 0:
        raise ConfigError(f"--fps: must be > 0 frames per second, got {fps!r}")
    if not scale > 0:
        raise ConfigError(f"--scale: must be > 0 px/m, got {scale!r}")
    frames = read_frames(source)
    found = track(frames, roi, axis)
    table = _table(found, Path(source).name, fps, scale)
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_with(path, lambda t: table.to_csv(t, index=False, float_format="%.9g"))
    picture = None
    if overlay is not None:
        Path(overlay).parent.mkdir(parents=True, exist_ok=True)
        xy = np.column_stack(
            [found.position, found.across] if axis == "x" else [found.across, found.position]
        )
        picture = write_overlay(frames, xy, (roi[2], roi[3]), found.found_by, found.correlation, overlay)
    speed, error, first, last = final_speed(found.frames, found.position, found.trusted)
    per = fps / scale  # px/frame -> m/s
    return TrackReport(path, picture, found, speed * per, error * per, (first, last), fps, scale)


def write_track(
    source: str | Path,
    fps: float,
    scale: float,
    roi: tuple[int, int, int, int],
    out: str | Path,
    axis: str = "x",
) -> Path:
    """Track the body of ``source`` and write ``out``: a CSV of ``time [s]``, ``displacement [m]``
    along the axis, ``velocity [m/s]`` (the smoothing differentiator's), ``correlation [-]``,
    ``trusted [-]`` and ``found_by``. ``fps`` [1/s], ``scale`` [px/m]. Returns the CSV's path."""
    return track_video(source, fps, scale, roi, out, axis).csv


__all__ = ["FOUND_BY", "Track", "TrackReport", "locate", "read_frames", "track", "track_video", "write_track"]
