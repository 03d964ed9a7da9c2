"""The stiffness matrix as a formula (stiffpin.symbolic).

Reference values:

- eqs. (10) and (11) of Klimchik et al. 2012, typed in below from the paper, with K11 the leg's
  axial stiffness (actuator k_a and leg spring k_tz in series), d_a = R - r, d_b = R/2 - r and
  L the leg length (case A: L^2 = d_a^2 + h^2; case B: L^2 = R^2 - R r + r^2 + h^2);
- the closed forms of section IV.B's trivial and quasi-trivial passive joints, derived in the
  docstrings of the tests that use them;
- the numeric engine (``stiffpin.load(...).stiffness``), at random numbers.
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import stiffpin
from stiffpin import symbolic as S
from stiffpin.cli import main

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"
sys.path.insert(0, str(ROOT / "scripts"))

import make_gough  # noqa: E402

RTOL = 1e-10
R, r, h, L = S.R_SYM, S.r_SYM, S.h_SYM, S.L_SYM


def paper_matrix(case: str) -> sp.Matrix:
    """Eq. (10) (case A) or eq. (11) (case B) as printed, in the symbolic model's symbols."""
    K11 = S.axial_stiffness()
    da, db = R - r, R / 2 - r
    d, xx, rz = (da, da**2, 0) if case == "A" else (db, da**2 + R * r, sp.Rational(3, 2) * r**2 * R**2)
    M = sp.Matrix(
        [
            [xx, 0, 0, 0, r * h * d, 0],
            [0, xx, 0, -r * h * d, 0, 0],
            [0, 0, 2 * h**2, 0, 0, 0],
            [0, -r * h * d, 0, r**2 * h**2, 0, 0],
            [r * h * d, 0, 0, 0, r**2 * h**2, 0],
            [0, 0, 0, 0, 0, rz],
        ]
    )
    return 3 * K11 / L**2 * M


@pytest.fixture(scope="module")
def gough_formulas():
    """K_C of both generator files, as formulas (computed once: a few seconds each)."""
    out = {}
    for case in ("A", "B"):
        model = S.gough_model(stiffpin.load(ROOT / "models" / f"gough_{case.lower()}.urdf"), case)
        out[case] = (model, S.stiffness(model))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("case", ["A", "B"])
def test_gough_formula_minus_the_papers_equation_simplifies_to_zero(gough_formulas, case):
    model, K = gough_formulas[case]
    difference = (K - paper_matrix(case)).applyfunc(lambda e: S.reduce_radicals(e, model.radicals))
    assert difference == sp.zeros(6, 6)
    assert K.free_symbols <= {R, r, h, S.K_ACTUATOR, S.K_SPRING[2]}  # only K11's two springs matter


def test_case_a_formula_has_rank_3_for_every_geometry_and_case_b_rank_6(gough_formulas):
    """Case A's 2x2 blocks [[d_a^2, r h d_a], [r h d_a, r^2 h^2]] are singular for every R, r, h
    and its z-rotation row is zero: rank 3 (the three free rotations the README shows)."""
    K_A, K_B = gough_formulas["A"][1], gough_formulas["B"][1]
    assert K_A[5, :] == sp.zeros(1, 6)
    assert K_A.rank(simplify=True) == 3
    assert K_B.rank(simplify=True) == 6


@pytest.mark.parametrize("case", ["A", "B"])
def test_gough_formula_at_random_geometries_equals_the_numeric_engine(gough_formulas, tmp_path, case):
    rng = np.random.default_rng(9 if case == "A" else 11)
    _, K = gough_formulas[case]
    for i in range(3):
        Rv, rv, hv = rng.uniform(0.3, 1.0), rng.uniform(0.1, 0.6), rng.uniform(0.5, 1.5)
        k_act = float(np.exp(rng.uniform(np.log(1e5), np.log(1e7))))
        # Translational [N/m] and rotational [N·m/rad] leg-spring values about the generator's.
        t = np.exp(rng.uniform(np.log(1e6), np.log(1e8), 2))
        w = np.exp(rng.uniform(np.log(1e3), np.log(1e5), 2))
        spring = (t[0], t[0], t[1], w[0], w[0], w[1])  # x, y alike (the generator's legs)
        path = tmp_path / f"gough_{case}_{i}.urdf"
        path.write_bytes(make_gough.build(case, Rv, rv, hv, k_act, spring))
        robot = stiffpin.load(path)
        model = S.gough_model(robot, case)  # reads R, r, h and the stiffnesses back from the file
        numeric = robot.stiffness()  # the home pose: the files close at q = 0
        assert S.relative_difference(S.evaluate(K, model.numeric_values()), numeric) < RTOL


