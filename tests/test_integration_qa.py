"""Features used together, as a new user and a robotics researcher would use them (QA).

Each test combines the request's options (a tool point, a pose from a chosen reference
configuration, the tool frame's axes, compliance, the loaded mode, maps in processes,
compensation at a tool point, ``frame=`` on a parallel robot, ``on_failure``) on serial arms,
parallel robots and mechanisms with rigid twists, and checks the numbers against computations
written here:

- a tool point against the frame's result moved by an adjoint written here (``X = [[I, -(p x)],
  [0, I]]``, p = R o the lever in world axes; ``K_t = X^-T K X^-1``, ``C_t = X C X^T``), the tool
  frame's axes by ``blockdiag(R R_t, R R_t)``;
- a compliance against the inverse of the stiffness, batched calls against single ones;
- a loaded tangent compliance against central differences of the loaded deflection in the load;
- a map's points, the viewer's result, the CLI's JSON and compensation against single calls.

Bad combinations must be refused in one line, exit status 2, no traceback, never ignored.

The tests marked ``defect`` reproduce defects found by QA; they fail until the library is fixed.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

import stiffpin
from stiffpin.cli import main
from stiffpin.spatial import pose_matrix, pose_to_coordinates

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"
UR5 = MODELS / "ur5.stiffpin.xml"
GOUGH_B = MODELS / "gough_b.urdf"
PLANAR_ARM = MODELS / "planar_arm.urdf"
RPR = MODELS / "planar_3rpr.urdf"
REF = {"shoulder_lift_joint": -1.2, "elbow_joint": 1.6, "wrist_1_joint": -1.97, "wrist_2_joint": -1.5708}
REF_ARGS = [f"{k}={v}" for k, v in REF.items()]
UR5_POSE = [0.609873, 0.109150, 0.250151, 3.140796, -0.000004, -1.570796]  # the README's, reached from REF
TCP6 = [0.03, -0.02, 0.15, 0.3, -0.2, 0.5]
GOUGH_POSE = [0.03, -0.02, 0.82, 0.05, -0.03, 0.1]
RPR_POSE = [0.02, -0.01, 0.0, 0.0, 0.0, 0.1]


def _skew(p):
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


def _transfer(lever):
    """The tool point's twist from the frame origin's, for the world-axes lever p."""
    X = np.eye(6)
    X[:3, 3:] = -_skew(lever)
    return X


def _block(R):
    B = np.zeros((6, 6))
    B[:3, :3] = B[3:, 3:] = R
    return B


def _rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def _stiffness_at_tool(K, T, tcp):
    X_inv = np.linalg.inv(_transfer(T[:3, :3] @ np.asarray(tcp[:3], float)))
    return X_inv.T @ K @ X_inv


def _run(argv, capsys):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="module")
def ur5():
    return stiffpin.load(str(UR5))


@pytest.fixture(scope="module")
def gough():
    return stiffpin.load(str(GOUGH_B))


@pytest.fixture(scope="module")
def planar_arm():
    return stiffpin.load(str(PLANAR_ARM))


@pytest.fixture(scope="module")
def rpr():
    return stiffpin.load(str(RPR))


# -- what works: a serial arm at a pose from a reference, at a tool point, in its axes -----------


def test_ur5_pose_reference_tcp_local_axes_is_the_adjoint_of_the_frames_stiffness(ur5):
    """A pose solved from the README's reference, at a 6-D tool point, in the tool frame's axes:
    the frame's stiffness at the solved q moved by the adjoint written here, turned by R R_tcp."""
    q = ur5.inverse_kinematics(UR5_POSE, reference=REF)
    T = ur5.frame_placements(np.asarray(q)[None])[0]
    np.testing.assert_allclose(T[:3, 3], UR5_POSE[:3], atol=1e-6)  # the pose is the frame's, not the tool's
    K = ur5.stiffness(q)
    R = T[:3, :3] @ pose_matrix(TCP6)[:3, :3]
    expected = _block(R).T @ _stiffness_at_tool(K, T, TCP6) @ _block(R)
    got = ur5.stiffness(pose=UR5_POSE, reference=REF, tcp=TCP6, axes="local")
    assert _rel(got, expected) < 1e-10
    C = ur5.compliance(pose=UR5_POSE, reference=REF, tcp=TCP6, axes="local")
    assert _rel(C, np.linalg.inv(got)) < 1e-9


def test_ur5_batched_equals_single_with_tcp_local_and_poses_with_nan(ur5):
    """stiffness_many/compliance_many at a tool point in its axes equal the single calls; an
    unreachable pose in the batch is NaN with on_failure='nan' and leaves the others alone."""
    rng = np.random.default_rng(3)
    Q = ur5.configuration(REF)[None] + rng.uniform(-0.3, 0.3, (6, ur5.nq))
    Km = ur5.stiffness_many(Q, tcp=TCP6, axes="local")
    Ks = np.array([ur5.stiffness(q, tcp=TCP6, axes="local") for q in Q])
    assert _rel(Km, Ks) < 1e-11
    assert _rel(ur5.compliance_many(Q, tcp=TCP6, axes="local"), np.linalg.inv(Ks)) < 1e-8
    P = np.array([UR5_POSE, [5.0, 5.0, 5.0, 0.0, 0.0, 0.0], UR5_POSE])
    Kp = ur5.stiffness_many(poses=P, reference=REF, tcp=TCP6, on_failure="nan")
    single = ur5.stiffness(pose=UR5_POSE, reference=REF, tcp=TCP6)
    assert np.isnan(Kp[1]).all()
    assert _rel(Kp[0], single) < 1e-10 and _rel(Kp[2], single) < 1e-10


