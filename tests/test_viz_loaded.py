"""The deflected robot in the viewer, without a browser: the transforms sent to the scene are the
robot at q + N δq (δq from ``robot.equilibrium``, computed here), the marker the endpoint moved by
N times its deflection twist; it follows the configuration, its group toggles, and the CLI. The
panel's loaded toggle (issue 29): the equilibrium under the panel's wrench and gravity, re-solved at
each move, hidden when off, one line where none exists; robots with rigid twists refused in one line."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import stiffpin
from stiffpin import viz
from stiffpin.cli import main
from stiffpin.viz.deflected import LOADED_ROOT

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "scripts"))
import loaded_examples  # noqa: E402

MODELS = Path(__file__).resolve().parent.parent / "models"
ARM = str(MODELS / "planar_arm.urdf")
GOUGH_B = str(MODELS / "gough_b.urdf")
Q_ARM = {"shoulder": 0.4, "elbow": -0.8}
WRENCH = np.array([0.0, -200.0, -100.0, 0.0, 0.0, 0.0])
N = 50.0


@pytest.fixture(scope="module")
def arm():
    return stiffpin.load(ARM)


@pytest.fixture(scope="module")
def arm_viewer(arm):
    viewer = viz.Viewer(arm)
    yield viewer
    viewer.close()


def _sent_transforms(viewer, action) -> dict:
    """{scene path: 4x4} of the SetTransform commands ``action()`` sends."""
    sent = {}
    window = viewer.meshcat.window
    original = window.send

    def record(command):
        if type(command).__name__ == "SetTransform":
            sent[command.path.lower()] = np.array(command.matrix)
        return original(command)

    window.send = record
    try:
        action()
    finally:
        window.send = original
    return sent


def _expected_geometry_placements(robot, visual_model, q) -> dict:
    """{visual geometry name: oMg} at q, from Pinocchio's forward kinematics here."""
    data, gdata = robot.model.createData(), visual_model.createData()
    pin.forwardKinematics(robot.model, data, q)
    pin.updateGeometryPlacements(robot.model, data, visual_model, gdata)
    return {g.name: gdata.oMg[i].homogeneous for i, g in enumerate(visual_model.geometryObjects)}


def _marker(loaded, factor) -> np.ndarray:
    """p0 + N (p - p0), rotated by exp(N log(R R0^T)) from R0: computed from the result alone."""
    T0, T = np.asarray(loaded.unloaded_placement), np.asarray(loaded.placement)
    phi = pin.log3(T[:3, :3] @ T0[:3, :3].T)
    out = np.eye(4)
    out[:3, :3] = pin.exp3(factor * phi) @ T0[:3, :3]
    out[:3, 3] = T0[:3, 3] + factor * (T[:3, 3] - T0[:3, 3])
    return out


def test_deflected_arm_is_drawn_at_commands_plus_N_times_the_equilibrium_deflection(arm, arm_viewer):
    loaded = arm.equilibrium(Q_ARM, wrench=WRENCH)
    dq = np.asarray(loaded.configuration) - np.asarray(loaded.commands)  # revolute joints: a plain difference
    assert np.abs(dq).max() > 1e-3  # a visible deflection once magnified
    expected_q = np.asarray(loaded.commands) + N * dq
    sent = _sent_transforms(arm_viewer, lambda: arm_viewer.show_loaded(loaded, exaggerate=N))
    drawn = arm_viewer.exaggeration
    np.testing.assert_allclose(drawn.configuration, expected_q, rtol=0, atol=1e-12)
    visual_model = arm_viewer.visualizer.visual_model
    expected = _expected_geometry_placements(arm, visual_model, expected_q)
    unloaded = _expected_geometry_placements(arm, visual_model, np.asarray(loaded.commands))
    for name, T in expected.items():
        np.testing.assert_allclose(sent[f"/meshcat/{LOADED_ROOT}/robot/visuals/{name}"], T, rtol=0, atol=1e-12, err_msg=name)
        np.testing.assert_allclose(sent[f"/meshcat/pinocchio/visuals/{name}"], unloaded[name], rtol=0, atol=1e-12, err_msg=name)
    np.testing.assert_allclose(sent[f"/meshcat/{LOADED_ROOT}/endpoint"], _marker(loaded, N), rtol=0, atol=1e-12)
    arrow = sent[f"/meshcat/{LOADED_ROOT}/arrow"]  # from the unloaded endpoint to the marker
    np.testing.assert_allclose(arrow[:3, 3], 0.5 * (loaded.unloaded_placement[:3, 3] + _marker(loaded, N)[:3, 3]), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(arrow[:3, 1]), N * loaded.translation, rtol=1e-12)
    assert drawn.link_springs and "x 50" in drawn.describe() and "marker only" in drawn.describe()


