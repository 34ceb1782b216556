"""The design report as a user opens it: in a real headless browser (Debian's Chromium)."""

import json
import re
from importlib import resources
from pathlib import Path

import pytest
from browser import load
from typer.testing import CliRunner

import pneulaunch
from pneulaunch.cli import app

runner = CliRunner()
EXPERIMENT = Path(__file__).resolve().parents[2] / "examples" / "paper_experiment" / "experiment.toml"
AIR = Path(__file__).resolve().parents[2] / "examples" / "air_bench_launcher.toml"
PREOPT = resources.files("pneulaunch") / "presets" / "minirobot-preopt.toml"
SECTIONS = ["Inputs", "Launch", "Comparison", "Calibration", "Optimum", "Sensitivity"]


def rows_of(text, section):
    """The table rows (first cell -> the others) of one section of the page's text."""
    begin = text.rindex(f"\n{section}\n")  # its heading, after the table of contents
    after = SECTIONS[SECTIONS.index(section) + 1 :]
    end = min((text.rindex(f"\n{s}\n") for s in after), default=len(text))
    lines = text[begin:end].splitlines()
    return {line.split("\t")[0]: line.split("\t")[1:] for line in lines if "\t" in line}


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    path = tmp_path_factory.mktemp("report") / "report.html"
    args = ["report", "--out", str(path), "--optimize", "--sensitivity", "--samples", "128"]
    # a shorter swarm than the paper's keeps the test quick; the page is the same
    args += ["--set", "optimize.generations=30", "--set", "optimize.particles=20"]
    # faster is always better within Table 1's box: the optimum sits on upper bounds
    args += ["--set", "optimize.objective=max_exit_velocity"]
    args += ["--set", 'cylinder.pressure="19 barg"', "--set", 'tube.elevation="0 deg"']
    args += ["--compare", str(PREOPT), "--data", str(EXPERIMENT), "--bootstrap", "3"]
    args += ["--fit", "robot.thrust_efficiency=[0.2, 1]"]
    result = runner.invoke(app, [*args, "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["sections"] == SECTIONS
    return path


@pytest.fixture(scope="module")
def seen(page, tmp_path_factory):
    png = tmp_path_factory.mktemp("shot") / "report.png"
    return load(page, png) | {"png": png}


def test_the_page_loads_without_errors_and_shows_every_figure(seen):
    assert seen["errors"] == []
    assert seen["outside"] == []  # self-contained: nothing fetched but the page itself
    # launch, designs overlaid, calibration, convergence, optimum against start, Sobol' bars
    assert len(seen["images"]) == 6
    for image in seen["images"]:
        assert image["complete"] and image["width"] > 300 and image["height"] > 200
    assert seen["title"] == "pneulaunch design report: minirobot"
    text = seen["text"]
    for expected in ("cylinder.pressure", "MPa abs", "exit velocity", "m/s", "PSO", "S1"):
        assert expected in text, expected
    assert "coast: distance 1 s after exit" in text
    assert seen["png"].stat().st_size > 20_000


def test_the_inputs_are_shown_as_given_beside_their_si_values(seen):
    rows = rows_of(seen["text"], "Inputs")
    assert rows["cylinder.pressure"][:3] == ["19 barg", "2001325", "Pa"]  # gauge on 1 atm
    assert rows["cylinder.temperature"][:3] == ["20 degC", "293.15", "K"]
    assert rows["cylinder.volume"][:3] == ["30 L", "0.03", "m^3"]
    assert rows["tube.elevation"][:3] == ["0 deg", "0", "rad"]
    assert rows["environment.gravity"][0].startswith("9.80665 m/s^2 (1 g)")  # a default, in g too
    assert "default" in rows["environment.gravity"][0]


def test_the_optimum_shows_its_launch_against_the_start_and_its_bounds(seen):
    text = seen["text"]
    assert "The optimum's launch against the start" in text
    rows = rows_of(text, "Optimum")
    start, optimum, change, unit = rows["peak acceleration"]
    for shown in (start, optimum):
        assert re.fullmatch(r"[\d.]+ \([\d.]+ g\)", shown), shown
    assert re.fullmatch(r"[+-][\d.]+ %", change) and unit == "m/s^2"
    assert re.fullmatch(r"[+-][\d.]+ %", rows["exit velocity"][-2])
    assert "muzzle energy / stored energy" in rows and "gas used" in rows
    assert "upper" in rows["cylinder.pressure"]  # the variables' table: 3 MPa is the fastest
    advice = "cylinder.pressure is at its upper bound: the optimum may lie beyond; raise its upper bound"
    assert advice in text


def test_the_comparison_and_the_calibration_sections(seen):
    text = seen["text"]
    assert "Inputs that differ" in text and "minirobot-preopt" in text
    assert "Launch figures" in text
    assert re.search(r"cylinder\.pressure\t19 barg\t2\.5 MPa", text)
    assert "robot.thrust_efficiency" in text and "95 % low" in text
    assert "Measured and predicted" in text and "paper, 2 MPa" in text


def test_the_page_holds_no_external_resource(page):
    html = page.read_text()
    assert "<script" not in html and "http://" not in html and "https://" not in html
    assert html.count('src="data:image/png;base64,') == 6


def test_a_report_needs_an_html_file(tmp_path):
    result = runner.invoke(app, ["report", "--out", str(tmp_path / "r.pdf")])
    assert result.exit_code == 2 and "--out: give a file ending in .html" in result.output
    result = runner.invoke(
        app, ["report", "--out", str(tmp_path / "r.html"), "--sensitivity", "--samples", "100"]
    )
    assert result.exit_code == 2 and "power of two" in result.output


@pytest.mark.parametrize(
    "args",
    [
        ["report", "--out", "r.html", "--optimize"],
        ["report", "--out", "r.html", "--sensitivity"],
        ["optimize", "--generations", "1", "--particles", "2"],
        ["pareto", "--generations", "1", "--population", "4"],
    ],
)
def test_a_search_needs_the_configs_own_variables(args, tmp_path, monkeypatch):
    """Not the minirobot's 1.5-3 MPa, 20-50 L box on an air launcher."""
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, [args[0], str(AIR), *args[1:]])
    assert result.exit_code == 2
    assert result.output.count("\n") == 1 and "has no [optimize.variables]" in result.output
    assert '[optimize.variables] "cylinder.pressure" = ["1.5 MPa", "3 MPa"]' in result.output
    assert not (tmp_path / "r.html").exists()


def test_the_data_options_are_checked_before_any_work(tmp_path):
    out = ["report", "--out", str(tmp_path / "r.html")]
    fit = ["--fit", "robot.thrust_efficiency=[0.2, 1]"]
    alone = runner.invoke(app, [*out, *fit])
    assert alone.exit_code == 2 and "--fit: give --data" in alone.output
    missing = runner.invoke(app, [*out, "--data", str(tmp_path / "no.toml"), *fit])
    assert missing.exit_code == 2 and "no such file" in missing.output
    unfitted = runner.invoke(app, [*out, "--data", str(EXPERIMENT)])
    assert unfitted.exit_code == 2 and "--fit: give at least one" in unfitted.output
    bad = runner.invoke(app, [*out, "--data", str(EXPERIMENT), "--fit", "robot.thrust_efficiency=[2, 1]"])
    assert bad.exit_code == 2 and "--fit robot.thrust_efficiency" in bad.output
    other = runner.invoke(app, [*out, "--compare", str(tmp_path / "no.toml")])
    assert other.exit_code == 2 and "--compare: config file not found" in other.output
    assert not (tmp_path / "r.html").exists()


def test_the_help_of_every_command_is_whole():
    """Square brackets in a help text are rich markup unless escaped: '[optimize]' vanished."""
    import typer.main
    from rich.text import Text

    def texts(command, name):
        for sub, child in getattr(command, "commands", {}).items():
            yield from texts(child, f"{name} {sub}")
        yield name, command.help or ""
        for param in command.params:
            yield f"{name} {param.name}", getattr(param, "help", None) or ""

    eaten = [
        (where, text)
        for where, text in texts(typer.main.get_command(app), "pneulaunch")
        if Text.from_markup(text).plain != text.replace("\\[", "[")
    ]
    assert eaten == []
    shown = " ".join(runner.invoke(app, ["report", "--help"], env={"COLUMNS": "300"}).output.split())
    assert "add the optimum of the config's [optimize] table" in shown
    assert "over [optimize.variables]" in shown and "KEY=[LO, HI]" in shown


def test_inputs_given_bare_are_shown_in_the_units_a_reader_thinks_in():
    from pneulaunch.studies.report_compare import differing_inputs
    from pneulaunch.studies.report_html import as_given

    data = pneulaunch.presets.preset_data("minirobot")
    data["cylinder"] |= {"temperature": 293.15, "volume": 0.03, "pressure": "8 barg"}
    data["tube"]["elevation"] = 0.2
    config = pneulaunch.load_config(data)
    assert as_given(config, "cylinder.temperature", 293.15, "si") == "20 degC"
    assert as_given(config, "cylinder.volume", 0.03, "si") == "30 L"
    assert as_given(config, "cylinder.pressure", config.cylinder.pressure, "si") == "8 barg"
    assert as_given(config, "tube.elevation", 0.2, "si") == "11.4592 deg"
    assert as_given(config, "cylinder.temperature", 293.15, "imperial") == "68 degF"
    assert as_given(config, "robot.tail_seal", False, "si") == 'false <span class="d">default</span>'
    other = pneulaunch.load_config(preset="minirobot")
    assert differing_inputs([config, other]) == ["cylinder.pressure", "tube.elevation"]


def test_the_plain_report_has_the_inputs_and_the_launch(tmp_path):
    path = tmp_path / "plain.html"
    result = runner.invoke(app, ["report", "--out", str(path), "--units", "imperial"])
    assert result.exit_code == 0, result.output
    seen = load(path)
    assert seen["errors"] == [] and len(seen["images"]) == 1
    assert "psi" in seen["text"] and "Optimum" not in seen["text"]
