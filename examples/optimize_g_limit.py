"""Optimize for the fastest exit under a g-limit, with the launch depth as a fifth variable.

Shows the Python API of the optimizer: any numeric config key as a design variable, a
constraint handled by feasibility rules, another objective, and the comparison plot.

Run: .venv/bin/python examples/optimize_g_limit.py [OUTPUT_DIR]
"""

from __future__ import annotations

import sys

import pneulaunch
from pneulaunch.optimize import optimize


def main(output: str = "results/g-limit") -> None:
    data = pneulaunch.load_config(preset="minirobot").to_dict()
    data["optimize"]["objective"] = "max_exit_velocity"
    data["optimize"]["constraints"] = {"max_acceleration": "15 g_0"}  # 147 m/s^2
    data["optimize"]["variables"]["environment.depth"] = ["5 m", "30 m"]
    config = pneulaunch.load_config(data)
    result = optimize(config, generations=150, seed=1)
    print(f"fastest exit within 15 g: {result.summary['exit_velocity_m_s']:.3f} m/s")
    print(f"peak acceleration {result.summary['peak_acceleration_m_s2']:.1f} m/s^2 (limit 147.1)")
    for key, value in result.best.items():
        print(f"  {key:22s} {value:.6g} {pneulaunch.config.unit_of(key)}")
    paths = result.save(output)
    print(f"wrote {paths['comparison_plot']} and {paths['convergence_plot']}")


if __name__ == "__main__":
    main(*sys.argv[1:])
