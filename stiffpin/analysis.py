"""Analysis of a Cartesian stiffness matrix: rank, principal stiffnesses, free motions, deflection.

Rank and free motions are judged geometrically, not from the stiffness values: a chain's
stiffness is singular exactly along the twists its passive joints allow (Remark 3), and a
parallel robot's along the twists every leg allows. Both are decided on the wrenches the robot
resists (``wrench_basis``) in scaled units, with translations divided by the characteristic
length l, so that N/m and N·m/rad are compared on one scale and stiffness values from 1e-2 to
1e12 do not blur the rank. See the README's conventions.

The numbers come from the batched kernel :mod:`stiffpin.metrics`, called here with N = 1; the
workspace maps call it on chunks of grid points.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from stiffpin import metrics
from stiffpin import stiffness as sm
from stiffpin.exceptions import ConfigurationError, SingularityError
from stiffpin.metrics import MAX_WRENCH, RANK_RTOL, checked_wrench  # noqa: F401 (MAX_WRENCH: its old home, kept importable)
from stiffpin.screws import Screw, free_motion_screws, rigid_motion_screws
from stiffpin.spatial import axes_block, point_transfer, pose_to_coordinates, readonly, tool_offset


def chain_wrench_basis(J_theta: np.ndarray, C_theta: np.ndarray, J_q: np.ndarray, characteristic_length: float) -> np.ndarray:
    """The wrenches a serial chain resists: a basis of null(J_q^T), shape (6, 6 - rank J_q)."""
    W = sm.wrench_basis(J_q, sm.scaling(characteristic_length))
    keep = np.linalg.norm(W, axis=0) > 0
    return W[:, keep]


def passive_condition(J_q: np.ndarray, characteristic_length: float) -> float:
    """How close the passive joints are to a rank change: the condition number of their
    geometrically independent columns of J_q, scaled by l and each normalized to unit length.

    ``condition`` measures the stiffness itself; this measures the formulation. Near a
    configuration where the passive joints become dependent (a spherical wrist near gimbal lock)
    the stiffness is well conditioned but jumps there: its rank grows by one and one free motion
    disappears. A value near 1/``stiffpin.stiffness.GEOMETRIC_RTOL`` (1e9) means the rank
    decision is about to flip; 1 means orthogonal passive motions (or none).

    Parameters
    ----------
    J_q: array, shape (6, n_q), the passive-joint Jacobian (any axes) [m, 1].
    characteristic_length: l [m].

    Returns
    -------
    float, >= 1.
    """
    if J_q.shape[-1] == 0:
        return 1.0
    A = J_q / sm.scaling(characteristic_length)[:, None]
    A = A[:, sm.independent_columns(A)]
    A = A / np.linalg.norm(A, axis=0, keepdims=True)
    s = np.linalg.svd(A, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


@dataclass(frozen=True)
class StiffnessResult:
    """The stiffness at one configuration and what it tells.

    Attributes
    ----------
    stiffness: array, shape (6, 6) [N/m, N/rad, N·m/m, N·m/rad]: the wrench (fx, fy, fz, mx,
        my, mz) [N, N·m] per unit twist (dx, dy, dz, drx, dry, drz) [m, rad] of ``frame``, in
        world-aligned axes at its origin (``axes="world"``) or in its own axes (``"local"``).
    rank: number of independent wrenches the robot resists (6 = non-singular).
    free_motions: array, shape (6, 6 - rank), twists the robot follows with no resistance.
    wrench_basis: array, shape (6, rank), a basis of the wrenches the robot resists.
    method: the method that computed ``stiffness``.
    characteristic_length: the length l [m] used to scale rotations against translations.
    placement: array, shape (4, 4), the frame in the world.
    condition: condition number of the stiffness in scaled units over its non-singular part
        (from the factored compliance, so it stays finite wherever the stiffness exists).
    compliance_factor: array, shape (6, p) [m/sqrt(N), rad/sqrt(N·m)], H with H H^T the
        compliance on the resisted wrenches, in the result's axes: J_theta L (C_theta = L L^T)
        for a serial chain; every derived quantity (principal stiffnesses, deflection,
        compliance) is read from it.
    rigid_motions: array, shape (6, 0): a stiffness exists only where no twist is rigid (the
        engine raises :class:`~stiffpin.exceptions.SingularityError` naming them otherwise); see
        :class:`ComplianceResult` for the rigid twists of a compliance.
    extra: further facts; ``extra["passive_condition"]`` (see :func:`passive_condition`) tells
        how close the passive joints are to a rank change (for a parallel robot the worst leg's,
        and ``extra["leg_passive_condition"]`` each leg's).
    """

    stiffness: np.ndarray
    rank: int
    free_motions: np.ndarray
    wrench_basis: np.ndarray
    frame: str
    axes: str
    method: str
    characteristic_length: float
    placement: np.ndarray
    configuration: np.ndarray | None
    condition: float
    spring_labels: tuple = ()
    J_theta: np.ndarray | None = None
    J_q: np.ndarray | None = None
    K_theta: np.ndarray | None = None
    passive: tuple = ()
    wrench: np.ndarray | None = None
    legs: tuple = ()
    extra: dict = field(default_factory=dict, compare=False)
    compliance_factor: np.ndarray | None = None
    rigid_motions: np.ndarray = field(default_factory=lambda: readonly(np.zeros((6, 0))))

    @classmethod
    def build(cls, *, stiffness, wrench_basis, frame, axes, method, characteristic_length, placement,
              configuration=None, spring_labels=(), J_theta=None, J_q=None, K_theta=None, passive=(), wrench=None, legs=(), extra=None,
              compliance_factor=None):
        """Compute rank, free motions and condition, then freeze."""
        D = sm.scaling(characteristic_length)
        K = np.asarray(stiffness, float)
        U, ranks = metrics.wrench_spaces(np.asarray(wrench_basis, float)[None], D)
        wrenches, free = metrics.bases(U, ranks, D)
        rank = int(ranks[0])
        W, free = wrenches[0, :, :rank], free[0, :, : 6 - rank]
        if compliance_factor is None:
            compliance_factor = metrics.compliance_factor(K[None], U, ranks, D)[0]
        compliance_factor = np.asarray(compliance_factor, float)
        condition = float(metrics.factor_condition(compliance_factor[None], U, ranks, D)[0])
        if wrench is not None:
            wrench = checked_wrench(wrench)
        extra = dict(extra or {})
        if J_q is not None and "passive_condition" not in extra:
            extra["passive_condition"] = passive_condition(np.asarray(J_q, float), characteristic_length)
        return cls(
            stiffness=readonly(K), rank=rank, free_motions=readonly(free), wrench_basis=readonly(W), frame=frame,
            axes=axes, method=method, characteristic_length=float(characteristic_length), placement=readonly(placement),
            configuration=None if configuration is None else readonly(configuration), condition=condition,
            spring_labels=tuple(spring_labels), J_theta=None if J_theta is None else readonly(J_theta),
            J_q=None if J_q is None else readonly(J_q), K_theta=None if K_theta is None else readonly(K_theta),
            passive=tuple(passive), wrench=None if wrench is None else readonly(wrench), legs=tuple(legs), extra=extra,
            compliance_factor=readonly(compliance_factor),
        )

    # -- questions users ask ------------------------------------------------------------------

    @property
    def singular(self) -> bool:
        return self.rank < 6

    @property
    def origin(self) -> np.ndarray:
        """The reference point [m]: the frame's origin (in its own frame for local axes)."""
        return self.placement[:3, 3] if self.axes == "world" else np.zeros(3)

    def free_screws(self) -> list[Screw]:
        """The free motions as screw axes (direction, a point on the axis, pitch)."""
        return free_motion_screws(np.asarray(self.free_motions), self.origin, self.characteristic_length)

    @property
    def compliance(self) -> np.ndarray:
        """C = K^-1 [m/N, rad/N, m/(N·m), rad/(N·m)], shape (6, 6).

        From the factored compliance H H^T (``compliance_factor``): for a serial chain H = J_theta L
        with C_theta = L L^T, so C = J_theta K_theta^-1 J_theta^T (eq. (2)) keeps full accuracy when
        the springs span many decades; for a parallel robot the factor of K^-1.

        Raises
        ------
        SingularityError: when the stiffness is singular (rank < 6).
        """
        if self.singular:
            raise SingularityError(f"the stiffness has rank {self.rank}: no compliance exists ({'; '.join(s.describe() for s in self.free_screws())})")
        H = np.asarray(self.compliance_factor)
        C = H @ H.T
        return readonly(0.5 * (C + C.T))

    def principal_stiffnesses(self):
        """Eigen-decomposition of the stiffness in scaled units, read from the factored
        compliance (:func:`stiffpin.metrics.principal_stiffnesses`).

        Returns
        -------
        values: array, shape (6,), ascending, in scaled units [N·m per rad^2] (a translational
            stiffness k [N/m] appears as k l^2).
        twists: array, shape (6, 6), column i the (unit, scaled-length) twist of value i in SI.
        """
        D, U, ranks = self._spaces()
        values, twists = metrics.principal_stiffnesses(np.asarray(self.stiffness)[None], D, U, ranks, np.asarray(self.compliance_factor)[None])
        return values[0], twists[0]

    def translational_stiffness(self):
        """Principal translational stiffnesses [N/m] and directions, with rotations free.

        The stiffness felt by a pure force at the reference point: the Schur complement
        K_tt - K_tr K_rr^+ K_rt, read from the factored compliance (the inverse of its
        translational block off the free directions; 0 along free directions only, see
        :func:`stiffpin.metrics.schur_principal`). Returns (values ascending, shape (3,); directions, shape (3, 3) as columns).
        """
        values, directions = self._schur("translational")
        return values, directions

    def rotational_stiffness(self):
        """Principal rotational stiffnesses [N·m/rad] and axes, with translations free
        (K_rr - K_rt K_tt^+ K_tr). Returns (values ascending, shape (3,); axes as columns).
        """
        values, axes = self._schur("rotational")
        return values, axes

    def _spaces(self):
        D = sm.scaling(self.characteristic_length)
        U, ranks = metrics.wrench_spaces(np.asarray(self.wrench_basis)[None], D)
        return D, U, ranks

    def _schur(self, block: str):
        D, U, ranks = self._spaces()
        values, vectors = metrics.schur_principal(np.asarray(self.stiffness)[None], block, D, U, ranks, np.asarray(self.compliance_factor)[None])
        return values[0], vectors[0]

    def deflection(self, wrench=None) -> np.ndarray:
        """The twist [m, rad] under a wrench (fx, fy, fz, mx, my, mz) [N, N·m].

        For a singular stiffness the wrench must be one the robot resists; the twist is then
        defined up to the free motions and the one returned has no free-motion part.

        Raises
        ------
        SingularityError: when the wrench pushes along a free motion (the deflection is
            unbounded).
        """
        w = self._wrench(wrench)
        twists, unbounded = metrics.deflection(np.asarray(self.stiffness)[None], np.array([self.rank]), np.asarray(self.free_motions)[None], w,
                                               sm.scaling(self.characteristic_length), np.asarray(self.compliance_factor)[None])
        if unbounded[0]:
            raise SingularityError("the wrench pushes along a free motion: the deflection is unbounded (" + "; ".join(s.describe() for s in self.free_screws()) + ")")
        return twists[0]

    def _wrench(self, wrench) -> np.ndarray:
        if wrench is None and self.wrench is None:
            raise ConfigurationError("no wrench given: pass fx fy fz mx my mz [N, N·m]")
        return self.wrench if wrench is None else checked_wrench(wrench)

    def spring_deflections(self, wrench=None) -> dict:
        """Each spring coordinate's deflection theta = K_theta^-1 J_theta^T F (eq. (1)) and the
        energy it stores [J], under a wrench at the reference point. Serial chains only.
        """
        if self.J_theta is None:
            raise ConfigurationError("spring deflections are available for serial chains")
        w = self._wrench(wrench)
        self.deflection(w)  # refuses wrenches along a free motion
        J = np.asarray(self.J_theta, float)
        load = J.T @ w
        # A coordinate the wrench does not load, up to the dot product's round-off (16 eps of
        # sum |J_ik w_k|), takes none: it printed shares such as "1e-40 %" (issue 27).
        load = np.where(np.abs(load) <= 16 * np.finfo(float).eps * (np.abs(J).T @ np.abs(w)), 0.0, load)
        theta = np.linalg.solve(self.K_theta, load)
        energy = 0.5 * theta * (self.K_theta @ theta)
        return {label: (float(t), float(e)) for label, t, e in zip(self.spring_labels, theta, energy)}

    def spring_energy_shares(self, wrench=None) -> list[tuple[str, float]]:
        """Springs ranked by their share of the stored energy under the wrench (sums to 1)."""
        per = self.spring_deflections(wrench)
        by_spring: dict[str, float] = {}
        for label, (_, e) in per.items():
            by_spring[label.split(".")[0]] = by_spring.get(label.split(".")[0], 0.0) + e
        total = sum(by_spring.values())
        if total <= 0:
            return [(k, 0.0) for k in by_spring]
        return sorted(((k, v / total) for k, v in by_spring.items()), key=lambda kv: -kv[1])

    def spring_translation_shares(self, wrench=None) -> list[tuple[str, float]]:
        """Springs ranked by their part of the reference point's translation under the wrench.

        Spring s moves the point by d_s = J_theta[:3, s] theta_s (eq. (1)); its share is d_s's
        projection on the total translation d, d_s . d / |d|^2, so the shares sum to 1 (the passive
        joints' motion, the rest, is reported as ``"passive joints"``). A negative share is a
        spring whose deflection pulls the point back. Serial chains only.
        """
        per = self.spring_deflections(wrench)
        d = self.deflection(self._wrench(wrench))[:3]
        dd = float(d @ d)
        theta = np.array([t for t, _ in per.values()])
        moved = np.asarray(self.J_theta)[:3] * theta  # (3, m): each coordinate's translation
        by_spring: dict[str, float] = {}
        for label, column in zip(self.spring_labels, moved.T):
            name = label.split(".")[0]
            by_spring[name] = by_spring.get(name, 0.0) + (float(column @ d) / dd if dd > 0 else 0.0)
        if self.passive and dd > 0:
            by_spring["passive joints"] = 1.0 - sum(by_spring.values())
        return sorted(by_spring.items(), key=lambda kv: -kv[1])

    def at_point(self, point) -> StiffnessResult:
        """The whole result re-expressed at another point (eq. (6)), world-aligned axes.

        The robot is the same; only the reference point of twists and wrenches moves: the
        stiffness, the Jacobians, the wrench basis and (through them) the deflection, the
        principal stiffnesses and the free motions are those felt at ``point``. A wrench given
        with the result is taken as applied at ``point``.

        Parameters
        ----------
        point: array, shape (3,) [m], in the world frame.

        Returns
        -------
        :class:`StiffnessResult` whose ``placement`` has its origin at ``point`` (same axes) and
        whose ``extra["reference_point"]`` is ``point``; ``.stiffness`` is the shifted matrix.
        """
        if self.axes != "world":
            raise ConfigurationError("at_point needs a result in world-aligned axes")
        point = np.asarray(point, float)
        if point.shape != (3,) or not np.all(np.isfinite(point)):
            raise ConfigurationError(f"at_point takes a point (x, y, z) [m] in the world frame, got {point.tolist()!r}")
        placement = np.array(self.placement, float)
        placement[:3, 3] = point
        return self._moved_to(placement, {"reference_point": point.tolist()})

    def at_tool(self, tcp) -> StiffnessResult:
        """The result at a tool point fixed in the frame: ``tcp`` = (x, y, z) [m] or
        (x, y, z, roll, pitch, yaw) [m, rad] (URDF roll-pitch-yaw), or a 4x4 transform, giving
        the tool frame in the frame's axes. With ``axes="local"`` the result is in the tool
        frame's own axes.

        Returns
        -------
        :class:`StiffnessResult` at ``placement @ tcp``, ``extra["tcp"]`` = (x, y, z, roll, pitch, yaw).
        """
        offset = tool_offset(tcp, reach=self.characteristic_length)
        return self._moved_to(np.asarray(self.placement, float) @ offset, {"tcp": pose_to_coordinates(offset).tolist()})

    def _moved_to(self, placement: np.ndarray, extra: dict) -> StiffnessResult:
        """The same stiffness with the reference frame moved to ``placement`` (4x4, world)."""
        old = np.asarray(self.placement, float)
        # Twist at the new reference (in its axes) from the twist at the old one (in its axes):
        # X = B_new^T point_transfer(p_old - p_new) B_old (eq. (6)); world axes: B = I.
        if self.axes == "world":
            B_old = B_new = np.eye(6)
        else:
            B_old, B_new = axes_block(old[:3, :3]), axes_block(placement[:3, :3])
        X = B_new.T @ point_transfer(old[:3, 3] - placement[:3, 3]) @ B_old
        X_inv = B_old.T @ point_transfer(placement[:3, 3] - old[:3, 3]) @ B_new
        K = X_inv.T @ np.asarray(self.stiffness) @ X_inv
        legs = tuple(dataclasses.replace(leg, stiffness=X_inv.T @ np.asarray(leg.stiffness) @ X_inv) for leg in self.legs)
        return StiffnessResult.build(
            stiffness=0.5 * (K + K.T), wrench_basis=X_inv.T @ np.asarray(self.wrench_basis), frame=self.frame, axes=self.axes, method=self.method,
            characteristic_length=self.characteristic_length, placement=placement, configuration=self.configuration,
            spring_labels=self.spring_labels, J_theta=None if self.J_theta is None else X @ self.J_theta,
            J_q=None if self.J_q is None else X @ self.J_q, K_theta=self.K_theta, passive=self.passive, wrench=self.wrench, legs=legs,
            extra={**self.extra, **extra},
        )

    # -- reading it --------------------------------------------------------------------------

    def __str__(self) -> str:
        """The command line's table (``stiffpin analyze``)."""
        from stiffpin.report import format_result

        return format_result(self)

    def __repr__(self) -> str:
        where = self.frame + (" + tcp" if "tcp" in self.extra else "")
        cond = f"{self.condition:.3g}" if np.isfinite(self.condition) else "inf"
        tv, _ = self.translational_stiffness()
        rv, _ = self.rotational_stiffness()
        return (f"<StiffnessResult {where!r} ({self.axes} axes): rank {self.rank}, condition {cond}, method {self.method}, "
                f"translational {tv[0]:.4g}..{tv[-1]:.4g} N/m, rotational {rv[0]:.4g}..{rv[-1]:.4g} N·m/rad>")

    def _repr_html_(self) -> str:
        """For notebooks: the stiffness as an HTML table, then the rest of the report."""
        from stiffpin.report import format_html

        return format_html(self)

    def as_dict(self) -> dict:
        """A JSON-ready summary (SI units)."""
        tv, tdir = self.translational_stiffness()
        rv, rdir = self.rotational_stiffness()
        out = {
            "frame": self.frame,
            "axes": self.axes,
            "method": self.method,
            "stiffness": np.asarray(self.stiffness).tolist(),
            "rank": self.rank,
            "singular": self.singular,
            "condition": self.condition if np.isfinite(self.condition) else None,
            "characteristic_length": self.characteristic_length,
            "position": self.placement[:3, 3].tolist(),
            "rotation": self.placement[:3, :3].tolist(),
            "translational_stiffness": {"values": tv.tolist(), "directions": tdir.T.tolist()},
            "rotational_stiffness": {"values": rv.tolist(), "axes": rdir.T.tolist()},
            "free_motions": [s.as_dict() for s in self.free_screws()],
            "rigid_motions": [],
            "compliance": None if self.singular else np.asarray(self.compliance).tolist(),
        }
        if self.configuration is not None:
            out["q"] = np.asarray(self.configuration).tolist()
        if self.wrench is not None:
            try:
                out["deflection"] = self.deflection().tolist()
            except SingularityError as exc:
                out["deflection"] = None
                out["deflection_error"] = str(exc)
            if self.J_theta is not None and "deflection" in out and out["deflection"] is not None:
                out["spring_energy_shares"] = dict(self.spring_energy_shares())
                out["spring_translation_shares"] = dict(self.spring_translation_shares())
        if self.legs:
            out["legs"] = [leg.as_dict() for leg in self.legs]
        out.update({k: None if isinstance(v, float) and not np.isfinite(v) else v for k, v in self.extra.items()})  # JSON has no inf
        return out


@dataclass(frozen=True)
class ComplianceResult:
    """The compliance at one configuration of a chain without free motions; it exists also where
    the springs leave twists rigid (rank < 6), where no stiffness does.

    Attributes
    ----------
    compliance: array, shape (6, 6) [m/N, rad/N, m/(N·m), rad/(N·m)], C = J_theta K_theta^-1
        J_theta^T (eq. (2)), twist per unit wrench, axes as ``axes`` at the frame's origin.
    rank: number of independent twists the frame follows (6: no rigid twist), judged
        geometrically (:func:`stiffpin.metrics.rigid_twists`).
    rigid_motions: array, shape (6, 6 - rank) [m, rad], unit twists the frame cannot follow.
    free_motions: array, shape (6, 0): a compliance exists only without free motions.
    """

    compliance: np.ndarray
    rank: int
    rigid_motions: np.ndarray
    frame: str
    axes: str
    characteristic_length: float
    placement: np.ndarray
    configuration: np.ndarray | None = None
    free_motions: np.ndarray = field(default_factory=lambda: readonly(np.zeros((6, 0))))
    #: The wrench (fx, fy, fz, mx, my, mz) [N, N·m] given with the request (world-aligned) at the
    #: reference point, here in the result's axes; or None.
    wrench: np.ndarray | None = None
    #: The tool point's offset (x, y, z, roll, pitch, yaw) [m, rad] in the frame, or None: the
    #: reference point is then the tool point (``placement`` is the tool frame's).
    tcp: list | None = None

    @property
    def origin(self) -> np.ndarray:
        """The reference point [m]: the frame's origin (in its own frame for local axes)."""
        return self.placement[:3, 3] if self.axes == "world" else np.zeros(3)

    @property
    def wrench_deflection(self) -> np.ndarray | None:
        """The twist C w [m, rad] under the request's wrench, or None without one."""
        return None if self.wrench is None else np.asarray(self.compliance) @ np.asarray(self.wrench)

    def rigid_screws(self) -> list[Screw]:
        """The rigid twists as screw axes."""
        return rigid_motion_screws(np.asarray(self.rigid_motions), self.origin, self.characteristic_length)

    def deflection(self, wrench) -> np.ndarray:
        """The twist C w [m, rad] under a wrench (fx, fy, fz, mx, my, mz) [N, N·m]."""
        return np.asarray(self.compliance) @ checked_wrench(wrench)

    def as_dict(self) -> dict:
        """A JSON-ready summary (SI units)."""
        out = {"frame": self.frame, "axes": self.axes, "compliance": np.asarray(self.compliance).tolist(), "rank": self.rank,
               "rigid_motions": [s.as_dict() for s in self.rigid_screws()], "free_motions": [],
               "characteristic_length": self.characteristic_length, "position": self.placement[:3, 3].tolist()}
        if self.configuration is not None:
            out["q"] = np.asarray(self.configuration).tolist()
        if self.tcp is not None:
            out["tcp"] = list(self.tcp)
        if self.wrench is not None:
            out["wrench"] = np.asarray(self.wrench).tolist()
            out["deflection"] = self.wrench_deflection.tolist()
        return out
