"""The batch kernel: one launch integrated by an adaptive Dormand-Prince 5(4) method with events.

Written as plain Python over :mod:`pneulaunch.model` and compiled by numba through
:mod:`pneulaunch.solvers.compiled` (which points ``model`` at its compiled twin); it also runs
uncompiled, slowly, which the tests use to check it line by line.

Why our own integrator: scipy's ``solve_ivp`` cannot be called from compiled code, and the
numba-compatible ODE packages on PyPI have no event location. What this one does is exactly
what the reference solver does with the same model: integrate segment by segment between the
valve law's kinks, switch the robot between rest and motion at the breakaway and stop
events, mark the head at the muzzle, end at exit or at ``max_time``. Events are located on the
cubic Hermite interpolant of the step (from the states and slopes at both ends, which
Dormand-Prince has for free) and the state at the event is then computed by a real step to it.

Method: Dormand & Prince (1980), coefficients from Hairer, Norsett & Wanner, *Solving Ordinary
Differential Equations I*, 2nd ed., Table 5.2; error norm and step control as in scipy's RK45.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from pneulaunch import events, model, parts, summary, thermo
from pneulaunch.physics import valve
from pneulaunch.solvers import steps
from pneulaunch.solvers._unowned import unowned

# How many leading states the stages integrate (pneulaunch.parts.looped_states; -1: all). The
# compiled solver sets it per part set; the rest of the state keeps its initial value.
LOOPED_STATES = parts.looped_states(parts.ALL_PARTS)

# A summary row: the run's record (the fields of summary.RunRecord), then the right-hand-side
# evaluations, the number of located events and the first MAX_LOGGED of them as
# (code, time [s], displacement [m]) triples.
RHS_EVALUATIONS = summary.N_RECORD
N_EVENTS = summary.N_RECORD + 1
EVENT_LOG = summary.N_RECORD + 2
MAX_LOGGED = 24
N_COLUMNS = EVENT_LOG + 3 * MAX_LOGGED

MAX_STEPS = 200_000

# Dormand-Prince 5(4) tableau.
C2, C3, C4, C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
A21 = 1.0 / 5.0
A31, A32 = 3.0 / 40.0, 9.0 / 40.0
A41, A42, A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
A51, A52, A53, A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
A61, A62, A63, A64, A65 = 9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0
B1, B3, B4, B5, B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
# error weights: b - b_hat
E1, E3, E4, E5, E6, E7 = (
    71.0 / 57600.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
)


def rates(t: float, y: np.ndarray, p: parts.LaunchParameters, moving: bool, out: np.ndarray) -> None:
    """The model's state derivative into ``out`` (the function the reference solver integrates)."""
    model.evaluate_into(t, y, p, moving, out)


def dp_step(t, y, h, K, p, moving, work, y_new, error):  # noqa: N803
    """One Dormand-Prince step of size h from (t, y); K[0] holds the slope at (t, y).

    Writes the stages into K[1:7] (K[6] is the slope at the new state), the new state into
    y_new and the local error estimate into error. Written as loops over the state so the hot
    path allocates nothing but the model's rate vectors; each stage reads only the stages it
    needs (a NaN left in K by a rejected trial step must not leak into the next one).
    """
    n = LOOPED_STATES if LOOPED_STATES > 0 else y.size
    for i in range(n):
        work[i] = y[i] + h * (A21 * K[0, i])
    rates(t + C2 * h, work, p, moving, K[1])
    for i in range(n):
        work[i] = y[i] + h * (A31 * K[0, i] + A32 * K[1, i])
    rates(t + C3 * h, work, p, moving, K[2])
    for i in range(n):
        work[i] = y[i] + h * (A41 * K[0, i] + A42 * K[1, i] + A43 * K[2, i])
    rates(t + C4 * h, work, p, moving, K[3])
    for i in range(n):
        work[i] = y[i] + h * (A51 * K[0, i] + A52 * K[1, i] + A53 * K[2, i] + A54 * K[3, i])
    rates(t + C5 * h, work, p, moving, K[4])
    for i in range(n):
        work[i] = y[i] + h * (A61 * K[0, i] + A62 * K[1, i] + A63 * K[2, i] + A64 * K[3, i] + A65 * K[4, i])
    rates(t + h, work, p, moving, K[5])
    for i in range(n):
        y_new[i] = y[i] + h * (B1 * K[0, i] + B3 * K[2, i] + B4 * K[3, i] + B5 * K[4, i] + B6 * K[5, i])
    rates(t + h, y_new, p, moving, K[6])
    for i in range(n):
        error[i] = h * (
            E1 * K[0, i] + E3 * K[2, i] + E4 * K[3, i] + E5 * K[4, i] + E6 * K[5, i] + E7 * K[6, i]
        )


