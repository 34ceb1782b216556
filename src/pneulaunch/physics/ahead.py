"""What lies in the bore ahead of the projectile (``environment.ahead_model``).

- ``column``: the medium ahead moves as a rigid column with the robot (eq. 18's m_d); right for
  water, where sound crosses the tube in well under a millisecond (the default in water);
- ``ambient``: ambient pressure on the face and no mass ahead (the textbook closed forms and
  most air-cannon models);
- ``gas_dynamic``: the air ahead as 1D compressible (Euler) flow between the projectile's face, a
  moving piston, and the open muzzle, an outflow boundary at ambient pressure (subsonic, or
  choked where the outflow reaches the speed of sound).

The gas-dynamic column is a finite-volume method of lines on a grid of :data:`N_CELLS` equal
cells that moves with the face (arbitrary Lagrangian-Eulerian: face j moves at v (1 - j/N)), with
the Rusanov (local Lax-Friedrichs) flux (Toro, *Riemann Solvers and Numerical Methods for Fluid
Dynamics*, 3rd ed., sect. 10.5). The states are the cells' conserved quantities per unit face
area (rho, rho u, E times the cell width), so the scheme conserves mass and energy to the
integrator's tolerance: the work of the face and what leaves the muzzle close the budget. At
the face the pressure follows the simple-wave (isentropic) relation between the face's and the
first cell's velocity (a wall Riemann problem solved with the two-rarefaction approximation,
Toro sect. 9.4.1), which is exact for a piston pushing into gas at rest before the first wave
comes back: p = p_a (1 + (kappa - 1)/2 v/a)^(2 kappa/(kappa - 1)).

Here plain loops: the batch solver compiles them with the model (:mod:`pneulaunch.solvers.compiled`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from pneulaunch.parts import AMBIENT, COLUMN, GAS_DYNAMIC, GAS_DYNAMICS
from pneulaunch.physics import environment

if TYPE_CHECKING:
    from pneulaunch.parts import LaunchParameters
AHEAD_MODELS = {"column": COLUMN, "ambient": AMBIENT, "gas_dynamic": GAS_DYNAMIC}
# Cells of the gas-dynamic column: 40 resolve the face pressure of the simple wave to 0.3 % and
# the exit velocity to 0.1 % of a 160-cell run (tests/physics/test_ahead.py).
N_CELLS = 40
# The column is solved until the head is this share of its initial length from the muzzle; the
# few last cells would shrink the stable step without end. Then the face sees ambient pressure.
END_FRACTION = 0.01


def simple_wave_pressure(pressure: float, sound_speed: float, kappa: float, piston_speed: float) -> float:
    """Face pressure of a piston moving at ``piston_speed`` [m/s] into gas at rest [Pa]:
    p (1 + (kappa - 1)/2 v/a)^(2 kappa/(kappa - 1)), the simple (isentropic) wave; zero where
    a receding piston outruns the gas (cavitation of the gas, v < -2a/(kappa - 1)).

    Examples
    --------
    Air at 1 atm pushed at 50 m/s (a = 343.2 m/s):

    >>> round(simple_wave_pressure(101325.0, 343.2, 1.4, 50.0))
    123888
    """
    base = 1.0 + 0.5 * (kappa - 1.0) * piston_speed / sound_speed
    if base <= 0.0:
        return 0.0
    return pressure * base ** (2.0 * kappa / (kappa - 1.0))


def initial_cells(
    y: np.ndarray, offset: int, density: float, pressure: float, kappa: float, length: float
) -> None:
    """Write the column at rest (``density`` [kg/m^3], ``pressure`` [Pa], ``length`` [m]) into
    y[offset:offset + 3 N_CELLS] as (rho, rho u, E) x cell width, per unit area."""
    width = length / N_CELLS
    for i in range(N_CELLS):
        y[offset + 3 * i] = density * width
        y[offset + 3 * i + 1] = 0.0
        y[offset + 3 * i + 2] = pressure / (kappa - 1.0) * width


def totals(y: np.ndarray, offset: int) -> tuple[float, float]:
    """(mass, energy) of the column per unit face area [kg/m^2, J/m^2]."""
    mass = 0.0
    energy = 0.0
    for i in range(N_CELLS):
        mass += y[offset + 3 * i]
        energy += y[offset + 3 * i + 2]
    return mass, energy


def _primitive(q1, q2, q3, width, kappa):
    rho = q1 / width
    u = q2 / q1
    p = (kappa - 1.0) * (q3 / width - 0.5 * rho * u * u)
    return rho, u, p


def _rusanov(rl, ul, pl, rr, ur, pr, w, kappa):
    """Rusanov flux through a face moving at w [m/s] of (mass, momentum, energy) per unit area."""
    el = pl / (kappa - 1.0) + 0.5 * rl * ul * ul
    er = pr / (kappa - 1.0) + 0.5 * rr * ur * ur
    cl = math.sqrt(kappa * pl / rl)
    cr = math.sqrt(kappa * pr / rr)
    speed = max(abs(ul - w) + cl, abs(ur - w) + cr)
    f1 = 0.5 * (rl * (ul - w) + rr * (ur - w)) - 0.5 * speed * (rr - rl)
    f2 = 0.5 * (rl * ul * (ul - w) + pl + rr * ur * (ur - w) + pr) - 0.5 * speed * (rr * ur - rl * ul)
    f3 = 0.5 * (el * (ul - w) + pl * ul + er * (ur - w) + pr * ur) - 0.5 * speed * (er - el)
    return f1, f2, f3


def face_pressure(y: np.ndarray, offset: int, length: float, kappa: float, piston_speed: float) -> float:
    """Pressure on the projectile's face [Pa]: the simple-wave relation between the face moving
    at ``piston_speed`` [m/s] and the first cell's state; ``length`` [m] from face to muzzle."""
    width = length / N_CELLS
    rho, u, p = _primitive(y[offset], y[offset + 1], y[offset + 2], width, kappa)
    if not (p > 0.0 and rho > 0.0):
        return math.nan
    return simple_wave_pressure(p, math.sqrt(kappa * p / rho), kappa, piston_speed - u)


