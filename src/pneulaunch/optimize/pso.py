"""The paper's particle swarm optimization (Section 2.2.4, settings of Section 3.1).

Written here rather than taken from a library because the point is to reproduce the paper's
algorithm exactly, with its corrections, and to make it bit-reproducible and resumable:

- velocity, eq. (23): v^k = w v^(k-1) + c1 r1 (p - x^(k-1)) + c2 r2 (g - x^(k-1)),
  r1, r2 uniform in [0, 1) per particle and per variable;
- velocity limit: each component clipped to +-v_max, v_max = velocity_limit x (upper - lower);
- position, eq. (24) corrected: x^k = x^(k-1) + v^k (the paper prints v^(k-1));
- bound handling ("absorbing walls"): a component that leaves its range is put back on the
  bound and its velocity set to zero;
- personal and global bests updated by the feasibility rules of :mod:`.problem`;
- initial positions uniform in the bounds, initial velocities uniform in [-v_max, v_max].

All random numbers come from one ``numpy.random.Generator`` (PCG64) seeded with ``seed``, in a
fixed order, so a seed gives the same result bit for bit. The settings are the ``[optimize]``
table itself (:class:`~pneulaunch.config.OptimizeConfig`: N = 50, w = 0.8, c1 = c2 = 2,
v_max = 0.2, G = 500 by default, Section 3.1). The state is checkpointed as JSON
(floats written with ``repr``, exact) together with the generator's state; resuming continues
the same sequence and ends exactly where an uninterrupted run ends.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pneulaunch.config import OptimizeConfig
from pneulaunch.optimize.problem import DesignProblem, best_index, better

CHECKPOINT_VERSION = 2  # 2: the checkpoint records the problem it belongs to


@dataclass
class SwarmState:
    """Everything needed to continue a run."""

    generation: int
    x: np.ndarray
    v: np.ndarray
    f: np.ndarray
    g: np.ndarray
    best_x: np.ndarray  # personal bests
    best_f: np.ndarray
    best_g: np.ndarray
    rng_state: dict[str, Any]
    evaluations: int
    history: dict[str, list[float]] = field(default_factory=dict)
    problem: dict[str, Any] = field(default_factory=dict)  # run_fingerprint() of the run

    def to_json(self) -> str:
        def arr(a: np.ndarray) -> list:
            return [None if not np.isfinite(v) else float(v) for v in np.ravel(a)]

        data = {
            "version": CHECKPOINT_VERSION,
            "generation": self.generation,
            "shape": list(self.x.shape),
            **{k: arr(getattr(self, k)) for k in ("x", "v", "f", "g", "best_x", "best_f", "best_g")},
            "rng_state": self.rng_state,
            "evaluations": self.evaluations,
            "problem": self.problem,
            "history": {
                k: [None if not np.isfinite(v) else v for v in vals] for k, vals in self.history.items()
            },
        }
        return json.dumps(data)

    @classmethod
    def from_json(cls, text: str) -> SwarmState:
        data = json.loads(text)
        if data.get("version") != CHECKPOINT_VERSION:
            raise ValueError(
                f"checkpoint: version {data.get('version')} (this pneulaunch writes {CHECKPOINT_VERSION}; "
                "the older one does not record its problem); run without --resume"
            )
        shape = tuple(data["shape"])

        def arr(key: str, matrix: bool) -> np.ndarray:
            values = np.array([np.nan if v is None else v for v in data[key]], dtype=float)
            return values.reshape(shape) if matrix else values

        return cls(
            generation=int(data["generation"]),
            x=arr("x", True),
            v=arr("v", True),
            f=arr("f", False),
            g=arr("g", False),
            best_x=arr("best_x", True),
            best_f=arr("best_f", False),
            best_g=arr("best_g", False),
            rng_state=data["rng_state"],
            evaluations=int(data["evaluations"]),
            problem=data.get("problem", {}),
            history={k: [np.nan if v is None else v for v in vals] for k, vals in data["history"].items()},
        )


def _record(state: SwarmState) -> None:
    k = best_index(state.best_f, state.best_g)
    feasible = state.g <= 0
    h = state.history
    h.setdefault("generation", []).append(state.generation)
    h.setdefault("best_objective", []).append(float(state.best_f[k]) if state.best_g[k] <= 0 else np.nan)
    h.setdefault("best_violation", []).append(float(state.best_g[k]))
    h.setdefault("mean_objective", []).append(float(np.mean(state.f[feasible])) if feasible.any() else np.nan)
    h.setdefault("feasible_fraction", []).append(float(np.mean(feasible)))
    h.setdefault("evaluations", []).append(state.evaluations)


def initial_state(problem: DesignProblem, settings: OptimizeConfig) -> SwarmState:
    """Generation 0: random positions and velocities, evaluated."""
    rng = np.random.default_rng(settings.seed)
    lower, upper = problem.lower, problem.upper
    n, d = settings.particles, problem.dimension
    v_max = settings.velocity_limit * (upper - lower)
    x = lower + rng.random((n, d)) * (upper - lower)
    v = -v_max + rng.random((n, d)) * 2.0 * v_max
    result = problem.evaluate(x)
    state = SwarmState(
        generation=0,
        x=x,
        v=v,
        f=result.objective,
        g=result.violation,
        best_x=x.copy(),
        best_f=result.objective.copy(),
        best_g=result.violation.copy(),
        rng_state=rng.bit_generator.state,
        evaluations=n,
    )
    _record(state)
    return state


def step(problem: DesignProblem, settings: OptimizeConfig, state: SwarmState) -> SwarmState:
    """One generation: eqs. (23)-(24), bounds, evaluation, best updates."""
    rng = np.random.default_rng()
    rng.bit_generator.state = state.rng_state
    lower, upper = problem.lower, problem.upper
    v_max = settings.velocity_limit * (upper - lower)
    k = best_index(state.best_f, state.best_g)
    swarm_best = state.best_x[k]
    r1 = rng.random(state.x.shape)
    r2 = rng.random(state.x.shape)
    v = (
        settings.inertia * state.v
        + settings.cognitive * r1 * (state.best_x - state.x)
        + settings.social * r2 * (swarm_best - state.x)
    )
    v = np.clip(v, -v_max, v_max)
    x = state.x + v  # eq. (24) with the new velocity
    outside = (x < lower) | (x > upper)
    x = np.clip(x, lower, upper)
    v = np.where(outside, 0.0, v)
    result = problem.evaluate(x)
    f, g = result.objective, result.violation
    improved = better(f, g, state.best_f, state.best_g)
    new = SwarmState(
        generation=state.generation + 1,
        x=x,
        v=v,
        f=f,
        g=g,
        best_x=np.where(improved[:, None], x, state.best_x),
        best_f=np.where(improved, f, state.best_f),
        best_g=np.where(improved, g, state.best_g),
        rng_state=rng.bit_generator.state,
        evaluations=state.evaluations + len(x),
        history=state.history,
        problem=state.problem,
    )
    _record(new)
    return new


def run_pso(
    problem: DesignProblem,
    settings: OptimizeConfig,
    *,
    checkpoint: Path | None = None,
    resume: bool = False,
    progress: Callable[[SwarmState], None] | None = None,
) -> SwarmState:
    """Run the swarm for ``settings.generations`` generations (from a checkpoint if ``resume``).

    ``checkpoint``: a JSON file written every ``settings.checkpoint_every`` generations and at
    the end. ``progress`` is called after every generation with the state.
    """
    fingerprint = run_fingerprint(problem, settings)
    if resume:
        if checkpoint is None or not checkpoint.exists():
            raise FileNotFoundError(f"no checkpoint to resume from: {checkpoint}")
        try:
            state = SwarmState.from_json(checkpoint.read_text(encoding="utf-8"))
        except (ValueError, KeyError) as error:  # JSONDecodeError is a ValueError
            raise ValueError(
                f"--resume: {checkpoint} is not a checkpoint this pneulaunch reads ({error})"
            ) from None
        differences = fingerprint_differences(state.problem, fingerprint)
        if differences:
            raise ValueError(
                f"--resume: {checkpoint} is of another problem ({'; '.join(differences)}); run without "
                "--resume, or into another --out"
            )
        if state.generation > settings.generations:
            raise ValueError(
                f"--resume: {checkpoint} is at generation {state.generation}, past the "
                f"{settings.generations} asked (ask for {state.generation} or more to continue it)"
            )
    else:
        state = initial_state(problem, settings)
        state.problem = fingerprint
    if progress is not None:
        progress(state)
    try:
        while state.generation < settings.generations:
            state = step(problem, settings, state)
            if progress is not None:
                progress(state)
            if checkpoint is not None and state.generation % settings.checkpoint_every == 0:
                _write(checkpoint, state)
    except KeyboardInterrupt:
        if checkpoint is not None:  # keep what was computed: --resume continues from here
            _write(checkpoint, state)
        raise
    if checkpoint is not None:
        _write(checkpoint, state)
    return state


def run_fingerprint(problem: DesignProblem, settings: OptimizeConfig) -> dict[str, Any]:
    """Everything that makes a run the run it is, JSON-ready: the launcher (a hash of its
    config), the variables and their bounds, the objective and constraints, the algorithm and
    its settings, the seed. Not the generations (a run may be continued) nor how often it is
    checkpointed."""
    import hashlib

    launcher = problem.config.to_dict()
    for key in ("optimize", "name", "description"):
        launcher.pop(key, None)
    digest = hashlib.sha256(json.dumps(launcher, sort_keys=True).encode()).hexdigest()[:16]
    return {
        "launcher": digest,
        "variables": {
            n: [float(lo), float(hi)]
            for n, lo, hi in zip(problem.names, problem.lower, problem.upper, strict=True)
        },
        "objective": problem.objective_name,
        "alpha": problem.alpha,
        "constraints": problem.constraints.model_dump(),
        "algorithm": settings.algorithm,
        "particles": settings.particles,
        "inertia": settings.inertia,
        "cognitive": settings.cognitive,
        "social": settings.social,
        "velocity_limit": settings.velocity_limit,
        "seed": settings.seed,
    }


def fingerprint_differences(old: dict[str, Any], new: dict[str, Any]) -> list[str]:
    """What differs between two :func:`run_fingerprint` s, one phrase per key."""
    differences = []
    for key in sorted(set(old) | set(new)):
        a, b = old.get(key), new.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            differences += [f"{key}.{d}" for d in fingerprint_differences(a, b)]
        elif a != b:
            if key == "launcher":
                differences.append("the launcher's config changed")
            else:
                differences.append(f"{key}: {a!r} then, {b!r} now")
    return differences


def _write(path: Path, state: SwarmState) -> None:
    """Write the checkpoint atomically (a unique temporary name, then a rename: an interrupted
    write never leaves half a checkpoint, and two writers never share a temporary file)."""
    from pneulaunch.output import write_text

    path.parent.mkdir(parents=True, exist_ok=True)
    write_text(path, state.to_json())
