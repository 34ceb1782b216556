"""The ``pneulaunch`` command line: a thin layer over the Python API.

Exit codes: 0 for a completed simulation whatever its outcome (exited or stalled), 2 for invalid
input, 1 if the integrator failed (outcome ``failed``: a numerical failure, reported with its
reason in the summary).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated, Any

import typer

from pneulaunch.config import ConfigError

app = typer.Typer(
    name="pneulaunch",
    help="Interior ballistics of pneumatic launchers: simulate a launch from a config file.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

INVALID_INPUT = 2
SOLVER_FAILED = 1  # the integrator gave up: the run did not complete


def _fail(message: str) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(INVALID_INPUT)


def _length(option: str, text: str) -> float:
    """A length option ("10 cm", "0.1 m", or a bare number in m) in metres, >= 0."""
    from pneulaunch.units import UnitError, to_si

    try:
        value = to_si(text, "m")
    except UnitError as error:
        _fail(f"{option}: {error}")
    if value < 0:
        _fail(f"{option}: must be a distance >= 0 m, got {text!r}")
    return value


def _load(config: Path | None, preset: str | None, overrides: list[str] | None) -> Any:
    from pneulaunch.config import load_config

    try:
        return load_config(config, preset=preset, overrides=overrides or [])
    except ConfigError as error:
        _fail(str(error))


def _format_value(value: Any, unit: str) -> tuple[str, str]:
    """A summary value as (number, unit) for display; pressures in MPa."""
    if value is None:
        return "-", ""
    if isinstance(value, bool):
        return ("yes" if value else "no"), ""
    if unit == "Pa":
        return f"{value / 1e6:.4f}", "MPa"
    if unit == "-":
        return (f"{value:.2e}" if abs(value) < 1e-3 else f"{value:.4g}"), "-"
    return f"{value:.4g}", unit


def _print_summary(result: Any) -> None:
    from rich.console import Console
    from rich.table import Table

    from pneulaunch.result import SUMMARY_FIELDS

    console = Console()
    s = result.summary
    colour = "green" if result.exited else "yellow"
    table = Table(title=f"pneulaunch: {result.config.name}", title_justify="left")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    table.add_row("outcome", f"[{colour}]{result.outcome}[/{colour}]", "")
    table.add_row("reason", result.reason, "")
    for key, (label, unit) in SUMMARY_FIELDS.items():
        table.add_row(label, *_format_value(s.get(key), unit))
    console.print(table)
    events = ", ".join(f"{e.description} at {e.time:.4f} s" for e in result.events)
    console.print(f"events: {events}")


def _emit(result: Any, out: Path | None, as_json: bool, show: Any) -> None:
    """Save a result to --out (if given), then print it as one JSON object or with ``show``."""
    if out is not None:
        try:
            paths = result.save(out)
        except OSError as error:
            _fail(f"--out {out}: cannot write ({error.strerror or error})")
        if not as_json:
            typer.echo(f"wrote {', '.join(str(p) for p in paths.values())}")
    if as_json:
        typer.echo(json.dumps(result.to_dict(), allow_nan=False))
    else:
        show(result)


@app.command()
def simulate(
    config: Annotated[
        Path | None, typer.Argument(help="TOML config file (default: the minirobot preset)")
    ] = None,
    preset: Annotated[str | None, typer.Option("--preset", "-p", help="name of a shipped preset")] = None,
    set_: Annotated[
        list[str] | None,
        typer.Option("--set", "-s", help="override one key, e.g. valve.area='1e-4 m^2' (repeatable)"),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object instead of a table")] = False,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="write CSV, JSON, TOML and plots here")
    ] = None,
) -> None:
    """Simulate one launch and print its summary."""
    from pneulaunch import simulate as run

    launch = _load(config, preset, set_)
    result = run(launch)
    _emit(result, out, as_json, _print_summary)
    if result.outcome == "failed":
        raise typer.Exit(SOLVER_FAILED)


@app.command("compare")
def compare_runs(
    runs: Annotated[
        list[Path],
        typer.Argument(
            help="result folders (simulate --out) or CFD case folders; the first is the reference"
        ),
    ],
    label: Annotated[
        list[str] | None, typer.Option("--label", "-l", help="a name per run (repeatable)")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object instead of a table")] = False,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="write compare.json and compare.png here")
    ] = None,
) -> None:
    """Compare launches: exit figures against the first run, histories overlaid."""
    from pneulaunch.compare import compare, load_run

    labels = list(label or [])
    if labels and len(labels) != len(runs):
        _fail(f"--label: give one per run ({len(runs)}), got {len(labels)}")
    labels = labels or [p.name for p in runs]
    results = []
    for path in runs:
        try:
            results.append(load_run(path))
        except (OSError, ValueError, KeyError) as error:
            _fail(f"{path}: cannot read ({error})")
    report = compare(results, labels)
    if out is not None:
        from pneulaunch.plotting import plot_comparison, save_figure

        try:
            out.mkdir(parents=True, exist_ok=True)
            (out / "compare.json").write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
            save_figure(plot_comparison(results, labels, panels=COMPARE_PANELS), out / "compare.png")
        except OSError as error:
            _fail(f"--out {out}: cannot write ({error.strerror or error})")
    if as_json:
        typer.echo(json.dumps(report, allow_nan=False))
        return
    _print_comparison(report)
    if out is not None:
        typer.echo(f"wrote {out / 'compare.json'}, {out / 'compare.png'}")


COMPARE_PANELS = (
    ("tube_pressure", 1e-6, "pressure behind the robot [MPa]"),
    ("velocity", 1.0, "robot velocity [m/s]"),
    ("displacement", 1.0, "robot displacement [m]"),
    ("acceleration", 1.0, "robot acceleration [m/s^2]"),
)


def _print_comparison(report: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    from pneulaunch.compare import COMPARED
    from pneulaunch.result import SUMMARY_FIELDS

    table = Table(title=f"compared with {report['reference']}", title_justify="left")
    table.add_column("quantity")
    table.add_column("unit")
    for run in report["runs"]:
        table.add_column(run["label"], justify="right")
    table.add_row("solver", "", *[run["solver"] for run in report["runs"]])
    table.add_row("outcome", "", *[run["outcome"] for run in report["runs"]])
    for key in COMPARED:
        name, unit = SUMMARY_FIELDS[key]
        cells = []
        for run in report["runs"]:
            number, _ = _format_value(run[key], unit)
            difference = run["relative_difference"][key]
            cells.append(
                number if difference is None or run is report["runs"][0] else f"{number} ({difference:+.1%})"
            )
        table.add_row(name, "MPa" if unit == "Pa" else unit, *cells)
    Console().print(table)


def _progress_bar() -> Any:
    """A rich progress bar on stderr (stdout stays clean for --json)."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("{task.fields[status]}"),
        console=Console(stderr=True),
        transient=True,
    )


