"""The configuration spaces' maps: user <-> compliant <-> chain <-> IK, checked against Pinocchio's
own joint bookkeeping (names and idx_q), on robots with link springs, continuous joints and legs."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import stiffpin

MODELS = Path(__file__).resolve().parent.parent / "models"
ROBOTS = ["planar_arm.urdf", "gough_b.urdf", "planar_3rpr.urdf", "ur5.stiffpin.xml"]


def _random_q(model: pin.Model, rng) -> np.ndarray:
    """A seeded random q: each 1-coordinate joint in [-1, 1], a continuous joint as (cos, sin)."""
    q = np.empty(model.nq)
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        if j.nq == 1:
            q[j.idx_q] = rng.uniform(-1, 1)
        else:
            a = rng.uniform(-np.pi, np.pi)
            q[j.idx_q : j.idx_q + 2] = np.cos(a), np.sin(a)
    return q


@pytest.mark.parametrize("name", ROBOTS)
def test_user_and_compliant_spaces_agree_joint_by_joint(name):
    robot = stiffpin.load(MODELS / name)
    spaces = robot.spaces
    rng = np.random.default_rng(0)
    Q = np.stack([_random_q(robot.model, rng) for _ in range(5)])
    Qc = spaces.compliant_from_user(Q)
    assert Qc.shape == (5, robot.compliant_model.nq)
    for jid in range(1, robot.model.njoints):
        name_j = robot.model.names[jid]
        j, cj = robot.model.joints[jid], robot.compliant_model.joints[robot.compliant_model.getJointId(name_j)]
        np.testing.assert_array_equal(Qc[:, cj.idx_q : cj.idx_q + cj.nq], Q[:, j.idx_q : j.idx_q + j.nq])
    # the springs' free-flyers at rest (identity), the round trip exact
    np.testing.assert_array_equal(spaces.user_from_compliant(Qc), Q)
    for ls in robot.annotations.link_springs:
        fj = robot.compliant_model.joints[robot.compliant_model.getJointId("stiffpin_spring__" + ls.name)]
        np.testing.assert_array_equal(Qc[:, fj.idx_q : fj.idx_q + 7], np.tile([0, 0, 0, 0, 0, 0, 1.0], (5, 1)))


@pytest.mark.parametrize("name", ROBOTS)
def test_chain_space_gathers_the_chain_models_joints(name):
    robot = stiffpin.load(MODELS / name)
    rng = np.random.default_rng(1)
    Q = np.stack([_random_q(robot.model, rng) for _ in range(5)])
    Qc = robot.spaces.compliant_from_user(Q)
    for chain in robot.chains.values():
        space = chain.space
        Qm = space.from_user(Q)
        np.testing.assert_array_equal(Qm, space.from_compliant(Qc))
        np.testing.assert_array_equal(space.from_user(Q[0]), Qm[0])  # one configuration as well as a batch
        for jid in range(1, chain.model.njoints):
            jm = chain.model.joints[jid]
            cj = robot.compliant_model.joints[robot.compliant_model.getJointId(chain.model.names[jid])]
            np.testing.assert_array_equal(Qm[:, jm.idx_q : jm.idx_q + jm.nq], Qc[:, cj.idx_q : cj.idx_q + cj.nq])
        back = np.zeros_like(Qc)
        space.into_compliant(back, Qm)
        np.testing.assert_array_equal(back[:, space.compliant_index], Qc[:, space.compliant_index])
