"""CFD case generation, checked without OpenFOAM: mesh geometry, motion stages and tables from the config."""

import itertools
import math
import re

import numpy as np
import pytest

import pneulaunch
from pneulaunch.cfd.dictionaries import DYNAMIC_MESH, MOTION_ZONES, MOVING_MESH, block_mesh_dict, motion_zones
from pneulaunch.cfd.fields import read_table
from pneulaunch.cfd.geometry import RESOLUTIONS, WEDGE_ANGLE_DEG, WEDGE_SHARE, WedgeGeometry, wedge_mass
from pneulaunch.parameters import ambient_pressure, friction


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
    assert g.r_robot < g.r_bore < g.r_far
    assert g.x_far - g.x_muzzle >= config.tube.length  # room to leave the tube by a tube length


def test_the_wedge_share_is_the_chord_meshs_own(config):
    """The cross-section of the block under the robot, from blockMeshDict's own vertices (a
    triangle: the axis and the two vertices at the robot radius), is WEDGE_SHARE of the
    robot's circle: sin(5 deg) / (2 pi), not the arc's 5/360 (0.127 % larger)."""
    text = block_mesh_dict(WedgeGeometry.from_config(config), "coarse")
    points = [
        tuple(map(float, line.strip("() ").split()))
        for line in re.search(r"vertices\n\((.*?)\n\);", text, re.S).group(1).strip().splitlines()
    ]
    r = WedgeGeometry.from_config(config).r_robot
    at_radius = [(y, z) for x, y, z in points if x == 0.0 and math.isclose(math.hypot(y, z), r, rel_tol=1e-9)]
    (y1, z1), (y2, z2) = sorted(set(at_radius), key=lambda p: p[1])
    triangle = 0.5 * abs(y1 * z2 - y2 * z1)
    assert triangle / (math.pi * r**2) == pytest.approx(WEDGE_SHARE, rel=1e-8)
    assert WEDGE_SHARE == pytest.approx(math.sin(math.radians(WEDGE_ANGLE_DEG)) / (2 * math.pi), rel=1e-15)
    assert WEDGE_SHARE / (5 / 360) == pytest.approx(0.998731, abs=1e-6)
    assert wedge_mass(3.3) == pytest.approx(3.3 * WEDGE_SHARE)


def test_openfoams_gas_constant_is_matched_by_the_molar_weight():
    from pneulaunch.cfd.constant import OPENFOAM_UNIVERSAL_GAS_CONSTANT, openfoam_molar_weight
    from pneulaunch.physics.gas import get_gas

    air = get_gas("air")
    assert OPENFOAM_UNIVERSAL_GAS_CONSTANT / openfoam_molar_weight(air.molar_mass) == pytest.approx(
        air.R, rel=1e-14
    )


def test_each_stage_step_keeps_the_density_change_per_step(config):
    """The largest steps: the defaults, capped where the lumped chamber's density changes fast
    (the breech inflow lags the density by a step)."""
    from pneulaunch.cfd.dictionaries import MAX_DELTA_T_AT_REST, MAX_DELTA_T_MOVING
    from pneulaunch.cfd.steps import largest_steps as _largest_steps
    from pneulaunch.simulation import simulate

    result = simulate(config)
    start = result.summary["start_time_s"]
    at_rest, moving = _largest_steps(result, start, MAX_DELTA_T_MOVING, 2e-3)
    t = result["time"]
    rate = np.abs(np.gradient(np.log(result["tube_gas_mass"] / result["tube_gas_volume"]), t))
    assert at_rest == pytest.approx(min(MAX_DELTA_T_AT_REST, 2e-3 / rate[t <= start].max()))
    assert moving == pytest.approx(min(MAX_DELTA_T_MOVING, 2e-3 / rate[t > start].max()))
    assert at_rest * rate[t <= start].max() <= 2e-3 * (1 + 1e-12)
    assert _largest_steps(result, 0.0, 1e-4, 0.5)[1] == 1e-4  # a loose cap leaves the default


