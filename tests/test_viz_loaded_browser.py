"""The deflected robot in a real browser (headless Chromium through Playwright, as
tests/test_viz_browser.py, with tests/browser_scene.py): the page's three.js scene holds the magnified robot where
``robot.equilibrium`` puts it, and its orange marker shows and hides with the ``loaded`` group; the
panel's loaded box, exaggeration and wrench drive it, and a load past the bifurcation is one line."""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from browser_scene import CHROMIUM, NODE
from browser_scene import CHROMIUM_FLAGS as FLAGS
from browser_scene import MATRIX_IN_WORLD as WORLD

import stiffpin
from stiffpin import viz

pytestmark = [pytest.mark.browser, pytest.mark.slow]

MODELS = Path(__file__).resolve().parent.parent / "models"
ORANGE = np.array([255, 127, 0])  # the marker's unlit colour, viz.deflected.LOADED_COLOR
N = 30.0


def _world(page, path) -> np.ndarray:
    out = page.evaluate(WORLD, path)
    assert out is not None, "/".join(path)
    return np.linalg.solve(np.array(out["scene"]).reshape(4, 4).T, np.array(out["node"]).reshape(4, 4).T)


def _orange_pixels(page) -> int:
    from PIL import Image

    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
    image = np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB")).astype(int)
    return int(np.sum(np.all(np.abs(image - ORANGE) <= 10, axis=-1)))


def test_the_page_draws_the_magnified_robot_and_toggles_it():
    from playwright.sync_api import sync_playwright

    assert os.path.exists(CHROMIUM), "the browser tests need Debian's chromium"
    arm = stiffpin.load(MODELS / "planar_arm.urdf")
    loaded = arm.equilibrium({"shoulder": 0.4, "elbow": -0.8}, wrench=[0, -200, -100, 0, 0, 0])
    q = np.asarray(loaded.commands) + N * (np.asarray(loaded.configuration) - np.asarray(loaded.commands))
    with viz.Viewer(arm) as viewer, sync_playwright() as p:
        viewer.show_loaded(loaded, exaggerate=N)
        viewer.set_visible("ellipsoid", False)
        model, gmodel = arm.model, viewer.visualizer.visual_model
        data, gdata = model.createData(), gmodel.createData()
        pin.forwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, gmodel, gdata)
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS, headless=True)
        try:
            page = browser.new_context(viewport={"width": 800, "height": 600}).new_page()
            page.goto(viewer.url)
            ball = ["meshcat", "stiffpin", "loaded", "endpoint"]
            page.wait_for_function(f"""() => {{ const n = ({NODE})({ball!r}); const v = ({NODE})(["meshcat", "stiffpin", "loaded", "robot", "visuals"]);
                return n && !n.object.matrix.equals(new n.object.matrix.constructor()) && v
                    && Object.values(v.children).filter(c => c.children["<object>"] || Object.keys(c.children).length).length === {len(gmodel.geometryObjects)}; }}""",
                                   timeout=30000)
            for i, g in enumerate(gmodel.geometryObjects):
                drawn = _world(page, ["meshcat", "stiffpin", "loaded", "robot", "visuals", g.name])
                expected = gdata.oMg[i].homogeneous
                np.testing.assert_allclose(drawn[:3, 3], expected[:3, 3], atol=1e-9, err_msg=g.name)
            np.testing.assert_allclose(_world(page, ball), viewer.exaggeration.endpoint, atol=1e-9)
            shown = _orange_pixels(page)
            assert shown > 50, shown
            viewer.set_visible("loaded", False)
            page.wait_for_function(f"() => ({NODE})(['meshcat', 'stiffpin', 'loaded']).object.visible === false", timeout=10000)
            assert _orange_pixels(page) <= 0.05 * shown  # a few of the robot's own pixels come near orange
        finally:
            browser.close()


