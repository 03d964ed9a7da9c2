"""Issue 15's entry points and invariants: maps equal analyze point by point (springs spread over
eighteen decades), compliance where motions are free, limits modulo 2π against brute force."""

from __future__ import annotations

import json

import numpy as np
import pytest
from urdf_texts import SPREAD_CHAIN

import stiffpin
import stiffpin.maps
from stiffpin import metrics
from stiffpin.cli import main
from stiffpin.exceptions import ConfigurationError, SingularityError


def test_a_map_equals_analyze_point_by_point_with_springs_over_eighteen_decades(load_urdf):
    robot = load_urdf(SPREAD_CHAIN.format(k=1e-2, s=1e16))
    wrench = np.array([1.0, -2.0, 0.5, 0.3, -0.1, 0.2])
    grid = {"j1": np.linspace(-1.0, 1.0, 3), "j2": np.linspace(-0.7, 0.9, 4)}
    m = stiffpin.maps.stiffness_map(robot, grid, fixed={"j3": 1.1}, wrench=wrench)
    for i, a in enumerate(grid["j1"]):
        for j, b in enumerate(grid["j2"]):
            result = robot.analyze({"j1": a, "j2": b, "j3": 1.1}, wrench=wrench)
            tv, rv, t = result.translational_stiffness()[0], result.rotational_stiffness()[0], result.deflection()
            assert m.metrics["min_translational"][i, j] == pytest.approx(tv[0], rel=1e-12)
            assert m.metrics["max_translational"][i, j] == pytest.approx(tv[-1], rel=1e-12)
            assert m.metrics["min_rotational"][i, j] == pytest.approx(rv[0], rel=1e-12)
            assert m.metrics["deflection"][i, j] == pytest.approx(np.linalg.norm(t[:3]), rel=1e-12)
            assert m.metrics["condition"][i, j] == pytest.approx(result.condition, rel=1e-12)
            assert tv[0] < 1.0  # the soft direction, once a 0 in maps


def test_compliance_refuses_free_motions_and_names_them(load_urdf):
    text = SPREAD_CHAIN.format(k=1e3, s=1e7).replace('<joint name="j3" stiffness="1000.0"/>', '<joint name="j3" passive="true"/>')
    robot = load_urdf(text)
    q = {"j1": 0.3, "j2": -0.7, "j3": 1.1}
    assert robot.analyze(q).rank == 5
    with pytest.raises(SingularityError, match="free rotation"):
        robot.compliance(q)
    with pytest.raises(SingularityError, match="free motions"):
        robot.compliance_many(robot.configuration(q)[None])


def test_compliance_equals_the_inverse_stiffness_where_both_exist_and_local_axes_rotate_it(load_urdf):
    robot = load_urdf(SPREAD_CHAIN.format(k=1e3, s=1e7))
    rng = np.random.default_rng(3)
    Q = rng.uniform(-1.5, 1.5, (5, robot.nq))
    C = robot.compliance_many(Q)
    K = robot.stiffness_many(Q)
    for Ci, Ki in zip(C, K):
        np.testing.assert_allclose(Ci @ Ki, np.eye(6), atol=1e-9)
    Cl = robot.compliance_many(Q, axes="local")
    Kl = robot.stiffness_many(Q, axes="local")
    for Ci, Ki in zip(Cl, Kl):
        np.testing.assert_allclose(Ci @ Ki, np.eye(6), atol=1e-9)


def test_limits_modulo_two_pi_match_brute_force():
    rng = np.random.default_rng(7)
    lower = rng.uniform(-4, 2, 200)
    upper = lower + rng.uniform(0.1, 7, 200)
    values = rng.uniform(-15, 15, 200)
    got = np.array([metrics.within_limits(np.array([[v]]), np.array([lo]), np.array([hi]), np.array([True]))[0]
                    for v, lo, hi in zip(values, lower, upper)])
    brute = np.array([any(lo - 1e-9 <= v + 2 * np.pi * n <= hi + 1e-9 for n in range(-5, 6)) for v, lo, hi in zip(values, lower, upper)])
    np.testing.assert_array_equal(got, brute)
    assert got.any() and not got.all()


def test_analyze_refuses_a_configuration_outside_the_limits_and_accepts_it_two_pi_away(load_urdf):
    robot = load_urdf(SPREAD_CHAIN.format(k=1e3, s=1e7))  # limits [-3, 3] rad: only (3, 2π - 3) is out
    with pytest.raises(ConfigurationError, match="'j2' = 3.1 rad is outside its limits"):
        robot.analyze({"j2": 3.1})
    with pytest.raises(ConfigurationError, match="outside its limits"):
        robot.compliance({"j2": 3.1 - 4 * np.pi})
    a = robot.analyze({"j2": -2.9})
    with pytest.warns(stiffpin.exceptions.LikelySlipWarning, match="beyond a turn"):  # issue 27: degrees are the likely slip
        b = robot.analyze({"j2": -2.9 + 2 * np.pi * 3})
    np.testing.assert_allclose(a.stiffness, b.stiffness, rtol=0, atol=1e-8 * np.abs(a.stiffness).max())


def test_cli_compliance_json_reports_rank_and_rigid_motions(tmp_path, capsys):
    from models.zoo import erd_arms

    path = tmp_path / "ur5.stiffpin.xml"
    path.write_text(erd_arms.annotation("ur5"))
    args = ["analyze", str(path), "--compliance", "--json", "--q", "shoulder_lift_joint=-1.0", "elbow_joint=0.0", "wrist_2_joint=1.2"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["rank"] == 5 and len(out["rigid_motions"]) == 1 and out["free_motions"] == []
    assert np.allclose(np.array(out["compliance"]), np.array(out["compliance"]).T)
