"""The batched metrics kernel (stiffpin.metrics): StiffnessResult is the kernel at N = 1, the maps
reduce the same kernel, a batch equals its items one at a time, and the numbers agree with
computations written out independently here. The checks the analysis and the maps share (the
wrench, the joint limits) are one."""

from pathlib import Path

import numpy as np
import pytest
from conftest import random_chain, random_configuration

import stiffpin
from stiffpin import metrics
from stiffpin.analysis import chain_wrench_basis
from stiffpin.exceptions import ConfigurationError, SingularityError
from stiffpin.maps import compute_chunk, stiffness_map
from stiffpin.maps.chunk import point_metrics, resisted_wrenches
from stiffpin.stiffness import scaling

MODELS = Path(__file__).resolve().parent.parent / "models"

WRENCH = np.array([30.0, -20.0, -100.0, 2.0, -1.0, 0.5])
VERTICAL = np.array([0.0, 0.0, -100.0, 0.0, 0.0, 0.0])  # resisted at case A's home pose
TOL = 1e-12


def _configurations(robot, rng, n):
    """n configurations within the limits: for a parallel robot by the inverse kinematics of
    poses near home (in the plane for a planar one)."""
    if robot.is_parallel:
        from stiffpin.maps import home_pose

        moves = [1, 1, 0, 0, 0, 1] if "3rpr" in robot.path else [1, 1, 1, 1, 1, 1]
        poses = home_pose(robot) + np.concatenate([np.zeros((1, 6)), rng.uniform(-0.03, 0.03, (n - 1, 6)) * moves])
        Q, ok, _ = robot.inverse_kinematics_many(poses, reference=robot.neutral(), on_failure="nan")
        assert ok.all()
        return Q
    assert robot.nq == len(robot.joint_names)  # one coordinate per joint
    low = np.maximum(robot.model.lowerPositionLimit, -1.5)
    high = np.minimum(robot.model.upperPositionLimit, 1.5)
    return rng.uniform(low, np.maximum(high, low), (n, robot.nq))


@pytest.fixture(scope="module")
def cases(tmp_path_factory):
    """(robot, configurations) on the shipped models and on random chains with passive joints
    (singular, rank < 6); case A's home pose has rank 3."""
    rng = np.random.default_rng(11)
    out = []
    for name in ("planar_arm.urdf", "planar_3rpr.urdf", "gough_a.urdf", "gough_b.urdf", "ur5.stiffpin.xml", "panda.stiffpin.xml"):
        robot = stiffpin.load(MODELS / name)
        out.append((robot, _configurations(robot, rng, 6)))
    for seed, n_passive in ((1, 2), (2, 3), (3, 4)):
        chain = random_chain(np.random.default_rng(seed), n_passive=n_passive, n_link_springs=2)
        robot = stiffpin.load(chain.write(tmp_path_factory.mktemp("chain"), f"chain{seed}.urdf"))
        out.append((robot, np.array([robot.configuration(random_configuration(rng, chain)) for _ in range(6)])))
    ranks = {int(robot.analyze(q).rank) for robot, Q in out for q in Q}
    assert {3, 6} <= ranks and len(ranks) >= 3  # singular and non-singular points are both tested
    return out


def _input_basis(robot, q):
    """The wrench basis ``analyze`` passes to StiffnessResult.build (world axes)."""
    chains = [leg.chain for leg in robot.legs] if robot.is_parallel else [robot.chain()]
    bases = []
    for chain in chains:
        J_theta, J_q = chain.jacobians(q[None])
        bases.append(chain_wrench_basis(J_theta[0], chain.C_theta, J_q[0], robot.characteristic_length))
    return np.hstack(bases)


def _assert_close(actual, expected, scale=None, tol=TOL, what=""):
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    assert actual.shape == expected.shape, what
    if scale is None:
        scale = max(np.abs(expected[np.isfinite(expected)]).max(initial=0.0), 1e-300)
    np.testing.assert_array_equal(np.isfinite(actual), np.isfinite(expected), err_msg=what)
    fin = np.isfinite(expected)
    np.testing.assert_allclose(actual[fin], expected[fin], rtol=0, atol=tol * scale, err_msg=what)


def _deflection_or_none(result, wrench):
    try:
        return result.deflection(wrench)
    except SingularityError:
        return None