def test_ur5_analyze_at_tcp_deflection_is_compliance_times_wrench(ur5):
    """analyze(tcp=, wrench=) and analyze_compliance(tcp=, wrench=) give one deflection: C_tool w."""
    q = ur5.configuration(REF)
    w = np.array([10.0, -20.0, 30.0, 1.0, -2.0, 0.5])
    C = ur5.compliance(q, tcp=TCP6)
    assert _rel(ur5.analyze(q, tcp=TCP6, wrench=w).deflection(), C @ w) < 1e-9
    assert _rel(ur5.analyze_compliance(q, tcp=TCP6, wrench=w).deflection(w), C @ w) < 1e-9


def test_ur5_loaded_at_tcp_zero_load_and_small_load(ur5):
    """At zero load the tangent stiffness at the tool point is the unloaded one; under 5 N the
    loaded deflection at the tool point is C_tool w to 1 % (the load's geometric terms are small)."""
    q = ur5.configuration(REF)
    K = ur5.stiffness(q, tcp=TCP6)
    assert _rel(ur5.equilibrium(q, wrench=np.zeros(6), tcp=TCP6).tangent_stiffness, K) < 1e-7
    w = np.array([0.0, 0.0, -5.0, 0.0, 0.0, 0.0])
    d = np.asarray(ur5.equilibrium(q, wrench=w, tcp=TCP6).deflection)
    assert _rel(d, ur5.compliance(q, tcp=TCP6) @ w) < 1e-2


# -- a mechanism with rigid twists -----------------------------------------------------------------


def test_planar_arm_tcp_compliance_at_point_and_loaded_tangent_by_finite_differences(planar_arm):
    """The planar arm (rigid out of the plane): the compliance at a tool point is X C X^T, equals
    at_point's, and under load its tangent compliance is the derivative of the loaded deflection
    (central differences in the in-plane load, 1e-4)."""
    qd = {"shoulder": 0.4, "elbow": -0.8}
    tcp = [0.05, 0.0, 0.0]
    T = planar_arm.frame_placements(planar_arm.configuration(qd)[None])[0]
    X = _transfer(T[:3, :3] @ np.array(tcp))
    C_tool = planar_arm.compliance(qd, tcp=tcp)
    assert _rel(C_tool, X @ planar_arm.compliance(qd) @ X.T) < 1e-12
    w = np.array([0.0, -50.0, 0.0, 0.0, 0.0, 0.0])
    tool = planar_arm.analyze(qd, tcp=tcp, wrench=w)
    assert _rel(tool.deflection(), C_tool @ w) < 1e-9
    assert _rel(planar_arm.analyze(qd, wrench=w).at_point(tool.placement[:3, 3]).deflection(), tool.deflection()) < 1e-9
    w = np.array([30.0, -50.0, 0.0, 0.0, 0.0, 0.0])
    loaded = planar_arm.equilibrium(qd, wrench=w, tcp=tcp)
    plane, h = [0, 1, 5], 1e-3
    fd = np.zeros((6, 6))
    for i in plane:
        e = np.zeros(6)
        e[i] = h
        plus = np.asarray(planar_arm.equilibrium(qd, wrench=w + e, tcp=tcp).deflection)
        minus = np.asarray(planar_arm.equilibrium(qd, wrench=w - e, tcp=tcp).deflection)
        fd[:, i] = (plus - minus) / (2 * h)
    Ct = np.asarray(loaded.tangent_compliance)
    assert _rel(Ct[np.ix_(plane, plane)], fd[np.ix_(plane, plane)]) < 1e-4


def test_3rpr_loaded_at_tcp_in_plane_tangent_compliance_by_finite_differences(rpr):
    """A 3-RPR under a 2 kN load at a tool point: the in-plane block of the tangent compliance is
    the derivative of the loaded deflection (the out-of-plane rotation block differs by the log
    map's Jacobian at the finite rotation, O(rz), so it is not compared)."""
    tcp = [0.05, 0.01, 0.0, 0.0, 0.0, 0.3]
    T = pose_matrix(RPR_POSE)
    X = _transfer(T[:3, :3] @ np.array(tcp[:3]))
    assert _rel(rpr.compliance(pose=RPR_POSE, tcp=tcp), X @ rpr.compliance(pose=RPR_POSE) @ X.T) < 1e-10
    w = np.array([2000.0, -1000.0, 0.0, 0.0, 0.0, 30.0])
    Ct = np.asarray(rpr.equilibrium(pose=RPR_POSE, wrench=w, tcp=tcp).tangent_compliance)
    plane, h = [0, 1, 5], 0.1
    fd = np.zeros((6, 6))
    for i in plane:
        e = np.zeros(6)
        e[i] = h
        plus = np.asarray(rpr.equilibrium(pose=RPR_POSE, wrench=w + e, tcp=tcp).deflection)
        minus = np.asarray(rpr.equilibrium(pose=RPR_POSE, wrench=w - e, tcp=tcp).deflection)
        fd[:, i] = (plus - minus) / (2 * h)
    assert _rel(Ct[np.ix_(plane, plane)], fd[np.ix_(plane, plane)]) < 1e-6


# -- a parallel robot: frame=, tcp, on_failure, loaded -----------------------------------------------


