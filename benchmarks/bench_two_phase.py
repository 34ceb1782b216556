"""What the two-phase tube costs (issue 23, item 3): the batch solver per design, CO2 launches.

The cartridge and the buoy bottle of issue 23 (their tubes go wet, and the cartridge's deposits
dry ice), and two CO2 launches whose tube stays a gas, where the vapour-only tube of before issue
23 completes too: the minirobot from a 2 L bottle of 1.3 kg, and the cartridge with isothermal
walls. Each case over designs around it (the cylinder's fill mass +-5 %), the median of repeats,
with the outcome, the right-hand-side evaluations a design and how far the tube's charge
condensed. Run it on two versions to compare (``--src`` puts another checkout's src/ first):

    .venv/bin/python benchmarks/bench_two_phase.py --json results/two-phase.json
    git worktree add /tmp/before da421ac
    PNEULAUNCH_CACHE_DIR=/tmp/cache-before \\
        .venv/bin/python benchmarks/bench_two_phase.py --src /tmp/before/src

Prints medians measured in this one run (compare ratios, not figures across machines).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

CO2 = {"gas": "carbon_dioxide", "gas_model": "real"}
CARTRIDGE = {
    "cylinder": {**CO2, "volume": "17 mL", "fill_mass": "12 g"},
    "valve": {"area": "8 mm^2", "opening_time": "1 ms", "opening_law": "linear"},
    "tube": {"diameter": "13 mm", "length": "0.3 m", "dead_volume": "1 mL"},
    "robot": {"diameter": "13 mm", "length": "30 mm", "mass": "1 g", "seal_friction": "2 N"},
    "environment": {"medium": "air"},
}
BUOY = {
    "cylinder": {**CO2, "volume": "0.5 L", "fill_mass": "300 g"},
    "valve": {"area": "1 cm^2", "opening_time": "10 ms"},
    "tube": {"diameter": "110 mm", "length": "1.2 m", "dead_volume": "0.5 L"},
    "robot": {"diameter": "105 mm", "length": "0.5 m", "mass": "3 kg", "seal_friction": "20 N"},
    "environment": {"medium": "water", "depth": "50 m"},
}
CASES = {
    "cartridge, 1 g dart (wet, dry ice)": (CARTRIDGE, []),
    "buoy bottle, 50 m (wet)": (BUOY, []),
    "cartridge, isothermal walls (gas)": (CARTRIDGE, ["heat_transfer.model=isothermal"]),
    "minirobot, 2 L bottle of 1.3 kg (gas)": (
        "minirobot",
        [
            "cylinder.gas=carbon_dioxide",
            "cylinder.gas_model=real",
            "cylinder.volume=2 L",
            "cylinder.fill_mass=1.3 kg",
        ],
    ),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--designs", type=int, default=32)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--src", type=Path, help="another checkout's src/ to measure")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    if args.src:
        sys.path.insert(0, str(args.src.resolve()))
    import numpy as np

    import pneulaunch
    from pneulaunch.designs import simulate_batch

    print(f"pneulaunch from {Path(pneulaunch.__file__).parent}")
    rows = []
    for name, (case, overrides) in CASES.items():
        if isinstance(case, str):
            config = pneulaunch.load_config(preset=case, overrides=overrides)
        else:
            config = pneulaunch.load_config(case, overrides=overrides)
        mass = config.cylinder.fill_mass
        designs = {"cylinder.fill_mass": np.linspace(0.95 * mass, 1.05 * mass, args.designs)}
        simulate_batch(config, designs)  # compile or load
        times = []
        for _ in range(args.repeat):
            started = time.perf_counter()
            frame = simulate_batch(config, designs).to_dataframe()
            times.append(time.perf_counter() - started)
        per_design = float(np.median(times)) / args.designs
        outcomes = frame["outcome"].value_counts().to_dict()
        row = {
            "case": name,
            "ms_per_design": per_design * 1e3,
            "outcomes": {str(k): int(v) for k, v in outcomes.items()},
            "rhs_evaluations_median": float(frame["rhs_evaluations"].median()),
            "exit_velocity_median_m_s": float(frame["exit_velocity_m_s"].median()),
        }
        rows.append(row)
        print(
            f"{name:40s} {row['ms_per_design']:7.3f} ms/design  {row['rhs_evaluations_median']:7.0f} evals  "
            f"v_exit {row['exit_velocity_median_m_s']:8.3f} m/s  {row['outcomes']}",
            flush=True,
        )
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
