"""``stiffpin identify``: spring compliances from measured deflections; ``stiffpin design``: where to measure them."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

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
    result = robot.identify(table, parameters=args.parameters, loaded=args.loaded, gravity=args.gravity)
    if args.output:
        result.write_annotations(args.output, data=args.data)  # what it changes is in result.notes, printed below, and in its comments
    _report(result, args.json, args.output)
    return 0


def _report(result, as_json: bool, *written) -> None:
    """``result`` as its table, or as JSON on stdout (then the "wrote" lines go to stderr, so the
    JSON stays parseable); a line for each file of ``written`` that was asked for.
    """
    if as_json:
        print(json.dumps(result.as_dict(), indent=2))
    else:
        print(result)
    for path in written:
        if path:
            print(f"wrote {path}", file=sys.stderr if as_json else sys.stdout)


def add_parser(sub) -> None:
    """Register ``identify``."""
    p = sub.add_parser("identify", help="spring compliances identified from measured deflections", description=cmd_identify.__doc__)
    add_robot_arguments(p)
    p.add_argument("data", metavar="DATA.csv", help="the measurements: joint columns (or x y z roll pitch yaw), fx fy fz mx my mz, and per target K "
                   "pK_x pK_y pK_z dK_x dK_y dK_z sK (docs/identify.md)")
    p.add_argument("-o", "--output", metavar="OUT.xml", help="write an annotation file with the identified values (atomically; it names its robot)")
    p.add_argument("--parameters", nargs="+", metavar="NAME", help="what to estimate: joint springs, SPRING (its diagonal), SPRING:full (21 entries), "
                   "SPRING.tz (one entry); default every spring, link springs by their diagonal")
    p.add_argument("--loaded", action="store_true", help="model each displacement by the loaded equilibrium (loads that change the geometry; "
                   "slower: central differences over equilibria)")
    p.add_argument("--gravity", action="store_true", help="with --loaded: the robot's own weight on both readings (the URDF's inertials)")
    p.add_argument("--json", action="store_true", help="print the result as JSON (compliances in SI)")
    add_mode_argument(p)
    p.set_defaults(func=cmd_identify)


def read_test_poses(path: str, robot, default_wrench):
    """The test poses of ``--test``: joint columns (or x y z roll pitch yaw) and, optionally, the
    wrench there fx fy fz mx my mz (else ``--test-wrench``). Returns (configurations or poses, wrenches).
    """
    from stiffpin.exceptions import MeasurementError
    from stiffpin.identify.measurements import WRENCH_COLUMNS
    from stiffpin.io import csv_rows
    from stiffpin.spatial import POSE_COORDINATES

    rows = csv_rows(path, "test poses")
    if len(rows) < 2:
        raise MeasurementError(path, None, None, "give a header line and at least one test pose (joint columns or x y z roll pitch yaw, and fx .. mz)")
    header = [h.strip() for h in rows[0]]
    for name in header:
        if name not in robot.joint_names and name not in POSE_COORDINATES and name not in WRENCH_COLUMNS:
            raise MeasurementError(path, 1, name, f"unknown column: give joint names ({', '.join(robot.joint_names)}) or x y z roll pitch yaw, "
                                   "and the wrench fx fy fz mx my mz")
    pose = any(c in header for c in POSE_COORDINATES)
    has_wrench = any(c in header for c in WRENCH_COLUMNS)
    if has_wrench and not all(c in header for c in WRENCH_COLUMNS):
        raise MeasurementError(path, 1, next(c for c in WRENCH_COLUMNS if c not in header), "missing: a wrench needs fx fy fz mx my mz")
    if not has_wrench and default_wrench is None:
        raise MeasurementError(path, 1, None, "no wrench: add the columns fx fy fz mx my mz, or give --test-wrench")
    places, wrenches = [], []
    for line, row in enumerate(rows[1:], start=2):
        try:
            values = {h: float(c) for h, c in zip(header, row)}
        except ValueError:
            raise MeasurementError(path, line, None, f"{len(header)} numbers expected") from None
        if len(row) != len(header) or not all(map(np.isfinite, values.values())):
            raise MeasurementError(path, line, None, f"{len(header)} finite numbers expected")
        places.append([values[c] for c in POSE_COORDINATES] if pose else {h: v for h, v in values.items() if h in robot.joint_names})
        wrenches.append([values[c] for c in WRENCH_COLUMNS] if has_wrench else list(default_wrench))
    return (np.array(places) if pose else places), np.array(wrenches)


def cmd_design(args) -> int:
    """Choose N measurement experiments (a configuration under one wrench within the force bound)
    that minimize the expected RMS error of the deflection predicted at the test poses (or
    maximize D-optimality); print it beside the median of random designs of the same size.
    """
    from stiffpin.cli.common import assignments
    from stiffpin.exceptions import ConfigurationError
    from stiffpin.io import atomic_write

    if args.plot:
        from stiffpin.plots import FORMATS

        if Path(args.plot).suffix.lstrip(".").lower() not in FORMATS:
            raise ConfigurationError(f"{args.plot}: the plot format comes from the suffix; use .png, .svg or .pdf")
    robot = load_robot(args)
    limits = {}
    for name, text in assignments(args.limits, "--limits", numeric=False).items():
        try:
            low, high = (float(v) for v in text.split(":"))
        except ValueError:
            raise ConfigurationError(f"--limits {name}={text}: give NAME=LOW:HIGH [rad or m]") from None
        if not (np.isfinite(low) and np.isfinite(high) and low < high):
            raise ConfigurationError(f"--limits {name}={text}: LOW must be below HIGH, both finite")
        limits[name] = (low, high)
    test_poses = test_wrenches = None
    if args.test:
        test_poses, test_wrenches = read_test_poses(args.test, robot, args.test_wrench)
    offsets = args.target or [[0.0, 0.0, 0.0]]
    design = robot.design_experiment(n=args.n, limits=limits or None, test_poses=test_poses, test_wrenches=test_wrenches, criterion=args.criterion,
                                     parameters=args.parameters, max_force=args.max_force, offsets=offsets, sigma=args.sigma,
                                     n_candidates=args.candidates, seed=args.seed, all_wrenches=args.all_wrenches, max_condition=args.max_condition,
                                     progress=sys.stderr.isatty())
    if args.plot:
        design.plot(args.plot)
    if args.output:
        try:
            atomic_write(args.output, design.measurement_table())
        except BaseException:
            if args.plot:  # the two outputs come together or not at all
                Path(args.plot).unlink(missing_ok=True)
            raise
    _report(design, args.json, args.output, args.plot)
    return 0


def add_design_parser(sub) -> None:
    """Register ``design``."""
    p = sub.add_parser("design", help="choose the measurement configurations of an identification", description=cmd_design.__doc__)
    add_robot_arguments(p)
    p.add_argument("-n", type=int, required=True, metavar="N", help="the number of experiments (a configuration under one wrench)")
    p.add_argument("--criterion", choices=("test-pose", "D"), default="test-pose",
                   help="test-pose: the expected RMS error of the deflection predicted at --test (default); D: D-optimality")
    p.add_argument("--test", metavar="TEST.csv", help="the test poses: joint columns (or x y z roll pitch yaw) and the wrench there fx fy fz mx my mz")
    p.add_argument("--test-wrench", nargs=6, type=float, metavar=("FX", "FY", "FZ", "MX", "MY", "MZ"), help="the wrench at test poses without wrench columns")
    p.add_argument("--limits", nargs="+", metavar="NAME=LOW:HIGH", help="where candidates are drawn: joints [rad or m] (a parallel robot: x y z roll "
                   "pitch yaw); default the joints' limits")
    p.add_argument("--candidates", type=int, default=500, metavar="M", help="candidate configurations drawn (default 500)")
    p.add_argument("--max-condition", type=float, default=1e3, metavar="C", help="candidates nearer a singularity are dropped: the condition of "
                   "a serial arm's joint Jacobian (scaled), of a parallel robot's stiffness, above C (default 1e3)")
    p.add_argument("--max-force", type=float, default=100.0, metavar="F", help="the force applied in each experiment, along x, y or z [N] (default 100)")
    p.add_argument("--all-wrenches", action="store_true", help="measure each chosen configuration under every force (x, y, z): N counts configurations")
    p.add_argument("--target", nargs=3, type=float, action="append", metavar=("X", "Y", "Z"),
                   help="a measured target on the end effector [m], endpoint axes (repeat for more; default its origin)")
    p.add_argument("--sigma", type=float, default=1e-5, metavar="S", help="the tracker's standard deviation [m] (default 1e-5)")
    p.add_argument("--parameters", nargs="+", metavar="NAME", help="what the identification will estimate (as for stiffpin identify)")
    p.add_argument("--seed", type=int, default=0, help="seed of the candidates and the random designs (default 0)")
    p.add_argument("-o", "--output", metavar="PLAN.csv", help="write the measurement table to fill (joints, wrench, targets; d columns empty)")
    p.add_argument("--plot", metavar="FILE", help="a picture of the chosen design's criterion against the random designs' (.png, .svg, .pdf)")
    p.add_argument("--json", action="store_true", help="print the design as JSON")
    add_mode_argument(p)
    p.set_defaults(func=cmd_design)
