"""Issue 22's benchmarks on several versions of the code in one run, alternating, with ratios.

Each version is a git revision, checked out once as a worktree under /tmp/pneulaunch-bench/<rev>
(reused when present), or ``worktree``: this checkout's own src/, edits included. Every
measurement runs in a fresh subprocess, a small snippet given to ``python -c`` or the CLI, with
PYTHONPATH=<version>/src and a numba cache of its own per version
(PNEULAUNCH_CACHE_DIR=/tmp/pneulaunch-bench/cache-<rev>); rows that say "one thread" also get
NUMBA_NUM_THREADS=1. The harness itself imports nothing of pneulaunch. Versions take turns
within a row (A B C A B C ...), after one unmeasured round where a row needs warm disk caches,
and the table gives each version's median and its ratio to the first version.

Run:
    .venv/bin/python benchmarks/bench_versions.py                     # all rows, the default versions
    .venv/bin/python benchmarks/bench_versions.py --rows 1,4,5 --versions d4869e3,worktree
    .venv/bin/python benchmarks/bench_versions.py --quick             # small sizes, one repeat
    .venv/bin/python benchmarks/bench_versions.py --json results/bench.json

Rows 6 and 7 compile the kernel on an empty cache: a minute or more per version and run.
Timings on a shared machine are noisy: compare the ratios of one run, not figures across runs.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
ROOT = Path("/tmp/pneulaunch-bench")
DEFAULT_VERSIONS = ("d4869e3", "68a695b", "worktree")
MARK = "BENCH "
SAFETY_LIMIT = 3600.0  # [s] of one measurement in rows without --timeout (a first compile fits)

# The paper's Table 1 box, drawn in this order from one generator (as bench_batch.py does).
TABLE_1 = {
    "cylinder.pressure": (1.5e6, 3e6),
    "cylinder.volume": (0.02, 0.05),
    "valve.opening_time": (0.02, 0.05),
    "valve.area": (1.96625e-5, 1.76625e-4),
}

# An air dart built from the minirobot preset: a 0.98 g, 13.39 mm x 20 mm dart in a 0.3048 m
# barrel of 13.4 mm bore, from an 18 mL cylinder at 25 psig (given absolute, 101325 Pa + 25 psi,
# so that no gauge unit is needed), through an instant valve of 8.5e-6 m^2 (the preset's
# discharge coefficient), in air. The robot and environment tables are replaced whole: the preset's
# seal friction, wall friction, drag and depth belong to the underwater robot (a dart in air has
# the defaults: none). Unstated, chosen here: 1 mL of dead volume behind the dart. The ahead model
# is gas_dynamic, the row's subject (it was the default in air until b8d17d2 made it the column).
DART = [
    "cylinder.pressure=273694 Pa",
    "cylinder.volume=18 mL",
    "valve.area=8.5e-6 m^2",
    "valve.opening_law=instant",
    "valve.opening_time=0 s",
    "tube.diameter=13.4 mm",
    "tube.length=0.3048 m",
    "tube.dead_volume=1 mL",
    'robot={diameter="13.39 mm", length="20 mm", mass="0.98 g"}',
    'environment={medium="air", ahead_model="gas_dynamic"}',
    "leakage.gap_flow_coefficient=0",
]

PRELUDE = """\
import json, os, sys, time
ARGS = json.loads(sys.argv[1])
def report(value=None, na=None, **extra):
    import pneulaunch
    extra["module"] = os.path.dirname(pneulaunch.__file__)
    print("BENCH " + json.dumps({"value": value, "na": na, "extra": extra}), flush=True)
"""

SNIPPETS = {
    "batch": """\
import numpy as np
from pneulaunch import load_config
from pneulaunch.solvers.batch import simulate_batch
config = load_config(preset="minirobot")
n = ARGS["designs"]
rng = np.random.default_rng(0)
designs = {key: rng.uniform(lo, hi, n) for key, (lo, hi) in ARGS["box"].items()}
simulate_batch(config, {key: values[:20] for key, values in designs.items()})  # warm-up
start = time.perf_counter()
result = simulate_batch(config, designs)
elapsed = time.perf_counter() - start
report(elapsed / n * 1e6, rhs_evaluations_per_design=float(np.mean(result.rhs_evaluations)),
       exited=int(np.sum(result.outcome == "exited")), designs=n)
