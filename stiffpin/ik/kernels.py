"""Compiled kernels of the inverse kinematics (the numba backend, :mod:`stiffpin.ik.backends`):
the Newton iterations, the lanes' predictor, the limit and working-mode checks, row by row.

The NumPy backend is the reference: each kernel computes what it computes (the same evaluation
model, the probe tree of :mod:`stiffpin.ik.probe`; the same thresholds, :mod:`stiffpin.tolerances`),
row by row in compiled loops; only the Pinocchio calls stay in Python. Where the reference takes
one decision for a whole batch (its Gauss-Newton step falls back to the damped solve for every
row when one row's plain solve fails) a kernel decides row by row with the same test, which
changes nothing but the path of that row's iterations (the solutions are polished to
``IK_POLISH``, so they agree to round-off). The small dense algebra is
:mod:`stiffpin.kernels.dense` (hand-written: ``scripts/bench_ik_algebra.py``).

Layouts: a group of G alike legs at m poses is M = G m rows, row r = g m + i (leg g, pose i);
``JF`` (M, 6, nv) holds the legs' LOCAL Jacobians (their chain models', in the tips' axes),
``q`` (M, chain nq) the legs' configurations. Pinocchio evaluates a pose once for all G legs, on
the group's probe tree (WORLD joint Jacobians); :func:`newton_iteration` reads each tip's
placement from its probes (:func:`tip_from_probes`) and turns its columns into the tip's axes
(:func:`local_column`). Arguments travel in the tuples the driver builds once: ``layout``
(q_map, v_map, probe_v) of the probe tree, ``unknowns`` (solve_v, solve_q, continuous) and
``checks`` of a :class:`~stiffpin.ik.modes.LegBranch`, ``factors`` (lu_rows, piv_rows, factored).
"""

from __future__ import annotations

import math

import numpy as np

from stiffpin import kernels
from stiffpin.ik.status import LIMITS, NOT_CONVERGED, OK, OTHER_MODE
from stiffpin.kernels.dense import (
    back_substitute,
    cholesky,
    determinant,
    forward_substitute,
    inline,
    lu_apply,
    lu_solve,
    shared,
    transposed_product,
)
from stiffpin.tolerances import (
    IK_DAMPING,
    IK_DAMPING_SLOPE,
    IK_PLAIN_STEP_BOUND,
    IK_POLISH,
    IK_PREDICTOR_DAMPING,
    IK_STEP_LIMIT,
    IK_TOLERANCE,
)

_TWO_PI = 2.0 * math.pi


# -- the steps ---------------------------------------------------------------------------------


@shared
def damped_solve(A, e, damping, x):
    """Dq = (A^T A + damping^2 I)^-1 A^T e by Cholesky, into x (as :func:`stiffpin.ik.backends.damped_solve`)."""
    n = A.shape[1]
    H, b = np.empty((n, n)), np.empty(n)
    transposed_product(A, A, H)  # loops, not A.T @ A: numba's BLAS call compiles per layout
    for i in range(n):
        H[i, i] += damping * damping
        t = 0.0
        for k in range(A.shape[0]):
            t += A[k, i] * e[k]
        b[i] = t
    L = np.zeros((n, n))
    cholesky(H, L)
    for i in range(n):  # loops, not x[:] = b: numba's slice copy compiles a formatted error message
        x[i] = b[i]
    forward_substitute(L, x, False)
    back_substitute(L.T, x)


@inline
def gauss_newton_step(A, e, damping, x, a, piv):
    """A Gauss-Newton step into x (as :func:`stiffpin.ik.backends.gauss_newton_step`, row by row):
    the plain solve where A is square and its solution finite and below ``IK_PLAIN_STEP_BOUND``, else damped.
    Returns whether the plain solve was taken (then a (n, n) and piv (n,) hold A's LU factors).
    """
    if A.shape[0] == A.shape[1] and lu_solve(A, e, x, a, piv) and acceptable(x):
        return True
    damped_solve(A, e, damping, x)
    return False


@inline
def acceptable(x):
    """The plain step's test of :func:`stiffpin.ik.backends.gauss_newton_step`: finite, below ``IK_PLAIN_STEP_BOUND``."""
    for i in range(x.size):
        if not abs(x[i]) < IK_PLAIN_STEP_BOUND:  # also false for NaN
            return False
    return True


# -- rotations, integration ---------------------------------------------------------------------


@shared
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


@inline
def integrate(q, dq, solve_q, continuous):
    """Move the unknowns of one configuration q by dq, in place (as :func:`stiffpin.ik.backends.integrate`)."""
    for i in range(solve_q.size):
        k = solve_q[i]
        if continuous[i]:
            c, s, d = q[k], q[k + 1], dq[i]
            q[k] = c * math.cos(d) - s * math.sin(d)
            q[k + 1] = s * math.cos(d) + c * math.sin(d)
        else:
            q[k] += dq[i]


