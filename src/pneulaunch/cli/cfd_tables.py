"""The tables of ``cfd post``: a run's figures with units and the verification's checks."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from pneulaunch.cli.common import format_value

# The unit of a `cfd post` figure, by the end of its key.
POST_UNITS = (
    ("_cpu_s_per_ms", "s/ms"),
    ("_m_s2", "m/s^2"),
    ("_m_s", "m/s"),
    ("_pa", "Pa"),
    ("_s", "s"),
    ("_m", "m"),
)


def print_post(case: Path, summary: dict[str, object]) -> None:
    """The figures of a CFD run as a table with units, like ``simulate``'s."""
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"pneulaunch cfd post: {case}", title_justify="left")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    rows = dict(summary)
    health = rows.pop("solver_health", None)
    checks = rows.pop("verification", None)
    for key, value in rows.items():
        unit = next((u for suffix, u in POST_UNITS if key.endswith(suffix)), "")
        label = key
        for suffix, _ in POST_UNITS:
            label = label.removesuffix(suffix)
        shown, shown_unit = format_value(value, unit) if isinstance(value, int | float) else (str(value), "")
        table.add_row(label.replace("_", " "), shown, shown_unit)
    console = Console()
    console.print(table)
    if isinstance(health, dict) and health.get("steps"):
        console.print(
            f"solver health: {health['steps']} steps, "
            f"dt {health['delta_t_min_s']:.3g}-{health['delta_t_max_s']:.3g} s, "
            f"Courant max {health['courant_max']:.3g} (interface {health['interface_courant_max']:.3g})"
        )
        for name, solves in health["iterations"].items():
            limit = f", {solves['at_limit']} at the iteration limit" if solves["at_limit"] else ""
            console.print(
                f"  {name}: {solves['solves']} solves, {solves['mean']:.1f} iterations on average{limit}"
            )
    if isinstance(checks, dict):
        print_checks(console, checks)


def print_checks(console: Any, checks: dict[str, Any]) -> None:
    """The verification checks of ``cfd post`` (:func:`pneulaunch.cfd.verify.verification`)."""
    c = checks
    latest = c.get("mesh_latest") or {}
    lines = []
    if latest:
        state = "OK" if latest.get("mesh_ok") else "FAILED checks"
        aspect, skew = latest.get("max_aspect_ratio", math.nan), latest.get("max_skewness", math.nan)
        lines.append(
            f"moved mesh {state}: max aspect ratio {aspect:.3g}, skewness {skew:.3g}; cells "
            f"{c['rear_cell_stretch']:.3g} x longer behind the robot, {c['front_cell_squeeze']:.3g} x ahead"
        )
    if "gas_mass_balance_error" in c:
        lines.append(f"gas mass balance: largest error {c['gas_mass_balance_error']:.2e} (relative)")
    if "initial_gas_mass_error" in c:
        lines.append(
            f"initial gas against the lumped p V / (R T): {c['initial_gas_mass_error']:+.2e} (relative)"
        )
    if "gas_energy_balance_error" in c:
        lines.append(
            f"gas energy balance (first law): largest error {c['gas_energy_balance_error']:.2e} "
            "of the energy exchanged"
        )
    if "held_chamber_pressure_deviation" in c:
        lines.append(
            f"held chamber against the lumped tube: {c['held_chamber_pressure_deviation']:+.3%} "
            f"(largest, to {c['held_until_s']:.4g} s)"
        )
    if "robot_energy_balance_error" in c:
        lines.append(f"robot energy balance: {c['robot_energy_balance_error']:+.2e} (work against energy)")
    if "valve_choked_in_cfd" in c:
        state = "stays choked" if c["valve_choked_in_cfd"] else "UNCHOKES (the lumped inflow is not valid)"
        ratio, critical = c["largest_chamber_to_cylinder_ratio"], c["critical_pressure_ratio"]
        lines.append(
            f"valve {state} against the CFD chamber: ratio up to {ratio:.3f}, critical {critical:.3f}"
        )
    if "far_field_pressure_deviation" in c:
        lines.append(f"far-field pressure: within {c['far_field_pressure_deviation']:.2%} of ambient")
    if "body_y_plus_mean" in c:
        lines.append(f"y+ on the robot: {c['body_y_plus_min']:.3g}-{c['body_y_plus_max']:.3g}")
    forces = c.get("force_decomposition") or {}
    if forces.get("head_out_work_averaged_drag_coefficient") is not None:
        drag = forces["head_out_work_averaged_drag_coefficient"]
        lines.append(
            f"forces: seal {forces['mean_seal_force_n']:.1f} N on average; head out: C_D {drag:.3f} by work"
        )
    for line in lines:
        console.print("check: " + line)
