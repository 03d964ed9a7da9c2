"""Assembly of a parallel robot: the direct kinematics (actuators to platform pose) and the
closure residual of a configuration.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pinocchio as pin

from stiffpin import stiffness as sm
from stiffpin.exceptions import ConfigurationError, KinematicsError, NameNotFound
from stiffpin.metrics import JOINT_LIMIT_TOLERANCE
from stiffpin.spatial import log3
from stiffpin.tolerances import IK_MAX_ITERATIONS, IK_TOLERANCE


def within_limits(robot, qc: np.ndarray, joint: str) -> bool:
    """Whether ``joint`` of a compliant configuration ``qc`` is inside its limits (± :data:`JOINT_LIMIT_TOLERANCE`)."""
    model = robot.compliant_model
    idx = robot.spaces.compliant_index(joint)
    lower, upper = model.lowerPositionLimit[idx], model.upperPositionLimit[idx]
    if not (np.isfinite(lower) and np.isfinite(upper) and upper > lower):
        return True
    return bool(lower - JOINT_LIMIT_TOLERANCE <= qc[idx] <= upper + JOINT_LIMIT_TOLERANCE)


def forward_kinematics(robot, actuators: Mapping[str, float], qc: np.ndarray):
    """The platform pose for given actuator values (the direct kinematics).

    Solves the closure, every leg's tip at one platform pose, for the platform pose and the
    legs' other joints by damped Gauss-Newton from the compliant configuration ``qc``.

    Parameters
    ----------
    robot: the parallel robot.
    actuators: {actuated joint name: value [rad or m]}; every actuator must be given.
    qc: array, shape (compliant nq,), the starting configuration (changed in place).

    Returns
    -------
    pose: array, shape (4, 4), the platform frame in the world; qc: the solution.
    """
    act = set(robot.actuators)
    for name in actuators:
        if name not in act:
            raise NameNotFound("actuator", name, act, where=robot.path)
    missing = act - set(actuators)
    if missing:
        raise ConfigurationError(f"give every actuator; missing: {', '.join(sorted(missing))}")
    cmodel, data = robot.compliant_model, robot.compliant_data()
    q = qc
    for name, value in actuators.items():
        value = float(value)
        if not np.isfinite(value):
            raise ConfigurationError(f"actuator {name!r}: value is not finite")
        q[robot.spaces.compliant_index(name)] = value
    scale = sm.scaling(robot.characteristic_length)
    legs = robot.legs
    free = [[c for c, j in zip(leg.q_cols, leg.ik_joints) if j not in act] for leg in legs]  # rigid joints never move
    free_v = [[c for c, j in zip(leg.v_cols, leg.ik_joints) if j not in act] for leg in legs]
    n_unknown = 6 + sum(len(f) for f in free)
    pin.framesForwardKinematics(cmodel, data, q)
    pose = data.oMf[legs[0].frame_id].homogeneous.copy()
    err_norm = np.inf
    for _ in range(IK_MAX_ITERATIONS * 2):
        residual_rows, jac_rows = [], []
        col = 6
        for k, leg in enumerate(legs):
            J = pin.computeFrameJacobian(cmodel, data, q, leg.frame_id, pin.LOCAL_WORLD_ALIGNED)
            oMf = data.oMf[leg.frame_id]
            e = np.concatenate([pose[:3, 3] - oMf.translation, log3(pose[:3, :3] @ oMf.rotation.T)]) / scale
            rows = np.zeros((6, n_unknown))
            rows[:, :6] = -np.eye(6)  # a platform twist (scaled) moves the target
            rows[:, col : col + len(free[k])] = J[:, free_v[k]] / scale[:, None]
            col += len(free[k])
            residual_rows.append(e)
            jac_rows.append(rows)
        e = np.concatenate(residual_rows)
        A = np.vstack(jac_rows)
        err_norm = float(np.linalg.norm(e))
        if err_norm < IK_TOLERANCE * np.sqrt(len(legs)):
            break
        step, *_ = np.linalg.lstsq(A, e, rcond=None)
        big = np.abs(step).max()
        step *= min(1.0, 0.5 / max(big, 1e-300))
        # Platform update: a twist (scaled linear, angular) in world-aligned axes.
        v, w = step[:3] * scale[:3], step[3:6]
        pose[:3, 3] += v
        pose[:3, :3] = pin.exp3(w) @ pose[:3, :3]
        col = 6
        v_step = np.zeros(cmodel.nv)
        for k in range(len(legs)):
            v_step[free_v[k]] = step[col : col + len(free[k])]
            col += len(free[k])
        q[:] = pin.integrate(cmodel, q, v_step)  # exact for every joint type (continuous: cos, sin)
    else:
        raise KinematicsError(f"direct kinematics did not converge (residual {err_norm:.3g}); the actuator values may not assemble the robot", residual=err_norm)
    for leg in legs:
        for j in leg.joints:
            if not within_limits(robot, q, j):
                raise KinematicsError(f"the actuator values assemble leg {leg.tip!r} with joint {j!r} outside its limits", leg=leg.tip)
    return pose, q


def closure_residual(robot, qc: np.ndarray) -> float:
    """Largest distance between the legs' tips and the first tip [scaled m, rad] at a compliant configuration."""
    cmodel, data = robot.compliant_model, robot.compliant_data()
    pin.framesForwardKinematics(cmodel, data, qc)
    ref = data.oMf[robot.legs[0].frame_id]
    scale = sm.scaling(robot.characteristic_length)
    worst = 0.0
    for leg in robot.legs[1:]:
        err = pin.log6(ref.actInv(data.oMf[leg.frame_id])).vector / scale
        worst = max(worst, float(np.linalg.norm(err)))
    return worst


def platform_placements(robot, Qc: np.ndarray) -> np.ndarray:
    """The platform frame's placement in the world at each compliant configuration, shape (N, 4, 4)."""
    cmodel, data = robot.compliant_model, robot.compliant_data()
    fid = robot.legs[0].frame_id
    T = np.empty((Qc.shape[0], 4, 4))
    for i, qc in enumerate(Qc):
        pin.framesForwardKinematics(cmodel, data, qc)
        T[i] = data.oMf[fid].homogeneous
    return T
