"""The observation model under load: the targets' displacements from the engine's equilibria.

Where the loads are large enough to change the geometry (docs/loaded.md) the displacement is not
the unloaded C w: each experiment's is the target's motion from the unloaded endpoint to the
loaded equilibrium (:meth:`stiffpin.model.Robot.equilibrium`, a dead load, with the robot's own
weight on both readings where ``gravity`` is asked: the tracker's zero is taken under it). The
model is evaluated on a copy of the robot whose springs take the values; its derivative is
central differences with a step of :data:`RELATIVE_STEP` times each parameter's scale.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from stiffpin.exceptions import SingularityError, StiffpinError
from stiffpin.identify.parameters import compliance_blocks, scales

#: The central-difference step of the loaded model's derivative, as a fraction of each parameter's
#: scale (the robot's value): the truncation error (step^2) and the equilibria's round-off over
#: the step (about 1e-13 / 1e-4) are both near 1e-8 of the derivative.
RELATIVE_STEP = 1e-4


def robot_with(robot, parameters, values):
    """A copy of ``robot`` whose springs have the compliances ``values`` (the rest its own)."""
    from stiffpin.annotations import JointSpring, LinkSpring

    blocks = compliance_blocks(robot, parameters, values)
    joint, link = {}, {}
    for c, chain in enumerate(robot.chains.values()):
        for spring in chain.springs:
            cols = [i for i, coord in enumerate(chain.coordinates) if coord.spring == spring]
            block = blocks[c][np.ix_(cols, cols)]
            if chain.coordinates[cols[0]].kind == "joint":
                joint[spring] = 1.0 / block[0, 0]
            else:
                link[spring] = np.linalg.inv(0.5 * (block + block.T))
    ann = robot.annotations
    ann = dataclasses.replace(
        ann,
        joint_springs=tuple(JointSpring(s.name, float(joint.get(s.name, s.stiffness)), s.line) for s in ann.joint_springs),
        link_springs=tuple(LinkSpring(s.name, s.link, s.origin, link.get(s.name, s.stiffness), s.line) for s in ann.link_springs),
    )
    copy = type(robot)(robot.path, robot.urdf_tree, ann, robot.given_characteristic_length)
    copy.reference = robot.reference
    if robot.is_parallel:
        copy.working_modes = robot.working_modes
    return copy


class LoadedObservation:
    """:class:`~stiffpin.identify.observation.Observation`'s interface on loaded equilibria."""

    linear = False

    def __init__(self, robot, Q, parameters, wrenches, offsets, gravity=False):
        self.robot, self.parameters = robot, tuple(parameters)
        self.Q, self.wrenches, self.offsets = np.asarray(Q, float), np.asarray(wrenches, float), np.asarray(offsets, float)
        self.gravity = gravity
        self.scale = scales(robot, parameters)
        self._last = None

    def predict(self, values) -> np.ndarray:
        """The targets' displacements, shape (N, T, 3) [m], world axes."""
        key = np.asarray(values, float).tobytes()
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        robot = robot_with(self.robot, self.parameters, values)
        out = np.empty((len(self.Q), self.offsets.shape[1], 3))
        for i, (q, w, p) in enumerate(zip(self.Q, self.wrenches, self.offsets)):
            try:
                loaded = robot.equilibrium(q, wrench=w, gravity=self.gravity)
                zero = robot.equilibrium(q, gravity=self.gravity).placement if self.gravity else loaded.unloaded_placement
            except StiffpinError as exc:
                raise SingularityError(f"experiment {i + 1}: no loaded equilibrium at these values ({exc})") from None
            T = loaded.placement
            out[i] = (p @ T[:3, :3].T + T[:3, 3]) - (p @ zero[:3, :3].T + zero[:3, 3])
        self._last = (key, out)
        return out

    def derivatives(self, values) -> np.ndarray:
        """Central differences of :meth:`predict`, shape (N, T, 3, P)."""
        values = np.asarray(values, float)
        out = np.empty((*self.predict(values).shape, len(values)))
        for j in range(len(values)):
            h = RELATIVE_STEP * self.scale[j]
            up, down = values.copy(), values.copy()
            up[j] += h
            down[j] -= h
            out[..., j] = (self.predict(up) - self.predict(down)) / (2 * h)
        return out