def test_gough_model_rejects_a_file_of_the_other_case():
    with pytest.raises(stiffpin.StiffpinError, match="not a Stewart-Gough case B file"):
        S.gough_model(stiffpin.load(ROOT / "models" / "gough_a.urdf"), "B")


ARM_SYMBOLS = sp.symbols("l_1 l_2 k_1 k_2 k_ax k_b k_t k_r", positive=True)


def arm_model():
    l1, l2, k1, k2, k_ax, k_b, k_t, k_r = ARM_SYMBOLS
    robot = stiffpin.load(ROOT / "models" / "planar_arm.urdf")
    numbers = {0.5: l1, 0.4: l2, 0.2: l2 / 2, 2e4: k1, 1e4: k2, 1.3e8: k_ax, 1.5e6: k_b, 3.8e3: k_t, 5e3: k_r}
    return robot, S.symbolic_model(robot, numbers)


@pytest.mark.slow
def test_planar_arm_formula_in_its_elbow_angle_equals_the_numeric_engine_at_random_angles():
    robot, model = arm_model()
    theta = sp.Symbol("theta_2", real=True)
    K = S.stiffness(model, {"elbow": theta})
    values = model.numeric_values()
    rng = np.random.default_rng(3)
    for angle in rng.uniform(-2.5, 2.5, 4):
        at = S.evaluate(K, {**values, theta: angle})
        assert S.relative_difference(at, robot.stiffness({"elbow": angle})) < RTOL


def test_planar_arm_formula_scales_with_every_spring_as_the_numeric_engine_does(tmp_path):
    """Random stiffness values: the formula at them against the numeric engine on a file
    carrying them (the arm's text with its numbers replaced)."""
    robot, model = arm_model()
    K = S.stiffness(model)
    text = (ROOT / "models" / "planar_arm.urdf").read_text()
    rng = np.random.default_rng(5)
    k1, k2, k_ax, k_b, k_t, k_r = (float(x) for x in np.exp(rng.uniform(np.log(1e3), np.log(1e8), 6)))
    for old, value in (
        ('stiffness="2.0e4"', f'stiffness="{k1!r}"'),
        ('stiffness="1.0e4"', f'stiffness="{k2!r}"'),
        ('diagonal="1.3e8 1.5e6 1.5e6 3.8e3 5.0e3 5.0e3"', f'diagonal="{k_ax!r} {k_b!r} {k_b!r} {k_t!r} {k_r!r} {k_r!r}"'),
    ):
        assert old in text
        text = text.replace(old, value)
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    values = dict(zip(ARM_SYMBOLS, (0.5, 0.4, k1, k2, k_ax, k_b, k_t, k_r)))
    assert S.relative_difference(S.evaluate(K, values), stiffpin.load(path).stiffness()) < RTOL


def axis_aligned_chain(rng: np.random.Generator, n: int = 5) -> str:
    """A random serial chain whose joint axes, origin rotations (rpy multiples of pi/2) and
    spring frame are axis-aligned, with random short-decimal offsets, two passive joints, the
    rest sprung, and one coupled 6-D spring on a random link: exact numbers stay small."""
    roles = rng.permutation(["passive"] * 2 + ["sprung"] * (n - 2))
    lines, ann, parent = ['<robot name="aligned">', '<link name="base"/>'], [], "base"
    for i in range(n):
        kind = str(rng.choice(["revolute", "prismatic"]))
        axis = np.zeros(3)
        axis[rng.integers(3)] = rng.choice([-1.0, 1.0])
        xyz, rpy = np.round(rng.uniform(-0.4, 0.4, 3), 2), rng.integers(-2, 3, 3) * np.pi / 2
        lines += [
            f'<link name="l{i}"/><joint name="j{i}" type="{kind}"><parent link="{parent}"/><child link="l{i}"/>',
            f'<origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/><axis xyz="{fmt(axis)}"/><limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>',
        ]
        stiff = float(np.round(rng.uniform(1e3, 1e5)))
        ann.append(f'<joint name="j{i}" passive="true"/>' if roles[i] == "passive" else f'<joint name="j{i}" stiffness="{stiff!r}"/>')
        parent = f"l{i}"
    Q, _ = np.linalg.qr(rng.standard_normal((6, 6)))
    K = np.round((Q * np.exp(rng.uniform(np.log(1e4), np.log(1e6), 6))) @ Q.T, 0)
    lines += [
        f'<link name="tool"/><joint name="tj" type="fixed"><parent link="{parent}"/><child link="tool"/>',
        f'<origin xyz="0.1 -0.2 0.3" rpy="0 {np.pi / 2!r} 0"/></joint><stiffpin version="1">',
        *ann,
        f'<spring name="flex" link="l{rng.integers(n)}"><origin xyz="0.05 0.1 -0.15" rpy="{np.pi / 2!r} 0 {np.pi!r}"/>',
        f'<stiffness matrix="{fmt(np.triu(K) + np.triu(K, 1).T)}"/></spring><endpoint frame="tool"/></stiffpin></robot>',
    ]
    return "\n".join(lines)


