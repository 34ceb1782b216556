"""Ideal-gas properties and the equation of state.

The working gas is a calorically perfect ideal gas: constant c_p, c_v and kappa (the paper's
assumption in Section 2, "the pressure-specific heat capacity is constant"). The specific gas
constant R is the universal gas constant divided by the molar mass (the paper's nomenclature
calls R "universal constant"; that is an erratum, see ``docs/physics.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

UNIVERSAL_GAS_CONSTANT = 8.314462618  # [J/(mol K)], CODATA 2018 exact value
STANDARD_TEMPERATURE = 293.15  # [K], 20 degC, the default gas temperature


@dataclass(frozen=True)
class Gas:
    """A calorically perfect gas species.

    Attributes
    ----------
    name
        Key used in configs (``air``, ``nitrogen``, ``helium``, ``carbon_dioxide``).
    molar_mass
        [kg/mol].
    kappa
        Ratio of specific heats c_p / c_v [-] near 300 K.
    viscosity, conductivity
        Dynamic viscosity [Pa s] and thermal conductivity [W/(m K)] at 300 K and 1 bar, for the
        heat-transfer correlations of :mod:`pneulaunch.physics.heat`.
    """

    name: str
    molar_mass: float
    kappa: float
    viscosity: float = 1.846e-5
    conductivity: float = 0.0263

    @property
    def R(self) -> float:  # noqa: N802 - the symbol of the paper
        """Specific gas constant R = R_u / M [J/(kg K)]."""
        return UNIVERSAL_GAS_CONSTANT / self.molar_mass

    @property
    def cv(self) -> float:
        """Specific heat at constant volume c_v = R / (kappa - 1) [J/(kg K)]."""
        return self.R / (self.kappa - 1.0)

    @property
    def cp(self) -> float:
        """Specific heat at constant pressure c_p = kappa R / (kappa - 1) [J/(kg K)]."""
        return self.kappa * self.R / (self.kappa - 1.0)

    @property
    def critical_pressure_ratio(self) -> float:
        """Critical (choking) pressure ratio beta of eq. (9) for this gas [-]."""
        return critical_pressure_ratio(self.kappa)


# Molar masses from IUPAC standard atomic weights; kappa at 300 K and 1 bar from
# NIST Chemistry WebBook / Lemmon et al. (air 1.400, N2 1.400, He 5/3, CO2 1.289).
# Air's molar mass 28.9647 g/mol gives R = 287.055 J/(kg K) (the errata's 287.05). Viscosity
# and conductivity at 300 K: Incropera et al., *Fundamentals of Heat and Mass Transfer*, 6th
# ed., Table A.4.
GASES: dict[str, Gas] = {
    "air": Gas("air", 28.9647e-3, 1.400, 1.846e-5, 0.0263),
    "nitrogen": Gas("nitrogen", 28.0134e-3, 1.400, 1.782e-5, 0.0259),
    "helium": Gas("helium", 4.002602e-3, 5.0 / 3.0, 1.99e-5, 0.152),
    "carbon_dioxide": Gas("carbon_dioxide", 44.0095e-3, 1.289, 1.49e-5, 0.01655),
}


# CO2's vapour pressure: the ancillary equation of Span & Wagner, J. Phys. Chem. Ref. Data 25
# (1996) 1509, eq. (3.13), from the triple point to the critical point (within 3e-5 of
# CoolProp's full equation of state at 216.6-304 K, tests/physics/test_gas.py). The other gases'
# critical points (air 132.5 K, nitrogen 126.2 K, helium 5.2 K) lie far below any charge.
CO2_TRIPLE_TEMPERATURE = 216.592  # [K]
CO2_CRITICAL_TEMPERATURE = 304.1282  # [K]
CO2_CRITICAL_PRESSURE = 7.3773e6  # [Pa]
_CO2_VAPOUR = ((-7.0602087, 1.0), (1.9391218, 1.5), (-1.6463597, 2.0), (-3.2995634, 4.0))


def saturation_pressure(name: str, temperature: float) -> float:
    """The vapour pressure [Pa] of gas ``name`` at ``temperature`` [K]: above it the substance is
    liquid; NaN where it has none (above its critical or below its triple point, or a gas whose
    critical point lies far below, see :data:`_CO2_VAPOUR`).

    Examples
    --------
    >>> round(saturation_pressure("carbon_dioxide", 293.15) / 1e6, 3)  # a CO2 bottle at 20 degC
    5.729
    >>> saturation_pressure("air", 293.15)
    nan
    """
    if name != "carbon_dioxide" or not CO2_TRIPLE_TEMPERATURE <= temperature <= CO2_CRITICAL_TEMPERATURE:
        return math.nan
    x = 1.0 - temperature / CO2_CRITICAL_TEMPERATURE
    exponent = sum(a * x**t for a, t in _CO2_VAPOUR) * CO2_CRITICAL_TEMPERATURE / temperature
    return CO2_CRITICAL_PRESSURE * math.exp(exponent)


def get_gas(name: str) -> Gas:
    """Return the gas called ``name`` (see :data:`GASES`); raise ``KeyError`` if unknown.

    Examples
    --------
    >>> round(get_gas("air").R, 3), round(get_gas("air").cp, 1)
    (287.055, 1004.7)
    """
    return GASES[name]


def critical_pressure_ratio(kappa: float) -> float:
    """Critical (choking) pressure ratio of an ideal gas, eq. (9).

    Parameters
    ----------
    kappa : float
        Ratio of specific heats c_p / c_v [-].

    Returns
    -------
    float
        beta = (2 / (kappa + 1)) ** (kappa / (kappa - 1)) [-]: the ratio of downstream to
        upstream pressure below which an orifice is choked.

    Notes
    -----
    The paper prints 0.5283, which holds for kappa = 1.4 only (air, nitrogen); helium
    (kappa 5/3) gives 0.48714 and carbon dioxide (kappa 1.289) 0.54772.

    References
    ----------
    Saad, *Compressible Fluid Flow*, 2nd ed., Sect. 3.5; Anderson, *Modern Compressible Flow*,
    3rd ed., eq. (5.20) with M = 1.

    Examples
    --------
    >>> round(critical_pressure_ratio(1.4), 5)
    0.52828
    >>> round(critical_pressure_ratio(5.0 / 3.0), 5), round(critical_pressure_ratio(1.289), 5)
    (0.48714, 0.54772)
    """
    return (2.0 / (kappa + 1.0)) ** (kappa / (kappa - 1.0))


def pressure(mass: float, temperature: float, volume: float, R: float) -> float:  # noqa: N803
    """Ideal-gas pressure, eq. (13).

    Parameters
    ----------
    mass : float
        Gas mass m [kg].
    temperature : float
        Temperature T [K].
    volume : float
        Volume V [m^3].
    R : float
        Specific gas constant [J/(kg K)].

    Returns
    -------
    float
        P = m R T / V [Pa].

    Examples
    --------
    0.71301 kg of air at 20 degC in 30 L (the minirobot's charge):

    >>> round(pressure(0.71301, 293.15, 0.03, get_gas("air").R) / 1e6, 4)
    2.0
    """
    return mass * R * temperature / volume


def mass_from_state(p: float, temperature: float, volume: float, R: float) -> float:  # noqa: N803
    """Ideal-gas mass of a volume, m = P V / (R T) [kg].

    Parameters
    ----------
    p : float
        Pressure [Pa].
    temperature : float
        Temperature [K].
    volume : float
        Volume [m^3].
    R : float
        Specific gas constant [J/(kg K)].

    Examples
    --------
    2 MPa of air at 20 degC in 30 L:

    >>> round(mass_from_state(2e6, 293.15, 0.03, get_gas("air").R), 5)
    0.71301
    """
    return p * volume / (R * temperature)


def temperature_from_internal_energy(internal_energy: float, mass: float, cv: float) -> float:
    """Temperature of a calorically perfect gas from its internal energy, eq. (12).

    Parameters
    ----------
    internal_energy : float
        U [J], measured from 0 K.
    mass : float
        m [kg].
    cv : float
        Specific heat at constant volume [J/(kg K)].

    Returns
    -------
    float
        T = U / (m c_v) [K].

    Examples
    --------
    >>> temperature_from_internal_energy(2.0 * 717.6 * 300.0, 2.0, 717.6)
    300.0
    """
    return internal_energy / (mass * cv)


def speed_of_sound(kappa: float, R: float, temperature: float) -> float:  # noqa: N803
    """Speed of sound of an ideal gas, a = sqrt(kappa R T) [m/s].

    Parameters
    ----------
    kappa : float
        Ratio of specific heats [-].
    R : float
        Specific gas constant [J/(kg K)].
    temperature : float
        T [K].

    References
    ----------
    Anderson, *Modern Compressible Flow*, 3rd ed., eq. (3.18); the standard atmosphere's
    340.29 m/s at sea level (15 degC).

    Examples
    --------
    >>> round(speed_of_sound(1.4, get_gas("air").R, 288.15), 1)
    340.3
    """
    return math.sqrt(kappa * R * temperature)
