"""Hooks through which a front end (the command line) is told of slow work it should announce.

The library stays silent: each hook is an empty list until a front end installs a callable.
This module imports nothing heavy, so that installing a hook costs ``--help`` nothing.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from typing import Any

# Called with a :class:`pneulaunch.parts.PartSet` before its batch kernel is compiled rather
# than loaded from the disk cache; returns a context manager held over the compile
# (:func:`pneulaunch.solvers.compiled.first_call`).
COMPILE_NOTICE: list[Callable[[Any], contextlib.AbstractContextManager[Any]]] = []
