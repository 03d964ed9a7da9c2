"""Inverse kinematics of a parallel robot's legs: platform poses to joint values, batched.

Each leg is solved on its own chain model (springs at rest, rigid joints at their reference
value) by Gauss-Newton on its tip's SE(3) error: a plain Newton step where the leg's Jacobian
is square and well conditioned, damped least squares elsewhere. Every solution is then checked:
converged, inside its joint limits (angles brought back by 2π), and in the leg's working mode
(:mod:`stiffpin.parallel.modes`). Within a mode the solution is unique, so the batch's warm
starts (contiguous runs of poses, "lanes", each pose seeded with the solution before it moved by
a predictor) are kept only where that check passes; elsewhere the pose is solved again from the
reference configuration, then from a fixed set of starts. A result therefore never depends on
the batch it was in, nor on what was solved before.

The public seam is :class:`LegsIK`: :meth:`LegsIK.solve` (a batch) and
:meth:`LegsIK.solve_single` (one pose, small NumPy), both returning each leg's chain-model
Jacobian at the solution so the stiffness reuses it.

The batch has two paths: the NumPy reference and, where :func:`stiffpin.kernels.enabled`, the
same algorithm with its per-pose work in :mod:`stiffpin.kernels.ik` (only the Pinocchio calls
stay in Python: one per pose and iteration for all the legs of a group, on its
:class:`ProbeTree`, where the reference makes one per leg on the leg's IK model). The module
is longer than most (about 680 lines) because the two paths' drivers sit side by side, method
by method, so that they are read and changed together.
"""

from __future__ import annotations

import itertools
import math
import threading
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from scipy.linalg import lapack as _lapack

from stiffpin import kernels
from stiffpin import stiffness as sm
from stiffpin.batched import spd_solve
from stiffpin.compliant import build_floating_model, frame_id, reduced_model, thread_data
from stiffpin.parallel.modes import build_branch, mode_text, parse_mode
from stiffpin.spaces import ROOT_NQ
from stiffpin.spatial import pose_error_from_local_jacobian, pose_error_local

compiled = kernels.lazy("stiffpin.kernels.ik")  # imported with numba on the compiled path's first call

#: Convergence of the kinematics: position [m, relative to the characteristic length] and
#: orientation [rad] residuals; every leg's tip is within it of the pose (the closure check).
IK_TOLERANCE = 1e-13
IK_MAX_ITERATIONS = 60
#: Iterations go on past :data:`IK_TOLERANCE` down to this residual while they still halve it,
#: so solutions reached along different paths agree to round-off (the batch invariance).
IK_POLISH = 1e-15
#: Lanes of the warm-started batch: poses solved side by side.
IK_LANES = 512
IK_RUN = 32
#: Steps of the compiled lanes kept before they are stored in batch order, together.
STORE_STEPS = 16
#: Starts tried, after the reference configuration, for a pose whose solution is not found
#: from it in the leg's working mode (drawn once, in each unknown's limits, from a fixed seed).
IK_STARTS = 48
#: Why a leg's solution was refused: converged and accepted, no convergence, a joint limit,
#: another working mode.
OK, NOT_CONVERGED, LIMITS, OTHER_MODE = 0, 1, 2, 3


def damped_solve(A: np.ndarray, e: np.ndarray, damping) -> np.ndarray:
    """Damped least squares dq = (A^T A + lambda^2 I)^-1 A^T e, batched."""
    At = np.swapaxes(A, 1, 2)
    lam = np.broadcast_to(np.asarray(damping, float), (A.shape[0],))
    H = At @ A + (lam**2)[:, None, None] * np.eye(A.shape[2])
    return spd_solve(H, np.einsum("nji,nj->ni", A, e))


def gauss_newton_step(A: np.ndarray, e: np.ndarray, damping) -> np.ndarray:
    """A Gauss-Newton step: a plain solve for square, well-conditioned A, else damped."""
    if A.shape[1] == A.shape[2]:
        try:
            dq = np.linalg.solve(A, e[:, :, None])[:, :, 0]
            if np.all(np.isfinite(dq)) and np.abs(dq).max(initial=0.0) < 1e6:
                return dq
        except np.linalg.LinAlgError:
            pass
    return damped_solve(A, e, damping)


