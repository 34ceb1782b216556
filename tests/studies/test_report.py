"""The design report as a user opens it: in a real headless browser (Debian's Chromium)."""

import json

import pytest
from browser import load
from typer.testing import CliRunner

from pneulaunch.cli import app

runner = CliRunner()


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    path = tmp_path_factory.mktemp("report") / "report.html"
    args = ["report", "--out", str(path), "--optimize", "--sensitivity", "--samples", "128"]
    # a shorter swarm than the paper's keeps the test quick; the page is the same
    result = runner.invoke(app, [*args, "--set", "optimize.generations=30", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["sections"] == ["Inputs", "Launch", "Optimum", "Sensitivity"]
    return path


def test_the_page_loads_without_errors_and_shows_every_figure(page, tmp_path):
    seen = load(page, tmp_path / "report.png")
    assert seen["errors"] == []
    assert seen["outside"] == []  # self-contained: nothing fetched but the page itself
    assert len(seen["images"]) == 4  # launch, convergence, optimum against start, Sobol' bars
    for image in seen["images"]:
        assert image["complete"] and image["width"] > 300 and image["height"] > 200
    assert seen["title"] == "pneulaunch design report: minirobot"
    text = seen["text"]
    for expected in (
        "cylinder.pressure",
        "MPa",
        "exit velocity",
        "m/s",
        "PSO",
        "S1",
        "coast: distance 1 s after exit",
    ):
        assert expected in text, expected
    assert (tmp_path / "report.png").stat().st_size > 20_000


def test_the_page_holds_no_external_resource(page):
    html = page.read_text()
    assert "<script" not in html and "http://" not in html and "https://" not in html
    assert html.count('src="data:image/png;base64,') == 4


def test_a_report_needs_an_html_file(tmp_path):
    result = runner.invoke(app, ["report", "--out", str(tmp_path / "r.pdf")])
    assert result.exit_code == 2 and "--out: give a file ending in .html" in result.output
    result = runner.invoke(
        app, ["report", "--out", str(tmp_path / "r.html"), "--sensitivity", "--samples", "100"]
    )
    assert result.exit_code == 2 and "power of two" in result.output


def test_the_plain_report_has_the_inputs_and_the_launch(tmp_path):
    path = tmp_path / "plain.html"
    result = runner.invoke(app, ["report", "--out", str(path), "--units", "imperial"])
    assert result.exit_code == 0, result.output
    seen = load(path)
    assert seen["errors"] == [] and len(seen["images"]) == 1
    assert "psi" in seen["text"] and "Optimum" not in seen["text"]
