"""The loaded equilibrium on the loading path, its critical load, and mechanisms with rigid twists,
against closed forms and oracles written here (own kinematics, scipy's minimizer, the
independent tests/loaded_oracle.py): nothing here calls stiffpin.loaded's equations.

No helper springs: the hinge rod, the column and the planar arm have only their joint springs,
so five (rod) or three (planar chains) twists of their tip are rigid.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq, minimize

import stiffpin
from stiffpin.loaded import EquilibriumError

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "scripts"))
import loaded_examples  # noqa: E402
from loaded_oracle import rigid_leg_3rpr  # noqa: E402

MODELS = Path(__file__).resolve().parent.parent / "models"
#: The hinge rod of issue 29: k [N·m/rad], L [m]; it buckles at P_cr = k / L.
K_HINGE, LENGTH = 150.0, 0.8
P_CR = K_HINGE / LENGTH


def chain_urdf(directory: Path, joints, tip, name: str) -> Path:
    """A serial chain of ``joints`` [(type, axis, origin xyz, stiffness)], each joint's origin in
    its parent link, the tip frame at ``tip`` (xyz) in the last link; only the joint springs."""
    parts = ['<link name="base"/>']
    parent = "base"
    for i, (kind, axis, origin, _) in enumerate(joints):
        span = "-3 3" if kind == "revolute" else "-0.5 0.5"
        lower, upper = span.split()
        parts.append(f'<joint name="j{i}" type="{kind}"><parent link="{parent}"/><child link="l{i}"/>'
                     f'<origin xyz="{" ".join(map(str, origin))}"/><axis xyz="{" ".join(map(str, axis))}"/>'
                     f'<limit lower="{lower}" upper="{upper}" effort="1" velocity="1"/></joint><link name="l{i}"/>')
        parent = f"l{i}"
    parts.append(f'<joint name="tip_joint" type="fixed"><parent link="{parent}"/><child link="tip"/><origin xyz="{" ".join(map(str, tip))}"/></joint>'
                 '<link name="tip"/>')
    springs = "".join(f'<joint name="j{i}" stiffness="{k!r}"/>' for i, (_, _, _, k) in enumerate(joints))
    path = Path(directory) / f"{name}.urdf"
    path.write_text(f'<?xml version="1.0"?><robot name="{name}">{"".join(parts)}<stiffpin version="1">{springs}<endpoint frame="tip"/></stiffpin></robot>')
    return path


def planar_chain_urdf(directory: Path, lengths, stiffnesses, name: str = "planar") -> Path:
    """Bars of ``lengths`` [m] along x, each on a revolute spring about z of ``stiffnesses``
    [N·m/rad] at its base, the tip frame at the last bar's end."""
    joints = [("revolute", (0, 0, 1), (0.0 if i == 0 else lengths[i - 1], 0, 0), k) for i, k in enumerate(stiffnesses)]
    return chain_urdf(directory, joints, (lengths[-1], 0, 0), name)


# -- the imperfect hinge rod: the natural branch, not the nearest root ----------------------------


def rod_force(theta: float, load: float, side: float) -> float:
    """dV/dtheta of V = 1/2 k th^2 + P L cos th - f L sin th (P compressing along -x, f along y)."""
    return K_HINGE * theta - load * LENGTH * np.sin(theta) - side * LENGTH * np.cos(theta)


def rod_stiffness(theta: float, load: float, side: float) -> float:
    """d2V/dtheta2 [N·m/rad]."""
    return K_HINGE - load * LENGTH * np.cos(theta) + side * LENGTH * np.sin(theta)


def rod_path(load: float, side: float, steps: int = 4000) -> float:
    """The oracle's loading path: the load raised in ``steps`` equal increments, a scalar Newton at
    each from the previous angle (small steps: it cannot leave the branch)."""
    theta = 0.0
    for s in np.linspace(0, 1, steps + 1)[1:]:
        for _ in range(50):
            d = rod_force(theta, s * load, s * side) / rod_stiffness(theta, s * load, s * side)
            theta -= d
            if abs(d) < 1e-15:
                break
    return theta


@pytest.fixture
def rod(tmp_path):
    return stiffpin.load(loaded_examples.hinge_urdf(tmp_path, K_HINGE, LENGTH))


def test_imperfect_rod_beyond_buckling_follows_its_natural_branch(rod):
    P, f = 1.2 * P_CR, 0.012 * P_CR
    natural = brentq(lambda t: rod_force(t, P, f), 0.5, 1.5)  # the root in (0, pi/2) with V'' > 0
    assert natural == pytest.approx(1.0424, abs=1e-4) and rod_path(P, f) == pytest.approx(natural, abs=1e-12)
    result = rod.equilibrium(wrench=[-P, f, 0, 0, 0, 0])
    assert result.spring_deflections["hinge"] == pytest.approx(natural, abs=1e-9)
    assert result.stability == "stable"
    # V'' there is the loaded Hessian (one revolute coordinate: scaled units are SI)
    assert rod_stiffness(natural, P, f) == pytest.approx(60.8, abs=0.05)
    assert result.smallest_eigenvalue == pytest.approx(rod_stiffness(natural, P, f), rel=1e-9)
    # the middle root a one-shot Newton from the straight rod lands on is unstable: not returned
    middle = brentq(lambda t: rod_force(t, P, f), -0.5, -0.01)
    assert rod_stiffness(middle, P, f) < 0 and abs(result.spring_deflections["hinge"] - middle) > 1.0


def test_imperfect_rod_below_buckling_never_loses_stability_along_its_path(rod):
    result = rod.equilibrium(wrench=[-0.99 * P_CR, 0.0099 * P_CR, 0, 0, 0, 0], critical=True)
    assert result.critical_load_factor == np.inf and result.critical.kind == "none"
    assert result.spring_deflections["hinge"] == pytest.approx(rod_path(0.99 * P_CR, 0.0099 * P_CR), abs=1e-9)


