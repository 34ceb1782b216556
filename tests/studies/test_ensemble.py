"""CFD ensembles: cases written per design and run at once by foamlib's asynchronous runner."""

import json

import pytest
from typer.testing import CliRunner

from pneulaunch.cfd.run import latest_time, openfoam_available
from pneulaunch.cli import app
from pneulaunch.config import load_config

runner = CliRunner()


def sweep(root, *options):
    """The arguments of ``cfd sweep`` into ``root`` with ``options``."""
    return ["cfd", "sweep", "--cases", str(root), *options]


def test_setup_writes_a_case_per_design_with_its_config(tmp_path):
    root = tmp_path / "ens"
    args = sweep(root, "--vary", "robot.mass=3 kg:4 kg:2", "--vary", "environment.depth=5:10:2")
    result = runner.invoke(app, [*args, "--setup-only"])
    assert result.exit_code == 0, result.output
    index = json.loads((root / "ensemble.json").read_text())
    assert [c["case"] for c in index["cases"]] == ["case_000", "case_001", "case_002", "case_003"]
    assert index["cases"][3]["design"] == {"robot.mass": 4.0, "environment.depth": 10.0}
    written = load_config(root / "case_003" / "pneulaunch-config.toml")
    assert (written.robot.mass, written.environment.depth) == (4.0, 10.0)


def test_a_sweep_with_an_unchoked_design_is_refused_before_any_case_is_written(tmp_path):
    """0.6 MPa unchokes the minirobot's valve, 2 MPa does not: the sweep names the design and
    writes nothing; with --allow-unchoked both are written and the index marks the first."""
    root = tmp_path / "ens"
    args = sweep(root, "--vary", "cylinder.pressure=0.6 MPa:2 MPa:2", "--setup-only")
    result = runner.invoke(app, args)
    assert result.exit_code == 2 and "case_000 (cylinder.pressure=600000)" in result.output
    assert "unchokes" in result.output and not (root / "case_001").exists()
    result = runner.invoke(app, [*args, "--allow-unchoked"])
    assert result.exit_code == 0, result.output
    index = json.loads((root / "ensemble.json").read_text())
    assert [c["valve_choked"] for c in index["cases"]] == [False, True]
    refused = runner.invoke(
        app,
        sweep(
            tmp_path / "real",
            "--vary",
            "robot.mass=3 kg:4 kg:2",
            "--setup-only",
            "--set",
            'cylinder.gas_model="real"',
        ),
    )
    assert refused.exit_code == 2 and "cylinder.gas_model" in refused.output


@pytest.mark.skipif(not openfoam_available(), reason="OpenFOAM is not installed")
def test_the_cases_run_concurrently_and_are_collected(tmp_path, short_cfd):
    """The short coupled case of tests/cfd, two robot masses, held from rest to 2 ms."""
    root = tmp_path / "ens"
    args = sweep(root, "--vary", "robot.mass=3 kg:4 kg:2", *short_cfd, "--until", "0.002")
    result = runner.invoke(app, [*args, "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output.strip().splitlines()[-1])
    assert data["failed"] == 0 and [c["status"] for c in data["cases"]] == ["done", "done"]
    for entry in data["cases"]:
        assert latest_time(root / entry["case"]) == pytest.approx(0.002)
        assert entry["cfd_simulated_time_s"] == pytest.approx(0.002)
        assert entry["lumped_exit_velocity_m_s"] > 0
    assert (root / "cfd_sweep.csv").exists()
    again = runner.invoke(app, [*args, "--setup-only"])
    assert again.exit_code == 2 and "--force" in again.output  # a case that holds a run is kept


def test_the_runner_runs_again_caps_the_cpus_and_reports_a_failed_case(tmp_path, monkeypatch):
    """foamlib's runner with stand-in commands: cases at once under the cap, twice in one
    process (its CPU condition binds to an event loop), a failure with the end of its log, each
    case's end recorded in its folder."""
    import foamlib

    from pneulaunch.studies import ensemble

    cases = [tmp_path / f"case_{i}" for i in range(3)]
    for case in cases:
        case.mkdir()
    script = "echo start >> ../order; sleep 0.3; echo end >> ../order; test $(basename $PWD) != case_2"
    monkeypatch.setattr(ensemble, "command", lambda case, processes, until: ["sh", "-c", script])
    default = foamlib.AsyncFoamCase.max_cpus
    for _ in range(2):
        (tmp_path / "order").unlink(missing_ok=True)
        statuses = ensemble.run_ensemble(cases, processes=1, max_cpus=1)
        assert statuses["case_0"] == statuses["case_1"] == "done"
        assert statuses["case_2"].startswith("failed:")
        # one CPU: the cases ran one after another, never two at once
        assert (tmp_path / "order").read_text().split() == ["start", "end"] * 3
    assert foamlib.AsyncFoamCase.max_cpus == default  # the cap is given back
    statuses = ensemble.run_ensemble(cases[:2], processes=1, max_cpus=2)
    assert set(statuses.values()) == {"done"}
    # each case records its end, as a Slurm task does, for `cfd sweep --collect`
    assert (cases[0] / "log.pneulaunch-sweep").read_text() == "done\n"
    assert (cases[2] / "log.pneulaunch-sweep").read_text().startswith("failed ")
