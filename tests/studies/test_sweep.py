"""Sweeps against single simulations, and as a user runs them."""

import json

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from pneulaunch.cli import app
from pneulaunch.config import apply_overrides, load_config, parse_config
from pneulaunch.errors import ConfigError
from pneulaunch.simulation import simulate
from pneulaunch.solvers.batch import simulate_batch
from pneulaunch.studies import parse_range, sweep
from pneulaunch.studies.table import BALANCE_KEYS

runner = CliRunner()


@pytest.fixture(scope="module")
def config():
    return load_config(None)


@pytest.fixture(scope="module")
def barrel(config):
    """The issue's barrel-length scan: the best length, and longer barrels slowing the robot."""
    return sweep(config, [parse_range("--vary", "tube.length=0.4 m:3 m:27", config, grid=True)])


def test_a_sweep_point_equals_a_single_simulation(config):
    ranges = [
        parse_range("--vary", "cylinder.pressure=1.5 MPa:3 MPa:4", config, grid=True),
        parse_range("--vary", "robot.mass=3 kg:5 kg:3", config, grid=True),
    ]
    result = sweep(config, ranges)
    assert len(result.table) == 12
    row = result.table.iloc[7]  # the first key varies slowest: pressure 2.5 MPa, mass 4 kg
    assert (row["cylinder.pressure"], row["robot.mass"]) == (2.5e6, 4.0)
    design = parse_config(apply_overrides(config.to_dict(), ["cylinder.pressure=2.5e6", "robot.mass=4.0"]))
    single = simulate_batch(design)  # the same solver: the same numbers
    assert row["exit_velocity_m_s"] == single.exit_velocity_m_s[0]
    assert row["gas_used_kg"] == single.gas_used_kg[0]
    reference = simulate(design).summary  # the reference integrator, within the batch tolerance
    for key in ("exit_velocity_m_s", "exit_time_s", "coast_distance_1s_m"):
        assert row[key] == pytest.approx(reference[key], rel=2e-5), key
    # a peak is refined on each solver's own steps (summary.py): within 2e-4
    assert row["peak_tube_pressure_pa"] == pytest.approx(reference["peak_tube_pressure_pa"], rel=2e-4)


def test_the_table_has_every_summary_key_of_the_json_contract(config, barrel):
    summary = simulate(config).summary
    missing = set(summary) - set(barrel.table.columns) - {"events", "balances", "solver", "warnings"}
    assert missing == set(BALANCE_KEYS)  # the reference integrator's own check only
    assert list(barrel.table.columns[:2]) == ["tube.length", "outcome"]


def test_the_barrel_scan_finds_the_best_length_and_the_barrels_too_long(barrel):
    data = barrel.to_dict()
    assert data["optimum"]["design"] == {"tube.length": pytest.approx(0.8)}
    assert data["along"]["tube.length"]["at_bound"] is None  # inside the range
    v = barrel.table["exit_velocity_m_s"].to_numpy()
    assert np.nanargmax(v) == 4 and v[4] == pytest.approx(11.991, rel=1e-4)
    too_long = barrel.table["velocity_peaks_in_tube"].to_numpy()
    assert not too_long[:5].any() and too_long[8:].all()  # beyond the optimum the robot slows in the tube
    peaks = barrel.table["peak_velocity_m_s"].to_numpy()
    assert (peaks[too_long] > 1.01 * v[too_long]).all()
    assert data["velocity_peaks_in_tube"]["designs"] == int(too_long.sum())
    # the preset's design velocity of 10 m/s rules out the longest barrels
    assert data["infeasible"] == int((v < 10.0).sum()) > 0


def test_an_optimum_at_the_end_of_a_range_is_flagged(config):
    result = sweep(config, [parse_range("--vary", "cylinder.pressure=1.5 MPa:3 MPa:5", config, grid=True)])
    assert result.to_dict()["along"]["cylinder.pressure"]["at_bound"] == "upper"
    data = config.to_dict()
    data["optimize"]["constraints"] = {}  # no design velocity: the least gas is the lowest pressure
    lowest = sweep(
        parse_config(data),
        [parse_range("--vary", "cylinder.pressure=1.5 MPa:3 MPa:5", config, grid=True)],
        goal="gas_used_kg",
        maximize=False,
    )
    assert lowest.to_dict()["along"]["cylinder.pressure"]["at_bound"] == "lower"


