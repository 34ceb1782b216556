"""OpenFOAM dictionary text for the launch case (Debian's OpenFOAM v1912, ``docs/openfoam-v1912.md``).

The mesh (``blockMeshDict``: a moving column from the axis to the bore radius in three
cellZones, ``rear``, ``beside`` and ``front``, the robot a hole in it, a static outer region of
open water beyond the muzzle, the two joined by a ``cyclicACMI`` pair at the bore radius), the
face zones of ``topoSet``, the baffles of ``createBaffles`` (the ACMI pair and the tail seal),
the motion (``dynamicMeshDict``), the 6-DOF body, the thermophysics, the numerics and the
``Allrun`` script; each as a function of the geometry and the config, or a template constant.
Field files are in :mod:`pneulaunch.cfd.fields`.
"""

from __future__ import annotations

import math
from pathlib import Path

from pneulaunch.cfd.functions import seal_forces, verification_functions
from pneulaunch.cfd.geometry import HALF_WEDGE, CaseShape, WedgeGeometry
from pneulaunch.cfd.mesh import HEADER, block_mesh_dict
from pneulaunch.cfd.motion import (  # noqa: F401 (the case's motion, written here; re-exported)
    DYNAMIC_MESH,
    FRICTION_ANCHOR,
    MOTION_ZONES,
    MOVING_MESH,
    STATIC_MESH,
    body_motion,
    motion_zones,
)
from pneulaunch.config import LaunchConfig
from pneulaunch.output import write_text

SOLVER = "compressibleInterDyMFoam"


def write_dictionary(case: Path, relative: str, cls: str, body: str) -> None:
    """Write an OpenFOAM file ``relative`` to the case, with its header, atomically."""
    path = case / relative
    path.parent.mkdir(parents=True, exist_ok=True)
    location = str(Path(relative).parent)
    write_text(path, HEADER.format(note="launch case", cls=cls, location=location, obj=path.name) + body)


# The tail seal ring: a baffle across the gap at the tail whose two sides join the robot's
# `body` patch, so that its net force (gas behind, gap water ahead) acts on the 6-DOF body,
# which sums the forces over its own patch only
SEAL_BAFFLE = (
    "    seal { type faceZone; zoneName sealFaces; patches { master { name body; type wall; } "
    "slave { name body; type wall; } } }\n"
)
WRITE_INTERVAL = 0.005  # [s] of simulated time between written times

# The time step (docs/cfd.md, "Cost"): the Courant limits, and the largest step at rest (the
# robot held, nothing but the gas filling the chamber) and moving.
MAX_CO = 0.9
MAX_ALPHA_CO = 0.5
MAX_DELTA_T_AT_REST = 1e-3  # [s]
MAX_DELTA_T_MOVING = 2e-4  # [s]
# The breech's flowRateInletVelocity makes its velocity from the density of the step before,
# so a step lets in m_dot x rho_new / rho_old: 0.93 % too much gas over a 3 ms case of a 0.2 L
# chamber at 2e-4 s steps, 0.14 % at 2e-5 s (docs/cfd.md, "Balances"). The step at rest is
# capped so that the chamber's density changes by at most this share in one step.
DENSITY_CHANGE_PER_STEP = 2e-3
# The flux correction after each mesh motion (correctPhi)
PCORR = "solver PCG; preconditioner DIC; tolerance 1e-5; relTol 0;"


def write_interval(duration: float) -> float:
    """A write interval near WRITE_INTERVAL that ``duration`` [s] is a multiple of, so that a
    run (or stage) of that length writes its last time: adjustable writeControl hits the
    multiples of the interval counted from the run's start time."""
    return duration / max(1, math.ceil(duration / WRITE_INTERVAL))


def chamber_values(pressure: float, temperature: float) -> dict[str, float]:
    """The fields that set the gas chamber's state: ``pressure`` [Pa], ``temperature`` [K]."""
    return {"p": pressure, "p_rgh": pressure, "T": temperature, "T.air": temperature}


