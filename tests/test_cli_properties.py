"""Property-based: whatever a user types, the CLI ends in a typed outcome or a one-line error.

Exit code 0 (completed), 1 (the integrator failed, with a reason) or 2 (invalid input, one
line); never a traceback; JSON without NaN or infinity; bounded time (every run is capped at
0.5 s of simulated time, and the stored samples are bounded by the config's validation).
"""

import json

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import pneulaunch
from pneulaunch.cli import app

runner = CliRunner()
KEYS = (
    "cylinder.pressure", "cylinder.volume", "cylinder.temperature", "cylinder.gas", "valve.area",
    "valve.opening_time", "valve.discharge_coefficient", "valve.opening_law", "valve.closing_time",
    "tube.diameter", "tube.length", "tube.dead_volume", "robot.diameter", "robot.length", "robot.mass",
    "robot.drag_coefficient", "robot.friction_coefficient", "robot.seal_friction", "environment.medium",
    "environment.depth", "environment.density", "environment.ambient_pressure",
    "leakage.gap_flow_coefficient", "solver.output_interval", "solver.method", "solver.rtol", "valve.colour",
    "cylinder",
)  # fmt: skip
TEXT = (
    "0", "-1", "1e308", "1e-300", "nan", "inf", "2 MPa", "7 barg", "70 psig", "30 L", "1 m", "102 mm",
    "20 degC", "abc", "", "100 GPa", "0 s", "air", "helium", "instant", "cosine", "table", "water",
    "RK45", "[1, 2]", "true",
)  # fmt: skip
VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=1e-6, max_value=1e7),
    st.integers(-(10**6), 10**6),
    st.sampled_from(TEXT),
)


def strict_json(text: str) -> dict:
    def refuse(constant: str) -> float:
        raise ValueError(f"{constant} in the JSON")

    return json.loads(text, parse_constant=refuse)


@settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(overrides=st.lists(st.tuples(st.sampled_from(KEYS), VALUES), max_size=3))
def test_simulate_ends_in_a_typed_outcome_or_one_line(overrides):
    sets = [arg for key, value in overrides for arg in ("--set", f"{key}={value}")]
    result = runner.invoke(app, ["simulate", "--json", "--set", "solver.max_time=0.5 s", *sets])
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    assert result.exit_code in (0, 1, 2), result.output
    assert "Traceback" not in result.output
    if result.exit_code == 2:
        assert result.output.startswith("error: ") and len(result.output.strip().splitlines()) == 1
        return
    data = strict_json(result.stdout.strip().splitlines()[-1])
    assert data["outcome"] in ("exited", "stalled", "failed") and data["reason"]
    assert (result.exit_code == 1) == (data["outcome"] == "failed")
    assert data["exited"] == (data["outcome"] == "exited")


@settings(max_examples=15, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(
    pressures=st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=6),
    areas=st.floats(min_value=-1.0, max_value=1.0),
)
def test_a_batch_marks_bad_designs_row_by_row(pressures, areas):
    from pneulaunch.solvers.batch import simulate_batch

    designs = {"cylinder.pressure": pressures, "valve.area": [areas] * len(pressures)}
    batch = simulate_batch(pneulaunch.load_config(), designs, max_time=0.5)
    assert len(batch) == len(pressures)
    assert set(batch.outcome) <= {"exited", "stalled", "failed", "invalid"}
    for i, outcome in enumerate(batch.outcome):
        assert (outcome == "invalid") == (i in batch.errors)
        if outcome == "exited":
            assert np.isfinite(batch.exit_velocity_m_s[i])


STUDY_KEYS = (
    "tube.length",
    "cylinder.pressure",
    "robot.mass",
    "valve.opening_law",
    "robot.tail_seal",
    "nope.key",
)
BOUNDS = ("0", "-1", "1e308", "nan", "inf", "2 MPa", "0.5 m", "3 kg", "abc", "", "1e-9", "2")
SHAPES = (
    "normal({a}, {b})",
    "uniform({a}, {b})",
    "triangular({a}, {b}, {b})",
    "normal({a})",
    "gamma({a}, {b})",
)


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(
    key=st.sampled_from(STUDY_KEYS),
    low=st.sampled_from(BOUNDS),
    high=st.sampled_from(BOUNDS),
    count=st.sampled_from(("0", "1", "3", "x", "-2")),
    shape=st.sampled_from(SHAPES),
)
def test_study_options_end_in_a_result_or_one_line(key, low, high, count, shape):
    runs = (
        ["sweep", "--json", "--vary", f"{key}={low}:{high}:{count}"],
        ["sensitivity", "--json", "--samples", "8", "--vary", f"{key}={low}:{high}"],
        [
            "uncertainty",
            "--json",
            "--samples",
            "8",
            "--histories",
            "0",
            "--dist",
            f"{key}=" + shape.format(a=low, b=high),
        ],
    )
    for args in runs:
        result = runner.invoke(app, [*args, "--set", "solver.max_time=0.5 s"])
        assert result.exception is None or isinstance(result.exception, SystemExit), (
            args,
            repr(result.exception),
        )
        assert result.exit_code in (0, 2), (args, result.output)
        if result.exit_code == 2:
            assert result.output.startswith("error: ") and len(result.output.strip().splitlines()) == 1, (
                result.output
            )
        else:
            strict_json(result.stdout.strip().splitlines()[-1])
