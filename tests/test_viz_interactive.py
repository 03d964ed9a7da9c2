"""The interactive viewer: its Host/Origin checks, its handle, and its page in a real browser.

The page is read back the way a user sees it: a slider moved (by Playwright, by the keyboard),
the readout's numbers (full precision in ``data-value``) and the ellipsoid's matrix in the
Meshcat frame's three.js scene, each against ``robot.analyze`` at the configuration the controls
show, computed here by a robot loaded afresh. Every server and browser started here is stopped here.
"""

from __future__ import annotations

import http.client
import json
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from browser_scene import MATRIX_IN_WORLD, SHAPE

import stiffpin
from stiffpin import viz
from stiffpin.spatial import POSE_COORDINATES
from stiffpin.viz import hosts

MODELS = Path(__file__).resolve().parent.parent / "models"
ARM = MODELS / "planar_arm.urdf"
GOUGH = MODELS / "gough_b.urdf"
HOME = [0.0, 0.0, 0.8, 0.0, 0.0, 0.0]
FORCE = 5000.0  # [N]


def listening(port: int) -> list[str]:
    """Local addresses (hex, as in /proc/net/tcp*) with a socket listening on ``port``."""
    out = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as fh:
            for line in fh.readlines()[1:]:
                address, state = line.split()[1], line.split()[3]
                if state == "0A" and int(address.rsplit(":", 1)[1], 16) == port:
                    out.append(address.rsplit(":", 1)[0])
    return out


# -- the Host and Origin checks (no server) --------------------------------------------------------


@pytest.mark.parametrize(
    ("host", "origin", "allowed"),
    [
        ("127.0.0.1:8123", None, True),
        ("localhost:8123", "http://localhost:8123", True),
        ("127.0.0.1:8123", "http://127.0.0.1:8123", True),
        ("[::1]:8123", None, True),
        ("evil.example:8123", None, False),  # a rebound name
        ("127.0.0.1:8124", None, False),  # another port
        ("127.0.0.1", None, False),  # no port: port 80
        (None, None, False),
        ("127.0.0.1:8123", "http://evil.example:8123", False),
        ("127.0.0.1:8123", "null", False),
        ("127.0.0.1:8123", "file://", False),
        ("127.0.0.1:8123", "http://127.0.0.1:7000", False),  # another local page
        # issue 27: an IP literal is not this page's origin (a page on 127.0.0.2 moved the joints)
        ("127.0.0.1:8123", "http://203.0.113.5:8123", False),
        ("127.0.0.1:8123", "http://127.0.0.2:8123", False),
        ("127.0.0.1:8123", "http://localhost:8123", False),  # another origin for the browser
        ("127.0.0.1:8123", "https://127.0.0.1:8123", False),  # the server speaks http only
        ("127.0.0.1:8123", "http://127.0.0.1:8123/", True),
        ("[::1]:8123", "http://[::1]:8123", True),
    ],
)
def test_host_and_origin_must_name_the_loopback_server(host, origin, allowed):
    assert hosts.request_allowed(host, origin, "127.0.0.1", 8123) is allowed
    assert (hosts.request_refusal(host, origin, "127.0.0.1", 8123) is None) is allowed


def test_a_name_is_accepted_only_where_the_server_serves_it():
    assert not hosts.allowed_host("localhost:80", "192.168.1.5", 80)  # localhost is not that interface
    assert hosts.allowed_host("localhost", "127.0.0.1", 80)
    assert hosts.allowed_host("robothost:9000", "0.0.0.0", 9000, names={"robothost"})
    assert not hosts.allowed_host("other:9000", "0.0.0.0", 9000, names={"robothost"})
    assert hosts.allowed_host("10.1.2.3:9000", "0.0.0.0", 9000)  # an IP literal cannot be rebound


# -- the sliders, no server -------------------------------------------------------------------------


