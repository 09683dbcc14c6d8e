"""The package's modules import each other without a cycle: each module stands on the ones it
imports, so the package reads bottom up.

Imports are read from the source with ``ast``: top-level and function-local ones, absolute
(``baxter_dh_cli.x``) and relative (``from . import x``, ``from ..export import y``). An import
of a name that is not a module (``from . import __version__``) is an import of the package's
``__init__``.
"""

from __future__ import annotations

import ast
from pathlib import Path

from paths import REPO

PACKAGE = "baxter_dh_cli"
ROOT = REPO / PACKAGE


def module_name(path: Path, root: Path = REPO) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(ROOT.rglob("*.py"))}


def _resolve(name: str, path: Path, node: ast.ImportFrom) -> str:
    """The absolute module an ``ImportFrom`` names (``from ..x import y`` -> package.x)."""
    if node.level == 0:
        return node.module or ""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for _ in range(node.level - 1):
        package = package.rpartition(".")[0]
    return f"{package}.{node.module}" if node.module else package


def imports(name: str, path: Path, known: dict[str, Path]) -> set[str]:
    """The package modules that module ``name`` imports, anywhere in its source."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(name, path, node)
            # ``from pkg import sub`` imports pkg.sub where sub is a module, else pkg itself.
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]
        else:
            continue
        for target in targets:
            # ``import a.b.c`` imports a.b.c (and its packages): the deepest module named.
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def graph() -> dict[str, set[str]]:
    known = modules()
    return {name: imports(name, path, known) for name, path in known.items()}


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges[v]):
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

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def test_the_package_has_no_import_cycle():
    edges = graph()
    found = cycles(edges)
    shown = "; ".join(
        " <-> ".join(c) + " (" + ", ".join(f"{a} -> {b}" for a in c for b in sorted(edges[a]) if b in c) + ")"
        for c in found
    )
    assert not found, f"import cycles: {shown}"


def test_the_walk_sees_relative_local_and_absolute_imports(tmp_path):
    # A package of its own, with one import of each kind, and a cycle through a function body.
    pkg = tmp_path / PACKAGE
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("__version__ = '1'\n")
    (pkg / "a.py").write_text("from . import b\n")
    (pkg / "b.py").write_text("def f():\n    from .sub import c\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "c.py").write_text("from .. import __version__\nimport baxter_dh_cli.a\n")
    known = {module_name(p, tmp_path): p for p in sorted(pkg.rglob("*.py"))}
    edges = {name: imports(name, path, known) for name, path in known.items()}
    assert edges[f"{PACKAGE}.a"] == {f"{PACKAGE}.b"}
    assert edges[f"{PACKAGE}.b"] == {f"{PACKAGE}.sub.c"}
    assert edges[f"{PACKAGE}.sub.c"] == {PACKAGE, f"{PACKAGE}.a"}
    assert cycles(edges) == [[f"{PACKAGE}.a", f"{PACKAGE}.b", f"{PACKAGE}.sub.c"]]


# The floors of the package, bottom up: a module imports modules on its own floor or below,
# never above (the package's own __init__, the version and the public facade, stands aside).
FLOORS = (
    ("errors", "defaults", "messages", "output", "interrupts", "schema", "robots"),
    ("source",),
    ("model", "calibration"),
    ("tables",),
    ("api", "listing"),
    ("export",),
    ("analysis",),
    ("batch",),
    ("cli", "__main__"),
)


def floor(module: str) -> int | None:
    """The floor of a package module (``baxter_dh_cli.model.dh`` -> the model floor), None for
    the package's ``__init__``."""
    parts = module.split(".")
    if len(parts) == 1:
        return None
    for i, names in enumerate(FLOORS):
        if parts[1] in names:
            return i
    raise AssertionError(f"{module} is on no floor: add it to FLOORS")


def test_no_module_imports_a_module_above_it():
    upward = [
        f"{a} imports {b}"
        for a, targets in graph().items()
        for b in targets
        if floor(a) is not None and floor(b) is not None and floor(b) > floor(a)
    ]
    assert upward == []


def test_the_floors_name_every_folder_and_top_level_module():
    tops = {p.stem for p in ROOT.glob("*.py") if p.stem != "__init__"} | {
        p.name for p in ROOT.iterdir() if (p / "__init__.py").is_file()
    }
    assert tops == {name for names in FLOORS for name in names}
