"""A new user's likely slips get a warning or a refusal that names them (issue 27, careless input).

Each was silently accepted: degrees for radians (``--q joint2=17`` ran modulo 2π and the text
never echoed q), a URDF in millimetres (reach "950 m"), a tool offset in millimetres, an
annotation file with no spring filled (``check`` said "valid"), the q order of a floating root
(``inspect`` left out its 7 coordinates), springs on mimic joints, round-off printed as shares
("1e-40 %"), a nearly pure translation read as a rotation about a point 120 m away, a condition
of 8e11 printed "non-singular" without a note.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import stiffpin
from stiffpin.cli import main
from stiffpin.exceptions import AnnotationError, LikelySlipWarning
from stiffpin.inspect import inspect_urdf
from stiffpin.report import _percent, format_result
from stiffpin.screws import screw_of_twist

ROOT = Path(__file__).resolve().parent.parent
ARM_PATH = ROOT / "models" / "planar_arm.urdf"
ARM = ARM_PATH.read_text()


def scaled_arm(factor: float) -> str:
    """The planar arm with every length (origins, the spring's place) times ``factor``."""
    def scale(match):
        return match.group(1) + " ".join(repr(float(v) * factor) for v in match.group(2).split()) + '"'

    return re.sub(r'(<origin xyz=")([^"]*)"', scale, ARM)


def test_an_angle_beyond_a_turn_warns_of_degrees_and_q_is_echoed(capsys):
    arm = stiffpin.load(ARM_PATH)
    with pytest.warns(LikelySlipWarning, match=r"'shoulder' = 17 rad .* degrees, give 0.296706 rad"):
        q = arm.configuration({"shoulder": 17, "elbow": 0.5})
    np.testing.assert_allclose(q[0], 17 - 6 * np.pi, rtol=0, atol=1e-12)  # computed modulo 2π, in the limits
    assert main(["analyze", str(ARM_PATH), "--q", "shoulder=17", "elbow=0.5"]) == 0
    out, err = capsys.readouterr()
    assert err.count("\n") == 1 and err.startswith("stiffpin: warning: joint 'shoulder' = 17 rad")
    assert f"joint values q: shoulder={17 - 6 * np.pi:.6g} elbow=0.5 [rad, m]" in out


def test_the_text_output_echoes_q():
    arm = stiffpin.load(ARM_PATH)
    text = format_result(arm.analyze({"shoulder": 0.3, "elbow": -0.5}), arm)
    assert "joint values q: shoulder=0.3 elbow=-0.5 [rad, m]" in text


@pytest.mark.parametrize("factor, fragment", [(1000.0, "millimetres would give 0.95 m"), (1e-3, "check the file's units")])
def test_a_robot_far_from_metre_size_warns_of_its_units(factor, fragment):
    with pytest.warns(LikelySlipWarning, match=fragment):
        robot = stiffpin.load(scaled_arm(factor))
    assert robot.characteristic_length == pytest.approx(0.95 * factor, rel=1e-9)


def test_a_tool_offset_beyond_the_reach_warns_of_millimetres():
    arm = stiffpin.load(ARM_PATH)
    q = {"shoulder": 0.3, "elbow": -0.5}
    with pytest.warns(LikelySlipWarning, match="tool offset is 120 m long"):
        arm.stiffness(q, tcp=[120, 0, 0])
    with pytest.warns(LikelySlipWarning, match="0.12 m"):
        arm.analyze(q).at_tool([0, 0, 120])


def test_an_init_file_with_no_spring_filled_is_refused_by_check(tmp_path, capsys):
    out = tmp_path / "arm.xml"
    bare = tmp_path / "arm.urdf"
    bare.write_text(ARM.split("<stiffpin")[0] + "</robot>\n")
    assert main(["init", str(bare), "-o", str(out)]) == 0
    capsys.readouterr()
    assert main(["check", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no spring" in err and "stiffpin init" in err


def test_inspect_gives_the_q_order_with_a_floating_roots_seven_coordinates(tmp_path):
    urdf = tmp_path / "flyer.urdf"
    urdf.write_text('<robot name="flyer"><link name="world"/><link name="body"/><link name="arm"/><link name="wheel"/>'
                    '<joint name="root" type="floating"><parent link="world"/><child link="body"/></joint>'
                    '<joint name="shoulder" type="revolute"><parent link="body"/><child link="arm"/><axis xyz="0 0 1"/>'
                    '<limit effort="1" velocity="1" lower="-1" upper="1"/></joint>'
                    '<joint name="spin" type="continuous"><parent link="arm"/><child link="wheel"/><origin xyz="0.3 0 0"/></joint></robot>')
    model = pin.buildModelFromUrdf(str(urdf))
    order = inspect_urdf(urdf).q_order
    assert [name for name, _ in order] == list(model.names[1:])
    assert [len(c) for _, c in order] == [model.joints[j].nq for j in range(1, model.njoints)]
    assert sum(len(c) for _, c in order) == model.nq == 10
    assert main(["inspect", str(urdf)]) == 0


def test_inspect_q_order_line_names_the_floating_coordinates(tmp_path, capsys):
    urdf = tmp_path / "flyer.urdf"
    urdf.write_text('<robot name="flyer"><link name="world"/><link name="body"/><link name="arm"/>'
                    '<joint name="root" type="floating"><parent link="world"/><child link="body"/></joint>'
                    '<joint name="shoulder" type="revolute"><parent link="body"/><child link="arm"/><axis xyz="0 0 1"/>'
                    '<limit effort="1" velocity="1" lower="-1" upper="1"/></joint></robot>')
    assert main(["inspect", str(urdf)]) == 0
    assert "q order (8 coordinates, robot.nq): root (7: x y z qx qy qz qw), shoulder" in capsys.readouterr().out


def test_a_spring_on_a_mimic_joint_is_refused_naming_its_leader():
    text = ARM.replace('<limit lower="-2.8" upper="2.8" effort="100" velocity="2"/>',
                       '<limit lower="-2.8" upper="2.8" effort="100" velocity="2"/><mimic joint="shoulder" multiplier="1"/>')
    with pytest.raises(AnnotationError, match="'elbow' mimics 'shoulder'.*annotate 'shoulder'"):
        stiffpin.load(text)


def test_shares_below_round_off_print_as_zero():
    """The planar arm's joints turn about z: a force along z loads them only by round-off of
    J^T w (it printed "shoulder 1e-40 %"); a genuinely small share still prints small."""
    assert _percent(0.0) == "0.0%" and _percent(3e-16) == "3e-14%" and _percent(0.25) == "25.0%"
    arm = stiffpin.load(ARM_PATH)
    for q in ({"shoulder": 0.3, "elbow": -0.5}, {"shoulder": -1.1, "elbow": 2.2}, {"shoulder": 2.5, "elbow": 0.1}):
        result = arm.analyze(q, wrench=[0, 0, -10, 0, 0, 0])
        shares = dict(result.spring_energy_shares())
        assert shares["shoulder"] == 0.0 and shares["elbow"] == 0.0 and shares["forearm_flex"] == 1.0
        moved = dict(result.spring_translation_shares())
        assert moved["shoulder"] == 0.0 and moved["elbow"] == 0.0
        text = format_result(result, arm)
        assert "shoulder 0.0%" in text and "e-" not in text.split("share of stored energy: ")[1].split("\n")[0]
        # the deflection is unchanged by dropping round-off: eq. (1) against the compliance
        np.testing.assert_allclose(result.J_theta @ [t for t, _ in result.spring_deflections().values()], result.compliance @ [0, 0, -10, 0, 0, 0],
                                   rtol=0, atol=1e-15)


def test_a_rotation_about_a_far_axis_is_read_as_a_translation():
    # w about z, axis 120 m from the reference point (l = 1 m): across the robot a translation along x
    far = screw_of_twist(np.array([1.0, 0.0, 0.0, 0.0, 0.0, 1 / 120]), np.zeros(3), 1.0)
    assert far.kind == "translation" and np.allclose(far.direction, [1, 0, 0], atol=1e-12)
    assert "a rotation about an axis 120 m away" in far.describe()
    near = screw_of_twist(np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.5]), np.zeros(3), 1.0)  # 2 m away
    assert near.kind == "rotation"
    np.testing.assert_allclose(near.point, [0, 2, 0], atol=1e-12)


def test_a_condition_above_1e8_is_noted():
    arm = stiffpin.load(ARM_PATH)
    result = arm.analyze({"shoulder": 0.3, "elbow": -0.5})
    assert "near a singularity" not in format_result(result, arm)
    text = format_result(dataclasses.replace(result, condition=8e11), arm)
    assert "non-singular, but near a singularity: condition above 1e+08" in text


def test_a_mimic_joint_of_a_sprung_leader_is_said_to_be_rigid():
    text = ARM.replace('<limit lower="-2.8" upper="2.8" effort="100" velocity="2"/>',
                       '<limit lower="-2.8" upper="2.8" effort="100" velocity="2"/><mimic joint="shoulder" multiplier="1"/>')
    text = text.replace('<joint name="elbow" stiffness="1.0e4"/>', "")
    with pytest.warns(LikelySlipWarning, match="'elbow' mimics 'shoulder'; stiffpin takes a mimic joint as rigid"):
        robot = stiffpin.load(text)
    assert [s.name for s in robot.annotations.joint_springs] == ["shoulder"]
