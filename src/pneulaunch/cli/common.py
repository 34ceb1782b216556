"""What the command modules share: loading configs, errors and exit codes, output, progress."""

from __future__ import annotations

import contextlib
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any, NoReturn

import typer

from pneulaunch.errors import ConfigError

INVALID_INPUT = 2
SOLVER_FAILED = 1  # the integrator gave up: the run did not complete
INTERRUPTED = 130  # Ctrl-C, as a shell reports SIGINT


def fail(message: str) -> NoReturn:
    """Report invalid input in one line on stderr and exit with :data:`INVALID_INPUT`."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(INVALID_INPUT)


def length(option: str, text: str) -> float:
    """A length option ("10 cm", "0.1 m", or a bare number in m) in metres, >= 0."""
    return _quantity(option, text, "m", "a distance >= 0 m")


def duration(option: str, text: str) -> float:
    """A time option ("0.4 ms", "4e-4 s", or a bare number in s) in seconds, >= 0."""
    return _quantity(option, text, "s", "a time >= 0 s")


def _quantity(option: str, text: str, unit: str, allowed: str) -> float:
    from pneulaunch.units import UnitError, to_si

    try:
        value = to_si(text, unit)
    except UnitError as error:
        fail(f"{option}: {error}")
    if value < 0:
        fail(f"{option}: must be {allowed}, got {text!r}")
    return value


def load(config: Path | None, preset: str | None, overrides: list[str] | None) -> Any:
    """The validated config of a command's CONFIG, --preset and --set, or a one-line error."""
    from pneulaunch.config import load_config

    try:
        return load_config(config, preset=preset, overrides=overrides or [])
    except ConfigError as error:
        fail(str(error))


def need_variables(config: Any, option: str) -> None:
    """A one-line error where ``option`` searches the design variables but the config gives no
    ``[optimize.variables]``: the default (the paper's Table 1) is the minirobot's box, which
    says nothing of another launcher."""
    if "variables" not in config.optimize.model_fields_set:
        fail(
            f"{option}: {config.name!r} has no [optimize.variables]: give the design variables and their "
            'bounds in its config, e.g. [optimize.variables] "cylinder.pressure" = ["1.5 MPa", "3 MPa"]'
        )


def fit_bounds(items: list[str] | None) -> dict[str, Any]:
    """``--fit KEY=[LO, HI]`` options as key -> bounds (as typed; units allowed)."""
    from pneulaunch.overrides import parse_override

    bounds: dict[str, Any] = {}
    for item in items or []:
        path, value = parse_override(item)
        bounds[".".join(path)] = value
    return bounds


UNITS = {"system": "si"}  # how this command shows quantities (--units); files and JSON stay SI


def use_units(system: str) -> str:
    """Show quantities in ``system`` (``si`` or ``imperial``) for the rest of this command."""
    from pneulaunch.units import UNIT_SYSTEMS

    if system not in UNIT_SYSTEMS:
        fail(f"--units: must be one of {', '.join(UNIT_SYSTEMS)}, got {system!r}")
    UNITS["system"] = system
    return system


def format_value(value: Any, unit: str) -> tuple[str, str]:
    """A summary value in SI ``unit`` as (number, unit) for display in the chosen system
    (pressures in MPa or psi)."""
    from pneulaunch.units import shown_unit

    if value is None:
        return "-", ""
    if isinstance(value, bool):
        return ("yes" if value else "no"), ""
    if unit == "-":
        return (f"{value:.2e}" if abs(value) < 1e-3 else f"{value:.4g}"), "-"
    shown, factor, offset = shown_unit(unit, UNITS["system"])
    number = value * factor + offset
    return (f"{number:.4f}" if shown.startswith("MPa") else f"{number:.4g}"), shown


def format_cell(value: Any, unit: str) -> tuple[str, str]:
    """:func:`format_value` for a table's cell: an acceleration also in g (standard gravity,
    9.80665 m/s^2), which is how a payload's load is specified."""
    number, shown = format_value(value, unit)
    if unit == "m/s^2" and isinstance(value, int | float) and not isinstance(value, bool):
        from pneulaunch.physics.environment import in_g

        number = f"{number} ({in_g(value)})"
    return number, shown


def localized(message: str) -> str:
    """A message with its SI quantities in this command's unit system (``--units``)."""
    from pneulaunch.units import shown_text

    return shown_text(message, UNITS["system"])


