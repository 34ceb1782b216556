"""Reading a launch case back: the robot's motion, the chamber pressure, exit time and speed.

Sources, all plain OpenFOAM output: the solver log (``Time =`` lines, and with coupled 6-DOF
motion the ``Centre of mass`` and ``Linear velocity`` reports of every step), the
``chamberPressure`` probe (gas pressure in the breech chamber behind the robot) and, for a
prescribed motion, the displacement table the body follows.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pneulaunch.cfd.run import SOLVER

VECTOR = r"\(([-0-9.eE+]+) [-0-9.eE+]+ [-0-9.eE+]+\)"
CENTRE = re.compile(r"^\s*Centre of mass: " + VECTOR)
VELOCITY = re.compile(r"^\s*Linear velocity: " + VECTOR)
TIME = re.compile(r"^Time = ([0-9.eE+-]+)\s*$")


@dataclass
class CFDLaunch:
    """The robot's motion in a CFD run (SI), on the solver's time steps."""

    time: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    chamber_time: np.ndarray
    chamber_pressure: np.ndarray
    tube_length: float
    motion: str

    @property
    def acceleration(self) -> np.ndarray:
        return np.gradient(self.velocity, self.time) if len(self.time) > 2 else np.zeros_like(self.time)

    @property
    def exited(self) -> bool:
        return bool(len(self.displacement) and self.displacement[-1] >= self.tube_length)

    def summary(self) -> dict[str, Any]:
        """The JSON of ``cfd post --json``."""
        out: dict[str, Any] = {
            "motion": self.motion,
            "simulated_time_s": float(self.time[-1]) if len(self.time) else 0.0,
            "displacement_m": float(self.displacement[-1]) if len(self.time) else 0.0,
            "velocity_m_s": float(self.velocity[-1]) if len(self.time) else 0.0,
            "exited": self.exited,
            "exit_time_s": None,
            "exit_velocity_m_s": None,
            "peak_chamber_pressure_pa": float(np.max(self.chamber_pressure))
            if len(self.chamber_pressure)
            else None,
        }
        if self.exited:
            k = int(np.argmax(self.displacement >= self.tube_length))
            t0, t1 = self.time[k - 1], self.time[k]
            x0, x1 = self.displacement[k - 1], self.displacement[k]
            t_exit = t0 + (self.tube_length - x0) / (x1 - x0) * (t1 - t0) if x1 > x0 else t1
            out["exit_time_s"] = float(t_exit)
            out["exit_velocity_m_s"] = float(np.interp(t_exit, self.time, self.velocity))
        return out


def read_launch(case: str | Path) -> CFDLaunch:
    """The robot's motion and the chamber pressure of a (possibly running) case."""
    from foamlib import FoamFile

    case = Path(case)
    log = case / f"log.{SOLVER}"
    times, centres, velocities = [], [], []
    current = None
    if log.exists():
        for line in log.read_text(encoding="utf-8", errors="replace").splitlines():
            if m := TIME.match(line):
                current = float(m.group(1))
            elif (m := CENTRE.match(line)) and current is not None:
                centres.append((current, float(m.group(1))))
            elif (m := VELOCITY.match(line)) and current is not None:
                velocities.append((current, float(m.group(1))))
                times.append(current)
    info = _info(case)  # the launcher's lengths, written by write_case
    body = FoamFile(case / "0" / "pointDisplacement")["boundaryField"]["body"]
    if body["type"] == "sixDoFRigidBodyDisplacement" and centres:
        t = np.array([c[0] for c in centres])
        x = np.array([c[1] for c in centres]) - info["centre_of_mass"]
        v = np.array([u[1] for u in velocities[: len(t)]])
        motion = "coupled"
    else:
        step_times = _step_times(log)
        table = body["uniformValue"]
        rows = table[1] if isinstance(table, tuple | list) and table[0] == "table" else table
        tt = np.array([r[0] for r in rows])
        xx = np.array([r[1][0] for r in rows])
        t = np.array(step_times)
        x = np.interp(t, tt, xx)
        v = np.gradient(x, t) if len(t) > 2 else np.zeros_like(t)
        motion = "prescribed"
    chamber_t, chamber_p = _probe(case)
    return CFDLaunch(t, x, v, chamber_t, chamber_p, info["tube_length"], motion)


def _step_times(log: Path) -> list[float]:
    if not log.exists():
        return []
    return [
        float(m.group(1)) for line in log.read_text(errors="replace").splitlines() if (m := TIME.match(line))
    ]


def _probe(case: Path) -> tuple[np.ndarray, np.ndarray]:
    rows = []
    for path in sorted((case / "postProcessing" / "chamberPressure").glob("*/p")):
        for line in path.read_text().splitlines():
            if line.startswith("#") or not line.strip():
                continue
            parts = line.split()
            rows.append((float(parts[0]), float(parts[1])))
    rows.sort()
    data = np.array(rows) if rows else np.empty((0, 2))
    return data[:, 0], data[:, 1]


def _info(case: Path) -> dict[str, float]:
    import json

    return json.loads((case / "pneulaunch.json").read_text())