@pytest.mark.parametrize("P", [0.0, 20.0, 90.0, 180.0])
def test_rod_without_helper_spring_has_lateral_stiffness_k_over_L2_minus_P_over_L(rod, P):
    """The rod alone: its tip follows one twist (rank 1, five rigid); the lateral compliance
    C_yy = L^2 / (k -+ P L), so 1 / C_yy = k/L^2 -+ P/L; the stiffness on the twist it follows is
    the pseudo-inverse of the compliance (scaled units)."""
    for sign in (-1.0, 1.0):
        result = rod.equilibrium(wrench=[sign * P, 0, 0, 0, 0, 0])
        C = result.tangent_compliance
        lateral_stiffness = 1.0 / C[1, 1]
        assert lateral_stiffness == pytest.approx(K_HINGE / LENGTH**2 + sign * P / LENGTH, rel=1e-9)
        assert result.rigid_motions.shape == (6, 5) and result.tangent.rank == 1
        D = np.array([LENGTH] * 3 + [1.0] * 3)  # t = D t_s, F = F_s / D
        # the wrenches dual (scaled units) to the rigid twists move nothing: reactions
        assert np.abs(C @ (result.rigid_motions / D[:, None] ** 2)).max() < 1e-15 * np.abs(C).max()
        Cs, Ks = C / D[:, None] / D[None, :], D[:, None] * result.tangent_stiffness * D[None, :]
        np.testing.assert_allclose(Ks, np.linalg.pinv(Cs, rcond=1e-12), rtol=0, atol=1e-9 * np.abs(Ks).max())
        assert result.stability == "stable"


def test_rod_without_helper_spring_buckles_at_k_over_L(rod):
    result = rod.equilibrium(wrench=[-0.3 * P_CR, 0, 0, 0, 0, 0], critical=True)
    assert result.critical_load_factor * 0.3 * P_CR == pytest.approx(P_CR, rel=1e-9)
    assert result.critical.kind == "bifurcation" and result.critical.bracket[1] - result.critical.bracket[0] < 1e-9
    # from above the critical load too: the path stops below the load, the error says where
    with pytest.raises(EquilibriumError, match="bifurcation") as stop:
        rod.equilibrium(wrench=[-2.5 * P_CR, 0, 0, 0, 0, 0], critical=True)
    assert stop.value.critical.factor * 2.5 == pytest.approx(1.0, rel=1e-9)


# -- a column of n rigid bars on n torsion springs -------------------------------------------------


@pytest.mark.parametrize("stiffnesses", [(400.0, 300.0, 250.0, 100.0), (50.0, 80.0, 200.0)])
def test_column_buckles_at_the_smallest_eigenvalue_of_its_tridiagonal_stiffness(tmp_path, stiffnesses):
    """Bars of length a along x, absolute angles phi = B theta (B lower-triangular ones); under P
    along -x the potential 1/2 theta^T K theta + P a sum cos phi_i has the Hessian K - P a B^T B
    at the straight column; in phi, T = B^-T K B^-1 is tridiagonal (T_ii = k_i + k_i+1,
    T_i,i+1 = -k_i+1) and the critical loads are the eigenvalues of T / a."""
    n, a = len(stiffnesses), 0.3
    robot = stiffpin.load(planar_chain_urdf(tmp_path, [a] * n, stiffnesses))
    k = np.array(stiffnesses)
    T = np.diag(k + np.append(k[1:], 0.0)) - np.diag(k[1:], 1) - np.diag(k[1:], -1)
    P_first = np.linalg.eigvalsh(T)[0] / a
    P = 0.4 * P_first
    result = robot.equilibrium(wrench=[-P, 0, 0, 0, 0, 0], critical=True)
    assert result.critical_load_factor * P == pytest.approx(P_first, rel=1e-9)
    # the lateral compliance there: J_y = a B^T 1, C_yy = J_y^T (K - P a B^T B)^-1 J_y
    B = np.tril(np.ones((n, n)))
    Jy = a * B.T @ np.ones(n)
    Cyy = Jy @ np.linalg.solve(np.diag(k) - P * a * B.T @ B, Jy)
    assert result.tangent_compliance[1, 1] == pytest.approx(Cyy, rel=1e-9)
    assert result.rigid_motions.shape == (6, 4)  # z, rx, ry and, the column straight, x


# -- a planar 3-joint arm (rank 3) against an energy minimization -----------------------------------

ARM_LENGTHS, ARM_K = (0.5, 0.4, 0.25), (3.0e4, 1.5e4, 5.0e3)


def arm_tip(theta):
    """The planar arm's tip (x, y, phi) [m, m, rad] by its own forward kinematics."""
    phi = np.cumsum(theta)
    return np.array([np.dot(ARM_LENGTHS, np.cos(phi)), np.dot(ARM_LENGTHS, np.sin(phi)), phi[-1]])


