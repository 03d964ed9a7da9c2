"""The serial chain's stiffness, compiled: the ``auto`` method of :mod:`stiffpin.methods` in lanes.

One path: configurations side by side, :data:`LANES` at a time (a single configuration is one
lane), batch last in memory so the compiler vectorises the innermost loop. Per lane, what
:func:`stiffpin.methods.auto` does with NumPy across the batch, with the thresholds of
:mod:`stiffpin.tolerances`:

1. the rigid-twist screen of :func:`stiffpin.metrics.surely_spanning` (springs and passive
   joints, scaled unit columns: 5^5 det G / (tr G)^6 > RIGID_RTOL^2 proves the span is full);
2. C0 = (J_theta C_theta) J_theta^T over C_theta's blocks only, as
   :func:`stiffpin.stiffness.spring_compliance` forms it (eq. (2)'s spring compliance);
3. its Cholesky factor and smallest relative pivot (:func:`stiffpin.kernels.dense.cholesky_lanes`),
   then K_C^0 = L0^-T L0^-1;
4. the column basis of the scaled passive columns, :func:`column_basis_lanes` (the decisions of
   :func:`stiffpin.stiffness.column_basis`: redundant at or below GEOMETRIC_RTOL of its length;
   nearly redundant below NEAR_DEPENDENT_RTOL), which the map's rank screen
   (:mod:`stiffpin.kernels.metrics`) takes too;
5. eq. (7) on each basis direction (:func:`stiffpin.stiffness.reduce_passive`), then the
   symmetric part.

A configuration where the screen cannot prove the span full, where K_C^0 is ill-conditioned
(relative pivot at or below ACCURATE_BELOW_PIVOT) or where a passive column is nearly redundant
gets status :data:`HANDED_BACK`: the NumPy reference decides it (the null-space form, or the
error naming the rigid twists), so the two backends never disagree on a decision.

Every kernel has one signature (C-contiguous float64 arrays, int64 indices): the callers here
make their arrays so, which keeps the cold compile to one variant of each. The loops over a
twist's six rows read their bound at run time (``six``, an array's extent): with the constant 6,
LLVM unrolls each nest that holds a loop over the lanes before it vectorises it (the screen's
21-entry triangle, the basis's projections, each a vectorised loop with its checks), which made
this module and the map's rank screen about 40 % more machine code to optimise and emit, for
no measured speed (long chains of 5-50 passive joints within 3 %). The row loops inside one
lane's scalar work, and the zeroing of the basis (a memset), keep the constant.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from stiffpin import tolerances as tol
from stiffpin.kernels import helper, jit
from stiffpin.kernels.dense import cholesky_lanes

#: The configuration is done: eq. (7) on K_C^0.
DONE = 0
#: The NumPy reference must decide this configuration.
HANDED_BACK = 1
#: Configurations computed side by side in :func:`_batch`: the innermost loop of every step runs
#: over them, contiguous in memory, so the compiler vectorises it (4 doubles per instruction).
LANES = 64

_TINY = tol.TINY
_RIGID2 = tol.RIGID_RTOL**2
_GEOMETRIC_RTOL = tol.GEOMETRIC_RTOL
_NEAR_DEPENDENT_RTOL = tol.NEAR_DEPENDENT_RTOL
_ACCURATE_BELOW_PIVOT = tol.ACCURATE_BELOW_PIVOT
_PROBE_ROTATION_TOLERANCE = tol.PROBE_ROTATION_TOLERANCE


@helper
def _lengths(V, out, nb):
    """out[b] = |V[:, b]| for the first nb lanes of V (6, lanes)."""
    for b in range(nb):
        out[b] = 0.0
    for r in range(V.shape[0]):
        for b in range(nb):
            out[b] += V[r, b] * V[r, b]
    for b in range(nb):
        out[b] = math.sqrt(out[b])


@helper
def column_basis_lanes(S, first, k, inv_scale, nb, B, count, ratio, v, w, lengths):
    """The column basis of :func:`stiffpin.stiffness.column_basis`, lane by lane: Gram-Schmidt over
    the columns S[first .. first + k - 1] (each (6, lanes), scaled by ``inv_scale`` (6,)) in order,
    for the first nb lanes. One projection decides (a column joins where its part orthogonal to
    the basis so far is longer than GEOMETRIC_RTOL times its own length, while the basis has a
    free slot), a second one refines the columns that join.

    Into B (6, 6, lanes): slot p's unit direction B[p, :, b], the slots filled in the order of the
    independent columns, zero past count (lanes,), each lane's number of them; ratio (k, lanes):
    each column's orthogonal part relative to its length after one projection (0 for a zero
    column, and for the columns past the point where every lane's basis is complete), the data
    the callers decide on. v, w (6, lanes) and lengths (3, lanes): work space.
    """
    six = B.shape[1]
    for p in range(6):
        for r in range(6):
            for b in range(nb):
                B[p, r, b] = 0.0
    for b in range(nb):
        count[b] = 0
    for c in range(k):
        full = True
        for b in range(nb):
            full = full and count[b] == 6
        if full:  # every lane's basis is complete: the remaining columns are redundant
            for rest in range(c, k):
                for b in range(nb):
                    ratio[rest, b] = 0.0
            break
        for r in range(six):
            for b in range(nb):
                v[r, b] = S[first + c, r, b] * inv_scale[r]
        _lengths(v, lengths[0], nb)  # the column's length
        filled = 0  # the slots some lane has filled (the others are zero in every lane)
        for b in range(nb):
            filled = max(filled, count[b])
        for sweep in range(2 if c else 1):
            for p in range(filled):
                for b in range(nb):
                    w[0, b] = 0.0
                for r in range(six):
                    for b in range(nb):
                        w[0, b] += B[p, r, b] * v[r, b]
                for r in range(six):
                    for b in range(nb):
                        v[r, b] -= w[0, b] * B[p, r, b]
            _lengths(v, lengths[2], nb)
            if sweep == 0:
                for b in range(nb):
                    norm = lengths[2, b]
                    ratio[c, b] = norm / max(lengths[0, b], _TINY)
                    lengths[1, b] = 1.0 if norm > _GEOMETRIC_RTOL * lengths[0, b] and count[b] < 6 else 0.0  # joins the basis
        for b in range(nb):
            if lengths[1, b] > 0.0:
                f = 1.0 / lengths[2, b]
                for r in range(6):
                    B[count[b], r, b] = v[r, b] * f
                count[b] += 1


@jit
def _screen_lanes(G, L, rel, v3, ok, nb, columns, total):
    """The determinant bound on the accumulated G (lower triangle, mirrored here), lane by lane.

    G holds ``columns`` of the ``total`` columns. Over all columns 5^5 det G / (tr G)^6 > RIGID_RTOL^2
    (:func:`stiffpin.metrics.surely_spanning`); over the first columns only (``columns`` < ``total``:
    partial) 5^5 det G / (tr G)^5 > RIGID_RTOL^2 total, sufficient
    too: lambda_min of the whole G is at least the part's, which is at least 5^5 det / (tr)^5, and its
    lambda_max is at most its trace, ``total`` unit columns at most. No logarithms: G is a sum of
    unit rank-one terms, tr G is in [1, total], neither side under- or overflows.

    Returns, when partial, whether every lane passes (``ok`` untouched); otherwise the full
    bound's failures clear ``ok``. (A count, not a flag: numba compiles a literal True and False
    as two variants.)
    """
    partial = columns < total
    for i in range(G.shape[0]):
        for j in range(i):
            for b in range(nb):
                G[j, i, b] = G[i, j, b]
    cholesky_lanes(G, L, rel, v3[2], nb)
    every = True
    for b in range(nb):
        trace = G[0, 0, b] + G[1, 1, b] + G[2, 2, b] + G[3, 3, b] + G[4, 4, b] + G[5, 5, b]
        det = 3125.0  # 5^5 (metrics.surely_spanning's bound)
        for i in range(6):
            det *= L[i, i, b] * L[i, i, b]
        t2 = trace * trace
        if partial:
            if not (rel[b] > 0.0 and det > _RIGID2 * total * (t2 * t2 * trace)):
                every = False
        elif not (rel[b] > 0.0 and det > _RIGID2 * (t2 * t2 * t2)):
            ok[b] = False
    return every


@functools.partial(jit, inline="always")
def probe_point(W, probe, p):
    """The origin p (3,) of a probe at the identity from its WORLD columns W[:, probe]: their
    angular parts are the frame's axes R e_c and their linear parts p x R e_c, i.e. [p]x R, so
    [p]x = V R^T (its skew part, averaged). Returns whether R is a rotation (to
    :data:`stiffpin.tolerances.PROBE_ROTATION_TOLERANCE`), without which p is not read.
    """
    for a in range(3):
        for b in range(a, 3):
            d = -1.0 if a == b else 0.0
            for c in range(3):
                d += W[3 + c, probe[a]] * W[3 + c, probe[b]]
            if not abs(d) <= _PROBE_ROTATION_TOLERANCE:
                return False
    for a, b, k in ((2, 1, 0), (0, 2, 1), (1, 0, 2)):
        s_ab = 0.0
        s_ba = 0.0
        for c in range(3):
            s_ab += W[a, probe[c]] * W[3 + b, probe[c]]
            s_ba += W[b, probe[c]] * W[3 + a, probe[c]]
        p[k] = 0.5 * (s_ab - s_ba)
    return True


@jit
def _batch(J, Jq, columns, probe, Ct, block_start, block_stop, inv_scale, screen_order, screen_first, K, status):
    """The stiffness of a batch, :data:`LANES` configurations at a time, into K (N, 6, 6).

    ``columns``: the spring then the passive columns of J (N, 6, nv) to gather, an index past
    nv naming column index - nv of Jq (N, 6, n_q) (J_theta and J_q given apart). With ``probe``
    (3 column indices; else empty) J holds WORLD joint Jacobians of the chain with a probe at its
    frame (:attr:`stiffpin.chain.Chain.probe`): each column is moved to the frame's origin p
    (v + w x p, world-aligned: what LOCAL_WORLD_ALIGNED gives), p read from the probe's columns
    (those whose axes are not a rotation are handed back: :func:`probe_point`). The chain's
    layout (:attr:`ChainKernel.chain`: C_theta (m, m); block_start, block_stop (m,), column c's
    block being rows block_start[c] .. block_stop[c] - 1; the inverse scale (6,); screen_order
    (m + n_q,), screen_first) one argument each: numba types plain arrays faster than a tuple.

    The lanes' steps are written here, not in a helper inlined into this kernel: numba copies an
    inlined function's IR block by block, each copy with all its variables, and that copy of the
    lanes took 0.8 s of the chain kernels' compile.
    """
    n, nv, width = J.shape[0], J.shape[2], columns.size
    lanes = min(LANES, max(n, 1))
    S = np.zeros((width, 6, lanes))
    P = np.zeros((3, lanes))
    rotation = np.ones(lanes, dtype=np.bool_)
    m = block_start.size
    n_q = width - m
    six = S.shape[1]  # 6, read at run time: the lane loops' nests are not unrolled (compile time)
    G, L, Linv, K0 = np.empty((6, 6, lanes)), np.empty((6, 6, lanes)), np.zeros((6, 6, lanes)), np.empty((6, 6, lanes))
    Bq = np.empty((6, 6, lanes))
    v1, v2, v3 = np.empty((6, lanes)), np.empty((6, lanes)), np.empty((3, lanes))
    rel = np.empty(lanes)
    ok = np.empty(lanes, dtype=np.bool_)
    count = np.empty(lanes, dtype=np.int64)
    ratio = np.empty((n_q, lanes))
    flat = 6 * lanes  # a column of S, rows and lanes in one loop (lanes past nb: unused)
    v1_flat = v1.reshape(flat)
    for start in range(0, n, lanes):
        nb = min(lanes, n - start)
        if probe.size:
            for b in range(nb):
                rotation[b] = probe_point(J[start + b], probe, P[:, b])
                if not rotation[b]:
                    P[:, b] = 0.0
        for r in range(6):
            for k in range(width):
                col = columns[k]
                if col < nv:
                    for b in range(nb):
                        S[k, r, b] = J[start + b, r, col]
                else:
                    for b in range(nb):
                        S[k, r, b] = Jq[start + b, r, col - nv]
        if probe.size:
            # v + w x p, row r: w[r+1] p[r+2] - w[r+2] p[r+1] (indices mod 3).
            for r in range(3):
                r1, r2 = (r + 1) % 3, (r + 2) % 3
                for k in range(width):
                    for b in range(nb):
                        S[k, r, b] += S[k, 3 + r1, b] * P[r2, b] - S[k, 3 + r2, b] * P[r1, b]
        # The lanes' items start .. start + nb - 1: S (m + n_q, 6, lanes) holds their J_theta then
        # J_q columns, gathered batch last. The passive basis fills its six slots in the order of
        # the independent columns, as stiffpin.stiffness.column_basis does.
        for b in range(nb):
            ok[b] = m + n_q >= 6
        # 1. The rigid-twist screen: G = sum of the scaled unit columns' outer products, in
        # screen_order (a link spring's six columns first: they span every twist by themselves);
        # after the first screen_first columns the partial bound is tried, and where it holds for
        # every lane the other columns are not needed.
        for i in range(six):
            for j in range(i + 1):
                for b in range(nb):
                    G[i, j, b] = 0.0
        total = m + n_q
        for step in range(total):
            if step == screen_first and step < total:
                if _screen_lanes(G, L, rel, v3, ok, nb, step, total):
                    break
            c = screen_order[step]
            for b in range(nb):
                v3[0, b] = 0.0
            for r in range(six):
                for b in range(nb):
                    x = S[c, r, b] * inv_scale[r]
                    v1[r, b] = x
                    v3[0, b] += x * x
            for b in range(nb):
                v3[1, b] = 1.0 / v3[0, b] if v3[0, b] > 0.0 else 0.0
            for i in range(six):
                for j in range(i + 1):
                    for b in range(nb):
                        G[i, j, b] += v1[i, b] * v1[j, b] * v3[1, b]
            if step == total - 1:
                _screen_lanes(G, L, rel, v3, ok, nb, total, total)
        # 2. C0 = (J_theta C_theta) J_theta^T, as the reference forms it (C_theta's blocks only),
        # its lower triangle (the upper one equal to it up to round-off, which the reference averages).
        for i in range(six):
            for j in range(i + 1):
                for b in range(nb):
                    G[i, j, b] = 0.0
        for c in range(m):
            for x in range(flat):
                v1_flat[x] = 0.0
            for k in range(block_start[c], block_stop[c]):
                f = Ct[k, c]
                column = S[k].reshape(flat)
                for x in range(flat):
                    v1_flat[x] += column[x] * f
            for i in range(six):
                for j in range(i + 1):
                    for b in range(nb):
                        G[i, j, b] += v1[i, b] * S[c, j, b]
        for i in range(six):
            for j in range(i):
                for b in range(nb):
                    G[j, i, b] = G[i, j, b]
        # 3. Its factor, relative pivot, and K0 = L^-T L^-1.
        cholesky_lanes(G, L, rel, v3[2], nb)
        for b in range(nb):
            if not rel[b] > _ACCURATE_BELOW_PIVOT:
                ok[b] = False
        acc = v3[0]
        for j in range(six):
            for b in range(nb):
                Linv[j, j, b] = 1.0 / L[j, j, b]
            for i in range(j + 1, six):
                for b in range(nb):
                    acc[b] = 0.0
                for k in range(j, i):
                    for b in range(nb):
                        acc[b] += L[i, k, b] * Linv[k, j, b]
                for b in range(nb):
                    Linv[i, j, b] = -acc[b] / L[i, i, b]
        for i in range(six):
            for j in range(i + 1):
                for b in range(nb):
                    acc[b] = 0.0
                for k in range(i, six):
                    for b in range(nb):
                        acc[b] += Linv[k, i, b] * Linv[k, j, b]
                for b in range(nb):
                    K0[i, j, b] = acc[b]
                    K0[j, i, b] = acc[b]
        # 4. The column basis of the scaled passive columns; a nearly redundant one hands the lane back.
        column_basis_lanes(S, m, n_q, inv_scale, nb, Bq, count, ratio, v1, v2, v3)
        for c in range(n_q):
            for b in range(nb):
                if ratio[c, b] > _GEOMETRIC_RTOL and ratio[c, b] < _NEAR_DEPENDENT_RTOL:
                    ok[b] = False
        # 5. Eq. (7) on each basis direction, unscaled back to a twist.
        for c in range(min(n_q, six)):
            for r in range(six):
                for b in range(nb):
                    v1[r, b] = Bq[c, r, b] / inv_scale[r]
            for b in range(nb):
                v3[0, b] = 0.0
            for i in range(six):
                for b in range(nb):
                    v2[i, b] = 0.0
                for j in range(six):
                    for b in range(nb):
                        v2[i, b] += K0[i, j, b] * v1[j, b]
                for b in range(nb):
                    v3[0, b] += v1[i, b] * v2[i, b]
            for b in range(nb):
                v3[1, b] = 1.0 / v3[0, b] if v3[0, b] > 0.0 else 0.0
            for i in range(six):
                for j in range(six):
                    for b in range(nb):
                        K0[i, j, b] -= v2[i, b] * v3[1, b] * v2[j, b]
        for b in range(nb):
            status[start + b] = DONE if ok[b] else HANDED_BACK
            for i in range(six):
                for j in range(six):
                    K[start + b, i, j] = 0.5 * (K0[i, j, b] + K0[j, i, b])
        if probe.size:
            for b in range(nb):
                if not rotation[b]:
                    status[start + b] = HANDED_BACK


_NO_PROBE = np.zeros(0, dtype=np.int64)


def blocks(C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each column c of a block-diagonal matrix, the rows start .. stop - 1 of its block."""
    m = C.shape[0]
    start, stop = np.empty(m, dtype=np.int64), np.empty(m, dtype=np.int64)
    for c in range(m):
        rows = np.flatnonzero(C[:, c])
        start[c] = min(c, int(rows[0])) if rows.size else c
        stop[c] = max(c + 1, int(rows[-1]) + 1) if rows.size else c + 1
    return start, stop


