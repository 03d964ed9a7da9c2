"""Working modes of a chain (a parallel robot's leg, an arm): which inverse-kinematics solution it takes.

A leg's inverse kinematics has several solutions for one platform pose (a five-bar's two
elbows, a spherical joint's two Euler solutions, ...). stiffpin defines a leg's **working mode**
by the signs of its *mode functions*, evaluated at a solution q (docs/parallel.md):

1. ``det(J_ref^T J(q))``, J the leg's Jacobian over its inverse-kinematics joints (world-aligned
   at the tip, scaled by the characteristic length) and J_ref the same at the reference
   configuration: it vanishes only where J loses rank (a leg singularity: an elbow or a knee
   straight) or where the leg's motion space turns a quarter away from the reference's;
2. for every three consecutive revolutes whose axes meet in one point (a spherical joint), the
   determinant of their three axes: it separates the joint's two Euler solutions and vanishes at
   its gimbal lock;
3. for every two consecutive revolutes whose axes meet (a universal joint), the cosine of the
   first one's angle from its reference value: it separates the joint's two solutions.

A mode is written as one ``+`` (the sign the function has at the reference configuration) or
``-`` (the other sign) per function, in that order; the default mode is the reference's
(all ``+``). Within a mode the solution is unique (angles modulo 2π) for the legs of the zoo
(tests/test_ik_modes.py enumerates every solution from many starts to check it), so any way of
finding it (a warm start, a cold start, a multi-start) gives the same configuration: that is
what makes a result independent of the batch.

Rigid (unannotated) joints are not unknowns: they stay at their reference value. A reference configuration where a leg (or an arm) is singular, its Jacobian of lower rank there
than elsewhere (an elbow or a knee straight) or a spherical joint at its gimbal lock, leaves its
mode undefined (the functions vanish there): it is refused (:class:`~stiffpin.exceptions.SingularReferenceError`). A leg whose
annotated joints are redundant at every configuration (an S-P-S leg's spin about its own
line) holds, one at a time, the joint the reference's self-motion moves most at its reference
value until the rest are independent (a documented solution that the stiffness does not depend
on, since a self-motion moves no spring).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stiffpin.exceptions import ConfigurationError, SingularReferenceError
from stiffpin.metrics import JOINT_LIMIT_TOLERANCE
from stiffpin.tolerances import IK_GIMBAL_TOLERANCE as GIMBAL_TOLERANCE
from stiffpin.tolerances import IK_MEET_TOLERANCE as MEET_TOLERANCE
from stiffpin.tolerances import IK_RANK_TOLERANCE as RANK_TOLERANCE

#: Configurations (drawn once, from a fixed seed, in the unknowns' limits) whose largest Jacobian
#: rank is a leg's rank away from singularities: a reference of lower rank is singular.
GENERIC_DRAWS = 4
TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class LegBranch:
    """A leg's inverse-kinematics unknowns and working-mode functions at a reference configuration.

    Attributes
    ----------
    solve_v, solve_q: chain-model velocity and configuration indices of the unknowns.
    held: annotated joints held at their reference value (a redundant leg's self-motion).
    reference_q: array, shape (chain nq,), the reference configuration.
    J_ref: array, shape (6, n), the scaled world-aligned Jacobian over the unknowns there.
    spherical, universal: positions (in the unknowns) of each group of meeting revolutes.
    reference_signs: array, shape (k,), the functions' signs at the reference.
    revolute: array of bool, shape (n,); lower, upper: the unknowns' limits (±inf where none).
    continuous: array of bool, shape (n,): a continuous joint, its q the pair (cos, sin) at
        ``solve_q`` and the next index.
    kernel_unknowns, kernel_checks: (derived) the same as contiguous arrays in the order the
        compiled kernels take them (:func:`stiffpin.ik.kernels.newton_iteration`,
        :func:`stiffpin.ik.kernels.check`).
    """

    solve_v: np.ndarray
    solve_q: np.ndarray
    held: tuple
    reference_q: np.ndarray
    J_ref: np.ndarray
    spherical: tuple
    universal: tuple
    reference_signs: np.ndarray
    revolute: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    continuous: np.ndarray

    @property
    def size(self) -> int:
        """Number of mode functions (characters of a mode)."""
        return 1 + len(self.spherical) + len(self.universal)

    def function_names(self, unknowns) -> tuple[str, ...]:
        """What each mode function is, in order, given the unknowns' joint names (in order)."""
        out = ["the Jacobian's minor (elbows, knees)"]
        out += [f"spherical joint ({', '.join(unknowns[i] for i in group)})" for group in self.spherical]
        out += [f"universal joint ({', '.join(unknowns[i] for i in group)})" for group in self.universal]
        return tuple(out)

    def functions(self, q: np.ndarray, J_world: np.ndarray) -> np.ndarray:
        """The mode functions at solutions ``q`` (N, chain nq) with scaled world-aligned Jacobians
        ``J_world`` (N, 6, n) over the unknowns: shape (N, k).
        """
        out = np.empty((q.shape[0], self.size))
        out[:, 0] = np.linalg.det(self.J_ref.T @ J_world)
        col = 1
        for i, j, k in self.spherical:
            a, b, c = J_world[:, 3:, i], J_world[:, 3:, j], J_world[:, 3:, k]
            out[:, col] = (a[:, 0] * (b[:, 1] * c[:, 2] - b[:, 2] * c[:, 1]) - a[:, 1] * (b[:, 0] * c[:, 2] - b[:, 2] * c[:, 0])
                           + a[:, 2] * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0]))  # det[a b c] of the three axes
            col += 1
        for group in self.universal:
            i = group[0]
            out[:, col] = np.cos(self.angle(q, i) - self.angle(self.reference_q[None], i))
            col += 1
        return out

    def angle(self, q: np.ndarray, i: int) -> np.ndarray:
        """The value [rad or m] of unknown ``i`` at configurations q (N, chain nq): shape (N,)."""
        k = self.solve_q[i]
        return np.arctan2(q[:, k + 1], q[:, k]) if self.continuous[i] else q[:, k]

    def set_values(self, q: np.ndarray, values: np.ndarray) -> None:
        """Set the unknowns of q (N, chain nq) to values (N, n) [rad or m], in place."""
        q[:, self.solve_q] = values
        for i in np.flatnonzero(self.continuous):
            k = self.solve_q[i]
            q[:, k], q[:, k + 1] = np.cos(values[:, i]), np.sin(values[:, i])

    def signs(self, q: np.ndarray, J_world: np.ndarray) -> np.ndarray:
        """+1 / -1 per mode function relative to the reference (+1: as at the reference), shape (N, k); 0 on a zero."""
        return np.sign(self.functions(q, J_world)) * self.reference_signs

    def normalize(self, q: np.ndarray) -> np.ndarray:
        """Bring the revolute unknowns of ``q`` (N, chain nq) back by whole turns, in place, to
        the value nearest the reference's: among those within their limits where they have some
        (a wrist's 0 stays 0 in limits of ±2π, never -2π), else within π of it.

        Returns an array of bool, shape (N,): every unknown within its limits (± tolerance).
        """
        idx, lo, hi, bounded, turn, ref = self._plain
        v = q[:, idx]
        nearest = np.round((ref - v) / TWO_PI)
        lowest, highest = np.ceil((lo - v) / TWO_PI), np.floor((hi - v) / TWO_PI)
        # The turns that bring v nearest the reference inside the limits (the lowest in-limit
        # value where no turn is inside: refused below).
        inside_turns = np.where(lowest <= highest, np.clip(nearest, lowest, highest), lowest)
        shift = np.where(bounded, inside_turns, nearest)
        v += turn * shift * TWO_PI
        q[:, idx] = v
        return np.all(~bounded | ((v >= lo) & (v <= hi)), axis=1)

    def __post_init__(self):
        plain = ~self.continuous  # the unknowns with one coordinate each; limits widened by the tolerance
        idx = self.solve_q[plain]
        object.__setattr__(self, "_plain", (idx, self.lower[plain] - JOINT_LIMIT_TOLERANCE, self.upper[plain] + JOINT_LIMIT_TOLERANCE,
                                            np.isfinite(self.lower[plain]), self.revolute[plain].astype(float), self.reference_q[idx]))
        # The arrays the compiled kernels take (stiffpin.ik.kernels): the unknowns, then the checks.
        solve_v, solve_q = np.ascontiguousarray(self.solve_v, np.int64), np.ascontiguousarray(self.solve_q, np.int64)
        continuous = np.ascontiguousarray(self.continuous, np.bool_)
        object.__setattr__(self, "kernel_unknowns", (solve_v, solve_q, continuous))
        first = [group[0] for group in self.universal]
        object.__setattr__(self, "kernel_checks", (
            solve_v, np.ascontiguousarray(idx, np.int64), *(np.ascontiguousarray(a) for a in self._plain[1:]),
            np.ascontiguousarray(self.J_ref, float), np.array(self.spherical, np.int64).reshape(-1, 3), solve_q[first],
            continuous[first], np.ascontiguousarray(self.reference_q, float), np.ascontiguousarray(self.reference_signs, float)))


