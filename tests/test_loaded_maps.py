"""The loaded map metrics: each point equals ``robot.equilibrium`` there, tends to the linear
deflection as the load goes to zero, runs the same over processes, and reports the points whose
equilibrium fails or buckles by a status, not an exception."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import stiffpin
from stiffpin.cli import main
from stiffpin.maps import LOADED_METRICS, LOADED_OK, LOADED_STATUS, LOADED_UNSTABLE, NO_EQUILIBRIUM, NOT_SOLVED, load_map, stiffness_map

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "scripts"))
import loaded_examples  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
ARM = str(ROOT / "models" / "planar_arm.urdf")
GOUGH_B = str(ROOT / "models" / "gough_b.urdf")
UR5 = str(ROOT / "models" / "ur5.stiffpin.xml")
WRENCH = np.array([30.0, -20.0, -100.0, 2.0, -1.0, 0.5])
LOADED = ("loaded_deflection", "loaded_rotation", "loaded_stable")


#: A parallel map's points are the batch's first trial, the single ``equilibrium`` a batch of one:
#: they agree to round-off of the placements (1e-16 of the platform's 0.8 m), not of the deflection.
PLACEMENT_ROUND_OFF = 1e-15  # [m]


def _assert_points_equal_equilibrium(robot, m, gravity, atol=0.0, tcp=None):
    """At every point: the three metrics from ``robot.equilibrium`` at the map's configuration."""
    flat_q = np.asarray(m.configurations).reshape(-1, robot.nq)
    for i, q in enumerate(flat_q):
        index = np.unravel_index(i, m.shape)
        result = robot.equilibrium(q, wrench=m.wrench, gravity=gravity, tcp=tcp)
        assert result.stable and m.loaded_status[index] == LOADED_OK
        np.testing.assert_allclose(m.metrics["loaded_deflection"][index], np.linalg.norm(result.deflection[:3]), rtol=1e-12, atol=atol)
        np.testing.assert_allclose(m.metrics["loaded_rotation"][index], np.linalg.norm(result.deflection[3:]), rtol=1e-12, atol=1e-15)
        assert m.metrics["loaded_stable"][index] == 1.0


def test_serial_loaded_map_equals_the_equilibrium_at_every_point_with_gravity():
    ur5 = stiffpin.load(UR5)
    m = stiffness_map(ur5, {"shoulder_lift_joint": np.linspace(-1.2, -0.4, 3), "elbow_joint": np.linspace(0.6, 1.4, 2)},
                      fixed={"wrist_1_joint": -1.2}, wrench=WRENCH, loaded=True, gravity=True)
    assert m.loaded and m.gravity == 1.0 and set(LOADED) <= set(m.metrics)
    _assert_points_equal_equilibrium(ur5, m, True)


def test_parallel_loaded_map_equals_the_equilibrium_at_every_point():
    gough = stiffpin.load(GOUGH_B)
    m = stiffness_map(gough, {"x": np.linspace(-0.08, 0.08, 3)}, fixed={"z": 0.8, "yaw": 0.1}, wrench=WRENCH, loaded=True)
    assert m.gravity == 0.0
    _assert_points_equal_equilibrium(gough, m, False, atol=PLACEMENT_ROUND_OFF)
    # and the platform's equilibrium from the pose gives the same (its closed configuration is the map's)
    pose = np.array([0.08, 0, 0.8, 0, 0, 0.1])
    np.testing.assert_allclose(m.metrics["loaded_deflection"][-1], gough.equilibrium(pose=pose, wrench=WRENCH).translation, rtol=1e-9)


