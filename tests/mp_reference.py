"""Eq. (2) of Klimchik et al. (2012), the bordered inverse, in 50-digit mpmath: the reference of
tests/test_degenerate.py and tests/test_fuzz.py, from the very Jacobians stiffpin used (float64
values are exact binary numbers, so the reference differs from stiffpin only in the arithmetic).
"""

from __future__ import annotations

import mpmath
import numpy as np

from stiffpin.stiffness import scaling

DIGITS = 50


def mp_matrix(a: np.ndarray) -> mpmath.matrix:
    """``a`` as an mpmath matrix, each float64 entry exactly."""
    return mpmath.matrix([[mpmath.mpf(float(x)) for x in row] for row in np.atleast_2d(a)])


def eq2_mpmath(J_theta: np.ndarray, K_theta: np.ndarray, J_q: np.ndarray) -> np.ndarray:
    """Eq. (2) at 50 digits: the upper-left 6x6 block of [[J_theta K_theta^-1 J_theta^T, J_q], [J_q^T, 0]]^-1."""
    with mpmath.workdps(DIGITS):
        Jt, Jq = mp_matrix(J_theta), mp_matrix(J_q) if J_q.shape[1] else None
        C0 = Jt * mpmath.inverse(mp_matrix(K_theta)) * Jt.T
        n_q = J_q.shape[1]
        B = mpmath.zeros(6 + n_q, 6 + n_q)
        for i in range(6):
            for j in range(6):
                B[i, j] = C0[i, j]
            for k in range(n_q):
                B[i, 6 + k] = B[6 + k, i] = Jq[i, k]
        inverse = mpmath.inverse(B)
        return np.array([[float(inverse[i, j]) for j in range(6)] for i in range(6)])


def eigenvalues_mpmath(K: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Eigenvalues of D K D at 50 digits, ascending."""
    with mpmath.workdps(DIGITS):
        Ks = mp_matrix(D[:, None] * K * D[None, :])
        return np.sort(np.array([float(mpmath.re(v)) for v in mpmath.eigsy(Ks)[0]]))


def scaled_error(K: np.ndarray, K_ref: np.ndarray, length: float) -> float:
    """max |D (K - K_ref) D| / max |D K_ref D|: translations and rotations on one scale."""
    D = scaling(length)
    return float(np.abs(D[:, None] * (K - K_ref) * D[None, :]).max() / np.abs(D[:, None] * K_ref * D[None, :]).max())
