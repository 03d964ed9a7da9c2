"""Compensation of the loaded deflection: the commands whose loaded endpoint reaches a target.

Newton on the commands c: at the loaded equilibrium of the current commands, the endpoint's
error e = target ⊖ T(c) (world-aligned twist, :func:`stiffpin.loaded.solve.endpoint_error`) and
its sensitivity dT/dc give the step ``dc = (dT/dc)^+ e``.

- serial robot, commands = the chain's 1-dof joints that are not passive (joint springs' rest
  values and rigid joints): a joint spring's command c_j enters only its spring force
  k_j (q_j - c_j), so ``A_x dx = k_j e_j``; a rigid joint moves the chain directly,
  ``A_x dx = -A[x, r]``; then ``dT = J_x dx (+ J_r for a rigid joint)``;
- the step puts the position first: ``dc`` solves the position rows in least squares, and the
  orientation rows only within what leaves the position unchanged (the null space of the
  position rows), so a robot with fewer than 6 commands (a planar arm) still meets every
  target's position exactly, and its orientation as nearly as its commands allow;
- parallel robot, commands = the actuators (the legs' sprung joints): at a fixed platform pose
  each leg's reaction changes by ``dw_i/dc`` (its pinned KKT system with right-hand side
  k_j e_j), and the platform moves by ``dT = -(sum_i K_t,i)^-1 sum_i dw_i/dc dc``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stiffpin.exceptions import ConfigurationError, KinematicsError
from stiffpin.loaded import solve
from stiffpin.loaded.serial import checked_wrenches, potential
from stiffpin.spatial import pose_matrices, readonly

#: The loaded endpoint meets its target when within these [m] and [rad] (the orientation only
#: where the commands can reach it, see :func:`prioritized_step`).
POSITION_TOLERANCE = 1e-12
ROTATION_TOLERANCE = 1e-11
MAX_ITERATIONS = 40
#: The largest command change of one Newton step [rad or m].
MAX_STEP = 0.3
#: A command step below this [rad or m] ends the iterations (the orientation cannot improve).
STEP_TOLERANCE = 1e-12


def prioritized_step(D: np.ndarray, e: np.ndarray) -> np.ndarray:
    """The command step: the position error first, the orientation within the position's null space.

    Parameters
    ----------
    D: array, shape (6, n), dT/dc [m, rad per unit of command]; e: array, shape (6,), the error.

    Returns
    -------
    array, shape (n,), limited to :data:`MAX_STEP` in its largest entry.
    """
    dc = np.linalg.lstsq(D[:3], e[:3], rcond=1e-10)[0]
    _, s, Vt = np.linalg.svd(D[:3])
    rank = int(np.sum(s > 1e-10 * max(s.max(initial=0.0), 1e-300)))
    N = Vt[rank:].T
    if N.shape[1]:
        dc = dc + N @ np.linalg.lstsq(D[3:] @ N, e[3:] - D[3:] @ dc, rcond=1e-10)[0]
    biggest = np.abs(dc).max(initial=0.0)
    return dc * (MAX_STEP / biggest) if biggest > MAX_STEP else dc


@dataclass(frozen=True)
class Compensation:
    """Commands that put the loaded endpoint on each target.

    commands: array, shape (N, len(names)) [rad or m], in the order of ``names`` (a serial robot:
        its joints, the user q; a parallel robot: its actuators, ``robot.actuators``).
    reached: array, shape (N, 4, 4), the loaded endpoint at the commands.
    position_error, rotation_error: arrays, shape (N,) [m], [rad], from each target.
    correction: array, shape (N,) [m], the distance from the target of the unloaded endpoint at
        the commands: how far the commands aim off the target to cancel the deflection.
    iterations: array, shape (N,), Newton steps per target.
    """

    names: tuple
    commands: np.ndarray
    reached: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    correction: np.ndarray
    iterations: np.ndarray


def compensate(robot, targets=None, wrenches=None, *, configurations=None, gravity=False, reference=None, frame=None) -> Compensation:
    """The commands whose loaded endpoint reaches each target (a serial robot; a parallel robot's
    own is :func:`stiffpin.loaded.parallel_compensation.compensate_parallel`, each robot kind
    dispatching to its own through ``robot.compensate``).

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
    out = {k: [] for k in ("c", "T", "ep", "er", "e0", "it")}
    previous = None
    for i, (target, w) in enumerate(zip(T, W)):
        qv = seeds[i] if seeds[i] is not None else previous
        qv, reached, its, rigid = _compensate_one(robot, chain, pot, target, w, g, qv, i, len(T))
        previous = qv
        e = solve.endpoint_error(target, reached)
        out["c"].append(qv)
        out["T"].append(reached)
        out["ep"].append(np.linalg.norm(e[:3]))
        out["er"].append(np.linalg.norm(e[3:]))
        out["e0"].append(float(np.linalg.norm(target[:3, 3] - rigid[:3, 3])))
        out["it"].append(its)
    return Compensation(tuple(robot.joint_names) if robot.model.nq == robot.model.nv else tuple(f"q{i}" for i in range(robot.nq)),
                        readonly(np.array(out["c"])), readonly(np.array(out["T"])), readonly(np.array(out["ep"])),
                        readonly(np.array(out["er"])), readonly(np.array(out["e0"])), readonly(np.array(out["it"]), int))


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
