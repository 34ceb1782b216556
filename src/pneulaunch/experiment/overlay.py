"""The picture that shows whether the tracker held the body: its box drawn on a few frames.

:func:`write_overlay` draws the tracked region on a grid of frames, coloured by how each was
found (:data:`COLOURS`): the first and last frames, frames spread evenly between them, and
the frames where the lock was lost or found again, which are the ones worth looking at. Each
is shown about the box, a few box sizes wide and enlarged to at least :data:`TILE` pixels, so
that a small body in a large frame can be seen. It is drawn with OpenCV, which tracking needs
anyway (matplotlib took seconds to lay out eight images).
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from pneulaunch.errors import ConfigError, require

SHOWN = 8  # frames in the picture
ZOOM = (4, 3)  # each frame is shown this many box widths and heights about the box
TILE = 320  # a frame's view is enlarged (by whole pixels) to at least this wide [px]
CAPTION = 18  # the height of the line of text above each view [px]
COLOURS = {  # how a frame was found -> (colour in BGR, dashed)
    "template": ((0, 200, 0), False),
    "parts": ((0, 200, 0), False),
    "reacquired": ((0, 165, 255), False),
    "interpolated": ((0, 0, 255), True),
    "predicted": ((0, 0, 255), True),
}
KEY = "green: found (whole template or parts); orange: re-acquired; red dashed: not found, filled in"


def shown_frames(found_by: np.ndarray, count: int = SHOWN) -> list[int]:
    """The frame indices to draw: up to half of ``count`` where the lock was lost or found
    again (spread over the record), the rest evenly from the first frame to the last."""
    n = len(found_by)
    found = np.isin(found_by, ("template", "parts", "reacquired"))
    changes = [k for k in range(1, n) if found[k] != found[k - 1] or found_by[k] == "reacquired"]
    notable = [changes[int(i)] for i in np.linspace(0, len(changes) - 1, min(len(changes), count // 2))]
    even = np.linspace(0, n - 1, min(n, count - len(notable))).round().astype(int).tolist()
    return sorted(set(even) | set(notable))


def _view(centre: float, span: int, size: int) -> int:
    """The first pixel of a view ``span`` wide about ``centre`` [px], inside an image ``size``
    wide."""
    return int(np.clip(round(centre - span / 2), 0, size - span))


def _grey8(frame: np.ndarray) -> np.ndarray:
    """A frame as 8-bit grey (a deeper one stretched over its own range)."""
    if frame.dtype == np.uint8:
        return frame
    low, high = float(frame.min()), float(frame.max())
    return ((frame - low) * (255.0 / max(high - low, 1e-12))).astype(np.uint8)


def _box(tile: np.ndarray, corner: tuple[float, float], size: tuple[float, float], how: str) -> None:
    """Draw the box with top-left ``corner`` and ``size`` [tile px] on ``tile``, as
    :data:`COLOURS` says for ``how``; to 1/8 px."""
    cv2 = require("cv2", "video tracking")
    colour, dashed = COLOURS[how]
    (x0, y0), (w, h) = corner, size
    points = [(x0, y0), (x0 + w, y0), (x0 + w, y0 + h), (x0, y0 + h), (x0, y0)]
    for (xa, ya), (xb, yb) in itertools.pairwise(points):
        steps = max(1, int(np.hypot(xb - xa, yb - ya) // 6)) if dashed else 1
        for i in range(0, steps, 2 if dashed else 1):
            a, b = i / steps, (i + 1) / steps
            start = (round((xa + a * (xb - xa)) * 8), round((ya + a * (yb - ya)) * 8))
            end = (round((xa + b * (xb - xa)) * 8), round((ya + b * (yb - ya)) * 8))
            cv2.line(tile, start, end, colour, 2, cv2.LINE_AA, 3)


def _tile(
    frame: np.ndarray,
    corner: np.ndarray,
    size: tuple[int, int],
    span: tuple[int, int],
    scale: int,
    text: str,
    how: str,
):
    """One frame's view: ``span`` (width, height) [px] about the box at ``corner`` (x, y) [px]
    of ``size``, enlarged ``scale`` times, the box drawn and ``text`` above."""
    cv2 = require("cv2", "video tracking")
    height, width = frame.shape[:2]
    left = _view(corner[0] + size[0] / 2, span[0], width)
    top = _view(corner[1] + size[1] / 2, span[1], height)
    view = _grey8(frame)[top : top + span[1], left : left + span[0]]
    view = cv2.resize(view, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
    tile = cv2.cvtColor(view, cv2.COLOR_GRAY2BGR)
    shifted = ((corner[0] - left) * scale, (corner[1] - top) * scale)
    _box(tile, shifted, (size[0] * scale, size[1] * scale), how)
    caption = np.full((CAPTION, tile.shape[1], 3), 255, np.uint8)
    cv2.putText(caption, text, (4, CAPTION - 5), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    return np.vstack([caption, tile])


def write_overlay(
    frames: list[np.ndarray],
    corners: np.ndarray,
    size: tuple[int, int],
    found_by: np.ndarray,
    correlation: np.ndarray,
    path: str | Path,
    count: int = SHOWN,
) -> Path:
    """Draw the tracked box, its top-left ``corners`` (x, y) [px] one row a frame and its
    ``size`` (width, height) [px], on ``count`` of the ``frames`` (:func:`shown_frames` of
    ``found_by``), each shown :data:`ZOOM` box sizes about the box (or whole, when smaller)
    and captioned with its ``correlation`` [-]; write the grid to ``path`` (a PNG) and return
    the path."""
    cv2 = require("cv2", "video tracking")
    from pneulaunch.output import write_with

    height, width = frames[0].shape[:2]
    span = (min(width, ZOOM[0] * size[0]), min(height, ZOOM[1] * size[1]))
    scale = max(1, -(-TILE // span[0]))
    tiles = [
        _tile(
            frames[k],
            corners[k],
            size,
            span,
            scale,
            f"frame {k}: {found_by[k]}, r = {correlation[k]:.2f}",
            found_by[k],
        )
        for k in shown_frames(found_by, count)
    ]
    columns = 2 if span[0] >= 2 * span[1] else 4
    tiles += [np.full_like(tiles[0], 255)] * (-len(tiles) % columns)
    gap = np.full((tiles[0].shape[0], 8, 3), 255, np.uint8)
    rows = [
        np.hstack([x for tile in tiles[r : r + columns] for x in (tile, gap)][:-1])
        for r in range(0, len(tiles), columns)
    ]
    header = np.full((CAPTION + 6, rows[0].shape[1], 3), 255, np.uint8)
    cv2.putText(header, KEY, (4, CAPTION), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    ok, encoded = cv2.imencode(".png", np.vstack([header, *rows]), [cv2.IMWRITE_PNG_COMPRESSION, 9])
    if not ok:
        raise ConfigError(f"{path}: OpenCV could not encode the overlay as PNG")
    return write_with(path, lambda temporary: Path(temporary).write_bytes(encoded.tobytes()))


__all__ = ["KEY", "shown_frames", "write_overlay"]
