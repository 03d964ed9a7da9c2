"""``stiffpin map``: stiffness over a grid of joint values or platform poses."""

from __future__ import annotations

import sys

from stiffpin.cli.common import (
    add_mode_argument,
    add_robot_arguments,
    add_tool_arguments,
    load_robot,
    parse_fixed_spec,
    parse_grid_spec,
    refuse_pose_options,
    tool_kwargs,
)
from stiffpin.exceptions import ConfigurationError, StiffpinError
from stiffpin.request import refuse


def cmd_map(args) -> int:
    """Stiffness over a grid of joint values or platform poses: data (--out, --csv) and a plot."""
    from stiffpin import maps

    grid = [parse_grid_spec(spec) for spec in args.grid]
    maps.check_grid_points([values.size for _, values in grid])  # before the robot is loaded
    fixed = dict(parse_fixed_spec(spec) for spec in args.fixed or ())
    if args.metric in ("deflection", "rotation") and args.wrench is None:
        raise ConfigurationError(f"--metric {args.metric} needs --wrench FX FY FZ MX MY MZ [N, N·m]")
    if args.loaded and args.wrench is None:
        raise ConfigurationError("--loaded needs --wrench FX FY FZ MX MY MZ [N, N·m] (--wrench 0 0 0 0 0 0 --gravity for the weight alone)")
    if args.gravity and not args.loaded:
        raise ConfigurationError("--gravity acts in a loaded map only: add --loaded")
    if args.metric.startswith("loaded_") and not args.loaded:
        raise ConfigurationError(f"--metric {args.metric} needs --loaded (and --wrench)")
    if args.jobs < 1:
        raise ConfigurationError(f"--jobs takes a positive number of processes, got {args.jobs}")
    maps.check_jobs(args.jobs, args.oversubscribe)
    if args.dask and args.jobs > 1:
        raise ConfigurationError("give --jobs or --dask, not both")
    if args.compress and not args.out:
        raise ConfigurationError("--compress compresses the --out file: give --out FILE.npz with it")
    size = None
    if args.plot:
        from stiffpin.plots import FORMATS

        size = parse_size(args.size)
        if args.plot.rsplit(".", 1)[-1].lower() not in FORMATS or "." not in args.plot:
            raise ConfigurationError(f"--plot {args.plot}: use a .png, .svg or .pdf file name")
        if len(grid) > 2:
            raise ConfigurationError(f"--plot draws 1-D or 2-D grids; this one has {len(grid)} axes (use --out for the data)")
    tool = tool_kwargs(args)
    if "frame" in tool:
        refuse("--frame", "stiffpin map", "a map is of the endpoint (<endpoint> in the file) or the platform frame; "
               "give a point fixed to it with --tcp X Y Z")
    robot = load_robot(args)
    from stiffpin.maps.grid import by_pose

    refuse_pose_options(args, "stiffpin map over joint values", by_pose(robot, [name for name, _ in grid], fixed))
    progress = not args.quiet and sys.stderr.isatty()
    client = _dask_client(args.dask) if args.dask is not None else None
    try:
        chunking = {} if args.chunk_size is None else {"chunk_size": args.chunk_size}
        result = maps.stiffness_map(robot, grid, fixed=fixed, wrench=args.wrench, loaded=args.loaded, gravity=args.gravity, jobs=args.jobs, client=client, progress=progress,
                                     oversubscribe=args.oversubscribe, matrices=not args.no_matrices, out=args.out, compress=args.compress, **tool, **chunking)
    finally:
        if client is not None:
            client.close()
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
    _check_dask_address(address)
    try:
        from distributed import Client
    except ImportError:
        raise StiffpinError("--dask needs Dask distributed: pip install 'stiffpin[dask]'") from None
    try:
        return Client(address, timeout="10s")
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise StiffpinError(f"--dask {address}: cannot connect to the Dask scheduler ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else 'no answer'})") from None


