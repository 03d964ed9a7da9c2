"""The reference configuration of poses (issue 26): where the working modes are read.

``robot.reference`` (a q, set from a mapping or a q), ``reference=`` on every entry point,
``<reference>`` in the annotations, ``--reference`` on the commands that take poses, and
``stiffpin init`` writing one. The oracle of the pose results is the same robot analyzed at the
configuration given as q (the README's UR5 configuration), and for the parallel robot the same
mechanism written with another zero (the zoo's tripteron, bent at its zero).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import stiffpin
from stiffpin import maps
from stiffpin.cli import main
from stiffpin.exceptions import AnnotationError, ConfigurationError, NameNotFound

ROOT = Path(__file__).resolve().parents[1]
UR5 = ROOT / "models" / "ur5.stiffpin.xml"
#: The README's UR5 configuration (README "More to paste") and its endpoint pose as the README
#: prints it (6 decimals).
README_Q = {"shoulder_lift_joint": -1.2, "elbow_joint": 1.6, "wrist_1_joint": -1.97, "wrist_2_joint": -1.5708}
README_POSE = [0.609873, 0.109150, 0.250151, 3.140796, -0.000004, -1.570796]
REFERENCE_ARGS = [f"{k}={v!r}" for k, v in README_Q.items()]
#: Relative agreement of a matrix found through a pose with the one at its configuration.
RTOL = 1e-9


def _relative(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(b)))


@pytest.fixture(scope="module")
def ur5():
    return stiffpin.load(UR5)


@pytest.fixture(scope="module")
def readme(ur5):
    """The README's result (at its configuration) and its endpoint pose at full precision."""
    result = ur5.analyze(README_Q)
    return result, stiffpin.spatial.pose_to_coordinates(np.asarray(result.placement))


def _ur5_with_reference(tmp_path, body: str) -> Path:
    """models/ur5.stiffpin.xml with ``body`` added to its <stiffpin> block."""
    path = tmp_path / "ur5_ref.stiffpin.xml"
    path.write_text(UR5.read_text().replace("</stiffpin>", body + "\n</stiffpin>"))
    return path


# -- robot.reference and reference= --------------------------------------------------------------


def test_the_reference_is_a_q_set_from_a_mapping_or_a_q_and_checked(ur5):
    robot = stiffpin.load(UR5)
    np.testing.assert_array_equal(robot.reference, robot.neutral())
    robot.reference = README_Q
    np.testing.assert_array_equal(robot.reference, robot.configuration(README_Q))
    robot.reference = np.zeros(robot.nq)
    np.testing.assert_array_equal(robot.reference, np.zeros(robot.nq))
    with pytest.raises(NameNotFound, match="reference configuration.*unknown joint 'elbow'"):
        robot.reference = {"elbow": 1.0}
    with pytest.raises(ConfigurationError, match="reference configuration.*shape"):
        robot.reference = np.zeros(3)
    robot.reference = {"elbow_joint": 4.0}  # limits ±π: an angle is taken modulo 2π into them
    assert robot.reference[2] == pytest.approx(4.0 - 2 * np.pi, abs=1e-15)
    np.testing.assert_array_equal(robot.reference, robot.configuration({"elbow_joint": 4.0}))
    gough = stiffpin.load(ROOT / "models" / "gough_b.urdf")
    with pytest.raises(ConfigurationError, match="reference configuration.*leg1_act.*outside its limits"):
        gough.reference = {"leg1_act": 1.0}  # a 0.4 m stroke
    np.testing.assert_array_equal(gough.reference, gough.neutral())  # a refused value leaves it unchanged
    robot.reference[1] = 5.0  # a copy: the robot's own is not changed through it
    assert robot.reference[1] == 0.0


def test_seed_is_gone_from_the_api(ur5, readme):
    with pytest.raises(TypeError, match="seed"):
        ur5.stiffness(pose=readme[1], seed=README_Q)
    with pytest.raises(TypeError, match="seed"):
        ur5.inverse_kinematics(readme[1], seed=README_Q)


