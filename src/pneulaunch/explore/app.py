"""The explorer's page and its callbacks (Plotly Dash).

Why Dash: its callbacks are functions of what the browser sends, so the server holds no session
(each browser's design lives in its own page, in a ``dcc.Store``) and can run nothing but these
functions on config values; it serves every script and style from the installed packages
(``serve_locally``), nothing from the internet; and its Plotly figures zoom and hover as a
designer expects. Panel (HoloViz) would do as well, with a server session per browser; Dash's
stateless callbacks make the isolation of two browsers a property of the design, not of care.
"""

from __future__ import annotations

from typing import Any

from pneulaunch.explore.design import TITLES, Explorer, Field, to_toml
from pneulaunch.explore.figures import G0, launch_figure, map_figure, sweep_figure

# The summary's rows: (summary key, label, SI unit)
SUMMARY_ROWS = (
    ("exit_velocity_m_s", "exit velocity", "m/s"),
    ("exit_time_s", "exit time", "s"),
    ("peak_acceleration_m_s2", "peak acceleration", "m/s^2"),
    ("peak_tube_pressure_pa", "peak tube pressure", "Pa"),
    ("initial_cylinder_pressure_pa", "cylinder pressure at start", "Pa"),
    ("cylinder_pressure_at_exit_pa", "cylinder pressure at exit", "Pa"),
    ("peak_tube_temperature_k", "peak tube gas temperature", "K"),
    ("gas_used_kg", "gas used", "kg"),
    ("muzzle_energy_j", "muzzle energy", "J"),
    ("efficiency_of_stored_energy", "efficiency of the stored energy", "-"),
    ("efficiency_of_valve_enthalpy", "efficiency of the valve's enthalpy", "-"),
)
STYLE = {"fontFamily": "system-ui, sans-serif", "fontSize": "14px"}


def make_app(explorer: Explorer) -> Any:
    """The Dash application of ``explorer``'s base config."""
    import dash

    app = dash.Dash(__name__, title="pneulaunch explore", serve_locally=True, update_title=None)
    page = _layout(explorer)
    app.layout = lambda: _with_page(page)  # a function: Dash calls it for each page it serves
    _callbacks(app, explorer)
    return app


def _number(value: Any, unit: str) -> str:
    """A figure with its unit, as the page shows it (pressures in MPa)."""
    from pneulaunch.units import shown_unit

    if value is None or value != value:
        return "-"
    shown, factor, offset = shown_unit(unit, "si")
    return f"{value * factor + offset:.5g} {shown}".replace(" -", "")


def _field(field: Field, value: str, si_value: Any) -> Any:
    from dash import dcc, html

    name = field.key.split(".", 1)[1].replace("_", " ")
    text = f"{name} [{field.unit}]" if field.unit != "-" else name
    label = html.Label(text, title=field.description, style={"display": "block", "fontWeight": "500"})
    ident = {"type": "field", "key": field.key}
    if field.kind in ("choice", "switch"):
        options = list(field.choices) if field.kind == "choice" else ["true", "false"]
        control = dcc.Dropdown(
            options=[{"label": o, "value": o} for o in options] + [{"label": "(default)", "value": ""}],
            value=value,
            id=ident,
            clearable=False,
            style={"minWidth": "10em"},
        )
    else:
        control = dcc.Input(id=ident, value=value, type="text", debounce=True, style={"width": "11em"})
    parts = [label, control]
    if field.bounds is not None:
        low, high = field.bounds
        parts.append(
            dcc.Slider(
                low,
                high,
                value=si_value if isinstance(si_value, int | float) else None,
                id={"type": "slider", "key": field.key},
                step=(high - low) / 200.0,
                marks=None,
                updatemode="mouseup",
                allow_direct_input=False,
                tooltip=None,
            )
        )
    parts.append(html.Div(id={"type": "error", "key": field.key}, className="error", style={"color": "#b00"}))
    return html.Div(parts, className="field", style={"marginBottom": "6px"})


