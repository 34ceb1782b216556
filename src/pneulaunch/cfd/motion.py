"""The robot's and the mesh's motion in the launch case: the 6-DOF body (its friction and the
relaxation that keeps the explicit coupling stable), the layered motion of the column and the
face zones that bound its regions. Written into the case by :mod:`pneulaunch.cfd.dictionaries`.
"""

from __future__ import annotations

import math

import numpy as np

from pneulaunch.cfd.geometry import HALF_WEDGE, WedgeGeometry, wedge_mass
from pneulaunch.config import LaunchConfig
from pneulaunch.parameters import friction

FRICTION_ANCHOR = 1.0e4  # [m] behind the robot: the friction spring's length (see body_motion)

# The explicit 6-DOF coupling and the water column's added mass (docs/cfd.md, "The 6-DOF
# coupling"). The body moves with the force of the fields of the step before, and those fields
# answer the mesh's acceleration with the column's added mass m_a. With Newmark's update
# (beta 1/4, gamma 1/2) the mesh's acceleration in step n is (a_n + 2 a_(n-1) + a_(n-2)) / 4, so
# with a relaxation w of the acceleration from step to step an error obeys
#     e_(n+1) = (1 - w) e_n - w r (e_n + 2 e_(n-1) + e_(n-2)) / 4,   r = m_a / m,
# whose spectral radius passes 1 at r = 2 for w = 1 (no relaxation): a robot lighter than half
# the water it pushes is unstable. coupling_relaxation takes the largest w that keeps the radius
# at or below TARGET_RADIUS (w = 1 up to r = 1.08, which covers the minirobot, r = 1.05).
# OpenFOAM relaxes against the previous *call* of the motion solver, and the layered motion calls
# it MOTION_UPDATES_PER_STEP times a step with the same force, so the per-call
# accelerationRelaxation a is the one that gives w over them: 1 - (1 - a)^n = w.
MOTION_UPDATES_PER_STEP = 10  # counted in the log: 10 6-DOF reports a step, every step
TARGET_RADIUS = 0.8


def coupling_radius(relaxation: float, ratio: float) -> float:
    """The spectral radius [-] of the explicit coupling's error recursion (see above) for a
    step-to-step relaxation w and an added-mass ratio r = m_a / m; below 1 is stable.

    Examples
    --------
    >>> round(coupling_radius(1.0, 2.0), 6)  # the limit without relaxation
    1.0
    """
    w, r = relaxation, ratio
    return float(max(abs(np.roots([1.0, -(1.0 - w - w * r / 4.0), w * r / 2.0, w * r / 4.0]))))


def coupling_relaxation(robot_mass: float, added_mass: float, calls: int = MOTION_UPDATES_PER_STEP) -> float:
    """The 6-DOF ``accelerationRelaxation`` [-] that keeps the explicit coupling stable for a
    robot of ``robot_mass`` [kg] pushing ``added_mass`` [kg] of water: the largest step-to-step
    relaxation with :func:`coupling_radius` <= TARGET_RADIUS, per motion-solver call.

    Examples
    --------
    The minirobot (3.3 kg, 3.48 kg of water: r = 1.05) needs none; a 1 kg robot (r = 3.5) does:

    >>> coupling_relaxation(3.3, 3.48)
    1.0
    >>> round(coupling_relaxation(1.0, 3.48), 4)
    0.0242
    """
    ratio = added_mass / robot_mass
    if coupling_radius(1.0, ratio) <= TARGET_RADIUS:
        return 1.0
    # the radius grows with w beyond its best: bisect on that upper branch
    low = float(min(np.linspace(0.005, 1.0, 200), key=lambda w: coupling_radius(float(w), ratio)))
    high = 1.0
    if coupling_radius(low, ratio) > TARGET_RADIUS:
        step = low  # the target cannot be met: the best there is
    else:
        for _ in range(60):
            middle = 0.5 * (low + high)
            low, high = (middle, high) if coupling_radius(middle, ratio) <= TARGET_RADIUS else (low, middle)
        step = low
    return 1.0 - (1.0 - step) ** (1.0 / calls)


def added_mass(config: LaunchConfig) -> float:
    """The water the robot pushes at breakaway [kg]: :func:`pneulaunch.model.carried_mass` at
    rest less the robot (the column ahead, refined its end correction, with a tail seal the gap
    water), the lumped model's own figure."""
    from pneulaunch.model import carried_mass
    from pneulaunch.parameters import parameters_from_config

    params = parameters_from_config(config)
    return carried_mass(0.0, params) - params.robot_mass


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
    pull = wedge_mass(friction(config))  # the wedge's share [N]
    stiffness = pull / FRICTION_ANCHOR
    relaxation = coupling_relaxation(config.robot.mass, added_mass(config))
    return (
        f"type sixDoFRigidBodyDisplacement; centreOfMass ({centre:.9g} 0 0); "
        f"momentOfInertia ({inertia:.6g} {inertia:.6g} {inertia:.6g}); mass {mass:.8g}; "
        f"velocity (0 0 0); report on; accelerationRelaxation {relaxation:.6g}; accelerationDamping 1; "
        f"constraints {{ axis {{ sixDoFRigidBodyMotionConstraint line; centreOfRotation ({centre:.9g} 0 0); "
        "direction (1 0 0); } fixedOrientation { sixDoFRigidBodyMotionConstraint orientation; } } "
        f"restraints {{ friction {{ sixDoFRigidBodyMotionRestraint linearSpring; "
        f"anchor ({centre - FRICTION_ANCHOR:.9g} 0 0); refAttachmentPt ({centre:.9g} 0 0); "
        f"stiffness {stiffness:.9g}; damping 0; restLength 0; }} }} "
        "solver { type Newmark; }"
    )


# The column moves without topology changes: the gas behind the robot stretches (the breech
# end stays put), the strip beside the robot moves with it and the water ahead is squeezed
# towards the fixed far end; the column slides past the open water on the cyclicACMI pair.
# For the minirobot the chamber (1.53 m) grows by 0.9 m and the 2.8 m ahead shrinks by as much
# (cells 1.6 x longer and 0.68 x shorter at the end). Layer addition and removal
# (layerAdditionRemoval) is not used: a new layer adds a face to the ACMI patch but not to its
# blockage twin, and the first layer change blew the run up (6-DOF velocity 13 km/s at 79.8 ms).
#
# While the robot is at rest nothing moves, yet the motion solver redoes its point walk and the
# ACMI weights every step (0.11 s of a 0.35 s step on the coarse grid): the run starts on a
# static mesh and `cfd run` switches to the moving one when the robot starts.
STATIC_MESH = "staticFvMesh"
MOVING_MESH = "dynamicMotionSolverFvMesh"
DYNAMIC_MESH = """dynamicFvMesh %s;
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
