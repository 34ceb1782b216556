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
from pneulaunch.designs import simulate_batch

CASES = {
    "air 2 MPa": ["cylinder.pressure=2 MPa"],
    "air 20 MPa": ["cylinder.pressure=20 MPa"],
    "CO2 two-phase": ["cylinder.gas=carbon_dioxide", "cylinder.volume=2 L", "cylinder.fill_mass=1.3 kg"],
}


def timed(function) -> float:
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--designs", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    designs = {"valve.area": np.linspace(5e-5, 2e-4, args.designs)}
    print(
        f"{args.designs} designs; ideal and real alternate, medians of {args.repeat} (the ratio's: of pairs)"
    )
    header = ("ideal [ms]", "real [ms]", "ratio", "ref ideal [s]", "ref real [s]")
    print(f"{'case':15s} " + " ".join(f"{h:>13s}" for h in header))
    for name, overrides in CASES.items():
        configs = [
            pneulaunch.load_config(preset="minirobot", overrides=[*overrides, f"cylinder.gas_model={model}"])
            for model in ("ideal", "real")
        ]
        for config in configs:  # compile, and load the table
            simulate_batch(config, designs)
            pneulaunch.simulate(config)
        pairs = [
            [timed(lambda c=c: simulate_batch(c, designs)) / args.designs for c in configs]
            for _ in range(args.repeat)
        ]
        reference = [[timed(lambda c=c: pneulaunch.simulate(c)) for c in configs] for _ in range(3)]
        ideal, real = (statistics.median(p[k] for p in pairs) for k in (0, 1))
        ratio = statistics.median(p[1] / p[0] for p in pairs)
        ref_ideal, ref_real = (statistics.median(r[k] for r in reference) for k in (0, 1))
        figures = (
            f"{ideal * 1e3:.3f}",
            f"{real * 1e3:.3f}",
            f"{ratio:.2f}",
            f"{ref_ideal:.3f}",
            f"{ref_real:.3f}",
        )
        print(f"{name:15s} " + " ".join(f"{f:>13s}" for f in figures))


if __name__ == "__main__":
    main()
