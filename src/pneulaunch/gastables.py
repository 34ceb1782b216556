"""Real-gas property tables made with CoolProp, once per gas, for the real-gas model.

CoolProp's reference equations of state (Span-Wagner for CO2, Lemmon et al. for air, Span et
al. for nitrogen, Ortiz-Vega for helium) cost microseconds a call: far too much inside an ODE
right-hand side that a batch of ten thousand designs evaluates millions of times. So each gas
is tabulated once on a grid uniform in temperature and in the logarithm of density, and the
compiled model interpolates (:mod:`pneulaunch.physics.realgas`). The table holds, at every node:

- Z = P / (rho R T), the compressibility (smooth and near 1 where the gas is dilute);
- u, the specific internal energy [J/kg], shifted so that the dilute gas at 293.15 K has the
  ideal model's c_v T (energies of the two models are then comparable), and the specific
  entropy s [J/(kg K)] (for the energy stored in a charge);
- the choked (critical) mass flux per unit stagnation pressure G*/P0 [s/m] of an isentropic
  nozzle fed from that node, and its critical pressure ratio r* = P*/P0, found by maximising
  rho sqrt(2 (h0 - h)) along the isentrope (CoolProp's P-s flash, homogeneous equilibrium
  where the expansion enters the two-phase dome); and the subsonic flux at four pressure
  ratios between r* and 1, over the ideal gas's shape (C1-C4, 1 where the gas is ideal).

Inside the dome the nodes hold the equation of state's metastable continuation (only the nodes
next to the saturation lines are ever read, by single-phase states near them); a saturation
table over the same temperatures gives what two-phase states need: the saturation pressure,
the saturated densities and internal energies (the lever rule), and the saturated vapour's
enthalpy and nozzle (the vapour an upright cylinder draws from the top). The nozzle is computed
on every seventh node in each direction and interpolated to the rest (it is smooth, and the
P-s flash costs 15-100 us).

Tables are cached on disk (``$PNEULAUNCH_CACHE_DIR`` or the user cache folder, ``tables/``),
keyed by the gas, CoolProp's version and :data:`TABLE_VERSION`; building one takes a few seconds.
"""

from __future__ import annotations

import math
import os
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

from pneulaunch.physics import gas, sublimation

if TYPE_CHECKING:
    import numpy as np

# numpy, the real-gas physics and CoolProp are imported where they are used: `import pneulaunch`
# (the config loads this module to check a charge) stays free of them for the ideal gas.

TABLE_VERSION = 9
COOLPROP_NAMES = {"air": "Air", "nitrogen": "Nitrogen", "helium": "Helium", "carbon_dioxide": "CarbonDioxide"}
# Lowest tabulated temperature [K]: the triple point (CO2: below it dry ice forms), or, for
# the cryogens, well below anything a launcher reaches.
LOWEST_TEMPERATURE = {"air": 60.0, "nitrogen": 63.2, "helium": 20.0, "carbon_dioxide": 216.592}
# CO2 vapour also exists below its triple point, at pressures under the sublimation line: the
# table goes this many temperature steps below it (to about 163 K), where the saturation table
# holds the sublimation pressure and the vapour's density on it (Span & Wagner 1996, eq. 3.12:
# ln(p_sub / p_t) = T_t / T sum a_i (1 - T / T_t)^t_i).
STEPS_BELOW_TRIPLE = {"carbon_dioxide": 40}
HIGHEST_TEMPERATURE = 800.0  # [K]
LOWEST_DENSITY = 1e-2  # [kg/m^3]; below it the gas is dilute (Z = 1 to 1e-5)
HIGHEST_PRESSURE = 100e6  # [Pa]: the densest node is the liquid 5 % above saturation at the lowest T,
# or a fluid above its critical temperature there at this pressure
N_TEMPERATURES = 481
N_DENSITIES = 361
NOZZLE_STRIDE = 7
REFERENCE_TEMPERATURE = 293.15  # [K], where u is aligned with the ideal model's c_v T


class GasTable(NamedTuple):
    """The arrays of one gas's table, as the model takes them (see :mod:`physics.realgas`)."""

    grid: np.ndarray  # realgas.GRID_FIELDS
    props: np.ndarray  # (realgas.N_PROPS, n_T, n_rho)
    sat: np.ndarray  # (realgas.N_SAT, n_T)


