"""The shared assumptions as options (issue 24 item 7): the orifice jet inlet, cells across the
gap and a tube-end muzzle; checked against closed forms and the mesh's own vertices."""

import math
import re

import numpy as np
import pytest

import pneulaunch
from pneulaunch.cfd.dictionaries import block_mesh_dict
from pneulaunch.cfd.geometry import WEDGE_SHARE, CaseShape, WedgeGeometry
from pneulaunch.cfd.inlet import JetInlet, orifice_radius, orifice_thrust, throat_state
from pneulaunch.physics.gas import get_gas

AIR = get_gas("air")


@pytest.fixture(scope="module")
def config():
    return pneulaunch.load_config(preset="minirobot")


def _patches(text: str) -> tuple[np.ndarray, dict[str, list[list[int]]]]:
    """The vertices of a blockMeshDict and the faces of each patch."""
    block = re.search(r"vertices\n\((.*?)\n\);", text, re.S).group(1)
    points = np.array([list(map(float, line.strip("() ").split())) for line in block.strip().splitlines()])
    patches = {}
    for name, faces in re.findall(
        r"    (\w+)\n    \{\n        type \w+;\n        faces\n        \((.*?)\);", text, re.S
    ):
        patches[name] = [list(map(int, f)) for f in re.findall(r"\((\d+) (\d+) (\d+) (\d+)\)", faces)]
    return points, patches


def _area(points: np.ndarray, faces: list[list[int]]) -> float:
    """The summed area of planar quads (two triangles each)."""
    total = 0.0
    for a, b, c, d in faces:
        pa, pb, pc, pd = points[[a, b, c, d]]
        total += 0.5 * np.linalg.norm(np.cross(pc - pa, pd - pb))
    return total


def test_the_orifice_inlet_carries_the_throats_state():
    """Through the vena contracta at full opening the face state is the throat's: T* = 2 T0 /
    (kappa + 1), u* = sqrt(kappa R T*), p* = 0.5283 p0 for air; it passes the mass flow
    (p u A / (R T) = m_dot) with the cylinder's total enthalpy (cp T* + u*^2 / 2 = cp T0). A
    smaller flow (the valve opening) keeps its mass flow at a face pressure not below the
    chamber's."""
    p0, t0, kappa, area = 2e6, 293.15, AIR.kappa, 6e-5
    flux = math.sqrt(kappa / (AIR.R * t0)) * (2 / (kappa + 1)) ** ((kappa + 1) / (2 * (kappa - 1)))
    flow = np.array([area * p0 * flux, 0.8 * area * p0 * flux, 0.01 * area * p0 * flux])
    pressure, velocity, temperature = throat_state(flow, t0, 4e5, area, kappa, AIR.R)
    assert pressure[0] == pytest.approx(0.52828 * p0, rel=1e-4)
    assert temperature == pytest.approx(2 * t0 / (kappa + 1), rel=1e-14)
    assert velocity[:2] == pytest.approx(math.sqrt(kappa * AIR.R * temperature), rel=1e-12)
    assert pressure[2] == 4e5 and velocity[2] < velocity[0]  # raised to the chamber's
    assert pressure * velocity * area / (AIR.R * temperature) == pytest.approx(flow, rel=1e-12)
    assert AIR.cp * temperature + velocity[0] ** 2 / 2 == pytest.approx(AIR.cp * t0, rel=1e-12)