def test_sliders_span_joint_limits_and_the_pose_about_home():
    arm = stiffpin.load(ARM)
    (shoulder, elbow) = viz.controls.joint_sliders(arm, viz.controls.slider_joints(arm), {"shoulder": 0.4, "elbow": -0.8})
    assert (shoulder.name, shoulder.lower, shoulder.upper, shoulder.value) == ("shoulder", -2.8, 2.8, 0.4)
    assert elbow.step == pytest.approx(5.6 / viz.controls.SLIDER_STEPS, rel=1e-15)
    gough = stiffpin.load(GOUGH)
    t, r = viz.controls.pose_ranges(gough, None, None)
    assert t == pytest.approx(0.1 * gough.characteristic_length, rel=1e-15) and r == viz.controls.ROTATION_RANGE
    pose = viz.controls.pose_sliders(HOME, [0.0, 0.0, 1.2, 0.0, 0.0, 0.0], t, r)
    assert [s.name for s in pose] == list(POSE_COORDINATES)
    assert (pose[0].lower, pose[0].upper) == (-t, t)
    assert pose[2].upper == 1.2  # a pose outside the range widens it
    with pytest.raises(stiffpin.StiffpinError, match="translation range must be a positive number"):
        viz.controls.pose_ranges(gough, -0.1, None)


# -- the handle and its server, no browser ------------------------------------------------------------


@pytest.fixture(scope="module")
def arm_handle():
    handle = viz.show(stiffpin.load(ARM), {"shoulder": 0.4, "elbow": -0.8}, force=FORCE)
    yield handle
    handle.close()


def _request(handle, method: str, path: str, host: str | None = None, origin: str | None = None, body=None):
    connection = http.client.HTTPConnection("127.0.0.1", handle.page_server.port, timeout=10)
    try:
        headers = {"Host": host or f"127.0.0.1:{handle.page_server.port}"}
        if origin:
            headers["Origin"] = origin
        data = None if body is None else json.dumps(body).encode()
        if data is not None:
            headers["Content-Type"] = "application/json"
        connection.request(method, path, body=data, headers=headers)
        response = connection.getresponse()
        return response.status, response.read().decode()
    finally:
        connection.close()


@pytest.mark.slow
def test_the_page_server_refuses_a_foreign_host_or_origin(arm_handle):
    port = arm_handle.page_server.port
    assert _request(arm_handle, "GET", "/")[0] == 200
    status, text = _request(arm_handle, "GET", "/", host=f"evil.example:{port}")
    assert status == 403 and "Host" in text
    status, _ = _request(arm_handle, "POST", "/set", origin=f"http://evil.example:{port}", body={"values": {"elbow": 0.1}})
    assert status == 403
    assert arm_handle.state.joints["elbow"] != 0.1  # nothing was applied
    # issue 27: another page on this machine (an IP literal, as Chromium sends it) may not write either
    for foreign in (f"http://127.0.0.2:{port}", f"http://203.0.113.5:{port}", f"http://localhost:{port}"):
        status, text = _request(arm_handle, "POST", "/set", origin=foreign, body={"mode": "q", "values": {"shoulder": 0.4, "elbow": 0.1}})
        assert status == 403 and "Origin" in text
        assert arm_handle.state.joints["elbow"] != 0.1
    status, text = _request(arm_handle, "POST", "/set", origin=f"http://127.0.0.1:{port}", body={"mode": "q", "values": {"shoulder": 0.4, "elbow": 0.1}})
    assert status == 200 and json.loads(text)["state"]["joints"]["elbow"] == 0.1


def _raw_post(handle, body: bytes, length: str) -> tuple[int, str]:
    connection = http.client.HTTPConnection("127.0.0.1", handle.page_server.port, timeout=10)
    try:
        connection.putrequest("POST", "/set")
        connection.putheader("Content-Type", "application/json")
        connection.putheader("Content-Length", length)
        connection.endheaders()
        connection.send(body)
        response = connection.getresponse()
        return response.status, response.read().decode()
    finally:
        connection.close()


@pytest.mark.slow
@pytest.mark.parametrize("body", [{"wrench": 5}, {"visible": [1]}, {"values": [0.1]}, {"wrench": [1, 2, 3]}, {"visible": {"robot": 1}},
                                  {"mode": 3}, {"force": "big"}, {"surprise": 1}])
