"""Real-gas properties from a CoolProp table: the fluid's state at (temperature, density).

The tables (:mod:`pneulaunch.gastables`) are uniform in temperature T and in ln(density); these
functions interpolate them bilinearly, and are compiled for the batch solver like the rest of
the physics. One interpolant of the internal energy u serves every phase, and the model takes
its derivatives from the same interpolant, so that the first law holds exactly (up to the
integration error) however coarse the table: the energy budgets close.

- **Single phase** (gas, compressed liquid, supercritical): P = Z rho R T with Z interpolated;
  the enthalpy that leaves is h = u + P / rho; the valve's choked flux and critical ratio are
  those of the node's own isentropic nozzle.
- **Two-phase** (T below the critical temperature and rho between the saturated vapour and
  liquid densities): P is the saturation pressure at T; the quality is
  x = (1/rho - 1/rho_l) / (1/rho_v - 1/rho_l) (lever rule); the cylinder draws saturated vapour
  from the top, so the enthalpy and the nozzle are the saturated vapour's.
- **Dilute** (below the table's lowest density, e.g. the first charge gas entering a tube
  full of air): u and Z at the lowest density, which is the ideal-gas limit (Z = 1 to 1e-6).

References: Span & Wagner, J. Phys. Chem. Ref. Data 25 (1996) 1509 (CO2); Lemmon et al.,
J. Phys. Chem. Ref. Data 29 (2000) 331 (air); Span et al. (2000) (nitrogen); Bell et al.,
Ind. Eng. Chem. Res. 53 (2014) 2498 (CoolProp).
"""

from __future__ import annotations

import math

import numpy as np

# grid fields (a float array)
G_T0, G_DT, G_NT, G_LR0, G_DLR, G_NR, G_TC, G_PC, G_RHOC, G_TTRIPLE, G_R = range(11)
N_GRID = 11
# tabulated properties
Z, U, FLUX, RSTAR, S, C1, C2, C3, C4 = range(9)
N_PROPS = 9
NOZZLE_PROPS = (FLUX, RSTAR, C1, C2, C3, C4)
# saturation table over the same temperatures
SAT_P, SAT_RHO_L, SAT_RHO_V, SAT_U_L, SAT_U_V, SAT_H_V, SAT_FLUX, SAT_RSTAR, SAT_H_L, SAT_S_L, SAT_S_V = (
    range(11)
)
SAT_C1, SAT_C2, SAT_C3, SAT_C4 = range(11, 15)
# the solid (dry ice) on the sublimation line, to the triple point (pneulaunch.gastables): the
# condensed side of a vapour-solid mixture below it
SAT_RHO_S, SAT_U_S = 15, 16
# the saturated liquid's nozzle (a liquid drawn through a dip tube flashes through the valve:
# the homogeneous equilibrium critical flux), as SAT_NOZZLE is the vapour's
SAT_L_FLUX, SAT_L_RSTAR, SAT_L_C1, SAT_L_C2, SAT_L_C3, SAT_L_C4 = range(17, 23)
N_SAT = 23
SAT_NOZZLE = (SAT_FLUX, SAT_RSTAR, SAT_C1, SAT_C2, SAT_C3, SAT_C4)
SAT_L_NOZZLE = (SAT_L_FLUX, SAT_L_RSTAR, SAT_L_C1, SAT_L_C2, SAT_L_C3, SAT_L_C4)
# The subsonic nozzle: at xi = (r - r*) / (1 - r*) of these, the real isentropic flux over the
# ideal gas's shape (physics.valve.real_gas_mass_flow), C1-C4 (1 at xi = 0, choking).
SUBSONIC_POINTS = (0.25, 0.5, 0.75, 0.95)  # beyond 0.95, C4 (the ideal law turns linear at r = 0.999)
# phases
GAS = 0
LIQUID = 1
TWO_PHASE = 2
SUPERCRITICAL = 3
PHASE_NAMES = ("gas", "liquid", "two_phase", "supercritical")


def highest_temperature(grid: np.ndarray) -> float:
    """The table's highest temperature [K]."""
    return grid[G_T0] + (grid[G_NT] - 1.0) * grid[G_DT]


def highest_density(grid: np.ndarray) -> float:
    """The table's highest density [kg/m^3]."""
    return math.exp(grid[G_LR0] + (grid[G_NR] - 1.0) * grid[G_DLR])


