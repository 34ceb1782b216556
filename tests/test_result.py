"""The Result object: histories with units, DataFrame export, saving and plotting."""

import json

import numpy as np
import pytest

import pneulaunch
from pneulaunch.result import HISTORY_UNITS, SUMMARY_FIELDS


@pytest.fixture(scope="module")
def result():
    return pneulaunch.simulate(pneulaunch.load_config(preset="minirobot"))


def test_histories_have_units_and_equal_lengths(result):
    lengths = {len(v) for v in result.histories.values()}
    assert len(lengths) == 1
    assert set(result.units) == set(HISTORY_UNITS) - {"flow_force", "seal_force"}  # CFD runs only
    assert result.units["tube_pressure"] == "Pa"
    assert np.all(np.diff(result["time"]) > 0)


def test_save_and_load_round_trip(result, tmp_path):
    result.save(tmp_path / "run")
    loaded = pneulaunch.Result.load(tmp_path / "run")
    assert loaded.outcome == result.outcome and loaded.balances == result.balances
    assert loaded.summary["exit_velocity_m_s"] == result.summary["exit_velocity_m_s"]
    assert [e.name for e in loaded.events] == [e.name for e in result.events]
    assert np.allclose(loaded["velocity"], result["velocity"], rtol=1e-9)
    assert loaded.config.cylinder.pressure == result.config.cylinder.pressure


def test_load_rejects_unknown_columns(result, tmp_path):
    paths = result.save(tmp_path / "run")
    text = paths["histories"].read_text().replace("velocity [m/s]", "speed [m/s]", 1)
    paths["histories"].write_text(text)
    with pytest.raises(ValueError, match="unknown columns speed"):
        pneulaunch.Result.load(tmp_path / "run")


def test_summary_keys_and_json(result):
    assert set(SUMMARY_FIELDS) <= set(result.summary)
    text = json.dumps(result.to_dict(), allow_nan=False)
    assert json.loads(text)["events"][-1]["name"] == "exit"


def test_dataframe(result):
    frame = result.to_dataframe()
    assert list(frame.columns) == list(result.histories)
    assert frame.attrs["units"]["velocity"] == "m/s"
    with_units = result.to_dataframe(units_in_header=True)
    assert "velocity [m/s]" in with_units.columns


def test_gas_used_equals_tube_gain(result):
    gained = result["tube_gas_mass"][-1] - result["tube_gas_mass"][0]
    assert result.summary["gas_used_kg"] == pytest.approx(gained, rel=1e-9)


def test_plot_has_six_labelled_panels(result):
    figure = result.plot()
    labels = [ax.get_ylabel() for ax in figure.axes]
    assert labels == [
        "cylinder pressure [MPa abs]",
        "tube pressure [MPa abs]",
        "tube gas temperature [K]",
        "robot velocity [m/s]",
        "robot displacement [m]",
        "robot acceleration [m/s^2]",
    ]
    assert all(ax.get_xlabel() == "time [s]" for ax in figure.axes[3:])
    imperial = [ax.get_ylabel() for ax in result.plot("imperial").axes]
    assert imperial[:3] == ["cylinder pressure [psia]", "tube pressure [psia]", "tube gas temperature [degF]"]
    # the cylinder's 2 MPa is 290.08 psi
    assert max(result.plot("imperial").axes[0].lines[0].get_ydata()) == pytest.approx(290.075, abs=1e-3)


def test_a_millisecond_launch_is_drawn_in_ms():
    from pathlib import Path

    import pneulaunch

    bench = Path(__file__).resolve().parents[1] / "examples" / "air_bench_launcher.toml"
    air = pneulaunch.simulate(pneulaunch.load_config(bench))
    assert air.summary["final_time_s"] < 0.05  # 43 ms
    assert all(ax.get_xlabel() == "time [ms]" for ax in air.plot().axes[3:])


def test_save(result, tmp_path):
    paths = result.save(tmp_path)
    assert all(p.exists() for p in paths.values())


def test_outcome_names_are_one_list():
    """Result.Outcome (names) and summary's outcome codes (the kernel's) are the same list."""
    from pneulaunch.result import Outcome
    from pneulaunch.summary import OUTCOME_NAMES

    assert tuple(o.value for o in Outcome) == OUTCOME_NAMES
