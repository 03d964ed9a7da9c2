"""The viewer serves only its page, to its own address, and only the URDF's meshes (issue 17, 6).

``--host ""`` bound every interface and printed ``http://:7000/``; ``--port 99999`` listened on
another port than it printed; ``--host no-such-host.invalid`` hung for minutes; nothing checked
Host or Origin, so a DNS-rebinding page could open the websocket and read the scene; meshes named
by absolute path, ``file://`` or ``package://`` anywhere up five parents were read and embedded.
Every socket here is on 127.0.0.1.
"""

from __future__ import annotations

import http.client
import socket
import threading
from pathlib import Path

import pytest
from cli_helpers import one_line_status_2

import stiffpin
from stiffpin.cli import main
from stiffpin.viz import server as viz_server
from stiffpin.viz.hosts import allowed_host
from stiffpin.viz.meshes import allowed_meshes, geometry_models, package_root
from stiffpin.viz.server import ViewerError, check_address

ROOT = Path(__file__).resolve().parent.parent
ARM = str(ROOT / "models" / "planar_arm.urdf")




# -- the address -------------------------------------------------------------------------------


@pytest.mark.parametrize("host", ["", "   "])
def test_an_empty_host_is_refused(host):
    with pytest.raises(ViewerError, match="give an address"):
        check_address(host, None)


@pytest.mark.parametrize("port", [0, -1, 65536, 99999, 1.5, True])
def test_a_port_outside_1_to_65535_is_refused(port):
    with pytest.raises(ViewerError, match="1 to 65535"):
        check_address("127.0.0.1", port)


def test_valid_addresses_pass_unchanged():
    assert check_address("127.0.0.1", 7000) == ("127.0.0.1", 7000)
    assert check_address("[::1]", 65535) == ("::1", 65535)
    assert check_address("localhost", None) == ("localhost", None)


@pytest.mark.parametrize("argv, fragment", [(["--host", ""], "give an address"), (["--port", "99999"], "1 to 65535")])
def test_cli_view_refuses_a_bad_address_before_loading_the_robot(capsys, monkeypatch, argv, fragment):
    import stiffpin.cli.view as view

    monkeypatch.setattr(view, "load_robot", lambda args: pytest.fail("the robot was loaded"))
    one_line_status_2(capsys, ["view", ARM, *argv], fragment)


def test_a_host_that_does_not_resolve_in_time_is_refused_in_time(monkeypatch):
    resolving, release = threading.Event(), threading.Event()

    def hanging_resolver(*args, **kwargs):
        resolving.set()
        release.wait(60)
        raise socket.gaierror("too late")

    monkeypatch.setattr(viz_server, "RESOLVE_TIMEOUT", 0.3)
    monkeypatch.setattr(socket, "getaddrinfo", hanging_resolver)
    try:
        with pytest.raises(ViewerError, match="did not resolve within 0.3 s"):
            check_address("slow.example", None)
        # refused while the resolver still hangs: the refusal did not wait for the resolver
        assert resolving.is_set() and any(t.name == "stiffpin-resolve" and t.is_alive() for t in threading.enumerate())
    finally:
        release.set()


def test_a_host_that_does_not_exist_is_refused(monkeypatch):
    def no_such_host(*args, **kwargs):
        raise socket.gaierror(socket.EAI_NONAME, "Name or service not known")

    monkeypatch.setattr(socket, "getaddrinfo", no_such_host)
    with pytest.raises(ViewerError, match="cannot resolve"):
        check_address("no-such-host.invalid", None)


# -- Host and Origin ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "value, ok",
    [
        ("127.0.0.1:7000", True),
        ("localhost:7000", True),
        ("LOCALHOST:7000", True),
        ("[::1]:7000", True),
        ("10.1.2.3:7000", True),  # an IP literal cannot be rebound
        ("127.0.0.1:7001", False),
        ("127.0.0.1", False),
        ("evil.example:7000", False),
        ("localhost.evil.example:7000", False),
        ("", False),
        (None, False),
    ],
)
def test_allowed_host_on_a_loopback_server(value, ok):
    assert allowed_host(value, "127.0.0.1", 7000) is ok


def test_a_wildcard_server_accepts_its_own_names_only():
    names = frozenset({"0.0.0.0", "mybox"})
    assert allowed_host("mybox:80", "0.0.0.0", 80, names)
    assert allowed_host("mybox", "0.0.0.0", 80, names)
    assert not allowed_host("localhost:80", "0.0.0.0", 80, names)
    assert not allowed_host("evil.example", "0.0.0.0", 80, names)


