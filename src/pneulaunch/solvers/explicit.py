"""The reference solver's compiled RK45: scipy's explicit method, its loop in numba (issue 22).

A launch with the gas-dynamic air ahead is integrated with RK45 at the column's stability limit
(:data:`pneulaunch.solvers.integrand.GAS_DYNAMIC_METHOD`): an air dart takes some 4,000 steps,
and scipy's ``solve_ivp`` spends about 0.4 ms of Python a step around a 6-evaluation step whose
compiled derivative costs a few microseconds. :func:`steps` takes the steps in compiled code
instead, from this module's compiled twin (:mod:`pneulaunch.solvers.compiled`), with the same
method as scipy's ``RK45``: the Dormand-Prince 5(4) stages of the batch kernel
(:func:`pneulaunch.solvers._kernel.dp_step`), the error's RMS over every state scaled by
``atol + rtol max(|y|, |y_new|)``, scipy's step-size rule (safety 0.9, factors 0.2 to 10, no
growth right after a rejection), its first step (Hairer, Norsett & Wanner, *Solving Ordinary
Differential Equations I*, 2nd ed., II.4) and its quartic dense output (Shampine 1986, the
coefficients of scipy's ``RK45.P``; ``tests/solvers/test_explicit.py`` checks them against
scipy's). :func:`segment` stops at the first step over which a watched event rises through zero
and locates it on that step's interpolant with Brent's method, as ``solve_ivp`` does, so that
the reference solver reads the same solution object from either.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from pneulaunch import events, model
from pneulaunch.physics import ahead
from pneulaunch.solvers._kernel import dp_step, error_norm

SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0  # scipy's RK45 step-size rule
ERROR_EXPONENT = -1.0 / 5.0  # the error estimator is of order 4
# Dense output: the state at the fraction x of a step is y_old + h Q (x, x^2, x^3, x^4) with
# Q = K^T P over the 7 stages (Shampine 1986; scipy's RK45.P, row by row)
P = np.array(
    [
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]
)
STEPPING, FINISHED, EVENT, FAILED = 0, 1, 2, -1  # how a call of _advance ended
EPS = float(np.finfo(float).eps)  # solve_ivp locates events to 4 EPS
CAPACITY = 1024  # steps kept by one call of _advance (the next call goes on from there)


def _rms(values: np.ndarray, scale: np.ndarray) -> float:
    """RMS of values / scale (scipy's ``norm``)."""
    total = 0.0
    for i in range(values.size):
        total += (values[i] / scale[i]) ** 2
    return math.sqrt(total / values.size)


def _slope(t, y, row, arrays, moving):
    """The state derivative at (t, y) (:func:`pneulaunch.model.derivative`)."""
    return model.derivative(t, y, model.parameters_from_row(row, *arrays), moving)


def _first_step(t, y, f, t_bound, rtol, atol, row, arrays, moving):
    """scipy's ``select_initial_step`` for RK45 [s] (one more evaluation of the derivative)."""
    interval = abs(t_bound - t)
    if interval == 0.0:
        return 0.0
    scale = atol + np.abs(y) * rtol
    d0, d1 = _rms(y, scale), _rms(f, scale)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, interval)
    f1 = _slope(t + h0, y + h0 * f, row, arrays, moving)
    d2 = _rms(f1 - f, scale) / h0
    flat = d1 <= 1e-15 and d2 <= 1e-15
    h1 = max(1e-6, h0 * 1e-3) if flat else (0.01 / max(d1, d2)) ** (1.0 / 5.0)
    return min(100.0 * h0, h1, interval)


def _events_at(t, y, row, arrays, kinds, threshold, out):
    """The watched events' functions at (t, y) into ``out``: ``kinds`` of
    :func:`pneulaunch.events.value`, then, if ``threshold`` > 0, the column's settling
    (``threshold`` minus its departure from rest)."""
    p = model.parameters_from_row(row, *arrays)
    for k in range(kinds.size):
        out[k] = events.value(kinds[k], t, y, p)
    if threshold > 0.0:  # pneulaunch.solvers.integrand.settled
        out[kinds.size] = threshold - ahead.departure_from_rest(
            y, model.N_BASE, p, model.head_to_muzzle(y[model.X], p)
        )


