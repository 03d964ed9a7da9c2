"""Batched loaded equilibria of parallel robots (stiffpin.loaded.parallel.equilibrium_batch).

The batch computes only what an EquilibriumBatch holds and shares the platform's and the legs'
Newton with the single ``equilibrium``: each item must be that equilibrium, to 1e-10 of each
quantity's size, including items that fail (NaN, not stable, not within limits). The legs' pinned
solves reuse their last evaluation and a held rank decision: checked here against a fresh solve
and against the rank decided from the columns.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import stiffpin
from stiffpin.loaded import parallel, serial, solve

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "models"
RTOL = 1e-10


def one_at_a_time(robot, items, W, **kwargs):
    """Each item's :class:`LoadedResult`, None where it fails."""
    out = []
    for item, w in zip(items, W):
        try:
            out.append(robot.equilibrium(**item, wrench=w, **kwargs))
        except stiffpin.StiffpinError:
            out.append(None)
    return out


def assert_batch_is_each_equilibrium(batch, results, nq):
    """Every field of the batch against the single results, to RTOL of the field's size."""
    reference = serial.EquilibriumBatch.of(results, nq)
    for name in ("placements", "deflections", "tangent_stiffness", "configurations", "tangent_compliance"):
        got, want = getattr(batch, name), getattr(reference, name)
        assert got.shape == want.shape, name
        assert np.array_equal(np.isnan(got), np.isnan(want)), name
        for g, w in zip(got, want):  # each item against its own size (a NaN item is checked above)
            ok = ~np.isnan(w)
            if ok.any():
                scale = np.abs(w[ok]).max()
                assert np.abs(g[ok] - w[ok]).max() <= RTOL * scale, name
    np.testing.assert_array_equal(batch.stable, reference.stable)
    np.testing.assert_array_equal(batch.within_limits, reference.within_limits)


def test_gough_b_batch_is_each_equilibrium_also_where_one_fails():
    """Three reachable poses (one with gravity-free 10 kN, one tilted and twisted), one unreachable
    pose and one past the path's limit (60 times the load that buckles near 38.8): the last two are
    NaN, not stable and not within limits; the others are the single equilibria."""
    robot = stiffpin.load(MODELS / "gough_b.urdf")
    poses = np.array([[0.0, 0.0, 0.8, 0, 0, 0], [0.03, -0.02, 0.8, 0.05, -0.03, 0.1], [3.0, 0, 0.8, 0, 0, 0],
                      [-0.04, 0.01, 0.82, 0, 0.04, 0], [0.01, 0.0, 0.8, 0, 0, 0]])
    W = np.array([[0, 0, -1e4, 0, 0, 0], [2e3, -1e3, -3e4, 300, -200, 100], [0, 0, -1e4, 0, 0, 0],
                  [500, 800, -2e4, 0, 0, -50], [0, 0, -6e5, 0, 0, 0]])
    items = [{"pose": p} for p in poses]
    results = one_at_a_time(robot, items, W)
    assert [r is None for r in results] == [False, False, True, False, True]
    batch = robot.equilibrium_many(poses=poses, wrench=W, on_failure="nan")
    assert_batch_is_each_equilibrium(batch, results, robot.nq)
    assert batch.stable.tolist() == [True, True, False, True, False]
    with pytest.raises(stiffpin.StiffpinError):
        robot.equilibrium_many(poses=poses[[0, 4]], wrench=W[[0, 4]])


def test_gough_b_batch_at_a_tool_point_with_gravity_is_each_equilibrium():
    robot = stiffpin.load(MODELS / "gough_b.urdf")
    poses = np.array([[0.02, 0.01, 0.8, 0, 0, 0.05], [-0.03, 0.02, 0.78, 0.02, 0, 0]])
    W = np.array([[1e3, 0, -1e4, 0, 50, 0], [0, -2e3, -5e3, 20, 0, 0]])
    tcp = [0.05, -0.02, 0.12]
    results = one_at_a_time(robot, [{"pose": p} for p in poses], W, gravity=True, tcp=tcp)
    batch = robot.equilibrium_many(poses=poses, wrench=W, gravity=True, tcp=tcp)
    assert_batch_is_each_equilibrium(batch, results, robot.nq)


