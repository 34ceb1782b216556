"""The errors a user can meet, kept apart so that every layer can raise them without importing
the layers that define the inputs (presets, config, parameters)."""

from __future__ import annotations

import importlib
from types import ModuleType


class ConfigError(ValueError):
    """Invalid launch configuration; the message is one line: ``key: what is allowed``."""


class CancelledError(Exception):
    """A launch stopped by its caller before it ended (``simulate(config, cancelled=...)``):
    not an outcome of the launch, so no result is made of it."""


class MissingExtraError(ModuleNotFoundError):
    """An optional dependency is not installed; the message is one line naming the extra."""


# The optional dependencies, by module: (the package to install, the extra of pyproject.toml
# that brings it). Everything else the package needs is a core dependency.
EXTRAS: dict[str, tuple[str, str]] = {
    "foamlib": ("foamlib", "cfd"),
    "cv2": ("OpenCV (opencv-python-headless)", "video"),
    "openpyxl": ("openpyxl", "excel"),
    "distributed": ("dask.distributed", "cluster"),
    "dask_jobqueue": ("dask-jobqueue", "cluster"),
    "playwright": ("playwright", "browser"),
    "dash": ("dash", "explore"),
}


def require(module: str, what: str) -> ModuleType:
    """Import the optional dependency ``module`` (a key of :data:`EXTRAS`) for ``what`` (e.g.
    "video tracking"), or raise :class:`MissingExtraError` naming the extra to install.

    >>> require("json", "reading JSON").__name__  # any importable module passes through
    'json'
    """
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as error:
        if error.name != module.split(".")[0]:
            raise  # the module is there but something it imports is missing: not ours to rename
        package, extra = EXTRAS.get(module, (module, ""))
        install = f"pip install 'pneulaunch[{extra}]'" if extra else f"pip install {package}"
        raise MissingExtraError(f"{what} needs {package}, which is not installed: {install}") from None


__all__ = ["EXTRAS", "ConfigError", "MissingExtraError", "require"]
