"""The serial chain's stiffness, compiled: the ``auto`` method of :mod:`stiffpin.methods`.

Per configuration, in one compiled loop over the batch, what :func:`stiffpin.methods.auto` does
with NumPy across it:

1. the rigid-twist screen of :func:`stiffpin.metrics.surely_spanning` (springs and passive
   joints, scaled unit columns: det G / (tr G)^6 > RIGID_RTOL^2 proves the span is full);
2. C0 = (J_theta C_theta) J_theta^T over C_theta's blocks only, symmetrised, as
   :func:`stiffpin.stiffness.spring_compliance` forms it (eq. (2)'s spring compliance);
3. its Cholesky factor and smallest relative pivot (:func:`stiffpin.batched.cholesky_factor`),
   then K_C^0 = L0^-T L0^-1;
4. Gram-Schmidt over the scaled passive columns with the decisions of
   :func:`stiffpin.stiffness.column_basis` (a column is redundant at or below GEOMETRIC_RTOL of
   its length, nearly redundant below NEAR_DEPENDENT_RTOL), re-orthogonalised;
5. eq. (7) on each basis direction (:func:`stiffpin.stiffness.reduce_passive`), then the
   symmetric part.

A configuration where the screen cannot prove the span full, where K_C^0 is ill-conditioned
(relative pivot at or below ACCURATE_BELOW_PIVOT) or where a passive column is nearly redundant
gets status :data:`HANDED_BACK`: the NumPy reference decides it (the null-space form, or the
error naming the rigid twists), so the two paths never disagree on a decision.
"""

from __future__ import annotations

import math

import numpy as np

from stiffpin import methods, metrics
from stiffpin import stiffness as sm
from stiffpin.kernels import jit

#: The configuration is done: eq. (7) on K_C^0.
DONE = 0
#: The NumPy reference must decide this configuration.
HANDED_BACK = 1

_TINY = float(np.finfo(float).tiny)
_RIGID2 = metrics.RIGID_RTOL**2
_GEOMETRIC_RTOL = sm.GEOMETRIC_RTOL
ACCURATE_BELOW_PIVOT = methods.ACCURATE_BELOW_PIVOT
NEAR_DEPENDENT_RTOL = methods.NEAR_DEPENDENT_RTOL


@jit
def _cholesky6(A, L):
    """Cholesky factor of the 6x6 symmetric A into L (lower); returns the smallest relative
    pivot d_j / A_jj (non-positive: not positive definite, L then meaningless).
    """
    relative = np.inf
    for j in range(6):
        # Each dot product first, then one subtraction: batched.cholesky_factor's rounding.
        d = 0.0
        for k in range(j):
            d += L[j, k] * L[j, k]
        d = A[j, j] - d
        a = A[j, j]
        if a > 0.0:
            r = d / a
        else:
            r = -np.inf
        if r < relative:
            relative = r
        if d <= 0.0:
            return relative
        root = math.sqrt(d)
        L[j, j] = root
        for i in range(j + 1, 6):
            s = 0.0
            for k in range(j):
                s += L[i, k] * L[j, k]
            L[i, j] = (A[i, j] - s) / root
        for i in range(j):
            L[i, j] = 0.0
    return relative


@jit
def _screen_test(G, L, k_total, partial):
    """The determinant bound on the accumulated G (lower triangle filled): over all columns
    det G / (tr G)^6 > RIGID_RTOL^2 (:func:`stiffpin.metrics.surely_spanning`); over the first
    columns only (``partial``) det G / (tr G)^5 > RIGID_RTOL^2 k_total, which is sufficient too:
    lambda_min of the whole G is at least the part's, which is at least det / (tr)^5, and its
    lambda_max is at most its trace, k_total unit columns at most. No logarithms: G is a sum of
    unit rank-one terms, tr G is in [1, k_total], neither side under- or overflows.
    """
    trace = 0.0
    for i in range(6):
        trace += G[i, i]
        for j in range(i):
            G[j, i] = G[i, j]
    if _cholesky6(G, L) <= 0.0:
        return False
    det = 1.0
    for i in range(6):
        det *= L[i, i] * L[i, i]
    t2 = trace * trace
    if partial:
        return det > _RIGID2 * k_total * (t2 * t2 * trace)
    return det > _RIGID2 * (t2 * t2 * t2)


