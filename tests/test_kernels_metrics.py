"""The compiled map kernels (stiffpin.kernels.metrics) against the NumPy reference.

A map's chunk computed with the kernels equals the same chunk on the NumPy backend (``robot.backend``)
(every point through stiffpin.metrics and maps.chunk.point_metrics) to 1e-12 relative on the
zoo's serial and parallel entries (their own samples, plus unreachable inputs), on the
example-robot-data arms (random and singular configurations), and on Gough platforms A (rank 5
along its singular rotation) and B. The kernels' pieces are checked against independent
computations: H H^T against a dense inverse, the rank decision against the SVD of the reference,
the metrics against point_metrics on random stiffness matrices (conditioned up to 1e3 from K, up
to 1e10 from a shared factor). The one-pass
chunk (IK Jacobians reused) is checked against the old computation path: IK, then
stiffness_many(Q), resisted_wrenches(Q), wrench_spaces and point_metrics.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import stiffpin
from models import zoo
from models.zoo import erd_arms
from stiffpin import kernels
from stiffpin import metrics as reference_metrics
from stiffpin import stiffness as sm
from stiffpin.kernels import metrics as kernel
from stiffpin.maps import compute_chunk, home_pose
from stiffpin.maps.chunk import point_metrics, resisted_wrenches

MODELS = Path(__file__).resolve().parent.parent / "models"

pytestmark = pytest.mark.skipif(not kernels.available(), reason="numba not installed")

RTOL = 1e-12
WRENCH = np.array([30.0, -20.0, 50.0, 2.0, -1.0, 3.0])
ENTRIES = zoo.entries()
SERIAL = sorted(name for name, m in ENTRIES.items() if m.KIND == "serial")
PARALLEL = sorted(name for name, m in ENTRIES.items() if m.KIND == "parallel")
ARMS = ("ur5", "panda", "kinova", "so100")


def assert_same_chunk(actual: dict, expected: dict, rtol: float = RTOL, what: str = "") -> None:
    """Two chunks' arrays: the same keys, equal statuses and ranks, the same NaN/inf pattern, and
    finite values equal to ``rtol`` relative (element by element), times the point's condition
    number where it exceeds 1: with every kernel on (the IK's, the chain's, the metrics') two
    correct evaluations of an ill-conditioned point differ by about eps times its condition (a
    planar robot's rotation block, Gough A near its singular home pose, an arm near a singularity).
    """
    assert actual.keys() == expected.keys(), what
    condition = expected.get("condition")
    n = next(iter(expected.values())).shape[0]
    amplify = np.ones(n) if condition is None else np.where(np.isfinite(condition), np.maximum(condition, 1.0), 1.0)
    for key, e in expected.items():
        a = actual[key]
        assert a.shape == e.shape and a.dtype == e.dtype, f"{what}: {key}"
        if a.dtype.kind != "f":
            np.testing.assert_array_equal(a, e, err_msg=f"{what}: {key}")
            continue
        np.testing.assert_array_equal(np.isnan(a), np.isnan(e), err_msg=f"{what}: {key} (NaN)")
        np.testing.assert_array_equal(np.isinf(a), np.isinf(e), err_msg=f"{what}: {key} (inf)")
        fin = np.isfinite(e)
        a, e = np.where(fin, a, 0.0), np.where(fin, e, 0.0)  # the patterns are equal: compare the finite values
        tol = (rtol * amplify).reshape((n,) + (1,) * (e.ndim - 1)) * np.ones_like(e)
        if key == "q":  # joint values [rad, m]: relative, but absolute near zero (an angle of 1e-17 rad is zero)
            np.testing.assert_array_less(np.abs(a - e)[fin], (tol * np.maximum(np.abs(e), 1.0))[fin], err_msg=f"{what}: {key}")
        elif key == "stiffness":  # a matrix: relative to its largest entry
            size = np.nanmax(np.abs(e), axis=(1, 2), keepdims=True, initial=0.0) * np.ones_like(e)
            np.testing.assert_array_less(np.abs(a - e)[fin], (tol * size)[fin] + 1e-300, err_msg=f"{what}: {key}")
        else:
            np.testing.assert_array_less(np.abs(a - e)[fin], (tol * np.abs(e))[fin] + 1e-300, err_msg=f"{what}: {key}")


def kernel_and_reference(robot, kind, inputs, wrench=WRENCH):
    on = compute_chunk(robot, kind, inputs, wrench)
    before, robot.backend = robot.backend, "numpy"
    try:
        off = compute_chunk(robot, kind, inputs, wrench)
    finally:
        robot.backend = before
    return on, off


@pytest.fixture(scope="module")
def gough_b():
    return stiffpin.load(str(MODELS / "gough_b.urdf"))


@pytest.fixture(scope="module")
def gough_a():
    return stiffpin.load(str(MODELS / "gough_a.urdf"))


def _gough_poses(robot, rng, n):
    poses = home_pose(robot) + rng.uniform(-0.05, 0.05, (n, 6)) * [1, 1, 1, 0.5, 0.5, 0.5]
    poses[:3, 2] += 5.0  # out of reach
    return poses


@pytest.mark.slow
@pytest.mark.parametrize("name", PARALLEL)
def test_a_parallel_zoo_chunk_with_kernels_equals_the_reference(name):
    robot = stiffpin.load(zoo.path(name))
    poses = ENTRIES[name].samples(np.random.default_rng(5), 24)["poses"]
    poses = np.concatenate([poses, poses[:2] + [0, 0, 5.0, 0, 0, 0]])  # and two out of reach
    on, off = kernel_and_reference(robot, "pose", poses)
    assert_same_chunk(on, off, what=name)
    assert (on["status"][-2:] == 2).all()


@pytest.mark.parametrize("name", SERIAL)
def test_a_serial_zoo_chunk_with_kernels_equals_the_reference(name):
    robot = stiffpin.load(zoo.path(name))
    Q = np.array([robot.configuration(q) for q in ENTRIES[name].samples(np.random.default_rng(6), 24)["q"]])
    Q = np.concatenate([Q, robot.neutral()[None]])  # zero: straight, often singular
    on, off = kernel_and_reference(robot, "joints", Q)
    assert_same_chunk(on, off, what=name)


@pytest.mark.slow
@pytest.mark.parametrize("name", ARMS)
def test_an_erd_arm_chunk_with_kernels_equals_the_reference(name, tmp_path):
    path = tmp_path / f"{name}.stiffpin.xml"
    path.write_text(erd_arms.annotation(name))
    robot = stiffpin.load(path)
    rng = np.random.default_rng(7)
    low = np.maximum(robot.model.lowerPositionLimit, -2.5)
    high = np.minimum(robot.model.upperPositionLimit, 2.5)
    Q = rng.uniform(low, np.maximum(high, low), (40, robot.nq))
    Q[0] = robot.neutral()  # the stretched arm: the springs leave a twist rigid (no stiffness)
    on, off = kernel_and_reference(robot, "joints", Q)
    assert_same_chunk(on, off, what=name)
    if name in ("ur5", "so100"):  # stretched (ur5) or five springs (so100): no stiffness, singular
        assert on["status"][0] == 1


@pytest.mark.slow
def test_gough_chunks_with_kernels_equal_the_reference_singular_and_unreachable_included(gough_a, gough_b):
    rng = np.random.default_rng(8)
    for robot in (gough_a, gough_b):
        poses = _gough_poses(robot, rng, 120)
        on, off = kernel_and_reference(robot, "pose", poses)
        assert_same_chunk(on, off, what=robot.path)
        assert (on["status"][:3] == 2).all()
        for wrench in (None, np.zeros(6)):
            assert_same_chunk(*kernel_and_reference(robot, "pose", poses[:20], wrench), what=f"{robot.path}, wrench {wrench}")
    # Case A's home pose is singular (rank 5): the reference decides it, and says so.
    on, off = kernel_and_reference(gough_a, "pose", home_pose(gough_a)[None])
    assert on["rank"][0] == off["rank"][0] < 6 and on["status"][0] == 1


def test_the_kernels_decide_the_ordinary_points_of_gough_b(gough_b):
    """Not a path that hands everything back: at reachable poses of case B every point's rank
    is decided (6) and its metrics computed by the kernels."""
    poses = _gough_poses(gough_b, np.random.default_rng(9), 60)[3:]
    _, ok, K, J_q = gough_b.stiffness_and_passive_jacobians(poses, reference=gough_b.neutral())
    assert ok.all()
    starts = np.cumsum([0] + [J.shape[2] for J in J_q])
    assert kernel.full_rank(np.concatenate(J_q, axis=2), starts, sm.scaling(gough_b.characteristic_length)).all()
    assert kernel.factor_from_stiffness(K, sm.scaling(gough_b.characteristic_length))[1].all()


def test_one_pass_pose_chunk_equals_the_old_computation_path(gough_a, gough_b):
    """IK Jacobians reused (one pass) against IK, stiffness_many(Q), resisted_wrenches(Q):
    the difference is the IK's tolerance (1e-13) carried through, well under 1e-9."""
    rng = np.random.default_rng(10)
    for robot in (gough_a, gough_b):
        poses = np.concatenate([home_pose(robot)[None], _gough_poses(robot, rng, 30)[3:]])
        new = compute_chunk(robot, "pose", poses, WRENCH)
        Q, ok, _ = robot.inverse_kinematics_many(poses, reference=robot.neutral(), on_failure="nan")
        assert ok.all()
        D = sm.scaling(robot.characteristic_length)
        K = robot.stiffness_many(Q)
        U, rank = reference_metrics.wrench_spaces(resisted_wrenches(robot, Q, D), D)
        old = point_metrics(K, U, rank, D, WRENCH)
        np.testing.assert_allclose(new["stiffness"], K, rtol=0, atol=1e-10 * np.abs(K).max())
        np.testing.assert_array_equal(new["rank"], rank)
        np.testing.assert_array_equal(new["q"], Q)
        # Inputs equal to 1e-15; a metric moves by about eps times the condition (case A: rank
        # 5 everywhere, condition up to 3e7 on its resisted wrenches).
        tol = 1e-12 * np.maximum(old["condition"], 1.0)
        for name, values in old.items():
            np.testing.assert_array_equal(np.isfinite(new[name]), np.isfinite(values), err_msg=f"{robot.path}: {name}")
            fin = np.isfinite(values)
            a, b = np.where(fin, new[name], 0.0), np.where(fin, values, 0.0)
            np.testing.assert_array_less(np.abs(a - b)[fin], (tol * np.abs(b))[fin] + 1e-300, err_msg=f"{robot.path}: {name}")


def _random_stiffness(rng, n, max_condition):
    """SPD matrices (n, 6, 6) with eigenvalues log-uniform over [1, max_condition] times 1e5."""
    out = np.empty((n, 6, 6))
    for i in range(n):
        Qr, _ = np.linalg.qr(rng.normal(size=(6, 6)))
        ev = 1e5 * np.exp(rng.uniform(0, np.log(max_condition), 6))
        out[i] = Qr @ np.diag(ev) @ Qr.T
    return 0.5 * (out + np.swapaxes(out, 1, 2))


def test_the_factor_of_a_stiffness_is_its_inverse_and_near_singular_ones_are_handed_back():
    rng = np.random.default_rng(12)
    D = sm.scaling(0.3)
    K = _random_stiffness(rng, 50, 1e8)
    H, ok = kernel.factor_from_stiffness(K, D)
    assert ok.all()
    C = H @ np.swapaxes(H, 1, 2)
    np.testing.assert_allclose(C @ K, np.broadcast_to(np.eye(6), K.shape), atol=1e-6)  # cond 1e8: eps * cond
    # A singular K (eigenvalue 0) and one whose smallest eigenvalue the reference would clamp.
    Qr, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    bad = np.stack([Qr @ np.diag([0.0, 1, 2, 3, 4, 5]) @ Qr.T, Qr @ np.diag([1e-18, 1, 2, 3, 4, 5]) @ Qr.T, np.full((6, 6), np.nan)])
    assert not kernel.factor_from_stiffness(bad, np.ones(6))[1].any()


@pytest.mark.parametrize("max_condition", [10.0, 1e3])
def test_rank6_metrics_from_the_stiffness_equal_point_metrics(max_condition):
    """A parallel robot's route: the factor from K (the kernel's eigen-decomposition against the
    reference's), the metrics from it; equal to 1e-12 while eps times the condition is below it."""
    rng = np.random.default_rng(int(np.log10(max_condition)))
    D = sm.scaling(0.4)
    K = _random_stiffness(rng, 60, max_condition)
    U = np.broadcast_to(np.eye(6), K.shape).copy()
    expected = point_metrics(K, U, np.full(K.shape[0], 6), D, WRENCH)
    H, ok = kernel.factor_from_stiffness(K, D)
    assert ok.all()
    actual = kernel.rank6_metrics(H, D, WRENCH)
    assert actual.keys() == expected.keys()
    for name, values in expected.items():
        np.testing.assert_allclose(actual[name], values, rtol=RTOL, err_msg=name)


@pytest.mark.parametrize("max_condition", [10.0, 1e4, 1e10])
def test_rank6_metrics_from_a_factor_equal_point_metrics(max_condition):
    """A serial chain's route: one factor H (6 x 9, H H^T conditioned up to 1e10) given to both;
    below COND_LIMIT the kernel reads eigenvalues of H H^T, above it singular values of H, as the
    reference does: equal to 1e-12 either way."""
    rng = np.random.default_rng(20 + int(np.log10(max_condition)))
    D = sm.scaling(0.4)
    K = _random_stiffness(rng, 60, max_condition)
    L = np.linalg.cholesky(np.linalg.inv(K))  # K^-1 = L L^T
    H = np.concatenate([L @ np.linalg.qr(rng.normal(size=(6, 6)))[0], np.zeros((60, 6, 3))], axis=2)
    U = np.broadcast_to(np.eye(6), K.shape).copy()
    expected = point_metrics(K, U, np.full(K.shape[0], 6), D, WRENCH, H)
    actual = kernel.rank6_metrics(H, D, WRENCH)
    for name, values in expected.items():
        np.testing.assert_allclose(actual[name], values, rtol=RTOL, err_msg=name)


def _reference_rank(J_q_list, D):
    W = np.concatenate([sm.wrench_basis(J, D) for J in J_q_list], axis=2)
    return reference_metrics.wrench_spaces(W, D)[1]


def test_the_rank_decision_is_the_reference_one_or_handed_back():
    """Random legs' passive columns, some dependent by construction, some within round-off of
    the rank threshold: wherever the kernel says rank 6, the reference does; where the reference
    has rank 6 with a clear margin, the kernel takes it."""
    rng = np.random.default_rng(13)
    D = sm.scaling(0.25)
    n, legs = 400, 6
    J_q = []
    for _ in range(legs):
        J = rng.normal(size=(n, 6, 5))
        J[: n // 4, :, 4] = J[: n // 4, :, 3] * 2.0 + J[: n // 4, :, 0]  # dependent: the leg resists 2 wrenches
        J[n // 4 : n // 2, :, 4] = J[n // 4 : n // 2, :, 3] + 1e-9 * rng.normal(size=(n // 4, 6))  # at the threshold
        J_q.append(J)
    # Points where every leg resists the same wrench: rank 1.
    for J in J_q[1:]:
        J[-20:] = J_q[0][-20:]
    starts = np.arange(legs + 1) * 5
    full = kernel.full_rank(np.concatenate(J_q, axis=2), starts, D)
    rank = _reference_rank(J_q, D)
    assert (rank[full] == 6).all()
    assert not full[-20:].any() and (rank[-20:] < 6).all()
    clear = np.arange(n) >= n // 2
    clear[-20:] = False
    assert full[clear].all()  # the kernel decides the ordinary points


def test_a_chain_without_passive_joints_is_full_rank_and_one_with_them_is_handed_back():
    D = sm.scaling(0.5)
    rng = np.random.default_rng(14)
    assert kernel.full_rank(np.zeros((3, 6, 0)), np.array([0, 0]), D).all()
    assert not kernel.full_rank(rng.normal(size=(3, 6, 2)), np.array([0, 2]), D).any()
    # A zero passive column is dependent (ratio 0): nothing is free.
    assert kernel.full_rank(np.zeros((3, 6, 1)), np.array([0, 1]), D).all()


def test_warm_up_compiles_every_kernel():
    kernel.warm_up()
    for f in (kernel._full_rank, kernel._factor_from_stiffness, kernel._rank6_metrics):  # noqa: SLF001 - numba dispatchers
        assert f.signatures, f


# -- running a map: the matrices optional, the chunks gathered as they come ------------------


def test_a_map_without_matrices_has_the_same_metrics_and_no_stiffness_in_its_file(tmp_path):
    from stiffpin.cli import main
    from stiffpin.maps import load_map

    args = [
        "map",
        str(MODELS / "gough_b.urdf"),
        "--grid",
        "x=-0.05:0.05:7",
        "--grid",
        "y=-0.05:0.05:5",
        "--fixed",
        "z=0.8",
        "--wrench",
        *map(str, WRENCH),
        "--chunk-size",
        "8",
        "--quiet",
    ]
    assert main([*args, "--out", str(tmp_path / "full.npz")]) == 0
    assert main([*args, "--no-matrices", "--out", str(tmp_path / "bare.npz")]) == 0
    with np.load(tmp_path / "full.npz") as full, np.load(tmp_path / "bare.npz") as bare:
        assert set(full.files) - set(bare.files) == {"stiffness"} and set(bare.files) <= set(full.files)
        for key in bare.files:
            if key != "elapsed":
                np.testing.assert_array_equal(bare[key], full[key], err_msg=key)
    loaded = load_map(tmp_path / "bare.npz")
    assert loaded.stiffness is None and loaded.metrics.keys() == load_map(tmp_path / "full.npz").metrics.keys()
    assert "stiffness map" in loaded.summary("min_translational")


def test_the_process_pool_holds_a_few_chunks_in_flight_not_the_whole_grid(monkeypatch, gough_b):
    """The runner submits at most IN_FLIGHT_PER_JOB chunks per process before results come back
    (counted on a thread pool standing in for the processes), and gathers them into the same
    arrays as the serial run."""
    import concurrent.futures
    import threading

    from stiffpin.maps import run, stiffness_map

    counts = {"now": 0, "most": 0}
    lock = threading.Lock()

    class CountingPool(concurrent.futures.ThreadPoolExecutor):
        def __init__(self, max_workers, mp_context=None, initializer=None, initargs=()):
            super().__init__(max_workers=max_workers)  # threads of this process: no parent to watch

        def submit(self, fn, *args, **kwargs):
            with lock:
                counts["now"] += 1
                counts["most"] = max(counts["most"], counts["now"])
            future = super().submit(fn, *args, **kwargs)

            def done(_):
                with lock:
                    counts["now"] -= 1

            future.add_done_callback(done)
            return future

    grid = {"x": np.linspace(-0.05, 0.05, 9), "y": np.linspace(-0.05, 0.05, 8)}
    serial = stiffness_map(gough_b, grid, fixed={"z": 0.8}, chunk_size=4)
    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", CountingPool)
    pooled = stiffness_map(gough_b, grid, fixed={"z": 0.8}, chunk_size=4, jobs=2)
    assert 2 <= counts["most"] <= run.IN_FLIGHT_PER_JOB * 2  # 18 chunks, never all at once
    for key, value in serial.arrays().items():
        if key != "elapsed":
            np.testing.assert_array_equal(pooled.arrays()[key], value, err_msg=key)


def test_the_one_pass_gives_stiffness_many_and_each_legs_passive_columns(gough_b):
    """ParallelRobot.stiffness_and_passive_jacobians: Q and ok as inverse_kinematics_many, K as
    stiffness_many(poses=), and per leg the passive columns chain.jacobians gives at Q."""
    poses = _gough_poses(gough_b, np.random.default_rng(15), 40)
    Q, ok, K, J_q = gough_b.stiffness_and_passive_jacobians(poses, reference=gough_b.neutral())
    Q_ik, ok_ik, _ = gough_b.inverse_kinematics_many(poses, reference=gough_b.neutral(), on_failure="nan")
    np.testing.assert_array_equal(ok, ok_ik)
    assert not ok[:3].any() and ok[3:].all()
    np.testing.assert_array_equal(Q[ok], Q_ik[ok])
    K_many = gough_b.stiffness_many(poses=poses, reference=gough_b.neutral(), on_failure="nan")
    np.testing.assert_allclose(K, K_many, rtol=0, atol=1e-14 * np.nanmax(np.abs(K_many)))
    assert np.isnan(K[~ok]).all()
    assert len(J_q) == len(gough_b.legs)
    for leg, J in zip(gough_b.legs, J_q):
        np.testing.assert_allclose(J[ok], leg.chain.jacobians(Q[ok])[1], rtol=0, atol=1e-12, err_msg=leg.tip)
