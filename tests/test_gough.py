"""The Stewart-Gough platforms of the reference paper (section V), checked against computations
that do not go through stiffpin's own stiffness code.

Sources of the reference values:

- eqs. (10) and (11) of Klimchik et al. 2012, with L the leg length at the home pose
  (case A: L^2 = (R - r)^2 + h^2; case B: L^2 = R^2 - R r + r^2 + h^2, the legs joining points
  60 deg apart) and K11 the leg's axial stiffness (``make_gough.axial_stiffness``);
- eq. (9) (each leg a two-force member: K_i = K11 w w^T with w = (u, v x u)), with u and v
  computed here from the attachment points and the platform pose;
- one bordered (KKT) system over every spring, passive joint and leg wrench of the whole robot,
  with the platform twist as a shared unknown, assembled here from frame Jacobians taken straight
  from Pinocchio on ``robot.compliant_model`` and from the stiffnesses given to the generator.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from lxml import etree
from model_text import assert_same_model

import stiffpin
from stiffpin.cli import main
from stiffpin.ik import IK_LANES
from stiffpin.spatial import pose_matrix

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))

import make_gough  # noqa: E402

SPRING_PREFIX = "stiffpin_spring__"
DEFAULT_SPRING = (5e7, 5e7, 1e8, 2e4, 2e4, 1e4)

# (case, R, r, h, actuator stiffness [N/m], leg spring diagonal [N/m x3, N·m/rad x3])
GEOMETRIES = [
    ("A", 0.6, 0.3, 0.8, 2e6, DEFAULT_SPRING),
    ("A", 0.5, 0.2, 0.6, 3e5, (1e6, 2e6, 4e6, 1e3, 3e3, 5e2)),
    ("A", 0.4, 0.7, 0.9, 1e7, (1e9, 1e9, 2e9, 1e5, 1e5, 1e5)),
    ("B", 0.6, 0.3, 0.8, 2e6, DEFAULT_SPRING),
    ("B", 0.5, 0.35, 0.6, 3e5, (1e6, 2e6, 4e6, 1e3, 3e3, 5e2)),
    ("B", 0.9, 0.2, 1.2, 5e5, (1e7, 1e7, 3e6, 1e3, 1e3, 1e3)),
]


def write_gough(tmp_path: Path, case, R, r, h, k_act, spring, name="gough.urdf") -> Path:
    path = tmp_path / f"{case}_{R}_{r}_{h}_{name}"
    path.write_bytes(make_gough.build(case, R, r, h, k_act, spring))
    return path


def load_gough(tmp_path, case, R, r, h, k_act=2e6, spring=DEFAULT_SPRING):
    return stiffpin.load(write_gough(tmp_path, case, R, r, h, k_act, spring))


def paper_matrix(case: str, R: float, r: float, h: float, K11: float) -> np.ndarray:
    """Eq. (10) (case A) or eq. (11) (case B), written out as printed in the paper."""
    da, db = R - r, R / 2 - r
    if case == "A":
        L2, xx, d, rz = da**2 + h**2, da**2, da, 0.0
    else:
        L2, xx, d, rz = R**2 - R * r + r**2 + h**2, da**2 + R * r, db, 1.5 * r**2 * R**2
    M = np.zeros((6, 6))
    M[0, 0] = M[1, 1] = xx
    M[2, 2] = 2 * h**2
    M[0, 4] = M[4, 0] = r * h * d
    M[1, 3] = M[3, 1] = -r * h * d
    M[3, 3] = M[4, 4] = r**2 * h**2
    M[5, 5] = rz
    return 3 * K11 / L2 * M


def leg_lines(case, R, r, h, pose) -> tuple[np.ndarray, np.ndarray]:
    """Unit leg directions u_i and platform attachment points a_i [m] (world) at a pose."""
    base, top = make_gough.leg_points(case, R, r, h)
    T = pose_matrix(pose)
    local = top - np.array([0.0, 0.0, h])  # attachment points in the platform frame
    attach = local @ T[:3, :3].T + T[:3, 3]
    u = attach - base
    return u / np.linalg.norm(u, axis=1, keepdims=True), attach


def leg_wrench(u: np.ndarray, attach: np.ndarray, point: np.ndarray) -> np.ndarray:
    """w = (u, v x u) with v from ``point`` to the attachment: a unit force along the leg line."""
    return np.concatenate([u, np.cross(attach - point, u)])


def rel(A, B) -> float:
    return float(np.abs(np.asarray(A) - np.asarray(B)).max() / np.abs(np.asarray(B)).max())


def compliant_configuration(robot, q: np.ndarray) -> np.ndarray:
    """The compliant model's configuration for q, joint by joint by name, springs at rest."""
    cmodel = robot.compliant_model
    qc = pin.neutral(cmodel)
    for jid in range(1, robot.model.njoints):
        j = robot.model.joints[jid]
        cj = cmodel.joints[cmodel.getJointId(robot.model.names[jid])]
        qc[cj.idx_q : cj.idx_q + cj.nq] = q[j.idx_q : j.idx_q + j.nq]
    return qc


