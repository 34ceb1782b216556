"""The options every command shares, declared once as ``Annotated`` aliases."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

ConfigArg = Annotated[Path | None, typer.Argument(help="TOML config file (default: the minirobot preset)")]
PresetOpt = Annotated[str | None, typer.Option("--preset", "-p", help="name of a shipped preset")]
SetOpt = Annotated[
    list[str] | None,
    typer.Option("--set", "-s", help="override one key, e.g. valve.area='1e-4 m^2' (repeatable)"),
]
JsonOpt = Annotated[bool, typer.Option("--json", help="print one JSON object instead of a table")]


def out_option(what: str) -> object:
    """The ``--out DIR`` option, saying ``what`` is written there."""
    return typer.Option("--out", "-o", help=f"write {what} here")


OutOpt = Annotated[Path | None, out_option("CSV, JSON, TOML and plots")]
UnitsOpt = Annotated[
    str, typer.Option("--units", help="si | imperial: the units of tables and plots (files and JSON stay SI)")
]
