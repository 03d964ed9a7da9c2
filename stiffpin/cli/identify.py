"""``stiffpin identify``: spring compliances from measured deflections; ``stiffpin design``: where to measure."""

from __future__ import annotations

import json
import sys

from stiffpin.cli.common import add_mode_argument, add_robot_arguments, load_robot, refuse_pose_options


def cmd_identify(args) -> int:
    """Estimate the springs' compliances from a table of measured target displacements under known
    wrenches (docs/identify.md), with standard errors, 95 % intervals, chi2 and the combinations the
    data cannot separate; -o writes an annotation file with the identified values.
    """
    from stiffpin.identify import read_measurements

    robot = load_robot(args)
    table = read_measurements(args.data, robot)
    refuse_pose_options(args, "stiffpin identify with joint columns", table.where == "pose")
    result = robot.identify(table, parameters=args.parameters)
    changes = result.write_annotations(args.output, data=args.data) if args.output else []
    if args.json:
        print(json.dumps(result.as_dict(), indent=2))
        stream = sys.stderr
    else:
        print(result)
        stream = sys.stdout
    for change in changes:
        print(f"note: {change}", file=stream)
    if args.output:
        print(f"wrote {args.output}", file=stream)
    return 0


def add_parser(sub) -> None:
    """Register ``identify``."""
    p = sub.add_parser("identify", help="spring compliances identified from measured deflections", description=cmd_identify.__doc__)
    add_robot_arguments(p)
    p.add_argument("data", metavar="DATA.csv", help="the measurements: joint columns (or x y z roll pitch yaw), fx fy fz mx my mz, and per target K "
                   "pK_x pK_y pK_z dK_x dK_y dK_z sK (docs/identify.md)")
    p.add_argument("-o", "--output", metavar="OUT.xml", help="write an annotation file with the identified values (atomically; it names its robot)")
    p.add_argument("--parameters", nargs="+", metavar="NAME", help="what to estimate: joint springs, SPRING (its diagonal), SPRING:full (21 entries), "
                   "SPRING.tz (one entry); default every spring, link springs by their diagonal")
    p.add_argument("--json", action="store_true", help="print the result as JSON (compliances in SI)")
    add_mode_argument(p)
    p.set_defaults(func=cmd_identify)
