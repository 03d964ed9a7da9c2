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


# Inverse kinematics ------------------------------------------------------------------------------
# (stiffpin.ik: the Newton iterations, the lanes' predictor and the working modes; docs/parallel.md)

#: Convergence of the kinematics: position [m, relative to the characteristic length] and
#: orientation [rad] residuals; every leg's tip is within it of the pose (the closure check).
IK_TOLERANCE = 1e-13
IK_MAX_ITERATIONS = 60
#: Iterations go on past IK_TOLERANCE down to this residual while they still halve it, so
#: solutions reached along different paths agree to round-off (the batch invariance).
IK_POLISH = 1e-15
#: Largest change of one unknown in a Newton step [rad or m]: a far seed must not throw the leg around.
IK_STEP_LIMIT = 0.5
#: A plain Newton step (square Jacobian) is taken where finite and below this [rad or m]; else the damped one.
IK_PLAIN_STEP_BOUND = 1e6
#: The damped step's lambda at a residual e (scaled): IK_DAMPING + IK_DAMPING_SLOPE * min(e, 1).
IK_DAMPING = 1e-6
IK_DAMPING_SLOPE = 1e-3
#: The lanes' predictor's lambda where its Jacobian is not square or is refused (a start only).
IK_PREDICTOR_DAMPING = 1e-9
#: Relative size of a singular value below which a chain's reference Jacobian is rank deficient.
IK_RANK_TOLERANCE = 1e-8
#: Size of a spherical joint's axes' determinant (unit axes) under which it is at its gimbal lock.
IK_GIMBAL_TOLERANCE = 1e-9
#: Distance [m, relative to the characteristic length] under which joint axes meet.
IK_MEET_TOLERANCE = 1e-9
