"""The lumped launcher model: assembles the physics into a state derivative and its events.

The model knows nothing about integrators; :mod:`pneulaunch.solvers` does the time stepping.

State vector (SI), in the order of :data:`STATE_NAMES`:
cylinder gas mass m_B and temperature T_B (eq. 3), tube gas mass m_E (eq. 15) and internal
energy U_E (eq. 11), tube gas volume V_E (eq. 17), robot displacement x and velocity v
(eq. 18), and six running integrals used for the energy balance: enthalpy carried through the
valve, work on the robot (eq. 20), work on the gap water (eq. 21), energy dissipated by drag and
friction, work against the ambient back pressure, and kinetic energy carried out of the muzzle
by the water column ahead of the robot; then (issue 13) the heat into the cylinder and tube gas,
the gas mass and enthalpy blown by, the work against the weight along an inclined tube, and the
mass and energy of the air ahead leaving the muzzle; then (issue 14) the mass of the dead
volume's air in the tube gas, where the charge is another gas (:mod:`pneulaunch.thermo`).
With ``environment.ahead_model = "gas_dynamic"`` the 3 x :data:`pneulaunch.physics.ahead.N_CELLS`
states of the air column ahead follow (:func:`n_states`).

The robot has two modes: at rest (``moving=False``) it waits until the pressure force beats the
static friction; moving, it obeys eq. (18) until it exits (tail past the muzzle) or comes to a
stop. The mode is switched by the solver at the events below.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from pneulaunch import thermo
from pneulaunch.physics import ahead, environment, heat, robot, tube, valve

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
    "heat_into_cylinder",
    "heat_into_tube",
    "blowby_mass",
    "blowby_enthalpy",
    "work_against_weight",
    "ahead_mass_out",
    "ahead_energy_out",
    "tube_air_mass",
)
(
    M_B, T_B, M_E, U_E, V_E, X, V, H_IN, W_ROBOT, W_GAP, E_DRAG, E_FRICTION, W_BACK, KE_OUT, Q_CYL, Q_TUBE,
    M_LEAK, H_LEAK, W_WEIGHT, M_AHEAD_OUT, E_AHEAD_OUT, M_AIR,
) = range(len(STATE_NAMES))  # fmt: skip
N_BASE = len(STATE_NAMES)  # the gas-dynamic column's cells follow


class LaunchParameters(NamedTuple):
    """Every model input in SI units (made from a config by
    :func:`pneulaunch.parameters.parameters_from_config`).

    A NamedTuple of floats (and five arrays, last: the valve table's two, the real gas's
    three) so that the compiled batch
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
    ahead_model: int  # ahead.AHEAD_MODELS code
    ahead_kappa: float  # [-], of the air ahead (gas_dynamic)
    heat_model: int  # heat.HEAT_MODELS code
    heat_coefficient: float  # [W/(m^2 K)], < 0: from the correlations
    cylinder_wall_area: float  # [m^2]
    gas_viscosity: float  # [Pa s]
    gas_conductivity: float  # [W/(m K)]
    gravity: float  # [m/s^2]
    blowby_coefficient: float  # [-], 0 in water and with a tail seal
    sin_elevation: float  # [-], sine of the tube's angle above horizontal
    resistance_model: int  # 0 paper (eq. 19), 1 refined
    end_correction: float  # [m], delta of the column's end correction (refined)
    head_drag_coefficient: float  # [-], open-water C_D of the head (refined)
    shield_start: float  # [m], head past the muzzle where the drag starts to build (refined)
    shield_end: float  # [m], ... and where it reaches the open-water C_D
    open_water_added_mass: float  # [kg], k1 rho V of the whole robot out of the tube (refined)
    gas_model: int  # thermo.GAS_MODELS code
    fill_mass: float  # [kg], the charge's mass; 0: from cylinder_pressure and the temperature
    mixture: float  # 1: the tube's dead-volume air differs from the charge gas (thermo)
    air_R: float  # [J/(kg K)], of the dead volume's air  # noqa: N815
    air_cv: float  # [J/(kg K)]
    coast_stop_speed: float  # [m/s], of the coast after exit (summary, not the integration)
    table_time: np.ndarray  # [s]
    table_fraction: np.ndarray  # [-]
    gas_grid: np.ndarray  # real gas: the table's grid (physics.realgas), placeholders when ideal
    gas_props: np.ndarray
    gas_sat: np.ndarray


