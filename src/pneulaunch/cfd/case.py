"""OpenFOAM case generation for the launch: a 2D axisymmetric wedge, gas-water VOF.

Work in progress towards issue 4: this module writes the mesh and topology dictionaries of the
case (blockMesh, topoSet, meshModifiers, dynamicMeshDict), following the topology recorded
in ``shared/notes/openfoam-v1912.md`` for Debian's OpenFOAM v1912:

- a 5 degree wedge about the tube axis (x), y radial, z across the wedge;
- a moving **column** (cellZone ``column``) from the axis to the middle of the annular gap over
  the whole domain length: gas behind the robot (the breech chamber holds the dead volume),
  a strip in the gap beside the robot, water ahead; the robot is a hole in it (patch ``body``);
- a static **outer** region: the other half of the gap along the tube (its outer face is the
  tube wall) and the open water beyond the muzzle, which sits in a flat wall;
- the two regions are disconnected blocks joined by a ``cyclicAMI`` pair along the gap;
- layers are added at the breech end of the column and removed at its far end as it moves.

Geometry comes from the same :class:`~pneulaunch.config.LaunchConfig` as the lumped model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from pneulaunch.config import LaunchConfig

WEDGE_ANGLE_DEG = 5.0
HEADER = """/*--------------------------------*- C++ -*----------------------------------*\\
  Written by pneulaunch (https://www.gnu.org/licenses/gpl-3.0): {note}
\\*---------------------------------------------------------------------------*/
FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    location    "{location}";
    object      {obj};
}}
"""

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
    r_ami: float
    r_bore: float
    r_far: float

    @classmethod
    def from_config(
        cls, config: LaunchConfig, far_lengths: float = 3.0, far_radii: float = 10.0
    ) -> WedgeGeometry:
        """Chamber length = dead volume / bore area; water domain ``far_lengths`` tube lengths
        beyond the muzzle and ``far_radii`` robot diameters in radius (so the robot can leave the
        tube by a tube length and the far boundary stays away from the jet)."""
        r_bore = 0.5 * config.tube.diameter
        r_robot = 0.5 * config.robot.diameter
        bore_area = math.pi * r_bore**2
        chamber = config.tube.dead_volume / bore_area
        length = config.tube.length
        return cls(
            x_breech=-chamber,
            x_tail=0.0,
            x_head=config.robot.length,
            x_muzzle=length,
            x_far=length + far_lengths * length,
            r_robot=r_robot,
            r_ami=0.5 * (r_robot + r_bore),
            r_bore=r_bore,
            r_far=far_radii * config.robot.diameter,
        )


def wedge_mass(mass: float, angle_deg: float = WEDGE_ANGLE_DEG) -> float:
    """Mass of the robot's share of a wedge of ``angle_deg`` degrees [kg]: forces are
    integrated over the wedge only, so the 6-DOF body carries mass x angle / 360."""
    return mass * angle_deg / 360.0


class _Vertices:
    """blockMesh vertices of a wedge: two per (x, r) station and region, one on the axis."""

    def __init__(self) -> None:
        self.points: list[tuple[float, float, float]] = []
        self.index: dict[tuple, int] = {}
        half = math.radians(0.5 * WEDGE_ANGLE_DEG)
        self.cos, self.sin = math.cos(half), math.sin(half)

    def get(self, x: float, r: float, side: int, region: str) -> int:
        key = (round(x, 12), round(r, 12), 0 if r == 0.0 else side, region)
        if key not in self.index:
            z = side * r * self.sin
            self.index[key] = len(self.points)
            self.points.append((x, r * self.cos, z))
        return self.index[key]

    def hex(self, xa: float, xb: float, ra: float, rb: float, region: str) -> list[int]:
        """The eight vertices of a block in blockMesh order (back face, then front face)."""
        return [
            self.get(xa, ra, -1, region),
            self.get(xb, ra, -1, region),
            self.get(xb, rb, -1, region),
            self.get(xa, rb, -1, region),
            self.get(xa, ra, 1, region),
            self.get(xb, ra, 1, region),
            self.get(xb, rb, 1, region),
            self.get(xa, rb, 1, region),
        ]


def _cells(length: float, size: float) -> int:
    return max(1, round(length / size))


def block_mesh_dict(geometry: WedgeGeometry, resolution: str = "coarse") -> str:
    """The text of ``system/blockMeshDict`` for the launch wedge."""
    dx, n_radial = RESOLUTIONS[resolution]
    g = geometry
    v = _Vertices()
    blocks: list[str] = []
    faces: dict[str, list[list[int]]] = {
        name: [] for name in ("breech", "body", "amiColumn", "amiOuter", "tubeWall", "muzzleWall", "outlet")
    }
    faces["front"], faces["back"] = [], []
    segments = [
        (g.x_breech, g.x_tail),
        (g.x_tail, g.x_head),
        (g.x_head, g.x_muzzle),
        (g.x_muzzle, g.x_far),
    ]
    n_far_radial = max(4, round(n_radial * 1.5))
    far_grading = (g.r_far - g.r_bore) / (g.r_bore - g.r_ami) / n_far_radial  # first cell ~ gap

    def add_block(
        xa: float, xb: float, ra: float, rb: float, region: str, nr: int, grading: str, zone: str
    ) -> list[int]:
        h = v.hex(xa, xb, ra, rb, region)
        nx = _cells(xb - xa, dx)
        blocks.append(f"    hex ({' '.join(map(str, h))}) {zone} ({nx} {nr} 1) {grading}")
        faces["back"].append([h[0], h[3], h[2], h[1]])
        faces["front"].append([h[4], h[5], h[6], h[7]])
        return h

    for k, (xa, xb) in enumerate(segments):
        # column: core under the robot radius (absent beside the robot: the robot is there)
        if k != 1:
            core = add_block(xa, xb, 0.0, g.r_robot, "col", n_radial, "simpleGrading (1 1 1)", "column")
            if k == 0:
                faces["breech"].append([core[0], core[4], core[7], core[3]])
                faces["body"].append([core[1], core[2], core[6], core[5]])  # the robot's tail
            if k == 2:
                faces["body"].append([core[0], core[4], core[7], core[3]])  # the robot's head
            if k == 3:
                faces["outlet"].append([core[1], core[2], core[6], core[5]])
        strip = add_block(xa, xb, g.r_robot, g.r_ami, "col", 1, "simpleGrading (1 1 1)", "column")
        faces["amiColumn"].append([strip[3], strip[7], strip[6], strip[2]])
        if k == 0:
            faces["breech"].append([strip[0], strip[4], strip[7], strip[3]])
        if k == 1:
            faces["body"].append([strip[0], strip[1], strip[5], strip[4]])  # the robot's side
        if k == 3:
            faces["outlet"].append([strip[1], strip[2], strip[6], strip[5]])
        # outer: the other half of the gap, then (beyond the muzzle) the open water
        gap = add_block(xa, xb, g.r_ami, g.r_bore, "out", 1, "simpleGrading (1 1 1)", "outer")
        faces["amiOuter"].append([gap[0], gap[1], gap[5], gap[4]])
        if k == 0:
            faces["breech"].append([gap[0], gap[4], gap[7], gap[3]])
        if k < 3:
            faces["tubeWall"].append([gap[3], gap[7], gap[6], gap[2]])
        else:
            faces["outlet"].append([gap[1], gap[2], gap[6], gap[5]])
            water = add_block(
                xa,
                xb,
                g.r_bore,
                g.r_far,
                "out",
                n_far_radial,
                f"simpleGrading (1 {far_grading:.6g} 1)",
                "outer",
            )
            faces["muzzleWall"].append([water[0], water[4], water[7], water[3]])
            faces["outlet"].append([water[1], water[2], water[6], water[5]])
            faces["outlet"].append([water[3], water[7], water[6], water[2]])

    types = {
        "breech": "wall",
        "body": "wall",
        "tubeWall": "wall",
        "muzzleWall": "wall",
        "outlet": "patch",
        "front": "wedge",
        "back": "wedge",
    }
    boundary = []
    for name, face_list in faces.items():
        body = "\n".join(f"            ({' '.join(map(str, f))})" for f in face_list)
        if name == "amiColumn":
            kind = "cyclicAMI;\n        neighbourPatch amiOuter;\n        transform noOrdering"
        elif name == "amiOuter":
            kind = "cyclicAMI;\n        neighbourPatch amiColumn;\n        transform noOrdering"
        else:
            kind = types[name]
        boundary.append(
            f"    {name}\n    {{\n        type {kind};\n        faces\n        (\n{body}\n        );\n    }}"
        )
    points = "\n".join(f"    ({x:.9g} {y:.9g} {z:.9g})" for x, y, z in v.points)
    return (
        HEADER.format(note="launch wedge", cls="dictionary", location="system", obj="blockMeshDict")
        + "\nscale 1;\n\nvertices\n(\n"
        + points
        + "\n);\n\nblocks\n(\n"
        + "\n".join(blocks)
        + "\n);\n\nedges\n(\n);\n\nboundary\n(\n"
        + "\n".join(boundary)
        + "\n);\n\nmergePatchPairs\n(\n);\n"
    )


def write_mesh_dictionaries(config: LaunchConfig, case: Path, resolution: str = "coarse") -> WedgeGeometry:
    """Write ``system/blockMeshDict`` (and the folders of a case) for ``config``."""
    geometry = WedgeGeometry.from_config(config)
    (case / "system").mkdir(parents=True, exist_ok=True)
    (case / "constant").mkdir(parents=True, exist_ok=True)
    (case / "system" / "blockMeshDict").write_text(block_mesh_dict(geometry, resolution), encoding="utf-8")
    return geometry
