"""Experiment commands: ``track`` (a body through a video) and ``calibrate`` (fit the model to
measured series, predict the others)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any

import typer

from pneulaunch.cli.common import (
    emit,
    fail,
    fit_bounds,
    format_value,
    holding,
    load,
    localized,
    progress_bar,
    use_units,
)
from pneulaunch.cli.options import ConfigArg, JsonOpt, PresetOpt, SetOpt, UnitsOpt, out_option
from pneulaunch.errors import ConfigError


def calibrate(
    config: ConfigArg = None,
    data: Annotated[
        Path | None, typer.Option("--data", help="experiment file (TOML) listing the series")
    ] = None,
    fit: Annotated[
        list[str] | None,
        typer.Option("--fit", help="KEY=[LO, HI]: a config key to fit within bounds (repeatable)"),
    ] = None,
    train: Annotated[
        list[str] | None, typer.Option("--train", help="a series to fit on (repeatable; default: all)")
    ] = None,
    bootstrap: Annotated[
        int,
        typer.Option(
            help="also this many bootstrap refits over shots (bootstrap_interval_95, for comparison; "
            "the 95 % intervals are the profile likelihood's)",
            min=0,
        ),
    ] = 0,
    seed: Annotated[int, typer.Option(help="random seed of the bootstrap", min=0)] = 0,
    preset: PresetOpt = None,
    set_: SetOpt = None,
    as_json: JsonOpt = False,
    out: Annotated[
        Path | None, out_option("calibration.json, calibrated_config.toml, calibration.png")
    ] = None,
    units: UnitsOpt = "si",
) -> None:
    """Fit config keys to measured series (bounded least squares), then predict every series."""
    from pneulaunch.experiment.calibrate import calibrate as run
    from pneulaunch.experiment.calibrate import read_experiment

    use_units(units)
    if data is None:
        fail("--data: give the experiment file (TOML) that lists the series")
    launch = load(config, preset, set_)
    bounds = fit_bounds(fit)
    try:
        series = read_experiment(data, launch)
    except ConfigError as error:
        fail(str(error))
    with holding(out), progress_bar() as bar:
        task = bar.add_task("profiles and refits", total=len(bounds) + bootstrap, status="")
        try:
            result = run(
                launch,
                series,
                bounds,
                train=train,
                bootstrap=bootstrap,
                seed=seed,
                progress=lambda done, total: bar.update(task, completed=done, total=total),
            )
        except ConfigError as error:
            fail(str(error))
    for warning in result.warnings:
        typer.echo(f"warning: {localized(warning)}", err=True)
    emit(result, out, as_json, print_calibration)


def print_calibration(result: Any) -> None:
    """The fitted values with their intervals, and each series measured against predicted."""
    from rich.console import Console
    from rich.table import Table

    from pneulaunch.cli.common import display

    console = Console()
    table = Table(title="calibrated", title_justify="left")
    for column in ("key", "fitted", "95 % low", "95 % high", "unit", "note"):
        table.add_column(column, justify="left" if column in ("key", "note") else "right")
    notes = {"lower": "at the lower bound: widen it below", "upper": "at the upper bound: widen it above"}
    for key, value in result.fitted.items():
        unit, factor = display(key)
        low, high = result.interval_95.get(key, (None, None))
        cells = [f"{v * factor:.5g}" if v is not None else "-" for v in (value, low, high)]
        side = result.parameters.get(key, {}).get("at_bound")
        table.add_row(key, *cells, unit, notes.get(side, ""))
    console.print(table)
    console.print(_series_table(result.series))


def _series_table(rows: list[dict[str, Any]]) -> Any:
    """Each series measured against the calibrated model, with the 95 % prediction interval
    of one new shot."""
    from rich.table import Table

    series = Table(title="series: measured exit velocity against the calibrated model", title_justify="left")
    columns = ("series", "trained on", "shots", "measured", "scatter", "predicted", "95 % one shot", "error")
    for column in (*columns, "unit"):
        series.add_column(column, justify="left" if column == "series" else "right")
    for s in rows:
        shown = [
            format_value(s[key], "m/s")[0]
            for key in ("measured_mean_m_s", "measured_std_m_s", "predicted_m_s")
        ]
        band = s.get("predicted_interval_95_m_s")
        interval = "-" if band is None else " - ".join(format_value(v, "m/s")[0] for v in band)
        error = format_value(s["error"], "m/s")[0]
        unit = format_value(1.0, "m/s")[1]
        series.add_row(
            s["name"], "yes" if s["train"] else "no", str(s["shots"]), *shown, interval, error, unit
        )
    return series


def _scale(text: str) -> float:
    """A scale such as "2500 px/m", "2.5 px/mm" or a bare number of px/m, in px/m."""
    import re

    match = re.fullmatch(r"\s*([0-9.eE+-]+)\s*(?:px\s*/\s*(m|cm|mm))?\s*", text)
    if not match:
        fail(f"--scale: write pixels per length, e.g. '2500 px/m' or '2.5 px/mm', got {text!r}")
    per = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, None: 1.0}[match.group(2)]
    try:
        return float(match.group(1)) / per
    except ValueError:
        fail(f"--scale: {text!r} is not a number of px/m")


def track(
    source: Annotated[Path, typer.Argument(help="a high-speed video, or a folder of its frames as images")],
    fps: Annotated[float, typer.Option("--fps", help="frames per second of the recording")],
    scale: Annotated[str, typer.Option("--scale", help="pixels per length, e.g. '2500 px/m'")],
    roi: Annotated[str, typer.Option("--roi", help="X,Y,W,H: the body's region on the first frame \\[px]")],
    out: Annotated[Path, typer.Option("--out", "-o", help="the CSV to write")] = Path("track.csv"),
    axis: Annotated[
        str, typer.Option("--axis", help="x | y: the direction of the launch in the image")
    ] = "x",
    overlay: Annotated[
        Path | None,
        typer.Option(
            "--overlay", help="the PNG of the tracked box on a few frames (default: the CSV's name, .png)"
        ),
    ] = None,
) -> None:
    """Follow the body through a video: time and displacement along the axis (and velocity) as
    CSV, the speed at the last trusted frames, and a picture of the box on a few frames."""
    from pneulaunch.experiment.tracking import track_video

    try:
        region = tuple(int(v) for v in roi.split(","))
    except ValueError:
        fail(f"--roi: give X,Y,W,H in pixels, got {roi!r}")
    if len(region) != 4:
        fail(f"--roi: give X,Y,W,H in pixels, got {roi!r}")
    picture = overlay if overlay is not None else _overlay_beside(out)
    if picture.suffix.lower() != ".png":
        fail(f"--overlay: must be a .png file, got {str(picture)!r}")
    from rich.console import Console

    try:  # frame by frame, with no count known before the video is read: a spinner, not a bar
        with Console(stderr=True).status(f"tracking the body through {source}"):
            report = track_video(source, fps, _scale(scale), region, out, axis, picture)  # type: ignore[arg-type]
    except ConfigError as error:
        fail(str(error))
    except ModuleNotFoundError as error:
        fail(str(error))
    typer.echo(f"wrote {report.csv}")
    typer.echo(f"wrote {report.overlay} (the tracked box on a few frames: check the lock)")
    for line in track_summary(report):
        typer.echo(line)


def _overlay_beside(out: Path) -> Path:
    """The overlay's default path: the CSV's, ending in .png (``_overlay.png`` if it already did)."""
    return (
        out.with_name(f"{out.stem}_overlay.png") if out.suffix.lower() == ".png" else out.with_suffix(".png")
    )


def track_summary(report: Any) -> list[str]:
    """The lines ``track`` prints: the speed at the last trusted frames [m/s] (and in
    px/frame), and how many frames were trusted and how each frame was found."""
    found = report.track
    first, last = report.speed_frames
    speed = "speed at the last trusted frames: not measured (fewer than two trusted frames)"
    if math.isfinite(report.speed):
        error = f" +- {report.speed_error:.2g}" if math.isfinite(report.speed_error) else ""
        pixels = report.speed * report.scale / report.fps
        speed = (
            f"speed at the last trusted frames ({first}-{last}): {report.speed:.4g}{error} m/s"
            f" ({pixels:.4g} px/frame)"
        )
    ways = ", ".join(f"{how} {list(found.found_by).count(how)}" for how in dict.fromkeys(found.found_by))
    trusted = int(found.trusted.sum())
    share = f"trusted: {trusted} of {len(found.trusted)} frames ({100 * report.trusted_fraction:.1f} %)"
    return [speed, f"{share}; found by {ways}"]
