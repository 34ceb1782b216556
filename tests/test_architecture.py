"""The layers of the package, read from its imports (pneulaunch._architecture)."""

from pathlib import Path

import pytest

from pneulaunch import _architecture as arch

DOCS = Path(__file__).resolve().parents[1] / "docs"

# TEMPORARY (issue 22, item 5): files and folders of the package being rewritten now, whose long
# functions are split in that rewrite rather than here. Remove each entry as its rewrite lands;
# the list is meant to end empty.
BEING_REWRITTEN: tuple[str, ...] = ()  # files excused while being rewritten: none left


@pytest.fixture(scope="module")
def edges():
    return arch.graph()


def test_every_import_points_down_and_there_are_no_cycles(edges):
    assert arch.violations(edges) == []


def test_the_graph_sees_lazy_and_type_checking_imports(edges):
    assert "pneulaunch.plotting" in edges["pneulaunch.result"]  # imported inside Result.save
    assert "pneulaunch.events" in edges["pneulaunch.plotting"]  # under TYPE_CHECKING
    assert "pneulaunch.physics.valve" in edges["pneulaunch.model"]  # from pneulaunch.physics import valve


def test_the_model_imports_only_the_parts_physics_and_the_gas_states(edges):
    assert {arch.group_of(m) for m in edges["pneulaunch.model"]} == {"parts", "physics", "thermo"}
    assert {arch.group_of(m) for m in edges["pneulaunch.thermo"]} == {"parts", "physics"}
    assert edges["pneulaunch.parts"] == set()  # the declaration imports nothing of the package


def test_the_batch_solver_reads_no_config(edges):
    """The solvers run parameters: designs by config key are pneulaunch.designs, a config's
    launch pneulaunch.simulation."""
    config_side = {"pneulaunch.config", "pneulaunch.parameters", "pneulaunch.overrides"}
    for name in ("batch", "_kernel", "compiled", "_unowned", "steps", "reference", "integrand"):
        assert not edges[f"pneulaunch.solvers.{name}"] & config_side, name
    assert "pneulaunch.solvers.batch" in edges["pneulaunch.designs"]
    assert "pneulaunch.solvers.reference" in edges["pneulaunch.simulation"]
    assert not edges["pneulaunch.solvers.reference"] & {"pneulaunch.result"}


def test_an_upward_import_and_a_cycle_are_reported():
    bad = {"pneulaunch.model": {"pneulaunch.config"}, "pneulaunch.config": {"pneulaunch.units"}}
    assert any(
        "pneulaunch.model (model, layer 3) imports pneulaunch.config" in v for v in arch.violations(bad)
    )
    looped = {"pneulaunch.cfd.a": {"pneulaunch.cfd.b"}, "pneulaunch.cfd.b": {"pneulaunch.cfd.a"}}
    assert arch.cycles(looped) == [["pneulaunch.cfd.a", "pneulaunch.cfd.b", "pneulaunch.cfd.a"]]


def test_docs_show_the_graph_of_the_code(edges):
    text = (DOCS / "architecture.md").read_text(encoding="utf-8")
    assert arch.mermaid(edges) in text, "run: python -m pneulaunch._architecture --write"


def test_no_source_file_is_over_500_lines():
    long = {
        name: n for name, path in arch.modules().items() if (n := len(path.read_text().splitlines())) > 500
    }
    assert long == {}


def test_every_function_over_80_lines_says_why():
    """A reader can hold a function of about 80 lines; a longer one states at its top, in a
    ``# long:`` comment, why it stays whole (the files of BEING_REWRITTEN aside, for now)."""
    long = {}
    for path in sorted(arch.PACKAGE.rglob("*.py")):
        relative = path.relative_to(arch.PACKAGE).as_posix()
        if not relative.startswith(BEING_REWRITTEN):
            for name, line, length in arch.long_functions(path.read_text(encoding="utf-8")):
                long[f"{relative}:{line} {name}"] = length
    assert long == {}, (
        f"split these, or give a '# long:' reason at their top (limit {arch.MAX_FUNCTION_LINES})"
    )


def test_a_long_function_is_found_unless_it_says_why_at_its_top():
    n = arch.MAX_FUNCTION_LINES
    body = "".join(f"    x{k} = {k}\n" for k in range(n))  # with the def and a docstring: n + 1 lines
    source = (
        f'def plain():\n    """Doc."""\n{body}\n'
        f'class Holder:\n    def method(self):\n        """Doc."""\n{body.replace("    ", "        ")}\n'
        f'def reasoned():\n    """Doc."""\n    # long: one pass over the state, kept whole\n{body}\n'
        f'def buried():\n    """Doc."""\n    x = 0\n    # long: too far down to count\n{body}\n'
        f"def just_short():\n{body}"
    )
    found = [(name, length) for name, _, length in arch.long_functions(source)]
    assert found == [("plain", n + 1), ("Holder.method", n + 1), ("buried", n + 3)]


def test_the_files_being_rewritten_exist():
    assert [entry for entry in BEING_REWRITTEN if not (arch.PACKAGE / entry).exists()] == []