def _request(port: int, host: str, origin: str | None = None, path: str = "/static/", websocket: bool = False) -> int:
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    try:
        connection.putrequest("GET", path, skip_host=True)
        headers = {"Host": host}
        if origin is not None:
            headers["Origin"] = origin
        if websocket:
            headers.update({"Upgrade": "websocket", "Connection": "Upgrade", "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ==", "Sec-WebSocket-Version": "13"})
        for key, value in headers.items():
            connection.putheader(key, value)
        connection.endheaders()
        return connection.getresponse().status
    finally:
        connection.close()


@pytest.mark.slow
def test_the_server_answers_only_requests_that_name_its_address():
    server = viz_server.Server()
    try:
        port = int(server.web_url.rsplit(":", 1)[1].split("/")[0])
        own = f"127.0.0.1:{port}"
        assert _request(port, own) == 200
        assert _request(port, f"localhost:{port}") == 200
        # DNS rebinding: the attacker's name now points at 127.0.0.1; the browser sends it as Host.
        assert _request(port, f"evil.example:{port}") == 403
        assert _request(port, f"evil.example:{port}", path="/", websocket=True, origin=f"http://evil.example:{port}") == 403
        # A cross-site page with the right Host (a plain cross-origin websocket) is refused by Origin.
        assert _request(port, own, path="/", websocket=True, origin=f"http://evil.example:{port}") == 403
        assert _request(port, own, path="/", websocket=True, origin="null") == 403
        # The page itself opens its websocket from its own origin.
        assert _request(port, own, path="/", websocket=True, origin=f"http://{own}") == 101
    finally:
        server.stop()


# -- meshes ------------------------------------------------------------------------------------

MESH_URDF = """<robot name="m">
  <link name="base">
    <visual><geometry><mesh filename="{inside}"/></geometry></visual>
    <visual><geometry><mesh filename="{outside}"/></geometry></visual>
    <collision><geometry><mesh filename="{file_uri}"/></geometry></collision>
    <visual><geometry><mesh filename="package://other_pkg/secret.stl"/></geometry></visual>
    <visual><geometry><mesh filename="package://pkg/meshes/part.stl"/></geometry></visual>
    <visual><geometry><mesh filename="../../secret/secret.stl"/></geometry></visual>
    <visual><geometry><mesh filename="meshes/link.stl"/></geometry></visual>
    <visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="tip"/><axis xyz="0 0 1"/><limit effort="1" velocity="1" lower="-1" upper="1"/></joint>
  <link name="tip"/>
  <stiffpin><joint name="j" stiffness="10"/><endpoint frame="tip"/></stiffpin>
</robot>"""

#: A small valid ASCII STL: one triangle.
STL = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"


@pytest.fixture
def package(tmp_path):
    """``pkg/`` (a ROS package: package.xml, urdf/robot.urdf, meshes/) beside ``secret/`` and
    ``other_pkg/``, which the URDF also names."""
    pkg = tmp_path / "pkg"
    for folder in (pkg / "urdf" / "meshes", pkg / "meshes", tmp_path / "secret", tmp_path / "other_pkg"):
        folder.mkdir(parents=True)
    (pkg / "package.xml").write_text("<package><name>pkg</name></package>")
    (pkg / "meshes" / "part.stl").write_text(STL)
    (pkg / "urdf" / "meshes" / "link.stl").write_text(STL)
    (tmp_path / "secret" / "secret.stl").write_text(STL)
    (tmp_path / "other_pkg" / "secret.stl").write_text(STL)
    (pkg / "meshes" / "escape.stl").symlink_to(tmp_path / "secret" / "secret.stl")
    text = MESH_URDF.format(inside=pkg / "meshes" / "part.stl", outside=tmp_path / "secret" / "secret.stl",
                            file_uri=f"file://{tmp_path / 'secret' / 'secret.stl'}")
    text = text.replace('<visual><geometry><box', '<visual><geometry><mesh filename="../meshes/escape.stl"/></geometry></visual>\n    <visual><geometry><box')
    (pkg / "urdf" / "robot.urdf").write_text(text)
    return tmp_path


def test_the_package_tree_is_the_folder_with_package_xml(package):
    robot = stiffpin.load(package / "pkg" / "urdf" / "robot.urdf")
    assert package_root(robot) == (package / "pkg").resolve()