@app.command()
def optimize(
    config: Annotated[
        Path | None, typer.Argument(help="TOML config file (default: the minirobot preset)")
    ] = None,
    preset: Annotated[str | None, typer.Option("--preset", "-p", help="name of a shipped preset")] = None,
    set_: Annotated[
        list[str] | None, typer.Option("--set", "-s", help="override one key, e.g. optimize.seed=3")
    ] = None,
    particles: Annotated[int | None, typer.Option(help="swarm size N (paper: 50)", min=2)] = None,
    generations: Annotated[int | None, typer.Option(help="generations G (paper: 500)", min=1)] = None,
    seed: Annotated[int | None, typer.Option(help="random seed", min=0)] = None,
    algorithm: Annotated[str | None, typer.Option(help="pso (the paper's) or de (scipy)")] = None,
    objective: Annotated[
        str | None,
        typer.Option(help="paper | max_exit_velocity | min_gas_used | min_peak_acceleration"),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object instead of a table")] = False,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="write summary, convergence, plots here")
    ] = None,
    resume: Annotated[bool, typer.Option(help="continue from the checkpoint in --out")] = False,
) -> None:
    """Optimize the design variables of [optimize] (default: the paper's Table 1 and PSO)."""
    from pneulaunch.optimize import optimize as run

    launch = _load(config, preset, set_)
    if resume and out is None:
        _fail("--resume needs --out DIR (the checkpoint is DIR/checkpoint.json)")
    checkpoint = out / "checkpoint.json" if out is not None else None
    total = generations or launch.optimize.generations
    with _progress_bar() as bar:
        task = bar.add_task(f"{algorithm or launch.optimize.algorithm} generations", total=total, status="")

        def report(generation: int, best: float | None, violation: float) -> None:
            status = (
                f"best {best:.5g}"
                if best is not None
                else f"no feasible design yet (violation {violation:.3g})"
            )
            bar.update(task, completed=generation, status=status)

        try:
            result = run(
                launch,
                algorithm=algorithm,
                particles=particles,
                generations=generations,
                seed=seed,
                objective=objective,
                checkpoint=checkpoint,
                resume=resume,
                progress=report,
            )
        except (FileNotFoundError, ValueError) as error:  # ConfigError is a ValueError
            _fail(str(error))
    _emit(result, out, as_json, _print_optimum)


