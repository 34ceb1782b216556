"""The field files of the launch case (``0/``): initial values and boundary conditions.

The inflow at the breech is the lumped model's valve mass flow (the wedge's share) and
cylinder temperature as time tables; the robot's ``pointDisplacement`` is held, 6-DOF or
prescribed (the lumped displacement) as :class:`FieldSpec` says.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pneulaunch.cfd.dictionaries import body_motion, write_dictionary
from pneulaunch.cfd.geometry import WedgeGeometry
from pneulaunch.cfd.inlet import JetInlet, bore_face_density
from pneulaunch.config import LaunchConfig
from pneulaunch.output import write_text
from pneulaunch.result import Result

PATCHES = (
    "breech",
    "breechWall",  # only with an orifice inlet; a field's entry for an absent patch is unused
    "body",
    "ACMI1_couple",
    "ACMI1_blockage",
    "ACMI2_couple",
    "ACMI2_blockage",
    "muzzleWall",
    "outlet",
    "front",
    "back",
)
WALLS = ("breech", "breechWall", "body", "ACMI1_blockage", "ACMI2_blockage", "muzzleWall")
TABLE_POINTS = 400  # rows of the time tables taken from the lumped model


def _field(case: Path, name: str, cls: str, dims: str, internal: str, bcs: dict[str, str]) -> None:
    """Write ``0/name``: wedge and AMI patches automatically, the others from ``bcs``
    (by patch name, or ``"wall"`` for the walls not named)."""
    entries = []
    for patch in PATCHES:
        if patch in ("front", "back"):
            bc = "type wedge;"
        elif patch.endswith("_couple"):
            bc = f"type cyclicACMI; value {internal};"
        else:
            bc = bcs.get(patch) or bcs["wall"]
        entries.append(f"    {patch}\n    {{\n        {bc}\n    }}")
    body = (
        f"dimensions {dims};\ninternalField {internal};\nboundaryField\n{{\n" + "\n".join(entries) + "\n}\n"
    )
    write_dictionary(case, f"0/{name}", cls, body)


def _table(times: np.ndarray, values: np.ndarray, vector: bool = False) -> str:
    """An OpenFOAM ``table`` of (time value) rows, held constant after the last one."""
    step = max(1, len(times) // TABLE_POINTS)
    index = list(range(0, len(times), step))
    if index[-1] != len(times) - 1:
        index.append(len(times) - 1)
    pairs = [(times[i], values[i]) for i in index]
    pairs.append((max(1e3, 10 * times[-1]), values[-1]))
    rows = [f"({t:.8g} ({v:.10g} 0 0))" if vector else f"({t:.8g} {v:.10g})" for t, v in pairs]
    return "table (" + " ".join(rows) + ")"


TABLE_ROW = re.compile(r"\(([-+0-9.eE]+) \(?([-+0-9.eE]+)")


def read_table(path: Path, entry: str) -> np.ndarray:
    """The (time, value) rows [s, SI] of the ``table`` that follows ``entry`` in the file
    ``path``, as :func:`_table` writes it (for a vector, its x component). Read here rather than
    by foamlib, which takes about a minute for 400 rows of a vector table."""
    text = path.read_text(encoding="utf-8")
    start = text.index("table (", text.index(f"\n    {entry}\n"))
    end = text.index(");", start)
    return np.array([(float(t), float(v)) for t, v in TABLE_ROW.findall(text[start + 7 : end])])


C_MU = 0.09  # the k-epsilon models' constant (Launder & Spalding 1974)


def turbulence_state(speed: float, intensity: float, length: float) -> tuple[float, float]:
    """Turbulent kinetic energy k [m^2/s^2] and dissipation rate epsilon [m^2/s^3] from a
    turbulence intensity I [-] of a speed U [m/s] and a length scale l [m]:
    k = 3/2 (I U)^2, epsilon = C_mu^(3/4) k^(3/2) / l (the relations OpenFOAM's
    ``turbulentIntensityKineticEnergyInlet`` and ``turbulentMixingLengthDissipationRateInlet``
    apply at an inlet; Versteeg & Malalasekera, *An Introduction to CFD*, 2nd ed., eq. 3.49).

    Examples
    --------
    5 % of 12.8 m/s, l = 0.07 x a 102 mm bore:

    >>> k, eps = turbulence_state(12.8, 0.05, 0.07 * 0.102)
    >>> round(k, 4), round(eps, 2), round(C_MU * k * k / eps, 5)  # and the eddy viscosity
    (0.6144, 11.08, 0.00307)
    """
    k = 1.5 * (intensity * speed) ** 2
    return k, C_MU**0.75 * k**1.5 / length


@dataclass(frozen=True)
class Turbulence:
    """The k-epsilon inputs of a case: ``intensity`` [-] of the ``speed`` [m/s] (the lumped
    model's exit velocity, the flow's scale), ``length`` [m]; ``k`` and ``epsilon`` of the
    still water at t = 0 from them (:func:`turbulence_state`). The breech inlet applies the same
    intensity and length to its own velocity."""

    intensity: float
    length: float
    speed: float

    @property
    def k(self) -> float:
        return turbulence_state(self.speed, self.intensity, self.length)[0]

    @property
    def epsilon(self) -> float:
        return turbulence_state(self.speed, self.intensity, self.length)[1]


@dataclass(frozen=True)
class FieldSpec:
    """What the field files depend on besides the lumped run: SI units.

    ``ambient_pressure`` [Pa] fills the domain; ``temperature`` [K] is the initial one;
    ``wedge_share`` is the wedge's fraction of the full circle; ``end_time`` [s] the run's end
    (a prescribed motion goes on at the exit velocity until then); ``hold_until`` [s] > 0 holds
    a coupled robot at rest until released by ``pneulaunch cfd run``.
    """

    ambient_pressure: float
    temperature: float
    wedge_share: float
    turbulence: str
    motion: str
    end_time: float
    hold_until: float
    turbulence_inputs: Turbulence | None = None  # realizableKE: its k and epsilon
    inflow: bool = True  # False: the breech is a closed adiabatic wall (a chamber charged at t = 0)
    jet: JetInlet | None = None  # an orifice inlet (the breech patch its disc); None: the whole bore
    # the time steps [s] at rest (before ``motion_start`` [s]) and moving, by which the bore
    # inlet's mass flow table is made for (:func:`step_inflow`);
    # None: the table is the lumped flow as it is
    inflow_steps: tuple[float, float] | None = None
    motion_start: float = 0.0


def write_fields(
    case: Path, config: LaunchConfig, geometry: WedgeGeometry, lumped: Result, spec: FieldSpec
) -> None:
    """Write every field file of ``0/`` for the lumped run ``lumped`` (its valve flow, cylinder
    temperature and, for a prescribed motion, displacement)."""
    _write_flow_fields(case, lumped, spec)
    _write_point_displacement(case, config, geometry, lumped, spec)
    if spec.turbulence == "realizableKE":
        _write_turbulence_fields(case, config, spec)


def _write_flow_fields(case: Path, result: Result, spec: FieldSpec) -> None:
    """The phase fraction, pressures, temperatures and velocity: the domain at rest at the
    ambient pressure, the breech's inflow the wedge's share of the lumped valve flow at the
    lumped cylinder temperature (the gas chamber itself is set by setFields), or with an
    orifice inlet the throat's state (:mod:`pneulaunch.cfd.inlet`)."""
    p_h, t0 = spec.ambient_pressure, spec.temperature
    time = result["time"]
    flow = result["valve_mass_flow"] * spec.wedge_share  # the wedge's share of the flow
    if spec.inflow_steps is not None:
        steps = np.where(time <= spec.motion_start, *spec.inflow_steps)
        flow = step_inflow(time, flow, bore_face_density(result, 1.0), steps)  # up to a constant
    inflow = _table(time, flow)
    inlet = {  # the bore inlet: the mass flow at the cylinder temperature (slow: static = total)
        "U": f"type flowRateInletVelocity; massFlowRate {inflow}; rhoInlet 1; value uniform (0 0 0);",
        "T": f"type uniformFixedValue; uniformValue {_table(time, result['cylinder_temperature'])}; "
        f"value uniform {t0};",
    }
    if spec.jet is not None:  # the orifice's sonic jet: pressure, velocity and temperature fixed
        pressure, velocity, temperature = spec.jet.face_state(result)
        inlet = {
            "U": f"type uniformFixedValue; uniformValue {_table(time, velocity, vector=True)}; "
            "value uniform (0 0 0);",
            "T": f"type uniformFixedValue; uniformValue {_table(time, temperature)}; value uniform {t0};",
            "p_rgh": f"type uniformFixedValue; uniformValue {_table(time, pressure)}; "
            f"value uniform {p_h:.10g};",
        }
    bcs = {
        "wall": "type zeroGradient;",
        "breech": "type fixedValue; value uniform 0;",
        "outlet": "type inletOutlet; inletValue uniform 1; value uniform 1;",
    }
    _field(case, "alpha.water", "volScalarField", "[0 0 0 0 0 0 0]", "uniform 1", bcs)
    bcs = {
        "wall": f"type fixedFluxPressure; value uniform {p_h:.10g};",
        "outlet": f"type fixedValue; value uniform {p_h:.10g};",
    }
    if spec.inflow and "p_rgh" in inlet:
        bcs["breech"] = inlet["p_rgh"]
    _field(case, "p_rgh", "volScalarField", "[1 -1 -2 0 0 0 0]", f"uniform {p_h:.10g}", bcs)
    bcs = {"wall": f"type calculated; value uniform {p_h:.10g};"}
    _field(case, "p", "volScalarField", "[1 -1 -2 0 0 0 0]", f"uniform {p_h:.10g}", bcs)
    outlet_t = f"type inletOutlet; inletValue uniform {t0}; value uniform {t0};"
    for name in ("T", "T.air", "T.water"):
        bcs = {"wall": "type zeroGradient;", "outlet": outlet_t}
        if name == "T" and spec.inflow:
            bcs["breech"] = inlet["T"]
        _field(case, name, "volScalarField", "[0 0 0 1 0 0 0]", f"uniform {t0}", bcs)
    bcs = {
        "wall": "type noSlip;",
        "body": "type movingWallVelocity; value uniform (0 0 0);",
        "breech": inlet["U"] if spec.inflow else "type noSlip;",
        "outlet": "type pressureInletOutletVelocity; value uniform (0 0 0);",
    }
    _field(case, "U", "volVectorField", "[0 1 -1 0 0 0 0]", "uniform (0 0 0)", bcs)