@pytest.mark.parametrize("resolution", ["coarse", "medium", "fine"])
def test_block_mesh_dict_is_consistent(config, resolution):
    text = block_mesh_dict(WedgeGeometry.from_config(config), resolution)
    vertices = re.search(r"vertices\n\((.*?)\n\);", text, re.S).group(1).strip().splitlines()
    hexes = re.findall(r"hex \(([\d ]+)\) (\w+) \((\d+) (\d+) (\d+)\)", text)
    assert len(hexes) == 8  # 7 column blocks (no core beside the robot), the open water
    # the moving column's three motion regions (see DYNAMIC_MESH) and the static open water
    assert {h[1] for h in hexes} == {"rear", "beside", "front", "outer"}
    indices = {int(i) for h in hexes for i in h[0].split()}
    assert indices == set(range(len(vertices)))  # every vertex used, none missing
    for name in (
        "breech",
        "body",
        "couple1",
        "couple2",
        "muzzleWall",
        "outlet",
        "front",
        "back",
    ):
        assert f"    {name}\n" in text
    # the column's outer faces (couple1, the whole length) and the open water's inner faces
    # beyond the muzzle (couple2) become a cyclicACMI pair in createBaffles
    assert "tubeWall" not in text
    # the wedge: every off-axis vertex sits at +-2.5 degrees
    for line in vertices:
        _x, y, z = map(float, line.strip("() ").split())
        if y > 0:
            assert abs(math.degrees(math.atan2(abs(z), y)) - 2.5) < 1e-6


def test_motion_regions_are_bounded_by_the_four_cross_sections(config):
    """Each motion region (cellZone) names two of the face zones topoSet makes, and each face
    zone's box is a thin slab at its station that stops at the bore radius."""
    foamlib = pytest.importorskip("foamlib")
    regions = foamlib.FoamFile.loads(DYNAMIC_MESH % MOVING_MESH)["displacementLayeredMotionCoeffs"]["regions"]
    assert set(regions) == {"rear", "beside", "front"}
    bounds = {name: list(region["boundaryField"]) for name, region in regions.items()}
    assert bounds == {
        "rear": ["breechFaces", "tailFaces"],  # the breech stays, the tail follows the robot
        "beside": ["tailFaces", "headFaces"],
        "front": ["headFaces", "farFaces"],
    }
    assert regions["rear"]["boundaryField"]["breechFaces"]["type"] == "fixedValue"
    assert regions["front"]["boundaryField"]["farFaces"]["type"] == "fixedValue"
    assert regions["beside"]["interpolationScheme"] == "oneSided"  # rigid with the robot
    g = WedgeGeometry.from_config(config)
    boxes = re.findall(r"name (\w+); type faceSet; action new; source boxToFace; box \(([^)]*)\) \(([^)]*)\)",
                       motion_zones(g))  # fmt: skip
    assert [name for name, *_ in boxes] == list(MOTION_ZONES)
    for (name, low, high), x in zip(boxes, (g.x_breech, g.x_tail, g.x_head, g.x_far), strict=True):
        (x0, _, _), (x1, y1, _) = map(float, low.split()), map(float, high.split())
        assert x0 < x < x1 and x1 - x0 < 0.1 * min(dx for dx, _ in RESOLUTIONS.values()), name
        strip_centre = 0.5 * (g.r_robot + g.r_bore) * math.cos(math.radians(2.5))
        assert strip_centre < y1 < g.r_bore  # the gap's face is in, the open water's is not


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
    info = write_case(
        config, tmp_path / "case", turbulence="realizableKE", motion="prescribed", lumped=lumped
    )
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
        "topoSetDict.motion",
        "createBafflesDict",
    ):
        assert (case / "system" / name).exists(), name
    assert (case / "Allrun").stat().st_mode & 0o111
    control = FoamFile(case / "system" / "controlDict")
    assert control["application"] == "compressibleInterDyMFoam"
    # the first stage (robot at rest, PCG pressure solver) ends where the lumped robot starts
    assert control["endTime"] == pytest.approx(lumped.summary["start_time_s"])
    # the default stop: the exit (tail at the muzzle)
    assert info.stop_displacement == pytest.approx(config.tube.length)
    assert info.end_time == pytest.approx(lumped.summary["exit_time_s"], rel=1e-6)
    assert FoamFile(case / "system" / "fvSolution")["solvers"]["p_rgh"]["solver"] == "PCG"
    allrun = (case / "Allrun").read_text()
    assert "-entry solvers/p_rgh" in allrun and "GAMG" in allrun  # the second stage's solver
    turbulence = FoamFile(case / "constant" / "turbulenceProperties")
    assert turbulence["RAS"]["RASModel"] == "realizableKE"
    p_rgh = FoamFile(case / "0" / "p_rgh")
    assert p_rgh["internalField"] == pytest.approx(ambient_pressure(config))
    assert p_rgh["boundaryField"]["outlet"]["value"] == pytest.approx(ambient_pressure(config))
    # the breech inflow is the lumped valve flow times the wedge share
    table = read_table(case / "0" / "U", "breech")
    assert len(table) > 300
    assert all(b > a for a, b in itertools.pairwise(table[:, 0]))  # monotonic table
    assert table[:, 1].max() == pytest.approx(max(lumped["valve_mass_flow"]) * WEDGE_SHARE, rel=1e-3)
    assert read_table(case / "0" / "T", "breech")[0, 1] == pytest.approx(config.cylinder.temperature)
    assert info.choked_until is None  # the minirobot's valve stays choked


