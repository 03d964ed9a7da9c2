"""A chain's loaded potential compiled: the numba backend's generalized force G and loaded
Hessian A (:meth:`stiffpin.backends.Backend.chain_potential`; the reference is
:meth:`stiffpin.loaded.potential.ChainPotential.reference_evaluation`, Pinocchio's kinematic
Hessian and log maps).

:func:`chain_potential` assembles G and A from the chain's WORLD joint Jacobian (one
``pinocchio.computeJointJacobians``), the endpoint's position, and Pinocchio's gravity terms:

- the endpoint's LOCAL_WORLD_ALIGNED columns J_i = (v_i + w_i x p, w_i) of the world twists
  S_i = (v_i, w_i) of the joints that support it;
- the load's Hessian term sum_a F_a dJ_a/dq from the kinematic Hessian in closed form: along
  ``q + t e_k`` a column of a joint supported by k's (or k's own) turns with S_k,
  dS_i = [S_k, S_i] = (w_k x v_i - w_i x v_k, w_k x w_i), the others stay, and the endpoint
  moves by J_k's linear part, so dJ_i = (dv_i + dw_i x p + w_i x J_k,lin, dw_i)
  (tests/test_loaded_potential.py checks it against Pinocchio's kinematic Hessian to 1e-14);
- the link springs' force and Hessian (:func:`link_spring`).

A link spring of stiffness K (6x6) deflected to the placement M = (R, p) of its free-flyer joint
stores ``E = 1/2 log6(M)^T K log6(M)``; its generalized force along ``M exp(v)`` is
``f = Jlog6(M)^T K log6(M)`` and its Hessian the derivative of f along ``M exp(v)``, taken by
central differences with the reference's step. ``log6`` and ``Jlog6`` are Pinocchio's formulas
(``pinocchio/spatial/explog.hpp``), with two changes for accuracy: the rotation angle is taken by
``atan2`` (``acos`` of the trace loses half the digits at small angles; near a half turn the axis
comes from the rotation's symmetric part), and Jlog6's coefficients ``beta = 1/t^2 - sin t /
(2 t (1 - cos t))`` and ``beta'/t``, differences of nearly equal terms, are taken from their
Taylor series below :data:`BETA_SERIES_ANGLE` (Pinocchio switches to two terms below eps^(1/4)
and loses up to 8 digits of beta between 1e-4 and 1e-2 rad, the range of a link spring's
deflections). tests/test_loaded_potential.py compares them with an mpmath evaluation.
"""

from __future__ import annotations

import math

import numpy as np

from stiffpin import kernels
from stiffpin.kernels.dense import inline

#: Below this angle [rad] the ratios of sines and angles take their series (0/0 at 0).
SERIES_ANGLE = float(np.finfo(float).eps) ** 0.25
#: Below this angle [rad] beta and beta'/t take their Taylor series (truncation < 1e-16 there;
#: above it the difference of their terms loses at most ~1e-12 of them).
BETA_SERIES_ANGLE = 0.5
#: Within this of a half turn [rad] the rotation's axis is read from its symmetric part.
HALF_TURN_GAP = 1e-6


@inline
def _log3(R, w):
    """The rotation vector log3(R) into w (3,); returns its angle theta in [0, pi]."""
    a0, a1, a2 = R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]
    s = 0.5 * math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    theta = math.atan2(s, c)
    if theta < math.pi - HALF_TURN_GAP:
        t = 0.5 * (1.0 + theta * theta / 6.0 if theta < SERIES_ANGLE else theta / math.sin(theta))
        w[0], w[1], w[2] = t * a0, t * a1, t * a2
        return theta
    # near a half turn: n n^T = ((R + R^T) / 2 - c I) / (1 - c), the sign from R - R^T
    best, big = 0, -1.0
    for i in range(3):
        d = (R[i, i] - c) / (1.0 - c)
        if d > big:
            best, big = i, d
    ni = math.sqrt(max(big, 0.0))
    for j in range(3):
        w[j] = ni if j == best else 0.5 * (R[best, j] + R[j, best]) / ((1.0 - c) * ni)
    if w[0] * a0 + w[1] * a1 + w[2] * a2 < 0.0:
        for j in range(3):
            w[j] = -w[j]
    for j in range(3):
        w[j] *= theta
    return theta


