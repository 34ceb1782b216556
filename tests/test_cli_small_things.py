"""What a user meets around a run (issue 25): presets as JSON, a valve bought by its bore, an
optimizer that will not overwrite a checkpoint, the first compile and Ctrl-C said aloud."""

from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import subprocess
import sys
import time

import pytest
from typer.testing import CliRunner

import pneulaunch
from pneulaunch.cli import app
from pneulaunch.errors import ConfigError

runner = CliRunner()


def test_presets_as_json():
    result = runner.invoke(app, ["presets", "--json"])
    assert result.exit_code == 0
    rows = json.loads(result.stdout)["presets"]
    names = [row["name"] for row in rows]
    assert names == list(pneulaunch.list_presets())
    minirobot = rows[names.index("minirobot")]
    assert minirobot == {
        "name": "minirobot",
        "description": pneulaunch.list_presets()["minirobot"],
        "medium": "water",
        "gas": "air",
        "gas_model": "ideal",
    }


def test_a_valve_given_by_its_bore():
    bore = pneulaunch.load_config(overrides=["valve.diameter=12 mm"])
    assert bore.valve.area == pytest.approx(math.pi * 0.012**2 / 4, rel=1e-12)
    assert bore.valve.diameter == pytest.approx(0.012)
    same = pneulaunch.load_config(overrides=[f"valve.area={math.pi * 0.012**2 / 4!r}"])
    assert pneulaunch.simulate(bore).summary == pneulaunch.simulate(same).summary
    # the resolved config keeps both, and reads back to the same launch
    again = pneulaunch.LaunchConfig.model_validate(bore.to_dict())
    assert again.valve.area == bore.valve.area
    # one replaces the other on the command line, as pressure and fill_mass do
    assert (
        pneulaunch.load_config(overrides=["valve.diameter=12 mm", "valve.area=1e-4"]).valve.diameter is None
    )


def test_a_valve_with_both_a_bore_and_another_area_is_refused(minirobot_data):
    minirobot_data["valve"]["diameter"] = "12 mm"  # the preset's area is 9.683e-5 m^2: not 12 mm
    with pytest.raises(
        ConfigError, match=r"^valve\.diameter: give the valve's area or its diameter, not both"
    ):
        _parse(minirobot_data)


def _parse(data):
    from pneulaunch.config import parse_config

    return parse_config(data)


def test_optimize_will_not_overwrite_a_checkpoint_without_resume_or_fresh(tmp_path):
    out = str(tmp_path / "opt")
    small = ["optimize", "--particles", "4", "--generations", "2", "--out", out, "--json"]
    assert runner.invoke(app, small).exit_code == 0
    before = (tmp_path / "opt" / "checkpoint.json").read_text()
    refused = runner.invoke(app, small)
    assert refused.exit_code == 2
    assert "holds an earlier run; continue it with --resume, or start over with --fresh" in refused.output
    assert (tmp_path / "opt" / "checkpoint.json").read_text() == before
    assert runner.invoke(app, [*small, "--fresh"]).exit_code == 0
    both = runner.invoke(app, [*small, "--fresh", "--resume"])
    assert both.exit_code == 2 and "choose one" in both.output


def test_the_first_compile_is_announced_once(monkeypatch):
    from pneulaunch import notices
    from pneulaunch.cli.common import compile_notice
    from pneulaunch.solvers import compiled

    said = []

    @contextlib.contextmanager
    def notice(part_set):
        said.append(part_set.key)
        with compile_notice(part_set):
            yield

    monkeypatch.setattr(compiled, "kernel_cached", lambda part_set, entry: False)  # an empty cache
    monkeypatch.setattr(compiled, "_READY", set())
    monkeypatch.setattr(notices, "COMPILE_NOTICE", [notice])
    designs = {"cylinder.pressure": [1.8e6, 2.2e6]}
    pneulaunch.simulate_batch(pneulaunch.load_config(), designs)
    pneulaunch.simulate_batch(pneulaunch.load_config(), designs)
    assert said == ["gap_leakage"]  # once per part set and process
    monkeypatch.setattr(notices, "COMPILE_NOTICE", [])
    pneulaunch.simulate_batch(pneulaunch.load_config(overrides=["robot.tail_seal=true"]), designs)
    assert said == ["gap_leakage"]  # a library user is not told


def test_the_cli_installs_the_notice():
    from pneulaunch import notices
    from pneulaunch.cli.common import compile_notice

    runner.invoke(app, ["presets"])
    assert notices.COMPILE_NOTICE == [compile_notice]


def test_ctrl_c_says_what_it_left(tmp_path):
    process = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "from pneulaunch.cli import main; main()",
            "sensitivity",
            "--vary",
            "cylinder.pressure=1.5 MPa:2.5 MPa",
            "--vary",
            "tube.length=1 m:2 m",
            "--samples",
            "65536",  # 393,216 designs: seconds of work even on a quiet machine with the kernel cached
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ, PYTHONUNBUFFERED="1"),
        # as from a terminal: a suite started in the background (`pytest &`, nohup) has SIGINT
        # ignored, the child inherits that, and Python then installs no KeyboardInterrupt
        # handler at all: the study ran to its end (returncode 0) on two fresh-clone runs
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    time.sleep(3)  # into the run (a loaded machine may still be importing: Ctrl-C is said either way)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130
    assert "interrupted (Ctrl-C) during sensitivity: nothing was saved" in err
