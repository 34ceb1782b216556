"""Config parsing: units at the edge, one-line errors that name the key."""

import pytest

import pneulaunch
from pneulaunch.config import apply_overrides, parse_config, parse_override
from pneulaunch.parameters import ambient_pressure


def test_units_are_converted_to_si(minirobot_data):
    config = parse_config(minirobot_data)
    assert config.cylinder.pressure == 2e6
    assert config.cylinder.volume == pytest.approx(0.03)
    assert config.cylinder.temperature == pytest.approx(293.15)
    assert config.tube.diameter == pytest.approx(0.102)
    assert config.robot.seal_friction == pytest.approx(1060.0)


def test_other_units(minirobot_data):
    minirobot_data["cylinder"]["pressure"] = "20 bar"
    minirobot_data["tube"]["dead_volume"] = "0.0125 m^3"
    minirobot_data["valve"]["opening_time"] = "20 ms"
    config = parse_config(minirobot_data)
    assert config.cylinder.pressure == pytest.approx(2e6)
    assert config.tube.dead_volume == pytest.approx(0.0125)
    assert config.valve.opening_time == pytest.approx(0.02)


def test_ambient_pressure_from_depth(minirobot_data):
    config = parse_config(minirobot_data)
    assert ambient_pressure(config) == pytest.approx(244060.79)  # 1 atm + 1025 kg/m^3 x g x 14.2 m


@pytest.mark.parametrize(
    ("table", "key", "value", "message"),
    [
        ("cylinder", "pressure", "-2 MPa", "cylinder.pressure: must be > 0 Pa"),
        ("cylinder", "volume", 0, "cylinder.volume: must be > 0 m^3"),
        ("cylinder", "pressure", "2 m", "cylinder.pressure: '2 m' is not a pressure"),
        ("cylinder", "pressure", "two", "cylinder.pressure: cannot read 'two'"),
        ("cylinder", "pressure", "0.15 MPa", "cylinder.pressure: must exceed the ambient pressure"),
        ("cylinder", "gas", "argon", "cylinder.gas: must be 'air', 'nitrogen', 'helium' or 'carbon_dioxide'"),
        (
            "cylinder",
            "pressur",
            "2 MPa",
            "cylinder.pressur: unknown key (did you mean 'pressure'?",
        ),
        ("valve", "discharge_coefficient", 1.5, "valve.discharge_coefficient: must be > 0 and <= 1"),
        ("valve", "opening_law", "table", "valve.table: opening_law 'table' needs at least two"),
        ("robot", "diameter", "103 mm", "robot.diameter: must be at most tube.diameter"),
        ("robot", "mass", True, "robot.mass: expected a number"),
        ("tube", "length", "nan m", "tube.length: must be a finite number"),
        ("environment", "ambient_pressure", "0.3 MPa", "environment.depth: give either depth or"),
        ("leakage", "gap_flow_coefficient", -0.1, "leakage.gap_flow_coefficient: must be >= 0 and <= 1"),
        ("solver", "max_time", "-1 s", "solver.max_time: must be > 0 s"),
    ],
)
def test_bad_values_give_one_line_naming_the_key(minirobot_data, table, key, value, message):
    minirobot_data.setdefault(table, {})[key] = value
    with pytest.raises(pneulaunch.ConfigError) as info:
        parse_config(minirobot_data)
    text = str(info.value)
    assert "\n" not in text
    assert text.startswith(message), text


def test_missing_key_and_unknown_table(minirobot_data):
    del minirobot_data["valve"]["area"]
    with pytest.raises(
        pneulaunch.ConfigError,
        match=r"^valve\.area: give the valve's full opening area or its diameter \(one of them\)$",
    ):
        parse_config(minirobot_data)
    minirobot_data["valve"]["area"] = 1e-4
    minirobot_data["nozzle"] = {}
    with pytest.raises(pneulaunch.ConfigError, match=r"^nozzle: unknown key \(allowed: name, description"):
        parse_config(minirobot_data)


def test_air_with_gap_water_is_rejected(minirobot_data):
    minirobot_data["environment"] = {"medium": "air"}
    with pytest.raises(pneulaunch.ConfigError, match="must be 0 for medium 'air'"):
        parse_config(minirobot_data)


def test_overrides_parse_toml_or_plain_strings():
    assert parse_override("valve.area=1e-4 m^2") == (["valve", "area"], "1e-4 m^2")
    assert parse_override('valve.area="1e-4 m^2"') == (["valve", "area"], "1e-4 m^2")
    assert parse_override("robot.mass=3") == (["robot", "mass"], 3)
    assert parse_override("valve.table=[[0, 0], [0.02, 1]]")[1] == [[0, 0], [0.02, 1]]
    with pytest.raises(pneulaunch.ConfigError, match="expected KEY=VALUE"):
        parse_override("valve.area")


def test_overrides_apply_to_a_copy(minirobot_data):
    changed = apply_overrides(minirobot_data, ["valve.area=1e-4 m^2", "solver.max_time=1"])
    assert changed["valve"]["area"] == "1e-4 m^2"
    assert changed["solver"]["max_time"] == 1
    assert minirobot_data["valve"]["area"] == "9.683e-5 m^2"


def test_typed_values_apply_to_a_copy_as_overrides_do(minirobot_data):
    from pneulaunch.overrides import with_values

    changed = with_values(minirobot_data, {("valve", "area"): 1e-4, ("cylinder", "fill_mass"): 0.5})
    assert changed["valve"]["area"] == 1e-4
    assert "pressure" not in changed["cylinder"]  # fill_mass replaces it, as with --set
    assert minirobot_data["valve"]["area"] == "9.683e-5 m^2"
    assert "pressure" in minirobot_data["cylinder"]
    assert changed == apply_overrides(minirobot_data, ["valve.area=1e-4", "cylinder.fill_mass=0.5"])
    with pytest.raises(pneulaunch.ConfigError, match=r"valve\.area\.x: area is not a table"):
        with_values(minirobot_data, {("valve", "area", "x"): 1.0})


def test_resolved_config_round_trips(minirobot_data, tmp_path):
    config = parse_config(minirobot_data)
    path = tmp_path / "resolved.toml"
    path.write_text(config.to_toml())
    again = pneulaunch.load_config(path)
    assert again == config


def test_file_errors(tmp_path):
    with pytest.raises(pneulaunch.ConfigError, match="config file not found"):
        pneulaunch.load_config(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[cylinder\npressure = 2")
    with pytest.raises(pneulaunch.ConfigError, match="not valid TOML"):
        pneulaunch.load_config(bad)
