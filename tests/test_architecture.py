"""The layering the design promises: folders by role, imports one way, no private names.

``lint-imports`` (the contract in pyproject.toml) holds the layers in CI; these tests
read the same order from pyproject.toml and check what import-linter does not: every
spelling of an import resolves (``from towcable import api`` is ``towcable.api``, and a
relative import is resolved against its package), no module uses another module's
private name, the CLI stays thin, and files stay small.
"""

from __future__ import annotations

import ast
import sys
import tomllib
from pathlib import Path

import pytest

import towcable

ROOT = Path(__file__).resolve().parent.parent
#: The source tree checked (the installed copy when the tests run on an installed package
#: outside a checkout); module names are resolved against it.
PACKAGE = (ROOT / "src" / "towcable" if (ROOT / "src" / "towcable").is_dir()
           else Path(towcable.__file__).parent)
SOURCES = sorted(PACKAGE.rglob("*.py"))


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in SOURCES}


def _imports(path: Path, top_level_only: bool = False, package: str | None = None
             ) -> list[tuple[str, str | None]]:
    """Every ``(module, name)`` that ``path`` imports; ``name`` is None for a module
    imported whole.  ``from towcable import api`` gives ``("towcable.api", None)``;
    relative imports resolve against ``package`` (default: the file's own)."""
    tree = ast.parse(path.read_text())
    if package is None:
        own = _module_name(path)
        package = own if path.name == "__init__.py" else own.rpartition(".")[0]
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    out: list[tuple[str, str | None]] = []
    for node in nodes:
        if isinstance(node, ast.Import):
            out += [(a.name, None) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            for alias in node.names:
                full = f"{module}.{alias.name}"
                out.append((full, None) if full in MODULES else (module, alias.name))
    return out


def _ours(path: Path, top_level_only: bool = False) -> set[str]:
    return {m for m, _ in _imports(path, top_level_only) if m.split(".")[0] == "towcable"}


def test_the_resolver_sees_every_spelling(tmp_path):
    """The checks below are only as good as this: a package import, a relative import and
    a dotted import all resolve to the module."""
    probe = tmp_path / "probe.py"
    probe.write_text("from towcable import api\nfrom .. import registry\nfrom . import gusts\n"
                     "import towcable.output.plotting\nfrom towcable.case.case import Case\n")
    resolved = {m for m, _ in _imports(probe, package="towcable.analysis")}
    assert resolved == {"towcable.api", "towcable.registry", "towcable.analysis.gusts",
                        "towcable.output.plotting", "towcable.case.case"}


def _layers() -> list[str]:
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    (contract,) = config["tool"]["importlinter"]["contracts"]
    return list(reversed(contract["layers"]))  # bottom first


def _layer(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def test_every_module_sits_in_a_layer():
    layers = set(_layers())
    stray = {m for m in MODULES if m != "towcable" and _layer(m) not in layers}
    assert not stray, stray


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: _module_name(p))
def test_imports_point_down_the_layers(path):
    """The contract, checked with every spelling resolved (import-linter does too; this
    also guards the resolver's own blind spots)."""
    order = _layers()
    own = _layer(_module_name(path))
    if own is None:  # towcable/__init__.py re-exports the API
        return
    above = {m for m in _ours(path)
             if _layer(m) in order and order.index(_layer(m)) > order.index(own)}
    assert not above, above


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: _module_name(p))
def test_no_module_uses_another_modules_private_names(path):
    """Neither ``from towcable.x import _y`` nor ``x._y`` on an imported module."""
    own = _module_name(path)
    tree = ast.parse(path.read_text())
    bad = [f"{m}.{n}" for m, n in _imports(path)
           if m.startswith("towcable") and m != own and n is not None
           and n.startswith("_") and not n.startswith("__")]
    aliases = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom | ast.Import):
            for alias in node.names:
                module = (f"{node.module}.{alias.name}" if isinstance(node, ast.ImportFrom)
                          and node.module else alias.name)
                if module.startswith("towcable") and module != own:
                    aliases[alias.asname or alias.name.split(".")[0]] = module
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                and node.value.id in aliases and node.attr.startswith("_")
                and not node.attr.startswith("__")):
            bad.append(f"{aliases[node.value.id]}.{node.attr}")
    assert not bad, bad


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: _module_name(p))
def test_kernels_import_only_kernels(path):
    """Physics kernels are pure functions on floats and arrays: no object layer above."""
    if _layer(_module_name(path)) == "kernels":
        assert all(m.startswith("towcable.kernels") for m in _ours(path)), _ours(path)


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: _module_name(p))
def test_only_the_cli_imports_typer_and_rich(path):
    if _layer(_module_name(path)) != "cli":
        roots = {m.split(".")[0] for m, _ in _imports(path)}
        assert not roots & {"typer", "rich"}, path


