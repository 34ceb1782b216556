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

from pneulaunch import parts, thermo
from pneulaunch.parts import BLOWBY, REAL_GAS, STATE_INDEX, STATE_NAMES, VALVE_TABLE, LaunchParameters
from pneulaunch.physics import ahead, heat, robot, tube, valve

# The state's indices, by the names the parts give their slots (pneulaunch.parts.STATE_INDEX);
# a test checks that every slot has one.
M_B = STATE_INDEX["cylinder_mass"]
T_B = STATE_INDEX["cylinder_temperature"]
M_E = STATE_INDEX["tube_gas_mass"]
U_E = STATE_INDEX["tube_internal_energy"]
V_E = STATE_INDEX["tube_gas_volume"]
X = STATE_INDEX["displacement"]
V = STATE_INDEX["velocity"]
H_IN = STATE_INDEX["enthalpy_through_valve"]
W_ROBOT = STATE_INDEX["work_on_robot"]
W_GAP = STATE_INDEX["work_on_gap_water"]
E_DRAG = STATE_INDEX["drag_loss"]
E_FRICTION = STATE_INDEX["friction_loss"]
W_BACK = STATE_INDEX["back_pressure_work"]
KE_OUT = STATE_INDEX["water_kinetic_energy_out"]
Q_CYL = STATE_INDEX["heat_into_cylinder"]
Q_TUBE = STATE_INDEX["heat_into_tube"]
M_LEAK = STATE_INDEX["blowby_mass"]
H_LEAK = STATE_INDEX["blowby_enthalpy"]
W_WEIGHT = STATE_INDEX["work_against_weight"]
M_AHEAD_OUT = STATE_INDEX["ahead_mass_out"]
E_AHEAD_OUT = STATE_INDEX["ahead_energy_out"]
M_AIR = STATE_INDEX["tube_air_mass"]
N_BASE = len(STATE_NAMES)  # the gas-dynamic column's cells follow


# The histories a run reports besides time and the states, with their units, in their order
# (the reference solver samples them from :class:`Quantities`).
DERIVED_UNITS: dict[str, str] = {
    "cylinder_pressure": "Pa",
    "tube_pressure": "Pa",
    "tube_temperature": "K",
    "face_pressure": "Pa",
    "valve_open_fraction": "-",
    "valve_area": "m^2",
    "valve_mass_flow": "kg/s",
    "valve_choked": "-",
    "gap_volume_flow": "m^3/s",
    "moving_mass": "kg",
    "pressure_force": "N",
    "drag_force": "N",
    "friction_force": "N",
    "acceleration": "m/s^2",
}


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


N_SCALARS = parts.N_SCALARS  # the float fields, before the arrays


def parameters_to_row(p: LaunchParameters) -> np.ndarray:
    """The scalar fields of ``p`` as a float row, in field order (for batches of designs)."""
    return np.array(p[:N_SCALARS], dtype=float)


def row_values(row: np.ndarray) -> tuple[float, ...]:
    """The first :data:`N_SCALARS` values of ``row`` as a tuple (the compiled solver uses
    numba's ``to_fixed_tuple`` instead: a tuple of a length known when it compiles)."""
    return tuple(row[:N_SCALARS].tolist())


def parameters_from_row(
    row: np.ndarray,
    table_time: np.ndarray,
    table_fraction: np.ndarray,
    gas_grid: np.ndarray,
    gas_props: np.ndarray,
    gas_sat: np.ndarray,
) -> LaunchParameters:
    """Inverse of :func:`parameters_to_row`, with the shared arrays (in the order of
    :data:`pneulaunch.parts.ARRAY_NAMES`); codes and flags come back as floats.

    Compiled for a part set without the valve table or the real gas, the arrays of the part
    that is off are left out, a 0.0 in their place: numba counts the references of every array
    a function receives in the parameters, two calls an array and a function (inlined ones
    too), which cost the paper's launch more than its physics (docs/performance.md).
    """
    values = row_values(row)
    if VALVE_TABLE and REAL_GAS:
        return LaunchParameters(*values, table_time, table_fraction, gas_grid, gas_props, gas_sat)
    if VALVE_TABLE:
        return LaunchParameters(*values, table_time, table_fraction, 0.0, 0.0, 0.0)
    if REAL_GAS:
        return LaunchParameters(*values, 0.0, 0.0, gas_grid, gas_props, gas_sat)
    return LaunchParameters(*values, 0.0, 0.0, 0.0, 0.0, 0.0)


