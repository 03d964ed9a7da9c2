"""What is asked of a robot, in one vocabulary for every entry point.

A request says *where* (a configuration ``q``, a ``pose`` of the frame solved from a reference
configuration, or a parallel robot's ``actuators``), *at* (the ``frame``, a tool point ``tcp``
fixed in it, the ``axes``), *under* (a ``wrench``, ``gravity``, loaded or not), *how* (the
``method``) and what to do *on failure* (``on_failure``). Every library entry point of
:class:`~stiffpin.model.Robot` and :class:`~stiffpin.parallel.ParallelRobot` takes these
keywords with the same meaning; the command line parses them once (:mod:`stiffpin.cli.common`)
for every subcommand, and an option that cannot apply to an entry point is refused in one line
naming both (:func:`refuse`).

The tool point is the one place where a result moves from the frame's origin to a point fixed
in the frame (eq. (6)): :class:`ToolPoint`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stiffpin.exceptions import ConfigurationError
from stiffpin.spatial import axes_block, point_transfer, tool_offset

#: What an entry point does where a pose cannot be solved or a stiffness does not exist:
#: ``"raise"`` the error, or ``"nan"``: that item's result is NaN (and, for the inverse
#: kinematics, its ``ok`` False).
ON_FAILURE = ("raise", "nan")
#: World-aligned axes at the reference point, or the frame's (tool frame's) own axes.
AXES = ("world", "local")


def checked_on_failure(value) -> str:
    """``value`` if it is one of :data:`ON_FAILURE`; anything else is refused by name."""
    if not isinstance(value, str) or value not in ON_FAILURE:
        raise ConfigurationError(f"on_failure={value!r}; choose 'raise' or 'nan'")
    return value


def nan_where_refused(compute, items, on_failure: str, refusals=None) -> np.ndarray:
    """``compute(items)``, shape (N, 6, 6); with ``on_failure="nan"`` an item it refuses
    (:class:`~stiffpin.exceptions.SingularityError`, or ``refusals``) is NaN and the others are
    computed: the batch is tried whole, then item by item where it was refused.
    """
    from stiffpin.exceptions import SingularityError

    refusals = refusals or (SingularityError,)
    if checked_on_failure(on_failure) == "raise":
        return compute(items)
    try:
        return compute(items)
    except refusals:
        pass  # one item without a result must not sink the others: item by item below
    out = np.full((len(items), 6, 6), np.nan)
    for i in range(len(items)):
        try:
            out[i] = compute(items[i : i + 1])[0]
        except refusals:
            continue  # NaN: this item has no result
    return out


def checked_axes(value) -> str:
    """``value`` if it is one of :data:`AXES`."""
    if not isinstance(value, str) or value not in AXES:
        raise ConfigurationError(f"axes={value!r}; choose 'world' or 'local'")
    return value


def refuse(option: str, entry: str, why: str = "") -> None:
    """Raise the one-line refusal of an option an entry point cannot apply."""
    raise ConfigurationError(f"{option} does not apply to {entry}" + (f": {why}" if why else ""))


#: The values of an option that ask for nothing beyond the default (given or not, they are no request).
NEUTRAL = {"method": (None, "auto"), "axes": (None, "world")}


def refuse_given(entry: str, why: str, **options) -> None:
    """Refuse each of ``options`` that asks for something (see :data:`NEUTRAL`): the request's
    keywords are taken by every entry point, so one that cannot apply is named, not a TypeError.
    """
    for name, value in options.items():
        if value not in NEUTRAL.get(name, (None,)):
            refuse(f"{name}={value!r}", entry, why)


@dataclass(frozen=True, eq=False)
class ToolPoint:
    """A tool frame fixed in the analyzed frame, and how results move there (eq. (6)).

    offset: array, shape (4, 4): the tool frame in the frame's axes (``tool_offset(tcp)``).

    Twists in world-aligned axes: the tool point's twist is ``X t`` for the frame origin's twist
    ``t``, with ``X = point_transfer(o - p)`` (o the frame's origin, p the tool point); wrenches
    applied at the tool point act at the frame's origin as ``X^T w``; so stiffness becomes
    ``X^-T K X^-1`` and compliance ``X C X^T``.
    """

    offset: np.ndarray

    @classmethod
    def of(cls, tcp, reach: float | None = None) -> ToolPoint | None:
        """The tool point of ``tcp`` (x y z [m], x y z roll pitch yaw [m, rad] or 4x4), or None;
        ``reach``: the robot's size [m], beyond which an offset warns of millimetres (:func:`tool_offset`).
        """
        if tcp is None or isinstance(tcp, ToolPoint):
            return tcp
        offset = tool_offset(tcp, reach=reach)
        return cls(offset)

    def arm(self, T: np.ndarray) -> np.ndarray:
        """The lever from the frame's origin to the tool point [m], world axes, shape (..., 3)."""
        return np.asarray(T)[..., :3, :3] @ self.offset[:3, 3]

    def placements(self, T: np.ndarray) -> np.ndarray:
        """The tool frame's placements, shape (..., 4, 4), from the frame's ``T``."""
        return np.asarray(T) @ self.offset

    def twist_transfer(self, T: np.ndarray) -> np.ndarray:
        """X, shape (..., 6, 6): the tool point's twist from the frame origin's (world axes)."""
        return point_transfer(-self.arm(T))

    def stiffness(self, K: np.ndarray, T: np.ndarray) -> np.ndarray:
        """Stiffness at the tool point from the stiffness at the frame's origin (world axes)."""
        X_inv = point_transfer(self.arm(T))
        K = np.swapaxes(X_inv, -1, -2) @ K @ X_inv
        return 0.5 * (K + np.swapaxes(K, -1, -2))

    def compliance(self, C: np.ndarray, T: np.ndarray) -> np.ndarray:
        """Compliance at the tool point from the compliance at the frame's origin (world axes)."""
        X = self.twist_transfer(T)
        C = X @ C @ np.swapaxes(X, -1, -2)
        return 0.5 * (C + np.swapaxes(C, -1, -2))

    def wrench_at_frame(self, wrench: np.ndarray, T: np.ndarray) -> np.ndarray:
        """The wrench at the frame's origin equivalent to ``wrench`` applied at the tool point."""
        X = self.twist_transfer(T)
        return np.einsum("...ji,...j->...i", X, np.asarray(wrench, float))

    def coordinates(self) -> list[float]:
        """(x, y, z, roll, pitch, yaw) [m, rad] of the offset, for reports."""
        from stiffpin.spatial import pose_to_coordinates

        return pose_to_coordinates(self.offset).tolist()


def with_world_wrench(result, wrench):
    """``result`` (a :class:`~stiffpin.analysis.StiffnessResult` or
    :class:`~stiffpin.analysis.ComplianceResult`, already at its reference point and in its axes)
    holding ``wrench``, given in world-aligned axes as the request's wrench always is, turned to
    the result's axes (the frame's, the tool frame's, own for ``axes="local"``): its deflection is
    then the same physical twist whatever the axes it is read in.
    """
    import dataclasses

    from stiffpin.metrics import checked_wrench

    if wrench is None:
        return dataclasses.replace(result, wrench=None)
    w = checked_wrench(wrench)
    if result.axes == "local":
        w = axes_block(np.asarray(result.placement)[:3, :3]).T @ w
    w = np.array(w, float)
    w.setflags(write=False)
    return dataclasses.replace(result, wrench=w)


def reported(matrix: np.ndarray, T: np.ndarray, tool: ToolPoint | None, axes: str, kind: str = "stiffness") -> np.ndarray:
    """A stiffness or compliance computed in world-aligned axes at the frame's origin, as asked:
    moved to the tool point (if any), then turned to the (tool) frame's own axes for ``axes="local"``.

    Parameters
    ----------
    matrix: array, shape (N, 6, 6); T: array, shape (N, 4, 4), the frame's placements.
    kind: ``"stiffness"`` or ``"compliance"``.
    """
    if tool is not None:
        matrix = tool.stiffness(matrix, T) if kind == "stiffness" else tool.compliance(matrix, T)
        T = tool.placements(T)
    if axes == "local":
        B = axes_block(np.asarray(T)[..., :3, :3])
        matrix = np.swapaxes(B, -1, -2) @ matrix @ B
    return matrix
