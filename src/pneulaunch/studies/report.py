"""The design report: one self-contained HTML page of a launcher.

It holds the inputs as the user gave them beside their SI values, the launch's summary, events,
warnings and plot and, when asked: other designs beside it (their differing inputs, launch
figures and overlaid launches), the model calibrated to measured series (fitted values with
intervals, measured against predicted), the optimum of ``[optimize]`` (the paper's PSO by
default: its launch figures against the start's, the variables at a bound, the convergence) and
the Sobol' sensitivity of the launch to the design variables over their bounds. Every figure is
a PNG embedded as a data URI and the style sheet is inline: the page needs nothing but itself
(no scripts, no fonts, no network), so it can be mailed, archived or opened offline;
``tests/studies/test_report.py`` loads it in headless Chromium and checks that it shows every
figure without a console error. The sections are in :mod:`.report_sections` and
:mod:`.report_compare`, their building blocks in :mod:`.report_html`.
"""

from __future__ import annotations

import datetime
import html
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pneulaunch.config import LaunchConfig
from pneulaunch.studies.report_html import STYLE, figure_uri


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


def check_data(config: LaunchConfig, data: str | Path, fit: dict[str, Any]) -> list[Any]:
    """The series of the experiment file ``data`` (as ``calibrate`` reads it), the bounds of
    ``fit`` (key -> [lower, upper], units allowed) checked: a one-line :class:`ConfigError`
    before any work."""
    from pneulaunch.errors import ConfigError
    from pneulaunch.experiment.calibrate import read_experiment
    from pneulaunch.keys import resolve_bounds

    if not fit:
        raise ConfigError("--fit: give at least one KEY=[LO, HI] to calibrate with --data")
    series = read_experiment(data, config)
    for key, pair in fit.items():
        resolve_bounds(config, key, pair, f"--fit {key}")
    return series


def report(
    config: LaunchConfig,
    *,
    optimize: bool = False,
    sensitivity: bool = False,
    samples: int = 1024,
    compare: Sequence[LaunchConfig] = (),
    data: str | Path | None = None,
    fit: dict[str, Any] | None = None,
    bootstrap: int = 40,
    units: str = "si",
    executor: Any = None,
    progress: Callable[[str], None] | None = None,
) -> Report:
    """Build the report of ``config`` (module docstring); ``progress(step)`` names each step.

    ``compare``: other designs set beside it; ``data``: an experiment file to calibrate the
    keys of ``fit`` (key -> [lower, upper]) to, with ``bootstrap`` refits for the intervals."""
    from importlib.metadata import version

    sections = _sections(
        config, optimize, sensitivity, samples, list(compare), data, fit, bootstrap, units, executor, progress
    )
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


def _sections(
    config: LaunchConfig,
    optimize: bool,
    sensitivity: bool,
    samples: int,
    compare: list[LaunchConfig],
    data: str | Path | None,
    fit: dict[str, Any] | None,
    bootstrap: int,
    units: str,
    executor: Any,
    progress: Callable[[str], None] | None,
) -> list[tuple[str, str]]:
    """(heading, HTML) of each section asked for, in the page's order."""
    from pneulaunch.simulation import simulate
    from pneulaunch.studies import report_compare as more
    from pneulaunch.studies import report_sections as one

    say = progress or (lambda step: None)
    sections = [("Inputs", one.inputs_section(config, units))]
    say("simulating the launch")
    launch = simulate(config)
    sections.append(("Launch", one.summary_section(launch, units)))
    if compare:
        say("simulating the designs compared")
        results = [launch, *(simulate(other) for other in compare)]
        sections.append(("Comparison", more.comparison_section([config, *compare], results, units)))
    if data is not None:
        from pneulaunch.experiment.calibrate import calibrate

        say("calibrating")
        series = check_data(config, data, fit or {})
        found = calibrate(config, series, dict(fit or {}), bootstrap=bootstrap)
        sections.append(("Calibration", more.calibration_section(found, str(data), units)))
    if optimize:
        from pneulaunch.optimize import optimize as run_optimize

        say("optimizing")
        sections.append(("Optimum", one.optimize_section(run_optimize(config), units)))
    if sensitivity:
        from pneulaunch.studies.sensitivity import sensitivity as run_sensitivity
        from pneulaunch.studies.spec import Range

        say("sensitivity")
        ranges = [Range(key, low, high) for key, (low, high) in _bounds(config).items()]
        study = run_sensitivity(config, ranges, samples=samples, executor=executor)
        sections.append(("Sensitivity", one.sensitivity_section(study)))
    return sections


def _bounds(config: LaunchConfig) -> dict[str, tuple[float, float]]:
    from pneulaunch.optimize.problem import DesignProblem

    problem = DesignProblem(config)
    return {
        name: (float(lo), float(hi))
        for name, lo, hi in zip(problem.names, problem.lower, problem.upper, strict=True)
    }


__all__ = ["Report", "check_data", "figure_uri", "report"]
