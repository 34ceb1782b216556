"""OpenFOAM case generation for the launch: a 2D axisymmetric wedge, gas-water VOF.

:func:`write_case` writes a complete case (mesh, zones, fields, thermophysics, numerics, an
``Allrun`` script) for Debian's OpenFOAM v1912 (``shared/notes/openfoam-v1912.md``):

- a 5 degree wedge about the tube axis (x), y radial, z across the wedge;
- a moving **column** from the axis to the bore radius over the whole domain length, in three
  cellZones: ``rear`` (the gas chamber behind the robot, which holds the dead volume), ``beside``
  (the 1 mm gap beside the robot) and ``front`` (the water ahead, in the tube and beyond the
  muzzle); the robot is a hole in it (patch ``body``), and a ``seal`` baffle closes the gap at
  its tail (the robot's tail seal ring);
- a static **outer** region: the open water beyond the muzzle, which sits in a flat wall;
- the two regions are disconnected blocks joined by a ``cyclicACMI`` pair at the bore radius:
  where the column's outer face is not covered by the open water (inside the tube) it is a
  wall (``ACMI1_blockage``, the tube wall);
- the column moves without topology changes (``displacementLayeredMotion``): ``rear`` stretches,
  ``beside`` moves with the robot, ``front`` is squeezed towards the fixed far end.

Geometry comes from the same :class:`~pneulaunch.config.LaunchConfig` as the lumped model.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pneulaunch.config import LaunchConfig
from pneulaunch.model import LaunchParameters

if TYPE_CHECKING:
    from pneulaunch.result import Result

WEDGE_ANGLE_DEG = 5.0
HALF_WEDGE = math.radians(0.5 * WEDGE_ANGLE_DEG)  # a wedge face's centre sits at radius x cos of it
SOLVER = "compressibleInterDyMFoam"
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
    r_bore: float
    r_far: float

    @classmethod
    def from_config(
        cls, config: LaunchConfig, far_lengths: float = 3.0, far_radii: float = 10.0
    ) -> WedgeGeometry:
        """Chamber length = dead volume / bore area; water domain ``far_lengths`` tube
        lengths beyond the muzzle and ``far_radii`` robot diameters in radius (so the robot can
        leave the tube by a tube length and the far boundary stays away from the jet)."""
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


def block_mesh_dict(geometry: WedgeGeometry, resolution: str = "coarse") -> str:
    """The text of ``system/blockMeshDict`` for the launch wedge (the 1 mm gap open from the
    breech to the muzzle)."""
    dx, n_radial = RESOLUTIONS[resolution]
    g = geometry
    v = _Vertices()
    blocks: list[str] = []
    faces: dict[str, list[list[int]]] = {
        name: [] for name in ("breech", "body", "couple1", "couple2", "muzzleWall", "outlet")
    }
    faces["front"], faces["back"] = [], []
    segments = [
        (g.x_breech, g.x_tail),
        (g.x_tail, g.x_head),
        (g.x_head, g.x_muzzle),
        (g.x_muzzle, g.x_far),
    ]
    n_far_radial = max(4, round(n_radial * 1.5))
    far_grading = (g.r_far - g.r_bore) / (g.r_bore - g.r_robot) / n_far_radial  # first cell ~ gap

    def add_block(
        xa: float, xb: float, ra: float, rb: float, region: str, nr: int, grading: str, zone: str
    ) -> list[int]:
        h = v.hex(xa, xb, ra, rb, region)
        nx = _cells(xb - xa, dx)
        blocks.append(f"    hex ({' '.join(map(str, h))}) {zone} ({nx} {nr} 1) {grading}")
        faces["back"].append([h[0], h[3], h[2], h[1]])
        faces["front"].append([h[4], h[5], h[6], h[7]])
        return h

    zones = ("rear", "beside", "front", "front")  # the moving column's three motion regions
    for k, (xa, xb) in enumerate(segments):
        # column: core under the robot radius (absent beside the robot: the robot is there)
        if k != 1:
            core = add_block(xa, xb, 0.0, g.r_robot, "col", n_radial, "simpleGrading (1 1 1)", zones[k])
            if k == 0:
                faces["breech"].append([core[0], core[4], core[7], core[3]])
                faces["body"].append([core[1], core[2], core[6], core[5]])  # the robot's tail
            if k == 2:
                faces["body"].append([core[0], core[4], core[7], core[3]])  # the robot's head
            if k == 3:
                faces["outlet"].append([core[1], core[2], core[6], core[5]])
        strip = add_block(xa, xb, g.r_robot, g.r_bore, "col", 1, "simpleGrading (1 1 1)", zones[k])
        faces["couple1"].append([strip[3], strip[7], strip[6], strip[2]])
        if k == 0:
            faces["breech"].append([strip[0], strip[4], strip[7], strip[3]])
        if k == 1:
            faces["body"].append([strip[0], strip[1], strip[5], strip[4]])  # the robot's side
        if k == 3:
            faces["outlet"].append([strip[1], strip[2], strip[6], strip[5]])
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
            faces["couple2"].append([water[0], water[1], water[5], water[4]])
            faces["muzzleWall"].append([water[0], water[4], water[7], water[3]])
            faces["outlet"].append([water[1], water[2], water[6], water[5]])
            faces["outlet"].append([water[3], water[7], water[6], water[2]])

    types = {
        "breech": "wall",
        "body": "wall",
        "couple1": "patch",
        "couple2": "patch",
        "muzzleWall": "wall",
        "outlet": "patch",
        "front": "wedge",
        "back": "wedge",
    }
    boundary = []
    for name, face_list in faces.items():
        body = "\n".join(f"            ({' '.join(map(str, f))})" for f in face_list)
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


PATCHES = (
    "breech", "body", "ACMI1_couple", "ACMI1_blockage", "ACMI2_couple", "ACMI2_blockage",
    "muzzleWall", "outlet", "front", "back", "seal",
)  # fmt: skip
WALLS = ("breech", "body", "ACMI1_blockage", "ACMI2_blockage", "muzzleWall", "seal")
TABLE_POINTS = 400  # rows of the time tables taken from the lumped model
DEFAULT_PAST = 0.1  # the run stops when the robot's tail is this far past the muzzle [m]
MIN_SQUEEZE = 0.3  # the water ahead keeps at least this share of its length at the stop
COUPLED_END_MARGIN = 1.5  # endTime of a coupled run: the lumped estimate times this


def _file(case: Path, relative: str, cls: str, body: str) -> None:
    path = case / relative
    path.parent.mkdir(parents=True, exist_ok=True)
    location = str(Path(relative).parent)
    path.write_text(
        HEADER.format(note="launch case", cls=cls, location=location, obj=path.name) + body, "utf-8"
    )


def _field(case: Path, name: str, cls: str, dims: str, internal: str, bcs: dict[str, str]) -> None:
    """Write ``0/name``: wedge and AMI patches automatically, the others from ``bcs``
    (by patch name, or ``"wall"`` for the walls not named)."""
    entries = []
    for patch in PATCHES:
        if patch in ("front", "back"):
            bc = "type wedge;"
        elif patch.endswith("_couple"):
            bc = f"type cyclicACMI; value {internal};"
        else:
            bc = bcs.get(patch) or (patch == "seal" and bcs.get("body")) or bcs["wall"]
        entries.append(f"    {patch}\n    {{\n        {bc}\n    }}")
    body = (
        f"dimensions {dims};\ninternalField {internal};\nboundaryField\n{{\n" + "\n".join(entries) + "\n}\n"
    )
    _file(case, f"0/{name}", cls, body)


def _table(times: np.ndarray, values: np.ndarray, vector: bool = False) -> str:
    """An OpenFOAM ``table`` of (time value) rows, held constant after the last one."""
    step = max(1, len(times) // TABLE_POINTS)
    index = list(range(0, len(times), step))
    if index[-1] != len(times) - 1:
        index.append(len(times) - 1)
    pairs = [(times[i], values[i]) for i in index]
    pairs.append((max(1e3, 10 * times[-1]), values[-1]))
    rows = [f"({t:.8g} ({v:.10g} 0 0))" if vector else f"({t:.8g} {v:.10g})" for t, v in pairs]
    return "table (" + " ".join(rows) + ")"


TABLE_ROW = re.compile(r"\(([-+0-9.eE]+) \(?([-+0-9.eE]+)")


def read_table(path: Path, entry: str) -> np.ndarray:
    """The (time, value) rows [s, SI] of the ``table`` that follows ``entry`` in the file
    ``path``, as :func:`_table` writes it (for a vector, its x component). Read here rather than
    by foamlib, which takes about a minute for 400 rows of a vector table."""
    text = path.read_text(encoding="utf-8")
    start = text.index("table (", text.index(f"\n    {entry}\n"))
    end = text.index(");", start)
    return np.array([(float(t), float(v)) for t, v in TABLE_ROW.findall(text[start + 7 : end])])


@dataclass(frozen=True)
class CaseInfo:
    """What ``write_case`` wrote: the geometry, the options and the inflow's validity."""

    path: Path
    geometry: WedgeGeometry
    resolution: str
    turbulence: str
    motion: str
    end_time: float
    choked_until: float | None  # end of the lumped model's choked valve flow [s], None if always
    hold_until: float  # coupled motion: the robot is held until the lumped breakaway [s]
    stop_displacement: float  # the run stops when the tail is this far from its start [m]


