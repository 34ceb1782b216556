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

from pneulaunch.config import LaunchConfig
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
    """Every model input in SI units, resolved from a :class:`~pneulaunch.config.LaunchConfig`.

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
    table_time: np.ndarray  # [s]
    table_fraction: np.ndarray  # [-]

    @classmethod
    def from_config(cls, config: LaunchConfig) -> LaunchParameters:
        """Resolve a validated config into model parameters."""
        species = gas.get_gas(config.cylinder.gas)
        env = config.environment
        robot_area = robot.circle_area(config.robot.diameter)
        density = env.medium_density
        buoyancy = robot.buoyancy_force(density, robot_area * config.robot.length, env.gravity)
        friction = robot.friction_force(
            config.robot.friction_coefficient,
            config.robot.mass,
            env.gravity,
            buoyancy,
            config.robot.seal_friction,
        )
        table = np.asarray(config.valve.table or [(0.0, 1.0), (1.0, 1.0)], dtype=float)
        return cls(
            kappa=species.kappa,
            R=species.R,
            cv=species.cv,
            cp=species.cp,
            critical_ratio=gas.critical_pressure_ratio(species.kappa),
            choked_factor=valve.choked_flow_function(species.kappa, species.R),
            cylinder_volume=config.cylinder.volume,
            cylinder_pressure=config.cylinder.pressure,
            initial_temperature=config.cylinder.temperature,
            valve_area=config.valve.area,
            discharge_coefficient=config.valve.discharge_coefficient,
            opening_law=valve.OPENING_LAWS[config.valve.opening_law],
            opening_time=config.valve.opening_time,
            closing_time=math.inf if config.valve.closing_time is None else config.valve.closing_time,
            bore_area=robot.circle_area(config.tube.diameter),
            robot_area=robot_area,
            gap_area=tube.annulus_area(config.tube.diameter, config.robot.diameter),
            tube_length=config.tube.length,
            robot_length=config.robot.length,
            dead_volume=config.tube.dead_volume,
            robot_mass=config.robot.mass,
            drag_coefficient=config.drag_coefficient,
            friction=friction,
            medium_density=density,
            ambient_pressure=env.muzzle_pressure,
            gap_flow_coefficient=config.leakage.gap_flow_coefficient,
            table_time=np.ascontiguousarray(table[:, 0]),
            table_fraction=np.ascontiguousarray(table[:, 1]),
        )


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
        row[20], row[21], row[22], row[23], row[24], row[25], table_time, table_fraction,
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
    area = p.valve_area * fraction
    mdot = valve.valve_mass_flow(
        area, p.discharge_coefficient, p_b, t_b, p_e, t_e, p.kappa, p.R, p.critical_ratio, p.choked_factor
    )
    lo, hi = (p_e, p_b) if p_b >= p_e else (p_b, p_e)
    choked = area > 0.0 and lo <= hi * p.critical_ratio
    upstream_temperature = t_b if mdot >= 0.0 else t_e

    q_gap = tube.gap_volume_flow(
        p.gap_flow_coefficient, p.gap_area, p_e, p.ambient_pressure, p.medium_density
    )
    speed = v if moving else 0.0
    dv_e = tube.gas_volume_rate(p.robot_area, speed, q_gap)

    water_length = p.tube_length - p.robot_length - x
    mass = robot.moving_mass(p.robot_mass, p.medium_density, p.bore_area, water_length)
    force = robot.pressure_force(p_e, p.ambient_pressure, p.robot_area)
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
    rates[W_ROBOT] = p_e * p.robot_area * speed
    rates[W_GAP] = p_e * q_gap
    rates[E_DRAG] = drag * speed
    rates[E_FRICTION] = p.friction * speed
    rates[W_BACK] = p.ambient_pressure * p.robot_area * speed
    column_outflow = p.medium_density * p.bore_area * speed if water_length > 0.0 else 0.0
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
    drive = robot.pressure_force(tube_pressure(y, p), p.ambient_pressure, p.robot_area)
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


def kinetic_energy(y: np.ndarray, p: LaunchParameters) -> float:
    """Kinetic energy of the robot and the water column moving with it [J]."""
    water_length = p.tube_length - p.robot_length - y[X]
    mass = robot.moving_mass(p.robot_mass, p.medium_density, p.bore_area, water_length)
    return 0.5 * mass * y[V] ** 2
