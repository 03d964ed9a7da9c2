"""The loaded potential of one serial chain: its generalized force and its loaded Hessian.

A chain's coordinates are its chain model's (:class:`~stiffpin.chain.Chain`): joint springs,
link springs (free-flyer joints of the compliant model, :mod:`stiffpin.compliant`), passive
joints, and joints with neither (rigid: held at their commanded value). Perturbations are
Pinocchio's tangent ones, ``q ⊕ dv = pin.integrate(model, q, dv)``, dv of size nv.

The potential of the chain at configuration q, with commanded (rest) configuration q_r, an
endpoint wrench F (world-aligned axes at the endpoint's origin, a dead load: its direction is
fixed in the world) and gravity scaled by s:

- springs: ``E = 1/2 theta^T K_theta theta`` with ``theta = pin.difference(q_r, q)`` on the
  spring columns: a joint spring's deflection from its command, a link spring's
  ``log6`` of its free-flyer placement (exponential coordinates, linear then angular);
- gravity: the potential of the URDF's inertials, ``s`` times Pinocchio's;
- the load: its virtual work ``F . (J dv)``, J the endpoint's LOCAL_WORLD_ALIGNED Jacobian.

The generalized force (the residual of the equilibrium, zero there) is

    G(q) = grad E(q) + s g(q) - J(q)^T F                               [N, N·m per coordinate]

and its derivative along ``q ⊕ dv``, the loaded Hessian, is

    A(q) = hess E(q) + s dg/dq(q) - sum_a F_a dJ_a/dq(q)

with ``g`` from ``pin.computeGeneralizedGravity``, ``dg/dq`` from
``pin.computeGeneralizedGravityDerivatives`` and ``dJ/dq`` the frame's kinematic Hessian
(``pin.computeJointKinematicHessians``, see :func:`frame_jacobian_hessian`). ``hess E`` is
``K`` on joint springs; on a link spring it is the derivative of ``Jlog6(M)^T K log6(M)``,
taken in the NumPy reference by central differences of that closed form with step
:data:`SPRING_HESSIAN_STEP` (the log map's second derivative has no Pinocchio binding), in the
numba backend in closed form. The robot's backend computes G and A
(:meth:`stiffpin.backends.Backend.chain_potential`): the NumPy reference with Pinocchio's frame
Jacobian, kinematic Hessian, ``log6`` and ``Jlog6``; the numba backend from one call of
Pinocchio's joint Jacobians, the kinematic Hessian in closed form and the link springs compiled
(:mod:`stiffpin.kernels.loaded`: several times faster, and accurate to round-off where
Pinocchio's Jlog6 loses up to 8 digits of a coefficient, 1.6e-8 of the force at 1.3e-4 rad).
See docs/loaded.md.
"""

from __future__ import annotations

import functools
import threading
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stiffpin.compliant import thread_data
from stiffpin.spatial import readonly

#: Central-difference step [rad, m] of a link spring's Hessian (in the spring's exponential
#: coordinates): truncation ~ step^2 |K theta|, round-off ~ 1e-16 |K theta| / step.
SPRING_HESSIAN_STEP = 1e-4


def frame_jacobian_hessian(model: pin.Model, data: pin.Data, frame_id: int) -> np.ndarray:
    """The frame's kinematic Hessian, once ``computeJointJacobians`` and
    ``computeJointKinematicHessians`` ran on ``data``.

    Returns
    -------
    array, shape (6, nv, nv): ``H[:, i, k]`` is the derivative of column i of the frame's
    LOCAL_WORLD_ALIGNED Jacobian along ``q ⊕ t e_k`` [m or 1 per unit^2]. Pinocchio 3's Python
    binding hands the column-major tensor over as a C-ordered array of the same shape; it is
    re-read here in Fortran order (tests/test_loaded_potential.py checks it against finite
    differences of Jacobians).
    """
    H = np.asarray(pin.getFrameKinematicHessian(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED))
    return H.reshape(-1).reshape(H.shape, order="F")


@dataclass(slots=True)
class Evaluation:
    """The chain at one configuration under one load (arrays over the chain model's nv).

    G: array, shape (nv,), the generalized force [N, N·m]; A: array, shape (nv, nv), the loaded
    Hessian (None when not asked); J: array, shape (6, nv), the endpoint Jacobian
    (LOCAL_WORLD_ALIGNED); placement: array, shape (4, 4), the endpoint in the world.
    """

    G: np.ndarray
    A: np.ndarray | None
    J: np.ndarray
    placement: np.ndarray