def _frame_world(frame, path) -> np.ndarray:
    out = frame.evaluate(WORLD, path)
    assert out is not None, "/".join(path)
    return np.linalg.solve(np.array(out["scene"]).reshape(4, 4).T, np.array(out["node"]).reshape(4, 4).T)


def test_the_loaded_panel_page_serves_the_deflected_robot_and_its_readout():
    """Issue 26: ``view --wrench ... --exaggerate 50`` printed a page that answered ``503 nothing
    shown yet`` forever; the page now shows the deflected robot and the loaded readout, and a
    slider moved redraws both at the new configuration's own equilibrium."""
    import http.client
    import json

    from playwright.sync_api import sync_playwright

    assert os.path.exists(CHROMIUM), "the browser tests need Debian's chromium"
    arm = stiffpin.load(MODELS / "planar_arm.urdf")
    wrench = [0, -200, -100, 0, 0, 0]
    loaded = arm.equilibrium({"shoulder": 0.4, "elbow": -0.8}, wrench=wrench)
    with viz.InteractiveViewer(arm) as viewer, sync_playwright() as p:
        viewer.show_loaded(loaded, exaggerate=N)
        connection = http.client.HTTPConnection("127.0.0.1", viewer.page_server.port, timeout=10)
        connection.request("GET", "/state?since=-1")
        answer = json.loads(connection.getresponse().read())
        connection.close()
        np.testing.assert_allclose(answer["readout"]["loaded"]["deflection"], loaded.deflection, rtol=0, atol=1e-15)
        assert answer["state"]["wrench"] == wrench and answer["state"]["joints"] == {"shoulder": 0.4, "elbow": -0.8}
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS, headless=True)
        try:
            page = browser.new_context(viewport={"width": 1100, "height": 700}).new_page()
            page.goto(viewer.page_url)
            page.wait_for_function("() => document.body.dataset.busy === 'false' && !document.getElementById('loaded').hidden")
            shown = json.loads(page.get_attribute("#loaded-deflection", "data-value"))
            np.testing.assert_allclose(shown, loaded.deflection, rtol=0, atol=1e-15)
            assert f"x {N:g}" in page.text_content("#loaded-description")
            assert page.locator("input[type=range]").count() == 2
            frame = next(f for f in page.frames if f.url.startswith(viewer.url))
            ball = ["meshcat", "stiffpin", "loaded", "endpoint"]
            frame.wait_for_function(f"() => typeof viewer !== 'undefined' && ({NODE})({ball!r}) !== null", timeout=30000)
            frame.wait_for_function(f"() => ({NODE})({ball!r}).object.matrix.elements[12] !== 0", timeout=30000)
            np.testing.assert_allclose(_frame_world(frame, ball), viewer.exaggeration.endpoint, atol=1e-9)
            # a slider moved: the equilibrium there, under the same load, drawn and read out
            viewer.set(q={"elbow": -0.5})
            moved = arm.equilibrium({"shoulder": 0.4, "elbow": -0.5}, wrench=wrench)
            page.wait_for_function(f"() => JSON.parse(document.getElementById('loaded-deflection').dataset.value)[0] !== {shown[0]!r}", timeout=20000)
            np.testing.assert_allclose(json.loads(page.get_attribute("#loaded-deflection", "data-value")), moved.deflection, rtol=0, atol=1e-12)
            frame.wait_for_function(f"() => Math.abs(({NODE})({ball!r}).object.matrix.elements[12] - {float(viewer.exaggeration.endpoint[0, 3])!r}) < 1e-9",
                                    timeout=20000)
        finally:
            browser.close()


def _wait_for_loaded_readout(page, expected) -> None:
    """Until the readout's loaded deflection is ``expected`` [m, rad] (to 1e-12) and no request is in flight."""
    page.wait_for_function(f"""() => {{ const e = {[float(x) for x in expected]!r}; const v = document.getElementById('loaded-deflection').dataset.value;
        if (document.body.dataset.busy !== 'false' || !v || v === 'null') return false;
        return JSON.parse(v).every((x, i) => Math.abs(x - e[i]) <= 1e-12); }}""", timeout=20000)


