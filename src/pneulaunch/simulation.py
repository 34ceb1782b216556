"""One launch of a config: its parameters and solver options to the reference solver, back as a
:class:`~pneulaunch.result.Result` (the facade's :func:`pneulaunch.simulate`).

The solver (:mod:`pneulaunch.solvers.reference`) takes model parameters and options and knows no
config; this is where a config meets it, and where the run's validity warnings are read (they
name the configured gas). The histories are sampled when first read (``Result.histories``).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from pneulaunch import parts, thermo
from pneulaunch.config import LaunchConfig
from pneulaunch.model import T_B, cylinder_pressure
from pneulaunch.parameters import ahead_model, parameters_from_config
from pneulaunch.parts import LaunchParameters
from pneulaunch.result import LazyHistories, Outcome, Result
from pneulaunch.solvers.reference import ReferenceRun, SolverOptions, integrate


def solver_options(config: LaunchConfig) -> SolverOptions:
    """The reference solver's options of ``config.solver``."""
    s = config.solver
    return SolverOptions(s.method, s.rtol, s.atol, s.max_time, s.output_interval, s.model_code)


def simulate(config: LaunchConfig, cancelled: Callable[[], bool] | None = None) -> Result:
    """Simulate one launch with the reference integrator and return its :class:`Result`.

    A launch that fails physically (the robot never leaves the tube before
    ``solver.max_time``) is a result with ``outcome == "stalled"`` and a reason, not an error;
    one that fails numerically (an input far outside the model's range) has ``"failed"`` and
    the integrator's reason, and no floating-point warnings on the way.

    ``cancelled``, where given, is asked as the launch goes (between the integrator's steps);
    once it answers True the launch stops with :class:`~pneulaunch.errors.CancelledError`.
    """
    params = parameters_from_config(config)
    run = integrate(params, solver_options(config), config.cylinder.gas, cancelled)
    return Result(
        config=config,
        outcome=Outcome(run.outcome),
        reason=run.reason,
        histories=LazyHistories(run.histories),
        summary=run.summary,
        events=run.events,
        balances=run.balances,
        solver=run.solver,
        warnings=validity_warnings(config, params, run),
    )


def validity_warnings(config: LaunchConfig, params: LaunchParameters, run: ReferenceRun) -> list[str]:
    """The run's :func:`pneulaunch.physics.validity.warnings_for`: the cylinder gas at the start
    and at the end, the robot against the speed of sound in the tube gas behind it (the largest
    Mach number over the integrator's steps), the coldest gas over the steps against the triple
    point; the histories are sampled here only for a heat model's check."""
    from pneulaunch.physics import validity

    mach, speed = run.largest_mach
    found = []
    if config.environment.medium == "air":
        sound = math.sqrt(params.ahead_kappa * params.ambient_pressure / params.medium_density)
        ahead = validity.ahead_warning(ahead_model(config), float(run.summary["peak_velocity_m_s"]), sound)
        found += [ahead] if ahead else []
    if parts.PARTS_BY_NAME["heat"].on(params):  # the histories sampled only for a heat model
        found += heat_warnings(config, params, run.histories())
    if thermo.is_real(params):  # no ideal-gas check, only the lumped tube's
        return found + validity.warnings_for(config.cylinder.gas, [], mach, speed)
    for vessel in ("cylinder", "tube"):  # the coldest gas over the integrator's steps
        cold = validity.below_triple_point(config.cylinder.gas, vessel, np.array([run.coldest[vessel]]))
        found += [cold] if cold else []
    states = [("cylinder at the start", params.cylinder_pressure, params.initial_temperature)]
    y = run.final_state
    with np.errstate(all="ignore"):
        end = float(cylinder_pressure(y, params)), float(y[T_B])
    if np.isfinite(end).all():
        states.append(("cylinder at the end", end[0], end[1]))
    return found + validity.warnings_for(config.cylinder.gas, states, mach, speed)


def heat_warnings(config: LaunchConfig, params: LaunchParameters, histories: dict) -> list[str]:
    """:func:`pneulaunch.physics.validity.heat_warning` of each vessel with a heat model, against
    :func:`pneulaunch.physics.heat.heat_bound` of its wall over the run."""
    from pneulaunch.physics import heat, validity

    found = []
    time, p = histories["time"], params
    common = (p.gas_conductivity, p.gas_viscosity, p.cp, p.kappa, p.gravity, p.initial_temperature)
    for vessel in ("cylinder", "tube"):
        model = config.heat_transfer.model_of(vessel)
        if model == "adiabatic":
            continue
        pressure = histories[f"{vessel}_pressure"]
        if vessel == "cylinder":
            density = histories["cylinder_mass"][0] / p.cylinder_volume
            ratio = pressure[0] / np.min(pressure)
            bound = heat.heat_bound(*common, density, p.cylinder_wall_area, ratio)
        else:
            bore = math.sqrt(4.0 * p.bore_area / math.pi)
            density = np.max(pressure) / (p.R * p.initial_temperature)
            area = heat.tube_wall_area(float(np.max(histories["tube_gas_volume"])), p.bore_area, bore)
            ratio = max(p.cylinder_pressure / np.min(pressure), np.max(pressure) / pressure[0])
            speed = float(np.max(np.abs(histories["velocity"])))
            bound = heat.heat_bound(*common, density, area, ratio, speed, bore)
        warning = validity.heat_warning(vessel, model, time, histories[f"heat_into_{vessel}"], bound)
        found += [warning] if warning else []
    return found


__all__ = ["simulate", "solver_options"]
