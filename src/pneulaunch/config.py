"""The launch configuration: one pydantic model per TOML table, units parsed at the edge.

A config is a TOML file with the tables ``[cylinder]``, ``[valve]``, ``[tube]``, ``[robot]``,
``[environment]``, ``[leakage]`` and ``[solver]``. A bare number is SI; a string carries its
unit (``"2 MPa"``, ``"30 L"``). Every value is validated, and a bad one raises
:class:`ConfigError` with one line naming the key and what is allowed. Unknown keys are errors.
"""

from __future__ import annotations

import itertools
import math
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, Field, PrivateAttr, ValidationError, field_validator, model_validator

from pneulaunch import gastables
from pneulaunch.config_errors import format_error
from pneulaunch.errors import ConfigError
from pneulaunch.overrides import apply_overrides, parse_override
from pneulaunch.physics.environment import (
    DEFAULT_DENSITY,
    STANDARD_ATMOSPHERE,
    STANDARD_GRAVITY,
    muzzle_pressure,
)
from pneulaunch.physics.gas import GASES, STANDARD_TEMPERATURE
from pneulaunch.quantities import Length, Pressure, Volume, field_value, quantity, strict
from pneulaunch.units import UnitError, gauge_pressure, to_si

GasName = Literal["air", "nitrogen", "helium", "carbon_dioxide"]
assert set(GasName.__args__) == set(GASES)  # type: ignore[attr-defined]


class CylinderConfig(BaseModel):
    """``[cylinder]``: the high-pressure gas source."""

    model_config = strict()
    pressure: Annotated[float | None, quantity("Pa", gt=0)] = Field(
        None, description="initial absolute pressure P_B0 [Pa] (a single-phase state); or give fill_mass"
    )
    volume: Volume = Field(description="internal volume V_B [m^3]")
    temperature: Annotated[float, quantity("K", gt=0)] = Field(
        STANDARD_TEMPERATURE, description="initial gas temperature T_B0 [K], also the tube's"
    )
    gas: GasName = Field("air", description="gas species")
    gas_model: Literal["ideal", "real"] = Field(
        "ideal", description="'ideal' (the paper) or 'real' (CoolProp)"
    )
    fill_mass: Annotated[float | None, quantity("kg", gt=0)] = Field(
        None, description="mass of the charge [kg] instead of pressure (real: any phase, e.g. liquid CO2)"
    )
    draw: Literal["vapour", "liquid"] = Field(
        "vapour",
        description="what a two-phase charge gives the valve: 'vapour' (upright), 'liquid' (dip tube)",
    )

    @model_validator(mode="after")
    def _check_state(self) -> CylinderConfig:
        if (self.pressure is None) == (self.fill_mass is None):
            raise ValueError("pressure: give the cylinder's pressure or its fill_mass (one of them)")
        if self.draw == "liquid" and self.gas_model != "real":
            raise ValueError('draw: "liquid" needs gas_model = "real" (an ideal gas has no liquid)')
        return self


