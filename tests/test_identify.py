"""Identification of a serial arm's springs (UR5: joint springs and two beam link springs).

Measurements come from the tests' own simulator (tests/identify_oracle.py: J_theta C_theta
J_theta^T of the true robot, plain NumPy, Gaussian tracker noise); the identification runs on a
robot whose annotated values are wrong guesses, so nothing is recovered by starting at the answer.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from identify_oracle import displacements, table, true_compliance, truth_of

import stiffpin

ROOT = Path(__file__).resolve().parent.parent
UR5 = ROOT / "models" / "ur5.stiffpin.xml"
SIGMA = 1e-5  # [m], a laser tracker's accuracy


@pytest.fixture(scope="module")
def truth():
    return stiffpin.load(UR5)


@pytest.fixture(scope="module")
def guess(tmp_path_factory):
    """The UR5 with values off: joints 1.5x too stiff or too soft, the tubes' shear modulus wrong (their
    torsion compliance; the off-diagonal entries, which a diagonal estimate keeps, depend on E only)."""
    text = UR5.read_text().replace('stiffness="3.0e4"', 'stiffness="2.0e4"').replace('stiffness="5.0e3"', 'stiffness="8.0e3"')
    text = text.replace('E="70e9" G="26e9"', 'E="70e9" G="40e9"')
    path = tmp_path_factory.mktemp("guess") / "ur5_guess.stiffpin.xml"
    path.write_text(text)
    return stiffpin.load(path)


def experiments(robot, n, seed, targets=2):
    """n configurations inside the limits, away from the wrist and elbow singularities; random wrenches and targets."""
    rng = np.random.default_rng(seed)
    Q = []
    while len(Q) < n:
        q = rng.uniform(-2.8, 2.8, robot.nq)
        if abs(np.sin(q[2])) > 0.3 and abs(np.sin(q[4])) > 0.3:
            Q.append(q)
    Q = np.array(Q)
    W = np.concatenate([rng.normal(0, 80, (n, 3)), rng.normal(0, 8, (n, 3))], axis=1)
    offsets = np.broadcast_to(np.array([[0.1, 0.0, 0.05], [-0.05, 0.12, 0.1]])[:targets], (n, targets, 3)).copy()
    return Q, W, offsets


def combination_truth(combo, truth):
    names = list(combo["coefficients"])
    return float(np.dot(list(combo["coefficients"].values()), truth_of(truth, names)))


def test_the_oracle_agrees_with_the_engine(truth):
    """The simulator's compliance is the engine's (so the tests below test the identification, not a model mismatch)."""
    Q, _, _ = experiments(truth, 5, 0)
    C = true_compliance(truth, Q)
    for q, c in zip(Q, C):
        assert np.allclose(truth.compliance(q), c, rtol=1e-10, atol=1e-12 * np.abs(c).max())


def test_noise_free_data_recovers_the_true_values(truth, guess):
    """Every identifiable parameter and every identifiable combination to 1e-9 relative, from values 1.5x off."""
    Q, W, P = experiments(truth, 25, 1)
    d = displacements(truth, Q, W, P)
    result = guess.identify(table(truth, Q, W, P, d, SIGMA))
    assert result.rank == 14 and len(result.parameters) == 18
    for p in result.parameters:
        if p.identifiable:
            assert p.compliance == pytest.approx(truth_of(truth, [p.name])[0], rel=1e-9), p.name
    assert result.unidentifiable
    for group in result.unidentifiable:
        for combo in group.combinations:
            assert combo["compliance"] == pytest.approx(combination_truth(combo, truth), rel=1e-9), combo["text"]
    assert result.chi2 < 1e-12
    # the values written keep the model's split where the data has none, and predict the data exactly
    written = result.values
    for p, v in zip(result.parameters, written):
        if p.identifiable:
            assert v == pytest.approx(p.compliance, rel=1e-12)


def test_the_series_pair_is_one_combination_with_its_sum(truth, guess):
    """The elbow joint and the upper-arm tube's bending about the elbow axis (its spring frame's y)
    turn about one axis through one point: they act in series, and only their sum is estimated."""
    Q, W, P = experiments(truth, 20, 2)
    rng = np.random.default_rng(3)
    d = displacements(truth, Q, W, P) + rng.normal(0, SIGMA, (20, 2, 3))
    joints = list(truth.joint_names)
    result = guess.identify(table(truth, Q, W, P, d, SIGMA), parameters=[*joints, "upper_arm_tube.ry"])
    assert result.rank == 6
    [group] = result.unidentifiable
    assert set(group.parameters) == {"elbow_joint", "upper_arm_tube.ry"}
    [combo] = group.combinations
    assert combo["coefficients"] == {"elbow_joint": 1.0, "upper_arm_tube.ry": 1.0}
    assert combo["text"] == "c_elbow_joint + c_upper_arm_tube.ry"
    assert "act in series" in group.note and "only c_elbow_joint + c_upper_arm_tube.ry is identifiable" in group.note
    total = float(truth_of(truth, ["elbow_joint", "upper_arm_tube.ry"]).sum())
    assert abs(combo["compliance"] - total) < 4 * combo["std"]
    assert combo["ci95"][0] < combo["compliance"] < combo["ci95"][1]
    for name in ("elbow_joint", "upper_arm_tube.ry"):
        p = result.parameter(name)
        assert p.compliance is None and p.std is None and p.ci95 is None
    # the written split is the data's nearest to the guess: its sum is the estimate
    assert result.parameter("elbow_joint").value + result.parameter("upper_arm_tube.ry").value == pytest.approx(combo["compliance"], rel=1e-12)


def test_monte_carlo_estimates_are_unbiased_and_the_intervals_cover(truth, guess):
    """300 simulated campaigns (one design, fresh Gaussian noise each): every identifiable parameter
    and combination is unbiased within its standard error, the reported standard errors match the
    spread of the estimates, and the 95 % intervals cover the truth in 93-97 % of cases (pooled over
    the 14 quantities; each one within its binomial 99.9 % band)."""
    runs = 300
    Q, W, P = experiments(truth, 20, 4)
    exact = displacements(truth, Q, W, P)
    rng = np.random.default_rng(5)
    estimates, stds, covered, truths, names = [], [], [], None, None
    for _ in range(runs):
        d = exact + rng.normal(0, SIGMA, exact.shape)
        result = guess.identify(table(truth, Q, W, P, d, SIGMA))
        items = [(p.name, p.compliance, p.std, p.ci95, truth_of(truth, [p.name])[0]) for p in result.parameters if p.identifiable]
        items += [(c["text"], c["compliance"], c["std"], c["ci95"], combination_truth(c, truth)) for g in result.unidentifiable for c in g.combinations]
        if names is None:
            names = [i[0] for i in items]
            truths = np.array([i[4] for i in items])
        assert [i[0] for i in items] == names
        estimates.append([i[1] for i in items])
        stds.append([i[2] for i in items])
        covered.append([i[3][0] <= t <= i[3][1] for i, t in zip(items, truths)])
    estimates, stds, covered = np.array(estimates), np.array(stds), np.array(covered)
    assert len(names) == 8 + 6  # 8 parameters alone, 6 combinations of the other 10 (rank 14)
    spread = estimates.std(axis=0, ddof=1)
    z = (estimates.mean(axis=0) - truths) / (stds.mean(axis=0) / np.sqrt(runs))
    assert np.all(np.abs(z) < 3.5), dict(zip(names, z))
    assert np.all(np.abs(spread / stds.mean(axis=0) - 1) < 0.15), dict(zip(names, spread / stds.mean(axis=0)))
    pooled = covered.mean()
    assert 0.93 <= pooled <= 0.97, pooled
    assert np.all((covered.mean(axis=0) >= 0.91) & (covered.mean(axis=0) <= 0.985)), dict(zip(names, covered.mean(axis=0)))


def test_written_annotations_load_and_predict_the_identified_compliance(truth, guess, tmp_path):
    """The file stands alone (robot="erd:ur5"), carries the intervals in comments, and the robot it
    loads has the identified compliance: its predicted deflections equal the noise-free data."""
    Q, W, P = experiments(truth, 25, 6)
    d = displacements(truth, Q, W, P)
    result = guess.identify(table(truth, Q, W, P, d, SIGMA))
    out = tmp_path / "identified.xml"
    assert result.write_annotations(out, data="tracker.csv") == []
    text = out.read_text()
    assert 'robot="erd:ur5"' in text and "95 %" in text and "tracker.csv" in text and "act in series" in text
    identified = stiffpin.load(out)
    for q in Q[:5]:
        assert np.allclose(identified.compliance(q), truth.compliance(q), rtol=1e-8, atol=1e-9 * np.abs(truth.compliance(q)).max())
    assert not list(tmp_path.glob(".*"))  # nothing temporary left


def test_full_link_spring_is_projected_to_positive_semidefinite(truth, tmp_path):
    """A full 6x6 estimate (21 entries) of the forearm tube: its axial compliance (1e-8 m/N) is below
    what 10 µm resolves, so the estimated block has a negative eigenvalue; the result says so, and
    the file is written positive definite, saying it was projected."""
    Q, W, P = experiments(truth, 20, 7)
    rng = np.random.default_rng(8)
    d = displacements(truth, Q, W, P) + rng.normal(0, SIGMA, (20, 2, 3))
    result = truth.identify(table(truth, Q, W, P, d, SIGMA), parameters=["forearm_tube:full"])
    assert len(result.parameters) == 21 and result.rank == 21
    [note] = result.notes
    assert note.startswith("forearm_tube: the estimated compliance block's smallest eigenvalue is -")
    out = tmp_path / "full.xml"
    [change] = result.write_annotations(out)
    assert "projected onto the positive semidefinite" in change and "projected" in out.read_text()
    spring = stiffpin.load(out).annotations.link_springs[1]
    assert spring.name == "forearm_tube" and np.all(np.linalg.eigvalsh(spring.stiffness) > 0)


def test_as_dict_is_the_issue_json(truth, guess):
    import json

    Q, W, P = experiments(truth, 12, 9)
    result = guess.identify(table(truth, Q, W, P, displacements(truth, Q, W, P), SIGMA), parameters=list(truth.joint_names))
    data = json.loads(json.dumps(result.as_dict()))
    assert {"parameters", "rank", "unidentifiable", "chi2", "dof"} <= set(data)
    assert {"name", "compliance", "std", "ci95"} <= set(data["parameters"][0])
    assert data["rank"] == 6 and data["dof"] == 12 * 2 * 3 - 6 and data["unidentifiable"] == []
    assert "rank 6 of 6" in str(result) and "shoulder_pan_joint" in str(result)