class Quantities(NamedTuple):
    """Everything the model computes at one instant (SI); the derivative is ``rates``."""

    cylinder_pressure: float
    tube_pressure: float
    tube_temperature: float
    face_pressure: float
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


N_SCALARS = len(LaunchParameters._fields) - 5  # the float fields, before the five arrays


def parameters_to_row(p: LaunchParameters) -> np.ndarray:
    """The scalar fields of ``p`` as a float row, in field order (for batches of designs)."""
    return np.array(p[:N_SCALARS], dtype=float)


def parameters_from_row(
    row: np.ndarray,
    table_time: np.ndarray,
    table_fraction: np.ndarray,
    gas_grid: np.ndarray,
    gas_props: np.ndarray,
    gas_sat: np.ndarray,
) -> LaunchParameters:
    """Inverse of :func:`parameters_to_row`; compiled by the batch solver, hence spelled out."""
    return LaunchParameters(
        row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[7], row[8], row[9], row[10],
        int(row[11]), row[12], row[13], row[14], row[15], row[16], row[17], row[18], row[19],
        row[20], row[21], row[22], row[23], row[24], row[25], row[26], row[27], int(row[28]), row[29],
        int(row[30]), row[31], row[32], row[33], row[34], row[35], row[36], row[37], int(row[38]), row[39],
        row[40], row[41], row[42], row[43], int(row[44]), row[45], row[46], row[47], row[48], row[49],
        table_time,
        table_fraction, gas_grid, gas_props, gas_sat,
    )  # fmt: skip


def _invalid(rates: np.ndarray) -> Quantities:
    nan = math.nan
    return Quantities(nan, nan, nan, nan, nan, nan, False, nan, nan, nan, nan, nan, nan, rates)


def gas_dynamic(p: LaunchParameters) -> bool:
    """Whether the air ahead is solved as 1D compressible flow (its cells follow the states)."""
    return p.ahead_model == ahead.GAS_DYNAMIC


def n_states(p: LaunchParameters) -> int:
    """Length of the state vector: :data:`STATE_NAMES` and, gas-dynamic, 3 per cell ahead."""
    return N_BASE + (3 * ahead.N_CELLS if gas_dynamic(p) else 0)


def head_to_muzzle(x: float, p: LaunchParameters) -> float:
    """Distance from the robot's head to the muzzle at displacement x [m] (negative once out)."""
    return p.tube_length - p.robot_length - x


def ahead_length(p: LaunchParameters) -> float:
    """Initial length of the bore ahead of the robot's head [m]."""
    return max(p.tube_length - p.robot_length, 0.0)


def initial_state(p: LaunchParameters) -> np.ndarray:
    """State at t = 0: full cylinder, dead volume at ambient pressure and T0 (air, where the
    charge is another gas), robot at rest, and (gas-dynamic) the air ahead at rest at the
    ambient pressure and density."""
    y = np.zeros(n_states(p))
    y[M_B] = thermo.initial_charge(p)
    y[T_B] = p.initial_temperature
    y[M_E], y[U_E], y[M_AIR] = thermo.initial_tube_gas(p)
    y[V_E] = p.dead_volume
    if gas_dynamic(p):
        length = max(ahead_length(p), 1e-9)
        ahead.initial_cells(y, N_BASE, p.medium_density, p.ambient_pressure, p.ahead_kappa, length)
    return y


def state_scales(p: LaunchParameters) -> np.ndarray:
    """Typical magnitude of each state, so that one scalar atol applies to all of them."""
    y0 = initial_state(p)
    pressure = p.cylinder_pressure
    if p.fill_mass > 0.0:
        pressure = thermo.cylinder_state(y0[M_B], p.initial_temperature, p)[0]
    energy = pressure * p.robot_area * p.tube_length  # work of one full stroke
    scales = np.full(y0.size, energy)
    scales[M_B] = scales[M_E] = scales[M_LEAK] = scales[M_AIR] = y0[M_B]
    scales[T_B] = p.initial_temperature
    scales[V_E] = p.dead_volume + p.robot_area * p.tube_length
    scales[X] = p.tube_length
    scales[V] = 10.0
    if gas_dynamic(p):
        width = max(ahead_length(p), 1e-9) / ahead.N_CELLS
        for i in range(ahead.N_CELLS):  # mass, momentum and energy per unit area of a cell
            scales[N_BASE + 3 * i] = p.medium_density * width
            scales[N_BASE + 3 * i + 1] = p.medium_density * width * 100.0
            scales[N_BASE + 3 * i + 2] = p.ambient_pressure * width
        scales[M_AHEAD_OUT] = p.medium_density * ahead_length(p) * p.bore_area
    return scales


