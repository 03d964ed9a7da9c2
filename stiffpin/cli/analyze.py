"""``stiffpin analyze`` and ``stiffpin check``: one configuration, and what a file declares."""

from __future__ import annotations

import json

from stiffpin import methods
from stiffpin.cli.common import (
    add_configuration_arguments,
    add_robot_arguments,
    add_tool_arguments,
    configuration_kwargs,
    load_robot,
    refuse_pose_options,
    tool_kwargs,
)
from stiffpin.exceptions import ConfigurationError, StiffpinError
from stiffpin.request import refuse


def cmd_analyze(args) -> int:
    """Stiffness of the robot at one configuration: a table, or JSON with --json."""
    from stiffpin.report import format_result

    robot = load_robot(args)
    kwargs = {**configuration_kwargs(robot, args), **tool_kwargs(args)}
    refuse_pose_options(args, "stiffpin analyze", "pose" in kwargs, "actuators" in kwargs)
    if args.compliance:
        from stiffpin.report import format_compliance

        if args.method is not None:
            refuse("--method", "stiffpin analyze --compliance", "the compliance is one formula, eq. (2) C = J_theta K_theta^-1 J_theta^T; drop --method")
        if args.loaded or args.gravity:
            refuse("--loaded" if args.loaded else "--gravity", "stiffpin analyze --compliance",
                   "the loaded state reports its own tangent compliance (analyze --loaded)")
        compliance = robot.analyze_compliance(axes=args.axes, wrench=args.wrench, **kwargs)
        print(json.dumps(compliance.as_dict(), indent=2, allow_nan=False) if args.json else format_compliance(compliance))
        return 0
    if args.loaded or args.gravity:
        if not args.loaded:
            raise ConfigurationError("--gravity needs --loaded (the equilibrium under the robot's weight)")
        if args.axes != "world":
            refuse("--axes local", "stiffpin analyze --loaded", "the load is a dead load fixed in the world, reported in world-aligned axes")
        if args.method is not None:
            refuse("--method", "stiffpin analyze --loaded", "the tangent stiffness of the equilibrium is one formula")
        if args.wrench is None and not args.gravity:
            raise ConfigurationError("--loaded needs a load: --wrench FX FY FZ MX MY MZ [N, N·m] and/or --gravity")
        loaded = robot.equilibrium(wrench=args.wrench, gravity=args.gravity, critical=True, **kwargs)
        print(json.dumps(loaded.as_dict(), indent=2, allow_nan=False) if args.json else loaded.describe())
        return 0
    result = robot.analyze(axes=args.axes, method=args.method or "auto", wrench=args.wrench, **kwargs)
    if args.json:
        print(json.dumps(result.as_dict(), indent=2, allow_nan=False))
    else:
        print(format_result(result, robot))
    return 0


def cmd_check(args) -> int:
    """Validate a file and list its springs, passive joints, endpoint and chains."""
    from stiffpin.report import format_description

    robot = _load_annotated(args)
    description = robot.describe()
    if args.json:
        print(json.dumps(description, indent=2))
    else:
        print(format_description(description))
    return 0


def _load_annotated(args):
    """The robot; a file without annotations is pointed to ``stiffpin inspect`` and ``init``."""
    from stiffpin.exceptions import AnnotationError
    from stiffpin.inspect import has_annotations

    try:
        return load_robot(args)
    except AnnotationError as exc:
        try:
            bare = not has_annotations(args.file, args.annotations)
        except StiffpinError:
            bare = False
        if not bare:
            raise
        raise AnnotationError(exc.path, exc.element, exc.line, f"{exc.problem}; list its joints and frames with 'stiffpin inspect {args.file}', "
                              f"write a template with 'stiffpin init {args.file} -o OUT.xml'") from None


def add_parsers(sub) -> None:
    """Register ``analyze`` and ``check``."""
    p = sub.add_parser("analyze", help="stiffness at one configuration or pose", description=cmd_analyze.__doc__)
    add_robot_arguments(p)
    add_configuration_arguments(p)
    add_tool_arguments(p)
    p.add_argument("--axes", choices=("world", "local"), default="world", help="world-aligned axes at the frame's origin (default) or the frame's own axes")
    p.add_argument("--method", default=None, choices=methods.names(), help="stiffness method (default: auto, the fastest exact one)")
    p.add_argument("--wrench", nargs=6, type=float, metavar=("FX", "FY", "FZ", "MX", "MY", "MZ"), help="a wrench [N, N·m] at the frame (or the tool point): report the deflection")
    p.add_argument("--compliance", action="store_true",
                   help="report the compliance matrix, its rank and rigid twists (it exists where the stiffness is infinite along some twist)")
    p.add_argument("--loaded", action="store_true", help="solve the equilibrium under --wrench (a dead load): the loaded state and its tangent stiffness")
    p.add_argument("--gravity", action="store_true", help="with --loaded: add the robot's own weight (the URDF's inertials)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=cmd_analyze)

    p = sub.add_parser("check", help="validate a file and list what it declares", description=cmd_check.__doc__)
    add_robot_arguments(p)
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=cmd_check)
