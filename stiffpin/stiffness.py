"""The linear algebra of the reference paper, apart from kinematics and I/O.

Klimchik, Pashkevich, Caro, Chablat (2012), "Stiffness matrix of manipulators with passive
joints: computational aspects". Every function here is pure NumPy and batched: arrays carry any
number of leading batch dimensions, so one call serves one configuration or a million.
(Longer than the other modules on purpose: it is the paper's section II in one place, to be read
beside it; the parts are small functions, one per equation.)

Shapes and conventions (see the README's conventions section):

- ``J_theta``: array, shape (..., 6, m), the spring Jacobian: column k maps a unit deflection of
  spring coordinate k to the endpoint twist (linear then angular, world-aligned axes at the
  endpoint) [m or 1 per unit of the coordinate].
- ``C_theta``: array, shape (m, m) or (..., m, m), the spring compliance K_theta^-1, block
  diagonal [m/N, rad/(N·m), ...].
- ``J_q``: array, shape (..., 6, n_q), the passive-joint Jacobian.
- Stiffness ``K``: array, shape (..., 6, 6) [N/m, N/rad, N·m/m, N·m/rad], mapping the twist
  (dx, dy, dz, drx, dry, drz) to the wrench (fx, fy, fz, mx, my, mz).

Every exact method returns the same matrix; they differ in cost and in what they need:

========== ================= ==============================================================
method     equation          needs
========== ================= ==============================================================
direct     (2)               the bordered matrix to be invertible (no redundant passive joint)
frobenius  (3)               rank J_theta = 6 and no redundant passive joint
recursive  (4), (7), (8)     rank J_theta = 6; redundant passive joints are skipped exactly
nullspace  N (N^T C0 N)^-1 N^T   only that springs and passive joints span every twist
naive      ref. [14]         not exact; see :func:`naive`
========== ================= ==============================================================
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from stiffpin import tolerances as tol
from stiffpin.batched import spd_inverse
from stiffpin.exceptions import MethodError, SingularityError
from stiffpin.spatial import point_transfer

#: See :data:`stiffpin.tolerances.GEOMETRIC_RTOL`.
GEOMETRIC_RTOL = tol.GEOMETRIC_RTOL

EXACT_METHODS = ("recursive", "nullspace", "frobenius", "direct")
METHODS = (*EXACT_METHODS, "naive")


def _t(a: np.ndarray) -> np.ndarray:
    """Transpose the last two axes."""
    return np.swapaxes(a, -1, -2)


def _sym(a: np.ndarray) -> np.ndarray:
    """Symmetric part; removes the round-off asymmetry of products like A B A^T."""
    return 0.5 * (a + _t(a))


def spring_compliance(J_theta: np.ndarray, C_theta: np.ndarray) -> np.ndarray:
    """Cartesian compliance of the springs alone, C0 = J_theta K_theta^-1 J_theta^T (eq. (2)).

    Returns
    -------
    array, shape (..., 6, 6) [m/N, rad/N, m/(N·m), rad/(N·m)], symmetric positive semidefinite.
    """
    if np.ndim(C_theta) == 2:
        # One contraction over the batch is cheaper than two stacked matmuls of small matrices.
        return _sym(np.einsum("...ik,kl,...jl->...ij", J_theta, C_theta, J_theta, optimize=True))
    return _sym(J_theta @ C_theta @ _t(J_theta))


def _inv_spd(a: np.ndarray, what: str) -> np.ndarray:
    """Inverse of a batch of symmetric positive definite matrices (:func:`stiffpin.batched.spd_inverse`)."""
    inverse, pivot = spd_inverse(a)
    if not np.all(pivot > 0):
        raise SingularityError(f"{what} is singular or not positive definite")
    return inverse


def stiffness_without_passive(J_theta: np.ndarray, C_theta: np.ndarray, scale: np.ndarray | None = None) -> np.ndarray:
    """K_C^0 = (J_theta K_theta^-1 J_theta^T)^-1, the chain's stiffness with its passive joints
    locked (first term of eq. (3)). Exists only where rank J_theta = 6 (Remark 1).

    Parameters
    ----------
    scale: array, shape (6,), the twist scaling used to judge the rank (default ones).

    Raises
    ------
    SingularityError: where rank J_theta < 6, judged geometrically (a Cholesky factorization
        alone often succeeds on a singular matrix through round-off).
    """
    if not np.all(spans_every_twist(J_theta, J_theta[..., :, :0], scale)):
        raise SingularityError("rank J_theta < 6: the springs alone do not span every twist, so K_C^0 does not exist (Remark 1); use method 'nullspace'")
    return _sym(_inv_spd(spring_compliance(J_theta, C_theta), "J_theta K_theta^-1 J_theta^T"))


def _require_independent_passive(J_q: np.ndarray, scale: np.ndarray | None, where: str) -> None:
    """Raise SingularityError when some passive column depends on the others (rank J_q < n_q)."""
    s = np.ones(6) if scale is None else np.asarray(scale, float)
    if J_q.shape[-1] and not np.all(independent_columns(J_q / s[:, None])):
        raise SingularityError(f"redundant passive joints (rank J_q < n_q): {where} is singular; use method 'recursive' or 'nullspace'")


def spans_every_twist(J_theta: np.ndarray, J_q: np.ndarray, scale: np.ndarray | None = None) -> np.ndarray:
    """Whether springs and passive joints together span every twist: rank [J_theta, J_q] = 6.

    Where they do not, the chain is rigid along some twist and its stiffness does not exist
    (only the compliance does). Judged geometrically, in scaled units, not on stiffness values.

    Parameters
    ----------
    scale: array, shape (6,), the twist scaling (see :func:`scaling`); default ones.

    Returns
    -------
    array of bool, shape (...).
    """
    s = np.ones(6) if scale is None else np.asarray(scale, float)
    batch = np.broadcast_shapes(J_theta.shape[:-2], J_q.shape[:-2])
    stacked = np.concatenate(
        [np.broadcast_to(J_q, (*batch, *J_q.shape[-2:])), np.broadcast_to(J_theta, (*batch, *J_theta.shape[-2:]))], axis=-1
    )
    return np.count_nonzero(independent_columns(stacked / s[:, None]), axis=-1) == 6


def _require_spanning(J_theta: np.ndarray, J_q: np.ndarray, scale: np.ndarray | None) -> None:
    if not np.all(spans_every_twist(J_theta, J_q, scale)):
        raise SingularityError(
            "springs and passive joints do not span every twist: the chain is rigid along some twist, "
            "so its stiffness is infinite there (only the compliance exists)"
        )


def direct(J_theta: np.ndarray, C_theta: np.ndarray, J_q: np.ndarray, scale: np.ndarray | None = None) -> np.ndarray:
    """Eq. (2): the upper-left 6x6 block of the inverse of the bordered matrix

    [[J_theta K_theta^-1 J_theta^T, J_q], [J_q^T, 0]].

    Parameters
    ----------
    scale: array, shape (6,), the twist scaling used to judge redundancy and span (default ones).

    Raises
    ------
    SingularityError: where the bordered matrix is singular (redundant passive joints, or
        springs and passive joints that do not span every twist). Judged geometrically before
        inverting, so a numerically singular matrix is never inverted.
    """
    _require_independent_passive(J_q, scale, "the bordered matrix of eq. (2)")
    _require_spanning(J_theta, J_q, scale)
    C0 = spring_compliance(J_theta, C_theta)
    n_q = J_q.shape[-1]
    batch = np.broadcast_shapes(C0.shape[:-2], J_q.shape[:-2])
    bordered = np.zeros((*batch, 6 + n_q, 6 + n_q))
    bordered[..., :6, :6] = C0
    bordered[..., :6, 6:] = J_q
    bordered[..., 6:, :6] = _t(J_q)
    try:
        inverse = np.linalg.inv(bordered)
    except np.linalg.LinAlgError as exc:
        raise SingularityError("the bordered matrix of eq. (2) is singular") from exc
    return _sym(inverse[..., :6, :6])


def frobenius(J_theta: np.ndarray, C_theta: np.ndarray, J_q: np.ndarray, scale: np.ndarray | None = None) -> np.ndarray:
    """Eq. (3): K_C = K0 - K0 J_q (J_q^T K0 J_q)^-1 J_q^T K0, all passive joints at once.

    Raises
    ------
    SingularityError: where rank J_theta < 6, or with redundant passive joints (judged
        geometrically on J_q scaled by ``scale``, before any inverse).
    """
    K0 = stiffness_without_passive(J_theta, C_theta, scale)
    if J_q.shape[-1] == 0:
        return K0
    _require_independent_passive(J_q, scale, "J_q^T K0 J_q of eq. (3)")
    K0_Jq = K0 @ J_q
    reduced = _t(J_q) @ K0_Jq
    try:
        correction = K0_Jq @ np.linalg.solve(reduced, _t(K0_Jq))
    except np.linalg.LinAlgError as exc:
        raise SingularityError("J_q^T K0 J_q of eq. (3) is singular (redundant passive joints)") from exc
    return _sym(K0 - correction)


def independent_columns(A: np.ndarray, rtol: float = GEOMETRIC_RTOL) -> np.ndarray:
    """Which columns of A add to the span of the columns before them.

    Parameters
    ----------
    A: array, shape (..., n, k). Scale the columns first so that their entries are comparable
        (see :func:`scaling`).
    rtol: a column is dependent when its part orthogonal to the previous columns is shorter than
        ``rtol`` times its own length.

    Returns
    -------
    array of bool, shape (..., k).
    """
    return column_basis(A, rtol)[2] > rtol


def column_basis(A: np.ndarray, rtol: float = GEOMETRIC_RTOL) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gram-Schmidt over the columns of A in order: an orthonormal basis of their span, and for
    each column the length of its part orthogonal to the previous independent columns, relative
    to its own length (0 for a zero column).

    A column is dependent where that ratio is at most ``rtol``. Each column is projected on the
    basis found so far only, which holds at most n vectors (A has n rows), so the cost grows
    linearly with the number of columns; the directions that join the basis are projected twice
    (classical Gram-Schmidt with re-orthogonalisation).

    Returns
    -------
    basis: array, shape (..., n, s), s = min(k, n): with k <= n, slot i is column i's direction
        (zero where it is dependent); with more columns than rows, the slots fill in the order
        of the independent columns (zero beyond the rank).
    filled: array of bool, shape (..., s), the non-zero slots.
    ratio: array, shape (..., k), in [0, 1].
    """
    n, k = A.shape[-2:]
    batch = A.shape[:-2]
    tiny = tol.TINY
    s = min(k, n)
    if k == 0:
        return np.zeros((*batch, n, 0)), np.zeros((*batch, 0), bool), np.zeros((*batch, 0))
    # The batch last, so each step is a few whole-batch operations on the slots filled so far
    # (at most n), and a batch whose basis is complete stops early.
    flat = np.ascontiguousarray(np.moveaxis(A.reshape(-1, n, k), 0, -1))  # (n, k, m)
    m = flat.shape[-1]
    basis = np.zeros((n, s, m))
    count = np.zeros(m, dtype=int)
    residual = np.zeros((k, m))
    norm0 = np.sqrt(np.einsum("nkm,nkm->km", flat, flat))
    threshold = rtol * norm0
    filled = 0  # slots in use in some row
    for i in range(k):
        col = flat[:, i]
        if filled:
            # One projection decides (a dependent column's residual is then round-off of the
            # orthonormal basis); a second one refines the columns that join the basis.
            col = col - np.einsum("njm,jm->nm", basis[:, :filled], np.einsum("njm,nm->jm", basis[:, :filled], col))
        norm = residual[i] = np.sqrt(np.einsum("nm,nm->m", col, col))
        new = norm > threshold[i]
        if filled == n:
            new &= count < n
        if new.any():
            if filled:
                col -= np.einsum("njm,jm->nm", basis[:, :filled], np.einsum("njm,nm->jm", basis[:, :filled], col))
                norm = np.sqrt(np.einsum("nm,nm->m", col, col))
            direction = col / np.where(new, norm, 1.0)
            if k <= n:
                basis[:, i] = np.where(new, direction, 0.0)  # slot i is column i's
                filled = i + 1
            else:
                slot = np.where(new, count, n)  # n: no slot
                for j in range(min(filled + 1, n)):
                    here = slot == j
                    if here.any():
                        basis[:, j] = np.where(here, direction, basis[:, j])
                filled = int((count + new).max())
            count += new
            if filled == n and count.min() == n:
                break  # every row spans every direction: the remaining columns are dependent
    ratio = residual / np.maximum(norm0, tiny)
    basis = np.moveaxis(basis, -1, 0).reshape(*batch, n, s)
    if k <= n:
        filled_slots = np.moveaxis(ratio, -1, 0).reshape(*batch, k) > rtol
    else:
        filled_slots = (np.arange(n) < count[:, None]).reshape(*batch, n)
    return basis, filled_slots, np.moveaxis(ratio, -1, 0).reshape(*batch, k)


