"""Workspace stiffness maps: the stiffness and its metrics over a grid of joint values or poses.

A map is computed in chunks of grid points. Each chunk is one call of the batched stiffness
(``robot.stiffness_many``) followed by the batched metrics kernel :mod:`stiffpin.metrics`, the
one :class:`stiffpin.analysis.StiffnessResult` uses at one point: the geometric rank, the
condition number, the principal stiffnesses and the deflection under a wrench. Chunks are
computed in this process (``jobs=1``), over local processes (``jobs=N``) or on a Dask cluster
(``client=``); every chunk starts from the same reference configuration, so the three give the same arrays.

Grid coordinates are joint names for a serial robot (values [rad] or [m]) and the platform pose
coordinates ``x, y, z`` [m] and ``roll, pitch, yaw`` [rad] (URDF convention) for a parallel one.
Coordinates neither on the grid nor fixed are at zero (serial) or at the home pose, the pose the
platform takes at q = 0 (parallel).

Modules, one idea each:

- :mod:`stiffpin.maps.grid`: the axes, and which robot input each grid point means.
- :mod:`stiffpin.maps.chunk`: what a map measures (:data:`METRICS`, :data:`LOADED_METRICS`) and one chunk measured.
- :mod:`stiffpin.maps.run`: :func:`stiffness_map`, the chunks run serially, over processes or
  on Dask.
- :mod:`stiffpin.maps.result`: :class:`StiffnessMap`, its masks and files, :func:`load_map`.
- :mod:`stiffpin.maps.npz`: the map's ``.npz`` written while it is computed (``out=``).
"""

from stiffpin.maps.chunk import (
    ALL_METRICS,
    LOADED_METRICS,
    LOADED_OK,
    LOADED_STATUS,
    LOADED_UNSTABLE,
    METRICS,
    NO_EQUILIBRIUM,
    NOT_SOLVED,
    OK,
    SINGULAR,
    UNREACHABLE,
    Metric,
    compute_chunk,
)
from stiffpin.maps.grid import GridAxis, home_pose
from stiffpin.maps.result import StiffnessMap, load_map
from stiffpin.maps.run import (
    DEFAULT_CHUNK_SIZE,
    MAX_GRID_POINTS,
    POSE_CHUNK_SIZE,
    RobotSource,
    check_grid_points,
    check_jobs,
    cpu_count,
    run_chunk,
    stiffness_map,
)
from stiffpin.spatial import POSE_COORDINATES

__all__ = [
    "ALL_METRICS",
    "DEFAULT_CHUNK_SIZE",
    "LOADED_METRICS",
    "LOADED_OK",
    "LOADED_STATUS",
    "LOADED_UNSTABLE",
    "MAX_GRID_POINTS",
    "METRICS",
    "NOT_SOLVED",
    "NO_EQUILIBRIUM",
    "OK",
    "POSE_CHUNK_SIZE",
    "POSE_COORDINATES",
    "SINGULAR",
    "UNREACHABLE",
    "GridAxis",
    "Metric",
    "RobotSource",
    "StiffnessMap",
    "check_grid_points",
    "check_jobs",
    "compute_chunk",
    "cpu_count",
    "home_pose",
    "load_map",
    "run_chunk",
    "stiffness_map",
]
