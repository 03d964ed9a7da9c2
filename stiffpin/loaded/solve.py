"""Newton on a chain's equilibrium, the tangent stiffness there, and its stability.

Pure functions of a :class:`~stiffpin.loaded.potential.ChainPotential`:

- :func:`free_equilibrium`: the endpoint free under a dead load (a serial robot): Newton on
  ``G_x(q) = 0`` over the free coordinates x (springs, passive joints) as the corrector of the
  loading path (:class:`ChainPath`, followed by :func:`stiffpin.loaded.stability.follow`), the
  linear answer ``A_x^-1 (J_x^T F - s g_x)`` its first step from the rest configuration;
- :func:`pinned_equilibrium`: the endpoint held at a pose (a parallel robot's leg at its
  platform, the tests' imposed displacement): Newton on the stationarity and the pose, the
  multiplier being the wrench the endpoint receives;
- :func:`tangent_stiffness`: dF/dt at an equilibrium, the enhanced VJM reduction of docs/loaded.md
  (the paper's eq. (4) with K_theta replaced by the loaded Hessian);
- :func:`stability_of`: whether the loaded Hessian is positive definite.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stiffpin import metrics
from stiffpin import stiffness as sm
from stiffpin.exceptions import ConfigurationError, EquilibriumError
from stiffpin.loaded import stability
from stiffpin.loaded.potential import Evaluation
from stiffpin.spatial import log3

#: Newton stops when the step is below this [rad, and m / characteristic length] ...
STEP_TOLERANCE = 1e-13
#: ... or below this and no longer shrinking (the round-off floor of an ill-conditioned system,
#: near a limit point), times the deflection where it exceeds 1 (:func:`round_off_floor`).
STAGNATION_TOLERANCE = 1e-9
#: ... or the generalized force is below this fraction of the load's scale.
RESIDUAL_RTOL = 1e-13
MAX_ITERATIONS = 40
#: A residual this small relative to the load [N·m] is round-off: a stagnating Newton step may end there.
FLOOR_RESIDUAL_RTOL = 1e-8
#: Above this condition number the tangent system is solved by its pseudo-inverse.
TANGENT_CONDITION = 1e14
#: A loaded Hessian eigenvalue within this fraction of the load's stiffness terms is zero.
NEUTRAL_RTOL = 1e-9


@dataclass
class State:
    """A chain's configuration and, for a pinned endpoint, the wrench it receives."""

    qm: np.ndarray
    wrench: np.ndarray | None = None
    iterations: int = 0
    load_steps: int = 0
    #: A pinned chain with rigid twists: their basis N (scaled units, shape (6, k)) and the pose
    #: error left along them, N^T D^-1 e (the platform closes it).
    rigid_basis: np.ndarray | None = None
    rigid_error: np.ndarray | None = None
    #: The potential evaluated here (with its Hessian) under ``load`` (wrench, gravity), and for
    #: a pinned state (:func:`pinned_equilibrium`) the rest configuration too: what the stability
    #: check, the tangent stiffness and the next pinned solve from here read, not evaluated twice.
    evaluation: object | None = None
    load: tuple | None = None
    #: The pose a pinned endpoint was solved at (:func:`pinned_equilibrium`), shape (4, 4).
    target: np.ndarray | None = None
    #: A pinned chain whose columns were found full rank with margin (:data:`FULL_RANK_MARGIN`):
    #: how far it moved since (the sum of its Newton steps, scaled); the decision holds up to
    #: :data:`RANK_HOLD_DRIFT`. None: not held.
    rank_held: float | None = None

    def evaluation_under(self, wrench: np.ndarray, gravity: float, rest: np.ndarray | None = None):
        """The kept evaluation where it was made under (wrench, gravity), and with the rest
        configuration ``rest`` where both are known, else None.
        """
        return kept_evaluations([self], [wrench], gravity, [rest])[0]


def kept_evaluations(states, wrenches, gravity: float, rests) -> list:
    """:meth:`State.evaluation_under` of each state under its wrench and rest (an entry of ``rests``
    None: not compared), the arrays of one shape compared in one go.
    """
    out = [None] * len(states)
    kept = [i for i, s in enumerate(states) if s.evaluation is not None and s.load is not None and s.load[1] == gravity]
    if not kept:
        return out
    same = _same_rows([states[i].load[0] for i in kept], _rows(wrenches, kept))
    compared = [c for c, i in enumerate(kept) if rests[i] is not None and len(states[i].load) > 2]
    if compared:
        same[compared] &= _same_rows([states[kept[c]].load[2] for c in compared], _rows(rests, [kept[c] for c in compared]))
    for c, i in enumerate(kept):
        if same[c]:
            out[i] = states[i].evaluation
    return out


def _rows(x, items: list):
    """The entries ``items`` of x: one array where x is one (its rows), else a list."""
    return x[items] if isinstance(x, np.ndarray) else [x[i] for i in items]


def _same_rows(a: list, b: list) -> np.ndarray:
    """Whether a[i] equals b[i] (shape and entries), for lists of arrays (b also one array)."""
    try:
        A, B = np.array(a), np.array(b)
    except ValueError:  # arrays of several shapes
        A = B = None
    if A is None or A.shape != B.shape or A.dtype == object:
        return np.array([np.array_equal(x, y) for x, y in zip(a, b)], bool)
    return np.all((A == B).reshape(len(a), -1), axis=1)


