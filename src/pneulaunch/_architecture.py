"""The module graph of pneulaunch, read from its own imports, and the layers it must respect.

Every ``import`` of a ``pneulaunch`` module counts: at module level, inside functions (lazy
imports) and under ``TYPE_CHECKING``. ``tests/test_architecture.py`` checks that each module
imports only from lower layers (or from its own package, without cycles) and that the picture in
``docs/architecture.md`` is the one this module draws.

The same test holds the package to its sizes: a source file within 500 lines, a function within
:data:`MAX_FUNCTION_LINES` unless a ``# long:`` comment at its top says why
(:func:`long_functions`).

``python -m pneulaunch._architecture`` prints the Mermaid graph; with ``--write`` it updates
``docs/architecture.md`` between its markers and draws ``docs/architecture.png``.
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent

# The layers, bottom up: a group may import the groups of lower layers only.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("parts", "notices"),  # the model's parts (read by the physics); the front ends' hooks
    ("physics", "errors", "units", "output"),
    ("gastables", "thermo"),
    ("model",),
    ("events", "summary", "balances"),
    ("presets", "plotting", "overrides", "quantities"),
    ("settings", "config_errors"),
    ("config",),
    ("parameters", "keys"),
    ("result",),
    ("solvers",),
    ("designs", "simulation"),
    ("optimize", "cfd", "experiment"),
    ("studies",),
    ("compare", "explore"),
    ("cli",),
    ("facade",),  # pneulaunch/__init__.py and __main__.py
)
RANK = {group: rank for rank, groups in enumerate(LAYERS) for group in groups}
# Names kept where users' scripts import them after they moved up a layer, forwarded by a
# module-level __getattr__ on first use: not a dependency of the module, left out of the graph.
FORWARDS: dict[str, set[str]] = {
    "pneulaunch.solvers.batch": {"pneulaunch.designs"},
    "pneulaunch.config": {"pneulaunch.keys"},
}
BEGIN, END = "<!-- module graph: begin -->", "<!-- module graph: end -->"
MAX_FUNCTION_LINES = 80  # a function's length: the end line of its last statement less its def line
LONG_REASON = re.compile(r"#\s*long:\s*\S")  # "# long: why this function stays whole"


def module_name(path: Path) -> str:
    """``pneulaunch.cfd.post`` for ``src/pneulaunch/cfd/post.py``."""
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def group_of(module: str) -> str:
    """The layer group of a module: its first name under ``pneulaunch`` (``facade`` for the
    package itself)."""
    parts = module.split(".")
    if len(parts) == 1 or parts[1] == "__main__":
        return "facade"
    return parts[1]


def modules() -> dict[str, Path]:
    """Every module of the package (but this one) by name."""
    found = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}
    found.pop(__name__, None)
    return found


def imports_of(path: Path, name: str, known: set[str]) -> set[str]:
    """The pneulaunch modules that the file at ``path`` (module ``name``) imports, anywhere."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            # "from pneulaunch.physics import gas" imports the module pneulaunch.physics.gas
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]
        else:
            continue
        for target in targets:
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target.startswith("pneulaunch") and target != name:
                found.add(target)
    return found


def graph() -> dict[str, set[str]]:
    """Module -> the pneulaunch modules it imports (but the :data:`FORWARDS`)."""
    found = modules()
    known = set(found)
    return {name: imports_of(path, name, known) - FORWARDS.get(name, set()) for name, path in found.items()}


