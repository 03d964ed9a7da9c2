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
from stiffpin import kernels
from stiffpin import stiffness as sm
from stiffpin.loaded import parallel, serial, solve, stability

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


def test_the_legs_stability_check_reads_the_held_rank_as_the_columns_would_decide_it():
    """legs_at_minimum_many takes a leg whose state holds full rank (solve.rank_decisions) as rank
    six without its determinant screen or SVD: on 30 Gough B landings under 10 kN (180 legs,
    enough for the batched screen), the smallest eigenvalues and verdicts are the same, to the
    bit, when every held decision is dropped and the rank decided from the columns."""
    import copy

    robot = stiffpin.load(MODELS / "gough_b.urdf")
    rng = np.random.default_rng(5)
    poses = np.zeros((30, 6))
    poses[:, :2] = rng.uniform(-0.04, 0.04, (30, 2))
    poses[:, 2] = 0.8
    Q, ok, _ = robot.inverse_kinematics_many(poses)
    assert ok.all()
    trials = parallel.first_trials(robot, list(Q), np.tile([0.0, 0, -1e4, 0, 0, 0], (30, 1)), 0.0, None)
    assert all(t is not None for t in trials)
    pots = trials[0].pots
    loaded = [t.state.loaded for t in trials]
    assert all(lt.state.rank_held is not None for legs in loaded for lt in legs)
    held = parallel.legs_at_minimum_many(pots, loaded)
    undecided = [[copy.copy(lt) for lt in legs] for legs in loaded]
    for legs in undecided:
        for lt in legs:
            lt.state = copy.copy(lt.state)
            lt.state.rank_held = None
    assert parallel.legs_at_minimum_many(pots, undecided) == held


# -- the batch's first trial: what it finishes in lock-step, what it hands back --------------------

BACKENDS = ["numpy", pytest.param("numba", marks=pytest.mark.skipif(not kernels.available(), reason="numba not installed"))]


def _tripod(tmp_path, backend):
    from models.zoo import beam_tripod

    path = tmp_path / "tripod.urdf"
    path.write_text(beam_tripod.build())
    return stiffpin.load(path, backend=backend), beam_tripod


def trial_finishes(robot, poses, W, gravity=0.0, tcp=None) -> list:
    """Which items (reachable poses) the batch's first trial finishes, not handing them back to
    the loading path (:func:`stiffpin.loaded.parallel.first_trials`)."""
    Q, ok, _ = robot.inverse_kinematics_many(poses, on_failure="nan")
    point = robot.tool_point(None, tcp)
    trials = parallel.first_trials(robot, list(Q[ok]), np.asarray(W, float)[ok], float(gravity), None if point is None else point.offset)
    done = np.zeros(len(poses), bool)
    done[np.flatnonzero(ok)] = [t is not None for t in trials]
    return done.tolist()


@pytest.mark.parametrize("backend", BACKENDS)
def test_the_first_trial_finishes_gough_b_poses_as_the_path_does(backend):
    """Twelve poses within ±5 cm and ±0.05 rad under 10 kN and side loads, one with its own weight:
    every item is finished by the lock-step trial and equals the
    single equilibrium to 1e-10."""
    robot = stiffpin.load(MODELS / "gough_b.urdf", backend=backend)
    rng = np.random.default_rng(29)
    poses = np.zeros((12, 6))
    poses[:, :3] = rng.uniform(-0.05, 0.05, (12, 3))
    poses[:, 2] += 0.8
    poses[:, 3:] = rng.uniform(-0.05, 0.05, (12, 3))
    W = np.zeros((12, 6))
    W[:, :3] = rng.uniform(-2e3, 2e3, (12, 3))
    W[:, 2] -= 1e4
    W[:, 3:] = rng.uniform(-100, 100, (12, 3))
    results = one_at_a_time(robot, [{"pose": p} for p in poses], W)
    assert all(trial_finishes(robot, poses, W))
    batch = robot.equilibrium_many(poses=poses, wrench=W)
    assert_batch_is_each_equilibrium(batch, results, robot.nq)
    assert batch.stable.all()