class ChainPotential:
    """The loaded potential of a :class:`~stiffpin.chain.Chain` (see the module's docstring).

    ``tool``: array, shape (4, 4), a tool frame fixed in the chain's frame; the endpoint (its load,
    Jacobian and placement) is then the tool frame.

    Attributes
    ----------
    x_cols: array of int, the free coordinates in the chain model's velocity order: the spring
        columns (``chain.theta_cols``, the order of ``chain.coordinates``) then the passive ones.
    n_springs: m, the number of spring coordinates (the first m of ``x_cols``).
    command_cols: array of int, the joints the commands move: every 1-dof column that is
        neither a link spring's nor passive (joint springs' rest values and rigid joints).
    """

    def __init__(self, chain, tool: np.ndarray | None = None):
        if chain.model.nv == 0:  # nothing on it moves (Pinocchio's Jacobians of an empty chain are not to be asked for)
            chain.require_springs()
        self.chain = chain
        self.model = chain.model
        self.frame_id = chain.frame_id
        if tool is not None:  # the endpoint is a tool point fixed in the frame: a frame of a copy of the model
            self.model = pin.Model(chain.model)
            parent = self.model.frames[chain.frame_id]
            self.frame_id = self.model.addFrame(pin.Frame(f"{parent.name}_tcp", parent.parentJoint, chain.frame_id,
                                                          parent.placement * pin.SE3(np.asarray(tool, float)), pin.FrameType.OP_FRAME))
        self._local = threading.local()
        self.n_springs = len(chain.coordinates)
        self.x_cols = np.concatenate([chain.theta_cols, chain.q_cols]).astype(int)
        nv = self.model.nv
        self.spring_diag = np.zeros(nv)  # joint springs' k on their column
        self.link_blocks = []  # (first column, first q index, 6x6 K)
        at = 0
        for c in chain.coordinates:
            col = int(chain.theta_cols[at])
            if c.kind == "joint":
                self.spring_diag[col] = chain.K_theta[at, at]
            elif c.index == 0:
                joint = next(self.model.joints[j] for j in range(1, self.model.njoints) if self.model.joints[j].idx_v == col)
                self.link_blocks.append((col, int(joint.idx_q), np.ascontiguousarray(chain.K_theta[at : at + 6, at : at + 6], float)))
            at += 1
        link_cols = {b[0] + i for b in self.link_blocks for i in range(6)}
        passive = set(int(c) for c in chain.q_cols)
        self.command_cols = np.array([int(self.model.joints[j].idx_v) for j in range(1, self.model.njoints)
                                      if self.model.joints[j].nv == 1 and int(self.model.joints[j].idx_v) not in passive | link_cols], dtype=int)
        mass = sum(self.model.inertias[j].mass for j in range(1, self.model.njoints))
        #: The chain's weight times its characteristic length [N·m]: the scale of gravity's terms.
        self.weight_moment = float(mass * np.linalg.norm(self.model.gravity.linear) * chain.characteristic_length)

    @functools.cached_property
    def free_scale(self) -> np.ndarray:
        """Per free coordinate (``x_cols``), 1/l for translations, else 1 (:func:`coordinate_scale`)."""
        return readonly(coordinate_scale(self, self.x_cols))

    @property
    def data(self) -> pin.Data:
        """Pinocchio data for the chain model, one per thread."""
        return thread_data(self._local, self.model)

    def evaluate(self, qm: np.ndarray, qm_rest: np.ndarray, wrench: np.ndarray, gravity: float, hessian: bool = True) -> Evaluation:
        """G (and A) at chain configuration ``qm`` with rest ``qm_rest``, load (wrench, gravity scale),
        computed by the robot's backend (:meth:`stiffpin.backends.Backend.chain_potential`: the
        NumPy reference :meth:`reference_evaluation` or the compiled :meth:`compiled_evaluation`).

        Parameters
        ----------
        qm, qm_rest: arrays, shape (chain nq,).
        wrench: array, shape (6,) [N, N·m], world-aligned axes at the endpoint's origin.
        gravity: the factor on the URDF's gravity (0: none, 1: the model's).
        """
        return self.chain.backend.chain_potential(self, qm, qm_rest, wrench, gravity, hessian)

    def reference_evaluation(self, qm, qm_rest, wrench, gravity, hessian=True) -> Evaluation:
        """:meth:`evaluate` by Pinocchio: its frame Jacobian, kinematic Hessian, log maps (the NumPy backend's)."""
        model, data, fid = self.model, self.data, self.frame_id
        pin.computeJointJacobians(model, data, qm)
        pin.updateFramePlacements(model, data)
        J = np.array(pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)).reshape(6, -1)
        placement = data.oMf[fid].homogeneous.copy()
        delta = pin.difference(model, qm_rest, qm)
        G = self.spring_diag * delta - J.T @ wrench
        A = np.diag(self.spring_diag) if hessian else None
        for col, iq, K in self.link_blocks:
            f, H = link_spring(qm[iq : iq + 7], K, hessian)
            G[col : col + 6] += f
            if hessian:
                A[col : col + 6, col : col + 6] += H
        if gravity:
            G += gravity * pin.computeGeneralizedGravity(model, data, qm)
            if hessian:
                A += gravity * pin.computeGeneralizedGravityDerivatives(model, data, qm)
        if hessian and np.any(wrench):
            pin.computeJointKinematicHessians(model, data)
            A -= np.einsum("aik,a->ik", frame_jacobian_hessian(model, data, fid), wrench)
        return Evaluation(G, A, J, placement)

    @functools.cached_property
    def _compiled_layout(self) -> tuple | None:
        """What :func:`stiffpin.kernels.loaded.chain_potential` reads of the chain besides the
        configuration: the link springs as arrays, each column's joint, the parents, the endpoint's
        joint and support; None where the chain model is not serial (its loads' subtrees then are
        not nested: the reference evaluates it).
        """
        model = self.model
        parents = np.array(model.parents, np.int64)
        if any(parents[j] != j - 1 for j in range(1, model.njoints)):
            return None
        joint_of = np.zeros(model.nv, np.int64)
        for j in range(1, model.njoints):
            joint_of[model.joints[j].idx_v : model.joints[j].idx_v + model.joints[j].nv] = j
        frame_joint = int(model.frames[self.frame_id].parentJoint)
        in_support = joint_of <= frame_joint
        cols = np.array([b[0] for b in self.link_blocks], np.int64)
        iqs = np.array([b[1] for b in self.link_blocks], np.int64)
        Ks = np.ascontiguousarray(np.array([b[2] for b in self.link_blocks], float).reshape(-1, 6, 6))
        return cols, iqs, Ks, joint_of, parents, frame_joint, in_support, np.ascontiguousarray(self.spring_diag, float)

    @functools.cached_property
    def lanes_chain(self) -> tuple | None:
        """The chain as :func:`stiffpin.kernels.loaded.equilibria` reads it (:attr:`lanes_kinematics`),
        or None where the lanes do not take it (a passive joint: its start is neutral; nothing free).
        """
        return None if len(self.chain.q_cols) or len(self.x_cols) == 0 else self.lanes_kinematics

    @functools.cached_property
    def lanes_kinematics(self) -> tuple | None:
        """The chain as the lanes' evaluation reads it (:func:`stiffpin.kernels.loaded.evaluations`),
        or None where it cannot (a joint other than a revolute, a prismatic or a link spring's
        free-flyer; a chain model that is not serial).
        """
        from stiffpin.kernels import loaded

        model = self.model
        if self._compiled_layout is None:
            return None
        n = model.njoints
        kinds, axes = np.zeros(n, np.int64), np.zeros((n, 3))
        fixed = {"RX": (loaded.REVOLUTE, 0), "RY": (loaded.REVOLUTE, 1), "RZ": (loaded.REVOLUTE, 2),
                 "PX": (loaded.PRISMATIC, 0), "PY": (loaded.PRISMATIC, 1), "PZ": (loaded.PRISMATIC, 2)}
        for j in range(1, n):
            name = model.joints[j].shortname().replace("JointModel", "")
            if name in fixed:
                kinds[j], axes[j, fixed[name][1]] = fixed[name][0], 1.0
            elif name in ("RevoluteUnaligned", "PrismaticUnaligned"):
                kinds[j] = loaded.REVOLUTE if name.startswith("R") else loaded.PRISMATIC
                axes[j] = np.asarray(model.joints[j].extract().axis, float)
            elif name == "FreeFlyer":
                kinds[j] = loaded.FREE_FLYER
            else:
                return None
        cols, iqs, Ks, joint_of, parents, frame_joint, in_support, diag = self._compiled_layout
        frame = model.frames[self.frame_id]
        return (parents, kinds, axes, np.array([model.jointPlacements[j].rotation for j in range(n)]),
                np.array([model.jointPlacements[j].translation for j in range(n)]),
                np.array([model.joints[j].idx_q if j else 0 for j in range(n)], np.int64), np.array([model.joints[j].idx_v if j else 0 for j in range(n)], np.int64),
                frame_joint, np.ascontiguousarray(frame.placement.rotation), np.ascontiguousarray(frame.placement.translation),
                diag, cols, iqs, Ks, joint_of, in_support, np.array([model.inertias[j].mass for j in range(n)]),
                np.array([model.inertias[j].lever for j in range(n)]), np.asarray(model.gravity.linear, float).copy())

    def placement(self, qm: np.ndarray) -> np.ndarray:
        """The endpoint's placement (4, 4) at chain configuration ``qm``."""
        pin.forwardKinematics(self.model, self.data, qm)
        return pin.updateFramePlacement(self.model, self.data, self.frame_id).homogeneous

    def compiled_evaluation(self, qm, qm_rest, wrench, gravity, hessian=True) -> Evaluation:
        """:meth:`evaluate` by :func:`stiffpin.kernels.loaded.chain_potential` from one call of
        Pinocchio's joint Jacobians and its gravity terms (the numba backend's).
        """
        from stiffpin.kernels import loaded

        if self._compiled_layout is None:
            return self.reference_evaluation(qm, qm_rest, wrench, gravity, hessian)
        model, data, fid = self.model, self.data, self.frame_id
        cols, iqs, Ks, joint_of, parents, frame_joint, in_support, diag = self._compiled_layout
        nv = model.nv
        S = np.asarray(pin.computeJointJacobians(model, data, qm)).reshape(6, nv)  # (6,) for one column
        M = pin.updateFramePlacement(model, data, fid)
        if gravity:
            G = gravity * np.asarray(pin.computeGeneralizedGravity(model, data, qm)).reshape(nv)
            A = gravity * np.asarray(pin.computeGeneralizedGravityDerivatives(model, data, qm)).reshape(nv, nv) if hessian else np.empty((0, 0))
        else:
            G, A = np.zeros(nv), (np.zeros((nv, nv)) if hessian else np.empty((0, 0)))
        delta = pin.difference(model, qm_rest, qm)
        J = np.empty((6, nv))
        w = np.array(wrench, float)  # writable C arrays: the kernel's compiled signature
        loaded.chain_potential(np.ascontiguousarray(S), np.ascontiguousarray(M.translation), w, np.asarray(delta, float).reshape(nv), diag, cols, iqs, Ks,
                               np.array(qm, float), joint_of, parents, frame_joint, in_support, hessian, G, A, J)
        return Evaluation(G, A if hessian else None, J, M.homogeneous)


