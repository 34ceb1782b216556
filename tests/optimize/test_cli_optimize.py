"""`pneulaunch optimize` and `pneulaunch pareto` as a user runs them."""

import json
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from pneulaunch.cli import app

runner = CliRunner()
KEYS = {"best", "objective", "summary", "evaluations", "generations", "wall_time_s", "seed"}
SIMULATE_KEYS = {"outcome", "exited", "exit_time_s", "exit_velocity_m_s", "peak_acceleration_m_s2",
                 "peak_tube_pressure_pa", "cylinder_pressure_at_exit_pa", "gas_used_kg",
                 "mass_balance_error", "energy_balance_error"}  # fmt: skip


def test_optimize_json_contract():
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "pneulaunch",
            "optimize",
            "--generations",
            "20",
            "--particles",
            "10",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert set(data) >= KEYS
    assert set(data["best"]) == {"cylinder.pressure", "cylinder.volume", "valve.opening_time", "valve.area"}
    assert set(data["summary"]) >= SIMULATE_KEYS
    assert data["generations"] == 20 and data["evaluations"] == 10 * 21 and data["seed"] == 0


def test_optimize_table_and_out(tmp_path):
    result = runner.invoke(
        app, ["optimize", "--generations", "10", "--particles", "8", "--out", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    assert "PSO optimum" in result.stdout and "MPa" in result.stdout
    for name in ("summary.json", "convergence.csv", "convergence.png", "comparison.png", "best_config.toml",
                 "checkpoint.json"):  # fmt: skip
        assert (tmp_path / name).exists(), name


def test_resume_from_out_matches_uninterrupted(tmp_path):
    full = json.loads(
        runner.invoke(app, ["optimize", "--generations", "12", "--particles", "8", "--json"]).stdout
    )
    first = runner.invoke(app, ["optimize", "--generations", "6", "--particles", "8", "--out", str(tmp_path)])
    assert first.exit_code == 0
    resumed = runner.invoke(
        app,
        ["optimize", "--generations", "12", "--particles", "8", "--out", str(tmp_path), "--resume", "--json"],
    )
    assert resumed.exit_code == 0, resumed.output
    assert json.loads(resumed.stdout)["best"] == full["best"]


def test_de_algorithm():
    result = runner.invoke(
        app, ["optimize", "--algorithm", "de", "--generations", "5", "--particles", "12", "--json"]
    )
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["algorithm"] == "de"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["optimize", "--resume"], "--resume needs --out"),
        (["optimize", "--algorithm", "annealing"], "optimize.algorithm"),
        (["optimize", "--objective", "fastest"], "optimize.objective"),
        (["optimize", "--set", "optimize.variables={'valve.colour' = [1, 2]}"], "valve.colour"),
        (["optimize", "--set", "optimize.constraints.max_acceleration=-3 m/s^2"], "max_acceleration"),
    ],
)
def test_optimize_bad_input_exit_2(args, message):
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    assert message in result.output


def test_resume_without_checkpoint(tmp_path):
    result = runner.invoke(app, ["optimize", "--out", str(tmp_path), "--resume", "--generations", "3"])
    assert result.exit_code == 2
    assert "no checkpoint" in result.output


def test_pareto_json_and_out(tmp_path):
    result = runner.invoke(
        app, ["pareto", "--population", "20", "--generations", "8", "--json", "--out", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["front"] and data["reference"]["exit_velocity_m_s"] == pytest.approx(12.0, rel=0.05)
    assert (tmp_path / "pareto.png").exists()
    header = (tmp_path / "pareto.csv").read_text().splitlines()[0]
    assert "cylinder.pressure [Pa]" in header and "exit_velocity_m_s [m/s]" in header


def test_pareto_table():
    result = runner.invoke(app, ["pareto", "--population", "20", "--generations", "5"])
    assert result.exit_code == 0
    assert "paper's optimum" in result.stdout
