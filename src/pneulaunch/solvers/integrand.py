"""What the reference solver integrates, chosen by the parts a launch uses (issue 22).

Every launch integrates the Python model (:func:`pneulaunch.model.derivative`) with the
configured scipy method, except one with the gas-dynamic air ahead, whose 120 cell states are
integrated with RK45 (:data:`GAS_DYNAMIC_METHOD`, for the default LSODA) and the compiled model
of its part set, RK45's steps taken in compiled code too (:mod:`pneulaunch.solvers.explicit`), and
whose column is held once it has rung down at rest while the robot is held
(``tests/solvers/test_reference_methods.py``, ``test_explicit.py``; docs/performance.md, "Issue 22").
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any, NamedTuple

import numpy as np

from pneulaunch import events, model, parts, thermo
from pneulaunch.model import (
    DERIVED_UNITS,
    E_AHEAD_OUT,
    M_AHEAD_OUT,
    N_BASE,
    N_SCALARS,
    X,
    derivative,
    evaluate,
    gas_dynamic,
    head_to_muzzle,
    n_states,
    parameters_to_row,
)
from pneulaunch.parts import LaunchParameters
from pneulaunch.physics import ahead
from pneulaunch.solvers import steps


class Integrand(NamedTuple):
    """What integrates a launch: the state derivative, the model's quantities at one state and the
    histories' derived quantities (:data:`DERIVED_NAMES`) at many (for the peaks and the
    histories), the scipy method and its options; with the gas-dynamic column, the same for a
    segment with the column held at rest (None: never held) and the column's departure from rest."""

    derivative: Any  # (t, y, params, moving) -> dy/dt
    evaluate: Any  # (t, y, params, moving) -> Quantities
    derived: Any  # (times, states (n_states, k), moving) -> (k, len(DERIVED_NAMES))
    method: str
    options: dict[str, Any]
    held: Integrand | None = None
    departure: Any = None  # (y) -> float, :func:`_column_departure`
    event: Any = events.value  # (kind, t, y, params) -> float, :func:`pneulaunch.events.value`
    # RK45's steps in compiled code (pneulaunch.solvers.explicit.segment), None: solve_ivp's:
    # (span, y0, rtol, atol, event kinds, settling threshold, moving, cancelled) -> a solve_ivp-like result
    stepper: Any = None
    # what tracks the peaks over the steps (track_series, track_series_where): pneulaunch.solvers.steps
    # or, with the compiled model, its twin (an air dart's 4,000 steps cost 0.1 s in Python)
    tracks: Any = steps
    compiled: bool = False  # the model's numba twins (else its Python functions)


# The method for the gas-dynamic column where the configured one is the default LSODA (measured in
# docs/performance.md, "Issue 22"): the column is CFL-limited, so LSODA stays in its
# non-stiff mode while the robot moves, and at rest, where the column rings down, neither LSODA
# with a banded Jacobian nor BDF with the Jacobian's sparsity gets on (the muzzle's switch between
# outflow and inflow each time the velocity there changes sign); RK45 does, at its stability limit.
GAS_DYNAMIC_METHOD = "RK45"


def integrand(params: LaunchParameters, method: str, model_code: str = "auto") -> Integrand:
    """What integrates a launch: the model's Python functions and the configured method.

    With the real gas (its table lookups and, in the tube, the phase solve of
    :func:`pneulaunch.physics.realgas_energy.fluid_from_energy`) and with the gas-dynamic air ahead (120
    more states, whose cell loop costs 250 us a call in Python against 6 us compiled) their
    numba twins from :mod:`pneulaunch.solvers.compiled`, the
    same source compiled (this module's ``_row_*`` functions are compiled with it), and
    :data:`GAS_DYNAMIC_METHOD` instead of the default LSODA (another configured method is kept: BDF
    and Radau get the Jacobian's sparsity, which saves most of the finite differences). While the robot
    is held and the column has settled at rest (:func:`_column_departure` below the relative tolerance),
    the column's rates are held at zero: the robot's states alone are integrated, with LSODA on
    their banded Jacobian. With ``model_code`` "compiled" (``solver.model_code``) the twins serve
    every part set: the same source, the same figures (bit for bit on the presets' part sets,
    ``tests/solvers/test_reference_methods.py``).
    """
    if model_code != "compiled" and not (gas_dynamic(params) or thermo.is_real(params)):

        def derived(times: np.ndarray, states: np.ndarray, moving: bool) -> np.ndarray:
            return _derived_table(evaluate, times, states, params, moving)

        return Integrand(derivative, evaluate, derived, method, {})
    return _compiled_integrand(params, method)


