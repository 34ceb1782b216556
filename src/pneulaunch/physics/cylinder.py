"""The gas cylinder: an adiabatic, rigid, well-mixed volume that discharges through the valve.

First law for a constant-volume control volume with no heat and no work (eqs. 1-2):
d(m c_v T) = h dm, with h the specific enthalpy of the gas that crosses the boundary.
"""

from __future__ import annotations


def temperature_rate(
    mass: float,
    temperature: float,
    outflow: float,
    inflow_temperature: float,
    kappa: float,
) -> float:
    """Rate of change of the cylinder gas temperature dT_B/dt [K/s], eq. (3).

    Outflow (eq. 3 of the paper): dT_B/dt = (kappa - 1) (T_B / m_B) dm_B/dt.
    Back-flow at temperature T_in: dT_B/dt = (dm_B/dt / m_B) (kappa T_in - T_B), from the same
    energy balance (eqs. 1-2) with the enthalpy c_p T_in of the entering gas.

    Parameters
    ----------
    mass : float
        m_B [kg].
    temperature : float
        T_B [K].
    outflow : float
        -dm_B/dt [kg/s], negative when gas flows back in from the tube.
    inflow_temperature : float
        Temperature of gas entering on back-flow [K].
    kappa : float
        Ratio of specific heats [-].

    Examples
    --------
    The minirobot's charge (0.713 kg, 20 degC) losing 1 kg/s cools at 0.4 T / m:

    >>> round(temperature_rate(0.713, 293.15, 1.0, 300.0, 1.4), 2)
    -164.46
    """
    if outflow >= 0.0:
        return -(kappa - 1.0) * temperature * outflow / mass
    return -outflow / mass * (kappa * inflow_temperature - temperature)


def pressure_rate(mass: float, pressure: float, outflow: float, kappa: float) -> float:
    """Rate of change of the cylinder pressure during discharge dP_B/dt [Pa/s]; eq. (5).

    dP_B/dt = kappa (P_B / m_B) dm_B/dt with dm_B/dt = -outflow. Implied by the state
    (m_B, T_B) and the equation of state; kept for reference and tests, the solver integrates
    temperature (eq. 3) instead.

    Parameters
    ----------
    mass : float
        m_B [kg].
    pressure : float
        P_B [Pa].
    outflow : float
        -dm_B/dt [kg/s].
    kappa : float
        Ratio of specific heats [-].

    Examples
    --------
    >>> round(pressure_rate(0.713, 2e6, 1.0, 1.4) / 1e6, 4)  # MPa/s
    -3.9271
    """
    return -kappa * pressure * outflow / mass


def isentropic_pressure(initial_pressure: float, mass_fraction: float, kappa: float) -> float:
    """Pressure [Pa] after adiabatic discharge to mass_fraction = m / m0 [-]: P0 (m/m0)^kappa.

    The closed-form integral of eqs. (3) and (5) for outflow only (an isentrope); initial
    pressure P0 [Pa], kappa [-].

    Examples
    --------
    Half the air gone from 2 MPa leaves 2 MPa x 0.5^1.4:

    >>> round(isentropic_pressure(2e6, 0.5, 1.4))
    757858
    """
    return initial_pressure * mass_fraction**kappa


def stored_energy(pressure: float, volume: float, ambient_pressure: float, kappa: float) -> float:
    """Energy stored in a gas charge: the work it does expanding adiabatically to ambient [J].

    The charge (pressure P0, volume V0) expands isentropically until its pressure is the
    ambient P_a; its internal energy falls by P0 V0 / (kappa - 1) (1 - (P_a/P0)^((kappa-1)/kappa)),
    of which P_a (V1 - V0), V1 = V0 (P0/P_a)^(1/kappa), pushes the ambient back. The rest,

        E = P0 V0 / (kappa - 1) [1 - (P_a/P0)^((kappa-1)/kappa)] - P_a V0 [(P0/P_a)^(1/kappa) - 1],

    is the most an adiabatic launcher can give the projectile: the denominator of
    ``efficiency_of_stored_energy``. Elementwise for numpy arrays.

    Parameters
    ----------
    pressure : float
        P0, absolute [Pa].
    volume : float
        V0 [m^3].
    ambient_pressure : float
        P_a, absolute [Pa], where the gas ends (at the muzzle).
    kappa : float
        Ratio of specific heats [-].

    References
    ----------
    The closed adiabatic expansion work of an ideal gas, e.g. Cengel & Boles,
    *Thermodynamics*, 8th ed., Sect. 7-11; net of the atmosphere as in the exergy of a closed
    system (Sect. 8-4) without heat exchange.

    Examples
    --------
    The minirobot's 30 L at 2 MPa into 0.244 MPa of water, and 1 L of air at 7 bar gauge:

    >>> round(stored_energy(2e6, 0.03, 0.244e6, 1.4))
    42192
    >>> round(stored_energy(801325.0, 1e-3, 101325.0, 1.4), 1)
    551.3
    """
    ratio = ambient_pressure / pressure
    expansion = pressure * volume / (kappa - 1.0) * (1.0 - ratio ** ((kappa - 1.0) / kappa))
    return expansion - ambient_pressure * volume * (ratio ** (-1.0 / kappa) - 1.0)


def temperature_rate_of_fluid(
    mass: float,
    density: float,
    outflow: float,
    enthalpy: float,
    internal_energy: float,
    heat_capacity: float,
    energy_density_slope: float,
) -> float:
    """dT_B/dt [K/s] of any fluid in a rigid, adiabatic vessel, from the first law d(m u) = h dm.

    With u = u(T, rho), rho = m / V: m (u_T dT + u_rho drho) + u dm = h dm, so for the mass
    leaving at ``outflow`` = -dm/dt [kg/s] with specific enthalpy ``enthalpy`` h [J/kg],

        dT/dt = outflow (u - h + rho u_rho) / (m u_T).

    ``internal_energy`` u [J/kg], ``heat_capacity`` u_T [J/(kg K)], ``energy_density_slope``
    u_rho [J m^3/kg^2], ``mass`` [kg], ``density`` [kg/m^3]. For an ideal gas (u = c_v T,
    u_rho = 0, h = c_p T) it is eq. (3): -(kappa - 1) T outflow / m.

    Examples
    --------
    >>> round(temperature_rate_of_fluid(0.713, 23.8, 1.0, 1004.7 * 293.15, 717.6 * 293.15, 717.6, 0.0), 1)
    -164.5
    """
    return outflow * (internal_energy - enthalpy + density * energy_density_slope) / (mass * heat_capacity)