def hermite(y0, f0, y1, f1, h, s):
    """Cubic Hermite interpolant of a step at the fraction s in [0, 1]."""
    h00 = (1.0 + 2.0 * s) * (1.0 - s) ** 2
    h10 = s * (1.0 - s) ** 2
    h01 = s * s * (3.0 - 2.0 * s)
    h11 = s * s * (s - 1.0)
    return h00 * y0 + h10 * h * f0 + h01 * y1 + h11 * h * f1


def locate(kind, t, y, f0, y1, f1, h, p, s_hi):
    """Fraction s in (0, s_hi] of the step at which event ``kind`` crosses zero.

    Illinois iterations on the interpolant; the event function must be <= 0 at s = 0 and > 0
    at s_hi.
    """
    lo, hi = 0.0, s_hi
    g_lo = events.value(kind, t, y, p)
    g_hi = events.value(kind, t + s_hi * h, hermite(y, f0, y1, f1, h, s_hi), p)
    side = 0
    s = 1.0
    for _ in range(100):
        if g_hi == g_lo:
            break
        s = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
        g = events.value(kind, t + s * h, hermite(y, f0, y1, f1, h, s), p)
        if g > 0.0:
            hi, g_hi = s, g
            if side == 1:
                g_lo *= 0.5
            side = 1
        else:
            lo, g_lo = s, g
            if side == -1:
                g_hi *= 0.5
            side = -1
        if hi - lo < 1e-14:
            break
    return hi


def refine_event(kind, t, y, h, s, K, p, moving, work, y_new, error):  # noqa: N803
    """Step to the event: secant iterations on real steps from the interpolant's estimate s.

    Returns (step size, right-hand-side evaluations used); leaves the state there in y_new.
    The interpolant alone can miss the root by more than the tolerance on a long step.
    """
    g_start = events.value(kind, t, y, p)
    a, g_a = 0.0, g_start
    step = s * h
    used = 0
    for _ in range(4):
        dp_step(t, y, step, K, p, moving, work, y_new, error)
        used += 6
        g = events.value(kind, t + step, y_new, p)
        if g == g_a or abs(g) <= 1e-12 * (1.0 + abs(g_start)):
            break
        a, g_a, step = step, g, step - g * (step - a) / (g - g_a)
        if not (0.0 < step <= h):
            step = s * h
            dp_step(t, y, step, K, p, moving, work, y_new, error)
            used += 6
            break
    return step, used


def velocity_dip(v0, a0, v1, a1, h):
    """Fraction s of the step where the interpolated velocity is lowest, if it dips below zero.

    The velocity's cubic Hermite interpolant (from v and dv/dt at both ends) can go negative
    inside a step whose ends are both positive: a robot that stops for an instant. Returns the
    fraction of its minimum when that minimum is negative, else -1.
    """
    b = h * a0
    cubic = 2.0 * v0 + b - 2.0 * v1 + h * a1
    square = -3.0 * v0 - 2.0 * b + 3.0 * v1 - h * a1
    best_s, best_v = -1.0, 0.0
    # roots of the derivative 3 cubic s^2 + 2 square s + b in (0, 1)
    first, second = math.nan, math.nan
    if cubic == 0.0:
        if square != 0.0:
            first = -b / (2.0 * square)
    else:
        disc = square * square - 3.0 * cubic * b
        if disc < 0.0:
            return -1.0
        root = math.sqrt(disc)
        first = (-square - root) / (3.0 * cubic)
        second = (-square + root) / (3.0 * cubic)
    for s in (first, second):
        if 0.0 < s < 1.0:
            v = ((cubic * s + square) * s + b) * s + v0
            if v < best_v:
                best_s, best_v = s, v
    return best_s


