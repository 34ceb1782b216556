"""The fast path: many designs in one call, compiled with numba, summaries only.

This module takes designs as model parameter rows (one :class:`~pneulaunch.model.LaunchParameters`
per row, written by :func:`~pneulaunch.model.parameters_to_row`), runs them through the compiled
kernel (:func:`run_rows`, the one place the kernel is called) and summarizes them into a
:class:`BatchResult` (:func:`simulate_rows`); it reads no config. Designs by config key
(``simulate_batch(config, {"cylinder.pressure": [...], "valve.area": [...]})``) are
:mod:`pneulaunch.designs`, which builds the rows and validates them.

The kernel integrates exactly the model the reference solver integrates (the same functions,
compiled: see :mod:`pneulaunch.solvers.compiled`), with its own event-locating Dormand-Prince
integrator (:mod:`pneulaunch.solvers._kernel`) running designs in parallel, and the same event
table (:mod:`pneulaunch.events`) and summary (:func:`pneulaunch.summary.summarize`). Agreement
with the reference over 3 x 1,000 random designs: outcomes and event sequences identical, exit
velocity within 1.9e-4 relative, exit time within 7e-6, medians 5e-8 (``docs/physics.md``;
``tests/solvers/test_batch.py`` checks 1e-3).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from pneulaunch import events
from pneulaunch.events import Event
from pneulaunch.model import LaunchParameters, parameters_from_row
from pneulaunch.summary import (
    COAST_KEYS,
    FIGURE_KEYS,
    OUTCOME_NAMES,
    RunRecord,
    coast_inputs,
    limit_names,
    phase_names,
    summarize,
)

if TYPE_CHECKING:
    import pandas as pd

OUTCOMES = (*OUTCOME_NAMES, "invalid")
INVALID = len(OUTCOME_NAMES)
DEFAULT_RTOL = 1e-7
DEFAULT_ATOL = 1e-7
# the two summary keys that are names, not numbers (None where they do not apply)
TEXT_FIGURES = ("gas_limit", "cylinder_phase_at_exit")


def _serial_below(default: int = 200) -> int:
    """$PNEULAUNCH_SERIAL_BELOW, or ``default``."""
    text = os.environ.get("PNEULAUNCH_SERIAL_BELOW", "").strip()
    try:
        return int(text) if text else default
    except ValueError:
        raise ValueError(f"PNEULAUNCH_SERIAL_BELOW: give a number of designs, got {text!r}") from None


# Below this many designs a batch runs on one thread ($PNEULAUNCH_SERIAL_BELOW; 0: never): on
# a shared machine a second thread that is not scheduled makes each call of a small batch wait
# for it, and its spinning slows the caller between calls; an optimizer's populations of 50 ran
# 1.4x faster on one thread there, a study's chunks of 10^4 keep every core (docs/performance.md).
SERIAL_BELOW = _serial_below()


@dataclass
class BatchResult:
    """Summaries of a batch of designs; arrays in design order, SI units.

    The figures are those of :func:`pneulaunch.summary.summarize`, the same as a single run's
    summary: ``exit_time_s`` and ``exit_velocity_m_s`` are NaN where the robot did not exit (see
    ``outcome``); ``figures`` holds every one of them by its summary key (the energies and
    efficiencies too), or those asked for (``figures=`` of :func:`simulate_rows`), the
    attributes of the others being None; ``errors`` holds the validation message of each
    ``invalid`` design; :meth:`events` gives a design's event sequence.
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
        final_time = self.raw[index, RunRecord._fields.index("final_time")]
        return events.sequence(located, p, float(final_time))

    def to_dataframe(self) -> pd.DataFrame:
        """One row per design: the design variables, then the summary columns (those computed)."""
        import pandas as pd

        columns: dict[str, Any] = dict(self.designs)
        for name in SUMMARY_COLUMNS:
            if getattr(self, name) is not None:
                columns[name] = getattr(self, name)
        for name in TEXT_FIGURES:
            if getattr(self, name) is not None:
                columns[name] = getattr(self, name)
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
_NAMED_FIGURES = (*SUMMARY_COLUMNS[1:-1], "peak_tube_temperature_k")  # BatchResult's figure attributes
FIELD_INDEX = {name: i for i, name in enumerate(LaunchParameters._fields)}


def run_rows(
    rows: np.ndarray, tables: tuple[np.ndarray, ...], rtol: float, atol: float, max_time: float
) -> np.ndarray:
    """The kernel's output rows for parameter ``rows`` (C-contiguous) sharing ``tables``
    (:func:`tables_of`): every call of the compiled kernel goes through here. A batch below
    :data:`SERIAL_BELOW` designs runs one design after another (the kernel's
    ``integrate_rows_serial``, compiled apart), a larger one in parallel, on the kernel
    compiled for the parts the rows use (:func:`pneulaunch.parts.masks_of_rows`,
    :func:`pneulaunch.solvers.compiled.compiled_modules`)."""
    from pneulaunch import parts
    from pneulaunch.solvers.compiled import first_call

    masks = parts.masks_of_rows(rows, tables)
    part_set = parts.part_set(masks)
    entry = kernel_entry(len(rows))
    with first_call(part_set, entry):
        return getattr(_kernel(part_set), entry)(rows, masks, tables, rtol, atol, max_time)


