"""NSGA-II fronts: non-dominated, feasible, and the paper's optimum close to the front."""

import numpy as np
import pytest

import pneulaunch
from pneulaunch.optimize.pareto import pareto_front
from pneulaunch.optimize.problem import DesignProblem

TABLE_2 = {
    "cylinder.pressure": 2e6,
    "cylinder.volume": 0.03,
    "valve.opening_time": 0.02,
    "valve.area": 9.683e-5,
}


@pytest.fixture(scope="module")
def front():
    problem = DesignProblem(pneulaunch.load_config(preset="minirobot"))
    return pareto_front(problem, population=60, generations=60, seed=1, reference_design=TABLE_2)


def test_front_is_feasible_and_non_dominated(front):
    o = front.objectives
    f = np.column_stack([-o["exit_velocity_m_s"], o["peak_acceleration_m_s2"], o["gas_used_kg"]])
    assert len(f) > 10
    assert (o["exit_velocity_m_s"] >= 10.0 - 1e-6).all()  # the design velocity constraint
    for i in range(len(f)):
        dominated = np.all(f <= f[i], axis=1) & np.any(f < f[i], axis=1)
        assert not dominated.any()


def test_paper_optimum_is_near_the_front(front):
    """Table 2 trades velocity for acceleration about as well as the front does."""
    o = front.objectives
    ref = front.reference
    accel_at_ref_velocity = np.interp(
        ref["exit_velocity_m_s"], o["exit_velocity_m_s"], o["peak_acceleration_m_s2"]
    )
    assert ref["peak_acceleration_m_s2"] == pytest.approx(accel_at_ref_velocity, rel=0.05)


def test_reproducible(front):
    problem = front.problem
    again = pareto_front(problem, population=60, generations=60, seed=1)
    assert np.array_equal(again.designs, front.designs)
