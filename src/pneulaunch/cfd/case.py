"""OpenFOAM case generation for the launch: a 2D axisymmetric wedge, gas-water VOF.

:func:`write_case` writes a complete case for Debian's OpenFOAM v1912
(``docs/openfoam-v1912.md``) from the same :class:`~pneulaunch.config.LaunchConfig` as the
lumped model, in rooms of their own:

- :mod:`.geometry`: the wedge's stations and radii;
- :mod:`.dictionaries`: the mesh, zones, baffles, motion, thermophysics, numerics and
  ``Allrun`` (a moving column from the axis to the bore radius in three cellZones, ``rear``,
  ``beside`` and ``front``, with the robot a hole in it and, with ``robot.tail_seal``, a seal
  baffle at its tail; the
  open water beyond the muzzle joined to it by a ``cyclicACMI`` pair whose blockage is the
  tube wall; the column moves without topology changes);
- :mod:`.fields`: the field files, with the lumped model's valve flow as the breech inflow;
- :mod:`.metadata`: :class:`~pneulaunch.cfd.metadata.CaseMetadata`, what ``cfd run`` and
  ``cfd post`` read back.
"""

from __future__ import annotations

import dataclasses
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from pneulaunch.cfd.constant import write_constant
from pneulaunch.cfd.dictionaries import (
    DENSITY_CHANGE_PER_STEP,
    MAX_CO,
    MAX_DELTA_T_MOVING,
    chamber_values,
    set_fields_text,
    write_allrun,
    write_dictionary,
    write_mesh_dictionaries,
    write_system,
)
from pneulaunch.cfd.fields import FieldSpec, Turbulence, write_fields
from pneulaunch.cfd.geometry import RESOLUTIONS, WEDGE_SHARE, CaseShape, WedgeGeometry
from pneulaunch.cfd.inlet import JetInlet, jet_inlet
from pneulaunch.cfd.metadata import CONFIG_FILE, CaseMetadata
from pneulaunch.cfd.steps import courant_step_at_rest, largest_steps
from pneulaunch.cfd.support import choked_until, refusal, unchoked_refusal
from pneulaunch.config import LaunchConfig
from pneulaunch.parameters import ambient_pressure, friction

if TYPE_CHECKING:
    from pneulaunch.result import Result

DEFAULT_PAST = 0.0  # the run stops when the robot's tail is this far past the muzzle [m]: the exit
MIN_SQUEEZE = 0.3  # the water ahead keeps at least this share of its length at the stop
COUPLED_END_MARGIN = 1.5  # endTime of a coupled run: the lumped estimate times this


@dataclass(frozen=True)
class CaseInfo:
    """What ``write_case`` wrote: the geometry, the options and the inflow's validity."""

    path: Path
    geometry: WedgeGeometry
    resolution: str
    turbulence: str
    motion: str
    end_time: float
    choked_until: float | None  # end of the lumped model's choked valve flow [s], None if always
    hold_until: float  # coupled motion: the robot is held until the lumped breakaway [s]
    stop_displacement: float  # the run stops when the tail is this far from its start [m]


