"""The checks a CFD analyst runs on a launch case before trusting it (``cfd post``'s
``verification``): the moved mesh, the gas mass and the robot's energy, the valve's choking
against the CFD's own chamber pressure, the probes at the muzzle and in the far field, y+
where a wall model applies, and the force on the robot taken apart over the whole travel.

:func:`grid_convergence_index` is the Richardson extrapolation and GCI of three grids
(Celik et al. 2008), for the grid study in ``scripts/cfd_comparison.py``.

Every input is plain OpenFOAM output (``postProcessing/``, read by :mod:`.records`, and
``checkMesh``); the function objects that write it are in :mod:`pneulaunch.cfd.functions`.
"""

from __future__ import annotations

import itertools
import math
import re
import subprocess
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pneulaunch.cfd.balances import gas_energy_balance, gas_mass_balance, held_chamber
from pneulaunch.cfd.records import passes, records

if TYPE_CHECKING:
    from pneulaunch.cfd.post import CFDLaunch
    from pneulaunch.config import LaunchConfig
    from pneulaunch.result import Result

NUMBER = r"([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)"
CHECK_MESH = {
    "max_aspect_ratio": "Max aspect ratio = " + NUMBER,
    "max_non_orthogonality_deg": "Mesh non-orthogonality Max: " + NUMBER,
    "max_skewness": "Max skewness = " + NUMBER,
    "min_cell_volume_m3": "Min volume = " + NUMBER,
    "max_cell_volume_m3": "Max volume = " + NUMBER,
}


def check_mesh(case: Path, time: str) -> dict[str, Any]:
    """``checkMesh -time TIME`` (the mesh as moved by then): its quality figures and whether it
    passed every check (``mesh_ok``); cached in ``log.checkMesh-TIME``."""
    from pneulaunch.cfd.run import environment

    log = case / f"log.checkMesh-{time}"
    if not log.exists():
        done = subprocess.run(
            ["checkMesh", "-time", time], cwd=case, capture_output=True, text=True, env=environment()
        )
        if done.returncode != 0:
            return {"mesh_ok": False, "error": done.stdout.strip().splitlines()[-1:] or ["checkMesh failed"]}
        log.write_text(done.stdout)
    text = log.read_text()
    figures: dict[str, Any] = {
        key: float(m.group(1)) for key, pattern in CHECK_MESH.items() if (m := re.search(pattern, text))
    }
    figures["mesh_ok"] = "Mesh OK." in text
    return figures


def mesh_stretch(launch: CFDLaunch, chamber_length: float, ahead_length: float) -> dict[str, float]:
    """How far the layered motion stretched the cells behind the robot and squeezed those ahead
    by the last step (the motion is linear in each region, so this is exact) [-]."""
    x = float(launch.displacement[-1]) if len(launch.displacement) else 0.0
    return {
        "rear_cell_stretch": (chamber_length + x) / chamber_length,
        "front_cell_squeeze": (ahead_length - x) / ahead_length,
    }


def robot_energy_balance(launch: CFDLaunch) -> dict[str, float] | None:
    """The 6-DOF robot's work-energy balance up to the exit: the work of the flow's force less
    the friction's (while the tail is in the tube), against its kinetic energy. Only the
    robot's own mass is in the 6-DOF body, so this checks the coupling's time integration."""
    if launch.motion != "coupled" or len(launch.time) < 3 or launch.info.robot_mass is None:
        return None
    exit_ = launch.exit()
    keep = launch.time <= (exit_[0] if exit_ else launch.time[-1])
    t, v, f = launch.time[keep], launch.velocity[keep], launch.force[keep]
    x = launch.displacement[keep]
    net = f - np.where((v > 0) & (x < launch.tube_length), launch.info.friction_force, 0.0)
    work = float(np.sum(0.5 * (net[1:] * v[1:] + net[:-1] * v[:-1]) * np.diff(t)))
    kinetic = 0.5 * launch.info.robot_mass * float(v[-1]) ** 2
    return {
        "robot_work_j": work,
        "robot_kinetic_energy_j": kinetic,
        "robot_energy_balance_error": (work - kinetic) / max(kinetic, abs(work)) if kinetic > 0 else math.nan,
    }


