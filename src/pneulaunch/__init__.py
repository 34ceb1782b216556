"""pneulaunch: interior ballistics and design of pneumatic launchers.

>>> import pneulaunch
>>> result = pneulaunch.simulate(pneulaunch.load_config(preset="minirobot"))
>>> result.summary["exit_velocity_m_s"]  # doctest: +SKIP

Heavy modules (scipy, matplotlib, pandas, pint) are imported only when used, and so are the
names of this facade (pydantic comes with :mod:`pneulaunch.config`): ``import pneulaunch``, as
the command line does first, loads no third-party library (``tests/test_cli_imports.py``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

if TYPE_CHECKING:
    from collections.abc import Callable

    from pneulaunch.config import ConfigError, LaunchConfig, load_config
    from pneulaunch.presets import list_presets
    from pneulaunch.result import Result

# The facade's names, imported on first use (PEP 562) from the module that defines them.
_LAZY = {
    "CancelledError": "pneulaunch.errors",
    "ConfigError": "pneulaunch.config",
    "LaunchConfig": "pneulaunch.config",
    "load_config": "pneulaunch.config",
    "list_presets": "pneulaunch.presets",
    "Result": "pneulaunch.result",
    "simulate_batch": "pneulaunch.designs",  # the compiled batch solver
}


def simulate(config: LaunchConfig | Any, cancelled: Callable[[], bool] | None = None) -> Result:
    """Simulate one launch with the reference integrator.

    ``config``: a :class:`LaunchConfig`, or anything :func:`load_config` accepts (a path or
    a mapping). Returns a :class:`~pneulaunch.result.Result`. ``cancelled``, where given, is
    asked as the launch goes; once it answers True the launch stops with :class:`CancelledError`
    (``threading.Event().is_set`` serves: an application's superseded run).
    """
    from pneulaunch.config import LaunchConfig, load_config
    from pneulaunch.simulation import simulate as reference_simulate

    if not isinstance(config, LaunchConfig):
        config = load_config(config)
    return reference_simulate(config, cancelled)


def __getattr__(name: str) -> Any:
    """A facade name (``load_config``, ``Result``, ...), imported on first use and kept."""
    if name not in _LAZY:
        raise AttributeError(f"module 'pneulaunch' has no attribute {name!r}")
    from importlib import import_module

    value = getattr(import_module(_LAZY[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The module's names with the facade's lazy ones, for completion."""
    return sorted({*globals(), *_LAZY})


__all__ = [
    "CancelledError",
    "ConfigError",
    "LaunchConfig",
    "Result",
    "__version__",
    "list_presets",
    "load_config",
    "simulate",
    "simulate_batch",
]
