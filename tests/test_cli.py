"""The command line as a user runs it: `pneulaunch ...` in a subprocess, and via typer's runner."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib

import pytest
from typer.testing import CliRunner

from pneulaunch.cli import app

runner = CliRunner()
JSON_KEYS = {
    "outcome",
    "exited",
    "exit_time_s",
    "exit_velocity_m_s",
    "peak_acceleration_m_s2",
    "peak_tube_pressure_pa",
    "cylinder_pressure_at_exit_pa",
    "gas_used_kg",
    "mass_balance_error",
    "energy_balance_error",
}


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pneulaunch", *args], capture_output=True, text=True, timeout=120
    )


def test_default_simulate_prints_a_table_with_units():
    done = run("simulate")
    assert done.returncode == 0, done.stderr
    assert "minirobot" in done.stdout
    assert "exited" in done.stdout
    assert "m/s" in done.stdout and "MPa" in done.stdout


def test_json_is_one_object_with_the_contract_keys():
    done = run("simulate", "--json")
    assert done.returncode == 0
    data = json.loads(done.stdout)
    assert JSON_KEYS <= set(data)
    assert data["outcome"] == "exited" and data["exited"] is True
    assert data["exit_velocity_m_s"] == pytest.approx(12.0, rel=0.05)


def test_bad_input_is_one_line_exit_2_no_traceback():
    done = run("simulate", "--set", "cylinder.pressure=-2 MPa")
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr.strip().count("\n") == 0
    assert done.stderr.startswith("error: cylinder.pressure: must be > 0 Pa")
    assert "Traceback" not in done.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["simulate", "missing.toml"], "config file not found"),
        (["simulate", "--preset", "nope"], "unknown preset 'nope'"),
        (["simulate", "--set", "robot.diameter=0.2"], "robot.diameter: must be at most"),
        (["simulate", "--set", "valve.area"], "expected KEY=VALUE"),
        (["simulate", "--set", "valve.colour=red"], "valve.colour: unknown key"),
    ],
)
def test_invalid_input_exit_code_2(args, message):
    result = runner.invoke(app, args)
    assert result.exit_code == 2
    assert message in result.output


def test_config_and_preset_together_is_invalid(tmp_path):
    result = runner.invoke(app, ["simulate", str(tmp_path / "x.toml"), "--preset", "minirobot"])
    assert result.exit_code == 2


def test_set_overrides_a_key():
    base = json.loads(runner.invoke(app, ["simulate", "--json"]).output)
    bigger = json.loads(runner.invoke(app, ["simulate", "--json", "--set", "valve.area=1.2e-4 m^2"]).output)
    assert bigger["exit_time_s"] < base["exit_time_s"]


def test_stalled_launch_is_a_result_exit_0():
    result = runner.invoke(
        app, ["simulate", "--json", "--set", "robot.seal_friction=50 kN", "--set", "solver.max_time=0.3"]
    )
    assert result.exit_code == 0
    data = json.loads(result.output)
    assert data["outcome"] == "stalled" and data["exited"] is False
    assert data["exit_velocity_m_s"] is None
    assert data["reason"]


def test_out_writes_histories_summary_config_and_plot(tmp_path):
    out = tmp_path / "run"
    result = runner.invoke(app, ["simulate", "--preset", "minirobot-preopt", "--out", str(out)])
    assert result.exit_code == 0, result.output
    header = (out / "histories.csv").read_text().splitlines()[0]
    assert header.startswith("time [s],")
    assert "tube_pressure [Pa]" in header and "velocity [m/s]" in header
    summary = json.loads((out / "summary.json").read_text())
    assert JSON_KEYS <= set(summary)
    resolved = tomllib.loads((out / "config.toml").read_text())
    assert resolved["cylinder"]["pressure"] == 2.5e6
    assert (out / "launch.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the resolved config reproduces the run
    again = json.loads(runner.invoke(app, ["simulate", str(out / "config.toml"), "--json"]).output)
    assert again["exit_velocity_m_s"] == pytest.approx(summary["exit_velocity_m_s"], rel=1e-12)


def test_presets_lists_both():
    result = runner.invoke(app, ["presets"])
    assert result.exit_code == 0
    assert "minirobot " in result.output and "minirobot-preopt" in result.output


def test_init_writes_a_template_that_runs(tmp_path):
    path = tmp_path / "launcher.toml"
    assert runner.invoke(app, ["init", str(path)]).exit_code == 0
    text = path.read_text()
    assert "[cylinder]" in text and "# " in text
    mine = json.loads(runner.invoke(app, ["simulate", str(path), "--json"]).output)
    preset = json.loads(runner.invoke(app, ["simulate", "--json"]).output)
    assert mine["exit_velocity_m_s"] == pytest.approx(preset["exit_velocity_m_s"], rel=1e-9)
    again = runner.invoke(app, ["init", str(path)])
    assert again.exit_code == 2 and "exists" in again.output


def test_console_script_help():
    done = subprocess.run(
        [sys.executable, "-c", "from pneulaunch.cli import main; main()", "--help"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0
    assert "simulate" in done.stdout


def test_unwritable_out_is_invalid_input(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    result = runner.invoke(app, ["simulate", "--out", str(blocker / "sub")])
    assert result.exit_code == 2
    assert "cannot write" in result.output


def test_integrator_failure_exits_1(monkeypatch):
    from scipy.integrate import _ivp

    def failing(*args, **kwargs):
        solution = _ivp.ivp.OdeResult(status=-1, message="step size too small", nfev=0)
        return solution

    monkeypatch.setattr("scipy.integrate.solve_ivp", failing)
    result = runner.invoke(app, ["simulate", "--json"])
    assert result.exit_code == 1
    data = json.loads(result.output)
    assert data["outcome"] == "failed"
    assert "step size too small" in data["reason"]


def test_compare_two_saved_runs(tmp_path):
    base, wide = tmp_path / "base", tmp_path / "wide"
    assert runner.invoke(app, ["simulate", "--out", str(base)]).exit_code == 0
    assert (
        runner.invoke(app, ["simulate", "--set", "valve.area=1.2e-4 m^2", "--out", str(wide)]).exit_code == 0
    )
    result = runner.invoke(
        app, ["compare", str(base), str(wide), "--label", "paper", "--label", "wider valve"]
    )
    assert result.exit_code == 0, result.output
    assert "exit velocity" in result.output and "m/s" in result.output and "%" in result.output
    out = tmp_path / "cmp"
    result = runner.invoke(app, ["compare", str(base), str(wide), "--json", "--out", str(out)])
    report = json.loads(result.stdout)
    first, second = report["runs"]
    assert first["relative_difference"]["exit_velocity_m_s"] == 0.0
    ratio = second["exit_velocity_m_s"] / first["exit_velocity_m_s"] - 1
    assert second["relative_difference"]["exit_velocity_m_s"] == pytest.approx(ratio)
    assert first["history_difference"]["velocity"]["rms"] == 0.0
    assert second["history_difference"]["velocity"]["max_abs"] > 0
    assert (out / "compare.png").read_bytes()[:4] == b"\x89PNG"
    assert json.loads((out / "compare.json").read_text()) == report


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["nowhere"], "neither a result folder"),
        (["RUN", "--label", "a", "--label", "b"], "--label: give one per run"),
    ],
)
def test_compare_bad_input_exit_2(tmp_path, args, message):
    run = tmp_path / "run"
    assert runner.invoke(app, ["simulate", "--out", str(run)]).exit_code == 0
    args = [str(run) if a == "RUN" else (str(tmp_path / a) if a == "nowhere" else a) for a in args]
    result = runner.invoke(app, ["compare", *args])
    assert result.exit_code == 2 and message in result.output
    assert "Traceback" not in result.output
