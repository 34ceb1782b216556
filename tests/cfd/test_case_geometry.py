"""CFD case generation, checked without OpenFOAM (issue 4, in progress): mesh geometry from the config."""

import itertools
import math
import re

import pytest

import pneulaunch
from pneulaunch.cfd.case import WEDGE_ANGLE_DEG, WedgeGeometry, block_mesh_dict, wedge_mass


@pytest.fixture(scope="module")
def config():
    return pneulaunch.load_config(preset="minirobot")


def test_geometry_matches_the_config(config):
    g = WedgeGeometry.from_config(config)
    bore_area = math.pi * g.r_bore**2
    assert -g.x_breech * bore_area == pytest.approx(config.tube.dead_volume)  # chamber = dead volume
    assert g.x_muzzle - g.x_tail == pytest.approx(config.tube.length)
    assert g.x_head - g.x_tail == pytest.approx(config.robot.length)
    assert 2 * (g.r_bore - g.r_robot) == pytest.approx(config.tube.diameter - config.robot.diameter)
    assert g.r_robot < g.r_ami < g.r_bore < g.r_far
    assert g.x_far - g.x_muzzle >= config.tube.length  # room to leave the tube by a tube length


def test_wedge_mass_is_the_wedge_share():
    assert wedge_mass(3.3) == pytest.approx(3.3 * 5 / 360)
    assert WEDGE_ANGLE_DEG == 5.0


@pytest.mark.parametrize("resolution", ["coarse", "medium", "fine"])
def test_block_mesh_dict_is_consistent(config, resolution):
    text = block_mesh_dict(WedgeGeometry.from_config(config), resolution)
    vertices = re.search(r"vertices\n\((.*?)\n\);", text, re.S).group(1).strip().splitlines()
    hexes = re.findall(r"hex \(([\d ]+)\) (\w+) \((\d+) (\d+) (\d+)\)", text)
    assert len(hexes) == 12  # 7 column blocks (no core beside the robot), 5 outer
    assert {zone for *_, zone, _, _, _ in [(h[0], h[1], h[2], h[3], h[4]) for h in hexes]} <= {
        "column",
        "outer",
    }
    indices = {int(i) for h in hexes for i in h[0].split()}
    assert indices == set(range(len(vertices)))  # every vertex used, none missing
    for name in (
        "breech",
        "body",
        "amiColumn",
        "amiOuter",
        "tubeWall",
        "muzzleWall",
        "outlet",
        "front",
        "back",
    ):
        assert f"    {name}\n" in text
    assert "neighbourPatch amiOuter" in text and "neighbourPatch amiColumn" in text
    # the wedge: every off-axis vertex sits at +-2.5 degrees
    for line in vertices:
        _x, y, z = map(float, line.strip("() ").split())
        if y > 0:
            assert abs(math.degrees(math.atan2(abs(z), y)) - 2.5) < 1e-6


def test_finer_means_more_cells(config):
    g = WedgeGeometry.from_config(config)

    def cells(resolution: str) -> int:
        hexes = re.findall(r"\((\d+) (\d+) 1\)", block_mesh_dict(g, resolution))
        return sum(int(a) * int(b) for a, b in hexes)

    assert cells("coarse") < cells("medium") < cells("fine")


def test_write_case_writes_a_complete_case(config, tmp_path):
    """Every dictionary exists and parses (foamlib), tables follow the lumped model."""
    pytest.importorskip("foamlib")
    from foamlib import FoamFile

    from pneulaunch.cfd.case import write_case

    lumped = pneulaunch.simulate(config)
    info = write_case(config, tmp_path / "case", turbulence="realizableKE", lumped=lumped)
    case = info.path
    for name in (
        "alpha.water",
        "p_rgh",
        "p",
        "T",
        "T.air",
        "T.water",
        "U",
        "pointDisplacement",
        "k",
        "epsilon",
        "nut",
        "alphat",
    ):
        assert (case / "0" / name).exists(), name
    for name in (
        "controlDict",
        "fvSchemes",
        "fvSolution",
        "topoSetDict",
        "setFieldsDict",
        "blockMeshDict",
        "meshModifiers",
    ):
        assert (case / "system" / name).exists(), name
    assert (case / "Allrun").stat().st_mode & 0o111
    control = FoamFile(case / "system" / "controlDict")
    assert control["application"] == "compressibleInterDyMFoam"
    assert control["endTime"] == pytest.approx(1.15 * lumped.summary["exit_time_s"], rel=1e-4)
    turbulence = FoamFile(case / "constant" / "turbulenceProperties")
    assert turbulence["RAS"]["RASModel"] == "realizableKE"
    p_rgh = FoamFile(case / "0" / "p_rgh")
    assert p_rgh["internalField"] == pytest.approx(config.environment.muzzle_pressure)
    assert p_rgh["boundaryField"]["outlet"]["value"] == pytest.approx(config.environment.muzzle_pressure)
    # the breech inflow is the lumped valve flow times the wedge share
    u = FoamFile(case / "0" / "U")
    flow = u["boundaryField"]["breech"]["massFlowRate"]
    table = flow[1] if isinstance(flow, tuple | list) and flow[0] == "table" else flow
    times = [row[0] for row in table]
    assert all(b > a for a, b in itertools.pairwise(times))  # monotonic table
    peak = max(row[1] for row in table)
    assert peak == pytest.approx(max(lumped["valve_mass_flow"]) * 5 / 360, rel=1e-3)
    assert info.choked_until is None  # the minirobot's valve stays choked


def test_coupled_motion_uses_the_wedge_mass(config, tmp_path):
    pytest.importorskip("foamlib")
    from foamlib import FoamFile

    from pneulaunch.cfd.case import write_case

    info = write_case(config, tmp_path / "coupled", motion="coupled")
    body = FoamFile(info.path / "0" / "pointDisplacement")["boundaryField"]["body"]
    assert body["type"] == "sixDoFRigidBodyDisplacement"
    assert body["mass"] == pytest.approx(wedge_mass(config.robot.mass))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"resolution": "huge"}, "resolution"),
        ({"turbulence": "kOmega"}, "turbulence"),
        ({"motion": "free"}, "motion"),
    ],
)
def test_bad_options(config, tmp_path, kwargs, message):
    from pneulaunch.cfd.case import write_case

    with pytest.raises(ValueError, match=message):
        write_case(config, tmp_path / "x", **kwargs)