def _invalid(rates: np.ndarray) -> Quantities:
    nan = math.nan
    return Quantities(nan, nan, nan, nan, nan, nan, False, nan, nan, nan, nan, nan, nan, rates)


def gas_dynamic(p: LaunchParameters) -> bool:
    """Whether the air ahead is solved as 1D compressible flow (its cells follow the states)."""
    return ahead.is_gas_dynamic(p)


def n_states(p: LaunchParameters) -> int:
    """Length of the state vector: :data:`STATE_NAMES` and, gas-dynamic, 3 per cell ahead."""
    return N_BASE + (3 * ahead.N_CELLS if ahead.is_gas_dynamic(p) else 0)


def head_to_muzzle(x: float, p: LaunchParameters) -> float:
    """Distance from the robot's head to the muzzle at displacement x [m] (negative once out)."""
    return p.tube_length - p.robot_length - x


def initial_state(p: LaunchParameters) -> np.ndarray:
    """State at t = 0: full cylinder, dead volume at ambient pressure and T0 (air, where the
    charge is another gas), robot at rest, and (gas-dynamic) the air ahead at rest at the
    ambient pressure and density."""
    y = np.zeros(n_states(p))
    y[M_B] = thermo.initial_charge(p)
    y[T_B] = p.initial_temperature
    y[M_E], y[U_E], y[M_AIR] = thermo.initial_tube_gas(p)
    y[V_E] = p.dead_volume
    if ahead.is_gas_dynamic(p):
        length = max(ahead.ahead_length(p), 1e-9)
        ahead.initial_cells(y, N_BASE, p.medium_density, p.ambient_pressure, p.ahead_kappa, length)
    return y


# the error scales of the slots (pneulaunch.parts.Slot.scale), by kind: a code each, so that the
# compiled solver maps a slot to its scale without strings
SCALE_KINDS = ("charge", "temperature", "volume", "length", "speed", "energy", "ahead_mass")
SLOT_SCALES = np.array([SCALE_KINDS.index(slot.scale) for slot in parts.SLOTS], dtype=np.int64)


def state_scales(p: LaunchParameters) -> np.ndarray:
    """Typical magnitude of each state, so that one scalar atol applies to all of them: each
    slot's by the kind its part declares (pneulaunch.parts.Slot.scale), the column's cells per
    unit area by their mass, momentum and energy."""
    y0 = initial_state(p)
    pressure = p.cylinder_pressure
    if p.fill_mass > 0.0:
        pressure = thermo.cylinder_state(y0[M_B], p.initial_temperature, p).pressure
    kinds = np.array(
        [
            y0[M_B],  # charge
            p.initial_temperature,  # temperature
            p.dead_volume + p.robot_area * p.tube_length,  # volume
            p.tube_length,  # length
            10.0,  # speed
            pressure * p.robot_area * p.tube_length,  # energy: the work of one full stroke
            p.medium_density * ahead.ahead_length(p) * p.bore_area,  # ahead_mass
        ]
    )
    scales = np.full(y0.size, kinds[5])
    for i in range(N_BASE):
        scales[i] = kinds[SLOT_SCALES[i]]
    if ahead.is_gas_dynamic(p):
        width = max(ahead.ahead_length(p), 1e-9) / ahead.N_CELLS
        for i in range(ahead.N_CELLS):  # mass, momentum and energy per unit area of a cell
            scales[N_BASE + 3 * i] = p.medium_density * width
            scales[N_BASE + 3 * i + 1] = p.medium_density * width * 100.0
            scales[N_BASE + 3 * i + 2] = p.ambient_pressure * width
    else:
        scales[M_AHEAD_OUT] = kinds[5]
    return scales


# the part of each slot, as its index in pneulaunch.parts.PARTS
SLOT_PARTS = np.array(
    [[part.name for part in parts.PARTS].index(parts.STATE_PART[name]) for name in STATE_NAMES],
    dtype=np.int64,
)


def controlled_states(p: LaunchParameters) -> np.ndarray:
    """1 for each state the batch solver's error control weighs, 0 for the running integrals of
    a part that is off in this run (identically zero, they would only dilute the RMS); the
    column's cells always count."""
    return state_weights(parts.part_mask(p), n_states(p))


def state_weights(mask: np.ndarray, n: int) -> np.ndarray:
    """:func:`controlled_states` from the run's part mask (:func:`pneulaunch.parts.part_mask`)
    and the number of states ``n``."""
    weights = np.ones(n)
    for i in range(N_BASE):
        if not mask[SLOT_PARTS[i]]:
            weights[i] = 0.0
    return weights


