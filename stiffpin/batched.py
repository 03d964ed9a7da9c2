"""Small symmetric positive definite linear algebra, batched across configurations.

NumPy's LAPACK routines pay a per-matrix overhead of about a microsecond, which dominates for
6x6 matrices. For large batches these routines instead run the Cholesky factorisation entry by
entry, each step one NumPy operation over the whole batch (batch on the last axis), which costs
about a tenth of that per matrix. Small batches use LAPACK, whose fixed cost is lower.

All functions take arrays of shape (..., n, n) with any leading batch shape.
"""

from __future__ import annotations

import numpy as np

#: Below this many matrices the LAPACK path is faster.
ELEMENTWISE_MIN_BATCH = 48


def _batch_last(A: np.ndarray) -> tuple[np.ndarray, tuple]:
    batch = A.shape[:-2]
    n = A.shape[-1]
    return np.ascontiguousarray(np.moveaxis(A.reshape(-1, n, n), 0, -1)), batch


def cholesky_factor(A: np.ndarray):
    """Cholesky factor L (A = L L^T) and each matrix's smallest relative pivot.

    The relative pivot of column j is d_j / A_jj, where d_j is the pivot of the factorisation;
    it is invariant to a diagonal scaling of A, near 1 for a well-conditioned matrix, and at most
    about 1/cond(A) for a nearly singular one. Non-positive pivots are reported as such (and L
    is then meaningless for that matrix).

    Returns
    -------
    L: array, shape (n, n, M), batch last (M matrices, in C order of the batch shape).
    relative_pivot: array, shape (M,).
    """
    a, _ = _batch_last(A)
    n, _, m = a.shape
    L = np.zeros_like(a)
    relative = np.full(m, np.inf)
    for j in range(n):
        d = a[j, j] - np.einsum("kn,kn->n", L[j, :j], L[j, :j]) if j else a[j, j].copy()
        diag = np.where(a[j, j] > 0, a[j, j], 1.0)
        relative = np.minimum(relative, np.where(a[j, j] > 0, d / diag, -np.inf))
        root = np.sqrt(np.where(d > 0, d, 1.0))
        L[j, j] = root
        if j + 1 < n:
            below = a[j + 1 :, j]
            if j:
                below = below - np.einsum("ikn,kn->in", L[j + 1 :, :j], L[j, :j])
            L[j + 1 :, j] = below / root
    return L, relative


def spd_inverse(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverses of symmetric positive definite matrices, and their smallest relative pivots.

    Where a relative pivot is not positive the matrix is not positive definite and its inverse
    is NaN. Callers decide what pivot is too small (see :func:`cholesky_factor`).

    Returns
    -------
    inverse: array, shape (..., n, n); relative_pivot: array, shape (...).
    """
    batch, n = A.shape[:-2], A.shape[-1]
    count = int(np.prod(batch)) if batch else 1
    if count < ELEMENTWISE_MIN_BATCH:
        return _lapack_inverse(A)
    L, relative = cholesky_factor(A)
    # Inverse of L by forward substitution, column by column of the identity.
    Linv = np.zeros_like(L)
    for j in range(n):
        Linv[j, j] = 1.0 / L[j, j]
        for i in range(j + 1, n):
            Linv[i, j] = -np.einsum("kn,kn->n", L[i, j:i], Linv[j:i, j]) / L[i, i]
    inverse = np.einsum("kin,kjn->ijn", Linv, Linv)
    inverse[:, :, relative <= 0] = np.nan
    return np.moveaxis(inverse, -1, 0).reshape(*batch, n, n), relative.reshape(batch)


def spd_solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve A x = b for symmetric positive definite A, shape (..., n, n), b shape (..., n)."""
    batch, n = A.shape[:-2], A.shape[-1]
    count = int(np.prod(batch)) if batch else 1
    if count < ELEMENTWISE_MIN_BATCH:
        return np.linalg.solve(A, b[..., None])[..., 0]
    L, _ = cholesky_factor(A)
    rhs = np.ascontiguousarray(np.moveaxis(b.reshape(-1, n), 0, -1))
    y = np.empty_like(rhs)
    for i in range(n):
        y[i] = (rhs[i] - np.einsum("kn,kn->n", L[i, :i], y[:i])) / L[i, i] if i else rhs[i] / L[i, i]
    x = np.empty_like(y)
    for i in reversed(range(n)):
        x[i] = (y[i] - np.einsum("kn,kn->n", L[i + 1 :, i], x[i + 1 :])) / L[i, i] if i + 1 < n else y[i] / L[i, i]
    return np.moveaxis(x, -1, 0).reshape(*batch, n)


def _lapack_inverse(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    batch, n = A.shape[:-2], A.shape[-1]
    flat = A.reshape(-1, n, n)
    inverse = np.empty_like(flat)
    relative = np.empty(flat.shape[0])
    for k, a in enumerate(flat):
        try:
            L = np.linalg.cholesky(a)
        except np.linalg.LinAlgError:
            inverse[k] = np.nan
            relative[k] = -np.inf
            continue
        d = np.diag(L) ** 2
        relative[k] = float(np.min(d / np.diag(a)))
        Linv = np.linalg.solve(L, np.eye(n))
        inverse[k] = Linv.T @ Linv
    return inverse.reshape(*batch, n, n), relative.reshape(batch)
