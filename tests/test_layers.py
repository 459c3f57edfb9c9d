"""The architecture in the tree: which top-level folder may import which, and no import circles.

    derive (symbolic) -> generated (the only bridge) -> solver (TDGL runtime), hydro (full hydrodynamics);
    rundir is shared run infrastructure; studies, bench and cli sit above them.

Every import of every module is read from its source with `ast` (module level and inside functions).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("derive", "generated", "rundir", "solver", "hydro", "studies", "bench", "cli")
ALLOWED = {
    "derive": set(),
    "generated": set(),
    "rundir": set(),
    "solver": {"generated", "rundir"},
    "hydro": {"rundir"},
    "studies": {"derive", "generated", "rundir", "solver", "hydro"},
    "bench": {"generated", "rundir", "solver", "hydro"},
    "cli": {"generated", "rundir", "solver", "hydro", "studies", "bench"},
}
"""What each package may import besides itself (and the standard library and third-party packages)."""


def module_name(path: Path, root: Path) -> str:
    rel = path.relative_to(root).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return "shearband." + ".".join(parts)


def imports(path: Path, root: Path) -> set[str]:
    """The shearband modules a source file imports, absolute and relative, resolved to module names."""
    tree = ast.parse(path.read_text(), filename=str(path))
    here = module_name(path, root)
    package = here if path.name == "__init__.py" else here.rsplit(".", 1)[0]
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("shearband.")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                target = f"{base}.{node.module}" if node.module else base
            else:
                target = node.module or ""
            if not target.startswith("shearband."):
                continue
            out.add(target)
            for a in node.names:  # `from shearband.solver import runner` imports a module
                candidate = f"{target}.{a.name}"
                if _exists(candidate, root):
                    out.add(candidate)
    return out


def _exists(module: str, root: Path) -> bool:
    rel = Path(*module.split(".")[1:])
    return (root / rel).with_suffix(".py").is_file() or (root / rel / "__init__.py").is_file()


def graph(root: Path = ROOT) -> dict[str, set[str]]:
    g = {}
    for pkg in PACKAGES:
        for path in sorted((root / pkg).rglob("*.py")):
            g[module_name(path, root)] = {m for m in imports(path, root) if _exists(m, root)}
    return g


def layer_violations(g: dict[str, set[str]]) -> list[str]:
    bad = []
    for mod, deps in g.items():
        pkg = mod.split(".")[1]
        for d in deps:
            other = d.split(".")[1]
            if other != pkg and other not in ALLOWED[pkg]:
                bad.append(f"{mod} imports {d}")
    return sorted(bad)


def cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """Every import circle found by depth-first search (one representative per back edge)."""
    state: dict[str, int] = {}
    stack: list[str] = []
    found = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for d in sorted(g.get(m, ())):
            if d == m:
                continue
            if state.get(d) == 1:
                found.append(stack[stack.index(d):] + [d])
            elif d not in state:
                visit(d)
        stack.pop()
        state[m] = 2

    for m in sorted(g):
        if m not in state:
            visit(m)
    return found


def test_every_package_imports_only_the_layers_below_it():
    assert layer_violations(graph()) == []


def test_there_are_no_import_circles():
    assert cycles(graph()) == []


def test_derive_never_imports_a_runtime_layer():
    g = graph()
    reached = {d.split(".")[1] for m, deps in g.items() if m.startswith("shearband.derive") for d in deps}
    assert reached <= {"derive"}


@pytest.mark.parametrize(
    "package,line,expected",
    [
        ("derive", "from shearband.solver import runner\n", "imports shearband.solver.runner"),
        ("solver", "from shearband.hydro import hydro1d\n", "imports shearband.hydro.hydro1d"),
    ],
)
def test_the_check_catches_a_forbidden_import(tmp_path, package, line, expected):
    """The same check on a copy of the tree with one bad import added fails, naming it."""
    import shutil

    for pkg in PACKAGES:
        shutil.copytree(ROOT / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns("*.so", "*.c", "__pycache__"))
    (tmp_path / package / "zz_bad.py").write_text(line)
    assert layer_violations(graph(ROOT)) == []
    assert any(expected in v for v in layer_violations(graph(tmp_path)))


def test_the_check_catches_a_circle(tmp_path):
    g = {"shearband.solver.a": {"shearband.solver.b"}, "shearband.solver.b": {"shearband.solver.a"}}
    assert cycles(g) == [["shearband.solver.a", "shearband.solver.b", "shearband.solver.a"]]
