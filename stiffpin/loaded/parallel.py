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
from stiffpin.analysis import StiffnessResult
from stiffpin.exceptions import ConfigurationError
from stiffpin.loaded import solve
from stiffpin.loaded.result import LoadedResult
from stiffpin.loaded.serial import analyze_state, checked_load, potential
from stiffpin.loaded.stability import critical_load_factor
from stiffpin.spatial import readonly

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
    """The platform pose and every leg's pinned state, at load factor ``factor``."""

    T: np.ndarray
    legs: list
    factor: float = 0.0
    iterations: int = 0
    load_steps: int = 0


def _legs_at(pots, rests, T, gravity, leg_states):
    states, loaded = [], []
    for pot, rest, st in zip(pots, rests, leg_states):
        s = solve.pinned_equilibrium(pot, rest, T, gravity, st)
        states.append(s)
        loaded.append(analyze_state(pot, rest, s, s.wrench, gravity))
    return states, loaded


def platform_newton(pots, rests, wrench, gravity, state: PlatformState, length: float):
    """Newton on the platform pose at a fixed load; returns (PlatformState, legs' loaded states) or None."""
    T = state.T.copy()
    leg_states = state.legs
    previous = np.inf
    for it in range(1, solve.MAX_ITERATIONS + 1):
        try:
            leg_states, loaded = _legs_at(pots, rests, T, gravity, leg_states)
        except solve.EquilibriumError:
            return None
        residual = wrench - sum(s.wrench for s in leg_states)
        K = sum(ls.K_t for ls in loaded)
        D = sm.scaling(length)
        step = D * np.linalg.lstsq(D[:, None] * K * D[None, :], D * residual, rcond=1e-13)[0]
        size = max(np.abs(step[:3]).max() / length, np.abs(step[3:]).max())
        if size < solve.STEP_TOLERANCE or solve.converged(size, previous):
            return PlatformState(T, leg_states, state.factor, state.iterations + it), loaded
        if not np.isfinite(size) or size > 0.5:
            return None
        previous = size
        T = T.copy()
        T[:3, 3] += step[:3]
        T[:3, :3] = pin.exp3(step[3:]) @ T[:3, :3]
    return None


def platform_equilibrium(pots, rests, wrench, gravity, length, start: PlatformState, to_factor: float = 1.0):
    """Load stepping from ``start`` to ``to_factor`` times the load (see :func:`solve.free_equilibrium`)."""
    state, lam = start, start.factor
    step = to_factor - lam
    span = abs(step)
    loaded = None
    steps = 0
    while loaded is None or lam != to_factor:
        target = to_factor if abs(to_factor - lam) <= abs(step) else lam + step
        out = platform_newton(pots, rests, target * wrench, target * gravity, PlatformState(state.T, state.legs, target, state.iterations), length)
        if out is None:
            step *= 0.5
            if abs(step) < solve.MIN_LOAD_STEP * span:
                raise solve.EquilibriumError(f"no platform equilibrium found beyond {lam:.6g} times the load; reduce the load or check the stability")
            continue
        state, loaded = out
        lam = target
        steps += 1
    state.load_steps = steps
    return state, loaded


def platform_stability(pots, loaded, K_t, W, length) -> tuple[str, float]:
    """Stable when every pinned leg is at a minimum (its loaded Hessian positive definite on the
    motions that keep the tip still) and the platform's symmetric tangent stiffness is positive
    definite on the wrenches the robot resists; ``"neutral"`` when it has free motions.
    """
    legs_smallest = np.inf
    leg_buckled = False
    for pot, ls in zip(pots, loaded):
        x = pot.x_cols
        A = ls.evaluation.A[np.ix_(x, x)]
        _, s, Vt = np.linalg.svd(ls.evaluation.J[:, x])
        Z = Vt[np.sum(s > 1e-12 * s.max()):].T
        scale = solve.coordinate_scale(pot, x)
        Zs = Z / scale[:, None]  # the same motions in scaled coordinates
        Zs = np.linalg.qr(Zs)[0] if Zs.size else Zs
        reduced = 0.5 * (Zs.T @ (scale[:, None] * (A + A.T) * scale[None, :]) @ Zs)
        if reduced.size:
            legs_smallest = min(legs_smallest, float(np.linalg.eigvalsh(reduced)[0]))
        try:
            np.linalg.cholesky(0.5 * (Z.T @ (A + A.T) @ Z))
        except np.linalg.LinAlgError:
            leg_buckled = True
    D = sm.scaling(length)
    Ks = D[:, None] * (0.5 * (K_t + K_t.T)) * D[None, :]
    U, sv, _ = np.linalg.svd(W * (1.0 / D)[:, None]) if W.size else (np.eye(6), np.zeros(0), None)
    r = int(np.sum(sv > 1e-8 * sv.max())) if sv.size else 0
    B = U[:, :r]
    values = np.linalg.eigvalsh(B.T @ Ks @ B) if r else np.zeros(1)
    smallest = min(float(values[0]), legs_smallest)
    if leg_buckled or values[0] < -solve.NEUTRAL_RTOL * max(np.abs(values).max(), 1e-300):
        return "unstable", min(smallest, -0.0)
    return ("neutral" if r < 6 else "stable"), smallest