def set_fields_text(geometry: WedgeGeometry, chamber: dict[str, float], alpha: bool = False) -> str:
    """A ``setFieldsDict`` that sets ``chamber``'s fields in the chamber (behind the tail, inside
    the bore); with ``alpha`` the rest of the domain is the medium (alpha.water 1)."""
    values = " ".join(f"volScalarFieldValue {name} {value:.10g}" for name, value in chamber.items())
    default = "volScalarFieldValue alpha.water 1" if alpha else ""
    return (
        f"defaultFieldValues ( {default} );\n"
        f"regions ( boxToCell {{ box ({geometry.x_breech - 1:.6g} -1 -1) (0 {geometry.r_bore:.6g} 1); "
        f"fieldValues ( {values} ); }} );\n"
    )


def write_system(
    case: Path,
    geometry: WedgeGeometry,
    end_time: float,
    motion_start: float,
    sealed: bool = True,
    turbulence: str = "laminar",
    max_courant: float = MAX_CO,
    max_delta_t_at_rest: float = MAX_DELTA_T_AT_REST,
    fixed_delta_t: float | None = None,
    chamber_state: tuple[float, float] | None = None,
    fixed_at_rest: bool = False,
) -> None:
    """The ``system`` dictionaries; ``sealed``: the robot has a tail seal ring (a baffle
    across the gap at its tail, part of the ``body`` patch), else its gap is open;
    ``max_courant``: the Courant number the time step keeps to (``maxCo``);
    ``max_delta_t_at_rest`` [s] the largest step of the first stage, the robot at rest, and
    with ``fixed_at_rest`` its fixed step;
    ``fixed_delta_t`` [s] a fixed time step instead of the Courant-limited one (a time study);
    ``chamber_state``: the chamber's initial (pressure [Pa], temperature [K]), else ambient."""
    stage_end = motion_start if motion_start > 0.0 else end_time  # the first stage: at rest
    interval = write_interval(stage_end)
    # a fixed step at rest: the inflow table is made for it (fields.step_inflow)
    at_rest_fixed = fixed_at_rest and motion_start > 0.0
    fixed = fixed_delta_t is not None or at_rest_fixed
    first_step = fixed_delta_t or (max_delta_t_at_rest if at_rest_fixed else 1e-5)
    _write_baffles(case, geometry, sealed)
    chamber = {"alpha.water": 0.0} | (chamber_values(*chamber_state) if chamber_state else {})
    write_dictionary(
        case, "system/setFieldsDict", "dictionary", set_fields_text(geometry, chamber, alpha=True)
    )
    text = (
        f"application compressibleInterDyMFoam;\nstartFrom latestTime;\nstartTime 0;\nstopAt endTime;\n"
        f"endTime {stage_end:.10g};\ndeltaT {first_step:.10g};\nwriteControl adjustable;\nwriteInterval {interval:.10g};\n"
        "purgeWrite 0;\nwriteFormat ascii;\nwritePrecision 10;\nwriteCompression off;\ntimeFormat general;\n"
        f"timePrecision 8;\nrunTimeModifiable true;\nadjustTimeStep {'no' if fixed else 'yes'};\nmaxCo {max_courant:g};\nmaxAlphaCo {MAX_ALPHA_CO:g};\n"
        f"maxDeltaT {max_delta_t_at_rest if motion_start > 0.0 else MAX_DELTA_T_MOVING:.6g};\nlibs (sixDoFRigidBodyMotion);\n"
        "// see edits to this file (stopAt writeNow) at once, not 10 s later\n"
        "OptimisationSwitches { fileModificationSkew 0; }\n"
        "functions\n{\n    bodyForces\n    {\n        type forces;\n        libs (forces);\n"
        "        patches (body);\n        rho rhoInf;\n        rhoInf 1;\n        CofR (0 0 0);\n"
        "        writeControl timeStep;\n        writeInterval 1;\n    }\n"
        + (seal_forces(geometry) if sealed else "")
        + "    chamberPressure\n    {\n        type probes;\n        libs (sampling);\n"
        "        writeControl timeStep;\n        writeInterval 1;\n        fields (p);\n"
        f"        probeLocations (({0.5 * geometry.x_breech:.6g} {0.5 * geometry.r_robot:.6g} 0));\n    }}\n"
        + verification_functions(geometry, turbulence)
        + "}\n"
    )
    write_dictionary(case, "system/controlDict", "dictionary", text)
    write_dictionary(case, "system/fvSchemes", "dictionary", FV_SCHEMES)
    write_dictionary(
        case, "system/fvSolution", "dictionary", FV_SOLUTION % {"p_rgh": P_RGH_AT_REST, "pcorr": PCORR}
    )
    text = "numberOfSubdomains 2;\nmethod hierarchical;\nhierarchicalCoeffs { n (2 1 1); order xyz; }\n"
    write_dictionary(case, "system/decomposeParDict", "dictionary", text)


