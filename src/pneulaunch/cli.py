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
        table.add_row(label, *_format_value(s[key], unit))
    console.print(table)
    events = ", ".join(f"{e.description} at {e.time:.4f} s" for e in result.events)
    console.print(f"events: {events}")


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
        _print_summary(result)
    if result.outcome == "failed":
        raise typer.Exit(SOLVER_FAILED)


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
