"""The examples run as a user runs them."""

import subprocess
import sys
from pathlib import Path

import pytest

import pneulaunch

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_air_bench_config_exits():
    result = pneulaunch.simulate(pneulaunch.load_config(EXAMPLES / "air_bench_launcher.toml"))
    assert result.exited
    assert result.summary["ambient_pressure_pa"] == 101325.0


@pytest.mark.parametrize("script", ["compare_valve_laws.py", "depth_sweep.py", "optimize_g_limit.py"])
def test_example_scripts_run(script, tmp_path):
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / script)], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    assert "m/s" in done.stdout
