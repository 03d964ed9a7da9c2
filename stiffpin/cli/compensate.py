"""``stiffpin compensate``: commands whose loaded endpoint follows a path of targets."""

from __future__ import annotations

import csv
import io
import sys

import numpy as np

from stiffpin.cli.common import (
    add_reference_argument,
    add_robot_arguments,
    add_tool_arguments,
    load_robot,
    refuse_pose_options,
    tool_kwargs,
)
from stiffpin.exceptions import ConfigurationError
from stiffpin.spatial import pose_matrix

POSE_COLUMNS = ("x", "y", "z", "roll", "pitch", "yaw")


def read_targets(path: str, robot) -> tuple[str, np.ndarray]:
    """A CSV of targets: columns x y z roll pitch yaw [m, rad] (poses), or every joint's name
    (configurations of a serial robot, their unloaded endpoint poses being the targets).

    Returns
    -------
    ("poses", array (N, 6)) or ("configurations", array (N, nq)).
    """
    from stiffpin.io import csv_rows

    rows = csv_rows(path, "targets")
    if len(rows) < 2:
        raise ConfigurationError(f"{path}: a header line and at least one target are needed (columns {' '.join(POSE_COLUMNS)}, or the joint names)")
    header = [h.strip() for h in rows[0]]
    if all(c in header for c in POSE_COLUMNS):
        kind, columns = "poses", POSE_COLUMNS
    elif "q" in robot.control_modes and all(j in header for j in robot.joint_names):
        kind, columns = "configurations", robot.joint_names
    else:
        missing = [c for c in POSE_COLUMNS if c not in header]
        raise ConfigurationError(f"{path}: line 1: the header needs {' '.join(POSE_COLUMNS)} (missing {', '.join(missing)})"
                                 + (f" or every joint name ({', '.join(robot.joint_names)})" if "q" in robot.control_modes else ""))
    index = [header.index(c) for c in columns]
    values = np.empty((len(rows) - 1, len(columns)))
    for n, row in enumerate(rows[1:], start=2):
        try:
            values[n - 2] = [float(row[i]) for i in index]
        except (ValueError, IndexError):
            raise ConfigurationError(f"{path}: line {n}: {len(columns)} numbers expected in columns {', '.join(columns)}") from None
        if not np.all(np.isfinite(values[n - 2])):
            raise ConfigurationError(f"{path}: line {n}: a value is not finite")
        if kind == "poses":
            pose_matrix(values[n - 2], f"{path}: line {n}: the target")  # bounded: x = 1e308 ran to "inf m away"
    return kind, values


def cmd_compensate(args) -> int:
    """Commands (joint values, or a parallel robot's actuator values) whose loaded endpoint (or --tcp tool point) meets each target."""
    from stiffpin.io import atomic_write

    tool = tool_kwargs(args)
    robot = load_robot(args)
    kind, values = read_targets(args.path, robot)
    refuse_pose_options(args, "stiffpin compensate with joint-value targets", kind == "poses")
    wrench = np.zeros(6) if args.wrench is None else np.array(args.wrench)
    if kind == "poses":
        result = robot.compensate(values, wrench, gravity=args.gravity, **tool)
    else:
        result = robot.compensate(wrenches=wrench, configurations=values, gravity=args.gravity, **tool)
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([*result.names, "position_error_m", "rotation_error_rad", "correction_m"])
    for c, ep, er, corr in zip(result.commands, result.position_error, result.rotation_error, result.correction):
        writer.writerow([repr(float(v)) for v in c] + [f"{ep:.3e}", f"{er:.3e}", f"{corr:.6e}"])
    atomic_write(args.out, out.getvalue())
    for index, violations in enumerate(result.limit_violations):
        for joint, (value, lo, hi) in violations.items():
            print(f"WARNING: target {index}: joint {joint!r} command {value:.6g} is outside its limits [{lo:.6g}, {hi:.6g}]", file=sys.stderr)
    outside = int(np.count_nonzero(~result.within_limits))
    print(f"{len(result.commands)} targets compensated: largest miss {result.position_error.max():.3g} m, "
          f"largest correction {1e3 * result.correction.max():.4g} mm; commands written to {args.out}"
          + (f"; {outside} of {len(result.commands)} targets need commands outside the joint limits (stderr names them)" if outside else ""))
    return 0


def add_parser(sub) -> None:
    """Register ``compensate``."""
    p = sub.add_parser("compensate", help="commands that cancel the loaded deflection along a path", description=cmd_compensate.__doc__)
    add_robot_arguments(p)
    add_reference_argument(p)
    p.add_argument("path", metavar="PATH.csv", help="targets: columns x y z roll pitch yaw [m, rad], or the joint names (a serial robot's configurations)")
    add_tool_arguments(p)
    p.add_argument("--wrench", nargs=6, type=float, metavar=("FX", "FY", "FZ", "MX", "MY", "MZ"),
                   help="the process wrench [N, N·m] at the endpoint (or the tool point), world-aligned axes (a dead load)")
    p.add_argument("--gravity", action="store_true", help="add the robot's own weight (the URDF's inertials)")
    p.add_argument("--out", required=True, metavar="CMD.csv", help="where the commands go (written atomically)")
    p.set_defaults(func=cmd_compensate)