def test_gough_frame_on_platform_with_tcp_equals_at_point(gough):
    """frame='leg1_head' (fixed to the platform) with a tool point in it: the platform's result
    moved to that point by at_point; the pose stays the platform's."""
    head = gough.analyze(pose=GOUGH_POSE, frame="leg1_head")
    assert _rel(head.stiffness, gough.analyze(pose=GOUGH_POSE).at_point(head.placement[:3, 3]).stiffness) < 1e-10
    Th = head.placement
    point = Th[:3, :3] @ np.array([0.0, 0.0, 0.1]) + Th[:3, 3]
    got = gough.stiffness(pose=GOUGH_POSE, frame="leg1_head", tcp=[0, 0, 0.1])
    assert _rel(got, gough.analyze(pose=GOUGH_POSE).at_point(point).stiffness) < 1e-10


def test_gough_batched_tcp_local_with_unreachable_pose(gough):
    """Poses with one unreachable in the middle, at a 6-D tool point, tool axes: NaN there, the
    single call elsewhere, and the compliance the stiffness's inverse."""
    T = pose_matrix(GOUGH_POSE)
    R = T[:3, :3] @ pose_matrix(TCP6)[:3, :3]
    K = gough.stiffness(pose=GOUGH_POSE)
    expected = _block(R).T @ _stiffness_at_tool(K, T, TCP6) @ _block(R)
    P = np.array([GOUGH_POSE, [3.0, 0, 0.8, 0, 0, 0], GOUGH_POSE])
    Km = gough.stiffness_many(poses=P, tcp=TCP6, axes="local", on_failure="nan")
    Cm = gough.compliance_many(poses=P, tcp=TCP6, axes="local", on_failure="nan")
    assert np.isnan(Km[1]).all() and np.isnan(Cm[1]).all()
    assert _rel(Km[0], expected) < 1e-10 and _rel(Km[2], expected) < 1e-10
    assert _rel(Cm[0], np.linalg.inv(expected)) < 1e-8


def test_gough_loaded_at_tcp_zero_load_linear_and_batched(gough):
    """Loaded at a tool point: zero load gives the unloaded stiffness there; 2 kN gives C_t w to
    2 %; equilibrium_many(poses=) equals equilibrium(pose=) point by point."""
    tcp = [0.02, 0.01, 0.1, 0.1, 0.2, -0.3]
    Kt = gough.stiffness(pose=GOUGH_POSE, tcp=tcp)
    assert _rel(gough.equilibrium(pose=GOUGH_POSE, wrench=np.zeros(6), tcp=tcp).tangent_stiffness, Kt) < 1e-7
    w = np.array([0.0, 0.0, -2000.0, 0.0, 0.0, 0.0])
    single = gough.equilibrium(pose=GOUGH_POSE, wrench=w, tcp=tcp)
    assert _rel(single.deflection, np.linalg.solve(Kt, w)) < 2e-2
    batch = gough.equilibrium_many(poses=np.array([[0, 0, 0.8, 0, 0, 0], GOUGH_POSE]), wrench=w, tcp=tcp)
    assert _rel(np.asarray(batch.deflections)[1], single.deflection) < 1e-8
    assert _rel(np.asarray(batch.tangent_stiffness)[1], single.tangent_stiffness) < 1e-8


def test_rigid_leg_loaded_at_tcp_tangent_compliance_by_finite_differences_and_in_a_map():
    """A parallel robot with a rigid leg (models/zoo/rigid_leg.urdf) loaded at a 6-D tool point:
    zero load gives compliance(tcp=); under load the whole tangent compliance is the derivative
    of the loaded deflection (1e-4); a loaded map in two processes gives each point's
    equilibrium(pose, tcp=) deflection."""
    from stiffpin.maps import stiffness_map

    robot = stiffpin.load(str(MODELS / "zoo" / "rigid_leg.urdf"))
    pose = pose_to_coordinates(robot.frame_placements(np.asarray(robot.reference)[None])[0])
    pose[0] += 0.01
    pose[5] += 0.05
    tcp = [0.03, 0.02, 0.0, 0.0, 0.0, 0.2]
    assert _rel(robot.equilibrium(pose=pose, wrench=np.zeros(6), tcp=tcp).tangent_compliance, robot.compliance(pose=pose, tcp=tcp)) < 1e-7
    w = np.array([50.0, -30.0, 0.0, 0.0, 0.0, 2.0])
    Ct = np.asarray(robot.equilibrium(pose=pose, wrench=w, tcp=tcp).tangent_compliance)
    h, fd = 0.01, np.zeros((6, 6))
    for i in range(6):
        e = np.zeros(6)
        e[i] = h
        plus = np.asarray(robot.equilibrium(pose=pose, wrench=w + e, tcp=tcp).deflection)
        minus = np.asarray(robot.equilibrium(pose=pose, wrench=w - e, tcp=tcp).deflection)
        fd[:, i] = (plus - minus) / (2 * h)
    assert _rel(Ct, fd) < 1e-4
    xs = pose[0] + np.linspace(-0.01, 0.01, 3)
    M = stiffness_map(robot, {"x": xs}, fixed=dict(zip(("y", "z", "roll", "pitch", "yaw"), pose[1:])), tcp=tcp, wrench=w, loaded=True, jobs=2)
    expected = [np.linalg.norm(np.asarray(robot.equilibrium(pose=[x, *pose[1:]], wrench=w, tcp=tcp).deflection)[:3]) for x in xs]
    assert _rel(np.asarray(M.metrics["loaded_deflection"]).ravel(), expected) < 1e-8