@jit
def _surely_spanning(n, Jt, Jq, inv_scale, G, L, s):
    """:func:`stiffpin.metrics.surely_spanning` for one configuration's columns (s: scratch (6,)).

    With more than six passive columns the bound is first tried on the springs and the first
    six passive columns (:func:`_screen_test`), so a long chain's redundant joints cost nothing
    here when those already span.
    """
    m, n_q = Jt.shape[2], Jq.shape[2]
    if m + n_q < 6:
        return False
    for i in range(6):
        for j in range(6):
            G[i, j] = 0.0
    first = m + min(n_q, 6)
    for c in range(m + n_q):
        if c == first and _screen_test(G, L, m + n_q, True):
            return True
        n2 = 0.0
        if c < m:
            for r in range(6):
                v = Jt[n, r, c] * inv_scale[r]
                s[r] = v
                n2 += v * v
        else:
            for r in range(6):
                v = Jq[n, r, c - m] * inv_scale[r]
                s[r] = v
                n2 += v * v
        if n2 > 0.0:
            w = 1.0 / n2
            for i in range(6):
                si = s[i] * w
                for j in range(i + 1):
                    G[i, j] += si * s[j]
    return _screen_test(G, L, m + n_q, False)


@jit
def _norm(v):
    s = 0.0
    for r in range(6):
        s += v[r] * v[r]
    return math.sqrt(s)


@jit
def _project_out(B, count, col):
    """Subtract from col its components along the orthonormal rows B[:count]."""
    for b in range(count):
        dot = 0.0
        for r in range(6):
            dot += B[b, r] * col[r]
        for r in range(6):
            col[r] -= dot * B[b, r]


