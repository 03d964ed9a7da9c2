"""A serial chain from a robot's base to one frame: its springs, passive joints and Jacobians.

The chain has its own Pinocchio model (the compliant model with every joint off the chain
locked), so one frame Jacobian is as wide as the chain: its spring columns are J_theta and its
passive-joint columns J_q (eq. (1) of the reference paper).
"""

from __future__ import annotations

import functools
import threading
from dataclasses import dataclass
from itertools import repeat

import numpy as np
import pinocchio as pin

from stiffpin import methods
from stiffpin import stiffness as sm
from stiffpin.compliant import SPRING_JOINT_PREFIX, frame_id, reduced_model, thread_data
from stiffpin.exceptions import NameNotFound, SingularityError


def column_index(cols: np.ndarray):
    """Column indices as a slice where they are contiguous (a view instead of a copy)."""
    if cols.size and np.array_equal(cols, np.arange(cols[0], cols[0] + cols.size)):
        return slice(int(cols[0]), int(cols[0]) + cols.size)
    return cols


@dataclass(frozen=True)
class SpringCoordinate:
    """One column of J_theta: a joint spring, or one of the 6 coordinates of a link spring."""

    label: str
    spring: str
    kind: str  # "joint" or "link"
    index: int  # 0 for a joint spring, 0..5 (tx..rz) for a link spring