def rates_into(
    y: np.ndarray,
    offset: int,
    length: float,
    kappa: float,
    piston_speed: float,
    ambient_pressure: float,
    ambient_density: float,
    source_mass: float,
    source_energy: float,
    rates: np.ndarray,
) -> tuple[float, float, float]:
    """The column's rates into rates[offset:...]; returns (face pressure [Pa], mass and energy
    leaving through the muzzle per unit area [kg/(m^2 s), W/m^2]).

    ``length`` [m] from face to muzzle (the grid shrinks with it); ``source_mass`` [kg/(m^2 s)]
    and ``source_energy`` [W/m^2] enter the first cell (gas blown by the projectile). NaN
    where a trial state is unphysical, so that the integrator retries smaller.
    """
    n = N_CELLS
    width = length / n
    rho, u, p = _primitive(y[offset], y[offset + 1], y[offset + 2], width, kappa)
    if not (p > 0.0 and rho > 0.0):
        for i in range(3 * n):
            rates[offset + i] = math.nan
        return math.nan, math.nan, math.nan
    pf = simple_wave_pressure(p, math.sqrt(kappa * p / rho), kappa, piston_speed - u)
    # the face: nothing crosses it, the pressure pushes (momentum) and works (energy)
    g1, g2, g3 = 0.0, pf, pf * piston_speed
    for i in range(n):
        if i < n - 1:
            rr, ur, pr = _primitive(
                y[offset + 3 * i + 3], y[offset + 3 * i + 4], y[offset + 3 * i + 5], width, kappa
            )
            if not (pr > 0.0 and rr > 0.0):
                for k in range(3 * n):
                    rates[offset + k] = math.nan
                return math.nan, math.nan, math.nan
            h1, h2, h3 = _rusanov(rho, u, p, rr, ur, pr, piston_speed * (1.0 - (i + 1.0) / n), kappa)
        else:
            # the open muzzle: the exit pressure is ambient for a subsonic outflow and the
            # critical pressure of the outflow's stagnation state once that is higher (choked),
            # max(p_a, 0.528 p0) for air: continuous in the state, so the integrator never meets
            # a switch; ambient air drawn in on inflow
            if u >= 0.0:
                mach2 = rho * u * u / (kappa * p)
                stagnation = p * (1.0 + 0.5 * (kappa - 1.0) * mach2) ** (kappa / (kappa - 1.0))
                critical = stagnation * (2.0 / (kappa + 1.0)) ** (kappa / (kappa - 1.0))
                rr, ur, pr = rho, u, max(ambient_pressure, critical)
            else:
                rr, ur, pr = ambient_density, u, ambient_pressure
            h1, h2, h3 = _rusanov(rho, u, p, rr, ur, pr, 0.0, kappa)
        rates[offset + 3 * i] = g1 - h1
        rates[offset + 3 * i + 1] = g2 - h2
        rates[offset + 3 * i + 2] = g3 - h3
        if i < n - 1:
            rho, u, p = rr, ur, pr
        g1, g2, g3 = h1, h2, h3
    rates[offset] += source_mass
    rates[offset + 2] += source_energy
    return pf, h1, h3