@jit
def _one(n, Jt, Jq, Ct, block_start, block_stop, inv_scale, K, G, L0, Linv, B, w, col, t, u):
    """Eq. (7) on K_C^0 for one configuration into K (6, 6); returns DONE or HANDED_BACK.

    Item n of Jt (N, 6, m), Jq (N, 6, n_q) into K (N, 6, 6); Ct (m, m) C_theta, block
    diagonal: column c's block is rows block_start[c] .. block_stop[c] - 1; G, L0, Linv, B
    (6, 6) and w, col, t, u (6,): scratch. Whole arrays and explicit indices, no slices: a
    slice is a reference count taken and dropped, which costs more than this arithmetic.
    """
    if not _surely_spanning(n, Jt, Jq, inv_scale, G, L0, w):
        return HANDED_BACK
    m, n_q = Jt.shape[2], Jq.shape[2]
    # C0 = (J_theta C_theta) J_theta^T, as the reference forms it (C_theta's blocks only),
    # then its symmetric part.
    for i in range(6):
        for j in range(6):
            G[i, j] = 0.0
    for c in range(m):
        for r in range(6):
            acc = 0.0
            for k in range(block_start[c], block_stop[c]):
                acc += Jt[n, r, k] * Ct[k, c]
            w[r] = acc
        for i in range(6):
            wi = w[i]
            for j in range(6):
                G[i, j] += wi * Jt[n, j, c]
    for i in range(6):
        for j in range(i):
            x = 0.5 * (G[i, j] + G[j, i])
            G[i, j] = x
            G[j, i] = x
    if not _cholesky6(G, L0) > ACCURATE_BELOW_PIVOT:
        return HANDED_BACK
    # K0 = L0^-T L0^-1 (forward substitution for L0^-1, lower triangular).
    for j in range(6):
        for i in range(6):
            Linv[i, j] = 0.0
        Linv[j, j] = 1.0 / L0[j, j]
        for i in range(j + 1, 6):
            s = 0.0
            for k in range(j, i):
                s += L0[i, k] * Linv[k, j]
            Linv[i, j] = -s / L0[i, i]
    for i in range(6):
        for j in range(i + 1):
            s = 0.0
            for k in range(i, 6):
                s += Linv[k, i] * Linv[k, j]
            K[n, i, j] = s
            K[n, j, i] = s
    # Gram-Schmidt over the scaled passive columns (stiffness.column_basis's decisions).
    count = 0
    for c in range(n_q):
        if count == 6:
            break  # the basis is complete: every remaining column is redundant
        norm0 = 0.0
        for r in range(6):
            col[r] = Jq[n, r, c] * inv_scale[r]
            norm0 += col[r] * col[r]
        norm0 = math.sqrt(norm0)
        _project_out(B, count, col)
        norm = _norm(col)
        ratio = norm / max(norm0, _TINY)
        if ratio > _GEOMETRIC_RTOL and ratio < NEAR_DEPENDENT_RTOL:
            return HANDED_BACK  # nearly redundant: the problem itself is ill-conditioned
        if not norm > _GEOMETRIC_RTOL * norm0:
            continue  # redundant: its motion is free already
        if count:
            _project_out(B, count, col)  # re-orthogonalised, as column_basis does
            norm = _norm(col)
        for r in range(6):
            B[count, r] = col[r] / norm
        count += 1
    # Eq. (7) on each direction, unscaled back to a twist: K -= u u^T / mu, u = K t.
    for b in range(count):
        for r in range(6):
            t[r] = B[b, r] / inv_scale[r]
        mu = 0.0
        for i in range(6):
            acc = 0.0
            for j in range(6):
                acc += K[n, i, j] * t[j]
            u[i] = acc
            mu += t[i] * acc
        if mu > 0.0:
            for i in range(6):
                ui = u[i] / mu
                for j in range(6):
                    K[n, i, j] -= ui * u[j]
    for i in range(6):
        for j in range(i):
            s = 0.5 * (K[n, i, j] + K[n, j, i])
            K[n, i, j] = s
            K[n, j, i] = s
    return DONE


@jit
def _batch_split(Jt, Jq, Ct, block_start, block_stop, inv_scale, K, status):
    G, L0, Linv, B = np.empty((6, 6)), np.empty((6, 6)), np.empty((6, 6)), np.empty((6, 6))
    w, col, t, u = np.empty(6), np.empty(6), np.empty(6), np.empty(6)
    for n in range(Jt.shape[0]):
        status[n] = _one(n, Jt, Jq, Ct, block_start, block_stop, inv_scale, K, G, L0, Linv, B, w, col, t, u)


@jit
def _batch_full(J, theta_cols, q_cols, probe, Ct, block_start, block_stop, inv_scale, K, status):
    """One configuration at a time from the full Jacobians J (N, 6, nv), or (``probe``: 3 column
    indices, else empty) from WORLD joint Jacobians with a probe at the frame, as
    :func:`_batch_lanes`.
    """
    G, L0, Linv, B = np.empty((6, 6)), np.empty((6, 6)), np.empty((6, 6)), np.empty((6, 6))
    w, col, t, u = np.empty(6), np.empty(6), np.empty(6), np.empty(6)
    Jt = np.empty((1, 6, theta_cols.size))
    Jq = np.empty((1, 6, q_cols.size))
    Kn = np.empty((1, 6, 6))
    p = np.empty(3)
    for n in range(J.shape[0]):
        if probe.size and not probe_point(J[n], probe, p):
            status[n] = HANDED_BACK
            continue
        for r in range(6):
            for k in range(theta_cols.size):
                Jt[0, r, k] = J[n, r, theta_cols[k]]
            for k in range(q_cols.size):
                Jq[0, r, k] = J[n, r, q_cols[k]]
        if probe.size:
            # v + w x p, row r: w[r+1] p[r+2] - w[r+2] p[r+1] (indices mod 3).
            for r in range(3):
                r1, r2 = (r + 1) % 3, (r + 2) % 3
                for k in range(theta_cols.size):
                    Jt[0, r, k] += Jt[0, 3 + r1, k] * p[r2] - Jt[0, 3 + r2, k] * p[r1]
                for k in range(q_cols.size):
                    Jq[0, r, k] += Jq[0, 3 + r1, k] * p[r2] - Jq[0, 3 + r2, k] * p[r1]
        status[n] = _one(0, Jt, Jq, Ct, block_start, block_stop, inv_scale, Kn, G, L0, Linv, B, w, col, t, u)
        for i in range(6):
            for j in range(6):
                K[n, i, j] = Kn[0, i, j]


