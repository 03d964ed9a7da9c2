"""The design of the experiment: its predicted test-pose error is what identifications from its
measurements achieve (Monte Carlo with the tests' own simulator and predictor), and it beats random
designs of the same size."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from identify_oracle import displacements, table

import stiffpin
from stiffpin.cli import main
from stiffpin.exceptions import ConfigurationError

ROOT = Path(__file__).resolve().parent.parent
UR5 = ROOT / "models" / "ur5.stiffpin.xml"
TEST_POSES = [{"shoulder_lift_joint": -1.2, "elbow_joint": 1.6, "wrist_1_joint": -1.97, "wrist_2_joint": -1.5708},
              {"shoulder_pan_joint": 0.5, "shoulder_lift_joint": -0.8, "elbow_joint": 1.2, "wrist_1_joint": -1.5, "wrist_2_joint": -1.5708}]
TEST_WRENCH = np.array([0.0, 0.0, -50.0, 0.0, 0.0, 0.0])
OFFSETS = [[0.1, 0.0, 0.05], [-0.05, 0.12, 0.1]]
SIGMA = 1e-5


@pytest.fixture(scope="module")
def ur5():
    return stiffpin.load(UR5)


@pytest.fixture(scope="module")
def design(ur5):
    return ur5.design_experiment(n=6, test_poses=TEST_POSES, test_wrenches=TEST_WRENCH, offsets=OFFSETS, sigma=SIGMA, n_candidates=250, seed=1)


def predicted_deflections(robot, result, Q, W):
    """The tests' own prediction: J_theta C_theta J_theta^T w with the identified diagonal entries written into C_theta."""
    chain = robot.chain()
    labels = [c.label for c in chain.coordinates]
    C = chain.C_theta.copy()
    for p in result.parameters:
        i = labels.index(p.name)
        C[i, i] = p.value
    J = chain.jacobians(Q)[0]
    return np.einsum("nij,nj->ni", J @ C @ np.swapaxes(J, 1, 2), W)[:, :3]


def test_the_predicted_test_pose_error_is_the_monte_carlo_rms(ur5, design):
    """300 campaigns measured at the design's experiments: the RMS error of the deflection predicted
    at the test poses equals the design's prediction within 10 %."""
    Q, W = np.asarray(design.configurations), np.asarray(design.wrenches)
    P = np.broadcast_to(np.asarray(OFFSETS), (len(Q), 2, 3)).copy()
    exact = displacements(ur5, Q, W, P)
    Qt = np.array([ur5.configuration(t) for t in TEST_POSES])
    Wt = np.tile(TEST_WRENCH, (len(Qt), 1))
    truth = np.einsum("nij,nj->ni", ur5.compliance_many(Qt), Wt)[:, :3]
    rng = np.random.default_rng(7)
    errors = []
    for _ in range(300):
        result = ur5.identify(table(ur5, Q, W, P, exact + rng.normal(0, SIGMA, exact.shape), SIGMA))
        errors.append(predicted_deflections(ur5, result, Qt, Wt) - truth)
    rms = float(np.sqrt(np.mean(np.square(errors))))
    assert rms == pytest.approx(design.predicted_error, rel=0.10), (rms, design.predicted_error)


def test_the_chosen_design_beats_the_median_random_design_twice(ur5, design):
    """Six experiments for two test poses: about 2.6-2.9x better than the median of 200 random six-experiment
    designs over candidate seeds 0-3 (seed 1 here); D-optimal: det F thousands of times the median's."""
    assert design.value == design.predicted_error
    assert design.random_median >= 2 * design.value, (design.value, design.random_median)
    d_design = ur5.design_experiment(n=10, criterion="D", offsets=OFFSETS, sigma=SIGMA, n_candidates=250, seed=1)
    assert np.exp(d_design.value - d_design.random_median) >= 2  # det F at least twice the median's
    assert d_design.improvement > 1


def test_the_design_stays_inside_the_limits_and_the_force_bound(ur5, design):
    from stiffpin import metrics

    Q = np.asarray(design.configurations)
    assert metrics.within_limits(Q, ur5.model.lowerPositionLimit, ur5.model.upperPositionLimit, ur5.periodic_coordinates).all()
    assert np.all(np.linalg.norm(np.asarray(design.wrenches)[:, :3], axis=1) <= 100 + 1e-9)
    J = ur5.chain().jacobians(Q)[0][:, :, :6] / np.array([ur5.characteristic_length] * 3 + [1] * 3)[None, :, None]
    s = np.linalg.svd(J, compute_uv=False)
    assert np.all(s[:, 0] / s[:, -1] <= 1e3)
    with pytest.raises(ConfigurationError, match="above the bound max_force"):
        ur5.design_experiment(n=3, criterion="D", wrenches=[[0, 0, 200, 0, 0, 0]], max_force=100)


def test_the_plan_table_is_a_measurement_table_once_filled(ur5, design, tmp_path):
    text = design.measurement_table()
    header = text.splitlines()[0].split(",")
    assert header[:6] == list(ur5.joint_names) and "d2_z" in header and len(text.splitlines()) == 7
    filled = tmp_path / "filled.csv"
    filled.write_text(text.replace(",,,,", ",1e-4,2e-4,3e-4,"))
    assert ur5.identify(filled).n_experiments == 6


