"""Small dense linear algebra of the compiled kernels: LU with partial pivoting and its solves,
the determinant, Cholesky (in lanes, one matrix being one lane), a transposed product. The
factorizations are compiled once for all their callers (:func:`shared`), the small solves and
products inlined into them (:func:`inline`); docs/architecture.md says why.

Hand-written rather than numba's ``np.linalg``, which allocates and calls LAPACK per matrix: on
the kernels' 6x6 systems ``python scripts/bench_ik_algebra.py`` measured np.linalg 5.9x slower
for a solve, 3.0x for a determinant and 2.0x for a damped (Cholesky) solve (2026-12-24, the
README's machine), and the Newton steps take one solve per leg, pose and iteration.

numba's cache does not follow a called function into another file: after a change here, the
kernels that call it (:mod:`stiffpin.kernels.serial`, :mod:`stiffpin.kernels.legs`, :mod:`stiffpin.ik.kernels`) keep their
cached copy until their own file changes or the cache is removed (``__pycache__/*.nbi``).
"""

from __future__ import annotations

import math

import numpy as np

from stiffpin import kernels


def inline(function):
    """:func:`stiffpin.kernels.jit` for the small helpers, inlined into their callers (a call
    between compiled functions passing arrays costs their reference counts: more than a 6x6
    substitution).
    """
    return kernels.jit(function, inline="always")


def shared(function):
    """:func:`stiffpin.kernels.helper` for the larger helpers called from several kernels (a
    factorization): compiled once, not typed again at every call site (inlined, each copy cost
    its callers' cold compile a second or more: issue 28).
    """
    return kernels.helper(function)


@shared
def lu_factor(a, piv):
    """LU with partial pivoting of the square a, in place (unit lower part below the diagonal),
    the row swaps into piv (n,); False where a pivot is zero or not finite.
    """
    n = a.shape[0]
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        piv[k] = p
        if big == 0.0 or not math.isfinite(big):
            return False
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
        pivot = a[k, k]  # read once: the stores below may alias it for the compiler
        for i in range(k + 1, n):
            f = a[i, k] / pivot
            a[i, k] = f
            for j in range(k + 1, n):
                a[i, j] -= f * a[k, j]
    return True


@inline
def forward_substitute(L, x, unit):
    """X <- L^-1 x for lower triangular L (its diagonal taken as ones where ``unit``), in place."""
    for i in range(x.size):
        s = x[i]
        for j in range(i):
            s -= L[i, j] * x[j]
        x[i] = s if unit else s / L[i, i]


@inline
def back_substitute(U, x):
    """X <- U^-1 x for upper triangular U, in place."""
    for i in range(x.size - 1, -1, -1):
        s = x[i]
        for j in range(i + 1, x.size):
            s -= U[i, j] * x[j]
        x[i] = s / U[i, i]


@inline
def lu_apply(a, piv, b, x):
    """Solve with the factors of :func:`lu_factor`: x = A^-1 b, into x (b not changed)."""
    n = a.shape[0]
    for i in range(n):  # loops, not x[:] = b: numba's slice copy compiles a formatted error message
        x[i] = b[i]
    for k in range(n):
        p = piv[k]
        if p != k:
            x[k], x[p] = x[p], x[k]
    forward_substitute(a, x, True)
    back_substitute(a, x)


@shared
def lu_apply_columns(a, piv, X):
    """X <- A^-1 X (every column at once) with the factors (a, piv) of
    :func:`stiffpin.kernels.dense.lu_factor`.
    """
    m, r = X.shape
    for k in range(m):
        p = piv[k]
        if p != k:
            for c in range(r):
                X[k, c], X[p, c] = X[p, c], X[k, c]
    for i in range(m):
        for j in range(i):
            f = a[i, j]
            for c in range(r):
                X[i, c] -= f * X[j, c]
    for i in range(m - 1, -1, -1):
        for j in range(i + 1, m):
            f = a[i, j]
            for c in range(r):
                X[i, c] -= f * X[j, c]
        d = a[i, i]
        for c in range(r):
            X[i, c] /= d


@inline
def transposed_product(A, B, out):
    """Out = A^T B (A (k, m), B (k, p), out (m, p)); A.T for the plain product."""
    for i in range(out.shape[0]):
        for c in range(out.shape[1]):
            t = 0.0
            for k in range(A.shape[0]):
                t += A[k, i] * B[k, c]
            out[i, c] = t


@kernels.helper
def _lane_dots(L, i, j, d, nb):
    """d[b] = sum over k < j of L[i, k, b] L[j, k, b], for the first nb lanes."""
    for b in range(nb):
        d[b] = 0.0
    for k in range(j):
        for b in range(nb):
            d[b] += L[i, k, b] * L[j, k, b]


@kernels.jit
def cholesky_lanes(A, L, relative, d, nb):
    """The Cholesky factors L (n, n, lanes) of the symmetric A[:, :, b] (n, n, lanes) side by side
    (lower triangles; A = L L^T), the lanes contiguous so the innermost loops vectorise, for the
    first nb lanes, and each one's smallest relative pivot d_j / A_jj into relative (lanes,)
    (not positive: not positive definite, L then meaningless); d (lanes,): work space. Each
    dot product first, then one subtraction: :func:`stiffpin.batched.cholesky_factor`'s rounding.
    Not inlined: one compiled copy for every caller.
    """
    n = A.shape[0]
    for b in range(nb):
        relative[b] = np.inf
    for j in range(n):
        _lane_dots(L, j, j, d, nb)
        for b in range(nb):
            d[b] = A[j, j, b] - d[b]
        for b in range(nb):
            a = A[j, j, b]
            r = d[b] / a if a > 0.0 else -np.inf
            relative[b] = min(relative[b], r)
            L[j, j, b] = math.sqrt(d[b]) if d[b] > 0.0 else 1.0
        for i in range(j + 1, n):
            _lane_dots(L, i, j, d, nb)
            for b in range(nb):
                L[i, j, b] = (A[i, j, b] - d[b]) / L[j, j, b]