def test_a_malformed_set_body_is_400_and_changes_nothing(arm_handle, body):
    """Issue 27: these were 500 (a TypeError or AttributeError inside the handle)."""
    before = arm_handle.state
    status, text = _request(arm_handle, "POST", "/set", body=body)
    assert status == 400 and text.count("\n") == 1, (status, text)
    assert arm_handle.state == before


@pytest.mark.slow
def test_hostile_set_requests_get_an_answer_not_a_dropped_connection(arm_handle):
    before = arm_handle.state
    deep = b"[" * 30000 + b"]" * 30000
    assert _raw_post(arm_handle, deep, str(len(deep)))[0] in (400, 413)  # 60 kB: under the body limit
    assert _raw_post(arm_handle, b"{}", "abc")[0] == 400
    assert _raw_post(arm_handle, b"{}", "-5")[0] == 400
    status, text = _request(arm_handle, "POST", "/set", body={"values": {"elbow": int("9" * 400)}})
    assert status == 200 and json.loads(text)["ok"] is False and "finite" in json.loads(text)["state"]["message"]
    assert arm_handle.state.joints == before.joints


@pytest.mark.slow
def test_a_zero_scale_is_refused_not_ignored(arm_handle):
    force = arm_handle.state.force
    status, text = _request(arm_handle, "POST", "/set", body={"force": 0})
    answer = json.loads(text)
    assert status == 200 and answer["ok"] is False and "force scale must be a positive number" in answer["state"]["message"]
    assert arm_handle.state.force == force
    with pytest.raises(stiffpin.ConfigurationError, match="force scale"):
        arm_handle.set(force=0)
    _request(arm_handle, "POST", "/set", body={"force": force})  # a valid request clears the message


@pytest.mark.slow
def test_the_page_server_listens_on_loopback_and_sends_a_page_with_nothing_external(arm_handle):
    assert listening(arm_handle.page_server.port) == ["0100007F"]  # 127.0.0.1, no IPv6 or wildcard socket
    connection = http.client.HTTPConnection("127.0.0.1", arm_handle.page_server.port, timeout=10)
    try:
        connection.request("GET", "/")
        response = connection.getresponse()
        text = response.read().decode()
        csp = response.getheader("Content-Security-Policy")
    finally:
        connection.close()
    assert "default-src 'none'" in csp and "connect-src 'self'" in csp  # the browser loads nothing else
    assert "http" not in text.replace(arm_handle.url, "").replace("http://127.0.0.1:", "")  # no CDN link in the page


@pytest.mark.slow
def test_set_merges_joints_and_an_unreachable_pose_keeps_the_last_valid_scene():
    gough = stiffpin.load(GOUGH)
    with viz.show(gough, pose=HOME) as handle:
        shown = handle.result
        version = handle.state.version
        with pytest.raises(stiffpin.KinematicsError):
            handle.set(pose=[0, 0, 2.5, 0, 0, 0])
        assert handle.result is shown and handle.state.pose == tuple(HOME)  # as asked, not as solved
        assert "reach" in handle.state.message and handle.state.version == version + 1
        answer = handle.apply({"mode": "pose", "values": dict(zip(POSE_COORDINATES, [0.01, 0, 0.8, 0, 0, 0]))})
        assert answer["ok"] and answer["state"]["message"] is None
        np.testing.assert_allclose(handle.state.pose, [0.01, 0, 0.8, 0, 0, 0], atol=1e-12)
    arm = stiffpin.load(ARM)
    with viz.show(arm, {"shoulder": 0.4, "elbow": -0.8}) as handle:
        handle.set(q={"elbow": 0.3})
        assert handle.state.joints == {"shoulder": 0.4, "elbow": 0.3}  # the shoulder kept
        with pytest.raises(TypeError):
            handle.state.joints["elbow"] = 1.0  # the state changes only through the handle
        handle.update({"elbow": 0.3})
        assert handle.state.joints == {"shoulder": 0.0, "elbow": 0.3}  # update() keeps its meaning
        # a page waiting for news is answered when Python moves the robot, not before: the events
        # in order (the page server's thread waits in wait_for_change, which is watched here)
        events, answers, waiting = [], [], threading.Event()
        wait_for_change = handle.wait_for_change

        def watched(since, *args, **kwargs):
            events.append("waiting")
            waiting.set()
            answer = wait_for_change(since, *args, **kwargs)
            events.append("answered")
            return answer

        handle.wait_for_change = watched
        since = handle.answer()["pushed"]
        poller = threading.Thread(target=lambda: answers.append(_request(handle, "GET", f"/state?since={since}")))
        poller.start()
        assert waiting.wait(30) and events == ["waiting"]  # the poll waits: no answer yet
        events.append("set")
        handle.set(q={"elbow": 0.5})
        poller.join(30)
        assert events == ["waiting", "set", "answered"]
        assert answers and json.loads(answers[0][1])["state"]["joints"] == {"shoulder": 0.0, "elbow": 0.5}
        port, thread = handle.page_server.port, handle.page_server.thread
    assert listening(port) == [] and not thread.is_alive()  # close() stopped the page's server