def passive_reduction_step(K: np.ndarray, J_q: np.ndarray) -> np.ndarray:
    """One step of eq. (4): K - K J (J^T K J)^-1 J^T K for a group of passive columns J.

    With a single column this is eq. (7): K - u u^T / mu with u = K J, mu = J^T K J; with a
    column of the identity (a 'trivial' passive joint, section IV.B) it is eq. (8).

    Parameters
    ----------
    K: array, shape (..., 6, 6) (floats, or SymPy expressions in an object array).
    J_q: array, shape (..., 6, g), the group's columns.
    """
    if J_q.shape[-1] == 1:
        return _rank_one_step(K, J_q[..., 0])
    KJ = K @ J_q
    return K - KJ @ np.linalg.solve(_t(J_q) @ KJ, _t(KJ))


def _rank_one_step(K: np.ndarray, col: np.ndarray, step: np.ndarray | None = None) -> np.ndarray:
    """Eq. (7): K - u u^T / mu with u = K col and mu = col^T u. With ``step`` (bool, shape (...)),
    only where it holds and mu > 0 (elsewhere K is kept: a redundant column removes nothing).
    """
    u = (K @ col[..., :, None])[..., 0]
    mu = (col[..., None, :] @ u[..., :, None])[..., 0, 0]
    if step is None:
        return K - u[..., :, None] * u[..., None, :] / mu[..., None, None]
    step = step & (mu > 0)
    weight = np.where(step, 1.0 / np.where(step, mu, 1.0), 0.0)
    return K - (u * weight[..., None])[..., :, None] * u[..., None, :]


