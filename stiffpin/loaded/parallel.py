"""A parallel robot under load: the platform's equilibrium with the legs' closure.

Each leg is a serial chain whose tip is held at the platform pose T (the pinned equilibrium of
:func:`stiffpin.loaded.solve.pinned_equilibrium`): it then receives a reaction w_i(T), the
wrench the platform applies on it. The platform, loaded by the dead wrench F, is in equilibrium
when ``sum_i w_i(T) = F``; Newton on T uses ``dw_i/dT``, the leg's tangent stiffness at its own
loaded state, so the platform's tangent stiffness is their sum (eq. (5) of the paper, each leg
loaded by its share). Following the loading path, the legs' and the platform's Newton steps are
taken together (:func:`coupled_newtons`); legs with rigid twists, and settling, pin every leg to
convergence at each platform pose (:func:`nested_newtons`). Only the ParallelRobot's public API
is used (legs, spaces, kinematics).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stiffpin import metrics
from stiffpin import stiffness as sm
from stiffpin.batched import ELEMENTWISE_MIN_BATCH
from stiffpin.exceptions import ConfigurationError, StiffpinError
from stiffpin.loaded import solve, stability
from stiffpin.loaded.result import LoadedResult
from stiffpin.loaded.serial import (
    EquilibriumBatch,
    checked_load,
    potential,
    robot_limit_violations,
    tangent_view,
    unloaded_view,
)
from stiffpin.loaded.stability import critical_load
from stiffpin.metrics import checked_wrench
from stiffpin.request import checked_on_failure
from stiffpin.spatial import point_transfer, pose_to_coordinates, readonly, skew, tool_offset

#: A settling platform Newton's steps are cut to this [scaled m, rad] (see solve.MAX_SETTLE_STEP).
MAX_SETTLE_STEP = 0.1
#: Largest closure residual [scaled m, rad] of a configuration given as q.
CLOSURE_TOLERANCE = 1e-8


def closed_configuration(robot, q=None, pose=None, actuators=None, reference=None) -> np.ndarray:
    """The unloaded closed configuration (user q) from one of q, a platform pose or actuator values."""
    if sum(x is not None for x in (q, pose, actuators)) != 1:
        raise ConfigurationError("a parallel robot's equilibrium needs one of q (a closed configuration), pose= or actuators=")
    if q is None:  # the commands are a pose (inverse kinematics) or actuator values (direct kinematics)
        return robot.inverse_kinematics(pose, reference=reference) if actuators is None else robot.forward_kinematics(actuators, reference=reference)[1]
    qv = robot.configuration(q)
    residual = robot.closure_residual(qv)
    if residual > CLOSURE_TOLERANCE:
        raise ConfigurationError(f"the configuration does not close the platform (tips {residual:.3g} apart, scaled); give a pose or actuator values")
    return qv


@dataclass
class PlatformState:
    """The platform pose and every leg's pinned state, at load factor ``factor``; ``loaded``: the
    legs' :class:`LegTangent` there, once solved.
    """

    T: np.ndarray
    legs: list
    factor: float = 0.0
    iterations: int = 0
    load_steps: int = 0
    loaded: list | None = None
    #: The :class:`PlatformTangent` at this state, once classified.
    tangent: PlatformTangent | None = None


@dataclass(frozen=True)
class PlatformTangent:
    """What the platform's stability is judged on, and its tangent (see :func:`platform_tangent`):
    K_t and compliance (None where it does not exist) at the platform frame's origin, the rigid
    unit twists, Z (None when nothing is rigid), the resisted wrenches W (6, r), the stability
    and the smallest eigenvalue (:func:`platform_stability`).
    """

    K_t: np.ndarray
    compliance: np.ndarray | None
    rigid: np.ndarray
    Z: np.ndarray | None
    W: np.ndarray
    status: str
    smallest: float


def platform_analysis(pots, leg_states, loaded, length, G=None) -> PlatformTangent:
    """The platform's :class:`PlatformTangent` from its legs' loaded states (``G``: the load's own
    stiffness term, :func:`tool_load`); the compliance is K_t^-1 where it is stable and nothing rigid.
    One pose of :func:`platform_analyses`.
    """
    return platform_analyses(pots, [leg_states], [loaded], length, [G])[0]


def platform_analyses(pots, leg_states, loaded, length, Gs) -> list:
    """:func:`platform_analysis` at many poses (each with its legs' states, loaded states and load
    term), the legs' parts (:func:`_wrench_bases`, :func:`legs_at_minimum_many`) over the poses batched.
    """
    if not loaded:
        return []
    chains = [p.chain for p in pots]
    Ws = _wrench_bases(chains, loaded)
    legs = legs_at_minimum_many(pots, loaded)
    tangents = [_on_allowed_motions(K, states, length) for states, K in zip(leg_states, legs_stiffness(loaded, Gs))]
    plain = [p for p, t in enumerate(tangents) if t[3] is None]
    verdicts = dict(zip(plain, _platform_stabilities([legs[p] for p in plain], [tangents[p][0] for p in plain], [Ws[p] for p in plain], length)))
    for p, t in enumerate(tangents):
        if p not in verdicts:
            verdicts[p] = platform_stability(*legs[p], t[0], Ws[p], length, t[3])
    stable = [p for p in plain if tangents[p][1] is None and verdicts[p][0] == "stable"]
    inverses = dict(zip(stable, np.linalg.inv(np.array([tangents[p][0] for p in stable])) if stable else []))
    out = []
    for p, (K_t, compliance, rigid, Z) in enumerate(tangents):
        out.append(PlatformTangent(K_t, inverses.get(p, compliance), rigid, Z, Ws[p], *verdicts[p]))
    return out


class LegTangent:
    """A pinned leg at its equilibrium: the state, its evaluation (with the Hessian), the tangent
    stiffness dw/dT ``K_t`` (:func:`stiffpin.loaded.solve.tangent_stiffness`, with its ``parts``)
    and the size of the load's Hessian terms [N·m]: row ``index`` of the
    :class:`~stiffpin.loaded.solve.Tangents` its batch computed (``tangents``; the batched
    analyses read the stacks, :func:`_stacked`). A pinned leg's stability is the platform's to
    judge (:func:`platform_stability`: on the motions that keep its tip still).
    """

    __slots__ = ("state", "evaluation", "tangents", "index", "load_terms")

    def __init__(self, state: solve.State, evaluation, tangents: solve.Tangents, index: int, load_terms: float):
        self.state, self.evaluation, self.tangents, self.index, self.load_terms = state, evaluation, tangents, index, load_terms

    @property
    def K_t(self) -> np.ndarray:
        return self.tangents.K[self.index]

    @property
    def parts(self) -> dict:
        return self.tangents[self.index][1]


def legs_stiffness(loaded: list, Gs: list) -> np.ndarray:
    """sum_i K_t,i - G at many poses (each its legs' :class:`LegTangent` s and the load's own
    stiffness term G, :func:`tool_load`; None: zero), shape (k, 6, 6): the legs added in their
    order, each leg's tangents over the poses taken as one stack (:func:`_stacked`).
    """
    K = sum(_stacked([lts[i] for lts in loaded], "K") for i in range(len(loaded[0])))
    return K - np.array([np.zeros((6, 6)) if G is None else G for G in Gs])


def _stacked(lts: list, name: str) -> np.ndarray:
    """The :class:`~stiffpin.loaded.solve.Tangents` stack ``name`` (A, J, K, P, S ...) at each leg
    tangent's row, in order: one fancy index where one batch computed them all.
    """
    tangents = lts[0].tangents
    if all(lt.tangents is tangents for lt in lts):
        return getattr(tangents, name)[np.fromiter((lt.index for lt in lts), int, len(lts))]
    return np.array([getattr(lt.tangents, name)[lt.index] for lt in lts])


def leg_tangent(pot, rest, state: solve.State, gravity: float) -> LegTangent:
    """The :class:`LegTangent` of a leg pinned at ``state`` (its wrench the reaction), from the
    state's own evaluation and rank decision where it kept them. One item of :func:`leg_tangents`.
    """
    return leg_tangents([pot], [rest], [state], gravity)[0]


def leg_tangents(pots, rests, states, gravity: float, solved: bool = False) -> list:
    """:func:`leg_tangent` of legs of one :func:`~stiffpin.loaded.solve.chain_shape` at many pinned
    states (each with its potential and rest), the tangents in one batched
    :func:`stiffpin.loaded.solve.tangent_stiffnesses`. ``solved``: the states are as
    :func:`~stiffpin.loaded.solve.pinned_equilibria` returned them under ``gravity``, each with its
    evaluation there (its postcondition).
    """
    evs = [s.evaluation for s in states] if solved else solve.kept_evaluations(states, [s.wrench for s in states], gravity, rests)
    missing = [i for i, ev in enumerate(evs) if ev is None]
    for group in solve.by_chain(pots, missing):
        pot = pots[group[0]]
        stack = solve.evaluation_stack(pot, [states[i].qm for i in group], [rests[i] for i in group], [states[i].wrench for i in group], gravity)
        for f, i in enumerate(group):
            evs[i] = solve.evaluation_of(stack, f)
    pot = pots[0]
    x = pot.x_cols
    A = np.array([ev.A for ev in evs])[:, x[:, None], x]
    J = np.array([ev.J for ev in evs])[:, :, x]
    tangents = solve.tangent_stiffnesses(A, J, pot.n_springs, pot.chain.characteristic_length, [solve.held_basis(s) for s in states],
                                         bool(pot.chain.backend.lanes_equilibria))
    terms = np.empty(len(states))
    wrenches = np.array([s.wrench for s in states])
    for group in solve.by_chain(pots, range(len(states))):
        terms[group] = solve.load_terms(pots[group[0]], wrenches[group], gravity)
    return [LegTangent(s, ev, tangents, i, t) for i, (s, ev, t) in enumerate(zip(states, evs, terms.tolist()))]


def legs_at(pots, rests, T, gravity, leg_states, analyses=None):
    """Each leg pinned at T under ``gravity`` from its state, and its :class:`LegTangent` there; a
    leg already at its equilibrium there (its state returned itself) keeps its tangent from ``analyses``.
    One pose of :func:`_legs_at_many`.
    """
    solved = _legs_at_many(pots, [rests], [T], gravity, [leg_states], [analyses])[0]
    if solved is None:
        raise solve.EquilibriumError("the pinned equilibrium did not converge (the imposed pose is out of the chain's reach or too far)")
    return solved


def _legs_at_many(pots, rests, Ts, gravity, leg_states, analyses) -> list:
    """:func:`legs_at` at many platform poses Ts (each with its legs' rests, states and analyses,
    or None): the pinned solves and the tangents of the legs of one shape over every pose in
    lock-step (:func:`stiffpin.loaded.solve.pinned_equilibria`, :func:`leg_tangents`). Per pose
    (states, loaded), None where a leg's pinned solve failed.
    """
    k, L = len(Ts), len(pots)
    states = [[None] * L for _ in range(k)]
    failed = [False] * k
    shapes = _groups([solve.chain_shape(p) for p in pots])
    for legs in shapes:
        items = [(p, i) for p in range(k) for i in legs]
        solved = solve.pinned_equilibria([pots[i] for _, i in items], [rests[p][i] for p, i in items], [Ts[p] for p, _ in items], gravity,
                                         [leg_states[p][i] for p, i in items])
        for (p, i), s in zip(items, solved):
            states[p][i] = s
            if s is None:
                failed[p] = True
    loaded = [[None] * L for _ in range(k)]
    for legs in shapes:
        need = []
        for p in (p for p in range(k) if not failed[p]):
            for i in legs:
                s = states[p][i]
                kept = analyses[p][i] if analyses[p] is not None and s is leg_states[p][i] else None
                if kept is not None and kept.state is s and kept.evaluation is s.evaluation:
                    loaded[p][i] = kept
                else:
                    need.append((p, i))
        if need:
            for (p, i), lt in zip(need, leg_tangents([pots[i] for _, i in need], [rests[p][i] for p, i in need], [states[p][i] for p, i in need], gravity,
                                                     solved=True)):
                loaded[p][i] = lt
    return [None if failed[p] else (states[p], loaded[p]) for p in range(k)]


def tool_load(T: np.ndarray, tool: np.ndarray | None, wrench: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A dead wrench at a tool point fixed in the platform (``tool``, shape (4, 4), in the platform
    frame; None: at its origin) as the wrench at the platform frame's origin, (f, m + r x f) with
    r = R t [m], and its derivative over platform twists: G, shape (6, 6), d(r x f) = [f]x [r]x dphi.
    """
    G = np.zeros((6, 6))
    if tool is None:
        return wrench, G
    r = T[:3, :3] @ tool[:3, 3]
    f = wrench[:3]
    G[3:, 3:] = skew(f) @ skew(r)
    return np.concatenate([f, wrench[3:] + np.cross(r, f)]), G


