"""Documented size limits, checked before any heavy work (issue 17, item 4).

A 6000-joint chain made Pinocchio's URDF loader segfault (exit 139, no message); a 20 MB URDF
of 1e5 joints ran 226 s to a MemoryError; ``--grid shoulder=0:1:1000000000`` and a 1e19-step
grid were tracebacks, ±1e308 grids printed RuntimeWarnings, ``--jobs 1000`` started a process
per chunk. Each limit is in docs/guarantees.md.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import one_line_status_2
from urdf_texts import chain_urdf

import stiffpin
from stiffpin import maps
from stiffpin.annotations import MAX_DOF, MAX_FILE_BYTES, MAX_JOINTS, MAX_LINKS
from stiffpin.exceptions import LimitError

ROOT = Path(__file__).resolve().parent.parent
ARM = str(ROOT / "models" / "planar_arm.urdf")


# -- joints, links, file size ------------------------------------------------------------------


def test_a_chain_at_the_joint_and_dof_limits_loads_and_computes(tmp_path):
    path = tmp_path / "chain.urdf"
    path.write_text(chain_urdf(MAX_JOINTS, moving=MAX_DOF))
    robot = stiffpin.load(path)
    assert len(robot.frame_names) > MAX_JOINTS and robot.nq == MAX_DOF
    K = robot.stiffness({"j1": 0.2})
    assert np.all(np.isfinite(K)) and np.allclose(K, K.T, rtol=1e-9, atol=1e-9 * np.abs(K).max())
    assert np.linalg.eigvalsh(K).min() > 0


def test_one_joint_over_the_limit_is_refused_in_one_line(tmp_path, capsys):
    path = tmp_path / "chain.urdf"
    path.write_text(chain_urdf(MAX_JOINTS + 1))
    with pytest.raises(LimitError) as info:
        stiffpin.load(path)
    assert info.value.what == "joints" and info.value.size == MAX_JOINTS + 1 and info.value.limit == MAX_JOINTS
    one_line_status_2(capsys, ["check", str(path)], f"{MAX_JOINTS + 1} joints", f"at most {MAX_JOINTS} joints")


def test_one_degree_of_freedom_over_the_limit_is_refused_before_pinocchio_data(tmp_path, capsys):
    path = tmp_path / "chain.urdf"
    path.write_text(chain_urdf(MAX_DOF + 1, moving=MAX_DOF + 1))
    with pytest.raises(LimitError) as info:
        stiffpin.load(path)
    assert info.value.size == MAX_DOF + 1 and info.value.limit == MAX_DOF
    text = chain_urdf(MAX_DOF - 5, moving=MAX_DOF - 5).replace("<endpoint", '<spring name="s" link="l3"><stiffness diagonal="1 1 1 1 1 1"/></spring><endpoint')
    path.write_text(text)  # 123 joints and a 6-D link spring: 129
    one_line_status_2(capsys, ["check", str(path)], f"{MAX_DOF + 1} degrees of freedom", f"at most {MAX_DOF}")


def test_too_many_links_are_refused_in_one_line(tmp_path, capsys):
    path = tmp_path / "links.urdf"
    path.write_text(chain_urdf(3, links=MAX_LINKS + 1))
    one_line_status_2(capsys, ["check", str(path)], f"{MAX_LINKS + 1} links")


def test_a_file_over_the_size_limit_is_refused_before_it_is_parsed(tmp_path, capsys, monkeypatch):
    path = tmp_path / "big.urdf"
    text = chain_urdf(2)
    path.write_text(text.replace("<robot", "<!--" + "x" * MAX_FILE_BYTES + "-->\n<robot", 1))
    import lxml.etree

    def never(*args, **kwargs):
        raise AssertionError("the file was parsed")

    monkeypatch.setattr(lxml.etree, "fromstring", never)
    one_line_status_2(capsys, ["check", str(path)], "big.urdf", "MiB")


def test_a_refused_annotation_file_is_also_limited(tmp_path, capsys):
    (tmp_path / "arm.xml").write_bytes(b"<stiffpin>" + b" " * (MAX_FILE_BYTES + 1) + b"</stiffpin>")
    one_line_status_2(capsys, ["check", "erd:ur5", "--annotations", str(tmp_path / "arm.xml")], "arm.xml", "MiB")


CHILD = """
    import sys, threading
    sys.path.insert(0, {root!r})
    sys.path.insert(0, {tests!r})
    import pinocchio as pin
    from urdf_texts import chain_urdf
    if {thread_stack}:
        threading.stack_size({thread_stack})
        out = []
        worker = threading.Thread(target=lambda: out.append(pin.buildModelFromXML(chain_urdf({n}, moving=0)).nframes))
        worker.start()
        worker.join()
        print(out[0])
    else:
        print(pin.buildModelFromXML(chain_urdf({n}, moving=0)).nframes)