@pytest.mark.parametrize("backend", BACKENDS)
def test_the_first_trial_finishes_the_tripod_with_gravity_at_a_tool_point(backend, tmp_path):
    """The tube tripod (a 3-RPS: passive revolute and spherical joints) at three poses, pressed and
    pushed sideways at a tool point with its own weight: finished by the trial, each the single
    equilibrium to 1e-10."""
    robot, beam_tripod = _tripod(tmp_path, backend)
    poses = np.array([beam_tripod.reachable_pose(0.40, 0.0, 0.0), beam_tripod.reachable_pose(0.41, 0.03, -0.02),
                      beam_tripod.reachable_pose(0.39, -0.02, 0.04)])
    W = np.array([[0, 0, -1e3, 0, 0, 0], [200, -100, -500, 5, 0, 0], [-50, 80, -800, 0, -3, 2]])
    tcp = [0.01, 0.02, 0.05]
    results = one_at_a_time(robot, [{"pose": p} for p in poses], W, gravity=True, tcp=tcp)
    assert all(trial_finishes(robot, poses, W, 1.0, tcp))
    batch = robot.equilibrium_many(poses=poses, wrench=W, gravity=True, tcp=tcp)
    assert_batch_is_each_equilibrium(batch, results, robot.nq)


@pytest.mark.parametrize("backend", BACKENDS)
def test_the_first_trial_hands_back_what_the_path_must_decide(backend, tmp_path):
    """The tripod's path stops at a limit point near 5.85 times 1 kN down. At 1 kN the trial
    finishes the item; at 5 kN its one step is refused and the path gets there in smaller steps;
    at 10 kN (past the limit point) neither finds an equilibrium: NaN; a pose out of reach reaches
    neither. Only the first item is the trial's, and every item is the single one."""
    robot, beam_tripod = _tripod(tmp_path, backend)
    good = beam_tripod.reachable_pose(0.40, 0.0, 0.0)
    far = good.copy()
    far[2] += 5.0
    poses = np.array([good, good, good, far])
    W = np.array([[0, 0, -1e3, 0, 0, 0], [0, 0, -5e3, 0, 0, 0], [0, 0, -1e4, 0, 0, 0], [0, 0, -1e3, 0, 0, 0]])
    results = one_at_a_time(robot, [{"pose": p} for p in poses], W)
    assert [r is None for r in results] == [False, False, True, True]
    assert results[1].load_steps > 1
    assert trial_finishes(robot, poses, W) == [True, False, False, False]
    batch = robot.equilibrium_many(poses=poses, wrench=W, on_failure="nan")
    assert_batch_is_each_equilibrium(batch, results, robot.nq)
    assert batch.stable.tolist() == [True, True, False, False]


def _trial_starts(robot, poses):
    """What :func:`stiffpin.loaded.parallel.first_trials` starts from at each pose: the legs, their
    rests and the unloaded platform, every leg pinned at rest (factor 0)."""
    Q = robot.inverse_kinematics_many(np.asarray(poses, float))[0]
    pots = [serial.potential(leg.chain) for leg in robot.legs]
    rests = [[leg.chain.space.from_user(q[None])[0] for leg in robot.legs] for q in Q]
    starts = [parallel.start_state(pots, r) for r in rests]
    for start, r in zip(starts, rests):
        start.legs, start.loaded = parallel.legs_at(pots, r, start.T, 0.0, start.legs)
    return pots, rests, starts


