"""The ``explore`` command: the design explorer in the browser (:mod:`pneulaunch.explore`)."""

from __future__ import annotations

from typing import Annotated

import typer

from pneulaunch.cli.common import fail, load
from pneulaunch.cli.options import ConfigArg, PresetOpt, SetOpt


def explore(
    config: ConfigArg = None,
    preset: PresetOpt = None,
    set_: SetOpt = None,
    port: Annotated[int, typer.Option(help="the port to serve on (0: a free one)", min=0, max=65535)] = 8050,
    host: Annotated[
        str,
        typer.Option(
            help="the address to serve on; another than 127.0.0.1 opens the explorer to the network"
        ),
    ] = "127.0.0.1",
    open_browser: Annotated[bool, typer.Option("--open", help="open the explorer in a browser")] = False,
) -> None:
    """A design explorer in the browser, live on the model: change the inputs, see the launch."""
    from pneulaunch.explore import serve

    launch = load(config, preset, set_)
    try:
        serve(launch, host, port, open_browser)
    except OSError as error:
        fail(f"--host {host} --port {port}: cannot serve there ({error.strerror or error})")
    except KeyboardInterrupt:
        typer.echo("pneulaunch explore: stopped")
