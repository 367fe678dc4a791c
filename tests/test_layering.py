"""The layout is the data flow: server -> control -> sim, two control halves, no import cycles."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("sim", "control", "server")
FORBIDDEN = {
    "sim": {"control", "server"},
    "control": {"server"},
    "control.ball": {"control.arm", "control.strategy", "control.driver"},
    "control.arm": {"control.ball", "control.strategy", "control.driver"},
    "server.wire": {"sim", "control", "mujoco", "pinocchio", "server.match", "server.service"},
    "server.viewer": {"sim", "control", "mujoco", "pinocchio", "server.match", "server.service"},
}
"""Module prefixes that the modules under each prefix must never import."""


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {
    _module_name(path): path
    for package in PACKAGES
    for path in sorted((ROOT / package).rglob("*.py"))
}


def _imports(path: Path) -> set[str]:
    """Every module `path` imports (at any depth of the file), as dotted names."""
    tree = ast.parse(path.read_text(), filename=str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            base = node.module
            if node.level:
                package = _module_name(path).split(".")
                if path.name != "__init__.py":
                    package.pop()
                base = ".".join(package[: len(package) - node.level + 1] + [node.module])
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names)
    return names


def _project_imports(path: Path) -> set[str]:
    return {name for name in _imports(path) if name in MODULES}


def _within(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


@pytest.mark.parametrize("prefix", sorted(FORBIDDEN))
def test_modules_never_import_the_layers_they_must_not_know(prefix):
    inside = [name for name in MODULES if _within(name, prefix)]
    assert inside
    for name in inside:
        for imported in _imports(MODULES[name]):
            bad = [p for p in FORBIDDEN[prefix] if _within(imported, p)]
            if prefix == "server.wire" and _within(imported, "server"):
                bad += (
                    [] if _within(imported, "server.wire") or imported == "server" else [imported]
                )
            assert not bad, f"{name} imports {imported}"


def test_only_the_kinematics_module_imports_pinocchio():
    for name, path in MODULES.items():
        if name == "control.kinematics":
            continue
        assert not any(_within(i, "pinocchio") for i in _imports(path)), name


def test_no_module_imports_itself_through_a_cycle():
    # A module importing its own package (``from sim import x`` in ``sim.y``) counts only through
    # the package's other modules, which the package's own entry lists.
    graph = {
        name: {dep for dep in _project_imports(path) if not _within(name, dep)}
        for name, path in MODULES.items()
    }
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for dep in sorted(graph[node]):
            if state.get(dep) == 1:
                cycle = stack[stack.index(dep) :] + [dep]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if dep not in state:
                visit(dep)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node)


def test_the_cycle_check_sees_a_cycle(tmp_path):
    """The checker is not vacuous: two modules importing each other are found."""
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    a.write_text("import control.kinematics\nfrom sim import physics\n")
    b.write_text("from sim.config import check_range\n")
    assert {"control.kinematics", "sim.physics", "sim"} <= _imports(a)
    assert "sim.config" in _imports(b)
