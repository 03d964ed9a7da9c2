"""Joint limits, one rule everywhere: a value is within its limits up to
:data:`~stiffpin.metrics.JOINT_LIMIT_TOLERANCE`, a revolute angle modulo 2π
(:func:`~stiffpin.spatial.wrap_angle`); configurations given by the user, analyses, compliance
and map grids are all checked by these functions, with one message.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from stiffpin import metrics
from stiffpin.exceptions import ConfigurationError
from stiffpin.spatial import wrap_angle


def joint_kind(model: pin.Model, name: str) -> str:
    """``"prismatic"`` or ``"revolute"`` (revolute and continuous joints) for a joint of ``model``."""
    short = model.joints[model.getJointId(name)].shortname()
    return "prismatic" if "P" in short.replace("JointModel", "")[:2] else "revolute"


def periodic_coordinates(model: pin.Model) -> np.ndarray:
    """Per coordinate of q, shape (nq,): True for a 1-coordinate revolute joint's angle."""
    periodic = np.zeros(model.nq, dtype=bool)
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        if j.nq == 1 and joint_kind(model, model.names[jid]) == "revolute":
            periodic[j.idx_q] = True
    return periodic


def refuse_outside(model: pin.Model, periodic: np.ndarray, name: str, index: int, value: float) -> None:
    """The one message for a joint value outside its limits (a map marks such a point unreachable)."""
    lo, hi = model.lowerPositionLimit[index : index + 1], model.upperPositionLimit[index : index + 1]
    periodic = periodic[index : index + 1]
    if metrics.within_limits(np.array([[value]]), lo, hi, periodic)[0]:
        return
    unit = "rad" if periodic[0] else "m"
    raise ConfigurationError(f"joint {name!r} = {value:.6g} {unit} is outside its limits [{lo[0]:.6g}, {hi[0]:.6g}] {unit}"
                             f"{' (angles modulo 2π)' if periodic[0] else ''}; give a value within them (a map marks such a point unreachable)")


def checked_value(model: pin.Model, periodic: np.ndarray, name: str, index: int, value: float) -> float:
    """``value`` of a 1-coordinate joint, refused outside its limits; a revolute angle moved by
    whole turns into them (the configuration a map computes for it).
    """
    given = value
    if periodic[index]:
        value = float(wrap_angle(value, model.lowerPositionLimit[index], model.upperPositionLimit[index], metrics.JOINT_LIMIT_TOLERANCE))
    refuse_outside(model, periodic, name, index, value)
    if periodic[index]:
        warn_if_degrees(name, given, value)  # accepted, a turn or more away: likely degrees
    return value


def degrees_note(name: str, value: float, computed: float) -> str | None:
    """The note for a revolute joint's value beyond a turn (|value| > 2π), computed modulo 2π at
    ``computed`` but likely in degrees (issue 27); None for a value within a turn.
    """
    if not abs(value) > 2 * np.pi:
        return None
    return (f"joint {name!r} = {value:.6g} rad is beyond a turn, computed as {computed:.6g} rad; if it is in degrees, "
            f"give {np.radians(value):.6g} rad")


def warn_if_degrees(name: str, value: float, computed: float) -> None:
    """:func:`degrees_note` as a :class:`~stiffpin.exceptions.LikelySlipWarning`."""
    note = degrees_note(name, value, computed)
    if note:
        import warnings

        from stiffpin.exceptions import LikelySlipWarning

        warnings.warn(note, LikelySlipWarning, stacklevel=4)


def check_within_limits(model: pin.Model, periodic: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``q`` (shape (nq,)) if every limited joint is within its limits; else a ConfigurationError
    naming the first joint outside, its value and its limits.
    """
    if metrics.within_limits(q[None], model.lowerPositionLimit, model.upperPositionLimit, periodic)[0]:
        return q
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        if j.nq == 1:
            refuse_outside(model, periodic, model.names[jid], j.idx_q, float(q[j.idx_q]))
    return q


def wrap_to_limits(model: pin.Model, Q: np.ndarray, indices=None) -> tuple[np.ndarray, np.ndarray]:
    """Configurations with each limited revolute angle moved by whole turns into its limits
    (:func:`~stiffpin.spatial.wrap_angle`), and which of them are then within every limit.

    Parameters
    ----------
    model: the robot's Pinocchio model (``robot.model``).
    Q: array, shape (N, nq), configurations in its q order [rad or m].
    indices: the q indices checked (default: all).

    Returns
    -------
    (Q, ok): a new array, shape (N, nq); array of bool, shape (N,), as
    :func:`stiffpin.metrics.within_limits` with :data:`~stiffpin.metrics.JOINT_LIMIT_TOLERANCE`.
    """
    Q = np.array(Q, dtype=float)
    lower, upper = np.array(model.lowerPositionLimit), np.array(model.upperPositionLimit)
    chosen = np.arange(model.nq) if indices is None else np.asarray(indices, dtype=int)
    for j in model.joints[1:]:
        if j.nq == 1 and j.idx_q in chosen and joint_kind(model, model.names[j.id]) == "revolute":
            Q[:, j.idx_q] = wrap_angle(Q[:, j.idx_q], lower[j.idx_q], upper[j.idx_q], metrics.JOINT_LIMIT_TOLERANCE)
    keep = np.zeros(model.nq, dtype=bool)
    keep[chosen] = True
    return Q, metrics.within_limits(Q, np.where(keep, lower, -np.inf), np.where(keep, upper, np.inf))



def outside_limits(model: pin.Model, periodic: np.ndarray, q: np.ndarray) -> dict:
    """The 1-coordinate joints of ``q`` (shape (nq,)) outside their limits, by the rule of
    :func:`check_within_limits`: {joint name: (value, lower, upper)} [rad or m], empty when none.
    """
    return named_outside_limits(model, periodic, {model.names[j.id]: float(q[j.idx_q]) for j in model.joints[1:] if j.nq == 1})


def rows_within_limits(model: pin.Model, periodic: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Per row of Q (N, nq), whether every 1-coordinate joint is within its limits, by the rule of
    :func:`outside_limits` (a row with a NaN is not).
    """
    idx = np.array([j.idx_q for j in model.joints[1:] if j.nq == 1], dtype=int)
    lower, upper = np.asarray(model.lowerPositionLimit)[idx], np.asarray(model.upperPositionLimit)[idx]
    return metrics.within_limits(np.asarray(Q, float)[:, idx], lower, upper, np.asarray(periodic)[idx]) & np.all(np.isfinite(Q), axis=1)


def named_outside_limits(model: pin.Model, periodic: np.ndarray, values) -> dict:
    """The joints of ``values`` ({1-coordinate joint name: value [rad or m]}, e.g. a parallel
    robot's actuator commands) outside their limits, by the rule of :func:`check_within_limits`:
    {joint name: (value, lower, upper)}, in the order given, empty when none.
    """
    out = {}
    for name, value in values.items():
        i = model.joints[model.getJointId(name)].idx_q
        lo, hi = model.lowerPositionLimit[i : i + 1], model.upperPositionLimit[i : i + 1]
        if not metrics.within_limits(np.array([[value]]), lo, hi, periodic[i : i + 1])[0]:
            out[name] = (float(value), float(lo[0]), float(hi[0]))
    return out
