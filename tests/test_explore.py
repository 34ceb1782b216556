"""Issue 26: ``pneulaunch explore``, the design explorer in the browser.

The designs (pneulaunch.explore.design) are tested as functions; the page in Debian's Chromium
driven by Playwright, on a server in this process, as a user works with it: it loads with no
console error and no request to another host, a changed input gives the exit velocity that
``simulate`` gives for that config, an invalid value shows the config's error and the next
valid one works, a pinned design is compared, the exported TOML re-simulates to the same
figures, and two browsers do not see each other's designs.
"""

from __future__ import annotations

import socket
import subprocess
import sys
import threading
import tomllib
from pathlib import Path

import numpy as np
import pytest

import pneulaunch
from pneulaunch.errors import CancelledError, ConfigError
from pneulaunch.explore import design, server
from pneulaunch.explore.design import Explorer, parse_text, to_toml
from pneulaunch.explore.figures import map_figure, sweep_figure

sys.path.insert(0, str(Path(__file__).parent / "studies"))
from browser import CHROMIUM_ARGS, chromium

BASE = pneulaunch.load_config(preset="minirobot")


def exit_velocity(*overrides: str) -> float:
    return pneulaunch.simulate(pneulaunch.load_config(preset="minirobot", overrides=list(overrides))).summary[
        "exit_velocity_m_s"
    ]


@pytest.fixture(scope="module")
def explorer() -> Explorer:
    return Explorer(BASE)


def test_the_untouched_design_is_the_base_config(explorer):
    built = explorer.build(explorer.start)
    assert built.config == BASE and built.config.given == BASE.given
    _, result = explorer.launch(explorer.start)
    assert result.summary["exit_velocity_m_s"] == exit_velocity()
    assert explorer.start["cylinder.pressure"] == "2 MPa"  # as the preset gives it
    assert explorer.start["valve.discharge_coefficient"] == "0.62"
    assert explorer.start["valve.closing_time"] == ""  # not set: its default


def test_fields_have_units_kinds_and_ranges(explorer):
    fields = {f.key: f for group in explorer.fields.values() for f in group}
    assert fields["cylinder.pressure"].unit == "Pa" and fields["cylinder.pressure"].kind == "number"
    assert fields["cylinder.pressure"].bounds == (1.5e6, 3.0e6)  # the preset's [optimize.variables]
    assert fields["cylinder.gas"].kind == "choice" and "carbon_dioxide" in fields["cylinder.gas"].choices
    assert fields["robot.tail_seal"].kind == "switch"
    assert fields["environment.ahead_model"].choices == ("column", "ambient", "gas_dynamic")
    assert fields["valve.table"].kind == "text"
    low, high = fields["tube.length"].bounds
    assert low < BASE.tube.length < high


def test_a_field_in_the_configs_grammar_gives_that_configs_launch(explorer):
    values = {**explorer.start, "cylinder.pressure": "19 barg", "robot.tail_seal": "true"}
    _, result = explorer.launch(values)
    expected = exit_velocity("cylinder.pressure='19 barg'", "robot.tail_seal=true")
    assert result.summary["exit_velocity_m_s"] == pytest.approx(expected, rel=1e-12)


def test_each_bad_field_gets_the_configs_own_error(explorer):
    values = {**explorer.start, "cylinder.pressure": "19 bananas", "robot.diameter": "0.2 m"}
    built = explorer.build(values)
    assert built.config is None
    assert built.errors["cylinder.pressure"].startswith("cylinder.pressure: cannot read '19 bananas'")
    assert built.errors["robot.diameter"].startswith("robot.diameter: must be at most tube.diameter")
    assert set(built.errors) == {"cylinder.pressure", "robot.diameter"}
    with pytest.raises(ConfigError, match="not a key the explorer sets"):
        design.data_of(BASE, {"optimize.objective": "x"})


def test_texts_parse_as_the_config_reads_them():
    assert parse_text("2e6") == 2e6 and parse_text("true") is True and parse_text("  ") is None
    assert parse_text("19 barg") == "19 barg" and parse_text("[[0.0, 0.0], [0.02, 1.0]]") == [
        [0.0, 0.0],
        [0.02, 1.0],
    ]
    assert parse_text('"air"') == "air" and parse_text("air") == "air"