def test_the_orifice_thrust_into_vacuum_is_the_textbook_one():
    """A choked orifice into vacuum pushes (kappa + 1) p* A* = 1.268 p0 A* for air (Anderson,
    Modern Compressible Flow), with A* the area that passes the choked mass flow; at the
    throat's own pressure the thrust is the momentum flux m_dot u* alone."""
    p0, t0, kappa = 2e6, 293.15, 1.4
    area = 1e-4
    flux = math.sqrt(kappa / (AIR.R * t0)) * (2 / (kappa + 1)) ** ((kappa + 1) / (2 * (kappa - 1)))
    flow = area * p0 * flux
    assert orifice_thrust(flow, p0, t0, 0.0, kappa, AIR.R) == pytest.approx(1.2679 * p0 * area, rel=1e-4)
    p_star = p0 * (2 / (kappa + 1)) ** (kappa / (kappa - 1))
    u_star = math.sqrt(kappa * AIR.R * 2 * t0 / (kappa + 1))
    assert orifice_thrust(flow, p0, t0, p_star, kappa, AIR.R) == pytest.approx(flow * u_star, rel=1e-12)


def test_the_jet_momentum_is_the_real_orifices_but_while_it_opens(config):
    """The orifice inlet's impulse on the minirobot is the real orifice's within 5 % (it differs
    only while the valve opens, the same flow then crossing the whole disc); the face
    temperature is the sonic one, below the cylinder's."""
    result = pneulaunch.simulate(config)
    area = math.pi * orifice_radius(config.valve.area, config.valve.discharge_coefficient) ** 2
    assert area == pytest.approx(config.valve.discharge_coefficient * config.valve.area)
    jet = JetInlet(area, AIR.R, AIR.kappa)
    assert jet.momentum_ratio(result) == pytest.approx(1.0, abs=0.05)
    _, _, temperature = jet.face_state(result)
    assert temperature == pytest.approx(2 * result["cylinder_temperature"] / (AIR.kappa + 1))


def test_the_orifice_inlet_has_the_effective_area(config):
    """With the orifice inlet the breech patch is the disc of C_d A (its wedge share, from the
    mesh's own vertices) and breechWall the rest of the bore; the bore inlet has no breechWall."""
    shape = CaseShape(inlet="orifice")
    g = WedgeGeometry.from_config(config, shape=shape)
    points, patches = _patches(block_mesh_dict(g, "coarse"))
    inlet = _area(points, patches["breech"])
    assert inlet == pytest.approx(
        WEDGE_SHARE * config.valve.discharge_coefficient * config.valve.area, rel=1e-8
    )
    bore = WEDGE_SHARE * math.pi * g.r_bore**2
    assert inlet + _area(points, patches["breechWall"]) == pytest.approx(bore, rel=1e-8)
    points, patches = _patches(block_mesh_dict(WedgeGeometry.from_config(config), "coarse"))
    assert "breechWall" not in patches
    assert _area(points, patches["breech"]) == pytest.approx(bore, rel=1e-8)


def test_the_tube_end_muzzle_has_a_lip_and_water_around_the_tube(config):
    """A tube-end muzzle: the wall's end (an annulus bore to outer radius) and the tube's
    outside are walls, and open water surrounds the tube behind the muzzle."""
    shape = CaseShape(muzzle="tube-end")
    g = WedgeGeometry.from_config(config, shape=shape)
    assert g.r_outer == pytest.approx(g.r_bore + 0.1 * config.tube.diameter)
    points, patches = _patches(block_mesh_dict(g, "coarse"))
    walls = patches["muzzleWall"]
    lip = [f for f in walls if np.allclose(points[f, 0], g.x_muzzle)]
    outside = [f for f in walls if not np.allclose(points[f, 0], g.x_muzzle)]
    assert _area(points, lip) == pytest.approx(WEDGE_SHARE * math.pi * (g.r_outer**2 - g.r_bore**2), rel=1e-8)
    assert np.allclose(np.hypot(points[np.ravel(outside), 1], points[np.ravel(outside), 2]), g.r_outer)
    assert min(points[np.ravel(outside), 0]) == pytest.approx(g.x_back)
    flat = WedgeGeometry.from_config(config, shape=CaseShape(tube_wall=0.004, muzzle="tube-end"))
    assert flat.r_outer == pytest.approx(g.r_bore + 0.004)


