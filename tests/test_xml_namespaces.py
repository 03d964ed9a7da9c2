"""The XML stiffpin checks is the XML Pinocchio reads (issue 27, item 1).

Pinocchio reads a URDF through urdfdom and TinyXML, which know no namespaces: ``<joint
xmlns="urn:x">`` is a joint to it, ``<x:joint xmlns:x="urn:x">`` is an element named "x:joint"
(ignored), ``x:xyz=`` is not ``xyz=``. lxml put the first in the namespace "urn:x", so stiffpin's
checks did not see it while Pinocchio did: 6000 namespaced joints crashed Pinocchio (SIGSEGV)
past the joint count, a namespaced ``<mesh>`` went around the mesh allow-list, a namespaced
``<axis xyz="0 0 1e-200">`` around the axis check (K_xx 7.5e7 instead of 9.4e5) and a
namespaced ``<origin xyz="5e300 0 0">`` around the length bound (a LinAlgError traceback).

The proof, element by element: for each way an element can be written, Pinocchio reading the
raw text and Pinocchio reading the tree the checks saw build the same model (joint names, types,
placements, axes, limits) and the same geometry, and the checked tree holds exactly the joints,
links and meshes Pinocchio built.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from cli_helpers import one_line_status_2
from lxml import etree

import stiffpin
from stiffpin.annotations import MAX_JOINTS, UrdfTree, parse_xml
from stiffpin.compliant import plain_urdf
from stiffpin.exceptions import AnnotationError, LimitError

LIMIT = '<limit effort="1" velocity="1" lower="-2" upper="2"/>'


def arm(shoulder: str = "", elbow_axis: str = '<axis xyz="0 0 1"/>', extra: str = "", root: str = "", springs: str = "") -> str:
    """A two-joint arm (the planar arm's geometry) with pieces swapped in for the test."""
    shoulder = shoulder or f'<joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>{LIMIT}</joint>'
    return (f'<robot name="arm" {root}><link name="base"/><link name="upper"/><link name="fore"/>{shoulder}'
            f'<joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0.5 0 0"/>{elbow_axis}{LIMIT}</joint>'
            f'<link name="tool0"/><joint name="tool_joint" type="fixed"><parent link="fore"/><child link="tool0"/><origin xyz="0.4 0 0"/></joint>'
            f'{extra}<stiffpin><joint name="shoulder" stiffness="2e4"/><joint name="elbow" stiffness="1e4"/>{springs}'
            '<endpoint frame="tool0"/></stiffpin></robot>')


def without_block(text: str) -> str:
    root = etree.fromstring(text.encode())
    for block in root.findall("stiffpin"):
        root.remove(block)
    return etree.tostring(root).decode()


def model_summary(model: pin.Model) -> list:
    """Joint names, kinds, placements, axes (a probe of each joint's motion) and limits."""
    data = model.createData()
    out = []
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        v = np.zeros(model.nv)
        v[joint.idx_v] = 1.0
        pin.forwardKinematics(model, data, pin.neutral(model), v)
        out.append((model.names[jid], joint.shortname(), model.jointPlacements[jid].homogeneous, data.v[jid].vector,
                    model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q]))
    return out


def assert_same_models(a: pin.Model, b: pin.Model) -> None:
    sa, sb = model_summary(a), model_summary(b)
    assert [s[:2] for s in sa] == [s[:2] for s in sb]
    for x, y in zip(sa, sb):
        for u, w in zip(x[2:], y[2:]):
            np.testing.assert_allclose(u, w, rtol=0, atol=1e-12)


