"""IdentificationResult: the estimates, their uncertainty and identifiability, as one object."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from stiffpin.identify.fit import Z95


@dataclass(frozen=True)
class EstimatedParameter:
    """One parameter's estimate.

    name: ``elbow_joint``, ``upper_arm_tube.tz``, ``upper_arm_tube.tx_ry``; spring: its spring.
    compliance: the estimate [unit], None where the parameter is not identifiable alone (see
        :attr:`IdentificationResult.unidentifiable`); std: its standard error; ci95: (lo, hi).
    model: the robot's value before the identification [unit].
    value: what :meth:`IdentificationResult.write_annotations` writes: the estimate, or for a
        parameter not identifiable alone the split of its combination nearest the robot's values.
    """

    name: str
    spring: str
    unit: str
    compliance: float | None
    std: float | None
    ci95: tuple | None
    model: float
    value: float

    @property
    def identifiable(self) -> bool:
        return self.compliance is not None

    def as_dict(self) -> dict:
        return {"name": self.name, "compliance": self.compliance, "std": self.std, "ci95": None if self.ci95 is None else list(self.ci95),
                "unit": self.unit, "model": self.model}


@dataclass(frozen=True)
class Combination:
    """Parameters the measurements cannot separate, and what they do identify.

    parameters: their names; combinations: the identifiable linear combinations of them, each
    ``{"coefficients": {name: a}, "text": "c_a + c_b", "compliance", "std", "ci95"}`` (none: the
    parameters have no effect on these measurements); note: one sentence saying so.
    """

    parameters: tuple
    combinations: tuple
    note: str

    def as_dict(self) -> dict:
        return {"parameters": list(self.parameters), "combinations": [dict(c) for c in self.combinations], "note": self.note}


@dataclass(frozen=True)
class IdentificationResult:
    """The spring compliances identified from measured deflections.

    parameters: one :class:`EstimatedParameter` per parameter asked.
    rank: the rank of the (scaled) weighted observation matrix; ``len(parameters)`` when every
        parameter is identifiable.
    unidentifiable: the :class:`Combination` s the data cannot separate.
    chi2: sum of the squared weighted residuals; dof: residual degrees of freedom (rows - rank).
    covariance: array, shape (P, P) [units of the parameters], on the identifiable subspace.
    method: ``"linear least squares"`` (a serial chain) or ``"Levenberg-Marquardt"``.
    source: the measurements' file; n_experiments, n_targets: the table's size.
    notes: what the estimates cannot be written as (a compliance that is not positive, a link
        spring's block that is not positive definite): :meth:`write_annotations` changes them so.
    """

    parameters: tuple
    rank: int
    unidentifiable: tuple
    chi2: float
    dof: int
    covariance: np.ndarray = field(repr=False)
    method: str = ""
    source: str = ""
    n_experiments: int = 0
    n_targets: int = 0
    iterations: int = 0
    robot: object = field(default=None, repr=False, compare=False)
    singular_values: np.ndarray = field(default=None, repr=False)
    #: The :class:`~stiffpin.identify.parameters.Parameter` s, in the order of :attr:`parameters`.
    specs: tuple = field(default=(), repr=False)
    notes: tuple = ()

    @property
    def values(self) -> np.ndarray:
        """Every parameter's value written to the annotations, shape (P,) [SI]."""
        return np.array([p.value for p in self.parameters])

    @property
    def chi2_probability(self) -> float:
        """P(chi2 >= the one found) for a model that fits and deviations that are right (near 0: it does not)."""
        from scipy.special import gammaincc  # chi2's survival function, without importing scipy.stats (2 s)

        return float(gammaincc(self.dof / 2, self.chi2 / 2)) if self.dof > 0 else float("nan")

    def parameter(self, name: str) -> EstimatedParameter:
        for p in self.parameters:
            if p.name == name:
                return p
        from stiffpin.exceptions import NameNotFound

        raise NameNotFound("parameter", name, [p.name for p in self.parameters])

    def as_dict(self) -> dict:
        """The JSON object of ``stiffpin identify --json`` (compliances in SI)."""
        return {
            "parameters": [p.as_dict() for p in self.parameters],
            "rank": self.rank,
            "unidentifiable": [c.as_dict() for c in self.unidentifiable],
            "chi2": self.chi2,
            "dof": self.dof,
            "chi2_probability": None if math.isnan(self.chi2_probability) else self.chi2_probability,
            "method": self.method,
            "experiments": self.n_experiments,
            "targets": self.n_targets,
            "source": self.source,
            "notes": list(self.notes),
        }

    def write_annotations(self, path, *, data: str | None = None):
        """Write an annotation file naming its robot with the identified values (atomically).

        Joint springs get ``stiffness=`` 1/c; an identified link spring gets its whole compliance
        ``<compliance matrix=...>`` (a full estimate projected onto the positive semidefinite
        matrices first). A comment before each gives the estimate, its standard error and 95 %
        interval; the file's first comment gives the data, the rank, chi2 and the combinations
        that were not identifiable. See :func:`stiffpin.identify.annotation.write_identified`.

        Returns
        -------
        list of str: what had to be changed to write a valid file (also in its comments).
        """
        from stiffpin.identify.annotation import write_identified

        return write_identified(self, path, data=data)

    def __str__(self) -> str:
        from stiffpin.identify.report import result_table

        return result_table(self)

    def __repr__(self) -> str:
        return (f"<IdentificationResult: {len(self.parameters)} parameters, rank {self.rank}, {len(self.unidentifiable)} unidentifiable group(s), "
                f"chi2 {self.chi2:.4g} on {self.dof} dof>")


def interval(value: float, std: float) -> tuple:
    return (value - Z95 * std, value + Z95 * std)