#: Configurations computed side by side in :func:`_lanes`: the innermost loop of every step runs
#: over them, contiguous in memory, so the compiler vectorises it (4 doubles per instruction).
LANES = 64


@jit
def _lane_dots(L, i, j, d, nb):
    """d[b] = sum over k < j of L[i, k, b] L[j, k, b], for the first nb lanes."""
    for b in range(nb):
        d[b] = 0.0
    for k in range(j):
        for b in range(nb):
            d[b] += L[i, k, b] * L[j, k, b]


@jit
def _cholesky_lanes(A, L, relative, d, nb):
    """:func:`_cholesky6` for nb matrices A[:, :, b] side by side (batch last; d: scratch (LANES,))."""
    for b in range(nb):
        relative[b] = np.inf
    for j in range(6):
        # Each dot product first, then one subtraction: batched.cholesky_factor's rounding.
        _lane_dots(L, j, j, d, nb)
        for b in range(nb):
            d[b] = A[j, j, b] - d[b]
        for b in range(nb):
            a = A[j, j, b]
            r = d[b] / a if a > 0.0 else -np.inf
            relative[b] = min(relative[b], r)
            L[j, j, b] = math.sqrt(d[b]) if d[b] > 0.0 else 1.0
        for i in range(j + 1, 6):
            _lane_dots(L, i, j, d, nb)
            for b in range(nb):
                L[i, j, b] = (A[i, j, b] - d[b]) / L[j, j, b]


@jit
def _lengths(V, out, nb):
    """out[b] = |V[:, b]| for the first nb lanes of V (6, LANES)."""
    for b in range(nb):
        out[b] = 0.0
    for r in range(6):
        for b in range(nb):
            out[b] += V[r, b] * V[r, b]
    for b in range(nb):
        out[b] = math.sqrt(out[b])


@jit
def _screen_lanes(G, L, rel, v3, ok, nb, total, partial):
    """:func:`_screen_test` lane by lane on G's lower triangle (mirrored here). ``partial``:
    True where every lane passes the partial bound (``ok`` untouched), else False; otherwise
    the full bound's failures clear ``ok``.
    """
    for i in range(6):
        for j in range(i):
            for b in range(nb):
                G[j, i, b] = G[i, j, b]
    _cholesky_lanes(G, L, rel, v3[2], nb)
    every = True
    for b in range(nb):
        trace = G[0, 0, b] + G[1, 1, b] + G[2, 2, b] + G[3, 3, b] + G[4, 4, b] + G[5, 5, b]
        det = 1.0
        for i in range(6):
            det *= L[i, i, b] * L[i, i, b]
        t2 = trace * trace
        if partial:
            if not (rel[b] > 0.0 and det > _RIGID2 * total * (t2 * t2 * trace)):
                every = False
        elif not (rel[b] > 0.0 and det > _RIGID2 * (t2 * t2 * t2)):
            ok[b] = False
    return every


