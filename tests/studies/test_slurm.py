"""CFD ensembles on Slurm, with stand-in sbatch, srun, squeue and sacct on PATH: the job array
script, its submission and record, a task that runs every OpenFOAM step through srun, and the
cases read back by --collect."""

import json
import os
import shutil
import stat
import subprocess

import pytest
from typer.testing import CliRunner

from pneulaunch.cfd.run import openfoam_available
from pneulaunch.cli import app
from pneulaunch.studies import slurm

runner = CliRunner()
JOB = "4242"
# every OpenFOAM program the run driver may start
OPENFOAM = (
    "blockMesh",
    "topoSet",
    "createBaffles",
    "setFields",
    "decomposePar",
    "reconstructPar",
    "foamDictionary",
    "compressibleInterDyMFoam",
)


# srun: log the arguments, then run the command (N > 1 tasks under mpirun, as on one node)
SRUN = """#!/bin/bash
echo "$@" >> "LOG"
n=1
while [ $# -gt 0 ]; do
    case "$1" in --ntasks=*) n=${1#--ntasks=}; shift;; --*) shift;; *) break;; esac
done
export INSIDE_SRUN=1
if [ "$n" -gt 1 ]; then
    exec mpirun --allow-run-as-root -np "$n" -x WM_PROJECT_DIR -x INSIDE_SRUN "$@"
fi
exec "$@"
"""


def executable(path, text):
    path.write_text(text)
    path.chmod(path.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)


@pytest.fixture
def cluster(tmp_path, monkeypatch):
    """A folder of stand-in Slurm commands at the front of PATH: ``sbatch`` logs its arguments
    and answers a job id; ``srun`` logs its arguments and runs the command (a job step of
    N > 1 tasks under mpirun, as on one node); ``squeue`` and ``sacct`` print ``squeue.out`` and
    ``sacct.out`` of that folder."""
    bin_ = tmp_path / "bin"
    bin_.mkdir()
    executable(bin_ / "sbatch", f'#!/bin/sh\necho "$@" >> "{bin_}/sbatch.log"\necho "{JOB};main"\n')
    executable(bin_ / "srun", SRUN.replace("LOG", str(bin_ / "srun.log")))
    for name in ("squeue", "sacct"):
        executable(bin_ / name, f'#!/bin/sh\ncat "{bin_}/{name}.out" 2>/dev/null\n')
    monkeypatch.setenv("PATH", f"{bin_}{os.pathsep}{os.environ['PATH']}")
    return bin_


def sweep(root, *options):
    return ["cfd", "sweep", "--cases", str(root), *options]


def test_slurm_submits_one_job_array_and_records_it(tmp_path, cluster):
    root = tmp_path / "ens"
    options = ["--slurm", "--np", "2", "--partition", "short", "--time", "01:30:00", "--account", "proj"]
    args = sweep(root, "--vary", "robot.mass=3 kg:4 kg:3", *options, "--max-cpus", "4", "--sbatch=--qos=long")
    result = runner.invoke(app, [*args, "--until", "0.002"])
    assert result.exit_code == 0, result.output
    assert f"submitted job {JOB}" in result.output and "--collect" in result.output
    assert (cluster / "sbatch.log").read_text().split() == ["--parsable", "sweep.sbatch"]
    record = json.loads((root / "slurm.json").read_text())
    assert record["job_id"] == JOB and record["cluster"] == "main"
    assert record["cases"] == ["case_000", "case_001", "case_002"] and record["processes"] == 2
    text = (root / "sweep.sbatch").read_text()
    directives = [line.removeprefix("#SBATCH ") for line in text.splitlines() if line.startswith("#SBATCH")]
    assert directives == [
        f"--job-name=pneulaunch-{root.name}",
        "--array=0-2%2",  # 4 CPUs at once: two cases of 2
        "--ntasks=2",
        "--cpus-per-task=1",
        f"--output={root.resolve()}/case_%3a/slurm-%A_%a.out",  # task 7 writes into case_007
        "--partition=short",
        "--time=01:30:00",
        "--account=proj",
        "--qos=long",
    ]
    assert "cases=(case_000 case_001 case_002)" in text
    run_line = next(line for line in text.splitlines() if " cfd run " in line)
    assert run_line.endswith('"$case_dir" --np 2 --until 0.002 --launcher srun &')
    assert "trap" in text and "log.pneulaunch-sweep" in text


def test_bad_slurm_input_is_one_line_naming_the_option(tmp_path, cluster, monkeypatch):
    root = tmp_path / "ens"
    vary = ["--vary", "robot.mass=3 kg:4 kg:2"]
    cases = [
        (sweep(tmp_path / "none", "--collect"), "--collect: "),
        (sweep(root, *vary, "--partition", "short"), "--partition: only with --slurm"),
        (sweep(root, *vary, "--slurm", "--time", "90 min"), "--time '90 min'"),
        (sweep(root, *vary, "--slurm", "--account", "a b"), "--account 'a b'"),
        (sweep(root, *vary, "--slurm", "--sbatch", "qos=long"), "--sbatch 'qos=long'"),
        (sweep(root, "--collect", *vary), "leave out --vary"),
        (sweep(root), "--vary: "),
    ]
    for args, message in cases:
        result = runner.invoke(app, args)
        assert result.exit_code == 2, (args, result.output)
        assert message in result.output and "Traceback" not in result.output, result.output
        assert len(result.output.strip().splitlines()) == 1, result.output
    assert not root.exists()  # refused before any case is written
    executable(
        cluster / "sbatch",
        '#!/bin/sh\necho "sbatch: error: invalid partition specified: short" >&2\nexit 1\n',
    )
    result = runner.invoke(app, sweep(root, *vary, "--slurm", "--partition", "short"))
    assert result.exit_code == 2 and "--slurm: sbatch refused" in result.output
    assert "invalid partition specified: short" in result.output
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))  # no sbatch
    result = runner.invoke(app, sweep(root, *vary, "--slurm", "--force"))
    assert result.exit_code == 2 and "--slurm: no sbatch on PATH" in result.output


