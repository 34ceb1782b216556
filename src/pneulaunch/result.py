"""The result of one launch: histories by name with units, summary, events, balances."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pneulaunch.config import LaunchConfig
from pneulaunch.model import (
    E_DRAG,
    E_FRICTION,
    H_IN,
    KE_OUT,
    M_B,
    M_E,
    T_B,
    U_E,
    W_BACK,
    W_GAP,
    W_ROBOT,
    LaunchParameters,
    V,
    initial_state,
    kinetic_energy,
)

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

HISTORY_UNITS: dict[str, str] = {
    "time": "s",
    "cylinder_mass": "kg",
    "cylinder_temperature": "K",
    "tube_gas_mass": "kg",
    "tube_internal_energy": "J",
    "tube_gas_volume": "m^3",
    "displacement": "m",
    "velocity": "m/s",
    "enthalpy_through_valve": "J",
    "work_on_robot": "J",
    "work_on_gap_water": "J",
    "drag_loss": "J",
    "friction_loss": "J",
    "back_pressure_work": "J",
    "water_kinetic_energy_out": "J",
    "cylinder_pressure": "Pa",
    "tube_pressure": "Pa",
    "tube_temperature": "K",
    "valve_open_fraction": "-",
    "valve_area": "m^2",
    "valve_mass_flow": "kg/s",
    "valve_choked": "-",
    "gap_volume_flow": "m^3/s",
    "moving_mass": "kg",
    "pressure_force": "N",
    "drag_force": "N",
    "friction_force": "N",
    "acceleration": "m/s^2",
    "flow_force": "N",  # CFD: axial pressure and viscous force of the flow on the robot
}

# The summary's keys with their units and a label, in display order.
SUMMARY_FIELDS: dict[str, tuple[str, str]] = {
    "exit_time_s": ("exit time", "s"),
    "exit_velocity_m_s": ("exit velocity", "m/s"),
    "peak_acceleration_m_s2": ("peak acceleration", "m/s^2"),
    "peak_tube_pressure_pa": ("peak tube pressure (abs.)", "Pa"),
    "peak_tube_pressure_time_s": ("time of peak tube pressure", "s"),
    "cylinder_pressure_at_exit_pa": ("cylinder pressure at exit (abs.)", "Pa"),
    "final_cylinder_pressure_pa": ("cylinder pressure at end (abs.)", "Pa"),
    "start_time_s": ("robot starts moving", "s"),
    "final_time_s": ("simulated time", "s"),
    "final_displacement_m": ("displacement at end", "m"),
    "gas_used_kg": ("gas used", "kg"),
    "peak_tube_temperature_k": ("peak tube gas temperature", "K"),
    "robot_kinetic_energy_j": ("robot kinetic energy at end", "J"),
    "efficiency": ("robot kinetic energy / enthalpy through valve", "-"),
    "ambient_pressure_pa": ("ambient pressure at muzzle", "Pa"),
    "mass_balance_error": ("mass balance error (relative)", "-"),
    "energy_balance_error": ("energy balance error (relative)", "-"),
}


class Outcome(StrEnum):
    """How a launch ended. A ``str``: compares and serialises as its value."""

    EXITED = "exited"  # the robot's tail passed the muzzle
    STALLED = "stalled"  # still in the tube at solver.max_time, or stopped for good
    FAILED = "failed"  # the integrator gave up (a numerical failure, not a physical one)


@dataclass(frozen=True)
class Event:
    """Something that happened during a launch at ``time`` [s]."""

    name: str
    time: float
    description: str

    def to_dict(self) -> dict[str, Any]:
        """As a JSON-ready mapping."""
        return {"name": self.name, "time_s": self.time, "description": self.description}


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
    """

    config: LaunchConfig
    outcome: Outcome
    reason: str
    histories: dict[str, np.ndarray]
    summary: dict[str, Any]
    events: list[Event]
    balances: dict[str, float]
    solver: dict[str, Any] = field(default_factory=dict)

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
        """Summary, events, balances and solver statistics as one JSON-ready mapping."""
        return {
            **self.summary,
            "events": [e.to_dict() for e in self.events],
            "balances": self.balances,
            "solver": self.solver,
        }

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

    def save(self, directory: str | Path) -> dict[str, Path]:
        """Write histories (CSV), summary (JSON), resolved config (TOML) and plots (PNG).

        Returns the written paths by kind.
        """
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        paths = {
            "histories": out / "histories.csv",
            "summary": out / "summary.json",
            "config": out / "config.toml",
            "plot": out / "launch.png",
        }
        self.to_dataframe(units_in_header=True).to_csv(paths["histories"], index=False, float_format="%.10g")
        paths["summary"].write_text(json.dumps(self.to_dict(), indent=2) + "\n", encoding="utf-8")
        paths["config"].write_text(self.config.to_toml(), encoding="utf-8")
        from pneulaunch.plotting import save_figure

        save_figure(self.plot(), paths["plot"])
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
        outcome = Outcome(data["outcome"])
        config = load_config(folder / "config.toml")
        return cls(config, outcome, data.get("reason", ""), histories, data, events, balances, solver)

    def plot(self) -> Figure:
        """The paper's Figure 8 and more: pressures, velocity and displacement against time."""
        from pneulaunch.plotting import plot_launch

        return plot_launch(self)


