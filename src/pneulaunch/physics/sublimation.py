"""CO2 below its triple point, for the real-gas tables (:mod:`pneulaunch.gastables`): the
sublimation line and dry ice beside it, the condensed side of the tube's vapour-solid mixture
(issue 23; docs/physics.md, "Tube: a wet charge and dry ice")."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np

SUBLIMATION = {"carbon_dioxide": ((-14.740846, 1.0), (2.4327015, 1.9), (-5.3061778, 2.9))}
# Dry ice on the sublimation line [kg/m^3]: 1562 at 194.7 K (CRC Handbook, 1.56 g/cm^3), taken as
# constant; its internal energy from Clapeyron's equation (:func:`_solid_side`).
SOLID_DENSITY = {"carbon_dioxide": 1562.0}


def sublimation_pressure(
    name: str, temperature: float, triple_temperature: float, triple_pressure: float
) -> float:
    """The sublimation pressure [Pa] at ``temperature`` [K] below the triple point (:data:`SUBLIMATION`).

    Examples
    --------
    CO2 sublimes at 1 atm at 194.7 K:

    >>> round(sublimation_pressure("carbon_dioxide", 194.686, 216.592, 517950.0))
    101329
    """
    x = 1.0 - temperature / triple_temperature
    total = sum(a * x**exponent for a, exponent in SUBLIMATION[name])
    return triple_pressure * math.exp(triple_temperature / temperature * total)


def solid_side(sat: np.ndarray, i: int, name: str, state: Any, t: float, t_t: float, offset: float) -> None:
    """Node i of the sublimation line (temperature t [K], at or below the triple point t_t; u
    and h carry the table's ``offset`` [J/kg]): the vapour on it (P, rho_v, u_v, h_v, s_v from
    CoolProp at the sublimation pressure) and dry ice beside it, of density
    :data:`SOLID_DENSITY` and internal energy by Clapeyron's equation on the analytic sublimation
    pressure, h_v - h_s = T (v_v - v_s) dP/dT, u_s = h_s - P v_s: 573 kJ/kg of sublimation at
    194.7 K, Giauque & Egan's (J. Chem. Phys. 5 (1937) 45) measured 25.23 kJ/mol
    (tests/physics/test_tube_phases.py)."""
    import CoolProp

    from pneulaunch.physics import realgas

    p_t = state.p_triple()
    p = sublimation_pressure(name, t, t_t, p_t)
    x = 1.0 - t / t_t
    total = sum(a * x**e for a, e in SUBLIMATION[name])
    d_total = sum(a * e * x ** (e - 1.0) for a, e in SUBLIMATION[name])  # d/dx
    slope = p * (-t_t / t**2 * total - d_total / t)  # dP/dT [Pa/K], of ln P = ln P_t + T_t/T S(x)
    state.specify_phase(CoolProp.iphase_gas)
    state.update(CoolProp.PT_INPUTS, p, t)
    state.unspecify_phase()
    rho_v, u_v, h_v = state.rhomass(), state.umass() + offset, state.hmass() + offset
    rho_s = SOLID_DENSITY[name]
    h_s = h_v - t * (1.0 / rho_v - 1.0 / rho_s) * slope
    sat[realgas.SAT_P, i], sat[realgas.SAT_RHO_V, i] = p, rho_v
    sat[realgas.SAT_U_V, i], sat[realgas.SAT_H_V, i], sat[realgas.SAT_S_V, i] = u_v, h_v, state.smass()
    sat[realgas.SAT_RHO_S, i], sat[realgas.SAT_U_S, i] = rho_s, h_s - p / rho_s
