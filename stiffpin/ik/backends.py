"""The inverse kinematics' two backends, one driver each: the NumPy reference and numba.

Both implement one small protocol on the same evaluation model (:class:`~stiffpin.ik.probe.ProbeTree`:
one Pinocchio call per pose and iteration for every chain of a group) and the same thresholds
(:mod:`stiffpin.tolerances`):

- ``newton(solver, group, T, q0)``: Gauss-Newton on the SE(3) error of a group of G alike
  chains at m poses T (m, 4, 4) from q0 (G, m, nq): q (G, m, nq), their LOCAL Jacobians
  J (G, m, 6, nv) (the tips' axes) and the scaled residuals err (G, m), inf where not finite;
- ``check(solver, group, T, q, J, err)``: the status of each solution (G, m)
  (:mod:`stiffpin.ik.status`): converged, within its limits (angles brought back by 2π, in
  place), in the chain's working mode;
- ``solve_group(solver, group, T, q0)``: ``newton`` over a batch in lanes
  (:mod:`stiffpin.ik.lanes`), each pose started from the one before it moved by a predictor.

The NumPy backend does each step for every row at once; the numba backend the same row by row in
:mod:`stiffpin.ik.kernels`, its lanes in ring buffers of :data:`STORE_STEPS` steps and longer
runs (its steps cost less). :func:`backend_of` is the one place the choice is read.
"""

from __future__ import annotations

import numpy as np

from stiffpin import kernels
from stiffpin.batched import spd_solve
from stiffpin.ik.lanes import lane_count, lane_steps
from stiffpin.ik.probe import tips_and_local_jacobians
from stiffpin.ik.status import LIMITS, NOT_CONVERGED, OK, OTHER_MODE
from stiffpin.spatial import pose_error_local
from stiffpin.tolerances import (
    IK_DAMPING,
    IK_DAMPING_SLOPE,
    IK_MAX_ITERATIONS,
    IK_PLAIN_STEP_BOUND,
    IK_POLISH,
    IK_PREDICTOR_DAMPING,
    IK_STEP_LIMIT,
    IK_TOLERANCE,
)

compiled = kernels.lazy("stiffpin.ik.kernels")  # imported with numba on the compiled path's first call

#: Steps of the compiled lanes kept before they are stored in batch order, together.
STORE_STEPS = 16


def backend_of(robot) -> NumpyBackend | NumbaBackend:
    """The backend that solves ``robot``'s kinematics (its chains' robot): numba where the
    kernels are on (:func:`stiffpin.kernels.enabled`), else the NumPy reference.
    """
    return NUMBA if kernels.enabled() else NUMPY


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


