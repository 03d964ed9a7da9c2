"""Poses for serial robots: the inverse kinematics of an arm, solved as a parallel robot's leg.

A serial robot's chain to a frame is one chain of an :class:`~stiffpin.ik.solver.IKSolver`
(as a parallel robot's leg is): its annotated joints (sprung or passive) are the unknowns,
rigid joints stay at the reference configuration's values, and the solution is the one in the
arm's working mode (:mod:`stiffpin.ik.modes`: by default the mode of the
reference configuration, ``reference=`` or the robot's :attr:`~stiffpin.model.Robot.reference`;
``robot.working_modes = {endpoint: "-"}`` chooses another, e.g. the other elbow). A pose's result never depends on the batch it is
in nor on what was solved before.
"""

from __future__ import annotations

import numpy as np

from stiffpin.exceptions import ConfigurationError, KinematicsError
from stiffpin.ik.solver import IKSolver
from stiffpin.ik.status import LIMITS, OTHER_MODE
from stiffpin.parallel.legs import Leg
from stiffpin.request import checked_on_failure
from stiffpin.spatial import pose_matrices


def arm_leg(robot, frame: str) -> Leg:
    """The chain from the base to ``frame`` as a :class:`~stiffpin.parallel.legs.Leg` (its tip)."""
    chain = robot.chain(frame)
    annotations = robot.annotations
    sprung = {s.name for s in annotations.joint_springs}
    annotated = sprung | {p.name for p in annotations.passive_joints}
    ik_joints = tuple(j for j in chain.moving_joints if j in annotated)
    cmodel = robot.compliant_model
    cols = {"v": [], "q": [], "ik_v": [], "ik_q": []}
    for joint in ik_joints:
        j = cmodel.joints[cmodel.getJointId(joint)]
        if j.nq != 1 or j.nv != 1:
            raise ConfigurationError(f"{robot.path}: joint {joint!r} is not a 1-dof revolute or prismatic joint; a pose (pose=, --pose) needs such joints")
        jm = chain.model.joints[chain.model.getJointId(joint)]
        cols["v"].append(j.idx_v)
        cols["q"].append(j.idx_q)
        cols["ik_v"].append(jm.idx_v)
        cols["ik_q"].append(jm.idx_q)
    if not ik_joints:
        raise ConfigurationError(f"{robot.path}: no sprung or passive joint moves frame {frame!r}; a pose cannot be solved")
    arrays = {k: np.array(v, dtype=int) for k, v in cols.items()}
    return Leg(frame, chain, chain.moving_joints, tuple(j for j in ik_joints if j in sprung), arrays["v"], arrays["q"],
               arrays["ik_v"], arrays["ik_q"], chain.frame_id, ik_joints, None)


class ArmIK:
    """The inverse kinematics of a serial robot's chain to one frame.

    Parameters
    ----------
    robot: the :class:`~stiffpin.model.Robot`; frame: the chain's frame (its endpoint).
    """

    def __init__(self, robot, frame: str):
        self.robot, self.frame = robot, frame
        self.leg = arm_leg(robot, frame)
        modes = robot.working_modes
        #: The chain's solver (its caches; its state).
        self.ik = IKSolver((self.leg,), {frame: modes[frame]} if frame in modes else {}, label="arm", warm_starts=False)

    def solve(self, poses, reference=None, on_failure: str = "raise"):
        """User configurations, shape (N, nq), that put the frame at each pose; ok (N,); the residual (N,).

        ``reference``: the reference configuration (a mapping or a q; default the robot's).
        ``on_failure``: ``"raise"``, or ``"nan"``: the rows not reached are NaN and ``ok`` False there.
        """
        on_failure = checked_on_failure(on_failure)
        T = pose_matrices(poses)
        robot = self.robot
        ref = robot.reference_compliant(reference)
        solution = self.ik.solve(T, ref)
        Qc, ok, residual, failed_residual, failed_status = solution.Qc, solution.ok, solution.residual, solution.failed_residual, solution.failed_status
        if on_failure == "raise" and not ok.all():
            i = int(np.flatnonzero(~ok)[0])
            where = f" (pose {i} of the batch)" if T.shape[0] > 1 else ""
            xyz = ", ".join(f"{x:.4g}" for x in T[i, :3, 3])
            wanted = robot.working_modes.get(self.frame) or "reference"
            why = {OTHER_MODE: f"not in the arm's working mode {wanted!r} (docs/parallel.md: choose another with working_modes or --mode)",
                   LIMITS: "outside the joint limits"}.get(int(failed_status[i]), f"no convergence (residual {failed_residual[i]:.3g})")
            raise KinematicsError(f"frame {self.frame!r} cannot reach the pose at ({xyz}){where}: {why}", leg=self.frame,
                                  residual=float(failed_residual[i]))
        Q = robot.spaces.user_from_compliant(Qc)
        Q[~ok] = np.nan  # on_failure="nan": no configuration where the pose was not reached
        return Q, ok, residual

    def mode(self, q, reference=None) -> str:
        """The arm's working mode (text) at a user configuration ``q``, read from ``reference``."""
        robot = self.robot
        ref = robot.reference_compliant(reference)
        return self.ik.mode_names(robot.spaces.compliant_from_user(np.asarray(q, float)[None]), ref)[0][self.frame]
