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

from pneulaunch.config import LaunchConfig
from pneulaunch.model import LaunchParameters
from pneulaunch.physics import environment, gas, robot, tube, valve

# C_D of the robot when the config gives none: an axial cylinder of fineness 4 with a blunt
# head in water (Hoerner, *Fluid-Dynamic Drag*, ch. 3: 0.8-0.9); in air, drag is negligible
# at launcher speeds against the pressure force, so none.
DEFAULT_DRAG_COEFFICIENT = {"water": 0.8, "air": 0.0}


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
    """Friction force against the motion [N]: Coulomb on the net weight plus the seals."""
    env = config.environment
    density = medium_density(config)
    volume = robot.circle_area(config.robot.diameter) * config.robot.length
    buoyancy = robot.buoyancy_force(density, volume, env.gravity)
    r = config.robot
    return robot.friction_force(r.friction_coefficient, r.mass, env.gravity, buoyancy, r.seal_friction)


def opening_law(config: LaunchConfig) -> int:
    """The valve law's code (:data:`pneulaunch.physics.valve.OPENING_LAWS`): a ramp of zero
    opening time is the ``instant`` law."""
    law = config.valve.opening_law
    if law in ("linear", "cosine") and config.valve.opening_time == 0.0:
        law = "instant"
    return valve.OPENING_LAWS[law]


def parameters_from_config(config: LaunchConfig) -> LaunchParameters:
    """Every model input of ``config`` in SI units."""
    species = gas.get_gas(config.cylinder.gas)
    table = np.asarray(config.valve.table or [(0.0, 1.0), (1.0, 1.0)], dtype=float)
    return LaunchParameters(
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
        medium_density=medium_density(config),
        ambient_pressure=ambient_pressure(config),
        gap_flow_coefficient=config.leakage.gap_flow_coefficient,
        thrust_efficiency=config.robot.thrust_efficiency,
        tail_seal=float(config.robot.tail_seal),
        table_time=np.ascontiguousarray(table[:, 0]),
        table_fraction=np.ascontiguousarray(table[:, 1]),
    )


__all__ = ["ambient_pressure", "drag_coefficient", "friction", "medium_density", "parameters_from_config"]
