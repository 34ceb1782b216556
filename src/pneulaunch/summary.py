"""The summary figures of a launch, defined once for every solver.

Each solver measures a :class:`RunRecord` (the raw figures of a run: how it ended, when, the
peaks, the final state) and :func:`summarize` turns records into the summary keys of the JSON
contract (``simulate --json``), elementwise, so that the same function serves one run (the
reference solver, CFD post-processing) and a batch of ten thousand (the compiled solver).

**Peaks** are read from the integrator's own steps, not from output samples: the largest value
at an accepted step, refined by the vertex of the parabola through that step and its two
neighbours where the middle one is the largest (:func:`track_peak`, :func:`peak_of_three`).
The compiled kernel runs :func:`track_peak` as it steps (its numba twin), the reference solver
over the steps of scipy's ``solve_ivp``, CFD post-processing over the solver's time steps; so a
peak means the same thing everywhere, and does not depend on ``solver.output_interval``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from pneulaunch.parts import REFINED_RESISTANCE
from pneulaunch.physics import coast

# How a run ended (the codes of a record; Result.outcome holds the names).
EXITED = 0
STALLED = 1
FAILED = 2
INCOMPLETE = 3  # a run stopped before the launch ended (a CFD run cut short by --until)
GAS_LIMIT = 4  # the real gas reached a limit of its model (the summary's gas_limit says which)
# their names, the one list of outcomes (result.Outcome and the batch's outcomes derive from it)
OUTCOME_NAMES = ("exited", "stalled", "failed", "incomplete", "gas_limit")

# The summary's keys with a label and their unit, in display order (after outcome and reason).
SUMMARY_FIELDS: dict[str, tuple[str, str]] = {
    "exit_time_s": ("exit time", "s"),
    "exit_velocity_m_s": ("exit velocity", "m/s"),
    "peak_acceleration_m_s2": ("peak acceleration", "m/s^2"),
    "peak_tube_pressure_pa": ("peak tube pressure (abs.)", "Pa"),
    "peak_tube_pressure_time_s": ("time of peak tube pressure", "s"),
    "cylinder_pressure_at_exit_pa": ("cylinder pressure at exit (abs.)", "Pa"),
    "final_cylinder_pressure_pa": ("cylinder pressure at end (abs.)", "Pa"),
    "start_time_s": ("robot starts moving", "s"),
    "final_time_s": ("simulated time", "s"),
    "final_displacement_m": ("displacement at end", "m"),
    "gas_used_kg": ("gas used", "kg"),
    "initial_gas_mass_kg": ("charge in the cylinder at the start", "kg"),
    "initial_cylinder_pressure_pa": ("cylinder pressure at the start (abs.)", "Pa"),
    "cylinder_temperature_at_exit_k": ("cylinder temperature at exit", "K"),
    "final_cylinder_temperature_k": ("cylinder temperature at end", "K"),
    "cylinder_liquid_at_exit_kg": ("liquid left in the cylinder at exit", "kg"),
    "peak_tube_temperature_k": ("peak tube gas temperature", "K"),
    "peak_velocity_m_s": ("peak velocity in the tube", "m/s"),
    "peak_velocity_displacement_m": ("displacement at the peak velocity", "m"),
    "robot_kinetic_energy_j": ("robot kinetic energy at end", "J"),
    "muzzle_energy_j": ("muzzle energy (kinetic energy at exit)", "J"),
    "stored_energy_j": ("energy stored in the charge (adiabatic work to ambient)", "J"),
    "efficiency_of_stored_energy": ("muzzle energy / stored energy", "-"),
    "efficiency_of_valve_enthalpy": ("muzzle energy / enthalpy through the valve", "-"),
    "ambient_pressure_pa": ("ambient pressure at muzzle", "Pa"),
    "coast_velocity_1s_m_s": ("coast: velocity 1 s after exit", "m/s"),
    "coast_distance_1s_m": ("coast: distance 1 s after exit", "m"),
    "coast_distance_to_stop_m": ("coast: distance to the stop speed", "m"),
    "coast_time_to_stop_s": ("coast: time to the stop speed", "s"),
    "mass_balance_error": ("mass balance error (relative)", "-"),
    "energy_balance_error": ("energy balance error (relative)", "-"),
}


class RunRecord(NamedTuple):
    """The raw figures a solver measures, SI; floats for one run or arrays for a batch.

    NaN where a figure does not exist or a solver does not measure it (no start of motion; the
    CFD has no cylinder).
    """

    outcome: Any  # EXITED, STALLED or FAILED
    final_time: Any  # [s], the exit time if it exited
    start_time: Any  # [s], the first breakaway
    peak_acceleration: Any  # [m/s^2]
    peak_acceleration_time: Any  # [s]
    peak_tube_pressure: Any  # [Pa]
    peak_tube_pressure_time: Any  # [s]
    peak_tube_temperature: Any  # [K]
    final_displacement: Any  # [m]
    final_velocity: Any  # [m/s]
    final_cylinder_pressure: Any  # [Pa]
    gas_used: Any  # [kg]
    enthalpy_through_valve: Any  # [J]
    initial_gas_mass: Any  # [kg], the cylinder's charge
    initial_cylinder_pressure: Any  # [Pa]
    final_cylinder_temperature: Any  # [K]
    stored_energy: Any  # [J], the charge's adiabatic work to ambient (physics.cylinder, realgas)
    peak_velocity: Any  # [m/s], in the tube (exit included), by the peak rule (track_peak_where)
    peak_velocity_displacement: Any  # [m], the robot's displacement at that peak
    # the real gas's (pneulaunch.parts: each part names its fields; a test checks the order)
    final_cylinder_phase: Any  # physics.realgas.PHASE_NAMES code (0, gas, for the ideal gas)
    final_liquid_mass: Any  # [kg] in the cylinder
    gas_limit: Any  # events.LIMIT_NAMES code, 0 for none


N_RECORD = len(RunRecord._fields)
# each field's column in a record row (the batch kernel writes its record by name)
RECORD = RunRecord(*range(N_RECORD))
PEAK_BUFFER = 8  # t0, t1, t2, v0, v1, v2, peak, time of peak
PEAK, PEAK_TIME = 6, 7  # where a peak buffer holds its peak and when it was


def peak_of_three(t0: float, v0: float, t1: float, v1: float, t2: float, v2: float) -> float:
    """Vertex value of the parabola through three points whose middle one is the largest.

    Parameters
    ----------
    t0, t1, t2 : float
        Times, increasing [s].
    v0, v1, v2 : float
        Values at those times [any unit].

    Returns
    -------
    float
        The parabola's maximum, or ``v1`` where the points are not concave.

    Examples
    --------
    Three points of v = 4 - (t - 1.5)^2:

    >>> peak_of_three(0.0, 1.75, 1.0, 3.75, 2.0, 3.75)
    4.0
    """
    d1 = (v1 - v0) / (t1 - t0)
    d2 = (v2 - v1) / (t2 - t1)
    curvature = (d2 - d1) / (t2 - t0)
    if curvature >= 0.0:
        return v1
    slope = d1 + curvature * (t1 - t0)  # at t1 for the parabola v0 + d1 (t - t0) + c (t - t0)(t - t1)
    return v1 - slope * slope / (4.0 * curvature)


def _vertex_time(t0: float, v0: float, t1: float, v1: float, t2: float, v2: float) -> float:
    """Time [s] of the vertex of :func:`peak_of_three`'s parabola (``t1`` if not concave)."""
    d1 = (v1 - v0) / (t1 - t0)
    d2 = (v2 - v1) / (t2 - t1)
    curvature = (d2 - d1) / (t2 - t0)
    if curvature >= 0.0:
        return t1
    slope = d1 + curvature * (t1 - t0)
    return t1 - slope / (2.0 * curvature)


