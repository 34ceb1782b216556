"""The function objects of the launch case beyond the robot's force and the chamber probe: the
records ``cfd post`` verifies a run with (:mod:`pneulaunch.cfd.verify`). Written into
``system/controlDict`` by :mod:`pneulaunch.cfd.dictionaries`.
"""

from __future__ import annotations

import math

from pneulaunch.cfd.geometry import WedgeGeometry


def function_object(name: str, **entries: str) -> str:
    """One entry of ``functions`` in ``controlDict``: ``name { key value; ... }``, recorded at
    every time step unless ``writeControl`` says otherwise."""
    entries = {"writeControl": "timeStep", "writeInterval": "1"} | entries
    body = "".join(f"        {key} {value};\n" for key, value in entries.items())
    return f"    {name}\n    {{\n{body}    }}\n"


def probe_points(geometry: WedgeGeometry) -> dict[str, tuple[float, float]]:
    """Where ``flowProbes`` samples (x, r) [m]: 2 cm past the muzzle, half a robot radius
    off the axis (the jet and the slug the robot pushes out), and in the far field, midway
    out and a tenth of the water domain short of its end (its pressure should stay ambient)."""
    g = geometry
    return {
        "muzzle": (g.x_muzzle + 0.02, 0.5 * g.r_robot),
        "far_field": (g.x_far - 0.1 * (g.x_far - g.x_muzzle), 0.5 * g.r_far),
    }


def _volume_integral(name: str, operation: str, fields: str, **entries: str) -> str:
    """A ``volFieldValue`` over the whole domain: ``gasMass`` integrates alpha.air x (its
    density, the pressure), the gas's mass and, as p / (gamma - 1), its internal energy;
    ``gasVolume`` alpha.air, its volume."""
    return function_object(
        name,
        type="volFieldValue",
        libs="(fieldFunctionObjects)",
        regionType="all",
        operation=operation,
        fields=fields,
        writeFields="false",
        log="false",
        **entries,
    )


def verification_functions(geometry: WedgeGeometry, turbulence: str) -> str:
    """Function objects for the checks of ``cfd post`` (docs/cfd.md, "Verification"): the gas
    mass in the domain (the integral of alpha.air x its density) and of alpha.air x p (its
    internal energy times gamma - 1), the gas volume (:mod:`pneulaunch.cfd.balances`), probes of p, U and
    alpha.water at :func:`probe_points`, and with a wall model y+ on the walls."""
    points = " ".join(f"({x:.6g} {r:.6g} 0)" for x, r in probe_points(geometry).values())
    text = (
        _volume_integral("gasMass", "weightedVolIntegrate", "(thermo:rho.air p)", weightField="alpha.air")
        + _volume_integral("gasVolume", "volIntegrate", "(alpha.air)")
        + function_object(
            "flowProbes",
            type="probes",
            libs="(sampling)",
            fields="(p U alpha.water)",
            probeLocations=f"({points})",
        )
    )
    if turbulence != "laminar":
        text += function_object(
            "yPlus", type="yPlus", libs="(fieldFunctionObjects)", log="false", writeControl="writeTime"
        )
    return text


def seal_forces(geometry: WedgeGeometry) -> str:
    """A ``forces`` function object over the ``body`` patch in radial bins: the seal's faces
    (their centres in the middle of the gap) are alone in the outermost bin, so its last
    entry is the seal ring's force, the difference of the gas and gap water pressures on it.
    The bins are narrower than half the gap, so the robot's side (at its radius) falls short."""
    bins = math.ceil(2.0 * geometry.r_bore / (0.5 * (geometry.r_bore - geometry.r_robot)))
    return function_object(
        "sealForce",
        type="forces",
        libs="(forces)",
        patches="(body)",
        rho="rhoInf",
        rhoInf="1",
        CofR="(0 0 0)",
        binData=f"{{ nBin {bins}; direction (0 1 0); cumulative no; }}",
    )
