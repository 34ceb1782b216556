"""The reference integrator: scipy ``solve_ivp`` with events, segment by segment.

The run is split into segments at every kink of the valve law (full opening, start and end of
closing, table points), so that the adaptive high-order method never steps across a
discontinuous derivative. Within a segment the events of :mod:`pneulaunch.events` that are
watched in the robot's present mode end it early, and :func:`pneulaunch.events.next_mode` says
what each does to the robot: at rest, the pressure force reaching the static friction starts
it; moving, the tail passing the muzzle ends the run, the velocity falling to zero stops it
(unless the pressure still beats friction), the head reaching the muzzle marks the end of the
water column ahead. The compiled batch kernel (:mod:`pneulaunch.solvers._kernel`) follows the
same table; ``tests/solvers/test_batch.py`` compares the two solvers' event sequences.

The default tolerances (rtol = atol = 1e-9 on scaled states, LSODA, which switches to a
stiff method where cylinder and tube pressures equalise) converge the exit velocity of the
``minirobot`` preset to 5e-10 relative (``tests/test_model.py``,
``test_exit_velocity_converges_to_1e6``).

The integrator is picked by the parts in use (:func:`_parts`, issue 22): every launch keeps the
configured method and the Python model, except one with the gas-dynamic air ahead, whose 120
cell states are integrated with RK45 (:data:`GAS_DYNAMIC_METHOD`, for the default LSODA) and
the compiled model, and whose column is held once it has rung down at rest while the robot is
held (``tests/solvers/test_reference_methods.py``; docs/performance.md, "Issue 22").
"""

from __future__ import annotations

import math
import time as wallclock
import types
from functools import cache
from typing import Any, NamedTuple

import numpy as np

from pneulaunch import events, model, thermo
from pneulaunch.balances import budgets
from pneulaunch.config import LaunchConfig
from pneulaunch.model import (
    DERIVED_UNITS,
    E_AHEAD_OUT,
    H_IN,
    M_AHEAD_OUT,
    M_B,
    N_BASE,
    N_SCALARS,
    STATE_NAMES,
    T_B,
    LaunchParameters,
    V,
    X,
    breakaway_margin,
    column_solved,
    cylinder_pressure,
    derivative,
    evaluate,
    gas_dynamic,
    head_to_muzzle,
    initial_state,
    n_states,
    parameters_to_row,
    state_scales,
)
from pneulaunch.parameters import parameters_from_config
from pneulaunch.physics import ahead, valve
from pneulaunch.result import Outcome, Result
from pneulaunch.summary import (
    OUTCOME_NAMES,
    PEAK_BUFFER,
    RunRecord,
    coast_inputs,
    restart_peak,
    run_summary,
    start_peak,
    track_peak,
    track_peak_where,
)

MAX_SEGMENTS = 2_000  # a robot that sticks and slips more often than this is reported stalled


def _terminal(kind: int, params: LaunchParameters) -> Any:
    def event(t: float, y: np.ndarray, *args: Any) -> float:
        return events.value(kind, t, y, params)

    event.terminal = True  # type: ignore[attr-defined]
    event.direction = 1.0  # type: ignore[attr-defined]  # every event function rises through zero
    return event