def mode_text(signs: np.ndarray) -> str:
    """A mode as text, one ``+``/``-`` per function (``0`` on a function's zero)."""
    return "".join("+" if s > 0 else "-" if s < 0 else "0" for s in signs)


def parse_mode(text: str, size: int, where: str, functions=()) -> np.ndarray:
    """The signs of a mode given as text (``+``/``-`` per function, or ``reference``);
    ``functions`` names them for the message (:meth:`LegBranch.function_names`).
    """
    if text in (None, "", "reference"):
        return np.ones(size)
    if len(text) != size or set(text) - {"+", "-"}:
        named = f" ({'; '.join(functions)})" if functions else ""
        raise ConfigurationError(f"{where}: mode {text!r}; give {size} sign(s), '+' (as at the reference configuration) or '-' "
                                 f"per mode function{named} (docs/parallel.md), e.g. {'+' * size!r}, or 'reference'")
    return np.array([1.0 if c == "+" else -1.0 for c in text])


def _rank(Js: np.ndarray) -> int:
    s = np.linalg.svd(Js, compute_uv=False)
    return int(np.sum(s > RANK_TOLERANCE * max(s[0], 1e-300))) if s.size else 0


def singular_reference(label: str, leg, reference_q: np.ndarray, rank: int, generic: int, why: str) -> SingularReferenceError:
    """The refusal of a reference at a singularity of ``leg``: its unknowns' values there, the
    leg (``label``: "leg" or "arm") and the fix, in one line.
    """
    values = _unknown_values(leg, reference_q)
    zero = " (the URDF's zero)" if not any(values.values()) else ""
    shown = ", ".join(f"{k}={v:.6g}" for k, v in values.items())
    return SingularReferenceError(
        f"the reference configuration{zero}, {shown}, is a singularity of {label} {leg.tip!r} ({why}), so its working modes are undefined "
        "there; choose a reference off it: <reference><joint name=\"...\" value=\"...\"/></reference> in the annotations (stiffpin init "
        "writes a generic one), robot.reference, reference= or --reference NAME=VALUE", leg.tip, rank, generic)