def _advance(t, y, f, h_abs, t_bound, rtol, atol, row, arrays, moving, kinds, threshold, g):
    """Up to :data:`CAPACITY` RK45 steps from (t, y) with slope f and step size h_abs, to
    t_bound or through the first step over which a watched event rises through zero (the event
    functions at (t, y) in ``g``).

    Returns (how it ended, steps taken, their end times, end states, dense-output matrices Q,
    the step size for the next step, the slope at the last state, the events' functions at
    the start and the end of the last step, the derivative's evaluations). The step-size rule
    and the acceptance are scipy's ``RungeKutta._step_impl`` line for line.
    """
    n = y.size
    p = model.parameters_from_row(row, *arrays)
    times = np.empty(CAPACITY)
    states = np.empty((CAPACITY, n))
    dense = np.empty((CAPACITY, n, 4))
    K = np.empty((7, n))  # noqa: N806
    work, y_new, error = np.empty(n), np.empty(n), np.empty(n)
    ones = np.ones(n)  # every state's error counts (the kernel's weights: the controlled ones)
    g_new = np.empty(g.size)
    y, f, g, g_old = y.copy(), f.copy(), g.copy(), g.copy()
    evaluations, count, status = 0, 0, STEPPING
    while count < CAPACITY and status == STEPPING:
        if t == t_bound:
            status = FINISHED
            break
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        h_abs = max(h_abs, min_step)
        rejected = False
        while True:
            if h_abs < min_step:
                return FAILED, count, times, states, dense, h_abs, f, g_old, g, evaluations
            t_new = min(t + h_abs, t_bound)
            h = t_new - t
            h_abs = abs(h)
            K[0] = f
            dp_step(t, y, h, K, p, moving, work, y_new, error)
            evaluations += 6
            norm = error_norm(error, y, y_new, rtol, atol, ones)
            if norm < 1.0:
                factor = MAX_FACTOR if norm == 0.0 else min(MAX_FACTOR, SAFETY * norm**ERROR_EXPONENT)
                h_abs *= min(1.0, factor) if rejected else factor
                break
            factor = SAFETY * norm**ERROR_EXPONENT
            h_abs *= factor if factor > MIN_FACTOR else MIN_FACTOR  # a NaN error: the smallest
            rejected = True
        for i in range(n):
            for j in range(4):
                q = 0.0
                for s in range(7):
                    q += K[s, i] * P[s, j]
                dense[count, i, j] = q
        t, times[count] = t_new, t_new
        y[:], f[:] = y_new, K[6]
        states[count] = y
        count += 1
        _events_at(t, y, row, arrays, kinds, threshold, g_new)
        for k in range(g.size):
            if g[k] <= 0.0 <= g_new[k]:  # solve_ivp's rising event
                status = EVENT
        g_old[:] = g
        g[:] = g_new
        if t >= t_bound and status == STEPPING:
            status = FINISHED
    return status, count, times, states, dense, h_abs, f, g_old, g, evaluations


class Steps:
    """The dense output of a run of steps: the state at any time in it (``solve_ivp``'s
    ``OdeSolution`` for RK45), shape (n,) at a float, (n, k) at k times."""

    def __init__(self, times: np.ndarray, states: np.ndarray, dense: np.ndarray) -> None:
        # times and states: the first step's start, then each step's end; dense: each step's Q
        self.times, self.states, self.dense = times, states, dense

    def __call__(self, t: Any) -> np.ndarray:
        at = np.atleast_1d(np.asarray(t, dtype=float))
        k = np.clip(np.searchsorted(self.times, at, side="left") - 1, 0, len(self.dense) - 1)
        h = self.times[k + 1] - self.times[k]
        x = (at - self.times[k]) / h
        powers = np.stack((x, x * x, x**3, x**4), axis=1)  # (k, 4)
        y = self.states[k] + h[:, None] * np.einsum("kij,kj->ki", self.dense[k], powers)
        return y[0] if np.ndim(t) == 0 else y.T