def _cache_folder() -> Path:
    root = os.environ.get("PNEULAUNCH_CACHE_DIR")
    if root:
        return Path(root) / "tables"
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "pneulaunch" / "tables"


def _nozzle(state, h0: float, s0: float, p0: float, species: gas.Gas) -> tuple[float, ...]:
    """(G*/P0 [s/m], r*, C1-C4) of the isentropic nozzle from the stagnation state (h0, s0, p0):
    the largest flux rho sqrt(2 (h0 - h)) along the isentrope and where it is, then the flux at
    the subsonic points over the ideal gas's shape (:data:`realgas.SUBSONIC_POINTS`)."""

    import CoolProp
    from scipy.optimize import minimize_scalar

    from pneulaunch.physics import realgas, valve

    def flux(r: float) -> float:
        try:
            state.update(CoolProp.PSmass_INPUTS, r * p0, s0)
            return state.rhomass() * math.sqrt(2.0 * max(h0 - state.hmass(), 0.0))
        except ValueError:  # the isentrope left the fluid (dry ice): no flow through there
            return 0.0

    found = minimize_scalar(
        lambda r: -flux(r), bounds=(0.05, 0.999), method="bounded", options={"xatol": 1e-5}
    )
    if not (math.isfinite(found.fun) and found.fun < 0.0) or found.x > 0.998:
        return (math.nan,) * 6
    choked, ratio = -found.fun, float(found.x)
    beta, c_star = species.critical_pressure_ratio, valve.choked_flow_function(species.kappa, species.R)
    # the ideal gas's shape: its flux at unit area, coefficient, pressure and choked flux, with
    # no correction (C1-C4 = 1)
    unit, uncorrected = (1.0, 1.0, 1.0, 1.0), (1.0, 1.0, 1.0, 1.0)
    corrections = []
    for xi in realgas.SUBSONIC_POINTS:
        r = ratio + xi * (1.0 - ratio)
        ideal = valve.real_gas_mass_flow(
            *unit, ratio, *uncorrected, r, species.kappa, species.R, beta, c_star
        )
        corrections.append(flux(r) / choked / ideal)
    return (choked / p0, ratio, *corrections)


def build(name: str) -> GasTable:
    """Build the table of gas ``name`` (a key of :data:`pneulaunch.physics.gas.GASES`) with CoolProp.

    The steps share one CoolProp state, updated in turn: the axes, the saturation table, the
    single-phase nodes, the nozzle."""
    import CoolProp
    import numpy as np

    species = gas.get_gas(name)
    state = CoolProp.AbstractState("HEOS", COOLPROP_NAMES[name])
    axes = _axes(name, state, species)
    sat = _saturation_table(name, state, species, axes)
    props, stagnation = _single_phase_nodes(state, species, axes, sat)
    _nozzle_nodes(props, state, species, axes, stagnation)
    return GasTable(_grid(axes, species), np.ascontiguousarray(props), np.ascontiguousarray(sat))


class _Axes(NamedTuple):
    """The table's axes and the gas's fixed points."""

    temperatures: np.ndarray  # [K], uniform; the triple point is a node, the first of the dome
    log_rho: np.ndarray  # ln of the density [kg/m^3], uniform
    t_triple_point: float  # [K]: LOWEST_TEMPERATURE, below which the saturation is the sublimation
    t_c: float  # critical temperature [K]
    p_c: float  # critical pressure [Pa]
    rho_c: float  # critical density [kg/m^3]
    t_triple: float  # CoolProp's triple-point temperature [K]
    offset: float  # [J/kg] added to CoolProp's u and h: the dilute gas at 293.15 K has c_v T


