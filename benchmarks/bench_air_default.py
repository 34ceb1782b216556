"""Which model of the air ahead should be air's default (issue 23, item 2): error against cost.

Air launches from a 1 g dart to a 0.5 kg projectile, each in the three models of the air ahead
(``environment.ahead_model``): the exit velocity (or where a stalled robot stopped), the peak
acceleration, and what each costs in the reference solver (wall time, right-hand-side
evaluations) and in the batch solver (per design, over designs around the case). The error of
``column`` and ``ambient`` is taken against ``gas_dynamic``, the most complete of the three.

Run: .venv/bin/python benchmarks/bench_air_default.py [--designs N] [--repeat R] [--json FILE]
Prints medians measured in this one run (compare ratios, not figures across machines).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from _common import median

import pneulaunch
from pneulaunch.designs import simulate_batch

ROOT = Path(__file__).resolve().parents[1]
MODELS = ("column", "ambient", "gas_dynamic")
DART = {  # the dart of issue 23: 0.98 g, 13.39 mm, a 0.3048 m barrel, 18 mL, an instant valve
    "cylinder": {"pressure": "100 psig", "volume": "18 mL", "gas": "air"},
    "valve": {"area": "8.5e-6 m^2", "opening_law": "instant", "opening_time": "0 s"},
    "tube": {"diameter": "13.39 mm", "length": "0.3048 m", "dead_volume": "1 mL"},
    "robot": {"diameter": "13.39 mm", "length": "72 mm", "mass": "0.98 g", "seal_friction": "0 N"},
    "environment": {"medium": "air"},
}
LAUNCHER = {  # the air launcher of issue 23: 10 L at 8 barg, a 1 inch valve, a 60 mm x 1.5 m barrel
    "cylinder": {"pressure": "8 barg", "volume": "10 L", "gas": "air"},
    "valve": {"area": "506.7 mm^2", "opening_time": "10 ms", "discharge_coefficient": 0.6},
    "tube": {"diameter": "60 mm", "length": "1.5 m", "dead_volume": "0.2 L"},
    "robot": {"diameter": "60 mm", "length": "80 mm", "mass": "200 g", "seal_friction": "20 N"},
    "environment": {"medium": "air"},
}


def with_(base: dict, **changes: dict) -> dict:
    """``base`` with some keys of its tables changed."""
    out = {table: dict(values) for table, values in base.items()}
    for table, values in changes.items():
        out[table].update(values)
    return out


CASES = {
    "dart, 100 psig": DART,
    "dart, 25 psig (stalls)": with_(DART, cylinder={"pressure": "25 psig"}),
    "dart, 300 psig": with_(DART, cylinder={"pressure": "300 psig"}),
    "pellet, 0.5 g, 4.5 mm, 0.6 m, 150 bar": with_(
        DART,
        cylinder={"pressure": "150 bar", "volume": "30 mL"},
        valve={"area": "5 mm^2", "opening_law": "linear", "opening_time": "1 ms"},
        tube={"diameter": "4.5 mm", "length": "0.6 m", "dead_volume": "0.2 mL"},
        robot={"diameter": "4.5 mm", "length": "6 mm", "mass": "0.5 g", "seal_friction": "5 N"},
    ),
    "launcher, 200 g, 10 ms": LAUNCHER,
    "launcher, 200 g, 2 ms": with_(LAUNCHER, valve={"opening_time": "2 ms"}),
    "launcher, 20 g, 2 ms": with_(LAUNCHER, robot={"mass": "20 g"}, valve={"opening_time": "2 ms"}),
    "air bench launcher, 0.5 kg": str(ROOT / "examples" / "air_bench_launcher.toml"),
}


def figure(result) -> float:
    """The exit velocity [m/s] of a launch that exits, else where the robot stopped [m]."""
    if result.outcome == "exited":
        return float(result.summary["exit_velocity_m_s"])
    return float(result.summary["final_displacement_m"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--designs", type=int, default=32)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    rows = []
    for name, case in CASES.items():
        row = {"case": name, "models": {}}
        for model in MODELS:
            config = pneulaunch.load_config(case, overrides=[f'environment.ahead_model="{model}"'])
            result = pneulaunch.simulate(config)
            wall = median(lambda config=config: pneulaunch.simulate(config), args.repeat)
            base = config.cylinder.pressure
            designs = {"cylinder.pressure": np.linspace(0.95 * base, 1.05 * base, args.designs)}
            simulate_batch(config, designs)  # compile or load
            batch = median(lambda c=config, d=designs: simulate_batch(c, d), args.repeat) / args.designs
            row["models"][model] = {
                "outcome": result.outcome,
                "figure": figure(result),
                "peak_acceleration_m_s2": float(result.summary["peak_acceleration_m_s2"]),
                "reference_s": wall,
                "rhs_evaluations": int(result.solver["rhs_evaluations"]),
                "batch_ms_per_design": batch * 1e3,
            }
        gas = row["models"]["gas_dynamic"]
        for model in ("column", "ambient"):
            m = row["models"][model]
            m["figure_error"] = m["figure"] / gas["figure"] - 1.0
            m["peak_error"] = m["peak_acceleration_m_s2"] / gas["peak_acceleration_m_s2"] - 1.0
        row["cost_gas_dynamic_over_column"] = {
            "reference": gas["reference_s"] / row["models"]["column"]["reference_s"],
            "batch": gas["batch_ms_per_design"] / row["models"]["column"]["batch_ms_per_design"],
        }
        rows.append(row)
        c, a = row["models"]["column"], row["models"]["ambient"]
        unit = "m/s" if gas["outcome"] == "exited" else "m (stopped)"
        print(
            f"{name:40s} gas_dynamic {gas['figure']:9.4f} {unit:11s} column {c['figure_error']:+.2%} "
            f"ambient {a['figure_error']:+.2%}  peak: column {c['peak_error']:+.2%}  "
            f"cost x{row['cost_gas_dynamic_over_column']['reference']:.0f} ref, "
            f"x{row['cost_gas_dynamic_over_column']['batch']:.0f} batch",
            flush=True,
        )
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
