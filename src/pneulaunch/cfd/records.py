"""Reading the records of the case's function objects (``postProcessing/NAME/START/FILE``, one
folder per solver start): plain text rows of a time and numbers or "(x y z)" vectors."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np


def _numbers(line: str) -> list[float] | None:
    """The numbers of a record line, vectors "(x y z)" flattened; None for a broken line."""
    try:
        return [float(v) for v in line.replace("(", " ").replace(")", " ").split()]
    except ValueError:
        return None


def _restarts(case: Path, pattern: str) -> list[Path]:
    """A function object's files, one per solver start, in the order of their start times."""
    return sorted((case / "postProcessing").glob(pattern), key=lambda p: float(p.parent.name))


def records(case: Path, pattern: str, columns: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(time, values) of a function object's records, ``postProcessing/PATTERN`` (one file per
    restart, in a folder named by its start time; a restart's later record wins). Vectors
    "(x y z)" count as three columns; ``columns`` is how many numbers to keep after the time."""
    rows: dict[float, list[float]] = {}
    for path in _restarts(case, pattern):
        for line in path.read_text().splitlines():
            if line.startswith("#") or not line.strip():
                continue
            numbers = _numbers(line)
            if numbers is None or len(numbers) < 1 + columns:
                continue  # a line the solver is still writing
            rows[numbers[0]] = numbers[1 : 1 + columns]
    times = np.array(sorted(rows))
    return times, np.array([rows[t] for t in times]).reshape(len(times), columns)


def force_bins(case: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ``sealForce`` record in full: times [s], the radial bins' centres [m] and the axial
    force on each bin at each time [N, wedge] (bins of the ``body`` patch by face-centre radius)."""
    files = sorted(
        (case / "postProcessing").glob("sealForce/*/forceBin.dat"), key=lambda p: float(p.parent.name)
    )
    if not files:
        return np.zeros(0), np.zeros(0), np.zeros((0, 0))
    header = files[0].read_text().split("\n# Time", 1)[0]
    centres = np.array([float(v) for v in re.search(r"# y co-ords\s*:\s*(.*)", header).group(1).split()])
    rows: dict[float, np.ndarray] = {}
    for path in files:
        for line in path.read_text().splitlines():
            if line.startswith("#") or not line.strip():
                continue
            numbers = _numbers(line)
            if numbers is None or len(numbers) != 1 + 9 * len(centres):
                continue  # a line the solver is still writing
            rows[numbers[0]] = np.asarray(numbers[1:]).reshape(-1, 9)[:, 0]  # total, pressure, viscous
    times = np.array(sorted(rows))
    return times, centres, np.array([rows[t] for t in times])