def test_coupled_motion_holds_then_frees_the_wedge_mass_with_friction(config, tmp_path):
    pytest.importorskip("foamlib")
    from foamlib import FoamFile

    from pneulaunch.cfd.case import write_case
    from pneulaunch.cfd.dictionaries import FRICTION_ANCHOR

    lumped = pneulaunch.simulate(config)
    info = write_case(config, tmp_path / "coupled", motion="coupled", lumped=lumped)
    # first stage: held (OpenFOAM's 6-DOF body has no static friction) until breakaway
    held = FoamFile(info.path / "0" / "pointDisplacement")["boundaryField"]["body"]
    assert held["type"] == "uniformFixedValue"
    assert info.hold_until == pytest.approx(lumped.summary["start_time_s"])
    control = FoamFile(info.path / "system" / "controlDict")
    assert control["endTime"] == pytest.approx(info.hold_until)
    written = info.hold_until / control["writeInterval"]
    assert written == pytest.approx(round(written), abs=1e-9)  # breakaway is a written time
    # second stage: 6-DOF with the wedge's mass and the running friction as a constant pull
    body = FoamFile(info.path / "system" / "bodyMotion")
    assert body["type"] == "sixDoFRigidBodyDisplacement"
    assert body["mass"] == pytest.approx(wedge_mass(config.robot.mass))
    spring = body["restraints"]["friction"]
    length = spring["refAttachmentPt"][0] - spring["anchor"][0]
    assert length == pytest.approx(FRICTION_ANCHOR)
    pull = friction(config)
    assert spring["stiffness"] * length == pytest.approx(wedge_mass(pull), rel=1e-6)
    # over a 1 m launch the pull changes by at most 0.01 %
    assert 1.0 / length <= 1e-4
    # the run stops when the tail is `past` beyond the muzzle; endTime leaves a margin
    assert info.stop_displacement == pytest.approx(config.tube.length)  # the exit, by default
    assert info.end_time > lumped.summary["exit_time_s"]
    allrun = (info.path / "Allrun").read_text()
    assert "foamDictionary -entry boundaryField/body" in allrun and "bodyMotion" in allrun


def test_prescribed_motion_runs_on_past_the_muzzle(config, tmp_path):
    from pneulaunch.cfd.case import write_case

    lumped = pneulaunch.simulate(config)
    info = write_case(config, tmp_path / "prescribed", motion="prescribed", lumped=lumped, past=0.2)
    t, x = read_table(info.path / "0" / "pointDisplacement", "body").T
    # at the exit velocity until the tail is 0.2 m past the muzzle, where the run ends
    assert info.end_time == pytest.approx(
        lumped.summary["exit_time_s"] + 0.2 / lumped.summary["exit_velocity_m_s"], rel=1e-6
    )
    assert np.interp(info.end_time, t, x) == pytest.approx(config.tube.length + 0.2, rel=1e-4)
    assert np.all(np.diff(x) >= 0)


@pytest.mark.parametrize("motion", ["prescribed", "coupled"])
def test_every_dictionary_parses(config, tmp_path, monkeypatch, motion):
    """foamlib reads every file of the case whole (tables cut to 20 rows: foamlib takes about
    a minute for 400 rows of a vector table, which OpenFOAM reads at once)."""
    foamlib = pytest.importorskip("foamlib")
    import pneulaunch.cfd.fields as fields_module
    from pneulaunch.cfd.case import write_case

    monkeypatch.setattr(fields_module, "TABLE_POINTS", 20)
    info = write_case(config, tmp_path / motion, turbulence="realizableKE", motion=motion)
    files = [f for folder in ("0", "constant", "system") for f in (info.path / folder).iterdir()]
    assert len(files) > 25
    for path in files:
        parsed = foamlib.FoamFile(path).as_dict()
        assert parsed, path.name
    # the fast reader gets the rows foamlib gets
    table = foamlib.FoamFile(info.path / "0" / "U")["boundaryField"]["breech"]["massFlowRate"][1]
    assert np.allclose(table, read_table(info.path / "0" / "U", "breech")) and len(table) <= 25
    if motion == "prescribed":
        body = foamlib.FoamFile(info.path / "0" / "pointDisplacement")["boundaryField"]["body"]
        rows = [(t, x[0]) for t, x in body["uniformValue"][1]]
        assert np.allclose(rows, read_table(info.path / "0" / "pointDisplacement", "body"))


