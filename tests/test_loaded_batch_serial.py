"""Batched equilibria of serial robots (``Robot.equilibrium_many``): the compiled lanes
(stiffpin.kernels.loaded.equilibria) and the loading path they hand back to give, per
configuration, what ``Robot.equilibrium`` gives; on both backends.

The oracle of each row is the single equilibrium (its loading path, tested against closed forms,
an energy minimization and finite differences in tests/test_loaded_*.py); the NumPy backend
shares no compiled code with the lanes (Pinocchio's frame Jacobian, kinematic Hessian and log
maps, NumPy's factorizations).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import stiffpin
from stiffpin.exceptions import EquilibriumError
from stiffpin.loaded import solve
from stiffpin.loaded.serial import potential

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"
ARRAYS = ("placements", "deflections", "tangent_stiffness", "configurations", "tangent_compliance")


def _configurations(robot, n, seed, spread=0.25):
    rng = np.random.default_rng(seed)
    lo, hi = np.maximum(robot.model.lowerPositionLimit, -2.5), np.minimum(robot.model.upperPositionLimit, 2.5)
    centre = 0.5 * (lo + hi)
    return centre + spread * (hi - lo) * (rng.random((n, robot.nq)) - 0.5)


def _assert_rows_are_the_singles(robot, Q, batch, rtol=1e-9, **load):
    for i, q in enumerate(Q):
        try:
            one = robot.equilibrium(q, **load)
        except EquilibriumError:
            assert np.all(np.isnan(batch.placements[i])) and not batch.stable[i] and not batch.within_limits[i]
            continue
        expected = {"placements": one.placement, "deflections": one.deflection, "tangent_stiffness": one.tangent_stiffness,
                    "configurations": one.configuration,
                    "tangent_compliance": np.full((6, 6), np.nan) if one.tangent_compliance is None else one.tangent_compliance}
        for name in ARRAYS:
            got, want = getattr(batch, name)[i], expected[name]
            assert np.array_equal(np.isnan(got), np.isnan(want)), (name, i)
            scale = max(np.nanmax(np.abs(want)), 1e-300) if np.any(np.isfinite(want)) else 1.0
            assert np.nanmax(np.abs(got - want), initial=0.0) <= rtol * scale, (name, i, np.nanmax(np.abs(got - want)) / scale)
        assert batch.stable[i] == one.stable
        assert batch.within_limits[i] == (not one.limit_violations)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
@pytest.mark.parametrize(("name", "load"), [
    ("ur5.stiffpin.xml", {"wrench": [0, -20, 50, 0, 0, 0], "gravity": True}),
    ("panda.stiffpin.xml", {"wrench": [30, 0, -40, 2, -1, 3], "gravity": True}),
    ("planar_arm.urdf", {"wrench": [-300, 200, 0, 0, 0, 0]}),
])
def test_batch_rows_are_the_single_equilibria(name, load, backend):
    """Arms with joint and link springs (UR5, Panda: the lanes take them) and a planar arm with
    rigid twists (handed back: the loading path decides), with gravity and moments in the load."""
    robot = stiffpin.load(MODELS / name, backend=backend)
    Q = _configurations(robot, 6, 5)
    batch = robot.equilibrium_many(Q, **load)
    _assert_rows_are_the_singles(robot, Q, batch, **load)


def test_the_lanes_take_the_arms_and_agree_with_the_reference_backend():
    """The UR5's and the Panda's rows are all done in the lanes (none handed back), and the compiled
    batch equals the NumPy backend's to 1e-9 (the reference's Pinocchio log maps lose ~1e-8 of a
    link spring's moment at some angles: test_loaded_potential)."""
    for name in ("ur5.stiffpin.xml", "panda.stiffpin.xml"):
        robot = stiffpin.load(MODELS / name)
        pot = potential(robot.chain())
        Q = _configurations(robot, 20, 7)
        QM = robot.chain().space.from_user(Q)
        W = np.broadcast_to([10.0, -30.0, 40.0, 1.0, 0.5, -2.0], (20, 6)).copy()
        done = solve.lane_equilibria(pot, QM, W, 1.0)[0]
        assert done.all()
        compiled = robot.equilibrium_many(Q, wrench=W, gravity=True)
        reference = stiffpin.load(MODELS / name, backend="numpy").equilibrium_many(Q, wrench=W, gravity=True)
        for what in ARRAYS:
            a, b = getattr(compiled, what), getattr(reference, what)
            assert np.nanmax(np.abs(a - b)) <= 1e-9 * np.nanmax(np.abs(b)), what
        assert np.array_equal(compiled.stable, reference.stable) and np.array_equal(compiled.within_limits, reference.within_limits)


def test_rows_the_lanes_hand_back_follow_the_loading_path():
    """A load the whole way in one step would overshoot (the corrector's first step exceeds its
    bound): the row goes back to the loading path, which takes smaller steps; a load beyond the
    one the path resolves has no equilibrium: NaN with on_failure='nan', EquilibriumError with 'raise'."""
    robot = stiffpin.load(MODELS / "ur5.stiffpin.xml")
    Q = _configurations(robot, 3, 9)
    q = Q[0]
    down = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
    heavy = 3e5 * down  # stable, nine steps along the path: the linear answer turns a joint by ~1 rad
    too_heavy = 1e13 * down  # beyond what the path resolves (stable up to ~0.08 times it, then round-off)
    pot = potential(robot.chain())
    QM = robot.chain().space.from_user(Q[:1])
    assert not solve.lane_equilibria(pot, QM, heavy[None], 0.0)[0][0]  # handed back
    W = np.array([heavy, too_heavy, [0, 10, -20, 0, 0, 0]])
    batch = robot.equilibrium_many(np.array([q, q, Q[2]]), wrench=W, on_failure="nan")
    for i, w in enumerate(W):
        _assert_rows_are_the_singles(robot, np.array([[q, q, Q[2]][i]]), type(batch)(*(getattr(batch, f)[i : i + 1] for f in (
            "placements", "deflections", "tangent_stiffness", "stable", "configurations", "tangent_compliance", "within_limits"))), wrench=w)
    assert np.all(np.isnan(batch.placements[1])) and not batch.stable[1]
    with pytest.raises(EquilibriumError):
        robot.equilibrium_many(np.array([q, q]), wrench=W[:2])


def test_batch_at_a_tool_point_and_from_poses():
    """Loaded x tool point and poses in the batch: each row is the single equilibrium with the same
    tcp (the wrench at the tool point, the tool's placement and stiffness)."""
    robot = stiffpin.load(MODELS / "ur5.stiffpin.xml")
    Q = _configurations(robot, 4, 13)
    tcp = [0.0, 0.0, 0.12, 0.0, 0.0, 0.3]
    load = {"wrench": [5, -10, 30, 0.5, 0, 0], "gravity": True, "tcp": tcp}
    batch = robot.equilibrium_many(Q, **load)
    _assert_rows_are_the_singles(robot, Q, batch, **load)
    poses = robot.frame_placements(Q)
    from_poses = robot.equilibrium_many(poses=poses, wrench=load["wrench"], gravity=True, reference=Q[0])  # the URDF's zero is singular
    for i, T in enumerate(poses):
        one = robot.equilibrium(pose=T, wrench=load["wrench"], gravity=True, reference=Q[0])
        assert np.abs(from_poses.placements[i] - one.placement).max() < 1e-12
        assert np.abs(from_poses.tangent_stiffness[i] - one.tangent_stiffness).max() <= 1e-9 * np.abs(one.tangent_stiffness).max()
