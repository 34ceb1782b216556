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
"""

from __future__ import annotations

import math
import time as wallclock
from typing import Any

import numpy as np

from pneulaunch import events, thermo
from pneulaunch.balances import budgets
from pneulaunch.config import LaunchConfig
from pneulaunch.model import (
    DERIVED_UNITS,
    H_IN,
    M_B,
    N_BASE,
    STATE_NAMES,
    T_B,
    LaunchParameters,
    V,
    X,
    breakaway_margin,
    cylinder_pressure,
    derivative,
    evaluate,
    gas_dynamic,
    initial_state,
    state_scales,
)
from pneulaunch.parameters import parameters_from_config
from pneulaunch.physics import valve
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

    def __init__(self, y: np.ndarray, params: LaunchParameters) -> None:
        self.params = params
        self.buffers = {name: np.empty(PEAK_BUFFER) for name in self.QUANTITIES}
        self.segments: list[tuple[np.ndarray, Any, bool]] = []  # step times, dense output, moving
        q = evaluate(0.0, y, params, False)
        for name, buffer in self.buffers.items():
            start_peak(buffer, 0.0, getattr(q, name))
        # the peak velocity by the kernel's rule over the steps, and where it was
        self.velocity = np.empty(PEAK_BUFFER)
        start_peak(self.velocity, 0.0, float(y[V]))
        self.where = np.full(2, float(y[X]))

    def restart(self, t: float, y: np.ndarray, moving: bool) -> None:
        """The robot changed mode at t: its acceleration jumps (no parabola across it)."""
        restart_peak(self.buffers["acceleration"], t, evaluate(t, y, self.params, moving).acceleration)

    def steps(self, times: np.ndarray, states: np.ndarray, dense: Any, moving: bool) -> None:
        """Take the accepted steps of a segment (without its first point, the last one's end)."""
        self.segments.append((times, dense, moving))
        for k in range(1, len(times)):
            q = evaluate(float(times[k]), states[:, k], self.params, moving)
            for name, buffer in self.buffers.items():
                track_peak(buffer, float(times[k]), getattr(q, name))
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
                return getattr(evaluate(t, dense(t), self.params, moving), name)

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
    rhs = _right_hand_side(params)
    settings = config.solver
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
    peaks = _Peaks(y, params)
    peak_breakaway = -math.inf
    evaluations = 0
    just_fired = -1  # the state sits on the event that ended the last segment: not watched now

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
        try:
            solution = solve_ivp(
                rhs,
                (t, segment_end),
                y,
                method=settings.method,
                rtol=settings.rtol,
                atol=atol,
                events=[_terminal(kind, params) for kind in watched],
                dense_output=True,
                args=(params, moving),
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
        if not moving:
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
        kind = watched[index]
        pieces.append((solution.sol, t, t_event, moving))
        t, y = t_event, solution.y_events[index][0].copy()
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
    histories = _sample(pieces, params, settings.output_interval)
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
            "method": settings.method,
            "rtol": settings.rtol,
            "atol": settings.atol,
            "rhs_evaluations": evaluations,
            "segments": len(pieces),
            "wall_time_s": wallclock.perf_counter() - started,
        },
        warnings=warnings,
    )


def _right_hand_side(params: LaunchParameters) -> Any:
    """The state derivative to integrate: the model's, in Python; with the gas-dynamic air ahead
    (120 more states, whose cell loop costs 250 us a call in Python against 6 us compiled) its
    numba twin from :mod:`pneulaunch.solvers.compiled`, the same source compiled."""
    if not gas_dynamic(params):
        return derivative
    from pneulaunch import parts
    from pneulaunch.solvers.compiled import compiled_modules

    return compiled_modules(parts.in_use(params))["pneulaunch.model"].derivative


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
    pieces: list[tuple[Any, float, float, bool]], params: LaunchParameters, interval: float
) -> dict[str, np.ndarray]:
    """Histories on a uniform grid plus the ends of every segment, from the dense output."""
    rows: list[np.ndarray] = []
    for dense, t0, t1, moving in pieces:
        grid = np.arange(math.ceil(t0 / interval), math.floor(t1 / interval) + 1) * interval
        times = np.unique(np.concatenate(([t0], grid[(grid > t0) & (grid < t1)], [t1])))
        states = dense(times) if t1 > t0 else np.tile(np.reshape(dense(t0), (-1, 1)), (1, len(times)))
        for k, tk in enumerate(times):
            state = states[:, k]
            q = evaluate(float(tk), state, params, moving)
            derived = (
                q.cylinder_pressure,
                q.tube_pressure,
                q.tube_temperature,
                q.face_pressure,
                q.open_fraction,
                q.open_fraction * params.valve_area,
                q.valve_mass_flow,
                float(q.valve_choked),
                q.gap_volume_flow,
                q.moving_mass,
                q.pressure_force,
                q.drag_force,
                q.friction_force,
                q.acceleration,
            )
            rows.append(np.concatenate(([tk], state[:N_BASE], derived)))
    table = np.array(rows)
    # segment ends appear twice (end of one, start of the next): keep the later row
    keep = np.append(np.diff(table[:, 0]) > 0, True)
    table = table[keep]
    return {name: table[:, i] for i, name in enumerate(HISTORY_NAMES)}


__all__ = ["simulate"]