def fmt(values) -> str:
    return " ".join(repr(float(v)) for v in np.ravel(values))


def test_random_axis_aligned_chains_equal_the_numeric_engine(load_urdf):
    """The generic symbolic kinematics (any joint order, axis signs, origin rotations, spring
    frames, passive joints anywhere) against Pinocchio through the numeric engine, at zero and at
    a random configuration (angles multiples of pi/2, so that the numbers stay exact and small;
    a symbolic angle is checked on the planar arm above)."""
    rng = np.random.default_rng(2026)
    for _ in range(8):
        robot = load_urdf(axis_aligned_chain(rng))
        model = S.symbolic_model(robot)
        assert S.relative_difference(S.evaluate(S.stiffness(model, simplify=False), {}), robot.stiffness()) < RTOL
        q = {
            name: float(rng.integers(-2, 3) * np.pi / 2) if j.type == "revolute" else float(np.round(rng.uniform(-0.2, 0.2), 2))
            for name, j in model.joints.items()
            if j.type in ("revolute", "prismatic")
        }
        K = S.stiffness(model, q, simplify=False)
        assert S.relative_difference(S.evaluate(K, {}), robot.stiffness(q)) < RTOL


# -- section IV.B: trivial and quasi-trivial passive joints --------------------------------------

SPRING = sp.Matrix(6, 6, lambda i, j: sp.Symbol(f"s_{min(i, j) + 1}{max(i, j) + 1}"))
UNIT = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}


def one_joint_chain(load_urdf, joint_type: str, axis: str, offset: str):
    """A passive joint, then a rigid link of length 0.7 [m] along ``offset`` to the tool, where a
    6-D spring with the generic symmetric stiffness SPRING (world-aligned axes) sits (on the link
    arm at the tool's point: a link spring moves its link's children, not its own frame). The spring
    alone gives K_C^0 = SPRING at the tool (J_theta = I), so K_C is one step of eq. (7)/(8)."""
    ox, oy, oz = (0.7 * c for c in UNIT[offset])
    urdf = f"""<robot name="one_joint">
      <link name="base"/><link name="arm"/><link name="tool"/>
      <joint name="pivot" type="{joint_type}"><parent link="base"/><child link="arm"/>
        <axis xyz="{" ".join(map(str, UNIT[axis]))}"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="tool_joint" type="fixed"><parent link="arm"/><child link="tool"/><origin xyz="{ox} {oy} {oz}"/></joint>
      <stiffpin version="1"><joint name="pivot" passive="true"/>
        <spring name="flex" link="arm"><origin xyz="{ox} {oy} {oz}"/><stiffness diagonal="1 2 3 4 5 6"/></spring><endpoint frame="tool"/></stiffpin>
    </robot>"""
    robot = load_urdf(urdf)
    return S.symbolic_model(robot, {0.7: L, "spring/flex/stiffness": SPRING})


@pytest.mark.parametrize(("axis", "offset"), [pair for pair in itertools.product("xyz", "xyz") if pair[0] != pair[1]])
def test_quasi_trivial_revolute_offset_by_L_gives_its_closed_form(load_urdf, axis, offset):
    """Section IV.B (iii): a revolute joint about e_a whose axis passes at distance L from the
    reference point, the reference point being at +L e_d from the joint (d != a).

    Its J_q column is the twist at the reference point of a unit rotation about the axis:
    [e_a x (L e_d); e_a]. So u = K0 J_q = L K0[:, t] * sign + K0[:, 3 + a] picks two columns of
    K0: with e_a x e_d = sign * e_t (t the third axis), u = sign L K_{:,t} + K_{:,3+a} and
    mu = J_q^T u = L^2 K_tt + 2 sign L K_{t,3+a} + K_{3+a,3+a}; eq. (7) gives
    K_C = K0 - u u^T / mu, entry by entry

        K_jk - (sign L K_jt + K_j,3+a)(sign L K_kt + K_k,3+a) / (L^2 K_tt + 2 sign L K_t,3+a + K_3+a,3+a).
    """
    model = one_joint_chain(load_urdf, "revolute", axis, offset)
    K = S.stiffness(model, simplify=False)
    a, d = "xyz".index(axis), "xyz".index(offset)
    cross = sp.Matrix(UNIT[axis]).cross(sp.Matrix(UNIT[offset]))
    t = next(i for i in range(3) if cross[i] != 0)
    sign = cross[t]
    K0 = SPRING

    def u(j):
        return sign * L * K0[j, t] + K0[j, 3 + a]

    mu = L**2 * K0[t, t] + 2 * sign * L * K0[t, 3 + a] + K0[3 + a, 3 + a]
    closed = sp.Matrix(6, 6, lambda j, k: K0[j, k] - u(j) * u(k) / mu)
    assert (K - closed).applyfunc(sp.cancel) == sp.zeros(6, 6)
    assert d != a