def arm_minimum(q0, load):
    """The least potential 1/2 sum k (th - q0)^2 - (fx x + fy y + mz phi) from q0 (a local
    minimization, scipy's trust-region method with the analytic gradient and Hessian): the
    stable equilibrium near the start."""
    q0 = np.asarray(q0, float)
    k = np.array(ARM_K)
    a = np.array(ARM_LENGTHS)

    def energy(t):
        return 0.5 * np.sum(k * (t - q0) ** 2) - np.dot(load, arm_tip(t))

    def gradient(t):
        phi = np.cumsum(t)
        dx, dy = -a * np.sin(phi), a * np.cos(phi)
        # d(tip)/d theta_j sums the bars from j on
        jx, jy = np.cumsum(dx[::-1])[::-1], np.cumsum(dy[::-1])[::-1]
        return k * (t - q0) - (load[0] * jx + load[1] * jy + load[2])

    def hessian(t):
        phi = np.cumsum(t)
        bar = a * (load[0] * np.cos(phi) + load[1] * np.sin(phi))  # - d2(work)/dphi_i2 of bar i
        tail = np.cumsum(bar[::-1])[::-1]  # sum over the bars beyond max(j, l)
        return np.diag(k) + tail[np.maximum.outer(np.arange(3), np.arange(3))]

    sol = minimize(energy, q0, jac=gradient, hess=hessian, method="trust-exact", options={"gtol": 1e-13})
    assert np.abs(gradient(sol.x)).max() < 1e-12 * k.max() * 1e3  # [N·m]: angles to ~1e-12 rad
    return sol.x


@pytest.fixture
def arm(tmp_path):
    return stiffpin.load(planar_chain_urdf(tmp_path, ARM_LENGTHS, ARM_K, "arm3"))


@pytest.mark.parametrize("load", [(800.0, -1500.0, 40.0), (-3000.0, 500.0, -120.0)])
def test_planar_arm_equilibrium_and_compliance_match_an_energy_minimization(arm, load):
    q0 = np.array([0.3, -0.8, 0.6])
    load = np.array(load)
    wrench = np.array([load[0], load[1], 0, 0, 0, load[2]])
    result = arm.equilibrium(q0, wrench=wrench)
    theta = arm_minimum(q0, load)
    np.testing.assert_allclose(result.configuration, theta, rtol=0, atol=1e-8)
    assert np.abs(theta - q0).max() > 0.02  # a large deflection: the nonlinear terms matter
    np.testing.assert_allclose(result.placement[:2, 3], arm_tip(theta)[:2], rtol=0, atol=1e-9)
    # dt/dF by central differences of the minimizer's tip
    plane = [0, 1, 5]
    C_fd = np.empty((3, 3))
    for j, h in enumerate((1.0, 1.0, 0.1)):
        e = np.zeros(3)
        e[j] = h
        C_fd[:, j] = (arm_tip(arm_minimum(q0, load + e)) - arm_tip(arm_minimum(q0, load - e))) / (2 * h)
    C = result.tangent_compliance
    np.testing.assert_allclose(C[np.ix_(plane, plane)], C_fd, rtol=0, atol=1e-6 * np.abs(C_fd).max())
    assert result.rigid_motions.shape == (6, 3) and np.abs(C[2:5]).max() < 1e-12 * np.abs(C).max()
    assert result.stability == "stable" and result.tangent.rank == 3


def test_planar_arm_critical_load_is_the_same_force_at_every_scale():
    """models/planar_arm.urdf at shoulder = 0.4 pushed along -x: lambda * P the same within 1e-8
    for P = 1e3 ... 1e9 (the path and its bracket do not depend on the load's scale)."""
    robot = stiffpin.load(MODELS / "planar_arm.urdf")
    forces = []
    for P in 10.0 ** np.arange(3, 10):
        try:
            critical = robot.equilibrium({"shoulder": 0.4}, wrench=[-P, 0, 0, 0, 0, 0], critical=True).critical
        except EquilibriumError as error:  # above the critical load: the path stops below it
            critical = error.critical
        forces.append(critical.factor * P)
    forces = np.array(forces)
    assert np.ptp(forces) < 1e-8 * forces.mean()


def test_ur5_far_loads_are_followed_and_no_limit_point_is_reported_where_the_hessian_is_regular():
    """The UR5 (6-D link springs) pushed along (0, -20, 50)/|.|: its path stays stable however far
    it is followed (the springs' smallest eigenvalue stays 5000), so no scale of the load may
    report a limit point. Before: "limit points" at lambda * P = 8.65e8, 7.92e8, 7.83e8, 9.27e8,
    8.17e8 N for P = 1e6 ... 1e10, where Newton's fixed round-off floor (1e-9) refused every
    corrector 10^2 away from rest while the Hessian was regular."""
    import pinocchio as pin
    from loaded_oracle import ChainOracle

    from stiffpin.loaded.serial import chain_equilibrium, potential

    robot = stiffpin.load(MODELS / "ur5.stiffpin.xml")
    q = np.array([-0.64, -1.48, 1.96, -2.05, -1.57, -2.21])
    d = np.array([0.0, -20.0, 50.0, 0.0, 0.0, 0.0]) / np.hypot(20.0, 50.0)
    kinds = [robot.critical_load(q, wrench=P * d).kind for P in 10.0 ** np.arange(6, 11)]
    assert "limit point" not in kinds and kinds[:2] == ["none", "none"], kinds
    # beyond the former false limit point: the stable equilibrium, against the independent oracle
    wrench = 1e9 * d
    result = robot.equilibrium(q, wrench=wrench)
    assert result.stability == "stable" and result.smallest_eigenvalue == pytest.approx(5000.0, rel=1e-6)
    chain = robot.chain()
    qm_rest = chain.space.from_user(robot.configuration(q)[None])[0]
    loaded, _ = chain_equilibrium(potential(chain), qm_rest, wrench, 0.0)
    oracle = ChainOracle(chain, qm_rest)
    u = pin.difference(chain.model, qm_rest, loaded.state.qm)[oracle.cols]
    assert np.abs(u).max() > 100.0  # far from rest: where the fixed floor refused the corrector
    J, _ = oracle.jacobian(u)
    assert np.abs(oracle.internal_force(u) - J.T @ wrench).max() < 1e-6 * np.abs(wrench).max()
    np.testing.assert_allclose(oracle.tip(u)[0], result.placement[:3, 3], rtol=0, atol=1e-9)
    # past what double precision resolves (10^13 N): refused as unresolved, not as a limit point
    with pytest.raises(EquilibriumError, match="round-off") as error:
        robot.equilibrium(q, wrench=1e13 * d)
    critical = error.value.critical
    assert critical.kind == "unresolved" and np.isnan(critical.factor) and 0.0 < critical.bracket[0] < 1.0
    assert "no critical load found" in critical.describe() and critical.as_dict()["factor"] is None


