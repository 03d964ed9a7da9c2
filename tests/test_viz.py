"""stiffpin.viz without a browser: the drawn geometry, the server's binding and lifetime, the CLI.

The browser tests (tests/test_viz_browser.py) check that what is described here is what a page
shows.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import stiffpin
from stiffpin import viz
from stiffpin.cli import main
from stiffpin.cli.view import read_path
from stiffpin.viz import meshes, scene

MODELS = Path(__file__).resolve().parent.parent / "models"
ARM = str(MODELS / "planar_arm.urdf")
GOUGH_A = str(MODELS / "gough_a.urdf")
GOUGH_B = str(MODELS / "gough_b.urdf")


@pytest.fixture(scope="module")
def arm():
    return stiffpin.load(ARM)


@pytest.fixture(scope="module")
def arm_viewer(arm):
    viewer = viz.show(arm, {"shoulder": 0.4, "elbow": -0.8})
    yield viewer
    viewer.close()


def _listening(port: int) -> list[str]:
    """Local addresses (hex, as in /proc/net/tcp*) with a socket listening on ``port``."""
    out = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as fh:
            for line in fh.readlines()[1:]:
                fields = line.split()
                address, state = fields[1], fields[3]
                if state == "0A" and int(address.rsplit(":", 1)[1], 16) == port:
                    out.append(address.rsplit(":", 1)[0])
    return out


# -- geometry --------------------------------------------------------------------------------------


def test_ellipsoid_matrix_maps_unit_sphere_to_scaled_compliance_image():
    # M M^T = s^2 C^2 for C = R diag(c) R^T: the image of the unit sphere is {s C u : |u| = 1}.
    rng = np.random.default_rng(4)
    for _ in range(20):
        Q, _ = np.linalg.qr(rng.standard_normal((3, 3)))
        c = np.exp(rng.uniform(-12, -3, 3))
        s = 10 ** rng.uniform(0, 5)
        M = scene.ellipsoid_matrix(c, Q, s)
        C = (Q * c) @ Q.T
        np.testing.assert_allclose(M @ M.T, s**2 * C @ C, rtol=1e-10, atol=1e-14 * s**2 * c.max() ** 2)
        assert np.linalg.det(M) > 0


def test_drawn_translational_ellipsoid_is_force_times_compliance_block(arm):
    result = arm.analyze({"shoulder": 0.4, "elbow": -0.8})
    scale = viz.EllipsoidScale(force=2000.0, torque=200.0)
    nodes = viz.drawing(result, scale, arm.characteristic_length).nodes
    T, visible = nodes["ellipsoid/translational/shape"]
    assert visible
    C_tt = np.asarray(result.compliance)[:3, :3]
    M = T[:3, :3]
    np.testing.assert_allclose(M @ M.T, (2000.0 * C_tt) @ (2000.0 * C_tt), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(T[:3, 3], result.placement[:3, 3], atol=1e-12)
    T_r, _ = nodes["ellipsoid/rotational/shape"]
    C_rr = np.asarray(result.compliance)[3:, 3:]
    np.testing.assert_allclose(T_r[:3, :3] @ T_r[:3, :3].T, (200.0 * C_rr) @ (200.0 * C_rr), rtol=1e-9, atol=1e-14)


def test_auto_scale_is_a_round_number_keeping_the_ellipsoid_within_a_quarter_of_the_reach(arm):
    result = arm.analyze({"shoulder": 0.4, "elbow": -0.8})
    scale = scene.auto_scale([result], arm.characteristic_length)
    largest = scale.force / result.translational_stiffness()[0].min()
    assert largest <= scene.TRANSLATIONAL_SIZE * arm.characteristic_length
    assert largest > scene.TRANSLATIONAL_SIZE * arm.characteristic_length / 2.5  # the next round number is too big
    mantissa = scale.force / 10 ** np.floor(np.log10(scale.force))
    assert min(abs(mantissa - m) for m in (1, 2, 5)) < 1e-9


@pytest.mark.parametrize(("x", "expected"), [(1.0, 1.0), (7.3, 5.0), (0.0199, 0.01), (2.0, 2.0), (4999.0, 2000.0)])
def test_nice_floor_rounds_down_to_one_two_five(x, expected):
    assert scene.nice_floor(x) == pytest.approx(expected, rel=1e-12)


def test_singular_stiffness_hides_ellipsoids_and_draws_free_rotations_through_their_centre():
    gough = stiffpin.load(GOUGH_A)
    result = gough.analyze(pose=[0, 0, 0.8, 0, 0, 0])
    nodes = viz.drawing(result, viz.EllipsoidScale(1.0, 1.0), gough.characteristic_length).nodes
    assert nodes["ellipsoid/translational/shape"] == (None, False)
    assert nodes["ellipsoid/rotational/shape"] == (None, False)
    shown = [p for p, (_, v) in nodes.items() if v and p.startswith("free_motions/rotations")]
    assert len(shown) == 3 == 6 - result.rank
    for path in shown:
        T, _ = nodes[path]
        np.testing.assert_allclose(T[:3, 3], [0, 0, 1.6], atol=1e-9)  # the README's centre of case A
    assert not any(v for p, (_, v) in nodes.items() if p.startswith("free_motions/translations"))


def test_leg_lines_of_a_gough_leg_run_along_the_leg_and_sum_to_the_platform_stiffness():
    gough = stiffpin.load(GOUGH_B)
    result = gough.analyze(pose=[0.05, 0, 0.82, 0, 0, 0.1])
    lines = scene.leg_lines(result)
    assert set(lines) == {leg.tip for leg in gough.legs}
    for leg in result.legs:
        ((value, direction, point),) = lines[leg.tip]  # a Gough leg resists one wrench: a force along it
        K = np.asarray(leg.stiffness)
        f = K[:3, :3] @ direction
        assert np.linalg.norm(np.cross(f, direction)) < 1e-6 * np.linalg.norm(f)
        # the line passes through the moment's zero: m = (point - origin) x f for that force
        wrench = K @ np.concatenate([direction, np.zeros(3)])
        np.testing.assert_allclose(wrench[3:], np.cross(point - result.placement[:3, 3], wrench[:3]), atol=1e-6 * np.linalg.norm(wrench))


# -- the server and the handle ----------------------------------------------------------------------


def test_server_listens_on_loopback_only_by_default(arm_viewer):
    port = int(arm_viewer.url.rsplit(":", 1)[1].split("/")[0])
    assert _listening(port) == ["0100007F"]  # 127.0.0.1, and no IPv6 or wildcard socket
    zmq_port = int(arm_viewer.server.zmq_url.rsplit(":", 1)[1])
    assert _listening(zmq_port) == ["0100007F"]


def test_library_handle_prints_nothing(arm, capsys):
    with viz.show(arm, {"elbow": 0.3}) as viewer:
        viewer.update({"elbow": 0.4})
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""


def test_update_streams_transforms_without_resending_objects(arm_viewer):
    sent = []
    window = arm_viewer.meshcat.window
    original = window.send

    def record(command):
        sent.append(type(command).__name__)
        return original(command)

    window.send = record
    try:
        result = arm_viewer.update({"shoulder": 0.9, "elbow": 0.2})
    finally:
        window.send = original
    assert "SetObject" not in sent and "SetTransform" in sent
    np.testing.assert_allclose(result.configuration[:2], [0.9, 0.2])


def test_close_stops_the_server_process(arm):
    viewer = viz.show(arm)
    process = viewer.meshcat.window.server_proc
    assert process is viewer.server.process and process.poll() is None
    viewer.close()
    assert process.poll() is not None
    viewer.close()  # idempotent


@pytest.mark.slow
def test_server_exits_when_its_parent_is_killed(tmp_path):
    script = tmp_path / "parent.py"
    script.write_text(
        textwrap.dedent(f"""
        import sys, time, stiffpin, stiffpin.viz as viz
        viewer = viz.show(stiffpin.load({ARM!r}))
        print(viewer.server.process.pid, flush=True)
        time.sleep(60)
    """)
    )
    parent = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    try:
        server_pid = int(parent.stdout.readline())
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait()
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and _alive(server_pid):
            time.sleep(0.1)
        assert not _alive(server_pid)
    finally:
        parent.kill()
        parent.wait()
        parent.stdout.close()


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def test_busy_port_is_a_viewer_error(arm_viewer, arm):
    port = int(arm_viewer.url.rsplit(":", 1)[1].split("/")[0])
    with pytest.raises(viz.ViewerError, match="did not start"):
        viz.show(arm, port=port)


def test_animation_keys_every_configuration_of_a_sweep(arm_viewer, arm):
    kind, configurations = viz.sweep(arm, "elbow", np.linspace(-1, 1, 5), q={"shoulder": 0.2})
    assert kind == "q" and [c["elbow"] for c in configurations] == pytest.approx([-1, -0.5, 0, 0.5, 1])
    sent = []
    window = arm_viewer.meshcat.window
    original = window.send
    window.send = lambda command: (sent.append(command), original(command))[1]
    try:
        results = arm_viewer.animate(configurations, kind=kind)
    finally:
        window.send = original
    animations = [c for c in sent if type(c).__name__ == "SetAnimation"]
    assert len(animations) == 1 and len(results) == 5
    clips = {a["path"]: a["clip"] for a in animations[0].lower()["animations"]}
    tracks = {t["name"]: t for t in clips["/meshcat/stiffpin/ellipsoid/translational/shape"]["tracks"]}
    assert len(tracks[".scale"]["keys"]) == 5 and [k["time"] for k in tracks[".scale"]["keys"]] == [0, 3, 6, 9, 12]
    s = arm_viewer.scale.force
    for key, result in zip(tracks[".scale"]["keys"], results):
        np.testing.assert_allclose(sorted(key["value"]), sorted(s / result.translational_stiffness()[0]), rtol=1e-9)


def test_path_file_reads_poses_with_times(tmp_path):
    gough = stiffpin.load(GOUGH_B)
    path = tmp_path / "path.csv"
    path.write_text("t,x,y,z,roll,pitch,yaw\n0,0,0,0.8,0,0,0\n0.5,0.02,0,0.8,0,0,0.05\n")
    kind, configurations, times = read_path(gough, path)
    assert kind == "pose" and times == [0.0, 0.5]
    np.testing.assert_allclose(configurations[1], [0.02, 0, 0.8, 0, 0, 0.05])


# -- the command line -------------------------------------------------------------------------------


def test_cli_html_export_is_written_and_names_the_scale(tmp_path, capsys):
    out = tmp_path / "arm.html"
    assert main(["view", ARM, "--q", "shoulder=0.4", "elbow=-0.8", "--html", str(out)]) == 0
    text = capsys.readouterr().out
    assert "deflections under a 1000 N force" in text and str(out) in text
    html = out.read_text()
    assert "MeshCat.Viewer" in html and 'fetch("data:application/octet-binary;base64,' in html
    assert not list(tmp_path.glob(".arm.html.*"))  # atomic: no temporary left


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["view", ARM, "--sweep", "elbow=0:1"], "NAME=START:STOP:STEPS"),
        (["view", ARM, "--sweep", "wrist=0:1:3"], "unknown joint 'wrist'"),
        (["view", GOUGH_B, "--sweep", "leg1_act=0:1:3"], "--actuators"),
        (["view", ARM, "--pose", "0", "0", "1", "0", "0", "0"], "cannot reach the pose"),  # serial robots take poses, as analyze
        (["view", ARM, "--force", "-3", "--html", "x.html"], "positive"),
    ],
)
def test_cli_bad_view_input_is_one_line_and_status_2(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_cli_bad_path_file_names_file_and_line(tmp_path, capsys):
    path = tmp_path / "bad.csv"
    path.write_text("shoulder,elbow\n0.1,0.2\n0.3,oops\n")
    assert main(["view", ARM, "--path", str(path), "--html", str(tmp_path / "x.html")]) == 2
    assert f"{path}:3: every value must be a number" in capsys.readouterr().err


@pytest.mark.slow
def test_cli_serves_until_interrupted_and_leaves_no_server():
    code = "import sys; from stiffpin.cli import main; sys.exit(main(sys.argv[1:]))"
    proc = subprocess.Popen([sys.executable, "-c", code, "view", ARM], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        lines = [proc.stdout.readline() for _ in range(3)]
        url = next(line.split()[1] for line in lines if line.startswith("open "))
        port = int(url.rsplit(":", 1)[1].split("/")[0])
        assert _listening(port) == ["0100007F"]
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=20) == 0
        assert "stopped" in proc.stderr.read()
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and _listening(port):
            time.sleep(0.1)
        assert _listening(port) == []
    finally:
        proc.kill()
        proc.wait()
        proc.stdout.close()
        proc.stderr.close()


UR5_ANNOTATIONS = """<stiffpin version="1">
  <joint name="shoulder_pan_joint" stiffness="1e5"/> <joint name="shoulder_lift_joint" stiffness="1e5"/>
  <joint name="elbow_joint" stiffness="5e4"/> <joint name="wrist_1_joint" stiffness="2e4"/>
  <joint name="wrist_2_joint" stiffness="2e4"/> <joint name="wrist_3_joint" stiffness="2e4"/>
  <endpoint frame="ee_link"/>
