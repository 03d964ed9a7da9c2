"""Compensation of the loaded deflection: the commands whose loaded endpoint reaches a target.

This module holds what both robot kinds share: the result (:class:`Compensation`), the Newton
step (:func:`prioritized_step`) and the tolerances. Each kind owns its own iteration:
:mod:`stiffpin.loaded.serial_compensation` (``Robot.compensate``) and
:mod:`stiffpin.loaded.parallel_compensation` (``ParallelRobot.compensate``).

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

from stiffpin.spatial import readonly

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
    limit_violations: tuple of N dicts {joint: (command, lower, upper)} [rad or m], the commands
        of each target outside their joints' limits (the rule of :mod:`stiffpin.limits`); empty
        dicts where every command is within them. The loaded endpoint still reaches the target:
        the commands are the model's, and a controller would refuse them.
    """

    names: tuple
    commands: np.ndarray
    reached: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    correction: np.ndarray
    iterations: np.ndarray
    limit_violations: tuple = ()

    @property
    def within_limits(self) -> np.ndarray:
        """Whether every command of each target is within its joint's limits: array of bool, shape (N,)."""
        return readonly(np.array([not v for v in self.limit_violations], bool), bool)

    @classmethod
    def of(cls, names, rows, violations) -> Compensation:
        """From one row per target: (commands, reached (4, 4), the reached pose's error from the
        target (6,) [m, rad], correction [m], iterations), and ``violations(commands)``, the
        commands outside their joints' limits (:func:`stiffpin.limits.named_outside_limits`).
        """
        columns = [list(column) for column in zip(*rows)] if rows else [[] for _ in range(5)]
        commands, reached, errors, correction, iterations = columns
        errors = np.array(errors, float).reshape(-1, 6)
        return cls(tuple(names), readonly(np.array(commands)), readonly(np.array(reached)), readonly(np.linalg.norm(errors[:, :3], axis=1)),
                   readonly(np.linalg.norm(errors[:, 3:], axis=1)), readonly(np.array(correction)), readonly(np.array(iterations), int),
                   tuple(violations(c) for c in commands))