class _Peaks:
    """The summary's peaks (acceleration, tube pressure, tube temperature) of a run.

    The running peak over the accepted steps (:func:`pneulaunch.summary.track_peak`, the rule the
    batch kernel uses) says where each peak is; :meth:`refine` then reads it from the dense
    output, maximising the quantity on the interpolant between the neighbouring steps.
    """

    QUANTITIES = ("acceleration", "tube_pressure", "tube_temperature")

    def __init__(self, y: np.ndarray, params: LaunchParameters, parts: _Parts) -> None:
        self.params = params
        self.evaluate = parts.evaluate
        self.derived = parts.derived
        self.buffers = {name: np.empty(PEAK_BUFFER) for name in self.QUANTITIES}
        self.segments: list[tuple[np.ndarray, Any, bool]] = []  # step times, dense output, moving
        q = self.evaluate(0.0, y, params, False)
        for name, buffer in self.buffers.items():
            start_peak(buffer, 0.0, getattr(q, name))
        # the peak velocity by the kernel's rule over the steps, and where it was
        self.velocity = np.empty(PEAK_BUFFER)
        start_peak(self.velocity, 0.0, float(y[V]))
        self.where = np.full(2, float(y[X]))

    def restart(self, t: float, y: np.ndarray, moving: bool) -> None:
        """The robot changed mode at t: its acceleration jumps (no parabola across it)."""
        restart_peak(self.buffers["acceleration"], t, self.evaluate(t, y, self.params, moving).acceleration)

    def steps(self, times: np.ndarray, states: np.ndarray, dense: Any, moving: bool) -> None:
        """Take the accepted steps of a segment (without its first point, the last one's end)."""
        self.segments.append((times, dense, moving))
        table = self.derived(times[1:], states[:, 1:], moving)
        columns = [(self.buffers[name], table[:, DERIVED_NAMES.index(name)]) for name in self.QUANTITIES]
        for k in range(1, len(times)):
            for buffer, column in columns:
                track_peak(buffer, float(times[k]), float(column[k - 1]))
            track_peak_where(
                self.velocity, self.where, float(times[k]), float(states[V, k]), float(states[X, k])
            )

    def refine(self) -> dict[str, tuple[float, float]]:
        """(peak, time [s]) of each quantity, from the dense output around the steps' peak."""
        from scipy.optimize import minimize_scalar

        peaks = {}
        for name, buffer in self.buffers.items():
            value, when = float(buffer[6]), float(buffer[7])
            segment = next(((t, d, m) for t, d, m in self.segments if t[0] <= when <= t[-1]), None)
            if segment is None or len(segment[0]) < 2:
                peaks[name] = (value, when)
                continue
            times, dense, moving = segment
            k = int(np.searchsorted(times, when))
            lo, hi = float(times[max(k - 1, 0)]), float(times[min(k + 1, len(times) - 1)])

            def along(t: float, dense: Any = dense, moving: bool = moving, name: str = name) -> float:
                return getattr(self.evaluate(t, dense(t), self.params, moving), name)

            best = max((along(t), t) for t in (lo, hi, float(times[min(k, len(times) - 1)])))
            if hi > lo:
                found = minimize_scalar(
                    lambda t: -along(t), bounds=(lo, hi), method="bounded", options={"xatol": 1e-12 * hi}
                )
                best = max(best, (-float(found.fun), float(found.x)))
            peaks[name] = best
        return peaks


def simulate(config: LaunchConfig) -> Result:
    """Simulate one launch with the reference integrator and return its :class:`Result`.

    A launch that fails physically (the robot never leaves the tube before
    ``solver.max_time``) is a result with ``outcome == "stalled"`` and a reason, not an error;
    one that fails numerically (an input far outside the model's range) has ``"failed"`` and
    the integrator's reason, and no floating-point warnings on the way.
    """
    with np.errstate(all="ignore"):
        return _simulate(config)


