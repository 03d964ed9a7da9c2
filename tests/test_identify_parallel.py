"""Identification of a parallel robot's springs: the planar 3-RPR (actuator springs and the legs'
out-of-plane compliance, over-constrained) and Gough-Stewart case B (actuator in series with the
leg spring). The deflection is not linear in the compliances: Levenberg-Marquardt with the exact
derivative, checked here against central differences of the engine's own compliance.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from identify_oracle import displacements, table, true_compliance, truth_of

import stiffpin
from stiffpin.identify.observation import Observation
from stiffpin.identify.parameters import model_values, parameters_of

ROOT = Path(__file__).resolve().parent.parent
RPR = ROOT / "models" / "planar_3rpr.urdf"
GOUGH = ROOT / "models" / "gough_b.urdf"
PARAMETERS = ["leg1_act", "leg2_act", "leg3_act", "leg1_flex.tz", "leg2_flex.tz", "leg3_flex.tz"]
SIGMA = 2e-6


@pytest.fixture(scope="module")
def rpr():
    return stiffpin.load(RPR)


def rpr_text(act="1000000", tz="1000000"):
    return RPR.read_text().replace('stiffness="1000000.0"', f'stiffness="{act}"').replace(
        'diagonal="40000000 2000000 1000000 3000 2000 5000"', f'diagonal="40000000 2000000 {tz} 3000 2000 5000"')


def rpr_experiments(robot, n, seed, targets=2):
    rng = np.random.default_rng(seed)
    poses = np.column_stack([rng.uniform(-0.04, 0.04, (n, 2)), np.zeros((n, 3)), rng.uniform(-0.3, 0.3, n)])
    Q = robot.inverse_kinematics_many(poses)[0]
    W = np.concatenate([rng.normal(0, 800, (n, 3)), rng.normal(0, 40, (n, 3))], axis=1)
    P = np.broadcast_to(np.array([[0.1, 0.0, 0.05], [-0.05, 0.08, -0.05]])[:targets], (n, targets, 3)).copy()
    return poses, Q, W, P


def test_the_model_is_the_engines_compliance(rpr):
    """At the robot's own values the observation model's compliance is robot.compliance (eq. (5), inverted)."""
    _, Q, W, P = rpr_experiments(rpr, 6, 0)
    params = parameters_of(rpr, PARAMETERS)
    C, _ = Observation(rpr, Q, params, W, P).compliance(model_values(rpr, params))
    for q, c in zip(Q, C):
        assert np.allclose(c, rpr.compliance(q), rtol=1e-10, atol=1e-10 * np.abs(c).max())
    assert np.allclose(true_compliance(rpr, Q), C, rtol=1e-9, atol=1e-9 * np.abs(C).max())  # and the tests' oracle


def _leg1_only(name, k):
    """The 3-RPR's file with leg 1's actuator stiffness, or its spring's tz stiffness, set to k."""
    text = RPR.read_text()
    if name == "leg1_act":
        return text.replace('<joint name="leg1_act" stiffness="1000000.0"/>', f'<joint name="leg1_act" stiffness="{k}"/>')
    head, sep, tail = text.partition('<spring name="leg1_flex"')
    return head + sep + tail.replace('diagonal="40000000 2000000 1000000 3000 2000 5000"', f'diagonal="40000000 2000000 {k} 3000 2000 5000"', 1)


@pytest.mark.parametrize("name", ["leg1_act", "leg1_flex.tz"])
def test_the_derivative_is_central_differences_of_the_engine(rpr, name):
    """d(displacements)/dc of one parameter against central differences of robots loaded with that
    compliance moved by +-h, h = 1e-4 c (the engine's compliance, through the tests' oracle)."""
    _, Q, W, P = rpr_experiments(rpr, 4, 1)
    params = parameters_of(rpr, PARAMETERS)
    j = [p.name for p in params].index(name)
    values = model_values(rpr, params)
    derivative = Observation(rpr, Q, params, W, P).derivatives(values)[..., j]
    c, h = values[j], 1e-4 * values[j]
    moved = []
    for sign in (1, -1):
        robot = stiffpin.load(_leg1_only(name, f"{1 / (c + sign * h):.17g}"))
        assert truth_of(robot, [name])[0] == pytest.approx(c + sign * h, rel=1e-12)
        moved.append(displacements(robot, Q, W, P))
    numeric = (moved[0] - moved[1]) / (2 * h)
    assert np.abs(numeric).max() > 0
    assert np.allclose(derivative, numeric, rtol=1e-6, atol=1e-7 * np.abs(numeric).max())