def test_the_panels_loaded_toggle_and_wrench_drive_the_deflected_robot():
    """Issue 29: the panel had no loaded toggle and its wrench set only the linear readout. Here
    the box is ticked, N typed and the wrench changed on the page; the Meshcat frame's deflected
    robot sits where Pinocchio puts the arm at q + N δq, δq from ``robot.equilibrium`` of a robot
    loaded afresh at the wrench typed, and the readout shows that equilibrium."""
    import json

    from playwright.sync_api import sync_playwright

    assert os.path.exists(CHROMIUM), "the browser tests need Debian's chromium"
    arm, oracle = stiffpin.load(MODELS / "planar_arm.urdf"), stiffpin.load(MODELS / "planar_arm.urdf")
    q = {"shoulder": 0.4, "elbow": -0.8}
    with viz.InteractiveViewer(arm) as viewer, sync_playwright() as p:
        viewer.show(q)
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS, headless=True)
        try:
            page = browser.new_context(viewport={"width": 1100, "height": 800}).new_page()
            page.goto(viewer.page_url)
            page.wait_for_function("() => document.body.dataset.busy === 'false' && document.getElementById('rank').textContent !== ''")
            assert page.get_attribute("#loaded", "hidden") is not None and not page.is_checked("#loaded-on")
            page.check("#loaded-on")  # under the default wrench, the ellipsoid's F along -z
            _wait_for_loaded_readout(page, oracle.equilibrium(q, wrench=viewer.state.wrench).deflection)
            page.fill("#exaggerate", str(N))
            page.dispatch_event("#exaggerate", "change")
            wrench = [0.0, -200.0, -100.0, 0.0, 0.0, 0.0]
            for i, w in enumerate(wrench):
                page.fill(f"#w-{i}", str(w))
                page.dispatch_event(f"#w-{i}", "change")
            expected = oracle.equilibrium(q, wrench=wrench)
            _wait_for_loaded_readout(page, expected.deflection)
            assert viewer.state.exaggerate == N and viewer.state.wrench == tuple(wrench)
            assert f"x {N:g}" in page.text_content("#loaded-description") and "(stable)" in page.text_content("#loaded-deflection")
            np.testing.assert_allclose(json.loads(page.get_attribute("#deflection", "data-value")),
                                       oracle.analyze(q).deflection(wrench), rtol=1e-12)  # the linear readout, same wrench
            # the drawn placements, read back from the Meshcat frame's three.js scene
            q_drawn = np.asarray(expected.commands) + N * (np.asarray(expected.configuration) - np.asarray(expected.commands))
            model, gmodel = oracle.model, viewer.visualizer.visual_model
            data, gdata = model.createData(), gmodel.createData()
            pin.forwardKinematics(model, data, q_drawn)
            pin.updateGeometryPlacements(model, data, gmodel, gdata)
            frame = next(f for f in page.frames if f.url.startswith(viewer.url))
            ball = ["meshcat", "stiffpin", "loaded", "endpoint"]
            marker = _marker_of(expected, N)
            frame.wait_for_function(f"""() => {{ const n = typeof viewer !== 'undefined' && ({NODE})({ball!r});
                return n && Math.abs(n.object.matrix.elements[12] - {float(marker[0, 3])!r}) < 1e-9
                    && Math.abs(n.object.matrix.elements[13] - {float(marker[1, 3])!r}) < 1e-9; }}""", timeout=30000)
            for i, g in enumerate(gmodel.geometryObjects):
                drawn = _frame_world(frame, ["meshcat", "stiffpin", "loaded", "robot", "visuals", g.name])
                np.testing.assert_allclose(drawn, gdata.oMg[i].homogeneous, atol=1e-9, err_msg=g.name)
            np.testing.assert_allclose(_frame_world(frame, ball), marker, atol=1e-9)
            assert frame.evaluate(f"() => ({NODE})(['meshcat', 'stiffpin', 'loaded']).object.visible") is True
            page.uncheck("#loaded-on")  # off: hidden in the scene, gone from the readout
            page.wait_for_function("() => document.body.dataset.busy === 'false' && document.getElementById('loaded').hidden")
            frame.wait_for_function(f"() => ({NODE})(['meshcat', 'stiffpin', 'loaded']).object.visible === false", timeout=10000)
            assert viewer.state.loaded is False
        finally:
            browser.close()