def test_gough_loaded_at_a_frame_on_the_platform_with_tcp_is_the_composed_tool_point(gough):
    """equilibrium(frame='leg1_head', tcp=t) is equilibrium(tcp=offset of leg1_head then t) in
    the platform frame: one dead load, one tool point, two ways of naming it."""
    w = np.array([100.0, -200.0, -3000.0, 10.0, 20.0, 5.0])
    head = gough.analyze(pose=GOUGH_POSE, frame="leg1_head").placement
    offset = np.linalg.inv(pose_matrix(GOUGH_POSE)) @ head @ pose_matrix([0, 0, 0.1, 0, 0, 0])
    a = gough.equilibrium(pose=GOUGH_POSE, wrench=w, frame="leg1_head", tcp=[0, 0, 0.1])
    b = gough.equilibrium(pose=GOUGH_POSE, wrench=w, tcp=offset)
    assert _rel(a.tangent_stiffness, b.tangent_stiffness) < 1e-8
    assert _rel(a.deflection, b.deflection) < 1e-8


def test_ur5_loaded_at_tcp_is_the_frame_loaded_under_the_moved_dead_wrench(ur5):
    """A dead force at the tool point acts at the frame's origin with the moment p x f, p the
    loaded lever: the frame's equilibrium under that wrench puts the frame where the tool-point
    equilibrium put it (1e-9 m)."""
    q0 = ur5.configuration(REF)
    tcp = [0.0, 0.03, 0.1, 0.0, 0.0, 0.0]
    w = np.array([20.0, 0.0, -50.0, 0.0, 0.0, 0.0])
    frame = np.asarray(ur5.equilibrium(q0, wrench=w, tcp=tcp).placement) @ np.linalg.inv(pose_matrix(tcp))
    lever = frame[:3, :3] @ np.array(tcp[:3])
    moved = np.r_[w[:3], w[3:] + np.cross(lever, w[:3])]
    np.testing.assert_allclose(np.asarray(ur5.equilibrium(q0, wrench=moved).placement)[:3, 3], frame[:3, 3], atol=1e-9)


def test_3rpr_compensate_at_tcp_meets_the_target_under_an_independent_equilibrium(rpr):
    """compensate(targets of the tool frame, tcp=) on a 3-RPR: at the returned actuator values
    the loaded tool point (equilibrium(actuators=, tcp=), recomputed) is the target (1e-8 m)."""
    tcp = [0.05, 0.01, 0.0, 0.0, 0.0, 0.3]
    target = pose_matrix(RPR_POSE) @ pose_matrix(tcp)
    w = np.array([200.0, -100.0, 0.0, 0.0, 0.0, 3.0])
    found = rpr.compensate(target[None], w[None], tcp=tcp)
    actuators = dict(zip(rpr.actuators, np.asarray(found.commands)[0]))
    placement = np.asarray(rpr.equilibrium(actuators=actuators, wrench=w, tcp=tcp).placement)
    assert np.linalg.norm(placement[:3, 3] - target[:3, 3]) < 1e-8


# -- maps, compensation, the viewer, the CLI's JSON ------------------------------------------------


@pytest.mark.slow
def test_gough_map_with_tcp_in_two_processes_equals_stiffness_many(gough, tmp_path):
    """`stiffpin map --tcp --jobs 2`: the matrices are stiffness_many(poses, tcp=) and the minimum
    translational stiffness the smallest eigenvalue of inv(C_tt) at the tool point."""
    out = tmp_path / "m.npz"
    code = main(["map", str(GOUGH_B), "--grid", "x=-0.1:0.1:4", "--grid", "y=-0.1:0.1:3", "--fixed", "z=0.8", "--tcp", "0", "0", "0.1",
                 "--jobs", "2", "--out", str(out)])
    assert code == 0
    data = np.load(out)
    P = data["poses"].reshape(-1, 6)
    Ks = gough.stiffness_many(poses=P, tcp=[0, 0, 0.1])
    assert _rel(data["stiffness"].reshape(-1, 6, 6), Ks) < 1e-10
    k_min = [np.linalg.eigvalsh(np.linalg.inv(np.linalg.inv(K)[:3, :3])).min() for K in Ks]
    assert _rel(data["min_translational"].ravel(), k_min) < 1e-8


@pytest.mark.slow
def test_ur5_loaded_map_with_tcp_gravity_jobs2_equals_equilibrium(ur5):
    """A loaded map at a tool point with gravity in two processes: each point's loaded deflection
    is |equilibrium(q, wrench, gravity, tcp).deflection[:3]|, and --jobs 1 gives the same."""
    from stiffpin.maps import stiffness_map

    grid = {"shoulder_lift_joint": np.linspace(-1.2, -0.4, 3), "elbow_joint": np.linspace(0.6, 1.4, 2)}
    w = [0.0, -20.0, 50.0, 0.0, 0.0, 0.0]
    two = stiffness_map(ur5, grid, wrench=w, loaded=True, gravity=True, tcp=[0, 0, 0.1], jobs=2)
    one = stiffness_map(ur5, grid, wrench=w, loaded=True, gravity=True, tcp=[0, 0, 0.1], jobs=1)
    d2 = np.asarray(two.metrics["loaded_deflection"]).ravel()
    np.testing.assert_allclose(d2, np.asarray(one.metrics["loaded_deflection"]).ravel(), rtol=1e-10)
    Q = np.asarray(two.configurations).reshape(-1, ur5.nq)
    expected = [np.linalg.norm(np.asarray(ur5.equilibrium(q, wrench=w, gravity=True, tcp=[0, 0, 0.1]).deflection)[:3]) for q in Q]
    assert _rel(d2, expected) < 1e-8