def start_peak(buffer: np.ndarray, t: float, value: float) -> None:
    """Begin tracking a peak at the first point (t [s], value) in ``buffer`` (length
    :data:`PEAK_BUFFER`), as if the value had been constant before it."""
    buffer[0], buffer[1], buffer[2] = t - 2.0, t - 1.0, t
    buffer[3] = buffer[4] = buffer[5] = value
    buffer[PEAK], buffer[PEAK_TIME] = value, t


def restart_peak(buffer: np.ndarray, t: float, value: float) -> None:
    """Start a new stretch of steps at (t [s], value), keeping the peak found so far: where the
    quantity jumps (the acceleration when the robot starts or stops), no parabola may span it."""
    buffer[0], buffer[1], buffer[2] = t - 2.0, t - 1.0, t
    buffer[3] = buffer[4] = buffer[5] = value
    if value > buffer[PEAK]:
        buffer[PEAK], buffer[PEAK_TIME] = value, t


def track_peak(buffer: np.ndarray, t: float, value: float) -> None:
    """Take the next accepted step (t [s], value) into the running peak in ``buffer``.

    The peak (``buffer[PEAK]``, at time ``buffer[PEAK_TIME]``) is the largest value seen, or the vertex of
    the parabola through the last three steps where their middle one is the largest (and the
    vertex lies between them).
    """
    buffer[0], buffer[1], buffer[2] = buffer[1], buffer[2], t
    buffer[3], buffer[4], buffer[5] = buffer[4], buffer[5], value
    if value > buffer[PEAK]:
        buffer[PEAK], buffer[PEAK_TIME] = value, t
    if buffer[4] > buffer[3] and buffer[4] >= buffer[5] and buffer[0] < buffer[1] < buffer[2]:
        vertex = _vertex_time(buffer[0], buffer[3], buffer[1], buffer[4], buffer[2], buffer[5])
        # the vertex of a concave parabola whose middle point is the largest lies between the
        # outer points; outside them the three points were too close for the difference
        # quotients (a step that lands a hair before an event): keep the step's value then
        if buffer[0] <= vertex <= buffer[2]:
            top = peak_of_three(buffer[0], buffer[3], buffer[1], buffer[4], buffer[2], buffer[5])
            # a parabola through a smooth peak rises above its middle point by less than that
            # point rises above its neighbours; more, and the three points span a jump or a kink
            # (a last step a hair before an event, where the rates change at once): the vertex
            # would be an artefact (issue 23: 5339 against a real 930 m/s^2), keep the steps' own
            rise = max(buffer[4] - buffer[3], buffer[4] - buffer[5])
            if top > buffer[PEAK] and top - buffer[4] <= rise:
                buffer[PEAK], buffer[PEAK_TIME] = top, vertex