""",
    "pso": """\
from pneulaunch import load_config
from pneulaunch.optimize import optimize
config = load_config(preset="minirobot")
optimize(config, generations=2)  # warm-up: the kernel, scipy and the reference runs
options = {"generations": ARGS["generations"]} if ARGS["generations"] else {}
start = time.perf_counter()
result = optimize(config, **options)  # as `pneulaunch optimize` calls it, without the progress bar
elapsed = time.perf_counter() - start
report(elapsed, objective=result.objective, evaluations=result.evaluations, generations=result.generations)
""",
    "simulate": """\
import statistics
from pneulaunch import load_config, simulate
config = load_config(preset="minirobot", overrides=ARGS.get("overrides", []))
simulate(config)  # warm-up
times = []
for _ in range(ARGS["runs"]):
    start = time.perf_counter()
    result = simulate(config)
    times.append(time.perf_counter() - start)
report(statistics.median(times) * 1e3, rhs_evaluations=result.solver["rhs_evaluations"],
       runs=ARGS["runs"])
""",
    "compile": """\
from pathlib import Path
from pneulaunch import load_config
from pneulaunch.solvers.batch import simulate_batch
config = load_config(preset="minirobot")
start = time.perf_counter()
simulate_batch(config)
elapsed = time.perf_counter() - start
files = [p for p in Path(os.environ["PNEULAUNCH_CACHE_DIR"]).rglob("*") if p.is_file()]
report(elapsed, cached_objects=sum(p.suffix == ".nbc" for p in files),
       cache_mb=round(sum(p.stat().st_size for p in files) / 1e6, 2))
""",
    "dart": """\
import pneulaunch.config as c
if "ahead_model" not in c.EnvironmentConfig.model_fields:
    report(na="no environment.ahead_model key (no gas-dynamic air ahead)")
    sys.exit()
from pneulaunch import load_config, simulate
# warm-up (imports, the compiled derivative): 0.2 ms of the launch, not 40 s of a short barrel
simulate(load_config(preset="minirobot", overrides=[*ARGS["dart"], "solver.max_time=0.2 ms"]))
config = load_config(preset="minirobot", overrides=ARGS["dart"])
start = time.perf_counter()
result = simulate(config)
elapsed = time.perf_counter() - start
report(elapsed, ahead_model=config.environment.ahead_model or "default",
       outcome=str(getattr(result.outcome, "value", result.outcome)),
       exit_velocity_m_s=result.summary.get("exit_velocity_m_s"),
       rhs_evaluations=result.solver["rhs_evaluations"], method=result.solver["method"])
""",
    "realgas": """\
import statistics
import numpy as np
import pneulaunch.config as c
if "gas_model" not in c.CylinderConfig.model_fields:
    report(na="no cylinder.gas_model key (no real gas)")
    sys.exit()
from pneulaunch import load_config
from pneulaunch.solvers.batch import simulate_batch
n = ARGS["designs"]
rng = np.random.default_rng(0)
designs = {key: rng.uniform(lo, hi, n) for key, (lo, hi) in ARGS["box"].items()}
configs = [load_config(preset="minirobot", overrides=[f"cylinder.gas_model={m}"]) for m in ("ideal", "real")]
for config in configs:  # warm-up: the kernel and the gas table
    simulate_batch(config, {key: values[:20] for key, values in designs.items()})
pairs = []
for _ in range(ARGS["pairs"]):
    pair = []
    for config in configs:
        start = time.perf_counter()
        result = simulate_batch(config, designs)
        pair.append((time.perf_counter() - start) / n * 1e6)
        exited = int(np.sum(result.outcome == "exited"))
    pairs.append(pair)
report(statistics.median(real / ideal for ideal, real in pairs),
       ideal_us=statistics.median(p[0] for p in pairs), real_us=statistics.median(p[1] for p in pairs),
       real_exited=exited, designs=n)
