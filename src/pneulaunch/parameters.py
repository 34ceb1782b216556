"""From a validated config to the model's parameters: the one place where config meets physics.

:func:`parameters_from_config` resolves every default that is a modelling choice (the drag
coefficient in water, the density of the medium, the ambient pressure at the muzzle, the
friction force from its coefficient and the seal) and the gas constants, and returns the
:class:`~pneulaunch.model.LaunchParameters` the integrators take. The model itself never sees
a config; a study or a calibration can build parameters directly.
"""

from __future__ import annotations

import math

import numpy as np

from pneulaunch import gastables, thermo
from pneulaunch.config import LaunchConfig
from pneulaunch.parts import LaunchParameters
from pneulaunch.physics import ahead, environment, gas, heat, robot, tube, valve

# C_D of the robot when the config gives none: an axial cylinder of fineness 4 with a blunt
# head in water (Hoerner, *Fluid-Dynamic Drag*, ch. 3: 0.8-0.9); in air, drag is negligible
# at launcher speeds against the pressure force, so none.
DEFAULT_DRAG_COEFFICIENT = {"water": 0.8, "air": 0.0}
# The medium ahead when the config names none: water moves as a rigid column (sound crosses the
# tube in under a millisecond); air is compressed ahead of a fast projectile, which the rigid
# column cannot show (docs/physics.md, "The gas ahead of the projectile").
DEFAULT_AHEAD_MODEL = {"water": "column", "air": "column"}  # air: docs/physics.md, issue 23


def drag_coefficient(config: LaunchConfig) -> float:
    """C_D used by the model [-]: the configured one, else :data:`DEFAULT_DRAG_COEFFICIENT`."""
    given = config.robot.drag_coefficient
    return DEFAULT_DRAG_COEFFICIENT[config.environment.medium] if given is None else given


def medium_density(config: LaunchConfig) -> float:
    """Density of the medium around and ahead of the robot [kg/m^3]."""
    return environment.medium_density(config.environment.medium, config.environment.density)


def ambient_pressure(config: LaunchConfig) -> float:
    """Absolute ambient pressure P_h at the muzzle [Pa]."""
    env = config.environment
    return environment.muzzle_pressure(
        env.medium, env.surface_pressure, env.density, env.gravity, env.depth, env.ambient_pressure
    )


def friction(config: LaunchConfig) -> float:
    """Friction force against the motion [N]: Coulomb on the net weight's component normal to
    the tube (cos of the elevation; 1 for a horizontal tube) plus the seals."""
    env = config.environment
    density = medium_density(config)
    volume = robot.circle_area(config.robot.diameter) * config.robot.length
    buoyancy = robot.buoyancy_force(density, volume, env.gravity)
    r = config.robot
    normal = math.cos(config.tube.elevation)
    return robot.friction_force(
        r.friction_coefficient * normal, r.mass, env.gravity, buoyancy, r.seal_friction
    )


def opening_law(config: LaunchConfig) -> int:
    """The valve law's code (:data:`pneulaunch.physics.valve.OPENING_LAWS`): a ramp of zero
    opening time is the ``instant`` law."""
    law = config.valve.opening_law
    if law not in ("instant", "table") and config.valve.opening_time == 0.0:
        law = "instant"
    return valve.OPENING_LAWS[law]


def ahead_model(config: LaunchConfig) -> str:
    """What the bore ahead holds: the configured ``environment.ahead_model``, else
    :data:`DEFAULT_AHEAD_MODEL` of the medium (docs/physics.md says why)."""
    given = config.environment.ahead_model
    return DEFAULT_AHEAD_MODEL[config.environment.medium] if given is None else given


def gas_table(config: LaunchConfig) -> gastables.GasTable:
    """The charge gas's real-gas table (placeholders for the ideal gas)."""
    if config.cylinder.gas_model == "real":
        return gastables.table(config.cylinder.gas)
    return gastables.empty()


def initial_cylinder_pressure(config: LaunchConfig, table: gastables.GasTable | None = None) -> float:
    """P_B0 [Pa]: the configured pressure, or that of ``fill_mass`` at the temperature (the
    saturation pressure for a two-phase charge); :func:`pneulaunch.gastables.charge_pressure`."""
    c = config.cylinder
    if c.gas_model == "real" and table is None:
        table = gas_table(config)
    return gastables.charge_pressure(
        c.gas, table, c.pressure, c.fill_mass, c.temperature, c.volume, ambient_pressure(config)
    )