def test_cli_design_prints_writes_the_plan_and_the_plot(tmp_path, capsys):
    test = tmp_path / "test.csv"
    test.write_text("shoulder_lift_joint,elbow_joint,wrist_1_joint,wrist_2_joint,fx,fy,fz,mx,my,mz\n-1.2,1.6,-1.97,-1.5708,0,0,-50,0,0,0\n")
    plan, plot = tmp_path / "plan.csv", tmp_path / "design.png"
    argv = ["design", str(UR5), "-n", "8", "--test", str(test), "--target", "0.1", "0", "0.05", "--target", "-0.05", "0.12", "0.1",
            "--candidates", "200", "-o", str(plan), "--plot", str(plot)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "median of 200 random designs" in out and f"wrote {plan}" in out
    assert plan.read_text().count("\n") == 9 and plot.stat().st_size > 5000
    assert main(["design", str(UR5), "-n", "8", "--criterion", "test-pose", "-o", str(tmp_path / "x.csv")]) == 2
    assert "needs test poses" in capsys.readouterr().err and not (tmp_path / "x.csv").exists()


def test_a_parallel_robots_design_is_measured_and_identified():
    """3-RPR: candidates drawn in a box of platform poses. A D-optimal plan, filled by the tests'
    simulator, identifies all six parameters; a test-pose plan for an out-of-plane load at one pose
    spends nothing on the actuators, which that load does not bear: only the legs' out-of-plane
    compliances come out, and they are what the test pose's deflection needs."""
    from identify_oracle import truth_of

    rpr = stiffpin.load(ROOT / "models" / "planar_3rpr.urdf")
    params = ["leg1_act", "leg2_act", "leg3_act", "leg1_flex.tz", "leg2_flex.tz", "leg3_flex.tz"]
    box = {"x": (-0.04, 0.04), "y": (-0.04, 0.04), "yaw": (-0.3, 0.3)}
    P = np.broadcast_to(np.asarray(OFFSETS), (6, 2, 3)).copy()

    def measured(design):
        Q, W = np.asarray(design.configurations), np.asarray(design.wrenches)
        return rpr.identify(table(rpr, Q, W, P, displacements(rpr, Q, W, P), SIGMA), parameters=params)

    d_design = rpr.design_experiment(n=6, limits=box, criterion="D", n_candidates=40, parameters=params, offsets=OFFSETS)
    assert d_design.value > d_design.random_median
    result = measured(d_design)
    assert result.rank == 6
    np.testing.assert_allclose(result.values, truth_of(rpr, params), rtol=1e-9)
    test_design = rpr.design_experiment(n=6, limits=box, test_poses=[[0.01, 0, 0, 0, 0, 0.1]], test_wrenches=[0, 0, -50, 0, 0, 0],
                                        n_candidates=40, parameters=params, offsets=OFFSETS)
    assert test_design.random_median > test_design.value
    result = measured(test_design)
    assert {p.name for p in result.parameters if p.identifiable} >= set(params[3:])
    for name in params[3:]:
        assert result.parameter(name).compliance == pytest.approx(truth_of(rpr, [name])[0], rel=1e-9)


def test_all_wrenches_measures_each_chosen_configuration_under_every_force(ur5):
    design = ur5.design_experiment(n=4, test_poses=TEST_POSES, test_wrenches=TEST_WRENCH, offsets=OFFSETS, n_candidates=100, all_wrenches=True)
    Q, W = np.asarray(design.configurations), np.asarray(design.wrenches)
    assert len(Q) == 12 and len(np.unique(Q, axis=0)) == 4
    for q in np.unique(Q, axis=0):
        loads = W[np.all(Q == q, axis=1)]
        np.testing.assert_array_equal(np.sort(np.abs(loads[:, :3]).argmax(axis=1)), [0, 1, 2])
    assert "4 configurations (each under 3 wrenches)" in str(design) and design.random_median > design.value


@pytest.mark.parametrize(("argv", "message"), [
    (["-n", "0", "--criterion", "D"], "n = 0: choose between 1 and"),
    (["-n", "3", "--criterion", "D", "--limits", "elbow_joint=1:0"], "--limits elbow_joint=1:0: LOW must be below HIGH"),
    (["-n", "3", "--criterion", "D", "--limits", "elbow=0:1"], "unknown joint 'elbow'"),
    (["-n", "3", "--criterion", "D", "--max-force", "-5"], "max_force -5.0: give a positive force bound"),
    (["-n", "3", "--criterion", "D", "--candidates", "0"], "n_candidates 0"),
    (["-n", "3", "--criterion", "D", "--plot", "x.gif"], "the plot format comes from the suffix"),
])
def test_cli_design_bad_options_exit_2_in_one_line(argv, message, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["design", str(UR5), *argv, "-o", "plan.csv"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert not (tmp_path / "plan.csv").exists()
