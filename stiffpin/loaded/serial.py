"""A serial robot under load: equilibrium, tangent stiffness, stability, batched.

The thin ``Robot.equilibrium`` method calls :func:`equilibrium`, ``Robot.equilibrium_many``
:func:`equilibrium_batch` (the same path per configuration, and only what the batch holds); the
mechanics are in :mod:`stiffpin.loaded.potential` and :mod:`stiffpin.loaded.solve`.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stiffpin import limits
from stiffpin import stiffness as sm
from stiffpin.analysis import ComplianceResult, StiffnessResult
from stiffpin.exceptions import ConfigurationError, SingularityError
from stiffpin.loaded import solve
from stiffpin.loaded.potential import ChainPotential, Evaluation
from stiffpin.loaded.result import LoadedResult
from stiffpin.loaded.stability import CriticalLoad, critical_load
from stiffpin.metrics import checked_wrench
from stiffpin.spatial import pose_to_coordinates, readonly, tool_offset

_POTENTIALS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def potential(chain, tool: np.ndarray | None = None) -> ChainPotential:
    """The chain's :class:`ChainPotential` (at a tool frame ``tool``, shape (4, 4), fixed in the
    chain's frame, when given), built once per chain and tool.
    """
    pots = _POTENTIALS.setdefault(chain, {})
    key = None if tool is None else np.asarray(tool, float).tobytes()
    if key not in pots:
        pots[key] = ChainPotential(chain, tool)
    return pots[key]


@dataclass(frozen=True)
class ChainLoadedState:
    """A chain at its loaded equilibrium: the state, the final evaluation and the tangent stiffness."""

    state: solve.State
    evaluation: Evaluation
    K_t: np.ndarray
    parts: dict
    stability: str
    smallest_eigenvalue: float
    load_terms: float


def analyze_state(pot: ChainPotential, qm_rest: np.ndarray, state: solve.State, wrench: np.ndarray, gravity: float) -> ChainLoadedState:
    """The tangent stiffness and stability of a chain at an equilibrium ``state``.

    For a pinned state (``state.wrench`` set) the load on the endpoint is that reaction.
    """
    w = wrench if state.wrench is None else state.wrench
    ev = state.evaluation_under(w, gravity) or pot.evaluate(state.qm, qm_rest, w, gravity)
    x = pot.x_cols
    A = ev.A[np.ix_(x, x)]
    K_t, parts = solve.tangent_stiffness(A, ev.J[:, x], pot.n_springs, pot.chain.characteristic_length)
    terms = solve.load_terms(pot, w, gravity)
    status, smallest = solve.stability_of(A, pot.n_springs, terms, pot.free_scale)
    return ChainLoadedState(state, ev, K_t, parts, status, smallest, terms)


def chain_equilibrium(pot, qm_rest, wrench, gravity) -> tuple[ChainLoadedState, object]:
    """:func:`solve.free_equilibrium` then :func:`analyze_state` for one chain's potential; and the path's end."""
    state, end = solve.free_equilibrium(pot, qm_rest, wrench, gravity)
    return analyze_state(pot, qm_rest, state, wrench, gravity), end


def chain_critical_load(pot, qm_rest, wrench, gravity, end) -> CriticalLoad:
    """The critical load of a chain along (wrench, gravity): its loading path followed on from
    ``end`` (the path's end at the load, :mod:`stiffpin.loaded.stability`).
    """
    return critical_load(solve.ChainPath(pot, qm_rest, wrench, gravity), end)


def user_configurations(robot, Qv: np.ndarray, chain, QM: np.ndarray) -> np.ndarray:
    """The user q (N, nq) with the chain's joints at their values in chain configurations QM (N, chain nq)."""
    qc = robot.spaces.compliant_from_user(Qv)
    chain.space.into_compliant(qc, QM)
    return robot.spaces.user_from_compliant(qc)


@dataclass(frozen=True)
class LoadedArrays:
    """What a chain's loaded state gives as arrays: the endpoint's placement and unloaded placement
    (4, 4), its deflection (6,) [m, rad], the free motions' twists (6, k) and the tangent compliance
    (6, 6), None where motions are free.
    """

    placement: np.ndarray
    unloaded_placement: np.ndarray
    deflection: np.ndarray
    free_motions: np.ndarray
    compliance: np.ndarray | None

    @classmethod
    def of(cls, pot: ChainPotential, qm0: np.ndarray, loaded: ChainLoadedState) -> LoadedArrays:
        T, T0 = loaded.evaluation.placement, pot.placement(qm0)
        J_free = solve.free_motion_jacobian(loaded.parts, loaded.load_terms)
        compliance = solve.tangent_compliance(loaded.parts) if J_free.shape[1] == 0 else None
        return cls(T, T0, solve.endpoint_error(T, T0), J_free, compliance)


def tangent_view(K_t: np.ndarray, compliance, W: np.ndarray, rigid: np.ndarray, frame: str, length: float, T: np.ndarray):
    """What the tangent stiffness tells, as the unloaded results tell it: a
    :class:`StiffnessResult` of its symmetric part where no twist is rigid, a
    :class:`ComplianceResult` of the tangent compliance where some are (and no motion is free),
    None where twists are rigid and motions free at once (only ``tangent_stiffness`` exists there).
    """
    if rigid.shape[1] == 0:
        return StiffnessResult.build(stiffness=0.5 * (K_t + K_t.T), wrench_basis=W, frame=frame, axes="world", method="loaded",
                                     characteristic_length=length, placement=T)
    if compliance is None:
        return None
    return ComplianceResult(compliance=readonly(0.5 * (compliance + compliance.T)), rank=6 - rigid.shape[1], rigid_motions=readonly(rigid),
                            frame=frame, axes="world", characteristic_length=length, placement=readonly(T))


def unloaded_view(analyze, analyze_compliance):
    """The unloaded stiffness (``analyze()``), its compliance where twists are rigid
    (``analyze_compliance()``), or None where neither exists (rigid twists and free motions).
    """
    try:
        return analyze()
    except SingularityError:
        try:
            return analyze_compliance()
        except SingularityError:
            return None


def loaded_result(robot, pot, qv, loaded: ChainLoadedState, wrench, gravity, critical: CriticalLoad | None = None,
                  frame=None, tcp=None) -> LoadedResult:
    """A :class:`LoadedResult` from a chain's loaded state (serial robots; parallel ones pass their own parts)."""
    chain = pot.chain
    qm0 = chain.space.from_user(qv[None])[0]
    arrays = LoadedArrays.of(pot, qm0, loaded)
    T, T0, deflection, compliance = arrays.placement, arrays.unloaded_placement, arrays.deflection, arrays.compliance
    W = sm.wrench_basis(arrays.free_motions, sm.scaling(chain.characteristic_length))
    W = W[:, np.linalg.norm(W, axis=0) > 0]
    rigid = loaded.parts["rigid"]
    tangent = tangent_view(loaded.K_t, compliance, W, rigid, frame or chain.frame, chain.characteristic_length, T)
    unloaded = unloaded_view(lambda: robot.analyze(qv, frame=frame, tcp=tcp),
                             lambda: robot.analyze_compliance(qv, frame=frame, tcp=tcp))
    motion = pin.difference(pot.model, qm0, loaded.state.qm)
    configuration = user_configurations(robot, qv[None], chain, loaded.state.qm[None])[0]
    return LoadedResult(
        frame=frame or chain.frame, wrench=readonly(wrench), gravity=float(gravity), commands=readonly(qv),
        configuration=readonly(configuration), placement=readonly(T),
        unloaded_placement=readonly(T0), deflection=readonly(deflection),
        spring_deflections={c.label: float(t) for c, t in zip(chain.coordinates, motion[chain.theta_cols])},
        passive_motions={name: float(motion[col]) for name, col in zip(chain.passive, chain.q_cols)},
        tangent_stiffness=readonly(loaded.K_t), tangent=tangent, unloaded=unloaded, stability=loaded.stability,
        smallest_eigenvalue=loaded.smallest_eigenvalue, critical_load_factor=None if critical is None else critical.factor,
        iterations=loaded.state.iterations, load_steps=loaded.state.load_steps,
        extra={} if tcp is None else {"tcp": pose_to_coordinates(tool_offset(tcp)).tolist()},
        tangent_compliance=None if compliance is None else readonly(compliance), rigid_motions=readonly(rigid), critical=critical,
        limit_violations=robot_limit_violations(robot, configuration),
    )


def robot_limit_violations(robot, q: np.ndarray) -> dict:
    """The joints of the loaded configuration ``q`` (user q) outside their limits (:func:`stiffpin.limits.outside_limits`)."""
    return limits.outside_limits(robot.model, robot.periodic_coordinates, np.asarray(q, float))


def checked_load(wrench, gravity) -> tuple[np.ndarray, float]:
    """The wrench (zero when None) and the gravity factor, checked."""
    w = np.zeros(6) if wrench is None else checked_wrench(wrench)
    return w, solve.checked_gravity(gravity)


def equilibrium(robot, q=None, *, wrench=None, gravity=False, frame=None, critical: bool = False, tcp=None) -> LoadedResult:
    """A serial robot's static equilibrium under an endpoint wrench and gravity.

    Parameters
    ----------
    q: the commanded configuration (see ``Robot.configuration``): joint springs rest there,
        passive joints start there.
    wrench: (fx, fy, fz, mx, my, mz) [N, N·m] at the endpoint's origin (the tool point's with
        ``tcp``), world-aligned axes, a dead load; None for none.
    gravity: False, True, or a factor on the model's gravity (the URDF's inertials).
    frame: the loaded frame (default: the endpoint).
    tcp: a tool point fixed in ``frame`` (as for ``Robot.stiffness``): the wrench acts there and
        the placement, deflection, tangent stiffness and compliance are the tool point's.
    critical: also find the critical load factor: the loading path followed on beyond the load
        (:mod:`stiffpin.loaded.stability`).

    Returns
    -------
    :class:`~stiffpin.loaded.result.LoadedResult`: the equilibrium reached along the loading path
    from the unloaded state.

    Raises
    ------
    EquilibriumError: where the loading path stops below the load (a limit point or a
        bifurcation); ``error.critical`` is the :class:`~stiffpin.loaded.stability.CriticalLoad`.
    """
    w, g = checked_load(wrench, gravity)
    chain = robot.chain(frame)
    pot = potential(chain, None if tcp is None else tool_offset(tcp))
    qv = robot.configuration(q)
    qm0 = chain.space.from_user(qv[None])[0]
    loaded, end = chain_equilibrium(pot, qm0, w, g)
    crit = chain_critical_load(pot, qm0, w, g, end) if critical else None
    return loaded_result(robot, pot, qv, loaded, w, g, crit, frame=frame, tcp=tcp)


def critical(robot, q=None, *, wrench=None, gravity=False, frame=None, tcp=None) -> CriticalLoad:
    """The critical load of the loading path from the unloaded state (arguments as for
    :func:`equilibrium`), wherever it is: below the load as well as above it (up to
    :data:`~stiffpin.loaded.stability.MAX_LOAD_FACTOR` times), no equilibrium at the load needed.

    Returns
    -------
    :class:`~stiffpin.loaded.stability.CriticalLoad`.
    """
    w, g = checked_load(wrench, gravity)
    pot = potential(robot.chain(frame), None if tcp is None else tool_offset(tcp))
    qm0 = pot.chain.space.from_user(robot.configuration(q)[None])[0]
    problem = solve.ChainPath(pot, qm0, w, g)
    return critical_load(problem, problem.start())


def equilibrium_batch(robot, Q: np.ndarray, W: np.ndarray, *, gravity=False, frame=None, tcp=None, on_failure: str = "raise") -> EquilibriumBatch:
    """Equilibria of a serial robot at commanded configurations Q (N, nq) under wrenches W (N, 6):
    per configuration the loading path of :func:`equilibrium` (the same equilibrium), and only what
    an :class:`EquilibriumBatch` holds (no unloaded view, no wrench basis).

    A row of Q that is not finite (a pose not reached), or whose path stops below the load
    (``on_failure="nan"``; ``"raise"`` raises the :class:`~stiffpin.exceptions.EquilibriumError`),
    is NaN, not stable and not within limits.
    """
    from stiffpin.exceptions import StiffpinError

    g = solve.checked_gravity(gravity)
    chain = robot.chain(frame)
    pot = potential(chain, None if tcp is None else tool_offset(tcp))
    Q = np.asarray(Q, float)
    n = len(Q)
    placements, deflections = np.full((n, 4, 4), np.nan), np.full((n, 6), np.nan)
    K, compliance = np.full((n, 6, 6), np.nan), np.full((n, 6, 6), np.nan)
    stable = np.zeros(n, bool)
    QM = np.full((n, chain.model.nq), np.nan)
    QM0 = chain.space.from_user(np.where(np.isfinite(Q), Q, 0.0))
    todo = np.flatnonzero(np.all(np.isfinite(Q), axis=1))
    if chain.backend.lanes_equilibria and pot.lanes_chain is not None and len(todo):
        done, T, T0, K_done, C_done, QM_done = solve.lane_equilibria(pot, QM0[todo], W[todo], g)
        rows = todo[done]
        placements[rows], deflections[rows], K[rows], compliance[rows] = T, solve.endpoint_error(T, T0), K_done, C_done
        stable[rows], QM[rows] = True, QM_done
        todo = todo[~done]
    for i in todo:
        try:
            loaded, _ = chain_equilibrium(pot, QM0[i], W[i], g)
        except StiffpinError:
            if on_failure == "raise":
                raise
            continue
        arrays = LoadedArrays.of(pot, QM0[i], loaded)
        placements[i], deflections[i], K[i] = arrays.placement, arrays.deflection, loaded.K_t
        if arrays.compliance is not None:
            compliance[i] = arrays.compliance
        stable[i] = loaded.stability != "unstable"
        QM[i] = loaded.state.qm
    found = np.all(np.isfinite(QM), axis=1)
    configurations = np.full(Q.shape, np.nan)
    if found.any():
        configurations[found] = user_configurations(robot, Q[found], chain, QM[found])
    within = found & limits.rows_within_limits(robot.model, robot.periodic_coordinates, configurations)
    return EquilibriumBatch(*(readonly(a) for a in (placements, deflections, K, stable, configurations, compliance, within)))


def lane_deflections(robot, Q: np.ndarray, wrench: np.ndarray, gravity: float, tcp=None) -> tuple[np.ndarray, np.ndarray]:
    """Where the compiled lanes (:func:`stiffpin.loaded.solve.lane_equilibria`) find a serial
    robot's loaded equilibrium at user configurations Q (N, nq) under one wrench: done (N,) bool,
    and the endpoint's (the tool point's) deflection twists (N, 6) [m, rad], NaN where not done
    (the loading path's to decide: :func:`equilibrium`). Nothing is done on the NumPy backend or
    for a chain the lanes do not take. The maps' loaded metrics start here.
    """
    n = len(Q)
    done, twists = np.zeros(n, bool), np.full((n, 6), np.nan)
    chain = robot.chain()
    tool = robot.tool_point(None, tcp)
    pot = potential(chain, None if tool is None else tool_offset(tool.offset))
    if n and chain.backend.lanes_equilibria and pot.lanes_chain is not None:
        ok, T, T0 = solve.lane_equilibria(pot, chain.space.from_user(np.asarray(Q, float)), np.broadcast_to(np.asarray(wrench, float), (n, 6)), gravity)[:3]
        done[:] = ok
        twists[ok] = solve.endpoint_error(T, T0)
    return done, twists


@dataclass(frozen=True)
class EquilibriumBatch:
    """Equilibria at a batch of configurations (arrays over the batch, first axis N).

    placements: (N, 4, 4); deflections: (N, 6) [m, rad]; tangent_stiffness: (N, 6, 6);
    stable: (N,) bool; configurations: (N, nq), the loaded user q; tangent_compliance: (N, 6, 6),
    NaN where the loaded robot has free motions; within_limits: (N,) bool, whether the loaded
    configuration is within the joint limits.
    """

    placements: np.ndarray
    deflections: np.ndarray
    tangent_stiffness: np.ndarray
    stable: np.ndarray
    configurations: np.ndarray
    tangent_compliance: np.ndarray | None = None
    within_limits: np.ndarray | None = None

    @classmethod
    def of(cls, results, nq: int | None = None) -> EquilibriumBatch:
        """The batch of :class:`LoadedResult` s; an item None (no equilibrium, ``on_failure="nan"``)
        is NaN, not stable and not within limits (``nq``: the configurations' width then).
        """
        nan = np.full((6, 6), np.nan)
        width = nq if nq is not None else next((r.configuration.size for r in results if r is not None), 0)

        def each(read, empty):
            return [empty if r is None else read(r) for r in results]

        return cls(readonly(np.array(each(lambda r: r.placement, np.full((4, 4), np.nan))).reshape(-1, 4, 4)),
                   readonly(np.array(each(lambda r: r.deflection, np.full(6, np.nan))).reshape(-1, 6)),
                   readonly(np.array(each(lambda r: r.tangent_stiffness, nan)).reshape(-1, 6, 6)),
                   readonly(np.array(each(lambda r: r.stable, False), bool)),
                   readonly(np.array(each(lambda r: r.configuration, np.full(width, np.nan))).reshape(-1, width)),
                   readonly(np.array(each(lambda r: nan if r.tangent_compliance is None else r.tangent_compliance, nan)).reshape(-1, 6, 6)),
                   readonly(np.array(each(lambda r: not r.limit_violations, False), bool)))


def checked_wrenches(wrench, n: int) -> np.ndarray:
    if wrench is None:
        return np.zeros((n, 6))
    w = np.asarray(wrench, dtype=float)
    if w.ndim == 1:
        return np.broadcast_to(checked_wrench(w), (n, 6))
    if w.shape != (n, 6):
        raise ConfigurationError(f"wrenches have shape {w.shape}, expected (6,) or ({n}, 6)")
    return np.array([checked_wrench(x) for x in w])
