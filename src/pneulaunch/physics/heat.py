"""Heat exchange between the gas and the walls of the cylinder and the tube.

The paper's model is adiabatic (Section 2). Three choices (``[heat_transfer] model``):

- ``adiabatic``: no heat (the paper; the default);
- ``isothermal``: the cylinder and tube gas are held at the initial temperature T0: the heat
  flow is whatever keeps dT/dt = 0 (the slow limit, the isothermal closed form);
- ``convective``: Newton's law Q = h A (T_w - T) on each wall at the initial temperature, with
  a given coefficient h or one from the correlations below.

The heat enters the first law of each control volume (eqs. 1-3 and 11 plus a heat term):
m_B c_v dT_B/dt = (adiabatic rate) + Q_B and dU_E/dt = (adiabatic rate) + Q_E.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

from pneulaunch.parts import ADIABATIC, CONVECTIVE, HEAT, ISOTHERMAL, REAL, REAL_GAS
from pneulaunch.physics import realgas

if TYPE_CHECKING:
    from pneulaunch.parts import LaunchParameters
HEAT_MODELS = {"adiabatic": ADIABATIC, "isothermal": ISOTHERMAL, "convective": CONVECTIVE}

# The gas cylinder's wall area when the config gives none: a cylinder of length three times
# its diameter (industrial 10-50 L bottles are 3-6 diameters long; 3 gives the smaller area).
CYLINDER_ASPECT_RATIO = 3.0


def newton_heat_rate(
    coefficient: float, area: float, wall_temperature: float, gas_temperature: float
) -> float:
    """Heat flow into the gas Q = h A (T_w - T) [W]; h [W/(m^2 K)], A [m^2], temperatures [K].

    Examples
    --------
    >>> round(newton_heat_rate(50.0, 0.5, 293.15, 193.15), 6)  # a cold gas warmed by its wall
    2500.0
    """
    return coefficient * area * (wall_temperature - gas_temperature)


def cylinder_wall_area(volume: float, aspect_ratio: float = CYLINDER_ASPECT_RATIO) -> float:
    """Inner wall area of a cylindrical bottle of ``volume`` [m^3] and length/diameter
    ``aspect_ratio`` [-], ends included [m^2]: pi D (L + D/2) with V = pi D^2 L / 4.

    Examples
    --------
    >>> round(cylinder_wall_area(0.03), 4)  # the paper's 30 L bottle
    0.5995
    """
    diameter = (4.0 * volume / (math.pi * aspect_ratio)) ** (1.0 / 3.0)
    return math.pi * diameter * (aspect_ratio * diameter + 0.5 * diameter)


def tube_wall_area(gas_volume: float, bore_area: float, bore_diameter: float) -> float:
    """Wall area the tube gas touches [m^2]: the bore over the gas column's length V_E / S_i
    and the two ends (breech and the robot's tail).

    Examples
    --------
    >>> round(tube_wall_area(0.0125, 0.25 * math.pi * 0.102**2, 0.102), 4)
    0.5065
    """
    return math.pi * bore_diameter * gas_volume / bore_area + 2.0 * bore_area


def natural_convection_coefficient(
    conductivity: float,
    viscosity: float,
    density: float,
    cp: float,
    temperature: float,
    wall_temperature: float,
    gravity: float,
) -> float:
    """Turbulent natural convection on the walls of a closed vessel h [W/(m^2 K)].

    Nu_L = 0.10 Ra_L^(1/3) (Incropera et al., *Fundamentals of Heat and Mass Transfer*, 6th ed.,
    eq. 9.27's turbulent limit, McAdams 1954), in which the length cancels:
    h = 0.10 k (g beta |dT| / (nu alpha))^(1/3), beta = 1/T for an ideal gas, nu = mu/rho,
    alpha = k/(rho c_p). Properties [SI]: k [W/(m K)], mu [Pa s], rho [kg/m^3], c_p [J/(kg K)].

    Examples
    --------
    Air at 2 MPa cooled by 60 K in its bottle:

    >>> round(natural_convection_coefficient(0.0257, 1.81e-5, 23.8, 1005.0, 233.15, 293.15, 9.80665), 1)
    35.9
    """
    delta = abs(wall_temperature - temperature)
    if delta == 0.0 or gravity == 0.0:
        return 0.0
    film = 0.5 * (wall_temperature + temperature)
    nu = viscosity / density
    alpha = conductivity / (density * cp)
    return 0.10 * conductivity * (gravity * delta / (film * nu * alpha)) ** (1.0 / 3.0)


def forced_convection_coefficient(
    conductivity: float, viscosity: float, density: float, cp: float, speed: float, diameter: float
) -> float:
    """Turbulent forced convection in a pipe h [W/(m^2 K)]: the Colburn equation
    Nu_D = 0.023 Re_D^0.8 Pr^(1/3) (Incropera et al., 6th ed., eq. 8.59), Re_D = rho u D / mu.

    In the tube, ``speed`` is the robot's (the gas column moves between 0 at the breech and the
    robot's speed at its tail, stirred by the valve jet); ``diameter`` the bore [m].

    Examples
    --------
    Air at 0.4 MPa (4.76 kg/m^3) moving at 10 m/s in a 102 mm bore:

    >>> round(forced_convection_coefficient(0.0257, 1.81e-5, 4.76, 1005.0, 10.0, 0.102), 1)
    113.7
    """
    if speed == 0.0:
        return 0.0
    reynolds = density * abs(speed) * diameter / viscosity
    prandtl = viscosity * cp / conductivity
    return 0.023 * reynolds**0.8 * prandtl ** (1.0 / 3.0) * conductivity / diameter


def wall_heat_rates(
    coefficient: float,
    conductivity: float,
    viscosity: float,
    cp: float,
    gravity: float,
    wall_temperature: float,
    cylinder_volume: float,
    cylinder_area: float,
    bore_area: float,
    cylinder_mass: float,
    cylinder_temperature: float,
    tube_temperature: float,
    tube_density: float,
    tube_volume: float,
    speed: float,
) -> tuple[float, float]:
    """Convective heat into the cylinder gas and the tube gas (Q_B, Q_E) [W], walls at
    ``wall_temperature`` [K].

    A ``coefficient`` h >= 0 [W/(m^2 K)] applies to both walls; a negative one takes h from
    the correlations: natural convection in the cylinder, in the tube the larger of natural and
    forced convection at the robot's ``speed`` [m/s]. Gas properties: ``conductivity``
    [W/(m K)], ``viscosity`` [Pa s], ``cp`` [J/(kg K)]; the cylinder's ``cylinder_volume``
    [m^3], wall ``cylinder_area`` [m^2] and gas mass [kg] and temperature [K]; the tube's
    ``bore_area`` [m^2] and gas temperature [K], density [kg/m^3] and volume [m^3].

    Examples
    --------
    >>> q_b, q_e = wall_heat_rates(100.0, 0.0263, 1.846e-5, 1005.0, 9.81, 293.15, 0.03, 0.53,
    ...                            0.00817, 0.7, 283.15, 303.15, 4.0, 0.0125, 5.0)
    >>> round(q_b), round(q_e)
    (530, -507)
    """
    bore = math.sqrt(4.0 * bore_area / math.pi)
    if coefficient >= 0.0:
        h_b = h_e = coefficient
    else:
        h_b = natural_convection_coefficient(
            conductivity,
            viscosity,
            cylinder_mass / cylinder_volume,
            cp,
            cylinder_temperature,
            wall_temperature,
            gravity,
        )
        natural = natural_convection_coefficient(
            conductivity, viscosity, tube_density, cp, tube_temperature, wall_temperature, gravity
        )
        forced = forced_convection_coefficient(conductivity, viscosity, tube_density, cp, speed, bore)
        h_e = max(natural, forced)
    q_b = newton_heat_rate(h_b, cylinder_area, wall_temperature, cylinder_temperature)
    q_e = newton_heat_rate(
        h_e, tube_wall_area(tube_volume, bore_area, bore), wall_temperature, tube_temperature
    )
    return q_b, q_e


def isothermal_tube_energy_rate(
    mass: float,
    air: float,
    volume: float,
    temperature: float,
    mass_rate: float,
    air_rate: float,
    volume_rate: float,
    p: LaunchParameters,
) -> float:
    """dU_E/dt [W] the tube gas would have at constant temperature, given the rates of its
    mass, its air and its volume [kg/s, kg/s, m^3/s]: the isothermal model's heat balances the
    first law against it."""
    charge_rate = mass_rate - air_rate
    if not (
        REAL_GAS and p.gas_model == REAL
    ):  # (air_rate is 0 for pure air: c_v T dm/dt, as the paper's ideal gas)
        return p.air_cv * temperature * air_rate + p.cv * temperature * charge_rate
    charge = max(mass - air, 0.0)
    rho = charge / volume
    u, _, u_rho = realgas.internal_energy(temperature, rho, p.gas_grid, p.gas_props, p.gas_sat)
    rho_rate = charge_rate / volume - charge * volume_rate / (volume * volume)
    return p.air_cv * temperature * air_rate + u * charge_rate + charge * u_rho * rho_rate


# How far above its correlation a wall's heat-transfer coefficient may plausibly be: swirl, the
# valve's jet on the wall, a wet wall (issue 23's sanity bound on booked heat)
PLAUSIBLE_FACTOR = 10.0


class HeatBound(NamedTuple):
    """The most heat power [W] a vessel's wall could pass by convection (:func:`heat_bound`)."""

    power: float  # [W]
    coefficient: float  # h [W/(m^2 K)], PLAUSIBLE_FACTOR x the correlation
    area: float  # [m^2]
    difference: float  # the largest |T_wall - T| [K]


def heat_bound(
    conductivity: float,
    viscosity: float,
    cp: float,
    kappa: float,
    gravity: float,
    wall_temperature: float,
    density: float,
    area: float,
    pressure_ratio: float,
    speed: float = 0.0,
    diameter: float = 0.0,
) -> HeatBound:
    """:data:`PLAUSIBLE_FACTOR` x the convection a wall of ``area`` [m^2] could pass to a gas of
    ``density`` [kg/m^3] at most ``pressure_ratio`` from its start [-] (the largest of p0/p and
    p/p0 over the run), moved at ``speed`` [m/s] through a bore of ``diameter`` [m] (0: a
    closed vessel, natural convection only). The gas is at most the isentropic change of that
    ratio from the wall temperature: |dT| <= T_w ((ratio)^((kappa - 1)/kappa) - 1), which heat
    only shrinks. Properties as :func:`natural_convection_coefficient`.

    Examples
    --------
    A 30 L bottle of air from 2 to 1 MPa: at most 64.2 K from its wall, h at most 10 x 37
    W/(m^2 K), 12.7 kW over 0.53 m^2.

    >>> bound = heat_bound(0.0263, 1.846e-5, 1004.7, 1.4, 9.80665, 293.15, 23.8, 0.53, 2.0)
    >>> round(bound.difference, 1), round(bound.coefficient), round(bound.power / 1e3, 1)
    (64.2, 372, 12.7)
    """
    difference = wall_temperature * (max(pressure_ratio, 1.0) ** ((kappa - 1.0) / kappa) - 1.0)
    gas_temperature = wall_temperature - difference
    natural = natural_convection_coefficient(
        conductivity, viscosity, density, cp, gas_temperature, wall_temperature, gravity
    )
    forced = 0.0
    if diameter > 0.0:
        forced = forced_convection_coefficient(conductivity, viscosity, density, cp, speed, diameter)
    coefficient = PLAUSIBLE_FACTOR * max(natural, forced)
    return HeatBound(coefficient * area * difference, coefficient, area, difference)


def rates(
    p: LaunchParameters,
    cylinder_mass: float,
    cylinder_temperature: float,
    cylinder_cv: float,
    cylinder_rate: float,
    tube_mass: float,
    tube_air: float,
    tube_volume: float,
    tube_temperature: float,
    tube_rate: float,
    tube_mass_rate: float,
    air_rate: float,
    volume_rate: float,
    speed: float,
) -> tuple[float, float, float]:
    """The heat part of the model: (Q_B, Q_E [W], dT_B/dt [K/s]), the cylinder's by
    ``p.heat_model``, the tube's by ``p.tube_heat_model``.

    ``cylinder_rate`` [K/s] and ``tube_rate`` [W] are the adiabatic rates of the cylinder's
    temperature and the tube gas's internal energy; the tube gas's mass, air and volume change
    at ``tube_mass_rate``, ``air_rate`` [kg/s] and ``volume_rate`` [m^3/s]. Adiabatic: no heat,
    the rate as it is. Isothermal: the heat that holds the gas at its temperature. Convective:
    :func:`wall_heat_rates`, walls at the initial temperature.
    """
    q_b = q_e = 0.0
    if HEAT and (p.heat_model == CONVECTIVE or p.tube_heat_model == CONVECTIVE):
        convective_b, convective_e = wall_heat_rates(
            p.heat_coefficient,
            p.gas_conductivity,
            p.gas_viscosity,
            p.cp,
            p.gravity,
            p.initial_temperature,
            p.cylinder_volume,
            p.cylinder_wall_area,
            p.bore_area,
            cylinder_mass,
            cylinder_temperature,
            tube_temperature,
            tube_mass / tube_volume,
            tube_volume,
            speed,
        )
        q_b = convective_b if p.heat_model == CONVECTIVE else 0.0
        q_e = convective_e if p.tube_heat_model == CONVECTIVE else 0.0
    if HEAT and p.tube_heat_model == ISOTHERMAL:
        isothermal = isothermal_tube_energy_rate(
            tube_mass, tube_air, tube_volume, tube_temperature, tube_mass_rate, air_rate, volume_rate, p
        )
        q_e = isothermal - tube_rate
    if HEAT and p.heat_model == ISOTHERMAL:
        return -cylinder_mass * cylinder_cv * cylinder_rate, q_e, 0.0
    return q_b, q_e, cylinder_rate + q_b / (cylinder_mass * cylinder_cv)


__all__ = [
    "ADIABATIC",
    "CONVECTIVE",
    "HEAT_MODELS",
    "ISOTHERMAL",
    "PLAUSIBLE_FACTOR",
    "HeatBound",
    "cylinder_wall_area",
    "forced_convection_coefficient",
    "heat_bound",
    "isothermal_tube_energy_rate",
    "natural_convection_coefficient",
    "newton_heat_rate",
    "rates",
    "tube_wall_area",
    "wall_heat_rates",
]

# Inlined into the model by the compiled solver: the heat part is pruned where it is off.
INLINED = ("rates",)