def cell_index(x: float, top: int) -> int:
    """The cell of the fractional node index x, clamped to 0..top; 0 for NaN (a trial state of
    the integrator that is not a state: its values come out NaN, and the step is rejected)."""
    if not x >= 0.0:
        return 0
    return min(math.floor(x), top)


def _cell(temperature: float, density: float, grid: np.ndarray) -> tuple[int, int, float, float, bool]:
    """(i, j, s, r, dilute): the cell of (T, rho) and the fractions in it; below the lowest
    density the lowest density's row (dilute: no dependence on density)."""
    x = (temperature - grid[G_T0]) / grid[G_DT]
    i = cell_index(x, int(grid[G_NT]) - 2)
    dilute = density <= math.exp(grid[G_LR0])
    y = 0.0 if dilute else (math.log(density) - grid[G_LR0]) / grid[G_DLR]
    j = cell_index(y, int(grid[G_NR]) - 2)
    return i, j, x - i, y - j, dilute


def bilinear(props: np.ndarray, k: int, i: int, j: int, s: float, r: float) -> float:
    """Property ``k`` of the table bilinearly in cell (i, j) at fractions (s, r) in T and ln(rho)."""
    return (1.0 - s) * ((1.0 - r) * props[k, i, j] + r * props[k, i, j + 1]) + s * (
        (1.0 - r) * props[k, i + 1, j] + r * props[k, i + 1, j + 1]
    )


def _sat_cell(temperature: float, grid: np.ndarray) -> tuple[int, float]:
    x = (temperature - grid[G_T0]) / grid[G_DT]
    i = cell_index(x, int(grid[G_NT]) - 2)
    return i, x - i


def _tangents(sat: np.ndarray, k: int, i: int, n: int) -> tuple[float, float]:
    """Catmull-Rom node slopes (per node step) at nodes i and i + 1 of saturation row k."""
    lo = sat[k, i - 1] if i > 0 else 2.0 * sat[k, i] - sat[k, i + 1]
    hi = sat[k, i + 2] if i + 2 < n else 2.0 * sat[k, i + 1] - sat[k, i]
    return 0.5 * (sat[k, i + 1] - lo), 0.5 * (hi - sat[k, i])


def _linear(sat: np.ndarray, k: int, i: int, s: float) -> float:
    """Saturation property k at the fraction s of cell i: a cubic Hermite (Catmull-Rom) spline
    in T, so that a two-phase state's rates have no jumps at the nodes (C1)."""
    m0, m1 = _tangents(sat, k, i, sat.shape[1])
    s2, s3 = s * s, s * s * s
    return (
        (2.0 * s3 - 3.0 * s2 + 1.0) * sat[k, i]
        + (s3 - 2.0 * s2 + s) * m0
        + (-2.0 * s3 + 3.0 * s2) * sat[k, i + 1]
        + (s3 - s2) * m1
    )


def _slope(sat: np.ndarray, k: int, i: int, s: float, dt: float) -> float:
    """d/dT [per K] of :func:`_linear`."""
    m0, m1 = _tangents(sat, k, i, sat.shape[1])
    s2 = s * s
    return (
        (6.0 * s2 - 6.0 * s) * sat[k, i]
        + (3.0 * s2 - 4.0 * s + 1.0) * m0
        + (-6.0 * s2 + 6.0 * s) * sat[k, i + 1]
        + (3.0 * s2 - 2.0 * s) * m1
    ) / dt


def saturation(temperature: float, grid: np.ndarray, sat: np.ndarray) -> tuple[float, float, float]:
    """(saturation pressure [Pa], saturated liquid and vapour densities [kg/m^3]) at T [K]
    (a cubic spline in T); at and above the critical temperature all three are critical; below
    the triple point, the sublimation pressure and the vapour's density on it."""
    i, s = _sat_cell(temperature, grid)
    return _linear(sat, SAT_P, i, s), _linear(sat, SAT_RHO_L, i, s), _linear(sat, SAT_RHO_V, i, s)


def below_triple(temperature: float, grid: np.ndarray) -> bool:
    """Whether T [K] lies below the triple point of a table that reaches below it (CO2's), where
    the condensed phase is the solid."""
    return grid[G_T0] < grid[G_TTRIPLE] and temperature < grid[G_TTRIPLE]


def _condensed_rows(temperature: float, grid: np.ndarray) -> tuple[int, int]:
    """The saturation rows (density, internal energy) of the condensed phase at T [K]: the
    saturated liquid, or below the triple point dry ice."""
    if below_triple(temperature, grid):
        return SAT_RHO_S, SAT_U_S
    return SAT_RHO_L, SAT_U_L


