"""Peak acceleration of an air launch, in every model of the air ahead (issue 23, item 1).

The launcher of the issue (10 L at 8 barg behind a 1 inch valve, a 60 mm x 1.5 m barrel, a
light projectile) at a design where the batch solver's peak was 4.95 x the real one with the
gas-dynamic column: the step that ends at the head-out, where the column ends, already sees the
ambient pressure, and a parabola through it and the two steps before spanned the jump
(``solvers.steps.lands_past_jump``).
"""

from __future__ import annotations

import numpy as np
import pytest

from pneulaunch import load_config
from pneulaunch.designs import simulate_batch
from pneulaunch.simulation import simulate

LAUNCHER = {
    "cylinder": {"pressure": "901341.6969305732 Pa", "volume": "10 L", "gas": "air"},
    "valve": {
        "area": "782.1183032182567 mm^2",
        "opening_time": "6.908933700093835 ms",
        "discharge_coefficient": 0.6,
    },
    "tube": {"diameter": "60 mm", "length": "1.5 m", "dead_volume": "0.2 L"},
    "robot": {"diameter": "60 mm", "length": "80 mm", "mass": "82.4886323740901 g", "seal_friction": "20 N"},
    "environment": {"medium": "air"},
}


@pytest.mark.parametrize("ahead", ["column", "ambient", "gas_dynamic"])
def test_peak_acceleration_is_the_histories_and_the_batch_agrees(ahead):
    config = load_config({**LAUNCHER, "environment": {"medium": "air", "ahead_model": ahead}})
    result = simulate(config)
    assert result.summary["outcome"] == "exited"
    peak = result.summary["peak_acceleration_m_s2"]
    history = float(np.max(result.histories["acceleration"]))
    assert peak == pytest.approx(history, rel=5e-3)
    batch = simulate_batch(config).to_dataframe().iloc[0]
    assert batch["peak_acceleration_m_s2"] == pytest.approx(peak, rel=5e-3)
    assert batch["peak_tube_pressure_pa"] == pytest.approx(result.summary["peak_tube_pressure_pa"], rel=5e-3)


def test_reference_peak_does_not_span_the_head_out():
    """A design of benchmarks/bench_air_peaks.py (seed 23, design 5) whose reference summary read
    6.85 m/s^2: the parabola through the steps around the head-out, where the face pressure
    jumps to ambient, put the running peak at 6.2e6 m/s^2 just after it, and the dense output
    there read the real, small acceleration. The reference now restarts its peak at the head-out
    as the kernel does (solvers.steps.lands_past_jump)."""
    design = {
        **LAUNCHER,
        "cylinder": {"pressure": "1068111.3953686445 Pa", "volume": "10 L", "gas": "air"},
        "valve": {
            "area": "111.54080662375666 mm^2",
            "opening_time": "14.84958804490076 ms",
            "discharge_coefficient": 0.6,
        },
        "tube": {"diameter": "60 mm", "length": "1.365469620000743 m", "dead_volume": "0.2 L"},
        "robot": {
            "diameter": "60 mm",
            "length": "80 mm",
            "mass": "100.68053697752768 g",
            "seal_friction": "34.98028558684735 N",
        },
        "environment": {"medium": "air", "ahead_model": "gas_dynamic"},
    }
    result = simulate(load_config(design))
    history = float(np.max(result.histories["acceleration"]))
    assert history == pytest.approx(3115.0, rel=1e-3)
    assert result.summary["peak_acceleration_m_s2"] == pytest.approx(history, rel=5e-3)


def test_no_vertex_across_a_kink_a_hair_before_the_head_out():
    """Design 1220 of benchmarks/bench_air_peaks.py (seed 23): the reference's last steps before
    the head-out were nanoseconds apart around a kink of the acceleration, and the parabola
    through them peaked at 5339 m/s^2 where the dense output reads 930; the real peak is 3454.
    A vertex that rises above its middle point by more than that point rises above its
    neighbours is no longer taken (summary.track_peak)."""
    from helpers import design_config, random_designs

    bounds = {  # benchmarks/bench_air_peaks.BOUNDS
        "cylinder.pressure": (3e5, 1.2e6),
        "valve.area": (1e-4, 1e-3),
        "valve.opening_time": (1e-3, 2e-2),
        "robot.mass": (0.05, 0.5),
        "robot.seal_friction": (5.0, 50.0),
        "tube.length": (0.5, 2.0),
    }
    base = {**LAUNCHER, "environment": {"medium": "air", "ahead_model": "gas_dynamic"}}
    base["valve"] = {**LAUNCHER["valve"], "opening_time": "10 ms"}
    base["solver"] = {"output_interval": "5 us"}
    config = design_config(load_config(base).to_dict(), random_designs(2000, 23, bounds), 1220)
    result = simulate(config)
    history = float(np.max(result.histories["acceleration"]))
    assert history == pytest.approx(3454.1, rel=1e-3)
    assert result.summary["peak_acceleration_m_s2"] == pytest.approx(history, rel=5e-3)
    batch = simulate_batch(config).to_dataframe().iloc[0]
    assert batch["peak_acceleration_m_s2"] == pytest.approx(history, rel=5e-3)


def test_a_vertex_across_a_kink_is_not_a_peak():
    from pneulaunch.summary import PEAK, PEAK_BUFFER, start_peak, track_peak

    smooth, kink = np.empty(PEAK_BUFFER), np.empty(PEAK_BUFFER)
    for buffer, points in ((smooth, [(0.0, 0.0), (1.0, 0.75), (2.0, 1.0), (3.0, 0.75)]),
                           (kink, [(0.0, 0.0), (1.0, 0.5), (2.0, 1.0), (2.0 + 1e-9, 0.2)])):  # fmt: skip
        start_peak(buffer, *points[0])
        for t, v in points[1:]:
            track_peak(buffer, t, v)
    assert smooth[PEAK] == pytest.approx(1.0)  # v = 1 - (t - 2)^2 / 4: the vertex itself
    assert kink[PEAK] == 1.0  # the steps' largest, not the parabola's 2e8
