"""The launch tube: the gas behind the robot and the water expelled through the annular gap.

First law for the tube gas (eq. 11 in rate form with eq. 14): dU_E/dt = h_in mdot - P_E dV_E/dt,
where the P dV term contains both the work on the robot (eq. 20) and the work of expelling
gap water (eq. 21, corrected: P_E times the gap volume flow of eq. 16).
"""

from __future__ import annotations

import math

# Pressure difference [Pa] below which the gap flow law is smoothed: sqrt(|dp|) has an infinite
# slope at dp = 0, which would stall an implicit or adaptive integrator whenever the tube
# pressure crosses the ambient one. 10 Pa is 1e-4 of the smallest pressures of interest.
GAP_PRESSURE_SMOOTHING = 10.0
# Where a fast sweep of the tube pressure through the ambient one is about to meet the smoothed
# root (|dp| < this), the solvers end their step and restart small, so that no long step jumps
# across the steep part of the law. Ten times the smoothing width.
GAP_EVENT_BAND = 100.0


def annulus_area(bore_diameter: float, robot_diameter: float) -> float:
    """Annular gap area S_h = pi/4 (D_bore^2 - d_robot^2) [m^2]; diameters [m]."""
    return 0.25 * math.pi * (bore_diameter**2 - robot_diameter**2)


def gap_volume_flow(
    flow_coefficient: float,
    gap_area: float,
    tube_pressure: float,
    ambient_pressure: float,
    water_density: float,
) -> float:
    """Volume flow of water out of the tube through the annular gap [m^3/s]; eq. (16).

    Q = phi_j S_h sqrt(2 (P_E - P_h) / rho_w), signed: negative (water flowing back in)
    when the tube pressure is below ambient. flow_coefficient phi_j [-] (0 seals the gap),
    gap_area S_h [m^2], pressures [Pa], water_density [kg/m^3]. Within
    :data:`GAP_PRESSURE_SMOOTHING` of zero the root is smoothed as dp / (dp^2 + eps^2)^(1/4).
    """
    if flow_coefficient == 0.0:
        return 0.0
    dp = tube_pressure - ambient_pressure
    root = dp / math.sqrt(math.sqrt(dp * dp + GAP_PRESSURE_SMOOTHING**2))  # (.)^(1/4), cheaper
    return flow_coefficient * gap_area * math.sqrt(2.0 / water_density) * root


def gas_volume_rate(robot_area: float, robot_velocity: float, gap_flow: float) -> float:
    """Growth rate of the tube gas volume dV_E/dt = Q_gap + S v [m^3/s]; eq. (17).

    robot_area S [m^2] (the area the gas pushes), robot_velocity v [m/s], gap_flow [m^3/s].
    """
    return gap_flow + robot_area * robot_velocity


def internal_energy_rate(
    inflow: float, inflow_specific_enthalpy: float, pressure: float, volume_rate: float
) -> float:
    """Rate of change of the tube gas internal energy dU_E/dt [W]; eqs. (11), (14).

    inflow mdot [kg/s] (negative on back-flow), inflow_specific_enthalpy h = c_p T [J/kg] of the
    gas crossing the valve (the cylinder's on forward flow, the tube's on back-flow),
    pressure P_E [Pa], volume_rate dV_E/dt [m^3/s].
    """
    return inflow * inflow_specific_enthalpy - pressure * volume_rate