"""


def _pinocchio_loads(n: int, thread_stack: int = 0) -> subprocess.CompletedProcess:
    """Pinocchio alone on an n-joint chain, in a child with the default 8 MiB stack (or in a
    thread of ``thread_stack`` bytes)."""
    code = textwrap.dedent(CHILD.format(root=str(ROOT), tests=str(ROOT / "tests"), n=n, thread_stack=thread_stack))
    return subprocess.run(["/bin/sh", "-c", f'ulimit -s 8192 && exec "{sys.executable}" -c "$0"', code], capture_output=True, text=True, timeout=300)


@pytest.mark.slow
def test_the_joint_limit_stays_below_pinocchios_stack_overflow():
    # A chain of fixed joints: each adds a body frame and a joint frame to the universe's two.
    for n, thread_stack in ((6 * MAX_JOINTS, 0), (MAX_JOINTS, 2 << 20)):
        survives = _pinocchio_loads(n, thread_stack)
        assert survives.returncode == 0 and survives.stdout.split() == [str(2 * n + 2)], (n, survives.stderr)
    # Where the limit comes from: Pinocchio 4.1's loader dies by SIGSEGV on a 6000-joint chain,
    # and on 1000 joints in a thread with a 2 MiB stack. If a Pinocchio release stops
    # recursing, this fails and MAX_JOINTS may be raised.
    assert _pinocchio_loads(6000).returncode == -11
    assert _pinocchio_loads(1000, 2 << 20).returncode == -11


@pytest.mark.slow
def test_a_6e4_joint_file_is_refused_in_seconds_not_minutes(tmp_path, capsys):
    # 6e4 fixed joints in 6 MB: under the file limit, so the joint count refuses it after one
    # parse (0.7 s here; a 1e5-joint file used to run 226 s to a MemoryError).
    parts = ['<robot name="wide">', '<link name="r"/>']
    parts += [f'<link name="k{i}"/><joint name="f{i}" type="fixed"><parent link="r"/><child link="k{i}"/></joint>' for i in range(60_000)]
    text = "\n".join([*parts, "</robot>"])
    assert len(text) < MAX_FILE_BYTES
    (tmp_path / "wide.urdf").write_text(text)
    one_line_status_2(capsys, ["check", str(tmp_path / "wide.urdf")], "60000 joints")


# -- grids and jobs ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "spec, fragment",
    [
        ("shoulder=0:1:1000000000", "points"),
        ("shoulder=0:1:10000000000000000000", "points"),
        ("shoulder=-1e308:1e308:5", "within ±1e+09"),
        ("shoulder=0:1e10:5", "within ±1e+09"),
    ],
)
def test_grids_beyond_the_limits_are_one_line_before_the_robot_loads(capsys, monkeypatch, spec, fragment):
    import stiffpin.cli.common as common

    monkeypatch.setattr(common, "load_robot", lambda args: pytest.fail("the robot was loaded"))
    one_line_status_2(capsys, ["map", ARM, "--grid", spec], fragment)


def test_the_product_of_the_axes_is_limited(capsys):
    side = int(np.sqrt(maps.MAX_GRID_POINTS)) + 1
    one_line_status_2(capsys, ["map", ARM, "--grid", f"shoulder=-1:1:{side}", "--grid", f"elbow=-1:1:{side}"], f"{side} x {side}")
    with pytest.raises(LimitError, match="points"):
        maps.stiffness_map(stiffpin.load(ARM), {"shoulder": np.zeros(side), "elbow": np.zeros(side)})


def test_a_grid_at_the_limit_is_accepted_by_the_check():
    assert maps.check_grid_points([maps.MAX_GRID_POINTS]) == maps.MAX_GRID_POINTS
    assert maps.check_grid_points([10**6 // 8, 8]) == 10**6
    with pytest.raises(LimitError):
        maps.check_grid_points([10**10] * 40)  # exact integers: no overflow to a small number


def test_jobs_beyond_the_cpus_are_refused_unless_asked(capsys):
    cpus = maps.cpu_count()
    one_line_status_2(capsys, ["map", ARM, "--grid", "shoulder=-1:1:3", "--jobs", "1000"], f"the {cpus} CPUs", "--oversubscribe")
    assert maps.check_jobs(cpus) == cpus
    assert maps.check_jobs(1000, oversubscribe=True) == 1000
    with pytest.raises(LimitError):
        maps.stiffness_map(stiffpin.load(ARM), {"shoulder": [0.0, 0.1]}, jobs=cpus + 1)


@pytest.mark.slow
def test_oversubscribed_jobs_start_no_more_processes_than_chunks(tmp_path, monkeypatch):
    import concurrent.futures

    started = []
    real = concurrent.futures.ProcessPoolExecutor

    def counting(max_workers=None, **kwargs):
        started.append(max_workers)
        return real(max_workers=max_workers, **kwargs)

    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", counting)
    robot = stiffpin.load(ARM)
    grid = {"shoulder": np.linspace(-1, 1, 4)}
    result = maps.stiffness_map(robot, grid, jobs=64, oversubscribe=True, chunk_size=2)
    assert started == [2]
    np.testing.assert_array_equal(result.stiffness, maps.stiffness_map(robot, grid, chunk_size=2).stiffness)


def test_env_cpu_count_is_the_affinity_mask():
    if hasattr(os, "sched_getaffinity"):
        assert maps.cpu_count() == len(os.sched_getaffinity(0))


def test_a_gough_platform_with_beam_legs_of_144_dof_loads():
    """Issue 27: 128 refused ordinary models (a Gough platform with beam legs: 144 and 147 dof).
    Two more 6-D springs of stiffness k a leg on the shipped Gough B (72 dof) make 144. In series
    with the rest they soften the platform by C / k to first order: the change at k = 1e10 is ten
    times the change at 1e11, and both vanish as k grows."""
    text = (ROOT / "models" / "gough_b.urdf").read_text()

    def with_springs(k: float):
        extra = "".join(f'<spring name="leg{i}_{link}_flex" link="leg{i}_{link}"><stiffness diagonal="{" ".join([repr(k)] * 6)}"/></spring>'
                        for i in range(1, 7) for link in ("base", "cylinder"))
        return stiffpin.load(text.replace("<endpoint", extra + "<endpoint", 1))

    pose = [0.0, 0.0, 0.8, 0.0, 0.0, 0.0]
    K0 = stiffpin.load(text).stiffness(pose=pose)
    soft, stiff = with_springs(1e10), with_springs(1e11)
    assert soft.compliant_model.nv == 144 <= MAX_DOF
    d10, d11 = K0 - soft.stiffness(pose=pose), K0 - stiff.stiffness(pose=pose)
    assert np.abs(d11).max() < 1e-3 * np.abs(K0).max()
    big = np.abs(d10) > 1e-3 * np.abs(d10).max()
    np.testing.assert_allclose(d10[big] / d11[big], 10.0, rtol=0.02)
