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
``f = Jlog6(M)^T K log6(M)`` and its Hessian the derivative of f along ``M exp(v)``, in closed
form (the reference takes central differences of f). ``log6`` and ``Jlog6`` are Pinocchio's formulas
(``pinocchio/spatial/explog.hpp``), with two changes for accuracy: the rotation angle is taken by
``atan2`` (``acos`` of the trace loses half the digits at small angles; near a half turn the axis
comes from the rotation's symmetric part), and Jlog6's coefficients ``beta = 1/t^2 - sin t /
(2 t (1 - cos t))`` and ``beta'/t``, differences of nearly equal terms, are taken from their
Taylor series below :data:`BETA_SERIES_ANGLE` (Pinocchio switches to two terms below eps^(1/4)
and loses up to 8 digits of beta between 1e-4 and 1e-2 rad, the range of a link spring's
deflections). tests/test_loaded_potential.py compares the force and the Hessian with an mpmath
evaluation (80 digits): both to round-off.
"""

from __future__ import annotations

import math

import numpy as np

from stiffpin import kernels
from stiffpin.kernels.dense import cholesky, forward_substitute, inline, lu_apply, lu_apply_columns, lu_factor, shared

#: Below this angle [rad] the ratios of sines and angles take their series (0/0 at 0).
SERIES_ANGLE = float(np.finfo(float).eps) ** 0.25
#: Below this angle [rad] beta and beta'/t take their Taylor series (truncation < 1e-16 there;
#: above it the difference of their terms loses at most ~1e-12 of them).
BETA_SERIES_ANGLE = 0.5
#: Within this of a half turn [rad] the rotation's axis is read from its symmetric part.
HALF_TURN_GAP = 1e-6


@inline
def _quaternion_matrix(x, y, z, qw, R):
    """The rotation matrix of the unit quaternion (x, y, z, qw) into R (3, 3)."""
    tx, ty, tz = 2.0 * x, 2.0 * y, 2.0 * z
    R[0, 0], R[0, 1], R[0, 2] = 1.0 - (ty * y + tz * z), tx * y - tz * qw, tx * z + ty * qw
    R[1, 0], R[1, 1], R[1, 2] = tx * y + tz * qw, 1.0 - (tx * x + tz * z), ty * z - tx * qw
    R[2, 0], R[2, 1], R[2, 2] = tx * z - ty * qw, ty * z + tx * qw, 1.0 - (tx * x + ty * y)


@inline
def _add_half_skew(M, v0, v1, v2):
    """M += [v]x / 2 (3, 3)."""
    v = (v0, v1, v2)
    for i in range(3):  # one loop, not six lines: a fifth of the statements, at each of its sites
        j, k = (i + 1) % 3, (i + 2) % 3
        half = 0.5 * v[i]
        M[j, k] -= half
        M[k, j] += half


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
def _beta_ddot(theta):
    """(beta'/t)'(t) / t, the derivative of :func:`_beta`'s second coefficient over t (its Taylor
    series below :data:`BETA_SERIES_ANGLE`, where the closed form's terms cancel).
    """
    t2 = theta * theta
    if theta < BETA_SERIES_ANGLE:
        return 1.0 / 3780.0 + t2 * (1.0 / 50400.0 + t2 * (1.0 / 997920.0 + t2 * (691.0 / 16345929600.0 + t2 * (1.0 / 622702080.0 + t2 * (
            3617.0 / 63515612160000.0 + t2 * 43867.0 / 22808456326656000.0)))))
    half = 0.5 * theta
    sh, ch = math.sin(half), math.cos(half)
    return (32.0 - 6.0 * theta * ch / sh - 3.0 * t2 / (sh * sh) - t2 * theta * ch / (sh * sh * sh)) / (4.0 * t2 * t2 * t2)


@inline
def _jlog3(beta, half_cot, w, out):
    """Pinocchio's Jlog3(theta, w) into out (3, 3): beta w w^T + (t/2) cot(t/2) I + [w]x / 2, from
    beta = :func:`_beta`'s first coefficient and half_cot = :func:`_half_cot` at theta.
    """
    for i in range(3):
        for j in range(3):
            out[i, j] = beta * w[i] * w[j]
        out[i, i] += half_cot
    _add_half_skew(out, w[0], w[1], w[2])


@inline
def _upper_block(C, w, p, wp, beta, bdot, coef):
    """C (3, 3) = v w^T + beta w p^T + beta (w.p) I + [p]x / 2, v = bdot (w.p) w - coef p: with
    Jlog3 A, Jlog6's upper-right block is C A (p a point, or along a translation its derivative).
    """
    for i in range(3):
        v = bdot * wp * w[i] - coef * p[i]
        for j in range(3):
            C[i, j] = v * w[j] + beta * w[i] * p[j]
        C[i, i] += wp * beta
    _add_half_skew(C, p[0], p[1], p[2])


@kernels.helper
def _link_spring(xyzquat, K, f, H, hessian):
    """A link spring's force f (6,) at the free-flyer placement ``xyzquat`` (x, y, z, qx, qy, qz,
    qw) and, with ``hessian``, its Hessian H (6, 6), column k the derivative of f along
    ``M exp(t e_k)`` (a translation R e_k, a rotation about the k-th axis), in closed form: along a
    translation the force is quadratic (log6's linear part and Jlog6's upper-right block are
    linear in the position); along a rotation Jlog6's coefficients move with the angle
    (:func:`_beta_ddot`). At the identity the Hessian is K.
    """
    x, y, z, qw = xyzquat[3], xyzquat[4], xyzquat[5], xyzquat[6]
    # one scratch block for every small array below (an allocation each cost about a tenth of the
    # evaluation): R, xi, Kxi, A, C, w, then the Hessian's J, Kd, dxi, dC, dA, dB
    scratch = np.empty(117)
    R = scratch[0:9].reshape((3, 3))
    _quaternion_matrix(x, y, z, qw, R)
    p = xyzquat[:3]
    if hessian and qw == 1.0 and x == 0.0 and y == 0.0 and z == 0.0 and p[0] == 0.0 and p[1] == 0.0 and p[2] == 0.0:
        for i in range(6):
            f[i] = 0.0
            for k in range(6):
                H[i, k] = K[i, k]
        return
    xi, Kxi, A, C, w = scratch[9:15], scratch[15:21], scratch[21:30].reshape((3, 3)), scratch[30:39].reshape((3, 3)), scratch[39:42]
    # The force Jlog6(M)^T K log6(M), M = (R, p), by the blocks of Jlog6 = [[A, C A], [0, A]]:
    # xi = log6(M), w = log3(R), Kxi = K xi, A = Jlog3 and C (:func:`_upper_block`). Written
    # here, not as a helper inlined into this one:
    # numba copies an inlined function's IR block by block with all its variables, and that copy
    # of the force's (its own inlined helpers in it) took 2.6 s of the loaded kernels' compile.
    theta = _log3(R, w)
    alpha = _half_cot(theta)
    beta, bdot = _beta(theta)
    wp = w[0] * p[0] + w[1] * p[1] + w[2] * p[2]
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        xi[i] = alpha * p[i] - 0.5 * (w[j] * p[k] - w[k] * p[j]) + beta * wp * w[i]
        xi[3 + i] = w[i]
    _jlog3(beta, alpha, w, A)
    coef = theta * theta * bdot + 2.0 * beta
    _upper_block(C, w, p, wp, beta, bdot, coef)
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += K[i, j] * xi[j]
        Kxi[i] = acc
    # f = J^T K xi = (A^T y_lin, A^T u), u = C^T y_lin + y_ang, y = K xi (u into xi, read no more)
    for j in range(3):
        f[j] = A[0, j] * Kxi[0] + A[1, j] * Kxi[1] + A[2, j] * Kxi[2]
        xi[j] = Kxi[3 + j] + C[0, j] * Kxi[0] + C[1, j] * Kxi[1] + C[2, j] * Kxi[2]
    for j in range(3):
        f[3 + j] = A[0, j] * xi[0] + A[1, j] * xi[1] + A[2, j] * xi[2]
    if not hessian:
        return
    J, Kd, dxi, dC = scratch[42:78].reshape((6, 6)), scratch[78:84], scratch[84:90], scratch[90:99].reshape((3, 3))
    for i in range(3):  # Jlog6
        for j in range(3):
            J[i, j] = A[i, j]
            J[3 + i, 3 + j] = A[i, j]
            J[3 + i, j] = 0.0
            J[i, 3 + j] = C[i, 0] * A[0, j] + C[i, 1] * A[1, j] + C[i, 2] * A[2, j]
    for k in range(3):  # a translation dp = R e_k: d f = dJ^T K xi + J^T K dxi
        d0, d1, d2 = R[0, k], R[1, k], R[2, k]
        wd = w[0] * d0 + w[1] * d1 + w[2] * d2
        dp = (d0, d1, d2)
        for i in range(3):
            j, k2 = (i + 1) % 3, (i + 2) % 3
            dxi[i] = alpha * dp[i] - 0.5 * (w[j] * dp[k2] - w[k2] * dp[j]) + beta * wd * w[i]
            dxi[3 + i] = 0.0
        _upper_block(dC, w, dp, wd, beta, bdot, coef)  # linear in p
        for i in range(6):
            acc = 0.0
            for j in range(6):
                acc += K[i, j] * dxi[j]
            Kd[i] = acc
        for i in range(6):
            acc = 0.0
            for a in range(6):
                acc += J[a, i] * Kd[a]
            if i >= 3:  # dJ's upper-right block dC A, on the angular columns
                for a in range(3):
                    dB = dC[a, 0] * A[0, i - 3] + dC[a, 1] * A[1, i - 3] + dC[a, 2] * A[2, i - 3]
                    acc += dB * Kxi[a]
            H[i, k] = acc
    # a rotation M exp(h e_a), exactly: dw = A e_a (A = Jlog3, the right Jacobian's inverse), and
    # with s = w . dw (= t dt): d alpha = -coef s (alpha = 1 - t^2 beta), d beta = beta' dt = bdot s,
    # d bdot = bddot s, d coef = (4 bdot + t^2 bddot) s; dA and dC from their definitions, dJ's
    # upper-right block dB = dC A + C dA, and d f = dJ^T K xi + J^T K J e_(3+a) (dxi = J e_(3+a)).
    bddot = _beta_ddot(theta)
    dA, dB = scratch[99:108].reshape((3, 3)), scratch[108:117].reshape((3, 3))
    for a in range(3):
        dw0, dw1, dw2 = A[0, a], A[1, a], A[2, a]
        dw = (dw0, dw1, dw2)
        sw = w[0] * dw0 + w[1] * dw1 + w[2] * dw2
        dalpha, dbeta, dbdot, dcoef = -coef * sw, bdot * sw, bddot * sw, (4.0 * bdot + theta * theta * bddot) * sw
        dwp = dw0 * p[0] + dw1 * p[1] + dw2 * p[2]
        for i in range(3):
            v = bdot * wp * w[i] - coef * p[i]
            dv = dbdot * wp * w[i] + bdot * dwp * w[i] + bdot * wp * dw[i] - dcoef * p[i]
            for j in range(3):
                dA[i, j] = dbeta * w[i] * w[j] + beta * (dw[i] * w[j] + w[i] * dw[j])
                dC[i, j] = dv * w[j] + v * dw[j] + (dbeta * w[i] + beta * dw[i]) * p[j]
            dA[i, i] += dalpha
            dC[i, i] += dbeta * wp + beta * dwp
        _add_half_skew(dA, dw0, dw1, dw2)
        for i in range(3):
            for j in range(3):
                acc = 0.0
                for k2 in range(3):
                    acc += dC[i, k2] * A[k2, j] + C[i, k2] * dA[k2, j]
                dB[i, j] = acc
        for i in range(6):  # K J e_(3+a)
            acc = 0.0
            for j in range(6):
                acc += K[i, j] * J[j, 3 + a]
            Kd[i] = acc
        for i in range(6):  # J^T K dxi + dJ^T K xi, dJ = [[dA, dB], [0, dA]]
            acc = 0.0
            for r in range(6):
                acc += J[r, i] * Kd[r]
            if i < 3:
                for r in range(3):
                    acc += dA[r, i] * Kxi[r]
            else:
                for r in range(3):
                    acc += dB[r, i - 3] * Kxi[r] + dA[r, i - 3] * Kxi[3 + r]
            H[i, 3 + a] = acc


@kernels.jit
def link_spring(xyzquat, K, f, H, hessian):
    """:func:`_link_spring`, called from Python (the tests)."""
    _link_spring(xyzquat, K, f, H, hessian)


@inline
def _attach(F, M, P, j, c, load):
    """Attach the load (6,) at the point c (3,) to joint j's sums F (force), M (c x f + m), P (c f^T)."""
    fx, fy, fz = load[0], load[1], load[2]
    F[j, 0] += fx
    F[j, 1] += fy
    F[j, 2] += fz
    M[j, 0] += c[1] * fz - c[2] * fy + load[3]
    M[j, 1] += c[2] * fx - c[0] * fz + load[4]
    M[j, 2] += c[0] * fy - c[1] * fx + load[5]
    for a in range(3):
        P[j, a, 0] += c[a] * fx
        P[j, a, 1] += c[a] * fy
        P[j, a, 2] += c[a] * fz


@kernels.helper
def _loads(S, joint_of, parents, F, M, P, hessian, G, A):
    """The loads attached to the joints of a serial chain (:func:`_attach`; F, M, P are summed over
    each joint's subtree here, in place): G -= J_c^T F for each load's LOCAL_WORLD_ALIGNED columns at
    its point c and, with ``hessian``, A -= sum_a F_a dJ_c,a/dq (the module's bracket form, summed
    over the loads on both columns' subtrees: O(nv^2) for every load together).
    """
    for j in range(parents.shape[0] - 1, 0, -1):
        p = parents[j]
        for a in range(3):
            F[p, a] += F[j, a]
            M[p, a] += M[j, a]
            for b in range(3):
                P[p, a, b] += P[j, a, b]
    nv = S.shape[1]
    for i in range(nv):
        ji = joint_of[i]
        G[i] -= S[0, i] * F[ji, 0] + S[1, i] * F[ji, 1] + S[2, i] * F[ji, 2] + S[3, i] * M[ji, 0] + S[4, i] * M[ji, 1] + S[5, i] * M[ji, 2]
    if not hessian:
        return
    # Per column, the loads' term along a column k: with d the deeper of the two columns' joints,
    # F, M, P its subtree's sums, [S_k, S_i] = (w_k x v_i - w_i x v_k, w_k x w_i) where k's joint
    # supports i's, and dp = J_k,lin(c) = v_k + w_k x c at each load's point c,
    #   F . dJ_i = v_k . (F x w_i) + w_k^T P^T w_i - (w_k . w_i) tr P + [jk <= ji] (F . dv + M . dw)
    # which is w_k . a_i where jk <= ji (d = ji; the v_k terms cancel) and w_i . b_k where jk > ji
    # (d = jk), with a_i = P^T w_i - tr P w_i + v_i x F + w_i x M and b_k = v_k x F + P w_k - tr P w_k.
    a, b = np.empty((nv, 3)), np.empty((nv, 3))
    for i in range(nv):
        j = joint_of[i]
        v0, v1, v2, w0, w1, w2 = S[0, i], S[1, i], S[2, i], S[3, i], S[4, i], S[5, i]
        f0, f1, f2, m0, m1, m2 = F[j, 0], F[j, 1], F[j, 2], M[j, 0], M[j, 1], M[j, 2]
        tr = P[j, 0, 0] + P[j, 1, 1] + P[j, 2, 2]
        for r in range(3):
            a[i, r] = P[j, 0, r] * w0 + P[j, 1, r] * w1 + P[j, 2, r] * w2
            b[i, r] = P[j, r, 0] * w0 + P[j, r, 1] * w1 + P[j, r, 2] * w2
        a[i, 0] += -tr * w0 + (v1 * f2 - v2 * f1) + (w1 * m2 - w2 * m1)
        a[i, 1] += -tr * w1 + (v2 * f0 - v0 * f2) + (w2 * m0 - w0 * m2)
        a[i, 2] += -tr * w2 + (v0 * f1 - v1 * f0) + (w0 * m1 - w1 * m0)
        b[i, 0] += -tr * w0 + (v1 * f2 - v2 * f1)
        b[i, 1] += -tr * w1 + (v2 * f0 - v0 * f2)
        b[i, 2] += -tr * w2 + (v0 * f1 - v1 * f0)
    for i in range(nv):
        ji = joint_of[i]
        wi0, wi1, wi2 = S[3, i], S[4, i], S[5, i]
        a0, a1, a2 = a[i, 0], a[i, 1], a[i, 2]
        for k in range(nv):
            if joint_of[k] <= ji:
                A[i, k] -= S[3, k] * a0 + S[4, k] * a1 + S[5, k] * a2
            else:
                A[i, k] -= wi0 * b[k, 0] + wi1 * b[k, 1] + wi2 * b[k, 2]


@inline
def _endpoint_columns(S, p, in_support, J):
    """The endpoint's LOCAL_WORLD_ALIGNED columns at p (zero off its support)."""
    for i in range(S.shape[1]):
        if in_support[i]:
            w0, w1, w2 = S[3, i], S[4, i], S[5, i]
            J[0, i] = S[0, i] + w1 * p[2] - w2 * p[1]
            J[1, i] = S[1, i] + w2 * p[0] - w0 * p[2]
            J[2, i] = S[2, i] + w0 * p[1] - w1 * p[0]
            J[3, i], J[4, i], J[5, i] = w0, w1, w2
        else:
            for a in range(6):
                J[a, i] = 0.0


@kernels.helper
def _springs(delta, spring_diag, link_cols, link_iq, link_K, qm, hessian, G, A, f, H):
    """The springs' part: G += K delta on joint springs and the link springs' force (A: their Hessian)."""
    nv = G.shape[0]
    for i in range(nv):
        G[i] += spring_diag[i] * delta[i]
        if hessian:
            A[i, i] += spring_diag[i]
    for b in range(link_cols.shape[0]):
        c = link_cols[b]
        _link_spring(qm[link_iq[b] : link_iq[b] + 7], link_K[b], f, H, hessian)
        for i in range(6):
            G[c + i] += f[i]
            if hessian:
                for k in range(6):
                    A[c + i, c + k] += H[i, k]


@kernels.jit
def chain_potential(S, p, wrench, delta, spring_diag, link_cols, link_iq, link_K, qm, joint_of, parents, frame_joint, in_support, hessian, G, A, J):
    """A chain's G (nv,), A (nv, nv) (with ``hessian``) and endpoint Jacobian J (6, nv) from
    Pinocchio's WORLD joint Jacobian, see the module's text; G and A arrive holding the gravity
    terms (s g, s dg/dq, or zeros).

    Parameters
    ----------
    S: (6, nv) WORLD joint Jacobian; p: (3,) the endpoint's position; wrench: (6,) at p, world axes;
    delta: (nv,) ``difference(q_rest, q)``; spring_diag: (nv,) joint springs' k on their column;
    link_cols, link_iq: (L,) a link spring's first v column and q index; link_K: (L, 6, 6);
    qm: (nq,); joint_of: (nv,) each column's joint;
    parents: (njoints,) the serial chain's parents; frame_joint: the endpoint's joint;
    in_support: (nv,) bool, whether the column's joint supports the endpoint.
    """
    _springs(delta, spring_diag, link_cols, link_iq, link_K, qm, hessian, G, A, np.empty(6), np.empty((6, 6)))
    nj = parents.shape[0]
    F, M, P = np.zeros((nj, 3)), np.zeros((nj, 3)), np.zeros((nj, 3, 3))
    _attach(F, M, P, frame_joint, p, wrench)
    _loads(S, joint_of, parents, F, M, P, hessian, G, A)
    _endpoint_columns(S, p, in_support, J)


# -- the lanes: a serial chain's loaded equilibrium, configuration by configuration -------------------

#: Joint kinds of the lanes' forward kinematics (a chain with another kind takes the reference path).
REVOLUTE, PRISMATIC, FREE_FLYER = 0, 1, 2
#: A lane's outcome: done, or handed back to the loading path of stiffpin.loaded (which decides).
LANE_DONE, LANE_BACK = 0, 1


@inline
def _axis_rotation(a, angle, R):
    c, s = math.cos(angle), math.sin(angle)
    t = 1.0 - c
    R[0, 0], R[0, 1], R[0, 2] = c + t * a[0] * a[0], t * a[0] * a[1] - s * a[2], t * a[0] * a[2] + s * a[1]
    R[1, 0], R[1, 1], R[1, 2] = t * a[0] * a[1] + s * a[2], c + t * a[1] * a[1], t * a[1] * a[2] - s * a[0]
    R[2, 0], R[2, 1], R[2, 2] = t * a[0] * a[2] - s * a[1], t * a[1] * a[2] + s * a[0], c + t * a[2] * a[2]


@inline
def _compose(Ra, pa, Rb, pb, Rout, pout):
    """(Rout, pout) = (Ra, pa) (Rb, pb)."""
    for i in range(3):
        acc = pa[i]
        for k in range(3):
            acc += Ra[i, k] * pb[k]
        pout[i] = acc
        for j in range(3):
            acc = 0.0
            for k in range(3):
                acc += Ra[i, k] * Rb[k, j]
            Rout[i, j] = acc


@inline
def _kinematics(q, parents, kinds, axes, jR, jp, idx_q, idx_v, oR, op, S, Rm, pm, Rt, pt):
    """Every joint's placement (oR, op: (njoints, 3, 3), (njoints, 3); 0 the universe) and WORLD
    columns S (6, nv): oMi = oMparent jointPlacement M(q).
    """
    for i in range(3):
        op[0, i] = 0.0
        for j in range(3):
            oR[0, i, j] = 1.0 if i == j else 0.0
    for j in range(1, parents.shape[0]):
        _compose(oR[parents[j]], op[parents[j]], jR[j], jp[j], Rt, pt)
        iq, iv, kind = idx_q[j], idx_v[j], kinds[j]
        if kind == REVOLUTE:
            _axis_rotation(axes[j], q[iq], Rm)
            pm[0] = pm[1] = pm[2] = 0.0
        elif kind == PRISMATIC:
            for a in range(3):
                pm[a] = axes[j, a] * q[iq]
                for b in range(3):
                    Rm[a, b] = 1.0 if a == b else 0.0
        else:
            _quaternion_matrix(q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6], Rm)
            pm[0], pm[1], pm[2] = q[iq], q[iq + 1], q[iq + 2]
        _compose(Rt, pt, Rm, pm, oR[j], op[j])
        R, o = oR[j], op[j]
        if kind == FREE_FLYER:
            for k in range(3):
                c0, c1, c2 = R[0, k], R[1, k], R[2, k]
                S[0, iv + k], S[1, iv + k], S[2, iv + k] = c0, c1, c2
                S[3, iv + k] = S[4, iv + k] = S[5, iv + k] = 0.0
                S[0, iv + 3 + k] = o[1] * c2 - o[2] * c1
                S[1, iv + 3 + k] = o[2] * c0 - o[0] * c2
                S[2, iv + 3 + k] = o[0] * c1 - o[1] * c0
                S[3, iv + 3 + k], S[4, iv + 3 + k], S[5, iv + 3 + k] = c0, c1, c2
        else:
            a = axes[j]
            u0 = R[0, 0] * a[0] + R[0, 1] * a[1] + R[0, 2] * a[2]
            u1 = R[1, 0] * a[0] + R[1, 1] * a[1] + R[1, 2] * a[2]
            u2 = R[2, 0] * a[0] + R[2, 1] * a[1] + R[2, 2] * a[2]
            if kind == REVOLUTE:
                S[0, iv], S[1, iv], S[2, iv] = o[1] * u2 - o[2] * u1, o[2] * u0 - o[0] * u2, o[0] * u1 - o[1] * u0
                S[3, iv], S[4, iv], S[5, iv] = u0, u1, u2
            else:
                S[0, iv], S[1, iv], S[2, iv] = u0, u1, u2
                S[3, iv] = S[4, iv] = S[5, iv] = 0.0


