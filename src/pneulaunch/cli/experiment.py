"""Experiment commands: ``calibrate`` (fit the model to measured series, predict the others)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from pneulaunch.cli.common import emit, fail, format_value, holding, load, progress_bar, use_units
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
        int, typer.Option(help="bootstrap refits over shots for the 95 % intervals", min=0)
    ] = 40,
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
    from pneulaunch.overrides import parse_override

    use_units(units)
    if data is None:
        fail("--data: give the experiment file (TOML) that lists the series")
    launch = load(config, preset, set_)
    bounds: dict[str, Any] = {}
    for item in fit or []:
        path, value = parse_override(item)
        bounds[".".join(path)] = value
    try:
        series = read_experiment(data, launch)
    except ConfigError as error:
        fail(str(error))
    with holding(out), progress_bar() as bar:
        task = bar.add_task("bootstrap refits", total=bootstrap, status="")
        try:
            result = run(launch, series, bounds, train=train, bootstrap=bootstrap, seed=seed,
                         progress=lambda done, total: bar.update(task, completed=done))  # fmt: skip
        except ConfigError as error:
            fail(str(error))
    for warning in result.warnings:
        typer.echo(f"warning: {warning}", err=True)
    emit(result, out, as_json, print_calibration)


def print_calibration(result: Any) -> None:
    """The fitted values with their intervals, and each series measured against predicted."""
    from rich.console import Console
    from rich.table import Table

    from pneulaunch.cli.common import display

    console = Console()
    table = Table(title="calibrated", title_justify="left")
    for column in ("key", "fitted", "95 % low", "95 % high", "unit"):
        table.add_column(column, justify="left" if column == "key" else "right")
    for key, value in result.fitted.items():
        unit, factor = display(key)
        low, high = result.interval_95.get(key, (None, None))
        cells = [f"{v * factor:.5g}" if v is not None else "-" for v in (value, low, high)]
        table.add_row(key, *cells, unit)
    console.print(table)
    series = Table(title="series: measured exit velocity against the calibrated model", title_justify="left")
    for column in ("series", "trained on", "shots", "measured", "scatter", "predicted", "error", "unit"):
        series.add_column(column, justify="left" if column == "series" else "right")
    for s in result.series:
        shown = [
            format_value(s[key], "m/s")[0]
            for key in ("measured_mean_m_s", "measured_std_m_s", "predicted_m_s", "error")
        ]
        series.add_row(
            s["name"], "yes" if s["train"] else "no", str(s["shots"]), *shown, format_value(1.0, "m/s")[1]
        )
    console.print(series)
