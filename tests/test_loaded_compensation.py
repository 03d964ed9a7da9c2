"""Compensation of the loaded deflection, the CLI of loaded mode, and the result's invariants."""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import stiffpin
from stiffpin.cli import main

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"
sys.path.insert(0, str(ROOT / "scripts"))
import plan_min_deflection as plan  # noqa: E402


def _path_and_seed(robot, n):
    points = plan.tool_path(n)
    fid = robot.model.getFrameId(robot.endpoint)
    seed = plan.inverse_kinematics(robot.model, fid, pin.SE3(plan.TOOL_DOWN, points[0]), np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0]))
    assert seed is not None
    return np.array([pin.SE3(plan.TOOL_DOWN, p).homogeneous for p in points]), seed


@pytest.mark.parametrize("gravity", [False, True])
def test_compensated_commands_put_the_loaded_tool_on_the_planning_path(gravity):
    robot = stiffpin.load(MODELS / "ur5.stiffpin.xml")
    targets, seed = _path_and_seed(robot, 8)
    result = robot.compensate(targets, plan.DEFAULT_WRENCH, gravity=gravity, reference=seed)
    assert result.commands.shape == (8, robot.nq)
    # checked independently of the Newton's own bookkeeping: a fresh equilibrium at each command
    for q, target in zip(result.commands, targets):
        loaded = robot.equilibrium(q, wrench=plan.DEFAULT_WRENCH, gravity=gravity)
        assert np.linalg.norm(loaded.placement[:3, 3] - target[:3, 3]) < 1e-9
        assert np.linalg.norm(pin.log3(loaded.placement[:3, :3] @ target[:3, :3].T)) < 1e-9
        # the unloaded tool at the commands is off the path by about the deflection
        rigid = robot.equilibrium(q).placement
        assert 1e-6 < np.linalg.norm(rigid[:3, 3] - target[:3, 3]) < 1e-2
    assert np.all(result.position_error < 1e-9)


def test_compensation_of_configurations_targets_their_unloaded_poses():
    robot = stiffpin.load(MODELS / "planar_arm.urdf")
    Q = np.array([[0.2, 0.5], [0.3, 0.4], [0.4, 0.3]])
    wrench = [0.0, -200.0, 0.0, 0.0, 0.0, 0.0]
    result = robot.compensate(wrenches=wrench, configurations=Q)
    for q, qc in zip(Q, result.commands):
        target = robot.equilibrium(q).placement
        assert np.linalg.norm(robot.equilibrium(qc, wrench=wrench).placement[:3, 3] - target[:3, 3]) < 1e-9


def test_parallel_compensation_reaches_platform_targets():
    robot = stiffpin.load(MODELS / "planar_3rpr.urdf")
    poses = np.array([[0.02, -0.01, 0, 0, 0, 0.1], [0.03, 0.0, 0, 0, 0, 0.05], [0.0, 0.02, 0, 0, 0, -0.05]])
    wrench = [2000.0, -1000.0, 0.0, 0.0, 0.0, 30.0]
    result = robot.compensate(poses, wrench)
    assert result.names == robot.actuators
    for pose, commands in zip(poses, result.commands):
        loaded = robot.equilibrium(actuators=dict(zip(robot.actuators, commands)), wrench=wrench)
        T = stiffpin.spatial.pose_matrix(pose)
        assert np.linalg.norm(loaded.placement[:3, 3] - T[:3, 3]) < 1e-9


def test_cli_compensate_writes_the_commands(tmp_path, capsys):
    robot = stiffpin.load(MODELS / "ur5.stiffpin.xml")
    targets, seed = _path_and_seed(robot, 4)
    path = tmp_path / "path.csv"
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["x", "y", "z", "roll", "pitch", "yaw"])
        for T in targets:
            w.writerow([*T[:3, 3], *stiffpin.spatial.matrix_to_rpy(T[:3, :3])])
    out = tmp_path / "cmd.csv"
    seed_args = [f"{n}={float(v)!r}" for n, v in zip(robot.joint_names, seed)]
    assert main(["compensate", str(MODELS / "ur5.stiffpin.xml"), str(path), "--wrench",
                *map(str, plan.DEFAULT_WRENCH), "--gravity", "--reference", *seed_args, "--out", str(out)]) == 0
    rows = list(csv.reader(out.read_text().splitlines()))
    assert rows[0][: robot.nq] == list(robot.joint_names)
    assert len(rows) == 5
    for row, T in zip(rows[1:], targets):
        q = np.array([float(v) for v in row[: robot.nq]])
        loaded = robot.equilibrium(q, wrench=plan.DEFAULT_WRENCH, gravity=True)
        assert np.linalg.norm(loaded.placement[:3, 3] - T[:3, 3]) < 1e-9
    assert "4 targets compensated" in capsys.readouterr().out