def test_a_result_is_the_kernel_at_one_point(cases):
    for robot, Q in cases:
        D = scaling(robot.characteristic_length)
        for q in Q:
            result = robot.analyze(q)
            K = np.asarray(result.stiffness)[None]
            U, rank = metrics.wrench_spaces(_input_basis(robot, q)[None], D)
            assert rank[0] == result.rank
            wrenches, free = metrics.bases(U, rank, D)
            r = result.rank
            _assert_close(wrenches[0, :, :r], result.wrench_basis, what="wrench basis")
            _assert_close(free[0, :, : 6 - r], result.free_motions, what="free motions")
            assert np.all(free[0, :, 6 - r :] == 0) and np.all(wrenches[0, :, r:] == 0)
            # The result reads the condition from its compliance factor, the kernel's condition()
            # from K: equal to K's round-off times the condition.
            _assert_close(metrics.factor_condition(np.asarray(result.compliance_factor)[None], U, rank, D)[0], result.condition, what="condition")
            _assert_close(metrics.condition(K, U, rank, D)[0], result.condition, tol=1e-9, what="condition")
            for block, method in (("translational", result.translational_stiffness), ("rotational", result.rotational_stiffness)):
                # The kernel from K alone (its factor of K^-1) and the result (the chain's exact
                # factor J_theta L) agree; directions up to sign.
                values, vectors = metrics.schur_principal(K, block, D, U, rank)
                ref_values, ref_vectors = method()
                _assert_close(values[0], ref_values, tol=1e-10, what=block)
                # Directions compared through the block's matrix S = V diag(values) V^T and the
                # projector on its zero directions (a basis within repeated values is arbitrary).
                _assert_close(vectors[0] @ np.diag(values[0]) @ vectors[0].T, ref_vectors @ np.diag(ref_values) @ ref_vectors.T, tol=1e-10, what=block)
                zero, ref_zero = vectors[0][:, values[0] == 0], ref_vectors[:, ref_values == 0]
                _assert_close(zero @ zero.T, ref_zero @ ref_zero.T, scale=1.0, tol=1e-9, what=block)
            factor = np.asarray(result.compliance_factor)[None]
            values, twists = metrics.principal_stiffnesses(K, D, U, rank, factor)
            ref_values, ref_twists = result.principal_stiffnesses()
            _assert_close(values[0], ref_values)
            # Twists through D K D and the projector on the free twists (the result's wrench
            # basis and this one differ by a rotation within the free twists).
            Ts, Ts_ref = twists[0] / D[:, None], ref_twists / D[:, None]
            _assert_close(Ts @ np.diag(values[0]) @ Ts.T, Ts_ref @ np.diag(ref_values) @ Ts_ref.T, tol=1e-12)
            zero, ref_zero = Ts[:, values[0] == 0], Ts_ref[:, ref_values == 0]
            _assert_close(zero @ zero.T, ref_zero @ ref_zero.T, scale=1.0, tol=1e-12)
            # From K alone (eigh of D K D): the same to K's accuracy, twists up to sign, compared
            # through D K D itself (repeated values leave a basis free).
            values_K, twists_K = metrics.principal_stiffnesses(K, D)
            _assert_close(values_K[0], ref_values, tol=1e-9)
            Ts, Ts_ref = twists_K[0] / D[:, None], ref_twists / D[:, None]
            _assert_close(Ts @ np.diag(values_K[0]) @ Ts.T, Ts_ref @ np.diag(ref_values) @ Ts_ref.T, tol=1e-9)
            for wrench in (WRENCH, VERTICAL):
                t, unbounded = metrics.deflection(K, rank, free, wrench, D, np.asarray(result.compliance_factor)[None])
                ref = _deflection_or_none(result, wrench)
                assert unbounded[0] == (ref is None)
                if ref is not None:
                    _assert_close(t[0], ref, scale=np.abs(ref * [1, 1, 1, *[robot.characteristic_length] * 3]).max())
                    # From K alone (its own factor of K^-1) it agrees to K's accuracy.
                    t_K, _ = metrics.deflection(K, rank, free, wrench, D)
                    _assert_close(t_K[0], ref, scale=np.abs(ref * [1, 1, 1, *[robot.characteristic_length] * 3]).max(), tol=1e-9)
                else:
                    assert np.all(np.isinf(t[0]))