def _compiled_integrand(params: LaunchParameters, method: str) -> Integrand:
    """:func:`integrand` on the model's numba twins of the launch's part set."""
    from pneulaunch.solvers.compiled import compiled_modules

    twins = compiled_modules(parts.in_use(params))
    twin, tracks = twins["pneulaunch.solvers.integrand"], twins["pneulaunch.solvers.steps"]
    row = parameters_to_row(params)
    arrays = tuple(np.ascontiguousarray(a) for a in params[N_SCALARS:])

    def twin_derivative(t: float, y: np.ndarray, params: LaunchParameters, moving: bool) -> np.ndarray:
        return twin._row_derivative(t, y, row, arrays, moving, False)

    def twin_held(t: float, y: np.ndarray, params: LaunchParameters, moving: bool) -> np.ndarray:
        return twin._row_derivative(t, y, row, arrays, moving, True)

    def twin_evaluate(t: float, y: np.ndarray, params: LaunchParameters, moving: bool) -> Any:
        return twin._row_evaluate(t, y, row, arrays, moving)

    def twin_derived(times: np.ndarray, states: np.ndarray, moving: bool) -> np.ndarray:
        rows = np.ascontiguousarray(np.asarray(states, dtype=float).T)
        return twin._row_table(np.ascontiguousarray(times, dtype=float), rows, row, arrays, moving)

    def twin_departure(y: np.ndarray) -> float:
        return twin._row_departure(y, row, arrays)

    def twin_event(kind: int, t: float, y: np.ndarray, params: LaunchParameters) -> float:
        return twin._row_event(kind, t, y, row, arrays)

    if not gas_dynamic(params):  # the real gas: compiled (its table lookups and the tube's phase
        # solve cost about 1 ms a call in Python), with the configured method
        return Integrand(
            twin_derivative,
            twin_evaluate,
            twin_derived,
            method,
            {},
            event=twin_event,
            tracks=tracks,
            compiled=True,
        )
    method = GAS_DYNAMIC_METHOD if method == "LSODA" else method
    options: dict[str, Any] = {}
    if method in ("BDF", "Radau"):
        options = {"jac_sparsity": _jacobian_sparsity(params)}
    held = None
    if params.blowby_coefficient <= 0.0:  # gas blown by feeds the column: it never holds still
        band = {"lband": N_BASE - 1, "uband": N_BASE - 1}  # the held cells' rows and columns are zero
        held = Integrand(
            twin_held,
            twin_evaluate,
            twin_derived,
            "LSODA",
            band,
            event=twin_event,
            tracks=tracks,
            compiled=True,
        )
    stepper = None
    if method == "RK45":  # scipy's steps cost 0.4 ms of Python each; these some microseconds
        from pneulaunch.solvers import explicit

        stepper = partial(explicit.segment, twins["pneulaunch.solvers.explicit"], row, arrays)

    return Integrand(
        twin_derivative,
        twin_evaluate,
        twin_derived,
        method,
        options,
        held,
        twin_departure,
        twin_event,
        stepper,
        tracks,
        True,
    )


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
    """How far the gas-dynamic column is from rest (:func:`pneulaunch.physics.ahead.departure_from_rest`)."""
    return ahead.departure_from_rest(y, N_BASE, params, head_to_muzzle(y[X], params))


# Compiled with the model (this module is one of pneulaunch.solvers.compiled.SOLVER_MODULES), its
# ``model`` pointing at the numba twins: numba types a LaunchParameters (55 fields) from Python in
# some 20 us a call, a float row and the shared arrays in 2 us, so these take the parameters as
# :func:`pneulaunch.model.parameters_to_row` gives them, the arrays (parts.ARRAY_NAMES) as one tuple.
def _row_derivative(
    t: float,
    y: np.ndarray,
    row: np.ndarray,
    arrays: tuple[np.ndarray, ...],
    moving: bool,
    held: bool,
) -> np.ndarray:
    p = model.parameters_from_row(row, *arrays)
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
    arrays: tuple[np.ndarray, ...],
    moving: bool,
) -> Any:
    p = model.parameters_from_row(row, *arrays)
    return model.evaluate(t, y, p, moving)


def _row_table(
    times: np.ndarray,
    states: np.ndarray,
    row: np.ndarray,
    arrays: tuple[np.ndarray, ...],
    moving: bool,
) -> np.ndarray:
    p = model.parameters_from_row(row, *arrays)
    table = np.empty((len(times), N_DERIVED))
    for k in range(len(times)):
        _fill_row(table, k, model.evaluate(times[k], states[k], p, moving), p.valve_area)
    return table


def _row_departure(
    y: np.ndarray,
    row: np.ndarray,
    arrays: tuple[np.ndarray, ...],
) -> float:
    p = model.parameters_from_row(row, *arrays)
    return _column_departure(y, p)


def _row_event(
    kind: int,
    t: float,
    y: np.ndarray,
    row: np.ndarray,
    arrays: tuple[np.ndarray, ...],
) -> float:
    p = model.parameters_from_row(row, *arrays)
    return events.value(kind, t, y, p)


def settled(departure: Any, threshold: float) -> Any:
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


def asking(derivative: Any, cancelled: Callable[[], bool] | None) -> Any:
    """``derivative``, asking ``cancelled`` first at each evaluation (itself where None)."""
    if cancelled is None:
        return derivative

    def asked(t: float, y: np.ndarray, *args: Any) -> np.ndarray:
        if cancelled():
            from pneulaunch.errors import CancelledError

            raise CancelledError(f"the launch was cancelled at t = {t:.6g} s")
        return derivative(t, y, *args)

    return asked