@shared
def _integrate(q, dv, kinds, axes, idx_q, idx_v, out):
    """Out = q + dv (Pinocchio's integrate: a free-flyer's placement times exp6 of its part)."""
    for i in range(q.shape[0]):
        out[i] = q[i]
    R = np.empty((3, 3))
    for j in range(1, kinds.shape[0]):
        iq, iv = idx_q[j], idx_v[j]
        if kinds[j] != FREE_FLYER:
            out[iq] = q[iq] + dv[iv]
            continue
        v0, v1, v2, w0, w1, w2 = dv[iv], dv[iv + 1], dv[iv + 2], dv[iv + 3], dv[iv + 4], dv[iv + 5]
        t2 = w0 * w0 + w1 * w1 + w2 * w2
        t = math.sqrt(t2)
        if t < SERIES_ANGLE:
            a, b = 0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0
        else:
            a, b = (1.0 - math.cos(t)) / t2, (t - math.sin(t)) / (t2 * t)
        c0, c1, c2 = w1 * v2 - w2 * v1, w2 * v0 - w0 * v2, w0 * v1 - w1 * v0  # w x v
        d0, d1, d2 = w1 * c2 - w2 * c1, w2 * c0 - w0 * c2, w0 * c1 - w1 * c0  # w x (w x v)
        l0, l1, l2 = v0 + a * c0 + b * d0, v1 + a * c1 + b * d1, v2 + a * c2 + b * d2  # V(w) v
        x, y, z, qw = q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]
        _quaternion_matrix(x, y, z, qw, R)
        for i in range(3):  # p + R V(w) v
            out[iq + i] = q[iq + i] + R[i, 0] * l0 + R[i, 1] * l1 + R[i, 2] * l2
        half = 0.5 * t
        sh = 0.5 - t2 / 48.0 if t < SERIES_ANGLE else math.sin(half) / t
        ex, ey, ez, ew = sh * w0, sh * w1, sh * w2, math.cos(half)
        nx = qw * ex + x * ew + y * ez - z * ey
        ny = qw * ey - x * ez + y * ew + z * ex
        nz = qw * ez + x * ey - y * ex + z * ew
        nw = qw * ew - x * ex - y * ey - z * ez
        norm = math.sqrt(nx * nx + ny * ny + nz * nz + nw * nw)
        out[iq + 3], out[iq + 4], out[iq + 5], out[iq + 6] = nx / norm, ny / norm, nz / norm, nw / norm


