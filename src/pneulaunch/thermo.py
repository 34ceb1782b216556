"""The thermodynamic state of the model's two gas volumes: ideal or real, pure or mixed.

The cylinder holds the charge gas alone, described by its mass and temperature (any phase, with
``cylinder.gas_model = "real"``). The tube's dead volume starts with air at the ambient
pressure, so where the charge is another gas the tube holds a mixture: the dead volume's air
(an ideal gas: it never leaves the low pressures where air's Z is within 1e-3 of 1, except
under a 30 MPa charge, where it is a few per cent of the tube gas) and the charge gas that came
through the valve, ideal or real. Dalton's law adds their partial pressures at the common
temperature, and the mixture's internal energy is the sum of theirs (an ideal mixture: no heat
of mixing, no cross-virial terms; at the tube's pressures both are below 1e-3).

Where the charge is air, the tube gas is one gas and ``tube_air_mass`` stays 0. With
``gas_model = "ideal"`` and an air charge these functions are the paper's eqs. (12)-(13)
exactly, operation for operation (the presets' results do not move by one bit).
"""

from __future__ import annotations

from typing import NamedTuple

from pneulaunch.parts import ADIABATIC, HEAT, IDEAL, MIXTURE, REAL, REAL_GAS, LaunchParameters
from pneulaunch.physics import cylinder, gas, realgas, realgas_energy, valve

GAS_MODELS: dict[str, int] = {"ideal": IDEAL, "real": REAL}

# The real-gas model's limits, the codes of a run's ``gas_limit`` (0: none reached); the events
# that find them are in pneulaunch.events.
TRIPLE_POINT = 1  # the cylinder's CO2 at its triple point (or vapour on the sublimation line): dry ice
TABLE_RANGE = 2  # a gas at the edge of its property table
LIMIT_NAMES = ("", "triple_point", "table_range")


def is_real(p: LaunchParameters) -> bool:
    """Whether the charge gas is a real fluid from the CoolProp table."""
    return p.gas_model == REAL


def is_mixed(p: LaunchParameters) -> bool:
    """Whether the tube holds a mixture (the charge gas is not air)."""
    return p.mixture != 0.0


class CylinderState(NamedTuple):
    """The cylinder's fluid at one instant (:func:`cylinder_state`)."""

    pressure: float  # P [Pa]
    enthalpy: float  # specific enthalpy of what it gives the valve [J/kg]
    choked_flux: float  # choked flux per stagnation pressure G*/P0 [s/m] (real)
    critical_ratio: float  # r* [-] (real)
    internal_energy: float  # u [J/kg]
    u_temperature: float  # du/dT [J/(kg K)]
    u_density: float  # du/drho [J m^3/kg^2]
    nozzle_c1: float  # the subsonic nozzle's fit C1-C4 (real; physics.valve.real_gas_mass_flow)
    nozzle_c2: float
    nozzle_c3: float
    nozzle_c4: float


class TubeState(NamedTuple):
    """The tube gas at one instant (:func:`tube_state`)."""

    temperature: float  # T [K]
    pressure: float  # P [Pa]
    enthalpy: float  # specific enthalpy [J/kg]
    gas_constant: float  # effective P V / (m T) [J/(kg K)]
    kappa: float  # ratio of specific heats of the ideal mixture [-]


def cylinder_state(mass: float, temperature: float, p: LaunchParameters) -> CylinderState:
    """The cylinder's fluid (:class:`CylinderState`).

    Ideal: P = m R T / V (eq. 13), h = c_p T, u = c_v T. Real: :func:`realgas.fluid_state`
    (two-phase, the saturated vapour drawn from the top, or the liquid with ``cylinder.draw =
    "liquid"``).
    """
    if REAL_GAS and is_real(p):
        rho, liquid = mass / p.cylinder_volume, p.liquid_draw != 0.0
        state = realgas.fluid_state(temperature, rho, p.gas_grid, p.gas_props, p.gas_sat, liquid)
        return CylinderState(*state)
    return CylinderState(
        gas.pressure(mass, temperature, p.cylinder_volume, p.R),
        p.cp * temperature,
        0.0,
        0.0,
        p.cv * temperature,
        p.cv,
        0.0,
        1.0,
        1.0,
        1.0,
        1.0,
    )


