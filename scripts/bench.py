"""Benchmark: time per configuration of stiffpin against a plain NumPy eq. (2) and the Pinocchio floor.

For each case it prints the time per configuration [µs] of

- plain: a per-configuration NumPy implementation of eq. (2) (the bordered inverse), what a user
  would write without stiffpin, given the same Pinocchio Jacobians (for a platform also its own
  per-pose Newton inverse kinematics and the sum of eq. (5));
- one: stiffpin one configuration at a time (``robot.stiffness(q)`` / ``stiffness(pose=...)``);
- batched: ``robot.stiffness_many(Q)`` / ``stiffness_many(poses=P)``;
- floor: one Pinocchio frame Jacobian per chain per configuration, called from Python;

and the ratios batched/floor, one/plain, plain/batched and one/batched. Fixed cases: a 6-joint
arm with joint and link springs and passive joints; the Gough platform of case B over a raster of
poses (inverse kinematics included); a long chain with 5, 20 and 50 passive joints (only 3
independent: every passive axis is vertical, so past the third they are redundant and eq. (2)
needs a least-squares solve, while the recursion skips them), and for it the formula alone
(Jacobians given).

With --random SEED it also draws, from numpy's default_rng(SEED) (scripts/bench_mechanisms.py,
built with the zoo's URDF writer and leg builders): a 6R chain with random unit axes and offsets
(0.05-0.5 m), 2 random passive joints, 4 joint springs (1e4-1e6 N·m/rad) and 2 coupled 6-D link
springs (translations 1e6-1e9 N/m, rotations 1e3-1e6 N·m/rad), timed over random joint values;
and a 6-U-P-S Stewart-Gough platform (base radius 0.3-0.7 m, platform radius 0.1-0.3 m, height
0.5-1.0 m, anchors in random pairs) whose actuator springs are in series with coupled 6-D leg
springs, timed over a raster of x, y within ±20 % of its platform radius with a small yaw sweep.
A draw singular at its reference (q = 0; the home pose) is redrawn.

Every case is checked before it is timed: batched equals one at a time to 1e-12 relative, and
stiffpin equals the plain eq. (2) (platforms: plain IK + eq. (2) + eq. (5)) to 1e-8 relative;
the run stops otherwise. The two ways of each target are timed in turns (batched with the
floor, one at a time with plain; best of 5 each), so a burst of load on a shared machine falls
on both times of a ratio. The whole timing is repeated --runs times in
one process; the table gives the median and, for every ratio, the spread [min-max]. The
issue's targets follow, each
with its value (median [min-max]), its bound and whether it is met (median, and every run):
serial batched / floor <= 2 (arm, random chain), parallel batched (IK included) / floor <= 5
(Gough B, random Gough), one call / plain eq. (2) <= 1 (arm, random chain), and the long chains'
added batched cost per passive joint from 5 to 50 <= 0.1 µs (Jacobians included; formula alone).

--map times ``stiffpin map --jobs 2 --out FILE.npz`` of SIDE x SIDE Gough B poses (x, y in ±0.1 m
at z = 0.8 m; default 250 and 1000) in a subprocess, as a user runs it, its file written into a
temporary folder: its wall time (target < 30 s for 10⁶ poses, the file included), the map's own
time, the peak RSS of the largest process of its tree, the file's size, and the growth of that
peak per point between the sizes (memory flat in N: about 0); --map-compress times each with
``--compress`` too. With --memory it measures the
peak memory of the batched Gough run in a fresh process for growing N. --loaded times ``equilibrium_many`` against ``stiffness_many`` on the UR5 and Gough B, and
the loaded map against the same map unloaded (20 x 20 points), and prints their ratios (issue
29's target: <= 10); --loaded-only times those rows alone (--runs times). --json prints everything
(rows, formula, targets as {name, value_median, value_min, value_max, target, met, ...}, per_run,
memory, map).

BLAS threads matter on a shared machine: with OpenBLAS's default (a thread per core) and other
processes running, the one-at-a-time paths measured up to 100x slower than with
OPENBLAS_NUM_THREADS=1 (serial arm, --quick: 7.9 ms against 56 µs per call; one Gough pose:
median 4.8 ms against 1.0 ms), while the batched and plain paths changed little. The header
prints the setting (the environment's, which --map's processes inherit): state it with figures.

    python scripts/bench.py --random 1          # the full run quoted in the README (3 runs)
    python scripts/bench.py --random 1 --map    # and the 10⁶-pose map
    python scripts/bench.py --quick --random 7  # a few seconds: checks that every row is produced
"""

# Over 500 lines on purpose: one command whose parts (the cases, the plain references, the timing,
# the targets, the report, the map) are read together against issue 19; the random mechanisms
# live apart, in bench_mechanisms.py.

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import stiffpin  # noqa: E402
from scripts.bench_mechanisms import random_mechanisms  # noqa: E402
from stiffpin.spatial import pose_error, pose_matrices  # noqa: E402

LWA = pin.LOCAL_WORLD_ALIGNED


def _joint(name, parent, child, xyz, axis, jtype="revolute"):
    limit = '<limit lower="-3.1" upper="3.1" effort="100" velocity="2"/>' if jtype != "continuous" else ""
    return (f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}"/><axis xyz="{axis[0]} {axis[1]} {axis[2]}"/>{limit}</joint>')


