"""The package's architecture: rooms import one way, no module imports itself round a circle, folders stay small.

The runtime must stay free of robot imports so it can drive a real arm. Every import counts, also those
inside functions and under ``TYPE_CHECKING``: a circle that only type checkers see is still a circle a
reader has to untangle.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("ktdsl", "cli")
RUNTIME_FORBIDDEN = {"mujoco", "pinocchio", "ktdsl.robot", "cli"}
MAX_MODULES_PER_FOLDER = 12
SMALL_FOLDER_TREES = (*PACKAGES, "tests")
"""The trees whose every folder stays within ``MAX_MODULES_PER_FOLDER`` (tests too, so they can mirror the rooms)."""

ROBOT_ROOMS = {
    "geometry": set(),
    "media": set(),
    "arms": set(),
    "sim": {"geometry", "media", "arms"},
    "control": {"geometry", "sim", "arms"},
    "learning": {"geometry"},
    "people": {"geometry", "sim"},
    "judging": {"geometry", "sim"},
    "franka": {"geometry", "learning"},
    "manager": {"geometry", "sim", "control", "learning", "people", "judging", "media", "arms", "franka"},
}
"""The rooms of ``ktdsl/robot/`` and the rooms each may import (the README's Layout section draws them)."""


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def all_modules() -> dict[str, Path]:
    return {module_name(path): path for package in PACKAGES for path in sorted((ROOT / package).rglob("*.py"))}


def imported_names(path: Path) -> set[str]:
    """Every dotted name ``path`` imports; ``from a.b import c`` gives both ``a.b`` and ``a.b.c``."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return names


def project_imports(path: Path, modules: dict[str, Path]) -> set[str]:
    """The project's modules and packages that ``path`` imports (importing ``a.b.c`` runs ``a.b`` too)."""
    return {name for name in imported_names(path) if name in modules}


def test_runtime_imports_no_robot_code():
    runtime = ROOT / "ktdsl" / "runtime"
    offenders = {
        str(path.relative_to(runtime)): sorted(
            name
            for name in imported_names(path)
            if any(name == f or name.startswith(f + ".") for f in RUNTIME_FORBIDDEN)
        )
        for path in runtime.rglob("*.py")
    }
    assert {path: names for path, names in offenders.items() if names} == {}


def import_circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm), sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    circles: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for successor in sorted(graph.get(node, ())):
            if successor not in index:
                visit(successor)
                low[node] = min(low[node], low[successor])
            elif successor in on_stack:
                low[node] = min(low[node], index[successor])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return sorted(circles)


def test_no_import_circles_between_modules():
    modules = all_modules()
    graph = {name: project_imports(path, modules) - {name} for name, path in modules.items()}
    assert import_circles(graph) == []


def test_import_circles_are_found():
    assert import_circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert import_circles({"a": {"b"}, "b": set()}) == []


def test_robot_rooms_import_one_way():
    modules = all_modules()
    assert {p.name for p in (ROOT / "ktdsl" / "robot").iterdir() if p.is_dir() and p.name != "__pycache__"} >= set(
        ROBOT_ROOMS
    )
    wrong = []
    for name, path in modules.items():
        parts = name.split(".")
        if parts[:2] != ["ktdsl", "robot"] or len(parts) < 3:
            continue
        room = parts[2]
        for target in project_imports(path, modules):
            target_parts = target.split(".")
            if target_parts[:2] == ["ktdsl", "robot"] and len(target_parts) > 2 and target_parts[2] != room:
                if target_parts[2] not in ROBOT_ROOMS.get(room, set()):
                    wrong.append(f"{name} imports {target}")
    assert wrong == []


def test_no_folder_holds_more_than_12_modules():
    crowded = {
        str(folder.relative_to(ROOT)): count
        for tree in SMALL_FOLDER_TREES
        for folder in [ROOT / tree, *(ROOT / tree).rglob("*")]
        if folder.is_dir() and (count := len(list(folder.glob("*.py")))) > MAX_MODULES_PER_FOLDER
    }
    assert crowded == {}


def test_only_the_cli_imports_the_studio():
    modules = all_modules()
    importers = sorted(
        name
        for name, path in modules.items()
        if not name.startswith(("ktdsl.studio", "cli"))
        and any(target.startswith("ktdsl.studio") for target in project_imports(path, modules))
    )
    assert importers == []
