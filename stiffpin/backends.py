"""The backends that compute the numeric core's batches: the NumPy reference and numba.

A robot holds one (``Robot(..., backend=None)``, ``robot.backend = "numpy"``; the default is
``"numba"`` where numba is installed and ``STIFFPIN_KERNELS`` is not ``numpy`` or ``0``, else
``"numpy"``). Both implement one small protocol, :class:`Backend`: each call computes what the
backend decides itself and hands back the rest, which the NumPy reference of
:mod:`stiffpin.methods` and :mod:`stiffpin.stiffness` then decides; so every decision and every
error is made in one place whatever the backend. The NumPy backend hands back every serial
chain's configuration (the reference is the whole computation); the numba backend computes the
well-conditioned ones in compiled lanes (:mod:`stiffpin.kernels.serial`).
"""

from __future__ import annotations

import functools
import os

import numpy as np

from stiffpin import kernels
from stiffpin import stiffness as sm
from stiffpin.exceptions import ConfigurationError

#: Every backend's name, the reference first.
NAMES = ("numpy", "numba")


class Backend:
    """The protocol: what a backend computes for the layers above it (see the module's text).

    Attributes
    ----------
    name: ``"numpy"`` or ``"numba"``.
    world_jacobians: whether :meth:`serial` takes the WORLD joint Jacobians of a chain's probe
        model (:attr:`stiffpin.chain.Chain.probe`, cheaper for Pinocchio than frame Jacobians).
    map_metrics: whether the map's rank-6 points take :mod:`stiffpin.kernels.metrics`.
    lanes_equilibria: whether a serial robot's batch of loaded equilibria starts in the compiled
        lanes (:func:`stiffpin.loaded.solve.lane_equilibria`).
    """

    name = ""
    world_jacobians = False
    map_metrics = False
    lanes_equilibria = False

    def serial(self, chain, J: np.ndarray, probe: np.ndarray | None = None, out: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The chain's ``auto`` stiffness from its model's frame Jacobians J (N, 6, nv) (with
        ``probe``: WORLD joint Jacobians of its probe model): K (N, 6, 6) and a status (N,),
        non-zero where the reference must decide (K is then undefined there).
        """
        raise NotImplementedError

    def serial_split(self, chain, J_theta: np.ndarray, J_q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`serial` from J_theta (N, 6, m) and J_q (N, 6, n_q)."""
        raise NotImplementedError

    def nullspace_complement(self, chain, J: np.ndarray, ik_v, positions, out=None) -> tuple[np.ndarray, np.ndarray]:
        """:func:`stiffpin.stiffness.nullspace_complement` of a leg from its chain model's
        Jacobians J (N, 6, nv), A = J[:, :, ik_v], the passive joints at ``positions`` of A:
        K (N, 6, 6) and ok (N,) (False: the reference decides).
        """
        raise NotImplementedError

    def aggregate(self, K_legs: np.ndarray) -> np.ndarray:
        """Eq. (5) with every leg at the reference point: K_legs (G, N, 6, 6) -> (N, 6, 6)."""
        raise NotImplementedError

    def chain_potential(self, pot, qm: np.ndarray, qm_rest: np.ndarray, wrench: np.ndarray, gravity: float, hessian: bool):
        """A chain's loaded generalized force and Hessian: :meth:`stiffpin.loaded.potential.ChainPotential.evaluate`."""
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"<stiffpin backend {self.name!r}>"


class NumpyBackend(Backend):
    """The reference: NumPy across the batch (:mod:`stiffpin.methods`, :mod:`stiffpin.stiffness`)."""

    name = "numpy"

    def serial(self, chain, J, probe=None, out=None):
        return (np.empty((J.shape[0], 6, 6)) if out is None else out), np.ones(J.shape[0], np.int8)  # the reference decides every row

    def serial_split(self, chain, J_theta, J_q):
        return self.serial(chain, J_theta)

    def nullspace_complement(self, chain, J, ik_v, positions, out=None):
        K, ok = sm.nullspace_complement(J[:, :, chain.theta_index], chain.C_theta, J[:, :, list(ik_v)], positions)
        if out is not None:
            out[...] = K
            K = out
        return K, ok

    def aggregate(self, K_legs):
        return sm.aggregate(np.moveaxis(K_legs, 0, -3))

    def chain_potential(self, pot, qm, qm_rest, wrench, gravity, hessian):
        return pot.reference_evaluation(qm, qm_rest, wrench, gravity, hessian)


class NumbaBackend(Backend):
    """Compiled lanes (:mod:`stiffpin.kernels`); a single configuration is one lane."""

    name = "numba"
    world_jacobians = True
    map_metrics = True
    lanes_equilibria = True

    def serial(self, chain, J, probe=None, out=None):
        return chain.kernel.stiffness(J, probe if probe is not None else chain.kernel.no_probe, out)

    def serial_split(self, chain, J_theta, J_q):
        return chain.kernel.from_split(J_theta, J_q)

    def nullspace_complement(self, chain, J, ik_v, positions, out=None):
        from stiffpin.kernels import legs

        K = np.empty((J.shape[0], 6, 6)) if out is None else out
        ok = np.empty(J.shape[0], bool)
        others = np.array([i for i in range(len(ik_v)) if i not in positions], np.int64)
        # a Gough-like leg (one non-passive position of six) takes the one-column kernel
        kernel = legs.nullspace_complement if others.size == 1 and len(ik_v) == 6 else legs.nullspace_complement_general
        kernel(J, np.asarray(chain.theta_cols, np.int64), np.ascontiguousarray(chain.C_theta, float), np.asarray(ik_v, np.int64), others, K, ok)
        return K, ok

    def aggregate(self, K_legs):
        from stiffpin.kernels import legs

        total = np.empty(K_legs.shape[1:])
        legs.aggregate(K_legs, total)
        return total

    def chain_potential(self, pot, qm, qm_rest, wrench, gravity, hessian):
        return pot.compiled_evaluation(qm, qm_rest, wrench, gravity, hessian)


_BACKENDS = {"numpy": NumpyBackend(), "numba": NumbaBackend()}


@functools.cache
def _environment_default() -> str:
    value = os.environ.get(kernels.ENVIRONMENT, "").strip().lower()
    return "numpy" if value in ("numpy", "0") or not kernels.available() else "numba"


def default_name() -> str:
    """The backend a robot takes when none is given: ``"numba"`` where numba is installed and
    ``STIFFPIN_KERNELS`` is not ``numpy`` (or ``0``), else ``"numpy"``.
    """
    return _environment_default()


def get(name: str | Backend | None = None) -> Backend:
    """The backend named ``name`` (None: :func:`default_name`).

    Raises
    ------
    ConfigurationError: for an unknown name, or ``"numba"`` where numba is not installed.
    """
    if isinstance(name, Backend):
        return name
    key = default_name() if name is None else str(name).strip().lower()
    if key not in _BACKENDS:
        raise ConfigurationError(f"backend {name!r}: choose one of {', '.join(NAMES)} (or None for the default, {default_name()!r})")
    if key == "numba" and not kernels.available():
        raise ConfigurationError("backend 'numba': numba is not installed; pip install numba, or use backend='numpy'")
    return _BACKENDS[key]


__all__ = ["NAMES", "Backend", "NumbaBackend", "NumpyBackend", "default_name", "get"]
