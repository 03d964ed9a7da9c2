"""The Stewart-Gough platforms of ``scripts/make_gough.py`` in R, r, h, L and their stiffnesses.

:func:`gough_model` recognises a generator file (structure, attachment points, stiffnesses)
and rewrites its origins from the generator's geometry with symbols, so that
:func:`~stiffpin.symbolic.stiffness` gives eqs. (10) and (11) of the paper.
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp

from stiffpin.exceptions import ConfigurationError, StiffpinError
from stiffpin.symbolic.algebra import transform
from stiffpin.symbolic.model import SymbolicModel, symbolic_model, urdf_joints

R_SYM, r_SYM, h_SYM, L_SYM = sp.symbols("R r h L", positive=True)
K_ACTUATOR = sp.Symbol("k_a", positive=True)
K_SPRING = sp.symbols("k_tx k_ty k_tz k_rx k_ry k_rz", positive=True)


def gough_points(case: str):
    """Base and platform attachment points of ``scripts/make_gough.py`` as SymPy 3-vectors in
    R, r, h (same angles, same leg order).
    """
    if case == "A":
        angles = [sp.pi * i / 3 for i in range(6)]
        base = [sp.Matrix([R_SYM * sp.cos(a), R_SYM * sp.sin(a), 0]) for a in angles]
        top = [sp.Matrix([r_SYM * sp.cos(a), r_SYM * sp.sin(a), h_SYM]) for a in angles]
    elif case == "B":
        base, top = [], []
        for k in range(3):
            b = 2 * sp.pi * k / 3
            for side in (-1, 1):
                t = b + side * sp.pi / 3
                base.append(sp.Matrix([R_SYM * sp.cos(b), R_SYM * sp.sin(b), 0]))
                top.append(sp.Matrix([r_SYM * sp.cos(t), r_SYM * sp.sin(t), h_SYM]))
    else:
        raise ConfigurationError(f"Stewart-Gough case must be A or B, not {case!r}")
    return base, top


def leg_frame(u: sp.Matrix, length: sp.Expr) -> sp.Matrix:
    """A rotation whose z axis is u / length (Rodrigues from e_z), rational in u and length.

    Orthonormal given length**2 = u.u. It may differ from the generator's leg frame by a turn
    about the leg, which changes no stiffness: the U and S joints and the leg springs, with
    equal x and y stiffnesses, are symmetric about the leg, and K11 depends only on the axial ones.
    """
    ux, uy, c = u[0] / length, u[1] / length, u[2] / length
    return sp.Matrix(
        [
            [1 - ux**2 / (1 + c), -ux * uy / (1 + c), ux],
            [-ux * uy / (1 + c), 1 - uy**2 / (1 + c), uy],
            [-ux, -uy, c],
        ]
    )


def gough_model(robot, case: str) -> SymbolicModel:
    """The SymPy twin of a Stewart-Gough file from ``scripts/make_gough.py`` in R, r, h, L,
    the actuator stiffness k_a and the leg spring's diagonal (k_tx, ..., k_rz).

    The structure (joints, axes, passive joints, springs, legs) is the file's; the origins are
    rewritten from the generator's geometry with symbols: base point b_i, platform point t_i,
    leg u_i = t_i - b_i of length L (L**2 = (R - r)**2 + h**2 in case A, R**2 - R r + r**2 + h**2
    in case B), spring at L/2, spherical joint at L, tip at the platform centre (0, 0, h).
    The file's R, r, h, k_a and spring diagonal are read back and checked against its geometry.

    Raises
    ------
    StiffpinError: the file is not a case-``case`` platform written by the generator.
    """
    where = f"{robot.path}: not a Stewart-Gough case {case} file from scripts/make_gough.py"
    if len(robot.legs) != 6:
        raise StiffpinError(f"{where} (needs a <platform> with six legs)")
    base, top = gough_points(case)
    joints = urdf_joints(robot)
    needed = [f"leg{n}_{p}" for n in range(1, 7) for p in ("mount", "act", "s1", "tip_joint")]
    missing = [n for n in needed if n not in joints]
    if missing:
        raise StiffpinError(f"{where} (no joint {missing[0]!r})")
    # The file's numbers: base point of leg 1 at (R, 0, 0); its platform point from the s1 joint.
    mount = joints["leg1_mount"].origin
    top1 = (mount * joints["leg1_s1"].origin)[:3, 3]
    R0 = float(sp.sqrt(mount[0, 3] ** 2 + mount[1, 3] ** 2).evalf())
    r0 = float(sp.sqrt(top1[0] ** 2 + top1[1] ** 2).evalf())
    h0 = float(top1[2].evalf())
    ann = robot.annotations
    springs = {s.link: s for s in ann.link_springs}
    stiff = {s.name: s.stiffness for s in ann.joint_springs}
    spring1 = springs.get("leg1_upper")
    if spring1 is None or "leg1_act" not in stiff or np.count_nonzero(spring1.stiffness - np.diag(np.diag(spring1.stiffness))):
        raise StiffpinError(f"{where} (needs leg1_act sprung and a diagonal leg spring on leg1_upper)")
    values = {R_SYM: R0, r_SYM: r0, h_SYM: h0, K_ACTUATOR: float(stiff["leg1_act"])}
    values.update({s: float(v) for s, v in zip(K_SPRING, np.diag(spring1.stiffness))})
    length2 = sp.expand((top[0] - base[0]).dot(top[0] - base[0]))
    radicals = {L_SYM: length2}
    nominal = {**values, L_SYM: math.sqrt(float(length2.subs(values)))}
    centre = sp.Matrix([0, 0, h_SYM])
    parameters = {}
    for i in range(6):
        n = i + 1
        u = top[i] - base[i]
        if sp.expand(u.dot(u) - length2) != 0:
            raise StiffpinError(f"{where} (legs of unequal length)")
        Rl = leg_frame(u, L_SYM)
        file_base = joints[f"leg{n}_mount"].origin[:3, 3]
        file_top = (joints[f"leg{n}_mount"].origin * joints[f"leg{n}_s1"].origin)[:3, 3]
        for a, b in ((base[i], file_base), (top[i], file_top)):
            if np.max(np.abs(np.array((a.subs(nominal) - b).evalf(), dtype=float))) > 1e-9 * max(R0, r0, h0):
                raise StiffpinError(f"{where} (leg {n}'s attachment points differ from the generator's case {case})")
        if (
            not np.allclose(springs.get(f"leg{n}_upper", spring1).stiffness, spring1.stiffness)
            or stiff.get(f"leg{n}_act") != stiff["leg1_act"]
        ):
            raise StiffpinError(f"{where} (legs with different stiffnesses)")
        parameters[f"joint/leg{n}_mount/origin"] = transform(Rl, base[i])
        parameters[f"joint/leg{n}_s1/origin"] = transform(None, (0, 0, L_SYM))
        parameters[f"joint/leg{n}_tip_joint/origin"] = transform(Rl.T, Rl.T * (centre - top[i]))
        parameters[f"joint/leg{n}_act/stiffness"] = K_ACTUATOR
        parameters[f"spring/leg{n}_flex/origin"] = transform(None, (0, 0, L_SYM / 2))
        parameters[f"spring/leg{n}_flex/stiffness"] = list(K_SPRING)
    description = (
        f"Stewart-Gough case {case} (scripts/make_gough.py) at its home pose, in R={R0:g}, r={r0:g}, h={h0:g} [m], "
        f"actuator k_a={values[K_ACTUATOR]:g} [N/m], leg spring diagonal k_tx..k_rz; K11 = k_a*k_tz/(k_a + k_tz)"
    )
    return symbolic_model(robot, parameters, radicals=radicals, values=values, description=description)


def axial_stiffness() -> sp.Expr:
    """K11 of eqs. (9)-(11) in the Gough model's symbols: actuator and leg spring in series."""
    return K_ACTUATOR * K_SPRING[2] / (K_ACTUATOR + K_SPRING[2])