# SI unit -> (display unit, factor) for design variables in tables
DISPLAY_UNITS = {"Pa": ("MPa", 1e-6), "m^3": ("L", 1e3), "m^2": ("mm^2", 1e6)}


def _display(key: str) -> tuple[str, float]:
    from pneulaunch.config import unit_of

    unit = unit_of(key)
    return DISPLAY_UNITS.get(unit, (unit, 1.0))


def _print_optimum(result: Any) -> None:
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    from pneulaunch.result import SUMMARY_FIELDS

    console = Console()
    table = Table(
        title=f"{result.algorithm.upper()} optimum of {result.problem.config.name}", title_justify="left"
    )
    for column in ("design variable", "start", "optimum", "lower", "upper", "unit"):
        table.add_column(column, justify="left" if column == "design variable" else "right")
    start = result.problem.variables_of(result.problem.config)
    for j, name in enumerate(result.problem.names):
        shown, scale = _display(name)
        values = (start[j], result.best[name], result.problem.lower[j], result.problem.upper[j])
        table.add_row(name, *(f"{v * scale:.5g}" for v in values), shown)
    console.print(table)
    objective = "-" if result.objective is None else f"{result.objective:.6g}"
    console.print(
        f"objective ({escape(result.problem.objective_label)}): {objective}; feasible: {result.feasible}; "
        f"{result.evaluations} evaluations, {result.generations} generations, "
        f"{result.wall_time_s:.2f} s, seed {result.seed}"
    )
    summary = Table(
        title="launch of the optimum (reference integrator) against the start", title_justify="left"
    )
    for column in ("quantity", "start", "optimum", "unit"):
        summary.add_column(column, justify="left" if column == "quantity" else "right")
    for key in ("exit_time_s", "exit_velocity_m_s", "peak_acceleration_m_s2", "peak_tube_pressure_pa",
                "cylinder_pressure_at_exit_pa", "gas_used_kg"):  # fmt: skip
        label, unit = SUMMARY_FIELDS[key]
        a, _ = _format_value(result.start_result.summary[key], unit)
        b, shown = _format_value(result.summary[key], unit)
        summary.add_row(label, a, b, shown)
    console.print(summary)


@app.command()
def pareto(
    config: Annotated[
        Path | None, typer.Argument(help="TOML config file (default: the minirobot preset)")
    ] = None,
    preset: Annotated[str | None, typer.Option("--preset", "-p", help="name of a shipped preset")] = None,
    set_: Annotated[list[str] | None, typer.Option("--set", "-s", help="override one key")] = None,
    population: Annotated[int, typer.Option(help="NSGA-II population size", min=4)] = 100,
    generations: Annotated[int, typer.Option(help="generations", min=1)] = 100,
    seed: Annotated[int, typer.Option(help="random seed", min=0)] = 0,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object instead of a table")] = False,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="write the front (CSV, JSON) and plot")
    ] = None,
) -> None:
    """Front of exit velocity against peak acceleration and gas used (pymoo NSGA-II)."""
    from pneulaunch.config import TABLE_1_VARIABLES, load_config
    from pneulaunch.optimize.pareto import pareto_front
    from pneulaunch.optimize.problem import DesignProblem

    launch = _load(config, preset, set_)
    try:
        problem = DesignProblem(launch)
    except ConfigError as error:
        _fail(str(error))
    paper = DesignProblem(load_config(preset="minirobot"), dict(TABLE_1_VARIABLES))
    table_2 = paper.variables_of(paper.config)
    reference = (
        dict(zip(paper.names, table_2, strict=True)) if set(problem.names) == set(paper.names) else None
    )
    with _progress_bar() as bar:
        task = bar.add_task("NSGA-II generations", total=generations, status="")
        result = pareto_front(
            problem,
            population=population,
            generations=generations,
            seed=seed,
            reference_design=reference,
            progress=lambda g, size: bar.update(task, completed=g, status=f"front {size}"),
        )
    _emit(result, out, as_json, lambda r: _print_front(r, problem))


