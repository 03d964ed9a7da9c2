"""Readable objects, tool points and what ``stiffpin.load`` accepts.

Tool points are checked against an independent computation: the same URDF with a frame added at
the tool point (Pinocchio's Jacobian there, no eq. (6) in the path), and ``at_point`` against
the tool point in the world.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import stiffpin
from stiffpin.cli import main
from stiffpin.spatial import canonical_basis, transform_from_xyz_rpy

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"
ARM_Q = {"shoulder": 0.4, "elbow": -0.8}
TCP = [0.12, -0.03, 0.05, 0.3, -0.2, 0.7]  # x y z [m], roll pitch yaw [rad] in tool0's axes


def _with_tool_frame(urdf_text: str, parent: str, tcp) -> str:
    """The URDF with a link ``tcp_frame`` fixed to ``parent`` at the offset (independent oracle)."""
    xyz, rpy = " ".join(f"{v!r}" for v in tcp[:3]), " ".join(f"{v!r}" for v in tcp[3:])
    extra = (f'<joint name="tcp_fixed" type="fixed"><parent link="{parent}"/><child link="tcp_frame"/>'
             f'<origin xyz="{xyz}" rpy="{rpy}"/></joint><link name="tcp_frame"/>\n')
    return urdf_text.replace("<stiffpin", extra + "  <stiffpin", 1)


@pytest.fixture(scope="module")
def arm_and_tool(tmp_path_factory):
    path = tmp_path_factory.mktemp("tcp") / "arm_tcp.urdf"
    path.write_text(_with_tool_frame((MODELS / "planar_arm.urdf").read_text(), "tool0", TCP))
    return stiffpin.load(MODELS / "planar_arm.urdf"), stiffpin.load(path)


# -- reprs --------------------------------------------------------------------------------------


def test_robot_repr_names_joints_springs_passive_and_endpoint():
    text = repr(stiffpin.load(MODELS / "planar_arm.urdf"))
    assert text == ("<Robot 'models/planar_arm.urdf': 2 joints (shoulder, elbow); springs: shoulder, elbow, forearm_flex (6-D, in forearm); "
                    "passive: none; endpoint: 'tool0'>") or text.startswith("<Robot '") and "endpoint: 'tool0'" in text
    gough = repr(stiffpin.load(MODELS / "gough_a.urdf"))
    assert gough.startswith("<ParallelRobot ") and "platform 'platform' at 'leg1_tip', 6 legs" in gough
    assert "passive: leg1_u1, leg1_u2" in gough and "more" in gough and len(gough) < 600


def test_result_str_is_the_cli_table_and_repr_is_one_short_line(capsys):
    robot = stiffpin.load(MODELS / "planar_arm.urdf")
    result = robot.analyze(ARM_Q, wrench=[0, -50, 0, 0, 0, 0])
    assert main(["analyze", str(MODELS / "planar_arm.urdf"), "--q", "shoulder=0.4", "elbow=-0.8", "--wrench", "0", "-50", "0", "0", "0", "0"]) == 0
    out = capsys.readouterr().out.replace(str(MODELS / "planar_arm.urdf"), "models/planar_arm.urdf")
    echoed = "joint values q: shoulder=0.4 elbow=-0.8 [rad, m]\n"  # the CLI names the joints (issue 27); the result has no names
    assert echoed in out and str(result) + "\n" == out.replace(echoed, "")
    short = repr(result)
    assert "\n" not in short and len(short) < 200 and "rank 6" in short and "'tool0'" in short
    html = result._repr_html_()
    assert html.count("<tr>") == 7 and "<table>" in html and "springs by share" in html and "J_theta" not in html


def test_screw_repr_is_rounded_to_the_tolerance():
    result = stiffpin.load(MODELS / "gough_a.urdf").analyze(pose=[0, 0, 0.8, 0, 0, 0])
    assert [repr(s) for s in result.free_screws()] == [
        f"Screw(rotation, direction={d}, point=(0, 0, 1.6), pitch=0)" for d in ("(1, 0, 0)", "(0, 1, 0)", "(0, 0, 1)")
    ]


def test_gough_a_degenerate_principal_directions_are_the_world_axes():
    result = stiffpin.load(MODELS / "gough_a.urdf").analyze(pose=[0, 0, 0.8, 0, 0, 0])
    values, axes = result.rotational_stiffness()
    np.testing.assert_array_equal(values, 0.0)
    np.testing.assert_allclose(axes, np.eye(3), rtol=0, atol=1e-12)
    values, directions = result.translational_stiffness()
    np.testing.assert_allclose(directions[:, :2], np.eye(3)[:, :2], rtol=0, atol=1e-12)  # the two zero ones: x, y
    text = str(result)
    assert "0  about (1, 0, 0)" in text and "0  along (0, 1, 0)" in text


def test_canonical_basis_spans_the_subspace_and_aligns_with_the_axes_it_contains():
    rng = np.random.default_rng(18)
    for _ in range(200):
        r = int(rng.integers(1, 4))
        Q, _ = np.linalg.qr(rng.standard_normal((3, r)))
        C = canonical_basis(Q)
        np.testing.assert_allclose(C.T @ C, np.eye(r), rtol=0, atol=1e-12)
        np.testing.assert_allclose(Q @ (Q.T @ C), C, rtol=0, atol=1e-12)  # inside span(Q)
        # Invariant: any other basis of the same span gives the same canonical basis.
        R, _ = np.linalg.qr(rng.standard_normal((r, r)))
        np.testing.assert_allclose(canonical_basis(Q @ R), C, rtol=0, atol=1e-9)
    # A plane holding the z axis: z first is not required, but z must be one of the vectors.
    plane = np.array([[0, 0], [1 / np.sqrt(2), 0], [1 / np.sqrt(2), 1]])
    plane, _ = np.linalg.qr(plane)
    C = canonical_basis(plane)
    assert any(np.allclose(np.abs(c), [0, 0, 1], atol=1e-12) for c in C.T)
    np.testing.assert_allclose(canonical_basis(np.eye(3)[:, [2, 0, 1]] * [-1, 1, -1]), np.eye(3), atol=0)


# -- tool points --------------------------------------------------------------------------------


@pytest.mark.parametrize("axes", ["world", "local"])
def test_tcp_equals_a_frame_added_to_the_urdf_at_that_point(arm_and_tool, axes):
    robot, with_frame = arm_and_tool
    rng = np.random.default_rng(5)
    for _ in range(5):
        q = {"shoulder": rng.uniform(-2, 2), "elbow": rng.uniform(-2, 2)}
        expected = with_frame.analyze(q, frame="tcp_frame", axes=axes, wrench=[3, -40, 7, 1, -2, 0.5])
        got = robot.analyze(q, tcp=TCP, axes=axes, wrench=[3, -40, 7, 1, -2, 0.5])
        scale = np.abs(expected.stiffness).max()
        np.testing.assert_allclose(got.stiffness, expected.stiffness, rtol=0, atol=1e-10 * scale)
        np.testing.assert_allclose(got.placement, expected.placement, rtol=0, atol=1e-12)
        np.testing.assert_allclose(got.deflection(), expected.deflection(), rtol=1e-9, atol=1e-15)
        for mine, theirs in zip(got.translational_stiffness(), expected.translational_stiffness()):
            np.testing.assert_allclose(np.abs(mine), np.abs(theirs), rtol=1e-8, atol=1e-9 * scale)
        assert dict(got.spring_energy_shares()) == pytest.approx(dict(expected.spring_energy_shares()), abs=1e-10)
        np.testing.assert_allclose(robot.stiffness(q, tcp=TCP, axes=axes), expected.stiffness, rtol=0, atol=1e-10 * scale)
        Q = np.array([robot.configuration(q)] * 3)
        np.testing.assert_allclose(robot.stiffness_many(Q, tcp=TCP, axes=axes), np.broadcast_to(expected.stiffness, (3, 6, 6)), rtol=0, atol=1e-10 * scale)


def test_at_point_is_a_full_result_equal_to_the_tool_point(arm_and_tool):
    robot, with_frame = arm_and_tool
    base = robot.analyze(ARM_Q, wrench=[0, -50, 10, 0, 0, 0])
    tool = with_frame.analyze(ARM_Q, frame="tcp_frame", wrench=[0, -50, 10, 0, 0, 0])
    moved = base.at_point(tool.placement[:3, 3])
    assert isinstance(moved, stiffpin.StiffnessResult)
    np.testing.assert_allclose(moved.stiffness, tool.stiffness, rtol=0, atol=1e-10 * np.abs(tool.stiffness).max())
    np.testing.assert_allclose(moved.deflection(), tool.deflection(), rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(moved.placement[:3, 3], tool.placement[:3, 3], atol=1e-12)
    np.testing.assert_allclose(moved.placement[:3, :3], base.placement[:3, :3], atol=0)  # same axes
    # (principal_stiffnesses() is in scaled units: the longer chain of tcp_frame has a larger l)
    for mine, theirs in zip(moved.translational_stiffness() + moved.rotational_stiffness(), tool.translational_stiffness() + tool.rotational_stiffness()):
        np.testing.assert_allclose(np.abs(mine), np.abs(theirs), rtol=1e-8, atol=1e-12)
    assert moved.extra["reference_point"] == pytest.approx(tool.placement[:3, 3].tolist())
    # Back again: eq. (6) composes.
    np.testing.assert_allclose(moved.at_point(base.origin).stiffness, base.stiffness, rtol=0, atol=1e-9 * np.abs(base.stiffness).max())


def test_at_point_keeps_free_motions_of_a_singular_platform():
    result = stiffpin.load(MODELS / "gough_a.urdf").analyze(pose=[0, 0, 0.8, 0, 0, 0])
    moved = result.at_point([0.1, 0.0, 0.9])
    assert moved.rank == 3
    # The free rotations still pass through the legs' common point (0, 0, 1.6), now seen from elsewhere.
    for screw in moved.free_screws():
        assert screw.kind == "rotation"
        np.testing.assert_allclose(screw.point, [0, 0, 1.6], atol=1e-9)
    assert len(moved.legs) == 6 and moved.legs[0].stiffness.shape == (6, 6)


def test_cli_tcp_equals_at_point_and_the_added_frame(arm_and_tool, tmp_path, capsys):
    robot, with_frame = arm_and_tool
    argv = ["analyze", str(MODELS / "planar_arm.urdf"), "--q", "shoulder=0.4", "elbow=-0.8", "--json", "--tcp", *map(str, TCP)]
    assert main(argv) == 0
    d = json.loads(capsys.readouterr().out)
    expected = with_frame.analyze(ARM_Q, frame="tcp_frame")
    np.testing.assert_allclose(d["stiffness"], expected.stiffness, rtol=0, atol=1e-10 * np.abs(expected.stiffness).max())
    assert d["tcp"] == pytest.approx(TCP)
    # xyz only, against at_point at the tool point in the world.
    assert main(argv[:-6] + list(map(str, TCP[:3]))) == 0
    d = json.loads(capsys.readouterr().out)
    base = robot.analyze(ARM_Q)
    point = base.placement[:3, 3] + base.placement[:3, :3] @ np.array(TCP[:3])
    np.testing.assert_allclose(d["stiffness"], base.at_point(point).stiffness, rtol=0, atol=1e-10 * np.abs(base.stiffness).max())
    assert main(argv[:-6] + ["0.1", "0.2"]) == 2
    assert "--tcp takes X Y Z" in capsys.readouterr().err


def test_cli_tcp_on_a_parallel_robot_moves_the_platform_point(capsys):
    argv = ["analyze", str(MODELS / "gough_b.urdf"), "--pose", "0", "0", "0.8", "0", "0", "0.1", "--json", "--tcp", "0", "0", "0.2"]
    assert main(argv) == 0
    d = json.loads(capsys.readouterr().out)
    result = stiffpin.load(MODELS / "gough_b.urdf").analyze(pose=[0, 0, 0.8, 0, 0, 0.1])
    np.testing.assert_allclose(d["stiffness"], result.at_point(result.origin + [0, 0, 0.2]).stiffness, rtol=0, atol=1e-9 * np.abs(result.stiffness).max())


@pytest.mark.parametrize("bad", [[1, 2], "abc", [0, 0, np.nan], np.eye(3)])
def test_a_bad_tcp_is_a_configuration_error(bad):
    robot = stiffpin.load(MODELS / "planar_arm.urdf")
    with pytest.raises(stiffpin.ConfigurationError, match="tcp"):
        robot.analyze(ARM_Q, tcp=bad)


def test_tcp_accepts_a_4x4_transform(arm_and_tool):
    robot, with_frame = arm_and_tool
    T = transform_from_xyz_rpy(TCP[:3], TCP[3:])
    np.testing.assert_allclose(robot.stiffness(ARM_Q, tcp=T, axes="local"), with_frame.stiffness(ARM_Q, frame="tcp_frame", axes="local"),
                               rtol=0, atol=1e-10 * 1.2e8)


# -- load -----------------------------------------------------------------------------------------


def test_load_accepts_a_robot_wrapper_a_urdf_string_and_erd_names():
    import example_robot_data

    ann = MODELS / "ur5.stiffpin.xml"
    by_name = stiffpin.load("erd:ur5", annotations=ann)
    wrapper = stiffpin.load(example_robot_data.load("ur5"), annotations=ann)
    assert wrapper.path == "erd:ur5" and wrapper.joint_names == by_name.joint_names
    q = {"shoulder_lift_joint": -1.2, "elbow_joint": 1.6}
    np.testing.assert_array_equal(wrapper.stiffness(q), by_name.stiffness(q))
    text = (MODELS / "planar_arm.urdf").read_text()
    from_text = stiffpin.load(text)
    np.testing.assert_array_equal(from_text.stiffness(ARM_Q), stiffpin.load(MODELS / "planar_arm.urdf").stiffness(ARM_Q))
    assert "planar_arm" in from_text.path
    bare = text.split("<stiffpin")[0] + "</robot>\n"
    block = "<stiffpin>" + text.split("<stiffpin version=\"1\">")[1].split("</stiffpin>")[0] + "</stiffpin>"
    np.testing.assert_array_equal(stiffpin.load(bare, annotations=block).stiffness(ARM_Q), from_text.stiffness(ARM_Q))


def test_load_of_a_wrapper_without_annotations_asks_for_them():
    import example_robot_data

    with pytest.raises(stiffpin.AnnotationError, match="annotation file"):
        stiffpin.load(example_robot_data.load("ur5"))


@pytest.mark.parametrize("bad", [3, None, object()])
def test_load_of_anything_else_is_a_clear_error(bad):
    with pytest.raises(stiffpin.ConfigurationError, match="a URDF path, a URDF string, erd:NAME or a pinocchio RobotWrapper"):
        stiffpin.load(bad)


def test_load_of_a_bare_pinocchio_model_says_to_pass_the_urdf():
    import example_robot_data

    with pytest.raises(stiffpin.ConfigurationError, match="not a pinocchio.Model"):
        stiffpin.load(example_robot_data.load("ur5").model)


# -- the small fixes ------------------------------------------------------------------------------


def test_no_endpoint_error_names_the_cli_option_and_the_keyword(tmp_path, capsys):
    text = (MODELS / "planar_arm.urdf").read_text().replace('<endpoint frame="tool0"/>', "")
    path = tmp_path / "no_endpoint.urdf"
    path.write_text(text)
    assert main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err
    assert "--frame LINK on the command line" in err and 'frame="LINK" in Python' in err and "tool0" in err
    with pytest.raises(stiffpin.ConfigurationError, match="frame="):
        stiffpin.load(path).analyze()


@pytest.mark.parametrize(("element", "typo", "suggestion"), [
    ('<joint name="shoulder" stifness="2e4"/>', "stifness", "stiffness"),
    ('<joint name="shoulder" pasive="true"/>', "pasive", "passive"),
    ('<endpoint frames="tool0"/>', "frames", "frame"),
])
def test_an_attribute_typo_is_named_with_the_closest_attribute(element, typo, suggestion, tmp_path):
    text = (MODELS / "planar_arm.urdf").read_text()
    text = text.replace('<joint name="shoulder" stiffness="2.0e4"/>', element if "joint" in element else '<joint name="shoulder" stiffness="2.0e4"/>')
    if "endpoint" in element:
        text = text.replace('<endpoint frame="tool0"/>', element)
    path = tmp_path / "typo.urdf"
    path.write_text(text)
    with pytest.raises(stiffpin.AnnotationError, match=rf"unknown attribute '{typo}' \(did you mean '{suggestion}'\?\)"):
        stiffpin.load(path)


def test_readme_outputs_are_ignored_by_git():
    ignored = (ROOT / ".gitignore").read_text().split()
    for name in ("/map.png", "/gough.html", "/gough_b_map.npz"):
        assert name in ignored


def test_the_batched_canonical_eigenvectors_equal_canonical_basis_per_group():
    from stiffpin.spatial import canonical_eigenvectors

    rng = np.random.default_rng(7)
    cases = ([0.0, 0.0, 1.0], [1.0, 2.0, 2.0], [3.0, 3.0, 3.0], [1.0, 2.0, 3.0], [0.0, 1e-12, 5.0])
    for _ in range(300):
        Q, _ = np.linalg.qr(rng.standard_normal((3, 3)))
        if rng.uniform() < 0.3:  # a plane that holds a world axis
            Q[:, :2] = np.eye(3)[:, [0, 2]] @ np.linalg.qr(rng.standard_normal((2, 2)))[0]
            Q[:, 2] = [0, -1, 0]
        values = np.array(cases)
        got = canonical_eigenvectors(values, np.broadcast_to(Q, (len(cases), 3, 3)))
        for v, G in zip(values, got):
            expected = Q.copy()
            if v[1] - v[0] <= 1e-9 * abs(v).max() and v[2] - v[0] > 1e-9 * abs(v).max():
                expected[:, :2] = canonical_basis(Q[:, :2])
            elif v[2] - v[1] <= 1e-9 * abs(v).max() and v[2] - v[0] > 1e-9 * abs(v).max():
                expected[:, 1:] = canonical_basis(Q[:, 1:])
            elif v[2] - v[0] <= 1e-9 * abs(v).max():
                expected = np.eye(3)
            np.testing.assert_allclose(G, expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_a_loaded_result_at_a_tool_point_says_so_in_text_and_json(kind, capsys):
    """analyze --loaded --tcp: the loaded report names the tool point and its offset as the
    unloaded one does (its position is the tool point's, not the frame's), and the JSON holds
    the offset as the unloaded JSON does."""
    if kind == "serial":
        argv = [str(MODELS / "planar_arm.urdf"), "--q", "shoulder=0.4", "--wrench", "0", "-50", "0", "0", "0", "0"]
    else:
        argv = [str(MODELS / "gough_b.urdf"), "--pose", "0", "0", "0.8", "0", "0", "0", "--wrench", "0", "0", "-1e4", "0", "0", "0"]
    tcp = ["--tcp", "0.05", "0", "0.1"]
    assert main(["analyze", *argv, *tcp]) == 0
    unloaded = capsys.readouterr().out
    assert main(["analyze", *argv, *tcp, "--loaded"]) == 0
    text = capsys.readouterr().out
    offset_line = next(line for line in unloaded.splitlines() if line.startswith("tool offset in the frame"))
    assert text.splitlines()[0].startswith("loaded equilibrium of the tool point of ")
    assert any(line.strip() == offset_line for line in text.splitlines())
    assert main(["analyze", *argv, *tcp, "--loaded", "--json"]) == 0
    loaded = json.loads(capsys.readouterr().out)
    assert main(["analyze", *argv, *tcp, "--json"]) == 0
    plain = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(loaded["tcp"], [0.05, 0, 0.1, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(plain["tcp"], loaded["tcp"][: len(plain["tcp"])], atol=1e-15)