def cylinder_internal_energy(mass: float, temperature: float, p: LaunchParameters) -> float:
    """U_B [J] of the cylinder's charge (c_v T per kg, ideal)."""
    if REAL_GAS and is_real(p):
        rho = mass / p.cylinder_volume
        return mass * realgas.internal_energy(temperature, rho, p.gas_grid, p.gas_props, p.gas_sat)[0]
    return mass * p.cv * temperature


def tube_state(mass: float, energy: float, volume: float, air: float, p: LaunchParameters) -> TubeState:
    """The tube gas (:class:`TubeState`) from its mass
    ``mass`` [kg] (``air`` [kg] of it the dead volume's air), internal energy ``energy`` [J]
    and volume [m^3].

    The last two serve the orifice laws of the gas that leaves the tube (back through the valve,
    by the robot as blow-by), an ideal-gas law on the mixture's own P V / (m T).
    """
    if not ((MIXTURE and is_mixed(p)) or (REAL_GAS and is_real(p))):  # eqs. (12)-(13)
        t = gas.temperature_from_internal_energy(energy, mass, p.cv)
        return TubeState(t, gas.pressure(mass, t, volume, p.R), p.cp * t, p.R, p.kappa)
    charge = max(mass - air, 0.0)
    capacity_air = air * p.air_cv
    if REAL_GAS and is_real(p):
        guess = energy / (capacity_air + charge * p.cv)
        t, partial = realgas_energy.fluid_from_energy(
            energy, charge / volume, capacity_air, charge, guess, p.gas_grid, p.gas_props, p.gas_sat
        )
        pressure = air * p.air_R * t / volume + partial
    else:
        t = energy / (capacity_air + charge * p.cv)
        pressure = (air * p.air_R + charge * p.R) * t / volume
    r_mix = (air * p.air_R + charge * p.R) / mass
    cv_mix = (capacity_air + charge * p.cv) / mass
    return TubeState(
        t, pressure, (energy + pressure * volume) / mass, pressure * volume / (mass * t), 1.0 + r_mix / cv_mix
    )


def backward_flow(
    area: float,
    discharge_coefficient: float,
    upstream_pressure: float,
    upstream_temperature: float,
    downstream_pressure: float,
    gas_constant: float,
    kappa: float,
) -> float:
    """Mass flow [kg/s] from the tube gas (upstream) through an orifice, an ideal-gas law with
    the mixture's effective R and kappa (:func:`tube_state`); 0 if the downstream side is higher."""
    if downstream_pressure >= upstream_pressure or area <= 0.0:
        return 0.0
    return valve.orifice_mass_flow(
        area,
        discharge_coefficient,
        upstream_pressure,
        upstream_temperature,
        downstream_pressure,
        kappa,
        gas_constant,
        gas.critical_pressure_ratio(kappa),
        valve.choked_flow_function(kappa, gas_constant),
    )


def initial_charge(p: LaunchParameters) -> float:
    """The cylinder's charge at t = 0 [kg]: ``fill_mass`` if given, else the mass at
    ``cylinder_pressure`` and the initial temperature (ideal: P V / (R T); real: the table's
    density at that pressure, a gas or a compressed liquid)."""
    if p.fill_mass > 0.0:
        return p.fill_mass
    if REAL_GAS and is_real(p):
        rho = realgas.density_from_pressure(
            p.cylinder_pressure, p.initial_temperature, p.gas_grid, p.gas_props, p.gas_sat
        )
        return rho * p.cylinder_volume
    return gas.mass_from_state(p.cylinder_pressure, p.initial_temperature, p.cylinder_volume, p.R)


def initial_tube_gas(p: LaunchParameters) -> tuple[float, float, float]:
    """(mass [kg], internal energy [J], of it air [kg]) of the tube's dead volume at t = 0: at the
    ambient pressure and the initial temperature, air where the charge is another gas."""
    t0 = p.initial_temperature
    if MIXTURE and is_mixed(p):
        air = gas.mass_from_state(p.ambient_pressure, t0, p.dead_volume, p.air_R)
        return air, air * p.air_cv * t0, air
    if REAL_GAS and is_real(p):
        rho = realgas.density_from_pressure(p.ambient_pressure, t0, p.gas_grid, p.gas_props, p.gas_sat)
        mass = rho * p.dead_volume
        return mass, mass * realgas.internal_energy(t0, rho, p.gas_grid, p.gas_props, p.gas_sat)[0], 0.0
    mass = gas.mass_from_state(p.ambient_pressure, t0, p.dead_volume, p.R)
    return mass, mass * p.cv * t0, 0.0