def test_ur5_pose_grid_map_with_reference_and_tcp(ur5):
    """A pose grid of the arm from a reference, at a tool point: stiffness_many(poses, reference, tcp)."""
    from stiffpin.maps import stiffness_map

    xs = np.linspace(0.55, 0.65, 3)
    fixed = dict(zip(("y", "z", "roll", "pitch", "yaw"), UR5_POSE[1:]))
    M = stiffness_map(ur5, {"x": xs}, fixed=fixed, reference=REF, tcp=[0, 0, 0.1])
    P = np.array([[x, *UR5_POSE[1:]] for x in xs])
    assert _rel(np.asarray(M.stiffness).reshape(-1, 6, 6), ur5.stiffness_many(poses=P, reference=REF, tcp=[0, 0, 0.1])) < 1e-10


@pytest.mark.slow
def test_five_bar_map_from_a_reference_on_the_other_elbow_in_two_processes():
    """A reference on leg 2's other elbow changes the five-bar's branch (the stiffness differs by
    7 %); a map from that reference at a tool point, in two processes, is stiffness_many(poses,
    reference=, tcp=) point by point (the workers get the reference, not the robot's default)."""
    from stiffpin.maps import stiffness_map

    robot = stiffpin.load(str(MODELS / "zoo" / "five_bar.urdf"))
    pose = [0.02, 0.31, 0, 0, 0, 0]
    robot.working_modes = {"leg2_tip": "-"}
    try:
        reference = dict(zip(robot.joint_names, np.asarray(robot.inverse_kinematics(pose))))
    finally:
        robot.working_modes = {}
    assert _rel(robot.stiffness(pose=pose, reference=reference), robot.stiffness(pose=pose)) > 1e-2
    xs = np.linspace(0.0, 0.04, 3)
    fixed = dict(y=0.31, z=0.0, roll=0.0, pitch=0.0, yaw=0.0)
    M = stiffness_map(robot, {"x": xs}, fixed=fixed, reference=reference, tcp=[0, 0.05, 0], jobs=2)
    P = np.array([[x, 0.31, 0, 0, 0, 0] for x in xs])
    assert _rel(np.asarray(M.stiffness).reshape(-1, 6, 6), robot.stiffness_many(poses=P, reference=reference, tcp=[0, 0.05, 0])) < 1e-10


def test_compensate_cli_at_tcp_from_reference_meets_targets_under_independent_equilibrium(ur5, tmp_path, capsys):
    """`stiffpin compensate --tcp --reference --wrench --gravity`: at each written command, the
    loaded equilibrium at the tool point (recomputed here) meets the target to 1e-7 m."""
    tcp = [0.0, 0.02, 0.1, 0.0, 0.2, 0.0]
    q0 = ur5.configuration(REF)
    targets = []
    for dq in (0.0, 0.05, 0.1):
        q = q0.copy()
        q[0] += dq
        targets.append(pose_to_coordinates(ur5.frame_placements(q[None])[0] @ pose_matrix(tcp)))
    path = tmp_path / "path.csv"
    path.write_text("x,y,z,roll,pitch,yaw\n" + "".join(",".join(repr(float(v)) for v in t) + "\n" for t in targets))
    w = [0, -20, 50, 0, 0, 0]
    out = tmp_path / "cmd.csv"
    code, _, err = _run(["compensate", UR5, path, "--wrench", *w, "--gravity", "--tcp", *tcp, "--reference", *REF_ARGS, "--out", out], capsys)
    assert code == 0, err
    with out.open() as f:
        rows = list(csv.DictReader(f))
    for row, target in zip(rows, targets):
        q = ur5.configuration({k: float(v) for k, v in row.items() if k in ur5.joint_names})
        placement = np.asarray(ur5.equilibrium(q, wrench=w, gravity=True, tcp=tcp).placement)
        assert np.linalg.norm(placement[:3, 3] - pose_matrix(target)[:3, 3]) < 1e-7


def test_viewer_without_controls_draws_the_tool_point_of_a_pose_from_a_reference(ur5):
    """Viewer (controls=False) at a pose from a reference with a tool point: its result is
    stiffness(pose, reference, tcp) placed at the tool point, and update(pose=) follows."""
    from stiffpin import viz

    with viz.show(ur5, pose=UR5_POSE, reference=REF, tcp=TCP6, controls=False) as viewer:
        q = ur5.inverse_kinematics(UR5_POSE, reference=REF)
        T_tool = ur5.frame_placements(np.asarray(q)[None])[0] @ pose_matrix(TCP6)
        assert _rel(viewer.result.stiffness, ur5.stiffness(pose=UR5_POSE, reference=REF, tcp=TCP6)) < 1e-10
        np.testing.assert_allclose(viewer.result.placement[:3, 3], T_tool[:3, 3], atol=1e-9)
        moved = list(UR5_POSE)
        moved[0] += 0.02
        viewer.update(pose=moved, reference=REF)
        assert _rel(viewer.result.stiffness, ur5.stiffness(pose=moved, reference=REF, tcp=TCP6)) < 1e-10


@pytest.mark.slow
def test_interactive_viewer_at_tcp_follows_set_and_its_deflection_is_the_tools(ur5):
    """The control panel's handle with a tool point: set(q=) gives stiffness(q, tcp=), and a
    wrench entered in the panel gives the readout's deflection C_tool w."""
    from stiffpin import viz

    tcp = [0.0, 0.02, 0.1, 0.0, 0.2, 0.0]
    with viz.show(ur5, ur5.configuration(REF), tcp=tcp) as viewer:
        moved = dict(REF, elbow_joint=1.4)
        viewer.set(q=moved)
        assert _rel(viewer.result.stiffness, ur5.stiffness(moved, tcp=tcp)) < 1e-10
        w = np.array([0.0, 0.0, -50.0, 0.0, 0.0, 0.0])
        viewer.set(wrench=w)
        assert _rel(viewer.readout["deflection"], ur5.compliance(moved, tcp=tcp) @ w) < 1e-9


