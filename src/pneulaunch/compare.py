"""Comparing launches: saved lumped results, CFD runs, later experiments, side by side.

Every run is a :class:`~pneulaunch.result.Result`: a folder written by ``simulate --out`` (or
:meth:`Result.save`) is loaded back, an OpenFOAM case written by ``cfd setup`` is read with
:func:`pneulaunch.cfd.post.read_launch` and converted. The figures of merit are compared with
the first run, and the histories on the time span they share.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from pneulaunch.result import Result

COMPARED = (
    "exit_time_s",
    "exit_velocity_m_s",
    "peak_acceleration_m_s2",
    "peak_tube_pressure_pa",
    "start_time_s",
)
HISTORIES = ("velocity", "displacement", "tube_pressure")


def load_run(path: str | Path, tube_length: float | None = None) -> Any:
    """A result folder (``summary.json``), a CFD case folder (``pneulaunch.json``), a
    measurement folder (``measurement.json``) or a measured time series file (CSV or Excel:
    its first shot, its exit found at ``tube_length`` [m] if given)."""
    folder = Path(path)
    if folder.is_file() and folder.suffix.lower() in (".csv", ".xlsx", ".xls"):
        from pneulaunch.experiment import read_time_series

        return read_time_series(folder, tube_length=tube_length)[0]
    if (folder / "measurement.json").exists():
        from pneulaunch.experiment import Measurement

        return Measurement.load(folder)
    if any((folder / name).exists() for name in ("best_config.toml", "checkpoint.json", "pareto.json")):
        raise ValueError(
            f"{folder}: an optimization's folder; compare takes result folders (simulate --out, e.g. of "
            "the optimum's best_config.toml) and CFD cases"
        )
    if (folder / "summary.json").exists():
        if not (folder / "histories.csv").exists():
            raise ValueError(f"{folder}: summary.json without histories.csv (not written by simulate --out)")
        return Result.load(folder)
    if (folder / "pneulaunch.json").exists():
        from pneulaunch.cfd.post import case_result

        return case_result(folder)
    raise ValueError(f"{folder}: neither a result folder (summary.json) nor a CFD case (pneulaunch.json)")


def compare(results: list[Any], labels: list[str]) -> dict[str, Any]:
    """Figures of merit of each run and their differences from the first; RMS and largest
    differences of the histories from the first's, over the time they share (SI units)."""
    reference = results[0]
    runs = []
    for result, label in zip(results, labels, strict=True):
        figures = {key: result.summary.get(key) for key in COMPARED}
        differences: dict[str, float | None] = {}
        for key in COMPARED:
            a, b = reference.summary.get(key), figures[key]
            differences[key] = None if a is None or b is None or a == 0 else (b - a) / abs(a)
        histories: dict[str, dict[str, float]] = {}
        for name in HISTORIES:
            if name not in result.histories or name not in reference.histories:
                continue
            t_ref, t = reference["time"], result["time"]
            lo, hi = max(t_ref[0], t[0]), min(t_ref[-1], t[-1])
            if hi <= lo:
                continue
            grid = np.linspace(lo, hi, 2000)
            delta = np.interp(grid, t, result[name]) - np.interp(grid, t_ref, reference[name])
            if np.isfinite(delta).all():
                histories[name] = {
                    "rms": float(np.sqrt(np.mean(delta**2))),
                    "max_abs": float(np.max(np.abs(delta))),
                }
        entry = {
            "label": label,
            "solver": result.solver.get("solver", "lumped"),
            "outcome": str(result.outcome),
            **figures,
            "relative_difference": differences,
            "history_difference": histories,
        }
        if result.solver.get("solver") == "measurement":  # the measurement's own uncertainty
            entry["uncertainty"] = {
                "exit_time_std_s": result.summary.get("exit_time_std_s"),
                "exit_velocity_std_m_s": result.summary.get("exit_velocity_std_m_s"),
            }
        runs.append(entry)
    return {"reference": labels[0], "runs": runs}


# The panels of a comparison figure: (history, scale from SI, axis label).
COMPARE_PANELS = (
    ("tube_pressure", "Pa", "pressure behind the robot"),
    ("velocity", "m/s", "robot velocity"),
    ("displacement", "m", "robot displacement"),
    ("acceleration", "m/s^2", "robot acceleration"),
)


def save_comparison(
    report: dict[str, Any], results: list[Result], labels: list[str], out: Path, units: str = "si"
) -> list[Path]:
    """Write ``compare.json`` (the report) and ``compare.png`` (the histories overlaid) to ``out``."""
    import json

    from pneulaunch.output import write_text, writing
    from pneulaunch.plotting import plot_comparison, save_figure
    from pneulaunch.summary import json_safe

    with writing(out):
        path = write_text(
            out / "compare.json", json.dumps(json_safe(report), indent=2, allow_nan=False) + "\n"
        )
        figure = plot_comparison([r.histories for r in results], labels, panels=COMPARE_PANELS, units=units)
        return [path, save_figure(figure, out / "compare.png")]
