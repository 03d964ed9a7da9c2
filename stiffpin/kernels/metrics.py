"""Compiled kernels of a map's per-point metrics, for the points whose rank is surely 6.

The NumPy reference is :func:`stiffpin.stiffness.wrench_basis` (each chain's resisted wrenches,
Gram-Schmidt over its scaled passive columns), :func:`stiffpin.metrics.wrench_spaces` (their
rank) and :func:`stiffpin.maps.chunk.point_metrics` (the metrics). These kernels compute the
same numbers point by point in compiled loops, and decide only what they can decide as the
reference does:

- :func:`full_rank`: a point is taken here only where the reference's rank is surely 6: every
  chain's passive-column decision (the ratios of the serial lanes' column basis,
  :func:`stiffpin.kernels.serial.column_basis_lanes`, against GEOMETRIC_RTOL) is at least
  :data:`DECISION_MARGIN` away from the threshold, and the sum P of the chains' complement
  projectors (scaled units; its eigenvalues are the squared singular values the reference
  ranks) has det P / (tr P)^6 (<= lambda_min / lambda_max) above RANK_RTOL^2 times
  :data:`DECISION_MARGIN`. Every other point goes back to the reference.
- :func:`factor_from_stiffness`: a parallel robot's compliance factor H = D V diag(ev)^-1/2 from
  the eigen-decomposition of D K D (the reference's :func:`stiffpin.metrics.compliance_factor`
  on another orthonormal basis of R^6: H H^T, and so every metric, is the same); refused where
  the reference would clamp an eigenvalue (the smallest within :data:`DECISION_MARGIN` of
  eps times the largest, or not positive).
- :func:`rank6_metrics`: with rank 6 nothing is free, so the metrics of
  :func:`~stiffpin.maps.chunk.point_metrics` are: principal translational (rotational)
  stiffnesses 1 / sigma^2 over the singular values of H's translational (rotational) rows; the
  condition (s_max / s_min)^2 over the singular values of D^-1 H; the deflection H (H^T w).

Agreement with the reference is that of two backward-stable decompositions of one matrix: a
relative difference of about eps times the condition of the quantity (tests: 1e-12 on the zoo).
"""

from __future__ import annotations

import numpy as np

from stiffpin import kernels
from stiffpin import tolerances as tol
from stiffpin.kernels.dense import inline
from stiffpin.kernels.serial import LANES, column_basis_lanes
from stiffpin.tolerances import DECISION_MARGIN, GEOMETRIC_RTOL, RANK_RTOL

_EPS = tol.EPS
#: Largest condition of C = H H^T (or of a 3 x 3 block) whose eigenvalues give a metric; beyond
#: it the singular values of H do (eps times it, 2e-13, bounds the difference to the reference).
COND_LIMIT = 1e3
#: The metrics :func:`rank6_metrics` returns, in its columns' order.
COLUMNS = ("min_translational", "max_translational", "min_rotational", "max_rotational", "condition", "deflection", "rotation")


@kernels.jit
def _full_rank(J_q, starts, inv_scale, rank_rtol, margin):  # pragma: no cover - compiled
    n, _, width = J_q.shape
    out = np.zeros(n, dtype=np.bool_)
    lanes = min(LANES, max(n, 1))
    S = np.empty((width, 6, lanes))
    B, P = np.empty((6, 6, lanes)), np.empty((6, 6, lanes))
    v, w, lengths = np.empty((6, lanes)), np.empty((6, lanes)), np.empty((3, lanes))
    count = np.empty(lanes, dtype=np.int64)
    ratio = np.empty((max(width, 1), lanes))
    decided = np.empty(lanes, dtype=np.bool_)
    M = np.empty((6, 6))
    six = B.shape[1]  # read at run time: LLVM would unroll each lane loop 6 or 36 times (compile time)
    for start in range(0, n, lanes):
        nb = min(lanes, n - start)
        for c in range(width):
            for a in range(six):
                for b in range(nb):
                    S[c, a, b] = J_q[start + b, a, c]
        for a in range(six):
            for a2 in range(six):
                for b in range(nb):
                    P[a, a2, b] = 1.0 * (starts.size - 1) if a == a2 else 0.0
        for b in range(nb):
            decided[b] = True
        for chain in range(starts.size - 1):
            first, k = starts[chain], starts[chain + 1] - starts[chain]
            column_basis_lanes(S, first, k, inv_scale, nb, B, count, ratio, v, w, lengths)
            for c in range(k):
                for b in range(nb):
                    if GEOMETRIC_RTOL / margin < ratio[c, b] <= GEOMETRIC_RTOL * margin:
                        decided[b] = False  # too close to call: the reference decides
            # P -= B B^T: P is the sum of the chains' projectors I - B B^T on their resisted
            # wrenches (scaled units; the slots past a lane's count are zero).
            for p in range(min(k, six)):
                for a in range(six):
                    for a2 in range(six):
                        for b in range(nb):
                            P[a, a2, b] -= B[p, a, b] * B[p, a2, b]
        for b in range(nb):
            if not decided[b]:
                continue
            trace = 0.0
            for a in range(6):
                trace += P[a, a, b]
                for a2 in range(6):
                    M[a, a2] = P[a, a2, b]
            if not trace > 0.0:
                continue
            # det P from its eigenvalues (numba's LAPACK); one not positive: not surely full rank.
            ev = np.linalg.eigvalsh(M)
            positive = ev.min() > 0.0
            log_det = np.log(ev).sum() if positive else 0.0
            if positive and log_det - 6.0 * np.log(trace) > 2.0 * np.log(rank_rtol) + np.log(margin):
                out[start + b] = True
    return out


