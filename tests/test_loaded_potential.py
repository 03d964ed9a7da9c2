"""The loaded potential's parts against finite differences of Pinocchio's forward kinematics and energies."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import stiffpin
from stiffpin.loaded.potential import frame_jacobian_hessian
from stiffpin.loaded.serial import potential

MODELS = Path(__file__).resolve().parent.parent / "models"


@pytest.mark.parametrize("name", ["ur5.stiffpin.xml", "planar_arm.urdf"])
def test_frame_kinematic_hessian_is_the_derivative_of_the_jacobian(name):
    robot = stiffpin.load(MODELS / name)
    chain = robot.chain()
    model, data = chain.model, chain.model.createData()
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = pin.randomConfiguration(model, np.maximum(model.lowerPositionLimit, -2.0), np.minimum(model.upperPositionLimit, 2.0))
        pin.computeJointJacobians(model, data, q)
        pin.computeJointKinematicHessians(model, data)
        H = frame_jacobian_hessian(model, data, chain.frame_id)
        h = 1e-6
        for k in rng.choice(model.nv, 4, replace=False):
            e = np.zeros(model.nv)
            e[k] = h
            Jp = pin.computeFrameJacobian(model, data, pin.integrate(model, q, e), chain.frame_id, pin.LOCAL_WORLD_ALIGNED)
            Jm = pin.computeFrameJacobian(model, data, pin.integrate(model, q, -e), chain.frame_id, pin.LOCAL_WORLD_ALIGNED)
            assert np.abs(H[:, :, k] - (Jp - Jm) / (2 * h)).max() < 1e-7


def test_generalized_force_is_the_gradient_of_the_potential():
    """G = dU/dv with U = 1/2 theta^T K theta + V_g - F . p (a pure force: conservative), by central
    differences of U computed from Pinocchio's forward kinematics and potential energy."""
    robot = stiffpin.load(MODELS / "ur5.stiffpin.xml")
    chain = robot.chain()
    pot = potential(chain)
    model, data = chain.model, chain.model.createData()
    rest = chain.space.from_user(robot.configuration({"shoulder_lift_joint": -1.0, "elbow_joint": 1.1})[None])[0]
    rng = np.random.default_rng(5)
    v = np.zeros(model.nv)
    v[pot.x_cols] = 1e-2 * rng.standard_normal(len(pot.x_cols))
    q = pin.integrate(model, rest, v)
    F = np.array([30.0, -50.0, 80.0, 0.0, 0.0, 0.0])

    def U(qq):
        theta = pin.difference(model, rest, qq)[chain.theta_cols]
        pin.framesForwardKinematics(model, data, qq)
        return 0.5 * theta @ chain.K_theta @ theta + pin.computePotentialEnergy(model, data, qq) - F[:3] @ data.oMf[chain.frame_id].translation

    ev = pot.evaluate(q, rest, F, 1.0)
    h = 1e-6
    for k in pot.x_cols:
        e = np.zeros(model.nv)
        e[k] = h
        fd = (U(pin.integrate(model, q, e)) - U(pin.integrate(model, q, -e))) / (2 * h)
        assert fd == pytest.approx(ev.G[k], abs=1e-6 * max(1.0, abs(ev.G[k])))
    # and the loaded Hessian is the derivative of G
    for k in pot.x_cols[:6]:
        e = np.zeros(model.nv)
        e[k] = h
        dG = (pot.evaluate(pin.integrate(model, q, e), rest, F, 1.0, hessian=False).G - pot.evaluate(pin.integrate(model, q, -e), rest, F, 1.0, hessian=False).G) / (2 * h)
        assert np.abs(dG[pot.x_cols] - ev.A[pot.x_cols, k]).max() < 1e-5 * np.abs(ev.A).max()


# -- a link spring's force and Hessian: the compiled backend against mpmath ---------------------------


