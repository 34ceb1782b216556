"""Measured launches as first-class results: histories with units, a summary, events, plots.

A :class:`Measurement` answers like a simulated :class:`~pneulaunch.result.Result` (``m["velocity"]``,
``m.units``, ``m.summary``, ``m.events``, ``m.to_dataframe()``, ``m.plot()``, ``m.save()`` and
:meth:`Measurement.load`), so that ``compare`` and the calibration take both. It comes from:

- a time series file, CSV or Excel (:func:`read_time_series`): a ``time`` column and
  ``displacement`` and/or ``velocity``, each with its unit in brackets (``time [ms]``,
  ``displacement [mm]``); an optional ``shot`` column holds several shots in one file;
- tracked pixel positions (:func:`from_pixels`) with the frame rate and a scale;
- chronograph shots (:func:`chronograph`): exit velocities only, one per shot.

Velocity and acceleration come from :mod:`pneulaunch.experiment.differentiate`, with their
uncertainty; the exit (the tail at the muzzle: a displacement of the tube length) is found on
the smoothed record.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pneulaunch.errors import ConfigError
from pneulaunch.events import Event
from pneulaunch.experiment.differentiate import differentiate, exit_with_uncertainty, motion_start
from pneulaunch.summary import json_safe

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

UNITS = {
    "time": "s",
    "displacement": "m",
    "velocity": "m/s",
    "acceleration": "m/s^2",
    "displacement_std": "m",
    "velocity_std": "m/s",
    "acceleration_std": "m/s^2",
}
COLUMN = re.compile(r"^\s*([A-Za-z_ ]+?)\s*(?:\[(.*)\])?\s*$")


@dataclass
class Measurement:
    """One measured launch (or a series of chronograph shots).

    ``histories`` by name in SI (see :data:`UNITS`), empty for chronograph shots;
    ``summary``: ``exited``, ``exit_time_s`` and ``exit_velocity_m_s`` with their ``_std``,
    ``start_time_s``, ``shots`` and, for chronograph shots, their ``exit_velocities_m_s``;
    ``method`` says how velocity and acceleration were obtained.
    """

    name: str
    histories: dict[str, np.ndarray]
    summary: dict[str, Any]
    events: list[Event] = field(default_factory=list)
    method: str = ""
    source: str = ""

    outcome = property(lambda self: "exited" if self.summary.get("exited") else "measured")

    @property
    def exited(self) -> bool:
        return bool(self.summary.get("exited"))

    @property
    def units(self) -> dict[str, str]:
        """Unit of each history."""
        return {name: UNITS[name] for name in self.histories}

    @property
    def solver(self) -> dict[str, Any]:
        """What made it (read by ``compare``)."""
        return {"solver": "measurement", "method": self.method, "source": self.source}

    def __getitem__(self, name: str) -> np.ndarray:
        return self.histories[name]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: name, summary, events, method."""
        return json_safe(
            {
                "name": self.name,
                **self.summary,
                "events": [e.to_dict() for e in self.events],
                "method": self.method,
                "source": self.source,
            }
        )

    def to_dataframe(self, units_in_header: bool = False) -> pd.DataFrame:
        """The histories as a DataFrame (SI), units in the header or in ``attrs["units"]``."""
        import pandas as pd

        names = {n: (f"{n} [{UNITS[n]}]" if units_in_header else n) for n in self.histories}
        frame = pd.DataFrame({names[n]: v for n, v in self.histories.items()})
        frame.attrs["units"] = self.units
        return frame

    def plot(self, units: str = "si") -> Figure:
        """Displacement and velocity against time, the velocity with its 95 % band."""
        from pneulaunch.plotting import plot_measurement

        return plot_measurement(self.histories, self.events, title=f"measured: {self.name}", units=units)

    def save(self, directory: str | Path, units: str = "si") -> dict[str, Path]:
        """Write ``measurement.json``, ``histories.csv`` (if any) and ``measurement.png``."""
        from pneulaunch.output import write_text, write_with, writing
        from pneulaunch.plotting import save_figure

        with writing(directory) as out:
            paths = {
                "summary": write_text(out / "measurement.json", json.dumps(self.to_dict(), indent=2) + "\n")
            }
            if self.histories:
                frame = self.to_dataframe(units_in_header=True)
                write = lambda t: frame.to_csv(t, index=False, float_format="%.10g")  # noqa: E731
                paths["histories"] = write_with(out / "histories.csv", write)
                paths["plot"] = save_figure(self.plot(units), out / "measurement.png")
        return paths

    @classmethod
    def load(cls, directory: str | Path) -> Measurement:
        """A measurement written by :meth:`save`."""
        import pandas as pd

        folder = Path(directory)
        data = json.loads((folder / "measurement.json").read_text(encoding="utf-8"))
        histories = {}
        if (folder / "histories.csv").exists():
            frame = pd.read_csv(folder / "histories.csv")
            histories = {str(c).split(" [")[0]: frame[c].to_numpy(dtype=float) for c in frame.columns}
        events = [Event(e["name"], e["time_s"], e["description"]) for e in data.pop("events", [])]
        name, method, source = data.pop("name"), data.pop("method", ""), data.pop("source", "")
        return cls(name, histories, data, events, method, source)


