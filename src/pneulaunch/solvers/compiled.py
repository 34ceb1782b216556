"""Compiled (numba) mirrors of the physics, model, events and summary modules, from the same source.

One place per law: the batch solver does not re-implement the physics, the events or the
summary's peak rule. Each function of ``pneulaunch.physics.*``, ``pneulaunch.model``,
``pneulaunch.events`` and ``pneulaunch.summary`` is copied with a namespace in which every
reference to another of these functions (or modules) points at its compiled twin, and
compiled with ``numba.njit``; only what the kernel calls is ever compiled (functions that build
dictionaries or records stay Python). Compilation is lazy (first call) and cached on disk, in a folder
named after a hash of the sources, so that an edit to any physics module invalidates every
cached function that inlines it (numba's own cache only watches the caller's file).

Each **part set** (:class:`pneulaunch.parts.PartSet`) gets its own twins: the switches of the
parts a launch does not use are set off in their namespaces, so numba prunes those branches
before it types them (docs/architecture.md, "Parts"). The paper's ideal-air-water launch compiles
no real gas, gas dynamics, heat or blow-by; its stages loop over the 14 core states only. Each
set is compiled when first used and cached in a folder of its own (numba's cache key knows
neither globals nor switches).

numba is imported only here, so the reference solver and the CLI never pay for it, except for a
launch with the gas-dynamic air ahead, whose derivative the reference solver takes from here.
"""

from __future__ import annotations

import contextlib
import hashlib
import inspect
import os
import types
from collections.abc import Iterator
from functools import cache
from pathlib import Path
from typing import Any

from numba.np.unsafe.ndarray import to_fixed_tuple

from pneulaunch import events, model, notices, parts, summary, thermo
from pneulaunch.physics import (
    ahead,
    cylinder,
    environment,
    gas,
    heat,
    realgas,
    realgas_energy,
    robot,
    tube,
    valve,
)

SOURCE_MODULES = (
    parts,
    gas,
    realgas,
    realgas_energy,
    valve,
    cylinder,
    tube,
    robot,
    environment,
    heat,
    ahead,
    thermo,
    model,
    events,
    summary,
)
N_SCALARS = parts.N_SCALARS
KERNEL_MODULE = "pneulaunch.solvers._kernel"
SOLVER_MODULES = (
    "pneulaunch.solvers.steps",
    "pneulaunch.solvers.integrand",
    KERNEL_MODULE,
    "pneulaunch.solvers.explicit",
)  # compiled after the model, in order
# Options of every compiled function. error_model="numpy": a division by zero gives inf or NaN
# (which the integrator rejects as a failed step) instead of the cost of Python's zero check.
JIT_OPTIONS = {"error_model": "numpy"}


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


def _row_values(row: Any) -> Any:
    """:func:`pneulaunch.model.row_values` compiled: a tuple whose length numba knows."""
    return to_fixed_tuple(row, N_SCALARS)


def compiled_modules(part_set: parts.PartSet = parts.ALL_PARTS) -> dict[str, types.ModuleType]:
    """Compiled twins of :data:`SOURCE_MODULES` and the solver modules, by module name, with the
    switches of ``part_set`` (:mod:`pneulaunch.parts`): numba prunes the branches of the parts
    that are off before it types them, so that a launch compiles and carries only the parts it
    uses. One set of twins per part set, made when first asked for, cached on disk apart.

    For example ``compiled_modules(parts.in_use(p))["pneulaunch.model"].evaluate``. A function
    with the attribute ``parallel = True`` is compiled with numba's ``parallel=True`` (prange).
    """
    return _compiled(part_set)


def part_set_folder(part_set: parts.PartSet) -> Path:
    """The cache folder of a part set's compiled functions: named after a hash of the sources
    and the part set's key."""
    import importlib

    solvers = tuple(importlib.import_module(name) for name in SOLVER_MODULES)
    unowned = importlib.import_module("pneulaunch.solvers._unowned")
    this = importlib.import_module(__name__)  # how the twins are made is part of their code
    return cache_folder() / source_hash((*solvers, unowned, this)) / part_set.key


_READY: set[tuple[parts.PartSet, str]] = set()  # (part set, kernel entry) this process has run


def kernel_cached(part_set: parts.PartSet, entry: str = "integrate_rows") -> bool:
    """Whether the batch kernel's ``entry`` (``integrate_rows`` or ``integrate_rows_serial``)
    of ``part_set`` is in the disk cache (its first call loads it in about a second instead of
    compiling it)."""
    try:
        return any(part_set_folder(part_set).rglob(f"_kernel.{entry}__*.nbi"))
    except OSError:
        return False