def equilibrium(robot, q=None, *, pose=None, actuators=None, reference=None, wrench=None, gravity=False, critical: bool = False, frame=None) -> LoadedResult:
    """A parallel robot's static equilibrium under a platform wrench and gravity.

    Parameters
    ----------
    q, pose, actuators: the commands, one of them (see ``ParallelRobot.analyze``): the actuators'
        springs rest at their values there.
    wrench: (fx, fy, fz, mx, my, mz) [N, N·m] at the platform frame's origin, world-aligned axes,
        a dead load.
    gravity: False, True, or a factor on the model's gravity.
    reference: a pose's reference configuration (a mapping or a q; default the robot's), or the
        direct kinematics' start.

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
    start = start_state(pots, rests)
    state, loaded = platform_equilibrium(pots, rests, w, g, length, start)
    crit = None
    if critical:
        def stable_at(lam, st):
            try:
                s, ld = platform_equilibrium(pots, rests, w, g, length, st or start, to_factor=lam)
            except solve.EquilibriumError:
                return False, None, None
            K = sum(x.K_t for x in ld)
            status, smallest = platform_stability(pots, ld, K, _wrench_basis(chains, ld), length)
            return status != "unstable", s, smallest

        crit = critical_load_factor(stable_at, start)
    return _result(robot, chains, qv, state, loaded, start, w, g, crit)


def start_state(pots, rests) -> PlatformState:
    legs = [solve.State(r.copy(), np.zeros(6)) for r in rests]
    T0 = pots[0].evaluate(rests[0], rests[0], np.zeros(6), 0.0, hessian=False).placement
    return PlatformState(T0, legs, 0.0)


def _wrench_basis(chains, loaded) -> np.ndarray:
    W = []
    for chain, ls in zip(chains, loaded):
        Wl = sm.wrench_basis(solve.free_motion_jacobian(ls.parts, ls.load_terms), sm.scaling(chain.characteristic_length))
        W.append(Wl[:, np.linalg.norm(Wl, axis=0) > 0])
    return np.hstack(W)


def _result(robot, chains, qv, state, loaded, start, w, g, crit) -> LoadedResult:
    length = robot.characteristic_length
    K_t = sum(ls.K_t for ls in loaded)
    W = _wrench_basis(chains, loaded)
    status, smallest = platform_stability([potential(c) for c in chains], loaded, K_t, W, length)
    tangent = StiffnessResult.build(stiffness=0.5 * (K_t + K_t.T), wrench_basis=W, frame=robot.reference_frame, axes="world",
                                    method="loaded", characteristic_length=length, placement=state.T)
    qc = robot.spaces.compliant_from_user(qv[None])
    springs, passive = {}, {}
    for chain, leg_state, rest in zip(chains, state.legs, [c.space.from_user(qv[None])[0] for c in chains]):
        chain.space.into_compliant(qc, leg_state.qm[None])
        theta = pin.difference(chain.model, rest, leg_state.qm)
        springs.update({c.label: float(t) for c, t in zip(chain.coordinates, theta[chain.theta_cols])})
        passive.update({n: float(theta[col]) for n, col in zip(chain.passive, chain.q_cols)})
    return LoadedResult(
        frame=robot.reference_frame, wrench=readonly(w), gravity=float(g), commands=readonly(qv),
        configuration=readonly(robot.spaces.user_from_compliant(qc)[0]), placement=readonly(state.T),
        unloaded_placement=readonly(start.T), deflection=readonly(solve.endpoint_error(state.T, start.T)),
        spring_deflections=springs, passive_motions=passive, tangent_stiffness=readonly(K_t), tangent=tangent,
        unloaded=robot.analyze(qv), stability=status, smallest_eigenvalue=smallest, critical_load_factor=crit,
        iterations=state.iterations, load_steps=state.load_steps,
        extra={"leg_wrenches": {c.frame: s.wrench.tolist() for c, s in zip(chains, state.legs)}},
    )


def equilibrium_many(robot, Q=None, *, poses=None, wrench=None, gravity=False, reference=None):
    """:func:`equilibrium` at a batch of closed configurations Q (N, nq) or platform poses (N, 6)/(N, 4, 4)
    (``reference``: their reference configuration, as for :func:`equilibrium`).
    """
    from stiffpin.loaded.serial import EquilibriumBatch, checked_wrenches

    if (Q is None) == (poses is None):
        raise ConfigurationError("give Q (closed configurations) or poses=, not both")
    items = list(np.asarray(Q, float)) if Q is not None else list(np.asarray(poses, float))
    W = checked_wrenches(wrench, len(items))
    results = [equilibrium(robot, **({"q": x} if Q is not None else {"pose": x}), wrench=w, gravity=gravity, reference=reference) for x, w in zip(items, W)]
    return EquilibriumBatch(readonly(np.array([r.placement for r in results])), readonly(np.array([r.deflection for r in results])),
                            readonly(np.array([r.tangent_stiffness for r in results])), readonly(np.array([r.stable for r in results]), bool),
                            readonly(np.array([r.configuration for r in results])))