def full_rank(J_q: np.ndarray, starts: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Where the reference's rank (:func:`stiffpin.metrics.wrench_spaces` of the chains'
    :func:`stiffpin.stiffness.wrench_basis`) is surely 6, decided as the reference decides.

    Parameters
    ----------
    J_q: array, shape (N, 6, c) [m, 1]: the chains' passive columns side by side, world-aligned
        axes at the common reference point.
    starts: array of int, shape (chains + 1,): chain k's columns are ``starts[k]:starts[k+1]``.
    scale: array, shape (6,), D.

    Returns
    -------
    array of bool, shape (N,): True where the rank is 6 for sure; False where it is lower or
    too close to call (the reference decides those).
    """
    inv_scale = 1.0 / np.ascontiguousarray(scale, dtype=float)
    return _full_rank(np.ascontiguousarray(J_q, dtype=float), np.ascontiguousarray(starts, dtype=np.int64), inv_scale, RANK_RTOL,
                      DECISION_MARGIN)


@kernels.jit
def _factor_from_stiffness(K, scale, margin):  # pragma: no cover - compiled
    n = K.shape[0]
    H = np.zeros((n, 6, 6))
    ok = np.zeros(n, dtype=np.bool_)
    M = np.empty((6, 6))
    for i in range(n):
        finite = True
        for a in range(6):
            for b in range(6):
                M[a, b] = 0.5 * (K[i, a, b] + K[i, b, a]) * scale[a] * scale[b]
                if not np.isfinite(M[a, b]):
                    finite = False
        if not finite:
            continue
        ev, V = np.linalg.eigh(M)
        low, high = ev.min(), ev.max()
        if not low > margin * _EPS * high:
            continue  # the reference would clamp an eigenvalue: it decides
        for a in range(6):
            for j in range(6):
                H[i, a, j] = scale[a] * V[a, j] / np.sqrt(ev[j])
        ok[i] = True
    return H, ok


def factor_from_stiffness(K: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A compliance factor H of full-rank stiffness matrices: H H^T = K^-1.

    Parameters
    ----------
    K: array, shape (N, 6, 6) [N/m, N/rad, N·m/m, N·m/rad].
    scale: array, shape (6,), D.

    Returns
    -------
    H: array, shape (N, 6, 6) [m/sqrt(N), rad/sqrt(N·m)]; ok: array of bool, shape (N,),
    False where K is not finite or D K D's smallest eigenvalue is not clearly above eps times
    its largest (the reference clamps there; zero rows of H).
    """
    return _factor_from_stiffness(np.ascontiguousarray(K, dtype=float), np.ascontiguousarray(scale, dtype=float), DECISION_MARGIN)


@inline
def _block_values(H, C, first, cond_limit, A):  # pragma: no cover - compiled
    """Ascending 1 / sigma^2 over the singular values of H's rows first..first+2, from the 3 x 3
    block of C = H H^T where it is well conditioned, else from an SVD of those rows.
    """
    for a in range(3):
        for b in range(3):
            A[a, b] = C[first + a, first + b]
    ev = np.linalg.eigvalsh(A)
    low, high = ev.min(), ev.max()
    if low > 0.0 and high <= cond_limit * low:
        return 1.0 / high, 1.0 / low
    s = np.linalg.svd(np.ascontiguousarray(H[first : first + 3, :]), full_matrices=False)[1]
    return 1.0 / s[0] ** 2, 1.0 / s[2] ** 2