def in_dome(temperature: float, density: float, grid: np.ndarray, sat: np.ndarray) -> bool:
    """Whether (T [K], rho [kg/m^3]) is a two-phase equilibrium state: vapour and liquid, or below
    the triple point vapour and dry ice."""
    if temperature >= grid[G_TC]:
        return False
    i, s = _sat_cell(temperature, grid)
    rho_c = _linear(sat, _condensed_rows(temperature, grid)[0], i, s)
    return _linear(sat, SAT_RHO_V, i, s) < density < rho_c


def _saturated_draw(
    temperature: float, grid: np.ndarray, sat: np.ndarray, liquid: bool
) -> tuple[float, float, float, float, float, float, float]:
    """(h [J/kg], G*/P [s/m], r*, C1-C4) of what a two-phase vessel gives at T (a cubic spline in
    T): the saturated vapour from the top, or with ``liquid`` (a dip tube, an inverted bottle)
    the saturated liquid, whose nozzle is the homogeneous-equilibrium flashing flow."""
    i, s = _sat_cell(temperature, grid)
    h_row, rows = (SAT_H_L, SAT_L_NOZZLE) if liquid else (SAT_H_V, SAT_NOZZLE)
    return (
        _linear(sat, h_row, i, s),
        _linear(sat, rows[0], i, s),
        _linear(sat, rows[1], i, s),
        _linear(sat, rows[2], i, s),
        _linear(sat, rows[3], i, s),
        _linear(sat, rows[4], i, s),
        _linear(sat, rows[5], i, s),
    )


def _lever_energy(
    temperature: float, density: float, grid: np.ndarray, sat: np.ndarray
) -> tuple[float, float, float]:
    """u, du/dT and du/drho of a two-phase state by the lever rule on the saturation table:
    u = u_l + x (u_v - u_l), x = (v - v_l) / (v_v - v_l), v = 1 / rho; the condensed side l is
    the liquid, or below the triple point dry ice (where u jumps by the heat of fusion)."""
    i, s = _sat_cell(temperature, grid)
    dt = grid[G_DT]
    rho_row, u_row = _condensed_rows(temperature, grid)
    rho_l, rho_v = _linear(sat, rho_row, i, s), _linear(sat, SAT_RHO_V, i, s)
    u_l, u_v = _linear(sat, u_row, i, s), _linear(sat, SAT_U_V, i, s)
    d_rho_l, d_rho_v = _slope(sat, rho_row, i, s, dt), _slope(sat, SAT_RHO_V, i, s, dt)
    d_u_l, d_u_v = _slope(sat, u_row, i, s, dt), _slope(sat, SAT_U_V, i, s, dt)
    v, v_l, v_v = 1.0 / density, 1.0 / rho_l, 1.0 / rho_v
    d_v_l, d_v_v = -d_rho_l * v_l * v_l, -d_rho_v * v_v * v_v
    span = v_v - v_l
    x = (v - v_l) / span
    d_x = (-d_v_l * span - (v - v_l) * (d_v_v - d_v_l)) / (span * span)
    latent = u_v - u_l
    u = u_l + x * latent
    u_t = d_u_l + d_x * latent + x * (d_u_v - d_u_l)
    u_rho = -latent * v * v / span
    return u, u_t, u_rho


def internal_energy(
    temperature: float, density: float, grid: np.ndarray, props: np.ndarray, sat: np.ndarray
) -> tuple[float, float, float]:
    """(u [J/kg], du/dT at constant density [J/(kg K)], du/drho at constant T [J m^3/kg^2]).

    Single phase, the bilinear interpolant and its own derivatives (so that integrating
    m du = ... reproduces the interpolated u exactly); two-phase, the lever rule (vapour and
    liquid, or below the triple point vapour and dry ice).
    """
    if in_dome(temperature, density, grid, sat):
        return _lever_energy(temperature, density, grid, sat)
    i, j, s, r, dilute = _cell(temperature, density, grid)
    return single_phase_energy(props, grid, density, i, j, s, r, dilute)


