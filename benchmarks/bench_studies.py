"""What a study costs (issue 15), and how its time scales with designs and workers.

1. The issue's goal: Sobol' over the four Table 1 variables with 8,192 base samples (81,920
   designs) within 15 s on this 2-core machine, end to end (sampling, evaluation, analysis of
   four outputs with bootstrap intervals), local executor.
2. Scaling: the evaluation of N random designs (the batch solver's validation envelope) for
   N = 1e3, 1e4, 8e4, on the local executor with 1 and 2 kernel threads and on a dask
   LocalCluster of 1 and 2 single-threaded workers; per design [us].

Run: .venv/bin/python benchmarks/bench_studies.py [--repeat R] [--quick]
Prints medians measured in this one run (compare the ratios, not the figures across machines).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numba
from _common import random_designs

import pneulaunch
from pneulaunch.config import TABLE_1_VARIABLES
from pneulaunch.studies import executing, parse_range
from pneulaunch.studies.executor import evaluate
from pneulaunch.studies.sensitivity import sensitivity


def sobol_goal(config, repeat: int) -> None:
    ranges = [
        parse_range("--vary", f"{k}={lo}:{hi}", config, grid=False)
        for k, (lo, hi) in TABLE_1_VARIABLES.items()
    ]
    times = []
    with executing(config) as ex:
        for _ in range(repeat):
            start = time.perf_counter()
            result = sensitivity(config, ranges, samples=8192, seed=0, executor=ex)
            times.append(time.perf_counter() - start)
    print(
        f"Sobol' 4 inputs x 8192 base samples = {len(result.table)} designs: "
        f"median {statistics.median(times):.2f} s end to end "
        f"(min {min(times):.2f}, max {max(times):.2f}; goal 15 s)"
    )


def scaling(config, repeat: int, sizes: list[int]) -> None:
    print(f"\n{'designs':>8s} {'executor':>22s} {'median [s]':>11s} {'us/design':>10s}")
    for n in sizes:
        designs = random_designs(n, seed=1)
        for name, workers in (("local", 1), ("local", 2), ("dask", 1), ("dask", 2)):
            if name == "local":
                numba.set_num_threads(workers)
            with executing(config, name, workers=workers if name == "dask" else None) as ex:
                evaluate(config, random_designs(200, seed=2), ex)  # workers load the kernel
                times = []
                for _ in range(repeat):
                    start = time.perf_counter()
                    evaluate(config, designs, ex)
                    times.append(time.perf_counter() - start)
            numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
            label = f"{name}, {workers} {'thread' if name == 'local' else 'worker'}{'s' * (workers > 1)}"
            median = statistics.median(times)
            print(f"{n:8d} {label:>22s} {median:11.3f} {median / n * 1e6:10.1f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="sizes 1e3 and 1e4 only")
    args = parser.parse_args()
    config = pneulaunch.load_config(preset="minirobot")
    sobol_goal(config, args.repeat)
    scaling(config, args.repeat, [1_000, 10_000] if args.quick else [1_000, 10_000, 80_000])


if __name__ == "__main__":
    main()
