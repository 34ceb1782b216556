"""The reference integrator: scipy ``solve_ivp`` with events, segment by segment.

The run is split into segments at every kink of the valve law (full opening, start and end of
closing, table points), so that the adaptive high-order method never steps across a
discontinuous derivative. Within a segment, terminal events end it early:

- at rest: the pressure force reaches the static friction ("robot starts moving");
- moving: the tail passes the muzzle ("robot exits") or the velocity falls to zero ("robot stops").

The default tolerances (rtol = atol = 1e-9 on scaled states, LSODA, which switches to a
stiff method where cylinder and tube pressures equalise) converge the exit
velocity to better than 1e-6 relative; ``tests/test_solver.py`` checks this.
"""

from __future__ import annotations

import math
import time as wallclock
from typing import Any

import numpy as np

from pneulaunch.config import LaunchConfig
from pneulaunch.model import (
    STATE_NAMES,
    LaunchParameters,
    V,
    X,
    breakaway_margin,
    derivative,
    evaluate,
    exit_margin,
    gap_band_entry_from_above,
    gap_band_entry_from_below,
    head_margin,
    initial_state,
    state_scales,
    stop_margin,
)
from pneulaunch.physics import valve
from pneulaunch.result import Event, Outcome, Result, build_result

MAX_SEGMENTS = 2_000  # a robot that sticks and slips more often than this is reported stalled


def _terminal(function: Any, params: LaunchParameters, direction: float) -> Any:
    def event(t: float, y: np.ndarray, *args: Any) -> float:
        return function(t, y, params)

    event.terminal = True  # type: ignore[attr-defined]
    event.direction = direction  # type: ignore[attr-defined]
    return event


def _valve_events(params: LaunchParameters, horizon: float) -> list[Event]:
    """The valve's scheduled events that fall inside the simulated time."""
    events = []
    if params.opening_law == valve.TABLE:
        top = float(np.max(params.table_fraction))
        first_full = float(params.table_time[np.argmax(params.table_fraction >= top)])
        events.append(Event("valve_fully_open", first_full, "valve reaches its largest opening"))
    elif params.opening_law == valve.INSTANT:
        events.append(Event("valve_fully_open", 0.0, "valve opens instantly"))
    else:
        events.append(Event("valve_fully_open", params.opening_time, "valve fully open"))
    if math.isfinite(params.closing_time):
        events.append(Event("valve_closing", params.closing_time, "valve starts to close"))
        shut = params.closing_time + (0.0 if params.opening_law == valve.INSTANT else params.opening_time)
        events.append(Event("valve_closed", shut, "valve closed"))
    return [e for e in events if e.time <= horizon]


