"""The compiled kernels of the inverse kinematics (:mod:`stiffpin.ik.kernels`) and of the legs'
stiffness (:mod:`stiffpin.kernels.legs`) against the NumPy reference (the robot's ``backend="numpy"``) on
every parallel zoo entry, the batch invariance with them on, and each kernel against an
independent computation (LAPACK through NumPy, Pinocchio's log3, the null-space formula of
:func:`stiffpin.stiffness.nullspace`, Pinocchio's frame placements and Jacobians for the probes).
"""

from __future__ import annotations

import numba
import numpy as np
import pinocchio as pin
import pytest
from conftest import ROOT, wide_tripteron_grid

import stiffpin
from models.zoo import entries, path
from stiffpin import kernels
from stiffpin import stiffness as sm
from stiffpin.ik import kernels as kik
from stiffpin.ik.backends import difference, integrate
from stiffpin.ik.probe import tips_and_local_jacobians
from stiffpin.ik.status import NOT_CONVERGED
from stiffpin.kernels import dense
from stiffpin.kernels import legs as leg_kernels
from stiffpin.spatial import pose_error_local, pose_matrices
from stiffpin.tolerances import IK_TOLERANCE

# The kernels' helpers are compiled for other kernels only (no Python entry of their own):
# the tests call each through a compiled entry of their own.


@numba.njit
def lu_solve(A, b, x, a, piv):
    return dense.lu_solve(A, b, x, a, piv)


@numba.njit
def determinant(a, piv):
    return dense.determinant(a, piv)


@numba.njit
def damped_solve(A, e, damping, x):
    kik.damped_solve(A, e, damping, x)


@numba.njit
def log3(R, out):
    kik.log3(R, out)


@numba.njit
def tip_error(R, p, p_target, R_target, scale, e, M):
    return kik.tip_error(R, p, p_target, R_target, scale, e, M)


@numba.njit
def integrate_kernel(q, dq, solve_q, continuous):
    kik.integrate(q, dq, solve_q, continuous)


@numba.njit
def local_column(W, col, R, p, J, c):
    kik.local_column(W, col, R, p, J, c)

MODELS = ROOT / "models"

pytestmark = pytest.mark.skipif(not kernels.available(), reason="numba not installed")

REL = 1e-12
PARALLEL = sorted(name for name, entry in entries().items() if entry.KIND == "parallel")


def relative_rows(A, B):
    """Per matrix, the largest entry difference relative to the largest entry, shape (N,)."""
    return np.max(np.abs(A - B), axis=(1, 2)) / np.max(np.abs(B), axis=(1, 2))


def both_paths(robot, poses):
    """The IK and the stiffness of a batch, compiled and reference."""
    T = pose_matrices(np.asarray(poses, float))
    seed = robot.reference_compliant()
    out = []
    before = robot.backend
    try:
        for backend in ("numba", "numpy"):
            robot.backend = backend
            s = robot.ik.solve(T, seed)
            Qc, ok, residual, failure = s.Qc, s.ok, s.residual, (s.failed_leg, s.failed_residual, s.failed_status)
            K = robot.stiffness_many(poses=poses, on_failure="nan")
            out.append((Qc, ok, residual, failure, K))
    finally:
        robot.backend = before
    return out


def assert_same_results(compiled, reference):
    (Qc, ok, residual, failure, K), (Qc0, ok0, residual0, failure0, K0) = compiled, reference
    assert np.array_equal(ok, ok0)
    for got, want in zip(failure[::2], failure0[::2]):  # the failing leg and why (its residual may differ)
        assert np.array_equal(got, want)
    assert np.abs(Qc[ok] - Qc0[ok]).max(initial=0.0) <= REL * max(1.0, np.abs(Qc0[ok]).max(initial=0.0))
    assert np.all(residual[ok] <= IK_TOLERANCE) and np.all(residual0[ok] <= IK_TOLERANCE)
    reached = np.isfinite(K0).all(axis=(1, 2))
    assert np.array_equal(np.isfinite(K).all(axis=(1, 2)), reached)
    if reached.any():
        assert relative_rows(K[reached], K0[reached]).max() < REL


# -- the compiled path against the reference -------------------------------------------------------


@pytest.mark.parametrize("name", PARALLEL)
def test_compiled_batch_matches_the_reference_on_the_zoo(name):
    robot = stiffpin.load(path(name))
    poses = entries()[name].samples(np.random.default_rng(3), 300)["poses"]
    compiled, reference = both_paths(robot, poses)
    assert compiled[1].all()  # the samples are reachable: the comparison is of solutions
    assert_same_results(compiled, reference)