#: Each way an element may be written: (name, URDF text). Namespaced and prefixed joints, axes,
#: origins, limits, a namespaced root, a prefixed attribute, an undeclaring xmlns="".
VARIANTS = {
    "plain": arm(),
    "default-namespace joint": arm(shoulder=f'<joint xmlns="urn:x" name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>'
                                   f'<axis xyz="0 1 0"/>{LIMIT}</joint>'),
    "default-namespace axis": arm(elbow_axis='<axis xmlns="urn:x" xyz="0 1 0"/>'),
    "default-namespace origin and limit": arm(shoulder='<joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>'
                                              '<origin xmlns="urn:x" xyz="0 0 0.3" rpy="0.1 0 0"/><axis xyz="0 0 1"/>'
                                              '<limit xmlns="urn:y" effort="1" velocity="1" lower="-0.5" upper="0.7"/></joint>'),
    "namespaced root": arm(root='xmlns="urn:x"'),
    "prefixed joint": arm(extra='<x:joint xmlns:x="urn:x" name="ghost" type="revolute"><x:parent link="fore"/><x:child link="tool0"/>'
                                f'{LIMIT}</x:joint>'),
    "prefixed axis": arm(elbow_axis='<x:axis xmlns:x="urn:x" xyz="0 1 0"/>'),
    "prefixed attribute": arm(elbow_axis='<axis xmlns:x="urn:x" x:xyz="0 1 0" xyz="1 0 0"/>'),
    "undeclared default": arm(root='xmlns="urn:x"', elbow_axis='<axis xmlns="" xyz="0 1 0"/>'),
}


def checked_joints(tree) -> dict:
    """The joints as stiffpin's checks read them: {name: (type, 4x4 origin, unit axis, lower, upper)}."""
    from stiffpin.spatial import transform_from_xyz_rpy

    def numbers(element, attr, default):
        return [float(v) for v in element.get(attr).split()] if element is not None and element.get(attr) is not None else default

    out = {}
    for joint in tree.getroot().findall("joint"):
        origin, axis, limit = joint.find("origin"), joint.find("axis"), joint.find("limit")
        xyz = np.array(numbers(axis, "xyz", [1.0, 0.0, 0.0]))
        out[joint.get("name")] = (joint.get("type"), transform_from_xyz_rpy(numbers(origin, "xyz", [0.0] * 3), numbers(origin, "rpy", [0.0] * 3)),
                                  xyz / np.linalg.norm(xyz), float(limit.get("lower")) if limit is not None else None,
                                  float(limit.get("upper")) if limit is not None else None)
    return out


@pytest.mark.parametrize("name", sorted(VARIANTS))
def test_the_checks_read_every_joint_as_pinocchio_reads_it(name):
    text = VARIANTS[name]
    tree = parse_xml(text=text)
    raw = pin.buildModelFromXML(without_block(text))
    assert_same_models(raw, pin.buildModelFromXML(plain_urdf(tree).decode()))
    seen = checked_joints(tree)
    fixed = {f.name for f in raw.frames if f.type == pin.FIXED_JOINT and f.name != "universe"}
    assert set(seen) == {raw.names[j] for j in range(1, raw.njoints)} | fixed
    assert set(UrdfTree.from_xml(tree, "<string>").joint_types) == set(seen)
    data = raw.createData()
    for jid in range(1, raw.njoints):
        jtype, origin, axis, lower, upper = seen[raw.names[jid]]
        joint = raw.joints[jid]
        np.testing.assert_allclose(raw.jointPlacements[jid].homogeneous, origin, rtol=0, atol=1e-12)
        v = np.zeros(raw.nv)
        v[joint.idx_v] = 1.0
        pin.forwardKinematics(raw, data, pin.neutral(raw), v)
        np.testing.assert_allclose(data.v[jid].angular if jtype in ("revolute", "continuous") else data.v[jid].linear, axis, rtol=0, atol=1e-12)
        np.testing.assert_allclose([raw.lowerPositionLimit[joint.idx_q], raw.upperPositionLimit[joint.idx_q]], [lower, upper], rtol=0, atol=0)
    assert_same_models(stiffpin.load(text).model, raw)


def test_a_default_namespace_does_not_hide_joints_from_the_joint_count():
    links = "".join(f'<link name="l{i}"/>' for i in range(MAX_JOINTS + 2))
    joints = "".join(f'<joint xmlns="urn:x" name="j{i}" type="fixed"><parent link="l{i}"/><child link="l{i + 1}"/></joint>'
                     for i in range(MAX_JOINTS + 1))
    with pytest.raises(LimitError, match="joints"):
        UrdfTree.from_xml(parse_xml(text=f'<robot name="r">{links}{joints}</robot>'), "<string>")


