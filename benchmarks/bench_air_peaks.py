"""Peaks of gas-dynamic air launches, batch against reference against the histories (issue 23,
item 1): random designs around the issue's air launcher (10 L at 8 barg, a 1 inch valve, a
60 mm x 1.5 m barrel), each run by both solvers with ``environment.ahead_model = "gas_dynamic"``.

For every design: the batch solver's peak acceleration and tube pressure against the reference's,
and the reference's summary peak against the maximum of its dense history sampled every 5 us.
Reports the largest and median relative differences and the designs beyond 0.5 %.

Run: .venv/bin/python benchmarks/bench_air_peaks.py [--designs N] [--seed S] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from _common import design_config, random_designs
from rich.progress import track

import pneulaunch
from pneulaunch.designs import simulate_batch

LAUNCHER = {
    "cylinder": {"pressure": "8 barg", "volume": "10 L", "gas": "air"},
    "valve": {"area": "506.7 mm^2", "opening_time": "10 ms", "discharge_coefficient": 0.6},
    "tube": {"diameter": "60 mm", "length": "1.5 m", "dead_volume": "0.2 L"},
    "robot": {"diameter": "60 mm", "length": "80 mm", "mass": "200 g", "seal_friction": "20 N"},
    "environment": {"medium": "air", "ahead_model": "gas_dynamic"},
    "solver": {"output_interval": "5 us"},
}
BOUNDS = {  # SI
    "cylinder.pressure": (3e5, 1.2e6),
    "valve.area": (1e-4, 1e-3),
    "valve.opening_time": (1e-3, 2e-2),
    "robot.mass": (0.05, 0.5),
    "robot.seal_friction": (5.0, 50.0),
    "tube.length": (0.5, 2.0),
}
PEAKS = {"peak_acceleration_m_s2": "acceleration", "peak_tube_pressure_pa": "tube_pressure"}
TOLERANCE = 5e-3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--designs", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=23)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    config = pneulaunch.load_config(LAUNCHER)
    designs = random_designs(args.designs, args.seed, BOUNDS)
    batch = simulate_batch(config, designs).to_dataframe()
    data = config.to_dict()
    rows = []
    for i in track(range(args.designs), description="reference runs"):
        result = pneulaunch.simulate(design_config(data, designs, i))
        row = {"design": i, "outcome": str(result.outcome), "batch_outcome": str(batch["outcome"].iloc[i])}
        for key, history in PEAKS.items():
            reference = float(result.summary[key])
            row[key] = reference
            row[f"{key}_batch"] = float(batch[key].iloc[i])
            row[f"{key}_history"] = float(np.max(result.histories[history]))
        rows.append(row)
    report = {"designs": args.designs, "seed": args.seed, "bounds": BOUNDS}
    report["outcome_mismatches"] = sum(r["outcome"] != r["batch_outcome"] for r in rows)
    for key in PEAKS:
        for against in ("batch", "history"):
            errors = np.array([r[f"{key}_{against}"] / r[key] - 1.0 for r in rows])
            worst = int(np.argmax(np.abs(errors)))
            report[f"{key}: {against}"] = {
                "max_abs_rel": float(np.max(np.abs(errors))),
                "median_abs_rel": float(np.median(np.abs(errors))),
                "beyond_0.5%": int(np.sum(np.abs(errors) > TOLERANCE)),
                "worst_design": worst,
            }
            largest, middle = np.max(np.abs(errors)), np.median(np.abs(errors))
            beyond = np.sum(np.abs(errors) > TOLERANCE)
            print(f"{key:24s} {against:8s} max {largest:.2e}  median {middle:.2e}  beyond 0.5 %: {beyond}")
    print(f"outcome mismatches: {report['outcome_mismatches']} of {args.designs}")
    if args.json:
        args.json.write_text(json.dumps({"report": report, "rows": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