# -- the page in a browser ------------------------------------------------------------------------------


@pytest.fixture
def page(browser):
    context = browser.new_context(viewport={"width": 1100, "height": 700})
    page = context.new_page()
    yield page
    context.close()


def _open(page, handle):
    page.goto(handle.page_url)
    page.wait_for_function("() => document.body.dataset.busy === 'false' && document.getElementById('rank').textContent !== ''")
    frame = next(f for f in page.frames if f.url.startswith(handle.url))
    frame.wait_for_function(f"() => typeof viewer !== 'undefined' && ({MATRIX_IN_WORLD})({SHAPE!r}) !== null", timeout=30000)
    return frame


def _version(page) -> int:
    return int(page.evaluate("() => document.body.dataset.version"))


def _wait_for_answer(page, after: int) -> None:
    page.wait_for_function(f"() => Number(document.body.dataset.version) > {after} && document.body.dataset.busy === 'false'", timeout=15000)


def _move(page, label: str, value: str, enter: bool = False) -> None:
    """Set the control labelled ``label`` (a slider, or with ``enter`` a number entry) and wait for the answer."""
    before = _version(page)
    control = page.get_by_label(label, exact=True)
    control.fill(value)
    if enter:
        control.press("Enter")
    _wait_for_answer(page, before)


def _values(page, selector: str) -> np.ndarray:
    return np.array([float(x) for x in page.eval_on_selector_all(selector, "(cells) => cells.map((c) => c.dataset.value)")])


def _assert_readout_is(page, expected) -> None:
    assert int(page.get_attribute("#rank", "data-value")) == expected.rank
    tv, _ = expected.translational_stiffness()
    rv, _ = expected.rotational_stiffness()
    np.testing.assert_allclose(_values(page, "#translational tbody td:first-child"), tv, rtol=1e-9, atol=0)
    np.testing.assert_allclose(_values(page, "#rotational tbody td:first-child"), rv, rtol=1e-9, atol=0)


def _scene_ellipsoid(frame, target, timeout: float = 15.0) -> np.ndarray:
    """The ellipsoid's matrix in Meshcat's world once it sits at ``target`` [m]."""
    deadline = time.monotonic() + timeout
    while True:
        out = frame.evaluate(MATRIX_IN_WORLD, SHAPE)
        M = np.linalg.solve(np.array(out["scene"]).reshape(4, 4).T, np.array(out["node"]).reshape(4, 4).T)  # column-major
        if np.allclose(M[:3, 3], target, rtol=0, atol=1e-9):
            return M
        assert time.monotonic() < deadline, f"the ellipsoid is at {M[:3, 3]}, not at {target}"
        time.sleep(0.02)


def _assert_ellipsoid_is(M, expected, force) -> None:
    C_tt = np.asarray(expected.compliance)[:3, :3]
    target = (force * C_tt) @ (force * C_tt)
    np.testing.assert_allclose(M[:3, :3] @ M[:3, :3].T, target, rtol=0, atol=1e-9 * np.abs(target).max())
    np.testing.assert_allclose(M[:3, 3], expected.placement[:3, 3], atol=1e-9)


