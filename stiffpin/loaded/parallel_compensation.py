"""Compensation for a parallel robot: the actuator values whose loaded platform reaches a target
(see :mod:`stiffpin.loaded.compensation` for the equations).
"""

from __future__ import annotations

import numpy as np

from stiffpin import limits
from stiffpin import stiffness as sm
from stiffpin.exceptions import KinematicsError
from stiffpin.loaded import solve
from stiffpin.loaded.compensation import (
    MAX_ITERATIONS,
    POSITION_TOLERANCE,
    ROTATION_TOLERANCE,
    STEP_TOLERANCE,
    Compensation,
    prioritized_step,
)
from stiffpin.loaded.parallel import PlatformState, platform_equilibrium, platform_resolve, platform_tangent, start_state
from stiffpin.loaded.serial import potential


def _reaction_sensitivity(pot, loaded, col) -> np.ndarray:
    """dw/dc_j of a pinned leg for the joint spring at velocity column ``col``, shape (6,)."""
    x = pot.x_cols
    n = len(x)
    ev = loaded.evaluation
    Jx = ev.J[:, x]
    M = np.zeros((n + 6, n + 6))
    M[:n, :n] = ev.A[np.ix_(x, x)]
    M[:n, n:] = Jx.T
    M[n:, :n] = Jx
    rhs = np.zeros(n + 6)
    rhs[int(np.nonzero(x == col)[0][0])] = pot.spring_diag[col]
    return -solve.solve_or_lstsq(M, rhs)[n:]


def compensate_parallel(robot, T_targets, W, gravity, reference) -> Compensation:
    """The actuator values whose loaded platform reaches each target.

    Parameters
    ----------
    T_targets: array, shape (N, 4, 4), platform poses in the world; W: array, shape (N, 6) [N, N·m],
    dead wrenches; gravity: a factor on the model's gravity; reference: the first target's
    reference configuration (each next one starts from the previous one's).

    Raises
    ------
    KinematicsError: when Newton does not reach a target (naming it).
    """
    chains = [leg.chain for leg in robot.legs]
    pots = [potential(c) for c in chains]
    names = robot.actuators
    length = robot.characteristic_length
    owner = []  # (leg index, chain q index, chain v column) of each actuator
    for name in names:
        for i, chain in enumerate(chains):
            if chain.model.existJointName(name):
                j = chain.model.joints[chain.model.getJointId(name)]
                owner.append((i, int(j.idx_q), int(j.idx_v)))
                break
    rows = []
    previous = reference
    D = sm.scaling(length)
    for index, (target, w) in enumerate(zip(T_targets, W)):
        qv = robot.inverse_kinematics(target, reference=previous)
        rests = [c.space.from_user(qv[None])[0] for c in chains]
        state, loaded, _ = platform_equilibrium(pots, rests, w, gravity, length, start_state(pots, rests))
        done = False
        for iterations in range(1, MAX_ITERATIONS + 1):  # noqa: B007 (the count is reported)
            e = solve.endpoint_error(target, state.T)
            if np.abs(e[:3]).max() < POSITION_TOLERANCE and (done or np.abs(e[3:]).max() < ROTATION_TOLERANCE):
                break
            K, compliance, _, _ = platform_tangent(state.legs, loaded, length)
            dw = np.column_stack([_reaction_sensitivity(pots[i], loaded[i], col) for i, _, col in owner])
            if compliance is None:  # no rigid leg: the whole stiffness
                dT_dc = -D[:, None] * np.linalg.solve(D[:, None] * K * D[None, :], D[:, None] * dw)
            else:  # on the motions the rigid legs allow; they carry the rest as reactions
                dT_dc = -compliance @ dw
            dc = prioritized_step(dT_dc, e)
            done = np.abs(dc).max(initial=0.0) < STEP_TOLERANCE
            for (i, iq, _), d in zip(owner, dc):
                rests[i][iq] += d
            state, loaded = platform_resolve(pots, rests, w, gravity, length, PlatformState(state.T, state.legs, 1.0))
        else:
            raise KinematicsError(f"compensation did not reach platform target {index}: {np.linalg.norm(e[:3]):.3g} m away", residual=float(np.linalg.norm(e[:3])))
        commands = np.array([rests[i][iq] for i, iq, _ in owner])
        unloaded, _ = platform_resolve(pots, rests, np.zeros(6), 0.0, length, PlatformState(state.T, state.legs, 0.0))
        previous = qv
        rows.append((commands, state.T, e, float(np.linalg.norm(target[:3, 3] - unloaded.T[:3, 3])), iterations))
    return Compensation.of(names, rows, lambda c: limits.named_outside_limits(robot.model, robot.periodic_coordinates, dict(zip(names, c))))
