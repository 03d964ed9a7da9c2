"""Serial chains read from annotated URDFs: the engine against the paper and against Pinocchio.

Each random chain is URDF text built in the test (random joint types, axes and origins, coupled
SPD 6x6 link springs at random origins, up to 5 passive joints; seeded), loaded with
``stiffpin.load``. Reference Jacobians and placements come from a Pinocchio model built here
from the same text, apart from stiffpin's compliant model.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import fmt, random_chain, random_configuration, random_spd, relative_error, subspace_distance

from stiffpin import spatial
from stiffpin import stiffness as sm
from stiffpin.exceptions import MethodError, SingularityError

MODELS = Path(__file__).resolve().parent.parent / "models"

EXACT_RTOL = 1e-8
METHODS = ("auto", *sm.EXACT_METHODS)
CHAIN_SEEDS = range(120)


def reference_model(urdf: str):
    """Pinocchio's model of the URDF as written (it ignores the <stiffpin> block)."""
    model = pin.buildModelFromXML(urdf)
    return model, model.createData()


def q_vector(model: pin.Model, values: dict) -> np.ndarray:
    q = pin.neutral(model)
    for name, value in values.items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    return q


def frame_jacobian(model, data, q, frame: str) -> np.ndarray:
    """The frame Jacobian, shape (6, nv), world-aligned axes at the frame's origin, linear first."""
    return pin.computeFrameJacobian(model, data, q, model.getFrameId(frame, pin.BODY), pin.LOCAL_WORLD_ALIGNED)


def joint_columns(model, J: np.ndarray, names) -> np.ndarray:
    J = np.reshape(J, (6, model.nv))  # Pinocchio returns shape (6,) for a model without joints
    return J[:, [model.joints[model.getJointId(n)].idx_v for n in names]]


def placement(model, data, q, frame: str) -> pin.SE3:
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId(frame, pin.BODY)]


def axes_block(R: np.ndarray) -> np.ndarray:
    B = np.zeros((6, 6))
    B[:3, :3] = B[3:, 3:] = R
    return B


def matrix_rank(K: np.ndarray, rtol: float = 1e-9) -> int:
    s = np.linalg.svd(K, compute_uv=False)
    return int(np.sum(s > rtol * s[0]))


@pytest.fixture(scope="module")
def chains(tmp_path_factory):
    """(seed, chain spec, robot, joint values) for the random chains, built once per module."""
    import stiffpin

    directory = tmp_path_factory.mktemp("chains")
    out = []
    for seed in CHAIN_SEEDS:
        rng = np.random.default_rng(seed)
        spec = random_chain(rng)
        out.append((seed, spec, stiffpin.load(spec.write(directory, f"chain{seed}.urdf")), random_configuration(rng, spec)))
    return out


# -- random chains ------------------------------------------------------------------------------


def test_random_chains_cover_the_cases_the_issue_names(chains):
    # Guard for the tests below: the random family really has 0..5 passive joints, both joint
    # types among them, and coupled link springs.
    n_passive = {len(spec.passive) for _, spec, _, _ in chains}
    assert n_passive == {0, 1, 2, 3, 4, 5}
    passive_types = {t for _, spec, _, _ in chains for n, t in zip(spec.joint_names, spec.joint_types) if n in spec.passive}
    assert passive_types == {"revolute", "prismatic"}
    K = chains[0][1].link_springs[0].stiffness
    assert np.abs(K - np.diag(np.diag(K))).max() > 0.1 * np.abs(K).max()


@pytest.mark.parametrize("index", range(len(CHAIN_SEEDS)))
def test_exact_methods_agree_and_give_symmetric_psd_stiffness(chains, index):
    _, _, robot, q = chains[index]
    K = {method: robot.stiffness(q, method=method) for method in METHODS}
    for method in METHODS:
        assert relative_error(K[method], K["direct"]) < EXACT_RTOL, method
    np.testing.assert_array_equal(K["auto"], K["auto"].T)
    eig = np.linalg.eigvalsh(K["auto"])
    assert eig[0] >= -1e-10 * eig[-1]


