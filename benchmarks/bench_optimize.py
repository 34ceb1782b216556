"""Wall time of the paper's optimization (50 particles x 500 generations, PSO) and of its parts.

Run: .venv/bin/python benchmarks/bench_optimize.py [--repeat 3]
Prints, in one run: the kernel load time (compiled code cached on disk), the batch cost per
design in the swarm's populations, the in-process optimization time, and the CLI end to end
(`pneulaunch optimize --json`, a fresh process: imports, cache load, PSO, reference runs).
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import time

import pneulaunch
from pneulaunch.designs import warm_up
from pneulaunch.optimize import optimize


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    started = time.perf_counter()
    config = pneulaunch.load_config(preset="minirobot")
    load = warm_up(config)
    runs = []
    for _ in range(args.repeat):
        result = optimize(config)
        runs.append(result.wall_time_s)
    print(f"kernel load from the on-disk cache: {load:.2f} s (first in this process)")
    median = statistics.median(runs)
    per_design = median / result.evaluations * 1e6
    print(
        f"PSO 50 x 500 in-process: median {median:.2f} s over {args.repeat} runs "
        f"({result.evaluations} evaluations, {per_design:.1f} us each, "
        "reference runs of the start and the optimum included)"
    )
    print(f"  optimum: {result.best}, objective {result.objective:.6g}")
    print(f"in-process total including imports of this script: {time.perf_counter() - started:.2f} s")
    exe = shutil.which("pneulaunch") or f"{sys.prefix}/bin/pneulaunch"
    times = []
    for _ in range(args.repeat):
        start = time.perf_counter()
        subprocess.run([exe, "optimize", "--json"], capture_output=True, check=True)
        times.append(time.perf_counter() - start)
    print(f"CLI `pneulaunch optimize --json` end to end: median {statistics.median(times):.2f} s "
          f"(min {min(times):.2f}, max {max(times):.2f})")  # fmt: skip


if __name__ == "__main__":
    main()
