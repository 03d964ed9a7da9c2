"""The batched API equals the one-at-a-time API (issue: speed), and the batched SPD routines
equal LAPACK."""

from pathlib import Path

import numpy as np
import pytest
from conftest import random_chain, random_configuration

import stiffpin
from stiffpin.batched import ELEMENTWISE_MIN_BATCH, spd_inverse, spd_solve

MODELS = Path(__file__).resolve().parent.parent / "models"

RTOL = 1e-12


def _rel(A, B):
    return float(np.max(np.abs(A - B)) / np.max(np.abs(B)))


@pytest.mark.parametrize("seed", range(12))
def test_batched_equals_one_at_a_time_on_random_serial_chains(seed, load_urdf):
    rng = np.random.default_rng(100 + seed)
    spec = random_chain(rng)
    robot = load_urdf(spec.urdf)
    Q = np.stack([robot.configuration(random_configuration(rng, spec)) for _ in range(70)])  # above the elementwise threshold
    K = robot.stiffness_many(Q)
    for i in range(0, len(Q), 7):
        np.testing.assert_array_less(_rel(K[i], robot.stiffness(Q[i])), RTOL)
        np.testing.assert_array_less(_rel(K[i], robot.analyze(Q[i]).stiffness), RTOL)
    # Local axes too.
    KL = robot.stiffness_many(Q[:5], axes="local")
    for i in range(5):
        np.testing.assert_array_less(_rel(KL[i], robot.stiffness(Q[i], axes="local")), RTOL)


def test_batched_equals_one_at_a_time_on_gough_poses():
    robot = stiffpin.load(str(MODELS / "gough_b.urdf"))
    rng = np.random.default_rng(5)
    P = np.zeros((300, 6))
    P[:, :3] = rng.uniform([-0.08, -0.08, 0.72], [0.08, 0.08, 0.88], (300, 3))
    P[:, 3:] = rng.uniform(-0.12, 0.12, (300, 3))
    K = robot.stiffness_many(poses=P)
    for i in range(0, 300, 23):
        np.testing.assert_array_less(_rel(K[i], robot.stiffness(pose=P[i])), RTOL)
    # A smooth path, where the lanes' predictor does the work, and 4x4 poses.
    path = np.zeros((200, 6))
    path[:, 0] = np.linspace(-0.08, 0.08, 200)
    path[:, 2] = 0.8
    path[:, 5] = np.linspace(-0.1, 0.1, 200)
    Kp = robot.stiffness_many(poses=path)
    from stiffpin.spatial import pose_matrices

    np.testing.assert_array_less(_rel(robot.stiffness_many(poses=pose_matrices(path)), Kp), RTOL)
    for i in (0, 57, 199):
        np.testing.assert_array_less(_rel(Kp[i], robot.stiffness(pose=path[i])), RTOL)


def test_unreachable_poses_are_nan_in_the_batch_and_an_error_otherwise():
    robot = stiffpin.load(str(MODELS / "gough_b.urdf"))
    P = np.tile([0.0, 0.0, 0.8, 0.0, 0.0, 0.0], (60, 1))
    P[17, 2] = 3.0  # far beyond the actuators' stroke
    K = robot.stiffness_many(poses=P, on_failure="nan")
    assert np.isnan(K[17]).all()
    assert np.isfinite(np.delete(K, 17, axis=0)).all()
    with pytest.raises(stiffpin.KinematicsError, match="pose 17"):
        robot.stiffness_many(poses=P)


@pytest.mark.parametrize("count", [1, ELEMENTWISE_MIN_BATCH - 1, ELEMENTWISE_MIN_BATCH, 500])
def test_batched_spd_routines_equal_lapack(count):
    rng = np.random.default_rng(count)
    X = rng.standard_normal((count, 6, 9))
    A = X @ np.swapaxes(X, 1, 2) + 1e-3 * np.eye(6)
    b = rng.standard_normal((count, 6))
    inv, pivot = spd_inverse(A)
    np.testing.assert_allclose(inv, np.linalg.inv(A), rtol=1e-9, atol=1e-9 * np.abs(np.linalg.inv(A)).max())
    np.testing.assert_allclose(spd_solve(A, b), np.linalg.solve(A, b[..., None])[..., 0], rtol=1e-9, atol=1e-9)
    assert np.all((pivot > 0) & (pivot <= 1.0 + 1e-12))


