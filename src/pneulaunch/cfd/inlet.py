"""The gas inlet at the breech: over the whole bore, or the valve's sonic jet through its orifice.

Both models let the valve's gas in at the breech; they differ in what it carries besides mass.
The default inlet (``bore``) spreads the lumped valve flow over the whole bore at the cylinder
temperature: a few m/s, so the gas brings its enthalpy and almost no momentum (about 3 N on the
minirobot). The real valve sends a choked jet through its orifice, whose momentum flux (up to
135 N on the minirobot, a quarter of the mean net force on the robot) the chamber turns into a
pressure rise towards the robot (issue 24 item 7). The ``orifice`` inlet resolves it: an inlet
patch of the orifice's effective area A_j = C_d A_valve at the axis (the rest of the breech a
wall) that carries the throat's state (:func:`throat_state`):

- the sonic temperature T* = 2 T_0 / (kappa + 1) and velocity u* = sqrt(kappa R T*), so that
  the jet's total enthalpy is the cylinder's (h* + u*^2/2 = c_p T_0);
- the face pressure that passes the lumped mass flow, p = m_dot R T* / (u* A_j): the throat's
  p* = p_0 (2 / (kappa + 1))^(kappa / (kappa - 1)) once the valve is open (A_j the vena
  contracta), lower while it opens (the same flow through the full disc). It is never put below
  the chamber's pressure (the velocity is then lowered to keep the mass flow).

The face's momentum flux m_dot u* + (p - p_chamber) A_j is then the real orifice's
(:func:`orifice_thrust`; Birch et al. 1987's notional-nozzle thrust): :func:`jet_momentum_ratio`
reports it (1 but while the valve opens).

Two simpler inlets were tried and fail (measured, docs/cfd.md "Shared assumptions"): the mass
flow with OpenFOAM's ``flowRateInletVelocity`` over A_j at the total temperature less the jet's
kinetic energy runs away (Courant number 1.7 then 50 in two steps: a lower face pressure
lowers the face density, which raises the velocity); a fixed velocity at that temperature is
stable but lets in 40 % too little gas (its face pressure falls below the chamber's). With
p, u and T all fixed at the face the pressure equation still sets the face's flux, so the gas
let in is checked by the mass balance, as for every case.

References: Birch, Hughes, Morgan, Swaffield (1987), "Velocity decay of high pressure jets",
Combust. Sci. Technol. 52; Anderson, "Modern Compressible Flow", ch. 5 (the choked orifice).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from pneulaunch.physics.gas import critical_pressure_ratio

if TYPE_CHECKING:
    from pneulaunch.config import LaunchConfig
    from pneulaunch.result import Result

INLETS = ("bore", "orifice")


def bore_face_density(lumped: Result, gas_constant: float) -> np.ndarray:
    """The bore inlet's face density [kg/m^3] over the lumped run's times: the chamber's
    pressure (the face's) at the cylinder's temperature (the inflow's)."""
    return lumped["tube_pressure"] / (gas_constant * lumped["cylinder_temperature"])


def _sonic(
    cylinder_temperature: np.ndarray, kappa: float, gas_constant: float
) -> tuple[np.ndarray, np.ndarray]:
    """The throat's temperature T* = 2 T_0 / (kappa + 1) [K] and velocity u* = sqrt(kappa R T*)
    [m/s] of a choked orifice fed at ``cylinder_temperature`` [K] (Anderson, eq. 5.20)."""
    t_star = 2.0 * np.asarray(cylinder_temperature, dtype=float) / (kappa + 1.0)
    return t_star, np.sqrt(kappa * gas_constant * t_star)  # physics.gas.speed_of_sound, on arrays


def orifice_radius(valve_area: float, discharge_coefficient: float) -> float:
    """The radius [m] of the jet inlet: a disc of the orifice's effective (vena contracta)
    area C_d A [m^2] at full opening."""
    return math.sqrt(discharge_coefficient * valve_area / math.pi)


def throat_state(
    mass_flow: np.ndarray,
    cylinder_temperature: np.ndarray,
    chamber_pressure: np.ndarray,
    area: float,
    kappa: float,
    gas_constant: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The orifice inlet's face state (module docstring): pressure [Pa], velocity [m/s] and
    temperature [K] that pass ``mass_flow`` [kg/s] through ``area`` [m^2] at the sonic
    temperature of the cylinder's ``cylinder_temperature`` [K], the pressure never below the
    ``chamber_pressure`` [Pa]."""
    flow = np.asarray(mass_flow, dtype=float)
    t_star, u_star = _sonic(cylinder_temperature, kappa, gas_constant)
    pressure = np.maximum(
        flow * gas_constant * t_star / (u_star * area), np.asarray(chamber_pressure, dtype=float)
    )
    velocity = flow * gas_constant * t_star / (pressure * area)  # u* unless the pressure was raised
    return pressure, velocity, t_star


def orifice_thrust(
    mass_flow: np.ndarray,
    cylinder_pressure: np.ndarray,
    cylinder_temperature: np.ndarray,
    pressure: np.ndarray,
    kappa: float,
    gas_constant: float,
) -> np.ndarray:
    """The momentum flux [N] of a choked orifice's jet once expanded to ``pressure`` [Pa]:
    m_dot u* + (p* - p) A*, with the throat's u* = sqrt(kappa R T*), T* = 2 T_0 / (kappa + 1),
    p* = p_0 (2 / (kappa + 1))^(kappa / (kappa - 1)) and A* = m_dot / (rho* u*) (Birch et al.
    1987's notional nozzle; Anderson, eq. 5.20)."""
    flow = np.asarray(mass_flow, dtype=float)
    t_star, u_star = _sonic(cylinder_temperature, kappa, gas_constant)
    p_star = np.asarray(cylinder_pressure, dtype=float) * critical_pressure_ratio(kappa)
    area_star = flow * gas_constant * t_star / (p_star * u_star)
    return flow * u_star + (p_star - np.asarray(pressure, dtype=float)) * area_star


def jet_momentum_ratio(
    time: np.ndarray,
    mass_flow: np.ndarray,
    cylinder_pressure: np.ndarray,
    cylinder_temperature: np.ndarray,
    chamber_pressure: np.ndarray,
    area: float,
    kappa: float,
    gas_constant: float,
) -> float:
    """The impulse of the orifice inlet's momentum flux m_dot u + (p - p_chamber) A
    (:func:`throat_state` through ``area``) over the real orifice's (:func:`orifice_thrust`),
    both integrated over ``time`` [s]: 1 is exact [-]."""
    flow = np.asarray(mass_flow, dtype=float)
    pressure, velocity, _ = throat_state(
        flow, cylinder_temperature, chamber_pressure, area, kappa, gas_constant
    )
    face = flow * velocity + (pressure - np.asarray(chamber_pressure, dtype=float)) * area
    real = orifice_thrust(
        flow, cylinder_pressure, cylinder_temperature, chamber_pressure, kappa, gas_constant
    )
    real_impulse = float(np.trapezoid(real, time))
    return float(np.trapezoid(face, time)) / real_impulse if real_impulse > 0.0 else 1.0


@dataclass(frozen=True)
class JetInlet:
    """An orifice inlet of ``area`` [m^2] (whole circle) for a perfect gas of ``gas_constant``
    [J/(kg K)] and ``kappa`` [-]."""

    area: float
    gas_constant: float
    kappa: float

    def face_state(self, lumped: Result) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The face's pressure [Pa], velocity [m/s] and temperature [K] over the lumped run's
        times (:func:`throat_state` of its valve flow, cylinder temperature and tube pressure)."""
        return throat_state(
            lumped["valve_mass_flow"],
            lumped["cylinder_temperature"],
            lumped["tube_pressure"],
            self.area,
            self.kappa,
            self.gas_constant,
        )

    def momentum_ratio(self, lumped: Result) -> float:
        """The inlet's impulse over the real orifice's (:func:`jet_momentum_ratio`) [-]."""
        return jet_momentum_ratio(
            lumped["time"],
            lumped["valve_mass_flow"],
            lumped["cylinder_pressure"],
            lumped["cylinder_temperature"],
            lumped["tube_pressure"],
            self.area,
            self.kappa,
            self.gas_constant,
        )


def jet_inlet(config: LaunchConfig, radius: float | None) -> JetInlet | None:
    """The orifice inlet of a case whose inlet disc has ``radius`` [m] (the geometry's
    ``r_inlet``): its area and the gas's R and kappa; None for the bore inlet (no radius)."""
    if radius is None:
        return None
    from pneulaunch.physics.gas import get_gas

    gas = get_gas(config.cylinder.gas)
    return JetInlet(math.pi * radius**2, gas.R, gas.kappa)
