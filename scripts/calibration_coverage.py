"""How often the calibration's 95 % intervals cover what made the data (docs/experiment.md).

Shots are made by the model with a known truth and a relative scatter, fitted, and each
interval is checked against the truth over repeated draws:

- ``one-key``: one series of three shots at 2 MPa trains ``robot.thrust_efficiency`` (0.55);
  a series at 2.6 MPa is held out. Checked: the key's profile interval and the old bootstrap's
  (40 refits), the held-out series' interval of one new shot and of the mean of its shots.
- ``two-keys``: three series of three shots at 1.6, 2 and 2.4 MPa train the thrust efficiency
  (0.55) and the seal friction (1060 N); a series at 2.8 MPa is held out.

Run: python scripts/calibration_coverage.py [--draws 400] [--out docs/data/calibration-coverage.json]
(about 6 minutes for the default draws on one core). Each figure comes with its binomial 95 %
interval (Clopper-Pearson) over the draws.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from scipy.stats import beta

import pneulaunch
from pneulaunch.experiment.calibrate import Series, calibrate
from pneulaunch.solvers.batch import simulate_batch

EFFICIENCY, FRICTION = "robot.thrust_efficiency", "robot.seal_friction"
TRUTH = {EFFICIENCY: 0.55, FRICTION: 1060.0}
RELATIVE = 0.03  # the shots' scatter, a share of the exit velocity
SCENARIOS = {
    "one-key": {"train": ["2 MPa"], "held_out": "2.6 MPa", "fit": {EFFICIENCY: [0.3, 1.0]}},
    "two-keys": {
        "train": ["1.6 MPa", "2 MPa", "2.4 MPa"],
        "held_out": "2.8 MPa",
        "fit": {EFFICIENCY: [0.3, 1.0], FRICTION: ["200 N", "2000 N"]},
    },
}


def exact(pressure: str) -> float:
    """The model's exit velocity [m/s] at ``pressure`` with the true keys."""
    overrides = [f"cylinder.pressure={pressure}"] + [f"{k}={v}" for k, v in TRUTH.items()]
    return float(simulate_batch(pneulaunch.load_config(overrides=overrides)).exit_velocity_m_s[0])


def clopper_pearson(hits: int, draws: int) -> list[float]:
    """The 95 % interval of a coverage seen ``hits`` times in ``draws``."""
    low = beta.ppf(0.025, hits, draws - hits + 1) if hits else 0.0
    high = beta.ppf(0.975, hits + 1, draws - hits) if hits < draws else 1.0
    return [float(low), float(high)]


def draw(spec: dict, velocities: dict[str, float], seed: int, refits: int) -> dict[str, bool]:
    """Whether each interval of one draw of the scenario ``spec`` holds what made its data."""
    rng = np.random.default_rng(seed)
    shots = {p: v * (1 + rng.normal(0, RELATIVE, 3)) for p, v in velocities.items()}
    fresh = velocities[spec["held_out"]] * (1 + rng.normal(0, RELATIVE))
    series = [Series(p, {"cylinder.pressure": p}, v) for p, v in shots.items()]
    config = pneulaunch.load_config()
    fit = calibrate(config, series, spec["fit"], train=spec["train"], bootstrap=refits, seed=seed)
    checks = {f"{k} profile": fit.interval_95[k] for k in spec["fit"]}
    checks |= {f"{k} bootstrap": fit.bootstrap_interval_95[k] for k in spec["fit"] if refits}
    found = {key: low <= TRUTH[key.split()[0]] <= high for key, (low, high) in checks.items()}
    held = fit.series[-1]
    low, high = held["predicted_interval_95_m_s"]
    found["held-out one shot"] = low <= fresh <= high
    found["held-out mean of 3"] = bool(held["measured_within_95"])
    return found


def scenario(name: str, draws: int, refits: int) -> dict[str, object]:
    """The coverage of each interval of the scenario ``name`` over ``draws`` draws."""
    spec = SCENARIOS[name]
    velocities = {p: exact(p) for p in [*spec["train"], spec["held_out"]]}
    hits: dict[str, int] = {}
    for seed in range(draws):
        for key, hit in draw(spec, velocities, seed, refits).items():
            hits[key] = hits.get(key, 0) + int(hit)
    report: dict[str, object] = {"draws": draws, "bootstrap_refits": refits}
    for key, h in hits.items():
        report[key] = {"coverage": h / draws, "interval_95": clopper_pearson(h, draws)}
    return report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--draws", type=int, default=400)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    report = {
        "relative_scatter": RELATIVE,
        "truth": TRUTH,
        "one-key": scenario("one-key", args.draws, refits=40),
        "two-keys": scenario("two-keys", args.draws // 2, refits=0),
    }
    text = json.dumps(report, indent=2)
    print(text)
    if args.out is not None:
        args.out.write_text(text + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
