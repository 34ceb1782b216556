"""Issue 22: the reference solver's compiled RK45 (pneulaunch.solvers.explicit) is scipy's RK45.

The air dart with the gas-dynamic column ahead takes about 4,000 RK45 steps; in compiled code
they must give what scipy's ``solve_ivp`` gives with the same method, tolerances and events:
its tableau and dense output, its steps, its event times, the launch's figures and histories.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import RK45, solve_ivp
from test_reference_methods import dart

import pneulaunch
from pneulaunch import events, parts
from pneulaunch.model import N_SCALARS, initial_state, parameters_to_row, state_scales
from pneulaunch.parameters import parameters_from_config
from pneulaunch.solvers import _kernel, explicit, integrand
from pneulaunch.solvers.compiled import compiled_modules


def test_the_tableau_and_the_dense_output_are_scipys():
    np.testing.assert_array_equal(explicit.P, RK45.P)
    kernel = {
        "C": [0.0, _kernel.C2, _kernel.C3, _kernel.C4, _kernel.C5, 1.0],
        "B": [_kernel.B1, 0.0, _kernel.B3, _kernel.B4, _kernel.B5, _kernel.B6],
        "E": [-e for e in (_kernel.E1, 0.0, _kernel.E3, _kernel.E4, _kernel.E5, _kernel.E6, _kernel.E7)],
    }
    for name, values in kernel.items():
        np.testing.assert_allclose(values, getattr(RK45, name), rtol=1e-15, atol=0, err_msg=name)


@pytest.fixture(scope="module")
def moving_dart():
    """The exiting dart's parameters and the compiled twin of its part set, from rest."""
    params = parameters_from_config(dart("cylinder.pressure=100 psig"))
    twin = compiled_modules(parts.in_use(params))
    return params, twin


def test_a_segment_is_solve_ivps_rk45(moving_dart):
    """From rest to the first watched event (the head at the muzzle): the same steps, the same
    event time, the same interpolant, as solve_ivp with RK45 on the same compiled derivative."""
    params, twin = moving_dart
    row = parameters_to_row(params)
    arrays = tuple(np.ascontiguousarray(a) for a in params[N_SCALARS:])
    y0 = initial_state(params)
    atol = 1e-9 * state_scales(params)
    kinds = [events.HEAD_OUT]
    fun = twin["pneulaunch.solvers.integrand"]._row_derivative

    def head_out(t, y, *args):
        return twin["pneulaunch.solvers.integrand"]._row_event(events.HEAD_OUT, t, y, row, arrays)

    head_out.terminal, head_out.direction = True, 1.0
    ours = explicit.segment(
        twin["pneulaunch.solvers.explicit"], row, arrays, (0.0, 0.05), y0, 1e-9, atol, kinds, 0.0, True
    )
    theirs = solve_ivp(
        fun,
        (0.0, 0.05),
        y0,
        method="RK45",
        rtol=1e-9,
        atol=atol,
        events=[head_out],
        dense_output=True,
        args=(row, arrays, True, False),
    )
    assert ours.status == theirs.status == 1
    assert len(ours.t) == len(theirs.t) > 500
    assert abs(ours.nfev - theirs.nfev) <= 12
    # not bit for bit: the stages sum in another order (the kernel's loops, scipy's np.dot), and
    # the error estimate, a difference of stages 1e-9 of their size, lifts those 1e-16 to about
    # 1e-7 of itself, so the step sizes differ by some 1e-9
    np.testing.assert_allclose(ours.t, theirs.t, rtol=1e-7, atol=0)
    assert ours.t_events[0][0] == pytest.approx(theirs.t_events[0][0], rel=1e-12)
    scale = np.abs(theirs.y).max(axis=1, keepdims=True) + atol[:, None]
    assert (np.abs(ours.y - theirs.y) / scale).max() < 1e-9
    inside = np.linspace(0.0, float(ours.t[-1]), 397)
    assert (np.abs(ours.sol(inside) - theirs.sol(inside)) / scale).max() < 1e-9
    # at a step's end the interpolant is the step's state (to its rounding: y_old + h Q (1,1,1,1))
    assert (np.abs(ours.sol(ours.t[:-1]) - ours.y[:, :-1]) / scale).max() < 1e-12


def test_the_launch_gives_solve_ivps_figures(monkeypatch):
    """The whole exiting dart with the compiled steps and with solve_ivp's: every event, the
    summary's figures and the histories agree to the tolerance's size."""
    config = dart("cylinder.pressure=100 psig")
    compiled = pneulaunch.simulate(config)
    assert compiled.solver["method"] == "RK45"
    made = integrand.integrand

    def without_stepper(params, method, *model_code):
        return made(params, method, *model_code)._replace(stepper=None)

    monkeypatch.setattr("pneulaunch.solvers.reference.integrand", without_stepper)
    scipy = pneulaunch.simulate(config)
    assert [e.name for e in compiled.events] == [e.name for e in scipy.events]
    for ours, theirs in zip(compiled.events, scipy.events, strict=True):
        assert ours.time == pytest.approx(theirs.time, rel=1e-9, abs=1e-12)
    for key in ("exit_velocity_m_s", "exit_time_s", "peak_acceleration_m_s2", "peak_velocity_m_s"):
        assert compiled.summary[key] == pytest.approx(scipy.summary[key], rel=1e-9), key
    velocity = np.interp(scipy["time"], compiled["time"], compiled["velocity"])
    assert np.abs(velocity - scipy["velocity"]).max() < 1e-6 * scipy.summary["exit_velocity_m_s"]
    assert abs(compiled.solver["rhs_evaluations"] - scipy.solver["rhs_evaluations"]) < 200


def test_a_stalled_dart_is_held_where_solve_ivps_is(monkeypatch):
    """The stalled dart stops, starts and settles: the same events and the same final state."""
    compiled = pneulaunch.simulate(dart())
    made = integrand.integrand
    monkeypatch.setattr(
        "pneulaunch.solvers.reference.integrand", lambda p, m, *code: made(p, m, *code)._replace(stepper=None)
    )
    scipy = pneulaunch.simulate(dart())
    assert [e.name for e in compiled.events] == [e.name for e in scipy.events]
    for ours, theirs in zip(compiled.events, scipy.events, strict=True):
        assert ours.time == pytest.approx(theirs.time, rel=1e-6, abs=1e-9)
    for key in ("final_displacement_m", "peak_velocity_m_s", "peak_acceleration_m_s2"):
        assert compiled.summary[key] == pytest.approx(scipy.summary[key], rel=1e-8), key