@pytest.mark.parametrize("index", range(len(CHAIN_SEEDS)))
def test_rank_is_6_minus_nq_and_free_motions_are_the_passive_motions(chains, index):
    # Remarks 3 and 4: rank 6 - n_q; the free twists are exactly span(J_q), J_q from Pinocchio.
    _, spec, robot, q = chains[index]
    model, data = reference_model(spec.urdf)
    J_q = joint_columns(model, frame_jacobian(model, data, q_vector(model, q), "tool"), spec.passive)
    result = robot.analyze(q)
    n_q = len(spec.passive)
    assert result.rank == 6 - n_q
    assert np.asarray(result.free_motions).shape == (6, n_q)
    assert subspace_distance(np.asarray(result.free_motions), J_q) < 1e-8
    K = np.asarray(result.stiffness)
    assert np.abs(K @ J_q).max(initial=0.0) <= 1e-8 * np.abs(K).max() * max(np.abs(J_q).max(initial=0.0), 1.0)
    assert matrix_rank(K, rtol=1e-12) >= 6 - n_q


@pytest.mark.parametrize("index", range(len(CHAIN_SEEDS)))
def test_order_of_passive_joints_does_not_matter(chains, index, tmp_path):
    # The Proposition: J_q columns (and recursion groups) in any order give the same K_C.
    import stiffpin

    seed, spec, robot, q = chains[index]
    rng = np.random.default_rng(1000 + seed)
    result = robot.analyze(q)
    J_theta, J_q, C_theta = np.asarray(result.J_theta), np.asarray(result.J_q), robot.chain().C_theta
    K = np.asarray(result.stiffness)
    n_q = J_q.shape[1]
    perm = rng.permutation(n_q)
    assert relative_error(sm.recursive(J_theta, C_theta, J_q[:, perm]), K) < EXACT_RTOL
    assert relative_error(sm.frobenius(J_theta, C_theta, J_q[:, perm]), K) < EXACT_RTOL
    if n_q >= 2:
        cut = int(rng.integers(1, n_q))
        groups = [list(perm[:cut]), list(perm[cut:])]
        assert relative_error(sm.recursive(J_theta, C_theta, J_q, groups=groups), K) < EXACT_RTOL
    # And in the file: the passive <joint> lines shuffled.
    lines = spec.urdf.splitlines()
    passive_lines = [i for i, line in enumerate(lines) if 'passive="true"' in line]
    shuffled = list(lines)
    for i, j in zip(passive_lines, rng.permutation(passive_lines)):
        shuffled[i] = lines[j]
    path = tmp_path / "shuffled.urdf"
    path.write_text("\n".join(shuffled))
    other = stiffpin.load(path)
    names_in_file = tuple(shuffled[i].split('"')[1] for i in passive_lines)
    assert other.chain().passive == names_in_file
    assert sorted(names_in_file) == sorted(spec.passive)
    assert relative_error(other.stiffness(q), K) < EXACT_RTOL


@pytest.mark.parametrize("index", range(len(CHAIN_SEEDS)))
def test_each_step_of_eq7_lowers_the_rank_by_one(chains, index):
    _, _, robot, q = chains[index]
    result = robot.analyze(q)
    J_theta, J_q, C_theta = np.asarray(result.J_theta), np.asarray(result.J_q), robot.chain().C_theta
    # Rank judged in scaled units (translations over the characteristic length), as the engine.
    D = sm.scaling(result.characteristic_length)
    K = sm.stiffness_without_passive(J_theta, C_theta)
    assert matrix_rank(D[:, None] * K * D[None, :]) == 6
    for i in range(J_q.shape[1]):
        K = sm.passive_reduction_step(K, J_q[:, i : i + 1])
        assert matrix_rank(D[:, None] * K * D[None, :]) == 5 - i
    assert relative_error(K, np.asarray(result.stiffness)) < EXACT_RTOL


