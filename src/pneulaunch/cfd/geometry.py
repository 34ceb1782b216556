"""The geometry of the launch wedge: stations along the axis and radii, from the config.

A 5 degree wedge about the tube axis (x), y radial, z across the wedge; the robot's tail at
x = 0 at t = 0, the breech chamber (which holds the dead volume) behind it, the muzzle at the
tube length and the water domain beyond it. The mesh text made from it is in
:mod:`pneulaunch.cfd.dictionaries`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pneulaunch.cfd.inlet import INLETS, orifice_radius
from pneulaunch.config import LaunchConfig

WEDGE_ANGLE_DEG = 5.0
HALF_WEDGE = math.radians(0.5 * WEDGE_ANGLE_DEG)  # a wedge face's centre sits at radius x cos of it
# The wedge's share of the full circle, by area and volume. Its vertices sit at
# (x, r cos(theta/2), +-r sin(theta/2)), so a section between radii r1 < r2 is a trapezoid of area
# (r2^2 - r1^2) sin(theta) / 2 against the annulus's pi (r2^2 - r1^2): the share sin(theta) / (2 pi),
# not the arc's theta / (2 pi) (5/360 would be 0.127 % too large). Every face normal to the axis
# and every cell volume is this share of its axisymmetric whole, so the mass, the inflow, the
# forces and the gas mass are all scaled by it. (Faces along the axis, where wall shear acts, are
# chords: their share is sin(theta/2) / pi, 0.095 % above it; see docs/cfd.md.)
WEDGE_SHARE = math.sin(math.radians(WEDGE_ANGLE_DEG)) / (2.0 * math.pi)
# Target axial cell size and radial cells under the robot radius, by resolution.
RESOLUTIONS: dict[str, tuple[float, int]] = {
    "coarse": (5e-3, 10),
    "medium": (3.5e-3, 14),
    "fine": (2.5e-3, 20),
}


@dataclass(frozen=True)
class WedgeGeometry:
    """The stations of the mesh [m], from the config (x along the axis, r radial).

    x: breech (start of the chamber that holds the dead volume), robot tail at t = 0 (0), robot
    head, muzzle, far end of the water domain. r: robot radius, middle of the gap (the AMI),
    bore radius, far-field radius.
    """

    x_breech: float
    x_tail: float
    x_head: float
    x_muzzle: float
    x_far: float
    r_robot: float
    r_bore: float
    r_far: float
    gap_cells: int = 1  # radial cells across the gap
    r_inlet: float | None = None  # the gas inlet's radius at the breech (None: the whole bore)
    r_outer: float | None = None  # the tube's outer radius at a tube-end muzzle (None: a flat wall)
    x_back: float | None = None  # where the water outside a tube-end muzzle ends behind it

    @classmethod
    def from_config(
        cls,
        config: LaunchConfig,
        far_lengths: float = 3.0,
        far_radii: float = 10.0,
        shape: CaseShape | None = None,
    ) -> WedgeGeometry:
        """Chamber length = dead volume / bore area; water domain ``far_lengths`` tube
        lengths beyond the muzzle and ``far_radii`` robot diameters in radius (so the robot can
        leave the tube by a tube length and the far boundary stays away from the jet).
        ``shape``: the shared assumptions as :class:`CaseShape` sets them (default: one cell
        across the gap, the inflow over the whole bore, the muzzle in a flat wall)."""
        shape = shape or CaseShape()
        r_bore = 0.5 * config.tube.diameter
        r_robot = 0.5 * config.robot.diameter
        chamber = config.tube.dead_volume / (math.pi * r_bore**2)
        length = config.tube.length
        return cls(
            x_breech=-chamber,
            x_tail=0.0,
            x_head=config.robot.length,
            x_muzzle=length,
            x_far=length + far_lengths * length,
            r_robot=r_robot,
            r_bore=r_bore,
            r_far=far_radii * config.robot.diameter,
            gap_cells=shape.gap_cells,
            r_inlet=orifice_radius(config.valve.area, config.valve.discharge_coefficient)
            if shape.inlet == "orifice"
            else None,
            r_outer=r_bore + shape.wall_thickness(config.tube.diameter)
            if shape.muzzle == "tube-end"
            else None,
            # the water around the tube reaches back as far as the far field reaches out
            x_back=length - min(length, far_radii * config.robot.diameter - r_bore)
            if shape.muzzle == "tube-end"
            else None,
        )


MUZZLES = ("wall", "tube-end")


@dataclass(frozen=True)
class CaseShape:
    """The assumptions the CFD shares with the lumped model, as options that measure them
    (docs/cfd.md, "Shared assumptions"): ``gap_cells`` radial cells across the gap (1 by
    default); ``inlet`` ``"bore"`` (the valve flow over the whole bore) or ``"orifice"`` (a
    jet through the orifice's effective area at the axis: :mod:`pneulaunch.cfd.inlet`);
    ``muzzle`` ``"wall"`` (the muzzle in an infinite flat wall) or ``"tube-end"`` (the tube
    ends in open water, its wall ``tube_wall`` [m] thick, default a tenth of the bore
    diameter, with water around it)."""

    gap_cells: int = 1
    inlet: str = "bore"
    muzzle: str = "wall"
    tube_wall: float | None = None

    def __post_init__(self) -> None:
        if not (isinstance(self.gap_cells, int) and 1 <= self.gap_cells <= 64):
            raise ValueError(f"gap_cells: must be a whole number from 1 to 64, got {self.gap_cells!r}")
        if self.inlet not in INLETS:
            raise ValueError(f"inlet: must be one of {', '.join(INLETS)}, got {self.inlet!r}")
        if self.muzzle not in MUZZLES:
            raise ValueError(f"muzzle: must be one of {', '.join(MUZZLES)}, got {self.muzzle!r}")
        if self.tube_wall is not None and not self.tube_wall > 0.0:
            raise ValueError(f"tube_wall: must be a thickness > 0 m, got {self.tube_wall!r}")

    def wall_thickness(self, bore: float) -> float:
        """The tube wall's thickness [m] at a tube-end muzzle of a ``bore`` [m] tube."""
        return self.tube_wall if self.tube_wall is not None else 0.1 * bore


def wedge_mass(mass: float) -> float:
    """The wedge's share of a mass [kg] (or of a force [N]): forces are integrated over the
    wedge's faces only, so the 6-DOF body carries mass x :data:`WEDGE_SHARE`."""
    return mass * WEDGE_SHARE