def arm_urdf() -> str:
    """A 6-joint arm of UR5-like geometry: four sprung joints, two passive wrist joints, and two
    6-D link springs (upper arm and forearm)."""
    joints = [
        ("shoulder_pan", (0, 0, 0.089), (0, 0, 1)),
        ("shoulder_lift", (0, 0.136, 0), (0, 1, 0)),
        ("elbow", (0, -0.12, 0.425), (0, 1, 0)),
        ("wrist_1", (0, 0, 0.392), (0, 1, 0)),
        ("wrist_2", (0, 0.093, 0), (0, 0, 1)),
        ("wrist_3", (0, 0, 0.095), (0, 1, 0)),
    ]
    links = ["base"] + [f"link{i}" for i in range(1, 7)]
    parts = [f'<link name="{name}"/>' for name in links + ["tool0"]]
    for i, (name, xyz, axis) in enumerate(joints):
        parts.append(_joint(name, links[i], links[i + 1], xyz, axis))
    parts.append('<joint name="tool" type="fixed"><parent link="link6"/><child link="tool0"/><origin xyz="0 0.08 0"/></joint>')
    ann = ['<stiffpin>']
    for name, k in (("shoulder_pan", 3e5), ("shoulder_lift", 2.5e5), ("elbow", 1.5e5), ("wrist_1", 4e4)):
        ann.append(f'<joint name="{name}" stiffness="{k}"/>')
    ann += ['<joint name="wrist_2" passive="true"/>', '<joint name="wrist_3" passive="true"/>']
    coupled = np.diag([2e8, 3e6, 3e6, 1e4, 2e4, 2e4])
    coupled[1, 5] = coupled[5, 1] = 4e4
    coupled[2, 4] = coupled[4, 2] = -4e4
    for link, at in (("link2", 0.2), ("link3", 0.2)):
        ann.append(f'<spring name="{link}_flex" link="{link}"><origin xyz="0 0 {at}"/>'
                   f'<stiffness matrix="{" ".join(repr(float(v)) for v in coupled.ravel())}"/></spring>')
    ann.append('<endpoint frame="tool0"/></stiffpin>')
    return '<robot name="bench_arm">' + "".join(parts) + "".join(ann) + "</robot>"


def long_chain_urdf(n_passive: int) -> str:
    """Six sprung joints with spatial axes, a 6-D link spring, then ``n_passive`` passive
    revolute joints about vertical axes at scattered points (only three independent)."""
    rng = np.random.default_rng(n_passive)
    names, parts, ann = [], ['<link name="base"/>'], ["<stiffpin>"]
    axes = [(0, 0, 1), (0, 1, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 0, 0)]
    parent = "base"
    for i, axis in enumerate(axes):
        child = f"s{i}"
        parts.append(f'<link name="{child}"/>')
        parts.append(_joint(f"spring_{i}", parent, child, (0.05, 0.02 * i, 0.1), axis))
        ann.append(f'<joint name="spring_{i}" stiffness="{1e4 * (i + 1)}"/>')
        parent = child
    ann.append(f'<spring name="flex" link="{parent}"><origin xyz="0 0 0.1"/><stiffness diagonal="1e8 1e8 1e8 1e5 1e5 1e5"/></spring>')
    for i in range(n_passive):
        child = f"p{i}"
        parts.append(f'<link name="{child}"/>')
        x, y = rng.uniform(-0.1, 0.1, 2)
        parts.append(_joint(f"passive_{i}", parent, child, (x, y, 0.01), (0, 0, 1)))
        ann.append(f'<joint name="passive_{i}" passive="true"/>')
        names.append(f"passive_{i}")
        parent = child
    parts.append(f'<link name="tip"/><joint name="tip_joint" type="fixed"><parent link="{parent}"/><child link="tip"/><origin xyz="0.1 0 0"/></joint>')
    ann.append('<endpoint frame="tip"/></stiffpin>')
    return '<robot name="long_chain">' + "".join(parts) + "".join(ann) + "</robot>"


def _load_text(text: str, tmp: Path, name: str):
    path = tmp / f"{name}.urdf"
    path.write_text(text)  # scratch: a file in this run's temporary directory
    return stiffpin.load(path)


def _time(fn, repeat: int) -> float:
    """Best of ``repeat`` runs of fn() [s] (see :func:`_times`)."""
    return _times([fn], repeat)[0]


def _times(fns, repeat: int) -> list[float]:
    """Best of ``repeat`` runs of each fn() [s], after one untimed run of each (caches,
    allocator), with the garbage collector off (as timeit does). The runs take turns (one of
    each, ``repeat`` times over), so a burst of load on a shared machine falls on every one of
    the times a ratio is made of, not on one of them.
    """
    best = [math.inf] * len(fns)
    enabled = gc.isenabled()
    gc.disable()
    try:
        if repeat > 1:
            for fn in fns:
                fn()
        for _ in range(repeat):
            for k, fn in enumerate(fns):
                t = time.perf_counter()
                fn()
                best[k] = min(best[k], time.perf_counter() - t)
    finally:
        if enabled:
            gc.enable()
    return best


# -- what a user would write without stiffpin --------------------------------------------------


def plain_eq2(J_theta: np.ndarray, C_theta: np.ndarray, J_q: np.ndarray, redundant: bool = False) -> np.ndarray:
    """Eq. (2) for one configuration: the upper-left block of the bordered inverse. With
    redundant passive joints the bordered matrix is singular and a least-squares solve is what
    eq. (2) needs (its minimum-norm solution has the right wrench part)."""
    n_q = J_q.shape[1]
    B = np.zeros((6 + n_q, 6 + n_q))
    B[:6, :6] = J_theta @ C_theta @ J_theta.T
    B[:6, 6:] = J_q
    B[6:, :6] = J_q.T
    rhs = np.zeros((6 + n_q, 6))
    rhs[:6] = np.eye(6)
    if not redundant:
        return np.linalg.solve(B, rhs)[:6]
    return np.linalg.lstsq(B, rhs, rcond=None)[0][:6]