@inline
def _half_cot(theta):
    """(t / 2) cot(t / 2) = t sin t / (2 (1 - cos t))."""
    if theta < SERIES_ANGLE:
        t2 = theta * theta
        return 1.0 - t2 / 12.0 - t2 * t2 / 720.0
    half = 0.5 * theta
    return half * math.cos(half) / math.sin(half)


@inline
def _beta(theta):
    """Jlog6's coefficients: beta = 1/t^2 - sin t / (2 t (1 - cos t)) and beta'(t) / t."""
    t2 = theta * theta
    if theta < BETA_SERIES_ANGLE:
        beta = 1.0 / 12.0 + t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 * (1.0 / 1209600.0 + t2 * (1.0 / 47900160.0 + t2 * (
            691.0 / 1307674368000.0 + t2 / 74724249600.0)))))
        dot = 1.0 / 360.0 + t2 * (1.0 / 7560.0 + t2 * (1.0 / 201600.0 + t2 * (1.0 / 5987520.0 + t2 * (691.0 / 130767436800.0 + t2 / 6227020800.0))))
        return beta, dot
    st = math.sin(theta)
    one_m_ct = 2.0 * math.sin(0.5 * theta) ** 2
    beta = 1.0 / t2 - st / (2.0 * theta * one_m_ct)
    dot = -2.0 / (t2 * t2) + (1.0 + st / theta) / (2.0 * t2 * one_m_ct)
    return beta, dot


@inline
def _jlog3(theta, w, out):
    """Pinocchio's Jlog3(theta, w) into out (3, 3): beta w w^T + (t/2) cot(t/2) I + [w]x / 2."""
    alpha = _beta(theta)[0]
    diag = _half_cot(theta)
    for i in range(3):
        for j in range(3):
            out[i, j] = alpha * w[i] * w[j]
        out[i, i] += diag
    out[0, 1] -= 0.5 * w[2]
    out[0, 2] += 0.5 * w[1]
    out[1, 0] += 0.5 * w[2]
    out[1, 2] -= 0.5 * w[0]
    out[2, 0] -= 0.5 * w[1]
    out[2, 1] += 0.5 * w[0]


@inline
def _force(R, p, K, f, xi, J, A, C, w):
    """The spring force Jlog6(M)^T K log6(M) into f, M = (R, p); scratch xi (6,), J (6, 6), A, C (3, 3), w (3,)."""
    theta = _log3(R, w)
    t2 = theta * theta
    alpha = _half_cot(theta)
    beta, beta_dot_over_theta = _beta(theta)
    wp = w[0] * p[0] + w[1] * p[1] + w[2] * p[2]
    cross = (w[1] * p[2] - w[2] * p[1], w[2] * p[0] - w[0] * p[2], w[0] * p[1] - w[1] * p[0])
    for i in range(3):
        xi[i] = alpha * p[i] - 0.5 * cross[i] + beta * wp * w[i]
        xi[3 + i] = w[i]
    # Jlog6 = [[A, C A], [0, A]], A = Jlog3, C = v w^T + beta w p^T + beta (w.p) I + [p]x / 2
    _jlog3(theta, w, A)
    coef = t2 * beta_dot_over_theta + 2.0 * beta
    for i in range(3):
        v = beta_dot_over_theta * wp * w[i] - coef * p[i]
        for j in range(3):
            C[i, j] = v * w[j] + beta * w[i] * p[j]
        C[i, i] += wp * beta
    C[0, 1] -= 0.5 * p[2]
    C[0, 2] += 0.5 * p[1]
    C[1, 0] += 0.5 * p[2]
    C[1, 2] -= 0.5 * p[0]
    C[2, 0] -= 0.5 * p[1]
    C[2, 1] += 0.5 * p[0]
    for i in range(6):
        for j in range(6):
            J[i, j] = 0.0
    for i in range(3):
        for j in range(3):
            J[i, j] = A[i, j]
            J[3 + i, 3 + j] = A[i, j]
            s = 0.0
            for k in range(3):
                s += C[i, k] * A[k, j]
            J[i, 3 + j] = s
    # f = J^T (K xi)
    for i in range(6):
        s = 0.0
        for k in range(6):
            kx = 0.0
            for j in range(6):
                kx += K[k, j] * xi[j]
            s += J[k, i] * kx
        f[i] = s