def sealed(config: LaunchConfig) -> LaunchConfig:
    """``config`` without the water leak through the gap (eq. 16): the CFD's robot has a tail
    seal (the ``seal`` baffle), so this is the lumped model that drives and is compared with the
    CFD (its valve flow, breakaway time and prescribed motion)."""
    leakage = config.leakage.model_copy(update={"gap_flow_coefficient": 0.0})
    return config.model_copy(update={"leakage": leakage})


def write_case(
    config: LaunchConfig,
    case: str | Path,
    *,
    resolution: str = "coarse",
    turbulence: str = "laminar",
    motion: str = "coupled",
    lumped: Result | None = None,
    far_lengths: float = 3.0,
    far_radii: float = 10.0,
    past: float = DEFAULT_PAST,
) -> CaseInfo:
    """Write a complete OpenFOAM case for ``config`` into ``case`` (run it with ``./Allrun``).

    The run is meant to stop once the robot's tail is ``past`` [m] beyond the muzzle
    (``pneulaunch cfd run`` watches for it; ``endTime`` is the lumped estimate of that moment,
    with a margin for a coupled run).

    ``far_lengths`` and ``far_radii`` size the water domain beyond the muzzle (tube lengths,
    robot diameters). ``turbulence``: ``laminar`` or ``realizableKE`` (the paper's). ``motion``: ``coupled``
    (6-DOF along the axis, mass scaled to the wedge) or ``prescribed`` (the robot follows the
    lumped model's displacement). The lumped run behind the case (``lumped``, else simulated here)
    is the :func:`sealed` one: the robot's tail seal closes the gap. The gas enters at the
    breech with the lumped model's valve mass flow and cylinder temperature: while the valve is
    choked (tube below 0.528 of the cylinder pressure for air) that flow depends on the
    cylinder state alone, which the lumped model computes exactly, so it is the same inflow the
    CFD would get from a coupled valve.

    Coupled motion has stages, because OpenFOAM's 6-DOF body has no static friction: the robot
    is held (zero displacement) until the flow's force beats the friction (``pneulaunch cfd
    run``; ``Allrun``: the lumped breakaway time), then the ``body`` patch switches to
    ``sixDoFRigidBodyDisplacement`` (``system/bodyMotion``), with the running friction (Coulomb
    plus seal, wedge share) as a constant backward force until the tail leaves the tube.
    """
    if resolution not in RESOLUTIONS:
        raise ValueError(f"resolution: must be one of {', '.join(RESOLUTIONS)}, got {resolution!r}")
    if turbulence not in ("laminar", "realizableKE"):
        raise ValueError(f"turbulence: must be 'laminar' or 'realizableKE', got {turbulence!r}")
    if motion not in ("prescribed", "coupled"):
        raise ValueError(f"motion: must be 'prescribed' or 'coupled', got {motion!r}")
    if not past >= 0.0:
        raise ValueError(f"past: must be a distance >= 0 m beyond the muzzle, got {past!r}")
    if not far_radii >= 2.0:
        raise ValueError(
            f"far_radii: the water domain's radius must be >= 2 robot diameters, got {far_radii!r}"
        )
    # the water ahead of the robot is squeezed as it travels: keep 30 % of it at the stop
    shortest = (
        (config.tube.length + past) / (1.0 - MIN_SQUEEZE) + config.robot.length
    ) / config.tube.length - 1
    if not far_lengths >= shortest:
        raise ValueError(
            f"far_lengths: the water domain beyond the muzzle must be > {shortest:.3g} tube lengths "
            f"for the robot to travel {past:g} m past the muzzle, got {far_lengths!r}"
        )
    if config.environment.medium != "water":
        raise ValueError("environment.medium: the CFD case is a gas-water launch; 'air' is not supported")
    from pneulaunch.solvers.reference import simulate

    case = Path(case)
    result = lumped if lumped is not None else simulate(sealed(config))
    geometry = write_mesh_dictionaries(config, case, resolution, far_lengths=far_lengths, far_radii=far_radii)
    share = WEDGE_ANGLE_DEG / 360.0
    p_h = config.environment.muzzle_pressure
    t0 = config.cylinder.temperature
    time = result["time"]
    stop_displacement = config.tube.length + past
    end_time = _time_to_reach(result, stop_displacement)
    if motion == "coupled":
        end_time *= COUPLED_END_MARGIN  # the CFD robot may be slower; the run stops on position
    choked = result["valve_choked"].astype(bool) | (result["valve_area"] <= 0)
    choked_until = None if choked.all() else float(time[np.argmin(choked)])
    start = result.summary["start_time_s"]
    # the run's first stage ends where the lumped robot starts to move (0: no such stage)
    motion_start = float(start) if start and start < end_time else 0.0
    hold_until = motion_start if motion == "coupled" else 0.0

    _write_fields(case, config, result, p_h, t0, share, turbulence, motion, geometry, end_time, hold_until)
    _write_constant(case, config, turbulence)
    _write_system(case, geometry, end_time, motion_start)
    _write_allrun(case, end_time, motion_start, coupled=motion == "coupled")
    import json

    (case / "pneulaunch.json").write_text(
        json.dumps(
            {
                "tube_length": config.tube.length,
                "robot_length": config.robot.length,
                "centre_of_mass": 0.5 * (geometry.x_tail + geometry.x_head),
                "ambient_pressure": p_h,
                "resolution": resolution,
                "turbulence": turbulence,
                "motion": motion,
                "choked_until": choked_until,
                "end_time": end_time,
                "hold_until": hold_until,
                "motion_start": motion_start,
                "stop_displacement": stop_displacement,
                "friction_force": LaunchParameters.from_config(config).friction,
                "wedge_share": share,
                "lumped_exit_time_s": result.summary["exit_time_s"],
                "lumped_exit_velocity_m_s": result.summary["exit_velocity_m_s"],
            },
            indent=2,
        )
        + "\n"
    )
    (case / "pneulaunch-config.toml").write_text(config.to_toml(), encoding="utf-8")
    return CaseInfo(
        case, geometry, resolution, turbulence, motion, end_time, choked_until, hold_until, stop_displacement
    )


