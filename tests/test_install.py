"""The package installed without extras (issue 23, item 7): ``pip install pneulaunch`` into a fresh
venv runs the core features, the real gas included (CoolProp is a core dependency), and every
feature of an extra that is not installed says in one line which extra to install.

The package is installed editable from this checkout (its compiled kernels then share the
suite's cache: the same source files), with its core dependencies only, from the package index
or pip's cache.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def bare(tmp_path_factory) -> Path:
    """The bin folder of a fresh venv with pneulaunch and its core dependencies only."""
    venv = tmp_path_factory.mktemp("bare") / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    pip = [str(venv / "bin" / "python"), "-m", "pip", "install", "-q", "--disable-pip-version-check"]
    subprocess.run([*pip, "-e", str(ROOT)], check=True, capture_output=True, text=True)
    return venv / "bin"


def run(bare: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(bare / "pneulaunch"), *args], cwd=cwd, capture_output=True, text=True)


def test_no_extra_is_installed(bare):
    code = "import importlib.util as u; print([m for m in ('foamlib', 'cv2', 'openpyxl', 'distributed', "
    code += "'dask_jobqueue', 'playwright') if u.find_spec(m)], bool(u.find_spec('CoolProp')))"
    out = subprocess.run([str(bare / "python"), "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["[]", "True"]


def test_core_commands_run_without_extras(bare, tmp_path):
    ideal = run(bare, "simulate", "--json", cwd=tmp_path)
    assert ideal.returncode == 0, ideal.stderr
    assert json.loads(ideal.stdout)["outcome"] == "exited"
    real = run(bare, "simulate", "--set", "cylinder.gas_model=real", "--json", cwd=tmp_path)
    assert real.returncode == 0, real.stderr
    assert json.loads(real.stdout)["outcome"] == "exited"
    small = ["--particles", "4", "--generations", "2"]
    optimized = run(bare, "optimize", *small, "--out", "optimize", cwd=tmp_path)
    assert optimized.returncode == 0, optimized.stderr
    sweep = run(bare, "sweep", "--vary", "cylinder.pressure=1.5 MPa:3 MPa:5", "--out", "sweep", cwd=tmp_path)
    assert sweep.returncode == 0, sweep.stderr
    assert (tmp_path / "sweep" / "sweep.csv").exists()
    report = run(bare, "report", "--out", "report.html", cwd=tmp_path)
    assert report.returncode == 0, report.stderr
    assert (tmp_path / "report.html").stat().st_size > 10_000


@pytest.mark.parametrize(
    "args, extra",
    [
        (["track", "shot.mp4", "--fps", "1000", "--scale", "2500 px/m", "--roi", "1,1,5,5"], "video"),
        (["sweep", "--vary", "cylinder.pressure=1.5 MPa:3 MPa:3", "--executor", "dask"], "cluster"),
    ],
)
def test_a_missing_extra_is_one_line_naming_it(bare, tmp_path, args, extra):
    (tmp_path / "shot.mp4").write_bytes(b"")
    result = run(bare, *args, cwd=tmp_path)
    assert result.returncode != 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert f"pip install 'pneulaunch[{extra}]'" in lines[0]
