"""CFD ensembles on a Slurm cluster: one job array, a task per case, every OpenFOAM step a job
step of the task's allocation.

:func:`submit` writes ``ROOT/sweep.sbatch`` (a job array over the cases of
:func:`pneulaunch.studies.ensemble.write_ensemble`: task i runs ``ROOT/case_<i>``, each with
``--ntasks=P``), submits it with ``sbatch --parsable`` and records the job in ``ROOT/slurm.json``;
then it returns, and the jobs run on without the process that submitted them. Each task runs
``pneulaunch cfd run CASE --np P --launcher srun`` on its allocation (the launcher of
:mod:`pneulaunch.cfd.parallel`: ``srun --nodes=1 --ntasks=1`` for each utility,
``srun --ntasks=P SOLVER -parallel`` for the solver), its output in
``CASE/slurm-<job>_<task>.out``, and records how it ended in ``CASE/log.pneulaunch-sweep``
(:data:`STATE`: ``running``, then ``done`` or ``failed exit CODE``; exit 143 if Slurm ended it,
at its time limit or by ``scancel``).

:func:`statuses` reads each case back as ``done``, ``failed: ...``, ``running``, ``pending`` or
``not run``: from the case folders, and from ``squeue`` and ``sacct`` where they exist (a task
killed before it could record its end, a task cancelled while pending).
"""

from __future__ import annotations

import json
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from pneulaunch.errors import ConfigError