def _time_to_reach(result: Result, displacement: float) -> float:
    """When the lumped robot's tail is ``displacement`` [m] from its start [s]: interpolated in
    the tube, extrapolated at the exit velocity beyond it; the simulated time if it stalls."""
    x, t = result["displacement"], result["time"]
    if not result.exited:
        return float(t[-1])
    if displacement <= x[-1]:
        return float(np.interp(displacement, x, t))
    return float(t[-1] + (displacement - x[-1]) / max(result["velocity"][-1], 1e-9))


def _write_fields(
    case: Path,
    config: LaunchConfig,
    result: Result,
    p_h: float,
    t0: float,
    share: float,
    turbulence: str,
    motion: str,
    geometry: WedgeGeometry,
    end_time: float,
    hold_until: float,
) -> None:
    time = result["time"]
    inflow = _table(time, result["valve_mass_flow"] * share)  # the wedge's share of the flow
    inflow_temperature = _table(time, result["cylinder_temperature"])
    _field(case, "alpha.water", "volScalarField", "[0 0 0 0 0 0 0]", "uniform 1", {
        "wall": "type zeroGradient;",
        "breech": "type fixedValue; value uniform 0;",
        "outlet": "type inletOutlet; inletValue uniform 1; value uniform 1;",
    })  # fmt: skip
    _field(case, "p_rgh", "volScalarField", "[1 -1 -2 0 0 0 0]", f"uniform {p_h:.10g}", {
        "wall": f"type fixedFluxPressure; value uniform {p_h:.10g};",
        "outlet": f"type fixedValue; value uniform {p_h:.10g};",
    })  # fmt: skip
    _field(case, "p", "volScalarField", "[1 -1 -2 0 0 0 0]", f"uniform {p_h:.10g}", {
        "wall": f"type calculated; value uniform {p_h:.10g};",
    })  # fmt: skip
    outlet_t = f"type inletOutlet; inletValue uniform {t0}; value uniform {t0};"
    for name in ("T", "T.air", "T.water"):
        bcs = {"wall": "type zeroGradient;", "outlet": outlet_t}
        if name == "T":
            bcs["breech"] = f"type uniformFixedValue; uniformValue {inflow_temperature}; value uniform {t0};"
        _field(case, name, "volScalarField", "[0 0 0 1 0 0 0]", f"uniform {t0}", bcs)
    _field(case, "U", "volVectorField", "[0 1 -1 0 0 0 0]", "uniform (0 0 0)", {
        "wall": "type noSlip;",
        "body": "type movingWallVelocity; value uniform (0 0 0);",
        "breech": f"type flowRateInletVelocity; massFlowRate {inflow}; rhoInlet 1; value uniform (0 0 0);",
        "outlet": "type pressureInletOutletVelocity; value uniform (0 0 0);",
    })  # fmt: skip
    if motion == "prescribed":
        t, x = time, result["displacement"]
        if result.exited and end_time > t[-1]:  # on at the exit velocity past the muzzle
            t = np.append(t, end_time)
            x = np.append(x, x[-1] + result["velocity"][-1] * (end_time - time[-1]))
        body = f"type uniformFixedValue; uniformValue {_table(t, x, vector=True)};"
    else:
        body = body_motion(config, geometry)
        if hold_until > 0.0:
            # held until breakaway; `pneulaunch cfd run` (or Allrun) then sets system/bodyMotion
            (case / "system" / "bodyMotion").write_text(body + " value uniform (0 0 0);\n", "utf-8")
            body = "type uniformFixedValue; uniformValue constant (0 0 0);"
    _field(case, "pointDisplacement", "pointVectorField", "[0 1 0 0 0 0 0]", "uniform (0 0 0)", {
        "wall": "type fixedValue; value uniform (0 0 0);",
        "outlet": "type fixedValue; value uniform (0 0 0);",
        "body": body + " value uniform (0 0 0);",
        "seal": "type calculated; value uniform (0 0 0);",
        "ACMI1_blockage": "type calculated; value uniform (0 0 0);",
    })  # fmt: skip
    if turbulence == "realizableKE":
        k0, eps0 = 1e-6, 1e-6  # quiescent start
        wall_k = f"type kqRWallFunction; value uniform {k0};"
        _field(case, "k", "volScalarField", "[0 2 -2 0 0 0 0]", f"uniform {k0}", {
            "wall": wall_k, "breech": f"type fixedValue; value uniform {k0};",
            "outlet": f"type inletOutlet; inletValue uniform {k0}; value uniform {k0};",
        })  # fmt: skip
        _field(case, "epsilon", "volScalarField", "[0 2 -3 0 0 0 0]", f"uniform {eps0}", {
            "wall": f"type epsilonWallFunction; value uniform {eps0};",
            "breech": f"type fixedValue; value uniform {eps0};",
            "outlet": f"type inletOutlet; inletValue uniform {eps0}; value uniform {eps0};",
        })  # fmt: skip
        _field(case, "nut", "volScalarField", "[0 2 -1 0 0 0 0]", "uniform 0", {
            "wall": "type nutkWallFunction; value uniform 0;", "breech": "type calculated; value uniform 0;",
            "outlet": "type calculated; value uniform 0;",
        })  # fmt: skip
        _field(case, "alphat", "volScalarField", "[1 -1 -1 0 0 0 0]", "uniform 0", {
            "wall": "type compressible::alphatWallFunction; Prt 0.85; value uniform 0;",
            "breech": "type calculated; value uniform 0;", "outlet": "type calculated; value uniform 0;",
        })  # fmt: skip


