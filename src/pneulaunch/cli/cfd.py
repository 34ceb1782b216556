"""The ``cfd`` command group: ``setup``, ``run`` and ``post`` of an OpenFOAM launch case."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

from pneulaunch.cli.cfd_tables import print_post
from pneulaunch.cli.common import duration, fail, length, load, progress_bar, save, use_units
from pneulaunch.cli.options import ConfigArg, JsonOpt, PresetOpt, SetOpt, UnitsOpt, out_option
from pneulaunch.output import OutputBusyError

app = typer.Typer(
    help="CFD of the launch with OpenFOAM (2D axisymmetric gas-water VOF).", no_args_is_help=True
)


@app.command("setup")
def setup(
    config: ConfigArg = None,
    case: Annotated[Path, typer.Option("--case", help="folder to write the OpenFOAM case into")] = Path(
        "case"
    ),
    preset: PresetOpt = None,
    set_: SetOpt = None,
    resolution: Annotated[str, typer.Option(help="coarse | medium | fine")] = "coarse",
    turbulence: Annotated[str, typer.Option(help="laminar | realizableKE (the paper's)")] = "laminar",
    motion: Annotated[
        str, typer.Option(help="coupled (6-DOF, the CFD's own motion) | prescribed (lumped displacement)")
    ] = "coupled",
    past: Annotated[
        str, typer.Option(help="stop when the robot's tail is this far past the muzzle (0: at the exit)")
    ] = ("0 cm"),
    far_lengths: Annotated[
        float, typer.Option(help="length of the water domain beyond the muzzle, in tube lengths")
    ] = 3.0,
    far_radii: Annotated[float, typer.Option(help="radius of the water domain, in robot diameters")] = 10.0,
    max_co: Annotated[
        float,
        typer.Option("--max-co", help="the time step's Courant limit (0.5 or less for a reference)"),
    ] = 0.9,
    max_dt: Annotated[
        str, typer.Option("--max-dt", help="the largest time step once the robot moves, e.g. '0.4 ms'")
    ] = "0.2 ms",
    max_density_change: Annotated[
        float,
        typer.Option(
            "--max-density-change",
            help="cap each stage's step so the chamber's density changes by at most this share in a step",
        ),
    ] = 2e-3,
    start: Annotated[
        str | None,
        typer.Option(
            help="rest (from t = 0, the robot held while the chamber fills; the default) | breakaway "
            "(a sealed robot freed at the lumped breakaway, the chamber in its lumped state)"
        ),
    ] = None,
    fixed_dt: Annotated[
        str | None,
        typer.Option("--fixed-dt", help="a fixed time step for every stage, e.g. '0.1 ms' (a time study)"),
    ] = None,
    allow_unchoked: Annotated[
        bool,
        typer.Option(
            "--allow-unchoked",
            help="write a design whose lumped valve unchokes (marked; its inflow then lags)",
        ),
    ] = False,
    turbulence_intensity: Annotated[
        float, typer.Option(help="realizableKE: turbulence intensity of the flow's speed (initial k, inlet)")
    ] = 0.05,
    turbulence_length: Annotated[
        str | None,
        typer.Option(help="realizableKE: turbulence length scale, e.g. '7 mm' (default 0.07 bore)"),
    ] = None,
    gap_cells: Annotated[
        int, typer.Option("--gap-cells", help="radial cells across the gap (a gap-resolution study)", min=1)
    ] = 1,
    inlet: Annotated[
        str,
        typer.Option(
            help="bore (the valve flow over the whole bore) | orifice (a jet through the valve's "
            "effective area at the axis)"
        ),
    ] = "bore",
    muzzle: Annotated[
        str, typer.Option(help="wall (the muzzle in a flat wall) | tube-end (the tube ends in open water)")
    ] = "wall",
    tube_wall: Annotated[
        str | None,
        typer.Option("--tube-wall", help="tube-end: the wall thickness, e.g. '5 mm' (default 0.1 bore)"),
    ] = None,
    force: Annotated[
        bool, typer.Option("--force", help="empty a case folder that holds an earlier run")
    ] = False,
) -> None:
    """Write a complete OpenFOAM case for a design (run it with `pneulaunch cfd run` or ./Allrun)."""
    # long: one Typer option for each knob of write_case; the body passes them on.
    from pneulaunch.cfd.case import write_case
    from pneulaunch.cfd.geometry import CaseShape

    launch = load(config, preset, set_)
    try:
        wall = None if tube_wall is None else length("--tube-wall", tube_wall)
        shape = CaseShape(gap_cells=gap_cells, inlet=inlet, muzzle=muzzle, tube_wall=wall)
        info = write_case(
            launch,
            case,
            resolution=resolution,
            turbulence=turbulence,
            motion=motion,
            past=length("--past", past),
            far_lengths=far_lengths,
            far_radii=far_radii,
            force=force,
            turbulence_intensity=turbulence_intensity,
            max_courant=max_co,
            max_delta_t=duration("--max-dt", max_dt),
            max_density_change=max_density_change,
            start=start,
            allow_unchoked=allow_unchoked,
            fixed_delta_t=None if fixed_dt is None else duration("--fixed-dt", fixed_dt),
            turbulence_length=None
            if turbulence_length is None
            else length("--turbulence-length", turbulence_length),
            shape=shape,
        )
    except (ValueError, OutputBusyError) as error:
        fail(str(error))
    except OSError as error:
        fail(f"--case {case}: cannot write ({error.strerror or error})")
    valve = "choked throughout" if info.choked_until is None else f"unchokes at {info.choked_until:.4f} s"
    typer.echo(
        f"wrote {case} ({resolution}, {turbulence}, {motion} motion, end {info.end_time:.4g} s; "
        f"lumped valve {valve})"
    )
    if inlet == "orifice":
        typer.echo(
            "warning: --inlet orifice is experimental: the pressure equation sets its face flux, and on the "
            "minirobot it let in about 9 % more gas than the valve over its first 0.6 ms; read the case's "
            "gas_mass_balance_error (docs/cfd.md, 'Shared assumptions')",
            err=True,
        )


@app.command("run")
def run(
    case: Annotated[Path, typer.Argument(help="case folder written by `cfd setup`")],
    np_: Annotated[int, typer.Option("--np", help="MPI processes (1: serial)", min=1)] = 1,
    until: Annotated[float | None, typer.Option(help="stop at this simulated time, in seconds")] = None,
    past: Annotated[
        str | None,
        typer.Option(
            help="stop when the robot's tail is this far past the muzzle, e.g. '10 cm' (default: as set up)"
        ),
    ] = None,
    launcher: Annotated[
        str | None,
        typer.Option(
            help="local (utilities as they are, the solver under mpirun) | srun (each a job step "
            "of the Slurm allocation); default $PNEULAUNCH_LAUNCHER, else local"
        ),
    ] = None,
) -> None:
    """Mesh (first time) and run the case, resuming from its last written time."""
    from pneulaunch.cfd.parallel import launcher_name
    from pneulaunch.cfd.run import CFDError, end_time
    from pneulaunch.cfd.run import run as run_case

    try:
        launcher = launcher_name(launcher)
    except ValueError as error:
        fail(f"--launcher: {error}" if launcher else f"$PNEULAUNCH_LAUNCHER: {error}")
    past_m = length("--past", past) if past is not None else None
    try:
        total = until if until is not None else end_time(case)
    except ModuleNotFoundError as error:
        fail(str(error))
    except (OSError, KeyError, ValueError):
        fail(f"{case}: not a case folder (no system/controlDict); write one with `pneulaunch cfd setup`")
    with progress_bar() as bar:
        task = bar.add_task("simulated time [s]", total=total, status="")
        try:
            log = run_case(
                case,
                processes=np_,
                until=until,
                past=past_m,
                progress=lambda t, end: bar.update(task, completed=t, total=end, status=f"t = {t:.5f} s"),
                launcher=launcher,
            )
        except CFDError as error:
            typer.echo(f"error: {error}", err=True)
            raise typer.Exit(1) from None
        except ModuleNotFoundError as error:
            fail(str(error))
    typer.echo(f"done; log in {log}")


@app.command("post")
def post(
    case: Annotated[Path, typer.Argument(help="case folder")],
    as_json: JsonOpt = False,
    images: Annotated[
        str | None, typer.Option(help="comma-separated written times to draw the phase field of, e.g. 0,0.1")
    ] = None,
    out: Annotated[
        Path | None, out_option("the run as a result (CSV, JSON, TOML, plot) like simulate --out")
    ] = None,
    units: UnitsOpt = "si",
) -> None:
    """The robot's motion and the chamber pressure of a run, exit time and velocity."""
    use_units(units)
    from pneulaunch.cfd.post import case_result, read_launch
    from pneulaunch.cfd.report import post_summary
    from pneulaunch.summary import json_safe

    try:
        launch = read_launch(case)
    except ModuleNotFoundError as error:
        fail(str(error))
    except (OSError, KeyError, ValueError) as error:
        fail(f"{case}: cannot read the case ({error})")
    if images:
        from pneulaunch.cfd.images import write_phase_image

        try:
            path = write_phase_image(case, [t.strip() for t in images.split(",") if t.strip()])
        except ValueError as error:
            fail(f"--images: {error}")
        except ModuleNotFoundError as error:
            fail(str(error))
        if not as_json:
            typer.echo(f"wrote {path}")
    if out is not None:
        paths = save(case_result(case, launch), out)
        if not as_json:
            typer.echo(f"wrote {', '.join(str(p) for p in paths.values())}")
    summary = post_summary(case, launch)
    if as_json:
        typer.echo(json.dumps(json_safe(summary), allow_nan=False))
        return
    print_post(case, summary)