def write_case(
    config: LaunchConfig,
    case: str | Path,
    *,
    resolution: str = "coarse",
    turbulence: str = "laminar",
    motion: str = "coupled",
    lumped: Result | None = None,
    far_lengths: float = 3.0,
    far_radii: float = 10.0,
    past: float = DEFAULT_PAST,
    force: bool = False,
    turbulence_intensity: float = 0.05,
    turbulence_length: float | None = None,
    max_courant: float = MAX_CO,
    max_delta_t: float = MAX_DELTA_T_MOVING,
    max_density_change: float = DENSITY_CHANGE_PER_STEP,
    start: str | None = None,
    allow_unchoked: bool = False,
    fixed_delta_t: float | None = None,
    charge: Charge | None = None,
    shape: CaseShape | None = None,
) -> CaseInfo:
    """Write a complete OpenFOAM case for ``config`` into ``case`` (run it with ``./Allrun``).

    A folder that holds an earlier run (written times, logs, a mesh) is refused unless
    ``force``, which empties it first: a new case must not resume from another's times.

    The run is meant to stop once the robot's tail is ``past`` [m] beyond the muzzle
    (``pneulaunch cfd run`` watches for it; ``endTime`` is the lumped estimate of that moment,
    with a margin for a coupled run).

    ``far_lengths`` and ``far_radii`` size the water domain beyond the muzzle (tube lengths,
    robot diameters). With realizableKE, ``turbulence_intensity`` [-] (of the lumped exit
    velocity for the still water at t = 0, of the local velocity at the breech inlet) and
    ``turbulence_length`` [m] (default 0.07 bore diameters, the pipe-flow mixing length) give k
    and epsilon (:func:`pneulaunch.cfd.fields.turbulence_state`). ``max_courant``: the time
    step's Courant limit (0.9 by default; 0.5 or 0.25 for a reference, docs/cfd.md);
    ``max_delta_t`` [s] the largest step once the robot moves (2e-4; 4e-4 halves the coarse
    launch's cost at +0.16 % of the exit velocity). ``max_density_change`` [-] caps the step
    of each stage further so that the lumped chamber's density changes by at most this share in
    one step (the breech inflow lags the density by a step: docs/cfd.md, "Balances").
    ``start``: ``"rest"`` runs the case from t = 0, the robot at rest while the chamber fills;
    ``"breakaway"`` begins at the lumped breakaway with the chamber in the lumped state there
    (a sealed robot's chamber is then a closed vessel filled by the inflow, which the lumped
    model integrates exactly; the robot is freed there; docs/cfd.md, "Balances"): a robot with
    a tail seal only. Default: ``rest``.
    A config the case cannot represent is refused (:func:`pneulaunch.cfd.support.refusal`), and
    so is a design whose lumped valve unchokes unless ``allow_unchoked``. ``fixed_delta_t`` [s]
    runs every stage at that fixed step instead of the Courant-limited one (a time study:
    docs/cfd.md, "Time step"). ``charge``: the chamber starts charged and the breech is
    closed (no inflow; the Lagrange ballistic problem, :mod:`pneulaunch.cfd.canonical`).
    ``shape``: the assumptions shared with the lumped model, to measure them
    (:class:`~pneulaunch.cfd.geometry.CaseShape`: cells across the gap, an orifice jet inlet, a
    tube-end muzzle); default one gap cell, the bore inlet, a flat muzzle wall.
    ``turbulence``: ``laminar`` or ``realizableKE`` (the paper's). ``motion``: ``coupled``
    (6-DOF along the axis, mass scaled to the wedge) or ``prescribed`` (the robot follows the
    lumped model's displacement). ``robot.tail_seal`` chooses the robot, in the case as in the
    lumped model: with a tail seal ring (a baffle across the gap at the tail, part of the ``body``
    patch, so the gas pushes on the bore area and the gap water moves with the robot) or
    without (the paper's robot: the gap open to the water, gas can blow by). The lumped run
    behind the case (``lumped``, else simulated here) is the same config. The gas enters at the
    breech with the lumped model's valve mass flow and cylinder temperature: while the valve is
    choked (tube below 0.528 of the cylinder pressure for air) that flow depends on the
    cylinder state alone, which the lumped model computes exactly, so it is the same inflow the
    CFD would get from a coupled valve.

    Coupled motion has stages, because OpenFOAM's 6-DOF body has no static friction: the robot
    is held (zero displacement) until the flow's force beats the friction (``pneulaunch cfd
    run``; ``Allrun``: the lumped breakaway time), then the ``body`` patch switches to
    ``sixDoFRigidBodyDisplacement`` (``system/bodyMotion``), with the running friction (Coulomb
    plus seal, wedge share) as a constant backward force until the tail leaves the tube.
    """
    # long: the docstring is the case's one description (options, the robot, the inflow, the
    # stages); the body only checks the options and writes each part by its own function.
    _check_choices(resolution, turbulence, motion)
    _check_numerics(max_delta_t, max_courant, turbulence_intensity, turbulence_length)
    start = _start_of(config, start)
    if fixed_delta_t is not None and not 0.0 < fixed_delta_t <= 1e-2:
        raise ValueError(f"fixed_delta_t: must be a time step > 0 s and <= 0.01 s, got {fixed_delta_t!r}")
    if not 0.0 < max_density_change < 1.0:
        raise ValueError(f"max_density_change: must be a share > 0 and < 1, got {max_density_change!r}")
    _check_domain(config, past, far_lengths, far_radii)
    shape = shape or CaseShape()
    if shape.gap_cells > 1 and config.robot.tail_seal:
        raise ValueError(
            "gap_cells: more than one cell across the gap needs robot.tail_seal = false (the seal "
            "force is read from the one radial bin of a one-cell seal ring; docs/cfd.md)"
        )
    if (refused := refusal(config)) is not None:
        raise ValueError(refused)
    case = Path(case)
    _empty_for_a_new_case(case, force)
    from pneulaunch.output import write_text, writing
    from pneulaunch.simulation import simulate

    result = lumped if lumped is not None else simulate(config)
    stages = _stages(config, result, motion, past)
    if charge is not None:  # no inflow: free from t = 0 to the given end
        stages = _Stages(charge.end_time, stages.stop_displacement, None, 0.0, 0.0)
    if not allow_unchoked and (refused := unchoked_refusal(stages.choked_until)) is not None:
        raise ValueError(refused)
    if start == "breakaway" and stages.motion_start <= 0.0:
        start = "rest"  # nothing holds the robot: the run begins moving
    with writing(case):  # one setup at a time; cfd run holds it too
        geometry = write_mesh_dictionaries(
            config, case, resolution, far_lengths=far_lengths, far_radii=far_radii, shape=shape
        )
        jet = jet_inlet(config, geometry.r_inlet)
        courant = courant_step_at_rest(
            config, result, stages.motion_start, RESOLUTIONS[resolution][0], max_courant, jet
        )
        steps = largest_steps(result, stages.motion_start, max_delta_t, max_density_change, courant)
        inputs = _turbulence_inputs(config, result, turbulence, turbulence_intensity, turbulence_length)
        _write_dictionaries(
            case,
            config,
            geometry,
            result,
            stages,
            inputs,
            turbulence,
            motion,
            max_courant,
            steps,
            fixed_delta_t,
            charge,
            jet,
        )
        begin = 0.0
        if start == "breakaway":
            begin = stages.motion_start
            _write_breakaway_state(case, geometry, result, begin)
        metadata = _metadata(config, geometry, result, stages, inputs, resolution, turbulence, motion, steps)
        dataclasses.replace(
            metadata,
            start=start,
            begin_time=begin,
            fixed_delta_t=fixed_delta_t,
            fixed_step_at_rest=_fixed_at_rest(config, stages),
            gap_cells=shape.gap_cells,
            inlet=shape.inlet,
            inlet_radius=geometry.r_inlet,
            inlet_momentum_ratio=jet.momentum_ratio(result) if jet is not None else None,
            muzzle=shape.muzzle,
            tube_outer_radius=geometry.r_outer,
        ).write(case)
        write_text(case / CONFIG_FILE, config.to_toml())
        return CaseInfo(case, geometry, resolution, turbulence, motion, *stages.of_case_info())


