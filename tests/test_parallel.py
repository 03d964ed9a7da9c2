"""Parallel robots beyond the Stewart-Gough platforms: the planar 3-RPR with a 6-D spring in each
leg (scripts/make_3rpr.py, models/planar_3rpr.urdf), and what the closure refuses.

Reference values for the 3-RPR are derived by hand (see scripts/make_3rpr.py): in the plane each
leg is a two-force member, K_plane = sum_i k_ax w_i w_i^T with w_i = (u_i, ((a_i - c) x u_i)_z)
and k_ax = 1 / (1/k_act + (K_spring^-1)_xx); out of the plane the joints cannot move, so each
leg holds (z, rx, ry) through its spring and actuator alone: its out-of-plane stiffness is the
inverse of the (z, rx, ry) block of the tip compliance J_s C_spring J_s^T + u u^T / k_act, with
J_s the rigid-body map of eq. (6) from the spring frame to the platform centre. Geometry comes
from ``make_3rpr.leg_points`` and the pose, not from the URDF or Pinocchio.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from model_text import assert_same_model

import stiffpin
from stiffpin.cli import main
from stiffpin.spatial import pose_matrix

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))

import make_3rpr  # noqa: E402

MODEL = ROOT / "models" / "planar_3rpr.urdf"
IN_PLANE = [0, 1, 5]  # x, y, rz
OUT_OF_PLANE = [2, 3, 4]  # z, rx, ry


def skew(v) -> np.ndarray:
    x, y, z = v
    return np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]], float)


def write_3rpr(tmp_path: Path, name="rpr.urdf", **kwargs) -> Path:
    path = tmp_path / name
    path.write_bytes(make_3rpr.build(**kwargs))
    return path


def closed_form(pose, R, r, twist, k_act, K_spring):
    """The 3-RPR platform stiffness at an in-plane pose (x, y, yaw), at the platform centre."""
    base, top_local = make_3rpr.leg_points(R, r, twist)
    T = pose_matrix(pose)
    c = T[:3, 3]
    attach = top_local @ T[:3, :3].T + c
    L0 = np.linalg.norm(top_local - base, axis=1)  # home leg lengths (spring at L0/2 from the platform joint)
    C_spring = np.linalg.inv(K_spring)
    k_ax = 1.0 / (1.0 / k_act + C_spring[0, 0])
    K = np.zeros((6, 6))
    legs = []
    for i in range(3):
        u = attach[i] - base[i]
        u /= np.linalg.norm(u)
        Rs = np.column_stack([u, np.cross([0, 0, 1.0], u), [0, 0, 1.0]])
        s = attach[i] - 0.5 * L0[i] * u
        J_s = np.zeros((6, 6))
        J_s[:3, :3], J_s[:3, 3:], J_s[3:, 3:] = Rs, -skew(c - s) @ Rs, Rs
        j_act = np.concatenate([u, np.zeros(3)])
        C_tip = J_s @ C_spring @ J_s.T + np.outer(j_act, j_act) / k_act
        K_leg = np.zeros((6, 6))
        w = np.array([u[0], u[1], np.cross(attach[i] - c, u)[2]])
        K_leg[np.ix_(IN_PLANE, IN_PLANE)] = k_ax * np.outer(w, w)
        K_leg[np.ix_(OUT_OF_PLANE, OUT_OF_PLANE)] = np.linalg.inv(C_tip[np.ix_(OUT_OF_PLANE, OUT_OF_PLANE)])
        legs.append(K_leg)
        K += K_leg
    return K, legs


def coupled_spring(rng) -> np.ndarray:
    """A random SPD spring whose coupling keeps in-plane and out-of-plane coordinates apart
    (a beam in the plane: axial-lateral-in-plane bending, and vertical-torsion-out-of-plane bending)."""
    K = np.zeros((6, 6))
    for idx, low, high in (([0, 1, 5], 1e5, 1e8), ([2, 3, 4], 1e3, 1e7)):
        Q, _ = np.linalg.qr(rng.standard_normal((3, 3)))
        K[np.ix_(idx, idx)] = (Q * np.exp(rng.uniform(np.log(low), np.log(high), 3))) @ Q.T
    return 0.5 * (K + K.T)


def in_plane_poses(rng, n):
    return [[*rng.uniform(-0.05, 0.05, 2), 0, 0, 0, rng.uniform(-0.3, 0.3)] for _ in range(n)]


# -- the second architecture against its closed form ----------------------------------------------


@pytest.mark.parametrize("coupled", [False, True])
def test_3rpr_stiffness_equals_the_hand_derived_closed_form(tmp_path, coupled):
    rng = np.random.default_rng(21 + coupled)
    R, r, twist, k_act = 0.45, 0.18, math.radians(55), 6e5
    K_spring = coupled_spring(rng) if coupled else np.diag([3e7, 1e6, 2e6, 1e3, 3e3, 4e3])
    robot = stiffpin.load(write_3rpr(tmp_path, R=R, r=r, twist=twist, actuator_stiffness=k_act, spring=K_spring))
    for pose in [[0, 0, 0, 0, 0, 0], *in_plane_poses(rng, 3)]:
        result = robot.analyze(pose=pose)
        expected, legs = closed_form(pose, R, r, twist, k_act, K_spring)
        np.testing.assert_allclose(result.stiffness, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
        assert result.rank == 6
        for leg, K_leg in zip(result.legs, legs):
            assert leg.rank == 4  # 6 minus two passive revolutes
            np.testing.assert_allclose(leg.stiffness, K_leg, rtol=0, atol=1e-9 * np.abs(K_leg).max())


def test_3rpr_out_of_plane_stiffness_is_finite_and_set_by_the_leg_springs(tmp_path):
    soft = stiffpin.load(write_3rpr(tmp_path, "soft.urdf", spring=(4e7, 2e6, 1e5, 3e2, 2e2, 5e3))).stiffness(pose=[0] * 6)
    stiff = stiffpin.load(write_3rpr(tmp_path, "stiff.urdf", spring=(4e7, 2e6, 1e6, 3e3, 2e3, 5e3))).stiffness(pose=[0] * 6)
    oop = np.ix_(OUT_OF_PLANE, OUT_OF_PLANE)
    assert np.linalg.eigvalsh(soft[oop]).min() > 0
    # Out-of-plane spring values 10x larger: the out-of-plane block 10x larger, in-plane unchanged
    # but for the spring's axial part, which is the same in both.
    np.testing.assert_allclose(stiff[oop], 10 * soft[oop], rtol=1e-12, atol=1e-9 * np.abs(stiff[oop]).max())
    ip = np.ix_(IN_PLANE, IN_PLANE)
    np.testing.assert_allclose(stiff[ip], soft[ip], rtol=1e-12, atol=1e-9 * np.abs(stiff[ip]).max())


def test_3rpr_with_radial_legs_turns_freely_about_the_vertical_through_the_centre(tmp_path):
    path = write_3rpr(tmp_path, twist=0.0)
    result = stiffpin.load(path).analyze(pose=[0, 0, 0, 0, 0, 0])
    assert result.rank == 5
    (screw,) = result.free_screws()
    assert screw.kind == "rotation"
    np.testing.assert_allclose(np.abs(screw.direction), [0, 0, 1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(screw.point[:2], [0, 0], rtol=0, atol=1e-12)
    assert main(["analyze", str(path), "--pose", "0", "0", "0", "0", "0", "0"]) == 0


def test_3rpr_cli_prints_the_free_rotation(tmp_path, capsys):
    path = write_3rpr(tmp_path, twist=0.0)
    assert main(["analyze", str(path), "--pose", "0", "0", "0", "0", "0", "0"]) == 0
    out = capsys.readouterr().out
    assert "rank 5 (singular: 1 free motion(s))" in out
    assert "free rotation about (0, 0, 1) through (0, 0, 0)" in out


# -- kinematics of the 3-RPR ------------------------------------------------------------------------


def test_3rpr_inverse_and_direct_kinematics_agree():
    robot = stiffpin.load(MODEL)
    data = robot.model.createData()
    for pose in in_plane_poses(np.random.default_rng(4), 5):
        q = robot.inverse_kinematics(pose)
        pin.framesForwardKinematics(robot.model, data, q)
        for leg in robot.legs:
            np.testing.assert_allclose(
                data.oMf[robot.model.getFrameId(leg.tip, pin.BODY)].homogeneous, pose_matrix(pose), rtol=0, atol=1e-10
            )
        actuators = {name: float(q[robot.model.joints[robot.model.getJointId(name)].idx_q]) for name in robot.actuators}
        assert len(actuators) == 3
        T, q_direct = stiffpin.load(MODEL).forward_kinematics(actuators)
        np.testing.assert_allclose(T, pose_matrix(pose), rtol=0, atol=1e-10)
        np.testing.assert_allclose(q_direct, q, rtol=0, atol=1e-9)


def test_3rpr_pose_out_of_its_plane_is_unreachable_and_names_a_leg():
    robot = stiffpin.load(MODEL)
    with pytest.raises(stiffpin.KinematicsError) as info:
        robot.inverse_kinematics([0, 0, 0.01, 0, 0, 0])
    assert info.value.leg in {leg.tip for leg in robot.legs}
    assert info.value.leg in str(info.value)
    assert info.value.residual > 1e-3


def test_3rpr_cli_json_and_actuators(capsys):
    assert main(["analyze", str(MODEL), "--pose", "0.02", "-0.01", "0", "0", "0", "0.1", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["rank"] == 6 and [leg["rank"] for leg in data["legs"]] == [4, 4, 4]
    assert set(data["legs"][0]["q"]) == {"leg1_r1", "leg1_act", "leg1_r2"}
    actuators = [f"leg{n + 1}_act={data['legs'][n]['q'][f'leg{n + 1}_act']!r}" for n in range(3)]
    assert main(["analyze", str(MODEL), "--actuators", *actuators, "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(again["pose"], [0.02, -0.01, 0, 0, 0, 0.1], rtol=0, atol=1e-10)
    np.testing.assert_allclose(again["stiffness"], data["stiffness"], rtol=0, atol=1e-9 * np.abs(data["stiffness"]).max())


def test_the_3rpr_model_is_what_the_generator_writes():
    """The same model to RTOL (model_text: another processor rounds the last digit otherwise)."""
    assert_same_model(MODEL.read_bytes(), make_3rpr.build(), hint="regenerate with: python scripts/make_3rpr.py")


# -- what the closure refuses -------------------------------------------------------------------------

TWO_LEGS = """<?xml version="1.0"?>
<robot name="two_legs">
  <link name="base"/> <link name="hub"/> <link name="a1"/> <link name="a2"/> <link name="tip1"/> <link name="tip2"/>
  <joint name="{hub_joint}" type="{hub_type}">
    <parent link="base"/><child link="hub"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="p1" type="prismatic">
    <parent link="hub"/><child link="a1"/><origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="p2" type="prismatic">
    <parent link="hub"/><child link="a2"/><origin xyz="-0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="t1" type="fixed"><parent link="a1"/><child link="tip1"/><origin xyz="-0.5 0 0.3"/></joint>
  <joint name="t2" type="fixed"><parent link="a2"/><child link="tip2"/><origin xyz="0.5 0 0.3"/></joint>
  <stiffpin version="1">
    {hub_annotation}
    <joint name="p1" stiffness="1e5"/>
    <joint name="p2" stiffness="1e5"/>
    <spring name="flex1" link="a1"><stiffness diagonal="1e6 1e6 1e6 1e4 1e4 1e4"/></spring>
    <spring name="flex2" link="a2"><stiffness diagonal="1e6 1e6 1e6 1e4 1e4 1e4"/></spring>
    <platform name="plate"><leg tip="tip1"/><leg tip="tip2"/></platform>
  </stiffpin>
