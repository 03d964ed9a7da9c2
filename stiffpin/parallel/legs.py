"""The legs of a parallel robot: which joints, springs and tip each has, and which legs are alike.

Section III of the reference paper: a parallel robot is written as a URDF tree whose legs each
branch from the base and end in a tip link; the ``<platform>`` annotation names the tips. Each
leg is a serial :class:`~stiffpin.chain.Chain` to its tip with the leg's passive joints in it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stiffpin.compliant import frame_id
from stiffpin.exceptions import AnnotationError


@dataclass(frozen=True)
class Leg:
    """One leg of a parallel robot: its chain to the tip and the joints it moves.

    ``joints`` are every moving joint on the leg; ``ik_joints`` the annotated ones (sprung or
    passive), the kinematics' unknowns: a rigid (unannotated) joint never moves.
    ``v_cols``/``q_cols`` index the annotated joints in the compliant model's velocity and
    configuration; ``ik_v``/``ik_q`` index them in the leg chain's own (reduced) model;
    ``frame_id`` is the tip's frame in the compliant model; ``mode`` the working mode the
    ``<leg mode="...">`` annotation asks for (None: the reference's).
    """

    tip: str
    chain: object
    joints: tuple[str, ...]
    actuated: tuple[str, ...]
    v_cols: np.ndarray
    q_cols: np.ndarray
    ik_v: np.ndarray
    ik_q: np.ndarray
    frame_id: int
    ik_joints: tuple[str, ...] = ()
    mode: str | None = None


@dataclass(frozen=True)
class LegResult:
    """One leg at a configuration.

    q: {joint name: value [rad or m]} for the leg's joints.
    stiffness: array, shape (6, 6), the leg's K_C^(i) at the platform reference point (its tip).
    rank: its rank (a Gough leg: 1, along the leg).
    mode: its working mode, one ``+``/``-`` per mode function (:mod:`stiffpin.ik.modes`).
    """

    tip: str
    q: dict
    stiffness: np.ndarray
    rank: int
    mode: str = ""

    def __post_init__(self):
        stiffness = np.array(self.stiffness, dtype=float)
        stiffness.setflags(write=False)
        object.__setattr__(self, "stiffness", stiffness)

    def as_dict(self) -> dict:
        return {"tip": self.tip, "q": self.q, "stiffness": np.asarray(self.stiffness).tolist(), "rank": self.rank, "mode": self.mode}


def build_legs(robot) -> tuple[Leg, ...]:
    """The legs that the robot's ``<platform>`` names, checked: own joints, own springs, 1-dof joints.

    Every leg's chain is put on one characteristic length (their mean), so the legs' rank
    decisions agree and alike legs batch together.
    """
    annotations = robot.annotations
    platform = annotations.platform
    cmodel = robot.compliant_model
    sprung = {s.name for s in annotations.joint_springs}
    annotated = sprung | {p.name for p in annotations.passive_joints}
    modes = dict(getattr(platform, "modes", ()) or ())
    legs, owner, spring_owner = [], {}, {}
    for tip in platform.legs:
        chain = robot.chain(tip)
        for joint in chain.moving_joints:
            if joint in owner:
                raise AnnotationError(annotations.source, f'<leg tip="{tip}">', platform.line,
                                      f"shares moving joint {joint!r} with leg {owner[joint]!r}; legs must branch from the base with joints of their own")
            owner[joint] = tip
        # A spring on a link two legs share would be counted once per leg by eq. (5).
        for spring in chain.springs:
            if spring in spring_owner:
                raise AnnotationError(annotations.source, f'<leg tip="{tip}">', platform.line,
                                      f"shares spring {spring!r} with leg {spring_owner[spring]!r}; put each spring on a link of one leg only")
            spring_owner[spring] = tip
        v_cols, q_cols, ik_v, ik_q = [], [], [], []
        ik_joints = tuple(j for j in chain.moving_joints if j in annotated)
        for joint in ik_joints:
            j = cmodel.joints[cmodel.getJointId(joint)]
            if j.nv != 1 or j.nq not in (1, 2):
                raise AnnotationError(annotations.source, f'<leg tip="{tip}">', platform.line,
                                      f"joint {joint!r} is not a 1-dof revolute, continuous or prismatic joint; legs need such joints for their kinematics")
            v_cols.append(j.idx_v)
            q_cols.append(j.idx_q)
            jm = chain.model.joints[chain.model.getJointId(joint)]
            ik_v.append(jm.idx_v)
            ik_q.append(jm.idx_q)
        legs.append(Leg(tip, chain, chain.moving_joints, tuple(j for j in chain.moving_joints if j in sprung),
                        np.array(v_cols, dtype=int), np.array(q_cols, dtype=int), np.array(ik_v, dtype=int), np.array(ik_q, dtype=int),
                        frame_id(cmodel, tip), ik_joints, modes.get(tip)))
    common = float(np.mean([leg.chain.characteristic_length for leg in legs]))
    for leg in legs:
        leg.chain.set_characteristic_length(common)
    return tuple(legs)


def stiffness_groups(legs) -> list[list[Leg]]:
    """Legs whose chains share springs layout and stiffness, for one stacked stiffness call."""
    groups = {}
    for leg in legs:
        c = leg.chain
        key = (c.model.nv, tuple(c.theta_cols), tuple(c.q_cols), c.C_theta.tobytes(), c.characteristic_length)
        groups.setdefault(key, []).append(leg)
    return list(groups.values())