def _coupled_cases(tmp_path, backend):
    """(robot, poses, wrenches, gravity factor, tool offset): Gough B at a tool point with gravity
    and the tube tripod (passive revolute and spherical joints) with gravity."""
    gough = stiffpin.load(MODELS / "gough_b.urdf", backend=backend)
    tool = np.eye(4)
    tool[:3, 3] = [0.05, -0.02, 0.12]
    yield (gough, [[0.02, 0.01, 0.8, 0, 0, 0.05], [-0.03, 0.02, 0.78, 0.02, 0, 0]], [[1e3, 0, -1e4, 0, 50, 0], [0, -2e3, -5e3, 20, 0, 0]], 1.0, tool)
    tripod, beam_tripod = _tripod(tmp_path, backend)
    yield (tripod, [beam_tripod.reachable_pose(0.41, 0.03, -0.02), beam_tripod.reachable_pose(0.39, -0.02, 0.04)],
           [[200, -100, -500, 5, 0, 0], [-50, 80, -800, 0, -3, 2]], 1.0, None)


@pytest.mark.parametrize("backend", BACKENDS)
def test_the_coupled_newton_reaches_the_nested_newton_s_equilibrium(backend, tmp_path):
    """The platform Newton following the path takes the legs' and the platform's steps together
    (parallel.coupled_newtons); the nested Newton pins every leg to convergence at each platform
    pose. From the first trial's start under the whole load, on Gough B (tool point, gravity) and
    the tube tripod (gravity), both reach one equilibrium: the platform to 1e-12 m and rad, the
    legs' configurations to 1e-10, their wrenches and tangent stiffnesses to 1e-9 of their size.
    And it is an equilibrium, checked by evaluations of its own (ChainPotential.evaluate, Pinocchio):
    every leg's tip at the platform (1e-12), its generalized force zero (1e-9 of the load's size),
    the legs' wrenches summing to the load moved to the platform frame (1e-9)."""
    import pinocchio as pin

    for robot, poses, W, gravity, tool in _coupled_cases(tmp_path, backend):
        pots, rests, starts = _trial_starts(robot, poses)
        length = robot.characteristic_length

        def trial(p, starts=starts):
            return parallel.PlatformState(starts[p].T, starts[p].legs, 1.0, 0, loaded=starts[p].loaded)

        W = np.asarray(W, float)
        coupled = parallel.coupled_newtons(pots, rests, W, gravity, [trial(p) for p in range(len(poses))], length, tool)
        nested = parallel.nested_newtons(pots, rests, W, gravity, [trial(p) for p in range(len(poses))], length, stability.FOLLOW, tool)
        for p, (c, n) in enumerate(zip(coupled, nested)):
            assert c is not parallel.HANDED_OVER and c is not None and n is not None
            assert np.abs(solve.endpoint_error(c.T, n.T)).max() < 1e-12
            for pot, rest, cl, nl, ct, nt in zip(pots, rests[p], c.legs, n.legs, c.loaded, n.loaded):
                assert np.abs(pin.difference(pot.model, nl.qm, cl.qm)).max() < 1e-10
                assert np.abs(cl.wrench - nl.wrench).max() < 1e-9 * np.abs(nl.wrench).max()
                assert np.abs(ct.K_t - nt.K_t).max() < 1e-9 * np.abs(nt.K_t).max()
                ev = pot.evaluate(cl.qm, rest, cl.wrench, gravity, hessian=False)
                assert np.abs(solve.endpoint_error(c.T, ev.placement)).max() < 1e-12
                assert np.abs(ev.G[pot.x_cols]).max() < 1e-9 * solve.load_scale(pot, cl.wrench, gravity)
            F = parallel.tool_load(c.T, tool, W[p])[0]
            assert np.abs(sum(leg.wrench for leg in c.legs) - F).max() < 1e-9 * np.abs(F).max()


