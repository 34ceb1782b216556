"""Where the lumped ideal-gas model stops being right: checks that become warnings.

- **Ideal gas.** The model's gas obeys P = rho R T. A real gas differs by its compressibility
  Z = P / (rho R T) - 1; :func:`ideal_gas_error` reads |Z - 1| from a table made with CoolProp's
  reference equations of state (``data/compressibility.json``, ``scripts/ideal_gas_table.py``).
  At 20 degC it passes 2 % between 10 and 20 MPa for air and nitrogen and near 4 MPa for
  helium; CO2 is 12 % off at 2 MPa.
- **Lumped tube.** The tube gas has one pressure. Pressure waves cross it at the speed of sound
  a, so the pressure on the projectile's face differs from the mean by about kappa v / a (the
  simple-wave relation); above a Mach number of the projectile of :data:`LUMPED_MACH_LIMIT`
  the uniform-pressure tube is questionable.
"""

from __future__ import annotations

import json
import math
from functools import lru_cache
from importlib import resources
from typing import Any

import numpy as np

IDEAL_GAS_TOLERANCE = 0.02  # |Z - 1| above which the ideal gas is reported as off
LUMPED_MACH_LIMIT = 0.2  # projectile speed / sound speed of the tube gas
# Projectile speed / sound speed of the air ahead above which the compression wave ahead changes
# the answer: below it the rigid column is within 0.5 % of the gas-dynamic air (docs/physics.md)
AHEAD_MACH_LIMIT = 0.3


@lru_cache(maxsize=1)
def _table() -> dict:
    text = (resources.files("pneulaunch.physics") / "data" / "compressibility.json").read_text(
        encoding="utf-8"
    )
    return json.loads(text)


def ideal_gas_error(gas: str, pressure: float, temperature: float) -> float:
    """|Z - 1| of ``gas`` at ``pressure`` [Pa] and ``temperature`` [K]: the relative error of
    the ideal-gas law there [-], interpolated in (temperature, log pressure); NaN outside the
    table (0.1-100 MPa, 200-600 K) or where the substance is not a fluid (solid CO2).

    Examples
    --------
    >>> round(ideal_gas_error("air", 2e6, 293.15), 4)  # the minirobot's charge: 0.6 %
    0.0064
    >>> round(ideal_gas_error("carbon_dioxide", 2e6, 293.15), 2)
    0.12
    """
    table = _table()
    temperatures = np.asarray(table["temperature_k"])
    log_p = np.log(np.asarray(table["pressure_pa"]))
    if not (
        temperatures[0] <= temperature <= temperatures[-1] and log_p[0] <= math.log(pressure) <= log_p[-1]
    ):
        return math.nan
    z = np.array([[np.nan if v is None else v for v in row] for row in table["z"][gas]])
    i = min(int(np.searchsorted(temperatures, temperature, side="right")) - 1, len(temperatures) - 2)
    j = min(int(np.searchsorted(log_p, math.log(pressure), side="right")) - 1, len(log_p) - 2)
    s = (temperature - temperatures[i]) / (temperatures[i + 1] - temperatures[i])
    r = (math.log(pressure) - log_p[j]) / (log_p[j + 1] - log_p[j])
    value = (
        (1 - s) * (1 - r) * z[i, j]
        + s * (1 - r) * z[i + 1, j]
        + (1 - s) * r * z[i, j + 1]
        + s * r * z[i + 1, j + 1]
    )
    return abs(float(value) - 1.0)


def projectile_mach(velocity: float, kappa: float, R: float, temperature: float) -> float:  # noqa: N803
    """The projectile's speed over the speed of sound of the gas behind it, v / sqrt(kappa R T) [-].

    Examples
    --------
    >>> round(projectile_mach(12.0, 1.4, 287.055, 336.6), 3)  # the minirobot at its exit
    0.033
    """
    return velocity / math.sqrt(kappa * R * temperature)


def warnings_for(
    gas: str, states: list[tuple[str, float, float]], peak_mach: float, peak_velocity: float
) -> list[str]:
    """One-line warnings where a run leaves the model's validity.

    ``states``: (what, pressure [Pa], temperature [K]) of the ideal gas to check against the real
    one, e.g. the cylinder at the start and at the end (none for the real-gas model);
    ``peak_mach``: the largest :func:`projectile_mach` of the run, at ``peak_velocity`` [m/s].
    """
    found = []
    if states:  # the ideal gas's check (empty for the real-gas model)
        worst = max(
            ((ideal_gas_error(gas, p, t), what, p, t) for what, p, t in states),
            key=lambda w: -1 if math.isnan(w[0]) else w[0],
        )
        error, what, p, t = worst
        if math.isnan(error):
            found.append(
                f"the {gas} of the {what} at {p / 1e6:.4g} MPa and {t:.4g} K is outside the real-gas check "
                f"(0.1-100 MPa, 200-600 K, fluid; below CO2's triple point it is dry ice): the ideal-gas "
                f'result is unchecked there; set cylinder.gas_model = "real"'
            )
        elif error > IDEAL_GAS_TOLERANCE:
            found.append(
                f"the ideal gas is off by {error:.1%} for the {gas} of the {what} at {p / 1e6:.4g} MPa and "
                f'{t:.4g} K (|Z - 1|, CoolProp\'s reference equation): set cylinder.gas_model = "real"'
            )
    if peak_mach > LUMPED_MACH_LIMIT:
        found.append(
            f"the projectile reaches {peak_velocity:.4g} m/s, Mach {peak_mach:.2f} in the gas behind it: "
            f"above {LUMPED_MACH_LIMIT:g} a uniform-pressure (lumped) tube is questionable (pressure waves)"
        )
    return found