@dataclass(frozen=True)
class Charge:
    """A chamber charged at t = 0 behind a closed breech (the Lagrange ballistic problem): the
    gas's initial ``pressure`` [Pa] (at the cylinder temperature) and the run's ``end_time`` [s]."""

    pressure: float
    end_time: float


class _Stages(NamedTuple):
    """The timeline of a case, from the lumped run: when it ends, where the robot stops, how
    long the valve is choked, and the rest stage of a coupled run."""

    end_time: float  # [s]
    stop_displacement: float  # the run stops when the tail is this far from its start [m]
    choked_until: float | None  # end of the lumped model's choked valve flow [s], None if always
    motion_start: float  # where the run's first stage ends: the lumped robot starts to move (0: none)
    hold_until: float  # coupled motion: the robot is held until then [s]

    def of_case_info(self) -> tuple[float, float | None, float, float]:
        """The stages' fields of :class:`CaseInfo`, in its order."""
        return self.end_time, self.choked_until, self.hold_until, self.stop_displacement


def _check_choices(resolution: str, turbulence: str, motion: str) -> None:
    """Refuse a resolution, turbulence model or motion :func:`write_case` does not know."""
    if resolution not in RESOLUTIONS:
        raise ValueError(f"resolution: must be one of {', '.join(RESOLUTIONS)}, got {resolution!r}")
    if turbulence not in ("laminar", "realizableKE"):
        raise ValueError(f"turbulence: must be 'laminar' or 'realizableKE', got {turbulence!r}")
    if motion not in ("prescribed", "coupled"):
        raise ValueError(f"motion: must be 'prescribed' or 'coupled', got {motion!r}")