""",
}


@dataclass
class Row:
    number: int
    name: str  # the contract of the printed table
    unit: str
    slow: bool
    one_thread: bool = False
    prime: bool = False  # one unmeasured round first (warm disk caches: bytecode, kernel)
    fresh_cache: bool = False  # an empty PNEULAUNCH_CACHE_DIR for every run
    timed_out: bool = False  # --timeout applies (else only a safety limit, SAFETY_LIMIT)


ROWS = {
    1: Row(1, "batch kernel, Table 1 designs, one thread", "us", slow=False, one_thread=True),
    2: Row(2, "PSO 50 x 500 in-process, one thread", "s", slow=True, one_thread=True),
    3: Row(3, "`pneulaunch optimize --json` end to end", "s", slow=True, prime=True),
    4: Row(4, "`simulate()` minirobot in-process", "ms", slow=False),
    5: Row(5, "`pneulaunch --help`", "s", slow=False, prime=True),
    6: Row(6, "first compile of the default part set (empty cache)", "s", slow=True, fresh_cache=True),
    7: Row(7, "README's first command, empty cache (pip excluded)", "s", slow=True, fresh_cache=True),
    8: Row(8, "`simulate()` of an air dart with `gas_dynamic`", "s", slow=True, timed_out=True),
    9: Row(9, "real gas over ideal, per design", "x", slow=False),
    10: Row(10, "`simulate()` minirobot in-process, `solver.model_code = compiled`", "ms", slow=False),
}


@dataclass
class Version:
    name: str
    src: Path
    cache: Path
    commit: str


@dataclass
class Outcome:
    """One version's results on one row."""

    runs: list[float] = field(default_factory=list)
    extras: list[dict[str, Any]] = field(default_factory=list)
    na: str | None = None  # why the version cannot run the row
    timeout: bool = False

    @property
    def done(self) -> bool:
        return self.na is not None or self.timeout


def git(*args: str, cwd: Path = REPO) -> str:
    return subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True, text=True).stdout.strip()


def prepare(name: str) -> Version:
    """The version ``name``: this checkout for ``worktree``, else a detached worktree of the revision."""
    slug = re.sub(r"[^A-Za-z0-9._-]", "_", name)
    cache = ROOT / f"cache-{slug}"
    if name == "worktree":
        edited = bool(git("status", "--porcelain", "--", "src"))
        return Version(name, REPO / "src", cache, git("rev-parse", "--short", "HEAD") + "+edits" * edited)
    commit = git("rev-parse", "--verify", f"{name}^{{commit}}")
    tree = ROOT / slug
    if (tree / "src" / "pneulaunch").is_dir():
        if git("rev-parse", "HEAD", cwd=tree) != commit:  # a branch name that moved on
            git("checkout", "--quiet", "--detach", commit, cwd=tree)
    else:
        ROOT.mkdir(parents=True, exist_ok=True)
        git("worktree", "prune")
        git("worktree", "add", "--quiet", "--detach", str(tree), name)
    return Version(name, tree / "src", cache, commit[:7])


def environment(version: Version, row: Row, cache: Path) -> dict[str, str]:
    env = dict(os.environ, PYTHONPATH=str(version.src), PNEULAUNCH_CACHE_DIR=str(cache))
    env.pop("NUMBA_NUM_THREADS", None)
    if row.one_thread:
        env["NUMBA_NUM_THREADS"] = "1"
    return env


def command(row: Row, args: argparse.Namespace, scratch: Path) -> tuple[str, list[list[str]], dict[str, Any]]:
    """(snippet name or "cli", the commands, the snippet's arguments) of one measurement of ``row``."""
    quick = args.quick
    cli = [args.python, "-m", "pneulaunch"]
    if row.number == 1:
        return "batch", [], {"designs": 1000 if quick else 10_000, "box": TABLE_1}
    if row.number == 2:
        return "pso", [], {"generations": 20 if quick else None}
    if row.number == 3:
        return "cli", [[*cli, "optimize", "--json", *(["--generations", "20"] if quick else [])]], {}
    if row.number == 4:
        return "simulate", [], {"runs": 3 if quick else 20}
    if row.number == 5:
        return "cli", [[*cli, "--help"]], {}
    if row.number == 6:
        return "compile", [], {}
    if row.number == 7:
        simulate = [*cli, "simulate", "--out", str(scratch / "minirobot")]
        return "cli", [simulate, [*cli, "optimize", "--out", str(scratch / "optimize")]], {}
    if row.number == 8:
        return "dart", [], {"dart": DART}
    if row.number == 9:
        return "realgas", [], {"designs": 200 if quick else 2000, "box": TABLE_1, "pairs": 1 if quick else 3}
    if row.number == 10:  # the key is new in 844aa6d: earlier versions refuse it
        return "simulate", [], {"runs": 3 if quick else 20, "overrides": ["solver.model_code=compiled"]}
    raise ValueError(row.number)