def error_norm(error, y, y_new, rtol, atol, weights):
    """RMS of the error scaled by atol + rtol |y| (as scipy's RK45), over the states with
    weight 1 (:func:`pneulaunch.model.controlled_states`) among those integrated."""
    total = 0.0
    count = 0.0
    for i in range(LOOPED_STATES if LOOPED_STATES > 0 else y.size):
        if weights[i] > 0.0:
            scale = atol[i] + rtol * max(abs(y[i]), abs(y_new[i]))
            total += (error[i] / scale) ** 2
            count += 1.0
    return math.sqrt(total / count)


def log_event(out, kind, t, x):
    """Append event ``kind`` at time t [s] and displacement x [m] to the row's event log."""
    count = int(out[N_EVENTS])
    if count < MAX_LOGGED:
        out[EVENT_LOG + 3 * count] = kind
        out[EVENT_LOG + 3 * count + 1] = t
        out[EVENT_LOG + 3 * count + 2] = x
    out[N_EVENTS] = count + 1


def earliest_event(
    t,
    y,
    y_new,
    K,  # noqa: N803
    step,
    p,
    moving,
    head_out,
    gap_open,
    last_kind,
    g_start,
    g_end,
    known,
    computed,
):
    """(kind, fraction of the step) of the earliest watched event that crosses zero in the
    accepted step from (t, y) to y_new, or (-1, 2.0) for none; at rest the breakaway decides the
    step. The event functions at the start come from ``g_start`` where ``known``, those at the end
    go into ``g_end`` (``computed`` marks them)."""
    kind = -1
    s_event = 2.0
    computed[:] = False
    for candidate in range(events.N_LOCATED):
        if candidate == events.START or not events.watched(candidate, moving, head_out, gap_open):
            continue
        if candidate == last_kind and candidate >= events.GAP_BAND_ABOVE:
            continue  # a gap band just fired: the state sits on it
        g_old = g_start[candidate] if known[candidate] else events.value(candidate, t, y, p)
        g_new = events.value(candidate, t + step, y_new, p)
        g_end[candidate], computed[candidate] = g_new, True
        s_hi = 1.0
        if candidate == events.STOP:
            # the velocity starts at zero, so a stop right after a start is g_old == 0
            crossed = g_old <= 0.0 < g_new
            if not crossed:  # or it touches zero inside the step
                s_hi = velocity_dip(y[model.V], K[0, model.V], y_new[model.V], K[6, model.V], step)
                crossed = s_hi > 0.0
        else:
            crossed = g_old < 0.0 <= g_new
        if crossed:
            s = locate(candidate, t, y, K[0], y_new, K[6], step, p, s_hi)
            if s < s_event:
                kind, s_event = candidate, s
    if events.watched(events.START, moving, head_out, gap_open):
        # at rest the breakaway decides the step: it ends it wherever it falls
        g_old = g_start[events.START] if known[events.START] else events.value(events.START, t, y, p)
        g_new = events.value(events.START, t + step, y_new, p)
        g_end[events.START], computed[events.START] = g_new, True
        if g_old < 0.0 < g_new:
            kind = events.START
            s_event = locate(kind, t, y, K[0], y_new, K[6], step, p, 1.0)
    return kind, s_event


# The running peaks of the summary over the accepted steps: one buffer a row (summary.track_peak).
ACCELERATION, PRESSURE, TEMPERATURE, VELOCITY = 0, 1, 2, 3


def start_peaks(peaks, where, t, q, y):
    """Start the peak buffers at time t from the quantities q and the state y; ``where`` holds
    the last step's displacement and the peak velocity's."""
    summary.start_peak(peaks[ACCELERATION], t, q.acceleration)
    summary.start_peak(peaks[PRESSURE], t, q.tube_pressure)
    summary.start_peak(peaks[TEMPERATURE], t, q.tube_temperature)
    summary.start_peak(peaks[VELOCITY], t, y[model.V])
    where[0] = where[1] = y[model.X]


def track_peaks(peaks, where, t, acceleration, y, p):
    """Take the accepted step ending at (t, y), with its ``acceleration`` [m/s^2], into the peaks."""
    summary.track_peak(peaks[ACCELERATION], t, acceleration)
    tube_gas = thermo.tube_state(y[model.M_E], y[model.U_E], y[model.V_E], y[model.M_AIR], p)
    summary.track_peak(peaks[PRESSURE], t, tube_gas.pressure)
    summary.track_peak(peaks[TEMPERATURE], t, tube_gas.temperature)
    summary.track_peak_where(peaks[VELOCITY], where, t, y[model.V], y[model.X])


