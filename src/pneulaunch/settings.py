"""The run-settings tables of the config: ``[solver]``, ``[coast]`` and ``[optimize]`` (re-exported by
:mod:`pneulaunch.config`, which holds the launcher's own tables)."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, Field, model_validator

from pneulaunch.quantities import Time, quantity, strict

MAX_SAMPLES = 1_000_000  # stored samples of each history: 1e6 x 28 histories is 220 MB


class SolverConfig(BaseModel):
    """``[solver]``: the reference integrator."""

    model_config = strict()
    max_time: Time = Field(2.0, description="simulated time after which the run ends as stalled [s]")
    rtol: Annotated[float, quantity("", gt=0, le=0.1)] = Field(1e-9, description="relative tolerance [-]")
    atol: Annotated[float, quantity("", gt=0, le=0.1)] = Field(
        1e-9, description="absolute tolerance on the states scaled by their initial sizes [-]"
    )
    method: Literal["DOP853", "RK45", "Radau", "LSODA", "BDF"] = Field(
        "LSODA",
        description="scipy solve_ivp method (LSODA switches to a stiff method when needed; with the "
        "gas-dynamic air ahead the default LSODA is RK45, which gets through the column's ringing)",
    )
    output_interval: Time = Field(2e-4, description="spacing of the stored histories [s]")
    model_code: Literal["auto", "compiled"] = Field(
        "auto",
        description="the model's code the integrator calls: auto, its Python functions unless the "
        "part set needs their numba twins (a real gas, the gas-dynamic air ahead); compiled, the twins "
        "always (the same figures, a launch and its histories 2-10 x faster, but numba loads in about "
        "2 s and a part set compiles once, about 15 s: for a process that launches many times)",
    )

    @model_validator(mode="after")
    def _check_samples(self) -> SolverConfig:
        samples = self.max_time / self.output_interval
        if samples > MAX_SAMPLES:
            raise ValueError(
                f"output_interval: {self.output_interval:g} s over max_time = {self.max_time:g} s stores "
                f"{samples:.3g} samples of each history; at most {MAX_SAMPLES:,} (give output_interval >= "
                f"{self.max_time / MAX_SAMPLES:.3g} s)"
            )
        return self


class CoastConfig(BaseModel):
    """``[coast]``: the robot's glide after exit (:mod:`pneulaunch.physics.coast`)."""

    model_config = strict()
    stop_speed: Annotated[float, quantity("m/s", gt=0)] = Field(
        0.5, description="the summary's coast_distance_to_stop_m runs until the robot is this slow [m/s]"
    )


# The paper's Table 1: the design variables and their bounds, the default of [optimize.variables].
TABLE_1_VARIABLES: dict[str, tuple[str, str]] = {
    "cylinder.pressure": ("1.5 MPa", "3 MPa"),
    "cylinder.volume": ("20 L", "50 L"),
    "valve.opening_time": ("0.02 s", "0.05 s"),
    "valve.area": ("1.96625e-5 m^2", "1.76625e-4 m^2"),
}
OBJECTIVES = ("paper", "max_exit_velocity", "min_gas_used", "min_peak_acceleration")


class ConstraintsConfig(BaseModel):
    """``[optimize.constraints]``: limits a design must respect (feasibility rules, no penalties)."""

    model_config = strict()
    min_exit_velocity: Annotated[float | None, quantity("m/s", gt=0)] = Field(
        None, description="the design velocity: exit at least this fast [m/s]"
    )
    max_acceleration: Annotated[float | None, quantity("m/s^2", gt=0)] = Field(
        None, description="the robot's g-limit: peak acceleration at most this [m/s^2]"
    )
    max_tube_pressure: Annotated[float | None, quantity("Pa", gt=0)] = Field(
        None, description="peak absolute tube pressure at most this [Pa]"
    )
    min_cylinder_pressure: Annotated[float | None, quantity("Pa", gt=0)] = Field(
        None, description="absolute cylinder pressure left after the launch at least this [Pa]"
    )


class OptimizeConfig(BaseModel):
    """``[optimize]``: design optimization (the paper's PSO, Sections 2.2 and 3.1)."""

    model_config = strict()
    objective: Literal["paper", "max_exit_velocity", "min_gas_used", "min_peak_acceleration"] = Field(
        "paper", description="'paper': minimize -v_exit + alpha * peak acceleration (eq. 22, corrected)"
    )
    alpha: Annotated[float, quantity("s", ge=0)] = Field(
        0.1, description="weight of the peak acceleration in the paper's objective [s]"
    )
    algorithm: Literal["pso", "de"] = Field("pso", description="'pso' (the paper's) or 'de' (scipy)")
    particles: int = Field(50, ge=2, description="swarm (or population) size N")
    generations: int = Field(500, ge=1, description="generations G")
    inertia: float = Field(0.8, ge=0, description="inertia weight w")
    cognitive: float = Field(2.0, ge=0, description="learning factor c1 (own best)")
    social: float = Field(2.0, ge=0, description="learning factor c2 (swarm best)")
    velocity_limit: float = Field(0.2, gt=0, le=1, description="v_max as a fraction of each range")
    seed: int = Field(0, ge=0, description="seed of the numpy random Generator")
    checkpoint_every: int = Field(25, ge=1, description="generations between checkpoints")
    variables: dict[str, tuple[Any, Any]] = Field(
        default_factory=lambda: dict(TABLE_1_VARIABLES),
        description="config key -> [lower, upper] bounds (units allowed); default Table 1",
    )
    constraints: ConstraintsConfig = Field(default_factory=ConstraintsConfig)

    @model_validator(mode="after")
    def _check_variables(self) -> OptimizeConfig:
        if not self.variables:
            raise ValueError("variables: give at least one design variable")
        return self