@kernels.helper
def _evaluate(q, q_rest, wrench, gravity, hessian, chain, work):
    """G, A (with ``hessian``), the endpoint's J and placement at q under (wrench, gravity): the
    lanes' forward kinematics, the springs, the endpoint's load and every body's weight.
    """
    (parents, kinds, axes, jR, jp, idx_q, idx_v, frame_joint, fR, fp, spring_diag, link_cols, link_iq, link_K,
     joint_of, in_support, masses, levers, g_world) = chain
    oR, op, S, G, A, J, F, M, P, delta, f, H, Rm, pm, Rt, pt, TR, Tp, load, c = work
    _kinematics(q, parents, kinds, axes, jR, jp, idx_q, idx_v, oR, op, S, Rm, pm, Rt, pt)
    _compose(oR[frame_joint], op[frame_joint], fR, fp, TR, Tp)
    nv = G.shape[0]
    for i in range(nv):
        G[i] = 0.0
        delta[i] = 0.0
        if hessian:
            for k in range(nv):
                A[i, k] = 0.0
    F[:, :] = 0.0
    M[:, :] = 0.0
    P[:, :, :] = 0.0
    for j in range(1, kinds.shape[0]):
        if kinds[j] != FREE_FLYER:
            delta[idx_v[j]] = q[idx_q[j]] - q_rest[idx_q[j]]
    _springs(delta, spring_diag, link_cols, link_iq, link_K, q, hessian, G, A, f, H)
    _attach(F, M, P, frame_joint, Tp, wrench)
    if gravity != 0.0:
        for b in range(1, kinds.shape[0]):
            if masses[b] == 0.0:
                continue
            for i in range(3):
                acc = op[b, i]
                for k in range(3):
                    acc += oR[b, i, k] * levers[b, k]
                c[i] = acc
                load[i] = gravity * masses[b] * g_world[i]
                load[3 + i] = 0.0
            _attach(F, M, P, b, c, load)
    _loads(S, joint_of, parents, F, M, P, hessian, G, A)
    _endpoint_columns(S, Tp, in_support, J)