def _start_of(config: LaunchConfig, start: str | None) -> str:
    """Where the run begins (``write_case``'s ``start``): checked, or the default for the robot."""
    start = start or "rest"
    if start not in ("rest", "breakaway"):
        raise ValueError(f"start: must be 'rest' or 'breakaway', got {start!r}")
    if start == "breakaway" and not config.robot.tail_seal:
        raise ValueError(
            "start: 'breakaway' needs robot.tail_seal = true (an open gap moves water while the robot "
            "is held, which only the CFD resolves); use 'rest'"
        )
    return start


def _check_numerics(
    max_delta_t: float, max_courant: float, turbulence_intensity: float, turbulence_length: float | None
) -> None:
    """Refuse a time step, Courant limit or turbulence input out of its range."""
    if not 0.0 < max_delta_t <= 1e-2:
        raise ValueError(f"max_delta_t: must be a time step > 0 s and <= 0.01 s, got {max_delta_t!r}")
    if not 0.0 < max_courant <= 2.0:
        raise ValueError(f"max_courant: must be > 0 and <= 2, got {max_courant!r}")
    if not 0.0 < turbulence_intensity < 1.0:
        raise ValueError(f"turbulence_intensity: must be between 0 and 1, got {turbulence_intensity!r}")
    if turbulence_length is not None and not turbulence_length > 0.0:
        raise ValueError(f"turbulence_length: must be a length > 0 m, got {turbulence_length!r}")


def _check_domain(config: LaunchConfig, past: float, far_lengths: float, far_radii: float) -> None:
    """Refuse a stop before the muzzle, a water domain too small for the travel, and a config
    the case cannot mesh (no gap around the robot) or fill (no water)."""
    if not past >= 0.0:
        raise ValueError(f"past: must be a distance >= 0 m beyond the muzzle, got {past!r}")
    if not far_radii >= 2.0:
        raise ValueError(
            f"far_radii: the water domain's radius must be >= 2 robot diameters, got {far_radii!r}"
        )
    # the water ahead of the robot is squeezed as it travels: keep 30 % of it at the stop
    shortest = (
        (config.tube.length + past) / (1.0 - MIN_SQUEEZE) + config.robot.length
    ) / config.tube.length - 1
    if not far_lengths >= shortest:
        raise ValueError(
            f"far_lengths: the water domain beyond the muzzle must be > {shortest:.3g} tube lengths "
            f"for the robot to travel {past:g} m past the muzzle, got {far_lengths!r}"
        )
    if config.robot.diameter >= config.tube.diameter:
        raise ValueError(
            "robot.diameter: the CFD case needs a gap between the robot and the bore (its mesh has the "
            f"gap strip); got {config.robot.diameter:g} m in a {config.tube.diameter:g} m bore"
        )