class LegsIK:
    """The inverse kinematics of a parallel robot's legs.

    Parameters
    ----------
    robot: the :class:`~stiffpin.parallel.ParallelRobot` (its legs, URDF, scale and modes).
    """

    def __init__(self, robot):
        self.robot = robot
        self.legs = robot.legs
        self._models = None
        self._branches = {}
        self._trees = {}
        self._scale = None
        #: Whether a batch's poses start from the solution before them (lanes); else each pose
        #: starts from the reference. An arm's (stiffpin.serial_ik) do not: its modes may leave
        #: two solutions in one mode (a 6R arm's elbow and wrist flips together), and a warm start
        #: would then pick one by the batch's order.
        self.warm_starts = getattr(robot, "warm_starts", True)

    @property
    def scale(self) -> np.ndarray:
        """The twist scaling diag(l, l, l, 1, 1, 1) of the robot's characteristic length (kept
        while that length is the same: a batch reads it at every step).
        """
        length = self.robot.characteristic_length
        if self._scale is None or self._scale[0] != length:
            self._scale = (length, sm.scaling(length))
        return self._scale[1]

    def ik_models(self):
        """Per leg, its IK model: its chain model under a free-flyer root at the identity, so
        one LOCAL frame Jacobian gives both the tip's placement (from the root's six columns,
        which are the adjoint of the tip's inverse placement) and the joints' columns; with its
        per-thread data store and tip frame id.
        """
        if self._models is None:
            floating = build_floating_model(self.robot.urdf_tree, self.robot.annotations)
            models = []
            for leg in self.legs:
                chain = leg.chain
                keep = {0, 1} | {floating.getJointId(n) for n in chain.model.names[1:]}
                ik_model = reduced_model(floating, keep)
                if list(ik_model.names[2:]) != list(chain.model.names[1:]) or ik_model.nq != chain.model.nq + ROOT_NQ:
                    raise AssertionError(f"leg {leg.tip!r}: its IK model does not match its chain model")  # a bug, not an input
                models.append((ik_model, threading.local(), frame_id(ik_model, leg.tip)))
            self._models = models
        return self._models

    def probe_tree(self, group) -> ProbeTree:
        """The compiled path's evaluation model of a group of alike legs (:class:`ProbeTree`):
        the compliant model reduced to the legs' joints, with a probe joint at each tip, so
        that one call of Pinocchio's joint Jacobians evaluates every leg at a pose. (Legs
        share no moving joint: :func:`stiffpin.parallel.legs.build_legs` refuses it.)
        """
        key = tuple(group["index"])
        if key not in self._trees:
            self._trees[key] = ProbeTree.build(group["legs"][0].chain.robot.compliant_model, group["legs"])  # (an arm's IK has a view of its robot)
        return self._trees[key]

    def branches(self, reference: np.ndarray):
        """Per leg, its :class:`~stiffpin.parallel.modes.LegBranch` at the reference
        configuration ``reference`` (compliant q) and the signs its working mode asks for.
        """
        key = reference.tobytes()
        if key not in self._branches:
            if len(self._branches) > 16:
                self._branches.clear()
            scale = self.scale
            out = []
            modes = self.robot.working_modes
            label = getattr(self.robot, "chain_label", "leg")  # an arm's IK (stiffpin.serial_ik) says "arm"
            for leg in self.legs:
                branch = build_branch(leg, leg.chain.space.from_compliant(reference[None])[0], scale, label)
                unknowns = [j for j in leg.ik_joints if j not in branch.held]
                out.append((branch, parse_mode(modes.get(leg.tip), branch.size, f"{label} {leg.tip!r}", branch.function_names(unknowns))))
            self._branches[key] = out
        return self._branches[key]

    def groups(self, reference: np.ndarray):
        """Legs alike in structure and unknowns, solved as one batch. Their springs play no part
        in the kinematics: legs of one group may differ in stiffness (and in geometry: each has
        its own model), and :func:`stiffpin.parallel.aggregation.platform_stiffness_from_ik`
        computes the stiffness of alike springs together.
        """
        models = self.ik_models()
        groups = {}
        for k, (leg, (branch, signs)) in enumerate(zip(self.legs, self.branches(reference))):
            chain = leg.chain
            key = (chain.model.nq, chain.model.nv, tuple(branch.solve_v), tuple(branch.solve_q), tuple(leg.ik_v),
                   tuple(chain.theta_cols), tuple(chain.q_cols))
            entry = groups.setdefault(key, {"legs": [], "index": [], "models": [], "branches": [], "signs": [],
                                            "solve_v": branch.solve_v, "solve_q": branch.solve_q})
            entry["legs"].append(leg)
            entry["index"].append(k)
            entry["models"].append(models[k])
            entry["branches"].append(branch)
            entry["signs"].append(signs)
        return list(groups.values())

    def mode_names(self, Qc: np.ndarray, reference: np.ndarray) -> list[dict]:
        """Each leg's working mode (text) at closed compliant configurations, one dict per row."""
        out = [{} for _ in range(Qc.shape[0])]
        scale = self.scale
        for leg, (branch, _) in zip(self.legs, self.branches(reference)):
            Qm = leg.chain.space.from_compliant(Qc)
            signs = branch.signs(Qm, _world_columns(leg.chain, Qm, branch.solve_v) / scale[:, None])
            for i in range(Qm.shape[0]):
                out[i][leg.tip] = mode_text(signs[i])
        return out

    # -- a batch of poses ----------------------------------------------------------------------

    def solve(self, T: np.ndarray, reference: np.ndarray):
        """Batched IK on the legs' own models (springs at rest), every solution checked.

        Parameters
        ----------
        T: array, shape (N, 4, 4), platform poses in the world.
        reference: array, shape (compliant nq,), the reference configuration: where the working
            modes are read, where rigid joints stay and where every cold start begins.

        Returns
        -------
        Qc (N, compliant nq); ok (N,); residual (N,) of the worst leg; the first failing leg
        (N,; -1 where none), its residual (N,) and why it failed (N,; :data:`NOT_CONVERGED`,
        :data:`LIMITS` or :data:`OTHER_MODE`); and per group of alike legs the legs and their
        chain-model Jacobians at the solution in the tips' own axes (LOCAL; G, N, 6, nv_leg).
        """
        n = T.shape[0]
        Qc = np.broadcast_to(reference, (n, reference.size)).copy()
        ok = np.ones(n, bool)
        residual = np.zeros(n)
        failed_leg = np.full(n, -1)
        failed_residual = np.zeros(n)
        failed_status = np.zeros(n, np.int8)
        parts = []
        for group in self.groups(reference):
            q0 = np.stack([b.reference_q for b in group["branches"]])
            q, J, err = self._solve_group(group, T, q0)
            status = self._check(group, T, q, J, err)
            self._fall_back(group, T, q0, q, J, err, status)
            for g, (k, leg) in enumerate(zip(group["index"], group["legs"])):
                leg.chain.space.into_compliant(Qc, q[g])
                first = (status[g] != OK) & ok & (failed_leg < 0)
                failed_leg[first] = k
                failed_residual[first] = err[g][first]
                failed_status[first] = status[g][first]
                residual = np.maximum(residual, err[g])
            ok &= (status == OK).all(axis=0)
            parts.append((group["legs"], J))
        return Qc, ok, residual, (failed_leg, failed_residual, failed_status), parts

    def _check(self, group, T, q, J, err) -> np.ndarray:
        """Converged, within limits (angles brought back by 2π, in place), in the working mode:
        the status of each leg's solution, shape (G, m).
        """
        if kernels.enabled():
            return self._check_compiled(group, T, q, J, err)
        scale = self.scale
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

    def _check_compiled(self, group, T, q, J, err) -> np.ndarray:
        """:meth:`_check` by :func:`stiffpin.kernels.ik.check`, leg by leg."""
        status = np.empty(err.shape, np.int8)
        R = np.ascontiguousarray(T[:, :3, :3])
        for g, (branch, signs) in enumerate(zip(group["branches"], group["signs"])):
            compiled.check(q[g], J[g], R, err[g], self.scale, *branch.kernel_checks, signs, status[g])
        return status

    def _fall_back(self, group, T, q0, q, J, err, status) -> None:
        """Solve again, in place, the poses whose warm-started solution was refused: from the
        reference configuration, then from each of :data:`IK_STARTS` fixed starts in turn.
        """
        for start in itertools.chain([None], self._starts(group, q0)):  # lazily: most batches need none
            rows = np.flatnonzero((status != OK).any(axis=0))
            if not rows.size:
                return
            init = np.broadcast_to((q0 if start is None else start)[:, None, :], (q0.shape[0], rows.size, q0.shape[1])).copy()
            q_r, J_r, err_r = self._newton(group, T[rows], init)
            status_r = self._check(group, T[rows], q_r, J_r, err_r)
            better = (status_r == OK) & (status[:, rows] != OK)
            for g in range(q0.shape[0]):
                take = rows[better[g]]
                q[g, take], J[g, take], err[g, take], status[g, take] = q_r[g, better[g]], J_r[g, better[g]], err_r[g, better[g]], OK
                if start is None:
                    # The reason found from the reference is the one reported (a limit, a mode).
                    still = ~better[g] & (status[g, rows] != OK)
                    status[g, rows[still]] = status_r[g][still]

    def _starts(self, group, q0: np.ndarray):
        """The fixed extra starts of a group: the reference with every unknown drawn once in
        its limits (±π for an unbounded angle, ±the characteristic length for a prismatic).
        """
        rng = np.random.default_rng(20261214)
        branches = group["branches"]
        length = self.robot.characteristic_length
        for _ in range(IK_STARTS):
            start = q0.copy()
            for g, branch in enumerate(branches):
                lo = np.where(np.isfinite(branch.lower), branch.lower, np.where(branch.revolute, -np.pi, -length))
                hi = np.where(np.isfinite(branch.upper), branch.upper, np.where(branch.revolute, np.pi, length))
                branch.set_values(start[g : g + 1], rng.uniform(lo, hi)[None])
            yield start

    def _solve_group(self, group, T: np.ndarray, q0: np.ndarray):
        """IK of a group of alike legs over a batch of poses, in lanes, each pose predicted.

        Within a run the next pose starts from the previous solution moved by its Jacobian
        towards the new pose (a first-order predictor), plus, where the run goes on in the same
        direction, the previous predictor's own error scaled by the step (the second-order
        term), so smooth batches converge in one Newton step. The working arrays are laid out
        step-major, so a step reads and writes contiguous slices. Everything runs in the tips'
        own axes (LOCAL Jacobians, local errors).

        Returns q (G, N, nq), J (G, N, 6, nv) in the tips' axes, err (G, N).
        """
        if kernels.enabled():
            return self._solve_group_compiled(group, T, q0)
        leg = group["legs"][0]
        G, n = len(group["legs"]), T.shape[0]
        nq, nv = leg.chain.model.nq, leg.chain.model.nv
        ik_q, ik_v = group["solve_q"], group["solve_v"]
        branch = group["branches"][0]  # the unknowns' layout, the same for the group's legs
        lanes = max(1, min(IK_LANES, n // IK_RUN)) if self.warm_starts else n
        run = -(-n // lanes)
        scale = self.scale
        steps, delta, along, ratio = self._lanes(T, lanes, run)
        q_all = np.empty((run, G, lanes, nq))
        J_all = np.empty((run, G, lanes, 6, nv))
        err_all = np.empty((run, G, lanes))
        correction = np.zeros((G, lanes, ik_q.size))
        has_correction = np.zeros((G, lanes), bool)
        cold = np.broadcast_to(q0[:, None, :], (G, lanes, nq))
        for t in range(run):
            if t == 0:
                q_init = cold.copy()
            else:
                # Each lane continues from its previous pose, moved by the predictor where that
                # pose converged; from the reference where it did not. (Speed only: every
                # solution is checked after.)
                warm = err_all[t - 1] <= IK_TOLERANCE
                A = J_all[t - 1][..., ik_v] / scale[:, None]
                e = np.broadcast_to(delta[t - 1], (G, lanes, 6))
                dq = gauss_newton_step(A.reshape(G * lanes, 6, -1), e.reshape(G * lanes, 6), 1e-9).reshape(G, lanes, -1)
                first_order = q_all[t - 1].reshape(G * lanes, nq).copy()
                branch.integrate(first_order, dq.reshape(G * lanes, -1))
                smooth = has_correction & along[t - 1]
                q_init = first_order.copy()
                branch.integrate(q_init, np.where(smooth[..., None], correction * ratio[t - 1][:, None], 0.0).reshape(G * lanes, -1))
                q_init = np.where(warm[..., None], q_init.reshape(G, lanes, nq), cold)
            q_all[t], J_all[t], err_all[t] = self._newton(group, steps[t], q_init)
            if t:
                correction = branch.difference(q_all[t].reshape(G * lanes, nq), first_order).reshape(G, lanes, -1)
                has_correction = (err_all[t] <= IK_TOLERANCE) & warm

        def unlaned(a):
            a = np.moveaxis(a, 0, 2)  # (G, lanes, run, ...)
            return a.reshape(G, lanes * run, *a.shape[3:])[:, :n]

        return unlaned(q_all), unlaned(J_all), unlaned(err_all)

    def _lanes(self, T: np.ndarray, lanes: int, run: int):
        """The poses T (N, 4, 4) laid out step-major in ``lanes`` runs of ``run`` poses: steps (run,
        lanes, 4, 4); and, per step after the first, the scaled pose step from the previous pose
        in the previous tip's axes (run - 1, lanes, 6), whether the run goes on ``along`` about
        the same direction and length as the step before, and the ratio of their squared lengths
        (run - 1, lanes).
        """
        n = T.shape[0]
        # Pose p = lane * run + t; the padding repeats the last pose and is dropped at the end.
        padded = np.concatenate([T, np.broadcast_to(T[-1], (lanes * run - n, 4, 4))]) if lanes * run > n else T
        steps = np.ascontiguousarray(padded.reshape(lanes, run, 4, 4).swapaxes(0, 1))  # (run, lanes, 4, 4)
        if run == 1:
            return steps, None, None, None
        delta = (pose_error_local(steps[1:].reshape(-1, 4, 4), steps[:-1].reshape(-1, 4, 4)) / self.scale).reshape(run - 1, lanes, 6)
        nd = np.einsum("tli,tli->tl", delta, delta)
        dot = np.einsum("tli,tli->tl", delta[1:], delta[:-1])
        nb = nd[:-1]
        cos = dot / np.sqrt(np.maximum(nb * nd[1:], 1e-300))
        along = np.zeros((run - 1, lanes), bool)
        along[1:] = (cos > 0.999) & (nd[1:] < 4 * nb) & (nd[1:] > nb / 4)
        ratio = np.ones((run - 1, lanes))
        ratio[1:] = nd[1:] / np.maximum(nb, 1e-300)
        return steps, delta, along, ratio

    def _solve_group_compiled(self, group, T: np.ndarray, q0: np.ndarray):
        """:meth:`_solve_group` with the predictor and the Newton iterations compiled
        (:mod:`stiffpin.kernels.ik`): the working arrays hold :data:`STORE_STEPS` steps of G
        lanes (the step before predicts the next), stored together into the batch-ordered
        results (:func:`stiffpin.kernels.ik.store_steps`: each lane's poses are consecutive
        there), and runs of :data:`stiffpin.kernels.ik.IK_RUN` poses (fewer cold starts).
        """
        leg, branch = group["legs"][0], group["branches"][0]
        G, n = len(group["legs"]), T.shape[0]
        nq, nv = leg.chain.model.nq, leg.chain.model.nv
        lanes = max(1, min(IK_LANES, n // compiled.IK_RUN)) if self.warm_starts else n
        run = -(-n // lanes)
        M = G * lanes
        steps, delta, along, ratio = self._lanes(T, lanes, run)
        cold = np.repeat(q0, lanes, axis=0)  # (M, nq): row g * lanes + lane
        ring = min(run, STORE_STEPS)
        Q = np.empty((ring, M, nq))  # step t in Q[t % ring]
        Q[0] = cold
        JF = np.empty((ring, M, 6, nv))
        err = np.empty((ring, M))
        q_out, J_out, err_out = np.empty((G, n, nq)), np.empty((G, n, 6, nv)), np.empty((G, n))
        unknowns = branch.kernel_unknowns
        correction = np.zeros((M, unknowns[0].size))
        has_correction = np.zeros(M, bool)
        first_order = np.empty((M, nq))
        factors = self._factors(M, unknowns[0].size)
        for t in range(run):
            now, before = t % ring, (t - 1) % ring
            if t:
                compiled.predict(Q[before], JF[before], err[before], lanes, delta[t - 1], along[t - 1], ratio[t - 1],
                                 correction, has_correction, cold, self.scale, *unknowns, Q[now], first_order, *factors)
            factors[2][:] = False
            self._newton_into(group, steps[t], Q[now], JF[now], err[now], factors)
            if t:
                compiled.corrections(Q[now], first_order, err[now], err[before], *unknowns[1:], correction, has_correction)
            if now == ring - 1 or t == run - 1:
                compiled.store_steps(t - now, now + 1, run, Q, JF, err, q_out, J_out, err_out)
        return q_out, J_out, err_out

    def _newton(self, group, T: np.ndarray, q0: np.ndarray):
        """Gauss-Newton on the SE(3) error of a group of legs at a set of poses, batched.

        ``T`` has shape (m, 4, 4) and ``q0`` (G, m, nq). Returns q (G, m, nq), J (G, m, 6, nv)
        in the tips' axes (LOCAL), err (G, m).
        """
        if kernels.enabled():
            return self._newton_compiled(group, T, q0)
        legs, models = group["legs"], group["models"]
        ik_v = group["solve_v"]
        leg = legs[0]
        G, m = q0.shape[:2]
        nq, nv = leg.chain.model.nq, leg.chain.model.nv
        # The IK models' q: a free-flyer root at the identity, then the leg's q (a view).
        QF = leg.chain.space.ik_from_chain(q0.reshape(G * m, nq))
        q = leg.chain.space.chain_from_ik(QF)
        # LOCAL Jacobians of the IK models: the root's six columns, then the leg's (a view).
        JF = np.empty((G * m, 6, 6 + nv))
        J = JF[:, :, 6:]
        p_target = np.broadcast_to(T[:, :3, 3], (G, m, 3)).reshape(G * m, 3)
        R_target = np.broadcast_to(T[:, :3, :3], (G, m, 3, 3)).reshape(G * m, 3, 3)
        scale = self.scale
        err_norm = np.full(G * m, np.inf)
        todo = None  # every row
        for iteration in range(IK_MAX_ITERATIONS + 1):
            rows = slice(None) if todo is None else todo
            _evaluate(legs, models, m, QF, todo, JF)
            e = pose_error_from_local_jacobian(JF[rows], p_target[rows], R_target[rows]) / scale
            before = err_norm[rows]
            err_norm[rows] = now = np.sqrt(np.einsum("ij,ij->i", e, e))
            still = (now > IK_POLISH) & ~((now <= IK_TOLERANCE) & (now > 0.5 * before))
            if not still.any() or iteration == IK_MAX_ITERATIONS:
                break
            todo = np.flatnonzero(still) if todo is None else todo[still]
            e = e[still]
            A = J[todo][:, :, ik_v] / scale[:, None]
            dq = gauss_newton_step(A, e, 1e-6 + 1e-3 * np.minimum(err_norm[todo], 1.0))
            # Limit the step so a far seed does not throw the leg around [rad or m]; a
            # non-finite step (a pose beyond float range) stops its row, which then fails.
            big = np.abs(dq).max(axis=1)
            wild = ~np.isfinite(big)
            if wild.any():
                dq[wild], big[wild] = 0.0, 0.0
                err_norm[todo[wild]] = np.inf
                still_rows = ~wild
                todo, dq, big = todo[still_rows], dq[still_rows], big[still_rows]
            dq *= np.minimum(1.0, 0.5 / np.maximum(big, 1e-300))[:, None]
            moved = q[todo]
            group["branches"][0].integrate(moved, dq)
            q[todo] = moved
        err_norm[~np.isfinite(err_norm)] = np.inf
        return q.reshape(G, m, nq).copy(), J.reshape(G, m, 6, nv).copy(), err_norm.reshape(G, m)

    def _newton_compiled(self, group, T: np.ndarray, q0: np.ndarray):
        """:meth:`_newton` with each iteration's NumPy in :func:`stiffpin.kernels.ik.newton_iteration`."""
        leg = group["legs"][0]
        G, m = q0.shape[:2]
        nq, nv = leg.chain.model.nq, leg.chain.model.nv
        q = np.array(q0, float).reshape(G * m, nq)
        JF = np.empty((G * m, 6, nv))
        err = np.empty(G * m)
        self._newton_into(group, T, q, JF, err, self._factors(G * m, group["branches"][0].solve_v.size))
        return q.reshape(G, m, nq), JF.reshape(G, m, 6, nv), err.reshape(G, m)

    @staticmethod
    def _factors(rows: int, n: int):
        """Room for each row's LU factors of its last plain Newton step (n unknowns)."""
        return np.empty((rows, n, n)), np.empty((rows, n), np.int64), np.zeros(rows, bool)

    def _newton_into(self, group, T: np.ndarray, q: np.ndarray, JF: np.ndarray, err: np.ndarray, factors) -> None:
        """The Newton iterations of :meth:`_newton_compiled` in place: q (G m, nq) the legs'
        configurations (C order), from the starts to the solutions; JF (G m, 6, nv) their
        LOCAL Jacobians there (:func:`stiffpin.kernels.ik.local_column`); err
        (G m,) the scaled residuals (inf where not finite); ``factors`` the rows' LU factors of
        their last plain step (:meth:`_factors`). The group's probe tree is one Pinocchio call
        per pose and iteration for all its legs.
        """
        m = T.shape[0]
        T = np.ascontiguousarray(T)
        scale = self.scale
        solve_v, solve_q, continuous = group["branches"][0].kernel_unknowns
        err[:] = np.inf
        active = np.ones(q.shape[0], bool)
        moved = np.empty(m, np.int64)
        jacobians = pin.computeJointJacobians
        tree = self.probe_tree(group)
        model = tree.model
        data = thread_data(tree.store, model)
        Q_tree = tree.configurations(q, m)
        row_type = np.dtype((float, (6, model.nv)))
        poses = np.arange(m)
        for iteration in range(IK_MAX_ITERATIONS + 1):
            k = poses.size
            rows = Q_tree if k == m else Q_tree[poses]
            # One map of one call per pose (a Python loop costs more).
            evaluated = np.fromiter(map(jacobians, itertools.repeat(model, k), itertools.repeat(data, k), rows), dtype=row_type, count=k)
            count = compiled.newton_iteration(evaluated, poses, tree.q_map, tree.v_map, tree.probe_v, JF, T, m, scale, solve_v, solve_q,
                                              continuous, q, err, active, iteration == IK_MAX_ITERATIONS, Q_tree, moved, *factors)
            if not count:
                break
            poses = moved[:count].copy()
        err[~np.isfinite(err)] = np.inf

    # -- one pose ------------------------------------------------------------------------------

    def solve_single(self, T: np.ndarray, qc: np.ndarray, last=None):
        """One pose without batch machinery: each leg's Newton iterations with small NumPy.

        Same tolerance, limits and working modes as :meth:`solve`; ``qc`` is the reference
        configuration. With ``last`` (the previous call's ``(qc, T, predictor Jacobians)`` from
        the same reference) each leg starts from that solution moved by its Jacobian towards
        the new pose (a first-order predictor), else from the reference.

        Returns
        -------
        None where a leg does not converge, leaves its limits or lands in another working mode
        (the batched path then decides and reports); else the compliant configuration (a new
        array), each leg's chain-model Jacobian at the solution (world-aligned axes, shape
        (6, nv)), and the predictor Jacobians for the next call.
        """
        scale = self.scale
        inverse_scale = (1.0 / scale)[:, None]
        p_target, R_target = T[:3, 3], T[:3, :3]
        lwa = pin.LOCAL_WORLD_ALIGNED
        step = None
        if last is not None:
            # The pose step since the last solution, scaled, world-aligned (as the errors below).
            T_last = last[1]
            step = np.concatenate([p_target - T_last[:3, 3], pin.log3(R_target @ T_last[:3, :3].T)]) / scale
        out = qc.copy()
        leg_jacobians, predictors = [], []
        for k, (leg, (branch, signs)) in enumerate(zip(self.legs, self.branches(qc))):
            chain = leg.chain
            model, data, fid = chain.model, chain.data, chain.frame_id
            ik_v = branch.solve_v
            q = branch.reference_q.copy()
            if step is not None and last[2][k].shape[0] == last[2][k].shape[1]:
                _, _, dq, info = _lapack.dgesv(last[2][k], step)
                if not info and np.abs(dq).max() < 0.5:
                    q = chain.space.from_compliant(last[0][None])[0]
                    branch.integrate(q[None], dq[None])
            e = np.empty(6)
            err = math.inf
            for iteration in range(IK_MAX_ITERATIONS + 1):
                J = pin.computeFrameJacobian(model, data, q, fid, lwa)
                M = data.oMf[fid]
                e[:3] = p_target - M.translation
                e[3:] = pin.log3(R_target @ M.rotation.T)
                e /= scale
                before, err = err, math.hypot(*e)  # no overflow for a pose far beyond reach
                if not math.isfinite(err):
                    return None
                if err <= IK_POLISH or (err <= IK_TOLERANCE and err > 0.5 * before) or iteration == IK_MAX_ITERATIONS:
                    break
                A = J[:, ik_v] * inverse_scale
                dq = None
                if A.shape[0] == A.shape[1]:
                    _, _, x, info = _lapack.dgesv(A, e)
                    if not info and math.isfinite(big := float(np.abs(x).max())) and big < 1e6:
                        dq = x
                if dq is None:
                    dq = damped_solve(A[None], e[None], 1e-6 + 1e-3 * min(err, 1.0))[0]
                    big = float(np.abs(dq).max())
                if big > 0.5:
                    dq *= 0.5 / big  # a far seed must not throw the leg around [rad or m]
                branch.integrate(q[None], dq[None])
            if not err <= IK_TOLERANCE:
                return None
            J = J.reshape(6, -1)
            qn = q[None]
            if not branch.normalize(qn)[0]:
                return None
            if not np.all(branch.signs(qn, (J[:, ik_v] * inverse_scale)[None])[0] == signs):
                return None
            chain.space.into_compliant(out[None], qn)
            leg_jacobians.append(J)
            predictors.append(J[:, ik_v] * inverse_scale)
        return out, leg_jacobians, predictors


def _world_columns(chain, Qm: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """World-aligned frame Jacobian columns ``cols`` of a chain at configurations Qm: (N, 6, len(cols))."""
    model, data, fid = chain.model, chain.data, chain.frame_id
    out = np.empty((Qm.shape[0], 6, len(cols)))
    for i, q in enumerate(Qm):
        out[i] = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED).reshape(6, -1)[:, cols]
    return out


def _evaluate(legs, models, m, QF, rows, JF):
    """Pinocchio at the given rows (None: all) of QF, into JF.

    With the IK models (a free-flyer root at the identity over each leg) one LOCAL frame
    Jacobian is the whole of JF's row: the root's columns are Ad(tip^-1) =
    [[R^T, -R^T [p]x], [0, R^T]], which carry the tip's placement, then the leg's columns.
    """
    local = pin.LOCAL
    frame_jacobian = pin.computeFrameJacobian
    for g in range(len(legs)):
        if rows is None:
            mine = range(g * m, (g + 1) * m)
        else:
            lo, hi = np.searchsorted(rows, (g * m, (g + 1) * m))
            mine = rows[lo:hi].tolist()
        model, local_store, fid = models[g]
        data = thread_data(local_store, model)
        for r in mine:
            JF[r] = frame_jacobian(model, data, QF[r], fid, local)


class ProbeTree(NamedTuple):
    """The legs of one IK group, evaluated together by the compiled path.

    ``model`` is the compliant model with every joint off these legs locked (as each leg's chain
    model) and, at each tip, a spherical probe joint (at the identity: its three columns are
    rotations about the tip's own x, y, z axes): one call of ``pinocchio.computeJointJacobians`` gives every leg's WORLD columns and,
    from its probes' columns, its tip's placement (:func:`stiffpin.kernels.ik.tip_from_probes`).
    Per leg (the group's order), ``q_map`` (G, chain nq) and ``v_map`` (G, chain nv) place its
    chain model's q and v in the tree's, ``probe_v`` (G, 3) its probes' columns; ``neutral`` is
    the tree's q where no leg writes (its probes at the identity).
    """

    model: pin.Model
    store: threading.local
    q_map: np.ndarray
    v_map: np.ndarray
    probe_v: np.ndarray
    neutral: np.ndarray

    @classmethod
    def build(cls, cmodel: pin.Model, legs: list) -> ProbeTree:
        joints = [{cmodel.getJointId(name) for name in leg.chain.model.names[1:]} for leg in legs]
        if sum(map(len, joints)) != len(set().union(*joints)):
            raise AssertionError("legs of an IK group share a joint")  # a bug: build_legs refuses it
        tree = pin.Model(reduced_model(cmodel, {0}.union(*joints)))  # a copy: probes are added to it
        probes = []
        for leg in legs:
            frame = tree.frames[frame_id(tree, leg.tip)]
            # One spherical joint: three rotations about the tip's axes (cheaper than three revolute joints).
            probes.append(tree.addJoint(frame.parentJoint, pin.JointModelSpherical(), frame.placement, f"stiffpin_probe_{leg.tip}"))
        q_map, v_map = [], []
        for leg in legs:
            chain = leg.chain.model
            qs, vs = np.empty(chain.nq, np.int64), np.empty(chain.nv, np.int64)
            for jid in range(1, chain.njoints):
                mine, theirs = chain.joints[jid], tree.joints[tree.getJointId(chain.names[jid])]
                qs[mine.idx_q : mine.idx_q + mine.nq] = np.arange(theirs.idx_q, theirs.idx_q + theirs.nq)
                vs[mine.idx_v : mine.idx_v + mine.nv] = np.arange(theirs.idx_v, theirs.idx_v + theirs.nv)
            q_map.append(qs)
            v_map.append(vs)
        probe_v = np.array([tree.joints[j].idx_v + np.arange(3) for j in probes], np.int64)
        return cls(tree, threading.local(), np.stack(q_map), np.stack(v_map), probe_v, pin.neutral(tree))

    def configurations(self, q: np.ndarray, m: int) -> np.ndarray:
        """The tree's q (m, tree nq) of group configurations q (G m, chain nq), row g m + i."""
        Q = np.empty((m, self.neutral.size))
        if kernels.enabled():
            compiled.tree_configurations(q, self.q_map, self.neutral, Q)
            return Q
        Q[:] = self.neutral
        for g, columns in enumerate(self.q_map):
            Q[:, columns] = q[g * m : (g + 1) * m]
        return Q
