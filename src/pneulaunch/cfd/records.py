"""Reading the records of the case's function objects (``postProcessing/NAME/START/FILE``):
plain text rows of a time and numbers or "(x y z)" vectors.

A solver start writes its records into a folder named by its start time. When that folder
already holds the file (a run that went back to a written time it had started from, as the
coupled release does when its last written time before breakaway is 0), OpenFOAM v1912 writes
the new pass as ``FILE_<start time>`` beside it (``functionObjects::writeFile::createFile``).
Each pass supersedes what earlier passes recorded after its own start: those rows belong to a
run that was abandoned (the held stage stopped past breakaway, a run stopped and resumed).
:func:`passes` lists the passes in the order they ran, :func:`merged_rows` applies that rule.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

SAME_TIME = 1e-12  # [s] records closer than this are the same time


def _numbers(line: str) -> list[float] | None:
    """The numbers of a record line, vectors "(x y z)" flattened; None for a broken line."""
    try:
        return [float(v) for v in line.replace("(", " ").replace(")", " ").split()]
    except ValueError:
        return None


def passes(case: Path, pattern: str) -> list[tuple[float, Path]]:
    """A function object's files, one per solver pass, as (start time [s], file) in the order
    the passes ran: by start time, and within one start folder the first pass's ``FILE``
    before the later ``FILE_<time>``. ``pattern`` is ``NAME/*/FILE`` (``FILE`` with or
    without a ``.dat``)."""
    head, _, file = pattern.rpartition("/")
    stem, dot, ext = file.partition(".")
    own = re.compile(rf"^{re.escape(stem)}(_[-+.0-9eE]+)?{re.escape(dot + ext)}$")
    found = []
    for path in (case / "postProcessing").glob(f"{head}/{stem}*{dot}{ext}"):
        match = own.match(path.name)
        if match is None:
            continue
        try:
            start = float(path.parent.name)
        except ValueError:
            continue
        found.append((start, 1 if match.group(1) else 0, path))
    return [(start, path) for start, _, path in sorted(found, key=lambda f: (f[0], f[1]))]


def _rows(path: Path) -> Iterator[list[float]]:
    """The complete numeric rows of a record file (comments and a half-written last line
    skipped)."""
    for line in path.read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        numbers = _numbers(line)
        if numbers is not None:
            yield numbers


def merged_rows(
    case: Path, pattern: str, keep: Callable[[list[float]], bool]
) -> tuple[list[float], list[list[float]]]:
    """The rows of every pass of ``pattern`` that ``keep`` accepts (a complete row), each
    pass dropping the rows of earlier passes after its start: (sorted times, rows)."""
    rows: dict[float, list[float]] = {}
    for start, path in passes(case, pattern):
        rows = {t: row for t, row in rows.items() if t <= start + SAME_TIME}
        for numbers in _rows(path):
            if keep(numbers):
                rows[numbers[0]] = numbers
    times = sorted(rows)
    return times, [rows[t] for t in times]


def records(case: Path, pattern: str, columns: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(time, values) of a function object's records, ``postProcessing/PATTERN``, over its
    passes (:func:`merged_rows`). Vectors "(x y z)" count as three columns; ``columns`` is how
    many numbers to keep after the time."""
    times, rows = merged_rows(case, pattern, lambda numbers: len(numbers) >= 1 + columns)
    values = np.array([row[1 : 1 + columns] for row in rows]).reshape(len(times), columns)
    return np.array(times), values


def force_bins(case: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ``sealForce`` record in full: times [s], the radial bins' centres [m] and the axial
    force on each bin at each time [N, wedge] (bins of the ``body`` patch by face-centre radius)."""
    files = passes(case, "sealForce/*/forceBin.dat")
    if not files:
        return np.zeros(0), np.zeros(0), np.zeros((0, 0))
    header = files[0][1].read_text().split("\n# Time", 1)[0]
    centres = np.array([float(v) for v in re.search(r"# y co-ords\s*:\s*(.*)", header).group(1).split()])
    width = 1 + 9 * len(centres)  # time, then total, pressure, viscous (x y z) per bin
    times, rows = merged_rows(case, "sealForce/*/forceBin.dat", lambda numbers: len(numbers) == width)
    forces = np.array([np.asarray(row[1:]).reshape(-1, 9)[:, 0] for row in rows])
    return np.array(times), centres, forces.reshape(len(times), len(centres))
