"""The reference integrator: scipy ``solve_ivp`` with events, segment by segment.

The run is split into segments at every kink of the valve law (full opening, start and end of
closing, table points), so that the adaptive high-order method never steps across a
discontinuous derivative. Within a segment the events of :mod:`pneulaunch.events` that are
watched in the robot's present mode end it early, and :func:`pneulaunch.solvers.steps.after_event`
says what each does to the robot (the rule the compiled kernel follows too): at rest, the
pressure force reaching the static friction starts it; moving, the tail passing the muzzle ends
the run, the velocity falling to zero stops it (unless the pressure still beats friction), the
head reaching the muzzle marks the end of the water column ahead.
``tests/solvers/test_batch.py`` compares the two solvers' event sequences.

The default tolerances (rtol = atol = 1e-9 on scaled states, LSODA, which switches to a
stiff method where cylinder and tube pressures equalise) converge the exit velocity of the
``minirobot`` preset to 5e-10 relative (``tests/test_model.py``,
``test_exit_velocity_converges_to_1e6``). What is integrated is chosen by the parts in use
(:mod:`pneulaunch.solvers.integrand`): with the gas-dynamic column, RK45 whose steps are taken in
compiled code (:mod:`pneulaunch.solvers.explicit`, the same method and solution object as
``solve_ivp``'s). The solver takes parameters and options, no config:
:func:`pneulaunch.simulation.simulate` makes a :class:`~pneulaunch.result.Result` of a config.
Histories are sampled from the dense output only when asked for (:meth:`ReferenceRun.histories`).
"""

from __future__ import annotations

import math
import time as wallclock
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from pneulaunch import events, thermo
from pneulaunch.balances import budgets
from pneulaunch.errors import CancelledError
from pneulaunch.events import Event
from pneulaunch.model import (
    M_B,
    N_BASE,
    STATE_NAMES,
    T_B,
    LaunchParameters,
    V,
    X,
    breakaway_margin,
    head_to_muzzle,
    initial_state,
    state_scales,
)
from pneulaunch.physics import ahead, valve
from pneulaunch.solvers import steps
from pneulaunch.solvers.integrand import DERIVED_NAMES, Integrand, asking, integrand, settled
from pneulaunch.summary import (
    OUTCOME_NAMES,
    PEAK,
    PEAK_BUFFER,
    PEAK_TIME,
    RunRecord,
    coast_inputs,
    restart_peak,
    run_summary,
    start_peak,
)

MAX_SEGMENTS = 2_000  # a robot that sticks and slips more often than this is reported stalled
HISTORY_NAMES = ("time", *STATE_NAMES, *DERIVED_NAMES)  # the order of _sample's columns


class SolverOptions(NamedTuple):
    """The reference solver's settings (``[solver]``), SI."""

    method: str = "LSODA"  # scipy's solve_ivp method
    rtol: float = 1e-9
    atol: float = 1e-9  # on states scaled by model.state_scales
    max_time: float = 2.0  # [s]
    output_interval: float = 1e-4  # [s], of the histories
    model_code: str = "auto"  # "compiled": the model's numba twins always (integrand.integrand)


def _terminal(kind: int, params: LaunchParameters, value: Any = events.value) -> Any:
    """Terminal event ``kind`` for solve_ivp; ``value`` is :func:`pneulaunch.events.value` or
    its compiled twin (:class:`~pneulaunch.solvers.integrand.Integrand`'s ``event``)."""

    def event(t: float, y: np.ndarray, *args: Any) -> float:
        return value(kind, t, y, params)

    event.terminal = True  # type: ignore[attr-defined]
    event.direction = 1.0  # type: ignore[attr-defined]  # every event function rises through zero
    return event


