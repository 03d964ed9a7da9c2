"""Compensation for a serial robot: the commands (its joints' spring rest values and rigid joints)
whose loaded endpoint reaches a target (the equations are in :mod:`stiffpin.loaded.compensation`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from stiffpin import limits
from stiffpin.exceptions import ConfigurationError, KinematicsError
from stiffpin.loaded import solve
from stiffpin.loaded.compensation import (
    MAX_ITERATIONS,
    POSITION_TOLERANCE,
    ROTATION_TOLERANCE,
    STEP_TOLERANCE,
    Compensation,
    prioritized_step,
)
from stiffpin.loaded.serial import checked_wrenches, potential
from stiffpin.spatial import pose_matrices


def compensate(robot, targets=None, wrenches=None, *, configurations=None, gravity=False, reference=None, frame=None) -> Compensation:
    """The commands whose loaded endpoint reaches each target, for a serial robot.

    Parameters
    ----------
    targets: array, shape (N, 6) (x, y, z, roll, pitch, yaw) [m, rad] or (N, 4, 4), endpoint
        poses in the world; or
    configurations: array, shape (N, nq): the targets are the unloaded endpoint poses at these
        configurations (serial robots), which also seed the Newton iterations.
    wrenches: (6,) or (N, 6) [N, N·m], world-aligned axes at the endpoint, dead loads.
    gravity: False, True or a factor on the model's gravity.
    reference: the first target's starting configuration (serial) or reference configuration
        (parallel), a mapping {joint name: value} or a q (default the robot's
        :attr:`~stiffpin.model.Robot.reference`); each next target starts from the previous
        one's commands.

    Raises
    ------
    KinematicsError: when Newton does not reach a target (naming it).
    """
    g = solve.checked_gravity(gravity)
    if (targets is None) == (configurations is None):
        raise ConfigurationError("give targets (poses) or configurations=, not both")
    chain = robot.chain(frame)
    pot = potential(chain)
    if configurations is not None:
        Q = robot.configuration(configurations[0])[None] if np.ndim(configurations) == 1 else np.asarray(configurations, float)
        Q = np.array([robot.configuration(q) for q in Q])
        T = np.array([pot.evaluate(qm, qm, np.zeros(6), 0.0, hessian=False).placement for qm in chain.space.from_user(Q)])
        seeds = list(Q)
    else:
        T = pose_matrices(np.asarray(targets, float))
        seeds = [robot.reference_configuration(reference)] + [None] * (len(T) - 1)
    W = checked_wrenches(wrenches, len(T))
    rows = []
    previous = None
    for i, (target, w) in enumerate(zip(T, W)):
        qv = seeds[i] if seeds[i] is not None else previous
        qv, reached, its, rigid = _compensate_one(robot, chain, pot, target, w, g, qv, i, len(T))
        previous = qv
        rows.append((qv, reached, solve.endpoint_error(target, reached), float(np.linalg.norm(target[:3, 3] - rigid[:3, 3])), its))
    names = tuple(robot.joint_names) if robot.model.nq == robot.model.nv else tuple(f"q{i}" for i in range(robot.nq))
    return Compensation.of(names, rows, lambda q: limits.outside_limits(robot.model, robot.periodic_coordinates, q))


def _user_q(robot, chain, qv, qm_rest):
    qc = robot.spaces.compliant_from_user(qv[None])
    chain.space.into_compliant(qc, qm_rest[None])
    return robot.spaces.user_from_compliant(qc)[0]


def _compensate_one(robot, chain, pot, target, wrench, gravity, qv, index, n):
    qm_rest = chain.space.from_user(qv[None])[0]
    c = pot.command_cols
    done = False
    for it in range(1, MAX_ITERATIONS + 1):
        state, _ = solve.free_equilibrium(pot, qm_rest, wrench, gravity)
        ev = pot.evaluate(state.qm, qm_rest, wrench, gravity)
        e = solve.endpoint_error(target, ev.placement)
        if np.abs(e[:3]).max() < POSITION_TOLERANCE and (done or np.abs(e[3:]).max() < ROTATION_TOLERANCE):
            rigid = pot.evaluate(qm_rest, qm_rest, np.zeros(6), 0.0, hessian=False).placement
            return _user_q(robot, chain, qv, qm_rest), ev.placement, it, rigid
        dc = prioritized_step(sensitivity(pot, ev), e)
        done = np.abs(dc).max(initial=0.0) < STEP_TOLERANCE
        dv = np.zeros(pot.model.nv)
        dv[c] = dc
        qm_rest = pin.integrate(pot.model, qm_rest, dv)
    where = f" (target {index} of {n})" if n > 1 else ""
    raise KinematicsError(f"compensation did not reach the target{where}: {np.linalg.norm(e[:3]):.3g} m away after {MAX_ITERATIONS} steps; "
                          "the target is out of reach or the load too large", residual=float(np.linalg.norm(e[:3])))


def sensitivity(pot, ev) -> np.ndarray:
    """dT/dc at an equilibrium of a serial chain: array, shape (6, len(command_cols)) [m, rad per unit]."""
    x, c = pot.x_cols, pot.command_cols
    where = {int(col): i for i, col in enumerate(x)}
    rhs = np.zeros((len(x), len(c)))
    direct = np.zeros((6, len(c)))
    for j, col in enumerate(c):
        if pot.spring_diag[col] != 0.0:
            rhs[where[int(col)], j] = pot.spring_diag[col]
        else:
            rhs[:, j] = -ev.A[x, col]
            direct[:, j] = ev.J[:, col]
    return direct + ev.J[:, x] @ solve.solve_or_lstsq(ev.A[np.ix_(x, x)], rhs)