class ValveConfig(BaseModel):
    """``[valve]``: the launch valve between cylinder and tube."""

    model_config = strict()
    area: Annotated[float, quantity("m^2", gt=0, le=1)] = Field(
        description="full opening area A_i [m^2]; at most 1 m^2 (larger ones equalise in nanoseconds and "
        "only make the integration stiff); or give diameter"
    )
    diameter: Annotated[float | None, quantity("m", gt=0)] = Field(
        None, description="bore of the full opening d_i [m] (valves are sold by bore): area = pi d_i^2 / 4"
    )
    opening_time: Annotated[float, quantity("s", ge=0)] = Field(
        0.02, description="time to full opening t_i [s]; 0 opens at once (the 'instant' law)"
    )
    discharge_coefficient: Annotated[float, quantity("", gt=0, le=1)] = Field(
        0.6, description="discharge (flow) coefficient phi [-]"
    )
    opening_law: Literal["instant", "linear", "cosine", "gate", "table"] = Field(
        "linear", description="how the area opens over opening_time"
    )
    closing_time: Annotated[float | None, quantity("s", gt=0)] = Field(
        None, description="time the valve starts to close [s]; omit for never"
    )
    table: (
        list[tuple[Annotated[float, quantity("s", ge=0)], Annotated[float, quantity("", ge=0, le=1)]]] | None
    ) = Field(None, description="(time [s], open fraction [-]) pairs for opening_law = 'table'")

    @model_validator(mode="before")
    @classmethod
    def _area_of_bore(cls, data: Any) -> Any:
        """``diameter`` gives ``area`` = pi d^2 / 4; the two are one input, given once (a resolved
        config writes both, which agree)."""
        if not isinstance(data, dict):
            return data
        if data.get("diameter") is None:
            if data.get("area") is None:
                raise ValueError("area: give the valve's full opening area or its diameter (one of them)")
            return data
        bore = field_value("diameter", data["diameter"], "m", gt=0)
        area = math.pi * bore**2 / 4.0
        if data.get("area") is not None and not math.isclose(
            field_value("area", data["area"], "m^2", gt=0, le=1), area, rel_tol=1e-9
        ):
            raise ValueError(
                f"diameter: give the valve's area or its diameter, not both (a {bore * 1e3:.6g} mm bore "
                f"opens {area:.6g} m^2)"
            )
        return {**data, "area": area}

    @model_validator(mode="after")
    def _check_table(self) -> ValveConfig:
        if self.opening_law == "table":
            if not self.table or len(self.table) < 2:
                raise ValueError("table: opening_law 'table' needs at least two [time, fraction] pairs")
            times = [t for t, _ in self.table]
            if any(b <= a for a, b in itertools.pairwise(times)):
                raise ValueError("table: times must increase strictly")
            if self.closing_time is not None:
                raise ValueError(
                    "closing_time: not allowed with opening_law 'table' (the table closes the valve)"
                )
        elif self.table is not None:
            raise ValueError("table: only allowed with opening_law = 'table'")
        return self


class TubeConfig(BaseModel):
    """``[tube]``: the launch tube."""

    model_config = strict()
    diameter: Length = Field(description="bore (inner diameter) [m]")
    length: Length = Field(description="length from breech to muzzle [m]")
    dead_volume: Volume = Field(
        description="gas volume behind the robot at t = 0 (breech chamber and piping) [m^3]"
    )
    elevation: Annotated[float, quantity("rad")] = Field(
        0.0,
        description="angle of the tube above horizontal [rad]; '90 deg' vertical upward, negative downward",
    )

    @field_validator("elevation", mode="before")
    @classmethod
    def _bare_degrees(cls, value: Any) -> Any:
        """A bare number past +-pi/2 was meant in degrees: say how to write it."""
        try:
            number = float(value) if not isinstance(value, bool) else None
        except (TypeError, ValueError):
            return value
        if number is not None and abs(number) > 0.5 * math.pi and abs(number) <= 90.0:
            raise ValueError(
                f"must be between -90 deg and 90 deg, got {math.degrees(number):.6g} deg: a bare number "
                f"is in radians; write '{number:g} deg' for degrees"
            )
        return value

    @field_validator("elevation")
    @classmethod
    def _check_elevation(cls, value: float) -> float:
        if not -0.5 * math.pi * (1 + 1e-12) <= value <= 0.5 * math.pi * (1 + 1e-12):
            raise ValueError(f"must be between -90 deg and 90 deg, got {math.degrees(value):.6g} deg")
        return max(-0.5 * math.pi, min(0.5 * math.pi, value))


class RobotConfig(BaseModel):
    """``[robot]``: the launched body (a cylinder with a flat tail)."""

    model_config = strict()
    diameter: Length = Field(description="outer diameter [m]")
    length: Length = Field(description="length [m]")
    mass: Annotated[float, quantity("kg", gt=0)] = Field(description="mass [kg]")
    drag_coefficient: Annotated[float | None, quantity("", ge=0)] = Field(
        None, description="drag coefficient C_D on the cross-section [-]; default 0.8 in water, 0 in air"
    )
    friction_coefficient: Annotated[float, quantity("", ge=0)] = Field(
        0.0, description="Coulomb friction coefficient against the tube mu [-]"
    )
    seal_friction: Annotated[float, quantity("N", ge=0)] = Field(
        0.0, description="constant friction force of the seal rings [N]"
    )
    thrust_efficiency: Annotated[float, quantity("", gt=0, le=1)] = Field(
        1.0, description="share of the net pressure force the tail turns into thrust [-]; 1 = flat tail"
    )
    tail_seal: bool = Field(
        False,
        description="true: a seal ring at the tail closes the gap (the gas pushes on the bore area, the gap "
        "water moves with the robot, no leak); false: the paper's robot, the gap open to the water (eq. 16)",
    )
    resistance_model: Literal["paper", "refined"] = Field(
        "paper",
        description="'paper': drag 1/2 rho C_D S v^2 all the way (eq. 19); 'refined': in the tube the water "
        "column's inertia with its end correction, outside drag that builds as the head leaves the slug",
    )
    head_drag_coefficient: Annotated[float | None, quantity("", ge=0)] = Field(
        None,
        description="open-water C_D of the head for resistance_model 'refined', and of the coast where "
        "drag_coefficient is 0 (air's default) [-]; default 0.8 (flat face)",
    )