# -- the passive pendulum: free at no load, it swings into line with the force ----------------------


@pytest.mark.parametrize("tip", [None, 1e7])
@pytest.mark.parametrize("degrees", [30.0, 42.95, 120.0])
def test_passive_pendulum_loaded_off_its_link_swings_to_its_stable_equilibrium(tmp_path, tip, degrees):
    """A rod on a free hinge: under a force at ``degrees`` off the link the only stable equilibrium
    has the rod along the force (in tension); the start (no load) is neutral."""
    robot = stiffpin.load(loaded_examples.hinge_urdf(tmp_path, None, LENGTH, tip))
    angle = np.radians(degrees)
    result = robot.equilibrium(np.zeros(robot.nq), wrench=[100 * np.cos(angle), 100 * np.sin(angle), 0, 0, 0, 0])
    assert result.passive_motions["hinge"] == pytest.approx(angle, abs=1e-9)
    assert result.stability == "stable"
    # the tip on the force's line through the hinge, L (+ the tip spring's stretch) away
    stretch = 0.0 if tip is None else 100.0 / tip
    np.testing.assert_allclose(result.placement[:2, 3], (LENGTH + stretch) * np.array([np.cos(angle), np.sin(angle)]), rtol=0, atol=1e-9)


# -- random 4-joint chains (rank 4) against the independent oracle ----------------------------------


@pytest.mark.parametrize("seed", range(3))
def test_random_four_joint_chains_equilibrium_and_compliance_match_the_oracle(tmp_path, seed):
    from conftest import random_chain, random_configuration
    from loaded_oracle import ChainOracle

    rng = np.random.default_rng(700 + seed)
    spec = random_chain(rng, n_passive=0, n_sprung=4, n_link_springs=0)
    robot = stiffpin.load(spec.write(tmp_path))
    q = random_configuration(rng, spec)
    chain = robot.chain()
    length = robot.characteristic_length
    C0 = robot.compliance(q)
    direction = rng.standard_normal(6)
    wrench = direction * 0.02 * length / np.linalg.norm((C0 @ direction)[:3])
    result = robot.equilibrium(q, wrench=wrench)
    assert result.rigid_motions.shape == (6, 2)
    oracle = ChainOracle(chain, chain.space.from_user(robot.configuration(q)[None])[0])
    u = oracle.free(wrench)
    p, _ = oracle.tip(u)
    assert np.linalg.norm(p - result.placement[:3, 3]) < 1e-9 * length
    C_fd = np.empty((6, 6))
    for k in range(6):
        h = 1e-4 * np.abs(wrench).max()
        e = np.zeros(6)
        e[k] = h
        (pp, Rp), (pm, Rm) = oracle.tip(oracle.free(wrench + e, u)), oracle.tip(oracle.free(wrench - e, u))
        C_fd[:3, k] = (pp - pm) / (2 * h)
        C_fd[3:, k] = loaded_oracle_log3(Rp @ Rm.T) / (2 * h)
    D = np.array([length] * 3 + [1.0] * 3)
    Cs, Cs_fd = result.tangent_compliance / D[:, None] / D[None, :], C_fd / D[:, None] / D[None, :]
    assert np.abs(Cs - Cs_fd).max() < 1e-5 * np.abs(Cs).max()
    assert result.tangent.rank == 4


#: A SCARA (shoulder, elbow, quill, wrist: rank 4, rx and ry rigid) and a quadruped's leg (hip
#: abduction, hip flexion, knee: rank 3 at the foot), joint springs only [N·m/rad, N/m].
SCARA = ([("revolute", (0, 0, 1), (0, 0, 0.4), 4e4), ("revolute", (0, 0, 1), (0.35, 0, 0), 2e4),
          ("prismatic", (0, 0, 1), (0.3, 0, 0), 5e5), ("revolute", (0, 0, 1), (0, 0, -0.1), 3e3)], (0, 0, -0.05))
LEG = ([("revolute", (1, 0, 0), (0, 0, 0), 800.0), ("revolute", (0, 1, 0), (0, 0.05, 0), 600.0),
        ("revolute", (0, 1, 0), (0, 0, -0.22), 500.0)], (0, 0, -0.22))


@pytest.mark.parametrize(("spec", "q", "wrench", "rigid"), [(SCARA, [0.3, 0.9, 0.05, 0.2], [50, -80, -400, 0, 0, 5], 2),
                                                          (LEG, [0.1, 0.6, -1.2], [10, -5, 200, 0, 0, 0], 3)])