def simulate(config: LaunchConfig) -> Result:
    """Simulate one launch with the reference integrator and return its :class:`Result`.

    A launch that fails physically (the robot never leaves the tube before
    ``solver.max_time``) is a result with ``outcome == "stalled"`` and a reason, not an error.
    """
    from scipy.integrate import solve_ivp

    started = wallclock.perf_counter()
    params = LaunchParameters.from_config(config)
    settings = config.solver
    y = initial_state(params)
    atol = settings.atol * state_scales(params)
    horizon = settings.max_time
    kinks = valve.law_breakpoints(
        params.opening_law, params.opening_time, params.closing_time, params.table_time
    )
    breakpoints = [float(b) for b in kinks if 0.0 < b < horizon] + [horizon]

    t = 0.0
    moving = False
    head_out = params.robot_length >= params.tube_length
    events: list[Event] = []
    pieces: list[tuple[Any, float, float, bool]] = []  # (dense solution, t0, t1, moving)
    outcome, reason = Outcome.STALLED, ""
    peak_breakaway = -math.inf
    evaluations = 0
    just_fired = ""

    for _ in range(MAX_SEGMENTS):
        segment_end = next(b for b in breakpoints if b > t)
        if not moving and breakaway_margin(t, y, params) >= 0.0:
            # nothing holds the robot (e.g. no friction at all): it moves from here on
            events.append(Event("start", t, "robot starts moving"))
            moving = True
        if moving:
            handlers = [
                ("exit", _terminal(exit_margin, params, 1.0)),
                ("stop", _terminal(stop_margin, params, -1.0)),
            ]
            if not head_out:
                # the water column ahead runs out here: a kink in the moving mass
                handlers.append(("head_out", _terminal(head_margin, params, 1.0)))
        else:
            handlers = [("start", _terminal(breakaway_margin, params, 1.0))]
        if params.gap_flow_coefficient > 0.0:
            # the gap flow law is steep within a few Pa of ambient: end the segment where the
            # tube pressure enters that band, so the next one restarts with small steps
            for name, function in (
                ("band_above", gap_band_entry_from_above),
                ("band_below", gap_band_entry_from_below),
            ):
                if name != just_fired:  # the state sits on the event that ended the last segment
                    handlers.append((name, _terminal(function, params, 1.0)))
        just_fired = ""
        solution = solve_ivp(
            derivative,
            (t, segment_end),
            y,
            method=settings.method,
            rtol=settings.rtol,
            atol=atol,
            events=[h for _, h in handlers],
            dense_output=True,
            args=(params, moving),
        )
        evaluations += solution.nfev
        if solution.status < 0:
            outcome, reason = Outcome.FAILED, f"integrator failed at t = {t:.6g} s: {solution.message}"
            break
        if not moving:
            margins = [breakaway_margin(0.0, state, params) for state in solution.y.T]
            peak_breakaway = max(peak_breakaway, *margins)
        fired = [(i, te[0]) for i, te in enumerate(solution.t_events) if len(te)]
        if fired:
            index, t_event = min(fired, key=lambda item: item[1])
            y_event = solution.y_events[index][0].copy()
            pieces.append((solution.sol, t, t_event, moving))
            name = handlers[index][0]
            t, y = t_event, y_event
            if name == "exit":
                events.append(Event("exit", float(t), "robot's tail passes the muzzle"))
                outcome, reason = Outcome.EXITED, "robot left the tube"
                break
            if name.startswith("band_"):
                just_fired = name
                continue  # only a segment boundary
            if name == "head_out":
                events.append(Event("head_out", float(t), "robot's head reaches the muzzle"))
                head_out = True
                continue
            if name == "start":
                first = not any(e.name == "start" for e in events)
                label = "robot starts moving" if first else "robot moves again"
                events.append(Event("start", float(t), label))
                moving = True
            else:
                y[V] = 0.0
                if breakaway_margin(t, y, params) > 0.0:
                    # v touched zero while the pressure still beats friction: it goes on
                    continue
                events.append(Event("stop", float(t), f"robot stops in the tube at x = {y[X]:.4g} m"))
                moving = False
            continue
        pieces.append((solution.sol, t, segment_end, moving))
        t, y = segment_end, solution.y[:, -1].copy()
        if t >= horizon:
            break
    else:
        outcome = Outcome.STALLED
        reason = f"robot stuck and slipped more than {MAX_SEGMENTS} times"

    if outcome is Outcome.STALLED and not reason:
        reason = _stall_reason(events, y, params, horizon, peak_breakaway)
    events.extend(_valve_events(params, t))
    events.sort(key=lambda e: e.time)
    if not pieces:  # failed before the first segment: the histories hold the last good state
        last = y.copy()
        pieces.append((lambda times: last[:, None], t, t, moving))
    histories = _sample(pieces, params, settings.output_interval)
    return build_result(
        config=config,
        params=params,
        outcome=outcome,
        reason=reason,
        histories=histories,
        events=events,
        final_state=y,
        solver_info={
            "method": settings.method,
            "rtol": settings.rtol,
            "atol": settings.atol,
            "rhs_evaluations": evaluations,
            "segments": len(pieces),
            "wall_time_s": wallclock.perf_counter() - started,
        },
    )


def _stall_reason(
    events: list[Event], y: np.ndarray, params: LaunchParameters, horizon: float, peak_margin: float
) -> str:
    if not any(e.name == "start" for e in events):
        peak_force = peak_margin + params.friction
        return (
            f"the pressure force never exceeded the static resistance in {horizon:g} s "
            f"(peak {peak_force:.4g} N against {params.friction:.4g} N)"
        )
    if events and events[-1].name == "stop":
        return f"robot stopped in the tube at x = {y[X]:.4g} m of {params.tube_length:g} m"
    return f"robot still in the tube at x = {y[X]:.4g} m after max_time = {horizon:g} s"


def _sample(
    pieces: list[tuple[Any, float, float, bool]], params: LaunchParameters, interval: float
) -> dict[str, np.ndarray]:
    """Histories on a uniform grid plus the ends of every segment, from the dense output."""
    names = (
        "time",
        *STATE_NAMES,
        "cylinder_pressure",
        "tube_pressure",
        "tube_temperature",
        "valve_open_fraction",
        "valve_area",
        "valve_mass_flow",
        "valve_choked",
        "gap_volume_flow",
        "moving_mass",
        "pressure_force",
        "drag_force",
        "friction_force",
        "acceleration",
    )
    rows: list[np.ndarray] = []
    for dense, t0, t1, moving in pieces:
        grid = np.arange(math.ceil(t0 / interval), math.floor(t1 / interval) + 1) * interval
        times = np.unique(np.concatenate(([t0], grid[(grid > t0) & (grid < t1)], [t1])))
        states = dense(times) if t1 > t0 else np.tile(np.reshape(dense(t0), (-1, 1)), (1, len(times)))
        for k, tk in enumerate(times):
            state = states[:, k]
            q = evaluate(float(tk), state, params, moving)
            rows.append(
                np.concatenate(
                    (
                        [tk],
                        state,
                        [
                            q.cylinder_pressure,
                            q.tube_pressure,
                            q.tube_temperature,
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
                        ],
                    )
                )
            )
    table = np.array(rows)
    # segment ends appear twice (end of one, start of the next): keep the later row
    keep = np.append(np.diff(table[:, 0]) > 0, True)
    table = table[keep]
    return {name: table[:, i] for i, name in enumerate(names)}


__all__ = ["simulate"]