FRICTION_ANCHOR = 1.0e4  # [m] behind the robot: the friction spring's length (see body_motion)


def body_motion(config: LaunchConfig, geometry: WedgeGeometry) -> str:
    """The ``body`` patch's ``sixDoFRigidBodyDisplacement`` entry (without ``value``).

    The body is the wedge's share of the robot (mass, inertia), free along the axis only. The
    running friction of the lumped model (Coulomb on the net weight plus the seal,
    :func:`pneulaunch.physics.robot.friction_force`) has no built-in restraint in v1912 and no
    coded one can be compiled here, so it is a ``linearSpring`` of zero rest length anchored
    ``FRICTION_ANCHOR`` behind the robot: its pull, stiffness x length, is the friction force
    and changes by displacement / length (1e-4 over a 1 m launch). It acts while the robot moves
    forward, which is all this stage sees (the robot is held until breakaway), and ends when the
    tail leaves the tube (``pneulaunch cfd run`` then empties ``restraints``).
    """
    mass = wedge_mass(config.robot.mass)
    centre = 0.5 * (geometry.x_tail + geometry.x_head)
    inertia = mass * (geometry.r_robot**2) / 2.0
    friction = wedge_mass(LaunchParameters.from_config(config).friction)  # the wedge's share [N]
    stiffness = friction / FRICTION_ANCHOR
    return (
        f"type sixDoFRigidBodyDisplacement; centreOfMass ({centre:.9g} 0 0); "
        f"momentOfInertia ({inertia:.6g} {inertia:.6g} {inertia:.6g}); mass {mass:.8g}; "
        "velocity (0 0 0); report on; accelerationRelaxation 1; accelerationDamping 1; "
        f"constraints {{ axis {{ sixDoFRigidBodyMotionConstraint line; centreOfRotation ({centre:.9g} 0 0); "
        "direction (1 0 0); } fixedOrientation { sixDoFRigidBodyMotionConstraint orientation; } } "
        f"restraints {{ friction {{ sixDoFRigidBodyMotionRestraint linearSpring; "
        f"anchor ({centre - FRICTION_ANCHOR:.9g} 0 0); refAttachmentPt ({centre:.9g} 0 0); "
        f"stiffness {stiffness:.9g}; damping 0; restLength 0; }} }} "
        "solver { type Newmark; }"
    )


