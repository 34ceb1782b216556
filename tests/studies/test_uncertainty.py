"""Monte Carlo against quantiles known in advance, and its reproducibility."""

import json

import numpy as np
import pytest
from scipy import stats
from typer.testing import CliRunner

from pneulaunch.cli import app
from pneulaunch.config import load_config
from pneulaunch.errors import ConfigError
from pneulaunch.solvers.batch import simulate_batch
from pneulaunch.studies.spec import parse_distribution
from pneulaunch.studies.uncertainty import uncertainty

runner = CliRunner()


@pytest.fixture(scope="module")
def config():
    return load_config(None)


def test_percentiles_of_a_monotonic_output_are_the_output_at_the_input_percentiles(config):
    """The exit velocity rises with the pressure, so its quantiles are v(P's quantiles)."""
    dist = parse_distribution("--dist", "cylinder.pressure=normal(2 MPa, 0.1 MPa)")
    result = uncertainty(config, [dist], samples=2048, seed=7, histories=0)
    pressures = stats.norm.ppf([0.05, 0.5, 0.95], loc=2e6, scale=1e5)
    expected = simulate_batch(config, {"cylinder.pressure": pressures}).exit_velocity_m_s
    got = result.percentiles["exit_velocity_m_s"]
    assert [got["p5"], got["p50"], got["p95"]] == pytest.approx(expected, rel=2e-3)
    assert result.exit_share() == 1.0 and result.sampler == "sobol"


def test_the_same_seed_gives_the_same_numbers(config):
    dists = [
        parse_distribution("--dist", "robot.seal_friction=uniform(900 N, 1300 N)"),
        parse_distribution("--dist", "valve.discharge_coefficient=triangular(0.55, 0.62, 0.66)"),
    ]
    a = uncertainty(config, dists, samples=300, seed=11, histories=8)
    b = uncertainty(config, dists, samples=300, seed=11, histories=8)
    c = uncertainty(config, dists, samples=300, seed=12, histories=0)
    assert a.percentiles == b.percentiles and a.percentiles != c.percentiles
    assert a.sampler == "latin_hypercube"  # 300 is not a power of two
    for name in a.bands:
        np.testing.assert_array_equal(a.bands[name]["p50"], b.bands[name]["p50"])


def test_the_exit_share_counts_the_stalls_and_the_bands_order(config):
    dists = [parse_distribution("--dist", "robot.seal_friction=uniform(1000 N, 8000 N)")]
    result = uncertainty(config, dists, samples=256, seed=0, histories=16)
    share = result.exit_share()
    assert 0.0 < share < 1.0
    assert share == pytest.approx(result.table["exited"].mean())
    band = result.bands["velocity"]
    ok = np.isfinite(band["p5"])
    assert ok.sum() > 100
    assert (band["p5"][ok] <= band["p50"][ok] + 1e-12).all() and (
        band["p50"][ok] <= band["p95"][ok] + 1e-12
    ).all()
    assert result.percentiles["exit_velocity_m_s"]["p5"] == 0.0  # over 5 % stall: no speed at all


def test_samples_outside_the_allowed_values_are_invalid_and_left_out(config):
    dists = [parse_distribution("--dist", "robot.seal_friction=normal(100 N, 200 N)")]  # a tail below 0 N
    result = uncertainty(config, dists, samples=256, seed=0, histories=0)
    invalid = result.to_dict()["invalid"]
    assert 0 < invalid < 256 and invalid == int(
        (result.table["seal_friction" if False else "outcome"] == "invalid").sum()
    )


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("cylinder.pressure=normal(2 MPa)", "normal takes 2 numbers"),
        ("cylinder.pressure=normal(2 MPa, -1 MPa)", "standard deviation must be > 0"),
        ("cylinder.pressure=uniform(3 MPa, 2 MPa)", "hi must exceed lo"),
        ("cylinder.pressure=triangular(1, 3, 2)", "lo <= mode <= hi"),
        ("cylinder.pressure=gamma(1, 2)", "give normal(mean,sd)"),
        ("cylinder.pressure=normal(2 kg, 1 kg)", "--dist cylinder.pressure"),
    ],
)
def test_bad_distributions_are_one_line_errors(text, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)")):
        parse_distribution("--dist", text)


def test_the_command_gives_percentiles_histograms_and_bands(tmp_path):
    args = ["uncertainty", "--dist", "cylinder.pressure=normal(2 MPa, 0.05 MPa)", "--samples", "128"]
    data = json.loads(runner.invoke(app, [*args, "--histories", "4", "--json"]).output)
    assert set(data["percentiles"]["exit_velocity_m_s"]) == {"p5", "p50", "p95"}
    assert data["exit_share"] == 1.0 and data["seed"] == 0
    result = runner.invoke(app, [*args, "--histories", "6", "--out", str(tmp_path / "u")])
    assert result.exit_code == 0, result.output
    for name in (
        "uncertainty.csv",
        "uncertainty.json",
        "uncertainty.png",
        "uncertainty_bands.csv",
        "uncertainty_bands.png",
    ):
        assert (tmp_path / "u" / name).exists(), name
    assert "p95" in result.output


def test_a_distribution_must_centre_on_a_valid_numeric_value(config):
    with pytest.raises(ConfigError, match=r"--dist cylinder.pressure: cylinder.pressure: must exceed"):
        parse_distribution("--dist", "cylinder.pressure=normal(0.1 MPa, 0.01 MPa)", config)
    with pytest.raises(ConfigError, match=r"--dist valve.opening_law"):
        parse_distribution("--dist", "valve.opening_law=uniform(0, 1)", config)
    with pytest.raises(ConfigError, match=r"--dist valve.discharge_coefficient: '2 MPa' is not"):
        parse_distribution("--dist", "valve.discharge_coefficient=normal(0.6, 2 MPa)", config)
