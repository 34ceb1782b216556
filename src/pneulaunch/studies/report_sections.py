"""The design report's sections about one design: its inputs, its launch, its optimum and the
sensitivity of its launch (each an HTML fragment; :mod:`.report` assembles the page)."""

from __future__ import annotations

import html
from typing import Any

from pneulaunch.config import LaunchConfig
from pneulaunch.studies.report_html import as_given, change, figure, note, notes, number, si_value, table

# The launch figures set side by side (the optimum against its start, designs against each other).
FIGURES = (
    "exit_velocity_m_s",
    "exit_time_s",
    "peak_acceleration_m_s2",
    "peak_tube_pressure_pa",
    "cylinder_pressure_at_exit_pa",
    "gas_used_kg",
    "efficiency_of_stored_energy",
)


def inputs_section(config: LaunchConfig, units: str) -> str:
    """Every launcher table of the config: each value as the user gave it (bare numbers and
    defaults in degrees, litres, degC) beside its SI value, which the model uses."""
    parts = []
    for section, values in config.to_dict().items():
        if section in ("optimize", "solver") or not isinstance(values, dict):
            continue
        rows = []
        for name, value in values.items():
            key = f"{section}.{name}"
            rows.append([html.escape(key), as_given(config, key, value, units), *si_value(key, value)])
        headers = ["key", "as given", "SI value", "SI unit"]
        parts.append(f"<h3>[{html.escape(section)}]</h3>" + table(headers, rows, {2}))
    lead = (
        "<p>Each value as the config gave it, beside the SI value the model uses; grey marks a "
        "default. Pressures in SI are absolute.</p>"
    )
    return lead + '<div class="grid">' + "".join(f"<div>{p}</div>" for p in parts) + "</div>"


def summary_section(result: Any, units: str) -> str:
    """The launch's outcome, summary figures, events and warnings."""
    from pneulaunch.summary import SUMMARY_FIELDS

    s = result.summary
    state = "ok" if result.exited else "bad"
    outcome, reason = html.escape(str(result.outcome)), html.escape(result.reason)
    lines = [f'<p>Outcome: <span class="{state}">{outcome}</span> ({reason})</p>']
    rows = []
    for key, (label, unit) in SUMMARY_FIELDS.items():
        value, shown = number(s.get(key), unit, units)
        rows.append([html.escape(label), value, shown])
    lines.append(table(["quantity", "value", "unit"], rows, {1}))
    if s.get("velocity_peaks_in_tube"):
        lines.append(
            note(
                f"The robot was fastest inside the tube, at {s['peak_velocity_displacement_m']:.4g} m of "
                "travel, and slowed before the muzzle: the tube is longer than the gas can push it."
            )
        )
    events = ", ".join(f"{html.escape(e.description)} at {e.time:.4f} s" for e in result.events)
    lines.append(f"<p>Events: {events or 'none'}.</p>")
    lines.extend(note(str(warning)) for warning in result.warnings)
    lines.append(figure(result.plot(units), "the launch: pressures, gas temperature and the robot's motion"))
    return "".join(lines)


def figures_table(summaries: list[dict[str, Any]], labels: list[str], units: str) -> str:
    """The launch figures (:data:`FIGURES`) of several launches side by side, each after the
    first with its change from the first."""
    from pneulaunch.summary import SUMMARY_FIELDS

    rows = []
    for key in FIGURES:
        label, unit = SUMMARY_FIELDS[key]
        first = summaries[0].get(key)
        cells = [number(first, unit, units)[0]]
        for s in summaries[1:]:
            cells += [number(s.get(key), unit, units)[0], change(first, s.get(key))]
        shown = number(first if first is not None else 1.0, unit, units)[1]
        rows.append([html.escape(label), *cells, shown])
    headers = ["quantity", labels[0]]
    for name in labels[1:]:
        headers += [name, "change"]
    return table([*headers, "unit"], rows, set(range(1, len(headers))))


def optimize_section(found: Any, units: str) -> str:
    """The optimum's launch figures against the start's, its variables against the start and
    the bounds, its warnings (each variable at a bound with what to do, a velocity that peaks
    in the tube), its convergence and both launches."""
    from pneulaunch.keys import unit_of
    from pneulaunch.plotting import plot_comparison, plot_convergence
    from pneulaunch.units import shown_unit

    problem = found.problem
    start = problem.variables_of(problem.config)
    sides = found.at_bound()
    rows = []
    for j, name in enumerate(problem.names):
        shown, factor, _ = shown_unit(unit_of(name), units)
        cells = (start[j], found.best[name], problem.lower[j], problem.upper[j])
        where = f'<span class="bad">{sides[name]}</span>' if sides[name] else ""
        rows.append([html.escape(name), *(f"{v * factor:.5g}" for v in cells), html.escape(shown), where])
    objective = "-" if found.objective is None else f"{found.objective:.6g}"
    head = (
        f"<p>{found.algorithm.upper()}, {found.evaluations} evaluations in {found.wall_time_s:.2f} s "
        f"(seed {found.seed}); objective {html.escape(problem.objective_label)}: {objective}; "
        f"feasible: {'yes' if found.feasible else 'no'}.</p>"
    )
    launch = figures_table([found.start_result.summary, found.summary], ["start", "optimum"], units)
    headers = ["design variable", "start", "optimum", "lower", "upper", "unit", "at bound"]
    variables = table(headers, rows, {1, 2, 3, 4})
    warnings = notes(found.warnings())
    convergence = figure(
        plot_convergence(found.history, problem.objective_label, "convergence"), "convergence of the search"
    )
    launches = [found.start_result.histories, found.best_result.histories]
    comparison = figure(
        plot_comparison(launches, ["starting design", "optimum"], units=units),
        "the optimum's launch against the start",
    )
    return (
        head
        + "<h3>The optimum's launch against the start</h3>"
        + launch
        + "<h3>Design variables</h3>"
        + variables
        + warnings
        + convergence
        + comparison
    )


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
                *(f"{round(v[n], 3) + 0.0:.3f}" for n in ("S1", "S1_conf", "ST", "ST_conf")),  # no -0.000
                f"unreliable ({html.escape(notes[key])}): more samples" if key in notes else "",
            ]
            for key, v in by_key.items()
        ]
        parts.append(f"<h3>{html.escape(SUMMARY_FIELDS[output][0])}</h3>")
        parts.append(table(["key", "S1", "S1 95 % ±", "ST", "ST 95 % ±", "note"], rows))
    parts.append(figure(plot_indices(study.indices, "sobol"), "first-order and total Sobol' indices"))
    return "".join(parts)
