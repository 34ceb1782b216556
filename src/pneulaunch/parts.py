"""The model's parts, each declared once: its states, its parameters, when it is on, its switch.

A launch is the paper's core (cylinder, tube gas, robot) with parts added to it: the valve, the
gap leakage, a tail seal, heat transfer, blow-by, an inclined tube, the medium ahead, the real
gas, the tube's air mixture, the refined resistance. Each :class:`Part` below owns

- its **state slots** (name, unit, the scale its error is measured against), from which
  :mod:`pneulaunch.model` derives the state vector's order, names and indices, the histories'
  names and units, and which states the batch solver's error control weighs;
- its **parameters** (name, unit, kind), from which :data:`LaunchParameters` and its float-row
  form for batches of designs (the kernel's parameter columns) are derived;
- **when it is on** for a set of parameters (:func:`in_use`), and its **switch**: a global of
  the physics modules (``HEAT``, ``REAL_GAS``, ``GAS_DYNAMICS``, ...) that guards the part's
  branches. In Python
  every switch is on and the parameters decide at run time; the compiled solver
  (:mod:`pneulaunch.solvers.compiled`) compiles one kernel per *part set*, with the switches of
  the parts not in use set off, so that numba prunes their branches before it types them: the
  paper's launch carries no real-gas, gas-dynamic, heat or blow-by code (docs/architecture.md);
- its **record fields** (the raw figures of a run it adds, :class:`pneulaunch.summary.RunRecord`)
  and the **budget terms** it adds to the balances (:func:`pneulaunch.balances.budgets`).

Adding a part is adding an entry here and its physics where it belongs (docs/architecture.md
has a worked example).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from functools import lru_cache
from typing import Any, NamedTuple

import numpy as np

# Codes of the parameters that choose between laws. They live here, with the parts that read
# them, so that the physics modules and the model share one definition.
INSTANT, LINEAR, COSINE, TABLE, GATE = 0, 1, 2, 3, 4  # opening_law
ADIABATIC, ISOTHERMAL, CONVECTIVE = 0, 1, 2  # heat_model
COLUMN, AMBIENT, GAS_DYNAMIC = 0, 1, 2  # ahead_model
IDEAL, REAL = 0, 1  # gas_model
PAPER_RESISTANCE, REFINED_RESISTANCE = 0, 1  # resistance_model

# The switches: compile-time globals of the physics modules (module docstring). Python runs
# with all of them on.
VALVE_TABLE = True
GAP_LEAKAGE = True
TAIL_SEAL = True
HEAT = True
BLOWBY = True
INCLINE = True
GAS_DYNAMICS = True
REAL_GAS = True
MIXTURE = True
REFINED = True


class Slot(NamedTuple):
    """One state of the model: its name, unit and error scale (a key of :func:`scales`)."""

    name: str
    unit: str
    scale: str


class Parameter(NamedTuple):
    """One model parameter: its name, unit and kind (``float``, ``code``: an integer choice,
    ``flag``: 0 or 1, ``array``: shared by every design of a batch)."""

    name: str
    unit: str
    kind: str = "float"
    doc: str = ""


class Part(NamedTuple):
    """A part of the model (module docstring)."""

    name: str
    switch: str  # the compile-time global that guards its branches ("" for none: always compiled)
    description: str
    # whether a launch with these parameters uses it; written with numpy's operators (& |), so
    # that it also answers for a batch's columns at once (:func:`masks_of_rows`)
    on: Callable[[Any], Any]
    states: tuple[Slot, ...] = ()
    parameters: tuple[Parameter, ...] = ()
    record: tuple[str, ...] = ()
    budgets: tuple[str, ...] = ()


def _always(p: Any) -> bool:
    return True


P = Parameter
PARTS: tuple[Part, ...] = (
    Part(
        "core",
        "",
        "the paper's launcher: the cylinder's gas, the tube gas, the robot and the water (eqs. 1-21)",
        _always,
        states=(
            Slot("cylinder_mass", "kg", "charge"),
            Slot("cylinder_temperature", "K", "temperature"),
            Slot("tube_gas_mass", "kg", "charge"),
            Slot("tube_internal_energy", "J", "energy"),
            Slot("tube_gas_volume", "m^3", "volume"),
            Slot("displacement", "m", "length"),
            Slot("velocity", "m/s", "speed"),
            Slot("enthalpy_through_valve", "J", "energy"),
            Slot("work_on_robot", "J", "energy"),
            Slot("work_on_gap_water", "J", "energy"),
            Slot("drag_loss", "J", "energy"),
            Slot("friction_loss", "J", "energy"),
            Slot("back_pressure_work", "J", "energy"),
            Slot("water_kinetic_energy_out", "J", "energy"),
        ),
        parameters=(
            P("kappa", "-", doc="ratio of specific heats of the charge gas"),
            P("R", "J/(kg K)", doc="specific gas constant"),
            P("cv", "J/(kg K)"),
            P("cp", "J/(kg K)"),
            P("critical_ratio", "-", doc="eq. (9) for kappa"),
            P("choked_factor", "s sqrt(K)/m", doc="valve.choked_flow_function(kappa, R)"),
            P("cylinder_volume", "m^3"),
            P("cylinder_pressure", "Pa", doc="initial"),
            P("initial_temperature", "K"),
            P("fill_mass", "kg", doc="the charge's mass; 0: from cylinder_pressure and the temperature"),
            P("bore_area", "m^2"),
            P("robot_area", "m^2"),
            P("gap_area", "m^2"),
            P("tube_length", "m"),
            P("robot_length", "m"),
            P("dead_volume", "m^3"),
            P("robot_mass", "kg"),
            P("drag_coefficient", "-"),
            P("friction", "N", doc="Coulomb plus seal"),
            P("medium_density", "kg/m^3"),
            P("ambient_pressure", "Pa", doc="at the muzzle"),
            P("gravity", "m/s^2"),
            P("thrust_efficiency", "-", doc="share of the net pressure force the tail turns into thrust"),
        ),
        record=(
            "outcome",
            "final_time",
            "start_time",
            "peak_acceleration",
            "peak_acceleration_time",
            "peak_tube_pressure",
            "peak_tube_pressure_time",
            "peak_tube_temperature",
            "final_displacement",
            "final_velocity",
            "final_cylinder_pressure",
            "gas_used",
            "enthalpy_through_valve",
            "initial_gas_mass",
            "initial_cylinder_pressure",
            "final_cylinder_temperature",
            "stored_energy",
            "peak_velocity",
            "peak_velocity_displacement",
        ),
        budgets=("cylinder", "tube gas", "robot and water", "gas mass"),
    ),
    Part(
        "valve",
        "VALVE_TABLE",
        "the launch valve opening over time (eqs. 4-10); the switch compiles the table law in",
        lambda p: p.opening_law == TABLE,
        parameters=(
            P("valve_area", "m^2"),
            P("discharge_coefficient", "-"),
            P("opening_law", "-", "code", "valve.OPENING_LAWS"),
            P("opening_time", "s"),
            P("closing_time", "s", doc="inf for never"),
            P("table_time", "s", "array"),
            P("table_fraction", "-", "array"),
        ),
    ),
    Part(
        "gap_leakage",
        "GAP_LEAKAGE",
        "water leaving through the annular gap (eq. 16)",
        lambda p: (p.tail_seal == 0.0) & (p.gap_flow_coefficient > 0.0),
        parameters=(P("gap_flow_coefficient", "-"),),
    ),
    Part(
        "tail_seal",
        "TAIL_SEAL",
        "a seal ring at the tail closes the gap: the gas acts on the bore area, the gap water moves along",
        lambda p: p.tail_seal != 0.0,
        parameters=(P("tail_seal", "-", "flag"),),
    ),
    Part(
        "heat",
        "HEAT",
        "heat between the gases and the walls (isothermal, or convective correlations)",
        lambda p: (p.heat_model != ADIABATIC) | (p.tube_heat_model != ADIABATIC),
        states=(Slot("heat_into_cylinder", "J", "energy"), Slot("heat_into_tube", "J", "energy")),
        parameters=(
            P("heat_model", "-", "code", "the cylinder's: ADIABATIC, ISOTHERMAL or CONVECTIVE"),
            P("tube_heat_model", "-", "code", "the tube's: ADIABATIC, ISOTHERMAL or CONVECTIVE"),
            P("heat_coefficient", "W/(m^2 K)", doc="< 0: from the correlations"),
            P("cylinder_wall_area", "m^2"),
            P("gas_viscosity", "Pa s"),
            P("gas_conductivity", "W/(m K)"),
        ),
        budgets=("heat",),
    ),
    Part(
        "blowby",
        "BLOWBY",
        "gas blowing by the robot through the gap (air, no tail seal)",
        lambda p: p.blowby_coefficient > 0.0,
        states=(Slot("blowby_mass", "kg", "charge"), Slot("blowby_enthalpy", "J", "energy")),
        parameters=(P("blowby_coefficient", "-", doc="0 in water and with a tail seal"),),
        budgets=("blowby",),
    ),
    Part(
        "incline",
        "INCLINE",
        "a tube inclined above the horizontal: the weight along it, the hydrostatic gradient",
        lambda p: p.sin_elevation != 0.0,
        states=(Slot("work_against_weight", "J", "energy"),),
        parameters=(P("sin_elevation", "-", doc="sine of the tube's angle above horizontal"),),
    ),
    Part(
        "ahead",
        "GAS_DYNAMICS",
        "the medium ahead: a rigid column, the ambient pressure, or (switch) 1D gas dynamics",
        lambda p: p.ahead_model == GAS_DYNAMIC,
        states=(Slot("ahead_mass_out", "kg", "ahead_mass"), Slot("ahead_energy_out", "J", "energy")),
        parameters=(
            P("ahead_model", "-", "code", "COLUMN, AMBIENT or GAS_DYNAMIC"),
            P("ahead_kappa", "-", doc="of the air ahead (gas_dynamic)"),
        ),
        budgets=("air ahead",),
    ),
    Part(
        "real_gas",
        "REAL_GAS",
        "the charge as a real fluid from CoolProp's tables (any phase in the cylinder)",
        lambda p: p.gas_model == REAL,
        parameters=(
            P("gas_model", "-", "code", "IDEAL or REAL"),
            P("gas_grid", "-", "array", "the table's grid (physics.realgas); placeholders when ideal"),
            P("gas_props", "-", "array"),
            P("gas_sat", "-", "array"),
            P("liquid_draw", "-", "flag", "a two-phase cylinder gives its liquid (cylinder.draw)"),
        ),
        record=("final_cylinder_phase", "final_liquid_mass", "gas_limit"),
    ),
    Part(
        "mixture",
        "MIXTURE",
        "the dead volume's air mixed with another charge gas in the tube (Dalton)",
        lambda p: p.mixture != 0.0,
        states=(Slot("tube_air_mass", "kg", "charge"),),
        parameters=(
            P("mixture", "-", "flag", "the tube's dead-volume air differs from the charge gas"),
            P("air_R", "J/(kg K)"),
            P("air_cv", "J/(kg K)"),
        ),
    ),
    Part(
        "refined_resistance",
        "REFINED",
        "the refined resistance: end correction, added mass and the slug's shelter past the muzzle",
        lambda p: p.resistance_model == REFINED_RESISTANCE,
        parameters=(
            P("resistance_model", "-", "code", "PAPER_RESISTANCE (eq. 19) or REFINED_RESISTANCE"),
            P("end_correction", "m", doc="delta of the column's end correction"),
            P("head_drag_coefficient", "-", doc="open-water C_D of the head"),
            P("shield_start", "m", doc="head past the muzzle where the drag starts to build"),
            P("shield_end", "m", doc="... and where it reaches the open-water C_D"),
            P("open_water_added_mass", "kg", doc="k1 rho V of the whole robot out of the tube"),
        ),
    ),
    Part(
        "coast",
        "",
        "the coast after exit (closed forms in the summary, not integrated)",
        _always,
        parameters=(P("coast_stop_speed", "m/s"),),
    ),
)
del P

PARTS_BY_NAME: dict[str, Part] = {part.name: part for part in PARTS}
SWITCHES: tuple[str, ...] = tuple(part.switch for part in PARTS if part.switch)

# ---- derived tables: the state vector ---------------------------------------------------------
SLOTS: tuple[Slot, ...] = tuple(slot for part in PARTS for slot in part.states)
STATE_NAMES: tuple[str, ...] = tuple(slot.name for slot in SLOTS)
STATE_UNITS: dict[str, str] = {slot.name: slot.unit for slot in SLOTS}
STATE_INDEX: dict[str, int] = {name: i for i, name in enumerate(STATE_NAMES)}
STATE_PART: dict[str, str] = {slot.name: part.name for part in PARTS for slot in part.states}
# the states of the parts that are always on come first: a part set without optional states
# integrates only these (pneulaunch.solvers._kernel loops over :func:`looped_states`)
N_CORE_STATES = len(PARTS_BY_NAME["core"].states)

# ---- derived tables: the parameters -----------------------------------------------------------
_ALL_PARAMETERS = tuple(parameter for part in PARTS for parameter in part.parameters)
# scalars first, then the arrays: a batch's designs differ in the scalars, share the arrays
PARAMETERS: tuple[Parameter, ...] = tuple(q for q in _ALL_PARAMETERS if q.kind != "array") + tuple(
    q for q in _ALL_PARAMETERS if q.kind == "array"
)
PARAMETER_UNITS: dict[str, str] = {q.name: q.unit for q in PARAMETERS}
SCALAR_NAMES: tuple[str, ...] = tuple(q.name for q in PARAMETERS if q.kind != "array")
ARRAY_NAMES: tuple[str, ...] = tuple(q.name for q in PARAMETERS if q.kind == "array")
N_SCALARS = len(SCALAR_NAMES)
COLUMN_OF: dict[str, int] = {name: i for i, name in enumerate(SCALAR_NAMES)}  # kernel's columns
PARAMETER_PART: dict[str, str] = {q.name: part.name for part in PARTS for q in part.parameters}

LaunchParameters = NamedTuple(  # type: ignore[misc]
    "LaunchParameters",
    [(q.name, np.ndarray if q.kind == "array" else int if q.kind == "code" else float) for q in PARAMETERS],
)
LaunchParameters.__doc__ = (
    "Every model input in SI units, one field a :class:`Parameter` of the parts "
    "(:data:`PARAMETERS`: scalars, then the arrays), made from a config by "
    ":func:`pneulaunch.parameters.parameters_from_config`. A NamedTuple, so that the compiled "
    "solver can take it as it is; :func:`pneulaunch.model.parameters_from_row` rebuilds one from "
    "a float row of its scalars.\n\n"
    + "\n".join(f"- ``{q.name}`` [{q.unit}] ({q.kind}) {q.doc}".rstrip() for q in PARAMETERS)
)

# ---- derived tables: the run's record -----------------------------------------------------------
RECORD_FIELDS: tuple[str, ...] = tuple(name for part in PARTS for name in part.record)


class PartSet(NamedTuple):
    """Which switches a compiled kernel has on (one bool per :data:`SWITCHES`, in order)."""

    on: tuple[bool, ...]

    @property
    def key(self) -> str:
        """A short name for caches and logs: the parts compiled in, or ``core``."""
        names = [name for name, on in zip(SWITCHES, self.on, strict=True) if on]
        return "+".join(name.lower() for name in names) or "core"

    def switches(self) -> dict[str, bool]:
        """The switch globals of this set, by name."""
        return dict(zip(SWITCHES, self.on, strict=True))

    def union(self, other: PartSet) -> PartSet:
        """The parts of either set."""
        return PartSet(tuple(a or b for a, b in zip(self.on, other.on, strict=True)))


ALL_PARTS = PartSet(tuple(True for _ in SWITCHES))


def part_mask(p: Any) -> np.ndarray:
    """Which parts (of :data:`PARTS`, in order) a launch with parameters ``p`` uses [bool]."""
    return np.array([bool(part.on(p)) for part in PARTS])


class _Columns:
    """The parameters of many designs as columns: ``columns.heat_model`` is an array."""

    def __init__(self, rows: np.ndarray, arrays: tuple[np.ndarray, ...]) -> None:
        self._rows = rows
        self._arrays = dict(zip(ARRAY_NAMES, arrays, strict=True))

    def __getattr__(self, name: str) -> Any:
        if name in COLUMN_OF:
            return self._rows[:, COLUMN_OF[name]]
        return self._arrays[name]


class _Reads:
    """Parameters that record which of them are read (:data:`SWITCH_COLUMNS`)."""

    def __init__(self) -> None:
        self.names: set[str] = set()

    def __getattr__(self, name: str) -> Any:
        self.names.add(name)
        return np.float64(0.0)


def _switch_columns() -> np.ndarray:
    """The kernel's columns that some part's ``on`` reads."""
    reads = _Reads()
    for part in PARTS:
        part.on(reads)
    return np.array(sorted(COLUMN_OF[name] for name in reads.names))


SWITCH_COLUMNS = _switch_columns()  # what decides a design's parts (the rest never does)


def masks_of_rows(rows: np.ndarray, arrays: Iterable[np.ndarray]) -> np.ndarray:
    """:func:`part_mask` of each design, given as float rows of the scalars: (designs, parts).
    ``arrays`` (the shared tables) are not read: no part's switch depends on them.

    Where the designs agree on every column of :data:`SWITCH_COLUMNS` (an optimizer's
    population, a sweep of a pressure), one mask, kept by those columns' values, serves them
    all: the parts' switches cost about 0.6 ms a call however few the rows, the comparison of
    the switch columns some microseconds."""
    switches = rows[:, SWITCH_COLUMNS]
    if (switches == switches[:1]).all():  # a NaN differs from itself: the general path
        return np.tile(_mask_of_switches(tuple(switches[0].tolist())), (len(rows), 1))
    return _masks(rows)


def _masks(rows: np.ndarray) -> np.ndarray:
    """:func:`masks_of_rows` computed (no part's ``on`` reads the arrays: only the scalars of
    :data:`SWITCH_COLUMNS`)."""
    columns = _Columns(rows, tuple(np.empty(0) for _ in ARRAY_NAMES))
    return np.column_stack([np.broadcast_to(part.on(columns), (rows.shape[0],)) for part in PARTS])


@lru_cache(maxsize=256)
def _mask_of_switches(values: tuple[float, ...]) -> np.ndarray:
    """The mask of designs whose :data:`SWITCH_COLUMNS` hold ``values``."""
    row = np.zeros((1, len(SCALAR_NAMES)))
    row[0, SWITCH_COLUMNS] = values
    mask = _masks(row)[0]
    mask.flags.writeable = False
    return mask


def part_set(masks: np.ndarray) -> PartSet:
    """The switches that designs of these part masks (one row each, or one mask) need."""
    used = np.atleast_2d(masks).any(axis=0)
    return PartSet(tuple(bool(on) for part, on in zip(PARTS, used, strict=True) if part.switch))


def in_use(p: Any) -> PartSet:
    """The switches a launch with parameters ``p`` needs (a part set)."""
    return part_set(part_mask(p))


def looped_states(parts: PartSet) -> int:
    """How many leading states a kernel of ``parts`` must integrate (the rest keep their initial
    value): the core's when no part with states is compiled in, else all (-1)."""
    switches = parts.switches()
    if any(switches[part.switch] for part in PARTS if part.switch and part.states):
        return -1
    return N_CORE_STATES


__all__ = [
    "ALL_PARTS",
    "PARAMETERS",
    "PARTS",
    "STATE_NAMES",
    "STATE_UNITS",
    "LaunchParameters",
    "Parameter",
    "Part",
    "PartSet",
    "Slot",
    "in_use",
    "looped_states",
    "masks_of_rows",
    "part_mask",
    "part_set",
]