def _write_constant(case: Path, config: LaunchConfig, turbulence: str) -> None:
    from pneulaunch.physics.gas import get_gas

    species = get_gas(config.cylinder.gas)
    _file(
        case, "constant/g", "uniformDimensionedVectorField", "dimensions [0 1 -2 0 0 0 0];\nvalue (0 0 0);\n"
    )
    if turbulence == "laminar":
        _file(case, "constant/turbulenceProperties", "dictionary", "simulationType laminar;\n")
    else:
        _file(case, "constant/turbulenceProperties", "dictionary",
              "simulationType RAS;\nRAS { RASModel realizableKE; turbulence on; printCoeffs on; }\n")  # fmt: skip
    _file(
        case,
        "constant/thermophysicalProperties",
        "dictionary",
        "phases (water air);\npMin 1000;\nsigma 0.07;\n",
    )
    _file(case, "constant/thermophysicalProperties.air", "dictionary",
          "thermoType { type heRhoThermo; mixture pureMixture; transport const; thermo hConst; "
          "equationOfState perfectGas; specie specie; energy sensibleInternalEnergy; }\n"
          f"mixture {{ specie {{ molWeight {species.molar_mass * 1e3:.6g}; }} "
          f"thermodynamics {{ Cp {species.cp:.6g}; Hf 0; }} transport {{ mu 1.81e-05; Pr 0.71; }} }}\n")  # fmt: skip
    _file(case, "constant/thermophysicalProperties.water", "dictionary",
          "thermoType { type heRhoThermo; mixture pureMixture; transport const; thermo hConst; "
          "equationOfState rhoConst; specie specie; energy sensibleInternalEnergy; }\n"
          f"mixture {{ specie {{ molWeight 18.0; }} equationOfState {{ rho {config.environment.medium_density:.6g}; }} "
          "thermodynamics { Cp 4184; Hf 0; } transport { mu 1.0e-3; Pr 7.0; } }\n")  # fmt: skip
    _file(case, "constant/dynamicMeshDict", "dictionary", DYNAMIC_MESH)