@contextlib.contextmanager
def first_call(part_set: parts.PartSet, entry: str = "integrate_rows") -> Iterator[None]:
    """Around a call of the batch kernel's ``entry``: the first in this process of one that is
    not cached compiles it, under the :data:`pneulaunch.notices.COMPILE_NOTICE` (if one is
    installed)."""
    key = (part_set, entry)
    if key in _READY or not notices.COMPILE_NOTICE or kernel_cached(part_set, entry):
        _READY.add(key)
        yield
        return
    with notices.COMPILE_NOTICE[0](part_set):
        yield
    _READY.add(key)


@contextlib.contextmanager
def numba_cache(part_set: parts.PartSet) -> Iterator[bool]:
    """numba's cache pointed at the part set's folder while functions are made inside (numba
    reads ``config.CACHE_DIR`` as each is decorated), and back after; yields whether caching is
    possible (False without a writable folder: compile every time)."""
    import numba

    previous = numba.config.CACHE_DIR
    try:
        folder = part_set_folder(part_set)
        folder.mkdir(parents=True, exist_ok=True)
        numba.config.CACHE_DIR = str(folder)
        writable = os.access(folder, os.W_OK)
    except OSError:
        writable = False
    try:
        yield writable
    finally:
        numba.config.CACHE_DIR = previous


@cache
def _compiled(part_set: parts.PartSet) -> dict[str, types.ModuleType]:
    import importlib

    import numba

    solvers = tuple(importlib.import_module(name) for name in SOLVER_MODULES)
    with numba_cache(part_set) as writable:
        return _twins((*SOURCE_MODULES, *solvers), part_set, writable, numba)


def _twin_tag(part_set: parts.PartSet) -> str:
    """The suffix of the qualified names of a part set's twins, e.g. ``parts_0100000000``.

    numba names a compiled function, and the environment that holds its constants (array
    descriptors among them), after its qualified name and a counter of the process that compiled
    it. Twins of two part sets compiled by two processes could then share a name when both are
    loaded from the cache into a third, and the second's environment replaced the first's: a
    segfault or "'descr' is NULL" on the first's next call (tests/solvers/test_compiled_cache.py).
    The part set in the name keeps every twin's name its own.
    """
    return "parts_" + "".join("1" if on else "0" for on in part_set.on)


def _twins(
    modules: tuple[types.ModuleType, ...], part_set: parts.PartSet, cache: bool, numba: Any
) -> dict[str, types.ModuleType]:
    """The twins of ``modules``: each function copied with a namespace of its own, in which the
    part set's switches are set and every reference to another of these functions (or modules)
    points at its compiled twin."""
    switches = part_set.switches()
    switches["LOOPED_STATES"] = parts.looped_states(part_set)
    tag = _twin_tag(part_set)
    twins: dict[str, types.ModuleType] = {}
    namespaces: dict[str, dict[str, Any]] = {}
    jitted: dict[int, Any] = {}  # id(original function) -> compiled twin
    for module in modules:
        twin = types.ModuleType(module.__name__ + "._compiled")
        namespace = dict(vars(module))
        namespace.update({name: value for name, value in switches.items() if name in namespace})
        for name, value in namespace.items():  # constants (M_B, TABLE, ...) read as module.NAME
            if not name.startswith("__"):
                setattr(twin, name, value)
        for name, value in vars(module).items():
            if inspect.isfunction(value) and value.__module__ == module.__name__:
                copy = types.FunctionType(
                    value.__code__, namespace, name, value.__defaults__, value.__closure__
                )
                copy.__qualname__ = f"{value.__qualname__}__{tag}"  # see _twin_tag
                copy.__module__ = module.__name__
                parallel = bool(getattr(value, "parallel", False))
                inline = "always" if name in getattr(module, "INLINED", ()) else "never"
                compiled = numba.njit(cache=cache, parallel=parallel, inline=inline, **JIT_OPTIONS)(copy)
                setattr(twin, name, compiled)
                jitted[id(value)] = compiled
        twins[module.__name__] = twin
        namespaces[module.__name__] = namespace
    row_values = types.FunctionType(_row_values.__code__, _row_values.__globals__, "_row_values")
    row_values.__qualname__ = f"_row_values__{tag}"
    jitted[id(model.row_values)] = numba.njit(cache=cache, inline="always", **JIT_OPTIONS)(row_values)
    setattr(twins[model.__name__], "row_values", jitted[id(model.row_values)])  # noqa: B010
    # point every reference at the twins: imported functions and module aliases alike
    for namespace in namespaces.values():
        for name, value in list(namespace.items()):
            if id(value) in jitted:
                namespace[name] = jitted[id(value)]
            elif isinstance(value, types.ModuleType) and value.__name__ in twins:
                namespace[name] = twins[value.__name__]
    return twins