def valve_choking(launch: CFDLaunch, lumped: Result, critical_ratio: float) -> dict[str, Any] | None:
    """Whether the valve stays choked against the CFD's own chamber pressure: the inflow is the
    lumped valve's, right while p_chamber / p_cylinder stays below the critical ratio."""
    if len(launch.chamber_time) == 0:
        return None
    end = launch.exit()[0] if launch.exit() else launch.chamber_time[-1]
    keep = launch.chamber_time <= end
    t = launch.chamber_time[keep]
    ratio = launch.chamber_pressure[keep] / np.interp(t, lumped["time"], lumped["cylinder_pressure"])
    opening = np.interp(t, lumped["time"], lumped["valve_area"]) > 0
    largest = float(np.max(ratio[opening])) if opening.any() else 0.0
    return {
        "valve_choked_in_cfd": bool(largest <= critical_ratio),
        "largest_chamber_to_cylinder_ratio": largest,
        "critical_pressure_ratio": critical_ratio,
    }


def probe_summary(case: Path, ambient: float) -> dict[str, float] | None:
    """The pressure at the muzzle probe (its extremes) and how far the far-field probe strays
    from the ambient pressure (relative), from ``flowProbes``. A probe inside the robot (the
    muzzle one as it passes) has no cell: OpenFOAM writes -1e300 there, left out here."""
    t, p = records(case, "flowProbes/*/p", columns=2)
    if len(t) == 0:
        return None
    _, alpha = records(case, "flowProbes/*/alpha.water", columns=2)
    muzzle = p[:, 0][p[:, 0] > -1e299]
    water = alpha[:, 0][alpha[:, 0] > -1e299] if len(alpha) else np.zeros(0)
    far = p[:, 1][p[:, 1] > -1e299]
    figures = {
        "muzzle_gas_reached": bool(len(water) and water.min() < 0.5),
        "far_field_pressure_deviation": float(np.max(np.abs(far - ambient)) / ambient)
        if len(far)
        else math.nan,
    }
    if len(muzzle):
        figures |= {
            "muzzle_pressure_max_pa": float(muzzle.max()),
            "muzzle_pressure_min_pa": float(muzzle.min()),
        }
    return figures


def y_plus(case: Path) -> dict[str, float] | None:
    """y+ on the robot at the last written time (``yPlus``, written where a wall model applies:
    wall functions are meant for 30 < y+ < 300)."""
    rows = []
    for _, path in passes(case, "yPlus/*/yPlus.dat"):  # in the order they ran: the last is the latest
        rows += [line.split() for line in path.read_text().splitlines() if not line.startswith("#")]
    body = [r for r in rows if len(r) == 5 and r[1] == "body"]
    if not body:
        return None
    _, _, low, high, mean = body[-1]
    return {"body_y_plus_min": float(low), "body_y_plus_max": float(high), "body_y_plus_mean": float(mean)}


