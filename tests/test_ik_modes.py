"""Working modes: each mode of a five-bar and a 3-RRR against a closed-form leg IK written here,
mode selection (file, API, CLI), the uniqueness of a solution within a mode, rigid joints.

The closed forms are the planar two-link inverse kinematics (law of cosines, Craig, *Introduction
to Robotics*, §4.4), written out below; they share nothing with the solver.
"""

from __future__ import annotations

import io
import json
from contextlib import redirect_stdout

import numpy as np
import pinocchio as pin
import pytest

import stiffpin
from models.zoo import five_bar, path, rigid_leg
from stiffpin.cli import main

REL = 1e-10


def two_link(base, target, l1, l2, elbow):
    """Absolute first-link angle and elbow angle of a planar 2R arm (elbow sign ``elbow``)."""
    dx, dy = target[0] - base[0], target[1] - base[1]
    c = (dx * dx + dy * dy - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    beta = elbow * np.arccos(c)
    return np.arctan2(dy, dx) - np.arctan2(l2 * np.sin(beta), l1 + l2 * np.cos(beta)), beta


def wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def planar_q(robot, legs, pose, elbows):
    """The closed configuration of a planar 3-joint-per-leg robot at ``pose`` (x, y, yaw).

    legs: per leg (prefix, base (x, y), platform joint in the platform frame (x, y), l1, l2,
    home elbow sign, the platform joint at the URDF's zero (x, y)); elbows: per leg, +1 (its home elbow) or -1 (the other one).
    """
    x, y, phi = pose
    c, s = np.cos(phi), np.sin(phi)
    q = {}
    for (prefix, base, attach, l1, l2, home_elbow, home), flip in zip(legs, elbows):
        target = (x + c * attach[0] - s * attach[1], y + s * attach[0] + c * attach[1])
        a_home, b_home = two_link(base, home, l1, l2, home_elbow)
        a, b = two_link(base, target, l1, l2, home_elbow * flip)
        q[f"{prefix}_act"] = wrap(a - a_home)
        q[f"{prefix}_elbow"] = wrap(b - b_home)
        q[f"{prefix}_end"] = wrap(phi - (a - a_home) - (b - b_home))
    return q


HOME_FIVE_BAR = (0.0, 0.3)


def five_bar_legs():
    # The five-bar's legs meet at the platform point itself (no attachment offset), (0, 0.3) at home.
    return [(f"leg{k + 1}", base, (0.0, 0.0), 0.2, 0.25, elbow, HOME_FIVE_BAR) for k, (base, elbow) in enumerate(zip(((-0.1, 0.0), (0.1, 0.0)), (-1, 1)))]


def rrr3_legs():
    legs = []
    for k, angle in enumerate(np.deg2rad([90.0, 210.0, 330.0])):
        attach = (0.1 * np.cos(angle), 0.1 * np.sin(angle))
        legs.append((f"leg{k + 1}", (0.5 * np.cos(angle), 0.5 * np.sin(angle)), attach, 0.3, 0.3, 1, attach))
    return legs


def relative(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


def five_bar_q(robot, point, phi, elbows):
    return planar_q(robot, five_bar_legs(), (point[0], point[1], phi), elbows)


@pytest.mark.parametrize("elbows", [(1, 1), (-1, 1), (1, -1), (-1, -1)])
def test_each_five_bar_mode_gives_the_closed_form_solutions_stiffness(elbows):
    robot = stiffpin.load(path("five_bar"))
    robot.working_modes = {f"leg{k + 1}_tip": "+" if e > 0 else "-" for k, e in enumerate(elbows)}
    rng = np.random.default_rng(14)
    for _ in range(5):
        point = np.array(HOME_FIVE_BAR) + rng.uniform(-0.05, 0.05, 2)
        phi = rng.uniform(-1, 1)
        q = five_bar_q(robot, point, phi, elbows)
        expected = robot.analyze(q=q).stiffness
        pose = [point[0], point[1], 0, 0, 0, phi]
        assert relative(robot.stiffness(pose=pose), expected) < REL
        result = robot.analyze(pose=pose)
        assert relative(result.stiffness, expected) < REL
        assert [leg.mode for leg in result.legs] == ["+" if e > 0 else "-" for e in elbows]
        got = robot.inverse_kinematics(pose)
        for name, value in q.items():
            assert wrap(got[robot.spaces.user_index(name)] - value) == pytest.approx(0.0, abs=1e-9)


def test_a_requested_five_bar_mode_change_gives_the_other_elbows_stiffness():
    robot = stiffpin.load(path("five_bar"))
    pose = [0.03, 0.33, 0, 0, 0, 0.2]
    default = robot.stiffness(pose=pose)
    robot.working_modes = {"leg2_tip": "-"}
    flipped = robot.stiffness(pose=pose)
    other = robot.analyze(q=five_bar_q(robot, (0.03, 0.33), 0.2, (1, -1))).stiffness
    assert relative(flipped, other) < REL
    assert relative(default, other) > 1e-3  # the two elbows really differ


@pytest.mark.parametrize("elbows", [(1, 1, 1), (-1, 1, 1), (1, -1, -1), (-1, -1, -1)])
def test_each_3rrr_mode_gives_the_closed_form_solutions_stiffness(elbows):
    robot = stiffpin.load(path("rrr3"))
    robot.working_modes = {f"leg{k + 1}_tip": "+" if e > 0 else "-" for k, e in enumerate(elbows)}
    rng = np.random.default_rng(3)
    for _ in range(4):
        x, y = rng.uniform(-0.04, 0.04, 2)
        phi = rng.uniform(-0.3, 0.3)
        q = planar_q(robot, rrr3_legs(), (x, y, phi), elbows)
        expected = robot.analyze(q=q).stiffness
        batch = robot.stiffness_many(poses=[[x, y, 0, 0, 0, phi], [0.0, 0.0, 0, 0, 0, 0.0]])
        assert relative(robot.stiffness(pose=[x, y, 0, 0, 0, phi]), expected) < REL
        assert relative(batch[0], expected) < REL


def test_the_mode_is_read_from_the_file_and_reported(tmp_path):
    text = path("five_bar").read_text().replace('<leg tip="leg1_tip"/>', '<leg tip="leg1_tip" mode="-"/>')
    f = tmp_path / "five_bar_flipped.urdf"
    f.write_text(text)
    robot = stiffpin.load(f)
    assert robot.working_modes == {"leg1_tip": "-"}
    pose = [0.01, 0.31, 0, 0, 0, 0.0]
    expected = robot.analyze(q=five_bar_q(robot, (0.01, 0.31), 0.0, (-1, 1))).stiffness
    assert relative(robot.stiffness(pose=pose), expected) < REL
    out = io.StringIO()
    with redirect_stdout(out):
        assert main(["analyze", str(f), "--pose", "0.01", "0.31", "0", "0", "0", "0", "--json"]) == 0
    assert [leg["mode"] for leg in json.loads(out.getvalue())["legs"]] == ["-", "+"]
    out = io.StringIO()
    with redirect_stdout(out):
        assert main(["analyze", str(path("five_bar")), "--pose", "0.01", "0.31", "0", "0", "0", "0", "--mode", "leg2_tip=-"]) == 0
    assert "leg2_tip: rank 4, mode -," in out.getvalue()


def test_a_bad_mode_is_one_clear_error(tmp_path, capsys):
    robot = stiffpin.load(path("five_bar"))
    with pytest.raises(stiffpin.ConfigurationError, match="leg 'leg1_tip'.*mode '\\+\\+'"):
        robot.working_modes = {"leg1_tip": "++"}
    with pytest.raises(stiffpin.StiffpinError, match="leg9"):
        robot.working_modes = {"leg9_tip": "+"}
    text = path("five_bar").read_text().replace('<leg tip="leg1_tip"/>', '<leg tip="leg1_tip" mode="up"/>')
    f = tmp_path / "bad.urdf"
    f.write_text(text)
    with pytest.raises(stiffpin.AnnotationError, match="mode='up'"):
        stiffpin.load(f)
    assert main(["analyze", str(path("five_bar")), "--pose", "0", "0.3", "0", "0", "0", "0", "--mode", "leg1_tip=x"]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_an_unreachable_pose_names_the_leg_or_gives_nan():
    robot = stiffpin.load(path("five_bar"))
    far = [0.0, 0.6, 0, 0, 0, 0]  # beyond both legs' reach (0.45 m)
    with pytest.raises(stiffpin.KinematicsError) as info:
        robot.stiffness(pose=far)
    assert info.value.leg in ("leg1_tip", "leg2_tip") and info.value.leg in str(info.value)
    K = robot.stiffness_many(poses=[far, [0.0, 0.3, 0, 0, 0, 0]], on_failure="nan")
    assert np.isnan(K[0]).all() and np.isfinite(K[1]).all()


# -- rigid joints ----------------------------------------------------------------------------------


def rigid_leg_q(pose):
    """The closed configuration of the rigid_leg entry, the knee at 0 (closed form written here)."""
    x, y, phi = pose
    c, s = np.cos(phi), np.sin(phi)
    q = {}
    for k, (a, b) in enumerate(zip(np.deg2rad([90.0, 210.0, 330.0]), np.deg2rad([130.0, 250.0, 10.0]))):
        base = 0.5 * np.array([np.cos(a), np.sin(a)])
        attach = 0.15 * np.array([np.cos(b), np.sin(b)])
        target = np.array([x + c * attach[0] - s * attach[1], y + s * attach[0] + c * attach[1]])

        def heading_length(point, base=base, k=k):
            D = point - base
            if k:
                return np.arctan2(D[1], D[0]), np.linalg.norm(D)
            d, bend = 0.1, 0.3  # leg 1: d u(psi) + L u(psi + bend) = D
            L = -d * np.cos(bend) + np.sqrt(D @ D - (d * np.sin(bend)) ** 2)
            return np.arctan2(D[1], D[0]) - np.arctan2(L * np.sin(bend), d + L * np.cos(bend)), L

        h0, l0 = heading_length(attach)
        h, length = heading_length(target)
        q[f"leg{k + 1}_base"] = h - h0
        q[f"leg{k + 1}_act"] = length - l0
        q[f"leg{k + 1}_end"] = phi - (h - h0)
    return q


def test_a_rigid_joint_never_moves_and_the_pose_gives_analyze_at_the_written_configuration():
    robot = stiffpin.load(path("rigid_leg"))
    knee = robot.spaces.user_index(rigid_leg.KNOWN["knee"])
    assert relative(robot.stiffness(pose=[0, 0, 0, 0, 0, 0]), robot.analyze(q=None).stiffness) < 1e-12
    rng = np.random.default_rng(5)
    poses = rigid_leg.samples(rng, 6)["poses"]
    K = robot.stiffness_many(poses=poses)
    for pose, K_batch in zip(poses, K):
        q = robot.inverse_kinematics(pose)
        assert q[knee] == 0.0
        expected = robot.analyze(q=rigid_leg_q((pose[0], pose[1], pose[5]))).stiffness
        assert relative(robot.stiffness(pose=pose), expected) < REL
        assert relative(K_batch, expected) < REL


def test_a_rigid_joint_keeps_the_seeds_value():
    robot = stiffpin.load(path("rigid_leg"))
    seed = robot.configuration({"leg1_knee": 0.02})
    q = robot.inverse_kinematics([0.01, 0.0, 0, 0, 0, 0.05], reference=seed)
    assert q[robot.spaces.user_index("leg1_knee")] == 0.02
    assert robot.closure_residual(q) < 1e-10


# -- a mode's solution is unique -----------------------------------------------------------------


def all_solutions(robot, leg, branch, pose, rng, starts=300):
    """Every solution of one leg at ``pose`` found by plain damped Newton (written here) from
    random starts, its revolute angles wrapped to [-pi, pi); shape (k, n)."""
    chain = leg.chain
    model, data, fid = chain.model, chain.model.createData(), chain.frame_id
    T = pin.SE3(stiffpin.spatial.pose_matrix(pose))
    found = []
    for _ in range(starts):
        q = branch.reference_q.copy()
        q[branch.solve_q] = rng.uniform(-np.pi, np.pi, branch.solve_q.size) * np.where(branch.revolute, 1.0, 0.1)
        for _ in range(200):
            pin.framesForwardKinematics(model, data, q)
            err = pin.log6(data.oMf[fid].actInv(T)).vector
            if np.linalg.norm(err) < 1e-12:
                break
            J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL)[:, branch.solve_v]
            q[branch.solve_q] += np.linalg.lstsq(J, err, rcond=None)[0].clip(-0.3, 0.3)
        else:
            continue
        v = q[branch.solve_q].copy()
        v[branch.revolute] = wrap(v[branch.revolute])
        if not any(np.allclose(v, f, atol=1e-7) for f in found):
            found.append(v)
            yield q.copy()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["five_bar", "rrr3", "tripteron", "prs3", "ups6_spin", "sps_tripod"])
def test_distinct_solutions_of_a_leg_are_in_distinct_modes(name):
    """The definition's promise: two different solutions of a leg (angles modulo 2π) never share
    a mode, so any way of finding a mode's solution finds the same one."""
    from models.zoo import entries

    robot = stiffpin.load(path(name))
    rng = np.random.default_rng(7)
    pose = entries()[name].samples(rng, 1)["poses"][0]
    scale = stiffpin.stiffness.scaling(robot.characteristic_length)
    reference = robot.spaces.compliant_rest.copy()
    several = 0
    for leg, (branch, _) in zip(robot.legs, robot.ik.branches(reference)):
        modes = []
        for q in all_solutions(robot, leg, branch, pose, rng, starts=80):
            data = leg.chain.model.createData()
            J = pin.computeFrameJacobian(leg.chain.model, data, q, leg.chain.frame_id, pin.LOCAL_WORLD_ALIGNED)[:, branch.solve_v]
            modes.append(tuple(branch.signs(q[None], (J / scale[:, None])[None])[0]))
        assert len(modes) == len(set(modes)), f"{leg.tip}: {modes}"
        several += len(modes) > 1
    assert several  # the robot does have legs with several solutions


def test_continuous_leg_joints_solve_like_revolutes_without_limits(tmp_path):
    """Passive leg joints may be continuous (no limits to invent): same stiffness as the ±π revolutes."""
    text = path("five_bar").read_text()
    for joint in ("leg1_end", "leg2_elbow"):
        text = text.replace(f'<joint name="{joint}" type="revolute">', f'<joint name="{joint}" type="continuous">')
    f = tmp_path / "five_bar_continuous.urdf"
    f.write_text(text)
    plain, continuous = stiffpin.load(path("five_bar")), stiffpin.load(f)
    assert continuous.nq == plain.nq + 2
    poses = five_bar.samples(np.random.default_rng(8), 20)["poses"]
    K = continuous.stiffness_many(poses=poses)
    assert np.max(np.abs(K - plain.stiffness_many(poses=poses))) < 1e-12 * np.max(np.abs(K))
    for mode in ("+", "-"):
        plain.working_modes = continuous.working_modes = {"leg2_tip": mode}
        a, b = continuous.analyze(pose=poses[0]), plain.analyze(pose=poses[0])
        assert relative(a.stiffness, b.stiffness) < 1e-12
        assert a.legs[1].q == pytest.approx(b.legs[1].q, abs=1e-12)
        assert continuous.closure_residual(continuous.inverse_kinematics(poses[0])) < 1e-12
