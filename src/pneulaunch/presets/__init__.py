"""Named parameter sets shipped with pneulaunch, one commented TOML file per design.

Each file states every value the source does not give, with its reason. Users may keep their
own presets as TOML files anywhere and pass them as a config path.
"""

from __future__ import annotations

import tomllib
from importlib import resources
from typing import Any

from pneulaunch.errors import ConfigError

DEFAULT_PRESET = "minirobot"


def list_presets() -> dict[str, str]:
    """Names of the shipped presets with their one-line descriptions."""
    found = {}
    for entry in sorted(resources.files(__name__).iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".toml"):
            data = tomllib.loads(entry.read_text(encoding="utf-8"))
            found[entry.name.removesuffix(".toml")] = data.get("description", "")
    return found


def preset_text(name: str) -> str:
    """The TOML text, comments included, of the preset called ``name``."""
    entry = resources.files(__name__) / f"{name}.toml"
    if not entry.is_file():
        raise ConfigError(f"unknown preset {name!r} (available: {', '.join(list_presets())})")
    return entry.read_text(encoding="utf-8")


def preset_data(name: str) -> dict[str, Any]:
    """The preset called ``name`` as a config mapping."""
    return tomllib.loads(preset_text(name))


def template_text() -> str:
    """The commented template config that ``pneulaunch init`` writes (the minirobot design)."""
    return (resources.files("pneulaunch") / "templates" / "launcher.toml").read_text(encoding="utf-8")