def test_compiled_batch_matches_the_reference_on_gough_b():
    robot = stiffpin.load(path("ups6_spin"))
    poses = entries()["ups6_spin"].samples(np.random.default_rng(4), 200)["poses"]
    assert_same_results(*both_paths(robot, poses))


def test_a_pose_out_of_reach_fails_as_in_the_reference():
    robot = stiffpin.load(path("five_bar"))
    poses = np.array([[0.0, 0.6, 0, 0, 0, 0], [0.0, 0.3, 0, 0, 0, 0], [0.0, 1e3, 0, 0, 0, 0], [0.02, 0.31, 0, 0, 0, 0.1]])
    compiled, reference = both_paths(robot, poses)
    assert_same_results(compiled, reference)
    assert list(compiled[1]) == [False, True, False, True]
    assert compiled[3][2][0] == NOT_CONVERGED


def test_a_requested_working_mode_is_found_as_in_the_reference():
    robot = stiffpin.load(path("five_bar"))
    robot.working_modes = {"leg2_tip": "-"}  # the warm starts land in the other elbow first
    poses = entries()["five_bar"].samples(np.random.default_rng(5), 120)["poses"]
    compiled, reference = both_paths(robot, poses)
    assert compiled[1].all()
    assert_same_results(compiled, reference)
    default = stiffpin.load(path("five_bar"), backend="numpy").stiffness_many(poses=poses)
    assert relative_rows(compiled[4], default).min() > 1e-3  # really the other elbow


@pytest.mark.slow
def test_poses_outside_the_modes_reach_fail_for_the_same_reason_as_in_the_reference(tmp_path):
    """Issue 14's wide tripteron grid: about half its poses are outside the default mode's reach."""
    robot, poses = wide_tripteron_grid(tmp_path, 6)
    compiled, reference = both_paths(robot, poses)
    assert_same_results(compiled, reference)
    assert not compiled[1].all() and compiled[1].sum() > len(poses) // 3


@pytest.mark.parametrize("name", ["five_bar", "rrr3", "tripteron"])
def test_compiled_batch_in_any_order_gives_the_single_calls_matrices(name):
    rng = np.random.default_rng(6)
    robot = stiffpin.load(path(name))
    poses = entries()[name].samples(rng, 300)["poses"]
    single = np.array([robot.stiffness(pose=p) for p in poses[:40]])
    for order in (rng.permutation(len(poses)), np.arange(len(poses))[::-1]):
        K = stiffpin.load(path(name)).stiffness_many(poses=poses[order])
        where = np.argsort(order)[:40]  # the first 40 poses in the reordered batch
        assert relative_rows(K[where], single).max() < REL


# -- each kernel against an independent computation ------------------------------------------------


def well_conditioned(rng, n=6):
    return rng.standard_normal((n, n)) + n * np.eye(n)


def test_lu_solve_and_determinant_match_lapack():
    rng = np.random.default_rng(0)
    a, piv, x = np.empty((6, 6)), np.empty(6, np.int64), np.empty(6)
    for _ in range(50):
        A = rng.standard_normal((6, 6))
        b = rng.standard_normal(6)
        assert lu_solve(A, b, x, a, piv)
        np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=1e-9 * np.linalg.cond(A), atol=0)
        assert determinant(A.copy(), piv) == pytest.approx(np.linalg.det(A), rel=1e-12 * np.linalg.cond(A))
    singular = np.ones((6, 6))
    assert not lu_solve(singular, np.ones(6), x, a, piv)
    assert determinant(np.zeros((6, 6)), piv) == 0.0


def test_damped_and_gauss_newton_steps_match_their_normal_equations():
    rng = np.random.default_rng(1)
    a, piv = np.empty((6, 6)), np.empty(6, np.int64)
    A = rng.standard_normal((6, 5))
    e = rng.standard_normal(6)
    x = np.empty(5)
    damped_solve(A, e, 1e-3, x)
    np.testing.assert_allclose(x, np.linalg.solve(A.T @ A + 1e-6 * np.eye(5), A.T @ e), rtol=1e-12)
    assert not kik.gauss_newton_step(A, e, 1e-3, x, a[:5, :5], piv[:5])  # not square: damped
    S = well_conditioned(rng)
    y = np.empty(6)
    assert kik.gauss_newton_step(S, e, 1e-3, y, a, piv)
    np.testing.assert_allclose(y, np.linalg.solve(S, e), rtol=1e-12)
    S[:, 5] = S[:, 4]  # singular: the damped solve
    assert not kik.gauss_newton_step(S, e, 1e-2, y, a, piv)
    np.testing.assert_allclose(y, np.linalg.solve(S.T @ S + 1e-4 * np.eye(6), S.T @ e), rtol=1e-10)