def _write_baffles(case: Path, geometry: WedgeGeometry, sealed: bool) -> None:
    """The face zones (``topoSetDict``) and the baffles made of them (``createBafflesDict``): the
    ``cyclicACMI`` pair at the bore radius and, if ``sealed``, the tail seal ring; and the
    motion zones (``topoSetDict.motion``)."""
    text = (
        "actions\n(\n"
        "    { name c1; type faceSet; action new; source patchToFace; patch couple1; }\n"
        "    { name couple1Faces; type faceZoneSet; action new; source setToFaceZone; faceSet c1; }\n"
        "    { name c2; type faceSet; action new; source patchToFace; patch couple2; }\n"
        "    { name couple2Faces; type faceZoneSet; action new; source setToFaceZone; faceSet c2; }\n"
        f"    {{ name sealFaces; type faceSet; action new; source boxToFace; box (-1e-4 {geometry.r_robot * math.cos(HALF_WEDGE) + 5e-5:.9g} -1) (1e-4 {geometry.r_bore * math.cos(HALF_WEDGE) - 5e-5:.9g} 1); }}\n"
        "    { name sealFaces; type faceZoneSet; action new; source setToFaceZone; faceSet sealFaces; }\n"
        ");\n"
    )
    write_dictionary(case, "system/topoSetDict", "dictionary", text)
    write_dictionary(case, "system/topoSetDict.motion", "dictionary", motion_zones(geometry))
    acmi = lambda n, o: (  # noqa: E731
        f"    ACMI{n} {{ type faceZone; zoneName couple{n}Faces; patches {{ "
        f"master {{ name ACMI{n}_couple; type cyclicACMI; matchTolerance 0.0001; neighbourPatch ACMI{o}_couple; "
        f"nonOverlapPatch ACMI{n}_blockage; transform noOrdering; }} slave {{ name ACMI{n}_couple; type patch; }} "
        f"master2 {{ name ACMI{n}_blockage; type wall; }} slave2 {{ name ACMI{n}_blockage; type wall; }} }} }}\n"
    )
    seal = SEAL_BAFFLE if sealed else ""
    text = "internalFacesOnly false;\nbaffles\n{\n" + acmi(1, 2) + acmi(2, 1) + seal + "}\n"
    write_dictionary(case, "system/createBafflesDict", "dictionary", text)


def write_allrun(case: Path, end_time: float, motion_start: float, coupled: bool) -> None:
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
        lines += [
            f"# the robot starts to move at {motion_start:.10g} s (lumped model)",
            "latest=$(foamListTimes -latestTime 2>/dev/null | tail -1)",
            "# from the static mesh of the rest stage to the moving one (nothing has moved yet)",
            '[ -f "$latest/pointDisplacement" ] || cp 0/pointDisplacement "$latest/"',
            f"foamDictionary -entry dynamicFvMesh -set {MOVING_MESH} constant/dynamicMeshDict > log.foamDictionary.mesh 2>&1 || exit 1",
        ]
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
    write_text(script, "\n".join(lines) + "\n")
    script.chmod(0o755)


