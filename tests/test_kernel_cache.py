"""A corrupt compiled-kernel cache is recompiled, with one line saying so (issue 27, item 6); a
cache compiled from other sources than the kernels' (an inlined helper or a threshold changed,
which numba does not see) is removed and compiled anew.

A truncated numba cache file (``.nbi`` index or ``.nbc`` data: a full disk, a killed compile)
made ``analyze``, ``map`` and ``stiffpin compile`` die with a 40-line UnpicklingError, and
``compile``, the set-up step, could not repair it. The test copies this tree's cache into a
private ``NUMBA_CACHE_DIR`` (the tree's own is never touched), truncates files of kernels a map
loads, and runs the CLI in a child process.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from stiffpin import kernels

ROOT = Path(__file__).resolve().parent.parent
ARM = str(ROOT / "models" / "planar_arm.urdf")

pytestmark = pytest.mark.slow


def _cli(argv, cache: Path, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT), NUMBA_CACHE_DIR=str(cache), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-c", "import sys; from stiffpin.cli import main; sys.exit(main(sys.argv[1:]))", *argv],
                          env=env, cwd=cwd, capture_output=True, text=True, timeout=600)


@pytest.fixture
def private_cache(tmp_path, monkeypatch):
    if not kernels.available():
        pytest.skip("numba is not installed")
    assert kernels.cache_files(), "run 'stiffpin compile' first"
    source = kernels.cache_places_by_folder()
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))
    private = kernels.cache_places_by_folder()
    for folder, (place,) in private.items():
        place.mkdir(parents=True)
        for where in source[folder]:
            for f in [*where.glob("*.nbi"), *where.glob("*.nbc"), *where.glob(kernels.STAMP)]:
                shutil.copy2(f, place / f.name)
    return private["kernels"][0]


def _truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 3])  # scratch: a private copy of the cache


def test_a_truncated_cache_is_recompiled_with_one_line(private_cache, tmp_path):
    index = next(private_cache.glob("serial._lengths-*.nbi"))
    data = next(private_cache.glob("metrics._full_rank-*.1.nbc"))
    _truncate(index)
    _truncate(data)
    argv = ["map", ARM, "--grid", "shoulder=-1:1:5", "--grid", "elbow=-1:1:3", "--quiet", "--out"]
    first = _cli([*argv, str(tmp_path / "a.npz")], tmp_path / "cache", tmp_path)
    assert first.returncode == 0, first.stderr[-3000:]
    assert first.stderr.count("\n") == 1 and "recompiling" in first.stderr and "Traceback" not in first.stderr, first.stderr
    second = _cli([*argv, str(tmp_path / "b.npz")], tmp_path / "cache", tmp_path)
    assert second.returncode == 0 and second.stderr == "", second.stderr  # the cache was rewritten
    with np.load(tmp_path / "a.npz") as a, np.load(tmp_path / "b.npz") as b:
        np.testing.assert_allclose(a["stiffness"], b["stiffness"], rtol=1e-13, atol=0)


def test_compile_repairs_a_truncated_index(private_cache, tmp_path):
    _truncate(next(private_cache.glob("metrics._full_rank-*.nbi")))
    done = _cli(["compile"], tmp_path / "cache", tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stderr.count("\n") == 1 and "recompiling" in done.stderr
    again = _cli(["compile"], tmp_path / "cache", tmp_path)
    assert again.returncode == 0 and again.stderr == ""


def test_compile_says_it_recompiled_a_stale_cache(private_cache, tmp_path):
    """A cache numba finds stale (here: written by another numba version) it recompiles silently;
    ``stiffpin compile`` says how many kernels it recompiled."""
    import pickle

    index = next(private_cache.glob("metrics._full_rank-*.nbi"))
    with open(index, "rb") as fh:
        pickle.load(fh)  # numba's version
        rest = fh.read()
    index.write_bytes(pickle.dumps("0.0.0") + rest)  # scratch: a private copy of the cache
    done = _cli(["compile"], tmp_path / "cache", tmp_path)
    assert done.returncode == 0 and done.stderr == "", done.stderr[-3000:]
    assert "1 recompiled (their cache was stale or unreadable)" in done.stdout, done.stdout
    again = _cli(["compile"], tmp_path / "cache", tmp_path)
    assert "recompiled" not in again.stdout


def test_a_cache_compiled_from_other_sources_is_compiled_anew(private_cache, tmp_path):
    """numba checks only a kernel's own file: a changed kernels/dense.py (inlined) or tolerances.py
    left the old kernels in use. The stamp over the compiled sources says the cache is another's:
    it is removed and compiled anew, and the map's numbers are the same."""
    argv = ["map", ARM, "--grid", "shoulder=-1:1:5", "--grid", "elbow=-1:1:3", "--quiet", "--out"]
    first = _cli([*argv, str(tmp_path / "a.npz")], tmp_path / "cache", tmp_path)
    assert first.returncode == 0 and first.stderr == "", first.stderr[-3000:]
    index = next(private_cache.glob("serial._lengths-*.nbi"))
    before = index.stat().st_mtime_ns
    (private_cache / kernels.STAMP).write_text("compiled from other sources")
    done = _cli(["compile"], tmp_path / "cache", tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    assert (private_cache / kernels.STAMP).read_text() == kernels.sources_stamp()
    assert next(private_cache.glob("serial._lengths-*.nbi")).stat().st_mtime_ns != before  # removed, compiled anew
    again = _cli(["compile"], tmp_path / "cache", tmp_path)
    assert again.returncode == 0 and "recompiled" not in again.stdout, again.stdout  # current now: only loaded
    second = _cli([*argv, str(tmp_path / "b.npz")], tmp_path / "cache", tmp_path)
    assert second.returncode == 0 and second.stderr == "", second.stderr[-3000:]
    with np.load(tmp_path / "a.npz") as a, np.load(tmp_path / "b.npz") as b:
        np.testing.assert_allclose(a["stiffness"], b["stiffness"], rtol=1e-13, atol=0)


def test_the_stamp_covers_every_module_the_kernels_take_code_from():
    """Each kernel module's imports from stiffpin are in kernels.COMPILED_SOURCES (or are the
    jit helper itself), and every module holding a ``@kernels.jit`` or ``jit(`` is listed."""
    import ast

    package = ROOT / "stiffpin"
    listed = set(kernels.COMPILED_SOURCES)
    holding = {str(f.relative_to(package)) for f in package.rglob("*.py") if "kernels.jit" in f.read_text() or "@jit" in f.read_text()}
    assert holding <= listed, holding - listed
    for name in holding:
        for node in ast.walk(ast.parse((package / name).read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("stiffpin"):
                modules = [node.module] if node.module != "stiffpin" else [f"stiffpin.{a.name}" for a in node.names]
                for module in modules:
                    if module == "stiffpin.kernels":
                        continue
                    path = module.removeprefix("stiffpin.").replace(".", "/") + ".py"
                    assert path in listed, f"{name} imports {module}: add {path} to kernels.COMPILED_SOURCES"


def test_a_failure_in_the_other_compile_process_is_raised_here(monkeypatch):
    """warm_up(jobs=2) compiles the second group in a spawned process: what fails there is raised
    in the caller, not lost (and the caller does not wait for a process that is gone)."""
    monkeypatch.setattr(kernels, "WARM_UP_GROUPS", (("stiffpin.kernels.dense",), ("stiffpin.kernels.no_such_module",)))
    with pytest.raises(ModuleNotFoundError, match="no_such_module"):
        kernels.warm_up(jobs=2)


def test_a_compile_process_that_dies_is_named(monkeypatch, tmp_path):
    """A compile process that ends without a word (killed, out of memory) is named, with its exit status."""
    (tmp_path / "dies_compiling.py").write_text("import os\n\ndef warm_up():\n    os._exit(3)\n")
    monkeypatch.syspath_prepend(str(tmp_path))  # the spawned process takes this process's path
    monkeypatch.setattr(kernels, "WARM_UP_GROUPS", (("stiffpin.kernels.dense",), ("dies_compiling",)))
    with pytest.raises(RuntimeError, match=r"the process compiling dies_compiling ended with exit status 3"):
        kernels.warm_up(jobs=2)


@pytest.mark.parametrize("value", ["0", "-1", "two"])
def test_compile_jobs_must_be_a_whole_number_of_processes(value, capsys):
    from stiffpin.cli import main

    with pytest.raises(SystemExit) as stop:
        main(["compile", "--jobs", value])
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--jobs" in err[0] and "Traceback" not in err[0], err


_SIGNATURES = r"""
import importlib, json, sys
import numpy as np
import stiffpin
from numba.core.registry import CPUDispatcher
from stiffpin import kernels
from stiffpin.cli import main

root, out = sys.argv[1], sys.argv[2]
modules = [name for group in kernels.WARM_UP_GROUPS for name in group] + ["stiffpin.kernels.dense"]


def signatures():
    found = {}
    for name in modules:
        for attribute, value in vars(importlib.import_module(name)).items():
            if isinstance(value, CPUDispatcher) and value.py_func.__module__ == name:
                found[f"{name}.{attribute}"] = sorted(map(str, value.signatures))
    return found


kernels.warm_up()
warm = signatures()
rng = np.random.default_rng(28)
ur5 = stiffpin.load(f"{root}/models/ur5.stiffpin.xml")
Q = np.array([-0.64, -1.48, 1.96, -2.05, -1.57, -2.21]) + 0.2 * rng.standard_normal((70, 6))
ur5.stiffness(Q[0])
ur5.stiffness_many(Q)
ur5.equilibrium_many(Q[:5], wrench=[0, -20, 50, 0, 0, 0], gravity=True)
ur5.equilibrium(Q[0], wrench=[0, -20, 50, 0, 0, 0], gravity=True)
gough = stiffpin.load(f"{root}/models/gough_b.urdf")
P = np.zeros((70, 6))
P[:, :2] = rng.uniform(-0.05, 0.05, (70, 2))
P[:, 2] = 0.8
gough.stiffness(pose=P[0])
gough.stiffness_many(poses=P)
gough.equilibrium_many(poses=P[:6], wrench=[0, 0, -1e4, 0, 0, 0])  # the legs' stacked solves (dense.lu_solve_lanes)
gough.equilibrium(pose=P[0], wrench=[0, 0, -1e4, 0, 0, 0])
for argv in (["map", f"{root}/models/planar_arm.urdf", "--grid", "shoulder=-1:1:5", "--grid", "elbow=-1:1:3"],
             ["map", f"{root}/models/gough_b.urdf", "--grid", "x=-0.1:0.1:4", "--grid", "y=-0.1:0.1:3", "--fixed", "z=0.8"]):
    assert main([*argv, "--quiet", "--jobs", "1", "--out", out]) == 0
print(json.dumps({"warm": warm, "after": signatures()}))
"""


def test_the_library_calls_the_signatures_the_warm_up_compiles(private_cache, tmp_path):
    """Each kernel has one compiled signature (C-contiguous, writable float64 and int64 arrays,
    no literal arguments: a second variant doubles the cold compile), and the library's calls
    (a serial arm's stiffness one and many, its loaded equilibria, a Gough platform's stiffness
    with its inverse kinematics and its loaded equilibria, the maps of both with their metrics) use the ones
    :func:`stiffpin.kernels.warm_up` compiled: a user's first call loads, it does not compile."""
    import json

    env = dict(os.environ, PYTHONPATH=str(ROOT), NUMBA_CACHE_DIR=str(tmp_path / "cache"), MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, "-c", _SIGNATURES, str(ROOT), str(tmp_path / "map.npz")], env=env, cwd=tmp_path,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    found = json.loads(done.stdout.splitlines()[-1])
    warm, after = found["warm"], found["after"]
    assert {name for name, sigs in warm.items() if sigs} >= {"stiffpin.kernels.serial._batch", "stiffpin.kernels.loaded.equilibria",
                                                              "stiffpin.ik.kernels.newton_iteration", "stiffpin.kernels.metrics._full_rank"}
    several = {name: sigs for name, sigs in after.items() if len(sigs) > 1}
    assert not several, several
    compiled_later = {name: sorted(set(sigs) - set(warm[name])) for name, sigs in after.items() if set(sigs) - set(warm[name])}
    assert not compiled_later, compiled_later
