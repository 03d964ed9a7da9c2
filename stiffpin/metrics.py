"""The result metrics, batched: rank, wrench and free-motion bases, condition, principal
stiffnesses, deflection.

One implementation for one configuration and for a million: every function takes stiffness
matrices ``K`` of shape (N, 6, 6) [N/m, N/rad, N·m/m, N·m/rad] over a leading batch axis N.
:class:`stiffpin.analysis.StiffnessResult` calls them with N = 1, the workspace maps
(:mod:`stiffpin.maps`) on chunks of grid points, so a map's point and the analysis of that point
are one computation.

Rank and free motions are judged geometrically, not from the stiffness values: a chain's
stiffness is singular exactly along the twists its passive joints allow (Remark 3), a parallel
robot's along the twists every leg allows. Both are decided on a basis of the wrenches the robot
resists, in scaled units: with D = diag(l, l, l, 1, 1, 1) (``scale``, see
:func:`stiffpin.stiffness.scaling`) a twist is t = D t_s and a wrench w = D^-1 w_s, so N/m and
N·m/rad are compared on one scale and stiffness values from 1e-2 to 1e12 do not blur the rank.

Pure NumPy. Also here: the checks on the inputs every metric shares (a wrench; joint values
against their limits).
"""

from __future__ import annotations

import numpy as np

from stiffpin import tolerances as tol
from stiffpin.batched import ELEMENTWISE_MIN_BATCH, cholesky_factor
from stiffpin.exceptions import ConfigurationError
from stiffpin.spatial import canonical_eigenvectors, wrap_angle

#: Relative tolerance on singular values of scaled, orthonormal-ish bases for rank decisions.
RANK_RTOL = tol.RANK_RTOL
#: Largest wrench component accepted [N, N·m]: beyond it deflections and spring energies
#: overflow float64 (and a linear stiffness means nothing long before).
MAX_WRENCH = 1e100
#: How far past a joint limit [rad or m] a joint value still counts as within it: the inverse
#: kinematics' round-off, not a tolerance on the limits (every limit check uses it, the
#: inverse kinematics of :mod:`stiffpin.parallel` included).
JOINT_LIMIT_TOLERANCE = 1e-9
#: A chain leaves a twist rigid where the smallest singular value of its joint columns (scaled
#: units, each column of unit length) is at most this fraction of the largest
#: (:func:`rigid_twists`). Within it the stiffness matrix loses about eps / RIGID_RTOL = 2e-10 of
#: its norm (eps times the condition of J); beyond it only the compliance is accurate.
RIGID_RTOL = tol.RIGID_RTOL
#: A free twist's block part (translation or rotation, scaled units) shorter than this fraction
#: of the whole twist is round-off: that block has no free direction there.
ZERO_STIFFNESS_RTOL = 1e-9
_TINY = tol.TINY
#: A wrench whose part along the free motions exceeds this fraction of it drives them.
FREE_PUSH_RTOL = 1e-9


def checked_wrench(wrench) -> np.ndarray:
    """A wrench (fx, fy, fz, mx, my, mz) [N, N·m] as an array of shape (6,).

    Raises
    ------
    ConfigurationError: when it is not 6 finite numbers, or a component exceeds
        :data:`MAX_WRENCH`.
    """
    try:
        w = np.asarray(wrench, float)
    except (TypeError, ValueError):
        raise ConfigurationError(f"a wrench is 6 numbers: fx fy fz mx my mz [N, N·m], got {wrench!r}") from None
    if w.shape != (6,) or not np.all(np.isfinite(w)):
        raise ConfigurationError("a wrench is 6 finite numbers: fx fy fz mx my mz [N, N·m]")
    if np.abs(w).max() > MAX_WRENCH:
        raise ConfigurationError(f"a wrench component of {np.abs(w).max():g} exceeds {MAX_WRENCH:g} [N, N·m]; deflections would overflow")
    return w


