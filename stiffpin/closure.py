"""Parallel robots: the closure of legs at a platform, leg kinematics and aggregation.

Section III of the reference paper. A parallel robot is written as a URDF tree whose legs each
branch from the base and end in a tip link; the ``<platform>`` annotation names the tips. When
the closure holds every tip frame coincides with the platform's reference frame, so each leg's
stiffness K_C^(i), computed as a serial chain with passive joints at its tip, is already at the
platform's reference point; eq. (5) sums them and eq. (6) moves the sum to any other point.

Inverse kinematics (platform pose -> joints) is a damped Gauss-Newton on each leg's SE(3) error,
batched over poses with Pinocchio called in a tight loop, and warm-started along the batch: the
batch is cut into contiguous runs ("lanes") solved side by side, each pose seeded with the
solution of the pose before it in its run.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stiffpin import stiffness as sm
from stiffpin.analysis import StiffnessResult, chain_wrench_basis
from stiffpin.annotations import AnnotationError, transform_from_xyz_rpy
from stiffpin.exceptions import ConfigurationError, KinematicsError, NameNotFound
from stiffpin.model import AXES, Robot, to_local_axes

#: Convergence of the kinematics: position [m, relative to the characteristic length] and
#: orientation [rad] residuals.
IK_TOLERANCE = 1e-13
IK_MAX_ITERATIONS = 60
#: Lanes of the warm-started batch: poses solved side by side.
IK_LANES = 256


def pose_matrix(pose) -> np.ndarray:
    """A 4x4 homogeneous transform from (x, y, z, roll, pitch, yaw) [m, rad] or a 4x4 array.

    Roll, pitch, yaw follow URDF: R = Rz(yaw) Ry(pitch) Rx(roll).
    """
    arr = np.asarray(pose, dtype=float)
    if arr.shape == (4, 4):
        if not np.all(np.isfinite(arr)):
            raise ConfigurationError("the pose holds a non-finite value")
        R = arr[:3, :3]
        if not np.allclose(R @ R.T, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0 or not np.allclose(arr[3], [0, 0, 0, 1]):
            raise ConfigurationError("a 4x4 pose must be a rigid transform (orthonormal rotation, last row 0 0 0 1)")
        return arr.copy()
    if arr.shape == (6,):
        if not np.all(np.isfinite(arr)):
            raise ConfigurationError("the pose holds a non-finite value")
        return transform_from_xyz_rpy(arr[:3], arr[3:])
    raise ConfigurationError(f"a pose is x y z roll pitch yaw [m, rad] or a 4x4 matrix, got shape {arr.shape}")


def pose_matrices(poses) -> np.ndarray:
    """Batch version of :func:`pose_matrix`: (N, 6) or (N, 4, 4) -> (N, 4, 4)."""
    arr = np.asarray(poses, dtype=float)
    if arr.ndim == 2 and arr.shape[1] == 6:
        if not np.all(np.isfinite(arr)):
            raise ConfigurationError("poses hold a non-finite value")
        r, p, y = arr[:, 3], arr[:, 4], arr[:, 5]
        cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
        T = np.zeros((arr.shape[0], 4, 4))
        T[:, 0, 0], T[:, 0, 1], T[:, 0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
        T[:, 1, 0], T[:, 1, 1], T[:, 1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
        T[:, 2, 0], T[:, 2, 1], T[:, 2, 2] = -sp, cp * sr, cp * cr
        T[:, :3, 3] = arr[:, :3]
        T[:, 3, 3] = 1.0
        return T
    if arr.ndim == 3 and arr.shape[1:] == (4, 4):
        return np.stack([pose_matrix(a) for a in arr]) if arr.shape[0] < 64 else _check_rigid(arr)
    raise ConfigurationError(f"poses are an (N, 6) array of x y z roll pitch yaw or (N, 4, 4), got shape {arr.shape}")


def _check_rigid(T: np.ndarray) -> np.ndarray:
    R = T[:, :3, :3]
    if not np.all(np.isfinite(T)) or not np.allclose(R @ np.swapaxes(R, 1, 2), np.eye(3), atol=1e-9) or np.any(np.linalg.det(R) < 0):
        raise ConfigurationError("every 4x4 pose must be a rigid transform")
    return T.copy()


def log3(R: np.ndarray) -> np.ndarray:
    """Rotation vector of rotation matrices, shape (..., 3, 3) -> (..., 3) [rad], batched."""
    vee = np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], axis=-1)
    cos = np.clip((np.einsum("...ii->...", R) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos)
    sin = np.sqrt(np.maximum(1.0 - cos * cos, 0.0))
    small = angle < 1e-6
    factor = np.where(small, 0.5 + angle**2 / 12.0, angle / (2.0 * np.where(small, 1.0, sin)))
    out = factor[..., None] * vee
    near_pi = angle > np.pi - 1e-4
    if np.any(near_pi):
        for idx in zip(*np.nonzero(near_pi)):
            out[idx] = pin.log3(R[idx])
    return out


@dataclass(frozen=True)
class Leg:
    """One leg of a parallel robot: its chain to the tip and the joints it moves."""

    tip: str
    chain: object
    joints: tuple[str, ...]
    actuated: tuple[str, ...]
    v_cols: np.ndarray  # the leg's joint columns in the compliant model's velocity
    q_cols: np.ndarray  # their entries in the compliant configuration vector (1-dof joints)


@dataclass(frozen=True)
class LegResult:
    """One leg at a configuration.

    q: {joint name: value [rad or m]} for the leg's joints.
    stiffness: array, shape (6, 6), the leg's K_C^(i) at the platform reference point (its tip).
    rank: its rank (a Gough leg: 1, along the leg).
    """

    tip: str
    q: dict
    stiffness: np.ndarray
    rank: int

    def __post_init__(self):
        stiffness = np.array(self.stiffness, dtype=float)
        stiffness.setflags(write=False)
        object.__setattr__(self, "stiffness", stiffness)

    def as_dict(self) -> dict:
        return {"tip": self.tip, "q": self.q, "stiffness": np.asarray(self.stiffness).tolist(), "rank": self.rank}


class ParallelRobot(Robot):
    """A parallel robot: legs from the base closing at a platform.

    The platform's reference frame is the tip frame of the first leg; with the closure holding,
    every tip coincides with it. Configurations come from a platform pose (inverse kinematics),
    from actuator values (direct kinematics) or as a full q that satisfies the closure.
    """

    def __init__(self, path, tree, annotations, characteristic_length=None):
        super().__init__(path, tree, annotations, characteristic_length)
        platform = annotations.platform
        self.platform = platform
        cmodel = self.compliant_model
        sprung = {s.name for s in annotations.joint_springs}
        legs, owner, spring_owner = [], {}, {}
        for tip in platform.legs:
            chain = self.chain(tip)
            for joint in chain.moving_joints:
                if joint in owner:
                    raise AnnotationError(annotations.source, f'<leg tip="{tip}">', platform.line,
                                          f"shares moving joint {joint!r} with leg {owner[joint]!r}; legs must branch from the base with joints of their own")
                owner[joint] = tip
            # A spring on a link two legs share would be counted once per leg by eq. (5).
            for spring in chain.springs:
                if spring in spring_owner:
                    raise AnnotationError(annotations.source, f'<leg tip="{tip}">', platform.line,
                                          f"shares spring {spring!r} with leg {spring_owner[spring]!r}; put each spring on a link of one leg only")
                spring_owner[spring] = tip
            v_cols, q_cols = [], []
            for joint in chain.moving_joints:
                j = cmodel.joints[cmodel.getJointId(joint)]
                if j.nq != 1 or j.nv != 1:
                    raise AnnotationError(annotations.source, f'<leg tip="{tip}">', platform.line,
                                          f"joint {joint!r} is not a 1-dof revolute or prismatic joint; legs need such joints for their kinematics")
                v_cols.append(j.idx_v)
                q_cols.append(j.idx_q)
            legs.append(Leg(tip, chain, chain.moving_joints, tuple(j for j in chain.moving_joints if j in sprung), np.array(v_cols), np.array(q_cols)))
        self.legs = tuple(legs)
        self.reference_frame = platform.legs[0]
        if self.endpoint is None:
            self.endpoint = self.reference_frame
        lower, upper = cmodel.lowerPositionLimit, cmodel.upperPositionLimit
        self._limited = np.isfinite(lower) & np.isfinite(upper) & (upper > lower)
        self._lower, self._upper = lower, upper
        self._last_solution = None

    def chain_frames(self) -> tuple[str, ...]:
        return tuple(self.platform.legs)

    @property
    def characteristic_length(self) -> float:
        return float(np.mean([leg.chain.characteristic_length for leg in self.legs]))

    @property
    def actuators(self) -> tuple[str, ...]:
        """The actuated joints: the legs' sprung joints."""
        return tuple(j for leg in self.legs for j in leg.actuated)

    # -- kinematics ---------------------------------------------------------------------------

    def _seed_compliant(self, seed) -> np.ndarray:
        if seed is None:
            if self._last_solution is not None:
                return self._last_solution.copy()
            return self._q_template.copy()
        return self._compliant_q(self.configuration(seed)[None])[0]

    def inverse_kinematics_many(self, poses, *, seed=None, on_failure: str = "raise", _jacobians: bool = False):
        """Joint configurations that put the platform at each pose.

        Parameters
        ----------
        poses: array, shape (N, 6) (x, y, z, roll, pitch, yaw) [m, rad] or (N, 4, 4).
        seed: a configuration to start from (default: the last solution, else zeros).
        on_failure: ``"raise"`` a :class:`KinematicsError` naming the leg, or ``"mask"``: return
            the failures in ``ok``.

        Returns
        -------
        Q: array, shape (N, nq), Pinocchio's q order; ok: array of bool, shape (N,);
        residual: array, shape (N,), the worst leg's final error.
        """
        T = pose_matrices(poses)
        Qc, ok, residual, failed_leg, J = self._solve_ik(T, self._seed_compliant(seed))
        if on_failure == "raise" and not ok.all():
            i = int(np.nonzero(~ok)[0][0])
            raise self._ik_error(T[i], failed_leg[i], residual[i], Qc[i], len(T) > 1, i)
        if ok.any():
            self._last_solution = Qc[np.nonzero(ok)[0][-1]].copy()
        Q = self._user_q(Qc)
        if _jacobians:
            return Q, ok, residual, Qc, J
        return Q, ok, residual

    def inverse_kinematics(self, pose, *, seed=None) -> np.ndarray:
        """The joint configuration, shape (nq,), that puts the platform at ``pose``."""
        return self.inverse_kinematics_many(pose_matrix(pose)[None], seed=seed)[0][0]

    def _user_q(self, Qc: np.ndarray) -> np.ndarray:
        Q = np.zeros((Qc.shape[0], self.nq))
        Q[:, self._q_src] = Qc[:, self._q_dst]
        return Q

    def _ik_error(self, T, leg_index, residual, qc, batch, i) -> KinematicsError:
        where = f" (pose {i} of the batch)" if batch else ""
        xyz = ", ".join(f"{x:.4g}" for x in T[:3, 3])
        if leg_index < 0:
            leg_index = 0
        leg = self.legs[leg_index]
        outside = [j for j in leg.joints if not self._within_limits_one(qc, j)]
        if outside and residual <= IK_TOLERANCE * 10:
            j = outside[0]
            idx = self.compliant_model.joints[self.compliant_model.getJointId(j)].idx_q
            msg = (f"leg {leg.tip!r} cannot reach the platform pose at ({xyz}){where}: joint {j!r} would be at {qc[idx]:.4g}, "
                   f"outside its limits [{self._lower[idx]:.4g}, {self._upper[idx]:.4g}]")
        else:
            msg = f"leg {leg.tip!r} did not reach the platform pose at ({xyz}){where}: residual {residual:.3g} after {IK_MAX_ITERATIONS} iterations; the pose is out of reach or the seed is too far"
        return KinematicsError(msg, leg=leg.tip, residual=float(residual))

    def _within_limits_one(self, qc, joint) -> bool:
        idx = self.compliant_model.joints[self.compliant_model.getJointId(joint)].idx_q
        if not self._limited[idx]:
            return True
        return self._lower[idx] - 1e-9 <= qc[idx] <= self._upper[idx] + 1e-9

    def _solve_ik(self, T: np.ndarray, seed: np.ndarray):
        """Warm-started batched IK on the compliant model (springs at rest).

        Returns Qc (N, nq_c), ok (N,), residual (N,), failed leg index (N,), and the leg
        Jacobians at the solution, a list per leg of (N, 6, nv_c) arrays (for reuse by the
        stiffness, since the last iterate's Jacobian is the solution's).
        """
        n = T.shape[0]
        cmodel = self.compliant_model
        Qc = np.empty((n, cmodel.nq))
        J_out = [np.empty((n, 6, cmodel.nv)) for _ in self.legs]
        ok = np.zeros(n, bool)
        residual = np.zeros(n)
        failed_leg = np.full(n, -1)
        lanes = min(IK_LANES, n)
        run = -(-n // lanes)
        starts = np.arange(lanes) * run
        current = np.broadcast_to(seed, (lanes, cmodel.nq)).copy()
        for t in range(run):
            idx = starts + t
            active = idx < n
            idx = idx[active]
            q, res, leg_fail, good, Js = self._newton(T[idx], current[active])
            Qc[idx], residual[idx], failed_leg[idx], ok[idx] = q, res, leg_fail, good
            for k in range(len(self.legs)):
                J_out[k][idx] = Js[k]
            # Warm start: a lane continues from its last good solution.
            lane_good = np.zeros(lanes, bool)
            lane_good[np.nonzero(active)[0][good]] = True
            current[lane_good] = Qc[starts[lane_good] + t]
        return Qc, ok, residual, failed_leg, J_out

    def _newton(self, T: np.ndarray, q0: np.ndarray):
        """Damped Gauss-Newton for every leg of a set of poses, batched over poses."""
        cmodel, data = self.compliant_model, self._compliant_data()
        m = T.shape[0]
        q = q0.copy()
        scale = sm.scaling(self.characteristic_length)
        lwa = pin.LOCAL_WORLD_ALIGNED
        frame_jacobian = pin.computeFrameJacobian
        Js = [np.empty((m, 6, cmodel.nv)) for _ in self.legs]
        residual = np.zeros(m)
        leg_fail = np.full(m, -1)
        good = np.ones(m, bool)
        for k, leg in enumerate(self.legs):
            fid = leg.chain.frame_id
            todo = np.arange(m)
            J = Js[k]
            P = np.empty((m, 3))
            R = np.empty((m, 3, 3))
            err_norm = np.full(m, np.inf)
            for _iteration in range(IK_MAX_ITERATIONS + 1):
                for i in todo:
                    J[i] = frame_jacobian(cmodel, data, q[i], fid, lwa)
                    oMf = data.oMf[fid]
                    P[i] = oMf.translation
                    R[i] = oMf.rotation
                e = np.empty((todo.size, 6))
                e[:, :3] = T[todo, :3, 3] - P[todo]
                e[:, 3:] = log3(T[todo, :3, :3] @ np.swapaxes(R[todo], 1, 2))
                e_scaled = e / scale
                err_norm[todo] = np.linalg.norm(e_scaled, axis=1)
                still = err_norm[todo] > IK_TOLERANCE
                if not still.any() or _iteration == IK_MAX_ITERATIONS:
                    break
                todo, e_scaled = todo[still], e_scaled[still]
                A = J[todo][:, :, leg.v_cols] / scale[:, None]
                # Damped least squares; the damping fades as the error does.
                lam = 1e-6 + 1e-3 * np.minimum(err_norm[todo], 1.0)
                H = np.swapaxes(A, 1, 2) @ A + (lam**2)[:, None, None] * np.eye(A.shape[2])
                dq = np.linalg.solve(H, (np.swapaxes(A, 1, 2) @ e_scaled[:, :, None]))[:, :, 0]
                # Limit the step so a far seed does not throw the leg around [rad or m/l].
                big = np.abs(dq).max(axis=1)
                dq *= np.minimum(1.0, 0.5 / np.maximum(big, 1e-300))[:, None]
                q[np.ix_(todo, leg.q_cols)] += dq
            failed = err_norm > IK_TOLERANCE
            within = np.ones(m, bool)
            lim = self._limited[leg.q_cols]
            if lim.any():
                cols = leg.q_cols[lim]
                within = np.all((q[:, cols] >= self._lower[cols] - 1e-9) & (q[:, cols] <= self._upper[cols] + 1e-9), axis=1)
            bad = (failed | ~within) & good
            leg_fail[bad] = k
            residual = np.maximum(residual, np.where(np.isfinite(err_norm), err_norm, np.inf))
            good &= ~failed & within
        return q, residual, leg_fail, good, Js

    def forward_kinematics(self, actuators: Mapping[str, float], *, seed=None):
        """The platform pose for given actuator values (the direct kinematics).

        Solves the closure, every leg's tip at one platform pose, for the platform pose and the
        legs' other joints by damped Gauss-Newton.

        Parameters
        ----------
        actuators: {actuated joint name: value [rad or m]}; every actuator must be given.
        seed: a configuration to start from (default: the last solution, else zeros).

        Returns
        -------
        pose: array, shape (4, 4), the platform frame in the world; q: array, shape (nq,).
        """
        act = set(self.actuators)
        for name in actuators:
            if name not in act:
                raise NameNotFound("actuator", name, act, where=self.path)
        missing = act - set(actuators)
        if missing:
            raise ConfigurationError(f"give every actuator; missing: {', '.join(sorted(missing))}")
        cmodel, data = self.compliant_model, self._compliant_data()
        q = self._seed_compliant(seed)
        for name, value in actuators.items():
            value = float(value)
            if not np.isfinite(value):
                raise ConfigurationError(f"actuator {name!r}: value is not finite")
            q[cmodel.joints[cmodel.getJointId(name)].idx_q] = value
        scale = sm.scaling(self.characteristic_length)
        free = [[c for c, j in zip(leg.q_cols, leg.joints) if j not in act] for leg in self.legs]
        free_v = [[c for c, j in zip(leg.v_cols, leg.joints) if j not in act] for leg in self.legs]
        n_unknown = 6 + sum(len(f) for f in free)
        fid0 = self.legs[0].chain.frame_id
        pin.framesForwardKinematics(cmodel, data, q)
        pose = data.oMf[fid0].homogeneous.copy()
        err_norm = np.inf
        for _ in range(IK_MAX_ITERATIONS * 2):
            residual_rows, jac_rows = [], []
            col = 6
            for k, leg in enumerate(self.legs):
                J = pin.computeFrameJacobian(cmodel, data, q, leg.chain.frame_id, pin.LOCAL_WORLD_ALIGNED)
                oMf = data.oMf[leg.chain.frame_id]
                e = np.concatenate([pose[:3, 3] - oMf.translation, log3(pose[:3, :3] @ oMf.rotation.T)]) / scale
                rows = np.zeros((6, n_unknown))
                rows[:, :6] = -np.eye(6)  # a platform twist (scaled) moves the target
                rows[:, col : col + len(free[k])] = J[:, free_v[k]] / scale[:, None]
                col += len(free[k])
                residual_rows.append(e)
                jac_rows.append(rows)
            e = np.concatenate(residual_rows)
            A = np.vstack(jac_rows)
            err_norm = float(np.linalg.norm(e))
            if err_norm < IK_TOLERANCE * np.sqrt(len(self.legs)):
                break
            step, *_ = np.linalg.lstsq(A, e, rcond=None)
            big = np.abs(step).max()
            step *= min(1.0, 0.5 / max(big, 1e-300))
            # Platform update: a twist (scaled linear, angular) in world-aligned axes.
            v, w = step[:3] * scale[:3], step[3:6]
            pose[:3, 3] += v
            pose[:3, :3] = pin.exp3(w) @ pose[:3, :3]
            col = 6
            for k in range(len(self.legs)):
                q[free[k]] += step[col : col + len(free[k])]
                col += len(free[k])
        else:
            raise KinematicsError(f"direct kinematics did not converge (residual {err_norm:.3g}); the actuator values may not assemble the robot", residual=err_norm)
        for leg in self.legs:
            for j in leg.joints:
                if not self._within_limits_one(q, j):
                    raise KinematicsError(f"the actuator values assemble leg {leg.tip!r} with joint {j!r} outside its limits", leg=leg.tip)
        self._last_solution = q.copy()
        return pose, self._user_q(q[None])[0]

    def closure_residual(self, q) -> float:
        """Largest distance between the legs' tips and the first tip [scaled m, rad]."""
        cmodel, data = self.compliant_model, self._compliant_data()
        qc = self._compliant_q(self.configuration(q)[None])[0]
        pin.framesForwardKinematics(cmodel, data, qc)
        ref = data.oMf[self.legs[0].chain.frame_id]
        scale = sm.scaling(self.characteristic_length)
        worst = 0.0
        for leg in self.legs[1:]:
            err = pin.log6(ref.actInv(data.oMf[leg.chain.frame_id])).vector / scale
            worst = max(worst, float(np.linalg.norm(err)))
        return worst

    # -- stiffness ----------------------------------------------------------------------------

    def _resolve(self, q=None, pose=None, actuators=None, seed=None):
        given = sum(x is not None for x in (q, pose, actuators))
        if given > 1:
            raise ConfigurationError("give one of q, pose or actuators")
        if pose is not None:
            return self.inverse_kinematics(pose, seed=seed)
        if actuators is not None:
            return self.forward_kinematics(actuators, seed=seed)[1]
        qv = self.configuration(q)
        if q is not None:
            res = self.closure_residual(qv)
            if res > 1e-8:
                raise ConfigurationError(f"the configuration does not close the platform (tips {res:.3g} apart, scaled); give a pose or actuator values instead")
        elif self.closure_residual(qv) > 1e-8:
            raise ConfigurationError("a parallel robot needs a platform pose (pose=, --pose) or actuator values (actuators=, --actuators)")
        return qv

    def stiffness(self, q=None, *, pose=None, actuators=None, frame=None, axes: str = "world", method: str = "auto", seed=None) -> np.ndarray:
        """The platform's stiffness (eq. (5)) at a pose, actuator values, or closed q.

        Returns
        -------
        array, shape (6, 6) [N/m, N/rad, N·m/m, N·m/rad], at the platform's reference point,
        world-aligned axes (or the platform's own with ``axes="local"``).
        """
        if frame is not None and frame != self.reference_frame:
            raise ConfigurationError(f"a parallel robot's stiffness is at its platform frame {self.reference_frame!r}; use result.at_point() for another point")
        qv = self._resolve(q, pose, actuators, seed)
        return self.stiffness_many(qv[None], axes=axes, method=method)[0]

    def stiffness_many(self, Q=None, *, poses=None, frame=None, axes: str = "world", method: str = "auto", seed=None, on_failure: str = "raise") -> np.ndarray:
        """The platform's stiffness at a batch of closed configurations or of platform poses.

        Parameters
        ----------
        Q: array, shape (N, nq), closed configurations; or
        poses: array, shape (N, 6) (x, y, z, roll, pitch, yaw) or (N, 4, 4), solved by
            warm-started batched inverse kinematics.
        on_failure: ``"raise"`` on an unreachable pose, or ``"nan"``: its matrix is NaN.

        Returns
        -------
        array, shape (N, 6, 6).
        """
        if axes not in AXES:
            raise ConfigurationError(f"axes={axes!r}; choose 'world' or 'local'")
        if (Q is None) == (poses is None):
            raise ConfigurationError("give Q (closed configurations) or poses=, not both")
        if poses is not None:
            _, ok, _, Qc, Js = self.inverse_kinematics_many(poses, seed=seed, on_failure="mask" if on_failure == "nan" else "raise", _jacobians=True)
        else:
            Q = self._check_batch(Q)
            Qc = self._compliant_q(Q)
            ok = np.ones(Q.shape[0], bool)
            Js = None
        K = np.zeros((Qc.shape[0], 6, 6))
        sel = np.nonzero(ok)[0]
        for k, leg in enumerate(self.legs):
            chain = leg.chain
            if Js is None:
                J_theta, J_q = chain.jacobians(Qc[sel])
            else:
                J = Js[k][sel]
                J_theta, J_q = J[:, :, chain.theta_cols], J[:, :, chain.q_cols]
            K[sel] += chain.stiffness_from_jacobians(J_theta, J_q, method)[0]  # eq. (5), tips at the reference point
        K[sel] = 0.5 * (K[sel] + np.swapaxes(K[sel], 1, 2))
        K[~ok] = np.nan
        if axes == "local":
            R = self._platform_rotations(Qc[sel])
            K[sel] = to_local_axes(K[sel], R)
        return K

    def _platform_rotations(self, Qc: np.ndarray) -> np.ndarray:
        cmodel, data = self.compliant_model, self._compliant_data()
        fid = self.legs[0].chain.frame_id
        R = np.empty((Qc.shape[0], 3, 3))
        for i, qc in enumerate(Qc):
            pin.framesForwardKinematics(cmodel, data, qc)
            R[i] = data.oMf[fid].rotation
        return R

    def analyze(self, q=None, *, pose=None, actuators=None, frame=None, axes: str = "world", method: str = "auto", wrench=None, seed=None):
        """The platform's stiffness and its analysis, with every leg's part.

        Returns
        -------
        :class:`stiffpin.analysis.StiffnessResult` whose ``legs`` holds a :class:`LegResult`
        per leg and whose ``extra["pose"]`` is the platform pose.
        """
        if axes not in AXES:
            raise ConfigurationError(f"axes={axes!r}; choose 'world' or 'local'")
        if frame is not None and frame != self.reference_frame:
            raise ConfigurationError(f"a parallel robot's stiffness is at its platform frame {self.reference_frame!r}; use result.at_point() for another point")
        qv = self._resolve(q, pose, actuators, seed)
        Qc = self._compliant_q(qv[None])
        K = np.zeros((6, 6))
        W, legs, used = [], [], set()
        T = None
        for leg in self.legs:
            chain = leg.chain
            J_theta, J_q, Tl = chain.jacobians(Qc, placements=True)
            K_leg, how = chain.stiffness_from_jacobians(J_theta, J_q, method)
            used.update(how)
            if T is None:
                T = Tl[0]
            Wl = chain_wrench_basis(J_theta[0], chain.C_theta, J_q[0], self.characteristic_length)
            W.append(Wl)
            K += K_leg[0]
            leg_rank = StiffnessResult.build(stiffness=K_leg[0], wrench_basis=Wl, frame=leg.tip, axes="world", method=str(how[0]),
                                             characteristic_length=self.characteristic_length, placement=Tl[0]).rank
            q_leg = {j: float(qv[self.model.joints[self.model.getJointId(j)].idx_q]) for j in leg.joints}
            legs.append(LegResult(leg.tip, q_leg, K_leg[0], leg_rank))
        K = 0.5 * (K + K.T)
        Wall = np.hstack(W) if W else np.zeros((6, 0))
        if axes == "local":
            from stiffpin.model import _axes_block

            B = _axes_block(T[:3, :3])
            K, Wall = B.T @ K @ B, B.T @ Wall
            legs = [LegResult(lr.tip, lr.q, B.T @ lr.stiffness @ B, lr.rank) for lr in legs]
        xyz = T[:3, 3]
        rpy = np.asarray(pin.rpy.matrixToRpy(T[:3, :3]))
        return StiffnessResult.build(
            stiffness=K, wrench_basis=Wall, frame=self.reference_frame, axes=axes, method="+".join(sorted(used)),
            characteristic_length=self.characteristic_length, placement=T, configuration=qv, wrench=wrench,
            legs=tuple(legs), extra={"pose": [*xyz.tolist(), *rpy.tolist()], "platform": self.platform.name},
        )

    def describe(self) -> dict:
        out = super().describe()
        out["platform"] = {"name": self.platform.name, "reference_frame": self.reference_frame,
                           "legs": [{"tip": leg.tip, "joints": list(leg.joints), "actuated": list(leg.actuated)} for leg in self.legs]}
        return out
