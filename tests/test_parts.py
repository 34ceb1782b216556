"""The declaration of the model's parts and every table derived from it, round-tripped."""

from __future__ import annotations

import numpy as np
import pytest

import pneulaunch
from pneulaunch import model, parts, summary
from pneulaunch.parameters import parameters_from_config
from pneulaunch.result import HISTORY_UNITS
from pneulaunch.solvers.reference import HISTORY_NAMES

# the model's index constants, by the slot each names
INDEX_CONSTANTS = {
    "M_B": "cylinder_mass",
    "T_B": "cylinder_temperature",
    "M_E": "tube_gas_mass",
    "U_E": "tube_internal_energy",
    "V_E": "tube_gas_volume",
    "X": "displacement",
    "V": "velocity",
    "H_IN": "enthalpy_through_valve",
    "W_ROBOT": "work_on_robot",
    "W_GAP": "work_on_gap_water",
    "E_DRAG": "drag_loss",
    "E_FRICTION": "friction_loss",
    "W_BACK": "back_pressure_work",
    "KE_OUT": "water_kinetic_energy_out",
    "Q_CYL": "heat_into_cylinder",
    "Q_TUBE": "heat_into_tube",
    "M_LEAK": "blowby_mass",
    "H_LEAK": "blowby_enthalpy",
    "W_WEIGHT": "work_against_weight",
    "M_AHEAD_OUT": "ahead_mass_out",
    "E_AHEAD_OUT": "ahead_energy_out",
    "M_AIR": "tube_air_mass",
}

CASES = {
    "minirobot": [],
    "seal": ["robot.tail_seal=true"],
    "heat": ["heat_transfer.model='convective'"],
    "incline": ["tube.elevation='30 deg'"],
    "refined": ["robot.resistance_model='refined'"],
    "table": ["valve.opening_law='table'", "valve.table=[[0.0, 0.0], [0.03, 1.0]]"],
    "air": [
        "environment={medium='air', ahead_model='gas_dynamic'}",
        "leakage.gap_flow_coefficient=0.0",
        "leakage.blowby_coefficient=0.5",
    ],
    "co2": ["cylinder.gas='carbon_dioxide'", "cylinder.pressure='3 MPa'"],
}


def params(case: str) -> parts.LaunchParameters:
    return parameters_from_config(pneulaunch.load_config(preset="minirobot", overrides=CASES[case]))


def test_every_slot_has_one_index_constant_and_back() -> None:
    assert sorted(INDEX_CONSTANTS.values()) == sorted(parts.STATE_NAMES)
    for constant, name in INDEX_CONSTANTS.items():
        index = getattr(model, constant)
        assert parts.STATE_NAMES[index] == name
        assert parts.STATE_INDEX[name] == index
    assert model.N_BASE == len(parts.STATE_NAMES) == len(parts.SLOTS)


def test_states_histories_and_units_come_from_the_parts() -> None:
    names = [slot.name for part in parts.PARTS for slot in part.states]
    assert list(parts.STATE_NAMES) == names
    assert parts.STATE_NAMES[: parts.N_CORE_STATES] == tuple(s.name for s in parts.PARTS[0].states)
    assert HISTORY_NAMES == ("time", *parts.STATE_NAMES, *model.DERIVED_UNITS)
    assert set(HISTORY_NAMES) <= set(HISTORY_UNITS)
    for slot in parts.SLOTS:
        assert HISTORY_UNITS[slot.name] == slot.unit
        assert slot.scale in model.SCALE_KINDS


def test_parameters_are_the_parts_parameters_scalars_first() -> None:
    declared = [q.name for part in parts.PARTS for q in part.parameters]
    assert sorted(parts.LaunchParameters._fields) == sorted(declared)
    assert len(set(declared)) == len(declared)  # each parameter owned by one part
    kinds = [q.kind for q in parts.PARAMETERS]
    assert kinds.index("array") == parts.N_SCALARS and set(kinds[parts.N_SCALARS :]) == {"array"}
    assert parts.LaunchParameters._fields[: parts.N_SCALARS] == parts.SCALAR_NAMES
    assert all(parts.COLUMN_OF[name] == i for i, name in enumerate(parts.SCALAR_NAMES))