@inline
def _placement(R, p, T):
    """T (4, 4) = the placement (R, p)."""
    for i in range(3):
        T[i, 3] = p[i]
        T[3, i] = 0.0
        for k in range(3):
            T[i, k] = R[i, k]
    T[3, 3] = 1.0


@inline
def work_arrays(njoints, nq, nv):
    """The scratch arrays of :func:`_evaluate` for a chain of this size."""
    return (np.empty((njoints, 3, 3)), np.empty((njoints, 3)), np.zeros((6, nv)), np.empty(nv), np.empty((nv, nv)), np.empty((6, nv)),
            np.empty((njoints, 3)), np.empty((njoints, 3)), np.empty((njoints, 3, 3)), np.empty(nv), np.empty(6), np.empty((6, 6)),
            np.empty((3, 3)), np.empty(3), np.empty((3, 3)), np.empty(3), np.empty((3, 3)), np.empty(3), np.empty(6), np.empty(3))


@kernels.jit
def equilibria(Q_rest, W, gravity, chain, x_cols, scale, lengths, rules, Q_out, T_out, T0_out, K_out, C_out, status):
    """Loaded equilibria of a serial chain without passive joints, lane by lane: the loading
    path's first trial (:func:`stiffpin.loaded.stability.follow`: the whole load in one step from
    the rest configuration, the corrector with the rules of :func:`stiffpin.loaded.solve.newton_free`
    on the steps, its Hessian the first step's, at rest, so factored once: the same root, in
    about as many steps for a stiff robot), then at the root, exactly, the stability check and the
    tangent stiffness of :func:`stiffpin.loaded.solve.tangent_stiffness` where the springs span
    every twist.

    A lane whose trial the path would refuse (a first step above the corrector's bound, steps not
    contracting, an unstable landing), whose rest is not stable, or whose springs leave twists
    rigid is handed back (``status`` LANE_BACK): the loading path then takes smaller steps and
    decides, as for a single configuration.

    Parameters
    ----------
    Q_rest: (N, nq) commanded chain configurations; W: (N, 6) wrenches at the endpoint; gravity:
    the factor on the model's gravity; chain: the tuple of :func:`_evaluate`; x_cols: (m,) the
    spring columns; scale: (m,) their scale (1/l for translations); lengths: (characteristic
    length, weight moment); rules: (MAX_ITERATIONS, RESIDUAL_RTOL, FLOOR_RESIDUAL_RTOL,
    STEP_TOLERANCE, STAGNATION_TOLERANCE, MAX_CORRECTION, CONTRACTION, RIGID_RTOL, TINY, the
    condition bound of the tangent system).
    """
    n, nq = Q_rest.shape
    spring_diag, link_cols, link_K = chain[10], chain[11], chain[13]
    nv = spring_diag.shape[0]
    m = x_cols.shape[0]
    work = work_arrays(chain[0].shape[0], nq, nv)
    D = np.array([lengths[0]] * 3 + [1.0] * 3)
    scratch = (np.empty((m, m)), np.empty((m, m)), np.empty((m, m)), np.empty(m), np.empty(m), np.empty(m, np.int64), np.empty(nv),
               np.empty(nq), np.empty((6, m)), np.empty((m, 6)), np.empty((6, 6)), np.empty((6, 6)), np.empty(6), np.empty(6, np.int64),
               np.empty((6, 6)), np.empty((6, 6)), np.empty((6, 6)), np.empty((6, 6)))
    # the start: the rest configuration, stable with no load where the springs' Hessian there
    # (joint springs' k, link springs' K: the identity is their rest) is positive definite
    Axx, L = scratch[0], scratch[2]
    for i in range(m):
        for k in range(m):
            Axx[i, k] = 0.0
        Axx[i, i] = spring_diag[x_cols[i]]
    for b in range(link_cols.shape[0]):
        for i in range(m):
            for k in range(m):
                ci, ck = x_cols[i] - link_cols[b], x_cols[k] - link_cols[b]
                if 0 <= ci < 6 and 0 <= ck < 6:
                    Axx[i, k] += 0.5 * (link_K[b, ci, ck] + link_K[b, ck, ci])
    if m == 0 or not cholesky(Axx, L) > 0.0:
        status[:] = LANE_BACK
        return
    for lane in range(n):
        status[lane] = LANE_BACK
        q = Q_out[lane]
        if not _newton(Q_rest[lane], W[lane], gravity, chain, work, x_cols, scale, lengths, rules, scratch, q, T0_out[lane]):
            continue
        _evaluate(q, Q_rest[lane], W[lane], gravity, lane >= 0, chain, work)  # the final state, exactly (a bool typed as the corrector's)
        if _tangent(work[4], work[5], x_cols, D, rules, scratch[0], scratch[1], scratch[2], scratch[5], scratch[8], scratch[9], scratch[10],
                    scratch[11], scratch[12], scratch[13], scratch[14], scratch[15], scratch[16], K_out[lane], C_out[lane]):
            _placement(work[16], work[17], T_out[lane])
            status[lane] = LANE_DONE


