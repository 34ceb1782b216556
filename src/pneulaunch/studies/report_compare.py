"""The design report's sections that set the design beside others: other designs
(``--compare``), and measured launches with the model calibrated to them (``--data``)."""

from __future__ import annotations

import html
from typing import Any

from pneulaunch.config import LaunchConfig
from pneulaunch.studies.report_html import as_given, figure, notes, number, table
from pneulaunch.studies.report_sections import figures_table

NOT_COMPARED = ("name", "description", "optimize")  # the labels, and the studies' settings


def labels_of(configs: list[LaunchConfig]) -> list[str]:
    """A label per design: its name, numbered where two share one."""
    names = [c.name for c in configs]
    return [name if names.count(name) == 1 else f"{name} ({k + 1})" for k, name in enumerate(names)]


def _flat(config: LaunchConfig) -> dict[str, Any]:
    """``table.key`` -> SI value of the launcher's tables."""
    return {
        f"{section}.{name}": value
        for section, values in config.to_dict().items()
        if section not in NOT_COMPARED and isinstance(values, dict)
        for name, value in values.items()
    }


def differing_inputs(configs: list[LaunchConfig]) -> list[str]:
    """The config keys whose values are not the same in every design, in table order."""
    flats = [_flat(c) for c in configs]
    keys = list(dict.fromkeys(k for flat in flats for k in flat))
    return [k for k in keys if len({repr(flat.get(k)) for flat in flats}) > 1]


def comparison_section(configs: list[LaunchConfig], results: list[Any], units: str) -> str:
    """Several designs: the inputs where they differ (as given), their launch figures side by
    side (each against the first) and their launches overlaid."""
    from pneulaunch.plotting import plot_comparison

    labels = labels_of(configs)
    keys = differing_inputs(configs)
    rows = []
    for key in keys:
        table_name, _, name = key.partition(".")
        cells = []
        for config in configs:
            value = getattr(getattr(config, table_name), name, None)
            cells.append("-" if value is None else as_given(config, key, value, units))
        rows.append([html.escape(key), *cells])
    inputs = (
        table(["key", *labels], rows, set())
        if rows
        else "<p>The designs have the same inputs (they differ in name only).</p>"
    )
    outcomes = ", ".join(
        f"{html.escape(label)}: {html.escape(r.outcome)}" for label, r in zip(labels, results, strict=True)
    )
    lead = f"<p>{len(configs)} designs; the first is the reference of the changes. Outcomes: {outcomes}.</p>"
    launches = figures_table([r.summary for r in results], labels, units)
    plot = figure(
        plot_comparison([r.histories for r in results], labels, units=units), "the designs' launches overlaid"
    )
    return lead + "<h3>Inputs that differ</h3>" + inputs + "<h3>Launch figures</h3>" + launches + plot


def _extra(value: Any) -> Any:
    """A field of a calibration that may be a method (``at_bound()``) or a value."""
    return value() if callable(value) else value


def calibration_section(calibration: Any, source: str, units: str) -> str:
    """The fitted keys with their 95 % intervals (and their place at a bound, where the
    calibration says it), its warnings, and each series measured against predicted."""
    from pneulaunch.keys import unit_of
    from pneulaunch.plotting import plot_calibration
    from pneulaunch.units import shown_unit

    sides = _extra(getattr(calibration, "at_bound", None)) or {}
    rows = []
    for key, value in calibration.fitted.items():
        shown, factor, _ = shown_unit(unit_of(key), units)
        low, high = calibration.interval_95.get(key, (None, None))
        cells = [f"{v * factor:.5g}" if v is not None else "-" for v in (value, low, high)]
        side = sides.get(key) if isinstance(sides, dict) else None
        rows.append([html.escape(key), *cells, html.escape(shown), html.escape(side or "")])
    fitted = table(["key", "fitted", "95 % low", "95 % high", "unit", "at bound"], rows, {1, 2, 3})
    refits = getattr(calibration, "bootstrap", None)
    lead = (
        f"<p>Fitted to the measured series of {html.escape(source)} by bounded least squares"
        + (f"; 95 % intervals from {refits} bootstrap refits over the shots" if refits else "")
        + ".</p>"
    )
    warnings = notes([str(w) for w in calibration.warnings])
    series = _series_table(calibration.series, units)
    plot = figure(plot_calibration(calibration.series, units=units), "measured against the calibrated model")
    return lead + "<h3>Fitted</h3>" + fitted + warnings + "<h3>Measured and predicted</h3>" + series + plot


SERIES_COLUMNS = (  # (key of a calibration's series, heading, SI unit)
    ("measured_mean_m_s", "measured exit velocity", "m/s"),
    ("measured_std_m_s", "scatter", "m/s"),
    ("predicted_m_s", "predicted exit velocity", "m/s"),
    ("error", "error", "m/s"),
    ("measured_exit_time_s", "measured exit time", "s"),
    ("predicted_exit_time_s", "predicted exit time", "s"),
)


def _series_table(series: list[dict[str, Any]], units: str) -> str:
    """One row a series; any interval a calibration adds to its series (a key holding
    "interval", a [low, high] pair) in a column of its own."""
    known = {key for key, _, _ in SERIES_COLUMNS}
    extra = [
        k
        for k in dict.fromkeys(k for s in series for k in s)
        if k not in known and "interval" in k and all(_pair(s.get(k)) for s in series if s.get(k) is not None)
    ]
    headers = ["series", "trained on", "shots"]
    headers += [f"{what} [{number(1.0, unit, units)[1]}]" for _, what, unit in SERIES_COLUMNS]
    headers += [k.replace("_", " ") for k in extra]
    rows = []
    for s in series:
        cells = [html.escape(str(s["name"])), "yes" if s.get("train") else "no", str(s.get("shots", "-"))]
        cells += [number(s.get(key), unit, units)[0] for key, _, unit in SERIES_COLUMNS]
        for key in extra:
            pair = s.get(key)
            unit = "s" if "time" in key else "m/s"
            cells.append(
                "-" if not _pair(pair) else " – ".join(number(float(v), unit, units)[0] for v in pair)
            )
        rows.append(cells)
    return table(headers, rows, set(range(2, len(headers))))


def _pair(value: Any) -> bool:
    return isinstance(value, list | tuple) and len(value) == 2
