"""Stiffness methods by name: a registry of the ways to turn a chain's Jacobians into K_C.

Each entry maps ``(chain, J_theta, J_q)`` to ``(K, used)``: the stiffness matrices, shape
(N, 6, 6), and the name of the method that produced each, shape (N,). The exact methods of
:mod:`stiffpin.stiffness` (eqs. (2), (3), (4)/(7)/(8) and the null-space form) are entries;
``naive`` (ref. [14]) is one, refused off its domain; ``auto`` is one more entry that selects
per configuration: eq. (7) on an orthonormal basis of the passive span where K_C^0 is accurate,
the factored null-space form elsewhere (Remark 1 of the paper).

``auto`` goes through the chain's backend first (:mod:`stiffpin.backends`): the rows it decides
are done, the rows it hands back are decided here, by the NumPy reference.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from stiffpin import metrics
from stiffpin import stiffness as sm
from stiffpin import tolerances as tol
from stiffpin.batched import spd_inverse
from stiffpin.exceptions import MethodError, SingularityError

#: See :data:`stiffpin.tolerances.ACCURATE_BELOW_PIVOT`.
ACCURATE_BELOW_PIVOT = tol.ACCURATE_BELOW_PIVOT
#: See :data:`stiffpin.tolerances.NEAR_DEPENDENT_RTOL`.
NEAR_DEPENDENT_RTOL = tol.NEAR_DEPENDENT_RTOL

Method = Callable[..., tuple[np.ndarray, np.ndarray]]
#: name -> method; see :func:`register`.
REGISTRY: dict[str, Method] = {}


def register(name: str) -> Callable[[Method], Method]:
    """Add a method to :data:`REGISTRY` under ``name`` (a decorator)."""

    def add(function: Method) -> Method:
        REGISTRY[name] = function
        return function

    return add


def names() -> tuple[str, ...]:
    """Every method's name, ``auto`` first."""
    return ("auto", *(n for n in REGISTRY if n != "auto"))


