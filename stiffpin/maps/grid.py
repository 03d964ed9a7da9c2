"""The grid of a map: its axes and, per grid point, the robot's input.

A serial robot's grid coordinates are joint names (values [rad] or [m]); a parallel robot's are
the platform pose coordinates ``x, y, z`` [m] and ``roll, pitch, yaw`` [rad] (URDF convention).
Coordinates neither on the grid nor fixed are at zero (joints) or at the home pose, the pose the
platform (a serial robot's endpoint) takes at the reference configuration (poses).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from stiffpin.exceptions import ConfigurationError, NameNotFound
from stiffpin.spatial import POSE_COORDINATES, pose_to_coordinates


@dataclass(frozen=True, eq=False)  # arrays inside: compare with numpy, not ==
class GridAxis:
    """One axis of the grid.

    name: a joint name (serial robot) or a pose coordinate (parallel robot).
    values: array, shape (steps,), the coordinate's values [unit].
    unit: ``"m"`` or ``"rad"``.
    """

    name: str
    values: np.ndarray
    unit: str = ""

    @property
    def label(self) -> str:
        return f"{self.name} [{self.unit}]" if self.unit else self.name


def joint_unit(robot, name: str) -> str:
    """``"m"`` for a prismatic joint, else ``"rad"``."""
    kind = robot.model.joints[robot.model.getJointId(name)].shortname().replace("JointModel", "")
    return "m" if kind.startswith("P") else "rad"


def home_pose(robot, reference=None) -> np.ndarray:
    """The platform pose (x, y, z, roll, pitch, yaw) [m, rad] of a parallel robot at its
    reference configuration (a serial robot's: its endpoint's); ``reference``: another (a mapping
    or a q), default the robot's :attr:`~stiffpin.model.Robot.reference`.
    """
    import pinocchio as pin

    data = robot.compliant_model.createData()
    pin.framesForwardKinematics(robot.compliant_model, data, robot.reference_compliant(reference))
    T = data.oMf[robot.compliant_model.getFrameId(robot.stiffness_frame)]
    pose = pose_to_coordinates(T.homogeneous)
    return np.where(np.abs(pose) < 1e-12, 0.0, pose)  # round-off of the assembly, not an offset


def _axes(robot, grid, fixed) -> tuple[GridAxis, ...]:
    """The grid's axes, checked against the robot's coordinates and ``fixed``."""
    if isinstance(grid, Mapping):
        items = list(grid.items())
    else:
        items = [(a.name, a.values) if isinstance(a, GridAxis) else tuple(a) for a in grid]
    if not items:
        raise ConfigurationError("a map needs at least one grid axis (--grid NAME=START:STOP:STEPS)")
    parallel = by_pose(robot, [str(n) for n, _ in items], fixed)
    valid = POSE_COORDINATES if parallel else robot.joint_names
    kind = "pose coordinate" if parallel else "joint"
    names = [str(n) for n, _ in items]
    for n in [*names, *fixed]:
        if n not in valid:
            raise NameNotFound(kind, n, valid, where=robot.path)
    for n in set(names):
        if names.count(n) > 1:
            raise ConfigurationError(f"grid axis {n!r} is given twice")
        if n in fixed:
            raise ConfigurationError(f"{n!r} is both a grid axis and fixed; give it once")
    axes = []
    for n, values in items:
        v = np.array(values, dtype=float).reshape(-1)
        if v.size == 0 or not np.all(np.isfinite(v)):
            raise ConfigurationError(f"grid axis {n!r} needs at least one finite value")
        unit = ("m" if n in POSE_COORDINATES[:3] else "rad") if parallel else joint_unit(robot, n)
        v.setflags(write=False)
        axes.append(GridAxis(str(n), v, unit))
    return tuple(axes)


def by_pose(robot, names, fixed) -> bool:
    """Whether the grid is over poses: always for a parallel robot; for a serial one when every
    name is a pose coordinate and none a joint (its endpoint's pose, solved in its working mode).
    """
    if "q" not in robot.control_modes:  # a parallel robot's grids are of its platform's poses
        return True
    names = [*names, *fixed]
    return bool(names) and all(n in POSE_COORDINATES and n not in robot.joint_names for n in names)


def grid_inputs(robot, grid, fixed=None, reference=None):
    """The grid axes and, per point in C order, the robot's input.

    Parameters
    ----------
    grid: {name: values}, or a sequence of (name, values) or :class:`GridAxis`, in axis order.
    fixed: {name: value} for coordinates held off the grid, or None.
    reference: the reference configuration whose pose is the home of a grid of poses
        (:func:`home_pose`).

    Returns
    -------
    axes: tuple of :class:`GridAxis`.
    inputs: array, shape (N, nq) configurations (serial) or (N, 6) platform poses (parallel).
    base: the configuration (nq,) or pose (6,) of the coordinates off the grid.
    kind: ``"joints"`` or ``"pose"``.
    """
    fixed = dict(fixed or {})
    axes = _axes(robot, grid, fixed)
    mesh = np.meshgrid(*[a.values for a in axes], indexing="ij")
    coords = np.stack([m.reshape(-1) for m in mesh], axis=1)  # (N, n_axes)
    if by_pose(robot, [a.name for a in axes], fixed):
        base = home_pose(robot, reference)
        for n, v in fixed.items():
            base[POSE_COORDINATES.index(n)] = v
        inputs = np.broadcast_to(base, (coords.shape[0], 6)).copy()
        for i, a in enumerate(axes):
            inputs[:, POSE_COORDINATES.index(a.name)] = coords[:, i]
        return axes, inputs, base, "pose"
    base = robot.configuration(fixed)
    inputs = np.broadcast_to(base, (coords.shape[0], robot.nq)).copy()
    for i, a in enumerate(axes):
        j = robot.model.joints[robot.model.getJointId(a.name)]
        if j.nq == 1:
            inputs[:, j.idx_q] = coords[:, i]
        elif j.nq == 2 and j.nv == 1:
            inputs[:, j.idx_q], inputs[:, j.idx_q + 1] = np.cos(coords[:, i]), np.sin(coords[:, i])
        else:
            raise ConfigurationError(f"joint {a.name!r} has {j.nq} coordinates; a map axis must be a 1-dof joint")
    return axes, inputs, base, "joints"
