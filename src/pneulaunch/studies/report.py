"""The design report: one self-contained HTML page of a launcher.

It holds the inputs with their units, the launch's summary, events and warnings, its plot and,
when asked, the optimum of ``[optimize]`` (the paper's PSO by default, with its convergence
and the launch it gives against the start) and the Sobol' sensitivity of the launch to the
design variables over their bounds. Every figure is a PNG embedded as a data URI and the style
sheet is inline: the page needs nothing but itself (no scripts, no fonts, no network), so it
can be mailed, archived or opened offline; ``tests/studies/test_report.py`` loads it in
headless Chromium and checks that it shows every figure without a console error.
"""

from __future__ import annotations

import base64
import datetime
import html
import io
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pneulaunch.config import LaunchConfig
from pneulaunch.keys import unit_of

STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       color: #1d2430; line-height: 1.45; }
h1 { border-bottom: 3px solid #2a6db0; padding-bottom: .2em; }
h2 { margin-top: 2em; color: #2a6db0; }
table { border-collapse: collapse; margin: .6em 0 1.2em; font-size: .92em; }
th, td { border: 1px solid #c9d1dc; padding: .25em .6em; }
th { background: #eef3f9; text-align: left; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1em 0; }
figure img { max-width: 100%; border: 1px solid #dde3ea; }
figcaption { font-size: .88em; color: #4a5568; }
.note { background: #fff8e1; border-left: 4px solid #f0b429; padding: .4em .8em; }
.ok { color: #1a7f37; font-weight: 600; } .bad { color: #b7791f; font-weight: 600; }
footer { margin-top: 3em; font-size: .85em; color: #5a6472; }
.grid { display: flex; flex-wrap: wrap; gap: 1.5em; } .grid > div { flex: 1 1 420px; }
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


def _figure(figure: Any, caption: str) -> str:
    return (
        f'<figure><img src="{figure_uri(figure)}" alt="{html.escape(caption)}">'
        f"<figcaption>{html.escape(caption)}</figcaption></figure>"
    )


def _table(headers: list[str], rows: list[list[str]], numeric: set[int] | None = None) -> str:
    numeric = numeric if numeric is not None else set(range(1, len(headers)))
    head = "".join(f"<th>{html.escape(h)}</th>" for h in headers)
    body = "".join(
        "<tr>"
        + "".join(f'<td class="n">{c}</td>' if j in numeric else f"<td>{c}</td>" for j, c in enumerate(row))
        + "</tr>"
        for row in rows
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _number(value: Any, unit: str, units: str) -> tuple[str, str]:
    """A value in SI ``unit`` shown in the display system (escaped)."""
    from pneulaunch.units import shown_unit

    if value is None:
        return "-", ""
    if isinstance(value, bool):
        return ("yes" if value else "no"), ""
    if not isinstance(value, int | float):
        return html.escape(str(value)), ""
    if unit in ("-", ""):
        return f"{value:.4g}", "-"
    shown, factor, offset = shown_unit(unit, units)
    return f"{value * factor + offset:.5g}", html.escape(shown)


def inputs_section(config: LaunchConfig, units: str) -> str:
    """Every launcher table of the config, each value with its unit."""
    parts = []
    for section, values in config.to_dict().items():
        if section in ("optimize", "solver") or not isinstance(values, dict):
            continue
        rows = []
        for name, value in values.items():
            key = f"{section}.{name}"
            unit = unit_of(key)
            if isinstance(value, list):
                shown, shown_unit = html.escape(str(value)), html.escape(unit)
            else:
                shown, shown_unit = _number(value, unit, units)
            rows.append([html.escape(key), shown, shown_unit])
        parts.append(f"<h3>[{html.escape(section)}]</h3>" + _table(["key", "value", "unit"], rows, {1}))
    return '<div class="grid">' + "".join(f"<div>{p}</div>" for p in parts) + "</div>"


def summary_section(result: Any, units: str) -> str:
    """The launch's outcome, summary figures, events and warnings."""
    from pneulaunch.summary import SUMMARY_FIELDS

    s = result.summary
    state = "ok" if result.exited else "bad"
    outcome, reason = html.escape(str(result.outcome)), html.escape(result.reason)
    lines = [f'<p>Outcome: <span class="{state}">{outcome}</span> ({reason})</p>']
    rows = []
    for key, (label, unit) in SUMMARY_FIELDS.items():
        value, shown = _number(s.get(key), unit, units)
        rows.append([html.escape(label), value, shown])
    lines.append(_table(["quantity", "value", "unit"], rows, {1}))
    if s.get("velocity_peaks_in_tube"):
        lines.append(
            '<p class="note">The robot was fastest inside the tube, at '
            f"{s['peak_velocity_displacement_m']:.4g} m of travel, and slowed before the muzzle: "
            "the tube is longer than the gas can push it.</p>"
        )
    events = ", ".join(f"{html.escape(e.description)} at {e.time:.4f} s" for e in result.events)
    lines.append(f"<p>Events: {events or 'none'}.</p>")
    for warning in result.warnings:
        lines.append(f'<p class="note">{html.escape(str(warning))}</p>')
    lines.append(_figure(result.plot(units), "the launch: pressures, gas temperature and the robot's motion"))
    return "".join(lines)


def optimize_section(found: Any, units: str) -> str:
    """The optimum against the start and the bounds, the convergence, both launches."""
    from pneulaunch.plotting import plot_comparison, plot_convergence
    from pneulaunch.units import shown_unit

    problem = found.problem
    start = problem.variables_of(problem.config)
    rows = []
    for j, name in enumerate(problem.names):
        shown, factor, _ = shown_unit(unit_of(name), units)
        cells = (start[j], found.best[name], problem.lower[j], problem.upper[j])
        rows.append([html.escape(name), *(f"{v * factor:.5g}" for v in cells), html.escape(shown)])
    objective = "-" if found.objective is None else f"{found.objective:.6g}"
    head = (
        f"<p>{found.algorithm.upper()}, {found.evaluations} evaluations in {found.wall_time_s:.2f} s "
        f"(seed {found.seed}); objective {html.escape(problem.objective_label)}: {objective}; "
        f"feasible: {found.feasible}.</p>"
    )
    table = _table(["design variable", "start", "optimum", "lower", "upper", "unit"], rows, {1, 2, 3, 4})
    convergence = _figure(
        plot_convergence(found.history, problem.objective_label, "convergence"), "convergence of the search"
    )
    launches = [found.start_result.histories, found.best_result.histories]
    comparison = _figure(
        plot_comparison(launches, ["starting design", "optimum"], units=units),
        "the optimum's launch against the start",
    )
    return head + table + convergence + comparison


def sensitivity_section(study: Any) -> str:
    """The Sobol' indices of each output by key, and their bars."""
    from pneulaunch.studies.plots import plot_indices
    from pneulaunch.summary import SUMMARY_FIELDS

    parts = [
        f"<p>Sobol' indices over the bounds of [optimize.variables]: {study.samples} base samples, "
        f"{len(study.table)} designs, seed {study.seed}, {study.wall_time_s:.2f} s.</p>"
    ]
    doubtful = study.unreliable()
    for output, by_key in study.indices.items():
        notes = doubtful.get(output, {})
        rows = [
            [
                html.escape(key),
                *(f"{v[n]:.3f}" for n in ("S1", "S1_conf", "ST", "ST_conf")),
                f"unreliable ({html.escape(notes[key])}): more samples" if key in notes else "",
            ]
            for key, v in by_key.items()
        ]
        parts.append(f"<h3>{html.escape(SUMMARY_FIELDS[output][0])}</h3>")
        parts.append(_table(["key", "S1", "S1 95 % ±", "ST", "ST 95 % ±", "note"], rows))
    parts.append(_figure(plot_indices(study.indices, "sobol"), "first-order and total Sobol' indices"))
    return "".join(parts)


@dataclass
class Report:
    """The page (``html``) and what it was made of."""

    config: LaunchConfig
    html: str
    sections: list[str] = field(default_factory=list)

    def save(self, path: str | Path) -> Path:
        """Write the page atomically."""
        from pneulaunch.output import write_text

        return write_text(path, self.html)

    def to_dict(self) -> dict[str, Any]:
        return {"config": self.config.name, "sections": self.sections, "bytes": len(self.html.encode())}


def report(
    config: LaunchConfig,
    *,
    optimize: bool = False,
    sensitivity: bool = False,
    samples: int = 1024,
    units: str = "si",
    executor: Any = None,
    progress: Callable[[str], None] | None = None,
) -> Report:
    """Build the report of ``config`` (module docstring); ``progress(step)`` names each step."""
    from importlib.metadata import version

    from pneulaunch.simulation import simulate

    say = progress or (lambda step: None)
    sections = [("Inputs", inputs_section(config, units))]
    say("simulating the launch")
    sections.append(("Launch", summary_section(simulate(config), units)))
    if optimize:
        from pneulaunch.optimize import optimize as run_optimize

        say("optimizing")
        sections.append(("Optimum", optimize_section(run_optimize(config), units)))
    if sensitivity:
        from pneulaunch.studies.sensitivity import sensitivity as run_sensitivity
        from pneulaunch.studies.spec import Range

        say("sensitivity")
        problem_bounds = _bounds(config)
        ranges = [Range(key, low, high) for key, (low, high) in problem_bounds.items()]
        study = run_sensitivity(config, ranges, samples=samples, executor=executor)
        sections.append(("Sensitivity", sensitivity_section(study)))
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    title = f"pneulaunch design report: {config.name}"
    toc = "".join(f'<li><a href="#{name.lower()}">{name}</a></li>' for name, _ in sections)
    body = "".join(
        f'<section id="{name.lower()}"><h2>{name}</h2>{content}</section>' for name, content in sections
    )
    page = (
        "<!DOCTYPE html>\n"
        f'<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<style>{STYLE}</style></head><body>"
        f"<h1>{html.escape(title)}</h1><p>{html.escape(config.description)}</p><ul>{toc}</ul>{body}"
        f"<footer>pneulaunch {version('pneulaunch')}, {stamp}. Units: {units}; files and JSON are SI. "
        "Pressures are absolute.</footer></body></html>\n"
    )
    return Report(config, page, [name for name, _ in sections])


def _bounds(config: LaunchConfig) -> dict[str, tuple[float, float]]:
    from pneulaunch.optimize.problem import DesignProblem

    problem = DesignProblem(config)
    return {
        name: (float(lo), float(hi))
        for name, lo, hi in zip(problem.names, problem.lower, problem.upper, strict=True)
    }


__all__ = ["Report", "figure_uri", "report"]
