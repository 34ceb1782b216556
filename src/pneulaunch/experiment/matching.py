"""Finding the body's template in one frame: the whole template, or its visible parts.

Both searches use normalised cross-correlation (OpenCV's ``matchTemplate``,
``TM_CCOEFF_NORMED``) in a window around a predicted place, and refine the correlation peak to
a fraction of a pixel by a parabola through it and its neighbours along each axis.

**Parts.** A body partly hidden (a bubble over its front, a flash on one side, a background
that changes behind a region drawn with a margin) matches the whole template poorly, or at a
place pulled towards the occluder. Its visible parts still match well. :func:`parts_of` cuts
the body's region (and a few pixels around it) into a grid of overlapping patches and keeps
those with texture in both directions (the smaller eigenvalue of the structure tensor, as in
Shi and Tomasi's "good features to track"): an edge alone slides along itself, a corner or a
window does not. :func:`match_parts` lets each part vote for the body's place and takes the
largest group of votes that agree. :func:`agreeing` checks the parts against places found by
the whole template, so that the tracker can drop a part that held a passing bubble.

Positions are the template's top-left corner, (row, column) [px], in image coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pneulaunch.errors import require

PART_CORRELATION = 0.7  # a part votes only with a correlation at least this [-]
AGREEMENT = 0.75  # votes within this of one another agree [px]
MIN_VOTES = 2  # agreeing parts needed for a place found by parts
TEXTURE = 3.0  # a part's smaller structure eigenvalue over pure noise's, at least [-]
PAD = 4  # the parts reach this beyond the region given, for the body's outline [px]


@dataclass(frozen=True)
class Match:
    """A place found for the body: ``position`` (row, column) of the template's corner [px],
    ``score`` [-] (the correlation; for parts, the mean of the agreeing parts'), ``votes``
    (the agreeing parts; 0 for the whole template)."""

    position: np.ndarray
    score: float
    votes: int = 0


@dataclass(frozen=True)
class Part:
    """A patch of the template: ``image`` and its ``offset`` (row, column) in the template [px]."""

    image: np.ndarray
    offset: np.ndarray


def _cv2():
    return require("cv2", "video tracking")


def subpixel(scores: np.ndarray, row: int, col: int) -> tuple[float, float]:
    """The peak at (``row``, ``col``) of a correlation map, refined by a parabola through it
    and its neighbours along each axis [px]."""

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


def match_template(image: np.ndarray, template: np.ndarray, guess: np.ndarray, radius: float) -> Match | None:
    """The best place of ``template`` in ``image`` with its corner within ``radius`` [px] of
    ``guess`` (row, column) [px], or None when that window does not hold the template."""
    cv2 = _cv2()
    h, w = template.shape
    top = int(max(0, np.floor(guess[0] - radius)))
    left = int(max(0, np.floor(guess[1] - radius)))
    bottom = int(min(image.shape[0], np.ceil(guess[0] + radius) + h))
    right = int(min(image.shape[1], np.ceil(guess[1] + radius) + w))
    if bottom - top < h or right - left < w:
        return None
    scores = cv2.matchTemplate(image[top:bottom, left:right], template, cv2.TM_CCOEFF_NORMED)
    scores = np.nan_to_num(scores, nan=0.0, posinf=0.0, neginf=0.0)  # a saturated window
    _, best, _, (col, row) = cv2.minMaxLoc(scores)
    r, c = subpixel(scores, row, col)
    return Match(np.array([top + r, left + c]), float(best))


def _texture(patch: np.ndarray) -> float:
    """The smaller eigenvalue of a patch's structure tensor (summed squared gradients)
    [grey^2]."""
    gy, gx = np.gradient(patch.astype(float))
    a, b, c = float((gx * gx).sum()), float((gx * gy).sum()), float((gy * gy).sum())
    return 0.5 * (a + c) - np.sqrt(0.25 * (a - c) ** 2 + b * b)


def noise_level(image: np.ndarray) -> float:
    """The standard deviation of an image's pixel noise [grey], from the median absolute
    difference of neighbouring pixels (edges are too few to move the median); at least 0.5."""
    differences = np.diff(image.astype(float), axis=1)
    return max(float(np.median(np.abs(differences))) / 0.6745 / np.sqrt(2.0), 0.5)


def parts_of(first: np.ndarray, roi: tuple[int, int, int, int]) -> list[Part]:
    """The textured parts of the body in ``roi`` = (x, y, width, height) [px] of the ``first``
    frame: of a grid of patches a quarter of the region's longer side and half its shorter
    (the body's length and breadth), overlapping by half, those whose texture is at least
    :data:`TEXTURE` times a patch of the frame's noise alone (central differences of noise
    sigma carry sigma^2 / 2 a pixel). The grid reaches :data:`PAD` beyond the region (within
    the frame), so that a region drawn tight still gives parts with the body's outline in
    them; offsets are from its corner."""
    x0, y0, w, h = roi
    top, left = max(0, y0 - PAD), max(0, x0 - PAD)
    bottom, right = min(first.shape[0], y0 + h + PAD), min(first.shape[1], x0 + w + PAD)
    area = first[top:bottom, left:right].astype(np.float32)
    (ph, n_rows), (pw, n_cols) = ((h // 2, 3), (w // 4, 7)) if w >= h else ((h // 4, 7), (w // 2, 3))
    ph, pw = max(ph, 4), max(pw, 4)
    floor = TEXTURE * ph * pw * noise_level(first) ** 2 / 2.0
    rows = np.linspace(0, area.shape[0] - ph, n_rows).round().astype(int)
    cols = np.linspace(0, area.shape[1] - pw, n_cols).round().astype(int)
    patches = {(r, c): area[r : r + ph, c : c + pw] for r in dict.fromkeys(rows) for c in dict.fromkeys(cols)}
    return [
        Part(patch, np.array([r + top - y0, c + left - x0], dtype=float))
        for (r, c), patch in patches.items()
        if _texture(patch) >= floor
    ]


def _apart(first: Part, second: Part) -> bool:
    """Whether two parts share less than half of the smaller one's pixels (mostly
    independent evidence)."""
    (r1, c1), (r2, c2) = first.offset, second.offset
    (h1, w1), (h2, w2) = first.image.shape, second.image.shape
    rows = max(0.0, min(r1 + h1, r2 + h2) - max(r1, r2))
    cols = max(0.0, min(c1 + w1, c2 + w2) - max(c1, c2))
    return rows * cols < 0.5 * min(h1 * w1, h2 * w2)


def _votes(
    image: np.ndarray, parts: list[Part], guess: np.ndarray, radius: float
) -> list[tuple[int, np.ndarray, float]]:
    """(index of the part, the body's corner it votes for (row, column) [px], its correlation)
    of each part found within ``radius`` [px] of its place for ``guess`` with a correlation of
    at least :data:`PART_CORRELATION`."""
    return [
        (i, match.position - part.offset, match.score)
        for i, part in enumerate(parts)
        if (match := match_template(image, part.image, guess + part.offset, radius)) is not None
        and match.score >= PART_CORRELATION
    ]


def agreeing(image: np.ndarray, parts: list[Part], corner: np.ndarray) -> np.ndarray:
    """Which ``parts`` vote, within :data:`AGREEMENT`, for the body's ``corner`` (row, column)
    [px] found by other means: the check that a part is the body's, and not a bubble that was
    beside it on the first frame."""
    agree = np.zeros(len(parts), dtype=bool)
    for i, vote, _ in _votes(image, parts, corner, AGREEMENT + 1.0):
        agree[i] = np.linalg.norm(vote - corner) <= AGREEMENT
    return agree


def match_parts(image: np.ndarray, parts: list[Part], guess: np.ndarray, radius: float) -> Match | None:
    """The body's corner where most of its parts agree: each part found within ``radius``
    [px] of its place for ``guess`` (row, column) [px] with a correlation of at least
    :data:`PART_CORRELATION` votes for a corner; the largest group of votes within
    :data:`AGREEMENT` of one of them gives the mean corner, if it has at least
    :data:`MIN_VOTES` and two of them share less than half their pixels (two parts that
    are mostly one can be fooled together). None when too few parts agree."""
    found = _votes(image, parts, guess, radius)
    if len(found) < MIN_VOTES:
        return None
    votes = np.array([v for _, v, _ in found])
    scores = np.array([s for _, _, s in found])
    near = np.linalg.norm(votes[:, None, :] - votes[None, :, :], axis=2) <= AGREEMENT
    agree = near[int(np.argmax(near.sum(axis=1) + 1e-3 * scores))]
    voters = [parts[i] for (i, _, _), a in zip(found, agree, strict=True) if a]
    if len(voters) < MIN_VOTES or not any(_apart(a, b) for a in voters for b in voters):
        return None
    return Match(votes[agree].mean(axis=0), float(scores[agree].mean()), len(voters))


__all__ = [
    "Match",
    "Part",
    "agreeing",
    "match_parts",
    "match_template",
    "noise_level",
    "parts_of",
    "subpixel",
]