def test_moving_the_robot_redraws_the_equilibrium_there_and_the_group_toggles(arm, arm_viewer):
    arm_viewer.show_loaded(arm.equilibrium(Q_ARM, wrench=WRENCH), exaggerate=N)
    arm_viewer.update({"shoulder": 0.1, "elbow": -1.2})
    there = arm.equilibrium({"shoulder": 0.1, "elbow": -1.2}, wrench=WRENCH)
    drawn = arm_viewer.exaggeration
    np.testing.assert_allclose(drawn.loaded.commands, [0.1, -1.2])
    np.testing.assert_allclose(drawn.configuration, there.commands + N * (there.configuration - there.commands), atol=1e-12)
    sent = []
    window = arm_viewer.meshcat.window
    original = window.send
    window.send = lambda command: (sent.append(command.lower()), original(command))[1]
    try:
        arm_viewer.set_visible("loaded", False)
        arm_viewer.set_visible("loaded", True)
    finally:
        window.send = original
    assert [(c["path"], c["value"]) for c in sent] == [(f"/meshcat/{LOADED_ROOT}", False), (f"/meshcat/{LOADED_ROOT}", True)]


def test_a_parallel_robot_is_drawn_at_its_closed_configuration_plus_N_times_the_legs_motion():
    gough = stiffpin.load(GOUGH_B)
    loaded = gough.equilibrium(pose=[0.05, 0, 0.82, 0, 0, 0.1], wrench=[300, 0, -1000, 0, 0, 20])
    with viz.Viewer(gough) as viewer:
        drawn = viewer.show_loaded(loaded, exaggerate=200)
    expected = pin.integrate(gough.model, np.asarray(loaded.commands), 200 * pin.difference(gough.model, loaded.commands, loaded.configuration))
    np.testing.assert_allclose(drawn.configuration, expected, atol=1e-12)
    assert np.abs(expected - loaded.commands).max() > 1e-3
    np.testing.assert_allclose(drawn.endpoint, _marker(loaded, 200), atol=1e-12)


