"""The fast path: many designs in one call, compiled with numba, summaries only.

``simulate_batch(config, {"cylinder.pressure": [...], "valve.area": [...]})`` evaluates one
design per row on top of a base config and returns their summaries. It integrates exactly the
model the reference solver integrates (the same functions, compiled: see
:mod:`pneulaunch.solvers.compiled`), with its own event-locating Dormand-Prince integrator
(:mod:`pneulaunch.solvers._kernel`) running designs in parallel, and the same event table
(:mod:`pneulaunch.events`) and summary (:func:`pneulaunch.summary.summarize`). Agreement with
the reference over 3 x 1,000 random designs: outcomes and event sequences identical, exit
velocity within 1.9e-4 relative, exit time within 7e-6, medians 5e-8 (``docs/physics.md``;
``tests/solvers/test_batch.py`` checks 1e-3).

Any numeric config key can be varied. Keys that map one to one onto a model parameter
(:data:`DIRECT_KEYS`) are written straight into the parameter rows; the others rebuild and
validate a config per design (about 0.15 ms each), and designs that fail validation come back
with the outcome ``invalid`` and their error message.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from pneulaunch import events
from pneulaunch.config import LaunchConfig, apply_overrides, parse_config
from pneulaunch.errors import ConfigError
from pneulaunch.events import Event
from pneulaunch.model import LaunchParameters, parameters_from_row, parameters_to_row
from pneulaunch.parameters import parameters_from_config
from pneulaunch.summary import (
    OUTCOME_NAMES,
    RunRecord,
    coast_inputs,
    limit_names,
    phase_names,
    summarize,
)

if TYPE_CHECKING:
    import pandas as pd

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
OUTCOMES = (*OUTCOME_NAMES, "invalid")
INVALID = len(OUTCOME_NAMES)

# The envelope over which the batch solver is checked against the reference (SI): wide
# around the minirobot launcher, through every regime (stalls, stick-slip, deep launches).
VALIDATION_BOUNDS: dict[str, tuple[float, float]] = {
    "cylinder.pressure": (0.8e6, 5e6),
    "cylinder.volume": (5e-3, 60e-3),
    "valve.area": (1e-5, 4e-4),
    "valve.opening_time": (1e-3, 0.1),
    "valve.discharge_coefficient": (0.4, 0.9),
    "tube.dead_volume": (5e-4, 2e-2),
    "robot.mass": (1.0, 20.0),
    "robot.seal_friction": (0.0, 2000.0),
    "environment.depth": (0.0, 30.0),
    "leakage.gap_flow_coefficient": (0.0, 1.0),
}


def random_designs(
    n: int, seed: int, bounds: Mapping[str, tuple[float, float]] | None = None
) -> dict[str, np.ndarray]:
    """``n`` designs drawn uniformly within ``bounds`` (default :data:`VALIDATION_BOUNDS`)."""
    rng = np.random.default_rng(seed)
    return {key: rng.uniform(low, high, n) for key, (low, high) in (bounds or VALIDATION_BOUNDS).items()}


DEFAULT_RTOL = 1e-7
DEFAULT_ATOL = 1e-7


@dataclass
class BatchResult:
    """Summaries of a batch of designs; arrays in design order, SI units.

    The figures are those of :func:`pneulaunch.summary.summarize`, the same as a single run's
    summary: ``exit_time_s`` and ``exit_velocity_m_s`` are NaN where the robot did not exit (see
    ``outcome``); ``figures`` holds every one of them by its summary key (the energies and
    efficiencies too); ``errors`` holds the validation message of each ``invalid`` design;
    :meth:`events` gives a design's event sequence.
    """

    designs: dict[str, np.ndarray]
    outcome: np.ndarray  # str: exited | stalled | failed | gas_limit | invalid
    exit_time_s: np.ndarray
    exit_velocity_m_s: np.ndarray
    peak_acceleration_m_s2: np.ndarray
    peak_tube_pressure_pa: np.ndarray
    cylinder_pressure_at_exit_pa: np.ndarray
    final_cylinder_pressure_pa: np.ndarray
    gas_used_kg: np.ndarray
    start_time_s: np.ndarray
    final_time_s: np.ndarray
    final_displacement_m: np.ndarray
    rhs_evaluations: np.ndarray
    errors: dict[int, str] = field(default_factory=dict)
    peak_tube_temperature_k: np.ndarray | None = None
    figures: dict[str, np.ndarray] = field(default_factory=dict, repr=False)  # every summarize key
    raw: np.ndarray | None = field(default=None, repr=False)  # the kernel's rows (events)
    parameters: np.ndarray | None = field(default=None, repr=False)  # the designs' parameter rows
    tables: tuple[np.ndarray, ...] | None = field(default=None, repr=False)
    gas_limit: np.ndarray | None = None  # str or None: the real-gas limit a design reached
    cylinder_phase_at_exit: np.ndarray | None = None  # str or None (did not exit)

    @property
    def exited(self) -> np.ndarray:
        """Boolean mask of the designs whose robot left the tube."""
        return self.outcome == "exited"

    def __len__(self) -> int:
        return len(self.outcome)

    def events(self, index: int) -> list[Event]:
        """The events of design ``index`` in time order, as the reference solver reports them
        (the first :data:`~pneulaunch.solvers._kernel.MAX_LOGGED` located ones)."""
        from pneulaunch.solvers._kernel import EVENT_LOG, N_EVENTS

        if self.raw is None or self.parameters is None or self.tables is None:
            return []
        row = self.raw[index]
        if not np.isfinite(row[N_EVENTS]):
            return []
        count = min(int(row[N_EVENTS]), (row.size - EVENT_LOG) // 3)
        log = row[EVENT_LOG : EVENT_LOG + 3 * count].reshape(count, 3)
        located = [(int(kind), float(time), float(x)) for kind, time, x in log]
        p = parameters_from_row(self.parameters[index], *self.tables)
        return events.sequence(located, p, float(self.final_time_s[index]))

    def to_dataframe(self) -> pd.DataFrame:
        """One row per design: the design variables, then the summary columns."""
        import pandas as pd

        columns: dict[str, Any] = dict(self.designs)
        for name in SUMMARY_COLUMNS:
            columns[name] = getattr(self, name)
        columns["gas_limit"] = self.gas_limit
        columns["cylinder_phase_at_exit"] = self.cylinder_phase_at_exit
        for name, values in self.figures.items():
            columns.setdefault(name, values)
        return pd.DataFrame(columns)


SUMMARY_COLUMNS = (
    "outcome",
    "exit_time_s",
    "exit_velocity_m_s",
    "peak_acceleration_m_s2",
    "peak_tube_pressure_pa",
    "cylinder_pressure_at_exit_pa",
    "final_cylinder_pressure_pa",
    "gas_used_kg",
    "start_time_s",
    "final_time_s",
    "final_displacement_m",
    "rhs_evaluations",
)


def run_rows(
    rows: np.ndarray, tables: tuple[np.ndarray, ...], rtol: float, atol: float, max_time: float
) -> np.ndarray:
    """The kernel's rows (record, evaluations, events) of designs given as parameter rows, on
    the kernel compiled for the parts they use (:func:`pneulaunch.parts.masks_of_rows`)."""
    from pneulaunch import parts
    from pneulaunch.solvers.compiled import compiled_modules

    masks = parts.masks_of_rows(rows, tables)
    kernel = compiled_modules(parts.part_set(masks))["pneulaunch.solvers._kernel"]
    return kernel.integrate_rows(rows, masks, tables, rtol, atol, max_time)


def warm_up(config: LaunchConfig) -> float:
    """Load (or compile, the first time) the compiled kernel by running ``config``; returns the
    wall time [s]."""
    import time

    start = time.perf_counter()
    simulate_batch(config)
    return time.perf_counter() - start


def _invalid_rows(base: dict[str, Any], key: str, values: np.ndarray) -> dict[int, str]:
    """The rows of a directly written column that fail validation, with the reason of each.

    Every field's allowed set is an interval, so valid extremes mean a valid column (two
    validations); otherwise each row is validated.
    """
    try:
        for value in (float(np.min(values)), float(np.max(values))):
            parse_config(apply_overrides(base, [f"{key}={value!r}"]))
        return {}
    except ConfigError:
        pass
    errors = {}
    for i, value in enumerate(values):
        try:
            parse_config(apply_overrides(base, [f"{key}={float(value)!r}"]))
        except ConfigError as error:
            errors[i] = str(error)
    return errors


def parameter_rows(
    config: LaunchConfig,
    designs: Mapping[str, Sequence[float] | np.ndarray],
    *,
    check_ranges: bool = True,
) -> tuple[np.ndarray, np.ndarray, LaunchParameters, dict[int, str]]:
    """Model parameter rows for each design on top of ``config``.

    Returns (rows, valid mask, base parameters, errors of invalid designs by index): a design
    that fails validation is marked invalid with its reason, row by row. Raises
    :class:`ConfigError` for an unknown key or columns of different lengths;
    ``check_ranges=False`` skips the validation of the direct columns (for a caller, such as an
    optimizer, that keeps every value inside bounds it has validated).
    """
    base = parameters_from_config(config)
    columns = {key: np.atleast_1d(np.asarray(values, dtype=float)) for key, values in designs.items()}
    sizes = {len(v) for v in columns.values()}
    if len(sizes) > 1:
        raise ConfigError(f"designs: all columns must have the same length, got {sorted(sizes)}")
    n = sizes.pop() if sizes else 1
    rows = np.tile(parameters_to_row(base), (n, 1))
    valid = np.ones(n, dtype=bool)
    errors: dict[int, str] = {}
    fields = list(LaunchParameters._fields)
    indirect = [
        k for k in columns if k not in DIRECT_KEYS or _table_closing(config, k) or _real_state(config, k)
    ]
    base_data = config.to_dict() if indirect or check_ranges else {}
    for key, values in columns.items():
        if key not in indirect:
            if check_ranges:
                for i, message in _invalid_rows(base_data, key, values).items():
                    valid[i] = False
                    errors.setdefault(i, message)
            rows[:, fields.index(DIRECT_KEYS[key])] = values
            if key == "cylinder.pressure":  # it replaces a base fill mass (overrides.ALTERNATIVES)
                rows[:, fields.index("fill_mass")] = 0.0
    if indirect:
        _check_keys_exist(indirect)
        for i in range(n):
            overrides = [f"{key}={float(columns[key][i])!r}" for key in indirect]
            overrides += [f"{key}={float(columns[key][i])!r}" for key in columns if key not in indirect]
            try:
                design = parse_config(apply_overrides(base_data, overrides))
            except ConfigError as error:
                valid[i] = False
                errors[i] = str(error)
                continue
            rows[i] = parameters_to_row(parameters_from_config(design))
    return rows, valid, base, errors


def _real_state(config: LaunchConfig, key: str) -> bool:
    """A real gas's allowed charges are not an interval (a pressure range can hold the saturation
    pressure, which is refused), so its cylinder keys take the validated path, row by row."""
    return config.cylinder.gas_model == "real" and key.startswith("cylinder.")


def _table_closing(config: LaunchConfig, key: str) -> bool:
    """closing_time with a table law is a validation error, so it takes the validated path."""
    return key == "valve.closing_time" and config.valve.opening_law == "table"


def _check_keys_exist(keys: list[str]) -> None:
    from pneulaunch.config import unit_of

    for key in keys:
        unit_of(key)  # raises "KEY: not a config key"


def simulate_batch(
    config: LaunchConfig,
    designs: Mapping[str, Sequence[float] | np.ndarray] | None = None,
    *,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    max_time: float | None = None,
    check_ranges: bool = True,
) -> BatchResult:
    """Evaluate many designs at once with the compiled solver.

    ``designs`` maps config keys (``"cylinder.pressure"``) to equal-length arrays in SI units;
    with none, the base config alone is evaluated. ``rtol``/``atol`` as in ``[solver]`` (the
    defaults give exit velocity and time within 1e-6 of the reference); ``max_time``
    defaults to the config's ``solver.max_time``.
    """
    from pneulaunch.solvers._kernel import N_COLUMNS, RHS_EVALUATIONS

    designs = designs or {}
    rows, valid, base, errors = parameter_rows(config, designs, check_ranges=check_ranges)
    horizon = config.solver.max_time if max_time is None else max_time
    raw = np.full((len(rows), N_COLUMNS), np.nan)
    if valid.any():
        raw[valid] = run_rows(np.ascontiguousarray(rows[valid]), _tables(base), rtol, atol, horizon)
    codes = np.where(valid, np.nan_to_num(raw[:, 0], nan=INVALID), INVALID).astype(int)
    record = RunRecord(*(raw[:, i] for i in range(len(RunRecord._fields))))
    fields = LaunchParameters._fields
    column = {name: rows[:, fields.index(name)] for name in fields[: len(rows[0])]}
    with np.errstate(all="ignore"):  # invalid rows hold NaN
        figures = summarize(record, column["robot_mass"], column["ambient_pressure"], coast_inputs(column))
    n = len(rows)
    designs_out = {k: np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy() for k, v in designs.items()}
    return BatchResult(
        designs=designs_out,
        outcome=np.array(OUTCOMES, dtype=object)[codes],
        exit_time_s=figures["exit_time_s"],
        exit_velocity_m_s=figures["exit_velocity_m_s"],
        peak_acceleration_m_s2=figures["peak_acceleration_m_s2"],
        peak_tube_pressure_pa=figures["peak_tube_pressure_pa"],
        cylinder_pressure_at_exit_pa=figures["cylinder_pressure_at_exit_pa"],
        final_cylinder_pressure_pa=figures["final_cylinder_pressure_pa"],
        gas_used_kg=figures["gas_used_kg"],
        start_time_s=figures["start_time_s"],
        final_time_s=figures["final_time_s"],
        final_displacement_m=figures["final_displacement_m"],
        rhs_evaluations=raw[:, RHS_EVALUATIONS],
        errors=errors,
        peak_tube_temperature_k=figures["peak_tube_temperature_k"],
        figures=figures,
        raw=raw,
        parameters=rows,
        tables=_tables(base),
        gas_limit=limit_names(record),
        cylinder_phase_at_exit=phase_names(record),
    )


def _tables(p: LaunchParameters) -> tuple[np.ndarray, ...]:
    """The arrays the designs share: the valve table's two and the real gas's three."""
    return (p.table_time, p.table_fraction, p.gas_grid, p.gas_props, p.gas_sat)


def compare_with_reference(config: LaunchConfig, designs: Mapping[str, np.ndarray]) -> dict[str, Any]:
    """Evaluate ``designs`` with both paths and report their agreement and speed.

    Returns the number of designs and of exits, outcome mismatches (and their indices), the
    largest and median relative errors of exit velocity and exit time, and the wall time per
    design of each path [us]. The reference runs without dense histories.
    """
    import time

    from pneulaunch.solvers.reference import simulate

    n = len(next(iter(designs.values())))
    start = time.perf_counter()
    batch = simulate_batch(config, designs)
    batch_time = time.perf_counter() - start

    data = config.to_dict()
    data["solver"]["output_interval"] = config.solver.max_time  # summaries only
    outcomes = np.empty(n, dtype=object)
    v_ref, t_ref = np.full(n, np.nan), np.full(n, np.nan)
    start = time.perf_counter()
    for i in range(n):
        overrides = [f"{key}={float(values[i])!r}" for key, values in designs.items()]
        try:
            result = simulate(parse_config(apply_overrides(data, overrides)))
        except ConfigError:
            outcomes[i] = "invalid"
            continue
        outcomes[i] = str(result.outcome)
        if result.exited:
            v_ref[i] = result.summary["exit_velocity_m_s"]
            t_ref[i] = result.summary["exit_time_s"]
    reference_time = time.perf_counter() - start
    same = outcomes == batch.outcome
    both = (outcomes == "exited") & batch.exited
    dv = np.abs(batch.exit_velocity_m_s[both] / v_ref[both] - 1)
    dt = np.abs(batch.exit_time_s[both] / t_ref[both] - 1)
    return {
        "designs": n,
        "exited": int(both.sum()),
        "outcome_mismatches": int((~same).sum()),
        "max_rel_error_exit_velocity": float(dv.max()) if dv.size else 0.0,
        "max_rel_error_exit_time": float(dt.max()) if dt.size else 0.0,
        "median_rel_error_exit_velocity": float(np.median(dv)) if dv.size else 0.0,
        "batch_us_per_design": batch_time / n * 1e6,
        "reference_us_per_design": reference_time / n * 1e6,
        "mismatch_indices": np.flatnonzero(~same).tolist(),
    }
