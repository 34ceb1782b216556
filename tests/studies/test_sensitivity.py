"""Sensitivity indices against what the model can and cannot depend on."""

import json

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from pneulaunch.cli import app
from pneulaunch.config import load_config
from pneulaunch.errors import ConfigError
from pneulaunch.studies import parse_range
from pneulaunch.studies.sensitivity import sensitivity

runner = CliRunner()
# coast.stop_speed acts after the exit: no figure of the launch in the tube can depend on it
VARY = ["cylinder.pressure=1.5 MPa:3 MPa", "valve.area=2e-5:1.8e-4", "coast.stop_speed=0.2:2"]


@pytest.fixture(scope="module")
def config():
    return load_config(None)


@pytest.fixture(scope="module")
def sobol(config):
    ranges = [parse_range("--vary", text, config, grid=False) for text in VARY]
    return sensitivity(config, ranges, samples=512, seed=3)


def test_an_input_the_outputs_cannot_depend_on_has_indices_near_zero(sobol):
    for output in ("exit_velocity_m_s", "peak_acceleration_m_s2", "gas_used_kg"):
        idx = sobol.indices[output]["coast.stop_speed"]
        assert abs(idx["S1"]) < 0.01 and idx["ST"] < 1e-6, output
        assert idx["S1_conf"] < 0.05
    # the valve area drives the launch (Section 3.2 of the paper), the pressure second
    v = sobol.indices["exit_velocity_m_s"]
    assert v["valve.area"]["ST"] > v["cylinder.pressure"]["ST"] > 0.05
    # first-order indices of an additive-ish model sum to about one, totals no less than first order
    assert 0.85 < sum(x["S1"] for x in v.values()) < 1.1
    assert all(x["ST"] >= x["S1"] - x["S1_conf"] for x in v.values())


def test_every_row_is_kept_and_the_base_samples_are_a_power_of_two(sobol, config):
    assert len(sobol.table) == 512 * (2 * 3 + 2)
    with pytest.raises(ConfigError, match=r"power of two.*got 1000; try 1024"):
        sensitivity(config, [parse_range("--vary", VARY[0], config, grid=False)], samples=1000)


def test_designs_that_do_not_exit_are_mapped_and_counted(config):
    ranges = [parse_range("--vary", "robot.seal_friction=500 N:8000 N", config, grid=False)]
    result = sensitivity(config, ranges, samples=64, outputs=("exit_velocity_m_s", "exit_time_s"))
    stalled = int((~result.table["exited"]).sum())
    assert stalled > 0
    assert result.mapped["exit_velocity_m_s"]["no_exit"] == stalled
    assert result.mapped["exit_time_s"]["no_exit"] == stalled
    for values in result.indices["exit_velocity_m_s"].values():
        assert all(np.isfinite(v) for v in values.values())


def test_morris_ranks_the_inputs_and_screens_out_the_dummy(config):
    ranges = [parse_range("--vary", text, config, grid=False) for text in VARY]
    result = sensitivity(config, ranges, method="morris", samples=20, seed=1)
    v = result.indices["exit_velocity_m_s"]
    assert set(v["valve.area"]) == {"mu_star", "mu_star_conf", "sigma", "mu"}
    assert v["coast.stop_speed"]["mu_star"] == 0.0
    assert v["valve.area"]["mu_star"] > v["cylinder.pressure"]["mu_star"] > 1.0  # m/s over the range
    assert len(result.table) == 20 * (3 + 1)


def test_the_same_seed_gives_the_same_indices(config, sobol):
    ranges = [parse_range("--vary", text, config, grid=False) for text in VARY]
    again = sensitivity(config, ranges, samples=512, seed=3)
    assert again.indices == sobol.indices


def test_the_command_gives_indices_by_output_and_key(tmp_path):
    args = ["sensitivity", *(x for t in VARY for x in ("--vary", t)), "--samples", "64", "--seed", "2"]
    data = json.loads(runner.invoke(app, [*args, "--json"]).output)
    assert set(data["indices"]["exit_velocity_m_s"]["valve.area"]) == {"S1", "S1_conf", "ST", "ST_conf"}
    assert data["designs"] == 64 * 8 and data["samples"] == 64 and data["method"] == "sobol"
    assert "valve.area|coast.stop_speed" in data["second_order"]["exit_velocity_m_s"]
    result = runner.invoke(app, [*args, "--out", str(tmp_path / "s")])
    assert result.exit_code == 0 and "S1_conf" in result.output
    long = pd.read_csv(tmp_path / "s" / "sensitivity_indices.csv")
    assert set(long.columns) == {"output", "key", "index", "value"}
    assert (tmp_path / "s" / "sensitivity.png").exists() and (tmp_path / "s" / "sensitivity.csv").exists()
    bad = runner.invoke(app, ["sensitivity", "--vary", VARY[0], "--method", "fast"])
    assert bad.exit_code == 2 and "--method: must be one of sobol, morris" in bad.output


def test_indices_the_samples_cannot_pin_down_are_flagged_unreliable(config, sobol, tmp_path):
    """Issue 23: total indices of 4.97 +- 8.86 came out unflagged. With 8 base samples the
    bootstrap intervals are wider than the indices; with 512 the main effects are reliable."""
    ranges = [parse_range("--vary", text, config, grid=False) for text in VARY]
    few = sensitivity(config, ranges, samples=8, seed=3)
    flagged = few.unreliable()
    assert flagged, few.indices
    for output, by_key in flagged.items():
        for key, why in by_key.items():
            values = few.indices[output][key]
            wide = values["ST_conf"] > values["ST"] or values["S1_conf"] > abs(values["S1"])
            assert values["ST"] > 1 or wide
            assert "> " in why
    assert few.to_dict()["unreliable"] == flagged
    from pneulaunch.studies.report_sections import sensitivity_section

    assert "unreliable (" in sensitivity_section(few)
    assert "valve.area" not in sobol.unreliable().get("exit_velocity_m_s", {})
    args = ["sensitivity", *(x for t in VARY for x in ("--vary", t)), "--samples", "8", "--seed", "3"]
    shown = runner.invoke(app, args)
    assert shown.exit_code == 0 and "unreliable" in shown.output
