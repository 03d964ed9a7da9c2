"""Spatial algebra: rotations, poses, twists and wrenches, batched, in one place.

Conventions (the README's conventions section): 6-vectors are (linear, angular), twists
(v, omega) [m/s or m, rad] and wrenches (f, tau) [N, N·m]; roll-pitch-yaw follows URDF,
R = Rz(yaw) Ry(pitch) Rx(roll) (fixed axes x, y, z); a transform ``A2B`` or ``T_b_a`` maps
coordinates in frame A to frame B, 4x4 homogeneous. Pinocchio is imported only where a
function needs it, so the paper's linear algebra can use this module without it.

Every function takes a leading batch shape ``(...)``. The rotation and skew builders take the
trigonometric functions as arguments, so :mod:`stiffpin.symbolic` runs the same code on object
arrays of SymPy expressions.
"""

from __future__ import annotations

import math

import numpy as np

from stiffpin.exceptions import ConfigurationError

#: Names of a pose's coordinates, in order: translation [m], then URDF roll, pitch, yaw [rad].
POSE_COORDINATES = ("x", "y", "z", "roll", "pitch", "yaw")


def readonly(a, dtype=float) -> np.ndarray:
    """A read-only copy of ``a`` (results hand out arrays the caller cannot change)."""
    out = np.array(a, dtype=dtype)
    out.setflags(write=False)
    return out


#: Largest revolute angle [rad] that :func:`wrap_angle` reduces modulo 2π: beyond it (160 turns)
#: float64 cannot say which turn a value is on to better than 1e-13 rad, so it is left as given
#: (and a joint limit refuses it).
MAX_WRAPPED_ANGLE = 1e3
#: Largest offset accepted [m], in a URDF's ``<origin xyz=>`` as in a tool offset (``tcp=``): beyond
#: any robot, and far below where products of lengths overflow float64.
MAX_LENGTH = 1e9


def wrap_angle(angle, lower, upper, tolerance: float = 0.0) -> np.ndarray:
    """A revolute angle moved by whole turns into ``[lower, upper]``, where a turn fits.

    Parameters
    ----------
    angle: array, shape (...), angles [rad].
    lower, upper: arrays broadcastable to ``angle``, the joint limits [rad].
    tolerance: how far past a limit [rad] still counts as inside.

    Returns
    -------
    array, shape (...): ``angle`` itself where it is inside the limits (or beyond
    :data:`MAX_WRAPPED_ANGLE`, or where no turn of it is inside), else ``angle + 2πk`` inside.
    """
    a = np.asarray(angle, dtype=float)
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    with np.errstate(invalid="ignore"):
        inside = (a >= lower - tolerance) & (a <= upper + tolerance)
        moved = lower + np.mod(a - lower, 2.0 * np.pi)
        fits = np.isfinite(moved) & (moved <= upper + tolerance) & (np.abs(a) <= MAX_WRAPPED_ANGLE)
    return np.where(inside | ~fits, a, moved)


# -- rotations ---------------------------------------------------------------------------------