def violations(edges: dict[str, set[str]]) -> list[str]:
    """Imports that go up or sideways between layers, and import cycles, as sentences."""
    problems = []
    for source, targets in sorted(edges.items()):
        for target in sorted(targets):
            a, b = group_of(source), group_of(target)
            if a != b and RANK[b] >= RANK[a]:
                problems.append(f"{source} ({a}, layer {RANK[a]}) imports {target} ({b}, layer {RANK[b]})")
    problems += [f"import cycle: {' -> '.join(cycle)}" for cycle in cycles(edges)]
    return problems


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The import cycles (one path each), by depth-first search."""
    found: list[list[str]] = []
    state: dict[str, int] = {}  # 1 on the stack, 2 done

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for target in sorted(edges.get(node, ())):
            if state.get(target) == 1:
                found.append([*path[path.index(target) :], target] if target in path else [node, target])
            elif target not in state:
                visit(target, [*path, target])
        state[node] = 2

    for node in sorted(edges):
        if node not in state:
            visit(node, [node])
    return found


def long_functions(source: str) -> list[tuple[str, int, int]]:
    """The functions of ``source`` longer than :data:`MAX_FUNCTION_LINES` with no reason given,
    as (qualified name, def line, length): the reason is a ``# long: why`` comment at the
    function's top, from its ``def`` line down to its first statement after the docstring."""
    lines = source.splitlines()
    found = []

    def visit(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            name = prefix
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                name = f"{prefix}{child.name}."
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                length = child.end_lineno - child.lineno
                body = child.body
                first = body[1] if ast.get_docstring(child) is not None and len(body) > 1 else body[0]
                head = lines[child.lineno - 1 : first.lineno]
                if length > MAX_FUNCTION_LINES and not any(LONG_REASON.search(line) for line in head):
                    found.append((name[:-1], child.lineno, length))
            visit(child, name)

    visit(ast.parse(source), "")
    return found


def group_edges(edges: dict[str, set[str]]) -> set[tuple[str, str]]:
    """The imports between layer groups."""
    return {
        (group_of(a), group_of(b))
        for a, targets in edges.items()
        for b in targets
        if group_of(a) != group_of(b)
    }


def mermaid(edges: dict[str, set[str]]) -> str:
    """The group graph as a Mermaid flowchart, layers top (cli) to bottom (physics)."""
    lines = ["```mermaid", "flowchart BT"]
    for rank, groups in enumerate(LAYERS):
        names = " & ".join(groups)
        lines.append(f"    %% layer {rank}: {names}")
    for a, b in sorted(group_edges(edges)):
        lines.append(f"    {a} --> {b}")
    lines.append("```")
    return "\n".join(lines)


def draw(edges: dict[str, set[str]], path: Path) -> Path:
    """The group graph as a picture: one row per layer, arrows from importer to imported."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    position = {}
    for rank, groups in enumerate(LAYERS):
        for k, group in enumerate(groups):
            position[group] = ((k + 1) / (len(groups) + 1), rank)
    fig, ax = plt.subplots(figsize=(7.5, 9), constrained_layout=True)
    for a, b in sorted(group_edges(edges)):
        (xa, ya), (xb, yb) = position[a], position[b]
        ax.annotate(
            "",
            xy=(xb, yb + 0.18),
            xytext=(xa, ya - 0.18),
            arrowprops={"arrowstyle": "->", "color": "0.55", "lw": 0.8, "shrinkA": 2, "shrinkB": 2},
        )
    for group, (x, y) in position.items():
        ax.text(
            x,
            y,
            group,
            ha="center",
            va="center",
            fontsize=11,
            bbox={"boxstyle": "round,pad=0.35", "fc": "#dbe9f6", "ec": "#4a7fb5"},
        )
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.6, len(LAYERS) - 0.4)
    ax.set_yticks(range(len(LAYERS)), [f"layer {r}" for r in range(len(LAYERS))])
    ax.set_xticks([])
    for side in ("top", "right", "bottom"):
        ax.spines[side].set_visible(False)
    ax.set_title("pneulaunch: who imports whom (arrows point down only)")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def update_document(document: Path, edges: dict[str, set[str]]) -> None:
    """Replace the text between the markers of ``document`` with :func:`mermaid`'s graph."""
    text = document.read_text(encoding="utf-8")
    head, _, rest = text.partition(BEGIN)
    _, _, tail = rest.partition(END)
    document.write_text(f"{head}{BEGIN}\n{mermaid(edges)}\n{END}{tail}", encoding="utf-8")


if __name__ == "__main__":
    edges = graph()
    if "--write" in sys.argv:
        docs = PACKAGE.parents[1] / "docs"
        update_document(docs / "architecture.md", edges)
        draw(edges, docs / "architecture.png")
    else:
        print(mermaid(edges))
    for problem in violations(edges):
        print("violation:", problem, file=sys.stderr)