@inline
def _angle(q, k, continuous):
    return math.atan2(q[k + 1], q[k]) if continuous else q[k]


# -- the Newton iterations ---------------------------------------------------------------------


@inline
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


@inline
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


@inline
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
def newton_iteration(evaluated, poses, T, scale, layout, unknowns, state, factors, final, Q_tree, moved):
    """One Newton iteration (:meth:`stiffpin.ik.backends.NumpyBackend.newton_iteration`,
    compiled) for a group's legs at ``poses`` of T (m, 4, 4), evaluated by its probe tree
    (:class:`stiffpin.ik.probe.ProbeTree`, ``layout``; Q_tree (m, tree nq) its configurations).

    ``evaluated`` (k, 6, tree nv) holds the tree's WORLD joint Jacobians at those poses (one per
    pose, in order); ``state`` is (q, JF, err_norm, active) of the M = G m rows; each leg g of
    the group (its q at tree positions q_map[g], its columns v_map[g], its probes probe_v[g])
    still ``active`` at a pose i has row r = g m + i: its LOCAL
    Jacobian (its chain model's, in the tip's axes) goes to JF[r] (M, 6, nv) (at its last
    evaluation; the unknowns' columns only at the others) and its error to err_norm[r];
    while above :data:`IK_POLISH` (and not already within :data:`IK_TOLERANCE` with its error
    no longer halving) it takes a Gauss-Newton step limited to ``IK_STEP_LIMIT`` per unknown,
    q[r] (and its copy in the tree's Q_tree[i]) updated in place; else it stops (``active``
    cleared). A non-finite step stops its row (its error becomes inf). With ``final`` no step.

    Where the plain solve is taken its LU factors go to ``factors`` (lu_rows (M, n, n),
    piv_rows (M, n)) and factored (M,) is set (the predictor of the next pose reuses them).

    Returns the number of poses with a leg that moved (to evaluate again), written ascending
    into moved.
    """
    q_map, v_map, probe_v = layout
    ik_v, solve_q, continuous = unknowns
    q, JF, err_norm, active = state
    lu_rows, piv_rows, factored = factors
    m = Q_tree.shape[0]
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
            factored[r] = gauss_newton_step(A, e, IK_DAMPING + IK_DAMPING_SLOPE * min(now, 1.0), dq, lu_rows[r], piv_rows[r])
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
            factor = min(1.0, IK_STEP_LIMIT / max(big, 1e-300))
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
def predict(previous, lanes, steps, corrected, cold, scale, unknowns, q_init, first_order, factors):
    """The starts of one step of the lanes of :meth:`stiffpin.ik.solver.IKSolver._solve_group`,
    into q_init and first_order.

    Rows r = g lanes + lane: cold, q_init, first_order (M, nq); ``previous`` (q_prev (M, nq),
    J_prev (M, 6, nv) the legs' LOCAL Jacobians, err_prev (M,)) the step before; ``corrected``
    (correction (M, n), has_correction (M,)); per lane, ``steps`` (delta (lanes, 6) the scaled
    pose step, along, ratio (lanes,)). A row whose previous pose
    converged starts from its solution moved by the plain (or damped) solve of its Jacobian
    against the step, plus the previous predictor's error scaled by ``ratio`` where the run goes
    on ``along`` its way; a row whose previous pose did not starts from ``cold``. Where the
    previous pose's last Newton step was a plain solve (``factored``) its LU factors, of a
    Jacobian within that step of the solution's, stand for the solution's (a start only).
    """
    q_prev, J_prev, err_prev = previous
    delta, along, ratio = steps
    correction, has_correction = corrected
    ik_v, solve_q, continuous = unknowns
    lu_rows, piv_rows, factored = factors
    M = q_prev.shape[0]
    n = ik_v.size
    A = np.empty((6, n))
    dq = np.empty(n)
    lu_a, lu_piv = np.empty((n, n)), np.empty(n, np.int64)
    for r in range(M):
        lane = r % lanes
        first = first_order[r]
        for i in range(first.shape[0]):
            first[i] = q_prev[r, i]
        start = q_init[r]
        if not err_prev[r] <= IK_TOLERANCE:
            for i in range(start.shape[0]):
                start[i] = cold[r, i]
            continue  # (first_order is not used where the previous pose did not converge)
        reused = False
        if factored[r]:
            lu_apply(lu_rows[r], piv_rows[r], delta[lane], dq)
            reused = acceptable(dq)
        if not reused:
            for a in range(6):
                for b in range(n):
                    A[a, b] = J_prev[r, a, ik_v[b]] / scale[a]
            gauss_newton_step(A, delta[lane], IK_PREDICTOR_DAMPING, dq, lu_a, lu_piv)
        integrate(first, dq, solve_q, continuous)
        for i in range(start.shape[0]):
            start[i] = first[i]
        if has_correction[r] and along[lane]:
            for b in range(n):
                dq[b] = correction[r, b] * ratio[lane]
            integrate(start, dq, solve_q, continuous)


