"""The explorer's designs: the config's keys as fields, a design as the text typed in each, and
the config, launch and TOML of a design, through the library's public API only.

A design is a mapping ``key -> text`` (``{"cylinder.pressure": "19 barg", ...}``), the text as a
user types it in the config's grammar: a number with or without a unit, a gauge pressure, a
choice, ``true``/``false``, a TOML array; an empty text leaves the key to its default. The
server keeps no design: each request carries its own, so two browsers never see each other's.
"""

from __future__ import annotations

import copy
import math
import threading
import tomllib
import typing
from functools import lru_cache
from typing import Any, NamedTuple

from pneulaunch import keys
from pneulaunch.config import LaunchConfig, parse_config
from pneulaunch.errors import ConfigError

# The tables a designer moves, in the page's order (solver, coast and optimize stay as given).
TABLES = ("cylinder", "valve", "tube", "robot", "environment", "leakage", "heat_transfer")
TITLES = {"heat_transfer": "heat transfer"}


class Field(NamedTuple):
    """One input of the page."""

    key: str  # "cylinder.pressure"
    unit: str  # its SI unit, "-" for none
    kind: str  # "number", "choice", "switch" or "text"
    choices: tuple[str, ...]  # the allowed values of a choice
    description: str
    bounds: tuple[float, float] | None  # the slider's range in SI (number fields with a value)


def _choices(annotation: Any) -> tuple[str, ...]:
    """The strings of a ``Literal`` (or an optional one), else ()."""
    for arg in (annotation, *typing.get_args(annotation)):
        if typing.get_origin(arg) is typing.Literal:
            return tuple(str(a) for a in typing.get_args(arg))
    return ()


def _kind(annotation: Any) -> str:
    if _choices(annotation):
        return "choice"
    if annotation is bool:
        return "switch"
    args = set(typing.get_args(annotation)) or {annotation}
    return "number" if args <= {float, int, type(None)} else "text"


def fields(config: LaunchConfig) -> dict[str, list[Field]]:
    """The page's inputs by table: every key of :data:`TABLES`, its unit, kind and slider range."""
    variables = _variable_bounds(config)
    out: dict[str, list[Field]] = {}
    for table in TABLES:
        model = type(getattr(config, table))
        out[table] = []
        for name, info in model.model_fields.items():
            key = f"{table}.{name}"
            kind = _kind(info.annotation)
            value = getattr(getattr(config, table), name)
            bounds = variables.get(key) or _range(key, value) if kind == "number" else None
            out[table].append(
                Field(key, keys.unit_of(key), kind, _choices(info.annotation), info.description or "", bounds)
            )
    return out


def _variable_bounds(config: LaunchConfig) -> dict[str, tuple[float, float]]:
    """[optimize.variables] in SI, where the config gives them."""
    if "variables" not in config.optimize.model_fields_set:
        return {}
    where = "optimize.variables"
    return {
        key: (keys.quantity_of(key, lo, where, config), keys.quantity_of(key, hi, where, config))
        for key, (lo, hi) in config.optimize.variables.items()
    }


def _range(key: str, value: Any) -> tuple[float, float] | None:
    """A slider's range around a value: a quarter to four times it; angles 0-90 deg; shares 0-1."""
    if not isinstance(value, int | float) or not math.isfinite(value):
        return None
    if key == "tube.elevation":
        return (0.0, math.pi / 2)
    if keys.unit_of(key) == "-" and 0.0 <= value <= 1.0:
        return (0.0, 1.0)
    if value > 0.0:
        return (value / 4.0, value * 4.0)
    return None


def initial_values(config: LaunchConfig) -> dict[str, str]:
    """The design of ``config`` as text: each key as given (units as typed), else its value."""
    values = {}
    for table in TABLES:
        for name in type(getattr(config, table)).model_fields:
            key = f"{table}.{name}"
            given = keys.given(config, key)
            values[key] = _text(given if given is not None else getattr(getattr(config, table), name), key)
    return values


def _text(value: Any, key: str) -> str:
    """A value as a user would type it (a number in SI gets its unit)."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):  # repr: the shortest text that gives the same float
        unit = keys.unit_of(key)
        return repr(value) + ("" if unit == "-" else f" {unit}")
    if isinstance(value, str):
        return value
    return _toml_value(value)


def _toml_value(value: Any) -> str:
    import tomli_w

    return tomli_w.dumps({"v": value}).split("=", 1)[1].strip()


def parse_text(text: str) -> Any:
    """A field's text as a config value: TOML (numbers, booleans, arrays, quoted strings) where it
    parses, else the text itself ("19 barg", "air"); None for an empty field."""
    text = text.strip()
    if not text:
        return None
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


class Built(NamedTuple):
    """A design made into a config: the config (None if it does not validate), each field's
    error and the design's own (a combination no single field is to blame for)."""

    config: LaunchConfig | None
    errors: dict[str, str]
    error: str


