"""How long the explorer takes from a changed input to the redrawn page (issue 26: 150 ms for a
water launch of the presets on the project's machine), in Debian's Chromium driven by Playwright.

A server of the explorer runs in this process; a page types a new cylinder pressure (a design
the server has not launched yet: no cache) and waits until the exit velocity shown has changed
and the plots have been redrawn (two animation frames after the update). The median of
``--changes`` such changes is reported for each preset, with the launch's own share
(``simulate()`` of the same design, timed apart).

Run:
    .venv/bin/python benchmarks/bench_explore.py                 # minirobot and minirobot-preopt
    .venv/bin/python benchmarks/bench_explore.py --changes 40 --json results/explore.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "studies"))
from browser import CHROMIUM_ARGS, chromium

import pneulaunch
from pneulaunch.explore import server

WAIT = """([before]) => new Promise(done => {
    const check = () => {
        const shown = document.querySelector('#exit-velocity');
        if (shown && shown.dataset.value !== before && !document.querySelector('[data-dash-is-loading]')) {
            requestAnimationFrame(() => requestAnimationFrame(() => done(true)));
        } else { requestAnimationFrame(check); }
    };
    check();
})"""


def measure(preset: str, changes: int) -> dict[str, float]:
    from playwright.sync_api import sync_playwright

    config = pneulaunch.load_config(preset=preset)
    running = server(config, "127.0.0.1", 0)
    threading.Thread(target=running.serve_forever, daemon=True).start()
    url = f"http://127.0.0.1:{running.port}/"
    pressures = [1.6e6 + 1e4 * k + 137.0 for k in range(changes + 2)]  # never launched before
    redraws, launches = [], []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium(), headless=True, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.goto(url, wait_until="networkidle")
        page.wait_for_selector("#exit-velocity")
        box = page.locator('[id=\'{"key":"cylinder.pressure","type":"field"}\']')
        for k, pressure in enumerate(pressures):
            before = page.get_attribute("#exit-velocity", "data-value")
            box.fill(f"{pressure!r} Pa")
            start = time.perf_counter()
            box.press("Enter")
            page.evaluate(WAIT, [before])
            if k >= 2:  # the first two warm the callbacks and plotly's imports
                redraws.append(time.perf_counter() - start)
        browser.close()
    running.shutdown()
    for pressure in pressures[2:]:
        design = pneulaunch.load_config(preset=preset, overrides=[f"cylinder.pressure={pressure!r}"])
        start = time.perf_counter()
        pneulaunch.simulate(design)
        launches.append(time.perf_counter() - start)
    return {
        "change_to_redraw_ms": 1e3 * statistics.median(redraws),
        "simulate_ms": 1e3 * statistics.median(launches),
        "changes": len(redraws),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--presets", default="minirobot,minirobot-preopt")
    parser.add_argument("--changes", type=int, default=20)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    results = {preset: measure(preset, args.changes) for preset in args.presets.split(",")}
    print("| preset | change to redrawn page (median) | of which simulate() | changes |")
    print("|---|---|---|---|")
    for preset, r in results.items():
        print(
            f"| {preset} | {r['change_to_redraw_ms']:.0f} ms | {r['simulate_ms']:.0f} ms | {r['changes']} |"
        )
    if args.json is not None:
        args.json.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
