"""The ``stiffpin`` command line.

Each subcommand parses its arguments and calls one library function; :func:`main` turns every
:class:`~stiffpin.exceptions.StiffpinError` into one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from stiffpin.exceptions import ConfigurationError, StiffpinError


def _assignments(pairs, what: str) -> dict:
    out = {}
    for pair in pairs or ():
        name, sep, value = pair.partition("=")
        if not sep or not name:
            raise ConfigurationError(f"{what} takes NAME=VALUE, got {pair!r}")
        try:
            out[name] = float(value)
        except ValueError:
            raise ConfigurationError(f"{what} {name}: {value!r} is not a number") from None
    return out


def _load(args):
    from stiffpin import load

    return load(args.file, annotations=args.annotations, characteristic_length=args.characteristic_length)


def _add_robot_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="an annotated URDF (or a plain URDF with --annotations)")
    p.add_argument("--annotations", metavar="PATH", help="a separate <stiffpin> annotation file")
    p.add_argument("--characteristic-length", type=float, metavar="L", help="length [m] that scales rotations against translations for rank decisions (default: the robot's reach)")


def _add_configuration_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--q", nargs="+", metavar="NAME=VALUE", help="joint values [rad or m]; joints not named are at zero")
    p.add_argument("--pose", nargs=6, type=float, metavar=("X", "Y", "Z", "ROLL", "PITCH", "YAW"), help="platform pose of a parallel robot [m, rad]")
    p.add_argument("--actuators", nargs="+", metavar="NAME=VALUE", help="actuator values of a parallel robot [m or rad]")


def configuration_kwargs(robot, args) -> dict:
    """The keyword arguments of ``robot.analyze`` that the configuration options give."""
    from stiffpin.closure import ParallelRobot

    kwargs = {}
    if args.q:
        kwargs["q"] = _assignments(args.q, "--q")
    if getattr(args, "pose", None) is not None:
        if not isinstance(robot, ParallelRobot):
            raise ConfigurationError(f"{robot.path} is a serial robot: give joint values with --q, not --pose")
        kwargs["pose"] = np.array(args.pose)
    if getattr(args, "actuators", None):
        if not isinstance(robot, ParallelRobot):
            raise ConfigurationError(f"{robot.path} is a serial robot: give joint values with --q, not --actuators")
        kwargs["actuators"] = _assignments(args.actuators, "--actuators")
    if len(kwargs) > 1:
        raise ConfigurationError("give one of --q, --pose or --actuators")
    return kwargs


def cmd_analyze(args) -> int:
    """Stiffness of the robot at one configuration: a table, or JSON with --json."""
    from stiffpin.report import format_result

    robot = _load(args)
    kwargs = configuration_kwargs(robot, args)
    if args.frame:
        kwargs["frame"] = args.frame
    result = robot.analyze(axes=args.axes, method=args.method, wrench=args.wrench, **kwargs)
    if args.json:
        print(json.dumps(result.as_dict(), indent=2, allow_nan=False))
    else:
        print(format_result(result, robot))
    return 0


def cmd_check(args) -> int:
    """Validate a file and list its springs, passive joints, endpoint and chains."""
    from stiffpin.report import format_description

    robot = _load(args)
    description = robot.describe()
    if args.json:
        print(json.dumps(description, indent=2))
    else:
        print(format_description(description))
    return 0


def get_argument_parser() -> argparse.ArgumentParser:
    """The parser of the ``stiffpin`` command and its subcommands."""
    parser = argparse.ArgumentParser(prog="stiffpin", description="Cartesian stiffness of robots with passive joints, compliant actuators and flexible links.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("analyze", help="stiffness at one configuration or pose", description=cmd_analyze.__doc__)
    _add_robot_arguments(p)
    _add_configuration_arguments(p)
    p.add_argument("--frame", metavar="LINK", help="the frame whose stiffness is computed (default: the <endpoint>)")
    p.add_argument("--axes", choices=("world", "local"), default="world", help="world-aligned axes at the frame's origin (default) or the frame's own axes")
    p.add_argument("--method", default="auto", choices=("auto", "recursive", "nullspace", "frobenius", "direct", "naive"), help="stiffness method (default: auto, the fastest exact one)")
    p.add_argument("--wrench", nargs=6, type=float, metavar=("FX", "FY", "FZ", "MX", "MY", "MZ"), help="a wrench [N, N·m] at the frame: report the deflection")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=cmd_analyze)

    p = sub.add_parser("check", help="validate a file and list what it declares", description=cmd_check.__doc__)
    _add_robot_arguments(p)
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=cmd_check)

    return parser


def _version() -> str:
    from stiffpin import __version__

    return __version__


def main(argv=None) -> int:
    """Run the command line; returns the exit status (0 ok, 2 bad input)."""
    parser = get_argument_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except StiffpinError as exc:
        print(f"stiffpin: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("stiffpin: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