def _simulate(config: LaunchConfig) -> Result:
    from scipy.integrate import solve_ivp

    started = wallclock.perf_counter()
    params = parameters_from_config(config)
    settings = config.solver
    parts = _parts(params, settings.method)
    y0 = initial_state(params)
    y = y0.copy()
    atol = settings.atol * state_scales(params)
    horizon = settings.max_time
    kinks = valve.law_breakpoints(
        params.opening_law, params.opening_time, params.closing_time, params.table_time
    )
    breakpoints = [float(b) for b in kinks if 0.0 < b < horizon] + [horizon]
    gap_open = params.gap_flow_coefficient > 0.0

    t = 0.0
    moving = False
    head_out = params.robot_length >= params.tube_length
    located: list[tuple[int, float, float]] = []  # (event, time, displacement)
    pieces: list[tuple[Any, float, float, bool]] = []  # (dense solution, t0, t1, moving)
    outcome, reason = Outcome.STALLED, ""
    peaks = _Peaks(y, params, parts)
    peak_breakaway = -math.inf
    evaluations = 0
    just_fired = -1  # the state sits on the event that ended the last segment: not watched now

    held = False  # the gas-dynamic column settled at rest while the robot is held: its rates are zero
    for _ in range(MAX_SEGMENTS):
        segment_end = next(b for b in breakpoints if b > t)
        if not moving and events.moves_at_segment_start(moving, breakaway_margin(t, y, params)):
            located.append((events.START, t, float(y[X])))  # nothing holds the robot
            moving = True
        watched = [
            kind
            for kind in range(events.N_LOCATED)
            if events.watched(kind, moving, head_out, gap_open) and kind != just_fired
        ]
        just_fired = -1
        if not np.isfinite(y).all():
            outcome, reason = (
                Outcome.FAILED,
                f"the state is not finite at t = {t:.6g} s (an input far outside the model's range?)",
            )
            break
        held = held and not moving
        watch_settling = (
            parts.held is not None and not moving and not held and column_solved(float(y[X]), params)
        )
        if watch_settling and parts.departure(y) <= settings.rtol:
            held, watch_settling = True, False
        active = parts.held if held and parts.held is not None else parts
        watchers = [_terminal(kind, params) for kind in watched]
        if watch_settling:
            watchers.append(_settled(parts.departure, settings.rtol))
        try:
            solution = solve_ivp(
                active.derivative,
                (t, segment_end),
                y,
                method=active.method,
                rtol=settings.rtol,
                atol=atol,
                events=watchers,
                dense_output=True,
                args=(params, moving),
                **active.options,
            )
        except (ValueError, ArithmeticError) as error:  # NaN rates, a step that underflows t
            outcome, reason = Outcome.FAILED, f"integrator failed at t = {t:.6g} s: {error}"
            break
        evaluations += solution.nfev
        if solution.status < 0 or not np.isfinite(solution.y).all():
            message = solution.message if solution.status < 0 else "the state became NaN or infinite"
            outcome, reason = Outcome.FAILED, f"integrator failed at t = {t:.6g} s: {message}"
            break
        peaks.steps(solution.t, solution.y, solution.sol, moving)
        if not moving and not any(kind == events.START for kind, _, _ in located):  # the stall reason's
            margins = [breakaway_margin(0.0, state, params) for state in solution.y.T]
            peak_breakaway = max(peak_breakaway, *margins)
        fired = [(i, te[0]) for i, te in enumerate(solution.t_events) if len(te)]
        if not fired:
            pieces.append((solution.sol, t, segment_end, moving))
            t, y = segment_end, solution.y[:, -1].copy()
            if t >= horizon:
                break
            continue
        index, t_event = min(fired, key=lambda item: item[1])
        pieces.append((solution.sol, t, t_event, moving))
        t, y = t_event, solution.y_events[index][0].copy()
        if index == len(watched):  # the column settled: held from here while the robot is
            held = True
            continue
        kind = watched[index]
        if kind == events.EXIT:
            located.append((kind, float(t), float(y[X])))
            outcome, reason = Outcome.EXITED, "robot left the tube"
            break
        if kind == events.GAS_LIMIT:
            located.append((kind, float(t), float(y[X])))
            outcome, reason = Outcome.GAS_LIMIT, events.limit_reason(y, params, config.cylinder.gas)
            break
        if kind in events.BOUNDARY_ONLY:
            just_fired = kind
            continue
        if kind == events.HEAD_OUT:
            head_out = True
        if kind == events.STOP:
            y[V] = 0.0
        was_moving = moving
        moving = events.next_mode(kind, moving, breakaway_margin(t, y, params))
        if kind != events.STOP or was_moving != moving:  # a stop the pressure overrides is no event
            located.append((kind, float(t), float(y[X])))
        if was_moving != moving:
            peaks.restart(t, y, moving)
    else:
        outcome = Outcome.STALLED
        reason = f"robot stuck and slipped more than {MAX_SEGMENTS} times"

    if outcome is Outcome.STALLED and not reason:
        reason = _stall_reason(located, y, params, horizon, peak_breakaway)
    run_events = events.sequence(located, params, t)
    if not pieces:  # failed before the first segment: the histories hold the last good state
        last = y.copy()
        pieces.append((lambda times: last[:, None], t, t, moving))
    histories = _sample(pieces, settings.output_interval, parts.derived)
    record = _record(outcome, t, y, y0, located, peaks, params)
    balances = budgets(y0, y, params)
    warnings = _validity(config, params, histories)
    return Result(
        config=config,
        outcome=outcome,
        reason=reason,
        histories=histories,
        summary=run_summary(
            outcome.value,
            reason,
            record,
            params.robot_mass,
            params.ambient_pressure,
            balances,
            coast_inputs(params._asdict()),
        ),
        events=run_events,
        balances=balances,
        solver={
            "method": parts.method,
            "rtol": settings.rtol,
            "atol": settings.atol,
            "rhs_evaluations": evaluations,
            "segments": len(pieces),
            "wall_time_s": wallclock.perf_counter() - started,
        },
        warnings=warnings,
    )