def platform_newton(pots, rests, wrench, gravity, state: PlatformState, length: float, mode: str = stability.SETTLE, tool=None):
    """Newton on the platform pose at a fixed load from ``state``; a :class:`PlatformState` (its
    ``loaded`` set) or None. ``mode`` as :func:`stiffpin.loaded.solve.newton_free`: following the
    path, the first step is at most ``solve.MAX_CORRECTION`` and the steps contract. ``tool``:
    the wrench acts at that tool point (:func:`tool_load`). One pose of :func:`platform_newtons`.
    """
    return platform_newtons(pots, [rests], [wrench], gravity, [state], length, mode, tool)[0]


def platform_newtons(pots, rests, wrenches, gravity, states, length: float, mode: str = stability.SETTLE, tool=None) -> list:
    """:func:`platform_newton` at many poses in lock-step (each with its legs' rests, its wrench and
    its start); per pose its :class:`PlatformState` or None. Following the path, the legs and the
    platform take their Newton steps together (:func:`coupled_newtons`); a pose it hands back
    (a leg with rigid twists, a singular leg system), and settling, take the nested steps
    (:func:`nested_newtons`: the legs pinned to convergence at each platform pose).
    """
    out: list = [None] * len(states)
    nested = list(range(len(states)))
    if mode == stability.FOLLOW:
        coupled = coupled_newtons(pots, rests, wrenches, gravity, states, length, tool)
        nested = [p for p, solved in enumerate(coupled) if solved is HANDED_OVER]
        out = [None if solved is HANDED_OVER else solved for solved in coupled]
    if nested:
        for p, solved in zip(nested, nested_newtons(pots, [rests[p] for p in nested], [wrenches[p] for p in nested], gravity,
                                                     [states[p] for p in nested], length, mode, tool)):
            out[p] = solved
    return out


#: A pose :func:`coupled_newtons` hands to the nested Newton.
HANDED_OVER = object()


