"""Regressions of the defects of issue 15, each against a computation the code does not share
(mpmath at 50 digits, closed-form beam theory, the test's own sums)."""

from __future__ import annotations

import math
from pathlib import Path

import mpmath
import numpy as np
import pytest
from urdf_texts import SPREAD_CHAIN

import stiffpin
from stiffpin import metrics
from stiffpin.analysis import StiffnessResult
from stiffpin.exceptions import AnnotationError
from stiffpin.report import format_result

MODELS = Path(__file__).resolve().parent.parent / "models"

mpmath.mp.dps = 50


def _mp_eig(S):
    values = mpmath.eigsy(mpmath.matrix(S.tolist()))[0]
    return np.array(sorted(float(v) for v in values))


@pytest.mark.parametrize("seed", range(5))
def test_three_legs_through_the_centre_keep_their_translational_stiffness(seed):
    # Three axial (S-P-S) legs whose lines pass through the reference point: the platform turns
    # freely about it (rank 3) and a pure force meets K_tt = sum k_i u_i u_i^T. The leg moments
    # p_i x u_i are zero up to round-off; the old Schur complement inverted that round-off and
    # gave 0, 0, 0 (the tripod) or 0, 0, 2e6 (skewed legs).
    rng = np.random.default_rng(seed)
    u = rng.standard_normal((3, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    k = np.exp(rng.uniform(np.log(1e5), np.log(3e6), 3))
    p = u * rng.uniform(0.2, 0.6, (3, 1))  # attachment points on the leg lines
    W = np.stack([np.concatenate([u[i], np.cross(p[i], u[i])]) for i in range(3)], axis=1)  # (6, 3)
    K = (W * k) @ W.T
    ref = _mp_eig(sum(k[i] * np.outer(u[i], u[i]) for i in range(3)))
    # The result a parallel robot builds from its legs' wrenches (its legs' resisted wrenches W).
    result = StiffnessResult.build(stiffness=K, wrench_basis=W, frame="platform", axes="world", method="auto",
                                   characteristic_length=0.5, placement=np.eye(4))
    assert result.rank == 3
    np.testing.assert_allclose(result.translational_stiffness()[0], ref, rtol=1e-10)
    np.testing.assert_allclose(result.deflection([1.0, 2.0, -1.0, 0, 0, 0])[:3], np.linalg.solve(K[:3, :3], [1.0, 2.0, -1.0]), rtol=1e-10)
    # The kernel itself, batched.
    D = np.array([0.5] * 3 + [1.0] * 3)
    U, rank = metrics.wrench_spaces(W[None], D)
    assert rank[0] == 3
    values, _ = metrics.schur_principal(K[None], "translational", D, U, rank)
    np.testing.assert_allclose(values[0], ref, rtol=1e-10)
    assert values[0].min() > 0
    rv, _ = metrics.schur_principal(K[None], "rotational", D, U, rank)
    np.testing.assert_array_equal(rv[0], 0.0)  # every rotation about the centre is free


@pytest.mark.parametrize(("k", "s"), [(1e-2, 1e16), (1e-2, 1e12), (1e3, 1e7), (1e-100, 1e-90), (1e90, 1e100)])
def test_springs_across_the_range_give_principal_stiffnesses_and_deflections_of_mpmath(k, s, load_urdf):
    # Joint springs of 1e-2 with a link spring of 1e16 were "rank 6" with principal stiffnesses
    # printed as 0 and a deflection of (124.6, 0, 0) m against the compliance's (-125.5, -4114.5, 0).
    robot = load_urdf(SPREAD_CHAIN.format(k=k, s=s))
    q = {"j1": 0.3, "j2": -0.7, "j3": 1.1}
    w = np.array([1.0, -2.0, 0.5, 0.3, -0.1, 0.2]) * min(1.0, 1e50 / max(k, s) ** 0.5)
    result = robot.analyze(q, wrench=w)
    J = mpmath.matrix(np.asarray(result.J_theta).tolist())
    Cm = J * mpmath.diag([1 / mpmath.mpf(float(v)) for v in np.diag(result.K_theta)]) * J.T
    C = np.array(Cm.tolist(), dtype=float)
    t_ref = np.array((Cm * mpmath.matrix(w.tolist())).tolist(), dtype=float)[:, 0]
    np.testing.assert_allclose(result.deflection(), t_ref, rtol=0, atol=1e-12 * np.abs(t_ref).max())
    np.testing.assert_allclose(result.deflection(), np.asarray(result.compliance) @ w, rtol=0, atol=1e-12 * np.abs(t_ref).max())
    for block, idx in (("translational", slice(0, 3)), ("rotational", slice(3, 6))):
        values = (result.translational_stiffness() if block == "translational" else result.rotational_stiffness())[0]
        ref = np.sort(1 / _mp_eig(C[idx, idx]))
        np.testing.assert_allclose(values, ref, rtol=1e-9)
        assert values.min() > 0
    # The 6-D principal stiffnesses of D K D, against mpmath's K = C^-1.
    D = np.array([robot.characteristic_length] * 3 + [1.0] * 3)
    Ks = mpmath.diag(D.tolist()) * Cm**-1 * mpmath.diag(D.tolist())
    ref6 = np.array(sorted(float(v) for v in mpmath.eigsy(0.5 * (Ks + Ks.T))[0]))  # in 50 digits, never rounded to float first
    np.testing.assert_allclose(result.principal_stiffnesses()[0], ref6, rtol=1e-9)
    text = format_result(result)
    assert "condition inf" not in text and result.rank == 6 and math.isfinite(result.condition)


def test_a_small_principal_stiffness_prints_small(load_urdf):
    result = load_urdf(SPREAD_CHAIN.format(k=1e-2, s=1e16)).analyze({"j1": 0.3, "j2": -0.7, "j3": 1.1})
    text = format_result(result)
    small = result.translational_stiffness()[0][0]
    assert small < 1 and f"{small:.4g}" in text
    # The stiff link spring's share of the energy is about 3e-16: printed so, not as 0.0%.
    text = format_result(load_urdf(SPREAD_CHAIN.format(k=1e-2, s=1e16)).analyze({"j1": 0.3, "j2": -0.7, "j3": 1.1}, wrench=[1, -2, 0.5, 0.3, -0.1, 0.2]))
    shares = text.split("share of stored energy: ")[1].split("\n")[0]
    assert "flex" in shares and "flex 0.0%" not in shares and "e-1" in shares


def test_a_tiny_axis_is_refused_in_one_line_and_a_short_one_is_normalised(load_urdf, tmp_path):
    # <axis xyz="1e-200 0 0"/> passed "non-zero"; Pinocchio's normalisation underflowed and every
    # entry of K came out 3.426.
    text = SPREAD_CHAIN.format(k=1e3, s=1e7)
    tiny = text.replace('<axis xyz="1 0 0"/>', '<axis xyz="1e-200 0 0"/>')
    path = tmp_path / "tiny.urdf"
    path.write_text(tiny)
    with pytest.raises(AnnotationError, match="axis") as info:
        stiffpin.load(path)
    assert "\n" not in str(info.value) and str(path) in str(info.value)
    short = load_urdf(text.replace('<axis xyz="1 0 0"/>', '<axis xyz="1e-5 0 0"/>'))
    unit = load_urdf(text)
    q = {"j1": 0.3, "j2": -0.7, "j3": 1.1}
    K1, K2 = unit.stiffness(q), short.stiffness(q)
    assert np.abs(K1 - K2).max() <= 1e-13 * np.abs(K1).max()


BEAM_CHAIN = """<?xml version="1.0"?>
<robot name="beam_chain">
  <link name="base"/><link name="arm"/><link name="tool"/>
  <joint name="pivot" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="{L!r} 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tj" type="fixed"><parent link="arm"/><child link="tool"/><origin xyz="{d!r} 0 0"/></joint>
  <stiffpin>
    <joint name="pivot" stiffness="{kj!r}"/>
    <spring name="tube" link="base"><origin xyz="{L!r} 0 0"/>
      <beam length="{L!r}" E="{E!r}" G="{G!r}" section="circle" diameter="{dia!r}"/></spring>
    <endpoint frame="tool"/>
  </stiffpin>
</robot>
"""


def test_a_beam_chain_matches_closed_form_beam_theory(load_urdf):
    # A cantilever tube clamped at the base along x, its free end at the pivot (the spring frame
    # at the beam's end, the pivot its child); a revolute about z with spring kj; the tool d
    # beyond. Euler-Bernoulli at the beam's end: axial L/EA, torsion L/GJ, bending in each plane
    # [[L^3/3EI, L^2/2EI], [L^2/2EI, L/EI]]. Carried to the tool by the rigid offset d along x.
    L, d, E, G, dia, kj = 0.5, 0.2, 70e9, 26e9, 0.04, 3e4
    A, I = math.pi * dia**2 / 4, math.pi * dia**4 / 64
    Jt = 2 * I
    Cb = np.zeros((6, 6))
    Cb[0, 0] = L / (E * A)
    Cb[3, 3] = L / (G * Jt)
    for v, r, sign in ((1, 5, 1), (2, 4, -1)):  # y with rz, z with ry
        Cb[v, v] = L**3 / (3 * E * I)
        Cb[r, r] = L / (E * I)
        Cb[v, r] = Cb[r, v] = sign * L**2 / (2 * E * I)
    # A twist (v, w) at the beam's end is (v + w x r, w) at the tool, r = (d, 0, 0).
    r = np.array([d, 0, 0])
    T = np.eye(6)
    T[:3, 3:] = -np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])  # w x r = -[r]x w
    C_ref = T @ Cb @ T.T
    jz = np.array([0, d, 0, 0, 0, 1.0])  # the pivot's column at the tool (rotation about z at the pivot)
    C_ref += np.outer(jz, jz) / kj
    robot = load_urdf(BEAM_CHAIN.format(L=L, d=d, E=E, G=G, dia=dia, kj=kj))
    C = np.linalg.inv(robot.stiffness({"pivot": 0.0}))  # the stiffness's inverse: runs before issue 15 too
    np.testing.assert_allclose(C, C_ref, rtol=0, atol=1e-10 * np.abs(C_ref).max())
    np.testing.assert_allclose(robot.compliance({"pivot": 0.0}), C_ref, rtol=0, atol=1e-10 * np.abs(C_ref).max())


