"""The ``pneulaunch`` command line: a thin face of the Python API, one module per command group.

- :mod:`.launch`: ``simulate``, ``compare``, ``presets``, ``init``;
- :mod:`.optimize`: ``optimize``, ``pareto``;
- :mod:`.cfd`: ``cfd setup``, ``cfd run``, ``cfd post``;
- :mod:`.experiment`: ``track``, ``calibrate``;
- :mod:`.studies`: ``sweep``, ``sensitivity``, ``uncertainty``, ``salvo``, ``report``;
- :mod:`.options` and :mod:`.common`: the shared option aliases, loading, errors and output.

Exit codes: 0 for a completed simulation whatever its outcome (exited or stalled), 2 for invalid
input, 1 if the integrator failed (outcome ``failed``: a numerical failure, reported with its
reason in the summary). A new command group (experiment, studies) is a module here with its
functions registered below; its work belongs in the library.

The command modules import typer, the shared options and light helpers only; everything that
brings numpy or scipy (the library, the summary's ``json_safe``) is imported inside the command
that uses it, so that ``pneulaunch --help`` and ``pneulaunch <command> --help`` stay fast
(``tests/test_cli_imports.py``).
"""

from __future__ import annotations

import sys

import typer

from pneulaunch.cli import cfd, experiment, launch, optimize, studies
from pneulaunch.cli.common import INVALID_INPUT, SOLVER_FAILED
from pneulaunch.errors import ConfigError, MissingExtraError

app = typer.Typer(
    name="pneulaunch",
    help="Interior ballistics of pneumatic launchers: simulate a launch from a config file.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        from importlib.metadata import version

        typer.echo(f"pneulaunch {version('pneulaunch')}")
        raise typer.Exit()


@app.callback()
def _main(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="print the version and exit"
    ),
) -> None:
    """Interior ballistics of pneumatic launchers: simulate, optimize and CFD from a config file."""


app.command()(launch.simulate)
app.command("compare")(launch.compare)
app.command()(optimize.optimize)
app.command()(optimize.pareto)
app.command()(studies.sweep)
app.command()(studies.sensitivity)
app.command()(studies.uncertainty)
app.command()(studies.salvo)
app.command()(studies.report)
app.add_typer(cfd.app, name="cfd")
app.command()(experiment.track)
app.command()(experiment.calibrate)
app.command()(launch.presets)
app.command()(launch.init)


def main() -> None:
    """Console entry point."""
    try:
        app()
    except (ConfigError, MissingExtraError) as error:  # raised outside the loaders (a preset
        typer.echo(f"error: {error}", err=True)  # file) or by a feature of an extra not installed
        sys.exit(INVALID_INPUT)


__all__ = ["INVALID_INPUT", "SOLVER_FAILED", "app", "main"]
