"""Loaded mode against closed forms: the axially loaded rigid link on a revolute spring (buckling),
zero load, and gravity sag to first and second order."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import stiffpin

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "scripts"))
import loaded_examples  # noqa: E402

MODELS = Path(__file__).resolve().parent.parent / "models"

#: revolute spring k [N·m/rad], link length L [m], a stiff 6-D spring at the tip [N/m, N·m/rad].
K_HINGE, LENGTH, TIP = 150.0, 0.8, 1e7


def exact_lateral_stiffness(P: float, k: float = K_HINGE) -> float:
    """The lateral stiffness [N/m] with the tip spring, P > 0 compressing.

    Potential 1/2 k th^2 + 1/2 k_t |u|^2 + P ((L + u_x) cos th - u_y sin th). At the equilibrium
    th = u_y = 0, u_x = -P / k_t: the link is L' = L - P / k_t long, and the Hessian in
    (th, u_y) is [[k - P L', -P], [-P, k_t]]; a lateral force f moves the tip by
    [L', 1] H^-1 [L', 1]^T f. As k_t -> inf this is k/L^2 - P/L.
    """
    kt = TIP
    L = LENGTH - P / kt
    det = (k - P * L) * kt - P**2
    return det / (L**2 * kt + 2 * L * P + k - P * L)


def exact_critical_load() -> float:
    """det = 0 with L' = L - P / k_t: (k - P L + P^2/k_t) k_t - P^2 = k k_t - P L k_t = 0, so k/L exactly [N]."""
    return K_HINGE / LENGTH


def hinge_urdf(tmp_path) -> Path:
    """A rigid link of length L along x on a revolute spring about z, a stiff 6-D spring at its tip
    (written by scripts/loaded_examples.py; the closed forms above are this file's own)."""
    return loaded_examples.hinge_urdf(tmp_path, K_HINGE, LENGTH, TIP)


def lateral_stiffness(result) -> float:
    """1 / C_yy: the stiffness to a lateral force, rotations free [N/m]."""
    return 1.0 / np.linalg.inv(result.tangent_stiffness)[1, 1]


@pytest.mark.parametrize("P", [0.0, 20.0, 90.0, 180.0])
def test_axially_loaded_link_lateral_stiffness_is_k_over_L2_minus_P_over_L(tmp_path, P):
    robot = stiffpin.load(hinge_urdf(tmp_path))
    compression = robot.equilibrium(wrench=[-P, 0, 0, 0, 0, 0])
    tension = robot.equilibrium(wrench=[P, 0, 0, 0, 0, 0])
    assert lateral_stiffness(compression) == pytest.approx(exact_lateral_stiffness(P), rel=1e-9)
    assert lateral_stiffness(tension) == pytest.approx(exact_lateral_stiffness(-P), rel=1e-9)
    # the rigid-link limit, within the tip spring's share (~ (k/L^2) / k_t)
    assert lateral_stiffness(compression) == pytest.approx(K_HINGE / LENGTH**2 - P / LENGTH, rel=1e-4)
    assert lateral_stiffness(tension) == pytest.approx(K_HINGE / LENGTH**2 + P / LENGTH, rel=1e-4)
    assert compression.stability == "stable" and tension.stability == "stable"


def test_link_buckles_at_k_over_L(tmp_path):
    from stiffpin.loaded import EquilibriumError

    robot = stiffpin.load(hinge_urdf(tmp_path))
    P_cr = exact_critical_load()
    # beyond P_cr the straight rod is unstable: the loading path stops at the bifurcation, no
    # off-path (unstable) equilibrium is returned
    with pytest.raises(EquilibriumError, match="bifurcation") as stop:
        robot.equilibrium(wrench=[-1.2 * P_cr, 0, 0, 0, 0, 0])
    lo, hi = stop.value.critical.bracket
    assert lo <= 1 / 1.2 <= hi * (1 + 1e-9) and hi - lo < 1e-9
    result = robot.equilibrium(wrench=[-0.3 * P_cr, 0, 0, 0, 0, 0], critical=True)
    assert result.stable
    assert result.critical_load_factor == pytest.approx(1 / 0.3, rel=1e-8)
    # in tension it never buckles
    assert robot.equilibrium(wrench=[0.3 * P_cr, 0, 0, 0, 0, 0], critical=True).critical_load_factor == np.inf


@pytest.mark.parametrize("P", [5.0, 60.0])
def test_passive_hinge_is_stiffened_by_tension_and_unstable_in_compression(tmp_path, P):
    """A rod on a free (passive) hinge: unloaded it swings freely (rank 5); pulled by P it resists
    a lateral force with the string stiffness P/L (the loaded passive-joint reduction, S = P L);
    pushed it is unstable at any load."""
    robot = stiffpin.load(loaded_examples.hinge_urdf(tmp_path, None, LENGTH, TIP))
    free = robot.equilibrium(wrench=np.zeros(6))
    assert free.tangent.rank == 5 and free.stability == "neutral"
    assert len(free.tangent.free_screws()) == 1 and free.tangent.free_screws()[0].kind == "rotation"
    pulled = robot.equilibrium(wrench=[P, 0, 0, 0, 0, 0])
    assert pulled.tangent.rank == 6 and pulled.stability == "stable"
    assert lateral_stiffness(pulled) == pytest.approx(exact_lateral_stiffness(-P, k=0.0), rel=1e-9)
    assert lateral_stiffness(pulled) == pytest.approx(P / LENGTH, rel=1e-4)
    from stiffpin.loaded import EquilibriumError

    with pytest.raises(EquilibriumError, match="bifurcation") as pushed:  # any compression: unstable from the start
        robot.equilibrium(wrench=[-P, 0, 0, 0, 0, 0], critical=True)
    assert pushed.value.critical.factor < 1e-8 and pushed.value.critical.bracket[0] == 0.0


@pytest.mark.parametrize(("name", "q"), [("planar_arm.urdf", {"shoulder": 0.3, "elbow": -0.7}),
                                        ("ur5.stiffpin.xml", {"shoulder_lift_joint": -1.0, "elbow_joint": 1.2, "wrist_2_joint": 0.5}),
                                        ("planar_3rpr.urdf", None)])
def test_zero_load_gives_the_unloaded_stiffness(name, q):
    robot = stiffpin.load(MODELS / name)
    kwargs = {"pose": [0.02, -0.01, 0, 0, 0, 0.1]} if robot.is_parallel else {"q": q}
    result = robot.equilibrium(wrench=np.zeros(6), **kwargs)
    K0 = robot.stiffness(**kwargs)
    # round-off of two different factorizations of a matrix whose condition number is ~1e5 - 1e6
    assert np.abs(result.tangent_stiffness - K0).max() < 1e-9 * np.abs(K0).max()
    assert result.tangent.rank == robot.analyze(**kwargs).rank
    assert np.abs(result.deflection).max() == 0.0


def test_ur5_gravity_sag_is_linear_to_first_order_and_the_rest_shrinks_at_second_order():
    robot = stiffpin.load(MODELS / "ur5.stiffpin.xml")
    q = {"shoulder_lift_joint": -0.9, "elbow_joint": 0.8, "wrist_1_joint": -1.5}
    chain = robot.chain()
    # The linear answer, computed here: joint torques of gravity at the commands, mapped through
    # the springs' compliance to the endpoint: dx = J_theta K_theta^-1 (-g_theta).
    import pinocchio as pin

    qm = chain.space.from_user(robot.configuration(q)[None])[0]
    data = chain.model.createData()
    g = pin.computeGeneralizedGravity(chain.model, data, qm)[chain.theta_cols]
    J_theta = chain.jacobians(robot.configuration(q)[None])[0][0]
    linear = J_theta @ np.linalg.solve(chain.K_theta, -g)
    gaps = []
    for s in (1.0, 0.5, 0.25):
        d = robot.equilibrium(q, gravity=s).deflection
        gaps.append(np.linalg.norm(d - s * linear))
        assert np.linalg.norm(d - s * linear) < 0.05 * np.linalg.norm(s * linear)
    # second order: halving the load quarters the difference
    assert gaps[0] / gaps[1] == pytest.approx(4.0, rel=0.05)
    assert gaps[1] / gaps[2] == pytest.approx(4.0, rel=0.05)


def test_platform_weight_equals_the_same_dead_force_at_the_platform(tmp_path):
    """A 3-RPR whose only mass is its platform, centred at the platform frame: its gravity
    equilibrium (Pinocchio's gravity on leg 1's chain, which carries the platform) is the
    equilibrium under the dead force (0, 0, -m g) there, tangent stiffness included."""
    text = (MODELS / "planar_3rpr.urdf").read_text()
    mass = 40.0
    inertial = (f'<inertial><origin xyz="0 0 0"/><mass value="{mass}"/>'
                '<inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.4"/></inertial>')
    text = text.replace('<link name="leg1_tip">', f'<link name="leg1_tip">{inertial}', 1)
    assert inertial in text
    path = tmp_path / "heavy_3rpr.urdf"
    path.write_text(text)
    robot = stiffpin.load(path)
    pose = [0.02, -0.01, 0, 0, 0, 0.1]
    g = float(np.linalg.norm(robot.model.gravity.linear))
    heavy = robot.equilibrium(pose=pose, gravity=True)
    pushed = robot.equilibrium(pose=pose, wrench=[0, 0, -mass * g, 0, 0, 0])
    assert heavy.deflection[2] < -1e-6  # it sags
    np.testing.assert_allclose(heavy.deflection, pushed.deflection, rtol=0, atol=1e-12)
    np.testing.assert_allclose(heavy.tangent_stiffness, pushed.tangent_stiffness, rtol=0, atol=1e-8 * np.abs(pushed.tangent_stiffness).max())


def test_a_moment_about_a_free_passive_hinge_has_no_equilibrium(tmp_path):
    """A pure moment about the passive hinge's own axis meets nothing that resists it: no
    equilibrium exists (closed form: the hinge's torque balance M = 0 cannot hold), so the solver
    must say so, not return the unbalanced rest state as "stable". A force at the tip, which the
    hinge's line carries, still has one."""
    from stiffpin.loaded.solve import EquilibriumError

    robot = stiffpin.load(loaded_examples.hinge_urdf(tmp_path, None, LENGTH, TIP))
    with pytest.raises(EquilibriumError, match="no equilibrium"):
        robot.equilibrium(np.zeros(robot.nq), wrench=[0, 0, 0, 0, 0, 5.0])
    along = robot.equilibrium(np.zeros(robot.nq), wrench=[3.0, 0, 0, 0, 0, 0])
    assert along.stable and abs(along.deflection[0] - 3.0 / TIP) < 1e-12