class _Parts(NamedTuple):
    """What integrates a launch: the state derivative, the model's quantities at one state and the
    histories' derived quantities (:data:`DERIVED_NAMES`) at many (for the peaks and the
    histories), the scipy method and its options; with the gas-dynamic column, the same for a
    segment with the column held at rest (None: never held) and the column's departure from rest."""

    derivative: Any  # (t, y, params, moving) -> dy/dt
    evaluate: Any  # (t, y, params, moving) -> Quantities
    derived: Any  # (times, states (n_states, k), moving) -> (k, len(DERIVED_NAMES))
    method: str
    options: dict[str, Any]
    held: _Parts | None = None
    departure: Any = None  # (y) -> float, :func:`_column_departure`


# The method for the gas-dynamic column where the configured one is the default LSODA (measured in
# docs/performance.md, "Issue 22"): the column is CFL-limited, so LSODA stays in its
# non-stiff mode while the robot moves, and at rest, where the column rings down, neither LSODA
# with a banded Jacobian nor BDF with the Jacobian's sparsity gets on (the muzzle's switch between
# outflow and inflow each time the velocity there changes sign); RK45 does, at its stability limit.
GAS_DYNAMIC_METHOD = "RK45"


def _parts(params: LaunchParameters, method: str) -> _Parts:
    """The parts for a launch: the model's Python functions and the configured method.

    With the gas-dynamic air ahead (120 more states, whose cell loop costs 250 us a call in
    Python against 6 us compiled) their numba twins from :mod:`pneulaunch.solvers.compiled`, the
    same source compiled and called through :func:`_row_twins`, and :data:`GAS_DYNAMIC_METHOD`
    instead of the default LSODA (another configured method is kept: BDF and Radau get the
    Jacobian's sparsity, which saves most of the finite differences). While the robot is held
    and the column has settled at rest (:func:`_column_departure` below the relative tolerance),
    the column's rates are held at zero: the robot's states alone are integrated, with LSODA on
    their banded Jacobian.
    """
    if not gas_dynamic(params):

        def derived(times: np.ndarray, states: np.ndarray, moving: bool) -> np.ndarray:
            return _derived_table(evaluate, times, states, params, moving)

        return _Parts(derivative, evaluate, derived, method, {})
    from pneulaunch import parts

    rhs, quantities, table, departure = _row_twins(parts.in_use(params))
    row = parameters_to_row(params)
    arrays = params[N_SCALARS:]
    table_time, table_fraction, gas_grid, gas_props, gas_sat = (np.ascontiguousarray(a) for a in arrays)

    def twin_derivative(t: float, y: np.ndarray, params: LaunchParameters, moving: bool) -> np.ndarray:
        return rhs(t, y, row, table_time, table_fraction, gas_grid, gas_props, gas_sat, moving, False)

    def twin_held(t: float, y: np.ndarray, params: LaunchParameters, moving: bool) -> np.ndarray:
        return rhs(t, y, row, table_time, table_fraction, gas_grid, gas_props, gas_sat, moving, True)

    def twin_evaluate(t: float, y: np.ndarray, params: LaunchParameters, moving: bool) -> Any:
        return quantities(t, y, row, table_time, table_fraction, gas_grid, gas_props, gas_sat, moving)

    def twin_derived(times: np.ndarray, states: np.ndarray, moving: bool) -> np.ndarray:
        rows = np.ascontiguousarray(np.asarray(states, dtype=float).T)
        times = np.ascontiguousarray(times, dtype=float)
        return table(times, rows, row, table_time, table_fraction, gas_grid, gas_props, gas_sat, moving)

    def twin_departure(y: np.ndarray) -> float:
        return departure(y, row, table_time, table_fraction, gas_grid, gas_props, gas_sat)

    method = GAS_DYNAMIC_METHOD if method == "LSODA" else method
    options: dict[str, Any] = {}
    if method in ("BDF", "Radau"):
        options = {"jac_sparsity": _jacobian_sparsity(params)}
    held = None
    if params.blowby_coefficient <= 0.0:  # gas blown by feeds the column: it never holds still
        band = {"lband": N_BASE - 1, "uband": N_BASE - 1}  # the held cells' rows and columns are zero
        held = _Parts(twin_held, twin_evaluate, twin_derived, "LSODA", band)
    return _Parts(twin_derivative, twin_evaluate, twin_derived, method, options, held, twin_departure)


