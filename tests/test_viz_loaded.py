"""The deflected robot in the viewer, without a browser: the transforms sent to the scene are the
robot at q + N δq (δq from ``robot.equilibrium``, computed here), the marker the endpoint moved by
N times its deflection twist; it follows the configuration, its group toggles, and the CLI."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import stiffpin
from stiffpin import viz
from stiffpin.cli import main
from stiffpin.viz.deflected import LOADED_ROOT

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