def coupled_newtons(pots, rests, wrenches, gravity, states, length: float, tool=None) -> list:
    """Newton on the platform pose and every leg's configuration and tip wrench together, at a fixed
    load from ``states``, following the path (its step rules: the first step at most
    ``solve.MAX_CORRECTION``, the steps contracting, a leg's at most 0.5 scaled).

    Each leg's pinned Newton system (:func:`stiffpin.loaded.solve.pinned_equilibria`'s KKT matrix M)
    is solved for its own residual and for a unit motion of its tip, [[A, J^T], [J, 0]] X =
    [[-G, 0], [e, D_l^-1 D]]: the leg's step is X_0 + X_T u for a platform step dT = D u, and its
    wrench's change is linear in u too, with slope K_t D (its tangent stiffness). The platform's
    equilibrium, sum_i (w_i + dw_i) = F + G_F dT, then gives u: one solve of the legs' systems and
    one of the platform's per iteration, where the nested Newton pins every leg to convergence at
    every platform pose. Both converge to the same equilibrium, quadratically.

    Per pose its :class:`PlatformState` (the legs' states and tangents at the last evaluation), or
    :data:`HANDED_OVER` where a leg has rigid twists or its system is singular (a self-motion), or a
    step breaks the path's rules: the nested Newton takes that pose from its start and decides.
    """
    k, L = len(states), len(pots)
    out: list = [None] * k
    D = sm.scaling(length)
    T = np.array([s.T for s in states], float)
    qm = [np.array([s.legs[i].qm for s in states], float) for i in range(L)]
    w = [np.array([np.zeros(6) if s.legs[i].wrench is None else s.legs[i].wrench for s in states], float) for i in range(L)]
    held = [np.array([np.nan if s.legs[i].rank_held is None else s.legs[i].rank_held for s in states]) for i in range(L)]
    rest = [np.array([r[i] for r in rests], float) for i in range(L)]
    loads = np.asarray(wrenches, float)
    compiled = bool(pots[0].chain.backend.lanes_equilibria)
    shapes = _groups([solve.chain_shape(p) for p in pots])
    previous = np.full(k, np.inf)
    act = np.arange(k)
    for it in range(1, solve.MAX_ITERATIONS + 1):
        a = len(act)
        stacks = [solve.evaluation_stack(pots[i], qm[i][act], rest[i][act], w[i][act], gravity) for i in range(L)]
        handed = np.zeros(a, bool)
        X = [None] * L  # each leg's X (a, n + 6, 7)
        tips = np.zeros(a)  # the largest tip error over the legs [scaled]
        Kp, r0 = np.zeros((a, 6, 6)), np.zeros((a, 6))  # sum_i K_t,i D and the legs' own wrench changes' sum
        for legs in shapes:
            pot = pots[legs[0]]
            x, n = pot.x_cols, len(pot.x_cols)
            Dl = sm.scaling(pot.chain.characteristic_length)
            J = np.concatenate([stacks[i][2][:, :, x] for i in legs])  # leg-major: leg legs[j] at rows j a ... (j + 1) a
            bases, decided = solve.rank_decisions(J, pot.chain.characteristic_length, np.concatenate([held[i][act] for i in legs]))
            B = np.zeros((len(J), n + 6, 7))
            B[:, :n, 0] = -np.concatenate([stacks[i][0][:, x] for i in legs])
            e = solve.endpoint_error(np.tile(T[act], (len(legs), 1, 1)), np.concatenate([stacks[i][3] for i in legs])) / Dl
            B[:, n:, 0] = e
            B[:, n:, 1:] = np.diag(D / Dl)
            M = solve.kkt_matrices(np.concatenate([stacks[i][1][:, x[:, None], x] for i in legs]), J / Dl[:, None])
            Xs, ok = solve.stacked_solves(M, B, compiled)
            bad = ~ok | np.array([b is not None for b in bases])
            for j, i in enumerate(legs):
                rows = slice(j * a, (j + 1) * a)
                held[i][act] = decided[rows]
                X[i] = Xs[rows]
                handed |= bad[rows]
                tips = np.maximum(tips, np.abs(e[rows]).max(axis=1))
                Kp -= Xs[rows, n:, 1:] / Dl[:, None]
                r0 += Xs[rows, n:, 0] / Dl
        if tool is None:
            F, GF = loads[act], np.zeros((a, 6, 6))
        else:
            at_tool = [tool_load(T[p], tool, loads[p]) for p in act.tolist()]
            F, GF = np.array([f for f, _ in at_tool]), np.array([G for _, G in at_tool])
        Ks = D[:, None] * (Kp - GF * D[None, :])
        rhs = D * (F - sum(w[i][act] for i in range(L)) + r0)
        Ks[handed], rhs[handed] = np.eye(6), 0.0  # (their legs' systems may be NaN)
        # the platform's system is regular where the legs resist every wrench; a singular one by least squares
        u, ok = solve.stacked_solves(Ks, rhs[:, :, None], compiled)
        u = u[:, :, 0]
        if not ok.all():
            u[~ok] = solve.lstsq_many(Ks[~ok], rhs[~ok], 1e-13)
        sizes = np.maximum(np.abs(u).max(axis=1), tips)
        steps = []
        for i in range(L):
            pot = pots[i]
            n = len(pot.x_cols)
            sol = X[i][:, :, 0] + np.einsum("anc,ac->an", X[i][:, :, 1:], u)
            moved = np.abs(sol[:, :n] * pot.free_scale).max(axis=1, initial=0.0)
            handed |= ~(moved <= 0.5) & np.isfinite(moved)  # a huge leg step: a near-singular system (a self-motion)
            sizes = np.maximum(sizes, moved)
            steps.append((sol, moved))
        done = ~handed & ((sizes < solve.STEP_TOLERANCE) | solve.converged(sizes, previous[act]))
        limit = np.where(it == 1, solve.MAX_CORRECTION, solve.CONTRACTION * previous[act])
        refused = ~handed & ~done & (~np.isfinite(sizes) | (sizes > 0.5) | ((sizes > limit) & (sizes > solve.STAGNATION_TOLERANCE)))
        for p in act[handed | refused].tolist():  # a step the path's rules refuse: the nested Newton decides
            out[p] = HANDED_OVER
        if done.any():
            finished = np.flatnonzero(done)
            poses = act[finished]
            Tf = list(T[poses])  # (fancy indexing copies: each leg's rows taken once, not item by item)
            taken = [(list(qm[i][poses]), list(w[i][poses]), list(rest[i][poses]), held[i][poses].tolist()) for i in range(L)]
            leg_states = [[solve.pinned_state(pots[i], stacks[i], f, taken[i][0][b], taken[i][1][b], it, taken[i][2][b], gravity, taken[i][3][b], Tf[b])
                           for i in range(L)] for b, f in enumerate(finished.tolist())]
            tangents = [[None] * L for _ in finished]
            for legs in shapes:
                items = [(b, i) for b in range(len(finished)) for i in legs]
                for (b, i), lt in zip(items, leg_tangents([pots[i] for _, i in items], [taken[i][2][b] for b, i in items],
                                                          [leg_states[b][i] for b, i in items], gravity, solved=True)):
                    tangents[b][i] = lt
            for b, f in enumerate(finished.tolist()):
                p = int(act[f])
                out[p] = PlatformState(leg_states[b][0].target, leg_states[b], states[p].factor, states[p].iterations + it, loaded=tangents[b])
        going = ~handed & ~done & ~refused
        if not going.any():
            break
        rows = act[going]
        for i in range(L):
            sol, moved = steps[i]
            pot = pots[i]
            n = len(pot.x_cols)
            dv = np.zeros((len(rows), pot.model.nv))
            dv[:, pot.x_cols] = sol[going, :n]
            qm[i][rows] = solve.integrated(pot, qm[i][rows], dv)
            w[i][rows] -= sol[going, n:] / sm.scaling(pot.chain.characteristic_length)
            held[i][rows] += moved[going]  # NaN (none held) stays NaN
        for f in np.flatnonzero(going).tolist():
            p = int(act[f])
            step = D * u[f]
            T[p][:3, 3] += step[:3]
            T[p][:3, :3] = pin.exp3(step[3:]) @ T[p][:3, :3]
        previous[act[going]] = sizes[going]
        act = act[going]
    return out


