"""The package's surface: its top levels are their ``__all__``, every error is in
stiffpin/exceptions.py, the viewer and the compensation have no import cycles, the panel's page is
package data, and the dependencies in pyproject.toml are the ones the library imports.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import pkgutil
import re
import types
from pathlib import Path

import pytest
from import_graph import PACKAGE, cycles, import_graph, third_party_imports

import stiffpin
import stiffpin.exceptions
import stiffpin.viz

try:
    import tomllib
except ImportError:  # Python 3.10: pytest itself depends on tomli there
    import tomli as tomllib

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))

#: Runtime dependencies the library does not import itself, and why they are there.
INDIRECT = {"pycollada": "trimesh reads the Collada (.dae) meshes of the stock arms through it"}


def _public(module: types.ModuleType) -> set[str]:
    """What ``dir(module)`` shows a user: no dunder names, no submodules of the package."""
    return {n for n in dir(module) if not n.startswith("__") and not isinstance(getattr(module, n), types.ModuleType)}


@pytest.mark.parametrize("module", [stiffpin, stiffpin.viz], ids=lambda m: m.__name__)
def test_a_top_level_shows_its_all_and_nothing_else(module):
    assert _public(module) == set(module.__all__)
    assert all(hasattr(module, name) for name in module.__all__)


def test_the_top_level_hides_its_helpers_and_holds_the_robot_kinds():
    shown = dir(stiffpin)
    assert not {"_robot_name", "_robot_source", "read_robot", "Path"} & set(shown)
    assert {"load", "Robot", "ParallelRobot", "LimitError", "OutputError"} <= set(stiffpin.__all__)
    robot = stiffpin.load(ROOT / "models" / "gough_b.urdf")
    assert isinstance(robot, stiffpin.ParallelRobot) and isinstance(stiffpin.load(ROOT / "models" / "planar_arm.urdf"), stiffpin.Robot)


def _every_module():
    for info in pkgutil.walk_packages(stiffpin.__path__, "stiffpin."):
        if not info.name.endswith("__main__"):
            yield importlib.import_module(info.name)


def test_every_error_and_warning_is_defined_in_exceptions_and_exported():
    """Control flow that is not an error (a BaseException such as stiffpin.io.Terminated, raised
    on a signal to unwind like KeyboardInterrupt) may live with its module."""
    defined = {}
    for module in _every_module():
        for name, value in vars(module).items():
            if isinstance(value, type) and issubclass(value, (Exception, Warning)) and value.__module__ == module.__name__:
                defined[name] = module.__name__
    elsewhere = {name: where for name, where in defined.items() if where != "stiffpin.exceptions"}
    assert not elsewhere, f"errors or warnings outside stiffpin/exceptions.py: {elsewhere}"
    ours = {n for n, v in vars(stiffpin.exceptions).items() if isinstance(v, type) and issubclass(v, (Exception, Warning))
            and v.__module__ == "stiffpin.exceptions"}
    assert ours == set(defined) and ours <= set(stiffpin.__all__)
    assert all(issubclass(getattr(stiffpin, n), (stiffpin.StiffpinError, UserWarning)) for n in ours)


def test_errors_keep_the_import_paths_the_docs_name():
    from stiffpin.loaded import EquilibriumError
    from stiffpin.viz import ViewerError
    from stiffpin.viz.server import ViewerError as ServerViewerError

    assert EquilibriumError is stiffpin.EquilibriumError and ViewerError is ServerViewerError is stiffpin.ViewerError


@pytest.mark.parametrize("package", ["stiffpin.viz", "stiffpin.loaded"])
def test_no_import_cycle_among_the_modules_of(package):
    graph = import_graph()
    inside = {m: {d for d in deps if d.startswith(package)} for m, deps in graph.items() if m.startswith(package)}
    assert cycles(inside) == []


def test_the_viewer_does_not_know_its_subclass_nor_one_compensation_the_other():
    graph = import_graph()
    assert not {"stiffpin.viz.interactive", "stiffpin.viz.launch"} & graph["stiffpin.viz.viewer"]
    assert not {m for m in graph["stiffpin.loaded.compensation"] if m.startswith("stiffpin.loaded")}  # the shared part stands alone
    assert "stiffpin.loaded.parallel_compensation" not in graph["stiffpin.loaded.serial_compensation"]
    assert "stiffpin.loaded.serial_compensation" not in graph["stiffpin.loaded.parallel_compensation"]


def test_every_file_of_the_panel_page_is_declared_package_data():
    from stiffpin.viz import panel

    declared = set(PYPROJECT["tool"]["setuptools"]["package-data"]["stiffpin.viz"])
    files = {f"page/{p.name}" for p in (PACKAGE / "viz" / "page").iterdir() if p.is_file()}
    assert files == declared == {"page/panel.html", "page/panel.css", "page/panel.js"}
    slots = set(re.findall(r"\{\{(\w+)\}\}", (PACKAGE / "viz" / "page" / "panel.html").read_text(encoding="utf-8")))
    assert slots == {"title", "version", "meshcat_url", "controls", "spec", "style", "script"}
    spec = {"title": "arm", "meshcat_url": "http://127.0.0.1:7000/static/", "sliders": {"q": []}, "state": {"version": 3}}
    text = panel.page(spec)
    assert "{{" not in text and (PACKAGE / "viz" / "page" / "panel.js").read_text(encoding="utf-8") in text


def _distribution_name(requirement: str) -> str:
    return re.sub(r"[-_.]+", "-", re.match(r"[A-Za-z0-9._-]+", requirement).group(0)).lower()


def _import_names() -> dict[str, set[str]]:
    """{top-level import name: the installed distributions providing it}, from the distributions'
    file lists (Pinocchio's cmeel wheels install under ``cmeel.prefix/.../site-packages``)."""
    out: dict[str, set[str]] = {}
    for dist in importlib.metadata.distributions():
        for file in dist.files or ():
            parts = file.parts
            if "site-packages" in parts:
                parts = parts[parts.index("site-packages") + 1:]
            if len(parts) > 1 and not parts[0].endswith((".dist-info", ".data", ".libs")) and parts[0] != "__pycache__":
                out.setdefault(parts[0], set()).add(_distribution_name(dist.metadata["Name"]))
            elif len(parts) == 1 and parts[0].endswith(".py"):
                out.setdefault(parts[0][:-3], set()).add(_distribution_name(dist.metadata["Name"]))
    return out


def test_every_runtime_dependency_is_imported_by_the_library_and_every_import_declared():
    project = PYPROJECT["project"]
    runtime = {_distribution_name(r) for r in project["dependencies"]}
    optional = {_distribution_name(r) for extra in project["optional-dependencies"].values() for r in extra}
    optional |= {"distributed"}  # dask[distributed]: the extra names dask, the library imports distributed
    providers = _import_names()
    imported = third_party_imports()
    undeclared = {name: sorted(files) for name, files in imported.items() if not providers.get(name, set()) & (runtime | optional)}
    assert not undeclared, f"imported by stiffpin/ but not declared in pyproject.toml: {undeclared}"
    used = {dist for name in imported for dist in providers.get(name, ())}
    assert runtime - used == set(INDIRECT), f"runtime dependencies stiffpin/ does not import: {sorted(runtime - used - set(INDIRECT))}"


def test_yourdfpy_is_for_the_scripts_not_the_library():
    assert "yourdfpy" not in third_party_imports()
    extras = PYPROJECT["project"]["optional-dependencies"]
    assert not any(_distribution_name(r) == "yourdfpy" for r in PYPROJECT["project"]["dependencies"])
    assert {"scripts", "test"} <= {name for name, reqs in extras.items() if any(_distribution_name(r) == "yourdfpy" for r in reqs)}
