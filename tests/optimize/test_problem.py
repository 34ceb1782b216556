"""The design problem: bounds with units, objectives, feasibility rules."""

import numpy as np
import pytest

import pneulaunch
from pneulaunch.designs import simulate_batch
from pneulaunch.optimize.problem import DesignProblem, best_index, better, ranking_value


@pytest.fixture(scope="module")
def problem():
    return DesignProblem(pneulaunch.load_config(preset="minirobot"))


def test_table_1_bounds_in_si(problem):
    assert problem.names == ["cylinder.pressure", "cylinder.volume", "valve.opening_time", "valve.area"]
    assert np.allclose(problem.lower, [1.5e6, 0.02, 0.02, 1.96625e-5])
    assert np.allclose(problem.upper, [3e6, 0.05, 0.05, 1.76625e-4])


def test_paper_objective_is_corrected_eq_22(problem):
    x = problem.variables_of(problem.config)[None, :]
    evaluation = problem.evaluate(x)
    batch = evaluation.batch
    expected = -batch.exit_velocity_m_s[0] + 0.1 * batch.peak_acceleration_m_s2[0]
    assert evaluation.objective[0] == pytest.approx(expected)
    assert evaluation.feasible[0]  # 12 m/s beats the 10 m/s design velocity


def test_non_exit_is_infeasible_with_a_graded_violation():
    config = pneulaunch.load_config(preset="minirobot", overrides=["solver.max_time=0.15"])
    problem = DesignProblem(config)
    x = np.array([[2e6, 0.03, 0.02, 9.683e-5], [2e6, 0.03, 0.02, 2e-5]])
    evaluation = problem.evaluate(x)
    assert not evaluation.feasible.any()
    assert np.isnan(evaluation.objective).all()
    assert (evaluation.violation >= 1.0).all()
    # the design that got further down the tube is less infeasible
    assert evaluation.violation[0] < evaluation.violation[1]


def test_feasibility_rules():
    f = np.array([1.0, 2.0, np.nan, np.nan])
    g = np.array([0.0, 0.0, 0.5, 2.0])
    assert better(f[[0]], g[[0]], f[[1]], g[[1]])[0]  # both feasible: objective
    assert better(f[[1]], g[[1]], f[[2]], g[[2]])[0]  # feasible beats infeasible
    assert better(f[[2]], g[[2]], f[[3]], g[[3]])[0]  # smaller violation
    assert not better(f[[3]], g[[3]], f[[0]], g[[0]])[0]
    assert best_index(f, g) == 0
    assert best_index(f[2:], g[2:]) == 0
    ranks = ranking_value(f, g)
    assert list(np.argsort(ranks)) == [0, 1, 2, 3]


@pytest.mark.parametrize(
    ("key", "bounds", "message"),
    [
        ("valve.colour", ("1", "2"), "unknown key"),
        ("valve.area", ("2e-4 m^2", "1e-4 m^2"), "upper bound must exceed"),
        ("valve.area", ("-1 m^2", "1e-4 m^2"), "must be > 0"),
        ("cylinder.pressure", ("1 MPa", "3 L"), "is not a pressure"),
        ("cylinder.gas", ("air", "helium"), "not a numeric config key"),
    ],
)
def test_bad_variables(key, bounds, message):
    config = pneulaunch.load_config(preset="minirobot")
    with pytest.raises(pneulaunch.ConfigError, match=message):
        DesignProblem(config, {key: bounds})


def test_any_numeric_key_is_a_variable():
    config = pneulaunch.load_config(preset="minirobot")
    problem = DesignProblem(
        config, {"environment.depth": ("0 m", "30 m"), "valve.closing_time": ("0.1 s", "1 s")}
    )
    evaluation = problem.evaluate(np.array([[0.0, 1.0], [30.0, 1.0], [14.2, 0.1]]), ["gas_used_kg"])
    v = evaluation.batch.exit_velocity_m_s
    assert v[0] > v[1]  # deeper is slower
    assert evaluation.batch.gas_used_kg[2] < evaluation.batch.gas_used_kg[0]  # early closing saves gas


@pytest.mark.parametrize(
    ("constraint", "value", "quantity"),
    [
        ("max_acceleration", "100 m/s^2", "peak_acceleration_m_s2"),
        ("max_tube_pressure", "0.45 MPa", "peak_tube_pressure_pa"),
    ],
)
def test_upper_constraints_flag_violations(constraint, value, quantity):
    config = pneulaunch.load_config(
        preset="minirobot", overrides=[f"optimize.constraints.{constraint}={value}"]
    )
    problem = DesignProblem(config)
    evaluation = problem.evaluate(problem.variables_of(config)[None, :])
    assert evaluation.violations[constraint][0] > 0  # minirobot: 140 m/s^2, 0.48 MPa
    assert not evaluation.feasible[0]


def test_min_cylinder_pressure_constraint():
    config = pneulaunch.load_config(
        preset="minirobot", overrides=["optimize.constraints.min_cylinder_pressure=1.9 MPa"]
    )
    problem = DesignProblem(config)
    evaluation = problem.evaluate(problem.variables_of(config)[None, :])
    assert evaluation.violations["min_cylinder_pressure"][0] == pytest.approx(
        (1.9e6 - 1.8009e6) / 1.9e6, rel=1e-2
    )


def test_the_batch_computes_what_the_objective_and_constraints_read_only(problem):
    """No coast closed forms and no figure the swarm does not read, in every generation."""
    assert problem.figures == ("exit_velocity_m_s", "peak_acceleration_m_s2", "final_displacement_m")
    x = problem.variables_of(problem.config)[None, :]
    evaluation = problem.evaluate(x)
    assert list(evaluation.batch.figures) == list(problem.figures)
    assert evaluation.batch.gas_used_kg is None
    full = simulate_batch(problem.config, problem.designs(x))
    assert evaluation.batch.exit_velocity_m_s[0] == full.exit_velocity_m_s[0]
    config = pneulaunch.load_config(
        preset="minirobot",
        overrides=["optimize.objective='min_gas_used'", "optimize.constraints.max_tube_pressure=1 MPa"],
    )
    assert DesignProblem(config).figures == (  # the preset's min_exit_velocity, then the pressure
        "gas_used_kg",
        "final_displacement_m",
        "exit_velocity_m_s",
        "peak_tube_pressure_pa",
    )


def test_a_design_s_config_is_the_one_its_overrides_give(problem):
    from pneulaunch.config import apply_overrides, parse_config

    x = np.array([2.1e6, 0.031, 0.027, 1.1e-4])
    overrides = [f"{name}={value!r}" for name, value in zip(problem.names, x.tolist(), strict=True)]
    expected = parse_config(apply_overrides(problem.config.to_dict(), overrides))
    assert problem.config_for(x) == expected
