"""The real gas's state from its internal energy: the tube's charge, gas or a homogeneous
equilibrium mixture (HEM) of vapour and liquid or, below the triple point, vapour and dry ice.

The tube's first law integrates its internal energy U (:mod:`pneulaunch.thermo`); the
temperature and the pressure follow from U, the charge's density and the air of the dead volume
beside it (an ideal gas of known heat capacity): :func:`fluid_from_energy`. The properties, and
the lever rule in the dome, are :mod:`pneulaunch.physics.realgas`'s, so that the cylinder's and
the tube's charge are one fluid.
"""

from __future__ import annotations

import math

import numpy as np

from pneulaunch.physics import realgas


def fluid_from_energy(
    target: float,
    density: float,
    heat_capacity_rest: float,
    mass: float,
    guess: float,
    grid: np.ndarray,
    props: np.ndarray,
    sat: np.ndarray,
) -> tuple[float, float]:
    """(T [K], P [Pa] of the charge) of the tube's charge, gas or a homogeneous-equilibrium
    mixture (HEM), from its internal energy with that of an ideal gas of heat capacity
    ``heat_capacity_rest`` [J/K] beside it (the dead volume's air): ``target`` [J] in all.

    :func:`gas_from_energy` first; where its (T, rho) lies inside the dome the state is wet, and
    T solves c_rest T + m u(T, rho) = target with u by the lever rule
    (:func:`pneulaunch.physics.realgas.internal_energy`, as in the cylinder: the latent heat is
    in u), by Newton guarded by bisection; the pressure is then the saturation (or, below the
    triple point, sublimation) pressure at T. Issue 23: throttled saturated CO2 vapour is wet at
    the tube's pressure (quality 0.91 at 1.2 MPa), the normal case of a CO2 launcher.
    """
    t, partial = gas_from_energy(target, density, heat_capacity_rest, mass, guess, grid, props)
    if math.isfinite(t) and not realgas.in_dome(t, density, grid, sat):
        # a root, not where a Newton step thrown across the metastable nodes came to rest
        u = realgas.internal_energy(t, density, grid, props, sat)[0]
        if abs(heat_capacity_rest * t + mass * u - target) <= 1e-9 * (abs(target) + heat_capacity_rest * t):
            return t, partial
        t = math.nan
    # wet: U(T) rises with T at fixed density (the lever rule's du/dT > 0; at the triple point it
    # jumps by the heat of fusion, a plateau of T), so the root is bracketed by the dome's
    # temperatures; the gas's T lies below it (condensing frees the latent heat), a start. A
    # dense charge (mostly liquid) may leave the gas's Newton without a root (NaN)
    lo, hi = grid[realgas.G_T0], grid[realgas.G_TC]
    wet = min(max(t, lo), hi) if math.isfinite(t) else 0.5 * (lo + hi)
    for _ in range(80):
        u, u_t, _ = realgas.internal_energy(wet, density, grid, props, sat)
        residual = heat_capacity_rest * wet + mass * u - target
        if residual > 0.0:
            hi = wet
        else:
            lo = wet
        step = residual / (heat_capacity_rest + mass * u_t)
        if abs(step) <= 1e-11 * wet:  # converged: before the bracket's test, which a last step
            # of 1e-15 K may fail only by rounding (and a bisection then undid the root)
            wet -= step
            break
        candidate = wet - step
        wet = candidate if lo < candidate < hi else 0.5 * (lo + hi)
        if hi - lo <= 1e-11 * wet:
            break
    return wet, realgas.pressure(wet, density, grid, props, sat)


def gas_from_energy(
    target: float,
    density: float,
    heat_capacity_rest: float,
    mass: float,
    guess: float,
    grid: np.ndarray,
    props: np.ndarray,
) -> tuple[float, float]:
    """(T [K], P [Pa]) of a single-phase gas of ``mass`` [kg] at
    ``density`` [kg/m^3] mixed with an ideal gas of heat capacity ``heat_capacity_rest`` [J/K]
    whose internal energy together is ``target`` [J]: the tube gas.

    The single-phase interpolant only (:func:`fluid_from_energy` takes the dome), the
    density's cell found once, then Newton in T from ``guess`` [K], exact once in the right cell
    (two to four steps).
    """
    dilute = density <= math.exp(grid[realgas.G_LR0])
    y = 0.0 if dilute else (math.log(density) - grid[realgas.G_LR0]) / grid[realgas.G_DLR]
    j = realgas.cell_index(y, int(grid[realgas.G_NR]) - 2)
    r = y - j
    t = guess
    i, s = 0, 0.0
    top = int(grid[realgas.G_NT]) - 2
    for _ in range(50):
        x = (t - grid[realgas.G_T0]) / grid[realgas.G_DT]
        i = realgas.cell_index(x, top)
        s = x - i
        u, u_t, _ = realgas.single_phase_energy(props, grid, density, i, j, s, r, dilute)
        step = (heat_capacity_rest * t + mass * u - target) / (heat_capacity_rest + mass * u_t)
        t -= step
        x = (t - grid[realgas.G_T0]) / grid[realgas.G_DT]
        landed = realgas.cell_index(x, top)
        if landed == i or abs(step) <= 1e-11 * t:  # linear in T within a cell: exact there
            i, s = landed, x - landed
            break
    return t, realgas.bilinear(props, realgas.Z, i, j, s, r) * density * grid[realgas.G_R] * t