@pytest.mark.parametrize("angle", [0.0, 1e-9, 1e-3, 1.0, 3.0, np.pi - 1e-3, np.pi - 1e-5, np.pi])
def test_log3_matches_pinocchio(angle):
    rng = np.random.default_rng(2)
    out = np.empty(3)
    for _ in range(10):
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        R = pin.exp3(angle * axis)
        log3(R, out)
        want = pin.log3(R)
        if angle == np.pi:  # ±axis π are the same rotation
            assert min(np.abs(out - want).max(), np.abs(out + want).max()) < 1e-7
        else:
            np.testing.assert_allclose(out, want, atol=1e-7 if angle > 3 else 1e-14)


def test_tip_error_matches_the_numpy_local_pose_error():
    rng = np.random.default_rng(3)
    scale = np.array([0.7, 0.7, 0.7, 1.0, 1.0, 1.0])
    e, M = np.empty(6), np.empty((3, 3))
    for _ in range(20):
        current = pin.SE3(pin.exp3(rng.standard_normal(3)), rng.standard_normal(3)).homogeneous
        T = pin.SE3(pin.exp3(rng.standard_normal(3)), rng.standard_normal(3)).homogeneous
        norm = tip_error(current[:3, :3].copy(), current[:3, 3].copy(), T[:3, 3], T[:3, :3], scale, e, M)
        want = pose_error_local(T[None], current[None])[0] / scale
        np.testing.assert_allclose(e, want, rtol=1e-12, atol=1e-14)
        assert norm == pytest.approx(np.linalg.norm(want), rel=1e-14)


def test_integrate_turns_a_continuous_joints_cosine_and_sine():
    q = np.array([0.3, np.cos(1.2), np.sin(1.2), -0.4])
    start = q.copy()
    integrate_kernel(q, np.array([0.5, 0.7, 0.1]), np.array([0, 1, 3]), np.array([False, True, False]))
    np.testing.assert_allclose(q, [0.8, np.cos(1.9), np.sin(1.9), -0.3], rtol=0, atol=1e-15)
    rows = np.stack([start, start])  # the NumPy backend's, and its inverse
    integrate(rows, np.array([[0.5, 0.7, 0.1], [0.5, 0.7, 0.1]]), np.array([0, 1, 3]), np.array([False, True, False]))
    np.testing.assert_allclose(rows, [q, q], rtol=0, atol=1e-15)
    np.testing.assert_allclose(difference(rows, start[None], np.array([0, 1, 3]), np.array([False, True, False])), [[0.5, 0.7, 0.1]] * 2, atol=1e-15)


def random_leg(rng, passive):
    """A random leg Jacobian (6, 12): springs on columns 0..6, the IK joints 6 of the 12, with
    ``passive`` of them passive; a random positive definite C_theta (7, 7)."""
    J = rng.standard_normal((6, 12))
    ik_v = np.array([0, 1, 7, 8, 10, 11])
    theta = np.arange(1, 8)
    B = rng.standard_normal((7, 7))
    C = B @ B.T + 7 * np.eye(7)
    positions = np.arange(passive)
    return J, theta, C, ik_v, positions


@pytest.mark.parametrize("passive", [5, 3, 1])
def test_nullspace_complement_matches_the_nullspace_formula(passive):
    rng = np.random.default_rng(4)
    legs = [random_leg(rng, passive) for _ in range(20)]
    J = np.stack([leg[0] for leg in legs])
    _, theta, C, ik_v, positions = legs[0]
    J[:, :, ik_v] = np.stack([leg[0][:, ik_v] for leg in legs])
    K, ok = np.empty((20, 6, 6)), np.empty(20, bool)
    others = np.array([i for i in range(6) if i not in positions], np.int64)
    want = sm.nullspace(J[:, :, theta], C, J[:, :, ik_v[positions]])
    # the general kernel for any leg, the one-column kernel for a leg with one non-passive position
    kernels = [leg_kernels.nullspace_complement_general] + ([leg_kernels.nullspace_complement] if others.size == 1 else [])
    for kernel in kernels:
        kernel(J, theta, C, ik_v, others, K, ok)
        assert ok.all()
        assert relative_rows(K, want).max() < 1e-10
        assert np.array_equal(K, np.swapaxes(K, 1, 2))