def single_phase_energy(
    props: np.ndarray, grid: np.ndarray, density: float, i: int, j: int, s: float, r: float, dilute: bool
) -> tuple[float, float, float]:
    """u, du/dT and du/drho of the bilinear interpolant in cell (i, j) at fractions (s, r)."""
    u00, u01 = props[U, i, j], props[U, i, j + 1]
    u10, u11 = props[U, i + 1, j], props[U, i + 1, j + 1]
    u = (1.0 - s) * ((1.0 - r) * u00 + r * u01) + s * ((1.0 - r) * u10 + r * u11)
    u_t = ((1.0 - r) * (u10 - u00) + r * (u11 - u01)) / grid[G_DT]
    u_rho = 0.0
    if not dilute:
        u_rho = ((1.0 - s) * (u01 - u00) + s * (u11 - u10)) / (grid[G_DLR] * density)
    return u, u_t, u_rho


def phase(
    temperature: float, density: float, grid: np.ndarray, props: np.ndarray, sat: np.ndarray
) -> tuple[int, float]:
    """(phase code of :data:`PHASE_NAMES`, vapour quality [-]) at (T [K], rho [kg/m^3]): above
    the critical temperature a supercritical fluid above the critical pressure, else a gas; below
    it a gas, a liquid or both. The quality is 1 for a gas, 0 for a liquid, NaN supercritical.

    Examples
    --------
    >>> from pneulaunch.gastables import table
    >>> g = table("carbon_dioxide")
    >>> code, quality = phase(293.15, 0.012 / 17e-6, *g)  # a 12 g cartridge
    >>> PHASE_NAMES[code], round(float(quality), 3)
    ('two_phase', 0.032)
    """
    if temperature >= grid[G_TC]:
        if pressure(temperature, density, grid, props, sat) > grid[G_PC]:
            return SUPERCRITICAL, math.nan
        return GAS, 1.0
    i, s = _sat_cell(temperature, grid)  # below the triple point the condensed phase is dry ice
    rho_l = _linear(sat, _condensed_rows(temperature, grid)[0], i, s)
    rho_v = _linear(sat, SAT_RHO_V, i, s)
    if density >= rho_l:
        return LIQUID, 0.0
    if density <= rho_v:
        return GAS, 1.0
    return TWO_PHASE, (1.0 / density - 1.0 / rho_l) / (1.0 / rho_v - 1.0 / rho_l)


def fluid_state(
    temperature: float,
    density: float,
    grid: np.ndarray,
    props: np.ndarray,
    sat: np.ndarray,
    liquid_draw: bool = False,
) -> tuple[float, float, float, float, float, float, float, float, float, float, float]:
    """The equilibrium fluid at (T [K], rho [kg/m^3]) as a vessel drawn from the top sees it, or
    with ``liquid_draw`` from the bottom (``cylinder.draw = "liquid"``).

    Returns (P [Pa], h of the fluid that leaves [J/kg], choked flux per stagnation pressure
    G*/P0 [s/m], critical pressure ratio r* [-], u [J/kg], du/dT [J/(kg K)], du/drho
    [J m^3/kg^2], and the subsonic nozzle's corrections C1-C4 [-]); two-phase, the saturated
    vapour leaves (module docstring), or the saturated liquid, flashing through the valve.

    Examples
    --------
    CO2 at 20 degC and 5 MPa (140.6 kg/m^3 in CoolProp) is a real gas 46 % denser than ideal:

    >>> from pneulaunch.gastables import table
    >>> g = table("carbon_dioxide")
    >>> round(float(fluid_state(293.15, 140.648, g.grid, g.props, g.sat)[0]) / 1e6, 3)
    5.0
    """
    if in_dome(temperature, density, grid, sat):
        u, u_t, u_rho = _lever_energy(temperature, density, grid, sat)
        h, flux, ratio, c1, c2, c3, c4 = _saturated_draw(temperature, grid, sat, liquid_draw)
        return saturation(temperature, grid, sat)[0], h, flux, ratio, u, u_t, u_rho, c1, c2, c3, c4
    i, j, s, r, dilute = _cell(temperature, density, grid)
    u, u_t, u_rho = single_phase_energy(props, grid, density, i, j, s, r, dilute)
    pressure = bilinear(props, Z, i, j, s, r) * density * grid[G_R] * temperature
    return (
        pressure,
        u + pressure / density,
        bilinear(props, FLUX, i, j, s, r),
        bilinear(props, RSTAR, i, j, s, r),
        u,
        u_t,
        u_rho,
        bilinear(props, C1, i, j, s, r),
        bilinear(props, C2, i, j, s, r),
        bilinear(props, C3, i, j, s, r),
        bilinear(props, C4, i, j, s, r),
    )


