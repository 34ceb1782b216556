"""The coast after exit: the robot's glide along the launch axis in open water (or air).

Once its tail leaves the muzzle the robot is alone in the medium. Along the tube's axis it obeys

    (m + m_a) dv/dt = -1/2 rho C_D S v^2 - (m - rho V) g sin(theta)

with m_a = k1 rho V its open-water added mass (:func:`pneulaunch.physics.robot.
spheroid_added_mass_coefficient`), C_D its open-water drag coefficient on the cross-section S,
V its volume and theta the tube's elevation: drag and the axial component of its net weight
(weight less buoyancy). Written as dv/dt = -k v^2 - a, with

    k = rho C_D S / (2 (m + m_a))   [1/m]        a = (m - rho V) g sin(theta) / (m + m_a)   [m/s^2],

it has closed forms (:func:`coast_velocity`, :func:`coast_distance`, :func:`distance_to_speed`),
evaluated elementwise so that one call serves ten thousand designs. The motion is taken along
the axis only: the path of a horizontal shot, which curves as the net weight acts across it, is
not modelled, and the coast ends where the axial speed reaches zero (the robot then sinks,
floats or falls back; the distance stays at its largest). Cases:

- a = 0 (horizontal, or neutrally buoyant): v = v0 / (1 + k v0 t), x = ln(1 + k v0 t) / k;
- a > 0 (a net weight against the motion): v = w tan(atan(v0/w) - sqrt(a k) t), w = sqrt(a/k);
- a < 0 (pushed along, e.g. a buoyant robot shot upward): v tends to the terminal speed
  w = sqrt(-a/k) by tanh (v0 < w) or coth (v0 > w);
- k = 0 (no drag, air's default): v = v0 - a t.
"""

from __future__ import annotations

from typing import Any

import numpy as np

NO_DRAG = 1e-12  # [1/m]: k below this is taken as no drag (its closed forms divide by k)


def coast_coefficients(
    robot_mass: Any,
    added_mass: Any,
    drag_coefficient: Any,
    density: Any,
    robot_area: Any,
    robot_volume: Any,
    gravity: Any,
    sin_elevation: Any,
) -> tuple[np.ndarray, np.ndarray]:
    """(k [1/m], a [m/s^2]) of the coast dv/dt = -k v^2 - a (module docstring), elementwise.

    robot_mass and added_mass [kg], density [kg/m^3], robot_area [m^2] (the cross-section of
    C_D), robot_volume [m^3], gravity [m/s^2], sin_elevation [-].

    Examples
    --------
    >>> k, a = coast_coefficients(3.3, 0.26, 0.374, 1025.0, 7.854e-3, 3.1416e-3, 9.80665, 0.0)
    >>> round(float(k), 4), float(a)
    (0.4229, 0.0)
    """
    inertia = np.asarray(robot_mass, dtype=float) + np.asarray(added_mass, dtype=float)
    k = 0.5 * np.asarray(density) * np.asarray(drag_coefficient) * np.asarray(robot_area) / inertia
    net_weight = (np.asarray(robot_mass) - np.asarray(density) * np.asarray(robot_volume)) * np.asarray(
        gravity
    )
    return np.asarray(k, dtype=float), np.asarray(
        net_weight * np.asarray(sin_elevation) / inertia, dtype=float
    )


def _forms(v0: Any, k: Any, a: Any) -> tuple[np.ndarray, ...]:
    """Broadcast inputs, the terminal or scale speed w = sqrt(|a|/k), the rate s = sqrt(|a| k)
    [1/s] and the masks of the cases."""
    v0, k, a = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (v0, k, a)))
    drag = k > NO_DRAG
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.sqrt(np.abs(a) / np.where(drag, k, 1.0))
        s = np.sqrt(np.abs(a) * k)
    return v0, k, a, drag, w, s


def stop_time(v0: Any, k: Any, a: Any) -> np.ndarray:
    """Time [s] at which the axial speed reaches zero: inf where it never does (a <= 0), for an
    exit velocity v0 [m/s] and the coefficients of :func:`coast_coefficients`.

    >>> float(stop_time(10.0, 0.0, 9.80665))  # a vertical shot in vacuum: v0 / g
    1.0197162129779282
    """
    v0, k, a, drag, w, s = _forms(v0, k, a)
    with np.errstate(divide="ignore", invalid="ignore"):
        decel = np.where(drag, np.arctan(v0 / w) / s, v0 / a)
    return np.where(a > 0.0, decel, np.inf)


def coast_velocity(v0: Any, k: Any, a: Any, t: Any) -> np.ndarray:
    """Axial speed [m/s] at time t [s] after exit (zero once stopped), elementwise.

    >>> round(float(coast_velocity(12.0, 0.2, 0.0, 1.0)), 6)  # v0 / (1 + k v0 t)
    3.529412
    """
    v0, k, a, drag, w, s = _forms(v0, k, a)
    t = np.minimum(np.asarray(t, dtype=float), stop_time(v0, k, a))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        plain = v0 / (1.0 + k * v0 * t)
        braked = w * np.tan(np.arctan(v0 / w) - s * t)
        ratio = v0 / w
        slower = w * np.tanh(np.arctanh(np.minimum(ratio, 1.0)) + s * t)
        faster = w / np.tanh(np.arctanh(np.minimum(1.0 / ratio, 1.0)) + s * t)  # coth form
        pushed = np.where(ratio < 1.0, slower, np.where(ratio > 1.0, faster, w))
        with_drag = np.where(a > 0.0, braked, np.where(a < 0.0, pushed, plain))
        v = np.where(drag, with_drag, v0 - a * t)
    return np.maximum(v, 0.0)