@pytest.mark.browser
@pytest.mark.slow
def test_a_joint_slider_moves_the_arm_and_the_readout_and_ellipsoid_follow(page, arm_handle):
    frame = _open(page, arm_handle)
    _move(page, "elbow [rad]", "1.1")
    q = {name: float(page.get_by_label(f"{name} [rad] value").input_value()) for name in ("shoulder", "elbow")}
    assert abs(q["elbow"] - 1.1) < 0.03  # the slider's step
    expected = stiffpin.load(ARM).analyze(q)
    _assert_readout_is(page, expected)
    _assert_ellipsoid_is(_scene_ellipsoid(frame, expected.placement[:3, 3]), expected, arm_handle.scale.force)
    assert arm_handle.state.joints == q


@pytest.mark.browser
@pytest.mark.slow
def test_keyboard_arrows_move_a_focused_slider(page, arm_handle):
    _open(page, arm_handle)
    slider = page.get_by_label("shoulder [rad]", exact=True)
    start = float(slider.input_value())
    before = _version(page)
    slider.focus()
    page.keyboard.press("ArrowRight")
    page.keyboard.press("ArrowRight")
    _wait_for_answer(page, before)
    page.wait_for_function("() => document.body.dataset.busy === 'false'")
    moved = float(slider.input_value())
    assert moved == pytest.approx(start + 2 * 5.6 / viz.controls.SLIDER_STEPS, abs=5.6 / viz.controls.SLIDER_STEPS + 1e-12)
    assert arm_handle.state.joints["shoulder"] == moved
    # Tab reaches the number entry beside it, and typing a value there moves the robot
    page.keyboard.press("Tab")
    assert page.evaluate("() => document.activeElement.getAttribute('aria-label')") == "shoulder [rad] value"
    before = _version(page)
    page.keyboard.press("Control+A")
    page.keyboard.type("0.25")
    page.keyboard.press("Enter")
    _wait_for_answer(page, before)
    assert arm_handle.state.joints["shoulder"] == 0.25


@pytest.mark.browser
@pytest.mark.slow
def test_a_drag_coalesces_into_one_request_per_answer_and_ends_at_the_last_value(page, arm_handle):
    _open(page, arm_handle)
    calls = []
    original = arm_handle.apply
    arm_handle.apply = lambda request: (calls.append(request), original(request))[1]
    try:
        before = _version(page)
        page.evaluate(
            """() => { const s = document.querySelector("input[type=range][data-name=elbow]");
            for (let k = 0; k < 50; k++) { s.value = -1 + 0.02 * k; s.dispatchEvent(new Event("input")); } }"""
        )
        _wait_for_answer(page, before)
    finally:
        del arm_handle.apply
    assert len(calls) == 2  # the first value at once, then only the latest
    last = float(page.get_by_label("elbow [rad] value").input_value())
    assert calls[-1]["values"]["elbow"] == last == arm_handle.state.joints["elbow"]


@pytest.mark.browser
@pytest.mark.slow
def test_planning_code_drives_the_page_through_the_handle(page, arm_handle):
    _open(page, arm_handle)
    arm_handle.set(q={"shoulder": -0.5, "elbow": 0.7})
    page.wait_for_function("() => document.querySelector('input[type=number][data-name=elbow]').value === '0.7'", timeout=25000)
    assert page.get_by_label("shoulder [rad] value").input_value() == "-0.5"
    _assert_readout_is(page, stiffpin.load(ARM).analyze({"shoulder": -0.5, "elbow": 0.7}))


@pytest.fixture(scope="module")
def gough_handle():
    handle = viz.show(stiffpin.load(GOUGH), pose=HOME)
    yield handle
    handle.close()


def _pose_on_page(page) -> list[float]:
    return [float(page.get_by_label(f"{c} [{'m' if i < 3 else 'rad'}] value").input_value()) for i, c in enumerate(POSE_COORDINATES)]