@inline
def _newton(rest, wrench, gravity, chain, work, x_cols, scale, lengths, rules, scratch, q, T0):
    """The corrector of :func:`equilibria` at one lane, from ``rest`` into q; T0 (4, 4) the
    unloaded placement. False where it is refused or does not converge.
    """
    G, A, TR, Tp = work[3], work[4], work[16], work[17]
    LU, step, rhs, piv, dv, q_next = scratch[1], scratch[3], scratch[4], scratch[5], scratch[6], scratch[7]
    m = x_cols.shape[0]
    big = 0.0
    for a in range(6):
        big = max(big, abs(wrench[a]))
    size_of_load = big * lengths[0] + abs(gravity) * lengths[1] + 1e-300
    for i in range(q.shape[0]):
        q[i] = rest[i]
    previous = np.inf
    for it in range(1, int(rules[0]) + 1):
        # the corrector's Hessian is the first iteration's (at rest, exact there), factored once
        # (a chord Newton: the same root; steps that do not contract hand the lane back)
        _evaluate(q, rest, wrench, gravity, it == 1, chain, work)
        if it == 1:  # at rest: the unloaded placement
            _placement(TR, Tp, T0)
        residual = 0.0
        for i in range(m):
            residual = max(residual, abs(G[x_cols[i]]))
        if residual < rules[1] * size_of_load:
            return True
        if it == 1:
            for i in range(m):
                for k in range(m):
                    LU[i, k] = A[x_cols[i], x_cols[k]]
            if not lu_factor(LU, piv):
                return False
        for i in range(m):
            rhs[i] = -G[x_cols[i]]
        lu_apply(LU, piv, rhs, step)
        size = 0.0
        for i in range(m):
            size = max(size, abs(step[i] * scale[i]))
        if not math.isfinite(size) or (size > (rules[5] if it == 1 else rules[6] * previous) and size > rules[4]):
            return False
        dv[:] = 0.0
        for i in range(m):
            dv[x_cols[i]] = step[i]
        _integrate(q, dv, chain[1], chain[2], chain[5], chain[6], q_next)
        for i in range(q.shape[0]):
            q[i] = q_next[i]
        if (size < rules[3] or (size < rules[4] and size > 0.25 * previous)) and residual < rules[2] * size_of_load:
            return True
        previous = size
    return False


