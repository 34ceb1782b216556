"""The paper's PSO: reproducible, resumable, and finding the optimum that DE and a grid find."""

import json

import numpy as np
import pytest

import pneulaunch
from pneulaunch.config import OptimizeConfig
from pneulaunch.optimize import optimize
from pneulaunch.optimize.problem import DesignProblem, best_index
from pneulaunch.optimize.pso import SwarmState, initial_state, run_pso, step

COARSE = {"cylinder.pressure": ("1.5 MPa", "3 MPa"), "valve.area": ("1.96625e-5 m^2", "1.76625e-4 m^2")}


@pytest.fixture(scope="module")
def coarse_config():
    data = pneulaunch.load_config(preset="minirobot").to_dict()
    data["optimize"]["variables"] = {k: list(v) for k, v in COARSE.items()}
    return pneulaunch.load_config(data)


def test_same_seed_same_result_bit_for_bit(coarse_config):
    a = optimize(coarse_config, particles=20, generations=25, seed=7)
    b = optimize(coarse_config, particles=20, generations=25, seed=7)
    assert a.best == b.best
    assert a.history == b.history
    c = optimize(coarse_config, particles=20, generations=25, seed=8)
    assert c.best != a.best


def test_resume_ends_where_an_uninterrupted_run_ends(coarse_config, tmp_path):
    problem = DesignProblem(coarse_config)
    settings = OptimizeConfig(particles=12, generations=30, seed=3, checkpoint_every=5)
    uninterrupted = run_pso(problem, settings)

    checkpoint = tmp_path / "checkpoint.json"

    class InterruptError(Exception):
        pass

    def stop_at_17(state):
        if state.generation == 17:
            raise InterruptError

    with pytest.raises(InterruptError):
        run_pso(problem, settings, checkpoint=checkpoint, progress=stop_at_17)
    saved = SwarmState.from_json(checkpoint.read_text())
    assert saved.generation == 15  # the last checkpoint before the interruption
    resumed = run_pso(problem, settings, checkpoint=checkpoint, resume=True)
    assert resumed.generation == 30
    assert np.array_equal(resumed.best_x, uninterrupted.best_x)
    assert np.array_equal(resumed.x, uninterrupted.x)
    assert resumed.history == uninterrupted.history


def test_positions_stay_in_bounds_and_velocities_limited(coarse_config):
    problem = DesignProblem(coarse_config)
    settings = OptimizeConfig(particles=15, generations=1, seed=1, inertia=3.0, cognitive=4.0, social=4.0)
    state = initial_state(problem, settings)
    v_max = settings.velocity_limit * (problem.upper - problem.lower)
    for _ in range(10):
        state = step(problem, settings, state)
        assert np.all(state.x >= problem.lower) and np.all(state.x <= problem.upper)
        assert np.all(np.abs(state.v) <= v_max * (1 + 1e-12))


def test_checkpoint_round_trip_is_exact(coarse_config):
    problem = DesignProblem(coarse_config)
    state = initial_state(problem, OptimizeConfig(particles=6, seed=2))
    again = SwarmState.from_json(state.to_json())
    assert np.array_equal(again.x, state.x) and again.rng_state == state.rng_state


def test_pso_de_and_grid_agree_on_a_coarse_problem(coarse_config):
    """Two variables, the paper's objective, the 10 m/s design velocity binding at the optimum."""
    problem = DesignProblem(coarse_config)
    pressures = np.linspace(problem.lower[0], problem.upper[0], 150)
    areas = np.linspace(problem.lower[1], problem.upper[1], 150)
    grid = np.array([(p, a) for p in pressures for a in areas])
    evaluation = problem.evaluate(grid)
    k = best_index(evaluation.objective, evaluation.violation)
    grid_best = evaluation.objective[k]

    pso = optimize(coarse_config, particles=30, generations=200, seed=0)
    de = optimize(coarse_config, algorithm="de", particles=30, generations=200, seed=0)
    assert pso.feasible and de.feasible
    assert de.objective == pytest.approx(pso.objective, rel=1e-5)
    # no grid point beats them; the grid's best lies next to their optimum
    assert pso.objective <= grid_best
    assert grid_best - pso.objective < 5e-3 * abs(grid_best)
    for j, name in enumerate(problem.names):
        span = problem.upper[j] - problem.lower[j]
        assert abs(pso.best[name] - grid[k][j]) < 0.05 * span
        assert abs(pso.best[name] - de.best[name]) < 1e-3 * span
    assert pso.summary["exit_velocity_m_s"] == pytest.approx(10.0, rel=1e-3)  # on the constraint


def test_other_objectives(coarse_config):
    paper = optimize(coarse_config, particles=20, generations=30)
    fastest = optimize(coarse_config, particles=20, generations=30, objective="max_exit_velocity")
    thrifty = optimize(coarse_config, particles=20, generations=30, objective="min_gas_used")
    gentle = optimize(coarse_config, particles=20, generations=30, objective="min_peak_acceleration")
    assert fastest.summary["exit_velocity_m_s"] > paper.summary["exit_velocity_m_s"]
    assert thrifty.summary["gas_used_kg"] <= paper.summary["gas_used_kg"] + 1e-9
    assert gentle.summary["peak_acceleration_m_s2"] <= paper.summary["peak_acceleration_m_s2"] + 1e-6
    assert fastest.best["cylinder.pressure"] == pytest.approx(3e6)  # the upper bound


def test_g_limit_constraint_is_respected(coarse_config):
    data = coarse_config.to_dict()
    data["optimize"]["constraints"] = {"max_acceleration": "100 m/s^2"}
    data["optimize"]["objective"] = "max_exit_velocity"
    result = optimize(pneulaunch.load_config(data), particles=20, generations=40)
    assert result.feasible
    assert result.summary["peak_acceleration_m_s2"] <= 100 * (1 + 2e-3)  # batch vs reference peak


def test_result_json_and_save(coarse_config, tmp_path):
    result = optimize(coarse_config, particles=10, generations=5)
    data = json.loads(json.dumps(result.to_dict(), allow_nan=False))
    assert set(data) >= {"best", "objective", "summary", "evaluations", "generations", "wall_time_s", "seed"}
    assert set(data["best"]) == set(COARSE)
    assert data["evaluations"] == 10 * 6
    paths = result.save(tmp_path)
    header = paths["convergence_csv"].read_text().splitlines()[0]
    assert header.startswith("generation [-],best_objective [m/s]")
    assert paths["comparison_plot"].read_bytes()[:4] == b"\x89PNG"
    again = pneulaunch.load_config(paths["best_config"])
    assert again.cylinder.pressure == pytest.approx(result.best["cylinder.pressure"])
