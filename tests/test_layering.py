"""The layers of the package, checked from the source: every import statement (at the top
of a module or inside a function, so an import made on use still counts) is read with
``ast`` and resolved to the tui_mocap module it names."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO

PACKAGE = REPO / "tui_mocap"


def module_name(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imported_modules(path: Path) -> set[str]:
    """The tui_mocap modules (and packages) ``path`` imports."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.add(target)
            # ``from . import amc`` imports the module tui_mocap.formats.amc.
            found.update(f"{target}.{alias.name}" for alias in node.names)
    return {module for module in found if module == "tui_mocap" or module.startswith("tui_mocap.")}


def import_graph() -> dict[str, set[str]]:
    """Each module and the modules it imports (names that are not modules, such as the
    classes of ``from .x import Class``, are left out)."""
    graph = {module_name(path): imported_modules(path) for path in sorted(PACKAGE.rglob("*.py"))}
    return {module: {target for target in targets if target in graph} for module, targets in graph.items()}


GRAPH = import_graph()


def inside(module: str, layer: str) -> bool:
    return module == layer or module.startswith(layer + ".")


def offending_imports(importers: str, imported: str, graph: dict[str, set[str]] = GRAPH) -> list[str]:
    """``A imports B`` for every module A in ``importers`` that imports one in ``imported``."""
    return sorted(f"{module} imports {target}" for module, targets in graph.items() if inside(module, importers)
                  for target in targets if inside(target, imported))


def test_the_graph_sees_relative_and_function_level_imports() -> None:
    assert "tui_mocap.formats.text" in GRAPH["tui_mocap.formats.bvh"]
    assert "tui_mocap.reconstruction.from_labels" in GRAPH["tui_mocap.motion_files"]  # imported on use


CORE = ["annotation", "formats", "kinematics", "markup_editor", "motion", "playback", "project", "reconstruction",
        "render", "skeleton", "stabilize", "tracking", "video", "workflows"]


@pytest.mark.parametrize("layer", CORE)
def test_the_core_never_imports_the_ui(layer: str) -> None:
    assert offending_imports(f"tui_mocap.{layer}", "tui_mocap.ui") == []


def test_nothing_but_the_commands_that_open_a_screen_import_the_ui() -> None:
    outside = {module for module in GRAPH if not inside(module, "tui_mocap.ui")} - {"tui_mocap.cli.screen_commands"}
    assert sorted(f"{module} imports {target}" for module in outside for target in GRAPH[module]
                  if inside(target, "tui_mocap.ui")) == []


@pytest.mark.parametrize("higher", ["annotation", "reconstruction", "markup_editor", "project", "video", "tracking"])
def test_formats_never_import_what_is_built_on_them(higher: str) -> None:
    assert offending_imports("tui_mocap.formats", f"tui_mocap.{higher}") == []


def test_the_project_may_know_its_video_but_video_never_the_project() -> None:
    assert offending_imports("tui_mocap.video", "tui_mocap.project") == []


@pytest.mark.parametrize("one, other", [("capture", "markup"), ("markup", "capture")])
def test_the_capture_and_mark_up_screens_do_not_import_each_other(one: str, other: str) -> None:
    assert offending_imports(f"tui_mocap.ui.{one}", f"tui_mocap.ui.{other}") == []


# ---- the workflows join the project, the reconstruction and the stabilisation ----------------------

JOINED = ("tui_mocap.project", "tui_mocap.reconstruction", "tui_mocap.stabilize")
ABOVE_THE_WORKFLOWS = ("tui_mocap.workflows", "tui_mocap.ui", "tui_mocap.cli", "tui_mocap.__main__")


def is_settings(module: str) -> bool:
    """The settings of a package are values every layer may hold (the project stores them)."""
    return module.rpartition(".")[2] == "settings"


def joined_packages(module: str, graph: dict[str, set[str]] = GRAPH) -> list[str]:
    """Which of the project, reconstruction and stabilisation packages ``module`` imports
    (their settings aside), its own package included."""
    own = [package for package in JOINED if inside(module, package)]
    return sorted(set(own) | {package for package in JOINED for target in graph[module]
                              if inside(target, package) and not is_settings(target)})