def test_scara_and_leg_equilibrium_compliance_and_stability_match_the_oracle(tmp_path, spec, q, wrench, rigid):
    from loaded_oracle import ChainOracle

    robot = stiffpin.load(chain_urdf(tmp_path, *spec, "chain"))
    wrench = np.array(wrench, float)
    result = robot.equilibrium(q, wrench=wrench, critical=True)
    assert result.rigid_motions.shape == (6, rigid) and result.stability == "stable"
    chain = robot.chain()
    oracle = ChainOracle(chain, chain.space.from_user(robot.configuration(q)[None])[0])
    u = oracle.free(wrench)
    np.testing.assert_allclose(result.placement[:3, 3], oracle.tip(u)[0], rtol=0, atol=1e-10)
    C_fd = np.empty((6, 6))
    h = 1e-4 * np.abs(wrench).max()
    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        (pp, Rp), (pm, Rm) = oracle.tip(oracle.free(wrench + e, u)), oracle.tip(oracle.free(wrench - e, u))
        C_fd[:3, k], C_fd[3:, k] = (pp - pm) / (2 * h), loaded_oracle_log3(Rp @ Rm.T) / (2 * h)
    assert np.abs(result.tangent_compliance - C_fd).max() < 1e-6 * np.abs(C_fd).max()
    # stable: the oracle's Hessian of the potential (central differences of its generalized force) is positive definite
    n = len(u)
    H = np.empty((n, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = 1e-6

        def force(v):
            J, grad = oracle.jacobian(v)
            return oracle.internal_force(v) + grad - J.T @ wrench

        H[:, k] = (force(u + e) - force(u - e)) / 2e-6
    assert np.linalg.eigvalsh(0.5 * (H + H.T))[0] > 0


def loaded_oracle_log3(R):
    import pinocchio as pin

    return pin.log3(R)


# -- the 3-RPS just below its limit point -----------------------------------------------------------


def platform_stiffness_by_the_oracle(robot, result):
    """The legs' reactions (tests/loaded_oracle.py, each leg pinned at the platform pose: MINPACK
    from the engine's leg state, its own residual the judge) summed, and their derivative over
    platform twists by central differences [N/m ...], world-aligned axes at the platform frame."""
    import pinocchio as pin
    from loaded_oracle import ChainOracle

    T = np.asarray(result.placement)
    legs, starts = [], []
    for leg in robot.legs:
        chain = leg.chain
        rest = chain.space.from_user(result.commands[None])[0]
        oracle = ChainOracle(chain, rest)
        loaded = chain.space.from_user(result.configuration[None])[0]
        legs.append(oracle)
        starts.append((pin.difference(chain.model, rest, loaded)[oracle.cols], np.asarray(result.extra["leg_wrenches"][chain.frame])))

    def reactions(p, R):
        return sum(o.pinned(p, R, *start)[1] for o, start in zip(legs, starts))

    total = reactions(T[:3, 3], T[:3, :3])
    length = robot.characteristic_length
    K = np.empty((6, 6))
    for k in range(6):
        t = np.zeros(6)
        t[k] = 1e-6 * (length if k < 3 else 1.0)
        K[:, k] = (reactions(T[:3, 3] + t[:3], pin.exp3(t[3:]) @ T[:3, :3]) - reactions(T[:3, 3] - t[:3], pin.exp3(-t[3:]) @ T[:3, :3])) / (2 * t[k])
    return total, K


@pytest.mark.slow
def test_tripod_just_below_its_limit_point_is_stable_on_its_path(tmp_path):
    """models/zoo/beam_tripod (a 3-RPS with tube legs) pressed down: its path ends at a limit point
    lambda* (the tubes give way). Just below it the engine's equilibrium is the oracle's (the legs'
    reactions sum to the load), stable, and the critical factor is lambda* / lambda; the oracle's
    platform stiffness shrinks as sqrt(lambda* - lambda) there, which places lambda* on its own."""
    from models.zoo import beam_tripod

    path = tmp_path / "tripod.urdf"
    path.write_text(beam_tripod.build())
    robot = stiffpin.load(path)
    pose = beam_tripod.reachable_pose(0.40, 0.0, 0.0)
    down = np.array([0, 0, -1e3, 0, 0, 0])
    star = robot.equilibrium(pose=pose, wrench=down, critical=True).critical
    assert star.kind == "limit point" and star.bracket[1] - star.bracket[0] < 1e-9 * star.factor
    D = np.array([robot.characteristic_length] * 3 + [1.0] * 3)
    smallest = []
    for gap in (3e-4, 12e-4):
        load = (1 - gap) * star.factor * down
        result = robot.equilibrium(pose=pose, wrench=load, critical=True)
        assert result.stability == "stable"
        assert result.critical_load_factor == pytest.approx(1 / (1 - gap), rel=1e-9)
        total, K = platform_stiffness_by_the_oracle(robot, result)
        assert np.abs(total - load).max() < 1e-6 * np.abs(load).max()
        Ks = D[:, None] * 0.5 * (K + K.T) * D[None, :]
        values = np.linalg.eigvalsh(Ks)
        assert values[0] > 0  # stable: the oracle's stiffness is positive definite
        smallest.append(values[0])
    assert smallest[1] / smallest[0] == pytest.approx(2.0, rel=0.03)  # sqrt(12e-4 / 3e-4)
    # beyond lambda* the path stops: no equilibrium is returned
    with pytest.raises(EquilibriumError, match="limit point"):
        robot.equilibrium(pose=pose, wrench=1.001 * star.factor * down)


def test_eight_leg_platform_limit_point_is_the_maximum_of_its_symmetric_path():
    """models/zoo/ups8 (eight UPS legs, two more than its degrees of freedom) pressed down at its
    centre: by its four-fold symmetry the loading path keeps x = y = roll = pitch = 0, a curve in
    (z, yaw). The oracle, written here from the legs' geometry alone: at each z the yaw where the
    legs' moment about z vanishes (brentq), the load that holds the platform there F(z) = -dE/dz
    (E the eight axial springs' energy), and its maximum (minimize_scalar): the limit load. The
    engine's critical load is that maximum (1e-9), and just below it its platform lies on the
    oracle's curve. (Issue 29 measured `critical=True` at 162 s on an 8-UPS; here about 1 s.)"""
    from scipy.optimize import minimize_scalar

    from models.zoo import path, ups8

    def point(angle_deg, radius):
        return radius * np.array([np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg)), 0.0])

    k = 1e6
    base = np.array([point(*b) for b in ups8.BASE])
    plat = np.array([point(*t) for t in ups8.PLATFORM])  # about the platform's centre
    rest = np.linalg.norm(plat + [0.0, 0.0, ups8.HEIGHT] - base, axis=1)

    def legs(z, yaw):
        c, s = np.cos(yaw), np.sin(yaw)
        p = plat @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]).T
        d = p + [0.0, 0.0, z] - base
        length = np.linalg.norm(d, axis=1)
        return d, k * (length - rest) / length, p  # leg vectors, tension per unit length, points

    def moment_about_z(z, yaw):
        d, t, p = legs(z, yaw)
        return np.sum(t * (d[:, 1] * p[:, 0] - d[:, 0] * p[:, 1]))

    def yaw_near(z, guess):
        return brentq(lambda a: moment_about_z(z, a), guess - 0.02, guess + 0.02, xtol=1e-15, rtol=1e-15)

    zs, yaws = np.linspace(ups8.HEIGHT, ups8.HEIGHT - 0.1, 201), [0.0]
    for z in zs[1:]:  # the branch from home, followed in small steps of z
        yaws.append(yaw_near(z, yaws[-1]))

    def yaw_at(z):
        return yaw_near(z, np.interp(z, zs[::-1], yaws[::-1]))

    def load_at(z):
        d, t, _ = legs(z, yaw_at(z))
        return -np.sum(t * d[:, 2])

    i = int(np.argmax([load_at(z) for z in zs]))
    top = minimize_scalar(lambda z: -load_at(z), bracket=(zs[i + 1], zs[i], zs[i - 1]), tol=1e-12)
    z_star, limit = top.x, -top.fun
    robot = stiffpin.load(path("ups8"))
    home = [0.0, 0.0, ups8.HEIGHT, 0.0, 0.0, 0.0]
    P = 1e4
    critical = robot.critical_load(pose=home, wrench=[0, 0, -P, 0, 0, 0])
    assert critical.kind == "limit point"
    assert abs(critical.factor * P - limit) < 1e-9 * limit
    below = 0.98 * limit
    result = robot.equilibrium(pose=home, wrench=[0, 0, -below, 0, 0, 0])
    assert result.stability == "stable"
    z = brentq(lambda z: load_at(z) - below, z_star, ups8.HEIGHT, xtol=1e-14)
    T = np.asarray(result.placement)
    np.testing.assert_allclose(T[:3, 3], [0.0, 0.0, z], rtol=0, atol=1e-9)
    assert np.arctan2(T[1, 0], T[0, 0]) == pytest.approx(yaw_at(z), abs=1e-9)
    assert np.abs(T[2, :2]).max() < 1e-9  # no roll, no pitch