def from_displacement(
    name: str,
    time: np.ndarray,
    displacement: np.ndarray,
    tube_length: float | None = None,
    trigger: float | str | None = None,
    source: str = "",
) -> Measurement:
    """A measurement from a displacement record [s, m]: velocity and acceleration by the
    smoothing differentiator, the start of motion, and the exit where the displacement reaches
    ``tube_length`` [m] (given).

    ``trigger``: the time [s] of the valve trigger in the record's clock (subtracted), or
    ``"start"`` to put t = 0 at the detected start of motion, or None to keep the clock.
    """
    time = np.asarray(time, dtype=float)
    x = np.asarray(displacement, dtype=float)
    _check_time(time, name)
    x = x - x[0]
    d = differentiate(time, x)
    start = motion_start(time, x, d.noise)
    if trigger == "start":
        origin = start if start is not None else 0.0
    else:
        origin = float(trigger) if trigger is not None else 0.0
    time = time - origin
    start = None if start is None else start - origin
    histories = {
        "time": time,
        "displacement": d.displacement,
        "velocity": d.velocity,
        "acceleration": d.acceleration,
        "displacement_std": d.displacement_std,
        "velocity_std": d.velocity_std,
        "acceleration_std": d.acceleration_std,
    }
    found = exit_with_uncertainty(time, d, tube_length) if tube_length is not None else None
    summary: dict[str, Any] = {
        "outcome": "exited" if found else ("measured" if tube_length is None else "stalled"),
        "exited": found is not None,
        "reason": "the tail passed the muzzle" if found else "the record ends with the body in the tube",
        "exit_time_s": found[0] if found else None,
        "exit_time_std_s": found[1] if found else None,
        "exit_velocity_m_s": found[2] if found else None,
        "exit_velocity_std_m_s": found[3] if found else None,
        "start_time_s": start,
        "final_time_s": float(time[-1]),
        "final_displacement_m": float(d.displacement[-1]),
        "peak_acceleration_m_s2": float(np.max(d.acceleration)),
        "noise_m": d.noise,
        "shots": 1,
    }
    events = []
    if start is not None:
        events.append(Event("start", start, "body starts moving (measured)"))
    if found:
        events.append(Event("exit", found[0], "tail passes the muzzle (measured)"))
    return Measurement(name, histories, summary, events, d.method, source)


def chronograph(name: str, exit_velocities: list[float], source: str = "") -> Measurement:
    """Exit velocities only, one per shot [m/s]: the mean and the shot-to-shot scatter."""
    v = np.asarray(exit_velocities, dtype=float)
    if v.size == 0 or not np.isfinite(v).all():
        raise ConfigError(
            f"{name}: exit_velocity: give one finite velocity per shot, got {list(exit_velocities)}"
        )
    summary = {
        "outcome": "exited",
        "exited": True,
        "reason": "chronograph shots",
        "exit_time_s": None,
        "exit_velocity_m_s": float(v.mean()),
        "exit_velocity_std_m_s": float(v.std(ddof=1)) if v.size > 1 else None,
        "exit_velocities_m_s": v.tolist(),
        "shots": int(v.size),
    }
    return Measurement(name, {}, summary, [], "chronograph (exit velocity per shot)", source)