class Segment(NamedTuple):
    """What ``solve_ivp`` returns, as far as the reference solver reads it."""

    t: np.ndarray
    y: np.ndarray  # (n, steps + 1)
    sol: Steps
    t_events: list[np.ndarray]
    y_events: list[np.ndarray]
    nfev: int
    status: int  # 0: reached the end, 1: an event, -1: failed
    message: str


def segment(
    twin: Any,
    row: np.ndarray,
    arrays: tuple[np.ndarray, ...],
    span: tuple[float, float],
    y0: np.ndarray,
    rtol: float,
    atol: np.ndarray,
    kinds: list[int],
    threshold: float,
    moving: bool,
    cancelled: Any = None,
) -> Segment:
    """Integrate from ``span[0]`` to ``span[1]`` or the first event, as ``solve_ivp`` with RK45.

    ``twin`` is this module's compiled twin of the launch's part set, ``row`` and ``arrays``
    the launch's parameters as :func:`pneulaunch.model.parameters_to_row` gives them (and
    ``parts.ARRAY_NAMES``), ``atol`` per state; ``kinds`` the watched
    events (:func:`pneulaunch.events.value`), all terminal and rising through zero; with
    ``threshold`` > 0, the column's settling after them (``settled`` of
    :mod:`pneulaunch.solvers.integrand`), so that ``t_events`` is ordered as the reference
    solver's watchers. ``cancelled`` (a callable, or None) is asked between blocks of steps:
    True raises :class:`~pneulaunch.errors.CancelledError`.
    """
    from scipy.optimize import brentq

    t0, t1 = span
    kind_array = np.asarray(kinds, dtype=np.int64)
    y = np.asarray(y0, dtype=float)
    f = twin._slope(t0, y, row, arrays, moving)
    h_abs = twin._first_step(t0, y, f, t1, rtol, atol, row, arrays, moving)
    g = np.empty(len(kinds) + (threshold > 0.0))
    twin._events_at(t0, y, row, arrays, kind_array, threshold, g)
    times, states, denses, evaluations, t = [np.array([t0])], [y[None, :]], [], 2, t0
    status, g_old = STEPPING, g
    while status == STEPPING:
        if cancelled is not None and cancelled():
            from pneulaunch.errors import CancelledError

            raise CancelledError(f"the launch was cancelled at t = {t:.6g} s")
        status, count, ts, ys, qs, h_abs, f, g_old, g, used = twin._advance(
            t, y, f, h_abs, t1, rtol, atol, row, arrays, moving, kind_array, threshold, g
        )
        evaluations += used
        times.append(ts[:count])
        states.append(ys[:count])
        denses.append(qs[:count])
        if count:
            t, y = float(ts[count - 1]), ys[count - 1]
    sol = Steps(np.concatenate(times), np.concatenate(states), np.concatenate(denses))
    step_times, step_states = sol.times, sol.states
    t_events: list[np.ndarray] = [np.empty(0) for _ in g]
    y_events: list[np.ndarray] = [np.empty((0, y.size)) for _ in g]
    if status == FAILED:
        message = f"the step size fell below 10 ulp of t = {t:.9g} s"
        return Segment(step_times, step_states.T, sol, t_events, y_events, evaluations, -1, message)
    if status == EVENT:  # located on the last step's interpolant, as solve_ivp does
        t_old = float(step_times[-2])

        def value(t: float, k: int) -> float:
            at = np.empty(g.size)
            twin._events_at(t, sol(t), row, arrays, kind_array, threshold, at)
            return float(at[k])

        crossed = [k for k in range(g.size) if g_old[k] <= 0.0 <= g[k]]
        when, k = min((brentq(value, t_old, t, args=(k,), xtol=4 * EPS, rtol=4 * EPS), k) for k in crossed)
        t_events[k], y_events[k] = np.array([when]), sol(when)[None, :]
        step_times = np.append(step_times[:-1], when)
        step_states = np.vstack((step_states[:-1], sol(when)))
    return Segment(step_times, step_states.T, sol, t_events, y_events, evaluations, int(status == EVENT), "")
