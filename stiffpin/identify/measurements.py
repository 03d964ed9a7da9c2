"""The measurement table of an identification: one row per experiment.

Columns, named in the header (docs/identify.md):

- where: one column per joint, by name (joints not given at zero), or ``x y z roll pitch yaw``
  [m, rad], the pose of the robot's stiffness frame (the endpoint, a parallel robot's platform),
  solved in its working mode from the robot's reference configuration;
- the applied wrench ``fx fy fz mx my mz`` [N, N·m] at the stiffness frame's origin, world axes;
- per measured target K = 1, 2, ...: its position on the end effector ``pK_x pK_y pK_z`` [m] in
  the stiffness frame's axes, its measured displacement under the wrench ``dK_x dK_y dK_z``
  [m] in world axes, and that measurement's standard deviation ``sK`` [m].

The table is a CSV file (``#`` starts a comment line) or a mapping {column name: values}.
Every malformed table is a :class:`~stiffpin.exceptions.MeasurementError` naming the file, the
line (a mapping's row) and the column, and the fix.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from stiffpin.exceptions import ConfigurationError, MeasurementError
from stiffpin.spatial import POSE_COORDINATES

WRENCH_COLUMNS = ("fx", "fy", "fz", "mx", "my", "mz")
TARGET_FIELDS = ("p{k}_x", "p{k}_y", "p{k}_z", "d{k}_x", "d{k}_y", "d{k}_z", "s{k}")
_TARGET_COLUMN = re.compile(r"^([pd])(\d+)_([xyz])$|^s(\d+)$")
#: Most experiments in one table (rows): far beyond a calibration campaign, and the observation
#: matrix (3 rows per target and experiment) stays a few hundred MB at most.
MAX_EXPERIMENTS = 100_000
#: Most targets per experiment.
MAX_TARGETS = 64
#: Where a mapping's rows are counted from in messages.
MAPPING_SOURCE = "<measurements>"


@dataclass(frozen=True)
class Measurements:
    """A checked measurement table.

    Attributes
    ----------
    source: the file, or ``"<measurements>"``.
    where: ``"q"`` (joint columns) or ``"pose"``.
    joints: the joint columns' names (``where == "q"``).
    values: array, shape (N, len(joints)) [rad or m], or (N, 6) poses [m, rad].
    wrenches: array, shape (N, 6) [N, N·m], world axes at the stiffness frame's origin.
    offsets: array, shape (N, T, 3) [m], the targets on the end effector, stiffness frame's axes.
    displacements: array, shape (N, T, 3) [m], measured, world axes.
    sigmas: array, shape (N, T) [m], their standard deviations.
    lines: array of int, shape (N,): each row's line in the file (a mapping's row number).
    """

    source: str
    where: str
    joints: tuple
    values: np.ndarray
    wrenches: np.ndarray
    offsets: np.ndarray
    displacements: np.ndarray
    sigmas: np.ndarray
    lines: np.ndarray

    @property
    def n_experiments(self) -> int:
        return int(self.wrenches.shape[0])

    @property
    def n_targets(self) -> int:
        return int(self.offsets.shape[1])

    def configurations(self, robot) -> np.ndarray:
        """The robot's configurations of the experiments, shape (N, nq), checked against the
        joints' limits (a pose solved in its working mode; a parallel robot's q checked to close).
        """
        from stiffpin.exceptions import StiffpinError

        if self.where == "pose":
            try:
                Q, ok, _ = robot.inverse_kinematics_many(self.values, on_failure="nan")
            except StiffpinError as exc:
                raise MeasurementError(self.source, None, None, f"the experiments' poses: {exc}") from None
            if not ok.all():
                i = int(np.nonzero(~ok)[0][0])
                try:
                    robot.inverse_kinematics(self.values[i])
                except StiffpinError as exc:
                    raise MeasurementError(self.source, int(self.lines[i]), None, f"the experiment's pose: {exc}") from None
            return Q
        Q = np.tile(robot.neutral(), (self.n_experiments, 1))
        plain = True  # every column a 1-coordinate joint: set at once, limits checked at once
        for j, name in enumerate(self.joints):
            joint = robot.model.joints[robot.model.getJointId(name)]
            plain &= joint.nq == 1
            if joint.nq == 1:
                Q[:, joint.idx_q] = self.values[:, j]
        from stiffpin import metrics

        model = robot.model
        fine = plain and metrics.within_limits(Q, model.lowerPositionLimit, model.upperPositionLimit, robot.periodic_coordinates).all()
        if fine and not np.any(robot.periodic_coordinates & (np.abs(Q) > np.pi)):
            rows = []
        else:  # one by one, for the message (and a revolute angle moved by whole turns into its limits)
            rows = range(self.n_experiments)
        for i in rows:
            try:
                Q[i] = robot.check_within_limits(robot.configuration(dict(zip(self.joints, self.values[i]))))
            except StiffpinError as exc:
                raise MeasurementError(self.source, int(self.lines[i]), None, f"the experiment's configuration: {exc}") from None
        if robot.is_parallel:
            from stiffpin.parallel.robot import CLOSURE_TOLERANCE

            for i, q in enumerate(Q):
                residual = robot.closure_residual(q)
                if not residual <= CLOSURE_TOLERANCE:
                    raise MeasurementError(self.source, int(self.lines[i]), None, f"the joint values do not close the platform (tips {residual:.3g} "
                                           "apart, scaled); give every joint of a closed configuration, or the pose x y z roll pitch yaw")
        return Q


def read_measurements(table, robot) -> Measurements:
    """A measurement table checked against ``robot``'s joints.

    Parameters
    ----------
    table: a CSV file's path, a :class:`Measurements`, or a mapping {column name: values} (every
        column of the same length).
    robot: the :class:`~stiffpin.model.Robot` or parallel robot whose joints the columns name.

    Raises
    ------
    MeasurementError: one line naming the file, the line and the column, and the fix.
    """
    if isinstance(table, Measurements):
        return table
    if isinstance(table, Mapping):
        header, rows, lines = _mapping_rows(table)
        source = MAPPING_SOURCE
    elif isinstance(table, (str, Path)):
        source = str(table)
        header, rows, lines = _csv_rows(source)
    else:
        raise ConfigurationError(f"measurements: give a CSV file's path or a mapping of column names to arrays, not {type(table).__name__}")
    return _checked(source, header, rows, lines, robot)


def _csv_rows(path: str):
    import csv
    import io

    from stiffpin.io import read_limited

    try:
        data = read_limited(path)
    except OSError as exc:
        raise MeasurementError(path, None, None, f"cannot read the measurements ({exc.strerror or exc}); check the path") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise MeasurementError(path, data[: exc.start].count(b"\n") + 1, None, "not UTF-8 text; save the table as a UTF-8 CSV") from None
    reader = csv.reader(io.StringIO(text, newline=""))
    header, rows, lines = None, [], []
    try:
        for row in reader:
            if not row or not any(c.strip() for c in row) or row[0].lstrip().startswith("#"):
                continue
            if header is None:
                header = (reader.line_num, [c.strip() for c in row])
                continue
            rows.append([c.strip() for c in row])
            lines.append(reader.line_num)
            if len(rows) > MAX_EXPERIMENTS:
                raise MeasurementError(path, reader.line_num, None, f"more than {MAX_EXPERIMENTS} experiments; split the table")
    except csv.Error as exc:
        raise MeasurementError(path, reader.line_num, None, f"not a CSV table ({exc})") from None
    if header is None:
        raise MeasurementError(path, None, None, "the file is empty; give a header line of column names and one row per experiment (docs/identify.md)")
    return header, rows, lines


def _mapping_rows(table: Mapping):
    names = [str(k).strip() for k in table]
    columns = [np.asarray(values, dtype=object).reshape(-1) for values in table.values()]
    lengths = {len(c) for c in columns}
    if len(lengths) > 1:
        counts = ", ".join(f"{n}: {len(c)}" for n, c in zip(names, columns))
        raise MeasurementError(MAPPING_SOURCE, None, None, f"the columns differ in length ({counts}); give every column one value per experiment")
    n = lengths.pop() if lengths else 0
    if n > MAX_EXPERIMENTS:
        raise MeasurementError(MAPPING_SOURCE, None, None, f"more than {MAX_EXPERIMENTS} experiments; split the table")
    rows = [[c[i] for c in columns] for i in range(n)]
    return (None, names), rows, list(range(1, n + 1))


def _checked(source: str, header, rows, lines, robot) -> Measurements:
    header_line, names = header
    for j, name in enumerate(names):
        if not name:
            raise MeasurementError(source, header_line, None, f"column {j + 1} of the header has no name; name every column")
        if name in names[:j]:
            raise MeasurementError(source, header_line, name, "appears twice in the header; keep one")
    known_joints = set(robot.joint_names)
    targets: dict[int, set] = {}
    where_joint, where_pose = [], []
    for name in names:
        m = _TARGET_COLUMN.match(name)
        if m:
            k = int(m.group(2) or m.group(4))
            targets.setdefault(k, set()).add(name)
        elif name in WRENCH_COLUMNS:
            continue
        elif name in POSE_COORDINATES:
            where_pose.append(name)
        elif name in known_joints:
            where_joint.append(name)
        else:
            raise MeasurementError(source, header_line, name, "unknown column: give joint names "
                                   f"({', '.join(robot.joint_names)}) or x y z roll pitch yaw, the wrench fx fy fz mx my mz, and per target K "
                                   "pK_x pK_y pK_z dK_x dK_y dK_z sK (docs/identify.md)")
    missing_wrench = [c for c in WRENCH_COLUMNS if c not in names]
    if missing_wrench:
        raise MeasurementError(source, header_line, missing_wrench[0], f"missing: the wrench needs the columns {' '.join(WRENCH_COLUMNS)} [N, N·m]")
    if where_joint and where_pose:
        raise MeasurementError(source, header_line, where_pose[0], "give the configuration as joint columns or as x y z roll pitch yaw, not both")
    if where_pose:
        absent = [c for c in POSE_COORDINATES if c not in where_pose]
        if absent:
            raise MeasurementError(source, header_line, absent[0], "missing: a pose needs all of x y z roll pitch yaw [m, rad]")
        where, joints = "pose", ()
    elif where_joint:
        where, joints = "q", tuple(where_joint)
    else:
        if robot.is_parallel:
            hint = "x y z roll pitch yaw (the platform's pose) or every joint"
        else:
            hint = f"the joints ({', '.join(robot.joint_names)}) or x y z roll pitch yaw (the endpoint's pose)"
        raise MeasurementError(source, header_line, None, f"no configuration columns: give {hint}")
    if not targets:
        raise MeasurementError(source, header_line, None, "no target: give p1_x p1_y p1_z d1_x d1_y d1_z s1 (and p2_... for more targets)")
    ks = sorted(targets)
    if ks != list(range(1, len(ks) + 1)):
        gap = next(k for k in range(1, len(ks) + 2) if k not in targets)
        raise MeasurementError(source, header_line, None, f"targets are numbered {', '.join(map(str, ks))}: number them 1, 2, ... without a gap (no target {gap})")
    if len(ks) > MAX_TARGETS:
        raise MeasurementError(source, header_line, None, f"{len(ks)} targets; stiffpin takes at most {MAX_TARGETS} per experiment")
    for k in ks:
        for field in TARGET_FIELDS:
            if field.format(k=k) not in targets[k]:
                raise MeasurementError(source, header_line, field.format(k=k), f"missing: target {k} needs {' '.join(f.format(k=k) for f in TARGET_FIELDS)}")
    if not rows:
        raise MeasurementError(source, None, None, "no experiment: give one row per experiment below the header")
    index = {name: j for j, name in enumerate(names)}
    n, t = len(rows), len(ks)

    def column(name):
        j = index[name]
        out = np.empty(n)
        for i, row in enumerate(rows):
            if j >= len(row):
                raise MeasurementError(source, lines[i], name, f"the row has {len(row)} cells, the header {len(names)}; give every column a value")
            out[i] = _number(source, lines[i], name, row[j])
        return out

    for i, row in enumerate(rows):
        if len(row) > len(names):
            raise MeasurementError(source, lines[i], None, f"the row has {len(row)} cells, the header {len(names)}; remove the extra cells or name them")
    config_names = POSE_COORDINATES if where == "pose" else joints
    values = np.stack([column(c) for c in config_names], axis=1)
    wrenches = np.stack([column(c) for c in WRENCH_COLUMNS], axis=1)
    offsets = np.stack([np.stack([column(f"p{k}_{a}") for a in "xyz"], axis=1) for k in ks], axis=1)
    displacements = np.stack([np.stack([column(f"d{k}_{a}") for a in "xyz"], axis=1) for k in ks], axis=1)
    sigmas = np.stack([column(f"s{k}") for k in ks], axis=1)
    for i in range(n):
        for k in range(t):
            if not sigmas[i, k] > 0:
                raise MeasurementError(source, lines[i], f"s{k + 1}", f"{sigmas[i, k]:g} is not a standard deviation; give a positive value [m]")
        if not np.any(wrenches[i]):
            raise MeasurementError(source, lines[i], "fx", "the wrench is zero: an experiment without a load measures nothing; give its wrench [N, N·m]")
    return Measurements(source, where, joints, values, wrenches, offsets, displacements, sigmas, np.asarray(lines, dtype=int))


def _number(source: str, line: int, name: str, cell) -> float:
    text = cell.strip() if isinstance(cell, str) else cell
    if isinstance(text, str) and not text:
        raise MeasurementError(source, line, name, "the cell is empty; give a number")
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise MeasurementError(source, line, name, f"{cell!r} is not a number") from None
    if not math.isfinite(value):
        raise MeasurementError(source, line, name, f"{cell!r} is not a finite number; remove the experiment or give its value")
    return value
