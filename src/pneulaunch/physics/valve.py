"""The launch valve: isentropic orifice flow and the opening law.

Mass flow (eqs. 6-10 of the paper, corrected): the leading factor is the upstream pressure,
not the downstream one as printed in eqs. (8) and (10), and the choked branch uses
(2/(kappa+1))^((kappa+1)/(kappa-1)); with these the two branches meet continuously at the
critical ratio of eq. (9). Reference: Saad, *Compressible Fluid Flow*, 2nd ed., Sect. 3.5;
ISO 6358-1 for the discharge coefficient.
"""

from __future__ import annotations

import math

import numpy as np

# Opening-law codes (pneulaunch.parts); integers so that the compiled batch path can branch on them.
from pneulaunch.parts import COSINE, GATE, INSTANT, LINEAR, TABLE, VALVE_TABLE

# Pressure ratio above which the subsonic flow is continued linearly to zero at ratio 1.
LINEAR_RATIO = 0.999
INLINED = ("flow_ratio",)  # inlined by numba into both orifice laws (solvers/compiled.py)

OPENING_LAWS: dict[str, int] = {
    "instant": INSTANT,
    "linear": LINEAR,
    "cosine": COSINE,
    "table": TABLE,
    "gate": GATE,
}


def choked_flow_function(kappa: float, R: float) -> float:  # noqa: N803
    """Choked flow factor of the corrected eq. (10).

    Parameters
    ----------
    kappa : float
        Ratio of specific heats [-].
    R : float
        Specific gas constant [J/(kg K)].

    Returns
    -------
    float
        C* = sqrt(kappa / R (2/(kappa+1))^((kappa+1)/(kappa-1))) [s sqrt(K)/m]: the choked mass
        flux per unit area and unit discharge coefficient is C* P / sqrt(T).

    References
    ----------
    Saad, *Compressible Fluid Flow*, 2nd ed., eq. (3.59); ISO 6358-1:2013 (choked flow of air).

    Examples
    --------
    Air (kappa 1.4, R 287.055 J/(kg K)): the 0.040415 of the errata.

    >>> round(choked_flow_function(1.4, 287.055), 6)
    0.040415
    """
    return math.sqrt(kappa / R * (2.0 / (kappa + 1.0)) ** ((kappa + 1.0) / (kappa - 1.0)))


def flow_ratio(area: float, upstream_pressure: float, downstream_pressure: float) -> float:
    """The pressure ratio P_down / P_up across an orifice [-], or 1 where nothing can flow (no
    opening, or no pressure upstream): the guard every orifice law here begins with.

    >>> flow_ratio(1e-4, 2e6, 0.5e6), flow_ratio(0.0, 2e6, 0.5e6)
    (0.25, 1.0)
    """
    if area <= 0.0 or upstream_pressure <= 0.0:
        return 1.0
    return downstream_pressure / upstream_pressure


