"""The batch (numba) path against the reference integrator, side by side in one run.

Draws random designs from wide bounds, evaluates them with both paths, and prints the
agreement (exit velocity, exit time, outcome) and the time per design of each.

Run: .venv/bin/python benchmarks/bench_batch.py [--designs 1000] [--seed 0]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _common import compare_with_reference, random_designs

import pneulaunch
from pneulaunch.designs import simulate_batch, warm_up


def compare(n: int, seed: int, law: str = "linear") -> dict[str, object]:
    base = pneulaunch.load_config(preset="minirobot", overrides=[f"valve.opening_law='{law}'"])
    return compare_with_reference(base, random_designs(n, seed))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--designs", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    base = pneulaunch.load_config(preset="minirobot")
    print(f"load/compile the kernel: {warm_up(base):.2f} s")
    # the paper's four variables only: the direct path, which the optimizer uses
    rng = np.random.default_rng(args.seed)
    paper = {
        "cylinder.pressure": rng.uniform(1.5e6, 3e6, 10_000),
        "cylinder.volume": rng.uniform(0.02, 0.05, 10_000),
        "valve.opening_time": rng.uniform(0.02, 0.05, 10_000),
        "valve.area": rng.uniform(1.96625e-5, 1.76625e-4, 10_000),
    }
    times = []
    for _ in range(5):
        start = time.perf_counter()
        simulate_batch(base, paper)
        times.append((time.perf_counter() - start) / 10_000 * 1e6)
    print(f"batch, Table 1 designs (10,000 per call): median {np.median(times):.1f} us per design")
    for law in ("linear", "cosine", "instant"):
        figures = compare(args.designs, args.seed, law)
        print(f"wide random designs, opening law {law}:")
        for key, value in figures.items():
            print(f"  {key:32s} {value if not isinstance(value, float) else f'{value:.3g}'}")


if __name__ == "__main__":
    main()
