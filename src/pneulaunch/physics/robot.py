"""The robot in the tube: the forces on it and its equation of motion (eqs. 18-20, corrected).

Area convention (the errata of eqs. 17-20): the gas pressure, the ambient back pressure and the
volume work all act on one area, the *drive area* (:func:`drive_area`). For the paper's robot,
with the gap open to the water (``robot.tail_seal = false``), it is the robot's cross-section
S, and the thin annulus of the gap is accounted for by the gap flow of eq. (16). A robot with a
tail seal ring (``robot.tail_seal = true``) closes the gap: the gas fills the bore behind it
and pushes on the whole bore area S_i, no water leaks and the water in the gap moves with the
robot (:func:`gap_water_mass`). With either choice a robot with equal pressure on both ends
feels no force, and the work P A v is exactly the P dV of the gas.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pneulaunch.parts import COLUMN, INCLINE, PAPER_RESISTANCE, REFINED, REFINED_RESISTANCE, TAIL_SEAL

if TYPE_CHECKING:
    from pneulaunch.parts import LaunchParameters


def circle_area(diameter: float) -> float:
    """Area of a circle pi d^2 / 4 [m^2]; diameter [m].

    Examples
    --------
    >>> round(circle_area(0.1) * 1e4, 4)  # the minirobot's section, cm^2
    78.5398
    """
    return 0.25 * math.pi * diameter * diameter


def drive_area(robot_area: float, bore_area: float, tail_seal: bool) -> float:
    """Area the tube gas pushes on and grows over [m^2]: the bore area S_i with a tail seal
    ring, the robot's section S without (the paper's robot, its gap open to the water).

    Examples
    --------
    >>> round(drive_area(circle_area(0.1), circle_area(0.102), True) / circle_area(0.1), 4)
    1.0404
    """
    return bore_area if tail_seal else robot_area


def gap_water_mass(
    water_density: float, gap_area: float, robot_length: float, head_to_muzzle: float
) -> float:
    """Mass of the water in the gap that a tail seal drives along with the robot [kg]:
    rho_w A_gap times the robot's length still inside the tube, min(l_R, L - x).

    Parameters
    ----------
    water_density : float
        rho_w [kg/m^3].
    gap_area : float
        A_gap, the annulus between robot and bore [m^2].
    robot_length : float
        l_R [m].
    head_to_muzzle : float
        L - x [m], from the robot's tail to the muzzle: the gap water ahead of the muzzle has left.

    Examples
    --------
    The minirobot's gap (0.317 cm^2 x 0.4 m of seawater):

    >>> round(gap_water_mass(1025.0, circle_area(0.102) - circle_area(0.1), 0.4, 1.0), 4)
    0.1301
    """
    return water_density * gap_area * min(robot_length, max(head_to_muzzle, 0.0))


def moving_mass(robot_mass: float, water_density: float, bore_area: float, water_length: float) -> float:
    """Mass accelerated with the robot m_d = m_robot + rho_w S_i l_w [kg]; eq. (18).

    Parameters
    ----------
    robot_mass : float
        [kg].
    water_density : float
        rho_w [kg/m^3].
    bore_area : float
        S_i [m^2]: the water column still in the tube ahead of the robot fills the bore.
    water_length : float
        l_w [m], the column's length; clipped at zero once the head has left the muzzle.

    Examples
    --------
    The minirobot at rest: 3.3 kg and 0.4 m of seawater in the 102 mm bore (3.35 kg):

    >>> round(moving_mass(3.3, 1025.0, circle_area(0.102), 0.4), 3)
    6.65
    """
    return robot_mass + water_density * bore_area * max(water_length, 0.0)


def pressure_force(
    tube_pressure: float, ambient_pressure: float, robot_area: float, thrust_efficiency: float
) -> float:
    """Net pressure force on the robot eta (P_E - P_h) A [N]; drive and back pressure of eqs. 18-19.

    Pressures [Pa]; robot_area A [m^2], the :func:`drive_area` (one area for drive and back
    pressure: the errata);
    thrust_efficiency eta [-], the share of the net pressure force that the tail turns into
    thrust: 1 for the paper's flat tail, less for a conical tail with fins, where part of the
    gas's push is lost sideways ("partial push compensation", the paper's Section 3.4). The
    lost share is booked as ``thrust_loss`` in the energy budget.

    Examples
    --------
    >>> round(pressure_force(0.48e6, 0.244e6, circle_area(0.1), 1.0))
    1854
    >>> round(pressure_force(0.48e6, 0.244e6, circle_area(0.1), 0.8))
    1483
    """
    return thrust_efficiency * (tube_pressure - ambient_pressure) * robot_area


def drag_force(drag_coefficient: float, density: float, robot_area: float, velocity: float) -> float:
    """Hydrodynamic drag 1/2 C_D rho S v |v| [N]; first term of eq. (19).

    Parameters
    ----------
    drag_coefficient : float
        C_D [-] on the cross-section.
    density : float
        Of the medium [kg/m^3].
    robot_area : float
        S [m^2].
    velocity : float
        v [m/s]; the force has its sign (it opposes the motion).

    Examples
    --------
    The minirobot (C_D 0.374) at its 12 m/s exit speed in seawater:

    >>> round(drag_force(0.374, 1025.0, circle_area(0.1), 12.0), 1)
    216.8
    """
    return 0.5 * drag_coefficient * density * robot_area * velocity * abs(velocity)


def buoyancy_force(density: float, robot_volume: float, gravity: float) -> float:
    """Archimedes' buoyancy F_d = rho V g [N]; density [kg/m^3], volume [m^3], gravity [m/s^2].

    Examples
    --------
    The minirobot (100 mm x 400 mm) in seawater, 3.22 kg of water displaced:

    >>> round(buoyancy_force(1025.0, circle_area(0.1) * 0.4, 9.80665), 2)
    31.58
    """
    return density * robot_volume * gravity


def friction_force(
    friction_coefficient: float,
    robot_mass: float,
    gravity: float,
    buoyancy: float,
    seal_friction: float,
) -> float:
    """Coulomb friction against the tube mu |m g - F_d| + F_seal [N]; corrected eq. (19).

    The normal force is the net weight of the robot alone (the water does not rub); a
    positively buoyant robot presses on the top of the tube with the same law. The seal rings
    add a constant force. The same value resists breakaway from rest (static) and motion
    (kinetic).

    Parameters
    ----------
    friction_coefficient : float
        mu [-].
    robot_mass : float
        [kg].
    gravity : float
        [m/s^2].
    buoyancy : float
        F_d [N], see :func:`buoyancy_force`.
    seal_friction : float
        Of the seal rings [N].

    Examples
    --------
    The minirobot: mu 0.1 on a net weight of 0.78 N, plus its 1060 N seal:

    >>> round(friction_force(0.1, 3.3, 9.80665, 31.5787, 1060.0), 3)
    1060.078
    """
    return friction_coefficient * abs(robot_mass * gravity - buoyancy) + seal_friction


def acceleration(drive_force: float, drag: float, friction: float, mass: float, velocity: float) -> float:
    """Acceleration of the moving robot dv/dt [m/s^2] from eq. (18), m_d dv/dt = F_p - R_x.

    Negative when the robot decelerates; but with no forward velocity left, friction can hold
    the robot, never push it back (Coulomb stiction), so the acceleration is then at least
    zero. At rest the robot does not accelerate at all: it waits until
    :func:`breakaway_margin` turns positive (the ``start`` event of :mod:`pneulaunch.events`).

    Parameters
    ----------
    drive_force : float
        (P_E - P_h) S [N].
    drag, friction : float
        Magnitudes against the motion [N].
    mass : float
        m_d [kg], :func:`moving_mass`.
    velocity : float
        v [m/s].

    Examples
    --------
    >>> acceleration(1854.0, 216.8, 1060.0, 6.65, 5.0) == (1854.0 - 216.8 - 1060.0) / 6.65
    True
    >>> acceleration(500.0, 0.0, 1060.0, 6.65, 0.0)  # held by friction, not pushed back
    0.0
    """
    net = drive_force - drag - friction
    if velocity <= 0.0 and net < 0.0:
        return 0.0
    return net / mass


def breakaway_margin(drive_force: float, friction: float) -> float:
    """Drive force minus static friction [N]: a robot at rest starts moving where it is > 0.

    Examples
    --------
    >>> breakaway_margin(1100.0, 1060.0)
    40.0
    """
    return drive_force - friction


# --- The refined resistance (``robot.resistance_model = "refined"``, docs/physics.md) ---------
# End correction of the water column at the open muzzle, in bore radii: the outside water the
# column's front sets moving. Potential flow out of an unflanged pipe gives 0.6133 (Levine &
# Schwinger 1948), a flanged one 0.8216 (Rayleigh); the coupled CFD of the sealed minirobot
# (docs/data/cfd-minirobot-sealed/, a jet that separates at the muzzle) shows 0.15-0.21 on its
# three grids, rising with refinement: calibrated to the fine grid's 0.2.
END_CORRECTION = 0.2
# Drag coefficient of a flat-faced cylinder in axial flow (Hoerner, *Fluid-Dynamic Drag*, 1965,
# Fig. 3-33: 0.8 for fineness 2-5); the CFD's plateau 0.775 on the finest grid.
HEAD_DRAG_COEFFICIENT = 0.8
# The head leaving the muzzle rides in the slug of water the column (length l_c = L - l_R) pushed
# out ahead of it, and its drag builds only once it reaches the slug's front. A slug up to about
# FORMATION_NUMBER bore diameters long rolls up into one starting vortex ring, which runs slower
# than the jet; a longer one sheds the ring and leaves a trailing jet that moves with the head
# (Gharib, Rambod & Shariff 1998, J. Fluid Mech. 360: 121-140, formation number ~4). The head
# is sheltered for the larger of SLUG_SHARE x l_c (where it catches the ring) and the trailing
# jet's length l_c - FORMATION_NUMBER x D, then C_D rises to its open-water value over
# SHIELD_RAMP x D (a smoothstep). SLUG_SHARE and SHIELD_RAMP are calibrated on the coupled CFD of
# the sealed minirobot (C_D below 0.1 over its first 0.13 m = l_c/3, 0.7 from 0.25 m);
# docs/physics.md, "A resistance the CFD supports", gives the checks on other designs.
FORMATION_NUMBER = 4.0
SLUG_SHARE = 1.0 / 3.0
SHIELD_RAMP = 1.2


def slug_shield(tube_length: float, robot_length: float, bore: float) -> tuple[float, float]:
    """Where the head's drag starts to build and where it is full, past the muzzle [m]:
    max(l_c / 3, l_c - 4 D) and SHIELD_RAMP D further, l_c = L - l_R; lengths [m].

    Examples
    --------
    >>> [round(s, 4) for s in slug_shield(0.8, 0.4, 0.102)]  # the minirobot: the ring
    [0.1333, 0.2557]
    >>> [round(s, 4) for s in slug_shield(1.0, 0.32, 0.082)]  # a long slug: its trailing jet
    [0.352, 0.4504]
    """
    column = max(tube_length - robot_length, 0.0)
    start = max(SLUG_SHARE * column, column - FORMATION_NUMBER * bore)
    return start, start + SHIELD_RAMP * bore


def slug_mass(
    density: float, bore_area: float, sheltered_length: float, past_muzzle: float, end: float
) -> float:
    """Water of the slug that shelters the head, moving just ahead of it [kg]:
    rho S_i (L - l_R - SLUG_RING D) (1 - w), w the :func:`shield_fraction` at ``past_muzzle``
    [m] (``sheltered_length`` [m] where it starts, ``end`` [m] where it is 1).

    Free ahead of the head, the slug does not hold back a head that speeds up (it would run into
    it, which the CFD does not show); a head that slows down draws it along by the pressure drop
    behind it, so the model couples it as an added mass to a decelerating robot only.

    Examples
    --------
    >>> round(slug_mass(1025.0, circle_area(0.082), 0.4627, 0.1, 0.5611), 3)  # 0.46 m of 82 mm bore
    2.505
    """
    share = shield_fraction(past_muzzle, sheltered_length, end)[0]
    return density * bore_area * sheltered_length * (1.0 - share)


def end_correction_mass(density: float, bore_area: float, length: float, past_muzzle: float) -> float:
    """Water outside the muzzle moving with the column's front [kg]: rho S_i delta e^(-s/delta).

    delta = END_CORRECTION x bore radius [m]; s [m], how far the head is past the muzzle
    (negative in the tube, where the whole rho S_i delta moves). Decaying with e^(-s/delta)
    after the head leaves, the mass sheds at the rate the column did (rho S_i v), so the
    moving mass has no kink at the head's exit.

    Examples
    --------
    >>> round(end_correction_mass(1025.0, circle_area(0.102), 0.0102, -0.1), 4)
    0.0854
    """
    if length <= 0.0:
        return 0.0
    return density * bore_area * length * math.exp(-max(past_muzzle, 0.0) / length)


def spheroid_added_mass_coefficient(fineness: float) -> float:
    """Axial added-mass coefficient k1 = alpha0 / (2 - alpha0) of a prolate spheroid of
    length/diameter ``fineness`` [-] (Lamb, *Hydrodynamics*, 6th ed., sect. 373), used for the
    robot in open water: added mass k1 rho V.

    Examples
    --------
    >>> round(spheroid_added_mass_coefficient(4.0), 4)  # the minirobot's 400 mm x 100 mm
    0.0816
    >>> round(spheroid_added_mass_coefficient(1.0), 3)  # a sphere: 1/2
    0.5
    """
    if fineness <= 1.0:
        return 0.5
    e = math.sqrt(1.0 - 1.0 / (fineness * fineness))
    alpha0 = 2.0 * (1.0 - e * e) / e**3 * (0.5 * math.log((1.0 + e) / (1.0 - e)) - e)
    return alpha0 / (2.0 - alpha0)


def shield_fraction(past_muzzle: float, start: float, end: float) -> tuple[float, float]:
    """How far the head has left the slug's shelter, w in [0, 1] [-], and dw/ds [1/m]: 0 up to
    ``start`` [m] past the muzzle, 1 from ``end`` [m], a smoothstep 3u^2 - 2u^3 between. The
    head's drag coefficient and its open-water added mass are w times their open-water values.

    Examples
    --------
    >>> shield_fraction(0.05, 0.1, 0.26), shield_fraction(0.3, 0.1, 0.26)
    ((0.0, 0.0), (1.0, 0.0))
    >>> [round(w, 4) for w in shield_fraction(0.18, 0.1, 0.26)]
    [0.5, 9.375]
    """
    if past_muzzle <= start:
        return 0.0, 0.0
    if past_muzzle >= end:
        return 1.0, 0.0
    u = (past_muzzle - start) / (end - start)
    return u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u) / (end - start)


def axial_weight(mass: float, gravity: float, sin_elevation: float) -> float:
    """Component of the weight along the tube against the motion m g sin(theta) [N]; mass [kg],
    gravity [m/s^2], theta the elevation above horizontal (negative: a downward shot).

    Examples
    --------
    >>> round(axial_weight(3.3, 9.80665, 1.0), 3)  # a vertical shot
    32.362
    """
    return mass * gravity * sin_elevation


RESISTANCE_MODELS = {"paper": PAPER_RESISTANCE, "refined": REFINED_RESISTANCE}  # robot.resistance_model


# ---- the parts: what the model asks of the robot --------------------------------------------


def sealed(p: LaunchParameters) -> bool:
    """Whether a tail seal ring closes the gap (``robot.tail_seal``)."""
    return TAIL_SEAL and p.tail_seal != 0.0


def is_refined(p: LaunchParameters) -> bool:
    """Whether the refined resistance applies (``robot.resistance_model = "refined"``)."""
    return REFINED and p.resistance_model == REFINED_RESISTANCE


def weight_along_tube(p: LaunchParameters) -> float:
    """The robot's weight along the tube against the motion [N] (0 in a horizontal tube)."""
    if INCLINE and p.sin_elevation != 0.0:
        return axial_weight(p.robot_mass, p.gravity, p.sin_elevation)
    return 0.0