class _Peaks:
    """The summary's peaks (acceleration, tube pressure, tube temperature) of a run, the peak
    velocity and the largest Mach number of the robot against the tube gas's sound speed.

    The running peak over the accepted steps (:func:`pneulaunch.summary.track_peak`, the rule the
    batch kernel uses) says where each peak is; :meth:`refine` then reads it from the dense
    output, maximising the quantity on the interpolant between the neighbouring steps.
    """

    QUANTITIES = ("acceleration", "tube_pressure", "tube_temperature")

    def __init__(self, y: np.ndarray, params: LaunchParameters, parts: Integrand) -> None:
        self.params = params
        self.evaluate = parts.evaluate
        self.derived = parts.derived
        self.tracks = parts.tracks
        self.buffers = {name: np.empty(PEAK_BUFFER) for name in self.QUANTITIES}
        self.segments: list[tuple[np.ndarray, Any, bool]] = []  # step times, dense output, moving
        q = self.evaluate(0.0, y, params, False)
        for name, buffer in self.buffers.items():
            start_peak(buffer, 0.0, getattr(q, name))
        # the peak velocity by the kernel's rule over the steps, and where it was
        self.velocity = np.empty(PEAK_BUFFER)
        start_peak(self.velocity, 0.0, float(y[V]))
        self.where = np.full(2, float(y[X]))
        self.mach = (0.0, 0.0)  # the largest Mach number over the steps, and the speed there [m/s]
        # the coldest cylinder and tube gas over the steps [K] (the ideal gas's triple-point check)
        start = {"cylinder": float(y[T_B]), "tube": float(q.tube_temperature)}
        self.coldest = {vessel: t if math.isfinite(t) else math.inf for vessel, t in start.items()}

    def restart(self, t: float, y: np.ndarray, moving: bool) -> None:
        """The robot changed mode at t: its acceleration jumps (no parabola across it)."""
        restart_peak(self.buffers["acceleration"], t, self.evaluate(t, y, self.params, moving).acceleration)

    def steps(self, times: np.ndarray, states: np.ndarray, dense: Any, moving: bool) -> None:
        """Take the accepted steps of a segment (without its first point, the last one's end)."""
        self.segments.append((times, dense, moving))
        table = self.derived(times[1:], states[:, 1:], moving)
        after = np.ascontiguousarray(times[1:], dtype=float)
        for name in self.QUANTITIES:
            column = np.ascontiguousarray(table[:, DERIVED_NAMES.index(name)])
            self.tracks.track_series(self.buffers[name], after, column)
        v, x = (np.ascontiguousarray(states[i, 1:], dtype=float) for i in (V, X))
        self.tracks.track_series_where(self.velocity, self.where, after, v, x)
        if len(times) > 1:
            temperature = table[:, DERIVED_NAMES.index("tube_temperature")]
            for vessel, column in (("cylinder", states[T_B, 1:]), ("tube", temperature)):
                if np.isfinite(column).any():
                    self.coldest[vessel] = min(self.coldest[vessel], float(np.nanmin(column)))
            with np.errstate(all="ignore"):
                mach = v / np.sqrt(self.params.kappa * self.params.R * temperature)
            if np.isfinite(mach).any() and np.nanmax(mach) > self.mach[0]:
                k = int(np.nanargmax(mach))
                self.mach = (float(mach[k]), float(v[k]))

    def refine(self) -> dict[str, tuple[float, float]]:
        """(peak, time [s]) of each quantity, from the dense output around the steps' peak."""
        from scipy.optimize import minimize_scalar

        peaks = {}
        for name, buffer in self.buffers.items():
            value, when = float(buffer[PEAK]), float(buffer[PEAK_TIME])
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


@dataclass
class ReferenceRun:
    """One launch integrated by :func:`integrate`: how it ended, its record, summary, events,
    balances and solver figures; its histories are sampled from the dense output on the first
    call of :meth:`histories`."""

    outcome: str  # a name of pneulaunch.summary.OUTCOME_NAMES
    reason: str
    record: RunRecord
    summary: dict[str, Any]
    events: list[Event]
    balances: dict[str, float]
    solver: dict[str, Any]
    final_state: np.ndarray
    largest_mach: tuple[float, float]  # the robot's largest Mach number in the tube gas, its speed
    coldest: dict[str, float]  # the coldest "cylinder" and "tube" gas over the steps [K]
    _pieces: list[tuple[Any, float, float, bool]] = field(repr=False, default_factory=list)
    _interval: float = 1e-4
    _derived: Any = None
    _histories: dict[str, np.ndarray] | None = field(repr=False, default=None)

    def histories(self) -> dict[str, np.ndarray]:
        """The histories by :data:`HISTORY_NAMES`, on the output interval's grid and every
        segment's ends (sampled once, then kept)."""
        if self._histories is None:
            with np.errstate(all="ignore"):
                self._histories = _sample(self._pieces, self._interval, self._derived)
        return self._histories


