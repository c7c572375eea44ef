"""MkDocs hook: every public module, class, function and method of towcable has a
docstring, or the strict build fails (a warning under ``mkdocs build --strict``)."""

from __future__ import annotations

import ast
import logging
from pathlib import Path
from typing import Any

log = logging.getLogger("mkdocs.plugins.towcable")
PACKAGE = Path(__file__).resolve().parents[2] / "src" / "towcable"


def missing_docstrings(package: Path = PACKAGE) -> list[str]:
    """``module:line name`` of every public definition without a docstring."""
    missing: list[str] = []
    for path in sorted(package.rglob("*.py")):
        if any(part.startswith("_") and part != "__init__.py"
               for part in path.relative_to(package).parts):
            continue  # a private module (cli/__main__.py)
        tree = ast.parse(path.read_text())
        where = path.relative_to(package.parent)
        if ast.get_docstring(tree) is None:
            missing.append(f"{where}: module")
        for node, owner in _public(tree.body, ""):
            if ast.get_docstring(node) is None:
                missing.append(f"{where}:{node.lineno} {owner}{node.name}")
    return missing


def _public(body: list[ast.stmt], owner: str) -> list[tuple[Any, str]]:
    out: list[tuple[Any, str]] = []
    for node in body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            if node.name.startswith("_"):
                continue
            if any((isinstance(d, ast.Name) and d.id == "overload") or
                   (isinstance(d, ast.Attribute) and d.attr in ("setter", "overload"))
                   for d in node.decorator_list):
                continue
            out.append((node, owner))
            if isinstance(node, ast.ClassDef):
                out += _public(node.body, f"{owner}{node.name}.")
    return out


def on_pre_build(config: Any) -> None:
    for item in missing_docstrings():
        log.warning("no docstring: %s", item)
