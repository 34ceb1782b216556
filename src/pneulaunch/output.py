"""Output folders written safely: one run at a time per folder, every file whole or not at all.

A run that writes into a folder holds :func:`writing` on it: a lock file
(``.pneulaunch.lock``, by filelock) that a second run meets and refuses at once with a one-line
:class:`OutputBusyError`. Every file is written to a temporary file of a unique name in the same
folder and renamed into place (:func:`write_text`, :func:`write_with`), so a reader never sees a
torn file and two writers never share a temporary name.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

LOCK_NAME = ".pneulaunch.lock"
_LOCKS: dict[Path, object] = {}  # one FileLock per folder in this process: it is reentrant


class OutputBusyError(RuntimeError):
    """Another run is writing into the output folder."""


@contextlib.contextmanager
def writing(folder: str | Path) -> Iterator[Path]:
    """Hold the output ``folder`` (created if needed) for this run; raise :class:`OutputBusyError`
    at once if another run holds it. Nested holds in one process are fine."""
    from filelock import FileLock, Timeout

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    key = folder.resolve()
    lock = _LOCKS.setdefault(key, FileLock(key / LOCK_NAME))
    try:
        lock.acquire(timeout=0)  # type: ignore[attr-defined]
    except Timeout:
        raise OutputBusyError(
            f"{folder}: another pneulaunch run is writing there (it holds {folder / LOCK_NAME}); "
            "wait for it or choose another folder"
        ) from None
    try:
        yield folder
    finally:
        lock.release()  # type: ignore[attr-defined]


def write_with(path: str | Path, writer: Callable[[Path], object]) -> Path:
    """Let ``writer(temporary_path)`` write the file, then rename it to ``path`` (atomic)."""
    path = Path(path)
    # the final suffix last: writers such as matplotlib pick the format by it
    handle, temporary = tempfile.mkstemp(
        dir=path.parent, prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}"
    )
    os.close(handle)
    try:
        writer(Path(temporary))
        os.chmod(temporary, 0o666 & ~_umask())  # mkstemp makes 0600; a written file is 0644-like
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return write_with(path, lambda temporary: temporary.write_text(text, encoding="utf-8"))


def write_json(path: str | Path, data: Any) -> Path:
    """Write JSON-ready ``data`` (no NaN: see :func:`pneulaunch.summary.json_safe`) indented,
    atomically."""
    import json

    return write_text(path, json.dumps(data, indent=2, allow_nan=False) + "\n")


def write_csv(path: str | Path, frame: Any) -> Path:
    """A pandas table as CSV (10 significant digits, no index), atomically."""
    return write_with(path, lambda temporary: frame.to_csv(temporary, index=False, float_format="%.10g"))


__all__ = ["LOCK_NAME", "OutputBusyError", "write_csv", "write_json", "write_text", "write_with", "writing"]