def test_planar_3rpr_batch_of_closed_configurations_is_each_equilibrium():
    """The 3-RPR (its out-of-plane twists rigid in the legs' springs) given closed q, one of them
    loaded past its path's end."""
    robot = stiffpin.load(MODELS / "planar_3rpr.urdf")
    poses = np.array([[0.02, -0.01, 0, 0, 0, 0.1], [0.0, 0.02, 0, 0, 0, -0.05], [-0.01, 0.0, 0, 0, 0, 0.0]])
    Q = robot.inverse_kinematics_many(poses)[0]
    W = np.array([[2000.0, -1000.0, 0, 0, 0, 30.0], [0.0, 500.0, 0, 0, 0, -10.0], [2e6, -1e6, 0, 0, 0, 3e4]])
    results = one_at_a_time(robot, [{"q": q} for q in Q], W)
    assert results[2] is None and results[0] is not None and results[1] is not None
    batch = robot.equilibrium_many(Q, wrench=W, on_failure="nan")
    assert_batch_is_each_equilibrium(batch, results, robot.nq)


def test_zoo_tripod_with_passive_joints_batch_is_each_equilibrium(tmp_path):
    """models/zoo/beam_tripod (a 3-RPS: passive revolute and spherical joints, tube legs) pressed
    down and sideways; one item 20 times past its limit point fails."""
    from models.zoo import beam_tripod

    path = tmp_path / "tripod.urdf"
    path.write_text(beam_tripod.build())
    robot = stiffpin.load(path)
    poses = np.array([beam_tripod.reachable_pose(0.40, 0.0, 0.0), beam_tripod.reachable_pose(0.41, 0.03, -0.02),
                      beam_tripod.reachable_pose(0.39, -0.02, 0.04)])
    W = np.array([[0, 0, -1e3, 0, 0, 0], [200, -100, -500, 5, 0, 0], [0, 0, -2e4 * 1e3, 0, 0, 0]])
    results = one_at_a_time(robot, [{"pose": p} for p in poses], W)
    assert results[2] is None and results[0] is not None and results[1] is not None
    batch = robot.equilibrium_many(poses=poses, wrench=W, on_failure="nan")
    assert_batch_is_each_equilibrium(batch, results, robot.nq)


def test_a_parallel_robot_with_a_rigid_leg_batch_is_each_equilibrium():
    """models/zoo/rigid_leg: a leg with rigid twists carries their load as reactions (the
    platform Newton's bordered system), in the batch as in the single equilibrium."""
    from models.zoo import path, rigid_leg

    robot = stiffpin.load(path("rigid_leg"))
    poses = rigid_leg.samples(np.random.default_rng(3), 2)["poses"]
    W = np.array([[200.0, -100.0, 30.0, 2.0, -1.0, 5.0], [-50.0, 80.0, -20.0, 0.0, 3.0, -2.0]])
    results = one_at_a_time(robot, [{"pose": p} for p in poses], W)
    assert all(r is not None for r in results)
    batch = robot.equilibrium_many(poses=poses, wrench=W)
    assert_batch_is_each_equilibrium(batch, results, robot.nq)


# -- the legs' pinned solves: what they reuse ------------------------------------------------------


def _gough_leg(pose=(0.01, 0.02, 0.8, 0, 0, 0)):
    robot = stiffpin.load(MODELS / "gough_b.urdf")
    qv = robot.inverse_kinematics(np.array(pose))
    leg = robot.legs[0]
    pot = serial.potential(leg.chain)
    rest = leg.chain.space.from_user(qv[None])[0]
    start = parallel.start_state([serial.potential(g.chain) for g in robot.legs], [g.chain.space.from_user(qv[None])[0] for g in robot.legs])
    return pot, rest, start.T