def orifice_mass_flow(
    area: float,
    discharge_coefficient: float,
    upstream_pressure: float,
    upstream_temperature: float,
    downstream_pressure: float,
    kappa: float,
    R: float,  # noqa: N803
    critical_ratio: float,
    choked_factor: float,
) -> float:
    """Mass flow through an orifice from the upstream to the downstream side, eqs. (8)-(10).

    Corrected eqs. (8) and (10), r = P_down / P_up, beta from eq. (9):

    - subsonic, r > beta:
      mdot = phi A P_up sqrt(2 kappa / ((kappa-1) R T_up) (r^(2/kappa) - r^((kappa+1)/kappa)))
    - choked, r <= beta:
      mdot = phi A P_up sqrt(kappa / (R T_up) (2/(kappa+1))^((kappa+1)/(kappa-1)))

    Above r = :data:`LINEAR_RATIO` the flow falls linearly to zero at r = 1 (the root's slope
    is infinite there, which would make the equalisation of two volumes infinitely stiff).

    Parameters
    ----------
    area : float
        Open area A [m^2].
    discharge_coefficient : float
        phi [-] (the paper's 0.6-0.65).
    upstream_pressure, downstream_pressure : float
        Absolute pressures [Pa]; requires downstream <= upstream (:func:`valve_mass_flow`
        handles either direction).
    upstream_temperature : float
        T_up [K].
    kappa : float
        Ratio of specific heats [-].
    R : float
        Specific gas constant [J/(kg K)].
    critical_ratio, choked_factor : float
        :func:`~pneulaunch.physics.gas.critical_pressure_ratio` (kappa) [-] and
        :func:`choked_flow_function` (kappa, R) [s sqrt(K)/m], constants of the gas passed in
        precomputed because this function runs millions of times in an optimization.

    Returns
    -------
    float
        Mass flow [kg/s], >= 0.

    References
    ----------
    Saad, *Compressible Fluid Flow*, 2nd ed., Sect. 3.5 (Saint-Venant-Wantzel).

    Examples
    --------
    The minirobot's valve choked at 2 MPa, 20 degC, and air at r = 0.8 (the flux of the
    isentropic tables at M = 0.5737, rho u = 1910.5 kg/(m^2 s) from 1 MPa and 300 K, times
    phi A):

    >>> beta, c_star = 0.528282, choked_flow_function(1.4, 287.055)
    >>> round(orifice_mass_flow(9.683e-5, 0.62, 2e6, 293.15, 0.3e6, 1.4, 287.055, beta, c_star), 5)
    0.28342
    >>> round(orifice_mass_flow(1e-4, 0.6, 1e6, 300.0, 0.8e6, 1.4, 287.055, beta, c_star), 5)
    0.11463
    """
    # long: the docstring carries the corrected eqs. 8-10, their parameters and worked examples.
    ratio = flow_ratio(area, upstream_pressure, downstream_pressure)
    if ratio >= 1.0:
        return 0.0
    if ratio <= critical_ratio:
        return (
            discharge_coefficient * area * upstream_pressure * choked_factor / math.sqrt(upstream_temperature)
        )
    if ratio > LINEAR_RATIO:
        # Near equal pressures the root has an infinite slope, which makes the equalisation of
        # cylinder and tube infinitely stiff; below 0.1 % pressure difference the flow falls
        # linearly to zero instead (laminar-like), continuous with the isentropic law.
        at_linear = _subsonic_flow(
            area, discharge_coefficient, upstream_pressure, upstream_temperature, LINEAR_RATIO, kappa, R
        )
        return at_linear * (1.0 - ratio) / (1.0 - LINEAR_RATIO)
    return _subsonic_flow(
        area, discharge_coefficient, upstream_pressure, upstream_temperature, ratio, kappa, R
    )


def _subsonic_flow(
    area: float,
    discharge_coefficient: float,
    upstream_pressure: float,
    upstream_temperature: float,
    ratio: float,
    kappa: float,
    R: float,  # noqa: N803
) -> float:
    """Corrected eq. (8) at the pressure ratio ``ratio`` = P_down / P_up [-]: mass flow [kg/s]."""
    flux = (
        2.0
        * kappa
        / ((kappa - 1.0) * R * upstream_temperature)
        * (ratio ** (2.0 / kappa) - ratio ** ((kappa + 1.0) / kappa))
    )
    return discharge_coefficient * area * upstream_pressure * math.sqrt(max(flux, 0.0))


