"""The compiled batch path against the reference integrator (issue 3: 1,000 random designs)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import compare_with_reference, design_config, random_designs

import pneulaunch
from pneulaunch.designs import DIRECT_KEYS, DesignSpace, parameter_rows, simulate_batch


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


@pytest.mark.parametrize(
    ("overrides", "key", "values"),
    [
        # the refined resistance's slug shelter moves with the tube length
        (["robot.resistance_model=refined"], "tube.length", [0.8, 1.6]),
        # a heat model's bottle wall moves with the volume
        (["heat_transfer.model=convective"], "cylinder.volume", [0.03, 0.005]),
        # the real gas's charge: a pressure on its table, a fill mass's pressure found per design
        (["cylinder.gas_model=real"], "cylinder.pressure", [1.5e6, 3e6]),
        (
            ["cylinder.gas=carbon_dioxide", "cylinder.gas_model=real", "cylinder.fill_mass=0.4 kg"],
            "cylinder.volume",
            [0.01, 0.02],
        ),
    ],
)
def test_a_key_with_dependents_gives_the_single_runs_figures(overrides, key, values):
    """A direct key moves its own parameter only where nothing else of the config depends on it:
    varied in a batch, each design's exit velocity is its own config's (tube.length with the
    refined resistance was 19 % off, its shelter left at the base's tube)."""
    base = pneulaunch.load_config(preset="minirobot", overrides=overrides)
    batch = simulate_batch(base, {key: values})
    for value, velocity in zip(values, batch.exit_velocity_m_s, strict=True):
        single = pneulaunch.simulate(
            pneulaunch.load_config(preset="minirobot", overrides=[*overrides, f"{key}={value}"])
        )
        assert velocity == pytest.approx(single.summary["exit_velocity_m_s"], rel=1e-4), (key, value)


def test_a_real_charge_is_checked_design_by_design(minirobot):
    """The real gas's allowed charges are not an interval: the saturation pressure inside a
    range is refused with the config's message, its neighbours run."""
    base = pneulaunch.load_config(
        preset="minirobot",
        overrides=["cylinder.gas=carbon_dioxide", "cylinder.gas_model=real", "cylinder.pressure=3 MPa"],
    )
    from pneulaunch.gastables import table
    from pneulaunch.physics import realgas

    g = table("carbon_dioxide")
    p_sat = realgas.saturation(base.cylinder.temperature, g.grid, g.sat)[0]
    batch = simulate_batch(base, {"cylinder.pressure": [3e6, p_sat, 4e6]})
    assert list(batch.outcome[[0, 2]]) == ["exited", "exited"]
    assert batch.outcome[1] == "invalid"
    assert "is the saturation pressure of carbon_dioxide" in batch.errors[1]
    assert DesignSpace(base, ["cylinder.pressure"]).keys[0].direct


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
    """The kernel is plain Python over the model: run it uncompiled (every switch on, every state
    integrated) as a check of the twins compiled for the minirobot's parts (14 states looped)."""
    from pneulaunch import parts
    from pneulaunch.parameters import parameters_from_config
    from pneulaunch.solvers import _kernel

    p = parameters_from_config(minirobot)
    out = np.empty(_kernel.N_COLUMNS)
    _kernel.integrate(p, parts.part_mask(p), 1e-7, 1e-7, 2.0, out)
    compiled = simulate_batch(minirobot)
    used = _kernel.EVENT_LOG + 3 * int(out[_kernel.N_EVENTS])
    assert np.array_equal(out[:used], compiled.raw[0, :used])  # record, evaluations, event log


@pytest.mark.parametrize(("law", "n"), [("linear", 300), ("cosine", 100), ("instant", 100)])
def test_both_solvers_find_the_same_events_in_the_same_order(law, n):
    """Event sequences, not only exit figures: names in order and their times, design by design
    (stick-slip designs with several stops and starts among them)."""
    from pneulaunch.simulation import simulate

    designs = random_designs(n, seed=12345)
    base = pneulaunch.load_config(preset="minirobot", overrides=[f"valve.opening_law='{law}'"])
    batch = simulate_batch(base, designs)
    data = base.to_dict()
    data["solver"]["output_interval"] = base.solver.max_time
    compared, restarts = 0, 0
    for i in range(n):
        reference = simulate(design_config(data, designs, i)).events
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


def test_scripts_import_the_batch_solver_where_they_did():
    from pneulaunch import designs
    from pneulaunch.solvers.batch import BatchResult, simulate_batch, warm_up

    assert simulate_batch is designs.simulate_batch is pneulaunch.simulate_batch
    assert warm_up is designs.warm_up
    assert isinstance(designs.simulate_batch(pneulaunch.load_config()), BatchResult)


def test_a_design_space_resolves_its_keys_once(minirobot):
    """Direct keys become columns, the others paths into the config; the numbers are those of
    simulate_batch, batch after batch."""
    space = DesignSpace(minirobot, ["valve.area", "robot.mass"])
    assert [key.direct for key in space.keys] == [True, False]
    assert space.keys[1].path == ("robot", "mass")
    for seed in (1, 2):
        designs = random_designs(6, seed, {"valve.area": (5e-5, 2e-4), "robot.mass": (2.0, 8.0)})
        reused, fresh = space.simulate(designs), simulate_batch(minirobot, designs)
        assert list(reused.outcome) == list(fresh.outcome)
        for key, values in fresh.figures.items():
            assert np.array_equal(reused.figures[key], values, equal_nan=True), key
    with pytest.raises(pneulaunch.ConfigError, match="not those of the design space"):
        space.simulate({"valve.area": [1e-4]})


def test_a_batch_computes_the_figures_asked_for_only(minirobot, monkeypatch):
    from pneulaunch import summary

    designs = random_designs(30, seed=3)
    full = simulate_batch(minirobot, designs)

    def no_coast(*args):
        raise AssertionError("the coast's closed forms were computed")

    monkeypatch.setattr(summary, "coast_figures", no_coast)
    few = simulate_batch(minirobot, designs, figures=["final_displacement_m", "exit_velocity_m_s"])
    assert list(few.figures) == ["final_displacement_m", "exit_velocity_m_s"]
    for key in few.figures:
        assert np.array_equal(few.figures[key], full.figures[key], equal_nan=True), key
    assert np.array_equal(few.exit_velocity_m_s, full.exit_velocity_m_s, equal_nan=True)
    assert list(few.outcome) == list(full.outcome)
    assert few.peak_acceleration_m_s2 is None and few.gas_limit is None
    assert few.events(0) == full.events(0)
    assert "exit_velocity_m_s" in few.to_dataframe().columns
    with pytest.raises(ValueError, match="not summary figures"):
        simulate_batch(minirobot, figures=["colour"])


def test_small_batches_run_one_design_after_another_and_leave_the_threads_alone(minirobot, monkeypatch):
    """Below SERIAL_BELOW designs the kernel's serial entry runs (compiled apart, so that an
    optimizer's first compile skips the parallel loop), at or above it the parallel one; the
    thread setting is never touched and the numbers are the same."""
    import numba

    from pneulaunch.solvers import batch

    real, seen = batch._kernel, []

    class Spy:
        def __init__(self, part_set):
            self.kernel = real(part_set)

        def __getattr__(self, name):
            seen.append(name)
            return getattr(self.kernel, name)

    monkeypatch.setattr(batch, "_kernel", Spy)
    monkeypatch.setattr(batch, "SERIAL_BELOW", 200)
    before = numba.get_num_threads()
    small = simulate_batch(minirobot, {"valve.area": np.full(3, 1e-4)})
    large = simulate_batch(minirobot, {"valve.area": np.full(batch.SERIAL_BELOW, 1e-4)})
    assert seen == ["integrate_rows_serial", "integrate_rows"]
    assert numba.get_num_threads() == before
    for key, values in small.figures.items():  # the entries change no number
        assert np.array_equal(values[0], large.figures[key][-1], equal_nan=True), key