@kernels.jit
def _rank6_metrics(H, scale, wrench, with_wrench, cond_limit):  # pragma: no cover - compiled
    n, _, p = H.shape
    out = np.full((n, 7), np.nan)
    C = np.empty((6, 6))
    Cs = np.empty((6, 6))
    A = np.empty((3, 3))
    for i in range(n):
        Hi = H[i]
        for a in range(6):
            for b in range(a, 6):
                c = 0.0
                for j in range(p):
                    c += Hi[a, j] * Hi[b, j]
                C[a, b] = c
                C[b, a] = c
        for block in range(2):  # translational, rotational rows (a loop: numba compiles a literal first row once per value)
            out[i, 2 * block], out[i, 2 * block + 1] = _block_values(Hi, C, 3 * block, cond_limit, A)
        for a in range(6):
            for b in range(6):
                Cs[a, b] = C[a, b] / (scale[a] * scale[b])
        ev = np.linalg.eigvalsh(Cs)
        low, high = ev.min(), ev.max()
        if low > 0.0 and high <= cond_limit * low:
            out[i, 4] = high / low
        else:  # ill-conditioned: singular values, as the reference (D^-1 H's, squared ratio)
            Hs = np.empty((6, p))
            for a in range(6):
                for j in range(p):
                    Hs[a, j] = Hi[a, j] / scale[a]
            s = np.linalg.svd(Hs, full_matrices=False)[1]
            out[i, 4] = (s[0] / s[5]) ** 2 if s[5] > 0.0 else np.inf
        if with_wrench:
            t0 = 0.0
            t1 = 0.0
            for a in range(6):
                c = 0.0
                for b in range(6):
                    c += C[a, b] * wrench[b]
                if a < 3:
                    t0 += c * c
                else:
                    t1 += c * c
            out[i, 5] = np.sqrt(t0)
            out[i, 6] = np.sqrt(t1)
    return out


def rank6_metrics(H: np.ndarray, scale: np.ndarray, wrench: np.ndarray | None = None) -> dict:
    """The metrics of :func:`stiffpin.maps.chunk.point_metrics` at points of rank 6.

    Condition numbers and principal compliances come from the eigenvalues of C = H H^T (and of
    its blocks) where their condition is at most :data:`COND_LIMIT` (there the difference to the
    reference's singular values, about eps times that condition, stays under 1e-12), from
    singular values of H otherwise, as the reference computes them.

    Parameters
    ----------
    H: array, shape (N, 6, p): compliance factors, H H^T = K^-1 (a serial chain's J_theta L,
        or :func:`factor_from_stiffness`).
    scale: array, shape (6,), D.
    wrench: array, shape (6,) [N, N·m], or None (no deflection, rotation).

    Returns
    -------
    {name: array (N,)} over :data:`COLUMNS` (without ``deflection`` and ``rotation`` when no
    wrench is given) and ``rank`` (6).
    """
    H = np.ascontiguousarray(H, dtype=float)
    with_wrench = wrench is not None
    w = np.zeros(6) if wrench is None else np.ascontiguousarray(wrench, dtype=float)
    values = _rank6_metrics(H, np.ascontiguousarray(scale, dtype=float), w, with_wrench, COND_LIMIT)
    out = {name: values[:, k] for k, name in enumerate(COLUMNS) if with_wrench or k < 5}
    out["rank"] = np.full(H.shape[0], 6.0)
    return out


def warm_up() -> None:
    """Compile (or load from the cache) this module's kernels on tiny inputs."""
    if not kernels.available():
        return
    scale = np.array([0.5, 0.5, 0.5, 1.0, 1.0, 1.0])
    J_q = np.zeros((1, 6, 1))
    J_q[0, 0, 0] = 1.0
    full_rank(J_q, np.array([0, 1, 1]), scale)
    H, _ = factor_from_stiffness(np.eye(6)[None], scale)
    rank6_metrics(H, scale, np.ones(6))
    rank6_metrics(np.ones((1, 6, 7)), scale, None)


__all__ = ["COLUMNS", "COND_LIMIT", "DECISION_MARGIN", "factor_from_stiffness", "full_rank", "rank6_metrics", "warm_up"]
