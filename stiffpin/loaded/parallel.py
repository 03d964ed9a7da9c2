"""A parallel robot under load: the platform's equilibrium with the legs' closure.

Each leg is a serial chain whose tip is held at the platform pose T (the pinned equilibrium of
:func:`stiffpin.loaded.solve.pinned_equilibrium`): it then receives a reaction w_i(T), the
wrench the platform applies on it. The platform, loaded by the dead wrench F, is in equilibrium
when ``sum_i w_i(T) = F``; Newton on T uses ``dw_i/dT``, the leg's tangent stiffness at its own
loaded state, so the platform's tangent stiffness is their sum (eq. (5) of the paper, each leg
loaded by its share). Only the ParallelRobot's public API is used (legs, spaces, kinematics).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stiffpin import stiffness as sm
from stiffpin.exceptions import ConfigurationError
from stiffpin.loaded import solve, stability
from stiffpin.loaded.result import LoadedResult
from stiffpin.loaded.serial import (
    analyze_state,
    checked_load,
    potential,
    robot_limit_violations,
    tangent_view,
    unloaded_view,
)
from stiffpin.loaded.stability import critical_load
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
    legs' :class:`~stiffpin.loaded.serial.ChainLoadedState` there, once solved.
    """

    T: np.ndarray
    legs: list
    factor: float = 0.0
    iterations: int = 0
    load_steps: int = 0
    loaded: list | None = None