def force_decomposition(launch: CFDLaunch, config: LaunchConfig) -> dict[str, Any] | None:
    """The axial force on the robot taken apart over the whole travel, whole robot [N]:

    - ``seal``: the seal ring (the outermost radial bin);
    - ``side``: the robot's side (the bin at its radius: shear, no axial pressure);
    - ``tail``: the gas on the tail's section, the chamber pressure x the robot's area;
    - ``head``: the rest, the water on the head.

    The head's resistance beyond the ambient pressure, R = -(F_head + p_h S), is compared in the
    tube with the inertia of the water column ahead (rho S_i l_w a) and outside it with the
    dynamic pressure: a drag coefficient R / (rho v^2 S / 2), averaged by the work over the
    travel with the head out (``head_out_work_averaged_drag_coefficient``) and per 5 cm of it.
    """
    from pneulaunch.parameters import ambient_pressure, medium_density

    t, centres, bins = launch.force_bins
    if len(t) < 3 or launch.motion != "coupled":
        return None
    share = launch.info.wedge_share
    g_robot, g_bore = 0.5 * config.robot.diameter, 0.5 * config.tube.diameter
    outer = centres > 0.5 * (g_robot + g_bore) * math.cos(math.radians(2.5)) - 0.5 * (centres[1] - centres[0])
    side = np.abs(centres - g_robot * math.cos(math.radians(2.5))) <= 0.5 * (centres[1] - centres[0]) + 1e-9
    inner = ~outer & ~side
    area = math.pi * g_robot**2
    exit_ = launch.exit()
    end = exit_[0] if exit_ else launch.time[-1]
    start = launch.start_time() or 0.0
    keep = (t >= start) & (t <= end)
    t = t[keep]
    seal = bins[keep][:, outer].sum(axis=1) / share
    shear = bins[keep][:, side].sum(axis=1) / share
    ends = bins[keep][:, inner].sum(axis=1) / share
    tail = np.interp(t, launch.chamber_time, launch.chamber_pressure) * area
    head = ends - tail
    x = np.interp(t, launch.time, launch.displacement)
    v = np.interp(t, launch.time, launch.velocity)
    a = np.interp(t, launch.time, launch.acceleration)
    rho, p_h = medium_density(config), ambient_pressure(config)
    resistance = -(head + p_h * area)
    length = config.tube.length
    ahead = length - config.robot.length - x
    in_tube = ahead > 0
    column = rho * math.pi * g_bore**2 * np.maximum(ahead, 0.0) * a
    dynamic = 0.5 * rho * v**2 * area
    out = ~in_tube & (v > 0.5)
    result: dict[str, Any] = {
        "mean_seal_force_n": float(np.mean(seal)),
        "mean_side_force_n": float(np.mean(shear)),
        "mean_head_resistance_in_tube_n": float(np.mean(resistance[in_tube])) if in_tube.any() else None,
        "mean_column_inertia_in_tube_n": float(np.mean(column[in_tube])) if in_tube.any() else None,
    }
    result |= _drag_out_of_the_tube(x, out, resistance, dynamic, length - config.robot.length)
    result["histories"] = {
        "time": t,
        "displacement": x,
        "seal_force": seal,
        "side_force": shear,
        "tail_force": tail,
        "head_force": head,
        "head_resistance": resistance,
        "column_inertia": column,
        "dynamic_force": dynamic,
    }
    return result


def _drag_out_of_the_tube(
    x: np.ndarray, out: np.ndarray, resistance: np.ndarray, dynamic: np.ndarray, head_out: float
) -> dict[str, Any]:
    """The head's drag coefficient where ``out`` (the head out of the tube, moving): averaged
    by the work over that travel, and per 5 cm of it from ``head_out`` [m] (the displacement at
    which the head leaves); nothing with fewer than three such samples."""
    if not out.sum() > 2:
        return {}
    dx = np.gradient(x[out])
    result: dict[str, Any] = {
        "head_out_work_averaged_drag_coefficient": float(
            np.sum(resistance[out] * dx) / np.sum(dynamic[out] * dx)
        )
    }
    edges = np.arange(head_out, x[out].max() + 0.05, 0.05)
    windows = []
    for lo, hi in itertools.pairwise(edges):
        sel = out & (x >= lo) & (x < hi)
        if sel.sum() > 1:
            drag = float(np.sum(resistance[sel]) / np.sum(dynamic[sel]))
            windows.append({"from_m": float(lo), "to_m": float(hi), "drag_coefficient": drag})
    result["drag_coefficient_by_travel"] = windows
    return result


ASYMPTOTIC_BAND = 0.1  # an observed order within 10 % of the formal one: the asymptotic range