def nested_newtons(pots, rests, wrenches, gravity, states, length: float, mode: str = stability.SETTLE, tool=None) -> list:
    """:func:`platform_newtons` by nested steps: at each platform pose every leg pinned to its
    equilibrium there (:func:`_legs_at_many`, over the poses batched), then the platform's step
    from their tangents; per pose its :class:`PlatformState` or None.
    """
    k = len(states)
    out: list = [None] * k
    T = [s.T.copy() for s in states]
    leg_states, loaded = [s.legs for s in states], [s.loaded for s in states]
    previous = np.full(k, np.inf)
    D = sm.scaling(length)
    active = list(range(k))
    for it in range(1, (solve.SETTLE_ITERATIONS if mode == stability.SETTLE else solve.MAX_ITERATIONS) + 1):
        solved = _legs_at_many(pots, [rests[i] for i in active], [T[i] for i in active], gravity, [leg_states[i] for i in active],
                               [loaded[i] for i in active])
        going = []
        active = [i for i, legs in zip(active, solved) if legs is not None]
        for i, legs in zip(active, (legs for legs in solved if legs is not None)):
            leg_states[i], loaded[i] = legs
        steps = _platform_steps([leg_states[i] for i in active], [loaded[i] for i in active], [T[i] for i in active],
                                [wrenches[i] for i in active], tool, D, length)
        for i, (step, size) in zip(active, steps):
            if size < solve.STEP_TOLERANCE or solve.converged(size, previous[i]):
                out[i] = PlatformState(T[i], leg_states[i], states[i].factor, states[i].iterations + it, loaded=loaded[i])
                continue
            limit = solve.MAX_CORRECTION if it == 1 else solve.CONTRACTION * previous[i]
            if not np.isfinite(size) or (mode == stability.FOLLOW and (size > 0.5 or (size > limit and size > solve.STAGNATION_TOLERANCE))):
                continue
            if size > MAX_SETTLE_STEP:  # settling: free motions move by steps the legs' pinned solves can follow
                step, size = step * (MAX_SETTLE_STEP / size), MAX_SETTLE_STEP
            previous[i] = size
            T[i] = T[i].copy()
            T[i][:3, 3] += step[:3]
            T[i][:3, :3] = pin.exp3(step[3:]) @ T[i][:3, :3]
            going.append(i)
        active = going
        if not active:
            break
    return out


def _platform_steps(leg_states, loaded, Ts, wrenches, tool, D, length) -> list:
    """:func:`_platform_step` at many poses (each its legs' states and loaded states, its pose and
    wrench): the poses without a rigid leg in one batched least-squares solve.
    """
    out: list = [None] * len(Ts)
    plain = []
    for p, states in enumerate(leg_states):
        if any(s.rigid_basis is not None for s in states):
            out[p] = _platform_step(states, loaded[p], Ts[p], wrenches[p], tool, D, length)
        else:
            plain.append(p)
    if plain:
        loads = [tool_load(Ts[p], tool, wrenches[p]) for p in plain]
        residual = np.array([f for f, _ in loads]) - np.array([[s.wrench for s in leg_states[p]] for p in plain]).sum(axis=1)
        K = legs_stiffness([loaded[p] for p in plain], [G for _, G in loads])
        steps = D * solve.lstsq_many(D[:, None] * K * D[None, :], D * residual, 1e-13)
        sizes = np.maximum(np.abs(steps[:, :3]).max(axis=1) / length, np.abs(steps[:, 3:]).max(axis=1))
        for p, step, size in zip(plain, steps, sizes.tolist()):
            out[p] = (step, size)
    return out


def _platform_step(leg_states, loaded, T, wrench, tool, D, length) -> tuple[np.ndarray, float]:
    """The platform Newton's step (6,) [m, rad] from pose T and its size (scaled, with the rigid
    legs' gap); a rigid leg's state takes its share of the reaction.
    """
    load, G = tool_load(T, tool, wrench)
    residual = load - sum(s.wrench for s in leg_states)
    K = legs_stiffness([loaded], [G])[0]
    rigid = [(s, s.rigid_basis) for s in leg_states if s.rigid_basis is not None]
    Ks = D[:, None] * K * D[None, :]
    if rigid:
        # legs with rigid twists: the platform moves to their tips along those twists
        # (N_i^T dT_s = -N_i^T e_i) and they carry the rest of the load as reactions N_i rho_i
        N = np.hstack([b for _, b in rigid])
        k = N.shape[1]
        M = np.zeros((6 + k, 6 + k))
        M[:6, :6], M[:6, 6:], M[6:, :6] = Ks, N, N.T
        sol = np.linalg.lstsq(M, np.concatenate([D * residual, -np.concatenate([s.rigid_error for s, _ in rigid])]), rcond=1e-13)[0]
        at = 6
        for s, b in rigid:
            s.wrench = s.wrench + (b @ sol[at : at + b.shape[1]]) / D
            s.evaluation = None  # it was at the wrench before the reaction
            at += b.shape[1]
        step = D * sol[:6]
        gap = max(np.abs(s.rigid_error).max() for s, _ in rigid)
    else:
        step = D * np.linalg.lstsq(Ks, D * residual, rcond=1e-13)[0]
        gap = 0.0
    return step, max(np.abs(step[:3]).max() / length, np.abs(step[3:]).max(), gap)


class PlatformPath:
    """A parallel robot's platform under ``factor`` times (wrench, gravity), each leg pinned at its
    tip: the :class:`~stiffpin.loaded.stability.PathProblem` of a parallel robot.
    """

    def __init__(self, pots, rests, wrench, gravity, length, tool=None):
        self.pots, self.rests, self.wrench, self.gravity, self.length = pots, rests, np.asarray(wrench, float), float(gravity), length
        self.tool = tool

    def correct(self, factor, predicted, mode):
        start = PlatformState(predicted.T, predicted.legs, factor, 0, loaded=predicted.loaded)
        state = platform_newton(self.pots, self.rests, factor * self.wrench, factor * self.gravity, start, self.length, mode, self.tool)
        return state, (0 if state is None else state.iterations)

    def classify(self, factor, state):
        if state.loaded is None:
            state.legs, state.loaded = legs_at(self.pots, self.rests, state.T, factor * self.gravity, state.legs)
        G = tool_load(state.T, self.tool, factor * self.wrench)[1]
        state.tangent = platform_analysis(self.pots, state.legs, state.loaded, self.length, G)
        return state.tangent.status, state.tangent.smallest

    def extrapolate(self, before, last, ratio):
        d = solve.endpoint_error(last.T, before.T)
        T = last.T.copy()
        T[:3, 3] += ratio * d[:3]
        T[:3, :3] = pin.exp3(ratio * d[3:]) @ T[:3, :3]
        legs = []
        for pot, a, b in zip(self.pots, before.legs, last.legs):
            qm = pin.integrate(pot.model, b.qm, ratio * pin.difference(pot.model, a.qm, b.qm))
            legs.append(solve.State(qm, b.wrench + ratio * (b.wrench - a.wrench)))
        return PlatformState(T, legs)

    def point(self, state: PlatformState) -> stability.PathPoint:
        """``state`` (an equilibrium at its factor) as a point of the path."""
        return stability.PathPoint(state.factor, state, *self.classify(state.factor, state))