def face_pressure(y: np.ndarray, p: LaunchParameters, speed: float) -> float:
    """Pressure ahead of the robot on its face [Pa] (:func:`ahead.face_pressure_on`)."""
    return ahead.face_pressure_on(y, N_BASE, p, head_to_muzzle(y[X], p), speed)


def evaluate(t: float, y: np.ndarray, p: LaunchParameters, moving: bool) -> Quantities:
    """All model quantities and the state derivative at time t [s], state y, robot mode."""
    return evaluate_into(t, y, p, moving, np.empty(y.size))


def evaluate_into(
    t: float, y: np.ndarray, p: LaunchParameters, moving: bool, rates: np.ndarray
) -> Quantities:
    """:func:`evaluate`, writing the derivative into ``rates`` (no allocation, for the batch solver).

    The assembler of the parts, in order: the two gases (:mod:`pneulaunch.thermo`), the valve,
    the medium ahead, the blow-by, the gap, the robot's motion, the heat; each part's own switch
    lives in its physics module.
    """
    # long: the assembler writes each state's rate once, in the state's order, and names each
    # quantity it returns; every law it applies is a physics module's own function.
    m_b, t_b, m_e, u_e, v_e, x, v = y[M_B], y[T_B], y[M_E], y[U_E], y[V_E], y[X], y[V]
    if not (m_b > 0.0 and t_b > 0.0 and m_e > 0.0 and u_e > 0.0 and v_e > 0.0):
        # An adaptive integrator's trial stage overshot into an unphysical state: answer NaN
        # so that the step is rejected and retried smaller (never returned to the user).
        rates[:] = math.nan
        return _invalid(rates)
    m_air = y[M_AIR]
    gas_b = thermo.cylinder_state(m_b, t_b, p)
    gas_e = thermo.tube_state(m_e, u_e, v_e, m_air, p)
    p_e, t_e = gas_e.pressure, gas_e.temperature

    # the valve (eqs. 4-10)
    fraction = valve.opening_fraction(
        t, p.opening_law, p.opening_time, p.closing_time, p.table_time, p.table_fraction
    )
    mdot, choked = thermo.valve_flow(p.valve_area * fraction, gas_b, t_b, gas_e, p)
    h_up = gas_b.enthalpy if mdot >= 0.0 else gas_e.enthalpy  # the specific enthalpy crossing it

    # the medium ahead, the gas blown by into it, the water leaving through the gap
    speed = v if moving else 0.0
    area = robot.drive_area(p.robot_area, p.bore_area, robot.sealed(p))
    to_muzzle = head_to_muzzle(x, p)
    p_face = ahead.face_pressure_on(y, N_BASE, p, to_muzzle, speed)
    if not (p_face >= 0.0):  # a trial state of the air column ahead that is unphysical
        rates[:] = math.nan
        return _invalid(rates)
    leak, leak_enthalpy = 0.0, 0.0
    if BLOWBY and p.blowby_coefficient > 0.0:
        leak, leak_enthalpy = thermo.blowby(gas_e, p_face, p)
    mass_out, energy_out = ahead.column_rates(
        y, N_BASE, p, to_muzzle, speed, p_face, leak, leak_enthalpy, area, rates
    )
    q_gap = tube.gap_flow(p, p_e, x)
    dv_e = tube.gas_volume_rate(area, speed, q_gap)

    # the robot (eq. 18)
    mass, slope = robot.carried_mass(p, x, to_muzzle)
    force = robot.pressure_force(p_e, p_face, area, p.thrust_efficiency)
    drag = robot.drag_force(robot.resistance_coefficient(p, to_muzzle), p.medium_density, p.robot_area, speed)
    weight = robot.weight_along_tube(p)
    # at rest until the solver's breakaway event switches the mode
    accel, slug_push = robot.motion(p, force - weight, drag, mass, speed, to_muzzle) if moving else (0.0, 0.0)

    # the first laws: adiabatic rates, then the heat
    air_rate = thermo.air_rate(m_e, m_air, mdot, leak, p)
    cylinder_rate = thermo.cylinder_temperature_rate(m_b, t_b, mdot, h_up, gas_b, t_e, p)
    tube_rate = tube.internal_energy_rate(mdot, h_up, p_e, dv_e) - leak_enthalpy
    q_b, q_e, temperature_rate = heat.rates(
        p,
        m_b,
        t_b,
        gas_b.u_temperature,
        cylinder_rate,
        m_e,
        m_air,
        v_e,
        t_e,
        tube_rate,
        mdot - leak,
        air_rate,
        dv_e,
        speed,
    )

    rates[M_B] = -mdot
    rates[T_B] = temperature_rate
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
    rates[KE_OUT] = kinetic_energy_shed(p, x, to_muzzle, speed, slope, slug_push)
    rates[Q_CYL] = q_b
    rates[Q_TUBE] = q_e
    rates[M_LEAK] = leak
    rates[H_LEAK] = leak_enthalpy
    rates[W_WEIGHT] = weight * speed
    rates[M_AHEAD_OUT] = mass_out * area
    rates[E_AHEAD_OUT] = energy_out * area
    rates[M_AIR] = air_rate
    return Quantities(
        cylinder_pressure=gas_b.pressure,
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


def kinetic_energy_shed(
    p: LaunchParameters, x: float, to_muzzle: float, speed: float, slope: float, slug_push: float
) -> float:
    """Kinetic energy the medium carries away from the robot [W], each with the robot's speed:
    the column ahead at the muzzle (``slope`` [kg/m] of the entrained mass), the end correction
    and, with a tail seal, the gap water once the head is out; the water the head gathers as its
    added mass comes back from the slug the column became, already moving with it (so no force:
    a negative share of what left), and the slug gives back its push ``slug_push`` [N]."""
    shed = -slope * speed
    if robot.sealed(p) and to_muzzle < 0.0 and x < p.tube_length:
        shed += p.medium_density * p.gap_area * speed
    return 0.5 * speed * speed * shed - slug_push * speed


def derivative(t: float, y: np.ndarray, p: LaunchParameters, moving: bool) -> np.ndarray:
    """dy/dt [SI per second] of the state y at time t [s]."""
    return evaluate(t, y, p, moving).rates


def tube_pressure(y: np.ndarray, p: LaunchParameters) -> float:
    """Pressure of the tube gas [Pa] from the state (eqs. 12-13; :func:`thermo.tube_state`)."""
    return thermo.tube_state(y[M_E], y[U_E], y[V_E], y[M_AIR], p).pressure


def breakaway_margin(t: float, y: np.ndarray, p: LaunchParameters) -> float:
    """Pressure force less the weight along the tube minus static friction [N]; the robot starts
    moving where it turns positive."""
    return breakaway_margin_at(tube_pressure(y, p), y, p)


def breakaway_margin_at(pressure: float, y: np.ndarray, p: LaunchParameters) -> float:
    """:func:`breakaway_margin` [N] with the tube gas at ``pressure`` [Pa]."""
    area = robot.drive_area(p.robot_area, p.bore_area, robot.sealed(p))
    drive = robot.pressure_force(pressure, face_pressure(y, p, 0.0), area, p.thrust_efficiency)
    return robot.breakaway_margin(drive - robot.weight_along_tube(p), p.friction)


def carried_mass(x: float, p: LaunchParameters) -> float:
    """The robot's mass and the water moving with it at displacement x [m] [kg]
    (:func:`pneulaunch.physics.robot.carried_mass`: the column ahead, eq. 18, refined its end
    correction and added mass, with a tail seal the gap water)."""
    return robot.carried_mass(p, x, head_to_muzzle(x, p))[0]


def kinetic_energy(y: np.ndarray, p: LaunchParameters) -> float:
    """Kinetic energy of the robot and the water moving with it [J]."""
    return 0.5 * carried_mass(y[X], p) * y[V] ** 2


def cylinder_pressure(y: np.ndarray, p: LaunchParameters) -> float:
    """Pressure of the cylinder gas [Pa] from the state (eq. 13; :func:`thermo.cylinder_state`)."""
    return thermo.cylinder_state(y[M_B], y[T_B], p).pressure


def tube_temperature(y: np.ndarray, p: LaunchParameters) -> float:
    """Temperature of the tube gas [K] from the state (eq. 12; :func:`thermo.tube_state`)."""
    return thermo.tube_state(y[M_E], y[U_E], y[V_E], y[M_AIR], p).temperature


# Inlined into their callers by the compiled solver (numba's IR inlining, see thermo.INLINED).
INLINED = (
    "gas_dynamic",
    "head_to_muzzle",
    "face_pressure",
    "kinetic_energy_shed",
    "tube_pressure",
    "breakaway_margin",
    "carried_mass",
    "cylinder_pressure",
    "tube_temperature",
)