def grid_convergence_index(
    fine: float,
    medium: float,
    coarse: float,
    r21: float,
    r32: float,
    safety: float = 1.25,
    formal_order: float | None = None,
) -> dict[str, float]:
    """Richardson extrapolation and the grid convergence index of three solutions on grids
    refined by ratios r21 = h2/h1 and r32 = h3/h2 (h1 the finest), after Celik et al. (2008),
    "Procedure for estimation and reporting of uncertainty due to discretization in CFD
    applications", J. Fluids Eng. 130, 078001, eqs. 1-7: the apparent order p (solved by fixed
    point for unequal ratios), the extrapolated value and the fine grid's GCI (relative).

    With ``formal_order`` (the scheme's: 1 for Euler in time, 2 for the space discretisation)
    the safety factor follows the procedure's condition: 1.25 holds where the solutions are in
    the asymptotic range, the observed order within 10 % of the formal one; otherwise Roache's
    factor of 3 (Roache 1998, "Verification and Validation in Computational Science and
    Engineering", ch. 5; the choice Celik et al. point to for a study that does not show it),
    with the order bounded to [0.5, formal] in the GCI (the extrapolated value keeps the
    observed order). ``safety_factor`` reports the factor used.

    Examples
    --------
    A second-order sequence (errors 1, 4, 16 x 1e-3 on halving grids):

    >>> g = grid_convergence_index(1.001, 1.004, 1.016, 2.0, 2.0)
    >>> round(g["apparent_order"], 6), round(g["extrapolated"], 6)
    (2.0, 1.0)
    """
    e21, e32 = medium - fine, coarse - medium
    if e21 == 0 or e32 == 0:
        return {
            "apparent_order": math.nan,
            "extrapolated": fine,
            "gci_fine": 0.0,
            "oscillatory": False,
            "safety_factor": safety,
        }
    sign = math.copysign(1.0, e32 / e21)
    order = abs(math.log(abs(e32 / e21))) / math.log(r21)
    for _ in range(100):
        q = math.log((r21**order - sign) / (r32**order - sign))
        new = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
        if abs(new - order) < 1e-12:
            break
        order = new
    extrapolated = (r21**order * fine - medium) / (r21**order - 1)
    used = order
    if formal_order is not None and abs(order - formal_order) > ASYMPTOTIC_BAND * formal_order:
        safety, used = 3.0, min(max(order, 0.5), formal_order)
    gci = safety * abs((fine - medium) / fine) / (r21**used - 1)
    return {
        "apparent_order": order,
        "extrapolated": extrapolated,
        "gci_fine": gci,
        "oscillatory": sign < 0,
        "safety_factor": safety,
    }


def two_level_gci(
    fine: float, coarse: float, ratio: float, order: float, safety: float = 3.0
) -> dict[str, float]:
    """The GCI of two solutions refined by ``ratio`` at an assumed ``order`` (the formal one):
    Roache's two-grid estimate with his factor of 3 (no third solution to show the order).

    >>> round(two_level_gci(1.01, 1.02, 2.0, 1.0)["gci_fine"], 6)
    0.029703
    """
    error = abs((fine - coarse) / fine)
    return {
        "apparent_order": order,
        "extrapolated": fine + (fine - coarse) / (ratio**order - 1),
        "gci_fine": safety * error / (ratio**order - 1),
        "oscillatory": False,
        "safety_factor": safety,
    }


def numerical_uncertainty(*gcis: float) -> float:
    """The total numerical uncertainty of a figure [relative]: the root sum of squares of its
    independent GCIs (grid, time step), as the parts of U_num in Celik et al. (2008)."""
    return math.sqrt(sum(g * g for g in gcis))


def verification(case: Path, launch: CFDLaunch, config: LaunchConfig, lumped: Result) -> dict[str, Any]:
    """Every check of this module for a case, as ``cfd post --json`` reports it (``verification``)."""
    from pneulaunch.cfd.geometry import WedgeGeometry
    from pneulaunch.cfd.run import latest_time
    from pneulaunch.parameters import ambient_pressure, parameters_from_config

    geometry = WedgeGeometry.from_config(config)
    latest = latest_time(case)
    checks: dict[str, Any] = {
        "mesh_initial": check_mesh(case, "0"),
        "mesh_latest": check_mesh(case, f"{latest:g}") if latest > 0 else None,
        **mesh_stretch(launch, geometry.x_tail - geometry.x_breech, geometry.x_far - geometry.x_head),
    }
    for part in (
        gas_mass_balance(case, launch, lumped),
        gas_energy_balance(case, launch, config, lumped),
        held_chamber(launch, lumped),
        robot_energy_balance(launch),
        valve_choking(launch, lumped, parameters_from_config(config).critical_ratio),
        probe_summary(case, ambient_pressure(config)),
        y_plus(case),
    ):
        if part:
            checks.update(part)
    forces = force_decomposition(launch, config)
    if forces:
        forces.pop("histories")
        checks["force_decomposition"] = forces
    return checks
