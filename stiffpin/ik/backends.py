"""The inverse kinematics' two backends: the NumPy reference and numba, one small protocol.

The driver (:class:`~stiffpin.ik.solver.IKSolver`: the Newton loop, the lanes, the checks) is
one; a backend implements its per-row steps on the same evaluation model
(:class:`~stiffpin.ik.probe.ProbeTree`) and the same thresholds (:mod:`stiffpin.tolerances`):

- ``run``: poses per lane (:mod:`stiffpin.ik.lanes`);
- ``newton_iteration(evaluated, poses, T, scale, layout, unknowns, state, factors, final, Q_tree,
  moved) -> count``: one Gauss-Newton iteration of the rows still active at ``poses``
  (:func:`stiffpin.ik.kernels.newton_iteration` documents the arguments);
- ``predict(previous, lanes, steps, corrected, cold, scale, unknowns, q_init, first_order,
  factors)``: the lanes' starts of the next step (:func:`stiffpin.ik.kernels.predict`);
- ``corrections(q, first_order, err, err_prev, unknowns, corrected)``: the predictor's error;
- ``check(q, J, R, err, scale, branch, wanted, status)``: one chain's solutions converged,
  within their limits (angles brought back by 2π, in place), in the working mode, into
  ``status`` (:mod:`stiffpin.ik.status`).

The NumPy backend does each step for every row at once (one decision per batch where the
compiled one decides per row: the plain or the damped Gauss-Newton step; the solutions are
polished to ``IK_POLISH``, so they agree to round-off); the numba backend is the compiled
kernels of :mod:`stiffpin.ik.kernels`. :func:`backend_of` is the one place the choice is read.
"""

from __future__ import annotations

import numpy as np

from stiffpin import kernels
from stiffpin.batched import spd_solve
from stiffpin.ik.probe import tips_and_local_jacobians
from stiffpin.ik.status import LIMITS, NOT_CONVERGED, OK, OTHER_MODE
from stiffpin.spatial import pose_error_local
from stiffpin.tolerances import (
    IK_DAMPING,
    IK_DAMPING_SLOPE,
    IK_PLAIN_STEP_BOUND,
    IK_POLISH,
    IK_PREDICTOR_DAMPING,
    IK_STEP_LIMIT,
    IK_TOLERANCE,
)

compiled = kernels.lazy("stiffpin.ik.kernels")  # imported with numba on the compiled path's first call


def backend_of(robot) -> NumpyBackend | NumbaBackend:
    """The backend that solves ``robot``'s kinematics (its chains' robot): the robot's own
    setting (:attr:`stiffpin.model.Robot.backend`), as for its stiffness.
    """
    return NUMBA if robot.backend.name == "numba" else NUMPY


def damped_solve(A: np.ndarray, e: np.ndarray, damping) -> np.ndarray:
    """Damped least squares dq = (A^T A + lambda^2 I)^-1 A^T e, batched: A (N, 6, n), e (N, 6)."""
    At = np.swapaxes(A, 1, 2)
    lam = np.broadcast_to(np.asarray(damping, float), (A.shape[0],))
    H = At @ A + (lam**2)[:, None, None] * np.eye(A.shape[2])
    return spd_solve(H, np.einsum("nji,nj->ni", A, e))


def gauss_newton_step(A: np.ndarray, e: np.ndarray, damping) -> np.ndarray:
    """A Gauss-Newton step: a plain solve for square A whose steps are all finite and below
    :data:`~stiffpin.tolerances.IK_PLAIN_STEP_BOUND`, else damped (the whole batch).
    """
    if A.shape[1] == A.shape[2]:
        try:
            dq = np.linalg.solve(A, e[:, :, None])[:, :, 0]
            if np.all(np.isfinite(dq)) and np.abs(dq).max(initial=0.0) < IK_PLAIN_STEP_BOUND:
                return dq
        except np.linalg.LinAlgError:
            pass
    return damped_solve(A, e, damping)


def integrate(q: np.ndarray, dq: np.ndarray, solve_q: np.ndarray, continuous: np.ndarray) -> None:
    """Move the unknowns (at ``solve_q``) of q (N, chain nq) by dq (N, n) [rad or m], in place (a
    continuous joint's (cos, sin) turned by its angle).
    """
    if not continuous.any():
        q[:, solve_q] += dq
        return
    plain = ~continuous
    q[:, solve_q[plain]] += dq[:, plain]
    for i in np.flatnonzero(continuous):
        k = solve_q[i]
        c, s, d = q[:, k].copy(), q[:, k + 1].copy(), dq[:, i]
        q[:, k], q[:, k + 1] = c * np.cos(d) - s * np.sin(d), s * np.cos(d) + c * np.sin(d)


def difference(q: np.ndarray, q0: np.ndarray, solve_q: np.ndarray, continuous: np.ndarray) -> np.ndarray:
    """The unknowns' step from q0 to q (N, chain nq each): shape (N, n) [rad or m], a continuous
    joint's wrapped to (-π, π].
    """
    out = q[:, solve_q] - q0[:, solve_q]
    for i in np.flatnonzero(continuous):
        k = solve_q[i]
        d = np.arctan2(q[:, k + 1], q[:, k]) - np.arctan2(q0[:, k + 1], q0[:, k])
        out[:, i] = np.arctan2(np.sin(d), np.cos(d))
    return out