def _layout(explorer: Explorer) -> Any:
    from dash import dcc, html

    groups = [
        html.Details(
            [html.Summary(TITLES.get(table, table))]
            + [_field(field, explorer.start[field.key], explorer.value(field.key)) for field in fields],
            open=table in ("cylinder", "valve", "tube", "robot"),
        )
        for table, fields in explorer.fields.items()
    ]
    numeric = [f.key for group in explorer.fields.values() for f in group if f.bounds is not None]
    buttons = html.Div(
        [
            html.Button("Pin this design", id="pin"),
            html.Button("Download TOML", id="download-toml"),
            html.Button("Download report", id="download-report"),
            dcc.Download(id="toml"),
            dcc.Download(id="report"),
        ],
        style={"display": "flex", "gap": "8px", "margin": "8px 0"},
    )
    results = [
        buttons,
        html.Div(id="design-error", style={"color": "#b00"}),
        dcc.Loading(  # shown only for a launch that takes longer than the page's redraw
            [html.Div(id="summary"), dcc.Graph(id="launch", config={"displaylogo": False})],
            type="dot",
            delay_show=250,
        ),
        html.H3("Pinned designs"),
        html.Div(id="pinned"),
        html.H3("Around the design"),
        html.Div(
            [
                dcc.Dropdown(numeric, numeric[0] if numeric else None, id="sweep-key", clearable=False),
                dcc.Dropdown(
                    [{"label": "(none: a 1-D sweep)", "value": ""}]
                    + [{"label": k, "value": k} for k in numeric],
                    "",
                    id="sweep-other",
                    clearable=False,
                ),
                html.Button("Sweep", id="sweep-run"),
            ],
            style={"display": "grid", "gridTemplateColumns": "20em 20em auto", "gap": "8px"},
        ),
        html.Div(id="sweep-error", style={"color": "#b00"}),
        dcc.Loading(dcc.Graph(id="sweep", figure=_placeholder(), config={"displaylogo": False}), type="dot"),
    ]
    return html.Div(
        [
            html.H2(f"pneulaunch explore: {explorer.base.name}"),
            html.Div(
                [html.Div(groups, style={"overflowY": "auto", "maxHeight": "92vh"}), html.Div(results)],
                style={"display": "grid", "gridTemplateColumns": "minmax(20em, 26em) 1fr", "gap": "16px"},
            ),
            dcc.Store(id="design", data=explorer.start),
            dcc.Store(id="pins", data=[]),
        ],
        style=STYLE,
    )


def _with_page(layout: Any) -> Any:
    """The page ``layout`` with a name of its own (``page``): the server stops a page's run
    that a newer change of the same page has superseded (:meth:`Explorer.ticket`)."""
    import uuid

    from dash import dcc, html

    return html.Div([layout, dcc.Store(id="page", data=uuid.uuid4().hex)])


def _placeholder() -> Any:
    """The sweep's plot before the first sweep."""
    import plotly.graph_objects as go

    fig = go.Figure()
    fig.add_annotation(
        text="choose a key (and a second one for a map) and press Sweep: "
        "50 designs, or a map of 21 x 21, on the batch solver",
        showarrow=False,
    )
    fig.update_layout(height=200, xaxis={"visible": False}, yaxis={"visible": False})
    return fig


def _summary(result: Any) -> Any:
    """The launch's figures, warnings and events."""
    from dash import html

    s = result.summary
    rows = [html.Tr([html.Td("outcome"), html.Td(str(s["outcome"]), id="outcome")])]
    for key, label, unit in SUMMARY_ROWS:
        value = s.get(key)
        cell = html.Td(_number(value, unit), **{"data-value": repr(value)})
        if key == "exit_velocity_m_s":
            cell.id = "exit-velocity"
        rows.append(html.Tr([html.Td(label), cell]))
        if key == "peak_acceleration_m_s2" and value is not None:
            rows.append(html.Tr([html.Td("peak acceleration in g"), html.Td(f"{value / G0:.4g} g")]))
    if s.get("reason"):
        rows.append(html.Tr([html.Td("reason"), html.Td(str(s["reason"]))]))
    events = ", ".join(f"{e.name} at {e.time * 1e3:.4g} ms" for e in result.events)
    notes = [html.Li(w) for w in result.warnings]
    return html.Div(
        [
            html.Table(rows, style={"borderSpacing": "12px 2px"}),
            html.P(f"events: {events}"),
            html.Ul(notes, id="warnings", style={"color": "#a60"}) if notes else None,
        ]
    )


