"""What the gas-dynamic air ahead costs (issue 13): batch and reference solver, column against
gas_dynamic, on the air bench launcher.

Run: .venv/bin/python benchmarks/bench_ahead.py [--designs N] [--repeat R]
Prints medians measured in this one run (compare the ratio, not the figures across machines).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from _common import median

import pneulaunch
from pneulaunch.designs import simulate_batch

BENCH = Path(__file__).resolve().parents[1] / "examples" / "air_bench_launcher.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--designs", type=int, default=200)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    designs = {"cylinder.pressure": np.linspace(6e5, 1e6, args.designs)}
    rows = {}
    for model in ("column", "gas_dynamic"):
        config = pneulaunch.load_config(BENCH, overrides=[f"environment.ahead_model={model}"])
        simulate_batch(config, designs)  # compile
        batch = median(lambda config=config: simulate_batch(config, designs), args.repeat) / args.designs
        pneulaunch.simulate(config)
        reference = median(lambda config=config: pneulaunch.simulate(config), args.repeat)
        rows[model] = (batch, reference)
        print(f"{model:12s} batch {batch * 1e3:8.3f} ms/design   reference {reference:6.3f} s")
    print(
        f"gas_dynamic / column: batch {rows['gas_dynamic'][0] / rows['column'][0]:.0f}x, "
        f"reference {rows['gas_dynamic'][1] / rows['column'][1]:.1f}x"
    )


if __name__ == "__main__":
    main()