def test_a_pinned_solve_from_its_own_equilibrium_returns_it_without_evaluating(monkeypatch):
    pot, rest, T = _gough_leg()
    solved = solve.pinned_equilibrium(pot, rest, T, 0.0, solve.State(rest.copy(), np.zeros(6)))
    assert solved.evaluation is not None and np.array_equal(solved.target, T)
    calls = []
    monkeypatch.setattr(pot, "evaluate", lambda *a, **k: calls.append(a) or type(pot).evaluate(pot, *a, **k))
    assert solve.pinned_equilibrium(pot, rest, T, 0.0, solved) is solved
    assert not calls
    # under another gravity the evaluation does not hold: a fresh solve
    again = solve.pinned_equilibrium(pot, rest, T, 1.0, solved)
    assert again is not solved and calls


def test_a_warm_pinned_solve_is_the_cold_one_and_its_analysis_reuses_the_evaluation():
    """The leg pinned 2 mm and 5 mrad away, from its equilibrium (evaluation reused, rank held)
    and from its rest (fresh): the same state to round-off, the same tangent."""
    import pinocchio as pin

    pot, rest, T = _gough_leg()
    first = solve.pinned_equilibrium(pot, rest, T, 1.0, solve.State(rest.copy(), np.zeros(6)))
    moved = T.copy()
    moved[:3, 3] += [0.002, -0.001, 0.0015]
    moved[:3, :3] = pin.exp3(np.array([0.005, 0.0, -0.003])) @ moved[:3, :3]
    warm = solve.pinned_equilibrium(pot, rest, moved, 1.0, first)
    cold = solve.pinned_equilibrium(pot, rest, moved, 1.0, solve.State(rest.copy(), np.zeros(6)))
    assert np.abs(pin.difference(pot.model, cold.qm, warm.qm)).max() < 1e-12
    assert np.abs(warm.wrench - cold.wrench).max() < 1e-9 * np.abs(cold.wrench).max()
    a, b = parallel.leg_tangent(pot, rest, warm, 1.0), parallel.leg_tangent(pot, rest, cold, 1.0)
    assert a.evaluation is warm.evaluation
    assert np.abs(a.K_t - b.K_t).max() < 1e-9 * np.abs(b.K_t).max()


def test_the_held_full_rank_decision_is_the_decision_from_the_columns():
    """Gough B's legs (12 columns, smallest singular value ~0.56 of the largest) hold full rank;
    the 3-RPR's legs (3 columns in the plane) never do: their rigid twists are decided each time."""
    pot, rest, T = _gough_leg()
    state = solve.pinned_equilibrium(pot, rest, T, 0.0, solve.State(rest.copy(), np.zeros(6)))
    assert state.rank_held is not None and solve.held_basis(state) is not None
    J = pot.evaluate(state.qm, rest, state.wrench, 0.0, hessian=False).J[:, pot.x_cols]
    assert solve.reachable_basis(J, pot.chain.characteristic_length)[1].shape[1] == 0
    robot = stiffpin.load(MODELS / "planar_3rpr.urdf")
    qv = robot.inverse_kinematics(np.array([0.02, -0.01, 0, 0, 0, 0.1]))
    pots = [serial.potential(leg.chain) for leg in robot.legs]
    rests = [leg.chain.space.from_user(qv[None])[0] for leg in robot.legs]
    start = parallel.start_state(pots, rests)
    for p, r in zip(pots, rests):
        s = solve.pinned_equilibrium(p, r, start.T, 0.0, solve.State(r.copy(), np.zeros(6)))
        N = solve.reachable_basis(p.evaluate(s.qm, r, s.wrench, 0.0, hessian=False).J[:, p.x_cols], p.chain.characteristic_length)[1]
        assert (s.rank_held is None) == (N.shape[1] > 0)