def test_readme_pose_from_its_configuration_as_reference_gives_the_readme_matrix(ur5, readme):
    """The done-when of issue 26, library side: the pose at full precision gives the README's
    matrix to 1e-9; its 6-decimal rounding moves the configuration by ~1e-6, and so the matrix
    (measured 1e-6 relative): it equals the analysis at the configuration its IK returns.
    """
    result, pose = readme
    K = np.asarray(result.stiffness)
    assert _relative(ur5.stiffness(pose=pose, reference=README_Q), K) < RTOL
    assert _relative(ur5.stiffness_many(poses=pose[None], reference=README_Q)[0], K) < RTOL
    assert _relative(ur5.analyze(pose=pose, reference=README_Q).stiffness, K) < RTOL
    # Any configuration on the branch is as good a reference.
    near = {**README_Q, "elbow_joint": 1.2, "wrist_1_joint": -1.5, "shoulder_pan_joint": 0.3}
    assert _relative(ur5.stiffness(pose=pose, reference=near), K) < RTOL
    q_rounded = ur5.inverse_kinematics(README_POSE, reference=README_Q)
    assert _relative(ur5.stiffness(pose=README_POSE, reference=README_Q), ur5.analyze(q_rounded).stiffness) < RTOL
    assert _relative(ur5.stiffness(pose=README_POSE, reference=README_Q), K) < 1e-5


def test_readme_pose_from_the_cli_and_a_map(readme, tmp_path, capsys):
    result, pose = readme
    K = np.asarray(result.stiffness)
    pose_args = [np.format_float_positional(x) for x in pose]  # argparse reads -3.7e-06 as an option
    assert main(["analyze", str(UR5), "--pose", *pose_args, "--reference", *REFERENCE_ARGS, "--json"]) == 0
    assert _relative(json.loads(capsys.readouterr().out)["stiffness"], K) < RTOL
    # A map of poses: the README's pose and three more around it, every one reachable.
    names = ("x", "y", "z", "roll", "pitch", "yaw")
    out = tmp_path / "map.npz"
    text = np.format_float_positional
    grid = [f"x={text(pose[0])}:{text(pose[0] + 0.02)}:2", f"z={text(pose[2])}:{text(pose[2] + 0.02)}:2"]
    fixed = [f"{n}={text(v)}" for n, v in zip(names, pose) if n not in ("x", "z")]
    argv = ["map", str(UR5), *sum((["--grid", g] for g in grid), []), "--fixed", *fixed, "--reference", *REFERENCE_ARGS, "--out", str(out), "--quiet"]
    assert main(argv) == 0
    with np.load(out) as data:
        stiffness, status = data["stiffness"], data["status"]
    assert (status == 0).all()
    assert _relative(stiffness[0, 0], K) < RTOL
    # The library's map, with the reference on the robot this time.
    robot = stiffpin.load(UR5)
    robot.reference = README_Q
    m = maps.stiffness_map(robot, {"x": [pose[0]]}, fixed=dict(zip(names[1:], pose[1:])))
    assert _relative(m.stiffness[0], K) < RTOL


# -- <reference> in the annotations ---------------------------------------------------------------


def test_the_annotations_reference_is_the_robots_default(tmp_path, readme):
    body = "  <reference>\n" + "".join(f'    <joint name="{k}" value="{v}"/>\n' for k, v in README_Q.items()) + "  </reference>"
    robot = stiffpin.load(_ur5_with_reference(tmp_path, body))
    np.testing.assert_array_equal(robot.reference, robot.configuration(README_Q))
    assert _relative(robot.stiffness(pose=readme[1]), readme[0].stiffness) < RTOL
    assert robot.describe()["reference"]["elbow_joint"] == 1.6