def test_cli_json_pose_reference_tcp_local_compliance_equals_library(ur5, capsys):
    """`analyze --pose --reference --tcp (6) --axes local --compliance --json` is the library's
    compliance at the tool point in its axes."""
    code, out, err = _run(["analyze", UR5, "--pose", *UR5_POSE, "--reference", *REF_ARGS, "--tcp", *TCP6, "--axes", "local",
                           "--compliance", "--json"], capsys)
    assert code == 0, err
    got = np.array(json.loads(out)["compliance"])
    assert _rel(got, ur5.compliance(pose=UR5_POSE, reference=REF, tcp=TCP6, axes="local")) < 1e-9


# -- bad combinations: one line, exit 2, no traceback -----------------------------------------------

REFUSED = [
    ["analyze", UR5, "--pose", *UR5_POSE, "--reference", *REF_ARGS, "--loaded", "--axes", "local", "--wrench", 0, 0, -50, 0, 0, 0],
    ["analyze", UR5, "--pose", *UR5_POSE, "--reference", *REF_ARGS, "--loaded", "--method", "direct", "--wrench", 0, 0, -50, 0, 0, 0],
    ["analyze", UR5, "--q", *REF_ARGS, "--compliance", "--method", "direct"],
    ["analyze", UR5, "--q", *REF_ARGS, "--compliance", "--loaded", "--wrench", 0, 0, -1, 0, 0, 0],
    ["analyze", UR5, "--q", *REF_ARGS, "--compliance", "--gravity"],
    ["analyze", UR5, "--q", *REF_ARGS, "--gravity"],
    ["analyze", UR5, "--q", *REF_ARGS, "--actuators", "shoulder_lift_joint=1"],
    ["analyze", UR5, "--q", *REF_ARGS, "--tcp", 0, 0],
    ["analyze", UR5, "--q", *REF_ARGS, "--tcp", 0, 0, "nan"],
    ["analyze", UR5, "--pose", *UR5_POSE, "--reference", "bogus=1"],
    ["analyze", UR5, "--pose", *UR5_POSE, "--reference", "shoulder_lift_joint=abc"],
    ["analyze", UR5, "--pose", 9, 9, 9, 0, 0, 0],  # the zero reference is singular: refused, naming the fix
    ["analyze", GOUGH_B, "--pose", 0, 0, 0.8, 0, 0, 0, "--frame", "leg1_upper"],
    ["analyze", GOUGH_B, "--actuators", "leg1_act=0.02", "--pose", 0, 0, 0.8, 0, 0, 0],
    ["analyze", GOUGH_B, "--pose", 0, 0, 0.8, 0, 0, 0, "--mode", "leg9_tip=-"],
    ["map", GOUGH_B, "--grid", "x=-0.1:0.1:3", "--fixed", "z=0.8", "--frame", "leg1_head"],
    ["map", GOUGH_B, "--grid", "x=-0.1:0.1:3", "--fixed", "z=0.8", "--gravity"],
    ["map", GOUGH_B, "--grid", "x=-0.1:0.1:3", "--fixed", "z=0.8", "--mode", "leg1_tip=-"],
    ["view", UR5, "--q", *REF_ARGS, "--wrench", 0, -20, 50, 0, 0, 0, "--exaggerate", 100, "--tcp", 0, 0, 0.1, "--html", "{tmp}/v.html"],
    ["view", UR5, "--q", *REF_ARGS, "--frame", "wrist_3_link", "--html", "{tmp}/v.html"],
    ["view", UR5, "--q", *REF_ARGS, "--gravity", "--html", "{tmp}/v.html"],
    ["view", RPR, "--pose", *RPR_POSE, "--exaggerate", 50, "--html", "{tmp}/v.html"],
    ["init", "erd:ur5", "--joint-stiffness", "5e4", "--passive", "nosuch", "-o", "{tmp}/x.xml"],
    ["init", "erd:ur5", "--endpoint", "nosuch", "-o", "{tmp}/x.xml"],
]


@pytest.mark.parametrize("argv", REFUSED, ids=lambda a: " ".join(map(str, a[:1] + a[2:]))[:80])
def test_bad_combinations_are_one_line_exit_2(argv, tmp_path, capsys):
    """Each bad combination: exit status 2, one line on stderr naming the problem, no traceback."""
    code, _, err = _run([str(a).replace("{tmp}", str(tmp_path)) for a in argv], capsys)
    lines = [line for line in err.splitlines() if line.strip() and "warn" not in line.lower()]
    assert code == 2
    assert len(lines) == 1 and lines[0].startswith("stiffpin: error:"), err
    assert "Traceback" not in err


# -- defects found by QA (fail until fixed) ---------------------------------------------------------


def test_defect_stiffness_many_with_Q_refuses_a_bad_on_failure(ur5):
    """docs/request.md: on_failure is 'raise' or 'nan', "anything else is refused". A user who
    mistypes on_failure='Nan' on a batch of configurations expects a ConfigurationError, not a
    silently accepted value that would raise later, on the first failure, with the wrong policy."""
    Q = ur5.configuration(REF)[None]
    with pytest.raises(stiffpin.ConfigurationError, match="on_failure"):
        ur5.stiffness_many(Q, on_failure="Nan")
    with pytest.raises(stiffpin.ConfigurationError, match="on_failure"):
        ur5.compliance_many(Q, on_failure="bogus")


