"""The launch tube: the gas behind the robot and the water expelled through the annular gap.

First law for the tube gas (eq. 11 in rate form with eq. 14): dU_E/dt = h_in mdot - P_E dV_E/dt,
where the P dV term contains both the work on the robot (eq. 20) and the work of expelling
gap water (eq. 21, corrected: P_E times the gap volume flow of eq. 16).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pneulaunch.parts import GAP_LEAKAGE, TAIL_SEAL
from pneulaunch.physics import environment

if TYPE_CHECKING:
    from pneulaunch.parts import LaunchParameters

# Pressure difference [Pa] below which the gap flow law is smoothed: sqrt(|dp|) has an infinite
# slope at dp = 0, which would stall an implicit or adaptive integrator whenever the tube
# pressure crosses the ambient one. 10 Pa is 1e-4 of the smallest pressures of interest.
GAP_PRESSURE_SMOOTHING = 10.0
# Where a fast sweep of the tube pressure through the ambient one is about to meet the smoothed
# root (|dp| < this), the solvers end their step and restart small, so that no long step jumps
# across the steep part of the law. Ten times the smoothing width.
GAP_EVENT_BAND = 100.0


def annulus_area(bore_diameter: float, robot_diameter: float) -> float:
    """Annular gap area S_h = pi/4 (D_bore^2 - d_robot^2) [m^2] of eq. (16); diameters [m].

    Examples
    --------
    The minirobot's 1 mm radial clearance in a 102 mm bore:

    >>> round(annulus_area(0.102, 0.100) * 1e6, 2)  # mm^2
    317.3
    """
    return 0.25 * math.pi * (bore_diameter**2 - robot_diameter**2)


def gap_volume_flow(
    flow_coefficient: float,
    gap_area: float,
    tube_pressure: float,
    ambient_pressure: float,
    water_density: float,
) -> float:
    """Volume flow of water out of the tube through the annular gap [m^3/s]; eq. (16).

    Q = phi_j S_h sqrt(2 (P_E - P_h) / rho_w), signed: negative (water flowing back in) when
    the tube pressure is below ambient. Within :data:`GAP_PRESSURE_SMOOTHING` of zero the root
    is smoothed as dp / (dp^2 + eps^2)^(1/4).

    Parameters
    ----------
    flow_coefficient : float
        phi_j [-]; 0 seals the gap.
    gap_area : float
        S_h [m^2].
    tube_pressure, ambient_pressure : float
        P_E behind the robot and P_h at the muzzle [Pa].
    water_density : float
        rho_w [kg/m^3].

    References
    ----------
    Bernoulli through an orifice: White, *Fluid Mechanics*, 7th ed., eq. (6.104).

    Examples
    --------
    The minirobot's gap at its peak tube pressure, 0.48 MPa against 0.244 MPa: the water leaves
    at sqrt(2 x 236 kPa / 1025 kg/m^3) = 21.5 m/s through 0.6 x 317.3 mm^2:

    >>> round(gap_volume_flow(0.6, 317.3e-6, 0.48e6, 0.244e6, 1025.0) * 1e3, 3)  # L/s
    4.085
    """
    if flow_coefficient == 0.0:
        return 0.0
    dp = tube_pressure - ambient_pressure
    root = dp / math.sqrt(math.sqrt(dp * dp + GAP_PRESSURE_SMOOTHING**2))  # (.)^(1/4), cheaper
    return flow_coefficient * gap_area * math.sqrt(2.0 / water_density) * root


def gas_volume_rate(robot_area: float, robot_velocity: float, gap_flow: float) -> float:
    """Growth rate of the tube gas volume dV_E/dt = Q_gap + S v [m^3/s]; eq. (17).

    Parameters
    ----------
    robot_area : float
        S [m^2], the area the gas pushes (see the errata of eqs. 17-20 in ``docs/physics.md``).
    robot_velocity : float
        v [m/s].
    gap_flow : float
        Q_gap of :func:`gap_volume_flow` [m^3/s].

    Examples
    --------
    >>> round(gas_volume_rate(7.853982e-3, 10.0, 0.004), 5)  # a 100 mm robot at 10 m/s
    0.08254
    """
    return gap_flow + robot_area * robot_velocity


def internal_energy_rate(
    inflow: float, inflow_specific_enthalpy: float, pressure: float, volume_rate: float
) -> float:
    """Rate of change of the tube gas internal energy dU_E/dt [W]; eqs. (11), (14).

    dU_E/dt = h_in mdot - P_E dV_E/dt: the first law of an open, adiabatic control volume
    whose boundary moves.

    Parameters
    ----------
    inflow : float
        mdot through the valve [kg/s], negative on back-flow.
    inflow_specific_enthalpy : float
        h = c_p T [J/kg] of the gas crossing the valve (the cylinder's on forward flow, the
        tube's on back-flow).
    pressure : float
        P_E [Pa].
    volume_rate : float
        dV_E/dt [m^3/s].

    Examples
    --------
    0.28 kg/s of air at 20 degC (h = 1004.7 x 293.15 J/kg) into a tube at 0.48 MPa growing at
    0.08 m^3/s:

    >>> round(internal_energy_rate(0.28, 1004.7 * 293.15, 0.48e6, 0.08))  # W
    44068
    """
    return inflow * inflow_specific_enthalpy - pressure * volume_rate


# ---- the part: the gap leakage as the model asks for it ---------------------------------------


def gap_flow(p: LaunchParameters, tube_pressure: float, x: float) -> float:
    """The water leaving through the gap [m^3/s] (eq. 16, :func:`gap_volume_flow`) against the
    hydrostatic pressure at the tail, robot at displacement ``x`` [m]; none with a tail seal or
    a gap flow coefficient of 0."""
    if GAP_LEAKAGE and p.gap_flow_coefficient > 0.0 and not (TAIL_SEAL and p.tail_seal != 0.0):
        p_tail = environment.static_pressure_along_tube(
            p.ambient_pressure, p.medium_density, p.gravity, p.sin_elevation, p.tube_length - x
        )
        return gap_volume_flow(p.gap_flow_coefficient, p.gap_area, tube_pressure, p_tail, p.medium_density)
    return 0.0


# Inlined into the model by the compiled solver: an unused part is pruned.
INLINED = ("gap_flow",)