def _empty_for_a_new_case(case: Path, force: bool) -> None:
    """Refuse a folder that holds an earlier run unless ``force``, which empties it."""
    earlier = results_in(case)
    if earlier and not force:
        raise ValueError(
            f"--case {case}: holds an earlier run ({', '.join(earlier[:3])}{', ...' * (len(earlier) > 3)}); "
            "--force empties it first, or choose another --case"
        )
    if force and case.exists():
        shutil.rmtree(case)


def _write_breakaway_state(case: Path, geometry: WedgeGeometry, result: Result, time: float) -> None:
    """``system/setFieldsDict.breakaway``: the chamber at the lumped tube's pressure and
    temperature at ``time`` [s], the breakaway (``cfd run`` applies it to that written time,
    :func:`pneulaunch.cfd.run.start_at_breakaway`)."""
    pressure = float(np.interp(time, result["time"], result["tube_pressure"]))
    temperature = float(np.interp(time, result["time"], result["tube_temperature"]))
    text = set_fields_text(geometry, chamber_values(pressure, temperature))
    write_dictionary(case, "system/setFieldsDict.breakaway", "dictionary", text)


def _stages(config: LaunchConfig, result: Result, motion: str, past: float) -> _Stages:
    """The case's timeline from the lumped run ``result``: the end is the lumped estimate of the
    tail's reaching ``past`` beyond the muzzle (with a margin for a coupled run, whose robot
    may be slower: the run stops on position); a coupled robot is held until the lumped
    breakaway."""
    stop_displacement = config.tube.length + past
    end_time = _time_to_reach(result, stop_displacement)
    if motion == "coupled":
        end_time *= COUPLED_END_MARGIN  # the CFD robot may be slower; the run stops on position
    unchokes = choked_until(result)
    start = result.summary["start_time_s"]
    # the run's first stage ends where the lumped robot starts to move (0: no such stage)
    motion_start = float(start) if start and start < end_time else 0.0
    hold_until = motion_start if motion == "coupled" else 0.0
    return _Stages(end_time, stop_displacement, unchokes, motion_start, hold_until)


def _turbulence_inputs(
    config: LaunchConfig, result: Result, turbulence: str, intensity: float, length: float | None
) -> Turbulence | None:
    """The k-epsilon inputs of a realizableKE case (None when laminar): the intensity of the
    lumped exit velocity (else its peak velocity), the length 0.07 bore diameters by default."""
    if turbulence != "realizableKE":
        return None
    speed = result.summary["exit_velocity_m_s"] or float(np.max(result["velocity"])) or 1.0
    length = length if length is not None else 0.07 * config.tube.diameter
    return Turbulence(intensity, length, float(speed))


def _write_dictionaries(
    case: Path,
    config: LaunchConfig,
    geometry: WedgeGeometry,
    result: Result,
    stages: _Stages,
    inputs: Turbulence | None,
    turbulence: str,
    motion: str,
    max_courant: float,
    steps: tuple[float, float],
    fixed_delta_t: float | None = None,
    charge: Charge | None = None,
    jet: JetInlet | None = None,
) -> None:
    """Write the field files, ``constant``, ``system`` and ``Allrun``; ``steps``: the largest
    time steps at rest and moving [s]; ``fixed_delta_t`` [s] a fixed step instead; ``charge``
    a chamber charged at t = 0 behind a closed breech; ``jet`` an orifice inlet."""
    spec = FieldSpec(
        ambient_pressure(config),
        config.cylinder.temperature,
        WEDGE_SHARE,
        turbulence,
        motion,
        stages.end_time,
        stages.hold_until,
        inputs,
        inflow=charge is None,
        jet=jet,
        inflow_steps=(fixed_delta_t, fixed_delta_t)
        if fixed_delta_t
        else steps
        if _fixed_at_rest(config, stages)
        else None,
        motion_start=stages.motion_start,
    )
    write_fields(case, config, geometry, result, spec)
    write_constant(case, config, turbulence, at_rest_first=stages.motion_start > 0.0)
    write_system(
        case,
        geometry,
        stages.end_time,
        stages.motion_start,
        sealed=config.robot.tail_seal,
        turbulence=turbulence,
        max_courant=max_courant,
        max_delta_t_at_rest=steps[0],
        fixed_delta_t=fixed_delta_t,
        chamber_state=None if charge is None else (charge.pressure, config.cylinder.temperature),
        fixed_at_rest=_fixed_at_rest(config, stages),
    )
    write_allrun(case, stages.end_time, stages.motion_start, coupled=motion == "coupled")


