"""Parallel map runs compute the robot the parent loaded (issue 17, item 1).

Workers used to reload ``robot.path`` relative to their own working directory: an annotation
file ``ann/arm.ann.xml`` naming ``robot="../arm.urdf"``, run from another folder, loaded another
``arm.urdf`` there (min 15345 N/m with ``--jobs 1``, 9160 N/m with ``--jobs 2``, exit 0), and
``erd:ur5`` became ``$PWD/erd:ur5``, whose AnnotationError could not even be pickled back. Now
each worker receives :class:`stiffpin.maps.RobotSource` (the URDF's text and the parsed
annotations), and every StiffpinError pickles.
"""

from __future__ import annotations

import importlib
import inspect
import pickle
import pkgutil
import re
from pathlib import Path

import numpy as np
import pytest

import stiffpin
from stiffpin import maps
from stiffpin.exceptions import StiffpinError
from stiffpin.maps.grid import grid_inputs

ROOT = Path(__file__).resolve().parent.parent
ARM = (ROOT / "models" / "planar_arm.urdf").read_text()
BLOCK = ARM[ARM.index("<stiffpin") : ARM.index("</stiffpin>") + len("</stiffpin>")]
PLAIN_ARM = ARM.replace(BLOCK, "")
#: Another arm of the same joint names, longer and with a softer forearm spring: what a worker
#: that re-resolves ``../arm.urdf`` from the wrong folder used to load.
DECOY_ARM = PLAIN_ARM.replace('<origin xyz="0.5 0 0"/>', '<origin xyz="0.9 0 0"/>')
GRID = {"shoulder": np.linspace(-1.0, 1.0, 5), "elbow": np.linspace(-1.5, 1.5, 4)}


def _all_stiffpin_errors() -> list[type]:
    """Every StiffpinError subclass defined anywhere in the stiffpin package."""
    for info in pkgutil.walk_packages(stiffpin.__path__, "stiffpin."):
        if ".symbolic" in info.name or info.name.endswith("__main__"):
            continue  # SymPy: slow to import, and it defines no error class
        importlib.import_module(info.name)
    found, todo = set(), [StiffpinError]
    while todo:
        cls = todo.pop()
        if cls not in found and cls.__module__.startswith("stiffpin"):
            found.add(cls)
            todo.extend(cls.__subclasses__())
    return sorted(found, key=lambda c: (c.__module__, c.__name__))


def _example(cls: type) -> StiffpinError:
    """An instance of ``cls`` built from its own signature: strings, a line number, a list."""
    values = {"line": 7, "available": ["a", "b"], "residual": 1e-3, "size": 10, "limit": 5}
    args = []
    for name, p in inspect.signature(cls.__init__).parameters.items():
        if name == "self" or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        if p.default is inspect.Parameter.empty:
            args.append(values.get(name, f"{name} with a \u202e bidi character"))
    return cls(*args)


@pytest.mark.parametrize("cls", _all_stiffpin_errors(), ids=lambda c: c.__name__)
def test_every_stiffpin_error_survives_a_pickle_round_trip(cls):
    error = _example(cls)
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is cls
    assert str(back) == str(error) and back.args == error.args
    assert vars(back) == vars(error)


def test_the_error_classes_found_include_those_raised_across_processes():
    names = {c.__name__ for c in _all_stiffpin_errors()}
    assert {"AnnotationError", "NameNotFound", "RobotNotFound", "KinematicsError", "OutputError", "LimitError"} <= names


@pytest.fixture
def arm_elsewhere(tmp_path, monkeypatch):
    """``work/ann/arm.ann.xml`` naming ``robot="../arm.urdf"``, run from ``run/`` whose parent
    holds a decoy ``arm.urdf``: the path as the user wrote it names another file from here."""
    (tmp_path / "work" / "ann").mkdir(parents=True)
    (tmp_path / "run").mkdir()
    (tmp_path / "work" / "arm.urdf").write_text(PLAIN_ARM)
    (tmp_path / "arm.urdf").write_text(DECOY_ARM)
    annotation = BLOCK.replace('<stiffpin version="1">', '<stiffpin version="1" robot="../arm.urdf">')
    (tmp_path / "work" / "ann" / "arm.ann.xml").write_text(annotation)
    monkeypatch.chdir(tmp_path / "run")
    return tmp_path


def _sources(tmp_path):
    """(label, robot) for every source kind: a file, an annotation file naming its robot, erd:."""
    return [
        ("file", stiffpin.load(ROOT / "models" / "planar_arm.urdf")),
        ("annotation file", stiffpin.load("../work/ann/arm.ann.xml")),
        ("erd", stiffpin.load("erd:ur5", annotations=ROOT / "models" / "ur5.stiffpin.xml")),
    ]


