"""Load a page in headless Chromium (Debian's, driven by Playwright) as a user's browser would:
what it logged, what it fetched, and whether each image drew."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

CHROMIUM_ARGS = [  # what this machine's closed network needs (see the env notes)
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def chromium() -> str:
    """Debian's Chromium, which the README's test command installs."""
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        raise RuntimeError("chromium is not installed: run the README's test command (it installs it)")
    return path


def load(page_path: Path, screenshot: Path | None = None) -> dict[str, Any]:
    """Open ``page_path`` from disk; returns the console errors and page errors, the requests
    that left the page (anything but data: and the file itself), and each image's size as drawn."""
    from playwright.sync_api import sync_playwright

    errors: list[str] = []
    outside: list[str] = []
    url = page_path.resolve().as_uri()
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium(), headless=True, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1200, "height": 900})
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.on(
            "request",
            lambda r: (
                outside.append(r.url) if r.url not in (url,) and not r.url.startswith("data:") else None
            ),
        )
        page.goto(url, wait_until="load")
        images = page.eval_on_selector_all(
            "img",
            "els => els.map(e => ({complete: e.complete, width: e.naturalWidth, height: e.naturalHeight}))",
        )
        title = page.title()
        text = page.inner_text("body")
        if screenshot is not None:
            page.screenshot(path=str(screenshot), full_page=False)
        browser.close()
    return {"errors": errors, "outside": outside, "images": images, "title": title, "text": text}