def test_a_parallel_loaded_map_takes_its_points_from_the_batch_s_first_trial(monkeypatch):
    """Gough B over 3 x 3 poses, with a tool point: every point is finished by the batch's first
    trial in lock-step (stiffpin.loaded.parallel.trial_deflections, as equilibrium_many), none by
    a single ``equilibrium`` (26 ms a point, where the batch takes under 2 ms); the metrics are
    the equilibrium's at each point, at the tool point, to 1e-12 and the placements' round-off
    (checked after, unpatched)."""
    gough = stiffpin.load(GOUGH_B)
    tcp = [0.02, -0.01, 0.1]
    calls = []
    single = type(gough).equilibrium
    monkeypatch.setattr(type(gough), "equilibrium", lambda self, *a, **k: calls.append(a) or single(self, *a, **k))
    m = stiffness_map(gough, {"x": np.linspace(-0.05, 0.05, 3), "y": np.linspace(-0.04, 0.04, 3)}, fixed={"z": 0.8}, wrench=WRENCH, loaded=True,
                      tcp=tcp)
    assert calls == [] and (m.loaded_status == LOADED_OK).all()
    monkeypatch.undo()
    _assert_points_equal_equilibrium(gough, m, False, atol=PLACEMENT_ROUND_OFF, tcp=tcp)


@pytest.mark.parametrize("path", [ARM, UR5])
def test_loaded_deflection_tends_to_the_linear_deflection_as_the_wrench_goes_to_zero(path):
    robot = stiffpin.load(path)
    name = robot.joint_names[1]
    # loads where the deflection is about 1 % of the reach, then scaled down by 10 each time
    scale = 0.01 * robot.characteristic_length / stiffness_map(robot, {name: [0.7]}, wrench=WRENCH).metrics["deflection"][0]
    errors = []
    for s in (1.0, 0.1, 0.01, 0.001):
        m = stiffness_map(robot, {name: np.linspace(0.4, 1.0, 3)}, wrench=s * scale * WRENCH, loaded=True)
        ratio = m.metrics["loaded_deflection"] / m.metrics["deflection"]
        errors.append(np.abs(ratio - 1).max())
    # the nonlinear part is first order in the load: the ratio's distance to 1 shrinks with it
    assert errors[0] > 1e-4 and errors[-1] < 1e-4
    for big, small in zip(errors, errors[1:]):
        assert small == pytest.approx(big / 10, rel=0.2)


def test_buckled_and_failed_points_have_a_status_and_nan(tmp_path):
    k, length = 150.0, 0.8
    hinge = stiffpin.load(loaded_examples.hinge_urdf(tmp_path, k, length, 1e7))
    # axial compression at twice the buckling load k/L: the straight rod (hinge = 0) is unstable
    m = stiffness_map(hinge, {"hinge": np.array([3.1, 0.0])}, wrench=[-2 * k / length, 0, 0, 0, 0, 0], loaded=True)
    np.testing.assert_array_equal(m.loaded_status, [NOT_SOLVED, LOADED_UNSTABLE])  # 3.1 (and 3.1 - 2π) is outside [-3, 3]
    assert np.isnan(m.metrics["loaded_deflection"]).all() and np.isnan(m.metrics["loaded_rotation"]).all()
    np.testing.assert_array_equal(m.metrics["loaded_stable"], [np.nan, 0.0])
    assert np.isfinite(m.metrics["deflection"][1])  # the linear metrics stay where they were
    # a passive hinge under a moment about its axis: nothing resists it, no equilibrium
    (tmp_path / "passive").mkdir()
    free = stiffpin.load(loaded_examples.hinge_urdf(tmp_path / "passive", None, length, 1e7))
    m = stiffness_map(free, {"hinge": np.array([0.0, 0.3])}, wrench=[0, 0, 0, 0, 0, 5.0], loaded=True)
    np.testing.assert_array_equal(m.loaded_status, [NO_EQUILIBRIUM, NO_EQUILIBRIUM])
    assert np.isnan(np.concatenate([m.metrics[n] for n in LOADED])).all()
    assert "2 no equilibrium" in m.summary("loaded_deflection")
    assert m.csv_text().splitlines()[1].split(",")[2] == LOADED_STATUS[NO_EQUILIBRIUM]
    # pushed sideways it swings until the rod lines up with the force (hinge at pi/2): the tip
    # moves along the chord 2 L sin((pi/2 - hinge) / 2) (plus the tip spring's 10 N / 1e7 N/m)
    m = stiffness_map(free, {"hinge": np.array([0.0, 0.3])}, wrench=[0, 10, 0, 0, 0, 0], loaded=True)
    np.testing.assert_array_equal(m.loaded_status, [LOADED_OK, LOADED_OK])
    chord = 2 * length * np.sin((np.pi / 2 - np.array([0.0, 0.3])) / 2)
    np.testing.assert_allclose(m.metrics["loaded_deflection"], chord, rtol=0, atol=2e-6)


