"""A serial robot read from an annotated URDF: configurations, chains and their stiffness.

The robot owns its two Pinocchio models (:mod:`stiffpin.compliant`), its configuration spaces
(:mod:`stiffpin.spaces`) and a :class:`~stiffpin.chain.Chain` per analyzed frame; the stiffness
of a chain comes from :mod:`stiffpin.methods`. Parallel robots extend it in
:mod:`stiffpin.parallel`.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import threading
from collections.abc import Mapping

import numpy as np
import pinocchio as pin
from lxml import etree

from stiffpin import backends, limits, methods, metrics
from stiffpin import stiffness as sm
from stiffpin.annotations import Annotations
from stiffpin.backends import Backend
from stiffpin.chain import Chain
from stiffpin.compliant import SPRING_JOINT_PREFIX, build_model, compliant_urdf, frame_id, plain_urdf, thread_data
from stiffpin.exceptions import AnnotationError, ConfigurationError, NameNotFound, SingularityError
from stiffpin.request import (
    ToolPoint,
    checked_axes,
    checked_on_failure,
    nan_where_refused,
    refuse,
    refuse_given,
    reported,
    with_world_wrench,
)
from stiffpin.spaces import ConfigurationSpaces
from stiffpin.spatial import axes_block, pose_matrices, readonly

#: Configurations per chunk of a batch: memory stays flat in the batch size.
BATCH_CHUNK = 2048
#: Why the compliance takes no method, and the loaded state no method or local axes.
C_WHY = "the compliance is one formula, eq. (2) C = J_theta K_theta^-1 J_theta^T"
EQ_WHY = "the loaded state is one formula, in world-aligned axes (its dead load is fixed in the world)"


class Robot:
    """A robot read from an annotated URDF.

    Use :func:`stiffpin.load` to make one. The configuration vector q is in the order of
    ``robot.model`` (Pinocchio's order for the URDF as written).
    """

    #: A serial robot: its chains end in free frames (a parallel robot's meet a platform).
    is_parallel = False
    #: The legs that close at a platform: none for a serial robot.
    legs: tuple = ()
    #: How a viewer's sliders, a sweep or a path table give a configuration of this robot, the
    #: default first: ``"q"`` joint values (a parallel robot: ``"pose"``, ``"actuators"``).
    control_modes: tuple = ("q",)

    def mode_coordinates(self, mode: str) -> tuple[str, ...]:
        """The names of a control mode's coordinates (:attr:`control_modes`): the joints, the pose's
        x, y, z, roll, pitch, yaw, or the actuators.
        """
        from stiffpin.spatial import POSE_COORDINATES

        return {"q": self.joint_names, "pose": POSE_COORDINATES, "actuators": getattr(self, "actuators", ())}[mode]

    def __init__(self, path: str, tree: etree._ElementTree, annotations: Annotations, characteristic_length: float | None = None,
                 backend: str | None = None):
        self.backend = backend
        self.path = str(path)
        self.urdf_tree = tree
        self.annotations = annotations
        self.model = build_model(plain_urdf(tree), self.path)
        self.compliant_model = build_model(compliant_urdf(tree, annotations), self.path)
        #: The user, compliant and chain configuration spaces and the maps between them.
        self.spaces = ConfigurationSpaces(self.model, self.compliant_model)
        self._local = threading.local()
        self.frame_names = tuple(f.name for f in self.model.frames if not f.name.startswith(SPRING_JOINT_PREFIX) and f.name != "universe")
        self.joint_names = tuple(self.model.names[1:])
        if characteristic_length is not None and not 1e-6 <= float(characteristic_length) <= 1e6:  # also refuses NaN
            raise ConfigurationError(f"characteristic length {characteristic_length!r} [m]: give a length between 1e-6 and 1e6 m (about the robot's reach)")
        self.given_characteristic_length = characteristic_length
        self._chains: dict[str, Chain] = {}
        endpoint = annotations.endpoint
        if endpoint is not None and not self.model.existFrame(endpoint):
            raise NameNotFound("frame", endpoint, self.frame_names, where=f"{annotations.source}: <endpoint frame=\"{endpoint}\">")
        self.endpoint = endpoint
        self._working_modes: dict = {}
        self._arms: dict = {}
        self._reference = self._file_reference(annotations)

    @property
    def backend(self) -> Backend:
        """Who computes this robot's batches (:mod:`stiffpin.backends`): the NumPy reference or
        numba. Set it by name (``robot.backend = "numpy"``; None: the default, numba where it is
        installed); every result is the same to round-off (tests: 1e-12 on the zoo).
        """
        return self._backend

    @backend.setter
    def backend(self, name: str | Backend | None) -> None:
        self._backend = backends.get(name)

    # -- configurations ------------------------------------------------------------------------

    def compliant_data(self) -> pin.Data:
        """Pinocchio data for the compliant model, one per thread (thread safe)."""
        return thread_data(self._local, self.compliant_model)

    @property
    def nq(self) -> int:
        """Size of the configuration vector q (Pinocchio's order)."""
        return self.model.nq

    def neutral(self) -> np.ndarray:
        """The neutral configuration (all joints at zero), shape (nq,)."""
        return pin.neutral(self.model)

    def configuration(self, q=None) -> np.ndarray:
        """A configuration vector from a mapping joint name -> value or an array.

        Parameters
        ----------
        q: None (all joints at zero), a mapping {joint name: value [rad or m]} (joints not named
            at zero; a continuous joint takes its angle), or an array, shape (nq,), in
            Pinocchio's q order (a continuous joint as cos, sin).

        Returns
        -------
        array, shape (nq,).
        """
        if q is None:
            return self.neutral()
        if isinstance(q, Mapping):
            out = self.neutral()
            for name, value in q.items():
                if not self.model.existJointName(name) or name == "universe":
                    raise NameNotFound("joint", name, self.joint_names, where=self.path)
                try:
                    value = float(value)
                except (TypeError, ValueError):
                    raise ConfigurationError(f"joint {name!r}: value {value!r} is not a number") from None
                if not math.isfinite(value):
                    raise ConfigurationError(f"joint {name!r}: value {value!r} is not finite")
                j = self.model.joints[self.model.getJointId(name)]
                if j.nq == 1:
                    out[j.idx_q] = self._within_limits(name, j.idx_q, value)
                elif j.nq == 2 and j.nv == 1:
                    out[j.idx_q : j.idx_q + 2] = (math.cos(value), math.sin(value))
                else:
                    raise ConfigurationError(f"joint {name!r} has {j.nq} coordinates; pass the whole q array instead")
            return out
        arr = np.asarray(q, dtype=float)
        if arr.shape != (self.nq,):
            raise ConfigurationError(f"q has shape {arr.shape}, expected ({self.nq},) in Pinocchio's order: {', '.join(self.joint_names)}")
        if not np.isfinite(arr).all():
            raise ConfigurationError("q holds a non-finite value")
        return arr

    def joint_values(self, q) -> dict:
        """{joint name: value [rad or m]} of the 1-dof joints at a configuration (a continuous joint's angle)."""
        qv = np.asarray(q, float)
        out = {}
        for jid in range(1, self.model.njoints):
            j = self.model.joints[jid]
            if j.nv == 1:
                out[self.model.names[jid]] = float(np.arctan2(qv[j.idx_q + 1], qv[j.idx_q])) if j.nq == 2 else float(qv[j.idx_q])
        return out

    def _within_limits(self, name: str, index: int, value: float) -> float:
        """``value`` of joint ``name`` checked against its limits, a revolute angle moved by whole turns into them."""
        return limits.checked_value(self.model, self.periodic_coordinates, name, index, value)

    def check_within_limits(self, q: np.ndarray) -> np.ndarray:
        """``q`` (shape (nq,)) if every limited joint is within its limits (:func:`stiffpin.limits.check_within_limits`)."""
        return limits.check_within_limits(self.model, self.periodic_coordinates, q)

    @functools.cached_property
    def periodic_coordinates(self) -> np.ndarray:
        """Per coordinate of q, shape (nq,): True for a revolute joint's angle (limits apply modulo 2π)."""
        return limits.periodic_coordinates(self.model)

    def reach(self, frame: str) -> float:
        """Sum of the joint offsets from the base to ``frame`` at the neutral configuration [m]."""
        if self.given_characteristic_length is not None:
            return float(self.given_characteristic_length)
        model = self.model
        fid = frame_id(model, frame)
        total = np.linalg.norm(model.frames[fid].placement.translation)
        for jid in model.supports[model.frames[fid].parentJoint][1:]:
            total += np.linalg.norm(model.jointPlacements[jid].translation)
        return float(total) if total > 1e-6 else 1.0

    # -- chains and stiffness ------------------------------------------------------------------

    def chain(self, frame: str | None = None) -> Chain:
        """The serial chain from the base to ``frame`` (default: the endpoint)."""
        frame = frame or self.endpoint
        if frame is None:
            raise ConfigurationError(
                f"{self.path}: no endpoint; add <endpoint frame=\"LINK\"/> to the <stiffpin> block, or name the frame: "
                f"--frame LINK on the command line, frame=\"LINK\" in Python ({_listed(self.frame_names)})"
            )
        if frame not in self._chains:
            if frame not in self.frame_names:  # stiffpin's own spring frames are not the user's
                raise NameNotFound("frame", frame, self.frame_names, where=self.path)
            self._chains[frame] = Chain(self, frame)
        return self._chains[frame]

    @property
    def characteristic_length(self) -> float:
        """The length [m] that puts translations and rotations on one scale for rank decisions."""
        return self.chain().characteristic_length

    @property
    def stiffness_frame(self) -> str:
        """The frame whose stiffness this robot reports when no ``frame=`` is given: the endpoint
        (a parallel robot: its platform's reference frame).
        """
        return self.chain().frame

    def frame_placements(self, Q: np.ndarray) -> np.ndarray:
        """:attr:`stiffness_frame` in the world, shape (N, 4, 4), at configurations Q (N, nq)."""
        return self.chain().placements(Q)

    # -- poses (stiffpin.ik.arm) -----------------------------------------------------------------

    @property
    def reference(self) -> np.ndarray:
        """The reference configuration, shape (nq,): where a pose's working modes are read
        (docs/parallel.md), where rigid joints stay and where the inverse kinematics starts.

        Default the annotations' ``<reference>``, else the URDF's zero. Set it from a mapping {joint name: value [rad or m]} (joints
        not named at zero) or a q array; it is checked against the joints' names and limits.
        """
        return self._reference.copy()

    @reference.setter
    def reference(self, value) -> None:
        self._reference = self.reference_configuration(value)

    def _file_reference(self, annotations: Annotations) -> np.ndarray:
        """The annotations' ``<reference>`` as a q (the URDF's zero without one), checked against the limits."""
        if annotations.reference is None:
            return self.neutral()
        try:
            return self.check_within_limits(self.configuration(dict(annotations.reference.values)))
        except ConfigurationError as exc:
            raise AnnotationError(annotations.source, "<reference>", annotations.reference.line, exc.args[0]) from None

    def reference_configuration(self, reference=None) -> np.ndarray:
        """A reference configuration, shape (nq,): ``reference`` (a mapping or a q, as for
        :meth:`configuration`) checked against the joints' limits, or the robot's own
        (:attr:`reference`) when None.
        """
        if reference is None:
            return self._reference.copy()
        try:
            return self.check_within_limits(self.configuration(reference))
        except NameNotFound as exc:
            raise NameNotFound(exc.kind, exc.name, exc.available, where=f"{self.path}: the reference configuration") from None
        except ConfigurationError as exc:
            raise ConfigurationError(f"{self.path}: the reference configuration: {exc.args[0]}") from None

    def reference_compliant(self, reference=None) -> np.ndarray:
        """:meth:`reference_configuration` in the compliant model's q (springs at rest), shape (compliant nq,)."""
        return self.spaces.compliant_from_user(self.reference_configuration(reference)[None])[0]

    @property
    def working_modes(self) -> dict:
        """{frame: mode}: the working mode the pose inverse kinematics keeps a chain in
        (docs/parallel.md; default the reference configuration's). Set it to choose another.
        """
        return dict(self._working_modes)

    @working_modes.setter
    def working_modes(self, modes) -> None:
        modes = dict(modes or {})
        for frame in modes:
            if not self.model.existFrame(frame):
                raise NameNotFound("frame", frame, self.frame_names, where=self.path)
        self._working_modes = modes
        self._arms = {}

    def _arm(self, frame):
        from stiffpin.ik.arm import ArmIK

        frame = self.chain(frame).frame
        if frame not in self._arms:
            self._arms[frame] = ArmIK(self, frame)
        return self._arms[frame]

    def inverse_kinematics_many(self, poses, *, frame: str | None = None, reference=None, on_failure: str = "raise"):
        """Configurations that put ``frame`` (default the endpoint) at each pose, in its working mode.

        Parameters
        ----------
        poses: array, shape (N, 6) (x, y, z, roll, pitch, yaw) [m, rad] or (N, 4, 4).
        reference: the reference configuration, a mapping {joint name: value} or a q (default
            :attr:`reference`): the mode is read there and rigid joints keep its values.
        on_failure: ``"raise"`` a :class:`~stiffpin.exceptions.KinematicsError`, or ``"nan"``:
            a pose not reached has NaN in its row of Q and False in ``ok``.

        Returns
        -------
        Q: array, shape (N, nq); ok: array of bool, shape (N,); residual: array, shape (N,).
        """
        return self._arm(frame).solve(poses, reference, on_failure)

    def inverse_kinematics(self, pose, *, frame: str | None = None, reference=None) -> np.ndarray:
        """The configuration, shape (nq,), that puts ``frame`` at ``pose`` (its working mode)."""
        from stiffpin.spatial import pose_matrix

        return self.inverse_kinematics_many(pose_matrix(pose)[None], frame=frame, reference=reference)[0][0]

    def _configuration_or_pose(self, q, pose, frame, reference, actuators=None) -> np.ndarray:
        if actuators is not None:
            raise ConfigurationError(f"actuators= (--actuators) does not apply to {self.path}, a serial robot: give joint values (q, --q) or a pose")
        if pose is None and reference is not None:
            refuse("reference= (--reference)", "a configuration given as q", "the reference is where poses are solved from; give pose= or drop it")
        if pose is None:
            return self.configuration(q)
        if q is not None:
            raise ConfigurationError("give q or pose, not both")
        return self.inverse_kinematics(pose, frame=frame, reference=reference)

    def stiffness(self, q=None, *, pose=None, actuators=None, frame: str | None = None, axes: str = "world", method: str = "auto", reference=None, tcp=None) -> np.ndarray:
        """The Cartesian stiffness at one configuration.

        Parameters
        ----------
        q: see :meth:`configuration`; or
        pose: the frame's pose, x y z roll pitch yaw [m, rad] or 4x4, solved in its working
            mode (:meth:`inverse_kinematics`; ``reference`` the reference configuration, a
            mapping {joint name: value} or a q, default :attr:`reference`).
        frame: the frame whose stiffness is computed (default: the endpoint).
        axes: ``"world"`` (world-aligned axes at the frame's origin) or ``"local"`` (the frame's
            own axes).
        method: ``"auto"`` or one of :data:`stiffpin.stiffness.METHODS`.
        tcp: a tool point fixed in ``frame``: (x, y, z) [m] or (x, y, z, roll, pitch, yaw)
            [m, rad] in the frame's axes, or a 4x4 transform; the stiffness is then at that point
            (and in the tool frame's axes for ``axes="local"``). Default: the frame's origin.

        Returns
        -------
        array, shape (6, 6) [N/m, N/rad, N·m/m, N·m/rad], order (x, y, z, rx, ry, rz).
        """
        qv = self._configuration_or_pose(q, pose, frame, reference, actuators)
        if tcp is not None:
            return self.stiffness_many(qv[None], frame=frame, axes=axes, method=method, tcp=tcp)[0]
        if method == "auto" and axes == "world":
            chain = self.chain(frame)
            K = chain.stiffness_one(chain.space.from_user(qv))
            if K is not None:
                return K
        return self.stiffness_many(qv[None], frame=frame, axes=axes, method=method)[0]

    def stiffness_many(self, Q: np.ndarray | None = None, *, poses=None, frame: str | None = None, axes: str = "world", method: str = "auto",
                       reference=None, on_failure: str = "raise", tcp=None) -> np.ndarray:
        """The Cartesian stiffness at a batch of configurations.

        Parameters
        ----------
        Q: array, shape (N, nq), configurations in Pinocchio's q order; or
        poses: array, shape (N, 6) or (N, 4, 4), poses of ``frame`` solved in its working mode
            (``stiffness_many(poses=P)[i]`` equals ``stiffness(pose=P[i])``, whatever the batch).
        on_failure: ``"raise"`` on an unreachable pose or where the stiffness does not exist
            (:class:`~stiffpin.exceptions.SingularityError`), or ``"nan"``: that matrix is NaN.
        frame, axes, method, reference, tcp: as for :meth:`stiffness`.

        Returns
        -------
        array, shape (N, 6, 6).
        """
        on_failure = checked_on_failure(on_failure)
        if poses is not None:
            return self._at_poses(Q, poses, frame, reference, on_failure,
                                  lambda Q: self.stiffness_many(Q, frame=frame, axes=axes, method=method, tcp=tcp, on_failure=on_failure))
        Q = self._check_batch(Q)
        axes = checked_axes(axes)
        chain = self.chain(frame)
        tool = self._tool(frame, tcp)
        return nan_where_refused(lambda Q: self._stiffness_of(chain, Q, axes, method, tool), Q, on_failure)

    def _stiffness_of(self, chain: Chain, Q: np.ndarray, axes: str, method: str, tool) -> np.ndarray:
        """:meth:`stiffness_many` at checked configurations Q (N, nq), chunk by chunk."""
        K = np.empty((Q.shape[0], 6, 6))
        for start in range(0, Q.shape[0], BATCH_CHUNK):
            # Chunks keep memory flat in N and the working arrays in cache.
            part = slice(start, min(start + BATCH_CHUNK, Q.shape[0]))
            if axes == "local" or tool is not None:
                J_theta, J_q, T = chain.jacobians(Q[part], placements=True)
                K[part] = reported(chain.stiffness_from_jacobians(J_theta, J_q, method)[0], T, tool, axes)
            else:
                chain.stiffness_at(chain.space.from_user(Q[part]), method, out=K[part])
        return K

    def _at_poses(self, Q, poses, frame, reference, on_failure, compute) -> np.ndarray:
        """``compute(Q)`` (N, 6, 6) at the configurations that reach ``poses`` in the frame's
        working mode; NaN where a pose is not reached (``on_failure="nan"``).
        """
        if Q is not None:
            raise ConfigurationError("give Q or poses=, not both")
        Q, ok, _ = self.inverse_kinematics_many(poses, frame=frame, reference=reference, on_failure=checked_on_failure(on_failure))
        out = np.full((Q.shape[0], 6, 6), np.nan)
        if ok.any():
            out[ok] = compute(Q[ok])
        return out

    def _check_batch(self, Q) -> np.ndarray:
        if Q is None:
            raise ConfigurationError("give Q (configurations) or poses=")
        Q = np.asarray(Q, dtype=float)
        if Q.ndim != 2 or Q.shape[1] != self.nq:
            raise ConfigurationError(f"Q has shape {Q.shape}, expected (N, {self.nq}) in Pinocchio's order: {', '.join(self.joint_names)}")
        if not np.all(np.isfinite(Q)):
            raise ConfigurationError("Q holds a non-finite value")
        return Q

    def analyze(self, q=None, *, pose=None, actuators=None, frame: str | None = None, axes: str = "world", method: str = "auto", wrench=None, reference=None, tcp=None):
        """Stiffness and its analysis at one configuration (or at ``pose`` of the frame, see :meth:`stiffness`).

        Parameters
        ----------
        q, pose, frame, axes, method, reference, tcp: as for :meth:`stiffness`.
        wrench: (fx, fy, fz, mx, my, mz) [N, N·m] at the frame (or the tool point): the result
            reports the deflection and the springs that give way.

        Returns
        -------
        :class:`stiffpin.analysis.StiffnessResult` (at the tool point when ``tcp`` is given: its
        :meth:`~stiffpin.analysis.StiffnessResult.at_tool`).
        """
        from stiffpin.analysis import StiffnessResult, chain_wrench_basis

        axes = checked_axes(axes)
        chain = self.chain(frame)
        qv = self.check_within_limits(self._configuration_or_pose(q, pose, frame, reference, actuators))
        extra = {"mode": self._arm(frame).mode(qv, reference)} if pose is not None else None
        J_theta, J_q, T = chain.jacobians(qv[None], placements=True)
        K, used = chain.stiffness_from_jacobians(J_theta, J_q, method)
        H = methods.compliance_factor(chain, J_theta)[0]
        K, J_theta, J_q, T = K[0], J_theta[0], J_q[0], T[0]
        W = chain_wrench_basis(J_theta, chain.C_theta, J_q, chain.characteristic_length)
        if axes == "local":
            B = axes_block(T[:3, :3])
            K, J_theta, J_q, W, H = B.T @ K @ B, B.T @ J_theta, B.T @ J_q, B.T @ W, B.T @ H
        result = StiffnessResult.build(
            stiffness=K,
            wrench_basis=W,
            frame=chain.frame,
            axes=axes,
            method=str(used[0]),
            characteristic_length=chain.characteristic_length,
            placement=T,
            configuration=qv,
            spring_labels=tuple(c.label for c in chain.coordinates),
            J_theta=J_theta,
            J_q=J_q,
            K_theta=chain.K_theta,
            passive=chain.passive,
            compliance_factor=H,
            extra=extra,
        )
        tool = self._tool(frame, tcp)
        return with_world_wrench(result if tool is None else result.at_tool(tool.offset), wrench)

    # -- compliance: it exists where twists are rigid, not where motions are free ---------------

    def compliance(self, q=None, *, pose=None, actuators=None, frame: str | None = None, axes: str = "world", reference=None, tcp=None,
                   method=None) -> np.ndarray:
        """The Cartesian compliance C = J_theta K_theta^-1 J_theta^T (eq. (2)) at one configuration.

        It exists wherever the chain has no free motion, also where the springs leave twists
        rigid and :meth:`stiffness` raises :class:`~stiffpin.exceptions.SingularityError`.

        Parameters
        ----------
        q, pose, frame, axes, reference, tcp: as for :meth:`stiffness` (``tcp``: the compliance at the
            tool point, ``X C X^T``).

        Returns
        -------
        array, shape (6, 6) [m/N, rad/N, m/(N·m), rad/(N·m)], twist per unit wrench, axes as
        ``axes`` at the frame's origin (or the tool point).

        Raises
        ------
        SingularityError: where the chain has free motions (passive joints): named as screws.
        """
        refuse_given("the compliance", C_WHY, method=method)
        qv = self.check_within_limits(self._configuration_or_pose(q, pose, frame, reference, actuators))
        return self.compliance_many(qv[None], frame=frame, axes=axes, tcp=tcp)[0]

    def compliance_many(self, Q: np.ndarray | None = None, *, poses=None, frame: str | None = None, axes: str = "world", reference=None,
                        on_failure: str = "raise", tcp=None, method=None) -> np.ndarray:
        """:meth:`compliance` at a batch of configurations ``Q`` (N, nq) or ``poses`` of the frame
        (N, 6) or (N, 4, 4) -> (N, 6, 6); ``on_failure`` as for :meth:`stiffness_many`.
        """
        refuse_given("the compliance", C_WHY, method=method)
        axes = checked_axes(axes)
        on_failure = checked_on_failure(on_failure)
        if poses is not None:
            return self._at_poses(Q, poses, frame, reference, on_failure,
                                  lambda Q: self.compliance_many(Q, frame=frame, axes=axes, tcp=tcp, on_failure=on_failure))
        Q = self._check_batch(Q)
        return nan_where_refused(lambda Q: self._compliance_of(Q, frame, axes, tcp), Q, on_failure)

    def _compliance_of(self, Q: np.ndarray, frame, axes: str, tcp) -> np.ndarray:
        """:meth:`compliance_many` at checked configurations Q (N, nq)."""
        chain = self.chain(frame)
        J_theta, J_q, T = chain.jacobians(Q, placements=True)
        self._refuse_free_motions(chain, J_q, T)
        H = methods.compliance_factor(chain, J_theta)
        C = H @ np.swapaxes(H, 1, 2)
        return reported(0.5 * (C + np.swapaxes(C, 1, 2)), T, self._tool(frame, tcp), axes, "compliance")

    def analyze_compliance(self, q=None, *, pose=None, actuators=None, frame: str | None = None, axes: str = "world", reference=None, tcp=None, wrench=None,
                           method=None):
        """The compliance at one configuration with its rank and rigid twists.

        Parameters
        ----------
        q, pose, frame, axes, reference, tcp: as for :meth:`compliance`.
        wrench: (fx, fy, fz, mx, my, mz) [N, N·m] at the frame's origin (or the tool point),
            world-aligned axes: the result reports the deflection C w (in its own axes).

        Returns
        -------
        :class:`stiffpin.analysis.ComplianceResult` (at the tool point when ``tcp`` is given).
        """
        from stiffpin.analysis import ComplianceResult

        refuse_given("the compliance", C_WHY, method=method)
        axes = checked_axes(axes)
        tool = self._tool(frame, tcp)
        qv = self.check_within_limits(self._configuration_or_pose(q, pose, frame, reference, actuators))
        chain = self.chain(frame)
        J_theta, J_q, T = chain.jacobians(qv[None], placements=True)
        C = self.compliance_many(qv[None], frame=frame, axes=axes, tcp=tool)[0]
        J = np.concatenate([J_theta, J_q], axis=2)
        if tool is not None:  # the twists the tool point follows: X J (eq. (6))
            J, T = tool.twist_transfer(T) @ J, tool.placements(T)
        rank, rigid = metrics.rigid_twists(J, sm.scaling(chain.characteristic_length))
        rigid = rigid[0][:, : 6 - rank[0]]
        if axes == "local":
            rigid = axes_block(T[0][:3, :3]).T @ rigid
        result = ComplianceResult(compliance=C, rank=int(rank[0]), rigid_motions=rigid, frame=chain.frame, axes=axes,
                                characteristic_length=chain.characteristic_length, placement=T[0], configuration=qv,
                                tcp=None if tool is None else tool.coordinates())
        return with_world_wrench(result, wrench)

    def _refuse_free_motions(self, chain: Chain, J_q: np.ndarray, T: np.ndarray) -> None:
        if not chain.passive:
            return
        from stiffpin.screws import free_motion_screws

        D = sm.scaling(chain.characteristic_length)
        U, rank = metrics.wrench_spaces(sm.wrench_basis(J_q[:1], D), D)
        _, free = metrics.bases(U, rank, D)
        screws = "; ".join(s.describe() for s in free_motion_screws(free[0][:, : 6 - rank[0]], T[0][:3, 3], chain.characteristic_length))
        raise SingularityError(f"chain to {chain.frame!r} has free motions (passive joints {', '.join(chain.passive)}), so no compliance exists ({screws})")

    def describe(self) -> dict:
        """What the annotations declare: springs, passive joints, endpoint and chains."""
        ann = self.annotations
        out = {
            "file": self.path,
            "annotations": ann.source,
            "joint_springs": [{"joint": s.name, "stiffness": s.stiffness, "type": limits.joint_kind(self.model, s.name)} for s in ann.joint_springs],
            "link_springs": [{"name": s.name, "link": s.link, "diagonal": np.diag(s.stiffness).tolist(), "coupled": bool(np.count_nonzero(s.stiffness - np.diag(np.diag(s.stiffness))))} for s in ann.link_springs],
            "passive_joints": [p.name for p in ann.passive_joints],
            "endpoint": self.endpoint,
            # The reference of poses, {joint: value [rad or m]} (None: the URDF's zero, as none was given).
            "reference": self.joint_values(self._reference) if ann.reference is not None or np.any(self._reference != self.neutral()) else None,
            "chains": [],
        }
        for frame in self.chain_frames():
            c = self.chain(frame)
            out["chains"].append({"frame": frame, "springs": list(c.springs), "passive": list(c.passive), "spring_coordinates": len(c.coordinates), "characteristic_length": c.characteristic_length})
        return out

    def chain_frames(self) -> tuple[str, ...]:
        """The frames whose chains this robot analyzes."""
        return (self.endpoint,) if self.endpoint else ()

    @property
    def chains(self) -> dict[str, Chain]:
        """The chains this robot analyzes, by frame: the endpoint's, or each leg's (parallel robots)."""
        return {frame: self.chain(frame) for frame in self.chain_frames()}

    # -- loaded mode (stiffpin.loaded) ----------------------------------------------------------

    def equilibrium(self, q=None, *, pose=None, actuators=None, frame=None, reference=None, tcp=None, axes=None, method=None, **kwargs):
        """The static equilibrium under an endpoint wrench and gravity: :func:`stiffpin.loaded.serial.equilibrium`;
        ``q``, ``pose`` (the frame's, solved from ``reference``) and ``frame`` as for :meth:`stiffness`.
        """
        from stiffpin.loaded import serial

        refuse_given("the loaded equilibrium", EQ_WHY, axes=axes, method=method)
        if pose is not None or actuators is not None:
            q = self._configuration_or_pose(q, pose, frame, reference, actuators)
        tool = self._tool(frame, tcp)
        return serial.equilibrium(self, q, frame=frame, tcp=None if tool is None else tool.offset, **kwargs)

    def critical_load(self, q=None, *, pose=None, actuators=None, frame=None, reference=None, tcp=None, axes=None, method=None, **kwargs):
        """The critical load of the loading path, below the load as well as above it:
        :func:`stiffpin.loaded.serial.critical`; arguments as for :meth:`equilibrium`.
        """
        from stiffpin.loaded import serial

        refuse_given("the loaded equilibrium", EQ_WHY, axes=axes, method=method)
        if pose is not None or actuators is not None:
            q = self._configuration_or_pose(q, pose, frame, reference, actuators)
        tool = self._tool(frame, tcp)
        return serial.critical(self, q, frame=frame, tcp=None if tool is None else tool.offset, **kwargs)

    def equilibrium_many(self, Q=None, *, poses=None, wrench=None, gravity=False, frame=None, reference=None, tcp=None, on_failure: str = "raise",
                         axes=None, method=None):
        """Equilibria at a batch of configurations Q (N, nq) (a parallel robot's closed ones) or
        ``poses`` of the frame (the platform), each as :meth:`equilibrium` finds it.

        Parameters
        ----------
        wrench: (6,) or (N, 6) [N, N·m]; gravity, frame, reference, tcp: as for :meth:`equilibrium`.
        on_failure: ``"raise"``, or ``"nan"``: an item whose pose is not reached or whose
            equilibrium is not found (past a limit point or a bifurcation) is NaN.

        Returns
        -------
        :class:`stiffpin.loaded.serial.EquilibriumBatch`.
        """
        from stiffpin.loaded.serial import checked_wrenches

        refuse_given("the loaded equilibrium", EQ_WHY, axes=axes, method=method)
        on_failure = checked_on_failure(on_failure)
        if (Q is None) == (poses is None):
            raise ConfigurationError("give Q (configurations) or poses=, not both")
        items = [{"q": q} for q in self._check_batch(Q)] if Q is not None else [{"pose": p} for p in pose_matrices(poses)]
        W = checked_wrenches(wrench, len(items))
        tool = ToolPoint.of(tcp)  # checked once
        return self._equilibrium_batch(items, W, gravity=gravity, frame=frame, reference=reference, tcp=tool, on_failure=on_failure)

    def _equilibrium_batch(self, items, W, *, gravity, frame, reference, tcp, on_failure):
        """:meth:`equilibrium_many` of a serial robot: :func:`stiffpin.loaded.serial.equilibrium_batch`
        at the configurations (a pose solved as :meth:`equilibrium` solves it; not reached: NaN).
        """
        from stiffpin.exceptions import StiffpinError
        from stiffpin.loaded.serial import equilibrium_batch

        Q = np.full((len(items), self.nq), np.nan)
        given = [i for i, item in enumerate(items) if "pose" not in item]
        if given:  # configurations of the batch, checked already (_check_batch): one assignment
            Q[given] = [items[i]["q"] for i in given]
        for i in (i for i, item in enumerate(items) if "pose" in item):
            try:
                Q[i] = self._configuration_or_pose(None, items[i]["pose"], frame, reference, None)
            except StiffpinError:
                if on_failure == "raise":
                    raise
        tool = self._tool(frame, tcp)
        return equilibrium_batch(self, Q, W, gravity=gravity, frame=frame, tcp=None if tool is None else tool.offset, on_failure=on_failure)

    # -- identification (stiffpin.identify) ------------------------------------------------------

    def identify(self, measurements, parameters=None, *, loaded: bool = False, gravity=False):
        """Spring compliances estimated from measured deflections: :func:`stiffpin.identify.identify`
        (a CSV path or a mapping of columns; ``parameters`` the springs or entries to estimate;
        ``loaded`` for the loaded equilibria, with ``gravity``).
        """
        from stiffpin.identify import identify

        return identify(self, measurements, parameters, loaded=loaded, gravity=gravity)

    def design_experiment(self, candidates=None, n=None, **kwargs):
        """The measurement configurations of an identification: :func:`stiffpin.identify.design.design_experiment`
        (``candidates`` configurations or poses, or ``limits=`` to draw them; ``test_poses``, ``criterion``).
        """
        from stiffpin.identify.design import design_experiment

        return design_experiment(self, candidates, n, **kwargs)

    def compensate(self, targets=None, wrenches=None, *, configurations=None, frame=None, tcp=None, **kwargs):
        """Commands whose loaded endpoint (or tool point) reaches each target:
        :func:`stiffpin.loaded.serial_compensation.compensate`.

        With ``tcp`` (a tool point fixed in ``frame``, as :meth:`stiffness` takes it) the targets
        are the tool frame's poses, the wrenches act at the tool point, and ``reached``, the
        errors and the correction are the tool's: the frame's targets are ``target @ tcp^-1``
        and, the frame reaching its whole pose, the wrench moves to the frame's origin with the
        target's rotation (eq. (6)).
        """
        from stiffpin.loaded.serial import checked_wrenches
        from stiffpin.loaded.solve import endpoint_error
        from stiffpin.spatial import pose_matrices

        if configurations is not None and kwargs.get("reference") is not None:
            refuse("reference= (--reference)", "compensation of configurations", "each target's configuration is its own start; give pose targets or drop it")
        tool = self._tool(frame, tcp)
        if tool is None:
            return self._compensated(targets, wrenches, configurations=configurations, frame=frame, **kwargs)
        if (targets is None) == (configurations is None):
            raise ConfigurationError("give targets (poses) or configurations=, not both")
        if configurations is not None:
            Q = np.atleast_2d(np.asarray(configurations, float))
            T_tool = tool.placements(self.chain(frame).placements(Q))
        else:
            T_tool = pose_matrices(np.asarray(targets, float))
        T_frame = T_tool @ np.linalg.inv(tool.offset)
        W = tool.wrench_at_frame(checked_wrenches(wrenches, len(T_tool)), T_frame)
        found = self._compensated(None if configurations is not None else T_frame, W, configurations=configurations, frame=frame, **kwargs)
        reached = tool.placements(found.reached)
        e = np.array([endpoint_error(t, r) for t, r in zip(T_tool, reached)])
        unloaded = tool.placements(self.command_placements(found.commands, frame))
        return dataclasses.replace(found, reached=readonly(reached), position_error=readonly(np.linalg.norm(e[:, :3], axis=1)),
                                   rotation_error=readonly(np.linalg.norm(e[:, 3:], axis=1)),
                                   correction=readonly(np.linalg.norm(T_tool[:, :3, 3] - unloaded[:, :3, 3], axis=1)))

    def _compensated(self, targets, wrenches, **kwargs):
        """The compensation of this kind of robot (a serial chain's: :func:`stiffpin.loaded.serial_compensation.compensate`)."""
        from stiffpin.loaded import serial_compensation

        return serial_compensation.compensate(self, targets, wrenches, **kwargs)

    def tool_point(self, frame=None, tcp=None) -> ToolPoint | None:
        """Where a loaded result is reported and its wrench applied: ``tcp`` fixed in ``frame`` (a
        parallel robot's: the platform frame or one fixed to it), as one tool point, or None.
        """
        return self._tool(frame, tcp)

    def _tool(self, frame, tcp):
        """The tool point of ``tcp`` in ``frame`` (a serial robot's frame picks its chain), or None;
        an offset beyond the robot's reach warns of millimetres.
        """
        return ToolPoint.of(tcp, reach=self.characteristic_length)

    def command_placements(self, commands: np.ndarray, frame: str | None = None) -> np.ndarray:
        """The unloaded frame's placements, shape (N, 4, 4), at commands (a serial robot's: configurations, (N, nq))."""
        return self.chain(frame).placements(commands)

    def __repr__(self) -> str:
        ann = self.annotations
        springs = [s.name for s in ann.joint_springs] + [f"{s.name} (6-D, in {s.link})" for s in ann.link_springs]
        parts = [f"{len(self.joint_names)} joints ({_listed(self.joint_names)})", f"springs: {_listed(springs)}",
                 f"passive: {_listed([p.name for p in ann.passive_joints])}"]
        if self.is_parallel:
            parts.append(f"platform {ann.platform.name!r} at {self.reference_frame!r}, {len(ann.platform.legs)} legs ({_listed(ann.platform.legs)})")
        else:
            parts.append(f"endpoint: {self.endpoint!r}" if self.endpoint else "endpoint: none (pass frame=)")
        return f"<{type(self).__name__} {self.path!r}: " + "; ".join(parts) + ">"


def _listed(names, limit: int = 8) -> str:
    names = list(names)
    if not names:
        return "none"
    return ", ".join(names[:limit]) + (f", ... {len(names) - limit} more" if len(names) > limit else "")
