"""The configuration spaces of a robot and the maps between them, in one owner.

Three coordinate vectors describe one configuration, each in Pinocchio's q order of a model:

- **user**: q of ``robot.model``, the URDF as written: what users give and get back.
- **compliant**: q of ``robot.compliant_model``, the user's joints plus a free-flyer (7
  coordinates) at every link spring; springs at rest are the free-flyers' identity.
- **chain**: q of one chain's own model, the compliant model with every joint off the chain
  locked (a parallel robot's leg); :class:`ChainSpace` places it in the other two.

Every map takes a batch, shape (N, size), and is a gather or a scatter of index arrays built
once: no other module keeps index maps between these spaces.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


class ConfigurationSpaces:
    """The user and compliant spaces of one robot, and a :class:`ChainSpace` per chain.

    Parameters
    ----------
    model: the URDF as written (user q).
    compliant_model: the same with the link springs' free-flyers inserted (compliant q).
    """

    def __init__(self, model: pin.Model, compliant_model: pin.Model):
        self.model, self.compliant_model = model, compliant_model
        rest = pin.neutral(compliant_model)
        rest.setflags(write=False)
        #: The compliant q of the user's zero configuration, springs at rest, shape (compliant nq,).
        self.compliant_rest = rest
        src, dst = [], []
        for jid in range(1, model.njoints):
            j = model.joints[jid]
            cj = compliant_model.joints[compliant_model.getJointId(model.names[jid])]
            src.extend(range(j.idx_q, j.idx_q + j.nq))
            dst.extend(range(cj.idx_q, cj.idx_q + cj.nq))
        #: Compliant q index of each user q entry, shape (nq,).
        self.user_in_compliant = np.array(dst, dtype=int)
        self._user_order = np.array(src, dtype=int)

    @property
    def nq(self) -> int:
        """Size of the user q."""
        return self.model.nq

    def compliant_from_user(self, Q: np.ndarray) -> np.ndarray:
        """Compliant configurations from user ones, springs at rest: (N, nq) -> (N, compliant nq)."""
        Qc = np.broadcast_to(self.compliant_rest, (Q.shape[0], self.compliant_rest.size)).copy()
        Qc[:, self.user_in_compliant] = Q[:, self._user_order]
        return Qc

    def user_from_compliant(self, Qc: np.ndarray) -> np.ndarray:
        """User configurations from compliant ones (the springs' coordinates dropped): (N, compliant nq) -> (N, nq)."""
        Q = np.zeros((Qc.shape[0], self.nq))
        Q[:, self._user_order] = Qc[:, self.user_in_compliant]
        return Q

    def user_index(self, joint: str) -> int:
        """Index of a 1-coordinate joint's value in the user q."""
        return int(self.model.joints[self.model.getJointId(joint)].idx_q)

    def compliant_index(self, joint: str) -> int:
        """Index of a 1-coordinate joint's value in the compliant q."""
        return int(self.compliant_model.joints[self.compliant_model.getJointId(joint)].idx_q)

    def chain(self, chain_model: pin.Model) -> ChainSpace:
        """The chain space of a model reduced from the compliant one (joints matched by name)."""
        return ChainSpace(self, chain_model)


class ChainSpace:
    """Where a chain model's q sits in the compliant and the user q.

    Attributes
    ----------
    compliant_index: array, shape (chain nq,), the compliant q entry of each chain q entry.
    """

    def __init__(self, spaces: ConfigurationSpaces, chain_model: pin.Model):
        cmodel = spaces.compliant_model
        self.model = chain_model
        src = []
        for jid in range(1, chain_model.njoints):
            cj = cmodel.joints[cmodel.getJointId(chain_model.names[jid])]
            src.extend(range(cj.idx_q, cj.idx_q + cj.nq))
        self.compliant_index = np.array(src, dtype=int)
        # The chain q from the user q in one gather: user -> compliant -> chain.
        user_of_compliant = np.full(cmodel.nq, -1)
        user_of_compliant[spaces.user_in_compliant] = np.arange(spaces.nq)
        user_index = user_of_compliant[self.compliant_index]
        self._rest = np.array(spaces.compliant_rest[self.compliant_index])
        self._from_user_dst = np.flatnonzero(user_index >= 0)  # chain q entries that come from the user's q
        self._from_user_src = user_index[self._from_user_dst]

    @property
    def nq(self) -> int:
        """Size of the chain q."""
        return self.model.nq

    def from_compliant(self, Qc: np.ndarray) -> np.ndarray:
        """Chain configurations from compliant ones: (N, compliant nq) -> (N, chain nq)."""
        return Qc[:, self.compliant_index]

    def into_compliant(self, Qc: np.ndarray, Qm: np.ndarray) -> None:
        """Write chain configurations into compliant ones, in place: Qc (N, compliant nq) <- Qm (N, chain nq)."""
        Qc[:, self.compliant_index] = Qm

    def from_user(self, Q: np.ndarray) -> np.ndarray:
        """Chain configurations from user ones, springs at rest: (..., nq) -> (..., chain nq)."""
        Q = np.asarray(Q)
        if Q.ndim == 1:  # one configuration: no broadcast machinery (a planner's inner loop)
            Qm = self._rest.copy()
        else:
            Qm = np.broadcast_to(self._rest, Q.shape[:-1] + self._rest.shape).copy()
        Qm[..., self._from_user_dst] = Q[..., self._from_user_src]
        return Qm
