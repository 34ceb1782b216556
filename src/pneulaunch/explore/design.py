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
from collections import OrderedDict
from collections.abc import Callable
from typing import Any, NamedTuple

from pneulaunch import keys
from pneulaunch.config import LaunchConfig, parse_config
from pneulaunch.errors import CancelledError, ConfigError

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

    CACHE = 64  # launches kept, the least recently used dropped first
    POINTS = 300  # the histories' points drawn over a launch as long as the base design's

    def __init__(self, base: LaunchConfig) -> None:
        self.base = base
        self.fields = fields(base)
        self.start = initial_values(base)
        self._launches: OrderedDict[tuple[tuple[str, str], ...], tuple[Built, Any]] = OrderedDict()
        self.solving = threading.Lock()  # held while a reference launch runs (launch)
        self._guard = threading.Lock()  # over the tickets
        self._tickets: dict[str, int] = {}  # page -> the number of its newest run
        self.superseded = 0  # runs stopped because their page asked for a newer one
        self._interval: float | None = None  # the drawn histories' spacing (display_interval)
        self._ready: set[Any] = set()  # part sets whose compiled model is ready (warm)
        self._warming: set[Any] = set()  # part sets being compiled or loaded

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

    def display_interval(self) -> float:
        """The spacing of the histories the page draws [s]: the base design's launch (its
        final time) in :data:`POINTS` steps, never finer than the config's
        ``solver.output_interval``. The summary does not depend on it (the peaks come from the
        integrator's own steps); sampling 2,000 points through the model took longer than the
        launch, and the browser's redraw grows with them. Launched once, on first use."""
        if self._interval is None:
            from pneulaunch.simulation import simulate

            final = simulate(self.base).summary["final_time_s"]
            self._interval = max(self.base.solver.output_interval, final / self.POINTS)
        return self._interval

    def shown(self, config: LaunchConfig) -> LaunchConfig:
        """``config`` as the page launches it: the histories at :meth:`display_interval`, and
        the model's compiled code (``solver.model_code``, the same figures) once its part set is
        compiled (:meth:`warm`); the TOML and the report keep the design's own."""
        update: dict[str, Any] = {"output_interval": self.display_interval()}
        if self.warm(config):
            update["model_code"] = "compiled"
        return config.model_copy(update={"solver": config.solver.model_copy(update=update)})

    def warm(self, config: LaunchConfig) -> bool:
        """Whether the model's compiled code for ``config``'s part set is ready; if not, it is
        made in a thread of its own (loaded from the disk cache in about 2 s, or compiled once,
        about 15 s), while the page's launches run the Python functions. The warm-up's launch
        is a millisecond of scipy's RK45 (pure Python: safe beside another thread's LSODA). A
        real gas and the gas-dynamic column run compiled whatever ``model_code`` says (their
        launch compiles them, in the solver's lock): nothing to warm."""
        from pneulaunch import parts, thermo
        from pneulaunch.parameters import ahead_model, parameters_from_config

        params = parameters_from_config(config)
        part_set = parts.in_use(params)
        with self._guard:
            if thermo.is_real(params) or ahead_model(config) == "gas_dynamic":
                self._ready.add(part_set)
            if part_set in self._ready:
                return True
            if part_set in self._warming:
                return False
            self._warming.add(part_set)
        short = {"model_code": "compiled", "method": "RK45", "max_time": 1e-3, "output_interval": 1e-4}
        brief = config.model_copy(update={"solver": config.solver.model_copy(update=short)})
        threading.Thread(target=self._warm_up, args=(brief, part_set), daemon=True).start()
        return False

    def _warm_up(self, config: LaunchConfig, part_set: Any) -> None:
        from pneulaunch.simulation import simulate

        try:
            simulate(config).histories["time"]  # the histories' table compiled too
        except Exception:  # a design the compiled code cannot run: its launches stay in Python
            return
        with self._guard:
            self._ready.add(part_set)

    def ticket(self, page: str) -> Callable[[], bool]:
        """A new run for the browser page ``page``: a callable that answers True once the page
        has asked for a newer run (the superseded one then stops, see :meth:`launch`)."""
        with self._guard:
            number = self._tickets[page] = self._tickets.get(page, 0) + 1
        return lambda: self._tickets.get(page) != number

    def launch(
        self, values: dict[str, str], cancelled: Callable[[], bool] | None = None
    ) -> tuple[Built, Any]:
        """(the built design, its :func:`pneulaunch.simulate` result or None if it has errors).

        One launch at a time: the server answers each browser in a thread of its own, and
        scipy's LSODA was not thread-safe before scipy 1.17 (its Fortran common blocks). A run
        whose ``cancelled`` (:meth:`ticket`) answers True, waiting or running, stops with
        :class:`~pneulaunch.errors.CancelledError` and frees the solver for the newer one."""
        from pneulaunch.simulation import simulate

        frozen = tuple(sorted(values.items()))
        with self.solving:
            if frozen in self._launches:
                self._launches.move_to_end(frozen)
                return self._launches[frozen]
            built = self.build(values)
            try:
                if cancelled is not None and cancelled():
                    raise CancelledError("superseded before it started")
                result = None if built.config is None else simulate(self.shown(built.config), cancelled)
            except CancelledError:
                self.superseded += 1
                raise
            self._launches[frozen] = built, result
            if len(self._launches) > self.CACHE:
                self._launches.popitem(last=False)
            return built, result

    def sweep(self, values: dict[str, str], key: str, points: int = 50) -> Any:
        """A 1-D sweep of the numeric ``key`` over its slider's range around a design, on the
        batch solver (:func:`pneulaunch.simulate_batch`): (the values [SI], the batch result)."""
        from pneulaunch.designs import simulate_batch

        config = self._swept(values)
        grid = self.grid(key, config, points)
        return grid, simulate_batch(config, {key: grid}, check_ranges=False)

    def map(self, values: dict[str, str], key: str, other: str, points: int = 21) -> Any:
        """A 2-D map of two numeric keys over their sliders' ranges, ``points`` x ``points``
        designs on the batch solver: (``key``'s values, ``other``'s [SI], the batch result of
        the designs in the order ``key`` slowest)."""
        import numpy as np

        from pneulaunch.designs import simulate_batch

        if key == other:
            raise ConfigError(f"{other}: choose a second key other than {key}")
        config = self._swept(values)
        first, second = self.grid(key, config, points), self.grid(other, config, points)
        x, y = np.meshgrid(first, second, indexing="ij")
        return first, second, simulate_batch(config, {key: x.ravel(), other: y.ravel()}, check_ranges=False)

    def _swept(self, values: dict[str, str]) -> LaunchConfig:
        built = self.build(values)
        if built.config is None:
            raise ConfigError("the design has errors: mend them before sweeping it")
        return built.config

    def grid(self, key: str, config: LaunchConfig, points: int) -> Any:
        """``points`` values of the numeric ``key`` over its slider's range [SI]."""
        import numpy as np

        field = next((f for group in self.fields.values() for f in group if f.key == key), None)
        if field is None or field.kind != "number":
            raise ConfigError(f"{key}: not a numeric key of the design")
        low, high = field.bounds or _range(key, self.value(key, config)) or (0.0, 1.0)
        return np.linspace(low, high, points)