@pytest.mark.parametrize("body, problem", [
    ('<reference><joint name="elbow" value="1"/></reference>', r'<joint name="elbow">: unknown joint \'elbow\'; moving joints'),
    ('<reference><joint name="elbow_joint" value="x"/></reference>', "value='x' is not a list of numbers"),
    ('<reference><joint name="elbow_joint"/></reference>', "missing attribute 'value'"),
    ('<reference><joint name="elbow_joint" value="inf"/></reference>', "non-finite"),
    ('<reference><joint name="elbow_joint" value="1" vale="2"/></reference>', "unknown attribute 'vale'"),
    ('<reference><joint name="elbow_joint" value="1"/><joint name="elbow_joint" value="2"/></reference>', "already in the <reference>"),
    ('<reference><link name="forearm_link"/></reference>', "holds only <joint"),
    ('<reference frame="x"/>', "<reference> takes no attributes"),
    ("<reference/><reference/>", "more than one <reference>"),
])
def test_a_bad_reference_annotation_names_the_file_the_element_and_the_fix(tmp_path, body, problem):
    path = _ur5_with_reference(tmp_path, body)
    with pytest.raises(AnnotationError, match=problem) as info:
        stiffpin.load(path)
    assert info.value.path == str(path) and info.value.line is not None


def test_a_reference_annotation_outside_the_limits_is_refused_with_its_line(tmp_path):
    path = tmp_path / "gough.urdf"
    path.write_text((ROOT / "models" / "gough_b.urdf").read_text().replace("</stiffpin>", '<reference><joint name="leg1_act" value="0.5"/></reference></stiffpin>'))
    with pytest.raises(AnnotationError, match=r"<reference>: joint 'leg1_act' = 0.5 m is outside its limits \[-0.4, 0.4\] m") as info:
        stiffpin.load(path)
    assert info.value.line is not None


def test_check_and_inspect_print_the_reference(tmp_path, capsys):
    body = '  <reference><joint name="elbow_joint" value="1.6"/></reference>'
    path = _ur5_with_reference(tmp_path, body)
    for command in ("check", "inspect"):
        assert main([command, str(path)]) == 0
        assert "reference configuration: elbow_joint=1.6 (joints not named at zero)" in capsys.readouterr().out
    assert main(["check", str(UR5)]) == 0
    assert "reference configuration: the URDF's zero (none given" in capsys.readouterr().out


def test_init_writes_a_generic_reference_inside_the_limits_or_the_q_given(tmp_path, capsys):
    out = tmp_path / "xarm7.xml"
    assert main(["init", "erd:xarm7", "--joint-stiffness", "1e5", "-o", str(out)]) == 0
    said = capsys.readouterr().out
    assert "reference configuration joint1=" in said and "a generic configuration inside the limits" in said
    robot = stiffpin.load(out)
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    q = robot.reference
    assert np.all((q > lo) & (q < hi)) and np.all(np.abs(q) > 1e-3)  # inside, and off the zero of every joint
    assert np.all(np.abs(np.abs(q) - np.pi / 2) > 1e-2)
    given = tmp_path / "given.xml"
    assert main(["init", "erd:xarm7", "--joint-stiffness", "1e5", "--q", "joint2=0.5", "joint4=1.0", "-o", str(given)]) == 0
    assert "the configuration given (--q)" in capsys.readouterr().out
    np.testing.assert_array_equal(stiffpin.load(given).reference, [0, 0.5, 0, 1.0, 0, 0, 0])
    assert main(["init", "erd:xarm7", "--q", "joint4=-1", "-o", str(tmp_path / "bad.xml")]) == 2
    assert "--q joint4=-1.0 is outside the joint's limits" in capsys.readouterr().err


