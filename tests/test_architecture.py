"""The layering the design promises: imports point one way, cli -> api -> models."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import towcable

PACKAGE = Path(towcable.__file__).parent


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def _modules(folder: str = "") -> list[Path]:
    return sorted((PACKAGE / folder).glob("*.py"))


@pytest.mark.parametrize("path", _modules("models"), ids=lambda p: p.name)
def test_kernels_import_only_kernels(path):
    """Physics kernels are pure functions on floats and arrays: no object layer above."""
    ours = {m for m in _imports(path) if m.startswith("towcable")}
    assert all(m.startswith("towcable.models") for m in ours), ours


ALL = (_modules() + _modules("models") + _modules("systems") + _modules("control")
       + _modules("planning") + _modules("sweeps") + _modules("spatial") + _modules("cli"))


def _top_level_imports(path: Path) -> set[str]:
    """The modules a file imports when it is imported (not inside functions)."""
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in tree.body:
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


NOT_CLI = [p for p in ALL if p.parent.name != "cli"]


@pytest.mark.parametrize("path", NOT_CLI, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_nothing_imports_the_cli_and_only_the_cli_imports_typer(path):
    imports = _imports(path)
    assert "towcable.cli" not in imports and not any(
        m.startswith("towcable.cli.") for m in imports)
    assert "typer" not in imports and not any(m.startswith("rich") for m in imports)


@pytest.mark.parametrize("path", _modules("cli"), ids=lambda p: p.name)
def test_the_cli_is_thin_glue_that_loads_its_layers_when_a_command_runs(path):
    """A CLI module imports, at its top, only typer, rich, the standard library, its own
    siblings and errors.py; the API and numerical layers come inside each command."""
    import sys

    ours = {m for m in _top_level_imports(path) if m.split(".")[0] not in
            sys.stdlib_module_names | {"__future__"}}
    allowed = {"typer", "towcable.errors", "towcable.cli"}
    stray = {m for m in ours if m not in allowed and not m.startswith(("rich",
                                                                        "towcable.cli."))}
    assert not stray, stray


#: The case and its sections: plain validated data at the bottom of the object layer.
CASE_LAYER = ("case.py", "params.py", "maneuver.py", "sections.py", "wind.py",
              "piecewise.py", "errors.py", "config.py")


@pytest.mark.parametrize("name", CASE_LAYER)
def test_the_case_layer_imports_nothing_above_it(name):
    """A case section's schema lives beside the other sections (sections.py holds
    [control] and [plan]), so the case imports no layer that uses it."""
    above = ("towcable.control", "towcable.planning", "towcable.spatial", "towcable.sweeps",
             "towcable.api", "towcable.cli", "towcable.systems", "towcable.simulation")
    ours = {m for m in _imports(PACKAGE / name) if m.startswith("towcable")}
    assert not {m for m in ours if m.startswith(above)}, ours


@pytest.mark.parametrize("path", _modules("control"), ids=lambda p: p.name)
def test_control_sits_above_the_models(path):
    """control/ builds on systems, simulation and matching; nothing below imports it
    except the case's settings (plain validated data)."""
    for below in _modules("models") + _modules("systems"):
        assert not any(m.startswith("towcable.control") for m in _imports(below)), below
    assert "towcable.cli" not in _imports(path)


@pytest.mark.parametrize("path", _modules("spatial"), ids=lambda p: p.name)
def test_spatial_sits_above_the_models_and_below_the_api(path):
    """spatial/ builds on kernels, systems, statics and matching; nothing below it (nor
    control or planning) imports it, and it imports neither the API nor the CLI."""
    for below in (_modules("models") + _modules("systems") + _modules("control")
                  + _modules("planning")):
        assert not any(m.startswith("towcable.spatial") for m in _imports(below)), below
    assert not _imports(path) & {"towcable.api", "towcable.cli"}


def test_plotting_never_simulates():
    imports = (_imports(PACKAGE / "plotting.py") | _imports(PACKAGE / "report.py")
               | _imports(PACKAGE / "plotting_spatial.py")
               | _imports(PACKAGE / "control" / "files.py"))
    assert not imports & {"towcable.simulation", "towcable.systems", "towcable.api",
                          "scipy.integrate"}


def test_modules_stay_small():
    for path in ALL:
        assert len(path.read_text().splitlines()) < 600, path


def test_only_the_fmu_export_imports_fmpy():
    for path in ALL:
        if path.name != "fmu.py":
            assert not any(m.startswith("fmpy") for m in _imports(path)), path