def trivial_reduction_step(K: np.ndarray, p: int) -> np.ndarray:
    """Eq. (8): K_jk - K_jp K_pk / K_pp, for a passive joint whose J_q column is e_p."""
    col = K[..., :, p]
    return K - col[..., :, None] * col[..., None, :] / K[..., p, p][..., None, None]


def recursive(
    J_theta: np.ndarray,
    C_theta: np.ndarray,
    J_q: np.ndarray,
    groups: Sequence[Sequence[int]] | None = None,
    independent: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. (4) by groups of passive columns, or eq. (7) column by column (the default).

    Parameters
    ----------
    groups: the passive columns taken together at each step, e.g. ``[[0, 1], [2]]``; default one
        column a step (the Corollary). Order does not matter (the Proposition).
    independent: array of bool, shape (..., n_q); columns marked False are redundant passive
        joints (their motion is already free) and are skipped, which is exact. Only used when
        stepping column by column. Default: :func:`independent_columns` of J_q as given (scale
        J_q first when its units mix, or pass the flags).

    Raises
    ------
    SingularityError: where rank J_theta < 6 (use :func:`nullspace`), or with ``groups`` and
        redundant passive joints.
    """
    K = stiffness_without_passive(J_theta, C_theta)
    n_q = J_q.shape[-1]
    if groups is None and independent is None and n_q:
        # Never divide by a round-off mu: a dependent column's mu is zero in exact arithmetic.
        independent = independent_columns(J_q)
    if groups is None:
        return reduce_passive(K, J_q, independent)
    _require_independent_passive(J_q, None, "J_q^T K J_q of eq. (4)")
    for group in groups:
        K = passive_reduction_step(K, J_q[..., :, list(group)])
    return _sym(K)


def reduce_passive(K0: np.ndarray, J_q: np.ndarray, independent: np.ndarray | None = None) -> np.ndarray:
    """Eq. (7) applied column by column to K_C^0: the passive-joint reduction of eq. (4).

    Parameters
    ----------
    K0: array, shape (..., 6, 6), the stiffness with the passive joints locked.
    independent: array of bool, shape (..., n_q); columns marked False (redundant passive
        joints) are skipped, which is exact. Default: every column is applied.
    """
    K = K0
    for i in range(J_q.shape[-1]):
        if independent is not None and not independent[..., i].any():
            continue  # redundant everywhere in the batch: nothing to remove
        step = independent[..., i] if independent is not None else np.ones(np.broadcast_shapes(K.shape[:-2], J_q.shape[:-2]), bool)
        K = _rank_one_step(K, J_q[..., :, i], step)
    return _sym(K)


def nullspace(J_theta: np.ndarray, C_theta: np.ndarray, J_q: np.ndarray,
              scale: np.ndarray | None = None) -> np.ndarray:
    """K_C = N (N^T C0 N)^-1 N^T with N a basis of the wrenches the passive joints cannot move
    (null(J_q^T)).

    The formulation needs no K_C^0, so it is exact when rank J_theta < 6 (e.g. a leg whose only
    springs are too few to hold it without its passive joints) and with redundant passive
    joints. It needs only that springs and passive joints together span every twist.

    Parameters
    ----------
    scale: array, shape (6,), the twist scaling used to judge which passive columns are
        independent (default: ones). See :func:`scaling`.

    Raises
    ------
    SingularityError: where the chain is rigid along some twist (springs and passive joints do
        not span every twist, judged geometrically by :func:`spans_every_twist`), so that
        N^T C0 N is singular.
    """
    _require_spanning(J_theta, J_q, scale)
    C0 = spring_compliance(J_theta, C_theta)
    N = wrench_basis(J_q, scale)
    n_q = J_q.shape[-1]
    if n_q == 0:
        return _sym(_inv_spd(C0, "J_theta K_theta^-1 J_theta^T"))
    inner = _t(N) @ C0 @ N
    # Columns of N beyond its rank are zero; pad them with the identity so the inverse exists.
    rank = np.count_nonzero(np.linalg.norm(N, axis=-2) > 0, axis=-1)
    pad = np.arange(6) >= rank[..., None]
    inner = inner + pad[..., :, None] * np.eye(6) * pad[..., None, :]
    inner_inv = _inv_spd(_sym(inner), "N^T C0 N (springs and passive joints leave a rigid twist)")
    inner_inv = np.where(pad[..., :, None] | pad[..., None, :], 0.0, inner_inv)
    return _sym(N @ inner_inv @ _t(N))


def inverse_gram(A: np.ndarray) -> np.ndarray:
    """(A A^T)^-1 without forming A A^T, for A of shape (..., n, m) with m >= n, full row rank.

    Householder QR of A^T with its rows sorted by decreasing length, A^T = Q R, gives
    (A A^T)^-1 = R^-1 R^-T. Row-sorted Householder QR is accurate row by row (Powell and Reid),
    so columns of A of wildly different lengths (springs from 1e-2 to 1e12 in one chain) cost no
    accuracy, where forming and inverting A A^T loses a factor of its condition number.
    """
    At = _t(A)
    order = np.argsort(-np.linalg.norm(At, axis=-1), axis=-1)
    R = np.linalg.qr(np.take_along_axis(At, order[..., :, None], axis=-2), mode="r")
    R_inv = np.linalg.solve(R, np.broadcast_to(np.eye(R.shape[-1]), R.shape))
    return R_inv @ _t(R_inv)


def nullspace_factored(J_theta: np.ndarray, C_theta_factor: np.ndarray, J_q: np.ndarray,
                       scale: np.ndarray | None = None) -> np.ndarray:
    """The null-space form K_C = N (N^T C0 N)^-1 N^T evaluated without forming C0.

    With C_theta = L L^T (``C_theta_factor`` = L, block lower triangular) and A = N^T J_theta L,
    N^T C0 N = A A^T is inverted by :func:`inverse_gram`, and N comes from
    :func:`wrench_basis` (Gram-Schmidt, re-orthogonalised, on the scaled J_q). Slower than :func:`nullspace` but accurate to a few
    ulps of |K| where C0 is ill-conditioned: spring stiffnesses spread over many decades, or
    passive joints close to dependent (a wrist near gimbal lock), where eq. (7) loses about
    eps * cond(J_q)^2.

    Raises
    ------
    SingularityError: where springs and passive joints do not span every twist.
    """
    _require_spanning(J_theta, J_q, scale)
    N = wrench_basis(J_q, scale)
    rank = np.count_nonzero(np.linalg.norm(N, axis=-2) > 0, axis=-1)
    pad = (np.arange(6) >= rank[..., None]).astype(float)
    A = _t(N) @ J_theta @ C_theta_factor
    # Rows of A beyond the rank are zero: append identity rows there so that A A^T is invertible.
    A = np.concatenate([A, pad[..., :, None] * np.eye(6)], axis=-1)
    inner_inv = inverse_gram(A) * (1.0 - pad[..., :, None]) * (1.0 - pad[..., None, :])
    return _sym(N @ inner_inv @ _t(N))


def nullspace_complement(J_theta: np.ndarray, C_theta: np.ndarray, A: np.ndarray,
                         passive_positions: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """The null-space form where the passive columns sit in a square matrix A whose other
    columns complete them to a basis of twists (a parallel leg's Jacobian over all its joints).

    Then null(J_q^T) is spanned by the columns of A^-T at the other positions (they satisfy
    N^T A = the rows of the identity there, so N^T J_q = 0), and K_C = N (N^T C0 N)^-1 N^T:
    one small solve per configuration, no K_C^0 and no Gram-Schmidt.

    Parameters
    ----------
    A: array, shape (..., 6, 6), invertible; J_q = A[..., :, passive_positions].
    passive_positions: the passive joints' columns in A.

    Returns
    -------
    K: array, shape (..., 6, 6); ok: array of bool, shape (...): False where A or N^T C0 N is
    singular or ill-conditioned (then use :func:`nullspace`).
    """
    n = A.shape[-1]
    others = [i for i in range(n) if i not in set(passive_positions)]
    E = np.zeros((n, len(others)))
    E[others, np.arange(len(others))] = 1.0
    try:
        N = np.linalg.solve(_t(A), np.broadcast_to(E, (*A.shape[:-2], n, len(others))))
    except np.linalg.LinAlgError:
        return np.full(A.shape[:-2] + (6, 6), np.nan), np.zeros(A.shape[:-2], bool)
    JtN = _t(J_theta) @ N
    inner = _t(JtN) @ (C_theta @ JtN)
    finite = np.all(np.isfinite(N), axis=(-2, -1))
    if len(others) == 1:
        # One wrench direction v (a Gough leg: along the leg): K = w w^T with
        # w = v / sqrt(v^T C0 v), exactly symmetric as written.
        s = inner[..., 0, 0]
        ok = (s > 0) & finite
        w = N[..., :, 0] / np.sqrt(np.where(ok, s, np.nan))[..., None]
        return w[..., :, None] * w[..., None, :], ok
    inner_inv, pivot = spd_inverse(_sym(inner))
    ok = (pivot > tol.PIVOT_TOLERANCE) & finite
    K = N @ inner_inv @ _t(N)
    return _sym(K), ok


def wrench_basis(J_q: np.ndarray, scale: np.ndarray | None = None) -> np.ndarray:
    """An orthonormal-in-scaled-units basis of null(J_q^T), the wrenches a chain can resist.

    Returns
    -------
    array, shape (..., 6, 6): the first 6 - rank(J_q) columns span null(J_q^T); the remaining
    columns are zero. Wrenches are in SI units (the basis is unscaled back).
    """
    s = np.ones(6) if scale is None else np.asarray(scale, float)
    n_q = J_q.shape[-1]
    batch = J_q.shape[:-2]
    # Gram-Schmidt over [scaled J_q, e_1..e_6]: the slots past J_q's rank span its complement.
    stacked = np.concatenate([J_q / s[:, None], np.broadcast_to(np.eye(6), (*batch, 6, 6))], axis=-1)
    basis, _, ratio = column_basis(stacked, GEOMETRIC_RTOL)
    rank = np.count_nonzero(ratio[..., :n_q] > GEOMETRIC_RTOL, axis=-1)
    # Move those slots first; the ones that wrap around are J_q's directions and are zeroed.
    order = (np.arange(6) + rank[..., None]) % 6
    complement = np.take_along_axis(basis, order[..., None, :], axis=-1)
    complement = complement * (np.arange(6) < 6 - rank[..., None])[..., None, :]
    # A twist scaled by 1/s pairs with a wrench scaled by s: null(J_q^T) = s * null((J_q/s)^T).
    return complement / s[:, None]


def naive(J_theta: np.ndarray, K_theta: np.ndarray, J_q: np.ndarray,
          released: Sequence[int]) -> np.ndarray:
    """The method of the paper's ref. [14]: zero the passive rows and columns of K_theta.

    For comparison only. It is exact only when K_theta is diagonal (section I): with coupled
    springs it keeps the coupling terms of the released coordinates instead of the Schur
    complement of eq. (8).

    Each passive joint must coincide with a coordinate of a 6-D spring (same point, axis along an
    axis of the spring frame); ``released`` lists those spring coordinates (indices into the
    columns of J_theta). Zeroing their rows and columns makes them free, which the passive joint
    already is, so the released coordinates leave J_theta and the remaining principal submatrix
    of K_theta is used as it stands.

    Parameters
    ----------
    K_theta: array, shape (m, m), the spring stiffness.
    released: the spring coordinates replaced by passive joints, one per column of J_q.
    """
    released = list(released)
    if len(released) != J_q.shape[-1]:
        raise MethodError("naive needs one released spring coordinate per passive joint")
    keep = [k for k in range(J_theta.shape[-1]) if k not in set(released)]
    K_kept = K_theta[np.ix_(keep, keep)]
    C_kept = np.linalg.inv(K_kept)
    return nullspace(J_theta[..., :, keep], C_kept, J_q)


def solve(method: str, J_theta: np.ndarray, C_theta: np.ndarray, J_q: np.ndarray,
          scale: np.ndarray | None = None, independent: np.ndarray | None = None) -> np.ndarray:
    """Dispatch to one of the exact methods by name."""
    if method == "recursive":
        return recursive(J_theta, C_theta, J_q, independent=independent)
    if method == "nullspace":
        return nullspace(J_theta, C_theta, J_q, scale)
    if method == "frobenius":
        return frobenius(J_theta, C_theta, J_q, scale)
    if method == "direct":
        return direct(J_theta, C_theta, J_q, scale)
    raise MethodError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}")


# -- Parallel robots (section III) -------------------------------------------------------------


def shift_reference(K: np.ndarray, old_point: np.ndarray, new_point: np.ndarray) -> np.ndarray:
    """Re-express a stiffness from one reference point to another (eqs. (5)-(6)), same axes.

    K_new = J_v^-T K_old J_v^-1 with v = old_point - new_point; J_v^-1 is eq. (6) with -v.

    Parameters
    ----------
    K: array, shape (..., 6, 6), stiffness at ``old_point``, world-aligned axes.
    old_point, new_point: arrays, shape (..., 3) [m], in the same world frame.
    """
    v = np.asarray(old_point, float) - np.asarray(new_point, float)
    Jv_inv = point_transfer(-v)
    return _sym(_t(Jv_inv) @ K @ Jv_inv)


def aggregate(K_legs: np.ndarray, v_legs: np.ndarray | None = None) -> np.ndarray:
    """Eq. (5): K = sum_i J_v^(i)-T K_C^(i) J_v^(i)-1 over the legs.

    Parameters
    ----------
    K_legs: array, shape (..., m, 6, 6), each leg's stiffness at its own end point.
    v_legs: array, shape (..., m, 3) [m], from the platform reference point to each leg's end
        point; None when the legs' stiffnesses are already at the reference point.
    """
    if v_legs is None:
        return _sym(K_legs.sum(axis=-3))
    Jv_inv = point_transfer(-np.asarray(v_legs, float))
    return _sym((_t(Jv_inv) @ K_legs @ Jv_inv).sum(axis=-3))


def scaling(characteristic_length: float) -> np.ndarray:
    """The twist scaling D = diag(l, l, l, 1, 1, 1) [m, m, m, 1, 1, 1]: a twist t = D t_s with
    t_s = (v / l, omega) dimensionless. Stiffness in scaled units is D K D [N·m].
    """
    return np.array([characteristic_length] * 3 + [1.0] * 3)
