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
