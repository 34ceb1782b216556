"""The refined resistance against coupled CFD runs of several designs: data for docs/physics.md.

For each case folder (``pneulaunch cfd setup`` + ``cfd run``, a robot with a tail seal) this
writes into OUT: ``<name>.toml`` (the case's config, every number SI), ``<name>.csv`` (the CFD's
displacement and velocity), ``forces-<name>.csv`` (``cfd post``'s force decomposition),
``lumped-<name>.csv`` (the lumped model with both resistance models), ``summary.json`` (the exit
figures of the CFD and of both lumped models, their errors and the role of each run:
calibration or a check made after the model was frozen) and ``resistance.png`` (velocity
against travel, every design).

Run: python scripts/resistance_validation.py OUT CASE=NAME:ROLE [CASE=NAME:ROLE ...]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import pneulaunch
from pneulaunch.cfd.post import read_launch
from pneulaunch.cfd.verify import force_decomposition
from pneulaunch.plotting import save_figure

ROWS = 800


def _save(path: Path, columns: dict[str, tuple[np.ndarray, str]]) -> None:
    n = len(next(iter(columns.values()))[0])
    index = np.unique(np.linspace(0, n - 1, min(n, ROWS)).astype(int))
    header = ",".join(f"{name} [{unit}]" for name, (_, unit) in columns.items())
    data = np.column_stack([values[index] for values, _ in columns.values()])
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.8g")


def main(out: str, *cases: str) -> None:
    out_path = Path(out)
    out_path.mkdir(parents=True, exist_ok=True)
    summary: dict[str, dict] = {}
    columns_ = min(3, len(cases))
    rows = -(-len(cases) // columns_)
    fig, axes = plt.subplots(rows, columns_, figsize=(4.6 * columns_, 3.9 * rows), squeeze=False)
    for ax in axes.flat[len(cases) :]:
        ax.set_visible(False)
    for ax, spec in zip(axes.flat, cases, strict=False):
        folder, _, label = spec.partition("=")
        name, _, role = label.partition(":")
        case = Path(folder)
        config = pneulaunch.load_config(case / "pneulaunch-config.toml")
        (out_path / f"{name}.toml").write_text(config.to_toml())
        launch = read_launch(case)
        exit_ = launch.exit()
        _save(
            out_path / f"{name}.csv",
            {
                "time": (launch.time, "s"),
                "displacement": (launch.displacement, "m"),
                "velocity": (launch.velocity, "m/s"),
            },
        )
        forces = force_decomposition(launch, config)
        lumped = {}
        columns: dict[str, tuple[np.ndarray, str]] = {}
        for model in ("paper", "refined"):
            variant = pneulaunch.load_config(
                case / "pneulaunch-config.toml", overrides=[f"robot.resistance_model={model}"]
            )
            result = pneulaunch.simulate(variant)
            lumped[model] = {
                "exit_time_s": result.summary["exit_time_s"],
                "exit_velocity_m_s": result.summary["exit_velocity_m_s"],
                "exit_velocity_error": result.summary["exit_velocity_m_s"] / exit_[1] - 1.0,
                "energy_balance_error": result.summary["energy_balance_error"],
            }
            columns[f"{model}_time"] = (result["time"], "s")
            columns[f"{model}_displacement"] = (result["displacement"], "m")
            columns[f"{model}_velocity"] = (result["velocity"], "m/s")
            ax.plot(result["displacement"], result["velocity"], label=f"lumped, {model}")
        n = min(len(values) for values, _ in columns.values())
        _save(out_path / f"lumped-{name}.csv", {k: (v[:n], u) for k, (v, u) in columns.items()})
        ax.plot(launch.displacement, launch.velocity, "k--", label="coupled CFD")
        muzzle = config.tube.length - config.robot.length
        ax.axvline(muzzle, color="0.6", lw=0.8)
        ax.text(muzzle, 0.5, " head at muzzle", fontsize=7, color="0.4")
        ax.set_title(
            f"{name} ({role}): D {config.tube.diameter * 1e3:.0f} mm, L {config.tube.length:g} m,\n"
            f"l_R {config.robot.length:g} m, {config.robot.mass:g} kg",
            fontsize=8,
        )
        ax.set_xlabel("travel x [m]")
        ax.set_ylabel("velocity v [m/s]")
        ax.grid(alpha=0.3)
        forces_out = None
        if forces is not None:
            forces_out = {k: v for k, v in forces.items() if k != "histories"}
            units = {"time": "s", "displacement": "m"}
            _save(
                out_path / f"forces-{name}.csv",
                {k: (np.asarray(v), units.get(k, "N")) for k, v in forces["histories"].items()},
            )
        summary[name] = {
            "role": role,
            "case": str(case),
            "cfd": {
                "exit_time_s": exit_[0],
                "exit_velocity_m_s": exit_[1],
                "start_time_s": launch.start_time(),
            },
            "lumped": lumped,
            "force_decomposition": forces_out,
            "column_length_in_bores": muzzle / config.tube.diameter,
        }
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, out_path / "resistance.png")
    (out_path / "summary.json").write_text(json.dumps(summary, indent=1, default=float) + "\n")
    for name, row in summary.items():
        print(
            f"{name:8s} {row['role']:12s} CFD {row['cfd']['exit_velocity_m_s']:.3f} m/s  paper "
            f"{row['lumped']['paper']['exit_velocity_error']:+.2%}  refined "
            f"{row['lumped']['refined']['exit_velocity_error']:+.2%}"
        )


if __name__ == "__main__":
    main(*sys.argv[1:])
