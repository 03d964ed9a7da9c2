"""Parallel robots: legs closing at a platform (section III of the reference paper).

- :mod:`~stiffpin.parallel.legs`: the legs, their joints and springs, and which are alike;
- :mod:`~stiffpin.parallel.assembly`: direct kinematics and the closure residual;
- :mod:`~stiffpin.parallel.aggregation`: the legs' stiffness summed at the platform (eq. (5));
- :mod:`~stiffpin.parallel.robot`: :class:`ParallelRobot`, which ties them together.

The legs' inverse kinematics is :mod:`stiffpin.ik`'s, as an arm's.
"""

from stiffpin.parallel.legs import Leg, LegResult
from stiffpin.parallel.robot import ParallelRobot

__all__ = ["Leg", "LegResult", "ParallelRobot"]