def test_stiffness_many_equals_one_configuration_at_a_time(chains):
    _, spec, robot, _ = chains[5]
    rng = np.random.default_rng(55)
    Q = np.stack([robot.configuration(random_configuration(rng, spec)) for _ in range(6)])
    many = robot.stiffness_many(Q)
    for q, K in zip(Q, many):
        assert relative_error(K, robot.stiffness(q)) < 1e-12


# -- chains outside the Proposition or Remark 1 ---------------------------------------------------


def test_rank_J_theta_below_6_is_solved_by_the_nullspace_form(load_urdf):
    # Three joint springs, three passive joints, no link spring: K_C^0 does not exist.
    rng = np.random.default_rng(2)
    tested = 0
    while tested < 5:
        spec = random_chain(rng, n_passive=3, n_sprung=3, n_link_springs=0)
        if sum(t == "prismatic" for t in spec.joint_types) > 3:
            continue  # more than three prismatic joints span only three translations: rigid
        tested += 1
        robot = load_urdf(spec.urdf)
        q = random_configuration(rng, spec)
        result = robot.analyze(q)
        assert result.method == "nullspace"
        assert result.rank == 3
        assert relative_error(result.stiffness, robot.stiffness(q, method="direct")) < EXACT_RTOL
        for method in ("recursive", "frobenius"):
            with pytest.raises(SingularityError):
                robot.stiffness(q, method=method)


def test_chain_rigid_along_a_twist_raises_singularity_error(load_urdf):
    # Two joint springs and two passive joints span four twists: the stiffness is infinite along
    # the other two. Before the fix, 'auto' (nullspace) and 'direct' returned entries ~1e20.
    rng = np.random.default_rng(5)
    for _ in range(6):
        spec = random_chain(rng, n_passive=2, n_sprung=2, n_link_springs=0)
        robot = load_urdf(spec.urdf)
        q = random_configuration(rng, spec)
        for method in METHODS:
            with pytest.raises(SingularityError):
                robot.stiffness(q, method=method)


REDUNDANT_CHAIN = """<?xml version="1.0"?>
<robot name="redundant">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="tool"/>
  <joint name="slide1" type="prismatic"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.1" rpy="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="slide2" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0.2 0.1 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="turn" type="revolute"><parent link="b"/><child link="c"/>
    <origin xyz="0 0.3 0" rpy="0 0.4 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="c"/><child link="tool"/><origin xyz="0.25 0 0.1"/></joint>
  <stiffpin>
    <joint name="slide1" passive="true"/>
    {second}
    <joint name="turn" passive="true"/>
    <spring name="flex" link="b"><origin xyz="0.1 0 0" rpy="0.2 -0.1 0.3"/>
      <stiffness matrix="{matrix}"/></spring>
    <endpoint frame="tool"/>
  </stiffpin>
</robot>
"""


def test_redundant_passive_joint_gives_the_result_without_it(load_urdf):
    # slide2 slides along slide1's axis: its motion is already free. Documented result: the same
    # stiffness as with slide2 rigid; 'direct' and 'frobenius' refuse with SingularityError.
    matrix = " ".join(repr(float(v)) for v in random_spd(np.random.default_rng(0), 6, 1e4, 1e7).ravel())
    redundant = load_urdf(REDUNDANT_CHAIN.format(second='<joint name="slide2" passive="true"/>', matrix=matrix))
    without = load_urdf(REDUNDANT_CHAIN.format(second="", matrix=matrix))
    q = {"slide1": 0.1, "slide2": -0.05, "turn": 0.7}
    K = without.stiffness(q)
    for method in ("auto", "recursive", "nullspace"):
        assert relative_error(redundant.stiffness(q, method=method), K) < EXACT_RTOL
    result = redundant.analyze(q)
    assert result.rank == 4
    assert subspace_distance(np.asarray(result.free_motions), np.asarray(without.analyze(q).J_q)) < 1e-8
    for method in ("direct", "frobenius"):
        with pytest.raises(SingularityError, match="redundant passive joints"):
            redundant.stiffness(q, method=method)