def pressure(
    temperature: float, density: float, grid: np.ndarray, props: np.ndarray, sat: np.ndarray
) -> float:
    """P [Pa] at (T [K], rho [kg/m^3]) (:func:`fluid_state`)."""
    if in_dome(temperature, density, grid, sat):
        return saturation(temperature, grid, sat)[0]
    i, j, s, r, _ = _cell(temperature, density, grid)
    return bilinear(props, Z, i, j, s, r) * density * grid[G_R] * temperature


def densest_pressure(temperature: float, grid: np.ndarray, props: np.ndarray, sat: np.ndarray) -> float:
    """P [Pa] of the table's densest state at T [K]: the highest pressure the table holds there
    (:func:`density_from_pressure` is NaN above it)."""
    return pressure(temperature, highest_density(grid), grid, props, sat)


def illinois_step(lo: float, hi: float, f_lo: float, f_hi: float, k: int) -> float:
    """Step ``k`` of a bracketed root search on [lo, hi] with f(lo) < 0 <= f(hi): the regula
    falsi point, kept 1e-3 of the bracket off its ends; every third step, and where f is not
    finite or not rising across the bracket, the bisection (so that a flat stretch, such as the
    pressure across the dome, halves the bracket at least every third step).

    Written here rather than scipy's brentq because it is compiled into the batch kernel with
    the searches below, each of which keeps its own invariant and stopping rule. The callers
    halve the kept end's value at each repeat (the Illinois rule; Dowell & Jarratt, BIT 11
    (1971) 168), which makes the convergence superlinear from both sides.
    """
    width = hi - lo
    point = hi - f_hi * width / (f_hi - f_lo) if f_hi > f_lo else math.nan
    if k % 3 == 2 or not lo <= point <= hi:  # NaN compares False: the bisection
        return 0.5 * (lo + hi)
    return min(max(point, lo + 1e-3 * width), hi - 1e-3 * width)


def illinois_narrow(
    lo: float, hi: float, f_lo: float, f_hi: float, kept: int, mid: float, miss: float
) -> tuple[float, float, float, float, int]:
    """The bracket (lo, hi, f_lo, f_hi, kept) after f(mid) = ``miss`` (:func:`illinois_step`):
    mid replaces the end on its side; the other end, kept twice in a row, has its value halved
    (``kept``: -1 lo was kept last, 1 hi, 0 neither yet)."""
    if miss < 0.0:
        return mid, hi, miss, 0.5 * f_hi if kept == 1 else f_hi, 1
    return lo, mid, 0.5 * f_lo if kept == -1 else f_lo, miss, -1


def density_from_pressure(
    target: float, temperature: float, grid: np.ndarray, props: np.ndarray, sat: np.ndarray
) -> float:
    """The density [kg/m^3] at which the fluid at T [K] has the pressure ``target`` [Pa]: the
    lowest with P >= target, so the vapour side across the dome, where P is flat (P rises with
    density at constant T). A bracketed search in ln rho on ln P (nearly linear in the gas;
    :func:`illinois_step`) to 1e-13 in ln rho. NaN above the table's densest state."""
    lo = grid[G_LR0] - 30.0  # far into the dilute gas
    hi = grid[G_LR0] + (grid[G_NR] - 1.0) * grid[G_DLR]
    top = densest_pressure(temperature, grid, props, sat)
    if top < target:
        return math.nan
    log_target = math.log(target)
    f_lo = math.log(max(pressure(temperature, math.exp(lo), grid, props, sat), 1e-300)) - log_target
    f_hi = math.log(top) - log_target
    kept = 0  # which end the last step kept: -1 lo, 1 hi (Illinois)
    for k in range(200):
        if hi - lo < 1e-13:
            break
        mid = illinois_step(lo, hi, f_lo, f_hi, k)
        miss = math.log(max(pressure(temperature, math.exp(mid), grid, props, sat), 1e-300)) - log_target
        lo, hi, f_lo, f_hi, kept = illinois_narrow(lo, hi, f_lo, f_hi, kept, mid, miss)
    return math.exp(hi)


def entropy(
    temperature: float, density: float, grid: np.ndarray, props: np.ndarray, sat: np.ndarray
) -> float:
    """Specific entropy s [J/(kg K)] at (T [K], rho [kg/m^3]); two-phase by the lever rule."""
    if in_dome(temperature, density, grid, sat):
        i, f = _sat_cell(temperature, grid)
        rho_l, rho_v = _linear(sat, SAT_RHO_L, i, f), _linear(sat, SAT_RHO_V, i, f)
        x = (1.0 / density - 1.0 / rho_l) / (1.0 / rho_v - 1.0 / rho_l)
        return _linear(sat, SAT_S_L, i, f) + x * (_linear(sat, SAT_S_V, i, f) - _linear(sat, SAT_S_L, i, f))
    i, j, s, r, _ = _cell(temperature, density, grid)
    return bilinear(props, S, i, j, s, r)