def test_a_maps_point_reduces_the_same_kernel_as_the_result(cases):
    """The maps' per-point metrics from the maps' own wrench bases (padded, every leg's) equal
    the result's, on the result's matrix."""
    for robot, Q in cases:
        D = scaling(robot.characteristic_length)
        results = [robot.analyze(q) for q in Q]
        K = np.stack([np.asarray(r.stiffness) for r in results])
        U, rank = metrics.wrench_spaces(resisted_wrenches(robot, Q, D), D)
        values = point_metrics(K, U, rank, D, WRENCH, np.stack([np.asarray(r.compliance_factor) for r in results]))
        assert sorted(values) == sorted(stiffpin.maps.METRICS)
        for i, result in enumerate(results):
            tv, _ = result.translational_stiffness()
            rv, _ = result.rotational_stiffness()
            assert values["rank"][i] == result.rank
            _assert_close([values["min_translational"][i], values["max_translational"][i]], tv[[0, -1]], scale=np.abs(tv).max())
            _assert_close([values["min_rotational"][i], values["max_rotational"][i]], rv[[0, -1]], scale=np.abs(rv).max())
            # The bases differ by a rotation within the resisted wrenches: round-off grows with
            # the condition number.
            _assert_close(values["condition"][i], result.condition, tol=TOL * result.condition)
            t = _deflection_or_none(result, WRENCH)
            if t is None:
                assert np.isinf(values["deflection"][i]) and np.isinf(values["rotation"][i])
            else:
                size = np.linalg.norm(t[:3]) + robot.characteristic_length * np.linalg.norm(t[3:])
                _assert_close(values["deflection"][i], np.linalg.norm(t[:3]), scale=size, tol=1e-9)
                _assert_close(values["rotation"][i], np.linalg.norm(t[3:]), scale=size / robot.characteristic_length, tol=1e-9)


def test_a_joint_chunk_equals_the_analysis_point_by_point(cases):
    """compute_chunk (what a map runs) against robot.analyze at the same configurations."""
    for robot, Q in cases:
        out = compute_chunk(robot, "joints", Q, WRENCH)
        for i, q in enumerate(Q):
            result = robot.analyze(q)
            scale = np.abs(result.stiffness).max()
            _assert_close(out["stiffness"][i], result.stiffness, scale=scale, tol=1e-11)
            assert out["rank"][i] == result.rank and out["status"][i] == (0 if result.rank == 6 else 1)
            tv, _ = result.translational_stiffness()
            _assert_close(out["min_translational"][i], tv[0], scale=scale, tol=1e-10)


def _every_kernel_output(K, W, D, vertical):
    """Every kernel function on stiffnesses K (n, 6, 6) and wrench bases W (n, 6, k)."""
    U, rank = metrics.wrench_spaces(W, D)
    wrenches, free = metrics.bases(U, rank, D)
    return {
        "U": U, "rank": rank, "wrenches": wrenches, "free": free,
        "condition": metrics.condition(K, U, rank, D),
        "principal": metrics.principal_stiffnesses(K, D)[0],
        "translational": metrics.schur_principal(K, "translational")[0],
        "rotational": metrics.schur_principal(K, "rotational")[0],
        "deflection": metrics.deflection(K, rank, free, WRENCH, D)[0],
        "vertical": metrics.deflection(K, rank, free, vertical, D)[0],
    }


def test_a_batch_equals_its_items_one_at_a_time(cases):
    """Every kernel function on a batch of mixed ranks equals the same function item by item
    (with one wrench for all, or one per item)."""
    for robot, Q in cases:
        D = scaling(robot.characteristic_length)
        K = robot.stiffness_many(Q)
        W = resisted_wrenches(robot, Q, D)
        batch = _every_kernel_output(K, W, D, np.broadcast_to(VERTICAL, (len(Q), 6)))
        for i in range(len(Q)):
            for name, values in _every_kernel_output(K[i : i + 1], W[i : i + 1], D, VERTICAL).items():
                _assert_close(batch[name][i], values[0], what=name)


