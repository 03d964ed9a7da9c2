"""The inverse kinematics of a robot's chains (a parallel robot's legs, an arm): poses to joint values, batched.

Each chain is solved on its own model (springs at rest, rigid joints at their reference value)
by Gauss-Newton on its tip's SE(3) error: a plain Newton step where its Jacobian is square and
well conditioned, damped least squares elsewhere. Every solution is then checked: converged,
inside its joint limits (angles brought back by 2π), and in the chain's working mode
(:mod:`stiffpin.ik.modes`). Within a mode the solution is unique, so the batch's warm starts
(:mod:`stiffpin.ik.lanes`) are kept only where that check passes; elsewhere the pose is solved
again from the reference configuration, then from a fixed set of starts. A result therefore
never depends on the batch it was in, nor on what was solved before; one pose is a batch of one.

:class:`IKSolver` is the solver a robot owns (``robot.ik`` for a parallel robot, one per chain
for a serial robot): its caches (the chains' branches at a reference, the probe trees) and its
state (the last solution of each thread) live in it, and it is the one driver of both
backends (:mod:`stiffpin.ik.backends`: the NumPy reference and numba), which do the per-row
steps: the Newton iterations, the lanes' predictor, the checks.
"""

from __future__ import annotations

import itertools
import threading
from typing import NamedTuple

import numpy as np

from stiffpin import stiffness as sm
from stiffpin.exceptions import ConfigurationError, SingularReferenceError
from stiffpin.ik.backends import backend_of
from stiffpin.ik.lanes import lane_count, lane_steps
from stiffpin.ik.modes import build_branch, mode_text, parse_mode
from stiffpin.ik.probe import ProbeTree
from stiffpin.ik.status import OK
from stiffpin.tolerances import IK_MAX_ITERATIONS

#: Starts tried, after the reference configuration, for a pose whose solution is not found
#: from it in the chain's working mode (drawn once, in each unknown's limits, from a fixed seed).
IK_STARTS = 48
#: Steps of the lanes kept before they are stored in batch order, together.
STORE_STEPS = 16


class IKSolution(NamedTuple):
    """A batch's solutions, every one checked.

    Qc: array, shape (N, compliant nq), the compliant configurations (the reference's values
    where a pose was not reached); ok: array of bool, shape (N,); residual: array, shape (N,),
    the worst chain's scaled residual; failed_leg: array, shape (N,), the first failing chain's
    index (-1 where none), failed_residual its residual and failed_status why it failed
    (:mod:`stiffpin.ik.status`); parts: per group of alike chains, the chains and their
    chain-model Jacobians at the solutions in the tips' own axes (LOCAL; G, N, 6, nv).
    """

    Qc: np.ndarray
    ok: np.ndarray
    residual: np.ndarray
    failed_leg: np.ndarray
    failed_residual: np.ndarray
    failed_status: np.ndarray
    parts: list


