"""The figures of several CFD runs side by side, for studies of one setting at a time (cost
levers, the 6-DOF coupling, the open gap): ``runs.json`` (each run's `cfd post` summary, cost,
solver health and verification) and ``<name>.csv`` (time, displacement, velocity,
acceleration, flow force; SI units in the header), and ``runs.png`` (velocity and acceleration).

Run: python scripts/cfd_runs_table.py OUT CASE=NAME [CASE=NAME ...]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from pneulaunch.cfd.post import read_launch
from pneulaunch.cfd.report import post_summary
from pneulaunch.summary import json_safe

ROWS = 2000  # rows kept of each time series


def main(out: str, *cases: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pneulaunch.plotting import save_figure

    out_path = Path(out)
    out_path.mkdir(parents=True, exist_ok=True)
    table = {}
    starts = []
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, layout="constrained")
    for item in cases:
        folder, _, name = item.partition("=")
        name = name or Path(folder).name
        launch = read_launch(folder)
        summary = post_summary(folder, launch)
        summary["verification"].pop("mesh_initial", None)
        forces = summary["verification"].get("force_decomposition") or {}
        forces.pop("drag_coefficient_by_travel", None)
        table[name] = summary
        n = len(launch.time)
        index = np.unique(np.linspace(0, n - 1, min(n, ROWS)).astype(int))
        columns = {
            "time [s]": launch.time,
            "displacement [m]": launch.displacement,
            "velocity [m/s]": launch.velocity,
            "acceleration [m/s^2]": launch.acceleration,
            "flow_force [N]": launch.force,
        }
        data = np.column_stack([values[index] for values in columns.values()])
        np.savetxt(
            out_path / f"{name}.csv", data, delimiter=",", header=",".join(columns), comments="", fmt="%.8g"
        )
        starts.append(launch.start_time() or 0.0)
        top.plot(launch.time, launch.velocity, label=name)
        bottom.plot(launch.time, launch.acceleration, label=name, lw=0.8)
    top.set_xlim(left=max(0.0, min(starts) - 0.005))
    top.set_ylabel("velocity [m/s]")
    bottom.set_ylabel("acceleration [m/s^2]")
    bottom.set_xlabel("time [s]")
    top.legend(fontsize="small")
    save_figure(fig, out_path / "runs.png", dpi=110)
    (out_path / "runs.json").write_text(json.dumps(json_safe(table), indent=2, allow_nan=False) + "\n")
    print(
        json.dumps(
            json_safe(
                {
                    k: {
                        kk: v.get(kk)
                        for kk in ("exit_time_s", "exit_velocity_m_s", "start_time_s", "cpu_time_s")
                    }
                    for k, v in table.items()
                }
            ),
            indent=1,
        )
    )


if __name__ == "__main__":
    main(*sys.argv[1:])
