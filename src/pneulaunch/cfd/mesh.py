"""The wedge's mesh as blockMesh builds it (``system/blockMeshDict``): a moving column from the
axis to the bore radius in three cellZones, ``rear``, ``beside`` and ``front``, the robot a
hole in it, a static outer region of open water beyond the muzzle, the two joined by a
``cyclicACMI`` pair at the bore radius; with the shape's options (cells across the gap, an
orifice inlet, a tube-end muzzle: :class:`pneulaunch.cfd.geometry.CaseShape`). The other
dictionaries are in :mod:`pneulaunch.cfd.dictionaries`.
"""

from __future__ import annotations

import math

from pneulaunch.cfd.geometry import HALF_WEDGE, RESOLUTIONS, WedgeGeometry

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


class _Vertices:
    """blockMesh vertices of a wedge: two per (x, r) station and region, one on the axis."""

    def __init__(self) -> None:
        self.points: list[tuple[float, float, float]] = []
        self.index: dict[tuple, int] = {}
        self.cos, self.sin = math.cos(HALF_WEDGE), math.sin(HALF_WEDGE)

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


# The patches of the wedge and their types, in the order blockMeshDict lists them
PATCH_TYPES = {
    "breech": "wall",
    "breechWall": "wall",  # the breech around an orifice inlet (absent with the bore inlet)
    "body": "wall",
    "couple1": "patch",
    "couple2": "patch",
    "muzzleWall": "wall",
    "outlet": "patch",
    "front": "wedge",
    "back": "wedge",
}


class _Blocks:
    """The blocks of a blockMeshDict as they are added, their vertices, and the faces each
    patch collects; every block puts its back and front faces on the wedge patches."""

    def __init__(self, dx: float) -> None:
        self.dx = dx
        self.vertices = _Vertices()
        self.lines: list[str] = []
        self.faces: dict[str, list[list[int]]] = {name: [] for name in PATCH_TYPES}

    def add(
        self, xa: float, xb: float, ra: float, rb: float, region: str, nr: int, grading: str, zone: str
    ) -> list[int]:
        """Add the block from (xa, ra) to (xb, rb) with ``nr`` radial cells in cellZone ``zone``:
        its eight vertices (see :meth:`_Vertices.hex`)."""
        h = self.vertices.hex(xa, xb, ra, rb, region)
        nx = _cells(xb - xa, self.dx)
        self.lines.append(f"    hex ({' '.join(map(str, h))}) {zone} ({nx} {nr} 1) {grading}")
        self.faces["back"].append([h[0], h[3], h[2], h[1]])
        self.faces["front"].append([h[4], h[5], h[6], h[7]])
        return h


def block_mesh_dict(geometry: WedgeGeometry, resolution: str = "coarse") -> str:
    """The text of ``system/blockMeshDict`` for the launch wedge (the 1 mm gap open from the
    breech to the muzzle)."""
    dx, n_radial = RESOLUTIONS[resolution]
    blocks = _Blocks(dx)
    _column_blocks(blocks, geometry, n_radial)
    _open_water_block(blocks, geometry, n_radial)
    return _block_mesh_text(blocks)


def _column_blocks(blocks: _Blocks, g: WedgeGeometry, n_radial: int) -> None:
    """The moving column from the breech to the far end, in four segments (behind the robot,
    beside it, ahead of it in the tube, beyond the muzzle): a core under the robot radius
    (absent beside the robot: the robot is there) and the gap strip out to the bore
    (``g.gap_cells`` cells across). With an orifice inlet the chamber's core is cut at the
    inlet radius (:func:`_chamber_core`)."""
    faces = blocks.faces
    segments = [
        (g.x_breech, g.x_tail),
        (g.x_tail, g.x_head),
        (g.x_head, g.x_muzzle),
        (g.x_muzzle, g.x_far),
    ]
    zones = ("rear", "beside", "front", "front")  # the moving column's three motion regions
    for k, (xa, xb) in enumerate(segments):
        if k == 0:
            _chamber_core(blocks, g, n_radial)
        elif k != 1:
            core = blocks.add(xa, xb, 0.0, g.r_robot, "col", n_radial, "simpleGrading (1 1 1)", zones[k])
            if k == 2:
                faces["body"].append([core[0], core[4], core[7], core[3]])  # the robot's head
            if k == 3:
                faces["outlet"].append([core[1], core[2], core[6], core[5]])
        strip = blocks.add(xa, xb, g.r_robot, g.r_bore, "col", g.gap_cells, "simpleGrading (1 1 1)", zones[k])
        faces["couple1"].append([strip[3], strip[7], strip[6], strip[2]])
        if k == 0:
            breech = "breech" if g.r_inlet is None else "breechWall"  # the gas enters the gap too
            faces[breech].append([strip[0], strip[4], strip[7], strip[3]])
        if k == 1:
            faces["body"].append([strip[0], strip[1], strip[5], strip[4]])  # the robot's side
        if k == 3:
            faces["outlet"].append([strip[1], strip[2], strip[6], strip[5]])


INLET_CELLS = 4  # radial cells across an orifice inlet's radius


