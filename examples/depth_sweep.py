"""Exit velocity of the minirobot launcher against launch depth, from the Python API.

Run: .venv/bin/python examples/depth_sweep.py
"""

from __future__ import annotations

import numpy as np

import pneulaunch

print(f"{'depth [m]':>10s} {'ambient [MPa]':>14s} {'outcome':>8s} {'exit [s]':>9s} {'v_exit [m/s]':>13s}")
for depth in np.arange(0.0, 41.0, 5.0):
    config = pneulaunch.load_config(preset="minirobot", overrides=[f"environment.depth={depth}"])
    result = pneulaunch.simulate(config)
    s = result.summary
    exit_time = f"{s['exit_time_s']:.4f}" if result.exited else "-"
    velocity = f"{s['exit_velocity_m_s']:.3f}" if result.exited else "-"
    ambient = s["ambient_pressure_pa"] / 1e6
    print(f"{depth:10.1f} {ambient:14.4f} {result.outcome:>8s} {exit_time:>9s} {velocity:>13s}")