@app.command("sweep")
def sweep(
    config: ConfigArg = None,
    cases: Annotated[
        Path, typer.Option("--cases", help="folder to write the cases into (case_000, ...)")
    ] = Path("ensemble"),
    preset: PresetOpt = None,
    set_: SetOpt = None,
    vary: Annotated[
        list[str] | None, typer.Option("--vary", help="KEY=LO:HI:N, units allowed (repeatable)")
    ] = None,
    resolution: Annotated[str, typer.Option(help="coarse | medium | fine")] = "coarse",
    motion: Annotated[str, typer.Option(help="coupled | prescribed")] = "coupled",
    np_: Annotated[int, typer.Option("--np", help="MPI processes of each case", min=1)] = 1,
    slurm: Annotated[
        bool, typer.Option("--slurm", help="submit the cases as a Slurm job array, return")
    ] = False,
    partition: Annotated[str | None, typer.Option(help="--slurm: the partition to run in")] = None,
    time: Annotated[
        str | None, typer.Option("--time", help="--slurm: each case's time limit, e.g. 24:00:00")
    ] = None,
    account: Annotated[str | None, typer.Option(help="--slurm: the account to charge")] = None,
    sbatch: Annotated[
        list[str] | None, typer.Option("--sbatch", help="--slurm: one more option, e.g. --sbatch=--qos=long")
    ] = None,
    max_cpus: Annotated[
        int | None,
        typer.Option(
            "--max-cpus", help="CPUs running cases may use at once (default: cores; Slurm: all)", min=1
        ),
    ] = None,
    until: Annotated[float | None, typer.Option(help="stop every case at this simulated time \\[s]")] = None,
    setup_only: Annotated[
        bool, typer.Option("--setup-only", help="write the cases, do not run them")
    ] = False,
    collect: Annotated[
        bool, typer.Option("--collect", help="read the cases of --cases back into cfd_sweep.csv")
    ] = False,
    allow_unchoked: Annotated[
        bool, typer.Option("--allow-unchoked", help="write designs whose lumped valve unchokes (marked)")
    ] = False,
    force: Annotated[bool, typer.Option("--force", help="empty case folders that hold earlier runs")] = False,
    as_json: JsonOpt = False,
) -> None:
    """A CFD ensemble: one case per grid design, run concurrently here by foamlib, or submitted
    as a Slurm job array (--slurm); --collect reads the cases back."""
    if collect:
        given = {"--vary": vary, "--slurm": slurm, "--setup-only": setup_only}
        if any(given.values()):
            extra = ", ".join(k for k, v in given.items() if v)
            fail(f"--collect reads the cases {cases} holds; leave out {extra}")
        _collect(cases, as_json)
        return
    if not vary:
        fail("--vary: give at least one KEY=LO:HI:N (or --collect to read an ensemble back)")
    cluster = {"--partition": partition, "--time": time, "--account": account, "--sbatch": sbatch}
    options = _slurm_options(slurm, cluster, np_, max_cpus, until)
    written = _write_sweep(
        config, preset, set_, vary, cases, options, force, resolution, motion, allow_unchoked
    )
    if not as_json:
        typer.echo(f"wrote {len(written)} cases in {cases}")
    if setup_only:
        return
    if options is not None:
        _submit(cases, written, options, as_json)
        return
    _run_here(cases, written, np_, max_cpus, until, as_json)