def valve_mass_flow(
    area: float,
    discharge_coefficient: float,
    cylinder_pressure: float,
    cylinder_temperature: float,
    tube_pressure: float,
    tube_temperature: float,
    kappa: float,
    R: float,  # noqa: N803
    critical_ratio: float,
    choked_factor: float,
) -> float:
    """Signed mass flow through the launch valve, positive from cylinder to tube [kg/s].

    Forward flow takes the cylinder as the upstream side; if the tube pressure ever exceeds
    the cylinder's, gas flows back with the tube as the upstream side (the same law,
    :func:`orifice_mass_flow`, whose arguments these are: pressures [Pa], temperatures [K],
    area [m^2]).

    Examples
    --------
    >>> beta, c_star = 0.528282, choked_flow_function(1.4, 287.055)
    >>> forward = valve_mass_flow(1e-4, 0.6, 5e5, 300.0, 2e5, 350.0, 1.4, 287.055, beta, c_star)
    >>> back = valve_mass_flow(1e-4, 0.6, 2e5, 350.0, 5e5, 300.0, 1.4, 287.055, beta, c_star)
    >>> round(forward, 5), back == -forward
    (0.07, True)
    """
    if cylinder_pressure >= tube_pressure:
        return orifice_mass_flow(
            area,
            discharge_coefficient,
            cylinder_pressure,
            cylinder_temperature,
            tube_pressure,
            kappa,
            R,
            critical_ratio,
            choked_factor,
        )
    return -orifice_mass_flow(
        area,
        discharge_coefficient,
        tube_pressure,
        tube_temperature,
        cylinder_pressure,
        kappa,
        R,
        critical_ratio,
        choked_factor,
    )


def _ramp(s: float, law: int) -> float:
    """Opening progress in [0, 1] at normalised time s = t / t_open of a ramp law."""
    if s <= 0.0:
        return 0.0
    if s >= 1.0:
        return 1.0
    if law == LINEAR:
        return s
    if law == GATE:
        return gate_fraction(s)
    # COSINE: half a cosine wave, an S-curve with zero slope at both ends.
    return 0.5 * (1.0 - math.cos(math.pi * s))


def gate_fraction(s: float) -> float:
    """Open share of a round port [-] that a straight-edged gate uncovers to the depth s of its
    diameter (0 <= s <= 1): the circular segment, (theta - sin theta) / (2 pi) with
    theta = 2 arccos(1 - 2 s) the angle it subtends. A gate (knife, slide or guillotine) valve
    moving at constant speed opens by this law: slowly at first, fastest at half way.

    Examples
    --------
    >>> gate_fraction(0.5), gate_fraction(1.0)
    (0.5, 1.0)
    >>> round(gate_fraction(0.25), 6)  # theta = 2 pi / 3: (2 pi/3 - sqrt(3)/2) / (2 pi)
    0.195501
    """
    theta = 2.0 * math.acos(1.0 - 2.0 * s)
    return (theta - math.sin(theta)) / (2.0 * math.pi)


def opening_fraction(
    t: float,
    law: int,
    opening_time: float,
    closing_time: float,
    table_time: np.ndarray,
    table_fraction: np.ndarray,
) -> float:
    """Fraction of the full valve area open at time t [-], in [0, 1].

    Parameters
    ----------
    t : float
        Time since the launch command [s].
    law : int
        One of :data:`OPENING_LAWS`: ``instant``, ``linear`` (the paper's "opens
        progressively"), ``cosine`` (an S-curve), ``gate`` (a gate across a round port,
        :func:`gate_fraction`) or ``table``.
    opening_time : float
        t_i, from the launch command to full opening [s].
    closing_time : float
        When the valve starts to close again [s], ``inf`` for never: it then closes with the
        mirror image of its opening law, taking opening_time again (``instant`` closes at once).
    table_time, table_fraction : numpy.ndarray
        For ``table``: (time [s], open fraction [-]) pairs, interpolated linearly, end values
        held; the table carries its own closing, so closing_time is ignored.

    Examples
    --------
    >>> none = np.zeros(2)
    >>> opening_fraction(0.01, LINEAR, 0.02, math.inf, none, none)
    0.5
    >>> round(opening_fraction(0.005, COSINE, 0.02, math.inf, none, none), 6)  # (1 - cos(pi/4)) / 2
    0.146447
    >>> round(opening_fraction(0.11, LINEAR, 0.02, 0.1, none, none), 12)  # half closed again
    0.5
    """
    if VALVE_TABLE and law == TABLE:
        return float(np.interp(t, table_time, table_fraction))
    if t < 0.0:
        return 0.0
    if law == INSTANT:
        return 0.0 if t >= closing_time else 1.0
    opening = _ramp(t / opening_time, law)
    if t <= closing_time:
        return opening
    return opening * (1.0 - _ramp((t - closing_time) / opening_time, law))


