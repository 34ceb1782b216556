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