def _marker_of(loaded, factor) -> np.ndarray:
    """p0 + N (p - p0), turned by exp(N log(R R0^T)) from R0, from the result alone."""
    T0, T = np.asarray(loaded.unloaded_placement), np.asarray(loaded.placement)
    out = np.eye(4)
    out[:3, :3] = pin.exp3(factor * pin.log3(T[:3, :3] @ T0[:3, :3].T)) @ T0[:3, :3]
    out[:3, 3] = T0[:3, 3] + factor * (T[:3, 3] - T0[:3, 3])
    return out


def test_the_page_says_in_one_line_when_the_load_is_past_the_bifurcation(tmp_path):
    """The hinge rod (k = 150 N·m/rad, L = 0.8 m, P_cr = k/L) under 1.2 P_cr along its axis: no
    equilibrium on the loading path; the readout says so in one line, the deflected robot is
    hidden, the unloaded robot stays, and the server keeps answering."""
    import sys

    from playwright.sync_api import sync_playwright

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "scripts"))
    import loaded_examples

    rod = stiffpin.load(loaded_examples.hinge_urdf(tmp_path, 150.0, 0.8, 1e7))
    P_cr = 150.0 / 0.8
    with viz.InteractiveViewer(rod) as viewer, sync_playwright() as p:
        viewer.show({"hinge": 0.0})
        viewer.set(loaded=True, exaggerate=2, wrench=[-0.5 * P_cr, 0, 0, 0, 0, 0])
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS, headless=True)
        try:
            page = browser.new_context(viewport={"width": 1100, "height": 800}).new_page()
            page.goto(viewer.page_url)
            page.wait_for_function("() => document.body.dataset.busy === 'false' && !document.getElementById('loaded').hidden")
            assert page.is_checked("#loaded-on") and page.input_value("#exaggerate") == "2"
            page.fill("#w-0", str(-1.2 * P_cr))
            page.dispatch_event("#w-0", "change")
            page.wait_for_function("() => document.body.dataset.busy === 'false' && document.getElementById('loaded-deflection').dataset.error === 'true'",
                                   timeout=20000)
            text = page.text_content("#loaded-deflection")
            assert text.startswith("no loaded equilibrium here:") and "bifurcation" in text and "\n" not in text
            assert page.is_hidden("#message")  # not a refused request
            frame = next(f for f in page.frames if f.url.startswith(viewer.url))
            frame.wait_for_function(f"() => typeof viewer !== 'undefined' && ({NODE})(['meshcat', 'stiffpin', 'loaded']) !== null", timeout=30000)
            frame.wait_for_function(f"() => ({NODE})(['meshcat', 'stiffpin', 'loaded']).object.visible === false", timeout=10000)
            page.fill("#w-0", str(-0.5 * P_cr))  # below it again: drawn, the server still answering
            page.dispatch_event("#w-0", "change")
            _wait_for_loaded_readout(page, rod.equilibrium({"hinge": 0.0}, wrench=[-0.5 * P_cr, 0, 0, 0, 0, 0]).deflection)
            frame.wait_for_function(f"() => ({NODE})(['meshcat', 'stiffpin', 'loaded']).object.visible === true", timeout=10000)
        finally:
            browser.close()