@inline
def _tangent(A, J, x_cols, D, rules, Axx, LU, L, piv, Jx, X, Cs, gram, rhs6, piv6, a6, L6, Z6, K, C):
    """At the final evaluation (work): stable (the loaded spring Hessian positive definite), the
    springs span every twist, the tangent system well conditioned: K = (J A^-1 J^T)^-1 and C its
    inverse, True; else False (the lane goes back).
    """
    m = x_cols.shape[0]
    # stable: the spring Hessian under the load positive definite (no passive joint: A_tt is all of it)
    for i in range(m):
        for k in range(m):
            Axx[i, k] = 0.5 * (A[x_cols[i], x_cols[k]] + A[x_cols[k], x_cols[i]])
    if not cholesky(Axx, L) > 0.0 or m < 6:
        return False
    # the springs span every twist (metrics.span_rank on the scaled unit columns), by a sufficient
    # test: sigma_min^2 / sigma_max^2 >= 1 / (tr (X^T X)^-1 ||X^T X||_F); lanes near the rule go back
    for i in range(m):
        norm = 0.0
        for a in range(6):
            Jx[a, i] = J[a, x_cols[i]]
            norm += (Jx[a, i] / D[a]) ** 2
        norm = math.sqrt(norm)
        for a in range(6):
            X[i, a] = Jx[a, i] / D[a] / norm if norm > 0.0 else 0.0
    for r in range(6):
        for c2 in range(6):
            acc = 0.0
            for i in range(m):
                acc += X[i, r] * X[i, c2]
            gram[r, c2] = acc
    if not cholesky(gram, L6) > 0.0:
        return False
    inverse_norm = 0.0
    gram_norm = 0.0
    for c2 in range(6):
        for r in range(6):
            rhs6[r] = 1.0 if r == c2 else 0.0
            gram_norm += gram[r, c2] ** 2
        forward_substitute(L6, rhs6, False)
        for r in range(6):
            inverse_norm += rhs6[r] ** 2  # ||L^-1||_F^2 = tr (X^T X)^-1
    if not inverse_norm * math.sqrt(gram_norm) * rules[7] ** 2 < 1e-2:
        return False
    # C = J A^-1 J^T (the loaded A, not symmetrized), K = C^-1 where D^-1 C D^-1 is well conditioned
    for i in range(m):
        for k in range(m):
            LU[i, k] = A[x_cols[i], x_cols[k]]
    if not lu_factor(LU, piv):
        return False
    for i in range(m):
        for a in range(6):
            X[i, a] = Jx[a, i]
    lu_apply_columns(LU, piv, X)
    for a in range(6):
        for b in range(6):
            acc = 0.0
            for i in range(m):
                acc += Jx[a, i] * X[i, b]
            C[a, b] = acc
            Cs[a, b] = acc / D[a] / D[b]
    for a in range(6):
        for b in range(6):
            a6[a, b] = Cs[a, b]
    if not lu_factor(a6, piv6):
        return False
    for a in range(6):
        for b in range(6):
            Z6[a, b] = 1.0 if a == b else 0.0
    lu_apply_columns(a6, piv6, Z6)
    inverse_norm = 0.0
    cs_norm = 0.0
    for a in range(6):
        for b in range(6):
            inverse_norm += Z6[a, b] ** 2
            cs_norm += Cs[a, b] ** 2
            K[a, b] = Z6[a, b] / D[a] / D[b]
    # cond_2 <= cond_F: where ||Cs||_F ||Cs^-1||_F is within the bound the reference solves it too
    return math.sqrt(cs_norm * inverse_norm) <= rules[9]


