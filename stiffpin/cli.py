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
    p.add_argument("file", help="an annotated URDF (or a plain URDF with --annotations); erd:NAME for a stock robot of example-robot-data; "
                   "or an annotation file whose <stiffpin robot=...> names its robot")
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


def cmd_map(args) -> int:
    """Stiffness over a grid of joint values or platform poses: data (--out, --csv) and a plot."""
    from stiffpin import maps

    grid = [maps.parse_grid_spec(spec) for spec in args.grid]
    fixed = dict(maps.parse_fixed_spec(spec) for spec in args.fixed or ())
    if args.metric in ("deflection", "rotation") and args.wrench is None:
        raise ConfigurationError(f"--metric {args.metric} needs --wrench FX FY FZ MX MY MZ [N, N·m]")
    if args.jobs < 1:
        raise ConfigurationError(f"--jobs takes a positive number of processes, got {args.jobs}")
    if args.dask and args.jobs > 1:
        raise ConfigurationError("give --jobs or --dask, not both")
    size = None
    if args.plot:
        from stiffpin.plots import FORMATS, parse_size

        size = parse_size(args.size)
        if args.plot.rsplit(".", 1)[-1].lower() not in FORMATS or "." not in args.plot:
            raise ConfigurationError(f"--plot {args.plot}: use a .png, .svg or .pdf file name")
        if len(grid) > 2:
            raise ConfigurationError(f"--plot draws 1-D or 2-D grids; this one has {len(grid)} axes (use --out for the data)")
    robot = _load(args)
    progress = not args.quiet and sys.stderr.isatty()
    client = _dask_client(args.dask) if args.dask else None
    try:
        chunking = {} if args.chunk_size is None else {"chunk_size": args.chunk_size}
        result = maps.stiffness_map(robot, grid, fixed=fixed, wrench=args.wrench, jobs=args.jobs, client=client, progress=progress, **chunking)
    finally:
        if client is not None:
            client.close()
    if args.out:
        result.save_npz(args.out)
    if args.csv:
        result.save_csv(args.csv)
    if args.plot:
        from stiffpin.plots import plot_map

        plot_map(result, args.plot, metric=args.metric, size=size)
    if not args.quiet:
        print(result.summary(args.metric))
        for what, path in (("data", args.out), ("table", args.csv), ("plot", args.plot)):
            if path:
                print(f"  {what}: {path}")
    return 0


def _dask_client(address: str):
    """A client of the Dask scheduler at ``address``; a clear error when it cannot connect."""
    try:
        from distributed import Client
    except ImportError:
        raise StiffpinError("--dask needs Dask distributed: pip install 'stiffpin[dask]'") from None
    try:
        return Client(address, timeout="10s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise StiffpinError(f"--dask {address}: cannot connect to the Dask scheduler ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else 'no answer'})") from None


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


def cmd_view(args) -> int:
    """Show the robot and its stiffness ellipsoids in Meshcat (a browser page); --html writes a static page."""
    import signal
    import time

    from stiffpin import viz

    if args.sweep and args.path:
        raise ConfigurationError("give --sweep or --path, not both")
    robot = _load(args)
    kwargs = configuration_kwargs(robot, args)
    animation = None
    if args.sweep:
        kind, configurations = viz.sweep(robot, args.sweep, **kwargs)
        animation = (kind, configurations, None)
    elif args.path:
        animation = viz.read_path(robot, args.path)
    viewer = viz.Viewer(robot, host=args.host, port=args.port, force=args.force, torque=args.torque, legs=not args.no_legs)
    try:
        if animation is None:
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
        if args.html:
            viewer.save_html(args.html)
            print(f"wrote {args.html}{frames}")
            return 0
        if args.host not in ("127.0.0.1", "localhost", "::1"):
            print(f"warning: the viewer listens on {args.host}: anyone who can reach this address can see the scene", file=sys.stderr)
        print(f"open {viewer.url}{frames}")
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


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (with the subcommand) and exit 2."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def cmd_symbolic(args) -> int:
    """The stiffness matrix as a formula (SymPy): simplified, as text and LaTeX."""
    from stiffpin import symbolic

    robot = _load(args)
    q = {}
    for pair in args.q or ():
        name, sep, value = pair.partition("=")
        if not sep or not name:
            raise ConfigurationError(f"--q takes NAME=VALUE, got {pair!r}")
        q[name] = symbolic.parse_expression(value, f"--q {name}")
    symbols = {}
    for pair in args.symbol or ():
        number, sep, expr = pair.partition("=")
        try:
            value = float(number)
        except ValueError:
            raise ConfigurationError(f"--symbol takes NUMBER=NAME, got {pair!r}") from None
        symbols[value] = symbolic.parse_expression(expr, f"--symbol {number}")
    print(symbolic.symbolic_report(robot, q=q, gough=args.gough, symbols=symbols, frame=args.frame, axes=args.axes,
                                   latex=args.format in ("both", "latex"), text=args.format in ("both", "text")))
    return 0