def test_the_exported_toml_re_simulates_to_the_same_figures(explorer, tmp_path):
    values = {**explorer.start, "cylinder.pressure": "2.2 MPa", "valve.opening_time": "15 ms"}
    built, result = explorer.launch(values)
    path = tmp_path / "design.toml"
    path.write_text(to_toml(built.config))
    assert tomllib.loads(path.read_text())["valve"]["opening_time"] == "15 ms"  # as typed
    again = pneulaunch.simulate(pneulaunch.load_config(path))
    for key in ("exit_velocity_m_s", "exit_time_s", "peak_acceleration_m_s2", "gas_used_kg"):
        assert again.summary[key] == result.summary[key], key


def test_a_sweep_marks_the_designs_that_do_not_leave_or_peak_inside(explorer):
    """In the preset's 0.8 m tube the lowest pressures' velocities peak inside it (the reference
    launch says so too); in a 5 m tube with a small valve the lowest ones do not leave."""
    grid, batch = explorer.sweep(explorer.start, "cylinder.pressure", points=12)
    assert len(grid) == 12 and grid[0] == 1.5e6 and grid[-1] == 3.0e6
    fig = sweep_figure("cylinder.pressure", "Pa", grid, batch, 2.0e6)
    marks = {trace.name: list(trace.x) for trace in fig.data}
    inside = marks["velocity peaks inside the tube"]
    assert 0 < len(inside) < 12 and "does not leave the tube" not in marks
    for pressure, peaks in ((inside[0], True), (float(grid[-1]) / 1e6, False)):
        launch = pneulaunch.simulate(
            explorer.build({**explorer.start, "cylinder.pressure": f"{pressure} MPa"}).config
        )
        assert (
            launch.summary["peak_velocity_m_s"] > launch.summary["exit_velocity_m_s"] * (1 + 1e-6)
        ) is peaks
    assert fig.layout.shapes[0].x0 == pytest.approx(2.0)  # the current design, in MPa
    values = {**explorer.start, "tube.length": "5 m", "valve.area": "5e-5 m^2"}
    grid, batch = explorer.sweep(values, "cylinder.pressure", points=12)
    single = pneulaunch.simulate(
        explorer.build({**values, "cylinder.pressure": f"{float(grid[-1])!r} Pa"}).config
    )
    assert batch.exit_velocity_m_s[-1] == pytest.approx(single.summary["exit_velocity_m_s"], rel=1e-5)
    stalled = int(np.sum(batch.outcome != "exited"))
    fig = sweep_figure("cylinder.pressure", "Pa", grid, batch, 2.0e6)
    assert stalled > 0 and len(next(t for t in fig.data if t.name == "does not leave the tube").x) == stalled
    with pytest.raises(ConfigError, match="not a numeric key"):
        explorer.sweep(values, "cylinder.gas")


def test_a_map_of_two_keys_is_each_designs_launch(explorer):
    """A 5 m tube: small valves at low pressure stall in it, larger ones peak inside it."""
    values = {**explorer.start, "tube.length": "5 m"}
    first, second, batch = explorer.map(values, "cylinder.pressure", "valve.area", points=5)
    assert len(batch.outcome) == 25 and first[0] == 1.5e6 and first[-1] == 3.0e6
    corner = {
        **values,
        "cylinder.pressure": f"{float(first[4])!r} Pa",
        "valve.area": f"{float(second[1])!r} m^2",
    }
    single = pneulaunch.simulate(explorer.build(corner).config)
    assert single.outcome == "exited"
    assert batch.exit_velocity_m_s[4 * 5 + 1] == pytest.approx(single.summary["exit_velocity_m_s"], rel=1e-5)
    fig = map_figure(("cylinder.pressure", "valve.area"), ("Pa", "m^2"), (first, second), batch, (2e6, 1e-4))
    heat = fig.data[0]
    assert (
        heat.x[4] == pytest.approx(3.0) and heat.z[1][4] == batch.exit_velocity_m_s[4 * 5 + 1]
    )  # MPa; z[y][x]
    stalled = batch.outcome != "exited"
    assert np.isnan(np.asarray(heat.z, dtype=float).T.ravel()[stalled]).all()
    marks = {t.name: len(t.x) for t in fig.data[1:]}
    assert marks["does not leave the tube"] == int(stalled.sum()) > 0
    assert 0 < marks["velocity peaks inside the tube"] < 25 - int(stalled.sum()) + 1
    assert fig.data[-1].name == "current design" and fig.data[-1].x[0] == pytest.approx(2.0)
    assert fig.layout.xaxis.title.text == "cylinder.pressure [MPa abs]"
    with pytest.raises(ConfigError, match="other than"):
        explorer.map(values, "valve.area", "valve.area")