def coordinate_scale(pot, x_cols: np.ndarray) -> np.ndarray:
    """Per free coordinate, 1/l for translations (link springs' tx..tz, prismatic joints), else 1."""
    length = pot.chain.characteristic_length
    out = np.ones(len(x_cols))
    trans = set()
    for col, _, _ in pot.link_blocks:
        trans.update((col, col + 1, col + 2))
    for j in range(1, pot.model.njoints):
        joint = pot.model.joints[j]
        if joint.nv == 1 and "P" in joint.shortname().replace("JointModel", "")[:2]:
            trans.add(int(joint.idx_v))
    for i, c in enumerate(x_cols):
        if int(c) in trans:
            out[i] = 1.0 / length
    return out


def link_spring(xyzquat: np.ndarray, K: np.ndarray, hessian: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """A link spring's force (6,) at its free-flyer placement ``xyzquat`` (7,) and, with ``hessian``,
    its Hessian (6, 6): Pinocchio's log maps (the compiled backend's is
    :func:`stiffpin.kernels.loaded.link_spring`).
    """
    M = pin.XYZQUATToSE3(xyzquat)
    return _link_spring_force(M, K), (_link_spring_hessian(M, K) if hessian else None)


def _link_spring_force(M: pin.SE3, K: np.ndarray) -> np.ndarray:
    """d/dv of 1/2 log6(M exp v)^T K log6(M exp v) at v = 0: Jlog6(M)^T K log6(M)."""
    theta = pin.log6(M).vector
    return pin.Jlog6(M).T @ (K @ theta)


def _link_spring_hessian(M: pin.SE3, K: np.ndarray) -> np.ndarray:
    """The derivative of :func:`_link_spring_force` along ``M exp v`` (central differences)."""
    h = SPRING_HESSIAN_STEP
    H = np.empty((6, 6))
    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        H[:, k] = (_link_spring_force(M * pin.exp6(e), K) - _link_spring_force(M * pin.exp6(-e), K)) / (2 * h)
    return H
