"""K_C of a chain and of a robot: the paper's recursion on SymPy matrices.

- Each chain is solved in the axes of the link where its first moving joint sits and at the
  origin of its last spring or moving joint, where the columns are short (for a Stewart-Gough
  leg the three spherical-joint columns are columns of the identity: trivial joints, eq. (8)).
  The result is carried to the chain's frame by eq. (6) and rotated to world-aligned axes:
  section III's "virtual rigid link" v_i. This is exact; it only keeps the expressions small.
- K_C^0 (eq. (2)'s first block; Salisbury's J^-T K_theta J^-1 when J_theta is square), then one
  passive column at a time: eq. (8) for a column of the identity, eq. (7) otherwise, through the
  same functions the numeric engine uses (:func:`stiffpin.stiffness.trivial_reduction_step`,
  :func:`stiffpin.stiffness.passive_reduction_step`, on object arrays of SymPy expressions),
  each step followed by ``cancel``. A column whose mu vanishes identically is a redundant passive
  joint and is skipped, as in the numeric recursion. Where K_C^0 does not exist (rank J_theta <
  6), the null-space form N (N^T C0 N)^-1 N^T is used.
- Parallel robots: eq. (5), the legs' stiffnesses summed at the platform reference point.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import numpy as np
import sympy as sp

from stiffpin import stiffness as sm
from stiffpin.exceptions import ConfigurationError, NameNotFound, StiffpinError
from stiffpin.spatial import point_transfer, to_local_axes, to_world_axes
from stiffpin.symbolic.algebra import is_zero, matrix, objects, reduce_radicals, simplify_matrix
from stiffpin.symbolic.kinematics import chain_jacobians, frame_rotation
from stiffpin.symbolic.model import SymbolicModel, exact_configuration


def _cancel(K: np.ndarray) -> np.ndarray:
    return np.vectorize(sp.cancel, otypes=[object])(K)


def _unit_index(column: sp.Matrix) -> int | None:
    """P when ``column`` is +-e_p (a trivial passive joint, section IV.B), else None."""
    nonzero = [i for i, x in enumerate(column) if x != 0]
    if len(nonzero) == 1 and column[nonzero[0]] in (1, -1):
        return nonzero[0]
    return None


def reduce_passive(K0: sp.Matrix, J_q: sp.Matrix, radicals: Mapping | None = None) -> sp.Matrix:
    """Eqs. (4), (7), (8): the passive joints' reduction of K_C^0, one column at a time.

    A column of the identity (+-e_p, a trivial joint) takes eq. (8), any other eq. (7); both are
    the numeric engine's functions applied to SymPy entries. A column whose mu is identically
    zero (a redundant passive joint) is skipped, which is exact.

    Parameters
    ----------
    K0: Matrix (6, 6), the stiffness with the passive joints locked.
    J_q: Matrix (6, n_q), in the same axes and at the same point as K0.
    """
    K = objects(K0)[None]  # a batch of one, the shape stiffness.py's functions take
    for i in range(J_q.shape[1]):
        col = J_q[:, i].applyfunc(sp.cancel)
        p = _unit_index(col)
        if p is not None:
            if is_zero(K[0, p, p], radicals):
                continue
            K = sm.trivial_reduction_step(K, p)  # eq. (8)
        else:
            mu = (col.T * matrix(K[0]) * col)[0, 0]
            if is_zero(mu, radicals):
                continue
            K = sm.passive_reduction_step(K, objects(col)[None])  # eq. (7)
        K = _cancel(K)
    return matrix(K[0])


def _inverse(M: sp.Matrix, radicals) -> sp.Matrix | None:
    try:
        return M.inv(method="LU", iszerofunc=lambda e: is_zero(e, radicals)).applyfunc(sp.cancel)
    except (ValueError, sp.matrices.exceptions.NonInvertibleMatrixError):
        return None


def _series_stiffness(J_theta: sp.Matrix, blocks: list, radicals) -> sp.Matrix | None:
    """K_C^0 of springs in series without a symbolic 6x6 inverse, or None without a 6-D spring.

    The last 6-D spring alone gives J_s^-T K_s J_s^-1, where J_s = [[R, -(d x) R], [0, R]]
    (R its axes, d = P - its origin) has the closed-form inverse [[R^T, R^T (d x)], [0, R^T]];
    each other spring then adds its compliance: (C + J C_b J^T)^-1 = K - K J (K_b + J^T K J)^-1
    J^T K; for a joint spring of stiffness k, K - u u^T / (k + mu) with u = K j, mu = j^T K j
    (eq. (7)'s form, with a finite stiffness).
    """
    starts = np.cumsum([0] + [b.shape[0] for b in blocks])
    six = [i for i, b in enumerate(blocks) if b.shape == (6, 6)]
    if not six:
        return None
    last = six[-1]
    Js = J_theta[:, starts[last] : starts[last] + 6]
    R, d_skew = Js[3:, 3:], -(Js[:3, 3:] * Js[3:, 3:].T)
    Js_inv = sp.zeros(6, 6)
    Js_inv[:3, :3], Js_inv[:3, 3:], Js_inv[3:, 3:] = R.T, R.T * d_skew, R.T
    Js_inv = Js_inv.applyfunc(lambda e: reduce_radicals(e, radicals))
    K = (Js_inv.T * blocks[last] * Js_inv).applyfunc(sp.cancel)
    for i, block in enumerate(blocks):
        if i == last:
            continue
        J = J_theta[:, starts[i] : starts[i + 1]]
        KJ = (K * J).applyfunc(sp.cancel)
        if block.shape == (1, 1):
            mu = sp.cancel((J.T * KJ)[0, 0] + block[0, 0])
            K = (K - KJ * KJ.T / mu).applyfunc(sp.cancel)
        else:
            inner = _inverse((block + J.T * KJ).applyfunc(sp.cancel), radicals)
            K = (K - KJ * inner * KJ.T).applyfunc(sp.cancel)
    return K


def chain_stiffness_local(J_theta: sp.Matrix, blocks: list, J_q: sp.Matrix, radicals: Mapping | None = None) -> sp.Matrix:
    """K_C of one chain from its Jacobians, in the Jacobians' axes and point.

    ``blocks`` are the springs' stiffness matrices in column order (1x1 for a joint spring,
    6x6 for a link spring): K_theta = blockdiag(blocks).

    K_C^0 = J_theta^-T K_theta J_theta^-1 when J_theta is square and invertible (Salisbury),
    else (J_theta K_theta^-1 J_theta^T)^-1 (eq. (2)); then :func:`reduce_passive`. Where K_C^0
    does not exist (rank J_theta < 6), K_C = N (N^T C0 N)^-1 N^T with N a basis of null(J_q^T).

    Raises
    ------
    StiffpinError: the springs and passive joints leave a rigid direction (K_C is infinite).
    """
    K0 = _series_stiffness(J_theta, blocks, radicals)
    K_theta = sp.diag(*blocks) if blocks else sp.zeros(0, 0)
    if K0 is None and J_theta.shape == (6, 6):
        J_inv = _inverse(J_theta, radicals)
        if J_inv is not None:
            K0 = (J_inv.T * K_theta * J_inv).applyfunc(sp.cancel)
    if K0 is not None:
        return reduce_passive(K0, J_q, radicals)
    C_theta = sp.diag(*[b.inv().applyfunc(sp.cancel) for b in blocks]) if blocks else sp.zeros(0, 0)
    C0 = (J_theta * C_theta * J_theta.T).applyfunc(sp.cancel)  # eq. (2)
    if J_theta.shape[1] >= 6:
        K0 = _inverse(C0, radicals)
        if K0 is not None:
            return reduce_passive(K0, J_q, radicals)
    null = (
        J_q.T.nullspace(iszerofunc=lambda e: is_zero(e, radicals), simplify=sp.cancel)
        if J_q.shape[1]
        else [v for v in sp.eye(6).columnspace()]
    )
    if not null:
        return sp.zeros(6, 6)
    N = sp.Matrix.hstack(*null)
    inner = _inverse((N.T * C0 * N).applyfunc(sp.cancel), radicals)
    if inner is None:
        raise StiffpinError(
            "the springs and passive joints do not span every twist: the chain is rigid along some direction, so K_C is infinite"
        )
    return (N * inner * N.T).applyfunc(sp.cancel)


def chain_stiffness(model: SymbolicModel, frame: str, q: Mapping | None = None) -> sp.Matrix:
    """K_C of the serial chain to ``frame``, world-aligned axes at the frame's origin.

    Computed at a point P of the chain in local axes (see the module notes), then eq. (6):
    K = J_v^-T (B K_P B^T) J_v^-1 with B = blockdiag(R_C, R_C) and v = P - O.
    """
    q = exact_configuration(model, q)
    # The cosine and sine of each joint angle become symbols c, s with s**2 = 1 - c**2, so
    # that reduce_radicals keeps trigonometric entries canonical; they are put back at the end.
    trig, back = {}, {}
    for angle in set(q.values()):
        if angle != 0 and not (angle / (sp.pi / 2)).is_integer:
            c, s = sp.Dummy("c"), sp.Dummy("s")
            trig[angle] = (c, s)
            back.update({c: sp.cos(angle), s: sp.sin(angle)})
    radicals = {**model.radicals, **{s: 1 - c**2 for c, s in trig.values()}}
    if trig:
        model = replace(model, radicals=radicals)
    J_theta, J_q, blocks, T_C, P, T_frame = chain_jacobians(model, frame, q, trig)
    K_local = chain_stiffness_local(J_theta, blocks, J_q, radicals)
    R_C = T_C[:3, :3]
    K_world_P = matrix(to_world_axes(objects(K_local), objects(R_C))).applyfunc(sp.cancel)
    P_world = T_C[:3, :3] * P + T_C[:3, 3]
    v = (P_world - T_frame[:3, 3]).applyfunc(lambda e: reduce_radicals(e, radicals))
    Jv_inv = matrix(point_transfer(objects(list(-v))))
    K = (Jv_inv.T * K_world_P * Jv_inv).applyfunc(lambda e: reduce_radicals(e, radicals) if trig else sp.cancel(e))
    return K.xreplace(back) if back else K


def stiffness(
    model: SymbolicModel, q: Mapping | None = None, *, frame: str | None = None, axes: str = "world", simplify: bool = True
) -> sp.Matrix:
    """K_C as a SymPy matrix.

    Parameters
    ----------
    model: from :func:`~stiffpin.symbolic.symbolic_model` or :func:`~stiffpin.symbolic.gough_model`.
    q: {joint name: value or expression [rad or m]}; joints not named are at zero. A parallel
        robot's q must close the platform (the generator's files close at q = 0).
    frame: the chain's frame (default: the endpoint); a parallel robot's stiffness is at its
        platform reference frame (eq. (5)).
    axes: ``"world"`` (world-aligned axes at the frame's origin) or ``"local"`` (the frame's own).
    simplify: make every entry canonical (:func:`~stiffpin.symbolic.simplify_entry`).

    Returns
    -------
    Matrix (6, 6) [N/m, N/rad, N·m/m, N·m/rad], order (x, y, z, rx, ry, rz).
    """
    robot = model.robot
    if axes not in ("world", "local"):
        raise ConfigurationError(f"axes={axes!r}; choose 'world' or 'local'")
    q = dict(q or {})
    moving = model.moving_joints
    for name in q:
        if name not in moving:
            raise NameNotFound("joint", name, moving, where=robot.path)
    if robot.legs:  # eq. (5): the legs' chains summed at the platform
        if frame is not None and frame != robot.reference_frame:
            raise ConfigurationError(f"a parallel robot's stiffness is at its platform frame {robot.reference_frame!r}")
        frame = robot.reference_frame
        K = sp.zeros(6, 6)
        for leg in robot.legs:
            K += chain_stiffness(model, leg.tip, q)  # eq. (5): every tip at the reference point
    else:
        frame = frame or robot.endpoint
        if frame is None:
            raise ConfigurationError(f'{robot.path}: no endpoint; add <endpoint frame="LINK"/> or pass frame=')
        K = chain_stiffness(model, frame, q)
    if axes == "local":
        K = matrix(to_local_axes(objects(K), objects(frame_rotation(model, frame, q))))
    return simplify_matrix(K, model.radicals) if simplify else K.applyfunc(sp.cancel)