def bordered_system(robot, q, k_act, spring):
    """The KKT matrix of the whole Gough platform and where its unknowns sit.

    Unknowns, leg by leg: spring deflections theta_i (actuator, then the 6-D leg spring),
    passive joint motions dq_i, leg wrenches lambda_i; then the platform twist t (shared).
    Rows: K_theta theta_i = J_theta,i^T lambda_i; J_q,i^T lambda_i = 0;
    J_theta,i theta_i + J_q,i dq_i = t; sum_i lambda_i = F.
    """
    cmodel = robot.compliant_model
    data = cmodel.createData()
    qc = compliant_configuration(robot, q)
    K_theta = np.diag([k_act, *spring])
    blocks = []
    for n in range(1, 7):
        fid = cmodel.getFrameId(f"leg{n}_tip", pin.BODY)
        J = pin.computeFrameJacobian(cmodel, data, qc, fid, pin.LOCAL_WORLD_ALIGNED)
        act = cmodel.joints[cmodel.getJointId(f"leg{n}_act")].idx_v
        flex = cmodel.joints[cmodel.getJointId(f"{SPRING_PREFIX}leg{n}_flex")].idx_v
        passive = [cmodel.joints[cmodel.getJointId(f"leg{n}_{p}")].idx_v for p in ("u1", "u2", "s1", "s2", "s3")]
        blocks.append((J[:, [act, *range(flex, flex + 6)]], J[:, passive]))
    size = sum(7 + 5 + 6 for _ in blocks) + 6
    M = np.zeros((size, size))
    t = slice(size - 6, size)
    lambdas = []
    at = 0
    for J_theta, J_q in blocks:
        th, dq, lam = slice(at, at + 7), slice(at + 7, at + 12), slice(at + 12, at + 18)
        M[th, th] = K_theta
        M[th, lam] = -J_theta.T
        M[dq, lam] = -J_q.T
        M[lam, th] = -J_theta
        M[lam, dq] = -J_q
        M[lam, t] = np.eye(6)
        M[t, lam] = np.eye(6)
        lambdas.append(lam)
        at += 18
    return M, t


def stiffness_from_bordered(M: np.ndarray, t: slice) -> np.ndarray:
    """K = -B^T A^-1 B: prescribe the platform twist, read the total leg wrench."""
    inner = slice(0, t.start)
    A, B = M[inner, inner], M[inner, t]
    return -B.T @ np.linalg.solve(A, B)


# -- eqs. (10) and (11) ---------------------------------------------------------------------------


@pytest.mark.parametrize(("case", "R", "r", "h", "k_act", "spring"), GEOMETRIES)
def test_home_stiffness_equals_eq_10_or_11(tmp_path, case, R, r, h, k_act, spring):
    robot = load_gough(tmp_path, case, R, r, h, k_act, spring)
    K = robot.stiffness(pose=[0, 0, h, 0, 0, 0])
    K11 = make_gough.axial_stiffness(k_act, np.diag(spring))
    np.testing.assert_allclose(K, paper_matrix(case, R, r, h, K11), rtol=0, atol=1e-9 * np.abs(K).max())


@pytest.mark.parametrize(("case", "R", "r", "h", "k_act", "spring"), [g for g in GEOMETRIES if g[0] == "B"])
def test_case_b_has_full_rank(tmp_path, case, R, r, h, k_act, spring):
    result = load_gough(tmp_path, case, R, r, h, k_act, spring).analyze(pose=[0, 0, h, 0, 0, 0])
    assert result.rank == 6
    assert result.free_screws() == []
    assert np.linalg.eigvalsh(result.stiffness).min() > 0


