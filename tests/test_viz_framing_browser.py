"""The viewer's camera, legend and skeleton in a real browser (headless Chromium, Playwright).

What the page holds is read back from its three.js scene: the orbit controls' target against
the endpoint carried through the scene's matrix, every joint projected by the page's own camera,
the legend's text canvases and their pixels, the skeleton's meshes against Pinocchio's geometry
placements. Every server and browser started here is stopped here.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from browser_scene import NODE, pixels, two_frames, wait_for_scene, world_matrix

import stiffpin
from stiffpin import viz

pytestmark = [pytest.mark.browser, pytest.mark.slow]

MODELS = Path(__file__).resolve().parent.parent / "models"
CONFIGURATION = {"shoulder": 0.4, "elbow": -0.8}

#: In the page: the orbit target, the camera's world position, and points (meshcat world) mapped
#: through the scene's matrix and projected by the page's camera to normalized device coordinates.
VIEW = """(points) => {
    viewer.scene.updateMatrixWorld(true);
    const camera = viewer.camera;
    camera.updateMatrixWorld(true);
    const V = camera.position.constructor;
    const world = new V(); camera.getWorldPosition(world);
    const mapped = points.map(p => new V(p[0], p[1], p[2]).applyMatrix4(viewer.scene.matrixWorld));
    return {target: [viewer.controls.target.x, viewer.controls.target.y, viewer.controls.target.z],
            camera: [world.x, world.y, world.z],
            mapped: mapped.map(v => [v.x, v.y, v.z]),
            ndc: mapped.map(v => { const c = v.clone().project(camera); return [c.x, c.y, c.z]; })};
}"""


def _joint_origins(robot, q) -> np.ndarray:
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, robot.configuration(q))
    return np.array([np.zeros(3), *(data.oMi[j].translation for j in range(1, robot.model.njoints))])


@pytest.mark.parametrize(("model", "kwargs"), [
    ("planar_arm.urdf", {"q": CONFIGURATION}),
    ("gough_b.urdf", {"pose": [0.02, 0.0, 0.82, 0.0, 0.0, 0.1]}),
])
def test_the_camera_orbits_the_endpoint_and_frames_every_joint(page, model, kwargs):
    robot = stiffpin.load(MODELS / model)
    with viz.show(robot, **kwargs) as viewer:
        page.goto(viewer.url)
        wait_for_scene(page, len(viewer.visualizer.visual_model.geometryObjects))
        endpoint = viewer.result.placement[:3, 3]
        np.testing.assert_allclose(viewer.camera_target, endpoint, atol=1e-12)
        joints = _joint_origins(robot, viewer.result.configuration)
        out = page.evaluate(VIEW, [endpoint.tolist(), *joints.tolist()])
        np.testing.assert_allclose(out["target"], 0.0, atol=0)
        np.testing.assert_allclose(out["mapped"][0], out["target"], atol=1e-9)  # the endpoint is where the camera orbits
        assert np.linalg.norm(out["camera"]) == pytest.approx(viewer.camera_distance, rel=1e-9)
        ndc = np.array(out["ndc"])
        assert np.all(np.abs(ndc[:, :2]) < 1.0) and np.all(np.abs(ndc[:, 2]) < 1.0), ndc  # every joint in view
        assert np.abs(ndc[0, :2]).max() < 1e-9  # the endpoint at the centre of the picture
        assert np.abs(ndc[1:, :2]).max() > 0.4  # and the robot fills the picture (not a speck in the middle)


def test_the_legend_is_drawn_as_text_in_the_scene(page):
    robot = stiffpin.load(MODELS / "planar_arm.urdf")
    with viz.show(robot, CONFIGURATION) as viewer:
        page.goto(viewer.url)
        wait_for_scene(page, len(viewer.visualizer.visual_model.geometryObjects))
        assert viewer.legend == [f"magenta: deflection, F = {viewer.scale.force:g} N", f"yellow: rotation, M = {viewer.scale.torque:g} N·m"]
        page.wait_for_function(f"() => ({NODE})(['meshcat', 'stiffpin', 'legend', '{len(viewer.legend) - 1}', '<object>'])", timeout=10000)
        inked = page.evaluate(
            f"""(n) => {{ const find = {NODE}; const out = [];
                for (let i = 0; i < n; i++) {{
                    const mesh = find(['meshcat', 'stiffpin', 'legend', String(i), '<object>']).object;
                    const canvas = mesh.material.map.image;
                    const pixels = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
                    let count = 0; for (let k = 3; k < pixels.length; k += 4) if (pixels[k] > 128) count++;
                    out.push([mesh.geometry.type, count, mesh.visible]);
                }}
                return out; }}""",
            len(viewer.legend),
        )
        for geometry, count, visible in inked:
            assert geometry == "PlaneGeometry" and visible and count > 200  # letters drawn on the canvas (a blank one has none)
        two_frames(page)
        shown = pixels(page)
        viewer.set_visible("legend", False)
        page.wait_for_function(f"() => !({NODE})(['meshcat', 'stiffpin', 'legend']).object.visible", timeout=10000)
        two_frames(page)
        hidden = pixels(page)
        changed = np.any(np.abs(shown - hidden) > 60, axis=-1)
        assert changed.sum() > 300  # the text is on screen
        top_half = changed[: changed.shape[0] // 2]
        assert top_half.sum() > 0.9 * changed.sum()  # in the top of the picture, above the robot


def test_a_urdf_without_visuals_is_drawn_as_a_skeleton(page, tmp_path):
    path = tmp_path / "bare.urdf"
    path.write_text(re.sub(r"<visual>.*?</visual>", "", (MODELS / "planar_arm.urdf").read_text(), flags=re.S))
    robot = stiffpin.load(path)
    with viz.show(robot, CONFIGURATION) as viewer:
        assert viewer.skeleton
        geometries = viewer.visualizer.visual_model.geometryObjects
        names = sorted(g.name for g in geometries)
        assert names == sorted(["skeleton_shoulder_link", "skeleton_shoulder_axis", "skeleton_elbow_link", "skeleton_elbow_axis",
                                "skeleton_tool0_link"])
        page.goto(viewer.url)
        wait_for_scene(page, len(geometries))
        vis = viewer.visualizer
        pin.updateGeometryPlacements(vis.model, vis.data, vis.visual_model, vis.visual_data)
        tool = robot.model.getFrameId("tool0")
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, viewer.result.configuration)
        for g, geometry in enumerate(geometries):
            M, visible = world_matrix(page, ["meshcat", "pinocchio", "visuals", geometry.name])
            assert visible
            np.testing.assert_allclose(M[:3, 3], vis.visual_data.oMg[g].translation, atol=1e-9)
            if geometry.name == "skeleton_tool0_link":
                # The last segment ends at the tool frame: its centre is halfway from the elbow.
                np.testing.assert_allclose(M[:3, 3], 0.5 * (data.oMi[2].translation + data.oMf[tool].translation), atol=1e-9)
        two_frames(page)
        shown = pixels(page)
        viewer.set_visible("robot", False)
        page.wait_for_function(f"() => !({NODE})(['meshcat', 'pinocchio']).object.visible", timeout=10000)
        two_frames(page)
        assert np.any(np.abs(shown - pixels(page)) > 30, axis=-1).sum() > 500  # the skeleton covers pixels
