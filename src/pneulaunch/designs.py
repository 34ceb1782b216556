"""Designs by config key on top of a config: the config-facing side of the batch solver.

``simulate_batch(config, {"cylinder.pressure": [...], "valve.area": [...]})`` evaluates one
design per row on top of a base config and returns their summaries, a
:class:`~pneulaunch.solvers.batch.BatchResult`; :mod:`pneulaunch.solvers.batch` runs the
parameter rows built here through the compiled kernel.

Any numeric config key can be varied. Each key is resolved once (:class:`DesignSpace`): a key
that maps one to one onto a model parameter (:data:`DIRECT_KEYS`) and, on this config, moves no
other parameter of the parts in use (:func:`_moves_alone`) becomes a column of the parameter
rows, its values written straight in as floats (a real gas's cylinder keys with each design's
charge checked and found on its table, :meth:`DesignSpace._charges`); any other key becomes the
path of its value in the config's mapping, and each design gets a config of its own, built
from the base mapping with the values set at their paths
(:func:`pneulaunch.overrides.with_values`, nothing parsed) and validated (about 0.15 ms each).
Designs that fail validation come back with the outcome ``invalid`` and their error message.

A caller that evaluates many batches of the same keys (an optimizer) builds one
:class:`DesignSpace` and calls its :meth:`~DesignSpace.simulate` for each: the base config is
resolved to model parameters once.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from pneulaunch import parts
from pneulaunch.config import LaunchConfig, parse_config
from pneulaunch.errors import ConfigError
from pneulaunch.gastables import GasTable, charge_pressure
from pneulaunch.keys import unit_of
from pneulaunch.model import LaunchParameters, parameters_to_row
from pneulaunch.overrides import with_values
from pneulaunch.parameters import parameters_from_config
from pneulaunch.solvers.batch import (
    DEFAULT_ATOL,
    DEFAULT_RTOL,
    FIELD_INDEX,
    BatchResult,
    simulate_rows,
    tables_of,
)

# config key -> LaunchParameters field, for keys that enter the model unchanged
DIRECT_KEYS: dict[str, str] = {
    "cylinder.pressure": "cylinder_pressure",
    "cylinder.volume": "cylinder_volume",
    "cylinder.temperature": "initial_temperature",
    "cylinder.fill_mass": "fill_mass",
    "valve.area": "valve_area",
    "valve.opening_time": "opening_time",
    "valve.discharge_coefficient": "discharge_coefficient",
    "valve.closing_time": "closing_time",
    "tube.length": "tube_length",
    "tube.dead_volume": "dead_volume",
    "robot.drag_coefficient": "drag_coefficient",
    "robot.thrust_efficiency": "thrust_efficiency",
}
Designs = Mapping[str, Sequence[float] | np.ndarray]


@dataclass(frozen=True)
class DesignKey:
    """A config key resolved on a config: the path of its value in the config's mapping and,
    for a key written straight into the parameter rows, its column there (else None: each
    design is a validated config)."""

    key: str
    path: tuple[str, str]
    column: int | None

    @property
    def direct(self) -> bool:
        return self.column is not None


def resolve_key(config: LaunchConfig, key: str, params: LaunchParameters | None = None) -> DesignKey:
    """``key`` resolved on ``config``; raises :class:`ConfigError` if it is not a config key.

    A key of :data:`DIRECT_KEYS` is written straight into the rows only where, on this config,
    its value moves its own parameter alone (:func:`_moves_alone`): ``tube.length`` with the
    refined resistance also moves where the slug shelters the head, ``cylinder.volume`` with a
    heat model the bottle's wall area; such keys take the validated path, a config per design.
    ``params``: the config's parameters, where the caller has them already.
    """
    table, _, name = key.partition(".")
    if key in DIRECT_KEYS and not _table_closing(config, key) and _moves_alone(config, key, params):
        return DesignKey(key, (table, name), FIELD_INDEX[DIRECT_KEYS[key]])
    unit_of(key)  # raises "KEY: not a config key"
    return DesignKey(key, (table, name), None)


# Columns a direct key may move besides its own: the kernel reads the charge from fill_mass where
# it is given (thermo.initial_charge), and the real gas's pressure is found per design (_charges).
_CHARGE_COLUMNS = {FIELD_INDEX["cylinder_pressure"], FIELD_INDEX["fill_mass"]}


def _moves_alone(config: LaunchConfig, key: str, params: LaunchParameters | None = None) -> bool:
    """Whether a 5 % change of ``key`` on ``config`` changes, of the parameters the config's
    parts use (:data:`pneulaunch.parts.PARAMETER_PART`), its own and no other (cylinder keys:
    the charge's too). A probe that fails validation (a value with no room above it) leaves the
    key direct: its dependents are found by the rule."""
    column = FIELD_INDEX[DIRECT_KEYS[key]]
    params = parameters_from_config(config) if params is None else params
    base = parameters_to_row(params)
    value = float(base[column])
    if not math.isfinite(value) or value == 0.0:
        return True
    table, _, name = key.partition(".")
    try:
        probe = parse_config(with_values(config.to_dict(), {(table, name): value * 1.05}))
    except ConfigError:
        return True
    moved = parameters_to_row(parameters_from_config(probe))
    used = {part.name for part in parts.PARTS if part.on(params)}
    allowed = {column} | (_CHARGE_COLUMNS if table == "cylinder" else set())
    changed = np.flatnonzero((moved != base) & ~(np.isnan(moved) & np.isnan(base)))
    return all(i in allowed or parts.PARAMETER_PART[LaunchParameters._fields[i]] not in used for i in changed)


def _table_closing(config: LaunchConfig, key: str) -> bool:
    """closing_time with a table law is a validation error, so it takes the validated path."""
    return key == "valve.closing_time" and config.valve.opening_law == "table"


_FILL_MASS = FIELD_INDEX["fill_mass"]
_PRESSURE = FIELD_INDEX["cylinder_pressure"]
_TEMPERATURE = FIELD_INDEX["initial_temperature"]
_VOLUME = FIELD_INDEX["cylinder_volume"]
_AMBIENT = FIELD_INDEX["ambient_pressure"]


class DesignSpace:
    """A base config and the keys varied on it, resolved once: the base model parameters (their
    row and shared tables) and each key's column or path (:func:`resolve_key`)."""

    def __init__(self, config: LaunchConfig, keys: Iterable[str]) -> None:
        self.config = config
        self.base: LaunchParameters = parameters_from_config(config)
        self.keys = tuple(resolve_key(config, key, self.base) for key in dict.fromkeys(keys))
        self.base_row = parameters_to_row(self.base)
        self.tables = tables_of(self.base)
        self._data: dict[str, Any] | None = None

    @property
    def data(self) -> dict[str, Any]:
        """The base config's mapping (built on first use; read only)."""
        if self._data is None:
            self._data = self.config.to_dict()
        return self._data

    def columns(self, designs: Designs) -> tuple[dict[str, np.ndarray], int]:
        """The designs as float columns by key, and their number; raises :class:`ConfigError`
        for keys other than this space's or columns of different lengths."""
        if set(designs) != {k.key for k in self.keys}:
            raise ConfigError(
                f"designs: keys {sorted(designs)} are not those of the design space, "
                f"{sorted(k.key for k in self.keys)}"
            )
        columns = {key: np.atleast_1d(np.asarray(values, dtype=float)) for key, values in designs.items()}
        sizes = {len(v) for v in columns.values()}
        if len(sizes) > 1:
            raise ConfigError(f"designs: all columns must have the same length, got {sorted(sizes)}")
        return columns, sizes.pop() if sizes else 1

    def rows(
        self, designs: Designs, *, check_ranges: bool = True
    ) -> tuple[np.ndarray, np.ndarray, dict[int, str]]:
        """Model parameter rows of the designs: (rows, valid mask, errors of invalid designs by
        index). ``check_ranges=False`` skips the validation of the direct columns (for a caller,
        such as an optimizer, that keeps every value inside bounds it has validated)."""
        return self._rows(*self.columns(designs), check_ranges)

    def _rows(
        self, columns: dict[str, np.ndarray], n: int, check_ranges: bool
    ) -> tuple[np.ndarray, np.ndarray, dict[int, str]]:
        rows = np.tile(self.base_row, (n, 1))
        valid = np.ones(n, dtype=bool)
        errors: dict[int, str] = {}
        for key in self.keys:
            if key.direct:
                values = columns[key.key]
                if check_ranges:
                    for i, message in self._invalid_rows(key, values).items():
                        valid[i] = False
                        errors.setdefault(i, message)
                rows[:, key.column] = values
                if key.key == "cylinder.pressure":  # it replaces a base fill mass (overrides.ALTERNATIVES)
                    rows[:, _FILL_MASS] = 0.0
        real = self.config.cylinder.gas_model == "real"  # the ideal gas's charges: intervals
        if real and any(key.direct and key.path[0] == "cylinder" for key in self.keys):
            self._charges(rows, valid, errors)
        indirect = [key for key in self.keys if not key.direct]
        if indirect:
            ordered = [*indirect, *(key for key in self.keys if key.direct)]
            for i in range(n):
                values = {key.path: float(columns[key.key][i]) for key in ordered}
                try:
                    design = parse_config(with_values(self.data, values))
                except ConfigError as error:
                    valid[i] = False
                    errors[i] = str(error)
                    continue
                rows[i] = parameters_to_row(parameters_from_config(design))
        return rows, valid, errors

    def _charges(self, rows: np.ndarray, valid: np.ndarray, errors: dict[int, str]) -> None:
        """Each valid design's initial cylinder pressure of a real gas, found as the config finds
        it (:func:`pneulaunch.gastables.charge_pressure`, on its table: its allowed charges are
        not an interval), written into its row; a charge it refuses marks the design invalid with
        the config's message."""
        c = self.config.cylinder
        table = GasTable(self.base.gas_grid, self.base.gas_props, self.base.gas_sat)
        for i in np.flatnonzero(valid):
            row = rows[i]
            fill = float(row[_FILL_MASS])
            given = (None, fill) if fill > 0.0 else (float(row[_PRESSURE]), None)
            try:
                row[_PRESSURE] = charge_pressure(
                    c.gas, table, *given, float(row[_TEMPERATURE]), float(row[_VOLUME]), float(row[_AMBIENT])
                )
            except ValueError as error:
                valid[i] = False
                errors.setdefault(int(i), str(error))  # the config's own message

    def _invalid_rows(self, key: DesignKey, values: np.ndarray) -> dict[int, str]:
        """The rows of a directly written column that fail validation, with the reason of each.

        Every field's allowed set is an interval, so valid extremes mean a valid column (two
        validations); otherwise each row is validated.
        """
        try:
            for value in (float(np.min(values)), float(np.max(values))):
                parse_config(with_values(self.data, {key.path: value}))
            return {}
        except ConfigError:
            pass
        errors = {}
        for i, value in enumerate(values):
            try:
                parse_config(with_values(self.data, {key.path: float(value)}))
            except ConfigError as error:
                errors[i] = str(error)
        return errors

    def simulate(
        self,
        designs: Designs,
        *,
        rtol: float = DEFAULT_RTOL,
        atol: float = DEFAULT_ATOL,
        max_time: float | None = None,
        check_ranges: bool = True,
        figures: Iterable[str] | None = None,
    ) -> BatchResult:
        """:func:`simulate_batch` of ``designs`` (their keys are this space's) on its config."""
        columns, n = self.columns(designs)
        rows, valid, errors = self._rows(columns, n, check_ranges)
        return simulate_rows(
            rows,
            self.tables,
            max_time=self.config.solver.max_time if max_time is None else max_time,
            valid=valid,
            designs=columns,
            errors=errors,
            rtol=rtol,
            atol=atol,
            figures=figures,
        )


def parameter_rows(
    config: LaunchConfig, designs: Designs, *, check_ranges: bool = True
) -> tuple[np.ndarray, np.ndarray, LaunchParameters, dict[int, str]]:
    """Model parameter rows for each design on top of ``config``.

    Returns (rows, valid mask, base parameters, errors of invalid designs by index): a design
    that fails validation is marked invalid with its reason, row by row. Raises
    :class:`ConfigError` for an unknown key or columns of different lengths;
    ``check_ranges=False`` skips the validation of the direct columns (for a caller, such as an
    optimizer, that keeps every value inside bounds it has validated).
    """
    space = DesignSpace(config, designs)
    rows, valid, errors = space.rows(designs, check_ranges=check_ranges)
    return rows, valid, space.base, errors


def simulate_batch(
    config: LaunchConfig,
    designs: Designs | None = None,
    *,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    max_time: float | None = None,
    check_ranges: bool = True,
    figures: Iterable[str] | None = None,
) -> BatchResult:
    """Evaluate many designs at once with the compiled solver.

    ``designs`` maps config keys (``"cylinder.pressure"``) to equal-length arrays in SI units;
    with none, the base config alone is evaluated. ``rtol``/``atol`` as in ``[solver]`` (the
    defaults give exit velocity and time within 1e-6 of the reference); ``max_time``
    defaults to the config's ``solver.max_time``. ``figures`` names the summary keys wanted
    (default every one; see :func:`~pneulaunch.solvers.batch.simulate_rows`).
    """
    designs = designs or {}
    return DesignSpace(config, designs).simulate(
        designs, rtol=rtol, atol=atol, max_time=max_time, check_ranges=check_ranges, figures=figures
    )


def warm_up(config: LaunchConfig) -> float:
    """Load (or compile, the first time) the compiled kernel by running ``config``; returns the
    wall time [s]."""
    import time

    start = time.perf_counter()
    simulate_batch(config)
    return time.perf_counter() - start


__all__ = [
    "DIRECT_KEYS",
    "DesignKey",
    "DesignSpace",
    "parameter_rows",
    "resolve_key",
    "simulate_batch",
    "warm_up",
]