def integrate(
    params: LaunchParameters,
    options: SolverOptions,
    gas: str = "charge gas",
    cancelled: Callable[[], bool] | None = None,
) -> ReferenceRun:
    """Integrate one launch with the reference integrator.

    A launch that fails physically (the robot never leaves the tube before ``max_time``) has the
    outcome ``stalled`` and a reason, not an error; one that fails numerically (an input far
    outside the model's range) ``failed`` and the integrator's reason, and no floating-point
    warnings on the way. ``gas`` names the charge in a real-gas limit's reason.

    ``cancelled``, where given, is asked between segments, at each of scipy's right-hand-side
    evaluations and between the compiled stepper's blocks of steps; once it answers True the
    run stops with :class:`~pneulaunch.errors.CancelledError` (an explorer's superseded run).
    """
    with np.errstate(all="ignore"):
        return _Launch(params, options, gas, cancelled).run()


class _Launch:
    """The state of one integration as it goes, segment by segment (:func:`integrate`)."""

    def __init__(
        self, params: LaunchParameters, options: SolverOptions, gas: str, cancelled: Callable[[], bool] | None
    ) -> None:
        self.started = wallclock.perf_counter()
        self.cancelled = cancelled
        self.params, self.options, self.gas = params, options, gas
        self.parts = integrand(params, options.method, options.model_code)
        self.y0 = initial_state(params)
        self.y = self.y0.copy()
        self.atol = options.atol * state_scales(params)
        kinks = valve.law_breakpoints(
            params.opening_law, params.opening_time, params.closing_time, params.table_time
        )
        self.breakpoints = [float(b) for b in kinks if 0.0 < b < options.max_time] + [options.max_time]
        self.gap_open = params.gap_flow_coefficient > 0.0
        self.t = 0.0
        self.moving = False
        self.head_out = params.robot_length >= params.tube_length
        self.located: list[tuple[int, float, float]] = []  # (event, time, displacement)
        self.pieces: list[tuple[Any, float, float, bool]] = []  # (dense solution, t0, t1, moving)
        self.outcome, self.reason = "stalled", ""
        self.peaks = _Peaks(self.y, params, self.parts)
        self.peak_breakaway = -math.inf
        self.evaluations = 0
        self.just_fired = -1  # the state sits on the event that ended the last segment: not watched
        self.held = False  # the gas-dynamic column settled while the robot is held: its rates are 0

    def run(self) -> ReferenceRun:
        for _ in range(MAX_SEGMENTS):
            if self.cancelled is not None and self.cancelled():
                raise CancelledError(f"the launch was cancelled at t = {self.t:.6g} s")
            if self.segment():
                break
        else:
            self.outcome = "stalled"
            self.reason = f"robot stuck and slipped more than {MAX_SEGMENTS} times"
        return self.finish()

    def segment(self) -> bool:
        """Integrate to the next kink of the valve law or the first event; True: the run ended."""
        from scipy.integrate import solve_ivp

        p, options = self.params, self.options
        segment_end = next(b for b in self.breakpoints if b > self.t)
        if not self.moving and events.moves_at_segment_start(
            self.moving, breakaway_margin(self.t, self.y, p)
        ):
            self.located.append((events.START, self.t, float(self.y[X])))  # nothing holds the robot
            self.moving = True
        elif not self.moving and steps.is_settled(self.y, p):
            return self.settle()
        watched = [
            kind
            for kind in range(events.N_LOCATED)
            if events.watched(kind, self.moving, self.head_out, self.gap_open) and kind != self.just_fired
        ]
        self.just_fired = -1
        if not np.isfinite(self.y).all():
            return self.fail(
                f"the state is not finite at t = {self.t:.6g} s (an input far outside the model's range?)"
            )
        active, watchers = self.integrand_and_watchers(watched)
        span = (self.t, segment_end)
        try:
            if active.stepper is not None:  # RK45 in compiled code, the same watchers in order
                settling = options.rtol if len(watchers) > len(watched) else 0.0
                rtol, moving = options.rtol, self.moving
                solution = active.stepper(
                    span, self.y, rtol, self.atol, watched, settling, moving, self.cancelled
                )
            else:
                solution = solve_ivp(
                    asking(active.derivative, self.cancelled),
                    span,
                    self.y,
                    method=active.method,
                    rtol=options.rtol,
                    atol=self.atol,
                    events=watchers,
                    dense_output=True,
                    args=(p, self.moving),
                    **active.options,
                )
        except (ValueError, ArithmeticError) as error:  # NaN rates, a step that underflows t
            return self.fail(f"integrator failed at t = {self.t:.6g} s: {error}")
        self.evaluations += solution.nfev
        if solution.status < 0 or not np.isfinite(solution.y).all():
            message = solution.message if solution.status < 0 else "the state became NaN or infinite"
            return self.fail(f"integrator failed at t = {self.t:.6g} s: {message}")
        self.peaks.steps(solution.t, solution.y, solution.sol, self.moving)
        if not self.moving and not any(kind == events.START for kind, _, _ in self.located):
            margins = [breakaway_margin(0.0, state, p) for state in solution.y.T]  # the stall reason's
            self.peak_breakaway = max(self.peak_breakaway, *margins)
        fired = [(i, te[0]) for i, te in enumerate(solution.t_events) if len(te)]
        if not fired:
            self.pieces.append((solution.sol, self.t, segment_end, self.moving))
            self.t, self.y = segment_end, solution.y[:, -1].copy()
            return self.t >= options.max_time
        index, t_event = min(fired, key=lambda item: item[1])
        self.pieces.append((solution.sol, self.t, t_event, self.moving))
        self.t, self.y = t_event, solution.y_events[index][0].copy()
        if index == len(watched):  # the column settled: held from here while the robot is
            self.held = True
            return False
        return self.after_event(watched[index])

    def integrand_and_watchers(self, watched: list[int]) -> tuple[Integrand, list[Any]]:
        """What integrates this segment (the column held, once it has settled while the robot is
        held) and its terminal events."""
        parts, p = self.parts, self.params
        self.held = self.held and not self.moving
        to_muzzle = head_to_muzzle(float(self.y[X]), p)
        watch_settling = (
            parts.held is not None and not self.moving and not self.held and ahead.column_solved(p, to_muzzle)
        )
        if watch_settling and parts.departure(self.y) <= self.options.rtol:
            self.held, watch_settling = True, False
        active = parts.held if self.held and parts.held is not None else parts
        watchers = [_terminal(kind, p, active.event) for kind in watched]
        if watch_settling:
            watchers.append(settled(parts.departure, self.options.rtol))
        return active, watchers

    def after_event(self, kind: int) -> bool:
        """The rule after event ``kind`` (:func:`pneulaunch.solvers.steps.after_event`); True:
        the run ended."""
        rule = steps.after_event(kind, self.moving, self.head_out, self.y, self.params)
        if rule.reported:
            self.located.append((kind, float(self.t), float(self.y[X])))
        if rule.ends:
            if kind == events.EXIT:
                self.outcome, self.reason = "exited", "robot left the tube"
            elif kind == events.GAS_LIMIT:
                self.outcome, self.reason = "gas_limit", events.limit_reason(self.y, self.params, self.gas)
            elif kind == events.STOP:  # held for good where it stopped
                return self.settle()
            return True
        if kind in events.BOUNDARY_ONLY:
            self.just_fired = kind
        self.moving, self.head_out = rule.moving, rule.head_out
        if rule.mode_changed or steps.lands_past_jump(kind, self.params):  # no parabola across it
            self.peaks.restart(self.t, self.y, self.moving)
        return False

    def settle(self) -> bool:
        """End the run here, the robot held for good (:func:`pneulaunch.solvers.steps.is_settled`)."""
        self.located.append((events.SETTLED, float(self.t), float(self.y[X])))
        last = self.y.copy()  # the histories end on the state held (a stop's velocity exactly 0)
        self.pieces.append((lambda times: last[:, None], self.t, self.t, False))
        return True

    def fail(self, reason: str) -> bool:
        self.outcome, self.reason = "failed", reason
        return True

    def finish(self) -> ReferenceRun:
        """The run's record, summary, events and balances."""
        p, y = self.params, self.y
        if self.outcome == "stalled" and not self.reason:
            self.reason = _stall_reason(self.located, y, p, self.options.max_time, self.peak_breakaway)
        if not self.pieces:  # failed before the first segment: the histories hold the last good state
            last = y.copy()
            self.pieces.append((lambda times: last[:, None], self.t, self.t, self.moving))
        found = self.peaks.refine()
        start = next((time for kind, time, _ in self.located if kind == events.START), math.nan)
        record = steps.run_record(
            OUTCOME_NAMES.index(self.outcome),
            self.t,
            start,
            found["acceleration"][0],
            found["acceleration"][1],
            found["tube_pressure"][0],
            found["tube_pressure"][1],
            found["tube_temperature"][0],
            float(self.peaks.velocity[PEAK]),
            float(self.peaks.where[1]),
            y,
            self.y0[M_B],
            stored_energy(p),
            p,
        )
        balances = budgets(self.y0, y, p)
        figures = run_summary(
            self.outcome,
            self.reason,
            record,
            p.robot_mass,
            p.ambient_pressure,
            balances,
            coast_inputs(p._asdict()),
        )
        solver = {
            "method": self.parts.method,
            "model_code": "compiled" if self.parts.compiled else "python",
            "rtol": self.options.rtol,
            "atol": self.options.atol,
            "rhs_evaluations": self.evaluations,
            "segments": len(self.pieces),
            "wall_time_s": wallclock.perf_counter() - self.started,
        }
        return ReferenceRun(
            self.outcome,
            self.reason,
            record,
            figures,
            events.sequence(self.located, p, self.t),
            balances,
            solver,
            y,
            self.peaks.mach,
            self.peaks.coldest,
            self.pieces,
            self.options.output_interval,
            self.parts.derived,
        )