def step_inflow(time: np.ndarray, mass_flow: np.ndarray, density: np.ndarray, step: np.ndarray) -> np.ndarray:
    """The mass flow table [kg/s] that makes OpenFOAM's ``flowRateInletVelocity`` let in the
    lumped ``mass_flow`` [kg/s] over ``time`` [s] when it runs at steps ``step`` [s].

    Two things sit between a table and the gas a step lets in (docs/cfd.md, "Balances"):

    - the table is read at the step's end, t_n, and held over the step: a rising flow lets in
      m_dot(t_n) dt, not its integral (on the minirobot's 20 ms valve opening 1.2 % too much of
      the gas let in at 2.8e-4 s steps). The table is the step's mean flow,
      (M(t) - M(t - dt)) / dt with M the lumped inflow's integral;
    - the condition makes the face velocity from the face density of the step before,
      rho_{n-1}, and the flux then carries the new step's, rho_n: a step lets in
      m_dot rho_n / rho_{n-1}. The table is multiplied by rho(t - dt) / rho(t), with ``density``
      the face's density over ``time`` up to a constant (the lumped tube pressure over the
      cylinder temperature: the face's pressure is the chamber's, its temperature the inflow's).

    What remains is of second order in the step."""
    from scipy.integrate import cumulative_trapezoid

    let_in = cumulative_trapezoid(mass_flow, time, initial=0.0)
    mean = (let_in - np.interp(time - step, time, let_in)) / step
    return mean * np.interp(time - step, time, density) / density