def test_a_beam_whose_stiffness_leaves_the_range_is_refused(load_urdf):
    # E = 1e300 with G in proportion: well conditioned, but eigenvalues near 1e290 reached the
    # engine ("rank 6" with a 0 N/m principal stiffness).
    text = BEAM_CHAIN.format(L=0.5, d=0.2, E=1e300, G=0.37e300, dia=0.04, kj=3e4)
    with pytest.raises(AnnotationError, match="after conversion"):
        load_urdf(text)


def test_a_link_frame_and_its_joint_frame_at_one_point_have_one_stiffness():
    # On the shipped UR5, elbow_joint and forearm_link (same point) gave rx compliance 7.6e-6
    # and 3.3e-5: the forearm spring (at the wrist 1 axis) moved the forearm link's own frame.
    robot = stiffpin.load(str(MODELS / "ur5.stiffpin.xml"))
    q = {"shoulder_lift_joint": -1.0, "elbow_joint": 1.2, "wrist_1_joint": -0.5}
    for joint_frame, link_frame in (("elbow_joint", "forearm_link"), ("wrist_1_joint", "wrist_1_link")):
        a, b = np.linalg.inv(robot.stiffness(q, frame=joint_frame)), np.linalg.inv(robot.stiffness(q, frame=link_frame))
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-14 * np.abs(a).max())


