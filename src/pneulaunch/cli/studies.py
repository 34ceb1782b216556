"""Study commands: ``sweep``, ``sensitivity``, ``uncertainty`` and ``salvo`` (``report`` is
:mod:`.report`).

Each is a thin face of :mod:`pneulaunch.studies`: it reads the options into SI (units allowed),
opens the executor (``--executor local|dask``, ``--scheduler``), shows a progress bar on
stderr, and prints a table, or one JSON object with ``--json``, and writes CSV, JSON and plots
to ``--out``.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import Annotated, Any

import typer

from pneulaunch.cli.common import emit, fail, format_value, holding, load, progress_bar, use_units
from pneulaunch.cli.options import ConfigArg, JsonOpt, PresetOpt, SetOpt, UnitsOpt, out_option
from pneulaunch.errors import ConfigError

ExecutorOpt = Annotated[
    str,
    typer.Option("--executor", help="local (this process, every core) | dask (a cluster; see --scheduler)"),
]
SchedulerOpt = Annotated[
    str | None,
    typer.Option("--scheduler", help="address of a running dask scheduler (default: start a LocalCluster)"),
]
WorkersOpt = Annotated[
    int | None, typer.Option("--workers", help="LocalCluster worker processes (default: one per core)", min=1)
]
SeedOpt = Annotated[
    int, typer.Option("--seed", help="random seed (the same seed gives the same numbers)", min=0)
]
VaryOpt = Annotated[list[str], typer.Option("--vary", help="KEY=LO:HI:N, units allowed (repeatable)")]


@contextlib.contextmanager
def running(
    config: Any, executor: str, scheduler: str | None, workers: int | None, what: str
) -> Iterator[Any]:
    """(executor, progress callback) for a study, with its progress bar; bad executor options
    and unreachable schedulers are one-line errors."""
    from pneulaunch.studies.executor import executing

    try:
        with executing(config, executor, scheduler, workers) as ex, progress_bar() as bar:
            task = bar.add_task(what, total=None, status=f"{ex.name}, {ex.workers} workers")

            def progress(done: int, total: int | None, status: str | None = None) -> None:
                fields = {} if status is None else {"status": status}
                bar.update(task, completed=done, total=total, **fields)

            yield ex, progress
    except ConfigError as error:
        fail(str(error))


def checked(call: Any) -> Any:
    """``call()``, a :class:`ConfigError` from it a one-line error (exit 2)."""
    try:
        return call()
    except ConfigError as error:
        fail(str(error))


def sweep(
    config: ConfigArg = None,
    preset: PresetOpt = None,
    set_: SetOpt = None,
    vary: VaryOpt = ...,  # type: ignore[assignment]
    maximize: Annotated[
        str | None, typer.Option(help="summary key whose largest value is the optimum")
    ] = None,
    minimize: Annotated[
        str | None, typer.Option(help="summary key whose smallest value is the optimum")
    ] = None,
    executor: ExecutorOpt = "local",
    scheduler: SchedulerOpt = None,
    workers: WorkersOpt = None,
    as_json: JsonOpt = False,
    out: Annotated[Path | None, out_option("sweep.csv, sweep.json and sweep.png")] = None,
    units: UnitsOpt = "si",
) -> None:
    """A full grid over one or more keys: the optimum along each, failures, barrels too long.

    Designs that do not exit or break a constraint are marked, and so is a velocity that peaks
    inside the tube (a barrel longer than the gas can push the robot)."""
    from pneulaunch.studies.spec import parse_range
    from pneulaunch.studies.sweep import check_goal
    from pneulaunch.studies.sweep import sweep as run

    use_units(units)
    launch = load(config, preset, set_)
    if maximize and minimize:
        fail("--maximize and --minimize: give one")
    goal = maximize or minimize or "exit_velocity_m_s"
    ranges = checked(lambda: [parse_range("--vary", text, launch, grid=True) for text in vary])
    checked(lambda: check_goal(goal))
    with holding(out):
        with running(launch, executor, scheduler, workers, "sweep designs") as (ex, progress):
            result = checked(
                lambda: run(
                    launch, ranges, goal=goal, maximize=minimize is None, executor=ex, progress=progress
                )
            )
        emit(result, out, as_json, print_sweep)


def print_sweep(result: Any) -> None:
    """The optimum, where it lies in each range, and the designs that fail."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    from pneulaunch.cli.common import display
    from pneulaunch.summary import SUMMARY_FIELDS

    console = Console()
    data = result.to_dict()
    table = Table(title=f"sweep of {result.config.name}: {len(result.table)} designs", title_justify="left")
    for column in ("key", "low", "high", "values", "optimum at", "unit", "note"):
        table.add_column(column, justify="left" if column in ("key", "note") else "right")
    for r in result.ranges:
        shown, factor = display(r.key)
        entry = data["along"][r.key]
        best = "-" if entry["best"] is None else f"{entry['best'] * factor:.5g}"
        note = {
            "lower": "at the lower end: the optimum may lie below",
            "upper": "at the upper end: the optimum may lie above",
        }
        table.add_row(
            r.key,
            f"{r.low * factor:.5g}",
            f"{r.high * factor:.5g}",
            str(r.count),
            best,
            shown,
            note.get(entry["at_bound"], ""),
        )
    console.print(table)
    goal_label, goal_unit = SUMMARY_FIELDS[result.goal]
    if data["optimum"] is None:
        console.print("[yellow]no design exits and meets the constraints[/yellow]")
    else:
        value, shown = format_value(data["optimum"][result.goal], goal_unit)
        console.print(f"optimum: {escape(goal_label)} {value} {shown} ({data['goal']['sense']})")
    counts = data["counts"]
    console.print(
        f"{data['not_exited']} of {counts['designs']} designs do not exit; {data['infeasible']} exit but "
        f"break a constraint; {result.wall_time_s:.2f} s on {result.executor} ({result.workers} workers)"
    )
    peaks = data["velocity_peaks_in_tube"]
    if peaks["designs"]:
        console.print(
            f"[yellow]{peaks['designs']} designs are faster inside the tube than at its exit (a barrel "
            "too long): velocity_peaks_in_tube in the table[/yellow]"
        )