# -- closed forms ---------------------------------------------------------------------------------


SIX_JOINT_SEEDS = range(5)


@pytest.mark.parametrize("seed", SIX_JOINT_SEEDS)
def test_six_joint_springs_give_salisbury_J_inv_T_K_J_inv(seed, load_urdf):
    # No passive joint, six 1-D joint springs: K_C = J^-T K_theta J^-1 (Salisbury [1]), J the
    # 6x6 frame Jacobian of the sprung joints computed here by Pinocchio.
    rng = np.random.default_rng(seed)
    while True:
        spec = random_chain(rng, n_passive=0, n_sprung=6, n_link_springs=0)
        model, data = reference_model(spec.urdf)
        values = random_configuration(rng, spec)
        J = joint_columns(model, frame_jacobian(model, data, q_vector(model, values), "tool"), list(spec.joint_springs))
        if np.linalg.cond(J) < 1e3:
            break
    K_theta = np.diag(list(spec.joint_springs.values()))
    J_inv = np.linalg.inv(J)
    expected = J_inv.T @ K_theta @ J_inv
    robot = load_urdf(spec.urdf)
    for method in METHODS:
        assert relative_error(robot.stiffness(values, method=method), expected) < EXACT_RTOL


PLANAR_2R = """<?xml version="1.0"?>
<robot name="planar_2r">
  <link name="base"/><link name="upper"/><link name="fore"/><link name="tool"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="{l1!r} 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="fore"/><child link="tool"/><origin xyz="{l2!r} 0 0"/></joint>
  <stiffpin>
    <joint name="shoulder" stiffness="{k1!r}"/>
    <joint name="elbow" stiffness="{k2!r}"/>
    <spring name="wrist" link="fore"><origin xyz="{l2!r} 0 0"/>
      <compliance diagonal="{ct!r} {ct!r} {cz!r} {cr!r} {cr!r} {crz!r}"/>
    </spring>
    <endpoint frame="tool"/>
  </stiffpin>
</robot>
"""