def from_pixels(
    name: str,
    frames: np.ndarray,
    pixels: np.ndarray,
    fps: float,
    scale: float | None = None,
    marks: tuple[float, float, float] | None = None,
    tube_length: float | None = None,
    trigger: float | str | None = None,
) -> Measurement:
    """A measurement from tracked pixel positions along the axis.

    ``frames``: frame numbers; ``pixels``: positions [px]; ``fps`` [1/s]; ``scale`` [px/m], or
    ``marks`` = (pixel a, pixel b, distance [m]): two marks a known distance apart.
    """
    if fps <= 0:
        raise ConfigError(f"fps: must be > 0 frames per second, got {fps!r}")
    if scale is None:
        if marks is None:
            raise ConfigError("scale: give the scale in px/m or two marks a known distance apart")
        a, b, distance = marks
        if distance <= 0 or a == b:
            raise ConfigError(f"marks: need two distinct pixels and a distance > 0, got {marks}")
        scale = abs(b - a) / distance
    time = np.asarray(frames, dtype=float) / fps
    displacement = (np.asarray(pixels, dtype=float) - float(pixels[0])) / scale
    return from_displacement(name, time, displacement, tube_length, trigger, source=f"pixels at {fps:g} fps")


def read_time_series(
    path: str | Path, tube_length: float | None = None, trigger: float | str | None = None
) -> list[Measurement]:
    """The shots of a CSV or Excel file: ``time [unit]`` and ``displacement [unit]`` and/or
    ``velocity [unit]`` columns, an optional ``shot`` column. A velocity-only record is
    integrated to a displacement. Raises :class:`~pneulaunch.errors.ConfigError` in one line
    for a file that cannot be read that way."""
    import pandas as pd

    path = Path(path)
    try:
        frame = pd.read_excel(path) if path.suffix.lower() in (".xlsx", ".xls") else pd.read_csv(path)
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except ImportError:
        raise ConfigError(f"{path}: reading Excel needs openpyxl: pip install 'pneulaunch[excel]'") from None
    except (ValueError, OSError) as error:
        raise ConfigError(f"{path}: cannot read ({error})") from None
    columns: dict[str, tuple[str, float]] = {}
    for column in frame.columns:
        match = COLUMN.match(str(column))
        quantity = match.group(1).strip().lower().replace(" ", "_") if match else str(column)
        unit = (match.group(2) or "").strip() if match else ""
        columns[quantity] = (column, _factor(path, quantity, unit))
    if "time" not in columns:
        raise ConfigError(f"{path}: no 'time [unit]' column (columns: {', '.join(map(str, frame.columns))})")
    if "displacement" not in columns and "velocity" not in columns:
        raise ConfigError(f"{path}: needs a 'displacement [unit]' or 'velocity [unit]' column")
    groups = frame.groupby(columns["shot"][0], sort=False) if "shot" in columns else [(path.stem, frame)]
    shots = []
    for shot, rows in groups:
        name = f"{path.stem}:{shot}" if "shot" in columns else path.stem
        time = rows[columns["time"][0]].to_numpy(dtype=float) * columns["time"][1]
        _check_time(time, name)
        if "displacement" in columns:
            key, factor = columns["displacement"]
            x = rows[key].to_numpy(dtype=float) * factor
        else:
            from scipy.integrate import cumulative_trapezoid

            key, factor = columns["velocity"]
            x = cumulative_trapezoid(rows[key].to_numpy(dtype=float) * factor, time, initial=0.0)
        shots.append(from_displacement(name, time, x, tube_length, trigger, source=str(path)))
    return shots


def _factor(path: Path, quantity: str, unit: str) -> float:
    from pneulaunch.units import UnitError, to_si

    si = UNITS.get(quantity)
    if si is None or quantity == "shot":
        return 1.0
    if not unit:
        raise ConfigError(f"{path}: column {quantity!r} has no unit; write it as '{quantity} [{si}]'")
    try:
        return to_si(f"1 {unit}", si)
    except UnitError as error:
        raise ConfigError(f"{path}: column '{quantity} [{unit}]': {error}") from None


def _check_time(time: np.ndarray, name: str) -> None:
    if time.size < 9 or not np.isfinite(time).all():
        raise ConfigError(f"{name}: time: needs at least 9 finite samples, got {time.size}")
    if np.any(np.diff(time) <= 0):
        k = int(np.argmax(np.diff(time) <= 0))
        raise ConfigError(
            f"{name}: time: must increase, but sample {k + 1} is at {time[k + 1]:g} s after {time[k]:g} s"
        )


__all__ = ["Measurement", "chronograph", "from_displacement", "from_pixels", "read_time_series"]
