"""Global sensitivity: which inputs the launch depends on, by SALib.

- **Sobol'** (Saltelli's scheme, ``SALib.sample.sobol`` and ``SALib.analyze.sobol``):
  N (2D + 2) designs for N base samples over D inputs; first-order ``S1`` (the share of the
  output's variance an input explains alone), total ``ST`` (with all its interactions), the
  second-order ``S2``, each with its 95 % bootstrap interval. N must be a power of two: the
  Sobol' sequence is balanced only there.
- **Morris** (elementary effects, ``SALib.sample.morris`` and ``SALib.analyze.morris``): N
  trajectories of D + 1 designs on a 4-level grid; ``mu_star`` (the mean absolute effect, in
  the output's unit) ranks the inputs, ``sigma`` says how much the effect varies (non-linear or
  interacting).

SALib's estimators need every output finite and every row in place (dropping one breaks the
sampling design), so :func:`pneulaunch.studies.table.finite_output` maps what a robot that does
not exit has not got (0 exit velocity, the horizon for the exit time) and reports how many rows
of each output it mapped (``mapped`` in the JSON).
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pneulaunch.config import LaunchConfig
from pneulaunch.errors import ConfigError
from pneulaunch.keys import unit_of
from pneulaunch.studies.executor import Progress, evaluate
from pneulaunch.studies.result import StudyResult, common
from pneulaunch.studies.spec import Range, unique
from pneulaunch.studies.table import FIGURE_KEYS, finite_output

METHODS = ("sobol", "morris")
OUTPUTS = ("exit_velocity_m_s", "peak_acceleration_m_s2", "peak_tube_pressure_pa", "gas_used_kg")
LEVELS = 4  # Morris grid levels
RESAMPLES = 100  # bootstrap resamples of the confidence intervals


def problem_of(ranges: Sequence[Range]) -> dict[str, Any]:
    """SALib's problem dict of the varied keys (SI bounds)."""
    return {
        "num_vars": len(ranges),
        "names": [r.key for r in ranges],
        "bounds": [[r.low, r.high] for r in ranges],
    }


def check_samples(method: str, samples: int) -> None:
    """The method is known and its sample count valid: Sobol' base samples a power of two."""
    if method not in METHODS:
        raise ConfigError(f"--method: must be one of {', '.join(METHODS)}, got {method!r}")
    if method == "sobol" and (samples < 2 or samples & (samples - 1)):
        power = 1 << max(1, round(np.log2(max(samples, 2))))
        raise ConfigError(
            f"--samples: Sobol' base samples must be a power of two (the sequence is balanced there), "
            f"got {samples}; try {power}"
        )
    if method == "morris" and samples < 2:
        raise ConfigError(f"--samples: Morris needs at least 2 trajectories, got {samples}")


def check(method: str, samples: int, ranges: Sequence[Range], outputs: Sequence[str]) -> None:
    """One-line errors for what SALib would refuse or warn about."""
    check_samples(method, samples)
    if not ranges:
        raise ConfigError("--vary: give at least one KEY=LO:HI")
    unique("--vary", [r.key for r in ranges])
    for key in outputs:
        if key not in FIGURE_KEYS:
            raise ConfigError(f"--output: must be a summary key such as exit_velocity_m_s, got {key!r}")


def sample(method: str, ranges: Sequence[Range], samples: int, seed: int) -> np.ndarray:
    """The designs SALib asks for (one per row, SI)."""
    problem = problem_of(ranges)
    if method == "sobol":
        from SALib.sample import sobol

        return sobol.sample(problem, samples, calc_second_order=True, seed=seed)
    from SALib.sample import morris

    return morris.sample(problem, samples, num_levels=LEVELS, seed=seed)


def analyze(method: str, ranges: Sequence[Range], x: np.ndarray, y: np.ndarray, seed: int) -> dict[str, Any]:
    """(indices by key, second-order by pair) of one output; zeros for a constant output (no
    variance to share out)."""
    names = [r.key for r in ranges]
    if np.ptp(y) == 0.0:
        zero = (
            {"S1": 0.0, "S1_conf": 0.0, "ST": 0.0, "ST_conf": 0.0}
            if method == "sobol"
            else {"mu_star": 0.0, "mu_star_conf": 0.0, "sigma": 0.0, "mu": 0.0}
        )
        return {"indices": {k: dict(zero) for k in names}, "second_order": {}, "constant": True}
    problem = problem_of(ranges)
    if method == "sobol":
        from SALib.analyze import sobol

        si = sobol.analyze(problem, y, calc_second_order=True, num_resamples=RESAMPLES, seed=seed)
        indices = {
            k: {name: float(si[name][j]) for name in ("S1", "S1_conf", "ST", "ST_conf")}
            for j, k in enumerate(names)
        }
        pairs = {
            f"{names[i]}|{names[j]}": {"S2": float(si["S2"][i, j]), "S2_conf": float(si["S2_conf"][i, j])}
            for i in range(len(names))
            for j in range(i + 1, len(names))
        }
        return {"indices": indices, "second_order": pairs, "constant": False}
    from SALib.analyze import morris

    si = morris.analyze(problem, x, y, num_resamples=RESAMPLES, num_levels=LEVELS, seed=seed)
    indices = {
        k: {name: float(si[name][j]) for name in ("mu_star", "mu_star_conf", "sigma", "mu")}
        for j, k in enumerate(names)
    }
    return {"indices": indices, "second_order": {}, "constant": False}