def controlled_states(p: LaunchParameters) -> np.ndarray:
    """1 for each state the batch solver's error control weighs, 0 for the running integrals of
    a model part that is off in this run (identically zero, they would only dilute the RMS)."""
    weights = np.ones(n_states(p))
    if p.heat_model == heat.ADIABATIC:
        weights[Q_CYL] = weights[Q_TUBE] = 0.0
    if p.blowby_coefficient == 0.0:
        weights[M_LEAK] = weights[H_LEAK] = 0.0
    if p.sin_elevation == 0.0:
        weights[W_WEIGHT] = 0.0
    if not gas_dynamic(p):
        weights[M_AHEAD_OUT] = weights[E_AHEAD_OUT] = 0.0
    if not thermo.is_mixed(p):
        weights[M_AIR] = 0.0
    return weights


def column_solved(x: float, p: LaunchParameters) -> bool:
    """Whether the gas-dynamic column ahead is still solved: the head is more than
    ahead.END_FRACTION of its initial length from the muzzle."""
    return head_to_muzzle(x, p) > ahead.END_FRACTION * ahead_length(p)


def face_pressure(y: np.ndarray, p: LaunchParameters, speed: float) -> float:
    """Pressure ahead of the robot on its face [Pa]: the gas-dynamic column's while it is solved,
    else the hydrostatic pressure at the head (P_h in a horizontal tube)."""
    x = y[X]
    to_muzzle = head_to_muzzle(x, p)
    if gas_dynamic(p) and column_solved(x, p):
        return ahead.face_pressure(y, N_BASE, to_muzzle, p.ahead_kappa, speed)
    return environment.static_pressure_along_tube(
        p.ambient_pressure, p.medium_density, p.gravity, p.sin_elevation, to_muzzle
    )


def entrained_mass(x: float, p: LaunchParameters) -> tuple[float, float]:
    """The medium moving with the robot beyond the gap water [kg], and its change per metre of
    travel [kg/m]: the rigid column ahead (ahead_model 'column', eq. 18); refined, also its end
    correction and the robot's added mass in open water, which builds as the head leaves the
    slug's shelter (physics.robot.shield_fraction)."""
    to_muzzle = head_to_muzzle(x, p)
    column = p.ahead_model == ahead.COLUMN
    mass, slope = 0.0, 0.0
    if column and to_muzzle > 0.0:
        mass = p.medium_density * p.bore_area * to_muzzle
        slope = -p.medium_density * p.bore_area
    if p.resistance_model == 1:
        past = -to_muzzle
        if column:
            end = robot.end_correction_mass(p.medium_density, p.bore_area, p.end_correction, past)
            mass += end
            if past > 0.0:
                slope -= end / p.end_correction
        share, rate = robot.shield_fraction(past, p.shield_start, p.shield_end)
        mass += p.open_water_added_mass * share
        slope += p.open_water_added_mass * rate
    return mass, slope