RangeOpt = Annotated[list[str], typer.Option("--vary", help="KEY=LO:HI, units allowed (repeatable)")]
OutputOpt = Annotated[
    list[str] | None,
    typer.Option("--output", help="summary key to analyse (repeatable; default: four main ones)"),
]


def sensitivity(
    config: ConfigArg = None,
    preset: PresetOpt = None,
    set_: SetOpt = None,
    vary: RangeOpt = ...,  # type: ignore[assignment]
    method: Annotated[
        str, typer.Option(help="sobol (S1, ST with intervals) | morris (mu*, sigma)")
    ] = "sobol",
    samples: Annotated[
        int, typer.Option(help="Sobol' base samples (a power of two) or Morris trajectories")
    ] = 1024,
    seed: SeedOpt = 0,
    output: OutputOpt = None,
    executor: ExecutorOpt = "local",
    scheduler: SchedulerOpt = None,
    workers: WorkersOpt = None,
    as_json: JsonOpt = False,
    out: Annotated[Path | None, out_option("sensitivity CSV tables, JSON and bar charts")] = None,
    units: UnitsOpt = "si",
) -> None:
    """Global sensitivity of the launch to the varied keys (SALib: Sobol' indices or Morris)."""
    from pneulaunch.studies.sensitivity import OUTPUTS, check
    from pneulaunch.studies.sensitivity import sensitivity as run
    from pneulaunch.studies.spec import parse_range

    use_units(units)
    launch = load(config, preset, set_)
    ranges = checked(lambda: [parse_range("--vary", text, launch, grid=False) for text in vary])
    outputs = tuple(output or OUTPUTS)
    checked(lambda: check(method, samples, ranges, outputs))
    with holding(out):
        with running(launch, executor, scheduler, workers, f"{method} designs") as (ex, progress):
            result = checked(
                lambda: run(
                    launch,
                    ranges,
                    method=method,
                    samples=samples,
                    seed=seed,
                    outputs=outputs,
                    executor=ex,
                    progress=progress,
                )
            )
        emit(result, out, as_json, print_indices)