def _c(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


class ChainKernel:
    """The compiled ``auto`` of one chain: its spring compliance and column layout, ready for numba."""

    #: No probe: ``J`` holds frame Jacobians.
    no_probe = _NO_PROBE

    def __init__(self, chain):
        compliance = _c(chain.C_theta)
        theta_cols = np.asarray(chain.theta_cols, dtype=np.int64)
        q_cols = np.asarray(chain.q_cols, dtype=np.int64)
        m = theta_cols.size
        #: The spring then the passive columns of the chain model's Jacobian.
        self.columns = np.concatenate([theta_cols, q_cols])
        # The screen's column order: the first link spring's six columns, then the others; its
        # partial bound after those six (a 6-D spring spans every twist on its own).
        link = [k for k, c in enumerate(chain.coordinates) if c.kind == "link"][:6]
        rest = [k for k in range(m + q_cols.size) if k not in link]
        screen_order = np.array(link + rest, dtype=np.int64)
        screen_first = len(link) if len(link) == 6 else len(screen_order)
        self.chain = (compliance, *blocks(compliance), _c(chain.inverse_scale), screen_order, screen_first)
        self._no_columns = np.zeros((0, 6, 0))  # Jq where J holds every column

    def stiffness(self, J: np.ndarray, probe: np.ndarray = _NO_PROBE, out: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """K (N, 6, 6) (into ``out`` where given and C-ordered) and status (N,) from the chain
        model's frame Jacobians J (N, 6, nv), or, with ``probe`` (its three columns), from WORLD
        joint Jacobians J (N, 6, nv + 3) of the chain with a probe at its frame.
        """
        return self._run(_c(J), self._no_columns, self.columns, probe, out)

    def from_split(self, J_theta: np.ndarray, J_q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """K (N, 6, 6) and status (N,) from J_theta (N, 6, m) and J_q (N, 6, n_q)."""
        m, n_q = J_theta.shape[2], J_q.shape[2]
        columns = np.arange(m + n_q, dtype=np.int64)  # J_q's columns past J_theta's
        return self._run(_c(J_theta), _c(J_q), columns, _NO_PROBE, None)

    def _run(self, J, Jq, columns, probe, out):
        n = J.shape[0]
        direct = out is not None and out.flags.c_contiguous and out.dtype == float
        K = out if direct else np.empty((n, 6, 6))
        status = np.empty(n, dtype=np.int8)
        _batch(J, Jq, columns, probe, *self.chain, K, status)
        if out is not None and not direct:
            out[...] = K
            K = out
        return K, status


def warm_up() -> None:
    """Compile (or load) the kernels of this module on a tiny chain: the one signature."""
    from types import SimpleNamespace

    J = np.zeros((1, 6, 10))
    J[0, :, :6] = np.eye(6)
    J[0, 0, 6] = 1.0
    J[0, 3:, 7:] = np.eye(3)
    chain = SimpleNamespace(C_theta=np.eye(6), theta_cols=np.arange(6), q_cols=np.array([6]), inverse_scale=np.ones(6),
                            coordinates=[SimpleNamespace(kind="link")] * 6)
    ChainKernel(chain).stiffness(J, np.arange(7, 10, dtype=np.int64))