def _chamber_core(blocks: _Blocks, g: WedgeGeometry, n_radial: int) -> None:
    """The chamber's core, breech to tail under the robot radius: one block, or with an orifice
    inlet two, the inlet disc (:data:`INLET_CELLS` uniform cells across its radius, the
    ``breech`` patch) and the ring outside it (``breechWall``), graded from the inlet's cell
    size to the core's."""
    faces = blocks.faces
    if g.r_inlet is None:
        core = blocks.add(
            g.x_breech, g.x_tail, 0.0, g.r_robot, "col", n_radial, "simpleGrading (1 1 1)", "rear"
        )
        faces["breech"].append([core[0], core[4], core[7], core[3]])
        faces["body"].append([core[1], core[2], core[6], core[5]])  # the robot's tail
        return
    disc = blocks.add(
        g.x_breech, g.x_tail, 0.0, g.r_inlet, "col", INLET_CELLS, "simpleGrading (1 1 1)", "rear"
    )
    first, width = g.r_inlet / INLET_CELLS, g.r_robot - g.r_inlet
    n_ring = max(2, n_radial)
    ratio = _expansion_for(width, first, n_ring)
    ring = blocks.add(
        g.x_breech, g.x_tail, g.r_inlet, g.r_robot, "col", n_ring, f"simpleGrading (1 {ratio:.6g} 1)", "rear"
    )
    faces["breech"].append([disc[0], disc[4], disc[7], disc[3]])
    faces["breechWall"].append([ring[0], ring[4], ring[7], ring[3]])
    for block in (disc, ring):
        faces["body"].append([block[1], block[2], block[6], block[5]])  # the robot's tail


def _expansion_for(length: float, first: float, cells: int) -> float:
    """blockMesh's expansion ratio (last cell over first) of ``cells`` geometric cells over
    ``length`` [m] whose first is ``first`` [m] (1 when uniform cells are already that small)."""
    if first * cells >= length:
        return 1.0
    from scipy.optimize import brentq

    # the growth per cell q > 1 whose series first (q^n - 1) / (q - 1) spans the length
    growth = brentq(lambda q: first * (q**cells - 1.0) / (q - 1.0) - length, 1.0 + 1e-12, 10.0, xtol=1e-14)
    return growth ** (cells - 1)


def _open_water_block(blocks: _Blocks, g: WedgeGeometry, n_radial: int) -> None:
    """The static open water beyond the muzzle, outside the bore radius (joined to the
    column's last strip by the ``couple`` pair), graded so that its first cell is about a gap
    cell. At a tube-end muzzle (``g.r_outer``) the tube wall's end (``muzzleWall``) sits between
    the bore and the outer radius, and water surrounds the tube back to ``g.x_back``."""
    n_far_radial = max(4, round(n_radial * 1.5))
    gap_cell = (g.r_bore - g.r_robot) / g.gap_cells
    faces = blocks.faces
    inner = g.r_bore if g.r_outer is None else g.r_outer
    far_grading = (g.r_far - inner) / gap_cell / n_far_radial  # first cell ~ a gap cell
    water = blocks.add(
        g.x_muzzle,
        g.x_far,
        inner,
        g.r_far,
        "out",
        n_far_radial,
        f"simpleGrading (1 {far_grading:.6g} 1)",
        "outer",
    )
    faces["outlet"].append([water[1], water[2], water[6], water[5]])
    faces["outlet"].append([water[3], water[7], water[6], water[2]])
    if g.r_outer is None:
        faces["couple2"].append([water[0], water[1], water[5], water[4]])
        faces["muzzleWall"].append([water[0], water[4], water[7], water[3]])
        return
    n_wall = max(1, round((g.r_outer - g.r_bore) / gap_cell))
    lip = blocks.add(
        g.x_muzzle, g.x_far, g.r_bore, g.r_outer, "out", n_wall, "simpleGrading (1 1 1)", "outer"
    )
    faces["couple2"].append([lip[0], lip[1], lip[5], lip[4]])
    faces["muzzleWall"].append([lip[0], lip[4], lip[7], lip[3]])  # the tube wall's end
    faces["outlet"].append([lip[1], lip[2], lip[6], lip[5]])
    assert g.x_back is not None  # set with r_outer (WedgeGeometry.from_config)
    around = blocks.add(
        g.x_back,
        g.x_muzzle,
        g.r_outer,
        g.r_far,
        "out",
        n_far_radial,
        f"simpleGrading (1 {far_grading:.6g} 1)",
        "outer",
    )
    faces["muzzleWall"].append([around[0], around[1], around[5], around[4]])  # the tube's outside
    faces["outlet"].append([around[0], around[4], around[7], around[3]])  # behind the muzzle
    faces["outlet"].append([around[3], around[7], around[6], around[2]])


def _block_mesh_text(blocks: _Blocks) -> str:
    """The blockMeshDict of the blocks: vertices, blocks and the boundary's patches."""
    boundary = []
    for name, face_list in blocks.faces.items():
        if not face_list:
            continue  # a patch this shape has not got (breechWall with the bore inlet)
        body = "\n".join(f"            ({' '.join(map(str, f))})" for f in face_list)
        kind = PATCH_TYPES[name]
        boundary.append(
            f"    {name}\n    {{\n        type {kind};\n        faces\n        (\n{body}\n        );\n    }}"
        )
    points = "\n".join(f"    ({x:.9g} {y:.9g} {z:.9g})" for x, y, z in blocks.vertices.points)
    return (
        HEADER.format(note="launch wedge", cls="dictionary", location="system", obj="blockMeshDict")
        + "\nscale 1;\n\nvertices\n(\n"
        + points
        + "\n);\n\nblocks\n(\n"
        + "\n".join(blocks.lines)
        + "\n);\n\nedges\n(\n);\n\nboundary\n(\n"
        + "\n".join(boundary)
        + "\n);\n\nmergePatchPairs\n(\n);\n"
    )