def last_line(text: str) -> str:
    lines = [line.strip() for line in text.strip().splitlines() if line.strip()]
    return lines[-1] if lines else "no output"


def measure(row: Row, version: Version, args: argparse.Namespace, outcome: Outcome, record: bool) -> str:
    """Run one measurement of ``row`` on ``version`` into ``outcome``; returns what to print."""
    scratch = Path(tempfile.mkdtemp(prefix="run-", dir=ROOT))
    cache = scratch / "cache" if row.fresh_cache else version.cache
    env = environment(version, row, cache)
    kind, commands, snippet_args = command(row, args, scratch)
    if kind != "cli":
        commands = [[args.python, "-c", PRELUDE + SNIPPETS[kind], json.dumps(snippet_args)]]
    limit = args.timeout if row.timed_out else SAFETY_LIMIT
    deadline = time.perf_counter() + limit
    started = time.perf_counter()
    try:
        for argv in commands:
            left = deadline - time.perf_counter()
            try:
                done = subprocess.run(
                    argv, env=env, cwd=scratch, capture_output=True, text=True, timeout=max(left, 0.1)
                )
            except subprocess.TimeoutExpired:
                outcome.timeout = True
                return f">timeout ({limit:g} s)"
            if done.returncode != 0:
                outcome.na = f"failed: {last_line(done.stderr or done.stdout)}"
                return outcome.na
        elapsed = time.perf_counter() - started
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    if kind == "cli":
        value, extra = elapsed, {}
    else:
        lines = [line for line in done.stdout.splitlines() if line.startswith(MARK)]
        if not lines:
            outcome.na = f"failed: no figure printed ({last_line(done.stderr)})"
            return outcome.na
        figure = json.loads(lines[-1][len(MARK) :])
        extra = figure["extra"]
        module = Path(extra.pop("module")).resolve()
        if not module.is_relative_to(version.src.resolve()):
            outcome.na = f"failed: imported pneulaunch from {module}, not from {version.src}"
            return outcome.na
        if figure["na"] is not None:
            outcome.na = figure["na"]
            return f"n/a: {outcome.na}"
        value = figure["value"]
    if record:
        outcome.runs.append(value)
        outcome.extras.append(extra)
    shown = format_value(value, row.unit)
    return shown + ("" if record else " (warm-up, not counted)") + (f"  {extra}" if extra else "")


def format_value(value: float, unit: str) -> str:
    text = f"{value:.0f}" if abs(value) >= 1000 else f"{value:.3g}"
    return f"{text} {unit}"


def median_extras(extras: list[dict[str, Any]]) -> dict[str, Any]:
    """Each extra figure's median over the runs (the last value for text)."""
    merged: dict[str, Any] = {}
    for key in extras[0] if extras else ():
        values = [e.get(key) for e in extras]
        numbers = [v for v in values if isinstance(v, int | float) and not isinstance(v, bool)]
        merged[key] = statistics.median(numbers) if len(numbers) == len(values) else values[-1]
    return merged


def table(rows: list[Row], versions: list[Version], results: dict[int, dict[str, Outcome]]) -> str:
    names = [v.name for v in versions]
    header = ["row", *names, *(f"{n} / {names[0]}" for n in names[1:])]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    notes: list[str] = []

    def footnote(text: str) -> str:
        if text not in notes:
            notes.append(text)
        return f"n/a [{notes.index(text) + 1}]"

    for row in rows:
        medians: dict[str, float | None] = {}
        cells = []
        for name in names:
            outcome = results[row.number][name]
            medians[name] = statistics.median(outcome.runs) if outcome.runs else None
            if outcome.timeout:
                cells.append(">timeout")
            elif outcome.na is not None:
                cells.append(footnote(f"{name}: {outcome.na}"))
            else:
                cells.append(format_value(medians[name], row.unit))
        first = medians[names[0]]
        for name in names[1:]:
            value = medians[name]
            cells.append(f"{value / first:.2f}" if value is not None and first else "n/a")
        lines.append("| " + " | ".join([row.name, *cells]) + " |")
    lines += [f"[{k}] {text}" for k, text in enumerate(notes, 1)]
    return "\n".join(lines)


