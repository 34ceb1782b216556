"""How a run starts its OpenFOAM programs (here, or as job steps of a Slurm allocation), and
how it cuts a case for a parallel run: radial bands, the ACMI pair whole on one processor."""

import re
import shutil

import pytest
from typer.testing import CliRunner

from pneulaunch.cfd.parallel import decomposition, launcher_name, launching, parallel_command, serial_command
from pneulaunch.cfd.run import _decompose, mesh, openfoam_available
from pneulaunch.cli import app

runner = CliRunner()


def test_the_launcher_runs_each_step_under_srun_and_the_solver_on_the_allocation(monkeypatch):
    monkeypatch.delenv("PNEULAUNCH_LAUNCHER", raising=False)
    assert serial_command(["blockMesh"]) == ["blockMesh"]
    assert parallel_command(4, ["simpleFoam"]) == [
        "mpirun",
        "--allow-run-as-root",
        "-np",
        "4",
        "-x",
        "WM_PROJECT_DIR",
        "simpleFoam",
        "-parallel",
    ]
    with launching("srun"):
        assert serial_command(["topoSet", "-dict", "d"]) == [
            "srun",
            "--nodes=1",
            "--ntasks=1",
            "topoSet",
            "-dict",
            "d",
        ]
        assert parallel_command(4, ["simpleFoam"]) == [
            "srun",
            "--kill-on-bad-exit=1",
            "--ntasks=4",
            "simpleFoam",
            "-parallel",
        ]
    assert launcher_name() == "local"
    monkeypatch.setenv("PNEULAUNCH_LAUNCHER", "srun")
    assert serial_command(["setFields"])[0] == "srun"
    monkeypatch.setenv("PNEULAUNCH_LAUNCHER", "pbs")
    with pytest.raises(ValueError, match="unknown launcher 'pbs'"):
        launcher_name()
    result = runner.invoke(app, ["cfd", "run", "nowhere", "--launcher", "ssh"])
    assert result.exit_code == 2 and "--launcher: unknown launcher 'ssh'" in result.output


def test_the_acmi_pair_goes_to_the_band_of_the_bore_radius():
    """The column holds 57 % of the coarse mesh's cells: the bore radius lies in band 1 of 2,
    2 of 4 and 4 of 8 (hierarchical sorts the cells by radius)."""
    for processes, band in ((2, 1), (4, 2), (8, 4)):
        text = decomposition(processes, 9606 / 16806)
        assert f"numberOfSubdomains {processes};" in text and "method hierarchical;" in text
        assert f"n (1 {processes} 1);" in text
        assert f"singleProcessorFaceSets; sets ((acmiFaces {band}));" in text
    assert "acmiFaces 2" in decomposition(3, 1.0)  # never past the last processor


def _patch_faces(case, patch):
    """The faces of ``patch`` on each processor of a decomposed case."""
    counts = []
    for boundary in sorted(case.glob("processor*/constant/polyMesh/boundary")):
        block = re.search(rf"\n\s*{patch}\s*\{{[^}}]*?nFaces\s+(\d+);", boundary.read_text())
        counts.append(int(block.group(1)) if block else 0)
    return counts


@pytest.mark.skipif(not openfoam_available(), reason="OpenFOAM is not installed")
def test_a_decomposed_case_keeps_the_acmi_pair_on_one_processor_and_balances_the_cells(tmp_path):
    case = tmp_path / "case"
    assert runner.invoke(app, ["cfd", "setup", "--case", str(case)]).exit_code == 0
    mesh(case)
    for processes in (2, 4):
        _decompose(case, processes)
        for patch, total in (("ACMI1_couple", 946), ("ACMI2_couple", 480)):
            counts = _patch_faces(case, patch)
            assert len(counts) == processes and sorted(counts)[-1] == total, (patch, counts)
        log = (case / "log.decomposePar").read_text()
        cells = [int(n) for n in re.findall(r"Number of cells = (\d+)", log)]
        assert len(cells) == processes and max(cells) < 1.05 * sum(cells) / processes, cells
        for folder in case.glob("processor*"):
            shutil.rmtree(folder)
