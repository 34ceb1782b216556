"""Every key the lumped model honours is represented by the CFD case or refused in one line
naming it (no OpenFOAM needed: the refusal comes before anything is written)."""

import pytest
from typer.testing import CliRunner

import pneulaunch
from pneulaunch.cfd.case import write_case
from pneulaunch.cfd.support import refusal
from pneulaunch.cli import app

runner = CliRunner()


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ('cylinder.gas_model="real"', "cylinder.gas_model"),
        ('heat_transfer.model="convective"', "heat_transfer.model"),
        ('heat_transfer.tube_model="isothermal"', "heat_transfer.tube_model"),
        ("tube.elevation=30 deg", "tube.elevation"),
        ("robot.thrust_efficiency=0.9", "robot.thrust_efficiency"),
    ],
)
def test_a_key_the_case_cannot_represent_is_refused_by_name(override, key, tmp_path):
    config = pneulaunch.load_config(preset="minirobot", overrides=[override])
    message = refusal(config)
    assert message is not None and message.startswith(f"{key}:") and "\n" not in message
    with pytest.raises(ValueError, match=key):
        write_case(config, tmp_path / "case")
    assert not (tmp_path / "case").exists()  # refused before anything is written
    result = runner.invoke(app, ["cfd", "setup", "--case", str(tmp_path / "cli"), "--set", override])
    assert result.exit_code != 0 and key in result.output and "Traceback" not in result.output


def test_an_air_launcher_resolves_the_air_ahead(tmp_path):
    """In air the medium's phase is air as a perfect gas at the ambient pressure (no surface
    tension between two gases)."""
    from pathlib import Path

    from pneulaunch.cfd.metadata import foamlib

    example = Path(__file__).parents[2] / "examples" / "air_bench_launcher.toml"
    config = pneulaunch.load_config(example, overrides=["robot.tail_seal=true"])
    assert refusal(config) is None
    info = write_case(config, tmp_path / "air", allow_unchoked=True)  # its valve unchokes at 4.4 ms
    FoamFile = foamlib().FoamFile
    medium = FoamFile(info.path / "constant" / "thermophysicalProperties.water")
    assert medium["thermoType"]["equationOfState"] == "perfectGas"
    assert FoamFile(info.path / "constant" / "thermophysicalProperties")["sigma"] == 0


def test_what_the_case_represents_is_not_refused():
    """The cylinder's own heat model and its gas reach the case through the inflow table; the
    resistance and the gap leak are what the CFD resolves."""
    for overrides in (
        [],
        ['heat_transfer.cylinder_model="convective"'],
        ['cylinder.gas="nitrogen"'],
        ['robot.resistance_model="refined"', "leakage.gap_flow_coefficient=0.6"],
    ):
        assert refusal(pneulaunch.load_config(preset="minirobot", overrides=overrides)) is None


def test_a_design_whose_valve_unchokes_is_refused_unless_allowed(tmp_path):
    """A 0.5 MPa cylinder: the lumped tube passes 0.528 of its pressure, so the inflow table
    would carry the lumped tube's back pressure, not the CFD's."""
    config = pneulaunch.load_config(preset="minirobot", overrides=["cylinder.pressure=0.6 MPa"])
    with pytest.raises(ValueError, match=r"valve: unchokes at .*--allow-unchoked"):
        write_case(config, tmp_path / "refused")
    assert not (tmp_path / "refused").exists()
    info = write_case(config, tmp_path / "allowed", allow_unchoked=True)
    assert info.choked_until is not None and info.choked_until > 0
    result = runner.invoke(
        app, ["cfd", "setup", "--case", str(tmp_path / "cli"), "--set", "cylinder.pressure=0.6 MPa"]
    )
    assert result.exit_code != 0 and "--allow-unchoked" in result.output
