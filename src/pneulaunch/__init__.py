"""pneulaunch: interior ballistics and design of pneumatic launchers.

>>> import pneulaunch
>>> result = pneulaunch.simulate(pneulaunch.load_config(preset="minirobot"))
>>> result.summary["exit_velocity_m_s"]  # doctest: +SKIP

Heavy modules (scipy, matplotlib, pandas, pint) are imported only when used.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

if TYPE_CHECKING:
    from pneulaunch.config import LaunchConfig
    from pneulaunch.result import Result

from pneulaunch.config import ConfigError, LaunchConfig, load_config
from pneulaunch.presets import list_presets


def simulate(config: LaunchConfig | Any) -> Result:
    """Simulate one launch with the reference integrator.

    ``config``: a :class:`LaunchConfig`, or anything :func:`load_config` accepts (a path or
    a mapping). Returns a :class:`~pneulaunch.result.Result`.
    """
    from pneulaunch.solvers.reference import simulate as reference_simulate

    if not isinstance(config, LaunchConfig):
        config = load_config(config)
    return reference_simulate(config)


def __getattr__(name: str) -> Any:
    if name == "Result":  # imported on first use, like the solvers
        from pneulaunch.result import Result

        return Result
    if name == "simulate_batch":  # the compiled batch solver (pneulaunch.designs)
        from pneulaunch.designs import simulate_batch

        return simulate_batch
    raise AttributeError(f"module 'pneulaunch' has no attribute {name!r}")


__all__ = [
    "ConfigError",
    "LaunchConfig",
    "Result",
    "__version__",
    "list_presets",
    "load_config",
    "simulate",
    "simulate_batch",
]