class NumpyBackend:
    """The reference: each Newton step, check and predictor for every row at once, in NumPy."""

    name = "numpy"
    #: Poses per lane: a step costs a NumPy call per row block, so shorter runs, more lanes.
    run = 32

    def newton(self, solver, group, T: np.ndarray, q0: np.ndarray):
        G, m, nq = q0.shape
        branch = group["branches"][0]  # the unknowns' layout, the same for the group's legs
        tree = solver.probe_tree(group)
        nv = group["legs"][0].chain.model.nv
        scale = solver.scale
        q = q0.reshape(G * m, nq).copy()
        Q_tree = tree.configurations(q, m)
        J = np.empty((G * m, 6, nv))
        err = np.full(G * m, np.inf)
        active = np.ones(G * m, bool)
        current = np.broadcast_to(np.eye(4), (m, 4, 4)).copy()
        for iteration in range(IK_MAX_ITERATIONS + 1):
            poses = np.flatnonzero(active.reshape(G, m).any(axis=0))
            if not poses.size:
                break
            W = tree.evaluate(Q_tree[poses])
            todo, errors = [], []
            for g in range(G):
                mine = active[g * m + poses]
                at = poses[mine]
                if not at.size:
                    continue
                R, p, J[g * m + at] = tips_and_local_jacobians(W[mine], tree.probe_v[g], tree.v_map[g])
                current[at, :3, :3], current[at, :3, 3] = R, p
                errors.append(pose_error_local(T[at], current[at]) / scale)
                todo.append(g * m + at)
            todo, e = np.concatenate(todo), np.concatenate(errors)
            before = err[todo]
            err[todo] = now = np.sqrt(np.einsum("ij,ij->i", e, e))
            still = (now > IK_POLISH) & ~((now <= IK_TOLERANCE) & (now > 0.5 * before))
            active[todo[~still]] = False
            if not still.any() or iteration == IK_MAX_ITERATIONS:
                break
            todo, e = todo[still], e[still]
            A = J[todo][:, :, branch.solve_v] / scale[:, None]
            dq = gauss_newton_step(A, e, IK_DAMPING + IK_DAMPING_SLOPE * np.minimum(err[todo], 1.0))
            # A non-finite step (a pose beyond float range) stops its row, which then fails.
            big = np.abs(dq).max(axis=1)
            wild = ~np.isfinite(big)
            if wild.any():
                err[todo[wild]], active[todo[wild]] = np.inf, False
                todo, dq, big = todo[~wild], dq[~wild], big[~wild]
            dq *= np.minimum(1.0, IK_STEP_LIMIT / np.maximum(big, 1e-300))[:, None]
            moved = q[todo]
            branch.integrate(moved, dq)
            q[todo] = moved
            for g, columns in enumerate(tree.q_map):
                rows = todo[(todo >= g * m) & (todo < (g + 1) * m)]
                Q_tree[np.ix_(rows - g * m, columns)] = q[rows]
        err[~np.isfinite(err)] = np.inf
        return q.reshape(G, m, nq), J.reshape(G, m, 6, nv), err.reshape(G, m)

    def check(self, solver, group, T, q, J, err) -> np.ndarray:
        scale = solver.scale
        R = T[:, :3, :3]
        status = np.where(err <= IK_TOLERANCE, OK, NOT_CONVERGED).astype(np.int8)
        for g, (branch, signs) in enumerate(zip(group["branches"], group["signs"])):
            inside = branch.normalize(q[g])
            status[g][(status[g] == OK) & ~inside] = LIMITS
            rows = np.flatnonzero(status[g] == OK)  # converged: finite, so the signs are defined
            J_local = J[g][rows][:, :, branch.solve_v]
            Rr = R[rows]
            Jw = np.concatenate([Rr @ J_local[:, :3], Rr @ J_local[:, 3:]], axis=1) / scale[:, None]
            same = np.all(branch.signs(q[g][rows], Jw) == signs, axis=1)
            status[g][rows[~same]] = OTHER_MODE
        return status

    def solve_group(self, solver, group, T: np.ndarray, q0: np.ndarray):
        """Within a run the next pose starts from the previous solution moved by its Jacobian
        towards the new pose (a first-order predictor), plus, where the run goes on in the same
        direction, the previous predictor's own error scaled by the step (the second-order
        term), so smooth batches converge in one Newton step. The working arrays are laid out
        step-major, so a step reads and writes contiguous slices.
        """
        leg, branch = group["legs"][0], group["branches"][0]
        G, n = len(group["legs"]), T.shape[0]
        nq, nv = leg.chain.model.nq, leg.chain.model.nv
        lanes = lane_count(n, self.run, solver.warm_starts)
        scale = solver.scale
        steps, delta, along, ratio = lane_steps(T, lanes, scale)
        run = steps.shape[0]
        q_all = np.empty((run, G, lanes, nq))
        J_all = np.empty((run, G, lanes, 6, nv))
        err_all = np.empty((run, G, lanes))
        correction = np.zeros((G, lanes, branch.solve_q.size))
        has_correction = np.zeros((G, lanes), bool)
        cold = np.broadcast_to(q0[:, None, :], (G, lanes, nq))
        for t in range(run):
            if t == 0:
                q_init = cold.copy()
            else:
                # Each lane continues from its previous pose, moved by the predictor where that
                # pose converged; from the reference where it did not.
                warm = err_all[t - 1] <= IK_TOLERANCE
                A = J_all[t - 1][..., branch.solve_v] / scale[:, None]
                e = np.broadcast_to(delta[t - 1], (G, lanes, 6))
                dq = gauss_newton_step(A.reshape(G * lanes, 6, -1), e.reshape(G * lanes, 6), IK_PREDICTOR_DAMPING).reshape(G, lanes, -1)
                first_order = q_all[t - 1].reshape(G * lanes, nq).copy()
                branch.integrate(first_order, dq.reshape(G * lanes, -1))
                smooth = has_correction & along[t - 1]
                q_init = first_order.copy()
                branch.integrate(q_init, np.where(smooth[..., None], correction * ratio[t - 1][:, None], 0.0).reshape(G * lanes, -1))
                q_init = np.where(warm[..., None], q_init.reshape(G, lanes, nq), cold)
            q_all[t], J_all[t], err_all[t] = self.newton(solver, group, steps[t], q_init)
            if t:
                correction = branch.difference(q_all[t].reshape(G * lanes, nq), first_order).reshape(G, lanes, -1)
                has_correction = (err_all[t] <= IK_TOLERANCE) & warm

        def unlaned(a):
            a = np.moveaxis(a, 0, 2)  # (G, lanes, run, ...)
            return a.reshape(G, lanes * run, *a.shape[3:])[:, :n]

        return unlaned(q_all), unlaned(J_all), unlaned(err_all)


