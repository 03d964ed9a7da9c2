"""Compiled kernels of a parallel robot's stiffness from its inverse kinematics' Jacobians: the
null-space form of a Gough-like leg (:func:`stiffpin.stiffness.nullspace_complement`, per row)
and eq. (5), the legs summed at the platform. The NumPy reference is
:func:`stiffpin.parallel.aggregation.leg_stiffness`'s other branch; a row a kernel does not
decide (a singular or ill-conditioned leg) goes back to it.
"""

from __future__ import annotations

import math

import numpy as np

from stiffpin import kernels
from stiffpin.kernels.dense import cholesky, forward_substitute, lu_apply, lu_factor, transposed_product
from stiffpin.tolerances import PIVOT_TOLERANCE


@kernels.jit
def nullspace_complement(J, theta_cols, C_theta, ik_v, others, K, ok):
    """:func:`stiffpin.stiffness.nullspace_complement` per row: N = A^-T E over the non-passive
    positions ``others`` of the square A = J[:, ik_v], K = N (N^T C0 N)^-1 N^T with
    C0 = J_theta C_theta J_theta^T; into K (M, 6, 6) and ok (M,) (False where A is singular,
    N not finite or N^T C0 N not safely positive definite: those rows go back to the reference).

    Shapes: J (M, 6, nv); theta_cols (nt,) the spring columns, C_theta (nt, nt); ik_v (6,) the
    columns of A; others (r,). Where N is one column (r = 1, a Gough leg) each row solves
    A^T x = e_others (the LU of :mod:`stiffpin.kernels.dense`) without the general path's
    copies and, where C_theta is diagonal, sums x^T C0 x over its diagonal only: the numbers of
    :func:`nullspace_complement_general` to the last bit (the same factors and order of sums,
    the skipped terms exact zeros; a diagonal sum that is not finite is summed again in full) in
    half its time. Only for such legs (``others`` one position, ``ik_v`` six columns); the
    backend gives other legs to :func:`nullspace_complement_general` (called from here, that
    kernel would be compiled again into this one).
    """
    other = others[0]
    nt = theta_cols.size
    diagonal = True
    for i in range(nt):
        for c in range(nt):
            if i != c and C_theta[i, c] != 0.0:
                diagonal = False
    a, x, v = np.empty((6, 6)), np.empty(6), np.empty(nt)
    piv, e = np.empty(6, np.int64), np.zeros(6)
    e[other] = 1.0
    n = 6  # A is 6 x 6
    for row in range(J.shape[0]):
        ok[row] = False
        for b in range(n):
            col = ik_v[b]
            for c in range(n):
                a[b, c] = J[row, c, col]  # A^T
        if not lu_factor(a, piv):
            continue
        lu_apply(a, piv, e, x)  # x = N
        finite = True
        for i in range(n):
            finite = finite and math.isfinite(x[i])
        if not finite:
            continue
        for b in range(nt):
            col = theta_cols[b]
            t = 0.0
            for c in range(n):
                t += J[row, c, col] * x[c]
            v[b] = t  # J_theta^T N
        s = 0.0
        if diagonal:
            for i in range(nt):
                s += v[i] * (C_theta[i, i] * v[i])
        if not (diagonal and math.isfinite(s)):
            s = 0.0
            for i in range(nt):
                t = 0.0
                for c in range(nt):
                    t += C_theta[i, c] * v[c]
                s += v[i] * t
        if not s > 0:
            continue
        # K = w w^T with w = N / sqrt(N^T C0 N), exactly symmetric as written.
        root = math.sqrt(s)
        for i in range(n):
            x[i] /= root
        for i in range(n):
            for c in range(i, n):
                K[row, i, c] = K[row, c, i] = x[i] * x[c]
        ok[row] = True


@kernels.jit
def nullspace_complement_general(J, theta_cols, C_theta, ik_v, others, K, ok):
    """:func:`nullspace_complement` for any number of joints and of non-passive positions (LU
    factors of A^T, one solve per position, a Cholesky of N^T C0 N); the same arguments.
    """
    M = J.shape[0]
    n = ik_v.size
    r = others.size
    nt = theta_cols.size
    Jt = np.empty((6, nt))
    N = np.empty((6, r))
    e = np.zeros(n)
    x = np.empty(n)
    lu_a, lu_piv = np.empty((n, n)), np.empty(n, np.int64)
    JtN = np.empty((nt, r))
    CJ = np.empty((nt, r))
    inner = np.empty((r, r))
    Lc = np.zeros((r, r))
    Y = np.empty((r, 6))
    for row in range(M):
        for a in range(6):
            for b in range(n):
                lu_a[b, a] = J[row, a, ik_v[b]]  # A^T
            for b in range(nt):
                Jt[a, b] = J[row, a, theta_cols[b]]
        good = lu_factor(lu_a, lu_piv)
        for c in range(r if good else 0):
            e[:] = 0.0
            e[others[c]] = 1.0
            lu_apply(lu_a, lu_piv, e, x)
            for a in range(6):
                if not math.isfinite(x[a]):
                    good = False
            for a in range(N.shape[0]):
                N[a, c] = x[a]
        if not good:
            ok[row] = False
            continue
        transposed_product(Jt, N, JtN)
        transposed_product(C_theta.T, JtN, CJ)
        transposed_product(JtN, CJ, inner)
        for i in range(r):
            for c in range(i + 1, r):
                inner[i, c] = inner[c, i] = 0.5 * (inner[i, c] + inner[c, i])
        # Cholesky with its smallest relative pivot (as stiffpin.batched.cholesky_factor).
        relative = cholesky(inner, Lc)
        if not relative > PIVOT_TOLERANCE:
            ok[row] = False
            continue
        # K = (L^-1 N^T)^T (L^-1 N^T).
        for c in range(6):
            for a in range(Y.shape[0]):
                Y[a, c] = N[c, a]
            forward_substitute(Lc, Y[:, c], False)
        transposed_product(Y, Y, K[row])
        ok[row] = True


@kernels.jit
def aggregate(K_legs, K):
    """Eq. (5) with every leg's stiffness at the reference point: K (n, 6, 6) = the symmetric
    part of the sum over the legs of K_legs (G, n, 6, 6).
    """
    G, n = K_legs.shape[:2]
    for i in range(n):
        for a in range(6):
            for b in range(6):
                s = 0.0
                for g in range(G):
                    s += K_legs[g, i, a, b]
                K[i, a, b] = s
        for a in range(6):
            for b in range(a + 1, 6):
                s = 0.5 * (K[i, a, b] + K[i, b, a])
                K[i, a, b] = s
                K[i, b, a] = s

def warm_up() -> None:
    """Compile (or load from the cache) this module's kernels on tiny inputs laid out as
    :mod:`stiffpin.parallel.aggregation` passes them.
    """
    if not kernels.available():
        return
    rng = np.random.default_rng(0)
    A = rng.standard_normal((6, 6)) + 6 * np.eye(6)
    idx = np.arange(6, dtype=np.int64)
    J = np.broadcast_to(A, (2, 6, 6)).copy()
    K = np.empty((2, 6, 6))
    nullspace_complement(J, idx, np.eye(6), idx, np.array([5]), K, np.empty(2, np.bool_))
    nullspace_complement_general(J, idx, np.eye(6), idx, np.array([4, 5]), K, np.empty(2, np.bool_))
    aggregate(K[None], np.empty((2, 6, 6)))