@pytest.mark.parametrize("path", sorted((PACKAGE / "cli").glob("*.py")), ids=lambda p: p.name)
def test_the_cli_is_thin_glue_that_loads_its_layers_when_a_command_runs(path):
    """A CLI module imports, at its top, only typer, rich, the standard library, its own
    siblings, the error types and the model names (modules that import nothing); the API
    and numerical layers come inside each command."""
    ours = {m for m, _ in _imports(path, top_level_only=True)
            if m.split(".")[0] not in sys.stdlib_module_names | {"__future__"}}
    stray = {m for m in ours if m not in {"typer", "towcable.case.errors", "towcable.case.names",
                                           "towcable.cli"}
             and not m.startswith(("rich", "towcable.cli."))}
    assert not stray, stray


def test_plotting_never_simulates():
    plotting = [p for p in SOURCES if _module_name(p).startswith("towcable.output.")
                and p.stem in ("plotting", "plotting_3d", "report", "control_files",
                               "plan_files")]
    assert len(plotting) == 5
    for path in plotting:
        imports = {m for m, _ in _imports(path)}
        assert not {m for m in imports if m.startswith(("towcable.simulation.simulate",
                                                        "towcable.systems",
                                                        "towcable.registry", "towcable.api",
                                                        "scipy.integrate"))}, path


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: _module_name(p))
def test_modules_stay_small(path):
    assert len(path.read_text().splitlines()) < 400, path


def test_only_the_fmu_export_imports_fmpy():
    for path in SOURCES:
        if path.name != "fmu.py":
            assert not any(m.startswith("fmpy") for m, _ in _imports(path)), path


@pytest.mark.parametrize("folder", sorted(p.parent for p in PACKAGE.glob("*/__init__.py")),
                         ids=lambda p: p.name)
def test_each_folder_says_what_it_owns(folder):
    """Each folder's docstring names every module in it (its plane and turning files)."""
    doc = ast.get_docstring(ast.parse((folder / "__init__.py").read_text())) or ""
    missing = [p.stem for p in folder.glob("*.py")
               if p.stem != "__init__" and f"{p.stem}" not in doc]
    assert not missing, missing


def test_every_error_towcable_defines_is_a_towcable_error():
    """One base class under every error raised on purpose (the CLI's one line, exit 2 or 1
    for a failed run), and no bare ``raise ValueError`` outside the kernels (which import
    nothing above them): the errors raised are the named ones."""
    import importlib
    import inspect

    from towcable.case.errors import TowcableError

    errors = []
    for name in MODULES:
        if name.endswith("__main__"):
            continue  # running it is the command
        module = importlib.import_module(name)
        errors += [obj for _, obj in inspect.getmembers(module, inspect.isclass)
                   if issubclass(obj, BaseException) and obj.__module__ == name]
    assert len(errors) >= 10
    assert all(issubclass(e, TowcableError) for e in errors), [
        e for e in errors if not issubclass(e, TowcableError)]
    for path in SOURCES:
        if _layer(_module_name(path)) != "kernels":
            text = path.read_text()
            assert "ValueError(" not in text and "RuntimeError(" not in text, path


def test_every_system_says_all_the_simulator_uses():
    """The System protocol lists everything the simulator and the closed loop use, every
    model offers all of it (a turning one TurningSystem's too), and neither probes a
    system with hasattr/getattr."""
    from towcable.control.state_space import VectorFieldSystem
    from towcable.systems import System, TurningSystem
    from towcable.systems.multi import MultiLinkSystem
    from towcable.systems.multi_3d import SpatialMultiLinkSystem
    from towcable.systems.pendulum_3d import SphericalPendulumSystem
    from towcable.systems.single import SingleLinkSystem

    def members(protocol: type) -> set[str]:
        return {name for klass in protocol.__mro__ if klass not in (object,)
                and getattr(klass, "_is_protocol", False)
                for name in vars(klass) if not name.startswith("_")} | set(
                    getattr(protocol, "__annotations__", {}))

    models = (SingleLinkSystem, MultiLinkSystem, SpatialMultiLinkSystem,
              SphericalPendulumSystem, VectorFieldSystem)
    for model in models:
        fields = {f for f in getattr(model, "__dataclass_fields__", {})}
        missing = {m for m in members(System) if not hasattr(model, m) and m not in fields}
        assert not missing, (model.__name__, missing)
        if model.turns:
            assert all(hasattr(model, m) for m in members(TurningSystem)), model
    assert {m.__name__ for m in models if m.turns} == {"SpatialMultiLinkSystem",
                                                        "SphericalPendulumSystem"}
    for path in (PACKAGE / "simulation" / "simulate.py", PACKAGE / "control" / "closed_loop.py"):
        assert "hasattr(" not in path.read_text() and "getattr(" not in path.read_text(), path