def _mp_skew(v):
    import mpmath as mp

    return mp.matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def _mp_exp6(R, p, e):
    """M exp6(e), M = (R, p), in mpmath (Rodrigues)."""
    import mpmath as mp

    lin, ang = mp.matrix(e[:3]), mp.matrix(e[3:])
    th = mp.sqrt(sum(x**2 for x in ang))
    W = _mp_skew(ang)
    E3 = mp.eye(3) + (mp.sin(th) / th * W + (1 - mp.cos(th)) / th**2 * W * W if th else 0 * W)
    V = mp.eye(3) + ((1 - mp.cos(th)) / th**2 * W + (th - mp.sin(th)) / th**3 * W * W if th else 0 * W)
    return R * E3, p + R * (V * lin)


def _mp_spring_energy(R, p, K, e):
    """1/2 xi^T K xi, xi = log6(M exp6(e)), M = (R, p), in mpmath: log6 written from its definition
    (w = log3 by atan2 of the rotation's sine and cosine, v = V(w)^-1 p), exp6 by Rodrigues."""
    import mpmath as mp

    skew = _mp_skew
    R2, p2 = _mp_exp6(R, p, e)
    a = mp.matrix([R2[2, 1] - R2[1, 2], R2[0, 2] - R2[2, 0], R2[1, 0] - R2[0, 1]])
    t = mp.atan2(mp.sqrt(sum(x**2 for x in a)) / 2, (R2[0, 0] + R2[1, 1] + R2[2, 2] - 1) / 2)
    w = a * (t / mp.sin(t) / 2)
    Wt = skew(w)
    Vinv = mp.eye(3) - Wt / 2 + (1 - t * mp.sin(t) / (2 * (1 - mp.cos(t)))) / t**2 * Wt * Wt
    xi = mp.matrix(list(Vinv * p2) + list(w))
    return (xi.T * K * xi)[0] / 2