def test_defect_equilibrium_many_takes_on_failure(ur5, gough):
    """docs/request.md: every entry point of Robot and ParallelRobot takes the request's keywords,
    on_failure among them. A researcher sweeping loaded poses over a workspace expects
    equilibrium_many(poses=, on_failure='nan') to give NaN rows where a pose is unreachable, as
    stiffness_many does, instead of a TypeError."""
    w = [0.0, 0.0, -5.0, 0.0, 0.0, 0.0]
    batch = ur5.equilibrium_many(poses=np.array([UR5_POSE, [5.0, 5.0, 5.0, 0, 0, 0]]), reference=REF, wrench=w, on_failure="nan")
    assert np.isnan(np.asarray(batch.deflections)[1]).all() and np.isfinite(np.asarray(batch.deflections)[0]).all()
    batch = gough.equilibrium_many(poses=np.array([GOUGH_POSE, [3.0, 0, 0.8, 0, 0, 0]]), wrench=w, on_failure="nan")
    assert np.isnan(np.asarray(batch.deflections)[1]).all()


def test_defect_compliance_many_on_failure_nan_where_no_compliance_exists():
    """stiffpin/request.py: on_failure says what an entry point does "where a pose cannot be
    solved or a stiffness does not exist". compliance_many(..., on_failure='nan') over a batch that
    crosses a singular pose (Gough A's home, the five-bar with a free rotation) should give NaN
    there, not raise SingularityError for the whole batch."""
    gough_a = stiffpin.load(str(MODELS / "gough_a.urdf"))
    C = gough_a.compliance_many(poses=np.array([[0, 0, 0.8, 0, 0, 0], [0.02, 0.01, 0.8, 0.05, 0, 0]]), on_failure="nan")
    assert np.isnan(C[0]).all()
    five_bar = stiffpin.load(str(MODELS / "zoo" / "five_bar.urdf"))
    C = five_bar.compliance_many(poses=np.array([[0.02, 0.31, 0, 0, 0, 0]]), on_failure="nan")
    assert np.isnan(C[0]).all()


def test_defect_reference_with_q_is_refused_in_the_library(ur5):
    """docs/request.md: reference= is "the configuration poses are solved from"; an option that
    cannot apply "is never dropped silently". With q given there is no pose to solve, so
    stiffness(q, reference=...) should be refused by name, not ignored (a user who believes the
    reference changes the result gets the same matrix and no word)."""
    q = ur5.configuration(REF)
    with pytest.raises(stiffpin.ConfigurationError, match="reference"):
        ur5.stiffness(q, reference={"elbow_joint": 0.3})


@pytest.mark.parametrize("argv", [
    ["analyze", UR5, "--q", *REF_ARGS, "--reference", *REF_ARGS],
    ["analyze", UR5, "--q", *REF_ARGS, "--mode", "tool0=-+-"],
    ["view", UR5, "--q", *REF_ARGS, "--reference", "elbow_joint=0.3", "--html", "{tmp}/v.html"],
    ["map", UR5, "--grid", "shoulder_lift_joint=-1.2:-0.4:3", "--reference", *REF_ARGS],
    ["analyze", UR5, "--q", *REF_ARGS, "--loaded"],
    ["compensate", UR5, "{tmp}/q.csv", "--wrench", 0, 0, -50, 0, 0, 0, "--reference", "elbow_joint=0.3", "--out", "{tmp}/c.csv"],
], ids=["analyze --q --reference", "analyze --q --mode", "view --q --reference", "map joint grid --reference", "analyze --loaded no load",
        "compensate joint targets --reference"])
def test_defect_cli_options_that_cannot_apply_are_refused(argv, tmp_path, capsys):
    """docs/request.md: "An option that cannot apply to an entry point is refused in one line ...
    it is never dropped silently". --reference and --mode only matter for poses; with --q (or a
    joint-value map grid) they change nothing and are accepted with exit 0. `analyze --loaded`
    with neither --wrench nor --gravity solves a zero load and reports "stable along the load up
    to 1024 times it" of nothing; `view --exaggerate` without a load is refused ("needs a load"),
    and `analyze --loaded` should be refused the same way. `compensate` with a CSV of joint
    values (configurations, no pose to solve) takes --reference and ignores it."""
    (tmp_path / "q.csv").write_text(",".join(stiffpin.load(str(UR5)).joint_names) + "\n0,-1.2,1.6,-1.97,-1.5708,0\n")
    code, _, err = _run([str(a).replace("{tmp}", str(tmp_path)) for a in argv], capsys)
    assert code == 2, "accepted silently"
    assert err.strip().startswith("stiffpin: error:") and "Traceback" not in err


def test_defect_library_refusals_are_configuration_errors_not_type_errors(ur5):
    """docs/request.md: every library entry point takes the request's keywords, and one that
    cannot apply is refused with a ConfigurationError naming the option and the entry point (the
    CLI says "--method does not apply to stiffpin analyze --compliance"). compliance(method=) and
    equilibrium(axes='local') raise a bare Python TypeError instead, which is no StiffpinError."""
    q = ur5.configuration(REF)
    with pytest.raises(stiffpin.ConfigurationError, match="method"):
        ur5.compliance(q, method="direct")
    with pytest.raises(stiffpin.ConfigurationError, match="axes"):
        ur5.equilibrium(q, wrench=[0, 0, -1, 0, 0, 0], axes="local")