def track_peak_where(buffer: np.ndarray, where: np.ndarray, t: float, value: float, x: float) -> None:
    """:func:`track_peak`, and where the peak is: ``where[1]`` the displacement x [m] at the
    peak's time, ``where[0]`` the last step's x (start both at the first step's x).

    At a vertex between steps, x is carried from the middle step at the peak value: near a
    maximum the value changes to second order only, so the error is of the order
    (value'' dt^3), far below the step's own.
    """
    before, middle = buffer[PEAK], buffer[2]  # the last step becomes the middle one
    track_peak(buffer, t, value)
    if buffer[PEAK] != before:
        where[1] = x if buffer[PEAK_TIME] == t else where[0] + buffer[PEAK] * (buffer[PEAK_TIME] - middle)
    where[0] = x


def _peak_of_series(times: np.ndarray, values: np.ndarray, xs: np.ndarray) -> tuple[float, float, float]:
    """(peak, its time [s], x there) of a series of steps by :func:`track_peak_where`."""
    if len(times) == 0:
        return math.nan, math.nan, math.nan
    buffer, where = np.empty(PEAK_BUFFER), np.full(2, float(xs[0]))
    start_peak(buffer, float(times[0]), float(values[0]))
    for t, v, x in zip(times[1:], values[1:], xs[1:], strict=True):
        track_peak_where(buffer, where, float(t), float(v), float(x))
    return float(buffer[PEAK]), float(buffer[PEAK_TIME]), float(where[1])


def peak_of_steps(times: np.ndarray, values: np.ndarray) -> tuple[float, float]:
    """(peak, its time [s]) of a series of accepted steps by :func:`track_peak`; NaN if empty.

    Examples
    --------
    >>> t = np.linspace(0.0, 3.0, 7)
    >>> peak_of_steps(t, 4.0 - (t - 1.4) ** 2)  # doctest: +ELLIPSIS
    (4.0..., 1.4...)
    """
    peak, time, _ = _peak_of_series(times, values, np.zeros(len(times)))
    return peak, time


