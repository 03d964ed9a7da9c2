"""Weighted least squares on the observation model: estimates, covariance, rank, combinations.

The residual is r = (d_measured - d(c)) / s per target and axis (weights 1/s^2). A serial chain's
d(c) is linear: one Gauss-Newton step is the weighted least-squares solution (a second one
refines it to round-off). A parallel robot's is not: Levenberg-Marquardt from the robot's own
values, with the exact derivative of :class:`~stiffpin.identify.observation.Observation`.

Every step and every decision is taken in scaled parameters x = c / c_model
(:func:`~stiffpin.identify.parameters.scales`), so that rad/(N·m) and m/N do not mix: the
weighted observation matrix A (rows: targets x axes x experiments, columns: parameters) has rank
r = #{singular values > :data:`RANK_RTOL` x the largest}; directions of its null space are never
stepped along, so an unidentifiable combination keeps the robot's values (the data's split
nearest to them). Covariance: cov(c) = S V_r diag(1/s_r^2) V_r^T S (S the scales), the inverse of
A^T W A on the identifiable subspace; intervals are c +- 1.96 std (the deviations s are taken as
known, so the normal quantile).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stiffpin.exceptions import ConfigurationError, SingularityError

#: Relative tolerance on the singular values of the scaled weighted observation matrix: below
#: it, a direction of the parameters is not identifiable (its standard error would exceed 1e8
#: times the best-determined one's, in units of the robot's own values).
RANK_RTOL = 1e-8
#: A parameter whose row of the scaled null-space basis is longer than this takes part in an
#: unidentifiable combination.
NULL_ROW_TOL = 1e-6
#: The two-sided 95 % quantile of the normal distribution.
Z95 = 1.959963984540054
#: Levenberg-Marquardt: most iterations, and the scaled step (a fraction of the robot's values) below which it
#: has converged; noise-free data converge quadratically, so the last step's error is about its square.
MAX_ITERATIONS = 200
STEP_TOLERANCE = 1e-10


@dataclass(frozen=True)
class Fit:
    """What the least squares found: values (P,) [SI], covariance (P, P), rank, null basis in
    scaled parameters (P, P - rank), chi2, rows, iterations, and the weighted residual (rows,).
    """

    values: np.ndarray
    covariance: np.ndarray
    rank: int
    null_basis: np.ndarray
    singular_values: np.ndarray
    chi2: float
    rows: int
    iterations: int
    residual: np.ndarray
    converged: bool = True


def weighted_problem(observation, displacements, sigmas):
    """The weighted residual and Jacobian of ``observation`` as functions of the values."""
    weight = 1.0 / np.asarray(sigmas, float)[..., None]
    measured = np.asarray(displacements, float)

    def residual(values):
        return ((measured - observation.predict(values)) * weight).reshape(-1)

    def jacobian(values):
        A = observation.derivatives(values) * weight[..., None]
        return A.reshape(-1, A.shape[-1])

    return residual, jacobian


def solve(observation, displacements, sigmas, start, scale) -> Fit:
    """Least squares from ``start`` (the robot's values) in units of ``scale``; see the module."""
    residual, jacobian = weighted_problem(observation, displacements, sigmas)
    x = np.asarray(start, float).copy()
    r = residual(x)
    cost = float(r @ r)
    linear = observation.linear
    damping = 0.0 if linear else 1e-6  # Gauss-Newton steps while they reduce the cost
    iterations, converged = 0, False
    for iterations in range(1, MAX_ITERATIONS + 1):
        A = jacobian(x) * scale
        U, s, Vt = np.linalg.svd(A, full_matrices=False)
        if not s.size or s[0] == 0:
            raise ConfigurationError("the measurements do not depend on any parameter asked (every column of the observation matrix is zero)")
        keep = s > RANK_RTOL * s[0]
        g = U[:, keep].T @ r
        while True:
            step = Vt[keep].T @ (s[keep] * g / (s[keep] ** 2 + damping * s[0] ** 2))
            trial = x + scale * step
            try:
                r_trial = residual(trial)
            except SingularityError:
                r_trial = None
            if r_trial is not None and (linear or float(r_trial @ r_trial) <= cost):
                break
            damping = max(10 * damping, 1e-6)
            if damping > 1e12:
                step = np.zeros_like(step)
                trial, r_trial = x, r
                break
        x, r = trial, r_trial
        new_cost = float(r @ r)
        small = np.linalg.norm(step) <= STEP_TOLERANCE * (1 + np.linalg.norm(x / scale))
        stalled = cost - new_cost <= 1e-15 * cost
        cost = new_cost
        damping /= 10
        if (linear and iterations >= 2) or small or (stalled and not linear and iterations > 1):
            converged = True
            break
    A = jacobian(x) * scale
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    keep = s > RANK_RTOL * s[0]
    rank = int(np.count_nonzero(keep))
    V_r = Vt[keep].T
    covariance = (scale[:, None] * (V_r / s[keep] ** 2) @ V_r.T) * scale[None, :]
    null = _null_basis(Vt, keep, A.shape[1])
    return Fit(x, covariance, rank, null, s, cost, A.shape[0], iterations, r, converged)


def _null_basis(Vt, keep, p) -> np.ndarray:
    """An orthonormal basis of the scaled parameters' null space, shape (P, P - rank)."""
    if Vt.shape[0] < p:  # fewer rows than parameters: complete the basis
        _, _, full = np.linalg.svd(np.vstack([Vt[keep], np.zeros((p - int(np.count_nonzero(keep)), p))]))
        return full[int(np.count_nonzero(keep)) :].T
    return Vt[~keep].T


def reduced_row_echelon(M: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """The reduced row echelon form of M (rows independent), pivots 1: a sparse, readable basis of its row space."""
    M = np.array(M, float)
    rows, cols = M.shape
    r = 0
    for c in range(cols):
        if r == rows:
            break
        pivot = r + int(np.argmax(np.abs(M[r:, c])))
        if abs(M[pivot, c]) <= tol * max(1.0, np.abs(M).max()):
            continue
        M[[r, pivot]] = M[[pivot, r]]
        M[r] /= M[r, c]
        for i in range(rows):
            if i != r:
                M[i] -= M[i, c] * M[r]
        r += 1
    M[np.abs(M) < tol] = 0.0
    return M[:r]


def combinations(null_basis: np.ndarray, scale: np.ndarray):
    """The parameters the data cannot separate, grouped, and per group the combinations it
    identifies (rows of coefficients on the group's parameters, in SI: a c is identifiable
    exactly when a is orthogonal to the null space in c's units).

    Returns
    -------
    list of (indices, functionals): indices into the parameters, and an array of shape
    (n_combinations, len(indices)) (zero rows: the group has no effect on the data).
    """
    if null_basis.shape[1] == 0:
        return []
    involved = np.nonzero(np.linalg.norm(null_basis, axis=1) > NULL_ROW_TOL)[0]
    sparse = reduced_row_echelon(null_basis[involved].T)  # rows: null vectors on the involved parameters (scaled)
    parent = list(range(len(involved)))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for row in sparse:
        support = np.nonzero(np.abs(row) > 1e-8)[0]
        for j in support[1:]:
            parent[root(j)] = root(support[0])
    groups: dict[int, list[int]] = {}
    for i in range(len(involved)):
        groups.setdefault(root(i), []).append(i)
    out = []
    for members in groups.values():
        indices = involved[members]
        N_s = sparse[:, members]
        N_s = N_s[np.linalg.norm(N_s, axis=1) > 1e-12]
        # Functionals a (in c units) with a . v_c = 0 for every null vector v_c = scale * v_s:
        # in scaled units a_s = a * scale is orthogonal to v_s.
        _, sv, Vt = np.linalg.svd(N_s, full_matrices=True)
        k = int(np.count_nonzero(sv > 1e-9))
        a_s = Vt[k:]
        if a_s.shape[0]:
            a = reduced_row_echelon(a_s / scale[indices][None, :] * scale[indices].max())
        else:
            a = np.zeros((0, len(indices)))
        out.append((indices, a))
    return out
