"""The lumped launcher model: assembles the physics into a state derivative and its events.

The model knows nothing about integrators; :mod:`pneulaunch.solvers` does the time stepping.

State vector (SI), in the order of :data:`STATE_NAMES`:
cylinder gas mass m_B and temperature T_B (eq. 3), tube gas mass m_E (eq. 15) and internal
energy U_E (eq. 11), tube gas volume V_E (eq. 17), robot displacement x and velocity v
(eq. 18), and six running integrals used for the energy balance: enthalpy carried through the
valve, work on the robot (eq. 20), work on the gap water (eq. 21), energy dissipated by drag and
friction, work against the ambient back pressure, and kinetic energy carried out of the muzzle
by the water column ahead of the robot.

The robot has two modes: at rest (``moving=False``) it waits until the pressure force beats the
static friction; moving, it obeys eq. (18) until it exits (tail past the muzzle) or comes to a
stop. The mode is switched by the solver at the events below.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from pneulaunch.physics import cylinder, gas, robot, tube, valve

STATE_NAMES = (
    "cylinder_mass",
    "cylinder_temperature",
    "tube_gas_mass",
    "tube_internal_energy",
    "tube_gas_volume",
    "displacement",
    "velocity",
    "enthalpy_through_valve",
    "work_on_robot",
    "work_on_gap_water",
    "drag_loss",
    "friction_loss",
    "back_pressure_work",
    "water_kinetic_energy_out",
)
(
    M_B,
    T_B,
    M_E,
    U_E,
    V_E,
    X,
    V,
    H_IN,
    W_ROBOT,
    W_GAP,
    E_DRAG,
    E_FRICTION,
    W_BACK,
    KE_OUT,
) = range(len(STATE_NAMES))


class LaunchParameters(NamedTuple):
    """Every model input in SI units (made from a config by
    :func:`pneulaunch.parameters.parameters_from_config`).

    A NamedTuple of floats (and the two valve-table arrays, last) so that the compiled batch
    solver can take it as it is; :func:`parameters_from_row` rebuilds one from a float row.
    """

    kappa: float  # [-]
    R: float  # [J/(kg K)]
    cv: float  # [J/(kg K)]
    cp: float  # [J/(kg K)]
    critical_ratio: float  # [-], eq. (9) for kappa
    choked_factor: float  # [s sqrt(K)/m], valve.choked_flow_function(kappa, R)
    cylinder_volume: float  # [m^3]
    cylinder_pressure: float  # [Pa], initial
    initial_temperature: float  # [K]
    valve_area: float  # [m^2]
    discharge_coefficient: float  # [-]
    opening_law: int  # valve.OPENING_LAWS code
    opening_time: float  # [s]
    closing_time: float  # [s], inf for never
    bore_area: float  # [m^2]
    robot_area: float  # [m^2]
    gap_area: float  # [m^2]
    tube_length: float  # [m]
    robot_length: float  # [m]
    dead_volume: float  # [m^3]
    robot_mass: float  # [kg]
    drag_coefficient: float  # [-]
    friction: float  # [N], Coulomb plus seal
    medium_density: float  # [kg/m^3]
    ambient_pressure: float  # [Pa]
    gap_flow_coefficient: float  # [-]
    thrust_efficiency: float  # [-], share of the net pressure force the tail turns into thrust
    tail_seal: float  # 1: a tail seal ring closes the gap (gas on the bore area), 0: the paper's open gap
    table_time: np.ndarray  # [s]
    table_fraction: np.ndarray  # [-]


class Quantities(NamedTuple):
    """Everything the model computes at one instant (SI); the derivative is ``rates``."""

    cylinder_pressure: float
    tube_pressure: float
    tube_temperature: float
    open_fraction: float
    valve_mass_flow: float
    valve_choked: bool
    gap_volume_flow: float
    moving_mass: float
    pressure_force: float
    drag_force: float
    friction_force: float
    acceleration: float
    rates: np.ndarray


N_SCALARS = len(LaunchParameters._fields) - 2  # the float fields, before the two table arrays


def parameters_to_row(p: LaunchParameters) -> np.ndarray:
    """The scalar fields of ``p`` as a float row, in field order (for batches of designs)."""
    return np.array(p[:N_SCALARS], dtype=float)


def parameters_from_row(
    row: np.ndarray, table_time: np.ndarray, table_fraction: np.ndarray
) -> LaunchParameters:
    """Inverse of :func:`parameters_to_row`; compiled by the batch solver, hence spelled out."""
    return LaunchParameters(
        row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[7], row[8], row[9], row[10],
        int(row[11]), row[12], row[13], row[14], row[15], row[16], row[17], row[18], row[19],
        row[20], row[21], row[22], row[23], row[24], row[25], row[26], row[27], table_time,
        table_fraction,
    )  # fmt: skip


def _invalid(rates: np.ndarray) -> Quantities:
    nan = math.nan
    return Quantities(nan, nan, nan, nan, nan, False, nan, nan, nan, nan, nan, nan, rates)


def initial_state(p: LaunchParameters) -> np.ndarray:
    """State at t = 0: full cylinder, dead volume at ambient pressure and T0, robot at rest."""
    y = np.zeros(len(STATE_NAMES))
    y[M_B] = gas.mass_from_state(p.cylinder_pressure, p.initial_temperature, p.cylinder_volume, p.R)
    y[T_B] = p.initial_temperature
    y[M_E] = gas.mass_from_state(p.ambient_pressure, p.initial_temperature, p.dead_volume, p.R)
    y[U_E] = y[M_E] * p.cv * p.initial_temperature
    y[V_E] = p.dead_volume
    return y


def state_scales(p: LaunchParameters) -> np.ndarray:
    """Typical magnitude of each state, so that one scalar atol applies to all of them."""
    y0 = initial_state(p)
    energy = p.cylinder_pressure * p.robot_area * p.tube_length  # work of one full stroke
    scales = np.full(len(STATE_NAMES), energy)
    scales[M_B] = scales[M_E] = y0[M_B]
    scales[T_B] = p.initial_temperature
    scales[V_E] = p.dead_volume + p.robot_area * p.tube_length
    scales[X] = p.tube_length
    scales[V] = 10.0
    return scales


def evaluate(t: float, y: np.ndarray, p: LaunchParameters, moving: bool) -> Quantities:
    """All model quantities and the state derivative at time t [s], state y, robot mode."""
    return evaluate_into(t, y, p, moving, np.empty(len(STATE_NAMES)))


def evaluate_into(
    t: float, y: np.ndarray, p: LaunchParameters, moving: bool, rates: np.ndarray
) -> Quantities:
    """:func:`evaluate`, writing the derivative into ``rates`` (no allocation, for the batch solver)."""
    m_b, t_b, m_e, u_e, v_e, x, v = y[M_B], y[T_B], y[M_E], y[U_E], y[V_E], y[X], y[V]
    if not (m_b > 0.0 and t_b > 0.0 and m_e > 0.0 and u_e > 0.0 and v_e > 0.0):
        # An adaptive integrator's trial stage overshot into an unphysical state: answer NaN
        # so that the step is rejected and retried smaller (never returned to the user).
        rates[:] = math.nan
        return _invalid(rates)
    t_e = gas.temperature_from_internal_energy(u_e, m_e, p.cv)
    p_b = gas.pressure(m_b, t_b, p.cylinder_volume, p.R)
    p_e = gas.pressure(m_e, t_e, v_e, p.R)

    fraction = valve.opening_fraction(
        t, p.opening_law, p.opening_time, p.closing_time, p.table_time, p.table_fraction
    )
    opening = p.valve_area * fraction
    mdot = valve.valve_mass_flow(
        opening, p.discharge_coefficient, p_b, t_b, p_e, t_e, p.kappa, p.R, p.critical_ratio, p.choked_factor
    )
    lo, hi = (p_e, p_b) if p_b >= p_e else (p_b, p_e)
    choked = opening > 0.0 and lo <= hi * p.critical_ratio
    upstream_temperature = t_b if mdot >= 0.0 else t_e

    sealed = p.tail_seal > 0.5
    # a tail seal closes the gap: no leak (eq. 16), the gas on the bore area
    q_gap = (
        0.0
        if sealed
        else tube.gap_volume_flow(
            p.gap_flow_coefficient, p.gap_area, p_e, p.ambient_pressure, p.medium_density
        )
    )
    area = robot.drive_area(p.robot_area, p.bore_area, sealed)
    speed = v if moving else 0.0
    dv_e = tube.gas_volume_rate(area, speed, q_gap)

    mass = carried_mass(x, p)
    force = robot.pressure_force(p_e, p.ambient_pressure, area, p.thrust_efficiency)
    drag = robot.drag_force(p.drag_coefficient, p.medium_density, p.robot_area, speed)
    # at rest until the solver's breakaway event switches the mode
    accel = robot.acceleration(force, drag, p.friction, mass, speed) if moving else 0.0

    rates[M_B] = -mdot
    rates[T_B] = cylinder.temperature_rate(m_b, t_b, mdot, t_e, p.kappa)
    rates[M_E] = mdot
    rates[U_E] = tube.internal_energy_rate(mdot, p.cp * upstream_temperature, p_e, dv_e)
    rates[V_E] = dv_e
    rates[X] = speed
    rates[V] = accel
    rates[H_IN] = mdot * p.cp * upstream_temperature
    rates[W_ROBOT] = p_e * area * speed
    rates[W_GAP] = p_e * q_gap
    rates[E_DRAG] = drag * speed
    rates[E_FRICTION] = p.friction * speed
    rates[W_BACK] = p.ambient_pressure * area * speed
    # water leaving the muzzle with the robot's speed: the column ahead, and with a tail seal
    # the gap water once the head is out
    water_length = p.tube_length - p.robot_length - x
    column_outflow = p.medium_density * p.bore_area * speed if water_length > 0.0 else 0.0
    if sealed and water_length < 0.0 and x < p.tube_length:
        column_outflow += p.medium_density * p.gap_area * speed
    rates[KE_OUT] = 0.5 * speed * speed * column_outflow
    return Quantities(
        cylinder_pressure=p_b,
        tube_pressure=p_e,
        tube_temperature=t_e,
        open_fraction=fraction,
        valve_mass_flow=mdot,
        valve_choked=choked,
        gap_volume_flow=q_gap,
        moving_mass=mass,
        pressure_force=force,
        drag_force=drag,
        friction_force=p.friction if moving else min(p.friction, max(force, 0.0)),
        acceleration=accel,
        rates=rates,
    )


def derivative(t: float, y: np.ndarray, p: LaunchParameters, moving: bool) -> np.ndarray:
    """dy/dt [SI per second] of the state y at time t [s]."""
    return evaluate(t, y, p, moving).rates


def tube_pressure(y: np.ndarray, p: LaunchParameters) -> float:
    """Pressure of the tube gas [Pa] from the state (eqs. 12-13)."""
    m_e = y[M_E]
    return gas.pressure(m_e, gas.temperature_from_internal_energy(y[U_E], m_e, p.cv), y[V_E], p.R)


def breakaway_margin(t: float, y: np.ndarray, p: LaunchParameters) -> float:
    """Pressure force minus static friction [N]; the robot starts moving where it turns positive."""
    area = robot.drive_area(p.robot_area, p.bore_area, p.tail_seal > 0.5)
    drive = robot.pressure_force(tube_pressure(y, p), p.ambient_pressure, area, p.thrust_efficiency)
    return robot.breakaway_margin(drive, p.friction)


def gap_band_entry_from_above(t: float, y: np.ndarray, p: LaunchParameters) -> float:
    """GAP_EVENT_BAND minus (tube - ambient) pressure [Pa]: rises through zero as the tube
    pressure falls into the band around ambient where the gap flow law is steep."""
    return tube.GAP_EVENT_BAND - (tube_pressure(y, p) - p.ambient_pressure)


def gap_band_entry_from_below(t: float, y: np.ndarray, p: LaunchParameters) -> float:
    """(tube - ambient) pressure plus GAP_EVENT_BAND [Pa]: rises through zero as the tube
    pressure climbs into the band around ambient."""
    return tube_pressure(y, p) - p.ambient_pressure + tube.GAP_EVENT_BAND


def exit_margin(t: float, y: np.ndarray, p: LaunchParameters) -> float:
    """Tail position minus tube length [m]; the robot exits where it turns positive."""
    return y[X] - p.tube_length


def head_margin(t: float, y: np.ndarray, p: LaunchParameters) -> float:
    """Head position minus tube length [m]; the water column ahead is gone where it turns positive."""
    return y[X] + p.robot_length - p.tube_length


def stop_margin(t: float, y: np.ndarray, p: LaunchParameters) -> float:
    """Robot velocity [m/s]; a moving robot stops where it falls to zero."""
    return y[V]


def carried_mass(x: float, p: LaunchParameters) -> float:
    """The robot's mass and the water moving with it at displacement x [m] [kg]: the column
    ahead (eq. 18) and, with a tail seal, the water in the gap."""
    water_length = p.tube_length - p.robot_length - x
    mass = robot.moving_mass(p.robot_mass, p.medium_density, p.bore_area, water_length)
    if p.tail_seal > 0.5:
        mass += robot.gap_water_mass(p.medium_density, p.gap_area, p.robot_length, p.tube_length - x)
    return mass


def kinetic_energy(y: np.ndarray, p: LaunchParameters) -> float:
    """Kinetic energy of the robot and the water moving with it [J]."""
    return 0.5 * carried_mass(y[X], p) * y[V] ** 2


def budgets(y0: np.ndarray, y: np.ndarray, p: LaunchParameters) -> dict[str, float]:
    """Mass and energy budgets of a run between its initial state y0 and a later state y.

    Mass: m_B + m_E is conserved (no gas leaves the system); error relative to the total.
    Energy, three budgets checked separately and relative to the enthalpy carried through the
    valve H (the energy the launch moves):

    - cylinder: U_B0 - U_B = H (eqs. 1-3);
    - tube gas: U_E - U_E0 = H - W_robot - W_gap (eq. 11);
    - robot and water: W_robot = KE + KE_out + drag + friction + back-pressure work + the thrust
      a non-flat tail does not deliver (eq. 18 x v).

    ``energy_balance_error`` is the largest of the three. Values in kg and J (see
    ``docs/physics.md``, "Mass and energy balances").
    """
    mass0 = y0[M_B] + y0[M_E]
    mass = y[M_B] + y[M_E]
    u_b0 = y0[M_B] * p.cv * y0[T_B]
    u_b = y[M_B] * p.cv * y[T_B]
    enthalpy = y[H_IN]
    kinetic = kinetic_energy(y, p)
    scale = max(abs(enthalpy), 1e-300)
    cylinder_residual = (u_b0 - u_b) - enthalpy
    tube_residual = (y[U_E] - y0[U_E]) - (enthalpy - y[W_ROBOT] - y[W_GAP])
    # the share of the net pressure work a non-flat tail does not turn into thrust: eta is
    # constant, so it is (1 - eta) of the net work, no state of its own
    thrust_loss = (1.0 - p.thrust_efficiency) * (y[W_ROBOT] - y[W_BACK])
    mechanical_residual = y[W_ROBOT] - (
        kinetic + y[KE_OUT] + y[E_DRAG] + y[E_FRICTION] + y[W_BACK] + thrust_loss
    )
    errors = [float(abs(r) / scale) for r in (cylinder_residual, tube_residual, mechanical_residual)]
    return {
        "initial_gas_mass_kg": float(mass0),
        "final_gas_mass_kg": float(mass),
        "mass_balance_error": float(abs(mass - mass0) / mass0),
        "enthalpy_through_valve_j": float(enthalpy),
        "cylinder_internal_energy_change_j": float(u_b - u_b0),
        "tube_internal_energy_change_j": float(y[U_E] - y0[U_E]),
        "work_on_robot_j": float(y[W_ROBOT]),
        "work_on_gap_water_j": float(y[W_GAP]),
        "kinetic_energy_j": float(kinetic),
        "water_kinetic_energy_out_j": float(y[KE_OUT]),
        "drag_loss_j": float(y[E_DRAG]),
        "friction_loss_j": float(y[E_FRICTION]),
        "back_pressure_work_j": float(y[W_BACK]),
        "thrust_loss_j": float(thrust_loss),
        "cylinder_energy_error": errors[0],
        "tube_energy_error": errors[1],
        "mechanical_energy_error": errors[2],
        "energy_balance_error": max(errors) if enthalpy > 0 else 0.0,
    }


def cylinder_pressure(y: np.ndarray, p: LaunchParameters) -> float:
    """Pressure of the cylinder gas [Pa] from the state (eq. 13 for the cylinder)."""
    return gas.pressure(y[M_B], y[T_B], p.cylinder_volume, p.R)


def tube_temperature(y: np.ndarray, p: LaunchParameters) -> float:
    """Temperature of the tube gas [K] from the state (eq. 12)."""
    return gas.temperature_from_internal_energy(y[U_E], y[M_E], p.cv)