def coast_distance(v0: Any, k: Any, a: Any, t: Any) -> np.ndarray:
    """Distance [m] along the axis at time t [s] after exit (the largest, once stopped).

    >>> round(float(coast_distance(12.0, 0.2, 0.0, 1.0)), 6)  # ln(1 + k v0 t) / k
    6.118877
    """
    v0, k, a, drag, w, s = _forms(v0, k, a)
    t = np.minimum(np.asarray(t, dtype=float), stop_time(v0, k, a))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        kk = np.where(drag, k, 1.0)
        plain = np.log1p(kk * v0 * t) / kk
        theta = np.arctan(v0 / w)
        braked = np.log(np.cos(theta - s * t) / np.cos(theta)) / kk
        ratio = v0 / w
        phi = np.arctanh(np.minimum(ratio, 1.0 - 1e-16))
        # ln(cosh(phi + s t) / cosh(phi)) and ln(sinh(...)/sinh(...)) written to stay finite
        slower = (s * t + np.log1p(np.exp(-2.0 * (phi + s * t))) - np.log1p(np.exp(-2.0 * phi))) / kk
        psi = np.arctanh(np.minimum(1.0 / ratio, 1.0 - 1e-16))
        faster = (s * t + np.log(-np.expm1(-2.0 * (psi + s * t))) - np.log(-np.expm1(-2.0 * psi))) / kk
        pushed = np.where(ratio < 1.0, slower, np.where(ratio > 1.0, faster, w * t))
        with_drag = np.where(a > 0.0, braked, np.where(a < 0.0, pushed, plain))
        x = np.where(drag, with_drag, v0 * t - 0.5 * a * t * t)
    return x


def distance_to_speed(v0: Any, k: Any, a: Any, speed: Any) -> np.ndarray:
    """Distance [m] along the axis until the speed falls to ``speed`` [m/s]: from v dv/dx =
    -k v^2 - a, x = ln((k v0^2 + a) / (k v^2 + a)) / (2k) (and (v0^2 - v^2)/(2a) with no drag).
    0 where v0 <= speed; inf where the speed never falls that low (pushed towards a terminal
    speed above it, or no resistance at all).

    >>> round(float(distance_to_speed(12.0, 0.2, 0.0, 0.5)), 4)  # ln(v0 / v) / k
    15.8903
    """
    v0, k, a, drag, _, _ = _forms(v0, k, a)
    v = np.broadcast_to(np.asarray(speed, dtype=float), v0.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        kk = np.where(drag, k, 1.0)
        # log1p(z)/z -> 1 keeps the small-k and small-a limits finite
        z = kk * (v0**2 - v**2) / (kk * v**2 + a)
        ratio = np.where(np.abs(z) > 1e-8, np.log1p(z) / z, 1.0 - 0.5 * z)
        with_drag = (v0**2 - v**2) / (2.0 * (kk * v**2 + a)) * ratio
        without = (v0**2 - v**2) / (2.0 * a)
        x = np.where(drag, with_drag, without)
        reachable = np.where(drag, k * v**2 + a > 0.0, a > 0.0)
    return np.where(v0 <= v, 0.0, np.where(reachable, x, np.inf))


def time_to_speed(v0: Any, k: Any, a: Any, speed: Any) -> np.ndarray:
    """Time [s] until the speed falls to ``speed`` [m/s]; 0 where v0 <= speed, inf where never.

    >>> round(float(time_to_speed(12.0, 0.2, 0.0, 0.5)), 4)  # (1/v - 1/v0) / k
    9.5833
    """
    v0, k, a, drag, w, s = _forms(v0, k, a)
    v = np.broadcast_to(np.asarray(speed, dtype=float), v0.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        plain = (1.0 / v - 1.0 / v0) / np.where(drag, k, 1.0)
        braked = (np.arctan(v0 / w) - np.arctan(v / w)) / s
        pushed = (np.arctanh(np.minimum(v / w, 1.0)) - np.arctanh(np.minimum(v0 / w, 1.0))) / s
        faster = (np.arctanh(np.minimum(w / v, 1.0)) - np.arctanh(np.minimum(w / v0, 1.0))) / s
        with_drag = np.where(a > 0.0, braked, np.where(a < 0.0, np.where(v0 > w, faster, pushed), plain))
        t = np.where(drag, with_drag, (v0 - v) / a)
    reach = distance_to_speed(v0, k, a, v)
    return np.where(v0 <= v, 0.0, np.where(np.isfinite(reach), np.abs(t), np.inf))


__all__ = [
    "coast_coefficients",
    "coast_distance",
    "coast_velocity",
    "distance_to_speed",
    "stop_time",
    "time_to_speed",
]