def _unknown_values(leg, q: np.ndarray) -> dict:
    """{joint: value [rad or m]} of the leg's unknowns at a chain configuration q."""
    model = leg.chain.model
    out = {}
    for name, k in zip(leg.ik_joints, leg.ik_q):
        continuous = model.joints[model.getJointId(name)].nq == 2
        out[name] = float(np.arctan2(q[k + 1], q[k])) if continuous else float(q[k])
    return out


def generic_rank(leg, reference_q: np.ndarray, scale: np.ndarray, J_reference: np.ndarray) -> int:
    """The rank of ``leg``'s scaled Jacobian over its unknowns away from singularities: the
    largest at :data:`GENERIC_DRAWS` configurations, the reference's with every unknown drawn in
    its limits (±π for an unbounded angle, ±the characteristic length for a prismatic joint).
    ``J_reference``: the chain's frame Jacobian at the reference (a revolute's column turns).
    """
    chain = leg.chain
    model, data = chain.model, chain.data
    rng = np.random.default_rng(20261223)
    best = 0
    for _ in range(GENERIC_DRAWS):
        q = np.array(reference_q, float)
        for name, k in zip(leg.ik_joints, leg.ik_q):
            j = model.joints[model.getJointId(name)]
            lo, hi = model.lowerPositionLimit[k], model.upperPositionLimit[k]
            revolute = j.nq == 2 or np.linalg.norm(J_reference[3:, j.idx_v]) > 1e-12
            if j.nq == 2 or not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
                lo, hi = (-np.pi, np.pi) if revolute else (-float(scale[0]), float(scale[0]))
            value = rng.uniform(lo, hi)
            if j.nq == 2:
                q[k : k + 2] = np.cos(value), np.sin(value)
            else:
                q[k] = value
        J = pin.computeFrameJacobian(model, data, q, chain.frame_id, pin.LOCAL_WORLD_ALIGNED).reshape(6, -1)
        best = max(best, _rank(J[:, leg.ik_v] / scale[:, None]))
    return best