# Below this absolute width a confidence interval wider than its index only says the index is
# about zero, which is an answer (a key that does not matter), not an unreliable one.
CONFIDENCE_FLOOR = 0.01


def unreliable(values: dict[str, float], method: str) -> str | None:
    """Why one key's indices cannot be trusted, or None: a total index above 1 (Sobol' indices
    are shares of the variance), or a 95 % confidence wider than its index (and than
    :data:`CONFIDENCE_FLOOR`): too few samples for the output's variance.

    >>> unreliable({"S1": 0.4, "S1_conf": 0.02, "ST": 0.5, "ST_conf": 0.03}, "sobol") is None
    True
    >>> unreliable({"S1": 0.2, "S1_conf": 0.9, "ST": 4.97, "ST_conf": 8.86}, "sobol")
    'ST 4.97 > 1; ST_conf 8.86 > ST; S1_conf 0.9 > S1'
    """
    found = []
    pairs = (("ST", "ST_conf"), ("S1", "S1_conf")) if method == "sobol" else (("mu_star", "mu_star_conf"),)
    if method == "sobol" and values["ST"] > 1.0:
        found.append(f"ST {values['ST']:.3g} > 1")
    for index, conf in pairs:
        if values[conf] > max(abs(values[index]), CONFIDENCE_FLOOR):
            found.append(f"{conf} {values[conf]:.3g} > {index}")
    return "; ".join(found) or None


@dataclass
class SensitivityResult(StudyResult):
    """The sample's table (:class:`StudyResult`) and the indices of each output."""

    method: str = "sobol"
    samples: int = 0
    seed: int = 0
    ranges: tuple[Range, ...] = ()
    indices: dict[str, dict[str, dict[str, float]]] = field(default_factory=dict)
    second_order: dict[str, dict[str, dict[str, float]]] = field(default_factory=dict)
    mapped: dict[str, dict[str, int]] = field(default_factory=dict)
    constant: list[str] = field(default_factory=list)
    kind = "sensitivity"

    def unreliable(self) -> dict[str, dict[str, str]]:
        """By output, the keys whose indices are unreliable and why (:func:`unreliable`)."""
        found: dict[str, dict[str, str]] = {}
        for output, by_key in self.indices.items():
            for key, values in by_key.items():
                why = unreliable(values, self.method)
                if why:
                    found.setdefault(output, {})[key] = why
        return found

    def to_dict(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "samples": self.samples,
            "designs": len(self.table),
            "seed": self.seed,
            "varied": {r.key: {"low": r.low, "high": r.high, "unit": unit_of(r.key)} for r in self.ranges},
            "indices": self.indices,
            "second_order": self.second_order,
            "unreliable": self.unreliable(),
            "mapped": self.mapped,
            "constant_outputs": self.constant,
            **self.run_info(),
        }

    def indices_table(self) -> Any:
        """The indices in long form: output, key, index, value."""
        import pandas as pd

        rows = [
            {"output": output, "key": key, "index": name, "value": value}
            for output, by_key in self.indices.items()
            for key, values in by_key.items()
            for name, value in values.items()
        ]
        return pd.DataFrame(rows)

    def _plots(self, out: Path, units: str) -> dict[str, Path]:
        from pneulaunch.output import write_csv
        from pneulaunch.plotting import save_figure
        from pneulaunch.studies.plots import plot_indices

        return {
            "indices": write_csv(out / "sensitivity_indices.csv", self.indices_table()),
            "plot": save_figure(plot_indices(self.indices, self.method), out / "sensitivity.png"),
        }


def sensitivity(
    config: LaunchConfig,
    ranges: Sequence[Range],
    *,
    method: str = "sobol",
    samples: int = 1024,
    seed: int = 0,
    outputs: Sequence[str] = OUTPUTS,
    executor: Any = None,
    progress: Progress | None = None,
) -> SensitivityResult:
    """Sample the ranges as ``method`` asks, evaluate every design, and analyse each output."""
    check(method, samples, ranges, outputs)
    start = time.perf_counter()
    x = sample(method, ranges, samples, seed)
    table = evaluate(config, {r.key: x[:, j] for j, r in enumerate(ranges)}, executor, progress)
    indices, second, mapped, constant = {}, {}, {}, []
    finite = {key: finite_output(table, key, config) for key in outputs}
    # the bootstraps spend their time in numpy, which lets go of the GIL: threads share them out
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        analyses = list(pool.map(lambda key: analyze(method, ranges, x, finite[key][0], seed), outputs))
    for key, found in zip(outputs, analyses, strict=True):
        indices[key], mapped[key] = found["indices"], finite[key][1]
        if found["second_order"]:
            second[key] = found["second_order"]
        if found["constant"]:
            constant.append(key)
    wall = time.perf_counter() - start  # sampling, evaluation and analysis
    return SensitivityResult(
        **common(config, table, wall, executor),
        method=method,
        samples=samples,
        seed=seed,
        ranges=tuple(ranges),
        indices=indices,
        second_order=second,
        mapped=mapped,
        constant=constant,
    )


__all__ = ["METHODS", "OUTPUTS", "SensitivityResult", "sensitivity", "unreliable"]
