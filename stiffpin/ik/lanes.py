"""A batch of poses laid out in lanes: contiguous runs of poses solved side by side, each pose
started from the solution before it moved by a predictor (a speed path only: every solution is
checked after, so a result never depends on the batch it was in).
"""

from __future__ import annotations

import numpy as np

from stiffpin.spatial import pose_error_local

#: Lanes of the warm-started batch: poses solved side by side.
IK_LANES = 512
#: The second-order predictor goes on where a run keeps its direction (cosine above this) and
#: its step's squared length within this factor of the step before.
ALONG_COSINE = 0.999
ALONG_RATIO = 4.0


def lane_count(n: int, run: int, warm_starts: bool) -> int:
    """How many lanes a batch of ``n`` poses takes for runs of about ``run`` poses (each pose its
    own lane without warm starts).
    """
    return max(1, min(IK_LANES, n // run)) if warm_starts else n


def lane_steps(T: np.ndarray, lanes: int, scale: np.ndarray):
    """The poses T (N, 4, 4) laid out step-major in ``lanes`` runs: steps (run, lanes, 4, 4); and,
    per step after the first, the scaled pose step from the previous pose in the previous tip's
    axes (run - 1, lanes, 6), whether the run goes on ``along`` about the same direction and
    length as the step before, and the ratio of their squared lengths (run - 1, lanes). Pose
    p = lane * run + t; the padding repeats the last pose (its results are dropped).
    """
    n = T.shape[0]
    run = -(-n // lanes)
    padded = np.concatenate([T, np.broadcast_to(T[-1], (lanes * run - n, 4, 4))]) if lanes * run > n else T
    steps = np.ascontiguousarray(padded.reshape(lanes, run, 4, 4).swapaxes(0, 1))  # (run, lanes, 4, 4)
    if run == 1:
        return steps, None, None, None
    delta = (pose_error_local(steps[1:].reshape(-1, 4, 4), steps[:-1].reshape(-1, 4, 4)) / scale).reshape(run - 1, lanes, 6)
    nd = np.einsum("tli,tli->tl", delta, delta)
    dot = np.einsum("tli,tli->tl", delta[1:], delta[:-1])
    nb = nd[:-1]
    cos = dot / np.sqrt(np.maximum(nb * nd[1:], 1e-300))
    along = np.zeros((run - 1, lanes), bool)
    along[1:] = (cos > ALONG_COSINE) & (nd[1:] < ALONG_RATIO * nb) & (nd[1:] > nb / ALONG_RATIO)
    ratio = np.ones((run - 1, lanes))
    ratio[1:] = nd[1:] / np.maximum(nb, 1e-300)
    return steps, delta, along, ratio
