"""Running a launch case with OpenFOAM: meshing, serial or parallel solve, progress, errors.

Debian's OpenFOAM v1912 needs only ``WM_PROJECT_DIR=/usr/share/openfoam`` in the environment;
``mpirun`` as root needs ``--allow-run-as-root``; ``scotch`` is a stub, so decomposition is
``hierarchical`` (all in ``docs/openfoam-v1912.md``). Every OpenFOAM program starts through the
launcher of :mod:`pneulaunch.cfd.parallel` (here, or as a job step of a Slurm allocation), which
also cuts the case for a parallel run.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path

from pneulaunch.cfd import dictionaries
from pneulaunch.cfd.dictionaries import MOVING_MESH, P_RGH_AT_REST, P_RGH_MOVING, SOLVER, write_interval
from pneulaunch.cfd.metadata import METADATA_FILE, CaseMetadata, foamlib, is_time_folder
from pneulaunch.cfd.parallel import (
    DECOMPOSE_SETS,
    column_share,
    decomposition,
    launching,
    parallel_command,
    serial_command,
)
from pneulaunch.cfd.watch import LaunchWatcher
from pneulaunch.cfd.watch import set_control as _set_control

DEFAULT_PROJECT_DIR = "/usr/share/openfoam"
TIME_TOLERANCE = 1e-6  # relative: written time names carry 8 significant digits


class CFDError(RuntimeError):
    """OpenFOAM failed; the message ends with the tail of the log."""


def environment() -> dict[str, str]:
    """The process environment with WM_PROJECT_DIR set (Debian's OpenFOAM needs it)."""
    env = dict(os.environ)
    env.setdefault("WM_PROJECT_DIR", DEFAULT_PROJECT_DIR)
    return env


def openfoam_available() -> bool:
    """Whether the OpenFOAM solver and utilities are on the PATH."""
    return all(shutil.which(tool) for tool in (SOLVER, "blockMesh", "topoSet", "setFields"))


def _tail(path: Path, lines: int = 25) -> str:
    try:
        text = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError:
        return "(no log)"
    return "\n".join(text[-lines:])


def _utility(case: Path, *command: str, log_name: str | None = None) -> None:
    log = case / f"log.{log_name or command[0]}"
    with log.open("w") as out:
        done = subprocess.run(
            serial_command(command), cwd=case, stdout=out, stderr=subprocess.STDOUT, env=environment()
        )
    if done.returncode != 0:
        raise CFDError(f"{command[0]} failed (exit {done.returncode}); end of {log}:\n{_tail(log)}")


MESHED = "log.setFields"  # the last step of meshing; a case with it is meshed
MESHED_FROM = "log.pneulaunch-mesh"  # the hash of the set-up files the mesh was made from
RELEASED = "log.pneulaunch-release"  # when a coupled robot was freed [s]: its breakaway


def setup_hash(case: Path) -> str:
    """A hash of what ``cfd setup`` wrote that the mesh and the run depend on: the config and
    the case metadata."""
    import hashlib

    from pneulaunch.cfd.metadata import CONFIG_FILE

    digest = hashlib.sha256()
    for name in (CONFIG_FILE, METADATA_FILE):
        path = case / name
        digest.update(path.read_bytes() if path.exists() else b"")
    return digest.hexdigest()


def mesh(case: Path) -> None:
    """Once per case: blockMesh; topoSet (the face zones of the ACMI pair and the seal);
    createBaffles (the pair and the seal); topoSet again (the face zones of the motion regions,
    which must hold both sides of the seal); setFields (gas in the chamber)."""
    if (case / MESHED).exists():
        recorded = (case / MESHED_FROM).read_text().strip() if (case / MESHED_FROM).exists() else None
        if recorded is not None and recorded != setup_hash(case):
            raise CFDError(
                f"{case}: its config changed since it was meshed; write the case again with "
                "`pneulaunch cfd setup --force` (a run must not go on from another config's times)"
            )
        return
    if not (case / "0").exists() and (case / "0.orig").exists():  # an earlier try failed in createBaffles
        shutil.copytree(case / "0.orig", case / "0")
    _utility(case, "blockMesh")
    _utility(case, "topoSet")
    shutil.rmtree(case / "0.orig", ignore_errors=True)
    shutil.move(case / "0", case / "0.orig")  # createBaffles would read (and fail on) the fields
    _utility(case, "createBaffles", "-overwrite")
    shutil.copytree(case / "0.orig", case / "0")
    _utility(case, "topoSet", "-dict", "system/topoSetDict.motion", log_name="topoSet.motion")
    try:
        _utility(case, "setFields")
    except CFDError:
        (case / MESHED).unlink(missing_ok=True)
        raise
    (case / MESHED_FROM).write_text(setup_hash(case) + "\n")


def end_time(case: Path) -> float:
    FoamFile = foamlib().FoamFile  # noqa: N806

    return float(FoamFile(case / "system" / "controlDict")["endTime"])


def _written_times(case: Path) -> list[tuple[float, Path]]:
    """(time, folder) of every written time (one folder per processor if decomposed)."""
    roots = sorted(case.glob("processor*")) or [case]
    return [
        (float(p.name), p) for root in roots for p in root.iterdir() if p.is_dir() and is_time_folder(p.name)
    ]


def latest_time(case: Path) -> float:
    """The latest written time of a case [s] (serial or decomposed), 0 if none."""
    return max((t for t, _ in _written_times(case)), default=0.0)


def _time_folders(case: Path, time: float) -> list[Path]:
    """The folders of written time ``time`` (one per processor if decomposed)."""
    return [folder for t, folder in _written_times(case) if abs(t - time) < 1e-12]


def _set_body(case: Path, time: float, entry: str, value: str) -> None:
    """Set ``entry`` of the robot's pointDisplacement condition in written time ``time``."""
    for folder in _time_folders(case, time):
        _utility(
            case,
            "foamDictionary",
            "-entry",
            f"boundaryField/{entry}",
            "-set",
            value,
            str((folder / "pointDisplacement").resolve()),
        )


def start_moving_mesh(case: Path, time: float) -> None:
    """Switch the case from the static mesh of the at-rest stage to the moving one, from written
    time ``time`` on: the motion solver reads ``pointDisplacement`` there, which a static run
    does not write, so it is copied from ``0`` (nothing has moved)."""
    dictionary = case / "constant" / "dynamicMeshDict"
    if foam_entry(dictionary, "dynamicFvMesh") == MOVING_MESH:
        return
    for folder in _time_folders(case, time):
        initial = folder.parent / "0" / "pointDisplacement"
        if not (folder / "pointDisplacement").exists() and initial.exists():
            shutil.copy(initial, folder / "pointDisplacement")
    command = ("foamDictionary", "-entry", "dynamicFvMesh", "-set", MOVING_MESH, str(dictionary.resolve()))
    _utility(case, *command, log_name="foamDictionary.mesh")


def release_body(case: Path, time: float) -> None:
    """Switch the robot from held to 6-DOF (``system/bodyMotion``) in written time ``time``."""
    start_moving_mesh(case, time)
    motion = (case / "system" / "bodyMotion").read_text(encoding="utf-8").strip()
    _set_body(case, time, "body", "{ " + motion + " }")


BREAKAWAY_FIELDS = "system/setFieldsDict.breakaway"  # the chamber at the lumped breakaway


def start_at_breakaway(case: Path, info: CaseMetadata) -> None:
    """Begin a case set up with ``start = "breakaway"`` at the lumped breakaway
    (``info.begin_time``): the written time ``0`` copied to that time, the chamber there set to
    the lumped gas state (``system/setFieldsDict.breakaway``), the robot freed (coupled) and
    the mesh moving. While a sealed robot is held its chamber is a closed vessel filled by the
    inflow, which the lumped model integrates exactly (docs/cfd.md, "Balances")."""
    name = f"{info.begin_time:.8g}"  # the case's timePrecision
    shutil.copytree(case / "0", case / name)
    try:  # setFields (no -time in v1912) works on the latest time, controlDict's startFrom
        _utility(case, "setFields", "-dict", BREAKAWAY_FIELDS, log_name="setFields.breakaway")
    except CFDError:
        shutil.rmtree(case / name)
        raise
    time = float(name)
    if (case / "system" / "bodyMotion").exists():
        release_body(case, time)
        (case / RELEASED).write_text(f"{time:.10g}\n")
    else:
        start_moving_mesh(case, time)


def rewind(case: Path, time: float) -> float:
    """Remove the written times after the latest one at or before ``time`` [s] (every
    processor's, if decomposed); returns that time, from which a run goes on."""
    keep = max((t for t, _ in _written_times(case) if t <= time * (1 + TIME_TOLERANCE)), default=0.0)
    for t, folder in _written_times(case):
        if t > keep * (1 + TIME_TOLERANCE) and t > 0.0:
            shutil.rmtree(folder)
    return keep


def free_of_friction(case: Path, time: float) -> None:
    """Drop the friction restraint of the 6-DOF robot in written time ``time``: its tail, where
    the seal is, has left the tube (the lumped model's friction also ends at the exit)."""
    _set_body(case, time, "body/restraints", "{}")


def foam_entry(path: Path, entry: str, *flags: str) -> str | None:
    """One entry of an OpenFOAM file by ``foamDictionary -entry ENTRY -value`` (or ``flags``),
    None where it is missing. Not foamlib here: it takes over a minute to parse a written
    ``pointDisplacement`` (its 6-DOF state holds every initial point), foamDictionary 0.05 s."""
    done = subprocess.run(
        serial_command(["foamDictionary", "-entry", entry, *(flags or ("-value",)), str(path)]),
        capture_output=True,
        text=True,
        env=environment(),
    )
    return done.stdout.strip() if done.returncode == 0 else None


def _has_friction(case: Path, time: float) -> bool:
    """Whether the 6-DOF robot still has its friction restraint in written time ``time``."""
    folder = _time_folders(case, time)[0]
    return bool(foam_entry(folder / "pointDisplacement", "boundaryField/body/restraints", "-keywords"))


def body_is_six_dof(case: Path, time: float) -> bool:
    """Whether the robot moves by 6-DOF (not held, not prescribed) in written time ``time``."""
    folder = _time_folders(case, time)[0]
    return (
        foam_entry(folder / "pointDisplacement", "boundaryField/body/type") == "sixDoFRigidBodyDisplacement"
    )


def run(
    case: str | Path,
    *,
    processes: int = 1,
    until: float | None = None,
    past: float | None = None,
    progress: Callable[[float, float], None] | None = None,
    launcher: str | None = None,
) -> Path:
    """Mesh (first time), then solve from the latest written time until the robot's tail is
    ``past`` [m] beyond the muzzle (default: as set up), or to ``until`` [s], or to endTime.

    A coupled case is run in three stages: the robot is held until the axial force of the flow
    on it exceeds the running friction (its breakaway, decided by the CFD itself; a run by hand
    with ``Allrun`` frees it at the lumped model's breakaway time instead); it moves by 6-DOF
    against the friction (see :func:`pneulaunch.cfd.case.write_case`) until its tail, with the
    seal, leaves the tube; then it moves on without friction (``Allrun`` keeps the friction to
    the end). A resumed run picks up the stage it was in.
    ``processes`` > 1 decomposes the case (:func:`pneulaunch.cfd.parallel.decomposition`) and
    runs the solver in parallel; ``launcher`` says how every OpenFOAM program is started
    (``local``: as it is, the solver under ``mpirun``; ``srun``: each a job step of the Slurm
    allocation; default ``$PNEULAUNCH_LAUNCHER``, else local; :mod:`pneulaunch.cfd.parallel`).
    ``progress(time, end)`` is called for every time step. Returns the solver log; raises
    :class:`CFDError` with the log's tail if a step fails.
    """
    case = Path(case)
    if not (case / "system" / "controlDict").exists():
        raise CFDError(
            f"{case}: not a case folder (no system/controlDict); write one with `pneulaunch cfd setup`"
        )
    if not openfoam_available():
        raise CFDError("OpenFOAM not found: install it with `apt-get install openfoam` (Debian)")
    if not (case / METADATA_FILE).exists():
        raise CFDError(f"{case}: no {METADATA_FILE}; write the case with `pneulaunch cfd setup`")
    from pneulaunch.output import OutputBusyError, writing

    try:
        with writing(case), launching(launcher):  # one run at a time in a case
            return _run(case, processes, until, past, progress)
    except OutputBusyError as error:
        raise CFDError(str(error)) from None


def _run(
    case: Path,
    processes: int,
    until: float | None,
    past: float | None,
    progress: Callable[[float, float], None] | None,
) -> Path:
    info = CaseMetadata.read(case)
    stop = min(info.end_time, until) if until is not None else info.end_time
    stop_displacement = info.tube_length + past if past is not None else info.stop_displacement
    mesh(case)
    if info.start == "breakaway" and info.begin_time > 0.0 and latest_time(case) == 0.0:
        start_at_breakaway(case, info)
    if processes > 1:
        _decompose(case, processes)
    log = case / f"log.{SOLVER}"
    centre = info.centre_of_mass
    start = info.motion_start
    # a robot that turns back has stopped only where friction holds it; without friction it
    # may move back and on (the flow decides)
    holds = info.friction_force > 0.0
    if _held(case):  # coupled, first stage: held until the flow's force beats the friction
        _set_stage_numerics(case, P_RGH_AT_REST, info)
        release = info.friction_force * info.wedge_share
        watcher = LaunchWatcher(case, None, centre, release_force=release)
        fixed = info.fixed_delta_t or (info.max_delta_t_at_rest if info.fixed_step_at_rest else None)
        if fixed:  # a fixed step stops at the step nearest stop: land on it
            _fixed_onto(case, processes, log, watcher, progress, stop, fixed)
        else:
            _stage(case, processes, log, watcher, progress, stop)
        if not watcher.released or watcher.crossing is None:
            return _finish(case, processes, log)  # still held at the end: it never broke away
        # the solver saw the crossing a step late and wrote the step after: go back to the
        # last written time before it and run (held) to the crossing itself, where it is freed
        crossing = watcher.crossing
        if rewind(case, crossing) < crossing * (1 - TIME_TOLERANCE):
            onto = LaunchWatcher(case, None, centre)
            if fixed:
                _fixed_onto(case, processes, log, onto, progress, crossing, fixed)
            else:
                _stage(case, processes, log, onto, progress, crossing)
        release_body(case, latest_time(case))
        (case / RELEASED).write_text(f"{latest_time(case):.10g}\n")
    elif latest_time(case) < start * (1 - TIME_TOLERANCE):  # prescribed, first stage: at rest
        _set_stage_numerics(case, P_RGH_AT_REST, info)
        _stage(case, processes, log, LaunchWatcher(case, None, centre), progress, min(start, stop))
    if latest_time(case) >= start * (1 - TIME_TOLERANCE):
        start_moving_mesh(case, latest_time(case))
    if latest_time(case) < stop * (1 - TIME_TOLERANCE):
        _set_stage_numerics(case, P_RGH_MOVING, info)
        if body_is_six_dof(case, latest_time(case)) and _has_friction(case, latest_time(case)):
            # second stage: in the tube, against the seal's friction, until the tail is out
            watcher = LaunchWatcher(case, info.tube_length, centre, stop_on_reversal=holds)
            _stage(case, processes, log, watcher, progress, stop)
            if watcher.reversed or not watcher.stopping:
                return _finish(case, processes, log)  # stopped in the tube, or at --until
            free_of_friction(case, latest_time(case))
        watcher = LaunchWatcher(case, stop_displacement, centre, stop_on_reversal=holds)
        if latest_time(case) < stop * (1 - TIME_TOLERANCE):
            _stage(case, processes, log, watcher, progress, stop)
    return _finish(case, processes, log)


def _number(text: str) -> bool | int | float | str:
    if text in ("on", "off"):
        return text == "on"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _set_stage_numerics(case: Path, settings: str, info: CaseMetadata) -> None:
    """Set a stage's numerics: the p_rgh solver (see :data:`pneulaunch.cfd.case.P_RGH_AT_REST`)
    and the time step: the Courant-limited one up to the case's largest (else the defaults),
    at rest with ``info.fixed_step_at_rest`` that largest as a fixed step (the inflow table is
    made for it, :func:`pneulaunch.cfd.fields.step_inflow`); a time study's fixed step
    throughout."""
    at_rest = settings == P_RGH_AT_REST
    moving = info.max_delta_t_moving or dictionaries.MAX_DELTA_T_MOVING
    rest = info.max_delta_t_at_rest or dictionaries.MAX_DELTA_T_AT_REST
    if info.fixed_delta_t:
        _set_control(case, maxDeltaT=info.fixed_delta_t, deltaT=info.fixed_delta_t, adjustTimeStep=False)
    elif at_rest and info.fixed_step_at_rest:
        _set_control(case, maxDeltaT=rest, deltaT=rest, adjustTimeStep=False)
    else:
        _set_control(case, maxDeltaT=rest if at_rest else moving, adjustTimeStep=True)
    FoamFile = foamlib().FoamFile  # noqa: N806

    entries: dict[str, bool | int | float | str] = {}
    for item in settings.split(";"):
        if item.strip():
            key, value = item.split(maxsplit=1)
            entries[key] = _number(value)
    solution = FoamFile(case / "system" / "fvSolution")
    if "solvers" in solution and "p_rgh" in solution["solvers"]:  # else the solver will say what is wrong
        solution["solvers"]["p_rgh"] = entries


def _fixed_onto(
    case: Path,
    processes: int,
    log: Path,
    watcher: LaunchWatcher,
    progress: Callable[[float, float], None] | None,
    target: float,
    step: float,
) -> None:
    """Run a fixed-step held stage from its latest written time onto ``target`` [s] (the
    crossing, or the run's end): at the fixed ``step`` [s] the inflow table is made for, to one
    or two steps short of it (a fixed-step run stops at the step nearest its end time), then
    adjustable steps onto it (they land on a write time); a run takes no step shorter than half
    its last one to reach its end, so a last gap under that is one step of its own length (set
    in ``uniform/time``). Stops early where the ``watcher`` stops the solver."""
    if target - 1.51 * step > latest_time(case):
        _stage(case, processes, log, watcher, progress, target - 1.51 * step)
        if watcher.stopping or watcher.released:
            return
    remaining = target - latest_time(case)
    if remaining <= target * TIME_TOLERANCE:
        return
    if remaining < 0.55 * step:
        for folder in _time_folders(case, latest_time(case)):
            for entry in ("deltaT", "deltaT0"):
                path = str((folder / "uniform" / "time").resolve())
                _utility(case, "foamDictionary", "-entry", entry, "-set", f"{remaining:.12g}", path)
        _set_control(case, adjustTimeStep=False, deltaT=remaining)
    else:
        _set_control(case, adjustTimeStep=True)
    _stage(case, processes, log, watcher, progress, target)


def _held(case: Path) -> bool:
    """Whether the robot of a coupled case is still held at the latest written time."""
    return (case / "system" / "bodyMotion").exists() and not body_is_six_dof(case, latest_time(case))


def _finish(case: Path, processes: int, log: Path) -> Path:
    _set_control(case, stopAt="endTime")
    if processes > 1:
        _utility(case, "reconstructPar", "-newTimes")
    return log


def _stage(
    case: Path,
    processes: int,
    log: Path,
    watcher: LaunchWatcher,
    progress: Callable[[float, float], None] | None,
    stop: float,
) -> None:
    """Run the solver from the latest written time to ``stop`` [s] (written), or until the
    watcher stops it."""
    start = latest_time(case)
    _set_control(case, endTime=stop, stopAt="endTime", writeInterval=write_interval(stop - start))
    command = parallel_command(processes, [SOLVER]) if processes > 1 else serial_command([SOLVER])
    with log.open("a") as out:
        process = subprocess.Popen(
            command, cwd=case, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=environment(), text=True
        )
        assert process.stdout is not None
        for line in process.stdout:
            out.write(line)
            watcher.feed(line)
            if progress is not None and line.startswith("Time = "):
                progress(watcher.time, stop)
        code = process.wait()
    if code != 0:
        raise CFDError(f"{SOLVER} failed (exit {code}); end of {log}:\n{_tail(log)}")


def _decompose(case: Path, processes: int) -> None:
    if (case / "processor0").exists():
        return
    dictionaries.write_dictionary(case, "system/topoSetDict.decompose", "dictionary", DECOMPOSE_SETS)
    _utility(case, "topoSet", "-dict", "system/topoSetDict.decompose", log_name="topoSet.decompose")
    text = decomposition(processes, column_share(case))
    dictionaries.write_dictionary(case, "system/decomposeParDict", "dictionary", text)
    _utility(case, "decomposePar", "-force")