def below_triple_point(gas: str, vessel: str, temperatures: np.ndarray) -> str | None:
    """The warning of an ideal ``gas`` whose ``vessel`` ("cylinder" or "tube") cools below the
    gas's triple point over the run's ``temperatures`` [K], where the real substance would be
    solid (dry ice for CO2); None where it does not.

    >>> below_triple_point("carbon_dioxide", "cylinder", np.array([293.15, 164.8]))[:58]
    'the ideal carbon_dioxide of the cylinder cools to 164.8 K,'
    """
    from pneulaunch.physics.gas import CO2_TRIPLE_TEMPERATURE

    coldest = float(np.nanmin(temperatures)) if np.isfinite(temperatures).any() else math.nan
    if gas != "carbon_dioxide" or not coldest < CO2_TRIPLE_TEMPERATURE:
        return None
    return (
        f"the ideal {gas} of the {vessel} cools to {coldest:.4g} K, below its triple point "
        f"({CO2_TRIPLE_TEMPERATURE:g} K), where it would be dry ice: the ideal-gas result is not "
        f'physical there; set cylinder.gas_model = "real"'
    )


def heat_warning(vessel: str, model: str, time: np.ndarray, heat: np.ndarray, bound: Any) -> str | None:
    """The warning of a heat model that books more heat power into ``vessel``'s gas than its wall
    could pass by convection (``bound``, a :class:`pneulaunch.physics.heat.HeatBound`): the
    cumulative ``heat`` [J] over ``time`` [s]; None where it stays within.

    >>> from pneulaunch.physics.heat import HeatBound
    >>> t = np.linspace(0.0, 0.078, 79)
    >>> heat_warning("cylinder", "isothermal", t, 24.6e3 * t / 0.078, HeatBound(3e4, 350.0, 0.25, 120.0))[:72]
    'the isothermal heat model books 24.6 kJ into the cylinder gas in 78 ms, '
    """
    if len(time) < 2:
        return None
    power = np.abs(np.gradient(heat, time))
    peak = float(np.nanmax(power)) if np.isfinite(power).any() else 0.0
    if not peak > bound.power:
        return None
    return (
        f"the {model} heat model books {heat[-1] / 1e3:.3g} kJ into the {vessel} gas in "
        f"{time[-1] * 1e3:.3g} ms, "
        f"at up to {peak / 1e3:.3g} kW; convection at 10 x its correlation (h {bound.coefficient:.3g} "
        f"W/(m^2 K) over {bound.area:.3g} m^2, the gas at most {bound.difference:.3g} K from the wall) "
        f"passes at most {bound.power / 1e3:.3g} kW: not plausible; use heat_transfer.{vessel}_model = "
        f'"convective"'
    )


def ahead_warning(ahead_model: str, peak_velocity: float, sound_speed: float) -> str | None:
    """The warning of an air launch whose air ahead is not solved as a gas (``ahead_model``
    ``column`` or ``ambient``) although the projectile reaches ``peak_velocity`` [m/s] above
    :data:`AHEAD_MACH_LIMIT` of the ambient air's ``sound_speed`` [m/s]; None where it is fine.

    Examples
    --------
    >>> ahead_warning("column", 60.0, 343.2) is None
    True
    >>> ahead_warning("column", 166.0, 343.2)[:60]
    'the projectile reaches 166 m/s, Mach 0.48 of the air ahead: '
    """
    mach = peak_velocity / sound_speed
    if ahead_model == "gas_dynamic" or not mach > AHEAD_MACH_LIMIT:
        return None
    return (
        f"the projectile reaches {peak_velocity:.4g} m/s, Mach {mach:.2f} of the air ahead: above "
        f"{AHEAD_MACH_LIMIT:g} the compression wave ahead changes the answer (the {ahead_model!r} air "
        f"ahead overpredicts the speed, by up to 20 % near Mach 1); "
        f'set environment.ahead_model = "gas_dynamic"'
    )