def build_branch(leg, reference_q: np.ndarray, scale: np.ndarray, label: str = "leg") -> LegBranch:
    """The unknowns and mode functions of ``leg`` at the chain configuration ``reference_q``.

    Raises
    ------
    SingularReferenceError: where the reference is a singularity of the leg (``label`` says what
        the chain is in the message: ``"leg"`` or ``"arm"``).
    """
    chain = leg.chain
    model, data = chain.model, chain.data
    J = pin.computeFrameJacobian(model, data, np.asarray(reference_q, float), chain.frame_id, pin.LOCAL_WORLD_ALIGNED).reshape(6, -1)
    cols = list(range(len(leg.ik_v)))
    held = []
    Js = J[:, leg.ik_v] / scale[:, None]
    rank = _rank(Js)
    if rank < len(cols):  # a singular reference, or a leg redundant everywhere (a self-motion)
        generic = generic_rank(leg, reference_q, scale, J)
        if rank < generic:
            raise singular_reference(label, leg, reference_q, rank, generic, f"its Jacobian has rank {rank} there, {generic} elsewhere")
    while cols:
        s, Vt = np.linalg.svd(Js[:, cols])[1:]
        rank = int(np.sum(s > RANK_TOLERANCE * max(s[0], 1e-300)))
        if rank == len(cols):
            break
        null = Vt[rank:].T  # (n, n - rank): the reference's self-motions
        weight = np.round(np.linalg.norm(null, axis=1), 9)
        drop = int(np.argmax(weight))  # the first of the joints the self-motion moves most
        held.append(leg.ik_joints[cols[drop]])
        del cols[drop]
    solve_v, solve_q = leg.ik_v[cols], leg.ik_q[cols]
    J_ref = Js[:, cols]
    omega = J[3:, solve_v]
    v = J[:3, solve_v]
    revolute = np.linalg.norm(omega, axis=0) > 1e-12
    length = float(scale[0])  # the characteristic length [m]
    points = [np.cross(omega[:, i], v[:, i]) / (omega[:, i] @ omega[:, i]) if revolute[i] else None for i in range(len(cols))]

    def meet(i, j):
        a, b = omega[:, i], omega[:, j]
        n = np.cross(a, b)
        if np.linalg.norm(n) < 1e-6 * np.linalg.norm(a) * np.linalg.norm(b):
            return None  # parallel axes do not meet
        # The point of axis i closest to axis j, if the two meet.
        d = points[j] - points[i]
        if abs(d @ n) / np.linalg.norm(n) > MEET_TOLERANCE * length:
            return None
        t = np.cross(d, b) @ n / (n @ n)
        return points[i] + t * a

    spherical, universal = [], []
    i = 0
    while i < len(cols) - 1:
        if not (revolute[i] and revolute[i + 1]):
            i += 1
            continue
        p = meet(i, i + 1)
        if p is None:
            i += 1
            continue
        if i + 2 < len(cols) and revolute[i + 2]:
            r = p - points[i + 2]
            a = omega[:, i + 2]
            if np.linalg.norm(np.cross(r, a)) / np.linalg.norm(a) <= MEET_TOLERANCE * length:
                spherical.append((i, i + 1, i + 2))
                i += 3
                continue
        universal.append((i, i + 1))
        i += 2
    continuous = np.array([model.joints[model.getJointId(leg.ik_joints[c])].nq == 2 for c in cols], dtype=bool)
    lower = np.asarray(model.lowerPositionLimit[solve_q], float).copy()
    upper = np.asarray(model.upperPositionLimit[solve_q], float).copy()
    bounded = np.isfinite(lower) & np.isfinite(upper) & (upper > lower) & ~continuous
    lower[~bounded], upper[~bounded] = -np.inf, np.inf
    branch = LegBranch(solve_v, solve_q, tuple(held), np.array(reference_q, float), J_ref, tuple(spherical), tuple(universal),
                       np.ones(1 + len(spherical) + len(universal)), revolute, lower, upper, continuous)
    values = branch.functions(branch.reference_q[None], J_ref[None])[0]
    for k, group in enumerate(spherical):
        if abs(values[1 + k]) <= GIMBAL_TOLERANCE:
            names = ", ".join(leg.ik_joints[cols[i]] for i in group)
            raise singular_reference(label, leg, reference_q, len(cols), len(cols), f"its spherical joint ({names}) is at its gimbal lock, the three axes in one plane")
    ref_signs = np.sign(values)
    ref_signs[ref_signs == 0] = 1.0  # (a universal joint's cosine is 1 there; the minor is positive at full rank)
    return LegBranch(solve_v, solve_q, tuple(held), branch.reference_q, J_ref, tuple(spherical), tuple(universal), ref_signs,
                     revolute, lower, upper, continuous)
