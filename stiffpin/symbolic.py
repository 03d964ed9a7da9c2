"""The stiffness matrix as a formula: the paper's recursion on SymPy expressions.

The reference paper's point is that eqs. (3)-(8) give K_C "either in analytical or numerical
form". This module gives the analytical one: a :class:`SymbolicModel` mirrors a loaded
:class:`~stiffpin.model.Robot` (its URDF tree, springs, passive joints and chains) with chosen
numbers replaced by SymPy expressions, and :func:`stiffness` returns K_C as a SymPy matrix.

How the formula is computed, and what is shared with the numeric engine:

- Kinematics: a symbolic forward kinematics over the URDF's joint origins and axes (the chains
  and their springs and passive joints come from ``robot.chain(frame)``, as in the numeric
  engine). A joint spring's column of J_theta is its joint's twist; a link spring's six columns
  are the free-flyer columns of :mod:`stiffpin.model`: a deflection (translation, then rotation,
  in the spring frame's axes) moves the spring's link and its subtree.
- Each chain is solved in the axes of the link where its first moving joint sits and at the
  origin of its last spring or moving joint, where the columns are short (for a Stewart-Gough
  leg the three spherical-joint columns are columns of the identity: trivial joints, eq. (8)).
  The result is carried to the chain's frame by eq. (6) and rotated to world-aligned axes:
  section III's "virtual rigid link" v_i. This is exact; it only keeps the expressions small.
- K_C^0 (eq. (2)'s first block; Salisbury's J^-T K_theta J^-1 when J_theta is square), then one
  passive column at a time: eq. (8) for a column of the identity, eq. (7) otherwise, through the
  same functions the numeric engine uses (:func:`stiffpin.stiffness.trivial_reduction_step`,
  :func:`stiffpin.stiffness.passive_reduction_step`, on object arrays of SymPy expressions),
  each step followed by ``cancel``. A column whose mu vanishes identically is a redundant passive
  joint and is skipped, as in the numeric recursion. Where K_C^0 does not exist (rank J_theta <
  6), the null-space form N (N^T C0 N)^-1 N^T is used.
- Parallel robots: eq. (5), the legs' stiffnesses summed at the platform reference point.

Square roots that the geometry needs (a leg length L = sqrt(...)) are kept as symbols with a
relation (``radicals``: {L: L**2's value}); :func:`reduce_radicals` makes expressions canonical
in them, so a difference that is zero simplifies to exactly 0.

Conventions are the numeric engine's: K maps the twist (dx, dy, dz, drx, dry, drz) [m, rad] to
the wrench (fx, fy, fz, mx, my, mz) [N, N·m], world-aligned axes at the frame's origin.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np
import sympy as sp

from stiffpin import stiffness as sm
from stiffpin.exceptions import ConfigurationError, NameNotFound, StiffpinError

TWIST = ("x", "y", "z", "rx", "ry", "rz")
MOVING = ("revolute", "continuous", "prismatic")


# -- numbers and transforms --------------------------------------------------------------------


def exact(value) -> sp.Expr:
    """A number as an exact SymPy rational (its shortest decimal), or a SymPy expression as given."""
    if isinstance(value, sp.Basic):
        return value
    return sp.Rational(repr(float(value)))


def exact_angle(value: float) -> sp.Expr:
    """An angle [rad]: an exact multiple of pi/2 when it is one to 1e-12, else an exact rational."""
    quarter = round(float(value) / (math.pi / 2))
    if abs(float(value) - quarter * math.pi / 2) < 1e-12:
        return quarter * sp.pi / 2
    return exact(value)


def rotation_rpy(roll, pitch, yaw) -> sp.Matrix:
    """URDF roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll), shape (3, 3)."""
    cr, sr, cp, s_p, cy, sy = sp.cos(roll), sp.sin(roll), sp.cos(pitch), sp.sin(pitch), sp.cos(yaw), sp.sin(yaw)
    return sp.Matrix(
        [
            [cy * cp, cy * s_p * sr - sy * cr, cy * s_p * cr + sy * sr],
            [sy * cp, sy * s_p * sr + cy * cr, sy * s_p * cr - cy * sr],
            [-s_p, cp * sr, cp * cr],
        ]
    )


def transform(rotation=None, translation=(0, 0, 0)) -> sp.Matrix:
    """A 4x4 homogeneous transform from a (3, 3) rotation and a translation [m]."""
    T = sp.eye(4)
    if rotation is not None:
        T[:3, :3] = sp.Matrix(rotation)
    T[:3, 3] = sp.Matrix(3, 1, list(translation))
    return T


def axis_rotation(axis: sp.Matrix, angle) -> sp.Matrix:
    """Rotation by ``angle`` [rad] about the unit ``axis`` (Rodrigues), shape (3, 3)."""
    c, s = sp.cos(angle), sp.sin(angle)
    a = sp.Matrix(axis)
    return c * sp.eye(3) + s * skew(a) + (1 - c) * (a * a.T)


def skew(v) -> sp.Matrix:
    """(v x), the skew-symmetric matrix of a 3-vector (the symbolic twin of stiffness.skew)."""
    x, y, z = list(v)
    return sp.Matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def point_transfer(v) -> sp.Matrix:
    """Eq. (6): J_v = [[I, (v x)], [0, I]], the twist at O from the twist at P, v = P - O."""
    J = sp.eye(6)
    J[:3, 3:] = skew(v)
    return J


def _axes_block(R: sp.Matrix) -> sp.Matrix:
    B = sp.zeros(6, 6)
    B[:3, :3] = R
    B[3:, 3:] = R
    return B


# -- canonical forms ---------------------------------------------------------------------------


def _reduce_power(p: sp.Expr, s: sp.Symbol, square: sp.Expr) -> sp.Expr:
    """P with every s**k replaced by square**(k // 2) * s**(k % 2) (degree < 2 in s)."""
    p = sp.expand(p)
    if not p.has(s):
        return p
    poly = sp.Poly(p, s)
    return sp.expand(sum(c * square ** (k // 2) * s ** (k % 2) for (k,), c in poly.terms()))


def reduce_radicals(expr, radicals: Mapping | None = None) -> sp.Expr:
    """A canonical form of ``expr`` given square roots: every numeric or symbolic ``sqrt(a)`` in
    it, and every symbol s of ``radicals`` ({s: value of s**2}, s positive), appears at most to
    the first power in the numerator and not at all in the denominator.

    In that form an expression that is zero in the field the radicals generate is exactly 0,
    e.g. ``reduce_radicals(1/L - L/(R**2 + h**2), {L: R**2 + h**2}) == 0``.
    """
    expr = sp.sympify(expr)
    squares = dict(radicals or {})
    roots = {}
    for p in expr.atoms(sp.Pow):
        if p.exp.is_Rational and p.exp.q == 2 and p.base not in roots:
            roots[p.base] = sp.Dummy("root", positive=True)
    if roots:
        expr = expr.replace(
            lambda e: e.is_Pow and e.exp.is_Rational and e.exp.q == 2 and e.base in roots, lambda e: roots[e.base] ** e.exp.p
        )
        squares.update({d: base for base, d in roots.items()})
    present = [s for s in squares if expr.has(s)]
    if not present:
        return sp.cancel(expr)
    # A radical whose square holds another radical goes first (rationalising it brings its
    # square into the denominator, where the other is removed next).
    order = sorted(present, key=lambda s: -sum(squares[s].has(t) for t in present))
    numerator, denominator = sp.fraction(sp.cancel(sp.together(expr)))
    for s in order:
        square = squares[s]
        numerator = _reduce_power(numerator, s, square)
        denominator = _reduce_power(denominator, s, square)
        d1 = denominator.coeff(s, 1)
        if d1 != 0:
            d0 = denominator.coeff(s, 0)
            numerator = _reduce_power(numerator * (d0 - d1 * s), s, square)
            denominator = sp.expand(d0**2 - d1**2 * square)
        for t in order:  # squares may have brought radicals back in above the first power
            numerator = _reduce_power(numerator, t, squares[t])
    out = sp.cancel(numerator / denominator)
    return out.xreplace({d: sp.sqrt(base) for base, d in roots.items()})


def _is_zero(expr, radicals) -> bool:
    return reduce_radicals(expr, radicals) == 0


# -- the model ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class SymbolicJoint:
    """A URDF joint with SymPy numbers.

    origin: 4x4 Matrix, the joint frame in the parent link's frame (at q = 0 the child link's
    frame) [m]. axis: 3x1 Matrix, unit, in the joint frame.
    """

    name: str
    type: str
    parent: str
    child: str
    origin: sp.Matrix
    axis: sp.Matrix


@dataclass(frozen=True)
class SymbolicSpring:
    """A 6-D link spring: origin (4x4, in its link's frame [m]) and stiffness (6x6, spring axes)."""

    name: str
    link: str
    origin: sp.Matrix
    stiffness: sp.Matrix


@dataclass(frozen=True)
class SymbolicModel:
    """A robot's kinematics and springs with SymPy expressions in place of chosen numbers.

    Attributes
    ----------
    robot: the numeric :class:`~stiffpin.model.Robot` it mirrors (structure and chains).
    joints: {joint name: SymbolicJoint}.
    joint_stiffness: {sprung joint name: stiffness expression [N·m/rad or N/m]}.
    springs: {link spring name: SymbolicSpring}.
    radicals: {symbol s: value of s**2}: square roots kept as positive symbols (e.g. a leg length).
    values: {symbol: number}, the file's own values of the symbols (for :meth:`check`).
    description: a line saying how the model was parametrised.
    """

    robot: object
    joints: Mapping[str, SymbolicJoint]
    joint_stiffness: Mapping[str, sp.Expr]
    springs: Mapping[str, SymbolicSpring]
    radicals: Mapping[sp.Symbol, sp.Expr] = field(default_factory=dict)
    values: Mapping[sp.Symbol, float] = field(default_factory=dict)
    description: str = ""

    @property
    def symbols(self) -> tuple[sp.Symbol, ...]:
        """The symbols the model holds, sorted by name."""
        found = set()
        for j in self.joints.values():
            found |= j.origin.free_symbols | j.axis.free_symbols
        for k in self.joint_stiffness.values():
            found |= sp.sympify(k).free_symbols
        for s in self.springs.values():
            found |= s.origin.free_symbols | s.stiffness.free_symbols
        return tuple(sorted(found, key=lambda s: s.name))

    def numeric_values(self) -> dict:
        """{symbol: number} for every symbol: ``values``, and each radical from its square."""
        out = {s: float(v) for s, v in self.values.items()}
        for s, square in self.radicals.items():
            if s not in out:
                out[s] = math.sqrt(float(sp.sympify(square).subs(out)))
        return out

    def check(self, K: sp.Matrix, q=None) -> float:
        """Largest relative difference between ``K`` (from :func:`stiffness` at ``q``) evaluated
        at :meth:`numeric_values` and the numeric engine's matrix for the file.
        """
        numeric = _numeric_stiffness(self.robot, q)
        return relative_difference(evaluate(K, self.numeric_values()), numeric)


def _numeric_stiffness(robot, q) -> np.ndarray:
    q_numbers = None if q is None else {k: float(v) for k, v in q.items()}
    return np.asarray(robot.stiffness(q_numbers))


def relative_difference(A: np.ndarray, B: np.ndarray) -> float:
    """||A - B|| / ||B|| (Frobenius); ||A - B|| when B is zero."""
    scale = np.linalg.norm(B)
    return float(np.linalg.norm(np.asarray(A) - np.asarray(B)) / (scale if scale > 0 else 1.0))


def evaluate(expr, values: Mapping) -> np.ndarray:
    """A SymPy matrix or expression evaluated at {symbol: number}, as a float array."""
    values = {sp.Symbol(k) if isinstance(k, str) else k: v for k, v in values.items()}
    M = sp.Matrix(expr) if not isinstance(expr, sp.MatrixBase) else expr
    out = M.xreplace({k: sp.Float(v, 30) for k, v in values.items()}).evalf(30)
    left = out.free_symbols
    if left:
        raise ConfigurationError(f"no value for {', '.join(sorted(s.name for s in left))}")
    return np.array(out.tolist(), dtype=float).reshape(M.shape)


def _urdf_joints(robot) -> dict:
    """{joint name: SymbolicJoint} from the robot's URDF tree, numbers made exact."""
    joints = {}
    for el in robot.urdf_tree.getroot().findall("joint"):
        origin = el.find("origin")
        xyz = [0.0] * 3 if origin is None or origin.get("xyz") is None else [float(x) for x in origin.get("xyz").split()]
        rpy = [0.0] * 3 if origin is None or origin.get("rpy") is None else [float(x) for x in origin.get("rpy").split()]
        axis_el = el.find("axis")
        axis = [1.0, 0.0, 0.0] if axis_el is None or axis_el.get("xyz") is None else [float(x) for x in axis_el.get("xyz").split()]
        joints[el.get("name")] = SymbolicJoint(
            name=el.get("name"),
            type=el.get("type"),
            parent=el.find("parent").get("link"),
            child=el.find("child").get("link"),
            origin=transform(rotation_rpy(*(exact_angle(a) for a in rpy)), [exact(x) for x in xyz]),
            axis=_unit(sp.Matrix([exact(a) for a in axis])),
        )
    return joints


def _unit(a: sp.Matrix) -> sp.Matrix:
    norm2 = sp.nsimplify(sum(x**2 for x in a))
    return a if norm2 == 1 else a / sp.sqrt(norm2)


def _exact_rotation(R: np.ndarray) -> sp.Matrix:
    """A numeric rotation as SymPy: exact signed-permutation entries stay exact."""
    return sp.Matrix(3, 3, [sp.Integer(round(x)) if abs(x - round(x)) < 1e-14 else exact(x) for x in np.ravel(R)])


def _replace_numbers(expr, numbers: Mapping):
    """Replace, in an exact number, the matching key of ``numbers`` ({float: expression})."""
    if not numbers or not expr.is_Number:
        return expr
    x = float(expr)
    for value, replacement in numbers.items():
        if x == value or (value != 0 and abs(x - value) <= 1e-12 * abs(value)):
            return replacement
        if x == -value or (value != 0 and abs(x + value) <= 1e-12 * abs(value)):
            return -replacement
    return expr


def symbolic_model(
    robot, parameters: Mapping | None = None, *, radicals: Mapping | None = None, values: Mapping | None = None, description: str = ""
) -> SymbolicModel:
    """The SymPy twin of a loaded robot, with chosen numbers replaced by expressions.

    Parameters
    ----------
    robot: from :func:`stiffpin.load`.
    parameters: what to replace, {key: expression}. A key is either
        - a number: every joint-origin translation, spring-origin translation, joint stiffness
          and spring-stiffness entry equal to it (relative 1e-12, or to its negative, which gets
          the negated expression) becomes the expression, e.g. ``{0.5: l1, 2e4: k1}``;
        - a path ``"joint/NAME/origin"`` (4x4), ``"joint/NAME/xyz"`` (3 values),
          ``"joint/NAME/axis"``, ``"joint/NAME/stiffness"``, ``"spring/NAME/origin"`` (4x4),
          ``"spring/NAME/stiffness"`` (6x6, or 6 values for a diagonal).
        Paths win over numbers. Angles (rpy) are never replaced by number: give the origin.
    radicals: {symbol: value of its square}, for square roots kept as symbols (see
        :func:`reduce_radicals`).
    values: {symbol: number}, the file's values of the symbols. For a number key whose
        expression is a bare symbol this is filled in by itself.

    Raises
    ------
    NameNotFound: a path names a joint or spring the robot does not have.
    ConfigurationError: a malformed key or value.
    """
    parameters = dict(parameters or {})
    numbers = {float(k): sp.sympify(v) for k, v in parameters.items() if not isinstance(k, str)}
    paths = {k: v for k, v in parameters.items() if isinstance(k, str)}
    values = dict(values or {})
    for number, expr in numbers.items():
        if isinstance(expr, sp.Symbol):
            values.setdefault(expr, number)
    joints = _urdf_joints(robot)
    ann = robot.annotations
    stiff = {js.name: _replace_numbers(exact(js.stiffness), numbers) for js in ann.joint_springs}
    springs = {}
    for ls in ann.link_springs:
        origin = transform(_exact_rotation(ls.origin[:3, :3]), [_replace_numbers(exact(x), numbers) for x in ls.origin[:3, 3]])
        K = sp.Matrix(6, 6, [_replace_numbers(exact(x), numbers) if x != 0 else sp.Integer(0) for x in np.ravel(ls.stiffness)])
        springs[ls.name] = SymbolicSpring(ls.name, ls.link, origin, K)
    for name, j in list(joints.items()):
        xyz = [_replace_numbers(x, numbers) for x in j.origin[:3, 3]]
        joints[name] = SymbolicJoint(j.name, j.type, j.parent, j.child, transform(j.origin[:3, :3], xyz), j.axis)
    for key, value in paths.items():
        parts = key.split("/")
        if len(parts) != 3 or parts[0] not in ("joint", "spring"):
            raise ConfigurationError(f"parameter {key!r}: write joint/NAME/(origin|xyz|axis|stiffness) or spring/NAME/(origin|stiffness)")
        kind, name, attr = parts
        if kind == "joint":
            if name not in joints:
                raise NameNotFound("joint", name, joints, where=robot.path)
            j = joints[name]
            if attr == "origin":
                joints[name] = SymbolicJoint(j.name, j.type, j.parent, j.child, _matrix(value, (4, 4), key), j.axis)
            elif attr == "xyz":
                joints[name] = SymbolicJoint(
                    j.name, j.type, j.parent, j.child, transform(j.origin[:3, :3], list(_matrix(value, (3, 1), key))), j.axis
                )
            elif attr == "axis":
                joints[name] = SymbolicJoint(j.name, j.type, j.parent, j.child, j.origin, _matrix(value, (3, 1), key))
            elif attr == "stiffness":
                if name not in stiff:
                    raise NameNotFound("sprung joint", name, stiff, where=robot.path)
                stiff[name] = sp.sympify(value)
            else:
                raise ConfigurationError(f"parameter {key!r}: a joint has origin, xyz, axis or stiffness")
        else:
            if name not in springs:
                raise NameNotFound("spring", name, springs, where=robot.path)
            s = springs[name]
            if attr == "origin":
                springs[name] = SymbolicSpring(s.name, s.link, _matrix(value, (4, 4), key), s.stiffness)
            elif attr == "stiffness":
                K = sp.Matrix(value)
                K = sp.diag(*K) if K.shape in ((6, 1), (1, 6)) else _matrix(K, (6, 6), key)
                springs[name] = SymbolicSpring(s.name, s.link, s.origin, K)
            else:
                raise ConfigurationError(f"parameter {key!r}: a spring has origin or stiffness")
    return SymbolicModel(robot, joints, stiff, springs, dict(radicals or {}), values, description)


def _matrix(value, shape, key) -> sp.Matrix:
    M = sp.Matrix(value)
    if shape == (3, 1) and M.shape == (1, 3):
        M = M.T
    if M.shape != shape:
        raise ConfigurationError(f"parameter {key!r} needs shape {shape}, got {M.shape}")
    return M


# -- kinematics --------------------------------------------------------------------------------


class _Kinematics:
    """Forward kinematics of one model at one configuration, from any link of a chain down."""

    def __init__(self, model: SymbolicModel, q: Mapping, trig: Mapping | None = None):
        self.model = model
        self.q = q
        self.trig = trig or {}  # angle -> (c, s) symbols standing for its cosine and sine
        self.parent_joint = {j.child: j for j in model.joints.values()}

    def simplify(self, M: sp.Matrix) -> sp.Matrix:
        return M.applyfunc(lambda e: reduce_radicals(e, self.model.radicals))

    def path(self, link: str) -> list[SymbolicJoint]:
        """The joints from the root to ``link``, root first."""
        out = []
        while link in self.parent_joint:
            j = self.parent_joint[link]
            out.append(j)
            link = j.parent
        return out[::-1]

    def motion(self, j: SymbolicJoint) -> sp.Matrix:
        value = self.q.get(j.name, 0)
        if j.type not in MOVING or value == 0:
            return sp.eye(4)
        if j.type == "prismatic":
            return transform(None, list(j.axis * value))
        if value in self.trig:
            c, s = self.trig[value]
            return transform(c * sp.eye(3) + s * skew(j.axis) + (1 - c) * (j.axis * j.axis.T))
        return transform(axis_rotation(j.axis, value))

    def placements(self, joints: list[SymbolicJoint]) -> list[sp.Matrix]:
        """The child link frames of ``joints`` relative to the first one's parent link."""
        T = sp.eye(4)
        out = []
        for j in joints:
            step = j.origin * self.motion(j)
            if step != sp.eye(4):
                T = (T * step).applyfunc(sp.cancel)  # made canonical where used (simplify)
            out.append(T)
        return out


def _link_of_frame(model: SymbolicModel, frame: str) -> str:
    robot = model.robot
    links = {j.child for j in model.joints.values()} | {j.parent for j in model.joints.values()}
    if frame in links:
        return frame
    if frame in model.joints:
        return model.joints[frame].child
    raise NameNotFound("frame", frame, links, where=robot.path)


def chain_jacobians(model: SymbolicModel, frame: str, q: Mapping, trig: Mapping | None = None):
    """J_theta, J_q and K_theta of the chain to ``frame`` in a convenient local frame C.

    Returns
    -------
    J_theta: Matrix (6, m); J_q: Matrix (6, n_q), the columns in the order of
    ``robot.chain(frame)``; blocks: the springs' stiffness matrices in that order; T_C: 4x4, frame C (the parent link of the chain's first
    moving joint) in the world; P: 3x1, the point the twists are taken at, in C [m]; T_frame:
    4x4, ``frame`` in the world.
    """
    robot = model.robot
    chain = robot.chain(frame)
    kin = _Kinematics(model, q, trig)
    path = kin.path(_link_of_frame(model, frame))
    springs_on = [s for s in chain.springs if s in model.springs]
    sprung = {c.spring for c in chain.coordinates if c.kind == "joint"}
    passive = set(chain.passive)
    first = next(
        (i for i, j in enumerate(path) if j.name in sprung | passive or any(model.springs[s].link == j.child for s in springs_on)),
        len(path),
    )
    world = kin.placements(path)
    T_C = world[first - 1] if first > 0 else sp.eye(4)
    local = kin.placements(path[first:])
    # Elements in chain order: each joint, then the springs on its child link.
    where = {}  # name -> (rotation, position) in C
    deepest = sp.zeros(3, 1)
    for j, T in zip(path[first:], local):
        if j.name in sprung or j.name in passive:
            where[j.name] = (T[:3, :3], T[:3, 3])
            deepest = T[:3, 3]
        for s in springs_on:
            spring = model.springs[s]
            if spring.link == j.child:
                S = kin.simplify(T * spring.origin)
                where[s] = (S[:3, :3], S[:3, 3])
                deepest = S[:3, 3]
    P = deepest

    def joint_column(name):
        j = model.joints[name]
        R, p = where[name]
        a = R * j.axis
        if j.type == "prismatic":
            return sp.Matrix.vstack(a, sp.zeros(3, 1))
        return sp.Matrix.vstack(a.cross(P - p), a)

    def spring_column(name, k):
        R, p = where[name]
        e = R[:, k % 3]
        if k < 3:
            return sp.Matrix.vstack(e, sp.zeros(3, 1))
        return sp.Matrix.vstack(e.cross(P - p), e)

    cols, blocks = [], []
    for c in chain.coordinates:
        cols.append(joint_column(c.spring) if c.kind == "joint" else spring_column(c.spring, c.index))
    for name in chain.springs:
        blocks.append(sp.Matrix([[model.joint_stiffness[name]]]) if name in model.joint_stiffness else model.springs[name].stiffness)
    J_theta = kin.simplify(sp.Matrix.hstack(*cols)) if cols else sp.zeros(6, 0)
    J_q = kin.simplify(sp.Matrix.hstack(*[joint_column(n) for n in chain.passive])) if chain.passive else sp.zeros(6, 0)
    return J_theta, J_q, blocks, T_C, P, world[-1] if world else sp.eye(4)


# -- the stiffness -----------------------------------------------------------------------------


def _cancel(M):
    return M.applyfunc(sp.cancel) if isinstance(M, sp.MatrixBase) else np.vectorize(sp.cancel, otypes=[object])(M)


def _objects(M: sp.Matrix) -> np.ndarray:
    """A SymPy matrix as a batch-of-one object array, the shape stiffness.py's functions take."""
    return np.array(M.tolist(), dtype=object).reshape(1, *M.shape)


def _unit_index(column: sp.Matrix) -> int | None:
    """P when ``column`` is +-e_p (a trivial passive joint, section IV.B), else None."""
    nonzero = [i for i, x in enumerate(column) if x != 0]
    if len(nonzero) == 1 and column[nonzero[0]] in (1, -1):
        return nonzero[0]
    return None


def reduce_passive(K0: sp.Matrix, J_q: sp.Matrix, radicals: Mapping | None = None) -> sp.Matrix:
    """Eqs. (4), (7), (8): the passive joints' reduction of K_C^0, one column at a time.

    A column of the identity (+-e_p, a trivial joint) takes eq. (8), any other eq. (7); both are
    the numeric engine's functions applied to SymPy entries. A column whose mu is identically
    zero (a redundant passive joint) is skipped, which is exact.

    Parameters
    ----------
    K0: Matrix (6, 6), the stiffness with the passive joints locked.
    J_q: Matrix (6, n_q), in the same axes and at the same point as K0.
    """
    K = _objects(K0)
    for i in range(J_q.shape[1]):
        col = J_q[:, i].applyfunc(sp.cancel)
        p = _unit_index(col)
        if p is not None:
            if _is_zero(K[0, p, p], radicals):
                continue
            K = sm.trivial_reduction_step(K, p)  # eq. (8)
        else:
            mu = (sp.Matrix(col).T * sp.Matrix(K[0].tolist()) * col)[0, 0]
            if _is_zero(mu, radicals):
                continue
            K = sm.passive_reduction_step(K, _objects(col))  # eq. (7)
        K = _cancel(K)
    return sp.Matrix(K[0].tolist())


def _inverse(M: sp.Matrix, radicals) -> sp.Matrix | None:
    try:
        return M.inv(method="LU", iszerofunc=lambda e: _is_zero(e, radicals)).applyfunc(sp.cancel)
    except (ValueError, sp.matrices.exceptions.NonInvertibleMatrixError):
        return None


def _series_stiffness(J_theta: sp.Matrix, blocks: list, radicals) -> sp.Matrix | None:
    """K_C^0 of springs in series without a symbolic 6x6 inverse, or None without a 6-D spring.

    The last 6-D spring alone gives J_s^-T K_s J_s^-1, where J_s = [[R, -(d x) R], [0, R]]
    (R its axes, d = P - its origin) has the closed-form inverse [[R^T, R^T (d x)], [0, R^T]];
    each other spring then adds its compliance: (C + J C_b J^T)^-1 = K - K J (K_b + J^T K J)^-1
    J^T K; for a joint spring of stiffness k, K - u u^T / (k + mu) with u = K j, mu = j^T K j
    (eq. (7)'s form, with a finite stiffness).
    """
    starts = np.cumsum([0] + [b.shape[0] for b in blocks])
    six = [i for i, b in enumerate(blocks) if b.shape == (6, 6)]
    if not six:
        return None
    last = six[-1]
    Js = J_theta[:, starts[last] : starts[last] + 6]
    R, d_skew = Js[3:, 3:], -(Js[:3, 3:] * Js[3:, 3:].T)
    Js_inv = sp.zeros(6, 6)
    Js_inv[:3, :3], Js_inv[:3, 3:], Js_inv[3:, 3:] = R.T, R.T * d_skew, R.T
    Js_inv = Js_inv.applyfunc(lambda e: reduce_radicals(e, radicals))
    K = (Js_inv.T * blocks[last] * Js_inv).applyfunc(sp.cancel)
    for i, block in enumerate(blocks):
        if i == last:
            continue
        J = J_theta[:, starts[i] : starts[i + 1]]
        KJ = (K * J).applyfunc(sp.cancel)
        if block.shape == (1, 1):
            mu = sp.cancel((J.T * KJ)[0, 0] + block[0, 0])
            K = (K - KJ * KJ.T / mu).applyfunc(sp.cancel)
        else:
            inner = _inverse((block + J.T * KJ).applyfunc(sp.cancel), radicals)
            K = (K - KJ * inner * KJ.T).applyfunc(sp.cancel)
    return K


def chain_stiffness_local(J_theta: sp.Matrix, blocks: list, J_q: sp.Matrix, radicals: Mapping | None = None) -> sp.Matrix:
    """K_C of one chain from its Jacobians, in the Jacobians' axes and point.

    ``blocks`` are the springs' stiffness matrices in column order (1x1 for a joint spring,
    6x6 for a link spring): K_theta = blockdiag(blocks).

    K_C^0 = J_theta^-T K_theta J_theta^-1 when J_theta is square and invertible (Salisbury),
    else (J_theta K_theta^-1 J_theta^T)^-1 (eq. (2)); then :func:`reduce_passive`. Where K_C^0
    does not exist (rank J_theta < 6), K_C = N (N^T C0 N)^-1 N^T with N a basis of null(J_q^T).

    Raises
    ------
    StiffpinError: the springs and passive joints leave a rigid direction (K_C is infinite).
    """
    K0 = _series_stiffness(J_theta, blocks, radicals)
    K_theta = sp.diag(*blocks) if blocks else sp.zeros(0, 0)
    if K0 is None and J_theta.shape == (6, 6):
        J_inv = _inverse(J_theta, radicals)
        if J_inv is not None:
            K0 = (J_inv.T * K_theta * J_inv).applyfunc(sp.cancel)
    if K0 is not None:
        return reduce_passive(K0, J_q, radicals)
    C_theta = sp.diag(*[b.inv().applyfunc(sp.cancel) for b in blocks]) if blocks else sp.zeros(0, 0)
    C0 = (J_theta * C_theta * J_theta.T).applyfunc(sp.cancel)  # eq. (2)
    if J_theta.shape[1] >= 6:
        K0 = _inverse(C0, radicals)
        if K0 is not None:
            return reduce_passive(K0, J_q, radicals)
    null = (
        J_q.T.nullspace(iszerofunc=lambda e: _is_zero(e, radicals), simplify=sp.cancel)
        if J_q.shape[1]
        else [v for v in sp.eye(6).columnspace()]
    )
    if not null:
        return sp.zeros(6, 6)
    N = sp.Matrix.hstack(*null)
    inner = _inverse((N.T * C0 * N).applyfunc(sp.cancel), radicals)
    if inner is None:
        raise StiffpinError(
            "the springs and passive joints do not span every twist: the chain is rigid along some direction, so K_C is infinite"
        )
    return (N * inner * N.T).applyfunc(sp.cancel)


def _exact_configuration(model: SymbolicModel, q: Mapping | None) -> dict:
    """Joint values as SymPy: angles that are multiples of pi/2 exact, other numbers rational."""
    out = {}
    for name, value in (q or {}).items():
        if isinstance(value, sp.Basic):
            out[name] = value
        elif name in model.joints and model.joints[name].type in ("revolute", "continuous"):
            out[name] = exact_angle(value)
        else:
            out[name] = exact(value)
    return out


def chain_stiffness(model: SymbolicModel, frame: str, q: Mapping | None = None) -> sp.Matrix:
    """K_C of the serial chain to ``frame``, world-aligned axes at the frame's origin.

    Computed at a point P of the chain in local axes (see the module notes), then eq. (6):
    K = J_v^-T (B K_P B^T) J_v^-1 with B = blockdiag(R_C, R_C) and v = P - O.
    """
    q = _exact_configuration(model, q)
    # The cosine and sine of each joint angle become symbols c, s with s**2 = 1 - c**2, so
    # that reduce_radicals keeps trigonometric entries canonical; they are put back at the end.
    trig, back = {}, {}
    for angle in set(q.values()):
        if angle != 0 and not (angle / (sp.pi / 2)).is_integer:
            c, s = sp.Dummy("c"), sp.Dummy("s")
            trig[angle] = (c, s)
            back.update({c: sp.cos(angle), s: sp.sin(angle)})
    radicals = {**model.radicals, **{s: 1 - c**2 for c, s in trig.values()}}
    if trig:
        model = replace(model, radicals=radicals)
    J_theta, J_q, blocks, T_C, P, T_frame = chain_jacobians(model, frame, q, trig)
    K_local = chain_stiffness_local(J_theta, blocks, J_q, radicals)
    R_C = T_C[:3, :3]
    B = _axes_block(R_C)
    K_world_P = (B * K_local * B.T).applyfunc(sp.cancel)
    P_world = T_C[:3, :3] * P + T_C[:3, 3]
    v = (P_world - T_frame[:3, 3]).applyfunc(lambda e: reduce_radicals(e, radicals))
    Jv_inv = point_transfer(-v)
    K = (Jv_inv.T * K_world_P * Jv_inv).applyfunc(lambda e: reduce_radicals(e, radicals) if trig else sp.cancel(e))
    return K.xreplace(back) if back else K


def stiffness(
    model: SymbolicModel, q: Mapping | None = None, *, frame: str | None = None, axes: str = "world", simplify: bool = True
) -> sp.Matrix:
    """K_C as a SymPy matrix.

    Parameters
    ----------
    model: from :func:`symbolic_model` or :func:`gough_model`.
    q: {joint name: value or expression [rad or m]}; joints not named are at zero. A parallel
        robot's q must close the platform (the generator's files close at q = 0).
    frame: the chain's frame (default: the endpoint); a parallel robot's stiffness is at its
        platform reference frame (eq. (5)).
    axes: ``"world"`` (world-aligned axes at the frame's origin) or ``"local"`` (the frame's own).
    simplify: make every entry canonical (:func:`simplify_entry`).

    Returns
    -------
    Matrix (6, 6) [N/m, N/rad, N·m/m, N·m/rad], order (x, y, z, rx, ry, rz).
    """
    from stiffpin.closure import ParallelRobot

    robot = model.robot
    if axes not in ("world", "local"):
        raise ConfigurationError(f"axes={axes!r}; choose 'world' or 'local'")
    q = dict(q or {})
    for name in q:
        if name not in model.joints or model.joints[name].type not in MOVING:
            raise NameNotFound("joint", name, [n for n, j in model.joints.items() if j.type in MOVING], where=robot.path)
    if isinstance(robot, ParallelRobot):
        if frame is not None and frame != robot.reference_frame:
            raise ConfigurationError(f"a parallel robot's stiffness is at its platform frame {robot.reference_frame!r}")
        frame = robot.reference_frame
        K = sp.zeros(6, 6)
        for leg in robot.legs:
            K += chain_stiffness(model, leg.tip, q)  # eq. (5): every tip at the reference point
    else:
        frame = frame or robot.endpoint
        if frame is None:
            raise ConfigurationError(f'{robot.path}: no endpoint; add <endpoint frame="LINK"/> or pass frame=')
        K = chain_stiffness(model, frame, q)
    if axes == "local":
        kin = _Kinematics(model, _exact_configuration(model, q))
        T = kin.placements(kin.path(_link_of_frame(model, frame)))
        R = T[-1][:3, :3] if T else sp.eye(3)
        B = _axes_block(R)
        K = B.T * K * B
    return simplify_matrix(K, model.radicals) if simplify else K.applyfunc(sp.cancel)


def simplify_entry(expr, radicals: Mapping | None = None) -> sp.Expr:
    """Canonical in the radicals (:func:`reduce_radicals`), trigonometry simplified, factored."""
    e = reduce_radicals(expr, radicals)
    if e.has(sp.sin, sp.cos):
        e = sp.factor(sp.trigsimp(e))
    return sp.factor(e)


def simplify_matrix(K: sp.Matrix, radicals: Mapping | None = None) -> sp.Matrix:
    """:func:`simplify_entry` on every entry of a symmetric matrix (the upper triangle, mirrored)."""
    out = sp.zeros(*K.shape)
    for i in range(K.rows):
        for j in range(i, K.cols):
            out[i, j] = out[j, i] = simplify_entry(K[i, j], radicals)
    return out


# -- presentation ------------------------------------------------------------------------------


def common_factor(K: sp.Matrix) -> tuple[sp.Expr, sp.Matrix]:
    """K = factor * M with ``factor`` = gcd(numerators) / gcd(denominators) of the nonzero entries."""
    entries = [sp.factor(e) for e in K if e != 0]
    if not entries:
        return sp.Integer(1), K
    num, den = zip(*(sp.fraction(e) for e in entries))
    g, common_den = num[0], den[0]
    for n in num[1:]:
        g = sp.gcd(g, n)
    for d in den[1:]:
        common_den = sp.gcd(common_den, d)
    factor = sp.factor(g / common_den)
    return factor, K.applyfunc(lambda e: sp.factor(sp.cancel(e / factor)))


def present(K: sp.Matrix, radicals: Mapping | None = None) -> sp.Matrix:
    """K with each radical's square written back as the radical squared (e.g. L**2 for
    (R - r)**2 + h**2), for reading.
    """
    back = {sp.expand(v): s**2 for s, v in (radicals or {}).items()}
    return K.applyfunc(lambda e: sp.factor(e).subs(back) if back else e)


def format_symbolic(K: sp.Matrix, model: SymbolicModel, *, latex: bool = True, text: bool = True) -> str:
    """The matrix as text (SymPy's pretty printer) and LaTeX, with its common factor outside."""
    factor, M = common_factor(K)
    factor, M = present(sp.Matrix([[factor]]), model.radicals)[0, 0], present(M, model.radicals)
    lines = []
    if model.description:
        lines.append(model.description)
    for s, v in model.radicals.items():
        lines.append(f"{s} = sqrt({sp.sstr(sp.factor(v))})")
    if text:
        lines.append("K_C =" if factor == 1 else f"K_C = {sp.sstr(factor)} *")
        lines.append(sp.pretty(M, use_unicode=True, wrap_line=False))
    if latex:
        lines.append("LaTeX:")
        lines.append(("" if factor == 1 else sp.latex(factor) + " ") + sp.latex(M))
    return "\n".join(lines)


# -- the Stewart-Gough generator's parametrisation ---------------------------------------------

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
    from stiffpin.closure import ParallelRobot

    where = f"{robot.path}: not a Stewart-Gough case {case} file from scripts/make_gough.py"
    if not isinstance(robot, ParallelRobot) or len(robot.legs) != 6:
        raise StiffpinError(f"{where} (needs a <platform> with six legs)")
    base, top = gough_points(case)
    joints = _urdf_joints(robot)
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


# -- command-line helpers ----------------------------------------------------------------------

_NAME = r"[A-Za-z_][A-Za-z0-9_]*"
_EXPRESSION = re.compile(r"^[A-Za-z0-9_.+\-*/() ]+$")


def parse_expression(text: str, what: str) -> sp.Expr:
    """A number, a symbol name or a simple arithmetic expression of them (``l_2/2``).

    Raises
    ------
    ConfigurationError: anything else.
    """
    text = text.strip()
    if not text or not _EXPRESSION.match(text) or "__" in text:
        raise ConfigurationError(
            f"{what}: {text!r} is not a number, a symbol name or an arithmetic expression of them (+ - * / and parentheses)"
        )
    names = {n: sp.Symbol(n, real=True) for n in re.findall(_NAME, text)}
    try:
        return sp.sympify(text, locals=names, rational=True)
    except (sp.SympifyError, SyntaxError, TypeError) as exc:
        raise ConfigurationError(f"{what}: cannot read {text!r} ({exc})") from None


def model_for_file(robot, *, gough: str | None = None, symbols: Mapping | None = None) -> SymbolicModel:
    """The model ``stiffpin symbolic`` uses: :func:`gough_model` with ``gough``, else
    :func:`symbolic_model` with ``symbols`` ({number: expression}) replacing numbers.
    """
    if gough is not None:
        if symbols:
            raise ConfigurationError("--gough writes every number of the platform itself; drop --symbol")
        return gough_model(robot, gough)
    described = ", ".join(f"{number:g} -> {expr}" for number, expr in (symbols or {}).items())
    return symbolic_model(robot, symbols, description=f"{robot.path}" + (f" with {described}" if described else ""))


def symbolic_report(
    robot,
    *,
    q: Mapping | None = None,
    gough: str | None = None,
    symbols: Mapping | None = None,
    frame: str | None = None,
    axes: str = "world",
    latex: bool = True,
    text: bool = True,
) -> str:
    """What ``stiffpin symbolic`` prints: the matrix (text and LaTeX) and, where every symbol has
    the file's value, how closely the formula there matches the numeric engine.
    """
    model = model_for_file(robot, gough=gough, symbols=symbols)
    K = stiffness(model, q, frame=frame, axes=axes)
    out = [format_symbolic(K, model, latex=latex, text=text)]
    free = K.free_symbols - set(model.numeric_values())
    if not free and axes == "world" and (frame is None or frame == getattr(robot, "reference_frame", robot.endpoint)):
        numeric_q = None if not q else {k: float(v) for k, v in q.items()}
        out.append(f"check: at the file's numbers the formula matches the numeric engine to {model.check(K, numeric_q):.1e} (relative)")
    return "\n".join(out)
