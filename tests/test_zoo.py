"""Every zoo entry (models/zoo) against every oracle that applies (tests/oracles).

- the committed ``models/zoo/NAME.urdf`` equals ``build()``;
- the energy oracle: K equals the finite-difference Hessian of the spring energy under the
  oracle's own nonlinear kinematics, at the closed home configuration (fast) and at sampled
  configurations (slow), to 1e-7 of |D K D|;
- the finite-element oracle (entries with ``frame_model()``): K equals PyNite's frame
  stiffness to 1e-5 of |D K D| (the hubs' finite rigidity and the solver's conditioning, see
  :mod:`oracles.fea`; measured 5e-7, 6e-8, 3e-6 and 2e-6); the Orthoglide's and the Delta's
  frames have both bars of every parallelogram, so they check the equivalent serial chain of
  models/zoo/_parallelogram.py;
- the facts in ``KNOWN`` (rank, each leg's rank), and rank = the number of independent wrenches
  resisted, from the oracle's own passive-joint twists;
- invariants: batched = one at a time under a random permutation; deflection = compliance @
  wrench; principal stiffnesses = eigenvalues of Schur complements formed here; the same
  mechanism with its elements shuffled (another q order), a link frame turned, or its legs
  reversed gives the same K.

D = diag(l, l, l, 1, 1, 1), l the robot's characteristic length: errors are relative to
|D K D|, so translations and rotations weigh alike.
"""

from __future__ import annotations

import numpy as np
import pytest
from model_text import assert_same_model
from oracles import fea, mechanism
from oracles.energy import energy_stiffness, own_jacobians
from oracles.invariants import random_rotation, reframed_link, resisted_rank, reversed_legs, schur, shuffled_elements

import models.zoo as zoo
import stiffpin
from models.zoo import _parallelogram as pa

ENTRIES = zoo.entries()
NAMES = sorted(ENTRIES)
PARALLEL = [n for n in NAMES if ENTRIES[n].KIND == "parallel"]
WITH_FRAME = [n for n in NAMES if hasattr(ENTRIES[n], "frame_model")]
ENERGY_TOLERANCE = 1e-7
FEA_TOLERANCE = 1e-5
SEED = 16


def load_text(tmp_path, text: str, name: str = "robot.urdf"):
    path = tmp_path / name
    path.write_text(text)
    return stiffpin.load(path)


@pytest.fixture(scope="module")
def robots(tmp_path_factory):
    cache = {}

    def get(name):
        if name not in cache:
            cache[name] = load_text(tmp_path_factory.mktemp(name), ENTRIES[name].build())
        return cache[name]

    return get


def scaled_error(robot, K, K_ref) -> float:
    D = np.diag([robot.characteristic_length] * 3 + [1.0] * 3)
    return float(np.linalg.norm(D @ (K - K_ref) @ D) / np.linalg.norm(D @ K_ref @ D))


def joint_values(robot, q) -> dict:
    """Joint name -> value [rad or m] of a q in Pinocchio's order (continuous joints by angle)."""
    return mechanism.joint_values(robot.model, q)


def configurations(name, robot, n):
    """n closed configurations (q arrays): serial from samples(); parallel the home pose (q = 0,
    where it closes the platform, else the first sample) then the sampled poses through inverse
    kinematics."""
    found = ENTRIES[name].samples(np.random.default_rng(SEED), n)
    if "q" in found:
        return list(found["q"])
    poses = list(found["poses"])
    home = [robot.neutral()] if robot.closure_residual(robot.neutral()) < 1e-9 else [robot.inverse_kinematics(poses.pop(0))]
    return home + [robot.inverse_kinematics(p) for p in poses[: n - 1]]


@pytest.mark.parametrize("name", NAMES)
def test_committed_urdf_equals_build(name):
    """The same model to RTOL (model_text: another processor rounds the last digit otherwise)."""
    assert_same_model(zoo.path(name).read_text(), ENTRIES[name].build(), hint=f"regenerate with: python -m models.zoo ({name})")


