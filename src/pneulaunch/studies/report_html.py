"""The design report's building blocks: its style sheet, figures as PNG data URIs, tables and
numbers as a reader wants them (the display units of ``--units``, accelerations also in g,
inputs as the user typed them beside their SI values). :mod:`.report` assembles the page."""

from __future__ import annotations

import base64
import html
import io
import math
from typing import Any

from pneulaunch.config import LaunchConfig
from pneulaunch.keys import given, unit_of

STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       color: #1d2430; line-height: 1.45; }
h1 { border-bottom: 3px solid #2a6db0; padding-bottom: .2em; }
h2 { margin-top: 2em; color: #2a6db0; }
table { border-collapse: collapse; margin: .6em 0 1.2em; font-size: .92em; }
th, td { border: 1px solid #c9d1dc; padding: .25em .6em; }
th { background: #eef3f9; text-align: left; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
td .d { color: #7a8494; font-size: .85em; }
figure { margin: 1em 0; }
figure img { max-width: 100%; border: 1px solid #dde3ea; }
figcaption { font-size: .88em; color: #4a5568; }
.note { background: #fff8e1; border-left: 4px solid #f0b429; padding: .4em .8em; }
.ok { color: #1a7f37; font-weight: 600; } .bad { color: #b7791f; font-weight: 600; }
footer { margin-top: 3em; font-size: .85em; color: #5a6472; }
.grid { display: flex; flex-wrap: wrap; gap: 1.5em; } .grid > div { flex: 1 1 480px; }
"""


def figure_uri(figure: Any, dpi: int = 110) -> str:
    """A matplotlib figure as a PNG data URI (the figure is closed)."""
    import matplotlib.pyplot as plt

    buffer = io.BytesIO()
    try:
        figure.savefig(buffer, format="png", dpi=dpi)
    finally:
        plt.close(figure)
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")


def figure(fig: Any, caption: str) -> str:
    """A figure with its caption, embedded."""
    return (
        f'<figure><img src="{figure_uri(fig)}" alt="{html.escape(caption)}">'
        f"<figcaption>{html.escape(caption)}</figcaption></figure>"
    )


def table(headers: list[str], rows: list[list[str]], numeric: set[int] | None = None) -> str:
    """An HTML table; ``rows`` hold escaped HTML, the columns ``numeric`` (default: all but the
    first) are right-aligned."""
    numeric = numeric if numeric is not None else set(range(1, len(headers)))
    head = "".join(f"<th>{html.escape(h)}</th>" for h in headers)
    body = "".join(
        "<tr>"
        + "".join(f'<td class="n">{c}</td>' if j in numeric else f"<td>{c}</td>" for j, c in enumerate(row))
        + "</tr>"
        for row in rows
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def note(text: str) -> str:
    """A highlighted remark (``text`` is plain)."""
    return f'<p class="note">{html.escape(text)}</p>'


def notes(texts: list[str]) -> str:
    """Several remarks in one highlighted box, one a line ("" for none)."""
    if not texts:
        return ""
    return '<p class="note">' + "<br>".join(html.escape(t) for t in texts) + "</p>"


def number(value: Any, unit: str, units: str) -> tuple[str, str]:
    """(number, unit) of a value in SI ``unit`` shown in the display system ``units``, escaped;
    an acceleration also in g."""
    from pneulaunch.physics.environment import in_g
    from pneulaunch.units import shown_unit

    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-", ""
    if isinstance(value, bool):
        return ("yes" if value else "no"), ""
    if not isinstance(value, int | float):
        return html.escape(str(value)), ""
    if unit in ("-", ""):
        return f"{value:.4g}", "-"
    shown, factor, offset = shown_unit(unit, units)
    text = f"{value * factor + offset:.5g}"
    if unit == "m/s^2":
        text += f" ({in_g(value)})"
    return text, html.escape(shown)


def change(before: Any, after: Any) -> str:
    """The relative change from ``before`` to ``after`` (``"+12.3 %"``), "-" without both."""
    numbers = all(isinstance(v, int | float) and not isinstance(v, bool) for v in (before, after))
    if not numbers or before == 0 or not math.isfinite(before) or not math.isfinite(after):
        return "-"
    return f"{(after - before) / abs(before):+.1%}".replace("%", " %")


# Friendlier units than SI for numbers given bare (or not at all), by SI unit: (unit, factor,
# offset), shown = SI x factor + offset; the display system's own units otherwise.
FRIENDLY = {"rad": ("deg", 180.0 / math.pi, 0.0)}
FRIENDLY_SI = {"K": ("degC", 1.0, -273.15), "m^3": ("L", 1e3, 0.0)}


def as_given(config: LaunchConfig, key: str, value: Any, units: str) -> str:
    """The value of ``key`` as the user typed it (``"8 barg"``, ``"12 deg"``), escaped; a number
    given bare, or a default (marked so), in the units a reader thinks in: degrees, litres,
    degC in SI, the display system's otherwise."""
    from pneulaunch.units import shown_unit

    typed = given(config, key)
    if isinstance(typed, str) or (typed is not None and not isinstance(typed, int | float)):
        return html.escape(str(typed))
    if isinstance(value, bool):
        text = "true" if value else "false"  # as TOML spells them
    elif not isinstance(value, int | float):
        text = html.escape(str(value))
    else:
        unit = unit_of(key)
        friendly = FRIENDLY.get(unit) or (FRIENDLY_SI.get(unit) if units == "si" else None)
        shown, factor, offset = friendly or shown_unit(unit, units)
        text = f"{value * factor + offset:.6g}" + ("" if unit == "-" else f" {html.escape(shown)}")
        if unit == "m/s^2":
            from pneulaunch.physics.environment import in_g

            text += f" ({in_g(value)})"
    if typed is None and config.given:
        source = (
            "from valve.diameter" if key == "valve.area" and given(config, "valve.diameter") else "default"
        )
        text += f' <span class="d">{source}</span>'
    return text


def si_value(key: str, value: Any) -> tuple[str, str]:
    """(number, unit) of a config value in SI, escaped; ("", "") for a word or a list."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return "", ""
    text = f"{value:.6g}"
    if "e+" in text and abs(value) < 1e12:
        text = f"{value:.0f}"  # 2001325 Pa, not 2.00132e+06
    return text, html.escape(unit_of(key))