</stiffpin>"""


@pytest.mark.slow
def test_stock_ur5_collada_meshes_are_sent_whole_part_by_part(tmp_path, monkeypatch):
    import example_robot_data

    from stiffpin.viz.server import import_meshcat

    meshcat = import_meshcat()  # its deprecated pyzmq import warns, and warnings are errors here

    urdf = Path(example_robot_data.getModelPath("ur_description/urdf/ur5_robot.urdf")) / "ur_description/urdf/ur5_robot.urdf"
    annotations = tmp_path / "ur5.xml"
    annotations.write_text(UR5_ANNOTATIONS)
    robot = stiffpin.load(urdf, annotations=annotations)
    sent = []
    original = meshcat.visualizer.ViewerWindow.send
    monkeypatch.setattr(meshcat.visualizer.ViewerWindow, "send", lambda self, command: (sent.append(command), original(self, command))[1])
    q = {"shoulder_lift_joint": -1.2, "elbow_joint": 1.5, "wrist_1_joint": -0.5, "wrist_2_joint": 0.8}
    with viz.show(robot, q) as viewer:
        visuals = viewer.visualizer.visual_model.geometryObjects
        objects = [c.path.lower() for c in sent if type(c).__name__ == "SetObject"]
        for geometry in visuals:
            parts = meshes.mesh_parts(geometry.meshPath)
            prefix = f"/meshcat/pinocchio/visuals/{geometry.name}/part"
            assert sum(p.startswith(prefix) for p in objects) == len(parts)
        forearm = next(g for g in visuals if g.meshPath.endswith("forearm.dae"))
        parts = meshes.mesh_parts(forearm.meshPath)
        assert len(parts) == 4  # four materials in the file, every one sent
        assert len({tuple(np.round(rgba, 3)) for *_, rgba in parts}) >= 3  # with their own colours


def test_host_option_moves_only_the_web_server_off_loopback():
    server = viz.Server(host="0.0.0.0")
    try:
        web_port = int(server.web_url.rsplit(":", 1)[1].split("/")[0])
        zmq_port = int(server.zmq_url.rsplit(":", 1)[1])
        assert _listening(web_port) == ["00000000"]  # every IPv4 interface, as asked
        assert _listening(zmq_port) == ["0100007F"]  # the command socket stays on 127.0.0.1
    finally:
        server.stop()
    assert not server.running


DOC = (Path(__file__).resolve().parent.parent / "docs" / "viewer.md").read_text()


def _doc_view_commands():
    import re

    commands = []
    for block in re.findall(r"```sh\n(.*?)```", DOC, flags=re.S):
        for line in block.splitlines():
            line = line.split("  #")[0].strip()
            if line.startswith("stiffpin view"):
                commands.append(line)
    return commands


def test_the_viewer_doc_shows_view_commands():
    assert len(_doc_view_commands()) >= 5


@pytest.mark.parametrize("command", _doc_view_commands())
def test_viewer_doc_command_runs(command, tmp_path, monkeypatch, capsys):
    import shlex

    (tmp_path / "models").symlink_to(MODELS)
    (tmp_path / "poses.csv").write_text("x,y,z,roll,pitch,yaw\n0,0,0.8,0,0,0\n0.02,0,0.81,0,0,0.05\n")
    monkeypatch.chdir(tmp_path)
    argv = shlex.split(command)[1:]
    if "--html" not in argv:  # serve-forever commands: check them through the static export
        argv += ["--html", "out.html"]
    assert main(argv) == 0, capsys.readouterr().err
    assert (tmp_path / argv[argv.index("--html") + 1]).stat().st_size > 100_000


@pytest.mark.slow
def test_viewer_doc_python_example_runs(tmp_path, monkeypatch, capsys):
    import re

    (tmp_path / "models").symlink_to(MODELS)
    monkeypatch.chdir(tmp_path)
    (block,) = re.findall(r"```python\n(.*?)```", DOC, flags=re.S)
    exec(compile(block, "viewer.md", "exec"), {})
    assert (tmp_path / "arm.html").exists()
    assert capsys.readouterr().out.startswith("http://127.0.0.1:")