@jit
def _lanes(S, m, n_q, screen_order, screen_first, start, nb, Ct, block_start, block_stop, inv_scale, K, status, G, L, Linv, K0, Bq, v1, v2, v3, rel, ok):
    """Items start .. start + nb - 1 of a batch: what :func:`_one` computes, lane by lane.

    S (6, m + n_q, LANES): their J_theta then J_q columns, gathered batch last. Only for
    n_q <= 6, where slot c of the passive basis is column c's direction (zero where redundant),
    as in :func:`stiffpin.stiffness.column_basis`. The others are scratch, of shapes
    (6, 6, LANES), (n_q, 6, LANES), (6, LANES) and (LANES,).
    """
    for b in range(nb):
        ok[b] = m + n_q >= 6
    # 1. The rigid-twist screen: G = sum of the scaled unit columns' outer products, in
    # screen_order (a link spring's six columns first: they span every twist by themselves);
    # after the first screen_first columns the partial bound of _screen_test is tried, and
    # where it holds for every lane the other columns are not needed.
    for i in range(6):
        for j in range(i + 1):
            for b in range(nb):
                G[i, j, b] = 0.0
    total = m + n_q
    for step in range(total):
        if step == screen_first and step < total:
            if _screen_lanes(G, L, rel, v3, ok, nb, total, True):
                break
        c = screen_order[step]
        for b in range(nb):
            v3[0, b] = 0.0
        for r in range(6):
            for b in range(nb):
                x = S[r, c, b] * inv_scale[r]
                v1[r, b] = x
                v3[0, b] += x * x
        for b in range(nb):
            v3[1, b] = 1.0 / v3[0, b] if v3[0, b] > 0.0 else 0.0
        for i in range(6):
            for j in range(i + 1):
                for b in range(nb):
                    G[i, j, b] += v1[i, b] * v1[j, b] * v3[1, b]
        if step == total - 1:
            _screen_lanes(G, L, rel, v3, ok, nb, total, False)
    # 2. C0 = (J_theta C_theta) J_theta^T, as the reference forms it (C_theta's blocks only),
    # its lower triangle (the upper one equal to it up to round-off, which the reference averages).
    for i in range(6):
        for j in range(i + 1):
            for b in range(nb):
                G[i, j, b] = 0.0
    for c in range(m):
        for r in range(6):
            for b in range(nb):
                v1[r, b] = 0.0
            for k in range(block_start[c], block_stop[c]):
                f = Ct[k, c]
                for b in range(nb):
                    v1[r, b] += S[r, k, b] * f
        for i in range(6):
            for j in range(i + 1):
                for b in range(nb):
                    G[i, j, b] += v1[i, b] * S[j, c, b]
    for i in range(6):
        for j in range(i):
            for b in range(nb):
                G[j, i, b] = G[i, j, b]
    # 3. Its factor, relative pivot, and K0 = L^-T L^-1.
    _cholesky_lanes(G, L, rel, v3[2], nb)
    for b in range(nb):
        if not rel[b] > ACCURATE_BELOW_PIVOT:
            ok[b] = False
    acc = v3[0]
    for j in range(6):
        for b in range(nb):
            Linv[j, j, b] = 1.0 / L[j, j, b]
        for i in range(j + 1, 6):
            for b in range(nb):
                acc[b] = 0.0
            for k in range(j, i):
                for b in range(nb):
                    acc[b] += L[i, k, b] * Linv[k, j, b]
            for b in range(nb):
                Linv[i, j, b] = -acc[b] / L[i, i, b]
    for i in range(6):
        for j in range(i + 1):
            for b in range(nb):
                acc[b] = 0.0
            for k in range(i, 6):
                for b in range(nb):
                    acc[b] += Linv[k, i, b] * Linv[k, j, b]
            for b in range(nb):
                K0[i, j, b] = acc[b]
                K0[j, i, b] = acc[b]
    # 4. Gram-Schmidt over the scaled passive columns, slot c for column c.
    for c in range(n_q):
        for r in range(6):
            for b in range(nb):
                v1[r, b] = S[r, m + c, b] * inv_scale[r]
        _lengths(v1, v3[0], nb)  # the column's length
        for sweep in range(2 if c else 1):
            for p in range(c):
                for b in range(nb):
                    v2[0, b] = 0.0
                for r in range(6):
                    for b in range(nb):
                        v2[0, b] += Bq[p, r, b] * v1[r, b]
                for r in range(6):
                    for b in range(nb):
                        v1[r, b] -= v2[0, b] * Bq[p, r, b]
            _lengths(v1, v3[2], nb)
            for b in range(nb):
                norm = v3[2, b]
                if sweep == 0:
                    ratio = norm / max(v3[0, b], _TINY)
                    if ratio > _GEOMETRIC_RTOL and ratio < NEAR_DEPENDENT_RTOL:
                        ok[b] = False
                    v3[1, b] = 1.0 if norm > _GEOMETRIC_RTOL * v3[0, b] else 0.0  # joins the basis
        for b in range(nb):
            f = v3[1, b] / v3[2, b] if v3[1, b] > 0.0 else 0.0
            for r in range(6):
                Bq[c, r, b] = v1[r, b] * f
    # 5. Eq. (7) on each basis direction, unscaled back to a twist.
    for c in range(n_q):
        for r in range(6):
            for b in range(nb):
                v1[r, b] = Bq[c, r, b] / inv_scale[r]
        for b in range(nb):
            v3[0, b] = 0.0
        for i in range(6):
            for b in range(nb):
                v2[i, b] = 0.0
            for j in range(6):
                for b in range(nb):
                    v2[i, b] += K0[i, j, b] * v1[j, b]
            for b in range(nb):
                v3[0, b] += v1[i, b] * v2[i, b]
        for b in range(nb):
            v3[1, b] = 1.0 / v3[0, b] if v3[0, b] > 0.0 else 0.0
        for i in range(6):
            for j in range(6):
                for b in range(nb):
                    K0[i, j, b] -= v2[i, b] * v3[1, b] * v2[j, b]
    for b in range(nb):
        status[start + b] = DONE if ok[b] else HANDED_BACK
        for i in range(6):
            for j in range(6):
                K[start + b, i, j] = 0.5 * (K0[i, j, b] + K0[j, i, b])