def _print_front(result: Any, problem: Any) -> None:
    from rich.console import Console
    from rich.table import Table

    frame = result.to_dataframe()
    table = Table(
        title=f"NSGA-II front: {len(frame)} designs ({result.evaluations} evaluations)", title_justify="left"
    )
    shown = {name: _display(name) for name in problem.names}
    headers = [f"{n} [{shown[n][0]}]" for n in problem.names]
    headers += ["exit velocity [m/s]", "peak acceleration [m/s^2]", "gas used [g]"]
    from rich.markup import escape

    for header in headers:
        table.add_column(escape(header), justify="right")
    step = max(1, len(frame) // 15)
    for _, row in frame.iloc[::step].iterrows():
        table.add_row(
            *(f"{row[name] * shown[name][1]:.4g}" for name in problem.names),
            f"{row['exit_velocity_m_s']:.3f}",
            f"{row['peak_acceleration_m_s2']:.1f}",
            f"{row['gas_used_kg'] * 1e3:.2f}",
        )
    console = Console()
    console.print(table)
    if result.reference is not None:
        r = result.reference
        console.print(
            f"paper's optimum (Table 2): {r['exit_velocity_m_s']:.3f} m/s, "
            f"{r['peak_acceleration_m_s2']:.1f} m/s^2, {r['gas_used_kg'] * 1e3:.2f} g"
        )


cfd_app = typer.Typer(
    help="CFD of the launch with OpenFOAM (2D axisymmetric gas-water VOF).", no_args_is_help=True
)
app.add_typer(cfd_app, name="cfd")


@cfd_app.command("setup")
def cfd_setup(
    config: Annotated[
        Path | None, typer.Argument(help="TOML config file (default: the minirobot preset)")
    ] = None,
    case: Annotated[Path, typer.Option("--case", help="folder to write the OpenFOAM case into")] = Path(
        "case"
    ),
    preset: Annotated[str | None, typer.Option("--preset", "-p", help="name of a shipped preset")] = None,
    set_: Annotated[list[str] | None, typer.Option("--set", "-s", help="override one key")] = None,
    resolution: Annotated[str, typer.Option(help="coarse | medium | fine")] = "coarse",
    turbulence: Annotated[str, typer.Option(help="laminar | realizableKE (the paper's)")] = "laminar",
    motion: Annotated[
        str, typer.Option(help="coupled (6-DOF, the CFD's own motion) | prescribed (lumped displacement)")
    ] = "coupled",
    past: Annotated[
        str, typer.Option(help="the run stops when the robot's tail is this far past the muzzle")
    ] = "10 cm",
    far_lengths: Annotated[
        float, typer.Option(help="length of the water domain beyond the muzzle, in tube lengths")
    ] = 3.0,
    far_radii: Annotated[float, typer.Option(help="radius of the water domain, in robot diameters")] = 10.0,
) -> None:
    """Write a complete OpenFOAM case for a design (run it with `pneulaunch cfd run` or ./Allrun)."""
    from pneulaunch.cfd.case import write_case

    launch = _load(config, preset, set_)
    try:
        info = write_case(
            launch,
            case,
            resolution=resolution,
            turbulence=turbulence,
            motion=motion,
            past=_length("--past", past),
            far_lengths=far_lengths,
            far_radii=far_radii,
        )
    except ValueError as error:
        _fail(str(error))
    valve = "choked throughout" if info.choked_until is None else f"unchokes at {info.choked_until:.4f} s"
    typer.echo(
        f"wrote {info.path} ({resolution}, {turbulence}, {motion} motion, end {info.end_time:.4g} s; "
        f"lumped valve {valve})"
    )


@cfd_app.command("run")
def cfd_run(
    case: Annotated[Path, typer.Argument(help="case folder written by `cfd setup`")],
    np_: Annotated[int, typer.Option("--np", help="MPI processes (1: serial)", min=1)] = 1,
    until: Annotated[float | None, typer.Option(help="stop at this simulated time [s]")] = None,
    past: Annotated[
        str | None,
        typer.Option(
            help="stop when the robot's tail is this far past the muzzle, e.g. '10 cm' (default: as set up)"
        ),
    ] = None,
) -> None:
    """Mesh (first time) and run the case, resuming from its last written time."""
    from pneulaunch.cfd.run import CFDError, end_time, run

    past_m = _length("--past", past) if past is not None else None

    try:
        total = until if until is not None else end_time(case)
    except (OSError, KeyError):
        _fail(f"{case}: not a case folder (no system/controlDict); write one with `pneulaunch cfd setup`")
    with _progress_bar() as bar:
        task = bar.add_task("simulated time [s]", total=total, status="")
        try:
            log = run(
                case,
                processes=np_,
                until=until,
                past=past_m,
                progress=lambda t, end: bar.update(task, completed=t, total=end, status=f"t = {t:.5f} s"),
            )
        except CFDError as error:
            typer.echo(f"error: {error}", err=True)
            raise typer.Exit(1) from None
    typer.echo(f"done; log in {log}")


@cfd_app.command("post")
def cfd_post(
    case: Annotated[Path, typer.Argument(help="case folder")],
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    images: Annotated[
        str | None, typer.Option(help="comma-separated written times to draw the phase field of, e.g. 0,0.1")
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out", "-o", help="write the run as a result (CSV, JSON, TOML, plot) like simulate --out"
        ),
    ] = None,
) -> None:
    """The robot's motion and the chamber pressure of a run, exit time and velocity."""
    from pneulaunch.cfd.post import read_launch

    try:
        launch = read_launch(case)
    except (OSError, KeyError, ValueError) as error:
        _fail(f"{case}: cannot read the case ({error})")
    if images:
        from pneulaunch.cfd.images import phase_figure

        times = [t.strip() for t in images.split(",") if t.strip()]
        missing = [t for t in times if not (case / t / "alpha.water").exists()]
        if missing:
            _fail(f"--images: no written time {', '.join(missing)} in {case}")
        from pneulaunch.plotting import save_figure

        save_figure(phase_figure(case, times), case / "phase.png")
        if not as_json:
            typer.echo(f"wrote {case / 'phase.png'}")
    if out is not None:
        from pneulaunch.config import load_config

        try:
            paths = launch.to_result(load_config(case / "pneulaunch-config.toml")).save(out)
        except OSError as error:
            _fail(f"--out {out}: cannot write ({error.strerror or error})")
        if not as_json:
            typer.echo(f"wrote {', '.join(str(p) for p in paths.values())}")
    from pneulaunch.cfd.post import read_timing

    summary = launch.summary() | read_timing(case, launch.start_time())
    if as_json:
        typer.echo(json.dumps(summary, allow_nan=False))
        return
    for key, value in summary.items():
        typer.echo(f"{key:28s} {value}")


@app.command()
def presets() -> None:
    """List the shipped presets."""
    from pneulaunch.presets import list_presets

    for name, description in list_presets().items():
        typer.echo(f"{name:20s} {description}")


@app.command()
def init(
    file: Annotated[Path, typer.Argument(help="where to write the template config")],
    force: Annotated[bool, typer.Option("--force", help="overwrite an existing file")] = False,
) -> None:
    """Write a commented template config (the minirobot design) to FILE."""
    from importlib import resources

    if file.exists() and not force:
        _fail(f"{file} exists (use --force to overwrite)")
    text = (resources.files("pneulaunch") / "templates" / "launcher.toml").read_text(encoding="utf-8")
    try:
        file.write_text(text, encoding="utf-8")
    except OSError as error:
        _fail(f"cannot write {file}: {error.strerror}")
    typer.echo(f"wrote {file}; run it with: pneulaunch simulate {file}")


def main() -> None:
    """Console entry point."""
    try:
        app()
    except ConfigError as error:  # raised outside the loaders, e.g. by a preset file
        typer.echo(f"error: {error}", err=True)
        sys.exit(INVALID_INPUT)


if __name__ == "__main__":
    main()
