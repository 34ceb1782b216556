"""The compiled batch path against the reference integrator (issue 3: 1,000 random designs)."""

from __future__ import annotations

import numpy as np
import pytest

import pneulaunch
from pneulaunch.solvers.batch import (
    DIRECT_KEYS,
    compare_with_reference,
    parameter_rows,
    random_designs,
    simulate_batch,
)


@pytest.fixture(scope="module")
def minirobot():
    return pneulaunch.load_config(preset="minirobot")


@pytest.mark.parametrize(("law", "n"), [("linear", 1000), ("cosine", 200), ("instant", 200)])
def test_batch_agrees_with_reference_over_random_designs(law, n):
    designs = random_designs(n, seed=12345)
    base = pneulaunch.load_config(preset="minirobot", overrides=[f"valve.opening_law='{law}'"])
    figures = compare_with_reference(base, designs)
    assert figures["outcome_mismatches"] == 0, figures["mismatch_indices"]
    assert figures["exited"] > n // 2  # the sample is not all failures
    assert figures["max_rel_error_exit_velocity"] < 1e-3
    assert figures["max_rel_error_exit_time"] < 1e-3


def test_minirobot_summary_matches_reference(minirobot):
    batch = simulate_batch(minirobot)
    reference = pneulaunch.simulate(minirobot).summary
    assert batch.outcome[0] == "exited"
    for key in (
        "exit_time_s",
        "exit_velocity_m_s",
        "cylinder_pressure_at_exit_pa",
        "gas_used_kg",
        "start_time_s",
    ):
        assert getattr(batch, key)[0] == pytest.approx(reference[key], rel=1e-5), key
    assert batch.peak_tube_pressure_pa[0] == pytest.approx(reference["peak_tube_pressure_pa"], rel=1e-3)
    assert batch.peak_acceleration_m_s2[0] == pytest.approx(reference["peak_acceleration_m_s2"], rel=1e-3)


def test_stalled_and_stopping_designs(minirobot):
    batch = simulate_batch(
        minirobot,
        {"valve.closing_time": [0.07, 1.0], "valve.area": [9.683e-5, 1e-6]},
        max_time=0.6,
    )
    assert list(batch.outcome) == ["stalled", "stalled"]
    assert np.isnan(batch.exit_velocity_m_s).all()
    assert batch.final_displacement_m[1] == 0.0  # never broke away
    assert 0.0 < batch.final_displacement_m[0] < 0.8  # stopped in the tube


def test_direct_and_validated_keys_agree(minirobot):
    """A key written straight into the parameters equals the same key through validation."""
    direct = simulate_batch(minirobot, {"valve.area": [1.2e-4]})
    data = minirobot.to_dict()
    data["valve"]["area"] = 1.2e-4
    validated = simulate_batch(pneulaunch.load_config(data))
    assert direct.exit_velocity_m_s[0] == validated.exit_velocity_m_s[0]
    assert "valve.area" in DIRECT_KEYS


def test_invalid_designs_are_reported_not_raised(minirobot):
    batch = simulate_batch(minirobot, {"robot.diameter": [0.1, 0.2]})
    assert list(batch.outcome) == ["exited", "invalid"]
    assert "robot.diameter" in batch.errors[1]


def test_bad_keys_raise_and_bad_values_mark_their_rows(minirobot):
    with pytest.raises(pneulaunch.ConfigError, match="not a config key"):
        simulate_batch(minirobot, {"valve.colour": [1.0]})
    batch = simulate_batch(minirobot, {"valve.area": [-1.0, 1e-4]})
    assert list(batch.outcome) == ["invalid", "exited"]
    assert batch.errors[0].startswith("valve.area: must be > 0")
    # the case: one cylinder pressure below the ambient one (0.244 MPa at 14.2 m)
    batch = simulate_batch(minirobot, {"cylinder.pressure": [2e6, 0.2e6, 2.5e6]})
    assert list(batch.outcome) == ["exited", "invalid", "exited"]
    assert "cylinder.pressure: must exceed the ambient pressure" in batch.errors[1]
    assert np.isnan(batch.exit_velocity_m_s[1]) and batch.exit_velocity_m_s[0] > 0
    with pytest.raises(pneulaunch.ConfigError, match="same length"):
        parameter_rows(minirobot, {"valve.area": [1e-4], "cylinder.volume": [0.02, 0.03]})