def test_a_namespaced_tiny_axis_is_refused_like_a_plain_one():
    with pytest.raises(AnnotationError, match="axis"):
        stiffpin.load(arm(elbow_axis='<axis xmlns="urn:x" xyz="0 0 1e-200"/>'))


def test_a_namespaced_far_origin_is_refused_in_one_line(tmp_path, capsys):
    path = tmp_path / "far.urdf"
    path.write_text(arm(shoulder='<joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>'
                              f'<origin xmlns="urn:x" xyz="5e300 0 0"/><axis xyz="0 0 1"/>{LIMIT}</joint>'))
    one_line_status_2(capsys, ["analyze", str(path)], "xyz", "5e300")


def test_a_namespaced_mesh_goes_through_the_allow_list(tmp_path):
    from stiffpin.viz.meshes import allowed_meshes

    secret = tmp_path / "secret" / "part.stl"
    secret.parent.mkdir()
    secret.write_text("solid s\nendsolid s\n")
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "arm.urdf").write_text(arm(extra=f'<link name="shown"><visual><geometry><mesh xmlns="urn:x" filename="{secret}"/></geometry></visual></link>'
                                            '<joint name="shown_joint" type="fixed"><parent link="fore"/><child link="shown"/></joint>'))
    robot = stiffpin.load(pkg / "arm.urdf")
    root, skipped = allowed_meshes(robot, ())
    assert skipped == [(str(secret), "outside the URDF's package tree")]
    assert not [m for m in root.iter() if isinstance(m.tag, str) and m.tag.endswith("mesh")]


def test_entity_declarations_are_refused_as_urdfdom_does_not_expand_them():
    text = '<!DOCTYPE robot [<!ENTITY axis "0 0 1e-200">]>' + arm(elbow_axis='<axis xyz="&axis;"/>')
    with pytest.raises(AnnotationError, match="ENTITY"):
        stiffpin.load(text)


def test_a_namespaced_annotation_file_is_recognised_as_one(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(without_block(arm()))
    (tmp_path / "arm.xml").write_text('<stiffpin xmlns="urn:x" robot="arm.urdf"><joint name="shoulder" stiffness="2e4"/>'
                                      '<joint name="elbow" stiffness="1e4"/><endpoint frame="tool0"/></stiffpin>')
    robot = stiffpin.load(tmp_path / "arm.xml")
    np.testing.assert_allclose(robot.compliance({"shoulder": 0.1, "elbow": 0.2}), stiffpin.load(arm()).compliance({"shoulder": 0.1, "elbow": 0.2}),
                               rtol=1e-12, atol=0)


#: Numbers where Python's float and urdfdom's C++ stream disagree, or nearly: (axis xyz, limit lower).
NUMBERS = [
    ("0,0,1", "-1"), ("0 1_0 0", "-1"), ("0\t0 1", "-1"), ("0 0 1", "-1 "), ("0 0 1", " -1"), ("0 0 +1e+0", "+.5"),
    ("0 0 1.", "-1."), ("0 0 0x1", "-1"), ("0 0 1", "-1e999"), ("0 0 1", "-1.5e-400"), ("0 0 \u0661", "-1"), ("0 0 inf", "-1"),
    ("0 0 1", "nan"), ("0  0   1", "-1"), (" 0 0 1 ", "-1"), ("0 0 1 0", "-1"),
]


@pytest.mark.parametrize("axis, lower", NUMBERS)
def test_urdf_numbers_are_read_as_urdfdom_reads_them(axis, lower):
    """stiffpin refuses a URDF number exactly where urdfdom does, and where both read it they
    read the same value (the checks run on what Pinocchio builds)."""
    elbow = f'<axis xyz="{axis}"/>'
    text = arm(elbow_axis=elbow).replace('<limit effort="1" velocity="1" lower="-2" upper="2"/></joint><link name="tool0"/>',
                                        f'<limit effort="1" velocity="1" lower="{lower}" upper="2"/></joint><link name="tool0"/>')
    assert f'lower="{lower}"' in text
    try:
        raw = pin.buildModelFromXML(without_block(text))
    except ValueError:
        raw = None
    if raw is None:
        with pytest.raises(AnnotationError, match='<joint name="elbow">'):
            stiffpin.load(text)
    else:
        assert_same_models(stiffpin.load(text).model, raw)
