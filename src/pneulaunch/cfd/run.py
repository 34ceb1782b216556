"""Running a launch case with OpenFOAM: meshing, serial or parallel solve, progress, errors.

Debian's OpenFOAM v1912 needs only ``WM_PROJECT_DIR=/usr/share/openfoam`` in the environment;
``mpirun`` as root needs ``--allow-run-as-root``; ``scotch`` is a stub, so decomposition is
``hierarchical``; decomposePar does not copy ``meshModifiers`` into the processor folders, so
this module does (all from ``shared/notes/openfoam-v1912.md``).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path

SOLVER = "compressibleInterDyMFoam"
DEFAULT_PROJECT_DIR = "/usr/share/openfoam"
TIME_LINE = re.compile(r"^Time = ([0-9.eE+-]+)\s*$")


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


def _utility(case: Path, *command: str) -> None:
    log = case / f"log.{command[0]}"
    with log.open("w") as out:
        done = subprocess.run(command, cwd=case, stdout=out, stderr=subprocess.STDOUT, env=environment())
    if done.returncode != 0:
        raise CFDError(f"{command[0]} failed (exit {done.returncode}); end of {log}:\n{_tail(log)}")


def mesh(case: Path) -> None:
    """blockMesh, topoSet (face zones for the layers), meshModifiers, setFields: once per case."""
    if (case / "constant" / "polyMesh" / "meshModifiers").exists():
        return
    _utility(case, "blockMesh")
    _utility(case, "topoSet")
    shutil.copy(case / "system" / "meshModifiers", case / "constant" / "polyMesh" / "meshModifiers")
    _utility(case, "setFields")


def set_end_time(case: Path, end_time: float) -> None:
    """Change ``endTime`` in the case's controlDict (the solver reads it at run time)."""
    from foamlib import FoamFile

    FoamFile(case / "system" / "controlDict")["endTime"] = float(end_time)


def end_time(case: Path) -> float:
    from foamlib import FoamFile

    return float(FoamFile(case / "system" / "controlDict")["endTime"])


def run(
    case: str | Path,
    *,
    processes: int = 1,
    until: float | None = None,
    progress: Callable[[float, float], None] | None = None,
) -> Path:
    """Mesh (first time), then solve from the latest written time to ``until`` or endTime.

    ``processes`` > 1 decomposes the case and runs ``mpirun``. ``progress(time, end)`` is
    called for every time step. Returns the solver log; raises :class:`CFDError` with the log's
    tail if a step fails.
    """
    case = Path(case)
    if not (case / "system" / "controlDict").exists():
        raise CFDError(
            f"{case}: not a case folder (no system/controlDict); write one with `pneulaunch cfd setup`"
        )
    if not openfoam_available():
        raise CFDError("OpenFOAM not found: install it with `apt-get install openfoam` (Debian)")
    mesh(case)
    if until is not None:
        set_end_time(case, until)
    stop = end_time(case)
    command: list[str] = [SOLVER]
    if processes > 1:
        _decompose(case, processes)
        command = [
            "mpirun",
            "--allow-run-as-root",
            "-np",
            str(processes),
            "-x",
            "WM_PROJECT_DIR",
            SOLVER,
            "-parallel",
        ]
    log = case / f"log.{SOLVER}"
    with log.open("a") as out:
        process = subprocess.Popen(
            command, cwd=case, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=environment(), text=True
        )
        assert process.stdout is not None
        for line in process.stdout:
            out.write(line)
            match = TIME_LINE.match(line)
            if match and progress is not None:
                progress(float(match.group(1)), stop)
        code = process.wait()
    if code != 0:
        raise CFDError(f"{SOLVER} failed (exit {code}); end of {log}:\n{_tail(log)}")
    if processes > 1:
        _utility(case, "reconstructPar", "-newTimes")
    return log


def _decompose(case: Path, processes: int) -> None:
    from foamlib import FoamFile

    decompose = FoamFile(case / "system" / "decomposeParDict")
    decompose["numberOfSubdomains"] = processes
    decompose["hierarchicalCoeffs"] = {"n": [processes, 1, 1], "order": "xyz"}
    if not (case / "processor0").exists():
        _utility(case, "decomposePar", "-force")
        for processor in sorted(case.glob("processor*")):
            shutil.copy(case / "constant" / "polyMesh" / "meshModifiers", processor / "constant" / "polyMesh")