def mixed_pressure(
    cylinder_mass: float,
    cylinder_temperature: float,
    tube_mass: float,
    tube_energy: float,
    tube_volume: float,
    tube_air: float,
    p: LaunchParameters,
) -> float:
    """The pressure [Pa] of the cylinder's and the tube's gas mixed at rest in their joint volume:
    the most the tube gas can reach by the valve's flow while the robot is held.

    Without heat the mixture keeps the joint internal energy: for ideal gases of one ratio of
    heats p_B V_B + p_E V_E = (R / c_v) U is conserved, so the tube (which the valve fills only
    while p_E <= p_B) never passes p_mix; the gap water and blow-by only take gas or room. Heat
    from the walls (at the initial temperature) warms a cooled gas at most to their
    temperature, so with heat the mixture is taken at least that warm. For the real gas the
    same state is read from its table (a close bound, not a proven one; the settled event
    asks for the pressures to have evened out as well). NaN where the mixed state is off the
    table.
    """
    air = tube_air if MIXTURE and is_mixed(p) else 0.0
    charge = cylinder_mass + tube_mass - air
    volume = p.cylinder_volume + tube_volume
    energy = cylinder_internal_energy(cylinder_mass, cylinder_temperature, p) + tube_energy
    heated = HEAT and (p.heat_model != ADIABATIC or p.tube_heat_model != ADIABATIC)
    wall = p.initial_temperature
    if REAL_GAS and is_real(p):
        if heated:
            warm = realgas.internal_energy(wall, charge / volume, p.gas_grid, p.gas_props, p.gas_sat)[0]
            energy = max(energy, charge * warm + air * p.air_cv * wall)
        return tube_state(charge + air, energy, volume, air, p).pressure
    temperature = energy / (charge * p.cv + air * p.air_cv)
    if heated:
        temperature = max(temperature, wall)
    return (charge * p.R + air * p.air_R) * temperature / volume


def valve_flow(
    opening: float,
    cylinder: CylinderState,
    cylinder_temperature: float,
    tube: TubeState,
    p: LaunchParameters,
) -> tuple[float, bool]:
    """(signed mass flow through the valve, cylinder to tube [kg/s], whether it is choked) at the
    open area ``opening`` [m^2], from :func:`cylinder_state` and :func:`tube_state`.

    Ideal pure air: the corrected eqs. (6)-(10) either way. Otherwise forward flow is the
    charge gas's (real: :func:`pneulaunch.physics.valve.real_gas_mass_flow`), backward flow the
    tube mixture's (:func:`backward_flow`).
    """
    p_b, p_e, t_e = cylinder.pressure, tube.pressure, tube.temperature
    phi = p.discharge_coefficient
    if not ((MIXTURE and is_mixed(p)) or (REAL_GAS and is_real(p))):
        mdot = valve.valve_mass_flow(
            opening, phi, p_b, cylinder_temperature, p_e, t_e, p.kappa, p.R, p.critical_ratio, p.choked_factor
        )
        lo, hi = (p_e, p_b) if p_b >= p_e else (p_b, p_e)
        return mdot, opening > 0.0 and lo <= hi * p.critical_ratio
    if p_b >= p_e:
        if REAL_GAS and is_real(p):
            ratio = cylinder.critical_ratio
            mdot = valve.real_gas_mass_flow(
                opening,
                phi,
                p_b,
                cylinder.choked_flux,
                ratio,
                cylinder.nozzle_c1,
                cylinder.nozzle_c2,
                cylinder.nozzle_c3,
                cylinder.nozzle_c4,
                p_e,
                p.kappa,
                p.R,
                p.critical_ratio,
                p.choked_factor,
            )
            return mdot, opening > 0.0 and p_e <= p_b * ratio
        mdot = valve.orifice_mass_flow(
            opening, phi, p_b, cylinder_temperature, p_e, p.kappa, p.R, p.critical_ratio, p.choked_factor
        )
        return mdot, opening > 0.0 and p_e <= p_b * p.critical_ratio
    mdot = -backward_flow(opening, phi, p_e, t_e, p_b, tube.gas_constant, tube.kappa)
    return mdot, opening > 0.0 and p_b <= p_e * gas.critical_pressure_ratio(tube.kappa)