def integrate(p, mask, rtol, atol_fraction, max_time, out):
    """Integrate one launch (parameters ``p``, part mask ``mask``, see
    :func:`pneulaunch.parts.part_mask`); write its summary row into ``out`` (the column constants)."""
    # long: the driver's state (t, y, h, the mode, the segment, the event functions) lives in
    # locals, which numba keeps in registers; its two loops (segments, then steps) are the
    # driver's control flow, and each step's parts are functions of their own above.
    y = model.initial_state(p)
    atol = atol_fraction * model.state_scales(p)
    weights = model.state_weights(mask, y.size)
    y0_cylinder_mass = y[model.M_B]
    kinks = valve.law_breakpoints(p.opening_law, p.opening_time, p.closing_time, p.table_time)
    gap_open = p.gap_flow_coefficient > 0.0
    t = 0.0
    # the mode and the last event as run-time values, not literals: numba specialises a call on a
    # literal argument, so `moving = False` and `= True` compiled evaluate_into three times (for
    # False, True and bool) and earliest_event twice (-1 and int), 5.5 of the first compile's 47 s
    moving = np.bool_(False)
    head_out = p.robot_length >= p.tube_length
    started = -1.0
    outcome = summary.STALLED
    ended = False  # by an event that ends the run (a stall too: the robot held for good)
    evaluations = 0
    out[N_EVENTS] = 0.0
    h = 1e-4
    h_max = 0.02 * max_time  # long steps would make event location on the interpolant coarse
    n = y.size
    K = np.zeros((7, n))  # noqa: N806 - the stages of the method
    work = y.copy()  # the states beyond LOOPED_STATES keep their initial values in all three
    y_new = y.copy()
    error = np.zeros(n)
    q = model.evaluate_into(t, y, p, moving, K[0])
    evaluations += 1
    peaks = np.empty((4, summary.PEAK_BUFFER))
    where = np.empty(2)
    start_peaks(peaks, where, t, q, y)
    n_steps = 0
    k = 0
    last_kind = np.int64(-1)  # the event of the last accepted step, if any
    # the event functions at the start of the step (known: computed as the last accepted step's
    # end values, which the state has not changed since) and at the end of the trial step
    g_start = np.empty(events.N_LOCATED)
    g_end = np.empty(events.N_LOCATED)
    known = np.zeros(events.N_LOCATED, dtype=np.bool_)
    computed = np.zeros(events.N_LOCATED, dtype=np.bool_)
    while t < max_time and n_steps < MAX_STEPS:
        known[:] = False  # a new segment: the state may have been moved to its start
        while k < kinks.size and kinks[k] <= t:
            k += 1
        segment_end = kinks[k] if k < kinks.size and kinks[k] < max_time else max_time
        if not moving and events.moves_at_segment_start(moving, model.breakaway_margin(t, y, p)):
            moving = np.bool_(True)
            log_event(out, events.START, t, y[model.X])
            if started < 0.0:
                started = t
            rates(t, y, p, moving, K[0])
            evaluations += 1
        elif not moving and steps.is_settled(y, p):
            log_event(out, events.SETTLED, t, y[model.X])
            ended = True
            break
        reached_end = False
        while not reached_end and n_steps < MAX_STEPS:
            n_steps += 1
            step = min(h, h_max, segment_end - t)
            last = step >= segment_end - t
            dp_step(t, y, step, K, p, moving, work, y_new, error)
            evaluations += 6
            norm = error_norm(error, y, y_new, rtol, atol, weights)
            if not (norm <= 1.0):  # also rejects NaN from an overshooting trial state
                factor = 0.2 if not math.isfinite(norm) else max(0.2, 0.9 * norm**-0.2)
                h = step * factor
                if h < 1e-14 * max(1.0, t):
                    outcome = summary.FAILED
                    n_steps = MAX_STEPS
                continue
            kind, s_event = earliest_event(
                t,
                y,
                y_new,
                K,
                step,
                p,
                moving,
                head_out,
                gap_open,
                last_kind,
                g_start,
                g_end,
                known,
                computed,
            )
            if kind >= 0:
                step, used = refine_event(kind, t, y, step, s_event, K, p, moving, work, y_new, error)
                evaluations += used
                last = False
            h = step * min(10.0, max(0.2, 0.9 * max(norm, 1e-10) ** -0.2)) if kind < 0 else h
            t = t + step
            y[:] = y_new
            K[0] = K[6]
            for candidate in range(events.N_LOCATED):  # an event moved the state: recompute
                known[candidate] = computed[candidate] and kind < 0
                g_start[candidate] = g_end[candidate]
            if kind >= 0 and steps.lands_past_jump(kind, p):  # no parabola across the jump
                summary.restart_peak(peaks[ACCELERATION], t, K[0, model.V])
            track_peaks(peaks, where, t, K[0, model.V], y, p)  # K[0]: the slope at the new point
            last_kind = kind
            if kind >= 0:
                rule = steps.after_event(kind, moving, head_out, y, p)
                if rule.reported:
                    log_event(out, kind, t, y[model.X])
                if rule.ends:
                    if kind == events.STOP:  # held for good where it stopped
                        log_event(out, events.SETTLED, t, y[model.X])
                    outcome, ended = rule.outcome, True
                    break
                if kind == events.GAP_BAND_ABOVE or kind == events.GAP_BAND_BELOW:
                    h = 1e-3 * h  # restart small: the gap flow law is steep just ahead
                moving, head_out = rule.moving, rule.head_out
                if kind == events.START and started < 0.0:
                    started = t
                if kind == events.STOP or kind == events.START:
                    rates(t, y, p, moving, K[0])
                    evaluations += 1
                if rule.mode_changed:  # the acceleration jumps here
                    summary.restart_peak(peaks[ACCELERATION], t, K[0, model.V])
            if last:
                t = segment_end
                reached_end = True
        if ended:
            break
    if not ended and n_steps >= MAX_STEPS and t < max_time:
        outcome = summary.FAILED
    record = steps.run_record(
        outcome,
        t,
        started,
        peaks[ACCELERATION, summary.PEAK],
        peaks[ACCELERATION, summary.PEAK_TIME],
        peaks[PRESSURE, summary.PEAK],
        peaks[PRESSURE, summary.PEAK_TIME],
        peaks[TEMPERATURE, summary.PEAK],
        peaks[VELOCITY, summary.PEAK],
        where[1],
        y,
        y0_cylinder_mass,
        thermo.stored_energy(y0_cylinder_mass, p),
        p,
    )
    for i in range(summary.N_RECORD):
        out[i] = record[i]
    out[RHS_EVALUATIONS] = evaluations