def test_noise_free_data_recovers_the_true_values(rpr):
    """From actuators 1.6x too stiff and the legs' out-of-plane spring 0.7x, to 1e-9 relative."""
    guess = stiffpin.load(rpr_text(act="1600000", tz="700000"))
    poses, Q, W, P = rpr_experiments(rpr, 15, 2)
    cols = table(rpr, Q, W, P, displacements(rpr, Q, W, P), SIGMA)
    result = guess.identify(cols, parameters=PARAMETERS)
    assert result.method == "Levenberg-Marquardt" and result.rank == 6 and result.iterations > 2
    np.testing.assert_allclose([p.compliance for p in result.parameters], truth_of(rpr, PARAMETERS), rtol=1e-9)
    # the same from the platform's poses (x y z roll pitch yaw) instead of the joints
    by_pose = {k: v for k, v in cols.items() if k not in rpr.joint_names} | dict(zip(("x", "y", "z", "roll", "pitch", "yaw"), poses.T))
    np.testing.assert_allclose(guess.identify(by_pose, parameters=PARAMETERS).values, truth_of(rpr, PARAMETERS), rtol=1e-9)


@pytest.mark.slow  # about 10 s on a loaded 2-core machine; CI runs the slow tests
def test_monte_carlo_coverage_of_a_parallel_robot(rpr):
    """300 simulated campaigns on the 3-RPR (6 parameters, nonlinear): unbiased within the standard
    errors, reported errors matching the spread, 95 % intervals covering 93-97 % pooled."""
    runs = 300
    _, Q, W, P = rpr_experiments(rpr, 12, 3)
    exact = displacements(rpr, Q, W, P)
    true = truth_of(rpr, PARAMETERS)
    rng = np.random.default_rng(4)
    est, std, covered = [], [], []
    for _ in range(runs):
        result = rpr.identify(table(rpr, Q, W, P, exact + rng.normal(0, SIGMA, exact.shape), SIGMA), parameters=PARAMETERS)
        assert result.rank == 6
        est.append([p.compliance for p in result.parameters])
        std.append([p.std for p in result.parameters])
        covered.append([p.ci95[0] <= t <= p.ci95[1] for p, t in zip(result.parameters, true)])
    est, std, covered = np.array(est), np.array(std), np.array(covered)
    z = (est.mean(axis=0) - true) / (std.mean(axis=0) / np.sqrt(runs))
    assert np.all(np.abs(z) < 3.5), z
    assert np.all(np.abs(est.std(axis=0, ddof=1) / std.mean(axis=0) - 1) < 0.15)
    assert 0.93 <= covered.mean() <= 0.97, covered.mean()
    assert np.all((covered.mean(axis=0) >= 0.90) & (covered.mean(axis=0) <= 0.99)), covered.mean(axis=0)


def test_gough_actuator_and_leg_spring_in_series_give_their_sum():
    """Each Gough leg resists along its line only: its actuator spring and its 6-D spring's axial
    compliance act in series (one combination each, their sums recovered to 1e-9 noise-free), the
    spring's other five entries have no effect at all."""
    gough = stiffpin.load(GOUGH)
    rng = np.random.default_rng(5)
    n = 12
    poses = np.column_stack([rng.uniform(-0.05, 0.05, (n, 2)), 0.8 + rng.uniform(-0.05, 0.05, n), rng.uniform(-0.1, 0.1, (n, 3))])
    Q = gough.inverse_kinematics_many(poses)[0]
    W = np.concatenate([rng.normal(0, 1000, (n, 3)), rng.normal(0, 50, (n, 3))], axis=1)
    P = np.broadcast_to(np.array([[0.1, 0.0, 0.05]]), (n, 1, 3)).copy()
    d = displacements(gough, Q, W, P)
    cols = {k: v for k, v in table(gough, Q, W, P, d, SIGMA).items() if k not in gough.joint_names}
    cols |= dict(zip(("x", "y", "z", "roll", "pitch", "yaw"), poses.T))
    result = gough.identify(cols)
    assert result.rank == 6 and len(result.parameters) == 42
    series = [g for g in result.unidentifiable if g.combinations]
    assert len(series) == 6
    for k, group in enumerate(series, start=1):
        assert group.parameters == (f"leg{k}_act", f"leg{k}_flex.tz") and "act in series" in group.note
        [combo] = group.combinations
        assert combo["compliance"] == pytest.approx(truth_of(gough, list(group.parameters)).sum(), rel=1e-9)
    idle = [g for g in result.unidentifiable if not g.combinations]
    assert len(idle) == 6 and all("no effect" in g.note and len(g.parameters) == 5 for g in idle)


def test_a_urdf_holding_its_block_is_written_whole_with_the_identified_values(rpr, tmp_path):
    """The 3-RPR's URDF holds its <stiffpin> block: the output is that URDF with the block's values
    replaced (an annotation file naming it would be refused, the URDF having a block already)."""
    _, Q, W, P = rpr_experiments(rpr, 10, 6)
    source = tmp_path / "guess.urdf"
    source.write_text(rpr_text(act="1600000.0", tz="700000"))
    guess = stiffpin.load(source)
    result = guess.identify(table(rpr, Q, W, P, displacements(rpr, Q, W, P), SIGMA), parameters=PARAMETERS)
    out = tmp_path / "identified.urdf"
    result.write_annotations(out)
    identified = stiffpin.load(out)
    assert identified.is_parallel and "<robot" in out.read_text() and "95 %" in out.read_text()
    for q in Q[:3]:
        assert np.allclose(identified.compliance(q), rpr.compliance(q), rtol=1e-8, atol=1e-9 * np.abs(rpr.compliance(q)).max())