@pytest.mark.parametrize(("case", "R", "r", "h", "k_act", "spring"), [g for g in GEOMETRIES if g[0] == "A"])
def test_case_a_has_rank_3_and_three_free_rotations_about_the_concurrence_point(tmp_path, case, R, r, h, k_act, spring):
    result = load_gough(tmp_path, case, R, r, h, k_act, spring).analyze(pose=[0, 0, h, 0, 0, 0])
    assert result.rank == 3  # not 5: the (x, ry) and (y, rx) blocks of eq. (10) are singular too
    centre = np.array([0.0, 0.0, h * R / (R - r)])
    screws = result.free_screws()
    assert len(screws) == 3
    assert all(s.kind == "rotation" for s in screws)
    assert np.linalg.matrix_rank(np.array([s.direction for s in screws]), tol=1e-9) == 3
    for s in screws:
        # The axis passes through the centre: centre - point is along the direction.
        off = centre - s.point
        assert np.linalg.norm(off - (off @ s.direction) * s.direction) < 1e-9 * max(1.0, abs(centre[2]))
        # And the stiffness resists none of these twists.
        assert np.linalg.norm(result.stiffness @ s.twist) < 1e-9 * np.abs(result.stiffness).max()
    # A rotation about any axis through the centre is free, at the platform centre's twist.
    for axis in np.eye(3):
        twist = np.concatenate([np.cross(axis, result.origin - centre), axis])
        assert np.linalg.norm(result.stiffness @ twist) < 1e-9 * np.abs(result.stiffness).max()


def test_case_a_rank_is_that_of_its_leg_lines_at_any_pose(tmp_path):
    """Similar base and platform hexagons joined vertex to vertex are architecturally singular:
    the six leg lines span 5 dimensions at a general pose, 3 at poses keeping the six-fold symmetry."""
    R, r, h = 0.6, 0.3, 0.8
    robot = load_gough(tmp_path, "A", R, r, h)
    rng = np.random.default_rng(11)
    symmetric = [[0, 0, h + dz, 0, 0, yaw] for dz, yaw in ((-0.1, 0.2), (0.1, -0.3))]
    general = [[*rng.uniform(-0.1, 0.1, 2), h + rng.uniform(-0.1, 0.1), *rng.uniform(-0.2, 0.2, 3)] for _ in range(4)]
    for pose, expected in [(p, 3) for p in symmetric] + [(p, 5) for p in general]:
        u, attach = leg_lines("A", R, r, h, pose)
        centre = pose_matrix(pose)[:3, 3]
        lines = np.array([leg_wrench(u[i], attach[i], centre) for i in range(6)])
        assert np.linalg.matrix_rank(lines, tol=1e-9 * np.abs(lines).max()) == expected
        assert robot.analyze(pose=pose).rank == expected


def test_case_a_free_rotation_reads_in_the_cli_text(tmp_path, capsys):
    path = write_gough(tmp_path, "A", 0.5, 0.2, 0.6, 2e6, DEFAULT_SPRING)
    assert main(["analyze", str(path), "--pose", "0", "0", "0.6", "0", "0", "0"]) == 0
    out = capsys.readouterr().out
    assert "rank 3" in out
    assert "free rotation about (0, 0, 1) through (0, 0, 1)" in out  # h R / (R - r) = 1.0
    assert out.count("through (0, 0, 1)") == 3


# -- legs -----------------------------------------------------------------------------------------