def display(key: str) -> tuple[str, float]:
    """(display unit, factor from SI) of a numeric config key in the chosen system (bounds and
    design values, which have no offset units)."""
    from pneulaunch.keys import unit_of
    from pneulaunch.units import shown_unit

    unit, factor, _ = shown_unit(unit_of(key), UNITS["system"])
    return unit, factor


@contextlib.contextmanager
def holding(out: Path | None) -> Iterator[None]:
    """Hold the --out folder for the whole command (:func:`pneulaunch.output.writing`): a folder
    that cannot be written, or that another run is writing, is refused before any work."""
    if out is None:
        yield
        return
    from pneulaunch.output import OutputBusyError, writing

    try:
        lock = writing(out)
        lock.__enter__()
    except OutputBusyError as error:
        fail(f"--out {error}")
    except OSError as error:
        fail(f"--out {out}: cannot write ({error.strerror or error})")
    try:
        yield
    finally:
        lock.__exit__(None, None, None)


def save(result: Any, out: Path) -> dict[str, Path]:
    """``result.save(out)``, or a one-line error where the folder cannot be written."""
    from pneulaunch.output import OutputBusyError

    try:
        return result.save(out, units=UNITS["system"])
    except OutputBusyError as error:
        fail(f"--out {error}")
    except OSError as error:
        fail(f"--out {out}: cannot write ({error.strerror or error})")


def emit(result: Any, out: Path | None, as_json: bool, show: Any) -> None:
    """Save a result to --out (if given), then print it as one JSON object or with ``show``."""
    from pneulaunch.summary import json_safe

    if out is not None:
        paths = save(result, out)
        if not as_json:
            typer.echo(f"wrote {', '.join(str(p) for p in paths.values())}")
    if as_json:
        typer.echo(json.dumps(json_safe(result.to_dict()), allow_nan=False))
    else:
        show(result)


_SHOWN: dict[str, Any] = {}  # the progress bar on screen, if any (a compile notice goes into it)


def progress_bar() -> Any:
    """A rich progress bar on stderr (stdout stays clean for --json)."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    class Bar(Progress):
        def __enter__(self) -> Bar:
            _SHOWN["bar"] = self
            return super().__enter__()  # type: ignore[return-value]

        def __exit__(self, *exc: Any) -> None:
            _SHOWN.pop("bar", None)
            super().__exit__(*exc)

    return Bar(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("{task.fields[status]}"),
        console=Console(stderr=True),
        transient=True,
    )


# The first compile of the default part set, measured (issue 22's benchmarks, empty cache):
# 29 s on a quiet 2-core machine, 33 s with one other job, 2 min 08 s on a loaded one.
COMPILE_TIME = "about 30 s, up to 2 min on a busy machine"


@contextlib.contextmanager
def compile_notice(part_set: Any) -> Iterator[None]:
    """Said once, on stderr, while a part set's kernel compiles (the first run of a kind of
    launch): what is happening, how long it takes, that it is kept; a spinner meanwhile (the
    progress bar's pulsing task, or a status line without a bar)."""
    import time

    from rich.console import Console

    from pneulaunch.solvers.compiled import cache_folder

    message = (
        f"compiling the launch kernel for the parts '{part_set.key}' (first use: {COMPILE_TIME}; "
        f"kept in {cache_folder()} for later runs)"
    )
    start = time.perf_counter()
    bar = _SHOWN.get("bar")
    console = bar.console if bar is not None else Console(stderr=True)
    console.print(message, markup=False, highlight=False)
    if bar is not None:
        task = bar.add_task("compiling", total=None, status="")
        try:
            yield
        finally:
            bar.remove_task(task)
    else:
        with console.status("compiling the launch kernel"):
            yield
    console.print(f"compiled in {time.perf_counter() - start:.0f} s", markup=False, highlight=False)


# What Ctrl-C leaves behind, per command (optimize says it itself: its checkpoint).
INTERRUPT_NOTES = {
    "cfd": "the case keeps what the solver wrote; 'pneulaunch cfd run CASE' resumes from its last write",
}
DEFAULT_INTERRUPT_NOTE = "nothing was saved (--out files are written when a run completes)"


def interrupted(command: str | None) -> str:
    """The one line shown when Ctrl-C stops ``command``."""
    note = INTERRUPT_NOTES.get(command or "", DEFAULT_INTERRUPT_NOTE)
    return f"interrupted (Ctrl-C){f' during {command}' if command else ''}: {note}"