@pytest.mark.browser
@pytest.mark.slow
def test_a_pose_slider_moves_the_platform_and_the_readout_and_ellipsoid_follow(page, gough_handle):
    frame = _open(page, gough_handle)
    _move(page, "x [m]", "0.05")
    _move(page, "yaw [rad]", "0.1")
    pose = _pose_on_page(page)
    assert abs(pose[0] - 0.05) < 0.002 and abs(pose[5] - 0.1) < 0.004
    expected = stiffpin.load(GOUGH).analyze(pose=pose)
    _assert_readout_is(page, expected)
    _assert_ellipsoid_is(_scene_ellipsoid(frame, expected.placement[:3, 3]), expected, gough_handle.scale.force)
    legs = page.eval_on_selector_all("#legs tbody tr td:first-child", "(cells) => cells.map((c) => c.textContent)")
    assert legs == [leg.tip for leg in expected.legs]
    # the actuator sliders followed: the actuators' values at that pose
    for name in gough_handle.robot.actuators:
        value = float(page.locator(f"input[type=number][data-name={name}]").input_value())
        assert value == pytest.approx(expected.configuration[gough_handle.robot.spaces.user_index(name)], abs=1e-12)


@pytest.mark.browser
@pytest.mark.slow
def test_an_unreachable_pose_is_shown_and_the_scene_keeps_the_last_valid_one(page, gough_handle):
    frame = _open(page, gough_handle)
    shown = gough_handle.result
    readout = _values(page, "#translational tbody td:first-child")
    assert page.locator("#message").is_hidden()
    before = _version(page)
    z = page.get_by_label("z [m] value")
    z.fill("2.5")
    z.press("Enter")
    _wait_for_answer(page, before)
    message = page.locator("#message")
    assert message.is_visible() and "reach" in message.text_content()
    assert page.get_attribute("#message", "role") == "alert"
    assert gough_handle.result is shown
    np.testing.assert_array_equal(_values(page, "#translational tbody td:first-child"), readout)
    _assert_ellipsoid_is(_scene_ellipsoid(frame, shown.placement[:3, 3]), shown, gough_handle.scale.force)
    # back within reach: the message goes
    before = _version(page)
    z.fill("0.8")
    z.press("Enter")
    _wait_for_answer(page, before)
    assert message.is_hidden()


@pytest.mark.browser
@pytest.mark.slow
def test_a_page_of_another_local_address_cannot_move_the_robot(page, arm_handle):
    """Issue 27: in Chromium a page on 127.0.0.2 posted to /set (an IP-literal Origin was taken
    for the page's own) and moved the joints, set the wrench to -1e100, hid the robot."""
    from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

    target = f"http://127.0.0.1:{arm_handle.page_server.port}/set"
    attack = json.dumps({"mode": "q", "values": {"shoulder": 1.0, "elbow": 1.0}, "wrench": [-1e100, 0, 0, 0, 0, 0], "visible": {"robot": False}})
    html = f"""<!doctype html><script>
      window.done = fetch({json.dumps(target)}, {{method: "POST", mode: "no-cors", headers: {{"Content-Type": "text/plain"}},
                                                 body: {json.dumps(attack)}}}).then(() => "sent", (e) => "failed: " + e);
    </script>""".encode()

    class Attacker(BaseHTTPRequestHandler):
        def do_GET(self):  # noqa: N802
            self.send_response(200)
            self.send_header("Content-Type", "text/html")
            self.send_header("Content-Length", str(len(html)))
            self.end_headers()
            self.wfile.write(html)

        def log_message(self, *args):
            """Quiet: the test reads no server log."""

    server = ThreadingHTTPServer(("127.0.0.2", arm_handle.page_server.port), Attacker)  # the same port: an Origin with the right port
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        before = arm_handle.state
        page.goto(f"http://127.0.0.2:{server.server_address[1]}/")
        # fetch() resolves when the answer arrives: the server has handled the request by then
        assert page.evaluate("() => window.done") == "sent"  # the browser did send it (an opaque answer)
        assert arm_handle.state == before  # nothing moved, nothing hidden
    finally:
        server.shutdown()
        server.server_close()