def peak_where_of_steps(times: np.ndarray, values: np.ndarray, xs: np.ndarray) -> tuple[float, float]:
    """(peak, displacement [m] there) of a series of steps by :func:`track_peak_where`; NaN if
    empty.

    A velocity 4 - (t - 1.4)^2 and its displacement, peak 4 at t = 1.4 where x = 4.68533:

    >>> t = np.linspace(0.0, 3.0, 7)
    >>> x = 4.0 * t - ((t - 1.4) ** 3 + 1.4**3) / 3.0
    >>> peak, where = peak_where_of_steps(t, 4.0 - (t - 1.4) ** 2, x)
    >>> round(peak, 6), round(where, 3)
    (4.0, 4.685)
    """
    peak, _, where = _peak_of_series(times, values, xs)
    return peak, where


class CoastInputs(NamedTuple):
    """What the coast after exit needs besides the exit velocity (:mod:`pneulaunch.physics.coast`);
    floats or arrays."""

    k: Any  # [1/m], drag over the inertia with added mass
    a: Any  # [m/s^2], axial net weight over the inertia
    stop_speed: Any  # [m/s]


def coast_inputs(p: Mapping[str, Any]) -> CoastInputs:
    """The coast's inputs from model parameters by field name (``LaunchParameters._asdict()``,
    or a batch's columns of arrays). The open-water drag coefficient is the head's under the
    refined resistance model, C_D under the paper's; where C_D is 0 (air's default in the tube,
    where the air ahead is the model of the medium ahead) the head's too: the open air drags a
    projectile (issue 23: a shot in air coasted without drag)."""
    get = p.__getitem__
    refined = np.asarray(get("resistance_model")) == REFINED_RESISTANCE
    paper = np.asarray(get("drag_coefficient"), dtype=float)
    drag = np.where(refined | (paper == 0.0), get("head_drag_coefficient"), paper)
    k, a = coast.coast_coefficients(
        get("robot_mass"),
        get("open_water_added_mass"),
        drag,
        get("medium_density"),
        get("robot_area"),
        np.asarray(get("robot_area")) * np.asarray(get("robot_length")),
        get("gravity"),
        get("sin_elevation"),
    )
    return CoastInputs(k, a, np.asarray(get("coast_stop_speed"), dtype=float))


def coast_figures(exit_velocity: Any, inputs: CoastInputs | None) -> dict[str, np.ndarray]:
    """The coast's summary keys (NaN without an exit, without inputs, or where the robot never
    slows to the stop speed)."""
    v0 = np.asarray(exit_velocity, dtype=float)
    if inputs is None:
        nan = np.full(v0.shape, np.nan)
        return {key: nan for key in COAST_KEYS}
    k, a, stop = inputs
    with np.errstate(invalid="ignore"):
        figures = {
            "coast_velocity_1s_m_s": coast.coast_velocity(v0, k, a, 1.0),
            "coast_distance_1s_m": coast.coast_distance(v0, k, a, 1.0),
            "coast_distance_to_stop_m": coast.distance_to_speed(v0, k, a, stop),
            "coast_time_to_stop_s": coast.time_to_speed(v0, k, a, stop),
        }
    return {key: np.where(np.isfinite(value), value, np.nan) for key, value in figures.items()}


COAST_KEYS = (
    "coast_velocity_1s_m_s",
    "coast_distance_1s_m",
    "coast_distance_to_stop_m",
    "coast_time_to_stop_s",
)