@pytest.mark.parametrize("angle", [1e-7, 5e-5, 1.3e-4, 1e-3, 2e-2, 0.7, 2.5])
def test_compiled_link_spring_against_mpmath(angle):
    """stiffpin.kernels.loaded (the numba backend's link spring): its force to 1e-14 of an mpmath
    gradient of the spring's energy, its Hessian (in closed form) to 1e-13 of the mpmath second
    derivative (f's derivative along M exp6(t e_k), not symmetric), at angles that span the series switches; Pinocchio's log maps and central
    differences (the NumPy reference) agree to 1e-7 (they lose digits of Jlog6's beta between
    1e-4 and 1e-2 rad: 1.6e-8 of the force at 1.3e-4 rad). The oracle's differences take 80
    digits and a step of 1e-25: its log6 loses some 2 log10(1/angle) digits to cancellation."""
    import mpmath as mp

    from stiffpin.kernels.loaded import link_spring
    from stiffpin.loaded import potential

    rng = np.random.default_rng(int(angle * 1e9) % 2**32)
    axis = rng.standard_normal(3)
    R = pin.exp3(angle * axis / np.linalg.norm(axis))
    p = 1e-3 * rng.standard_normal(3)
    B = rng.standard_normal((6, 6))
    K = np.diag([3e7] * 3 + [2e5] * 3) + 1e4 * (B @ B.T)
    q7 = pin.SE3ToXYZQUAT(pin.SE3(R, p))
    f, H = np.empty(6), np.empty((6, 6))
    link_spring(q7, K, f, H, True)
    f_ref, H_ref = potential.link_spring(q7, K, True)
    with mp.workdps(80):
        # the placement the kernels read (q7), as an exact rotation: its unit quaternion's matrix
        x, y, z, w = (mp.mpf(float(c)) for c in q7[3:])
        n = mp.sqrt(x * x + y * y + z * z + w * w)
        x, y, z, w = x / n, y / n, z / n, w / n
        Rm = mp.matrix([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        pm, Km = mp.matrix([mp.mpf(float(c)) for c in q7[:3]]), mp.matrix(K.tolist())
        h = mp.mpf("1e-25")

        def force(R_, p_):  # the gradient of E(M' exp6(e)) at e = 0, M' = (R_, p_)
            out = []
            for i in range(6):
                e = [0] * 6
                e[i] = h
                plus = _mp_spring_energy(R_, p_, Km, e)
                e[i] = -h
                out.append((plus - _mp_spring_energy(R_, p_, Km, e)) / (2 * h))
            return out

        f_mp, H_mp = np.array([float(x) for x in force(Rm, pm)]), np.empty((6, 6))
        for k in range(6):  # H's column k: f's derivative along M exp6(t e_k), as the kernel defines it
            e = [0] * 6
            e[k] = h
            plus = force(*_mp_exp6(Rm, pm, e))
            e[k] = -h
            minus = force(*_mp_exp6(Rm, pm, e))
            H_mp[:, k] = [float((a - b) / (2 * h)) for a, b in zip(plus, minus)]
    assert np.abs(f - f_mp).max() < 1e-14 * np.abs(f_mp).max()
    assert np.abs(H - H_mp).max() < 1e-13 * np.abs(H_mp).max()
    assert np.abs(f_ref - f_mp).max() < 1e-7 * np.abs(f_mp).max()
    assert np.abs(H - H_ref).max() < 1e-6 * np.abs(H_mp).max()


# -- the compiled potential against the reference ------------------------------------------------------


def _chains_with_their_kinds():
    """(label, chain): arms with joint and link springs, a planar arm, and zoo legs with passive joints."""
    import sys

    sys.path.insert(0, str(MODELS.parent))
    from models import zoo

    out = []
    for name in ("ur5.stiffpin.xml", "panda.stiffpin.xml", "planar_arm.urdf"):
        out.append((name, stiffpin.load(MODELS / name).chain()))
    for name in ("beam_tripod", "delta", "ups6_spin"):
        robot = stiffpin.load(zoo.path(name))
        out.append((name, robot.legs[0].chain))
    return out


def test_compiled_potential_is_the_reference():
    """ChainPotential.evaluate on the numba backend (kernels.loaded: the kinematic Hessian in closed
    form, the link springs compiled) against the NumPy reference (Pinocchio's frame Jacobian,
    kinematic Hessian and log maps): G, A, J and the placement to 1e-12 of
    their scale with the link springs at rest (the log maps exact there; A to 1e-10: the reference's
    central differences of step 1e-4 leave ~1e-11 of a link spring's Hessian, the kernel's is K
    there), to 1e-7 deflected by ~1e-3 (Pinocchio's Jlog6 loses digits there,
    test_compiled_link_spring_against_mpmath)."""
    from stiffpin import backends

    rng = np.random.default_rng(11)
    for label, chain in _chains_with_their_kinds():
        pot = potential(chain)
        model = pot.model
        for trial in range(4):
            rest = pin.randomConfiguration(model, np.maximum(model.lowerPositionLimit, -1.5), np.minimum(model.upperPositionLimit, 1.5))
            for _, iq, _ in pot.link_blocks:
                rest[iq : iq + 7] = [0, 0, 0, 0, 0, 0, 1]
            dv = np.zeros(model.nv)
            dv[pot.x_cols] = 1e-3 * rng.standard_normal(len(pot.x_cols))
            if trial % 2 == 0:
                for col, _, _ in pot.link_blocks:
                    dv[col : col + 6] = 0.0
            q = pin.integrate(model, rest, dv)
            wrench = rng.standard_normal(6) * [300, 300, 300, 30, 30, 30]
            gravity = [0.0, 1.0, 0.5, 1.0][trial]
            ref = backends.get("numpy").chain_potential(pot, q, rest, wrench, gravity, True)
            got = backends.get("numba").chain_potential(pot, q, rest, wrench, gravity, True)
            for what in ("G", "A", "J", "placement"):
                tol = (1e-10 if what == "A" else 1e-12) if trial % 2 == 0 else 1e-7
                a, b = getattr(got, what), getattr(ref, what)
                scale = max(np.abs(b).max(), 1.0)
                assert np.abs(a - b).max() <= tol * scale, (label, trial, what, np.abs(a - b).max() / scale)
            light = backends.get("numba").chain_potential(pot, q, rest, wrench, gravity, False)
            assert light.A is None and np.abs(light.G - got.G).max() <= 1e-14 * max(np.abs(got.G).max(), 1.0)
