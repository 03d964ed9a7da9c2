"""The viewer's new geometry, without a browser: camera framing, legend, default scales, leg
bars at the platform, and the skeleton of a URDF without visuals (checked against Pinocchio's
own frame placements)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import stiffpin
from stiffpin import viz
from stiffpin.viz import scene
from stiffpin.viz.scene import CAMERA_DIRECTION, CAMERA_FOV, CAMERA_MARGIN, camera_placement, legend_placements, scale_with_sizes, skeleton

MODELS = Path(__file__).resolve().parent.parent / "models"


def _in_view(camera: np.ndarray, target: np.ndarray, point: np.ndarray) -> float:
    """The angle [rad] between the view direction and the direction to ``point``."""
    forward = (target - camera) / np.linalg.norm(target - camera)
    to_point = (point - camera) / np.linalg.norm(point - camera)
    return math.acos(np.clip(forward @ to_point, -1, 1))


def test_the_camera_sees_every_point_with_the_margin_and_no_farther_than_needed():
    rng = np.random.default_rng(18)
    for _ in range(200):
        target = rng.uniform(-1, 1, 3)
        points = target + rng.normal(0, rng.uniform(0.05, 2), (int(rng.integers(1, 20)), 3))
        position, distance = camera_placement(target, points)
        np.testing.assert_allclose(position, target + distance * CAMERA_DIRECTION, atol=1e-12)
        limit = math.atan(math.tan(CAMERA_FOV / 2) / CAMERA_MARGIN)
        angles = [_in_view(position, target, p) for p in points]
        assert max(angles) <= limit + 1e-9
        assert all(np.linalg.norm(p - position) > 0 for p in points)
        # Tight: some point sits on the margin's cone, unless the floor distance applies.
        tight = max(angles) >= limit - 1e-6 or distance == pytest.approx(max(0.05 * CAMERA_MARGIN / math.tan(CAMERA_FOV / 2),
                                                                             1.2 * max((points - target) @ CAMERA_DIRECTION)))
        assert tight


def test_legend_planes_face_the_camera_are_upright_square_and_inside_the_view():
    target, distance = np.array([0.3, -0.2, 0.8]), 2.0
    position = target + distance * CAMERA_DIRECTION
    planes = legend_placements(target, distance, 4)
    for i, T in enumerate(planes):
        x, y, n = T[:3, 0], T[:3, 1], T[:3, 2]
        np.testing.assert_allclose(n, CAMERA_DIRECTION, atol=1e-12)
        assert abs(x @ y) < 1e-12 and abs(x @ n) < 1e-12 and abs(np.linalg.norm(x) - np.linalg.norm(y)) < 1e-12
        assert abs(x[2]) < 1e-12 and y[2] > 0  # upright: its x axis horizontal, y up
        # In the camera's axes (right, up, depth), inside the view even on a square window.
        forward = -CAMERA_DIRECTION
        right = np.cross(forward, [0, 0, 1]) / np.linalg.norm(np.cross(forward, [0, 0, 1]))
        up = np.cross(right, forward)
        o = T[:3, 3] - position
        half = math.tan(CAMERA_FOV / 2) * (o @ forward)
        assert abs(o @ right) < half and abs(o @ up) < half
        if i:
            assert (planes[i - 1][:3, 3] - T[:3, 3]) @ y > 0  # each line below the one before


def test_default_scales_state_the_largest_semi_axis_as_a_fraction_of_the_robot_size():
    robot = stiffpin.load(MODELS / "ur5.stiffpin.xml")
    result = robot.analyze({"shoulder_lift_joint": -1.2, "elbow_joint": 1.6, "wrist_1_joint": -1.97, "wrist_2_joint": -1.5708})
    l = robot.characteristic_length
    scale = scale_with_sizes(scene.auto_scale([result], l), result, l)
    largest = scale.force / result.translational_stiffness()[0].min()
    assert scale.translational_axis == pytest.approx(largest, rel=1e-12)
    assert 0.1 * l / 2.5 < largest <= 0.1 * l  # at most a tenth of the robot: the wrist stays visible
    text = scale.describe()
    assert re.search(rf"largest semi-axis {scale.translational_axis:.3g} m, {100 * largest / l:.0f}% of the robot's size l = {l:.3g} m", text)
    assert viz.EllipsoidScale(2000.0, 50.0, l, largest, None).legend() == ["magenta: deflection, F = 2000 N", "yellow: rotation, M = 50 N·m"]
    assert viz.EllipsoidScale(1.0, 1.0).legend(singular=True, legs=True)[2:] == ["red: free rotations", "green: free translations", "teal: leg stiffness"]


def test_leg_bars_start_at_the_platform_point_not_on_the_legs():
    gough = stiffpin.load(MODELS / "gough_b.urdf")
    result = gough.analyze(pose=[0.02, 0, 0.82, 0, 0, 0.1])
    l = gough.characteristic_length
    tips = [leg.tip for leg in gough.legs]
    nodes = viz.drawing(result, viz.EllipsoidScale(1.0, 1.0), l, tips).nodes
    origin = result.placement[:3, 3]
    lines = scene.leg_lines(result)
    for tip in tips:
        T, visible = nodes[f"legs/{tip}/0"]
        assert visible
        axis = T[:3, 1]  # the cylinder's (unit-height) axis, scaled to the bar's length
        start, end = T[:3, 3] - axis / 2, T[:3, 3] + axis / 2
        np.testing.assert_allclose(start, origin, atol=1e-12)
        (value, direction, point), = lines[tip]
        np.testing.assert_allclose(np.abs(axis / np.linalg.norm(axis) @ direction), 1.0, atol=1e-12)
        assert np.linalg.norm(axis) <= 0.15 * l + 1e-12
        # The leg's line of action (the leg itself) passes far from the bar's far end.
        d = end - point
        assert np.linalg.norm(d - (d @ direction) * direction) < 1e-9 or np.linalg.norm(point - origin) > 0.05


def test_the_skeleton_joins_joint_origins_and_marks_axes_where_pinocchio_puts_them(tmp_path):
    text = re.sub(r"<visual>.*?</visual>", "", (MODELS / "planar_arm.urdf").read_text(), flags=re.S)
    path = tmp_path / "bare.urdf"
    path.write_text(text)
    robot = stiffpin.load(path)
    model = robot.model
    axes = [None, np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 1.0])]
    tool = model.frames[model.getFrameId("tool0")]
    segments = skeleton([p.homogeneous for p in model.jointPlacements], list(model.parents), axes, list(model.names), 1.0,
                        [(tool.parentJoint, tool.placement.translation, "tool0")])
    assert sorted(s.name for s in segments) == sorted(["skeleton_shoulder_link", "skeleton_elbow_link", "skeleton_tool0_link",
                                                        "skeleton_shoulder_axis", "skeleton_elbow_axis"])
    data = model.createData()
    q = robot.configuration({"shoulder": 0.7, "elbow": -1.1})
    pin.framesForwardKinematics(model, data, q)
    for seg in segments:
        T_world = data.oMi[seg.joint].homogeneous @ seg.placement
        ends = [T_world[:3, 3] + s * 0.5 * seg.length * T_world[:3, 2] for s in (-1, 1)]
        if seg.kind == "link":
            child = {"skeleton_shoulder_link": data.oMi[1].translation, "skeleton_elbow_link": data.oMi[2].translation,
                     "skeleton_tool0_link": data.oMf[model.getFrameId("tool0")].translation}[seg.name]
            parent = data.oMi[seg.joint].translation
            assert min(np.linalg.norm(ends[0] - parent) + np.linalg.norm(ends[1] - child),
                       np.linalg.norm(ends[1] - parent) + np.linalg.norm(ends[0] - child)) < 1e-12
        else:
            np.testing.assert_allclose(T_world[:3, 3], data.oMi[seg.joint].translation, atol=1e-12)
            np.testing.assert_allclose(np.abs(T_world[:3, 2] @ [0, 0, 1]), 1.0, atol=1e-12)