# The figures of summarize (SUMMARY_FIELDS but the balances, which only the reference measures).
BALANCE_KEYS = ("mass_balance_error", "energy_balance_error")
FIGURE_KEYS = tuple(key for key in SUMMARY_FIELDS if key not in BALANCE_KEYS)
# figures that are a field of the record as it is, and those that are one only where the robot exited
_OF_RECORD = {
    "peak_acceleration_m_s2": "peak_acceleration",
    "peak_tube_pressure_pa": "peak_tube_pressure",
    "peak_tube_pressure_time_s": "peak_tube_pressure_time",
    "final_cylinder_pressure_pa": "final_cylinder_pressure",
    "start_time_s": "start_time",
    "final_time_s": "final_time",
    "final_displacement_m": "final_displacement",
    "gas_used_kg": "gas_used",
    "initial_gas_mass_kg": "initial_gas_mass",
    "initial_cylinder_pressure_pa": "initial_cylinder_pressure",
    "final_cylinder_temperature_k": "final_cylinder_temperature",
    "peak_tube_temperature_k": "peak_tube_temperature",
    "peak_velocity_m_s": "peak_velocity",
    "peak_velocity_displacement_m": "peak_velocity_displacement",
    "stored_energy_j": "stored_energy",
}
_AT_EXIT = {
    "exit_time_s": "final_time",
    "exit_velocity_m_s": "final_velocity",
    "cylinder_pressure_at_exit_pa": "final_cylinder_pressure",
    "cylinder_temperature_at_exit_k": "final_cylinder_temperature",
    "cylinder_liquid_at_exit_kg": "final_liquid_mass",
}
ENERGY_KEYS = (
    "robot_kinetic_energy_j",
    "muzzle_energy_j",
    "efficiency_of_stored_energy",
    "efficiency_of_valve_enthalpy",
)