def test_reference_option_on_the_commands_that_take_poses(readme, tmp_path, capsys):
    """compensate (its --seed is gone) and view parse --reference as --q is parsed."""
    assert main(["analyze", str(UR5), "--pose", *map(np.format_float_positional, README_POSE), "--reference", "elbow=1"]) == 2
    assert "the reference configuration: unknown joint 'elbow'" in capsys.readouterr().err
    for command in (["view", "--help"], ["compensate", "--help"], ["map", "--help"]):
        with pytest.raises(SystemExit):
            main(command)
        assert "--reference NAME=VALUE" in capsys.readouterr().out
    targets = tmp_path / "targets.csv"
    targets.write_text("x,y,z,roll,pitch,yaw\n" + ",".join(repr(float(v)) for v in readme[1]) + "\n")
    out = tmp_path / "commands.csv"
    assert main(["compensate", str(UR5), str(targets), "--wrench", "0", "0", "0", "0", "0", "0", "--reference", *REFERENCE_ARGS, "--out", str(out)]) == 0
    commands = np.array([float(v) for v in out.read_text().splitlines()[1].split(",")[:6]])
    np.testing.assert_allclose(commands, stiffpin.load(UR5).configuration(README_Q), atol=1e-9)


def test_workers_of_a_map_take_the_reference(readme, tmp_path):
    """A map in processes equals the map here: the reference travels with the chunks."""
    result, pose = readme
    robot = stiffpin.load(UR5)
    names = ("x", "y", "z", "roll", "pitch", "yaw")
    grid = {"x": [pose[0], pose[0] + 0.01], "z": [pose[2], pose[2] + 0.01]}
    fixed = {n: v for n, v in zip(names, pose) if n not in grid}
    here = maps.stiffness_map(robot, grid, fixed=fixed, reference=README_Q, chunk_size=2)
    there = maps.stiffness_map(robot, grid, fixed=fixed, reference=README_Q, chunk_size=2, jobs=2, oversubscribe=True)
    assert (here.status == 0).all()
    np.testing.assert_array_equal(here.stiffness, there.stiffness)
    assert _relative(here.stiffness[0, 0], result.stiffness) < RTOL


def test_a_copied_robot_file_keeps_its_reference(tmp_path):
    """The reference is part of the annotations a map's workers rebuild the robot from."""
    path = tmp_path / "ur5.stiffpin.xml"
    shutil.copy(UR5, path)
    text = path.read_text().replace("</stiffpin>", '<reference><joint name="elbow_joint" value="1.6"/></reference></stiffpin>')
    path.write_text(text)
    source = maps.run.RobotSource.of(stiffpin.load(path))
    assert source.load().reference[2] == 1.6


# -- a reference at a singularity is refused ------------------------------------------------------


