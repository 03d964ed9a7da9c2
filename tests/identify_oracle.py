"""The tests' own simulator of tracker measurements, in plain NumPy, sharing nothing with stiffpin.identify.

A serial chain's compliance is J_theta C_theta J_theta^T (eq. (2)); a parallel robot's is the
inverse of the sum of its legs' stiffnesses, each the upper-left block of the inverse of the
bordered matrix [[J_theta C_theta J_theta^T, J_q], [J_q^T, 0]] (eq. (2), written here). The
Jacobians are the robot's (Pinocchio's, through ``chain.jacobians``); the compliances C_theta
are the true robot's.
"""

from __future__ import annotations

import numpy as np

WRENCH = ("fx", "fy", "fz", "mx", "my", "mz")


def true_compliance(robot, Q) -> np.ndarray:
    """The compliance at each configuration, shape (N, 6, 6), world axes at the stiffness frame."""
    if not robot.is_parallel:
        chain = robot.chain()
        J = chain.jacobians(Q)[0]
        return J @ chain.C_theta @ np.swapaxes(J, 1, 2)
    K = np.zeros((len(Q), 6, 6))
    for leg in robot.legs:
        J, Jq = leg.chain.jacobians(Q)
        C0 = J @ leg.chain.C_theta @ np.swapaxes(J, 1, 2)
        nq = Jq.shape[2]
        B = np.zeros((len(Q), 6 + nq, 6 + nq))
        B[:, :6, :6], B[:, :6, 6:], B[:, 6:, :6] = C0, Jq, np.swapaxes(Jq, 1, 2)
        K += np.linalg.inv(B)[:, :6, :6]
    return np.linalg.inv(K)


def displacements(robot, Q, wrenches, offsets) -> np.ndarray:
    """The targets' exact displacements, shape (N, T, 3): d = dp + dphi x (R p)."""
    C = true_compliance(robot, Q)
    twist = np.einsum("nij,nj->ni", C, wrenches)
    R = robot.frame_placements(Q)[:, :3, :3]
    r = np.einsum("nij,ntj->nti", R, offsets)
    return twist[:, None, :3] + np.cross(twist[:, None, 3:], r)


def table(robot, Q, wrenches, offsets, d, sigma) -> dict:
    """The measurement table's columns: joints, wrench, targets."""
    cols = {name: Q[:, i] for i, name in enumerate(robot.joint_names)} if robot.nq == len(robot.joint_names) else None
    assert cols is not None, "a robot whose q is one coordinate per joint"
    cols.update({f: wrenches[:, i] for i, f in enumerate(WRENCH)})
    n, t = offsets.shape[:2]
    for k in range(t):
        for i, a in enumerate("xyz"):
            cols[f"p{k + 1}_{a}"] = offsets[:, k, i]
            cols[f"d{k + 1}_{a}"] = d[:, k, i]
        cols[f"s{k + 1}"] = np.full(n, sigma) if np.ndim(sigma) == 0 else sigma[:, k]
    return cols


def truth_of(robot, names):
    """The true values of named compliance entries: a joint spring, or SPRING.AXIS of a link spring."""
    out = []
    for name in names:
        for chain in robot.chains.values():
            labels = [c.label for c in chain.coordinates]
            if name in labels:
                i = labels.index(name)
                out.append(chain.C_theta[i, i])
                break
        else:
            raise KeyError(name)
    return np.array(out)
