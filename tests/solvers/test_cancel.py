"""A launch its caller cancels (``simulate(config, cancelled=...)``, issue 26): it stops with
``pneulaunch.CancelledError`` on each integrator path (scipy's LSODA, the real gas, the compiled
RK45 of the gas-dynamic column), and a check that never answers True changes nothing."""

from __future__ import annotations

import pytest
from test_reference_methods import dart

import pneulaunch
from pneulaunch.config import load_config


class After:
    """A cancel check that answers True from its ``n``-th question on, counting them."""

    def __init__(self, n: int) -> None:
        self.n, self.asked = n, 0

    def __call__(self) -> bool:
        self.asked += 1
        return self.asked >= self.n


CASES = {
    "LSODA, ideal air": lambda: load_config(preset="minirobot"),
    "LSODA, real CO2": lambda: load_config(
        preset="minirobot",
        overrides=["cylinder.gas=carbon_dioxide", "cylinder.gas_model=real", "cylinder.pressure=5 MPa"],
    ),
    "compiled RK45, gas-dynamic column": lambda: dart("cylinder.pressure=100 psig"),
}


@pytest.mark.parametrize("case", CASES)
def test_a_cancelled_launch_stops_where_it_was_asked(case):
    config = CASES[case]()
    whole = After(10**12)
    result = pneulaunch.simulate(config, cancelled=whole)
    assert result.outcome == "exited"
    assert whole.asked > 5  # asked as the launch went (the compiled RK45 between blocks of 1,024 steps)
    check = After(whole.asked // 2)
    with pytest.raises(pneulaunch.CancelledError, match="cancelled at t = "):
        pneulaunch.simulate(config, cancelled=check)
    assert check.asked == whole.asked // 2  # it stopped at the first True


def test_a_check_that_never_cancels_changes_nothing():
    config = load_config(preset="minirobot")
    plain = pneulaunch.simulate(config)
    asked = pneulaunch.simulate(config, cancelled=lambda: False)
    assert asked.summary == plain.summary
    assert [(e.name, e.time) for e in asked.events] == [(e.name, e.time) for e in plain.events]


def test_cancelled_before_the_first_segment():
    with pytest.raises(pneulaunch.CancelledError, match="at t = 0 s"):
        pneulaunch.simulate(load_config(preset="minirobot"), cancelled=lambda: True)