def _write_point_displacement(
    case: Path, config: LaunchConfig, geometry: WedgeGeometry, result: Result, spec: FieldSpec
) -> None:
    """The mesh motion's ``pointDisplacement``: the robot follows the lumped displacement
    (prescribed; on at the exit velocity past the muzzle), or is a 6-DOF body (coupled), held
    at rest until released when ``spec.hold_until`` > 0 (its motion then in ``system/bodyMotion``)."""
    if spec.motion == "prescribed":
        time, end_time = result["time"], spec.end_time
        t, x = time, result["displacement"]
        if result.exited and end_time > t[-1]:  # on at the exit velocity past the muzzle
            t = np.append(t, end_time)
            x = np.append(x, x[-1] + result["velocity"][-1] * (end_time - time[-1]))
        body = f"type uniformFixedValue; uniformValue {_table(t, x, vector=True)};"
    else:
        body = body_motion(config, geometry)
        if spec.hold_until > 0.0:
            # held until breakaway; `pneulaunch cfd run` (or Allrun) then sets system/bodyMotion
            write_text(case / "system" / "bodyMotion", body + " value uniform (0 0 0);\n")
            body = "type uniformFixedValue; uniformValue constant (0 0 0);"
    bcs = {
        "wall": "type fixedValue; value uniform (0 0 0);",
        "outlet": "type fixedValue; value uniform (0 0 0);",
        "body": body + " value uniform (0 0 0);",
        "ACMI1_blockage": "type calculated; value uniform (0 0 0);",
    }
    _field(case, "pointDisplacement", "pointVectorField", "[0 1 0 0 0 0 0]", "uniform (0 0 0)", bcs)