def data_of(
    base: LaunchConfig, values: dict[str, str], start: dict[str, str] | None = None
) -> dict[str, Any]:
    """The config mapping of a design: ``base``'s as given, each field that differs from
    ``base``'s own text set (an empty one removed: its default then applies), so that an
    untouched design is ``base`` itself. Keys outside :data:`TABLES` are refused."""
    data = copy.deepcopy(base.given)
    start = initial_values(base) if start is None else start  # base's own texts
    for key, text in values.items():
        if text == start.get(key):
            continue
        table, _, name = key.partition(".")
        if table not in TABLES:
            raise ConfigError(f"{key}: not a key the explorer sets")
        section = data.setdefault(table, {})
        value = parse_text(text)
        if value is None:
            section.pop(name, None)
        else:
            section[name] = value
    return data


def build(base: LaunchConfig, values: dict[str, str], start: dict[str, str] | None = None) -> Built:
    """The config of a design, or the config's one-line errors: each changed field tried alone
    on ``base`` so that its error stands next to it."""
    try:
        return Built(parse_config(data_of(base, values, start)), {}, "")
    except ConfigError as error:
        whole = str(error)
    start = initial_values(base) if start is None else start
    errors = {}
    for key, text in values.items():
        if text == start.get(key):
            continue
        try:
            parse_config(data_of(base, {key: text}, start))
        except ConfigError as error:
            errors[key] = str(error)
    return Built(None, errors, "" if errors else whole)


def to_toml(config: LaunchConfig) -> str:
    """A built design as a config file that ``pneulaunch simulate`` reproduces: its mapping as
    given (units as typed), every table of the base config with it."""
    import tomli_w

    return "# pneulaunch config written by `pneulaunch explore`\n" + tomli_w.dumps(config.given)


class Explorer:
    """The designs of one base config: built, launched and swept, the last launches kept (a
    pinned design is drawn again with every change of the current one)."""

    def __init__(self, base: LaunchConfig) -> None:
        self.base = base
        self.fields = fields(base)
        self.start = initial_values(base)
        self._launch = lru_cache(maxsize=64)(self._launch_of)
        self.solving = threading.Lock()  # held while a reference launch runs (launch)

    def value(self, key: str, config: LaunchConfig | None = None) -> Any:
        """The value of ``key`` in ``config`` (default the base) [SI]."""
        table, _, name = key.partition(".")
        return getattr(getattr(config or self.base, table), name)

    def quantity(self, key: str, text: str) -> float | None:
        """The SI value of a numeric field's text (units and gauge pressures as the config reads
        them), None where it is not one."""
        try:
            return keys.quantity_of(key, text, key, self.base)
        except (ConfigError, ValueError):
            return None

    def build(self, values: dict[str, str]) -> Built:
        return build(self.base, values, self.start)

    def launch(self, values: dict[str, str]) -> tuple[Built, Any]:
        """(the built design, its :func:`pneulaunch.simulate` result or None if it has errors).

        One launch at a time: the server answers each browser in a thread of its own, and
        scipy's LSODA was not thread-safe before scipy 1.17 (its Fortran common blocks)."""
        with self.solving:
            return self._launch(tuple(sorted(values.items())))

    def _launch_of(self, frozen: tuple[tuple[str, str], ...]) -> tuple[Built, Any]:
        from pneulaunch.simulation import simulate

        built = self.build(dict(frozen))
        return built, None if built.config is None else simulate(built.config)

    def sweep(self, values: dict[str, str], key: str, points: int = 50) -> Any:
        """A 1-D sweep of the numeric ``key`` over its slider's range around a design, on the
        batch solver (:func:`pneulaunch.simulate_batch`): (the values [SI], the batch result)."""
        import numpy as np

        from pneulaunch.designs import simulate_batch

        built = self.build(values)
        if built.config is None:
            raise ConfigError("the design has errors: mend them before sweeping it")
        field = next((f for group in self.fields.values() for f in group if f.key == key), None)
        if field is None or field.kind != "number":
            raise ConfigError(f"{key}: not a numeric key of the design")
        value = self.value(key, built.config)
        low, high = field.bounds or _range(key, value) or (0.0, 1.0)
        grid = np.linspace(low, high, points)
        return grid, simulate_batch(built.config, {key: grid}, check_ranges=False)