def _sample_chain():
    """A small lanes chain for the warm-ups (a free-flyer link spring between two revolute
    joints, :meth:`stiffpin.loaded.potential.ChainPotential.lanes_chain`'s layout), a
    configuration (1, nq) of it and its nv.
    """
    parents, kinds = np.array([0, 0, 1, 2], np.int64), np.array([0, REVOLUTE, FREE_FLYER, REVOLUTE], np.int64)
    axes = np.array([[0.0, 0, 1]] * 4)
    jR, jp = np.broadcast_to(np.eye(3), (4, 3, 3)).copy(), np.array([[0.0, 0, 0], [0, 0, 0.1], [0.3, 0, 0], [0.3, 0, 0]])
    idx_q, idx_v = np.array([0, 0, 1, 8], np.int64), np.array([0, 0, 1, 7], np.int64)
    nv = 8
    diag = np.zeros(nv)
    diag[[0, 7]] = 1e4
    joint_of = np.array([1, 2, 2, 2, 2, 2, 2, 3], np.int64)
    chain = (parents, kinds, axes, jR, jp, idx_q, idx_v, 3, np.eye(3), np.array([0.1, 0, 0]), diag, np.array([1], np.int64), np.array([1], np.int64),
             (1e6 * np.eye(6))[None], joint_of, np.ones(nv, np.bool_), np.array([0.0, 1, 1, 1]), np.zeros((4, 3)), np.array([0.0, 0, -9.81]))
    return chain, np.array([[0.1, 0, 0, 0, 0, 0, 0, 1, 0.2]]), nv


