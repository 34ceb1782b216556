"""What both drivers do alike: the rule after a located event, the record of a run, the peaks over steps.

The reference solver (:mod:`pneulaunch.solvers.reference`, scipy) and the compiled batch kernel
(:mod:`pneulaunch.solvers._kernel`, numba) integrate the same model with different integrators;
what happens at an event and which figures a run reports are decided here, once, so that the
two cannot drift apart. The kernel compiles this module with the model
(:mod:`pneulaunch.solvers.compiled`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from pneulaunch import events, model, summary, thermo
from pneulaunch.parts import LaunchParameters
from pneulaunch.physics import ahead
from pneulaunch.summary import RunRecord


class AfterEvent(NamedTuple):
    """What a located event does to the run (:func:`after_event`)."""

    ends: bool  # the run ends here (exit, the real gas's limit, a robot held for good)
    outcome: int  # how, where it ends (a code of pneulaunch.summary.OUTCOME_NAMES)
    moving: bool  # the robot's mode from here on
    head_out: bool  # whether the head has reached the muzzle
    reported: bool  # whether it is one of the run's events (a stop the pressure overrides is not)
    mode_changed: bool  # the acceleration jumps here (peaks restart)


def after_event(kind: int, moving: bool, head_out: bool, y: np.ndarray, p: LaunchParameters) -> AfterEvent:
    """The rule after event ``kind`` located at state ``y`` (which a stop changes: its velocity
    is set to exactly zero): :func:`pneulaunch.events.next_mode` for the mode; the exit, the gas
    limit and the settling of a held robot end the run, and so does a stop
    where the robot is held for good already (:func:`is_settled`); the gap bands only end a
    step."""
    if kind == events.EXIT:
        return AfterEvent(True, summary.EXITED, moving, head_out, True, False)
    if kind == events.GAS_LIMIT:
        return AfterEvent(True, summary.GAS_LIMIT, moving, head_out, True, False)
    if kind == events.SETTLED:
        return AfterEvent(True, summary.STALLED, moving, head_out, True, False)
    if kind == events.GAP_BAND_ABOVE or kind == events.GAP_BAND_BELOW:
        return AfterEvent(False, summary.STALLED, moving, head_out, False, False)
    if kind == events.HEAD_OUT:
        head_out = True
    if kind == events.STOP:
        y[model.V] = 0.0
    now_moving = events.next_mode(kind, moving, model.breakaway_margin(0.0, y, p))
    changed = now_moving != moving
    ends = kind == events.STOP and not now_moving and is_settled(y, p)
    return AfterEvent(ends, summary.STALLED, now_moving, head_out, kind != events.STOP or changed, changed)


def is_settled(y: np.ndarray, p: LaunchParameters) -> bool:
    """Whether a robot at rest in state ``y`` is held for good already
    (:func:`pneulaunch.events.settled_margin` at or above zero), so that its run ends where it
    is: after a stop, and at the start of a segment, where the event could not cross zero."""
    return events.settled_margin(0.0, y, p) >= 0.0


def lands_past_jump(kind: int, p: LaunchParameters) -> bool:
    """Whether the state at event ``kind`` already lies past a jump of the rates, so that a step
    ending there must not join a parabola with the steps before it: the head-out of a launch with
    the gas-dynamic air ahead, where the column ends (:data:`pneulaunch.physics.ahead.END_FRACTION`)
    and the face sees the ambient pressure at once. The parabola through the last two steps of
    the column and the event's put the peak acceleration of air launches at 5-15 x its real
    value (issue 23)."""
    return kind == events.HEAD_OUT and ahead.is_gas_dynamic(p)


def run_record(
    outcome: int,
    final_time: float,
    start_time: float,
    peak_acceleration: float,
    peak_acceleration_time: float,
    peak_tube_pressure: float,
    peak_tube_pressure_time: float,
    peak_tube_temperature: float,
    peak_velocity: float,
    peak_velocity_displacement: float,
    y: np.ndarray,
    initial_gas_mass: float,
    stored_energy: float,
    p: LaunchParameters,
) -> RunRecord:
    """The :class:`~pneulaunch.summary.RunRecord` of a run that ended with ``outcome`` (a code of
    :data:`pneulaunch.summary.OUTCOME_NAMES`) at ``final_time`` [s] in state ``y``, from the
    peaks its driver measured and the charge it started with [kg] and its ``stored_energy`` [J]
    (given: the real gas's costs two nested bisections). Every field a float (NaN start time if
    the robot never moved), so that the kernel writes it as a row."""
    phase, liquid = thermo.cylinder_phase(y[model.M_B], y[model.T_B], p)
    limit = events.gas_limit(y, p) if outcome == summary.GAS_LIMIT else 0
    return RunRecord(
        float(outcome),
        final_time,
        start_time if start_time >= 0.0 else math.nan,
        peak_acceleration,
        peak_acceleration_time,
        peak_tube_pressure,
        peak_tube_pressure_time,
        peak_tube_temperature,
        y[model.X],
        y[model.V],
        model.cylinder_pressure(y, p),
        initial_gas_mass - y[model.M_B],
        y[model.H_IN],
        initial_gas_mass,
        thermo.cylinder_state(initial_gas_mass, p.initial_temperature, p).pressure,
        y[model.T_B],
        stored_energy,
        peak_velocity,
        peak_velocity_displacement,
        float(phase),
        liquid,
        float(limit),
    )


# Inlined into the kernel by the compiled solver (it takes the parameters by value otherwise).
INLINED = ("after_event",)


def track_series(buffer: np.ndarray, times: np.ndarray, values: np.ndarray) -> None:
    """:func:`pneulaunch.summary.track_peak` over a series of accepted steps (times [s], values)."""
    for k in range(times.size):
        summary.track_peak(buffer, times[k], values[k])


def track_series_where(
    buffer: np.ndarray, where: np.ndarray, times: np.ndarray, values: np.ndarray, xs: np.ndarray
) -> None:
    """:func:`pneulaunch.summary.track_peak_where` over a series of accepted steps (times [s],
    values, x [m])."""
    for k in range(times.size):
        summary.track_peak_where(buffer, where, times[k], values[k], xs[k])
