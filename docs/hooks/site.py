"""MkDocs hooks of the site: the README is its front page, and every public module, class,
function and method of towcable has a docstring, or the strict build fails (a warning
under ``mkdocs build --strict``)."""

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


def on_files(files: Any, config: Any) -> Any:
    """The site's front page is the README, its links made relative to docs/."""
    from mkdocs.structure.files import File

    readme = (PACKAGE.parents[1] / "README.md").read_text(encoding="utf-8")
    page = readme.replace("](docs/", "](")
    files.append(File.generated(config, "index.md", content=page))
    for name, text in reference_pages().items():
        files.append(File.generated(config, name, content=text))
    return files


#: The folders of the API reference, one page each, in import order (docs/architecture.md).
FOLDERS = ("case", "kernels", "statics", "systems", "simulation", "matching", "symbolic",
           "control", "planning", "analysis", "studies", "sweeps", "output", "cli")


def reference_pages() -> dict[str, str]:
    """``reference/<folder>.md`` for every folder: its docstring, then every public module
    in it (so no module can be left out of the reference)."""
    pages = {}
    for folder in FOLDERS:
        text = (f"# `towcable.{folder}`\n\n::: towcable.{folder}\n    options:\n"
                "      show_root_heading: false\n      members: false\n\n")
        for path in sorted((PACKAGE / folder).glob("*.py")):
            if not path.stem.startswith("_"):
                text += f"## `{folder}.{path.stem}`\n\n::: towcable.{folder}.{path.stem}\n\n"
        pages[f"reference/{folder}.md"] = text
    pages["reference/registry.md"] = ("# `towcable.registry` and `towcable.api`\n\n"
                                      "::: towcable.registry\n\n::: towcable.api\n")
    return pages
