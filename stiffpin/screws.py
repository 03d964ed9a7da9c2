"""Screw axes: a twist read as a rotation about an axis through a point, or a translation.

Free motions (twists a robot cannot resist) and rigid motions (twists it cannot follow) are
reported as screws: direction, a point on the axis, pitch; rounded to :data:`REPR_RTOL` for
printing. A set of free rotations through one point is given about that point, in a canonical
basis (world axes where the set allows).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stiffpin.metrics import RANK_RTOL
from stiffpin.spatial import canonical_basis, skew


@dataclass(frozen=True)
class Screw:
    """A free motion read as a screw.

    direction: unit axis (world-aligned or local axes, as the result).
    point: a point on the axis [m], in the world frame (or the frame, for local axes).
    pitch: [m/rad]; ``inf`` for a pure translation, 0 for a pure rotation.
    twist: the twist (v, w) at the reference point.
    """

    direction: np.ndarray
    point: np.ndarray
    pitch: float
    twist: np.ndarray

    @property
    def kind(self) -> str:
        if np.isinf(self.pitch):
            return "translation"
        return "rotation" if abs(self.pitch) < 1e-9 else "screw"

    def describe(self, kind: str = "free") -> str:
        """One phrase: ``"free rotation about (...) through (...)"``; ``kind="rigid"`` for a twist
        the robot cannot follow.
        """
        d = ", ".join(f"{x:.4g}" for x in _clean(self.direction))
        if self.kind == "translation":
            v, w = self.twist[:3], self.twist[3:]
            if np.linalg.norm(w) > 1e-9 * np.linalg.norm(v):  # read as one: the axis is far (FAR_AXIS_LENGTHS)
                distance = np.linalg.norm(np.cross(w, v)) / (w @ w)
                return f"{kind} translation along ({d}) (nearly: a rotation about an axis {distance:.3g} m away)"
            return f"{kind} translation along ({d})"
        p = ", ".join(f"{x:.4g}" for x in _clean(self.point))
        if self.kind == "rotation":
            return f"{kind} rotation about ({d}) through ({p})"
        return f"{kind} screw motion about ({d}) through ({p}), pitch {self.pitch:.4g} m/rad"

    def __repr__(self) -> str:
        # Rounded to the rank tolerance: round-off below it is noise, not a direction.
        def show(a) -> str:
            return "(" + ", ".join(f"{x:.6g}" for x in _clean(a, REPR_RTOL)) + ")"

        pitch = "inf" if np.isinf(self.pitch) else f"{0.0 if abs(self.pitch) < REPR_RTOL else self.pitch:.6g}"
        return f"Screw({self.kind}, direction={show(self.direction)}, point={show(self.point)}, pitch={pitch})"

    def as_dict(self) -> dict:
        return {"kind": self.kind, "direction": _clean(self.direction).tolist(), "point": _clean(self.point).tolist(),
                "pitch": None if np.isinf(self.pitch) else float(self.pitch), "twist": _clean(self.twist).tolist()}


#: Relative size below which reprs show a component as 0 (round-off, below the rank tolerance).
REPR_RTOL = 1e-9


def _clean(a: np.ndarray, tol: float = 1e-12) -> np.ndarray:
    a = np.asarray(a, float)
    scale = max(np.max(np.abs(a)), 1.0) if a.size else 1.0
    return np.where(np.abs(a) < tol * scale, 0.0, a) + 0.0


#: A rotation about an axis farther than this many characteristic lengths from the reference
#: point is read as a translation: across the robot its motion differs from one by under 1 %
#: (a nearly pure translation was described as a rotation about a point 120 m away, issue 27).
FAR_AXIS_LENGTHS = 100.0


def screw_of_twist(twist: np.ndarray, origin: np.ndarray, characteristic_length: float) -> Screw:
    """Read a twist (v, w) given at point ``origin`` as a screw axis (a translation where the axis
    lies beyond :data:`FAR_AXIS_LENGTHS` characteristic lengths).
    """
    v, w = twist[:3], twist[3:]
    far = np.linalg.norm(np.cross(w, v)) > FAR_AXIS_LENGTHS * characteristic_length * (w @ w)
    if far or np.linalg.norm(w) * characteristic_length <= 1e-9 * np.linalg.norm(v):
        return Screw(v / np.linalg.norm(v), np.asarray(origin, float), float("inf"), twist)
    w2 = w @ w
    return Screw(w / np.sqrt(w2), np.asarray(origin, float) + np.cross(w, v) / w2, float(w @ v / w2), twist)


def free_motion_screws(free: np.ndarray, origin: np.ndarray, characteristic_length: float) -> list[Screw]:
    """Screws for a basis of free twists, chosen to read well.

    The basis is changed so that its rotational parts are orthonormal (world axes when they span
    all three), and pure translations come apart from rotations: three free rotations about one
    point read as rotations about x, y and z through that point.
    """
    k = free.shape[1]
    if k == 0:
        return []
    Omega = free[3:]
    U, S, Vt = np.linalg.svd(Omega, full_matrices=True)
    rot_rank = int(np.sum(S > RANK_RTOL * max(S.max(initial=0.0), 1e-300) / characteristic_length)) if S.size else 0
    rot_rank = min(rot_rank, k)
    # Columns Vt[:rot_rank] carry rotation, the rest are pure translations.
    V = Vt.T
    rotational = free @ V[:, :rot_rank] / S[:rot_rank]  # rotation parts now orthonormal (= U[:, :r])
    translational = free @ V[:, rot_rank:]
    if rot_rank:
        # Rotation parts in the canonical basis of their span (x, y, z when they span all three).
        rotational = rotational @ (U[:, :rot_rank].T @ canonical_basis(U[:, :rot_rank]))
    centre = common_centre(rotational, origin, characteristic_length) if rotational.shape[1] >= 2 and not translational.shape[1] else None
    screws = []
    if translational.shape[1]:
        # Remove their rotational residue and orthonormalize the translations.
        Q = canonical_basis(np.linalg.qr(translational[:3])[0])
        for i in range(Q.shape[1]):
            t = np.concatenate([Q[:, i], np.zeros(3)])
            screws.append(screw_of_twist(t, origin, characteristic_length))
    for i in range(rotational.shape[1]):
        twist = rotational[:, i].copy()
        # A free rotation plus any free translation is free: drop translation along free ones.
        if translational.shape[1]:
            Q, _ = np.linalg.qr(translational[:3])
            twist[:3] -= Q @ (Q.T @ twist[:3])
        screw = screw_of_twist(twist, origin, characteristic_length)
        if centre is not None:
            screw = Screw(screw.direction, centre, screw.pitch, screw.twist)
        screws.append(screw)
    return screws


def rigid_motion_screws(rigid: np.ndarray, origin: np.ndarray, characteristic_length: float) -> list[Screw]:
    """Screws for a basis of rigid twists (shape (6, k), twists the robot cannot follow), read as
    :func:`free_motion_screws` reads free ones (a basis of twists either way).
    """
    return free_motion_screws(rigid, origin, characteristic_length)


def common_centre(rotational: np.ndarray, origin: np.ndarray, characteristic_length: float) -> np.ndarray | None:
    """The point all these free rotations pass through, if there is one.

    Rotations (v_i, w_i) at O pass through p when v_i = (p - O) x w_i = -[w_i]x (p - O); p is
    solved in least squares and kept only if it explains every v_i.

    Returns
    -------
    array, shape (3,) [m], or None.
    """
    k = rotational.shape[1]
    A = np.vstack([-skew(rotational[3:, i]) for i in range(k)])
    b = rotational[:3].T.reshape(-1)
    d, *_ = np.linalg.lstsq(A, b, rcond=None)
    if np.linalg.norm(A @ d - b) > 1e-9 * max(np.linalg.norm(b), characteristic_length * np.linalg.norm(rotational[3:])):
        return None
    return np.asarray(origin, float) + d
