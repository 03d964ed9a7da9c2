"""A parallel robot: legs from the base closing at a platform, and its stiffness.

The platform's reference frame is the tip frame of the first leg; with the closure holding,
every tip coincides with it. Configurations come from a platform pose (inverse kinematics,
:mod:`stiffpin.ik`), from actuator values (direct kinematics,
:mod:`stiffpin.parallel.assembly`) or as a full q that satisfies the closure; the legs'
stiffness is summed by :mod:`stiffpin.parallel.aggregation`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from stiffpin.analysis import StiffnessResult, chain_wrench_basis, passive_condition
from stiffpin.exceptions import ConfigurationError, KinematicsError, NameNotFound, SingularityError, SingularReferenceError
from stiffpin.ik.solver import IKSolver
from stiffpin.ik.status import OTHER_MODE
from stiffpin.model import C_WHY, EQ_WHY, Robot
from stiffpin.parallel import aggregation, assembly
from stiffpin.parallel.legs import LegResult, build_legs
from stiffpin.request import (
    ToolPoint,
    checked_axes,
    checked_on_failure,
    nan_where_refused,
    refuse_given,
    reported,
    with_world_wrench,
)
from stiffpin.spatial import axes_block, matrix_to_rpy, pose_matrices, pose_matrix, to_world_axes
from stiffpin.tolerances import IK_MAX_ITERATIONS, IK_TOLERANCE

#: Poses solved per chunk of a batch: memory stays flat in the batch size.
CHUNK = 8192
#: Largest closure residual [scaled m, rad] of a configuration given as q.
CLOSURE_TOLERANCE = 1e-8


class ParallelRobot(Robot):
    """A parallel robot: legs from the base closing at a platform.

    The platform's reference frame is the tip frame of the first leg; with the closure holding,
    every tip coincides with it. Configurations come from a platform pose (inverse kinematics),
    from actuator values (direct kinematics) or as a full q that satisfies the closure.
    """

    is_parallel = True
    control_modes = ("pose", "actuators")

    def __init__(self, path, tree, annotations, characteristic_length=None, backend=None):
        super().__init__(path, tree, annotations, characteristic_length, backend)
        self.platform = annotations.platform
        self.legs = build_legs(self)
        self.reference_frame = self.platform.legs[0]
        if self.endpoint is None:
            self.endpoint = self.reference_frame
        #: The legs' inverse kinematics: its caches, working modes and last solution.
        self.ik = IKSolver(self.legs, self._file_modes())

    def _file_modes(self) -> dict:
        """{leg tip: mode} of the file's ``<leg mode="...">``."""
        return {leg.tip: leg.mode for leg in self.legs if leg.mode is not None}

    @property
    def working_modes(self) -> dict:
        """{leg tip: mode} the inverse kinematics keeps each leg in (docs/parallel.md); a leg not
        named takes its reference configuration's mode. Set it to choose (``"-"``: a five-bar
        leg's other elbow); the file's ``<leg mode="...">`` gives the default.
        """
        return self.ik.working_modes

    @working_modes.setter
    def working_modes(self, modes) -> None:
        tips = {leg.tip for leg in self.legs}
        modes = dict(modes or {})
        for tip, mode in modes.items():
            if tip not in tips:
                raise NameNotFound("leg tip", tip, sorted(tips), where=self.path)
            if not isinstance(mode, str):
                raise ConfigurationError(f"leg {tip!r}: mode {mode!r}; give a text of '+' and '-' (docs/parallel.md)")
        self.ik.set_working_modes({**self._file_modes(), **modes}, self.reference_compliant())

    def chain_frames(self) -> tuple[str, ...]:
        return tuple(self.platform.legs)

    @property
    def characteristic_length(self) -> float:
        return self.legs[0].chain.characteristic_length

    @property
    def stiffness_frame(self) -> str:
        """The platform's reference frame: every result of this robot is its (or a tool point's in it)."""
        return self.reference_frame

    def frame_placements(self, Q: np.ndarray) -> np.ndarray:
        """The platform frame in the world, shape (N, 4, 4), at closed configurations Q (N, nq)."""
        return assembly.platform_placements(self, self.spaces.compliant_from_user(np.asarray(Q, float)))

    @property
    def actuators(self) -> tuple[str, ...]:
        """The actuated joints: the legs' sprung joints."""
        return tuple(j for leg in self.legs for j in leg.actuated)

    # -- kinematics ---------------------------------------------------------------------------

    def forward_start(self, reference=None) -> np.ndarray:
        """The direct kinematics' start (compliant q): ``reference`` (a mapping or a q), else the
        last solution, else the robot's :attr:`reference`.
        """
        last = self.ik.last_solution
        if reference is None and last is not None:
            return last.copy()
        return self.reference_compliant(reference)

    def inverse_kinematics_many(self, poses, *, reference=None, on_failure: str = "raise"):
        """Joint configurations that put the platform at each pose.

        Parameters
        ----------
        poses: array, shape (N, 6) (x, y, z, roll, pitch, yaw) [m, rad] or (N, 4, 4).
        reference: the reference configuration, a mapping {joint name: value} or a q (default
            :attr:`reference`): the working modes are read there, rigid joints keep its values,
            and every cold start begins there.
        on_failure: ``"raise"`` a :class:`KinematicsError` naming the leg, or ``"nan"``: a pose
            not reached has NaN in its row of Q and False in ``ok``.

        Returns
        -------
        Q: array, shape (N, nq), Pinocchio's q order; ok: array of bool, shape (N,);
        residual: array, shape (N,), the worst leg's final error.
        """
        T = pose_matrices(poses)
        Qc, ok, residual, _ = self._checked_ik(T, reference, checked_on_failure(on_failure))
        Q = self.spaces.user_from_compliant(Qc)
        Q[~ok] = np.nan
        return Q, ok, residual

    def inverse_kinematics(self, pose, *, reference=None) -> np.ndarray:
        """The joint configuration, shape (nq,), that puts the platform at ``pose``."""
        return self.inverse_kinematics_many(pose_matrix(pose)[None], reference=reference)[0][0]

    def _checked_ik(self, T: np.ndarray, reference, on_failure: str):
        """:meth:`~stiffpin.ik.solver.IKSolver.solve` from the reference configuration
        ``reference``, raising on the first failure unless asked to mask; the last solution is
        kept in the solver as the direct kinematics' start.
        """
        qc_reference = self.reference_compliant(reference)
        s = self.ik.solve(T, qc_reference)
        if on_failure == "raise" and not s.ok.all():
            i = int(np.nonzero(~s.ok)[0][0])
            raise self._ik_error(T[i], s.failed_leg[i], s.failed_residual[i], s.Qc[i], len(T) > 1, i, s.failed_status[i], qc_reference)
        if s.ok.any():
            self.ik.last_solution = s.Qc[np.flatnonzero(s.ok)[-1]].copy()
        return s.Qc, s.ok, s.residual, s.parts

    def _ik_error(self, T, leg_index, residual, qc, batch, i, status, qc_reference) -> KinematicsError:
        where = f" (pose {i} of the batch)" if batch else ""
        xyz = ", ".join(f"{x:.4g}" for x in T[:3, 3])
        leg = self.legs[max(int(leg_index), 0)]
        outside = [j for j in leg.ik_joints if not assembly.within_limits(self, qc, j)]
        if status == OTHER_MODE:
            wanted = self.working_modes.get(leg.tip) or "reference"
            found = self.ik.mode_names(qc[None], qc_reference)[0][leg.tip]
            msg = (f"leg {leg.tip!r} cannot reach the platform pose at ({xyz}){where} in its working mode {wanted!r}: the solutions "
                   f"found are in mode {found!r} or outside the joint limits (docs/parallel.md: choose a mode with <leg mode=...>, "
                   "working_modes or --mode)")
        elif outside and residual <= IK_TOLERANCE * 10:
            j = outside[0]
            idx = self.spaces.compliant_index(j)
            lower, upper = self.compliant_model.lowerPositionLimit[idx], self.compliant_model.upperPositionLimit[idx]
            msg = (f"leg {leg.tip!r} cannot reach the platform pose at ({xyz}){where}: joint {j!r} would be at {qc[idx]:.4g}, "
                   f"outside its limits [{lower:.4g}, {upper:.4g}]")
        else:
            msg = f"leg {leg.tip!r} did not reach the platform pose at ({xyz}){where}: residual {residual:.3g} after {IK_MAX_ITERATIONS} iterations; the pose is out of reach or the reference configuration is too far from it"
        return KinematicsError(msg, leg=leg.tip, residual=float(residual))

    def forward_kinematics(self, actuators: Mapping[str, float], *, reference=None):
        """The platform pose for given actuator values (the direct kinematics).

        Parameters
        ----------
        actuators: {actuated joint name: value [rad or m]}; every actuator must be given.
        reference: a configuration to start from, a mapping {joint name: value} or a q
            (default: the last solution, else :attr:`reference`).

        Returns
        -------
        pose: array, shape (4, 4), the platform frame in the world; q: array, shape (nq,).
        """
        pose, qc = assembly.forward_kinematics(self, actuators, self.forward_start(reference))
        self.ik.last_solution = qc.copy()
        return pose, self.spaces.user_from_compliant(qc[None])[0]

    def closure_residual(self, q) -> float:
        """Largest distance between the legs' tips and the first tip [scaled m, rad]."""
        return assembly.closure_residual(self, self.spaces.compliant_from_user(self.configuration(q)[None])[0])

    # -- stiffness ----------------------------------------------------------------------------

    def _resolve(self, q=None, pose=None, actuators=None, reference=None):
        given = sum(x is not None for x in (q, pose, actuators))
        if given > 1:
            raise ConfigurationError("give one of q, pose or actuators")
        if pose is not None:
            return self.inverse_kinematics(pose, reference=reference)
        if actuators is not None:
            return self.forward_kinematics(actuators, reference=reference)[1]
        qv = self.configuration(q)
        if q is not None:
            res = self.closure_residual(qv)
            if res > CLOSURE_TOLERANCE:
                raise ConfigurationError(f"the configuration does not close the platform (tips {res:.3g} apart, scaled); give a pose or actuator values instead")
        elif self.closure_residual(qv) > CLOSURE_TOLERANCE:
            raise ConfigurationError("a parallel robot needs a platform pose (pose=, --pose) or actuator values (actuators=, --actuators)")
        return qv

    def _joint_value(self, q: np.ndarray, joint: str) -> float:
        """A 1-dof joint's value [rad or m] in a user q (a continuous joint's angle from its cos, sin)."""
        j = self.model.joints[self.model.getJointId(joint)]
        if j.nq == 2:
            return float(np.arctan2(q[j.idx_q + 1], q[j.idx_q]))
        return float(q[j.idx_q])

    def _check_closed(self, Q: np.ndarray) -> None:
        """Refuse a batch of configurations whose legs' tips do not meet (:data:`CLOSURE_TOLERANCE`)."""
        Qc = self.spaces.compliant_from_user(Q)
        for i, qc in enumerate(Qc):
            res = assembly.closure_residual(self, qc)
            if not res <= CLOSURE_TOLERANCE:
                where = f" (configuration {i} of the batch)" if Q.shape[0] > 1 else ""
                raise ConfigurationError(f"the configuration{where} does not close the platform (tips {res:.3g} apart, scaled, above "
                                         f"{CLOSURE_TOLERANCE:g}); give a pose or actuator values instead")

    def _tool(self, frame, tcp) -> ToolPoint | None:
        """Where the platform's results are reported: its reference frame (``frame`` None or
        that frame), or a frame fixed to the platform, with a tool point ``tcp`` in it; as one
        :class:`~stiffpin.request.ToolPoint` from the reference frame (None: its origin).
        """
        if frame is None or frame == self.reference_frame:
            return ToolPoint.of(tcp, reach=self.characteristic_length)
        if frame not in self.frame_names:
            raise NameNotFound("frame", frame, self.frame_names, where=self.path)
        model = self.model
        ref, other = model.frames[model.getFrameId(self.reference_frame)], model.frames[model.getFrameId(frame)]
        if other.parentJoint != ref.parentJoint:
            raise ConfigurationError(f"frame={frame!r}: a parallel robot's stiffness is its platform's; give the platform frame "
                                     f"{self.reference_frame!r} or a frame fixed to it, and a tool point with tcp= (--tcp); result.at_point() for any other point")
        offset = (ref.placement.inverse() * other.placement).homogeneous
        return ToolPoint(offset if tcp is None else offset @ ToolPoint.of(tcp).offset)

    def stiffness(self, q=None, *, pose=None, actuators=None, frame=None, axes: str = "world", method: str = "auto", reference=None, tcp=None) -> np.ndarray:
        """The platform's stiffness (eq. (5)) at a pose, actuator values, or closed q.

        Parameters
        ----------
        q, pose, actuators: where (one of them); pose: the platform frame's pose.
        frame: the platform's reference frame (default) or a frame fixed to the platform.
        tcp: a tool point fixed in ``frame`` (as for :meth:`stiffpin.model.Robot.stiffness`).
        axes, method, reference: as for :meth:`stiffpin.model.Robot.stiffness`.

        Returns
        -------
        array, shape (6, 6) [N/m, N/rad, N·m/m, N·m/rad], at the platform's reference point (or
        the tool point), world-aligned axes (or the platform's, the tool frame's, own with
        ``axes="local"``).
        """
        tool = self._tool(frame, tcp)
        axes = checked_axes(axes)
        if pose is not None and q is None and actuators is None:
            # A batch of one pose: the IK's Jacobians reused, legs stacked.
            T = pose_matrix(pose)
            return self.stiffness_many(poses=T[None], axes=axes, method=method, reference=reference, tcp=tool)[0]
        qv = self._resolve(q, pose, actuators, reference)
        return self.stiffness_many(qv[None], axes=axes, method=method, tcp=tool)[0]

    def stiffness_many(self, Q=None, *, poses=None, frame=None, axes: str = "world", method: str = "auto", reference=None, on_failure: str = "raise",
                       tcp=None) -> np.ndarray:
        """The platform's stiffness at a batch of closed configurations or of platform poses.

        Parameters
        ----------
        Q: array, shape (N, nq), closed configurations; or
        poses: array, shape (N, 6) (x, y, z, roll, pitch, yaw) or (N, 4, 4), solved by batched
            inverse kinematics in each leg's working mode: ``stiffness_many(poses=P)[i]`` equals
            ``stiffness(pose=P[i])`` whatever else is in P (docs/parallel.md).
        reference: the reference configuration (a mapping or a q, default :attr:`reference`).
        on_failure: ``"raise"`` on an unreachable pose or where the stiffness does not exist, or
            ``"nan"``: that matrix is NaN.
        frame, tcp, axes, method: as for :meth:`stiffness`.

        Returns
        -------
        array, shape (N, 6, 6).
        """
        axes = checked_axes(axes)
        on_failure = checked_on_failure(on_failure)
        tool = self._tool(frame, tcp)
        if (Q is None) == (poses is None):
            raise ConfigurationError("give Q (closed configurations) or poses=, not both")
        if poses is not None:
            poses = np.asarray(poses, dtype=float)
            if poses.ndim not in (2, 3) or poses.shape[1:] not in ((6,), (4, 4)):
                raise ConfigurationError(f"poses are an (N, 6) array of x y z roll pitch yaw or (N, 4, 4), got shape {poses.shape}")
            n = poses.shape[0]
        else:
            Q = self._check_batch(Q)
            n = Q.shape[0]
            self._check_closed(Q)
        K = np.empty((n, 6, 6))
        for start in range(0, n, CHUNK):
            part = slice(start, min(start + CHUNK, n))
            if poses is not None:
                K[part] = nan_where_refused(lambda T: self._stiffness_of_poses(T, reference, on_failure, axes, method, tool),
                                            pose_matrices(poses[part]), on_failure)
            else:
                K[part] = nan_where_refused(lambda Q: self._stiffness_of_closed(Q, axes, method, tool), Q[part], on_failure)
        return K

    def _stiffness_of_poses(self, T, reference, on_failure, axes, method, tool=None) -> np.ndarray:
        """One chunk of poses: IK, then the legs' stiffness from the IK's last Jacobians.

        Those are in the tips' axes, which at the closure are the platform's: eq. (5) sums the
        legs there and the sum is turned to world-aligned axes once.
        """
        Qc, ok, residual, parts = self._checked_ik(T, reference, on_failure)
        K = np.full((T.shape[0], 6, 6), np.nan)
        sel = np.nonzero(ok)[0]
        if sel.size:
            total = aggregation.platform_stiffness_from_ik(parts, sel if sel.size < T.shape[0] else None, method)
            if axes == "world" or tool is not None:
                total = reported(to_world_axes(total, T[sel, :3, :3]), T[sel], tool, axes)
            K[sel] = 0.5 * (total + np.swapaxes(total, 1, 2))
        return K

    def _stiffness_of_closed(self, Q, axes, method, tool=None) -> np.ndarray:
        """One chunk of closed configurations."""
        total = aggregation.platform_stiffness(self, Q, method)
        if axes == "local" or tool is not None:
            total = reported(total, assembly.platform_placements(self, self.spaces.compliant_from_user(Q)), tool, axes)
        return 0.5 * (total + np.swapaxes(total, 1, 2))

    def compliance(self, q=None, *, pose=None, actuators=None, frame=None, axes: str = "world", reference=None, tcp=None, method=None) -> np.ndarray:
        """The platform's compliance, shape (6, 6): the inverse of its stiffness, from the
        result's factored compliance. Raises SingularityError naming the free motions where the
        stiffness is singular, or the rigid twists of a leg whose springs leave one rigid.
        """
        refuse_given("the compliance", C_WHY, method=method)
        return np.asarray(self.analyze_compliance(q, pose=pose, actuators=actuators, frame=frame, axes=axes, reference=reference, tcp=tcp).compliance)

    def compliance_many(self, Q=None, *, poses=None, frame=None, axes: str = "world", reference=None, on_failure: str = "raise", tcp=None,
                        method=None) -> np.ndarray:
        """:meth:`compliance` at a batch of closed configurations ``Q`` (N, nq) or platform ``poses``;
        ``on_failure`` as for :meth:`stiffness_many`.
        """
        refuse_given("the compliance", C_WHY, method=method)
        on_failure = checked_on_failure(on_failure)
        if (Q is None) == (poses is None):
            raise ConfigurationError("give Q (configurations) or poses=, not both")
        items = [{"q": q} for q in self._check_batch(Q)] if Q is not None else [{"pose": p} for p in np.asarray(poses, float)]
        C = np.full((len(items), 6, 6), np.nan)
        for i, item in enumerate(items):
            try:
                C[i] = self.compliance(**item, frame=frame, axes=axes, reference=reference, tcp=tcp)
            except (KinematicsError, SingularityError):
                if on_failure == "raise":
                    raise
        return C

    def analyze_compliance(self, q=None, *, pose=None, actuators=None, frame=None, axes: str = "world", reference=None, tcp=None, wrench=None,
                           method=None):
        """:class:`stiffpin.analysis.ComplianceResult` of the platform (rank 6 wherever it exists);
        ``wrench`` as for :meth:`stiffpin.model.Robot.analyze_compliance`.
        """
        refuse_given("the compliance", C_WHY, method=method)
        from stiffpin.analysis import ComplianceResult

        result = self.analyze(q, pose=pose, actuators=actuators, frame=frame, axes=axes, reference=reference, tcp=tcp)
        compliance = ComplianceResult(compliance=result.compliance, rank=6, rigid_motions=np.zeros((6, 0)), frame=result.frame, axes=axes,
                                      characteristic_length=result.characteristic_length, placement=result.placement,
                                      configuration=result.configuration, tcp=result.extra.get("tcp"))
        return with_world_wrench(compliance, wrench)

    def analyze(self, q=None, *, pose=None, actuators=None, frame=None, axes: str = "world", method: str = "auto", wrench=None, reference=None, tcp=None):
        """The platform's stiffness and its analysis, with every leg's part.

        Parameters
        ----------
        frame, tcp: as for :meth:`stiffness`; the result is then at the tool point
            (:meth:`~stiffpin.analysis.StiffnessResult.at_tool`), ``wrench`` applied there.

        Returns
        -------
        :class:`stiffpin.analysis.StiffnessResult` whose ``legs`` holds a :class:`LegResult`
        per leg and whose ``extra["pose"]`` is the platform pose.
        """
        axes = checked_axes(axes)
        tool = self._tool(frame, tcp)
        qv = self._resolve(q, pose, actuators, reference)
        try:
            modes = self.ik.mode_names(self.spaces.compliant_from_user(qv[None]), self.reference_compliant(reference))[0]
        except SingularReferenceError:  # (a pose was refused already) no mode is defined from this reference
            modes = {leg.tip: "undefined" for leg in self.legs}
        K = np.zeros((6, 6))
        W, legs, used, conditions = [], [], set(), {}
        T = None
        for leg in self.legs:
            chain = leg.chain
            J_theta, J_q, Tl = chain.jacobians(qv[None], placements=True)
            K_leg, how = chain.stiffness_from_jacobians(J_theta, J_q, method)
            used.update(how)
            if T is None:
                T = Tl[0]
            Wl = chain_wrench_basis(J_theta[0], chain.C_theta, J_q[0], self.characteristic_length)
            W.append(Wl)
            conditions[leg.tip] = passive_condition(J_q[0], self.characteristic_length)
            K += K_leg[0]
            leg_rank = StiffnessResult.build(stiffness=K_leg[0], wrench_basis=Wl, frame=leg.tip, axes="world", method=str(how[0]),
                                             characteristic_length=self.characteristic_length, placement=Tl[0]).rank
            q_leg = {j: self._joint_value(qv, j) for j in leg.joints}
            legs.append(LegResult(leg.tip, q_leg, K_leg[0], leg_rank, modes[leg.tip]))
        K = 0.5 * (K + K.T)
        Wall = np.hstack(W) if W else np.zeros((6, 0))
        if axes == "local":
            B = axes_block(T[:3, :3])
            K, Wall = B.T @ K @ B, B.T @ Wall
            legs = [LegResult(lr.tip, lr.q, B.T @ lr.stiffness @ B, lr.rank, lr.mode) for lr in legs]
        xyz = T[:3, 3]
        rpy = matrix_to_rpy(T[:3, :3])
        result = StiffnessResult.build(
            stiffness=K, wrench_basis=Wall, frame=self.reference_frame, axes=axes, method="+".join(sorted(used)),
            characteristic_length=self.characteristic_length, placement=T, configuration=qv,
            legs=tuple(legs),
            # The worst leg's, and each leg's (see stiffpin.analysis.passive_condition).
            extra={"pose": [*xyz.tolist(), *rpy.tolist()], "platform": self.platform.name,
                   "passive_condition": max(conditions.values(), default=1.0), "leg_passive_condition": conditions},
        )
        if tool is not None:
            result = dataclasses.replace(result.at_tool(tool.offset), frame=frame or self.reference_frame)
        return with_world_wrench(result, wrench)

    def describe(self) -> dict:
        out = super().describe()
        out["platform"] = {"name": self.platform.name, "reference_frame": self.reference_frame,
                           "legs": [{"tip": leg.tip, "joints": list(leg.joints), "actuated": list(leg.actuated),
                                     "mode": self.working_modes.get(leg.tip, "reference")} for leg in self.legs]}
        return out

    # -- loaded mode (stiffpin.loaded) ----------------------------------------------------------

    def _equilibrium_batch(self, items, W, *, gravity, frame, reference, tcp, on_failure):
        """:meth:`equilibrium_many` of a parallel robot: :func:`stiffpin.loaded.parallel.equilibrium_batch`."""
        from stiffpin.loaded.parallel import equilibrium_batch

        return equilibrium_batch(self, items, W, gravity=gravity, frame=frame, reference=reference, tcp=tcp, on_failure=on_failure)

    def equilibrium(self, q=None, *, frame=None, tcp=None, axes=None, method=None, **kwargs):
        """The platform's equilibrium under a wrench and gravity: :func:`stiffpin.loaded.parallel.equilibrium`;
        ``frame`` (a frame fixed to the platform) and ``tcp`` as for :meth:`stiffness`.
        """
        from stiffpin.loaded import parallel

        refuse_given("the loaded equilibrium", EQ_WHY, axes=axes, method=method)
        tool = self._tool(frame, tcp)
        return parallel.equilibrium(self, q, tcp=None if tool is None else tool.offset, **kwargs)

    def critical_load(self, q=None, *, frame=None, tcp=None, axes=None, method=None, **kwargs):
        """The critical load of the platform's loading path, below the load as well as above it:
        :func:`stiffpin.loaded.parallel.critical`; arguments as for :meth:`equilibrium`.
        """
        from stiffpin.loaded import parallel

        refuse_given("the loaded equilibrium", EQ_WHY, axes=axes, method=method)
        tool = self._tool(frame, tcp)
        return parallel.critical(self, q, tcp=None if tool is None else tool.offset, **kwargs)

    def _compensated(self, targets, wrenches, *, configurations=None, gravity=False, reference=None, frame=None):
        """The platform's compensation: :func:`stiffpin.loaded.parallel_compensation.compensate_parallel`
        (``frame`` is folded into the tool point by :meth:`compensate`).
        """
        from stiffpin.loaded.parallel_compensation import compensate_parallel
        from stiffpin.loaded.serial import checked_wrenches
        from stiffpin.loaded.solve import checked_gravity

        if configurations is not None or targets is None:
            raise ConfigurationError("a parallel robot's compensation takes platform poses as targets")
        T = pose_matrices(np.asarray(targets, float))
        return compensate_parallel(self, T, checked_wrenches(wrenches, len(T)), checked_gravity(gravity), reference)

    def command_placements(self, commands: np.ndarray, frame: str | None = None) -> np.ndarray:
        """The unloaded platform frame's placements, shape (N, 4, 4), at actuator values (N, len(actuators))."""
        return np.array([self.forward_kinematics(dict(zip(self.actuators, map(float, c))))[0] for c in np.atleast_2d(commands)])

    # -- a map's chunk of poses (stiffpin.maps.chunk) -----------------------------------------

    def stiffness_and_passive_jacobians(self, poses, *, reference=None, method: str = "auto"):
        """One pass over a chunk of platform poses: the inverse kinematics, the platform's
        stiffness and every leg's passive-joint Jacobian, all from the IK's own Jacobians.

        The IK's acceptance is the closure check (every tip within ``IK_TOLERANCE`` of the pose),
        so no closure residual is computed again, and the legs' Jacobians are not recomputed: the
        chain-model Jacobians :meth:`stiffpin.ik.solver.IKSolver.solve` returns at each solution, in the tips' axes
        (the platform's at the closure), give eq. (5)'s sum and, turned to world-aligned axes
        with the pose's rotation, the passive columns whose null space each leg resists. The
        stiffness is the one :meth:`stiffness_many` returns for ``poses=``.

        Parameters
        ----------
        poses: array, shape (N, 6) (x, y, z, roll, pitch, yaw) [m, rad] or (N, 4, 4).
        reference: the reference configuration (default :attr:`reference`), as for
            :meth:`inverse_kinematics_many`.
        method: the stiffness method (default ``"auto"``).

        Returns
        -------
        Q: array, shape (N, nq), Pinocchio's q order (the IK's result, also where not ok).
        ok: array of bool, shape (N,): the pose was reached in every leg's working mode.
        K: array, shape (N, 6, 6) [N/m, N/rad, N·m/m, N·m/rad], world-aligned axes at the
            platform's reference point; NaN where not ok, and where a leg's stiffness does not
            exist (the method raised :class:`SingularityError` at that pose).
        J_q: tuple, one array per leg (``self.legs`` order) of shape (N, 6, n_q) [m, 1]: the
            leg's passive columns, world-aligned axes at the platform's reference point.
        """
        from stiffpin.exceptions import SingularityError

        T = pose_matrices(poses)
        n = T.shape[0]
        Qc, ok, _, parts = self._checked_ik(T, reference, "nan")
        K = np.full((n, 6, 6), np.nan)
        sel = np.nonzero(ok)[0]

        def platform(select):
            every = select.size == n  # no copy of the Jacobians where every pose was reached
            total = aggregation.platform_stiffness_from_ik(parts, None if every else select, method)
            total = to_world_axes(total, T[:, :3, :3] if every else T[select, :3, :3])
            return 0.5 * (total + np.swapaxes(total, 1, 2))

        if sel.size:
            try:
                K[sel] = platform(sel)
            except SingularityError:
                for i in sel:  # one pose without a stiffness must not sink the others
                    try:
                        K[i] = platform(np.array([i]))[0]
                    except SingularityError:
                        pass
        B = axes_block(T[:, :3, :3])  # the tips' axes (the platform's) to world-aligned
        J_q = [None] * len(self.legs)
        index = {leg.tip: k for k, leg in enumerate(self.legs)}
        for legs, J in parts:
            for g, leg in enumerate(legs):
                J_q[index[leg.tip]] = B @ J[g][:, :, leg.chain.q_cols]
        return self.spaces.user_from_compliant(Qc), ok, K, tuple(J_q)