def _legs_at(pots, rests, T, gravity, leg_states):
    states, loaded = [], []
    for pot, rest, st in zip(pots, rests, leg_states):
        s = solve.pinned_equilibrium(pot, rest, T, gravity, st)
        states.append(s)
        loaded.append(analyze_state(pot, rest, s, s.wrench, gravity))
    return states, loaded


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
    the wrench acts at that tool point (:func:`tool_load`).
    """
    T = state.T.copy()
    leg_states = state.legs
    previous = np.inf
    D = sm.scaling(length)
    for it in range(1, (solve.SETTLE_ITERATIONS if mode == stability.SETTLE else solve.MAX_ITERATIONS) + 1):
        try:
            leg_states, loaded = _legs_at(pots, rests, T, gravity, leg_states)
        except solve.EquilibriumError:
            return None
        load, G = tool_load(T, tool, wrench)
        residual = load - sum(s.wrench for s in leg_states)
        K = sum(ls.K_t for ls in loaded) - G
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
                at += b.shape[1]
            step = D * sol[:6]
            gap = max(np.abs(s.rigid_error).max() for s, _ in rigid)
        else:
            step = D * np.linalg.lstsq(Ks, D * residual, rcond=1e-13)[0]
            gap = 0.0
        size = max(np.abs(step[:3]).max() / length, np.abs(step[3:]).max(), gap)
        if size < solve.STEP_TOLERANCE or solve.converged(size, previous):
            return PlatformState(T, leg_states, state.factor, state.iterations + it, loaded=loaded)
        limit = solve.MAX_CORRECTION if it == 1 else solve.CONTRACTION * previous
        if not np.isfinite(size) or (mode == stability.FOLLOW and (size > 0.5 or (size > limit and size > solve.STAGNATION_TOLERANCE))):
            return None
        if size > MAX_SETTLE_STEP:  # settling: free motions move by steps the legs' pinned solves can follow
            step, size = step * (MAX_SETTLE_STEP / size), MAX_SETTLE_STEP
        previous = size
        T = T.copy()
        T[:3, 3] += step[:3]
        T[:3, :3] = pin.exp3(step[3:]) @ T[:3, :3]
    return None


class PlatformPath:
    """A parallel robot's platform under ``factor`` times (wrench, gravity), each leg pinned at its
    tip: the :class:`~stiffpin.loaded.stability.PathProblem` of a parallel robot.
    """

    def __init__(self, pots, rests, wrench, gravity, length, tool=None):
        self.pots, self.rests, self.wrench, self.gravity, self.length = pots, rests, np.asarray(wrench, float), float(gravity), length
        self.tool = tool

    def correct(self, factor, predicted, mode):
        start = PlatformState(predicted.T, predicted.legs, factor, 0)
        state = platform_newton(self.pots, self.rests, factor * self.wrench, factor * self.gravity, start, self.length, mode, self.tool)
        return state, (0 if state is None else state.iterations)

    def classify(self, factor, state):
        if state.loaded is None:
            state.legs, state.loaded = _legs_at(self.pots, self.rests, state.T, factor * self.gravity, state.legs)
        G = tool_load(state.T, self.tool, factor * self.wrench)[1]
        K, _, _, Z = platform_tangent(state.legs, state.loaded, self.length, G)
        return platform_stability(self.pots, state.loaded, K, _wrench_basis([p.chain for p in self.pots], state.loaded), self.length, Z)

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


def platform_stability(pots, loaded, K_t, W, length, motions=None) -> tuple[str, float]:
    """Stable when every pinned leg is at a minimum (its loaded Hessian positive definite on the
    motions that keep the tip still) and the platform's symmetric tangent stiffness is positive
    definite on the wrenches the robot resists, among the motions the legs allow (``motions``, scaled
    units, shape (6, z), see :func:`platform_tangent`; None: every twist); ``"neutral"`` when it
    has free motions.
    """
    legs_smallest = np.inf
    leg_buckled = False
    for pot, ls in zip(pots, loaded):
        x = pot.x_cols
        A = ls.evaluation.A[np.ix_(x, x)]
        _, s, Vt = np.linalg.svd(ls.evaluation.J[:, x])
        Z = Vt[np.sum(s > 1e-12 * s.max()):].T
        scale = pot.free_scale
        Zs = Z / scale[:, None]  # the same motions in scaled coordinates
        Zs = np.linalg.qr(Zs)[0] if Zs.size else Zs
        reduced = 0.5 * (Zs.T @ (scale[:, None] * (A + A.T) * scale[None, :]) @ Zs)
        if reduced.size:
            values = np.linalg.eigvalsh(reduced)
            legs_smallest = min(legs_smallest, float(values[0]))
            # a self-motion of the leg (a spin about its own line) is neutral: its eigenvalue is
            # zero to round-off of the springs' terms, or of the load's
            tol = max(solve.NEUTRAL_RTOL * ls.load_terms, 1e-12 * np.abs(values).max())
            leg_buckled = leg_buckled or bool(values[0] < -tol)
    D = sm.scaling(length)
    Ks = D[:, None] * (0.5 * (K_t + K_t.T)) * D[None, :]
    U, sv, _ = np.linalg.svd(W * (1.0 / D)[:, None]) if W.size else (np.eye(6), np.zeros(0), None)
    r = int(np.sum(sv > 1e-8 * sv.max())) if sv.size else 0
    B, full = U[:, :r], 6
    if motions is not None and motions.shape[1] < 6:  # rigid twists: the resisted wrenches among the motions the legs allow
        Uz, sz, _ = np.linalg.svd(motions.T @ B) if r else (np.eye(motions.shape[1]), np.zeros(0), None)
        r = int(np.sum(sz > 1e-8 * sz.max())) if sz.size else 0
        B, full = motions @ Uz[:, :r], motions.shape[1]
    values = np.linalg.eigvalsh(B.T @ Ks @ B) if r else np.zeros(1)
    smallest = min(float(values[0]), legs_smallest)
    if leg_buckled or values[0] < -solve.NEUTRAL_RTOL * max(np.abs(values).max(), 1e-300):
        return "unstable", min(smallest, -0.0)
    return ("neutral" if r < full else "stable"), smallest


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
    K = sum(ls.K_t for ls in loaded) - (0.0 if G is None else G)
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
    chains = [leg.chain for leg in robot.legs]
    pots = [potential(c) for c in chains]
    rests = [c.space.from_user(qv[None])[0] for c in chains]
    length = robot.characteristic_length
    tool = None if tcp is None else tool_offset(tcp)
    start = start_state(pots, rests)
    state, loaded, end = platform_equilibrium(pots, rests, w, g, length, start, tool=tool)
    crit = critical_load(PlatformPath(pots, rests, w, g, length, tool), end) if critical else None
    return _result(robot, chains, qv, state, loaded, start, w, g, crit, tcp)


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


def _wrench_basis(chains, loaded) -> np.ndarray:
    W = []
    for chain, ls in zip(chains, loaded):
        Wl = sm.wrench_basis(solve.free_motion_jacobian(ls.parts, ls.load_terms), sm.scaling(chain.characteristic_length))
        W.append(Wl[:, np.linalg.norm(Wl, axis=0) > 0])
    return np.hstack(W)


def _result(robot, chains, qv, state, loaded, start, w, g, crit, tcp=None) -> LoadedResult:
    length = robot.characteristic_length
    tool = np.eye(4) if tcp is None else tool_offset(tcp)
    K_t, compliance, rigid, Z = platform_tangent(state.legs, loaded, length, tool_load(state.T, None if tcp is None else tool, w)[1])
    W = _wrench_basis(chains, loaded)
    status, smallest = platform_stability([potential(c) for c in chains], loaded, K_t, W, length, Z)
    if compliance is None and Z is None and status == "stable":
        compliance = np.linalg.inv(K_t)
    # at the tool point: twists t_tool = X t, wrenches F = X^T F_tool (eq. (6), X from the platform origin to the tool)
    T, T0 = state.T @ tool, start.T @ tool
    X = point_transfer(state.T[:3, 3] - T[:3, 3])
    Xinv = np.linalg.inv(X)
    K_t = Xinv.T @ K_t @ Xinv
    compliance = None if compliance is None else X @ compliance @ X.T
    rigid = X @ rigid
    rigid = rigid / np.linalg.norm(rigid, axis=0) if rigid.size else rigid
    W = Xinv.T @ W
    tangent = tangent_view(K_t, compliance, W, rigid, robot.reference_frame, length, T)
    unloaded = unloaded_view(lambda: robot.analyze(qv, tcp=tcp), lambda: robot.analyze_compliance(qv, tcp=tcp))
    qc = robot.spaces.compliant_from_user(qv[None])
    springs, passive = {}, {}
    for chain, leg_state, rest in zip(chains, state.legs, [c.space.from_user(qv[None])[0] for c in chains]):
        chain.space.into_compliant(qc, leg_state.qm[None])
        theta = pin.difference(chain.model, rest, leg_state.qm)
        springs.update({c.label: float(t) for c, t in zip(chain.coordinates, theta[chain.theta_cols])})
        passive.update({n: float(theta[col]) for n, col in zip(chain.passive, chain.q_cols)})
    configuration = robot.spaces.user_from_compliant(qc)[0]
    return LoadedResult(
        frame=robot.reference_frame, wrench=readonly(w), gravity=float(g), commands=readonly(qv),
        configuration=readonly(configuration), placement=readonly(T),
        unloaded_placement=readonly(T0), deflection=readonly(solve.endpoint_error(T, T0)),
        spring_deflections=springs, passive_motions=passive, tangent_stiffness=readonly(K_t), tangent=tangent,
        unloaded=unloaded, stability=status, smallest_eigenvalue=smallest,
        tangent_compliance=None if compliance is None else readonly(compliance), rigid_motions=readonly(rigid),
        critical_load_factor=None if crit is None else crit.factor, critical=crit,
        iterations=state.iterations, load_steps=state.load_steps,
        extra={"leg_wrenches": {c.frame: s.wrench.tolist() for c, s in zip(chains, state.legs)},
               **({} if tcp is None else {"tcp": pose_to_coordinates(tool).tolist()})},
        limit_violations=robot_limit_violations(robot, configuration),
    )


def equilibrium_many(robot, Q=None, *, poses=None, wrench=None, gravity=False, reference=None, tcp=None):
    """:func:`equilibrium` at a batch of closed configurations Q (N, nq) or platform poses (N, 6)/(N, 4, 4)
    (``reference``: their reference configuration, as for :func:`equilibrium`).
    """
    from stiffpin.loaded.serial import EquilibriumBatch, checked_wrenches

    if (Q is None) == (poses is None):
        raise ConfigurationError("give Q (closed configurations) or poses=, not both")
    items = list(np.asarray(Q, float)) if Q is not None else list(np.asarray(poses, float))
    W = checked_wrenches(wrench, len(items))
    return EquilibriumBatch.of([equilibrium(robot, **({"q": x} if Q is not None else {"pose": x}), wrench=w, gravity=gravity, reference=reference,
                                            tcp=tcp) for x, w in zip(items, W)])