def test_only_meshes_inside_the_package_tree_are_read(package):
    robot = stiffpin.load(package / "pkg" / "urdf" / "robot.urdf")
    root, skipped = allowed_meshes(robot)
    read = sorted(Path(m.get("filename")).relative_to(package.resolve()).as_posix() for m in root.iter("mesh"))
    assert read == ["pkg/meshes/part.stl", "pkg/meshes/part.stl", "pkg/urdf/meshes/link.stl"]
    reasons = dict(skipped)
    secret = str(package / "secret" / "secret.stl")
    assert reasons == {
        secret: "outside the URDF's package tree",
        f"file://{secret}": "outside the URDF's package tree",
        "package://other_pkg/secret.stl": "not found in the URDF's package tree",
        "../../secret/secret.stl": "outside the URDF's package tree",
        "../meshes/escape.stl": "outside the URDF's package tree",  # a symlink out of the tree
    }
    assert len(list(root.iter("box"))) == 1  # geometry that is not a file stays


def test_a_mesh_folder_given_explicitly_is_read_too(package):
    robot = stiffpin.load(package / "pkg" / "urdf" / "robot.urdf")
    root, skipped = allowed_meshes(robot, [package / "secret"])
    assert [name for name, _ in skipped] == ["package://other_pkg/secret.stl"]
    root, skipped = allowed_meshes(robot, [package / "secret", package])
    assert skipped == []


def test_the_geometry_models_hold_only_the_allowed_meshes(package):
    robot = stiffpin.load(package / "pkg" / "urdf" / "robot.urdf")
    visual, collision = geometry_models(robot)
    paths = sorted(Path(g.meshPath).name for g in visual.geometryObjects if g.meshPath.endswith(".stl"))  # a box is "BOX"
    assert paths == ["link.stl", "part.stl", "part.stl"]
    assert all("secret" not in g.meshPath for g in [*visual.geometryObjects, *collision.geometryObjects])


def test_the_stock_ur5_keeps_its_meshes():
    robot = stiffpin.load("erd:ur5", annotations=ROOT / "models" / "ur5.stiffpin.xml")
    root, skipped = allowed_meshes(robot)
    assert skipped == [] and len(list(root.iter("mesh"))) >= 7


def test_cli_view_says_which_meshes_it_skipped(package, capsys, monkeypatch):
    import stiffpin.viz as viz

    class NoServer:
        def __init__(self, robot, **kwargs):
            raise ViewerError("stopped here: the test needs no server")

    monkeypatch.setattr(viz, "Viewer", NoServer)
    assert main(["view", str(package / "pkg" / "urdf" / "robot.urdf"), "--html", str(package / "x.html")]) == 2
    err = capsys.readouterr().err.splitlines()
    skipped = [line for line in err if line.startswith("stiffpin: skipped mesh")]
    assert len(skipped) == 5 and all("--mesh-dir" in line for line in skipped)
    assert err[-1] == "stiffpin: error: stopped here: the test needs no server"


def test_the_library_viewer_says_which_meshes_it_skipped(package):
    """The library's Viewer lists the meshes it does not draw (Viewer.skipped_meshes) and warns
    once (SkippedMeshWarning); with the folders allowed it neither lists nor warns."""
    import warnings

    import stiffpin.viz as viz
    from stiffpin.exceptions import SkippedMeshWarning

    robot = stiffpin.load(package / "pkg" / "urdf" / "robot.urdf")
    with pytest.warns(SkippedMeshWarning, match=r"is not drawn: .* and 4 more .*mesh_dirs=") as caught:
        viewer = viz.Viewer(robot)
    with viewer:
        assert viewer.skipped_meshes == allowed_meshes(robot)[1] and len(viewer.skipped_meshes) == 5
    assert len([w for w in caught if w.category is SkippedMeshWarning]) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error", SkippedMeshWarning)
        with viz.Viewer(robot, mesh_dirs=[package / "secret", package]) as viewer:
            assert viewer.skipped_meshes == []


def test_cli_view_says_each_skipped_mesh_once_and_no_warning(package, capsys):
    """The command line prints one line a skipped mesh; the library's warning is not printed
    again (the viewer is built: the package's robot is rigid, which only its analysis finds)."""
    assert main(["view", str(package / "pkg" / "urdf" / "robot.urdf"), "--html", str(package / "x.html")]) == 2
    err = capsys.readouterr().err
    assert len([line for line in err.splitlines() if line.startswith("stiffpin: skipped mesh")]) == 5
    assert "SkippedMeshWarning" not in err and "is not drawn" not in err
    assert err.splitlines()[-1].startswith("stiffpin: error: chain to 'tip': the springs and passive joints do not span every twist")