def rpy_to_matrix(rpy, *, cos=np.cos, sin=np.sin) -> np.ndarray:
    """URDF roll-pitch-yaw to rotation matrices: R = Rz(yaw) Ry(pitch) Rx(roll).

    Parameters
    ----------
    rpy: array, shape (..., 3) [rad], (roll, pitch, yaw).
    cos, sin: the trigonometric functions (``sympy.cos``/``sympy.sin`` on an object array).

    Returns
    -------
    array, shape (..., 3, 3), the rotation from the rotated frame to the reference frame.
    """
    rpy = np.asarray(rpy)
    r, p, y = rpy[..., 0], rpy[..., 1], rpy[..., 2]
    if rpy.dtype == object:
        cos, sin = np.frompyfunc(cos, 1, 1), np.frompyfunc(sin, 1, 1)
    cr, sr, cp, sp, cy, sy = cos(r), sin(r), cos(p), sin(p), cos(y), sin(y)
    rows = (
        (cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
        (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
        (-sp, cp * sr, cp * cr),
    )
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def matrix_to_rpy(R: np.ndarray) -> np.ndarray:
    """Rotation matrices to URDF roll-pitch-yaw [rad], shape (..., 3, 3) -> (..., 3).

    Pitch in [-pi/2, pi/2]; at gimbal lock (|pitch| = pi/2) roll takes the whole turn about
    the common axis, as Pinocchio's ``rpy.matrixToRpy``.
    """
    import pinocchio as pin

    R = np.asarray(R, dtype=float)
    if R.ndim == 2:
        return np.asarray(pin.rpy.matrixToRpy(R))
    flat = R.reshape(-1, 3, 3)
    return np.array([pin.rpy.matrixToRpy(m) for m in flat]).reshape(R.shape[:-2] + (3,))


def log3(R: np.ndarray) -> np.ndarray:
    """Rotation vector of rotation matrices, shape (..., 3, 3) -> (..., 3) [rad], batched."""
    if R.shape == (3, 3):
        return _log3_one(R)
    vee = np.empty(R.shape[:-1])  # filled in place: np.stack and einsum's trace cost half the call on 100 rotations
    vee[..., 0], vee[..., 1], vee[..., 2] = R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]
    # sin and cos of the angle from the skew and the trace, the angle by atan2: accurate up to a
    # half turn (an arccos of the trace loses half the digits there: 2.5e-9 rad at pi - 2e-4)
    sin = 0.5 * np.sqrt(vee[..., 0] ** 2 + vee[..., 1] ** 2 + vee[..., 2] ** 2)
    angle = np.arctan2(sin, 0.5 * (R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2] - 1.0))
    small = angle < 1e-6
    near_pi = angle > np.pi - 1e-4  # sin -> 0: Pinocchio's log3 below, and no division by it here
    factor = np.where(small, 0.5 + angle**2 / 12.0, angle / (2.0 * np.where(small | near_pi, 1.0, sin)))
    out = factor[..., None] * vee
    if np.any(near_pi):
        import pinocchio as pin

        for idx in zip(*np.nonzero(near_pi)):
            out[idx] = pin.log3(R[idx])
    return out


def _log3_one(R: np.ndarray) -> np.ndarray:
    """:func:`log3` of one matrix in scalar arithmetic, the same operations in the same order (a
    loop's Newton calls it per iteration: NumPy's per-call overhead was most of its cost).
    """
    a0, a1, a2 = R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]
    sin = 0.5 * math.sqrt(a0**2 + a1**2 + a2**2)
    angle = math.atan2(sin, 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0))
    if angle > np.pi - 1e-4:
        import pinocchio as pin

        return np.asarray(pin.log3(R))
    factor = 0.5 + angle**2 / 12.0 if angle < 1e-6 else angle / (2.0 * sin)
    return np.array([factor * a0, factor * a1, factor * a2])


# -- poses -------------------------------------------------------------------------------------


def transform_from_xyz_rpy(xyz, rpy) -> np.ndarray:
    """Homogeneous transform, shape (4, 4), from a translation [m] and URDF roll-pitch-yaw [rad]."""
    r, p, y = (float(v) for v in rpy)
    T = np.eye(4)
    T[:3, :3] = rpy_to_matrix(np.array([r, p, y]), cos=math.cos, sin=math.sin)
    T[:3, 3] = xyz
    return T


def pose_to_coordinates(T: np.ndarray) -> np.ndarray:
    """A 4x4 transform to (x, y, z, roll, pitch, yaw) [m, rad], shape (6,)."""
    T = np.asarray(T, dtype=float)
    return np.concatenate([T[:3, 3], matrix_to_rpy(T[:3, :3])])


def _check_rigid(T: np.ndarray, what: str) -> np.ndarray:
    R = T[..., :3, :3]
    if (
        not np.all(np.isfinite(T))
        or not np.allclose(R @ np.swapaxes(R, -1, -2), np.eye(3), atol=1e-9)
        or np.any(np.linalg.det(R) < 0)
        or not np.allclose(T[..., 3, :], [0, 0, 0, 1])
    ):
        raise ConfigurationError(f"{what} must be a rigid transform (orthonormal rotation, last row 0 0 0 1)")
    return np.array(T, dtype=float)