def _check_dask_address(address: str) -> None:
    """Refuse a ``--dask`` address stiffpin cannot connect to in one line: empty (it ran the map
    locally without a word), ``tls://`` or ``wss://`` (they need a security configuration the
    command line does not take), or another protocol than ``tcp://`` and ``ws://`` (``ucx://`` was
    a TypeError traceback).
    """
    text = address.strip()
    if not text:
        raise ConfigurationError("--dask \"\": give the scheduler's address, e.g. tcp://HOST:8786 (leave --dask out to run here)")
    scheme, sep, _ = text.partition("://")
    if sep and scheme.lower() in ("tls", "wss"):
        raise ConfigurationError(f"--dask {address}: a {scheme}:// scheduler needs a security configuration; connect with distributed.Client "
                                 "and pass it to stiffpin.maps.stiffness_map(client=...)")
    if sep and scheme.lower() not in ("tcp", "ws"):
        raise ConfigurationError(f"--dask {address}: stiffpin connects to Dask schedulers over tcp:// or ws:// (give tcp://HOST:PORT)")


def parse_size(text: str) -> tuple[int, int]:
    """``"800x600"`` -> (800, 600) [pixels]."""
    w, sep, h = str(text).lower().partition("x")
    try:
        size = (int(w), int(h))
    except ValueError:
        size = None
    if not sep or size is None or min(size) < 50 or max(size) > 10000:
        raise ConfigurationError(f"--size takes WIDTHxHEIGHT in pixels, each 50 to 10000 (e.g. 800x600), got {text!r}")
    return size


def add_parser(sub) -> None:
    """Register ``map``."""
    p = sub.add_parser("map", help="stiffness over a grid of joint values or platform poses", description=cmd_map.__doc__)
    add_robot_arguments(p)
    add_mode_argument(p)
    add_tool_arguments(p)
    p.add_argument("--grid", action="append", required=True, metavar="NAME=START:STOP:STEPS",
                   help="a grid axis: a joint name (serial robot, [rad] or [m]) or x, y, z [m], roll, pitch, yaw [rad] (parallel robot); repeat for 2-D")
    p.add_argument("--fixed", nargs="+", action="extend", metavar="NAME=VALUE", help="coordinates held off the grid (default: zero joints, or the home pose)")
    p.add_argument("--metric", default="min_translational", choices=("min_translational", "max_translational", "min_rotational", "max_rotational", "deflection", "rotation", "condition", "rank",
                                                                   "loaded_deflection", "loaded_rotation", "loaded_stable"),
                   help="the metric plotted and summarized (all are saved); see the README for units")
    p.add_argument("--wrench", nargs=6, type=float, metavar=("FX", "FY", "FZ", "MX", "MY", "MZ"), help="a wrench [N, N·m] at the endpoint (or the tool point): adds the deflection and rotation metrics")
    p.add_argument("--loaded", action="store_true", help="also solve the nonlinear equilibrium under --wrench at every point: "
                   "adds loaded_deflection [m], loaded_rotation [rad], loaded_stable and each point's loaded status (docs/maps.md)")
    p.add_argument("--gravity", action="store_true", help="with --loaded: the robot's weight (the URDF's inertials) is part of the load")
    p.add_argument("--out", metavar="FILE.npz", help="write the axes, metrics, configurations and 6x6 matrices (numpy .npz, read by numpy.load "
                   "or stiffpin.maps.load_map): uncompressed, written as the map is computed")
    p.add_argument("--compress", action="store_true", help="zlib-compress the --out file: a third smaller for Gough B (its floats "
                   "barely compress), but written after the map, at about 30 MB/s of the main process's CPU (some 22 s for 10^6 poses)")
    p.add_argument("--no-matrices", action="store_true", help="do not keep the 6x6 matrices (288 bytes a point, most of a large map's "
                   "memory): --out then holds the metrics, statuses and configurations only")
    p.add_argument("--csv", metavar="FILE.csv", help="write one row per point: coordinates, status, metrics")
    p.add_argument("--plot", metavar="FILE.png", help="draw the metric: a heatmap (2-D grid) or a curve (1-D)")
    p.add_argument("--size", default="800x600", metavar="WxH", help="plot size in pixels (default 800x600)")
    p.add_argument("--jobs", type=int, default=1, metavar="N", help="split the grid over N local processes (same result as 1)")
    p.add_argument("--oversubscribe", action="store_true", help="allow --jobs above the number of CPUs")
    p.add_argument("--dask", metavar="ADDRESS", help="run the chunks on the Dask scheduler at ADDRESS (e.g. tcp://host:8786)")
    p.add_argument("--chunk-size", type=int, default=None, metavar="N", help="grid points per chunk of work (default 8192 for poses, 1024 for joint values and loaded maps); the result depends on it, not on --jobs or --dask")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.set_defaults(func=cmd_map)
