"""The stacked LU solve of the compiled backend (:func:`stiffpin.kernels.dense.lu_solve_lanes`,
:func:`stiffpin.loaded.solve.lu_solves`) against LAPACK through NumPy (``np.linalg.solve``,
``lstsq``, ``pinv``) on random stacks, well- and ill-conditioned, with singular and NaN systems
among them, and the loaded solves that take it on the numba backend (``solve_many``, ``schur``,
``bordered_inverse``) against their NumPy reference on the same stacks.
"""

from __future__ import annotations

import numpy as np
import pytest

from stiffpin import kernels
from stiffpin.loaded import solve

pytestmark = pytest.mark.skipif(not kernels.available(), reason="numba not installed")

REL = 1e-12


def conditioned(rng, k, n, condition):
    """k random n x n matrices with singular values spread log-uniformly from 1 to 1/condition."""
    U = np.linalg.qr(rng.standard_normal((k, n, n)))[0]
    V = np.linalg.qr(rng.standard_normal((k, n, n)))[0]
    s = np.logspace(0, -np.log10(condition), n)
    return (U * s[None, None, :]) @ V


@pytest.mark.parametrize("n, c", [(1, 1), (6, 1), (7, 11), (11, 11), (18, 1), (12, 30)])
def test_stacked_lu_solves_what_lapack_solves(n, c):
    rng = np.random.default_rng(n * 100 + c)
    M = rng.standard_normal((40, n, n)) + 0.1 * n * np.eye(n)
    B = rng.standard_normal((40, n, c))
    M0, B0 = M.copy(), B.copy()
    X, ok = solve.lu_solves(M, B)
    assert ok.all()
    reference = np.linalg.solve(M, B)
    scale = np.abs(reference).max(axis=(1, 2))
    assert np.all(np.abs(X - reference).max(axis=(1, 2)) <= REL * scale)
    assert np.array_equal(M, M0) and np.array_equal(B, B0)  # the inputs are not changed


@pytest.mark.parametrize("condition", [1e4, 1e8, 1e12])
def test_stacked_lu_is_backward_stable_on_ill_conditioned_systems(condition):
    """Where the solutions of two stable solvers differ by up to condition x eps, both still solve
    their system: the residual is round-off of ||M|| ||x|| (partial pivoting's backward error).
    """
    rng = np.random.default_rng(int(np.log10(condition)))
    M = conditioned(rng, 30, 12, condition)
    B = rng.standard_normal((30, 12, 3))
    X, ok = solve.lu_solves(M, B)
    assert ok.all()
    norm_M = np.linalg.norm(M, 2, axis=(1, 2))
    residual = np.linalg.norm(M @ X - B, axis=(1, 2)) / (norm_M * np.linalg.norm(X, axis=(1, 2)))
    assert residual.max() < 1e-14
    reference = np.linalg.solve(M, B)
    forward = np.linalg.norm(X - reference, axis=(1, 2)) / np.linalg.norm(reference, axis=(1, 2))
    assert forward.max() < 1e-14 * condition * 12


def test_a_singular_or_nan_system_is_handed_back_the_others_solved():
    rng = np.random.default_rng(7)
    M = rng.standard_normal((5, 6, 6)) + 3 * np.eye(6)
    M[1, :, 2] = 0.0  # a zero column: an exactly zero pivot
    M[3, 4] = M[3, 1]  # two equal rows
    M[4, 0, 0] = np.nan
    B = rng.standard_normal((5, 6, 2))
    X, ok = solve.lu_solves(M, B)
    assert ok[[0, 2]].all() and not ok[1] and not ok[4]  # two equal rows may leave a round-off pivot: either is LU's answer
    assert np.all(np.isnan(X[~ok]))
    good = [0, 2]
    assert np.allclose(X[good], np.linalg.solve(M[good], B[good]), rtol=REL, atol=0)


def test_every_lane_is_its_system_solved_alone():
    """The stack is factored LU_LANES systems side by side: each system's solution is the one it
    gets alone, bit for bit (the lanes share no arithmetic), across blocks and a partial last block,
    with singular and NaN systems among the others.
    """
    from stiffpin.kernels import dense

    rng = np.random.default_rng(70)
    k = 2 * dense.LU_LANES + 7
    M = rng.standard_normal((k, 9, 9)) + 2 * np.eye(9)
    M[dense.LU_LANES + 3, :, 4] = 0.0  # singular, in the second block
    M[5, 2, 2] = np.nan
    M[k - 1, 0, :] = np.inf
    B = rng.standard_normal((k, 9, 4))
    X, ok = solve.lu_solves(M, B)
    assert not ok[[dense.LU_LANES + 3, 5, k - 1]].any() and ok.sum() == k - 3
    for i in range(k):
        alone, good = solve.lu_solves(M[i : i + 1], B[i : i + 1])
        assert good[0] == ok[i]
        assert np.array_equal(alone[0], X[i], equal_nan=True)


def test_solve_many_compiled_falls_back_as_the_reference_does():
    """The batched solve of the numba backend hands a singular item to least squares and keeps a
    NaN item NaN, as the NumPy reference (LAPACK, then lstsq) does."""
    rng = np.random.default_rng(3)
    M = rng.standard_normal((6, 8, 8)) + 4 * np.eye(8)
    M[2, :, 5] = 0.0
    M[2, 5] = 0.0
    M[4, 2, 3] = np.nan
    b = rng.standard_normal((6, 8))
    compiled, reference = solve.solve_many(M, b, compiled=True), solve.solve_many(M, b)
    finite = [0, 1, 2, 3, 5]
    assert np.all(np.isnan(compiled[4])) and np.all(np.isnan(reference[4]))
    assert np.allclose(compiled[finite], reference[finite], rtol=0, atol=REL * np.abs(reference[finite]).max())
    assert np.allclose(compiled[2], np.linalg.lstsq(M[2], b[2], rcond=None)[0], rtol=0, atol=1e-13)
    assert np.allclose(solve.solve_many(M, b[..., None], compiled=True)[..., 0], compiled, rtol=0, atol=1e-14, equal_nan=True)


def test_schur_and_bordered_inverse_compiled_match_the_reference():
    """The tangent's two stacked steps on the numba backend: the Schur complement and the
    bordered inverse, the pseudo-inverse where the condition number exceeds TANGENT_CONDITION
    (an item built singular to 1e-16 takes it on both) or a pivot is zero."""
    rng = np.random.default_rng(11)
    A = rng.standard_normal((20, 12, 12))
    A = A @ np.swapaxes(A, 1, 2) + np.eye(12)
    Y, S = solve.schur(A, 7, compiled=True)
    Y0, S0 = solve.schur(A, 7)
    assert np.abs(Y - Y0).max() <= REL * np.abs(Y0).max() and np.abs(S - S0).max() <= REL * np.abs(S0).max()
    M = conditioned(rng, 8, 11, 1e3)
    M[3] = conditioned(rng, 1, 11, 1e17)[0]  # beyond TANGENT_CONDITION: the pseudo-inverse
    M[5, :, 4] = 0.0  # a zero column: a zero pivot
    inverse, inverse0 = solve.bordered_inverse(M, compiled=True), solve.bordered_inverse(M)
    for i in range(len(M)):
        assert np.abs(inverse[i] - inverse0[i]).max() <= 1e-10 * np.abs(inverse0[i]).max(), i
    assert np.allclose(inverse[5], np.linalg.pinv(M[5], rcond=1e-12), rtol=0, atol=1e-12 * np.abs(inverse[5]).max())