def within_limits(Q: np.ndarray, lower: np.ndarray, upper: np.ndarray, periodic: np.ndarray | None = None) -> np.ndarray:
    """Which configurations keep every limited joint value within its limits.

    Parameters
    ----------
    Q: array, shape (N, n), joint values [rad or m].
    lower, upper: arrays, shape (n,), the limits; a value whose limits are not both finite, or
        whose upper limit is not above the lower, is not limited.
    periodic: array of bool, shape (n,), the revolute angles: within the limits when some
        value + 2πk is (default: none).

    Returns
    -------
    array of bool, shape (N,), with :data:`JOINT_LIMIT_TOLERANCE` past each limit allowed.
    """
    limited = np.isfinite(lower) & np.isfinite(upper) & (upper > lower)
    values = Q[:, limited]
    low, high = lower[limited] - JOINT_LIMIT_TOLERANCE, upper[limited] + JOINT_LIMIT_TOLERANCE
    inside = (values >= low) & (values <= high)
    if periodic is not None and np.any(periodic[limited]) and not inside.all():
        # Each angle by whole turns into its limits where a turn fits (one rule: spatial.wrap_angle;
        # a value inside already it keeps, so with every value inside there is nothing to wrap).
        wrapped = wrap_angle(values, lower[limited], upper[limited], JOINT_LIMIT_TOLERANCE)
        values = np.where(periodic[limited], wrapped, values)
        inside = (values >= low) & (values <= high)
    return np.all(inside, axis=1)