@pytest.mark.parametrize("q1, q2", [(0.0, 0.0), (0.4, -0.9), (2.1, 1.3), (-1.0, 0.5)])
def test_planar_2r_arm_matches_the_hand_derived_compliance(q1, q2, load_urdf):
    """Closed form of a planar 2R arm with joint springs k1, k2 [N·m/rad].

    Derivation. The tool is at x = l1 c1 + l2 c12, y = l1 s1 + l2 s12, with ci = cos qi,
    c12 = cos(q1 + q2) (same for s), and its in-plane rotation is phi = q1 + q2. Small joint
    deflections dq = (dq1, dq2) move the tool by (dx, dy, dphi) = J dq with

        J = [[-(l1 s1 + l2 s12), -l2 s12],
             [  l1 c1 + l2 c12 ,  l2 c12],
             [        1        ,    1   ]].

    Under a wrench (fx, fy, mz) the joint torques are J^T w and dq = K^-1 J^T w, K = diag(k1,
    k2), so the joints' compliance is C = J K^-1 J^T:

        C_xx = (l1 s1 + l2 s12)^2 / k1 + (l2 s12)^2 / k2
        C_xy = -(l1 s1 + l2 s12)(l1 c1 + l2 c12) / k1 - l2^2 s12 c12 / k2
        C_yy = (l1 c1 + l2 c12)^2 / k1 + (l2 c12)^2 / k2
        C_xphi = -(l1 s1 + l2 s12) / k1 - l2 s12 / k2
        C_yphi = (l1 c1 + l2 c12) / k1 + l2 c12 / k2
        C_phiphi = 1 / k1 + 1 / k2.

    Joint springs alone leave the tool rigid out of the plane, so a 6-D spring at the tool's
    point (on link fore, which carries the tool: a link spring moves its link's children; compliance diag(ct, ct, cz, cr, cr, crz) in the tool's axes) closes the chain. It sits
    at the reference point, so it adds its compliance in series, rotated into world axes by
    Rz(phi): isotropic in x-y and in rx-ry, it adds ct to C_xx and C_yy and crz to C_phiphi,
    and leaves the out-of-plane block diag(cz, cr, cr), decoupled from the plane.
    """
    l1, l2, k1, k2 = 0.6, 0.35, 2.0e4, 8.0e3
    ct, cz, cr, crz = 1.0e-8, 2.0e-8, 3.0e-7, 4.0e-7
    robot = load_urdf(PLANAR_2R.format(l1=l1, l2=l2, k1=k1, k2=k2, ct=ct, cz=cz, cr=cr, crz=crz))
    s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q1 + q2), math.cos(q1 + q2)
    a, b = l1 * s1 + l2 * s12, l1 * c1 + l2 * c12
    in_plane = np.array(
        [
            [a**2 / k1 + (l2 * s12) ** 2 / k2 + ct, -a * b / k1 - l2**2 * s12 * c12 / k2, -a / k1 - l2 * s12 / k2],
            [-a * b / k1 - l2**2 * s12 * c12 / k2, b**2 / k1 + (l2 * c12) ** 2 / k2 + ct, b / k1 + l2 * c12 / k2],
            [-a / k1 - l2 * s12 / k2, b / k1 + l2 * c12 / k2, 1 / k1 + 1 / k2 + crz],
        ]
    )
    C = np.asarray(robot.analyze({"shoulder": q1, "elbow": q2}).compliance)
    plane, out = [0, 1, 5], [2, 3, 4]
    np.testing.assert_allclose(C[np.ix_(plane, plane)], in_plane, rtol=1e-9, atol=1e-9 * np.abs(in_plane).max())
    np.testing.assert_allclose(C[np.ix_(out, out)], np.diag([cz, cr, cr]), rtol=1e-9, atol=1e-9 * cr)
    assert np.abs(C[np.ix_(plane, out)]).max() <= 1e-9 * np.abs(C).max()


def test_planar_arm_model_numbers_in_its_comment():
    # models/planar_arm.urdf, at shoulder = elbow = 0 (arm along x, joints about z): a force fy
    # across the arm in its plane bends it through fy (0.9^2/2e4 + 0.4^2/1e4) = 0.0565 mm/N from
    # the joints alone; the forearm spring at 0.2 m from the tool adds fy (1/1.5e6 + 0.2^2/5e3).
    # A vertical force fz meets only the forearm spring (the joints rotate about z).
    import stiffpin

    result = stiffpin.load(str(MODELS / "planar_arm.urdf")).analyze({"shoulder": 0.0, "elbow": 0.0})
    J_joints = np.asarray(result.J_theta)[:, :2]
    assert result.spring_labels[:2] == ("shoulder", "elbow")
    C_joints = J_joints @ np.diag([1 / 2.0e4, 1 / 1.0e4]) @ J_joints.T
    assert C_joints[1, 1] == pytest.approx(0.9**2 / 2e4 + 0.4**2 / 1e4, rel=1e-12)
    assert C_joints[1, 1] * 1e3 == pytest.approx(0.0565, rel=1e-12)  # mm per newton
    assert C_joints[2, 2] == 0.0
    spring_part = 1 / 1.5e6 + 0.2**2 / 5.0e3
    C = np.asarray(result.compliance)
    assert C[1, 1] == pytest.approx(0.9**2 / 2e4 + 0.4**2 / 1e4 + spring_part, rel=1e-9)
    assert C[2, 2] == pytest.approx(spring_part, rel=1e-9)
    text = (MODELS / "planar_arm.urdf").read_text()
    assert "dy_joint = F (0.9^2/2e4 + 0.4^2/1e4)" in text and "0.0565 mm per newton" in text
    assert spring_part * 1e3 == pytest.approx(0.0087, abs=5e-5)  # the comment's 0.0087 mm/N
    assert "dz_joint" not in text