def test_collect_reads_the_case_folders_and_the_queue(tmp_path, cluster):
    root = tmp_path / "ens"
    result = runner.invoke(app, sweep(root, "--vary", "robot.mass=3 kg:5 kg:5", "--slurm"))
    assert result.exit_code == 0, result.output
    (root / "case_000" / slurm.STATE).write_text("done\n")
    (root / "case_001" / slurm.STATE).write_text("failed exit 1\n")
    (root / "case_001" / f"slurm-{JOB}_1.out").write_text(
        "...\nerror: compressibleInterDyMFoam failed (exit 1)\n"
    )
    (root / "case_002" / slurm.STATE).write_text(f"running {JOB}_2 node7\n")  # then killed
    (cluster / "sacct.out").write_text(
        f"{JOB}_0|COMPLETED\n{JOB}_1|FAILED\n{JOB}_2|TIMEOUT\n{JOB}_[3-4%2]|PENDING\n"
    )
    (cluster / "squeue.out").write_text(f"{JOB}_3 RUNNING\n{JOB}_4 PENDING\n")
    result = runner.invoke(app, sweep(root, "--collect", "--json"))
    assert result.exit_code == 1, result.output  # a case failed
    data = json.loads(result.output.strip().splitlines()[-1])
    status = {row["case"]: row["status"] for row in data["cases"]}
    assert status["case_000"] == "done"
    assert status["case_001"] == "failed: exit 1 | error: compressibleInterDyMFoam failed (exit 1)"
    assert status["case_002"] == "failed: TIMEOUT in Slurm, no exit recorded"
    assert status["case_003"] == "running" and status["case_004"] == "pending"
    assert (data["done"], data["failed"], data["running"], data["pending"]) == (1, 2, 1, 1)
    assert all(row["lumped_exit_velocity_m_s"] > 0 for row in data["cases"])
    assert data["cases"][4]["cfd_simulated_time_s"] is None  # nothing to read in a pending case
    table = (root / "cfd_sweep.csv").read_text()
    assert "TIMEOUT" in table and "robot.mass" in table.splitlines()[0]


def test_without_squeue_and_sacct_the_folders_tell(tmp_path, monkeypatch):
    root = tmp_path / "ens"
    names = ["case_000", "case_001", "case_002"]
    for name in names:
        (root / name).mkdir(parents=True)
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    assert set(slurm.statuses(root, names).values()) == {"not run"}  # never submitted
    (root / slurm.RECORD).write_text(json.dumps({"job_id": JOB}))
    (root / "case_000" / slurm.STATE).write_text("running 1_0 node1\n")
    (root / "case_001" / slurm.STATE).write_text("failed exit 143, ended by Slurm (time limit or scancel)\n")
    assert slurm.statuses(root, names) == {
        "case_000": "running",
        "case_001": "failed: exit 143, ended by Slurm (time limit or scancel)",
        "case_002": "pending",
    }


@pytest.mark.skipif(not openfoam_available(), reason="OpenFOAM is not installed")
def test_an_array_task_runs_every_openfoam_step_through_srun(tmp_path, cluster, short_cfd):
    """Task 0 of the submitted script, run as Slurm would (its environment), on 2 processes:
    every OpenFOAM program starts through the stand-in srun (each is wrapped by one that
    notes a start outside it), then --collect reads the case back."""
    outside = tmp_path / "outside.log"
    for name in OPENFOAM:
        real = shutil.which(name)
        executable(
            cluster / name,
            f'#!/bin/sh\n[ -n "$INSIDE_SRUN" ] || echo "{name} $*" >> "{outside}"\nexec "{real}" "$@"\n',
        )
    root = tmp_path / "ens"
    args = sweep(
        root, "--vary", "robot.mass=3 kg:4 kg:2", *short_cfd, "--slurm", "--np", "2", "--until", "0.0004"
    )
    assert runner.invoke(app, args).exit_code == 0
    environment = dict(os.environ, SLURM_ARRAY_TASK_ID="0", SLURM_ARRAY_JOB_ID=JOB, SLURM_JOB_ID="4243")
    environment.pop("INSIDE_SRUN", None)
    task = subprocess.run(
        ["bash", str(root / "sweep.sbatch")],
        cwd=root,
        env=environment,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert task.returncode == 0, task.stdout[-2000:] + task.stderr[-2000:]
    case = root / "case_000"
    assert (case / slurm.STATE).read_text() == "done\n"
    assert not outside.exists(), outside.read_text()  # nothing ran beside srun
    steps = (cluster / "srun.log").read_text().splitlines()
    started = {line.split()[2] for line in steps if line.startswith("--nodes=1 --ntasks=1 ")}
    assert {"blockMesh", "topoSet", "createBaffles", "setFields", "decomposePar", "reconstructPar"} <= started
    assert "--kill-on-bad-exit=1 --ntasks=2 compressibleInterDyMFoam -parallel" in steps
    assert (case / "processor1").is_dir()
    result = runner.invoke(app, sweep(root, "--collect", "--json"))
    assert result.exit_code == 0, result.output
    rows = json.loads(result.output.strip().splitlines()[-1])["cases"]
    assert [row["status"] for row in rows] == ["done", "pending"]
    assert rows[0]["cfd_simulated_time_s"] == pytest.approx(0.0004)