class EnvironmentConfig(BaseModel):
    """``[environment]``: the medium around and ahead of the robot."""

    model_config = strict()
    medium: Literal["water", "air"] = Field("water", description="'water' (underwater launch) or 'air'")
    depth: Annotated[float | None, quantity("m", ge=0)] = Field(
        None, description="depth of the muzzle below the surface [m] (water only)"
    )
    density: Annotated[float | None, quantity("kg/m^3", gt=0)] = Field(
        None, description="density of the medium [kg/m^3]; default seawater 1025 or air 1.204"
    )
    ambient_pressure: Annotated[float | None, quantity("Pa", gt=0)] = Field(
        None, description="absolute pressure at the muzzle [Pa]; in water give it or depth, not both"
    )
    surface_pressure: Pressure = Field(STANDARD_ATMOSPHERE, description="pressure at the surface [Pa]")
    gravity: Annotated[float, quantity("m/s^2", ge=0)] = Field(STANDARD_GRAVITY, description="[m/s^2]")
    ahead_model: Literal["column", "ambient", "gas_dynamic"] | None = Field(
        None,
        description="the medium in the bore ahead: 'column' (rigid, the default), 'ambient' (ambient "
        "pressure, no mass), 'gas_dynamic' (1D compressible air: light, fast projectiles, above Mach 0.3)",
    )

    @model_validator(mode="after")
    def _check_medium(self) -> EnvironmentConfig:
        if self.medium == "water" and self.depth is not None and self.ambient_pressure is not None:
            raise ValueError("depth: give either depth or ambient_pressure for water, not both")
        if self.medium == "air" and self.depth is not None:
            raise ValueError("depth: not allowed for medium 'air' (give ambient_pressure)")
        if self.medium == "water" and self.ahead_model == "gas_dynamic":
            raise ValueError(
                "ahead_model: 'gas_dynamic' is for medium 'air'; in water use 'column' or 'ambient'"
            )
        return self


class LeakageConfig(BaseModel):
    """``[leakage]``: water expelled through the annular gap between robot and tube (eq. 16)."""

    model_config = strict()
    gap_flow_coefficient: Annotated[float, quantity("", ge=0, le=1)] = Field(
        0.0, description="flow coefficient phi_j of the annular gap [-]; 0 means sealed"
    )
    blowby_coefficient: Annotated[float, quantity("", ge=0, le=1)] = Field(
        0.0, description="discharge coefficient of the gas blowing by through the gap in air [-]; 0: none"
    )


class HeatTransferConfig(BaseModel):
    """``[heat_transfer]``: heat between the gas and the walls of cylinder and tube."""

    model_config = strict()
    model: Literal["adiabatic", "isothermal", "convective"] = Field(
        "adiabatic",
        description="'adiabatic' (the paper), 'isothermal' (gas held at its initial temperature) or "
        "'convective' (h A (T_wall - T), walls at the initial temperature), for both vessels",
    )
    cylinder_model: Literal["adiabatic", "isothermal", "convective"] | None = Field(
        None, description="the cylinder's heat model; default: model"
    )
    tube_model: Literal["adiabatic", "isothermal", "convective"] | None = Field(
        None, description="the tube's heat model; default: model"
    )

    def model_of(self, vessel: str) -> str:
        """The heat model of ``vessel`` ("cylinder" or "tube"): its own key, else ``model``."""
        own = self.cylinder_model if vessel == "cylinder" else self.tube_model
        return self.model if own is None else own

    coefficient: Annotated[float | None, quantity("W/(m^2 K)", ge=0)] = Field(
        None,
        description="wall heat-transfer coefficient h [W/(m^2 K)] for 'convective'; default: correlations "
        "(natural convection in the cylinder, forced and natural in the tube)",
    )
    cylinder_wall_area: Annotated[float | None, quantity("m^2", gt=0)] = Field(
        None, description="inner wall area of the gas cylinder [m^2]; default a bottle 3 diameters long"
    )