def _differences(explorer: Explorer, current: dict[str, str], pins: list[dict[str, Any]]) -> Any:
    """The pinned designs' inputs that differ from the current one, and their exit figures."""
    from dash import html

    if not pins:
        return html.P("none yet: pin the current design to compare others with it")
    header = html.Tr([html.Th(h) for h in ("design", "differs in", "exit velocity", "exit time")])
    rows = [header]
    for pin in pins:
        _, result = explorer.launch(pin["values"])
        changed = [f"{k} = {v}" for k, v in pin["values"].items() if current.get(k) != v]
        s = result.summary if result is not None else {}
        rows.append(
            html.Tr(
                [
                    html.Td(pin["label"]),
                    html.Td("; ".join(changed) or "(the same)"),
                    html.Td(_number(s.get("exit_velocity_m_s"), "m/s")),
                    html.Td(_number(s.get("exit_time_s"), "s")),
                ]
            )
        )
    return html.Table(rows, id="pinned-table", style={"borderSpacing": "12px 2px"})


def _callbacks(app: Any, explorer: Explorer) -> None:
    units = {f.key: f.unit for group in explorer.fields.values() for f in group}
    _design_callbacks(app, explorer, units)
    _launch_callbacks(app, explorer)
    _download_callbacks(app, explorer)
    _sweep_callbacks(app, explorer, units)


def _design_callbacks(app: Any, explorer: Explorer, units: dict[str, str]) -> None:
    """The fields into the design (each field's error beside it), the sliders into the fields."""
    from dash import ALL, MATCH, Input, Output, State, ctx, no_update

    @app.callback(
        Output("design", "data"),
        Output({"type": "error", "key": ALL}, "children"),
        Output("design-error", "children"),
        Output({"type": "slider", "key": ALL}, "value"),
        Input({"type": "field", "key": ALL}, "value"),
        State({"type": "slider", "key": ALL}, "value"),
        State({"type": "error", "key": ALL}, "children"),
    )
    def collect(texts: list[Any], shown: list[Any], showing: list[Any]) -> Any:
        keys = [item["id"]["key"] for item in ctx.inputs_list[0]]
        values = {key: "" if text is None else str(text) for key, text in zip(keys, texts, strict=True)}
        built = explorer.build(values)
        # only the errors and sliders that change are sent: the page redraws what it is sent
        # (every error sent again cost the page's redraw about 40 ms here)
        errors = [
            no_update if (was or "") == (now := built.errors.get(key, "")) else now
            for key, was in zip(keys, showing, strict=True)
        ]
        sliders = [item["id"]["key"] for item in ctx.states_list[0]]
        moved = [
            _slider_value(explorer, built.config, key, now) for key, now in zip(sliders, shown, strict=True)
        ]
        return (values if built.config is not None else no_update), errors, built.error, moved

    @app.callback(
        Output({"type": "field", "key": MATCH}, "value"),
        Input({"type": "slider", "key": MATCH}, "value"),
        State({"type": "field", "key": MATCH}, "value"),
        prevent_initial_call=True,
    )
    def slide(value: float | None, text: str | None) -> Any:
        key = ctx.triggered_id["key"]
        if value is None or _same(explorer.quantity(key, text or ""), value):
            return no_update  # the field put the slider there: leave the field as typed
        unit = units[key]
        return f"{value:.6g}" + ("" if unit == "-" else f" {unit}")


def _same(a: float | None, b: float | None) -> bool:
    return a is not None and b is not None and abs(a - b) <= 1e-9 * max(abs(a), abs(b), 1e-300)


