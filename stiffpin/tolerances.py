"""Every threshold of the numeric core, in one place: the NumPy reference and the compiled
backend import them from here, so the two decide alike and neither imports the other.

Each tolerance says what it decides and in which units. Modules that held one before keep its
name as an alias (``stiffpin.stiffness.GEOMETRIC_RTOL`` is this module's).
"""

from __future__ import annotations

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