def test_defect_wrench_with_local_axes_is_world_aligned_as_documented(ur5):
    """docs/request.md's table: the wrench is "[N, N·m] at the point, world-aligned axes", and
    axes only chooses the axes of the result. With axes='local' analyze() instead takes the
    wrench in the frame's own axes (the deflection is solve(K_local, w)), so the same --wrench
    gives a different physical load when --axes local is added. A user expects the deflection in
    local axes to be the local image of the world-axes deflection under the same world wrench
    (or the docs to say the wrench follows --axes)."""
    q = ur5.configuration(REF)
    w = np.array([10.0, -20.0, 30.0, 1.0, -2.0, 0.5])
    T = ur5.frame_placements(q[None])[0]
    R = T[:3, :3] @ pose_matrix(TCP6)[:3, :3]
    world = ur5.analyze(q, tcp=TCP6, wrench=w).deflection()
    local = ur5.analyze(q, tcp=TCP6, wrench=w, axes="local").deflection()
    assert _rel(local, _block(R).T @ world) < 1e-9


def test_defect_viewer_show_loaded_at_a_tool_point_keeps_the_tool_point_after_update(ur5):
    """`stiffpin view --exaggerate --tcp` is refused because the deflected robot is re-solved
    with the load at the frame's origin; the library's Viewer(tcp=).show_loaded(equilibrium(...,
    tcp=)) is accepted, draws the first state at the tool point, and after update(q) silently
    re-solves the equilibrium without the tool point: the marker jumps from the tool point to the
    frame (10 cm here) and the load moves. Either the tool point is kept when the viewer follows
    a new configuration, or show_loaded refuses a viewer or result at a tool point, as the CLI does."""
    from stiffpin import viz

    tcp, w = [0.0, 0.0, 0.1], [0.0, -20.0, 50.0, 0.0, 0.0, 0.0]
    q0 = ur5.configuration(REF)
    loaded = ur5.equilibrium(q0, wrench=w, gravity=True, tcp=tcp)
    with viz.show(ur5, q0, tcp=tcp, controls=False) as viewer:
        try:
            viewer.show_loaded(loaded, exaggerate=100)
        except stiffpin.ConfigurationError:
            return  # refused, as the CLI refuses --exaggerate with --tcp: acceptable
        q2 = q0.copy()
        q2[1] += 0.1
        viewer.update(q2)
        drawn = np.asarray(viewer.exaggeration.loaded.placement)[:3, 3]
        expected = np.asarray(ur5.equilibrium(q2, wrench=w, gravity=True, tcp=tcp).placement)[:3, 3]
        np.testing.assert_allclose(drawn, expected, atol=1e-9)


def test_defect_stiffness_many_at_a_frame_without_springs_is_a_stiffpin_error(ur5):
    """stiffness(q, frame='base_link') says "chain to 'base_link' has no spring: it is rigid, its
    stiffness is infinite" (SingularityError); stiffness_many at the same frame raises NumPy's
    "ValueError: Must specify length when using variable-size data-type" from
    chain.frame_jacobians (a chain of nv = 0). A user expects the same one-line StiffpinError
    from the batched call as from the single one."""
    q = ur5.configuration(REF)
    with pytest.raises(stiffpin.SingularityError):
        ur5.stiffness(q, frame="base_link")
    with pytest.raises(stiffpin.StiffpinError, match="base_link"):
        ur5.stiffness_many(q[None], frame="base_link")


@pytest.mark.parametrize("code", [
    "robot.equilibrium(robot.configuration({}), frame='base_link', wrench=[0, 0, -1, 0, 0, 0])",
    "robot.equilibrium_many(robot.configuration({})[None], frame='base_link', wrench=[0, 0, -1, 0, 0, 0])",
])
def test_defect_loaded_at_a_frame_without_springs_is_refused_not_a_segfault(code):
    """`stiffpin analyze models/ur5.stiffpin.xml --q shoulder_lift_joint=-1.2 --frame base_link
    --loaded --wrench 0 0 -1 0 0 0` and robot.equilibrium(q, frame='base_link', ...) end the
    process with a segmentation fault (exit 139; Pinocchio on a chain with no degree of freedom).
    docs/guarantees.md: bad input is one line and exit 2, never a crash; the unloaded analyze at
    the same frame already says "chain to 'base_link' has no spring". Run in a subprocess so the
    crash fails this test instead of killing the test run."""
    import subprocess
    import sys

    script = f"import stiffpin\nrobot = stiffpin.load({str(UR5)!r})\ntry:\n    {code}\nexcept stiffpin.StiffpinError as e:\n    print('refused:', e)\n"
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, f"exit status {done.returncode}: {done.stderr[-300:]}"
    assert "refused:" in done.stdout


@pytest.mark.parametrize("command", ["analyze", "compensate"])
def test_defect_cli_loaded_at_a_frame_without_springs_exits_2(command, tmp_path):
    """The CLI form of the crash above (`analyze --loaded --frame base_link` and `compensate
    --frame base_link`): exit status 2 and one line, not 139."""
    import subprocess
    import sys

    if command == "analyze":
        argv = ["analyze", str(UR5), "--q", "shoulder_lift_joint=-1.2", "--frame", "base_link", "--loaded", "--wrench", "0", "0", "-1", "0", "0", "0"]
    else:
        (tmp_path / "q.csv").write_text(",".join(stiffpin.load(str(UR5)).joint_names) + "\n0,-1.2,1.6,-1.97,-1.5708,0\n")
        argv = ["compensate", str(UR5), str(tmp_path / "q.csv"), "--wrench", "0", "0", "-50", "0", "0", "0", "--frame", "base_link",
                "--out", str(tmp_path / "c.csv")]
    done = subprocess.run([sys.executable, "-c", "import sys; from stiffpin.cli import main; sys.exit(main(sys.argv[1:]))", *argv],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 2, f"exit status {done.returncode}"
    assert done.stderr.strip().startswith("stiffpin: error:") and "Traceback" not in done.stderr
