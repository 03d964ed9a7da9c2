"""Identification under loads that change the geometry (``loaded=True``): the displacements of the
engine's loaded equilibria, checked against the independent equilibrium oracle (tests/loaded_oracle.py:
its own kinematics by finite differences and MINPACK), and the springs recovered where the
unloaded (linear) model is biased."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from identify_oracle import table, truth_of
from loaded_oracle import ChainOracle

import stiffpin
from stiffpin.identify.loaded import LoadedObservation
from stiffpin.identify.parameters import model_values, parameters_of

ROOT = Path(__file__).resolve().parent.parent
UR5 = ROOT / "models" / "ur5.stiffpin.xml"


@pytest.fixture(scope="module")
def truth():
    return stiffpin.load(UR5)


def experiments(n, seed, force):
    rng = np.random.default_rng(seed)
    Q = []
    while len(Q) < n:
        q = rng.uniform(-2.8, 2.8, 6)
        if abs(np.sin(q[2])) > 0.3 and abs(np.sin(q[4])) > 0.3:
            Q.append(q)
    W = np.concatenate([rng.normal(0, force, (n, 3)), rng.normal(0, force / 10, (n, 3))], axis=1)
    P = np.broadcast_to(np.array([[0.1, 0.0, 0.05], [-0.05, 0.12, 0.1]]), (n, 2, 3)).copy()
    return np.array(Q), W, P


def oracle_displacements(robot, Q, W, P, gravity=0.0):
    """Each target's motion from the zero reading (unloaded, or under the weight alone) to the loaded equilibrium."""
    chain = robot.chain()
    d = np.empty(P.shape)
    for i, (q, w) in enumerate(zip(Q, W)):
        oracle = ChainOracle(chain, chain.space.from_user(q[None])[0], gravity=gravity)
        p1, R1 = oracle.tip(oracle.free(w))
        u0 = oracle.free(np.zeros(6)) if gravity else np.zeros(len(oracle.cols))
        p0, R0 = oracle.tip(u0)
        d[i] = (P[i] @ R1.T + p1) - (P[i] @ R0.T + p0)
    return d


@pytest.mark.parametrize("gravity", [0.0, 1.0])
def test_the_loaded_model_is_the_oracles_equilibrium(truth, gravity):
    Q, W, P = experiments(3, 0, 800)
    params = parameters_of(truth, None)
    model = LoadedObservation(truth, Q, params, W, P, gravity=bool(gravity)).predict(model_values(truth, params))
    oracle = oracle_displacements(truth, Q, W, P, gravity)
    assert np.abs(model - oracle).max() <= 1e-8 * np.abs(oracle).max()


def test_loaded_identification_recovers_what_the_linear_model_misses(truth, tmp_path):
    """Loads of about 1 kN deflect the UR5 by centimetres: the linear model's estimate is off by
    percents and its chi2 huge, the loaded one recovers the joints from values 1.5x off to 1e-8."""
    text = UR5.read_text().replace('stiffness="3.0e4"', 'stiffness="2.0e4"').replace('stiffness="5.0e3"', 'stiffness="8.0e3"')
    (tmp_path / "guess.xml").write_text(text)
    guess = stiffpin.load(tmp_path / "guess.xml")
    Q, W, P = experiments(6, 1, 1200)
    cols = table(truth, Q, W, P, oracle_displacements(truth, Q, W, P), 1e-5)
    joints = list(truth.joint_names)
    loaded = guess.identify(cols, parameters=joints, loaded=True)
    assert loaded.method == "Levenberg-Marquardt on loaded equilibria" and loaded.rank == 6
    np.testing.assert_allclose(loaded.values, truth_of(truth, joints), rtol=1e-8)
    linear = guess.identify(cols, parameters=joints)
    assert np.abs(linear.values / truth_of(truth, joints) - 1).max() > 0.01 and linear.chi2 > 1e3 * linear.dof


def test_gravity_needs_loaded(truth):
    from stiffpin.exceptions import ConfigurationError

    Q, W, P = experiments(2, 2, 100)
    with pytest.raises(ConfigurationError, match="needs loaded=True"):
        truth.identify(table(truth, Q, W, P, np.zeros(P.shape), 1e-5), gravity=True)


def test_cli_loaded_identifies_from_a_csv(truth, tmp_path, capsys):
    import csv

    from stiffpin.cli import main

    Q, W, P = experiments(3, 3, 1000)
    cols = table(truth, Q, W, P, oracle_displacements(truth, Q, W, P), 1e-5)
    data = tmp_path / "loaded.csv"
    with open(data, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(list(cols))
        writer.writerows([[repr(float(v)) for v in row] for row in zip(*cols.values())])
    assert main(["identify", str(UR5), str(data), "--loaded", "--parameters", "shoulder_lift_joint", "elbow_joint", "--json"]) == 0
    import json

    result = json.loads(capsys.readouterr().out)
    assert result["method"] == "Levenberg-Marquardt on loaded equilibria" and result["rank"] == 2
    np.testing.assert_allclose([p["compliance"] for p in result["parameters"]], truth_of(truth, ["shoulder_lift_joint", "elbow_joint"]), rtol=1e-8)
    assert main(["identify", str(UR5), str(data), "--gravity"]) == 2
    assert "needs loaded=True" in capsys.readouterr().err
