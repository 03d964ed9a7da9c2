"""Compiled kernels of the parallel robots' batched path: the legs' inverse kinematics (the
Newton iterations, the predictor, the checks) and the leg stiffness of a Gough-like leg.

The reference is the NumPy code of :mod:`stiffpin.parallel.ik` (:class:`LegsIK`),
:mod:`stiffpin.parallel.modes` (:class:`LegBranch`) and :mod:`stiffpin.stiffness`
(:func:`nullspace_complement`); each kernel here computes what it computes, row by row in
compiled loops. Only the Pinocchio calls stay in Python. Where the reference takes one decision
for a whole batch (``gauss_newton_step`` falls back to the damped solve for every row when one
row's plain solve fails) a kernel decides row by row with the same test, which changes nothing
but the path of that row's iterations (the solutions are polished to :data:`IK_POLISH`, so
they agree to round-off). Rows the kernels do not decide (an ill-conditioned leg) go back to
the reference, as the reference itself hands them on.

The module is long (about 830 lines) because each kernel is the loop form of a few lines of the
reference and is kept next to the small dense algebra (LU, Cholesky, log3) they share inlined.

Layouts: a group of G alike legs at m poses is M = G m rows, row r = g m + i (leg g, pose i);
``JF`` (M, 6, nv) holds the legs' LOCAL Jacobians (their chain models', in the tips' axes),
``q`` (M, chain nq) the legs' configurations. Pinocchio evaluates a pose once for all G legs,
on the group's probe tree (:class:`stiffpin.parallel.ik.ProbeTree`: WORLD joint Jacobians);
:func:`newton_iteration` reads each tip's placement from its probes (:func:`tip_from_probes`)
and turns its columns into the tip's axes (:func:`local_column`): the error and the Jacobian
the reference reads from its IK models (a free-flyer root over each leg).
"""

from __future__ import annotations

import math

import numpy as np

from stiffpin import kernels
from stiffpin.parallel.ik import IK_POLISH, IK_TOLERANCE, LIMITS, NOT_CONVERGED, OK, OTHER_MODE  # noqa: F401 - the reference's values


def _inline(function):
    """:func:`stiffpin.kernels.jit` for the small helpers, inlined into their callers (a call
    between compiled functions passing arrays costs their reference counts: more than a 6x6
    solve).
    """
    return kernels.jit(function, inline="always")


#: The compiled path's run of poses per lane (:data:`stiffpin.parallel.ik.IK_RUN`): its steps
#: cost less, so it takes longer runs and fewer cold starts.
IK_RUN = 128
#: Relative pivot of N^T C0 N under which :func:`stiffpin.stiffness.nullspace_complement`
#: refuses a leg.
PIVOT_TOLERANCE = 1e-10
_STEP_LIMIT = 0.5
_ACCEPT = 1e6
_TWO_PI = 2.0 * math.pi


# -- small dense linear algebra ----------------------------------------------------------------


@_inline
def lu_factor(a, piv):
    """LU with partial pivoting of the square a, in place (unit lower part below the diagonal),
    the row swaps into piv (n,); False where a pivot is zero or not finite.
    """
    n = a.shape[0]
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        piv[k] = p
        if big == 0.0 or not math.isfinite(big):
            return False
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
        pivot = a[k, k]  # read once: the stores below may alias it for the compiler
        for i in range(k + 1, n):
            f = a[i, k] / pivot
            a[i, k] = f
            for j in range(k + 1, n):
                a[i, j] -= f * a[k, j]
    return True


@_inline
def forward_substitute(L, x, unit):
    """X <- L^-1 x for lower triangular L (its diagonal taken as ones where ``unit``), in place."""
    for i in range(x.size):
        s = x[i]
        for j in range(i):
            s -= L[i, j] * x[j]
        x[i] = s if unit else s / L[i, i]


@_inline
def back_substitute(U, x):
    """X <- U^-1 x for upper triangular U, in place."""
    for i in range(x.size - 1, -1, -1):
        s = x[i]
        for j in range(i + 1, x.size):
            s -= U[i, j] * x[j]
        x[i] = s / U[i, i]