@pytest.mark.parametrize("cells", [1, 4, 16])
def test_the_gap_has_the_cells_asked_for(config, cells):
    g = WedgeGeometry.from_config(config, shape=CaseShape(gap_cells=cells))
    text = block_mesh_dict(g, "coarse")
    radial = [int(n) for n in re.findall(r"hex \([\d ]+\) (?:rear|beside|front) \(\d+ (\d+) 1\)", text)]
    assert radial.count(cells) >= 4  # the strip of each of the column's four segments


def test_bad_shapes_are_refused_in_one_line(config, tmp_path):
    from pneulaunch.cfd.case import write_case

    for kwargs, field in (
        ({"gap_cells": 0}, "gap_cells"),
        ({"inlet": "nozzle"}, "inlet"),
        ({"muzzle": "cap"}, "muzzle"),
    ):
        with pytest.raises(ValueError, match=f"^{field}: must be"):
            CaseShape(**kwargs)
    sealed = pneulaunch.load_config(preset="minirobot", overrides=["robot.tail_seal=true"])
    with pytest.raises(ValueError, match=r"^gap_cells: .*robot\.tail_seal = false"):
        write_case(sealed, tmp_path / "case", shape=CaseShape(gap_cells=4))


def test_the_orifice_case_lets_the_throat_state_in(config, tmp_path):
    """The written case: the breech's temperature table is the sonic one, below the cylinder's,
    its pressure a table at the throat's, and the metadata names the shape and the jet's
    momentum ratio."""
    from pneulaunch.cfd.case import write_case
    from pneulaunch.cfd.fields import read_table
    from pneulaunch.cfd.metadata import CaseMetadata

    write_case(config, tmp_path / "jet", shape=CaseShape(inlet="orifice"))
    times, temperature = read_table(tmp_path / "jet" / "0" / "T", "breech").T
    result = pneulaunch.simulate(config)
    assert temperature.min() < np.interp(times, result["time"], result["cylinder_temperature"]).min() - 20.0
    meta = CaseMetadata.read(tmp_path / "jet")
    assert (meta.inlet, meta.muzzle, meta.gap_cells) == ("orifice", "wall", 1)
    assert meta.inlet_radius == pytest.approx(
        orifice_radius(config.valve.area, config.valve.discharge_coefficient)
    )
    assert meta.inlet_momentum_ratio == pytest.approx(1.0, abs=0.05)
    times, pressure = read_table(tmp_path / "jet" / "0" / "p_rgh", "breech").T
    assert 0.98 * 0.5283 * config.cylinder.pressure < pressure.max() < 0.5283 * config.cylinder.pressure


@pytest.mark.parametrize(
    "options",
    [["--inlet", "orifice"], ["--muzzle", "tube-end", "--tube-wall", "4 mm"], ["--gap-cells", "4"]],
    ids=["orifice", "tube-end", "gap-cells"],
)
def test_each_shape_meshes_and_checks_with_openfoam(tmp_path, options):
    """`cfd setup` with each shape option writes a mesh that blockMesh builds and checkMesh
    passes, with the patches the shape asks for."""
    import subprocess

    from typer.testing import CliRunner

    from pneulaunch.cfd.run import environment, openfoam_available
    from pneulaunch.cli import app

    if not openfoam_available():
        pytest.skip("OpenFOAM is not installed")
    case = tmp_path / "case"
    result = CliRunner().invoke(app, ["cfd", "setup", "--case", str(case), *options])
    assert result.exit_code == 0, result.output
    assert ("experimental" in result.output) == ("orifice" in options)
    for tool in ("blockMesh", "checkMesh"):
        run = subprocess.run([tool], cwd=case, capture_output=True, text=True, check=False, env=environment())
        assert run.returncode == 0, run.stdout[-2000:]
    assert "Mesh OK." in run.stdout
    boundary = (case / "constant" / "polyMesh" / "boundary").read_text()
    assert ("breechWall" in boundary) == ("orifice" in options)
