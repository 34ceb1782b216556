"""The events of a launch, defined once for every integrator.

An event is where the robot's mode or the model's smoothness changes. Each located event has
an event function that rises through zero where it happens (:func:`value`), a rule for when it
is watched (:func:`watched`) and the mode it leaves the robot in (:func:`next_mode`). The
reference solver (scipy) and the compiled batch kernel both read this module: the kernel
branches on the integer codes below as numba globals, the reference solver on the same codes,
and both report the events they found as :class:`Event` records with the names of
:data:`NAMES`, so that their sequences can be compared event by event.

The valve's scheduled events (fully open, closing, closed) are not located: they follow from
the opening law (:func:`valve_events`).

The robot has two modes: at rest (``moving`` false) it waits until the pressure force beats
the static friction; moving, it obeys eq. (18) until it exits (tail past the muzzle) or its
velocity falls to zero with the pressure force no longer beating friction (it stops and waits
for a new breakaway).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from pneulaunch import model, thermo
from pneulaunch.parts import REAL_GAS
from pneulaunch.physics import ahead, realgas, robot, tube, valve
from pneulaunch.thermo import LIMIT_NAMES, TABLE_RANGE, TRIPLE_POINT  # noqa: F401 - the limits

# Located events (integer codes: the compiled kernel branches on them).
EXIT = 0  # the tail passes the muzzle: the run ends
STOP = 1  # the velocity falls to zero: the robot stops, unless the pressure still beats friction
HEAD_OUT = 2  # the head reaches the muzzle: the water column ahead is gone (a kink in the mass)
START = 3  # the pressure force beats the static friction: the robot starts moving
GAP_BAND_ABOVE = 4  # the tube pressure falls into the band around ambient where the gap law is steep
GAP_BAND_BELOW = 5  # ... or climbs into it: both only end a step, so the next one starts small
GAS_LIMIT = 6  # the real gas reaches a limit of its model (gas_limit): the run ends
SETTLED = 7  # a robot at rest is held for good (settled_margin): the run ends, stalled
N_LOCATED = 8
# Scheduled events of the valve law.
VALVE_FULLY_OPEN = 8
VALVE_CLOSING = 9
VALVE_CLOSED = 10
VALVE_LARGEST_OPENING = 11  # a valve that starts to close before it is fully open
# How near the gases must be to rest for a held robot to have settled (settled_margin) [-]:
# the cylinder's and the tube's pressures to each other, the gas-dynamic column to the ambient.
SETTLED_SPREAD = 1e-3

NAMES = (
    "exit",
    "stop",
    "head_out",
    "start",
    "gap_band_above",
    "gap_band_below",
    "gas_limit",
    "settled",
    "valve_fully_open",
    "valve_closing",
    "valve_closed",
    "valve_largest_opening",
)
DESCRIPTIONS = (
    "robot's tail passes the muzzle",
    "robot stops in the tube",
    "robot's head reaches the muzzle",
    "robot starts moving",
    "tube pressure falls to near ambient",
    "tube pressure rises to near ambient",
    "the real gas reaches a limit of its model",
    "robot held for good: the gases have evened out below the breakaway force",
    "valve fully open",
    "valve starts to close",
    "valve closed",
    "valve at its largest opening",
)
# Events that only end an integration step: not part of a run's reported events.
BOUNDARY_ONLY = (GAP_BAND_ABOVE, GAP_BAND_BELOW)


@dataclass(frozen=True)
class Event:
    """Something that happened during a launch at ``time`` [s]; ``name`` is one of :data:`NAMES`."""

    name: str
    time: float
    description: str

    def to_dict(self) -> dict[str, Any]:
        """As a JSON-ready mapping."""
        return {"name": self.name, "time_s": self.time, "description": self.description}


def value(kind: int, t: float, y: np.ndarray, p: model.LaunchParameters) -> float:
    """The event function of ``kind``: it rises through zero where the event happens.

    exit: tail position minus tube length [m]; stop: minus the velocity [m/s]; head out: head
    position minus tube length [m]; start: pressure force minus static friction [N]; gap bands:
    the distance [Pa] of the tube pressure from the band of width ``tube.GAP_EVENT_BAND`` around
    ambient, from above or below.
    """
    if kind == EXIT:
        return exit_margin(t, y, p)
    if kind == STOP:
        return -stop_margin(t, y, p)
    if kind == HEAD_OUT:
        return head_margin(t, y, p)
    if kind == GAP_BAND_ABOVE:
        return gap_band_entry_from_above(t, y, p)
    if kind == GAP_BAND_BELOW:
        return gap_band_entry_from_below(t, y, p)
    if kind == GAS_LIMIT:
        return gas_limit_margin(t, y, p)
    if kind == SETTLED:
        return settled_margin(t, y, p)
    return model.breakaway_margin(t, y, p)


def settled_margin(t: float, y: np.ndarray, p: model.LaunchParameters) -> float:
    """Rises through zero where a robot at rest is held for good [-]: the valve's flow is over
    (the cylinder's and the tube's pressures within :data:`SETTLED_SPREAD` of each other), the
    gas-dynamic column has rung down (within the same share of rest) and even the two gases
    mixed at rest (:func:`pneulaunch.thermo.mixed_pressure`, the most the tube can reach, or
    the tube's or the ambient pressure if higher) push the robot less than the static
    friction. Nothing can then move it: the run ends, stalled, instead of integrating a launch
    at rest to the horizon (issue 23)."""
    to_muzzle = model.head_to_muzzle(y[model.X], p)
    p_b, p_e = model.cylinder_pressure(y, p), model.tube_pressure(y, p)
    spread = SETTLED_SPREAD - abs(p_b - p_e) / max(p_b, p_e)
    calm = SETTLED_SPREAD
    if ahead.is_gas_dynamic(p) and ahead.column_solved(p, to_muzzle):
        calm -= ahead.departure_from_rest(y, model.N_BASE, p, to_muzzle)
    mixed = thermo.mixed_pressure(
        y[model.M_B], y[model.T_B], y[model.M_E], y[model.U_E], y[model.V_E], y[model.M_AIR], p
    )
    if not math.isfinite(mixed):
        return -1.0
    bound = max(mixed, p_e, p.ambient_pressure)
    area = robot.drive_area(p.robot_area, p.bore_area, robot.sealed(p))
    held = -model.breakaway_margin_at(bound, y, p) / (bound * area)
    return min(held, spread, calm)


class GasMargins(NamedTuple):
    """Relative distances [-] of the real gas from its limits, positive inside (:func:`gas_limit_margins`)."""

    cylinder_above_table: float  # the cylinder's temperature above the table's lowest
    cylinder_below_table: float  # ... below its highest
    tube_above_table: float  # the tube's temperature above the table's lowest
    tube_below_table: float  # ... below its highest
    cylinder_dry_ice: float  # the cylinder's charge from dry ice


# the limit each margin guards (a LIMIT_NAMES code), in the order of GasMargins
MARGIN_LIMITS = (TABLE_RANGE, TABLE_RANGE, TABLE_RANGE, TABLE_RANGE, TRIPLE_POINT)


def gas_limit_margins(y: np.ndarray, p: model.LaunchParameters) -> GasMargins:
    """The real gas's :class:`GasMargins` at state y: the cylinder's and the tube's temperature
    from the table's lowest and highest and, where the table reaches below the triple point (CO2),
    the cylinder's charge from dry ice: above the triple temperature, or a vapour thinner than the
    sublimation line's. The tube's charge has no limit of its phase: it may be wet or, below the
    triple point, hold dry ice (a homogeneous mixture, ``realgas_energy.fluid_from_energy``).
    """
    grid = p.gas_grid
    low, high = grid[realgas.G_T0], realgas.highest_temperature(grid)
    t_b, t_e = y[model.T_B], model.tube_temperature(y, p)
    triple = grid[realgas.G_TTRIPLE]
    dry_ice = 1.0
    if low < triple and t_b < grid[realgas.G_TC]:
        rho_v = realgas.saturation(t_b, grid, p.gas_sat)[2]
        dry_ice = max((t_b - triple) / triple, 1.0 - y[model.M_B] / p.cylinder_volume / rho_v)
    return GasMargins(
        (t_b - low) / low,
        (high - t_b) / high,
        (t_e - low) / low,
        (high - t_e) / high,
        dry_ice,
    )


def gas_limit_margin(t: float, y: np.ndarray, p: model.LaunchParameters) -> float:
    """Minus the smallest of :func:`gas_limit_margins` [-]: rises through zero where the real gas
    reaches a limit of its model; -1 for the ideal gas, which has none."""
    if REAL_GAS and thermo.is_real(p):
        return -min(gas_limit_margins(y, p))
    return -1.0


def gas_limit(y: np.ndarray, p: model.LaunchParameters) -> int:
    """The limit (:data:`LIMIT_NAMES` code) the real gas is nearest to at state y: where a run
    ended at its gas-limit event, the one it reached; 0 for the ideal gas."""
    if REAL_GAS and thermo.is_real(p):
        margins = gas_limit_margins(y, p)
        nearest = 0
        for k in range(len(MARGIN_LIMITS)):
            if margins[k] < margins[nearest]:
                nearest = k
        return MARGIN_LIMITS[nearest]
    return 0


def gap_band_entry_from_above(t: float, y: np.ndarray, p: model.LaunchParameters) -> float:
    """GAP_EVENT_BAND minus (tube - ambient) pressure [Pa]: rises through zero as the tube
    pressure falls into the band around ambient where the gap flow law is steep."""
    return tube.GAP_EVENT_BAND - (model.tube_pressure(y, p) - p.ambient_pressure)


def gap_band_entry_from_below(t: float, y: np.ndarray, p: model.LaunchParameters) -> float:
    """(tube - ambient) pressure plus GAP_EVENT_BAND [Pa]: rises through zero as the tube
    pressure climbs into the band around ambient."""
    return model.tube_pressure(y, p) - p.ambient_pressure + tube.GAP_EVENT_BAND


def exit_margin(t: float, y: np.ndarray, p: model.LaunchParameters) -> float:
    """Tail position minus tube length [m]; the robot exits where it turns positive."""
    return y[model.X] - p.tube_length


def head_margin(t: float, y: np.ndarray, p: model.LaunchParameters) -> float:
    """Head position minus tube length [m]; the water column ahead is gone where it turns
    positive (gas-dynamic: where the column is no longer solved, just before)."""
    end = ahead.END_FRACTION * ahead.ahead_length(p) if ahead.is_gas_dynamic(p) else 0.0
    return y[model.X] + p.robot_length - p.tube_length + end


def stop_margin(t: float, y: np.ndarray, p: model.LaunchParameters) -> float:
    """Robot velocity [m/s]; a moving robot stops where it falls to zero."""
    return y[model.V]


def limit_reason(y: np.ndarray, p: model.LaunchParameters, gas: str) -> str:
    """The one-line reason of a run that ended at a real-gas limit (state y there)."""
    code = gas_limit(y, p)
    t_b, t_e = y[model.T_B], model.tube_temperature(y, p)
    grid = p.gas_grid
    if code == TRIPLE_POINT:
        return (
            f"the {gas} in the cylinder reached its triple point ({grid[realgas.G_TTRIPLE]:.5g} K) at "
            f"{t_b:.4g} K: dry ice would form, which the model does not follow"
        )
    low, high = grid[realgas.G_T0], realgas.highest_temperature(grid)
    return (
        f"the {gas} left its real-gas table ({low:g}-{high:g} K): cylinder at {t_b:.4g} K, "
        f"tube at {t_e:.4g} K"
    )


def watched(kind: int, moving: bool, head_out: bool, gap_open: bool) -> bool:
    """Whether event ``kind`` is located in the present mode.

    Moving: exit, stop and (until it has happened) head out; at rest: start; with an open gap
    (``gap_open``: a gap flow coefficient > 0) the two gap bands in either mode; the gas limit
    always where the real gas is compiled in (its event function is constant for the ideal gas).
    """
    if kind == EXIT or kind == STOP:  # noqa: SIM109 - compiled by numba, kept scalar
        return moving
    if kind == GAS_LIMIT:  # the ideal gas's event function is constant: a kernel without the
        return REAL_GAS  # real gas (pneulaunch.parts) does not watch it
    if kind == SETTLED:
        return not moving
    if kind == HEAD_OUT:
        return moving and not head_out
    if kind == START:
        return not moving
    return gap_open


def next_mode(kind: int, moving: bool, breakaway_margin: float) -> bool:
    """The robot's mode (moving or not) after event ``kind``.

    ``breakaway_margin``: pressure force minus static friction at the event [N]. A start sets
    the robot moving; at a stop (velocity zero) it stays moving only while the pressure still
    beats friction, else it is held until a new start; the others leave the mode as it is.
    """
    if kind == START:
        return True
    if kind == STOP:
        return breakaway_margin > 0.0
    return moving


def moves_at_segment_start(moving: bool, breakaway_margin: float) -> bool:
    """The mode at the start of an integration segment: a robot at rest that nothing holds
    (margin >= 0, for example without any friction) moves from there on."""
    return moving or breakaway_margin >= 0.0


def valve_events(p: model.LaunchParameters, horizon: float) -> list[tuple[int, float]]:
    """The valve's scheduled events up to ``horizon`` [s], as (code, time [s]) pairs.

    ``valve_fully_open`` where the open fraction first reaches 1; a valve that starts to close
    before that (``closing_time`` < ``opening_time``, or a table that never reaches 1) has
    ``valve_largest_opening`` instead, where its fraction is largest; ``valve_closing`` and
    ``valve_closed`` where the closing starts and where the fraction is back at 0.
    """
    events: list[tuple[int, float]] = []
    if p.opening_law == valve.TABLE:
        top = float(np.max(p.table_fraction))
        first_top = int(np.argmax(p.table_fraction >= top))
        events.append(
            (VALVE_FULLY_OPEN if top >= 1.0 else VALVE_LARGEST_OPENING, float(p.table_time[first_top]))
        )
        shut = np.flatnonzero(p.table_fraction[first_top:] <= 0.0)
        if top > 0.0 and shut.size:
            events.append((VALVE_CLOSED, float(p.table_time[first_top + shut[0]])))
        return [(kind, time) for kind, time in events if time <= horizon]
    if p.opening_law == valve.INSTANT:
        events.append((VALVE_FULLY_OPEN, 0.0) if p.closing_time > 0.0 else (VALVE_CLOSED, 0.0))
    elif p.closing_time >= p.opening_time:
        events.append((VALVE_FULLY_OPEN, p.opening_time))
    else:
        events.append((VALVE_LARGEST_OPENING, _largest_opening_time(p)))
    if math.isfinite(p.closing_time) and not (p.opening_law == valve.INSTANT and p.closing_time <= 0.0):
        events.append((VALVE_CLOSING, p.closing_time))
        shut = p.closing_time + (0.0 if p.opening_law == valve.INSTANT else p.opening_time)
        events.append((VALVE_CLOSED, shut))
    return sorted(((kind, time) for kind, time in events if time <= horizon), key=lambda e: e[1])


def _largest_opening_time(p: model.LaunchParameters) -> float:
    """When a ramp valve that closes before it is fully open is open the widest [s]."""
    if p.opening_law == valve.LINEAR:
        return 0.5 * (p.opening_time + p.closing_time)  # where (t/t_i)(1 - (t - t_c)/t_i) peaks
    from scipy.optimize import minimize_scalar

    found = minimize_scalar(
        lambda t: (
            -valve.opening_fraction(
                t, p.opening_law, p.opening_time, p.closing_time, p.table_time, p.table_fraction
            )
        ),
        bounds=(p.closing_time, p.opening_time),
        method="bounded",
        options={"xatol": 1e-12 * p.opening_time},
    )
    return float(found.x)


def record(
    kind: int, time: float, displacement: float = 0.0, repeat: bool = False, fraction: float | None = None
) -> Event:
    """The :class:`Event` of a run: ``kind`` at ``time`` [s]; a stop names where the robot
    stopped (``displacement`` [m]); a ``repeat`` start is the robot moving again; the largest
    opening of a valve names its open ``fraction``."""
    description = DESCRIPTIONS[kind]
    if kind == VALVE_LARGEST_OPENING and fraction is not None:
        description = f"valve at its largest opening, {fraction:.1%} of its area"
    if kind == STOP:
        description = f"robot stops in the tube at x = {displacement:.4g} m"
    elif kind == START and repeat:
        description = "robot moves again"
    return Event(NAMES[kind], float(time), description)


def sequence(
    located: list[tuple[int, float, float]], p: model.LaunchParameters, horizon: float
) -> list[Event]:
    """A run's events in time order: the located ones, (code, time [s], displacement [m]) in
    the order found, with the valve's scheduled events up to ``horizon`` [s]."""
    events = []
    starts = 0
    for kind, time, x in located:
        if kind in BOUNDARY_ONLY:
            continue
        events.append(record(kind, time, x, repeat=kind == START and starts > 0))
        starts += kind == START
    for kind, time in valve_events(p, horizon):
        fraction = valve.opening_fraction(
            time, p.opening_law, p.opening_time, p.closing_time, p.table_time, p.table_fraction
        )
        events.append(record(kind, time, fraction=fraction))
    return sorted(events, key=lambda e: e.time)


# Inlined into their callers by the compiled solver (numba's IR inlining, see thermo.INLINED).
INLINED = (
    "gas_limit_margin",
    "gap_band_entry_from_above",
    "gap_band_entry_from_below",
    "exit_margin",
    "head_margin",
    "stop_margin",
)
