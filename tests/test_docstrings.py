"""Every public name of kartcli has a docstring (numpydoc: a summary line, units in it where
a value has them); found by reading the source, so nothing is imported."""

from __future__ import annotations

import ast
from pathlib import Path

import kartcli

PACKAGE = Path(kartcli.__file__).parent


def undocumented(body: list[ast.stmt], where: str, prefix: str = "") -> list[str]:
    """The public functions, classes and methods of ``body`` without a docstring."""
    found = []
    for node in body:
        if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            continue
        if node.name.startswith("_"):
            continue
        setter = any(
            isinstance(d, ast.Attribute) and d.attr == "setter" for d in node.decorator_list
        )
        if not setter and not ast.get_docstring(node):
            found.append(f"{where}: {prefix}{node.name}")
        if isinstance(node, ast.ClassDef):
            found += undocumented(node.body, where, f"{prefix}{node.name}.")
    return found


def test_every_public_module_function_class_and_method_has_a_docstring() -> None:
    missing = []
    for path in sorted(PACKAGE.rglob("*.py")):
        relative = path.relative_to(PACKAGE)
        if any(part.startswith("_") for part in relative.with_suffix("").parts[:-1]):
            continue
        if relative.stem.startswith("_") and relative.stem not in ("__init__", "__main__"):
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        if not ast.get_docstring(tree):
            missing.append(f"{relative.as_posix()}: the module")
        missing += undocumented(tree.body, relative.as_posix())
    assert missing == []