def pose_matrix(pose, what: str = "the pose") -> np.ndarray:
    """A 4x4 homogeneous transform from (x, y, z, roll, pitch, yaw) [m, rad] or a 4x4 array.

    Refused (:class:`ConfigurationError` naming ``what``): non-finite values, a translation
    beyond :data:`MAX_LENGTH`, an angle beyond :data:`MAX_WRAPPED_ANGLE` (a target at x = 1e308
    ran the compensation to "inf m away").
    """
    arr = np.asarray(pose, dtype=float)
    if arr.shape not in ((4, 4), (6,)):
        raise ConfigurationError(f"a pose is x y z roll pitch yaw [m, rad] or a 4x4 matrix, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ConfigurationError(f"{what} holds a non-finite value")
    _check_bounds(arr[:3, 3] if arr.shape == (4, 4) else arr[:3], None if arr.shape == (4, 4) else arr[3:], what)
    if arr.shape == (4, 4):
        return _check_rigid(arr, f"{what} (4x4)")
    return transform_from_xyz_rpy(arr[:3], arr[3:])


def _check_bounds(translations: np.ndarray, angles: np.ndarray | None, what: str) -> None:
    """Refuse a translation beyond :data:`MAX_LENGTH` or an angle beyond :data:`MAX_WRAPPED_ANGLE`."""
    if translations.size and np.max(np.abs(translations)) > MAX_LENGTH:
        raise ConfigurationError(f"{what}: a translation of {np.max(np.abs(translations)):g} m is beyond {MAX_LENGTH:g} m; give it in metres")
    if angles is not None and angles.size and np.max(np.abs(angles)) > MAX_WRAPPED_ANGLE:
        raise ConfigurationError(f"{what}: an angle of {np.max(np.abs(angles)):g} rad is beyond {MAX_WRAPPED_ANGLE:g} rad; give roll, pitch, yaw in radians")


def pose_matrices(poses) -> np.ndarray:
    """Batch version of :func:`pose_matrix`: (N, 6) or (N, 4, 4) -> (N, 4, 4)."""
    arr = np.asarray(poses, dtype=float)
    if arr.ndim == 2 and arr.shape[1] == 6:
        if not np.all(np.isfinite(arr)):
            raise ConfigurationError("poses hold a non-finite value")
        _check_bounds(arr[:, :3], arr[:, 3:], "a pose")
        T = np.zeros((arr.shape[0], 4, 4))
        T[:, :3, :3] = rpy_to_matrix(arr[:, 3:])
        T[:, :3, 3] = arr[:, :3]
        T[:, 3, 3] = 1.0
        return T
    if arr.ndim == 3 and arr.shape[1:] == (4, 4):
        if np.all(np.isfinite(arr)):
            _check_bounds(arr[:, :3, 3], None, "a pose")
        return _check_rigid(arr, "every 4x4 pose")
    raise ConfigurationError(f"poses are an (N, 6) array of x y z roll pitch yaw or (N, 4, 4), got shape {arr.shape}")


def pose_error(T_target: np.ndarray, T_current: np.ndarray) -> np.ndarray:
    """The twist-like error (p_target - p, log3(R_target R^T)) [m, rad], shape (N, 6), world axes."""
    e = np.empty((T_target.shape[0], 6))
    e[:, :3] = T_target[:, :3, 3] - T_current[:, :3, 3]
    e[:, 3:] = log3(T_target[:, :3, :3] @ np.swapaxes(T_current[:, :3, :3], 1, 2))
    return e


def pose_error_local(T_target: np.ndarray, T_current: np.ndarray) -> np.ndarray:
    """:func:`pose_error` in the current frame's axes: (R^T (p_target - p), log3(R^T R_target)).

    Same norm as the world-aligned error; Newton steps use it with LOCAL Jacobians.
    """
    Rt = np.swapaxes(T_current[:, :3, :3], 1, 2)
    e = np.empty((T_target.shape[0], 6))
    e[:, :3] = np.einsum("nij,nj->ni", Rt, T_target[:, :3, 3] - T_current[:, :3, 3])
    e[:, 3:] = log3(Rt @ T_target[:, :3, :3])
    return e


def tool_offset(tcp, reach: float | None = None) -> np.ndarray:
    """A tool offset as a 4x4 transform: (x, y, z) [m], (x, y, z, roll, pitch, yaw) [m, rad] or 4x4.

    reach: the robot's size [m] (its characteristic length); an offset longer than it is likely
    given in millimetres, and a :class:`~stiffpin.exceptions.LikelySlipWarning` says so.

    Raises
    ------
    ConfigurationError: for anything else, or non-finite values.
    """
    try:
        T = np.asarray(tcp, float) if not isinstance(tcp, str) else np.array([np.nan])
    except (TypeError, ValueError):
        T = np.array([np.nan])
    if T.shape == (3,):
        T = np.concatenate([T, np.zeros(3)])
    if T.shape not in ((6,), (4, 4)):
        raise ConfigurationError(f"tcp={tcp!r}: give x y z [m] or x y z roll pitch yaw [m, rad] in the frame's axes, or a 4x4 transform")
    T = pose_matrix(T, f"tcp={tcp!r}")
    length = float(np.linalg.norm(T[:3, 3]))
    if reach is not None and length > reach:
        import warnings

        from stiffpin.exceptions import LikelySlipWarning

        warnings.warn(f"the tool offset is {length:.4g} m long, beyond the robot's reach ({reach:.4g} m); if it is in millimetres, "
                      f"give {length / 1e3:.4g} m", LikelySlipWarning, stacklevel=3)
    return T


# -- twists and wrenches -----------------------------------------------------------------------


def skew(v) -> np.ndarray:
    """(v x), the skew-symmetric matrix of v; shape (..., 3) -> (..., 3, 3).

    Works on object arrays (SymPy entries) as well as floats.
    """
    v = np.asarray(v)
    if v.dtype != object:
        v = v.astype(float, copy=False)
    zero = v[..., 0] * 0
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    rows = ((zero, -z, y), (z, zero, -x), (-y, x, zero))
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def point_transfer(v) -> np.ndarray:
    """Eq. (6): J_v = [[I, (v x)], [0, I]], the twist at a point O from the twist at P, where
    ``v = P - O`` [m] (from the reference point to the leg's end point).

    Returns
    -------
    array, shape (..., 6, 6) (object dtype for object input).
    """
    v = np.asarray(v)
    S = skew(v)
    J = np.zeros(S.shape[:-2] + (6, 6), dtype=S.dtype)
    eye = np.eye(3, dtype=int) if S.dtype == object else np.eye(3)  # exact ones for SymPy entries
    J[..., :3, :3] = eye
    J[..., 3:, 3:] = eye
    J[..., :3, 3:] = S
    return J


def axes_block(R) -> np.ndarray:
    """blockdiag(R, R), shape (..., 6, 6): twists and wrenches in a frame's axes to the axes R maps to."""
    R = np.asarray(R)
    B = np.zeros(R.shape[:-2] + (6, 6), dtype=R.dtype if R.dtype == object else float)
    B[..., :3, :3] = R
    B[..., 3:, 3:] = R
    return B


def to_local_axes(K: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Stiffness in world-aligned axes -> in the frame's own axes (R: frame to world), batched."""
    B = axes_block(R)
    return np.swapaxes(B, -1, -2) @ K @ B


def to_world_axes(K: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Stiffness in a frame's own axes -> in world-aligned axes (R: frame to world), batched."""
    B = axes_block(R)
    return B @ K @ np.swapaxes(B, -1, -2)


def canonical_basis(Q: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """An orthonormal basis of span(Q) aligned with the world axes where the subspace allows.

    Greedy: the world axis with the largest projection on the subspace (the lowest index among
    equal ones) gives the first vector, its projection normalized; the rest of the subspace,
    orthogonal to it, gives the next ones the same way. A subspace that contains world axes gets
    those axes (the xy plane gives x and y; all of space gives x, y, z); a line gets its
    direction with its largest component positive. So a degenerate eigenspace or a set of free
    motions reads the same on every run and every machine.

    Parameters
    ----------
    Q: array, shape (3, r), orthonormal columns.
    tol: relative size below which a component is round-off (set to 0).

    Returns
    -------
    array, shape (3, r), orthonormal, spanning span(Q).
    """
    Q = np.asarray(Q, float)
    r = Q.shape[1]
    basis = np.zeros((Q.shape[0], r))
    rest = Q.copy()
    for k in range(r):
        P = rest @ rest.T  # projector on what is left of the subspace
        lengths = np.linalg.norm(P, axis=0)
        i = int(np.flatnonzero(lengths >= lengths.max() * (1 - 1e-12))[0])
        u = P[:, i] / lengths[i]
        u = np.where(np.abs(u) < tol, 0.0, u)
        u /= np.linalg.norm(u)
        basis[:, k] = u
        rest = rest - np.outer(u, u @ rest)  # remove u, then re-orthonormalize the rest
        if k + 1 < r:
            U, S, _ = np.linalg.svd(rest, full_matrices=False)
            rest = U[:, : r - k - 1]
    return basis + 0.0


def _first_largest(lengths: np.ndarray) -> np.ndarray:
    """Per row, the first index whose value is the row's largest (ties within 1e-12 relative)."""
    return np.argmax(lengths >= lengths.max(axis=-1, keepdims=True) * (1 - 1e-12), axis=-1)


def _clean_unit(u: np.ndarray, tol: float) -> np.ndarray:
    u = np.where(np.abs(u) < tol, 0.0, u)
    return u / np.linalg.norm(u, axis=-1, keepdims=True)


def plane_bases(normals: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """:func:`canonical_basis` of the planes orthogonal to unit ``normals``, batched.

    Parameters
    ----------
    normals: array, shape (M, 3), unit.

    Returns
    -------
    array, shape (M, 3, 2): the greedy basis of each plane, the world axis nearest the plane
    first (what :func:`canonical_basis` gives for any basis of the plane).
    """
    n = np.asarray(normals, float)
    rows = np.arange(n.shape[0])
    i = _first_largest(np.sqrt(np.maximum(1.0 - n**2, 0.0)))  # projection of e_i on the plane
    u1 = -n * n[rows, i][:, None]
    u1[rows, i] += 1.0
    u1 = _clean_unit(u1, tol)
    w = np.cross(n, u1)
    j = _first_largest(np.abs(w))
    u2 = _clean_unit(w * np.sign(w[rows, j])[:, None], tol)
    return np.stack([u1, u2], axis=-1) + 0.0


def canonical_eigenvectors(values: np.ndarray, vectors: np.ndarray, rtol: float = 1e-9) -> np.ndarray:
    """Eigenvectors with each group of equal eigenvalues given in :func:`canonical_basis`.

    Parameters
    ----------
    values: array, shape (N, n), ascending (``numpy.linalg.eigh``).
    vectors: array, shape (N, n, n), the eigenvectors as columns.
    rtol: eigenvalues within ``rtol`` times an item's largest magnitude are equal (a group
        starts at its smallest value).

    Returns
    -------
    array, shape (N, n, n): a new array; items without repeated eigenvalues are unchanged.
    For n = 3 (the principal stiffnesses) it is vectorized: a triple group is the identity, a
    pair the plane orthogonal to the third vector (:func:`plane_bases`).
    """
    vectors = np.array(vectors, float)
    scale = np.maximum(np.abs(values).max(axis=-1, initial=0.0), 1e-300) * rtol
    if values.shape[-1] == 3:
        low, high, triple = values[:, 1] - values[:, 0] <= scale, values[:, 2] - values[:, 1] <= scale, values[:, 2] - values[:, 0] <= scale
        vectors[triple] = np.eye(3)
        for mask, pair, normal in ((low & ~triple, [0, 1], 2), (~low & high, [1, 2], 0)):
            if mask.any():
                vectors[np.ix_(mask, range(3), pair)] = plane_bases(vectors[mask, :, normal])
        return vectors
    repeated = np.any(np.diff(values, axis=-1) <= scale[:, None], axis=-1)
    for i in np.flatnonzero(repeated):
        start = 0
        for end in range(1, values.shape[1] + 1):
            if end == values.shape[1] or values[i, end] - values[i, start] > scale[i]:
                if end - start > 1:
                    vectors[i, :, start:end] = canonical_basis(vectors[i, :, start:end])
                start = end
    return vectors