@pytest.mark.parametrize("name", NAMES)
def test_entry_has_contract(name):
    module = ENTRIES[name]
    assert module.KIND in ("serial", "parallel")
    for word in ("Source", "Assumptions", "Known"):
        assert word in module.__doc__, f"{name}: the docstring says nothing under {word!r}"
    found = module.samples(np.random.default_rng(0), 3)
    key = "poses" if module.KIND == "parallel" else "q"
    assert found[key].shape[0] == 3


@pytest.mark.parametrize("name", NAMES)
def test_energy_oracle_at_home(name, robots):
    robot = robots(name)
    q = configurations(name, robot, 1)[0]
    K = robot.stiffness(q)
    K_energy = energy_stiffness(ENTRIES[name].build(), joint_values(robot, q), robot.characteristic_length)
    assert scaled_error(robot, K, K_energy) < ENERGY_TOLERANCE


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_energy_oracle_at_samples(name, robots):
    robot = robots(name)
    text = ENTRIES[name].build()
    for q in configurations(name, robot, 4)[1:]:
        K = robot.stiffness(q)
        K_energy = energy_stiffness(text, joint_values(robot, q), robot.characteristic_length)
        assert scaled_error(robot, K, K_energy) < ENERGY_TOLERANCE


@pytest.mark.parametrize("name", WITH_FRAME)
def test_fea_oracle(name, robots, tmp_path):
    frame = ENTRIES[name].frame_model()
    robot = load_text(tmp_path, ENTRIES[name].build(**frame["build"])) if "build" in frame else robots(name)
    K = robot.stiffness(robot.neutral())
    assert scaled_error(robot, K, fea.stiffness(frame)) < FEA_TOLERANCE


def test_fea_oracle_cantilever_is_euler_bernoulli():
    """One PyNite member equals stiffpin's closed-form cantilever (no shear on either side)."""
    from stiffpin.beam import Section, cantilever_stiffness
    from stiffpin.spatial import axes_block

    end = np.array([0.5, 0.1, 0.2])
    tube = {"E": 210e9, "G": 81e9, "section": "hollow_circle", "outer_diameter": 0.05, "inner_diameter": 0.04}
    K = fea.stiffness({"nodes": {"a": np.zeros(3), "b": end}, "fixed": ["a"], "endpoint": "b", "joints": [], "beams": [("a", "b", tube)]})
    x = end / np.linalg.norm(end)
    y = np.cross((0, 0, 1.0), x)
    y /= np.linalg.norm(y)
    B = axes_block(np.column_stack([x, y, np.cross(x, y)]))
    K_beam = B @ cantilever_stiffness(float(np.linalg.norm(end)), 210e9, 81e9, Section.hollow_circle(0.05, 0.04)) @ B.T
    assert np.abs(K - K_beam).max() < 1e-12 * np.abs(K_beam).max()


def parallelogram_frame(L, spacing, pin, E, G, outer, inner):
    """The real parallelogram loop as a frame: proximal holder fixed (corner nodes), pins as hub
    members along z with their torsion released, bars from pin to pin, the distal holder's corner
    nodes moved as one rigid body about its centre at (L, 0, 0)."""
    nodes, beams, joints, fixed, platform = {}, [], [], [], []
    tube = {"E": E, "G": G, "section": "hollow_circle", "outer_diameter": outer, "inner_diameter": inner}
    for k, y in enumerate((0.5 * spacing, -0.5 * spacing)):
        nodes[f"P{k}"], nodes[f"Pp{k}"] = np.array([0, y, 0.0]), np.array([0, y, pin])
        nodes[f"D{k}"], nodes[f"Dp{k}"] = np.array([L, y, 0.0]), np.array([L, y, pin])
        joints += [(f"P{k}", f"Pp{k}", None), (f"D{k}", f"Dp{k}", None)]
        beams.append((f"Pp{k}", f"Dp{k}", tube))
        fixed.append(f"P{k}")
        platform.append(f"D{k}")
    return {"nodes": nodes, "fixed": fixed, "platform": platform, "reference": np.array([L, 0, 0.0]), "joints": joints, "beams": beams}


def test_parallelogram_equivalent_chain_matches_the_loop(tmp_path):
    """The zoo's Pa model (passive prismatic along t + K_s, models/zoo/_parallelogram.py) in
    stiffpin equals the finite-element stiffness of the real two-bar loop with pinned corners."""
    from models.zoo.urdf import Urdf

    L, spacing, pin, E, G, outer, inner = 0.31, 0.08, 0.01, 70e9, 26e9, 0.020, 0.016
    K_pa = pa.pa_stiffness(L, spacing, (0, 1, 0), E, G, outer, inner, pin=pin)
    u = Urdf("pa")
    u.joint("slide", "prismatic", "base", "distal", axis=(0, 1, 0))
    u.passive("slide")
    u.link_spring("bars", "distal", matrix=pa.equivalent_spring(K_pa), xyz=(L, 0, 0))
    u.joint("holder", "fixed", "distal", "holder_centre", xyz=(L, 0, 0))
    u.endpoint("holder_centre")
    robot = load_text(tmp_path, u.text())
    K = robot.stiffness()
    assert robot.analyze().rank == 5
    K_fea = fea.stiffness(parallelogram_frame(L, spacing, pin, E, G, outer, inner))
    assert scaled_error(robot, K, K_fea) < FEA_TOLERANCE


@pytest.mark.parametrize("name", NAMES)
def test_known_facts_and_resisted_rank(name, robots):
    module, robot = ENTRIES[name], robots(name)
    text = module.build()
    for q in configurations(name, robot, 3):
        result = robot.analyze(q)
        if "rank" in module.KNOWN:
            assert result.rank == module.KNOWN["rank"]
        if "free_motions" in module.KNOWN:
            assert len(result.free_screws()) == module.KNOWN["free_motions"]
        if "leg_rank" in module.KNOWN:
            assert [leg.rank for leg in result.legs] == [module.KNOWN["leg_rank"]] * len(result.legs)
        tips = list(robot.platform.legs) if robot.is_parallel else [robot.endpoint]
        J_q = [own_jacobians(text, joint_values(robot, q), tip)[1] for tip in tips]
        assert result.rank == resisted_rank(J_q, robot.characteristic_length)


@pytest.mark.parametrize("name", NAMES)
def test_batched_equals_single_under_permutation(name, robots):
    robot = robots(name)
    rng = np.random.default_rng(SEED)
    found = ENTRIES[name].samples(rng, 6)
    perm = rng.permutation(6)
    if "q" in found:
        Q = found["q"]
        single = np.array([robot.stiffness(q) for q in Q])
        batched = robot.stiffness_many(Q[perm])
    else:
        P = found["poses"]
        single = np.array([robot.stiffness(pose=p) for p in P])
        batched = robot.stiffness_many(poses=P[perm])
    for k, i in enumerate(perm):
        assert scaled_error(robot, batched[k], single[i]) < 1e-10


@pytest.mark.parametrize("name", NAMES)
def test_deflection_and_principal_stiffnesses(name, robots):
    robot = robots(name)
    rng = np.random.default_rng(SEED)
    q = configurations(name, robot, 2)[-1]
    K = robot.stiffness(q)
    # A wrench the robot resists (in the range of K), so a deflection exists.
    w = K @ rng.standard_normal(6)
    result = robot.analyze(q, wrench=w)
    d = result.deflection()
    assert np.linalg.norm(K @ d - w) < 1e-8 * np.linalg.norm(w)
    if result.rank == 6:
        assert np.allclose(d, np.linalg.solve(K, w), rtol=1e-8, atol=1e-14)
        assert np.allclose(result.compliance @ w, d, rtol=1e-8, atol=1e-14)
    for part, method in (("translational", result.translational_stiffness), ("rotational", result.rotational_stiffness)):
        expected = np.linalg.eigvalsh(schur(K, part))
        block = slice(0, 3) if part == "translational" else slice(3, 6)
        # round-off relative to the block's own entries (a free block's Schur complement is 0 + noise)
        assert np.allclose(method()[0], expected, rtol=1e-8, atol=1e-9 * np.abs(K[block, block]).max())


