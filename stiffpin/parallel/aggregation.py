"""Aggregation of the legs' stiffness into the platform's (eq. (5) of the reference paper).

When the closure holds every tip frame coincides with the platform's reference frame, so each
leg's K_C^(i), computed as a serial chain with passive joints at its tip, is already at the
platform's reference point: eq. (5) sums them (:func:`stiffpin.stiffness.aggregate`), and
eq. (6) moves the sum to any other point (``result.at_point``).
"""

from __future__ import annotations

import numpy as np

from stiffpin import stiffness as sm
from stiffpin.parallel.legs import Leg, stiffness_groups


def leg_stiffness(leg: Leg, J: np.ndarray, method: str, out: np.ndarray | None = None) -> np.ndarray:
    """Stiffness of a batch of legs alike ``leg`` from their chain-model Jacobians, shape (N, 6, nv).

    Where a leg's own joints form a square Jacobian that contains its passive columns (a
    Gough leg: 5 passive joints and the actuator), the default method takes the null-space
    form with N from that square matrix (:func:`stiffpin.stiffness.nullspace_complement`),
    the cheapest exact one; elsewhere, and wherever that is ill-conditioned, the chain's own
    choice.

    Returns
    -------
    array, shape (N, 6, 6), in the axes of ``J`` (``out`` where given).
    """
    chain = leg.chain
    J_theta = J[:, :, chain.theta_index]
    ik = list(leg.ik_v)
    if method == "auto" and len(ik) == 6 and set(chain.q_cols) <= set(ik) and len(chain.q_cols) < 6:
        positions = [ik.index(c) for c in chain.q_cols]
        K, ok = chain.backend.nullspace_complement(chain, J, leg.ik_v, positions, out)
        if not ok.all():
            K[~ok] = chain.stiffness_from_jacobians(J_theta[~ok], J[~ok][:, :, chain.q_cols], method)[0]
    else:
        K = chain.stiffness_from_jacobians(J_theta, J[:, :, chain.q_cols], method)[0]
    if out is not None and K is not out:
        out[...] = K
        return out
    return K


def platform_stiffness_from_ik(parts, select: np.ndarray | None, method: str) -> np.ndarray:
    """Eq. (5) from the inverse kinematics' Jacobians (:meth:`stiffpin.ik.solver.IKSolver.solve`).

    Parameters
    ----------
    parts: per group of alike legs, (legs, J) with J of shape (G, N, 6, nv) in the tips' axes.
    select: indices of the poses to keep (the solved ones), or None for all.

    Returns
    -------
    array, shape (n, 6, 6), the platform's stiffness in the tips' (= the platform's) axes.
    """
    n = parts[0][1].shape[1] if select is None else select.size
    K_legs = np.empty((sum(len(legs) for legs, _ in parts), n, 6, 6))
    k = 0
    for legs, J in parts:
        if select is not None:
            J = np.take(J, select, axis=1)  # (C order: the kernels are compiled for it)
        # Leg by leg: legs of one kinematic group may differ in springs, and J[g] is a
        # contiguous block where merging the legs' axis into the batch would copy J.
        for g, leg in enumerate(legs):
            leg_stiffness(leg, J[g], method, out=K_legs[k])
            k += 1
    return parts[0][0][0].chain.backend.aggregate(K_legs)


def platform_stiffness(robot, Q: np.ndarray, method: str) -> np.ndarray:
    """Eq. (5) at closed configurations (user q, shape (N, nq)): shape (N, 6, 6), world-aligned axes."""
    K_legs = []
    for group in stiffness_groups(robot.legs):
        chain = group[0].chain
        parts = [leg.chain.jacobians(Q) for leg in group]
        J_theta = np.concatenate([p[0] for p in parts])
        J_q = np.concatenate([p[1] for p in parts])
        K_legs.append(chain.stiffness_from_jacobians(J_theta, J_q, method)[0].reshape(len(group), Q.shape[0], 6, 6))
    return sm.aggregate(np.moveaxis(np.concatenate(K_legs), 0, -3))  # tips at the reference point
