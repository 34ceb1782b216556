"""The errors a user can meet, kept apart so that every layer can raise them without importing
the layers that define the inputs (presets, config, parameters)."""

from __future__ import annotations


class ConfigError(ValueError):
    """Invalid launch configuration; the message is one line: ``key: what is allowed``."""


__all__ = ["ConfigError"]
