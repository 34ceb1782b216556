"""The medium around the launcher: water at depth or air."""

from __future__ import annotations

STANDARD_GRAVITY = 9.80665  # [m/s^2], CGPM 1901
STANDARD_ATMOSPHERE = 101_325.0  # [Pa]
SEAWATER_DENSITY = 1025.0  # [kg/m^3], typical surface seawater (UNESCO 1981, 35 PSU, 15 degC)
FRESHWATER_DENSITY = 998.2  # [kg/m^3], 20 degC
AIR_DENSITY = 1.204  # [kg/m^3], 20 degC, 1 atm


def hydrostatic_pressure(
    surface_pressure: float, density: float, depth: float, gravity: float = STANDARD_GRAVITY
) -> float:
    """Absolute pressure at depth P_h = P_surface + rho g h [Pa].

    The paper's P_h, "seawater pressure at the launch tube port" (eq. 16): surface_pressure [Pa],
    density [kg/m^3], depth of the muzzle below the surface [m], gravity [m/s^2].
    """
    return surface_pressure + density * gravity * depth