def test_the_coupled_newton_hands_rigid_legs_to_the_nested_one(tmp_path):
    """The planar 3-RPR with leg 1's rod spring removed (tests/loaded_oracle.rigid_leg_3rpr): leg 1
    follows only the plane's twists and carries the out-of-plane load as a reaction, which only the
    nested Newton's bordered platform system takes. The coupled Newton hands every pose over, and
    platform_newtons returns the nested Newton's equilibrium, the platform still in the plane."""
    from loaded_oracle import rigid_leg_3rpr

    robot = stiffpin.load(rigid_leg_3rpr(tmp_path))
    poses = np.array([[0.02, -0.01, 0, 0, 0, 0.1], [-0.01, 0.015, 0, 0, 0, -0.05]])
    W = np.array([[2000.0, -1000.0, 300.0, 20.0, -15.0, 30.0], [-500.0, 800.0, -200.0, 0.0, 10.0, -20.0]])
    pots, rests, starts = _trial_starts(robot, poses)
    assert all(s.legs[0].rigid_basis is not None for s in starts)
    length = robot.characteristic_length

    def trials():
        return [parallel.PlatformState(s.T, s.legs, 1.0, 0, loaded=s.loaded) for s in starts]

    assert all(c is parallel.HANDED_OVER for c in parallel.coupled_newtons(pots, rests, W, 0.0, trials(), length))
    got = parallel.platform_newtons(pots, rests, W, 0.0, trials(), length, stability.FOLLOW)
    want = parallel.nested_newtons(pots, rests, W, 0.0, trials(), length, stability.FOLLOW)
    for g, w in zip(got, want):
        assert g is not None and np.array_equal(g.T, w.T)
        assert abs(g.T[2, 3]) < 1e-12 and np.abs(g.T[2, :2]).max() < 1e-12


@pytest.mark.parametrize("backend", BACKENDS)
def test_pinned_solves_in_lock_step_are_each_pinned_solve(backend):
    """Gough B's six legs pinned 2 mm and 5 mrad off at four poses, from their rests, under gravity:
    pinned_equilibria over the 24 items (the lanes' evaluations on numba) is each item's
    pinned_equilibrium (Pinocchio's kinematics) to round-off; a NaN target fails alone."""
    import pinocchio as pin

    robot = stiffpin.load(MODELS / "gough_b.urdf", backend=backend)
    poses = np.array([[0.01, 0.02, 0.8, 0, 0, 0], [-0.03, 0.0, 0.79, 0.02, 0, 0], [0.0, -0.04, 0.81, 0, -0.03, 0.05], [0.02, 0.02, 0.8, 0, 0, -0.04]])
    Q = robot.inverse_kinematics_many(poses)[0]
    pots, rests, targets = [], [], []
    for q in Q:
        for leg in robot.legs:
            pot = serial.potential(leg.chain)
            rest = leg.chain.space.from_user(q[None])[0]
            T = pot.placement(rest).copy()
            T[:3, 3] += [0.002, -0.001, 0.0015]
            T[:3, :3] = pin.exp3(np.array([0.005, 0.0, -0.003])) @ T[:3, :3]
            pots.append(pot)
            rests.append(rest)
            targets.append(T)
    starts = [solve.State(r.copy(), np.zeros(6)) for r in rests]
    # one more item whose target is NaN fails alone (None), not its neighbours in the lock-step
    batch = solve.pinned_equilibria(pots + pots[:1], rests + rests[:1], targets + [np.full((4, 4), np.nan)], 1.0, starts + starts[:1])
    assert batch[-1] is None
    with pytest.raises(stiffpin.EquilibriumError):
        solve.pinned_equilibrium(pots[0], rests[0], np.full((4, 4), np.nan), 1.0, starts[0])
    for pot, rest, T, start, got in zip(pots, rests, targets, starts, batch):
        want = solve.pinned_equilibrium(pot, rest, T, 1.0, start)
        assert np.abs(pin.difference(pot.model, want.qm, got.qm)).max() < 1e-12
        assert np.abs(got.wrench - want.wrench).max() < 1e-9 * np.abs(want.wrench).max()
        assert np.abs(got.evaluation.A - want.evaluation.A).max() < 1e-9 * np.abs(want.evaluation.A).max()