def evaluate(t: float, y: np.ndarray, p: LaunchParameters, moving: bool) -> Quantities:
    """All model quantities and the state derivative at time t [s], state y, robot mode."""
    return evaluate_into(t, y, p, moving, np.empty(y.size))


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
    m_air = y[M_AIR]
    gas_b = thermo.cylinder_state(m_b, t_b, p)  # P, h drawn, nozzle, u and its derivatives
    gas_e = thermo.tube_state(m_e, u_e, v_e, m_air, p)  # T, P, h, R and kappa of the mixture
    p_b, h_b, cv_b = gas_b[0], gas_b[1], gas_b[5]
    t_e, p_e, h_e = gas_e[0], gas_e[1], gas_e[2]

    fraction = valve.opening_fraction(
        t, p.opening_law, p.opening_time, p.closing_time, p.table_time, p.table_fraction
    )
    opening = p.valve_area * fraction
    mdot, choked = thermo.valve_flow(opening, gas_b, t_b, gas_e, p)
    h_up = h_b if mdot >= 0.0 else h_e  # the specific enthalpy crossing the valve

    sealed = p.tail_seal > 0.5
    speed = v if moving else 0.0
    area = robot.drive_area(p.robot_area, p.bore_area, sealed)
    to_muzzle = head_to_muzzle(x, p)
    p_face = face_pressure(y, p, speed)
    if not (p_face >= 0.0):  # a trial state of the air column ahead that is unphysical
        rates[:] = math.nan
        return _invalid(rates)

    # gas blowing by through the gap (air, no tail seal): an orifice on the gap area
    leak, leak_enthalpy = 0.0, 0.0
    if p.blowby_coefficient > 0.0:
        leak, leak_enthalpy = thermo.blowby(gas_e, p_face, p)

    # the gas-dynamic column's own rates (its face pressure is p_face)
    mass_out, energy_out = 0.0, 0.0
    if gas_dynamic(p):
        if column_solved(x, p):
            _, mass_out, energy_out = ahead.rates_into(
                y, N_BASE, to_muzzle, p.ahead_kappa, speed, p.ambient_pressure, p.medium_density,
                leak / area, leak_enthalpy / area, rates,
            )  # fmt: skip
        else:  # the column has left: the face works on, and the leak goes to, the outside
            ahead.freeze(N_BASE, rates)
            mass_out = leak / area
            energy_out = p_face * speed + leak_enthalpy / area

    # a tail seal closes the gap: no leak (eq. 16), the gas on the bore area; the gap water
    # leaves against the hydrostatic pressure at the tail
    q_gap = 0.0
    if not sealed and p.gap_flow_coefficient > 0.0:
        p_tail = environment.static_pressure_along_tube(
            p.ambient_pressure, p.medium_density, p.gravity, p.sin_elevation, p.tube_length - x
        )
        q_gap = tube.gap_volume_flow(p.gap_flow_coefficient, p.gap_area, p_e, p_tail, p.medium_density)
    dv_e = tube.gas_volume_rate(area, speed, q_gap)

    entrained, slope = entrained_mass(x, p)
    mass = p.robot_mass + entrained
    if sealed:
        mass += robot.gap_water_mass(p.medium_density, p.gap_area, p.robot_length, p.tube_length - x)
    mass_rate = slope * speed  # of the entrained medium [kg/s]
    force = robot.pressure_force(p_e, p_face, area, p.thrust_efficiency)
    if p.resistance_model == 1:  # refined: no drag in the tube, shielded by the slug outside
        cd = p.head_drag_coefficient * robot.shield_fraction(-to_muzzle, p.shield_start, p.shield_end)[0]
    else:
        cd = p.drag_coefficient
    drag = robot.drag_force(cd, p.medium_density, p.robot_area, speed)
    weight = robot.axial_weight(p.robot_mass, p.gravity, p.sin_elevation)
    # at rest until the solver's breakaway event switches the mode
    accel = robot.acceleration(force - weight, drag, p.friction, mass, speed) if moving else 0.0
    slug_push = 0.0  # refined: the sheltering slug, free ahead, holds back a slowing head
    if accel < 0.0 and p.resistance_model == 1 and p.ahead_model == ahead.COLUMN and to_muzzle < 0.0:
        slug = robot.slug_mass(p.medium_density, p.bore_area, p.shield_start, -to_muzzle, p.shield_end)
        accel = robot.acceleration(force - weight, drag, p.friction, mass + slug, speed)
        slug_push = -slug * accel

    # the first laws: adiabatic rates, then the heat
    air_rate = thermo.air_rate(m_e, m_air, mdot, leak, p)
    cylinder_rate = thermo.cylinder_temperature_rate(m_b, t_b, mdot, h_up, gas_b, t_e, p)
    tube_rate = tube.internal_energy_rate(mdot, h_up, p_e, dv_e) - leak_enthalpy
    q_b, q_e = 0.0, 0.0
    if p.heat_model == heat.ISOTHERMAL:  # the heat that holds both gases at their temperature
        q_b = -m_b * cv_b * cylinder_rate
        isothermal_rate = thermo.tube_energy_rate_at_constant_temperature(
            m_e, m_air, v_e, t_e, mdot - leak, air_rate, dv_e, p
        )
        q_e = isothermal_rate - tube_rate
    elif p.heat_model == heat.CONVECTIVE:
        q_b, q_e = heat.wall_heat_rates(
            p.heat_coefficient, p.gas_conductivity, p.gas_viscosity, p.cp, p.gravity, p.initial_temperature,
            p.cylinder_volume, p.cylinder_wall_area, p.bore_area, m_b, t_b, t_e, m_e / v_e, v_e, speed,
        )  # fmt: skip

    rates[M_B] = -mdot
    rates[T_B] = cylinder_rate + q_b / (m_b * cv_b) if p.heat_model != heat.ISOTHERMAL else 0.0
    rates[M_E] = mdot - leak
    rates[U_E] = tube_rate + q_e
    rates[V_E] = dv_e
    rates[X] = speed
    rates[V] = accel
    rates[H_IN] = mdot * h_up
    rates[W_ROBOT] = p_e * area * speed
    rates[W_GAP] = p_e * q_gap
    rates[E_DRAG] = drag * speed
    rates[E_FRICTION] = p.friction * speed
    rates[W_BACK] = p_face * area * speed
    # the medium leaving the robot, each with the robot's speed: the column ahead at the muzzle,
    # the end correction and, with a tail seal, the gap water once the head is out; the water
    # the head gathers as its added mass comes back from the slug the column became, already
    # moving with it (so no force: a negative share of what left)
    shed = -mass_rate
    if sealed and to_muzzle < 0.0 and x < p.tube_length:
        shed += p.medium_density * p.gap_area * speed
    rates[KE_OUT] = 0.5 * speed * speed * shed - slug_push * speed  # the slug gives back
    rates[Q_CYL] = q_b
    rates[Q_TUBE] = q_e
    rates[M_LEAK] = leak
    rates[H_LEAK] = leak_enthalpy
    rates[W_WEIGHT] = weight * speed
    rates[M_AHEAD_OUT] = mass_out * area
    rates[E_AHEAD_OUT] = energy_out * area
    rates[M_AIR] = air_rate
    return Quantities(
        cylinder_pressure=p_b,
        tube_pressure=p_e,
        tube_temperature=t_e,
        face_pressure=p_face,
        open_fraction=fraction,
        valve_mass_flow=mdot,
        valve_choked=choked,
        gap_volume_flow=q_gap,
        moving_mass=mass,
        pressure_force=force,
        drag_force=drag,
        friction_force=p.friction if moving else min(p.friction, max(force - weight, 0.0)),
        acceleration=accel,
        rates=rates,
    )


