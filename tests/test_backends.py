"""The two backends (stiffpin.backends) give one matrix: every zoo entry's stiffness on the
NumPy reference and on the compiled backend, to 1e-12 of the matrix norm, with the same
refusals (NaN where the stiffness does not exist).

The independent oracles (closed forms, energy minimisation, FEA, eq. (2) solved apart) are in
tests/test_zoo.py and tests/test_kernels_serial.py; this file checks only that the backends agree.
"""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

import stiffpin
from models import zoo
from stiffpin import kernels

pytestmark = pytest.mark.skipif(not kernels.available(), reason="numba is a dependency; this guards a broken install only")

ENTRIES = zoo.entries()
AGREE = 1e-12  # relative to the Frobenius norm of the reference's matrix
SAMPLES = 70  # more than one block of lanes (serial.LANES = 64)


@pytest.mark.parametrize("name", sorted(ENTRIES))
def test_numpy_and_compiled_backends_agree_on_the_zoo(name):
    robot = stiffpin.load(zoo.path(name))
    found = ENTRIES[name].samples(np.random.default_rng(28), SAMPLES)
    batch = {"poses": np.asarray(found["poses"], float)} if "poses" in found else {"Q": np.asarray(found["q"], float)}
    single = [dict(pose=p) for p in batch["poses"][:3]] if "poses" in batch else [dict(q=q) for q in batch["Q"][:3]]
    results = {}
    for backend in ("numba", "numpy"):
        robot.backend = backend
        K = robot.stiffness_many(**batch, on_failure="nan")
        ones = []
        for kwargs in single:
            try:
                ones.append(robot.stiffness(**kwargs))
            except stiffpin.StiffpinError:
                ones.append(np.full((6, 6), np.nan))
        results[backend] = K, np.array(ones)
    for (K1, K0) in zip(results["numba"], results["numpy"]):
        exists = np.isfinite(K0).all(axis=(1, 2))
        assert (np.isfinite(K1).all(axis=(1, 2)) == exists).all(), "the backends refuse different configurations"
        norm = np.linalg.norm(K0[exists], axis=(1, 2))
        error = np.linalg.norm(K1[exists] - K0[exists], axis=(1, 2)) / norm
        assert error.size == 0 or error.max() <= AGREE, float(error.max())
    assert np.isfinite(results["numpy"][0]).all(axis=(1, 2)).any(), "no configuration with a stiffness: nothing compared"


PACKAGE = Path(__file__).resolve().parent.parent / "stiffpin"


def _module_imports() -> dict[str, set[str]]:
    """Each stiffpin module's imports of other stiffpin modules at module level (TYPE_CHECKING
    blocks included; imports inside functions are deferred on purpose and not counted)."""
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph = {}
    for name, path in modules.items():
        found = set()
        for node in ast.parse(path.read_text()).body:
            for statement in node.body if isinstance(node, ast.If) else [node]:
                if isinstance(statement, ast.Import):
                    found.update(alias.name for alias in statement.names)
                elif isinstance(statement, ast.ImportFrom) and statement.module and not statement.level:
                    subs = [f"{statement.module}.{alias.name}" for alias in statement.names if f"{statement.module}.{alias.name}" in modules]
                    found.update(subs)
                    if len(subs) < len(statement.names):
                        found.add(statement.module)
        graph[name] = {m for m in found if m in modules and m != name}
    return graph


def test_no_module_of_the_package_imports_itself_through_others():
    graph = _module_imports()
    state: dict[str, int] = {}  # 1: on the current path, 2: done

    def visit(name, path):
        state[name] = 1
        for other in sorted(graph[name]):
            assert state.get(other) != 1, "import cycle: " + " -> ".join([*path, name, other])
            if other not in state:
                visit(other, [*path, name])
        state[name] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name, [])


def test_the_kernels_import_only_the_tolerances_of_the_library():
    graph = _module_imports()
    for name in ("stiffpin.kernels.serial", "stiffpin.kernels.metrics", "stiffpin.kernels.legs"):
        library = {other for other in graph[name] if not other.startswith("stiffpin.kernels")}  # the kernels share their own code
        assert library <= {"stiffpin.tolerances"}, (name, graph[name])
    assert graph["stiffpin.tolerances"] == set()


def test_a_maps_worker_rebuilds_the_robot_on_its_backend():
    from stiffpin.maps.run import RobotSource

    for backend in ("numpy", "numba"):
        robot = stiffpin.load(zoo.path("beam_arm"), backend=backend)
        assert RobotSource.of(robot).load().backend.name == backend
    assert RobotSource.of(stiffpin.load(zoo.path("beam_arm"), backend="numpy")) != RobotSource.of(stiffpin.load(zoo.path("beam_arm")))