def test_the_kernel_agrees_with_computations_written_out(cases):
    """Schur complements from an explicit inverse, the compliance's blocks, deflection as
    compliance times wrench (or K t = w with no free part), rank as numpy's matrix_rank,
    condition from the eigenvalues of D K D, free twists that K does not resist."""
    for robot, Q in cases:
        D = scaling(robot.characteristic_length)
        K = robot.stiffness_many(Q)
        U, rank = metrics.wrench_spaces(resisted_wrenches(robot, Q, D), D)
        wrenches, free = metrics.bases(U, rank, D)
        cond = metrics.condition(K, U, rank, D)
        tv = metrics.schur_principal(K, "translational")[0]
        rv = metrics.schur_principal(K, "rotational")[0]
        for i in range(len(Q)):
            Ki, r = K[i], int(rank[i])
            Ks = D[:, None] * Ki * D[None, :]
            scale = np.abs(Ks).max()
            W = resisted_wrenches(robot, Q[i : i + 1], D)[0] * D[:, None]
            assert r == np.linalg.matrix_rank(W, tol=metrics.RANK_RTOL * np.linalg.norm(W, 2))
            f = free[i, :, : 6 - r]
            assert np.abs(Ks @ (f / D[:, None])).max(initial=0.0) <= 1e-9 * scale  # free twists meet no resistance
            assert np.abs(wrenches[i, :, :r].T @ f).max(initial=0.0) <= 1e-12 * robot.characteristic_length  # and do no work
            ev = np.linalg.eigvalsh(Ks)
            np.testing.assert_allclose(cond[i], ev[-1] / ev[6 - r], rtol=1e-6)
            if r == 6:
                C = np.linalg.inv(Ki)
                for block, values in ((slice(0, 3), tv[i]), (slice(3, 6), rv[i])):
                    a, b = block, (slice(3, 6) if block == slice(0, 3) else slice(0, 3))
                    S = Ki[a, a] - Ki[a, b] @ np.linalg.inv(Ki[b, b]) @ Ki[b, a]
                    np.testing.assert_allclose(values, np.linalg.eigvalsh(0.5 * (S + S.T)), rtol=1e-9, atol=1e-12 * np.abs(Ki[a, a]).max())
                    np.testing.assert_allclose(values, np.linalg.eigvalsh(np.linalg.inv(C[a, a])), rtol=1e-7)
                t, unbounded = metrics.deflection(K[i : i + 1], rank[i : i + 1], free[i : i + 1], WRENCH, D)
                assert not unbounded[0]
                size = np.abs(D * (C @ WRENCH)).max()
                np.testing.assert_allclose(D * t[0], D * (C @ WRENCH), rtol=0, atol=1e-9 * size)
            else:
                # A resisted wrench: the one in the span of the wrench basis nearest VERTICAL.
                Wi = wrenches[i, :, :r]
                w = Wi @ np.linalg.lstsq(Wi, VERTICAL, rcond=None)[0]
                t, unbounded = metrics.deflection(K[i : i + 1], rank[i : i + 1], free[i : i + 1], w, D)
                assert not unbounded[0]
                np.testing.assert_allclose(D * (Ki @ t[0]), D * w, rtol=0, atol=1e-8 * np.abs(D * w).max())
                assert np.abs((t[0] / D) @ (f / D[:, None])).max() <= 1e-9 * np.abs(t[0] / D).max()  # no free part
                push = f[:, 0] / D**2  # D push is along the scaled free twist f / D
                _, unbounded = metrics.deflection(K[i : i + 1], rank[i : i + 1], free[i : i + 1], push / np.abs(push).max() * 100, D)
                assert unbounded[0]
                _, unbounded = metrics.deflection(K[i : i + 1], rank[i : i + 1], free[i : i + 1], w + 1e-6 * np.abs(w).max() * push / np.abs(push).max(), D)
                assert unbounded[0]  # even a small part along a free motion


def test_maps_refuse_the_wrenches_the_analysis_refuses():
    """The wrench check is one: too large a component is refused by a map as by the analysis
    (before, a map let it overflow)."""
    arm = stiffpin.load(str(MODELS / "planar_arm.urdf"))
    huge = [2e100, 0, 0, 0, 0, 0]
    with pytest.raises(ConfigurationError, match="exceeds") as analysed:
        arm.analyze(wrench=huge)
    with pytest.raises(ConfigurationError, match="exceeds") as mapped:
        stiffness_map(arm, {"shoulder": [0.0, 0.5]}, wrench=huge)
    assert str(mapped.value) == str(analysed.value)
    with pytest.raises(ConfigurationError, match="exceeds"):
        compute_chunk(arm, "joints", arm.neutral()[None], huge)
    for bad in ([1, 2, 3], [0, 0, np.inf, 0, 0, 0], ["a"] * 6):
        with pytest.raises(ConfigurationError):
            stiffness_map(arm, {"shoulder": [0.0]}, wrench=bad)
    m = stiffness_map(arm, {"shoulder": [0.0]}, wrench=[1e99, 0, 0, 0, 0, 0])
    assert np.all(np.isfinite(m.metrics["deflection"]))