def print_indices(result: Any) -> None:
    """One table per output: each key's indices."""
    from rich.console import Console
    from rich.table import Table

    from pneulaunch.summary import SUMMARY_FIELDS

    console = Console()
    names = (
        ("S1", "S1_conf", "ST", "ST_conf")
        if result.method == "sobol"
        else ("mu_star", "mu_star_conf", "sigma")
    )
    for output, by_key in result.indices.items():
        label, unit = SUMMARY_FIELDS[output]
        shown = format_value(1.0, unit)[1]
        title = f"{label}" + ("" if result.method == "sobol" else f" (effects in {shown})")
        table = Table(title=title, title_justify="left")
        table.add_column("key")
        for name in names:
            table.add_column(name, justify="right")
        table.add_column("note")
        doubtful = result.unreliable().get(output, {})
        for key, values in by_key.items():
            note = f"[red]unreliable[/red] ({doubtful[key]}): more --samples" if key in doubtful else ""
            table.add_row(key, *(f"{values[name]:.3g}" for name in names), note)
        console.print(table)
        mapped = result.mapped[output]
        if mapped["no_exit"] or mapped["median"]:
            console.print(
                f"  mapped: {mapped['no_exit']} designs that do not exit, {mapped['median']} without a value "
                "(to the median)"
            )
    console.print(
        f"{len(result.table)} designs ({result.method}, {result.samples} samples, seed {result.seed}); "
        f"{result.wall_time_s:.2f} s on {result.executor} ({result.workers} workers)"
    )


DistOpt = Annotated[
    list[str],
    typer.Option(
        "--dist", help="KEY=normal(mean,sd) | uniform(lo,hi) | triangular(lo,mode,hi), units allowed"
    ),
]


def uncertainty(
    config: ConfigArg = None,
    preset: PresetOpt = None,
    set_: SetOpt = None,
    dist: DistOpt = ...,  # type: ignore[assignment]
    samples: Annotated[
        int, typer.Option(help="Monte Carlo samples (a power of two: Sobol' points)", min=2)
    ] = 1024,
    seed: SeedOpt = 0,
    output: OutputOpt = None,
    histories: Annotated[
        int, typer.Option(help="samples also run with histories for the percentile bands (0: none)", min=0)
    ] = 64,
    executor: ExecutorOpt = "local",
    scheduler: SchedulerOpt = None,
    workers: WorkersOpt = None,
    as_json: JsonOpt = False,
    out: Annotated[Path | None, out_option("samples and bands (CSV), JSON, histograms and bands")] = None,
    units: UnitsOpt = "si",
) -> None:
    """Monte Carlo of uncertain inputs: percentiles of the outputs, the share that exits, bands."""
    from pneulaunch.studies.spec import parse_distribution
    from pneulaunch.studies.uncertainty import OUTPUTS
    from pneulaunch.studies.uncertainty import uncertainty as run

    use_units(units)
    launch = load(config, preset, set_)
    distributions = checked(lambda: [parse_distribution("--dist", text, launch) for text in dist])
    outputs = tuple(output or OUTPUTS)
    with holding(out):
        with running(launch, executor, scheduler, workers, "Monte Carlo samples") as (ex, progress):
            result = checked(
                lambda: run(
                    launch,
                    distributions,
                    samples=samples,
                    seed=seed,
                    outputs=outputs,
                    histories=histories,
                    executor=ex,
                    progress=progress,
                )
            )
        emit(result, out, as_json, print_percentiles)