def parameters_from_config(config: LaunchConfig) -> LaunchParameters:
    """Every model input of ``config`` in SI units."""
    species = gas.get_gas(config.cylinder.gas)
    air = gas.get_gas("air")
    table = gas_table(config)
    pressure = initial_cylinder_pressure(config, table if config.cylinder.gas_model == "real" else None)
    r, env, bore = config.robot, config.environment, config.tube.diameter
    water = env.medium == "water"
    wall_area = config.heat_transfer.cylinder_wall_area or heat.cylinder_wall_area(config.cylinder.volume)
    density = medium_density(config)
    shield = robot.slug_shield(config.tube.length, r.length, bore)
    added_mass = (
        robot.spheroid_added_mass_coefficient(r.length / r.diameter)
        * density
        * (robot.circle_area(r.diameter) * r.length)
    )
    valve_table = np.asarray(config.valve.table or [(0.0, 1.0), (1.0, 1.0)], dtype=float)
    return LaunchParameters(
        kappa=species.kappa,
        R=species.R,
        cv=species.cv,
        cp=species.cp,
        critical_ratio=gas.critical_pressure_ratio(species.kappa),
        choked_factor=valve.choked_flow_function(species.kappa, species.R),
        cylinder_volume=config.cylinder.volume,
        cylinder_pressure=pressure,
        initial_temperature=config.cylinder.temperature,
        valve_area=config.valve.area,
        discharge_coefficient=config.valve.discharge_coefficient,
        opening_law=opening_law(config),
        opening_time=config.valve.opening_time,
        closing_time=math.inf if config.valve.closing_time is None else config.valve.closing_time,
        bore_area=robot.circle_area(config.tube.diameter),
        robot_area=robot.circle_area(config.robot.diameter),
        gap_area=tube.annulus_area(config.tube.diameter, config.robot.diameter),
        tube_length=config.tube.length,
        robot_length=config.robot.length,
        dead_volume=config.tube.dead_volume,
        robot_mass=config.robot.mass,
        drag_coefficient=drag_coefficient(config),
        friction=friction(config),
        medium_density=density,
        ambient_pressure=ambient_pressure(config),
        gap_flow_coefficient=config.leakage.gap_flow_coefficient,
        thrust_efficiency=config.robot.thrust_efficiency,
        tail_seal=config.robot.tail_seal,
        ahead_model=ahead.AHEAD_MODELS[ahead_model(config)],
        ahead_kappa=gas.get_gas("air").kappa,
        heat_model=heat.HEAT_MODELS[config.heat_transfer.model_of("cylinder")],
        tube_heat_model=heat.HEAT_MODELS[config.heat_transfer.model_of("tube")],
        heat_coefficient=-1.0
        if config.heat_transfer.coefficient is None
        else config.heat_transfer.coefficient,
        cylinder_wall_area=wall_area,
        gas_viscosity=species.viscosity,
        gas_conductivity=species.conductivity,
        gravity=env.gravity,
        blowby_coefficient=0.0 if water or r.tail_seal else config.leakage.blowby_coefficient,
        sin_elevation=math.sin(config.tube.elevation),
        resistance_model=robot.RESISTANCE_MODELS[r.resistance_model],
        end_correction=robot.END_CORRECTION * 0.5 * bore,
        head_drag_coefficient=robot.HEAD_DRAG_COEFFICIENT
        if r.head_drag_coefficient is None
        else r.head_drag_coefficient,
        shield_start=shield[0],
        shield_end=shield[1],
        open_water_added_mass=added_mass,
        gas_model=thermo.GAS_MODELS[config.cylinder.gas_model],
        liquid_draw=float(config.cylinder.draw == "liquid"),
        fill_mass=config.cylinder.fill_mass or 0.0,
        mixture=config.cylinder.gas != "air",
        air_R=air.R,
        air_cv=air.cv,
        coast_stop_speed=config.coast.stop_speed,
        table_time=np.ascontiguousarray(valve_table[:, 0]),
        table_fraction=np.ascontiguousarray(valve_table[:, 1]),
        gas_grid=table.grid,
        gas_props=table.props,
        gas_sat=table.sat,
    )


__all__ = [
    "ahead_model",
    "ambient_pressure",
    "drag_coefficient",
    "friction",
    "gas_table",
    "initial_cylinder_pressure",
    "medium_density",
    "parameters_from_config",
]
