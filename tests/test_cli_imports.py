"""``pneulaunch --help`` and every ``pneulaunch <command> --help`` stay light (issue 22).

Help is printed by a fresh interpreter (``sys.executable -c``) running the console entry point
:func:`pneulaunch.cli.main` once per command, one command after the other; after each, the
heavy libraries must still be absent from ``sys.modules``. The first command after which one
appears is the one whose module imports it at module level (move that import into the
function that uses it).
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
import typer.main

from pneulaunch.cli import app

HEAVY = ("numpy", "scipy", "numba", "pandas", "matplotlib", "pint")

PROBE = """
import contextlib, io, json, sys
from pneulaunch.cli import main
heavy, commands, out = json.loads(sys.argv[1]), json.loads(sys.argv[2]), sys.argv[3]
report = [{"command": [], "exit": None, "heavy": sorted(m for m in heavy if m in sys.modules)}]
for command in commands:
    sys.argv = ["pneulaunch", *command, "--help"]
    text = io.StringIO()
    try:
        with contextlib.redirect_stdout(text):
            main()
        code = 0
    except SystemExit as exit:
        code = exit.code
    loaded = sorted(m for m in heavy if m in sys.modules)
    report.append({"command": command, "exit": code, "usage": "Usage" in text.getvalue(), "heavy": loaded})
with open(out, "w", encoding="utf-8") as file:
    json.dump(report, file)
"""


def commands() -> list[list[str]]:
    """Every command path of the app, the root ([]) first, then e.g. ["cfd", "post"]."""
    found: list[list[str]] = []

    def walk(command: object, path: list[str]) -> None:
        found.append(path)
        for name, sub in sorted(getattr(command, "commands", {}).items()):
            walk(sub, [*path, name])

    walk(typer.main.get_command(app), [])
    return found


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> list[dict]:
    """What each ``--help`` left in ``sys.modules``, in one subprocess."""
    out = tmp_path_factory.mktemp("imports") / "report.json"
    arguments = [json.dumps(HEAVY), json.dumps(commands()), str(out)]
    done = subprocess.run(
        [sys.executable, "-c", PROBE, *arguments], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    return json.loads(out.read_text(encoding="utf-8"))


def test_every_command_is_probed(report):
    probed = [" ".join(entry["command"]) for entry in report[1:]]
    assert probed[0] == "" and {"simulate", "cfd", "cfd post", "sweep", "init"} <= set(probed)


def test_importing_the_cli_loads_no_heavy_library(report):
    assert report[0]["heavy"] == []


@pytest.mark.parametrize("index", range(len(commands())), ids=[" ".join(c) or "root" for c in commands()])
def test_help_exits_0_without_numpy_or_scipy(report, index):
    entry = report[1 + index]
    assert entry["exit"] == 0 and entry["usage"], entry
    shown = " ".join(["pneulaunch", *entry["command"], "--help"])
    assert entry["heavy"] == [], f"{shown} imported {entry['heavy']}"


def test_importing_the_package_loads_no_heavy_library():
    """Nor pydantic: the facade's names are imported on first use. (Typer itself imports
    pydantic to coerce a command's options, so a command's --help loads it.)"""
    code = f"import sys, pneulaunch; print([m for m in {(*HEAVY, 'pydantic')!r} if m in sys.modules])"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_the_facade_imports_its_names_on_first_use():
    import pneulaunch
    import pneulaunch.config
    import pneulaunch.result

    assert pneulaunch.LaunchConfig is pneulaunch.config.LaunchConfig
    assert pneulaunch.load_config is pneulaunch.config.load_config
    assert pneulaunch.Result is pneulaunch.result.Result
    assert set(pneulaunch.__all__) <= set(dir(pneulaunch))
    namespace: dict = {}
    exec("from pneulaunch import *", namespace)
    assert set(pneulaunch.__all__) <= set(namespace)
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        pneulaunch.nothing  # noqa: B018