def test_cli_view_exaggerate_writes_the_page_and_prints_the_scale(tmp_path, capsys):
    out = tmp_path / "arm.html"
    argv = ["view", ARM, "--q", "shoulder=0.4", "elbow=-0.8", "--wrench", *map(str, WRENCH), "--exaggerate", "50", "--html", str(out)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "deflected robot (orange): joint-spring deflections and passive-joint motions x 50" in text
    assert "|d| = 11.12 mm, drawn as 556 mm" in text and out.stat().st_size > 0


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--wrench", "0", "0", "-1", "0", "0", "0"], "add --exaggerate N"),
        (["--exaggerate", "10"], "--exaggerate needs a load"),
        (["--exaggerate", "0", "--gravity"], "must be a positive number"),
        (["--exaggerate", "10", "--gravity", "--sweep", "elbow=0:1:3"], "without --sweep or --path"),
        (["--exaggerate", "10", "--gravity", "--pose", "0", "0", "0", "0", "0", "0"], "cannot reach the pose"),  # serial robots take poses (issue 26): this one is out of reach
    ],
)
def test_cli_bad_exaggerate_options_exit_2_with_one_line(capsys, extra, message):
    assert main(["view", ARM, *extra, "--html", "never.html"]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not Path("never.html").exists()


# -- the panel's loaded toggle (issue 29) -------------------------------------------------------------

#: the hinge rod of tests/test_loaded_closed_form.py: k [N·m/rad], L [m], a stiff tip spring.
K_HINGE, LENGTH, TIP = 150.0, 0.8, 1e7


def _commands_sent(viewer, action) -> list[dict]:
    """The Meshcat commands ``action()`` sends, as their dicts."""
    sent = []
    window = viewer.meshcat.window
    original = window.send
    window.send = lambda command: (sent.append(command.lower()), original(command))[1]
    try:
        action()
    finally:
        window.send = original
    return sent


def _loaded_shown(commands) -> list[bool]:
    return [c["value"] for c in commands if c["type"] == "set_property" and c["path"] == f"/meshcat/{LOADED_ROOT}"]


def _assert_drawn_at(viewer, robot, loaded, factor) -> None:
    """The deflected robot's geometry where Pinocchio puts it at commands + N (q_loaded - commands)."""
    q = np.asarray(loaded.commands) + factor * (np.asarray(loaded.configuration) - np.asarray(loaded.commands))
    expected = _expected_geometry_placements(robot, viewer.visualizer.visual_model, q)
    drawn = _expected_geometry_placements(robot, viewer.visualizer.visual_model, viewer.exaggeration.configuration)
    for name, T in expected.items():
        np.testing.assert_allclose(drawn[name], T, rtol=0, atol=1e-10, err_msg=name)
    np.testing.assert_allclose(viewer.exaggeration.endpoint, _marker(loaded, factor), rtol=0, atol=1e-10)


def test_the_loaded_toggle_draws_the_equilibrium_under_the_panels_wrench_and_follows_moves_and_loads():
    robot, oracle = stiffpin.load(ARM), stiffpin.load(ARM)  # the oracle's equilibria from a robot of its own
    with viz.InteractiveViewer(robot) as viewer:
        viewer.show(Q_ARM)
        assert viewer.state.loaded is False and "loaded" not in viewer.readout and viewer.exaggeration is None
        sent = _sent_transforms(viewer, lambda: viewer.set(loaded=True, exaggerate=N, wrench=WRENCH))
        first = oracle.equilibrium(Q_ARM, wrench=WRENCH)
        _assert_drawn_at(viewer, oracle, first, N)
        assert any(path.startswith(f"/meshcat/{LOADED_ROOT}/robot/visuals/") for path in sent)
        state, readout = viewer.state, viewer.readout["loaded"]
        assert (state.loaded, state.exaggerate, state.gravity, state.wrench) == (True, N, 0.0, tuple(WRENCH))
        np.testing.assert_allclose(readout["deflection"], first.deflection, rtol=0, atol=1e-12)
        assert readout["error"] is None and readout["stability"] == "stable" and f"x {N:g}" in readout["description"]
        # a new wrench: the equilibrium under it, the configuration kept
        other = [50.0, 300.0, 0.0, 0.0, 0.0, 10.0]
        viewer.set(wrench=other)
        there = oracle.equilibrium(Q_ARM, wrench=other)
        _assert_drawn_at(viewer, oracle, there, N)
        np.testing.assert_allclose(viewer.readout["loaded"]["deflection"], there.deflection, rtol=0, atol=1e-12)
        np.testing.assert_allclose(viewer.readout["deflection"], viewer.result.deflection(other), rtol=1e-12)  # the linear readout, same wrench
        # a slider moved: that configuration's equilibrium under the same wrench
        viewer.set(q={"elbow": -1.3})
        moved = oracle.equilibrium({"shoulder": 0.4, "elbow": -1.3}, wrench=other)
        _assert_drawn_at(viewer, oracle, moved, N)
        # off: hidden, nothing read out, and a move solves nothing
        hidden = _commands_sent(viewer, lambda: viewer.set(loaded=False))
        assert _loaded_shown(hidden) == [False] and viewer.exaggeration is None
        assert viewer.state.loaded is False and "loaded" not in viewer.readout
        assert _loaded_shown(_commands_sent(viewer, lambda: viewer.set(q={"elbow": -1.0}))) == []
        shown = _commands_sent(viewer, lambda: viewer.set(loaded=True))  # back on: at the new configuration
        assert _loaded_shown(shown) == [True]
        _assert_drawn_at(viewer, oracle, oracle.equilibrium({"shoulder": 0.4, "elbow": -1.0}, wrench=other), N)


def test_the_default_exaggeration_draws_the_deflection_at_most_a_tenth_of_the_robot():
    robot = stiffpin.load(ARM)
    with viz.InteractiveViewer(robot) as viewer:
        viewer.show(Q_ARM)
        viewer.set(loaded=True, wrench=WRENCH)
        factor, size = viewer.state.exaggerate, robot.equilibrium(Q_ARM, wrench=WRENCH).translation
        # |d| = 11.12 mm, l = 0.95 m: 0.1 l / |d| = 8.5, so N = 5 (the round number at most that)
        assert factor == 5.0 and factor * size <= 0.1 * robot.characteristic_length < 2 * factor * size
        viewer.set(exaggerate=20)
        assert viewer.exaggeration.factor == 20.0 == viewer.state.exaggerate


def _weighted_rod(tmp_path, k: float, mass: float, length: float) -> Path:
    """A rod of ``length`` [m] along x on a revolute spring ``k`` about y, its ``mass`` [kg] at
    L/2, a stiff spring at its tip: under gravity (-z) its hinge angle solves k θ = m g (L/2) cos θ."""
    text = f"""<?xml version="1.0"?>
<robot name="weighted_rod">
  <link name="base"/>
  <joint name="hinge" type="revolute"><parent link="base"/><child link="rod"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="rod"><inertial><origin xyz="{length / 2} 0 0"/><mass value="{mass}"/>
    <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <joint name="tip_joint" type="fixed"><parent link="rod"/><child link="tip"/><origin xyz="{length} 0 0"/></joint>
  <link name="tip"/>
  <stiffpin version="1">
    <joint name="hinge" stiffness="{k}"/>
    <spring name="tip_flex" link="rod"><origin xyz="{length} 0 0"/><stiffness diagonal="{' '.join(['1e7'] * 6)}"/></spring>
    <endpoint frame="tip"/>
  </stiffpin>
</robot>"""
    path = tmp_path / "weighted_rod.urdf"
    path.write_text(text)
    return path


def test_the_gravity_box_adds_the_robots_weight_to_the_load(tmp_path):
    from scipy.optimize import brentq

    k, m, L, g = 20.0, 2.0, 0.8, 9.81
    robot = stiffpin.load(_weighted_rod(tmp_path, k, m, L))
    theta = brentq(lambda t: k * t - m * g * L / 2 * np.cos(t), 0.0, 1.5)  # the closed form's root, ~0.33 rad
    with viz.InteractiveViewer(robot) as viewer:
        viewer.show({"hinge": 0.0})
        viewer.set(loaded=True, exaggerate=1, wrench=[0, 0, 0, 0, 0, 0])
        assert abs(viewer.exaggeration.configuration[0]) < 1e-12  # no load, no deflection
        out = viewer.apply({"gravity": True})
        assert out["ok"] and out["state"]["gravity"] == 1.0 and out["readout"]["loaded"]["gravity"] == 1.0
        assert viewer.exaggeration.loaded.configuration[0] == pytest.approx(theta, abs=1e-6)
        assert viewer.exaggeration.configuration[0] == pytest.approx(theta, abs=1e-6)  # N = 1: drawn as it is
        assert not viewer.apply({"gravity": False})["state"]["gravity"]
        assert abs(viewer.exaggeration.configuration[0]) < 1e-12


def test_no_equilibrium_past_the_bifurcation_is_one_line_and_the_unloaded_robot_stays(tmp_path):
    robot = stiffpin.load(loaded_examples.hinge_urdf(tmp_path, K_HINGE, LENGTH, TIP))
    P_cr = K_HINGE / LENGTH
    with viz.InteractiveViewer(robot) as viewer:
        viewer.show({"hinge": 0.0})
        viewer.set(loaded=True, exaggerate=2, wrench=[-0.5 * P_cr, 0, 0, 0, 0, 0])
        assert viewer.exaggeration is not None
        drawn = viewer.result
        sent = _commands_sent(viewer, lambda: viewer.apply({"wrench": [-1.2 * P_cr, 0, 0, 0, 0, 0]}))
        error = viewer.readout["loaded"]["error"]
        assert error.startswith("no loaded equilibrium here: ") and "bifurcation" in error and "\n" not in error
        assert viewer.state.message is None and viewer.state.loaded  # the request was valid: nothing refused
        assert _loaded_shown(sent) == [False] and viewer.exaggeration is None
        assert viewer.result is drawn and not [c for c in sent if c["path"].startswith("/meshcat/pinocchio")]  # the unloaded drawing kept
        # back below the critical load, with a side load: drawn again, on the natural branch
        viewer.set(wrench=[-0.9 * P_cr, 0.01 * P_cr, 0, 0, 0, 0])
        expected = robot.equilibrium({"hinge": 0.0}, wrench=[-0.9 * P_cr, 0.01 * P_cr, 0, 0, 0, 0])
        assert viewer.readout["loaded"]["error"] is None
        np.testing.assert_allclose(viewer.exaggeration.configuration, 2 * np.asarray(expected.configuration), atol=1e-12)


def test_bad_loaded_values_are_refused_in_one_line_and_change_nothing():
    from stiffpin.exceptions import ConfigurationError, RequestError

    with viz.InteractiveViewer(stiffpin.load(ARM)) as viewer:
        viewer.show(Q_ARM)
        viewer.set(loaded=True, exaggerate=N, wrench=WRENCH)
        before = viewer.exaggeration
        for kwargs, message in [({"exaggerate": 0}, "positive number"), ({"exaggerate": -3}, "positive number"),
                                ({"loaded": "yes"}, "True or False"), ({"gravity": -1}, "factor >= 0"), ({"gravity": "on"}, "factor >= 0")]:
            with pytest.raises(ConfigurationError, match=message):
                viewer.set(**kwargs)
            assert viewer.exaggeration is before and viewer.state.exaggerate == N
        for body in ({"loaded": 1}, {"loaded": "on"}, {"exaggerate": "x"}, {"exaggerate": True}, {"gravity": 1}, {"gravity": [True]}):
            with pytest.raises(RequestError) as refused:
                viewer.apply(body)
            assert "\n" not in str(refused.value) and str(refused.value).split(":")[0] in body
        answer = viewer.apply({"exaggerate": 0})  # the right type, unusable: the panel's message
        assert not answer["ok"] and "exaggeration" in answer["state"]["message"] and viewer.exaggeration is before


@pytest.mark.slow
def test_the_page_server_answers_a_malformed_loaded_field_with_400_in_one_line():
    import http.client
    import json

    with viz.InteractiveViewer(stiffpin.load(ARM)) as viewer:
        viewer.show(Q_ARM)
        before = viewer.state
        for body in ({"loaded": 1}, {"exaggerate": "big"}, {"gravity": "yes"}):
            connection = http.client.HTTPConnection("127.0.0.1", viewer.page_server.port, timeout=10)
            connection.request("POST", "/set", body=json.dumps(body), headers={"Content-Type": "application/json"})
            response = connection.getresponse()
            status, text = response.status, response.read().decode()
            connection.close()
            assert status == 400 and text.count("\n") == 1 and text.startswith("stiffpin viewer: "), (status, text)
        assert viewer.state == before


def test_show_loaded_refuses_a_robot_with_rigid_twists_in_one_line_before_drawing(tmp_path):
    from stiffpin.exceptions import ConfigurationError

    bare = stiffpin.load(loaded_examples.hinge_urdf(tmp_path, K_HINGE, LENGTH))  # no tip spring: 5 rigid twists
    loaded = bare.equilibrium({"hinge": 0.1}, wrench=[0, 10, 0, 0, 0, 0])
    assert loaded.unloaded is not None and loaded.unloaded.rank == 1  # a ComplianceResult
    (tmp_path / "pendulum").mkdir()
    pendulum = stiffpin.load(loaded_examples.hinge_urdf(tmp_path / "pendulum", None, LENGTH))  # and a free hinge
    hanging = pendulum.equilibrium({"hinge": 0.0}, wrench=[10, 0, 0, 0, 0, 0])
    assert hanging.unloaded is None
    for robot, result, message in [(bare, loaded, r"leave 5 twist\(s\) rigid"), (pendulum, hanging, "rigid and motions free at once")]:
        with viz.InteractiveViewer(robot) as viewer:
            with pytest.raises(ConfigurationError, match=message) as refused:
                viewer.show_loaded(result, exaggerate=10)
            assert "\n" not in str(refused.value) and viewer.result is None and viewer.exaggeration is None and viewer.state is None


def test_cli_view_exaggerate_refuses_rigid_twists_with_exit_2(tmp_path, capsys):
    path = loaded_examples.hinge_urdf(tmp_path, K_HINGE, LENGTH)
    assert main(["view", str(path), "--q", "hinge=0.1", "--wrench", "0", "10", "0", "0", "0", "0", "--exaggerate", "10",
                 "--html", str(tmp_path / "never.html")]) == 2
    err = capsys.readouterr().err
    assert "5 twist(s) rigid" in err and len(err.strip().splitlines()) == 1 and not (tmp_path / "never.html").exists()


def test_at_a_tool_point_the_wrench_and_the_marker_are_the_tool_points():
    tcp = [0.05, 0.02, 0.0]
    oracle = stiffpin.load(ARM)
    with viz.InteractiveViewer(stiffpin.load(ARM), tcp=tcp) as viewer:
        viewer.show(Q_ARM)
        viewer.set(loaded=True, exaggerate=N, wrench=WRENCH)
        expected = oracle.equilibrium(Q_ARM, wrench=WRENCH, tcp=tcp)
        at_origin = oracle.equilibrium(Q_ARM, wrench=WRENCH)
        assert np.abs(np.asarray(expected.configuration) - at_origin.configuration).max() > 1e-5  # the offset's moment shows
        _assert_drawn_at(viewer, oracle, expected, N)
        np.testing.assert_allclose(viewer.exaggeration.loaded.unloaded_placement[:3, 3], viewer.result.placement[:3, 3], atol=1e-12)


def test_a_parallel_robots_loaded_toggle_follows_its_pose_sliders():
    oracle = stiffpin.load(GOUGH_B)
    wrench = [300.0, 0.0, -1000.0, 0.0, 0.0, 20.0]
    first, second = [0.05, 0, 0.82, 0, 0, 0.1], [0.0, 0.03, 0.8, 0.05, 0, 0]
    with viz.InteractiveViewer(stiffpin.load(GOUGH_B)) as viewer:
        viewer.show(pose=first)
        viewer.set(loaded=True, exaggerate=200, wrench=wrench)
        for pose in (first, second):
            if pose is second:
                viewer.set(pose=pose)
            expected = oracle.equilibrium(pose=pose, wrench=wrench)
            np.testing.assert_allclose(viewer.exaggeration.loaded.configuration, expected.configuration, rtol=0, atol=1e-9)
            drawn = pin.integrate(oracle.model, np.asarray(expected.commands), 200 * pin.difference(oracle.model, expected.commands, expected.configuration))
            np.testing.assert_allclose(viewer.exaggeration.configuration, drawn, rtol=0, atol=1e-8)
            np.testing.assert_allclose(viewer.readout["loaded"]["deflection"], expected.deflection, rtol=0, atol=1e-12)
