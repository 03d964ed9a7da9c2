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