def _pynite_tool_compliance(L, d, e, E, G, dia, kj):
    """The beam chain as a PyNite frame model (Euler-Bernoulli members, no shear): the tube
    N0-N1 clamped at N0; the sprung pivot as a short member N1-N1z along its axis (z) whose
    torsion G J / e carries the joint's compliance 1/kj, everything else about it rigid; a rigid
    member to the tool N2. Column j of the compliance is the tool's displacement under a unit
    load j there [m, rad per N, N·m]."""
    from Pynite import FEModel3D

    A, I = math.pi * dia**2 / 4, math.pi * dia**4 / 64
    big = 1e5  # rigid: a hundred thousand times the tube's stiffness
    model = FEModel3D()
    model.add_material("tube", E, G, E / (2 * G) - 1, 1.0)
    model.add_material("rigid", E * big, G * big, E / (2 * G) - 1, 1.0)
    model.add_section("tube", A, I, I, 2 * I)
    model.add_section("rigid", A, I, I, 2 * I)
    # G_j J_j / e = kj with the joint member's own shear modulus G * big: J_j = kj e / (G big).
    model.add_section("joint", A, I, I, kj * e / (G * big))
    for name, xyz in (("N0", (0, 0, 0)), ("N1", (L, 0, 0)), ("N1z", (L, 0, e)), ("N2", (L + d, 0, e))):
        model.add_node(name, *xyz)
    model.add_member("tube", "N0", "N1", "tube", "tube")
    model.add_member("joint", "N1", "N1z", "rigid", "joint")
    model.add_member("arm", "N1z", "N2", "rigid", "rigid")
    model.def_support("N0", True, True, True, True, True, True)
    directions = ("FX", "FY", "FZ", "MX", "MY", "MZ")
    for j, direction in enumerate(directions):
        model.add_node_load("N2", direction, 1.0, case=f"c{j}")
        model.add_load_combo(f"c{j}", {f"c{j}": 1.0})
    model.analyze_linear(check_stability=False, check_statics=False)
    node = model.nodes["N2"]
    C = np.zeros((6, 6))
    for j in range(6):
        combo = f"c{j}"
        C[:, j] = [node.DX[combo], node.DY[combo], node.DZ[combo], node.RX[combo], node.RY[combo], node.RZ[combo]]
    return C


