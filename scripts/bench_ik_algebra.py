"""Benchmark: the inverse kinematics kernels' small dense algebra, hand-written against numba's np.linalg.

The compiled Newton steps (:mod:`stiffpin.ik.kernels`) solve one 6x6 system per leg, pose and
iteration, take one determinant per leg and pose (the working-mode check) and, on the rare rows
where the plain step is refused, a damped least-squares solve. Each is timed here both ways, in
compiled loops over N random well-conditioned matrices (the kernels' own shapes), and the ratio
np.linalg / hand is printed: above 1, the hand-written form is kept (a ratio of 2 on the plain
solve is about 3 µs of a Gough pose's 16).

Run: ``python scripts/bench_ik_algebra.py [N]`` (default N = 100000); prints µs per call and the
ratio, best of 5 after a warm-up.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numba  # noqa: E402

from stiffpin.ik import kernels as k  # noqa: E402


@numba.njit(cache=False)
def _hand_solve(A, b, out):
    a, piv, x = np.empty((6, 6)), np.empty(6, np.int64), np.empty(6)
    for i in range(A.shape[0]):
        k.lu_solve(A[i], b[i], x, a, piv)
        out[i] = x[0]


@numba.njit(cache=False)
def _linalg_solve(A, b, out):
    for i in range(A.shape[0]):
        out[i] = np.linalg.solve(A[i], b[i])[0]


@numba.njit(cache=False)
def _hand_det(A, out):
    a, piv = np.empty((6, 6)), np.empty(6, np.int64)
    for i in range(A.shape[0]):
        a[:, :] = A[i]
        out[i] = k.determinant(a, piv)


@numba.njit(cache=False)
def _linalg_det(A, out):
    for i in range(A.shape[0]):
        out[i] = np.linalg.det(A[i])


@numba.njit(cache=False)
def _hand_damped(A, b, out):
    x = np.empty(A.shape[2])
    for i in range(A.shape[0]):
        k.damped_solve(A[i], b[i], 1e-3, x)
        out[i] = x[0]


@numba.njit(cache=False)
def _linalg_damped(A, b, out):
    n = A.shape[2]
    for i in range(A.shape[0]):
        H = A[i].T @ A[i] + 1e-6 * np.eye(n)
        out[i] = np.linalg.solve(H, A[i].T @ b[i])[0]


def best(function, *args, repeat=5) -> float:
    function(*args)  # compile
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function(*args)
        times.append(time.perf_counter() - start)
    return min(times)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    n = int(argv[0]) if argv else 100_000
    rng = np.random.default_rng(0)
    A = rng.standard_normal((n, 6, 6)) + 6 * np.eye(6)
    A5 = np.ascontiguousarray(A[:, :, :5])
    b = rng.standard_normal((n, 6))
    out, ref = np.empty(n), np.empty(n)
    rows = []
    for name, hand, linalg, args in (("plain 6x6 solve (LU)", _hand_solve, _linalg_solve, (A, b)),
                                      ("determinant 6x6 (LU)", _hand_det, _linalg_det, (A,)),
                                      ("damped 6x5 solve (Cholesky)", _hand_damped, _linalg_damped, (A5, b))):
        t_hand, t_linalg = best(hand, *args, out), best(linalg, *args, ref)
        if not np.allclose(out, ref, rtol=1e-9, atol=1e-12):
            raise SystemExit(f"{name}: the two forms disagree")
        rows.append((name, 1e6 * t_hand / n, 1e6 * t_linalg / n, t_linalg / t_hand))
    print(f"{'kernel':<30} {'hand [µs]':>10} {'np.linalg [µs]':>15} {'ratio':>7}")
    for name, hand, linalg, ratio in rows:
        print(f"{name:<30} {hand:>10.3f} {linalg:>15.3f} {ratio:>7.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
