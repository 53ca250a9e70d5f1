"""The packages form layers and the data flows one way: a module imports only its own package
and the packages below it, and no modules or sub-packages import each other in a cycle.

Every import counts, those inside functions too (lazy imports still tie the layers); imports
under ``if TYPE_CHECKING:`` count for the layers but not for cycles.
"""

from __future__ import annotations

import ast
import importlib
import os
import subprocess
import sys
from collections import defaultdict
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

BELOW: dict[str, set[str]] = {
    "core": set(),
    "teleop": {"core"},
    "recorder": {"core", "teleop"},
    "dataset": {"core", "teleop", "recorder"},
    "viewer": {"core", "teleop", "recorder", "dataset"},
    "adapter": {"core", "teleop", "recorder", "dataset"},
    "study": {"core", "teleop", "recorder", "dataset", "adapter"},
    "vtb": {"core", "teleop", "recorder", "dataset", "viewer", "adapter", "study"},
}
"""What each package may import besides itself, lowest layer first."""


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


@cache
def modules() -> dict[str, Path]:
    paths = (path for package in BELOW for path in sorted((ROOT / package).rglob("*.py")))
    return {_module_name(path): path for path in paths}


def _type_checking_lines(tree: ast.Module) -> set[int]:
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for child in node.body:
                lines.update(range(child.lineno, (child.end_lineno or child.lineno) + 1))
    return lines


def _resolve(name: str) -> str | None:
    """The project module ``name`` refers to: itself, or the nearest enclosing module."""
    known = modules()
    while name and name not in known:
        name = name.rpartition(".")[0]
    return name or None


@cache
def imports() -> dict[str, list[tuple[str, bool]]]:
    """Each module's project imports: (module imported, whether only for type checking)."""
    found: dict[str, list[tuple[str, bool]]] = {}
    for module, path in modules().items():
        tree = ast.parse(path.read_text(), str(path))
        typing_only = _type_checking_lines(tree)
        edges: list[tuple[str, bool]] = []
        for node in ast.walk(tree):
            names: list[str] = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = module.split(".")[: len(module.split(".")) - node.level + 1]
                    if path.name != "__init__.py":
                        base = base[:-1]
                    prefix = ".".join(base + ([node.module] if node.module else []))
                else:
                    prefix = node.module or ""
                names = [f"{prefix}.{alias.name}" for alias in node.names]
            for name in names:
                target = _resolve(name)
                if target is not None and target != module:
                    edges.append((target, node.lineno in typing_only))
        found[module] = edges
    return found


def test_every_package_is_scanned() -> None:
    assert {m.split(".")[0] for m in modules()} == set(BELOW)


def test_no_module_imports_a_package_above_its_own() -> None:
    upward = [
        f"{module} imports {target}"
        for module, edges in imports().items()
        for target, _ in edges
        if target.split(".")[0] != module.split(".")[0]
        and target.split(".")[0] not in BELOW[module.split(".")[0]]
    ]
    assert upward == []


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one node (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for nxt in graph.get(node, ()):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                top = stack.pop()
                on_stack.discard(top)
                component.append(top)
                if top == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def _runtime_graph(group) -> dict[str, set[str]]:
    graph: dict[str, set[str]] = defaultdict(set)
    for module, edges in imports().items():
        for target, typing_only in edges:
            a, b = group(module), group(target)
            if not typing_only and a != b:
                graph[a].add(b)
    return graph


def test_the_cycle_finder_sees_a_cycle() -> None:
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_import_cycle_between_modules() -> None:
    assert _cycles(_runtime_graph(lambda module: module)) == []


def _sub_package(module: str) -> str:
    """``teleop.robot.follower`` -> ``teleop.robot``; a top-level module stays itself."""
    parts = module.split(".")
    for depth in range(len(parts), 1, -1):
        if (ROOT.joinpath(*parts[:depth]) / "__init__.py").is_file():
            return ".".join(parts[:depth])
    return module


def test_no_import_cycle_between_sub_packages() -> None:
    assert _cycles(_runtime_graph(_sub_package)) == []


STUDY_PARTS = ("methods", "training", "evaluation", "corrections", "analysis", "recipes")
"""The study's sub-packages; ``recipes`` (collection recipes) runs the study's stages, so it
sits above ``benchmark``."""


def test_the_layer_packages_import() -> None:
    names = ("core.errors", "core.executors.factory", "teleop.robot", "teleop.operator")
    for name in (*names, *(f"study.{part}" for part in STUDY_PARTS)):
        importlib.import_module(name)


def test_the_study_splits_into_its_sub_packages() -> None:
    found = {m.split(".")[1] for m in modules() if m.startswith("study.") and m.count(".") > 1}
    assert found == set(STUDY_PARTS)


def test_no_import_cycle_between_the_studys_sub_packages() -> None:
    """Within the study alone, its top-level modules (cli, benchmark, settings) each a node."""
    graph = {
        a: {b for b in targets if b.startswith("study")}
        for a, targets in _runtime_graph(_sub_package).items()
        if a.startswith("study")
    }
    assert _cycles(graph) == []


def test_core_sets_the_headless_environment_first() -> None:
    probe = "import os, sys, core.errors; print(os.environ['MUJOCO_GL'], 'mujoco' in sys.modules)"
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    out = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=True, env=env
    ).stdout
    assert out.split() == ["egl", "False"]