def test_spd_inverse_flags_matrices_that_are_not_positive_definite():
    A = np.tile(np.eye(6), (60, 1, 1))
    A[3, 2, 2] = -1.0
    A[7] = 0.0
    inv, pivot = spd_inverse(A)
    assert pivot[3] <= 0 and pivot[7] <= 0 and np.isnan(inv[3]).all() and np.isnan(inv[7]).all()
    assert np.allclose(inv[0], np.eye(6)) and pivot[0] == pytest.approx(1.0)


def test_chunked_batches_equal_one_chunk(monkeypatch, load_urdf):
    rng = np.random.default_rng(7)
    spec = random_chain(rng, n_passive=2)
    robot = load_urdf(spec.urdf)
    Q = np.stack([robot.configuration(random_configuration(rng, spec)) for _ in range(100)])
    whole = robot.stiffness_many(Q)
    import stiffpin.model

    monkeypatch.setattr(stiffpin.model, "BATCH_CHUNK", 7)
    # Chunks this small take LAPACK's inverse instead of the elementwise one: round-off only.
    chunked = robot.stiffness_many(Q)
    for i in range(len(Q)):
        assert _rel(chunked[i], whole[i]) < 1e-10
    np.testing.assert_allclose(robot.stiffness_many(Q, axes="local")[3], robot.stiffness(Q[3], axes="local"), rtol=1e-12, atol=1e-12 * np.abs(whole[3]).max())


def test_every_leg_is_solved_on_its_own_joints_in_its_groups_probe_tree():
    """Issue 14: a leg's evaluation model never falls back to the whole robot: its group's probe
    tree holds the group's legs' joints and one probe per tip, nothing else (links named like
    their joints reduce like any other file)."""
    from models.zoo import path

    for robot in (stiffpin.load(str(MODELS / "gough_b.urdf")), stiffpin.load(path("names_shared"))):
        solver = robot.ik
        for group in solver.groups(robot.reference_compliant()):
            tree = solver.probe_tree(group).model
            joints = [name for leg in group["legs"] for name in leg.chain.model.names[1:]]
            probes = [f"stiffpin_probe_{leg.tip}" for leg in group["legs"]]
            assert sorted(tree.names[1:]) == sorted(joints + probes)
            assert tree.nq == sum(leg.chain.model.nq for leg in group["legs"]) + 4 * len(probes)  # a spherical probe: 4


@pytest.mark.parametrize("seed", [1001, 1017, 1018, 1025, 1031])
def test_batched_equals_one_at_a_time_with_many_passive_joints_and_coupled_springs(seed, load_urdf):
    """Chains with four or five passive joints at random axes, where eq. (7) on the raw passive
    columns lost up to 2e-9 (and the two paths disagreed by as much): on an orthonormal basis of
    their span both paths are accurate to round-off, so they agree to 1e-12 relative."""
    from stiffpin import stiffness as sm

    rng = np.random.default_rng(seed)
    spec = random_chain(rng)
    robot = load_urdf(spec.urdf)
    Q = np.stack([robot.configuration(random_configuration(rng, spec)) for _ in range(70)])
    K = robot.stiffness_many(Q)
    chain = robot.chain()
    J_theta, J_q = chain.jacobians(Q)
    assert J_q.shape[-1] >= 4
    # The factored null-space form is accurate to a few ulps here: an independent reference.
    K_ref = sm.nullspace_factored(J_theta, chain.C_theta_factor, J_q, sm.scaling(chain.characteristic_length))
    for i in range(len(Q)):
        np.testing.assert_array_less(_rel(K[i], K_ref[i]), 5e-13)
        np.testing.assert_array_less(_rel(robot.stiffness(Q[i]), K[i]), RTOL)


