"""The import graph of ``selfmotion`` is a DAG, and every function-local import says why it is lazy.

The graph is built from the AST of every module: module-level and function-local imports (``TYPE_CHECKING``
blocks excluded, they never run). Importing ``a.b.c`` runs the packages ``a.b`` and ``a`` first, so an import
also depends on every package above its target that is not already above the importer (those have run).
A function-local import that closes a cycle only hides it until the function runs; it is a cycle here.
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parent.parent / "src"

# Function-local imports of selfmotion modules kept for start-up time: the target (or a module it imports) pulls
# in a heavy or optional dependency that ``import selfmotion`` and most commands never need. Any other
# function-local import of a selfmotion module is a failure (move it to the top of the module).
LAZY_FOR_START_UP = {
    "selfmotion.cli": "each command's machinery is imported when the command runs (start-up time of --help)",
    "selfmotion.robots.urdf": "Pinocchio: a planar arm never needs it",
    "selfmotion.robots.urdf_model": "Pinocchio",
    "selfmotion.robots.mjcf": "Pinocchio and MuJoCo",
    "selfmotion.robots.catalog": "resolves the robot description packages of every catalog entry",
    "selfmotion.engines": "MuJoCo: only the MuJoCo engine needs it",
    "selfmotion.plotting": "Matplotlib",
    "selfmotion.report": "Matplotlib / Plotly",
    "selfmotion.robot_view": "Matplotlib / Plotly",
    "selfmotion.kinematics.planar_kernels": "numba compiles on first use (seconds), not with selfmotion",
    "selfmotion.curves.step_kernels": "numba compiles on first use (seconds), not with selfmotion",
    "selfmotion.atlases.analysis": "SciPy (curve analysis): an atlas is read without it",
    "selfmotion.paper.mujoco_claims": "MuJoCo",
}


def _modules() -> dict[str, tuple[Path, bool]]:
    modules = {}
    for path in SRC.rglob("*.py"):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        modules[".".join(parts[:-1] if is_package else parts)] = (path, is_package)
    return modules


def _absolute(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    skipped: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skipped.update(id(child) for stmt in node.body for child in ast.walk(stmt))
    return skipped


def import_graph() -> dict[str, dict[str, bool]]:
    """``{importer: {imported: local}}`` where ``local`` is True when every import of it is inside a function."""
    modules = _modules()
    graph: dict[str, dict[str, bool]] = {}
    for module, (path, is_package) in modules.items():
        tree = ast.parse(path.read_text())
        skipped = _type_checking_nodes(tree)
        above = {".".join(module.split(".")[:i]) for i in range(1, module.count(".") + 2)}
        edges: dict[str, bool] = {}

        def add(target: str, local: bool) -> None:
            parts = target.split(".")
            for i in range(1, len(parts) + 1):
                name = ".".join(parts[:i])
                if name == module or name not in modules or (i < len(parts) and name in above):
                    continue
                edges[name] = local and edges.get(name, True)

        def visit(node: ast.AST, local: bool) -> None:
            for child in ast.iter_child_nodes(node):
                if id(child) in skipped:
                    continue
                inner = local or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
                if isinstance(child, ast.Import):
                    for alias in child.names:
                        add(alias.name, inner)
                elif isinstance(child, ast.ImportFrom):
                    base = _absolute(module, is_package, child)
                    for alias in child.names:
                        add(f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base, inner)
                visit(child, inner)

        visit(tree, False)
        graph[module] = edges
    return graph


def cycles(graph: dict[str, dict[str, bool]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def connect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph.get(v, {}):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            connect(v)
    return found


def _under(name: str, prefixes: set[str] | dict[str, str]) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def _above(name: str, prefixes: dict[str, str]) -> bool:
    """``name`` is a package above a lazy module (the package runs when the module is imported)."""
    return any(p.startswith(name + ".") for p in prefixes)


def test_the_graph_sees_module_level_local_and_package_imports():
    graph = import_graph()
    assert graph["selfmotion.simulation.run"]["selfmotion.errors"] is False  # module level
    assert graph["selfmotion.cli"]  # the CLI imports its commands
    assert any(graph[m].get("selfmotion.robots.urdf") for m in graph)  # a local Pinocchio import is seen as local
    assert not graph["selfmotion.errors"]  # the bottom layer imports nothing of selfmotion


def test_the_import_graph_has_no_cycle():
    found = cycles(import_graph())
    assert not found, "import cycles (a local import inside one of these closes a loop):\n" + "\n".join(
        " <-> ".join(c) for c in found)


def test_every_function_local_import_is_for_start_up_time():
    offenders = [f"{importer} -> {target}" for importer, edges in sorted(import_graph().items())
                 for target, local in sorted(edges.items())
                 if local and not _under(importer, {"selfmotion.cli"})
                 and not _under(target, LAZY_FOR_START_UP) and not _above(target, LAZY_FOR_START_UP)]
    assert not offenders, "move these imports to module level, or say in LAZY_FOR_START_UP why they wait:\n" + \
        "\n".join(offenders)


def test_a_cycle_is_found():
    graph = {"a": {"b": False}, "b": {"c": True}, "c": {"a": False}, "d": {"a": False}}
    assert cycles(graph) == [["a", "b", "c"]]
    assert cycles({"a": {"b": True}, "b": {}}) == []