def print_percentiles(result: Any) -> None:
    """The percentiles of each output, and the share that exits."""
    from rich.console import Console
    from rich.table import Table

    from pneulaunch.summary import SUMMARY_FIELDS

    console = Console()
    table = Table(
        title=f"uncertainty of {result.config.name}: {result.samples} samples", title_justify="left"
    )
    for column in ("output", "p5", "p50", "p95", "unit"):
        table.add_column(column, justify="left" if column == "output" else "right")
    for key, values in result.percentiles.items():
        label, unit = SUMMARY_FIELDS[key]
        cells = [format_value(values[p], unit) for p in ("p5", "p50", "p95")]
        table.add_row(label, *(c[0] for c in cells), cells[0][1])
    console.print(table)
    data = result.to_dict()
    console.print(
        f"exits: {data['exit_share']:.1%} of the valid samples; invalid samples: {data['invalid']}; "
        f"{result.sampler} sampling, seed {result.seed}; {result.wall_time_s:.2f} s on {result.executor}"
    )


def salvo(
    config: ConfigArg = None,
    preset: PresetOpt = None,
    set_: SetOpt = None,
    launches: Annotated[int, typer.Option("--launches", help="launches K from one cylinder", min=1)] = 5,
    close_time: Annotated[
        str | None, typer.Option("--close-time", help="start closing the valve at this time ('0.1 s')")
    ] = None,
    close_position: Annotated[
        str | None,
        typer.Option("--close-position", help="start closing it when the robot has moved this far"),
    ] = None,
    warm_up: Annotated[
        bool, typer.Option("--warm-up", help="the charge warms back to cylinder.temperature between launches")
    ] = False,
    design_velocity: Annotated[
        str | None, typer.Option("--design-velocity", help="default: optimize.constraints.min_exit_velocity")
    ] = None,
    executor: ExecutorOpt = "local",
    scheduler: SchedulerOpt = None,
    workers: WorkersOpt = None,
    as_json: JsonOpt = False,
    out: Annotated[Path | None, out_option("salvo.csv, salvo.json and salvo.png")] = None,
    units: UnitsOpt = "si",
) -> None:
    """Repeated launches from one cylinder without refilling: how many reach the design velocity."""
    from pneulaunch.cli.common import duration, length
    from pneulaunch.studies.salvo import salvo as run

    use_units(units)
    launch = load(config, preset, set_)
    when = None if close_time is None else duration("--close-time", close_time)
    where = None if close_position is None else length("--close-position", close_position)
    floor = None
    if design_velocity is not None:
        from pneulaunch.units import UnitError, to_si

        try:
            floor = to_si(design_velocity, "m/s")
        except UnitError as error:
            fail(f"--design-velocity: {error}")
    with holding(out):
        with running(launch, executor, scheduler, workers, "launches") as (ex, progress):
            result = checked(
                lambda: run(
                    launch,
                    launches,
                    close_time=when,
                    close_position=where,
                    warm_up=warm_up,
                    design_velocity=floor,
                    executor=ex,
                    progress=progress,
                )
            )
        emit(result, out, as_json, print_salvo)


def print_salvo(result: Any) -> None:
    """One row a launch."""
    from rich.console import Console
    from rich.table import Table

    console = Console()
    table = Table(title=f"salvo of {result.config.name}", title_justify="left")
    columns = (
        ("initial_cylinder_pressure_pa", "Pa", "cylinder before"),
        ("exit_velocity_m_s", "m/s", "exit velocity"),
        ("gas_used_kg", "kg", "gas used"),
        ("final_cylinder_temperature_k", "K", "cylinder T after"),
    )
    table.add_column("launch", justify="right")
    for _, unit, what in columns:
        table.add_column(f"{what} [{format_value(1.0, unit)[1]}]", justify="right")
    table.add_column("outcome")
    for s in result.launches:
        table.add_row(str(s["launch"]), *(format_value(s.get(k), u)[0] for k, u, _ in columns), s["outcome"])
    console.print(table)
    data = result.to_dict()
    floor = data["design_velocity_m_s"]
    what = f"reach the design velocity {floor:.4g} m/s" if floor else "exit"
    gas = data["gas_left_kg"]
    console.print(
        f"{data['reaching_design_velocity']} of {data['completed']} launches {what}; gas left "
        f"{format_value(gas, 'kg')[0]} kg" + (f"; {data['stopped']}" if data["stopped"] else "")
    )


__all__ = ["checked", "running", "salvo", "sensitivity", "sweep", "uncertainty"]
