"""Frozen lumped predictions against the coupled CFD runs made after them: data for docs/cfd.md.

``PREDICTIONS`` is a ``predictions.json`` committed (and tagged) before the runs: for each design
the lumped model's exit velocity and its velocity at 0, 0.1, 0.2 and 0.3 m past head-out (the
head at the muzzle: travel = tube length - robot length), for each resistance model. This reads
the same figures from each CFD case (``cfd setup`` + ``cfd run`` with the design's overrides)
and writes into OUT ``blind.json`` (CFD figures, each prediction's error as it came out),
``<name>.csv`` (the CFD's travel and velocity) and ``blind.png`` (velocity against travel, CFD
and the frozen models' velocities at their checkpoints).

Run: python scripts/blind_check.py PREDICTIONS OUT CASE=NAME [CASE=NAME ...]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import pneulaunch
from pneulaunch.cfd.post import read_launch
from pneulaunch.plotting import save_figure

PREFIX = "v_at_head_out_plus_"


def _checkpoints(figures: dict[str, float]) -> dict[str, float]:
    """{key: metres past head-out} of the velocity checkpoints in one model's predictions."""
    return {key: float(key[len(PREFIX) :].split("_")[0]) for key in figures if key.startswith(PREFIX)}


def main(predictions: str, out: str, *cases: str) -> None:
    frozen = json.loads(Path(predictions).read_text())["designs"]
    out_path = Path(out)
    out_path.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(1, len(cases), figsize=(5.0 * len(cases), 4.0), squeeze=False)
    report: dict[str, dict] = {}
    for ax, spec in zip(axes[0], cases, strict=True):
        folder, _, name = spec.partition("=")
        case = Path(folder)
        config = pneulaunch.load_config(case / "pneulaunch-config.toml")
        launch = read_launch(case)
        head_out = config.tube.length - config.robot.length
        exit_ = launch.exit()
        np.savetxt(
            out_path / f"{name}.csv",
            np.column_stack([launch.time, launch.displacement, launch.velocity]),
            delimiter=",",
            header="time [s],displacement [m],velocity [m/s]",
            comments="",
            fmt="%.8g",
        )
        cfd: dict[str, float | None] = {
            "exit_time_s": exit_[0] if exit_ else None,
            "exit_velocity_m_s": exit_[1] if exit_ else None,
            "start_time_s": launch.start_time(),
        }
        for key, past in _checkpoints(frozen[name]["refined"]).items():
            at = head_out + past
            reached = launch.displacement[-1] >= at
            cfd[key] = float(np.interp(at, launch.displacement, launch.velocity)) if reached else None
        errors = {
            model: {
                key: (value / cfd[key] - 1.0 if cfd.get(key) else None)
                for key, value in figures.items()
                if key.startswith(PREFIX) or key in ("exit_velocity_m_s", "exit_time_s", "start_time_s")
            }
            for model, figures in frozen[name].items()
            if isinstance(figures, dict) and model != "overrides"
        }
        report[name] = {"case": str(case), "cfd": cfd, "prediction_errors": errors}
        ax.plot(launch.displacement, launch.velocity, "k-", lw=1.2, label="coupled CFD (after)")
        for model, marker in (("refined", "o"), ("paper", "s")):
            points = _checkpoints(frozen[name][model])
            xs = [head_out + past for past in points.values()] + [config.tube.length]
            vs = [frozen[name][model][key] for key in points] + [frozen[name][model]["exit_velocity_m_s"]]
            ax.plot(xs, vs, marker, ms=5, mfc="none", label=f"lumped {model} (frozen before)")
        ax.axvline(head_out, color="0.6", lw=0.8)
        ax.text(head_out, 0.5, " head at muzzle", fontsize=7, color="0.4")
        ax.set_xlim(0.6 * head_out, config.tube.length * 1.02)
        shown = launch.velocity[launch.displacement >= 0.6 * head_out]
        ax.set_ylim(0.85 * min(shown.min(), *vs), 1.05 * max(shown.max(), *vs))
        ax.set_title(f"{name}: l_R {config.robot.length:g} m, tube {config.tube.length:g} m", fontsize=9)
        ax.set_xlabel("travel x [m]")
        ax.set_ylabel("velocity v [m/s]")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, out_path / "blind.png")
    (out_path / "blind.json").write_text(json.dumps(report, indent=1) + "\n")
    for name, row in report.items():
        text = ", ".join(
            f"{model} " + " ".join(f"{e:+.2%}" if e is not None else "n/a" for e in errors.values())
            for model, errors in row["prediction_errors"].items()
        )
        print(f"{name}: {text}")


if __name__ == "__main__":
    main(*sys.argv[1:])
