"""Images of the gas-water phase field like the paper's Figure 9, and of the pressure and the
speed beside it, from a case's written times.

Each cell is drawn as its polygon on the wedge's front patch, read from the mesh files of the
written time with foamlib; the mesh moves without topology changes (``displacementLayeredMotion``),
so a written time's ``points`` with the initial faces describe it. Drawing the polygons, rather
than sampling with ``postProcess``, shows the robot (a hole in the mesh) and the tube wall as
they are, with no interpolation.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pneulaunch.cfd.metadata import foamlib, is_time_folder

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def _mesh_file(case: Path, time: str, name: str) -> Path:
    written = case / time / "polyMesh" / name
    return written if written.exists() else case / "constant" / "polyMesh" / name


def _latest_topology(case: Path, time: str, name: str) -> Path:
    """Faces, owner and neighbour change only at topology changes: the latest written ones."""
    candidates = [case / "constant" / "polyMesh" / name]
    for folder in sorted((p for p in case.iterdir() if is_time_folder(p.name)), key=lambda p: float(p.name)):
        if float(folder.name) <= float(time) and (folder / "polyMesh" / name).exists():
            candidates.append(folder / "polyMesh" / name)
    return candidates[-1]


def cell_polygons(case: str | Path, time: str) -> tuple[list[np.ndarray], np.ndarray]:
    """Each cell as its polygon in the (x, r) plane, from the wedge's front patch, and its cell.

    Returns (polygons, cell index of each). Every cell of a wedge mesh has exactly one face on
    the front patch, so this draws the mesh exactly, holes (the robot) and walls included.
    """
    FoamFile = foamlib().FoamFile  # noqa: N806

    case = Path(case)
    points = np.asarray(FoamFile(_mesh_file(case, time, "points"))[None], dtype=float)
    faces = FoamFile(_latest_topology(case, time, "faces"))[None]
    owner = np.asarray(FoamFile(_latest_topology(case, time, "owner"))[None], dtype=int)
    boundary = FoamFile(_latest_topology(case, time, "boundary"))[None]
    entries = dict(boundary) if not isinstance(boundary, dict) else boundary
    front = entries["front"]
    start, count = int(front["startFace"]), int(front["nFaces"])
    polygons = []
    for face in faces[start : start + count]:
        xyz = points[np.asarray(face, dtype=int)]
        polygons.append(np.column_stack([xyz[:, 0], np.hypot(xyz[:, 1], xyz[:, 2])]))
    return polygons, owner[start : start + count]


def phase_figure(
    case: str | Path, times: list[str], x_range: tuple[float, float] = (-0.3, 1.6), r_max: float = 0.3
) -> Figure:
    """Water volume fraction at each of ``times`` (time folder names), mirrored about the axis;
    the robot shows as the hole in the mesh."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    FoamFieldFile = foamlib().FoamFieldFile  # noqa: N806
    from matplotlib.collections import PolyCollection

    case = Path(case)
    fig, axes = plt.subplots(len(times), 1, figsize=(10, 1.8 * len(times) + 0.6), sharex=True, squeeze=False)
    for ax, time in zip(axes[:, 0], times, strict=True):
        polygons, cells = cell_polygons(case, time)
        alpha = np.asarray(FoamFieldFile(case / time / "alpha.water").internal_field, dtype=float)
        mirrored = polygons + [p * np.array([1.0, -1.0]) for p in polygons]
        values = np.concatenate([alpha[cells], alpha[cells]])
        collection = PolyCollection(mirrored, array=values, cmap="Blues", clim=(0, 1), edgecolors="none")
        ax.add_collection(collection)
        ax.set_xlim(*x_range)
        ax.set_ylim(-r_max, r_max)
        ax.set_facecolor("0.6")  # the robot and the tube wall: outside the fluid
        ax.set_aspect("equal")
        ax.set_ylabel("r [m]")
        ax.set_title(f"t = {float(time) * 1e3:.1f} ms", fontsize="small")
    axes[-1, 0].set_xlabel("x [m] (robot tail at 0 at t = 0, muzzle at the tube length)")
    fig.colorbar(collection, ax=axes[:, 0].tolist(), label="water volume fraction [-]", shrink=0.8)
    return fig


# What fields_figure draws: the field file, its label with units, the colour map
FIELDS = (
    ("alpha.water", "water volume fraction [-]", "Blues"),
    ("p", "pressure [kPa]", "viridis"),
    ("U", "speed |U| [m/s]", "magma"),
)


def _cell_values(case: Path, time: str, name: str, cells: np.ndarray) -> np.ndarray:
    """The field ``name`` of written time ``time`` in the given cells (a uniform field too), in
    the units of :data:`FIELDS`."""
    values = np.asarray(foamlib().FoamFieldFile(case / time / name).internal_field, dtype=float)
    if name == "U":
        values = np.linalg.norm(values.reshape(-1, 3), axis=1)
    elif name == "p":
        values = values / 1e3
    values = np.atleast_1d(values)
    return np.full(len(cells), values[0]) if values.size == 1 else values[cells]


def fields_figure(
    case: str | Path, times: list[str], x_range: tuple[float, float] = (-0.3, 1.6), r_max: float = 0.15
) -> Figure:
    """The phase field, the pressure and the speed side by side at each of ``times`` (one row
    per time, one column per field, each mirrored about the axis, one colour scale per field
    over all the times)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    case = Path(case)
    fig, axes = plt.subplots(
        len(times),
        len(FIELDS),
        figsize=(16, 0.9 * len(times) + 1.2),
        sharex=True,
        sharey=True,
        squeeze=False,
        layout="constrained",
    )
    meshes = {time: cell_polygons(case, time) for time in times}
    for column, (name, label, cmap) in enumerate(FIELDS):
        values = {time: _cell_values(case, time, name, meshes[time][1]) for time in times}
        low = 0.0 if name != "p" else min(float(v.min()) for v in values.values())
        high = 1.0 if name == "alpha.water" else max(float(v.max()) for v in values.values())
        for row, time in enumerate(times):
            ax = axes[row, column]
            polygons = meshes[time][0]
            mirrored = polygons + [p * np.array([1.0, -1.0]) for p in polygons]
            collection = PolyCollection(
                mirrored,
                array=np.concatenate([values[time]] * 2),
                cmap=cmap,
                clim=(low, high),
                edgecolors="none",
            )
            ax.add_collection(collection)
            ax.set_xlim(*x_range)
            ax.set_ylim(-r_max, r_max)
            ax.set_facecolor("0.6")
            ax.set_aspect("equal")
            if column == 0:
                ax.set_ylabel(f"t = {float(time) * 1e3:.1f} ms\nr [m]", fontsize="small")
        axes[-1, column].set_xlabel("x [m]")
        fig.colorbar(collection, ax=axes[:, column].tolist(), label=label, shrink=0.8, location="bottom")
    return fig


def write_phase_image(case: str | Path, times: list[str]) -> Path:
    """Draw the phase field at each written time of ``times`` into ``case/phase.png``, and the
    phase field, pressure and speed side by side into ``case/fields.png``.

    Raises ``ValueError`` naming the times the case has not written."""
    from pneulaunch.plotting import save_figure

    case = Path(case)
    missing = [t for t in times if not (case / t / "alpha.water").exists()]
    if missing:
        raise ValueError(f"no written time {', '.join(missing)} in {case}")
    save_figure(fields_figure(case, times), case / "fields.png")
    return save_figure(phase_figure(case, times), case / "phase.png")