@pytest.mark.parametrize("case", ["A", "B"])
def test_each_leg_has_rank_1_along_the_leg_line(tmp_path, case):
    R, r, h, k_act, spring = 0.6, 0.3, 0.8, 2e6, DEFAULT_SPRING
    robot = load_gough(tmp_path, case, R, r, h, k_act, spring)
    K11 = make_gough.axial_stiffness(k_act, np.diag(spring))
    rng = np.random.default_rng(10 + ord(case))
    poses = [[0, 0, h, 0, 0, 0]] + [[*rng.uniform(-0.1, 0.1, 2), h + rng.uniform(-0.1, 0.1), *rng.uniform(-0.2, 0.2, 3)] for _ in range(3)]
    for pose in poses:
        result = robot.analyze(pose=pose)
        u, attach = leg_lines(case, R, r, h, pose)
        centre = pose_matrix(pose)[:3, 3]
        total = np.zeros((6, 6))
        for i, leg in enumerate(result.legs):
            w = leg_wrench(u[i], attach[i], centre)
            expected = K11 * np.outer(w, w)
            assert leg.rank == 1
            assert leg.tip == f"leg{i + 1}_tip"
            np.testing.assert_allclose(leg.stiffness, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
            total += expected
        # Eq. (9) at any pose: the platform matrix is the sum of the leg lines.
        np.testing.assert_allclose(result.stiffness, total, rtol=0, atol=1e-9 * np.abs(total).max())


def test_batched_poses_give_eq_9_at_every_pose(tmp_path):
    """stiffness_many(poses=) over more poses than the IK solves side by side (warm-started lanes)."""
    R, r, h, k_act, spring = 0.6, 0.3, 0.8, 2e6, DEFAULT_SPRING
    robot = load_gough(tmp_path, "B", R, r, h, k_act, spring)
    K11 = make_gough.axial_stiffness(k_act, np.diag(spring))
    poses = random_poses(np.random.default_rng(99), IK_LANES + 37, h)  # some lanes solve two poses in turn
    K = robot.stiffness_many(poses=poses)
    for pose, K_pose in zip(poses, K):
        u, attach = leg_lines("B", R, r, h, pose)
        W = np.array([leg_wrench(u[i], attach[i], pose[:3]) for i in range(6)])
        expected = K11 * W.T @ W
        np.testing.assert_allclose(K_pose, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
    # An unreachable pose in the middle of a batch: NaN there only, with on_failure="nan".
    mixed = poses[:5].copy()
    mixed[2, 2] = 2.0
    K_mixed = robot.stiffness_many(poses=mixed, on_failure="nan")
    assert np.isnan(K_mixed[2]).all() and np.isfinite(np.delete(K_mixed, 2, axis=0)).all()
    np.testing.assert_allclose(np.delete(K_mixed, 2, axis=0), np.delete(K[:5], 2, axis=0), rtol=0, atol=1e-9 * np.abs(K).max())


# -- the whole robot at once -----------------------------------------------------------------------


@pytest.mark.parametrize("case", ["A", "B"])
def test_aggregation_equals_one_bordered_system_over_all_legs(tmp_path, case):
    k_act, spring = 7e5, (3e6, 8e6, 2e7, 4e3, 9e3, 2e3)
    robot = load_gough(tmp_path, case, 0.6, 0.3, 0.8, k_act, spring)
    rng = np.random.default_rng(3)
    for pose in (
        [0, 0, 0.8, 0, 0, 0],
        [0.07, -0.04, 0.85, 0.15, -0.1, 0.25],
        [*rng.uniform(-0.1, 0.1, 2), 0.75, *rng.uniform(-0.3, 0.3, 3)],
    ):
        q = robot.inverse_kinematics(pose)
        M, t = bordered_system(robot, q, k_act, spring)
        K_kkt = stiffness_from_bordered(M, t)
        K = robot.stiffness(pose=pose)
        np.testing.assert_allclose(K, K_kkt, rtol=0, atol=1e-9 * np.abs(K_kkt).max())
        if case == "B":
            # Load-driven: the platform twist is a shared unknown; its block of M^-1 is C = K^-1.
            C = np.linalg.inv(M)[t, t]
            np.testing.assert_allclose(C @ K, np.eye(6), rtol=0, atol=1e-8)


def test_aggregation_holds_for_coupled_leg_springs(tmp_path):
    """With a coupled (non-diagonal) leg spring the legs stay two-force members:
    K11 = 1 / (1/k_act + (K_spring^-1)_zz) still gives eq. (11)."""
    rng = np.random.default_rng(7)
    Q, _ = np.linalg.qr(rng.standard_normal((6, 6)))
    K_spring = (Q * np.exp(rng.uniform(np.log(1e4), np.log(1e8), 6))) @ Q.T
    K_spring = 0.5 * (K_spring + K_spring.T)
    text = make_gough.build("B", 0.6, 0.3, 0.8, 2e6, DEFAULT_SPRING)
    root = etree.fromstring(text)
    for el in root.iter("stiffness"):
        del el.attrib["diagonal"]
        el.set("matrix", " ".join(repr(float(v)) for v in K_spring.ravel()))
    path = tmp_path / "coupled.urdf"
    path.write_bytes(etree.tostring(root))
    K = stiffpin.load(path).stiffness(pose=[0, 0, 0.8, 0, 0, 0])
    expected = paper_matrix("B", 0.6, 0.3, 0.8, make_gough.axial_stiffness(2e6, K_spring))
    np.testing.assert_allclose(K, expected, rtol=0, atol=1e-9 * np.abs(expected).max())


# -- eq. (6) ---------------------------------------------------------------------------------------


def transfer(v: np.ndarray) -> np.ndarray:
    """Eq. (6) written out: J_v = [[I, (v x)], [0, I]]."""
    x, y, z = v
    J = np.eye(6)
    J[:3, 3:] = [[0, -z, y], [z, 0, -x], [-y, x, 0]]
    return J


def move_tips(text: bytes, offset_platform: np.ndarray) -> bytes:
    """The same robot with every leg's tip frame moved by ``offset_platform`` (platform axes)."""
    root = etree.fromstring(text)
    for joint in root.iter("joint"):
        if not joint.get("name", "").endswith("_tip_joint"):
            continue
        origin = joint.find("origin")
        xyz = np.array([float(v) for v in origin.get("xyz").split()])
        rpy = [float(v) for v in origin.get("rpy").split()]
        R_tip = pin.rpy.rpyToMatrix(*rpy)  # the tip's axes in its parent's; world-aligned at home
        origin.set("xyz", " ".join(repr(float(v)) for v in xyz + R_tip @ offset_platform))
    return etree.tostring(root)


def test_at_point_equals_shifted_leg_matrices_and_a_robot_with_moved_tips(tmp_path):
    text = make_gough.build("B", 0.6, 0.3, 0.8, 2e6, DEFAULT_SPRING)
    (tmp_path / "b.urdf").write_bytes(text)
    offset = np.array([0.05, -0.12, 0.2])  # in platform axes
    (tmp_path / "b_moved.urdf").write_bytes(move_tips(text, offset))
    robot, moved = stiffpin.load(tmp_path / "b.urdf"), stiffpin.load(tmp_path / "b_moved.urdf")
    for pose in ([0, 0, 0.8, 0, 0, 0], [0.04, 0.02, 0.82, 0.2, -0.15, 0.3]):
        T = pose_matrix(pose)
        point = T[:3, 3] + T[:3, :3] @ offset
        result = robot.analyze(pose=pose)
        K_point = result.at_point(point).stiffness
        # Eq. (5) with each leg re-expressed by eq. (6): v_i from the new point to the leg's end.
        Jv_inv = np.linalg.inv(transfer(T[:3, 3] - point))
        shifted = sum(Jv_inv.T @ leg.stiffness @ Jv_inv for leg in result.legs)
        np.testing.assert_allclose(K_point, shifted, rtol=0, atol=1e-9 * np.abs(shifted).max())
        # A robot whose tip frames sit at that point of the platform.
        pose_moved = np.eye(4)
        pose_moved[:3, :3], pose_moved[:3, 3] = T[:3, :3], point
        K_moved = moved.stiffness(pose=pose_moved)
        np.testing.assert_allclose(K_point, K_moved, rtol=0, atol=1e-9 * np.abs(K_moved).max())
        # And back: eq. (6) composes.
        np.testing.assert_allclose(
            moved.analyze(pose=pose_moved).at_point(T[:3, 3]).stiffness, result.stiffness, rtol=0, atol=1e-9 * np.abs(K_moved).max()
        )


# -- kinematics ------------------------------------------------------------------------------------


def tip_placements(robot, q) -> list[np.ndarray]:
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return [data.oMf[robot.model.getFrameId(leg.tip, pin.BODY)].homogeneous for leg in robot.legs]


def random_poses(rng, n, h=0.8):
    return np.column_stack([rng.uniform(-0.15, 0.15, (n, 2)), h + rng.uniform(-0.2, 0.2, n), rng.uniform(-0.35, 0.35, (n, 3))])


@pytest.mark.parametrize("case", ["A", "B"])
def test_inverse_kinematics_puts_every_tip_at_the_pose_across_the_workspace(case):
    robot = stiffpin.load(ROOT / "models" / f"gough_{case.lower()}.urdf")
    poses = random_poses(np.random.default_rng(42), 30)
    Q, ok, residual = robot.inverse_kinematics_many(poses)
    assert ok.all() and residual.max() < 1e-12
    for pose, q in zip(poses, Q):
        for placement in tip_placements(robot, q):
            np.testing.assert_allclose(placement, pose_matrix(pose), rtol=0, atol=1e-10)
    # One at a time from the home reference gives the same branch.
    for pose, q in zip(poses[:5], Q[:5]):
        np.testing.assert_allclose(robot.inverse_kinematics(pose, reference=robot.neutral()), q, rtol=0, atol=1e-9)


def test_a_pose_as_4x4_equals_the_same_pose_as_xyz_rpy():
    robot = stiffpin.load(ROOT / "models" / "gough_b.urdf")
    pose = np.array([0.03, -0.05, 0.86, 0.12, -0.2, 0.4])
    T = np.eye(4)
    T[:3, :3] = pin.rpy.rpyToMatrix(*pose[3:])  # independent of stiffpin's rpy
    T[:3, 3] = pose[:3]
    np.testing.assert_allclose(robot.inverse_kinematics(T), robot.inverse_kinematics(pose), rtol=0, atol=1e-10)
    np.testing.assert_allclose(
        robot.stiffness(pose=T), robot.stiffness(pose=pose), rtol=0, atol=1e-9 * np.abs(robot.stiffness(pose=pose)).max()
    )


def test_direct_kinematics_inverts_inverse_kinematics():
    robot = stiffpin.load(ROOT / "models" / "gough_b.urdf")
    for pose in random_poses(np.random.default_rng(5), 4):
        q = robot.inverse_kinematics(pose)
        actuators = {name: float(q[robot.model.joints[robot.model.getJointId(name)].idx_q]) for name in robot.actuators}
        fresh = stiffpin.load(ROOT / "models" / "gough_b.urdf")  # no warm start from the IK
        T, q_direct = fresh.forward_kinematics(actuators)
        np.testing.assert_allclose(T, pose_matrix(pose), rtol=0, atol=1e-10)
        np.testing.assert_allclose(q_direct, q, rtol=0, atol=1e-9)
        np.testing.assert_allclose(
            fresh.stiffness(actuators=actuators),
            robot.stiffness(pose=pose),
            rtol=1e-9,
            atol=1e-9 * np.abs(robot.stiffness(pose=pose)).max(),
        )


def test_an_unreachable_pose_names_the_leg():
    robot = stiffpin.load(ROOT / "models" / "gough_b.urdf")
    with pytest.raises(stiffpin.KinematicsError) as info:
        robot.inverse_kinematics([0, 0, 2.0, 0, 0, 0])  # every actuator beyond its 0.4 m stroke
    assert info.value.leg == "leg1_tip"
    assert "leg1_tip" in str(info.value) and "leg1_act" in str(info.value)
    with pytest.raises(stiffpin.KinematicsError) as info:
        robot.stiffness(pose=[3.0, 0, 0.8, 0, 0, 0])
    assert info.value.leg in {leg.tip for leg in robot.legs}
    assert info.value.leg in str(info.value)


def test_unreachable_pose_from_the_cli_is_one_line_and_status_2(capsys):
    assert main(["analyze", str(ROOT / "models" / "gough_b.urdf"), "--pose", "0", "0", "2", "0", "0", "0"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("stiffpin: error:") and "leg1_tip" in lines[0]


# -- command line ----------------------------------------------------------------------------------


def test_cli_json_has_stiffness_rank_pose_and_legs(capsys):
    pose = ["0.05", "0", "0.82", "0", "0", "0.1"]
    assert main(["analyze", str(ROOT / "models" / "gough_b.urdf"), "--pose", *pose, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    robot = stiffpin.load(ROOT / "models" / "gough_b.urdf")
    K = robot.stiffness(pose=[float(v) for v in pose])
    np.testing.assert_allclose(np.array(data["stiffness"]), K, rtol=0, atol=1e-9 * np.abs(K).max())
    assert data["rank"] == 6
    np.testing.assert_allclose(data["pose"], [float(v) for v in pose], rtol=0, atol=1e-12)
    assert [leg["tip"] for leg in data["legs"]] == [f"leg{n}_tip" for n in range(1, 7)]
    for leg in data["legs"]:
        assert leg["rank"] == 1
        assert np.array(leg["stiffness"]).shape == (6, 6)
        assert set(leg["q"]) == {f"{leg['tip'][:4]}_{j}" for j in ("u1", "u2", "act", "s1", "s2", "s3")}
    np.testing.assert_allclose(sum(np.array(leg["stiffness"]) for leg in data["legs"]), K, rtol=0, atol=1e-9 * np.abs(K).max())


def test_cli_actuators_give_the_pose_they_assemble(capsys):
    robot = stiffpin.load(ROOT / "models" / "gough_b.urdf")
    pose = [0.02, 0.03, 0.78, 0.05, -0.04, 0.1]
    q = robot.inverse_kinematics(pose)
    values = [f"{name}={float(q[robot.model.joints[robot.model.getJointId(name)].idx_q])!r}" for name in robot.actuators]
    assert main(["analyze", str(ROOT / "models" / "gough_b.urdf"), "--actuators", *values, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(data["pose"], pose, rtol=0, atol=1e-10)
    K = robot.stiffness(pose=pose)
    np.testing.assert_allclose(np.array(data["stiffness"]), K, rtol=0, atol=1e-9 * np.abs(K).max())
    assert main(["analyze", str(ROOT / "models" / "gough_b.urdf"), "--actuators", "leg1_act=0.1"]) == 2
    assert "missing" in capsys.readouterr().err


@pytest.mark.parametrize("case", ["A", "B"])
def test_the_gough_models_are_what_the_generator_writes(case):
    """The same model to RTOL (model_text: another processor rounds the last digit otherwise)."""
    assert_same_model((ROOT / "models" / f"gough_{case.lower()}.urdf").read_bytes(), make_gough.build(case),
                      hint="regenerate with: python scripts/make_gough.py")


def test_the_error_reports_the_failing_legs_own_residual():
    """When the first failing leg converged but left its limits, and another leg did not
    converge at all, the error names the first leg's limit, with its own residual, not the
    other leg's. A five-bar whose first actuator may turn 0.05 rad from home, at a point 0.40 m
    from its base (within its 0.45 m reach: it converges, past that limit) and 0.58 m from the
    second leg's base (beyond its reach: it does not converge)."""
    text = (ROOT / "models" / "zoo" / "five_bar.urdf").read_text()
    joint = text.index('<joint name="leg1_act"')
    limit = text.index("<limit ", joint)
    end = text.index("/>", limit)
    text = text[:limit] + '<limit lower="-0.05" upper="0.05" effort="0" velocity="1"' + text[end:]
    robot = stiffpin.load(text)
    pose = [-0.45, 0.2, 0.0, 0.0, 0.0, 0.0]
    _, ok, residual = robot.inverse_kinematics_many([pose], on_failure="nan")
    assert not ok[0] and residual[0] > 1e-3  # the worst leg's: the second leg's miss
    with pytest.raises(stiffpin.KinematicsError) as info:
        robot.inverse_kinematics(pose)
    assert info.value.leg == "leg1_tip"
    assert "outside its limits" in str(info.value) and "leg1_act" in str(info.value)
    assert info.value.residual <= 1e-13


def test_parallel_results_carry_each_legs_passive_condition():
    robot = stiffpin.load(ROOT / "models" / "gough_b.urdf")
    result = robot.analyze(pose=[0.02, -0.01, 0.8, 0.05, 0.0, 0.1])
    per_leg = result.extra["leg_passive_condition"]
    assert set(per_leg) == {leg.tip for leg in robot.legs}
    # A Gough leg's five passive joints (universal + spherical) are far from a rank change.
    assert all(1.0 <= c < 100 for c in per_leg.values())
    assert result.extra["passive_condition"] == max(per_leg.values())
    assert json.loads(json.dumps(result.as_dict()))["leg_passive_condition"] == per_leg