@pytest.mark.skipif(not kernels.available(), reason="numba not installed")
def test_the_lanes_evaluations_of_legs_with_passive_joints_are_pinocchio_s(tmp_path):
    """The lanes' batched evaluation (kernels.loaded.evaluations) of Gough B's and the tripod's legs
    (passive universal, revolute and spherical joints, tube springs), at seeded perturbed
    configurations under a wrench and gravity, against the NumPy reference's Pinocchio evaluation:
    G, J and the placement to 1e-12 of their size, A to 1e-10 (the reference's central differences
    of step 1e-4 leave ~1e-11 of a link spring's Hessian, the kernel's is in closed form, as
    tests/test_loaded_potential.py bounds it)."""
    robot, _ = _tripod(tmp_path, "numba")
    rng = np.random.default_rng(5)
    for legs in (stiffpin.load(MODELS / "gough_b.urdf").legs, robot.legs):
        for leg in legs:
            pot = serial.potential(leg.chain)
            assert pot.lanes_kinematics is not None
            import pinocchio as pin

            rest = pin.neutral(pot.model)
            QM = np.array([pin.integrate(pot.model, rest, 0.05 * rng.standard_normal(pot.model.nv)) for _ in range(4)])
            W = rng.uniform(-500, 500, (4, 6))
            G, A, J, T = solve.evaluation_stack(pot, QM, np.array([rest] * 4), W, 0.7)
            for i in range(4):
                want = pot.reference_evaluation(QM[i], rest, W[i], 0.7)
                for got, ref, rtol in ((G[i], want.G, 1e-12), (A[i], want.A, 1e-10), (J[i], want.J, 1e-12), (T[i], want.placement, 1e-12)):
                    assert np.abs(got - ref).max() <= rtol * np.abs(ref).max()


def _legs_at_minimum_by_svd(pots, loaded):
    """The legs' verdict written from the right singular vectors: each leg's symmetric loaded
    Hessian (scaled) on null(J) (J's rank with singular values above 1e-12 of the largest), the
    smallest eigenvalue over the legs and whether one is below -max(NEUTRAL_RTOL x load terms,
    1e-12 x the largest)."""
    smallest, buckled = np.inf, False
    for pot, lt in zip(pots, loaded):
        x, scale = pot.x_cols, pot.free_scale
        A, J = lt.evaluation.A[np.ix_(x, x)], lt.evaluation.J[:, x]
        _, s, Vt = np.linalg.svd(J)
        rank = int(np.sum(s > 1e-12 * s.max()))
        if rank == len(x):
            continue
        Z = np.linalg.qr(Vt[rank:].T / scale[:, None])[0]
        As = scale[:, None] * (A + A.T) * scale[None, :]
        values = np.linalg.eigvalsh(0.5 * (Z.T @ As @ Z))
        smallest = min(smallest, values[0])
        buckled |= bool(values[0] < -max(solve.NEUTRAL_RTOL * lt.load_terms, 1e-12 * np.abs(values).max()))
    return smallest, buckled