class Chain:
    """A serial chain from the robot's base to one frame: its springs, passive joints, K_theta.

    Attributes
    ----------
    frame: the frame whose stiffness is computed (the endpoint, or a leg's tip).
    coordinates: the spring coordinates, one per column of J_theta.
    passive: the passive joints on the chain, one per column of J_q.
    K_theta: array, shape (m, m), block-diagonal spring stiffness [N/m, N·m/rad ...].
    C_theta: array, shape (m, m), its inverse.
    space: :class:`~stiffpin.spaces.ChainSpace`, the chain model's q in the robot's spaces.
    model: the chain's own Pinocchio model (the compliant model, joints off the chain locked).
    """

    def __init__(self, robot, frame: str):
        self.robot = robot
        cmodel = robot.compliant_model
        if not cmodel.existFrame(frame):
            raise NameNotFound("frame", frame, robot.frame_names, where=robot.path)
        self.frame = frame
        support = set(cmodel.supports[cmodel.frames[frame_id(cmodel, frame)].parentJoint])
        # The chain's own Pinocchio model: the compliant model with every joint off the chain
        # locked, so Jacobians are only as wide as the chain (a parallel robot's leg).
        self.model = reduced_model(cmodel, support)
        model = self.model
        self.frame_id = frame_id(model, frame)
        #: Where the chain model's q sits in the compliant and the user q.
        self.space = robot.spaces.chain(model)
        self._local = threading.local()
        ann = robot.annotations
        theta_cols, coords, blocks = [], [], []
        for js in ann.joint_springs:
            if model.existJointName(js.name) and cmodel.getJointId(js.name) in support:
                theta_cols.append(model.joints[model.getJointId(js.name)].idx_v)
                coords.append(SpringCoordinate(js.name, js.name, "joint", 0))
                blocks.append(np.array([[js.stiffness]]))
        for ls in ann.link_springs:
            name = SPRING_JOINT_PREFIX + ls.name
            if model.existJointName(name) and cmodel.getJointId(name) in support:
                v = model.joints[model.getJointId(name)].idx_v
                theta_cols.extend(range(v, v + 6))
                coords.extend(SpringCoordinate(f"{ls.name}.{a}", ls.name, "link", i) for i, a in enumerate(("tx", "ty", "tz", "rx", "ry", "rz")))
                blocks.append(ls.stiffness)
        self.passive = tuple(p.name for p in ann.passive_joints if model.existJointName(p.name) and cmodel.getJointId(p.name) in support)
        self.q_cols = np.array([model.joints[model.getJointId(n)].idx_v for n in self.passive], dtype=int)
        self.theta_cols = np.array(theta_cols, dtype=int)
        self.theta_index = column_index(self.theta_cols)  # a slice where contiguous: a view
        self.passive_index = column_index(self.q_cols)
        self.coordinates = tuple(coords)
        m = len(coords)
        self.K_theta = np.zeros((m, m))
        self.C_theta = np.zeros((m, m))
        at = 0
        for block in blocks:
            k = block.shape[0]
            self.K_theta[at : at + k, at : at + k] = block
            self.C_theta[at : at + k, at : at + k] = np.linalg.inv(block)
            at += k
        self.C_theta = 0.5 * (self.C_theta + self.C_theta.T)
        self.C_theta_factor = np.linalg.cholesky(self.C_theta) if m else np.zeros((0, 0))  # for sm.nullspace_factored
        # The factor with zero rows at the chain's other columns: J L_padded = J_theta L.
        self.padded_factor = np.zeros((model.nv, m))
        self.padded_factor[self.theta_cols] = self.C_theta_factor
        self.moving_joints = tuple(cmodel.names[j] for j in sorted(support) if j > 0 and not cmodel.names[j].startswith(SPRING_JOINT_PREFIX))
        self.set_characteristic_length(robot.reach(frame))
    def set_characteristic_length(self, length: float) -> None:
        """The length [m] that puts the chain's translations and rotations on one scale."""
        self.characteristic_length = float(length)
        #: 1 / diag(l, l, l, 1, 1, 1): twists to scaled units.
        self.inverse_scale = 1.0 / sm.scaling(self.characteristic_length)

    @property
    def backend(self):
        """The robot's backend (:mod:`stiffpin.backends`), which computes this chain's batches."""
        return self.robot.backend

    @functools.cached_property
    def kernel(self):
        """The compiled ``auto`` of this chain (:class:`stiffpin.kernels.serial.ChainKernel`)."""
        from stiffpin.kernels.serial import ChainKernel

        return ChainKernel(self)

    @property
    def data(self) -> pin.Data:
        """Pinocchio data for the chain's model, one per thread (thread safe)."""
        return thread_data(self._local, self.model)

    @property
    def springs(self) -> tuple[str, ...]:
        """Names of the springs on this chain, in column order."""
        return tuple(dict.fromkeys(c.spring for c in self.coordinates))

    def jacobians(self, Q: np.ndarray, placements: bool = False):
        """J_theta and J_q of the chain at a batch of the user's configurations.

        Parameters
        ----------
        Q: array, shape (N, nq), configurations in the robot's (user) q order.
        placements: also return the frame's placements.

        Returns
        -------
        J_theta: array, shape (N, 6, m); J_q: array, shape (N, 6, n_q), both mapping to the
        frame's twist in world-aligned axes at its origin (LOCAL_WORLD_ALIGNED, linear first);
        and, with ``placements``, an array of shape (N, 4, 4), the frame in the world.
        """
        return self.model_jacobians(self.space.from_user(np.asarray(Q, dtype=float)), placements)

    def placements(self, Q: np.ndarray) -> np.ndarray:
        """The frame in the world, shape (N, 4, 4), at a batch of the user's configurations (N, nq)."""
        model, data, fid = self.model, self.data, self.frame_id
        Qm = self.space.from_user(np.asarray(Q, dtype=float))
        T = np.empty((Qm.shape[0], 4, 4))
        for i, q in enumerate(Qm):
            pin.framesForwardKinematics(model, data, q)
            T[i] = data.oMf[fid].homogeneous
        return T

    def model_jacobians(self, Qm: np.ndarray, placements: bool = False):
        """:meth:`jacobians` at a batch of the chain model's own configurations, shape (N, chain nq)."""
        J, T = self.frame_jacobians(Qm, placements)
        J_theta, J_q = J[:, :, self.theta_index], J[:, :, self.passive_index]  # views where the columns are contiguous
        return (J_theta, J_q, T) if placements else (J_theta, J_q)

    def frame_jacobians(self, Qm: np.ndarray, placements: bool = False):
        """The chain model's whole frame Jacobians at configurations Qm (N, chain nq): shape
        (N, 6, nv), world-aligned axes at the frame (LOCAL_WORLD_ALIGNED); with ``placements``
        also the frame in the world (N, 4, 4), else None.
        """
        model, data = self.model, self.data
        n = Qm.shape[0]
        T = np.empty((n, 4, 4)) if placements else None
        fid = self.frame_id
        lwa = pin.LOCAL_WORLD_ALIGNED
        frame_jacobian = pin.computeFrameJacobian
        if placements or model.nv == 1:
            J = np.empty((n, 6, model.nv))
            for i, q in enumerate(Qm):
                J[i] = frame_jacobian(model, data, q, fid, lwa).reshape(6, -1)  # a 1-dof chain's comes back 1-D
                if placements:
                    T[i] = data.oMf[fid].homogeneous
        else:
            # The leanest loop around Pinocchio: map into fromiter, no per-row setitem.
            calls = map(frame_jacobian, repeat(model, n), repeat(data, n), Qm, repeat(fid, n), repeat(lwa, n))
            J = np.fromiter(calls, dtype=np.dtype((float, (6, model.nv))), count=n)
        return J, T

    def require_springs(self) -> None:
        """Refuse what needs a spring on a chain that has none: rigid, its stiffness infinite (or,
        with passive joints only, free along them and rigid elsewhere).

        Raises
        ------
        SingularityError: naming the chain.
        """
        if not self.theta_cols.size:
            if self.passive:
                raise SingularityError(f"chain to {self.frame!r} has no spring, only passive joints ({', '.join(self.passive)}): it has no stiffness")
            raise SingularityError(f"chain to {self.frame!r} has no spring: it is rigid, its stiffness is infinite")

    def stiffness_at(self, Qm: np.ndarray, method: str = "auto", out: np.ndarray | None = None) -> np.ndarray:
        """The chain's stiffness at configurations of its own model Qm (N, chain nq): (N, 6, 6),
        world-aligned axes at the frame; one Jacobian per configuration, the backend on the
        whole Jacobians where ``method`` is ``auto``: the probe's WORLD joint Jacobians where the
        backend takes them (:attr:`probe`: a cheaper call of Pinocchio than a frame Jacobian,
        moved to the frame in the kernel; :func:`stiffpin.methods.compute_world`). Into
        ``out`` (N, 6, 6), C order, where given.
        """
        self.require_springs()
        if method == "auto" and self.backend.world_jacobians:
            return methods.compute_world(self, self.world_jacobians(Qm), self.probe[2], Qm, out)[0]
        K = methods.compute_full(method, self, self.frame_jacobians(Qm)[0])[0]
        if out is None:
            return K
        out[...] = K
        return out

    @functools.cached_property
    def probe(self) -> tuple[pin.Model, threading.local, np.ndarray]:
        """The chain model with a spherical probe joint at the frame (at the identity, last in
        q and v), its per-thread data store, and the probe's three columns: WORLD joint
        Jacobians of it carry the frame's placement (:func:`stiffpin.kernels.serial.probe_point`).
        """
        model = pin.Model(self.model)
        frame = model.frames[self.frame_id]
        joint = model.addJoint(frame.parentJoint, pin.JointModelSpherical(), frame.placement, "stiffpin_probe")
        return model, threading.local(), model.joints[joint].idx_v + np.arange(3, dtype=np.int64)

    def world_jacobians(self, Qm: np.ndarray) -> np.ndarray:
        """WORLD joint Jacobians of :attr:`probe` at configurations Qm (N, chain nq): (N, 6, nv + 3)."""
        model, store, _ = self.probe
        n = Qm.shape[0]
        Q = np.empty((n, model.nq))
        Q[:, : self.model.nq] = Qm
        Q[:, self.model.nq :] = (0.0, 0.0, 0.0, 1.0)  # the probe at the identity
        calls = map(pin.computeJointJacobians, repeat(model, n), repeat(thread_data(store, model), n), Q)
        return np.fromiter(calls, dtype=np.dtype((float, (6, model.nv))), count=n)

    def stiffness_one(self, qm: np.ndarray) -> np.ndarray | None:
        """The default method's stiffness at one configuration of the chain's model, fast.

        See :func:`stiffpin.methods.auto_single`; None where the batched path must decide.
        """
        J = pin.computeFrameJacobian(self.model, self.data, qm, self.frame_id, pin.LOCAL_WORLD_ALIGNED)
        return self.stiffness_from_jacobian(J.reshape(6, -1))

    def stiffness_from_jacobian(self, J: np.ndarray) -> np.ndarray | None:
        """:meth:`stiffness_one` from the chain model's frame Jacobian, shape (6, nv)."""
        return methods.auto_single(self, J)

    def stiffness_from_jacobians(self, J_theta: np.ndarray, J_q: np.ndarray, method: str = "auto") -> tuple[np.ndarray, np.ndarray]:
        """The chain's Cartesian stiffness from its Jacobians, batched.

        Returns
        -------
        K: array, shape (N, 6, 6), world-aligned axes at the frame's origin.
        used: array of str, shape (N,), the method that produced each matrix (see
        :mod:`stiffpin.methods`).
        """
        return methods.compute(method, self, J_theta, J_q)