def resistance_coefficient(p: LaunchParameters, to_muzzle: float) -> float:
    """The drag coefficient [-] with the head ``to_muzzle`` [m] from the muzzle: the paper's C_D
    (eq. 19) or, refined, none in the tube and the head's, as the slug's shelter fades, out of it."""
    if REFINED and p.resistance_model == REFINED_RESISTANCE:
        return p.head_drag_coefficient * shield_fraction(-to_muzzle, p.shield_start, p.shield_end)[0]
    return p.drag_coefficient


def entrained_mass(p: LaunchParameters, to_muzzle: float) -> tuple[float, float]:
    """The medium moving with the robot beyond the gap water [kg], and its change per metre of
    travel [kg/m], the head ``to_muzzle`` [m] from the muzzle: the rigid column ahead
    (ahead_model 'column', eq. 18); refined, also its end correction and the robot's added mass
    in open water, which builds as the head leaves the slug's shelter (:func:`shield_fraction`)."""
    column = p.ahead_model == COLUMN
    mass, slope = 0.0, 0.0
    if column and to_muzzle > 0.0:
        mass = p.medium_density * p.bore_area * to_muzzle
        slope = -p.medium_density * p.bore_area
    if REFINED and p.resistance_model == REFINED_RESISTANCE:
        past = -to_muzzle
        if column:
            end = end_correction_mass(p.medium_density, p.bore_area, p.end_correction, past)
            mass += end
            if past > 0.0:
                slope -= end / p.end_correction
        share, rate = shield_fraction(past, p.shield_start, p.shield_end)
        mass += p.open_water_added_mass * share
        slope += p.open_water_added_mass * rate
    return mass, slope