def test_designs_that_do_not_exit_are_marked(config):
    result = sweep(config, [parse_range("--vary", "robot.seal_friction=500 N:6000 N:12", config, grid=True)])
    table = result.table
    assert (~table["exited"]).sum() > 0 and table["exited"].sum() > 0
    assert (table.loc[~table["exited"], "outcome"] == "stalled").all()
    assert not table.loc[~table["exited"], "feasible"].any()
    assert table.loc[~table["exited"], "reason"].str.contains("did not leave the tube").all()


def test_a_sweep_where_every_design_fails_invents_no_values(config, tmp_path):
    """Issue 23: the markers of designs without a figure sat on a flat line at an invented value."""
    from pneulaunch.studies.plots import PANELS, _shown, plot_sweep

    result = sweep(config, [parse_range("--vary", "robot.seal_friction=20 kN:30 kN:6", config, grid=True)])
    assert not result.table["exited"].any()
    figure = plot_sweep(result)
    figure.savefig(tmp_path / "sweep.png")
    for ax, (key, _) in zip(figure.axes, PANELS, strict=True):
        values = _shown(key, result.table[key], "si")
        for line in ax.get_lines():
            y = np.asarray(line.get_ydata(), dtype=float)
            if line.get_transform() == ax.get_xaxis_transform():  # on the x axis: no value known
                assert not np.isfinite(values).any()
            else:  # at the designs' own values
                assert np.isin(y, values).all(), key
    texts = [t.get_text() for t in figure.axes[0].texts]
    assert texts == ["no design has this figure"]  # the exit velocity: none exits


def test_bad_ranges_are_one_line_errors(config):
    with pytest.raises(ConfigError, match=r"--vary tube.length: N must be a whole number >= 2"):
        parse_range("--vary", "tube.length=1:2:1", config, grid=True)
    with pytest.raises(ConfigError, match=r"--vary tube.lengthx: not a config key"):
        parse_range("--vary", "tube.lengthx=1:2:3", config, grid=True)
    with pytest.raises(ConfigError, match="upper bound must exceed"):
        parse_range("--vary", "tube.length=2 m:1 m:3", config, grid=True)
    with pytest.raises(ConfigError, match="given twice"):
        sweep(config, [parse_range("--vary", "tube.length=1:2:3", config, grid=True)] * 2)


def test_the_command_writes_the_table_the_json_and_the_plot(tmp_path):
    out = tmp_path / "sweep"
    args = ["sweep", "--vary", "cylinder.pressure=1.5 MPa:3 MPa:3", "--vary", "valve.area=2e-5:1.8e-4:3"]
    result = runner.invoke(app, [*args, "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "optimum at" in result.output and "MPa" in result.output
    table = pd.read_csv(out / "sweep.csv")
    assert len(table) == 9 and {"cylinder.pressure", "valve.area", "exit_velocity_m_s"} <= set(table.columns)
    assert (out / "sweep.png").stat().st_size > 10_000
    data = json.loads(runner.invoke(app, [*args, "--json"]).output)
    assert data["varied"]["cylinder.pressure"]["unit"] == "Pa"
    assert data["optimum"]["design"] == {"cylinder.pressure": 3e6, "valve.area": 1.8e-4}
    assert data["counts"]["designs"] == 9


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--vary", "tube.length=1:2"], "give KEY=LO:HI:N"),
        (
            ["--vary", "tube.length=1:2:3", "--maximize", "speed"],
            "--maximize/--minimize: must be a summary key",
        ),
        (["--vary", "tube.length=1:2:3", "--executor", "spark"], "--executor: must be one of local, dask"),
        (["--vary", "tube.length=1:2:3", "--scheduler", "tcp://x:1"], "--scheduler: needs --executor dask"),
    ],
)
def test_bad_options_exit_2_with_one_line(args, message):
    result = runner.invoke(app, ["sweep", *args])
    assert result.exit_code == 2
    assert message in result.output and "Traceback" not in result.output
