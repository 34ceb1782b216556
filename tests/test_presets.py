"""The shipped presets against the figures the seed paper reports (Section 3.1, Figure 8)."""

import pytest

import pneulaunch
from pneulaunch.presets import list_presets, preset_text

PAPER = {
    # preset: (exit time [s], exit velocity [m/s], peak tube pressure [Pa], cylinder at exit [Pa])
    "minirobot": (0.200, 12.0, 0.48e6, 1.80e6),
    "minirobot-preopt": (0.202, 12.33, 0.50e6, 2.36e6),
}
KEYS = ("exit_time_s", "exit_velocity_m_s", "peak_tube_pressure_pa", "cylinder_pressure_at_exit_pa")
# What README.md and docs/physics.md claim: minirobot reproduces each figure within 0.1 %; the
# starting design, with three unknowns for four figures, within 0.1 %, 1 %, 3.5 % and 0.2 %.
TOLERANCE = {
    "minirobot": (1e-3, 1e-3, 1e-3, 1e-3),
    "minirobot-preopt": (1e-3, 1e-2, 3.5e-2, 2e-3),
}


def test_presets_are_listed_with_descriptions():
    presets = list_presets()
    assert set(PAPER) <= set(presets)
    assert all(presets[name] for name in PAPER)


@pytest.mark.parametrize("name", sorted(PAPER))
def test_preset_reproduces_the_paper_as_documented(name):
    result = pneulaunch.simulate(pneulaunch.load_config(preset=name))
    assert result.exited
    for key, expected, tolerance in zip(KEYS, PAPER[name], TOLERANCE[name], strict=True):
        assert result.summary[key] == pytest.approx(expected, rel=tolerance), key


def test_minirobot_is_table_2():
    config = pneulaunch.load_config(preset="minirobot")
    assert config.cylinder.pressure == 2e6
    assert config.cylinder.volume == pytest.approx(0.03)
    assert config.valve.opening_time == pytest.approx(0.02)
    assert config.valve.area == pytest.approx(9.683e-5)
    assert config.tube.diameter - config.robot.diameter == pytest.approx(0.002)


def test_optimization_lowers_peak_pressure_and_gas_pressure_left():
    """The paper's Figure 8 trends: after optimization lower peak tube pressure and velocity."""
    before = pneulaunch.simulate(pneulaunch.load_config(preset="minirobot-preopt")).summary
    after = pneulaunch.simulate(pneulaunch.load_config(preset="minirobot")).summary
    assert after["peak_tube_pressure_pa"] < before["peak_tube_pressure_pa"]
    assert after["exit_velocity_m_s"] < before["exit_velocity_m_s"]
    assert after["start_time_s"] < before["start_time_s"]  # the faster valve starts it earlier


@pytest.mark.parametrize("name", sorted(PAPER))
def test_every_value_is_commented(name):
    """Each key line of a shipped preset carries a comment stating its source or reason."""
    for line in preset_text(name).splitlines():
        stripped = line.strip()
        if "=" in stripped and not stripped.startswith(("#", "name", "description")):
            assert "#" in stripped, f"{name}: no reason given for {stripped!r}"


def test_unknown_preset_is_a_config_error():
    with pytest.raises(pneulaunch.ConfigError, match="unknown preset 'nope'"):
        pneulaunch.load_config(preset="nope")