def test_write_interval_divides_the_run():
    from pneulaunch.cfd.dictionaries import WRITE_INTERVAL, write_interval

    for duration in (0.0041800179, 0.2, 0.31235638, 1e-4):
        interval = write_interval(duration)
        assert interval <= WRITE_INTERVAL * (1 + 1e-12)
        assert duration / interval == pytest.approx(round(duration / interval), abs=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"resolution": "huge"}, "resolution"),
        ({"turbulence": "kOmega"}, "turbulence"),
        ({"motion": "free"}, "motion"),
        ({"past": -0.1}, "past"),
    ],
)
def test_bad_options(config, tmp_path, kwargs, message):
    from pneulaunch.cfd.case import write_case

    with pytest.raises(ValueError, match=message):
        write_case(config, tmp_path / "x", **kwargs)


def test_the_water_domain_must_leave_room_for_the_travel(config, tmp_path):
    """The water ahead is squeezed as the robot travels: a far field too short for the robot
    to go `past` beyond the muzzle is refused with a one-line error (exit code 2)."""
    from typer.testing import CliRunner

    from pneulaunch.cfd.case import write_case
    from pneulaunch.cli import app

    with pytest.raises(ValueError, match=r"far_lengths: .* must be > 1.11 tube lengths"):
        write_case(config, tmp_path / "short", far_lengths=1.0, past=0.1)
    info = write_case(config, tmp_path / "ok", far_lengths=1.5, far_radii=6.0)
    assert info.geometry.x_far == pytest.approx(2.5 * config.tube.length)
    assert info.geometry.r_far == pytest.approx(6.0 * config.robot.diameter)
    result = CliRunner().invoke(app, ["cfd", "setup", "--case", str(tmp_path / "cli"), "--far-radii", "1"])
    assert result.exit_code == 2 and "far_radii" in result.output and "Traceback" not in result.output


def test_setup_refuses_a_folder_with_an_earlier_run_unless_forced(config, tmp_path):
    """A new case must not resume from another case's written times (issue 10)."""
    from typer.testing import CliRunner

    from pneulaunch.cli import app

    runner = CliRunner()
    case = tmp_path / "c"
    assert runner.invoke(app, ["cfd", "setup", "--case", str(case)]).exit_code == 0
    (case / "0.003").mkdir()  # what an earlier run leaves
    (case / "log.compressibleInterDyMFoam").write_text("Time = 0.003\n")
    again = runner.invoke(app, ["cfd", "setup", "--case", str(case), "--set", "environment.depth=30 m"])
    assert again.exit_code == 2
    assert "holds an earlier run (0.003, log.compressibleInterDyMFoam)" in again.output
    forced = runner.invoke(
        app, ["cfd", "setup", "--case", str(case), "--force", "--set", "environment.depth=30 m"]
    )
    assert forced.exit_code == 0, forced.output
    assert not (case / "0.003").exists() and not (case / "log.compressibleInterDyMFoam").exists()
    assert pneulaunch.load_config(case / "pneulaunch-config.toml").environment.depth == 30.0


@pytest.mark.parametrize("tail_seal", [True, False])
def test_the_tail_seal_is_part_of_the_body_and_only_there_with_robot_tail_seal(tmp_path, tail_seal):
    """robot.tail_seal chooses the CFD's robot as it chooses the lumped model's: with a seal
    ring, a baffle across the gap at the tail whose two sides join the `body` patch (the 6-DOF
    body sums the forces over its own patch only, so the seal's force must be on it), and a
    `sealForce` record of it; without, no baffle: the gap is open to the water."""
    foamlib = pytest.importorskip("foamlib")
    from pneulaunch.cfd.case import write_case

    config = pneulaunch.load_config(
        preset="minirobot", overrides=[f"robot.tail_seal={str(tail_seal).lower()}"]
    )
    info = write_case(config, tmp_path / "case")
    baffles = foamlib.FoamFile(info.path / "system" / "createBafflesDict")["baffles"]
    assert ("seal" in baffles) is tail_seal
    if tail_seal:
        sides = baffles["seal"]["patches"]
        assert sides["master"]["name"] == sides["slave"]["name"] == "body"
    functions = foamlib.FoamFile(info.path / "system" / "controlDict")["functions"]
    assert ("sealForce" in functions) is tail_seal
    if tail_seal:
        # the bins are narrower than half the gap: the seal's faces are alone in the last one
        g = info.geometry
        width = g.r_bore / functions["sealForce"]["binData"]["nBin"]
        assert width < 0.5 * (g.r_bore - g.r_robot)