def warm_up() -> None:
    """Compile (or load from the cache) this module's kernels."""
    if not kernels.available():
        return
    # (link_spring, the tests' entry, is not compiled here: chain_potential compiles what it calls)
    nv = 7
    chain_potential(np.eye(6, nv), np.zeros(3), np.ones(6), np.zeros(nv), np.ones(nv), np.array([1], np.int64), np.array([1], np.int64),
                    np.eye(6)[None], np.array([0.0, 0, 0, 0, 0, 0, 1, 0]), np.array([1, 2, 2, 2, 2, 2, 2], np.int64), np.array([0, 0, 1], np.int64), 2,
                    np.ones(nv, np.bool_), True, np.zeros(nv), np.zeros((nv, nv)), np.empty((6, nv)))
    chain, Q, nv = _sample_chain()
    equilibria(Q, np.ones((1, 6)), 1.0, chain, np.arange(nv, dtype=np.int64), np.ones(nv), np.array([0.5, 10.0]),
               np.array([40, 1e-13, 1e-8, 1e-13, 1e-9, 0.25, 0.5, 1e-7, 1e-300, 1e14]), np.empty((1, 9)), np.empty((1, 4, 4)), np.empty((1, 4, 4)),
               np.empty((1, 6, 6)), np.empty((1, 6, 6)), np.empty(1, np.int8))
    warm_up_evaluations()


# -- many evaluations of one chain at once: a parallel robot's legs over a batch of poses ----------


@kernels.jit
def evaluations(Q, Q_rest, W, gravity, hessian, chain, G_out, A_out, J_out, T_out):
    """:func:`_evaluate` at each row of Q (N, nq) with rest Q_rest (N, nq) under W (N, 6) and
    ``gravity``: G_out (N, nv), A_out (N, nv, nv) (with ``hessian``), J_out (N, 6, nv) and the
    endpoint's placement T_out (N, 4, 4) (:meth:`stiffpin.loaded.potential.ChainPotential.lanes_kinematics`).
    """
    n, nq = Q.shape
    nv = G_out.shape[1]
    work = work_arrays(chain[0].shape[0], nq, nv)
    TR, Tp = work[16], work[17]
    for lane in range(n):
        _evaluate(Q[lane], Q_rest[lane], W[lane], gravity, hessian, chain, work)
        G, A, J = work[3], work[4], work[5]
        for i in range(nv):  # loops, not slice copies (whose error message compiles in, see dense.py)
            G_out[lane, i] = G[i]
            for a in range(6):
                J_out[lane, a, i] = J[a, i]
            if hessian:
                for k in range(nv):
                    A_out[lane, i, k] = A[i, k]
        _placement(TR, Tp, T_out[lane])


@kernels.jit
def integrations(Q, DV, chain, out):
    """out[i] = Q[i] + DV[i] (Pinocchio's integrate, :func:`_integrate`) for each row, Q (N, nq), DV (N, nv)."""
    for lane in range(Q.shape[0]):
        _integrate(Q[lane], DV[lane], chain[1], chain[2], chain[5], chain[6], out[lane])


def warm_up_evaluations() -> None:
    """Compile (or load from the cache) :func:`evaluations` and :func:`integrations` on a small chain."""
    if not kernels.available():
        return
    chain, Q, nv = _sample_chain()
    for hessian in (True, False):
        evaluations(Q, Q.copy(), np.ones((1, 6)), 1.0, hessian, chain, np.empty((1, nv)), np.empty((1, nv, nv) if hessian else (1, 0, 0)),
                    np.empty((1, 6, nv)), np.empty((1, 4, 4)))
    integrations(Q, np.zeros((1, nv)), chain, np.empty_like(Q))
