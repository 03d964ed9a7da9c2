"""stiffpin.spatial.log3, the rotation vector that every pose error of the loaded mode and the
inverse kinematics reads (batched, and one matrix in scalar arithmetic), against Pinocchio's
log3 and against the rotation it came from, at every angle from 1e-9 rad to pi."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from stiffpin.spatial import log3

ANGLES = np.r_[0.0, 1e-9, 1e-7, 1e-6 * (1 - 1e-9), 1e-6 * (1 + 1e-9), 1e-4, 0.01, 0.3, 1.0, 2.0, 3.0, np.pi - 2e-4, np.pi - 1e-5, np.pi]


def rotations(rng, per_angle: int = 7) -> tuple[np.ndarray, np.ndarray]:
    """Rotation vectors of the angles above about random unit axes, and their matrices (exp3)."""
    axes = rng.standard_normal((len(ANGLES) * per_angle, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    w = axes * np.repeat(ANGLES, per_angle)[:, None]
    return w, np.array([pin.exp3(v) for v in w])


def test_log3_batched_and_one_matrix_are_pinocchio_s_and_invert_exp3():
    """Each rotation vector back, and Pinocchio's log3, to 1e-12 rad plus the skew part's round-off
    over sin(angle) (R - R^T is 2 sin(angle) [n]x to 1e-16: 4e-12 at pi - 2e-4; within 1e-4 of a
    half turn Pinocchio's log3 is taken; at pi, where w and -w are one rotation, the rotation is
    compared), the one-matrix path equal to the batched one, and shapes (N, 3, 3) and
    (a, b, 3, 3) alike."""
    w, R = rotations(np.random.default_rng(28))
    got = log3(R)
    want = np.array([pin.log3(r) for r in R])
    assert got.shape == w.shape
    angle = np.linalg.norm(w, axis=1)
    tolerance = 1e-12 + 2e-16 * angle / np.maximum(np.sin(angle), 1e-300)
    for v, r, g, p, tol in zip(w, R, got, want, tolerance):
        if np.linalg.norm(v) < np.pi - 1e-4:
            np.testing.assert_allclose(g, p, rtol=0, atol=tol)
            np.testing.assert_allclose(g, v, rtol=0, atol=tol)
        else:
            np.testing.assert_array_equal(g, p)  # Pinocchio's own
        np.testing.assert_allclose(pin.exp3(g), r, rtol=0, atol=1e-12)
        np.testing.assert_allclose(log3(r), g, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(log3(R.reshape(7, len(ANGLES), 3, 3)), got.reshape(7, len(ANGLES), 3))


@pytest.mark.parametrize("angle", [1e-8, 0.5, np.pi - 1e-6])
def test_log3_of_a_rotation_about_a_coordinate_axis_is_that_axis_times_its_angle(angle):
    """About z by the angle: (0, 0, angle), written out (cos, sin), to 1e-12 (1e-9 near pi, where
    the angle is the arccos of a cosine within 1e-12 of -1)."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    tolerance = 1e-9 if angle > 3 else 1e-12
    np.testing.assert_allclose(log3(R[None])[0], [0.0, 0.0, angle], rtol=0, atol=tolerance)