# The column moves without topology changes: the gas behind the robot stretches (the breech
# end stays put), the strip beside the robot moves with it and the water ahead is squeezed
# towards the fixed far end; the column slides past the open water on the cyclicACMI pair.
# For the minirobot the chamber (1.53 m) grows by 0.9 m and the 2.8 m ahead shrinks by as much
# (cells 1.6 x longer and 0.68 x shorter at the end). Layer addition and removal
# (layerAdditionRemoval) is not used: a new layer adds a face to the ACMI patch but not to its
# blockage twin, and the first layer change blew the run up (6-DOF velocity 13 km/s at 79.8 ms).
DYNAMIC_MESH = """dynamicFvMesh dynamicMotionSolverFvMesh;
motionSolverLibs (fvMotionSolvers);
solver displacementLayeredMotion;
displacementLayeredMotionCoeffs
{
    regions
    {
        rear
        {
            interpolationScheme linear;
            boundaryField
            {
                breechFaces { type fixedValue; value uniform (0 0 0); }
                tailFaces { type uniformFollow; patch body; }
            }
        }
        beside
        {
            interpolationScheme oneSided;
            boundaryField
            {
                tailFaces { type uniformFollow; patch body; }
                headFaces { type uniformFollow; patch body; }
            }
        }
        front
        {
            interpolationScheme linear;
            boundaryField
            {
                headFaces { type uniformFollow; patch body; }
                farFaces { type fixedValue; value uniform (0 0 0); }
            }
        }
    }
}
"""


WRITE_INTERVAL = 0.005  # [s] of simulated time between written times


def write_interval(duration: float) -> float:
    """A write interval near WRITE_INTERVAL that ``duration`` [s] is a multiple of, so that a
    run (or stage) of that length writes its last time: adjustable writeControl hits the
    multiples of the interval counted from the run's start time."""
    return duration / max(1, math.ceil(duration / WRITE_INTERVAL))


def _write_system(case: Path, geometry: WedgeGeometry, end_time: float, motion_start: float) -> None:
    stage_end = motion_start if motion_start > 0.0 else end_time  # the first stage: at rest
    interval = write_interval(stage_end)
    _file(case, "system/topoSetDict", "dictionary",
          "actions\n(\n"
          "    { name c1; type faceSet; action new; source patchToFace; patch couple1; }\n"
          "    { name couple1Faces; type faceZoneSet; action new; source setToFaceZone; faceSet c1; }\n"
          "    { name c2; type faceSet; action new; source patchToFace; patch couple2; }\n"
          "    { name couple2Faces; type faceZoneSet; action new; source setToFaceZone; faceSet c2; }\n"
          f"    {{ name sealFaces; type faceSet; action new; source boxToFace; box (-1e-4 {geometry.r_robot * math.cos(HALF_WEDGE) + 5e-5:.9g} -1) (1e-4 {geometry.r_bore * math.cos(HALF_WEDGE) - 5e-5:.9g} 1); }}\n"
          "    { name sealFaces; type faceZoneSet; action new; source setToFaceZone; faceSet sealFaces; }\n"
          ");\n")  # fmt: skip
    _file(case, "system/topoSetDict.motion", "dictionary", motion_zones(geometry))
    acmi = lambda n, o: (  # noqa: E731
        f"    ACMI{n} {{ type faceZone; zoneName couple{n}Faces; patches {{ "
        f"master {{ name ACMI{n}_couple; type cyclicACMI; matchTolerance 0.0001; neighbourPatch ACMI{o}_couple; "
        f"nonOverlapPatch ACMI{n}_blockage; transform noOrdering; }} slave {{ name ACMI{n}_couple; type patch; }} "
        f"master2 {{ name ACMI{n}_blockage; type wall; }} slave2 {{ name ACMI{n}_blockage; type wall; }} }} }}\n"
    )
    _file(case, "system/createBafflesDict", "dictionary",
          "internalFacesOnly false;\nbaffles\n{\n" + acmi(1, 2) + acmi(2, 1)
          + "    seal { type faceZone; zoneName sealFaces; patches { master { name seal; type wall; } slave { name seal; type wall; } } }\n}\n")  # fmt: skip
    _file(case, "system/setFieldsDict", "dictionary",
          "defaultFieldValues ( volScalarFieldValue alpha.water 1 );\n"
          f"regions ( boxToCell {{ box ({geometry.x_breech - 1:.6g} -1 -1) (0 {geometry.r_bore:.6g} 1); "
          "fieldValues ( volScalarFieldValue alpha.water 0 ); } );\n")  # fmt: skip
    _file(case, "system/controlDict", "dictionary",
          f"application compressibleInterDyMFoam;\nstartFrom latestTime;\nstartTime 0;\nstopAt endTime;\n"
          f"endTime {stage_end:.10g};\ndeltaT 1e-5;\nwriteControl adjustable;\nwriteInterval {interval:.10g};\n"
          "purgeWrite 0;\nwriteFormat ascii;\nwritePrecision 10;\nwriteCompression off;\ntimeFormat general;\n"
          "timePrecision 8;\nrunTimeModifiable true;\nadjustTimeStep yes;\nmaxCo 0.5;\nmaxAlphaCo 0.5;\n"
          "maxDeltaT 2e-4;\nlibs (sixDoFRigidBodyMotion);\n"
          "// see edits to this file (stopAt writeNow) at once, not 10 s later\n"
          "OptimisationSwitches { fileModificationSkew 0; }\n"
          "functions\n{\n    bodyForces\n    {\n        type forces;\n        libs (forces);\n"
          "        patches (body);\n        rho rhoInf;\n        rhoInf 1;\n        CofR (0 0 0);\n"
          "        writeControl timeStep;\n        writeInterval 1;\n    }\n"
          "    chamberPressure\n    {\n        type probes;\n        libs (sampling);\n"
          "        writeControl timeStep;\n        writeInterval 1;\n        fields (p);\n"
          f"        probeLocations (({0.5 * geometry.x_breech:.6g} {0.5 * geometry.r_robot:.6g} 0));\n    }}\n}}\n")  # fmt: skip
    _file(case, "system/fvSchemes", "dictionary", FV_SCHEMES)
    _file(case, "system/fvSolution", "dictionary", FV_SOLUTION % {"p_rgh": P_RGH_AT_REST})
    _file(case, "system/decomposeParDict", "dictionary",
          "numberOfSubdomains 2;\nmethod hierarchical;\nhierarchicalCoeffs { n (2 1 1); order xyz; }\n")  # fmt: skip