def test_the_run_starts_on_a_static_mesh_while_the_robot_is_at_rest(config, tmp_path):
    """Nothing moves before breakaway, so the motion solver is not run (cfd run switches)."""
    foamlib = pytest.importorskip("foamlib")
    from pneulaunch.cfd.case import write_case
    from pneulaunch.cfd.dictionaries import STATIC_MESH

    info = write_case(config, tmp_path / "case")
    assert foamlib.FoamFile(info.path / "constant" / "dynamicMeshDict")["dynamicFvMesh"] == STATIC_MESH
    allrun = (info.path / "Allrun").read_text()
    assert f"-set {MOVING_MESH} constant/dynamicMeshDict" in allrun


def test_the_coupling_relaxation_keeps_a_light_robot_stable():
    """The explicit 6-DOF coupling's error recursion (cfd/motion.py): without relaxation it
    grows once the water pushed weighs more than twice the robot; the chosen relaxation keeps
    its spectral radius at 0.8, and the minirobot (r = 1.05) needs none."""
    from pneulaunch.cfd.motion import MOTION_UPDATES_PER_STEP, coupling_radius, coupling_relaxation

    def error_after(steps, w, r):
        e = [1.0, 0.0, 0.0]  # e_n, e_(n-1), e_(n-2)
        for _ in range(steps):
            e = [(1 - w) * e[0] - w * r * (e[0] + 2 * e[1] + e[2]) / 4, e[0], e[1]]
        return abs(e[0])

    assert coupling_radius(1.0, 1.9) < 1.0 < coupling_radius(1.0, 2.1)
    assert error_after(200, 1.0, 2.5) > 1e3 and error_after(200, 1.0, 1.5) < 1e-3
    for robot_mass in (3.3, 1.6, 1.0, 0.5):
        ratio = 3.48 / robot_mass
        per_call = coupling_relaxation(robot_mass, 3.48)
        w = 1 - (1 - per_call) ** MOTION_UPDATES_PER_STEP
        assert coupling_radius(w, ratio) <= 0.8 + 1e-9
        assert error_after(200, w, ratio) < 1e-6
    assert coupling_relaxation(3.3, 3.48) == 1.0


def test_a_light_robot_gets_a_relaxed_6dof_body(tmp_path):
    foamlib = pytest.importorskip("foamlib")
    from pneulaunch.cfd.case import write_case
    from pneulaunch.cfd.motion import added_mass, coupling_relaxation

    config = pneulaunch.load_config(preset="minirobot", overrides=["robot.tail_seal=true", "robot.mass=1 kg"])
    info = write_case(config, tmp_path / "light")
    body = foamlib.FoamFile(info.path / "system" / "bodyMotion")
    assert added_mass(config) == pytest.approx(3.48, rel=1e-3)
    assert body["accelerationRelaxation"] == pytest.approx(
        coupling_relaxation(1.0, added_mass(config)), rel=1e-5
    )
    assert body["accelerationRelaxation"] < 0.1


def test_the_courant_limit_and_the_turbulence_inputs_are_the_users(config, tmp_path):
    """--max-co sets maxCo (0.9 by default; a reference run takes 0.5 or less); realizableKE
    starts from k and epsilon of the stated intensity and length scale, recorded with the case."""
    foamlib = pytest.importorskip("foamlib")
    from pneulaunch.cfd.case import write_case
    from pneulaunch.cfd.fields import turbulence_state
    from pneulaunch.cfd.metadata import CaseMetadata

    info = write_case(config, tmp_path / "ref", max_courant=0.5, turbulence="realizableKE",
                      turbulence_intensity=0.02, turbulence_length=0.01)  # fmt: skip
    assert foamlib.FoamFile(info.path / "system" / "controlDict")["maxCo"] == 0.5
    meta = CaseMetadata.read(info.path)
    k, epsilon = turbulence_state(meta.turbulence_speed, 0.02, 0.01)
    assert (meta.initial_k, meta.initial_epsilon) == (pytest.approx(k), pytest.approx(epsilon))
    assert foamlib.FoamFile(info.path / "0" / "k")["internalField"] == pytest.approx(k, rel=1e-5)
    breech = foamlib.FoamFile(info.path / "0" / "epsilon")["boundaryField"]["breech"]
    assert breech["type"] == "turbulentMixingLengthDissipationRateInlet" and breech["mixingLength"] == 0.01
    with pytest.raises(ValueError, match="max_courant"):
        write_case(config, tmp_path / "bad", max_courant=3.0)