def carried_mass(p: LaunchParameters, x: float, to_muzzle: float) -> tuple[float, float]:
    """The robot's mass and the water moving with it at displacement ``x`` [m], the head
    ``to_muzzle`` [m] from the muzzle [kg], and the change of the entrained part per metre
    [kg/m]: :func:`entrained_mass`, with a tail seal the gap water (:func:`gap_water_mass`)."""
    entrained, slope = entrained_mass(p, to_muzzle)
    mass = p.robot_mass + entrained
    if TAIL_SEAL and p.tail_seal != 0.0:
        mass += gap_water_mass(p.medium_density, p.gap_area, p.robot_length, p.tube_length - x)
    return mass, slope


def motion(
    p: LaunchParameters, drive: float, drag: float, mass: float, speed: float, to_muzzle: float
) -> tuple[float, float]:
    """(acceleration [m/s^2], the slug's push [N]) of the moving robot: eq. (18) with ``drive``
    the pressure force less the weight along the tube [N]; refined, the sheltering slug, free
    ahead, holds back a slowing head past the muzzle (:func:`slug_mass`), pushing back on it."""
    accel = acceleration(drive, drag, p.friction, mass, speed)
    sheltered = p.ahead_model == COLUMN and to_muzzle < 0.0
    if REFINED and accel < 0.0 and p.resistance_model == REFINED_RESISTANCE and sheltered:
        slug = slug_mass(p.medium_density, p.bore_area, p.shield_start, -to_muzzle, p.shield_end)
        accel = acceleration(drive, drag, p.friction, mass + slug, speed)
        return accel, -slug * accel
    return accel, 0.0


# Inlined into the model by the compiled solver: an unused part is pruned.
INLINED = (
    "sealed",
    "is_refined",
    "weight_along_tube",
    "resistance_coefficient",
    "entrained_mass",
    "carried_mass",
    "motion",
)