def platform_equilibrium(pots, rests, wrench, gravity, length, start: PlatformState, to_factor: float = 1.0, tool=None):
    """The platform's equilibrium at ``to_factor`` times the load on the loading path from ``start``
    (an equilibrium at its factor): (PlatformState, legs' loaded states, PathEnd).

    Raises
    ------
    EquilibriumError: where the path stops short of ``to_factor`` (``error.critical``).
    """
    problem = PlatformPath(pots, rests, wrench, gravity, length, tool)
    end = stability.follow(problem, problem.point(start), to_factor)
    if end.critical is not None:
        raise solve.EquilibriumError(stability.stop_message(end.critical, "platform equilibrium"), end.critical)
    state = end.point.state
    state.iterations, state.load_steps = end.iterations, end.steps
    return state, state.loaded, end


def platform_resolve(pots, rests, wrench, gravity, length, state: PlatformState):
    """The platform's equilibrium under (wrench, gravity) from a nearby ``state`` (a warm start after
    a small change of the commands): (PlatformState, legs' loaded states).
    """
    solved = platform_newton(pots, rests, wrench, gravity, state, length, stability.SETTLE)
    if solved is None:
        raise solve.EquilibriumError("no platform equilibrium found near the previous one; reduce the load or the change of commands")
    return solved, solved.loaded


def platform_stability(legs_smallest: float, leg_buckled: bool, K_t, W, length, motions=None) -> tuple[str, float]:
    """Stable when every pinned leg is at a minimum (the legs' verdict of
    :func:`legs_at_minimum_many`: their smallest eigenvalue and whether one buckled, on the
    motions that keep its tip still) and the platform's symmetric tangent stiffness is positive
    definite on the wrenches the robot resists, among the motions the legs allow (``motions``,
    scaled units, shape (6, z), see :func:`platform_tangent`; None: every twist); ``"neutral"``
    when it has free motions. Without rigid twists one pose of :func:`_platform_stabilities`.
    """
    if motions is None or motions.shape[1] >= 6:
        return _platform_stabilities([(legs_smallest, leg_buckled)], [K_t], [W], length)[0]
    # rigid twists: the resisted wrenches among the motions the legs allow
    D = sm.scaling(length)
    Ks = D[:, None] * (0.5 * (K_t + K_t.T)) * D[None, :]
    U, sv, _ = np.linalg.svd(W * (1.0 / D)[:, None]) if W.size else (np.eye(6), np.zeros(0), None)
    r = int(np.sum(sv > 1e-8 * sv.max())) if sv.size else 0
    Uz, sz, _ = np.linalg.svd(motions.T @ U[:, :r]) if r else (np.eye(motions.shape[1]), np.zeros(0), None)
    r = int(np.sum(sz > 1e-8 * sz.max())) if sz.size else 0
    B = motions @ Uz[:, :r]
    return _verdict(np.linalg.eigvalsh(B.T @ Ks @ B) if r else np.zeros(1), r, motions.shape[1], legs_smallest, leg_buckled)


def _verdict(values, r: int, full: int, legs_smallest: float, leg_buckled: bool) -> tuple[str, float]:
    """The platform's stability from the eigenvalues (ascending) of its symmetric stiffness on the r
    resisted wrenches among ``full`` motions, and the legs' verdict: unstable where a leg buckled or
    an eigenvalue is negative beyond round-off, neutral where r < full, else stable; and the smallest.
    """
    smallest = min(float(values[0]), legs_smallest)
    if leg_buckled or values[0] < -solve.NEUTRAL_RTOL * max(np.abs(values).max(), 1e-300):
        return "unstable", min(smallest, -0.0)
    return ("neutral" if r < full else "stable"), smallest


def _platform_stabilities(legs, K_ts, Ws, length) -> list:
    """:func:`platform_stability` at many poses without rigid twists (each the legs' verdict, its
    K_t and resisted wrenches W): the wrenches' bases (W padded with zero columns, which add zero
    singular values only) and the reduced stiffnesses' eigenvalues in batched calls.
    """
    k = len(K_ts)
    if k == 0:
        return []
    D = sm.scaling(length)
    K = np.array(K_ts)
    Ks = D[:, None] * (0.5 * (K + np.swapaxes(K, 1, 2))) * D[None, :]
    width = max(W.shape[1] for W in Ws)
    padded = np.zeros((k, 6, max(width, 1)))
    for p, W in enumerate(Ws):
        padded[p, :, : W.shape[1]] = W * (1.0 / D)[:, None]
    U, sv, _ = np.linalg.svd(padded)
    ranks = np.sum(sv > 1e-8 * sv.max(axis=1, keepdims=True), axis=1)
    out: list = [None] * k
    for r in np.unique(ranks).tolist():
        members = np.flatnonzero(ranks == r)
        B = U[members, :, :r]
        values = np.linalg.eigvalsh(np.swapaxes(B, 1, 2) @ Ks[members] @ B) if r else np.zeros((len(members), 1))
        for p, vals in zip(members.tolist(), values):
            out[p] = _verdict(vals, r, 6, *legs[p])
    return out


def legs_at_minimum_many(pots, loaded) -> list:
    """Each pinned leg's symmetric loaded Hessian on the motions that keep its tip still (null(J),
    scaled coordinates), at many poses (each its legs' loaded states): per pose the smallest
    eigenvalue over its legs, and whether one is negative beyond round-off. The legs of one shape
    (:func:`~stiffpin.loaded.solve.chain_shape`), over every pose, go through each factorization
    in one batched call.
    """
    k = len(loaded)
    smallest, buckled = np.full(k, np.inf), np.zeros(k, bool)
    if not k:
        return []
    for legs in _groups([solve.chain_shape(p) for p in pots]):
        x = pots[legs[0]].x_cols
        lts = [loaded[p][i] for i in legs for p in range(k)]  # leg-major: leg legs[j] at rows j k ... (j + 1) k
        poses = np.tile(np.arange(k), len(legs))
        scale = pots[legs[0]].free_scale  # one shape: one scale
        J = _stacked(lts, "J")  # (the free coordinates' columns)
        # the rank: J's singular values above 1e-12 of the largest; six where the leg's state holds
        # its columns full rank with margin (solve.rank_decisions, made where it was solved) or
        # the screen of metrics.surely_spanning finds them above RIGID_RTOL of it, the others from the SVD
        ranks = np.full(len(J), 6)
        check = np.flatnonzero([lt.state.rank_held is None for lt in lts])
        if check.size and len(check) >= ELEMENTWISE_MIN_BATCH and J.shape[-1] >= 6:
            check = check[~metrics.surely_spanning(J[check])]
        if check.size:
            s = np.linalg.svd(J[check], compute_uv=False)
            ranks[check] = np.sum(s > 1e-12 * s.max(axis=1, keepdims=True), axis=1)
        whole = bool((ranks == 6).all())
        for rank in np.unique(ranks).tolist():
            if rank == len(x):
                continue  # no motion keeps the tip still
            sub = slice(None) if whole else np.flatnonzero(ranks == rank)
            members = lts if whole else [lts[b] for b in sub.tolist()]
            A = _stacked(members, "A")
            # an orthonormal basis Zs of those motions in scaled coordinates u = dx / scale,
            # null(J diag(scale)): with J's six rows independent, the last columns of the complete
            # QR of its transpose (one factorization, where the SVD's vectors cost three times more)
            if rank == 6:
                Zs = np.linalg.qr(np.swapaxes(J[sub] * scale[None, None, :], 1, 2), mode="complete")[0][:, :, rank:]
            else:  # the right singular vectors past the rank, in scaled coordinates
                Zs = np.linalg.qr(np.swapaxes(np.linalg.svd(J[sub])[2][:, rank:], 1, 2) / scale[None, :, None])[0]
            As = scale[None, :, None] * (A + np.swapaxes(A, 1, 2)) * scale[None, None, :]
            values = np.linalg.eigvalsh(0.5 * (np.swapaxes(Zs, 1, 2) @ As @ Zs))
            terms = np.array([lt.load_terms for lt in members])
            # a self-motion of the leg (a spin about its own line) is neutral: its eigenvalue is
            # zero to round-off of the springs' terms, or of the load's
            tol = np.maximum(solve.NEUTRAL_RTOL * terms, 1e-12 * np.abs(values).max(axis=1))
            np.minimum.at(smallest, poses[sub], values[:, 0])
            np.logical_or.at(buckled, poses[sub], values[:, 0] < -tol)
    return [(float(a), bool(b)) for a, b in zip(smallest, buckled)]