def law_breakpoints(law: int, opening_time: float, closing_time: float, table_time: np.ndarray) -> np.ndarray:
    """Times [s] at which the opening law has a kink or a jump (for the integrator to stop at).

    Sorted; the table's own times for ``table``. Arguments as :func:`opening_fraction`.

    Examples
    --------
    >>> [round(float(t), 12) for t in law_breakpoints(LINEAR, 0.02, 0.1, np.zeros(2))]
    [0.02, 0.1, 0.12]
    """
    if VALVE_TABLE and law == TABLE:
        return np.sort(table_time)
    points = np.empty(3)
    count = 0
    if law != INSTANT:
        points[count] = opening_time
        count += 1
    if math.isfinite(closing_time):
        points[count] = closing_time
        count += 1
        if law != INSTANT:
            points[count] = closing_time + opening_time
            count += 1
    return np.sort(points[:count])


def real_gas_mass_flow(
    area: float,
    discharge_coefficient: float,
    upstream_pressure: float,
    choked_flux: float,
    real_critical_ratio: float,
    c1: float,
    c2: float,
    c3: float,
    c4: float,
    downstream_pressure: float,
    kappa: float,
    R: float,  # noqa: N803
    critical_ratio: float,
    choked_factor: float,
) -> float:
    """Mass flow [kg/s] of a real fluid through an isentropic nozzle, upstream to downstream.

    Choked (P_down / P_up <= r*): phi A G*, with G* = ``choked_flux`` x P_up the largest flux
    rho sqrt(2 (h0 - h)) along the fluid's isentrope (from the CoolProp table, homogeneous
    equilibrium where the expansion condenses) and r* its critical pressure ratio. Subsonic, at
    xi = (r - r*) / (1 - r*), the flux is G* times the ideal gas's share of its own choked flux
    at the ratio beta + xi (1 - beta) (``kappa``, ``R``, its ``critical_ratio`` beta and
    ``choked_factor``) times a correction C(xi), linear between C = 1 at xi = 0 and the table's
    c1-c4 at xi = 0.25, 0.5, 0.75, 0.95 and c4 beyond (the real isentropic flux there over that
    shape). Where
    the gas is ideal, r* = beta, G* = C* P / sqrt(T) and C = 1: the ideal law exactly.

    Examples
    --------
    Choked at any ratio below r*:

    >>> beta, c_star = 0.528282, choked_flow_function(1.4, 287.055)
    >>> args = (1.0, 1.0, 1.0, 1.0, 1.4, 287.055, beta, c_star)
    >>> round(real_gas_mass_flow(1e-4, 1.0, 1e6, 2.3e-3, 0.53, *args[:4], 0.3e6, *args[4:]), 4)
    0.23
    """
    ratio = flow_ratio(area, upstream_pressure, downstream_pressure)
    if ratio >= 1.0:
        return 0.0
    choked = discharge_coefficient * area * upstream_pressure * choked_flux
    if ratio <= real_critical_ratio:
        return choked
    xi = (ratio - real_critical_ratio) / (1.0 - real_critical_ratio)
    # the ideal gas's subsonic share of its choked flux at the mapped ratio (T cancels)
    mapped = critical_ratio + xi * (1.0 - critical_ratio)
    share = (
        orifice_mass_flow(1.0, 1.0, 1.0, 1.0, mapped, kappa, R, critical_ratio, choked_factor) / choked_factor
    )
    if xi < 0.25:
        correction = 1.0 + (c1 - 1.0) * xi / 0.25
    elif xi < 0.5:
        correction = c1 + (c2 - c1) * (xi - 0.25) / 0.25
    elif xi < 0.75:
        correction = c2 + (c3 - c2) * (xi - 0.5) / 0.25
    elif xi < 0.95:
        correction = c3 + (c4 - c3) * (xi - 0.75) / 0.2
    else:
        correction = c4
    return choked * share * correction