def joins(graph: dict[str, set[str]] = GRAPH) -> list[str]:
    return sorted(f"{module} joins {', '.join(joined_packages(module, graph))}" for module in graph
                  if not any(inside(module, top) for top in ABOVE_THE_WORKFLOWS) and len(joined_packages(module, graph)) > 1
                  and module != "tui_mocap.stabilize.project_link")  # the stabilisation's one adapter to the project


def test_only_the_workflows_join_the_project_the_reconstruction_and_the_stabilisation() -> None:
    assert joins() == []


def test_the_join_check_finds_a_module_that_joins() -> None:
    graph = {"tui_mocap.markup_editor.x": {"tui_mocap.project.model", "tui_mocap.stabilize.apply"},
             "tui_mocap.markup_editor.y": {"tui_mocap.project.model", "tui_mocap.reconstruction.settings"},
             "tui_mocap.project.model": set(), "tui_mocap.stabilize.apply": set(), "tui_mocap.reconstruction.settings": set()}
    assert joins(graph) == ["tui_mocap.markup_editor.x joins tui_mocap.project, tui_mocap.stabilize"]


def test_the_project_holds_only_the_settings_of_the_reconstruction_and_the_stabilisation() -> None:
    assert [line for line in offending_imports("tui_mocap.project", "tui_mocap.reconstruction")
            + offending_imports("tui_mocap.project", "tui_mocap.stabilize") if not is_settings(line.split()[-1])] == []


@pytest.mark.parametrize("imported", ["tui_mocap.annotation.markup", "tui_mocap.markup_editor", "tui_mocap.project",
                                      "tui_mocap.stabilize", "tui_mocap.workflows"])
def test_the_reconstruction_knows_arrays_and_a_skeleton_not_the_mark_up_or_the_project(imported: str) -> None:
    assert offending_imports("tui_mocap.reconstruction", imported) == []


def test_the_stabilisation_needs_nothing_of_the_reconstruction() -> None:
    assert offending_imports("tui_mocap.stabilize", "tui_mocap.reconstruction") == []


@pytest.mark.parametrize("layer", ["annotation", "formats", "project", "reconstruction", "stabilize", "tracking", "video"])
def test_nothing_the_workflows_build_on_imports_them(layer: str) -> None:
    assert offending_imports(f"tui_mocap.{layer}", "tui_mocap.workflows") == []


CLI_MODULES = sorted(module_name(path) for path in (PACKAGE / "cli").glob("*.py") if path.stem != "__main__")
LIST_MODULES_AFTER_IMPORT = """
import importlib, json, sys
for name in sys.argv[1:]:
    importlib.import_module(name)
print(json.dumps(sorted(sys.modules)))
"""


def test_the_command_line_loads_no_screen_until_a_command_opens_one() -> None:
    result = subprocess.run([sys.executable, "-c", LIST_MODULES_AFTER_IMPORT, *CLI_MODULES], capture_output=True,
                            text=True, cwd=REPO, check=True)
    loaded = json.loads(result.stdout)
    assert "tui_mocap.cli.screen_commands" in loaded  # every command module was imported, this one too
    assert [m for m in loaded if inside(m, "tui_mocap.ui") or inside(m, "textual") or inside(m, "rich")] == []


@pytest.mark.parametrize("path", sorted((PACKAGE / "cli").glob("*.py")), ids=lambda path: path.name)
def test_no_command_line_module_is_over_500_lines(path: Path) -> None:
    assert len(path.read_text(encoding="utf-8").splitlines()) <= 500


def test_the_check_finds_a_forbidden_import() -> None:
    graph = {"tui_mocap.formats.x": {"tui_mocap.annotation.markup"}, "tui_mocap.annotation.markup": set()}
    assert offending_imports("tui_mocap.formats", "tui_mocap.annotation", graph) == [
        "tui_mocap.formats.x imports tui_mocap.annotation.markup"]