def _groups(keys) -> list:
    """Indices grouped by equal key, in first-seen order."""
    out: dict = {}
    for i, k in enumerate(keys):
        out.setdefault(k, []).append(i)
    return list(out.values())


def platform_tangent(leg_states, loaded, length, G=None):
    """The platform's tangent stiffness and compliance, on the motions its legs allow.

    ``G``: the load's own stiffness term (:func:`tool_load`), subtracted from the legs' sum.

    Each leg with rigid twists (its state's ``rigid_basis`` N_i, scaled) holds the platform to
    motions t with N_i^T t_s = 0: Z, an orthonormal basis (scaled) of those of every leg. Then
    K_t = Z (Z^T K_s Z) Z^T with K_s = D (sum_i K_t,i) D, the compliance Z (Z^T K_s Z)^-1 Z^T
    (where that is invertible), in SI; the rest are the platform's rigid twists.

    Returns
    -------
    (K_t, compliance or None, rigid unit twists (6, k) [m, rad], Z or None when nothing is rigid).
    """
    return _on_allowed_motions(legs_stiffness([loaded], [G])[0], leg_states, length)


def _on_allowed_motions(K, leg_states, length):
    """:func:`platform_tangent` from the legs' sum K (:func:`legs_stiffness`)."""
    rigid = [s.rigid_basis for s in leg_states if s.rigid_basis is not None]
    if not rigid:
        return K, None, np.zeros((6, 0)), None
    D = sm.scaling(length)
    U, sv, _ = np.linalg.svd(np.hstack(rigid), full_matrices=True)
    k = int(np.sum(sv > 1e-8 * sv.max()))
    Z = U[:, k:]
    Ks = D[:, None] * K * D[None, :]
    reduced = Z.T @ Ks @ Z
    K_t = (Z @ reduced @ Z.T) / D[:, None] / D[None, :]
    try:
        compliance = (Z @ np.linalg.solve(reduced, Z.T)) * D[:, None] * D[None, :] if np.linalg.cond(reduced) < 1e14 else None
    except np.linalg.LinAlgError:
        compliance = None
    return K_t, compliance, solve.unit_twists(U[:, :k], D), Z


def equilibrium(robot, q=None, *, pose=None, actuators=None, reference=None, wrench=None, gravity=False, critical: bool = False, frame=None,
                tcp=None) -> LoadedResult:
    """A parallel robot's static equilibrium under a platform wrench and gravity.

    Parameters
    ----------
    q, pose, actuators: the commands, one of them (see ``ParallelRobot.analyze``): the actuators'
        springs rest at their values there.
    wrench: (fx, fy, fz, mx, my, mz) [N, N·m] at the platform frame's origin (the tool point's
        with ``tcp``), world-aligned axes, a dead load.
    gravity: False, True, or a factor on the model's gravity.
    reference: a pose's reference configuration (a mapping or a q; default the robot's), or the
        direct kinematics' start.
    tcp: a tool point fixed in the platform frame (as for ``Robot.stiffness``): the wrench acts
        there and the placement, deflection, tangent stiffness and compliance are the tool point's.

    Returns
    -------
    :class:`~stiffpin.loaded.result.LoadedResult`; ``extra["leg_wrenches"]`` holds each leg's
    share of the load (the wrench its tip receives) [N, N·m].
    """
    if frame is not None and frame != robot.reference_frame:
        raise ConfigurationError(f"a parallel robot's load is at its platform frame {robot.reference_frame!r}")
    w, g = checked_load(wrench, gravity)
    qv = closed_configuration(robot, q, pose, actuators, reference)
    tool = None if tcp is None else tool_offset(tcp)
    solved = _solve(robot, qv, w, g, tool)
    crit = critical_load(solved.path, solved.end) if critical else None
    return _result(robot, solved, w, g, crit, tcp)


@dataclass(frozen=True)
class _Solved:
    """One command's equilibrium: the legs' potentials and rests, the unloaded start, the state
    on the loading path at the load, the path's end and the problem (for the critical load).
    """

    qv: np.ndarray
    pots: list
    rests: list
    start: PlatformState
    state: PlatformState
    end: stability.PathEnd
    path: PlatformPath


def _solve(robot, qv, w, g, tool) -> _Solved:
    """The platform's equilibrium at the closed configuration ``qv`` under (w, g), the wrench at ``tool``."""
    pots = [potential(leg.chain) for leg in robot.legs]
    rests = [leg.chain.space.from_user(qv[None])[0] for leg in robot.legs]
    start = start_state(pots, rests)
    length = robot.characteristic_length
    state, _, end = platform_equilibrium(pots, rests, w, g, length, start, tool=tool)
    return _Solved(qv, pots, rests, start, state, end, PlatformPath(pots, rests, w, g, length, tool))


def equilibrium_batch(robot, items, wrenches, gravity=False, frame=None, reference=None, tcp=None, on_failure: str = "raise") -> EquilibriumBatch:
    """Equilibria of a parallel robot at a batch of commands: what :func:`equilibrium` finds at
    each, without its views (the unloaded analysis, the result objects).

    Parameters
    ----------
    items: list of dicts, ``{"q": q}`` (a closed configuration) or ``{"pose": T}`` (the
        platform's pose, shape (4, 4); solved by the batched inverse kinematics from ``reference``).
    wrenches: array, shape (N, 6) [N, N·m], one wrench per item (as :func:`equilibrium`'s).
    gravity, reference: as for :func:`equilibrium`; frame, tcp: a frame fixed to the platform and a
        tool point in it (as ``ParallelRobot.equilibrium``).
    on_failure: ``"raise"``, or ``"nan"``: an item whose pose is not reached or whose equilibrium
        is not found is NaN, not stable and not within limits.

    Returns
    -------
    :class:`~stiffpin.loaded.serial.EquilibriumBatch`.
    """
    on_failure = checked_on_failure(on_failure)
    point = robot.tool_point(frame, tcp)
    tool = None if point is None else point.offset
    g = solve.checked_gravity(gravity)
    wrenches = np.asarray(wrenches, float)
    n = len(items)
    commands = _batch_commands(robot, items, reference, on_failure)
    placements, deflections = np.full((n, 4, 4), np.nan), np.full((n, 6), np.nan)
    K, C = np.full((n, 6, 6), np.nan), np.full((n, 6, 6), np.nan)
    stable, configurations = np.zeros(n, bool), np.full((n, robot.nq), np.nan)
    todo = [i for i, qv in enumerate(commands) if qv is not None]
    for i in todo:
        checked_wrench(wrenches[i])
    trials = first_trials(robot, [commands[i] for i in todo], wrenches[todo], g, tool)
    found = {}
    for i, trial in zip(todo, trials):
        try:
            found[i] = _solve(robot, commands[i], wrenches[i], g, tool) if trial is None else trial
        except StiffpinError:
            if on_failure == "raise":
                raise
    views = _at_tools(list(found.values()), [wrenches[i] for i in found], tool, robot.characteristic_length)
    for (i, solved), view in zip(found.items(), views):
        placements[i], deflections[i], K[i] = view.T, view.deflection, view.K_t
        if view.compliance is not None:
            C[i] = view.compliance
        stable[i] = view.status != "unstable"
        configurations[i] = _loaded_configuration(robot, commands[i], solved.state.legs)
    found = ~np.isnan(configurations[:, 0]) if robot.nq else np.zeros(n, bool)
    within = np.zeros(n, bool)
    within[found] = _within_limits(robot, configurations[found])
    return EquilibriumBatch(readonly(placements), readonly(deflections), readonly(K), readonly(stable), readonly(configurations),
                            readonly(C), readonly(within))