def derivative(t: float, y: np.ndarray, p: LaunchParameters, moving: bool) -> np.ndarray:
    """dy/dt [SI per second] of the state y at time t [s]."""
    return evaluate(t, y, p, moving).rates


def tube_pressure(y: np.ndarray, p: LaunchParameters) -> float:
    """Pressure of the tube gas [Pa] from the state (eqs. 12-13; :func:`thermo.tube_state`)."""
    return thermo.tube_state(y[M_E], y[U_E], y[V_E], y[M_AIR], p)[1]


def breakaway_margin(t: float, y: np.ndarray, p: LaunchParameters) -> float:
    """Pressure force less the weight along the tube minus static friction [N]; the robot starts
    moving where it turns positive."""
    area = robot.drive_area(p.robot_area, p.bore_area, p.tail_seal > 0.5)
    drive = robot.pressure_force(tube_pressure(y, p), face_pressure(y, p, 0.0), area, p.thrust_efficiency)
    weight = robot.axial_weight(p.robot_mass, p.gravity, p.sin_elevation)
    return robot.breakaway_margin(drive - weight, p.friction)


def carried_mass(x: float, p: LaunchParameters) -> float:
    """The robot's mass and the water moving with it at displacement x [m] [kg]: the column
    ahead (eq. 18), refined its end correction and added mass, with a tail seal the gap water."""
    mass = p.robot_mass + entrained_mass(x, p)[0]
    if p.tail_seal > 0.5:
        mass += robot.gap_water_mass(p.medium_density, p.gap_area, p.robot_length, p.tube_length - x)
    return mass


def kinetic_energy(y: np.ndarray, p: LaunchParameters) -> float:
    """Kinetic energy of the robot and the water moving with it [J]."""
    return 0.5 * carried_mass(y[X], p) * y[V] ** 2


def cylinder_pressure(y: np.ndarray, p: LaunchParameters) -> float:
    """Pressure of the cylinder gas [Pa] from the state (eq. 13; :func:`thermo.cylinder_state`)."""
    return thermo.cylinder_state(y[M_B], y[T_B], p)[0]


def tube_temperature(y: np.ndarray, p: LaunchParameters) -> float:
    """Temperature of the tube gas [K] from the state (eq. 12; :func:`thermo.tube_state`)."""
    return thermo.tube_state(y[M_E], y[U_E], y[V_E], y[M_AIR], p)[0]


# Inlined into their callers by the compiled solver (numba's IR inlining, see thermo.INLINED).
INLINED = (
    "gas_dynamic", "head_to_muzzle", "ahead_length", "column_solved", "face_pressure", "entrained_mass",
    "tube_pressure", "breakaway_margin", "carried_mass", "cylinder_pressure", "tube_temperature",
)  # fmt: skip