def test_without_a_usable_reference_the_refusal_names_the_singular_reference(ur5, readme, capsys):
    """The UR5's zero is a singularity (arm stretched, wrist 2 at zero): refused, not "cannot reach"."""
    with pytest.raises(stiffpin.SingularReferenceError, match=r"the reference configuration \(the URDF's zero\), shoulder_pan_joint=0, .* is a "
                       r"singularity of arm 'tool0' \(its Jacobian has rank 5 there, 6 elsewhere\).*--reference NAME=VALUE") as info:
        ur5.stiffness(pose=readme[1])
    assert info.value.chain == "tool0" and (info.value.rank, info.value.generic_rank) == (5, 6)
    assert isinstance(info.value, ConfigurationError)
    with pytest.raises(stiffpin.SingularReferenceError, match="elbow_joint=0, .*wrist_2_joint=0"):
        ur5.stiffness(pose=readme[1], reference={"shoulder_lift_joint": -1.2})  # still stretched at elbow 0
    assert main(["analyze", str(UR5), "--pose", *map(np.format_float_positional, README_POSE)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is a singularity of arm 'tool0'" in err and "Traceback" not in err
    for argv in (["map", str(UR5), "--grid", "x=0.5:0.6:2", "--fixed", "z=0.3", "roll=3.14", "--quiet"],):
        assert main(argv) == 2
        assert "is a singularity of arm 'tool0'" in capsys.readouterr().err


def _straight_tripteron(reference: str = "") -> str:
    """The zoo's tripteron (models/zoo/tripteron.py) written with its legs straight at the URDF's
    zero, as the public course model is: the same links, springs and guides, each leg's elbow
    turned by GAMMA2 - GAMMA1 out of the joints' zero; ``reference``: a <reference> block.
    """
    from models.zoo import tripteron as t
    from models.zoo.urdf import Urdf, rpy_of

    u = Urdf("tripteron_straight", "the zoo's tripteron, legs straight at zero")
    u.link("base")
    tips = []
    for k, R in enumerate(t.LEG_FRAMES, start=1):
        p = f"leg{k}"
        reach = np.array([0.0, t.A * np.cos(t.GAMMA1) + t.B * np.cos(t.GAMMA2), t.A * np.sin(t.GAMMA1) + t.B * np.sin(t.GAMMA2)])
        origin = t.HOME - R @ (reach + np.array([-t.OFFSET, 0.0, 0.0]))
        u.joint(f"{p}_act", "prismatic", "base", f"{p}_slider", xyz=origin, rpy=rpy_of(R), axis=(1, 0, 0), limits=(-0.5, 0.5))
        u.joint(f"{p}_r1", "revolute", f"{p}_slider", f"{p}_link1", rpy=(t.GAMMA1, 0, 0), axis=(1, 0, 0), limits=(-np.pi, np.pi))
        u.joint(f"{p}_r2", "revolute", f"{p}_link1", f"{p}_link2", xyz=(0, t.A, 0), axis=(1, 0, 0), limits=(-np.pi, np.pi))  # straight
        u.joint(f"{p}_r3", "revolute", f"{p}_link2", f"{p}_end", xyz=(0, t.B, 0), rpy=(-t.GAMMA1, 0, 0), axis=(1, 0, 0), limits=(-np.pi, np.pi))
        u.joint(f"{p}_fix", "fixed", f"{p}_end", f"{p}_tip", xyz=(-t.OFFSET, 0, 0), rpy=rpy_of(R.T))
        u.spring(f"{p}_act", 2e6)
        for j in ("r1", "r2", "r3"):
            u.passive(f"{p}_{j}")
        u.link_spring(f"{p}_flex1", f"{p}_link1", diagonal=(1e7, 1e7, 1e7, 2e4, 2e4, 2e4), xyz=(0, t.A / 2, 0))
        u.link_spring(f"{p}_flex2", f"{p}_link2", diagonal=(1e7, 1e7, 1e7, 2e4, 2e4, 2e4), xyz=(0, t.B / 2, 0))
        tips.append(f"{p}_tip")
    u.platform(tips)
    return u.text().replace("</stiffpin>", reference + "</stiffpin>")


#: The zoo's home configuration in the straight model's joints: each elbow on the zoo's branch.
ELBOW = {f"leg{k}_{j}": v for k in (1, 2, 3) for j, v in (("r2", 1.5), ("r3", -1.5))}


def test_a_parallel_robot_straight_at_zero_solves_its_poses_from_a_reference_on_the_elbow_branch(tmp_path):
    """The oracle: the zoo's tripteron, the same mechanism written bent at its zero (its own zero
    the reference), gives the same matrices at the same poses."""
    from models.zoo import tripteron as t

    zoo = stiffpin.load(t.build())
    poses = t.samples(np.random.default_rng(26), 40)["poses"]
    K_zoo = zoo.stiffness_many(poses=poses)
    block = "<reference>" + "".join(f'<joint name="{k}" value="{v}"/>' for k, v in ELBOW.items()) + "</reference>"
    path = tmp_path / "tripteron_straight.urdf"
    path.write_text(_straight_tripteron(block))
    robot = stiffpin.load(path)
    K = robot.stiffness_many(poses=poses)
    assert max(_relative(a, b) for a, b in zip(K, K_zoo)) < RTOL
    for i in (0, 17):  # one at a time as in the batch
        assert _relative(robot.stiffness(pose=poses[i]), K_zoo[i]) < RTOL
    result = robot.analyze(pose=poses[3])
    assert all(leg.q[f"{leg.tip[:4]}_r2"] > 0.5 for leg in result.legs)  # bent as the reference (the other elbow is negative)
    # At the URDF's zero every leg is straight: refused, naming the first leg and the reference.
    bare = tmp_path / "bare.urdf"
    bare.write_text(_straight_tripteron())
    straight = stiffpin.load(bare)
    with pytest.raises(stiffpin.SingularReferenceError, match=r"the reference configuration \(the URDF's zero\), leg1_act=0, leg1_r1=0, leg1_r2=0, "
                       r"leg1_r3=0, is a singularity of leg 'leg1_tip' \(its Jacobian has rank 3 there, 4 elsewhere\)"):
        straight.stiffness_many(poses=poses)
    K_given = straight.stiffness_many(poses=poses, reference=ELBOW)  # the same, given in the call
    assert max(_relative(a, b) for a, b in zip(K_given, K_zoo)) < RTOL


def test_working_modes_are_checked_at_the_reference_and_wait_for_a_usable_one(tmp_path):
    bare = tmp_path / "bare.urdf"
    bare.write_text(_straight_tripteron())
    robot = stiffpin.load(bare)
    robot.working_modes = {"leg1_tip": "-"}  # no mode is defined at the singular zero: checked when a pose is solved
    with pytest.raises(ConfigurationError, match=r"leg 'leg1_tip': mode '\+\+'; give 1 sign\(s\)"):
        robot.reference = ELBOW
        robot.working_modes = {"leg1_tip": "++"}
    assert robot.working_modes == {"leg1_tip": "-"}


def test_an_arms_mode_text_is_the_arms(readme):
    """docs/parallel.md's serial example: a wrong mode length names the arm and its functions."""
    robot = stiffpin.load(UR5)
    robot.reference = README_Q
    robot.working_modes = {"tool0": "-"}
    with pytest.raises(ConfigurationError) as info:
        robot.stiffness(pose=readme[1])
    message = str(info.value)
    assert message.startswith("arm 'tool0': mode '-'; give 3 sign(s)") and "leg" not in message.replace("elbows, knees", "")
    assert "universal joint (wrist_1_joint, wrist_2_joint)" in message
    robot.working_modes = {"tool0": "-+-"}  # the other elbow (docs/parallel.md)
    q = robot.inverse_kinematics(readme[1])
    assert robot.analyze(pose=readme[1]).extra["mode"] == "-+-"
    assert q[2] == pytest.approx(-1.6, abs=1e-9)
    np.testing.assert_allclose(robot.analyze(q).placement, readme[0].placement, atol=1e-12)


# -- the inverse kinematics --------------------------------------------------------------------------


def test_joints_come_back_in_their_limits_representative_nearest_the_reference(ur5, readme):
    """IK from a reference whose pan and wrist 3 are 0 returns 0 for them (limits ±2π), not -2π;
    a reference at 2π - 0.1 returns the representative near it."""
    q = ur5.inverse_kinematics(readme[1], reference=README_Q)
    np.testing.assert_allclose(q, ur5.configuration(README_Q), atol=1e-9)
    Q, ok, _ = ur5.inverse_kinematics_many(np.repeat(np.asarray(readme[0].placement)[None], 70, axis=0), reference=README_Q)
    assert ok.all()
    np.testing.assert_allclose(Q, np.broadcast_to(ur5.configuration(README_Q), Q.shape), atol=1e-9)
    wound = {**README_Q, "shoulder_pan_joint": 2 * np.pi - 0.1, "wrist_3_joint": -2 * np.pi + 0.2}
    q = ur5.inverse_kinematics(readme[1], reference=wound)
    assert q[0] == pytest.approx(2 * np.pi, abs=1e-9) and q[5] == pytest.approx(-2 * np.pi, abs=1e-9)


@pytest.fixture(scope="module")
def xarm7(tmp_path_factory):
    """erd:xarm7 with the annotation 'stiffpin init' writes (its generic reference)."""
    out = tmp_path_factory.mktemp("xarm7") / "xarm7.stiffpin.xml"
    assert main(["init", "erd:xarm7", "--joint-stiffness", "1e5", "-o", str(out)]) == 0
    return stiffpin.load(out)


def test_xarm7_solves_a_pose_moved_by_1e7_as_the_exact_one(xarm7):
    """At the URDF's zero the xArm7 is singular (joints 2 and 4 at zero): two joints were held
    there and a pose 1e-7 m off the exact one was "no convergence" (the five left cannot reach
    it); from init's generic reference both solve to the IK tolerance (the closure checked here
    with the robot's forward kinematics)."""
    rng = np.random.default_rng(7)
    lo, hi = xarm7.model.lowerPositionLimit, xarm7.model.upperPositionLimit
    for _ in range(12):
        q = np.clip(xarm7.reference + rng.uniform(-0.3, 0.3, xarm7.nq), lo, hi)
        T = np.asarray(xarm7.analyze(q).placement).copy()
        for moved in (0.0, 1e-7, 1e-4):
            target = T.copy()
            target[:3, 3] += moved * rng.normal(size=3)
            reached = np.asarray(xarm7.analyze(xarm7.inverse_kinematics(target)).placement)
            assert np.abs(reached[:3, 3] - target[:3, 3]).max() < 1e-12 and np.abs(reached[:3, :3] - target[:3, :3]).max() < 1e-12
    with pytest.raises(stiffpin.SingularReferenceError, match="singularity of arm 'link_eef'"):
        xarm7.inverse_kinematics(T, reference=np.zeros(xarm7.nq))


def test_a_closed_configuration_is_analyzed_whatever_the_reference(tmp_path):
    """Modes are only read from the reference: at a given closed q the stiffness does not need
    them, and a singular reference leaves them undefined instead of refusing the analysis."""
    bare = tmp_path / "bare.urdf"
    bare.write_text(_straight_tripteron())
    robot = stiffpin.load(bare)
    from models.zoo import tripteron as t

    pose = t.samples(np.random.default_rng(3), 1)["poses"][0]
    q = robot.inverse_kinematics(pose, reference=ELBOW)
    result = robot.analyze(q)
    assert [leg.mode for leg in result.legs] == ["undefined"] * 3
    assert _relative(result.stiffness, robot.analyze(q, reference=ELBOW).stiffness) < 1e-12
    assert [leg.mode for leg in robot.analyze(q, reference=ELBOW).legs] == ["+"] * 3
    with pytest.raises(TypeError, match="seed"):
        robot.stiffness_many(poses=pose[None], seed=ELBOW)


def test_an_arms_pose_depends_on_the_pose_and_the_reference_only(ur5):
    """A 6R arm's elbow and wrist flipped together keep every mode function's sign, so two
    solutions can share a mode: with warm starts the batch's order picked one (9 of 383 here).
    An arm solves each pose from the reference: batched, one at a time and reversed agree."""
    robot = stiffpin.load(UR5)
    robot.reference = README_Q
    rng = np.random.default_rng(5)
    Q = robot.reference + rng.uniform(-1, 1, (400, robot.nq))
    T = np.array([np.asarray(robot.analyze(q).placement) for q in Q])
    ok = robot.inverse_kinematics_many(T, on_failure="nan")[1]
    assert ok.sum() > 350  # the poses of the reference's mode (its sign changes elsewhere)
    T = T[ok]
    batched = robot.inverse_kinematics_many(T)[0]
    reversed_order = robot.inverse_kinematics_many(T[::-1])[0][::-1]
    one_at_a_time = np.array([robot.inverse_kinematics(t) for t in T[:60]])
    np.testing.assert_array_equal(batched, reversed_order)
    np.testing.assert_array_equal(batched[:60], one_at_a_time)
    K, K_one = robot.stiffness_many(poses=T[:60]), [robot.stiffness(pose=t) for t in T[:60]]
    assert max(_relative(a, b) for a, b in zip(K, K_one)) < 1e-12  # (two stiffness paths: round-off)