def trial_deflections(robot, Q: np.ndarray, wrench: np.ndarray, gravity: float, tcp=None) -> tuple[np.ndarray, np.ndarray]:
    """Where the batch's first trial (:func:`first_trials`) finds a parallel robot's loaded
    equilibrium at closed configurations Q (N, nq) (user q) under one wrench: done (N,) bool and
    the platform's (the tool point's) deflection twists (N, 6) [m, rad], NaN where not done (the
    loading path's to decide: :func:`equilibrium`), each as :func:`equilibrium_batch` finds it.
    The maps' loaded metrics of a parallel robot start here, as a serial robot's start in
    :func:`stiffpin.loaded.serial.lane_deflections`.
    """
    n = len(Q)
    done, twists = np.zeros(n, bool), np.full((n, 6), np.nan)
    if not n:
        return done, twists
    point = robot.tool_point(None, tcp)
    tool = None if point is None else point.offset
    W = np.broadcast_to(np.asarray(wrench, float), (n, 6))
    trials = first_trials(robot, list(np.asarray(Q, float)), W, solve.checked_gravity(gravity), tool)
    found = [i for i, trial in enumerate(trials) if trial is not None]
    for i, view in zip(found, _at_tools([trials[i] for i in found], [W[i] for i in found], tool, robot.characteristic_length)):
        done[i], twists[i] = True, view.deflection
    return done, twists


def first_trials(robot, commands: list, wrenches: np.ndarray, gravity: float, tool) -> list:
    """The loading path's first trial at many closed configurations (user q) under their wrenches,
    in lock-step: what :func:`stiffpin.loaded.stability.follow` does first from each unloaded state
    (a stable start: the whole load in one step, the corrector following the path, the stability
    at its root) with the same functions, each over the poses batched (:func:`platform_newtons`,
    :func:`platform_analyses`). Per item its :class:`_Solved` where the trial is accepted, None
    where the path must decide (a start that is not stable, a corrector refused, an unstable
    landing): :func:`_solve` then follows it, as for a single equilibrium.
    """
    k = len(commands)
    if k == 0:
        return []
    pots = [potential(leg.chain) for leg in robot.legs]
    length = robot.characteristic_length
    Q = np.array(commands, float)
    leg_rests = [leg.chain.space.from_user(Q) for leg in robot.legs]
    rests = [[r[p] for r in leg_rests] for p in range(k)]
    T0 = solve.evaluation_stack(pots[0], leg_rests[0], leg_rests[0], np.zeros((k, 6)), 0.0, hessian=False)[3]
    starts = [PlatformState(T0[p], [solve.State(r.copy(), np.zeros(6)) for r in rests[p]], 0.0) for p in range(k)]
    out: list = [None] * k
    # the start, classified at factor 0 (PlatformPath.classify)
    legs = _legs_at_many(pots, rests, T0, 0.0, [s.legs for s in starts], [None] * k)
    ok = [p for p in range(k) if legs[p] is not None]
    for p in ok:
        starts[p].legs, starts[p].loaded = legs[p]
    zero = np.zeros(6)
    for p, tangent in zip(ok, platform_analyses(pots, [starts[p].legs for p in ok], [starts[p].loaded for p in ok], length,
                                                 [tool_load(starts[p].T, tool, zero)[1] for p in ok])):
        starts[p].tangent = tangent
    ok = [p for p in ok if starts[p].tangent.status == "stable"]  # a neutral start settles (the path's SETTLE mode)
    # the whole load in one step, the predictor the start itself (PlatformPath.correct at factor 1)
    trial = [PlatformState(starts[p].T, starts[p].legs, 1.0, 0, loaded=starts[p].loaded) for p in ok]
    solved = platform_newtons(pots, [rests[p] for p in ok], [wrenches[p] for p in ok], gravity, trial, length, stability.FOLLOW, tool)
    ok, states = [p for p, st in zip(ok, solved) if st is not None], [st for st in solved if st is not None]
    tangents = platform_analyses(pots, [st.legs for st in states], [st.loaded for st in states], length,
                                 [tool_load(st.T, tool, wrenches[p])[1] for p, st in zip(ok, states)])
    for p, state, tangent in zip(ok, states, tangents):
        if tangent.status == "unstable":
            continue
        state.tangent = tangent
        start = stability.PathPoint(0.0, starts[p], starts[p].tangent.status, starts[p].tangent.smallest)
        end = stability.PathEnd(stability.PathPoint(1.0, state, tangent.status, tangent.smallest), start, None, 1, state.iterations)
        state.load_steps = 1
        out[p] = _Solved(commands[p], pots, rests[p], starts[p], state, end, PlatformPath(pots, rests[p], wrenches[p], gravity, length, tool))
    return out


def _batch_commands(robot, items, reference, on_failure) -> list:
    """Each item's closed configuration (user q), None where a pose is not reached (``"nan"``);
    the poses solved in one batch of the inverse kinematics.
    """
    commands: list = [None] * len(items)
    poses = [i for i, item in enumerate(items) if "pose" in item]
    if poses:
        Q, ok, _ = robot.inverse_kinematics_many(np.array([items[i]["pose"] for i in poses], float), reference=reference, on_failure=on_failure)
        for i, q, good in zip(poses, Q, ok):
            commands[i] = q if good else None
    for i, item in enumerate(items):
        if "q" in item:
            try:
                commands[i] = closed_configuration(robot, item["q"])
            except StiffpinError:
                if on_failure == "raise":
                    raise
    return commands


@dataclass(frozen=True)
class _ToolView:
    """An equilibrium's placement, deflection and tangent at the tool point (world-aligned axes)."""

    T: np.ndarray
    T0: np.ndarray
    deflection: np.ndarray
    K_t: np.ndarray
    compliance: np.ndarray | None
    rigid: np.ndarray
    W: np.ndarray
    status: str
    smallest: float


def _at_tool(solved: _Solved, w, tool, length) -> _ToolView:
    """The platform's tangent (classified on the path) moved to the tool point: twists
    t_tool = X t, wrenches F = X^T F_tool (eq. (6), X from the platform origin to the tool). One
    item of :func:`_at_tools`.
    """
    return _at_tools([solved], [w], tool, length)[0]


