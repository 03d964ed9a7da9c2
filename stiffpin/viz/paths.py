"""The configurations an animation goes through: a sweep of one coordinate, or a table of them.

Both give ``(kind, configurations)`` for :meth:`stiffpin.viz.Viewer.animate`: kind ``"q"`` (joint
mappings [rad or m]), ``"pose"`` (platform poses x, y, z, roll, pitch, yaw [m, rad], arrays of
shape (6,)) or ``"actuators"`` (actuator mappings [m or rad]). Reading them from command-line
text or a CSV file is the command line's part (:mod:`stiffpin.cli.view`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from stiffpin.exceptions import ConfigurationError, NameNotFound
from stiffpin.spatial import POSE_COORDINATES

#: The column of a path table that holds the time [s] of each row.
TIME_COLUMN = "t"
#: What a coordinate of each control mode (``robot.control_modes``) is called in messages.
MODE_NOUNS = {"q": "joint", "pose": "pose coordinate", "actuators": "actuator"}
#: What the columns of a path table of each control mode are.
MODE_COLUMNS = {"q": "joint names", "pose": "all of the pose's", "actuators": "every actuator"}


def sweep_kind(robot, name: str) -> str:
    """What sweeping ``name`` moves: ``"q"`` (a joint of a serial robot), ``"pose"`` (a pose
    coordinate x, y, z, roll, pitch, yaw of a parallel robot) or ``"actuators"`` (an actuator).

    Raises
    ------
    NameNotFound: when ``name`` is none of these.
    """
    for mode in robot.control_modes:
        if name in robot.mode_coordinates(mode):
            return mode
    noun = " or ".join(MODE_NOUNS[mode] for mode in robot.control_modes)
    raise NameNotFound(noun, name, [n for mode in robot.control_modes for n in robot.mode_coordinates(mode)], where=robot.path)


def sweep(robot, name: str, values, *, q=None, pose=None, actuators=None) -> tuple[str, list]:
    """The configurations where ``name`` takes each of ``values``, the others held at the given ones.

    Parameters
    ----------
    name: a joint (serial robot), a pose coordinate x, y, z, roll, pitch, yaw (parallel robot), or
        an actuator (parallel robot); see :func:`sweep_kind`.
    values: array, shape (n,), its values [rad or m].
    q: the other joints' values (serial robot; joints not named are at zero).
    pose: the other pose coordinates (x, y, z, roll, pitch, yaw) [m, rad] (default: the home pose).
    actuators: every actuator's value, for a sweep over an actuator.

    Returns
    -------
    (kind, configurations): kind is ``"q"``, ``"pose"`` or ``"actuators"``, for :meth:`Viewer.animate`.
    """
    kind = sweep_kind(robot, name)
    held = {k for k, v in (("q", q), ("pose", pose), ("actuators", actuators)) if v is not None}
    if held - {kind}:
        moved = {"q": "a joint", "pose": "the platform pose", "actuators": "an actuator"}[kind]
        wrong = " or ".join(f"{k}=" for k in sorted(held - {kind}))
        raise ConfigurationError(f"a sweep of {name} moves {moved}: hold the others with {kind}=, not {wrong}")
    if kind == "pose":
        if pose is None:
            from stiffpin.maps import home_pose

            pose = home_pose(robot)
        base = np.asarray(pose, float)
        if base.shape != (6,):
            raise ConfigurationError("a sweep over a pose coordinate needs the pose as x y z roll pitch yaw")
        out = []
        for v in values:
            p = base.copy()
            p[POSE_COORDINATES.index(name)] = v
            out.append(p)
        return "pose", out
    if kind == "actuators":
        if actuators is None:
            raise ConfigurationError(f"a sweep of {name} moves an actuator: give the others' values with actuators=")
        return "actuators", [{**actuators, name: float(v)} for v in values]
    base = dict(q or {})
    return "q", [{**base, name: float(v)} for v in values]


def path_kind(robot, columns: Sequence[str]) -> str:
    """What a table with these column names holds: ``"q"``, ``"pose"`` or ``"actuators"``.

    The columns (besides an optional :data:`TIME_COLUMN`) are joint names (serial robot; joints not
    named at zero), or x, y, z, roll, pitch, yaw (parallel robot: all six), or actuator names
    (parallel robot: all of them).

    Raises
    ------
    ConfigurationError: for any other set of columns.
    """
    names = [c for c in columns if c != TIME_COLUMN]
    for mode in robot.control_modes:
        wanted = set(robot.mode_coordinates(mode))
        # joint values may name some joints (the others at zero); a pose or actuators, all
        if names and (set(names) <= wanted if mode == "q" else set(names) == wanted):
            return mode
    valid = ", or ".join(f"{MODE_COLUMNS[mode]} ({', '.join(robot.mode_coordinates(mode))})" for mode in robot.control_modes)
    raise ConfigurationError(f"header {','.join(columns)!r}: the columns must be {valid}, and optionally {TIME_COLUMN} [s]")


def path_configurations(robot, columns: Sequence[str], table) -> tuple[str, list, list | None]:
    """The configurations of a table, one a row, and their times.

    Parameters
    ----------
    columns: the column names, as for :func:`path_kind`.
    table: array, shape (n, len(columns)), n >= 1: the values [m, rad; s in column t].

    Returns
    -------
    (kind, configurations, times [s] or None), for :meth:`Viewer.animate`; a pose is an array of
    shape (6,) in the order x, y, z, roll, pitch, yaw whatever the columns' order.
    """
    kind = path_kind(robot, columns)
    table = np.asarray(table, float)
    if table.ndim != 2 or table.shape[0] < 1 or table.shape[1] != len(columns):
        raise ConfigurationError(f"a path table needs at least one row of {len(columns)} values, got shape {table.shape}")
    if not np.all(np.isfinite(table)):
        raise ConfigurationError("every value of a path must be finite")
    configurations, times = [], []
    for row in table:
        values = {c: float(v) for c, v in zip(columns, row)}
        if TIME_COLUMN in values:
            times.append(values.pop(TIME_COLUMN))
        configurations.append(np.array([values[c] for c in POSE_COORDINATES]) if kind == "pose" else values)
    if times and any(b <= a for a, b in zip(times, times[1:])):
        raise ConfigurationError(f"the times in column {TIME_COLUMN} must increase")
    return kind, configurations, (times or None)