@pytest.mark.slow
def test_a_beam_chain_matches_a_pynite_frame_model(load_urdf):
    # The finite-element model's rigid members are 1e5 times the tube: its compliance carries
    # about 1e-5 of theirs (measured 5e-6 on the rotational diagonal), hence rtol 2e-5.
    L, d, e, E, G, dia, kj = 0.5, 0.2, 0.05, 70e9, 26e9, 0.04, 3e4
    text = BEAM_CHAIN.format(L=L, d=d, E=E, G=G, dia=dia, kj=kj).replace(f'<origin xyz="{d!r} 0 0"/>', f'<origin xyz="{d!r} 0 {e!r}"/>')
    robot = load_urdf(text)
    C_fea = _pynite_tool_compliance(L, d, e, E, G, dia, kj)
    C = robot.compliance({"pivot": 0.0})
    np.testing.assert_allclose(C, C_fea, rtol=2e-5, atol=1e-7 * np.abs(C_fea).max())
    # The arm link's own frame sits at the pivot, the beam's end: one stiffness with the joint's.
    np.testing.assert_allclose(robot.compliance({"pivot": 0.0}, frame="arm"), robot.compliance({"pivot": 0.0}, frame="pivot"), rtol=0, atol=1e-20)


def test_a_spring_on_a_leaf_link_is_refused_naming_the_link_that_carries_it(load_urdf):
    # A link spring moves its link's children only: on a leaf link it would move nothing.
    text = BEAM_CHAIN.format(L=0.5, d=0.2, E=70e9, G=26e9, dia=0.04, kj=3e4).replace('link="base"><origin', 'link="tool"><origin')
    with pytest.raises(AnnotationError, match="'tool' has no child joint.*put it on 'arm'"):
        load_urdf(text)
