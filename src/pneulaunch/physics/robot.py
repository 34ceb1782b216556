"""The robot in the tube: the forces on it and its equation of motion (eqs. 18-20, corrected).

Area convention (the errata of eqs. 17-20): the gas pressure, the ambient back pressure and the
volume work all act on one area, the robot's cross-section S. The thin annulus of the gap is
accounted for by the gap flow of eq. (16) instead. With this choice a robot with equal pressure
on both ends feels no force, and the work P S v is exactly the P dV of the gas.
"""

from __future__ import annotations

import math


def circle_area(diameter: float) -> float:
    """Area of a circle pi d^2 / 4 [m^2]; diameter [m]."""
    return 0.25 * math.pi * diameter * diameter


def moving_mass(robot_mass: float, water_density: float, bore_area: float, water_length: float) -> float:
    """Mass accelerated with the robot m_d = m_robot + rho_w S_i l_w [kg]; eq. (18).

    The water column still in the tube ahead of the robot, of length water_length [m]
    (clipped at zero once the head has left the muzzle) over the bore area S_i [m^2], moves
    with the robot. robot_mass [kg], water_density [kg/m^3].
    """
    return robot_mass + water_density * bore_area * max(water_length, 0.0)


def pressure_force(tube_pressure: float, ambient_pressure: float, robot_area: float) -> float:
    """Net pressure force on the robot (P_E - P_h) S [N]; drive and back pressure of eqs. 18-19."""
    return (tube_pressure - ambient_pressure) * robot_area


def drag_force(drag_coefficient: float, density: float, robot_area: float, velocity: float) -> float:
    """Hydrodynamic drag 1/2 C_D rho S v |v| [N]; first term of eq. (19).

    drag_coefficient C_D [-], density of the medium [kg/m^3], robot_area S [m^2], velocity [m/s].
    """
    return 0.5 * drag_coefficient * density * robot_area * velocity * abs(velocity)


def buoyancy_force(density: float, robot_volume: float, gravity: float) -> float:
    """Archimedes' buoyancy F_d = rho V g [N]; density [kg/m^3], volume [m^3], gravity [m/s^2]."""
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
    add a constant force seal_friction [N]. The same value resists breakaway from rest
    (static) and motion (kinetic).
    """
    return friction_coefficient * abs(robot_mass * gravity - buoyancy) + seal_friction


def acceleration(drive_force: float, drag: float, friction: float, mass: float, velocity: float) -> float:
    """Acceleration of the moving robot dv/dt [m/s^2] from eq. (18), m_d dv/dt = F_p - R_x.

    drive_force (P_E - P_h) S [N], drag [N] and friction [N] as magnitudes against the motion,
    mass m_d [kg], velocity [m/s]. Negative when the robot decelerates; but with no forward
    velocity left, friction can hold the robot, never push it back (Coulomb stiction), so the
    acceleration is then at least zero. At rest the robot does not accelerate at all: it waits
    until :func:`breakaway_margin` turns positive (the solver's ``start`` event).
    """
    net = drive_force - drag - friction
    if velocity <= 0.0 and net < 0.0:
        return 0.0
    return net / mass


def breakaway_margin(drive_force: float, friction: float) -> float:
    """Drive force minus static friction [N]: a robot at rest starts moving where it is > 0."""
    return drive_force - friction
