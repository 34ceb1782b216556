"""Compiled (numba) mirrors of the physics, model, events and summary modules, from the same source.

One place per law: the batch solver does not re-implement the physics, the events or the
summary's peak rule. Each function of ``pneulaunch.physics.*``, ``pneulaunch.model``,
``pneulaunch.events`` and ``pneulaunch.summary`` is copied with a namespace in which every
reference to another of these functions (or modules) points at its compiled twin, and
compiled with ``numba.njit``; only what the kernel calls is ever compiled (functions that build
dictionaries or records stay Python). Compilation is lazy (first call) and cached on disk, in a folder
named after a hash of the sources, so that an edit to any physics module invalidates every
cached function that inlines it (numba's own cache only watches the caller's file).

numba is imported only here, so the reference solver and the CLI never pay for it, except for a
launch with the gas-dynamic air ahead, whose derivative the reference solver takes from here.
"""

from __future__ import annotations

import hashlib
import inspect
import os
import types
from functools import lru_cache
from pathlib import Path
from typing import Any

from pneulaunch import events, model, summary, thermo
from pneulaunch.physics import ahead, cylinder, environment, gas, heat, realgas, robot, tube, valve

SOURCE_MODULES = (
    gas, realgas, valve, cylinder, tube, robot, environment, heat, ahead, thermo, model, events, summary
)  # fmt: skip
KERNEL_MODULE = "pneulaunch.solvers._kernel"


def source_hash(extra: tuple[types.ModuleType, ...] = ()) -> str:
    """A short hash of the source files of the compiled modules (the cache key)."""
    digest = hashlib.sha256()
    for module in (*SOURCE_MODULES, *extra):
        digest.update(Path(inspect.getfile(module)).read_bytes())
    return digest.hexdigest()[:16]


def cache_folder() -> Path:
    """Where compiled functions are cached: $PNEULAUNCH_CACHE_DIR or the user cache folder."""
    root = os.environ.get("PNEULAUNCH_CACHE_DIR")
    if root:
        return Path(root)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "pneulaunch" / "numba"


@lru_cache(maxsize=1)
def compiled_modules() -> dict[str, types.ModuleType]:
    """Compiled twins of :data:`SOURCE_MODULES` and the batch kernel, by module name.

    For example ``compiled_modules()["pneulaunch.model"].evaluate``. A function with the
    attribute ``parallel = True`` is compiled with numba's ``parallel=True`` (prange).
    """
    import importlib

    import numba

    kernel = importlib.import_module(KERNEL_MODULE)
    modules = (*SOURCE_MODULES, kernel)
    folder = cache_folder() / source_hash((kernel, importlib.import_module("pneulaunch.solvers._unowned")))
    try:
        folder.mkdir(parents=True, exist_ok=True)
        numba.config.CACHE_DIR = str(folder)
        cache = True
    except OSError:  # no writable cache: compile every time
        cache = False

    twins: dict[str, types.ModuleType] = {}
    namespaces: dict[str, dict[str, Any]] = {}
    jitted: dict[int, Any] = {}  # id(original function) -> compiled twin
    for module in modules:
        twin = types.ModuleType(module.__name__ + "._compiled")
        namespace = dict(vars(module))
        for name, value in namespace.items():  # constants (M_B, TABLE, ...) read as module.NAME
            if not name.startswith("__"):
                setattr(twin, name, value)
        for name, value in vars(module).items():
            if inspect.isfunction(value) and value.__module__ == module.__name__:
                copy = types.FunctionType(
                    value.__code__, namespace, name, value.__defaults__, value.__closure__
                )
                copy.__qualname__ = value.__qualname__
                copy.__module__ = module.__name__
                parallel = bool(getattr(value, "parallel", False))
                inline = "always" if name in getattr(module, "INLINED", ()) else "never"
                compiled = numba.njit(cache=cache, parallel=parallel, inline=inline)(copy)
                setattr(twin, name, compiled)
                jitted[id(value)] = compiled
        twins[module.__name__] = twin
        namespaces[module.__name__] = namespace
    # point every reference at the twins: imported functions and module aliases alike
    for namespace in namespaces.values():
        for name, value in list(namespace.items()):
            if id(value) in jitted:
                namespace[name] = jitted[id(value)]
            elif isinstance(value, types.ModuleType) and value.__name__ in twins:
                namespace[name] = twins[value.__name__]
    return twins