@pytest.mark.browser
@pytest.mark.slow
def test_an_angle_typed_in_degrees_is_shown_as_computed_with_a_note(page, arm_handle):
    """Issue 27: typing 45 left the entry at 45 while the robot was computed at 45 - 14 pi = 1.018 rad."""
    _open(page, arm_handle)
    before = _version(page)
    entry = page.get_by_label("elbow [rad] value")
    entry.fill("45")
    entry.press("Enter")
    _wait_for_answer(page, before)
    computed = 45 - 14 * np.pi
    assert arm_handle.state.joints["elbow"] == pytest.approx(computed, abs=1e-12)
    assert float(entry.input_value()) == pytest.approx(computed, abs=1e-12)
    message = page.locator("#message")
    assert message.is_visible() and "in degrees, give 0.785398 rad" in message.text_content()
    before = _version(page)
    entry.fill("0.5")
    entry.press("Enter")
    _wait_for_answer(page, before)
    assert message.is_hidden() and arm_handle.state.joints["elbow"] == 0.5


@pytest.mark.browser
@pytest.mark.slow
def test_actuator_sliders_move_the_platform_by_direct_kinematics(page, gough_handle):
    _open(page, gough_handle)
    page.get_by_label("its actuators (direct kinematics)").check()
    _move(page, "leg1_act [m]", "0.05")
    robot = gough_handle.robot
    actuators = {a: float(page.locator(f"input[type=number][data-name={a}]").input_value()) for a in robot.actuators}
    assert abs(actuators["leg1_act"] - 0.05) < 0.004
    fresh = stiffpin.load(GOUGH)
    pose, q = fresh.forward_kinematics(actuators, reference=fresh.inverse_kinematics(HOME))
    expected = fresh.analyze(q)
    _assert_readout_is(page, expected)
    assert page.locator("#sliders-pose").is_hidden() and page.locator("#sliders-actuators").is_visible()
    np.testing.assert_allclose(_pose_on_page(page)[:3], pose[:3, 3], atol=1e-9)


@pytest.mark.browser
@pytest.mark.slow
def test_the_wrench_entry_scales_and_toggles_reach_the_readout_and_the_scene(page, arm_handle):
    frame = _open(page, arm_handle)
    arm_handle.set(q={"shoulder": 0.4, "elbow": -0.8})
    page.wait_for_function("() => document.querySelector('input[type=number][data-name=elbow]').value === '-0.8'", timeout=25000)
    before = _version(page)
    page.get_by_label("fx [N]").fill("300")
    page.get_by_label("mz [N·m]").fill("-20")
    page.get_by_label("mz [N·m]").press("Enter")
    _wait_for_answer(page, before)
    page.wait_for_function("() => document.body.dataset.busy === 'false'")
    wrench = np.array([300.0, 0, -arm_handle.scale.force, 0, 0, -20.0])
    expected = stiffpin.load(ARM).analyze({"shoulder": 0.4, "elbow": -0.8})
    shown = np.array(json.loads(page.get_attribute("#deflection", "data-value")))
    np.testing.assert_allclose(shown, expected.deflection(wrench), rtol=1e-9, atol=1e-15)
    # a new force scale redraws the ellipsoid at that scale
    force = 2 * arm_handle.scale.force
    _move(page, "force F [N]", str(force), enter=True)
    assert arm_handle.scale.force == force
    frame.wait_for_function(f"() => ({MATRIX_IN_WORLD})({SHAPE!r}) !== null", timeout=15000)
    _assert_ellipsoid_is(_scene_ellipsoid(frame, expected.placement[:3, 3]), expected, force)
    # a group's box hides it in the scene
    before = _version(page)
    page.get_by_label("translational ellipsoid (magenta)").uncheck()
    _wait_for_answer(page, before)
    path = ["meshcat", "stiffpin", "ellipsoid", "translational"]
    frame.wait_for_function(f"() => ({MATRIX_IN_WORLD})({path!r}).visible === false", timeout=15000)
    assert arm_handle.state.visible["ellipsoid/translational"] is False
    page.get_by_label("translational ellipsoid (magenta)").check()
    frame.wait_for_function(f"() => ({MATRIX_IN_WORLD})({path!r}).visible === true", timeout=15000)


