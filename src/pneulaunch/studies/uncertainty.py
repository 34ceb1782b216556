"""Uncertainty: how sure a prediction is when its inputs are known only as distributions.

Each uncertain key has a distribution (:class:`~pneulaunch.studies.spec.Distribution`: normal,
uniform or triangular). The N samples are scrambled Sobol' points (``scipy.stats.qmc``; a
power of two keeps them balanced, other N take a Latin hypercube) mapped through each
distribution's inverse CDF: quasi-random points give percentiles that converge faster than
plain random draws. The same seed gives the same samples and the same numbers.

Every sample runs on the batch solver. The percentiles (p5, p50, p95) of each output are over
the valid samples, a robot that does not exit counted with what it has not got (0 exit
velocity, the horizon as exit time: :func:`pneulaunch.studies.table.no_exit_value`), so p5 of
the exit velocity is the speed 95 % of the launches reach. Samples outside the config's allowed
values (a normal tail below zero) are ``invalid``: counted, and left out.

The histories' percentile bands come from the reference solver on the first ``histories``
samples (histories are not what the batch solver keeps), on one time grid: at each time, the
percentiles over the samples still in the tube, drawn while at least half of them are.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pneulaunch.config import LaunchConfig
from pneulaunch.errors import ConfigError
from pneulaunch.keys import unit_of
from pneulaunch.studies.executor import LocalExecutor, Progress, chunk_slices, evaluate
from pneulaunch.studies.result import StudyResult, common
from pneulaunch.studies.spec import Distribution, unique
from pneulaunch.studies.table import FIGURE_KEYS, no_exit_value

OUTPUTS = (
    "exit_velocity_m_s",
    "exit_time_s",
    "peak_acceleration_m_s2",
    "peak_tube_pressure_pa",
    "gas_used_kg",
    "coast_distance_1s_m",
)
PERCENTILES = {"p5": 5.0, "p50": 50.0, "p95": 95.0}
BAND_HISTORIES = ("velocity", "tube_pressure", "cylinder_pressure")
GRID_POINTS = 400


def unit_samples(dimension: int, n: int, seed: int) -> tuple[np.ndarray, str]:
    """``n`` points in the unit cube and the sampler's name: scrambled Sobol' where n is a power
    of two, else a Latin hypercube (both scipy.stats.qmc, seeded)."""
    from scipy.stats import qmc

    if n >= 2 and not n & (n - 1):
        return qmc.Sobol(dimension, scramble=True, seed=seed).random_base2(int(np.log2(n))), "sobol"
    return qmc.LatinHypercube(dimension, seed=seed).random(n), "latin_hypercube"


def draw(distributions: Sequence[Distribution], n: int, seed: int) -> tuple[dict[str, np.ndarray], str]:
    """The samples of every uncertain key (SI) and the sampler's name."""
    u, sampler = unit_samples(len(distributions), n, seed)
    return {d.key: np.asarray(d.ppf(u[:, j]), dtype=float) for j, d in enumerate(distributions)}, sampler


def output_values(table: Any, key: str, config: LaunchConfig) -> np.ndarray:
    """An output over the valid samples (invalid and failed runs left out), a robot that did
    not exit taking :func:`no_exit_value` where the figure needs an exit."""
    values = table[key].to_numpy(dtype=float).copy()
    fill = no_exit_value(key, config)
    valid = ~table["outcome"].isin(["invalid", "failed"]).to_numpy()
    if fill is not None:
        values[valid & ~table["exited"].to_numpy() & ~np.isfinite(values)] = fill
    values = values[valid]
    return values[np.isfinite(values)]


def history_chunk(
    config_data: dict[str, Any], designs: dict[str, np.ndarray], grid: np.ndarray
) -> dict[str, Any]:
    """One task: the reference solver's histories of ``designs`` on the time ``grid`` (NaN
    after a run ended), for the percentile bands."""
    from pneulaunch.config import apply_overrides, parse_config
    from pneulaunch.simulation import simulate

    n = len(next(iter(designs.values())))
    out = {name: np.full((n, grid.size), np.nan) for name in BAND_HISTORIES}
    for i in range(n):
        overrides = [f"{key}={float(values[i])!r}" for key, values in designs.items()]
        try:
            result = simulate(parse_config(apply_overrides(config_data, overrides)))
        except ConfigError:
            continue
        t = result.histories["time"]
        inside = grid <= t[-1]
        for name in BAND_HISTORIES:
            out[name][i, inside] = np.interp(grid[inside], t, result.histories[name])
    return out