DERIVED_NAMES = tuple(DERIVED_UNITS)  # the histories besides time and the states (model.DERIVED_UNITS)
N_DERIVED = len(DERIVED_NAMES)


def _derived_table(
    evaluate: Any, times: np.ndarray, states: np.ndarray, params: LaunchParameters, moving: bool
) -> np.ndarray:
    """The quantities of :data:`DERIVED_NAMES` at each time and state (a column of ``states``)."""
    table = np.empty((len(times), N_DERIVED))
    for k in range(len(times)):
        _fill_row(table, k, evaluate(float(times[k]), states[:, k], params, moving), params.valve_area)
    return table


def _fill_row(table: np.ndarray, k: int, q: Any, valve_area: float) -> None:
    """Row k of a table of :data:`DERIVED_NAMES` from the Quantities q (compiled too)."""
    table[k, 0] = q.cylinder_pressure
    table[k, 1] = q.tube_pressure
    table[k, 2] = q.tube_temperature
    table[k, 3] = q.face_pressure
    table[k, 4] = q.open_fraction
    table[k, 5] = q.open_fraction * valve_area
    table[k, 6] = q.valve_mass_flow
    table[k, 7] = 1.0 if q.valve_choked else 0.0
    table[k, 8] = q.gap_volume_flow
    table[k, 9] = q.moving_mass
    table[k, 10] = q.pressure_force
    table[k, 11] = q.drag_force
    table[k, 12] = q.friction_force
    table[k, 13] = q.acceleration


def _column_departure(y: np.ndarray, params: LaunchParameters) -> float:
    """How far the gas-dynamic column is from rest at ambient pressure [-]: the largest, over the
    cells, of |p / p_a - 1| / kappa and |u| / a_a (a_a the ambient speed of sound). Plain loops:
    compiled by :func:`_row_twins`."""
    width = head_to_muzzle(y[X], params) / ahead.N_CELLS
    kappa = params.ahead_kappa
    sound = math.sqrt(kappa * params.ambient_pressure / params.medium_density)
    largest = 0.0
    for i in range(ahead.N_CELLS):
        mass, momentum, energy = y[N_BASE + 3 * i], y[N_BASE + 3 * i + 1], y[N_BASE + 3 * i + 2]
        speed = momentum / mass
        pressure = (kappa - 1.0) * (energy - 0.5 * momentum * speed) / width
        largest = max(largest, abs(pressure / params.ambient_pressure - 1.0) / kappa, abs(speed) / sound)
    return largest


# Compiled by _row_twins with ``model`` (and ``head_to_muzzle``) pointing at the numba twins: numba
# types a LaunchParameters (55 fields) in some 20 us a call, a float row and five arrays in 2 us,
# so these take the parameters as :func:`pneulaunch.model.parameters_to_row` gives them.
def _row_derivative(
    t: float,
    y: np.ndarray,
    row: np.ndarray,
    table_time: np.ndarray,
    table_fraction: np.ndarray,
    gas_grid: np.ndarray,
    gas_props: np.ndarray,
    gas_sat: np.ndarray,
    moving: bool,
    held: bool,
) -> np.ndarray:
    p = model.parameters_from_row(row, table_time, table_fraction, gas_grid, gas_props, gas_sat)
    rates = model.derivative(t, y, p, moving)
    if held:  # the gas-dynamic column held at rest: its cells and what leaves the muzzle
        rates[N_BASE:] = 0.0
        rates[M_AHEAD_OUT] = 0.0
        rates[E_AHEAD_OUT] = 0.0
    return rates


def _row_evaluate(
    t: float,
    y: np.ndarray,
    row: np.ndarray,
    table_time: np.ndarray,
    table_fraction: np.ndarray,
    gas_grid: np.ndarray,
    gas_props: np.ndarray,
    gas_sat: np.ndarray,
    moving: bool,
) -> Any:
    p = model.parameters_from_row(row, table_time, table_fraction, gas_grid, gas_props, gas_sat)
    return model.evaluate(t, y, p, moving)


def _row_table(
    times: np.ndarray,
    states: np.ndarray,
    row: np.ndarray,
    table_time: np.ndarray,
    table_fraction: np.ndarray,
    gas_grid: np.ndarray,
    gas_props: np.ndarray,
    gas_sat: np.ndarray,
    moving: bool,
) -> np.ndarray:
    p = model.parameters_from_row(row, table_time, table_fraction, gas_grid, gas_props, gas_sat)
    table = np.empty((len(times), N_DERIVED))
    for k in range(len(times)):
        _fill_row(table, k, model.evaluate(times[k], states[k], p, moving), p.valve_area)
    return table