@pytest.mark.parametrize(
    ("joint_type", "axis", "offset", "p"),
    [
        ("revolute", "z", "z", 5),  # (ii) a revolute through the reference point, about z: e_6
        ("revolute", "x", "x", 3),  # about x, the reference point on the axis: e_4
        ("prismatic", "y", "x", 1),  # (i) a prismatic joint anywhere, along y: e_2
        ("prismatic", "z", "y", 2),
    ],
)
def test_trivial_joint_gives_eq_8_and_frees_its_row_and_column(load_urdf, joint_type, axis, offset, p):
    """Section IV.B (i), (ii): J_q is the identity's column e_p (a revolute through the reference
    point: [e_a x 0; e_a]; a prismatic joint: [e_a; 0]), so eq. (7) with u = K0 e_p and
    mu = K0_pp is eq. (8), K_jk - K_jp K_pk / K_pp, whose row and column p vanish."""
    model = one_joint_chain(load_urdf, joint_type, axis, offset)
    K = S.stiffness(model, simplify=False)
    closed = sp.Matrix(6, 6, lambda j, k: SPRING[j, k] - SPRING[j, p] * SPRING[p, k] / SPRING[p, p])
    assert (K - closed).applyfunc(sp.cancel) == sp.zeros(6, 6)
    assert K[p, :].applyfunc(sp.cancel) == sp.zeros(1, 6)


def test_quasi_trivial_closed_form_at_numbers_equals_the_numeric_engine(load_urdf):
    """The same one-joint chain, numbers in: the formula at the file's L and diagonal."""
    model = one_joint_chain(load_urdf, "revolute", "x", "z")
    K = S.stiffness(model)
    values = {L: 0.7, **{SPRING[i, j]: (float(i + 1) if i == j else 0.0) for i in range(6) for j in range(6)}}
    assert S.relative_difference(S.evaluate(K, values), model.robot.stiffness()) < RTOL


# -- canonical forms and the command line --------------------------------------------------------


def test_reduce_radicals_makes_identities_of_square_roots_exactly_zero():
    x = sp.Symbol("x", positive=True)
    assert S.reduce_radicals(1 / L - L / (R**2 + h**2), {L: R**2 + h**2}) == 0
    assert S.reduce_radicals((sp.sqrt(3) * x + 1) * (sp.sqrt(3) * x - 1) - 3 * x**2 + 1) == 0
    assert S.reduce_radicals(1 / (1 + sp.sqrt(3)) - (sp.sqrt(3) - 1) / 2) == 0
    assert S.reduce_radicals(1 / L, {L: R**2 + h**2}) != 0


@pytest.mark.slow
def test_cli_symbolic_prints_eq_10_as_text_and_latex(capsys):
    assert main(["symbolic", str(MODELS / "gough_a.urdf"), "--gough", "A"]) == 0
    out = capsys.readouterr().out
    assert "K_C = 3*k_a*k_tz/(L**2*(k_a + k_tz)) *" in out
    assert r"\frac{3 k_{a} k_{tz}}{L^{2} \left(k_{a} + k_{tz}\right)} \left[\begin{matrix}" in out
    check = float(out.rsplit("engine to ", 1)[1].split()[0])
    assert check < 1e-12


@pytest.mark.slow
def test_cli_symbolic_with_a_symbolic_joint_angle_and_named_numbers(capsys):
    argv = [
        "symbolic",
        str(MODELS / "planar_arm.urdf"),
        "--q",
        "elbow=theta_2",
        "--symbol",
        "0.5=l_1",
        "0.4=l_2",
        "0.2=l_2/2",
        "--format",
        "latex",
    ]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert r"\cos{\left(\theta_{2} \right)}" in out and "l_{1}" in out and "check:" not in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["symbolic", str(MODELS / "planar_arm.urdf"), "--gough", "A"], "not a Stewart-Gough case A file"),
        (["symbolic", str(MODELS / "planar_arm.urdf"), "--q", "elbow=__import__"], "not a number, a symbol name"),
        (["symbolic", str(MODELS / "planar_arm.urdf"), "--symbol", "half=l"], "--symbol takes NUMBER=NAME"),
        (["symbolic", str(MODELS / "planar_arm.urdf"), "--q", "wrist=1"], "unknown joint 'wrist'"),
    ],
)
def test_cli_symbolic_bad_input_is_one_line_and_status_2(capsys, argv, message):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
