"""Imports at module level, and no import cycles, read from the source of
compiler/, runtime/, src/recompile/ and kb/.

A function-level import hides a dependency from the reader and from the
layering walk's intent (an import cycle, a module using rdflib after the
"loads without rdflib" check imported it); it is kept only where a heavy
dependency must not load on a path that does not need it (PyBullet, placo,
casadi, Pillow, ffmpeg for the simulation; rdflib, lark and py_trees
for the drivers, which load without them; the knowledge base's store), each
with a comment saying so. `from __future__` lines are not counted.

Cycles are looked for among module-level imports (those a module runs when it
is imported; `if TYPE_CHECKING:` blocks run never and are left out), one edge
per imported module of the package: `from X import y` is an edge to X.y when
that is a module, else to X. Importing a submodule runs its package's
`__init__` first, but that is no edge: a package's `__init__` may import its
own submodules.
"""
from __future__ import annotations

import ast
from pathlib import Path

from test_layering import ROOT, _module_name, _sources

FOLDERS = ("compiler", "runtime", "src/recompile", "kb")
# The share of function-level imports the sources may have.
MAX_SHARE = 0.08


def _function_level(node: ast.AST, parents: dict) -> bool:
    while (node := parents.get(node)) is not None:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            return True
    return False


def _type_checking_only(node: ast.AST, parents: dict) -> bool:
    while (node := parents.get(node)) is not None:
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            return True
    return False


def _statements(path: Path):
    """(import statement, is inside a function, is under `if TYPE_CHECKING:`)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    parents = {child: node for node in ast.walk(tree) for child in ast.iter_child_nodes(node)}
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            if isinstance(node, ast.ImportFrom) and node.module == "__future__":
                continue
            yield node, _function_level(node, parents), _type_checking_only(node, parents)


def _all_sources() -> list[Path]:
    return [path for folder in FOLDERS for path in _sources(folder)]


def test_imports_are_at_module_level():
    inside = []
    total = 0
    for path in _all_sources():
        for node, in_function, _ in _statements(path):
            total += 1
            if in_function:
                inside.append(f"{path.relative_to(ROOT)}:{node.lineno}: {ast.unparse(node)}")
    assert total > 500  # the walker sees the sources
    share = len(inside) / total
    assert share <= MAX_SHARE, (f"{len(inside)} of {total} imports ({share:.1%}) are inside functions, "
                                f"more than {MAX_SHARE:.0%}:\n" + "\n".join(inside))


def _module_graph() -> dict[str, set[str]]:
    paths = _all_sources()
    names = {_module_name(path)[0] for path in paths}
    graph: dict[str, set[str]] = {}
    for path in paths:
        name, is_package = _module_name(path)
        package = name if is_package else name.rpartition(".")[0]
        edges = graph.setdefault(name, set())
        for node, in_function, type_checking in _statements(path):
            if in_function or type_checking:
                continue
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            else:
                if node.level:
                    parts = package.split(".")
                    base = ".".join(parts[:len(parts) - node.level + 1] + ([node.module] if node.module else []))
                else:
                    base = node.module
                targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in names else base
                           for alias in node.names]
            edges.update(t for t in targets if t in names and t != name)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_no_import_cycles():
    graph = _module_graph()
    assert "recompile.compiler.frontend.imports" in graph["recompile.compiler.frontend"]  # the walker sees edges
    assert _cycles(graph) == []


def test_the_cycle_finder_sees_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []
