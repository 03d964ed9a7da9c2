"""Inverse kinematics of a robot's chains, for arms and parallel robots' legs alike.

- :mod:`~stiffpin.ik.solver`: :class:`IKSolver`, the solver a robot owns (its caches and state),
  a batch of poses to every chain's checked solution (:class:`IKSolution`);
- :mod:`~stiffpin.ik.modes`: working modes, which solution a chain takes;
- :mod:`~stiffpin.ik.lanes`: a batch in lanes of warm-started runs;
- :mod:`~stiffpin.ik.probe`: the evaluation model of a group of alike chains (one Pinocchio call a pose);
- :mod:`~stiffpin.ik.backends`: the NumPy reference and the numba driver, one each;
  :mod:`~stiffpin.ik.kernels` the compiled kernels;
- :mod:`~stiffpin.ik.status`: why a solution was refused;
- :mod:`~stiffpin.ik.arm`: a serial robot's chain to a frame as one chain of a solver.

The thresholds are the inverse-kinematics section of :mod:`stiffpin.tolerances`.
"""

from stiffpin.ik.lanes import IK_LANES
from stiffpin.ik.solver import IKSolution, IKSolver
from stiffpin.tolerances import IK_MAX_ITERATIONS, IK_TOLERANCE

__all__ = ["IK_LANES", "IK_MAX_ITERATIONS", "IK_TOLERANCE", "IKSolution", "IKSolver"]
