"""Why a chain's inverse-kinematics solution was refused, one code per pose and leg (int8).

A leaf module: the NumPy driver, the compiled kernels and the robots' error messages read the
same codes.
"""

#: Converged and accepted; no convergence; a joint limit; another working mode.
OK, NOT_CONVERGED, LIMITS, OTHER_MODE = 0, 1, 2, 3