def _slider_value(explorer: Explorer, config: Any, key: str, shown: Any) -> Any:
    """Where a slider goes after its field changed: the design's value, unless it is there."""
    from dash import no_update

    value = None if config is None else explorer.value(key, config)
    if not isinstance(value, int | float) or _same(value, shown):
        return no_update
    return value


def _launch_callbacks(app: Any, explorer: Explorer) -> None:
    """The design and the pinned ones into the plots, the summary and the table of differences."""
    from dash import Input, Output, State

    @app.callback(
        Output("launch", "figure"),
        Output("summary", "children"),
        Output("pinned", "children"),
        Input("design", "data"),
        Input("pins", "data"),
        State("page", "data"),
    )
    def draw(values: dict[str, str], pins: list[dict[str, Any]], page: str) -> Any:
        return _drawn(explorer, values, pins, page)

    @app.callback(
        Output("pins", "data"),
        Input("pin", "n_clicks"),
        State("design", "data"),
        State("pins", "data"),
        prevent_initial_call=True,
    )
    def pin(_: int, values: dict[str, str], pins: list[dict[str, Any]]) -> Any:
        return [*pins, {"label": f"pin {len(pins) + 1}", "values": values}]


def _drawn(
    explorer: Explorer, values: dict[str, str], pins: list[dict[str, Any]], page: str
) -> tuple[Any, ...]:
    """The launch figure, the summary and the table of differences of a design and the pinned
    ones; a run superseded by a newer change of the same page updates nothing."""
    from dash.exceptions import PreventUpdate

    from pneulaunch.errors import CancelledError

    cancelled = explorer.ticket(page)  # a newer change of this page stops this run
    try:
        _, result = explorer.launch(values, cancelled)
        launches = [("current", result)]
        for pin in pins:
            pinned = explorer.launch(pin["values"], cancelled)[1]
            if pinned is not None:
                launches.append((pin["label"], pinned))
    except CancelledError:
        raise PreventUpdate from None  # the page keeps what it shows until the newer run
    return launch_figure(launches), _summary(result), _differences(explorer, values, pins)


def _report_html(config: Any) -> str:
    from pneulaunch.studies.report import report

    return report(config).html


# The downloads: (button, dcc.Download, the file's text of a config, its suffix)
DOWNLOADS = (("download-toml", "toml", to_toml, "toml"), ("download-report", "report", _report_html, "html"))


def _download_callbacks(app: Any, explorer: Explorer) -> None:
    """The design as a TOML and as an HTML report."""
    from dash import Input, Output, State, dcc

    for button, target, text_of, suffix in DOWNLOADS:

        def download(_: int, values: dict[str, str], text_of: Any = text_of, suffix: str = suffix) -> Any:
            config = explorer.build(values).config
            with explorer.solving:  # the report launches the design (Explorer.launch says why)
                text = text_of(config)
            return dcc.send_string(text, f"{config.name}.{suffix}")

        app.callback(
            Output(target, "data"),
            Input(button, "n_clicks"),
            State("design", "data"),
            prevent_initial_call=True,
        )(download)


def _sweep_callbacks(app: Any, explorer: Explorer, units: dict[str, str]) -> None:
    """A 1-D sweep of a key around the design, or a 2-D map of two."""
    from dash import Input, Output, State, no_update

    @app.callback(
        Output("sweep", "figure"),
        Output("sweep-error", "children"),
        Input("sweep-run", "n_clicks"),
        State("sweep-key", "value"),
        State("sweep-other", "value"),
        State("design", "data"),
        prevent_initial_call=True,
    )
    def sweep(_: int, key: str, other: str, values: dict[str, str]) -> Any:
        from pneulaunch.errors import ConfigError

        try:
            if other:
                first, second, batch = explorer.map(values, key, other)
            else:
                grid, batch = explorer.sweep(values, key)
        except ConfigError as error:
            return no_update, str(error)
        config = explorer.build(values).config
        if other:
            current = (explorer.value(key, config), explorer.value(other, config))
            return map_figure((key, other), (units[key], units[other]), (first, second), batch, current), ""
        return sweep_figure(key, units[key], grid, batch, explorer.value(key, config)), ""
