"""``pneulaunch explore``: a design explorer in the browser, live on the model (issue 26).

:mod:`~pneulaunch.explore.design` makes the config's keys into fields and a design (the text
typed in each) into a config, a launch, a sweep and a TOML, through the library's public API;
:mod:`~pneulaunch.explore.figures` draws them with Plotly; :mod:`~pneulaunch.explore.app` is
the Dash page and its callbacks. :func:`serve` runs it on a local address (docs/explore.md).
"""

from __future__ import annotations

from typing import Any

from pneulaunch.config import LaunchConfig

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8050


def application(config: LaunchConfig) -> Any:
    """The explorer's Dash application for the base design ``config``."""
    from pneulaunch.errors import require

    require("dash", "pneulaunch explore")
    from pneulaunch.explore.app import make_app
    from pneulaunch.explore.design import Explorer

    return make_app(Explorer(config))


def server(config: LaunchConfig, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT) -> Any:
    """A threaded WSGI server of the explorer on ``host``:``port`` (0: a free port), not yet
    serving: ``server.serve_forever()``, ``server.shutdown()``; ``server.port`` is the port."""
    import logging
    import socket

    from werkzeug.serving import make_server

    logging.getLogger("werkzeug").setLevel(logging.WARNING)  # no line per request in the terminal
    if port:  # werkzeug prints its own advice and exits where the port is taken: say it as an error
        with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET) as probe:
            probe.bind((host, port))  # OSError: taken, or not an address of this machine
    return make_server(host, port, application(config).server, threaded=True)


def serve(
    config: LaunchConfig, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, open_browser: bool = False
) -> None:
    """Serve the explorer until interrupted, printing its address (and opening a browser)."""
    running = server(config, host, port)
    url = f"http://{host}:{running.port}/"
    print(f"pneulaunch explore: {config.name} at {url} (Ctrl+C stops it)", flush=True)
    if open_browser:
        import webbrowser

        webbrowser.open(url)
    try:
        running.serve_forever()
    finally:
        running.server_close()


__all__ = ["application", "serve", "server"]