@kernels.jit
def corrections(q, first_order, err, err_prev, unknowns, corrected):
    """The predictor's error q - first_order per unknown (angles wrapped to (-π, π]) and where
    it is known (converged from a warm start: err and err_prev within ``IK_TOLERANCE``), into
    ``corrected``: correction (M, n) and has_correction (M,).
    """
    _, solve_q, continuous = unknowns
    correction, has_correction = corrected
    for r in range(q.shape[0]):
        for b in range(solve_q.size):
            k = solve_q[b]
            if continuous[b]:
                d = _angle(q[r], k, True) - _angle(first_order[r], k, True)
                correction[r, b] = math.atan2(math.sin(d), math.cos(d))
            else:
                correction[r, b] = q[r, k] - first_order[r, k]
        has_correction[r] = err[r] <= IK_TOLERANCE and err_prev[r] <= IK_TOLERANCE


# -- the checks --------------------------------------------------------------------------------


@kernels.jit
def check(q, J, R, err, scale, checks, wanted, status):
    """The checks of :meth:`stiffpin.ik.backends.NumpyBackend.check` for one leg (as
    :meth:`LegBranch.normalize` and :meth:`LegBranch.signs`): converged, its plain unknowns
    brought by whole turns nearest the reference within their limits (in place) and within
    their limits, its mode functions' signs those wanted; into status (m,).

    Shapes: q (m, nq); J (m, 6, nv) in the tip's axes; R (m, 3, 3) the tips' rotations; err (m,);
    ``checks`` (:attr:`LegBranch.kernel_checks`): solve_v (n,); idx, lo, hi, bounded, turn, ref
    (p,) the plain unknowns' layout; J_ref (6, n); spherical (S, 3); universal_k (U,) the q index
    of each universal joint's first unknown, universal_continuous its kind; reference_q;
    reference_signs (1 + S + U,); wanted (1 + S + U,).
    """
    solve_v, idx, lo, hi, bounded, turn, ref, J_ref, spherical, universal_k, universal_continuous, reference_q, reference_signs = checks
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


def warm_up() -> None:
    """Compile (or load from the cache) every kernel of this module on tiny inputs laid out as
    :class:`stiffpin.ik.solver.IKSolver` passes them (contiguous arrays: the lanes' working
    arrays, the batch-ordered results and their rows).
    """
    if not kernels.available():
        return
    # The small helpers are inlined into the kernels below: compiling them on their own here
    # would only add to the first run (the tests call them directly, and compile them then).
    rng = np.random.default_rng(0)
    A = rng.standard_normal((6, 6)) + 6 * np.eye(6)
    idx = np.arange(6, dtype=np.int64)
    cont = np.zeros(6, np.bool_)
    unknowns = (idx, idx, cont)
    J = np.broadcast_to(A, (2, 6, 6)).copy()
    T = np.broadcast_to(np.eye(4), (2, 4, 4)).copy()
    q = np.zeros((2, 6))
    err = np.zeros(2)
    factors = (np.empty((2, 6, 6)), np.empty((2, 6), np.int64), np.zeros(2, np.bool_))
    # One probe tree of one leg: its six joints, then its probe's three columns (at the identity).
    W = np.zeros((2, 6, 9))
    W[:, :, :6] = A
    W[:, 3:, 6:] = np.eye(3)
    layout = (idx[None].copy(), idx[None].copy(), np.arange(6, 9, dtype=np.int64)[None])
    state = (q.copy(), J.copy(), np.full(2, np.inf), np.ones(2, np.bool_))
    newton_iteration(W, np.arange(2, dtype=np.int64), T, np.ones(6), layout, unknowns, state, factors, False, np.zeros((2, 9)),
                     np.empty(2, np.int64))
    corrected = (np.zeros((2, 6)), np.zeros(2, np.bool_))
    predict((q, J, err), 2, (np.zeros((2, 6)), np.zeros(2, np.bool_), np.ones(2)), corrected, q, np.ones(6), unknowns, q.copy(),
            np.empty_like(q), factors)
    corrections(q, q.copy(), err, err, unknowns, (np.empty((2, 6)), np.empty(2, np.bool_)))
    none = np.zeros(0, np.int64)
    checks = (idx, idx, -np.ones(6), np.ones(6), np.ones(6, np.bool_), np.ones(6), np.zeros(6), A, np.zeros((0, 3), np.int64), none,
              np.zeros(0, np.bool_), np.zeros(6), np.ones(1))
    check(q, J, np.broadcast_to(np.eye(3), (2, 3, 3)).copy(), err, np.ones(6), checks, np.ones(1), np.empty(2, np.int8))