from pneulaunch.settings import (  # noqa: E402, F401 - the run-settings tables, re-exported
    MAX_SAMPLES,
    OBJECTIVES,
    TABLE_1_VARIABLES,
    CoastConfig,
    ConstraintsConfig,
    OptimizeConfig,
    SolverConfig,
)

# The absolute-pressure keys that also take gauge units (the [optimize.constraints] pressures too).
GAUGE_KEYS = (("cylinder", "pressure"), ("environment", "ambient_pressure"))


class LaunchConfig(BaseModel):
    """A whole launcher: every table of the config file."""

    model_config = strict()
    name: str = Field("custom", description="a name for the design")
    description: str = Field("", description="free text")
    cylinder: CylinderConfig
    valve: ValveConfig
    tube: TubeConfig
    robot: RobotConfig
    environment: EnvironmentConfig = Field(default_factory=EnvironmentConfig)
    leakage: LeakageConfig = Field(default_factory=LeakageConfig)
    heat_transfer: HeatTransferConfig = Field(default_factory=HeatTransferConfig)
    solver: SolverConfig = Field(default_factory=SolverConfig)
    coast: CoastConfig = Field(default_factory=CoastConfig)
    optimize: OptimizeConfig = Field(default_factory=OptimizeConfig)
    _given: dict[str, Any] = PrivateAttr(default_factory=dict)  # set by parse_config

    @property
    def given(self) -> dict[str, Any]:
        """The mapping :func:`parse_config` validated, as typed ({} if built otherwise; read only)."""
        return self._given

    def __eq__(self, other: object) -> bool:  # the same design, however it was typed (given)
        return isinstance(other, LaunchConfig) and self.__dict__ == other.__dict__

    @model_validator(mode="before")
    @classmethod
    def _absolute_pressures(cls, data: Any) -> Any:
        """Gauge pressures (``"7 barg"``, ``"70 psig"``) to absolute ones, relative to
        ``environment.surface_pressure``: the atmosphere where the gauge is read."""
        if not isinstance(data, dict):
            return data
        environment = data.get("environment") if isinstance(data.get("environment"), dict) else {}
        surface_text = environment.get("surface_pressure", STANDARD_ATMOSPHERE)
        if gauge_pressure(surface_text) is not None:
            raise ValueError(
                "environment.surface_pressure: must be absolute (it is what gauges read against)"
            )
        try:
            surface = to_si(surface_text, "Pa")
        except UnitError:
            return data  # the field's own validation says what is wrong
        converted = dict(data)
        for table, key in GAUGE_KEYS:
            section = converted.get(table)
            if isinstance(section, dict) and (gauge := gauge_pressure(section.get(key))) is not None:
                converted[table] = {**section, key: surface + gauge}
        constraints = (
            (converted.get("optimize") or {}).get("constraints")
            if isinstance(converted.get("optimize"), dict)
            else None
        )
        if isinstance(constraints, dict):
            fixed = {
                k: surface + g if (g := gauge_pressure(v)) is not None else v for k, v in constraints.items()
            }
            converted["optimize"] = {**converted["optimize"], "constraints": fixed}
        return converted

    @model_validator(mode="after")
    def _check_consistency(self) -> LaunchConfig:
        if self.robot.diameter > self.tube.diameter * (1.0 + 1e-12):
            raise ValueError(
                f"robot.diameter: must be at most tube.diameter ({self.tube.diameter:g} m; equal: a fitted "
                f"projectile, no gap), got {self.robot.diameter:g} m"
            )
        env = self.environment
        ambient = muzzle_pressure(
            env.medium, env.surface_pressure, env.density, env.gravity, env.depth, env.ambient_pressure
        )
        c = self.cylinder  # the charge above ambient and, real, inside its property table
        table = gastables.table(c.gas) if c.gas_model == "real" else None
        gastables.charge_pressure(c.gas, table, c.pressure, c.fill_mass, c.temperature, c.volume, ambient)
        if self.environment.medium == "air" and self.leakage.gap_flow_coefficient > 0:
            raise ValueError(
                "leakage.gap_flow_coefficient: must be 0 for medium 'air' (no water in the gap; gas blowing "
                "by is leakage.blowby_coefficient)"
            )
        if self.environment.medium == "water" and self.leakage.blowby_coefficient > 0:
            raise ValueError(
                "leakage.blowby_coefficient: only for medium 'air' (in water the gap passes water: "
                "gap_flow_coefficient)"
            )
        if self.robot.tail_seal and self.leakage.blowby_coefficient > 0:
            raise ValueError(
                "leakage.blowby_coefficient: must be 0 with robot.tail_seal (the seal closes the gap)"
            )
        if env.medium == "air" and env.ahead_model == "gas_dynamic":
            air = GASES["air"]
            density = env.density if env.density is not None else DEFAULT_DENSITY["air"]
            temperature = ambient / (density * air.R)
            if not 150.0 <= temperature <= 1500.0:
                raise ValueError(
                    f"environment.density: the air ahead (ahead_model 'gas_dynamic') at {ambient:g} Pa and "
                    f"{density:g} kg/m^3 would be at {temperature:.4g} K; give a density for 150-1500 K "
                    f"or ahead_model 'ambient'"
                )
        heat = self.heat_transfer
        convective = "convective" in (heat.model_of("cylinder"), heat.model_of("tube"))
        if not convective and heat.coefficient is not None:
            raise ValueError("heat_transfer.coefficient: only used with a 'convective' model")
        return self

    def to_dict(self) -> dict[str, Any]:
        """The fully resolved config in SI units, as plain TOML-ready data (no None values)."""
        return _drop_none(self.model_dump(mode="python"))

    def to_toml(self) -> str:
        """The fully resolved config as TOML text, every number in SI units."""
        import tomli_w

        header = "# Fully resolved pneulaunch config; every number is in SI units.\n"
        return header + tomli_w.dumps(self.to_dict())


