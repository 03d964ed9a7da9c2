"""From a bare URDF to an answer: ``stiffpin inspect``, ``stiffpin init`` and the check pointer.

The tree ``inspect`` reads with lxml is checked against Pinocchio's own model of the same URDF
(joint order, frame positions at the neutral configuration); the templates ``init`` writes are
filled, checked and analyzed on two stock robots, and the stiffness is checked against eq. (2)
computed here from a Pinocchio Jacobian.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import stiffpin
from stiffpin.cli import main
from stiffpin.inspect import annotation_template, inspect_urdf
from stiffpin.sources import example_robot_data_urdf

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"


def _run(argv, capsys):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def _pinocchio_model(urdf: Path) -> pin.Model:
    return pin.buildModelFromUrdf(str(urdf))


# -- inspect ------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["ur5", "panda", "kinova"])
def test_inspect_lists_movable_joints_in_pinocchio_q_order_and_frames_at_their_neutral_positions(name):
    summary = inspect_urdf(f"erd:{name}")
    model = _pinocchio_model(example_robot_data_urdf(name))
    assert [j.name for j in summary.movable_joints] == list(model.names[1:])
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    for link in summary.links:
        fid = model.getFrameId(link.name, pin.BODY)
        np.testing.assert_allclose(link.position, data.oMf[fid].translation, rtol=0, atol=1e-12)
    assert not summary.annotated
    assert all(j.role is None for j in summary.joints)


def test_inspect_text_shows_the_tree_types_axes_limits_chains_and_the_next_step(capsys):
    code, out, err = _run(["inspect", "erd:ur5"], capsys)
    assert code == 0, err
    assert "elbow_joint (revolute, axis (0, 1, 0), -3.142 to 3.142 rad) -> forearm_link" in out
    assert "└ wrist_3_link-tool0_fixed_joint (fixed) -> tool0" in out
    assert "movable joints (6), q order: shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint" in out
    assert re.search(r"tool0 +\(0\.8173, 0\.1915, -0\.005491\) +leaf", out)
    assert "to tool0: shoulder_pan_joint" in out
    assert "endpoint guess: tool0" in out
    assert "next: stiffpin init erd:ur5" in out


def test_inspect_of_an_annotated_file_says_what_each_joint_is(capsys):
    code, out, err = _run(["inspect", MODELS / "gough_a.urdf", "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    roles = {j["name"]: j["role"] for j in d["joints"]}
    assert roles["leg1_act"] == "spring" and roles["leg1_u1"] == "passive" and roles["leg1_s3"] == "passive"
    assert {j["role"] for j in d["joints"] if not j["movable"]} <= {"rigid"}
    assert d["platform_legs"] == [f"leg{i}_tip" for i in range(1, 7)]
    code, out, _ = _run(["inspect", MODELS / "ur5.stiffpin.xml"], capsys)  # an annotation file naming its robot
    assert code == 0 and "SPRING" in out and "upper_arm_tube in upper_arm_link" in out


def test_inspect_with_separate_annotations_and_a_malformed_urdf(tmp_path, capsys):
    code, out, err = _run(["inspect", "erd:ur5", "--annotations", MODELS / "ur5.stiffpin.xml"], capsys)
    assert code == 0, err
    assert "elbow_joint (revolute, axis (0, 1, 0), -3.142 to 3.142 rad, SPRING" in out
    bad = tmp_path / "bad.urdf"
    bad.write_text('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="hinge"><parent link="a"/><child link="b"/></joint></robot>')
    code, out, err = _run(["inspect", bad], capsys)
    assert code == 2 and not out and "type='hinge'" in err and err.count("\n") == 1


def test_inspect_json_is_complete(capsys):
    code, out, _ = _run(["inspect", "erd:panda", "--json"], capsys)
    assert code == 0
    d = json.loads(out)
    assert d["endpoint"] == "panda_hand_tcp" and not d["annotations"]
    assert set(d["chains"]) == {"panda_hand_tcp", "panda_leftfinger", "panda_rightfinger"}
    assert d["chains"]["panda_leftfinger"][-1] == "panda_finger_joint1"
    joint = next(j for j in d["joints"] if j["name"] == "panda_joint4")
    assert joint["type"] == "revolute" and joint["lower"] == pytest.approx(-3.0718) and joint["axis"] == [0, 0, 1]
    assert next(j for j in d["joints"] if j["name"] == "panda_finger_joint2")["mimic"] == "panda_finger_joint1"


def test_inspect_of_a_missing_file_is_one_line(capsys):
    code, out, err = _run(["inspect", "no_such.urdf"], capsys)
    assert code == 2 and not out and err.count("\n") == 1 and "no_such.urdf" in err


# -- the endpoint guess -------------------------------------------------------------------------


@pytest.mark.parametrize(("name", "expected"), [("ur5", "tool0"), ("panda", "panda_hand_tcp"), ("kinova", "j2s6s200_end_effector"),
                                                ("double_pendulum", "link2")])
def test_the_endpoint_guess_prefers_a_tool_frame_at_the_end_of_the_longest_chain(name, expected):
    frame, reason = inspect_urdf(f"erd:{name}").guess_endpoint()
    assert frame == expected and reason.startswith(expected)


# -- check points to inspect and init -----------------------------------------------------------


def test_check_on_an_unannotated_file_points_to_inspect_and_init(tmp_path, capsys):
    bare = tmp_path / "bare.urdf"
    bare.write_text((MODELS / "planar_arm.urdf").read_text().split("<stiffpin")[0] + "</robot>\n")
    for source in (bare, "erd:ur5"):
        code, out, err = _run(["check", source], capsys)
        assert code == 2 and not out
        assert f"stiffpin inspect {source}" in err and f"stiffpin init {source}" in err and err.count("\n") == 1


# -- init -> fill -> check -> analyze ----------------------------------------------------------


def _fill(text: str, value: float) -> str:
    """What a user does with the template: uncomment each joint line and give its stiffness."""
    return re.sub(r'<!-- (<joint name="[^"]+") stiffness="FILL"/> -->', rf'\1 stiffness="{value:g}"/>', text)


def _eq2_stiffness(urdf: Path, frame: str, q_named: dict, joints, k: float) -> np.ndarray:
    """Eq. (2) with joint springs only: K = (J K_theta^-1 J^T)^-1, J from Pinocchio here."""
    model = _pinocchio_model(urdf)
    data = model.createData()
    q = pin.neutral(model)
    for name, value in q_named.items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    J = pin.getFrameJacobian(model, data, model.getFrameId(frame), pin.LOCAL_WORLD_ALIGNED)
    cols = [model.joints[model.getJointId(n)].idx_v for n in joints]
    J = J[:, cols]
    return np.linalg.inv(J @ J.T / k)


@pytest.mark.parametrize(("name", "q", "on_chain"), [
    ("ur5", {"shoulder_lift_joint": -1.2, "elbow_joint": 1.6, "wrist_1_joint": -1.97, "wrist_2_joint": -1.5708, "wrist_3_joint": 0.3}, 6),
    ("panda", {"panda_joint2": 0.3, "panda_joint4": -1.8, "panda_joint6": 1.9, "panda_joint7": 0.5}, 7),
])
def test_init_fill_check_analyze_round_trip_on_stock_robots(name, q, on_chain, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out_file = tmp_path / "ann" / f"{name}.stiffpin.xml"
    out_file.parent.mkdir()
    code, out, err = _run(["init", f"erd:{name}", "-o", out_file], capsys)
    assert code == 0, err
    summary = inspect_urdf(f"erd:{name}")
    endpoint, _ = summary.guess_endpoint()
    assert f"endpoint {endpoint}" in out and "to fill" in out
    text = out_file.read_text()
    assert f'robot="erd:{name}"' in text and f'<endpoint frame="{endpoint}"/>' in text
    for j in summary.movable_joints:
        assert f'<!-- <joint name="{j.name}" stiffness="FILL"/> -->' in text  # every movable joint listed
    # Filled only on the endpoint's chain (the panda's fingers stay rigid): that is the whole edit.
    chain = summary.link(endpoint).moving_joints
    assert len(chain) == on_chain
    filled = text
    for j in chain:
        filled = filled.replace(f'<!-- <joint name="{j}" stiffness="FILL"/> -->', f'<joint name="{j}" stiffness="2e5"/>')
    out_file.write_text(filled)
    code, out, err = _run(["check", out_file], capsys)
    assert code == 0, err
    assert f"joint springs ({on_chain})" in out and f"endpoint: {endpoint}" in out
    argv = ["analyze", out_file, "--json", "--q", *(f"{k}={v}" for k, v in q.items())]
    code, out, err = _run(argv, capsys)
    assert code == 0, err
    K = np.array(json.loads(out)["stiffness"])
    expected = _eq2_stiffness(example_robot_data_urdf(name), endpoint, q, chain, 2e5)
    np.testing.assert_allclose(K, expected, rtol=0, atol=1e-9 * np.abs(expected).max())


def test_init_with_stiffness_and_passive_writes_a_file_that_checks_at_once(tmp_path, capsys):
    out_file = tmp_path / "ur5.xml"
    code, out, err = _run(["init", "erd:ur5", "--joint-stiffness", "3e5", "--passive", "wrist_3_joint", "-o", out_file], capsys)
    assert code == 0, err
    assert "to fill" not in out
    code, out, err = _run(["check", out_file], capsys)
    assert code == 0, err
    robot = stiffpin.load(out_file)
    assert [s.name for s in robot.annotations.joint_springs] == ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint"]
    assert [p.name for p in robot.annotations.passive_joints] == ["wrist_3_joint"]
    result = robot.analyze({"shoulder_lift_joint": -1.2, "elbow_joint": 1.6, "wrist_2_joint": -1.5708})
    # The free wrist turns about its own axis: one free rotation, along the passive column of J_q.
    (screw,) = result.free_screws()
    assert screw.kind == "rotation" and result.rank == 5
    axis = np.asarray(result.J_q)[3:, 0]
    np.testing.assert_allclose(abs(screw.direction @ axis) / np.linalg.norm(axis), 1.0, rtol=0, atol=1e-12)


def test_init_per_joint_stiffness_an_explicit_endpoint_and_a_local_urdf(tmp_path, capsys, monkeypatch):
    bare = tmp_path / "urdf" / "arm.urdf"
    bare.parent.mkdir()
    bare.write_text((MODELS / "planar_arm.urdf").read_text().split("<stiffpin")[0] + "</robot>\n")
    out_file = tmp_path / "ann" / "arm.xml"
    out_file.parent.mkdir()
    code, _, err = _run(["init", bare, "--joint-stiffness", "shoulder=2e4", "elbow=1e4", "--endpoint", "forearm", "-o", out_file], capsys)
    assert code == 0, err
    text = out_file.read_text()
    assert 'robot="../urdf/arm.urdf"' in text  # relative to the annotation file
    monkeypatch.chdir(tmp_path)
    robot = stiffpin.load(out_file)
    assert robot.endpoint == "forearm"
    assert {s.name: s.stiffness for s in robot.annotations.joint_springs} == {"shoulder": 2e4, "elbow": 1e4}
    # The chain to the forearm's origin holds both joints (the elbow moves the forearm's frame).
    assert robot.describe()["chains"] == [{"frame": "forearm", "springs": ["shoulder", "elbow"], "passive": [],
                                           "spring_coordinates": 2, "characteristic_length": pytest.approx(0.55)}]
    code, _, err = _run(["init", bare, "-o", out_file], capsys)
    assert code == 2 and "--force" in err


@pytest.mark.parametrize(("argv", "message"), [
    (["--passive", "nope"], "unknown movable joint 'nope'"),
    (["--endpoint", "nowhere"], "unknown link 'nowhere'"),
    (["--joint-stiffness", "-3"], "not a positive number"),
    (["--joint-stiffness", "elbow_joint=abc"], "not a number"),
    (["--joint-stiffness", "elbow_joint=1e4", "--passive", "elbow_joint"], "both a stiffness and passive"),
])
def test_init_refuses_bad_options_in_one_line(argv, message, capsys):
    code, out, err = _run(["init", "erd:ur5", *argv], capsys)
    assert code == 2 and message in err and err.count("\n") == 1


def test_init_to_stdout_names_the_robot_and_says_the_guess_on_stderr(capsys):
    code, out, err = _run(["init", "erd:ur5"], capsys)
    assert code == 0
    assert out.startswith("<?xml") and '<stiffpin version="1" robot="erd:ur5">' in out
    assert "stiffpin init: endpoint tool0" in err and "6 joint(s) to fill" in err


def test_init_on_an_annotated_file_refuses(capsys):
    code, _, err = _run(["init", MODELS / "planar_arm.urdf"], capsys)
    assert code == 2 and "already annotated" in err


def test_the_template_is_valid_xml_with_comments_that_hold_no_double_dash():
    summary = inspect_urdf("erd:talos_arm")
    template = annotation_template(summary, joint_stiffness=1e5)
    from lxml import etree

    root = etree.fromstring(template.text.encode())
    assert root.tag == "stiffpin" and root.get("robot") == "erd:talos_arm"
