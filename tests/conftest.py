"""Shared fixtures: configs built from the shipped presets."""

from __future__ import annotations

import copy
from typing import Any

import pytest

from pneulaunch.presets import preset_data


@pytest.fixture
def minirobot_data() -> dict[str, Any]:
    """The minirobot preset as a mutable mapping."""
    return copy.deepcopy(preset_data("minirobot"))


@pytest.fixture(scope="session")
def short_cfd() -> list[str]:
    """The --set options of the short coupled CFD case: the sealed robot (a tail seal ring), an
    instant valve and a 1 L chamber, so that the pressure builds up and the robot breaks away
    and moves within the few ms a CI run can afford."""
    return [
        "--set",
        "robot.tail_seal=true",
        "--set",
        "valve.opening_law=instant",
        "--set",
        "tube.dead_volume=1 L",
    ]
