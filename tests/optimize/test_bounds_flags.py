"""Optima at their bounds and velocities that peak inside the tube are said (issue 25), in the
JSON as ``at_bound`` per variable (as ``sweep`` does) and as warnings on the command line."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from pneulaunch.cli import app
from pneulaunch.keys import at_bound, bound_advice

runner = CliRunner()
PRESSURE_ONLY = ["--set", 'optimize.variables={"cylinder.pressure"=["1.5 MPa","3 MPa"]}']
SMALL = ["--objective", "max_exit_velocity", "--particles", "6", "--seed", "1", "--json"]


def test_at_bound_is_within_one_percent_of_the_range():
    assert at_bound(1.0149, 1.0, 2.5) == "lower" and at_bound(1.016, 1.0, 2.5) is None
    assert at_bound(2.486, 1.0, 2.5) == "upper" and at_bound(2.484, 1.0, 2.5) is None
    assert "raise its upper bound" in bound_advice("valve.area", "upper")
    assert "lower its lower bound" in bound_advice("valve.area", "lower")
    assert bound_advice("valve.area", None) == ""


def test_an_optimum_on_its_bound_is_flagged():
    """More pressure always launches faster: the optimum sits on the upper bound."""
    result = runner.invoke(app, ["optimize", *PRESSURE_ONLY, *SMALL, "--generations", "5"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["best"]["cylinder.pressure"] == pytest.approx(3e6, rel=1e-3)
    assert data["at_bound"] == {"cylinder.pressure": "upper"}
    assert any("cylinder.pressure is at its upper bound" in w for w in data["warnings"])
    table = runner.invoke(app, ["optimize", *PRESSURE_ONLY, *SMALL[:-1], "--generations", "5"])
    assert "warning: cylinder.pressure is at its upper bound" in " ".join(table.output.split())


def test_an_optimum_that_peaks_inside_the_tube_is_flagged():
    result = runner.invoke(
        app, ["optimize", "--set", "tube.length=3", *PRESSURE_ONLY, *SMALL, "--generations", "2"]
    )
    data = json.loads(result.stdout)
    assert data["summary"]["velocity_peaks_in_tube"]
    (warning,) = [w for w in data["warnings"] if "peaks inside the tube" in w]
    s = data["summary"]
    assert f"{s['peak_velocity_m_s']:.4g} m/s at {s['peak_velocity_displacement_m']:.4g} m" in warning


def test_a_front_says_where_its_designs_sit_on_the_bounds():
    result = runner.invoke(
        app,
        ["pareto", *PRESSURE_ONLY, "--population", "8", "--generations", "3", "--seed", "2", "--json"],
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    pressures = np.array([row["cylinder.pressure"] for row in data["front"]])
    upper = float(np.mean(pressures >= 3e6 - 0.01 * 1.5e6))
    lower = float(np.mean(pressures <= 1.5e6 + 0.01 * 1.5e6))
    assert data["at_bound_share"]["cylinder.pressure"] == pytest.approx({"lower": lower, "upper": upper})
    expected = "upper" if upper >= 0.5 else ("lower" if lower >= 0.5 else None)
    assert data["at_bound"]["cylinder.pressure"] == expected
    assert len(data["warnings"]) == sum(side is not None for side in data["at_bound"].values())
