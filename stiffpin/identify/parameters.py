"""The parameters of an identification: which entries of the springs' compliance are estimated.

A parameter is one entry of a chain's compliance C_theta = K_theta^-1 (block diagonal, eq. (2)):
a joint spring's compliance [rad/(N·m) or m/N], a diagonal entry of a link spring's 6x6
compliance in its spring frame's axes (order tx ty tz rx ry rz), or, for a link spring asked
``full``, also its 15 off-diagonal entries (a symmetric matrix: 21 parameters). Entries not
estimated keep the robot's values.

How parameters are named (``parameters=`` / ``--parameters``):

- ``JOINT``: a joint spring;
- ``SPRING`` or ``SPRING:diagonal``: a link spring's 6 diagonal entries (the off-diagonal ones of
  the robot's own compliance are kept);
- ``SPRING:full``: its 21 entries;
- ``SPRING.tz``: one diagonal entry.

Default: every spring on the robot's chains, joint springs and link springs' diagonals.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stiffpin.exceptions import ConfigurationError, NameNotFound

AXES = ("tx", "ty", "tz", "rx", "ry", "rz")


@dataclass(frozen=True)
class Parameter:
    """One estimated entry of a spring's compliance.

    name: ``elbow_joint``, ``upper_arm_tube.tz`` (diagonal) or ``upper_arm_tube.tx_ry`` (off-diagonal).
    spring: the spring's name; kind: ``"joint"`` or ``"link"``.
    chain: the index of the chain (a parallel robot's leg) it belongs to.
    row, col: the entry in that chain's C_theta (row <= col).
    unit: its unit, e.g. ``rad/(N·m)``.
    """

    name: str
    spring: str
    kind: str
    chain: int
    row: int
    col: int
    unit: str

    @property
    def diagonal(self) -> bool:
        return self.row == self.col


def _unit(robot, kind: str, spring: str, a: int, b: int) -> str:
    from stiffpin.limits import joint_kind

    if kind == "joint":
        return "m/N" if joint_kind(robot.model, spring) == "prismatic" else "rad/(N·m)"
    left = "m" if a < 3 else "rad"
    right = "N" if b < 3 else "(N·m)"
    return f"{left}/{right}"


def parameters_of(robot, names=None) -> tuple[Parameter, ...]:
    """The parameters ``names`` asks for (default: every spring, link springs by their diagonal).

    Raises
    ------
    NameNotFound: for a name that is no spring of the robot (the springs are listed).
    ConfigurationError: for a passive joint, a form other than ``:diagonal``/``:full``, or a
        parameter named twice.
    """
    chains = list(robot.chains.values())
    where: dict[str, tuple[int, list[int], str]] = {}  # spring -> (chain, its columns in C_theta, kind)
    for c, chain in enumerate(chains):
        for col, coord in enumerate(chain.coordinates):
            entry = where.setdefault(coord.spring, (c, [], coord.kind))
            entry[1].append(col)
    passive = {p.name for p in robot.annotations.passive_joints}
    if names is None:
        names = list(where)
    if isinstance(names, str):
        names = [names]
    out: list[Parameter] = []
    seen = {}
    for raw in names:
        text = str(raw).strip()
        spring, form = text, None
        if ":" in text:
            spring, _, form = text.partition(":")
        axis = None
        if spring not in where and "." in spring:
            base, _, axis = spring.rpartition(".")
            if base in where:
                spring = base
            else:
                axis = None
        if spring not in where:
            if spring in passive:
                raise ConfigurationError(f"parameter {text!r}: {spring!r} is a passive joint (zero stiffness): it has no compliance to identify")
            raise NameNotFound("spring", spring, list(where), where=f"{robot.path}: the parameters to identify")
        c, cols, kind = where[spring]
        if kind == "joint":
            if form or axis:
                raise ConfigurationError(f"parameter {text!r}: {spring!r} is a joint spring, one compliance; name it alone")
            entries = [(cols[0], cols[0])]
        elif axis is not None:
            if form or axis not in AXES:
                raise ConfigurationError(f"parameter {text!r}: name one of the spring's axes {', '.join(AXES)} (SPRING.tz), or SPRING:diagonal, SPRING:full")
            k = AXES.index(axis)
            entries = [(cols[k], cols[k])]
        elif form in (None, "diagonal"):
            entries = [(i, i) for i in cols]
        elif form == "full":
            entries = [(cols[a], cols[b]) for a in range(6) for b in range(a, 6)]
        else:
            raise ConfigurationError(f"parameter {text!r}: the form {form!r} is unknown; give SPRING (its diagonal), SPRING:diagonal or SPRING:full")
        for r, col in entries:
            if kind == "joint":
                name = spring
            else:
                a, b = cols.index(r), cols.index(col)
                name = f"{spring}.{AXES[a]}" if a == b else f"{spring}.{AXES[a]}_{AXES[b]}"
            if name in seen:
                raise ConfigurationError(f"parameter {name!r} is asked twice ({seen[name]!r} and {text!r}); name it once")
            seen[name] = text
            a, b = (0, 0) if kind == "joint" else (cols.index(r), cols.index(col))
            out.append(Parameter(name, spring, kind, c, r, col, _unit(robot, kind, spring, a, b)))
    if not out:
        raise ConfigurationError(f"{robot.path}: no parameter to identify; name springs with parameters= (--parameters)")
    return tuple(out)


def model_values(robot, parameters) -> np.ndarray:
    """The robot's own values of ``parameters`` (its compliances), shape (P,)."""
    chains = list(robot.chains.values())
    return np.array([chains[p.chain].C_theta[p.row, p.col] for p in parameters])


def compliance_blocks(robot, parameters, values) -> list[np.ndarray]:
    """Each chain's C_theta with the parameters' entries set to ``values`` (the rest the robot's)."""
    blocks = [chain.C_theta.copy() for chain in robot.chains.values()]
    for p, v in zip(parameters, values):
        blocks[p.chain][p.row, p.col] = v
        blocks[p.chain][p.col, p.row] = v
    return blocks


def scales(robot, parameters) -> np.ndarray:
    """A scale per parameter [its unit]: the robot's value of a diagonal entry, sqrt(C_ii C_jj)
    of an off-diagonal one. The estimation runs in these units, so that rank and steps do not
    depend on mixing rad/(N·m) with m/N.
    """
    chains = list(robot.chains.values())
    out = []
    for p in parameters:
        C = chains[p.chain].C_theta
        out.append(np.sqrt(abs(C[p.row, p.row] * C[p.col, p.col])))
    return np.array(out)