def _at_tools(solveds: list, wrenches: list, tool, length) -> list:
    """:func:`_at_tool` of many equilibria (each with its wrench), the transfers in batched calls."""
    if not solveds:
        return []
    tangents = []
    for solved, w in zip(solveds, wrenches):
        state = solved.state
        tangent = state.tangent
        if tangent is None:
            tangent = platform_analysis(solved.pots, state.legs, state.loaded, length, tool_load(state.T, tool, w)[1])
        tangents.append(tangent)
    T_platform, T0 = np.array([s.state.T for s in solveds]), np.array([s.start.T for s in solveds])
    T, T0 = (T_platform, T0) if tool is None else (T_platform @ tool, T0 @ tool)
    X = point_transfer(T_platform[:, :3, 3] - T[:, :3, 3])
    Xinv = np.linalg.inv(X)
    XinvT = np.swapaxes(Xinv, 1, 2)
    K = XinvT @ np.array([t.K_t for t in tangents]) @ Xinv
    deflections = solve.endpoint_error(T, T0)
    out = []
    for p, tangent in enumerate(tangents):
        rigid = X[p] @ tangent.rigid
        rigid = rigid / np.linalg.norm(rigid, axis=0) if rigid.size else rigid
        compliance = None if tangent.compliance is None else X[p] @ tangent.compliance @ X[p].T
        out.append(_ToolView(T[p], T0[p], deflections[p], K[p], compliance, rigid, XinvT[p] @ tangent.W, tangent.status, tangent.smallest))
    return out


def _within_limits(robot, Q: np.ndarray) -> np.ndarray:
    """Which loaded configurations (user q, shape (N, nq)) keep every 1-coordinate joint within
    its limits: the rule of :func:`~stiffpin.loaded.serial.robot_limit_violations`, batched.
    """
    model = robot.model
    cols = np.array([j.idx_q for j in model.joints[1:] if j.nq == 1], dtype=int)
    lower, upper = np.asarray(model.lowerPositionLimit)[cols], np.asarray(model.upperPositionLimit)[cols]
    return metrics.within_limits(Q[:, cols], lower, upper, np.asarray(robot.periodic_coordinates)[cols])


def _loaded_configuration(robot, qv, leg_states) -> np.ndarray:
    """The user q with every leg's joints at their loaded values."""
    qc = robot.spaces.compliant_from_user(qv[None])
    for leg, leg_state in zip(robot.legs, leg_states):
        leg.chain.space.into_compliant(qc, leg_state.qm[None])
    return robot.spaces.user_from_compliant(qc)[0]


def critical(robot, q=None, *, pose=None, actuators=None, reference=None, wrench=None, gravity=False, tcp=None):
    """The critical load of the platform's loading path (arguments as for :func:`equilibrium`),
    below the load as well as above it: a :class:`~stiffpin.loaded.stability.CriticalLoad`.
    """
    w, g = checked_load(wrench, gravity)
    qv = closed_configuration(robot, q, pose, actuators, reference)
    chains = [leg.chain for leg in robot.legs]
    pots = [potential(c) for c in chains]
    rests = [c.space.from_user(qv[None])[0] for c in chains]
    problem = PlatformPath(pots, rests, w, g, robot.characteristic_length, None if tcp is None else tool_offset(tcp))
    return critical_load(problem, problem.point(start_state(pots, rests)))


def start_state(pots, rests) -> PlatformState:
    """The unloaded platform: every leg at its commands (a closed configuration), factor 0."""
    legs = [solve.State(r.copy(), np.zeros(6)) for r in rests]
    T0 = pots[0].evaluate(rests[0], rests[0], np.zeros(6), 0.0, hessian=False).placement
    return PlatformState(T0, legs, 0.0)


@functools.lru_cache(maxsize=64)
def _zero_columns_basis(length: float, p: int) -> np.ndarray:
    """:func:`stiffpin.stiffness.wrench_basis` of p zero columns (a leg without free motions), at
    the scaling of ``length``: the same for every such leg, computed once (read-only).
    """
    return readonly(sm.wrench_basis(np.zeros((1, 6, p)), sm.scaling(length))[0])


def _wrench_bases(chains, loaded) -> list:
    """The wrenches the legs resist (each leg's :func:`stiffpin.stiffness.wrench_basis` of its free
    motions), side by side, shape (6, r), at many poses (each its legs' loaded states): the legs of
    one length and one number of passive joints, over every pose, in one batched call, their
    free-motion columns zero where not free (zero columns join no basis: the legs without a free
    motion share the basis of zero columns, computed once).
    """
    k = len(loaded)
    keys = [(c.characteristic_length, len(c.q_cols)) for c in chains]  # S is (p, p): p the leg's passive coordinates
    bases = [[None] * len(chains) for _ in loaded]
    for legs in _groups(keys) if k else []:
        lts = [loaded[p][i] for i in legs for p in range(k)]  # leg-major: leg legs[j] at rows j k ... (j + 1) k
        free, null = solve.free_motion_columns(_stacked(lts, "S"), _stacked(lts, "P"), [lt.load_terms for lt in lts])
        scale = sm.scaling(keys[legs[0]][0])
        some = null.any(axis=1)
        W = np.empty((len(lts), 6, 6))
        if not some.all():  # no free motion: every such leg's columns are zero, one basis for them all
            W[~some] = _zero_columns_basis(*keys[legs[0]])
        if some.any():
            W[some] = sm.wrench_basis(free[some], scale)
        keep = np.linalg.norm(W, axis=1) > 0
        if len(legs) == len(chains):  # every leg of one kind: each pose's legs side by side, one selection a pose
            L = len(legs)
            columns = W.reshape(L, k, 6, 6).transpose(1, 2, 0, 3).reshape(k, 6, 6 * L)
            kept = keep.reshape(L, k, 6).transpose(1, 0, 2).reshape(k, 6 * L)
            return [Wp[:, mask] for Wp, mask in zip(columns, kept)]
        whole = keep.all(axis=1).tolist()
        for m, (Wl, mask, every) in enumerate(zip(W, keep, whole)):
            bases[m % k][legs[m // k]] = Wl if every else Wl[:, mask]
    return [np.hstack(b) if b else np.zeros((6, 0)) for b in bases]


def _result(robot, solved: _Solved, w, g, crit, tcp=None) -> LoadedResult:
    length = robot.characteristic_length
    state, qv = solved.state, solved.qv
    tool = None if tcp is None else tool_offset(tcp)
    view = _at_tool(solved, w, tool, length)
    tangent = tangent_view(view.K_t, view.compliance, view.W, view.rigid, robot.reference_frame, length, view.T)
    springs, passive = {}, {}
    for leg, leg_state, rest in zip(robot.legs, state.legs, solved.rests):
        chain = leg.chain
        theta = pin.difference(chain.model, rest, leg_state.qm)
        springs.update({c.label: float(t) for c, t in zip(chain.coordinates, theta[chain.theta_cols])})
        passive.update({n: float(theta[col]) for n, col in zip(chain.passive, chain.q_cols)})
    unloaded = unloaded_view(lambda: robot.analyze(qv, tcp=tcp), lambda: robot.analyze_compliance(qv, tcp=tcp))
    configuration = _loaded_configuration(robot, qv, state.legs)
    return LoadedResult(
        frame=robot.reference_frame, wrench=readonly(w), gravity=float(g), commands=readonly(qv),
        configuration=readonly(configuration), placement=readonly(view.T),
        unloaded_placement=readonly(view.T0), deflection=readonly(view.deflection),
        spring_deflections=springs, passive_motions=passive, tangent_stiffness=readonly(view.K_t), tangent=tangent,
        unloaded=unloaded, stability=view.status, smallest_eigenvalue=view.smallest,
        tangent_compliance=None if view.compliance is None else readonly(view.compliance), rigid_motions=readonly(view.rigid),
        critical_load_factor=None if crit is None else crit.factor, critical=crit,
        iterations=state.iterations, load_steps=state.load_steps,
        extra={"leg_wrenches": {leg.chain.frame: s.wrench.tolist() for leg, s in zip(robot.legs, state.legs)},
               **({} if tcp is None else {"tcp": pose_to_coordinates(tool).tolist()})},
        limit_violations=robot_limit_violations(robot, configuration),
    )
