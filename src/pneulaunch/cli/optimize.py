"""Design commands: ``optimize`` (the paper's PSO, or DE) and ``pareto`` (NSGA-II fronts)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from pneulaunch.cli.common import (
    INTERRUPTED,
    display,
    emit,
    fail,
    format_cell,
    format_value,
    holding,
    load,
    localized,
    need_variables,
    progress_bar,
    use_units,
)
from pneulaunch.cli.options import ConfigArg, JsonOpt, PresetOpt, SetOpt, UnitsOpt, out_option
from pneulaunch.errors import ConfigError


def optimize(
    config: ConfigArg = None,
    preset: PresetOpt = None,
    set_: SetOpt = None,
    particles: Annotated[int | None, typer.Option(help="swarm size N (paper: 50)", min=2)] = None,
    generations: Annotated[int | None, typer.Option(help="generations G (paper: 500)", min=1)] = None,
    seed: Annotated[int | None, typer.Option(help="random seed", min=0)] = None,
    algorithm: Annotated[str | None, typer.Option(help="pso (the paper's) or de (scipy)")] = None,
    objective: Annotated[
        str | None, typer.Option(help="paper | max_exit_velocity | min_gas_used | min_peak_acceleration")
    ] = None,
    as_json: JsonOpt = False,
    out: Annotated[Path | None, out_option("summary, convergence, plots")] = None,
    resume: Annotated[bool, typer.Option(help="continue from the checkpoint in --out")] = False,
    fresh: Annotated[bool, typer.Option(help="start over, replacing the checkpoint in --out")] = False,
    units: UnitsOpt = "si",
) -> None:
    """Optimize the design variables of the \\[optimize] table (default: the paper's Table 1 and PSO)."""
    from pneulaunch.optimize import optimize as run

    use_units(units)
    launch = load(config, preset, set_)
    need_variables(launch, "optimize")
    if resume and out is None:
        fail("--resume needs --out DIR (the checkpoint is DIR/checkpoint.json)")
    if resume and (algorithm or launch.optimize.algorithm) != "pso":
        fail("--resume: only the PSO keeps checkpoints (--algorithm pso)")
    checkpoint = out / "checkpoint.json" if out is not None else None
    if resume and fresh:
        fail("--resume and --fresh: choose one (continue the checkpoint, or start over)")
    if checkpoint is not None and checkpoint.exists() and not (resume or fresh):
        fail(
            f"--out {out}: {checkpoint} holds an earlier run; "
            "continue it with --resume, or start over with --fresh"
        )
    total = generations or launch.optimize.generations
    with holding(out), progress_bar() as bar:
        task = bar.add_task(f"{algorithm or launch.optimize.algorithm} generations", total=total, status="")
        done = {"generation": 0}

        def report(generation: int, best: float | None, violation: float) -> None:
            done["generation"] = generation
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
            fail(str(error))
        except KeyboardInterrupt:
            bar.stop()
            hint = (
                f"; the checkpoint {checkpoint} holds it: continue with the same command and --resume"
                if checkpoint is not None
                else " (with --out DIR a run keeps a checkpoint to --resume from)"
            )
            typer.echo(f"interrupted at generation {done['generation']}{hint}", err=True)
            raise typer.Exit(INTERRUPTED) from None
        if resume and result.extra.get("resumed_from_generation") == result.generations:
            typer.echo(
                f"note: {checkpoint} already holds the {result.generations} generations asked", err=True
            )
        emit(result, out, as_json, print_optimum)


def print_optimum(result: Any) -> None:
    """The optimum's variables against the start and the bounds, and both launches."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    from pneulaunch.summary import SUMMARY_FIELDS

    console = Console()
    table = Table(
        title=f"{result.algorithm.upper()} optimum of {result.problem.config.name}", title_justify="left"
    )
    for column in ("design variable", "start", "optimum", "lower", "upper", "unit", "at bound"):
        table.add_column(column, justify="left" if column in ("design variable", "at bound") else "right")
    start = result.problem.variables_of(result.problem.config)
    sides = result.at_bound()
    for j, name in enumerate(result.problem.names):
        shown, scale = display(name)
        values = (start[j], result.best[name], result.problem.lower[j], result.problem.upper[j])
        table.add_row(name, *(f"{v * scale:.5g}" for v in values), shown, sides[name] or "")
    console.print(table)
    for warning in result.warnings():
        console.print(f"[yellow]warning: {escape(localized(warning))}[/yellow]")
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
    for key in (
        "exit_time_s",
        "exit_velocity_m_s",
        "peak_acceleration_m_s2",
        "peak_tube_pressure_pa",
        "cylinder_pressure_at_exit_pa",
        "gas_used_kg",
    ):
        label, unit = SUMMARY_FIELDS[key]
        a, _ = format_cell(result.start_result.summary[key], unit)
        b, shown = format_cell(result.summary[key], unit)
        summary.add_row(label, a, b, shown)
    console.print(summary)


def pareto(
    config: ConfigArg = None,
    preset: PresetOpt = None,
    set_: SetOpt = None,
    population: Annotated[int, typer.Option(help="NSGA-II population size", min=4)] = 100,
    generations: Annotated[int, typer.Option(help="generations", min=1)] = 100,
    seed: Annotated[int, typer.Option(help="random seed", min=0)] = 0,
    as_json: JsonOpt = False,
    out: Annotated[Path | None, out_option("the front (CSV, JSON) and plot")] = None,
    units: UnitsOpt = "si",
) -> None:
    """Front of exit velocity against peak acceleration and gas used (pymoo NSGA-II)."""
    use_units(units)
    from pneulaunch.optimize.pareto import paper_reference, pareto_front
    from pneulaunch.optimize.problem import DesignProblem

    launch = load(config, preset, set_)
    need_variables(launch, "pareto")
    try:
        problem = DesignProblem(launch)
    except ConfigError as error:
        fail(str(error))
    with holding(out):  # a folder that cannot be written is refused before the work
        with progress_bar() as bar:
            task = bar.add_task("NSGA-II generations", total=generations, status="")
            result = pareto_front(
                problem,
                population=population,
                generations=generations,
                seed=seed,
                reference_design=paper_reference(problem),
                progress=lambda g, size: bar.update(task, completed=g, status=f"front {size}"),
            )
        emit(result, out, as_json, print_front)


def print_front(result: Any) -> None:
    """Every n-th member of the front (at most about 15 rows), and the paper's optimum."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    problem = result.problem
    frame = result.to_dataframe()
    table = Table(
        title=f"NSGA-II front: {len(frame)} designs ({result.evaluations} evaluations)", title_justify="left"
    )
    shown = {name: display(name) for name in problem.names}
    headers = [f"{n} [{shown[n][0]}]" for n in problem.names]
    figures = (
        ("exit_velocity_m_s", "m/s", "exit velocity"),
        ("peak_acceleration_m_s2", "m/s^2", "peak acceleration"),
        ("gas_used_kg", "kg", "gas used"),
    )
    headers += [f"{what} [{format_value(1.0, unit)[1]}]" for _, unit, what in figures]
    for header in headers:
        table.add_column(escape(header), justify="right")
    step = max(1, len(frame) // 15)
    for _, row in frame.iloc[::step].iterrows():
        table.add_row(
            *(f"{row[name] * shown[name][1]:.4g}" for name in problem.names),
            *(format_value(float(row[key]), unit)[0] for key, unit, _ in figures),
        )
    console = Console()
    console.print(table)
    for warning in result.warnings():
        console.print(f"[yellow]warning: {escape(localized(warning))}[/yellow]")
    if result.reference is not None:
        r = result.reference
        console.print(
            f"paper's optimum (Table 2): {r['exit_velocity_m_s']:.3f} m/s, "
            f"{r['peak_acceleration_m_s2']:.1f} m/s^2, {r['gas_used_kg'] * 1e3:.2f} g"
        )