class NumpyBackend:
    """The reference: each step for every row at once, in NumPy (LU factors are not reused)."""

    name = "numpy"
    #: Poses per lane: a step costs NumPy calls per block of rows, so shorter runs, more lanes.
    run = 32

    @staticmethod
    def newton_iteration(evaluated, poses, T, scale, layout, unknowns, state, factors, final, Q_tree, moved) -> int:
        q_map, v_map, probe_v = layout
        solve_v, solve_q, continuous = unknowns
        q, JF, err, active = state
        m = Q_tree.shape[0]
        todo, errors = [], []
        for g in range(q_map.shape[0]):
            mine = active[g * m + poses]
            at = poses[mine]
            if not at.size:
                continue
            R, p, JF[g * m + at] = tips_and_local_jacobians(evaluated[mine], probe_v[g], v_map[g])
            current = np.broadcast_to(np.eye(4), (at.size, 4, 4)).copy()
            current[:, :3, :3], current[:, :3, 3] = R, p
            errors.append(pose_error_local(T[at], current) / scale)
            todo.append(g * m + at)
        if not todo:
            return 0
        todo, e = np.concatenate(todo), np.concatenate(errors)
        before = err[todo]
        err[todo] = now = np.sqrt(np.einsum("ij,ij->i", e, e))
        still = (now > IK_POLISH) & ~((now <= IK_TOLERANCE) & (now > 0.5 * before)) & (not final)
        active[todo[~still]] = False
        todo, e = todo[still], e[still]
        if not todo.size:
            return 0
        A = JF[todo][:, :, solve_v] / scale[:, None]
        dq = gauss_newton_step(A, e, IK_DAMPING + IK_DAMPING_SLOPE * np.minimum(err[todo], 1.0))
        # A non-finite step (a pose beyond float range) stops its row, which then fails.
        big = np.abs(dq).max(axis=1)
        wild = ~np.isfinite(big)
        if wild.any():
            err[todo[wild]], active[todo[wild]] = np.inf, False
            todo, dq, big = todo[~wild], dq[~wild], big[~wild]
        dq *= np.minimum(1.0, IK_STEP_LIMIT / np.maximum(big, 1e-300))[:, None]
        moving = q[todo]
        integrate(moving, dq, solve_q, continuous)
        q[todo] = moving
        for g, columns in enumerate(q_map):
            rows = todo[(todo >= g * m) & (todo < (g + 1) * m)]
            Q_tree[np.ix_(rows - g * m, columns)] = q[rows]
        poses_moved = np.unique(todo % m)
        moved[: poses_moved.size] = poses_moved
        return poses_moved.size

    @staticmethod
    def predict(previous, lanes, steps, corrected, cold, scale, unknowns, q_init, first_order, factors) -> None:
        q_prev, J_prev, err_prev = previous
        delta, along, ratio = steps
        correction, has_correction = corrected
        solve_v, solve_q, continuous = unknowns
        lane = np.arange(q_prev.shape[0]) % lanes
        # From the previous solution moved by the predictor where that pose converged; from
        # the reference where it did not. (Speed only: every solution is checked after.)
        dq = gauss_newton_step(J_prev[:, :, solve_v] / scale[:, None], delta[lane], IK_PREDICTOR_DAMPING)
        first_order[:] = q_prev
        integrate(first_order, dq, solve_q, continuous)
        q_init[:] = first_order
        smooth = has_correction & along[lane]
        integrate(q_init, np.where(smooth[:, None], correction * ratio[lane][:, None], 0.0), solve_q, continuous)
        cold_rows = ~(err_prev <= IK_TOLERANCE)
        q_init[cold_rows] = cold[cold_rows]

    @staticmethod
    def corrections(q, first_order, err, err_prev, unknowns, corrected) -> None:
        _, solve_q, continuous = unknowns
        correction, has_correction = corrected
        correction[:] = difference(q, first_order, solve_q, continuous)
        has_correction[:] = (err <= IK_TOLERANCE) & (err_prev <= IK_TOLERANCE)

    @staticmethod
    def check(q, J, R, err, scale, branch, wanted, status) -> None:
        status[:] = np.where(err <= IK_TOLERANCE, OK, NOT_CONVERGED)
        inside = branch.normalize(q)
        status[(status == OK) & ~inside] = LIMITS
        rows = np.flatnonzero(status == OK)  # converged: finite, so the signs are defined
        J_local = J[rows][:, :, branch.solve_v]
        Rr = R[rows]
        J_world = np.concatenate([Rr @ J_local[:, :3], Rr @ J_local[:, 3:]], axis=1) / scale[:, None]
        same = np.all(branch.signs(q[rows], J_world) == wanted, axis=1)
        status[rows[~same]] = OTHER_MODE


class NumbaBackend:
    """The compiled backend: :mod:`stiffpin.ik.kernels`, row by row (a plain step's LU factors
    reused by the next pose's predictor).
    """

    name = "numba"
    #: Poses per lane: its steps cost less, so it takes longer runs and fewer cold starts.
    run = 128

    @staticmethod
    def newton_iteration(*args) -> int:
        return compiled.newton_iteration(*args)

    @staticmethod
    def predict(*args) -> None:
        compiled.predict(*args)

    @staticmethod
    def corrections(*args) -> None:
        compiled.corrections(*args)

    @staticmethod
    def check(q, J, R, err, scale, branch, wanted, status) -> None:
        compiled.check(q, J, R, err, scale, branch.kernel_checks, wanted, status)


NUMPY, NUMBA = NumpyBackend(), NumbaBackend()