def _kernel(part_set: Any) -> Any:
    """The batch kernel compiled for ``part_set`` (a :class:`pneulaunch.parts.PartSet`)."""
    from pneulaunch.solvers.compiled import compiled_modules

    return compiled_modules(part_set)["pneulaunch.solvers._kernel"]


def kernel_entry(designs: int) -> str:
    """The kernel function for a batch of ``designs``: ``integrate_rows_serial`` below
    :data:`SERIAL_BELOW` (one thread: on a shared machine the threads' wake-up and spin cost more
    than they give a small batch, docs/performance.md), else ``integrate_rows`` (numba's threads)."""
    return "integrate_rows_serial" if designs < SERIAL_BELOW else "integrate_rows"


def tables_of(p: LaunchParameters) -> tuple[np.ndarray, ...]:
    """The arrays the designs share: the valve table's two and the real gas's three."""
    return (p.table_time, p.table_fraction, p.gas_grid, p.gas_props, p.gas_sat)


class _Columns(Mapping[str, np.ndarray]):
    """The parameter rows' columns by :class:`LaunchParameters` field name, read when asked."""

    def __init__(self, rows: np.ndarray) -> None:
        self.rows = rows

    def __getitem__(self, name: str) -> np.ndarray:
        return self.rows[:, FIELD_INDEX[name]]

    def __iter__(self) -> Iterator[str]:
        return iter(LaunchParameters._fields[: self.rows.shape[1]])

    def __len__(self) -> int:
        return self.rows.shape[1]


def check_figures(figures: Iterable[str] | None) -> tuple[str, ...] | None:
    """The summary keys asked for, checked (None: every one)."""
    if figures is None:
        return None
    wanted = tuple(dict.fromkeys(figures))
    unknown = [key for key in wanted if key not in FIGURE_KEYS and key not in TEXT_FIGURES]
    if unknown:
        raise ValueError(f"figures: not summary figures of a batch: {', '.join(unknown)}")
    return wanted


def simulate_rows(
    rows: np.ndarray,
    tables: tuple[np.ndarray, ...],
    *,
    max_time: float,
    valid: np.ndarray | None = None,
    designs: Mapping[str, np.ndarray] | None = None,
    errors: dict[int, str] | None = None,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    figures: Iterable[str] | None = None,
) -> BatchResult:
    """Integrate the parameter ``rows`` marked ``valid`` (default all; the others come back
    ``invalid``, with their ``errors``) and summarize them.

    ``designs`` (config key -> values) is carried into the result; ``figures`` names the
    summary keys to compute (:data:`~pneulaunch.summary.FIGURE_KEYS` and
    :data:`TEXT_FIGURES`; default every one): a caller that reads a few figures of many small
    batches (an optimizer) skips the rest, the coast's closed forms above all.
    """
    from pneulaunch.solvers._kernel import N_COLUMNS, RHS_EVALUATIONS

    wanted = check_figures(figures)
    n = len(rows)
    valid = np.ones(n, dtype=bool) if valid is None else valid
    raw = np.full((n, N_COLUMNS), np.nan)
    if valid.all():
        raw[:] = run_rows(np.ascontiguousarray(rows), tables, rtol, atol, max_time)
    elif valid.any():
        raw[valid] = run_rows(np.ascontiguousarray(rows[valid]), tables, rtol, atol, max_time)
    codes = np.where(valid, np.nan_to_num(raw[:, 0], nan=INVALID), INVALID).astype(int)
    record = RunRecord(*(raw[:, i] for i in range(len(RunRecord._fields))))
    column = _Columns(rows)
    numeric = [key for key in wanted if key not in TEXT_FIGURES] if wanted is not None else None
    coast = coast_inputs(column) if numeric is None or any(k in COAST_KEYS for k in numeric) else None
    with np.errstate(all="ignore"):  # invalid rows hold NaN
        summary = summarize(record, column["robot_mass"], column["ambient_pressure"], coast, numeric)
    text = TEXT_FIGURES if wanted is None else [key for key in wanted if key in TEXT_FIGURES]
    return BatchResult(
        designs={key: _column(values, n) for key, values in (designs or {}).items()},
        outcome=np.array(OUTCOMES, dtype=object)[codes],
        rhs_evaluations=raw[:, RHS_EVALUATIONS],
        errors=dict(errors or {}),
        figures=summary,
        raw=raw,
        parameters=rows,
        tables=tables,
        gas_limit=limit_names(record) if "gas_limit" in text else None,
        cylinder_phase_at_exit=phase_names(record) if "cylinder_phase_at_exit" in text else None,
        **{name: summary.get(name) for name in _NAMED_FIGURES},
    )


def _column(values: Any, n: int) -> np.ndarray:
    """A copy of a design column as ``n`` floats (a scalar repeated)."""
    values = np.asarray(values, dtype=float)
    return values.copy() if values.shape == (n,) else np.broadcast_to(values, (n,)).copy()


_MOVED = ("simulate_batch", "warm_up", "parameter_rows", "DIRECT_KEYS")  # to pneulaunch.designs


def __getattr__(name: str) -> Any:
    """The config-facing names that moved to :mod:`pneulaunch.designs`, for scripts that import
    them from here (``from pneulaunch.solvers.batch import simulate_batch``)."""
    if name in _MOVED:
        from pneulaunch import designs

        return getattr(designs, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
