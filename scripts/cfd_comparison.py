"""CFD against the lumped model at several mesh resolutions: data and figures for docs/cfd.md.

For each case folder (written by ``pneulaunch cfd setup`` and run by ``pneulaunch cfd run``)
this writes into OUT: ``<name>.csv`` (the CFD's time series, SI units in the header), the lumped
model's ``lumped.csv``, ``figures.json`` (exit figures, differences from the lumped model and
between resolutions, cell counts, cost), ``compare.png`` (all runs overlaid) and
``phase-<name>.png`` (the water volume fraction at four written times, like the paper's Fig. 9)
with ``phase-<name>-gap.png``, the same close to the robot and its gap, ``fields-<name>.png``
(phase, pressure and speed side by side), ``forces-<name>.csv`` (the force on the robot taken
apart: seal, side, tail, head, the head's resistance, the column's inertia, the dynamic force),
and in ``figures.json`` each run's verification (``cfd post``'s); for three runs named coarse,
medium and fine the grid convergence index of the exit figures (formal order 2), for three runs
at fixed time steps (``cfd setup --fixed-dt``) the GCI in time (formal order 1), and with both
the total numerical uncertainty (their root sum of squares; Celik et al. 2008).

Run: python scripts/cfd_comparison.py OUT CASE[=NAME] [CASE[=NAME] ...]   (NAME defaults to
the case's resolution; the first case is the coarsest)
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import numpy as np

import pneulaunch
from pneulaunch.cfd.geometry import RESOLUTIONS
from pneulaunch.cfd.images import fields_figure, phase_figure
from pneulaunch.cfd.metadata import is_time_folder
from pneulaunch.cfd.post import read_launch, read_timing
from pneulaunch.cfd.verify import (
    force_decomposition,
    grid_convergence_index,
    numerical_uncertainty,
    two_level_gci,
    verification,
)
from pneulaunch.compare import COMPARE_PANELS, compare
from pneulaunch.plotting import plot_comparison, save_figure

ROWS = 1500  # rows kept of each time series
STUDY_KEYS = ("exit_velocity_m_s", "exit_time_s", "peak_chamber_pressure_pa", "start_time_s")


def _cells(case: Path) -> int | None:
    match = re.search(r"nCells: (\d+)", (case / "log.blockMesh").read_text())
    return int(match.group(1)) if match else None


def _save_series(path: Path, columns: dict[str, np.ndarray], units: dict[str, str]) -> None:
    n = len(next(iter(columns.values())))
    index = np.unique(np.linspace(0, n - 1, min(n, ROWS)).astype(int))
    header = ",".join(f"{name} [{units[name]}]" for name in columns)
    data = np.column_stack([columns[name][index] for name in columns])
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.8g")


def main(out: str, *cases: str) -> None:
    out_path = Path(out)
    out_path.mkdir(parents=True, exist_ok=True)
    names = [c.partition("=")[2] or None for c in cases]
    folders = [Path(c.partition("=")[0]) for c in cases]
    config = pneulaunch.load_config(folders[0] / "pneulaunch-config.toml")
    lumped = pneulaunch.simulate(config)
    units = lumped.units | {"flow_force": "N", "chamber_pressure": "Pa"}
    _save_series(
        out_path / "lumped.csv",
        {k: lumped[k] for k in ("time", "displacement", "velocity", "acceleration", "tube_pressure")},
        units,
    )
    # the lumped model of the same robot is the like-for-like reference (robot.tail_seal as the
    # case has it); the other robot is drawn too (with a seal: the paper's open gap, eq. 16)
    other_robot = "robot.tail_seal=" + ("false" if config.robot.tail_seal else "true")
    other = pneulaunch.simulate(
        pneulaunch.load_config(folders[0] / "pneulaunch-config.toml", overrides=[other_robot])
    )
    other_label = "lumped, open gap (eq. 16)" if config.robot.tail_seal else "lumped, tail seal"
    _save_series(
        out_path / "lumped-other-robot.csv",
        {k: other[k] for k in ("time", "displacement", "velocity", "acceleration", "tube_pressure")},
        units,
    )
    results, labels, figures = [lumped, other], ["lumped model", other_label], {"runs": {}}
    for folder, given in zip(folders, names, strict=True):
        launch = read_launch(folder)
        name = given or launch.info.resolution
        result = launch.to_result(config, lumped)
        results.append(result)
        labels.append(f"CFD {name}")
        _save_series(
            out_path / f"{name}.csv",
            {
                "time": launch.time,
                "displacement": launch.displacement,
                "velocity": launch.velocity,
                "acceleration": launch.acceleration,
                "flow_force": launch.force,
            },
            units,
        )
        _save_series(
            out_path / f"{name}-chamber.csv",
            {"time": launch.chamber_time, "chamber_pressure": launch.chamber_pressure},
            units,
        )
        figures["runs"][name] = {
            "cells": _cells(folder),
            "motion": launch.motion,
            **launch.summary(),
            **read_timing(folder, launch),
            "solver_health": launch.health.summary(),
            "verification": verification(folder, launch, config, lumped),
            "fixed_delta_t_s": launch.info.fixed_delta_t,
        }
        forces = force_decomposition(launch, config)
        if forces:
            history = forces["histories"]
            force_units = {k: "N" for k in history} | {"time": "s", "displacement": "m"}
            _save_series(out_path / f"forces-{name}.csv", history, force_units)
        times = sorted((p.name for p in folder.iterdir() if is_time_folder(p.name)), key=float)
        start = launch.start_time() or 0.0
        moving = [t for t in times if float(t) >= start] or times
        picks = [moving[int(k)] for k in np.linspace(0, len(moving) - 1, min(4, len(moving)))]
        save_figure(
            phase_figure(folder, picks, x_range=(-0.3, 1.8), r_max=0.2),
            out_path / f"phase-{name}.png",
            dpi=110,
        )
        save_figure(fields_figure(folder, picks), out_path / f"fields-{name}.png", dpi=110)
        # the tube and the gap beside the robot along its travel (radii stretched)
        gap = (-0.05, config.robot.length + launch.info.stop_displacement)
        save_figure(
            phase_figure(folder, picks, x_range=gap, r_max=0.6 * config.tube.diameter),
            out_path / f"phase-{name}-gap.png",
            dpi=110,
        )
    report = compare(results, labels)
    keys = ("exit_time_s", "exit_velocity_m_s", "start_time_s", "peak_tube_pressure_pa")
    figures["lumped"] = {k: lumped.summary[k] for k in keys}
    figures["lumped_other_robot"] = {k: other.summary[k] for k in keys}
    runs = figures["runs"]
    if {"coarse", "medium", "fine"} <= set(runs):
        h = {name: RESOLUTIONS[name][0] for name in ("coarse", "medium", "fine")}
        figures["grid_convergence"] = {
            key: grid_convergence_index(
                runs["fine"][key],
                runs["medium"][key],
                runs["coarse"][key],
                h["medium"] / h["fine"],
                h["coarse"] / h["medium"],
                formal_order=2.0,  # the space discretisation's
            )
            for key in STUDY_KEYS
            if all(runs[n].get(key) is not None for n in h)
        }
    elif {"coarse", "medium"} <= set(runs):  # two grids: Roache's two-level GCI, formal order 2
        figures["grid_convergence"] = {
            key: two_level_gci(
                runs["medium"][key],
                runs["coarse"][key],
                RESOLUTIONS["coarse"][0] / RESOLUTIONS["medium"][0],
                2.0,
            )
            for key in STUDY_KEYS
            if all(runs[n].get(key) is not None for n in ("coarse", "medium"))
        }
    # the time study: the three smallest fixed steps (Euler in time: formal order 1)
    fixed = sorted((r["fixed_delta_t_s"], n) for n, r in runs.items() if r.get("fixed_delta_t_s"))[:3]
    if len(fixed) == 2:  # two steps: Roache's two-level GCI at the formal order, factor 3
        (dt1, n1), (dt2, n2) = fixed
        figures["time_convergence"] = {
            key: two_level_gci(runs[n1][key], runs[n2][key], dt2 / dt1, 1.0) | {"steps_s": [dt1, dt2]}
            for key in STUDY_KEYS
            if all(runs[n].get(key) is not None for n in (n1, n2))
        }
    if len(fixed) == 3:
        (dt1, n1), (dt2, n2), (dt3, n3) = fixed
        figures["time_convergence"] = {
            key: grid_convergence_index(
                runs[n1][key], runs[n2][key], runs[n3][key], dt2 / dt1, dt3 / dt2, formal_order=1.0
            )
            | {"steps_s": [dt1, dt2, dt3]}
            for key in STUDY_KEYS
            if all(runs[n].get(key) is not None for n in (n1, n2, n3))
        }
    if "grid_convergence" in figures and "time_convergence" in figures:
        figures["numerical_uncertainty"] = {
            key: numerical_uncertainty(
                figures["grid_convergence"][key]["gci_fine"], figures["time_convergence"][key]["gci_fine"]
            )
            for key in STUDY_KEYS
            if key in figures["grid_convergence"] and key in figures["time_convergence"]
        }
    figures["comparison"] = report
    (out_path / "figures.json").write_text(json.dumps(figures, indent=2) + "\n")
    save_figure(
        plot_comparison([r.histories for r in results], labels, panels=COMPARE_PANELS),
        out_path / "compare.png",
        dpi=110,
    )
    print(json.dumps(figures, indent=2))


if __name__ == "__main__":
    main(*sys.argv[1:])