def _row_departure(
    y: np.ndarray,
    row: np.ndarray,
    table_time: np.ndarray,
    table_fraction: np.ndarray,
    gas_grid: np.ndarray,
    gas_props: np.ndarray,
    gas_sat: np.ndarray,
) -> float:
    p = model.parameters_from_row(row, table_time, table_fraction, gas_grid, gas_props, gas_sat)
    return _column_departure(y, p)


@cache
def _row_twins(part_set: Any) -> tuple[Any, Any, Any, Any]:
    """:func:`_row_derivative`, :func:`_row_evaluate`, :func:`_row_table` and
    :func:`_row_departure` compiled with numba, calling the twins of
    :func:`pneulaunch.solvers.compiled.compiled_modules`; cached on disk beside them (their
    folder is named after a hash of the model's sources, numba's index watches this file)."""
    import numba

    from pneulaunch.solvers.compiled import compiled_modules, numba_cache

    twins = compiled_modules(part_set)
    namespace = dict(globals())
    namespace["model"] = twins["pneulaunch.model"]
    namespace["head_to_muzzle"] = twins["pneulaunch.model"].head_to_muzzle
    compiled = []
    helpers = (_fill_row, _column_departure)  # called by the four below: their twins first
    with numba_cache(part_set) as cache:
        for function in (*helpers, _row_derivative, _row_evaluate, _row_table, _row_departure):
            copy = types.FunctionType(function.__code__, namespace, function.__name__, function.__defaults__)
            copy.__qualname__ = function.__qualname__
            copy.__module__ = function.__module__
            compiled.append(numba.njit(cache=cache)(copy))
            namespace[function.__name__] = compiled[-1]
    return compiled[2], compiled[3], compiled[4], compiled[5]


def _settled(departure: Any, threshold: float) -> Any:
    """Terminal event: the gas-dynamic column's ``departure`` from rest falls below ``threshold``."""

    def event(t: float, y: np.ndarray, *args: Any) -> float:
        return threshold - departure(y)

    event.terminal = True  # type: ignore[attr-defined]
    event.direction = 1.0  # type: ignore[attr-defined]
    return event


def _jacobian_sparsity(params: LaunchParameters) -> Any:
    """Where the derivative's Jacobian can be nonzero with the gas-dynamic column: the lumped
    states among themselves and with the column's first cell (the face pressure) and last cell
    (what leaves the muzzle); every cell with the lumped states (the grid moves with the face)
    and with its two neighbours (the Rusanov fluxes)."""
    from scipy.sparse import csc_matrix

    n = n_states(params)
    pattern = np.zeros((n, n), dtype=bool)
    pattern[:N_BASE, :N_BASE] = True
    pattern[:N_BASE, N_BASE : N_BASE + 3] = True
    pattern[:N_BASE, n - 3 :] = True
    pattern[N_BASE:, :N_BASE] = True
    for i in range(ahead.N_CELLS):
        rows = slice(N_BASE + 3 * i, N_BASE + 3 * i + 3)
        pattern[rows, N_BASE + 3 * max(i - 1, 0) : N_BASE + 3 * min(i + 2, ahead.N_CELLS)] = True
    return csc_matrix(pattern)


def _validity(config: LaunchConfig, params: LaunchParameters, histories: dict[str, np.ndarray]) -> list[str]:
    """The run's :func:`pneulaunch.physics.validity.warnings_for`: the cylinder gas at the start
    and at the end, the projectile against the speed of sound behind it."""
    from pneulaunch.physics import validity

    finite = np.isfinite(histories["velocity"]) & np.isfinite(histories["tube_temperature"])
    if not finite.any():
        return []
    velocity = histories["velocity"][finite]
    mach = velocity / np.sqrt(params.kappa * params.R * histories["tube_temperature"][finite])
    k = int(np.argmax(mach))
    if thermo.is_real(params):  # no ideal-gas check, only the lumped tube's
        return validity.warnings_for(config.cylinder.gas, [], float(mach[k]), float(velocity[k]))
    states = [("cylinder at the start", params.cylinder_pressure, params.initial_temperature)]
    end = histories["cylinder_pressure"][finite][-1], histories["cylinder_temperature"][finite][-1]
    states.append(("cylinder at the end", float(end[0]), float(end[1])))
    return validity.warnings_for(config.cylinder.gas, states, float(mach[k]), float(velocity[k]))