def blowby(tube: TubeState, face_pressure: float, p: LaunchParameters) -> tuple[float, float]:
    """(mass flow [kg/s], enthalpy flow [W]) of the gas blown by the robot through the gap from
    the tube gas to the face (negative: the air ahead flowing in, at the initial temperature)."""
    t_e, p_e = tube.temperature, tube.pressure
    t0 = p.initial_temperature
    if not ((MIXTURE and is_mixed(p)) or (REAL_GAS and is_real(p))):
        leak = valve.valve_mass_flow(
            p.gap_area,
            p.blowby_coefficient,
            p_e,
            t_e,
            face_pressure,
            t0,
            p.kappa,
            p.R,
            p.critical_ratio,
            p.choked_factor,
        )
        return leak, leak * p.cp * (t_e if leak >= 0.0 else t0)
    out = backward_flow(
        p.gap_area, p.blowby_coefficient, p_e, t_e, face_pressure, tube.gas_constant, tube.kappa
    )
    kappa_air = 1.0 + p.air_R / p.air_cv
    into = backward_flow(p.gap_area, p.blowby_coefficient, face_pressure, t0, p_e, p.air_R, kappa_air)
    return out - into, out * tube.enthalpy - into * (p.air_cv + p.air_R) * t0


def air_rate(mass: float, air: float, valve_flow: float, leak: float, p: LaunchParameters) -> float:
    """d(tube air mass)/dt [kg/s]: the tube gas leaves with its share of air (back through the
    valve, blown by); air blown in from ahead adds to it. 0 unless the tube holds a mixture."""
    if not (MIXTURE and is_mixed(p)):
        return 0.0
    share = air / mass
    return -share * (max(leak, 0.0) + max(-valve_flow, 0.0)) + max(-leak, 0.0)


def cylinder_temperature_rate(
    mass: float,
    temperature: float,
    valve_flow: float,
    enthalpy: float,
    state: CylinderState,
    tube_temperature: float,
    p: LaunchParameters,
) -> float:
    """dT_B/dt [K/s] of the adiabatic cylinder: eq. (3) for the ideal pure-air model, else the
    first law on u(T, rho) with the specific ``enthalpy`` [J/kg] crossing the valve
    (:func:`pneulaunch.physics.cylinder.temperature_rate_of_fluid`)."""
    if not ((MIXTURE and is_mixed(p)) or (REAL_GAS and is_real(p))):
        return cylinder.temperature_rate(mass, temperature, valve_flow, tube_temperature, p.kappa)
    return cylinder.temperature_rate_of_fluid(
        mass,
        mass / p.cylinder_volume,
        valve_flow,
        enthalpy,
        state.internal_energy,
        state.u_temperature,
        state.u_density,
    )


def cylinder_phase(mass: float, temperature: float, p: LaunchParameters) -> tuple[int, float]:
    """(phase code of :data:`pneulaunch.physics.realgas.PHASE_NAMES`, liquid mass [kg]) of the
    cylinder's charge; the ideal gas is a gas."""
    if not (REAL_GAS and is_real(p)):
        return realgas.GAS, 0.0
    code, quality = realgas.phase(temperature, mass / p.cylinder_volume, p.gas_grid, p.gas_props, p.gas_sat)
    if code == realgas.TWO_PHASE or code == realgas.LIQUID:
        return code, mass * (1.0 - quality)
    return code, 0.0


def stored_energy(mass: float, p: LaunchParameters) -> float:
    """The energy stored in a charge of ``mass`` [kg] at the initial temperature [J]: its
    adiabatic work to the ambient pressure (:func:`pneulaunch.physics.cylinder.stored_energy`;
    real, :func:`pneulaunch.physics.realgas.stored_energy`)."""
    t0, volume = p.initial_temperature, p.cylinder_volume
    if REAL_GAS and is_real(p):
        return realgas.stored_energy(mass, t0, volume, p.ambient_pressure, p.gas_grid, p.gas_props, p.gas_sat)
    pressure = p.cylinder_pressure if p.fill_mass <= 0.0 else gas.pressure(mass, t0, volume, p.R)
    return cylinder.stored_energy(pressure, volume, p.ambient_pressure, p.kappa)


# Inlined into their callers by the compiled solver (numba's IR inlining): each takes the
# parameters, whose five arrays a call would otherwise pass by value and reference-count.
INLINED = (
    "is_real",
    "is_mixed",
    "cylinder_state",
    "cylinder_internal_energy",
    "tube_state",
    "valve_flow",
    "blowby",
    "air_rate",
    "cylinder_temperature_rate",
    "cylinder_phase",
)
