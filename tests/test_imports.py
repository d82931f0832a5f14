"""The package's layout, read from its source: imports go one way (math and models at the
bottom, then the plan and its configuration, the systems, the station and diagram, one catch,
the batch engine, the studies, the CLI on top), with no cycle, every catchbot import at a
module's top (the CLI alone defers its heavy ones), and modules that fit in a head."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "catchbot"

#: Each module's layer: a module may import catchbot modules of its own layer or below.
LAYERS = {
    0: {  # pure math, physical numbers and the models' files
        "ballistics",
        "kinematics",
        "estimation",
        "drag",
        "contact",
        "sensing",
        "prediction",
        "metrics",
        "touch",
        "arm_model",
        "dynamics",
        "clearance",
        "losses",
        "yaw",
    },
    1: {
        "planning",
        "throwing",
        "contract",
        "control_config",
        "scenario",
    },  # the plan, the ports' values, the configuration
    2: {"systems"},  # one LeafSystem per concept
    3: {"scene", "diagram", "run_logs"},  # the station and the catch diagram
    4: {"experiment", "measurement", "render"},  # one catch and what it measured
    5: {"batch"},  # many catches, crash-safe
    6: {
        "throw_report",
        "throw_study",
        "rally",
        "grid",
        "region",
        "sweep",
        "convergence",
        "camera_study",
        "bounce",
        "report",
        "plots",
    },
    7: {"cli", "cli_common", "cli_batch", "cli_interrupt", "cli_studies", "notebook", "__main__"},
}
#: Modules over MAX_LINES and why they are not split.
LONG_MODULES: dict[str, str] = {}
MAX_LINES = 500


def _modules() -> dict[str, Path]:
    """'catchbot.a.b' -> its file, for every module of the package."""
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _catchbot_imports(tree: ast.Module, module: str, is_package: bool):
    """(the catchbot modules a module imports, with the node), top level or not."""
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against the module's package
                base = module.split(".")
                base = base if is_package else base[:-1]
                base = base[: len(base) - (node.level - 1)]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            if name.split(".")[0] == "catchbot":
                yield name, node
                for alias in node.names:  # `from catchbot import metrics` imports a module
                    yield f"{name}.{alias.name}", node
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "catchbot":
                    yield alias.name, node


def _graph():
    modules = _modules()
    graph: dict[str, set[str]] = {m: set() for m in modules}
    nested: list[str] = []
    for module, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        top = {id(n) for n in tree.body}
        for name, node in _catchbot_imports(tree, module, path.name == "__init__.py"):
            if id(node) not in top:
                nested.append(f"{module}:{node.lineno} imports {name}")
            # The module itself, or the nearest package that exists (a name inside it).
            while name and name not in modules:
                name = name.rpartition(".")[0]
            if name and name != module and name != "catchbot":
                graph[module].add(name)
    return graph, nested


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of the import graph, or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                return stack[stack.index(n) :] + [n]
            if n not in state:
                found = visit(n)
                if found:
                    return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


def _layer(module: str) -> int:
    top = module.split(".")[1] if "." in module else module
    for layer, names in LAYERS.items():
        if top in names:
            return layer
    raise AssertionError(f"{module} has no layer in tests/test_imports.py's LAYERS")


def test_the_import_graph_has_no_cycle():
    graph, _ = _graph()
    # A package's __init__ re-exports its modules: an edge into it is an edge into them, and
    # its own edges are theirs, so the graph is checked with the package and its modules apart.
    assert _cycle(graph) is None, " -> ".join(_cycle(graph))


def test_the_cycle_check_finds_a_cycle():
    """Negative control: a graph with a cycle, and the package's graph with one edge added
    against the layers (the trajectory source importing the diagram)."""
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    graph, _ = _graph()
    graph["catchbot.diagram"].add("catchbot.systems.trajectory_source")
    graph["catchbot.systems.trajectory_source"].add("catchbot.diagram")
    assert _cycle(graph) is not None


def test_imports_go_down_the_layers():
    graph, _ = _graph()
    upward = [
        f"{m} (layer {_layer(m)}) imports {n} (layer {_layer(n)})"
        for m, names in sorted(graph.items())
        for n in sorted(names)
        if _layer(n) > _layer(m)
    ]
    assert upward == []


def test_catchbot_imports_are_at_the_top_of_every_module_but_the_clis():
    """The command line defers its heavy imports (pydrake, the studies) so that --help and a
    usage error answer at once."""
    _, nested = _graph()
    assert [n for n in nested if not n.startswith(("catchbot.cli:", "catchbot.cli_"))] == []


@pytest.mark.parametrize("module", sorted(_modules()))
def test_modules_fit_in_a_head(module):
    lines = len(_modules()[module].read_text(encoding="utf-8").splitlines())
    assert lines <= MAX_LINES or module in LONG_MODULES, (
        f"{module} has {lines} lines (at most {MAX_LINES}, or a reason in LONG_MODULES)"
    )
