"""Values that gave tracebacks or silent non-finite results (issue 27, item 7).

``--tcp 1e308 0 0`` was a LinAlgError traceback, ``--tcp 0 0 0 inf 0 0`` a math domain error,
``stiffness(q, tcp=[1e160, 0, 0])`` returned inf and NaN; ``map --dask ucx://...`` and
``tls://...`` were TypeError tracebacks and ``--dask ""`` ran locally without a word;
``--wrench -1e6 0 0 0 0 0`` failed to parse ("expected 6 arguments"). Each is now one line and
exit 2 from the CLI, a StiffpinError from the library.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from cli_helpers import one_line_status_2

import stiffpin
import stiffpin.cli
from stiffpin.exceptions import ConfigurationError, LikelySlipWarning
from stiffpin.spatial import MAX_LENGTH

ROOT = Path(__file__).resolve().parent.parent
ARM = str(ROOT / "models" / "planar_arm.urdf")
Q = ["--q", "shoulder=0.3", "elbow=-0.5"]


@pytest.mark.parametrize("tcp, fragment", [
    (["1e308", "0", "0"], "1e+308"),
    (["0", "0", "0", "inf", "0", "0"], "non-finite"),
    (["1e10", "0", "0"], "1e+10"),
    (["0", "0", "0", "1e300", "0", "0"], "angle"),
])
def test_a_tool_offset_float64_cannot_carry_is_one_line(capsys, tcp, fragment):
    one_line_status_2(capsys, ["analyze", ARM, *Q, "--tcp", *tcp], "tcp", fragment)


@pytest.mark.parametrize("tcp", [[1e160, 0, 0], [0, 0, np.inf], [0, 0, 0, np.nan, 0, 0], [2 * MAX_LENGTH, 0, 0], [0, 0, 0, 0, 0, 1e300]])
def test_the_library_refuses_a_tool_offset_float64_cannot_carry(tcp):
    arm = stiffpin.load(ARM)
    with pytest.raises(ConfigurationError, match="tcp"):
        arm.stiffness({"shoulder": 0.3, "elbow": -0.5}, tcp=tcp)
    result = arm.analyze({"shoulder": 0.3, "elbow": -0.5})
    with pytest.raises(ConfigurationError, match="tcp"):
        result.at_tool(tcp)


def test_a_long_tool_offset_within_the_bound_is_finite_and_warned_of():
    arm = stiffpin.load(ARM)
    with pytest.warns(LikelySlipWarning, match="beyond the robot's reach"):
        K = arm.stiffness({"shoulder": 0.3, "elbow": -0.5}, tcp=[1e3, 0, 0])
    assert np.all(np.isfinite(K))


def test_a_negative_number_in_scientific_notation_is_a_value(capsys):
    assert stiffpin.cli.main(["analyze", ARM, *Q, "--wrench", "-1e6", "0", "0", "0", "0", "-2.5E+1"]) == 0
    out = capsys.readouterr().out
    assert "deflection" in out.lower()


@pytest.mark.parametrize("address, fragment", [
    ("ucx://127.0.0.1:1", "tcp://"),
    ("tls://127.0.0.1:1", "tls://"),
    ("", "--dask"),
    ("   ", "--dask"),
])
def test_a_dask_address_stiffpin_cannot_use_is_one_line(capsys, tmp_path, address, fragment):
    one_line_status_2(capsys, ["map", ARM, "--grid", "shoulder=-1:1:3", "--quiet", "--out", str(tmp_path / "m.npz"), "--dask", address], fragment)
    assert not (tmp_path / "m.npz").exists()


ONE_JOINT = """<robot name="one"><link name="base"/><link name="arm"><visual><geometry><mesh filename="/nowhere/arm.stl"/></geometry></visual></link>
<link name="tool0"/><joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>
<limit effort="1" velocity="1" lower="-2" upper="2"/></joint><joint name="t" type="fixed"><parent link="arm"/><child link="tool0"/>
<origin xyz="0.5 0 0"/></joint><stiffpin><joint name="j" stiffness="1e3"/><endpoint frame="tool0"/></stiffpin></robot>"""


def test_the_skeleton_of_a_one_joint_robot_whose_mesh_is_skipped():
    """Pinocchio hands a (6,) Jacobian for nv = 1: the skeleton's axis was an IndexError traceback."""
    import pinocchio as pin

    from stiffpin.viz.meshes import allowed_meshes
    from stiffpin.viz.viewer import add_skeleton

    robot = stiffpin.load(ONE_JOINT)
    root, skipped = allowed_meshes(robot, ())
    assert [name for name, _ in skipped] == ["/nowhere/arm.stl"]
    visual = pin.GeometryModel()
    add_skeleton(robot, visual)
    axis = next(g for g in visual.geometryObjects if g.name == "skeleton_j_axis")
    # the axis cylinder (along its local z) lies along the joint's axis, y
    np.testing.assert_allclose(abs(axis.placement.rotation[:, 2] @ [0, 1, 0]), 1.0, rtol=0, atol=1e-12)


def test_a_compensation_target_float64_cannot_carry_is_one_line(tmp_path, capsys):
    targets = tmp_path / "t.csv"
    targets.write_text("x,y,z,roll,pitch,yaw\n0.5,0.2,0.05,0,0,0\n1e308,0,0,0,0,0\n")
    one_line_status_2(capsys, ["compensate", ARM, str(targets), "--out", str(tmp_path / "c.csv")], "t.csv: line 3", "1e+308")
    assert not (tmp_path / "c.csv").exists()
