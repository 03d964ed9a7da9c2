"""A result never depends on the batch: ``stiffness_many(poses=P)[i] == stiffness(pose=P[i])``
to 1e-12 relative for random permutations of many poses (jumps included), on robots whose legs
have several inverse-kinematics solutions; and the reproductions of issue 14.
"""

from __future__ import annotations

import io
from contextlib import redirect_stdout

import numpy as np
import pytest
from conftest import wide_tripteron_grid

import stiffpin
from models.zoo import entries, path, rrr3, tripteron
from stiffpin.cli import main

REL = 1e-12
MULTI = ["tripteron", "five_bar", "rrr3", "prs3", "ups6_spin"]


def relative_rows(A, B):
    """Per matrix, the largest entry difference relative to the largest entry, shape (N,)."""
    return np.max(np.abs(A - B), axis=(1, 2)) / np.max(np.abs(B), axis=(1, 2))


def check_invariance(robot, poses, rng, permutations=2):
    single = np.array([robot.stiffness(pose=p) for p in poses])
    fresh = stiffpin.load(robot.path)  # nothing solved before
    for _ in range(permutations):
        perm = rng.permutation(len(poses))
        K = fresh.stiffness_many(poses=poses[perm])
        assert relative_rows(K, single[perm]).max() < REL
    # Jumps: every other pose from the far end of the batch.
    order = np.ravel(np.column_stack([np.arange(len(poses) // 2), len(poses) - 1 - np.arange(len(poses) // 2)]))
    assert relative_rows(robot.stiffness_many(poses=poses[order]), single[order]).max() < REL


@pytest.mark.parametrize("name", MULTI)
def test_a_batchs_order_does_not_change_its_matrices(name):
    rng = np.random.default_rng(1)
    robot = stiffpin.load(path(name))
    check_invariance(robot, entries()[name].samples(rng, 64)["poses"], rng)


@pytest.mark.slow
@pytest.mark.parametrize("name", MULTI)
def test_a_thousand_poses_in_any_order_give_the_single_calls_matrices(name):
    rng = np.random.default_rng(2)
    robot = stiffpin.load(path(name))
    check_invariance(robot, entries()[name].samples(rng, 1000)["poses"], rng, permutations=1)


@pytest.mark.slow
def test_a_wide_tripteron_grid_in_any_order_gives_the_single_calls_matrices(tmp_path):
    """Issue 14's grid: poses far apart, where warm starts flip elbows."""
    robot, poses = wide_tripteron_grid(tmp_path, 7)
    single = np.full((len(poses), 6, 6), np.nan)
    for i, p in enumerate(poses):
        try:
            single[i] = robot.stiffness(pose=p)
        except stiffpin.KinematicsError:
            pass  # outside the default mode's reach: the batch must say so too
    reached = np.isfinite(single).all(axis=(1, 2))
    assert reached.sum() > len(poses) // 2
    perm = np.random.default_rng(0).permutation(len(poses))
    K = robot.stiffness_many(poses=poses[perm], on_failure="nan")
    assert np.array_equal(np.isfinite(K).all(axis=(1, 2)), reached[perm])
    assert relative_rows(K[reached[perm]], single[perm][reached[perm]]).max() < REL


# -- issue 14's reproductions ----------------------------------------------------------------------


def tripteron_pair(index):
    rng = np.random.default_rng(3)
    poses = np.zeros((400, 6))
    poses[:, :3] = 0.35 + rng.uniform(-0.25, 0.25, (400, 3))
    return poses[[index - 1, index]]


def test_a_two_pose_tripteron_batch_reaches_what_each_pose_reaches():
    """Before: the second pose, warm-started from the first, wound a revolute to -18.9 rad and
    was reported unreachable; alone it solves."""
    robot = stiffpin.load(path("tripteron"))
    pair = tripteron_pair(47)
    single = np.array([stiffpin.load(path("tripteron")).stiffness(pose=p) for p in pair])
    assert relative_rows(robot.stiffness_many(poses=pair), single).max() < REL


def test_a_two_pose_tripteron_batch_keeps_each_legs_elbow(tmp_path):
    """Before (revolute limits ±20 rad): the second matrix came from another elbow, 27 % off."""
    f = tmp_path / "tripteron_wide.urdf"
    f.write_text(tripteron.build(revolute_limit=20.0))
    pair = tripteron_pair(110)
    single = np.array([stiffpin.load(f).stiffness(pose=p) for p in pair])
    assert relative_rows(stiffpin.load(f).stiffness_many(poses=pair), single).max() < REL
    robot = stiffpin.load(f)
    assert [leg.mode for leg in robot.analyze(pose=pair[1]).legs] == ["+", "+", "+"]


def test_an_angle_wound_by_a_turn_is_compared_with_its_limits_modulo_two_pi():
    """Before: a passive angle at -6.306 (= -0.023) made the pose "unreachable"."""
    robot = stiffpin.load(path("five_bar"))
    pose = [0.02, 0.31, 0, 0, 0, 0.3]
    wound = robot.configuration({"leg1_end": -2 * np.pi, "leg2_end": 2 * np.pi})
    K = robot.stiffness(pose=pose, reference=wound)
    assert relative_rows(K[None], robot.stiffness(pose=pose)[None])[0] < REL
    q = robot.inverse_kinematics(pose, reference=wound)
    lower, upper = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    assert np.all((q >= lower - 1e-9) & (q <= upper + 1e-9))


def test_links_named_like_their_joints_keep_each_legs_own_model():
    """Before: the legs' models fell back to the whole robot and the IK reported success for an
    unclosed robot; analyze(pose=) reported the home pose."""
    shared, plain = stiffpin.load(path("names_shared")), stiffpin.load(path("rrr3"))
    assert [leg.chain.model.nq for leg in shared.legs] == [leg.chain.model.nq for leg in plain.legs]
    poses = rrr3.samples(np.random.default_rng(4), 5)["poses"]
    for pose in poses:
        q = shared.inverse_kinematics(pose)
        assert shared.closure_residual(q) < 1e-10
        result = shared.analyze(pose=pose)
        assert np.allclose(result.extra["pose"], pose, atol=1e-10)
        assert relative_rows(result.stiffness[None], plain.stiffness(pose=pose)[None])[0] < 1e-10
    assert relative_rows(shared.stiffness_many(poses=poses), plain.stiffness_many(poses=poses)).max() < 1e-10


@pytest.mark.parametrize("name", ["sps_tripod", "ups6_spin"])
def test_legs_with_a_self_motion_solve_batched_and_alone(name):
    """Before: a bare numpy LinAlgError from the batched IK (S-P-S legs)."""
    robot = stiffpin.load(path(name))
    height = entries()[name].KNOWN["height"]
    poses = np.zeros((5, 6))
    poses[:, 0] = np.linspace(-0.05, 0.05, 5)
    poses[:, 2] = height
    single = np.array([robot.stiffness(pose=p) for p in poses])
    assert relative_rows(robot.stiffness_many(poses=poses), single).max() < REL
    with pytest.raises(stiffpin.KinematicsError):  # a pose out of reach: our error, never numpy's
        robot.stiffness_many(poses=[[0, 0, 3 * height, 0, 0, 0]])


def test_the_tripod_map_of_issue_14_runs(tmp_path):
    out = io.StringIO()
    with redirect_stdout(out):
        code = main(["map", str(path("sps_tripod")), "--grid", "x=-0.05:0.05:5", "--fixed", "z=0.6", "--out", str(tmp_path / "m.npz")])
    assert code == 0
    data = np.load(tmp_path / "m.npz")
    robot = stiffpin.load(path("sps_tripod"))
    K = data["stiffness"].reshape(-1, 6, 6)
    expected = np.array([robot.stiffness(pose=[x, 0, 0.6, 0, 0, 0]) for x in np.linspace(-0.05, 0.05, 5)])
    assert relative_rows(K, expected).max() < REL


def test_an_unclosed_configuration_is_refused_on_every_path():
    robot = stiffpin.load(path("rrr3"))
    q = robot.configuration({"leg1_act": 0.1})
    with pytest.raises(stiffpin.ConfigurationError, match="does not close"):
        robot.stiffness(q)
    with pytest.raises(stiffpin.ConfigurationError, match="does not close"):
        robot.stiffness_many(q[None])
    with pytest.raises(stiffpin.ConfigurationError, match="does not close"):
        robot.analyze(q=q)


# -- serial robots take poses ----------------------------------------------------------------------


def test_a_serial_robot_takes_poses_with_the_same_invariance():
    import pinocchio as pin

    robot = stiffpin.load(stiffpin_root() / "models" / "planar_arm.urdf")
    rng = np.random.default_rng(9)
    Q = rng.uniform(0.2, 1.2, (40, robot.nq))
    data = robot.model.createData()
    fid = robot.model.getFrameId(robot.endpoint)
    poses = []
    for q in Q:
        pin.framesForwardKinematics(robot.model, data, q)
        poses.append(data.oMf[fid].homogeneous.copy())
    poses = np.array(poses)
    K_q = robot.stiffness_many(Q)
    single = np.array([robot.stiffness(pose=T) for T in poses])
    assert relative_rows(single, K_q).max() < 1e-10
    perm = rng.permutation(len(poses))
    assert relative_rows(robot.stiffness_many(poses=poses[perm]), single[perm]).max() < REL
    out = io.StringIO()
    xyz, rpy = poses[0][:3, 3], stiffpin.spatial.matrix_to_rpy(poses[0][:3, :3])
    with redirect_stdout(out):
        assert main(["analyze", str(stiffpin_root() / "models" / "planar_arm.urdf"), "--pose", *map(str, [*xyz, *rpy])]) == 0


def stiffpin_root():
    from pathlib import Path

    return Path(__file__).resolve().parent.parent


def test_a_serial_robots_pose_map_equals_its_single_calls(tmp_path):
    arm = stiffpin_root() / "models" / "planar_arm.urdf"
    out = io.StringIO()
    with redirect_stdout(out):
        assert main(["map", str(arm), "--grid", "x=0.6:0.8:5", "--fixed", "y=0.3", "--out", str(tmp_path / "arm.npz")]) == 0
    data = np.load(tmp_path / "arm.npz")
    robot = stiffpin.load(arm)
    home = stiffpin.maps.home_pose(robot)
    reached = 0
    for x, K in zip(np.linspace(0.6, 0.8, 5), data["stiffness"]):
        pose = [x, 0.3, *home[2:]]
        try:
            expected = robot.stiffness(pose=pose)
        except stiffpin.KinematicsError:
            assert np.isnan(K).all()
            continue
        reached += 1
        assert relative_rows(K[None], expected[None])[0] < REL
    assert reached


def test_a_chosen_mode_reaches_the_maps_workers(tmp_path):
    urdf = str(path("five_bar"))
    grid = ["--grid", "x=-0.03:0.03:4", "--fixed", "y=0.32"]
    for jobs in ("1", "2"):
        with redirect_stdout(io.StringIO()):
            assert main(["map", urdf, *grid, "--mode", "leg2_tip=-", "--jobs", jobs, "--chunk-size", "2", "--out", str(tmp_path / f"m{jobs}.npz")]) == 0
    robot = stiffpin.load(urdf)
    robot.working_modes = {"leg2_tip": "-"}
    expected = np.array([robot.stiffness(pose=[x, 0.32, 0, 0, 0, 0]) for x in np.linspace(-0.03, 0.03, 4)])
    for jobs in ("1", "2"):
        assert relative_rows(np.load(tmp_path / f"m{jobs}.npz")["stiffness"], expected).max() < REL