def _isentrope_at(
    target_pressure: float, s0: float, grid: np.ndarray, props: np.ndarray, sat: np.ndarray
) -> tuple[float, float]:
    """(T [K], rho [kg/m^3]) on the isentrope s0 at ``target_pressure`` [Pa], a bracketed search
    in T (s rises with T at constant P; :func:`illinois_step`) to 1e-9 K; NaN where it lies
    below the lowest fluid temperature (the table's lowest, or the triple point where the table
    reaches below it)."""
    lo, hi = max(grid[G_T0], grid[G_TTRIPLE]), highest_temperature(grid)
    f_lo = entropy(lo, density_from_pressure(target_pressure, lo, grid, props, sat), grid, props, sat) - s0
    if f_lo > 0.0:
        return math.nan, math.nan
    f_hi = entropy(hi, density_from_pressure(target_pressure, hi, grid, props, sat), grid, props, sat) - s0
    if not f_hi >= 0.0:  # s0 beyond the table's hottest state at this pressure: the bisection's end
        f_hi = 0.0
    kept = 0  # bracketed on s - s0 (:func:`illinois_step`, as density_from_pressure)
    for k in range(100):
        mid = illinois_step(lo, hi, f_lo, f_hi, k)
        rho = density_from_pressure(target_pressure, mid, grid, props, sat)
        miss = entropy(mid, rho, grid, props, sat) - s0
        lo, hi, f_lo, f_hi, kept = illinois_narrow(lo, hi, f_lo, f_hi, kept, mid, miss)
        if hi - lo < 1e-9:
            break
    t = 0.5 * (lo + hi)
    if t < grid[G_TC]:  # a wet end state: on the saturation line, by the lever rule in s
        p_sat, rho_l, rho_v = saturation(t, grid, sat)
        i, f = _sat_cell(t, grid)
        s_l, s_v = _linear(sat, SAT_S_L, i, f), _linear(sat, SAT_S_V, i, f)
        if abs(p_sat - target_pressure) <= 1e-6 * target_pressure and s_l < s0 < s_v:
            x = (s0 - s_l) / (s_v - s_l)
            return t, 1.0 / (1.0 / rho_l + x * (1.0 / rho_v - 1.0 / rho_l))
    return t, density_from_pressure(target_pressure, t, grid, props, sat)


def stored_energy(
    mass: float,
    temperature: float,
    volume: float,
    ambient_pressure: float,
    grid: np.ndarray,
    props: np.ndarray,
    sat: np.ndarray,
) -> float:
    """The work [J] a real-gas charge does expanding isentropically to the ambient pressure,
    net of pushing the ambient back: m (u0 - u1) - P_a (V1 - V0).

    The real-gas counterpart of :func:`pneulaunch.physics.cylinder.stored_energy` (the charge
    ``mass`` [kg] at ``temperature`` [K] in ``volume`` [m^3], any phase; ``ambient_pressure``
    [Pa]). Where the isentrope reaches the table's lowest temperature before the ambient
    pressure (CO2: the triple point, below which it would form dry ice), the expansion is
    taken to there: the most the modelled launcher can deliver (the model stops there too).
    """
    rho0 = mass / volume
    s0 = entropy(temperature, rho0, grid, props, sat)
    u0 = internal_energy(temperature, rho0, grid, props, sat)[0]
    t1, rho1 = _isentrope_at(ambient_pressure, s0, grid, props, sat)
    if not math.isfinite(t1):  # stop at the lowest fluid temperature: the density with entropy s0 there
        t1 = max(grid[G_T0], grid[G_TTRIPLE])
        lo, hi = grid[G_LR0] - 30.0, grid[G_LR0] + (grid[G_NR] - 1.0) * grid[G_DLR]
        for _ in range(200):  # s falls with density at constant T
            mid = 0.5 * (lo + hi)
            if entropy(t1, math.exp(mid), grid, props, sat) > s0:
                lo = mid
            else:
                hi = mid
            if hi - lo < 1e-12:
                break
        rho1 = math.exp(0.5 * (lo + hi))
    u1 = internal_energy(t1, rho1, grid, props, sat)[0]
    return mass * (u0 - u1) - ambient_pressure * (mass / rho1 - volume)
