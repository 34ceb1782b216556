"""``--set table.key=value`` overrides: parsing them and applying them to a config mapping."""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from typing import Any

from pneulaunch.errors import ConfigError


def parse_override(assignment: str) -> tuple[list[str], Any]:
    """Split ``table.key=value`` into its key path and value.

    The key is read as a TOML key, so a quoted part keeps its dots
    (``optimize.variables."tube.length"``). The value is read as a TOML value when it is one
    (``3``, ``"2 MPa"``, ``[[0, 0], [0.02, 1]]``) and taken as a plain string otherwise
    (``2 MPa`` after the shell removed the quotes).
    """
    key, sep, raw = _split_assignment(assignment)
    if not sep or not key:
        raise ConfigError(f"--set {assignment!r}: expected KEY=VALUE, e.g. valve.area='1e-4 m^2'")
    try:
        path = _key_path(tomllib.loads(f"{key} = 0"))
    except tomllib.TOMLDecodeError:
        raise ConfigError(
            f"--set {assignment!r}: {key!r} is not a key (write table.key, quote a key with dots)"
        ) from None
    raw = raw.strip()
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return path, value


def _split_assignment(assignment: str) -> tuple[str, str, str]:
    """(key, "=", value) at the first ``=`` outside quotes."""
    quote = ""
    for i, char in enumerate(assignment):
        if quote:
            quote = "" if char == quote else quote
        elif char in "\"'":
            quote = char
        elif char == "=":
            return assignment[:i].strip(), "=", assignment[i + 1 :]
    return assignment.strip(), "", ""


def _key_path(tree: dict[str, Any]) -> list[str]:
    """The one key path of a parsed ``key = 0``."""
    path = []
    node: Any = tree
    while isinstance(node, dict):
        ((name, node),) = node.items()
        path.append(name)
    return path


# Keys that say the same thing in two ways: setting one replaces the other (a preset's cylinder
# pressure gives way to a fill mass set on the command line, and back).
ALTERNATIVES = {
    ("cylinder", "pressure"): ("cylinder", "fill_mass"),
    ("cylinder", "fill_mass"): ("cylinder", "pressure"),
    ("valve", "area"): ("valve", "diameter"),
    ("valve", "diameter"): ("valve", "area"),
}


def apply_overrides(data: dict[str, Any], assignments: list[str]) -> dict[str, Any]:
    """Return a copy of the config mapping with each ``table.key=value`` override applied
    (``cylinder.pressure`` and ``cylinder.fill_mass``, ``valve.area`` and ``valve.diameter``
    replace each other)."""
    import copy

    result = copy.deepcopy(data)
    for assignment in assignments:
        path, value = parse_override(assignment)
        _assign(result, path, value, f"--set {assignment!r}")
    return result


def with_values(data: dict[str, Any], values: Mapping[tuple[str, ...], Any]) -> dict[str, Any]:
    """A copy of the config mapping with the value at each key path (``("valve", "area")``) set,
    as it is: typed values, nothing parsed (``cylinder.pressure`` and ``cylinder.fill_mass``
    replace each other, as with :func:`apply_overrides`).

    Only the tables on the paths are copied; the rest is shared with ``data`` (cheap enough to
    build one config per design; do not modify the result in place).

    >>> base = {"valve": {"area": 1e-4, "opening_time": 0.05}, "tube": {"length": 0.8}}
    >>> with_values(base, {("valve", "area"): 2e-4})
    {'valve': {'area': 0.0002, 'opening_time': 0.05}, 'tube': {'length': 0.8}}
    >>> base["valve"]["area"]
    0.0001
    """
    result = dict(data)
    for path, value in values.items():
        _assign(result, list(path), value, ".".join(path), copy=True)
    return result


def _assign(root: dict[str, Any], path: list[str], value: Any, what: str, copy: bool = False) -> None:
    """Set ``value`` at ``path`` in ``root`` in place (``copy``: copying each table on the way
    first), and drop the key it replaces (:data:`ALTERNATIVES`)."""
    node = root
    for part in path[:-1]:
        child = node.get(part, {})
        if not isinstance(child, dict):
            raise ConfigError(f"{what}: {part} is not a table")
        if copy or part not in node:
            child = dict(child)
            node[part] = child
        node = child
    node[path[-1]] = value
    other = ALTERNATIVES.get(tuple(path))
    if other is not None and isinstance(root.get(other[0]), dict):
        table = dict(root[other[0]]) if copy else root[other[0]]
        table.pop(other[1], None)
        root[other[0]] = table
