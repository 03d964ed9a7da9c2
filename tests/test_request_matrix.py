"""Every option of the request on every entry point and robot kind (issue 26).

The matrix is option x entry point x robot kind: a serial arm (the UR5 of models/ur5.stiffpin.xml
at the README's configuration), a parallel robot (Gough B near its home pose) and a mechanism
with rigid twists (a planar 3R arm on three joint springs, written here: its springs leave three
twists rigid, so it has a compliance and no stiffness). Each cell either works, checked against a
computation of its own, or is refused in one line that names the option:

- a tool point against the frame's result moved by an adjoint written here with ``np.cross``
  (``K_t = X^-T K X^-1``, ``C_t = X C X^T``, ``X = [[I, -(p x)], [0, I]]`` for the lever p from
  the frame's origin to the tool point), and against each other (``C_t = K_t^-1``);
- the tool frame's own axes against ``blockdiag(R_t, R_t)^T K_t blockdiag(R_t, R_t)``;
- a deflection under a wrench at the tool point against ``C_t w``;
- a map's points, the viewer's drawing and the CLI's JSON against the library's single calls;
- compensation at a tool point against the loaded equilibrium at its commands, recomputed.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np
import pytest

import stiffpin
from stiffpin.cli import main
from stiffpin.spatial import pose_matrix, pose_to_coordinates, rpy_to_matrix

ROOT = Path(__file__).resolve().parent.parent
UR5 = ROOT / "models" / "ur5.stiffpin.xml"
GOUGH_B = ROOT / "models" / "gough_b.urdf"
ARM_Q = {"shoulder_lift_joint": -1.2, "elbow_joint": 1.6, "wrist_1_joint": -1.97, "wrist_2_joint": -1.5708}
GOUGH_POSE = np.array([0.01, -0.02, 0.81, 0.03, -0.02, 0.05])
RIGID_Q = {"j1": 0.3, "j2": -0.7, "j3": 0.5}
TCP = np.array([0.03, -0.02, 0.11])
TCP_RPY = np.array([0.03, -0.02, 0.11, 0.2, -0.4, 0.9])
WRENCH = np.array([3.0, -40.0, 25.0, 1.5, -0.5, 2.0])
RTOL = 1e-10  # the adjoint moves exact matrices: only round-off of their products separates them

PLANAR_3R = """<?xml version="1.0"?>
<robot name="planar_3r">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.4 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="t" type="fixed"><parent link="l3"/><child link="tip"/><origin xyz="0.2 0 0"/></joint>
  <stiffpin version="1">
    <endpoint frame="tip"/>
    <joint name="j1" stiffness="2e4"/><joint name="j2" stiffness="1.2e4"/><joint name="j3" stiffness="5e3"/>
  </stiffpin>