def solve_or_lstsq(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    try:
        x = np.linalg.solve(A, b)
        if np.all(np.isfinite(x)):
            return x
    except np.linalg.LinAlgError:
        pass
    return np.linalg.lstsq(A, b, rcond=None)[0]


#: The corrector's first step, in scaled coordinates [rad, m / characteristic length], at most
#: this when it follows the path: a larger one would leave it for another branch.
MAX_CORRECTION = 0.25
#: A following corrector's steps above the round-off floor shrink at least by this factor.
CONTRACTION = 0.5
#: A settling corrector's steps are cut to this size [scaled], and it takes at most SETTLE_ITERATIONS.
MAX_SETTLE_STEP = 0.5
SETTLE_ITERATIONS = 200


def load_scale(pot, wrench, gravity) -> float:
    """The size [N·m] of the load's generalized forces: residuals are judged against it."""
    return float(np.abs(wrench).max() * pot.chain.characteristic_length + abs(gravity) * pot.weight_moment + 1e-300)


def newton_free(pot, qm, qm_rest, wrench, gravity, mode: str = stability.FOLLOW):
    """Newton on ``G_x(q) = 0`` from ``qm`` (the corrector of the loading path).

    ``mode``: :data:`~stiffpin.loaded.stability.FOLLOW`, refused (None) when the first step
    exceeds :data:`MAX_CORRECTION` or the steps stop contracting by :data:`CONTRACTION` above
    the round-off floor; :data:`~stiffpin.loaded.stability.SETTLE`, from a state with free
    motions: Newton on the Hessian with its eigenvalues' magnitudes (a descent direction of the
    potential) and steps cut to :data:`MAX_SETTLE_STEP`, so the free motions fall into a minimum.

    Returns
    -------
    (qm, iterations), qm None when refused or not converged.
    """
    x = pot.x_cols
    scale = pot.free_scale
    size_of_load = load_scale(pot, wrench, gravity)
    settle = mode == stability.SETTLE
    previous = np.inf
    for it in range(1, (SETTLE_ITERATIONS if settle else MAX_ITERATIONS) + 1):
        ev = pot.evaluate(qm, qm_rest, wrench, gravity)
        G = ev.G[x]
        floor = round_off_floor(np.abs(pin.difference(pot.model, qm_rest, qm)[x] * scale).max(initial=0.0))
        residual = np.abs(G).max(initial=0.0)
        if residual < RESIDUAL_RTOL * size_of_load:
            return qm, it - 1
        A = ev.A[np.ix_(x, x)]
        step = descent_step(A, G, scale) if settle else solve_or_lstsq(A, -G)
        if not np.all(np.isfinite(step)):
            return None, it
        size = np.abs(step * scale).max(initial=0.0)
        if settle and size > MAX_SETTLE_STEP:
            step, size = step * (MAX_SETTLE_STEP / size), MAX_SETTLE_STEP
        elif not settle and (size > (MAX_CORRECTION if it == 1 else CONTRACTION * previous) and size > floor):
            return None, it
        dv = np.zeros(pot.model.nv)
        dv[x] = step
        qm = pin.integrate(pot.model, qm, dv)
        # A step at the round-off floor ends Newton only where the residual is at its floor too:
        # a least-squares step of a singular Hessian (a moment about a free passive axis) is
        # small while the load stays unbalanced, and that is no equilibrium.
        if (size < STEP_TOLERANCE or converged(size, previous, floor)) and residual < FLOOR_RESIDUAL_RTOL * size_of_load:
            return qm, it
        previous = size
    return None, it


def descent_step(A: np.ndarray, G: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """-|A|^-1 G in scaled coordinates: |A| the symmetric Hessian with its eigenvalues' magnitudes,
    those below NEUTRAL_RTOL of the largest raised to it (a free motion moves by the force on it).
    """
    As = scale[:, None] ** -1 * (0.5 * (A + A.T)) * scale[None, :] ** -1  # coordinates u = x * scale
    values, vectors = np.linalg.eigh(As)
    floor = max(NEUTRAL_RTOL * np.abs(values).max(initial=0.0), 1e-300)
    magnitude = np.maximum(np.abs(values), floor)
    u = -vectors @ ((vectors.T @ (G / scale)) / magnitude)
    return u / scale


def round_off_floor(deflection: float) -> float:
    """The size [scaled] below which Newton's steps are round-off, at a state ``deflection``
    [scaled, the largest free coordinate's distance from rest] away from rest.

    The residual's round-off is that of the forces it balances, which grow with the deflection
    (a spring's force is its stiffness times it), and so does the step it makes: a fixed floor
    refused every corrector far from rest (a UR5's link springs deflected by 10^2 under 10^9 N
    stagnate at 2e-9), and the loading path reported a limit point where the Hessian was
    regular, at a factor that depended on the load's scale. A chain up to 1 from rest (every
    first trial of :func:`stiffpin.kernels.loaded.equilibria`, whose first step is at most
    :data:`MAX_CORRECTION`) has the floor :data:`STAGNATION_TOLERANCE`.
    """
    return STAGNATION_TOLERANCE * max(1.0, deflection)


def converged(size: float, previous: float, floor: float = STAGNATION_TOLERANCE) -> bool:
    """Newton's step at the round-off floor: small and no longer shrinking quadratically."""
    return (size < floor) & (size > 0.25 * previous)  # elementwise on arrays of sizes


class ChainPath:
    """A chain with its endpoint free under ``factor`` times (wrench, gravity): the
    :class:`~stiffpin.loaded.stability.PathProblem` of a serial robot. States are :class:`State`.
    """

    def __init__(self, pot, qm_rest, wrench, gravity):
        self.pot, self.qm_rest, self.wrench, self.gravity = pot, qm_rest, np.asarray(wrench, float), float(gravity)
        self.scale = pot.free_scale

    def correct(self, factor, predicted, mode):
        qm, its = newton_free(self.pot, predicted.qm, self.qm_rest, factor * self.wrench, factor * self.gravity, mode)
        return (None if qm is None else self.state(factor, qm, its)), its

    def state(self, factor, qm, iterations=0) -> State:
        """The state at ``qm`` under ``factor`` times the load, with its evaluation."""
        load = (factor * self.wrench, factor * self.gravity)
        return State(qm, None, iterations, evaluation=self.pot.evaluate(qm, self.qm_rest, *load), load=load)

    def classify(self, factor, state):
        load = (factor * self.wrench, factor * self.gravity)
        ev = state.evaluation_under(*load) or self.pot.evaluate(state.qm, self.qm_rest, *load)
        x = self.pot.x_cols
        A = ev.A[np.ix_(x, x)]
        return stability_of(A, self.pot.n_springs, load_terms(self.pot, factor * self.wrench, factor * self.gravity), self.scale)

    def extrapolate(self, before, last, ratio):
        model = self.pot.model
        return State(pin.integrate(model, last.qm, ratio * pin.difference(model, before.qm, last.qm)))

    def start(self) -> stability.PathPoint:
        """The rest configuration at factor 0."""
        state = self.state(0.0, self.qm_rest.copy())
        return stability.PathPoint(0.0, state, *self.classify(0.0, state))


def load_terms(pot, wrench: np.ndarray, gravity: float):
    """The size [N·m] of the load's Hessian terms, the scale for zero eigenvalues of S (an array
    for wrenches stacked on leading axes).
    """
    length = pot.chain.characteristic_length
    terms = np.abs(wrench[..., :3]).max(axis=-1) * length + np.abs(wrench[..., 3:]).max(axis=-1) + abs(gravity) * pot.weight_moment
    return float(terms) if np.ndim(terms) == 0 else terms


def free_equilibrium(pot, qm_rest, wrench, gravity, start: stability.PathEnd | None = None, to_factor: float = 1.0) -> tuple[State, stability.PathEnd]:
    """The chain's equilibrium with its endpoint free under ``to_factor`` times the load, on the
    loading path (:func:`stiffpin.loaded.stability.follow`) from the rest configuration.

    Parameters
    ----------
    pot: :class:`~stiffpin.loaded.potential.ChainPotential`.
    qm_rest: array, shape (chain nq,), the commanded configuration (springs at rest).
    wrench: array, shape (6,) [N, N·m], at the endpoint, world-aligned axes (dead load).
    gravity: the factor on the model's gravity.
    start: a path's end to go on from (default: the rest configuration at 0).

    Returns
    -------
    (State, PathEnd): the state's ``load_steps`` are the path's accepted steps.

    Raises
    ------
    EquilibriumError: where the path stops short of ``to_factor`` (``error.critical``).
    """
    problem = ChainPath(pot, qm_rest, wrench, gravity)
    end = stability.follow(problem, problem.start() if start is None else start, to_factor)
    if end.critical is not None:
        raise EquilibriumError(stability.stop_message(end.critical), end.critical)
    state = end.point.state
    return State(state.qm, None, end.iterations, end.steps, evaluation=state.evaluation, load=state.load), end


def lane_equilibria(pot, QM_rest: np.ndarray, W: np.ndarray, gravity: float):
    """The numba backend's batch of serial equilibria (:func:`stiffpin.kernels.loaded.equilibria`):
    per configuration the loading path's first trial, taken whole, with this module's rules.

    Returns
    -------
    done (N,) bool, and for the done rows: T (n, 4, 4), T0 (n, 4, 4) (unloaded), K_t (n, 6, 6),
    the tangent compliance (n, 6, 6) and the loaded chain configurations (n, chain nq). A row not
    done is the loading path's to decide (:func:`free_equilibrium`).
    """
    from stiffpin import tolerances
    from stiffpin.kernels import loaded

    n, nq = QM_rest.shape
    Q, T, T0, K, C = np.empty((n, nq)), np.empty((n, 4, 4)), np.empty((n, 4, 4)), np.empty((n, 6, 6)), np.empty((n, 6, 6))
    status = np.empty(n, np.int8)
    rules = np.array([MAX_ITERATIONS, RESIDUAL_RTOL, FLOOR_RESIDUAL_RTOL, STEP_TOLERANCE, STAGNATION_TOLERANCE, MAX_CORRECTION, CONTRACTION,
                      tolerances.RIGID_RTOL, tolerances.TINY, TANGENT_CONDITION])
    # writable C arrays: the signature the kernel is compiled for (stiffpin compile), readonly ones would compile another
    loaded.equilibria(np.array(QM_rest, float), np.array(W, float), float(gravity), pot.lanes_chain,
                      np.array(pot.x_cols, np.int64), np.array(pot.free_scale, float),
                      np.array([pot.chain.characteristic_length, pot.weight_moment]), rules, Q, T, T0, K, C, status)
    done = status == loaded.LANE_DONE
    return done, T[done], T0[done], K[done], C[done], Q[done]


def endpoint_error(T_target: np.ndarray, T: np.ndarray) -> np.ndarray:
    """The twist (dp, dphi) from T to T_target, world-aligned axes at T's origin [m, rad] (batched over leading axes)."""
    return np.concatenate([T_target[..., :3, 3] - T[..., :3, 3], log3(T_target[..., :3, :3] @ np.swapaxes(T[..., :3, :3], -1, -2))], axis=-1)


def unit_columns(J: np.ndarray, characteristic_length: float) -> np.ndarray:
    """A chain's columns J (shape (..., 6, n)) in scaled units, each of unit length (zero stays zero):
    the matrix whose singular values decide the rank (:func:`stiffpin.metrics.span_rank`).
    """
    Js = J / sm.scaling(characteristic_length)[:, None]
    norms = np.linalg.norm(Js, axis=-2, keepdims=True)
    return Js / np.where(norms > 0, norms, 1.0)


def reachable_basis(J: np.ndarray, characteristic_length: float) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal bases (scaled units, t = D t_s) of the twists a chain's columns J (shape (6, n))
    span, V (6, r), and of the rigid ones, N (6, 6 - r); the rank decided as
    :func:`stiffpin.metrics.rigid_twists` decides it (:func:`stiffpin.metrics.span_rank`).
    """
    return reachable_bases(J[None], characteristic_length)[0][0]


def reachable_bases(J: np.ndarray, characteristic_length: float) -> tuple[list, np.ndarray]:
    """:func:`reachable_basis` of each of a stack of columns J (shape (k, 6, n)), from one batched
    singular value decomposition: the list of (V, N) and the singular values (k, min(6, n)).
    """
    k, _, n = J.shape
    if n == 0:
        return [(np.zeros((6, 0)), np.eye(6))] * k, np.zeros((k, 0))
    columns = unit_columns(J, characteristic_length)
    S = np.linalg.svd(columns, compute_uv=False)
    ranks = metrics.span_rank(S).tolist()
    out = [_FULL_RANK if n >= 6 and r == 6 else None for r in ranks]
    rigid = [i for i, o in enumerate(out) if o is None]
    if rigid:
        U = np.linalg.svd(columns[rigid], full_matrices=True)[0]
        for i, Ui in zip(rigid, U):
            out[i] = (Ui[:, : ranks[i]], Ui[:, ranks[i] :])
    return out, S


#: A pinned chain whose unit columns' smallest singular value is above this fraction of the
#: largest is full rank with margin (10^4 times :data:`stiffpin.metrics.RIGID_RTOL`): ...
FULL_RANK_MARGIN = 1e-2
#: ... and stays so while its Newton steps since sum to less than this [scaled rad, m /
#: characteristic length]: its later iterations and solves skip the rank decision.
RANK_HOLD_DRIFT = 1e-3
_FULL_RANK = (np.eye(6), np.zeros((6, 0)))
_NO_TWISTS = _FULL_RANK[1]


def held_basis(state: State) -> tuple[np.ndarray, np.ndarray] | None:
    """(V, N) of a pinned state whose chain is full rank with margin there (see
    :data:`FULL_RANK_MARGIN`), for :func:`tangent_stiffness`; None: decide it from the columns.
    """
    return _FULL_RANK if state.rank_held is not None else None


def rank_decisions(Jx: np.ndarray, length: float, held: np.ndarray) -> tuple[list, np.ndarray]:
    """The rank decision of each of a stack of columns Jx (k, 6, n): the held full-rank decision where
    it holds (``held[i]``, the motion since, within :data:`RANK_HOLD_DRIFT`; NaN: none held), else
    :func:`reachable_basis`, held from here on (0.0) where the columns are full rank with margin
    (decided by :func:`stiffpin.metrics.surely_spanning`'s bound first, the SVD for the others).

    Returns
    -------
    bases: list, None where the columns span every twist (V = I, N empty), else (V, N); held: the
    array after the decision.
    """
    held = np.array(held, float)
    bases: list = [None] * len(held)
    todo = np.flatnonzero(~(held <= RANK_HOLD_DRIFT))
    if todo.size and Jx.shape[-1] >= 6:  # full rank with margin by the determinant bound, without the SVD
        margin = metrics.surely_spanning(unit_columns(Jx[todo], length), FULL_RANK_MARGIN)
        held[todo[margin]] = 0.0
        todo = todo[~margin]
    if todo.size:
        decided, S = reachable_bases(Jx[todo], length)
        for i, (V, N), sv in zip(todo.tolist(), decided, S):
            held[i] = 0.0 if N.shape[1] == 0 and sv[-1] > FULL_RANK_MARGIN * sv[0] else np.nan
            bases[i] = None if N.shape[1] == 0 else (V, N)
    return bases, held


def pinned_equilibrium(pot, qm_rest, T_target, gravity, start: State) -> State:
    """The chain's equilibrium with its endpoint held at ``T_target`` (array, shape (4, 4)).

    The returned state's ``wrench`` is the wrench the endpoint receives [N, N·m] (world-aligned
    axes at its origin): the reaction that holds it there. Newton on the KKT system
    ``[[A(w), J^T], [J, 0]] [dx; -dw] = [-G; e]``, from ``start``. Where the chain leaves twists
    rigid (:func:`reachable_basis`: V spans the twists it follows, N the rigid ones) the pose is
    met along V only, the wrench solved along V and held along N (the rigid reaction, which the
    platform decides: it moves no coordinate), and the error left along N is returned.

    The returned state carries its final evaluation (with the Hessian, for the tangent's
    analysis); a start carrying one under this load and rest is not evaluated again, and a start that
    is already the equilibrium at ``T_target`` (solved there, or within the tolerances) is
    returned itself. One item of :func:`pinned_equilibria`.
    """
    state = pinned_equilibria([pot], [qm_rest], [T_target], gravity, [start])[0]
    if state is None:
        raise EquilibriumError("the pinned equilibrium did not converge (the imposed pose is out of the chain's reach or too far)")
    return state


def evaluation_stack(pot, QM, QM_rest, W, gravity, hessian: bool = True) -> tuple:
    """The potential at many configurations of one chain: G (k, nv), A (k, nv, nv) (with
    ``hessian``), J (k, 6, nv), the endpoint's placements (k, 4, 4). One item, or a backend without
    the lanes (the NumPy reference) or a chain they do not take, is :meth:`ChainPotential.evaluate`
    item by item; many, on the numba backend, one call of :func:`stiffpin.kernels.loaded.evaluations`.
    """
    chain = pot.lanes_kinematics if len(QM) > 1 and pot.chain.backend.lanes_equilibria else None
    if chain is None:
        evs = [pot.evaluate(q, r, w, gravity, hessian) for q, r, w in zip(QM, QM_rest, W)]
        return (np.array([e.G for e in evs]), np.array([e.A for e in evs]) if hessian else None, np.array([e.J for e in evs]),
                np.array([e.placement for e in evs]))
    from stiffpin.kernels import loaded

    k, nv = len(QM), pot.model.nv
    G, J, T = np.empty((k, nv)), np.empty((k, 6, nv)), np.empty((k, 4, 4))
    A = np.empty((k, nv, nv) if hessian else (k, 0, 0))
    loaded.evaluations(np.array(QM, float), np.array(QM_rest, float), np.array(W, float), float(gravity), bool(hessian), chain, G, A, J, T)
    return G, (A if hessian else None), J, T


def evaluation_of(stack: tuple, i: int) -> Evaluation:
    """Item i of an :func:`evaluation_stack` as an :class:`Evaluation`."""
    G, A, J, T = stack
    return Evaluation(G[i], None if A is None else A[i], J[i], T[i])


def integrated(pot, QM: np.ndarray, DV: np.ndarray) -> np.ndarray:
    """Each row of QM (k, nq) moved by DV (k, nv), ``pin.integrate`` (the lanes' on the numba backend)."""
    chain = pot.lanes_kinematics if len(QM) > 1 and pot.chain.backend.lanes_equilibria else None
    if chain is None:
        return np.array([pin.integrate(pot.model, q, dv) for q, dv in zip(QM, DV)])
    from stiffpin.kernels import loaded

    out = np.empty_like(QM)
    loaded.integrations(np.ascontiguousarray(QM, float), np.ascontiguousarray(DV, float), chain, out)
    return out


def chain_shape(pot) -> tuple:
    """What chains must share for their items to go through one batched pinned solve or tangent:
    the model's sizes, the free coordinates, the springs' count and scale, the characteristic length.
    """
    return (pot.model.nq, pot.model.nv, tuple(pot.x_cols.tolist()), pot.n_springs, pot.free_scale.tobytes(), pot.chain.characteristic_length)


def by_chain(pots, items) -> list:
    """The items (indices into ``pots``) grouped by their chain's potential, in first-seen order."""
    groups: dict = {}
    for i in items:
        groups.setdefault(id(pots[i]), []).append(i)
    return list(groups.values())


def pinned_equilibria(pots, qm_rests, targets, gravity, starts) -> list:
    """:func:`pinned_equilibrium` at many (potential, rest, target pose, start) in lock-step, the
    chains all of one :func:`chain_shape` (a parallel robot's legs over a batch of poses): the same
    Newton, item by item, each chain's evaluations in one batched call and the linear algebra of the
    items of one rank in batched calls; each item's :class:`State`, None where it did not converge.
    """
    pot0 = pots[0]
    x = pot0.x_cols
    n = len(x)
    scale = pot0.free_scale
    length = pot0.chain.characteristic_length
    D = sm.scaling(length)
    k = len(starts)
    compiled = bool(pot0.chain.backend.lanes_equilibria)  # the stacked solves compiled (lu_solves)
    out: list = [None] * k
    qm = np.array([s.qm for s in starts], float)
    w = np.array([np.zeros(6) if s.wrench is None else s.wrench for s in starts], float)
    rests = np.asarray(qm_rests, float)
    targets = np.asarray(targets, float)
    evs = kept_evaluations(starts, w, gravity, rests)
    reused = np.array([ev is not None for ev in evs])
    solved = [i for i, s in enumerate(starts) if reused[i] and s.rigid_basis is None and s.target is not None]
    if solved:  # solved at this pose and load already (a rigid leg's wrench is the platform's to change)
        solved = [i for i, same in zip(solved, _same_rows([starts[i].target for i in solved], targets[solved])) if same]
    for i in solved:
        out[i] = starts[i]
    active = [i for i in range(k) if out[i] is None]
    if not active:
        return out
    nv = pot0.model.nv
    stack = (np.empty((k, nv)), np.empty((k, nv, nv)), np.empty((k, 6, nv)), np.empty((k, 4, 4)))
    fresh = np.array([i for i in active if evs[i] is None], int)
    kept = [i for i in active if evs[i] is not None]
    if kept:
        for part, name in zip(stack, ("G", "A", "J", "placement")):
            part[kept] = [getattr(evs[i], name) for i in kept]
    held0 = np.array([np.nan if s.rank_held is None else s.rank_held for s in starts])
    held = held0.copy()
    rigid_start = np.array([s.rigid_basis is not None for s in starts])
    previous = np.full(k, np.inf)
    weight = abs(gravity) * np.array([p.weight_moment for p in pots])
    chains = by_chain(pots, range(k))
    chain_of = np.empty(k, int)
    for c, members in enumerate(chains):
        chain_of[members] = c

    def by_chains(items):
        """(chain, positions in ``items``) of each chain among the items, from one stable sort."""
        of = chain_of[items]
        if not of.size:
            return []
        order = np.argsort(of, kind="stable")
        cuts = np.flatnonzero(np.diff(of[order])) + 1
        return zip(of[order[np.r_[0, cuts]]].tolist(), np.split(order, cuts))

    def evaluate(items):
        for c, positions in by_chains(items):
            group = items[positions]
            for part, value in zip(stack, evaluation_stack(pots[chains[c][0]], qm[group], rests[group], w[group], gravity)):
                part[group] = value

    def finish(i, it, basis, e):
        return pinned_state(pots[i], stack, i, qm[i], w[i], it, rests[i], gravity, held[i], targets[i], basis, e)

    act = np.array(active, int)
    for it in range(1, MAX_ITERATIONS + 1):
        if fresh.size:
            evaluate(fresh)
        Gx, Jx, placement = stack[0][act][:, x], stack[2][act][:, :, x], stack[3][act]
        bases, held[act] = rank_decisions(Jx, length, held[act])
        e = endpoint_error(targets[act], placement) / D  # scaled
        residual = np.abs(Gx).max(axis=1, initial=0.0)
        size_of_load = np.abs(w[act]).max(axis=1) * length + weight[act] + 1e-300
        ranks = np.array([6 if b is None else b[0].shape[1] for b in bases])
        final, going = [], []
        for r in np.unique(ranks).tolist():
            group = np.flatnonzero(ranks == r)
            # a full rank (every twist followed) has V = I: the products with it are skipped
            identity = bases[group[0]] is None
            V = None if identity else np.array([bases[a][0] for a in group])  # (g, 6, r)
            e_along = e[group] if identity else np.einsum("gar,ga->gr", V, e[group])
            at_root = (residual[group] < RESIDUAL_RTOL * size_of_load[group]) & (np.abs(e_along).max(axis=1, initial=0.0) < STEP_TOLERANCE)
            roots = act[group[at_root]]
            # at the solution: near a bifurcation the steps stay at the round-off floor (a start
            # evaluated here, not kept, is finished with its evaluation)
            itself = (it == 1) & reused[roots] & identity & ~rigid_start[roots] & ((held[roots] == held0[roots]) | (np.isnan(held[roots]) & np.isnan(held0[roots])))
            for i in roots[itself].tolist():
                out[i] = starts[i]
            finished = group[at_root][~itself]
            for a, i in zip(finished.tolist(), act[finished].tolist()):  # (the pose error kept where twists are rigid)
                out[i] = finish(i, it, bases[a], None if bases[a] is None else e[a] * D)
            moving = group[~at_root]
            if not moving.size:
                continue
            g = len(moving)
            Vm = None if identity else V[~at_root]
            JV = Jx[moving] / D[:, None] if identity else np.swapaxes(Vm, 1, 2) @ (Jx[moving] / D[:, None])  # (g, r, n): the scaled twists along V
            M = kkt_matrices(stack[1][act[moving]][:, x[:, None], x], JV)
            rhs = np.concatenate([-Gx[moving], e_along[~at_root]], axis=1)
            sol = solve_many(M, rhs, compiled)
            for b in np.flatnonzero(~(np.abs(sol[:, :n] * scale).max(axis=1, initial=0.0) <= 0.5) & np.all(np.isfinite(sol), axis=1)).tolist():
                # a leg's self-motion (a spin about its own line) is a null direction of M: least
                # squares leaves it where it is (the inverse kinematics holds it at its reference)
                sol[b] = np.linalg.lstsq(M[b], rhs[b], rcond=1e-12)[0]
            items = act[moving]
            dv = np.zeros((g, nv))
            dv[:, x] = sol[:, :n]
            for c, rows in by_chains(items):
                qm[items[rows]] = integrated(pots[chains[c][0]], qm[items[rows]], dv[rows])
            w[items] = w[items] - (sol[:, n:] if identity else np.einsum("gar,gr->ga", Vm, sol[:, n:])) / D  # a scaled wrench along V: F = D^-1 F_s
            moved = np.abs(sol[:, :n] * scale).max(axis=1, initial=0.0)
            held[items] += moved  # NaN (none held) stays NaN
            sizes = np.maximum(moved, np.abs(rhs[:, n:]).max(axis=1, initial=0.0))
            done = (sizes < STEP_TOLERANCE) | converged(sizes, previous[items])
            on = ~done & np.isfinite(sizes) & (sizes <= 0.5)
            previous[items[on]] = sizes[on]
            final.append(items[done])
            going.append(items[on])
        final = np.concatenate(final) if final else np.zeros(0, int)
        act = np.sort(np.concatenate(going)) if going else np.zeros(0, int)
        if final.size or (act.size and it < MAX_ITERATIONS):
            # the items done and those going on, at their new configurations: one evaluation
            evaluate(np.concatenate([final, act]) if it < MAX_ITERATIONS else final)
        fresh = np.zeros(0, int)
        if final.size:
            decided, held[final] = rank_decisions(stack[2][final][:, :, x], length, held[final])
            errors = endpoint_error(targets[final], stack[3][final])
            for i, basis, error in zip(final.tolist(), decided, errors):
                out[i] = finish(i, it, basis, error)
        if not act.size:
            break
    return out


def lstsq_many(M: np.ndarray, b: np.ndarray, rcond: float) -> np.ndarray:
    """``np.linalg.lstsq(M[i], b[i], rcond=rcond)`` of each of a stack M (k, n, n), b (k, n): the
    minimum-norm least-squares solution, singular values at most ``rcond`` times the largest taken
    as zero, from one batched singular value decomposition.
    """
    U, S, Vt = np.linalg.svd(M)
    inverse = np.where(S > rcond * S[:, :1], 1.0 / np.where(S > 0, S, 1.0), 0.0)
    return np.einsum("kji,kj->ki", Vt, inverse * np.einsum("kji,kj->ki", U, b))


def lu_solves(M: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """X[i] = M[i]^-1 B[i] of a stack M (k, n, n), B (k, n, c) in one compiled call
    (:func:`stiffpin.kernels.dense.lu_solve_lanes`: LU with partial pivoting, as LAPACK's), and
    which items it solved, (k,) bool (False: a zero or non-finite pivot, X[i] NaN there). The
    numba backend's :func:`numpy.linalg.solve` on a stack.
    """
    from stiffpin.kernels import dense

    X = np.array(B, float, order="C")  # a C copy (the one compiled signature), solved in place
    ok = np.empty(len(X), np.bool_)
    dense.lu_solve_lanes(np.ascontiguousarray(M, float), X, ok)
    X[~ok] = np.nan
    return X, ok


def stacked_solves(M: np.ndarray, B: np.ndarray, compiled: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """X[i] = M[i]^-1 B[i] of a stack M (k, n, n), B (k, n, c) in one batched call and which items
    it solved, (k,) bool (False: X[i] NaN): :func:`lu_solves` (``compiled``, the numba backend) or
    :func:`numpy.linalg.solve`, where a singular item sends every item through it by itself.
    """
    if compiled:
        X = lu_solves(M, B)[0]
    else:
        try:
            X = np.linalg.solve(M, B)
        except np.linalg.LinAlgError:  # a singular item: every item by itself
            X = np.full(B.shape, np.nan)
            for i in range(len(M)):
                try:
                    X[i] = np.linalg.solve(M[i], B[i])
                except np.linalg.LinAlgError:
                    pass
    ok = np.all(np.isfinite(X.reshape(len(X), -1)), axis=1)  # (lu_solves' failures are NaN already)
    X[~ok] = np.nan
    return X, ok


def solve_many(M: np.ndarray, b: np.ndarray, compiled: bool = False) -> np.ndarray:
    """:func:`solve_or_lstsq` of each of a stack of systems M (k, n, n), b (k, n) or (k, n, c): one batched
    solve, the items it cannot take (singular, not finite) by least squares. ``compiled``: the
    batched solve is :func:`lu_solves` (the numba backend), not :func:`numpy.linalg.solve`.
    """
    vector = b.ndim == M.ndim - 1
    x, ok = stacked_solves(M, b[..., None] if vector else b, compiled)
    x = x[..., 0] if vector else x
    for i in np.flatnonzero(~ok):
        if np.all(np.isfinite(M[i])) and np.all(np.isfinite(b[i])):  # a NaN system stays NaN: its item fails
            x[i] = solve_or_lstsq(M[i], b[i])
    return x


def kkt_matrices(A: np.ndarray, JV: np.ndarray) -> np.ndarray:
    """The pinned Newton's KKT matrices [[A, JV^T], [JV, 0]] of a stack of loaded Hessians over the
    free coordinates A (k, n, n) and scaled twist rows JV (k, r, n) (:func:`pinned_equilibria`).
    """
    k, n = A.shape[:2]
    r = JV.shape[1]
    M = np.zeros((k, n + r, n + r))
    M[:, :n, :n] = A
    M[:, :n, n:] = np.swapaxes(JV, 1, 2)
    M[:, n:, :n] = JV
    return M


def pinned_state(pot, stack: tuple, i: int, qm, w, iterations: int, rest, gravity: float, held: float, target, basis=None, e=None) -> State:
    """The :class:`State` of a pinned chain solved at ``target`` (pose (4, 4)) under (w, gravity):
    item i of its :func:`evaluation_stack` (at qm, rest ``rest``) kept, its rank decision
    (``held``: NaN, none held; ``basis``: (V, N) where twists are rigid, with the pose error e
    [m, rad] left along N).
    """
    h = float(held)
    state = State(qm, w, iterations, 1, evaluation=evaluation_of(stack, i), load=(w.copy(), gravity, rest.copy()),
                  rank_held=None if h != h else h, target=target)  # h != h: NaN, no rank held
    if basis is not None and basis[1].shape[1]:
        state.rigid_basis, state.rigid_error = basis[1], basis[1].T @ (e / sm.scaling(pot.chain.characteristic_length))
    return state


def schur(A: np.ndarray, m: int, compiled: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Y = A_qt A_tt^-1 and S = A_qq - A_qt A_tt^-1 A_tq: the passive joints' loaded stiffness
    with the springs relaxed (A over springs first, ``m`` of them; A (..., n, n), batched over
    leading axes). ``compiled``: a stack's solve by :func:`lu_solves` (NumPy's where it fails,
    with NumPy's error).
    """
    Att, Atq, Aqt, Aqq = A[..., :m, :m], A[..., :m, m:], A[..., m:, :m], A[..., m:, m:]
    if m and Aqt.size:
        Yt, ok = lu_solves(np.swapaxes(Att, -1, -2), np.swapaxes(Aqt, -1, -2)) if compiled and A.ndim == 3 else (None, None)
        if ok is None or not ok.all():
            Yt = np.linalg.solve(np.swapaxes(Att, -1, -2), np.swapaxes(Aqt, -1, -2))
        Y = np.swapaxes(Yt, -1, -2)
    else:
        Y = np.zeros((*A.shape[:-2], A.shape[-1] - m, m))
    return Y, Aqq - Y @ Atq


def tangent_stiffness(A: np.ndarray, J: np.ndarray, m: int, characteristic_length: float, basis=None) -> tuple[np.ndarray, dict]:
    """dF/dt at an equilibrium, on the twists the chain follows: the reduction of docs/loaded.md.

    With the loaded Hessian over (theta, q) in blocks A_tt, A_tq, A_qt, A_qq and J = [J_t, J_q]:
    C = J_t A_tt^-1 J_t^T, P = J_q - J_t A_tt^-1 A_tq, Q = J_q^T - A_qt A_tt^-1 J_t^T,
    S = A_qq - A_qt A_tt^-1 A_tq, and K_t is the top-left block of [[C, P], [Q, -S]]^-1 (at zero
    load S = 0, P = Q^T = J_q: the paper's eq. (4)). Where the springs and passive joints leave
    twists rigid (:func:`stiffpin.metrics.rigid_twists`, rank r < 6) the system is written on an
    orthonormal basis V (scaled units) of the r twists they span: K_t = V K_V V^T, zero on the
    wrenches the rigid twists carry as reactions (the stiffness on the subspace the springs span).
    One item of :func:`tangent_stiffnesses`.

    Parameters
    ----------
    A: array, shape (n, n), the loaded Hessian over the free coordinates, springs first.
    J: array, shape (6, n), the endpoint Jacobian's columns of those coordinates.
    m: the number of spring coordinates.
    basis: (V, N) where the rank is already decided (:func:`held_basis`); None: from J.

    Returns
    -------
    K_t: array, shape (6, 6) [N/m, N/rad, N·m/m, N·m/rad], world-aligned axes at the endpoint;
    parts: dict with C, P, Q, S, and ``rigid``, shape (6, 6 - r), the rigid unit twists [m, rad].
    """
    return tangent_stiffnesses(A[None], J[None], m, characteristic_length, [basis])[0]


@dataclass(frozen=True)
class Tangents:
    """:func:`tangent_stiffnesses` of a stack of k equilibria: their inputs A (k, n, n) and J (k, 6, n)
    (free coordinates, springs first), K (k, 6, 6) and the parts C, P, Q, S stacked, each item's
    rigid unit twists (6, r_i). Item i, ``tangents[i]``, is :func:`tangent_stiffness`'s
    (K_t, parts); the batched consumers read the stacks.
    """

    A: np.ndarray
    J: np.ndarray
    K: np.ndarray
    C: np.ndarray
    P: np.ndarray
    Q: np.ndarray
    S: np.ndarray
    rigid: list

    def __len__(self) -> int:
        return len(self.K)

    def __getitem__(self, i: int) -> tuple[np.ndarray, dict]:
        return self.K[i], {"C": self.C[i], "P": self.P[i], "Q": self.Q[i], "S": self.S[i], "rigid": self.rigid[i]}


def tangent_stiffnesses(A: np.ndarray, J: np.ndarray, m: int, characteristic_length: float, bases: list, compiled: bool = False) -> Tangents:
    """:func:`tangent_stiffness` of each of a stack of chains' equilibria of one size, A (k, n, n),
    J (k, 6, n), ``bases`` (k,) each a (V, N) or None; the linear algebra of the items of one rank
    in batched calls (``compiled``: its solves by :func:`lu_solves`, the numba backend), the
    results stacked (:class:`Tangents`).
    """
    k, n = A.shape[0], A.shape[-1]
    Att, Atq = A[:, :m, :m], A[:, :m, m:]
    Jt, Jq = J[:, :, :m], J[:, :, m:]
    p = n - m
    X = solve_many(Att, np.concatenate([np.swapaxes(Jt, 1, 2), Atq], axis=2), compiled) if m else np.zeros((k, 0, 6 + p))
    C = Jt @ X[:, :, :6]
    P = Jq - Jt @ X[:, :, 6:]
    Y, S = schur(A, m, compiled)
    Q = np.swapaxes(Jq, 1, 2) - Y @ np.swapaxes(Jt, 1, 2)
    D = sm.scaling(characteristic_length)  # scaled units: t = D t_s, F = D^-1 F_s
    bases = list(bases)
    todo = [i for i, b in enumerate(bases) if b is None]
    if todo:
        for i, b in zip(todo, reachable_bases(J[todo], characteristic_length)[0]):
            bases[i] = b
    K = np.empty((k, 6, 6))
    rigid: list = [None] * k
    Cs, Ps, Qs = C / D[:, None] / D[None, :], P / D[:, None], Q / D[None, :]
    ranks = [b[0].shape[1] for b in bases]
    for r in sorted(set(ranks)):
        group = [i for i, rank in enumerate(ranks) if rank == r]
        whole = len(group) == k
        rows = slice(None) if whole else group
        Mb = np.empty((len(group), r + p, r + p))
        if all(bases[i] is _FULL_RANK for i in group):  # V = I: its products skipped
            V = None
            Mb[:, :r, :r], Mb[:, :r, r:], Mb[:, r:, :r] = Cs[rows], Ps[rows], Qs[rows]
        else:
            V = np.array([bases[i][0] for i in group])
            Vt = np.swapaxes(V, 1, 2)
            Mb[:, :r, :r] = Vt @ Cs[rows] @ V
            Mb[:, :r, r:] = Vt @ Ps[rows]
            Mb[:, r:, :r] = Qs[rows] @ V
        Mb[:, r:, r:] = -S[rows]
        Z = bordered_inverse(Mb, compiled)[:, :r, :r]
        K[rows] = (Z if V is None else V @ Z @ Vt) / D[:, None] / D[None, :]
        for i in group:
            N = bases[i][1]
            rigid[i] = unit_twists(N, D) if N.size else _NO_TWISTS
    return Tangents(A, J, K, C, P, Q, S, rigid)


def bordered_inverse(M: np.ndarray, compiled: bool = False) -> np.ndarray:
    """The inverse of each of a stack M (k, s, s), the pseudo-inverse (rcond 1e-12) where it is
    not finite or its condition number exceeds :data:`TANGENT_CONDITION` (decided exactly where
    the Frobenius bound ||M||_F ||M^-1||_F >= cond_2 does not already keep it within).
    ``compiled``: the inverses by :func:`lu_solves` (the numba backend).
    """
    k, size = M.shape[0], M.shape[-1]
    if compiled:
        inverse, ok = lu_solves(M, np.broadcast_to(np.eye(size), M.shape))
        bad = ~ok | ~np.all(np.isfinite(inverse), axis=(1, 2))
    else:
        try:
            inverse = np.linalg.solve(M, np.broadcast_to(np.eye(size), M.shape))
            bad = ~np.all(np.isfinite(inverse), axis=(1, 2))
        except np.linalg.LinAlgError:
            inverse, bad = np.zeros(M.shape), np.ones(k, bool)
            for i in range(k):
                try:
                    inverse[i] = np.linalg.solve(M[i], np.eye(size))
                    bad[i] = not np.all(np.isfinite(inverse[i]))
                except np.linalg.LinAlgError:
                    pass
    bound = np.linalg.norm(M, axis=(1, 2)) * np.linalg.norm(np.where(bad[:, None, None], 0.0, inverse), axis=(1, 2))
    for i in np.flatnonzero(bad | ~(bound <= TANGENT_CONDITION)):
        if bad[i] or np.linalg.cond(M[i]) > TANGENT_CONDITION:
            inverse[i] = np.linalg.pinv(M[i], rcond=1e-12)
    return inverse


def unit_twists(N: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Scaled twists (columns of N) as unit twists in SI [m, rad], shape (6, k)."""
    if not N.size:
        return np.zeros((6, 0))
    T = N * D[:, None]
    return T / np.linalg.norm(T, axis=0)


def tangent_compliance(parts: dict) -> np.ndarray:
    """dt/dF = C + P S^-1 Q [m/N, rad/N, m/(N·m), rad/(N·m)], shape (6, 6): exists where the loaded
    chain has no free motion (S invertible), also where twists are rigid (its null space).
    """
    S = parts["S"]
    if S.shape[0] == 0:
        return parts["C"]
    return parts["C"] + parts["P"] @ np.linalg.solve(S, parts["Q"])


def free_motion_jacobian(parts: dict, load_terms: float) -> np.ndarray:
    """The twists the loaded chain follows freely: P z for z in null(S), shape (6, k).

    ``load_terms``: the size of the load's Hessian terms [N·m]; eigenvalues of S within
    :data:`NEUTRAL_RTOL` of it are zero (at zero load S is exactly 0: every passive motion is free).
    One item of :func:`free_motion_jacobians`.
    """
    return free_motion_jacobians([parts], [load_terms])[0]


def free_motion_jacobians(parts: list, load_terms: list) -> list:
    """:func:`free_motion_jacobian` of many chains' parts, the S of one size in one batched eigh."""
    out: list = [None] * len(parts)
    sizes = [pp["S"].shape[0] for pp in parts]
    for size in dict.fromkeys(sizes):
        group = [i for i, z in enumerate(sizes) if z == size]
        F, null = free_motion_columns(np.array([parts[i]["S"] for i in group]), np.array([parts[i]["P"] for i in group]), [load_terms[i] for i in group])
        for i, Fi, mask in zip(group, F, null):
            out[i] = Fi[:, mask]
    return out


def free_motion_columns(S: np.ndarray, P: np.ndarray, load_terms) -> tuple[np.ndarray, np.ndarray]:
    """The free motions of chains whose parts S (k, p, p) and P (k, 6, p) are of one size p: P z
    for every eigenvector z of S, zero where its eigenvalue is not zero
    (:func:`free_motion_jacobian`'s rule), shape (k, 6, p), and which columns are free, (k, p) bool.
    """
    if S.shape[1] == 0:
        return np.zeros((len(S), 6, 0)), np.zeros((len(S), 0), bool)
    values, vectors = np.linalg.eigh(0.5 * (S + np.swapaxes(S, 1, 2)))
    null = np.abs(values) <= NEUTRAL_RTOL * np.maximum(np.asarray(load_terms, float), 1e-300)[:, None]
    return (P @ vectors) * null[:, None, :], null


def stability_of(A: np.ndarray, m: int, load_terms: float, scale: np.ndarray) -> tuple[str, float]:
    """``"stable"``, ``"neutral"`` (free motions, no negative stiffness) or ``"unstable"``, and the
    smallest eigenvalue of the symmetric loaded Hessian in scaled coordinates [N·m].

    Judged on the motions the springs and passive joints allow (the free coordinates; the rigid
    twists carry the load as reactions). Stable when A (endpoint free, the dead load on it) is
    positive definite: A_tt positive definite (a Cholesky factorization, no tolerance) and its
    Schur complement S positive definite beyond :data:`NEUTRAL_RTOL` of the load's terms.
    """
    As = scale[:, None] * A * scale[None, :]
    smallest = float(np.linalg.eigvalsh(0.5 * (As + As.T))[0]) if As.size else 0.0
    try:
        if m:
            np.linalg.cholesky(0.5 * (A[:m, :m] + A[:m, :m].T))
    except np.linalg.LinAlgError:
        return "unstable", smallest
    if A.shape[0] == m:
        return "stable", smallest
    S = schur(A, m)[1]
    values = np.linalg.eigvalsh(0.5 * (S + S.T))
    tol = NEUTRAL_RTOL * max(load_terms, 1e-300)
    if values[0] < -tol:
        return "unstable", smallest
    return ("neutral" if values[0] <= tol else "stable"), smallest


def checked_gravity(gravity) -> float:
    """``gravity``: False/True or a factor on the model's gravity, as a float."""
    g = np.nan
    if isinstance(gravity, (bool, int, float, np.bool_, np.floating, np.integer)):
        g = float(gravity)
    if not np.isfinite(g):
        raise ConfigurationError(f"gravity={gravity!r}: give True, False or a finite factor on the model's gravity")
    return g
