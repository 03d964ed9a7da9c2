"""stiffpin.viz in a real browser: headless Chromium (Debian's ``chromium``) driven by Playwright.

What the page draws is read back two ways: pixels of a screenshot (the ellipsoid's unlit magenta,
present when shown and absent when hidden; the robot) and the page's three.js scene (the
ellipsoid's matrix against the compliance). The static export is opened from file:// and must
show the same scene. Every server and browser started here is stopped here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from browser_scene import NODE, SHAPE, count_color, pixels, two_frames, wait_for_scene, world_matrix

import stiffpin
from stiffpin import viz

pytestmark = [pytest.mark.browser, pytest.mark.slow]

MODELS = Path(__file__).resolve().parent.parent / "models"
CONFIGURATION = {"shoulder": 0.4, "elbow": -0.8}
FORCE = 5000.0  # [N]: the ellipsoid's largest semi-axis is then 0.28 m
MAGENTA = np.array([255, 0, 255])


@pytest.fixture(scope="module")
def arm():
    return stiffpin.load(MODELS / "planar_arm.urdf")


@pytest.fixture
def arm_viewer(arm):
    viewer = viz.show(arm, CONFIGURATION, force=FORCE)
    viewer.set_visible("ellipsoid/rotational", False)  # its yellow lines would cover the magenta
    yield viewer
    viewer.close()


def _set_visible_and_wait(page, viewer, group: str, path, visible: bool):
    viewer.set_visible(group, visible)
    page.wait_for_function(f"(v) => ({NODE})({path!r}).object.visible === v", arg=visible, timeout=10000)
    two_frames(page)


def _assert_ellipsoid_matches_compliance(M: np.ndarray, result, precision: float = 1e-9):
    """M maps the unit sphere onto {F C_tt u}: M M^T = F^2 C_tt^2 and M sits at the endpoint.

    ``precision``: relative; set_transform is float64, animation keys are float32 in three.js.
    """
    C_tt = np.asarray(result.compliance)[:3, :3]
    expected = (FORCE * C_tt) @ (FORCE * C_tt)
    A = M[:3, :3]
    np.testing.assert_allclose(A @ A.T, expected, rtol=0, atol=precision * np.abs(expected).max())
    np.testing.assert_allclose(M[:3, 3], result.placement[:3, 3], atol=precision)


def test_ellipsoid_pixels_present_when_shown_absent_when_hidden_and_robot_drawn(page, arm_viewer):
    visuals = len(arm_viewer.visualizer.visual_model.geometryObjects)
    page.goto(arm_viewer.url)
    wait_for_scene(page, visuals)
    shown = pixels(page)
    assert count_color(shown, MAGENTA) > 300
    _set_visible_and_wait(page, arm_viewer, "ellipsoid/translational", ["meshcat", "stiffpin", "ellipsoid", "translational"], False)
    hidden = pixels(page)
    assert count_color(hidden, MAGENTA) == 0
    _set_visible_and_wait(page, arm_viewer, "robot", ["meshcat", "pinocchio"], False)
    no_robot = pixels(page)
    changed = np.any(np.abs(hidden - no_robot) > 30, axis=-1)
    assert changed.sum() > 1000  # the robot covers that many pixels


def test_ellipsoid_size_and_orientation_in_the_page_match_the_compliance(page, arm_viewer):
    page.goto(arm_viewer.url)
    wait_for_scene(page, len(arm_viewer.visualizer.visual_model.geometryObjects))
    M, visible = world_matrix(page, SHAPE)
    assert visible
    _assert_ellipsoid_matches_compliance(M, arm_viewer.result)
    # streamed configurations move it: the page follows update()
    result = arm_viewer.update({"shoulder": -0.3, "elbow": 1.1})
    target = result.placement[:3, 3]
    page.wait_for_function(
        f"""(p) => {{ const node = ({NODE})({SHAPE!r});
        viewer.scene.updateMatrixWorld(true);  // relative to the scene (which carries the camera target's offset)
        const n = viewer.scene.matrixWorld.clone().invert().multiply(node.object.matrixWorld).elements;
        return Math.abs(n[12] - p[0]) < 1e-6 && Math.abs(n[13] - p[1]) < 1e-6 && Math.abs(n[14] - p[2]) < 1e-6; }}""",
        arg=[float(x) for x in target],
        timeout=10000,
    )
    M, _ = world_matrix(page, SHAPE)
    _assert_ellipsoid_matches_compliance(M, result)


def test_html_export_opens_from_file_and_shows_the_same_scene(page, arm_viewer, tmp_path):
    visuals = len(arm_viewer.visualizer.visual_model.geometryObjects)
    page.goto(arm_viewer.url)
    wait_for_scene(page, visuals)
    live = pixels(page)
    live_matrix, _ = world_matrix(page, SHAPE)
    out = arm_viewer.save_html(tmp_path / "arm.html")
    page.goto(out.resolve().as_uri())
    wait_for_scene(page, visuals)
    static = pixels(page)
    static_matrix, _ = world_matrix(page, SHAPE)
    np.testing.assert_allclose(static_matrix, live_matrix, rtol=0, atol=1e-12)
    for name in (g.name for g in arm_viewer.visualizer.visual_model.geometryObjects):
        path = ["meshcat", "pinocchio", "visuals", name]
        np.testing.assert_allclose(world_matrix(page, path)[0], arm_viewer_world(arm_viewer, name), atol=1e-9)
    magenta_live, magenta_static = count_color(live, MAGENTA), count_color(static, MAGENTA)
    assert magenta_static > 300 and abs(magenta_static - magenta_live) <= 0.02 * magenta_live
    assert np.mean(np.any(np.abs(live - static) > 30, axis=-1)) < 0.01  # the same picture


def arm_viewer_world(viewer, name: str) -> np.ndarray:
    """Where Pinocchio put a visual (with its mesh scale), as the viewer sent it."""
    import pinocchio as pin

    vis = viewer.visualizer
    pin.updateGeometryPlacements(vis.model, vis.data, vis.visual_model, vis.visual_data)
    g = vis.visual_model.getGeometryId(name)
    return vis.visual_data.oMg[g].homogeneous @ np.diag([*vis.visual_model.geometryObjects[g].meshScale, 1.0])


def test_sweep_animation_scrubs_the_ellipsoid_through_every_configuration(page, arm):
    with viz.show(arm, CONFIGURATION, force=FORCE) as viewer:
        kind, configurations = viz.sweep(arm, "elbow", np.linspace(-1.2, -0.2, 4), q={"shoulder": 0.4})
        results = viewer.animate(configurations, kind=kind)
        page.goto(viewer.url)
        wait_for_scene(page, len(viewer.visualizer.visual_model.geometryObjects))
        page.wait_for_function("() => viewer.animator.actions.length > 0 && !viewer.animator.playing", timeout=15000)
        for k, result in enumerate(results):
            page.evaluate("(t) => viewer.animator.seek(t)", 0.1 * k)
            M, _ = world_matrix(page, SHAPE)
            _assert_ellipsoid_matches_compliance(M, result, precision=1e-6)


def test_singular_platform_shows_free_rotation_axes_not_an_ellipsoid(page):
    gough = stiffpin.load(MODELS / "gough_a.urdf")
    with viz.show(gough, pose=[0, 0, 0.8, 0, 0, 0]) as viewer:
        page.goto(viewer.url)
        wait_for_scene(
            page, len(viewer.visualizer.visual_model.geometryObjects), ready=["meshcat", "stiffpin", "free_motions", "rotations", "2"]
        )
        image = pixels(page)
        assert count_color(image, MAGENTA) == 0
        assert count_color(image, np.array([255, 0, 0])) > 200  # the red axes of the three free rotations
        for i in range(3):
            M, visible = world_matrix(page, ["meshcat", "stiffpin", "free_motions", "rotations", str(i)])
            assert visible
            np.testing.assert_allclose(M[:3, 3], [0, 0, 1.6], atol=1e-9)