def _grid(robot):
    if "shoulder" in robot.joint_names:
        return GRID
    return {"shoulder_lift_joint": np.linspace(-1.0, 0.0, 3), "elbow_joint": np.linspace(0.5, 1.5, 4)}


def test_the_decoy_is_a_different_robot(arm_elsewhere):
    robot = stiffpin.load("../work/ann/arm.ann.xml")
    decoy = stiffpin.load(arm_elsewhere / "arm.urdf", annotations=arm_elsewhere / "work" / "ann" / "arm.ann.xml")
    q = {"shoulder": 0.3, "elbow": -0.6}
    assert not np.allclose(robot.stiffness(q), decoy.stiffness(q), rtol=1e-3)


def test_a_robot_source_rebuilds_the_robot_without_its_files(arm_elsewhere):
    for label, robot in _sources(arm_elsewhere):
        source = pickle.loads(pickle.dumps(maps.RobotSource.of(robot)))
        if label == "annotation file":
            # The files are gone or changed: the source does not read them again.
            (arm_elsewhere / "work" / "arm.urdf").write_text(DECOY_ARM)
            (arm_elsewhere / "work" / "ann" / "arm.ann.xml").unlink()
        rebuilt = source.load()
        assert type(rebuilt) is type(robot) and rebuilt.path == robot.path
        Q = grid_inputs(robot, _grid(robot))[1]
        np.testing.assert_allclose(rebuilt.stiffness_many(Q), robot.stiffness_many(Q), rtol=1e-12, atol=0)
        assert source == maps.RobotSource.of(rebuilt) and hash(source) == hash(maps.RobotSource.of(rebuilt))


def _assert_same_map(a, b):
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_array_equal(a.stiffness, b.stiffness)
    for name in a.metrics:
        np.testing.assert_array_equal(a.metrics[name], b.metrics[name])


@pytest.mark.slow
def test_jobs_2_equals_jobs_1_for_every_source_kind_from_another_folder(arm_elsewhere):
    for label, robot in _sources(arm_elsewhere):
        serial = maps.stiffness_map(robot, _grid(robot), chunk_size=4)
        if label == "annotation file":
            (arm_elsewhere / "work" / "arm.urdf").write_text(DECOY_ARM)  # the workers must not read it
        parallel = maps.stiffness_map(robot, _grid(robot), chunk_size=4, jobs=2)
        _assert_same_map(serial, parallel)


@pytest.mark.slow
def test_cli_jobs_2_equals_jobs_1_for_the_annotation_file_naming_its_robot(arm_elsewhere, capsys):
    from stiffpin.cli import main

    args = ["map", "../work/ann/arm.ann.xml", "--grid", "shoulder=-1:1:9", "--grid", "elbow=-1.5:1.5:5", "--chunk-size", "8"]
    assert main([*args, "--out", "one.npz"]) == 0
    assert main([*args, "--jobs", "2", "--out", "two.npz"]) == 0
    out = capsys.readouterr().out
    minima = re.findall(r"min[^\n]*", out)
    assert len(minima) >= 2 and minima[0] == minima[1]
    with np.load("one.npz") as one, np.load("two.npz") as two:
        assert set(one.files) == set(two.files)
        for key in set(one.files) - {"elapsed"}:  # the run time [s] differs, nothing else
            np.testing.assert_array_equal(one[key], two[key])


@pytest.mark.slow
def test_a_dask_cluster_equals_jobs_1_for_every_source_kind_from_another_folder(arm_elsewhere):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0") as cluster:
        with distributed.Client(cluster) as client:
            for label, robot in _sources(arm_elsewhere):
                serial = maps.stiffness_map(robot, _grid(robot), chunk_size=4)
                if label == "annotation file":
                    (arm_elsewhere / "work" / "arm.urdf").write_text(DECOY_ARM)
                _assert_same_map(serial, maps.stiffness_map(robot, _grid(robot), chunk_size=4, client=client))


def test_a_worker_error_reaches_the_parent_as_the_same_stiffpin_error():
    # What a process pool does with an exception raised in a worker: pickle it back.
    from stiffpin.sources import RobotNotFound

    with pytest.raises(RobotNotFound) as info:
        stiffpin.load("erd:no_such_robot", annotations=ROOT / "models" / "ur5.stiffpin.xml")
    back = pickle.loads(pickle.dumps(info.value))
    assert isinstance(back, RobotNotFound) and back.name == "no_such_robot" and "ur5" in back.available
