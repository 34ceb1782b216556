"""How the OpenFOAM programs of a run are started, and how a case is cut for a parallel run.

**Launchers.** ``local`` starts every utility as it is and the parallel solver under ``mpirun
--allow-run-as-root -np P -x WM_PROJECT_DIR``. ``srun``, inside a Slurm allocation (a batch job
of ``cfd sweep --slurm``), starts each utility as a job step of one task on one node and the
solver as a job step of P tasks (``srun --ntasks=P SOLVER -parallel``; srun starts the MPI ranks,
so Slurm's MPI plugin must suit the MPI OpenFOAM was built with: ``--mpi=pmix`` or the site's
default, ``SLURM_MPI_TYPE``). :func:`pneulaunch.cfd.run.run` (``cfd run --launcher``) chooses
one for a run, else ``$PNEULAUNCH_LAUNCHER``, else ``local``.

**Decomposition** (:func:`decomposition`). The case is a moving column (the robot, the gas
behind it and the water ahead, sliding along x) joined to the static open water by a
``cyclicACMI`` pair at the bore radius. Cut in x-slabs, both ACMI patches are spread over the
processors, so the ACMI's addressing and weights, rebuilt at every mesh motion, are a parallel
search; and every slab boundary cuts the column across its motion. Cut instead in radial bands
(``hierarchical`` n = (1 P 1)), the column is cut only along its length, and the
``singleProcessorFaceSets`` constraint keeps both ACMI patches on the one processor of the band
where the bore radius falls. ``scotch`` is a stub in Debian's v1912; the constraint is
v1912's own (``etc/caseDicts/annotated/decomposeParDict``: "use
singleProcessorFaceSets" for cyclicAMI, not ``preservePatches``).
"""

from __future__ import annotations

import contextlib
import os
import re
from collections.abc import Iterator, Sequence
from contextvars import ContextVar
from pathlib import Path

LAUNCHERS = ("local", "srun")
LAUNCHER_VARIABLE = "PNEULAUNCH_LAUNCHER"  # the launcher where run() is given none
_LAUNCHER: ContextVar[str | None] = ContextVar("launcher", default=None)


def launcher_name(name: str | None = None) -> str:
    """The launcher: ``name``, else the one of the running ``cfd.run.run``, else
    ``$PNEULAUNCH_LAUNCHER``, else ``local``; a ValueError names the unknown one."""
    chosen = name or _LAUNCHER.get() or os.environ.get(LAUNCHER_VARIABLE) or "local"
    if chosen not in LAUNCHERS:
        raise ValueError(f"unknown launcher {chosen!r}: one of {', '.join(LAUNCHERS)}")
    return chosen


@contextlib.contextmanager
def launching(name: str | None) -> Iterator[str]:
    """Run the OpenFOAM programs started inside with launcher ``name`` (:func:`launcher_name`)."""
    token = _LAUNCHER.set(launcher_name(name))
    try:
        yield _LAUNCHER.get() or "local"
    finally:
        _LAUNCHER.reset(token)


def serial_command(command: Sequence[str], launcher: str | None = None) -> list[str]:
    """A serial OpenFOAM program as the launcher starts it: as it is, or as a job step of one
    task on one node of the Slurm allocation."""
    if launcher_name(launcher) == "srun":
        return ["srun", "--nodes=1", "--ntasks=1", *command]
    return list(command)


def parallel_command(processes: int, command: Sequence[str], launcher: str | None = None) -> list[str]:
    """The solver on ``processes`` MPI ranks: ``mpirun`` here, or a job step of ``processes``
    tasks of the allocation (srun starts the ranks; every rank ends if one fails)."""
    if launcher_name(launcher) == "srun":
        return ["srun", "--kill-on-bad-exit=1", f"--ntasks={processes}", *command, "-parallel"]
    return [
        "mpirun",
        "--allow-run-as-root",
        "-np",
        str(processes),
        "-x",
        "WM_PROJECT_DIR",
        *command,
        "-parallel",
    ]


ACMI_FACES = "acmiFaces"  # the faceSet of both ACMI patches, kept on one processor
DECOMPOSE_SETS = (
    "actions\n(\n"
    f'    {{ name {ACMI_FACES}; type faceSet; action new; source patchToFace; patch "ACMI._couple"; }}\n'
    ");\n"
)
COLUMN_ZONES = ("rear", "beside", "front")  # the moving column's cellZones (the rest: "outer")


def decomposition(processes: int, column_share: float) -> str:
    """The ``decomposeParDict`` of ``processes`` subdomains: ``hierarchical`` in radial bands
    (n = (1 P 1)), so the moving column is cut only along its length, never across its motion;
    and ``singleProcessorFaceSets`` on both faces of the ACMI pair, so the pair (and its weights,
    recomputed at every mesh motion) stays on one processor. That is the band where the bore
    radius falls: hierarchical sorts the cells by radius, the column's ``column_share`` of the
    cells lie under it."""
    band = min(processes - 1, int(processes * column_share))
    return (
        f"numberOfSubdomains {processes};\nmethod hierarchical;\n"
        f"hierarchicalCoeffs {{ n (1 {processes} 1); order xyz; }}\n"
        f"constraints {{ acmi {{ type singleProcessorFaceSets; sets (({ACMI_FACES} {band})); }} }}\n"
    )


def column_share(case: Path) -> float:
    """The share of the mesh's cells in the moving column (read off ``cellZones``' headers)."""
    text = (case / "constant" / "polyMesh" / "cellZones").read_bytes().decode("latin-1")
    sizes = {
        m.group(1): int(m.group(2))
        for m in re.finditer(r"(\w+)\s*\{\s*type\s+cellZone;\s*cellLabels\s+List<label>\s*(\d+)", text)
    }
    total = sum(sizes.values())
    return sum(sizes.get(zone, 0) for zone in COLUMN_ZONES) / total if total else 0.5


__all__ = [
    "LAUNCHERS",
    "LAUNCHER_VARIABLE",
    "column_share",
    "decomposition",
    "launcher_name",
    "launching",
    "parallel_command",
    "serial_command",
]
