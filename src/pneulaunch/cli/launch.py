"""Commands about single launches: ``simulate``, ``compare``, ``presets``, ``init``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

from pneulaunch.cli.common import (
    SOLVER_FAILED,
    emit,
    fail,
    format_cell,
    format_value,
    load,
    localized,
    use_units,
)
from pneulaunch.cli.options import ConfigArg, JsonOpt, OutOpt, PresetOpt, SetOpt, UnitsOpt, out_option
from pneulaunch.output import OutputBusyError


def simulate(
    config: ConfigArg = None,
    preset: PresetOpt = None,
    set_: SetOpt = None,
    as_json: JsonOpt = False,
    out: OutOpt = None,
    units: UnitsOpt = "si",
) -> None:
    """Simulate one launch and print its summary."""
    from pneulaunch.simulation import simulate as run

    use_units(units)
    result = run(load(config, preset, set_))
    for warning in result.warnings:
        typer.echo(f"warning: {localized(warning)}", err=True)
    emit(result, out, as_json, print_summary)
    if result.outcome == "failed":
        raise typer.Exit(SOLVER_FAILED)


def print_summary(result: Any) -> None:
    """A launch's summary as a table with units, and its events."""
    from rich.console import Console
    from rich.table import Table

    from pneulaunch.summary import SUMMARY_FIELDS

    console = Console()
    s = result.summary
    colour = "green" if result.exited else "yellow"
    table = Table(title=f"pneulaunch: {result.config.name}", title_justify="left")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    table.add_row("outcome", f"[{colour}]{result.outcome}[/{colour}]", "")
    table.add_row("reason", localized(result.reason), "")
    if s.get("gas_limit"):
        table.add_row("real-gas limit reached", s["gas_limit"], "")
    for key, (label, unit) in SUMMARY_FIELDS.items():
        table.add_row(label, *format_cell(s.get(key), unit))
        if key == "cylinder_temperature_at_exit_k" and s.get("cylinder_phase_at_exit"):
            table.add_row("cylinder phase at exit", s["cylinder_phase_at_exit"].replace("_", "-"), "")
    console.print(table)
    if s.get("velocity_peaks_in_tube"):
        console.print(
            f"[yellow]note: the robot was fastest at {s['peak_velocity_displacement_m']:.4g} m of travel "
            f"({s['peak_velocity_m_s']:.4g} m/s) and slowed before the muzzle: the tube is longer than "
            "the gas can push it[/yellow]"
        )
    events = ", ".join(f"{e.description} at {e.time:.4f} s" for e in result.events)
    console.print(f"events: {events}")


def compare(
    runs: Annotated[
        list[Path],
        typer.Argument(
            help="result folders (simulate --out) or CFD case folders; the first is the reference"
        ),
    ],
    label: Annotated[
        list[str] | None, typer.Option("--label", "-l", help="a name per run (repeatable)")
    ] = None,
    as_json: JsonOpt = False,
    out: Annotated[Path | None, out_option("compare.json and compare.png")] = None,
    units: UnitsOpt = "si",
) -> None:
    """Compare launches: exit figures against the first run, histories overlaid."""
    use_units(units)
    from pneulaunch.compare import compare as compare_runs
    from pneulaunch.compare import load_run, save_comparison
    from pneulaunch.summary import json_safe

    labels = list(label or [])
    if labels and len(labels) != len(runs):
        fail(f"--label: give one per run ({len(runs)}), got {len(labels)}")
    labels = labels or [p.name for p in runs]
    results = []
    for path in runs:
        tube_length = next((r.config.tube.length for r in results if hasattr(r, "config")), None)
        try:
            results.append(load_run(path, tube_length))
        except (OSError, ValueError, KeyError) as error:
            fail(f"{path}: cannot read ({error})")
    report = compare_runs(results, labels)
    if out is not None:
        try:
            written = save_comparison(report, results, labels, out, units)
        except OutputBusyError as error:
            fail(f"--out {error}")
        except OSError as error:
            fail(f"--out {out}: cannot write ({error.strerror or error})")
    if as_json:
        typer.echo(json.dumps(json_safe(report), allow_nan=False))
        return
    print_comparison(report)
    if out is not None:
        typer.echo(f"wrote {', '.join(str(p) for p in written)}")


def print_comparison(report: dict[str, Any]) -> None:
    """The figures of several runs side by side, with their differences from the first."""
    from rich.console import Console
    from rich.table import Table

    from pneulaunch.compare import COMPARED
    from pneulaunch.summary import SUMMARY_FIELDS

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
            number, _ = format_cell(run[key], unit)
            difference = run["relative_difference"][key]
            first = run is report["runs"][0]
            cells.append(number if difference is None or first else f"{number} ({difference:+.1%})")
        table.add_row(name, format_value(1.0, unit)[1] if unit != "-" else "-", *cells)
    Console().print(table)


def presets(as_json: JsonOpt = False) -> None:
    """List the shipped presets (``--json``: their names, descriptions, media and gases)."""
    from pneulaunch.config import parse_config
    from pneulaunch.presets import list_presets, preset_data

    if as_json:
        rows = []
        for name, description in list_presets().items():
            config = parse_config(preset_data(name))
            rows.append(
                {
                    "name": name,
                    "description": description,
                    "medium": config.environment.medium,
                    "gas": config.cylinder.gas,
                    "gas_model": config.cylinder.gas_model,
                }
            )
        typer.echo(json.dumps({"presets": rows}))
        return
    for name, description in list_presets().items():
        typer.echo(f"{name:20s} {description}")


def init(
    file: Annotated[Path, typer.Argument(help="where to write the template config")],
    force: Annotated[bool, typer.Option("--force", help="overwrite an existing file")] = False,
) -> None:
    """Write a commented template config (the minirobot design) to FILE."""
    from pneulaunch.presets import template_text

    if file.exists() and not force:
        fail(f"{file} exists (use --force to overwrite)")
    try:
        file.write_text(template_text(), encoding="utf-8")
    except OSError as error:
        fail(f"cannot write {file}: {error.strerror}")
    typer.echo(f"wrote {file}; run it with: pneulaunch simulate {file}")