def stored_energy(params: LaunchParameters) -> float:
    """The energy stored in the charge [J] (:func:`pneulaunch.thermo.stored_energy`; for a real
    gas its compiled twin: the isentrope's two nested bisections cost 0.1 s in Python)."""
    mass = thermo.initial_charge(params)
    if not thermo.is_real(params):
        return thermo.stored_energy(mass, params)
    from pneulaunch import parts
    from pneulaunch.solvers.compiled import compiled_modules

    return float(compiled_modules(parts.in_use(params))["pneulaunch.thermo"].stored_energy(mass, params))


def _record(
    outcome: Outcome,
    t: float,
    y: np.ndarray,
    y0: np.ndarray,
    located: list[tuple[int, float, float]],
    peaks: _Peaks,
    params: LaunchParameters,
) -> RunRecord:
    """The run's raw figures for :func:`pneulaunch.summary.summarize`."""
    start = next((time for kind, time, _ in located if kind == events.START), math.nan)
    code = OUTCOME_NAMES.index(outcome.value)
    found = peaks.refine()
    phase = thermo.cylinder_phase(y[M_B], y[T_B], params)
    return RunRecord(
        outcome=code,
        final_time=t,
        start_time=start,
        peak_acceleration=found["acceleration"][0],
        peak_acceleration_time=found["acceleration"][1],
        peak_tube_pressure=found["tube_pressure"][0],
        peak_tube_pressure_time=found["tube_pressure"][1],
        peak_tube_temperature=found["tube_temperature"][0],
        final_displacement=y[X],
        final_velocity=y[V],
        final_cylinder_pressure=cylinder_pressure(y, params),
        gas_used=y0[M_B] - y[M_B],
        enthalpy_through_valve=y[H_IN],
        initial_gas_mass=y0[M_B],
        initial_cylinder_pressure=cylinder_pressure(y0, params),
        final_cylinder_temperature=y[T_B],
        final_cylinder_phase=phase[0],
        final_liquid_mass=phase[1],
        gas_limit=events.gas_limit(y, params) if outcome is Outcome.GAS_LIMIT else 0,
        stored_energy=stored_energy(params),
        peak_velocity=float(peaks.velocity[6]),
        peak_velocity_displacement=float(peaks.where[1]),
    )


def _stall_reason(
    located: list[tuple[int, float, float]],
    y: np.ndarray,
    params: LaunchParameters,
    horizon: float,
    peak_margin: float,
) -> str:
    if not any(kind == events.START for kind, _, _ in located):
        peak_force = peak_margin + params.friction
        return (
            f"the pressure force never exceeded the static resistance in {horizon:g} s "
            f"(peak {peak_force:.4g} N against {params.friction:.4g} N)"
        )
    if located and located[-1][0] == events.STOP:
        return f"robot stopped in the tube at x = {y[X]:.4g} m of {params.tube_length:g} m"
    return f"robot still in the tube at x = {y[X]:.4g} m after max_time = {horizon:g} s"


HISTORY_NAMES = ("time", *STATE_NAMES, *DERIVED_UNITS)  # the order of _sample's columns


def _sample(
    pieces: list[tuple[Any, float, float, bool]], interval: float, derived: Any
) -> dict[str, np.ndarray]:
    """Histories on a uniform grid plus the ends of every segment, from the dense output."""
    tables: list[np.ndarray] = []
    for dense, t0, t1, moving in pieces:
        grid = np.arange(math.ceil(t0 / interval), math.floor(t1 / interval) + 1) * interval
        times = np.unique(np.concatenate(([t0], grid[(grid > t0) & (grid < t1)], [t1])))
        states = dense(times) if t1 > t0 else np.tile(np.reshape(dense(t0), (-1, 1)), (1, len(times)))
        tables.append(np.column_stack((times, states[:N_BASE].T, derived(times, states, moving))))
    table = np.concatenate(tables)
    # segment ends appear twice (end of one, start of the next): keep the later row
    keep = np.append(np.diff(table[:, 0]) > 0, True)
    table = table[keep]
    return {name: table[:, i] for i, name in enumerate(HISTORY_NAMES)}


__all__ = ["simulate"]
