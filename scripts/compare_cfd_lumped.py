"""Compare a CFD run (prescribed motion) with the lumped model: the pressure behind the robot.

With the robot following the lumped displacement, the CFD's gas pressure in the breech chamber
checks the lumped model's 0-D tube gas (eqs. 11-17) under the same kinematics. Writes a CSV
(units in the header), a plot, phase images and a JSON of figures into OUT.

Run: python scripts/compare_cfd_lumped.py CASE OUT
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

import pneulaunch
from pneulaunch.cfd.images import is_time_folder, phase_figure
from pneulaunch.cfd.post import read_launch
from pneulaunch.plotting import save_figure


def main(case: str, out: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    case_path, out_path = Path(case), Path(out)
    out_path.mkdir(parents=True, exist_ok=True)
    config = pneulaunch.load_config(case_path / "pneulaunch-config.toml")
    lumped = pneulaunch.simulate(config)
    cfd = read_launch(case_path)
    t = cfd.chamber_time
    p_cfd = cfd.chamber_pressure
    p_lumped = np.interp(t, lumped["time"], lumped["tube_pressure"])
    step = max(1, len(t) // 2000)
    header = "time [s],cfd_chamber_pressure [Pa],lumped_tube_pressure [Pa]"
    rows = np.column_stack([t, p_cfd, p_lumped])[::step]
    np.savetxt(out_path / "pressure.csv", rows, delimiter=",", header=header, comments="", fmt="%.8g")
    figures = {
        "simulated_time_s": float(t[-1]),
        "cfd_peak_chamber_pressure_pa": float(p_cfd.max()),
        "lumped_peak_tube_pressure_pa": float(lumped.summary["peak_tube_pressure_pa"]),
        "max_abs_difference_pa": float(np.max(np.abs(p_cfd - p_lumped))),
        "rms_difference_pa": float(np.sqrt(np.mean((p_cfd - p_lumped) ** 2))),
        "motion": cfd.motion,
    }
    (out_path / "figures.json").write_text(json.dumps(figures, indent=2) + "\n")
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    ax.plot(t, p_cfd / 1e6, label="CFD: gas in the breech chamber")
    ax.plot(lumped["time"], lumped["tube_pressure"] / 1e6, "--", label="lumped model: tube gas")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("pressure (abs.) [MPa]")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(f"{config.name}: pressure behind the robot, robot on the lumped kinematics")
    save_figure(fig, out_path / "pressure.png")
    times = sorted(
        (p.name for p in case_path.iterdir() if is_time_folder(p.name) and float(p.name) > 0), key=float
    )
    if times:
        picks = [times[int(k)] for k in np.linspace(0, len(times) - 1, min(4, len(times)))]
        save_figure(
            phase_figure(case_path, picks, x_range=(-0.3, 1.6), r_max=0.2), out_path / "phase.png", dpi=110
        )
    print(json.dumps(figures, indent=2))


if __name__ == "__main__":
    main(*sys.argv[1:])
