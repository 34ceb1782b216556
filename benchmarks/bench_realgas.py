"""What the real-gas model costs (issue 14): the batch solver per design, ideal against real, for
the same designs, and the reference solver for one run.

Three launchers: the minirobot's air at 2 MPa (a nearly ideal gas), the minirobot driven by
20 MPa air, and by a two-phase 2 L CO2 bottle (1.3 kg of CO2, mostly liquid); each over a
sweep of the valve area. The goal (issue 14): the real gas within 3x the ideal one per design.

Run: .venv/bin/python benchmarks/bench_realgas.py [--designs N] [--repeat R]
Prints medians measured in this one run (compare the ratios, not the figures across machines).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import pneulaunch
from pneulaunch.solvers.batch import simulate_batch

CASES = {
    "air 2 MPa": ["cylinder.pressure=2 MPa"],
    "air 20 MPa": ["cylinder.pressure=20 MPa"],
    "CO2 two-phase": ["cylinder.gas=carbon_dioxide", "cylinder.volume=2 L", "cylinder.fill_mass=1.3 kg"],
}


def median(function, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--designs", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    designs = {"valve.area": np.linspace(5e-5, 2e-4, args.designs)}
    print(f"{args.designs} designs, median of {args.repeat}; batch per design, reference per run")
    print(f"{'case':15s} {'ideal [ms]':>11s} {'real [ms]':>10s} {'ratio':>6s} {'ref ideal [s]':>14s} {'ref real [s]':>13s}")
    for name, overrides in CASES.items():
        row = []
        for model in ("ideal", "real"):
            config = pneulaunch.load_config(preset="minirobot", overrides=[*overrides, f"cylinder.gas_model={model}"])
            simulate_batch(config, designs)  # compile, and load the table
            row.append(median(lambda config=config: simulate_batch(config, designs), args.repeat) / args.designs)
            pneulaunch.simulate(config)
            row.append(median(lambda config=config: pneulaunch.simulate(config), max(1, args.repeat // 2)))
        ideal, ref_ideal, real, ref_real = row
        print(
            f"{name:15s} {ideal * 1e3:11.3f} {real * 1e3:10.3f} {real / ideal:6.2f} {ref_ideal:14.3f} {ref_real:13.3f}"
        )


if __name__ == "__main__":
    main()