def stored_energy(params: LaunchParameters) -> float:
    """The energy stored in the charge [J] (:func:`pneulaunch.thermo.stored_energy`; for a real
    gas its compiled twin: the isentrope's two nested bisections cost 0.1 s in Python)."""
    mass = thermo.initial_charge(params)
    if not thermo.is_real(params):
        return thermo.stored_energy(mass, params)
    from pneulaunch import parts
    from pneulaunch.solvers.compiled import compiled_modules

    return float(compiled_modules(parts.in_use(params))["pneulaunch.thermo"].stored_energy(mass, params))


def _stall_reason(
    located: list[tuple[int, float, float]],
    y: np.ndarray,
    params: LaunchParameters,
    horizon: float,
    peak_margin: float,
) -> str:
    settled = bool(located) and located[-1][0] == events.SETTLED
    held = ""
    if settled:  # the gases evened out below the breakaway force (events.settled_margin)
        held = f", held for good from t = {located[-1][1]:.4g} s"
        located = located[:-1]
    if not any(kind == events.START for kind, _, _ in located):
        peak_force = peak_margin + params.friction
        within = "" if settled else f" in {horizon:g} s"
        return (
            f"the pressure force never exceeded the static resistance{within} "
            f"(peak {peak_force:.4g} N against {params.friction:.4g} N){held}"
        )
    if located and located[-1][0] == events.STOP:
        return f"robot stopped in the tube at x = {y[X]:.4g} m of {params.tube_length:g} m{held}"
    return f"robot still in the tube at x = {y[X]:.4g} m after max_time = {horizon:g} s"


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


__all__ = ["HISTORY_NAMES", "ReferenceRun", "SolverOptions", "integrate"]