@pytest.mark.parametrize("case", sorted(CASES))
def test_parameter_rows_round_trip(case: str) -> None:
    p = params(case)
    row = model.parameters_to_row(p)
    back = model.parameters_from_row(row, *(getattr(p, name) for name in parts.ARRAY_NAMES))
    for name in parts.LaunchParameters._fields:
        assert np.array_equal(np.asarray(getattr(back, name)), np.asarray(getattr(p, name))), name
    for i, name in enumerate(parts.SCALAR_NAMES):
        assert row[i] == float(getattr(p, name))


@pytest.mark.parametrize("case", sorted(CASES))
def test_masks_of_rows_match_each_design(case: str) -> None:
    p = params(case)
    rows = np.tile(model.parameters_to_row(p), (3, 1))
    arrays = [getattr(p, name) for name in parts.ARRAY_NAMES]
    masks = parts.masks_of_rows(rows, arrays)
    assert masks.shape == (3, len(parts.PARTS))
    assert (masks == parts.part_mask(p)).all()
    assert parts.part_set(masks) == parts.in_use(p)


def test_masks_of_mixed_rows_are_each_designs() -> None:
    """Designs of different parts in one batch: each row gets its own mask (the shortcut for
    designs that agree on the switch columns must not apply)."""
    cases = sorted(CASES)
    ps = [params(case) for case in cases]
    rows = np.array([model.parameters_to_row(p) for p in ps])
    arrays = [getattr(ps[0], name) for name in parts.ARRAY_NAMES]
    masks = parts.masks_of_rows(rows, arrays)
    for mask, p, case in zip(masks, ps, cases, strict=True):
        assert (mask == parts.part_mask(p)).all(), case


@pytest.mark.parametrize("case", sorted(CASES))
def test_only_the_switch_columns_decide_the_parts(case: str) -> None:
    """Every scalar outside parts.SWITCH_COLUMNS, set to 0, 1, -1, 1e6 or NaN, leaves every
    part's switch as it was: the shortcut of masks_of_rows reads only those columns."""
    p = params(case)
    row = model.parameters_to_row(p)
    arrays = [getattr(p, name) for name in parts.ARRAY_NAMES]
    expected = parts.part_mask(p)
    others = [i for i in range(len(row)) if i not in set(parts.SWITCH_COLUMNS.tolist())]
    for value in (0.0, 1.0, -1.0, 1e6, np.nan):
        rows = np.tile(row, (len(others), 1))
        rows[np.arange(len(others)), others] = value
        for k, column in enumerate(others):  # one row a call: each switch computed from its row
            mask = parts.masks_of_rows(rows[k : k + 1], arrays)[0]
            assert (mask == expected).all(), (case, parts.SCALAR_NAMES[column], value)
    assert {parts.SCALAR_NAMES[i] for i in parts.SWITCH_COLUMNS} >= {"tail_seal", "gas_model", "ahead_model"}


def test_part_sets_name_the_parts_in_use() -> None:
    assert parts.in_use(params("minirobot")).key == "gap_leakage"
    assert parts.in_use(params("seal")).key == "tail_seal"
    assert parts.in_use(params("heat")).key == "gap_leakage+heat"
    assert parts.in_use(params("table")).key == "valve_table+gap_leakage"
    assert "mixture" in parts.in_use(params("co2")).key
    assert "gas_dynamics" in parts.in_use(params("air")).key and "blowby" in parts.in_use(params("air")).key
    assert parts.looped_states(parts.in_use(params("minirobot"))) == parts.N_CORE_STATES == 14
    assert parts.looped_states(parts.in_use(params("heat"))) == -1


@pytest.mark.parametrize("case", sorted(CASES))
def test_controlled_states_are_the_states_of_the_parts_on(case: str) -> None:
    p = params(case)
    weights = model.controlled_states(p)
    mask = parts.part_mask(p)
    on = {part.name for part, used in zip(parts.PARTS, mask, strict=True) if used or not part.switch}
    for i, name in enumerate(parts.STATE_NAMES):
        assert weights[i] == (1.0 if parts.STATE_PART[name] in on else 0.0), name
    assert (weights[model.N_BASE :] == 1.0).all()


def test_record_fields_are_the_parts_record_fields() -> None:
    assert summary.RunRecord._fields == parts.RECORD_FIELDS
    assert tuple(summary.RECORD) == tuple(range(summary.N_RECORD))
