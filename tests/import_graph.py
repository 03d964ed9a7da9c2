"""The import graph of the stiffpin package, read from its source (ast), for tests of its layering.

Every ``import`` counts, at module level or inside a function (a deferred import is still a
dependency). ``from stiffpin.viz import controls`` is an edge to the submodule
``stiffpin.viz.controls``; a package's own ``__init__`` is not counted as imported by its submodules.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "stiffpin"


def module_files(package: Path = PACKAGE) -> dict[str, Path]:
    """{dotted module name: its file} for every module of the package."""
    out = {}
    for path in sorted(package.rglob("*.py")):
        parts = path.relative_to(package.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def _imported(node: ast.AST, package_of_module: str) -> list[tuple[str, str | None]]:
    """(module, name imported from it or None) for one import statement."""
    if isinstance(node, ast.Import):
        return [(alias.name, None) for alias in node.names]
    if isinstance(node, ast.ImportFrom):
        base = node.module or ""
        if node.level:
            parts = package_of_module.split(".")
            parts = parts[: len(parts) - node.level + 1]
            base = ".".join(parts + ([base] if base else []))
        return [(base, alias.name) for alias in node.names]
    return []


def third_party_imports(package: Path = PACKAGE) -> dict[str, set[str]]:
    """{top-level name of every module imported from outside the standard library and the package: the files importing it}."""
    out: dict[str, set[str]] = {}
    for name, path in module_files(package).items():
        own = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            for module, _ in _imported(node, own):
                top = module.split(".")[0]
                if top and top not in sys.stdlib_module_names and top != package.name and not (isinstance(node, ast.ImportFrom) and node.level):
                    out.setdefault(top, set()).add(str(path.relative_to(package.parent)))
    return out


def import_graph(package: Path = PACKAGE) -> dict[str, set[str]]:
    """{module: the package's modules it imports}."""
    files = module_files(package)
    graph = {}
    for name, path in files.items():
        own = name if path.name == "__init__.py" else name.rpartition(".")[0]
        edges = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            for module, imported in _imported(node, own):
                if imported is not None and f"{module}.{imported}" in files:
                    edges.add(f"{module}.{imported}")
                elif module in files:
                    edges.add(module)
        graph[name] = edges - {name}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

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
