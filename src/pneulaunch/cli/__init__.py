"""The ``pneulaunch`` command line: a thin face of the Python API, one module per command group.

- :mod:`.launch`: ``simulate``, ``compare``, ``presets``, ``init``;
- :mod:`.optimize`: ``optimize``, ``pareto``;
- :mod:`.cfd`: ``cfd setup``, ``cfd run``, ``cfd post``;
- :mod:`.experiment`: ``track``, ``calibrate``;
- :mod:`.studies`: ``sweep``, ``sensitivity``, ``uncertainty``, ``salvo``;
- :mod:`.report`: ``report``;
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

from pneulaunch.cli import cfd, experiment, explore, launch, optimize, report, studies
from pneulaunch.cli.common import INTERRUPTED, INVALID_INPUT, SOLVER_FAILED, interrupted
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
    from pneulaunch import notices
    from pneulaunch.cli.common import compile_notice

    if compile_notice not in notices.COMPILE_NOTICE:
        notices.COMPILE_NOTICE.append(compile_notice)


app.command()(launch.simulate)
app.command("compare")(launch.compare)
app.command()(optimize.optimize)
app.command()(optimize.pareto)
app.command()(studies.sweep)
app.command()(studies.sensitivity)
app.command()(studies.uncertainty)
app.command()(studies.salvo)
app.command()(report.report)
app.command()(explore.explore)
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
    except SystemExit as done:  # typer turns Ctrl-C into a silent exit 130: say what it left
        cause = getattr(done.__context__, "__cause__", None)
        if done.code == INTERRUPTED and isinstance(cause, KeyboardInterrupt):
            command = next((arg for arg in sys.argv[1:] if not arg.startswith("-")), None)
            typer.echo(interrupted(command), err=True)
        raise


__all__ = ["INVALID_INPUT", "SOLVER_FAILED", "app", "main"]