MOTION_ZONES = ("breechFaces", "tailFaces", "headFaces", "farFaces")  # at x_breech, x_tail, x_head, x_far


def motion_zones(geometry: WedgeGeometry) -> str:
    """The ``actions`` of ``system/topoSetDict.motion``: the four face zones that bound the
    motion regions (:data:`DYNAMIC_MESH`), each every face of the column in one cross-section.

    A thin box around each station picks the faces whose centres lie in it, under the bore
    radius (a wedge face's centre sits at its mean radius x cos(2.5 deg)), so the open water
    beyond the muzzle is left out. It runs after ``createBaffles``, so ``tailFaces`` holds both
    sides of the seal baffle.
    """
    g = geometry
    tol = 1e-5  # [m]; the mesh points are written to 9 digits, the cells are >= 2.5 mm long
    top = g.r_bore * math.cos(HALF_WEDGE)
    actions = []
    for name, x in zip(MOTION_ZONES, (g.x_breech, g.x_tail, g.x_head, g.x_far), strict=True):
        actions.append(
            f"    {{ name {name}; type faceSet; action new; source boxToFace; "
            f"box ({x - tol:.9g} -1 -1) ({x + tol:.9g} {top:.9g} 1); }}\n"
            f"    {{ name {name}; type faceZoneSet; action new; source setToFaceZone; faceSet {name}; }}\n"
        )
    return "actions\n(\n" + "".join(actions) + ");\n"


def _write_allrun(case: Path, end_time: float, motion_start: float, coupled: bool) -> None:
    lines = [
        "#!/bin/sh",
        "# Run this case by hand with Debian's OpenFOAM v1912 (pneulaunch cfd run does the same,",
        "# and also stops the run once the robot's tail is past the muzzle by the chosen distance).",
        'cd "$(dirname "$0")" || exit 1',
        "export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}",
        "blockMesh > log.blockMesh 2>&1 || exit 1",
        "topoSet > log.topoSet 2>&1 || exit 1",
        "# createBaffles fails on fields that lack the new patches: keep them aside meanwhile",
        "rm -rf 0.orig && mv 0 0.orig && createBaffles -overwrite > log.createBaffles 2>&1 || exit 1",
        "cp -r 0.orig 0",
        "topoSet -dict system/topoSetDict.motion > log.topoSet.motion 2>&1 || exit 1",
        "setFields > log.setFields 2>&1 || exit 1",
        f"{SOLVER} > log.{SOLVER} 2>&1 || exit 1",
    ]
    if motion_start > 0.0:
        dictionary = "foamDictionary"
        lines += [f"# the robot starts to move at {motion_start:.10g} s (lumped model)", "latest=$(foamListTimes -latestTime 2>/dev/null | tail -1)"]  # fmt: skip
        if coupled:
            lines.append(
                f'{dictionary} -entry boundaryField/body -set "{{ $(cat system/bodyMotion) }}" '
                f'"$latest/pointDisplacement" > log.{dictionary} 2>&1 || exit 1'
            )
        lines += [
            f'{dictionary} -entry solvers/p_rgh -set "{{ {P_RGH_MOVING} }}" system/fvSolution >> log.{dictionary} 2>&1',
            f"{dictionary} -entry endTime -set {end_time:.10g} system/controlDict >> log.{dictionary} 2>&1",
            f"{dictionary} -entry writeInterval -set {write_interval(end_time - motion_start):.10g} "
            f"system/controlDict >> log.{dictionary} 2>&1",
            f"{SOLVER} >> log.{SOLVER} 2>&1 || exit 1",
        ]
    script = case / "Allrun"
    script.write_text("\n".join(lines) + "\n", encoding="utf-8")
    script.chmod(0o755)