</robot>
"""


def test_legs_sharing_a_moving_joint_are_refused(tmp_path, capsys):
    path = tmp_path / "shared_joint.urdf"
    path.write_text(TWO_LEGS.format(hub_joint="swivel", hub_type="revolute", hub_annotation='<joint name="swivel" passive="true"/>'))
    with pytest.raises(stiffpin.AnnotationError) as info:
        stiffpin.load(path)
    message = str(info.value)
    assert str(path) in message and '<leg tip="tip2">' in message and "'swivel'" in message and "tip1" in message
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "shares moving joint 'swivel'" in err[0]


def test_legs_sharing_a_spring_are_refused(tmp_path):
    text = TWO_LEGS.format(hub_joint="hub_fix", hub_type="fixed", hub_annotation="")
    text = text.replace(
        '<platform name="plate">',
        '<spring name="hub_flex" link="hub"><stiffness diagonal="1e6 1e6 1e6 1e4 1e4 1e4"/></spring>\n    <platform name="plate">',
    )
    path = tmp_path / "shared_spring.urdf"
    path.write_text(text)
    with pytest.raises(stiffpin.AnnotationError, match="shares spring 'hub_flex' with leg 'tip1'"):
        stiffpin.load(path)
    # Without the shared spring the same tree is a valid parallel robot.
    ok = tmp_path / "separate.urdf"
    ok.write_text(TWO_LEGS.format(hub_joint="hub_fix", hub_type="fixed", hub_annotation=""))
    assert [leg.tip for leg in stiffpin.load(ok).legs] == ["tip1", "tip2"]


def test_analyze_refuses_a_frame_other_than_the_platform_frame():
    robot = stiffpin.load(MODEL)
    with pytest.raises(stiffpin.ConfigurationError, match="at_point"):
        robot.analyze(pose=[0] * 6, frame="leg2_tip")
    assert robot.analyze(pose=[0] * 6, frame="leg1_tip").frame == "leg1_tip"


def test_leg_results_are_read_only():
    leg = stiffpin.load(MODEL).analyze(pose=[0] * 6).legs[0]
    with pytest.raises(ValueError):
        leg.stiffness[0, 0] = 1.0


# -- the 3-RPR against a finite-difference energy Hessian with full nonlinear kinematics -------------


def _rot_z(a: float) -> np.ndarray:
    T = np.eye(4)
    T[:2, :2] = [[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]
    return T


def _translation(p) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def _frame(R, p) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


class NonlinearLeg:
    """One 3-RPR leg built by hand from the generator's geometry, with finite spring deflection.

    The spring's deflection D (in the spring frame) sits between the rod and the rest of the leg;
    its energy is 1/2 xi^T K_spring xi with xi = (translation of D, rotation vector of D), the
    actuator's 1/2 k_act (d - d_commanded)^2. Given the platform pose, the leg's joints take the
    values that minimize the energy (Gauss-Newton on the three joints; D follows from closure).
    """

    def __init__(self, base, top_local, k_act, K_spring):
        u0 = top_local - base
        self.L0 = float(np.linalg.norm(u0))
        self.mount = _frame(make_3rpr.leg_frame(u0), base)
        self.spring = _translation((self.L0 / 2, 0, 0))
        self.tip = np.linalg.inv(_frame(make_3rpr.leg_frame(u0), top_local))  # head -> platform centre, at home
        self.base, self.top_local = base, top_local
        self.sqrt_k_act = math.sqrt(k_act)
        self.L_spring = np.linalg.cholesky(K_spring)

    def rest(self, T_platform):
        """Joint values (r1, d, r2) that assemble the leg with no spring deflection."""
        a = T_platform[:3, :3] @ self.top_local + T_platform[:3, 3]
        u0, u = self.top_local - self.base, a - self.base
        r1 = math.atan2(u0[0] * u[1] - u0[1] * u[0], u0 @ u)
        yaw = math.atan2(T_platform[1, 0], T_platform[0, 0])
        return np.array([r1, np.linalg.norm(u) - self.L0, yaw - r1])

    def residual(self, x, T_platform, d_commanded):
        r1, d, r2 = x
        rod = self.mount @ _rot_z(r1) @ _translation((d, 0, 0))
        after = _translation((self.L0 / 2, 0, 0)) @ _rot_z(r2) @ self.tip  # spring frame -> platform centre
        D = np.linalg.inv(rod @ self.spring) @ T_platform @ np.linalg.inv(after)
        xi = np.concatenate([D[:3, 3], pin.log3(D[:3, :3])])
        return np.concatenate([[self.sqrt_k_act * (d - d_commanded)], self.L_spring.T @ xi])

    def energy(self, T_platform, x0, d_commanded):
        x = x0.copy()
        for _ in range(30):
            res = self.residual(x, T_platform, d_commanded)
            J = np.empty((7, 3))
            for k in range(3):
                dx = np.zeros(3)
                dx[k] = 1e-7
                J[:, k] = (self.residual(x + dx, T_platform, d_commanded) - self.residual(x - dx, T_platform, d_commanded)) / 2e-7
            step = np.linalg.lstsq(J, -res, rcond=None)[0]
            x += step
            if np.abs(step).max() < 1e-14:
                break
        return 0.5 * float(self.residual(x, T_platform, d_commanded) @ self.residual(x, T_platform, d_commanded))


def platform_energy(legs, T0, rest, twist6) -> float:
    """The legs' minimal energy [J] with the platform moved by the twist (v, w) [m, rad] from T0
    (world-aligned axes at the platform centre), actuators held at their ``rest`` commands."""
    T = T0.copy()
    T[:3, :3] = pin.exp3(twist6[3:]) @ T0[:3, :3]
    T[:3, 3] += twist6[:3]
    return sum(leg.energy(T, x0, x0[1]) for leg, x0 in zip(legs, rest))


def test_3rpr_stiffness_is_the_hessian_of_the_minimal_spring_energy(tmp_path):
    rng = np.random.default_rng(8)
    R, r, twist, k_act = 0.5, 0.15, math.radians(70), 1e6
    K_spring = coupled_spring(rng)
    robot = stiffpin.load(write_3rpr(tmp_path, R=R, r=r, twist=twist, actuator_stiffness=k_act, spring=K_spring))
    base, top_local = make_3rpr.leg_points(R, r, twist)
    legs = [NonlinearLeg(base[i], top_local[i], k_act, K_spring) for i in range(3)]
    for pose in ([0, 0, 0, 0, 0, 0], [0.03, -0.02, 0, 0, 0, 0.2]):
        T0 = pose_matrix(pose)
        rest = [leg.rest(T0) for leg in legs]  # actuators commanded to the pose: no preload

        def energy(twist6, T0=T0, rest=rest):
            return platform_energy(legs, T0, rest, twist6)

        assert energy(np.zeros(6)) < 1e-20
        steps = np.array([1e-5] * 3 + [1e-5] * 3)  # [m, rad]
        H = np.zeros((6, 6))
        for i in range(6):
            for j in range(i, 6):
                ei, ej = np.eye(6)[i] * steps[i], np.eye(6)[j] * steps[j]
                H[i, j] = H[j, i] = (energy(ei + ej) - energy(ei - ej) - energy(ej - ei) + energy(-ei - ej)) / (4 * steps[i] * steps[j])
        K = robot.stiffness(pose=pose)
        np.testing.assert_allclose(K, H, rtol=0, atol=1e-8 * np.abs(K).max())  # measured 1.3e-10