def test_a_map_without_loaded_keeps_its_metrics_and_file_keys(tmp_path):
    arm = stiffpin.load(ARM)
    grid = {"shoulder": np.linspace(-0.5, 0.5, 3)}
    plain, loaded = stiffness_map(arm, grid, wrench=WRENCH), stiffness_map(arm, grid, wrench=WRENCH, loaded=True)
    assert not plain.loaded and plain.gravity is None and not set(LOADED) & set(plain.metrics)
    assert not {"loaded_status", "gravity"} & set(plain.arrays())
    assert "loaded status" not in plain.csv_text().splitlines()[0]
    for name in plain.metrics:
        np.testing.assert_array_equal(plain.metrics[name], loaded.metrics[name])
    loaded.save_npz(tmp_path / "m.npz")
    back = load_map(tmp_path / "m.npz")
    np.testing.assert_array_equal(back.loaded_status, loaded.loaded_status)
    assert back.gravity == 0.0 and back.metric("loaded_deflection").shape == (3,)
    assert [LOADED_METRICS[n].unit for n in LOADED] == ["m", "rad", "1"]


def test_loaded_map_jobs_2_gives_the_same_arrays_as_jobs_1(tmp_path):
    args = ["map", UR5, "--grid", "shoulder_lift_joint=-1.2:-0.4:4", "--grid", "elbow_joint=0.6:1.4:3", "--wrench", *map(str, WRENCH),
            "--loaded", "--gravity", "--chunk-size", "4", "--quiet"]
    assert main([*args, "--out", str(tmp_path / "one.npz")]) == 0
    assert main([*args, "--jobs", "2", "--out", str(tmp_path / "two.npz")]) == 0
    with np.load(tmp_path / "one.npz") as x, np.load(tmp_path / "two.npz") as y:
        assert sorted(x.files) == sorted(y.files) and {"loaded_status", "gravity", *LOADED} <= set(x.files)
        for key in x.files:
            if key != "elapsed":
                np.testing.assert_array_equal(x[key], y[key], err_msg=key)
        assert float(x["gravity"]) == 1.0 and (x["loaded_status"] == LOADED_OK).all()


def test_cli_loaded_map_prints_the_status_counts(capsys):
    assert main(["map", ARM, "--grid", "shoulder=-0.5:0.5:3", "--wrench", *map(str, WRENCH), "--loaded", "--metric", "loaded_deflection"]) == 0
    out = capsys.readouterr().out
    assert "loaded equilibrium: 3 ok, 0 unstable, 0 no equilibrium, 0 not solved" in out and "loaded deflection [m]: min" in out


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--loaded"], "--loaded needs --wrench"),
        (["--wrench", "0", "0", "-1", "0", "0", "0", "--gravity"], "--gravity acts in a loaded map only"),
        (["--wrench", "0", "0", "-1", "0", "0", "0", "--metric", "loaded_rotation"], "needs --loaded"),
    ],
)
def test_bad_loaded_map_options_exit_2_with_one_line(capsys, extra, message):
    assert main(["map", ARM, "--grid", "shoulder=-0.5:0.5:3", *extra]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_library_refuses_loaded_without_a_wrench_and_gravity_without_loaded():
    arm = stiffpin.load(ARM)
    with pytest.raises(stiffpin.StiffpinError, match="needs a wrench"):
        stiffness_map(arm, {"shoulder": [0.0]}, loaded=True)
    with pytest.raises(stiffpin.StiffpinError, match="loaded=True"):
        stiffness_map(arm, {"shoulder": [0.0]}, wrench=WRENCH, gravity=True)
