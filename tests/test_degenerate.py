"""Degenerate mechanics: stiffpin gives the exact answer through a formulation that does not need
the missing inverse, or a clear StiffpinError, and says how close to singular the answer is.

References: eq. (2) of Klimchik et al. (2012), the bordered inverse, evaluated here in mpmath at
50 significant digits from the very Jacobians stiffpin used (float64 values are exact binary
numbers, so the reference differs from stiffpin only in the arithmetic); eq. (9) in closed form
for Stewart-Gough platforms whose legs are springs along their lines.

The cases:
- redundant passive joints (two coaxial passive revolutes);
- a configuration where J_q loses rank (a spherical ZYZ wrist at gimbal lock, and near it);
- legs at singular poses (Gough case A, singular at home, near-singular when tilted; a planar
  3-RPR whose leg lines all but meet);
- chains with fewer than six independent springs (a UPS leg whose only spring is its actuator);
- stiffness values from 1e-2 to 1e12 in one chain;
- rigid directions and unreachable poses, which are refused.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import mpmath
import numpy as np
import pytest
from lxml import etree
from mp_reference import DIGITS, eigenvalues_mpmath, eq2_mpmath, mp_matrix, scaled_error

import stiffpin
import stiffpin.spatial
from stiffpin.exceptions import KinematicsError, SingularityError
from stiffpin.stiffness import scaling

ROOT = Path(__file__).resolve().parent.parent


# -- test robots -------------------------------------------------------------------------------


def serial_urdf(joints, *, tip=(0.2, 0.0, 0.0), springs=(), name="test_chain") -> str:
    """A serial chain l0 -> l1 -> ... -> tip.

    joints: (name, type, xyz of the joint in its parent link [m], axis, annotation), annotation
        None (rigid), "passive" or a stiffness [N·m/rad or N/m].
    springs: (name, link index, xyz in the link [m], 6x6 stiffness).
    """
    parts, ann = [f'<robot name="{name}"><link name="l0"/>'], ['<stiffpin version="1">']
    for i, (jn, jt, xyz, axis, a) in enumerate(joints):
        limit = '<limit lower="-3" upper="3" effort="1" velocity="1"/>' if jt in ("revolute", "prismatic") else ""
        axis_xml = "" if axis is None else f'<axis xyz="{" ".join(map(str, axis))}"/>'
        parts.append(
            f'<link name="l{i + 1}"/><joint name="{jn}" type="{jt}"><parent link="l{i}"/><child link="l{i + 1}"/>'
            f'<origin xyz="{" ".join(map(str, xyz))}"/>{axis_xml}{limit}</joint>'
        )
        if a == "passive":
            ann.append(f'<joint name="{jn}" passive="true"/>')
        elif a is not None:
            ann.append(f'<joint name="{jn}" stiffness="{a!r}"/>')
    parts.append(
        f'<link name="tip"/><joint name="tip_joint" type="fixed"><parent link="l{len(joints)}"/><child link="tip"/>'
        f'<origin xyz="{" ".join(map(str, tip))}"/></joint>'
    )
    for sn, li, xyz, K in springs:
        values = " ".join(repr(float(v)) for v in np.asarray(K).ravel())
        ann.append(f'<spring name="{sn}" link="l{li}"><origin xyz="{" ".join(map(str, xyz))}"/><stiffness matrix="{values}"/></spring>')
    ann.append('<endpoint frame="tip"/></stiffpin>')
    return "".join(parts) + "".join(ann) + "</robot>"


def coupled_spring(seed: int, diagonal=(1e7, 1e7, 1e7, 1e4, 1e4, 1e4)) -> np.ndarray:
    """A fully coupled 6x6 SPD spring [N/m, N·m/rad] of about the given diagonal (seeded)."""
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    d = np.sqrt(np.asarray(diagonal))
    return d[:, None] * (Q @ np.diag(rng.uniform(0.5, 2.0, 6)) @ Q.T) * d[None, :]


def load_text(tmp_path: Path, text: str, name: str = "robot"):
    path = tmp_path / f"{name}.urdf"
    path.write_text(text)
    return stiffpin.load(path)


def _make_gough():
    spec = importlib.util.spec_from_file_location("make_gough_for_degenerate", ROOT / "scripts" / "make_gough.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# -- redundant passive joints ------------------------------------------------------------------

SPRING = coupled_spring(0)
MOUNT = ("mount", "fixed", (0, 0, 0.1), None, None)


def test_two_coaxial_passive_revolutes_give_the_stiffness_of_one(tmp_path):
    # p1 and p2 turn about the same axis through the same point: together they free one motion.
    both = [MOUNT, ("p1", "revolute", (0.3, 0, 0), (0, 0, 1), "passive"), ("p2", "revolute", (0, 0, 0), (0, 0, 1), "passive")]
    one = [MOUNT, both[1], ("p2", "revolute", (0, 0, 0), (0, 0, 1), None)]
    robot = load_text(tmp_path, serial_urdf(both, springs=[("flex", 1, (0.15, 0, 0), SPRING)]), "both")
    single = load_text(tmp_path, serial_urdf(one, springs=[("flex", 1, (0.15, 0, 0), SPRING)]), "one")
    q = {"p1": 0.3, "p2": -0.2}
    result, reference = robot.analyze(q), single.analyze(q)
    K_ref = eq2_mpmath(np.asarray(reference.J_theta), np.asarray(reference.K_theta), np.asarray(reference.J_q))
    assert result.rank == 5 and reference.rank == 5
    for method in ("auto", "recursive", "nullspace"):
        assert scaled_error(robot.stiffness(q, method=method), K_ref, robot.characteristic_length) < 1e-12, method
    assert result.extra["passive_condition"] == pytest.approx(1.0)  # one independent column
    assert np.isfinite(result.condition) and result.condition < 1e4


@pytest.mark.parametrize("method, formula", [("direct", "bordered matrix of eq. (2)"), ("frobenius", "eq. (3)")])
def test_formulations_needing_independent_passive_joints_refuse_redundant_ones(tmp_path, method, formula):
    both = [MOUNT, ("p1", "revolute", (0.3, 0, 0), (0, 0, 1), "passive"), ("p2", "revolute", (0, 0, 0), (0, 0, 1), "passive")]
    robot = load_text(tmp_path, serial_urdf(both, springs=[("flex", 1, (0.15, 0, 0), SPRING)]))
    with pytest.raises(SingularityError, match="redundant passive joints") as info:
        robot.stiffness({"p1": 0.3}, method=method)
    assert formula in str(info.value) and "recursive" in str(info.value)


# -- J_q losing rank: a spherical wrist at gimbal lock -----------------------------------------

WRIST = [
    MOUNT,
    ("w1", "revolute", (0.4, 0, 0), (0, 0, 1), "passive"),
    ("w2", "revolute", (0, 0, 0), (0, 1, 0), "passive"),
    ("w3", "revolute", (0, 0, 0), (0, 0, 1), "passive"),
]


@pytest.fixture
def wrist(tmp_path):
    return load_text(tmp_path, serial_urdf(WRIST, springs=[("flex", 1, (0.2, 0, 0), SPRING)], tip=(0.1, 0.05, 0.02)), "wrist")


def test_a_wrist_at_gimbal_lock_frees_one_rotation_less_and_is_exact(wrist):
    # At w2 = 0 the axes of w1 and w3 coincide: rank J_q = 2, so rank K = 4 (not 3).
    result = wrist.analyze({"w1": 0.2, "w2": 0.0, "w3": 0.1})
    J_q = np.asarray(result.J_q)
    # Eq. (2) needs independent columns: drop w3, whose column equals w1's.
    np.testing.assert_allclose(J_q[:, 2], J_q[:, 0], rtol=0, atol=1e-15)
    K_ref = eq2_mpmath(np.asarray(result.J_theta), np.asarray(result.K_theta), J_q[:, :2])
    assert result.rank == 4 and result.free_motions.shape == (6, 2)
    assert scaled_error(np.asarray(result.stiffness), K_ref, result.characteristic_length) < 1e-12
    eig = eigenvalues_mpmath(K_ref, scaling(result.characteristic_length))
    assert eig[1] < 1e-15 * eig[-1] and eig[2] > 1e-6 * eig[-1]  # the reference has two zero eigenvalues (to round-off)
    assert result.extra["passive_condition"] < 10


@pytest.mark.parametrize("w2", [0.5, 1e-3, 1e-6])
def test_a_wrist_near_gimbal_lock_keeps_three_free_rotations_and_flags_the_formulation(wrist, w2):
    result = wrist.analyze({"w1": 0.2, "w2": w2, "w3": 0.1})
    K_ref = eq2_mpmath(np.asarray(result.J_theta), np.asarray(result.K_theta), np.asarray(result.J_q))
    assert result.rank == 3
    # Accuracy degrades as the wrist nears the lock (the complement of J_q is computed from
    # nearly dependent columns), by about eps * passive_condition.
    assert scaled_error(np.asarray(result.stiffness), K_ref, result.characteristic_length) < 1e-13 * result.extra["passive_condition"]
    # The stiffness itself stays well conditioned; the formulation's condition shows the lock.
    assert result.condition < 1e3
    assert result.extra["passive_condition"] == pytest.approx(2.0 / w2, rel=0.1) if w2 < 0.1 else result.extra["passive_condition"] < 10


def test_the_passive_condition_grows_as_the_wrist_nears_the_lock(wrist):
    values = [wrist.analyze({"w1": 0.2, "w2": w2}).extra["passive_condition"] for w2 in (0.5, 1e-2, 1e-4, 1e-6, 1e-8)]
    assert all(b > 10 * a for a, b in zip(values[1:], values[2:]))
    assert values[-1] > 1e7


def test_a_batch_mixing_healthy_near_lock_and_locked_wrists_is_exact_everywhere(wrist):
    # One stiffness_many call takes the fast path for some rows and the factored one for others.
    values = [0.5, 1e-6, 0.0, 1e-8, 0.3, 1e-4]
    Q = np.stack([wrist.configuration({"w1": 0.2, "w2": w2, "w3": 0.1}) for w2 in values])
    K = wrist.stiffness_many(Q)
    for w2, q, K_row in zip(values, Q, K):
        result = wrist.analyze(q)
        J_q = np.asarray(result.J_q)
        K_ref = eq2_mpmath(np.asarray(result.J_theta), np.asarray(result.K_theta), J_q if w2 else J_q[:, :2])
        assert scaled_error(K_row, K_ref, result.characteristic_length) < 1e-9, w2


# -- legs at singular poses ---------------------------------------------------------------------


def gough_closed_form(case: str, pose) -> np.ndarray:
    """Eq. (9): K = K11 sum_i w_i w_i^T, w_i = (u_i, (a_i - p) x u_i), at the platform pose."""
    mg = _make_gough()
    base, top = mg.leg_points(case, 0.6, 0.3, 0.8)
    K11 = mg.axial_stiffness(2.0e6, np.diag([5e7, 5e7, 1e8, 2e4, 2e4, 1e4]))
    T = stiffpin.spatial.transform_from_xyz_rpy(pose[:3], pose[3:])
    p, R = T[:3, 3], T[:3, :3]
    K = np.zeros((6, 6))
    for b, t in zip(base, top):
        a = p + R @ (t - np.array([0.0, 0.0, 0.8]))
        u = (a - b) / np.linalg.norm(a - b)
        w = np.concatenate([u, np.cross(a - p, u)])
        K += K11 * np.outer(w, w)
    return K


def test_gough_case_a_is_singular_at_home_with_three_free_rotations():
    robot = stiffpin.load(ROOT / "models" / "gough_a.urdf")
    pose = [0.0, 0.0, 0.8, 0.0, 0.0, 0.0]
    result = robot.analyze(pose=pose)
    assert result.rank == 3
    assert scaled_error(np.asarray(result.stiffness), gough_closed_form("A", pose), result.characteristic_length) < 1e-12
    assert np.isfinite(result.condition) and result.condition < 1e3  # well conditioned on what it resists
    with pytest.raises(SingularityError, match="rank 3"):
        _ = result.compliance


def test_gough_case_a_tilted_slightly_is_near_singular_and_says_so():
    # A roll of 1e-4 rad: the three free rotations at home become one free and two almost free.
    robot = stiffpin.load(ROOT / "models" / "gough_a.urdf")
    pose = [0.0, 0.0, 0.8, 1e-4, 0.0, 0.0]
    result = robot.analyze(pose=pose)
    K_ref = gough_closed_form("A", pose)
    D = scaling(result.characteristic_length)
    eig_ref = eigenvalues_mpmath(K_ref, D)
    eig = np.linalg.eigvalsh(D[:, None] * np.asarray(result.stiffness) * D[None, :])
    assert result.rank == 5
    assert scaled_error(np.asarray(result.stiffness), K_ref, result.characteristic_length) < 1e-12
    # The two almost-free rotations: stiffness ~1e-10 of the largest, still computed to 1e-4.
    np.testing.assert_allclose(eig[1:3], eig_ref[1:3], rtol=1e-4)
    assert result.condition > 1e9
    healthy = stiffpin.load(ROOT / "models" / "gough_b.urdf").analyze(pose=pose)
    assert healthy.rank == 6 and healthy.condition < 1e3


def parallel_eq2_mpmath(tmp_path: Path, urdf_text: str, robot, pose) -> np.ndarray:
    """Eq. (5) over eq. (2) at 50 digits: each leg as a serial chain (the same URDF without its
    <platform>) at the joints inverse kinematics found, its stiffness at the platform point."""
    tree = etree.fromstring(urdf_text.encode())
    block = tree.find("stiffpin")
    block.remove(block.find("platform"))
    serial = load_text(tmp_path, etree.tostring(tree).decode(), "legs")
    q = robot.inverse_kinematics(pose)
    K_ref = np.zeros((6, 6))
    for leg in robot.legs:
        r = serial.analyze(q, frame=leg.tip)
        K_ref += eq2_mpmath(np.asarray(r.J_theta), np.asarray(r.K_theta), np.asarray(r.J_q))
    return K_ref


def test_gough_legs_match_eq2_in_mpmath_leg_by_leg(tmp_path):
    gough = stiffpin.load(ROOT / "models" / "gough_b.urdf")
    pose = [0.03, -0.02, 0.78, 0.04, -0.03, 0.2]
    K_ref = parallel_eq2_mpmath(tmp_path, (ROOT / "models" / "gough_b.urdf").read_text(), gough, pose)
    assert scaled_error(gough.stiffness(pose=pose), K_ref, gough.characteristic_length) < 1e-12


def _make_3rpr():
    spec = importlib.util.spec_from_file_location("make_3rpr_for_degenerate", ROOT / "scripts" / "make_3rpr.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("twist, rank, condition_range", [(0.0, 5, (1, 1e3)), (1e-3, 6, (1e6, 1e9)), (np.radians(70), 6, (1, 1e3))])
def test_a_planar_3rpr_near_aligned_legs_is_near_singular_and_says_so(tmp_path, twist, rank, condition_range):
    # twist = 0: every leg line passes through the platform centre, which turns freely (rank 5);
    # a small twist makes that turn stiff only to second order: rank 6, condition ~ 1/twist^2.
    text = _make_3rpr().build(twist=twist).decode()
    robot = load_text(tmp_path, text, "rpr")
    pose = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    result = robot.analyze(pose=pose)
    K_ref = parallel_eq2_mpmath(tmp_path, text, robot, pose)
    assert result.rank == rank
    assert condition_range[0] <= result.condition < condition_range[1]
    assert scaled_error(np.asarray(result.stiffness), K_ref, result.characteristic_length) < 1e-12
    D = scaling(result.characteristic_length)
    eig = np.linalg.eigvalsh(D[:, None] * np.asarray(result.stiffness) * D[None, :])
    eig_ref = eigenvalues_mpmath(K_ref, D)
    np.testing.assert_allclose(eig[6 - rank :], eig_ref[6 - rank :], rtol=1e-6)


# -- fewer than six independent springs ---------------------------------------------------------

UPS_LEG = [
    ("u1", "revolute", (0.1, 0.05, 0.0), (1, 0, 0), "passive"),
    ("u2", "revolute", (0, 0, 0), (0, 1, 0), "passive"),
    ("act", "prismatic", (0, 0, 0.2), (0, 0, 1), 2.0e6),
    ("s1", "revolute", (0, 0, 0.6), (1, 0, 0), "passive"),
    ("s2", "revolute", (0, 0, 0), (0, 1, 0), "passive"),
    ("s3", "revolute", (0, 0, 0), (0, 0, 1), "passive"),
]
UPS_Q = {"u1": 0.3, "u2": -0.2, "act": 0.05, "s1": 0.1, "s2": 0.2, "s3": -0.4}


def test_a_leg_whose_only_spring_is_its_actuator_is_a_spring_along_its_line(tmp_path):
    # rank J_theta = 1 < 6: K_C^0 does not exist (Remark 1); the null-space form gives K = k w w^T
    # with w the unit force along the leg, here at the spherical joint's centre (the tip).
    robot = load_text(tmp_path, serial_urdf(UPS_LEG, tip=(0, 0, 0)), "ups")
    result = robot.analyze(UPS_Q)
    K = np.asarray(result.stiffness)
    assert result.method == "nullspace" and result.rank == 1
    J_theta = np.asarray(result.J_theta)
    u = J_theta[:3, 0] / np.linalg.norm(J_theta[:3, 0])  # the actuator's motion: along the leg
    w = np.concatenate([u, np.zeros(3)])
    np.testing.assert_allclose(K, 2.0e6 * np.outer(w, w), rtol=0, atol=1e-9 * 2.0e6)
    K_ref = eq2_mpmath(J_theta, np.asarray(result.K_theta), np.asarray(result.J_q))
    assert scaled_error(K, K_ref, result.characteristic_length) < 1e-12
    assert scaled_error(robot.stiffness(UPS_Q, method="direct"), K_ref, result.characteristic_length) < 1e-12
    assert result.condition == pytest.approx(1.0)


@pytest.mark.parametrize("method", ["recursive", "frobenius"])
def test_formulations_needing_k0_refuse_a_chain_with_fewer_than_six_springs(tmp_path, method):
    robot = load_text(tmp_path, serial_urdf(UPS_LEG, tip=(0, 0, 0)), "ups")
    with pytest.raises(SingularityError, match="rank J_theta < 6") as info:
        robot.stiffness(UPS_Q, method=method)
    assert "nullspace" in str(info.value)


def test_a_gough_platform_of_actuator_only_legs_is_eq9_exactly(tmp_path):
    mg = _make_gough()
    root = etree.fromstring(mg.build("B"))
    block = root.find("stiffpin")
    for spring in block.findall("spring"):
        block.remove(spring)
    robot = load_text(tmp_path, etree.tostring(root).decode(), "gough_actuators_only")
    pose = [0.04, 0.01, 0.83, -0.03, 0.05, 0.15]
    result = robot.analyze(pose=pose)
    base, top = mg.leg_points("B", 0.6, 0.3, 0.8)
    T = stiffpin.spatial.transform_from_xyz_rpy(pose[:3], pose[3:])
    K9 = np.zeros((6, 6))
    for b, t in zip(base, top):
        a = T[:3, 3] + T[:3, :3] @ (t - np.array([0.0, 0.0, 0.8]))
        u = (a - b) / np.linalg.norm(a - b)
        w = np.concatenate([u, np.cross(a - T[:3, 3], u)])
        K9 += 2.0e6 * np.outer(w, w)
    assert result.rank == 6 and "nullspace" in result.method
    assert scaled_error(np.asarray(result.stiffness), K9, result.characteristic_length) < 1e-12


# -- stiffness values from 1e-2 to 1e12 in one chain -------------------------------------------

SIX_R = [
    ("j1", "revolute", (0, 0, 0.3), (0, 0, 1)),
    ("j2", "revolute", (0, 0, 0.1), (0, 1, 0)),
    ("j3", "revolute", (0.5, 0, 0), (0, 1, 0)),
    ("j4", "revolute", (0.4, 0, 0.05), (1, 0, 0)),
    ("j5", "revolute", (0.1, 0, 0), (0, 1, 0)),
    ("j6", "revolute", (0.05, 0, 0), (1, 0, 0)),
]
SIX_R_Q = {"j1": 0.3, "j2": -0.5, "j3": 1.1, "j4": 0.4, "j5": -0.7, "j6": 0.2}
SPREAD = (1e-2, 1e12, 1e4, 1e7, 1e1, 1e10)


def test_stiffnesses_from_1e_2_to_1e12_match_50_digit_arithmetic(tmp_path):
    joints = [(*j, k) for j, k in zip(SIX_R, SPREAD)]
    robot = load_text(tmp_path, serial_urdf(joints, tip=(0.1, 0.02, 0.03)), "spread")
    result = robot.analyze(SIX_R_Q)
    J_theta, K_theta, J_q = np.asarray(result.J_theta), np.asarray(result.K_theta), np.asarray(result.J_q)
    K_ref = eq2_mpmath(J_theta, K_theta, J_q)
    D = scaling(result.characteristic_length)
    assert result.rank == 6  # decided geometrically: no passive joint, six independent springs
    assert scaled_error(np.asarray(result.stiffness), K_ref, result.characteristic_length) < 1e-12
    # Principal stiffnesses from ~1e-2 to ~1e13: a float64 K holds its eigenvalues only to about
    # eps |K| absolutely, so the stiff ones are compared here and the soft ones through the
    # compliance below, which float64 keeps to full relative accuracy.
    eig_ref = eigenvalues_mpmath(K_ref, D)
    eig = np.linalg.eigvalsh(D[:, None] * np.asarray(result.stiffness) * D[None, :])
    stiff = eig_ref > 1e-10 * eig_ref[-1]
    np.testing.assert_allclose(eig[stiff], eig_ref[stiff], rtol=1e-9, atol=8 * np.finfo(float).eps * eig_ref[-1])
    assert eig_ref[-1] / eig_ref[0] > 1e14
    assert result.condition == pytest.approx(eig_ref[-1] / eig_ref[0], rel=0.05)  # an estimate: its small end is round-off limited
    with mpmath.workdps(DIGITS):
        C_mp = mp_matrix(J_theta) * mpmath.inverse(mp_matrix(K_theta)) * mp_matrix(J_theta).T
        Dinv = mpmath.diag([1 / mpmath.mpf(float(d)) for d in D])
        compliance_ref = np.sort([float(v) for v in mpmath.eigsy(Dinv * C_mp * Dinv)[0]])[::-1]  # softest first
        C_ref = np.array([[float(C_mp[i, j]) for j in range(6)] for i in range(6)])
    np.testing.assert_allclose(np.asarray(result.compliance), C_ref, rtol=1e-6, atol=1e-12 * np.abs(C_ref).max())
    # The soft principal stiffnesses, read from the compliance (scaled units, softest first).
    principal_compliance = np.linalg.eigvalsh(np.asarray(result.compliance) / D[:, None] / D[None, :])[::-1]
    soft = compliance_ref > 1e-4 * compliance_ref[0]
    assert soft.sum() >= 2
    np.testing.assert_allclose(principal_compliance[soft], compliance_ref[soft], rtol=1e-9)


def test_spread_stiffnesses_with_a_passive_joint_keep_the_rank_geometric(tmp_path):
    # A seventh, passive joint: rank 5 whatever the spring values, and eq. (2) at 50 digits agrees.
    joints = [(*j, k) for j, k in zip(SIX_R, SPREAD)] + [("p", "revolute", (0.05, 0, 0), (0, 0, 1), "passive")]
    robot = load_text(tmp_path, serial_urdf(joints, tip=(0.1, 0.02, 0.03)), "spread_passive")
    q = {**SIX_R_Q, "p": 0.6}
    result = robot.analyze(q)
    K_ref = eq2_mpmath(np.asarray(result.J_theta), np.asarray(result.K_theta), np.asarray(result.J_q))
    assert result.rank == 5 and result.free_motions.shape == (6, 1)
    assert scaled_error(np.asarray(result.stiffness), K_ref, result.characteristic_length) < 1e-12
    # The free motion is the passive joint's own twist.
    twist = np.asarray(result.J_q)[:, 0]
    free = np.asarray(result.free_motions)[:, 0]
    assert abs(abs(free @ twist) / (np.linalg.norm(free) * np.linalg.norm(twist)) - 1) < 1e-9
    # Asked for by name, each method evaluates its own formula as written: through C0 =
    # J_theta K_theta^-1 J_theta^T, which float64 holds only to about eps * condition. "auto"
    # switches to the factored null-space form where that matters (checked above at 1e-12).
    for method in ("recursive", "nullspace", "frobenius", "direct"):
        error = scaled_error(robot.stiffness(q, method=method), K_ref, result.characteristic_length)
        assert error < 1e-15 * result.condition, (method, error, result.condition)


def test_a_healthy_arm_reports_a_moderate_condition():
    result = stiffpin.load(ROOT / "models" / "planar_arm.urdf").analyze({"shoulder": 0.4, "elbow": -0.8})
    assert result.rank == 6 and 1 <= result.condition < 1e6
    assert result.extra["passive_condition"] == 1.0


# -- what is refused ----------------------------------------------------------------------------


def test_a_chain_rigid_along_some_twist_is_refused(tmp_path):
    # The planar arm without its forearm spring: two joint springs cannot give way out of the plane.
    text = (ROOT / "models" / "planar_arm.urdf").read_text()
    start, end = text.index('<spring name="forearm_flex"'), text.index("</spring>") + len("</spring>")
    robot = load_text(tmp_path, text[:start] + text[end:], "rigid")
    with pytest.raises(SingularityError, match="rigid"):
        robot.stiffness({"shoulder": 0.4})
    with pytest.raises(SingularityError, match="rigid"):
        robot.analyze({"shoulder": 0.4})


def test_an_unreachable_pose_is_refused_naming_the_leg_and_masked_in_a_batch():
    robot = stiffpin.load(ROOT / "models" / "gough_b.urdf")
    with pytest.raises(KinematicsError) as info:
        robot.stiffness(pose=[0.0, 0.0, 2.5, 0.0, 0.0, 0.0])
    assert info.value.leg in {leg.tip for leg in robot.legs} and info.value.leg in str(info.value)
    K = robot.stiffness_many(poses=[[0.0, 0.0, 0.8, 0.0, 0.0, 0.0], [0.0, 0.0, 2.5, 0.0, 0.0, 0.0]], on_failure="nan")
    assert np.all(np.isfinite(K[0])) and np.all(np.isnan(K[1]))