# -- a parallel robot with one rigid leg ------------------------------------------------------------


class RigidLegOracle:
    """The platform's equilibrium with leg 1 rigid out of the plane, written here: the platform pose
    is leg 1's tip at its coordinates u (tests/loaded_oracle.py's forward kinematics), legs 2 and 3
    pinned there (the oracle's pinned solve) receive w_2, w_3, and leg 1 balances the rest,
    K u = J_1(u)^T (F - w_2 - w_3) (MINPACK on u)."""

    def __init__(self, robot, commands):
        from loaded_oracle import ChainOracle

        self.legs = [ChainOracle(leg.chain, leg.chain.space.from_user(np.asarray(commands)[None])[0]) for leg in robot.legs]
        self.guesses = [(np.zeros(len(o.cols)), np.zeros(6)) for o in self.legs[1:]]

    def others(self, u):
        p, R = self.legs[0].tip(u)
        out = []
        for i, o in enumerate(self.legs[1:]):
            self.guesses[i] = o.pinned(p, R, *self.guesses[i])
            out.append(self.guesses[i][1])
        return out

    def solve(self, wrench, u0=None):
        from scipy.optimize import root

        leg = self.legs[0]

        def residual(u):
            J, _ = leg.jacobian(u)
            return leg.internal_force(u) - J.T @ (wrench - sum(self.others(u)))

        sol = root(residual, np.zeros(len(leg.cols)) if u0 is None else u0, method="hybr", options={"xtol": 1e-14})
        assert np.abs(residual(sol.x)).max() < 1e-6 * np.abs(wrench).max()
        w2, w3 = self.others(sol.x)
        return sol.x, leg.tip(sol.x), wrench - w2 - w3


@pytest.mark.slow
def test_parallel_robot_with_a_rigid_leg_matches_finite_differences_of_an_oracle(tmp_path):
    import pinocchio as pin

    robot = stiffpin.load(rigid_leg_3rpr(tmp_path))
    pose = [0.02, -0.01, 0, 0, 0, 0.1]
    wrench = np.array([2000.0, -1000.0, 300.0, 20.0, -15.0, 30.0])
    result = robot.equilibrium(pose=pose, wrench=wrench)
    assert result.rigid_motions.shape == (6, 3) and result.stability == "stable"
    oracle = RigidLegOracle(robot, result.commands)
    u, (p, R), w1 = oracle.solve(wrench)
    np.testing.assert_allclose(result.placement[:3, 3], p, rtol=0, atol=1e-10)
    assert np.linalg.norm(pin.log3(result.placement[:3, :3] @ R.T)) < 1e-9
    # leg 1 carries the out-of-plane load (fz, mx, my) as its reaction
    np.testing.assert_allclose(result.extra["leg_wrenches"][robot.legs[0].chain.frame], w1, rtol=0, atol=1e-6 * np.abs(wrench).max())
    C_fd = np.empty((6, 6))
    for k in range(6):
        h = 1e-3 * np.abs(wrench).max()
        e = np.zeros(6)
        e[k] = h
        (_, (pp, Rp), _), (_, (pm, Rm), _) = oracle.solve(wrench + e, u), oracle.solve(wrench - e, u)
        C_fd[:3, k], C_fd[3:, k] = (pp - pm) / (2 * h), pin.log3(Rp @ Rm.T) / (2 * h)
    D = np.array([robot.characteristic_length] * 3 + [1.0] * 3)
    Cs, Cs_fd = result.tangent_compliance / D[:, None] / D[None, :], C_fd / D[:, None] / D[None, :]
    assert np.abs(Cs - Cs_fd).max() < 1e-5 * np.abs(Cs).max()
    assert np.abs(Cs[2:5]).max() < 1e-12 * np.abs(Cs).max()  # nothing moves out of the plane