def test_cli_compensate_bad_csv_is_one_line_and_exit_2(tmp_path, capsys):
    path = tmp_path / "bad.csv"
    path.write_text("x,y,z\n0.4,0.1,0.3\n")
    assert main(["compensate", str(MODELS / "ur5.stiffpin.xml"), str(path), "--out", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.csv: line 1" in err and "roll" in err
    assert not (tmp_path / "o.csv").exists()


def test_cli_analyze_loaded_prints_the_loaded_state_beside_the_unloaded_stiffness(capsys):
    assert main(["analyze", str(MODELS / "planar_arm.urdf"), "--q", "shoulder=0.3", "elbow=0.5", "--wrench", "0", "-300", "0", "0", "0", "0", "--loaded"]) == 0
    out = capsys.readouterr().out
    assert "tangent stiffness (loaded)" in out and "unloaded stiffness" in out and "stability: stable" in out
    assert "critical load factor" in out


def test_cli_analyze_loaded_says_when_it_buckles(tmp_path, capsys):
    import loaded_examples

    k, length = 150.0, 0.8  # the hinge of tests/test_loaded_closed_form.py: it buckles at k/L
    path = loaded_examples.hinge_urdf(tmp_path, k, length, 1e7)
    # past the buckling load k/L the loading path stops at k/L: one line, exit 2, where and why
    assert main(["analyze", str(path), "--wrench", str(-1.5 * k / length), "0", "0", "0", "0", "0", "--loaded"]) == 2
    captured = capsys.readouterr()
    assert "0.666666666" in captured.err and "bifurcation" in captured.err and "buckling" in captured.err
    assert captured.err.count("\n") == 1 and "Traceback" not in captured.err


def test_cli_gravity_needs_loaded(capsys):
    assert main(["analyze", str(MODELS / "planar_arm.urdf"), "--gravity"]) == 2
    assert "--gravity needs --loaded" in capsys.readouterr().err


def test_result_is_frozen_and_read_only():
    robot = stiffpin.load(MODELS / "planar_arm.urdf")
    result = robot.equilibrium({"shoulder": 0.2}, wrench=[10, 0, 0, 0, 0, 0])
    with pytest.raises(ValueError):
        result.tangent_stiffness[0, 0] = 1.0
    with pytest.raises(AttributeError):
        result.stability = "stable"


def test_equilibrium_many_matches_one_at_a_time_in_batch_order():
    robot = stiffpin.load(MODELS / "planar_arm.urdf")
    Q = np.array([[0.1, 0.2], [0.5, -0.4], [-0.3, 1.0]])
    W = np.array([[0, -100, 0, 0, 0, 0], [50, 0, 20, 0, 0, 0], [0, 0, 0, 0, 0, 5.0]])
    batch = robot.equilibrium_many(Q, wrench=W)
    for i in range(3):
        one = robot.equilibrium(Q[i], wrench=W[i])
        np.testing.assert_allclose(batch.deflections[i], one.deflection, rtol=0, atol=1e-15)
        np.testing.assert_allclose(batch.tangent_stiffness[i], one.tangent_stiffness, rtol=1e-13, atol=1e-13 * np.abs(one.tangent_stiffness).max())
    assert batch.stable.all()


def test_bad_load_is_a_clear_error():
    robot = stiffpin.load(MODELS / "planar_arm.urdf")
    with pytest.raises(stiffpin.StiffpinError, match="wrench"):
        robot.equilibrium(wrench=[1, 2, 3])
    with pytest.raises(stiffpin.StiffpinError, match="gravity"):
        robot.equilibrium(gravity="a lot")


def test_cli_analyze_loaded_json_and_refused_options(capsys):
    import json

    assert main(["analyze", str(MODELS / "planar_3rpr.urdf"), "--pose", "0.02", "-0.01", "0", "0", "0", "0.1",
                 "--wrench", "2000", "-1000", "0", "0", "0", "30", "--loaded", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["stability"] == "stable" and out["tangent_rank"] == 6 and 38 < out["critical_load_factor"] < 40
    assert len(out["tangent_stiffness"]) == 6 and set(out["passive_motions"]) == {f"leg{i}_r{j}" for i in (1, 2, 3) for j in (1, 2)}
    assert main(["analyze", str(MODELS / "planar_arm.urdf"), "--loaded", "--axes", "local"]) == 2
    assert "world-aligned" in capsys.readouterr().err


def test_parallel_equilibrium_many_matches_one_at_a_time_in_batch_order():
    robot = stiffpin.load(MODELS / "planar_3rpr.urdf")
    poses = np.array([[0.02, -0.01, 0, 0, 0, 0.1], [0.0, 0.02, 0, 0, 0, -0.05]])
    W = np.array([[2000.0, -1000.0, 0, 0, 0, 30.0], [0.0, 500.0, 0, 0, 0, -10.0]])
    batch = robot.equilibrium_many(poses=poses, wrench=W)
    for i in range(2):
        one = robot.equilibrium(pose=poses[i], wrench=W[i])
        # the inverse kinematics' warm start differs (its solutions agree to ~1e-13)
        np.testing.assert_allclose(batch.deflections[i], one.deflection, rtol=0, atol=1e-12)
        K = one.tangent_stiffness
        np.testing.assert_allclose(batch.tangent_stiffness[i], K, rtol=0, atol=1e-9 * np.abs(K).max())
    with pytest.raises(stiffpin.StiffpinError, match="not both"):
        robot.equilibrium_many()


# -- joint limits of the commands ---------------------------------------------------------------------


def _hinge_target(angle):
    """The hinge rod's tip pose at ``angle`` [rad] (tests/loaded examples: L = 0.8 m, limits ±3 rad)."""
    from loaded_examples import HINGE_L

    return np.array([[HINGE_L * np.cos(angle), HINGE_L * np.sin(angle), 0.0, 0.0, 0.0, angle]])


def test_compensated_commands_outside_the_joint_limits_are_reported(tmp_path, capsys):
    """The hinge rod (k = 150 N·m/rad, limits ±3 rad) held at 2.95 rad against 20 N along +y: the
    spring gives way by k⁻¹ L cos θ F, so the command is beyond 3 rad — the result names the joint,
    its value and limits; at 2.5 rad nothing is reported; the CLI warns on stderr and counts them."""
    sys.path.insert(0, str(ROOT / "scripts"))
    from loaded_examples import HINGE_K, HINGE_L, hinge_urdf

    path = hinge_urdf(tmp_path)
    robot = stiffpin.load(path)
    force = 20.0
    wrench = [0.0, force, 0.0, 0.0, 0.0, 0.0]
    result = robot.compensate(_hinge_target(2.95), wrench, reference={"hinge": 2.9})
    expected = 2.95 - HINGE_L * np.cos(2.95) * force / HINGE_K  # the spring's torque balances the load's at the target
    assert result.commands[0, 0] == pytest.approx(expected, abs=1e-9)
    value, lower, upper = result.limit_violations[0]["hinge"]
    assert value == pytest.approx(expected, abs=1e-9) and (lower, upper) == (-3.0, 3.0)
    np.testing.assert_array_equal(result.within_limits, [False])
    inside = robot.compensate(_hinge_target(2.5), wrench, reference={"hinge": 2.5})
    assert inside.limit_violations == ({},) and inside.within_limits.tolist() == [True]

    targets = tmp_path / "targets.csv"
    targets.write_text("x,y,z,roll,pitch,yaw\n" + "\n".join(",".join(repr(float(v)) for v in _hinge_target(a)[0]) for a in (2.5, 2.95)) + "\n")
    assert main(["compensate", str(path), str(targets), "--wrench", "0", str(force), "0", "0", "0", "0",
                 "--reference", "hinge=2.5", "--out", str(tmp_path / "cmd.csv")]) == 0
    captured = capsys.readouterr()
    assert "target 1: joint 'hinge'" in captured.err and "outside its limits [-3, 3]" in captured.err
    assert "1 of 2 targets need commands outside the joint limits" in captured.out


def test_parallel_compensated_actuators_outside_their_limits_are_reported():
    """The 3-RPR's actuators with their upper limits moved just below the compensated commands:
    each is reported with its command and limits."""
    robot = stiffpin.load(MODELS / "planar_3rpr.urdf")
    poses = np.array([[0.02, -0.01, 0, 0, 0, 0.1]])
    wrench = [2000.0, -1000.0, 0.0, 0.0, 0.0, 30.0]
    free = robot.compensate(poses, wrench)
    assert free.limit_violations == ({},)
    name = robot.actuators[0]
    index = robot.model.joints[robot.model.getJointId(name)].idx_q
    robot.model.upperPositionLimit[index] = free.commands[0, 0] - 1e-3
    robot.model.lowerPositionLimit[index] = min(robot.model.lowerPositionLimit[index], free.commands[0, 0] - 1.0)
    again = robot.compensate(poses, wrench)
    value, _, upper = again.limit_violations[0][name]
    assert value == pytest.approx(free.commands[0, 0], abs=1e-12) and upper == pytest.approx(free.commands[0, 0] - 1e-3)
    assert list(again.limit_violations[0]) == [name] and again.within_limits.tolist() == [False]