def _finite_or_none(value: float) -> float | None:
    return float(value) if value is not None and math.isfinite(value) else None


def build_result(
    *,
    config: LaunchConfig,
    params: LaunchParameters,
    outcome: Outcome,
    reason: str,
    histories: dict[str, np.ndarray],
    events: list[Event],
    final_state: np.ndarray,
    solver_info: dict[str, Any],
) -> Result:
    """Assemble a :class:`Result`: summary figures and the mass and energy balances."""
    y0 = initial_state(params)
    y = final_state
    balances = energy_and_mass_balances(y0, y, params)
    time = histories["time"]
    tube_pressure = histories["tube_pressure"]
    peak = int(np.argmax(tube_pressure))
    exited = outcome is Outcome.EXITED
    start = next((e.time for e in events if e.name == "start"), None)
    cylinder_final = y[M_B] * params.R * y[T_B] / params.cylinder_volume
    robot_ke = 0.5 * params.robot_mass * y[V] ** 2
    summary: dict[str, Any] = {
        "outcome": outcome.value,
        "exited": exited,
        "reason": reason,
        "exit_time_s": float(time[-1]) if exited else None,
        "exit_velocity_m_s": float(y[V]) if exited else None,
        "peak_acceleration_m_s2": float(np.max(histories["acceleration"])),
        "peak_tube_pressure_pa": float(tube_pressure[peak]),
        "peak_tube_pressure_time_s": float(time[peak]),
        "cylinder_pressure_at_exit_pa": float(cylinder_final) if exited else None,
        "final_cylinder_pressure_pa": float(cylinder_final),
        "start_time_s": start,
        "final_time_s": float(time[-1]),
        "final_displacement_m": float(histories["displacement"][-1]),
        "gas_used_kg": float(y0[M_B] - y[M_B]),
        "peak_tube_temperature_k": float(np.max(histories["tube_temperature"])),
        "robot_kinetic_energy_j": float(robot_ke),
        "efficiency": _finite_or_none(robot_ke / y[H_IN]) if y[H_IN] > 0 else None,
        "ambient_pressure_pa": params.ambient_pressure,
        "mass_balance_error": balances["mass_balance_error"],
        "energy_balance_error": balances["energy_balance_error"],
    }
    return Result(
        config=config,
        outcome=outcome,
        reason=reason,
        histories=histories,
        summary=summary,
        events=events,
        balances=balances,
        solver=solver_info,
    )


def energy_and_mass_balances(y0: np.ndarray, y: np.ndarray, params: LaunchParameters) -> dict[str, float]:
    """Mass and energy budgets between the states y0 and y.

    Mass: m_B + m_E is conserved (no gas leaves the system); error relative to the total.
    Energy, three budgets checked separately and relative to the enthalpy carried through
    the valve H (the energy the launch moves):

    - cylinder: U_B0 - U_B = H (eqs. 1-3);
    - tube gas: U_E - U_E0 = H - W_robot - W_gap (eq. 11);
    - robot and water: W_robot = KE + KE_out + drag + friction + back-pressure work (eq. 18 x v).

    ``energy_balance_error`` is the largest of the three.
    """
    mass0 = y0[M_B] + y0[M_E]
    mass = y[M_B] + y[M_E]
    u_b0 = y0[M_B] * params.cv * y0[T_B]
    u_b = y[M_B] * params.cv * y[T_B]
    enthalpy = y[H_IN]
    kinetic = kinetic_energy(y, params)
    scale = max(abs(enthalpy), 1e-300)
    cylinder_residual = (u_b0 - u_b) - enthalpy
    tube_residual = (y[U_E] - y0[U_E]) - (enthalpy - y[W_ROBOT] - y[W_GAP])
    mechanical_residual = y[W_ROBOT] - (kinetic + y[KE_OUT] + y[E_DRAG] + y[E_FRICTION] + y[W_BACK])
    errors = [float(abs(r) / scale) for r in (cylinder_residual, tube_residual, mechanical_residual)]
    return {
        "initial_gas_mass_kg": float(mass0),
        "final_gas_mass_kg": float(mass),
        "mass_balance_error": float(abs(mass - mass0) / mass0),
        "enthalpy_through_valve_j": float(enthalpy),
        "cylinder_internal_energy_change_j": float(u_b - u_b0),
        "tube_internal_energy_change_j": float(y[U_E] - y0[U_E]),
        "work_on_robot_j": float(y[W_ROBOT]),
        "work_on_gap_water_j": float(y[W_GAP]),
        "kinetic_energy_j": float(kinetic),
        "water_kinetic_energy_out_j": float(y[KE_OUT]),
        "drag_loss_j": float(y[E_DRAG]),
        "friction_loss_j": float(y[E_FRICTION]),
        "back_pressure_work_j": float(y[W_BACK]),
        "cylinder_energy_error": errors[0],
        "tube_energy_error": errors[1],
        "mechanical_energy_error": errors[2],
        "energy_balance_error": max(errors) if enthalpy > 0 else 0.0,
    }