def _axes(name: str, state, species: gas.Gas) -> _Axes:
    """The temperatures (:data:`STEPS_BELOW_TRIPLE` steps below the lowest temperature, up to
    :data:`HIGHEST_TEMPERATURE`) and the densities (from :data:`LOWEST_DENSITY` to the
    compressed liquid 5 % above saturation at the lowest temperature, or the fluid at
    :data:`HIGHEST_PRESSURE` there) of the table, the critical and triple points, and the
    energy offset."""
    import CoolProp
    import numpy as np

    t_lo, t_hi = LOWEST_TEMPERATURE[name], HIGHEST_TEMPERATURE
    if t_lo < state.T_critical():  # the compressed liquid a little above saturation
        state.update(CoolProp.QT_INPUTS, 0.0, t_lo)
        rho_hi = 1.05 * state.rhomass()
    else:
        state.update(CoolProp.PT_INPUTS, HIGHEST_PRESSURE, t_lo)
        rho_hi = state.rhomass()
    below = STEPS_BELOW_TRIPLE.get(name, 0)  # the triple point is a node, the first of the dome
    step = (t_hi - t_lo) / (N_TEMPERATURES - 1 - below)
    temperatures = t_lo + step * np.arange(-below, N_TEMPERATURES - below)
    log_rho = np.linspace(math.log(LOWEST_DENSITY), math.log(rho_hi), N_DENSITIES)
    t_c, p_c, rho_c = state.T_critical(), state.p_critical(), state.rhomass_critical()
    t_triple = state.Ttriple()
    state.update(CoolProp.DmassT_INPUTS, LOWEST_DENSITY, REFERENCE_TEMPERATURE)
    offset = species.cv * REFERENCE_TEMPERATURE - state.umass()
    return _Axes(temperatures, log_rho, t_lo, t_c, p_c, rho_c, t_triple, offset)


def _saturation_table(name: str, state, species: gas.Gas, axes: _Axes) -> np.ndarray:
    """The saturation table over the temperatures: the sublimation line below the triple
    point, the saturated liquid and vapour (with the vapour's nozzle) up to the critical
    point, the critical point above it; then the gaps filled (:func:`_fill_saturation_gaps`)."""
    import CoolProp
    import numpy as np

    from pneulaunch.physics import realgas

    offset = axes.offset
    sat = np.full((realgas.N_SAT, N_TEMPERATURES), np.nan)
    for i, t in enumerate(axes.temperatures):
        if t < axes.t_triple_point + 1e-9 and name in sublimation.SOLID_DENSITY:
            # the sublimation line, to the triple point: its vapour and dry ice
            sublimation.solid_side(sat, i, name, state, t, axes.t_triple_point, offset)
        if t < axes.t_triple_point - 1e-9:  # no liquid
            sat[realgas.SAT_RHO_L, i] = sat[realgas.SAT_RHO_V, i]
            continue
        if t >= axes.t_c:
            sat[realgas.SAT_RHO_L, i] = sat[realgas.SAT_RHO_V, i] = axes.rho_c
            sat[realgas.SAT_P, i] = axes.p_c
            continue
        state.update(CoolProp.QT_INPUTS, 0.0, t)
        sat[realgas.SAT_RHO_L, i] = state.rhomass()
        sat[realgas.SAT_U_L, i] = state.umass() + offset
        sat[realgas.SAT_H_L, i] = state.hmass() + offset
        sat[realgas.SAT_S_L, i] = state.smass()
        liquid = (state.hmass(), state.smass(), state.p())
        sat[list(realgas.SAT_L_NOZZLE), i] = _nozzle(state, *liquid, species)
        state.update(CoolProp.QT_INPUTS, 0.0, t)
        state.update(CoolProp.QT_INPUTS, 1.0, t)
        sat[realgas.SAT_P, i] = state.p()
        sat[realgas.SAT_RHO_V, i] = state.rhomass()
        sat[realgas.SAT_U_V, i] = state.umass() + offset
        sat[realgas.SAT_H_V, i] = state.hmass() + offset
        sat[realgas.SAT_S_V, i] = state.smass()
        sat[list(realgas.SAT_NOZZLE), i] = _nozzle(state, state.hmass(), state.smass(), state.p(), species)
    _fill_saturation_gaps(sat, axes)
    return sat


