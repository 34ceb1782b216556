"""Issue 10's cases, as a user typed them: each ends in a typed outcome or a one-line error."""

import json
import math

import pytest
from typer.testing import CliRunner

import pneulaunch
from pneulaunch.cli import app

runner = CliRunner()


def run(*args):
    result = runner.invoke(app, list(args))
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    return result


def strict_json(text):
    """JSON that has no NaN or infinity (json.loads accepts them: refuse them here)."""

    def refuse(constant):
        raise ValueError(f"{constant} in the JSON")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize(
    ("override", "outcome"),
    [
        ("cylinder.pressure=1e300", "failed"),  # NaN in the solver
        ("robot.mass=1e-30", "failed"),  # `ts` must be strictly increasing
    ],
)
def test_inputs_far_outside_the_model_fail_with_a_reason(override, outcome):
    result = run("simulate", "--set", override, "--json")
    assert result.exit_code == 1
    data = strict_json(result.stdout)
    assert data["outcome"] == outcome and "integrator failed" in data["reason"]


def test_a_tiny_dead_volume_with_an_instant_valve_gives_valid_json():
    result = run("simulate", "--set", "tube.dead_volume=1e-9", "--set", "valve.opening_law=instant", "--json")
    assert result.exit_code in (0, 1)
    data = strict_json(result.stdout)
    assert data["outcome"] in ("exited", "stalled", "failed") and data["reason"]