def compute(method: str, chain, J_theta: np.ndarray, J_q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The chain's stiffness from its Jacobians by the named method, batched.

    Parameters
    ----------
    method: a name of :data:`REGISTRY`.
    chain: the :class:`~stiffpin.chain.Chain` the Jacobians belong to (its springs, passive
        joints and characteristic length).
    J_theta: array, shape (N, 6, m); J_q: array, shape (N, 6, n_q), world-aligned axes at the
        chain's frame.

    Returns
    -------
    K: array, shape (N, 6, 6); used: array of str, shape (N,).
    """
    if J_theta.shape[-1] == 0:
        chain.require_springs()
    function = REGISTRY.get(method)
    if function is None:
        raise MethodError(f"unknown method {method!r}; choose one of {', '.join(names())}")
    if function is auto:
        return _handed_back(chain, lambda rows: (J_theta[rows], J_q[rows]), *chain.backend.serial_split(chain, J_theta, J_q))
    require_no_rigid_twist(chain, J_theta, J_q)
    return function(chain, J_theta, J_q)


def compute_full(method: str, chain, J: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`compute` from the chain model's whole frame Jacobians J (N, 6, nv): the backend
    gathers the spring and passive columns itself (``auto``); every other method, and the rows
    the backend hands back, take J_theta and J_q cut from J (only those rows: where the columns
    are not contiguous the cut is a copy, which would cost as much as the compiled kernel).
    """
    if method != "auto" or not chain.theta_cols.size:
        return compute(method, chain, J[:, :, chain.theta_index], J[:, :, chain.passive_index])
    K, status = chain.backend.serial(chain, J)
    return _handed_back(chain, lambda rows: (J[rows][:, :, chain.theta_index], J[rows][:, :, chain.passive_index]), K, status)


def compute_world(chain, W: np.ndarray, probe: np.ndarray, Qm: np.ndarray, out: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``auto`` through a backend that takes WORLD joint Jacobians W (N, 6, nv + 3) of the
    chain's probe model (:attr:`stiffpin.chain.Chain.probe`, whose columns are ``probe``) at
    the chain model's configurations Qm, K into ``out`` where given; the rows it hands back
    take their frame Jacobians from Pinocchio.
    """
    K, status = chain.backend.serial(chain, W, probe, out)

    def jacobians(rows):
        J = chain.frame_jacobians(Qm[rows])[0]
        return J[:, :, chain.theta_index], J[:, :, chain.passive_index]

    return _handed_back(chain, jacobians, K, status)


def _handed_back(chain, jacobians, K, status) -> tuple[np.ndarray, np.ndarray]:
    """The backend's K where it is done, the NumPy reference's where it handed a row back
    (``jacobians(rows)``: their J_theta and J_q).
    """
    used = np.full(K.shape[0], "recursive", dtype="<U9")
    back = np.flatnonzero(status)
    if back.size:
        J_theta, J_q = jacobians(back)
        require_no_rigid_twist(chain, J_theta, J_q, rows=back, batch=K.shape[0])
        K[back], used[back] = auto(chain, J_theta, J_q)
    return K, used


def require_no_rigid_twist(chain, J_theta: np.ndarray, J_q: np.ndarray, rows: np.ndarray | None = None, batch: int | None = None) -> None:
    """Raise :class:`~stiffpin.exceptions.SingularityError` where springs and passive joints leave a
    twist rigid (:func:`stiffpin.metrics.rigid_twists`): there the stiffness is infinite, on
    every robot and for every method alike; the compliance still exists. The error carries
    ``rigid_twists``, shape (6, k) [m, rad], unit twists at the frame's origin in world-aligned
    axes, and ``index``, the batch item. ``rows``: where these Jacobians sit in a batch of
    ``batch`` configurations (default: they are the batch).
    """
    scale = sm.scaling(chain.characteristic_length)
    rank, rigid = metrics.rigid_twists(np.concatenate([J_theta, J_q], axis=2), scale)
    bad = np.nonzero(rank < 6)[0]
    if bad.size:
        from stiffpin.screws import rigid_motion_screws

        i = int(bad[0])
        twists = rigid[i][:, : 6 - rank[i]]
        at = i if rows is None else int(rows[i])
        where = f" (configuration {at} of the batch)" if (J_theta.shape[0] if batch is None else batch) > 1 else ""
        screws = "; ".join(s.describe("rigid") for s in rigid_motion_screws(twists, np.zeros(3), chain.characteristic_length))
        error = SingularityError(
            f"chain to {chain.frame!r}{where}: the springs and passive joints do not span every twist, {6 - rank[i]} twist(s) are rigid "
            f"and the stiffness is infinite there ({screws}; points relative to the frame's origin); the compliance exists: robot.compliance(q), "
            "stiffpin analyze --compliance"
        )
        error.rigid_twists, error.index = twists, at  # the data: unit twists (6, k) at the frame's origin, world-aligned
        raise error


def compliance_factor(chain, J_theta: np.ndarray) -> np.ndarray:
    """H = J_theta L with C_theta = L L^T, shape (N, 6, m): H H^T = J_theta K_theta^-1 J_theta^T
    (eq. (2)'s C0), the chain's compliance on the wrenches it resists, exact (no inverse of K).
    """
    return J_theta @ chain.C_theta_factor


@register("auto")
def auto(chain, J_theta: np.ndarray, J_q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Recursive (eqs. (4), (7)) where K_C^0 exists and is accurate, null-space elsewhere."""
    n = J_theta.shape[0]
    scale = sm.scaling(chain.characteristic_length)
    K0, pivot = spd_inverse(sm.spring_compliance(J_theta, chain.C_theta))
    # Eq. (7) on an orthonormal basis of the passive twists' span (K_C depends on the span
    # only): accurate however close to dependent the passive joints are.
    T, filled, near = passive_span(J_q, scale)
    # Where C0 is ill-conditioned (springs over many decades) K_C^0 loses digits, and near a
    # rank change of J_q the problem itself is ill-conditioned: the factored null-space form.
    fast = (pivot > ACCURATE_BELOW_PIVOT) & ~near
    used = np.where(fast, "recursive", "nullspace")
    if fast.all():
        return sm.reduce_passive(K0, T, filled), used
    K = np.empty((n, 6, 6))
    if fast.any():
        K[fast] = sm.reduce_passive(K0[fast], T[fast], filled[fast])
    K[~fast] = sm.nullspace_factored(J_theta[~fast], chain.C_theta_factor, J_q[~fast], scale)
    return K, used


@register("recursive")
def recursive(chain, J_theta: np.ndarray, J_q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. (4), (7), (8) on the raw passive columns, redundant ones skipped."""
    scale = sm.scaling(chain.characteristic_length)
    K = sm.recursive(J_theta, chain.C_theta, J_q, independent=sm.independent_columns(J_q / scale[:, None]))  # geometric, scaled units
    return K, np.full(J_theta.shape[0], "recursive")


def _exact(name: str) -> Method:
    def method(chain, J_theta: np.ndarray, J_q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        K = sm.solve(name, J_theta, chain.C_theta, J_q, sm.scaling(chain.characteristic_length))
        return K, np.full(J_theta.shape[0], name)

    method.__doc__ = f"The exact method {name!r} of :mod:`stiffpin.stiffness`."
    return method


for _name in ("nullspace", "frobenius", "direct"):
    register(_name)(_exact(_name))


@register("naive")
def naive(chain, J_theta: np.ndarray, J_q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ref. [14]: the passive joints' spring coordinates zeroed (for comparison; not exact)."""
    released = naive_released(chain, J_theta[0], J_q[0])
    return sm.naive(J_theta, chain.K_theta, J_q, released), np.full(J_theta.shape[0], "naive")


def naive_released(chain, J_theta: np.ndarray, J_q: np.ndarray) -> list[int]:
    """For ``naive``: the spring coordinate each passive joint coincides with.

    A passive joint coincides with a coordinate of a 6-D spring when its J_q column equals
    that coordinate's J_theta column (same point, axis along an axis of the spring frame),
    up to sign.
    """
    released = []
    for i, name in enumerate(chain.passive):
        col = J_q[:, i]
        match = None
        for k, c in enumerate(chain.coordinates):
            if c.kind != "link" or k in released:
                continue
            other = J_theta[:, k]
            tol = 1e-9 * max(np.linalg.norm(col), 1e-300)
            if np.linalg.norm(col - other) < tol or np.linalg.norm(col + other) < tol:
                match = k
                break
        if match is None:
            raise MethodError(
                f"method 'naive' (ref. [14]) is defined only where each passive joint coincides with a coordinate of a 6-D spring; "
                f"passive joint {name!r} does not: use an exact method (recursive, nullspace, frobenius, direct)"
            )
        released.append(match)
    return released


def auto_single(chain, J: np.ndarray) -> np.ndarray | None:
    """``auto`` at one configuration from the chain model's frame Jacobian, shape (6, nv): the
    backend's one lane (:meth:`stiffpin.backends.Backend.serial`), or None where it hands the
    configuration back (the NumPy backend always does), so the caller takes the batched path.
    """
    if not chain.theta_cols.size:
        return None
    K, status = chain.backend.serial(chain, J.reshape(1, 6, -1))
    return None if status[0] else K[0]


def passive_span(J_q: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An orthonormal basis (in scaled units, see :func:`stiffpin.stiffness.scaling`) of the span
    of the passive twists, by Gram-Schmidt in joint order, unscaled back to twists.

    Returns
    -------
    T: array, shape (N, 6, s), s = min(n_q, 6); filled: array of bool, shape (N, s), the
    columns that hold a direction (the others are zero: redundant passive joints);
    near_dependent: array of bool, shape (N,), some passive column close to, but not,
    dependent on the others.
    """
    if J_q.shape[-1] == 0:
        return J_q, np.zeros(J_q.shape[:-2] + (0,), bool), np.zeros(J_q.shape[:-2], bool)
    basis, filled, ratio = sm.column_basis(J_q / scale[:, None])
    near = np.any((ratio > sm.GEOMETRIC_RTOL) & (ratio < NEAR_DEPENDENT_RTOL), axis=-1)
    return basis * scale[:, None], filled, near