def _fill_saturation_gaps(sat: np.ndarray, axes: _Axes) -> None:
    """Fill what the saturation table lacks: the vapour's nozzle next to the triple point, the
    liquid side below it, and the saturated side of the cell that holds the critical point."""
    import numpy as np

    from pneulaunch.physics import realgas

    temperatures, t_triple_point, t_c = axes.temperatures, axes.t_triple_point, axes.t_c
    # next to the triple point the vapour's isentrope meets dry ice at once: its nozzle is that
    # of the nearest saturated vapour whose expansion stays fluid
    subcritical = np.flatnonzero((temperatures >= t_triple_point - 1e-9) & (temperatures < t_c))
    for k in (*realgas.SAT_NOZZLE, *realgas.SAT_L_NOZZLE):
        row = sat[k, subcritical][None, :]  # one row, along temperature
        _fill_along_density(row)
        sat[k, subcritical] = row[0]
    saturated = (realgas.SAT_U_L, realgas.SAT_U_V, realgas.SAT_H_L, realgas.SAT_H_V, realgas.SAT_S_L)
    saturated += (realgas.SAT_S_V, *realgas.SAT_NOZZLE, *realgas.SAT_L_NOZZLE)
    sub = np.flatnonzero(temperatures < t_triple_point - 1e-9)
    if sub.size:  # below the triple point: the triple point's liquid side (and the vapour's
        # nozzle), so that a lookup in the cell below it stays finite (a cylinder there is past
        # its dry-ice limit, where runs end)
        liquid = (realgas.SAT_RHO_L, realgas.SAT_U_L, realgas.SAT_H_L, realgas.SAT_S_L)
        for k in (*liquid, *realgas.SAT_NOZZLE, *realgas.SAT_L_NOZZLE):
            sat[k, sub] = sat[k, sub[-1] + 1]
        top = sub[-1] + 1  # the triple point: dry ice continued linearly above it, so that the
        # spline of its cell has its neighbours (only states below it read the solid)
        for k in (realgas.SAT_RHO_S, realgas.SAT_U_S):
            sat[k, top + 1 :] = sat[k, top] + (sat[k, top] - sat[k, top - 1]) * np.arange(
                1, sat.shape[1] - top
            )
    above = np.flatnonzero(temperatures >= t_c)
    if above.size and above[0] > 0:  # the cell that holds the critical point: its saturated side
        for k in saturated:
            sat[k, above[0]] = sat[k, above[0] - 1]


