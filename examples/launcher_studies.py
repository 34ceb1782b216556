"""Studies of the minirobot launcher from the Python API: the best barrel, which inputs matter,
how sure the exit velocity is, and how many shots one cylinder gives.

Run: .venv/bin/python examples/launcher_studies.py [OUT_DIR]   (default: results/studies)
Writes each study's CSV, JSON and plots into OUT_DIR/<study>.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pneulaunch
from pneulaunch.studies import executing, parse_distribution, parse_range, sweep
from pneulaunch.studies.salvo import salvo
from pneulaunch.studies.sensitivity import sensitivity
from pneulaunch.studies.uncertainty import uncertainty

out = Path(sys.argv[1] if len(sys.argv) > 1 else "results/studies")
config = pneulaunch.load_config(preset="minirobot")

with executing(config) as ex:  # executing(config, "dask") runs the same on a dask cluster
    barrel = sweep(
        config, [parse_range("--vary", "tube.length=0.4 m:2.4 m:21", config, grid=True)], executor=ex
    )
    best = barrel.to_dict()
    too_long = barrel.table.loc[barrel.table["velocity_peaks_in_tube"], "tube.length"]
    print(
        f"best barrel: {best['optimum']['design']['tube.length']:.2f} m "
        f"({best['optimum']['exit_velocity_m_s']:.3f} m/s); too long from {too_long.min():.2f} m"
    )

    ranges = [
        parse_range("--vary", text, config, grid=False)
        for text in (
            "cylinder.pressure=1.5 MPa:3 MPa",
            "valve.area=2e-5:1.8e-4",
            "robot.seal_friction=800 N:1300 N",
        )
    ]
    indices = sensitivity(config, ranges, samples=1024, seed=0, executor=ex)
    for key, values in indices.indices["exit_velocity_m_s"].items():
        print(f"exit velocity  S1 {values['S1']:6.3f}  ST {values['ST']:6.3f}  {key}")

    doubt = uncertainty(
        config,
        [parse_distribution("--dist", "cylinder.pressure=normal(2 MPa, 0.05 MPa)"),
         parse_distribution("--dist", "robot.seal_friction=uniform(900 N, 1200 N)")],
        samples=1024, seed=0, histories=32, executor=ex,
    )  # fmt: skip
    p = doubt.percentiles["exit_velocity_m_s"]
    print(
        f"exit velocity p5 {p['p5']:.3f}  p50 {p['p50']:.3f}  p95 {p['p95']:.3f} m/s; "
        f"exits {doubt.exit_share():.0%}"
    )

shots = salvo(config, 12, warm_up=True)
reached = shots.to_dict()["reaching_design_velocity"]
print(f"salvo: {reached} of {len(shots.launches)} launches reach 10 m/s ({shots.stopped or 'all exited'})")

for name, result in (("barrel", barrel), ("sensitivity", indices), ("uncertainty", doubt), ("salvo", shots)):
    result.save(out / name)
print(f"wrote {out}")
