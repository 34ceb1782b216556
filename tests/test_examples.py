"""The examples run as a user runs them, and print the figures the library computes."""

import itertools
import re
import subprocess
import sys
from pathlib import Path

import pytest

import pneulaunch

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(script: str, cwd: Path, *args: str) -> str:
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *args], cwd=cwd, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def rows(text: str) -> dict[str, list[str]]:
    """Table rows of an example's output by their first cell."""
    return {cells[0]: cells[1:] for line in text.splitlines() if (cells := line.split()) and len(cells) > 3}


def test_air_bench_config_exits():
    result = pneulaunch.simulate(pneulaunch.load_config(EXAMPLES / "air_bench_launcher.toml"))
    assert result.exited
    assert result.summary["ambient_pressure_pa"] == 101325.0


def test_compare_valve_laws(tmp_path):
    table = rows(run("compare_valve_laws.py", tmp_path))
    start, exit_time, velocity, peak = map(float, table["linear"])
    # the minirobot preset, the paper's optimum: exit 0.200 s at 12 m/s, 0.48 MPa
    assert (start, exit_time, velocity, peak) == pytest.approx((0.0632, 0.1999, 11.991, 0.4804), abs=2e-4)
    assert float(table["instant"][0]) < start  # an instant valve starts the robot earlier
    assert (tmp_path / "valve_laws.png").read_bytes()[:4] == b"\x89PNG"


def test_depth_sweep(tmp_path):
    table = rows(run("depth_sweep.py", tmp_path))
    depths = sorted(float(d) for d in table if re.fullmatch(r"[0-9.]+", d))
    assert depths == [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0]
    ambient = {d: float(table[f"{d:.1f}"][0]) for d in depths}
    assert ambient[10.0] == pytest.approx(0.2018, abs=1e-4)  # 1 atm + 10 m of seawater
    velocity = [float(table[f"{d:.1f}"][3]) for d in depths]
    assert all(a > b for a, b in itertools.pairwise(velocity))  # deeper is slower
    assert velocity[2] > 11.991 > velocity[3]  # the preset's 14.2 m lies between 10 and 15 m


def test_optimize_g_limit(tmp_path):
    out = run("optimize_g_limit.py", tmp_path, str(tmp_path / "g-limit"))
    velocity = float(re.search(r"fastest exit within 15 g: ([0-9.]+) m/s", out).group(1))
    peak = float(re.search(r"peak acceleration ([0-9.]+) m/s\^2", out).group(1))
    depth = float(re.search(r"environment.depth\s+([0-9.e+-]+) m", out).group(1))
    assert peak <= 147.1 + 0.1  # the g-limit holds at the printed precision
    assert velocity >= 10.0  # and the preset's design velocity
    assert 5.0 <= depth <= 30.0
    assert (tmp_path / "g-limit" / "comparison.png").exists()


def test_air_ahead_models(tmp_path):
    table = rows(run("air_ahead_models.py", tmp_path))
    column, ambient, gas_dynamic = map(float, table["10g"])
    assert gas_dynamic < column < ambient  # the compression ahead slows a light projectile
    assert column / gas_dynamic - 1 > 0.05
    heavy = list(map(float, table["0.5kg"]))
    assert heavy[2] == pytest.approx(heavy[0], rel=1e-3)  # a heavy one: the column is right
    assert (tmp_path / "ahead_models.png").read_bytes()[:4] == b"\x89PNG"


def test_co2_charges(tmp_path):
    out = run("co2_charges.py", tmp_path)
    assert re.search(r"ideal gas model: refused \(cylinder\.pressure: .*saturation pressure.*= 5\.4 g", out)
    assert re.search(r"real gas model:\s+39\.1 g", out)
    bottle = re.search(r"real, 1\.3 kg \(two-phase\)\s+1\.300 kg charge, exit ([\d.]+) m/s.*two_phase", out)
    assert bottle and 15.0 < float(bottle.group(1)) < 18.0
    assert 'set cylinder.gas_model = "real"' in out  # the ideal bottle is warned about
    assert re.search(
        r"adiabatic : exited, exit [\d.]+ m/s; tube down to 1\d\d\.\d K, .*dry ice at the exit", out
    )
    assert "isothermal: exited" in out
    assert (tmp_path / "co2_charges.png").stat().st_size > 20_000


def test_launcher_studies(tmp_path):
    text = run("launcher_studies.py", tmp_path, str(tmp_path / "studies"))
    best = re.search(r"best barrel: ([\d.]+) m \(([\d.]+) m/s\); too long from ([\d.]+) m", text)
    assert best is not None, text
    assert float(best.group(1)) == pytest.approx(0.8) and float(best.group(2)) == pytest.approx(
        11.99, abs=0.01
    )
    assert float(best.group(3)) > 0.8
    area = re.search(r"S1\s+([\d.]+)\s+ST\s+([\d.]+)\s+valve.area", text)
    assert area is not None and float(area.group(1)) > 0.5
    assert "exits 100%" in text and "launches reach 10 m/s" in text
    for name in (
        "barrel/sweep.png",
        "sensitivity/sensitivity.png",
        "uncertainty/uncertainty_bands.png",
        "salvo/salvo.png",
    ):
        assert (tmp_path / "studies" / name).exists(), name
