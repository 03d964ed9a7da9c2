"""Concurrent use from planning code: several threads calling the same robot object, each with
its own configurations, get exactly what one thread gets.

stiffpin keeps one Pinocchio Data per thread (and per chain), so calls never share the scratch
space in which Pinocchio leaves placements and Jacobians. A shared Data would show up here: one
thread's forward kinematics overwriting another's between ``computeFrameJacobian`` and reading
``data.oMf`` gives a placement (and with it local axes, inverse kinematics) of the wrong
configuration. The thread switch interval is made tiny during these tests so that threads
interleave between every few bytecodes. (Checked by hand: with one Data shared by all threads,
patched in, the serial test fails. The platform's inverse kinematics reads placements from the
Jacobians Pinocchio returns, not from Data, so it does not depend on this.)
"""

from __future__ import annotations

import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import stiffpin

ROOT = Path(__file__).resolve().parent.parent
THREADS = 4
ROUNDS = 3


@pytest.fixture(autouse=True)
def _switch_often():
    before = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    yield
    sys.setswitchinterval(before)


def run_in_threads(work, inputs_per_thread):
    """Run ``work(inputs)`` in one thread per entry, started together; return their results."""
    barrier = threading.Barrier(len(inputs_per_thread))
    results, errors = [None] * len(inputs_per_thread), []

    def body(i, inputs):
        try:
            barrier.wait()
            results[i] = work(inputs)
        except BaseException as exc:  # reported below, with the thread that raised
            errors.append((i, exc))

    threads = [threading.Thread(target=body, args=(i, inputs)) for i, inputs in enumerate(inputs_per_thread)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not any(t.is_alive() for t in threads), "a thread did not finish"
    assert not errors, f"threads raised: {errors}"
    return results


def _arm_configurations(robot, n, seed):
    rng = np.random.default_rng(seed)
    Q = np.tile(robot.neutral(), (n, 1))
    for name, lo, hi in (("shoulder", -2.5, 2.5), ("elbow", -2.5, 2.5)):
        Q[:, robot.model.joints[robot.model.getJointId(name)].idx_q] = rng.uniform(lo, hi, n)
    return Q


def _analysis(result):
    return (np.asarray(result.stiffness), np.asarray(result.placement), result.rank, np.asarray(result.free_motions))


def test_threads_sharing_a_serial_robot_get_the_single_thread_results():
    robot = stiffpin.load(ROOT / "models" / "planar_arm.urdf")
    Q = _arm_configurations(robot, 48, seed=7)
    wrench = np.array([5.0, -50.0, 10.0, 0.5, 0.0, 1.0])
    rng = np.random.default_rng(11)
    orders = [rng.permutation(len(Q)) for _ in range(THREADS)]
    # One thread first, the same calls: the reference (batches and single calls take different
    # code paths, equal only to round-off, so each is compared with its own kind).
    ref_world = [robot.stiffness(q) for q in Q]
    ref_many = {tuple(np.sort(o[: len(o) // 2])): robot.stiffness_many(Q[np.sort(o[: len(o) // 2])], axes="local") for o in orders}
    ref_analysis = [_analysis(robot.analyze(q, axes="local", wrench=wrench)) for q in Q]
    ref_deflection = [robot.analyze(q, wrench=wrench).deflection() for q in Q]

    def work(order):
        out = []
        for _ in range(ROUNDS):
            for i in order:
                q = Q[i]
                out.append(("stiffness", i, robot.stiffness(q)))
                out.append(("analyze", i, _analysis(robot.analyze(q, axes="local", wrench=wrench))))
                out.append(("deflection", i, robot.analyze(q, wrench=wrench).deflection()))
            chunk = np.sort(order[: len(order) // 2])
            out.append(("many", tuple(chunk), robot.stiffness_many(Q[chunk], axes="local")))
        return out

    for out in run_in_threads(work, orders):
        for kind, key, value in out:
            if kind == "stiffness":
                np.testing.assert_array_equal(value, ref_world[key])
            elif kind == "analyze":
                K, T, rank, free = value
                np.testing.assert_array_equal(K, ref_analysis[key][0])
                np.testing.assert_array_equal(T, ref_analysis[key][1])
                assert rank == ref_analysis[key][2]
            elif kind == "deflection":
                np.testing.assert_array_equal(value, ref_deflection[key])
            else:
                np.testing.assert_array_equal(value, ref_many[key])


@pytest.mark.slow
def test_threads_sharing_a_gough_platform_get_the_single_thread_results():
    robot = stiffpin.load(ROOT / "models" / "gough_b.urdf")
    rng = np.random.default_rng(3)
    n = 24
    poses = np.column_stack(
        [rng.uniform(-0.04, 0.04, n), rng.uniform(-0.04, 0.04, n), rng.uniform(0.76, 0.84, n), rng.uniform(-0.05, 0.05, (n, 3))]
    )
    ref = np.stack([robot.stiffness(pose=p) for p in poses])
    ref_local = np.stack([robot.stiffness(pose=p, axes="local") for p in poses])
    ref_q = np.stack([robot.inverse_kinematics(p) for p in poses])
    ref_rank = [robot.analyze(pose=p).rank for p in poses]
    scale = np.abs(ref).max()

    def work(order):
        out = []
        for _ in range(ROUNDS):
            for i in order:
                out.append(("stiffness", i, robot.stiffness(pose=poses[i])))
                out.append(("local", i, robot.stiffness(pose=poses[i], axes="local")))
                out.append(("ik", i, robot.inverse_kinematics(poses[i])))
                result = robot.analyze(pose=poses[i])
                out.append(("analyze", i, (np.asarray(result.stiffness), result.rank)))
            chunk = np.sort(order[: n // 2])
            out.append(("many", tuple(chunk), robot.stiffness_many(poses=poses[chunk])))
        return out

    orders = [rng.permutation(n) for _ in range(THREADS)]
    # A batch's poses are warm-started from the pose before them in their lane, so the
    # converged joints may differ from the single calls' in the last bits: compare to 1e-9.
    for out in run_in_threads(work, orders):
        for kind, key, value in out:
            if kind == "stiffness":
                np.testing.assert_allclose(value, ref[key], rtol=0, atol=1e-9 * scale)
            elif kind == "local":
                np.testing.assert_allclose(value, ref_local[key], rtol=0, atol=1e-9 * scale)
            elif kind == "ik":
                np.testing.assert_allclose(value, ref_q[key], rtol=0, atol=1e-9)
            elif kind == "analyze":
                np.testing.assert_allclose(value[0], ref[key], rtol=0, atol=1e-9 * scale)
                assert value[1] == ref_rank[key]
            else:
                np.testing.assert_allclose(value, ref[list(key)], rtol=0, atol=1e-9 * scale)


def test_each_thread_starts_the_direct_kinematics_from_its_own_last_solution():
    """The robot's IK solver keeps the last solution per thread: threads solving the direct
    kinematics of different actuator values at once each find their own assembly, and each
    thread's last solution is the configuration it was last given, never another thread's."""
    robot = stiffpin.load(ROOT / "models" / "gough_b.urdf")
    poses = [[0.03, -0.02, 0.79, 0.02, -0.03, 0.04], [-0.03, 0.02, 0.82, -0.04, 0.02, -0.03], [0.0, 0.03, 0.8, 0.03, 0.03, 0.0],
             [0.02, 0.0, 0.77, 0.0, -0.02, 0.05]]
    configurations = [robot.inverse_kinematics(p) for p in poses]
    index = [robot.model.joints[robot.model.getJointId(name)].idx_q for name in robot.actuators]
    actuators = [dict(zip(robot.actuators, q[index].tolist())) for q in configurations]

    def work(k):
        out = []
        for _ in range(ROUNDS * 4):
            _, q = robot.forward_kinematics(actuators[k])
            mine = robot.spaces.user_from_compliant(robot.ik.last_solution[None])[0]
            out.append((np.abs(q - configurations[k]).max(), np.abs(mine - q).max()))
        return out

    for out in run_in_threads(lambda order: work(order[0]), [[k] for k in range(THREADS)]):
        for to_pose, to_last in out:
            assert to_pose < 1e-9 and to_last == 0.0


def test_threads_loading_robots_at_once_get_clean_errors_and_results(tmp_path):
    # Loading captures urdfdom's stderr process-wide; concurrent loads (good and bad files) must
    # neither lose an error message nor mix them up.
    bad = tmp_path / "bad.urdf"
    bad.write_text((ROOT / "models" / "planar_arm.urdf").read_text().replace('<origin xyz="0.5 0 0"/>', '<origin xyz="0.5 0"/>'))
    good = ROOT / "models" / "planar_arm.urdf"

    def work(paths):
        out = []
        for path in paths:
            try:
                out.append(("ok", stiffpin.load(path).stiffness({"shoulder": 0.4})))
            except stiffpin.StiffpinError as exc:
                out.append(("error", str(exc)))
        return out

    reference = stiffpin.load(good).stiffness({"shoulder": 0.4})
    plans = [[good, bad] * 5, [bad, good] * 5, [good] * 10, [bad] * 10]
    for paths, out in zip(plans, run_in_threads(work, plans)):
        for path, (kind, value) in zip(paths, out):
            if path == good:
                assert kind == "ok"
                np.testing.assert_array_equal(value, reference)
            else:
                assert kind == "error" and "elbow" in value and str(bad) in value, value
