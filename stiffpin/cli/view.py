"""``stiffpin view``: the robot and its stiffness ellipsoids in a browser page (Meshcat), with
controls that move the robot (:class:`stiffpin.viz.InteractiveViewer`); ``--html`` a static page.

The text of ``--sweep NAME=START:STOP:STEPS`` and the CSV file of ``--path`` are read here;
:mod:`stiffpin.viz.paths` turns the values into configurations.
"""

from __future__ import annotations

import math
import os
import sys
import warnings

from stiffpin.cli.common import (
    add_configuration_arguments,
    add_robot_arguments,
    add_tool_arguments,
    configuration_kwargs,
    load_robot,
    parse_grid_spec,
    refuse_pose_options,
    tool_kwargs,
)
from stiffpin.exceptions import ConfigurationError, SkippedMeshWarning, printable
from stiffpin.request import refuse


def sweep_configurations(robot, spec: str, held: dict) -> tuple[str, list]:
    """The configurations of ``--sweep NAME=START:STOP:STEPS``, the others held at ``held``.

    Parameters
    ----------
    spec: the option's text; NAME is a joint (serial robot), a pose coordinate x..yaw or an
        actuator (parallel robot).
    held: the keyword arguments that ``--q``, ``--pose`` or ``--actuators`` give
        (:func:`~stiffpin.cli.common.configuration_kwargs`).

    Returns
    -------
    (kind, configurations), as :func:`stiffpin.viz.sweep`.
    """
    from stiffpin import viz
    from stiffpin.viz import paths

    name, values = parse_grid_spec(spec, option="--sweep", example="shoulder=0:1.5:31", min_steps=2)
    kind = paths.sweep_kind(robot, name)
    if kind == "pose" and set(held) - {"pose"}:
        raise ConfigurationError(f"--sweep {name} moves the platform pose: hold the others with --pose, not --q or --actuators")
    if kind == "actuators" and "actuators" not in held:
        raise ConfigurationError(f"--sweep {name} moves an actuator: give the others with --actuators NAME=VALUE ...")
    return viz.sweep(robot, name, values, **held)


def read_path(robot, path: str | os.PathLike) -> tuple[str, list, list | None]:
    """The configurations of ``--path FILE.csv``: a header row, then one configuration a row.

    The columns are those of :func:`stiffpin.viz.paths.path_kind` (joint names; or x, y, z, roll,
    pitch, yaw; or every actuator), and optionally ``t``, the time [s] of each row. An error
    names the file and the line.

    Returns
    -------
    (kind, configurations, times or None), as :func:`stiffpin.viz.path_configurations`.
    """
    from stiffpin import viz
    from stiffpin.io import csv_rows
    from stiffpin.viz import paths

    path = str(path)
    rows = csv_rows(path, "path file")
    if len(rows) < 2:
        raise ConfigurationError(f"{path}: a path file needs a header row and at least one configuration")
    header = [h.strip() for h in rows[0]]
    try:
        paths.path_kind(robot, header)
    except ConfigurationError as exc:
        raise ConfigurationError(f"{path}:1: {exc}") from None
    table = []
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ConfigurationError(f"{path}:{line}: {len(row)} values for {len(header)} columns")
        try:
            values = [float(v) for v in row]
        except ValueError:
            raise ConfigurationError(f"{path}:{line}: every value must be a number") from None
        if not all(math.isfinite(v) for v in values):
            raise ConfigurationError(f"{path}:{line}: every value must be finite")
        table.append(values)
    try:
        return viz.path_configurations(robot, header, table)
    except ConfigurationError as exc:
        raise ConfigurationError(f"{path}: {exc}") from None


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