@shared
def cholesky(H, L):
    """The Cholesky factor of one symmetric H (n, n) into L (lower; both C-contiguous): one lane
    of :func:`cholesky_lanes`. Returns the smallest relative pivot.
    """
    n = H.shape[0]
    relative, d = np.empty(1), np.empty(1)
    # the lane count as relative's length, not the literal 1: a literal argument would compile
    # cholesky_lanes a second time, for it alone
    cholesky_lanes(H.reshape((n, n, 1)), L.reshape((n, n, 1)), relative, d, relative.shape[0])
    return relative[0]


@inline
def lu_solve(A, b, x, a, piv):
    """Solve A x = b (n x n) by LU with partial pivoting, into x; False where a pivot is zero or
    not finite. A and b are not changed; a (n, n) and piv (n,) hold the factors after.
    """
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            a[i, j] = A[i, j]
    if not lu_factor(a, piv):
        return False
    lu_apply(a, piv, b, x)
    return True


@shared
def determinant(a, piv):
    """det(a) of a square matrix by LU with partial pivoting (0 on a zero pivot); a is
    overwritten by its factors, piv (n,) by the row swaps.
    """
    if not lu_factor(a, piv):
        return 0.0
    det = 1.0
    for k in range(a.shape[0]):
        det *= a[k, k] if piv[k] == k else -a[k, k]
    return det


# -- many small systems at once: the loaded parallel path's stacked solves ------------------------


#: Systems factored side by side by :func:`lu_solve_lanes` (measured on 2400 18x18 systems with
#: 7 right-hand sides: 8 lanes 6.5 ms, 16 5.7, 32 5.3, 64 7.8; one system at a time 7.8 ms).
LU_LANES = 32


@kernels.jit
def lu_solve_lanes(M, X, ok):
    """Each of a stack of systems M (k, n, n) solved for its right-hand sides X (k, n, c): X[i]
    becomes M[i]^-1 X[i] in place (M is only read); ok (k,) False where a pivot is zero or not
    finite (X[i] then holds no solution). LU with partial pivoting, the operations of
    :func:`lu_factor` and :func:`lu_apply_columns` in their order, on :data:`LU_LANES` systems at
    once (a matrix entry of every lane side by side, so the eliminations run in the processor's
    vector units; each lane swaps its own rows). What :func:`numpy.linalg.solve` computes on a
    stack, without its per-matrix call (some 1.5-3 µs a small matrix):
    :func:`stiffpin.loaded.solve.solve_many` on the numba backend.
    """
    k, n, c = M.shape[0], M.shape[1], X.shape[2]
    a, x = np.empty((n, n, LU_LANES)), np.empty((n, c, LU_LANES))
    f, good = np.empty(LU_LANES), np.empty(LU_LANES, np.bool_)
    for start in range(0, k, LU_LANES):
        lanes = min(LU_LANES, k - start)
        for b in range(lanes):
            good[b] = True
            for i in range(n):
                for j in range(n):
                    a[i, j, b] = M[start + b, i, j]
                for j in range(c):
                    x[i, j, b] = X[start + b, i, j]
        for kk in range(n):
            for b in range(lanes):  # each lane's pivot, and its rows swapped
                p, big = kk, abs(a[kk, kk, b])
                for i in range(kk + 1, n):
                    if abs(a[i, kk, b]) > big:
                        p, big = i, abs(a[i, kk, b])
                if big == 0.0 or not math.isfinite(big):
                    good[b] = False
                    a[kk, kk, b], p = 1.0, kk  # the lane goes on, its result not kept
                if p != kk:
                    for j in range(n):
                        a[kk, j, b], a[p, j, b] = a[p, j, b], a[kk, j, b]
                    for j in range(c):
                        x[kk, j, b], x[p, j, b] = x[p, j, b], x[kk, j, b]
            for i in range(kk + 1, n):  # the elimination, the right-hand sides with it
                for b in range(lanes):
                    f[b] = a[i, kk, b] / a[kk, kk, b]
                for j in range(kk + 1, n):
                    for b in range(lanes):
                        a[i, j, b] -= f[b] * a[kk, j, b]
                for j in range(c):
                    for b in range(lanes):
                        x[i, j, b] -= f[b] * x[kk, j, b]
        for i in range(n - 1, -1, -1):  # the back substitution
            for j in range(i + 1, n):
                for r in range(c):
                    for b in range(lanes):
                        x[i, r, b] -= a[i, j, b] * x[j, r, b]
            for r in range(c):
                for b in range(lanes):
                    x[i, r, b] /= a[i, i, b]
        for b in range(lanes):
            ok[start + b] = good[b]
            for i in range(n):
                for j in range(c):
                    X[start + b, i, j] = x[i, j, b]


def warm_up() -> None:
    """Compile (or load from the cache) the kernels of this module that Python calls (the
    others compile with the kernels that call them), in the signature the library's calls use.
    """
    if not kernels.available():
        return
    lu_solve_lanes(np.eye(2)[None].copy(), np.ones((1, 2, 1)), np.empty(1, np.bool_))
