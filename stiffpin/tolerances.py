"""Every threshold of the numeric core, in one place: the NumPy reference and the compiled
backend import them from here, so the two decide alike and neither imports the other.

Each tolerance says what it decides and in which units. Modules that held one before keep its
name as an alias (``stiffpin.stiffness.GEOMETRIC_RTOL`` is this module's).
"""

from __future__ import annotations

import numpy as np

# -- Stiffness: ranks, pivots, column bases, rigid twists (docs/conventions.md) ----------------

#: Machine epsilon and the smallest normal float64: the floors of every relative test.
EPS = float(np.finfo(float).eps)
TINY = float(np.finfo(float).tiny)

#: A scaled Jacobian column is dependent on the previous ones where its part orthogonal to them
#: is at most this fraction of its own length (the column basis, :func:`stiffpin.stiffness.column_basis`).
GEOMETRIC_RTOL = 1e-9
#: A passive column whose independent part is below this fraction of its length, but above
#: GEOMETRIC_RTOL, is nearly redundant (a wrist near gimbal lock): the problem itself is then
#: ill-conditioned and ``auto`` takes the factored null-space form, which loses least.
NEAR_DEPENDENT_RTOL = 1e-4
#: Below this relative pivot of J_theta K_theta^-1 J_theta^T (about 1/condition), forming and
#: inverting it would cost more than 1e-8 of accuracy: ``auto`` takes the factored null-space form.
ACCURATE_BELOW_PIVOT = 1e-5
#: The null-space form from a square leg Jacobian (:func:`stiffpin.stiffness.nullspace_complement`)
#: is refused where the relative pivot of N^T C0 N is at most this (then the general path decides).
PIVOT_TOLERANCE = 1e-10
#: A chain leaves a twist rigid where the smallest singular value of its joint columns (scaled
#: units, each column of unit length) is at most this fraction of the largest. Within it the
#: stiffness matrix loses about eps / RIGID_RTOL = 2e-10 of its norm; beyond it only the
#: compliance is accurate.
RIGID_RTOL = 1e-6
#: A singular value of a stiffness (scaled units) counts toward its rank above this fraction of
#: the largest.
RANK_RTOL = 1e-8
#: How far from a rotation (largest entry of R^T R - I) a probe's axes may be for its origin to
#: be read from them (:func:`stiffpin.kernels.serial.probe_point`).
PROBE_ROTATION_TOLERANCE = 1e-9
#: How far (a factor) a quantity must be from the reference's threshold for the compiled
#: backend to decide it: round-off moves the ratios by about 1e-15, so 10 leaves the decision
#: where the reference makes it.
DECISION_MARGIN = 10.0