@pytest.mark.parametrize("name", NAMES)
def test_same_mechanism_written_otherwise(name, robots, tmp_path):
    """Elements shuffled (another q order) and an inner link's frame turned: the same K."""
    module, robot = ENTRIES[name], robots(name)
    rng = np.random.default_rng(SEED)
    text = module.build()
    q = configurations(name, robot, 2)[-1]
    values = joint_values(robot, q)
    K = robot.stiffness(q)
    tips = set(robot.platform.legs) if robot.is_parallel else {robot.endpoint}
    inner = sorted({robot.model.names[j] for j in range(1, robot.model.njoints)})
    link = next(iter(rng.permutation([_child(text, j) for j in inner if _child(text, j) not in tips])))
    for variant in (shuffled_elements(text, rng), reframed_link(text, link, random_rotation(rng))):
        other = load_text(tmp_path, variant, "variant.urdf")
        assert scaled_error(robot, other.stiffness(other.configuration(values)), K) < 1e-9


def _child(text, joint):
    from lxml import etree

    return etree.fromstring(text.encode()).find(f"joint[@name='{joint}']/child").get("link")


@pytest.mark.parametrize("name", PARALLEL)
def test_reversed_leg_order(name, robots, tmp_path):
    robot = robots(name)
    q = configurations(name, robot, 2)[-1]
    other = load_text(tmp_path, reversed_legs(ENTRIES[name].build()))
    assert other.reference_frame != robot.reference_frame
    assert scaled_error(robot, other.stiffness(other.configuration(joint_values(robot, q))), robot.stiffness(q)) < 1e-9


@pytest.mark.parametrize("name", NAMES)
def test_local_axes_and_another_point(name, robots):
    """K in the endpoint's own axes is the world K turned (Bᵀ K B); at_point(p) is the rigid-body
    transfer of K to p formed here (a twist about p is (v + w x (o - p), w) about the origin o)."""
    from stiffpin.spatial import axes_block

    robot = robots(name)
    q = configurations(name, robot, 2)[-1]
    result = robot.analyze(q)
    R = result.placement[:3, :3]
    B = axes_block(R)
    assert scaled_error(robot, robot.stiffness(q, axes="local"), B.T @ robot.stiffness(q) @ B) < 1e-10
    p = result.placement[:3, 3] + np.array([0.1, -0.05, 0.2])
    X = np.eye(6)
    X[:3, 3:] = -_skew(result.placement[:3, 3] - p)
    assert scaled_error(robot, result.at_point(p).stiffness, X.T @ result.stiffness @ X) < 1e-12


def _skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


@pytest.mark.parametrize("name", PARALLEL)
def test_forward_kinematics_inverts_inverse(name, robots):
    robot = robots(name)
    pose = ENTRIES[name].samples(np.random.default_rng(SEED), 1)["poses"][0]
    q = robot.inverse_kinematics(pose)
    values = joint_values(robot, q)
    T, q_again = robot.forward_kinematics({a: values[a] for a in robot.actuators}, reference=robot.neutral())
    from stiffpin.spatial import pose_matrix

    target = pose_matrix(pose)
    if ENTRIES[name].KNOWN.get("rank", 6) == 6:
        assert np.abs(T - target).max() < 1e-9
        assert scaled_error(robot, robot.stiffness(q_again), robot.stiffness(q)) < 1e-9
    else:
        # The actuators fix the platform only up to its free motions (KNOWN rank < 6): the
        # solution is another closed configuration with the same actuator values.
        again = joint_values(robot, q_again)
        assert all(abs(again[a] - values[a]) < 1e-9 for a in robot.actuators)
        assert robot.closure_residual(q_again) < 1e-9