def _single_phase_nodes(
    state, species: gas.Gas, axes: _Axes, sat: np.ndarray
) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Z, u and s at every node (NaN where there is no fluid), and the (h, s, P) of the
    single-phase ones, the stagnation states of the nozzle.

    Inside the dome the nodes hold the equation of state's metastable continuation (the nodes
    next to the saturation lines, so that a single-phase state near them interpolates
    smoothly; the model reads two-phase states from the saturation table)."""
    import CoolProp
    import numpy as np

    from pneulaunch.physics import realgas

    offset = axes.offset
    props = np.full((realgas.N_PROPS, N_TEMPERATURES, N_DENSITIES), np.nan)
    h = np.full((N_TEMPERATURES, N_DENSITIES), np.nan)
    s = np.full((N_TEMPERATURES, N_DENSITIES), np.nan)
    p = np.full((N_TEMPERATURES, N_DENSITIES), np.nan)
    for i, t in enumerate(axes.temperatures):
        for j, lr in enumerate(axes.log_rho):
            rho = math.exp(lr)
            inside = t < axes.t_c and sat[realgas.SAT_RHO_V, i] < rho < sat[realgas.SAT_RHO_L, i]
            try:
                if inside:
                    state.specify_phase(CoolProp.iphase_gas if rho < axes.rho_c else CoolProp.iphase_liquid)
                state.update(CoolProp.DmassT_INPUTS, rho, t)
                pressure = state.p()  # a metastable liquid may be under tension (P < 0)
                if (inside or pressure > 0.0) and abs(pressure) <= 2.0 * HIGHEST_PRESSURE:
                    props[realgas.Z, i, j] = pressure / (rho * species.R * t)
                    props[realgas.U, i, j] = state.umass() + offset
                    props[realgas.S, i, j] = state.smass()
                    if not inside:
                        h[i, j], s[i, j], p[i, j] = state.hmass(), state.smass(), pressure
            except ValueError:
                pass
            finally:
                state.unspecify_phase()
    return props, (h, s, p)


def _nozzle_nodes(
    props: np.ndarray,
    state,
    species: gas.Gas,
    axes: _Axes,
    stagnation: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> None:
    """The nozzle's properties into ``props``: computed on a coarse sub-grid (every
    :data:`NOZZLE_STRIDE` th node) from the stagnation states (h, s, P), then interpolated;
    dome nodes take their nearer saturated state's nozzle (the model draws saturated vapour
    there, and reads this only outside the dome)."""
    import numpy as np
    from scipy.interpolate import RegularGridInterpolator

    from pneulaunch.physics import realgas

    h, s, p = stagnation
    temperatures, log_rho = axes.temperatures, axes.log_rho
    coarse_i = np.arange(0, N_TEMPERATURES, NOZZLE_STRIDE)
    coarse_j = np.arange(0, N_DENSITIES, NOZZLE_STRIDE)
    nozzle = np.full((len(realgas.NOZZLE_PROPS), coarse_i.size, coarse_j.size), np.nan)
    for a, i in enumerate(coarse_i):
        for b, j in enumerate(coarse_j):
            if not math.isfinite(p[i, j]):  # no fluid, or inside the dome
                continue
            nozzle[:, a, b] = _nozzle(state, h[i, j], s[i, j], p[i, j], species)
    points = np.stack(np.meshgrid(temperatures, log_rho, indexing="ij"), axis=-1)
    for k, values in zip(realgas.NOZZLE_PROPS, nozzle, strict=True):
        _fill_along_density(values)
        interpolate = RegularGridInterpolator((temperatures[coarse_i], log_rho[coarse_j]), values)
        points_inside = points.copy()
        points_inside[..., 0] = np.minimum(points[..., 0], temperatures[coarse_i[-1]])
        points_inside[..., 1] = np.minimum(points[..., 1], log_rho[coarse_j[-1]])
        fine = interpolate(points_inside)
        _fill_along_density(fine)  # next to the solid, where a coarse node has no fluid
        _fill_along_density(fine.T)  # rows without any (the lowest temperatures): along T
        props[k] = np.where(np.isfinite(props[realgas.Z]), fine, np.nan)


def _grid(axes: _Axes, species: gas.Gas) -> np.ndarray:
    """The grid fields of the table (:data:`realgas.GRID_FIELDS`): its axes and fixed points."""
    import numpy as np

    from pneulaunch.physics import realgas

    temperatures, log_rho = axes.temperatures, axes.log_rho
    grid = np.zeros(realgas.N_GRID)
    grid[realgas.G_T0] = float(temperatures[0])
    grid[realgas.G_DT] = temperatures[1] - temperatures[0]
    grid[realgas.G_NT] = N_TEMPERATURES
    grid[realgas.G_LR0] = log_rho[0]
    grid[realgas.G_DLR] = log_rho[1] - log_rho[0]
    grid[realgas.G_NR] = N_DENSITIES
    grid[realgas.G_TC] = axes.t_c
    grid[realgas.G_PC] = axes.p_c
    grid[realgas.G_RHOC] = axes.rho_c
    grid[realgas.G_TTRIPLE] = axes.t_triple
    grid[realgas.G_R] = species.R
    return grid


def _fill_along_density(values: np.ndarray) -> None:
    """Fill the NaN nodes of each row (the dome, and states whose isentrope would leave the
    fluid) from the nearest finite node along it (density, or temperature for a transposed
    table); fluid-less nodes are NaN again later."""
    import numpy as np

    for row in values:
        finite = np.flatnonzero(np.isfinite(row))
        if finite.size == 0:
            continue
        for j in np.flatnonzero(~np.isfinite(row)):
            row[j] = row[finite[np.argmin(np.abs(finite - j))]]


@lru_cache(maxsize=8)
def table(name: str) -> GasTable:
    """The table of gas ``name``: from the disk cache, else built and cached."""
    import numpy as np

    folder = _cache_folder()
    version = metadata.version("CoolProp")  # not CoolProp.__version__: importing it takes seconds
    path = folder / f"{name}-v{TABLE_VERSION}-coolprop{version}-{N_TEMPERATURES}x{N_DENSITIES}.npz"
    if path.exists():
        with np.load(path) as data:
            return GasTable(data["grid"], data["props"], data["sat"])
    built = build(name)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        temporary = path.with_suffix(f".{os.getpid()}.tmp.npz")
        np.savez_compressed(temporary, grid=built.grid, props=built.props, sat=built.sat)
        temporary.replace(path)
    except OSError:  # no writable cache: build again next time
        pass
    return built


def charge_pressure(
    name: str,
    table: GasTable | None,
    pressure: float | None,
    fill_mass: float | None,
    temperature: float,
    volume: float,
    ambient_pressure: float,
) -> float:
    """The cylinder's initial pressure [Pa]: ``pressure`` itself, or that of ``fill_mass`` [kg]
    in ``volume`` [m^3] at ``temperature`` [K] (ideal gas where ``table`` is None; real, the
    saturation pressure of a two-phase charge).

    Raises ValueError (``cylinder.KEY: what is allowed``) where the charge is not above
    ``ambient_pressure`` [Pa], or a real one is outside its table, below CO2's triple point, or
    two-phase but given by its pressure (which leaves its liquid share open).
    """
    if table is None:
        found = (
            pressure
            if pressure is not None
            else gas.pressure(fill_mass, temperature, volume, gas.get_gas(name).R)
        )
        saturation = gas.saturation_pressure(name, temperature)
        if found >= saturation:  # NaN (no saturation there) compares False
            given = (
                f"{name} at {found / 1e6:.4g} MPa and {temperature:.5g} K"
                if pressure is not None
                else f"{fill_mass * 1e3:.4g} g of {name} in {volume * 1e3:.4g} L at {temperature:.5g} K "
                f"(an ideal gas at {found / 1e6:.4g} MPa)"
            )
            raise ValueError(
                f"cylinder.{'pressure' if pressure is not None else 'fill_mass'}: {given} is above its "
                f"saturation pressure ({saturation / 1e6:.4g} MPa): the charge is partly liquid, which "
                f'the ideal gas cannot be; set cylinder.gas_model = "real"'
            )
    else:
        found = _real_charge_pressure(name, table, pressure, fill_mass, temperature, volume)
    if found <= ambient_pressure:
        key = "pressure" if pressure is not None else "fill_mass"
        raise ValueError(
            f"cylinder.{key}: must exceed the ambient pressure at the muzzle ({ambient_pressure:g} Pa), "
            f"got a charge at {found:g} Pa"
        )
    return found


def _real_charge_pressure(
    name: str, g: GasTable, pressure: float | None, fill_mass: float | None, temperature: float, volume: float
) -> float:
    from pneulaunch.physics import realgas

    low, high = max(g.grid[realgas.G_T0], g.grid[realgas.G_TTRIPLE]), realgas.highest_temperature(g.grid)
    if not low <= temperature <= high:
        why = " (its triple point: dry ice below)" if name == "carbon_dioxide" else ""
        raise ValueError(
            f"cylinder.temperature: must be within {low:g}-{high:g} K for {name} with gas_model 'real'{why}, "
            f"got {temperature:g} K"
        )
    if pressure is not None:
        p_sat = realgas.saturation(temperature, g.grid, g.sat)[0]
        if temperature < g.grid[realgas.G_TC] and abs(pressure - p_sat) <= 1e-4 * p_sat:
            raise ValueError(
                f"cylinder.pressure: {pressure:g} Pa is the saturation pressure of {name} at "
                f"{temperature:g} K, a two-phase state: give cylinder.fill_mass instead"
            )
        if pressure > realgas.densest_pressure(temperature, *g):  # density_from_pressure's NaN
            raise ValueError(
                f"cylinder.pressure: {pressure:g} Pa is beyond the {name} table at {temperature:g} K"
            )
        return pressure
    density = fill_mass / volume
    if density > realgas.highest_density(g.grid):
        raise ValueError(
            f"cylinder.fill_mass: {fill_mass:g} kg in {volume:g} m^3 is denser than the {name} table's "
            f"{realgas.highest_density(g.grid):.4g} kg/m^3"
        )
    return realgas.pressure(temperature, density, g.grid, g.props, g.sat)


def empty() -> GasTable:
    """Placeholder arrays of the right types for the ideal-gas model (never read)."""
    import numpy as np

    from pneulaunch.physics import realgas

    return GasTable(np.zeros(realgas.N_GRID), np.zeros((realgas.N_PROPS, 2, 2)), np.zeros((realgas.N_SAT, 2)))


__all__ = ["GasTable", "build", "charge_pressure", "empty", "table"]
