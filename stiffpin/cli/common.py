"""What every subcommand parses: the robot, its configuration, NAME=VALUE pairs and grid specs.

Library functions take numbers and arrays; turning command-line text into them happens here.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from stiffpin.exceptions import ConfigurationError, LimitError

#: Largest |START| or |STOP| of a grid or sweep [rad or m]: beyond any joint range or workspace,
#: and far below where ``STOP - START`` overflows float64.
MAX_GRID_VALUE = 1e9


def assignments(pairs, what: str, numeric: bool = True) -> dict:
    """``["NAME=VALUE", ...]`` -> {name: value} (values as numbers unless ``numeric`` is False)."""
    out = {}
    for pair in pairs or ():
        name, sep, value = pair.partition("=")
        if not sep or not name:
            raise ConfigurationError(f"{what} takes NAME=VALUE, got {pair!r}")
        if not numeric:
            out[name] = value
            continue
        try:
            out[name] = float(value)
        except ValueError:
            raise ConfigurationError(f"{what} {name}: {value!r} is not a number") from None
    return out


def load_robot(args):
    from stiffpin import load

    robot = load(args.file, annotations=args.annotations, characteristic_length=args.characteristic_length)
    if getattr(args, "reference", None):
        robot.reference = assignments(args.reference, "--reference")
    if getattr(args, "mode", None):
        robot.working_modes = {**robot.working_modes, **assignments(args.mode, "--mode", numeric=False)}
    return robot


def add_robot_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="an annotated URDF (or a plain URDF with --annotations); erd:NAME for a stock robot of example-robot-data; "
                   "or an annotation file whose <stiffpin robot=...> names its robot")
    p.add_argument("--annotations", metavar="PATH", help="a separate <stiffpin> annotation file")
    p.add_argument("--characteristic-length", type=float, metavar="L", help="length [m] that scales rotations against translations for rank decisions (default: the robot's reach)")


def add_configuration_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--q", nargs="+", metavar="NAME=VALUE", help="joint values [rad or m]; joints not named are at zero")
    p.add_argument("--pose", nargs=6, type=float, metavar=("X", "Y", "Z", "ROLL", "PITCH", "YAW"), help="platform pose of a parallel robot [m, rad]")
    p.add_argument("--actuators", nargs="+", metavar="NAME=VALUE", help="actuator values of a parallel robot [m or rad]")
    add_mode_argument(p)


def add_mode_argument(p: argparse.ArgumentParser) -> None:
    """``--mode TIP=MODE``: the working modes the inverse kinematics keeps (docs/parallel.md)."""
    p.add_argument("--mode", nargs="+", metavar="TIP=MODE", help="working mode of a leg (its tip link) or of a serial robot (its endpoint) "
                   "for poses: a '+'/'-' per mode function, e.g. leg1_tip=- (docs/parallel.md)")
    add_reference_argument(p)


def add_reference_argument(p: argparse.ArgumentParser) -> None:
    """``--reference NAME=VALUE ...``: the reference configuration of poses (docs/parallel.md)."""
    p.add_argument("--reference", nargs="+", metavar="NAME=VALUE", help="the reference configuration of poses [rad or m]: where the working "
                   "modes are read and the inverse kinematics starts (joints not named at zero; default the file's <reference>, else zero)")


def configuration_kwargs(robot, args) -> dict:
    """The keyword arguments of ``robot.analyze`` that the configuration options give."""
    kwargs = {}
    if args.q:
        kwargs["q"] = assignments(args.q, "--q")
    if getattr(args, "pose", None) is not None:
        kwargs["pose"] = np.array(args.pose)
    if getattr(args, "actuators", None):  # a serial robot refuses them by name (Robot._configuration_or_pose)
        kwargs["actuators"] = assignments(args.actuators, "--actuators")
    if len(kwargs) > 1:
        raise ConfigurationError("give one of --q, --pose or --actuators")
    return kwargs


def refuse_pose_options(args, entry: str, poses: bool, actuators: bool = False) -> None:
    """Refuse ``--reference`` and ``--mode`` where nothing they act on is asked: they say how poses
    are solved (``poses``), and ``--reference`` also where a parallel robot's direct kinematics
    starts (``actuators``); with joint values alone they would be dropped silently.
    """
    from stiffpin.request import refuse

    why = "it says how poses are solved, and no pose is asked here (--pose, a grid of poses, pose targets)"
    if getattr(args, "reference", None) and not (poses or actuators):
        refuse("--reference", entry, why)
    if getattr(args, "mode", None) and not poses:
        refuse("--mode", entry, why.replace("it says", "a working mode says"))


def add_tool_arguments(p: argparse.ArgumentParser, frame: bool = True) -> None:
    """``--frame LINK`` (where ``frame``) and ``--tcp``: where every result of the subcommand is taken."""
    if frame:
        p.add_argument("--frame", metavar="LINK", help="the frame whose stiffness is computed (default: the <endpoint>; a parallel robot: "
                       "its platform frame or a frame fixed to the platform)")
    p.add_argument("--tcp", nargs="+", type=float, metavar="V",
                   help="a tool point fixed in the frame: X Y Z [m] or X Y Z ROLL PITCH YAW [m, rad] in the frame's axes; "
                   "the stiffness is reported there and a --wrench acts there")


def tool_kwargs(args) -> dict:
    """The keyword arguments that ``--frame`` and ``--tcp`` give (``frame``, ``tcp``), checked."""
    from stiffpin.request import ToolPoint

    out = {}
    if getattr(args, "frame", None):
        out["frame"] = args.frame
    if getattr(args, "tcp", None):
        if len(args.tcp) not in (3, 6):
            raise ConfigurationError(f"--tcp takes X Y Z [m] or X Y Z ROLL PITCH YAW [m, rad] in the frame's axes, got {len(args.tcp)} values")
        try:
            ToolPoint.of(args.tcp)  # checked here, so the message names the option; the robot warns of an offset beyond its reach
            out["tcp"] = list(args.tcp)
        except ConfigurationError as exc:
            raise ConfigurationError(f"--tcp {' '.join(f'{v:g}' for v in args.tcp)}: {exc}") from None
    return out


def parse_grid_spec(spec: str, option: str = "--grid", example: str = "x=-0.1:0.1:41", min_steps: int = 1) -> tuple[str, np.ndarray]:
    """``"NAME=START:STOP:STEPS"`` -> (name, ``linspace(START, STOP, STEPS)``).

    Parameters
    ----------
    option, example: how the message names the option and shows its form.
    min_steps: the fewest steps accepted (1 allows a single point where START equals STOP).

    Raises
    ------
    ConfigurationError: when the text does not have that form.
    """
    name, sep, rest = str(spec).partition("=")
    name = name.strip()
    parts = rest.split(":")
    form = f"{option} takes NAME=START:STOP:STEPS (e.g. {example}), got {spec!r}"
    if not sep or not name or len(parts) != 3:
        raise ConfigurationError(form)
    from stiffpin.maps.run import MAX_GRID_POINTS, check_grid_points

    try:
        start, stop = float(parts[0]), float(parts[1])
        if len(parts[2].strip()) > 12:  # int() of a long digit string is slow, and it is refused anyway
            raise LimitError(f"{option} {name}: {parts[2].strip()[:20]}... steps; a grid has at most {MAX_GRID_POINTS:,} points", "grid points")
        steps = int(parts[2])
    except ValueError:
        raise ConfigurationError(f"{form}: START and STOP are numbers, STEPS an integer") from None
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise ConfigurationError(f"{form}: START and STOP must be finite")
    if max(abs(start), abs(stop)) > MAX_GRID_VALUE:
        raise ConfigurationError(f"{form}: START and STOP must lie within ±{MAX_GRID_VALUE:g} (rad or m)")
    check_grid_points([max(steps, 1)])
    if steps < max(min_steps, 1) or (steps == 1 and start != stop):
        raise ConfigurationError(f"{form}: STEPS must be at least 2" + (" (1 only when START equals STOP)" if min_steps <= 1 else ""))
    return name, np.linspace(start, stop, steps)


def parse_fixed_spec(spec: str) -> tuple[str, float]:
    """``"NAME=VALUE"`` -> (name, value)."""
    name, sep, value = str(spec).partition("=")
    if not sep or not name.strip():
        raise ConfigurationError(f"--fixed takes NAME=VALUE, got {spec!r}")
    try:
        v = float(value)
    except ValueError:
        raise ConfigurationError(f"--fixed {name}: {value!r} is not a number") from None
    if not math.isfinite(v):
        raise ConfigurationError(f"--fixed {name}: {value!r} is not finite")
    return name.strip(), v
