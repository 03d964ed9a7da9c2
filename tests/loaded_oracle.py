"""An independent oracle of loaded equilibria, for the tests of stiffpin.loaded.

It shares nothing with stiffpin.loaded: no Pinocchio Jacobian, Hessian or gravity term. The chain
model's free coordinates (springs, passive joints) are parametrized by exponential coordinates u,
``q(u) = pin.integrate(model, q_rest, S u)`` (a link spring's free-flyer is then exp6(u), so its
energy is exactly 1/2 u^T K u); the endpoint's motion is read from forward kinematics by central
differences (step ``FK_STEP``), gravity from ``pin.computePotentialEnergy`` the same way, and the
nonlinear equations are solved by MINPACK (scipy.optimize.root, hybrid method).

- free equilibrium: ``K u + dV/du = J_u(u)^T F`` (a dead wrench's virtual work);
- pinned equilibrium: ``K u + dV/du = J_u(u)^T w`` with the endpoint at a given pose: w is the
  reaction, the wrench the endpoint receives (world-aligned axes at its origin);
- tangent stiffness: central differences of w over imposed endpoint twists.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.optimize import root

FK_STEP = 1e-6


def _log3(R):
    return pin.log3(R)


def _newton_polish(residual, z, iterations: int = 8, step: float = 1e-6):
    """Newton steps (least squares) on a central-difference Jacobian of ``residual`` from z,
    while they lower its largest entry."""
    r = residual(z)
    best = np.abs(r).max()
    for _ in range(iterations):
        J = np.empty((r.size, z.size))
        for k in range(z.size):
            h = step * max(1.0, abs(z[k]))
            e = np.zeros(z.size)
            e[k] = h
            J[:, k] = (residual(z + e) - residual(z - e)) / (2 * h)
        trial = z + np.linalg.lstsq(J, -r, rcond=None)[0]
        r_trial = residual(trial)
        if not np.abs(r_trial).max() < best:
            break
        z, r, best = trial, r_trial, np.abs(r_trial).max()
    return z


class ChainOracle:
    """A chain model (``chain.model``), its free columns and spring stiffness, and a rest q."""

    def __init__(self, chain, q_rest, gravity: float = 0.0):
        self.model = chain.model
        self.data = self.model.createData()
        self.fid = chain.frame_id
        self.cols = np.concatenate([chain.theta_cols, chain.q_cols]).astype(int)
        self.m = len(chain.theta_cols)
        self.K = np.array(chain.K_theta)
        self.q_rest = np.array(q_rest, float)
        self.gravity = gravity

    def q(self, u):
        v = np.zeros(self.model.nv)
        v[self.cols] = u
        return pin.integrate(self.model, self.q_rest, v)

    def tip(self, u):
        pin.framesForwardKinematics(self.model, self.data, self.q(u))
        M = self.data.oMf[self.fid]
        return M.translation.copy(), M.rotation.copy()

    def potential(self, u):
        return self.gravity * pin.computePotentialEnergy(self.model, self.data, self.q(u)) if self.gravity else 0.0

    def jacobian(self, u):
        n = len(u)
        J = np.empty((6, n))
        grad = np.zeros(n)
        for k in range(n):
            e = np.zeros(n)
            e[k] = FK_STEP
            pp, Rp = self.tip(u + e)
            pm, Rm = self.tip(u - e)
            J[:3, k] = (pp - pm) / (2 * FK_STEP)
            J[3:, k] = _log3(Rp @ Rm.T) / (2 * FK_STEP)
            if self.gravity:
                grad[k] = (self.potential(u + e) - self.potential(u - e)) / (2 * FK_STEP)
        return J, grad

    def internal_force(self, u):
        f = np.zeros(len(u))
        f[: self.m] = self.K @ u[: self.m]
        return f

    def free(self, wrench, u0=None):
        """u at the free equilibrium under the dead ``wrench``."""
        n = len(self.cols)

        def residual(u):
            J, grad = self.jacobian(u)
            return self.internal_force(u) + grad - J.T @ wrench

        sol = root(residual, np.zeros(n) if u0 is None else u0, method="hybr", options={"xtol": 1e-14})
        assert np.abs(residual(sol.x)).max() < 1e-7 * max(1.0, np.abs(wrench).max()), sol.message
        return sol.x

    def pinned(self, p_target, R_target, u0, w0):
        """(u, w) with the endpoint held at (p_target, R_target): w the reaction [N, N·m]."""
        n = len(self.cols)

        def residual(z):
            u, w = z[:n], z[n:]
            J, grad = self.jacobian(u)
            p, R = self.tip(u)
            return np.concatenate([self.internal_force(u) + grad - J.T @ w, 1e6 * (p - p_target), 1e6 * _log3(R @ R_target.T)])

        sol = root(residual, np.concatenate([u0, w0]), method="hybr", options={"xtol": 1e-14})
        # MINPACK can stop early here ("not making good progress"), its reaction off by more
        # than the finite differences over the pose can take (a planar mechanism's
        # out-of-plane block is nearly singular), depending on round-off in the start: Newton
        # steps on a central-difference Jacobian of the residual finish the solve.
        z = _newton_polish(residual, sol.x)
        assert np.abs(residual(z)).max() < 1e-6 * max(1.0, np.abs(z[n:]).max()), sol.message
        return z[:n], z[n:]

    def tangent_stiffness(self, wrench, steps=(1e-5, 1e-5)):
        """dw/dt by central differences at the free equilibrium under ``wrench``.

        steps: (translation [m], rotation [rad]) of the imposed endpoint twists.
        Returns (K, u at the equilibrium), K shape (6, 6).
        """
        u = self.free(wrench)
        p0, R0 = self.tip(u)
        K = np.empty((6, 6))
        for k in range(6):
            h = steps[0] if k < 3 else steps[1]
            w_pm = []
            for sign in (1.0, -1.0):
                t = np.zeros(6)
                t[k] = sign * h
                w_pm.append(self.pinned(p0 + t[:3], pin.exp3(t[3:]) @ R0, u, np.asarray(wrench, float))[1])
            K[:, k] = (w_pm[0] - w_pm[1]) / (2 * h)
        return K, u


def rigid_leg_3rpr(directory: Path) -> Path:
    """models/planar_3rpr.urdf without leg 1's rod spring, written in ``directory``: leg 1
    (actuator spring, two passive revolutes) follows only the plane's three twists, so it holds the
    platform in the plane and carries every out-of-plane load as a reaction."""
    import re

    text = re.sub(r'<spring name="leg1_flex".*?</spring>', "", (Path(__file__).resolve().parents[1] / "models" / "planar_3rpr.urdf").read_text(), flags=re.S)
    assert "leg1_flex" not in text
    path = directory / "rigid_leg_3rpr.urdf"
    path.write_text(text)
    return path