# -- naive (ref. [14]) --------------------------------------------------------------------------


NAIVE_CHAIN = """<?xml version="1.0"?>
<robot name="pivot_on_a_spring">
  <link name="base"/><link name="arm"/><link name="tool"/>
  <joint name="pivot" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.4 -0.3 1.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="arm"/><child link="tool"/><origin xyz="0.5 0.1 -0.2" rpy="0.2 0.3 -0.5"/></joint>
  <stiffpin>
    <joint name="pivot" passive="true"/>
    <spring name="flex" link="arm"><origin xyz="{xyz}" rpy="{rpy}"/><stiffness matrix="{matrix}"/></spring>
    <endpoint frame="tool"/>
  </stiffpin>
</robot>
"""

#: Spring-frame orientations that put spring axis rx, ry or rz along the pivot's z axis.
ALIGNED = {3: "0 -1.5707963267948966 0", 4: "1.5707963267948966 0 0", 5: "0 0 0.7"}


def spring_to_tool_jacobian(urdf: str, q: dict, spring_in_arm: pin.SE3) -> np.ndarray:
    """Tool twist (world-aligned, at the tool) per deflection of the spring frame (its own axes)."""
    model, data = reference_model(urdf)
    qv = q_vector(model, q)
    S = placement(model, data, qv, "arm") * spring_in_arm
    p_tool = placement(model, data, qv, "tool").translation
    R, r = S.rotation, p_tool - S.translation
    # v_tool = R v_s + (R w_s) x r = R v_s - (r x) R w_s.
    return np.block([[R, -spatial.skew(r) @ R], [np.zeros((3, 3)), R]])


@pytest.mark.parametrize("p", sorted(ALIGNED), ids=["along-rx", "along-ry", "along-rz"])
def test_naive_is_wrong_with_coupled_spring_and_exact_with_diagonal(p, load_urdf):
    # The seed's claim about ref. [14]: one 6-D spring and a passive revolute joint along its
    # coordinate p. In the spring frame that joint is trivial (J_q = e_p), so the exact answer
    # is eq. (8) there (the Schur complement), carried to the tool; ref. [14] zeroes row and
    # column p instead, which agrees only when K_theta is diagonal.
    rng = np.random.default_rng(p)
    rpy = np.array([float(x) for x in ALIGNED[p].split()])
    spring_in_arm = pin.SE3(pin.rpy.rpyToMatrix(rpy), np.zeros(3))
    q = {"pivot": 0.8}
    J = spring_to_tool_jacobian(NAIVE_CHAIN.format(xyz="0 0 0", rpy=ALIGNED[p], matrix="1 " * 36), q, spring_in_arm)
    J_inv = np.linalg.inv(J)
    for coupled in (True, False):
        K_theta = random_spd(rng, 6, 1e3, 1e6, coupled=coupled)
        matrix = " ".join(repr(float(v)) for v in K_theta.ravel())
        robot = load_urdf(NAIVE_CHAIN.format(xyz="0 0 0", rpy=ALIGNED[p], matrix=matrix))
        schur = K_theta - np.outer(K_theta[:, p], K_theta[p, :]) / K_theta[p, p]  # eq. (8)
        exact = J_inv.T @ schur @ J_inv
        zeroed = K_theta.copy()
        zeroed[p, :] = zeroed[:, p] = 0.0
        naive_by_hand = J_inv.T @ zeroed @ J_inv
        K_exact = robot.stiffness(q)
        K_naive = robot.stiffness(q, method="naive")
        assert relative_error(K_exact, exact) < EXACT_RTOL
        assert relative_error(K_naive, naive_by_hand) < EXACT_RTOL
        if coupled:
            assert relative_error(K_naive, K_exact) > 0.05
        else:
            assert relative_error(K_naive, K_exact) < 1e-10


