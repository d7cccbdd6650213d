"""The package's layers, read from the source: every import, at the top of a module or
inside a function, runs downward, and no two modules import each other in a loop.

The layers, from the bottom (CONTRIBUTING.md, "Layout"):

1. the vocabulary every layer shares: ``kartcli.errors``, ``kartcli.manoeuvre``,
   ``kartcli.limits``, ``kartcli.interrupts`` (standard library only);
2. ``kartcli.dynamics``: the numeric model (numpy only);
3. ``kartcli.inputs``: kart files, units, fastest-lap files;
4. ``kartcli.analysis``: figures, sweeps, targets, Monte Carlo, requirements;
5. ``kartcli.api`` and ``kartcli/__init__.py``: the Python library;
6. ``kartcli.cli``: the command line.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

import kartcli

PACKAGE = Path(kartcli.__file__).parent
VOCABULARY = ("kartcli.errors", "kartcli.manoeuvre", "kartcli.limits", "kartcli.interrupts")
LAYERS: tuple[tuple[str, ...], ...] = (
    VOCABULARY,
    ("kartcli.dynamics",),
    ("kartcli.inputs",),
    ("kartcli.analysis",),
    ("kartcli.api", "kartcli"),
    ("kartcli.cli", "kartcli.__main__"),
)
#: The third-party packages each layer may import (the standard library is always allowed).
THIRD_PARTY = {
    0: set(),
    1: {"numpy"},
    2: {"numpy", "yaml"},
    3: {"numpy", "yaml", "polars"},
    4: {"numpy", "polars"},
    5: {"numpy", "yaml", "polars", "typer", "rich", "matplotlib"},
}


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path) -> set[str]:
    """Every module ``path`` imports, wherever the import stands (``from a import b`` counts
    as ``a.b`` when ``a.b`` is a module of kartcli, else as ``a``)."""
    # MODULES is defined below, before the first call
    found = set()
    package = module_name(path) if path.name == "__init__.py" else module_name(path.parent)
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1])
                base = f"{base}.{node.module}" if node.module else base
            submodules = {f"{base}.{a.name}" for a in node.names} & MODULES.keys()
            # `from kartcli import dynamics` imports the module, not the package's names
            found |= submodules if len(submodules) == len(node.names) else {base, *submodules}
    return found


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}
GRAPH = {name: {m for m in imports(path) if m in MODULES} for name, path in MODULES.items()}


def layer(module: str) -> int:
    for level, prefixes in enumerate(LAYERS):
        if any(module == p or module.startswith(p + ".") for p in prefixes if p != "kartcli"):
            return level
    assert module == "kartcli", module
    return 4


def test_every_module_is_on_a_layer() -> None:
    for module in MODULES:
        layer(module)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_run_down_the_layers(module: str) -> None:
    """A module imports its own layer or those below it, never one above."""
    upward = sorted(m for m in GRAPH[module] if layer(m) > layer(module))
    assert upward == [], f"{module} (layer {layer(module)}) imports {upward}"


@pytest.mark.parametrize("module", sorted(MODULES))
def test_third_party_imports_stay_in_their_layer(module: str) -> None:
    """The model is numpy only; nothing below the command line imports typer, click or
    rich (typer's bundled click included); matplotlib is the command line's alone."""
    stdlib = sys.stdlib_module_names | {"__future__"}
    outside = {
        m.split(".")[0]
        for m in imports(MODULES[module])
        if not m.startswith("kartcli") and m.split(".")[0] not in stdlib
    }
    allowed = THIRD_PARTY[layer(module)]
    assert outside <= allowed, f"{module} imports {sorted(outside - allowed)}"


def test_no_import_cycles() -> None:
    """Tarjan's strongly connected components of the whole import graph: every one is a
    single module (a package's ``__init__`` importing its own modules is no loop, as they
    do not import it back)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    loops: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in GRAPH[v]:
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
                loops.append(sorted(component))

    for module in sorted(GRAPH):
        if module not in index:
            visit(module)
    assert loops == []


def test_the_graph_is_read() -> None:
    """The reading itself: a known downward import and a known package are found, so that
    an empty graph cannot pass the tests above."""
    assert "kartcli.dynamics.parameters" in GRAPH["kartcli.dynamics.stability"]
    assert "kartcli.inputs.karts" in GRAPH["kartcli.analysis.sweep"]
    assert len(MODULES) > 50
