"""The medium around the launcher: water at depth or air.

Constants and the hydrostatic law. Which default applies to a config (seawater or air density)
is decided here too, once, for both the config's validation and the model's parameters.
"""

from __future__ import annotations

STANDARD_GRAVITY = 9.80665  # [m/s^2], CGPM 1901
STANDARD_ATMOSPHERE = 101_325.0  # [Pa]
SEAWATER_DENSITY = 1025.0  # [kg/m^3], typical surface seawater (UNESCO 1981, 35 PSU, 15 degC)
FRESHWATER_DENSITY = 998.2  # [kg/m^3], 20 degC
AIR_DENSITY = 1.204  # [kg/m^3], 20 degC, 1 atm
DEFAULT_DENSITY = {"water": SEAWATER_DENSITY, "air": AIR_DENSITY}  # by medium [kg/m^3]


def in_g(acceleration: float) -> str:
    """An acceleration [m/s^2] in standard gravities, as a payload's load is specified.

    >>> in_g(98.0665)
    '10 g'
    """
    return f"{acceleration / STANDARD_GRAVITY:.3g} g"


def hydrostatic_pressure(
    surface_pressure: float, density: float, depth: float, gravity: float = STANDARD_GRAVITY
) -> float:
    """Absolute pressure at depth, P_h = P_surface + rho g h [Pa].

    The paper's P_h, "seawater pressure at the launch tube port" (eq. 16).

    Parameters
    ----------
    surface_pressure : float
        Absolute pressure at the free surface [Pa].
    density : float
        Density of the water [kg/m^3].
    depth : float
        Depth of the muzzle below the surface [m].
    gravity : float
        Gravitational acceleration [m/s^2].

    Returns
    -------
    float
        Absolute pressure at the muzzle [Pa].

    References
    ----------
    Any fluid statics text, e.g. White, *Fluid Mechanics*, 7th ed., eq. (2.14).

    Examples
    --------
    One standard atmosphere plus 10 m of seawater:

    >>> round(hydrostatic_pressure(101325.0, 1025.0, 10.0))
    201843
    """
    return surface_pressure + density * gravity * depth


def medium_density(medium: str, density: float | None = None) -> float:
    """Density of the medium [kg/m^3]: the given one, else seawater or air (:data:`DEFAULT_DENSITY`).

    Examples
    --------
    >>> medium_density("water"), medium_density("air"), medium_density("water", 998.2)
    (1025.0, 1.204, 998.2)
    """
    return DEFAULT_DENSITY[medium] if density is None else density


def muzzle_pressure(
    medium: str,
    surface_pressure: float,
    density: float | None,
    gravity: float,
    depth: float | None = None,
    ambient_pressure: float | None = None,
) -> float:
    """Absolute ambient pressure P_h at the muzzle [Pa].

    A given ``ambient_pressure`` [Pa] wins; in air it is otherwise the ``surface_pressure``
    [Pa]; in water the hydrostatic pressure at ``depth`` [m] (0 if not given) with the water's
    ``density`` [kg/m^3] (None: :func:`medium_density`'s default) and ``gravity`` [m/s^2].

    Examples
    --------
    >>> muzzle_pressure("air", 101325.0, 1.204, 9.80665)
    101325.0
    >>> round(muzzle_pressure("water", 101325.0, None, 9.80665, depth=14.2))
    244061
    """
    if ambient_pressure is not None:
        return ambient_pressure
    if medium == "air":
        return surface_pressure
    return hydrostatic_pressure(surface_pressure, medium_density(medium, density), depth or 0.0, gravity)


def static_pressure_along_tube(
    muzzle_pressure: float, density: float, gravity: float, sin_elevation: float, to_muzzle: float
) -> float:
    """Hydrostatic pressure at a point of an inclined tube [Pa]: P_h + rho g sin(theta) d.

    ``to_muzzle`` d [m] is the distance along the axis from the point to the muzzle (negative
    beyond it); theta is the elevation above horizontal, so a point deeper in an upward tube
    sees more pressure. Horizontal tubes (sin 0 = 0) see P_h everywhere.

    Examples
    --------
    The head of a robot 0.4 m below the muzzle of a vertical tube at 14.2 m:

    >>> round(static_pressure_along_tube(244061.0, 1025.0, 9.80665, 1.0, 0.4))
    248082
    """
    return muzzle_pressure + density * gravity * sin_elevation * to_muzzle