@pytest.mark.parametrize("xyz, rpy", [("0.05 0 0", "0 0 0"), ("0 0 0", "0.3 0 0")], ids=["offset-point", "tilted-axis"])
def test_naive_refuses_a_passive_joint_off_every_spring_coordinate(xyz, rpy, load_urdf):
    matrix = " ".join(repr(float(v)) for v in random_spd(np.random.default_rng(1), 6, 1e3, 1e6).ravel())
    robot = load_urdf(NAIVE_CHAIN.format(xyz=xyz, rpy=rpy, matrix=matrix))
    with pytest.raises(MethodError, match="pivot"):
        robot.stiffness({"pivot": 0.3}, method="naive")


# -- axes ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("index", [0, 7, 13, 21])
def test_local_axes_are_the_world_stiffness_rotated_into_the_frame(chains, index):
    # K_local = B^T K_world B, B = blockdiag(R, R), R the tool's rotation from Pinocchio.
    _, spec, robot, q = chains[index]
    model, data = reference_model(spec.urdf)
    R = placement(model, data, q_vector(model, q), "tool").rotation
    B = axes_block(R)
    K_world = robot.stiffness(q)
    expected = B.T @ K_world @ B
    assert relative_error(robot.stiffness(q, axes="local"), expected) < 1e-12
    result = robot.analyze(q, axes="local")
    assert relative_error(result.stiffness, expected) < 1e-12
    assert result.rank == 6 - len(spec.passive)
    J_q_local = B.T @ joint_columns(model, frame_jacobian(model, data, q_vector(model, q), "tool"), spec.passive)
    assert subspace_distance(np.asarray(result.free_motions), J_q_local) < 1e-8


# -- frames along the chain ---------------------------------------------------------------------


def annotation_block(spec, joints, links) -> str:
    """The <stiffpin> block of a random chain keeping only the named joints' and links' items."""
    lines = ['  <stiffpin version="1">']
    lines += [f'    <joint name="{n}" passive="true"/>' for n in spec.passive if n in joints]
    lines += [f'    <joint name="{n}" stiffness="{k!r}"/>' for n, k in spec.joint_springs.items() if n in joints]
    for sp in spec.link_springs:
        if sp.link in links:
            lines.append(
                f'    <spring name="{sp.name}" link="{sp.link}"><origin xyz="{fmt(sp.xyz)}" rpy="{fmt(sp.rpy)}"/>'
                f'<stiffness matrix="{fmt(sp.stiffness)}"/></spring>'
            )
    return "\n".join([*lines, '    <endpoint frame="tool"/>', "  </stiffpin>"])


@pytest.mark.parametrize("seed", range(10))
def test_a_frame_along_the_chain_feels_only_the_springs_and_passive_joints_before_it(seed, load_urdf):
    # The stiffness of link k is that of the chain cut after link k: what lies downstream of
    # it (joints k+1.., springs on link k and later) does not count. A link spring splits its
    # link at the spring frame and moves the link's children only, so a spring on link k itself
    # does not move link k's own frame (before issue 15 it did: the old rule), while springs on
    # the base .. link k-1 do.
    rng = np.random.default_rng(300 + seed)
    spec = random_chain(rng, n_passive=int(rng.integers(0, 4)), n_sprung=2, n_link_springs=3)
    n = len(spec.joint_types)
    k = int(rng.integers(1, n + 1))
    frame = f"link{k}"
    upstream_joints = {f"j{i}" for i in range(1, k + 1)}
    upstream_links = {"base"} | {f"link{i}" for i in range(1, k)}
    if not any(sp.link in upstream_links for sp in spec.link_springs):
        # keep K_C^0 existing: put the first spring on the link that carries link k
        carrier = "base" if k == 1 else f"link{k - 1}"
        spec = dataclasses.replace(spec, link_springs=(dataclasses.replace(spec.link_springs[0], link=carrier), *spec.link_springs[1:]))
    head = spec.urdf[: spec.urdf.index("  <stiffpin")]
    full = load_urdf(
        head + annotation_block(spec, set(spec.joint_names), {"base", "tool"} | {f"link{i}" for i in range(1, n + 1)}) + "\n</robot>\n"
    )
    cut = load_urdf(head + annotation_block(spec, upstream_joints, upstream_links) + "\n</robot>\n")
    q = random_configuration(rng, spec)
    K_full, K_cut = full.stiffness(q, frame=frame), cut.stiffness(q, frame=frame)
    assert relative_error(K_full, K_cut) < 1e-12
    result = full.analyze(q, frame=frame)
    assert result.rank == 6 - len(upstream_joints & set(spec.passive))
    assert set(full.chain(frame).passive) == upstream_joints & set(spec.passive)