def test_beam_arm_free_motion_is_the_passive_axis(robots):
    """beam_arm's one free motion (KNOWN) is the rotation about j3's vertical axis through B."""
    from models.zoo import beam_arm

    robot = robots("beam_arm")
    (screw,) = robot.analyze(np.zeros(3)).free_screws()
    B = beam_arm.geometry()["points"]["B"]
    assert screw.kind == "rotation"
    assert abs(abs(screw.direction[2]) - 1) < 1e-12
    assert np.allclose(screw.point[:2], B[:2], atol=1e-12)


def test_serial_continuous_angles_wrap(robots):
    """A continuous joint's angle past pi gives the stiffness of the angle less 2 pi (KNOWN)."""
    from models.zoo import serial_continuous

    robot = robots("serial_continuous")
    angles = np.array([[3.9, 0.4, -0.7, -3.5, 0.3]])
    wrapped = angles.copy()
    wrapped[0, [0, 3]] -= np.sign(wrapped[0, [0, 3]]) * 2 * np.pi
    K = robot.stiffness({n: a for (n, _), a in zip(serial_continuous.JOINTS, angles[0])})
    assert scaled_error(robot, robot.stiffness(serial_continuous.angles_to_q(wrapped)[0]), K) < 1e-12
    assert scaled_error(robot, robot.stiffness(serial_continuous.angles_to_q(angles)[0]), K) < 1e-12


def test_rectangular_beam_axes_match_the_frame_solver(tmp_path):
    """A ``<beam section="rectangle">`` cantilever along x (width along the spring frame's y,
    height along z) equals a PyNite member with A = b h, Iy = b h³/12, Iz = h b³/12 and Roark's
    torsion constant (PyNite puts a member along global X with local y = Y, z = Z), so the
    bending planes are not swapped."""
    from models.zoo.urdf import Urdf

    L, b, h, E, G = 0.4, 0.03, 0.01, 70e9, 26e9
    u = Urdf("rect")
    u.joint("mount", "fixed", "base", "bar")
    u.link_spring("flex", "bar", xyz=(L, 0, 0), beam={"length": L, "E": E, "G": G, "section": "rectangle", "width": b, "height": h})
    u.joint("tip", "fixed", "bar", "tool", xyz=(L, 0, 0))
    u.endpoint("tool")
    robot = load_text(tmp_path, u.text())
    K = robot.stiffness()
    a, c = max(b, h), min(b, h)
    J = a * c**3 * (1 / 3 - 0.21 * (c / a) * (1 - c**4 / (12 * a**4)))  # Roark, solid rectangle
    section = {"E": E, "G": G, "section": "explicit", "A": b * h, "Iy": b * h**3 / 12, "Iz": h * b**3 / 12, "J": J}
    K_fea = fea.stiffness({"nodes": {"a": np.zeros(3), "b": np.array([L, 0, 0])}, "fixed": ["a"], "endpoint": "b", "joints": [],
                           "beams": [("a", "b", section)]})
    assert np.abs(K - K_fea).max() < 1e-12 * np.abs(K_fea).max()
    assert K[2, 2] < K[1, 1]  # the thin direction (height along z) bends more easily


def test_fea_oracle_beam_arm_at_configurations(robots):
    """beam_arm's frame model turned to sampled configurations (its tubes' spring frames turn
    with their links) agrees as at home."""
    from models.zoo import beam_arm

    robot = robots("beam_arm")
    for q in beam_arm.samples(np.random.default_rng(SEED), 2)["q"]:
        assert scaled_error(robot, robot.stiffness(q), fea.stiffness(beam_arm.frame_model(q=q))) < FEA_TOLERANCE