# The pressure solver. At rest PCG takes 3.6 CPU s per simulated ms on the coarse mesh where
# GAMG takes 40 (GAMG needed 350-1000 iterations a step); once the robot moves and gas enters
# the gap, PCG stalls short of the tolerance (1000 iterations, then a crash at 79 ms) while
# GAMG converges. So the run starts with PCG and switches to GAMG when the robot starts to move
# (fvSolution is re-read at run time). Moving, GAMG still takes 800-1000 iterations to reach
# 1e-7 (PIMPLE in v1912 uses the Final solver at the last corrector of every outer iteration);
# at 1e-6 the run is 2.1 x faster (14 against 29 CPU s per simulated ms at 65 ms) and the
# chamber pressure and the flow force change by 0.015 % and 0.5 %.
P_RGH_AT_REST = "solver PCG; preconditioner DIC; tolerance 1e-7; relTol 0.05;"
P_RGH_MOVING = (
    "solver GAMG; tolerance 1e-6; relTol 0.05; smoother DICGaussSeidel; nPreSweeps 0; nPostSweeps 2; "
    "cacheAgglomeration on; agglomerator faceAreaPair; nCellsInCoarsestLevel 10; mergeLevels 1;"
)


FV_SCHEMES = """ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; grad(U) cellLimited Gauss linear 1; }
divSchemes
{
    default none;
    div(rhoPhi,U) Gauss linearUpwind grad(U);
    div(phi,alpha) Gauss vanLeer;
    div(phirb,alpha) Gauss linear;
    div(rhoPhi,K) Gauss upwind;
    div(rhoPhi,T) Gauss upwind;
    div(phi,thermo:rho.water) Gauss linear;
    div(phi,thermo:rho.air) Gauss linear;
    div(((rho*nuEff)*dev2(T(grad(U))))) Gauss linear;
    div((phi+meshPhi),p) Gauss upwind;
    div(phi,p) Gauss upwind;
    div((muEff*dev2(T(grad(U))))) Gauss linear;
    div(rhoPhi,k) Gauss upwind;
    div(rhoPhi,epsilon) Gauss upwind;
}
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
wallDist { method meshWave; }
"""

FV_SOLUTION = """solvers
{
    "alpha.water.*" { nAlphaCorr 1; nAlphaSubCycles 1; cAlpha 1; }
    "rho.*" { solver PCG; preconditioner DIC; tolerance 1e-8; relTol 0; }
    p_rgh { %(p_rgh)s }
    p_rghFinal { $p_rgh; relTol 0; }
    "pcorr.*" { solver PCG; preconditioner DIC; tolerance 1e-5; relTol 0; }
    "(U|k|epsilon|T)" { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-8; relTol 0.1; }
    "(U|k|epsilon|T)Final" { $U; tolerance 1e-8; relTol 0; }
}
PIMPLE
{
    momentumPredictor no;
    nOuterCorrectors 2;
    nCorrectors 2;
    nNonOrthogonalCorrectors 0;
    correctPhi yes;
    checkMeshCourantNo no;
    moveMeshOuterCorrectors no;
    transonic false;
}
"""


def write_mesh_dictionaries(
    config: LaunchConfig,
    case: Path,
    resolution: str = "coarse",
    *,
    far_lengths: float = 3.0,
    far_radii: float = 10.0,
) -> WedgeGeometry:
    """Write ``system/blockMeshDict`` (and the folders of a case) for ``config``; the water
    domain reaches ``far_lengths`` tube lengths past the muzzle and ``far_radii`` robot
    diameters out (see :meth:`WedgeGeometry.from_config`)."""
    geometry = WedgeGeometry.from_config(config, far_lengths=far_lengths, far_radii=far_radii)
    (case / "system").mkdir(parents=True, exist_ok=True)
    (case / "constant").mkdir(parents=True, exist_ok=True)
    (case / "system" / "blockMeshDict").write_text(block_mesh_dict(geometry, resolution), encoding="utf-8")
    return geometry
