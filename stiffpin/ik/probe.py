"""The inverse kinematics' evaluation model, one for both backends: a probe tree of alike chains.

A group's chains (a parallel robot's alike legs, or an arm's one chain) are evaluated together
on one Pinocchio model: the compliant model reduced to their joints, with a spherical probe
joint at each tip (at the identity: its three columns are rotations about the tip's own x, y,
z axes). One call of ``pinocchio.computeJointJacobians`` per pose gives every chain's WORLD
columns and, from its probe's columns, its tip's placement. The NumPy backend turns them into
tips and LOCAL Jacobians here (:func:`tips_and_local_jacobians`), the numba backend row by row
in :func:`stiffpin.ik.kernels.tip_from_probes` and :func:`stiffpin.ik.kernels.local_column`.
"""

from __future__ import annotations

import itertools
import threading
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from stiffpin.compliant import frame_id, reduced_model, thread_data


class ProbeTree(NamedTuple):
    """The chains of one IK group on one model.

    ``model`` is the compliant model with every joint off these chains locked (as each chain's
    model) and a probe joint at each tip; ``store`` its per-thread Pinocchio data. Per chain
    (the group's order), ``q_map`` (G, chain nq) and ``v_map`` (G, chain nv) place its chain
    model's q and v in the tree's, ``probe_v`` (G, 3) its probe's columns; ``neutral`` is the
    tree's q where no chain writes (its probes at the identity).
    """

    model: pin.Model
    store: threading.local
    q_map: np.ndarray
    v_map: np.ndarray
    probe_v: np.ndarray
    neutral: np.ndarray

    @classmethod
    def build(cls, cmodel: pin.Model, legs: list) -> ProbeTree:
        """The tree of ``legs`` (chains that share no moving joint) in the compliant model ``cmodel``."""
        joints = [{cmodel.getJointId(name) for name in leg.chain.model.names[1:]} for leg in legs]
        if sum(map(len, joints)) != len(set().union(*joints)):
            raise AssertionError("legs of an IK group share a joint")  # a bug: build_legs refuses it
        tree = pin.Model(reduced_model(cmodel, {0}.union(*joints)))  # a copy: probes are added to it
        probes = []
        for leg in legs:
            frame = tree.frames[frame_id(tree, leg.tip)]
            # One spherical joint: three rotations about the tip's axes (cheaper than three revolute joints).
            probes.append(tree.addJoint(frame.parentJoint, pin.JointModelSpherical(), frame.placement, f"stiffpin_probe_{leg.tip}"))
        q_map, v_map = [], []
        for leg in legs:
            chain = leg.chain.model
            qs, vs = np.empty(chain.nq, np.int64), np.empty(chain.nv, np.int64)
            for jid in range(1, chain.njoints):
                mine, theirs = chain.joints[jid], tree.joints[tree.getJointId(chain.names[jid])]
                qs[mine.idx_q : mine.idx_q + mine.nq] = np.arange(theirs.idx_q, theirs.idx_q + theirs.nq)
                vs[mine.idx_v : mine.idx_v + mine.nv] = np.arange(theirs.idx_v, theirs.idx_v + theirs.nv)
            q_map.append(qs)
            v_map.append(vs)
        probe_v = np.array([tree.joints[j].idx_v + np.arange(3) for j in probes], np.int64)
        return cls(tree, threading.local(), np.stack(q_map), np.stack(v_map), probe_v, pin.neutral(tree))

    @property
    def layout(self) -> tuple:
        """(q_map, v_map, probe_v): the compiled kernels' view of the tree."""
        return self.q_map, self.v_map, self.probe_v

    def configurations(self, q: np.ndarray, m: int) -> np.ndarray:
        """The tree's q (m, tree nq) of group configurations q (G m, chain nq), row g m + i."""
        Q = np.empty((m, self.neutral.size))
        Q[:] = self.neutral
        for g, columns in enumerate(self.q_map):
            Q[:, columns] = q[g * m : (g + 1) * m]
        return Q

    def evaluate(self, Q: np.ndarray) -> np.ndarray:
        """WORLD joint Jacobians of the tree at its configurations Q (k, tree nq): shape (k, 6, tree nv).

        One map of one Pinocchio call per configuration (a Python loop costs more), on this
        thread's data.
        """
        model = self.model
        data = thread_data(self.store, model)
        k = Q.shape[0]
        rows = map(pin.computeJointJacobians, itertools.repeat(model, k), itertools.repeat(data, k), Q)
        return np.fromiter(rows, dtype=np.dtype((float, (6, model.nv))), count=k)


def tips_and_local_jacobians(W: np.ndarray, probe: np.ndarray, columns: np.ndarray):
    """Each tip's placement and its chain's LOCAL Jacobian from a probe tree's WORLD Jacobians.

    Parameters
    ----------
    W: array, shape (k, 6, tree nv), the tree's WORLD joint Jacobians (linear then angular).
    probe: array, shape (3,), the chain's probe columns; columns: array, shape (chain nv,), its columns.

    Returns
    -------
    R: array, shape (k, 3, 3), the tips' rotations in the world; p: array, shape (k, 3) [m], their
    positions; J: array, shape (k, 6, chain nv), the chain's Jacobian in the tips' axes (LOCAL).
    The probe's angular parts are R's columns and its linear parts [p]x R, so [p]x = V R^T (its
    skew part, averaged); a column (v, w) at the world origin is v + w x p at the tip, turned
    into the tip's axes by R^T.
    """
    P = W[:, :, probe]
    R = P[:, 3:, :]
    S = P[:, :3, :] @ np.swapaxes(R, 1, 2)
    p = 0.5 * np.stack([S[:, 2, 1] - S[:, 1, 2], S[:, 0, 2] - S[:, 2, 0], S[:, 1, 0] - S[:, 0, 1]], axis=1)
    C = W[:, :, columns]
    w = C[:, 3:]
    v = C[:, :3] + np.cross(w, p[:, :, None], axisa=1, axisb=1, axisc=1)
    Rt = np.swapaxes(R, 1, 2)
    return R, p, np.concatenate([Rt @ v, Rt @ w], axis=1)
