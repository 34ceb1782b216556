"""The time steps of a launch case: the largest (or, at rest for a sealed robot, the fixed) step
of each stage, from the lumped run (the chamber's density change per step and the Courant
number of the fastest flow at rest; docs/cfd.md, "Balances")."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from pneulaunch.cfd.dictionaries import MAX_DELTA_T_AT_REST
from pneulaunch.cfd.inlet import bore_face_density

if TYPE_CHECKING:
    from pneulaunch.cfd.inlet import JetInlet
    from pneulaunch.config import LaunchConfig
    from pneulaunch.result import Result


def largest_steps(
    result: Result,
    motion_start: float,
    max_delta_t: float,
    max_density_change: float,
    courant_at_rest: float = float("inf"),
) -> tuple[float, float]:
    """The time steps [s]: at rest the (fixed) step, moving the largest (``max_delta_t``),
    each capped so that the lumped chamber's density changes by at most ``max_density_change``
    in one step of its stage (the fastest change of the stage sets it); the step at rest also
    at ``courant_at_rest`` [s], where the fastest flow at rest keeps to the Courant limit."""
    time = result["time"]
    density = result["tube_gas_mass"] / result["tube_gas_volume"]
    rate = np.abs(np.gradient(np.log(density), time)) if len(time) > 1 else np.zeros(1)

    def capped(default: float, stage: np.ndarray) -> float:
        fastest = float(np.max(rate[stage])) if stage.any() else 0.0
        return min(default, max_density_change / fastest) if fastest > 0.0 else default

    at_rest = time <= motion_start if motion_start > 0.0 else np.zeros(len(time), dtype=bool)
    return min(capped(MAX_DELTA_T_AT_REST, at_rest), courant_at_rest), capped(max_delta_t, ~at_rest)


def courant_step_at_rest(
    config: LaunchConfig,
    result: Result,
    motion_start: float,
    cell: float,
    max_courant: float,
    jet: JetInlet | None,
) -> float:
    """The step [s] at which the fastest lumped flow while the robot is at rest (the breech
    inflow, m_dot / (rho A) at the chamber's pressure and the inflow's temperature, or an
    orifice jet's face velocity; with an open gap the water leaving it) crosses 0.8 of the
    Courant limit of an axial ``cell`` [m] (the inlets' faces carry a uniform velocity)."""
    from pneulaunch.physics.gas import get_gas

    time = result["time"]
    rest = time <= motion_start
    if motion_start <= 0.0 or not rest.any():
        return float("inf")
    bore = math.pi * config.tube.diameter**2 / 4.0
    if jet is not None:
        speed = jet.face_state(result)[1]
    else:
        gas = get_gas(config.cylinder.gas)
        speed = result["valve_mass_flow"] / (bore_face_density(result, gas.R) * bore)
    fastest = float(np.max(speed[rest]))
    if not config.robot.tail_seal:
        gap = bore - math.pi * config.robot.diameter**2 / 4.0
        fastest = max(fastest, float(np.max(np.abs(result["gap_volume_flow"][rest]))) / gap)
    return 0.8 * max_courant * cell / fastest if fastest > 0.0 else float("inf")
