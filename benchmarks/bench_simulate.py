"""Wall time of one `simulate`: in-process (per solver method) and the CLI end to end.

Run: .venv/bin/python benchmarks/bench_simulate.py [--repeat N]
Prints medians (and the spread) measured in this one run; timings on a shared machine are
noisy, so compare ratios within one run rather than figures across runs.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import time

import pneulaunch
from pneulaunch.config import apply_overrides
from pneulaunch.presets import preset_data


def median_time(function, repeat: int) -> tuple[float, float, float]:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times), max(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=21)
    args = parser.parse_args()

    rows = []
    base = preset_data("minirobot")
    pneulaunch.simulate(pneulaunch.load_config(base))  # warm up: imports, pint registry
    for method in ("LSODA", "DOP853", "RK45", "Radau"):
        config = pneulaunch.load_config(apply_overrides(base, [f"solver.method='{method}'"]))
        result = pneulaunch.simulate(config)
        stats = median_time(lambda c=config: pneulaunch.simulate(c), args.repeat)
        rows.append((f"simulate() in-process, {method}", *stats, result.solver["rhs_evaluations"]))
    stats = median_time(lambda: pneulaunch.load_config(preset="minirobot"), args.repeat)
    rows.append(("load_config(preset) in-process", *stats, None))

    exe = shutil.which("pneulaunch") or f"{sys.prefix}/bin/pneulaunch"
    for label, argv in (
        ("CLI: pneulaunch simulate --json", [exe, "simulate", "--json"]),
        ("CLI: pneulaunch --help", [exe, "--help"]),
        ("CLI: python -c 'import pneulaunch'", [sys.executable, "-c", "import pneulaunch"]),
    ):
        repeat = max(5, args.repeat // 3)
        stats = median_time(lambda a=argv: subprocess.run(a, capture_output=True, check=True), repeat)
        rows.append((label, *stats, None))

    print(f"{'what':42s} {'median':>10s} {'min':>10s} {'max':>10s} {'rhs evals':>10s}")
    for label, med, low, high, evals in rows:
        print(
            f"{label:42s} {med * 1e3:8.1f} ms {low * 1e3:8.1f} ms {high * 1e3:8.1f} ms "
            f"{'' if evals is None else evals:>10}"
        )


if __name__ == "__main__":
    main()