@inline
def _link_spring(xyzquat, K, step, f, H, hessian):
    """A link spring's force f (6,) at the free-flyer placement ``xyzquat`` (x, y, z, qx, qy, qz,
    qw) and, with ``hessian``, its Hessian H (6, 6) by central differences of step ``step`` along
    ``M exp(+-step e_k)`` (a translation R step e_k, a rotation about the k-th axis).
    """
    x, y, z, qw = xyzquat[3], xyzquat[4], xyzquat[5], xyzquat[6]
    tx, ty, tz = 2.0 * x, 2.0 * y, 2.0 * z
    R = np.empty((3, 3))
    R[0, 0], R[0, 1], R[0, 2] = 1.0 - (ty * y + tz * z), tx * y - tz * qw, tx * z + ty * qw
    R[1, 0], R[1, 1], R[1, 2] = tx * y + tz * qw, 1.0 - (tx * x + tz * z), ty * z - tx * qw
    R[2, 0], R[2, 1], R[2, 2] = tx * z - ty * qw, ty * z + tx * qw, 1.0 - (tx * x + ty * y)
    p = xyzquat[:3].copy()
    xi, J, A, C, w = np.empty(6), np.empty((6, 6)), np.empty((3, 3)), np.empty((3, 3)), np.empty(3)
    _force(R, p, K, f, xi, J, A, C, w)
    if not hessian:
        return
    Rk, pk, fp, fm = np.empty((3, 3)), np.empty(3), np.empty(6), np.empty(6)
    c, s = math.cos(step), math.sin(step)
    for k in range(6):
        for sign in (1.0, -1.0):
            out = fp if sign > 0 else fm
            if k < 3:  # M exp(+-h e_k) = (R, p +- h R e_k)
                for i in range(3):
                    pk[i] = p[i] + sign * step * R[i, k]
                _force(R, pk, K, out, xi, J, A, C, w)
            else:  # (R exp3(+-h e_a), p)
                a = k - 3
                b, d = (a + 1) % 3, (a + 2) % 3
                for i in range(3):
                    Rk[i, a] = R[i, a]
                    Rk[i, b] = c * R[i, b] + sign * s * R[i, d]
                    Rk[i, d] = -sign * s * R[i, b] + c * R[i, d]
                _force(Rk, p, K, out, xi, J, A, C, w)
        for i in range(6):
            H[i, k] = (fp[i] - fm[i]) / (2.0 * step)


@kernels.jit
def link_spring(xyzquat, K, step, f, H, hessian):
    """:func:`_link_spring`, called from Python (the tests)."""
    _link_spring(xyzquat, K, step, f, H, hessian)