def integrate_rows(rows, masks, tables, rtol, atol, max_time):
    """Summaries of many designs, one per row of parameters, in parallel (prange); ``masks``: the
    part mask of each row (:func:`pneulaunch.parts.masks_of_rows`); ``tables``: the valve table's
    two arrays and the real gas's three, shared by all rows."""
    out = np.empty((rows.shape[0], N_COLUMNS))
    for i in prange(rows.shape[0]):
        integrate_row(rows[i], masks[i], tables, rtol, atol, max_time, out[i])
    return out


def integrate_rows_serial(rows, masks, tables, rtol, atol, max_time):
    """:func:`integrate_rows` one design after another: what a batch too small for threads runs
    (``solvers.batch.SERIAL_BELOW``: the optimizers' populations), compiled apart so that their
    first compile skips the parallel loop's passes (about 6 s of the paper's part set's 40)."""
    out = np.empty((rows.shape[0], N_COLUMNS))
    for i in range(rows.shape[0]):
        integrate_row(rows[i], masks[i], tables, rtol, atol, max_time, out[i])
    return out


def integrate_row(row, mask, tables, rtol, atol, max_time, out):
    """One design of :func:`integrate_rows`: its parameters from the row and the shared tables,
    its summary into ``out``."""
    # views without reference counts, shared by every design (solvers/_unowned.py says why)
    table_time, table_fraction = unowned(tables[0]), unowned(tables[1])
    gas_grid, gas_props, gas_sat = unowned(tables[2]), unowned(tables[3]), unowned(tables[4])
    p = model.parameters_from_row(row, table_time, table_fraction, gas_grid, gas_props, gas_sat)
    integrate(p, mask, rtol, atol, max_time, out)


integrate_rows.parallel = True  # compiled with numba's parallel=True (see compiled.py)
# Inlined into the stages by the compiled solver: one copy of the parameters less a stage.
INLINED = ("rates",)
