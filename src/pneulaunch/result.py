"""The result of one launch: histories by name with units, summary, events, balances."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator, MutableMapping
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pneulaunch.config import LaunchConfig
from pneulaunch.events import Event
from pneulaunch.model import DERIVED_UNITS
from pneulaunch.parts import STATE_UNITS
from pneulaunch.summary import OUTCOME_NAMES, SUMMARY_FIELDS, json_safe

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

# Units of every history by name: the states' from their parts (pneulaunch.parts), the derived
# quantities' from the model (pneulaunch.model.DERIVED_UNITS), and the CFD's own.
HISTORY_UNITS: dict[str, str] = {
    "time": "s",
    **STATE_UNITS,
    **DERIVED_UNITS,
    "flow_force": "N",  # CFD: axial pressure and viscous force of the flow on the robot
    "seal_force": "N",  # CFD: the tail seal ring's share of flow_force (gas behind less gap water ahead)
}


class LazyHistories(MutableMapping[str, np.ndarray]):
    """Histories by name, computed by ``make`` on first use and kept: a launch run for its
    summary (``simulate --json``, a study) never pays for sampling its histories."""

    def __init__(self, make: Callable[[], dict[str, np.ndarray]]) -> None:
        self._make: Callable[[], dict[str, np.ndarray]] | None = make
        self._data: dict[str, np.ndarray] = {}

    def _ready(self) -> dict[str, np.ndarray]:
        if self._make is not None:
            self._data, self._make = dict(self._make()), None
        return self._data

    @property
    def computed(self) -> bool:
        """Whether the histories have been computed yet."""
        return self._make is None

    def __getitem__(self, name: str) -> np.ndarray:
        return self._ready()[name]

    def __setitem__(self, name: str, values: np.ndarray) -> None:
        self._ready()[name] = values

    def __delitem__(self, name: str) -> None:
        del self._ready()[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._ready())

    def __len__(self) -> int:
        return len(self._ready())

    def __repr__(self) -> str:
        return f"LazyHistories({'computed' if self.computed else 'not computed yet'})"


# How a launch ended (pneulaunch.summary.OUTCOME_NAMES says what each means). A ``str``:
# compares and serialises as its value; ``Outcome.EXITED == "exited"``.
Outcome = StrEnum("Outcome", {name.upper(): name for name in OUTCOME_NAMES})  # type: ignore[misc]


@dataclass
class Result:
    """One simulated launch.

    Attributes
    ----------
    outcome
        ``"exited"`` (the tail passed the muzzle), ``"stalled"`` (still in the tube at
        ``solver.max_time``, or stopped for good) or ``"failed"`` (the integrator gave up).
    reason
        Why the run ended, in words.
    histories
        Time series by name, SI units as in :attr:`units` (``result["tube_pressure"]``).
    summary
        Scalar figures of merit (see :data:`SUMMARY_FIELDS`), JSON-ready.
    events
        Start of motion, valve fully open, exit, ... in time order.
    balances
        Mass and energy budgets at the end of the run [kg, J] and their relative errors.
    warnings
        Where the run leaves the model's validity (a real gas, a fast projectile), one line each.
    """

    config: LaunchConfig
    outcome: Outcome
    reason: str
    histories: MutableMapping[str, np.ndarray]  # a dict, or LazyHistories computed on first use
    summary: dict[str, Any]
    events: list[Event]
    balances: dict[str, float]
    solver: dict[str, Any] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)

    @property
    def units(self) -> dict[str, str]:
        """Unit of each history."""
        return {name: HISTORY_UNITS[name] for name in self.histories}

    @property
    def exited(self) -> bool:
        """Whether the robot left the tube."""
        return self.outcome is Outcome.EXITED

    def __getitem__(self, name: str) -> np.ndarray:
        return self.histories[name]

    def to_dict(self) -> dict[str, Any]:
        """Summary, events, balances and solver statistics as one JSON-ready mapping (a figure
        that is NaN, as after a numerical failure, is None)."""
        return json_safe(
            {
                **self.summary,
                "events": [e.to_dict() for e in self.events],
                "balances": self.balances,
                "solver": self.solver,
                "warnings": self.warnings,
            }
        )

    def to_dataframe(self, units_in_header: bool = False) -> pd.DataFrame:
        """The histories as a pandas DataFrame, one column per quantity, SI units.

        With ``units_in_header`` the columns are named like ``"tube_pressure [Pa]"``;
        otherwise by name, with the units in ``df.attrs["units"]``.
        """
        import pandas as pd

        names = {n: (f"{n} [{HISTORY_UNITS[n]}]" if units_in_header else n) for n in self.histories}
        frame = pd.DataFrame({names[n]: values for n, values in self.histories.items()})
        frame.attrs["units"] = self.units
        return frame

    def save(self, directory: str | Path, units: str = "si") -> dict[str, Path]:
        """Write histories (CSV), summary (JSON), resolved config (TOML) and plots (PNG).

        The files are SI; ``units`` (``si`` or ``imperial``) is the units of the plot. Returns
        the written paths by kind.
        """
        from pneulaunch.output import write_text, write_with, writing
        from pneulaunch.plotting import save_figure

        with writing(directory) as out:
            paths = {
                "histories": out / "histories.csv",
                "summary": out / "summary.json",
                "config": out / "config.toml",
                "plot": out / "launch.png",
            }
            frame = self.to_dataframe(units_in_header=True)
            write_with(paths["histories"], lambda t: frame.to_csv(t, index=False, float_format="%.10g"))
            write_text(paths["summary"], json.dumps(self.to_dict(), indent=2, allow_nan=False) + "\n")
            write_text(paths["config"], self.config.to_toml())
            save_figure(self.plot(units), paths["plot"])
        return paths

    @classmethod
    def load(cls, directory: str | Path) -> Result:
        """A result written by :meth:`save` (histories, summary, config), for comparisons.

        Balances and solver statistics come back as saved; events with their times.
        """
        import pandas as pd

        from pneulaunch.config import load_config

        folder = Path(directory)
        data = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
        frame = pd.read_csv(folder / "histories.csv")
        histories = {str(c).split(" [")[0]: frame[c].to_numpy(dtype=float) for c in frame.columns}
        unknown = sorted(set(histories) - set(HISTORY_UNITS))
        if unknown:
            raise ValueError(f"{folder / 'histories.csv'}: unknown columns {', '.join(unknown)}")
        events = [Event(e["name"], e["time_s"], e["description"]) for e in data.pop("events", [])]
        balances = data.pop("balances", {})
        solver = data.pop("solver", {})
        warnings = data.pop("warnings", [])
        outcome = Outcome(data["outcome"])
        config = load_config(folder / "config.toml")
        return cls(
            config, outcome, data.get("reason", ""), histories, data, events, balances, solver, warnings
        )

    def plot(self, units: str = "si") -> Figure:
        """The paper's Figure 8 and more: pressures, tube temperature, velocity, displacement and
        acceleration against time, in ``units`` (``si`` or ``imperial``)."""
        from pneulaunch.plotting import plot_launch
        from pneulaunch.units import shown_unit

        title = f"{self.config.name}: {self.outcome}"
        if self.exited:
            unit, factor, _ = shown_unit("m/s", units)
            velocity = self.summary["exit_velocity_m_s"] * factor
            title += f" at {self.summary['exit_time_s']:.3f} s, {velocity:.2f} {unit}"
        return plot_launch(
            self.histories,
            self.events,
            title=title,
            ambient_pressure=self.summary.get("ambient_pressure_pa"),
            tube_length=self.config.tube.length,
            units=units,
        )


__all__ = ["HISTORY_UNITS", "SUMMARY_FIELDS", "Event", "LazyHistories", "Outcome", "Result"]