# -- a tool point -----------------------------------------------------------------------------------


def test_rod_with_a_tool_point_is_a_longer_rod(rod):
    """tcp = (0.2, 0, 0): the load acts 0.2 m beyond the tip, the rod is L' = L + 0.2 long for it:
    1 / C_yy = k / L'^2 - P / L' and P_cr = k / L'."""
    longer = LENGTH + 0.2
    P = 50.0
    result = rod.equilibrium(wrench=[-P, 0, 0, 0, 0, 0], tcp=(0.2, 0, 0), critical=True)
    lateral_stiffness = 1.0 / result.tangent_compliance[1, 1]
    assert lateral_stiffness == pytest.approx(K_HINGE / longer**2 - P / longer, rel=1e-9)
    assert result.critical_load_factor * P == pytest.approx(K_HINGE / longer, rel=1e-9)
    np.testing.assert_allclose(result.placement[:3, 3], [longer, 0, 0], rtol=0, atol=1e-15)
    side = rod.equilibrium(wrench=[0, 10.0, 0, 0, 0, 0], tcp=(0.2, 0, 0))
    theta = brentq(lambda t: K_HINGE * t - 10.0 * longer * np.cos(t), 0, 1)
    np.testing.assert_allclose(side.deflection[:2], [longer * (np.cos(theta) - 1), longer * np.sin(theta)], rtol=0, atol=1e-12)
    assert side.extra["tcp"][:3] == pytest.approx([0.2, 0, 0])


def test_zero_load_at_a_tool_point_is_the_unloaded_stiffness_there():
    arm = stiffpin.load(MODELS / "planar_arm.urdf")
    q, tcp = {"shoulder": 0.3, "elbow": -0.6}, (0.05, 0.02, 0.01, 0.1, 0, 0.3)
    K = arm.stiffness(q, tcp=tcp)
    result = arm.equilibrium(q, wrench=np.zeros(6), tcp=tcp)
    assert np.abs(result.tangent_stiffness - K).max() < 1e-9 * np.abs(K).max()
    tripod = stiffpin.load(MODELS / "planar_3rpr.urdf")
    pose = [0.02, -0.01, 0, 0, 0, 0.1]
    K = np.asarray(tripod.analyze(pose=pose).at_tool(tcp).stiffness)
    result = tripod.equilibrium(pose=pose, wrench=np.zeros(6), tcp=tcp)
    assert np.abs(result.tangent_stiffness - K).max() < 1e-9 * np.abs(K).max()
    assert np.abs(result.tangent_compliance @ K - np.eye(6)).max() < 1e-8


@pytest.mark.slow
def test_parallel_load_at_a_tool_point_balances_the_legs_and_its_tangent_is_the_derivative():
    """A 3-RPR loaded at a tool point 0.1 m off its platform centre: the oracle's legs' reactions at
    the engine's pose sum to the load moved to the platform origin, (f, m + (R t) x f), with the
    deflected rotation R; the tangent compliance at the tool is the derivative of the engine's
    own equilibria (tool point displacement) over the wrench."""
    import pinocchio as pin

    robot = stiffpin.load(MODELS / "planar_3rpr.urdf")
    pose, tcp = [0.02, -0.01, 0, 0, 0, 0.1], (0.1, 0.04, 0.0)
    wrench = np.array([3000.0, -2000.0, 0.0, 0.0, 0.0, 40.0])
    result = robot.equilibrium(pose=pose, wrench=wrench, tcp=tcp)
    T_platform = result.placement @ np.linalg.inv(stiffpin.spatial.tool_offset(tcp))
    r = T_platform[:3, :3] @ np.array(tcp)
    moved = np.concatenate([wrench[:3], wrench[3:] + np.cross(r, wrench[:3])])
    from loaded_oracle import ChainOracle

    total = np.zeros(6)
    for leg in robot.legs:
        oracle = ChainOracle(leg.chain, leg.chain.space.from_user(result.commands[None])[0])
        total += oracle.pinned(T_platform[:3, 3], T_platform[:3, :3], np.zeros(len(oracle.cols)), np.asarray(result.extra["leg_wrenches"][leg.chain.frame]))[1]
    assert np.abs(total - moved).max() < 1e-6 * np.abs(wrench).max()
    plane = [0, 1, 5]
    C = np.empty((3, 3))
    for j, k in enumerate(plane):
        h = 1e-4 * np.abs(wrench).max()
        e = np.zeros(6)
        e[k] = h
        plus, minus = (robot.equilibrium(pose=pose, wrench=wrench + s * e, tcp=tcp).placement for s in (1, -1))
        d = np.concatenate([plus[:3, 3] - minus[:3, 3], pin.log3(plus[:3, :3] @ minus[:3, :3].T)]) / (2 * h)
        C[:, j] = d[plane]
    Cp = result.tangent_compliance[np.ix_(plane, plane)]
    assert np.abs(Cp - C).max() < 1e-6 * np.abs(Cp).max()


# -- joint limits -----------------------------------------------------------------------------------