def test_nullspace_complement_hands_back_a_singular_leg():
    rng = np.random.default_rng(5)
    J, theta, C, ik_v, positions = random_leg(rng, 5)
    J = np.stack([J, J])
    J[1][:, ik_v[1]] = J[1][:, ik_v[0]]  # two equal columns: A singular
    K, ok = np.empty((2, 6, 6)), np.empty(2, bool)
    leg_kernels.nullspace_complement(J, theta, C, ik_v, np.array([5]), K, ok)
    assert list(ok) == [True, False]


def test_nullspace_complement_of_one_column_gives_the_general_kernels_numbers_and_refusals():
    """N one column (a Gough leg) takes its own path (an elimination on the augmented system, a
    diagonal C_theta summed over its diagonal): the general kernel's (LU + Cholesky) numbers to
    the last bit and the same refusals, on random legs with a full and a diagonal C_theta, and
    on legs it must refuse: A exactly singular, A nearly singular (its non-passive column
    scaled by 1e-310: N overflows), A with a NaN, a spring column not finite (the diagonal sum is
    not finite and is summed in full), C_theta zero (N^T C0 N = 0); a nearly singular A that is
    still solvable (cond 1e10) is not refused."""
    rng = np.random.default_rng(8)
    legs = [random_leg(rng, 5) for _ in range(40)]
    J = np.stack([leg[0] for leg in legs])
    _, theta, C_full, ik_v, _ = legs[0]
    J[0][:, ik_v[1]] = J[0][:, ik_v[0]]
    J[1][:, ik_v[5]] *= 1e-310  # the column that N is scaled against: N = A^-T e_5 overflows
    J[2][3, ik_v[4]] = np.nan
    J[3][0, 3] = np.inf  # a spring column outside A
    J[4][:, ik_v[1]] = J[4][:, ik_v[0]] + 1e-9 * rng.standard_normal(6)  # nearly singular, still solvable
    others = np.array([5], np.int64)
    C_diagonal = np.diag(rng.uniform(1e-8, 1e-4, 7))
    for C in (C_full, C_diagonal, np.zeros((7, 7))):
        K, K_general = np.full((40, 6, 6), -1.0), np.full((40, 6, 6), -1.0)
        ok, ok_general = np.empty(40, bool), np.empty(40, bool)
        leg_kernels.nullspace_complement(J, theta, C, ik_v, others, K, ok)
        leg_kernels.nullspace_complement_general(J, theta, C, ik_v, others, K_general, ok_general)
        assert np.array_equal(ok, ok_general)
        assert np.array_equal(K, K_general)  # bit for bit, the refused rows untouched
        if not C.any():
            assert not ok.any()
            continue
        assert list(np.flatnonzero(~ok)) == [0, 1, 2, 3]
        want, _ = sm.nullspace_complement(J[ok][:, :, theta], C, J[ok][:, :, ik_v], [0, 1, 2, 3, 4])
        assert np.all(relative_rows(K[ok], want) < 1e-14 * np.linalg.cond(J[ok][:, :, ik_v]))  # LAPACK's rounding: within cond(A) ulps


def test_aggregate_is_the_symmetric_sum_of_the_legs():
    rng = np.random.default_rng(6)
    K_legs = rng.standard_normal((4, 7, 6, 6))
    total = np.empty((7, 6, 6))
    leg_kernels.aggregate(K_legs, total)
    want = K_legs.sum(axis=0)
    np.testing.assert_allclose(total, 0.5 * (want + np.swapaxes(want, 1, 2)), rtol=1e-14, atol=1e-14)


KERNELS = ((kik, "newton_iteration"), (kik, "predict"), (kik, "corrections"), (kik, "check"),
           (leg_kernels, "nullspace_complement"), (leg_kernels, "aggregate"))


def test_warm_up_compiles_what_the_batched_path_calls():
    """After warm_up, a batch with fall-backs (a pose out of reach) compiles nothing more."""
    kernels.warm_up()
    before = {name: set(getattr(module, name).signatures) for module, name in KERNELS}
    assert all(before.values())
    robot = stiffpin.load(path("ups6_spin"))
    poses = entries()["ups6_spin"].samples(np.random.default_rng(7), 40)["poses"]
    poses[3, 2] += 10.0  # out of reach: solved again from the reference and the fixed starts
    K = robot.stiffness_many(poses=poses, on_failure="nan")
    assert np.isnan(K[3]).all() and np.isfinite(np.delete(K, 3, axis=0)).all()
    assert {name: set(getattr(module, name).signatures) for module, name in KERNELS} == before