def _fixed_at_rest(config: LaunchConfig, stages: _Stages) -> bool:
    """Whether the held stage runs at a fixed step with an inflow table made for it: a robot
    with a tail seal (its held chamber is fed by the inflow alone) that is held at all; an open
    gap's water leaves at a speed the lumped model does not know (docs/cfd.md, "Balances")."""
    return config.robot.tail_seal and stages.motion_start > 0.0


def _metadata(
    config: LaunchConfig,
    geometry: WedgeGeometry,
    result: Result,
    stages: _Stages,
    inputs: Turbulence | None,
    resolution: str,
    turbulence: str,
    motion: str,
    steps: tuple[float, float],
) -> CaseMetadata:
    """What ``cfd run`` and ``cfd post`` read back about the case."""
    return CaseMetadata(
        tube_length=config.tube.length,
        robot_length=config.robot.length,
        centre_of_mass=0.5 * (geometry.x_tail + geometry.x_head),
        ambient_pressure=ambient_pressure(config),
        resolution=resolution,
        turbulence=turbulence,
        motion=motion,
        end_time=stages.end_time,
        hold_until=stages.hold_until,
        motion_start=stages.motion_start,
        stop_displacement=stages.stop_displacement,
        friction_force=friction(config),
        wedge_share=WEDGE_SHARE,
        choked_until=stages.choked_until,
        lumped_exit_time_s=result.summary["exit_time_s"],
        lumped_exit_velocity_m_s=result.summary["exit_velocity_m_s"],
        robot_mass=config.robot.mass,
        tail_seal=config.robot.tail_seal,
        turbulence_intensity=inputs.intensity if inputs else None,
        turbulence_length=inputs.length if inputs else None,
        turbulence_speed=inputs.speed if inputs else None,
        initial_k=inputs.k if inputs else None,
        initial_epsilon=inputs.epsilon if inputs else None,
        max_delta_t_at_rest=steps[0],
        max_delta_t_moving=steps[1],
    )


def results_in(case: Path) -> list[str]:
    """What in a case folder an earlier run wrote: written times after 0, logs, meshes,
    processor folders, post-processing."""
    from pneulaunch.cfd.metadata import is_time_folder

    if not case.is_dir():
        return []
    found = []
    for entry in sorted(case.iterdir(), key=lambda e: e.name):
        name = entry.name
        if (
            (is_time_folder(name) and float(name) > 0)
            or name.startswith(("log.", "processor"))
            or name in ("postProcessing", "0.orig")
            or (name == "constant" and (entry / "polyMesh").exists())
        ):
            found.append(name)
    return found


def _time_to_reach(result: Result, displacement: float) -> float:
    """When the lumped robot's tail is ``displacement`` [m] from its start [s]: interpolated in
    the tube, extrapolated at the exit velocity beyond it; the simulated time if it stalls."""
    x, t = result["displacement"], result["time"]
    if not result.exited:
        return float(t[-1])
    if displacement <= x[-1]:
        return float(np.interp(displacement, x, t))
    return float(t[-1] + (displacement - x[-1]) / max(result["velocity"][-1], 1e-9))
