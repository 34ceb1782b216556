"""How the unstated inputs of the `minirobot` presets were found (see docs/physics.md).

The paper gives the optimized design (Table 2) and its figures (exit 0.200 s, 12 m/s, peak
tube pressure 0.48 MPa, cylinder 1.80 MPa at exit) but not the depth, the dead volume, the seal
friction or the drag coefficient. With the other unstated values fixed by reasoning (robot mass,
discharge and gap coefficients, friction coefficient: see the preset), those four are solved
for so that the model reproduces the four figures: a square system, solved by
scipy.optimize.least_squares on the relative errors.

The pre-optimization design is given only by its 2.5 MPa cylinder pressure. Keeping the
launcher (tube, robot, environment) of the optimized preset, its cylinder volume, valve opening
time and area are fitted, within the bounds of Table 1, to its figures (0.202 s, 12.33 m/s,
0.50 MPa, 2.36 MPa at the end of the launch): four figures, three unknowns, least squares.

Run: python scripts/fit_minirobot.py   (about a minute)
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

import pneulaunch
from pneulaunch.config import apply_overrides
from pneulaunch.presets import preset_data

OPTIMIZED_TARGETS = {
    "exit_time_s": 0.200,
    "exit_velocity_m_s": 12.0,
    "peak_tube_pressure_pa": 0.48e6,
    "cylinder_pressure_at_exit_pa": 1.80e6,
}
PREOPT_TARGETS = {
    "exit_time_s": 0.202,
    "exit_velocity_m_s": 12.33,
    "peak_tube_pressure_pa": 0.50e6,
    "cylinder_pressure_at_exit_pa": 2.36e6,
}
# label, config key, initial guess, lower, upper (SI)
OPTIMIZED_UNKNOWNS = [
    ("depth", "environment.depth", 14.0, 0.0, 100.0),
    ("dead volume", "tube.dead_volume", 12e-3, 2e-4, 3e-2),
    ("seal friction", "robot.seal_friction", 1000.0, 0.0, 5000.0),
    ("drag coefficient", "robot.drag_coefficient", 0.4, 0.05, 3.0),
]
PREOPT_UNKNOWNS = [  # Table 1 bounds
    ("cylinder volume", "cylinder.volume", 40e-3, 20e-3, 50e-3),
    ("valve opening time", "valve.opening_time", 0.04, 0.02, 0.05),
    ("valve area", "valve.area", 1.0e-4, 1.96625e-5, 1.76625e-4),
]


def residuals(x: np.ndarray, base: dict, unknowns: list, targets: dict) -> np.ndarray:
    overrides = [f"{key}={float(value)!r}" for (_, key, *_), value in zip(unknowns, x, strict=True)]
    result = pneulaunch.simulate(pneulaunch.load_config(apply_overrides(base, overrides)))
    if not result.exited:
        return np.full(len(targets), 10.0)
    return np.array([result.summary[k] / v - 1.0 for k, v in targets.items()])


def fit(base: dict, unknowns: list, targets: dict) -> None:
    x0 = np.array([u[2] for u in unknowns])
    bounds = (np.array([u[3] for u in unknowns]), np.array([u[4] for u in unknowns]))
    solution = least_squares(
        residuals, x0, bounds=bounds, args=(base, unknowns, targets), x_scale=x0, diff_step=1e-5
    )
    for (label, key, *_), value in zip(unknowns, solution.x, strict=True):
        print(f"  {label:20s} {key:28s} = {value:.6g}")
    for (name, target), error in zip(targets.items(), solution.fun, strict=True):
        print(f"  {name:30s} target {target:<8.4g} relative error {error:+.2e}")


def main() -> None:
    print("minirobot (Table 2 design): unstated launcher inputs")
    fit(preset_data("minirobot"), OPTIMIZED_UNKNOWNS, OPTIMIZED_TARGETS)
    print("minirobot-preopt (2.5 MPa design): unstated design values")
    fit(preset_data("minirobot-preopt"), PREOPT_UNKNOWNS, PREOPT_TARGETS)


if __name__ == "__main__":
    main()