class NumbaBackend:
    """The compiled backend: the per-row work of :class:`NumpyBackend` in :mod:`stiffpin.ik.kernels`."""

    name = "numba"
    #: Poses per lane: its steps cost less, so it takes longer runs and fewer cold starts.
    run = 128

    def newton(self, solver, group, T: np.ndarray, q0: np.ndarray):
        G, m, nq = q0.shape
        nv = group["legs"][0].chain.model.nv
        q = np.array(q0, float).reshape(G * m, nq)
        JF = np.empty((G * m, 6, nv))
        err = np.empty(G * m)
        self._newton_into(solver, group, T, q, JF, err, _factors(G * m, group["branches"][0].solve_v.size))
        return q.reshape(G, m, nq), JF.reshape(G, m, 6, nv), err.reshape(G, m)

    def _newton_into(self, solver, group, T: np.ndarray, q: np.ndarray, JF: np.ndarray, err: np.ndarray, factors) -> None:
        """The Newton iterations in place: q (G m, nq) the chains' configurations (C order),
        from the starts to the solutions; JF (G m, 6, nv) their LOCAL Jacobians there; err
        (G m,) the scaled residuals (inf where not finite); ``factors`` the rows' LU factors of
        their last plain step (:func:`_factors`).
        """
        m = T.shape[0]
        T = np.ascontiguousarray(T)
        err[:] = np.inf
        active = np.ones(q.shape[0], bool)
        moved = np.empty(m, np.int64)
        tree = solver.probe_tree(group)
        Q_tree = tree.configurations(q, m)
        unknowns = group["branches"][0].kernel_unknowns
        state = (q, JF, err, active)
        poses = np.arange(m)
        for iteration in range(IK_MAX_ITERATIONS + 1):
            evaluated = tree.evaluate(Q_tree if poses.size == m else Q_tree[poses])
            count = compiled.newton_iteration(evaluated, poses, T, solver.scale, tree.layout, unknowns, state, factors,
                                              iteration == IK_MAX_ITERATIONS, Q_tree, moved)
            if not count:
                break
            poses = moved[:count].copy()
        err[~np.isfinite(err)] = np.inf

    def check(self, solver, group, T, q, J, err) -> np.ndarray:
        status = np.empty(err.shape, np.int8)
        R = np.ascontiguousarray(T[:, :3, :3])
        for g, (branch, signs) in enumerate(zip(group["branches"], group["signs"])):
            compiled.check(q[g], J[g], R, err[g], solver.scale, branch.kernel_checks, signs, status[g])
        return status

    def solve_group(self, solver, group, T: np.ndarray, q0: np.ndarray):
        """:meth:`NumpyBackend.solve_group` compiled: the working arrays hold :data:`STORE_STEPS`
        steps of G lanes (the step before predicts the next), stored together into the
        batch-ordered results (each lane's poses are consecutive there).
        """
        leg, branch = group["legs"][0], group["branches"][0]
        G, n = len(group["legs"]), T.shape[0]
        nq, nv = leg.chain.model.nq, leg.chain.model.nv
        lanes = lane_count(n, self.run, solver.warm_starts)
        M = G * lanes
        steps, delta, along, ratio = lane_steps(T, lanes, solver.scale)
        run = steps.shape[0]
        cold = np.repeat(q0, lanes, axis=0)  # (M, nq): row g * lanes + lane
        ring = min(run, STORE_STEPS)
        Q = np.empty((ring, M, nq))  # step t in Q[t % ring]
        Q[0] = cold
        JF = np.empty((ring, M, 6, nv))
        err = np.empty((ring, M))
        q_out, J_out, err_out = np.empty((G, n, nq)), np.empty((G, n, 6, nv)), np.empty((G, n))
        unknowns = branch.kernel_unknowns
        corrected = (np.zeros((M, unknowns[0].size)), np.zeros(M, bool))
        first_order = np.empty((M, nq))
        factors = _factors(M, unknowns[0].size)
        for t in range(run):
            now, before = t % ring, (t - 1) % ring
            if t:
                compiled.predict((Q[before], JF[before], err[before]), lanes, (delta[t - 1], along[t - 1], ratio[t - 1]), corrected, cold,
                                 solver.scale, unknowns, Q[now], first_order, factors)
            factors[2][:] = False
            self._newton_into(solver, group, steps[t], Q[now], JF[now], err[now], factors)
            if t:
                compiled.corrections(Q[now], first_order, err[now], err[before], unknowns, corrected)
            if now == ring - 1 or t == run - 1:
                compiled.store_steps(t - now, now + 1, run, Q, JF, err, q_out, J_out, err_out)
        return q_out, J_out, err_out


def _factors(rows: int, n: int):
    """Room for each row's LU factors of its last plain Newton step (n unknowns)."""
    return np.empty((rows, n, n)), np.empty((rows, n), np.int64), np.zeros(rows, bool)


NUMPY, NUMBA = NumpyBackend(), NumbaBackend()
