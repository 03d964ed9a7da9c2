"""The result of a loaded equilibrium: the loaded state and its tangent stiffness."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from stiffpin.analysis import ComplianceResult, StiffnessResult
from stiffpin.loaded.stability import CriticalLoad


@dataclass(frozen=True)
class LoadedResult:
    """A robot in static equilibrium under an endpoint wrench (and gravity).

    Attributes
    ----------
    frame: the endpoint (a parallel robot's platform frame).
    wrench: array, shape (6,) [N, N·m], applied at the endpoint's origin in world-aligned axes,
        a dead load (its direction stays fixed in the world as the robot deflects).
    gravity: the factor on the model's gravity (0: none, 1: the URDF's inertials under g).
    commands: array, shape (nq,), the commanded configuration (user q; springs at rest).
    configuration: array, shape (nq,), the loaded joint values (user q).
    placement: array, shape (4, 4), the loaded endpoint in the world.
    unloaded_placement: array, shape (4, 4), the endpoint at the commands, unloaded.
    deflection: array, shape (6,) [m, rad], the twist from the unloaded to the loaded endpoint:
        (p - p0, log3(R R0^T)), world-aligned axes.
    spring_deflections: {spring coordinate label: deflection [rad or m]} (a link spring's six
        coordinates are its log6, linear then angular, in the spring frame).
    passive_motions: {passive joint: motion from its given value [rad or m]}.
    tangent_stiffness: array, shape (6, 6), dF/dt at the equilibrium, world-aligned axes at the
        loaded endpoint [N/m, N/rad, N·m/m, N·m/rad]. Symmetric for forces and gravity; a dead
        moment makes it non-symmetric (a constant couple in 3-D is not conservative). Where the
        springs leave twists rigid (``rigid_motions``) it is the stiffness on the twists they
        span (zero on the wrenches the rigid twists carry as reactions).
    tangent_compliance: array, shape (6, 6) [m/N, rad/N, m/(N·m), rad/(N·m)], dt/dF at the
        equilibrium; None where the loaded robot has free motions. Its null space is the rigid twists.
    rigid_motions: array, shape (6, k) [m, rad], unit twists the endpoint cannot follow (k = 0:
        none), world-aligned axes at the loaded endpoint.
    tangent: what the tangent tells: a :class:`StiffnessResult` of the symmetric tangent stiffness
        (rank, free motions, principal stiffnesses) where no twist is rigid, a
        :class:`~stiffpin.analysis.ComplianceResult` of the tangent compliance where some are,
        None where twists are rigid and motions free at once; unloaded: the same at the commands
        without load (the paper's stiffness, or its compliance).
    stability: ``"stable"``, ``"neutral"`` (free motions, nothing negative) or ``"unstable"``
        (buckled: the loaded Hessian is not positive semi-definite).
    smallest_eigenvalue: of the symmetric loaded Hessian, coordinates in scaled units [N·m].
    critical_load_factor: the smallest factor on the load (wrench and gravity together) at
        which the equilibrium on the loading path loses stability; ``inf`` when none up to the
        search's end, None when not computed. ``critical``: its
        :class:`~stiffpin.loaded.stability.CriticalLoad` (bracket, kind, method).
    limit_violations: {joint: (value, lower, upper)} [rad or m], the joints of the loaded
        configuration outside their limits (empty: none); the equilibrium is still the model's.
    iterations: Newton iterations in all; load_steps: load increments taken.
    """

    frame: str
    wrench: np.ndarray
    gravity: float
    commands: np.ndarray
    configuration: np.ndarray
    placement: np.ndarray
    unloaded_placement: np.ndarray
    deflection: np.ndarray
    spring_deflections: dict
    passive_motions: dict
    tangent_stiffness: np.ndarray
    tangent: StiffnessResult | ComplianceResult | None
    unloaded: StiffnessResult | ComplianceResult | None
    stability: str
    smallest_eigenvalue: float
    critical_load_factor: float | None = None
    iterations: int = 0
    load_steps: int = 0
    extra: dict = field(default_factory=dict, compare=False)
    tangent_compliance: np.ndarray | None = None
    rigid_motions: np.ndarray = field(default_factory=lambda: np.zeros((6, 0)))
    critical: CriticalLoad | None = None
    limit_violations: dict = field(default_factory=dict)

    @property
    def stable(self) -> bool:
        """Whether the equilibrium is stable (neutral counts: no negative stiffness)."""
        return self.stability != "unstable"

    @property
    def translation(self) -> float:
        """|deflection[:3]| [m], the endpoint's sag."""
        return float(np.linalg.norm(self.deflection[:3]))

    def as_dict(self) -> dict:
        """A JSON-ready summary (SI units)."""
        crit = self.critical_load_factor
        return {
            "frame": self.frame, "wrench": self.wrench.tolist(), "gravity": self.gravity,
            "position": self.placement[:3, 3].tolist(), "rotation": self.placement[:3, :3].tolist(),
            "deflection": self.deflection.tolist(), "q": self.configuration.tolist(), "commands": self.commands.tolist(),
            "spring_deflections": dict(self.spring_deflections), "passive_motions": dict(self.passive_motions),
            "tangent_stiffness": self.tangent_stiffness.tolist(), "tangent_rank": None if self.tangent is None else self.tangent.rank,
            "tangent_compliance": None if self.tangent_compliance is None else self.tangent_compliance.tolist(),
            "rigid_motions": self.rigid_motions.T.tolist(), "critical": None if self.critical is None else self.critical.as_dict(),
            "limit_violations": {k: list(v) for k, v in self.limit_violations.items()},
            "stability": self.stability, "smallest_eigenvalue": self.smallest_eigenvalue,
            "critical_load_factor": None if crit is None or not np.isfinite(crit) else crit,
            "unloaded_stiffness": np.asarray(self.unloaded.stiffness).tolist() if isinstance(self.unloaded, StiffnessResult) else None,
            "iterations": self.iterations, "load_steps": self.load_steps,
            **({"tcp": list(self.extra["tcp"])} if "tcp" in self.extra else {}),
        }

    def describe(self) -> str:
        """A short text report: the loaded state, then the two stiffness matrices side by side."""
        from stiffpin.report import tool_offset_line

        mm = 1e3 * self.deflection[:3]
        tcp = self.extra.get("tcp")
        where = self.frame if tcp is None else f"the tool point of {self.frame}"
        lines = [
            f"loaded equilibrium of {where}: wrench {tuple(float(w) for w in self.wrench)} [N, N·m] (world axes, dead load)"
            + (f", gravity x{self.gravity:g}" if self.gravity else ""),
            *([] if tcp is None else ["  " + tool_offset_line(tcp)]),
            f"  deflection  dx dy dz = {mm[0]:.6g} {mm[1]:.6g} {mm[2]:.6g} mm   (|d| = {1e3 * self.translation:.6g} mm)",
            "              rx ry rz = " + " ".join(f"{1e3 * r:.6g}" for r in self.deflection[3:]) + " mrad",
            "  loaded position      = " + " ".join(f"{x:.9g}" for x in self.placement[:3, 3]) + " m",
            f"  stability: {self.stability} (smallest loaded Hessian eigenvalue {self.smallest_eigenvalue:.4g} N·m, scaled)",
        ]
        if self.critical is not None:
            lines.append(f"  critical load factor: {self.critical.describe()}")
        if self.rigid_motions.shape[1]:
            lines.append(f"  {self.rigid_motions.shape[1]} twist(s) rigid: the springs do not span them, the load along them is carried as reactions")
        for joint, (value, lo, hi) in self.limit_violations.items():
            lines.append(f"  WARNING: joint {joint!r} = {value:.6g} is outside its limits [{lo:.6g}, {hi:.6g}] at the loaded equilibrium")
        if self.stability == "unstable":
            lines.append("  WARNING: the loaded equilibrium is unstable (buckling or snap-through): the tangent stiffness is not positive definite")
        if self.passive_motions:
            lines.append("  passive motions: " + ", ".join(f"{k} {v:.6g}" for k, v in self.passive_motions.items()))
        for tip, w in self.extra.get("leg_wrenches", {}).items():
            lines.append(f"  leg {tip} carries " + " ".join(f"{x:.4g}" for x in w) + " [N, N·m]")
        biggest = sorted(self.spring_deflections.items(), key=lambda kv: -abs(kv[1]))[:4]
        if biggest:
            lines.append("  largest spring deflections: " + ", ".join(f"{k} {v:.4g}" for k, v in biggest))
        lines.append("")
        if isinstance(self.unloaded, StiffnessResult):
            lines.append(f"  {'tangent stiffness (loaded)':<62}  unloaded stiffness")
            pairs = zip(self.tangent_stiffness, np.asarray(self.unloaded.stiffness))
        elif self.tangent_compliance is not None:
            lines.append(f"  {'tangent compliance (loaded)':<62}  " + ("unloaded compliance" if self.unloaded is not None else ""))
            pairs = zip(self.tangent_compliance, np.asarray(self.unloaded.compliance) if self.unloaded is not None else [()] * 6)
        else:
            lines.append("  tangent stiffness (loaded), on the twists the springs span")
            pairs = ((row, ()) for row in self.tangent_stiffness)
        for a, b in pairs:
            lines.append("  " + " ".join(f"{x:>10.4g}" for x in a) + "  " + " ".join(f"{x:>10.4g}" for x in b))
        return "\n".join(lines)