def get_argument_parser() -> argparse.ArgumentParser:
    """The parser of the ``stiffpin`` command and its subcommands."""
    parser = _Parser(prog="stiffpin", description="Cartesian stiffness of robots with passive joints, compliant actuators and flexible links.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)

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

    p = sub.add_parser("map", help="stiffness over a grid of joint values or platform poses", description=cmd_map.__doc__)
    _add_robot_arguments(p)
    p.add_argument("--grid", action="append", required=True, metavar="NAME=START:STOP:STEPS",
                   help="a grid axis: a joint name (serial robot, [rad] or [m]) or x, y, z [m], roll, pitch, yaw [rad] (parallel robot); repeat for 2-D")
    p.add_argument("--fixed", nargs="+", action="extend", metavar="NAME=VALUE", help="coordinates held off the grid (default: zero joints, or the home pose)")
    p.add_argument("--metric", default="min_translational", choices=("min_translational", "max_translational", "min_rotational", "max_rotational", "deflection", "rotation", "condition", "rank"),
                   help="the metric plotted and summarized (all are saved); see the README for units")
    p.add_argument("--wrench", nargs=6, type=float, metavar=("FX", "FY", "FZ", "MX", "MY", "MZ"), help="a wrench [N, N·m] at the endpoint: adds the deflection and rotation metrics")
    p.add_argument("--out", metavar="FILE.npz", help="write the axes, metrics and 6x6 matrices (numpy .npz)")
    p.add_argument("--csv", metavar="FILE.csv", help="write one row per point: coordinates, status, metrics")
    p.add_argument("--plot", metavar="FILE.png", help="draw the metric: a heatmap (2-D grid) or a curve (1-D)")
    p.add_argument("--size", default="800x600", metavar="WxH", help="plot size in pixels (default 800x600)")
    p.add_argument("--jobs", type=int, default=1, metavar="N", help="split the grid over N local processes (same result as 1)")
    p.add_argument("--dask", metavar="ADDRESS", help="run the chunks on the Dask scheduler at ADDRESS (e.g. tcp://host:8786)")
    p.add_argument("--chunk-size", type=int, default=None, metavar="N", help="grid points per chunk of work (default 1024); the result depends on it, not on --jobs or --dask")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.set_defaults(func=cmd_map)

    p = sub.add_parser("view", help="the robot and its stiffness ellipsoids in a browser (Meshcat)", description=cmd_view.__doc__)
    _add_robot_arguments(p)
    _add_configuration_arguments(p)
    p.add_argument("--sweep", metavar="NAME=START:STOP:STEPS", help="an animation over one joint (serial), pose coordinate x..yaw or actuator (parallel); the others from --q/--pose/--actuators")
    p.add_argument("--path", metavar="FILE.csv", help="an animation along configurations: a CSV with a header of joint names, or x,y,z,roll,pitch,yaw, or actuators; optional column t [s]")
    p.add_argument("--html", metavar="OUT.html", help="write a self-contained page (opens offline) and exit instead of serving")
    p.add_argument("--host", default="127.0.0.1", help="address the web server listens on (default 127.0.0.1, this machine only; 0.0.0.0 exposes the scene to the network)")
    p.add_argument("--port", type=int, default=None, help="web server port (default: the first free one from 7000)")
    p.add_argument("--force", type=float, metavar="N", help="translational ellipsoid: deflections under a force of N newtons, true size (default: automatic)")
    p.add_argument("--torque", type=float, metavar="NM", help="rotational ellipsoid: rotations under a torque of NM N·m, 1 rad drawn as 1 m (default: automatic)")
    p.add_argument("--no-legs", action="store_true", help="do not draw the legs' contributions (parallel robots)")
    p.set_defaults(func=cmd_view)

    p = sub.add_parser("symbolic", help="the stiffness matrix as a formula (text and LaTeX)", description=cmd_symbolic.__doc__)
    _add_robot_arguments(p)
    p.add_argument("--q", nargs="+", metavar="NAME=VALUE", help="joint values: numbers [rad or m] or symbols (elbow=theta_2); joints not named are at zero")
    p.add_argument("--symbol", nargs="+", action="extend", metavar="NUMBER=NAME", help="replace every length and stiffness equal to NUMBER by a symbol or an expression (0.5=l_1 0.2=l_2/2)")
    p.add_argument("--gough", choices=("A", "B"), help="a scripts/make_gough.py file: write it in R, r, h, L, the actuator and leg-spring stiffnesses")
    p.add_argument("--frame", metavar="LINK", help="the frame whose stiffness is computed (default: the <endpoint>)")
    p.add_argument("--axes", choices=("world", "local"), default="world", help="world-aligned axes at the frame's origin (default) or the frame's own axes")
    p.add_argument("--format", choices=("both", "text", "latex"), default="both", help="print the matrix as text, LaTeX or both (default)")
    p.set_defaults(func=cmd_symbolic)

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
        print("stiffpin: error: " + " ".join(str(exc).split()), file=sys.stderr)  # always one line
        return 2
    except KeyboardInterrupt:
        print("stiffpin: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