def _write_turbulence_fields(case: Path, config: LaunchConfig, spec: FieldSpec) -> None:
    """k, epsilon, nut and alphat of a realizableKE case, with wall functions.

    They start from a stated intensity and length scale (not a quiescent 1e-6, a time scale of
    1 s and an eddy viscosity of 9e-8 m^2/s: laminar in effect); the inlet applies them to its
    own velocity."""
    inputs = spec.turbulence_inputs or Turbulence(0.05, 0.07 * config.tube.diameter, 10.0)
    k0, eps0 = f"{inputs.k:.6g}", f"{inputs.epsilon:.6g}"
    bcs = {
        "wall": f"type kqRWallFunction; value uniform {k0};",
        "breech": f"type turbulentIntensityKineticEnergyInlet; intensity {inputs.intensity:.6g}; "
        f"value uniform {k0};",
        "outlet": f"type inletOutlet; inletValue uniform {k0}; value uniform {k0};",
    }
    _field(case, "k", "volScalarField", "[0 2 -2 0 0 0 0]", f"uniform {k0}", bcs)
    bcs = {
        "wall": f"type epsilonWallFunction; value uniform {eps0};",
        "breech": f"type turbulentMixingLengthDissipationRateInlet; mixingLength {inputs.length:.6g}; "
        f"value uniform {eps0};",
        "outlet": f"type inletOutlet; inletValue uniform {eps0}; value uniform {eps0};",
    }
    _field(case, "epsilon", "volScalarField", "[0 2 -3 0 0 0 0]", f"uniform {eps0}", bcs)
    bcs = {
        "wall": "type nutkWallFunction; value uniform 0;",
        "breech": "type calculated; value uniform 0;",
        "outlet": "type calculated; value uniform 0;",
    }
    _field(case, "nut", "volScalarField", "[0 2 -1 0 0 0 0]", "uniform 0", bcs)
    bcs = {
        "wall": "type compressible::alphatWallFunction; Prt 0.85; value uniform 0;",
        "breech": "type calculated; value uniform 0;",
        "outlet": "type calculated; value uniform 0;",
    }
    _field(case, "alphat", "volScalarField", "[1 -1 -1 0 0 0 0]", "uniform 0", bcs)
