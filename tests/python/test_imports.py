"""The package's structure, read from its source with ast: the import
graph between its modules has no cycle, no module imports another's private
(underscored) names, imports inside functions are only of the optional heavy
dependencies, and no module is over 700 lines."""
from __future__ import annotations

import ast
from pathlib import Path
from typing import Dict, List, Set, Tuple

PACKAGE = Path(__file__).resolve().parents[2] / "bindings" / "python" / "poe"
MODULES = {p.stem: p for p in sorted(PACKAGE.glob("*.py"))}
# Imported where they are used, so that the package works without them.
OPTIONAL = {"cv2", "matplotlib", "matplotlib.pyplot", "pyarrow", "pyarrow.parquet",
            "distributed", "imageio_ffmpeg"}
MAX_LINES = 700

Import = Tuple[str, List[str], int, bool]  # module imported, names, line, inside a function


def _type_checking(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)


def imports(path: Path) -> List[Import]:
    """The imports of a module, outside `if TYPE_CHECKING:` blocks; relative
    ones as the package's module names ("" for the package itself)."""
    out: List[Import] = []

    def walk(node: ast.AST, in_function: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if _type_checking(child):
                continue
            inner = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef,
                                                      ast.Lambda))
            if isinstance(child, ast.ImportFrom):
                names = [a.name for a in child.names]
                module = child.module or ""
                if child.level == 0:
                    out.append((module, names, child.lineno, inner))
                elif module:
                    out.append((f".{module}", names, child.lineno, inner))
                else:  # from . import a, b: the modules a and b
                    out.extend((f".{name}", [], child.lineno, inner) for name in names)
            elif isinstance(child, ast.Import):
                out.extend((a.name, [], child.lineno, inner) for a in child.names)
            walk(child, inner)

    walk(ast.parse(path.read_text(), str(path)), False)
    return out


def graph() -> Dict[str, Set[str]]:
    """Module -> the package's modules it imports."""
    edges: Dict[str, Set[str]] = {}
    for name, path in MODULES.items():
        edges[name] = set()
        for module, _, _, _ in imports(path):
            if module.startswith("."):
                target = module[1:] or "__init__"
                if target in MODULES:
                    edges[name].add(target)
    return edges


def test_the_package_is_found() -> None:
    assert {"__init__", "_model", "_problem", "_schema", "cli"} <= set(MODULES), sorted(MODULES)


def find_cycle(edges: Dict[str, Set[str]]) -> List[str]:
    """A cycle of the graph as [a, b, ..., a], or [] if there is none."""
    state: Dict[str, int] = {}  # 1: on the path, 2: done
    path: List[str] = []

    def visit(node: str) -> List[str]:
        state[node] = 1
        path.append(node)
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        path.pop()
        state[node] = 2
        return []

    for node in sorted(edges):
        if node not in state and (cycle := visit(node)):
            return cycle
    return []


def test_no_import_cycles() -> None:
    cycle = find_cycle(graph())
    assert not cycle, f"import cycle: {' -> '.join(cycle)}"


def test_no_private_names_imported_from_other_modules() -> None:
    bad = []
    for name, path in MODULES.items():
        for module, names, line, _ in imports(path):
            if not module.startswith(".") or not module[1:]:
                continue
            for imported in names:
                if imported.startswith("_") and not imported.startswith("__") and \
                        imported not in MODULES:
                    bad.append(f"{path.name}:{line}: from {module} import {imported}")
    assert not bad, "private names imported from another module:\n" + "\n".join(bad)


def test_imports_inside_functions_only_defer_optional_dependencies() -> None:
    bad = [f"{path.name}:{line}: {module or '.'}"
           for path in MODULES.values() for module, _, line, inner in imports(path)
           if inner and module not in OPTIONAL]
    assert not bad, ("imports inside functions (only the optional " +
                     ", ".join(sorted(OPTIONAL)) + " belong there):\n" + "\n".join(bad))


def test_no_module_is_over_700_lines() -> None:
    long = {p.name: n for p in MODULES.values()
            if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, f"modules over {MAX_LINES} lines: {long}"


def test_the_checks_see_a_cycle_and_the_imports(tmp_path: Path) -> None:
    """The cycle finder on a small graph, the walker on a module made to
    break the rules."""
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) == []
    bad = tmp_path / "bad.py"
    bad.write_text("from . import _x\nfrom ._y import _private\n\n"
                   "def f():\n    from .z import g\n    import cv2\n")
    found = imports(bad)
    assert (".z", ["g"], 5, True) in found and ("cv2", [], 6, True) in found
    assert ("._x", [], 1, False) in found and ("._y", ["_private"], 2, False) in found