def plain_serial(robot, Q, redundant: bool = False) -> np.ndarray:
    chain = robot.chain()
    model, data, fid = chain.model, chain.model.createData(), chain.frame_id
    Qm = chain.space.from_user(Q)
    out = np.empty((len(Q), 6, 6))
    for i, q in enumerate(Qm):
        J = pin.computeFrameJacobian(model, data, q, fid, LWA)
        out[i] = plain_eq2(J[:, chain.theta_cols], chain.C_theta, J[:, chain.q_cols], redundant)
    return out


def plain_gough(robot, T) -> np.ndarray:
    """Per pose, per leg: Newton inverse kinematics with numpy, then eq. (2), then eq. (5)."""
    scale = np.array([robot.characteristic_length] * 3 + [1.0] * 3)
    legs = []
    for leg in robot.legs:
        ch = leg.chain
        legs.append((leg, ch, ch.model.createData(), pin.neutral(ch.model)))
    out = np.empty((len(T), 6, 6))
    for i, target in enumerate(T):
        K = np.zeros((6, 6))
        for leg, ch, data, q in legs:
            for _ in range(50):
                J = pin.computeFrameJacobian(ch.model, data, q, ch.frame_id, LWA)
                err = pose_error(target[None], data.oMf[ch.frame_id].homogeneous[None])[0] / scale
                if np.linalg.norm(err) < 1e-13:
                    break
                q[leg.ik_q] += np.linalg.solve(J[:, leg.ik_v] / scale[:, None], err)
            K += plain_eq2(J[:, ch.theta_cols], ch.C_theta, J[:, ch.q_cols])
        out[i] = K
    return out


# -- the floor ----------------------------------------------------------------------------------


def floor(chains, Qm_per_chain) -> None:
    """One frame Jacobian per chain per configuration, called from Python."""
    for ch, Qm in zip(chains, Qm_per_chain):
        model, data, fid = ch.model, ch.data, ch.frame_id
        for q in Qm:
            pin.computeFrameJacobian(model, data, q, fid, LWA)


def gough_poses(n: int, half_width: float = 0.08, height: float = 0.8, yaw: float = 0.1) -> np.ndarray:
    """A raster of platform poses (n, 6) over x, y in [-half_width, half_width] [m] at z = height
    [m], yaw sweeping over [-yaw, yaw] [rad] along the raster."""
    side = max(2, int(round(math.sqrt(n))))
    x, y = np.meshgrid(np.linspace(-half_width, half_width, side), np.linspace(-half_width, half_width, side), indexing="ij")
    P = np.zeros((side * side, 6))
    P[:, 0], P[:, 1], P[:, 2] = x.ravel(), y.ravel(), height
    P[:, 5] = np.linspace(-yaw, yaw, side * side)
    return P[:n]


# -- the cases ----------------------------------------------------------------------------------


class Case(NamedTuple):
    """One row of the table: what is timed, on how many configurations (a NamedTuple, not a
    dataclass: tests load this script without registering it in ``sys.modules``).

    ``kind`` is "serial", "parallel" or "long chain" (which targets the row enters); ``label``
    names it in the targets; ``chains``/``Qm`` are the floor's chains and model configurations.
    """

    name: str
    label: str
    kind: str
    robot: object
    batch_args: dict
    one_call: Callable[[], object]
    plain: Callable[[], object]
    chains: list
    Qm: list
    n: int
    n_one: int
    n_plain: int
    n_passive: int = 0


def check_agreement(robot, batch_args, single, label):
    """The batched result equals the one-at-a-time API to 1e-12 relative (else the run fails)."""
    K = robot.stiffness_many(**batch_args)
    worst = 0.0
    for i, Ki in single:
        worst = max(worst, float(np.abs(K[i] - Ki).max() / np.abs(Ki).max()))
    if worst > 1e-12:
        raise SystemExit(f"{label}: batched and one-at-a-time differ by {worst:.3g} relative")
    return worst


def check_plain(K: np.ndarray, K_plain: np.ndarray, label: str, rtol: float = 1e-8) -> float:
    """stiffpin's matrices (n, 6, 6) equal the plain eq. (2) (/ eq. (5)) ones to ``rtol``
    relative to each matrix's largest entry (else the run fails)."""
    worst = float(max(np.abs(K[i] - K_plain[i]).max() / np.abs(K_plain[i]).max() for i in range(len(K))))
    if not worst <= rtol:
        raise SystemExit(f"{label}: stiffpin and the plain eq. (2) differ by {worst:.3g} relative")
    return worst