@kernels.jit
def chain_potential(S, p, wrench, delta, spring_diag, link_cols, link_iq, link_K, qm, step, supports, in_support, hessian, G, A, J):
    """A chain's G (nv,), A (nv, nv) (with ``hessian``) and endpoint Jacobian J (6, nv), see the
    module's text; G and A arrive holding the gravity terms (s g, s dg/dq, or zeros).

    Parameters
    ----------
    S: (6, nv) WORLD joint Jacobian; p: (3,) the endpoint's position; wrench: (6,) at p, world axes;
    delta: (nv,) ``difference(q_rest, q)``; spring_diag: (nv,) joint springs' k on their column;
    link_cols, link_iq: (L,) a link spring's first v column and q index; link_K: (L, 6, 6);
    qm: (nq,); step: the link springs' Hessian step; supports: (nv, nv) bool, [k, i] whether
    column k's joint supports column i's (is it or an ancestor); in_support: (nv,) bool, whether
    the column's joint supports the endpoint.
    """
    nv = S.shape[1]
    for i in range(nv):
        if in_support[i]:
            w0, w1, w2 = S[3, i], S[4, i], S[5, i]
            J[0, i] = S[0, i] + w1 * p[2] - w2 * p[1]
            J[1, i] = S[1, i] + w2 * p[0] - w0 * p[2]
            J[2, i] = S[2, i] + w0 * p[1] - w1 * p[0]
            J[3, i], J[4, i], J[5, i] = w0, w1, w2
        else:
            for a in range(6):
                J[a, i] = 0.0
    for i in range(nv):
        s = spring_diag[i] * delta[i]
        for a in range(6):
            s -= J[a, i] * wrench[a]
        G[i] += s
        if hessian:
            A[i, i] += spring_diag[i]
    f, H = np.empty(6), np.empty((6, 6))
    for b in range(link_cols.shape[0]):
        c = link_cols[b]
        _link_spring(qm[link_iq[b] : link_iq[b] + 7], link_K[b], step, f, H, hessian)
        for i in range(6):
            G[c + i] += f[i]
            if hessian:
                for k in range(6):
                    A[c + i, c + k] += H[i, k]
    if not hessian:
        return
    fx, fy, fz = wrench[0], wrench[1], wrench[2]
    # p x f + m: the moment term of F . dJ
    mx = p[1] * fz - p[2] * fy + wrench[3]
    my = p[2] * fx - p[0] * fz + wrench[4]
    mz = p[0] * fy - p[1] * fx + wrench[5]
    for i in range(nv):
        if not in_support[i]:
            continue
        vi0, vi1, vi2, wi0, wi1, wi2 = S[0, i], S[1, i], S[2, i], S[3, i], S[4, i], S[5, i]
        # f x w_i: the endpoint's motion term, f . (w_i x J_k,lin) = J_k,lin . (f x w_i)
        c0, c1, c2 = fy * wi2 - fz * wi1, fz * wi0 - fx * wi2, fx * wi1 - fy * wi0
        for k in range(nv):
            if not in_support[k]:
                continue
            term = J[0, k] * c0 + J[1, k] * c1 + J[2, k] * c2
            if supports[k, i]:
                vk0, vk1, vk2, wk0, wk1, wk2 = S[0, k], S[1, k], S[2, k], S[3, k], S[4, k], S[5, k]
                dv0 = (wk1 * vi2 - wk2 * vi1) - (wi1 * vk2 - wi2 * vk1)
                dv1 = (wk2 * vi0 - wk0 * vi2) - (wi2 * vk0 - wi0 * vk2)
                dv2 = (wk0 * vi1 - wk1 * vi0) - (wi0 * vk1 - wi1 * vk0)
                dw0, dw1, dw2 = wk1 * wi2 - wk2 * wi1, wk2 * wi0 - wk0 * wi2, wk0 * wi1 - wk1 * wi0
                term += fx * dv0 + fy * dv1 + fz * dv2 + mx * dw0 + my * dw1 + mz * dw2
            A[i, k] -= term


def warm_up() -> None:
    """Compile (or load from the cache) this module's kernels."""
    if not kernels.available():
        return
    H = np.empty((6, 6))
    link_spring(np.array([0.0, 0, 0, 0, 0, 0, 1]), np.eye(6), 1e-4, np.empty(6), H, True)
    nv = 7
    chain_potential(np.eye(6, nv), np.zeros(3), np.ones(6), np.zeros(nv), np.ones(nv), np.array([1], np.int64), np.array([1], np.int64),
                    np.eye(6)[None], np.array([0.0, 0, 0, 0, 0, 0, 1, 0]), 1e-4, np.ones((nv, nv), np.bool_), np.ones(nv, np.bool_), True,
                    np.zeros(nv), np.zeros((nv, nv)), np.empty((6, nv)))