# The pressure solver. At rest PCG takes 3.6 CPU s per simulated ms on the coarse mesh where
# GAMG takes 40 (GAMG needed 350-1000 iterations a step); once the robot moves and gas enters
# the gap, PCG stalls short of the tolerance (1000 iterations, then a crash at 79 ms) while
# GAMG converges. So the run starts with PCG and switches to GAMG when the robot starts to move
# (fvSolution is re-read at run time). Moving, GAMG still takes 800-1000 iterations to reach
# 1e-7 (PIMPLE in v1912 uses the Final solver at the last corrector of every outer iteration);
# at 1e-6 the run is 2.1 x faster (14 against 29 CPU s per simulated ms at 65 ms) and the
# chamber pressure and the flow force change by 0.015 % and 0.5 %.
# minIter: the residual is normalised by the pressure's spread about its mean, so where the
# chamber and the medium differ much (a chamber begun at its breakaway state, 3.7 against 2.4 bar;
# the Lagrange problem's 1 MPa against 1 kPa) the first guess passes the tolerance untouched and
# the pressure does not respond for a millisecond or at all (issue 24: docs/cfd.md, "Balances")
P_RGH_AT_REST = "solver PCG; preconditioner DIC; tolerance 1e-7; relTol 0.05; minIter 2;"
P_RGH_MOVING = (
    "solver GAMG; tolerance 1e-6; relTol 0.05; minIter 2; smoother DICGaussSeidel; nPreSweeps 0; "
    "nPostSweeps 2; cacheAgglomeration on; agglomerator faceAreaPair; nCellsInCoarsestLevel 10; mergeLevels 1;"
)


# The convection of U keeps its limited gradient (``limited``); grad(U) itself, which the 6-DOF
# condition's force sums recompute ten times a step and the viscous terms use, is plain Gauss
# linear (docs/cfd.md, "Cost levers (issue 24)").
FV_SCHEMES = """ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; limited cellLimited Gauss linear 1; }
divSchemes
{
    default none;
    div(rhoPhi,U) Gauss linearUpwind limited;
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

# T (and U, k, epsilon) solved to 1e-11 in every corrector: with relTol 0.1 on the non-final
# ones the gas lost energy with the number of steps (at fixed 5e-5 s the chamber was 5 K cold
# and 1.5 % low at 0.1 s against 1e-4 s; solved tight the two agree to 0.01 K: docs/cfd.md)
FV_SOLUTION = """solvers
{
    "alpha.water.*" { nAlphaCorr 1; nAlphaSubCycles 1; cAlpha 1; }
    "rho.*" { solver PCG; preconditioner DIC; tolerance 1e-8; relTol 0; }
    p_rgh { %(p_rgh)s }
    p_rghFinal { $p_rgh; relTol 0; }
    "pcorr.*" { %(pcorr)s }
    "(U|k|epsilon|T)" { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-11; relTol 0; }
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
    shape: CaseShape | None = None,
) -> WedgeGeometry:
    """Write ``system/blockMeshDict`` (and the folders of a case) for ``config``; the water
    domain reaches ``far_lengths`` tube lengths past the muzzle and ``far_radii`` robot
    diameters out, ``shape`` the shared assumptions (see :meth:`WedgeGeometry.from_config`)."""
    geometry = WedgeGeometry.from_config(config, far_lengths=far_lengths, far_radii=far_radii, shape=shape)
    (case / "system").mkdir(parents=True, exist_ok=True)
    (case / "constant").mkdir(parents=True, exist_ok=True)
    write_text(case / "system" / "blockMeshDict", block_mesh_dict(geometry, resolution))
    return geometry