SCRIPT = "sweep.sbatch"
RECORD = "slurm.json"
STATE = "log.pneulaunch-sweep"  # in each case folder: how its run ended (written by the task)
TIME_LIMIT = re.compile(r"^(\d+-)?\d+(:\d{1,2}){0,2}$|^\d+-\d+$")  # Slurm's --time forms
NAME = re.compile(r"^[A-Za-z0-9_.+-]+$")  # a partition or account name: no spaces, no quotes
LIVE = {"PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "SUSPENDED", "REQUEUED", "RESIZING"}


@dataclass(frozen=True)
class SlurmOptions:
    """What each array task asks Slurm for, and what it runs."""

    processes: int = 1  # MPI ranks of each case: the task's --ntasks
    partition: str | None = None
    time: str | None = None  # the time limit of each task, HH:MM:SS (Slurm's forms)
    account: str | None = None
    at_once: int | None = None  # tasks running at once (the array's %throttle)
    until: float | None = None  # stop every case at this simulated time [s]
    extra: tuple[str, ...] = ()  # more sbatch options, one #SBATCH line each

    def check(self) -> None:
        """A ConfigError naming the option of the first bad value, or sbatch missing."""
        if self.time is not None and not TIME_LIMIT.match(self.time):
            raise ConfigError(f"--time {self.time!r}: a Slurm time limit, e.g. 24:00:00 or 2-00:00:00")
        for option, value in (("--partition", self.partition), ("--account", self.account)):
            if value is not None and not NAME.match(value):
                raise ConfigError(f"{option} {value!r}: a Slurm name, letters, digits and _.+- only")
        for value in self.extra:
            if not value.startswith("--") or "\n" in value:
                raise ConfigError(f"--sbatch {value!r}: an sbatch option, e.g. --qos=long")
        if shutil.which("sbatch") is None:
            raise ConfigError(
                "--slurm: no sbatch on PATH; submit from a Slurm login node, or run here without --slurm"
            )


def run_arguments(processes: int, until: float | None, launcher: str | None = None) -> list[str]:
    """The arguments of ``pneulaunch cfd run CASE`` after the case."""
    arguments = ["--np", str(processes)]
    arguments += ["--until", repr(until)] if until is not None else []
    return arguments + (["--launcher", launcher] if launcher else [])


def script(root: Path, cases: list[str], options: SlurmOptions) -> str:
    """The sbatch script of the job array over ``cases`` (folders of ``root``, absolute)."""
    root = root.resolve()
    for i, name in enumerate(cases):  # the output pattern case_%3a finds task i's folder
        if name != f"case_{i:03d}":
            raise ConfigError(f"--slurm: {root} holds {name} as case {i}; write it with `cfd sweep`")
    if re.search(r"[\s%\"'\\]", str(root)):
        raise ConfigError(f"--cases {root}: a folder without spaces, quotes or % for Slurm's #SBATCH lines")
    throttle = f"%{options.at_once}" if options.at_once else ""
    directives = [
        f"--job-name=pneulaunch-{root.name}",
        f"--array=0-{len(cases) - 1}{throttle}",
        f"--ntasks={options.processes}",
        "--cpus-per-task=1",
        f"--output={root}/case_%3a/slurm-%A_%a.out",
    ]
    directives += [f"--partition={options.partition}"] if options.partition else []
    directives += [f"--time={options.time}"] if options.time else []
    directives += [f"--account={options.account}"] if options.account else []
    directives += list(options.extra)
    program = shlex.join([sys.executable, "-m", "pneulaunch", "cfd", "run"])
    arguments = shlex.join(run_arguments(options.processes, options.until, "srun"))
    names = " ".join(shlex.quote(name) for name in cases)
    return (
        "#!/bin/bash\n"
        + "".join(f"#SBATCH {d}\n" for d in directives)
        + f"# Written by pneulaunch cfd sweep --slurm: task i runs {root}/case_<i> with every\n"
        "# OpenFOAM step a job step (srun) of the task's allocation. Submit it again with\n"
        f"# `sbatch --parsable {SCRIPT}`; `pneulaunch cfd sweep --cases {root} --collect` reads it back.\n"
        "set -u\n"
        f"cases=({names})\n"
        f'case_dir={shlex.quote(str(root))}/"${{cases[$SLURM_ARRAY_TASK_ID]}}"\n'
        f'state="$case_dir"/{STATE}\n'
        'export WM_PROJECT_DIR="${WM_PROJECT_DIR:-/usr/share/openfoam}"\n'
        'echo "running ${SLURM_ARRAY_JOB_ID:-?}_${SLURM_ARRAY_TASK_ID} $(hostname)" > "$state"\n'
        "child=\n"
        "# Slurm's SIGTERM (time limit, scancel): record it, let the run stop its solver\n"
        'trap \'echo "failed exit 143, ended by Slurm (time limit or scancel)" > "$state"; '
        '[ -n "$child" ] && kill -TERM "$child" 2>/dev/null; wait; exit 143\' TERM\n'
        f'{program} "$case_dir" {arguments} &\n'
        "child=$!\n"
        'wait "$child"\n'
        "code=$?\n"
        'if [ "$code" -eq 0 ]; then echo done > "$state"; else echo "failed exit $code" > "$state"; fi\n'
        'exit "$code"\n'
    )


def submit(root: str | Path, cases: list[str], options: SlurmOptions) -> dict[str, Any]:
    """Write the script, submit it with ``sbatch --parsable`` and record the job in
    ``root/slurm.json`` (returned); a ConfigError names the option if sbatch is missing or
    refuses the job."""
    options.check()
    root = Path(root)
    from pneulaunch.output import write_json, write_text

    path = write_text(root / SCRIPT, script(root, cases, options))
    path.chmod(0o755)
    command = ["sbatch", "--parsable", SCRIPT]
    done = subprocess.run(command, cwd=root, capture_output=True, text=True)
    answer, _, cluster = done.stdout.strip().partition(";")  # JOBID or JOBID;CLUSTER
    if done.returncode != 0 or not answer.isdigit():
        why = (done.stderr.strip() or done.stdout.strip() or f"exit {done.returncode}").splitlines()[-1]
        raise ConfigError(f"--slurm: sbatch refused {path}: {why}")
    record = {
        "job_id": answer,
        "cluster": cluster or None,
        "script": SCRIPT,
        "submitted": datetime.now(UTC).isoformat(timespec="seconds"),
        "command": command,
        "processes": options.processes,
        "cases": cases,
    }
    write_json(root / RECORD, record)
    return record


def read_record(root: str | Path) -> dict[str, Any] | None:
    """The job recorded by :func:`submit` in ``root``, None if none was submitted."""
    path = Path(root) / RECORD
    if not path.exists():
        return None
    try:
        return json.loads(path.read_text())
    except ValueError as error:
        raise ConfigError(f"--collect: {path} is not a job record ({error})") from None


def _indices(text: str) -> list[int]:
    """The task indices of sacct's or squeue's ``[0-3,7]%2``, or of a single ``5``."""
    text = text.strip("[]").split("%")[0]
    found: list[int] = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        if lo.isdigit() and (not hi or hi.isdigit()):
            found += range(int(lo), int(hi or lo) + 1)
    return found


def _query(command: list[str], separator: str | None) -> dict[int, str]:
    """Slurm states by task index from ``squeue`` or ``sacct`` lines of ``JOB_INDEX STATE``."""
    if shutil.which(command[0]) is None:
        return {}
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return {}
    if done.returncode != 0:
        return {}
    states: dict[int, str] = {}
    for line in done.stdout.splitlines():
        fields = line.strip().split(separator)
        if len(fields) >= 2 and "_" in fields[0] and "." not in fields[0]:
            state = fields[1].split()[0] if fields[1].split() else ""
            for index in _indices(fields[0].split("_", 1)[1]):
                states[index] = state
    return states


def scheduler_states(job_id: str, cluster: str | None = None) -> dict[int, str]:
    """What Slurm says of each task of the array: ``squeue`` (live) over ``sacct`` (ended);
    empty where neither is on PATH (or answers)."""
    where = [f"--clusters={cluster}"] if cluster else []
    sacct = ["sacct", "--noheader", "--parsable2", "--allocations", "--format=JobID,State"]
    ended = _query([*sacct, *where, "--jobs", job_id], "|")
    live = _query(["squeue", "--noheader", "--array", "--format=%i %T", *where, "--jobs", job_id], None)
    return ended | live


def _last_line(paths: list[Path]) -> str:
    """The last line of the first of ``paths`` that exists, "" if none."""
    for path in paths:
        if path.exists():
            lines = path.read_text(errors="replace").strip().splitlines()
            return lines[-1].strip() if lines else ""
    return ""


def _case_status(case: Path, recorded: str | None, submitted: bool) -> str:
    """One case: its state file over the scheduler's word (``recorded``)."""
    state = case / STATE
    words = state.read_text(errors="replace").split() if state.exists() else []
    if words[:1] == ["done"]:
        return "done"
    if words[:1] == ["failed"]:
        outputs = sorted(case.glob("slurm-*.out"), key=lambda p: p.stat().st_mtime)
        tail = _last_line([*outputs[-1:], case / "log.ensemble"])
        return "failed: " + " ".join(words[1:]) + (f" | {tail}" if tail else "")
    if recorded is not None and recorded not in LIVE:  # killed before it could record its end
        return f"failed: {recorded} in Slurm, " + ("never started" if not words else "no exit recorded")
    if words[:1] == ["running"] or recorded in {"RUNNING", "COMPLETING", "CONFIGURING"}:
        return "running"
    return "pending" if submitted else "not run"


def statuses(root: str | Path, cases: list[str]) -> dict[str, str]:
    """Each case's status (module docstring), from its folder and, for a submitted ensemble, from
    ``squeue`` and ``sacct`` where they answer."""
    record = read_record(root)
    states = scheduler_states(str(record["job_id"]), record.get("cluster")) if record else {}
    return {
        name: _case_status(Path(root) / name, states.get(i), record is not None)
        for i, name in enumerate(cases)
    }


__all__ = ["RECORD", "SCRIPT", "STATE", "SlurmOptions", "read_record", "script", "statuses", "submit"]
