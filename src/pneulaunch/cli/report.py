"""The ``report`` command: one self-contained HTML page of a design (:mod:`pneulaunch.studies.report`)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from pneulaunch.cli.common import fail, fit_bounds, load, need_variables, use_units
from pneulaunch.cli.options import ConfigArg, JsonOpt, PresetOpt, SetOpt, UnitsOpt
from pneulaunch.cli.studies import ExecutorOpt, SchedulerOpt, WorkersOpt, checked, running

CompareOpt = Annotated[
    list[Path] | None,
    typer.Option(
        "--compare",
        help="another design's config (TOML) to set beside this one: differing inputs, launch figures, "
        "launches overlaid (repeatable)",
    ),
]
DataOpt = Annotated[
    Path | None,
    typer.Option(
        "--data", help="experiment file (TOML, as calibrate reads it): add the model calibrated to it"
    ),
]
FitOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--fit", help="KEY=\\[LO, HI]: a config key to calibrate to --data within bounds (repeatable)"
    ),
]


def report(
    config: ConfigArg = None,
    preset: PresetOpt = None,
    set_: SetOpt = None,
    out: Annotated[Path, typer.Option("--out", "-o", help="the HTML file to write")] = ...,  # type: ignore[assignment]
    optimize: Annotated[
        bool, typer.Option("--optimize", help="add the optimum of the config's \\[optimize] table")
    ] = False,
    sensitivity: Annotated[
        bool, typer.Option("--sensitivity", help="add Sobol' indices over \\[optimize.variables]")
    ] = False,
    samples: Annotated[
        int, typer.Option(help="Sobol' base samples of --sensitivity (a power of two)")
    ] = 1024,
    compare: CompareOpt = None,
    data: DataOpt = None,
    fit: FitOpt = None,
    bootstrap: Annotated[
        int, typer.Option(help="bootstrap refits of --data for the 95 % intervals", min=0)
    ] = 40,
    executor: ExecutorOpt = "local",
    scheduler: SchedulerOpt = None,
    workers: WorkersOpt = None,
    as_json: JsonOpt = False,
    units: UnitsOpt = "si",
) -> None:
    """One self-contained HTML design report: inputs, the launch, and the studies asked for."""
    import json

    from pneulaunch.studies.report import check_data
    from pneulaunch.studies.report import report as build
    from pneulaunch.studies.sensitivity import check_samples

    use_units(units)
    launch = load(config, preset, set_)
    if out.suffix.lower() not in (".html", ".htm"):
        fail(f"--out: give a file ending in .html, got {str(out)!r}")
    if not out.parent.is_dir():
        fail(f"--out: the folder {str(out.parent)!r} does not exist")
    for option, asked in (("--optimize", optimize), ("--sensitivity", sensitivity)):
        if asked:
            need_variables(launch, option)
    if sensitivity:
        checked(lambda: check_samples("sobol", samples))
    others = [_design(path) for path in compare or []]
    bounds = fit_bounds(fit)
    if fit and data is None:
        fail("--fit: give --data, the experiment file to calibrate to")
    if data is not None:
        checked(lambda: check_data(launch, data, bounds))
    steps = 1 + optimize + sensitivity + bool(others) + (data is not None)
    with running(launch, executor, scheduler, workers, "report") as (ex, progress):
        done = iter(range(steps + 1))

        def step(name: str) -> None:
            progress(next(done), steps, name)

        page = checked(
            lambda: build(
                launch,
                optimize=optimize,
                sensitivity=sensitivity,
                samples=samples,
                compare=others,
                data=data,
                fit=bounds,
                bootstrap=bootstrap,
                units=units,
                executor=ex,
                progress=step,
            )
        )
    try:
        page.save(out)
    except OSError as error:
        fail(f"--out {out}: cannot write ({error.strerror or error})")
    if as_json:
        typer.echo(json.dumps({**page.to_dict(), "path": str(out)}))
    else:
        typer.echo(f"wrote {out} ({', '.join(page.sections)}; {len(page.html) / 1e3:.0f} kB)")


def _design(path: Path) -> Any:
    """The config of a ``--compare`` file, or a one-line error naming the option."""
    from pneulaunch.config import load_config
    from pneulaunch.errors import ConfigError

    try:
        return load_config(path)
    except ConfigError as error:
        fail(f"--compare: {error}")


__all__ = ["report"]
