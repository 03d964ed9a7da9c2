"""The observation model: the targets' displacements as functions of the springs' compliances.

At each experiment the endpoint (a parallel robot's platform) deflects by the twist t = C w
under the wrench w (world axes at the stiffness frame's origin, eq. (2)'s C), and a target at r
(world axes, from that origin) moves by d = [I, -[r]x] t.

- A serial chain without passive joints: C = J_theta C_theta J_theta^T, linear in the
  compliances, so d is: dC/dc_p = J_theta E_p J_theta^T, E_p the entry's unit matrix (symmetric).
- A parallel robot: each leg's K_C^(i) from its Jacobians (the null-space form of
  :func:`stiffpin.stiffness.nullspace`), summed at the platform (eq. (5),
  :func:`stiffpin.stiffness.aggregate`), C = K^-1: not linear. Its derivative is exact:
  dK_i = -K_i (J_theta E_p J_theta^T) K_i, so dC/dc_p = G E_p G^T with G = C K_i J_theta.

So both are dC/dc_p = G E_p G^T with G = J_theta (serial) or C K_i J_theta (a leg): one formula
for the observation matrix. The Jacobians come from the robot's chains
(:meth:`stiffpin.chain.Chain.jacobians`) once: the geometry of an unloaded experiment does not
depend on the springs.
"""

from __future__ import annotations

import numpy as np

from stiffpin import stiffness as sm
from stiffpin.exceptions import SingularityError
from stiffpin.identify.parameters import compliance_blocks
from stiffpin.spatial import skew


class Observation:
    """The displacements of every target of every experiment, and their derivatives.

    Parameters
    ----------
    robot: the robot; Q: array, shape (N, nq), the experiments' configurations.
    parameters: the :class:`~stiffpin.identify.parameters.Parameter` estimated.
    wrenches: array, shape (N, 6) [N, N·m]; offsets: array, shape (N, T, 3) [m], the targets in
        the stiffness frame's axes.
    """

    def __init__(self, robot, Q, parameters, wrenches, offsets):
        self.robot = robot
        self.parameters = tuple(parameters)
        self.chains = list(robot.chains.values())
        self.linear = not robot.is_parallel
        if self.linear:
            chain = self.chains[0]
            if chain.passive:
                raise SingularityError(f"{robot.path}: the chain to {chain.frame!r} has passive joints ({', '.join(chain.passive)}): it moves "
                                       "freely under a load, so no deflection can be measured; identify a robot whose chain has no passive joint")
        self.wrenches = np.asarray(wrenches, float)
        self.jacobians = [chain.jacobians(Q) for chain in self.chains]  # (J_theta (N, 6, m), J_q (N, 6, n_q)) per chain
        T = robot.frame_placements(Q)
        r_world = np.einsum("nij,ntj->nti", T[:, :3, :3], np.asarray(offsets, float))
        n, t = r_world.shape[:2]
        # [I, -[r]x]: a target's displacement from the frame's twist (linear first).
        self.transfer = np.zeros((n, t, 3, 6))
        self.transfer[..., :3] = np.eye(3)
        self.transfer[..., 3:] = -skew(r_world)
        self.scale = sm.scaling(self.chains[0].characteristic_length)
        self._last = None

    def compliance(self, values):
        """The experiments' compliances, shape (N, 6, 6), and each chain's G (N, 6, m) at ``values``.

        Raises
        ------
        SingularityError: the values give no compliance (a leg's springs not positive definite, a
            platform with free motions).
        """
        key = np.asarray(values, float).tobytes()
        if self._last is not None and self._last[0] == key:  # the Jacobian is asked where the residual was just taken
            return self._last[1]
        self._last = (key, self._compliance(values))
        return self._last[1]

    def _compliance(self, values):
        blocks = compliance_blocks(self.robot, self.parameters, values)
        if self.linear:
            J_theta = self.jacobians[0][0]
            return sm.spring_compliance(J_theta, blocks[0]), [J_theta]
        K_legs = self._leg_stiffnesses(blocks)
        K = sm.aggregate(np.stack(K_legs, axis=-3))
        D = np.diag(self.scale)
        scaled = D @ K @ D
        w = np.linalg.eigvalsh(scaled)
        if not np.all(w[:, 0] > 1e-12 * w[:, -1]):
            raise SingularityError("the platform has free motions at these values (its stiffness is singular): no compliance")
        C = np.linalg.inv(K)
        C = 0.5 * (C + np.swapaxes(C, 1, 2))
        return C, [C @ K_i @ J_theta for K_i, (J_theta, _) in zip(K_legs, self.jacobians)]

    def _leg_stiffnesses(self, blocks) -> list:
        """Each leg's K_C^(i) (N, 6, 6) from its Jacobians and compliance: one null-space call for
        all the legs of one shape (the legs' batches stacked, each with its own C_theta).
        """
        out = [None] * len(self.chains)
        shapes: dict[tuple, list[int]] = {}
        for i, (J_theta, J_q) in enumerate(self.jacobians):
            shapes.setdefault((J_theta.shape[2], J_q.shape[2]), []).append(i)
        n = self.wrenches.shape[0]
        for legs in shapes.values():
            J_theta = np.concatenate([self.jacobians[i][0] for i in legs])
            J_q = np.concatenate([self.jacobians[i][1] for i in legs])
            C_theta = np.concatenate([np.broadcast_to(blocks[i], (n, *blocks[i].shape)) for i in legs])
            K = sm.nullspace(J_theta, C_theta, J_q, self.scale).reshape(len(legs), n, 6, 6)
            for k, i in enumerate(legs):
                out[i] = K[k]
        return out

    def predict(self, values) -> np.ndarray:
        """The targets' displacements, shape (N, T, 3) [m], world axes."""
        C, _ = self.compliance(values)
        twist = np.einsum("nij,nj->ni", C, self.wrenches)
        return np.einsum("ntij,nj->nti", self.transfer, twist)

    def derivatives(self, values, C_G=None) -> np.ndarray:
        """d(displacements)/d(values), shape (N, T, 3, P) [m per unit of each parameter]."""
        _, G = self.compliance(values) if C_G is None else C_G
        n = self.wrenches.shape[0]
        out = np.empty((n, *self.transfer.shape[1:3], len(self.parameters)))
        for j, p in enumerate(self.parameters):
            g_row, g_col = G[p.chain][:, :, p.row], G[p.chain][:, :, p.col]
            dtwist = g_row * np.einsum("ni,ni->n", g_col, self.wrenches)[:, None]
            if p.row != p.col:
                dtwist = dtwist + g_col * np.einsum("ni,ni->n", g_row, self.wrenches)[:, None]
            out[..., j] = np.einsum("ntij,nj->nti", self.transfer, dtwist)
        return out