def test_legs_alike_in_kinematics_but_not_in_springs_share_the_ik_and_keep_their_own_stiffness():
    """The IK groups legs by structure only; the stiffness of each leg is its own springs'. Case
    B with three actuators twice as stiff: the poses' stiffness equals the closed
    configurations' (legs summed by eq. (5) one by one), with kernels on and off."""

    text = (MODELS / "gough_b.urdf").read_text()
    for leg in (1, 3, 5):
        text = text.replace(f'<joint name="leg{leg}_act" stiffness="2000000.0"/>', f'<joint name="leg{leg}_act" stiffness="4000000.0"/>')
    robot = stiffpin.load(text)
    assert len(robot.ik.groups(robot.reference_compliant())) == 1  # one kinematic group of six legs
    rng = np.random.default_rng(12)
    poses = np.zeros((300, 6))
    poses[:, :3] = [0, 0, 0.8] + rng.uniform(-0.05, 0.05, (300, 3))
    poses[:, 3:] = rng.uniform(-0.05, 0.05, (300, 3))
    K = robot.stiffness_many(poses=poses)
    Q = robot.inverse_kinematics_many(poses)[0]
    closed = robot.stiffness_many(Q)
    scale = np.abs(closed).max(axis=(1, 2))
    assert (np.abs(K - closed).max(axis=(1, 2)) / scale).max() < 1e-12
    robot.backend = "numpy"
    reference = robot.stiffness_many(poses=poses)
    robot.backend = "numba"
    assert (np.abs(K - reference).max(axis=(1, 2)) / scale).max() < 1e-12
    uniform = stiffpin.load(str(MODELS / "gough_b.urdf")).stiffness_many(poses=poses)
    assert (np.abs(K - uniform).max(axis=(1, 2)) / scale).min() > 1e-3  # the springs do count


@pytest.mark.parametrize("name", ["gough_b", "ups6_spin", "delta"])
def test_a_probe_tree_gives_each_legs_tip_and_local_jacobian(name):
    """One joint-Jacobian call of a probe tree, turned by the kernels (and by the NumPy
    backend's :func:`tips_and_local_jacobians`) into each leg's tip placement and LOCAL
    Jacobian, equals that leg's own chain model evaluated by Pinocchio's frame placement and
    LOCAL frame Jacobian, at random configurations of every leg at once."""
    robot = stiffpin.load(ROOT / "models" / "gough_b.urdf" if name == "gough_b" else path(name))
    ik = robot.ik
    pin.seed(11)  # randomConfiguration's draws
    R, p = np.empty((3, 3)), np.empty(3)
    worst_tip = worst_jacobian = 0.0
    for group in ik.groups(robot.reference_compliant()):
        tree = ik.probe_tree(group)
        data = tree.model.createData()
        for _ in range(10):
            q = np.stack([pin.randomConfiguration(leg.chain.model, -np.ones(leg.chain.model.nq), np.ones(leg.chain.model.nq)) for leg in group["legs"]])
            W = pin.computeJointJacobians(tree.model, data, tree.configurations(q, 1)[0])
            for g, leg in enumerate(group["legs"]):
                chain = leg.chain
                chain_data = chain.model.createData()
                want = pin.computeFrameJacobian(chain.model, chain_data, q[g], chain.frame_id, pin.LOCAL)
                pin.framesForwardKinematics(chain.model, chain_data, q[g])
                placement = chain_data.oMf[chain.frame_id]
                kik.tip_from_probes(W, tree.probe_v[g], R, p)
                worst_tip = max(worst_tip, np.abs(R - placement.rotation).max(), np.abs(p - placement.translation).max())
                J = np.empty_like(want)
                for c, col in enumerate(tree.v_map[g]):
                    local_column(W, col, R, p, J, c)
                worst_jacobian = max(worst_jacobian, np.abs(J - want).max() / np.abs(want).max())
                R_numpy, p_numpy, J_numpy = tips_and_local_jacobians(W[None], tree.probe_v[g], tree.v_map[g])
                worst_tip = max(worst_tip, np.abs(R_numpy[0] - placement.rotation).max(), np.abs(p_numpy[0] - placement.translation).max())
                worst_jacobian = max(worst_jacobian, np.abs(J_numpy[0] - want).max() / np.abs(want).max())
    assert worst_tip < 1e-14 and worst_jacobian < 1e-13