@pytest.mark.parametrize("name", sorted(n for n, e in __import__("models.zoo", fromlist=["entries"]).entries().items() if e.KIND == "parallel"))
def test_legs_at_minimum_decides_as_the_singular_vectors_do_on_the_zoo(name):
    """The legs' stability on the motions that keep their tips still, from one QR of J^T where J's
    rows are independent, against the right singular vectors, on every parallel zoo entry: at the
    unloaded start and loaded by its own weight and a small wrench, the same verdict and the same
    smallest eigenvalue (to 1e-9 of the legs' largest); and the platform's resisted wrenches, the
    legs' bases batched, each leg's own :func:`stiffpin.stiffness.wrench_basis` (to 1e-12)."""
    from models.zoo import entries, path

    robot = stiffpin.load(path(name))
    pose = entries()[name].samples(np.random.default_rng(5), 1)["poses"][0]
    try:
        qv = robot.inverse_kinematics(pose)
    except stiffpin.StiffpinError:
        pytest.skip(f"{name}: the sample pose is not reached")
    pots = [serial.potential(leg.chain) for leg in robot.legs]
    rests = [leg.chain.space.from_user(qv[None])[0] for leg in robot.legs]
    length = robot.characteristic_length
    states = [parallel.PlatformPath(pots, rests, np.zeros(6), 0.0, length).point(parallel.start_state(pots, rests)).state]
    try:
        states.append(parallel.platform_equilibrium(pots, rests, np.array([1.0, -2.0, -5.0, 0.1, 0.2, -0.1]), 1.0, length,
                                                    parallel.start_state(pots, rests))[0])
    except stiffpin.EquilibriumError as exc:  # the path stops short (sps_tripod: a limit point at 2e-8 of this load): a reported stop
        assert exc.critical is not None and exc.critical.kind in ("limit point", "bifurcation"), exc
    for state in states:
        loaded = state.loaded if state.loaded is not None else parallel.PlatformPath(pots, rests, np.zeros(6), 0.0, length).point(state).state.loaded
        (smallest, buckled), (want, want_buckled) = parallel.legs_at_minimum_many(pots, [loaded])[0], _legs_at_minimum_by_svd(pots, loaded)
        # the resisted wrenches, batched (the legs without free motions sharing one basis), against each leg's own
        W = parallel.platform_analysis(pots, state.legs, loaded, length).W
        own = []
        for pot, lt in zip(pots, loaded):
            basis = sm.wrench_basis(solve.free_motion_jacobian(lt.parts, lt.load_terms)[None], sm.scaling(pot.chain.characteristic_length))[0]
            own.append(basis[:, np.linalg.norm(basis, axis=0) > 0])
        own = np.hstack(own)
        assert W.shape == own.shape and np.abs(W - own).max() <= 1e-12 * np.abs(own).max()
        assert buckled == want_buckled
        if np.isfinite(want):
            largest = max(np.abs(lt.evaluation.A).max() * max(p.free_scale.max() for p in pots) ** 2 for lt in loaded)
            assert abs(smallest - want) <= 1e-9 * largest
        else:
            assert smallest == want


def _near_rank_loss(rng, k, n, ratios):
    """k random column sets (6, n) whose smallest singular value is ``ratios`` times the others'."""
    U = np.linalg.qr(rng.standard_normal((k, 6, 6)))[0]
    V = np.linalg.qr(rng.standard_normal((k, n, n)))[0][:, :, :6]
    s = np.ones((k, 6))
    s[:, 5] = ratios
    return (U * s[:, None, :]) @ np.swapaxes(V, 1, 2)


def test_the_legs_rank_screen_decides_as_the_singular_values_do():
    """The legs' rank on their raw Jacobian (singular values above 1e-12 of the largest) skips the
    SVD where the determinant bound of metrics.surely_spanning (at RIGID_RTOL, far above the
    rule's 1e-12) proves it six: never where the singular values say otherwise, on stacks whose
    smallest singular value ratio spans 1e-14 ... 1, and for most of the clear ones."""
    rng = np.random.default_rng(29)
    ratios = np.exp(rng.uniform(np.log(1e-14), 0.0, 300))
    J = _near_rank_loss(rng, 300, 12, ratios) * np.array([1.0, 1.0, 1.0, 0.3, 0.3, 0.3])[:, None]
    screened = stiffpin.metrics.surely_spanning(J)
    S = np.linalg.svd(J, compute_uv=False)
    assert not np.any(screened & ~(S[:, 5] > stiffpin.metrics.RIGID_RTOL * S[:, 0]))
    assert screened[S[:, 5] > 1e-2 * S[:, 0]].mean() > 0.9