def freeze(offset: int, rates: np.ndarray) -> None:
    """Zero rates for the column once it is no longer solved (head at the muzzle)."""
    for i in range(3 * N_CELLS):
        rates[offset + i] = 0.0


# ---- the part: what the model asks of the medium ahead ------------------------------------------


def is_gas_dynamic(p: LaunchParameters) -> bool:
    """Whether the air ahead is solved as 1D compressible flow (its cells follow the states)."""
    return GAS_DYNAMICS and p.ahead_model == GAS_DYNAMIC


def ahead_length(p: LaunchParameters) -> float:
    """Initial length of the bore ahead of the robot's head [m]."""
    return max(p.tube_length - p.robot_length, 0.0)


def column_solved(p: LaunchParameters, to_muzzle: float) -> bool:
    """Whether the gas-dynamic column ahead is still solved with the head ``to_muzzle`` [m] from
    the muzzle: more than :data:`END_FRACTION` of its initial length."""
    return to_muzzle > END_FRACTION * ahead_length(p)


def departure_from_rest(y: np.ndarray, offset: int, p: LaunchParameters, to_muzzle: float) -> float:
    """How far the gas-dynamic column (cells from ``y[offset]``, the head ``to_muzzle`` [m] from the
    muzzle) is from rest at the ambient pressure [-]: the largest, over the cells, of
    |p / p_a - 1| / kappa and |u| / a_a (a_a the ambient speed of sound)."""
    width = to_muzzle / N_CELLS
    kappa = p.ahead_kappa
    sound = math.sqrt(kappa * p.ambient_pressure / p.medium_density)
    largest = 0.0
    for i in range(N_CELLS):
        mass, momentum, energy = y[offset + 3 * i], y[offset + 3 * i + 1], y[offset + 3 * i + 2]
        speed = momentum / mass
        pressure = (kappa - 1.0) * (energy - 0.5 * momentum * speed) / width
        largest = max(largest, abs(pressure / p.ambient_pressure - 1.0) / kappa, abs(speed) / sound)
    return largest


def face_pressure_on(
    y: np.ndarray, offset: int, p: LaunchParameters, to_muzzle: float, speed: float
) -> float:
    """Pressure ahead of the robot on its face [Pa]: the gas-dynamic column's while it is solved
    (cells from ``y[offset]``), else the hydrostatic pressure at the head (P_h in a horizontal
    tube), the head ``to_muzzle`` [m] from the muzzle, moving at ``speed`` [m/s]."""
    if GAS_DYNAMICS and p.ahead_model == GAS_DYNAMIC and column_solved(p, to_muzzle):
        return face_pressure(y, offset, to_muzzle, p.ahead_kappa, speed)
    return environment.static_pressure_along_tube(
        p.ambient_pressure, p.medium_density, p.gravity, p.sin_elevation, to_muzzle
    )


def column_rates(
    y: np.ndarray,
    offset: int,
    p: LaunchParameters,
    to_muzzle: float,
    speed: float,
    face: float,
    leak: float,
    leak_enthalpy: float,
    area: float,
    rates: np.ndarray,
) -> tuple[float, float]:
    """The gas-dynamic column's rates into ``rates[offset:]``; returns the mass and energy that
    leave the bore per unit face area [kg/(m^2 s), W/m^2] (0 for the other models ahead).

    ``face`` [Pa] is the face pressure (:func:`face_pressure_on`); the gas blown by, ``leak``
    [kg/s] and ``leak_enthalpy`` [W] over the drive ``area`` [m^2], enters the first cell. Once
    the column has left, the face works on, and the leak goes to, the outside.
    """
    if GAS_DYNAMICS and p.ahead_model == GAS_DYNAMIC:
        if column_solved(p, to_muzzle):
            _, mass_out, energy_out = rates_into(
                y,
                offset,
                to_muzzle,
                p.ahead_kappa,
                speed,
                p.ambient_pressure,
                p.medium_density,
                leak / area,
                leak_enthalpy / area,
                rates,
            )
            return mass_out, energy_out
        freeze(offset, rates)
        return leak / area, face * speed + leak_enthalpy / area
    return 0.0, 0.0


# Inlined into the model by the compiled solver: the column is pruned where it is off.
INLINED = ("is_gas_dynamic", "ahead_length", "column_solved", "face_pressure_on", "column_rates")