def test_dataframe(minirobot):
    frame = simulate_batch(minirobot, {"valve.area": [8e-5, 1e-4]}).to_dataframe()
    assert list(frame.columns[:2]) == ["valve.area", "outcome"]
    assert len(frame) == 2


def test_uncompiled_kernel_equals_compiled(minirobot):
    """The kernel is plain Python over the model: run it uncompiled as a check of the twins."""
    from pneulaunch.parameters import parameters_from_config
    from pneulaunch.solvers import _kernel

    p = parameters_from_config(minirobot)
    out = np.empty(_kernel.N_COLUMNS)
    _kernel.integrate(p, 1e-7, 1e-7, 2.0, out)
    compiled = simulate_batch(minirobot)
    used = _kernel.EVENT_LOG + 3 * int(out[_kernel.N_EVENTS])
    assert np.array_equal(out[:used], compiled.raw[0, :used])  # record, evaluations, event log


@pytest.mark.parametrize(("law", "n"), [("linear", 300), ("cosine", 100), ("instant", 100)])
def test_both_solvers_find_the_same_events_in_the_same_order(law, n):
    """Event sequences, not only exit figures: names in order and their times, design by design
    (stick-slip designs with several stops and starts among them)."""
    from pneulaunch.config import apply_overrides, parse_config
    from pneulaunch.solvers.reference import simulate

    designs = random_designs(n, seed=12345)
    base = pneulaunch.load_config(preset="minirobot", overrides=[f"valve.opening_law='{law}'"])
    batch = simulate_batch(base, designs)
    data = base.to_dict()
    data["solver"]["output_interval"] = base.solver.max_time
    compared, restarts = 0, 0
    for i in range(n):
        overrides = [f"{key}={float(values[i])!r}" for key, values in designs.items()]
        reference = simulate(parse_config(apply_overrides(data, overrides))).events
        fast = batch.events(i)
        assert [e.name for e in fast] == [e.name for e in reference], i
        for a, b in zip(fast, reference, strict=True):
            assert a.time == pytest.approx(b.time, abs=1e-4, rel=1e-3), (i, a.name)
            assert a.description == b.description or a.name == "stop", (i, a.name)
        compared += 1
        restarts += sum(e.name == "start" for e in reference) > 1
    assert compared == n
    if law == "linear":
        assert restarts > 0  # the sample holds robots that stop and start again


def test_peaks_agree_with_the_reference_dense_output(minirobot):
    """The reference reads peaks from its dense output; the kernel by parabolas through its
    steps (the same running rule, pneulaunch.summary.track_peak)."""
    batch = simulate_batch(minirobot)
    reference = pneulaunch.simulate(minirobot).summary
    # a 2 us sampling of the reference's histories: 139.78876 m/s^2 and 0.4804220 MPa
    assert reference["peak_acceleration_m_s2"] == pytest.approx(139.78876, rel=1e-7)
    assert reference["peak_tube_pressure_pa"] == pytest.approx(480422.03, rel=1e-7)
    assert batch.peak_acceleration_m_s2[0] == pytest.approx(reference["peak_acceleration_m_s2"], rel=3e-4)
    assert batch.peak_tube_pressure_pa[0] == pytest.approx(reference["peak_tube_pressure_pa"], rel=3e-4)


def test_every_summary_figure_of_a_batch_is_the_single_runs(minirobot):
    """One summarize: the batch's energies and efficiencies equal the reference run's (to the
    solvers' agreement)."""
    batch = simulate_batch(minirobot)
    reference = pneulaunch.simulate(minirobot).summary
    for key in (
        "muzzle_energy_j",
        "stored_energy_j",
        "efficiency_of_stored_energy",
        "efficiency_of_valve_enthalpy",
    ):
        assert batch.figures[key][0] == pytest.approx(reference[key], rel=1e-4), key
    assert "efficiency_of_stored_energy" in batch.to_dataframe().columns