def cmd_view(args) -> int:
    """Show the robot and its stiffness ellipsoids in a browser page with controls that move it; --html writes a static page."""
    import signal
    import time

    from stiffpin import viz
    from stiffpin.viz.deflected import checked_drawable
    from stiffpin.viz.meshes import allowed_meshes
    from stiffpin.viz.server import check_address

    if args.sweep and args.path:
        raise ConfigurationError("give --sweep or --path, not both")
    loaded = _check_load_options(args)
    tool = tool_kwargs(args)
    if "frame" in tool:
        refuse("--frame", "stiffpin view", "the viewer draws the endpoint's (the platform's) stiffness; give a point fixed to it with --tcp X Y Z")
    check_address(args.host, args.port)  # before the robot is loaded
    robot = load_robot(args)
    _, skipped = allowed_meshes(robot, args.mesh_dir or ())
    for name, reason in skipped:
        print(f"stiffpin: skipped mesh {printable(name)}: {reason} (pass --mesh-dir FOLDER to allow it)", file=sys.stderr)
    kwargs = configuration_kwargs(robot, args)
    animation = None
    if args.sweep:
        kind, configurations = sweep_configurations(robot, args.sweep, kwargs)
        animation = (kind, configurations, None)
    elif args.path:
        animation = read_path(robot, args.path)
    moved = {animation[0]} if animation else set(kwargs) | {robot.control_modes[0]}  # the panel's sliders move the first mode
    refuse_pose_options(args, "stiffpin view", "pose" in moved, "actuators" in moved)
    if loaded:  # before any server starts: no equilibrium is one line, exit 2
        loaded = robot.equilibrium(**kwargs, wrench=args.wrench, gravity=args.gravity, tcp=tool.get("tcp"))
        checked_drawable(loaded)  # a robot with rigid twists there: one line, no server
    options = {"host": args.host, "port": args.port, "force": args.force, "torque": args.torque, "legs": not args.no_legs,
               "mesh_dirs": args.mesh_dir or (), **tool}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SkippedMeshWarning)  # said above, one line a mesh
        if args.html:  # a static page of this configuration: no control panel to serve
            viewer = viz.Viewer(robot, **options)
        else:
            viewer = viz.InteractiveViewer(robot, **options, page_port=args.page_port, translation_range=args.translation_range,
                                           rotation_range=args.rotation_range)
    try:
        if loaded:
            viewer.show_loaded(loaded, exaggerate=args.exaggerate)
            result, frames = loaded.unloaded, ""
        elif animation is None:
            result = viewer.show(**kwargs)
            frames = ""
        else:
            kind, configurations, times = animation
            result = viewer.animate(configurations, kind=kind, times=times)[0]
            frames = f"; animation of {len(configurations)} configurations (the time slider is under Open Controls > Animations)"
        if animation is not None or not result.singular:
            print(viewer.scale.describe())
        if result.singular:
            print(f"rank {result.rank}: free motions drawn instead of ellipsoids (red axes: rotations, green arrows: translations)")
        if loaded:
            print(viewer.exaggeration.describe())
        if args.html:
            viewer.save_html(args.html)
            print(f"wrote {args.html}{frames}")
            return 0
        if args.host not in ("127.0.0.1", "localhost", "::1"):
            print(f"warning: the viewer listens on {args.host}: anyone who can reach this address can see the scene", file=sys.stderr)
        print(f"open {viewer.page_url}{frames}")
        print("Ctrl-C stops the server")
        sys.stdout.flush()
        signal.signal(signal.SIGTERM, _raise_interrupt)  # a kill stops as cleanly as Ctrl-C
        while viewer.server.running:
            time.sleep(0.2)
        print("stiffpin: the Meshcat server stopped", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr)
        return 0
    finally:
        viewer.close()


def _check_load_options(args) -> bool:
    """Whether the deflected robot is drawn (``--exaggerate`` with ``--wrench`` or ``--gravity``);
    a ConfigurationError for options that do not go together.
    """
    from stiffpin.viz.deflected import checked_factor

    loaded = args.wrench is not None or args.gravity
    if args.exaggerate is None:
        if loaded:
            raise ConfigurationError("--wrench and --gravity in view draw the deflected robot: add --exaggerate N (e.g. --exaggerate 100)")
        return False
    checked_factor(args.exaggerate)
    if not loaded:
        raise ConfigurationError("--exaggerate needs a load: --wrench FX FY FZ MX MY MZ [N, N·m] and/or --gravity")
    if args.sweep or args.path:
        raise ConfigurationError("--exaggerate draws one configuration's equilibrium: give it without --sweep or --path")
    return True


def add_parser(sub) -> None:
    """Register ``view``."""
    p = sub.add_parser("view", help="the robot and its stiffness ellipsoids in a browser (Meshcat)", description=cmd_view.__doc__)
    add_robot_arguments(p)
    add_configuration_arguments(p)
    add_tool_arguments(p)
    p.add_argument("--sweep", metavar="NAME=START:STOP:STEPS", help="an animation over one joint (serial), pose coordinate x..yaw or actuator (parallel); the others from --q/--pose/--actuators")
    p.add_argument("--path", metavar="FILE.csv", help="an animation along configurations: a CSV with a header of joint names, or x,y,z,roll,pitch,yaw, or actuators; optional column t [s]")
    p.add_argument("--html", metavar="OUT.html", help="write a self-contained page (opens offline) and exit instead of serving")
    p.add_argument("--host", default="127.0.0.1", help="address the web server listens on (default 127.0.0.1, this machine only; 0.0.0.0 exposes the scene to the network)")
    p.add_argument("--port", type=int, default=None, help="web server port (default: the first free one from 7000)")
    p.add_argument("--mesh-dir", action="append", metavar="FOLDER",
                   help="also read mesh files from FOLDER (default: only the URDF's package tree); repeat for more")
    p.add_argument("--force", type=float, metavar="N", help="translational ellipsoid: deflections under a force of N newtons, true size (default: automatic)")
    p.add_argument("--torque", type=float, metavar="NM", help="rotational ellipsoid: rotations under a torque of NM N·m, 1 rad drawn as 1 m (default: automatic)")
    p.add_argument("--page-port", type=int, default=None, help="the control panel page's port (default: a free one)")
    p.add_argument("--translation-range", type=float, metavar="M", help="parallel robots' pose sliders: x, y, z move the home pose by up to M metres (default: a tenth of the characteristic length)")
    p.add_argument("--rotation-range", type=float, metavar="RAD", help="parallel robots' pose sliders: roll, pitch, yaw move by up to RAD radians (default 0.35)")
    p.add_argument("--wrench", nargs=6, type=float, metavar=("FX", "FY", "FZ", "MX", "MY", "MZ"),
                   help="with --exaggerate: a dead load [N, N·m] at the endpoint (platform), world axes")
    p.add_argument("--gravity", action="store_true", help="with --exaggerate: the robot's weight (the URDF's inertials) is part of the load")
    p.add_argument("--exaggerate", type=float, metavar="N", help="draw the robot at its loaded equilibrium beside the unloaded one, "
                   "its deflections magnified N times (docs/viewer.md)")
    p.add_argument("--no-legs", action="store_true", help="do not draw the legs' contributions (parallel robots)")
    p.set_defaults(func=cmd_view)
