"""Canonical validation cases of the CFD: problems with solutions the CFD did not help make.

**A water slug expelled from a pipe** (:func:`slug_config`, :func:`slug_motion`): a light
sealed piston pushes the 0.78 m water column out of the tube, driven by a chamber charged behind a
closed breech. Reference: the rigid-column equation of motion, the water in the tube moving as
one with the piston and the water outside accelerated as the added mass of a flanged pipe end
(the muzzle sits in a wall), rho A delta with delta = 8 r / (3 pi) (Rayleigh's end correction of
a flanged pipe; Kinsler et al., "Fundamentals of Acoustics", 4th ed., sec. 10.3):

    (M + rho A (l - x) + rho A delta) dv/dt = (p0 (V0 / V)^gamma - p_h) A,

with no term for the momentum the jet carries away (the column's mass falls as it leaves,
d(m v)/dt = F - m_dot v cancels it).

**An air launcher** (:func:`air_launcher_config`): the gas ahead of a light and of a heavy
projectile resolved by the CFD (``environment.medium = "air"``), against the lumped model's
three treatments of it (``environment.ahead_model``: ``gas_dynamic``, ``column``, ``ambient``).

**The Lagrange ballistic problem** (:func:`lagrange_config`, :func:`write_lagrange_case`,
:func:`lagrange_comparison`): a piston (the robot, sealed, frictionless) in a tube, driven by a
chamber of gas charged at t = 0 behind a closed breech, with a near vacuum ahead (air at
``LAGRANGE_AHEAD_PRESSURE``). Two references:

- until the expansion wave that leaves the piston has come back from the breech, the gas at
  the piston's face is a simple wave: with the Riemann invariant u + 2c / (gamma - 1) carried
  from the gas at rest, c = c0 - (gamma - 1) v / 2 at the face and

      p_face = p0 (1 - (gamma - 1) v / (2 c0))^(2 gamma / (gamma - 1))

  (Courant & Friedrichs 1948, "Supersonic Flow and Shock Waves", sec. 70), exact for any
  piston path v(t); the reflected head travels at u + c = c0 + (3 - gamma) u / 2 >= c0, so it
  is back at the piston no later than :func:`reflection_time`;
- the end state: no shock forms in an expansion, so the gas stays on its isentrope, and its
  energy, U + the gas's and the piston's kinetic energy, falls by the work done on the gas
  ahead. Lagrange's approximation (the gas's density uniform, its velocity linear from the
  breech to the piston: kinetic energy (M + m_gas / 3) v^2 / 2) gives the piston's velocity in
  closed form (:func:`lagrange_velocity`), within O((m_gas / M)^2) of the exact one.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pneulaunch.physics.gas import get_gas

if TYPE_CHECKING:
    from pneulaunch.config import LaunchConfig

LAGRANGE_AHEAD_PRESSURE = 1e3  # [Pa] the near vacuum ahead of the piston (air)
LAGRANGE_MAX_STEP = 1e-5  # [s] the rarefaction is resolved in time: c0 dt / dx = 0.7 (5 mm cells)


def _sealed_piston(
    diameter: float, length: float, mass: float, friction_coefficient: float = 0.0, seal_friction: float = 0.0
) -> dict[str, Any]:
    """The ``[robot]`` table of a canonical case [SI]: a piston with a tail seal, frictionless
    unless given."""
    return {
        "diameter": diameter,
        "length": length,
        "mass": mass,
        "friction_coefficient": friction_coefficient,
        "seal_friction": seal_friction,
        "tail_seal": True,
    }


def lagrange_config(
    pressure: float = 1e6,
    chamber_volume: float = 2e-3,
    piston_mass: float = 0.5,
    tube_length: float = 0.6,
    bore: float = 0.102,
    piston_length: float = 0.1,
    temperature: float = 293.15,
) -> LaunchConfig:
    """The Lagrange problem's launcher as a config [SI]: the robot a sealed frictionless piston
    of ``piston_mass`` and ``piston_length`` in a ``bore`` x ``tube_length`` tube, the chamber
    ``chamber_volume`` (the dead volume) charged to ``pressure`` with air at ``temperature``,
    the near vacuum ahead. The cylinder and valve are placeholders: the breech stays closed."""
    from pneulaunch.config import load_config

    data = {
        "name": "lagrange",
        "description": "Lagrange ballistic problem: a gas-driven piston, closed breech, near vacuum ahead",
        "cylinder": {"pressure": pressure, "volume": 1e-3, "temperature": temperature, "gas": "air"},
        "valve": {"area": 1e-6, "opening_time": 0.0, "opening_law": "instant"},
        "tube": {"diameter": bore, "length": tube_length, "dead_volume": chamber_volume},
        "robot": _sealed_piston(bore - 0.002, piston_length, piston_mass),
        "environment": {"medium": "air", "ambient_pressure": LAGRANGE_AHEAD_PRESSURE},
    }
    return load_config(data)


def air_launcher_config(mass: float, ahead_model: str = "gas_dynamic") -> LaunchConfig:
    """A shop-air launcher, choked throughout (10 L at 40 bar through a 1 cm^2 valve into a
    51 mm x 1 m tube, 0.1 L dead volume), its sealed 50 mm x 150 mm projectile of ``mass`` [kg]
    in air at 1 atm; ``ahead_model`` the lumped model's treatment of the air ahead. A 20 g
    projectile leaves at Mach 0.5 (the three models 1.9 % apart), a 500 g one at Mach 0.15."""
    from pneulaunch.config import load_config

    data = {
        "name": f"air-launcher-{mass * 1e3:g}g",
        "description": "canonical air launcher of the CFD validation (docs/cfd.md)",
        "cylinder": {"pressure": 40e5, "volume": 10e-3, "temperature": 293.15, "gas": "air"},
        "valve": {"area": 1e-4, "opening_time": 5e-3, "discharge_coefficient": 0.7, "opening_law": "cosine"},
        "tube": {"diameter": 0.051, "length": 1.0, "dead_volume": 1e-4},
        "robot": _sealed_piston(0.05, 0.15, mass, friction_coefficient=0.2, seal_friction=20.0),
        "environment": {"medium": "air", "ahead_model": ahead_model},
    }
    return load_config(data)


def slug_config(
    pressure: float = 2e6, chamber_volume: float = 3e-3, piston_mass: float = 3.0
) -> LaunchConfig:
    """The water-slug case as a config [SI]: the minirobot's 102 mm x 0.8 m tube at 14 m depth, a
    20 mm frictionless sealed piston of ``piston_mass``, the chamber ``chamber_volume`` charged
    to ``pressure`` (air at 20 degC); the cylinder and valve are placeholders (closed breech)."""
    from pneulaunch.config import load_config

    data = {
        "name": "water-slug",
        "description": "a gas-driven water slug expelled from a pipe (closed breech, charged chamber)",
        "cylinder": {"pressure": pressure, "volume": 1e-3, "temperature": 293.15, "gas": "air"},
        "valve": {"area": 1e-6, "opening_time": 0.0, "opening_law": "instant"},
        "tube": {"diameter": 0.102, "length": 0.8, "dead_volume": chamber_volume},
        "robot": _sealed_piston(0.1, 0.02, piston_mass),
        "environment": {"medium": "water", "depth": 14.0},
    }
    return load_config(data)


def slug_motion(config: LaunchConfig, end_correction: bool = True) -> dict[str, np.ndarray]:
    """The rigid-column reference of the slug case (module docstring): time [s], travel [m]
    and velocity [m/s] of the piston until its tail reaches the muzzle (scipy's solve_ivp);
    ``end_correction`` False drops the added mass outside the muzzle."""
    from scipy.integrate import solve_ivp

    from pneulaunch.parameters import ambient_pressure, medium_density

    air = get_gas("air")
    area = math.pi * config.tube.diameter**2 / 4.0
    rho, p_h = medium_density(config), ambient_pressure(config)
    p0, v0 = config.cylinder.pressure, config.tube.dead_volume
    column = config.tube.length - config.robot.length  # the water ahead in the tube at rest
    delta = 8.0 * 0.5 * config.tube.diameter / (3.0 * math.pi) if end_correction else 0.0
    gap = math.pi * (config.tube.diameter**2 - config.robot.diameter**2) / 4.0 * config.robot.length
    piston = config.robot.mass + rho * gap  # the gap water moves with a sealed piston

    def rates(_t: float, y: np.ndarray) -> list[float]:
        x, v = y
        pressure = p0 * (v0 / (v0 + area * x)) ** air.kappa
        mass = piston + rho * area * (max(column - x, 0.0) + delta)
        return [v, (pressure - p_h) * area / mass]

    def out(_t: float, y: np.ndarray) -> float:
        return y[0] - config.tube.length

    out.terminal = True  # type: ignore[attr-defined]
    solved = solve_ivp(rates, (0.0, 10.0), [0.0, 0.0], events=out, rtol=1e-10, atol=1e-12, dense_output=True)
    t = np.linspace(0.0, solved.t_events[0][0], 400)
    x, v = solved.sol(t)
    return {"time": t, "displacement": x, "velocity": v}


def write_slug_case(case: str | Path, config: LaunchConfig | None = None, **setup: Any) -> Any:
    """Write the slug case's CFD case (``setup``: options of :func:`pneulaunch.cfd.case.write_case`):
    the chamber charged behind a closed breech, the piston free from t = 0, to 1.5 x the
    reference's exit time."""
    from pneulaunch.cfd.case import Charge, write_case

    config = config or slug_config()
    end = 1.5 * float(slug_motion(config)["time"][-1])
    return write_case(
        config, case, charge=Charge(config.cylinder.pressure, end), **({"allow_unchoked": True} | setup)
    )


def slug_comparison(case: str | Path) -> dict[str, Any]:
    """The CFD run of a slug case against the rigid column with and without the end correction:
    the exit velocity and time, and the velocity over the travel."""
    from pneulaunch.cfd.metadata import CONFIG_FILE
    from pneulaunch.cfd.post import read_launch
    from pneulaunch.config import load_config

    case = Path(case)
    config = load_config(case / CONFIG_FILE)
    launch = read_launch(case)
    exit_ = launch.exit()
    result: dict[str, Any] = {
        "exit_velocity_m_s": exit_[1] if exit_ else None,
        "exit_time_s": exit_[0] if exit_ else None,
    }
    for name, corrected in (("rigid_column", True), ("rigid_column_no_end_correction", False)):
        ref = slug_motion(config, corrected)
        v_ref, t_ref = float(ref["velocity"][-1]), float(ref["time"][-1])
        moving = launch.displacement > 0.05 * config.tube.length
        along = np.interp(launch.displacement[moving], ref["displacement"], ref["velocity"])
        result[name] = {
            "exit_velocity_m_s": v_ref,
            "exit_time_s": t_ref,
            "exit_velocity_error": exit_[1] / v_ref - 1.0 if exit_ else None,
            "largest_velocity_deviation_over_travel": float(
                np.max(np.abs(launch.velocity[moving] / along - 1.0))
            )
            if moving.any()
            else None,
        }
    result["histories"] = {
        "time": launch.time,
        "displacement": launch.displacement,
        "velocity": launch.velocity,
    }
    return result


def simple_wave_pressure(velocity: np.ndarray, p0: float, c0: float, gamma: float) -> np.ndarray:
    """The face pressure of a piston withdrawn from gas at rest [Pa] (module docstring):
    p0 (1 - (gamma - 1) v / (2 c0))^(2 gamma / (gamma - 1)), for ``velocity`` [m/s] below the
    escape speed 2 c0 / (gamma - 1)."""
    ratio = np.clip(1.0 - 0.5 * (gamma - 1.0) * np.asarray(velocity, dtype=float) / c0, 0.0, None)
    return p0 * ratio ** (2.0 * gamma / (gamma - 1.0))


def reflection_time(chamber_length: float, c0: float, gamma: float, top_speed: float) -> float:
    """A lower bound on when the expansion wave, reflected at the breech, is back at the piston
    [s]: out and back over the chamber's length at no more than c0 + (3 - gamma) v_max / 2."""
    return 2.0 * chamber_length / (c0 + 0.5 * (3.0 - gamma) * top_speed)


def lagrange_velocity(
    travel: np.ndarray,
    p0: float,
    v0: float,
    area: float,
    mass: float,
    gas_mass: float,
    gamma: float,
    p_ahead: float = 0.0,
) -> np.ndarray:
    """The piston's velocity after ``travel`` [m] in Lagrange's approximation [m/s] (module
    docstring): (M + m_gas / 3) v^2 / 2 = (p0 V0 - p V) / (gamma - 1) - p_ahead A x with
    p V^gamma = p0 V0^gamma and V = V0 + A x."""
    x = np.asarray(travel, dtype=float)
    volume = v0 + area * x
    pressure = p0 * (v0 / volume) ** gamma
    energy = (p0 * v0 - pressure * volume) / (gamma - 1.0) - p_ahead * area * x
    return np.sqrt(np.clip(2.0 * energy / (mass + gas_mass / 3.0), 0.0, None))


def _lagrange_state(config: LaunchConfig) -> dict[str, float]:
    """The problem's numbers from its config: p0, V0, bore area, piston mass, gas mass, gamma,
    c0, the chamber's length and the piston's travel to the exit."""
    air = get_gas("air")
    area = math.pi * config.tube.diameter**2 / 4.0
    p0, t0 = config.cylinder.pressure, config.cylinder.temperature
    v0 = config.tube.dead_volume
    return {
        "p0": p0,
        "v0": v0,
        "area": area,
        "mass": config.robot.mass,
        "gas_mass": p0 * v0 / (air.R * t0),
        "gamma": air.kappa,
        "c0": math.sqrt(air.kappa * air.R * t0),
        "chamber_length": v0 / area,
        "travel": config.tube.length,
        "p_ahead": config.environment.ambient_pressure or LAGRANGE_AHEAD_PRESSURE,
    }


def lagrange_exit_time(config: LaunchConfig) -> float:
    """When the piston's tail reaches the muzzle in Lagrange's approximation [s]: its equation
    of motion (M + m_gas / 3) dv/dt = (p - p_ahead) A integrated to the travel."""
    from scipy.integrate import solve_ivp

    s = _lagrange_state(config)
    inertia = s["mass"] + s["gas_mass"] / 3.0

    def rates(_t: float, y: np.ndarray) -> list[float]:
        pressure = s["p0"] * (s["v0"] / (s["v0"] + s["area"] * y[0])) ** s["gamma"]
        return [y[1], (pressure - s["p_ahead"]) * s["area"] / inertia]

    def out(_t: float, y: np.ndarray) -> float:
        return y[0] - s["travel"]

    out.terminal = True  # type: ignore[attr-defined]
    solved = solve_ivp(rates, (0.0, 10.0), [0.0, 0.0], events=out, rtol=1e-10, atol=1e-12)
    return float(solved.t_events[0][0])


def write_lagrange_case(case: str | Path, config: LaunchConfig | None = None, **setup: Any) -> Any:
    """Write the Lagrange problem's CFD case (``setup``: options of
    :func:`pneulaunch.cfd.case.write_case`, e.g. ``resolution``): the chamber charged to the
    config's cylinder pressure behind a closed breech, the piston free from t = 0, steps of at
    most ``LAGRANGE_MAX_STEP``, to 1.3 x Lagrange's exit time."""
    from pneulaunch.cfd.case import Charge, write_case

    config = config or lagrange_config()
    charge = Charge(config.cylinder.pressure, 1.3 * lagrange_exit_time(config))
    setup = {"max_delta_t": LAGRANGE_MAX_STEP, "allow_unchoked": True} | setup
    return write_case(config, case, charge=charge, **setup)


def lagrange_comparison(case: str | Path) -> dict[str, Any]:
    """The CFD run of a Lagrange case against both references: the face pressure (the flow's
    force on the piston over the bore, plus the pressure ahead) against the simple wave while
    it holds, and the exit velocity against Lagrange's approximation; with the histories."""
    from pneulaunch.cfd.metadata import CONFIG_FILE
    from pneulaunch.cfd.post import read_launch
    from pneulaunch.config import load_config

    case = Path(case)
    config = load_config(case / CONFIG_FILE)
    s = _lagrange_state(config)
    launch = read_launch(case)
    t, v, x = launch.time, launch.velocity, launch.displacement
    face = launch.force / s["area"] + s["p_ahead"]
    wave = simple_wave_pressure(v, s["p0"], s["c0"], s["gamma"])
    window = t <= reflection_time(s["chamber_length"], s["c0"], s["gamma"], float(np.max(v)))
    window &= t > 2.0 * (t[1] - t[0]) if len(t) > 1 else window  # the first steps: the start-up
    deviation = face[window] / wave[window] - 1.0
    exit_ = launch.exit()
    reference = lagrange_velocity(
        np.array([s["travel"]]),
        s["p0"],
        s["v0"],
        s["area"],
        s["mass"],
        s["gas_mass"],
        s["gamma"],
        s["p_ahead"],
    )[0]
    return {
        "p0_pa": s["p0"],
        "c0_m_s": s["c0"],
        "gas_to_piston_mass": s["gas_mass"] / s["mass"],
        "reflection_time_s": float(
            reflection_time(s["chamber_length"], s["c0"], s["gamma"], float(np.max(v)))
        ),
        "simple_wave_points": int(window.sum()),
        "simple_wave_largest_deviation": float(deviation[np.argmax(np.abs(deviation))])
        if window.any()
        else None,
        "simple_wave_rms_deviation": float(np.sqrt(np.mean(deviation**2))) if window.any() else None,
        "exit_velocity_m_s": exit_[1] if exit_ else None,
        "lagrange_exit_velocity_m_s": float(reference),
        "exit_velocity_error": exit_[1] / reference - 1.0 if exit_ else None,
        "histories": {
            "time": t,
            "velocity": v,
            "displacement": x,
            "face_pressure": face,
            "simple_wave": wave,
        },
    }