def _slurm_options(
    slurm: bool, cluster: dict[str, Any], processes: int, max_cpus: int | None, until: float | None
) -> Any:
    """The array tasks' options of ``cfd sweep --slurm`` (None without --slurm, where the
    options of ``cluster`` are refused)."""
    from pneulaunch.studies.slurm import SlurmOptions

    if not slurm:
        if any(cluster.values()):
            fail(f"{next(k for k, v in cluster.items() if v)}: only with --slurm")
        return None
    return SlurmOptions(
        processes=processes,
        partition=cluster["--partition"],
        time=cluster["--time"],
        account=cluster["--account"],
        at_once=max(1, max_cpus // processes) if max_cpus else None,
        until=until,
        extra=tuple(cluster["--sbatch"] or ()),
    )


def _write_sweep(
    config: Any,
    preset: Any,
    set_: Any,
    vary: list[str],
    cases: Path,
    slurm: Any,
    force: bool,
    resolution: str,
    motion: str,
    allow_unchoked: bool = False,
) -> list[Path]:
    """The cases of ``cfd sweep`` (after the Slurm options are checked, if ``slurm``): every
    design checked before any is written (``write_ensemble``)."""
    from pneulaunch.studies.ensemble import write_ensemble
    from pneulaunch.studies.spec import parse_range

    launch = load(config, preset, set_)
    try:
        if slurm is not None:
            slurm.check()
        ranges = [parse_range("--vary", text, launch, grid=True) for text in vary]
        return write_ensemble(
            launch,
            ranges,
            cases,
            force=force,
            resolution=resolution,
            motion=motion,
            allow_unchoked=allow_unchoked,
        )
    except (ValueError, OutputBusyError) as error:  # ConfigError is a ValueError
        fail(str(error))
    except OSError as error:
        fail(f"--cases {cases}: cannot write ({error.strerror or error})")


def _submit(cases: Path, written: list[Path], options: Any, as_json: bool) -> None:
    """``cfd sweep --slurm``: the job array submitted and recorded; the jobs run on alone."""
    from pneulaunch.studies.slurm import RECORD, SCRIPT, submit

    try:
        record = submit(cases, [case.name for case in written], options)
    except ValueError as error:
        fail(str(error))
    except OSError as error:
        fail(f"--slurm: cannot submit ({error.strerror or error})")
    if as_json:
        typer.echo(json.dumps(record))
        return
    typer.echo(
        f"submitted job {record['job_id']}: {len(written)} array tasks of {options.processes} CPUs "
        f"({cases / SCRIPT}, recorded in {cases / RECORD}); read them back with "
        f"`pneulaunch cfd sweep --cases {cases} --collect`"
    )


def _run_here(
    cases: Path, written: list[Path], processes: int, max_cpus: int | None, until: float | None, as_json: bool
) -> None:
    """``cfd sweep`` without --slurm: every case run here at once, then collected."""
    from pneulaunch.cfd.run import openfoam_available
    from pneulaunch.studies.ensemble import run_ensemble

    if not openfoam_available():
        fail("OpenFOAM not found: install it with `apt-get install openfoam` (Debian), or give --setup-only")
    with progress_bar() as bar:
        task = bar.add_task("CFD cases", total=len(written), status="")
        statuses = run_ensemble(
            written,
            processes=processes,
            max_cpus=max_cpus,
            until=until,
            done=lambda case, status: bar.update(task, advance=1, status=f"{case.name}: {status[:40]}"),
        )
    _write_table(cases, statuses, as_json)


def _collect(cases: Path, as_json: bool) -> None:
    """``cfd sweep --collect``: each case's status from its folder (and Slurm's squeue and sacct
    where they answer), the finished ones' figures."""
    from pneulaunch.studies.ensemble import read_index
    from pneulaunch.studies.slurm import statuses

    try:
        names = [entry["case"] for entry in read_index(cases)]
        found = statuses(cases, names)
    except (ValueError, KeyError, TypeError) as error:
        fail(f"--collect: {error}")
    _write_table(cases, found, as_json)


def _write_table(cases: Path, statuses: dict[str, str], as_json: bool) -> None:
    """``cfd_sweep.csv`` and ``.json`` of the cases and their statuses; exit 1 if one failed."""
    from pneulaunch.errors import ConfigError
    from pneulaunch.output import write_csv, write_json
    from pneulaunch.studies.ensemble import collect
    from pneulaunch.summary import json_safe

    try:
        table = collect(cases, statuses)
    except ConfigError as error:
        fail(str(error))
    records = table.to_dict(orient="records")
    write_csv(cases / "cfd_sweep.csv", table)
    write_json(cases / "cfd_sweep.json", json_safe({"cases": records}))
    counts = {word: 0 for word in ("done", "running", "pending", "not run", "failed")}
    for status in statuses.values():
        word = status.split(":")[0].strip()
        counts[word if word in counts else "failed"] += 1
    if as_json:
        typer.echo(json.dumps(json_safe({"cases": records, **counts})))
    else:
        typer.echo(table.to_string(index=False))
        shown = ", ".join(f"{n} {word}" for word, n in counts.items() if n)
        typer.echo(f"wrote {cases / 'cfd_sweep.csv'}; {len(statuses)} cases: {shown}")
    if counts["failed"]:
        raise typer.Exit(1)