# -- deflection and equilibrium (eq. (1)) --------------------------------------------------------


@pytest.mark.parametrize("index", range(0, len(CHAIN_SEEDS), 4))
def test_deflection_is_the_spring_model_in_equilibrium(chains, index):
    # Eq. (1): under a wrench F the robot resists (J_q^T F = 0), springs deflect by
    # theta = K_theta^-1 J_theta^T F and the tool moves by t = J_theta theta + J_q dq for some
    # passive motion dq. The engine's K must reproduce this: K t = F, t - J_theta theta in
    # span(J_q), and the work F.t / 2 equals the springs' energy (Clapeyron).
    seed, spec, robot, q = chains[index]
    rng = np.random.default_rng(2000 + seed)
    result = robot.analyze(q)
    W = np.asarray(result.wrench_basis)
    F = W @ rng.standard_normal(W.shape[1])
    F *= 100.0 / np.linalg.norm(F[:3] if np.linalg.norm(F[:3]) > 0 else F)
    t = result.deflection(F)
    K = np.asarray(result.stiffness)
    np.testing.assert_allclose(K @ t, F, rtol=0, atol=1e-8 * np.linalg.norm(F))
    J_theta, J_q, K_theta = np.asarray(result.J_theta), np.asarray(result.J_q), np.asarray(result.K_theta)
    theta = np.linalg.solve(K_theta, J_theta.T @ F)
    residual = t - J_theta @ theta
    if J_q.shape[1]:
        residual -= J_q @ np.linalg.lstsq(J_q, residual, rcond=None)[0]
    D = sm.scaling(result.characteristic_length)
    assert np.linalg.norm(residual / D) <= 1e-8 * np.linalg.norm(t / D)
    energies = sum(e for _, e in result.spring_deflections(F).values())
    assert energies == pytest.approx(0.5 * F @ t, rel=1e-8)
    if J_q.shape[1]:
        # A wrench along a free motion has no bounded deflection.
        with pytest.raises(SingularityError):
            result.deflection(F + 10.0 * np.linalg.norm(F) * J_q[:, 0] / np.linalg.norm(J_q[:, 0]))



def test_robot_chains_are_the_analyzed_frames_chains_and_take_the_users_q():
    """``robot.chains`` maps each analyzed frame to its Chain; ``chain.jacobians`` takes the user's q
    and equals Pinocchio's frame Jacobian of the URDF as written, column by column."""
    import pinocchio as pin

    import stiffpin

    models = Path(__file__).resolve().parent.parent / "models"
    arm = stiffpin.load(models / "planar_arm.urdf")
    assert list(arm.chains) == ["tool0"] and arm.chains["tool0"] is arm.chain()
    gough = stiffpin.load(models / "gough_b.urdf")
    assert list(gough.chains) == list(gough.platform.legs)
    chain = arm.chain()
    Q = np.random.default_rng(3).uniform(-1, 1, (4, arm.nq))
    J_theta, J_q = chain.jacobians(Q)
    data = arm.model.createData()
    fid = arm.model.getFrameId("tool0")
    for i, q in enumerate(Q):
        J = pin.computeFrameJacobian(arm.model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
        for k, name in enumerate(("shoulder", "elbow")):
            np.testing.assert_allclose(J_theta[i][:, k], J[:, arm.model.joints[arm.model.getJointId(name)].idx_v], rtol=0, atol=1e-14)