#: How far from a rotation (largest entry of R^T R - I) a probe's axes may be for its origin to
#: be read from them; else (a continuous joint's (cos, sin) not a unit pair, which Pinocchio
#: takes as given) the configuration is handed back to the frame Jacobian's path.
PROBE_ROTATION_TOLERANCE = 1e-9


@jit
def probe_point(W, probe, p):
    """The origin p (3,) of a probe at the identity from its WORLD columns W[:, probe]: their
    angular parts are the frame's axes R e_c and their linear parts p x R e_c, i.e. [p]x R, so
    [p]x = V R^T (its skew part, averaged). Returns whether R is a rotation (to
    :data:`PROBE_ROTATION_TOLERANCE`), without which p is not read.
    """
    for a in range(3):
        for b in range(a, 3):
            d = -1.0 if a == b else 0.0
            for c in range(3):
                d += W[3 + c, probe[a]] * W[3 + c, probe[b]]
            if not abs(d) <= PROBE_ROTATION_TOLERANCE:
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
def _batch_lanes(J, Jq, theta_cols, q_cols, split, probe, screen_order, screen_first, Ct, block_start, block_stop, inv_scale, K, status):
    """Lanes over a batch: from the full Jacobians J (N, 6, nv) and their columns, or
    (``split``) from J_theta = J (N, 6, m) and J_q = Jq (N, 6, n_q). With ``probe`` (3 column
    indices; else empty) J holds WORLD joint Jacobians of the chain with a probe at its frame
    (:attr:`stiffpin.chain.Chain.probe`): each column is moved to the frame's origin p (v + w x p,
    world-aligned: what LOCAL_WORLD_ALIGNED gives), p read from the probe's columns (those
    whose axes are not a rotation are handed back: :func:`probe_point`).
    """
    m, n_q = theta_cols.size, q_cols.size
    S = np.empty((6, m + n_q, LANES))
    G, L, Linv, K0 = np.empty((6, 6, LANES)), np.empty((6, 6, LANES)), np.empty((6, 6, LANES)), np.empty((6, 6, LANES))
    Bq = np.empty((max(n_q, 1), 6, LANES))
    v1, v2, v3 = np.empty((6, LANES)), np.empty((6, LANES)), np.empty((3, LANES))
    rel = np.empty(LANES)
    ok = np.empty(LANES, dtype=np.bool_)
    P = np.zeros((3, LANES))
    rotation = np.ones(LANES, dtype=np.bool_)
    n = J.shape[0]
    for start in range(0, n, LANES):
        nb = min(LANES, n - start)
        if probe.size:
            for b in range(nb):
                rotation[b] = probe_point(J[start + b], probe, P[:, b])
                if not rotation[b]:
                    P[:, b] = 0.0
        for r in range(6):
            for k in range(m):
                col = k if split else theta_cols[k]
                for b in range(nb):
                    S[r, k, b] = J[start + b, r, col]
            for k in range(n_q):
                if split:
                    for b in range(nb):
                        S[r, m + k, b] = Jq[start + b, r, k]
                else:
                    col = q_cols[k]
                    for b in range(nb):
                        S[r, m + k, b] = J[start + b, r, col]
        if probe.size:
            # v + w x p, row r: w[r+1] p[r+2] - w[r+2] p[r+1] (indices mod 3).
            for r in range(3):
                r1, r2 = (r + 1) % 3, (r + 2) % 3
                for k in range(m + n_q):
                    for b in range(nb):
                        S[r, k, b] += S[3 + r1, k, b] * P[r2, b] - S[3 + r2, k, b] * P[r1, b]
        _lanes(S, m, n_q, screen_order, screen_first, start, nb, Ct, block_start, block_stop, inv_scale, K, status, G, L, Linv, K0, Bq, v1, v2, v3, rel, ok)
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