def test_the_largest_moving_step_is_the_cases(config, tmp_path):
    """--max-dt: recorded with the case, and set by cfd run when the robot starts to move."""
    foamlib = pytest.importorskip("foamlib")
    from pneulaunch.cfd.case import write_case
    from pneulaunch.cfd.dictionaries import MAX_DELTA_T_AT_REST, P_RGH_AT_REST, P_RGH_MOVING
    from pneulaunch.cfd.metadata import CaseMetadata
    from pneulaunch.cfd.run import _set_stage_numerics

    info = write_case(config, tmp_path / "fast", max_delta_t=4e-4, max_density_change=0.5)  # no cap
    meta = CaseMetadata.read(info.path)
    assert meta.max_delta_t_moving == 4e-4
    control = info.path / "system" / "controlDict"
    _set_stage_numerics(info.path, P_RGH_AT_REST, meta)
    # an open gap: adjustable steps at rest, up to the inflow's Courant step (no density cap)
    assert foamlib.FoamFile(control)["maxDeltaT"] == pytest.approx(meta.max_delta_t_at_rest)
    assert meta.max_delta_t_at_rest < MAX_DELTA_T_AT_REST
    assert foamlib.FoamFile(control)["adjustTimeStep"] is True
    _set_stage_numerics(info.path, P_RGH_MOVING, meta)
    assert foamlib.FoamFile(control)["maxDeltaT"] == 4e-4


def test_a_sealed_robots_held_stage_runs_at_its_fixed_step(tmp_path):
    """A robot with a tail seal is held at a fixed step (its inflow table is made for it), the
    density cap's or the inflow's Courant step, whichever is smaller; moving, the steps adjust."""
    foamlib = pytest.importorskip("foamlib")
    from pneulaunch.cfd.case import write_case
    from pneulaunch.cfd.dictionaries import P_RGH_AT_REST, P_RGH_MOVING
    from pneulaunch.cfd.metadata import CaseMetadata
    from pneulaunch.cfd.run import _set_stage_numerics

    sealed = pneulaunch.load_config(preset="minirobot", overrides=["robot.tail_seal=true"])
    info = write_case(sealed, tmp_path / "sealed")
    meta = CaseMetadata.read(info.path)
    control = foamlib.FoamFile(info.path / "system" / "controlDict")
    assert meta.fixed_step_at_rest and control["adjustTimeStep"] is False
    assert control["deltaT"] == pytest.approx(meta.max_delta_t_at_rest) and meta.max_delta_t_at_rest < 1e-3
    _set_stage_numerics(info.path, P_RGH_MOVING, meta)
    assert foamlib.FoamFile(info.path / "system" / "controlDict")["adjustTimeStep"] is True
    _set_stage_numerics(info.path, P_RGH_AT_REST, meta)
    assert foamlib.FoamFile(info.path / "system" / "controlDict")["adjustTimeStep"] is False


def test_the_inflow_table_lets_in_the_lumped_gas_step_by_step():
    """flowRateInletVelocity lets in table(t_n) x rho_n / rho_(n-1) x dt in the step to t_n;
    with the table of step_inflow that is the lumped inflow's integral over the step (a rising
    flow into a density growing as e^(k t): to the interpolation of the lumped samples)."""
    from pneulaunch.cfd.fields import step_inflow

    t = np.linspace(0.0, 0.05, 20001)
    density = np.exp(40.0 * t)
    flow = 0.01 + 4.0 * t**2
    dt = 1e-3
    table = step_inflow(t, flow, density, np.full_like(t, dt))
    steps = np.arange(dt, 0.05 + 1e-12, dt)
    at = np.interp(steps, t, table)
    let_in = at * np.interp(steps, t, density) / np.interp(steps - dt, t, density) * dt
    exact = 0.01 * dt + 4.0 * (steps**3 - (steps - dt) ** 3) / 3.0
    assert let_in == pytest.approx(exact, rel=1e-6)
    assert np.sum(let_in) == pytest.approx(0.01 * 0.05 + 4.0 * 0.05**3 / 3.0, rel=1e-6)