@_inline
def lu_apply(a, piv, b, x):
    """Solve with the factors of :func:`lu_factor`: x = A^-1 b, into x (b not changed)."""
    n = a.shape[0]
    x[:] = b
    for k in range(n):
        p = piv[k]
        if p != k:
            x[k], x[p] = x[p], x[k]
    forward_substitute(a, x, True)
    back_substitute(a, x)


@_inline
def transposed_product(A, B, out):
    """Out = A^T B (A (k, m), B (k, p), out (m, p)); A.T for the plain product."""
    for i in range(out.shape[0]):
        for c in range(out.shape[1]):
            t = 0.0
            for k in range(A.shape[0]):
                t += A[k, i] * B[k, c]
            out[i, c] = t


@_inline
def cholesky(H, L):
    """The Cholesky factor of the symmetric H into L (lower; H = L L^T), and the smallest relative
    pivot d_j / H_jj (as :func:`stiffpin.batched.cholesky_factor`: not positive where H is not
    positive definite, L then meaningless).
    """
    n = H.shape[0]
    relative = np.inf
    for j in range(n):
        d = H[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        relative = min(relative, d / H[j, j] if H[j, j] > 0 else -np.inf)
        root = math.sqrt(d) if d > 0 else 1.0
        L[j, j] = root
        for i in range(j + 1, n):
            t = H[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / root
    return relative


@_inline
def lu_solve(A, b, x, a, piv):
    """Solve A x = b (n x n) by LU with partial pivoting, into x; False where a pivot is zero or
    not finite. A and b are not changed; a (n, n) and piv (n,) hold the factors after.
    """
    a[:, :] = A
    if not lu_factor(a, piv):
        return False
    lu_apply(a, piv, b, x)
    return True


@_inline
def determinant(a, piv):
    """det(a) of a square matrix by LU with partial pivoting (0 on a zero pivot); a is
    overwritten by its factors, piv (n,) by the row swaps.
    """
    if not lu_factor(a, piv):
        return 0.0
    det = 1.0
    for k in range(a.shape[0]):
        det *= a[k, k] if piv[k] == k else -a[k, k]
    return det


@_inline
def damped_solve(A, e, damping, x):
    """Dq = (A^T A + damping^2 I)^-1 A^T e by Cholesky, into x (as :func:`stiffpin.parallel.ik.damped_solve`)."""
    n = A.shape[1]
    H = A.T @ A
    for i in range(n):
        H[i, i] += damping * damping
    b = A.T @ e
    L = np.zeros((n, n))
    cholesky(H, L)
    x[:] = b
    forward_substitute(L, x, False)
    back_substitute(L.T, x)


@_inline
def gauss_newton_step(A, e, damping, x, a, piv):
    """A Gauss-Newton step into x (as :func:`stiffpin.parallel.ik.gauss_newton_step`, row by row):
    the plain solve where A is square and its solution finite and below 1e6, else damped.
    Returns whether the plain solve was taken (then a (n, n) and piv (n,) hold A's LU factors).
    """
    if A.shape[0] == A.shape[1] and lu_solve(A, e, x, a, piv) and acceptable(x):
        return True
    damped_solve(A, e, damping, x)
    return False


@_inline
def acceptable(x):
    """The plain step's test of :func:`stiffpin.parallel.ik.gauss_newton_step`: finite, below 1e6."""
    for i in range(x.size):
        if not abs(x[i]) < _ACCEPT:  # also false for NaN
            return False
    return True


# -- rotations, integration ---------------------------------------------------------------------


@_inline
def log3(R, out):
    """Rotation vector [rad] of a rotation matrix R (3, 3) into out (3,) (as :func:`stiffpin.spatial.log3`;
    within 1e-4 rad of a half turn from the symmetric part, as Pinocchio's ``log3``).
    """
    vx = R[2, 1] - R[1, 2]
    vy = R[0, 2] - R[2, 0]
    vz = R[1, 0] - R[0, 1]
    cos = (R[0, 0] + R[1, 1] + R[2, 2] - 1.0) / 2.0
    cos = min(max(cos, -1.0), 1.0)
    angle = math.acos(cos)
    if angle > math.pi - 1e-4:
        # Near a half turn the skew part vanishes: the axis from the symmetric part
        # (1 - cos) a a^T + cos I, its largest component first, its sign from vee.
        theta = math.atan2(0.5 * math.sqrt(vx * vx + vy * vy + vz * vz), cos)
        c = math.cos(theta)
        k = 0
        for i in range(1, 3):
            if R[i, i] > R[k, k]:
                k = i
        ak = math.sqrt(max((R[k, k] - c) / (1.0 - c), 0.0))
        dot = 0.0
        for i in range(3):
            out[i] = ak if i == k else (R[i, k] + R[k, i]) / (2.0 * (1.0 - c) * ak)
        dot = out[0] * vx + out[1] * vy + out[2] * vz
        sign = -theta if dot < 0 else theta
        for i in range(3):
            out[i] *= sign
        return
    sin = math.sqrt(max(1.0 - cos * cos, 0.0))
    factor = 0.5 + angle * angle / 12.0 if angle < 1e-6 else angle / (2.0 * sin)
    out[0] = factor * vx
    out[1] = factor * vy
    out[2] = factor * vz


@_inline
def integrate(q, dq, solve_q, continuous):
    """Move the unknowns of one configuration q by dq, in place (as :meth:`LegBranch.integrate`)."""
    for i in range(solve_q.size):
        k = solve_q[i]
        if continuous[i]:
            c, s, d = q[k], q[k + 1], dq[i]
            q[k] = c * math.cos(d) - s * math.sin(d)
            q[k + 1] = s * math.cos(d) + c * math.sin(d)
        else:
            q[k] += dq[i]


@_inline
def _angle(q, k, continuous):
    return math.atan2(q[k + 1], q[k]) if continuous else q[k]


# -- the Newton iterations ---------------------------------------------------------------------


@_inline
def tip_error(R, p, p_target, R_target, scale, e, M):
    """The scaled local pose error of a tip at (R, p) (as :func:`stiffpin.spatial.pose_error_local`
    divided by the scale: R^T (p_target - p), log3(R^T R_target)), into e; returns its norm.
    M (3, 3) is work space.
    """
    d0, d1, d2 = p_target[0] - p[0], p_target[1] - p[1], p_target[2] - p[2]
    for a in range(3):
        e[a] = R[0, a] * d0 + R[1, a] * d1 + R[2, a] * d2
        for b in range(3):
            M[a, b] = R[0, a] * R_target[0, b] + R[1, a] * R_target[1, b] + R[2, a] * R_target[2, b]
    log3(M, e[3:])
    total = 0.0
    for i in range(6):
        e[i] /= scale[i]
        total += e[i] * e[i]
    return math.sqrt(total)


@_inline
def tip_from_probes(W, probe, R, p):
    """A tip's rotation R (3, 3) and position p (3,) in the world from the WORLD Jacobian columns
    W[:, probe] of its probe (rotations about the tip's own x, y, z at the tip, at the
    identity): their angular parts are R's columns and their linear parts p x R e_c, i.e.
    [p]x R, so [p]x = V R^T (its skew part, averaged). The same sums as
    :func:`stiffpin.kernels.serial.probe_point`, written here: numba's cache does not follow an
    inlined function into another file, so a kernel calling it would keep a stale copy.
    """
    for c in range(3):
        for a in range(3):
            R[a, c] = W[3 + a, probe[c]]
    for a, b, k in ((2, 1, 0), (0, 2, 1), (1, 0, 2)):
        s_ab = 0.0
        s_ba = 0.0
        for c in range(3):
            s_ab += W[a, probe[c]] * R[b, c]
            s_ba += W[b, probe[c]] * R[a, c]
        p[k] = 0.5 * (s_ab - s_ba)


@_inline
def local_column(W, col, R, p, J, c):
    """Column c of a leg's LOCAL Jacobian J (6, nv) (its chain model's, in the tip's axes) from
    a tree's WORLD column W[:, col], the tip at (R, p): the twist moved from the world origin to
    the tip (v + w x p), turned into the tip's axes (R^T).
    """
    w0, w1, w2 = W[3, col], W[4, col], W[5, col]
    v0 = W[0, col] + w1 * p[2] - w2 * p[1]
    v1 = W[1, col] + w2 * p[0] - w0 * p[2]
    v2 = W[2, col] + w0 * p[1] - w1 * p[0]
    for a in range(3):
        J[a, c] = R[0, a] * v0 + R[1, a] * v1 + R[2, a] * v2
        J[3 + a, c] = R[0, a] * w0 + R[1, a] * w1 + R[2, a] * w2


@kernels.jit
def newton_iteration(evaluated, poses, q_map, v_map, probe_v, JF, T, m, scale, ik_v, solve_q, continuous, q, err_norm, active, final,
                     Q_tree, moved, lu_rows, piv_rows, factored):
    """One iteration of :meth:`LegsIK._newton` for a group's legs at ``poses``, evaluated by its
    probe tree (:class:`stiffpin.parallel.ik.ProbeTree`).

    ``evaluated`` (k, 6, tree nv) holds the tree's WORLD joint Jacobians at those poses (one per
    pose, in order); each leg g of the group (its q at tree positions q_map[g], its columns
    v_map[g], its probes probe_v[g]) still ``active`` at a pose i has row r = g m + i: its LOCAL
    Jacobian (its chain model's, in the tip's axes) goes to JF[r] (M, 6, nv) (at its last
    evaluation; the unknowns' columns only at the others) and its error to err_norm[r];
    while above :data:`IK_POLISH` (and not already within :data:`IK_TOLERANCE` with its error
    no longer halving) it takes a Gauss-Newton step limited to 0.5 [rad or m] per unknown,
    q[r] (and its copy in the tree's Q_tree[i]) updated in place; else it stops (``active``
    cleared). A non-finite step stops its row (its error becomes inf). With ``final`` no step.

    Where the plain solve is taken its LU factors go to lu_rows (M, n, n), piv_rows (M, n) and
    factored (M,) is set (the predictor of the next pose reuses them).

    Returns the number of poses with a leg that moved (to evaluate again), written ascending
    into moved.
    """
    n = ik_v.size
    e = np.empty(6)
    M = np.empty((3, 3))
    R = np.empty((3, 3))
    p = np.empty(3)
    A = np.empty((6, n))
    dq = np.empty(n)
    count = 0
    for j in range(poses.size):
        i = poses[j]
        W = evaluated[j]
        again = False
        for leg in range(q_map.shape[0]):
            r = leg * m + i
            if not active[r]:
                continue
            J = JF[r]
            columns = v_map[leg]
            tip_from_probes(W, probe_v[leg], R, p)
            before = err_norm[r]
            now = tip_error(R, p, T[i, :3, 3], T[i, :3, :3], scale, e, M)
            err_norm[r] = now
            still = (now > IK_POLISH) and not ((now <= IK_TOLERANCE) and (now > 0.5 * before))
            if not still or final:
                # Its last evaluation: the whole Jacobian (the checks and the stiffness read it).
                for c in range(columns.size):
                    local_column(W, columns[c], R, p, J, c)
                active[r] = False
                continue
            # A step: only the unknowns' columns (the row is evaluated again).
            for b in range(n):
                local_column(W, columns[ik_v[b]], R, p, J, ik_v[b])
            for a in range(6):
                for b in range(n):
                    A[a, b] = J[a, ik_v[b]] / scale[a]
            factored[r] = gauss_newton_step(A, e, 1e-6 + 1e-3 * min(now, 1.0), dq, lu_rows[r], piv_rows[r])
            big = 0.0
            finite = True
            for b in range(n):
                if not math.isfinite(dq[b]):
                    finite = False
                big = max(big, abs(dq[b]))
            if not finite:
                err_norm[r] = np.inf
                active[r] = False
                continue
            factor = min(1.0, _STEP_LIMIT / max(big, 1e-300))
            for b in range(n):
                dq[b] *= factor
            integrate(q[r], dq, solve_q, continuous)
            for b in range(solve_q.size):
                k = solve_q[b]
                Q_tree[i, q_map[leg, k]] = q[r, k]
                if continuous[b]:
                    Q_tree[i, q_map[leg, k + 1]] = q[r, k + 1]
            again = True
        if again:
            moved[count] = i
            count += 1
    return count


# -- the predictor of the warm-started lanes ---------------------------------------------------


@kernels.jit
def predict(q_prev, J_prev, err_prev, lanes, delta, along, ratio, correction, has_correction, cold, scale, ik_v, solve_q, continuous,
            q_init, first_order, lu_rows, piv_rows, factored):
    """The starts of one step of :meth:`LegsIK._solve_group`'s lanes, into q_init and first_order.

    Rows r = g lanes + lane: q_prev, cold, q_init, first_order (M, nq); J_prev (M, 6, nv)
    the legs' LOCAL Jacobians; err_prev (M,); correction (M, n), has_correction (M,); per
    lane, delta (lanes, 6) the scaled pose step, along, ratio (lanes,). A row whose previous pose
    converged starts from its solution moved by the plain (or damped) solve of its Jacobian
    against the step, plus the previous predictor's error scaled by ``ratio`` where the run goes
    on ``along`` its way; a row whose previous pose did not starts from ``cold``. Where the
    previous pose's last Newton step was a plain solve (``factored``) its LU factors, of a
    Jacobian within that step of the solution's, stand for the solution's (a start only).
    """
    M = q_prev.shape[0]
    n = ik_v.size
    A = np.empty((6, n))
    dq = np.empty(n)
    lu_a, lu_piv = np.empty((n, n)), np.empty(n, np.int64)
    for r in range(M):
        lane = r % lanes
        first = first_order[r]
        first[:] = q_prev[r]
        start = q_init[r]
        if not err_prev[r] <= IK_TOLERANCE:
            start[:] = cold[r]
            continue  # (first_order is not used where the previous pose did not converge)
        reused = False
        if factored[r]:
            lu_apply(lu_rows[r], piv_rows[r], delta[lane], dq)
            reused = acceptable(dq)
        if not reused:
            for a in range(6):
                for b in range(n):
                    A[a, b] = J_prev[r, a, ik_v[b]] / scale[a]
            gauss_newton_step(A, delta[lane], 1e-9, dq, lu_a, lu_piv)
        integrate(first, dq, solve_q, continuous)
        start[:] = first
        if has_correction[r] and along[lane]:
            for b in range(n):
                dq[b] = correction[r, b] * ratio[lane]
            integrate(start, dq, solve_q, continuous)


@kernels.jit
def corrections(q, first_order, err, err_prev, solve_q, continuous, correction, has_correction):
    """The predictor's error q - first_order per unknown (angles wrapped to (-π, π]) and where
    it is known (converged from a warm start: err and err_prev within :data:`IK_TOLERANCE`), into
    correction (M, n) and has_correction (M,).
    """
    for r in range(q.shape[0]):
        for b in range(solve_q.size):
            k = solve_q[b]
            if continuous[b]:
                d = _angle(q[r], k, True) - _angle(first_order[r], k, True)
                correction[r, b] = math.atan2(math.sin(d), math.cos(d))
            else:
                correction[r, b] = q[r, k] - first_order[r, k]
        has_correction[r] = err[r] <= IK_TOLERANCE and err_prev[r] <= IK_TOLERANCE


@kernels.jit
def tree_configurations(q, q_map, neutral, Q):
    """A probe tree's q, Q (m, tree nq): ``neutral`` with each leg g's q[g m + i] at its
    positions q_map[g] (:meth:`stiffpin.parallel.ik.ProbeTree.configurations`).
    """
    m = Q.shape[0]
    for i in range(m):
        Q[i] = neutral
        for g in range(q_map.shape[0]):
            for k in range(q_map.shape[1]):
                Q[i, q_map[g, k]] = q[g * m + i, k]


@kernels.jit
def store_steps(t0, count, run, q, JF, err, q_out, J_out, err_out):
    """Steps t0 .. t0 + count - 1 of the lanes, kept in q (S, M, nq), JF (S, M, 6, nv),
    err (S, M) at their index less t0 (rows g lanes + lane), into the batch-ordered results
    q_out (G, n, nq), J_out (G, n, 6, nv), err_out (G, n): pose
    lane * run + t, where that is in the batch (not the padding).
    """
    G, n = q_out.shape[:2]
    lanes = q.shape[1] // G
    for g in range(G):
        for lane in range(lanes):
            r = g * lanes + lane
            for s in range(count):
                i = lane * run + t0 + s
                if i >= n:
                    break
                q_out[g, i] = q[s, r]
                err_out[g, i] = err[s, r]
                for a in range(6):
                    for b in range(J_out.shape[3]):
                        J_out[g, i, a, b] = JF[s, r, a, b]


# -- the checks --------------------------------------------------------------------------------


@kernels.jit
def check(q, J, R, err, scale, solve_v, idx, lo, hi, bounded, turn, ref, J_ref, spherical, universal_k,
          universal_continuous, reference_q, reference_signs, wanted, status):
    """The checks of :meth:`LegsIK._check` for one leg (as :meth:`LegBranch.normalize` and
    :meth:`LegBranch.signs`): converged, its plain unknowns brought by whole turns nearest the
    reference within their limits (in place) and
    within their limits, its mode functions' signs those wanted; into status (m,).

    Shapes: q (m, nq); J (m, 6, nv) in the tip's axes; R (m, 3, 3) the tips' rotations; err (m,);
    idx, lo, hi, bounded, turn, ref (p,) the plain unknowns' layout; J_ref (6, n);
    spherical (S, 3); universal_k (U,) the q index of each universal joint's first unknown,
    universal_continuous its kind; reference_signs, wanted (1 + S + U,).
    """
    m = q.shape[0]
    n = solve_v.size
    Jw = np.empty((6, n))
    P = np.empty((n, n))
    square = n == 6
    piv = np.empty(n, np.int64)
    reference_det_sign = np.sign(determinant(J_ref.copy(), piv)) if square else 1.0
    for i in range(m):
        if err[i] <= IK_TOLERANCE:
            status[i] = OK
        else:
            status[i] = NOT_CONVERGED
        inside = True
        for j in range(idx.size):
            v = q[i, idx[j]]
            shift = np.rint((ref[j] - v) / _TWO_PI)  # the turns nearest the reference (LegBranch.normalize)
            if bounded[j]:
                lowest = math.ceil((lo[j] - v) / _TWO_PI)
                highest = math.floor((hi[j] - v) / _TWO_PI)
                shift = min(max(shift, lowest), highest) if lowest <= highest else lowest
            v += turn[j] * shift * _TWO_PI
            q[i, idx[j]] = v
            if bounded[j] and not (v >= lo[j] and v <= hi[j]):
                inside = False
        if status[i] != OK:
            continue
        if not inside:
            status[i] = LIMITS
            continue
        if square:
            # det(J_ref^T J_world) = det(J_ref) det(R (+) R) det(S^-1) det(J_local): the sign of
            # det(J_ref) det(J_local), R (+) R a rotation and the scaling S positive.
            for a in range(6):
                for b in range(n):
                    P[a, b] = J[i, a, solve_v[b]]
            first = np.sign(determinant(P, piv)) * reference_det_sign
        else:
            for a in range(3):
                for b in range(n):
                    c = solve_v[b]
                    s_lin = 0.0
                    s_ang = 0.0
                    for k in range(3):
                        s_lin += R[i, a, k] * J[i, k, c]
                        s_ang += R[i, a, k] * J[i, 3 + k, c]
                    Jw[a, b] = s_lin / scale[a]
                    Jw[3 + a, b] = s_ang / scale[3 + a]
            transposed_product(J_ref, Jw, P)
            first = np.sign(determinant(P, piv))
        if first * reference_signs[0] != wanted[0]:
            status[i] = OTHER_MODE
            continue
        col = 1
        same = True
        for s in range(spherical.shape[0]):
            # det[a b c] of the three axes, in the tip's axes (a rotation keeps the determinant).
            a, b, c = solve_v[spherical[s, 0]], solve_v[spherical[s, 1]], solve_v[spherical[s, 2]]
            Ji = J[i]
            d = (Ji[3, a] * (Ji[4, b] * Ji[5, c] - Ji[5, b] * Ji[4, c]) - Ji[4, a] * (Ji[3, b] * Ji[5, c] - Ji[5, b] * Ji[3, c])
                 + Ji[5, a] * (Ji[3, b] * Ji[4, c] - Ji[4, b] * Ji[3, c]))
            if np.sign(d) * reference_signs[col] != wanted[col]:
                same = False
            col += 1
        for u in range(universal_k.size):
            k, cont = universal_k[u], universal_continuous[u]
            f = math.cos(_angle(q[i], k, cont) - _angle(reference_q, k, cont))
            if np.sign(f) * reference_signs[col] != wanted[col]:
                same = False
            col += 1
        if not same:
            status[i] = OTHER_MODE


# -- the leg stiffness of a Gough-like leg and eq. (5) -----------------------------------------


@_inline
def eliminate(a, x, n):
    """Gaussian elimination with partial pivoting of a (n, n) in place, the same row operations
    on x (n,): a's upper triangle becomes U (the multipliers are not kept), x becomes L^-1 P x.
    The operations and their order are :func:`lu_factor`'s then :func:`lu_apply`'s forward
    substitution (the same numbers), the pivot read once a step (the stores may alias it for
    the compiler: read again in the inner loop, a 6 x 6 took about twice as long).

    Returns False where a pivot is zero or not finite (a and x then meaningless).
    """
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(a[i, k]) > abs(a[p, k]):
                p = i
        pivot = a[p, k]
        if pivot == 0.0 or not math.isfinite(pivot):
            return False
        if p != k:
            for j in range(k, n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
            x[k], x[p] = x[p], x[k]
        x_k = x[k]
        for i in range(k + 1, n):
            f = a[i, k] / pivot
            for j in range(k + 1, n):
                a[i, j] -= f * a[k, j]
            x[i] -= f * x_k
    return True


@kernels.jit
def nullspace_complement(J, theta_cols, C_theta, ik_v, others, K, ok):
    """:func:`stiffpin.stiffness.nullspace_complement` per row: N = A^-T E over the non-passive
    positions ``others`` of the square A = J[:, ik_v], K = N (N^T C0 N)^-1 N^T with
    C0 = J_theta C_theta J_theta^T; into K (M, 6, 6) and ok (M,) (False where A is singular,
    N not finite or N^T C0 N not safely positive definite: those rows go back to the reference).

    Shapes: J (M, 6, nv); theta_cols (nt,) the spring columns, C_theta (nt, nt); ik_v (6,) the
    columns of A; others (r,). Where N is one column (r = 1, a Gough leg) each row solves
    A^T x = e_others by :func:`eliminate` on the augmented system (no factors kept) and, where
    C_theta is diagonal, sums x^T C0 x over its diagonal only: the numbers of
    :func:`nullspace_complement_general` to the last bit (the same partial pivoting and order of
    sums, the skipped terms exact zeros; a diagonal sum that is not finite is summed again in
    full) in half its time. Other legs take :func:`nullspace_complement_general`.
    """
    if others.size != 1 or ik_v.size != 6:
        nullspace_complement_general(J, theta_cols, C_theta, ik_v, others, K, ok)
        return
    other = others[0]
    nt = theta_cols.size
    diagonal = True
    for i in range(nt):
        for c in range(nt):
            if i != c and C_theta[i, c] != 0.0:
                diagonal = False
    a, x, v = np.empty((6, 6)), np.empty(6), np.empty(nt)
    n = 6  # A is 6 x 6
    for row in range(J.shape[0]):
        ok[row] = False
        for b in range(n):
            col = ik_v[b]
            for c in range(n):
                a[b, c] = J[row, c, col]  # A^T
            x[b] = 0.0
        x[other] = 1.0
        if not eliminate(a, x, n):
            continue
        back_substitute(a, x)  # x = N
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
            N[:, c] = x
        if not good:
            ok[row] = False
            continue
        transposed_product(Jt, N, JtN)
        transposed_product(C_theta.T, JtN, CJ)
        transposed_product(JtN, CJ, inner)
        if r == 1:
            s = inner[0, 0]
            if not s > 0:
                ok[row] = False
                continue
            root = math.sqrt(s)
            for i in range(6):
                for c in range(6):
                    K[row, i, c] = (N[i, 0] / root) * (N[c, 0] / root)
            ok[row] = True
            continue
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
            Y[:, c] = N[c, :]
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
    """Compile (or load from the cache) every kernel of this module on tiny inputs laid out as
    :class:`stiffpin.parallel.ik.LegsIK` and :mod:`stiffpin.parallel.aggregation` pass them
    (contiguous arrays: the lanes' working arrays, the batch-ordered results and their rows).
    """
    if not kernels.enabled():
        return
    # The small helpers are inlined into the kernels below: compiling them on their own here
    # would only add to the first run (the tests call them directly, and compile them then).
    rng = np.random.default_rng(0)
    A = rng.standard_normal((6, 6)) + 6 * np.eye(6)
    idx = np.arange(6, dtype=np.int64)
    cont = np.zeros(6, np.bool_)
    J = np.broadcast_to(A, (2, 6, 6)).copy()
    T = np.broadcast_to(np.eye(4), (2, 4, 4)).copy()
    q = np.zeros((2, 6))
    err = np.zeros(2)
    factors = (np.empty((2, 6, 6)), np.empty((2, 6), np.int64), np.zeros(2, np.bool_))
    # One probe tree of one leg: its six joints, then its probe's three columns (at the identity).
    W = np.zeros((2, 6, 9))
    W[:, :, :6] = A
    W[:, 3:, 6:] = np.eye(3)
    newton_iteration(W, np.arange(2, dtype=np.int64), idx[None].copy(), idx[None].copy(), np.arange(6, 9, dtype=np.int64)[None], J.copy(), T, 2,
                     np.ones(6), idx, idx, cont, q.copy(), np.full(2, np.inf), np.ones(2, np.bool_), False, np.zeros((2, 9)),
                     np.empty(2, np.int64), *factors)
    predict(q, J, err, 2, np.zeros((2, 6)), np.zeros(2, np.bool_), np.ones(2), np.zeros((2, 6)), np.zeros(2, np.bool_),
            q, np.ones(6), idx, idx, cont, q.copy(), np.empty_like(q), *factors)
    corrections(q, q.copy(), err, err, idx, cont, np.empty((2, 6)), np.empty(2, np.bool_))
    tree_configurations(q, idx[None].copy(), np.zeros(9), np.empty((2, 9)))
    store_steps(0, 1, 1, q[None], J[None], err[None], np.empty((1, 2, 6)), np.empty((1, 2, 6, 6)), np.empty((1, 2)))
    none = np.zeros(0, np.int64)
    check(q, J, np.broadcast_to(np.eye(3), (2, 3, 3)).copy(), err, np.ones(6), idx, idx, -np.ones(6), np.ones(6),
          np.ones(6, np.bool_), np.ones(6), np.zeros(6), A, np.zeros((0, 3), np.int64), none, np.zeros(0, np.bool_),
          np.zeros(6), np.ones(1), np.ones(1), np.empty(2, np.int8))
    K = np.empty((2, 6, 6))
    nullspace_complement(J, idx, np.eye(6), idx, np.array([5]), K, np.empty(2, np.bool_))
    aggregate(K[None], np.empty((2, 6, 6)))