</robot>
"""


# -- the computations of the test's own ----------------------------------------------------------


def transfer(T: np.ndarray, tcp) -> np.ndarray:
    """X: the tool point's twist from the frame origin's, world-aligned axes (written here)."""
    p = T[:3, :3] @ np.asarray(tcp, float)[:3]
    cross = np.array([np.cross(p, e) for e in np.eye(3)]).T  # cross @ w = p x w
    X = np.eye(6)
    X[:3, 3:] = -cross  # v_t = v_o + w x p = v_o - p x w
    return X


def stiffness_at_tool(K, T, tcp):
    X_inv = np.linalg.inv(transfer(T, tcp))
    return X_inv.T @ K @ X_inv


def compliance_at_tool(C, T, tcp):
    X = transfer(T, tcp)
    return X @ C @ X.T


def tool_rotation(T, tcp):
    tcp = np.asarray(tcp, float)
    return T[:3, :3] @ (rpy_to_matrix(tcp[3:]) if tcp.size == 6 else np.eye(3))


def in_tool_axes(M, T, tcp):
    R = tool_rotation(T, tcp)
    B = np.zeros((6, 6))
    B[:3, :3] = B[3:, 3:] = R
    return B.T @ M @ B


def close(a, b, rtol=RTOL):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = np.abs(b).max()
    np.testing.assert_allclose(a, b, rtol=0, atol=rtol * scale)


# -- the robots --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def arm():
    return stiffpin.load(UR5)


@pytest.fixture(scope="module")
def gough():
    return stiffpin.load(GOUGH_B)


@pytest.fixture(scope="module")
def rigid():
    return stiffpin.load(PLANAR_3R)


@pytest.fixture(scope="module")
def where(arm, gough, rigid):
    """kind -> (robot, the request's where as keywords, the frame's placement there)."""
    out = {}
    for kind, robot, kwargs in (("arm", arm, {"q": ARM_Q}), ("parallel", gough, {"pose": GOUGH_POSE}), ("rigid", rigid, {"q": RIGID_Q})):
        T = np.asarray(robot.analyze_compliance(**kwargs).placement) if kind == "rigid" else np.asarray(robot.analyze(**kwargs).placement)
        out[kind] = (robot, kwargs, T)
    return out


KINDS = ("arm", "parallel", "rigid")
STIFF = ("arm", "parallel")  # the kinds that have a stiffness


# -- tcp x stiffness, stiffness_many, analyze ---------------------------------------------------------


@pytest.mark.parametrize("kind", STIFF)
@pytest.mark.parametrize("tcp", [TCP, TCP_RPY], ids=["xyz", "xyz_rpy"])
@pytest.mark.parametrize("axes", ["world", "local"])
def test_tcp_stiffness_is_the_frames_moved_by_the_adjoint(where, kind, tcp, axes):
    robot, kwargs, T = where[kind]
    K = stiffness_at_tool(robot.stiffness(**kwargs), T, tcp)
    expected = K if axes == "world" else in_tool_axes(K, T, tcp)
    close(robot.stiffness(**kwargs, tcp=tcp, axes=axes), expected)
    close(robot.analyze(**kwargs, tcp=tcp, axes=axes).stiffness, expected)
    batch = {"Q": np.stack([robot.analyze(**kwargs).configuration] * 2)} if "q" in kwargs else {"poses": np.stack([kwargs["pose"]] * 2)}
    for row in robot.stiffness_many(**batch, tcp=tcp, axes=axes):
        close(row, expected)


@pytest.mark.parametrize("kind", STIFF)
def test_tcp_analyze_places_the_result_at_the_tool_and_the_wrench_acts_there(where, kind):
    robot, kwargs, T = where[kind]
    result = robot.analyze(**kwargs, tcp=TCP_RPY, wrench=WRENCH)
    np.testing.assert_allclose(result.placement[:3, 3], T[:3, 3] + T[:3, :3] @ TCP_RPY[:3], atol=1e-12)
    np.testing.assert_allclose(result.placement[:3, :3], tool_rotation(T, TCP_RPY), atol=1e-12)
    C_t = compliance_at_tool(np.linalg.inv(robot.stiffness(**kwargs)), T, TCP_RPY)
    close(result.deflection(), C_t @ WRENCH, rtol=1e-8)


def test_the_rigid_mechanism_has_no_stiffness_with_or_without_a_tool_point(where):
    robot, kwargs, _ = where["rigid"]
    for tcp in (None, TCP):
        with pytest.raises(stiffpin.SingularityError, match="rigid"):
            robot.stiffness(**kwargs, tcp=tcp)


# -- tcp x compliance, compliance_many, analyze_compliance ---------------------------------------------


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("axes", ["world", "local"])
def test_tcp_compliance_is_ad_c_ad_transpose(where, kind, axes):
    robot, kwargs, T = where[kind]
    C = compliance_at_tool(robot.compliance(**kwargs), T, TCP_RPY)
    expected = C if axes == "world" else in_tool_axes(C, T, TCP_RPY)
    close(robot.compliance(**kwargs, tcp=TCP_RPY, axes=axes), expected)
    result = robot.analyze_compliance(**kwargs, tcp=TCP_RPY, axes=axes, wrench=WRENCH)
    close(result.compliance, expected)
    # The wrench is world-aligned whatever the axes: the deflection is C w seen in the result's axes.
    R = tool_rotation(T, TCP_RPY) if axes == "local" else np.eye(3)
    B = np.zeros((6, 6))
    B[:3, :3] = B[3:, 3:] = R
    close(result.wrench_deflection, B.T @ (C @ WRENCH))
    assert result.tcp == pytest.approx(list(TCP_RPY))
    batch = {"Q": np.stack([result.configuration] * 2)} if "q" in kwargs else {"poses": np.stack([kwargs["pose"]] * 2)}
    for row in robot.compliance_many(**batch, tcp=TCP_RPY, axes=axes):
        close(row, expected)
    if kind in STIFF:  # where both exist, one is the other's inverse at the tool point too
        close(np.linalg.inv(robot.stiffness(**kwargs, tcp=TCP_RPY, axes=axes)), expected, rtol=1e-8)


def test_the_rigid_twists_at_a_tool_point_are_those_its_joints_cannot_give(where):
    """Planar 3R: the tool point follows x, y and rz; z, rx and ry stay rigid wherever it is."""
    robot, kwargs, _ = where["rigid"]
    result = robot.analyze_compliance(**kwargs, tcp=TCP)
    assert result.rank == 3
    rigid = np.asarray(result.rigid_motions)
    in_plane = np.eye(6)[:, [0, 1, 5]]
    np.testing.assert_allclose(in_plane.T @ rigid, 0, atol=1e-12)


def test_compliance_takes_a_pose_solved_from_the_reference(where):
    robot, kwargs, T = where["arm"]
    q = robot.analyze(**kwargs).configuration
    close(robot.compliance(pose=T, reference=q), robot.compliance(q), rtol=1e-8)
    close(robot.compliance_many(poses=T[None], reference=q)[0], robot.compliance(q), rtol=1e-8)


# -- frame on a parallel robot ---------------------------------------------------------------------------------


def test_a_frame_fixed_to_the_platform_is_a_tool_point(where):
    robot, kwargs, T = where["parallel"]
    model = robot.model
    ref, head = model.frames[model.getFrameId(robot.reference_frame)], model.frames[model.getFrameId("leg1_head")]
    offset = (ref.placement.inverse() * head.placement).homogeneous
    K = stiffness_at_tool(robot.stiffness(**kwargs), T, offset[:3, 3])
    close(robot.stiffness(**kwargs, frame="leg1_head"), K)
    assert robot.analyze(**kwargs, frame="leg1_head").frame == "leg1_head"
    both = offset @ pose_matrix(TCP_RPY)
    close(robot.stiffness(**kwargs, frame="leg1_head", tcp=TCP_RPY), stiffness_at_tool(robot.stiffness(**kwargs), T, both[:3, 3]))


def test_a_frame_off_the_platform_is_refused_by_name(where):
    robot, kwargs, _ = where["parallel"]
    with pytest.raises(stiffpin.ConfigurationError, match="frame='leg2_a1'|frame='leg2_tip'"):
        robot.stiffness(**kwargs, frame="leg2_tip")


# -- on_failure: one vocabulary ----------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["arm", "parallel"])
@pytest.mark.parametrize("entry", ["stiffness_many", "compliance_many", "inverse_kinematics_many"])
def test_on_failure_is_raise_or_nan_and_a_misspelling_is_refused(where, kind, entry):
    robot, kwargs, T = where[kind]
    far = T.copy()
    far[:3, 3] += 50.0  # out of every workspace
    poses = np.stack([T, far])
    # The arm's pose is solved from its own configuration (the URDF's zero is a singularity).
    call = getattr(robot, entry)
    if kind == "arm":
        call = functools.partial(call, reference=robot.configuration(ARM_Q))
    for bad in ("mask", "nans", 0):
        with pytest.raises(stiffpin.ConfigurationError, match="on_failure"):
            call(poses=poses, on_failure=bad) if entry != "inverse_kinematics_many" else call(poses, on_failure=bad)
    out = call(poses=poses, on_failure="nan") if entry != "inverse_kinematics_many" else call(poses, on_failure="nan")
    first = out[0] if entry == "inverse_kinematics_many" else out
    assert np.isfinite(first[0]).all() and np.isnan(first[1]).all()
    with pytest.raises(stiffpin.KinematicsError):
        call(poses=poses) if entry != "inverse_kinematics_many" else call(poses)


def test_actuators_on_a_serial_robot_is_refused_by_name(arm):
    for entry in (arm.stiffness, arm.analyze, arm.compliance, arm.analyze_compliance):
        with pytest.raises(stiffpin.ConfigurationError, match="actuators="):
            entry(actuators={"shoulder_pan_joint": 0.1})


# -- tcp x map ---------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", STIFF)
def test_a_map_at_a_tool_point_is_each_points_tool_point_analysis(where, kind):
    from stiffpin.maps import stiffness_map

    robot, kwargs, _ = where[kind]
    if kind == "arm":
        grid = {"elbow_joint": np.array([1.4, 1.6, 1.8])}
        fixed = {k: v for k, v in ARM_Q.items() if k != "elbow_joint"}
    else:
        grid = {"x": GOUGH_POSE[0] + np.array([-0.02, 0.0, 0.02])}
        fixed = dict(zip(("y", "z", "roll", "pitch", "yaw"), GOUGH_POSE[1:]))
    m = stiffness_map(robot, grid, fixed=fixed, wrench=WRENCH, tcp=TCP_RPY)
    assert m.tcp == pytest.approx(tuple(TCP_RPY))
    for i in range(3):
        point = {"q": m.configurations[i]} if kind == "arm" else {"pose": m.poses[i]}
        result = robot.analyze(**point, tcp=TCP_RPY, wrench=WRENCH)
        close(m.stiffness[i], result.stiffness, rtol=1e-9)
        assert m.metrics["deflection"][i] == pytest.approx(np.linalg.norm(result.deflection()[:3]), rel=1e-8)
        assert m.metrics["rank"][i] == 6


def test_a_loaded_map_at_a_tool_point_is_each_points_loaded_tool(arm):
    from stiffpin.maps import stiffness_map

    m = stiffness_map(arm, {"elbow_joint": np.array([1.4, 1.6])}, fixed={k: v for k, v in ARM_Q.items() if k != "elbow_joint"}, wrench=WRENCH,
                      loaded=True, tcp=TCP_RPY)
    for i in range(2):
        loaded = arm.equilibrium(m.configurations[i], wrench=WRENCH, tcp=TCP_RPY)
        assert m.metrics["loaded_deflection"][i] == pytest.approx(np.linalg.norm(loaded.deflection[:3]), rel=1e-9)


# -- tcp x the viewer ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", STIFF)
def test_the_viewer_draws_the_tool_points_stiffness(where, kind):
    from stiffpin import viz

    robot, kwargs, _ = where[kind]
    with viz.Viewer(robot, tcp=TCP) as viewer:
        shown = viewer.show(**kwargs)
    expected = robot.analyze(**kwargs, tcp=TCP)
    close(shown.stiffness, expected.stiffness)
    np.testing.assert_allclose(shown.placement, expected.placement, atol=1e-12)


# -- tcp x compensate and equilibrium -------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", STIFF)
def test_compensation_at_a_tool_point_puts_the_loaded_tool_on_its_target(where, kind):
    robot, kwargs, T = where[kind]
    target = T @ pose_matrix(TCP_RPY)
    w = np.array([0.0, 0.0, -400.0, 0.0, 0.0, 0.0]) if kind == "parallel" else np.array([10.0, -20.0, -50.0, 0.0, 0.0, 0.0])
    start = {"reference": robot.configuration(ARM_Q)} if kind == "arm" else {}  # the arm's zero is a singularity
    found = robot.compensate(target[None], w, tcp=TCP_RPY, **start)
    assert found.position_error[0] < 1e-9 and found.rotation_error[0] < 1e-9
    # The loaded equilibrium at the commands, recomputed: the frame's load is the tool's moved by X^T.
    commands = found.commands[0]
    where_kw = {"q": commands} if kind == "arm" else {"actuators": dict(zip(robot.actuators, commands))}
    # The frame reaches target @ tcp^-1, so the lever from its origin to the tool point is known.
    frame_target = target @ np.linalg.inv(pose_matrix(TCP_RPY))
    lever = frame_target[:3, :3] @ TCP_RPY[:3]
    w_frame = np.concatenate([w[:3], w[3:] + np.cross(lever, w[:3])])
    loaded = robot.equilibrium(**where_kw, wrench=w_frame)
    reached_tool = np.asarray(loaded.placement) @ pose_matrix(TCP_RPY)
    np.testing.assert_allclose(reached_tool[:3, 3], target[:3, 3], atol=1e-8)
    np.testing.assert_allclose(reached_tool[:3, :3], target[:3, :3], atol=1e-8)
    assert found.correction[0] > 1e-6  # the commands aim off the target


@pytest.mark.parametrize("kind", STIFF)
def test_the_loaded_equilibrium_at_a_tool_point_is_the_frames_under_the_moved_load(where, kind):
    """The dead load at the tool point is, at the loaded state, the frame's wrench
    (f, m + (R p) x f) with R the loaded rotation: the frame's equilibrium under that wrench is the
    same state (a fixed point, each side solved by its own path); a small load gives C_tool w."""
    robot, kwargs, T = where[kind]
    w = WRENCH * (0.02 if kind == "arm" else 1.0)
    at_tool = robot.equilibrium(**kwargs, wrench=w, tcp=TCP_RPY)
    frame_placement = np.asarray(at_tool.placement) @ np.linalg.inv(pose_matrix(TCP_RPY))
    lever = frame_placement[:3, :3] @ TCP_RPY[:3]
    at_frame = robot.equilibrium(**kwargs, wrench=np.concatenate([w[:3], w[3:] + np.cross(lever, w[:3])]))
    np.testing.assert_allclose(np.asarray(at_frame.placement), frame_placement, atol=1e-9)
    C_t = compliance_at_tool(robot.compliance(**kwargs), T, TCP_RPY)
    np.testing.assert_allclose(at_tool.deflection, C_t @ w, rtol=0, atol=2e-3 * np.abs(C_t @ w).max())
    np.testing.assert_allclose(np.asarray(at_tool.unloaded.placement)[:3, 3], T[:3, 3] + T[:3, :3] @ TCP_RPY[:3], atol=1e-12)


def test_the_serial_equilibrium_takes_a_pose(where):
    robot, kwargs, T = where["arm"]
    q = robot.analyze(**kwargs).configuration
    by_pose = robot.equilibrium(pose=T, reference=q, wrench=WRENCH)
    by_q = robot.equilibrium(q, wrench=WRENCH)
    np.testing.assert_allclose(by_pose.placement, by_q.placement, atol=1e-9)


# -- the command line: the same request on every subcommand ---------------------------------------------------------


def arm_cli():
    return [str(UR5), "--q", *(f"{k}={v}" for k, v in ARM_Q.items())]


def gough_cli():
    return [str(GOUGH_B), "--pose", *map(str, GOUGH_POSE)]


def rigid_cli(tmp_path):
    path = tmp_path / "planar_3r.urdf"
    path.write_text(PLANAR_3R)
    return [str(path), "--q", *(f"{k}={v}" for k, v in RIGID_Q.items())]


def run_json(argv, capsys):
    assert main(argv) == 0, capsys.readouterr().err
    return json.loads(capsys.readouterr().out)


def refused(argv, capsys, option):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and option in err, err
    return err


@pytest.mark.parametrize("kind", STIFF)
def test_cli_analyze_loaded_at_a_tool_point_is_the_librarys(where, kind, capsys):
    robot, kwargs, _ = where[kind]
    w = WRENCH * (0.02 if kind == "arm" else 1.0)
    argv = ["analyze", *(arm_cli() if kind == "arm" else gough_cli()), "--loaded", "--tcp", *map(str, TCP_RPY), "--wrench", *map(str, w), "--json"]
    out = run_json(argv, capsys)
    expected = robot.equilibrium(**kwargs, wrench=w, tcp=TCP_RPY)
    close(out["deflection"], expected.deflection, rtol=1e-9)


@pytest.mark.parametrize("kind", STIFF)
def test_cli_analyze_tcp_is_the_librarys(where, kind, capsys):
    robot, kwargs, _ = where[kind]
    argv = ["analyze", *(arm_cli() if kind == "arm" else gough_cli()), "--tcp", *map(str, TCP_RPY), "--wrench", *map(str, WRENCH), "--json"]
    out = run_json(argv, capsys)
    expected = robot.analyze(**kwargs, tcp=TCP_RPY, wrench=WRENCH)
    close(out["stiffness"], expected.stiffness)


@pytest.mark.parametrize("kind", KINDS)
def test_cli_compliance_takes_tcp_wrench_and_axes(where, kind, capsys, tmp_path):
    robot, kwargs, _ = where[kind]
    head = {"arm": arm_cli, "parallel": gough_cli}.get(kind, lambda: rigid_cli(tmp_path))()
    argv = ["analyze", *head, "--compliance", "--tcp", *map(str, TCP_RPY), "--wrench", *map(str, WRENCH), "--axes", "local", "--json"]
    out = run_json(argv, capsys)
    expected = robot.analyze_compliance(**kwargs, tcp=TCP_RPY, wrench=WRENCH, axes="local")
    close(out["compliance"], expected.compliance)
    close(out["deflection"], expected.wrench_deflection)  # C w in the tool's axes: the library test checks it physically
    assert out["tcp"] == pytest.approx(list(TCP_RPY))
    assert main(["analyze", *head, "--compliance", "--tcp", *map(str, TCP)]) == 0
    text = capsys.readouterr().out
    assert "tool point" in text


@pytest.mark.parametrize(
    "extra, option",
    [
        (["--compliance", "--method", "direct"], "--method"),
        (["--compliance", "--loaded", "--wrench", "0", "0", "-1", "0", "0", "0"], "--loaded"),
        (["--loaded", "--wrench", "0", "0", "-1", "0", "0", "0", "--method", "direct"], "--method"),
        (["--tcp", "0", "0"], "--tcp"),
        (["--tcp", "0", "0", "inf"], "--tcp"),
    ],
)
def test_cli_analyze_refuses_what_cannot_apply_by_name(extra, option, capsys):
    refused(["analyze", *arm_cli(), *extra], capsys, option)


def test_cli_map_at_a_tool_point_is_the_librarys(arm, capsys, tmp_path):
    from stiffpin.maps import load_map

    out = tmp_path / "m.npz"
    fixed = [f"{k}={v}" for k, v in ARM_Q.items() if k != "elbow_joint"]
    argv = ["map", str(UR5), "--grid", "elbow_joint=1.4:1.8:3", "--fixed", *fixed, "--tcp", *map(str, TCP_RPY), "--out", str(out), "--quiet"]
    assert main(argv) == 0, capsys.readouterr().err
    m = load_map(out)
    assert m.tcp == pytest.approx(tuple(TCP_RPY))
    for i in range(3):
        close(m.stiffness[i], arm.stiffness(m.configurations[i], tcp=TCP_RPY), rtol=1e-9)


@pytest.mark.parametrize(
    "argv, option",
    [
        (["map", str(UR5), "--grid", "elbow_joint=1.4:1.8:3", "--frame", "tool0", "--quiet"], "--frame"),
        (["view", str(UR5), "--frame", "tool0", "--html", "x.html"], "--frame"),
        (["analyze", str(UR5), "--actuators", "shoulder_pan_joint=0.1"], "--actuators"),
    ],
)
def test_cli_other_subcommands_refuse_what_cannot_apply_by_name(argv, option, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    refused(argv, capsys, option)
    assert not (tmp_path / "x.html").exists()


@pytest.mark.parametrize("load", [[], ["--wrench", "0", "0", "-20", "0", "0", "0", "--exaggerate", "10"]], ids=["unloaded", "loaded"])
def test_cli_view_html_at_a_tool_point(capsys, tmp_path, load):
    page = tmp_path / "v.html"
    assert main(["view", *arm_cli(), "--tcp", *map(str, TCP), *load, "--html", str(page)]) == 0, capsys.readouterr().err
    assert page.stat().st_size > 1000


def test_cli_compensate_at_a_tool_point(arm, capsys, tmp_path):
    q = arm.configuration(ARM_Q)
    target = arm.analyze(q).placement @ pose_matrix(TCP_RPY)
    targets = tmp_path / "t.csv"
    targets.write_text("x,y,z,roll,pitch,yaw\n" + ",".join(repr(float(v)) for v in pose_to_coordinates(target)) + "\n")
    out = tmp_path / "c.csv"
    reference = [f"{k}={v}" for k, v in ARM_Q.items()]
    argv = ["compensate", str(UR5), str(targets), "--tcp", *map(str, TCP_RPY), "--wrench", "10", "-20", "-50", "0", "0", "0",
            "--reference", *reference, "--out", str(out)]
    assert main(argv) == 0, capsys.readouterr().err
    row = out.read_text().splitlines()[1].split(",")
    library = arm.compensate(target[None], [10, -20, -50, 0, 0, 0], tcp=TCP_RPY, reference=ARM_Q)
    np.testing.assert_allclose([float(v) for v in row[: arm.nq]], library.commands[0], atol=1e-10)


def test_the_request_page_s_commands_run(capsys, monkeypatch):
    """docs/request.md's shell examples run as written (from the repository's root)."""
    import re
    import shlex

    monkeypatch.chdir(ROOT)
    text = (ROOT / "docs" / "request.md").read_text()
    commands = [line for block in re.findall(r"```sh\n(.*?)```", text, flags=re.S) for line in block.splitlines() if line.startswith("stiffpin ")]
    assert len(commands) >= 3
    for command in commands:
        assert main(shlex.split(command)[1:]) == 0, (command, capsys.readouterr().err)
        assert capsys.readouterr().out.strip()


@pytest.mark.parametrize("kind", STIFF)
def test_a_pose_beyond_float_sense_is_refused_by_every_pose_entry(where, kind):
    """Issue 27: a target at x = 1e308 ran the library's compensation to "inf m away"; every entry
    that takes poses reads them through the same bound (spatial.pose_matrices)."""
    robot, kwargs, _ = where[kind]
    far = np.array([[1e308, 0, 0.8, 0, 0, 0]])
    for call in (lambda: robot.compensate(far, WRENCH), lambda: robot.stiffness_many(poses=far), lambda: robot.inverse_kinematics_many(far),
                 lambda: robot.equilibrium_many(poses=far, wrench=WRENCH)):
        with pytest.raises(stiffpin.ConfigurationError, match="beyond 1e\\+09 m"):
            call()