def scaled(K: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """D K D [N·m]: the stiffness in scaled units, shape (N, 6, 6)."""
    return scale[None, :, None] * K * scale[None, None, :]


def wrench_spaces(W: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The resisted wrenches in scaled units and their number, the rank.

    Parameters
    ----------
    W: array, shape (N, 6, k) [N, N·m], wrenches spanning what each item resists (a chain's
        null(J_q^T), a parallel robot's legs' together); zero columns are allowed.
    scale: array, shape (6,), D.

    Returns
    -------
    U: array, shape (N, 6, 6), orthonormal: the left singular vectors of D W; the first
        ``rank`` columns span the resisted wrenches (scaled), the others the free twists (scaled).
    rank: array of int, shape (N,): singular values above :data:`RANK_RTOL` times the largest.
    """
    n, _, k = W.shape
    if k == 0:
        return np.broadcast_to(np.eye(6), (n, 6, 6)).copy(), np.zeros(n, dtype=int)
    U, S, _ = np.linalg.svd(W * scale[None, :, None], full_matrices=True)
    rank = np.sum(S > RANK_RTOL * S.max(axis=1, keepdims=True), axis=1)
    return U, rank


def bases(U: np.ndarray, rank: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The resisted wrenches and the free twists in SI units, from :func:`wrench_spaces`.

    Returns
    -------
    wrenches: array, shape (N, 6, 6) [N, N·m]: the first ``rank`` columns are a basis of the
        resisted wrenches (orthonormal in scaled units), the others zero.
    free: array, shape (N, 6, 6) [m, rad]: the first ``6 - rank`` columns are unit free twists
        (orthogonal in scaled units), the others zero.
    """
    column = np.arange(6)
    wrenches = U / scale[None, :, None] * (column < rank[:, None])[:, None, :]
    return wrenches, trailing_twists(U, rank, scale)


def trailing_twists(U: np.ndarray, rank: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Columns ``rank..5`` of an orthonormal (scaled) basis ``U``, shape (N, 6, 6), as unit twists
    [m, rad] in SI, moved first (as :func:`stiffpin.stiffness.wrench_basis` orders its slots);
    the columns from ``6 - rank`` on are zero.
    """
    column = np.arange(6)
    twists = U * scale[None, :, None]  # twists t = D t_scaled
    twists = twists / np.linalg.norm(twists, axis=1, keepdims=True)
    order = (column + rank[:, None]) % 6
    return np.take_along_axis(twists, order[:, None, :], axis=2) * (column < 6 - rank[:, None])[:, None, :]


def span_rank(S: np.ndarray) -> np.ndarray:
    """The rank of a span from the singular values S (shape (..., k), descending) of its columns,
    scaled and of unit length: those above :data:`RIGID_RTOL` times the largest.
    """
    return np.sum(S > RIGID_RTOL * np.maximum(S[..., :1], _TINY), axis=-1)


def rigid_twists(J: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The twists a chain cannot follow: the complement of the span of its joint columns.

    Decided geometrically, as free motions are: the columns of J (springs and passive joints
    together) in scaled units, each normalised to unit length, and their singular values; the
    span loses a direction where a singular value is at most :data:`RIGID_RTOL` times the
    largest. Spring values play no part, so a soft spring never reads as a rigid twist.

    Parameters
    ----------
    J: array, shape (N, 6, k) [m, 1], the columns of J_theta and J_q, world-aligned axes at
        the chain's frame.
    scale: array, shape (6,), D.

    Returns
    -------
    rank: array of int, shape (N,), the rank of the span (6: nothing is rigid).
    rigid: array, shape (N, 6, 6) [m, rad]: the first ``6 - rank`` columns are unit twists
        (orthogonal in scaled units) the chain's frame cannot follow; the others zero.
    """
    n, _, k = J.shape
    if k == 0:
        return np.zeros(n, dtype=int), trailing_twists(np.broadcast_to(np.eye(6), (n, 6, 6)).copy(), np.zeros(n, dtype=int), scale)
    A = J / scale[None, :, None]
    norms = np.linalg.norm(A, axis=1, keepdims=True)
    A = A / np.where(norms > 0, norms, 1.0)
    rank = np.full(n, 6)
    rigid = np.zeros((n, 6, 6))
    check = np.nonzero(~surely_spanning(A))[0] if n >= ELEMENTWISE_MIN_BATCH and k >= 6 else np.arange(n)
    if check.size:
        U, S, _ = np.linalg.svd(A[check], full_matrices=True)
        rank[check] = span_rank(S)
        rigid[check] = trailing_twists(U, rank[check], scale)
    return rank, rigid


def surely_spanning(A: np.ndarray, rtol: float = RIGID_RTOL) -> np.ndarray:
    """A cheap sufficient test that columns A (N, 6, k), scaled and of unit length, span every
    twist with sigma_min / sigma_max > ``rtol`` (default :data:`RIGID_RTOL`; the bound holds for
    any columns, and ``rtol`` far above round-off keeps it sound): shape (N,) of bool.

    With G = A A^T (eigenvalues lambda_i = sigma_i^2), det G <= lambda_min (tr G / 5)^5 (the
    other five eigenvalues' product at most their mean's fifth power, their sum at most tr G) and
    lambda_max <= tr G, so 5^5 det G / (tr G)^6 <= (sigma_min / sigma_max)^2: where that bound
    already exceeds rtol^2 the span is full, and only the other items need a singular value
    decomposition. det G comes from a batched Cholesky factor (:func:`stiffpin.batched.cholesky_factor`).
    """
    G = np.einsum("nik,njk->nij", A, A)
    L, relative = cholesky_factor(G)
    diagonal = np.stack([L[i, i] for i in range(6)])  # (6, N)
    with np.errstate(divide="ignore", invalid="ignore"):
        log_det = 2.0 * np.log(diagonal).sum(axis=0)
        log_trace = np.log(np.einsum("nii->n", G))
    return (relative > 0) & np.isfinite(log_det) & (log_det + 5.0 * np.log(5.0) - 6.0 * log_trace > 2.0 * np.log(rtol))


def condition(K: np.ndarray, U: np.ndarray, rank: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Condition number of D K D on the wrenches each item resists, shape (N,).

    The ratio of the extreme eigenvalues of B^T D K D B, B the first ``rank`` columns of ``U``
    (:func:`wrench_spaces`); ``inf`` at rank 0 or where the smallest is not positive.
    """
    out = np.full(K.shape[0], np.inf)
    for sel, _, M in resisted_blocks(K, U, rank, scale):
        ev = np.linalg.eigvalsh(M)
        out[sel] = np.where(ev[:, 0] > 0, ev[:, -1] / np.where(ev[:, 0] > 0, ev[:, 0], 1.0), np.inf)
    return out


def resisted_blocks(K: np.ndarray, U: np.ndarray, rank: np.ndarray, scale: np.ndarray):
    """For each rank r > 0 in the batch: the items ``sel``, B = U[sel][:, :, :r] (orthonormal
    scaled resisted wrenches) and M = B^T D K D B (symmetrised), shape (len(sel), r, r).
    """
    Ks = scaled(K, scale)
    for r in np.unique(rank):
        if r == 0:
            continue
        sel = np.nonzero(rank == r)[0]
        B = U[sel][:, :, :r]
        M = np.swapaxes(B, 1, 2) @ Ks[sel] @ B
        yield sel, B, 0.5 * (M + np.swapaxes(M, 1, 2))


def factor_condition(H: np.ndarray, U: np.ndarray, rank: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Condition number of D K D on the resisted wrenches from a compliance factor, shape (N,).

    With B the first ``rank`` columns of ``U`` and G = B^T D^-1 H, the compliance on the resisted
    wrenches is G G^T, the inverse of B^T D K D B: the condition is (s_max / s_min)^2 over G's
    singular values. Finite wherever the stiffness exists; ``inf`` at rank 0.
    """
    out = np.full(H.shape[0], np.inf)
    Hs = H / scale[None, :, None]
    for r in np.unique(rank):
        if r == 0:
            continue
        sel = np.nonzero(rank == r)[0]
        s = np.linalg.svd(np.swapaxes(U[sel][:, :, :r], 1, 2) @ Hs[sel], compute_uv=False)[:, :r]
        out[sel] = np.where(s[:, -1] > 0, (s[:, 0] / np.where(s[:, -1] > 0, s[:, -1], 1.0)) ** 2, np.inf)
    return out


def principal_stiffnesses(K: np.ndarray, scale: np.ndarray, U: np.ndarray | None = None, rank: np.ndarray | None = None,
                          factor: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Eigen-decomposition of D K D.

    With ``U``, ``rank`` (:func:`wrench_spaces`) and ``factor`` (H, H H^T the compliance on the
    resisted wrenches), read from the compliance: 0 along the free twists, and 1 / sigma_i^2 for
    the singular values of P D^-1 H, P projecting out the free twists (scaled units), so that the
    small eigenvalues are as accurate as the factor. Without them, ``eigh`` of D K D.

    Returns
    -------
    values: array, shape (N, 6), ascending, in scaled units [N·m per rad^2] (a translational
        stiffness k [N/m] appears as k l^2).
    twists: array, shape (N, 6, 6), column i the (unit, scaled-length) twist of value i in SI.
    """
    if factor is None or U is None or rank is None:
        values, vectors = np.linalg.eigh(scaled(K, scale))
        return values, vectors * scale[None, :, None]
    Qf, _ = np.linalg.qr(_scaled_free_twists(U, rank, scale))
    Qf = Qf * (np.arange(6) < 6 - rank[:, None])[:, None, :]
    P = np.eye(6) - Qf @ np.swapaxes(Qf, 1, 2)
    Y, S, _ = np.linalg.svd(P @ (factor / scale[None, :, None]), full_matrices=True)
    S = np.concatenate([S, np.zeros((S.shape[0], max(0, 6 - S.shape[1])))], axis=1)[:, :6]
    values, twists = _ascending(S, Y, np.arange(6) < rank[:, None])
    return values, twists * scale[None, :, None]


def _scaled_free_twists(U: np.ndarray, rank: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """The free twists of :func:`trailing_twists` in scaled units, each of unit length (zero columns kept)."""
    F = trailing_twists(U, rank, scale) / scale[None, :, None]
    return F / np.maximum(np.linalg.norm(F, axis=1, keepdims=True), _TINY)


def _ascending(S: np.ndarray, vectors: np.ndarray, resisted: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Stiffnesses 1 / S^2 where ``resisted`` (shape (N, k) of bool), 0 elsewhere, ascending (the
    zeros first), and the columns of ``vectors`` (N, n, k) in the same order.
    """
    with np.errstate(divide="ignore"):
        stiff = np.where(resisted, 1.0 / np.where(resisted, S, 1.0) ** 2, 0.0)
    order = np.argsort(np.where(resisted, stiff, -1.0), axis=1, kind="stable")
    return np.take_along_axis(stiff, order, axis=1), np.take_along_axis(vectors, order[:, None, :], axis=2)


def compliance_factor(K: np.ndarray, U: np.ndarray, rank: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """A factor H of the compliance on the wrenches each item resists, from its stiffness.

    With B the first ``rank`` columns of ``U`` (:func:`wrench_spaces`) and M = B^T D K D B =
    V diag(lambda) V^T, H = D B V diag(lambda)^-1/2: H H^T = D (D K D)^+ D is the compliance (K's
    pseudo-inverse in scaled units, in SI), exactly the inverse of K where rank = 6. An
    eigenvalue of M that round-off made non-positive is taken as eps times the largest.

    Returns
    -------
    array, shape (N, 6, 6) [m/sqrt(N), rad/sqrt(N·m)]; columns beyond ``rank`` are zero.
    """
    H = np.zeros((K.shape[0], 6, 6))
    for sel, B, M in resisted_blocks(K, U, rank, scale):
        ev, V = np.linalg.eigh(M)
        ev = np.maximum(ev, tol.EPS * np.maximum(ev[:, -1:], _TINY))
        H[sel, :, : B.shape[2]] = scale[None, :, None] * ((B @ V) / np.sqrt(ev)[:, None, :])
    return H


def schur_principal(K: np.ndarray, block: str, scale: np.ndarray | None = None, U: np.ndarray | None = None,
                    rank: np.ndarray | None = None, factor: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Principal stiffnesses of a block with the other block free: a Schur complement.

    ``block="translational"``: S = K_tt - K_tr K_rr^+ K_rt [N/m], the stiffness felt by a pure
    force at the reference point; ``"rotational"``: K_rr - K_rt K_tt^+ K_tr [N·m/rad].

    S is never formed from K's blocks (whose round-off a pseudo-inverse of a singular block would
    blow up). It is read from the compliance: S is zero along the block parts of the free twists
    (span V0, decided in scaled units relative to the whole twist) and, with P the projector on
    V0's complement, S^+ = P C_aa P, C = H H^T the compliance on the resisted wrenches. So the
    values are 1 / sigma_i^2 for the singular values sigma_i of P H_a: a small stiffness (a large
    compliance) is as accurate as the factor, never cut to 0 by a tolerance.

    Parameters
    ----------
    K: array, shape (N, 6, 6).
    block: ``"translational"`` or ``"rotational"``.
    scale: array, shape (6,), D (default ones).
    U, rank: from :func:`wrench_spaces` (default: from K's own eigen-decomposition in scaled
        units, rank relative to the largest eigenvalue, :data:`RANK_RTOL`).
    factor: array, shape (N, 6, p): H with H H^T the compliance on the resisted wrenches
        (default :func:`compliance_factor`; a serial chain passes J_theta L, exact).

    Returns
    -------
    values: array, shape (N, 3), ascending; exactly 0 along free directions only.
    vectors: array, shape (N, 3, 3), the directions (or axes) as columns.
    """
    if block not in ("translational", "rotational"):
        raise ValueError(f"block={block!r}; choose 'translational' or 'rotational'")
    a = slice(0, 3) if block == "translational" else slice(3, 6)
    scale = np.ones(6) if scale is None else np.asarray(scale, float)
    if U is None or rank is None:
        U, rank = stiffness_spaces(K, scale)
    H = compliance_factor(K, U, rank, scale) if factor is None else factor
    Y0, S0, _ = np.linalg.svd(_scaled_free_twists(U, rank, scale)[:, a, :], full_matrices=True)
    k0 = np.sum(S0 > ZERO_STIFFNESS_RTOL, axis=1)  # free directions in this block
    V0 = Y0 * (np.arange(3) < k0[:, None])[:, None, :]
    P = np.eye(3) - V0 @ np.swapaxes(V0, 1, 2)
    Y, S, _ = np.linalg.svd(P @ H[:, a, :], full_matrices=True)
    # Ascending stiffness: the free directions (V0, stiffness 0) first, then 1/sigma^2 with
    # sigma descending. The left singular vectors of P H_a beyond 3 - k0 span V0.
    values, vectors = _ascending(S[:, :3], Y[:, :, :3], np.arange(3) < 3 - k0[:, None])
    return values, canonical_eigenvectors(values, vectors)  # repeated values: directions aligned with the axes


def stiffness_spaces(K: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For a stiffness given without its geometry: U and rank from the eigen-decomposition of
    D K D (rank: eigenvalues above :data:`RANK_RTOL` times the largest), resisted wrenches first.
    """
    ev, V = np.linalg.eigh(scaled(K, scale))
    rank = np.sum(ev > RANK_RTOL * np.maximum(ev[:, -1:], _TINY), axis=1)
    return V[:, :, ::-1], rank


def deflection(K: np.ndarray, rank: np.ndarray, free: np.ndarray, wrench: np.ndarray, scale: np.ndarray,
               factor: np.ndarray | None = None, U: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The twist [m, rad] under a wrench (fx, fy, fz, mx, my, mz) [N, N·m].

    t = H (H^T w) from the factored compliance (``factor``, or :func:`compliance_factor` of K),
    with its free-motion part removed (orthogonal projection in scaled units): where the
    stiffness is singular the twist is defined up to the free motions. Where the wrench pushes
    along a free motion the deflection is unbounded.

    Parameters
    ----------
    K: array, shape (N, 6, 6).
    rank: array of int, shape (N,).
    free: array, shape (N, 6, k) [m, rad]: item i's free twists are its first 6 - rank[i] columns
        (:func:`bases`, or a result's ``free_motions``); the others are not read.
    wrench: array, shape (6,) or (N, 6), checked (:func:`checked_wrench`).
    scale: array, shape (6,), D.
    factor: array, shape (N, 6, p), H with H H^T the compliance on the resisted wrenches.
    U: from :func:`wrench_spaces`, needed only to compute the factor from K (default: from the
        free twists).

    Returns
    -------
    twists: array, shape (N, 6); ``inf`` rows where unbounded.
    unbounded: array of bool, shape (N,).
    """
    n = K.shape[0]
    w = np.broadcast_to(np.asarray(wrench, float), (n, 6))
    k = free.shape[2]
    mask = (np.arange(k) < 6 - rank[:, None])[:, None, :]
    F = np.where(mask, free / scale[None, :, None], 0.0)  # scaled free twists
    if factor is None:
        if U is None:
            U = _resisted_first(F, rank)
        factor = compliance_factor(K, U, rank, scale)
    t = np.einsum("nip,np->ni", factor, np.einsum("nip,ni->np", factor, w))
    ws = w * scale
    unbounded = np.zeros(n, dtype=bool)
    if (rank < 6).any():
        Qf, _ = np.linalg.qr(F)
        Qf = Qf * mask
        ts = t / scale
        ts = ts - np.einsum("nik,nk->ni", Qf, np.einsum("nik,ni->nk", Qf, ts))
        t = ts * scale
        along = np.linalg.norm(np.einsum("nik,ni->nk", Qf, ws), axis=1)
        unbounded = along > FREE_PUSH_RTOL * np.maximum(np.linalg.norm(ws, axis=1), 1e-300)
        t[unbounded] = np.inf
    return t, unbounded


def _resisted_first(F: np.ndarray, rank: np.ndarray) -> np.ndarray:
    """An orthonormal scaled basis whose first ``rank`` columns are orthogonal to the free
    twists F (scaled, shape (N, 6, k), zero beyond 6 - rank), as :func:`wrench_spaces` orders U.
    """
    Y, _, _ = np.linalg.svd(F, full_matrices=True)  # leading 6 - rank columns span the free twists
    order = (np.arange(6) + (6 - rank[:, None])) % 6
    return np.take_along_axis(Y, order[:, None, :], axis=2)


__all__ = [
    "FREE_PUSH_RTOL",
    "JOINT_LIMIT_TOLERANCE",
    "MAX_WRENCH",
    "RANK_RTOL",
    "RIGID_RTOL",
    "ZERO_STIFFNESS_RTOL",
    "bases",
    "checked_wrench",
    "compliance_factor",
    "condition",
    "factor_condition",
    "deflection",
    "principal_stiffnesses",
    "rigid_twists",
    "scaled",
    "schur_principal",
    "stiffness_spaces",
    "trailing_twists",
    "within_limits",
    "wrench_spaces",
]