def test_one_joint_limit_tolerance_for_maps_and_the_inverse_kinematics():
    """A joint value within JOINT_LIMIT_TOLERANCE past its limit is in; beyond, unreachable."""
    arm = stiffpin.load(str(MODELS / "planar_arm.urdf"))
    upper = arm.model.upperPositionLimit[0]
    tol = metrics.JOINT_LIMIT_TOLERANCE
    m = stiffness_map(arm, {"shoulder": [upper, upper + 0.5 * tol, upper + 2 * tol]})
    np.testing.assert_array_equal(m.unreachable, [False, False, True])
    Q = np.array([[0.0, 0.0], [upper + 0.5 * tol, 0.0], [0.0, -upper - 2 * tol], [np.inf, 0.0]])
    lower, upper_all = arm.model.lowerPositionLimit, arm.model.upperPositionLimit
    np.testing.assert_array_equal(metrics.within_limits(Q[:3], lower, upper_all), [True, True, False])
    # Unlimited values (infinite, or upper <= lower) are not checked.
    np.testing.assert_array_equal(metrics.within_limits(Q, np.array([-np.inf, -1.0]), np.array([np.inf, -1.0])), [True] * 4)


def test_the_spanning_screen_is_sound_and_rigid_twists_do_not_depend_on_the_batch():
    """``surely_spanning`` (a determinant bound) never calls a column set spanning whose singular
    value ratio is at most RIGID_RTOL (numpy's SVD decides here, independently); and
    ``rigid_twists`` on a batch (screened) gives every item's rank and twists as alone (SVD)."""
    rng = np.random.default_rng(11)
    A = rng.standard_normal((600, 6, 7))
    # a third of the items nearly lose a direction, at ratios around the tolerance
    squash = np.exp(rng.uniform(np.log(1e-9), np.log(1e-3), 200))
    basis = np.linalg.qr(rng.standard_normal((200, 6, 6)))[0]
    A[:200] = basis @ (np.concatenate([np.ones((200, 5)), squash[:, None]], axis=1)[:, :, None] * (np.swapaxes(basis, 1, 2) @ A[:200]))
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    S = np.linalg.svd(A, compute_uv=False)
    ratio = S[:, 5] / S[:, 0]
    screened = metrics.surely_spanning(A)
    assert not np.any(screened & (ratio <= metrics.RIGID_RTOL))
    assert screened[200:].mean() > 0.9  # the screen decides most well-conditioned items itself
    scale = np.ones(6)
    rank, rigid = metrics.rigid_twists(A, scale)
    assert (rank < 6).sum() == (ratio <= metrics.RIGID_RTOL).sum() > 0
    for i in range(0, 600, 7):
        r1, t1 = metrics.rigid_twists(A[i : i + 1], scale)
        assert rank[i] == r1[0]
        np.testing.assert_allclose(np.abs(rigid[i]), np.abs(t1[0]), atol=1e-12)


def test_within_limits_is_some_turn_of_each_angle_inside_its_limits():
    """metrics.within_limits (which skips the wrapping when every value is inside already) against
    the rule written out: a row is within where each limited value, or for a revolute angle some
    value + 2 pi k (|k| <= 4), lies within its limits +- JOINT_LIMIT_TOLERANCE; NaN and inf never."""
    rng = np.random.default_rng(7)
    lower = np.array([-np.pi, -1.0, -np.inf, 0.0, -2 * np.pi, -0.5, 1.0])
    upper = np.array([np.pi, 1.0, np.inf, 0.0, 2 * np.pi, 0.5, 1.5])
    periodic = np.array([True, True, False, True, True, False, True])
    tol = metrics.JOINT_LIMIT_TOLERANCE
    limited = np.isfinite(lower) & np.isfinite(upper) & (upper > lower)
    for spread in (0.4, 3.0, 12.0):
        Q = rng.uniform(-spread, spread, (3000, 7))
        Q[:40] = np.clip(Q[:40], -0.4, 0.4)  # rows inside everywhere (the path without wrapping)
        Q[:40, 6] = 1.2
        Q[5, 1], Q[7, 0], Q[9, 4] = np.nan, np.inf, -np.inf
        turns = 2 * np.pi * np.arange(-4, 5)
        want = np.ones(len(Q), bool)
        for j in np.flatnonzero(limited):
            shifts = turns if periodic[j] else np.zeros(1)
            v = Q[:, j, None] + shifts[None, :]
            want &= np.any((v >= lower[j] - tol) & (v <= upper[j] + tol), axis=1)
        got = metrics.within_limits(Q, lower, upper, periodic)
        np.testing.assert_array_equal(got, want)
        assert got[:40].any() and not got[[5, 7, 9]].any()