def test_the_readout_shows_leg_working_modes_and_rigid_motions_when_results_carry_them():
    from dataclasses import dataclass, replace

    gough = stiffpin.load(GOUGH)
    result = gough.analyze(pose=HOME)
    plain = viz.readout(result, np.zeros(6))
    modes = [leg.mode for leg in result.legs]  # the working modes parallel results carry (issue 14)
    assert all(isinstance(m, str) and m for m in modes)
    assert [leg["mode"] for leg in plain["legs"]] == modes and plain["rigid_motions"] == []

    @dataclass(frozen=True)
    class LegWithMode:
        tip: str
        rank: int
        mode: str

    moded = replace(result, legs=tuple(LegWithMode(leg.tip, leg.rank, "++-") for leg in result.legs))
    assert [leg["mode"] for leg in viz.readout(moded, np.zeros(6))["legs"]] == ["++-"] * 6

    class WithRigid:
        """A result that also names rigid twists (as compliance results do)."""

        def __getattr__(self, name):
            return getattr(result, name)

        def rigid_screws(self):
            return result.free_screws() or [type("S", (), {"describe": lambda self: "rigid translation along (0, 0, 1)"})()]

    assert viz.readout(WithRigid(), np.zeros(6))["rigid_motions"] == ["rigid translation along (0, 0, 1)"]
    # every number of the readout is the result's, full precision
    tv, tdir = result.translational_stiffness()
    assert plain["translational"]["values"] == [float(x) for x in tv]
    np.testing.assert_array_equal(np.array(plain["translational"]["directions"]).T, tdir)
    np.testing.assert_array_equal(plain["pose"], result.extra["pose"])


@pytest.mark.slow
def test_a_burst_sends_every_command_before_reading_the_replies_and_checks_them(arm_handle):
    from stiffpin.viz.pipelining import PipelinedSocket, burst

    window = arm_handle.meshcat.window
    pipe = PipelinedSocket(arm_handle.server.zmq_url, 10.0)
    try:
        with burst(window, pipe):
            for i in range(5):
                arm_handle.meshcat[f"stiffpin/test/{i}"].set_transform(np.eye(4))
            assert pipe.pending == 5  # all out, no reply read yet
        assert pipe.pending == 0 and window.zmq_socket is not pipe
        arm_handle.meshcat["stiffpin/test"].delete()  # the window's own socket works as before
        pipe.send_multipart([b"set_transform", b"/meshcat/x"])  # two frames: the server refuses it
        with pytest.raises(viz.ViewerError, match="refused a command: error: expected 3 frames"):
            pipe.flush()
    finally:
        pipe.close()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--page-port", "70000"], "--page-port 70000: a TCP port is a whole number from 1 to 65535"),
        (["--pose", "0", "0", "0.8", "0", "0", "0", "--translation-range", "-0.1"], "translation range must be a positive number"),
        (["--pose", "0", "0", "0.8", "0", "0", "0", "--rotation-range", "0"], "rotation range must be a positive number"),
    ],
)
def test_cli_bad_panel_options_are_one_line_and_status_2_before_any_server(argv, message, capsys):
    from stiffpin.cli import main

    robot = GOUGH if "--pose" in argv else ARM
    assert main(["view", str(robot), *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


@pytest.mark.browser
@pytest.mark.slow
def test_the_latency_benchmark_runs_and_its_drag_ends_at_the_last_value():
    """The benchmark must not rot; its numbers are not asserted (targets live in docs/viewer.md)."""
    import subprocess
    import sys

    script = Path(__file__).resolve().parent.parent / "scripts" / "bench_viewer.py"
    out = subprocess.run([sys.executable, str(script), "--trials", "3", "--json"], capture_output=True, text=True, timeout=240)
    assert out.returncode == 0, out.stderr
    numbers = json.loads(out.stdout)
    assert numbers["trials"] == 3 and numbers["latency_ms"]["min"] > 0
    assert numbers["drag"]["ends_at_last_value"] and 1 <= numbers["drag"]["requests"] < numbers["drag"]["inputs"]