class IKSolver:
    """The inverse kinematics of a robot's chains to their tips.

    Parameters
    ----------
    legs: the chains, :class:`~stiffpin.parallel.legs.Leg` each (a parallel robot's legs, or an
        arm's one chain: :func:`stiffpin.ik.arm.arm_leg`), all of one robot.
    modes: {tip: mode text} the working mode of each chain named (others: the reference's).
    label: what a chain is called in messages, ``"leg"`` or ``"arm"``.
    warm_starts: whether a batch's poses start from the solution before them (lanes); else each
        pose starts from the reference. An arm's do not: its modes may leave two solutions in
        one mode (a 6R arm's elbow and wrist flips together), and a warm start would then pick
        one by the batch's order.
    """

    def __init__(self, legs, modes=None, *, label: str = "leg", warm_starts: bool = True):
        self.legs = tuple(legs)
        self.robot = self.legs[0].chain.robot
        self.label = label
        self.warm_starts = warm_starts
        self._modes = dict(modes or {})
        self._branches = {}
        self._trees = {}
        self._scale = None
        self._local = threading.local()

    # -- state ---------------------------------------------------------------------------------

    @property
    def working_modes(self) -> dict:
        """{tip: mode text} of the chains whose mode is chosen (the others take the reference's)."""
        return dict(self._modes)

    def set_working_modes(self, modes, reference: np.ndarray) -> None:
        """Choose the working modes, each checked against its chain at ``reference`` (compliant
        q) now; unchanged where one is refused (:class:`~stiffpin.exceptions.ConfigurationError`).
        A reference at a singularity defines no mode: the modes are then refused, with the fix,
        when a pose is solved from it.
        """
        before = self._modes, self._branches
        self._modes, self._branches = dict(modes or {}), {}
        try:
            self.branches(reference)
        except SingularReferenceError:
            pass
        except ConfigurationError:
            self._modes, self._branches = before
            raise

    @property
    def last_solution(self):
        """The last kinematic solution of this thread (compliant q), or None: the direct
        kinematics' next start (its robot records it).
        """
        return getattr(self._local, "last_solution", None)

    @last_solution.setter
    def last_solution(self, qc) -> None:
        self._local.last_solution = qc

    # -- the chains' models --------------------------------------------------------------------

    @property
    def scale(self) -> np.ndarray:
        """The twist scaling diag(l, l, l, 1, 1, 1) of the chains' characteristic length (kept
        while that length is the same: a batch reads it at every step).
        """
        length = self.legs[0].chain.characteristic_length
        if self._scale is None or self._scale[0] != length:
            self._scale = (length, sm.scaling(length))
        return self._scale[1]

    def probe_tree(self, group) -> ProbeTree:
        """The evaluation model of a group of alike chains (:class:`~stiffpin.ik.probe.ProbeTree`):
        one call of Pinocchio's joint Jacobians evaluates every chain of the group at a pose.
        (Legs share no moving joint: :func:`stiffpin.parallel.legs.build_legs` refuses it.)
        """
        key = tuple(group["index"])
        if key not in self._trees:
            self._trees[key] = ProbeTree.build(self.robot.compliant_model, group["legs"])
        return self._trees[key]

    def branches(self, reference: np.ndarray):
        """Per chain, its :class:`~stiffpin.ik.modes.LegBranch` at the reference configuration
        ``reference`` (compliant q) and the signs its working mode asks for.
        """
        key = reference.tobytes()
        if key not in self._branches:
            if len(self._branches) > 16:
                self._branches.clear()
            scale = self.scale
            out = []
            for leg in self.legs:
                branch = build_branch(leg, leg.chain.space.from_compliant(reference[None])[0], scale, self.label)
                unknowns = [j for j in leg.ik_joints if j not in branch.held]
                out.append((branch, parse_mode(self._modes.get(leg.tip), branch.size, f"{self.label} {leg.tip!r}", branch.function_names(unknowns))))
            self._branches[key] = out
        return self._branches[key]

    def groups(self, reference: np.ndarray):
        """Chains alike in structure and unknowns, solved as one batch. Their springs play no
        part in the kinematics: legs of one group may differ in stiffness (and in geometry: each
        has its own model), and :func:`stiffpin.parallel.aggregation.platform_stiffness_from_ik`
        computes the stiffness of alike springs together.
        """
        groups = {}
        for k, (leg, (branch, signs)) in enumerate(zip(self.legs, self.branches(reference))):
            chain = leg.chain
            key = (chain.model.nq, chain.model.nv, tuple(branch.solve_v), tuple(branch.solve_q), tuple(leg.ik_v),
                   tuple(chain.theta_cols), tuple(chain.q_cols))
            entry = groups.setdefault(key, {"legs": [], "index": [], "branches": [], "signs": []})
            entry["legs"].append(leg)
            entry["index"].append(k)
            entry["branches"].append(branch)
            entry["signs"].append(signs)
        return list(groups.values())

    def mode_names(self, Qc: np.ndarray, reference: np.ndarray) -> list[dict]:
        """Each chain's working mode (text) at compliant configurations Qc, one dict per row."""
        out = [{} for _ in range(Qc.shape[0])]
        scale = self.scale
        for leg, (branch, _) in zip(self.legs, self.branches(reference)):
            Qm = leg.chain.space.from_compliant(Qc)
            J_world = leg.chain.frame_jacobians(Qm)[0][:, :, branch.solve_v]
            signs = branch.signs(Qm, J_world / scale[:, None])
            for i in range(Qm.shape[0]):
                out[i][leg.tip] = mode_text(signs[i])
        return out

    # -- solving -------------------------------------------------------------------------------

    def solve(self, T: np.ndarray, reference: np.ndarray) -> IKSolution:
        """Every chain's solution at each pose, checked.

        Parameters
        ----------
        T: array, shape (N, 4, 4), the tips' poses in the world.
        reference: array, shape (compliant nq,), the reference configuration: where the working
            modes are read, where rigid joints stay and where every cold start begins.
        """
        backend = backend_of(self.robot)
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
            q, J, err = self._solve_group(backend, group, T, q0)
            status = self._check(backend, group, T, q, J, err)
            self._fall_back(backend, group, T, q0, q, J, err, status)
            for g, (k, leg) in enumerate(zip(group["index"], group["legs"])):
                leg.chain.space.into_compliant(Qc, q[g])
                first = (status[g] != OK) & ok & (failed_leg < 0)
                failed_leg[first] = k
                failed_residual[first] = err[g][first]
                failed_status[first] = status[g][first]
                residual = np.maximum(residual, err[g])
            ok &= (status == OK).all(axis=0)
            parts.append((group["legs"], J))
        return IKSolution(Qc, ok, residual, failed_leg, failed_residual, failed_status, parts)

    def _fall_back(self, backend, group, T, q0, q, J, err, status) -> None:
        """Solve again, in place, the poses whose warm-started solution was refused: from the
        reference configuration, then from each of :data:`IK_STARTS` fixed starts in turn.
        """
        for start in itertools.chain([None], self._starts(group, q0)):  # lazily: most batches need none
            rows = np.flatnonzero((status != OK).any(axis=0))
            if not rows.size:
                return
            init = np.broadcast_to((q0 if start is None else start)[:, None, :], (q0.shape[0], rows.size, q0.shape[1])).copy()
            q_r, J_r, err_r = self._newton(backend, group, T[rows], init)
            status_r = self._check(backend, group, T[rows], q_r, J_r, err_r)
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
        length = self.legs[0].chain.characteristic_length
        for _ in range(IK_STARTS):
            start = q0.copy()
            for g, branch in enumerate(branches):
                lo = np.where(np.isfinite(branch.lower), branch.lower, np.where(branch.revolute, -np.pi, -length))
                hi = np.where(np.isfinite(branch.upper), branch.upper, np.where(branch.revolute, np.pi, length))
                branch.set_values(start[g : g + 1], rng.uniform(lo, hi)[None])
            yield start

    def _solve_group(self, backend, group, T: np.ndarray, q0: np.ndarray):
        """IK of a group of G alike chains over a batch of poses T (N, 4, 4) from q0 (G, nq), in
        lanes (:mod:`stiffpin.ik.lanes`), each pose predicted.

        Within a run the next pose starts from the previous solution moved by its Jacobian
        towards the new pose (a first-order predictor), plus, where the run goes on in the same
        direction, the previous predictor's own error scaled by the step (the second-order
        term), so smooth batches converge in one Newton step. The working arrays hold
        :data:`STORE_STEPS` steps of the G lanes (rows g lanes + lane; the step before predicts
        the next), then stored together in batch order. Everything runs in the tips' own axes.

        Returns q (G, N, nq), J (G, N, 6, nv) in the tips' axes (LOCAL), err (G, N).
        """
        leg, branch = group["legs"][0], group["branches"][0]
        G, n = len(group["legs"]), T.shape[0]
        nq, nv = leg.chain.model.nq, leg.chain.model.nv
        lanes = lane_count(n, backend.run, self.warm_starts)
        M = G * lanes
        steps, delta, along, ratio = lane_steps(T, lanes, self.scale)
        run = steps.shape[0]
        cold = np.repeat(q0, lanes, axis=0)  # (M, nq): row g * lanes + lane
        ring = min(run, STORE_STEPS)
        Q = np.empty((ring, M, nq))  # step t in Q[t % ring]
        Q[0] = cold
        JF = np.empty((ring, M, 6, nv))
        err = np.empty((ring, M))
        # Batch order, padded: pose lane * run + t.
        q_out, J_out, err_out = np.empty((G, lanes, run, nq)), np.empty((G, lanes, run, 6, nv)), np.empty((G, lanes, run))
        unknowns = branch.kernel_unknowns
        corrected = (np.zeros((M, unknowns[0].size)), np.zeros(M, bool))
        first_order = np.empty((M, nq))
        factors = _factors(M, unknowns[0].size)
        for t in range(run):
            now, before = t % ring, (t - 1) % ring
            if t:
                backend.predict((Q[before], JF[before], err[before]), lanes, (delta[t - 1], along[t - 1], ratio[t - 1]), corrected, cold,
                                self.scale, unknowns, Q[now], first_order, factors)
            factors[2][:] = False
            self._newton_into(backend, group, steps[t], Q[now], JF[now], err[now], factors)
            if t:
                backend.corrections(Q[now], first_order, err[now], err[before], unknowns, corrected)
            if now == ring - 1 or t == run - 1:
                t0, count = t - now, now + 1
                q_out[:, :, t0 : t0 + count] = Q[:count].reshape(count, G, lanes, nq).transpose(1, 2, 0, 3)
                J_out[:, :, t0 : t0 + count] = JF[:count].reshape(count, G, lanes, 6, nv).transpose(1, 2, 0, 3, 4)
                err_out[:, :, t0 : t0 + count] = err[:count].reshape(count, G, lanes).transpose(1, 2, 0)
        return q_out.reshape(G, -1, nq)[:, :n], J_out.reshape(G, -1, 6, nv)[:, :n], err_out.reshape(G, -1)[:, :n]

    def _newton(self, backend, group, T: np.ndarray, q0: np.ndarray):
        """Gauss-Newton on the SE(3) error of a group of G chains at poses T (m, 4, 4) from q0
        (G, m, nq): q (G, m, nq), J (G, m, 6, nv) in the tips' axes (LOCAL), err (G, m).
        """
        G, m, nq = q0.shape
        nv = group["legs"][0].chain.model.nv
        q = np.array(q0, float).reshape(G * m, nq)
        JF = np.empty((G * m, 6, nv))
        err = np.empty(G * m)
        self._newton_into(backend, group, T, q, JF, err, _factors(G * m, group["branches"][0].solve_v.size))
        return q.reshape(G, m, nq), JF.reshape(G, m, 6, nv), err.reshape(G, m)

    def _newton_into(self, backend, group, T: np.ndarray, q: np.ndarray, JF: np.ndarray, err: np.ndarray, factors) -> None:
        """The Newton iterations in place: q (G m, nq) the chains' configurations (C order),
        from the starts to the solutions; JF (G m, 6, nv) their LOCAL Jacobians there; err
        (G m,) the scaled residuals (inf where not finite); ``factors`` the rows' LU factors of
        their last plain step (:func:`_factors`). The group's probe tree is one Pinocchio call
        per pose and iteration for all its chains.
        """
        m = T.shape[0]
        T = np.ascontiguousarray(T)
        err[:] = np.inf
        active = np.ones(q.shape[0], bool)
        moved = np.empty(m, np.int64)
        tree = self.probe_tree(group)
        Q_tree = tree.configurations(q, m)
        unknowns = group["branches"][0].kernel_unknowns
        state = (q, JF, err, active)
        poses = np.arange(m)
        for iteration in range(IK_MAX_ITERATIONS + 1):
            evaluated = tree.evaluate(Q_tree if poses.size == m else Q_tree[poses])
            count = backend.newton_iteration(evaluated, poses, T, self.scale, tree.layout, unknowns, state, factors,
                                             iteration == IK_MAX_ITERATIONS, Q_tree, moved)
            if not count:
                break
            poses = moved[:count].copy()
        err[~np.isfinite(err)] = np.inf

    def _check(self, backend, group, T, q, J, err) -> np.ndarray:
        """Converged, within limits (angles brought back by 2π, in place), in the working mode:
        the status of each chain's solution, shape (G, m).
        """
        status = np.empty(err.shape, np.int8)
        R = np.ascontiguousarray(T[:, :3, :3])
        for g, (branch, signs) in enumerate(zip(group["branches"], group["signs"])):
            backend.check(q[g], J[g], R, err[g], self.scale, branch, signs, status[g])
        return status


def _factors(rows: int, n: int):
    """Room for each row's LU factors of its last plain Newton step (n unknowns)."""
    return np.empty((rows, n, n)), np.empty((rows, n), np.int64), np.zeros(rows, bool)