def serial_case(name, label, robot, Q, n_one, n_plain, kind="serial", redundant=False, n_passive=0) -> Case:
    """A serial row, after checking batched == one at a time (1e-12) and == plain eq. (2) (1e-8)."""
    single = [(i, robot.stiffness(Q[i])) for i in range(0, len(Q), max(1, len(Q) // 20))]
    check_agreement(robot, {"Q": Q}, single, name)
    n_check = min(len(Q), 50)
    check_plain(robot.stiffness_many(Q[:n_check]), plain_serial(robot, Q[:n_check], redundant), name)
    chain = robot.chain()
    return Case(name, label, kind, robot, {"Q": Q}, lambda: [robot.stiffness(q) for q in Q[:n_one]],
                lambda: plain_serial(robot, Q[:n_plain], redundant), [chain], [chain.space.from_user(Q)],
                len(Q), min(n_one, len(Q)), min(n_plain, len(Q)), n_passive)


def gough_case(name, label, robot, P, n_one, n_plain) -> Case:
    """A platform row over poses P (IK included), after checking batched == one at a time (1e-12)
    and == the plain per-pose Newton IK + eq. (2) + eq. (5) (1e-8)."""
    single = [(i, robot.stiffness(pose=P[i])) for i in range(0, len(P), max(1, len(P) // 20))]
    check_agreement(robot, {"poses": P}, single, name)
    T = pose_matrices(P)
    n_check = min(len(P), 50)
    check_plain(robot.stiffness_many(poses=P[:n_check]), plain_gough(robot, T[:n_check]), name)
    Q_closed = robot.inverse_kinematics_many(P)[0]
    chains = [leg.chain for leg in robot.legs]
    return Case(name, label, "parallel", robot, {"poses": P}, lambda: [robot.stiffness(pose=p) for p in P[:n_one]],
                lambda: plain_gough(robot, T[:n_plain]), chains, [c.space.from_user(Q_closed) for c in chains],
                len(P), min(n_one, len(P)), min(n_plain, len(P)))


def build_cases(tmp: Path, sizes: dict, mechanisms: dict | None, seed: int | None) -> tuple[list[Case], list]:
    """Every row's case (fixed ones, then the random ones when ``mechanisms`` is given, then the
    long chains), checked; and the long chains' (robot, Q) for the formula-alone rows."""
    n_serial, n_gough, n_chain, n_one, n_plain = (sizes[k] for k in ("serial", "gough", "chain", "one", "plain"))
    rng = np.random.default_rng(0)
    cases = []
    arm = _load_text(arm_urdf(), tmp, "arm")
    cases.append(serial_case("serial arm (6 joints, 2 passive, 2 link springs)", "serial arm", arm,
                             rng.uniform(-2.5, 2.5, (n_serial, arm.nq)), n_one, n_plain))
    random_rng = np.random.default_rng([seed, 1]) if mechanisms else None
    if mechanisms:
        chain = _load_text(mechanisms["chain"], tmp, "random_chain")
        cases.append(serial_case(f"random chain (seed {seed}: 6R, 2 passive, 2 coupled springs)", "random chain", chain,
                                 random_rng.uniform(-2.5, 2.5, (n_serial, chain.nq)), n_one, n_plain))
    gough = stiffpin.load(ROOT / "models" / "gough_b.urdf")
    cases.append(gough_case("Gough case B over poses (IK included)", "Gough B", gough, gough_poses(n_gough), n_one, n_plain))
    if mechanisms:
        geometry = mechanisms["gough_geometry"]
        random_gough = _load_text(mechanisms["gough"], tmp, "random_gough")
        P = gough_poses(n_gough, half_width=0.2 * geometry["platform_radius"], height=geometry["height"])
        cases.append(gough_case(f"random Gough (seed {seed}: 6-UPS, leg springs in series)", "random Gough", random_gough, P, n_one, n_plain))
    long_chains = []
    for n_q in (5, 20, 50):
        robot = _load_text(long_chain_urdf(n_q), tmp, f"chain{n_q}")
        Q = rng.uniform(-1.0, 1.0, (n_chain, robot.nq))
        cases.append(serial_case(f"long chain, {n_q} passive joints", f"long chain {n_q}", robot, Q, n_one // 4, n_plain // 2,
                                 kind="long chain", redundant=True, n_passive=n_q))
        long_chains.append((robot, Q[:4096]))
    return cases, long_chains


def time_case(case: Case, repeat: int) -> dict:
    """Time per configuration [µs] of the four ways, and their ratios."""
    # Each target's pair in turns: batched with the floor, one at a time with the plain eq. (2).
    t_batched, t_floor = _times([lambda: case.robot.stiffness_many(**case.batch_args), lambda: floor(case.chains, case.Qm)], repeat)
    t_one, t_plain = _times([case.one_call, case.plain], repeat)
    t_batched, t_one, t_plain, t_floor = t_batched / case.n, t_one / case.n_one, t_plain / case.n_plain, t_floor / case.n
    row = {"case": case.name, "label": case.label, "kind": case.kind, "n": case.n, "n_passive": case.n_passive,
           "plain_us": 1e6 * t_plain, "one_us": 1e6 * t_one, "batched_us": 1e6 * t_batched, "floor_us": 1e6 * t_floor}
    row["batched_over_floor"] = row["batched_us"] / row["floor_us"]
    row["plain_over_batched"] = row["plain_us"] / row["batched_us"]
    row["one_over_batched"] = row["one_us"] / row["batched_us"]
    row["one_over_plain"] = row["one_us"] / row["plain_us"]
    return row


def formula_row(robot, Q, n_plain: int, repeat: int) -> dict:
    """The formula alone, Jacobians given: eq. (2) per configuration (least squares: the
    passive joints are redundant) against stiffpin's batched and single-configuration paths."""
    chain = robot.chain()
    J_theta, J_q = chain.jacobians(Q)
    model, data, fid = chain.model, chain.data, chain.frame_id
    J_full = np.stack([pin.computeFrameJacobian(model, data, q, fid, LWA) for q in chain.space.from_user(Q[:n_plain])])
    t_plain = _time(lambda: [plain_eq2(J_theta[i], chain.C_theta, J_q[i], redundant=True) for i in range(n_plain)], repeat) / n_plain
    t_one = _time(lambda: [chain.stiffness_from_jacobian(J) for J in J_full], repeat) / n_plain
    t_batched = _time(lambda: chain.stiffness_from_jacobians(J_theta, J_q), 2 * repeat) / len(Q)
    return {"n_q": J_q.shape[-1], "plain_us": 1e6 * t_plain, "one_us": 1e6 * t_one, "batched_us": 1e6 * t_batched}


# -- the targets ------------------------------------------------------------------------

SERIAL_OVER_FLOOR, PARALLEL_OVER_FLOOR, ONE_OVER_PLAIN, PER_PASSIVE_US = 2.0, 5.0, 1.0, 0.1


def _per_passive_joint(points) -> float | None:
    """Added cost [µs] per passive joint from the first to the last (passive joints, µs) point."""
    if len(points) < 2:
        return None
    (n0, t0), (n1, t1) = points[0], points[-1]
    return (t1 - t0) / (n1 - n0)


def target_values(rows: list[dict], formula: list[dict]) -> list[tuple[str, float, float, str]]:
    """The issue's targets from one run: (name, value, target, unit); met when value <= target."""
    serial = [r for r in rows if r["kind"] == "serial"]
    parallel = [r for r in rows if r["kind"] == "parallel"]
    out = [(f"serial batched / floor: {r['label']}", r["batched_over_floor"], SERIAL_OVER_FLOOR, "") for r in serial]
    out += [(f"parallel batched (IK included) / floor: {r['label']}", r["batched_over_floor"], PARALLEL_OVER_FLOOR, "") for r in parallel]
    out += [(f"one call / plain eq. (2): {r['label']}", r["one_over_plain"], ONE_OVER_PLAIN, "") for r in serial]
    long_rows = [(r["n_passive"], r["batched_us"]) for r in rows if r["kind"] == "long chain"]
    per_joint = _per_passive_joint(long_rows)
    if per_joint is not None:
        name = f"long chains {long_rows[0][0]}->{long_rows[-1][0]}: added batched µs per passive joint (Jacobians included)"
        out.append((name, per_joint, PER_PASSIVE_US, "µs"))
    per_joint = _per_passive_joint([(f["n_q"], f["batched_us"]) for f in formula])
    if per_joint is not None:
        out.append((f"long chains {formula[0]['n_q']}->{formula[-1]['n_q']}: added batched µs per passive joint (formula alone)", per_joint, PER_PASSIVE_US, "µs"))
    return out


# -- over several runs --------------------------------------------------------------------------

RATIOS = ("batched_over_floor", "plain_over_batched", "one_over_batched", "one_over_plain")


def _summary(values) -> tuple[float, float, float]:
    return float(np.median(values)), float(np.min(values)), float(np.max(values))


def summarize(runs: list[dict]) -> dict:
    """Medians over the runs of every time and ratio; the spread (min, max) of every ratio and
    target; a target is ``met`` when its median is at or under it, ``met_every_run`` when its
    largest value is."""

    def merged(key, extra=()):
        out = []
        for parts in zip(*(run[key] for run in runs)):
            row = dict(parts[0])
            for field, value in parts[0].items():
                if isinstance(value, float):
                    med, lo, hi = _summary([p[field] for p in parts])
                    row[field] = med
                    if field in extra:
                        row[f"{field}_min"], row[f"{field}_max"] = lo, hi
            out.append(row)
        return out

    targets = []
    for parts in zip(*(run["targets"] for run in runs)):
        name, _, target, unit = parts[0]
        med, lo, hi = _summary([p[1] for p in parts])
        targets.append({"name": name, "unit": unit, "value_median": med, "value_min": lo, "value_max": hi, "target": target,
                        "met": bool(med <= target), "met_every_run": bool(hi <= target)})
    return {"rows": merged("rows", RATIOS), "formula": merged("formula", ("plain_us", "one_us", "batched_us")), "targets": targets}


# -- the map and memory -------------------------------------------------------------------------


def memory_row(n: int) -> dict:
    """Peak memory of ``stiffness_many(poses)`` for n Gough poses, in a fresh process."""
    code = (
        f"import resource, sys; sys.path.insert(0, {str(ROOT)!r}); import stiffpin; "
        f"from scripts.bench import gough_poses; r = stiffpin.load({str(ROOT / 'models' / 'gough_b.urdf')!r}); P = gough_poses({n}); "
        "before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss; K = r.stiffness_many(poses=P); "
        "peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss; "
        "print(before, peak, K.nbytes)"
    )
    t = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT).stdout.split()
    before, peak, result_bytes = (int(v) for v in out)
    return {"n": n, "seconds": time.perf_counter() - t, "peak_mib": peak / 1024, "before_mib": before / 1024, "result_mib": result_bytes / 2**20}


#: The issue's map target: 10⁶ poses (a 1000 x 1000 raster) in under 30 s wall with --jobs 2.
MAP_WALL_TARGET_S, MAP_TARGET_POINTS = 30.0, 10**6
# A fresh interpreter runs the CLI as its child and reports RUSAGE_CHILDREN: the peak RSS of the
# largest process of the CLI's tree (the CLI and its workers), not of anything this script ran.
_MAP_WRAPPER = (
    "import json, resource, subprocess, sys, time; t = time.perf_counter(); "
    "out = subprocess.run(sys.argv[1:], capture_output=True, text=True); wall = time.perf_counter() - t; "
    "print(json.dumps({'wall': wall, 'rc': out.returncode, 'maxrss_kib': resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, "
    "'stdout': out.stdout, 'stderr': out.stderr[-2000:]}))"
)
_CLI = "import sys; from stiffpin.cli import main; sys.exit(main(sys.argv[1:]))"


def map_row(side: int, jobs: int = 2, compress: bool = False) -> dict:
    """``stiffpin map`` of a side x side raster of Gough B poses (x, y in ±0.1 m at z = 0.8 m)
    with ``--jobs`` and ``--out FILE.npz`` (``--compress`` too if asked), as a user runs it, in a
    subprocess: its wall time [s] (interpreter start, imports and the file included), the map's
    own time from its summary [s], the peak RSS of the largest process of its tree [MiB] and the
    file's size [MB]."""
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "map.npz"
        cli = [sys.executable, "-c", _CLI, "map", str(ROOT / "models" / "gough_b.urdf"), "--grid", f"x=-0.1:0.1:{side}",
               "--grid", f"y=-0.1:0.1:{side}", "--fixed", "z=0.8", "--jobs", str(jobs), "--out", str(out), *(["--compress"] if compress else [])]
        env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
        done = subprocess.run([sys.executable, "-c", _MAP_WRAPPER, *cli], capture_output=True, text=True, check=True, cwd=ROOT, env=env)
        report = json.loads(done.stdout)
        if report["rc"] != 0:
            raise SystemExit(f"stiffpin map {side} x {side} failed (exit {report['rc']}): {report['stderr'].strip()}")
        file_mb = out.stat().st_size / 1e6
    found = re.search(r"points in ([0-9.]+) s", report["stdout"])
    return {"side": side, "points": side * side, "jobs": jobs, "compress": compress, "wall_s": report["wall"], "map_s": float(found.group(1)) if found else None,
            "peak_rss_mib": report["maxrss_kib"] / 1024, "file_mb": file_mb, "load_average": os.getloadavg()[0],
            "target_wall_s": MAP_WALL_TARGET_S if side * side >= MAP_TARGET_POINTS else None,
            "met": report["wall"] < MAP_WALL_TARGET_S if side * side >= MAP_TARGET_POINTS else None}


#: Issue 29's target: a loaded equilibrium (batched) at most this many times the unloaded batched stiffness.
LOADED_RATIO_TARGET = 10.0


def loaded_row(name: str, n: int, repeat: int) -> dict:
    """``equilibrium_many`` against ``stiffness_many`` on the same configurations [µs per
    configuration, best of ``repeat``]: the UR5 (q about the planning example's first point, its
    weight and a cutting wrench) or Gough B (poses in ±5 cm at z = 0.8 m, 10 kN down)."""
    rng = np.random.default_rng(29)
    if name == "ur5":
        robot = stiffpin.load(ROOT / "models" / "ur5.stiffpin.xml")
        Q = np.array([-0.64, -1.48, 1.96, -2.05, -1.57, -2.21]) + 0.2 * rng.standard_normal((n, 6))
        unloaded, loaded = (lambda: robot.stiffness_many(Q)), (lambda: robot.equilibrium_many(Q, wrench=[0, -20, 50, 0, 0, 0], gravity=True))
    else:
        robot = stiffpin.load(ROOT / "models" / "gough_b.urdf")
        P = np.zeros((n, 6))
        P[:, :2] = rng.uniform(-0.05, 0.05, (n, 2))
        P[:, 2] = 0.8
        unloaded, loaded = (lambda: robot.stiffness_many(poses=P)), (lambda: robot.equilibrium_many(poses=P, wrench=[0, 0, -1e4, 0, 0, 0]))
    unloaded()  # compiled kernels and caches warm, whatever repeat
    t_unloaded, t_loaded = (t / n for t in _times([unloaded, loaded], repeat))
    ratio = t_loaded / t_unloaded
    return {"case": name, "n": n, "unloaded_us": 1e6 * t_unloaded, "loaded_us": 1e6 * t_loaded, "ratio": ratio,
            "target": LOADED_RATIO_TARGET, "met": ratio <= LOADED_RATIO_TARGET}


def map_memory_per_point(maps: list[dict]) -> float | None:
    """Growth of the peak RSS per map point [bytes] from the smallest to the largest map (flat: ~0)."""
    maps = [m for m in maps if not m["compress"]]
    if len(maps) < 2:
        return None
    small, large = min(maps, key=lambda m: m["points"]), max(maps, key=lambda m: m["points"])
    return (large["peak_rss_mib"] - small["peak_rss_mib"]) * 2**20 / (large["points"] - small["points"])


# -- the report ---------------------------------------------------------------------------------


def _spread(row: dict, key: str, digits: int = 2) -> str:
    value = f"{row[key]:.{digits}f}"
    if f"{key}_min" in row and row[f"{key}_min"] != row[f"{key}_max"]:
        value += f" [{row[f'{key}_min']:.{digits}f}-{row[f'{key}_max']:.{digits}f}]"
    return value


def print_report(result: dict, quick: bool, loaded_only: bool = False) -> None:
    """The tables: rows, long chains' formula alone, targets, memory and map (``loaded_only``: the loaded rows alone)."""
    if loaded_only:
        _print_loaded(result)
        return
    runs = result["runs"]
    print(f"stiffpin benchmark on {platform.node()}: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}, "
          f"NumPy {np.__version__}, Pinocchio {pin.__version__}, OPENBLAS_NUM_THREADS={result['machine']['openblas_num_threads']}{' (quick)' if quick else ''}")
    if result["seed"] is not None:
        m = result["mechanisms"]
        g = m["gough_geometry"]
        print(f"random mechanisms of seed {result['seed']} (redrawn: chain {m['redraws']['chain']}, Gough {m['redraws']['gough']}): "
              f"Gough base radius {g['base_radius']:.3f} m, platform radius {g['platform_radius']:.3f} m, height {g['height']:.3f} m")
    print(f"time per configuration [µs], median over {runs} run{'s' if runs > 1 else ''}; ratios of times, median [min-max]")
    head = f"{'case':<58}{'plain eq.2':>11}{'one':>9}{'batched':>9}{'floor':>8}  {'batch/floor':<18}{'one/plain':<18}{'plain/batch':<18}{'one/batch':<18}"
    print(head)
    print("-" * len(head))
    for r in result["rows"]:
        print(f"{r['case']:<58}{r['plain_us']:>11.1f}{r['one_us']:>9.1f}{r['batched_us']:>9.2f}{r['floor_us']:>8.2f}  "
              f"{_spread(r, 'batched_over_floor'):<18}{_spread(r, 'one_over_plain'):<18}{_spread(r, 'plain_over_batched', 1):<18}{_spread(r, 'one_over_batched', 1):<18}")
    formula = result["formula"]
    print()
    print("long chains, the formula alone (Jacobians given) [µs per configuration, median]")
    head = f"{'passive joints':<16}{'eq. (2)':>9}{'one':>8}{'batched':>9}{'eq.2/one':>10}{'eq.2/batched':>14}"
    print(head)
    print("-" * len(head))
    for f in formula:
        print(f"{f['n_q']:<16}{f['plain_us']:>9.1f}{f['one_us']:>8.1f}{f['batched_us']:>9.2f}{f['plain_us'] / f['one_us']:>10.1f}{f['plain_us'] / f['batched_us']:>14.1f}")
    if len(formula) > 1:
        first, last = formula[0], formula[-1]
        added = last["n_q"] - first["n_q"]
        print(f"added cost per passive joint, {first['n_q']} -> {last['n_q']}: eq. (2) {(last['plain_us'] - first['plain_us']) / added:.2f} µs, "
              f"stiffpin one {(last['one_us'] - first['one_us']) / added:.2f} µs, batched {(last['batched_us'] - first['batched_us']) / added:.3f} µs")
    print()
    print(f"the issue's targets (median [min-max] over {runs} run{'s' if runs > 1 else ''}; met: the median at or under, 'every run': the largest too)")
    head = f"{'target':<92}{'value':<26}{'target':>9}  met"
    print(head)
    print("-" * len(head))
    for t in result["targets"]:
        digits = 3 if t["unit"] else 2
        value = f"{t['value_median']:.{digits}f} [{t['value_min']:.{digits}f}-{t['value_max']:.{digits}f}]{' ' + t['unit'] if t['unit'] else ''}"
        met = "yes, every run" if t["met_every_run"] else ("yes (median)" if t["met"] else "no")
        print(f"{t['name']:<92}{value:<26}{'<= ' + format(t['target'], 'g'):>9}  {met}")
    for m in result["memory"]:
        print(f"memory: {m['n']} Gough poses: peak {m['peak_mib']:.0f} MiB (at start {m['before_mib']:.0f} MiB, result array {m['result_mib']:.0f} MiB), {m['seconds']:.1f} s")
    for m in result["map"]:
        own = f", map {m['map_s']:.1f} s" if m["map_s"] is not None else ""
        target = "" if m["met"] is None else f" (target < {m['target_wall_s']:g} s: {'met' if m['met'] else 'not met'})"
        out = "--out FILE.npz --compress" if m["compress"] else "--out FILE.npz"
        print(f"stiffpin map of {m['side']} x {m['side']} Gough B poses, --jobs {m['jobs']} {out}: wall {m['wall_s']:.1f} s{own}{target}, "
              f"peak RSS of its largest process {m['peak_rss_mib']:.0f} MiB, file {m['file_mb']:.0f} MB, load average {m['load_average']:.1f} after")
    if result["map_bytes_per_point"] is not None:
        print(f"map memory growth: {result['map_bytes_per_point']:.0f} bytes per point (flat in N: about 0)")
    _print_loaded(result)


def _print_loaded(result: dict) -> None:
    for r in result.get("loaded", []):
        what = ("map --loaded", "the map unloaded", "points", "point") if r.get("map") else ("equilibrium_many", "stiffness_many", "configurations", "configuration")
        print(f"loaded {r['case']} ({r['n']} {what[2]}): {what[0]} {r['loaded_us']:.0f} µs, {what[1]} {r['unloaded_us']:.2f} µs "
              f"per {what[3]}: ratio {r['ratio']:.1f} (target <= {r['target']:g}: {'met' if r['met'] else 'not met'})")


def loaded_map_row(name: str, steps: int, repeat: int) -> dict:
    """``stiffness_map(loaded=True)`` against the same map unloaded [µs per point, best of
    ``repeat``], a steps x steps grid: the UR5 over shoulder and elbow under its weight and the
    cutting wrench, Gough B over x, y in ±5 cm at z = 0.8 m under 10 kN down (``map --loaded``;
    the unloaded map's inverse kinematics, warm along the grid, is in both)."""
    from stiffpin.maps import stiffness_map

    if name == "ur5":
        robot = stiffpin.load(ROOT / "models" / "ur5.stiffpin.xml")
        grid = {"shoulder_lift_joint": np.linspace(-1.2, -0.4, steps), "elbow_joint": np.linspace(0.6, 1.4, steps)}
        kwargs = {"fixed": {"wrist_1_joint": -1.2}, "wrench": [0, -20, 50, 0, 0, 0]}
        gravity = True
    else:
        robot = stiffpin.load(ROOT / "models" / "gough_b.urdf")
        grid = {"x": np.linspace(-0.05, 0.05, steps), "y": np.linspace(-0.05, 0.05, steps)}
        kwargs = {"fixed": {"z": 0.8}, "wrench": [0, 0, -1e4, 0, 0, 0]}
        gravity = False
    unloaded, loaded = (lambda: stiffness_map(robot, grid, **kwargs)), (lambda: stiffness_map(robot, grid, **kwargs, loaded=True, gravity=gravity))
    loaded()  # compiled kernels and caches warm, whatever repeat
    n = steps * steps
    t_unloaded, t_loaded = (t / n for t in _times([unloaded, loaded], repeat))
    ratio = t_loaded / t_unloaded
    return {"case": f"{name} map", "n": n, "unloaded_us": 1e6 * t_unloaded, "loaded_us": 1e6 * t_loaded, "ratio": ratio,
            "target": LOADED_RATIO_TARGET, "met": ratio <= LOADED_RATIO_TARGET, "map": True}


def loaded_rows(quick: bool, repeat: int) -> list[dict]:
    """The --loaded rows: the UR5 and Gough B, batched equilibria (:func:`loaded_row`) and maps
    (:func:`loaded_map_row`)."""
    return [loaded_row("ur5", 10 if quick else 100, repeat), loaded_row("gough_b", 3 if quick else 20, repeat),
            loaded_map_row("ur5", 3 if quick else 20, repeat), loaded_map_row("gough_b", 3 if quick else 20, repeat)]


def loaded_only(args, runs: int, repeat: int) -> int:
    """``--loaded-only``: the loaded rows ``runs`` times (each best of ``repeat``), nothing else."""
    per_run = [loaded_rows(args.quick, repeat) for _ in range(runs)]
    result = {"runs": runs, "quick": args.quick, "loaded": per_run[-1], "loaded_per_run": per_run, "load_average": os.getloadavg()[0]}
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"stiffpin loaded benchmark on {platform.node()}: {os.cpu_count()} CPUs, OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}, "
          f"{runs} run{'s' if runs > 1 else ''} (each best of {repeat}), load average {result['load_average']:.2f} after")
    for rows in per_run:
        print_report({"loaded": rows}, args.quick, loaded_only=True)
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__.split("\n\n", 1)[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="small sizes, one run: checks every row is produced")
    parser.add_argument("--random", type=int, metavar="SEED", help="also draw a random chain and a random Stewart-Gough platform from SEED")
    parser.add_argument("--runs", type=int, metavar="K", help="repeat the whole timing K times in this process (default 3, 1 with --quick)")
    parser.add_argument("--map", type=int, nargs="*", metavar="SIDE", help="time `stiffpin map --jobs 2 --out FILE.npz` of SIDE x SIDE Gough B poses (default 250 1000)")
    parser.add_argument("--map-compress", action="store_true", help="with --map: also time each map with --compress")
    parser.add_argument("--memory", type=int, nargs="*", metavar="N", help="measure peak memory for these Gough batch sizes (default 10000 100000 1000000)")
    parser.add_argument("--loaded", action="store_true", help="time equilibrium_many against stiffness_many (UR5, Gough B) and print the ratio")
    parser.add_argument("--loaded-only", action="store_true", help="--loaded without the default rows (and without --map, --memory)")
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    args = parser.parse_args(argv)
    runs = args.runs if args.runs is not None else (1 if args.quick else 3)
    if runs < 1:
        parser.error(f"--runs takes a positive number, got {runs}")
    if args.quick:
        sizes = {"serial": 200, "gough": 100, "chain": 50, "one": 50, "plain": 30}
    else:
        sizes = {"serial": 20000, "gough": 10000, "chain": 5000, "one": 2000, "plain": 1000}
    repeat = 1 if args.quick else 5
    if args.loaded_only:
        return loaded_only(args, runs, repeat)
    mechanisms = random_mechanisms(args.random) if args.random is not None else None
    per_run = []
    with tempfile.TemporaryDirectory() as tmp:
        cases, long_chains = build_cases(Path(tmp), sizes, mechanisms, args.random)
        for _ in range(runs):
            rows = [time_case(case, repeat) for case in cases]
            formula = [formula_row(robot, Q, sizes["plain"] // 2, repeat) for robot, Q in long_chains]
            per_run.append({"rows": rows, "formula": formula, "targets": target_values(rows, formula)})
    result = {"runs": runs, "quick": args.quick, "seed": args.random,
              "machine": {"node": platform.node(), "processor": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
                          "python": platform.python_version(), "numpy": np.__version__, "pinocchio": pin.__version__,
                          "openblas_num_threads": os.environ.get("OPENBLAS_NUM_THREADS", "unset")}}
    if mechanisms is not None:
        result["mechanisms"] = {"redraws": mechanisms["redraws"], "gough_geometry": mechanisms["gough_geometry"]}
    result.update(summarize(per_run))
    result["per_run"] = [{"rows": r["rows"], "formula": r["formula"]} for r in per_run]
    result["memory"] = [memory_row(n) for n in (args.memory or (10000, 100000, 1000000))] if args.memory is not None else []
    kinds = (False, True) if args.map_compress else (False,)
    result["map"] = [map_row(side, compress=c) for side in (args.map or (250, 1000)) for c in kinds] if args.map is not None else []
    result["map_bytes_per_point"] = map_memory_per_point(result["map"])
    if args.loaded:
        result["loaded"] = loaded_rows(args.quick, repeat)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print_report(result, args.quick)
    return 0


if __name__ == "__main__":
    sys.exit(main())
