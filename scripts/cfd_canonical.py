"""The CFD's canonical validation cases against their references: data and figures for
docs/cfd.md ("Canonical cases").

    python scripts/cfd_canonical.py lagrange OUT CASE [CASE ...]   # cases of write_lagrange_case
    python scripts/cfd_canonical.py slug OUT CASE [CASE ...]       # cases of write_slug_case
    python scripts/cfd_canonical.py air OUT CASE [CASE ...]        # air launchers (medium air)

``lagrange`` writes ``lagrange.json`` (per case: the face pressure against the simple wave until
the reflection, the exit velocity against Lagrange's approximation), ``lagrange-<case>.csv`` and
``lagrange.png``; ``air`` writes ``air.json`` (the CFD's exit figures against the lumped model's
with each ``environment.ahead_model``), ``air-<case>.csv`` and ``air.png``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from pneulaunch.cfd.canonical import lagrange_comparison, lagrange_velocity
from pneulaunch.plotting import save_figure

AHEAD_MODELS = ("gas_dynamic", "column", "ambient")


def _csv(path: Path, columns: dict[str, tuple[np.ndarray, str]]) -> None:
    header = ",".join(f"{name} [{unit}]" for name, (_, unit) in columns.items())
    data = np.column_stack([values for values, _ in columns.values()])
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.8g")


def lagrange(out: Path, cases: list[str]) -> None:
    figure, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    report = {}
    for case in cases:
        name = Path(case).name
        r = lagrange_comparison(case)
        h = r.pop("histories")
        report[name] = r
        _csv(
            out / f"lagrange-{name}.csv",
            {
                "time": (h["time"], "s"),
                "displacement": (h["displacement"], "m"),
                "velocity": (h["velocity"], "m/s"),
                "face_pressure": (h["face_pressure"], "Pa"),
                "simple_wave_pressure": (h["simple_wave"], "Pa"),
            },
        )
        ms = h["time"] * 1e3
        left.plot(ms, h["face_pressure"] / 1e6, label=f"CFD {name}")
        left.plot(ms, h["simple_wave"] / 1e6, "--", label=f"simple wave of its v ({name})")
        right.plot(h["displacement"], h["velocity"], label=f"CFD {name}")
    left.axvline(report[Path(cases[0]).name]["reflection_time_s"] * 1e3, color="grey", lw=0.8)
    left.set(xlabel="time [ms]", ylabel="pressure at the piston [MPa]", xlim=(0, None))
    left.set_title("face pressure; the line: the reflected wave's earliest return", fontsize=9)
    left.legend(fontsize=8)
    config_case = Path(cases[0])
    from pneulaunch.cfd.canonical import _lagrange_state
    from pneulaunch.config import load_config

    s = _lagrange_state(load_config(config_case / "pneulaunch-config.toml"))
    x = np.linspace(0, s["travel"], 200)
    v = lagrange_velocity(x, s["p0"], s["v0"], s["area"], s["mass"], s["gas_mass"], s["gamma"], s["p_ahead"])
    right.plot(x, v, "k--", label="Lagrange's approximation")
    right.set(xlabel="piston travel [m]", ylabel="velocity [m/s]")
    right.legend(fontsize=8)
    save_figure(figure, out / "lagrange.png")
    (out / "lagrange.json").write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report, indent=2))


def slug(out: Path, cases: list[str]) -> None:
    from pneulaunch.cfd.canonical import slug_comparison, slug_motion
    from pneulaunch.config import load_config

    figure, axis = plt.subplots(figsize=(6.5, 4.2), constrained_layout=True)
    report = {}
    for case in cases:
        name = Path(case).name
        r = slug_comparison(case)
        h = r.pop("histories")
        report[name] = r
        _csv(
            out / f"slug-{name}.csv",
            {
                "time": (h["time"], "s"),
                "displacement": (h["displacement"], "m"),
                "velocity": (h["velocity"], "m/s"),
            },
        )
        axis.plot(h["displacement"], h["velocity"], label=f"CFD {name}")
    config = load_config(Path(cases[0]) / "pneulaunch-config.toml")
    for corrected, style, label in (
        (True, "k--", "rigid column, end correction 8r/(3 pi)"),
        (False, "k:", "rigid column, no end correction"),
    ):
        ref = slug_motion(config, corrected)
        axis.plot(ref["displacement"], ref["velocity"], style, label=label)
    axis.set(xlabel="piston travel [m]", ylabel="velocity [m/s]", title="a gas-driven water slug")
    axis.legend(fontsize=8)
    save_figure(figure, out / "slug.png")
    (out / "slug.json").write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report, indent=2))


def air(out: Path, cases: list[str]) -> None:
    from pneulaunch.cfd.post import read_launch
    from pneulaunch.config import apply_overrides, load_config, parse_config
    from pneulaunch.simulation import simulate

    figure, axes = plt.subplots(
        1, len(cases), figsize=(5.5 * len(cases), 4.2), constrained_layout=True, squeeze=False
    )
    report = {}
    for axis, case in zip(axes[0], cases, strict=True):
        name = Path(case).name
        config = load_config(Path(case) / "pneulaunch-config.toml")
        launch = read_launch(case)
        exit_ = launch.exit()
        entry = {
            "robot_mass_kg": config.robot.mass,
            "cfd_exit_velocity_m_s": exit_[1] if exit_ else None,
            "cfd_exit_time_s": exit_[0] if exit_ else None,
            "lumped": {},
        }
        axis.plot(launch.displacement, launch.velocity, "k", lw=2, label="CFD (air ahead resolved)")
        columns = {
            "cfd_time": (launch.time, "s"),
            "cfd_displacement": (launch.displacement, "m"),
            "cfd_velocity": (launch.velocity, "m/s"),
        }
        for model in AHEAD_MODELS:
            lumped = simulate(
                parse_config(apply_overrides(config.to_dict(), [f'environment.ahead_model="{model}"']))
            )
            v, t = lumped.summary["exit_velocity_m_s"], lumped.summary["exit_time_s"]
            entry["lumped"][model] = {
                "exit_velocity_m_s": v,
                "exit_time_s": t,
                "velocity_against_cfd": v / exit_[1] - 1.0 if exit_ and v else None,
            }
            axis.plot(lumped["displacement"], lumped["velocity"], "--", label=f"lumped, {model}")
        _csv(out / f"air-{name}.csv", columns)
        axis.set(
            xlabel="travel [m]", ylabel="velocity [m/s]", title=f"{config.robot.mass * 1e3:g} g projectile"
        )
        axis.legend(fontsize=8)
        report[name] = entry
    save_figure(figure, out / "air.png")
    (out / "air.json").write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    kind, out, *cases = sys.argv[1:]
    Path(out).mkdir(parents=True, exist_ok=True)
    {"lagrange": lagrange, "slug": slug, "air": air}[kind](Path(out), cases)