def test_a_non_utf8_config_is_a_one_line_error(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_bytes(b'name = "x\xff"\n')
    result = run("simulate", str(path))
    assert result.exit_code == 2
    assert "not a UTF-8 text file" in result.output and len(result.output.strip().splitlines()) == 1


def test_the_stored_samples_are_bounded():
    result = run("simulate", "--set", "solver.output_interval=1e-9 s")
    assert result.exit_code == 2
    assert "solver.output_interval" in result.output and "at most 1,000,000" in result.output


def test_a_misspelt_key_is_named_with_the_closest(tmp_path, minirobot_data):
    import tomli_w

    minirobot_data["cylinder"]["presure"] = minirobot_data["cylinder"].pop("pressure")
    path = tmp_path / "typo.toml"
    path.write_text(tomli_w.dumps(minirobot_data))
    result = run("simulate", str(path))
    assert result.exit_code == 2
    assert "cylinder.presure: unknown key (did you mean 'pressure'?" in result.output


def test_a_quoted_dotted_key_in_set():
    result = run("optimize", "--generations", "2", "--particles", "4", "--json",
                 "--set", 'optimize.variables."tube.length"=["0.6 m", "1.0 m"]')  # fmt: skip
    assert result.exit_code == 0, result.output
    assert strict_json(result.stdout)["bounds"]["tube.length"] == [0.6, 1.0]


def test_compare_on_an_optimization_folder(tmp_path):
    assert (
        run("optimize", "--generations", "2", "--particles", "4", "--out", str(tmp_path / "o")).exit_code == 0
    )
    result = run("compare", str(tmp_path / "o"))
    assert result.exit_code == 2 and "an optimization's folder" in result.output


def test_pareto_refuses_an_unwritable_out_before_the_work(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    result = run("pareto", "--generations", "2", "--population", "4", "--out", str(blocker / "front"))
    assert result.exit_code == 2 and "--out" in result.output
    assert "NSGA-II front" not in result.output


def test_a_second_run_into_a_held_folder_is_refused(tmp_path):
    from pneulaunch.output import writing

    with writing(tmp_path / "busy"):
        # another process holds it: filelock refuses a second lock file handle at once
        import subprocess
        import sys

        code = (
            "from pneulaunch.cli import main; import sys; "
            f"sys.argv = ['pneulaunch', 'simulate', '--out', {str(tmp_path / 'busy')!r}]; main()"
        )
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert "another pneulaunch run is writing there" in done.stderr
    assert "Traceback" not in done.stderr


def test_resume_refuses_another_problem_and_fewer_generations(tmp_path):
    out = str(tmp_path / "r")
    assert run("optimize", "--generations", "6", "--particles", "4", "--out", out).exit_code == 0
    limit = "optimize.constraints.max_acceleration=100 m/s^2"
    changed = run("optimize", "--generations", "8", "--particles", "4", "--out", out, "--resume",
                  "--objective", "max_exit_velocity", "--set", limit)  # fmt: skip
    assert changed.exit_code == 2
    assert "is of another problem" in changed.output
    assert "objective: 'paper' then, 'max_exit_velocity' now" in changed.output
    assert "constraints.max_acceleration: None then, 100.0 now" in changed.output
    seed = run("optimize", "--generations", "8", "--particles", "4", "--out", out, "--resume", "--seed", "3")
    assert seed.exit_code == 2 and "seed: 0 then, 3 now" in seed.output
    fewer = run("optimize", "--generations", "3", "--particles", "4", "--out", out, "--resume")
    assert fewer.exit_code == 2 and "past the 3 asked" in fewer.output
    same = run("optimize", "--generations", "6", "--particles", "4", "--out", out, "--resume", "--json")
    assert same.exit_code == 0 and "already holds the 6 generations" in same.output


def test_an_invalid_design_marks_its_row_only():
    from pneulaunch.solvers.batch import simulate_batch

    batch = simulate_batch(pneulaunch.load_config(), {"cylinder.pressure": [2e6, -1.0]})
    assert list(batch.outcome) == ["exited", "invalid"]
    assert batch.errors[1].startswith("cylinder.pressure:")


def test_zero_opening_time_and_zero_clearance_are_valid():
    instant = pneulaunch.simulate(pneulaunch.load_config(overrides=["valve.opening_time=0"]))
    law = pneulaunch.simulate(pneulaunch.load_config(overrides=["valve.opening_law=instant"]))
    assert instant.summary["exit_velocity_m_s"] == law.summary["exit_velocity_m_s"]
    fitted = pneulaunch.simulate(pneulaunch.load_config(overrides=["robot.diameter=102 mm"]))
    assert fitted.exited and fitted.balances["work_on_gap_water_j"] == 0.0


def test_a_valve_that_closes_before_it_is_open_says_so():
    result = pneulaunch.simulate(pneulaunch.load_config(overrides=["valve.closing_time=0.01 s"]))
    valve = [(e.name, e.time) for e in result.events if e.name.startswith("valve")]
    assert ("valve_fully_open", 0.02) not in valve
    # linear: (t/0.02)(1 - (t - 0.01)/0.02) is widest at 15 ms, 56.25 % open
    assert valve[1][0] == "valve_largest_opening" and valve[1][1] == pytest.approx(0.015)
    assert (
        "56.2%" in result.events[[e.name for e in result.events].index("valve_largest_opening")].description
    )


@pytest.mark.parametrize(
    ("text", "absolute"),
    [("7 barg", 801_325.0), ("70 psig", 101_325.0 + 70 * 6894.757293168361), ("500 kPag", 601_325.0)],
)
def test_gauge_pressures_are_read_against_the_surface_pressure(text, absolute):
    config = pneulaunch.load_config(overrides=[f"cylinder.pressure={text}"])  # surface: 101325 Pa
    assert config.cylinder.pressure == pytest.approx(absolute)
    assert pneulaunch.load_config(overrides=["cylinder.pressure=70 psi"]).cylinder.pressure == pytest.approx(
        70 * 6894.757293168361
    )  # psi is absolute


def test_efficiencies_say_what_they_divide():
    s = pneulaunch.simulate(pneulaunch.load_config()).summary
    assert s["muzzle_energy_j"] == pytest.approx(0.5 * 3.3 * s["exit_velocity_m_s"] ** 2)
    assert s["stored_energy_j"] == pytest.approx(42186.1, rel=1e-5)  # 30 L at 2 MPa into 0.244 MPa
    assert s["efficiency_of_stored_energy"] == pytest.approx(s["muzzle_energy_j"] / s["stored_energy_j"])
    assert "efficiency" not in s


def test_a_real_gas_and_a_fast_projectile_are_warned_about():
    co2 = run("simulate", "--set", "cylinder.gas=carbon_dioxide", "--json")
    assert "warning: the ideal gas is off by 11.6%" in co2.output
    strict_json(co2.stdout)  # stdout stays one JSON object
    fast = pneulaunch.simulate(pneulaunch.load_config(overrides=["cylinder.pressure=100 GPa"]))
    assert any("Mach" in w for w in fast.warnings)
    assert not pneulaunch.simulate(pneulaunch.load_config()).warnings  # the paper's design is fine


def test_version_and_help():
    from pneulaunch import __version__

    assert run("--version").stdout.strip() == f"pneulaunch {__version__}"
    assert "the [optimize] table" in " ".join(run("optimize", "--help").stdout.split())


def test_unknown_units_system():
    result = run("simulate", "--units", "cgs")
    assert result.exit_code == 2 and "--units: must be one of si, imperial" in result.output


def test_nan_free_json_helper():
    from pneulaunch.summary import json_safe

    assert json_safe({"a": math.nan, "b": [1.0, math.inf]}) == {"a": None, "b": [1.0, None]}


def test_ctrl_c_keeps_a_checkpoint_and_says_how_to_resume(tmp_path, monkeypatch):
    from pneulaunch.optimize import pso

    real_step = pso.step

    def interrupted(problem, settings, state):
        if state.generation == 3:
            raise KeyboardInterrupt
        return real_step(problem, settings, state)

    monkeypatch.setattr(pso, "step", interrupted)
    out = tmp_path / "cut"
    result = run("optimize", "--generations", "10", "--particles", "4", "--out", str(out))
    assert result.exit_code == 130
    assert "interrupted at generation 3" in result.output and "--resume" in result.output
    assert pso.SwarmState.from_json((out / "checkpoint.json").read_text()).generation == 3
    monkeypatch.setattr(pso, "step", real_step)
    resumed = run(
        "optimize", "--generations", "10", "--particles", "4", "--out", str(out), "--resume", "--json"
    )
    assert resumed.exit_code == 0 and strict_json(resumed.stdout)["generations"] == 10


def test_a_missing_optional_dependency_names_the_extra(tmp_path, monkeypatch):
    import sys

    case = tmp_path / "c"
    assert run("cfd", "setup", "--case", str(case)).exit_code == 0
    monkeypatch.setitem(sys.modules, "foamlib", None)  # as if not installed
    result = run("cfd", "run", str(case))
    assert result.exit_code == 2
    assert "pip install 'pneulaunch[cfd]'" in result.output


def test_a_case_is_held_while_it_is_written_or_run(tmp_path):
    from pneulaunch.cfd.run import CFDError
    from pneulaunch.cfd.run import run as run_case
    from pneulaunch.output import writing

    case = tmp_path / "c"
    assert run("cfd", "setup", "--case", str(case)).exit_code == 0
    import subprocess
    import sys

    code = (
        "from pneulaunch.output import writing; import time, sys\n"
        f"with writing({str(case)!r}):\n    print('held', flush=True); time.sleep(30)\n"
    )
    holder = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        again = run("cfd", "setup", "--case", str(tmp_path / "c2"))  # another folder: fine
        assert again.exit_code == 0
        with pytest.raises(CFDError, match="another pneulaunch run is writing there"):
            run_case(case, until=1e-4)
    finally:
        holder.kill()
        holder.wait()
    with writing(case):  # free again once the holder is gone
        pass


def test_output_files_are_whole_and_no_temporary_is_left(tmp_path):
    from pneulaunch.output import write_with

    out = tmp_path / "r"
    assert run("simulate", "--out", str(out)).exit_code == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == [".pneulaunch.lock", "config.toml", "histories.csv", "launch.png", "summary.json"]
    assert (out / "summary.json").stat().st_mode & 0o044  # readable like any written file

    def broken(path):
        path.write_text("half")
        raise OSError("disk full")

    (out / "keep.txt").write_text("whole")
    with pytest.raises(OSError, match="disk full"):
        write_with(out / "keep.txt", broken)
    assert (out / "keep.txt").read_text() == "whole"  # the old file stays, no temporary left
    assert not [p for p in out.iterdir() if ".tmp" in p.name]