class ChainKernel:
    """The compiled ``auto`` of one chain: its spring compliance and column layout, ready for numba."""

    def __init__(self, chain):
        self.compliance = np.ascontiguousarray(chain.C_theta, dtype=float)
        self.block_start, self.block_stop = blocks(self.compliance)
        self.theta_cols = np.ascontiguousarray(chain.theta_cols, dtype=np.int64)
        self.q_cols = np.ascontiguousarray(chain.q_cols, dtype=np.int64)
        self.inverse_scale = np.ascontiguousarray(chain.inverse_scale, dtype=float)
        # The screen's column order: the first link spring's six columns, then the others; its
        # partial bound after those six (a 6-D spring spans every twist on its own).
        link = [k for k, c in enumerate(chain.coordinates) if c.kind == "link"][:6]
        rest = [k for k in range(len(chain.coordinates) + self.q_cols.size) if k not in link]
        self.screen_order = np.array(link + rest, dtype=np.int64)
        self.screen_first = len(link) if len(link) == 6 else len(self.screen_order)

    def from_split(self, J_theta: np.ndarray, J_q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """K (N, 6, 6) and status (N,) from J_theta (N, 6, m) and J_q (N, 6, n_q)."""
        n = J_theta.shape[0]
        K = np.empty((n, 6, 6))
        status = np.empty(n, dtype=np.int8)
        if self.lanes(n, self.q_cols.size):
            _batch_lanes(J_theta, J_q, self.theta_cols, self.q_cols, True, _NO_PROBE, self.screen_order, self.screen_first, self.compliance, self.block_start, self.block_stop, self.inverse_scale, K, status)
            return K, status
        _batch_split(J_theta, J_q, self.compliance, self.block_start, self.block_stop, self.inverse_scale, K, status)
        return K, status

    def one(self, J: np.ndarray) -> np.ndarray | None:
        """K (6, 6) from one configuration's frame Jacobian J (6, nv), or None where handed back."""
        K = np.empty((1, 6, 6))
        status = np.empty(1, dtype=np.int8)
        _batch_full(J.reshape(1, 6, -1), self.theta_cols, self.q_cols, _NO_PROBE, self.compliance, self.block_start, self.block_stop,
                    self.inverse_scale, K, status)
        return None if status[0] else K[0]

    @staticmethod
    def lanes(n: int, n_q: int) -> bool:
        """Whether a batch of n configurations with n_q passive joints takes the lanes."""
        return n_q <= 6 and n >= LANES

    def from_full(self, J: np.ndarray, probe: np.ndarray = _NO_PROBE, out: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """K (N, 6, 6) (into ``out`` where given, C order) and status (N,) from the chain model's
        frame Jacobians J (N, 6, nv), or, with ``probe`` (its three columns), from WORLD joint
        Jacobians J (N, 6, nv + 3) of the chain with a probe at its frame: in lanes
        (:meth:`lanes`) or one at a time.
        """
        n = J.shape[0]
        K = np.empty((n, 6, 6)) if out is None else out
        status = np.empty(n, dtype=np.int8)
        if self.lanes(n, self.q_cols.size):
            _batch_lanes(J, J, self.theta_cols, self.q_cols, False, probe, self.screen_order, self.screen_first, self.compliance,
                         self.block_start, self.block_stop, self.inverse_scale, K, status)
        else:
            _batch_full(J, self.theta_cols, self.q_cols, probe, self.compliance, self.block_start, self.block_stop, self.inverse_scale, K, status)
        return K, status


def warm_up() -> None:
    """Compile (or load) the kernels of this module on a tiny chain."""
    J = np.zeros((1, 6, 7))
    J[0, :, :6] = np.eye(6)
    J[0, 0, 6] = 1.0
    factor = np.eye(6)
    ends = blocks(factor)
    inv = np.ones(6)
    K = np.empty((1, 6, 6))
    status = np.empty(1, dtype=np.int8)
    _batch_split(J[:, :, :6], J[:, :, 6:], factor, *ends, inv, K, status)
    _batch_split(np.ascontiguousarray(J[:, :, :6]), np.ascontiguousarray(J[:, :, 6:]), factor, *ends, inv, K, status)
    _batch_full(J, np.arange(6, dtype=np.int64), np.array([6], dtype=np.int64), _NO_PROBE, factor, *ends, inv, K, status)
    # The lanes, on LANES configurations: the full Jacobians (contiguous), J_theta and J_q cut
    # from them (views, or contiguous copies) and the probe's WORLD Jacobians.
    W = np.zeros((LANES, 6, 10))
    W[:, :, :6] = np.eye(6)
    W[:, 0, 6] = 1.0
    W[:, 3:, 7:] = np.eye(3)
    K, status = np.empty((LANES, 6, 6)), np.empty(LANES, dtype=np.int8)
    order = np.arange(7, dtype=np.int64)
    theta, passive = np.arange(6, dtype=np.int64), np.array([6], dtype=np.int64)
    for full, probe in ((W[:, :, :7].copy(), _NO_PROBE), (W, np.arange(7, 10, dtype=np.int64))):
        _batch_lanes(full, full, theta, passive, False, probe, order, 7, factor, *ends, inv, K, status)
    _batch_full(W[:1], theta, passive, np.arange(7, 10, dtype=np.int64), factor, *ends, inv, K[:1], status[:1])
    for Jt, Jq in ((W[:, :, :6], W[:, :, 6:7]), (np.ascontiguousarray(W[:, :, :6]), np.ascontiguousarray(W[:, :, 6:7]))):
        _batch_lanes(Jt, Jq, theta, passive, True, _NO_PROBE, order, 7, factor, *ends, inv, K, status)
