"""What ``cfd setup`` tells ``cfd run`` and ``cfd post`` about a case: one typed, versioned record.

Written as ``pneulaunch.json`` in the case folder. A field added later gets a default and the
version goes up; a file of a newer version than this code knows is refused with a clear error.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pneulaunch.errors import require

METADATA_FILE = "pneulaunch.json"
CONFIG_FILE = "pneulaunch-config.toml"
VERSION = 3  # 1: the untyped dictionary of the first CFD releases (no version, no robot_mass); 2: no
# tail_seal and turbulence inputs


@dataclass(frozen=True)
class CaseMetadata:
    """A launch case as set up, SI units.

    Geometry: ``tube_length`` and ``robot_length`` [m], the robot's ``centre_of_mass`` at t = 0
    on the axis [m] (the 6-DOF reports its position), ``wedge_share`` of the full circle.
    Physics: ``ambient_pressure`` [Pa] at the muzzle, ``friction_force`` [N] (whole robot),
    ``robot_mass`` [kg]. Options: ``resolution``, ``turbulence``, ``motion`` (``coupled`` or
    ``prescribed``). Stages: the run ends at ``end_time`` [s] or when the tail is
    ``stop_displacement`` [m] from its start; a coupled robot is held until ``hold_until`` [s]
    (the lumped breakaway; ``cfd run`` releases it at the CFD's own), ``motion_start`` [s] is the
    first stage's end. The lumped run behind it: ``choked_until`` [s] (None: choked throughout),
    ``lumped_exit_time_s`` and ``lumped_exit_velocity_m_s``. ``tail_seal``: the robot has a seal
    ring (``robot.tail_seal``). With realizableKE, the turbulence inputs and the k and epsilon
    of the still water they give.
    """

    tube_length: float
    robot_length: float
    centre_of_mass: float
    ambient_pressure: float
    resolution: str
    turbulence: str
    motion: str
    end_time: float
    hold_until: float
    motion_start: float
    stop_displacement: float
    friction_force: float
    wedge_share: float
    choked_until: float | None = None
    lumped_exit_time_s: float | None = None
    lumped_exit_velocity_m_s: float | None = None
    robot_mass: float | None = None
    tail_seal: bool | None = None  # None: written before the key (those cases had a seal)
    turbulence_intensity: float | None = None  # realizableKE: I [-] of turbulence_speed [m/s]
    turbulence_length: float | None = None  # [m]
    turbulence_speed: float | None = None  # [m/s]
    initial_k: float | None = None  # [m^2/s^2]
    initial_epsilon: float | None = None  # [m^2/s^3]
    max_delta_t_moving: float | None = None  # [s], the largest step once the robot moves
    max_delta_t_at_rest: float | None = None  # [s], the largest step at rest (None: the default)
    start: str = "rest"  # "rest": from t = 0; "breakaway": from the lumped state just before breakaway
    begin_time: float = 0.0  # [s] where the run begins: 0, or with "breakaway" the lumped breakaway
    fixed_delta_t: float | None = None  # [s], a fixed time step (a time study); None: Courant-limited
    # the step at rest is fixed at max_delta_t_at_rest (a sealed robot: the inflow table is made
    # for it); False: Courant-limited up to it (an open gap, whose flow at rest the lumped
    # model does not know; cases written before)
    fixed_step_at_rest: bool = False
    # the shared assumptions (pneulaunch.cfd.geometry.CaseShape): cells across the gap, the inlet
    # ("bore" or "orifice", its radius [m] and its jet's impulse over the real orifice's [-]),
    # the muzzle ("wall" or "tube-end", the tube's outer radius [m])
    gap_cells: int = 1
    inlet: str = "bore"
    inlet_radius: float | None = None
    inlet_momentum_ratio: float | None = None
    muzzle: str = "wall"
    tube_outer_radius: float | None = None
    version: int = VERSION

    def write(self, case: str | Path) -> Path:
        """Write ``pneulaunch.json`` into the case folder; returns its path."""
        path = Path(case) / METADATA_FILE
        from pneulaunch.output import write_text

        return write_text(path, json.dumps(dataclasses.asdict(self), indent=2) + "\n")

    @classmethod
    def read(cls, case: str | Path) -> CaseMetadata:
        """The metadata of a case folder. Raises ``FileNotFoundError`` where there is none and
        ``ValueError`` for a file this version cannot read."""
        path = Path(case) / METADATA_FILE
        try:
            data: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as error:
            raise ValueError(f"{path}: not valid JSON ({error.msg})") from None
        version = int(data.get("version", 1))
        if version > VERSION:
            raise ValueError(
                f"{path}: written by a newer pneulaunch (version {version}; this reads <= {VERSION})"
            )
        known = {f.name for f in dataclasses.fields(cls)}
        missing = {f.name for f in dataclasses.fields(cls) if f.default is dataclasses.MISSING} - set(data)
        if missing:
            raise ValueError(f"{path}: missing {', '.join(sorted(missing))}")
        return cls(**{k: v for k, v in data.items() if k in known} | {"version": VERSION})


def foamlib() -> Any:
    """The foamlib module, or a one-line :class:`~pneulaunch.errors.MissingExtraError` naming
    the extra to install."""
    return require("foamlib", "the CFD")


def is_time_folder(name: str) -> bool:
    """Whether a case sub-folder name is a written time ("0", "0.05", ...)."""
    try:
        float(name)
    except ValueError:
        return False
    return True


__all__ = ["CONFIG_FILE", "METADATA_FILE", "VERSION", "CaseMetadata", "foamlib", "is_time_folder"]
