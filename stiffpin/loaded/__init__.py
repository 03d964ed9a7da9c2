"""Loaded mode: static equilibrium under endpoint wrenches and gravity, the tangent stiffness
there, its stability (buckling, the critical load factor) and deflection compensation.

Beyond the reference paper, whose stiffness is the unloaded one. The equations are in
docs/loaded.md: :mod:`~stiffpin.loaded.potential` (a chain's generalized force and loaded
Hessian), :mod:`~stiffpin.loaded.solve` (Newton, the tangent stiffness, stability),
:mod:`~stiffpin.loaded.stability` (the critical load factor), :mod:`~stiffpin.loaded.serial` and
:mod:`~stiffpin.loaded.parallel` (robots), :mod:`~stiffpin.loaded.serial_compensation` and
:mod:`~stiffpin.loaded.parallel_compensation` (each robot kind's own, over the shared
:mod:`~stiffpin.loaded.compensation`).
"""

from stiffpin.exceptions import EquilibriumError
from stiffpin.loaded.result import LoadedResult

__all__ = ["EquilibriumError", "LoadedResult"]