def test_a_superseded_run_stops_and_frees_the_solver(explorer):
    """A page's newer change stops its older run, running or waiting (Explorer.ticket)."""
    values = {**explorer.start, "cylinder.volume": "29 L"}
    asked = []

    def newer_after_twenty() -> bool:
        asked.append(1)
        return len(asked) > 20

    before = explorer.superseded
    with pytest.raises(CancelledError):
        explorer.launch(values, newer_after_twenty)
    assert len(asked) == 21 and explorer.superseded == before + 1
    _, result = explorer.launch(values)  # not kept as a launch: it runs whole now
    assert result.summary["exit_velocity_m_s"] == exit_velocity("cylinder.volume='29 L'")

    from concurrent.futures import ThreadPoolExecutor

    first = explorer.ticket("page a")
    with ThreadPoolExecutor(1) as pool, explorer.solving:  # the solver busy with another run
        waiting = pool.submit(explorer.launch, {**explorer.start, "cylinder.volume": "31 L"}, first)
        second = explorer.ticket("page a")  # the page's newer change
        other = explorer.ticket("page b")
    with pytest.raises(CancelledError, match="superseded before it started"):
        waiting.result()
    assert first() and not second() and not other()  # pages are their own
    assert explorer.superseded == before + 2


def test_a_superseded_run_updates_nothing_on_the_page(explorer, monkeypatch):
    """The page's callback: a run stopped by a newer change raises Dash's PreventUpdate (the
    page keeps what it shows); a run that ends draws the figure, the summary and the pins."""
    from dash.exceptions import PreventUpdate

    from pneulaunch.explore import app

    figure, summary, pinned = app._drawn(explorer, explorer.start, [], "page c")
    assert len(figure["data"]) == 6 and "exit-velocity" in str(summary) and "none yet" in str(pinned)

    def superseded(values, cancelled=None):
        raise CancelledError("superseded before it started")

    monkeypatch.setattr(explorer, "launch", superseded)
    with pytest.raises(PreventUpdate):
        app._drawn(explorer, explorer.start, [], "page c")


def test_launches_from_many_threads_are_each_designs_own(explorer):
    """The server answers browsers in threads: four designs launched at once give what each
    gives alone."""
    from concurrent.futures import ThreadPoolExecutor

    designs = [{**explorer.start, "cylinder.volume": f"{v} L"} for v in (21, 23, 27, 33)]
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda values: explorer.launch(values)[1], designs))
    for values, result in zip(designs, results, strict=True):
        alone = exit_velocity(f"cylinder.volume='{values['cylinder.volume']}'")
        assert result.summary["exit_velocity_m_s"] == alone


def test_the_command_refuses_a_port_it_cannot_have():
    """A port out of range is refused by the option; a port in use in one line, no traceback."""
    out_of_range = subprocess.run(
        [sys.executable, "-m", "pneulaunch", "explore", "--port", "70000"], capture_output=True, text=True
    )
    assert out_of_range.returncode == 2 and "65535" in out_of_range.stderr
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        in_use = subprocess.run(
            [sys.executable, "-m", "pneulaunch", "explore", "--port", str(port)],
            capture_output=True,
            text=True,
        )
    assert in_use.returncode != 0 and "Traceback" not in in_use.stderr
    assert f"--port {port}: cannot serve there" in in_use.stderr