def test_a_loaded_configuration_outside_the_joint_limits_is_reported(tmp_path):
    """The free pendulum (hinge limits [-3, 3] rad) pulled at 175 deg swings to 3.054 rad: the
    result says so, in the result, its dict and its description; at 150 deg nothing is reported."""
    robot = stiffpin.load(loaded_examples.hinge_urdf(tmp_path, None, LENGTH))
    angle = np.radians(175.0)
    result = robot.equilibrium(np.zeros(1), wrench=[100 * np.cos(angle), 100 * np.sin(angle), 0, 0, 0, 0])
    value, lower, upper = result.limit_violations["hinge"]
    assert value == pytest.approx(angle, abs=1e-9) and (lower, upper) == (-3.0, 3.0)
    assert "outside its limits" in result.describe() and result.as_dict()["limit_violations"]["hinge"][0] == pytest.approx(angle)
    batch = robot.equilibrium_many(np.zeros((2, 1)), wrench=[[100 * np.cos(angle), 100 * np.sin(angle), 0, 0, 0, 0], [0, 100, 0, 0, 0, 0]])
    np.testing.assert_array_equal(batch.within_limits, [False, True])
    assert not robot.equilibrium(np.zeros(1), wrench=[100 * np.cos(2.6), 100 * np.sin(2.6), 0, 0, 0, 0]).limit_violations


# -- the zoo ----------------------------------------------------------------------------------------


def zoo_names():
    """The zoo's entries without free motions (their KNOWN rank 6, or none stated)."""
    from models.zoo import entries

    return [name for name, module in entries().items() if hasattr(module, "samples") and name != "erd_arms" and module.KNOWN.get("rank", 6) == 6]


@pytest.mark.slow
@pytest.mark.parametrize("name", zoo_names())
def test_every_zoo_mechanism_under_a_small_load_deflects_as_its_linear_compliance(name):
    """Loads whose linear deflection is 1e-4 and 1e-5 of the reach: the loaded equilibrium is found
    on the path, stable, and its deflection is the unloaded compliance's C w to first order (the
    difference shrinks with the load, tenfold). Entries with free motions (rank < 6) swing on them
    by a motion the load's scale does not set (a pendulum lines up with any force): not listed."""
    from models.zoo import entries, path

    robot = stiffpin.load(path(name))
    sample = entries()[name].samples(np.random.default_rng(1), 1)
    kwargs = {"pose": sample["poses"][0]} if "poses" in sample else {"q": sample["q"][0]}
    unloaded = robot.analyze(**kwargs)
    assert unloaded.rank == 6
    H, W = np.asarray(unloaded.compliance_factor), np.asarray(unloaded.wrench_basis)
    w = W @ np.linspace(1.0, -0.6, W.shape[1])
    errors = []
    for fraction in (1e-4, 1e-5):
        load = w * (fraction * robot.characteristic_length / np.linalg.norm((H @ (H.T @ w))[:3]))
        linear = H @ (H.T @ load)
        result = robot.equilibrium(**kwargs, wrench=load)
        assert result.stable
        errors.append(np.linalg.norm(result.deflection[:3] - linear[:3]) / np.linalg.norm(linear[:3]))
    assert errors[1] < 0.02 and errors[0] / errors[1] == pytest.approx(10.0, rel=0.2)


def test_compensation_of_mechanisms_with_rigid_twists_puts_the_loaded_endpoint_on_target(tmp_path):
    """The planar 3-joint arm (rank 3) and the 3-RPR with a rigid leg: a fresh equilibrium at the
    compensated commands meets the target's position to 1e-9 m, and the commands aim off it."""
    arm = stiffpin.load(planar_chain_urdf(tmp_path, ARM_LENGTHS, ARM_K, "arm3"))
    q = np.array([0.3, -0.8, 0.6])
    target = np.asarray(arm.analyze_compliance(q).placement)
    wrench = [100.0, -300.0, 0, 0, 0, 5.0]
    done = arm.compensate(target[None], wrench, reference=q)
    again = arm.equilibrium(done.commands[0], wrench=wrench)
    assert np.linalg.norm(again.placement[:3, 3] - target[:3, 3]) < 1e-9 and done.correction[0] > 1e-3
    robot = stiffpin.load(rigid_leg_3rpr(tmp_path))
    pose = [0.02, -0.01, 0, 0, 0, 0.1]
    wrench = [2000.0, -1000.0, 300.0, 20.0, -15.0, 30.0]
    done = robot.compensate(np.array([pose]), wrench)
    again = robot.equilibrium(actuators=dict(zip(done.names, done.commands[0])), wrench=wrench, reference=robot.inverse_kinematics(pose))
    assert np.linalg.norm(again.placement[:3, 3] - np.array(pose[:3])) < 1e-9 and done.correction[0] > 1e-4


def test_critical_load_is_found_below_the_load_as_above_it(rod):
    """robot.critical_load needs no equilibrium at the load: the rod at 2.5 P_cr buckles at 0.4
    times it (the bracket below 1), at 0.25 P_cr at 4 times; a 3-RPR's equals its equilibrium's."""
    below = rod.critical_load(wrench=[-2.5 * P_CR, 0, 0, 0, 0, 0])
    assert below.factor == pytest.approx(0.4, rel=1e-9) and below.bracket[1] < 1 and below.kind == "bifurcation"
    above = rod.critical_load(wrench=[-0.25 * P_CR, 0, 0, 0, 0, 0])
    assert above.factor == pytest.approx(4.0, rel=1e-9) and above.bracket[0] > 1
    tripod = stiffpin.load(MODELS / "planar_3rpr.urdf")
    kwargs = {"pose": [0.02, -0.01, 0, 0, 0, 0.1], "wrench": [2000, -1000, 0, 0, 0, 30]}
    assert tripod.critical_load(**kwargs).factor == pytest.approx(tripod.equilibrium(**kwargs, critical=True).critical_load_factor, rel=1e-9)