@pytest.mark.parametrize("n_passive", [5, 9, 30])
def test_redundant_passive_joints_and_more_of_them_than_twist_directions(n_passive, load_urdf):
    """The benchmark's long chain: passive joints about vertical axes at scattered points, only
    three independent. The single path's Gram-Schmidt by blocks and the batched one's column by
    column make the same decisions and the same matrix as the factored null-space form."""
    import importlib.util
    from pathlib import Path

    from stiffpin import stiffness as sm

    spec = importlib.util.spec_from_file_location("bench", Path(__file__).resolve().parent.parent / "scripts" / "bench.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    robot = load_urdf(bench.long_chain_urdf(n_passive))
    Q = np.random.default_rng(n_passive).uniform(-1.0, 1.0, (60, robot.nq))
    K = robot.stiffness_many(Q)
    chain = robot.chain()
    J_theta, J_q = chain.jacobians(Q)
    K_ref = sm.nullspace_factored(J_theta, chain.C_theta_factor, J_q, sm.scaling(chain.characteristic_length))
    for i in range(len(Q)):
        np.testing.assert_array_less(_rel(K[i], K_ref[i]), 1e-12)
        np.testing.assert_array_less(_rel(robot.stiffness(Q[i]), K[i]), RTOL)
        assert np.linalg.matrix_rank(K[i], tol=1e-9 * np.abs(K[i]).max()) == 3  # 6 - 3 free motions


def test_gough_poses_in_the_platforms_own_axes():
    """axes="local": the legs' sum stays in the platform's axes (where the IK's LOCAL Jacobians
    are); it equals the world-aligned matrix turned by the platform's rotation, and the
    one-at-a-time and analysis paths."""
    from stiffpin.spatial import pose_matrices, to_local_axes

    robot = stiffpin.load(str(MODELS / "gough_b.urdf"))
    rng = np.random.default_rng(9)
    P = np.zeros((80, 6))
    P[:, :3] = rng.uniform([-0.05, -0.05, 0.75], [0.05, 0.05, 0.85], (80, 3))
    P[:, 3:] = rng.uniform(-0.15, 0.15, (80, 3))
    K_world = robot.stiffness_many(poses=P)
    K_local = robot.stiffness_many(poses=P, axes="local")
    R = pose_matrices(P)[:, :3, :3]
    np.testing.assert_array_less(_rel(K_local, to_local_axes(K_world, R)), RTOL)
    assert _rel(K_local, K_world) > 1e-3  # the rotations are not trivial
    for i in (0, 41, 79):
        np.testing.assert_array_less(_rel(robot.stiffness(pose=P[i], axes="local"), K_local[i]), RTOL)
        np.testing.assert_array_less(_rel(robot.analyze(pose=P[i], axes="local").stiffness, K_local[i]), RTOL)


def test_one_pose_at_a_time_along_a_path_with_jumps_equals_the_batch():
    """The single-pose path predicts each leg from the last pose; jumps (a far pose), a batched
    call in between (which moves the last solution) and an explicit reference all give the batch's
    matrices."""
    robot = stiffpin.load(str(MODELS / "gough_b.urdf"))
    P = np.zeros((40, 6))
    P[:, 0] = np.linspace(-0.06, 0.06, 40)
    P[:, 2] = 0.8
    P[:, 5] = np.linspace(-0.1, 0.1, 40)
    P[20] = [0.07, -0.07, 0.72, 0.12, -0.1, 0.0]  # far from its neighbours
    K = robot.stiffness_many(poses=P)
    for i, p in enumerate(P):
        if i == 30:
            robot.stiffness_many(poses=P[:3])  # the last solution is now another's
        seed = robot.neutral() if i == 35 else None
        np.testing.assert_array_less(_rel(robot.stiffness(pose=p, reference=seed), K[i]), RTOL)