def _energies(record: RunRecord, robot_mass: Any, exited: np.ndarray) -> dict[str, Any]:
    """The kinetic and muzzle energies and the two efficiencies (:func:`summarize`)."""
    kinetic = 0.5 * np.asarray(robot_mass, dtype=float) * np.asarray(record.final_velocity, dtype=float) ** 2
    muzzle = np.where(exited, kinetic, np.nan)
    enthalpy = np.asarray(record.enthalpy_through_valve, dtype=float)
    stored = np.asarray(record.stored_energy, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        of_enthalpy = np.where(enthalpy > 0.0, muzzle / enthalpy, np.nan)
        of_stored = np.where(stored > 0.0, muzzle / stored, np.nan)
    return {
        "robot_kinetic_energy_j": kinetic,
        "muzzle_energy_j": muzzle,
        "efficiency_of_stored_energy": of_stored,
        "efficiency_of_valve_enthalpy": of_enthalpy,
    }


def summarize(
    record: RunRecord,
    robot_mass: Any,
    ambient_pressure: Any,
    coast_of: CoastInputs | None = None,
    keys: Sequence[str] | None = None,
) -> dict[str, Any]:
    """The summary figures of one run or of many (elementwise), SI; NaN where a figure does not
    apply (no exit time for a robot still in the tube).

    ``robot_mass`` [kg] and ``ambient_pressure`` [Pa] are the parameters the figures need
    besides the record, ``coast_of`` those of the coast after exit (:func:`coast_inputs`; its
    keys are NaN without). The keys are those of :data:`SUMMARY_FIELDS` before the balances
    (:data:`FIGURE_KEYS`), or ``keys`` only, in their order: a figure not asked for is not
    computed (the coast's closed forms cost the most). The two efficiencies divide the muzzle
    energy by the energy stored in the charge (what the gas could do at best) and by the
    enthalpy that passed the valve (what the tube received).
    """
    wanted = FIGURE_KEYS if keys is None else tuple(keys)
    unknown = [key for key in wanted if key not in SUMMARY_FIELDS or key in BALANCE_KEYS]
    if unknown:
        raise ValueError(f"summarize: not summary figures: {', '.join(unknown)}")
    exited = np.asarray(record.outcome) == EXITED
    derived: dict[str, Any] = {"ambient_pressure_pa": ambient_pressure}
    if any(key in ENERGY_KEYS for key in wanted):
        derived |= _energies(record, robot_mass, exited)
    if any(key in COAST_KEYS for key in wanted):
        derived |= coast_figures(np.where(exited, record.final_velocity, np.nan), coast_of)
    figures = {}
    for key in wanted:
        if key in _OF_RECORD:
            value = getattr(record, _OF_RECORD[key])
        elif key in _AT_EXIT:
            value = np.where(exited, getattr(record, _AT_EXIT[key]), np.nan)
        else:
            value = derived[key]
        figures[key] = np.asarray(value, dtype=float)
    return figures


PEAK_MARGIN = 1e-2  # relative: a peak 1 % above the exit velocity is a barrel worth shortening


def velocity_peaks_in_tube(exit_velocity: Any, peak_velocity: Any) -> np.ndarray:
    """Whether the robot was faster inside the tube than at its exit (by more than
    :data:`PEAK_MARGIN`): the barrel is longer than the gas can push it, elementwise; False
    where it did not exit."""
    v_exit = np.asarray(np.nan if exit_velocity is None else exit_velocity, dtype=float)
    with np.errstate(invalid="ignore"):
        return np.asarray(peak_velocity, dtype=float) > v_exit * (1.0 + PEAK_MARGIN)


def json_ready(figures: dict[str, Any]) -> dict[str, float | None]:
    """One run's figures as JSON values: floats, and None for NaN."""
    out: dict[str, float | None] = {}
    for key, value in figures.items():
        number = float(value)
        out[key] = number if math.isfinite(number) else None
    return out


def json_safe(data: Any) -> Any:
    """``data`` with every NaN or infinite float replaced by None (JSON has neither), recursively
    through mappings and sequences; numpy scalars become Python numbers."""
    if isinstance(data, dict):
        return {key: json_safe(value) for key, value in data.items()}
    if isinstance(data, list | tuple):
        return [json_safe(value) for value in data]
    if isinstance(data, np.generic):
        data = data.item()
    if isinstance(data, float) and not math.isfinite(data):
        return None
    return data


def phase_names(record: RunRecord) -> np.ndarray:
    """The cylinder's phase at exit by name (``gas``, ``liquid``, ``two_phase``,
    ``supercritical``; None where the robot did not exit), elementwise."""
    from pneulaunch.physics.realgas import PHASE_NAMES

    exited = np.atleast_1d(np.asarray(record.outcome) == EXITED)
    codes = np.atleast_1d(np.asarray(record.final_cylinder_phase, dtype=float))
    names = [
        PHASE_NAMES[int(c)] if ok and math.isfinite(c) else None for c, ok in zip(codes, exited, strict=True)
    ]
    return np.array(names, dtype=object)


def limit_names(record: RunRecord) -> np.ndarray:
    """The real-gas limit each run reached by name (``triple_point``,
    ``table_range``), None where none was, elementwise."""
    from pneulaunch.thermo import LIMIT_NAMES

    codes = np.atleast_1d(np.asarray(record.gas_limit, dtype=float))
    return np.array([LIMIT_NAMES[int(c)] or None if math.isfinite(c) else None for c in codes], dtype=object)


def run_summary(
    outcome: str,
    reason: str,
    record: RunRecord,
    robot_mass: float,
    ambient_pressure: float,
    balances: dict[str, float] | None = None,
    coast_of: CoastInputs | None = None,
) -> dict[str, Any]:
    """The JSON summary of one run: outcome, whether it exited, the reason, the real-gas limit
    reached (``gas_limit``, None if none), the figures of :func:`summarize` (None where they do
    not apply), the cylinder's phase at exit and, given the ``balances`` of
    :func:`pneulaunch.balances.budgets`, their relative errors."""
    out: dict[str, Any] = {"outcome": outcome, "exited": outcome == OUTCOME_NAMES[EXITED], "reason": reason}
    out["gas_limit"] = limit_names(record)[0]
    out |= json_ready(summarize(record, robot_mass, ambient_pressure, coast_of))
    out["cylinder_phase_at_exit"] = phase_names(record)[0]
    out["velocity_peaks_in_tube"] = bool(
        velocity_peaks_in_tube(out["exit_velocity_m_s"], record.peak_velocity)
    )
    if balances is not None:
        out["mass_balance_error"] = balances["mass_balance_error"]
        out["energy_balance_error"] = balances["energy_balance_error"]
    return out


__all__ = [
    "FIGURE_KEYS",
    "SUMMARY_FIELDS",
    "CoastInputs",
    "RunRecord",
    "coast_inputs",
    "json_ready",
    "peak_of_steps",
    "run_summary",
    "summarize",
    "track_peak",
]