# --- in the browser --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def url():
    running = server(BASE, "127.0.0.1", 0)
    thread = threading.Thread(target=running.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{running.port}/"
    running.shutdown()


@pytest.fixture(scope="module")
def browser():
    pytest.importorskip("playwright")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        launched = p.chromium.launch(executable_path=chromium(), headless=True, args=CHROMIUM_ARGS)
        yield launched
        launched.close()


def open_page(browser, url, seen=None):
    """A fresh browser context on the explorer, logging console errors and outside requests."""
    context = browser.new_context(viewport={"width": 1400, "height": 1000}, accept_downloads=True)
    page = context.new_page()
    if seen is not None:
        page.on("console", lambda m: seen["errors"].append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: seen["errors"].append(str(e)))
        page.on(
            "request",
            lambda r: seen["outside"].append(r.url) if not r.url.startswith((url, "data:")) else None,
        )
    page.goto(url, wait_until="networkidle")
    page.wait_for_selector("#exit-velocity", timeout=120_000)
    return page


def shown_velocity(page) -> float:
    return float(page.get_attribute("#exit-velocity", "data-value"))


def type_into(page, key: str, text: str, valid: bool = True) -> None:
    """Type ``text`` into the field of ``key`` and wait until the page has taken it: a valid
    value redrawn (the exit velocity changed, the field's error gone), an invalid one's error
    shown (it quotes the text)."""
    before = page.get_attribute("#exit-velocity", "data-value")
    box = page.locator(f'[id=\'{{"key":"{key}","type":"field"}}\']')
    box.fill(text)
    box.press("Enter")
    page.wait_for_function(
        """([key, before, text, valid]) => {
            const error = document.querySelector(`[id='{"key":"${key}","type":"error"}']`).innerText;
            const shown = document.querySelector('#exit-velocity').dataset.value;
            return valid ? shown !== before && error === '' : error.includes(text);
        }""",
        arg=[key, before, text, valid],
        timeout=60_000,
    )


def test_the_page_loads_offline_and_follows_an_input(browser, url):
    seen = {"errors": [], "outside": []}
    page = open_page(browser, url, seen)
    assert shown_velocity(page) == exit_velocity()
    type_into(page, "cylinder.pressure", "19 barg")
    assert shown_velocity(page) == pytest.approx(exit_velocity("cylinder.pressure='19 barg'"), rel=1e-9)
    assert seen == {"errors": [], "outside": []}
    page.context.close()


def test_an_invalid_value_shows_its_error_and_the_next_valid_one_works(browser, url):
    page = open_page(browser, url)
    type_into(page, "cylinder.volume", "30 bananas", valid=False)
    error = page.inner_text('[id=\'{"key":"cylinder.volume","type":"error"}\']')
    assert error.startswith("cylinder.volume: cannot read '30 bananas'")
    assert shown_velocity(page) == exit_velocity()  # the last valid design stays drawn
    type_into(page, "cylinder.volume", "25 L")
    assert shown_velocity(page) == pytest.approx(exit_velocity("cylinder.volume='25 L'"), rel=1e-9)
    assert page.inner_text('[id=\'{"key":"cylinder.volume","type":"error"}\']') == ""
    page.context.close()


def test_pin_compare_and_download(browser, url, tmp_path):
    page = open_page(browser, url)
    page.click("#pin")
    type_into(page, "valve.opening_time", "10 ms")
    page.wait_for_selector("#pinned-table")
    table = page.inner_text("#pinned-table")
    assert "pin 1" in table and "valve.opening_time = 0.02 s" in table
    assert page.locator("#launch .scatterlayer .trace").count() == 12  # 6 panels, 2 designs
    with page.expect_download() as download:
        page.click("#download-toml")
    path = tmp_path / "design.toml"
    download.value.save_as(path)
    again = pneulaunch.simulate(pneulaunch.load_config(path))
    assert again.summary["exit_velocity_m_s"] == shown_velocity(page)
    with page.expect_download(timeout=120_000) as download:
        page.click("#download-report")
    report = tmp_path / "report.html"
    download.value.save_as(report)
    html = report.read_text()
    assert html.startswith("<!DOCTYPE html>") and "10 ms" in html
    page.context.close()


def test_two_browsers_do_not_see_each_others_designs(browser, url):
    first = open_page(browser, url)
    second = open_page(browser, url)
    type_into(first, "tube.length", "1.2 m")
    mine = shown_velocity(first)
    assert shown_velocity(second) == exit_velocity()
    second.reload(wait_until="networkidle")
    second.wait_for_selector("#exit-velocity")
    assert shown_velocity(second) == exit_velocity()
    type_into(second, "robot.mass", "40 kg")
    assert shown_velocity(first) == mine
    assert first.input_value('[id=\'{"key":"tube.length","type":"field"}\']') == "1.2 m"
    assert second.input_value('[id=\'{"key":"tube.length","type":"field"}\']') == "800 mm"
    first.context.close()
    second.context.close()


def test_a_slider_and_its_field_follow_each_other(browser, url):
    page = open_page(browser, url)
    slider = page.locator('[id=\'{"key":"cylinder.pressure","type":"slider"}\'] [role=slider]').first
    assert float(slider.get_attribute("aria-valuenow")) == 2.0e6
    type_into(page, "cylinder.pressure", "2.5 MPa")
    page.wait_for_function(
        "(s) => s.getAttribute('aria-valuenow') === '2500000'", arg=slider.element_handle()
    )
    box = '[id=\'{"key":"cylinder.pressure","type":"field"}\']'
    assert page.input_value(box) == "2.5 MPa"  # as typed: the slider did not rewrite it
    slider.focus()
    page.keyboard.press("ArrowRight")  # one step of the keyboard's
    page.wait_for_function(
        "(s) => s.getAttribute('aria-valuenow') !== '2500000'", arg=slider.element_handle()
    )
    moved = float(slider.get_attribute("aria-valuenow"))
    assert 2.5e6 < moved < 2.6e6
    page.wait_for_function(f"() => document.querySelector(`{box}`).value === '{moved:.6g} Pa'")
    page.wait_for_function(
        "(v) => document.querySelector('#exit-velocity').dataset.value !== v",
        arg=repr(exit_velocity("cylinder.pressure='2.5 MPa'")),
    )
    assert shown_velocity(page) == pytest.approx(exit_velocity(f"cylinder.pressure={moved!r}"), rel=1e-9)
    page.context.close()


def test_a_map_of_two_keys_in_the_page(browser, url, tmp_path):
    page = open_page(browser, url)
    page.click("#sweep-other")
    page.keyboard.type("valve.area")
    page.keyboard.press("Enter")
    page.click("#sweep-run")
    # a fresh machine compiles the parallel kernel here (441 designs): minutes under load
    page.wait_for_selector("#sweep .heatmaplayer image", timeout=900_000)
    assert page.inner_text("#sweep-error") == ""
    page.locator("#sweep").screenshot(path=tmp_path / "map.png")
    assert page.text_content("#sweep .ytitle") == "valve.area [mm^2]"  # shown as the CLI shows areas
    page.locator("#sweep").screenshot(path=tmp_path / "map.png")
    page.context.close()


def test_the_page_launches_on_the_compiled_model_once_it_is_ready():
    """Explorer.warm: the part set's compiled model is made in a thread while launches run the
    Python functions; once ready, launches use it, with the figures ``simulate`` gives."""
    import time

    mine = Explorer(BASE)
    values = {**mine.start, "cylinder.volume": "26 L"}
    assert mine.launch(values)[1].solver["model_code"] == "python"  # the first: not ready yet
    for _ in range(1200):
        if mine.warm(BASE):
            break
        time.sleep(0.5)
    assert mine.warm(BASE)
    _, result = mine.launch({**values, "cylinder.volume": "27 L"})
    assert result.solver["model_code"] == "compiled"
    assert result.summary["exit_velocity_m_s"] == exit_velocity("cylinder.volume='27 L'")
