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
    """

    name: str
    molar_mass: float
    kappa: float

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
# Air's molar mass 28.9647 g/mol gives R = 287.05 J/(kg K), the value of the errata.
GASES: dict[str, Gas] = {
    "air": Gas("air", 28.9647e-3, 1.400),
    "nitrogen": Gas("nitrogen", 28.0134e-3, 1.400),
    "helium": Gas("helium", 4.002602e-3, 5.0 / 3.0),
    "carbon_dioxide": Gas("carbon_dioxide", 44.0095e-3, 1.289),
}


def get_gas(name: str) -> Gas:
    """Return the gas called ``name`` (see :data:`GASES`); raise ``KeyError`` if unknown."""
    return GASES[name]


def critical_pressure_ratio(kappa: float) -> float:
    """Critical pressure ratio beta = (2 / (kappa + 1))^(kappa / (kappa - 1)) [-].

    Eq. (9) of the paper. The printed value 0.5283 holds for kappa = 1.4 only (0.52828);
    helium gives 0.48710, carbon dioxide 0.54649.
    """
    return (2.0 / (kappa + 1.0)) ** (kappa / (kappa - 1.0))


def pressure(mass: float, temperature: float, volume: float, R: float) -> float:  # noqa: N803
    """Ideal-gas pressure P = m R T / V [Pa]; eq. (13) of the paper.

    mass [kg], temperature [K], volume [m^3], R [J/(kg K)].
    """
    return mass * R * temperature / volume


def mass_from_state(p: float, temperature: float, volume: float, R: float) -> float:  # noqa: N803
    """Ideal-gas mass m = P V / (R T) [kg] of a volume [m^3] at p [Pa] and temperature [K]."""
    return p * volume / (R * temperature)


def temperature_from_internal_energy(internal_energy: float, mass: float, cv: float) -> float:
    """Temperature T = U / (m c_v) [K] of a gas of internal energy U [J]; eq. (12)."""
    return internal_energy / (mass * cv)


def speed_of_sound(kappa: float, R: float, temperature: float) -> float:  # noqa: N803
    """Speed of sound a = sqrt(kappa R T) [m/s] of an ideal gas."""
    return math.sqrt(kappa * R * temperature)
