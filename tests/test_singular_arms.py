"""Kinematic singularities decided geometrically on every example-robot-data arm (issue 15).

Each arm carries joint springs only (models/zoo/erd_arms.py). At random configurations and at
singular ones found here (minimising the smallest singular value of the test's own scaled
Jacobian with scipy), the engine either refuses with a SingularityError whose rigid twists this
test confirms with its own SVD, or returns J^-T K_theta J^-1 as evaluated in 50-digit mpmath
(C = J K_theta^-1 J^T inverted, for redundant arms) to 1e-10. The Jacobian is the test's own:
Pinocchio on the stock URDF, read column by column at the sprung joints.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import minimize

import stiffpin
from models.zoo import erd_arms
from stiffpin.exceptions import SingularityError
from stiffpin.sources import _erd_urdfs  # noqa: SLF001 - only the path of the stock URDF

mpmath.mp.dps = 50
RIGID_BOUND = 1e-6  # the documented tolerance (metrics.RIGID_RTOL), restated, not imported


def _arm(name, tmp_path):
    path = tmp_path / f"{name}.stiffpin.xml"
    path.write_text(erd_arms.annotation(name))
    robot = stiffpin.load(path)
    model = pin.buildModelFromUrdf(str(_erd_urdfs()[name]))
    return robot, model


def _jacobian(model, name, q):
    endpoint, joints = erd_arms.ARMS[name]
    data = model.createData()
    J = pin.computeFrameJacobian(model, data, q, model.getFrameId(endpoint), pin.LOCAL_WORLD_ALIGNED)
    return J[:, [model.joints[model.getJointId(j)].idx_v for j in joints]]


def _ratio(J, length):
    A = J / np.array([length] * 3 + [1.0] * 3)[:, None]
    A = A / np.linalg.norm(A, axis=0)
    s = np.linalg.svd(A, compute_uv=False)
    return (s[5] if s.size >= 6 else 0.0) / s[0], A


def _configuration(model, name, angles):
    q = pin.neutral(model)
    for j, a in zip(erd_arms.ARMS[name][1], angles):
        joint = model.joints[model.getJointId(j)]
        if joint.nq == 2:
            q[joint.idx_q : joint.idx_q + 2] = np.cos(a), np.sin(a)
        else:
            q[joint.idx_q] = a
    return q


def _singular_angles(model, name, length, rng):
    n = len(erd_arms.ARMS[name][1])

    def objective(angles):
        return _ratio(_jacobian(model, name, _configuration(model, name, angles)), length)[0]

    best = min((minimize(objective, rng.uniform(-2, 2, n), method="Nelder-Mead", options={"xatol": 1e-12, "fatol": 1e-16, "maxiter": 3000})
                for _ in range(2)), key=lambda r: r.fun)
    return best.x


def _mp_stiffness(J, k):
    Jm = mpmath.matrix(J.tolist())
    C = Jm * mpmath.diag([1 / mpmath.mpf(v) for v in k]) * Jm.T
    return np.array((C**-1).tolist(), dtype=float)


def _check(robot, model, name, angles):
    q = _configuration(model, name, angles)
    J = _jacobian(model, name, q)
    length = robot.characteristic_length
    ratio, A = _ratio(J, length)
    k = list(erd_arms.stiffnesses(name).values())
    try:
        K = robot.stiffness(q)
    except SingularityError as exc:
        assert ratio <= RIGID_BOUND * 1.01, (name, ratio)
        twists = exc.rigid_twists
        assert twists.shape[1] >= 1
        scaled = twists / np.array([length] * 3 + [1.0] * 3)[:, None]
        scaled = scaled / np.linalg.norm(scaled, axis=0)
        # A rigid twist is orthogonal (scaled units) to every unit joint column, to the tolerance.
        assert np.abs(A.T @ scaled).max() <= 1e-5, name
        assert "rigid" in str(exc)
        C = robot.compliance_many(q[None])[0]  # singular points found may lie outside the limits
        np.testing.assert_allclose(C, J @ np.diag(1 / np.array(k)) @ J.T, rtol=0, atol=1e-13 * np.abs(C).max())
        return "refused"
    assert ratio > RIGID_BOUND * 0.99, (name, ratio)
    ref = _mp_stiffness(J, k)
    assert np.abs(K - ref).max() <= 1e-10 * np.abs(ref).max(), (name, ratio, np.abs(K - ref).max() / np.abs(ref).max())
    return "accepted"


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(erd_arms.ARMS))
def test_every_erd_arm_is_refused_at_its_singularities_or_exact(name, tmp_path):
    robot, model = _arm(name, tmp_path)
    rng = np.random.default_rng(15)
    n = len(erd_arms.ARMS[name][1])
    outcomes = [_check(robot, model, name, rng.uniform(-2.5, 2.5, n)) for _ in range(4)]
    singular = _singular_angles(model, name, robot.characteristic_length, rng)
    outcomes.append(_check(robot, model, name, singular))
    if n < 6:
        assert set(outcomes) == {"refused"}  # five springs never span six twists
    else:
        assert outcomes[:4].count("accepted") >= 3  # random configurations are regular


def test_kinova_at_q0_and_inside_its_limits_is_refused_and_its_compliance_exists(tmp_path, capsys):
    robot, model = _arm("kinova", tmp_path)
    with pytest.raises(SingularityError, match="rigid"):
        robot.stiffness()
    # q = 0 is outside the Kinova's limits (joint 2 in [0.82, 5.46] rad, modulo 2π): analyze refuses.
    with pytest.raises(stiffpin.ConfigurationError, match="j2s6s200_joint_2.*outside its limits"):
        robot.analyze()
    inside = {"j2s6s200_joint_2": np.pi / 2, "j2s6s200_joint_3": np.pi / 2, "j2s6s200_joint_5": np.pi}
    with pytest.raises(SingularityError, match="rigid rotation") as info:
        robot.analyze(inside)
    q = robot.configuration(inside)
    J = _jacobian(model, "kinova", q)
    assert _ratio(J, robot.characteristic_length)[0] < 1e-12
    result = robot.analyze_compliance(inside)
    assert result.rank == 6 - info.value.rigid_twists.shape[1] == 5
    k = np.array(list(erd_arms.stiffnesses("kinova").values()))
    np.testing.assert_allclose(result.compliance, J @ np.diag(1 / k) @ J.T, rtol=0, atol=1e-14)
    from stiffpin.cli import main

    path = tmp_path / "kinova.stiffpin.xml"
    args = ["--q", *(f"{a}={b!r}" for a, b in inside.items())]
    assert main(["analyze", str(path), "--compliance", *args]) == 0
    out = capsys.readouterr().out
    assert "rank 5: 1 rigid twist(s)" in out and "rigid rotation about" in out
    assert main(["analyze", str(path), *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "rigid rotation" in err and "non-singular" not in err


def test_ur5_with_joint_springs_obeys_the_same_rule(tmp_path):
    # The stretched elbow (elbow_joint = 0) and the wrist singularity (wrist_2 = 0) of the UR5:
    # refused by the same geometric rule as the Kinova; a regular configuration is exact.
    robot, model = _arm("ur5", tmp_path)
    for angles in ([0.3, -1.0, 0.0, -1.0, 1.2, 0.4], [0.3, -1.0, 1.5, -1.0, 0.0, 0.4]):
        with pytest.raises(SingularityError, match="rigid"):
            robot.stiffness(_configuration(model, "ur5", angles))
    assert _check(robot, model, "ur5", [0.3, -1.0, 1.5, -1.0, 1.2, 0.4]) == "accepted"


@pytest.mark.parametrize("delta", [1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 3e-6, 1e-6, 1e-7])
def test_kinova_approaching_its_wrist_singularity_is_exact_until_refused(delta, tmp_path):
    # Joint 5 at π + delta: the smallest scaled singular-value ratio is about 0.3 delta. Up to the
    # documented tolerance (1e-6) the default method matches mpmath to 1e-10 (measured 2.4e-12 at
    # delta = 1e-5; the explicit eq. (7) path loses 1.8e-6 there); beyond it, refused.
    robot, model = _arm("kinova", tmp_path)
    q = robot.configuration({"j2s6s200_joint_2": np.pi / 2, "j2s6s200_joint_3": np.pi / 2 + 0.3, "j2s6s200_joint_5": np.pi + delta})
    ratio, _ = _ratio(_jacobian(model, "kinova", q), robot.characteristic_length)
    assert (_check(robot, model, "kinova", _angles(model, "kinova", q)) == "accepted") == (ratio > RIGID_BOUND)
    if ratio > RIGID_BOUND:
        ref = _mp_stiffness(_jacobian(model, "kinova", q), list(erd_arms.stiffnesses("kinova").values()))
        K = robot.stiffness_many(q[None])[0]
        assert np.abs(K - ref).max() <= 1e-10 * np.abs(ref).max()


def _angles(model, name, q):
    out = []
    for j in erd_arms.ARMS[name][1]:
        joint = model.joints[model.getJointId(j)]
        out.append(np.arctan2(q[joint.idx_q + 1], q[joint.idx_q]) if joint.nq == 2 else q[joint.idx_q])
    return out