@dataclass
class UncertaintyResult(StudyResult):
    """The samples' table (:class:`StudyResult`), percentiles and bands."""

    distributions: tuple[Distribution, ...] = ()
    samples: int = 0
    seed: int = 0
    sampler: str = "sobol"
    outputs: tuple[str, ...] = OUTPUTS
    percentiles: dict[str, dict[str, float]] = field(default_factory=dict)
    band_time: np.ndarray | None = None
    bands: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    kind = "uncertainty"

    def exit_share(self) -> float:
        """The share of the valid samples whose robot leaves the tube."""
        valid = self.table["outcome"] != "invalid"
        return float(self.table["exited"][valid].mean()) if valid.any() else 0.0

    def to_dict(self) -> dict[str, Any]:
        moments = {}
        for key in self.outputs:
            values = output_values(self.table, key, self.config)
            moments[key] = {
                "mean": float(values.mean()) if values.size else None,
                "std": float(values.std(ddof=1)) if values.size > 1 else None,
            }
        return {
            "distributions": {
                d.key: {"kind": d.kind, "parameters": list(d.parameters), "unit": unit_of(d.key)}
                for d in self.distributions
            },
            "samples": self.samples,
            "sampler": self.sampler,
            "seed": self.seed,
            "exit_share": self.exit_share(),
            "invalid": int((self.table["outcome"] == "invalid").sum()),
            "percentiles": self.percentiles,
            "moments": moments,
            "band_samples": self.extra.get("band_samples", 0),
            **self.run_info(),
        }

    def bands_table(self) -> Any:
        """The bands as a table: time [s], then ``{history}_{p5,p50,p95}`` (SI)."""
        import pandas as pd

        columns: dict[str, Any] = {"time_s": self.band_time}
        for name, band in self.bands.items():
            for p, values in band.items():
                columns[f"{name}_{p}"] = values
        return pd.DataFrame(columns)

    def _plots(self, out: Path, units: str) -> dict[str, Path]:
        from pneulaunch.output import write_csv
        from pneulaunch.plotting import save_figure
        from pneulaunch.studies.plots import plot_bands, plot_histograms

        samples = {key: output_values(self.table, key, self.config) for key in self.outputs}
        paths = {
            "histograms": save_figure(
                plot_histograms(samples, self.percentiles, units), out / "uncertainty.png"
            )
        }
        if self.bands and self.band_time is not None:
            paths["bands"] = write_csv(out / "uncertainty_bands.csv", self.bands_table())
            paths["bands_plot"] = save_figure(
                plot_bands(self.band_time, self.bands, units), out / "uncertainty_bands.png"
            )
        return paths


def bands_of(runs: dict[str, np.ndarray]) -> dict[str, dict[str, np.ndarray]]:
    """Percentiles at each time over the runs still going, NaN where fewer than half are."""
    out = {}
    for name, values in runs.items():
        half = np.isfinite(values).sum(axis=0) >= max(1, values.shape[0] // 2)
        out[name] = {}
        for p, q in PERCENTILES.items():
            band = np.full(values.shape[1], np.nan)
            band[half] = np.nanpercentile(values[:, half], q, axis=0)
            out[name][p] = band
    return out


def uncertainty(
    config: LaunchConfig,
    distributions: Sequence[Distribution],
    *,
    samples: int = 1024,
    seed: int = 0,
    outputs: Sequence[str] = OUTPUTS,
    histories: int = 64,
    executor: Any = None,
    progress: Progress | None = None,
) -> UncertaintyResult:
    """Monte Carlo over ``distributions`` (module docstring); ``histories`` samples also run
    the reference solver for the bands (0: none)."""
    if not distributions:
        raise ConfigError(
            "--dist: give at least one KEY=normal(mean,sd) | uniform(lo,hi) | triangular(lo,mode,hi)"
        )
    unique("--dist", [d.key for d in distributions])
    if samples < 2:
        raise ConfigError(f"--samples: give at least 2, got {samples}")
    for key in outputs:
        if key not in FIGURE_KEYS:
            raise ConfigError(f"--output: must be a summary key such as exit_velocity_m_s, got {key!r}")
    designs, sampler = draw(distributions, samples, seed)
    executor = executor or LocalExecutor()
    start = time.perf_counter()
    table = evaluate(config, designs, executor, progress)
    percentiles = {}
    for key in outputs:
        values = output_values(table, key, config)
        percentiles[key] = {
            p: float(np.percentile(values, q)) if values.size else None for p, q in PERCENTILES.items()
        }
    band_time, bands, count = None, {}, min(histories, samples)
    if count > 0:
        valid_exit = table["exit_time_s"].to_numpy(dtype=float)[:count]
        horizon = np.nanmax(valid_exit) if np.isfinite(valid_exit).any() else config.solver.max_time
        band_time = np.linspace(0.0, float(horizon), GRID_POINTS)
        data = config.to_dict()
        first = {key: values[:count] for key, values in designs.items()}
        slices = chunk_slices(count, max(1, count // max(1, 2 * executor.workers)))
        tasks = [(data, {k: v[s] for k, v in first.items()}, band_time) for s in slices]
        parts = executor.map(history_chunk, tasks, lambda i: None)
        runs = {name: np.vstack([part[name] for part in parts]) for name in BAND_HISTORIES}
        bands = bands_of(runs)
    wall = time.perf_counter() - start
    return UncertaintyResult(
        **common(config, table, wall, executor),
        extra={"band_samples": count},
        distributions=tuple(distributions),
        samples=samples,
        seed=seed,
        sampler=sampler,
        outputs=tuple(outputs),
        percentiles=percentiles,
        band_time=band_time,
        bands=bands,
    )


__all__ = ["OUTPUTS", "UncertaintyResult", "draw", "uncertainty"]