def _drop_none(data: Any) -> Any:
    if isinstance(data, dict):
        return {k: _drop_none(v) for k, v in data.items() if v is not None}
    if isinstance(data, list | tuple):
        return [_drop_none(v) for v in data]
    return data


def parse_config(data: dict[str, Any]) -> LaunchConfig:
    """Validate a config mapping (as read from TOML) into a :class:`LaunchConfig`."""
    try:
        config = LaunchConfig.model_validate(data)
    except ValidationError as error:
        raise ConfigError(format_error(error, LaunchConfig)) from None
    config._given = data
    return config


def read_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file into a mapping; a missing or malformed file raises :class:`ConfigError`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"config file not found: {path}") from None
    except UnicodeDecodeError as error:
        raise ConfigError(
            f"{path}: not a UTF-8 text file (byte {error.start} is 0x{error.object[error.start]:02x}); "
            "save the config as UTF-8"
        ) from None
    except OSError as error:
        raise ConfigError(f"cannot read config file {path}: {error.strerror}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: not valid TOML ({error})") from None


def load_config(
    source: str | Path | dict[str, Any] | None = None,
    *,
    preset: str | None = None,
    overrides: list[str] | None = None,
) -> LaunchConfig:
    """Load and validate a launch configuration.

    source: a TOML file path, or a mapping of tables; ``preset``: the name of a shipped preset
    (see :func:`pneulaunch.presets.list_presets`); with neither, the ``minirobot`` preset.
    ``overrides``: ``table.key=value`` strings applied on top, as ``--set`` does.
    """
    from pneulaunch import presets

    if source is not None and preset is not None:
        raise ConfigError("give either a config file or a preset, not both")
    if isinstance(source, dict):
        data = source
    elif source is not None:
        data = read_toml(source)
    else:
        data = presets.preset_data(preset or presets.DEFAULT_PRESET)
    if overrides:
        data = apply_overrides(data, overrides)
    return parse_config(data)


def __getattr__(name: str) -> Any:
    """``unit_of`` and ``resolve_bounds``, which moved to :mod:`pneulaunch.keys` (issue 25),
    for scripts that call them from here (``pneulaunch.config.unit_of``)."""
    if name in ("unit_of", "resolve_bounds", "quantity_of"):
        from pneulaunch import keys

        return getattr(keys, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["ConfigError", "LaunchConfig", "apply_overrides", "load_config", "parse_config", "parse_override"]