def checks(rows: list[Row], versions: list[Version], results: dict[int, dict[str, Outcome]]) -> str:
    """What each version computed besides the time (that they do the same work)."""
    lines = []
    for row in rows:
        parts = []
        for version in versions:
            extra = median_extras(results[row.number][version.name].extras)
            if extra:
                figures = ", ".join(
                    f"{k} {v:.6g}" if isinstance(v, float) else f"{k} {v}" for k, v in extra.items()
                )
                parts.append(f"{version.name}: {figures}")
        if parts:
            lines.append(f"- {row.name}: " + "; ".join(parts))
    return "\n".join(lines)


def parse_rows(text: str) -> list[Row]:
    try:
        numbers = sorted({int(part) for part in text.split(",") if part.strip()})
    except ValueError:
        raise argparse.ArgumentTypeError(f"--rows: numbers 1-9 separated by commas, got {text!r}") from None
    unknown = [n for n in numbers if n not in ROWS]
    if unknown or not numbers:
        raise argparse.ArgumentTypeError(f"--rows: rows are 1-9, got {text!r}")
    return [ROWS[n] for n in numbers]


def main() -> None:
    rows = "\n".join(f"  {row.number}  {row.name} [{row.unit}]" for row in ROWS.values())
    parser = argparse.ArgumentParser(
        description=__doc__,
        epilog=f"rows:\n{rows}",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--versions", default=",".join(DEFAULT_VERSIONS), help="git revisions or 'worktree'")
    parser.add_argument("--rows", type=parse_rows, default=list(ROWS.values()), help="e.g. 1,4,5")
    parser.add_argument("--repeats", type=int, help="rounds per row (default 5 for fast rows, 3 for slow)")
    parser.add_argument("--quick", action="store_true", help="small sizes, one repeat: checks the harness")
    parser.add_argument("--timeout", type=float, default=120.0, help="limit of one air-dart run (row 8) [s]")
    parser.add_argument("--json", type=Path, help="write the figures to this file")
    parser.add_argument("--python", default=sys.executable, help="the interpreter of the measurements")
    args = parser.parse_args()
    names = [n.strip() for n in args.versions.split(",") if n.strip()]
    if len(set(names)) != len(names) or not names:
        parser.error(f"--versions: distinct names expected, got {args.versions!r}")
    ROOT.mkdir(parents=True, exist_ok=True)
    try:
        versions = [prepare(name) for name in names]
    except subprocess.CalledProcessError as error:
        parser.error(f"--versions: {' '.join(error.cmd)}: {error.stderr.strip()}")
    for v in versions:
        print(f"{v.name}: {v.commit}, PYTHONPATH={v.src}, cache {v.cache}", file=sys.stderr)

    results: dict[int, dict[str, Outcome]] = {}
    for row in args.rows:
        results[row.number] = {v.name: Outcome() for v in versions}
        repeats = 1 if args.quick else args.repeats or (3 if row.slow else 5)
        rounds = [False] * (row.prime and not row.fresh_cache) + [True] * repeats
        for k, record in enumerate(rounds):
            for version in versions:
                outcome = results[row.number][version.name]
                if outcome.done:
                    continue
                shown = measure(row, version, args, outcome, record)
                where = f"row {row.number} round {k + 1}/{len(rounds)} {version.name}"
                print(f"{where}: {shown}", file=sys.stderr, flush=True)

    print(table(args.rows, versions, results))
    summary = checks(args.rows, versions, results)
    if summary:
        print("\nWhat each version computed (medians over the runs):\n" + summary)
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        data = {
            "versions": {v.name: {"commit": v.commit, "src": str(v.src)} for v in versions},
            "quick": args.quick,
            "rows": {
                str(row.number): {
                    "name": row.name,
                    "unit": row.unit,
                    "results": {
                        name: {
                            "median": statistics.median(o.runs) if o.runs else None,
                            "runs": o.runs,
                            "na": o.na,
                            "timeout": o.timeout,
                            "extra": median_extras(o.extras),
                        }
                        for name, o in results[row.number].items()
                    },
                }
                for row in args.rows
            },
        }
        args.json.write_text(json.dumps(data, indent=2) + "\n")


if __name__ == "__main__":
    main()
